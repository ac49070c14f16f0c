//! rotorsweep: design-space sweeps of a magnetically levitated FeCrCo 48/5 flywheel.
//!
//! This crate is the command line ([`cli`]) and the paper reproduction ([`paper`]) over four
//! layer crates, each naming only those below it: `model` (physics, cases, metrics, the CPU
//! step, linear analysis), `gpu` (the WGSL kernel), `sweep` (sweep files, the results folder,
//! refinement, cluster runs) and `plot` (pictures from plain data). The layers are re-exported
//! under their old paths (`rotorsweep::sweep`, `rotorsweep::gpu`, ...) for tests and scripts.

pub mod cli;
pub mod paper;
pub mod pictures;

pub use gpu;
pub use model::Error;
pub use model::{
    analysis, backend, case, contour, cpu, error, interrupt, map_data, metrics, output, physics,
    staged, trace, util,
};
pub use plot;
pub use sweep;
pub use sweep::cluster;

//! rotorsweep: design-space sweeps of a magnetically levitated FeCrCo 48/5 flywheel.
//!
//! The physics ([`physics`]) follows `MODEL.md`; [`case`] turns user parameters into a
//! validated [`case::Case`]; [`cpu`] is the f64 reference step; [`metrics`] turns accumulators
//! into outcomes.

pub mod analysis;
pub mod backend;
pub mod case;
pub mod cli;
pub mod cluster;
pub mod contour;
pub mod cpu;
pub mod error;
pub mod gpu;
pub mod interrupt;
pub mod map_data;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod physics;
pub mod pictures;
pub mod plot;
pub mod staged;
pub mod sweep;
pub mod trace;
pub mod util;

pub use error::Error;

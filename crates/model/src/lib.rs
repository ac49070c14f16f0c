//! rotorsweep's model layer: the physics of MODEL.md ([`physics`]), user parameters turned into
//! a validated [`case::Case`] ([`case`]), outcomes and metrics ([`metrics`]), the f64 reference
//! step ([`cpu`]) and the linear analysis ([`analysis`]). It names no other rotorsweep crate.

// Every public item of the layer is documented: it is the API the layers above use.
#![warn(missing_docs)]

pub mod analysis;
pub mod backend;
pub mod case;
pub mod contour;
pub mod cpu;
pub mod design_table;
pub mod error;
pub mod inputs;
pub mod interrupt;
pub mod map_data;
pub mod metrics;
pub mod output;
pub mod physics;
pub mod staged;
pub mod trace;
pub mod util;

pub use error::Error;

//! Analyses of a case beside its time simulation.

pub mod campbell;
pub mod campbell_modes;
pub mod controls;
pub mod crossings;
pub mod gains;
pub mod linear;
pub mod linear_chain;
pub mod linear_controls;
pub mod linear_model;
pub mod linear_range;
pub mod search;
pub mod state_layout;

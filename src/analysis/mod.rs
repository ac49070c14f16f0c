//! Analyses of a case beside its time simulation.

pub mod linear;

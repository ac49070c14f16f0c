//! The pictures of results folders (binary layer, beside [`crate::cli`] and [`crate::paper`]):
//! the glue that reads a sweep folder through the engine and draws it with [`plot`].
//!
//! - [`sweep_dir`]: the maps, small multiples and line plots of a finished sweep folder
//!   (`rotorsweep plot DIR`).
//! - [`refined`]: the map pictures of a refined map, from the run's data or from its folder.
//! - [`optimized`]: the convergence and candidate pictures of an optimisation.

pub mod optimized;
pub mod refined;
pub mod sweep_dir;

//! Pictures: pure rendering functions over plain data, each writing `<stem>.png` and
//! `<stem>.svg` (plotters; text in the embedded DejaVu Sans, so a machine without fonts
//! renders the same picture).
//!
//! - [`line_panels`]: a grid of x-y panels (time responses, loops, sweeps of one parameter).
//! - [`stability_map`]: outcome of every cell of a two-axis grid, stable cells shaded by a
//!   metric, and level lines ([`model::contour::marching_squares`]) such as the linear stability
//!   boundary and the ISO 14839-3 zone limits.
//! - [`stability_panels`]: small multiples of maps, one per value of a third axis, with
//!   shared axes and one shared colour bar.
//! - [`trace_picture`]: orbits, displacements, forces and currents of one trace
//!   (`rotorsweep plot TRACE.csv`).
//!
//! Both files of a picture are rendered under temporary names and renamed into place only when
//! both are complete, so a failure leaves neither half-written.

// Every public item of the layer is documented: it is the API the layers above use.
#![warn(missing_docs)]

pub mod bode;
pub mod campbell;
mod figure;
mod lines;
mod map;
mod map_panels;
mod tags;
mod trace;

pub use figure::{Line, Panel, Series, Style, refuse_existing, text_extent};
pub use lines::{line_panels, line_panels_in_columns, line_panels_log_x};
pub use map::{MapPoint, field_map, stability_map, stability_map_marked, stability_map_point};
pub use map_panels::stability_panels;
pub use model::map_data::{CellOutcome, Contour, MapData, ShadeScale};
pub use trace::trace_picture;

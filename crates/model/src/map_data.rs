//! The plain data of a map picture (model layer: it names no sweep engine, picture code or
//! command line): the outcome per cell, an optional shade and its scale, level lines. The
//! engine builds it (a refined map), the pictures layer (`plot`, which re-exports these
//! types) draws it.

use crate::metrics::Outcome;

/// A cell's outcome in a [`MapData`]; the [`Outcome`] names of `cases.csv`.
pub type CellOutcome = Outcome;

/// A level line of a map: where `values` (same grid as the map, `[iy][ix]`) crosses `level`.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    /// Legend text, e.g. "linear boundary max Re(eig) = 0".
    pub label: String,
    /// The field, `values[iy][ix]` at `(xs[ix], ys[iy])`; NaN where unknown.
    pub values: Vec<Vec<f64>>,
    /// The level.
    pub level: f64,
}

/// The data of one stability map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Grid values along x, sorted, unique. Log-spaced values (all positive, spanning more
    /// than a decade, equal ratios) are drawn on a log axis.
    pub xs: Vec<f64>,
    /// Grid values along y, sorted, unique.
    pub ys: Vec<f64>,
    /// Outcome per cell, `outcome[iy][ix]`; `None` where no case ran.
    pub outcome: Vec<Vec<Option<CellOutcome>>>,
    /// A metric shading the stable cells: (label with unit, `values[iy][ix]`).
    pub shade: Option<(String, Vec<Vec<f64>>)>,
    /// The shade's colour scale and range.
    pub shade_scale: ShadeScale,
    /// Level lines drawn over the cells.
    pub contours: Vec<Contour>,
}

/// The colour scale of a map's shade: linear or log, over a given range or (default) the
/// [`ShadeScale::PERCENTILES`] of the stable cells' values (nearest rank), so that a few
/// extreme cells do not wash out the rest; cells beyond the range take the end colours, and
/// the colour bar says when the range leaves cells out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShadeScale {
    /// Colours linear in log10 of the value (values <= 0 take the low end).
    pub log: bool,
    /// The colour range (shown units); `None`: the percentiles.
    pub range: Option<(f64, f64)>,
}

impl ShadeScale {
    /// The default range: these percentiles of the stable cells.
    pub const PERCENTILES: (f64, f64) = (2.0, 98.0);
}

/// A stability map with marked cells (a refined map: the points that ran), ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedMap {
    /// The picture's file stem, without folder (`<stem>.png`, `<stem>.svg`).
    pub stem: String,
    /// The title.
    pub title: String,
    /// The map.
    pub data: MapData,
    /// The marked cells, `(ix, iy)` into [`MapData::xs`] and [`MapData::ys`].
    pub marks: Vec<(usize, usize)>,
}

//! The pictures a sweep asks for, as checked data ([`Pictures`]: maps with their shading and
//! panels, line plots); the sweep file's `maps` and `lines` keys are read and checked into it
//! by `maps_spec`.

/// The colour scale of a map's shading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColourScale {
    /// Colours linear in the value.
    #[default]
    Linear,
    /// Colours linear in log10 of the value (values <= 0 take the low end).
    Log,
}

impl ColourScale {
    /// `"linear"` or `"log"`; else what is allowed.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(ColourScale::Linear),
            "log" => Ok(ColourScale::Log),
            _ => Err(format!("\"{s}\": allowed are \"linear\" or \"log\"")),
        }
    }
}

/// How a map's stable cells are shaded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Shading {
    /// The `cases.csv` column; `None`: the scenario's default (`maps_spec::default_shade`).
    pub column: Option<String>,
    /// Linear or log colours.
    pub scale: ColourScale,
    /// The colour range in the column's unit; `None`: `maps_spec::PERCENTILES` of the stable cells.
    pub range: Option<(f64, f64)>,
}

/// Small multiples of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panels {
    /// When exactly one other axis exists with 2 to `maps_spec::AUTO_PANELS` values.
    Auto,
    /// One panel per value of this axis (index into the plan's axes).
    Axis(usize),
}

/// One checked `maps` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    /// The two axes (indices into the plan's axes): p1 on x, p2 on y.
    pub axes: (usize, usize),
    /// The shading.
    pub shading: Shading,
    /// Small multiples.
    pub panels: Panels,
}

/// One checked `lines` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct LineSpec {
    /// The x axis (index into the plan's axes).
    pub axis: usize,
    /// One line per value of this axis, if any.
    pub by: Option<usize>,
    /// Numeric `cases.csv` columns, one panel each.
    pub metrics: Vec<String>,
}

/// The pictures a sweep asks for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Pictures {
    /// Maps, in file order.
    pub maps: Vec<MapSpec>,
    /// Line plots, in file order (the default one for a 1-D sweep included).
    pub lines: Vec<LineSpec>,
}

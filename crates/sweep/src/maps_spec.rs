//! The picture keys of a sweep file, `maps` and `lines`, checked into [`Pictures`] before
//! anything runs (every error names the key, its entry and what is allowed).
//!
//! ```toml
//! # a map as a pair of axes (shaded as before: peak_x_a_m for step sweeps,
//! # final_orbit_b_m for unbalance sweeps), or as a table choosing the shading
//! maps = [
//!   ["p_a_per_m", "d_as_per_m"],
//!   { axes = ["p_a_per_m", "d_as_per_m"], shade = "max_current_a", scale = "log",
//!     range = [0.5, 8.0], panels = "force_n" },
//! ]
//! # line plots of metrics against one axis, one line per value of `by`
//! lines = [{ axis = "d_as_per_m", metrics = ["final_orbit_b_m", "max_current_a"], by = "material" }]
//! ```
//!
//! - `shade`: any numeric `cases.csv` column ([`numeric_columns`]); `scale`: `"linear"`
//!   (default) or `"log"`; `range = [lo, hi]` in the column's own unit (as written in
//!   `cases.csv`, e.g. metres), lo < hi, lo > 0 on a log scale. Without a range the colours
//!   span the 2nd to 98th percentile of the stable cells ([`PERCENTILES`]).
//! - `panels`: a third grid axis drawn as small multiples, one panel per value (at most
//!   [`MAX_PANELS`]); without it a map gets small multiples when exactly one other axis
//!   exists and has 2 to [`AUTO_PANELS`] values. The worst-case map is drawn as well.
//! - A sweep with exactly one axis of more than one value gets a line plot of the
//!   [`default_metrics`] against it when it names no `lines`.

pub use crate::pictures::{ColourScale, LineSpec, MapSpec, Panels, Pictures, Shading};
use crate::plan::{Combine, PlanAxis};
use model::case::Scenario;
use toml::Spanned;

/// The colour range of a map without `range`: these percentiles of its stable cells.
pub const PERCENTILES: (f64, f64) = model::map_data::ShadeScale::PERCENTILES;
/// Most panels of one small-multiples picture.
pub const MAX_PANELS: u64 = 24;
/// Most values of the one other axis that gives small multiples without `panels`.
pub const AUTO_PANELS: u64 = 12;
/// Most metrics of one line plot (one panel each).
pub const MAX_METRICS: usize = 6;

/// `cases.csv` columns other than metrics that hold no number (a metric's own row says
/// whether it does, [`model::metrics::MetricSpec::is_numeric`]).
const NOT_NUMERIC: [&str; 4] = ["scenario", "material", "outcome", "iso_zone"];

/// The numeric `cases.csv` columns: every column but [`NOT_NUMERIC`] and the metrics that are
/// flags.
pub fn numeric_columns() -> Vec<&'static str> {
    crate::columns::header()
        .into_iter()
        .filter(|c| !NOT_NUMERIC.contains(c))
        .filter(|c| model::metrics::spec(c).is_none_or(|m| m.is_numeric()))
        .collect()
}

/// Checks that `name` is a numeric `cases.csv` column; else says what is allowed.
pub fn check_column(name: &str) -> Result<(), String> {
    if numeric_columns().contains(&name) {
        Ok(())
    } else {
        Err(format!(
            "\"{name}\" is not a numeric cases.csv column; allowed are {}",
            numeric_columns().join(", ")
        ))
    }
}

/// Why numeric column `col` is NaN in every row of a sweep with these settings, if it is: a
/// linear-analysis column with `linear = false`, a `worst_*` column without
/// `linear_speed_range` (a picture of it is empty).
pub fn unfilled_column(col: &str, linear: bool, speed_range: bool) -> Option<&'static str> {
    if !linear && model::analysis::linear::LINEAR_NAMES.contains(&col) {
        Some("a linear-analysis column, and this sweep sets linear = false")
    } else if !speed_range && col.starts_with("worst_") {
        Some(
            "a speed-range column, and this sweep has no linear_speed_range (set it, e.g. \"auto\")",
        )
    } else {
        None
    }
}

/// Checks a colour range `[lo, hi]` for `scale`.
pub fn check_range(lo: f64, hi: f64, scale: ColourScale) -> Result<(), String> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(format!(
            "[{}, {}]: must be two finite numbers with lo < hi",
            model::case::params::short(lo),
            model::case::params::short(hi)
        ));
    }
    if scale == ColourScale::Log && lo <= 0.0 {
        return Err(format!(
            "[{}, {}]: a log scale needs lo > 0",
            model::case::params::short(lo),
            model::case::params::short(hi)
        ));
    }
    Ok(())
}

/// The map shading of a scenario without `shade`: its row's
/// [`model::case::ScenarioSpec::shade`] (`peak_x_a_m` for step, `final_orbit_b_m` for
/// unbalance).
pub fn default_shade(s: Scenario) -> &'static str {
    s.spec().shade
}

/// The metrics of a line plot without `metrics`: its row's
/// [`model::case::ScenarioSpec::line_metrics`].
pub fn default_metrics(s: Scenario) -> Vec<String> {
    s.spec()
        .line_metrics
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// An error at a line: (1-based line, message).
pub(crate) type LineError = (usize, String);

/// Scatter pictures of the cases: pairs of parameter names.
pub(crate) type Scatters = Vec<(&'static str, &'static str)>;

/// Checks the raw `maps` and `lines` entries against the sweep's axes and `[uncertain]`
/// parameters (`uncertain`); `line` gives the line of a span. A pair of two grid axes is an
/// outcome map; a pair of a zip or lhs sweep, or one naming an `[uncertain]` parameter, is a
/// scatter picture of the cases (returned second; a map table is for grid axes only). A sweep
/// with exactly one axis of more than one value and no `lines` gets the default line plot.
pub fn check(
    maps: &[Spanned<toml::Value>],
    lines: &[Spanned<toml::Value>],
    axes: &[PlanAxis],
    uncertain: &[&'static str],
    combine: Combine,
    scenario: Scenario,
    line: impl Fn(std::ops::Range<usize>) -> usize,
) -> Result<(Pictures, Scatters), LineError> {
    let known = Known {
        axes,
        uncertain,
        combine,
        names: axes.iter().map(|a| a.param).collect::<Vec<_>>().join(", "),
    };
    let find = |what: &str, p: &str, l: usize| known.axis(what, p, l);
    let mut out = Pictures::default();
    let mut scatters = Scatters::new();
    for (k, m) in maps.iter().enumerate() {
        match known.map_entry(&format!("maps[{k}]"), m.get_ref(), line(m.span()))? {
            MapEntry::Map(spec) => out.maps.push(spec),
            MapEntry::Scatter(n1, n2) => scatters.push((n1, n2)),
        }
    }
    for (k, e) in lines.iter().enumerate() {
        let l = line(e.span());
        out.lines.push(line_table(
            &format!("lines[{k}]"),
            e.get_ref(),
            l,
            &find,
            combine,
            scenario,
        )?);
    }
    if lines.is_empty() && !matches!(combine, Combine::Lhs { .. }) {
        let varying: Vec<usize> = (0..axes.len())
            .filter(|&a| axes[a].axis.len() > 1)
            .collect();
        if let [a] = varying[..] {
            out.lines.push(LineSpec {
                axis: a,
                by: None,
                metrics: default_metrics(scenario),
            });
        }
    }
    Ok((out, scatters))
}

/// The sweep's axes and `[uncertain]` parameters, which picture entries must name.
struct Known<'a> {
    axes: &'a [PlanAxis],
    uncertain: &'a [&'static str],
    combine: Combine,
    /// The axes' names, comma-separated (for messages).
    names: String,
}

/// What a `maps` entry asks for.
enum MapEntry {
    /// An outcome map of two grid axes.
    Map(MapSpec),
    /// A scatter picture of the cases (zip, lhs, or an `[uncertain]` parameter).
    Scatter(&'static str, &'static str),
}

impl Known<'_> {
    /// The index of axis `p`; else an error at line `l` naming the axes.
    fn axis(&self, what: &str, p: &str, l: usize) -> Result<usize, LineError> {
        self.axes.iter().position(|a| a.param == p).ok_or_else(|| {
            (
                l,
                format!(
                    "{what}: \"{p}\" is not an axis of this sweep; axes are: {}",
                    self.names
                ),
            )
        })
    }

    /// `p` as an axis or `[uncertain]` parameter name; else an error naming them all.
    fn param(&self, what: &str, p: &str, l: usize) -> Result<&'static str, LineError> {
        self.axes
            .iter()
            .map(|a| a.param)
            .chain(self.uncertain.iter().copied())
            .find(|a| *a == p)
            .ok_or_else(|| {
                let mut all_names = self.names.clone();
                if !self.uncertain.is_empty() {
                    all_names.push_str(&format!("; [uncertain]: {}", self.uncertain.join(", ")));
                }
                (
                    l,
                    format!(
                        "{what}: \"{p}\" is not an axis (or [uncertain] parameter) of this sweep; axes are: {all_names}"
                    ),
                )
            })
    }

    /// The `maps` entry `what` = `v` at line `l`: a pair `["P1", "P2"]` or a table
    /// `{ axes = ["P1", "P2"], shade, scale, range, panels }` (grid axes only).
    fn map_entry(&self, what: &str, v: &toml::Value, l: usize) -> Result<MapEntry, LineError> {
        let (pair, table) = map_pair(what, v, l)?;
        let key = if table.is_some() {
            format!("{what}.axes")
        } else {
            what.to_string()
        };
        let pair: Vec<&str> = pair.iter().filter_map(|v| v.as_str()).collect();
        let [p1, p2] = pair[..] else {
            return Err((
                l,
                format!("{key}: each map is a pair of axis parameters, found {pair:?}"),
            ));
        };
        let (n1, n2) = (self.param(&key, p1, l)?, self.param(&key, p2, l)?);
        if n1 == n2 {
            return Err((
                l,
                format!("{key}: [\"{p1}\", \"{p2}\"] names one axis twice"),
            ));
        }
        let axis = |p: &str| self.axes.iter().position(|a| a.param == p);
        let combine = self.combine;
        let (Combine::Grid, Some(a1), Some(a2)) = (combine, axis(n1), axis(n2)) else {
            // zip, lhs, or an [uncertain] parameter: a scatter picture of the cases
            if table.is_some() {
                let why = if combine == Combine::Grid {
                    "names an [uncertain] parameter".to_string()
                } else {
                    format!("combine is \"{}\"", combine.name())
                };
                return Err((
                    l,
                    format!(
                        "{what}: a map table (shade, scale, range, panels) needs two axes of combine = \"grid\" ({why}); for a scatter picture of the cases write the pair [\"{p1}\", \"{p2}\"]"
                    ),
                ));
            }
            return Ok(MapEntry::Scatter(n1, n2));
        };
        let mut spec = MapSpec {
            axes: (a1, a2),
            shading: Shading::default(),
            panels: Panels::Auto,
        };
        if let Some(t) = table {
            let find = |what: &str, p: &str, l: usize| self.axis(what, p, l);
            map_table(what, t, &mut spec, l, &find, self.axes)?;
        }
        Ok(MapEntry::Map(spec))
    }
}

/// The axis pair of a `maps` entry as written, and its table when it is one.
fn map_pair<'v>(
    what: &str,
    v: &'v toml::Value,
    l: usize,
) -> Result<(Vec<toml::Value>, Option<&'v toml::Table>), LineError> {
    match v {
        toml::Value::Array(a) => Ok((a.clone(), None)),
        toml::Value::Table(t) => {
            let axes = t.get("axes").ok_or_else(|| {
                (
                    l,
                    format!("{what}: a map table needs axes = [\"P1\", \"P2\"]"),
                )
            })?;
            let Some(a) = axes.as_array() else {
                return Err((l, format!("{what}.axes: must be a pair of axis parameters")));
            };
            Ok((a.clone(), Some(t)))
        }
        _ => Err((
            l,
            format!(
                "{what}: a map is a pair of axes [\"P1\", \"P2\"] or a table {{ axes = [\"P1\", \"P2\"], shade, scale, range, panels }}"
            ),
        )),
    }
}

fn string_of(what: &str, key: &str, v: &toml::Value, l: usize) -> Result<String, LineError> {
    v.as_str()
        .map(String::from)
        .ok_or_else(|| (l, format!("{what}.{key}: must be a string, found {v}")))
}

/// The keys of a map table after `axes`.
fn map_table(
    what: &str,
    t: &toml::Table,
    spec: &mut MapSpec,
    l: usize,
    find: &dyn Fn(&str, &str, usize) -> Result<usize, LineError>,
    axes: &[PlanAxis],
) -> Result<(), LineError> {
    for key in t.keys() {
        if !["axes", "shade", "scale", "range", "panels"].contains(&key.as_str()) {
            return Err((
                l,
                format!(
                    "{what}.{key}: unknown key; a map table has axes, shade, scale, range, panels"
                ),
            ));
        }
    }
    if let Some(v) = t.get("shade") {
        let s = string_of(what, "shade", v, l)?;
        check_column(&s).map_err(|m| (l, format!("{what}.shade: {m}")))?;
        spec.shading.column = Some(s);
    }
    if let Some(v) = t.get("scale") {
        let s = string_of(what, "scale", v, l)?;
        spec.shading.scale =
            ColourScale::parse(&s).map_err(|m| (l, format!("{what}.scale = {m}")))?;
    }
    if let Some(v) = t.get("range") {
        let nums: Option<Vec<f64>> = v.as_array().and_then(|a| {
            a.iter()
                .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                .collect()
        });
        let Some([lo, hi]) = nums.and_then(|n| <[f64; 2]>::try_from(n).ok()) else {
            return Err((
                l,
                format!("{what}.range: must be [lo, hi], two numbers, found {v}"),
            ));
        };
        check_range(lo, hi, spec.shading.scale).map_err(|m| (l, format!("{what}.range = {m}")))?;
        spec.shading.range = Some((lo, hi));
    }
    if let Some(v) = t.get("panels") {
        let key = format!("{what}.panels");
        let p = string_of(what, "panels", v, l)?;
        let a = find(&key, &p, l)?;
        if a == spec.axes.0 || a == spec.axes.1 {
            return Err((
                l,
                format!("{key}: \"{p}\" is an axis of the map itself; name a third axis"),
            ));
        }
        let n = axes[a].axis.len();
        if n > MAX_PANELS {
            return Err((
                l,
                format!("{key}: \"{p}\" has {n} values; at most {MAX_PANELS} panels"),
            ));
        }
        spec.panels = Panels::Axis(a);
    }
    Ok(())
}

/// One `lines` entry.
fn line_table(
    what: &str,
    v: &toml::Value,
    l: usize,
    find: &dyn Fn(&str, &str, usize) -> Result<usize, LineError>,
    combine: Combine,
    scenario: Scenario,
) -> Result<LineSpec, LineError> {
    let Some(t) = v.as_table() else {
        return Err((
            l,
            format!(
                "{what}: a line plot is a table {{ axis = \"P\", metrics = [...], by = \"Q\" }}"
            ),
        ));
    };
    for key in t.keys() {
        if !["axis", "metrics", "by"].contains(&key.as_str()) {
            return Err((
                l,
                format!("{what}.{key}: unknown key; a line plot has axis, metrics, by"),
            ));
        }
    }
    if matches!(combine, Combine::Lhs { .. }) {
        return Err((
            l,
            format!("{what}: line plots need combine = \"grid\" or \"zip\" (combine is \"lhs\")"),
        ));
    }
    let axis_name = t
        .get("axis")
        .ok_or_else(|| (l, format!("{what}: needs axis = \"P\" (the x axis)")))?;
    let axis = find(
        &format!("{what}.axis"),
        &string_of(what, "axis", axis_name, l)?,
        l,
    )?;
    let by = match t.get("by") {
        None => None,
        Some(b) => {
            let key = format!("{what}.by");
            let b = string_of(what, "by", b, l)?;
            let a = find(&key, &b, l)?;
            if a == axis {
                return Err((l, format!("{key}: \"{b}\" is the x axis itself")));
            }
            if combine != Combine::Grid {
                return Err((
                    l,
                    format!(
                        "{key}: needs combine = \"grid\" (combine is \"{}\")",
                        combine.name()
                    ),
                ));
            }
            Some(a)
        }
    };
    let metrics = match t.get("metrics") {
        None => default_metrics(scenario),
        Some(m) => {
            let key = format!("{what}.metrics");
            let Some(a) = m.as_array() else {
                return Err((l, format!("{key}: must be a list of column names")));
            };
            let mut out = Vec::new();
            for x in a {
                let s = x.as_str().ok_or_else(|| {
                    (
                        l,
                        format!("{key}: must be a list of column names, found {x}"),
                    )
                })?;
                check_column(s).map_err(|e| (l, format!("{key}: {e}")))?;
                out.push(s.to_string());
            }
            if out.is_empty() || out.len() > MAX_METRICS {
                return Err((
                    l,
                    format!(
                        "{key}: give 1 to {MAX_METRICS} metrics, found {}",
                        out.len()
                    ),
                ));
            }
            out
        }
    };
    Ok(LineSpec { axis, by, metrics })
}

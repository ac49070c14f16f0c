//! Reading and checking the `[refine]` table ([`parse`]): every error names the file, the
//! key, its line and what is allowed, and comes before anything is written.

use crate::columns;
use crate::engine::{Summary, Timing};
use crate::plan::{Axis, Combine, Plan};
use crate::refine::batch::{ShardRows, Units};
use crate::refine::bisect::{Lines, levels_for};
use crate::refine::line::{self, Bisect};
use crate::refine::spec::{Criterion, MAX_FINE_POINTS, Refine, TEXT_COLUMNS, header};
use crate::refine::{folder, grid, mode};
use model::backend::BackendInfo;
use model::error::Error;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

#[derive(Debug, Deserialize)]
struct Doc {
    #[serde(default)]
    refine: Option<Spanned<RawRefine>>,
}

/// `[refine]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRefine {
    #[serde(default)]
    axes: Option<Vec<String>>,
    #[serde(default)]
    levels: Option<u32>,
    #[serde(default)]
    min_level: Option<u32>,
    #[serde(default)]
    budget: Option<u64>,
    #[serde(default)]
    rel_tol: Option<f64>,
    on: Vec<Spanned<RawCriterion>>,
}

#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "\"outcome\" or { metric = \"COLUMN\", threshold = X } (both keys, no others)"
)]
enum RawCriterion {
    Name(String),
    Threshold(ThresholdKeys),
}

/// `{ metric, threshold }`: both keys, no others.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThresholdKeys {
    metric: String,
    threshold: f64,
}

/// Where errors point ([`crate::file::TableCtx`]).
type Ctx<'a> = crate::file::TableCtx<'a>;

/// Default `rel_tol` of a 1-D refinement.
pub const DEFAULT_REL_TOL: f64 = 1e-3;

/// Reads and checks the `[refine]` table of sweep-file `text` (already parsed into `plan`);
/// `None` when there is none: a map refinement (two axes) or a bisection (one axis). Every
/// error names the file, the key, its line and what is allowed.
pub fn parse(plan: &Plan, path: &Path, text: &str) -> Result<Option<Table>, Error> {
    let cx = Ctx {
        path,
        text,
        table: "refine",
    };
    let doc: Doc = toml::from_str(text).map_err(|e| {
        let l = e.span().map(|s| cx.line_of(s.start)).unwrap_or(0);
        cx.err(l, e.message().trim().to_string())
    })?;
    let Some(raw) = doc.refine else {
        return Ok(None);
    };
    let line = cx.line_of(raw.span().start);
    let r = raw.get_ref();
    if plan.combine != Combine::Grid {
        return Err(cx.err(
            line,
            format!(
                "needs combine = \"grid\" (combine is \"{}\")",
                plan.combine.name()
            ),
        ));
    }
    for (given, what) in [
        (plan.uncertain.is_some(), "an [uncertain] table"),
        (!plan.constraints.is_empty(), "[[constraint]] tables"),
    ] {
        if given {
            return Err(cx.err(
                line,
                format!(
                    "does not take {what} (a refined sweep writes no designs table): run the tolerance study as its own sweep"
                ),
            ));
        }
    }
    let pair = axis_names(plan, r, &cx, line)?;
    if pair.len() == 1 {
        return parse_line(plan, r, &pair[0], &cx, line).map(|b| Some(Table::Line(b)));
    }
    parse_map(plan, r, &pair, &cx, line).map(|m| Some(Table::Map(m)))
}

/// A 2-D `[refine]` (axes `pair`).
fn parse_map(
    plan: &Plan,
    r: &RawRefine,
    pair: &[String],
    cx: &Ctx,
    line: usize,
) -> Result<Refine, Error> {
    if r.rel_tol.is_some() {
        return Err(cx.err(
            line,
            "rel_tol: only for a 1-D refinement (axes = [\"P\"], bisection); a map refinement takes levels".into(),
        ));
    }
    let Some(levels) = r.levels else {
        return Err(cx.err(
            line,
            "levels: missing; a map refinement needs levels = L (each level halves the cell size)"
                .into(),
        ));
    };
    let min_level = r.min_level.unwrap_or(0);
    let (idx, n0) = range_axes(plan, pair, cx, line)?;
    let fine = fine_grid(levels, pair, n0, cx, line)?;
    let others: Vec<usize> = (0..plan.axes.len()).filter(|a| !idx.contains(a)).collect();
    let slices: u64 = others.iter().map(|&a| plan.axes[a].axis.len()).product();
    let fine_points = (fine[0] as u64)
        .checked_mul(fine[1] as u64)
        .and_then(|x| x.checked_mul(slices));
    if fine_points.is_none_or(|x| x > MAX_FINE_POINTS) {
        return Err(cx.err(
            line,
            format!(
                "levels = {levels}: the finest grid ({} x {} points, {slices} slices) is over {MAX_FINE_POINTS} points, the most the map file holds; use fewer levels or level-0 points",
                fine[0], fine[1]
            ),
        ));
    }
    if min_level > levels {
        return Err(cx.err(
            line,
            format!("min_level = {min_level}: must be <= levels ({levels})"),
        ));
    }
    let on = criteria(plan, &r.on, cx, line)?;
    let mut refine = Refine {
        axes: (idx[0], idx[1]),
        levels,
        min_level,
        budget: 0,
        on,
        n0: (n0[0], n0[1]),
        fine: (fine[0], fine[1]),
        others,
        slices,
    };
    refine.budget = r.budget.unwrap_or(refine.dense_at(levels));
    check_budget(&refine, cx, line)?;
    Ok(refine)
}

/// Why parameter `name` cannot be bisected: it takes discrete values only (`why`, from
/// [`model::case::params::Limit::discrete`]), and a bisection's midpoints are in general not
/// among them. Shared with `rotorsweep boundary`.
pub fn not_bisectable(name: &str, why: &str) -> String {
    format!(
        "{name} takes discrete values only ({why}), so its midpoints cannot be run: a bisection needs a continuous parameter; sweep {name} as a grid axis (its allowed values) and bisect another parameter on each of its values"
    )
}

/// A 1-D `[refine]` (bisection along axis `name`).
fn parse_line(
    plan: &Plan,
    r: &RawRefine,
    name: &str,
    cx: &Ctx,
    line: usize,
) -> Result<Bisect, Error> {
    for (given, key) in [
        (r.levels.is_some(), "levels"),
        (r.min_level.is_some(), "min_level"),
    ] {
        if given {
            return Err(cx.err(
                line,
                format!(
                    "{key}: only for a map refinement (two axes); a 1-D refinement (axes = [\"{name}\"]) bisects to rel_tol"
                ),
            ));
        }
    }
    let rel_tol = r.rel_tol.unwrap_or(DEFAULT_REL_TOL);
    if !(rel_tol.is_finite() && rel_tol > 0.0 && rel_tol < 1.0) {
        return Err(cx.err(
            line,
            format!(
                "rel_tol = {}: must be a number in (0, 1), e.g. 1e-3",
                model::case::params::short(rel_tol)
            ),
        ));
    }
    let (axis, n0) = range_axis(plan, name, cx, line)?;
    if let Some(why) = model::case::params::spec(name).and_then(|s| s.limit.discrete()) {
        return Err(cx.err(line, not_bisectable(name, &why)));
    }
    let a = &plan.axes[axis].axis;
    let (lo, hi) = (
        a.value(0).num().expect("range"),
        a.value(n0 - 1).num().expect("range"),
    );
    if lo.min(hi) <= 0.0 && lo.max(hi) >= 0.0 {
        return Err(cx.err(
            line,
            format!(
                "axes: \"{name}\" runs from {} to {}: a 1-D refinement's axis must not contain 0 (rel_tol is relative to |value|)",
                model::case::params::short(lo),
                model::case::params::short(hi)
            ),
        ));
    }
    let Some(levels) = levels_for(a, rel_tol) else {
        return Err(cx.err(
            line,
            format!(
                "rel_tol = {}: \"{name}\" ({n0} points) would need more than u32 finest-grid indices; raise rel_tol",
                model::case::params::short(rel_tol)
            ),
        ));
    };
    let others: Vec<usize> = (0..plan.axes.len()).filter(|&x| x != axis).collect();
    let lines: u64 = others.iter().map(|&x| plan.axes[x].axis.len()).product();
    let mut l = Lines {
        on: criteria(plan, &r.on, cx, line)?,
        n0,
        levels,
        axis: a.clone(),
        rel_tol,
        lines,
        budget: 0,
    };
    l.budget = r.budget.unwrap_or(l.max_cases());
    if l.budget < n0 * lines {
        return Err(cx.err(
            line,
            format!(
                "budget = {}: below the {} level-0 cases ({n0} points on {lines} lines); raise budget",
                l.budget,
                n0 * lines
            ),
        ));
    }
    Ok(Bisect {
        axis,
        others,
        lines: l,
    })
}

/// The names of the refine axes: `axes`, or the first map's pair.
fn axis_names(plan: &Plan, r: &RawRefine, cx: &Ctx, line: usize) -> Result<Vec<String>, Error> {
    let pair: Vec<String> = match &r.axes {
        Some(a) => a.clone(),
        None => match plan.maps.first() {
            Some(&(a1, a2)) => vec![
                plan.axes[a1].param.to_string(),
                plan.axes[a2].param.to_string(),
            ],
            None => {
                return Err(cx.err(
                    line,
                    "needs axes = [\"P1\", \"P2\"] (two range axes of the grid) or a map in maps"
                        .into(),
                ));
            }
        },
    };
    if pair.is_empty() || pair.len() > 2 {
        return Err(cx.err(
            line,
            format!(
                "axes = {pair:?}: give two range axes of the grid (a map refinement) or one (a 1-D bisection); axes are: {}",
                axis_list(plan)
            ),
        ));
    }
    Ok(pair)
}

/// The sweep's axes, for messages.
fn axis_list(plan: &Plan) -> String {
    plan.axes
        .iter()
        .map(|a| a.param)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The plan indices and level-0 point counts of the refine axes: range axes of the grid with
/// `steps >= 2`, all different.
fn range_axes(
    plan: &Plan,
    pair: &[String],
    cx: &Ctx,
    line: usize,
) -> Result<([usize; 2], [u64; 2]), Error> {
    let mut idx = [0usize; 2];
    let mut n0 = [0u64; 2];
    for (k, name) in pair.iter().enumerate() {
        (idx[k], n0[k]) = range_axis(plan, name, cx, line)?;
    }
    if idx[0] == idx[1] {
        return Err(cx.err(line, format!("axes: \"{}\" named twice", pair[0])));
    }
    Ok((idx, n0))
}

/// The plan index and level-0 point count of refine axis `name`: a range axis of the grid
/// with `steps >= 2`.
fn range_axis(plan: &Plan, name: &str, cx: &Ctx, line: usize) -> Result<(usize, u64), Error> {
    let Some(a) = plan.axis_of(name) else {
        return Err(cx.err(
            line,
            format!(
                "axes: \"{name}\" is not an axis of this sweep; axes are: {}",
                axis_list(plan)
            ),
        ));
    };
    match plan.axes[a].axis {
        Axis::Range { steps, .. } if steps >= 2 => Ok((a, steps)),
        Axis::Range { .. } => Err(cx.err(
            line,
            format!("axes: \"{name}\" has one point; a refine axis needs range.steps >= 2"),
        )),
        _ => Err(cx.err(
            line,
            format!(
                "axes: \"{name}\" is not a range axis (values or random); refine axes need range = {{ start, stop, steps }}"
            ),
        )),
    }
}

/// Finest-grid points per refine axis, `(n0 − 1)·2^levels + 1`, which must fit in u32.
fn fine_grid(
    levels: u32,
    pair: &[String],
    n0: [u64; 2],
    cx: &Ctx,
    line: usize,
) -> Result<[u32; 2], Error> {
    if levels > 31 {
        return Err(cx.err(
            line,
            format!(
                "levels = {levels}: the finest-grid indices must fit in u32; allowed are 0..=31 and (steps - 1) * 2^levels + 1 <= {}",
                u32::MAX
            ),
        ));
    }
    let mut fine = [0u32; 2];
    for k in 0..2 {
        let f = (n0[k] - 1)
            .checked_mul(1u64 << levels)
            .and_then(|x| x.checked_add(1))
            .filter(|&x| x <= u32::MAX as u64);
        let Some(f) = f else {
            return Err(cx.err(
                line,
                format!(
                    "levels = {levels}: axis {} of {} points refines to more than u32::MAX ({}) finest-grid points; use fewer levels",
                    pair[k],
                    n0[k],
                    u32::MAX
                ),
            ));
        };
        fine[k] = f as u32;
    }
    Ok(fine)
}

/// The criteria of `on`: at least one, none twice.
fn criteria(
    plan: &Plan,
    raw: &[Spanned<RawCriterion>],
    cx: &Ctx,
    line: usize,
) -> Result<Vec<Criterion>, Error> {
    if raw.is_empty() {
        return Err(cx.err(
            line,
            "on = []: give at least one criterion: \"outcome\" or { metric = \"COLUMN\", threshold = X }".into(),
        ));
    }
    let mut on = Vec::new();
    for c in raw {
        let cl = cx.line_of(c.span().start);
        let crit = criterion(plan, c.get_ref(), cx, cl)?;
        if on.contains(&crit) {
            return Err(cx.err(cl, format!("on: \"{}\" given twice", crit.name())));
        }
        on.push(crit);
    }
    Ok(on)
}

/// The `cases.csv` columns a threshold may be put on.
pub(super) fn numeric_columns() -> Vec<&'static str> {
    columns::header()
        .iter()
        .copied()
        .filter(|h| !TEXT_COLUMNS.contains(h) && *h != "case_id")
        .collect()
}

/// One criterion of `on` (at line `cl`).
fn criterion(plan: &Plan, c: &RawCriterion, cx: &Ctx, cl: usize) -> Result<Criterion, Error> {
    match c {
        RawCriterion::Name(n) if n == "outcome" => Ok(Criterion::Outcome),
        RawCriterion::Name(n) => Err(cx.err(
            cl,
            format!(
                "on: \"{n}\": allowed are \"outcome\" or {{ metric = \"COLUMN\", threshold = X }} on a numeric cases.csv column"
            ),
        )),
        RawCriterion::Threshold(ThresholdKeys { metric, threshold }) => {
            threshold_criterion(metric, *threshold, plan.linear, plan.speed_range.is_some())
                .map_err(|why| cx.err(cl, format!("on: metric = \"{metric}\": {why}")))
        }
    }
}

/// The criterion `metric` crosses `threshold`: a numeric `cases.csv` column (a linear-analysis
/// one only when `linear`, a `worst_*` one only with a `speed_range`), a finite threshold. The error says what is wrong and allowed.
pub fn threshold_criterion(
    metric: &str,
    threshold: f64,
    linear: bool,
    speed_range: bool,
) -> Result<Criterion, String> {
    let numeric = numeric_columns();
    let Some(col) = columns::header().iter().position(|h| *h == metric) else {
        return Err(format!(
            "not a cases.csv column; numeric columns are: {}",
            numeric.join(", ")
        ));
    };
    if metric == "case_id" {
        return Err(format!(
            "the case number is no criterion; numeric columns are: {}",
            numeric.join(", ")
        ));
    }
    if !numeric.contains(&metric) {
        return Err(format!(
            "a text column takes no threshold (use \"outcome\" for the outcome); numeric columns are: {}",
            numeric.join(", ")
        ));
    }
    if model::analysis::linear::LINEAR_NAMES.contains(&metric) && !linear {
        return Err(
            "a linear-analysis column, but the sweep sets linear = false (the column would be NaN); set linear = true"
                .into(),
        );
    }
    if metric.starts_with("worst_") && !speed_range {
        return Err(
            "a speed-range column, but the sweep has no linear_speed_range (the column would be NaN); set linear_speed_range"
                .into(),
        );
    }
    if !threshold.is_finite() {
        return Err("threshold must be finite".into());
    }
    Ok(Criterion::Threshold {
        metric: metric.to_string(),
        col,
        threshold,
    })
}

/// The budget must cover the dense grid down to `min_level` (run whatever the corners say)
/// and, for every level above it, at least one refined cell (5 new points) per slice.
fn check_budget(r: &Refine, cx: &Ctx, line: usize) -> Result<(), Error> {
    let dense = r.dense_at(r.levels);
    let need = r.dense_at(r.min_level) + 5 * (r.levels - r.min_level) as u64 * r.slices;
    let need = need.min(dense);
    if r.budget < need {
        return Err(cx.err(
            line,
            format!(
                "levels = {}, min_level = {}: need at least {need} cases (the dense grid at min_level, {} cases, and 5 per slice for each further level), over budget = {}; raise budget or lower levels/min_level",
                r.levels,
                r.min_level,
                r.dense_at(r.min_level),
                r.budget
            ),
        ));
    }
    Ok(())
}

/// A checked `[refine]` table: a map refinement (two axes) or a 1-D bisection (one axis).
#[derive(Debug, Clone, PartialEq)]
pub enum Table {
    /// Two axes: adaptive refinement of the map.
    Map(Refine),
    /// One axis: bisection of the boundary on every line.
    Line(Bisect),
}

impl Table {
    /// What its shards own: slices of a map refinement, lines of a 1-D one.
    pub(crate) fn shard_units(&self) -> Units {
        match self {
            Table::Map(r) => grid::slice_units(r),
            Table::Line(b) => line::line_units(b),
        }
    }

    /// The fingerprint and case count that every shard's `state.json` of this refinement of
    /// `sweep_text` records ([`folder::state`]): the cases run are not known before, so the
    /// count is the most the refinement can run.
    pub(crate) fn run_identity(&self, sweep_text: &str) -> (String, u64) {
        let (header, n) = match self {
            Table::Map(r) => (header(), r.dense_at(r.levels)),
            Table::Line(b) => (line::header(), b.lines.max_cases()),
        };
        (folder::fingerprint(&header.join(","), sweep_text), n)
    }

    /// `merge` of the shards of this refinement of `plan` (their rows in `shards`, checked by
    /// the caller) into `out` (a fresh folder, locked): the unsharded run replayed over all
    /// units, every row taken from the shard owning its line or slice and renumbered, so
    /// `cases.csv`, `cases.sum`, `state.json`, the boundaries, the map and `summary.json` (but
    /// `timing`, set to `timing`) are the unsharded run's; returns the sweep summary.
    /// `sweep`: the sweep file as given and its text; `info`: the path that ran the shards.
    /// A map's picture is the caller's to draw (from the merged folder).
    pub fn merge(
        &self,
        plan: &Plan,
        sweep: (&str, &str),
        info: &BackendInfo,
        shards: ShardRows,
        out: &std::path::Path,
        timing: Timing,
    ) -> Result<Summary, Error> {
        match self {
            Table::Map(r) => {
                let m = grid::MapMode::new(plan, r);
                mode::merge(&m, sweep, info, shards, out, timing)
            }
            Table::Line(b) => {
                let m = line::LineMode::new(plan, b);
                mode::merge(&m, sweep, info, shards, out, timing)
            }
        }
    }
}

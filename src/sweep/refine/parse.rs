//! Reading and checking the `[refine]` table ([`parse`]): every error names the file, the
//! key, its line and what is allowed, and comes before anything is written.

use super::{Criterion, MAX_FINE_POINTS, Refine, TEXT_COLUMNS};
use crate::error::Error;
use crate::sweep::columns;
use crate::sweep::plan::{Axis, Combine, Plan};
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
    levels: u32,
    #[serde(default)]
    min_level: u32,
    #[serde(default)]
    budget: Option<u64>,
    on: Vec<Spanned<RawCriterion>>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawCriterion {
    Name(String),
    Threshold { metric: String, threshold: f64 },
}

/// Where errors point: the sweep file and its text.
struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Ctx<'_> {
    fn err(&self, line: usize, msg: String) -> Error {
        Error::SweepFile {
            path: self.path.to_path_buf(),
            msg: format!("line {line}: [refine] {msg}"),
        }
    }

    fn line_of(&self, at: usize) -> usize {
        crate::sweep::file::line_of(self.text, at)
    }
}

/// Reads and checks the `[refine]` table of sweep-file `text` (already parsed into `plan`);
/// `None` when there is none. Every error names the file, the key, its line and what is
/// allowed.
pub fn parse(plan: &Plan, path: &Path, text: &str) -> Result<Option<Refine>, Error> {
    let cx = Ctx { path, text };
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
    let pair = axis_names(plan, r, &cx, line)?;
    let (idx, n0) = range_axes(plan, &pair, &cx, line)?;
    let fine = fine_grid(r.levels, &pair, n0, &cx, line)?;
    let others: Vec<usize> = (0..plan.axes.len()).filter(|a| !idx.contains(a)).collect();
    let slices: u64 = others.iter().map(|&a| plan.axes[a].axis.len()).product();
    let fine_points = (fine[0] as u64)
        .checked_mul(fine[1] as u64)
        .and_then(|x| x.checked_mul(slices));
    if fine_points.is_none_or(|x| x > MAX_FINE_POINTS) {
        return Err(cx.err(
            line,
            format!(
                "levels = {}: the finest grid ({} x {} points, {slices} slices) is over {MAX_FINE_POINTS} points, the most the map file holds; use fewer levels or level-0 points",
                r.levels, fine[0], fine[1]
            ),
        ));
    }
    if r.min_level > r.levels {
        return Err(cx.err(
            line,
            format!(
                "min_level = {}: must be <= levels ({})",
                r.min_level, r.levels
            ),
        ));
    }
    let on = criteria(plan, &r.on, &cx, line)?;
    let mut refine = Refine {
        axes: (idx[0], idx[1]),
        levels: r.levels,
        min_level: r.min_level,
        budget: 0,
        on,
        n0: (n0[0], n0[1]),
        fine: (fine[0], fine[1]),
        others,
        slices,
    };
    refine.budget = r.budget.unwrap_or(refine.dense_at(r.levels));
    check_budget(&refine, &cx, line)?;
    Ok(Some(refine))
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
    if pair.len() != 2 {
        return Err(cx.err(
            line,
            format!(
                "axes = {pair:?}: give two range axes of the grid (1-D bisection is not implemented); axes are: {}",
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
    let names = axis_list(plan);
    let mut idx = [0usize; 2];
    let mut n0 = [0u64; 2];
    for (k, name) in pair.iter().enumerate() {
        let Some(a) = plan.axis_of(name) else {
            return Err(cx.err(
                line,
                format!("axes: \"{name}\" is not an axis of this sweep; axes are: {names}"),
            ));
        };
        match plan.axes[a].axis {
            Axis::Range { steps, .. } if steps >= 2 => n0[k] = steps,
            Axis::Range { .. } => {
                return Err(cx.err(
                    line,
                    format!("axes: \"{name}\" has one point; a refine axis needs range.steps >= 2"),
                ));
            }
            _ => {
                return Err(cx.err(
                    line,
                    format!(
                        "axes: \"{name}\" is not a range axis (values or random); refine axes need range = {{ start, stop, steps }}"
                    ),
                ));
            }
        }
        idx[k] = a;
    }
    if idx[0] == idx[1] {
        return Err(cx.err(line, format!("axes: \"{}\" named twice", pair[0])));
    }
    Ok((idx, n0))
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
    let header = columns::header();
    let numeric = numeric_columns();
    match c {
        RawCriterion::Name(n) if n == "outcome" => Ok(Criterion::Outcome),
        RawCriterion::Name(n) => Err(cx.err(
            cl,
            format!(
                "on: \"{n}\": allowed are \"outcome\" or {{ metric = \"COLUMN\", threshold = X }} on a numeric cases.csv column"
            ),
        )),
        RawCriterion::Threshold { metric, threshold } => {
            let Some(col) = header.iter().position(|h| h == metric) else {
                return Err(cx.err(
                    cl,
                    format!(
                        "on: metric = \"{metric}\": not a cases.csv column; numeric columns are: {}",
                        numeric.join(", ")
                    ),
                ));
            };
            if !numeric.contains(&metric.as_str()) {
                return Err(cx.err(
                    cl,
                    format!(
                        "on: metric = \"{metric}\": a text column takes no threshold (use \"outcome\" for the outcome); numeric columns are: {}",
                        numeric.join(", ")
                    ),
                ));
            }
            if crate::analysis::linear::LINEAR_NAMES.contains(&metric.as_str()) && !plan.linear {
                return Err(cx.err(
                    cl,
                    format!(
                        "on: metric = \"{metric}\": a linear-analysis column, but the sweep sets linear = false (the column would be NaN); set linear = true"
                    ),
                ));
            }
            if !threshold.is_finite() {
                return Err(cx.err(
                    cl,
                    format!("on: metric = \"{metric}\": threshold must be finite"),
                ));
            }
            Ok(Criterion::Threshold {
                metric: metric.clone(),
                col,
                threshold: *threshold,
            })
        }
    }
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

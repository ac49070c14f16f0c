//! Adaptive refinement of a stability map (issue 11): the `[refine]` table of a grid sweep.
//!
//! ```toml
//! [refine]
//! axes = ["p_a_per_m", "d_as_per_m"]   # two range axes of the grid (default: the first map)
//! levels = 4                            # each level halves the cell size
//! min_level = 1                         # refine every cell down to this level (default 0)
//! budget = 3000                         # most cases in all (default: the dense finest grid)
//! on = ["outcome", { metric = "max_re_eig_per_s", threshold = 0.0 }]
//! ```
//!
//! Grids. A level-0 axis of `n` points (the `[[axis]]` range) becomes `n_L = (n − 1)·2^L + 1`
//! points at the finest level L; a point is named by its finest-grid indices `(i, j)`, and its
//! value is point `i` of the same range with `n_L` steps, so the level-0 points are exactly the
//! axis's own values (`i·2^L / ((n−1)·2^L)` rounds as `i/(n−1)`) and a refined point is exactly
//! the point of a dense sweep with `n_L` steps. Every other axis of the grid gives an
//! independent slice (its values in grid order, last axis fastest), refined on its own.
//!
//! Cells. A cell of level l has corners `(i, j)`, `(i+h, j)`, `(i, j+h)`, `(i+h, j+h)` with
//! `h = 2^(L−l)`. A cell of level l < L is split into its four children when `l < min_level`
//! or when the points run on its boundary (the corners, and the points a refined neighbour ran
//! on its edges) disagree on any criterion:
//! - `"outcome"`: the outcomes are not all equal;
//! - `{ metric, threshold }`: not all values are on the same side (`value >= threshold`), NaN
//!   counting as a third side.
//!
//! Batches. Batch 0 is the level-0 grid. After each batch, the cells kept so far are checked
//! again (a neighbour's new point on an edge may disagree: a "hanging node") and reopened
//! ones join the children of the last batch; the new points of every cell split (the corners
//! of its children not yet run) are sorted by (slice, i, j), deduplicated, and run as ONE
//! batch through the backend (in chunks of the sweep's chunk size, so a GPU gets whole
//! batches); `cases.csv` gets their rows in that order. When a batch would take the run past
//! `budget`, it is not run (`budget_exhausted` in summary.json) and its cells stay leaves. The
//! run is a pure function of the sweep file: same cases, same order, same bytes, whatever the
//! backend's threads or the chunk size.
//!
//! Outputs (folder contract of a refined sweep):
//! - `cases.csv`: every case run, case_id in run order, the usual columns, then [`COLUMNS`]:
//!   `level` ([`point_level`]), `fine_i`, `fine_j` (finest-grid indices along the first and
//!   second refine axis);
//! - `map_<p1>__<p2>.csv`: every finest-grid point (the other axes' values first when there are
//!   slices, then p1 varying slowest): p1, p2, `outcome` and the metrics as written in
//!   `cases.csv`, the columns of the threshold criteria that are not metrics, then `source` (`computed`, or `inherited`: from the nearest corner of the
//!   smallest cell, a leaf, that encloses it; ties go to the lower index) and `source_case`;
//! - `boundary_<p1>__<p2>__<criterion>.csv`: per slice, the marching-squares polylines
//!   ([`crate::plot::contour::marching_squares`]) on the finest grid (computed and inherited
//!   values) of the column at `level` = its threshold, or for `outcome` of the outcome's
//!   rank (stable 0, unsettled 1, diverged 2, touchdown 3) at levels 0.5, 1.5 and 2.5, in
//!   axis units: `level,polyline,point,p1,p2` (the other axes' values first with slices);
//! - `summary.json`: the sweep summary plus `refine`: cases and cells split per level, cases
//!   per batch, the dense finest grid's case count and the fraction of it that ran;
//! - `map_<p1>__<p2>.png`/`.svg` (one slice: the map picture with the computed points marked
//!   and the boundaries drawn).
//!
//! Not done (refused with exit 2): `--resume` and `--shard` of a refined sweep, and 1-D
//! bisection (`[refine]` on one axis).

use super::columns::{self, join};
use super::engine::{Counts, Fnv, Summary, Timing};
use super::params::{self, Value};
use super::plan::{Axis, Combine, Plan};
use crate::analysis::linear::{IsoZones, LinearResult, analyse};
use crate::backend::Backend;
use crate::case::{Case, CaseParams};
use crate::error::Error;
use crate::metrics::{METRIC_NAMES, Outcome};
use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Columns a refined sweep appends to every `cases.csv` row, after all the others.
pub const COLUMNS: [&str; 3] = ["level", "fine_i", "fine_j"];

/// `cases.csv` columns that hold text, not numbers (no threshold on them).
pub const TEXT_COLUMNS: [&str; 4] = ["scenario", "material", "outcome", "iso_zone"];

/// The most finest-grid points over all slices (the map file has one row each).
pub const MAX_FINE_POINTS: u64 = 1 << 24;

/// One refinement criterion.
#[derive(Debug, Clone, PartialEq)]
pub enum Criterion {
    /// The outcome changes.
    Outcome,
    /// A numeric `cases.csv` column crosses a threshold.
    Threshold {
        /// Column name.
        metric: String,
        /// Its index in [`columns::header`].
        col: usize,
        /// The threshold.
        threshold: f64,
    },
}

impl Criterion {
    /// `outcome` or the column name (file names, summary).
    pub fn name(&self) -> &str {
        match self {
            Criterion::Outcome => "outcome",
            Criterion::Threshold { metric, .. } => metric,
        }
    }

    /// The class of a point: equal classes at a cell's corners mean agreement.
    fn class(&self, p: &Done) -> u8 {
        match self {
            Criterion::Outcome => super::map::rank(p.outcome),
            Criterion::Threshold { col, threshold, .. } => {
                let v = p.num(*col);
                if v.is_nan() {
                    2
                } else {
                    (v >= *threshold) as u8
                }
            }
        }
    }

    /// The contoured field at a point: the outcome's rank (stable 0, unsettled 1, diverged 2,
    /// touchdown 3), or the column's value.
    fn field(&self, p: &Done) -> f64 {
        match self {
            Criterion::Outcome => super::map::rank(p.outcome) as f64,
            Criterion::Threshold { col, .. } => p.num(*col),
        }
    }

    /// The boundaries in [`Self::field`] with their names: for the outcome, rank 0.5 (stable
    /// | worse), 1.5 (stable or unsettled | diverged or touchdown) and 2.5 (touchdown |
    /// better); else the threshold.
    pub fn levels(&self) -> Vec<(f64, String)> {
        match self {
            Criterion::Outcome => vec![
                (0.5, "stable / not stable".into()),
                (1.5, "stable or unsettled / diverged or touchdown".into()),
                (2.5, "touchdown / not touchdown".into()),
            ],
            Criterion::Threshold {
                metric, threshold, ..
            } => vec![(*threshold, format!("{metric} = {threshold}"))],
        }
    }
}

/// A checked `[refine]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Refine {
    /// The two refine axes (plan axis indices): p1, p2.
    pub axes: (usize, usize),
    /// Finest level L.
    pub levels: u32,
    /// Every cell is split down to this level.
    pub min_level: u32,
    /// Most cases in all.
    pub budget: u64,
    /// Criteria.
    pub on: Vec<Criterion>,
    /// Level-0 points per refine axis.
    pub n0: (u64, u64),
    /// Finest-grid points per refine axis.
    pub fine: (u32, u32),
    /// The other axes (plan indices), whose grid gives the slices.
    pub others: Vec<usize>,
    /// Number of slices.
    pub slices: u64,
}

impl Refine {
    /// Points of the dense grid at level `l`, all slices.
    pub fn dense_at(&self, l: u32) -> u64 {
        let k = 1u64 << l;
        ((self.n0.0 - 1) * k + 1) * ((self.n0.1 - 1) * k + 1) * self.slices
    }

    /// The finest-grid axis of refine axis `a` (0 or 1).
    pub fn fine_axis(&self, plan: &Plan, a: usize) -> Axis {
        let (ax, n) = if a == 0 {
            (self.axes.0, self.fine.0)
        } else {
            (self.axes.1, self.fine.1)
        };
        match plan.axes[ax].axis {
            Axis::Range {
                start, stop, log, ..
            } => Axis::Range {
                start,
                stop,
                steps: n as u64,
                log,
            },
            _ => unreachable!("checked: a range axis"),
        }
    }
}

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

/// Reads and checks the `[refine]` table of sweep-file `text` (already parsed into `plan`);
/// `None` when there is none. Every error names the file, the key, its line and what is
/// allowed.
pub fn parse(plan: &Plan, path: &Path, text: &str) -> Result<Option<Refine>, Error> {
    let err = |line: usize, msg: String| Error::SweepFile {
        path: path.to_path_buf(),
        msg: format!("line {line}: [refine] {msg}"),
    };
    let doc: Doc = toml::from_str(text).map_err(|e| {
        let l = e
            .span()
            .map(|s| super::file::line_of(text, s.start))
            .unwrap_or(0);
        err(l, e.message().trim().to_string())
    })?;
    let Some(raw) = doc.refine else {
        return Ok(None);
    };
    let line = super::file::line_of(text, raw.span().start);
    let r = raw.get_ref();
    if plan.combine != Combine::Grid {
        return Err(err(
            line,
            format!(
                "needs combine = \"grid\" (combine is \"{}\")",
                plan.combine.name()
            ),
        ));
    }
    let names = plan
        .axes
        .iter()
        .map(|a| a.param)
        .collect::<Vec<_>>()
        .join(", ");
    let pair: Vec<String> = match &r.axes {
        Some(a) => a.clone(),
        None => match plan.maps.first() {
            Some(&(a1, a2)) => vec![
                plan.axes[a1].param.to_string(),
                plan.axes[a2].param.to_string(),
            ],
            None => {
                return Err(err(
                    line,
                    "needs axes = [\"P1\", \"P2\"] (two range axes of the grid) or a map in maps"
                        .into(),
                ));
            }
        },
    };
    if pair.len() != 2 {
        return Err(err(
            line,
            format!(
                "axes = {pair:?}: give two range axes of the grid (1-D bisection is not implemented); axes are: {names}"
            ),
        ));
    }
    let mut idx = [0usize; 2];
    let mut n0 = [0u64; 2];
    for (k, name) in pair.iter().enumerate() {
        let Some(a) = plan.axis_of(name) else {
            return Err(err(
                line,
                format!("axes: \"{name}\" is not an axis of this sweep; axes are: {names}"),
            ));
        };
        match plan.axes[a].axis {
            Axis::Range { steps, .. } if steps >= 2 => n0[k] = steps,
            Axis::Range { .. } => {
                return Err(err(
                    line,
                    format!("axes: \"{name}\" has one point; a refine axis needs range.steps >= 2"),
                ));
            }
            _ => {
                return Err(err(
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
        return Err(err(line, format!("axes: \"{}\" named twice", pair[0])));
    }
    if r.levels > 31 {
        return Err(err(
            line,
            format!(
                "levels = {}: the finest-grid indices must fit in u32; allowed are 0..=31 and (steps - 1) * 2^levels + 1 <= {}",
                r.levels,
                u32::MAX
            ),
        ));
    }
    let mut fine = [0u32; 2];
    for k in 0..2 {
        let f = (n0[k] - 1)
            .checked_mul(1u64 << r.levels)
            .and_then(|x| x.checked_add(1))
            .filter(|&x| x <= u32::MAX as u64);
        let Some(f) = f else {
            return Err(err(
                line,
                format!(
                    "levels = {}: axis {} of {} points refines to more than u32::MAX ({}) finest-grid points; use fewer levels",
                    r.levels,
                    pair[k],
                    n0[k],
                    u32::MAX
                ),
            ));
        };
        fine[k] = f as u32;
    }
    let others: Vec<usize> = (0..plan.axes.len()).filter(|a| !idx.contains(a)).collect();
    let slices: u64 = others.iter().map(|&a| plan.axes[a].axis.len()).product();
    let fine_points = (fine[0] as u64)
        .checked_mul(fine[1] as u64)
        .and_then(|x| x.checked_mul(slices));
    if fine_points.is_none_or(|x| x > MAX_FINE_POINTS) {
        return Err(err(
            line,
            format!(
                "levels = {}: the finest grid ({} x {} points, {slices} slices) is over {MAX_FINE_POINTS} points, the most the map file holds; use fewer levels or level-0 points",
                r.levels, fine[0], fine[1]
            ),
        ));
    }
    if r.min_level > r.levels {
        return Err(err(
            line,
            format!(
                "min_level = {}: must be <= levels ({})",
                r.min_level, r.levels
            ),
        ));
    }
    if r.on.is_empty() {
        return Err(err(
            line,
            "on = []: give at least one criterion: \"outcome\" or { metric = \"COLUMN\", threshold = X }".into(),
        ));
    }
    let header = columns::header();
    let numeric: Vec<&str> = header
        .iter()
        .copied()
        .filter(|h| !TEXT_COLUMNS.contains(h) && *h != "case_id")
        .collect();
    let mut on = Vec::new();
    for c in &r.on {
        let cl = super::file::line_of(text, c.span().start);
        let crit = match c.get_ref() {
            RawCriterion::Name(n) if n == "outcome" => Criterion::Outcome,
            RawCriterion::Name(n) => {
                return Err(err(
                    cl,
                    format!(
                        "on: \"{n}\": allowed are \"outcome\" or {{ metric = \"COLUMN\", threshold = X }} on a numeric cases.csv column"
                    ),
                ));
            }
            RawCriterion::Threshold { metric, threshold } => {
                let Some(col) = header.iter().position(|h| h == metric) else {
                    return Err(err(
                        cl,
                        format!(
                            "on: metric = \"{metric}\": not a cases.csv column; numeric columns are: {}",
                            numeric.join(", ")
                        ),
                    ));
                };
                if !numeric.contains(&metric.as_str()) {
                    return Err(err(
                        cl,
                        format!(
                            "on: metric = \"{metric}\": a text column takes no threshold (use \"outcome\" for the outcome); numeric columns are: {}",
                            numeric.join(", ")
                        ),
                    ));
                }
                if crate::analysis::linear::LINEAR_NAMES.contains(&metric.as_str()) && !plan.linear
                {
                    return Err(err(
                        cl,
                        format!(
                            "on: metric = \"{metric}\": a linear-analysis column, but the sweep sets linear = false (the column would be NaN); set linear = true"
                        ),
                    ));
                }
                if !threshold.is_finite() {
                    return Err(err(
                        cl,
                        format!("on: metric = \"{metric}\": threshold must be finite"),
                    ));
                }
                Criterion::Threshold {
                    metric: metric.clone(),
                    col,
                    threshold: *threshold,
                }
            }
        };
        if on.contains(&crit) {
            return Err(err(cl, format!("on: \"{}\" given twice", crit.name())));
        }
        on.push(crit);
    }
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
    let dense = refine.dense_at(r.levels);
    refine.budget = r.budget.unwrap_or(dense);
    // The dense grid down to min_level is run whatever the corners say, and every level
    // above it refines at least one cell (5 new points).
    let need = refine.dense_at(r.min_level) + 5 * (r.levels - r.min_level) as u64 * slices;
    let need = need.min(dense);
    if refine.budget < need {
        return Err(err(
            line,
            format!(
                "levels = {}, min_level = {}: need at least {need} cases (the dense grid at min_level, {} cases, and 5 per slice for each further level), over budget = {}; raise budget or lower levels/min_level",
                r.levels,
                r.min_level,
                refine.dense_at(r.min_level),
                refine.budget
            ),
        ));
    }
    Ok(Some(refine))
}

/// A finest-grid point of one slice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Point {
    /// Slice (grid index over the other axes).
    pub slice: u64,
    /// Index along p1.
    pub i: u32,
    /// Index along p2.
    pub j: u32,
}

/// A cell: its side `h` in finest-grid steps and its lower corner.
type Square = (u32, Point);

/// A point that ran.
#[derive(Debug, Clone)]
struct Done {
    case_id: u64,
    outcome: Outcome,
    /// The whole `cases.csv` row as written.
    fields: Vec<String>,
}

impl Done {
    fn num(&self, col: usize) -> f64 {
        self.fields[col].parse().unwrap_or(f64::NAN)
    }
}

/// The parameters of point `pt`.
fn point_params(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    pt: Point,
) -> Result<CaseParams, String> {
    let mut p = plan.base.clone();
    let mut rest = pt.slice;
    for &a in r.others.iter().rev() {
        let len = plan.axes[a].axis.len();
        params::set_param(
            &mut p,
            plan.axes[a].param,
            plan.axes[a].axis.value(rest % len),
        )?;
        rest /= len;
    }
    params::set_param(&mut p, plan.axes[r.axes.0].param, fine.0.value(pt.i as u64))?;
    params::set_param(&mut p, plan.axes[r.axes.1].param, fine.1.value(pt.j as u64))?;
    Ok(p)
}

fn resolve_point(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    pt: Point,
) -> Result<(CaseParams, Case), Error> {
    let describe = || {
        let v = |a: &Axis, k: u32| match a.value(k as u64) {
            Value::Num(x) => crate::util::fmt_f64(x),
            Value::Material(m) => m.name().to_string(),
        };
        format!(
            "slice {}, {} = {}, {} = {}",
            pt.slice,
            plan.axes[r.axes.0].param,
            v(&fine.0, pt.i),
            plan.axes[r.axes.1].param,
            v(&fine.1, pt.j)
        )
    };
    let p = point_params(plan, r, fine, pt).map_err(|m| Error::SweepFile {
        path: plan.path.clone(),
        msg: format!("[refine] point ({}): {m}", describe()),
    })?;
    let c = p.resolve().map_err(|e| Error::SweepFile {
        path: plan.path.clone(),
        msg: format!(
            "[refine] point ({}) of the finest grid: {e}; every finest-grid point must be a valid case",
            describe()
        ),
    })?;
    Ok((p, c))
}

/// Resolves every finest-grid point (in parallel) so that a bad case is refused before
/// anything is written.
pub fn validate(plan: &Plan, r: &Refine) -> Result<(), Error> {
    use rayon::prelude::*;
    let fine = (r.fine_axis(plan, 0), r.fine_axis(plan, 1));
    let per_slice = r.fine.0 as u64 * r.fine.1 as u64;
    (0..r.slices * per_slice).into_par_iter().try_for_each(|k| {
        let pt = Point {
            slice: k / per_slice,
            i: ((k % per_slice) / r.fine.1 as u64) as u32,
            j: (k % r.fine.1 as u64) as u32,
        };
        resolve_point(plan, r, &fine, pt).map(|_| ())
    })
}

/// Per-level numbers of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Level {
    /// The level.
    pub level: u32,
    /// Cases run of points of this level.
    pub cases: u64,
    /// Cells of this level split into children.
    pub cells_split: u64,
    /// Cells of this level kept as leaves (not split).
    pub cells_kept: u64,
}

/// The `refine` object of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefineReport {
    /// The two refine axes.
    pub axes: [String; 2],
    /// Finest level.
    pub levels: u32,
    /// Minimum level.
    pub min_level: u32,
    /// Budget (cases).
    pub budget: u64,
    /// Criteria.
    pub on: Vec<String>,
    /// Level-0 points per axis.
    pub level0_grid: [u64; 2],
    /// Finest-grid points per axis.
    pub finest_grid: [u32; 2],
    /// Slices (other axes' grid).
    pub slices: u64,
    /// Per level (a point's level: the coarsest level whose grid holds it).
    pub per_level: Vec<Level>,
    /// Cases per batch (one backend run each, in order): batch 0 is level 0, batch k mostly
    /// level k, with the points of leaves reopened because a neighbour's point on their edge
    /// disagrees.
    pub batches: Vec<u64>,
    /// Cases run in all.
    pub cases_run: u64,
    /// Cases of the dense finest grid (all slices).
    pub dense_cases: u64,
    /// cases_run / dense_cases.
    pub fraction_of_dense: f64,
    /// Whether a level was left out because it would pass the budget.
    pub budget_exhausted: bool,
    /// Boundary files written.
    pub boundaries: Vec<String>,
}

/// `summary.json` of a refined sweep: the usual summary and `refine`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefineSummary {
    /// The sweep summary (`n_cases`: cases run; `maps`: the finest-resolution map file).
    #[serde(flatten)]
    pub summary: Summary,
    /// The refinement.
    pub refine: RefineReport,
}

/// Options of a refined run.
#[derive(Debug, Clone)]
pub struct RefineOptions {
    /// Output folder (missing or empty).
    pub out: PathBuf,
    /// The sweep file as given.
    pub sweep_file: String,
    /// Its text (copied to `sweep.toml`).
    pub sweep_text: String,
    /// Cases per backend call.
    pub chunk: usize,
    /// No progress lines.
    pub quiet: bool,
    /// Draw the map picture (one slice only).
    pub picture: bool,
}

/// The state of a refinement: every point run.
struct Run<'a> {
    plan: &'a Plan,
    r: &'a Refine,
    fine: (Axis, Axis),
    done: BTreeMap<Point, Done>,
    next_id: u64,
    file: std::io::BufWriter<std::fs::File>,
    cases_path: PathBuf,
    hash: Fnv,
    counts: Counts,
    steps: u64,
}

impl Run<'_> {
    /// Runs `points` (sorted, new) as one batch of level `level`.
    fn batch(
        &mut self,
        backend: &dyn Backend,
        points: &[Point],
        chunk: usize,
        pool: &rayon::ThreadPool,
    ) -> Result<(), Error> {
        let outcome_col = columns::header()
            .iter()
            .position(|h| *h == "outcome")
            .expect("outcome column");
        for part in points.chunks(chunk.max(1)) {
            let mut ps = Vec::with_capacity(part.len());
            let mut cs = Vec::with_capacity(part.len());
            for &pt in part {
                let (p, c) = resolve_point(self.plan, self.r, &self.fine, pt)?;
                self.steps += c.n_steps as u64;
                ps.push(p);
                cs.push(c);
            }
            let metrics = backend.run(&cs, &|_| {})?;
            if metrics.len() != cs.len() {
                return Err(Error::Gpu(format!(
                    "backend returned {} results for {} cases",
                    metrics.len(),
                    cs.len()
                )));
            }
            let linear: Vec<Option<LinearResult>> = if self.plan.linear {
                use rayon::prelude::*;
                pool.install(|| {
                    cs.par_iter()
                        .map(|c| Some(analyse(c, &IsoZones::default())))
                        .collect()
                })
            } else {
                vec![None; cs.len()]
            };
            let mut text = String::with_capacity(part.len() * 500);
            for (n, &pt) in part.iter().enumerate() {
                let id = self.next_id;
                self.next_id += 1;
                let mut f = columns::row(id, &ps[n], &cs[n], &metrics[n], linear[n].as_ref());
                f.push((COLUMNS[0], point_level(self.r.levels, pt).to_string()));
                f.push((COLUMNS[1], pt.i.to_string()));
                f.push((COLUMNS[2], pt.j.to_string()));
                let line = join(&f);
                self.hash.write(line.as_bytes());
                self.hash.write(b"\n");
                text.push_str(&line);
                text.push('\n');
                let fields: Vec<String> = f.into_iter().map(|(_, v)| v).collect();
                let outcome = Outcome::parse(&fields[outcome_col]).ok_or_else(|| {
                    Error::Gpu(format!(
                        "case {id}: unknown outcome {}",
                        fields[outcome_col]
                    ))
                })?;
                self.counts_add(outcome);
                self.done.insert(
                    pt,
                    Done {
                        case_id: id,
                        outcome,
                        fields,
                    },
                );
            }
            self.file
                .write_all(text.as_bytes())
                .map_err(|e| Error::io(&self.cases_path, e))?;
            self.file
                .flush()
                .map_err(|e| Error::io(&self.cases_path, e))?;
        }
        Ok(())
    }

    fn counts_add(&mut self, o: Outcome) {
        match o {
            Outcome::Stable => self.counts.stable += 1,
            Outcome::Unsettled => self.counts.unsettled += 1,
            Outcome::Diverged => self.counts.diverged += 1,
            Outcome::Touchdown => self.counts.touchdown += 1,
        }
    }

    /// Whether the points run on the boundary of the cell at `c` with side `h` (its corners,
    /// and the points at multiples of `step` along its edges that neighbours' refinement ran)
    /// disagree on any criterion.
    fn disagree(&self, c: Point, h: u32, step: u32) -> bool {
        let at = |di: u32, dj: u32| {
            self.done.get(&Point {
                slice: c.slice,
                i: c.i + di,
                j: c.j + dj,
            })
        };
        let first = at(0, 0).expect("cell corners have run");
        let mut pts: Vec<&Done> = [(h, 0), (0, h), (h, h)]
            .iter()
            .map(|&(di, dj)| at(di, dj).expect("cell corners have run"))
            .collect();
        let step = step.max(1);
        let mut k = step;
        while k < h {
            pts.extend(
                [at(k, 0), at(k, h), at(0, k), at(h, k)]
                    .into_iter()
                    .flatten(),
            );
            k += step;
        }
        self.r.on.iter().any(|crit| {
            let c0 = crit.class(first);
            pts.iter().any(|p| crit.class(p) != c0)
        })
    }
}

/// The level of a finest-grid point: the coarsest level whose grid holds it (0 for the
/// sweep's own points, L for points only the finest grid has).
pub fn point_level(levels: u32, p: Point) -> u32 {
    let tz = p.i.trailing_zeros().min(p.j.trailing_zeros()).min(levels);
    levels - tz
}

/// The header of a refined `cases.csv`.
pub fn header() -> Vec<&'static str> {
    let mut h = columns::header();
    h.extend(COLUMNS);
    h
}

/// Runs the refinement of `plan` by `r` into `opts.out` (missing or empty; checked before
/// anything is written) and writes the map, the boundaries, the picture and `summary.json`.
pub fn run(
    plan: &Plan,
    r: &Refine,
    backend: &dyn Backend,
    opts: &RefineOptions,
) -> Result<RefineSummary, Error> {
    let start = std::time::Instant::now();
    let out = &opts.out;
    let empty = match std::fs::read_dir(out) {
        Ok(mut it) => it.next().is_none(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => true,
        Err(e) => return Err(Error::io(out, e)),
    };
    if !empty {
        return Err(Error::Input(format!(
            "{}: output folder exists and is not empty; choose another --out (or delete it); a refined sweep cannot be resumed",
            out.display()
        )));
    }
    validate(plan, r)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(out.join("sweep.toml"), opts.sweep_text.as_bytes())?;
    let cases_path = out.join("cases.csv");
    let mut f = std::fs::File::create(&cases_path).map_err(|e| Error::io(&cases_path, e))?;
    let head = header().join(",");
    writeln!(f, "{head}").map_err(|e| Error::io(&cases_path, e))?;
    let mut hash = Fnv::default();
    hash.write(head.as_bytes());
    hash.write(b"\n");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(backend.info().threads)
        .build()
        .map_err(|e| Error::Input(format!("thread pool: {e}")))?;
    let mut run = Run {
        plan,
        r,
        fine: (r.fine_axis(plan, 0), r.fine_axis(plan, 1)),
        done: BTreeMap::new(),
        next_id: 0,
        file: std::io::BufWriter::new(f),
        cases_path: cases_path.clone(),
        hash,
        counts: Counts::default(),
        steps: 0,
    };
    let big = 1u32 << r.levels;
    let level_of = |h: u32| r.levels - h.trailing_zeros();
    // Batch 0: the sweep's own grid, every slice.
    let mut pts = Vec::new();
    let mut active: Vec<(u32, Point)> = Vec::new();
    for s in 0..r.slices {
        for a in 0..r.n0.0 as u32 {
            for b in 0..r.n0.1 as u32 {
                let p = Point {
                    slice: s,
                    i: a * big,
                    j: b * big,
                };
                pts.push(p);
                if a + 1 < r.n0.0 as u32 && b + 1 < r.n0.1 as u32 {
                    active.push((big, p));
                }
            }
        }
    }
    run.batch(backend, &pts, opts.chunk, &pool)?;
    let mut batches = vec![pts.len() as u64];
    if !opts.quiet {
        eprintln!(
            "refine batch 0 (level 0): {} cases ({} of budget {})",
            pts.len(),
            run.next_id,
            r.budget
        );
    }
    let mut split_per_level = vec![0u64; r.levels as usize + 1];
    // Leaves: (side h, lower corner); a leaf whose edges later hold a disagreeing point (run
    // for a refined neighbour) is reopened and split.
    let mut leaves: BTreeSet<(u32, Point)> = BTreeSet::new();
    let mut exhausted = false;
    // Finest spacing run so far.
    let mut step = big;
    loop {
        let reopened: Vec<(u32, Point)> = leaves
            .iter()
            .filter(|&&(h, c)| h > 1 && run.disagree(c, h, step))
            .copied()
            .collect();
        for x in &reopened {
            leaves.remove(x);
        }
        active.extend(reopened);
        active.sort();
        active.dedup();
        let (split, kept): (Vec<Square>, Vec<Square>) = active
            .iter()
            .partition(|&&(h, c)| h > 1 && (level_of(h) < r.min_level || run.disagree(c, h, step)));
        leaves.extend(kept);
        if split.is_empty() {
            break;
        }
        let mut new = BTreeSet::new();
        for &(h, c) in &split {
            let half = h / 2;
            for a in 0..3 {
                for b in 0..3 {
                    let p = Point {
                        slice: c.slice,
                        i: c.i + a * half,
                        j: c.j + b * half,
                    };
                    if !run.done.contains_key(&p) {
                        new.insert(p);
                    }
                }
            }
        }
        if run.next_id + new.len() as u64 > r.budget {
            exhausted = true;
            if !opts.quiet {
                eprintln!(
                    "refine batch {}: {} new cases would pass budget {} ({} run); stopping",
                    batches.len(),
                    new.len(),
                    r.budget,
                    run.next_id
                );
            }
            leaves.extend(split);
            break;
        }
        for &(h, _) in &split {
            split_per_level[level_of(h) as usize] += 1;
        }
        let new: Vec<Point> = new.into_iter().collect();
        run.batch(backend, &new, opts.chunk, &pool)?;
        let lv: BTreeSet<u32> = new.iter().map(|&p| point_level(r.levels, p)).collect();
        if !opts.quiet {
            eprintln!(
                "refine batch {} (level {}): {} new cases ({} of budget {}), from {} cells split",
                batches.len(),
                lv.iter()
                    .map(|l| l.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                new.len(),
                run.next_id,
                r.budget,
                split.len()
            );
        }
        batches.push(new.len() as u64);
        step = step.min(split.iter().map(|&(h, _)| h / 2).min().unwrap_or(step));
        active = split
            .iter()
            .flat_map(|&(h, c)| {
                let half = h / 2;
                [(0, 0), (half, 0), (0, half), (half, half)].map(|(di, dj)| {
                    (
                        half,
                        Point {
                            slice: c.slice,
                            i: c.i + di,
                            j: c.j + dj,
                        },
                    )
                })
            })
            .collect();
    }
    leaves.extend(active.iter().copied());
    let mut per_level: Vec<Level> = (0..=r.levels)
        .map(|l| Level {
            level: l,
            cases: 0,
            cells_split: split_per_level[l as usize],
            cells_kept: 0,
        })
        .collect();
    for p in run.done.keys() {
        per_level[point_level(r.levels, *p) as usize].cases += 1;
    }
    for &(h, _) in &leaves {
        per_level[level_of(h) as usize].cells_kept += 1;
    }
    let mut leaves: Vec<(u32, Point)> = leaves.into_iter().collect();
    drop(run.file);

    // Every finest point: computed, or inherited from the nearest corner of the smallest leaf
    // enclosing it (leaves in order of decreasing side, so smaller ones overwrite).
    let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
    let per_slice = f1 * f2;
    let mut src: Vec<Option<(Point, bool)>> = vec![None; per_slice * r.slices as usize];
    let at = |p: Point| p.slice as usize * per_slice + p.i as usize * f2 + p.j as usize;
    leaves.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    for &(h, c) in &leaves {
        for di in 0..=h {
            for dj in 0..=h {
                let p = Point {
                    slice: c.slice,
                    i: c.i + di,
                    j: c.j + dj,
                };
                let near = Point {
                    slice: c.slice,
                    i: c.i + if 2 * di <= h { 0 } else { h },
                    j: c.j + if 2 * dj <= h { 0 } else { h },
                };
                src[at(p)] = Some((near, false));
            }
        }
    }
    for p in run.done.keys() {
        src[at(*p)] = Some((*p, true));
    }
    let source = |k: usize| -> (&Done, bool) {
        let (p, computed) = src[k].expect("every finest point lies in a leaf");
        (&run.done[&p], computed)
    };

    // The map file.
    let names = header();
    let col = |name: &str| -> Result<usize, Error> {
        names
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| Error::Input(format!("no column {name}")))
    };
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    let spec1 = params::spec(n1).expect("axis param");
    let spec2 = params::spec(n2).expect("axis param");
    let mut tail_cols = vec![col("outcome")?];
    for m in METRIC_NAMES {
        tail_cols.push(col(m)?);
    }
    let other_cols: Vec<usize> = r
        .others
        .iter()
        .map(|&a| col(plan.axes[a].param))
        .collect::<Result<_, _>>()?;
    let mut csv = String::with_capacity(src.len() * 300);
    for &a in &r.others {
        csv.push_str(plan.axes[a].param);
        csv.push(',');
    }
    // The threshold criteria's columns that are not metrics follow the metrics.
    let extra: Vec<(&str, usize)> =
        r.on.iter()
            .filter_map(|c| match c {
                Criterion::Threshold { metric, col, .. }
                    if !METRIC_NAMES.contains(&metric.as_str()) =>
                {
                    Some((metric.as_str(), *col))
                }
                _ => None,
            })
            .collect();
    tail_cols.extend(extra.iter().map(|e| e.1));
    csv.push_str(&format!("{n1},{n2},outcome,{}", METRIC_NAMES.join(",")));
    for (name, _) in &extra {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push_str(",source,source_case\n");
    let text1: Vec<String> = (0..f1 as u64)
        .map(|i| spec1.text(run.fine.0.value(i)))
        .collect();
    let text2: Vec<String> = (0..f2 as u64)
        .map(|j| spec2.text(run.fine.1.value(j)))
        .collect();
    for k in 0..src.len() {
        let (d, computed) = source(k);
        let (i, j) = ((k % per_slice) / f2, k % f2);
        for &c in &other_cols {
            csv.push_str(&d.fields[c]);
            csv.push(',');
        }
        csv.push_str(&text1[i]);
        csv.push(',');
        csv.push_str(&text2[j]);
        for &c in &tail_cols {
            csv.push(',');
            csv.push_str(&d.fields[c]);
        }
        csv.push_str(if computed {
            ",computed,"
        } else {
            ",inherited,"
        });
        csv.push_str(&d.case_id.to_string());
        csv.push('\n');
    }
    let stem = format!("map_{n1}__{n2}");
    write_atomic(out.join(format!("{stem}.csv")), csv.as_bytes())?;

    // Boundaries per criterion: marching squares in finest-grid index space, then mapped to
    // axis units (exact for linear and log ranges, and for decreasing ones).
    let xs: Vec<f64> = (0..f1).map(|i| i as f64).collect();
    let ys: Vec<f64> = (0..f2).map(|j| j as f64).collect();
    let unit = |a: &Axis, t: f64| -> f64 {
        match *a {
            Axis::Range {
                start,
                stop,
                steps,
                log,
            } => {
                let u = t / (steps - 1) as f64;
                if log {
                    (start.ln() + (stop.ln() - start.ln()) * u).exp()
                } else {
                    start + (stop - start) * u
                }
            }
            _ => unreachable!("range axis"),
        }
    };
    let mut boundaries = Vec::new();
    for crit in &r.on {
        let mut text = String::new();
        for &a in &r.others {
            text.push_str(plan.axes[a].param);
            text.push(',');
        }
        text.push_str(&format!("level,polyline,point,{n1},{n2}\n"));
        let mut k_line = 0usize;
        for s in 0..r.slices as usize {
            for (level, _) in crit.levels() {
                // values[iy][ix]: x = p1 (index i), y = p2 (index j).
                let values: Vec<Vec<f64>> = (0..f2)
                    .map(|j| {
                        (0..f1)
                            .map(|i| crit.field(source(s * per_slice + i * f2 + j).0))
                            .collect()
                    })
                    .collect();
                let lines = crate::plot::contour::marching_squares(&xs, &ys, &values, level);
                let (d0, _) = source(s * per_slice);
                let prefix: String = other_cols
                    .iter()
                    .map(|&c| format!("{},", d0.fields[c]))
                    .collect();
                for line in &lines {
                    for (n, &(x, y)) in line.iter().enumerate() {
                        let (u, v) = (unit(&run.fine.0, x), unit(&run.fine.1, y));
                        text.push_str(&format!(
                            "{prefix}{},{k_line},{n},{},{}\n",
                            crate::util::fmt_f64(level),
                            crate::util::fmt_f64(u),
                            crate::util::fmt_f64(v)
                        ));
                    }
                    k_line += 1;
                }
            }
        }
        let name = format!("boundary_{n1}__{n2}__{}.csv", crit.name());
        write_atomic(out.join(&name), text.as_bytes())?;
        boundaries.push(name);
    }

    if opts.picture && r.slices == 1 {
        picture(plan, r, &run.fine, &source, &out.join(&stem))?;
    }

    let cases_run = run.next_id;
    let wall = start.elapsed().as_secs_f64();
    let info = backend.info();
    let dense = r.dense_at(r.levels);
    let summary = RefineSummary {
        summary: Summary {
            mixed: None,
            name: plan.name.clone(),
            sweep_file: opts.sweep_file.clone(),
            scenario: plan.scenario.name().to_string(),
            combine: "grid".into(),
            fingerprint: run.hash.hex(),
            n_cases: cases_run,
            shard: None,
            first_case: 0,
            end_case: cases_run,
            case_steps: run.steps,
            counts: run.counts.clone(),
            maps: vec![format!("{stem}.csv")],
            backend: info.backend.clone(),
            precision: info.precision.clone(),
            adapter: info.adapter.clone(),
            device_type: info.device_type.clone(),
            threads: info.threads,
            rotorsweep_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: env!("ROTORSWEEP_GIT_REV").to_string(),
            timing: Timing {
                wall_s: wall,
                cases_run,
                case_steps_run: run.steps,
                case_steps_per_s: if wall > 0.0 {
                    run.steps as f64 / wall
                } else {
                    0.0
                },
                ..Timing::default()
            },
        },
        refine: RefineReport {
            axes: [n1.to_string(), n2.to_string()],
            levels: r.levels,
            min_level: r.min_level,
            budget: r.budget,
            on: r.on.iter().map(|c| c.name().to_string()).collect(),
            level0_grid: [r.n0.0, r.n0.1],
            finest_grid: [r.fine.0, r.fine.1],
            slices: r.slices,
            per_level,
            batches,
            cases_run,
            dense_cases: dense,
            fraction_of_dense: cases_run as f64 / dense as f64,
            budget_exhausted: exhausted,
            boundaries,
        },
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises") + "\n";
    write_atomic(out.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

/// The map picture of a one-slice refined sweep: outcome per finest point, the computed
/// points marked, each criterion's boundary drawn as a level line.
fn picture<'d>(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    source: &dyn Fn(usize) -> (&'d Done, bool),
    stem: &Path,
) -> Result<(), Error> {
    let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
    let vals = |a: &Axis, n: usize| -> Vec<f64> {
        (0..n as u64)
            .map(|k| a.value(k).num().expect("numeric range"))
            .collect()
    };
    let (x_label, xf) = crate::plot::sweep_dir::param_label(plan.axes[r.axes.0].param);
    let (y_label, yf) = crate::plot::sweep_dir::param_label(plan.axes[r.axes.1].param);
    let scale = |v: Vec<f64>, f: f64| -> Vec<f64> { v.into_iter().map(|x| x * f).collect() };
    let (mut xs, mut ys) = (scale(vals(&fine.0, f1), xf), scale(vals(&fine.1, f2), yf));
    // Pictures want increasing axes: a decreasing range is drawn reversed.
    let (rx, ry) = (xs[0] > xs[f1 - 1], ys[0] > ys[f2 - 1]);
    if rx {
        xs.reverse();
    }
    if ry {
        ys.reverse();
    }
    let idx = |ix: usize, iy: usize| {
        let i = if rx { f1 - 1 - ix } else { ix };
        let j = if ry { f2 - 1 - iy } else { iy };
        i * f2 + j
    };
    let grid = |g: &dyn Fn(&Done) -> f64| -> Vec<Vec<f64>> {
        (0..f2)
            .map(|iy| (0..f1).map(|ix| g(source(idx(ix, iy)).0)).collect())
            .collect()
    };
    // One level line per criterion and level that the finest grid crosses.
    let mut contours = Vec::new();
    for c in &r.on {
        let values = grid(&|d| c.field(d));
        let (u, v): (Vec<f64>, Vec<f64>) = (
            (0..f1).map(|k| k as f64).collect(),
            (0..f2).map(|k| k as f64).collect(),
        );
        for (level, name) in c.levels() {
            if !crate::plot::contour::marching_squares(&u, &v, &values, level).is_empty() {
                contours.push(crate::plot::Contour {
                    label: format!("refined boundary {name}"),
                    values: values.clone(),
                    level,
                });
            }
        }
    }
    let mut marks = Vec::new();
    for iy in 0..f2 {
        for ix in 0..f1 {
            if source(idx(ix, iy)).1 {
                marks.push((ix, iy));
            }
        }
    }
    let data = crate::plot::MapData {
        x_label,
        y_label,
        outcome: (0..f2)
            .map(|iy| {
                (0..f1)
                    .map(|ix| Some(source(idx(ix, iy)).0.outcome))
                    .collect()
            })
            .collect(),
        shade: None,
        shade_scale: Default::default(),
        contours,
        xs,
        ys,
    };
    let title = format!(
        "{}: refined outcome, {} of {} points run (dots)",
        plan.name,
        marks.len(),
        f1 * f2
    );
    crate::plot::stability_map_marked(stem, &title, &data, &marks)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::BackendInfo;
    use crate::metrics::Metrics;

    /// A backend with a known map: touchdown inside the ellipse
    /// ((P − 12000)/5000)² + ((D − 110)/50)² < 1, stable outside; `max_current_a` = P/1000.
    struct Ellipse;

    fn inside(p: f64, d: f64) -> bool {
        ((p - 12000.0) / 5000.0).powi(2) + ((d - 110.0) / 50.0).powi(2) < 1.0
    }

    impl Backend for Ellipse {
        fn info(&self) -> BackendInfo {
            BackendInfo {
                backend: "test".into(),
                precision: "f64".into(),
                adapter: "ellipse".into(),
                device_type: "host".into(),
                threads: 1,
            }
        }
        fn run(&self, cases: &[Case], _: &(dyn Fn(usize) + Sync)) -> Result<Vec<Metrics>, Error> {
            Ok(cases
                .iter()
                .map(|c| {
                    let (p, d) = (c.ctrl.p_a_per_m, c.ctrl.d_as_per_m);
                    Metrics {
                        outcome: if inside(p, d) {
                            Outcome::Touchdown
                        } else {
                            Outcome::Stable
                        },
                        peak_x_a_m: 0.0,
                        final_x_a_m: 0.0,
                        peak_orbit_a_m: 0.0,
                        peak_orbit_b_m: 0.0,
                        final_orbit_a_m: 0.0,
                        final_orbit_b_m: 0.0,
                        max_current_a: p / 1000.0,
                        saturated: false,
                        saturated_fraction: 0.0,
                        rms_control_current_a: 0.0,
                        settling_time_s: 0.0,
                        overshoot_ratio: 0.0,
                        solve_failures: 0,
                        steps: c.n_steps,
                        fig13_total_force_n: 0.0,
                        fig13_residual_force_n: 0.0,
                        fig13_current_force_n: 0.0,
                        fig13_current_a: 0.0,
                        fig13_peak_current_a: 0.0,
                        slew_limited_fraction: 0.0,
                    }
                })
                .collect())
        }
    }

    fn sweep(refine: &str) -> String {
        format!(
            "name = \"e\"\nlinear = false\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n[base]\nt_end_s = 0.02\n\
             [[axis]]\nparam = \"p_a_per_m\"\nrange = {{ start = 4000.0, stop = 24000.0, steps = 5 }}\n\
             [[axis]]\nparam = \"d_as_per_m\"\nrange = {{ start = 20.0, stop = 200.0, steps = 5 }}\n{refine}"
        )
    }

    fn refine_into(text: &str, out: &Path) -> (Plan, RefineSummary) {
        let path = Path::new("e.toml");
        let plan = super::super::file::parse(path, text).unwrap();
        let r = parse(&plan, path, text).unwrap().expect("a [refine] table");
        let opts = RefineOptions {
            out: out.to_path_buf(),
            sweep_file: "e.toml".into(),
            sweep_text: text.into(),
            chunk: 64,
            quiet: true,
            picture: false,
        };
        let s = run(&plan, &r, &Ellipse, &opts).unwrap();
        (plan, s)
    }

    /// A known map (an ellipse of touchdown): the refined 129 x 129 map (5 x 5 refined by 5
    /// levels) agrees with the ellipse on every finest point, runs a small fraction of the
    /// dense grid, and its boundary lies within one finest cell of the ellipse.
    #[test]
    fn ellipse_map_recovered() {
        let out =
            std::env::temp_dir().join(format!("rotorsweep-refine-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let text = sweep("[refine]\nlevels = 5\nmin_level = 1\non = [\"outcome\"]\n");
        let (_, s) = refine_into(&text, &out);
        let map =
            crate::sweep::cases::Table::read(&out.join("map_p_a_per_m__d_as_per_m.csv")).unwrap();
        assert_eq!(map.len(), 129 * 129);
        let wrong = (0..map.len())
            .filter(|&k| {
                let want = if inside(map.num(k, "p_a_per_m"), map.num(k, "d_as_per_m")) {
                    "touchdown"
                } else {
                    "stable"
                };
                map.get(k, "outcome") != want
            })
            .count();
        println!(
            "ellipse: {wrong} of {} points wrong (expected 0), {} cases = {:.1}% of the dense grid, batches {:?}",
            map.len(),
            s.refine.cases_run,
            100.0 * s.refine.fraction_of_dense,
            s.refine.batches
        );
        assert_eq!(wrong, 0);
        assert!(s.refine.fraction_of_dense < 0.25);
        let b = crate::sweep::cases::Table::read(
            &out.join("boundary_p_a_per_m__d_as_per_m__outcome.csv"),
        )
        .unwrap();
        let (cp, cd) = (20000.0 / 128.0, 180.0 / 128.0);
        for k in 0..b.len() {
            let (p, d) = (b.num(k, "p_a_per_m"), b.num(k, "d_as_per_m"));
            // distance from the ellipse in finest cells, along the radius in scaled units
            let r = (((p - 12000.0) / 5000.0).powi(2) + ((d - 110.0) / 50.0).powi(2)).sqrt();
            let off = ((r - 1.0) * 5000.0 / cp)
                .abs()
                .min(((r - 1.0) * 50.0 / cd).abs());
            assert!(
                off <= 1.0,
                "boundary point ({p}, {d}) {off} cells off the ellipse"
            );
        }
        assert!(b.len() > 100, "boundary has {} points", b.len());
        // stable (rank 0) next to touchdown (rank 3) crosses all three outcome levels
        let mut levels = b.column("level");
        levels.dedup();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        assert_eq!(levels, [0.5, 1.5, 2.5]);
        let _ = std::fs::remove_dir_all(&out);
    }

    /// A budget too small for the last levels stops before it is passed and says so; cases
    /// per level and per batch add up to the cases run; levels are the points' own levels.
    #[test]
    fn budget_stops_refinement() {
        let out =
            std::env::temp_dir().join(format!("rotorsweep-refine-budget-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let text = sweep(
            "[refine]\nlevels = 5\nbudget = 200\non = [\"outcome\", { metric = \"max_current_a\", threshold = 10.0 }]\n",
        );
        let (_, s) = refine_into(&text, &out);
        let r = &s.refine;
        println!(
            "budget 200: ran {}, exhausted {}, batches {:?}",
            r.cases_run, r.budget_exhausted, r.batches
        );
        assert!(r.budget_exhausted);
        assert!(r.cases_run <= 200);
        assert_eq!(
            r.per_level.iter().map(|l| l.cases).sum::<u64>(),
            r.cases_run
        );
        assert_eq!(r.batches.iter().sum::<u64>(), r.cases_run);
        assert_eq!(r.per_level[0].cases, 25);
        let cases = crate::sweep::cases::Table::read(&out.join("cases.csv")).unwrap();
        for k in 0..cases.len() {
            let p = Point {
                slice: 0,
                i: cases.num(k, "fine_i") as u32,
                j: cases.num(k, "fine_j") as u32,
            };
            assert_eq!(cases.num(k, "level") as u32, point_level(5, p));
        }
        assert_eq!(
            point_level(
                5,
                Point {
                    slice: 0,
                    i: 64,
                    j: 96
                }
            ),
            0
        );
        assert_eq!(
            point_level(
                5,
                Point {
                    slice: 0,
                    i: 16,
                    j: 96
                }
            ),
            1
        );
        assert_eq!(
            point_level(
                5,
                Point {
                    slice: 0,
                    i: 33,
                    j: 0
                }
            ),
            5
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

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
//!   ([`model::contour::marching_squares`]) on the finest grid (computed and inherited
//!   values) of the column at `level` = its threshold, or for `outcome` of the outcome's
//!   rank (stable 0, unsettled 1, diverged 2, touchdown 3) at levels 0.5, 1.5 and 2.5, in
//!   axis units: `level,polyline,point,p1,p2` (the other axes' values first with slices);
//! - `summary.json`: the sweep summary plus `refine`: cases and cells split per level, cases
//!   per batch, the dense finest grid's case count and the fraction of it that ran;
//! - `map_<p1>__<p2>.png`/`.svg` (one slice: the map picture with the computed points marked
//!   and the boundaries drawn).
//!
//! A `[refine]` table on ONE axis is a 1-D bisection instead ([`bisect`], [`line`]).
//!
//! Resumable ([`folder`]: lock, `state.json`, `cases.sum`, replay of the rows on disk).
//! `--shard K/N`: a shard owns a contiguous block of whole independent units ([`Units`]),
//! the lines of a 1-D bisection or the slices of a map (a slice is not split: its cells
//! depend on their neighbours' edge points, docs/REFINE.md), and `merge` replays the
//! unsharded run from the shards' rows ([`Table::merge`]).

mod batch;
pub mod bisect;
pub mod docs;
mod folder;
mod grid;
pub mod line;
mod mode;
mod output;
mod parse;
pub mod picture;
mod tree;

pub use batch::{Batches, Pass, ShardRows, Units};
pub use folder::state as folder_state;
pub use grid::{MapRun, owned_slices, run, run_shard};
pub use line::{Bisect, BisectReport, BisectSummary, owned_lines, run_line, validate_line};
pub use parse::{DEFAULT_REL_TOL, not_bisectable, parse, threshold_criterion};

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

use super::columns;
use super::engine::{Summary, Timing};
use super::plan::{Axis, Plan};
use model::backend::BackendInfo;
use model::case::params::{self, Value};
use model::case::{Case, CaseParams};
use model::error::Error;
use model::metrics::Outcome;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Columns a refined sweep appends to every `cases.csv` row, after all the others.
pub const COLUMNS: [&str; 3] = ["level", "fine_i", "fine_j"];

/// `cases.csv` columns that hold text, not numbers (no threshold on them).
pub(crate) const TEXT_COLUMNS: [&str; 7] = [
    "scenario",
    "material",
    "outcome",
    "saturated",
    "iso_zone",
    "linearised_at",
    "worst_iso_zone",
];

/// The most finest-grid points over all slices (the map file has one row each).
pub(crate) const MAX_FINE_POINTS: u64 = 1 << 24;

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

    /// The field the class is read from, as written: the outcome, or the column.
    fn shown<'d>(&self, p: &'d Done) -> &'d str {
        match self {
            Criterion::Outcome => p.outcome.name(),
            Criterion::Threshold { col, .. } => &p.fields[*col],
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
    pub(crate) fn dense_at(&self, l: u32) -> u64 {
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
pub struct Done {
    /// Its case id (row order of `cases.csv`).
    pub case_id: u64,
    /// Its outcome.
    pub outcome: Outcome,
    /// The whole `cases.csv` row as written.
    pub fields: Vec<String>,
}

impl Done {
    /// Column `col` as a number (NaN when not one).
    pub fn num(&self, col: usize) -> f64 {
        self.fields[col].parse().unwrap_or(f64::NAN)
    }
}

/// The base case with the values of slice `slice` of the `others` axes (grid order, the
/// last axis fastest).
fn slice_params(plan: &Plan, others: &[usize], slice: u64) -> Result<CaseParams, String> {
    let mut p = plan.base.clone();
    let mut rest = slice;
    for &a in others.iter().rev() {
        let len = plan.axes[a].axis.len();
        params::set_param(
            &mut p,
            plan.axes[a].param,
            plan.axes[a].axis.value(rest % len),
        )?;
        rest /= len;
    }
    Ok(p)
}

/// The parameters of point `pt`.
fn point_params(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    pt: Point,
) -> Result<CaseParams, String> {
    let mut p = slice_params(plan, &r.others, pt.slice)?;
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
            Value::Num(x) => model::util::fmt_f64(x),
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
    point_case(plan, point_params(plan, r, fine, pt), &describe)
}

/// The case of a `[refine]` point of `plan` from its parameters `p` (or why they could not
/// be set): a refusal names the point as `describe` says (a map's slice and two values, a
/// line and one value).
pub(super) fn point_case(
    plan: &Plan,
    p: Result<CaseParams, String>,
    describe: &dyn Fn() -> String,
) -> Result<(CaseParams, Case), Error> {
    let fail = |msg: String| Error::SweepFile {
        path: plan.path.clone(),
        msg,
    };
    let p = p.map_err(|m| fail(format!("[refine] point ({}): {m}", describe())))?;
    let c = p.resolve().map_err(|e| {
        fail(format!(
            "[refine] point ({}) of the finest grid: {e}; every finest-grid point must be a valid case",
            describe()
        ))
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
    /// Cases of the dense finest grid (all slices; a shard: its own slices).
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
    /// Return the map picture's data for the caller to draw (one slice only).
    pub picture: bool,
    /// Finish a killed run in `out` (a missing or empty folder starts a fresh one).
    pub resume: bool,
}

/// The level of a finest-grid point: the coarsest level whose grid holds it (0 for the
/// sweep's own points, L for points only the finest grid has).
pub(crate) fn point_level(levels: u32, p: Point) -> u32 {
    let tz = p.i.trailing_zeros().min(p.j.trailing_zeros()).min(levels);
    levels - tz
}

/// The header of a refined `cases.csv`.
pub fn header() -> Vec<&'static str> {
    let mut h = columns::header();
    h.extend(COLUMNS);
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::backend::{Backend, BackendInfo};
    use model::metrics::Metrics;
    use std::path::Path;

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
                choice: None,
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
        let Some(Table::Map(r)) = parse(&plan, path, text).unwrap() else {
            panic!("a 2-D [refine] table")
        };
        let opts = RefineOptions {
            out: out.to_path_buf(),
            sweep_file: "e.toml".into(),
            sweep_text: text.into(),
            chunk: 64,
            quiet: true,
            picture: false,
            resume: false,
        };
        let s = run(&plan, &r, &Ellipse, &opts).unwrap().summary;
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
        let map = crate::cases::Table::read(&out.join("map_p_a_per_m__d_as_per_m.csv")).unwrap();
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
        let b = crate::cases::Table::read(&out.join("boundary_p_a_per_m__d_as_per_m__outcome.csv"))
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
        let cases = crate::cases::Table::read(&out.join(crate::folder::CASES_FILE)).unwrap();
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

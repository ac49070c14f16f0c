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
pub(crate) mod mode;
mod output;
mod parse;
pub mod picture;
mod spec;
mod tree;

pub use batch::{Batches, Pass, ShardRows, Units};
pub use folder::state as folder_state;
pub use grid::{MapRun, owned_slices, run, run_shard};
pub use line::{Bisect, BisectReport, BisectSummary, owned_lines, run_line, validate_line};
pub use parse::Table;
pub use parse::{DEFAULT_REL_TOL, not_bisectable, parse, threshold_criterion};
pub use spec::*;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Plan;
    use model::backend::{Backend, BackendInfo};
    use model::case::Case;
    use model::error::Error;
    use model::metrics::{Metrics, Outcome};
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
                        hysteresis_loss_w: 0.0,
                        copper_loss_w: 0.0,
                        drag_torque_nm: 0.0,
                        self_discharge_pct_per_h: 0.0,
                        cross_force_n: 0.0,
                        contact_fraction: f64::NAN,
                        peak_contact_force_n: f64::NAN,
                        max_penetration_m: f64::NAN,
                        whirl_ratio: f64::NAN,
                        spin_loss_fraction: f64::NAN,
                        final_contact_fraction: f64::NAN,
                        sync_force_n: 0.0,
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

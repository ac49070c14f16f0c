//! The files a 2-D refinement writes after its batches: the map at the finest resolution
//! (computed or inherited points, [`Sources`]), the boundary polylines per criterion, the
//! picture and `summary.json`.

use crate::plan::{Axis, Plan};
use crate::refine::batch::Batches;
use crate::refine::spec::{Criterion, Done, Level, Point, Refine, RefineReport, RefineSummary};
use crate::refine::tree::Tree;
use model::backend::BackendInfo;
use model::case::params;
use model::contour::marching_squares;
use model::error::Error;
use model::map_data::{Contour, MapData, MarkedMap};
use model::metrics::METRIC_NAMES;
use model::output::write_atomic;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every finest point's source in the slices `own`: computed, or inherited from the nearest
/// corner (ties to the lower index) of the smallest leaf enclosing it. Points are numbered
/// over all slices (slice, then i, then j, j fastest); only those of `own` are held.
pub(crate) struct Sources<'d> {
    src: Vec<Option<(Point, bool)>>,
    /// The index of the first point held (the first of slice `own.start`).
    first: usize,
    done: &'d BTreeMap<Point, Done>,
}

#[allow(clippy::len_without_is_empty)]
impl<'d> Sources<'d> {
    /// The sources of every finest point of the slices `own` of `r` from their `leaves` and
    /// the points `done` (those of `own` only).
    pub fn new(
        r: &Refine,
        own: std::ops::Range<u64>,
        leaves: &BTreeSet<crate::refine::spec::Square>,
        done: &'d BTreeMap<Point, Done>,
    ) -> Self {
        let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
        let per_slice = f1 * f2;
        let first = own.start as usize * per_slice;
        let n = per_slice * (own.end - own.start) as usize;
        let mut src: Vec<Option<(Point, bool)>> = vec![None; n];
        let at = |p: Point| p.slice as usize * per_slice + p.i as usize * f2 + p.j as usize - first;
        // leaves in order of decreasing side, so smaller ones overwrite
        let mut leaves: Vec<crate::refine::spec::Square> = leaves.iter().copied().collect();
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
        for p in done.keys() {
            src[at(*p)] = Some((*p, true));
        }
        Sources { src, first, done }
    }

    /// The finest points held (numbered over all slices: slice, then i, then j, j fastest).
    pub fn points(&self) -> std::ops::Range<usize> {
        self.first..self.first + self.src.len()
    }

    /// The source of finest point `k` (of [`Self::points`]) and whether it was computed.
    pub fn get(&self, k: usize) -> (&'d Done, bool) {
        let (p, computed) = self.src[k - self.first].expect("every finest point lies in a leaf");
        (&self.done[&p], computed)
    }
}

/// The column `name` of the refined `cases.csv`.
fn col(name: &str) -> Result<usize, Error> {
    crate::refine::spec::header()
        .iter()
        .position(|h| *h == name)
        .ok_or_else(|| Error::Input(format!("no column {name}")))
}

/// The columns of the other axes (the slice's values).
fn other_cols(plan: &Plan, r: &Refine) -> Result<Vec<usize>, Error> {
    r.others.iter().map(|&a| col(plan.axes[a].param)).collect()
}

/// The threshold criteria's columns that are not metrics (they follow the metrics in the
/// map file).
fn extra_cols(r: &Refine) -> Vec<(&str, usize)> {
    r.on.iter()
        .filter_map(|c| match c {
            Criterion::Threshold { metric, col, .. }
                if !METRIC_NAMES.contains(&metric.as_str()) =>
            {
                Some((metric.as_str(), *col))
            }
            _ => None,
        })
        .collect()
}

/// Writes `map_<p1>__<p2>.csv` (every finest point); returns its stem.
pub(crate) fn write_map(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    src: &Sources,
    out: &Path,
) -> Result<String, Error> {
    let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
    let per_slice = f1 * f2;
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    let spec1 = params::spec(n1).expect("axis param");
    let spec2 = params::spec(n2).expect("axis param");
    let mut tail_cols = vec![col("outcome")?];
    for m in METRIC_NAMES {
        tail_cols.push(col(m)?);
    }
    let other_cols = other_cols(plan, r)?;
    let mut csv = String::with_capacity(src.points().len() * 300);
    for &a in &r.others {
        csv.push_str(plan.axes[a].param);
        csv.push(',');
    }
    let extra = extra_cols(r);
    tail_cols.extend(extra.iter().map(|e| e.1));
    csv.push_str(&format!("{n1},{n2},outcome,{}", METRIC_NAMES.join(",")));
    for (name, _) in &extra {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push_str(",source,source_case\n");
    let text1: Vec<String> = (0..f1 as u64)
        .map(|i| spec1.text(fine.0.value(i)))
        .collect();
    let text2: Vec<String> = (0..f2 as u64)
        .map(|j| spec2.text(fine.1.value(j)))
        .collect();
    for k in src.points() {
        let (d, computed) = src.get(k);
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
    Ok(stem)
}

/// Position `t` (a fractional finest-grid index) of range axis `a` in axis units: exact for
/// linear and log ranges, and for decreasing ones.
pub fn unit(a: &Axis, t: f64) -> f64 {
    match *a {
        Axis::Range {
            start,
            stop,
            steps,
            log,
        } => crate::plan::lerp(start, stop, t / (steps - 1) as f64, log),
        _ => unreachable!("range axis"),
    }
}

/// Writes `boundary_<p1>__<p2>__<criterion>.csv` per criterion (the slices `src` holds):
/// marching squares in finest-grid index space, mapped to axis units. Returns the file names.
pub(crate) fn write_boundaries(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    src: &Sources,
    out: &Path,
) -> Result<Vec<String>, Error> {
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    let other_cols = other_cols(plan, r)?;
    let mut boundaries = Vec::new();
    for crit in &r.on {
        let mut text = String::new();
        for &a in &r.others {
            text.push_str(plan.axes[a].param);
            text.push(',');
        }
        text.push_str(&format!("level,polyline,point,{n1},{n2}\n"));
        let mut k_line = 0usize;
        let per_slice = r.fine.0 as usize * r.fine.1 as usize;
        for s in src.points().step_by(per_slice).map(|k| k / per_slice) {
            let (d0, _) = src.get(s * per_slice);
            let prefix: String = other_cols
                .iter()
                .map(|&c| format!("{},", d0.fields[c]))
                .collect();
            for line in slice_lines(r, crit, src, s) {
                for (n, &(x, y, level)) in line.iter().enumerate() {
                    let (u, v) = (unit(&fine.0, x), unit(&fine.1, y));
                    text.push_str(&format!(
                        "{prefix}{},{k_line},{n},{},{}\n",
                        model::util::fmt_f64(level),
                        model::util::fmt_f64(u),
                        model::util::fmt_f64(v)
                    ));
                }
                k_line += 1;
            }
        }
        let name = format!("boundary_{n1}__{n2}__{}.csv", crit.name());
        write_atomic(out.join(&name), text.as_bytes())?;
        boundaries.push(name);
    }
    Ok(boundaries)
}

/// The polylines of criterion `crit` in slice `s`, every level of it in order, in
/// finest-grid index units, each point with its level.
fn slice_lines(r: &Refine, crit: &Criterion, src: &Sources, s: usize) -> Vec<Vec<(f64, f64, f64)>> {
    let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
    let per_slice = f1 * f2;
    let xs: Vec<f64> = (0..f1).map(|i| i as f64).collect();
    let ys: Vec<f64> = (0..f2).map(|j| j as f64).collect();
    let mut out = Vec::new();
    for (level, _) in crit.levels() {
        // values[iy][ix]: x = p1 (index i), y = p2 (index j).
        let values: Vec<Vec<f64>> = (0..f2)
            .map(|j| {
                (0..f1)
                    .map(|i| crit.field(src.get(s * per_slice + i * f2 + j).0))
                    .collect()
            })
            .collect();
        for line in marching_squares(&xs, &ys, &values, level) {
            out.push(line.into_iter().map(|(x, y)| (x, y, level)).collect());
        }
    }
    out
}

/// What the run found, for [`summary`].
pub(super) struct Outcomes {
    pub tree: Tree,
    pub per_level: Vec<Level>,
    pub boundaries: Vec<String>,
    pub stem: String,
    /// Cases of the dense finest grid of the slices run.
    pub dense: u64,
}

/// `summary.json` of a refined run on `info` of the sweep file `run.1` (its timing: the
/// cases this invocation computed, wall time 0).
pub(super) fn summary(
    plan: &Plan,
    r: &Refine,
    run: (&BackendInfo, &str),
    b: &Batches,
    o: Outcomes,
) -> RefineSummary {
    let cases_run = b.next_id;
    let (info, sweep_file) = run;
    let dense = o.dense;
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    RefineSummary {
        summary: b.summary(plan, sweep_file, info, 0.0, vec![format!("{}.csv", o.stem)]),
        refine: RefineReport {
            axes: [n1.to_string(), n2.to_string()],
            levels: r.levels,
            min_level: r.min_level,
            budget: r.budget,
            on: r.on.iter().map(|c| c.name().to_string()).collect(),
            level0_grid: [r.n0.0, r.n0.1],
            finest_grid: [r.fine.0, r.fine.1],
            slices: r.slices,
            per_level: o.per_level,
            batches: o.tree.batches,
            cases_run,
            dense_cases: dense,
            fraction_of_dense: cases_run as f64 / dense as f64,
            budget_exhausted: o.tree.exhausted,
            boundaries: o.boundaries,
        },
    }
}

/// The map picture of one slice of a refined sweep, as data (`src(i·f2 + j)`: the source of
/// its finest point (i, j); `slice`: its other axes' values for the title, or empty; `stem`:
/// its file stem): outcome per finest point, the computed points marked, each criterion's
/// boundary as a level line. The pictures layer draws it.
pub fn picture<'d>(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    src: &dyn Fn(usize) -> (&'d Done, bool),
    stem: String,
    slice: &str,
) -> MarkedMap {
    let (f1, f2) = (r.fine.0 as usize, r.fine.1 as usize);
    let vals = |a: &Axis, n: usize| -> Vec<f64> {
        (0..n as u64)
            .map(|k| a.value(k).num().expect("numeric range"))
            .collect()
    };
    let (x_label, xf) = params::label(plan.axes[r.axes.0].param);
    let (y_label, yf) = params::label(plan.axes[r.axes.1].param);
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
            .map(|iy| (0..f1).map(|ix| g(src(idx(ix, iy)).0)).collect())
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
            if !marching_squares(&u, &v, &values, level).is_empty() {
                contours.push(Contour {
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
            if src(idx(ix, iy)).1 {
                marks.push((ix, iy));
            }
        }
    }
    let data = MapData {
        x_label,
        y_label,
        outcome: (0..f2)
            .map(|iy| (0..f1).map(|ix| Some(src(idx(ix, iy)).0.outcome)).collect())
            .collect(),
        shade: None,
        shade_scale: Default::default(),
        contours,
        xs,
        ys,
    };
    let title = format!(
        "{}{}: refined outcome, {} of {} points run (dots)",
        plan.name,
        slice,
        marks.len(),
        f1 * f2
    );
    MarkedMap {
        stem,
        title,
        data,
        marks,
    }
}

//! A sweep whose `[refine]` table names one axis: the batched bisection of
//! [`super::bisect`] on every line (one line per value of the other axes), written to an
//! output folder: `cases.csv` (every case run, with [`COLUMNS_1D`]), `boundary_<axis>.csv`
//! (the brackets) and `summary.json` (with `bisect`); `--shard K/N` runs a contiguous block
//! of lines ([`owned_lines`]) and [`crate::refine::spec::Table::merge`] joins the shards into the
//! unsharded folder.

use crate::columns;
use crate::engine::{Shard, Summary};
use crate::plan::{Axis, Plan};
use crate::refine::batch::{Batches, Pass, Units};
use crate::refine::bisect::{self, Bisection, COLUMNS_1D, Lines};
use crate::refine::mode::{self, Mode, Written};
use crate::refine::spec::{Point, RefineOptions};
use model::backend::{Backend, BackendInfo};
use model::case::params;
use model::case::{Case, CaseParams};
use model::error::Error;
use model::map_data::MarkedMap;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// A checked 1-D `[refine]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Bisect {
    /// The refine axis (plan index).
    pub axis: usize,
    /// The other axes (plan indices): one line per point of their grid.
    pub others: Vec<usize>,
    /// The lines, criteria, levels and budget.
    pub lines: Lines,
}

/// The `bisect` object of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BisectReport {
    /// The refine axis.
    pub axis: String,
    /// Relative bracket width reached by a converged bracket.
    pub rel_tol: f64,
    /// Budget (cases).
    pub budget: u64,
    /// Criteria.
    pub on: Vec<String>,
    /// Level-0 points per line.
    pub level0_points: u64,
    /// Finest level L.
    pub levels: u32,
    /// Finest-grid points per line.
    pub finest_points: u64,
    /// Lines (points of the other axes' grid).
    pub lines: u64,
    /// Cases per batch (one backend run each): batch 0 the level-0 points, batch k the
    /// midpoints of level k.
    pub batches: Vec<u64>,
    /// Cases run in all.
    pub cases_run: u64,
    /// Brackets found (lines × criteria × crossings).
    pub brackets: u64,
    /// Brackets that reached `rel_tol`.
    pub converged: u64,
    /// Whether a batch was left out because it would pass the budget.
    pub budget_exhausted: bool,
    /// The boundary file.
    pub boundary: String,
}

/// `summary.json` of a 1-D refined sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BisectSummary {
    /// The sweep summary (`n_cases`: cases run; no maps).
    #[serde(flatten)]
    pub summary: Summary,
    /// The bisection.
    pub bisect: BisectReport,
}

/// The header of a 1-D refined `cases.csv`.
pub fn header() -> Vec<&'static str> {
    let mut h = columns::header();
    h.extend(COLUMNS_1D);
    h
}

/// The case of point `pt` (line `pt.slice`, finest index `pt.i`).
fn resolve(plan: &Plan, b: &Bisect, fine: &Axis, pt: Point) -> Result<(CaseParams, Case), Error> {
    let name = plan.axes[b.axis].param;
    let describe = || {
        format!(
            "line {}, {name} = {}",
            pt.slice,
            model::util::fmt_f64(fine.value(pt.i as u64).num().expect("range"))
        )
    };
    let p = crate::refine::spec::slice_params(plan, &b.others, pt.slice).and_then(|mut p| {
        params::set_param(&mut p, name, fine.value(pt.i as u64))?;
        Ok(p)
    });
    crate::refine::spec::point_case(plan, p, &describe)
}

/// The most finest points [`validate_line`] resolves one by one; a longer line has its
/// level-0 points and their finest neighbours resolved.
pub(crate) const VALIDATE_ALL_MAX: u64 = 1 << 20;

/// Resolves the points of every line before anything is written: every finest point when
/// there are at most [`VALIDATE_ALL_MAX`] in all, else the level-0 points and the finest
/// points next to them (the parameter ranges are intervals, so the ends of every level-0
/// cell decide).
pub fn validate_line(plan: &Plan, b: &Bisect) -> Result<(), Error> {
    use rayon::prelude::*;
    let l = &b.lines;
    let fine = l.fine_axis();
    let n = l.fine_points();
    let big = 1u64 << l.levels;
    let idx: Vec<u64> = if n * l.lines <= VALIDATE_ALL_MAX {
        (0..n).collect()
    } else {
        (0..l.n0)
            .flat_map(|a| {
                [
                    a * big,
                    (a * big).saturating_sub(1),
                    (a * big + 1).min(n - 1),
                ]
            })
            .collect()
    };
    (0..l.lines).into_par_iter().try_for_each(|s| {
        idx.iter().try_for_each(|&i| {
            resolve(
                plan,
                b,
                &fine,
                Point {
                    slice: s,
                    i: i as u32,
                    j: 0,
                },
            )
            .map(|_| ())
        })
    })
}

/// The lines shard `shard` owns (contiguous blocks, [`Units::owned`]: shard K of N owns
/// lines `[K·lines/N, (K+1)·lines/N)`), all lines without a shard. Refused: more shards than
/// lines, and a `budget` below the most cases the bisection can run.
pub fn owned_lines(b: &Bisect, shard: Option<Shard>) -> Result<Range<u64>, Error> {
    line_units(b).owned(shard)
}

/// The lines of a 1-D refinement as the [`Units`] shards own.
pub(crate) fn line_units(b: &Bisect) -> Units {
    let l = &b.lines;
    Units {
        count: l.lines,
        unit: "line",
        what: "values of the axes other than the [refine] axis",
        why: "",
        budget: l.budget,
        max_cases: l.max_cases(),
    }
}

/// The columns appended to the row of point `pt`: its level and finest index.
fn extra_columns(l: &Lines, pt: Point) -> Vec<(&'static str, String)> {
    vec![
        (
            COLUMNS_1D[0],
            bisect::line_level(l.levels, pt.i).to_string(),
        ),
        (COLUMNS_1D[1], pt.i.to_string()),
    ]
}

/// Runs the bisection of `plan` by `b` (the lines of `shard`, or all) into `opts.out`
/// (missing or empty; checked before anything is written) and writes `boundary_<axis>.csv`
/// and `summary.json`. A shard's `cases.csv` numbers its own rows from 0; `merge` renumbers.
pub fn run_line(
    plan: &Plan,
    b: &Bisect,
    backend: &dyn Backend,
    opts: &RefineOptions,
    shard: Option<Shard>,
) -> Result<BisectSummary, Error> {
    mode::run(&LineMode::new(plan, b), backend, opts, shard).map(|(s, _)| s)
}

/// The 1-D bisection as a [`Mode`].
pub(super) struct LineMode<'a> {
    plan: &'a Plan,
    b: &'a Bisect,
    /// The refine axis at the finest level.
    fine: Axis,
}

impl<'a> LineMode<'a> {
    pub(super) fn new(plan: &'a Plan, b: &'a Bisect) -> Self {
        LineMode {
            plan,
            b,
            fine: b.lines.fine_axis(),
        }
    }
}

impl Mode for LineMode<'_> {
    type Found = Bisection;
    type Summary = BisectSummary;
    fn plan(&self) -> &Plan {
        self.plan
    }
    fn header(&self) -> Vec<&'static str> {
        header()
    }
    fn max_cases(&self) -> u64 {
        self.b.lines.max_cases()
    }
    fn units(&self) -> Units {
        line_units(self.b)
    }
    fn validate(&self) -> Result<(), Error> {
        validate_line(self.plan, self.b)
    }
    fn resolve(&self, pt: Point) -> Result<(CaseParams, Case), Error> {
        resolve(self.plan, self.b, &self.fine, pt)
    }
    fn extra(&self, pt: Point) -> Vec<(&'static str, String)> {
        extra_columns(&self.b.lines, pt)
    }
    fn refine(&self, own: Range<u64>, b: &mut Batches, pass: Pass) -> Result<Bisection, Error> {
        bisect::bisect_lines(&self.b.lines, own, b, pass)
    }
    fn write(
        &self,
        w: Written,
        batches: &Batches,
        run: Bisection,
    ) -> Result<(BisectSummary, Option<MarkedMap>), Error> {
        let (plan, b) = (self.plan, self.b);
        let file = format!("boundary_{}.csv", plan.axes[b.axis].param);
        model::output::write_atomic(
            w.out.join(&file),
            boundary_csv(plan, b, &run, batches).as_bytes(),
        )?;
        let s = summary(plan, b, &w.info, w.sweep_file, batches, run, file);
        Ok((s, None))
    }
    fn base(s: &mut BisectSummary) -> &mut Summary {
        &mut s.summary
    }
}

/// `boundary_<axis>.csv`: the other axes' values, then [`bisect::boundary_header`].
fn boundary_csv(plan: &Plan, b: &Bisect, run: &Bisection, batches: &Batches) -> String {
    let hdr = columns::header();
    let other_cols: Vec<usize> = b
        .others
        .iter()
        .map(|&a| {
            hdr.iter()
                .position(|h| *h == plan.axes[a].param)
                .expect("axis column")
        })
        .collect();
    let mut text = String::new();
    for &a in &b.others {
        text.push_str(plan.axes[a].param);
        text.push(',');
    }
    let name = plan.axes[b.axis].param;
    text.push_str(&bisect::boundary_header(name));
    text.push('\n');
    let prefix = |line: u64| -> String {
        let d = &batches.done[&Point {
            slice: line,
            i: 0,
            j: 0,
        }];
        other_cols
            .iter()
            .map(|&c| format!("{},", d.fields[c]))
            .collect()
    };
    let spec = params::spec(name).expect("axis param");
    let show = |x: f64| spec.text(model::case::params::Value::Num(x));
    text.push_str(&bisect::boundary_rows(
        &b.lines,
        run,
        &batches.done,
        &prefix,
        &show,
    ));
    text
}

/// `summary.json` of a 1-D refined run.
fn summary(
    plan: &Plan,
    b: &Bisect,
    info: &BackendInfo,
    sweep_file: &str,
    batches: &Batches,
    run: Bisection,
    file: String,
) -> BisectSummary {
    let cases_run = batches.next_id;
    let l = &b.lines;
    BisectSummary {
        summary: batches.summary(plan, sweep_file, info, 0.0, Vec::new()),
        bisect: BisectReport {
            axis: plan.axes[b.axis].param.to_string(),
            rel_tol: l.rel_tol,
            budget: l.budget,
            on: l.on.iter().map(|c| c.name().to_string()).collect(),
            level0_points: l.n0,
            levels: l.levels,
            finest_points: l.fine_points(),
            lines: l.lines,
            batches: run.batches,
            cases_run,
            brackets: run.brackets.len() as u64,
            converged: run.brackets.iter().filter(|k| k.converged).count() as u64,
            budget_exhausted: run.exhausted,
            boundary: file,
        },
    }
}

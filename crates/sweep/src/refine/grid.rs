//! The 2-D refinement of a map ([`run`]): the level-0 grid, then batches of the new points of
//! every cell split, until no cell disagrees, the finest level is reached or the budget would
//! be passed (see the module docs of [`super`] for the rules). `--shard K/N` runs a
//! contiguous block of whole slices ([`owned_slices`], [`run_shard`]) and
//! [`crate::refine::spec::Table::merge`] joins the shards into the unsharded folder.

use crate::engine::{Shard, Summary};
use crate::plan::{Axis, Plan};
use crate::refine::batch::{Batches, Pass, Units};
use crate::refine::mode::{self, Mode, Written};
use crate::refine::output::{self, Sources};
use crate::refine::spec::{COLUMNS, Point, Refine, RefineOptions, RefineSummary, Square};
use crate::refine::tree::{Tree, level_of, per_level};
use model::backend::Backend;
use model::case::{Case, CaseParams};
use model::error::Error;
use model::map_data::MarkedMap;
use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

/// What a map refinement returns: its summary and, with `opts.picture` and one slice, the
/// data of the map picture (`<out>/map_<p1>__<p2>`), which the caller draws.
#[derive(Debug, Clone)]
pub struct MapRun {
    /// What `summary.json` holds.
    pub summary: RefineSummary,
    /// The map picture of the one slice, when asked for.
    pub picture: Option<MarkedMap>,
}

/// Runs the refinement of `plan` by `r` into `opts.out` (missing or empty; checked before
/// anything is written) and writes the map, the boundaries and `summary.json`; returns the
/// picture's data with them.
pub fn run(
    plan: &Plan,
    r: &Refine,
    backend: &dyn Backend,
    opts: &RefineOptions,
) -> Result<MapRun, Error> {
    run_shard(plan, r, backend, opts, None)
}

/// The slices shard `shard` owns (contiguous blocks, [`Units::owned`]: shard K of N owns
/// slices `[K·slices/N, (K+1)·slices/N)`), all slices without a shard. Refused: more shards
/// than slices (a slice cannot be split: its cells depend on their neighbours' points), and
/// a `budget` below the dense finest grid (a budget is global to the run).
pub fn owned_slices(r: &Refine, shard: Option<Shard>) -> Result<Range<u64>, Error> {
    slice_units(r).owned(shard)
}

/// The slices of a map refinement as the [`Units`] shards own.
pub(crate) fn slice_units(r: &Refine) -> Units {
    Units {
        count: r.slices,
        unit: "slice",
        what: "values of the axes other than the two [refine] axes",
        why: ", not cells (a cell is split when a point its neighbours ran on a shared edge disagrees: hanging nodes and reopened cells chain along a boundary across the whole slice, so one slice cannot be split among shards that do not talk; docs/REFINE.md says what to do with a single slice)",
        budget: r.budget,
        max_cases: r.dense_at(r.levels),
    }
}

/// [`run`] of the slices of `shard` (all without one): its `cases.csv` numbers its own rows
/// from 0, its map and boundaries hold its own slices; `state.json` records `shard` with the
/// unsharded run's fingerprint and `n_cases`, so the folder resumes only as the same shard.
pub fn run_shard(
    plan: &Plan,
    r: &Refine,
    backend: &dyn Backend,
    opts: &RefineOptions,
    shard: Option<Shard>,
) -> Result<MapRun, Error> {
    let (summary, picture) = mode::run(&MapMode::new(plan, r), backend, opts, shard)?;
    Ok(MapRun { summary, picture })
}

/// The map refinement as a [`Mode`].
pub(super) struct MapMode<'a> {
    plan: &'a Plan,
    r: &'a Refine,
    /// The two refine axes at the finest level.
    fine: (Axis, Axis),
}

impl<'a> MapMode<'a> {
    pub(super) fn new(plan: &'a Plan, r: &'a Refine) -> Self {
        let fine = (r.fine_axis(plan, 0), r.fine_axis(plan, 1));
        MapMode { plan, r, fine }
    }
}

impl Mode for MapMode<'_> {
    type Found = Tree;
    type Summary = RefineSummary;
    fn plan(&self) -> &Plan {
        self.plan
    }
    fn header(&self) -> Vec<&'static str> {
        crate::refine::spec::header()
    }
    fn max_cases(&self) -> u64 {
        self.r.dense_at(self.r.levels)
    }
    fn units(&self) -> Units {
        slice_units(self.r)
    }
    fn validate(&self) -> Result<(), Error> {
        crate::refine::spec::validate(self.plan, self.r)
    }
    fn resolve(&self, pt: Point) -> Result<(CaseParams, Case), Error> {
        crate::refine::spec::resolve_point(self.plan, self.r, &self.fine, pt)
    }
    fn extra(&self, pt: Point) -> Vec<(&'static str, String)> {
        extra_columns(self.r, pt)
    }
    fn refine(&self, own: Range<u64>, b: &mut Batches, pass: Pass) -> Result<Tree, Error> {
        refine_cells(self.r, own, b, pass)
    }
    fn write(
        &self,
        w: Written,
        b: &Batches,
        tree: Tree,
    ) -> Result<(RefineSummary, Option<MarkedMap>), Error> {
        finish(self.plan, self.r, &self.fine, b, tree, w)
    }
    fn base(s: &mut RefineSummary) -> &mut Summary {
        &mut s.summary
    }
}

/// The columns appended to the row of point `pt`: its level and finest indices.
fn extra_columns(r: &Refine, pt: Point) -> Vec<(&'static str, String)> {
    vec![
        (
            COLUMNS[0],
            crate::refine::spec::point_level(r.levels, pt).to_string(),
        ),
        (COLUMNS[1], pt.i.to_string()),
        (COLUMNS[2], pt.j.to_string()),
    ]
}

/// Writes the map and the boundaries of the slices `w.own` after the last batch; returns the
/// summary (its timing: the cases this invocation computed, wall time 0) and, with
/// `w.picture` and one slice, the map picture's data.
fn finish(
    plan: &Plan,
    r: &Refine,
    fine: &(Axis, Axis),
    b: &Batches,
    tree: Tree,
    w: Written,
) -> Result<(RefineSummary, Option<MarkedMap>), Error> {
    let per_level = per_level(r, &b.done, &tree);
    let src = Sources::new(r, w.own.clone(), &tree.leaves, &b.done);
    let stem = output::write_map(plan, r, fine, &src, w.out)?;
    let boundaries = output::write_boundaries(plan, r, fine, &src, w.out)?;
    let picture = (w.picture && r.slices == 1)
        .then(|| output::picture(plan, r, fine, &|k| src.get(k), stem.clone(), ""));
    let s = output::summary(
        plan,
        r,
        (&w.info, w.sweep_file),
        b,
        output::Outcomes {
            tree,
            per_level,
            boundaries,
            stem,
            dense: r.dense_at(r.levels) / r.slices * (w.own.end - w.own.start),
        },
    );
    Ok((s, picture))
}

/// The level-0 grid of the slices `own`, and its cells.
fn level0(r: &Refine, own: Range<u64>) -> (Vec<Point>, Vec<Square>) {
    let big = 1u32 << r.levels;
    let mut pts = Vec::new();
    let mut active = Vec::new();
    for s in own {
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
    (pts, active)
}

/// Runs batch 0 (the level-0 grid of the slices `own`), then one batch per round of splits.
/// Slices are independent (a cell looks only at points of its own slice, and the edge points
/// it checks are those at multiples of its slice's finest spacing, a multiple of `step`), so
/// the points run for a block of slices are, batch by batch, those of the whole run
/// restricted to the block, in the same order; a block's run ends when its slices stop.
fn refine_cells(r: &Refine, own: Range<u64>, b: &mut Batches, pass: Pass) -> Result<Tree, Error> {
    let big = 1u32 << r.levels;
    let (pts, mut active) = level0(r, own);
    b.batch(pass.backend, &pts, pass.chunk)?;
    if !pass.quiet {
        eprintln!(
            "refine batch 0 (level 0): {} cases ({} of budget {})",
            pts.len(),
            b.next_id,
            r.budget
        );
    }
    let mut t = Tree {
        leaves: BTreeSet::new(),
        batches: vec![pts.len() as u64],
        split_per_level: vec![0u64; r.levels as usize + 1],
        exhausted: false,
    };
    // Finest spacing run so far.
    let mut step = big;
    loop {
        let split = select_splits(r, b, &mut t.leaves, &mut active, step);
        if split.is_empty() {
            break;
        }
        let new = new_points(&split, &b.done);
        if b.next_id + new.len() as u64 > r.budget {
            t.exhausted = true;
            if !pass.quiet {
                eprintln!(
                    "refine batch {}: {} new cases would pass budget {} ({} run); stopping",
                    t.batches.len(),
                    new.len(),
                    r.budget,
                    b.next_id
                );
            }
            t.leaves.extend(split);
            break;
        }
        for &(h, _) in &split {
            t.split_per_level[level_of(r, h) as usize] += 1;
        }
        b.batch(pass.backend, &new, pass.chunk)?;
        if !pass.quiet {
            progress(r, &t, &new, b.next_id, split.len());
        }
        t.batches.push(new.len() as u64);
        step = step.min(split.iter().map(|&(h, _)| h / 2).min().unwrap_or(step));
        active = children(&split);
    }
    t.leaves.extend(active.iter().copied());
    Ok(t)
}

/// Reopens the leaves whose edges now hold a disagreeing point (run for a refined
/// neighbour) and splits the active cells (with the reopened ones) that are above
/// `min_level` or disagree; the others become leaves. Returns the cells to split.
fn select_splits(
    r: &Refine,
    b: &Batches,
    leaves: &mut BTreeSet<Square>,
    active: &mut Vec<Square>,
    step: u32,
) -> Vec<Square> {
    let reopened: Vec<Square> = leaves
        .iter()
        .filter(|&&(h, c)| h > 1 && disagree(r, &b.done, c, h, step))
        .copied()
        .collect();
    for x in &reopened {
        leaves.remove(x);
    }
    active.extend(reopened);
    active.sort();
    active.dedup();
    let (split, kept): (Vec<Square>, Vec<Square>) = active.iter().partition(|&&(h, c)| {
        h > 1 && (level_of(r, h) < r.min_level || disagree(r, &b.done, c, h, step))
    });
    leaves.extend(kept);
    split
}

/// The corners of the children of `split` not run yet, sorted and deduplicated.
fn new_points(split: &[Square], done: &BTreeMap<Point, crate::refine::spec::Done>) -> Vec<Point> {
    let mut new = BTreeSet::new();
    for &(h, c) in split {
        let half = h / 2;
        for a in 0..3 {
            for b in 0..3 {
                let p = Point {
                    slice: c.slice,
                    i: c.i + a * half,
                    j: c.j + b * half,
                };
                if !done.contains_key(&p) {
                    new.insert(p);
                }
            }
        }
    }
    new.into_iter().collect()
}

/// The four children of every cell of `split`.
fn children(split: &[Square]) -> Vec<Square> {
    split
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
        .collect()
}

/// The progress line of a batch of `new` points from `n_split` cells split.
fn progress(r: &Refine, t: &Tree, new: &[Point], run: u64, n_split: usize) {
    let lv: BTreeSet<u32> = new
        .iter()
        .map(|&p| crate::refine::spec::point_level(r.levels, p))
        .collect();
    eprintln!(
        "refine batch {} (level {}): {} new cases ({} of budget {}), from {} cells split",
        t.batches.len(),
        lv.iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        new.len(),
        run,
        r.budget,
        n_split
    );
}

/// Whether the points run on the boundary of the cell at `c` with side `h` (its corners,
/// and the points at multiples of `step` along its edges that neighbours' refinement ran)
/// disagree on any criterion.
fn disagree(
    r: &Refine,
    done: &BTreeMap<Point, crate::refine::spec::Done>,
    c: Point,
    h: u32,
    step: u32,
) -> bool {
    let at = |di: u32, dj: u32| {
        done.get(&Point {
            slice: c.slice,
            i: c.i + di,
            j: c.j + dj,
        })
    };
    let first = at(0, 0).expect("cell corners have run");
    let mut pts: Vec<&crate::refine::spec::Done> = [(h, 0), (0, h), (h, h)]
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
    r.on.iter().any(|crit| {
        let c0 = crit.class(first);
        pts.iter().any(|p| crit.class(p) != c0)
    })
}

//! 1-D refinement: batched bisection of boundaries along lines ([`bisect_lines`]), for a
//! `[refine]` table on one range axis ([`run`]) and for `rotorsweep boundary`.
//!
//! Lines. The refine axis's `n0` points (its `[[axis]]` range) are the level-0 points of every
//! line; a line is one value of every other axis (a slice, grid order, last axis fastest).
//! Points are named by their index on the finest grid of the line, `(n0 − 1)·2^L + 1` points
//! of the same range, so the level-0 points are exactly the axis's own values and a point of
//! level l is exactly point `i` of a dense range with `(n0 − 1)·2^l + 1` steps.
//!
//! Brackets. For each line and criterion, every pair of neighbouring level-0 points whose
//! classes differ ([`Criterion`]: the outcome, or the side of the threshold with NaN a side of
//! its own) is a bracket `[lo, hi]`. Each level runs the midpoint of every open bracket of
//! every line and criterion as ONE batch (sorted by line and index, deduplicated: criteria
//! sharing a midpoint run it once) and keeps the half whose ends differ: `hi = mid` when
//! `class(mid) != class(lo)`, else `lo = mid`. A bracket is closed when its relative width
//! `|x_hi − x_lo| / min(|x_lo|, |x_hi|) <= rel_tol` (converged) or when the batch would pass
//! the budget (not converged). L is the least level at which every finest cell of the axis is
//! narrower than `rel_tol` relatively, so every bracket converges by level L; the axis must
//! not contain 0 (a relative width there is meaningless). One crossing is followed per
//! bracket: a level-0 cell crossed several times by one criterion reports one of them.

use crate::plan::Axis;
use crate::refine::batch::{Batches, Pass};
use crate::refine::spec::{Criterion, Done, Point};
use model::error::Error;
use std::collections::{BTreeMap, BTreeSet};

/// Columns a 1-D refinement appends to every `cases.csv` row: the point's level and its index
/// on the line's finest grid.
pub(crate) const COLUMNS_1D: [&str; 2] = ["level", "fine_i"];

/// The most levels of a line (finest indices stay in u32).
pub(crate) const MAX_LEVELS_1D: u32 = 31;

/// The lines of a bisection.
#[derive(Debug, Clone, PartialEq)]
pub struct Lines {
    /// Criteria.
    pub on: Vec<Criterion>,
    /// Level-0 points per line.
    pub n0: u64,
    /// Finest level L.
    pub levels: u32,
    /// The refine axis as given (level 0).
    pub axis: Axis,
    /// Relative width to reach.
    pub rel_tol: f64,
    /// Number of lines.
    pub lines: u64,
    /// Most cases in all.
    pub budget: u64,
}

impl Lines {
    /// Points of the finest grid of a line.
    pub(crate) fn fine_points(&self) -> u64 {
        (self.n0 - 1) * (1u64 << self.levels) + 1
    }

    /// The finest grid of a line.
    pub fn fine_axis(&self) -> Axis {
        fine_axis(&self.axis, self.fine_points())
    }

    /// The most cases a bisection can run: every level-0 point and, for every level-0 cell
    /// and criterion, one midpoint per level.
    pub fn max_cases(&self) -> u64 {
        self.lines * (self.n0 + (self.n0 - 1) * self.on.len() as u64 * self.levels as u64)
    }
}

/// Range axis `a` with `steps` points.
fn fine_axis(a: &Axis, steps: u64) -> Axis {
    match *a {
        Axis::Range {
            start, stop, log, ..
        } => Axis::Range {
            start,
            stop,
            steps,
            log,
        },
        _ => unreachable!("checked: a range axis"),
    }
}

/// Relative width of `[x, y]`: `|y − x| / min(|x|, |y|)`.
pub fn rel_width(x: f64, y: f64) -> f64 {
    (y - x).abs() / x.abs().min(y.abs())
}

/// The least level L (at most [`MAX_LEVELS_1D`], and with `(n0 − 1)·2^L + 1` in u32) at
/// which every finest cell of range `axis` is at most `rel_tol` wide relatively; `None` when
/// there is none. The spacing inside a level-0 cell is monotone (linear or geometric), so
/// its first and last finest cells are the widest relatively.
pub fn levels_for(axis: &Axis, rel_tol: f64) -> Option<u32> {
    let n0 = axis.len();
    let num = |a: &Axis, k: u64| a.value(k).num().expect("numeric range");
    for l in 0..=MAX_LEVELS_1D {
        let steps = (n0 - 1).checked_mul(1u64 << l)?.checked_add(1)?;
        if steps > u32::MAX as u64 {
            return None;
        }
        let f = fine_axis(axis, steps);
        let k = 1u64 << l;
        let ok = (0..n0 - 1).all(|c| {
            let (a, b) = (c * k, (c + 1) * k);
            rel_width(num(&f, a), num(&f, a + 1)) <= rel_tol
                && rel_width(num(&f, b - 1), num(&f, b)) <= rel_tol
        });
        if ok {
            return Some(l);
        }
    }
    None
}

/// A bracket of one line and criterion: the classes at `lo` and `hi` differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bracket {
    /// Line (slice).
    pub line: u64,
    /// Criterion (index into `on`).
    pub crit: usize,
    /// Its number among the brackets of this line and criterion, in axis order.
    pub crossing: u32,
    /// Lower end (finest index).
    pub lo: u32,
    /// Upper end (finest index).
    pub hi: u32,
    /// Relative width reached.
    pub converged: bool,
}

/// What a bisection did.
#[derive(Debug, Clone)]
pub struct Bisection {
    /// Every bracket, by line, criterion and crossing.
    pub brackets: Vec<Bracket>,
    /// Cases per batch (batch 0: the level-0 points).
    pub batches: Vec<u64>,
    /// A batch was not run because it would pass the budget.
    pub exhausted: bool,
}

/// The level of finest index `i` on a line of `levels` levels.
pub(crate) fn line_level(levels: u32, i: u32) -> u32 {
    levels - i.trailing_zeros().min(levels)
}

/// The point of finest index `i` on `line`.
fn at(line: u64, i: u32) -> Point {
    Point {
        slice: line,
        i,
        j: 0,
    }
}

/// Runs the level-0 points of the lines `own` (all of `0..l.lines`, or a shard's block), then
/// one batch of midpoints per level until every bracket of them is closed. Lines are
/// independent: the points run for a block of lines are, batch by batch, those of the whole
/// run restricted to the block, in the same order.
pub fn bisect_lines(
    l: &Lines,
    own: std::ops::Range<u64>,
    b: &mut Batches,
    pass: Pass,
) -> Result<Bisection, Error> {
    let big = 1u32 << l.levels;
    let n_lines = own.end - own.start;
    let pts: Vec<Point> = own
        .clone()
        .flat_map(|s| (0..l.n0 as u32).map(move |a| at(s, a * big)))
        .collect();
    b.batch(pass.backend, &pts, pass.chunk)?;
    if !pass.quiet {
        eprintln!(
            "bisect batch 0 (level 0): {} cases on {} lines",
            pts.len(),
            n_lines
        );
    }
    let fine = l.fine_axis();
    let mut run = Bisection {
        brackets: level0_brackets(l, own, &b.done),
        batches: vec![pts.len() as u64],
        exhausted: false,
    };
    let x = |i: u32| fine.value(i as u64).num().expect("numeric range");
    for level in 1.. {
        for k in run.brackets.iter_mut() {
            k.converged = rel_width(x(k.lo), x(k.hi)) <= l.rel_tol;
        }
        let open: Vec<usize> = (0..run.brackets.len())
            .filter(|&k| !run.brackets[k].converged && run.brackets[k].hi - run.brackets[k].lo > 1)
            .collect();
        if open.is_empty() {
            break;
        }
        let mid = |k: &Bracket| at(k.line, k.lo + (k.hi - k.lo) / 2);
        let new: Vec<Point> = open
            .iter()
            .map(|&k| mid(&run.brackets[k]))
            .filter(|p| !b.done.contains_key(p))
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        if b.next_id + new.len() as u64 > l.budget {
            run.exhausted = true;
            if !pass.quiet {
                eprintln!(
                    "bisect batch {}: {} new cases would pass budget {} ({} run); stopping",
                    run.batches.len(),
                    new.len(),
                    l.budget,
                    b.next_id
                );
            }
            break;
        }
        if !new.is_empty() {
            b.batch(pass.backend, &new, pass.chunk)?;
            if !pass.quiet {
                eprintln!(
                    "bisect batch {} (level {level}): {} midpoints ({} open brackets, {} of budget {})",
                    run.batches.len(),
                    new.len(),
                    open.len(),
                    b.next_id,
                    l.budget
                );
            }
            run.batches.push(new.len() as u64);
        }
        for k in open {
            let br = &mut run.brackets[k];
            let m = mid(br);
            let crit = &l.on[br.crit];
            if crit.class(&b.done[&m]) != crit.class(&b.done[&at(br.line, br.lo)]) {
                br.hi = m.i;
            } else {
                br.lo = m.i;
            }
        }
    }
    Ok(run)
}

/// The brackets of the level-0 points: neighbours whose classes differ.
fn level0_brackets(
    l: &Lines,
    own: std::ops::Range<u64>,
    done: &BTreeMap<Point, Done>,
) -> Vec<Bracket> {
    let big = 1u32 << l.levels;
    let mut out = Vec::new();
    for line in own {
        for (c, crit) in l.on.iter().enumerate() {
            let mut crossing = 0;
            for a in 0..l.n0 as u32 - 1 {
                let (lo, hi) = (a * big, (a + 1) * big);
                if crit.class(&done[&at(line, lo)]) != crit.class(&done[&at(line, hi)]) {
                    out.push(Bracket {
                        line,
                        crit: c,
                        crossing,
                        lo,
                        hi,
                        converged: false,
                    });
                    crossing += 1;
                }
            }
        }
    }
    out
}

/// The header of `boundary_<axis>.csv` after the other axes' columns.
pub fn boundary_header(axis: &str) -> String {
    crate::refine::docs::BOUNDARY_1D_DOCS
        .iter()
        .map(|(k, _)| k.replace("AXIS", axis))
        .collect::<Vec<_>>()
        .join(",")
}

/// The rows of `boundary_<axis>.csv` (no header): per bracket, `prefix(line)` (the other
/// axes' values, each followed by a comma), the criterion, the crossing, the bracket in axis
/// units (`text` prints an axis value as `cases.csv` does), the class field at each end (the
/// outcome, or the metric as written), the relative width, converged, and the two case ids.
pub fn boundary_rows(
    l: &Lines,
    run: &Bisection,
    done: &BTreeMap<Point, Done>,
    prefix: &dyn Fn(u64) -> String,
    text: &dyn Fn(f64) -> String,
) -> String {
    let fine = l.fine_axis();
    let x = |i: u32| fine.value(i as u64).num().expect("numeric range");
    let mut s = String::new();
    for k in &run.brackets {
        let crit = &l.on[k.crit];
        let (dl, dh) = (&done[&at(k.line, k.lo)], &done[&at(k.line, k.hi)]);
        s.push_str(&format!(
            "{}{},{},{},{},{},{},{},{},{},{}\n",
            prefix(k.line),
            crit.name(),
            k.crossing,
            text(x(k.lo)),
            text(x(k.hi)),
            crit.shown(dl),
            crit.shown(dh),
            model::util::fmt_f64(rel_width(x(k.lo), x(k.hi))),
            k.converged,
            dl.case_id,
            dh.case_id
        ));
    }
    s
}

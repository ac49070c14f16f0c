//! What the refinement of a map's cells left ([`Tree`]) and its numbers per level: made by
//! `grid.rs` and written by `output.rs`, so both take it from here.

use crate::refine::spec::{Done, Level, Point, Refine, Square, point_level};
use std::collections::{BTreeMap, BTreeSet};

/// What the refinement of the cells left: the leaves and the numbers of `summary.json`.
pub(super) struct Tree {
    /// Cells not split: (side h, lower corner).
    pub leaves: BTreeSet<Square>,
    /// Cases per batch, in order.
    pub batches: Vec<u64>,
    /// Cells split per level.
    pub split_per_level: Vec<u64>,
    /// A batch was not run because it would pass the budget.
    pub exhausted: bool,
}

/// The level of a cell of side `h`.
pub(super) fn level_of(r: &Refine, h: u32) -> u32 {
    r.levels - h.trailing_zeros()
}

/// Cases, cells split and cells kept per level.
pub(super) fn per_level(r: &Refine, done: &BTreeMap<Point, Done>, t: &Tree) -> Vec<Level> {
    let mut per_level: Vec<Level> = (0..=r.levels)
        .map(|l| Level {
            level: l,
            cases: 0,
            cells_split: t.split_per_level[l as usize],
            cells_kept: 0,
        })
        .collect();
    for p in done.keys() {
        per_level[point_level(r.levels, *p) as usize].cases += 1;
    }
    for &(h, _) in &t.leaves {
        per_level[level_of(r, h) as usize].cells_kept += 1;
    }
    per_level
}

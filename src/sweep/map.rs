//! Stability maps, the one worst-case reduction: for a pair of grid axes (p1, p2), one cell
//! per (p1, p2) index pair, the other axes reduced to their worst case: the highest-ranked
//! outcome (touchdown > diverged > unsettled > stable) wins; among cases with that outcome,
//! the largest peak displacement max(`peak_orbit_a_m`, `peak_orbit_b_m`) (NaN counts as
//! largest); on a tie, the first case. The cell keeps that case's outcome and metrics exactly
//! as `cases.csv` wrote them, and the maximum over all its cases of the linear columns
//! [`MAX_COLUMNS`] that the file has (NaN ignored).
//!
//! `map_<p1>__<p2>.csv` ([`MapAcc::csv`]) is the long form `p1,p2,outcome,<metrics>`, p1
//! varying slowest; `rotorsweep plot` draws the same cells ([`crate::plot::sweep_dir`]).

use super::cases::{Header, Row};
use super::plan::Plan;
use crate::error::Error;
use crate::metrics::{METRIC_NAMES, Outcome};

/// Columns whose maximum over a cell's cases each cell keeps (when `cases.csv` has them): the
/// linear stability boundary, the ISO 14839-3 sensitivity and the shell-mode margin (MODEL.md
/// §10; it depends on beta and E only, so a cell's cases share it when beta is a map axis).
pub const MAX_COLUMNS: [&str; 3] = ["max_re_eig_per_s", "sensitivity_peak_db", "shell_margin"];

/// Rank of an outcome in the worst-case reduction (higher is worse).
pub fn rank(o: Outcome) -> u8 {
    match o {
        Outcome::Stable => 0,
        Outcome::Unsettled => 1,
        Outcome::Diverged => 2,
        Outcome::Touchdown => 3,
    }
}

/// The worst case of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Its case id.
    pub id: u64,
    /// Its outcome.
    pub outcome: Outcome,
    /// Its peak displacement (m; infinity for NaN).
    pub peak: f64,
    /// Its p1 and p2 values as written.
    pub p: (String, String),
    /// `outcome,<metrics>` as written.
    pub tail: String,
    /// Per [`MAX_COLUMNS`] entry: the maximum over the cell's cases (NaN: none or absent).
    pub max: [f64; MAX_COLUMNS.len()],
}

impl Cell {
    /// Whether `self` is worse than `other` (ties go to the smaller case id, the first case).
    pub fn worse_than(&self, other: &Cell) -> bool {
        let (r, s) = (rank(self.outcome), rank(other.outcome));
        r > s
            || (r == s
                && (self.peak > other.peak || (self.peak == other.peak && self.id < other.id)))
    }

    /// Metric `name` of the worst case (NaN when it is not a metric or not a number).
    pub fn metric(&self, name: &str) -> f64 {
        METRIC_NAMES
            .iter()
            .position(|m| *m == name)
            .and_then(|k| self.tail.split(',').nth(k + 1))
            .and_then(|s| s.parse().ok())
            .unwrap_or(f64::NAN)
    }

    /// Joins `other` (the same cell's reduction over other cases) into `self`.
    pub fn merge(&mut self, other: &Cell) {
        let max = std::array::from_fn(|k| self.max[k].max(other.max[k]));
        if other.worse_than(self) {
            *self = other.clone();
        }
        self.max = max;
    }
}

/// A map being accumulated from `cases.csv` rows.
#[derive(Debug)]
pub struct MapAcc {
    /// The two axes (indices into the plan's axes).
    pub axes: (usize, usize),
    names: (&'static str, &'static str),
    cols: (usize, usize),
    peak_cols: (usize, usize),
    tail_cols: Vec<usize>,
    max_cols: [Option<usize>; MAX_COLUMNS.len()],
    len2: u64,
    cells: Vec<Option<Cell>>,
}

impl MapAcc {
    /// A map of axes `a1` × `a2` of `plan` reading rows with columns `header`.
    pub fn new(plan: &Plan, a1: usize, a2: usize, header: &Header) -> Result<Self, Error> {
        let (n1, n2) = (plan.axes[a1].param, plan.axes[a2].param);
        let mut tail_cols = vec![header.col("outcome")?];
        for m in METRIC_NAMES {
            tail_cols.push(header.col(m)?);
        }
        let len1 = plan.axes[a1].axis.len();
        let len2 = plan.axes[a2].axis.len();
        Ok(MapAcc {
            axes: (a1, a2),
            names: (n1, n2),
            cols: (header.col(n1)?, header.col(n2)?),
            peak_cols: (header.col("peak_orbit_a_m")?, header.col("peak_orbit_b_m")?),
            tail_cols,
            max_cols: MAX_COLUMNS.map(|c| header.find(c)),
            len2,
            cells: vec![None; (len1 * len2) as usize],
        })
    }

    /// Adds case `id`'s row (its outcome already read).
    pub fn add(&mut self, plan: &Plan, id: u64, outcome: Outcome, row: &Row) {
        let (a1, a2) = self.axes;
        let cell = (plan.axis_index(id, a1) * self.len2 + plan.axis_index(id, a2)) as usize;
        let (pa, pb) = (row.num(self.peak_cols.0), row.num(self.peak_cols.1));
        // NaN (a diverged case) counts as the largest displacement.
        let peak = if pa.is_nan() || pb.is_nan() {
            f64::INFINITY
        } else {
            pa.max(pb)
        };
        let max = self.max_cols.map(|c| c.map_or(f64::NAN, |c| row.num(c)));
        let worse = match &self.cells[cell] {
            None => true,
            Some(c) => {
                let (r, s) = (rank(outcome), rank(c.outcome));
                r > s || (r == s && peak > c.peak)
            }
        };
        if worse {
            let tail = self
                .tail_cols
                .iter()
                .map(|&c| row.get(c))
                .collect::<Vec<_>>()
                .join(",");
            let old_max = self.cells[cell].as_ref().map(|c| c.max);
            self.cells[cell] = Some(Cell {
                id,
                outcome,
                peak,
                p: (
                    row.get(self.cols.0).to_string(),
                    row.get(self.cols.1).to_string(),
                ),
                tail,
                max,
            });
            if let (Some(c), Some(m)) = (self.cells[cell].as_mut(), old_max) {
                c.max = std::array::from_fn(|k| c.max[k].max(m[k]));
            }
        } else if let Some(c) = self.cells[cell].as_mut() {
            c.max = std::array::from_fn(|k| c.max[k].max(max[k]));
        }
    }

    /// The cells, p1 index slowest: cell `i1 * len2 + i2` (None: no case seen).
    pub fn cells(&self) -> &[Option<Cell>] {
        &self.cells
    }

    /// `map_<p1>__<p2>` (the file stem of the map and its pictures).
    pub fn stem(&self) -> String {
        format!("map_{}__{}", self.names.0, self.names.1)
    }

    /// `map_<p1>__<p2>.csv`.
    pub fn file_name(&self) -> String {
        format!("{}.csv", self.stem())
    }

    /// The map as CSV text.
    pub fn csv(&self) -> String {
        let mut s = format!(
            "{},{},outcome,{}\n",
            self.names.0,
            self.names.1,
            METRIC_NAMES.join(",")
        );
        for c in self.cells.iter().flatten() {
            s.push_str(&format!("{},{},{}\n", c.p.0, c.p.1, c.tail));
        }
        s
    }
}

/// Reads every row of a finished sweep's `cases.csv` (cases `first_case..`) once: calls
/// `each` per row with its outcome, and feeds the maps.
pub fn reduce(
    plan: &Plan,
    rd: &mut super::cases::CasesReader,
    first_case: u64,
    maps: &mut [MapAcc],
    mut each: impl FnMut(u64, Outcome),
) -> Result<(), Error> {
    let outcome_col = rd.header()?.col("outcome")?;
    let path = rd.path().to_path_buf();
    rd.for_each_case(first_case, |_, id, row| {
        let outcome = row.outcome(outcome_col).ok_or_else(|| {
            Error::Input(format!(
                "{}: row {}: outcome {:?} is not stable/unsettled/diverged/touchdown",
                path.display(),
                row.index + 1,
                row.get(outcome_col)
            ))
        })?;
        each(id, outcome);
        for m in maps.iter_mut() {
            m.add(plan, id, outcome, &row);
        }
        Ok(())
    })
}

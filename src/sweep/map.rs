//! Stability maps: for a pair of grid axes (p1, p2), one row per (p1, p2) cell in long form,
//! `p1,p2,outcome,<metrics>`, p1 varying slowest. The other axes are reduced to their worst
//! case: the highest-ranked outcome (touchdown > diverged > unsettled > stable) wins; among
//! cases with that outcome, the largest peak displacement
//! max(`peak_orbit_a_m`, `peak_orbit_b_m`) (NaN counts as largest); on a tie, the first case.
//! The row carries that case's outcome and metrics exactly as `cases.csv` wrote them.

use super::plan::Plan;
use crate::error::Error;
use crate::metrics::{METRIC_NAMES, Outcome};

/// Rank of an outcome in the worst-case reduction (higher is worse).
pub fn rank(o: Outcome) -> u8 {
    match o {
        Outcome::Stable => 0,
        Outcome::Unsettled => 1,
        Outcome::Diverged => 2,
        Outcome::Touchdown => 3,
    }
}

#[derive(Debug, Clone)]
struct Cell {
    rank: u8,
    peak: f64,
    p1: String,
    p2: String,
    tail: String,
}

/// A map being accumulated from `cases.csv` rows.
#[derive(Debug)]
pub struct MapAcc {
    a1: usize,
    a2: usize,
    names: (String, String),
    cols: (usize, usize),
    peak_cols: (usize, usize),
    tail_cols: Vec<usize>,
    len2: u64,
    cells: Vec<Option<Cell>>,
}

impl MapAcc {
    /// A map of axes `a1` × `a2` of `plan` reading rows with columns `header`.
    pub fn new(plan: &Plan, a1: usize, a2: usize, header: &[String]) -> Result<Self, Error> {
        let col = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| Error::Input(format!("cases.csv has no column {name}")))
        };
        let (n1, n2) = (plan.axes[a1].param, plan.axes[a2].param);
        let mut tail_cols = vec![col("outcome")?];
        for m in METRIC_NAMES {
            tail_cols.push(col(m)?);
        }
        let len1 = plan.axes[a1].axis.len();
        let len2 = plan.axes[a2].axis.len();
        Ok(MapAcc {
            a1,
            a2,
            names: (n1.to_string(), n2.to_string()),
            cols: (col(n1)?, col(n2)?),
            peak_cols: (col("peak_orbit_a_m")?, col("peak_orbit_b_m")?),
            tail_cols,
            len2,
            cells: vec![None; (len1 * len2) as usize],
        })
    }

    /// Adds case `id`'s row.
    pub fn add(&mut self, plan: &Plan, id: u64, outcome: Outcome, fields: &[&str]) {
        let cell =
            (plan.axis_index(id, self.a1) * self.len2 + plan.axis_index(id, self.a2)) as usize;
        let num = |c: usize| fields[c].parse::<f64>().unwrap_or(f64::NAN);
        let (pa, pb) = (num(self.peak_cols.0), num(self.peak_cols.1));
        // NaN (a diverged case) counts as the largest displacement.
        let peak = if pa.is_nan() || pb.is_nan() {
            f64::INFINITY
        } else {
            pa.max(pb)
        };
        let r = rank(outcome);
        let worse = match &self.cells[cell] {
            None => true,
            Some(c) => r > c.rank || (r == c.rank && peak > c.peak),
        };
        if worse {
            let tail = self
                .tail_cols
                .iter()
                .map(|&c| fields[c])
                .collect::<Vec<_>>()
                .join(",");
            self.cells[cell] = Some(Cell {
                rank: r,
                peak,
                p1: fields[self.cols.0].to_string(),
                p2: fields[self.cols.1].to_string(),
                tail,
            });
        }
    }

    /// `map_<p1>__<p2>.csv`.
    pub fn file_name(&self) -> String {
        format!("map_{}__{}.csv", self.names.0, self.names.1)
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
            s.push_str(&format!("{},{},{}\n", c.p1, c.p2, c.tail));
        }
        s
    }
}

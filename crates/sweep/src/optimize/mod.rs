//! Design optimisation (issue 27): the `[optimize]` table of a sweep file. Its variables
//! (parameters with bounds) are searched for the design that minimises or maximises one
//! column under the sweep's `[[constraint]]`s, in generations; every generation is ONE batch
//! through the backend (CPU threads or a GPU), like a refinement's batch.
//!
//! ```toml
//! [optimize]
//! minimize = "worst_sensitivity_peak_db"   # or maximize = "p_feasible_lo" with [uncertain]
//! method = "cmaes"                         # default; "lhs" = the Latin-hypercube baseline
//! budget = 400                             # cases in all ([uncertain] samples included)
//!                                          # (or generations = 60: the budget in generations)
//! seed = 1                                 # default 1
//! population = 6                           # candidates a generation (default 4 + ⌊3 ln n⌋)
//! sigma0 = 0.3                             # initial step, fraction of each range (cmaes)
//! tol_x = 1e-3                             # "converged" below this spread (cmaes)
//! [[optimize.variable]]
//! param = "p_a_per_m"
//! min = 6000.0
//! max = 40000.0
//! log = true                               # search log(x) (needs min > 0)
//! ```
//!
//! Coordinates. Variable j is searched as u_j ∈ [0, 1]: x = min + (max − min) u, or with
//! `log` x = min (max/min)^u; a whole-number parameter takes x rounded to the nearest whole
//! number. The methods are in [`cmaes`].
//!
//! Candidates. A candidate is the sweep's `[base]` with the variables set; without
//! `[uncertain]` it is one case, with `[uncertain]` it is the table's `samples` cases, sample s
//! drawn exactly as in a tolerance study (the draws depend on the sample only, not on the
//! design: every candidate meets the same draws, "common random numbers").
//!
//! Ranking. Each candidate gets an objective value f (the `cases.csv` column; with
//! `[uncertain]` the `designs.csv` column of its samples, [`crate::designs`]) and is feasible
//! when it did not touch down, every constraint holds ([`crate::constraint::feasible`]) and f
//! is a number. With `[uncertain]` the constraints enter through the designs columns
//! (`p_feasible`, ...), and a candidate is feasible when f is a number. An infeasible case's
//! violation V is the sum of: 1 for a touchdown, 1 for f NaN, and per constraint 1 for a NaN
//! or a failed outcome / zone list, else the amount outside the bound divided by |bound| (1
//! when the bound is 0). Feasible candidates come first by f (minimised: ascending; maximised:
//! descending), then the infeasible ones by V ascending; ties go to the lower candidate index.
//!
//! Budget. `budget` cases give G = ⌊budget / (λ S)⌋ generations of λ candidates (S samples a
//! candidate, 1 without `[uncertain]`); CMA-ES stops early once "converged"
//! ([`cmaes::CmaEs::spread`] < `tol_x`). `lhs` draws one Latin hypercube of G λ points and
//! runs it as G generations of λ, so its history compares with CMA-ES's case for case.
//!
//! Outputs (folder contract):
//! - `cases.csv`: every case run, in run order, the usual columns then [`COLUMNS`]:
//!   `generation`, `candidate` (and `sample` with `[uncertain]`);
//! - `candidates.csv`: one row per candidate: generation, candidate, the variables' values,
//!   `objective`, `feasible`, `violation`, `rank` (in its generation, 0 best);
//! - `history.csv`: per generation: generation, evaluations (cases so far), best (best
//!   feasible objective so far, NaN while none), gen_best, median (of the generation's feasible
//!   objectives), sigma (the spread [`cmaes::CmaEs::spread`] after the update; NaN for lhs),
//!   feasible_fraction;
//! - `best.toml`: a plain sweep file that reruns the best candidate: the sweep file without
//!   `[optimize]`, the variables in `[base]`, its `[uncertain]` and constraints kept;
//! - `summary.json`: the sweep summary plus `optimize` ([`OptimizeReport`]);
//! - pictures (drawn by the caller from [`OptimizeRun`], or from the folder by
//!   [`read_folder`]): `convergence.png`/`.svg` and, for two variables,
//!   `candidates_<p1>__<p2>.png`/`.svg`.
//!
//! Resumable: generation g's candidates depend only on the seed and the rows of generations
//! 0..g, so a killed run's rows on disk are replayed (checked, not computed) through the same
//! state updates and the run goes on from the first missing row, byte-identical
//! ([`crate::refine`]'s folder protocol: lock, `state.json`, `cases.sum`).

pub mod cmaes;
pub(crate) mod docs;
mod folder;
mod parse;
mod run;

pub use folder::{is_optimized, read_folder};
pub use parse::{MAX_VARIABLES, default_population, parse};
pub use run::{Candidate, HistoryRow, OptimizeReport, OptimizeRun, OptimizeSummary, run};

use crate::plan::Plan;

/// The columns an optimisation appends to `cases.csv` rows (`sample` only with `[uncertain]`).
pub const COLUMNS: [&str; 3] = [
    docs::APPENDED_DOCS[0].0,
    docs::APPENDED_DOCS[1].0,
    docs::APPENDED_DOCS[2].0,
];

/// Minimise or maximise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Smaller is better.
    Minimize,
    /// Larger is better.
    Maximize,
}

impl Direction {
    /// `minimize` or `maximize`: the sweep-file key.
    pub fn key(self) -> &'static str {
        match self {
            Direction::Minimize => "minimize",
            Direction::Maximize => "maximize",
        }
    }
}

/// The search method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// CMA-ES ([`cmaes::CmaEs`]).
    CmaEs,
    /// A Latin hypercube of the whole budget ([`cmaes::lhs_point`]).
    Lhs,
}

impl Method {
    /// `cmaes` or `lhs`.
    pub fn name(self) -> &'static str {
        match self {
            Method::CmaEs => "cmaes",
            Method::Lhs => "lhs",
        }
    }
}

/// The objective.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    /// The column.
    pub column: String,
    /// Minimise or maximise it.
    pub direction: Direction,
    /// A `designs.csv` column (with `[uncertain]`), else a `cases.csv` one.
    pub designs: bool,
}

/// One variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The parameter (an entry of the parameter table).
    pub param: &'static str,
    /// Lower bound, in the parameter's unit.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Searched on a log scale.
    pub log: bool,
    /// A whole-number parameter (rounded).
    pub whole: bool,
    /// Line of its table.
    pub line: usize,
}

impl Variable {
    /// The value at normalised coordinate `u` ∈ [0, 1] (rounded for a whole number, kept
    /// inside [min, max]).
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let x = if self.log {
            self.min * (self.max / self.min).powf(u)
        } else {
            self.min + (self.max - self.min) * u
        };
        let x = x.clamp(self.min, self.max);
        if self.whole {
            x.round().clamp(self.min.ceil(), self.max.floor())
        } else {
            x
        }
    }
}

/// The `[optimize]` table, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Optimize {
    /// What is minimised or maximised.
    pub objective: Objective,
    /// The search method.
    pub method: Method,
    /// Cases in all.
    pub budget: u64,
    /// Seed of the search's random numbers.
    pub seed: u64,
    /// Candidates a generation (λ).
    pub population: u64,
    /// Initial step of CMA-ES, a fraction of each range (default 0.3).
    pub sigma0: f64,
    /// CMA-ES stops once its spread is below this (default 1e-3).
    pub tol_x: f64,
    /// The variables, in file order.
    pub variables: Vec<Variable>,
    /// Line of the `[optimize]` table.
    pub line: usize,
}

impl Optimize {
    /// The variables' values at `u`.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(u)
            .map(|(v, &x)| v.value(x))
            .collect()
    }

    /// The most generations the budget allows for `samples` cases a candidate.
    pub fn generations(&self, samples: u64) -> u64 {
        self.budget / (self.population * samples)
    }

    /// The sweep of one candidate: `plan` with the variables set to `values` in `[base]` (its
    /// case s is sample s of the candidate).
    pub fn candidate_plan(&self, plan: &Plan, values: &[f64]) -> Result<Plan, String> {
        let mut p = plan.clone();
        for (v, &x) in self.variables.iter().zip(values) {
            parse::set_number(&mut p.base, v.param, x)?;
        }
        Ok(p)
    }

    /// The sweeps of the box's centre and its 2^n corners (a case's size is largest at an
    /// end of each range).
    pub fn corner_plans(&self, plan: &Plan) -> Result<Vec<Plan>, String> {
        let n = self.variables.len();
        let mut points: Vec<Vec<f64>> = vec![vec![0.5; n]];
        points.extend((0..1u32 << n).map(|c| (0..n).map(|j| ((c >> j) & 1) as f64).collect()));
        points
            .iter()
            .map(|u| self.candidate_plan(plan, &self.values(u)))
            .collect()
    }
}

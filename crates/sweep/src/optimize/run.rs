//! Running an `[optimize]` sweep ([`run`]): the generations as batches of a refinement-style
//! folder ([`crate::refine::mode`]), the ranking of candidates, and the outputs
//! (`candidates.csv`, `history.csv`, `best.toml`, `summary.json`).

use crate::constraint::Constraint;
use crate::engine::Summary;
use crate::optimize::cmaes::{CmaEs, lhs_point};
use crate::optimize::{COLUMNS, Direction, Method, Optimize};
use crate::plan::Plan;
use crate::refine::mode::{self, Mode, Written};
use crate::refine::{Batches, Pass, Point, RefineOptions, Units};
use model::backend::Backend;
use model::case::{Case, CaseParams};
use model::error::Error;
use model::map_data::MarkedMap;
use model::metrics::Outcome;
use model::util::{fmt_f64, sig};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Mutex;

/// One evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its generation.
    pub generation: u64,
    /// Its index in the generation.
    pub index: u64,
    /// The variables' values (as run).
    pub values: Vec<f64>,
    /// The objective (NaN when not a number).
    pub objective: f64,
    /// Feasible (see the module docs of [`crate::optimize`]).
    pub feasible: bool,
    /// Its constraint violation (0 when feasible).
    pub violation: f64,
    /// Its rank in the generation (0 best).
    pub rank: usize,
    /// Its first case id.
    pub first_case: u64,
}

/// One row of `history.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Generation.
    pub generation: u64,
    /// Cases run up to and including this generation.
    pub evaluations: u64,
    /// Best feasible objective so far (NaN while none).
    pub best: f64,
    /// Best feasible objective of this generation.
    pub gen_best: f64,
    /// Median of this generation's feasible objectives.
    pub median: f64,
    /// CMA-ES spread after the update (NaN for lhs).
    pub sigma: f64,
    /// Fraction of this generation's candidates that are feasible.
    pub feasible_fraction: f64,
}

/// The `optimize` part of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeReport {
    /// `cmaes` or `lhs`.
    pub method: String,
    /// The objective column.
    pub objective: String,
    /// `minimize` or `maximize`.
    pub direction: String,
    /// The variables.
    pub variables: Vec<String>,
    /// The budget (cases).
    pub budget: u64,
    /// Candidates a generation.
    pub population: u64,
    /// Generations run.
    pub generations: u64,
    /// Cases run.
    pub cases_run: u64,
    /// `converged` (CMA-ES spread below tol_x) or `budget`.
    pub stopped: String,
    /// Whether any candidate was feasible.
    pub feasible_found: bool,
    /// The best candidate's values (the least-violating one when none is feasible).
    pub best: BTreeMap<String, f64>,
    /// Its objective.
    pub best_objective: f64,
    /// Its generation and index.
    pub best_candidate: [u64; 2],
    /// Cases run until the best candidate was found (its generation's end).
    pub cases_to_best: u64,
}

/// `summary.json` of an optimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeSummary {
    /// The sweep summary.
    #[serde(flatten)]
    pub summary: Summary,
    /// The optimisation.
    pub optimize: OptimizeReport,
}

/// What [`run`] returns: the summary, and the data of the pictures for the caller to draw.
#[derive(Debug, Clone)]
pub struct OptimizeRun {
    /// What `summary.json` holds.
    pub summary: OptimizeSummary,
    /// Every candidate, in run order.
    pub candidates: Vec<Candidate>,
    /// Per generation.
    pub history: Vec<HistoryRow>,
}

/// Runs the optimisation `o` of `plan` into `opts.out` (fresh, or resumed with
/// `opts.resume`) on `backend`.
pub fn run(
    plan: &Plan,
    o: &Optimize,
    backend: &dyn Backend,
    opts: &RefineOptions,
) -> Result<OptimizeRun, Error> {
    let m = OptMode {
        plan,
        o,
        gens: Mutex::new(BTreeMap::new()),
        result: Mutex::new(None),
        sweep_text: &opts.sweep_text,
    };
    let (summary, _) = mode::run(&m, backend, opts, None)?;
    let (candidates, history) = m.result.into_inner().expect("lock").expect("written");
    Ok(OptimizeRun {
        summary,
        candidates,
        history,
    })
}

/// What the loop found.
struct Found {
    candidates: Vec<Candidate>,
    history: Vec<HistoryRow>,
    converged: bool,
}

/// The optimisation as a refinement [`Mode`]: point (slice, i, j) = (generation, candidate,
/// sample).
struct OptMode<'a> {
    plan: &'a Plan,
    o: &'a Optimize,
    /// The sweep of every candidate asked so far, per generation.
    gens: Mutex<BTreeMap<u64, Vec<Plan>>>,
    /// The candidates and history, kept for the caller's pictures.
    result: Mutex<Option<(Vec<Candidate>, Vec<HistoryRow>)>>,
    sweep_text: &'a str,
}

impl OptMode<'_> {
    fn samples(&self) -> u64 {
        self.plan.samples_per_design()
    }
}

impl Mode for OptMode<'_> {
    type Found = Found;
    type Summary = OptimizeSummary;
    fn plan(&self) -> &Plan {
        self.plan
    }
    fn header(&self) -> Vec<&'static str> {
        let mut h = crate::columns::header();
        let n = if self.plan.uncertain.is_some() { 3 } else { 2 };
        h.extend(&COLUMNS[..n]);
        h
    }
    fn max_cases(&self) -> u64 {
        self.o.generations(self.samples()) * self.o.population * self.samples()
    }
    fn units(&self) -> Units {
        Units {
            count: 1,
            unit: "optimisation",
            what: "each generation depends on the last",
            why: "",
            budget: self.o.budget,
            max_cases: self.o.budget,
        }
    }
    fn validate(&self) -> Result<(), Error> {
        Ok(()) // the box's corners and centre were resolved by the parser
    }
    fn resolve(&self, pt: Point) -> Result<(CaseParams, Case), Error> {
        let gens = self.gens.lock().expect("lock");
        let p = &gens[&pt.slice][pt.i as usize];
        crate::engine::resolve_case(p, pt.j as u64)
    }
    fn extra(&self, pt: Point) -> Vec<(&'static str, String)> {
        let mut v = vec![
            (COLUMNS[0], pt.slice.to_string()),
            (COLUMNS[1], pt.i.to_string()),
        ];
        if self.plan.uncertain.is_some() {
            v.push((COLUMNS[2], pt.j.to_string()));
        }
        v
    }
    fn refine(&self, _: Range<u64>, b: &mut Batches, pass: Pass) -> Result<Found, Error> {
        search(self, b, pass)
    }
    fn write(
        &self,
        w: Written,
        b: &Batches,
        found: Found,
    ) -> Result<(OptimizeSummary, Option<MarkedMap>), Error> {
        let s = write_outputs(self, &w, b, &found)?;
        *self.result.lock().expect("lock") = Some((found.candidates, found.history));
        Ok((s, None))
    }
    fn base(s: &mut OptimizeSummary) -> &mut Summary {
        &mut s.summary
    }
}

/// The search: a generation asked, run as one batch, ranked and told, until the budget's
/// generations are run or CMA-ES has converged.
fn search(m: &OptMode, b: &mut Batches, pass: Pass) -> Result<Found, Error> {
    let o = m.o;
    let (lambda, samples) = (o.population, m.samples());
    let gens = o.generations(samples);
    let n = o.variables.len();
    let mut cma = CmaEs::new(n, lambda as usize, o.sigma0, o.seed);
    let mut found = Found {
        candidates: Vec::new(),
        history: Vec::new(),
        converged: false,
    };
    for g in 0..gens {
        let us: Vec<Vec<f64>> = match o.method {
            Method::CmaEs => cma.ask(),
            Method::Lhs => (0..lambda)
                .map(|k| lhs_point(g * lambda + k, gens * lambda, n, o.seed))
                .collect(),
        };
        let values: Vec<Vec<f64>> = us.iter().map(|u| o.values(u)).collect();
        let plans = values
            .iter()
            .map(|v| o.candidate_plan(m.plan, v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(Error::Input)?;
        m.gens.lock().expect("lock").insert(g, plans);
        let points: Vec<Point> = (0..lambda as u32)
            .flat_map(|i| (0..samples as u32).map(move |j| Point { slice: g, i, j }))
            .collect();
        let first = b.next_id;
        b.batch(pass.backend, &points, pass.chunk)?;
        let mut cands: Vec<Candidate> = values
            .into_iter()
            .enumerate()
            .map(|(k, v)| evaluate(m, b, g, k as u64, v, first + k as u64 * samples))
            .collect();
        let order = ranking(&cands, o.objective.direction);
        for (r, &k) in order.iter().enumerate() {
            cands[k].rank = r;
        }
        if o.method == Method::CmaEs {
            cma.tell(&order);
        }
        m.gens.lock().expect("lock").remove(&g);
        let sigma = match o.method {
            Method::CmaEs => cma.spread(),
            Method::Lhs => f64::NAN,
        };
        found.candidates.extend(cands);
        let row = history_row(
            &found,
            g,
            b.next_id,
            sigma,
            lambda as usize,
            o.objective.direction,
        );
        if !pass.quiet {
            eprintln!(
                "generation {g}: {} cases, best {}, median {}, spread {}, feasible {:.2}",
                row.evaluations,
                sig(row.best),
                sig(row.median),
                sig(row.sigma),
                row.feasible_fraction
            );
        }
        found.history.push(row);
        if o.method == Method::CmaEs && sigma < o.tol_x {
            found.converged = true;
            break;
        }
    }
    Ok(found)
}

/// Candidate `k` of generation `g` (values `values`, first case `first`) from its rows.
fn evaluate(m: &OptMode, b: &Batches, g: u64, k: u64, values: Vec<f64>, first: u64) -> Candidate {
    let header = crate::columns::header();
    let col = |c: &str| header.iter().position(|h| *h == c);
    let rows: Vec<&[String]> = (0..m.samples() as u32)
        .map(|j| {
            b.done[&Point {
                slice: g,
                i: k as u32,
                j,
            }]
                .fields
                .as_slice()
        })
        .collect();
    let constraints = &m.plan.constraints;
    let (objective, violation) = if m.o.objective.designs {
        let names = crate::optimize::parse::design_columns(m.plan);
        let feasible = |row: &[String]| {
            let get = |c: &str| col(c).map(|i| row[i].as_str());
            crate::constraint::feasible(constraints, &get)
        };
        let fields = crate::designs::design_fields(m.plan, &rows, &col, &feasible);
        let at = names
            .iter()
            .position(|n| *n == m.o.objective.column)
            .expect("checked by the parser");
        let f = fields[at].parse().unwrap_or(f64::NAN);
        (f, if f.is_nan() { 1.0 } else { 0.0 })
    } else {
        let row = rows[0];
        let get = |c: &str| col(c).map(|i| row[i].as_str());
        let f: f64 = get(&m.o.objective.column)
            .and_then(|s| s.parse().ok())
            .unwrap_or(f64::NAN);
        (f, violation(constraints, &get, f))
    };
    Candidate {
        generation: g,
        index: k,
        values,
        objective,
        feasible: violation == 0.0,
        violation,
        rank: 0,
        first_case: first,
    }
}

/// The violation of a case (0: feasible): see the module docs of [`crate::optimize`].
pub(crate) fn violation<'a>(
    constraints: &[Constraint],
    get: &dyn Fn(&str) -> Option<&'a str>,
    objective: f64,
) -> f64 {
    let mut v = 0.0;
    if get("outcome").and_then(Outcome::parse) == Some(Outcome::Touchdown) {
        v += 1.0;
    }
    if objective.is_nan() {
        v += 1.0;
    }
    for c in constraints {
        v += match c {
            Constraint::Metric { metric, min, max } => {
                let x: f64 = get(metric).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN);
                let scale = |b: f64| if b == 0.0 { 1.0 } else { b.abs() };
                if x.is_nan() {
                    1.0
                } else {
                    max.map_or(0.0, |b| (x - b).max(0.0) / scale(b))
                        + min.map_or(0.0, |a| (a - x).max(0.0) / scale(a))
                }
            }
            other => {
                if other.holds(get) {
                    0.0
                } else {
                    1.0
                }
            }
        };
    }
    v
}

/// The candidates' indices best first: feasible by objective (ties: lower index), then
/// infeasible by violation.
pub(crate) fn ranking(c: &[Candidate], dir: Direction) -> Vec<usize> {
    let mut order: Vec<usize> = (0..c.len()).collect();
    order.sort_by(|&a, &b| better(&c[a], &c[b], dir).then(a.cmp(&b)));
    order
}

/// The order of two candidates (Less: `a` is better).
fn better(a: &Candidate, b: &Candidate, dir: Direction) -> std::cmp::Ordering {
    match (a.feasible, b.feasible) {
        (true, false) => std::cmp::Ordering::Less,
        (false, true) => std::cmp::Ordering::Greater,
        (false, false) => a.violation.total_cmp(&b.violation),
        (true, true) => match dir {
            Direction::Minimize => a.objective.total_cmp(&b.objective),
            Direction::Maximize => b.objective.total_cmp(&a.objective),
        },
    }
}

/// The history row of generation `g` (its candidates the last `lambda` of `found`).
fn history_row(
    found: &Found,
    g: u64,
    evaluations: u64,
    sigma: f64,
    lambda: usize,
    dir: Direction,
) -> HistoryRow {
    let this = &found.candidates[found.candidates.len() - lambda..];
    let mut feas: Vec<f64> = this
        .iter()
        .filter(|c| c.feasible)
        .map(|c| c.objective)
        .collect();
    feas.sort_by(f64::total_cmp);
    let pick = |xs: &[f64]| match dir {
        Direction::Minimize => xs.first().copied(),
        Direction::Maximize => xs.last().copied(),
    };
    let gen_best = pick(&feas).unwrap_or(f64::NAN);
    let prev = found.history.last().map_or(f64::NAN, |h| h.best);
    let best = match (prev.is_nan(), gen_best.is_nan(), dir) {
        (_, true, _) => prev,
        (true, false, _) => gen_best,
        (false, false, Direction::Minimize) => prev.min(gen_best),
        (false, false, Direction::Maximize) => prev.max(gen_best),
    };
    HistoryRow {
        generation: g,
        evaluations,
        best,
        gen_best,
        median: crate::designs::quantile(&feas, 0.5),
        sigma,
        feasible_fraction: feas.len() as f64 / lambda as f64,
    }
}

/// The best candidate of all: the best by [`ranking`] over every generation (ties: the
/// earlier).
fn best_of(c: &[Candidate], dir: Direction) -> &Candidate {
    &c[ranking(c, dir)[0]]
}

/// Writes `candidates.csv`, `history.csv` and `best.toml`; returns the summary.
fn write_outputs(
    m: &OptMode,
    w: &Written,
    b: &Batches,
    found: &Found,
) -> Result<OptimizeSummary, Error> {
    let o = m.o;
    let names: Vec<String> = o.variables.iter().map(|v| v.param.to_string()).collect();
    let cd = super::docs::CANDIDATE_DOCS.map(|(k, _)| k);
    let mut text = format!(
        "{},{},{}\n",
        cd[..2].join(","),
        names.join(","),
        cd[2..].join(",")
    );
    for c in &found.candidates {
        let vals: Vec<String> = c.values.iter().map(|x| fmt_f64(*x)).collect();
        text.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            c.generation,
            c.index,
            vals.join(","),
            fmt_f64(c.objective),
            c.feasible,
            fmt_f64(c.violation),
            c.rank
        ));
    }
    model::output::write_atomic(w.out.join("candidates.csv"), text.as_bytes())?;
    let mut h = super::docs::HISTORY_DOCS.map(|(k, _)| k).join(",") + "\n";
    for r in &found.history {
        h.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r.generation,
            r.evaluations,
            fmt_f64(r.best),
            fmt_f64(r.gen_best),
            fmt_f64(r.median),
            fmt_f64(r.sigma),
            fmt_f64(r.feasible_fraction)
        ));
    }
    model::output::write_atomic(w.out.join("history.csv"), h.as_bytes())?;
    let Some(best) =
        (!found.candidates.is_empty()).then(|| best_of(&found.candidates, o.objective.direction))
    else {
        return Err(Error::Input("an optimisation ran no generation".into()));
    };
    let toml = best_toml(m.plan, o, m.sweep_text, best)?;
    model::output::write_atomic(w.out.join("best.toml"), toml.as_bytes())?;
    let report = OptimizeReport {
        method: o.method.name().into(),
        objective: o.objective.column.clone(),
        direction: o.objective.direction.key().into(),
        variables: names.clone(),
        budget: o.budget,
        population: o.population,
        generations: found.history.len() as u64,
        cases_run: b.next_id,
        stopped: if found.converged {
            "converged"
        } else {
            "budget"
        }
        .into(),
        feasible_found: found.candidates.iter().any(|c| c.feasible),
        best: names.into_iter().zip(best.values.iter().copied()).collect(),
        best_objective: best.objective,
        best_candidate: [best.generation, best.index],
        cases_to_best: found.history[best.generation as usize].evaluations,
    };
    Ok(OptimizeSummary {
        summary: b.summary(m.plan, w.sweep_file, &w.info, 0.0, Vec::new()),
        optimize: report,
    })
}

/// `best.toml`: the sweep file without `[optimize]`, named `<name>_best`, with the best
/// candidate's values in `[base]` (whole numbers as TOML integers).
fn best_toml(plan: &Plan, o: &Optimize, text: &str, best: &Candidate) -> Result<String, Error> {
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e| Error::Input(format!("{}: {e}", plan.path.display())))?;
    doc.remove("optimize");
    doc.insert(
        "name".into(),
        toml::Value::String(format!("{}_best", plan.name)),
    );
    doc.insert(
        "description".into(),
        toml::Value::String(format!(
            "the best design of the optimisation {} (generation {}, candidate {}): {} = {}",
            plan.name,
            best.generation,
            best.index,
            o.objective.column,
            fmt_f64(best.objective)
        )),
    );
    let base = doc
        .entry("base")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let toml::Value::Table(base) = base else {
        return Err(Error::Input("[base] is not a table".into()));
    };
    for (v, &x) in o.variables.iter().zip(&best.values) {
        let val = if v.whole {
            toml::Value::Integer(x as i64)
        } else {
            toml::Value::Float(x)
        };
        base.insert(v.param.into(), val);
    }
    let mut t = toml::to_string(&doc).map_err(|e| Error::Input(format!("best.toml: {e}")))?;
    if !t.ends_with('\n') {
        t.push('\n');
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(index: u64, objective: f64, violation: f64) -> Candidate {
        Candidate {
            generation: 0,
            index,
            values: vec![],
            objective,
            feasible: violation == 0.0,
            violation,
            rank: 0,
            first_case: index,
        }
    }

    /// The violation of hand-made rows: a bound's excess over |bound|, 1 per NaN metric, 1 per
    /// touchdown, 1 for a NaN objective, 0 when every constraint holds.
    #[test]
    fn violation_sums_normalised_excess() {
        let cs = vec![
            Constraint::Metric {
                metric: "max_current_a",
                min: None,
                max: Some(8.0),
            },
            Constraint::Metric {
                metric: "settling_time_s",
                min: None,
                max: Some(0.1),
            },
            Constraint::Metric {
                metric: "max_re_eig_per_s",
                min: None,
                max: Some(0.0),
            },
        ];
        let row = |out: &'static str, i: &'static str, t: &'static str, e: &'static str| {
            move |c: &str| match c {
                "outcome" => Some(out),
                "max_current_a" => Some(i),
                "settling_time_s" => Some(t),
                "max_re_eig_per_s" => Some(e),
                _ => None,
            }
        };
        let cases = [
            (row("stable", "6", "0.05", "-3"), 1.0, 0.0),
            (row("stable", "10", "0.05", "-3"), 1.0, 0.25),
            (row("unsettled", "8", "NaN", "-3"), 1.0, 1.0),
            (row("stable", "8", "0.15", "2"), 1.0, 0.5 + 2.0),
            (row("touchdown", "12", "0.05", "-3"), 1.0, 1.0 + 0.5),
            (row("stable", "6", "0.05", "-3"), f64::NAN, 1.0),
        ];
        for (k, (get, f, want)) in cases.iter().enumerate() {
            let v = violation(&cs, get, *f);
            println!("row {k}: violation {v} (want {want})");
            assert!((v - want).abs() < 1e-12);
        }
    }

    /// Feasible candidates rank first by objective (either direction), infeasible ones after
    /// them by violation, ties to the lower index.
    #[test]
    fn feasible_before_infeasible() {
        let c = [
            cand(0, 5.0, 0.0),
            cand(1, 1.0, 0.3),
            cand(2, 3.0, 0.0),
            cand(3, 9.0, 0.1),
            cand(4, 3.0, 0.0),
        ];
        assert_eq!(ranking(&c, Direction::Minimize), [2, 4, 0, 3, 1]);
        assert_eq!(ranking(&c, Direction::Maximize), [0, 2, 4, 3, 1]);
    }

    /// The variable map: linear and log ends and midpoint, whole numbers rounded within the
    /// bounds.
    #[test]
    fn variable_coordinates() {
        let v = |min: f64, max: f64, log: bool, whole: bool| crate::optimize::Variable {
            param: "x",
            min,
            max,
            log,
            whole,
            line: 0,
        };
        let lin = v(10.0, 30.0, false, false);
        assert_eq!(
            (lin.value(0.0), lin.value(0.5), lin.value(1.0)),
            (10.0, 20.0, 30.0)
        );
        let log = v(10.0, 1000.0, true, false);
        assert!((log.value(0.5) - 100.0).abs() < 1e-9 && log.value(1.0) == 1000.0);
        let whole = v(1.5, 4.4, false, true);
        assert_eq!(
            (whole.value(0.0), whole.value(0.5), whole.value(1.0)),
            (2.0, 3.0, 4.0)
        );
    }
}

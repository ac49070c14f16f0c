//! `rotorsweep paper`, beyond the paper (issue 27, docs/OPTIMIZE.md): which gains are best for
//! the paper's rotor with the realistic sensor and amplifier chain (MODEL.md §3b). Two built-in
//! sweeps ask the same question: minimise the worst sensitivity peak over the speed range
//! (`worst_sensitivity_peak_db`, ISO 14839-3) subject to a 300 N step without touchdown that
//! settles within 0.1 s and draws at most 10 A, over P in [4000, 148000] A/m (log) and D in
//! [20, 430] A s/m. `sweeps/optimize_gains.toml` answers it with CMA-ES in 240 cases,
//! `sweeps/optimize_gains_map.toml` with a 16 x 16 map (256 cases); the row compares the
//! optimum with the map's best feasible cell and counts the cases each needed. The robust
//! version (`sweeps/optimize_gains_robust.toml`: the Wilson lower bound of P(feasible) under
//! ±10 % scatter of i0, g0 and the JA a, k, M_s, 4320 cases) takes minutes of CPU, so its row is
//! not rerun: it reads the shipped check `docs/data/optimize_robust_check.csv` (both optima on
//! 256 fresh draws, `best.toml` with `samples = 256`, `seed = 99`; docs/OPTIMIZE.md) and copies
//! it into the output folder.

use crate::paper::study::Run;
use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Style, Table, Verdict};
use model::error::Error;
use std::path::PathBuf;

/// The built-in optimisation: (name, file text).
pub const SWEEP: (&str, &str) = (
    "optimize_gains",
    include_str!("../../sweeps/optimize_gains.toml"),
);

/// The built-in map of the same question: (name, file text).
pub const MAP: (&str, &str) = (
    "optimize_gains_map",
    include_str!("../../sweeps/optimize_gains_map.toml"),
);

/// The shipped check of the robust optimum: (path in the repository, text).
pub const ROBUST_CHECK: (&str, &str) = (
    "docs/data/optimize_robust_check.csv",
    include_str!("../../docs/data/optimize_robust_check.csv"),
);

/// The objective both sweeps share.
const OBJECTIVE: &str = "worst_sensitivity_peak_db";

/// The best feasible row of `cases` (least objective): `(value, P, D)`, and the count of
/// feasible rows.
fn best_feasible(cases: &Table) -> (Option<(f64, f64, f64)>, usize) {
    let mut best: Option<(f64, f64, f64)> = None;
    let mut n = 0;
    for r in 0..cases.len() {
        if cases.get(r, "feasible") != "true" {
            continue;
        }
        n += 1;
        let v = cases.num(r, OBJECTIVE);
        if v.is_finite() && best.is_none_or(|(b, _, _)| v < b) {
            best = Some((v, cases.num(r, "p_a_per_m"), cases.num(r, "d_as_per_m")));
        }
    }
    (best, n)
}

/// Runs [`MAP`] into `out/optimize_gains_map` and [`SWEEP`] into `out/optimize_gains` (with
/// its convergence and candidates pictures) and returns the REPORT.md row.
pub fn optimize_rows(run: &Run) -> Result<Vec<Verdict>, Error> {
    let info = run.backend.info();
    run.say(&format!(
        "design optimisation: the 16 x 16 P x D map and CMA-ES (240 cases) of one question on {} {}",
        info.backend, info.precision
    ));
    let map = run.built_in(MAP.0, MAP.1)?;
    let (cell, n_feasible) = best_feasible(&map);
    let (name, text) = SWEEP;
    let path = PathBuf::from(format!("sweeps/{name}.toml"));
    let plan = sweep::file::parse(&path, text)?;
    let o = sweep::optimize::parse(&plan, &path, text)?
        .ok_or_else(|| Error::Input(format!("{}: no [optimize] table", path.display())))?;
    let ro = sweep::refine::RefineOptions {
        out: run.out.join(name),
        sweep_file: format!("built-in {}", path.display()),
        sweep_text: text.to_string(),
        chunk: 4096,
        quiet: run.quiet,
        picture: false,
        resume: run.resume,
    };
    let r = sweep::optimize::run(&plan, &o, run.backend, &ro)?;
    crate::pictures::optimized::draw(&ro.out, &o, &r)?;
    let s = &r.summary.optimize;
    let at = |k: &str| s.best.get(k).copied().unwrap_or(f64::NAN);
    let mut n = Numbers::default();
    let map_text = match cell {
        Some((v, p, d)) => {
            // the cases run by the end of the first generation with a feasible candidate better
            // than the map's best cell
            let beat = r
                .candidates
                .iter()
                .filter(|c| c.feasible && c.objective < v)
                .map(|c| (c.generation + 1) * s.population * plan.samples_per_design())
                .min()
                .map_or("never".to_string(), |k| {
                    format!(
                        "after {} cases",
                        n.count("cases run when it first beat the map", k as usize)
                    )
                });
            format!(
                "the {}-case map's best feasible cell {} dB at P = {} A/m, D = {} A s/m ({} cells feasible; {}/cases.csv); the optimum is {} dB from it and first beat it {beat}",
                n.count("cases of the map", map.len()),
                n.num("map's best feasible cell", v, "dB", 3),
                n.num("map's best feasible cell: P", p, "A/m", 0),
                n.num("map's best feasible cell: D", d, "A s/m", 1),
                n.count("map's feasible cells", n_feasible),
                MAP.0,
                n.styled(
                    "optimum minus the map's best cell",
                    s.best_objective - v,
                    "dB",
                    Style::Signed(3)
                )
            )
        }
        None => format!(
            "the {}-case map has no feasible cell",
            n.count("cases of the map", map.len())
        ),
    };
    let measured = if s.feasible_found {
        format!(
            "{}: {} dB at P = {} A/m, D = {} A s/m, found after {} cases of the {} run (stopped: {}; {name}/candidates.csv, {NUMBERS_CSV}); {map_text}",
            s.method,
            n.num("optimum", s.best_objective, "dB", 3),
            n.num("optimum: P", at("p_a_per_m"), "A/m", 0),
            n.num("optimum: D", at("d_as_per_m"), "A s/m", 1),
            n.count(
                "cases run when the optimum was found",
                s.cases_to_best as usize
            ),
            n.count("cases run", s.cases_run as usize),
            s.stopped
        )
    } else {
        format!(
            "{}: no feasible design in {} cases ({NUMBERS_CSV}); {map_text}",
            s.method,
            n.count("cases run", s.cases_run as usize)
        )
    };
    let robust = robust_row(run)?;
    Ok(vec![Verdict {
        source: "Beyond the paper: the best (P, D) for the realistic chain (issue 27): least worst sensitivity peak over the speed range, subject to the 300 N step (no touchdown, settling <= 0.1 s, <= 10 A)".into(),
        paper: "one design point, P = 12039 A/m, D = 111 A s/m (Table 5), chosen for the ideal chain; no search".into(),
        measured,
        level: Level::New,
        picture: format!("{name}/convergence.png"),
        numbers: n.done(),
    }, robust])
}

/// The row of the robust optimisation, from [`ROBUST_CHECK`] (copied to
/// `out/optimize_robust_check.csv`).
fn robust_row(run: &Run) -> Result<Verdict, Error> {
    let (path, text) = ROBUST_CHECK;
    let file = "optimize_robust_check.csv";
    let out = run.out.join(file);
    std::fs::write(&out, text).map_err(|e| Error::io(out.clone(), e))?;
    let bad = |m: &str| Error::Input(format!("{path}: {m}"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut parts = Vec::new();
    let mut n = Numbers::default();
    let level = n.num("Wilson interval confidence", 95.0, "%", 0);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let col = |n: &str| {
            head.iter()
                .position(|h| *h == n)
                .and_then(|c| f.get(c).copied())
                .ok_or_else(|| bad(&format!("no {n} column")))
        };
        let num = |n: &str| -> Result<f64, Error> {
            col(n)?
                .parse::<f64>()
                .map_err(|_| bad(&format!("{n} is not a number")))
        };
        parts.push(format!(
            "{} (P = {:.0} A/m, D = {:.1} A s/m): P(feasible) {:.3} ({}/{}), Wilson {level} % [{:.3}, {:.3}], {} touchdowns",
            col("design")?,
            num("p_a_per_m")?,
            num("d_as_per_m")?,
            num("p_feasible")?,
            col("n_feasible")?,
            col("n_samples")?,
            num("p_feasible_lo")?,
            num("p_feasible_hi")?,
            col("n_touchdown")?,
        ));
    }
    if parts.len() != 2 {
        return Err(bad("expected the robust and the nominal optimum"));
    }
    Ok(Verdict {
        source: "Beyond the paper: the robust gains (issue 27): CMA-ES maximising the Wilson lower bound of P(feasible) under ±10 % on i0, g0 and the JA a, k, M_s (sweeps/optimize_gains_robust.toml, 4320 cases; shipped, not rerun)".into(),
        paper: "no tolerance study of the gains".into(),
        measured: format!("on 256 fresh draws: {} ({file}; {NUMBERS_CSV})", parts.join("; ")),
        level: Level::New,
        picture: file.into(),
        numbers: n.done(),
    })
}

#[cfg(test)]
mod tests {
    /// The built-in files ask the same question: the map's axes are the optimisation's
    /// variables over the same bounds, with the same constraints.
    #[test]
    fn built_in_sweeps_ask_one_question() {
        let path = std::path::Path::new("optimize_gains.toml");
        let plan = sweep::file::parse(path, super::SWEEP.1).unwrap();
        let o = sweep::optimize::parse(&plan, path, super::SWEEP.1)
            .unwrap()
            .unwrap();
        let map = sweep::file::parse(std::path::Path::new("m.toml"), super::MAP.1).unwrap();
        assert_eq!(map.n_cases, 256);
        let names: Vec<&str> = map.axes.iter().map(|a| a.param).collect();
        assert_eq!(names, ["p_a_per_m", "d_as_per_m"]);
        assert_eq!(o.variables.len(), 2);
        assert_eq!(o.budget, 240);
        assert_eq!(plan.constraints, map.constraints);
    }
}

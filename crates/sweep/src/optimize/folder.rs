//! A finished optimisation folder read back ([`read_folder`]): its `[optimize]` table, and the
//! candidates, history and summary the run wrote, for `rotorsweep plot` to redraw the pictures.

use crate::optimize::run::{Candidate, HistoryRow};
use crate::optimize::{Optimize, OptimizeRun, OptimizeSummary};
use model::error::Error;
use std::path::Path;

/// Whether the folder `dir` holds an optimisation (its `sweep.toml` has `[optimize]`).
pub fn is_optimized(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(crate::folder::SWEEP_FILE))
        .ok()
        .and_then(|t| toml::from_str::<toml::Value>(&t).ok())
        .is_some_and(|v| v.get("optimize").is_some())
}

/// The data rows of `dir/name` split at commas (a missing file: the run did not finish).
fn rows(dir: &Path, name: &str) -> Result<Vec<Vec<String>>, Error> {
    let p = dir.join(name);
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Input(format!(
            "{}: {e}; not a finished optimisation folder (resume the run first)",
            p.display()
        ))
    })?;
    Ok(text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect())
}

/// Reads the finished optimisation folder `dir`.
pub fn read_folder(dir: &Path) -> Result<(Optimize, OptimizeRun), Error> {
    let sweep = dir.join(crate::folder::SWEEP_FILE);
    let (plan, text) = crate::runner::read(&sweep)?;
    let o = crate::optimize::parse(&plan, &sweep, &text)?
        .ok_or_else(|| Error::Input(format!("{}: no [optimize] table", sweep.display())))?;
    let num = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
    let whole = |s: &str| s.parse::<u64>().unwrap_or(0);
    let n = o.variables.len();
    let samples = plan.samples_per_design();
    let candidates = rows(dir, "candidates.csv")?
        .iter()
        .enumerate()
        .map(|(k, r)| Candidate {
            generation: whole(&r[0]),
            index: whole(&r[1]),
            values: r[2..2 + n].iter().map(|s| num(s)).collect(),
            objective: num(&r[2 + n]),
            feasible: r[3 + n] == "true",
            violation: num(&r[4 + n]),
            rank: whole(&r[5 + n]) as usize,
            first_case: k as u64 * samples,
        })
        .collect();
    let history = rows(dir, "history.csv")?
        .iter()
        .map(|r| HistoryRow {
            generation: whole(&r[0]),
            evaluations: whole(&r[1]),
            best: num(&r[2]),
            gen_best: num(&r[3]),
            median: num(&r[4]),
            sigma: num(&r[5]),
            feasible_fraction: num(&r[6]),
        })
        .collect();
    let sp = dir.join(crate::folder::SUMMARY_FILE);
    let summary: OptimizeSummary = std::fs::read_to_string(&sp)
        .map_err(|e| Error::io(&sp, e))
        .and_then(|t| {
            serde_json::from_str(&t).map_err(|e| Error::Input(format!("{}: {e}", sp.display())))
        })?;
    Ok((
        o,
        OptimizeRun {
            summary,
            candidates,
            history,
        },
    ))
}

//! What the sections of `rotorsweep paper` share: the built-in sweeps, the run a section
//! needs (output folder, backend, resume) with the running of one built-in sweep, and the
//! step-response timings.

use crate::paper::table::Table;
use model::backend::Backend;
use model::error::Error;
use std::path::{Path, PathBuf};
use sweep::{engine, file};

/// What every section that runs cases needs: the output folder and the backend.
pub struct Run<'a> {
    /// Output folder of `paper`.
    pub out: &'a Path,
    /// Backend for the built-in sweeps (traces always run on the CPU reference).
    pub backend: &'a dyn Backend,
    /// No progress lines.
    pub quiet: bool,
    /// `--resume`: finish the sweeps found in `out` (each checked against its fingerprint) and
    /// replace the files and pictures an earlier try wrote.
    pub resume: bool,
}

impl Run<'_> {
    /// A progress line on stderr.
    pub fn say(&self, s: &str) {
        if !self.quiet {
            eprintln!("paper: {s}");
        }
    }

    /// Runs built-in sweep `k` of [`SWEEPS`] into `out/<name>` and reads it back.
    pub fn sweep(&self, k: usize) -> Result<Table, Error> {
        let (name, text) = SWEEPS[k];
        run_sweep(name, text, self)
    }

    /// Runs the sweep `text` (built in as `name`) into `out/<name>` and reads it back.
    pub fn built_in(&self, name: &str, text: &str) -> Result<Table, Error> {
        run_sweep(name, text, self)
    }
}

/// The built-in sweeps: (name, file text).
pub const SWEEPS: [(&str, &str); 4] = [
    ("paper_step", include_str!("../../sweeps/paper_step.toml")),
    (
        "paper_unbalance",
        include_str!("../../sweeps/paper_unbalance.toml"),
    ),
    (
        "paper_gains_16",
        include_str!("../../sweeps/paper_gains_16.toml"),
    ),
    (
        "paper_beta_gains",
        include_str!("../../sweeps/paper_beta_gains.toml"),
    ),
];

/// Runs a built-in sweep into `out/<name>` and reads its cases.csv back; with `--resume` a
/// sweep found there is finished (or, complete, reused) by the engine's `--resume`, which
/// refuses one of another sweep (fingerprint) or path.
fn run_sweep(name: &str, text: &str, run: &Run) -> Result<Table, Error> {
    let path = PathBuf::from(format!("sweeps/{name}.toml"));
    let plan = file::parse(&path, text)?;
    let validated = engine::validate(&plan, 0..plan.n_cases)?;
    let dir = run.out.join(name);
    let opts = engine::RunOptions {
        out: dir.clone(),
        sweep_file: format!("built-in {}", path.display()),
        sweep_text: text.to_string(),
        shard: None,
        resume: run.resume,
        chunk: 4096,
        quiet: run.quiet,
        repair: false,
        allow_mixed: false,
    };
    engine::run(&plan, &validated, run.backend, &opts)?;
    Table::read(&dir.join(sweep::folder::CASES_FILE))
}

/// Time (s) after `t0` at which |y - y(t0)| first reaches `frac` of its final change (mean
/// of the last 20%).
pub(crate) fn rise_time(t: &[f64], y: &[f64], t0: f64, frac: f64) -> f64 {
    let n = y.len();
    let y_end: f64 = y[n - n / 5..].iter().sum::<f64>() / (n / 5).max(1) as f64;
    let i0 = t.iter().position(|&x| x >= t0).unwrap_or(0);
    let y0 = y[i0];
    let target = frac * (y_end - y0).abs();
    t[i0..]
        .iter()
        .zip(&y[i0..])
        .find(|(_, v)| (**v - y0).abs() >= target)
        .map(|(t, _)| t - t0)
        .unwrap_or(f64::NAN)
}

/// Time (s) after `t0` at which |y| first reaches `frac` of its largest value.
pub(crate) fn time_to_fraction_of_peak(t: &[f64], y: &[f64], t0: f64, frac: f64) -> f64 {
    let peak = y.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    t.iter()
        .zip(y)
        .find(|(t, v)| **t >= t0 && v.abs() >= frac * peak)
        .map(|(t, _)| t - t0)
        .unwrap_or(f64::NAN)
}

/// Writes `out/<file>`: one row per traced case, `case`, every metric at full precision (the
/// `cases.csv` form), then the `extra` columns (named in `extra_names`): the numbers the
/// traced cases' REPORT.md rows cite.
pub(crate) fn write_trace_metrics(
    out: &Path,
    file: &str,
    extra_names: &[&str],
    rows: &[(String, &model::metrics::Metrics, Vec<f64>)],
) -> Result<(), Error> {
    let mut s = String::from("case,outcome");
    for k in model::metrics::METRIC_NAMES.iter().chain(extra_names) {
        s.push(',');
        s.push_str(k);
    }
    s.push('\n');
    for (name, m, extra) in rows {
        s.push_str(&format!("{name},{}", m.outcome.name()));
        for v in m.values() {
            s.push(',');
            s.push_str(&v);
        }
        for x in extra {
            s.push_str(&format!(",{x:?}"));
        }
        s.push('\n');
    }
    model::output::write_atomic(out.join(file), s.as_bytes())
}

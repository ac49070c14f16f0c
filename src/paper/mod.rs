//! `rotorsweep paper`: the seed paper's results reproduced in one run, with a verdict table.
//!
//! From built-in sweeps (the files `sweeps/paper_step.toml`, `paper_unbalance.toml`,
//! `paper_gains_16.toml`, `paper_beta_gains.toml`, compiled in) and a few traced single
//! cases, it writes under the output folder: the design table and h(beta), the JA major loop,
//! the sweeps' folders (cases.csv, summary.json, maps), the traces, the pictures, and
//! `REPORT.md`: one row per paper number or statement (MODEL.md §1 and §9) with what the paper
//! says, what rotorsweep measured, whether they agree and the picture that shows it; plus the
//! comparisons the paper could not make (n_cells 16 vs 4, the beta x gains map).

pub mod boundary;
pub mod figures;
pub mod realistic;
pub mod sections;
pub mod shell;
pub mod table;
pub mod tolerance;

use crate::backend::Backend;
use crate::error::Error;
use crate::output::write_atomic;
use crate::sweep::{engine, file};
use std::path::{Path, PathBuf};
use table::Table;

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

/// One row of the verdict table.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// Paper section, equation, table or figure.
    pub source: String,
    /// What the paper says.
    pub paper: String,
    /// What rotorsweep measured.
    pub measured: String,
    /// Whether they agree (None: a comparison the paper could not make).
    pub agrees: Option<bool>,
    /// The picture that shows it (file name in the output folder), if any.
    pub picture: String,
}

/// Runs a built-in sweep into `out/<name>` and reads its cases.csv back.
fn run_sweep(
    name: &str,
    text: &str,
    out: &Path,
    backend: &dyn Backend,
    quiet: bool,
) -> Result<Table, Error> {
    let path = PathBuf::from(format!("sweeps/{name}.toml"));
    let plan = file::parse(&path, text)?;
    let validated = engine::validate(&plan, 0..plan.n_cases)?;
    let dir = out.join(name);
    let opts = engine::RunOptions {
        out: dir.clone(),
        sweep_file: format!("built-in {}", path.display()),
        sweep_text: text.to_string(),
        shard: None,
        resume: false,
        chunk: 4096,
        quiet,
        repair: false,
        allow_mixed: false,
    };
    engine::run(&plan, &validated, backend, &opts)?;
    Table::read(&dir.join("cases.csv"))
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

pub(crate) fn yes(b: bool) -> Option<bool> {
    Some(b)
}

/// What `paper` produced.
pub struct PaperOutput {
    /// The verdict rows.
    pub verdicts: Vec<Verdict>,
    /// Pictures written (file names).
    pub pictures: Vec<String>,
}

/// Runs everything into `out` (which must not exist or be empty).
pub fn run(out: &Path, backend: &dyn Backend, quiet: bool) -> Result<PaperOutput, Error> {
    if out.exists()
        && std::fs::read_dir(out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        return Err(Error::Input(format!(
            "--out {}: the folder exists and is not empty; remove it or choose another --out",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let info = backend.info();
    let run = sections::Run {
        out,
        backend,
        quiet,
    };
    run.say("design");
    let (mut v, designs) = sections::design(out)?;
    run.say("Jiles-Atherton loop");
    let (rows, lp) = sections::major_loop_fig9(out)?;
    v.extend(rows);
    let (rows, traces, steps) = sections::step_response(&run)?;
    v.extend(rows);
    let (rows, tr_unb) = sections::unbalance(&run)?;
    v.extend(rows);
    let (rows, gains, bg) = sections::maps(&run)?;
    v.extend(rows);
    let (rows, campbell_pictures) = sections::rotor_modes(&run, &bg)?;
    v.extend(rows);
    v.extend(tolerance::tolerance_rows(&run)?);
    v.extend(realistic::realistic_rows(&run)?);
    let (rows, boundary_pictures) = boundary::boundary_rows(&run)?;
    v.extend(rows);
    run.say("pictures");
    let mut pictures = figures::render(out, &designs, &lp, &traces, &tr_unb, &steps, &gains, &bg)?;
    pictures.extend(campbell_pictures);
    pictures.extend(boundary_pictures);
    let report = table::report(&v, &info, &pictures);
    write_atomic(out.join("REPORT.md"), report.as_bytes())?;
    Ok(PaperOutput {
        verdicts: v,
        pictures,
    })
}

//! `rotorsweep paper`: the seed paper's results reproduced in one run, with a verdict table.
//!
//! From built-in sweeps (the files `sweeps/paper_step.toml`, `paper_unbalance.toml`,
//! `paper_gains_16.toml`, `paper_beta_gains.toml`, compiled in) and a few traced single
//! cases, it writes under the output folder: the design table and h(beta), the JA major loop,
//! the sweeps' folders (cases.csv, summary.json, maps), the traces, the pictures, and
//! `REPORT.md`: one row per paper number or statement (MODEL.md §1 and §9) with what the paper
//! says, what rotorsweep measured, how they compare on the scale of [`table::Level`] (the rule,
//! [`table::RULE`], heads the report) and the picture that shows it; every number a row cites
//! is in a file of the folder that the row names (e.g. `fig13_steady_state.csv`,
//! [`steady`]). Below, in a table of their own and not counted: the comparisons the paper
//! could not make (n_cells 16 vs 4, the beta x gains map), and rows beyond the paper (among them the standby loss, [`standby`], and an AMB power loss onto the
//! backup rings, [`failure`], the controller design question, [`controllers`], and the best
//! gains found by the optimiser against a map of the same question, [`optimize`]).

pub mod boundary;
pub mod controllers;
pub mod failure;
pub mod figures;
pub mod optimize;
pub mod realistic;
pub mod sections;
pub mod shell;
pub mod standby;
pub mod steady;
pub mod study;
pub mod table;
pub mod tolerance;

use model::backend::Backend;
use model::error::Error;
use model::output::write_atomic;
use std::path::{Path, PathBuf};
use study::Run;
use sweep::engine;
use table::Verdict;

/// What `paper` produced.
pub struct PaperOutput {
    /// The verdict rows.
    pub verdicts: Vec<Verdict>,
    /// Pictures written (file names).
    pub pictures: Vec<String>,
}

/// Runs everything into `out` (which must not exist or be empty): into its sibling
/// `<out>.partial` ([`partial_path`]), locked for the whole run, which is renamed to `out`
/// when REPORT.md is written. A failed or killed run leaves `<out>.partial`, and only it;
/// `resume` continues there (see [`Work::take`]).
pub fn run(
    out: &Path,
    backend: &dyn Backend,
    quiet: bool,
    resume: bool,
) -> Result<PaperOutput, Error> {
    refuse_filled(out)?;
    let work = Work::take(out, resume, &backend.info())?;
    model::interrupt::context(Some(work.kept_note()));
    let produced = fill(&work.dir, backend, quiet, work.resumed)
        .inspect_err(|_| eprintln!("paper: stopped; {}", work.kept_note()))?;
    work.publish()?;
    model::interrupt::context(None);
    Ok(produced)
}

/// Runs every section into `out`, REPORT.md last.
fn fill(
    out: &Path,
    backend: &dyn Backend,
    quiet: bool,
    resume: bool,
) -> Result<PaperOutput, Error> {
    let info = backend.info();
    let run = Run {
        out,
        backend,
        quiet,
        resume,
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
    v.extend(standby::standby_rows(&run)?);
    v.extend(failure::failure_rows(&run)?);
    v.extend(controllers::controller_rows()?);
    v.extend(optimize::optimize_rows(&run)?);
    v.extend(realistic::realistic_rows(&run)?);
    let (rows, boundary_pictures) = boundary::boundary_rows(&run)?;
    v.extend(rows);
    run.say("pictures");
    let mut pictures = figures::render(
        out, resume, &designs, &lp, &traces, &tr_unb, &steps, &gains, &bg,
    )?;
    pictures.extend(campbell_pictures);
    pictures.extend(boundary_pictures);
    write_atomic(
        out.join(table::NUMBERS_CSV),
        table::numbers_csv(&v).as_bytes(),
    )?;
    let report = table::report(&v, &info, &pictures);
    write_atomic(out.join("REPORT.md"), report.as_bytes())?;
    Ok(PaperOutput {
        verdicts: v,
        pictures,
    })
}

/// The pictures (`.png` files) under `dir` and its folders, as paths relative to `dir`,
/// sorted: what a finished run actually wrote.
pub fn pngs_in(dir: &Path) -> Result<Vec<String>, Error> {
    let mut found = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).map_err(|e| Error::io(&d, e))? {
            let p = e.map_err(|e| Error::io(&d, e))?.path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "png")
                && let Ok(rel) = p.strip_prefix(dir)
            {
                found.push(rel.display().to_string());
            }
        }
    }
    found.sort();
    Ok(found)
}

/// `--out` must be missing or empty (checked again when the finished run is renamed to it).
fn refuse_filled(out: &Path) -> Result<(), Error> {
    // the finished run is renamed to `out`, which a link (dangling or not) cannot take
    model::output::refuse_link(out)?;
    if out.exists() && !out.is_dir() {
        return Err(Error::Input(format!(
            "--out {}: exists and is not a folder; give a folder name",
            out.display()
        )));
    }
    let filled = match std::fs::read_dir(out) {
        Ok(mut d) => d.next().is_some(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
        Err(_) => out.exists(),
    };
    if filled {
        return Err(Error::Input(format!(
            "--out {}: the folder exists and is not empty; remove it or choose another --out",
            out.display()
        )));
    }
    Ok(())
}

/// The folder a run of `paper --out OUT` writes into: `OUT.partial`, beside `OUT`.
pub fn partial_path(out: &Path) -> Result<PathBuf, Error> {
    match out.file_name().filter(|n| *n != "." && *n != "..") {
        Some(n) => {
            let mut name = n.to_os_string();
            name.push(".partial");
            Ok(out.with_file_name(name))
        }
        None => Err(Error::Input(format!(
            "--out {}: give a folder name",
            out.display()
        ))),
    }
}

/// The working folder `<out>.partial` of a run, locked.
struct Work {
    out: PathBuf,
    dir: PathBuf,
    /// An earlier try's folder is continued.
    resumed: bool,
    _lock: model::output::DirLock,
}

impl Work {
    /// Locks `<out>.partial` (a second `paper` on the same `--out` is refused, naming the
    /// holder). A folder that holds an earlier try is continued with `resume` and refused
    /// without; one that no rotorsweep has locked is refused either way (not ours). With
    /// `resume`, a sweep of the earlier try that ran on another path (`info`) is refused
    /// before anything changes.
    fn take(out: &Path, resume: bool, info: &model::backend::BackendInfo) -> Result<Self, Error> {
        let dir = partial_path(out)?;
        let lock_file = dir.join(model::output::LOCK_FILE);
        if !lock_file.exists() && !engine::dir_is_empty(&dir)? {
            return Err(Error::Input(format!(
                "{}: exists and was not written by rotorsweep paper (no {}); `paper --out {}` writes there until it finishes: move it away",
                dir.display(),
                model::output::LOCK_FILE,
                out.display()
            )));
        }
        let lock = model::output::DirLock::acquire(&dir)?;
        let earlier = !engine::dir_is_empty(&dir)?;
        if earlier && !resume {
            return Err(Error::Input(format!(
                "{}: holds an unfinished run of `paper --out {}` (it failed or was stopped); rerun with --resume to finish it (its finished sweeps are reused), or delete it to start over",
                dir.display(),
                out.display()
            )));
        }
        if earlier {
            same_path(&dir, info)?;
        }
        Ok(Work {
            out: out.to_path_buf(),
            dir,
            resumed: earlier,
            _lock: lock,
        })
    }

    /// What a failed or stopped run leaves, and how to continue.
    fn kept_note(&self) -> String {
        format!(
            "{} keeps what was done; rerun the same command with --resume to finish it (its finished sweeps are reused), or delete it to start over",
            self.dir.display()
        )
    }

    /// Renames the finished folder to `out`; refused (the folder kept) if `out` was filled
    /// meanwhile.
    fn publish(&self) -> Result<(), Error> {
        match std::fs::rename(&self.dir, &self.out) {
            Ok(()) => Ok(()),
            Err(e) if matches!(e.raw_os_error(), Some(libc::ENOTEMPTY | libc::EEXIST)) => {
                Err(Error::Input(format!(
                    "--out {}: filled by another process while this run went on; the finished run is in {}",
                    self.out.display(),
                    self.dir.display()
                )))
            }
            Err(e) => Err(Error::io(&self.out, e)),
        }
    }
}

/// Every sweep folder in `dir` (one level down, holding state.json) ran on `info`'s path.
fn same_path(dir: &Path, info: &model::backend::BackendInfo) -> Result<(), Error> {
    let now = engine::RunPath::of(info, 0);
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for e in entries {
        let sub = e.map_err(|e| Error::io(dir, e))?.path();
        if !sub.join(sweep::folder::STATE_FILE).is_file() {
            continue;
        }
        let state = engine::read_state(&sub)?;
        if let Some(p) = state.paths.first()
            && !p.same_path(&now)
        {
            return Err(Error::Input(format!(
                "{}: its rows ran on {}, this run is {}; resume with the same --backend, --precision and --adapter, or delete {} to start over",
                sub.display(),
                p.describe(),
                now.describe(),
                dir.display()
            )));
        }
    }
    Ok(())
}

//! [`run`]: the library runs a sweep file. It chooses a plain sweep ([`crate::engine`]), a
//! map refinement or a 1-D bisection ([`crate::refine`]) from the file, refuses the options
//! that do not apply, validates every case before the backend is opened, fits the largest
//! case to a GPU before a folder is made, sets the output folder and the chunk, and runs
//! `--check`. It prints nothing but the progress the options ask for; the caller prints what
//! it returns.

use crate::check::{self, Row};
use crate::engine::{self, DEFAULT_CHUNK, RunOptions, Shard, Summary, Validated};
use crate::plan::{Factored, Plan};
use crate::refine::{self, Bisect, BisectSummary, MapRun, Refine, RefineOptions, Table};
use gpu::{GpuBackend, Precision};
use model::backend::Backend;
use model::error::Error;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

/// Default cases per chunk of a refined sweep on a GPU (each chunk runs as batches sized by
/// the adapter, [`GpuBackend::auto_chunk`]); a plain sweep's GPU chunk is one such batch.
pub(crate) const GPU_CHUNK: u64 = 16384;

/// The most cases whose fingerprint a dry run computes (it resolves and hashes every case,
/// about 3.5 µs each on 2 cores: 10^6 cases take some 4 s, the 10^8 of the case limit 6 min).
pub(crate) const DRY_RUN_FINGERPRINT_MAX: u64 = 1_000_000;

/// An opened backend: the one that runs the cases, and the GPU itself when it was chosen.
pub struct Opened {
    /// The backend.
    pub backend: Box<dyn Backend>,
    /// The GPU backend, when the GPU was chosen.
    pub gpu: Option<Arc<GpuBackend>>,
}

/// How to run a sweep file.
pub struct SweepOptions<'a> {
    /// The sweep file as given (recorded in `summary.json`, named in errors).
    pub sweep_file: PathBuf,
    /// Its text (copied to `sweep.toml`).
    pub sweep_text: String,
    /// Output folder; `None`: `results/<name>`.
    pub out: Option<PathBuf>,
    /// `K/N` as given: run only shard K of N.
    pub shard: Option<String>,
    /// Cases per chunk, 1 to [`engine::MAX_CHUNK`]; `None`: the backend's default.
    pub chunk: Option<u64>,
    /// Also run every case on the CPU reference and compare (a plain sweep on a GPU).
    pub check: bool,
    /// Finish a killed run in the output folder.
    pub resume: bool,
    /// With `resume`: recompute rows that fail their checksum (a plain sweep).
    pub repair: bool,
    /// With `resume`: accept rows from another path (a plain sweep).
    pub allow_mixed: bool,
    /// Count the cases and case-steps, write nothing, open no backend.
    pub dry_run: bool,
    /// No progress lines.
    pub quiet: bool,
    /// CPU threads of the `check` reference.
    pub check_threads: usize,
    /// Opens the backend, once every case is known to be valid.
    pub open: &'a dyn Fn() -> Result<Opened, Error>,
}

/// What `check` found.
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Comparisons made.
    pub n: usize,
    /// Comparisons beyond the agreement bar.
    pub failures: usize,
    /// The worst comparisons.
    pub worst: Vec<Row>,
    /// The GPU's precision.
    pub precision: Precision,
    /// `check.csv`.
    pub file: PathBuf,
}

impl CheckReport {
    /// An error when a comparison failed the bar, naming `check.csv`.
    pub fn verdict(&self) -> Result<(), Error> {
        if self.failures > 0 {
            return Err(Error::Check(format!(
                "{} comparisons beyond the agreement bar; see {}",
                self.failures,
                self.file.display()
            )));
        }
        Ok(())
    }
}

/// What [`run`] did.
pub enum SweepRun {
    /// A dry run: the lines to print (`key=value`), and a note for the error stream.
    DryRun {
        /// The lines.
        text: String,
        /// Why a value is missing, when one is.
        note: Option<String>,
    },
    /// A plain sweep.
    Plain {
        /// Its folder.
        out: PathBuf,
        /// Its summary.
        summary: Box<Summary>,
        /// What `check` found, when asked.
        check: Option<CheckReport>,
    },
    /// A map refinement (its picture's data in `run`, for the caller to draw into `out`).
    Map {
        /// Its folder.
        out: PathBuf,
        /// What it wrote.
        run: Box<MapRun>,
        /// The refinement.
        r: Box<Refine>,
        /// The slices run.
        own: Range<u64>,
        /// The shard run.
        shard: Option<Shard>,
    },
    /// A design optimisation (its pictures' data in `run`, for the caller to draw into `out`).
    Optimize {
        /// Its folder.
        out: PathBuf,
        /// What it found.
        run: Box<crate::optimize::OptimizeRun>,
        /// The `[optimize]` table.
        o: Box<crate::optimize::Optimize>,
        /// What `check` found, when asked.
        check: Option<CheckReport>,
    },
    /// A 1-D bisection.
    Line {
        /// Its folder.
        out: PathBuf,
        /// Its summary.
        summary: Box<BisectSummary>,
        /// The bisection.
        b: Box<Bisect>,
        /// The lines run.
        own: Range<u64>,
        /// The shard run.
        shard: Option<Shard>,
    },
}

/// Reads and parses the sweep file `path`: its plan and text.
pub fn read(path: &std::path::Path) -> Result<(Plan, String), Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::SweepFile {
        path: path.to_path_buf(),
        msg: format!("cannot read the sweep file: {e}"),
    })?;
    let plan = crate::file::parse(path, &text)?;
    Ok((plan, text))
}

/// Runs the sweep `plan` (of the file `opts.sweep_file`): plain, map-refined or line-refined
/// as its `[refine]` table says.
pub fn run(plan: &Plan, opts: &SweepOptions) -> Result<SweepRun, Error> {
    let r = run_kind(plan, opts)?;
    if plan.format.parquet
        && let Some(out) = r.out()
    {
        // the Parquet files of issue 29, rebuilt from the finished cases.csv (a rerun or a
        // `--resume` of a finished folder writes them again)
        let _lock = model::output::DirLock::acquire(out)?;
        crate::arrow_table::parquet::write_folder(out)?;
    }
    Ok(r)
}

impl SweepRun {
    /// The folder written (none for a dry run).
    pub fn out(&self) -> Option<&std::path::Path> {
        match self {
            SweepRun::DryRun { .. } => None,
            SweepRun::Plain { out, .. }
            | SweepRun::Map { out, .. }
            | SweepRun::Optimize { out, .. }
            | SweepRun::Line { out, .. } => Some(out),
        }
    }
}

/// [`run`] without the Parquet files: the sweep of the kind its tables say.
fn run_kind(plan: &Plan, opts: &SweepOptions) -> Result<SweepRun, Error> {
    if let Some(o) = crate::optimize::parse(plan, &opts.sweep_file, &opts.sweep_text)? {
        return run_optimize(plan, o, opts);
    }
    match refine::parse(plan, &opts.sweep_file, &opts.sweep_text)? {
        Some(Table::Map(r)) => run_map(plan, r, opts),
        Some(Table::Line(b)) => run_line(plan, b, opts),
        None => run_plain(plan, opts),
    }
}

/// Refuses a `chunk` outside 1 to [`engine::MAX_CHUNK`].
fn check_chunk(chunk: Option<u64>) -> Result<(), Error> {
    if let Some(c) = chunk
        && !(1..=engine::MAX_CHUNK).contains(&c)
    {
        return Err(Error::Input(format!(
            "--chunk {c}: must be 1 to {} cases",
            engine::MAX_CHUNK
        )));
    }
    Ok(())
}

/// The output folder: as given, or `results/<name>`.
fn out_dir(plan: &Plan, opts: &SweepOptions) -> PathBuf {
    opts.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&plan.name))
}

/// A plain sweep: validated (a big grid factored), dry run or run, then `check`.
fn run_plain(plan: &Plan, opts: &SweepOptions) -> Result<SweepRun, Error> {
    let shard = opts.shard.as_deref().map(Shard::parse).transpose()?;
    check_chunk(opts.chunk)?;
    let range = shard.map_or(0..plan.n_cases, |s| s.range(plan.n_cases));
    // a big grid is checked per axis value and per combination of the values a rule reads
    // together, so its first bad case is refused at once, not after resolving every case
    // (smaller sweeps are walked case by case at once, as before)
    let factored = (plan.n_cases > DRY_RUN_FINGERPRINT_MAX)
        .then(|| plan.factored())
        .flatten();
    if let Some(i) = factored.as_ref().and_then(|f| f.first_invalid) {
        engine::resolve_case(plan, i)?;
    }
    if opts.dry_run
        && let Some(f) = factored.filter(|f| f.first_invalid.is_none())
    {
        return Ok(SweepRun::DryRun {
            text: factored_dry_run_text(plan, &f, range, shard),
            note: Some(format!(
                "fingerprint: not computed for {} cases (more than {DRY_RUN_FINGERPRINT_MAX}: it hashes every resolved case); the run computes it and writes it to state.json",
                plan.n_cases
            )),
        });
    }
    let validated = engine::validate(plan, range.clone())?;
    if opts.dry_run {
        return Ok(dry(dry_run_text(plan, &validated, shard)));
    }
    let chosen = (opts.open)()?;
    if let Some(g) = &chosen.gpu {
        // before the output folder is made
        g.refuse_unfit(validated.largest)?;
    }
    if opts.check && chosen.gpu.is_none() {
        return Err(Error::Input(
            "--check compares the GPU with the CPU reference: it needs --backend gpu (or auto with an adapter)".into(),
        ));
    }
    let out = out_dir(plan, opts);
    let run_opts = RunOptions {
        out: out.clone(),
        sweep_file: opts.sweep_file.display().to_string(),
        sweep_text: opts.sweep_text.clone(),
        shard,
        resume: opts.resume,
        chunk: opts.chunk.unwrap_or(match &chosen.gpu {
            Some(g) => g.auto_chunk(validated.largest).min(engine::MAX_CHUNK),
            None => DEFAULT_CHUNK as u64,
        }),
        quiet: opts.quiet,
        repair: opts.repair,
        allow_mixed: opts.allow_mixed,
    };
    let backend = chosen.backend.as_ref();
    // the folder stays locked until check.csv is written too
    let (summary, _lock) = engine::run_locked(plan, &validated, backend, &run_opts)?;
    let check = match &chosen.gpu {
        Some(g) if opts.check => {
            let (n, failures, worst) =
                check::run_check(plan, range, backend, g.precision, opts.check_threads, &out)?;
            Some(CheckReport {
                n,
                failures,
                worst,
                precision: g.precision,
                file: out.join("check.csv"),
            })
        }
        _ => None,
    };
    Ok(SweepRun::Plain {
        out,
        summary: Box::new(summary),
        check,
    })
}

/// The dry-run lines: the cases and case-steps of this run (and of the whole sweep for a
/// shard) and the fingerprint.
fn dry_run_text(plan: &Plan, validated: &Validated, shard: Option<Shard>) -> String {
    let range = &validated.range;
    let mut s = format!(
        "cases={}\ncase_steps={}\n",
        range.end - range.start,
        validated.range_case_steps
    );
    if let Some(sh) = shard {
        s.push_str(&format!(
            "shard={}\nfirst_case={}\nend_case={}\nsweep_cases={}\nsweep_case_steps={}\n",
            sh.label(),
            range.start,
            range.end,
            plan.n_cases,
            validated.case_steps
        ));
    }
    s.push_str(&format!("fingerprint={}\n", validated.fingerprint));
    s
}

/// [`dry_run_text`] of a larger grid, from its [`Factored`] check: the same lines without the
/// fingerprint.
fn factored_dry_run_text(
    plan: &Plan,
    f: &Factored,
    range: Range<u64>,
    shard: Option<Shard>,
) -> String {
    let all = f.case_steps(plan, 0..plan.n_cases);
    let inside = if shard.is_some() {
        f.case_steps(plan, range.clone())
    } else {
        all
    };
    let mut s = format!("cases={}\ncase_steps={inside}\n", range.end - range.start);
    if let Some(sh) = shard {
        s.push_str(&format!(
            "shard={}\nfirst_case={}\nend_case={}\nsweep_cases={}\nsweep_case_steps={all}\n",
            sh.label(),
            range.start,
            range.end,
            plan.n_cases,
        ));
    }
    s
}

/// Refuses the options a refined sweep does not take, and a bad `chunk`; returns the shard.
fn refined_flags(opts: &SweepOptions) -> Result<Option<Shard>, Error> {
    for (given, flag) in [
        (opts.check, "--check"),
        (opts.repair, "--repair"),
        (opts.allow_mixed, "--allow-mixed"),
    ] {
        if given {
            return Err(Error::Input(format!(
                "{flag}: not implemented for a sweep with [refine] ({}); run it whole, without {flag}",
                opts.sweep_file.display()
            )));
        }
    }
    check_chunk(opts.chunk)?;
    opts.shard.as_deref().map(Shard::parse).transpose()
}

/// A dry run that prints `text`.
fn dry(text: String) -> SweepRun {
    SweepRun::DryRun { text, note: None }
}

/// The options of a refined run on `gpu` or not (the map picture's data asked for).
fn refined_options(plan: &Plan, opts: &SweepOptions, gpu: bool) -> RefineOptions {
    RefineOptions {
        out: out_dir(plan, opts),
        sweep_file: opts.sweep_file.display().to_string(),
        sweep_text: opts.sweep_text.clone(),
        chunk: opts
            .chunk
            .unwrap_or(if gpu { GPU_CHUNK } else { DEFAULT_CHUNK as u64 }) as usize,
        quiet: opts.quiet,
        picture: true,
        resume: opts.resume,
    }
}

/// Opens the backend for a refined sweep, with the run's options. On a GPU, a refined sweep
/// whose largest case cannot fit the adapter is refused before its folder is made, as a plain
/// sweep is. The level-0 grid holds the largest case: a refined point lies between level-0
/// points, and a case's buffers grow with its steps, ring and delay, each largest at an end of
/// its axis.
fn open_refined(plan: &Plan, opts: &SweepOptions) -> Result<(Opened, RefineOptions), Error> {
    let chosen = (opts.open)()?;
    if let Some(g) = &chosen.gpu {
        let mut largest = gpu::ensemble::CaseSize::NONE;
        for i in 0..plan.n_cases {
            let (_, c) = engine::resolve_case(plan, i)?;
            largest = largest.max(gpu::ensemble::CaseSize::of(&c));
        }
        g.refuse_unfit(largest)?;
    }
    let ro = refined_options(plan, opts, chosen.gpu.is_some());
    Ok((chosen, ro))
}

/// A sweep with a 1-D `[refine]` table ([`refine::line`]).
fn run_line(plan: &Plan, b: Bisect, opts: &SweepOptions) -> Result<SweepRun, Error> {
    let shard = refined_flags(opts)?;
    let l = &b.lines;
    if opts.dry_run {
        refine::validate_line(plan, &b)?;
        return Ok(dry(format!(
            "level0_cases={}\nmax_cases={}\nbudget={}\nlevels={}\nfinest_points={}\nlines={}\n",
            l.n0 * l.lines,
            l.max_cases(),
            l.budget,
            l.levels,
            l.fine_points(),
            l.lines
        )));
    }
    let own = refine::owned_lines(&b, shard)?;
    let (chosen, ro) = open_refined(plan, opts)?;
    let summary = refine::run_line(plan, &b, chosen.backend.as_ref(), &ro, shard)?.into();
    let (out, b) = (ro.out, Box::new(b));
    Ok(SweepRun::Line {
        out,
        summary,
        b,
        own,
        shard,
    })
}

/// A sweep with a 2-D `[refine]` table ([`refine`]).
fn run_map(plan: &Plan, r: Refine, opts: &SweepOptions) -> Result<SweepRun, Error> {
    let shard = refined_flags(opts)?;
    if opts.dry_run {
        refine::validate(plan, &r)?;
        return Ok(dry(format!(
            "level0_cases={}\nmin_level_cases={}\ndense_cases={}\nbudget={}\nfinest_grid={}x{}\nslices={}\n",
            r.dense_at(0),
            r.dense_at(r.min_level),
            r.dense_at(r.levels),
            r.budget,
            r.fine.0,
            r.fine.1,
            r.slices
        )));
    }
    let own = refine::owned_slices(&r, shard)?;
    let (chosen, ro) = open_refined(plan, opts)?;
    let run = refine::run_shard(plan, &r, chosen.backend.as_ref(), &ro, shard)?.into();
    let r = Box::new(r);
    Ok(SweepRun::Map {
        out: ro.out,
        run,
        r,
        own,
        shard,
    })
}

/// A sweep with an `[optimize]` table ([`crate::optimize`]): sequential generations, so no
/// `--shard`, and the plain sweep's `--repair`, `--allow-mixed` do not apply. `--check` runs
/// every case again on the GPU and the CPU reference once the run is done (`check.csv`).
fn run_optimize(
    plan: &Plan,
    o: crate::optimize::Optimize,
    opts: &SweepOptions,
) -> Result<SweepRun, Error> {
    for (given, flag) in [
        (opts.shard.is_some(), "--shard"),
        (opts.repair, "--repair"),
        (opts.allow_mixed, "--allow-mixed"),
    ] {
        if given {
            return Err(Error::Input(format!(
                "{flag}: not implemented for a sweep with [optimize] ({}; each generation depends on the one before); run it whole, without {flag}",
                opts.sweep_file.display()
            )));
        }
    }
    check_chunk(opts.chunk)?;
    let samples = plan.samples_per_design();
    let gens = o.generations(samples);
    if opts.dry_run {
        return Ok(dry(format!(
            "method={}\nvariables={}\npopulation={}\nsamples={samples}\ngenerations={gens}\nmax_cases={}\nbudget={}\n",
            o.method.name(),
            o.variables.len(),
            o.population,
            gens * o.population * samples,
            o.budget
        )));
    }
    let chosen = (opts.open)()?;
    if opts.check && chosen.gpu.is_none() {
        return Err(Error::Input(
            "--check compares the GPU with the CPU reference: it needs --backend gpu (or auto with an adapter)".into(),
        ));
    }
    if let Some(g) = &chosen.gpu {
        let mut largest = gpu::ensemble::CaseSize::NONE;
        for cand in o.corner_plans(plan).map_err(Error::Input)? {
            for s in 0..samples {
                let (_, c) = engine::resolve_case(&cand, s)?;
                largest = largest.max(gpu::ensemble::CaseSize::of(&c));
            }
        }
        g.refuse_unfit(largest)?;
    }
    let mut ro = refined_options(plan, opts, chosen.gpu.is_some());
    ro.picture = false;
    let run = crate::optimize::run(plan, &o, chosen.backend.as_ref(), &ro)?;
    let check = match &chosen.gpu {
        Some(g) if opts.check => {
            // case i is sample i mod S of candidate i div S (candidates in run order)
            let resolve = |i: u64| {
                let c = &run.candidates[(i / samples) as usize];
                let p = o.candidate_plan(plan, &c.values).map_err(Error::Input)?;
                engine::resolve_case(&p, i % samples).map(|(_, c)| c)
            };
            let cases = run.summary.optimize.cases_run;
            let backend = chosen.backend.as_ref();
            let (n, failures, worst) = check::check_cases(
                0..cases,
                &resolve,
                backend,
                g.precision,
                opts.check_threads,
                &ro.out,
            )?;
            Some(CheckReport {
                n,
                failures,
                worst,
                precision: g.precision,
                file: ro.out.join("check.csv"),
            })
        }
        _ => None,
    };
    Ok(SweepRun::Optimize {
        out: ro.out,
        run: Box::new(run),
        o: Box::new(o),
        check,
    })
}

//! `rotorsweep sweep FILE`: runs a sweep file's cases into an output folder (see
//! [`crate::sweep::engine`] for the folder contract); `rotorsweep merge` joins shards.

use super::backend_args::BackendArgs;
use crate::error::Error;
use crate::sweep::engine::{self, DEFAULT_CHUNK, RunOptions, Shard, Validated};
use crate::sweep::{file, merge};
use std::path::PathBuf;

/// Default cases per chunk of a refined sweep on a GPU (each chunk runs as batches sized by
/// the adapter, [`crate::gpu::GpuBackend::auto_chunk`]); a plain sweep's GPU chunk is one such
/// batch.
pub const GPU_CHUNK: u64 = 16384;

/// Flags of `sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The sweep file (TOML; see sweeps/).
    pub file: PathBuf,
    /// Output folder; default results/<name>/.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub backend: BackendArgs,
    /// Also run every case on the f64 CPU reference, write check.csv, print the worst cases and
    /// exit non-zero when the agreement bar (docs/VALIDATION.md) fails. Needs a GPU backend.
    #[arg(long)]
    pub check: bool,
    /// Run only shard K of N (0-based, contiguous case ranges; a [refine]: contiguous
    /// blocks of lines (1-D) or slices (map)), e.g. 3/16.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Finish a killed run in --out (refused if the sweep file changed); a missing or empty
    /// folder starts a fresh run.
    #[arg(long)]
    pub resume: bool,
    /// Print the number of cases and case-steps, write nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// No progress bar and no closing line.
    #[arg(long)]
    pub quiet: bool,
    /// Cases per chunk (rows are written per completed chunk), 1 to 1048576.
    /// Default: 256 on the CPU; on a GPU one batch sized from the adapter's limits and memory
    /// budget for the sweep's largest case (summary.json timing.chunk).
    #[arg(long, value_name = "N")]
    pub chunk: Option<u64>,
    /// With --resume: recompute the rows that fail their checksum (edited or damaged) instead
    /// of refusing.
    #[arg(long, requires = "resume")]
    pub repair: bool,
    /// With --resume: accept that rows already on disk came from another backend, precision
    /// or adapter; summary.json then records which path ran which rows.
    #[arg(long, requires = "resume")]
    pub allow_mixed: bool,
}

/// Flags of `merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// Output folders of the shards of one sweep.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The merged folder (must not exist or be empty).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Accept shards run on different backends, precisions or adapters; summary.json then
    /// records which path ran which rows.
    #[arg(long)]
    pub allow_mixed: bool,
}

/// Runs `sweep`.
pub fn run(args: &SweepArgs) -> Result<(), Error> {
    let text = std::fs::read_to_string(&args.file).map_err(|e| Error::SweepFile {
        path: args.file.clone(),
        msg: format!("cannot read the sweep file: {e}"),
    })?;
    let plan = file::parse(&args.file, &text)?;
    if let Some(t) = crate::sweep::refine::parse(&plan, &args.file, &text)? {
        return match t {
            crate::sweep::refine::Table::Map(r) => run_refined(args, &plan, &r, text),
            crate::sweep::refine::Table::Line(b) => run_bisect(args, &plan, &b, text),
        };
    }
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if let Some(c) = args.chunk
        && !(1..=engine::MAX_CHUNK).contains(&c)
    {
        return Err(Error::Input(format!(
            "--chunk {c}: must be 1 to {} cases",
            engine::MAX_CHUNK
        )));
    }
    let range = shard.map_or(0..plan.n_cases, |s| s.range(plan.n_cases));
    // a big grid is checked per axis value and per combination of the values a rule reads
    // together, so its first bad case is refused at once, not after resolving every case
    // (smaller sweeps are walked case by case at once, as before)
    let factored = (plan.n_cases > DRY_RUN_FINGERPRINT_MAX)
        .then(|| plan.factored())
        .flatten();
    if let Some(i) = factored.as_ref().and_then(|f| f.first_invalid) {
        engine::resolve_case(&plan, i)?;
    }
    if args.dry_run
        && let Some(f) = factored.filter(|f| f.first_invalid.is_none())
    {
        print!("{}", factored_dry_run_text(&plan, &f, range, shard));
        eprintln!(
            "fingerprint: not computed for {} cases (more than {DRY_RUN_FINGERPRINT_MAX}: it hashes every resolved case); the run computes it and writes it to state.json",
            plan.n_cases
        );
        return Ok(());
    }
    let validated = engine::validate(&plan, range.clone())?;
    if args.dry_run {
        print!("{}", dry_run_text(&plan, &validated, shard));
        return Ok(());
    }
    let chosen = args.backend.open("auto", args.quiet)?;
    if let Some(g) = &chosen.gpu {
        // before the output folder is made
        g.refuse_unfit(validated.largest)?;
    }
    let backend = chosen.backend;
    if args.check && chosen.gpu.is_none() {
        return Err(Error::Input(
            "--check compares the GPU with the CPU reference: it needs --backend gpu (or auto with an adapter)".into(),
        ));
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&plan.name));
    let opts = RunOptions {
        out: out.clone(),
        sweep_file: args.file.display().to_string(),
        sweep_text: text,
        shard,
        resume: args.resume,
        chunk: args.chunk.unwrap_or(match &chosen.gpu {
            Some(g) => g.auto_chunk(validated.largest).min(engine::MAX_CHUNK),
            None => DEFAULT_CHUNK as u64,
        }),
        quiet: args.quiet,
        repair: args.repair,
        allow_mixed: args.allow_mixed,
    };
    // the folder stays locked until check.csv is written too
    let (s, _lock) = engine::run_locked(&plan, &validated, backend.as_ref(), &opts)?;
    if let Some(g) = &chosen.gpu
        && args.check
    {
        let (n, failures, worst) = crate::sweep::check::run_check(
            &plan,
            range.clone(),
            backend.as_ref(),
            g.precision,
            args.backend.threads,
            &out,
        )?;
        print_check(n, failures, &worst, g.precision);
        if failures > 0 {
            return Err(Error::Check(format!(
                "{failures} comparisons beyond the agreement bar; see {}",
                out.join("check.csv").display()
            )));
        }
    }
    if !args.quiet {
        let c = &s.counts;
        eprintln!(
            "{}: {} cases (stable {}, unsettled {}, diverged {}, touchdown {}) in {:.2} s, {:.3e} case-steps/s",
            out.display(),
            s.end_case - s.first_case,
            c.stable,
            c.unsettled,
            c.diverged,
            c.touchdown,
            s.timing.wall_s,
            s.timing.case_steps_per_s
        );
    }
    Ok(())
}

/// What `--dry-run` prints: the cases and case-steps of this run (and of the whole sweep for
/// a shard) and the fingerprint.
fn dry_run_text(
    plan: &crate::sweep::plan::Plan,
    validated: &Validated,
    shard: Option<Shard>,
) -> String {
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

/// The most cases whose fingerprint `--dry-run` computes (it resolves and hashes every case,
/// about 3.5 µs each on 2 cores: 10^6 cases take some 4 s, the 10^8 of the case limit 6 min).
pub const DRY_RUN_FINGERPRINT_MAX: u64 = 1_000_000;

/// [`dry_run_text`] of a larger grid, from its [`crate::sweep::plan::Factored`] check: the
/// same lines without the fingerprint.
fn factored_dry_run_text(
    plan: &crate::sweep::plan::Plan,
    f: &crate::sweep::plan::Factored,
    range: std::ops::Range<u64>,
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

/// Prints what `--check` found: the count, the failures and the worst comparisons.
fn print_check(
    n: usize,
    failures: usize,
    worst: &[crate::sweep::check::Row],
    precision: crate::gpu::Precision,
) {
    println!(
        "check: {n} comparisons ({} precision), {failures} beyond the bar; worst:",
        precision.name()
    );
    for r in worst {
        println!(
            "  case {} {}: gpu {} cpu {} rel {}{}",
            r.case_id,
            r.metric,
            r.gpu,
            r.cpu,
            crate::util::fmt_f64(r.rel),
            if r.fails { "  FAILS" } else { "" }
        );
    }
}

/// Refuses the flags a refined sweep does not take, and a bad `--chunk`.
fn refined_flags(args: &SweepArgs) -> Result<(), Error> {
    for (given, flag) in [
        (args.check, "--check"),
        (args.repair, "--repair"),
        (args.allow_mixed, "--allow-mixed"),
    ] {
        if given {
            return Err(Error::Input(format!(
                "{flag}: not implemented for a sweep with [refine] ({}); run it whole, without {flag}",
                args.file.display()
            )));
        }
    }
    if let Some(c) = args.chunk
        && !(1..=engine::MAX_CHUNK).contains(&c)
    {
        return Err(Error::Input(format!(
            "--chunk {c}: must be 1 to {} cases",
            engine::MAX_CHUNK
        )));
    }
    Ok(())
}

/// The options of a refined run (`picture`: draw the map picture).
fn refined_options(
    args: &SweepArgs,
    plan: &crate::sweep::plan::Plan,
    gpu: bool,
    text: String,
) -> crate::sweep::refine::RefineOptions {
    crate::sweep::refine::RefineOptions {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("results").join(&plan.name)),
        sweep_file: args.file.display().to_string(),
        sweep_text: text,
        chunk: args
            .chunk
            .unwrap_or(if gpu { GPU_CHUNK } else { DEFAULT_CHUNK as u64 }) as usize,
        quiet: args.quiet,
        picture: true,
        resume: args.resume,
    }
}

/// On a GPU, a refined sweep whose largest case cannot fit the adapter is refused before its
/// folder is made, as a plain sweep is. The level-0 grid holds the largest case: a refined
/// point lies between level-0 points, and a case's buffers grow with its steps, ring and delay,
/// each largest at an end of its axis.
fn refuse_unfit_refined(
    chosen: &super::backend_args::Chosen,
    plan: &crate::sweep::plan::Plan,
) -> Result<(), Error> {
    let Some(g) = &chosen.gpu else {
        return Ok(());
    };
    let mut largest = crate::gpu::ensemble::CaseSize::NONE;
    for i in 0..plan.n_cases {
        let (_, c) = crate::sweep::engine::resolve_case(plan, i)?;
        largest = largest.max(crate::gpu::ensemble::CaseSize::of(&c));
    }
    g.refuse_unfit(largest)
}

/// Runs a sweep file with a 1-D `[refine]` table ([`crate::sweep::refine::line`]).
fn run_bisect(
    args: &SweepArgs,
    plan: &crate::sweep::plan::Plan,
    b: &crate::sweep::refine::Bisect,
    text: String,
) -> Result<(), Error> {
    use crate::sweep::refine;
    refined_flags(args)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let l = &b.lines;
    if args.dry_run {
        refine::validate_line(plan, b)?;
        print!(
            "level0_cases={}\nmax_cases={}\nbudget={}\nlevels={}\nfinest_points={}\nlines={}\n",
            l.n0 * l.lines,
            l.max_cases(),
            l.budget,
            l.levels,
            l.fine_points(),
            l.lines
        );
        return Ok(());
    }
    let own = refine::owned_lines(b, shard)?;
    let chosen = args.backend.open("auto", args.quiet)?;
    refuse_unfit_refined(&chosen, plan)?;
    let opts = refined_options(args, plan, chosen.gpu.is_some(), text);
    let s = refine::run_line(plan, b, chosen.backend.as_ref(), &opts, shard)?;
    if !args.quiet {
        eprintln!(
            "{}: {} cases, {} of {} brackets converged to rel_tol {} on {} lines{}, in {:.2} s",
            opts.out.display(),
            s.bisect.cases_run,
            s.bisect.converged,
            s.bisect.brackets,
            l.rel_tol,
            own.end - own.start,
            shard.map_or(String::new(), |k| format!(
                " (shard {}: lines {}..{} of {})",
                k.label(),
                own.start,
                own.end,
                l.lines
            )),
            s.summary.timing.wall_s
        );
    }
    Ok(())
}

/// Runs a sweep file with a `[refine]` table ([`crate::sweep::refine`]).
fn run_refined(
    args: &SweepArgs,
    plan: &crate::sweep::plan::Plan,
    r: &crate::sweep::refine::Refine,
    text: String,
) -> Result<(), Error> {
    use crate::sweep::refine;
    refined_flags(args)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if args.dry_run {
        refine::validate(plan, r)?;
        print!(
            "level0_cases={}\nmin_level_cases={}\ndense_cases={}\nbudget={}\nfinest_grid={}x{}\nslices={}\n",
            r.dense_at(0),
            r.dense_at(r.min_level),
            r.dense_at(r.levels),
            r.budget,
            r.fine.0,
            r.fine.1,
            r.slices
        );
        return Ok(());
    }
    let own = refine::owned_slices(r, shard)?;
    let chosen = args.backend.open("auto", args.quiet)?;
    refuse_unfit_refined(&chosen, plan)?;
    let opts = refined_options(args, plan, chosen.gpu.is_some(), text);
    let out = opts.out.clone();
    let run = refine::run_shard(plan, r, chosen.backend.as_ref(), &opts, shard)?;
    if let Some(m) = &run.picture {
        crate::pictures::refined::draw(&out, m)?;
    }
    let s = run.summary;
    if !args.quiet {
        eprintln!(
            "{}: {} cases ({:.1}% of the dense {} x {} grid{}) in {:.2} s",
            out.display(),
            s.refine.cases_run,
            100.0 * s.refine.fraction_of_dense,
            r.fine.0,
            r.fine.1,
            match shard {
                Some(k) => format!(
                    ", shard {}: slices {}..{} of {}",
                    k.label(),
                    own.start,
                    own.end,
                    r.slices
                ),
                None if r.slices > 1 => format!(", {} slices", r.slices),
                None => String::new(),
            },
            s.summary.timing.wall_s
        );
    }
    Ok(())
}

/// Runs `merge`.
pub fn run_merge(args: &MergeArgs) -> Result<(), Error> {
    let s = merge::merge(&args.dirs, &args.out, args.allow_mixed)?;
    crate::pictures::refined::after_merge(&args.out)?;
    eprintln!(
        "{}: merged {} shards, {} cases",
        args.out.display(),
        args.dirs.len(),
        s.n_cases
    );
    Ok(())
}

//! `rotorsweep sweep FILE`: runs a sweep file's cases into an output folder (see
//! [`sweep::engine`] for the folder contract); `rotorsweep merge` joins shards.

use crate::cli::backend_args::BackendArgs;
use model::error::Error;
use model::util::{sig, sig_text};
use std::ops::Range;
use std::path::{Path, PathBuf};
use sweep::engine::{Shard, Summary};
use sweep::refine::{Bisect, BisectSummary, Refine, RefineSummary};
use sweep::{self, CheckReport, Opened, SweepOptions, SweepRun, merge};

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
    /// The files of the results: csv, parquet or csv,parquet (cases.csv is always written: it
    /// is the journal of resume and merge; cases.parquet, and designs.parquet with
    /// [uncertain], are written from it when the run completes). Default: the sweep file's
    /// `format`, else csv.
    #[arg(long, value_name = "LIST")]
    pub format: Option<String>,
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

/// Runs `sweep`: [`sweep::run`] with the flags, then prints what it did.
pub fn run(args: &SweepArgs) -> Result<(), Error> {
    let format = args
        .format
        .as_deref()
        .map(|f| {
            sweep::folder::OutputFormats::parse(f)
                .map_err(|m| Error::Input(format!("--format {m}")))
        })
        .transpose()?;
    let (mut plan, text) = sweep::runner::read(&args.file)?;
    if let Some(f) = format {
        plan.format = f;
    }
    let open = || {
        let c = args.backend.open("auto", args.quiet)?;
        Ok(Opened {
            backend: c.backend,
            gpu: c.gpu,
        })
    };
    let opts = SweepOptions {
        sweep_file: args.file.clone(),
        sweep_text: text,
        out: args.out.clone(),
        shard: args.shard.clone(),
        chunk: args.chunk,
        check: args.check,
        resume: args.resume,
        repair: args.repair,
        allow_mixed: args.allow_mixed,
        dry_run: args.dry_run,
        quiet: args.quiet,
        check_threads: args.backend.threads,
        open: &open,
    };
    match sweep::run(&plan, &opts)? {
        SweepRun::DryRun { text, note } => {
            print!("{text}");
            if let Some(n) = note {
                eprintln!("{n}");
            }
        }
        SweepRun::Plain {
            out,
            summary,
            check,
        } => {
            if let Some(c) = &check {
                print_check(c);
                c.verdict()?;
            }
            if !args.quiet {
                print_plain(&out, &summary);
            }
        }
        SweepRun::Map {
            out,
            run,
            r,
            own,
            shard,
        } => {
            if let Some(m) = &run.picture {
                crate::pictures::refined::draw(&out, m)?;
            }
            if !args.quiet {
                print_map(&out, &run.summary, &r, own, shard);
            }
        }
        SweepRun::Optimize { out, run, o, check } => {
            crate::pictures::optimized::draw(&out, &o, &run)?;
            if let Some(c) = &check {
                print_check(c);
                c.verdict()?;
            }
            if !args.quiet {
                print_optimize(&out, &run.summary);
            }
        }
        SweepRun::Line {
            out,
            summary,
            b,
            own,
            shard,
        } => {
            if !args.quiet {
                print_line(&out, &summary, &b, own, shard);
            }
        }
    }
    Ok(())
}

/// The closing line of a plain sweep.
fn print_plain(out: &Path, s: &Summary) {
    let c = &s.counts;
    // backup-bearing contact (MODEL.md §11) only where there is some: the line is unchanged
    // for every other sweep
    let contact = if c.contact > 0 {
        format!(", contact {}", c.contact)
    } else {
        String::new()
    };
    eprintln!(
        "{}: {} cases (stable {}, unsettled {}, diverged {}, touchdown {}{contact}) in {:.2} s, {:.3e} case-steps/s",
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

/// The closing line of an optimisation.
fn print_optimize(out: &Path, s: &sweep::optimize::OptimizeSummary) {
    let o = &s.optimize;
    let best: Vec<String> = o
        .best
        .iter()
        .map(|(k, v)| format!("{k} = {}", sig(*v)))
        .collect();
    eprintln!(
        "{}: {} {} cases in {} generations (stopped: {}), best {} = {} at {}{} (found after {} cases), in {:.2} s",
        out.display(),
        o.method,
        o.cases_run,
        o.generations,
        o.stopped,
        o.objective,
        sig(o.best_objective),
        best.join(", "),
        if o.feasible_found {
            ""
        } else {
            " (NO feasible candidate: the least violating)"
        },
        o.cases_to_best,
        s.summary.timing.wall_s
    );
}

/// Prints what `--check` found: the count, the failures and the worst comparisons.
fn print_check(c: &CheckReport) {
    println!(
        "check: {} comparisons ({} precision), {} beyond the bar; worst:",
        c.n,
        c.precision.name(),
        c.failures
    );
    for r in &c.worst {
        println!(
            "  case {} {}: gpu {} cpu {} rel {}{}",
            r.case_id,
            r.metric,
            sig_text(&r.gpu),
            sig_text(&r.cpu),
            sig(r.rel),
            if r.fails { "  FAILS" } else { "" }
        );
    }
}

/// The closing line of a 1-D refined sweep.
fn print_line(out: &Path, s: &BisectSummary, b: &Bisect, own: Range<u64>, shard: Option<Shard>) {
    let l = &b.lines;
    eprintln!(
        "{}: {} cases, {} of {} brackets converged to rel_tol {} on {} lines{}, in {:.2} s",
        out.display(),
        s.bisect.cases_run,
        s.bisect.converged,
        s.bisect.brackets,
        sig(l.rel_tol),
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

/// The closing line of a map refinement.
fn print_map(out: &Path, s: &RefineSummary, r: &Refine, own: Range<u64>, shard: Option<Shard>) {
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

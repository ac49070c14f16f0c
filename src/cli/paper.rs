//! `rotorsweep paper`: the seed paper reproduced in one command (see [`crate::paper`]).

use crate::cli::backend_args::BackendArgs;
use crate::paper::table::Level;
use model::error::Error;
use std::path::PathBuf;

/// Flags of `paper`.
#[derive(Debug, Clone, clap::Args)]
pub struct PaperArgs {
    /// Output folder (must not exist or be empty). The run writes into DIR.partial beside it
    /// and renames that to DIR when everything is written; a failed or stopped run leaves
    /// DIR.partial, which --resume finishes.
    #[arg(long, value_name = "DIR", default_value = "results/paper")]
    pub out: PathBuf,
    /// Finish the run left in DIR.partial: its finished sweeps are reused (each checked
    /// against its fingerprint and path, as `sweep --resume` does), the rest is recomputed.
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub backend: BackendArgs,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `paper`.
pub fn run(args: &PaperArgs) -> Result<(), Error> {
    let t = std::time::Instant::now();
    let chosen = args.backend.open("auto", args.quiet)?;
    let out = crate::paper::run(&args.out, chosen.backend.as_ref(), args.quiet, args.resume)?;
    println!("report={}", args.out.join("REPORT.md").display());
    println!(
        "verdicts={}",
        crate::paper::table::counts_line(&out.verdicts)
    );
    for v in out.verdicts.iter().filter(|v| !v.beyond()) {
        if matches!(v.level, Level::Differs | Level::Partly) {
            println!(
                "{}: {}: paper {}, measured {}",
                v.level.name(),
                v.source,
                v.paper,
                v.measured
            );
        }
    }
    println!("pictures={}", crate::paper::pngs_in(&args.out)?.len());
    println!("wall_s={:.1}", t.elapsed().as_secs_f64());
    Ok(())
}

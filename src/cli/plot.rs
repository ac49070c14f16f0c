//! `rotorsweep plot DIR`: the pictures of a finished sweep folder (see
//! [`crate::plot::sweep_dir`]).

use crate::error::Error;
use std::path::PathBuf;

/// Flags of `plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A finished sweep's output folder (holding sweep.toml, cases.csv and summary.json).
    pub dir: PathBuf,
    /// Folder for the pictures; default DIR itself.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Runs `plot`: prints each picture written.
pub fn run(args: &PlotArgs) -> Result<(), Error> {
    let out = args.out.clone().unwrap_or_else(|| args.dir.clone());
    for stem in crate::plot::sweep_dir::plot_sweep_dir(&args.dir, &out)? {
        println!("{}.png", stem.display());
        println!("{}.svg", stem.display());
    }
    Ok(())
}

//! `rotorsweep status DIR`: progress of a `submit` job folder, from its shard folders alone
//! (see [`sweep::cluster::status`]).

use model::error::Error;
use std::path::PathBuf;
use sweep::cluster::status;

/// Flags of `status`.
#[derive(Debug, Clone, clap::Args)]
pub struct StatusArgs {
    /// The job folder that `rotorsweep submit` wrote (its --out).
    pub dir: PathBuf,
}

/// Runs `status`.
pub fn run(args: &StatusArgs) -> Result<(), Error> {
    // absolute, so that the printed commands work from any folder
    let dir = std::path::absolute(&args.dir).map_err(|e| Error::io(&args.dir, e))?;
    let p = status::read(&dir)?;
    print!("{}", status::report(&p, &dir));
    Ok(())
}

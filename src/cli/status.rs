//! `rotorsweep status DIR`: progress of a `submit` job folder, from its shard folders alone
//! (see [`crate::cluster::status`]).

use crate::cluster::status;
use crate::error::Error;
use std::path::PathBuf;

/// Flags of `status`.
#[derive(Debug, Clone, clap::Args)]
pub struct StatusArgs {
    /// The job folder that `rotorsweep submit` wrote (its --out).
    pub dir: PathBuf,
}

/// Runs `status`.
pub fn run(args: &StatusArgs) -> Result<(), Error> {
    let p = status::read(&args.dir)?;
    print!("{}", status::report(&p, &args.dir));
    Ok(())
}

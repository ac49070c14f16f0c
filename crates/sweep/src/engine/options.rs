//! The options of one run and the limits of `--chunk`.

use super::shard::Shard;
use model::error::Error;
use std::path::PathBuf;

/// Default cases per chunk.
pub const DEFAULT_CHUNK: usize = 256;

/// The largest `--chunk`: a chunk is one GPU batch whose buffers grow with it, and 2^20 cases
/// (about 0.5 GB of rows in memory) is 64 times the GPU default.
pub const MAX_CHUNK: u64 = 1 << 20;

/// Refuses a `--chunk` outside 1 to [`MAX_CHUNK`] (shared by `sweep` and `submit`, which checks
/// what its array tasks will be given).
pub fn check_chunk(chunk: u64) -> Result<(), Error> {
    if !(1..=MAX_CHUNK).contains(&chunk) {
        return Err(Error::Input(format!(
            "--chunk {chunk}: must be 1 to {MAX_CHUNK} cases"
        )));
    }
    Ok(())
}

/// Options of one run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// The sweep file as given (recorded in summary.json).
    pub sweep_file: String,
    /// The sweep file's bytes (copied to `sweep.toml`).
    pub sweep_text: String,
    /// Shard, or the whole sweep.
    pub shard: Option<Shard>,
    /// Continue a killed run.
    pub resume: bool,
    /// Cases per chunk (1..=[`MAX_CHUNK`]).
    pub chunk: u64,
    /// No progress bar.
    pub quiet: bool,
    /// With `resume`: recompute the rows whose checksum fails instead of refusing.
    pub repair: bool,
    /// With `resume`: accept rows of another backend, precision or adapter (recorded in
    /// `summary.json` `mixed`).
    pub allow_mixed: bool,
}

//! The file names of a results folder (written once, in `model::output`, the lowest layer that
//! needs them: it refuses to write into a results folder) and the writing of `sweep.toml`.

use model::error::Error;
use std::path::Path;

pub use model::output::{CASES_FILE, STATE_FILE, SUMMARY_FILE, SUMS_FILE, SWEEP_FILE};

/// Writes the sweep file's bytes `text` to `dir/sweep.toml` (atomically).
pub fn write_sweep_file(dir: &Path, text: &str) -> Result<(), Error> {
    model::output::write_atomic(dir.join(SWEEP_FILE), text.as_bytes())
}

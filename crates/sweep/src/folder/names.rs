//! The file names of a results folder, written once, and the writing of `sweep.toml`.

use model::error::Error;
use std::path::Path;

/// The rows: a header line, then one line per case.
pub const CASES_FILE: &str = "cases.csv";
/// The per-row checksums beside [`CASES_FILE`].
pub const SUMS_FILE: &str = "cases.sum";
/// What a resumed run and `merge` must agree on.
pub const STATE_FILE: &str = "state.json";
/// Written last: marks a finished run.
pub const SUMMARY_FILE: &str = "summary.json";
/// The sweep file as given.
pub const SWEEP_FILE: &str = "sweep.toml";

/// Writes the sweep file's bytes `text` to `dir/sweep.toml` (atomically).
pub fn write_sweep_file(dir: &Path, text: &str) -> Result<(), Error> {
    model::output::write_atomic(dir.join(SWEEP_FILE), text.as_bytes())
}

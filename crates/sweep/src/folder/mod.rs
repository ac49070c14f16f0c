//! The results folder and its protocol, at the bottom of `sweep/` (it names nothing else of
//! it): the file names ([`CASES_FILE`], [`SUMS_FILE`], [`STATE_FILE`], [`SUMMARY_FILE`],
//! [`SWEEP_FILE`], in [`names`]), the folder lock ([`lock`]), `state.json` ([`state`]), `summary.json`
//! ([`summary`]), `sweep.toml` ([`write_sweep_file`]), and one writer/reader pair for
//! `cases.csv` + `cases.sum` ([`writer::CasesWriter`] behind the [`writer::RowSink`] seam,
//! [`reader::CasesReader`], [`sums`]), with the checksum check, cut back and repair
//! ([`rows`]). Plain sweeps, both refinements, `merge` and the tolerance reduction write and
//! read folders through here.
//!
//! Output folder contract (guarantees in docs/RELIABILITY.md):
//! - `.rotorsweep.lock`: an exclusive `flock` held by the one process writing the folder,
//!   recording its pid and host (see [`model::output::DirLock`]);
//! - `sweep.toml`: the sweep file as given; `state.json`: fingerprint, case count, this
//!   run's shard and case range, and the path (backend, precision, adapter kind) that ran
//!   each row range, written before the first case runs;
//! - `cases.csv`: header, then one row per case in case order, appended and flushed per
//!   completed chunk, so a killed run leaves whole chunks (and at most one partial line,
//!   which `--resume` truncates);
//! - `cases.sum`: one line `<case_id> <FNV-1a 64 of the row, hex>` per row of `cases.csv`,
//!   appended after the chunk's rows are flushed: a row counts as done only once its checksum
//!   is on disk. `--resume` and `merge` check every row against it, so an edited or damaged
//!   row is found and named, and `--resume --repair` recomputes exactly those rows;
//! - `summary.json` and `map_<p1>__<p2>.csv` (full runs only, not shards), written last: their
//!   presence marks a finished run; with `[uncertain]` also `designs.csv`, rebuilt from
//!   `cases.csv` by the run or by `merge`.

pub mod lock;
pub mod names;
pub mod output_format;
pub mod reader;
pub mod rows;
pub mod state;
pub mod summary;
pub mod sums;
pub mod writer;

pub use lock::{dir_is_empty, lock_folder};
pub use names::{CASES_FILE, STATE_FILE, SUMMARY_FILE, SUMS_FILE, SWEEP_FILE, write_sweep_file};
pub use output_format::{FORMAT_VALUES, OutputFormats};
pub use reader::{CasesReader, Header, RawRow, Row, Table, data_lines};
pub use rows::{RowCheck, check_rows, cut_to_checked, damaged_error};
pub use state::{PathRange, RunPath, State, path_ranges, read_state, write_state};
pub use summary::{Counts, Summary, SweepNames, Timing, read_summary, write_summary};
pub use sums::{Fnv, SumLine, Sums, row_sum, sum_line};
pub use writer::{CasesWriter, RowSink, open_sinks, write_header};

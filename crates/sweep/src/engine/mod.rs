//! Running a plan: validation of every case before anything is written ([`validate`]),
//! chunked execution through a [`model::backend::Backend`] ([`run`]: the chunk loop, the
//! rows, the progress bar), rows appended per completed chunk through the results folder
//! ([`super::folder`], whose contract it keeps), resume and repair, and shards ([`Shard`]).
//!
//! Results never depend on thread count, chunk size or shards: each case is a pure function of
//! its index, and rows are written in case order.

mod chunks;
mod compute;
mod finish;
mod options;
mod progress;
mod resume;
mod run;
mod shard;
mod validate;

pub use finish::finish;
pub use options::{DEFAULT_CHUNK, MAX_CHUNK, RunOptions, check_chunk};
pub use run::{run, run_locked};
pub use shard::Shard;
pub use validate::{Validated, resolve_case, validate};

// The results folder's types under the paths callers have used (`engine::Summary`, ...); new
// code names `sweep::folder`.
pub use super::folder::{
    Counts, Fnv, PathRange, RowCheck, RunPath, SUMS_FILE, State, Summary, Timing, check_rows,
    dir_is_empty, path_ranges, read_state, row_sum, sum_line,
};

//! The sweep file of a cluster job, checked whole before anything is submitted
//! ([`sweep_for_shards`]): every case valid, and the sweep splits into the shards asked for.

use crate::engine;
use crate::plan::Plan;
use crate::refine::{self, Table};
use model::error::Error;

/// A sweep file checked whole for a cluster job of shards ([`sweep_for_shards`]).
pub struct ShardedSweep {
    /// Its plan.
    pub plan: Plan,
    /// Whether it has a `[refine]` table (its shards own lines or slices, not cases).
    pub refined: bool,
    /// The fingerprint every shard's `state.json` records.
    pub fingerprint: String,
    /// The `n_cases` every shard's `state.json` records.
    pub n_cases: u64,
}

/// Reads the sweep file `path` and checks every case of it, and that it can be split into
/// `shards` shards (`--shards`), before anything is submitted.
pub fn sweep_for_shards(path: &std::path::Path, shards: u64) -> Result<ShardedSweep, Error> {
    let (plan, text) = crate::runner::read(path)?;
    let refined = refine::parse(&plan, path, &text)?;
    let flag = format!("--shards {shards}");
    if shards == 0 || (refined.is_none() && shards > plan.n_cases) {
        return Err(Error::Input(format!(
            "{flag}: must be between 1 and the sweep's {} cases",
            plan.n_cases
        )));
    }
    super::check_shards(shards, &flag)?;
    let (fingerprint, n_cases) = match &refined {
        // a refined sweep's shards own whole lines or slices (docs/REFINE.md), not cases
        Some(t) => {
            t.shard_units().check_shards(shards, &flag)?;
            match t {
                Table::Map(r) => refine::validate(&plan, r)?,
                Table::Line(b) => refine::validate_line(&plan, b)?,
            }
            t.run_identity(&text)
        }
        None => (
            engine::validate(&plan, 0..plan.n_cases)?.fingerprint,
            plan.n_cases,
        ),
    };
    Ok(ShardedSweep {
        plan,
        refined: refined.is_some(),
        fingerprint,
        n_cases,
    })
}

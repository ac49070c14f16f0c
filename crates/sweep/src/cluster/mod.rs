//! Scale-out on a Slurm cluster: `rotorsweep submit` writes a job folder, submits one array
//! task per shard and a merge job after them ([`slurm`]); `rotorsweep status` reads progress
//! back from the shard folders alone ([`status`]).
//!
//! Job folder contract (what `submit` writes and `status` reads), for `--out DIR`:
//! - `submit.json`: the [`Submission`]: sweep, fingerprint, shard count, backend, the binary,
//!   and the job ids (`array_job`, `merge_job`), written once both jobs are accepted;
//! - `array.sbatch`: the array job, task K runs `sweep FILE --shard K/N --resume` into
//!   `shards/K/` (so a requeued or resubmitted task finishes its shard instead of restarting);
//! - `merge.sbatch`: `merge shards/0 .. shards/N-1 --out merged`, submitted with
//!   `--dependency=afterok:<array job>`;
//! - `shards/K/`: shard K's sweep folder ([`crate::engine`]'s contract);
//! - `merged/`: the merged result, byte-identical to an unsharded run (`cases.csv`, maps;
//!   `summary.json` except `timing`);
//! - `logs/`: `shard-K.<job>.out` per task attempt, `merge.<job>.out`.

pub mod job_sweep;
pub mod slurm;
pub mod status;

use model::error::Error;
use std::path::{Path, PathBuf};

/// `submit.json` of a job folder.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Submission {
    /// Sweep name.
    pub name: String,
    /// The sweep file, absolute (the shards read it: do not edit it before the merge).
    pub sweep_file: String,
    /// Fingerprint of the resolved cases at submit time (each shard's `state.json` must match).
    pub fingerprint: String,
    /// Cases in the sweep (a refined sweep: the most its refinement can run).
    pub n_cases: u64,
    /// A refined sweep (`[refine]`): its shards own whole lines or slices and run as many
    /// cases as their refinement needs, each shard's `state.json` records the whole run's
    /// fingerprint and case count (docs/REFINE.md). Absent (false) in older `submit.json`.
    #[serde(default)]
    pub refined: bool,
    /// Number of shards = array tasks 0..shards-1.
    pub shards: u64,
    /// Backend every shard runs on: `cpu` or `gpu`.
    pub backend: String,
    /// The rotorsweep binary the scripts call (the one that ran `submit`).
    pub rotorsweep: String,
    /// Slurm job id of the array.
    pub array_job: String,
    /// Slurm job id of the merge job.
    pub merge_job: String,
}

/// The paths inside a job folder.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The job folder (absolute).
    pub dir: PathBuf,
}

impl Layout {
    /// `submit.json`.
    pub fn submission(&self) -> PathBuf {
        self.dir.join("submit.json")
    }
    /// `array.sbatch`.
    pub fn array_script(&self) -> PathBuf {
        self.dir.join("array.sbatch")
    }
    /// `merge.sbatch`.
    pub fn merge_script(&self) -> PathBuf {
        self.dir.join("merge.sbatch")
    }
    /// `shards/`.
    pub fn shards(&self) -> PathBuf {
        self.dir.join("shards")
    }
    /// `shards/K/`.
    pub fn shard(&self, k: u64) -> PathBuf {
        self.shards().join(k.to_string())
    }
    /// `merged/`.
    pub fn merged(&self) -> PathBuf {
        self.dir.join("merged")
    }
    /// `logs/`.
    pub fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }
}

/// The most shards (array tasks) of one job: Slurm's own largest array is 4000001 tasks
/// (`MaxArraySize`, default 1001), and `status` reads every shard's folder, some 3 µs a shard:
/// 10^5 shards keep a `status` under a few seconds and its memory to some 10 MB (the old
/// unbounded count made `"shards": 100000000` take 1 GB and minutes, and 2^64 - 1 panic).
pub const MAX_SHARDS: u64 = 100_000;

/// Refuses a shard count outside 1 to [`MAX_SHARDS`]; `what` names the input (`--shards N`, or
/// the `submit.json` that says it).
pub(crate) fn check_shards(shards: u64, what: &str) -> Result<(), Error> {
    if !(1..=MAX_SHARDS).contains(&shards) {
        return Err(Error::Input(format!(
            "{what}: must be 1 to {MAX_SHARDS} shards (a Slurm array of at most that many tasks)"
        )));
    }
    Ok(())
}

/// Reads `submit.json` of job folder `dir`, refusing a shard count that `submit` never writes
/// (outside 1 to [`MAX_SHARDS`], or more shards than cases of a plain sweep).
pub(crate) fn read_submission(dir: &Path) -> Result<Submission, Error> {
    let p = Layout {
        dir: dir.to_path_buf(),
    }
    .submission();
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Input(format!(
            "{}: not a job folder of `rotorsweep submit` (cannot read submit.json: {e})",
            dir.display()
        ))
    })?;
    let sub: Submission = serde_json::from_str(&text).map_err(|e| {
        Error::Input(format!(
            "{}: not a rotorsweep submit.json: {e}",
            p.display()
        ))
    })?;
    let what = || format!("{}: \"shards\": {}", p.display(), sub.shards);
    check_shards(sub.shards, &what())?;
    if !sub.refined && sub.shards > sub.n_cases {
        return Err(Error::Input(format!(
            "{}: more shards than the sweep's {} cases (\"n_cases\"); submit never writes that: the file was edited or damaged",
            what(),
            sub.n_cases
        )));
    }
    Ok(sub)
}

/// `s` as one word of a bash command line: unchanged when it holds only characters that need
/// no quoting, else in single quotes (a `'` inside becomes `'\''`).
pub fn sh_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-./:=,+@%".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sh_quote_leaves_plain_words_and_quotes_the_rest() {
        assert_eq!(sh_quote("/opt/rs/bin/rotorsweep"), "/opt/rs/bin/rotorsweep");
        assert_eq!(sh_quote("a b"), "'a b'");
        assert_eq!(sh_quote("it's"), r"'it'\''s'");
        assert_eq!(sh_quote(""), "''");
        assert_eq!(sh_quote("$HOME"), "'$HOME'");
    }
}

//! `rotorsweep status DIR`: progress of a submitted sweep read from its job folder alone (no
//! scheduler needed): per shard finished / running / missing and its complete rows.
//!
//! A shard is
//! - **finished** when `shards/K/summary.json` exists (the engine writes it last);
//! - **running** when `shards/K/state.json` exists but no summary: the task is running, or it
//!   stopped (cancelled, failed, out of time) and must be resubmitted: `squeue` tells which;
//! - **missing** when `shards/K/` holds no `state.json`: the task has not started;
//! - **other** when its `state.json` names another sweep or case range than `submit.json`.
//!
//! Cases done: a finished shard's range; a running shard's complete rows of `cases.csv`
//! (lines ending in a newline, less the header), the rows `--resume` keeps. A refined sweep's
//! shard (`submit.json` `refined`) runs as many cases as its refinement needs: its complete
//! rows, finished or not, against at most the refinement's largest count.

use super::{Layout, Submission, read_submission};
use crate::engine::Shard;
use crate::folder::{CASES_FILE, STATE_FILE, SUMMARY_FILE, read_state};
use model::error::Error;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

/// Where one shard stands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardState {
    /// `summary.json` present.
    Finished,
    /// `state.json` present, no summary: running, or stopped.
    Running,
    /// Not started.
    Missing,
    /// The folder holds another sweep or range (why).
    Other(String),
}

impl ShardState {
    /// `finished`, `running`, `missing` or `other`.
    pub fn name(&self) -> &'static str {
        match self {
            ShardState::Finished => "finished",
            ShardState::Running => "running",
            ShardState::Missing => "missing",
            ShardState::Other(_) => "other",
        }
    }
}

/// One shard's progress.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardStatus {
    /// Shard index K.
    pub k: u64,
    /// Its cases.
    pub range: Range<u64>,
    /// Where it stands.
    pub state: ShardState,
    /// Complete rows on disk.
    pub rows: u64,
}

/// Progress of a job folder.
#[derive(Debug, Clone)]
pub struct Progress {
    /// `submit.json`.
    pub submission: Submission,
    /// Every shard, in order.
    pub shards: Vec<ShardStatus>,
    /// `merged/summary.json` exists.
    pub merged: bool,
}

impl Progress {
    /// Shards in `state`'s kind (compared by name).
    pub fn count(&self, name: &str) -> usize {
        self.shards
            .iter()
            .filter(|s| s.state.name() == name)
            .count()
    }

    /// Complete rows over all shards.
    pub(crate) fn cases_done(&self) -> u64 {
        self.shards.iter().map(|s| s.rows).sum()
    }

    /// Shards not finished (running, missing or other), as in `sbatch --array=`.
    pub fn unfinished(&self) -> Vec<u64> {
        self.shards
            .iter()
            .filter(|s| s.state != ShardState::Finished)
            .map(|s| s.k)
            .collect()
    }
}

/// Counts the complete lines of `path` (those ending in `\n`).
fn complete_lines(path: &Path) -> Result<u64, Error> {
    let mut f = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(Error::io(path, e)),
    };
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if k == 0 {
            return Ok(n);
        }
        n += buf[..k].iter().filter(|&&b| b == b'\n').count() as u64;
    }
}

/// Reads the progress of job folder `dir`.
pub fn read(dir: &Path) -> Result<Progress, Error> {
    let sub = read_submission(dir)?;
    let layout = Layout {
        dir: dir.to_path_buf(),
    };
    let mut shards = Vec::with_capacity(sub.shards as usize);
    for k in 0..sub.shards {
        let range = Shard { k, n: sub.shards }.range(sub.n_cases);
        let d = layout.shard(k);
        let (state, rows) = if !d.join(STATE_FILE).exists() {
            (ShardState::Missing, 0)
        } else {
            match read_state(&d) {
                Err(e) => (ShardState::Other(e.to_string()), 0),
                Ok(s) if s.fingerprint != sub.fingerprint || s.n_cases != sub.n_cases => (
                    ShardState::Other(format!(
                        "holds sweep {} ({} cases), submit.json says {} ({} cases)",
                        s.fingerprint, s.n_cases, sub.fingerprint, sub.n_cases
                    )),
                    0,
                ),
                // a refined sweep's shard: its whole run's range, any count of rows; which
                // shard it is, its state.json says
                Ok(s) if sub.refined && s.shard != Some(format!("{k}/{}", sub.shards)) => (
                    ShardState::Other(format!(
                        "holds {}, this is shard {k}/{}",
                        s.shard
                            .map_or("the whole run".into(), |l| format!("shard {l}")),
                        sub.shards
                    )),
                    0,
                ),
                Ok(_) if sub.refined => {
                    let rows = complete_lines(&d.join(CASES_FILE))?.saturating_sub(1);
                    if d.join(SUMMARY_FILE).exists() {
                        (ShardState::Finished, rows)
                    } else {
                        (ShardState::Running, rows)
                    }
                }
                Ok(s) if s.first_case != range.start || s.end_case != range.end => (
                    ShardState::Other(format!(
                        "holds cases {}..{}, shard {k}/{} is {}..{}",
                        s.first_case, s.end_case, sub.shards, range.start, range.end
                    )),
                    0,
                ),
                Ok(_) if d.join(SUMMARY_FILE).exists() => {
                    (ShardState::Finished, range.end - range.start)
                }
                Ok(_) => {
                    let lines = complete_lines(&d.join(CASES_FILE))?;
                    (
                        ShardState::Running,
                        lines.saturating_sub(1).min(range.end - range.start),
                    )
                }
            }
        };
        shards.push(ShardStatus {
            k,
            range,
            state,
            rows,
        });
    }
    let merged = layout.merged().join(SUMMARY_FILE).exists();
    Ok(Progress {
        submission: sub,
        shards,
        merged,
    })
}

/// `1,3-5,9`: shard indices as Slurm's `--array=` list.
pub(crate) fn array_list(ks: &[u64]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < ks.len() {
        let mut j = i;
        while j + 1 < ks.len() && ks[j + 1] == ks[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            ks[i].to_string()
        } else {
            format!("{}-{}", ks[i], ks[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// Most shards listed one per line; beyond, only the unfinished ones are.
const LIST_ALL_UP_TO: usize = 32;

/// The report `rotorsweep status` prints.
pub fn report(p: &Progress, dir: &Path) -> String {
    let s = &p.submission;
    let layout = Layout {
        dir: dir.to_path_buf(),
    };
    let mut out = format!(
        "sweep {}: {}{} cases in {} shards on {} (fingerprint {}; array job {}, merge job {})\n",
        s.name,
        if s.refined { "at most " } else { "" },
        s.n_cases,
        s.shards,
        s.backend,
        s.fingerprint,
        s.array_job,
        s.merge_job
    );
    for sh in &p.shards {
        if p.shards.len() > LIST_ALL_UP_TO && sh.state == ShardState::Finished {
            continue;
        }
        let note = match &sh.state {
            ShardState::Finished => String::new(),
            ShardState::Running => "  (no summary.json yet: running, or stopped)".into(),
            ShardState::Missing => "  (not started)".into(),
            ShardState::Other(why) => format!("  ({why})"),
        };
        let of = if s.refined {
            String::new() // a refined shard runs what its refinement needs
        } else {
            format!("/{}", sh.range.end - sh.range.start)
        };
        out.push_str(&format!(
            "shard {}: {:<8} {}{of} cases{note}\n",
            sh.k,
            sh.state.name(),
            sh.rows,
        ));
    }
    out.push_str(&format!(
        "shards: {} finished, {} running, {} missing, {} other (of {}); cases done: {} of {}\n",
        p.count("finished"),
        p.count("running"),
        p.count("missing"),
        p.count("other"),
        s.shards,
        p.cases_done(),
        if s.refined {
            format!(
                "at most {} (refined: the cases run depend on the refinement)",
                s.n_cases
            )
        } else {
            s.n_cases.to_string()
        }
    ));
    if p.merged {
        out.push_str(&format!("merged: yes, {}\n", layout.merged().display()));
    } else {
        out.push_str(&format!(
            "merged: no ({} is written by the merge job once every shard finished)\n",
            layout.merged().display()
        ));
        let todo = p.unfinished();
        if !todo.is_empty() {
            out.push_str(&format!(
                "to resubmit the unfinished shards once none of them is queued (squeue -j {}):\n  sbatch --array={} {}\n  sbatch --dependency=afterok:<that job> {}\n",
                s.array_job,
                array_list(&todo),
                layout.array_script().display(),
                layout.merge_script().display()
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_lists_join_runs() {
        assert_eq!(array_list(&[1, 3, 4, 5, 9]), "1,3-5,9");
        assert_eq!(array_list(&[0]), "0");
        assert_eq!(array_list(&[]), "");
    }
}

//! `summary.json`: written last, its presence marks a finished run ([`Summary`], made by
//! [`Summary::new`] alone), with the outcome counts ([`Counts`]) and the timing ([`Timing`]).

use super::names::SUMMARY_FILE;
use super::state::{PathRange, State, path_ranges};
use model::backend::BackendInfo;
use model::error::Error;
use model::metrics::Outcome;
use model::output::write_atomic;
use std::path::Path;

/// Counts per outcome.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Counts {
    /// Stable cases.
    pub stable: u64,
    /// Unsettled cases.
    pub unsettled: u64,
    /// Diverged cases.
    pub diverged: u64,
    /// Touchdown cases.
    pub touchdown: u64,
    /// Cases that ended through backup-bearing contact (MODEL.md §11); written only when
    /// there are some, so the summaries of sweeps without backup bearings are unchanged.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub contact: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl Counts {
    /// Counts one case of outcome `o`.
    pub(crate) fn add(&mut self, o: Outcome) {
        match o {
            Outcome::Stable => self.stable += 1,
            Outcome::Unsettled => self.unsettled += 1,
            Outcome::Diverged => self.diverged += 1,
            Outcome::Touchdown => self.touchdown += 1,
            Outcome::Contact => self.contact += 1,
        }
    }
}

/// Timing fields of `summary.json` (the only fields that differ between equal runs).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timing {
    /// Wall time of this invocation (s); for `merge`, the sum over shards.
    pub wall_s: f64,
    /// Cases run by this invocation (fewer than the range after `--resume`).
    pub cases_run: u64,
    /// Case-steps (sum of N) run by this invocation.
    pub case_steps_run: u64,
    /// case_steps_run / wall_s.
    pub case_steps_per_s: f64,
    /// Cases per chunk of this run (0 in a merged summary).
    #[serde(default)]
    pub chunk: u64,
    /// Seconds in the backend's integration of the chunks (for a GPU: upload, kernels, read
    /// back). The chunk loop is pipelined (the backend integrates chunk k+1 while the host
    /// does chunk k's columns and rows), so the three parts can sum to more than `wall_s`.
    #[serde(default)]
    pub integrate_s: f64,
    /// Seconds computing the linear-analysis columns on the host (beside the integration: the
    /// pipelined chunk loop, or a refined sweep's batch whose columns run while the backend
    /// integrates it).
    #[serde(default)]
    pub columns_s: f64,
    /// Seconds formatting and writing `cases.csv` rows.
    #[serde(default)]
    pub io_s: f64,
    /// GPU: invocations per workgroup (0 on the CPU).
    #[serde(default)]
    pub workgroup_size: u32,
    /// GPU: cases per device batch, the largest run (a chunk beyond the adapter's limits or
    /// memory budget runs as several batches; 0 on the CPU).
    #[serde(default)]
    pub gpu_batch: u64,
    /// GPU: device memory per case, bytes (parameters, state, rings, `x_A` history) of the
    /// largest case (0 on the CPU).
    #[serde(default)]
    pub bytes_per_case: u64,
    /// GPU: step-kernel slices run, summed over the batches (a batch stops once none of its
    /// cases is still running; 0 on the CPU and in a merged summary).
    #[serde(default)]
    pub gpu_slices_run: u64,
    /// GPU: the slices the same batches take without that early stop (0 on the CPU and in a
    /// merged summary).
    #[serde(default)]
    pub gpu_slices_planned: u64,
    /// GPU: steps per dispatch the run ended with (fewer than `--k-steps` where the adapter's
    /// loop limit cut slices short; 0 on the CPU and in a merged summary).
    #[serde(default)]
    pub gpu_k_steps: u32,
    /// GPU: step slices run again from their saved state with half the steps after a loop
    /// limit cut one short (0 on the CPU and in a merged summary).
    #[serde(default)]
    pub gpu_slices_rerun: u64,
    /// GPU: settling scans run again the same way.
    #[serde(default)]
    pub gpu_settle_reruns: u64,
}

impl Timing {
    /// `case_steps_run / wall_s`, 0 for no time.
    pub fn rate(case_steps_run: u64, wall_s: f64) -> f64 {
        if wall_s > 0.0 {
            case_steps_run as f64 / wall_s
        } else {
            0.0
        }
    }

    /// Sets `wall_s` and the rate it gives.
    pub(crate) fn set_wall(&mut self, wall_s: f64) {
        self.wall_s = wall_s;
        self.case_steps_per_s = Timing::rate(self.case_steps_run, wall_s);
    }

    /// The GPU fields of a backend's [`model::backend::DeviceSizing`] (all 0 for none).
    pub(crate) fn from_sizing(s: Option<model::backend::DeviceSizing>) -> Timing {
        let s = s.unwrap_or_default();
        Timing {
            workgroup_size: s.workgroup_size,
            gpu_batch: s.batch,
            bytes_per_case: s.bytes_per_case,
            gpu_slices_run: s.slices_run,
            gpu_slices_planned: s.slices_planned,
            gpu_k_steps: s.k_steps,
            gpu_slices_rerun: s.slices_rerun,
            gpu_settle_reruns: s.settle_reruns,
            ..Timing::default()
        }
    }
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Sweep name.
    pub name: String,
    /// The sweep file as given on the command line.
    pub sweep_file: String,
    /// Scenario.
    pub scenario: String,
    /// grid | zip | lhs.
    pub combine: String,
    /// Fingerprint of the resolved cases of the whole sweep.
    pub fingerprint: String,
    /// Cases in the whole sweep.
    pub n_cases: u64,
    /// `K/N` or null.
    pub shard: Option<String>,
    /// First case in this output.
    pub first_case: u64,
    /// One past the last case in this output.
    pub end_case: u64,
    /// Sum of N over the cases in this output.
    pub case_steps: u64,
    /// Cases per outcome.
    pub counts: Counts,
    /// Map files written.
    pub maps: Vec<String>,
    /// Backend that ran the cases.
    pub backend: String,
    /// f64 | f32.
    pub precision: String,
    /// Adapter (GPU) or CPU description.
    pub adapter: String,
    /// Adapter device type, `host` for the CPU.
    pub device_type: String,
    /// Worker threads (CPU).
    pub threads: usize,
    /// How the path was chosen: `--backend cpu`, `--backend gpu`, or `auto: ` with what
    /// `--backend auto` chose and why; null where no command line chose it (a library
    /// caller), absent in summaries of older versions.
    #[serde(default)]
    pub backend_choice: Option<String>,
    /// rotorsweep version.
    pub rotorsweep_version: String,
    /// Git revision of the build.
    pub git_revision: String,
    /// Present only when different paths ran different rows (`--allow-mixed`): each row range
    /// and its backend, precision and adapter; the fields above then describe the last run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mixed: Option<Vec<PathRange>>,
    /// Timing (not reproducible).
    pub timing: Timing,
}
/// Reads `summary.json` of `dir`; a missing one means the run has not finished.
pub fn read_summary(dir: &Path) -> Result<Summary, Error> {
    let sp = dir.join(SUMMARY_FILE);
    let text = std::fs::read_to_string(&sp).map_err(|e| {
        Error::Input(format!(
            "{}: no readable summary.json ({e}): the sweep is unfinished or a shard (finish it with --resume, or merge the shards)",
            dir.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Input(format!("{}: not a rotorsweep summary: {e}", sp.display())))
}

/// Writes `summary.json` of `dir` (last: it marks a finished run).
pub fn write_summary(dir: &Path, s: &impl serde::Serialize) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(s).expect("summary serialises") + "\n";
    write_atomic(dir.join(SUMMARY_FILE), json.as_bytes())
}

/// What a summary says of the sweep itself.
#[derive(Debug, Clone, Copy)]
pub struct SweepNames<'a> {
    /// Sweep name.
    pub name: &'a str,
    /// The sweep file as given on the command line.
    pub sweep_file: &'a str,
    /// Scenario name.
    pub scenario: &'a str,
    /// grid | zip | lhs (a refined sweep: grid).
    pub combine: &'a str,
}

impl Summary {
    /// The summary of the rows `state.first_case..state.end_case` of the sweep `sweep`
    /// (`state.n_cases` in all, fingerprint and shard from `state`; `mixed` from its paths,
    /// present only when they differ), `case_steps` their sum of N, run on `info`.
    pub fn new(
        sweep: SweepNames<'_>,
        state: &State,
        case_steps: u64,
        counts: Counts,
        maps: Vec<String>,
        info: &BackendInfo,
        timing: Timing,
    ) -> Summary {
        Summary {
            name: sweep.name.to_string(),
            sweep_file: sweep.sweep_file.to_string(),
            scenario: sweep.scenario.to_string(),
            combine: sweep.combine.to_string(),
            fingerprint: state.fingerprint.clone(),
            n_cases: state.n_cases,
            shard: state.shard.clone(),
            first_case: state.first_case,
            end_case: state.end_case,
            case_steps,
            counts,
            maps,
            backend: info.backend.clone(),
            precision: info.precision.clone(),
            adapter: info.adapter.clone(),
            device_type: info.device_type.clone(),
            threads: info.threads,
            backend_choice: info.choice.clone(),
            rotorsweep_version: env!("CARGO_PKG_VERSION").to_string(),
            git_revision: env!("ROTORSWEEP_GIT_REV").to_string(),
            mixed: path_ranges(&state.paths, state.first_case, state.end_case),
            timing,
        }
    }

    /// The path that ran its rows (the last run's, see `mixed`), as a backend description.
    pub(crate) fn backend_info(&self) -> BackendInfo {
        BackendInfo {
            backend: self.backend.clone(),
            precision: self.precision.clone(),
            adapter: self.adapter.clone(),
            device_type: self.device_type.clone(),
            threads: self.threads,
            choice: self.backend_choice.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::state::RunPath;
    use super::*;

    fn info(backend: &str) -> BackendInfo {
        BackendInfo {
            backend: backend.into(),
            precision: if backend == "cpu" { "f64" } else { "f32" }.into(),
            adapter: "a".into(),
            device_type: "host".into(),
            threads: 3,
            choice: Some("--backend cpu".into()),
        }
    }

    fn names(combine: &str) -> SweepNames<'_> {
        SweepNames {
            name: "s",
            sweep_file: "s.toml",
            scenario: "step",
            combine,
        }
    }

    /// The summary of a grid sweep of 77 steps a case from `st`, run on `backend`.
    fn made(st: &State, backend: &str) -> Summary {
        let names = names("grid");
        let (counts, timing) = (Counts::default(), Timing::default());
        Summary::new(names, st, 77, counts, vec![], &info(backend), timing)
    }

    /// The one constructor takes the range, shard and fingerprint from the state, the path
    /// from the backend, and sets `mixed` only when the state's paths differ; the path
    /// read back from a summary is the one it was made from.
    #[test]
    fn new_fills_from_state_and_info() {
        let mut st = State {
            fingerprint: "00ff".into(),
            n_cases: 10,
            shard: Some("1/2".into()),
            first_case: 5,
            end_case: 10,
            paths: vec![RunPath::of(&info("cpu"), 5)],
        };
        let s = made(&st, "cpu");
        assert_eq!(
            (
                s.fingerprint.as_str(),
                s.n_cases,
                s.shard.as_deref(),
                s.first_case,
                s.end_case
            ),
            ("00ff", 10, Some("1/2"), 5, 10)
        );
        assert_eq!(
            (s.case_steps, s.threads, s.combine.as_str()),
            (77, 3, "grid")
        );
        assert_eq!(s.mixed, None);
        assert_eq!(s.backend_info(), info("cpu"));
        st.paths.push(RunPath::of(&info("gpu"), 7));
        let s = made(&st, "gpu");
        let mixed = s.mixed.expect("two paths");
        println!("mixed: {mixed:?}");
        assert_eq!(
            mixed
                .iter()
                .map(|r| (r.first_case, r.end_case))
                .collect::<Vec<_>>(),
            vec![(5, 7), (7, 10)]
        );
    }

    /// `summary.json` written is read back equal; a missing one says the run is unfinished.
    #[test]
    fn write_then_read() {
        let dir = tempfile::tempdir().expect("temp dir");
        let err = read_summary(dir.path()).expect_err("no summary.json");
        assert!(err.to_string().contains("unfinished"), "{err}");
        let st = State {
            fingerprint: "ab".into(),
            n_cases: 1,
            shard: None,
            first_case: 0,
            end_case: 1,
            paths: Vec::new(),
        };
        let names = names("zip");
        let s = Summary::new(
            names,
            &st,
            1,
            Counts::default(),
            vec!["m.csv".into()],
            &info("cpu"),
            Timing::default(),
        );
        write_summary(dir.path(), &s).expect("write");
        assert_eq!(read_summary(dir.path()).expect("read"), s);
    }
}

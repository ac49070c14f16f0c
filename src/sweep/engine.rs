//! Running a plan: validation of every case before anything is written, chunked execution
//! through a [`Backend`], rows appended per completed chunk, resume and shards.
//!
//! Output folder contract (also what `merge` reads; guarantees in docs/RELIABILITY.md):
//! - `.rotorsweep.lock`: an exclusive `flock` held by the one process writing the folder,
//!   recording its pid and host (see [`crate::output::DirLock`]);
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
//!   presence marks a finished run; with `[uncertain]` also `designs.csv`
//!   ([`super::designs`]), rebuilt from `cases.csv` by the run or by `merge`.
//!
//! Results never depend on thread count, chunk size or shards: each case is a pure function of
//! its index, and rows are written in case order.

use super::cases::{CasesReader, Sums};
use super::columns::{self, case_fields, join};
use super::map::{self, MapAcc};
use super::plan::Plan;
use crate::analysis::linear::{IsoZones, LinearResult, analyse_with};
use crate::backend::{Backend, BackendInfo};
use crate::case::{Case, CaseParams};
use crate::error::Error;
use crate::metrics::{Metrics, Outcome};
use crate::output::write_atomic;
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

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

/// Name of the per-row checksum file beside `cases.csv`.
pub const SUMS_FILE: &str = "cases.sum";

/// Shard K of N (0-based): the contiguous case range `[K*n/N, (K+1)*n/N)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard (0 <= k < n).
    pub k: u64,
    /// Number of shards.
    pub n: u64,
}

impl Shard {
    /// Parses `K/N`.
    pub fn parse(s: &str) -> Result<Self, Error> {
        let bad = || {
            Error::Input(format!(
                "--shard {s}: must be K/N with whole numbers 0 <= K < N (K is 0-based)"
            ))
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u64 = k.trim().parse().map_err(|_| bad())?;
        let n: u64 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k >= n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// This shard's cases among `n_cases`.
    pub fn range(&self, n_cases: u64) -> Range<u64> {
        let at = |k: u64| (k as u128 * n_cases as u128 / self.n as u128) as u64;
        at(self.k)..at(self.k + 1)
    }

    /// `K/N`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.k, self.n)
    }
}

/// What validating every case found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Validated {
    /// FNV-1a 64 of the header and every case's parameter columns (hex).
    pub fingerprint: String,
    /// Sum of N (steps) over all cases.
    pub case_steps: u64,
    /// Sum of N over the cases in `range`.
    pub range_case_steps: u64,
    /// The cases this run covers.
    pub range: Range<u64>,
    /// The largest ring, `x_A` history and delay line of the cases in `range`, part by part:
    /// what sizes a GPU chunk.
    pub largest: crate::gpu::ensemble::CaseSize,
}

/// FNV-1a 64.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Hashes `bytes` in.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// The hash as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Case `i` of `plan`, resolved; an error is a sweep-file error naming the axis or key.
pub fn resolve_case(plan: &Plan, i: u64) -> Result<(crate::case::CaseParams, Case), Error> {
    let sweep_err = |msg: String| Error::SweepFile {
        path: plan.path.clone(),
        msg,
    };
    let assignments = || {
        plan.axes
            .iter()
            .enumerate()
            .map(|(a, ax)| {
                let whole = crate::case::params::spec(ax.param)
                    .is_some_and(|s| s.kind == crate::case::params::Kind::Whole);
                let v = match plan.axis_value(i, a) {
                    crate::case::params::Value::Num(x) if whole => format!("{x}"),
                    crate::case::params::Value::Num(x) => crate::util::fmt_f64(x),
                    crate::case::params::Value::Material(m) => format!("\"{}\"", m.name()),
                };
                format!("{} = {v}", ax.param)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let p = plan.case_params(i).map_err(|(a, m)| {
        if a >= plan.axes.len() {
            let u = plan.uncertain.as_ref().expect("an uncertain index");
            let (d, s) = plan.design_sample(i);
            return match u.params.get(a - plan.axes.len()) {
                Some(up) => sweep_err(format!(
                    "line {}: [uncertain] {}: case {i} (design {d}, sample {s}): {m}",
                    up.line, up.param
                )),
                None => sweep_err(format!(
                    "case {i} (design {d}{}): {m}",
                    if plan.axes.is_empty() {
                        String::new()
                    } else {
                        format!(": {}", assignments())
                    }
                )),
            };
        }
        let ax = &plan.axes[a];
        sweep_err(format!(
            "line {}: [[axis]] param = \"{}\": case {i} ({}): {m}",
            ax.line,
            ax.param,
            assignments()
        ))
    })?;
    let c = p.resolve().map_err(|e| {
        let (name, detail) = match &e {
            Error::Param {
                name,
                value,
                allowed,
            } => (*name, format!("{name} = {value}: must be {allowed}")),
            other => ("", other.to_string()),
        };
        // a rule broken by a draw names the draw, not the other side of the rule (issue 22: a
        // dt_s draw was blamed on [base] t_end_s)
        let uncertain = plan.uncertain.as_ref().and_then(|u| {
            u.params
                .iter()
                .find(|up| up.param == name)
                .or_else(|| plan.culprit_draw(i).map(|j| &u.params[j]))
        });
        let place = if let Some(up) = uncertain {
            let (d, s) = plan.design_sample(i);
            format!(
                "line {}: [uncertain] {} (design {d}, sample {s}; truncate or narrow the distribution)",
                up.line, up.param
            )
        } else if let Some(a) = plan.axis_of(name) {
            format!("line {}: [[axis]] param = \"{name}\"", plan.axes[a].line)
        } else if let Some((_, l)) = plan.base_keys.iter().find(|(k, _)| *k == name) {
            format!("line {l}: [base] {name}")
        } else {
            format!("{name} (a default, derived from the other parameters)")
        };
        let case = if plan.axes.is_empty() {
            format!("case {i}")
        } else {
            format!("case {i} ({})", assignments())
        };
        sweep_err(format!("{place}: {case}: {detail}"))
    })?;
    Ok((p, c))
}

/// Resolves every case (streaming, no list kept): the first invalid case is an error.
pub fn validate(plan: &Plan, range: Range<u64>) -> Result<Validated, Error> {
    let mut h = Fnv::default();
    h.write(columns::header_for(plan).join(",").as_bytes());
    h.write(if plan.linear {
        b"linear\n"
    } else {
        b"no linear\n"
    });
    // only when set, so the fingerprints of sweeps without it stay as they were
    if let Some(r) = &plan.speed_range {
        h.write(format!("speed range {:?} {:?} {}\n", r.lo_rpm, r.hi_rpm, r.n).as_bytes());
    }
    for c in &plan.constraints {
        h.write(format!("constraint {}\n", c.describe()).as_bytes());
    }
    let (mut all, mut inside) = (0u64, 0u64);
    let mut largest = crate::gpu::ensemble::CaseSize::NONE;
    for i in 0..plan.n_cases {
        let (p, c) = resolve_case(plan, i)?;
        h.write(join(&case_fields(i, &p, &c)).as_bytes());
        h.write(b",");
        h.write(join(&columns::appended_fields(&p, &c)).as_bytes());
        if plan.uncertain.is_some() {
            let (d, s) = plan.design_sample(i);
            h.write(format!(",{d},{s}").as_bytes());
        }
        h.write(b"\n");
        all += c.n_steps as u64;
        if range.contains(&i) {
            inside += c.n_steps as u64;
            largest = largest.max(crate::gpu::ensemble::CaseSize::of(&c));
        }
    }
    Ok(Validated {
        fingerprint: h.hex(),
        case_steps: all,
        range_case_steps: inside,
        range,
        largest,
    })
}

/// `state.json`: what a resumed run and `merge` must agree on.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct State {
    /// Fingerprint of the resolved cases of the whole sweep.
    pub fingerprint: String,
    /// Cases in the whole sweep.
    pub n_cases: u64,
    /// `K/N`, or null for the whole sweep.
    pub shard: Option<String>,
    /// First case of this run.
    pub first_case: u64,
    /// One past the last case of this run.
    pub end_case: u64,
    /// The path that ran each row range, in case order: entry `j` ran cases
    /// `from_case..` up to the next entry's `from_case` (or `end_case`). More than one entry
    /// only with `--allow-mixed`; empty in folders of older rotorsweep versions.
    #[serde(default)]
    pub paths: Vec<RunPath>,
}

impl State {
    /// Same sweep and same case range (the path is checked apart).
    fn same_range(&self, o: &State) -> bool {
        self.fingerprint == o.fingerprint
            && self.n_cases == o.n_cases
            && self.shard == o.shard
            && self.first_case == o.first_case
            && self.end_case == o.end_case
    }
}

/// The path that computed a range of rows.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RunPath {
    /// First case of the range.
    pub from_case: u64,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Adapter kind (`host` for the CPU, else the GPU's device type).
    pub device_type: String,
    /// GPU adapter name (`cpu` for the CPU path, whose thread count never changes a result).
    pub adapter: String,
}

impl RunPath {
    /// The path of `info`, from case `from_case`.
    pub fn of(info: &BackendInfo, from_case: u64) -> Self {
        RunPath {
            from_case,
            backend: info.backend.clone(),
            precision: info.precision.clone(),
            device_type: info.device_type.clone(),
            adapter: if info.backend == "cpu" {
                "cpu".into()
            } else {
                info.adapter.clone()
            },
        }
    }
    /// What decides the results: backend, precision, adapter kind and (GPU) adapter name.
    pub fn key(&self) -> (&str, &str, &str, &str) {
        (
            &self.backend,
            &self.precision,
            &self.device_type,
            &self.adapter,
        )
    }
    /// Whether two paths give the same results (everything but `from_case` equal).
    pub fn same_path(&self, o: &RunPath) -> bool {
        self.key() == o.key()
    }
    /// `cpu f64 (host)` or `gpu f32 (DiscreteGpu: NAME)`.
    pub fn describe(&self) -> String {
        if self.backend == "cpu" {
            format!("{} {} ({})", self.backend, self.precision, self.device_type)
        } else {
            format!(
                "{} {} ({}: {})",
                self.backend, self.precision, self.device_type, self.adapter
            )
        }
    }
}

/// A row range and the path that ran it (`summary.json` `mixed`, only when paths differ).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PathRange {
    /// First case.
    pub first_case: u64,
    /// One past the last case.
    pub end_case: u64,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Adapter kind.
    pub device_type: String,
    /// GPU adapter name, `cpu` for the CPU path.
    pub adapter: String,
}

/// The row ranges of `paths` within `first..end`, equal neighbours joined; `None` when one path
/// ran every row.
pub fn path_ranges(paths: &[RunPath], first: u64, end: u64) -> Option<Vec<PathRange>> {
    let mut out: Vec<PathRange> = Vec::new();
    for (j, p) in paths.iter().enumerate() {
        let to = paths.get(j + 1).map_or(end, |n| n.from_case);
        if to <= p.from_case {
            continue;
        }
        match out.last_mut() {
            Some(l)
                if (
                    l.backend.as_str(),
                    l.precision.as_str(),
                    l.device_type.as_str(),
                    l.adapter.as_str(),
                ) == p.key() =>
            {
                l.end_case = to
            }
            _ => out.push(PathRange {
                first_case: p.from_case.max(first),
                end_case: to,
                backend: p.backend.clone(),
                precision: p.precision.clone(),
                device_type: p.device_type.clone(),
                adapter: p.adapter.clone(),
            }),
        }
    }
    (out.len() > 1).then_some(out)
}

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
}

impl Counts {
    /// Counts one case of outcome `o`.
    pub(crate) fn add(&mut self, o: Outcome) {
        match o {
            Outcome::Stable => self.stable += 1,
            Outcome::Unsettled => self.unsettled += 1,
            Outcome::Diverged => self.diverged += 1,
            Outcome::Touchdown => self.touchdown += 1,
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
    /// Seconds computing the linear-analysis columns on the host.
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
    pub fn set_wall(&mut self, wall_s: f64) {
        self.wall_s = wall_s;
        self.case_steps_per_s = Timing::rate(self.case_steps_run, wall_s);
    }

    /// The GPU fields of a backend's [`crate::backend::DeviceSizing`] (all 0 for none).
    pub fn from_sizing(s: Option<crate::backend::DeviceSizing>) -> Timing {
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

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Whether `dir` is missing or holds nothing but its lock file and temporary files of a run
/// killed before it wrote `state.json` (see [`crate::output::AtomicFile`]).
pub(crate) fn dir_is_empty(dir: &Path) -> Result<bool, Error> {
    match std::fs::read_dir(dir) {
        Ok(it) => {
            for e in it {
                let e = e.map_err(io(dir))?;
                let name = e.file_name().to_string_lossy().into_owned();
                let temp = crate::output::temp_pid(&name).is_some();
                if name != crate::output::LOCK_FILE && !temp {
                    return Ok(false);
                }
            }
            Ok(true)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(true),
        Err(e) => Err(Error::io(dir, e)),
    }
}

/// Reads `state.json` of `dir`.
pub fn read_state(dir: &Path) -> Result<State, Error> {
    let p = dir.join("state.json");
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Input(format!(
            "{}: not a rotorsweep sweep folder (cannot read state.json: {e})",
            dir.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Input(format!("{}: not a rotorsweep state file: {e}", p.display())))
}

fn write_state(dir: &Path, state: &State) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(state).expect("state serialises") + "\n";
    write_atomic(dir.join("state.json"), json.as_bytes())
}

/// FNV-1a 64 of one `cases.csv` row (without its newline).
pub fn row_sum(row: &str) -> u64 {
    let mut h = Fnv::default();
    h.write(row.as_bytes());
    h.0
}

/// The `cases.sum` line of a row.
pub fn sum_line(case_id: u64, row: &str) -> String {
    format!("{case_id} {:016x}\n", row_sum(row))
}

/// What checking `cases.csv` against `cases.sum` found.
#[derive(Debug, Clone, Default)]
pub struct RowCheck {
    /// Rows that count as written: a complete line with its checksum line (all complete lines
    /// when `cases.sum` is missing).
    pub rows: u64,
    /// Complete data lines in `cases.csv`.
    pub csv_rows: u64,
    /// Complete lines in `cases.sum`.
    pub sum_rows: u64,
    /// Bytes of `cases.csv` up to the end of row `rows` (0: no complete header).
    pub csv_len: u64,
    /// Bytes of `cases.sum` up to the end of line `rows`.
    pub sum_len: u64,
    /// Cases among the first `rows` whose row fails its checksum (or has none).
    pub damaged: Vec<u64>,
    /// `cases.sum` does not exist (a folder of an older rotorsweep).
    pub sums_missing: bool,
}

/// Checks every row of `dir/cases.csv` (rows from case `first_case` on) against `cases.sum`;
/// reads only. A header that differs from `header` is an error.
pub fn check_rows(dir: &Path, header: &str, first_case: u64) -> Result<RowCheck, Error> {
    let sums = Sums::read(dir)?;
    let mut rd = CasesReader::open(&dir.join("cases.csv"))?;
    let mut c = RowCheck {
        sum_rows: sums.len() as u64,
        sums_missing: sums.missing(),
        ..RowCheck::default()
    };
    let Ok(found) = rd.header() else {
        return Ok(c); // no complete header line
    };
    if found.line() != header {
        return Err(Error::Input(format!(
            "{}: its header differs from this sweep's columns (written by another rotorsweep version?); cannot resume",
            rd.path().display()
        )));
    }
    c.csv_len = rd.complete_bytes();
    let cases_path = rd.path().to_path_buf();
    rd.for_each_line(|row| {
        let id = first_case
            .checked_add(row.index)
            .ok_or_else(|| Error::Input(format!("{}: too many rows", cases_path.display())))?;
        c.csv_rows += 1;
        if c.sums_missing {
            c.damaged.push(id);
            c.csv_len = row.end;
            return Ok(());
        }
        let Some(want) = sums.get(row.index) else {
            return Ok(()); // written, but killed before its checksum: recomputed
        };
        if want.entry != Some((id, row_sum(row.line))) {
            c.damaged.push(id);
        }
        c.csv_len = row.end;
        c.sum_len = want.end;
        Ok(())
    })?;
    c.rows = if c.sums_missing {
        c.csv_rows
    } else {
        c.csv_rows.min(c.sum_rows)
    };
    Ok(c)
}

/// The error for damaged rows, naming the first few; nothing has been changed.
fn damaged_error(dir: &Path, c: &RowCheck, first_case: u64, how: &str) -> Error {
    let names: Vec<String> = c
        .damaged
        .iter()
        .take(8)
        .map(|id| format!("row {} (case {id})", id - first_case + 1))
        .collect();
    let more = if c.damaged.len() > names.len() {
        format!(" and {} more", c.damaged.len() - names.len())
    } else {
        String::new()
    };
    if c.sums_missing {
        return Error::Input(format!(
            "{}: no {SUMS_FILE} (a folder of an older rotorsweep?): its {} rows cannot be checked; {how}",
            dir.display(),
            c.damaged.len()
        ));
    }
    Error::Input(format!(
        "{}: {} rows fail their checksum in {SUMS_FILE} (edited or damaged): {}{more}; {how}",
        dir.join("cases.csv").display(),
        c.damaged.len(),
        names.join(", ")
    ))
}

/// Runs cases to `cases.csv` rows: the backend, then the linear columns on a pool of the
/// backend's thread count (all cores for a GPU).
struct Rows<'a> {
    plan: &'a Plan,
    backend: &'a dyn Backend,
    linear_pool: rayon::ThreadPool,
}

impl<'a> Rows<'a> {
    fn new(plan: &'a Plan, backend: &'a dyn Backend) -> Result<Self, Error> {
        let linear_pool = rayon::ThreadPoolBuilder::new()
            .num_threads(backend.info().threads)
            .build()
            .map_err(|e| Error::Input(format!("thread pool: {e}")))?;
        Ok(Rows {
            plan,
            backend,
            linear_pool,
        })
    }

    /// The resolved cases `ids` and their case-steps.
    fn resolve(&self, ids: &[u64]) -> Result<(Vec<CaseParams>, Vec<Case>, u64), Error> {
        let mut steps = 0u64;
        let mut params = Vec::with_capacity(ids.len());
        let mut cases = Vec::with_capacity(ids.len());
        for &k in ids {
            let (p, c) = resolve_case(self.plan, k)?;
            steps = steps.saturating_add(c.n_steps as u64);
            params.push(p);
            cases.push(c);
        }
        Ok((params, cases, steps))
    }

    /// The backend's metrics of `cases`.
    fn integrate(
        &self,
        cases: &[Case],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<Metrics>, Error> {
        let metrics = self.backend.run(cases, progress)?;
        if metrics.len() != cases.len() {
            return Err(Error::Gpu(format!(
                "backend returned {} results for {} cases",
                metrics.len(),
                cases.len()
            )));
        }
        Ok(metrics)
    }

    /// The rows (no newline) of an integrated chunk: its linear columns (on the backend's
    /// thread count) and every column of [`columns::row`] and [`columns::plan_fields`].
    fn lines(&self, done: &Integrated, split: &mut Split) -> Vec<String> {
        let t = std::time::Instant::now();
        let linear: Vec<Option<LinearResult>> = if self.plan.linear {
            use rayon::prelude::*;
            self.linear_pool.install(|| {
                done.cases
                    .par_iter()
                    .map(|c| {
                        Some(analyse_with(
                            c,
                            &IsoZones::default(),
                            self.plan.speed_range.as_ref(),
                        ))
                    })
                    .collect()
            })
        } else {
            vec![None; done.cases.len()]
        };
        split.columns_s += t.elapsed().as_secs_f64();
        done.metrics
            .iter()
            .enumerate()
            .map(|(n, m)| {
                let id = done.ids[n];
                let mut f =
                    columns::row(id, &done.params[n], &done.cases[n], m, linear[n].as_ref());
                let extra = columns::plan_fields(self.plan, id, &f);
                f.extend(extra);
                join(&f)
            })
            .collect()
    }

    /// The rows (no newline) of cases `ids` and their case-steps.
    fn compute(
        &self,
        ids: &[u64],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(Vec<String>, u64), Error> {
        let (params, cases, steps) = self.resolve(ids)?;
        let metrics = self.integrate(&cases, progress)?;
        let done = Integrated {
            ids: ids.to_vec(),
            params,
            cases,
            metrics,
        };
        Ok((self.lines(&done, &mut Split::default()), steps))
    }
}

/// `--repair`: recomputes the damaged rows among the first `c.rows` and rewrites `cases.csv`
/// and `cases.sum` (each atomically); returns the case-steps run.
fn repair(
    out: &Path,
    header: &str,
    first_case: u64,
    c: &RowCheck,
    rows: &Rows,
    chunk: u64,
    quiet: bool,
) -> Result<u64, Error> {
    let mut fixed = std::collections::HashMap::new();
    let mut steps = 0u64;
    for ids in c.damaged.chunks(chunk.min(usize::MAX as u64) as usize) {
        let (lines, st) = rows.compute(ids, &|_| {})?;
        steps = steps.saturating_add(st);
        fixed.extend(ids.iter().copied().zip(lines));
    }
    let cases_path = out.join("cases.csv");
    let mut rd = CasesReader::open(&cases_path)?;
    let mut w = crate::output::AtomicFile::create(&cases_path)?;
    let mut sums = String::with_capacity(c.rows as usize * 24);
    writeln!(w.writer(), "{header}").map_err(io(&cases_path))?;
    rd.for_each_line(|r| {
        if r.index >= c.rows {
            return Ok(());
        }
        let id = first_case + r.index;
        let row = fixed.get(&id).map_or(r.line, |s| s.as_str());
        sums.push_str(&sum_line(id, row));
        writeln!(w.writer(), "{row}").map_err(io(&cases_path))
    })?;
    drop(rd);
    w.commit()?;
    write_atomic(out.join(SUMS_FILE), sums.as_bytes())?;
    if !quiet {
        let ids: Vec<String> = c.damaged.iter().take(8).map(|i| i.to_string()).collect();
        eprintln!(
            "repaired {} rows (cases {}{})",
            c.damaged.len(),
            ids.join(", "),
            if c.damaged.len() > 8 { ", ..." } else { "" }
        );
    }
    Ok(steps)
}

/// Runs the plan's cases in `validated.range` into `opts.out`, then writes the summary and
/// (full runs) the maps. The folder is locked for the whole run.
pub fn run(
    plan: &Plan,
    validated: &Validated,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<Summary, Error> {
    run_locked(plan, validated, backend, opts).map(|(s, _lock)| s)
}

/// [`run`], returning the folder's lock too, for a caller that writes more into the folder
/// (`sweep --check`'s `check.csv`).
pub fn run_locked(
    plan: &Plan,
    validated: &Validated,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<(Summary, crate::output::DirLock), Error> {
    let start = std::time::Instant::now();
    let ctx = RunCtx {
        plan,
        backend,
        opts,
        info: backend.info(),
        header: columns::header_for(plan).join(","),
    };
    let range = validated.range.clone();
    let mut state = State {
        fingerprint: validated.fingerprint.clone(),
        n_cases: plan.n_cases,
        shard: opts.shard.map(|s| s.label()),
        first_case: range.start,
        end_case: range.end,
        paths: vec![RunPath::of(&ctx.info, range.start)],
    };
    let out = &opts.out;
    check_chunk(opts.chunk)?;
    let (lock, fresh) = lock_folder(out, opts.resume)?;
    let (done, repair_steps) = if fresh {
        ctx.start_fresh(&state)?;
        (0, 0)
    } else {
        ctx.resume(&mut state)?
    };
    // accepted: a killed run's temporary files go (a refused run changes nothing)
    crate::output::remove_stale_temps(out);
    // A rerun summary/maps would be stale until rewritten at the end.
    let _ = std::fs::remove_file(out.join("summary.json"));

    let todo = range.start + done..range.end;
    let total = range.end - range.start;
    let progress = Progress::new(total, done, opts.quiet);
    crate::interrupt::watch(out, total, done);
    let mut files = Appender::open(out, done)?;
    let rows = Rows::new(plan, backend)?;
    let chunk = opts.chunk.max(1);
    let (chunk_steps, split) = run_chunks(&rows, todo.clone(), chunk, &progress, &mut files)?;
    drop(files);
    progress.finish();
    let steps_run = repair_steps.saturating_add(chunk_steps);
    let wall = start.elapsed().as_secs_f64();
    let timing = Timing {
        wall_s: wall,
        cases_run: todo.end - todo.start,
        case_steps_run: steps_run,
        case_steps_per_s: Timing::rate(steps_run, wall),
        chunk,
        integrate_s: split.integrate_s,
        columns_s: split.columns_s,
        io_s: split.io_s,
        ..Timing::from_sizing(backend.sizing())
    };
    let s = finish(
        plan,
        &state,
        validated.range_case_steps,
        out,
        &opts.sweep_file,
        &ctx.info,
        timing,
    );
    crate::interrupt::done();
    s.map(|s| (s, lock))
}

/// What every step of [`run_locked`] reads: the sweep, its backend and the run's options.
struct RunCtx<'a> {
    plan: &'a Plan,
    backend: &'a dyn Backend,
    opts: &'a RunOptions,
    info: BackendInfo,
    /// The sweep's `cases.csv` header line.
    header: String,
}

/// Locks `out` and says whether it is fresh (missing or empty). A folder no rotorsweep has
/// locked is refused before touching it (not even a lock file is left in it); one with a lock
/// file is judged under its lock, so that a second writer hears that the folder is in use. A
/// folder that is not empty is refused unless `resume` and it holds a sweep's `state.json`.
pub(crate) fn lock_folder(
    out: &Path,
    resume: bool,
) -> Result<(crate::output::DirLock, bool), Error> {
    let state_path = out.join("state.json");
    let not_sweep = || {
        Error::Input(format!(
            "{}: not a rotorsweep sweep folder (no state.json); cannot resume",
            out.display()
        ))
    };
    if !out.join(crate::output::LOCK_FILE).exists() && !dir_is_empty(out)? {
        if !resume {
            return Err(not_empty(out));
        }
        if !state_path.exists() {
            return Err(not_sweep());
        }
    }
    let lock = crate::output::DirLock::acquire(out)?;
    let fresh = dir_is_empty(out)?;
    if !fresh && !state_path.exists() {
        return Err(if resume { not_sweep() } else { not_empty(out) });
    }
    if !fresh && !resume {
        return Err(not_empty(out));
    }
    // the files a run writes in place (truncates, appends to): a link would have it change
    // the file the link points to (the lock file is opened without following one)
    for name in ["cases.csv", SUMS_FILE] {
        crate::output::refuse_link(&out.join(name))?;
    }
    Ok((lock, fresh))
}

fn not_empty(out: &Path) -> Error {
    Error::Input(format!(
        "{}: output folder exists and is not empty; pass --resume to finish that run, or choose another --out (or delete it)",
        out.display()
    ))
}

/// Creates `path` holding the header line `header`.
fn write_header(path: &Path, header: &str) -> Result<(), Error> {
    let mut f = crate::output::create_no_follow(path)?;
    writeln!(f, "{header}").map_err(io(path))
}

impl RunCtx<'_> {
    /// A fresh folder: `state.json` first (from here on the folder can be resumed), then
    /// `sweep.toml`, the header of `cases.csv` and an empty `cases.sum`.
    fn start_fresh(&self, state: &State) -> Result<(), Error> {
        let out = &self.opts.out;
        write_state(out, state)?;
        write_atomic(out.join("sweep.toml"), self.opts.sweep_text.as_bytes())?;
        write_header(&out.join("cases.csv"), &self.header)?;
        let sums_path = out.join(SUMS_FILE);
        crate::output::create_no_follow(&sums_path)?;
        Ok(())
    }

    /// `--resume`: checks the folder against this run, read-only first (a refused resume
    /// leaves the folder as it was), then records this run's path and cuts `cases.csv` and
    /// `cases.sum` back to their checked rows, or (`--repair`) recomputes the damaged ones.
    /// Returns the rows done and the case-steps a repair ran.
    fn resume(&self, state: &mut State) -> Result<(u64, u64), Error> {
        let out = &self.opts.out;
        let old = read_state(out)?;
        check_same_run(out, &old, state)?;
        let cases_path = out.join("cases.csv");
        if !cases_path.exists() {
            write_header(&cases_path, &self.header)?;
        }
        let chk = check_rows(out, &self.header, state.first_case)?;
        let len = state.end_case - state.first_case;
        if chk.rows > len {
            return Err(Error::Input(format!(
                "{}: holds {} rows, more than the {len} cases of this run",
                cases_path.display(),
                chk.rows
            )));
        }
        let paths = self.resumed_paths(&old, &chk, state.first_case)?;
        if !chk.damaged.is_empty() && !self.opts.repair {
            return Err(damaged_error(
                out,
                &chk,
                state.first_case,
                "nothing was changed: run again with --resume --repair to recompute exactly these rows",
            ));
        }
        // From here on the folder changes.
        state.paths = paths;
        if state.paths != old.paths {
            write_state(out, state)?;
        }
        write_atomic(out.join("sweep.toml"), self.opts.sweep_text.as_bytes())?;
        let steps = if chk.damaged.is_empty() {
            cut_to_checked(out, &chk, &self.header)?;
            0
        } else {
            let rows = Rows::new(self.plan, self.backend)?;
            repair(
                out,
                &self.header,
                state.first_case,
                &chk,
                &rows,
                self.opts.chunk,
                self.opts.quiet,
            )?
        };
        Ok((chk.rows, steps))
    }

    /// The paths of the rows a resume keeps, then this run's: an error when they differ,
    /// unless `--allow-mixed` (and never for `--repair`, which recomputes rows only on the
    /// path that wrote them).
    fn resumed_paths(
        &self,
        old: &State,
        chk: &RowCheck,
        first_case: u64,
    ) -> Result<Vec<RunPath>, Error> {
        let out = &self.opts.out;
        let done_end = first_case + chk.rows;
        let cur = RunPath::of(&self.info, done_end);
        let mut paths: Vec<RunPath> = old
            .paths
            .iter()
            .filter(|p| p.from_case < done_end)
            .cloned()
            .collect();
        if paths.is_empty() && chk.rows > 0 {
            // an older rotorsweep's folder: which path wrote its rows is not recorded
            paths.push(RunPath {
                from_case: first_case,
                backend: "unknown".into(),
                precision: "unknown".into(),
                device_type: "unknown".into(),
                adapter: "unknown".into(),
            });
        }
        if let Some(p) = paths.iter().find(|p| !p.same_path(&cur)) {
            let why = format!(
                "{}: its rows from case {} ran on {}, this run is {}: results would mix paths",
                out.display(),
                p.from_case,
                p.describe(),
                cur.describe()
            );
            if self.opts.repair && !chk.damaged.is_empty() {
                return Err(Error::Input(format!(
                    "{why}; --repair recomputes rows only on the path that wrote them: give its --backend, --precision and --adapter"
                )));
            }
            if !self.opts.allow_mixed {
                return Err(Error::Input(format!(
                    "{why}; resume with the same --backend, --precision and --adapter, or pass --allow-mixed to accept it (recorded per row range in summary.json)"
                )));
            }
        }
        if paths.last().is_none_or(|l| !l.same_path(&cur)) {
            paths.push(cur);
        }
        Ok(paths)
    }
}

/// A resume's folder must hold the same sweep (fingerprint, case count) and the same shard.
fn check_same_run(out: &Path, old: &State, state: &State) -> Result<(), Error> {
    if old.fingerprint != state.fingerprint || old.n_cases != state.n_cases {
        return Err(Error::Input(format!(
            "{}: fingerprint mismatch: the folder holds sweep {} ({} cases), the sweep file now gives {} ({} cases); the sweep file changed, so the run cannot be resumed: use another --out",
            out.display(),
            old.fingerprint,
            old.n_cases,
            state.fingerprint,
            state.n_cases
        )));
    }
    if !old.same_range(state) {
        return Err(Error::Input(format!(
            "{}: the folder holds shard {} (cases {}..{}), this run is {} (cases {}..{}); cannot resume",
            out.display(),
            old.shard.as_deref().unwrap_or("all"),
            old.first_case,
            old.end_case,
            state.shard.as_deref().unwrap_or("all"),
            state.first_case,
            state.end_case
        )));
    }
    Ok(())
}

/// Cuts `cases.csv` and `cases.sum` back to the rows `chk` found whole (a killed run's
/// partial line and rows without their checksum go; a header cut short is written again).
pub(crate) fn cut_to_checked(out: &Path, chk: &RowCheck, header: &str) -> Result<(), Error> {
    let cases_path = out.join("cases.csv");
    let f = crate::output::open_no_follow(&cases_path, std::fs::OpenOptions::new().write(true))?;
    f.set_len(chk.csv_len).map_err(io(&cases_path))?;
    if chk.csv_len == 0 {
        // killed before the header was complete
        let mut f = &f;
        writeln!(f, "{header}").map_err(io(&cases_path))?;
    }
    let sums_path = out.join(SUMS_FILE);
    if chk.sums_missing {
        crate::output::create_no_follow(&sums_path)?;
    } else {
        let f = crate::output::open_no_follow(&sums_path, std::fs::OpenOptions::new().write(true))?;
        f.set_len(chk.sum_len).map_err(io(&sums_path))?;
    }
    Ok(())
}

/// The pipelined chunk loop over cases `todo`: the backend integrates chunk k+1 on its own
/// thread while this one computes chunk k's linear columns and appends its rows and checksums
/// (in case order). Returns the case-steps run and where the time went.
fn run_chunks(
    rows: &Rows,
    todo: Range<u64>,
    chunk: u64,
    progress: &Progress,
    files: &mut Appender,
) -> Result<(u64, Split), Error> {
    let mut split = Split::default();
    let mut steps_run = 0u64;
    let mut pending: Option<Integrated> = None;
    let mut i = todo.start;
    loop {
        let next = if i < todo.end {
            let j = i.saturating_add(chunk).min(todo.end);
            let ids: Vec<u64> = (i..j).collect();
            let (params, cases, st) = rows.resolve(&ids)?;
            steps_run = steps_run.saturating_add(st);
            Some((j, ids, params, cases))
        } else {
            None
        };
        if next.is_none() && pending.is_none() {
            break;
        }
        let (ran, written) = std::thread::scope(|s| {
            let worker = next.as_ref().map(|(_, _, _, cases)| {
                s.spawn(|| {
                    let t = std::time::Instant::now();
                    let r = rows.integrate(cases, &|n| progress.computing(n));
                    (r, t.elapsed().as_secs_f64())
                })
            });
            let written = pending.take().map(|done| -> Result<(), Error> {
                let lines = rows.lines(&done, &mut split);
                let t = std::time::Instant::now();
                files.append(&done.ids, &lines)?;
                split.io_s += t.elapsed().as_secs_f64();
                Ok(())
            });
            let ran = worker.map(|w| w.join().expect("backend thread"));
            (ran, written)
        });
        if let Some(w) = written {
            w?;
            progress.on_disk(files.on_disk);
        }
        if let (Some((r, dt)), Some((j, ids, params, cases))) = (ran, next) {
            split.integrate_s += dt;
            pending = Some(Integrated {
                ids,
                params,
                cases,
                metrics: r?,
            });
            i = j;
        }
    }
    Ok((steps_run, split))
}

/// Where a run's host time went (see [`Timing`]).
#[derive(Debug, Default)]
struct Split {
    integrate_s: f64,
    columns_s: f64,
    io_s: f64,
}

/// A chunk the backend has integrated, waiting for its columns and rows.
struct Integrated {
    /// Its cases' ids.
    ids: Vec<u64>,
    params: Vec<CaseParams>,
    cases: Vec<Case>,
    metrics: Vec<Metrics>,
}

/// `cases.csv` and `cases.sum` of a run, open for appending, and the rows on disk.
struct Appender {
    file: std::io::BufWriter<std::fs::File>,
    cases_path: PathBuf,
    sums: std::io::BufWriter<std::fs::File>,
    sums_path: PathBuf,
    on_disk: u64,
}

impl Appender {
    /// Opens the files of `out`, which hold `on_disk` rows.
    fn open(out: &Path, on_disk: u64) -> Result<Self, Error> {
        let open_append = |p: &Path| {
            crate::output::open_no_follow(p, std::fs::OpenOptions::new().append(true))
                .map(std::io::BufWriter::new)
        };
        let cases_path = out.join("cases.csv");
        let sums_path = out.join(SUMS_FILE);
        Ok(Appender {
            file: open_append(&cases_path)?,
            sums: open_append(&sums_path)?,
            cases_path,
            sums_path,
            on_disk,
        })
    }

    /// Appends `lines` (the rows of cases `ids`) to `cases.csv`, flushes, then their checksums
    /// to `cases.sum`: a row counts as done once its checksum is on disk, and at once (not
    /// after the next chunk's integration) an interrupt reports it as on disk.
    fn append(&mut self, ids: &[u64], lines: &[String]) -> Result<(), Error> {
        let mut text = String::with_capacity(lines.len() * 400);
        let mut sum_text = String::with_capacity(lines.len() * 24);
        for (k, l) in lines.iter().enumerate() {
            text.push_str(l);
            text.push('\n');
            sum_text.push_str(&sum_line(ids[k], l));
        }
        let (cases_path, sums_path) = (&self.cases_path, &self.sums_path);
        self.file
            .write_all(text.as_bytes())
            .map_err(io(cases_path))?;
        self.file.flush().map_err(io(cases_path))?;
        self.sums
            .write_all(sum_text.as_bytes())
            .map_err(io(sums_path))?;
        self.sums.flush().map_err(io(sums_path))?;
        self.on_disk += ids.len() as u64;
        crate::interrupt::rows_on_disk(self.on_disk);
        Ok(())
    }
}

/// The progress bar: rows on disk as its position, cases integrated but not yet written as
/// its message.
struct Progress {
    pb: indicatif::ProgressBar,
    computed: std::sync::atomic::AtomicU64,
}

impl Progress {
    fn new(len: u64, done: u64, quiet: bool) -> Self {
        Progress {
            pb: progress_bar(len, done, quiet),
            computed: std::sync::atomic::AtomicU64::new(0),
        }
    }

    /// `n` more cases integrated (called from the backend's threads).
    fn computing(&self, n: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        let c = self.computed.fetch_add(n as u64, Relaxed) + n as u64;
        self.pb.set_message(format!("(+{c} computing)"));
    }

    /// Rows up to `on_disk` written.
    fn on_disk(&self, on_disk: u64) {
        use std::sync::atomic::Ordering::Relaxed;
        self.computed
            .fetch_sub(on_disk.min(self.computed.load(Relaxed)), Relaxed);
        self.pb.set_message("");
        self.pb.set_position(on_disk);
    }

    fn finish(&self) {
        self.pb.finish_and_clear();
    }
}

fn progress_bar(len: u64, done: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} cases on disk {msg}  {per_sec}  elapsed {elapsed}  ETA {eta}",
        )
        .expect("valid template"),
    );
    pb.set_position(done);
    pb.reset_eta();
    pb
}

/// Reads the finished `cases.csv` of `out` once: counts per outcome and the maps (when the
/// folder holds the whole sweep), then writes the maps and `summary.json`.
pub fn finish(
    plan: &Plan,
    state: &State,
    case_steps: u64,
    out: &Path,
    sweep_file: &str,
    info: &BackendInfo,
    timing: Timing,
) -> Result<Summary, Error> {
    let cases_path = out.join("cases.csv");
    let mut rd = CasesReader::open(&cases_path)?;
    let whole = state.first_case == 0 && state.end_case == plan.n_cases;
    let mut maps: Vec<MapAcc> = if whole {
        let header = rd.header()?;
        plan.maps
            .iter()
            .map(|&(a1, a2)| MapAcc::new(plan, a1, a2, header))
            .collect::<Result<_, _>>()?
    } else {
        Vec::new()
    };
    let mut counts = Counts::default();
    map::reduce(plan, &mut rd, state.first_case, &mut maps, |_, o| {
        counts.add(o)
    })?;
    let rows = rd.rows();
    if rows != state.end_case - state.first_case || rd.partial_tail() {
        return Err(Error::Input(format!(
            "{}: {rows} complete rows, expected {}",
            cases_path.display(),
            state.end_case - state.first_case
        )));
    }
    if whole && plan.uncertain.is_some() {
        // the designs.csv hook (issue 12): one row per design point, from the whole cases.csv
        let mut rd = CasesReader::open(&cases_path)?;
        let text = super::designs::designs_csv(plan, &mut rd)?;
        write_atomic(out.join("designs.csv"), text.as_bytes())?;
    }
    let mut map_files = Vec::new();
    for m in &maps {
        let name = m.file_name();
        write_atomic(out.join(&name), m.csv().as_bytes())?;
        map_files.push(name);
    }
    let summary = Summary {
        name: plan.name.clone(),
        sweep_file: sweep_file.to_string(),
        scenario: plan.scenario.name().to_string(),
        combine: plan.combine.name().to_string(),
        fingerprint: state.fingerprint.clone(),
        n_cases: plan.n_cases,
        shard: state.shard.clone(),
        first_case: state.first_case,
        end_case: state.end_case,
        case_steps,
        counts,
        maps: map_files,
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
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises") + "\n";
    write_atomic(out.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

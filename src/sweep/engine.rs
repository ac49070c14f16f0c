//! Running a plan: validation of every case before anything is written, chunked execution
//! through a [`Backend`], rows appended per completed chunk, resume and shards.
//!
//! Output folder contract (also what `merge` reads):
//! - `sweep.toml`: the sweep file as given; `state.json`: fingerprint, case count and this
//!   run's shard and case range, written before the first case runs;
//! - `cases.csv`: header, then one row per case in case order, appended and flushed per
//!   completed chunk, so a killed run leaves whole chunks (and at most one partial line,
//!   which `--resume` truncates);
//! - `summary.json` and `map_<p1>__<p2>.csv` (full runs only, not shards), written last: their
//!   presence marks a finished run; with `[uncertain]` also `designs.csv`
//!   ([`super::designs`]), rebuilt from `cases.csv` by the run or by `merge`.
//!
//! Results never depend on thread count, chunk size or shards: each case is a pure function of
//! its index, and rows are written in case order.

use super::cases::CasesReader;
use super::columns::{self, case_fields, join};
use super::map::{self, MapAcc};
use super::plan::Plan;
use crate::analysis::linear::{IsoZones, LinearResult, analyse};
use crate::backend::{Backend, BackendInfo};
use crate::case::{Case, CaseParams};
use crate::error::Error;
use crate::metrics::{Metrics, Outcome};
use crate::output::write_atomic;
use std::io::{Seek, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Default cases per chunk.
pub const DEFAULT_CHUNK: usize = 256;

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
                let whole = super::params::spec(ax.param)
                    .is_some_and(|s| s.kind == super::params::Kind::Whole);
                let v = match plan.axis_value(i, a) {
                    super::params::Value::Num(x) if whole => format!("{x}"),
                    super::params::Value::Num(x) => crate::util::fmt_f64(x),
                    super::params::Value::Material(m) => format!("\"{}\"", m.name()),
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
        let uncertain = plan
            .uncertain
            .as_ref()
            .and_then(|u| u.params.iter().find(|up| up.param == name));
        let place = if let Some(up) = uncertain {
            let (d, s) = plan.design_sample(i);
            format!(
                "line {}: [uncertain] {name} (design {d}, sample {s}; truncate or narrow the distribution)",
                up.line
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
    for c in &plan.constraints {
        h.write(format!("constraint {}\n", c.describe()).as_bytes());
    }
    let (mut all, mut inside) = (0u64, 0u64);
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
        }
    }
    Ok(Validated {
        fingerprint: h.hex(),
        case_steps: all,
        range_case_steps: inside,
        range,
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
    fn add(&mut self, o: Outcome) {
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
    /// rotorsweep version.
    pub rotorsweep_version: String,
    /// Git revision of the build.
    pub git_revision: String,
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
    /// Cases per chunk.
    pub chunk: usize,
    /// No progress bar.
    pub quiet: bool,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

fn dir_is_empty(dir: &Path) -> Result<bool, Error> {
    match std::fs::read_dir(dir) {
        Ok(mut it) => Ok(it.next().is_none()),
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

/// Checks `cases.csv` of a killed run: truncates a partial last line (or rewrites a partial
/// header) and returns the number of complete rows.
fn recover_rows(path: &Path, header: &str, first_case: u64) -> Result<u64, Error> {
    let mut rd = CasesReader::open(path)?;
    let header_ok = match rd.header() {
        Ok(h) if h.line() != header => {
            return Err(Error::Input(format!(
                "{}: its header differs from this sweep's columns (written by another rotorsweep version?); cannot resume",
                path.display()
            )));
        }
        Ok(_) => true,
        // Killed before the header was complete.
        Err(_) => false,
    };
    if header_ok {
        rd.for_each_case(first_case, |_, _, _| Ok(()))
            .map_err(|e| Error::Input(format!("{e}; cannot resume")))?;
    }
    let (rows, good_end) = (rd.rows(), rd.complete_bytes());
    drop(rd);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io(path))?;
    file.set_len(good_end).map_err(io(path))?;
    if !header_ok {
        let mut f = &file;
        f.seek(std::io::SeekFrom::Start(0)).map_err(io(path))?;
        writeln!(f, "{header}").map_err(io(path))?;
    }
    Ok(rows)
}

/// Runs the plan's cases in `validated.range` into `opts.out`, then writes the summary and
/// (full runs) the maps.
pub fn run(
    plan: &Plan,
    validated: &Validated,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<Summary, Error> {
    let start = std::time::Instant::now();
    let header = columns::header_for(plan).join(",");
    let range = validated.range.clone();
    let state = State {
        fingerprint: validated.fingerprint.clone(),
        n_cases: plan.n_cases,
        shard: opts.shard.map(|s| s.label()),
        first_case: range.start,
        end_case: range.end,
    };
    let out = &opts.out;
    let cases_path = out.join("cases.csv");
    let state_path = out.join("state.json");
    let fresh = dir_is_empty(out)?;
    let done = if fresh {
        std::fs::create_dir_all(out).map_err(io(out))?;
        // state.json first: from here on the folder can be resumed.
        let json = serde_json::to_string_pretty(&state).expect("state serialises") + "\n";
        write_atomic(&state_path, json.as_bytes())?;
        write_atomic(out.join("sweep.toml"), opts.sweep_text.as_bytes())?;
        let mut f = std::fs::File::create(&cases_path).map_err(io(&cases_path))?;
        writeln!(f, "{header}").map_err(io(&cases_path))?;
        0
    } else if !opts.resume {
        return Err(Error::Input(format!(
            "{}: output folder exists and is not empty; pass --resume to finish that run, or choose another --out (or delete it)",
            out.display()
        )));
    } else {
        if !state_path.exists() {
            return Err(Error::Input(format!(
                "{}: not a rotorsweep sweep folder (no state.json); cannot resume",
                out.display()
            )));
        }
        let old = read_state(out)?;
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
        if old != state {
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
        if !cases_path.exists() {
            let mut f = std::fs::File::create(&cases_path).map_err(io(&cases_path))?;
            writeln!(f, "{header}").map_err(io(&cases_path))?;
        }
        write_atomic(out.join("sweep.toml"), opts.sweep_text.as_bytes())?;
        recover_rows(&cases_path, &header, range.start)?
    };
    if done > range.end - range.start {
        return Err(Error::Input(format!(
            "{}: holds {done} rows, more than the {} cases of this run",
            cases_path.display(),
            range.end - range.start
        )));
    }
    // A rerun summary/maps would be stale until rewritten at the end.
    let _ = std::fs::remove_file(out.join("summary.json"));

    let todo = range.start + done..range.end;
    let pb = progress_bar(range.end - range.start, done, opts.quiet);
    let mut file = std::io::BufWriter::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&cases_path)
            .map_err(io(&cases_path))?,
    );
    let chunk = opts.chunk.max(1) as u64;
    // the linear columns run on the CPU with the backend's thread count (all cores for a GPU)
    let linear_pool = rayon::ThreadPoolBuilder::new()
        .num_threads(backend.info().threads)
        .build()
        .map_err(|e| Error::Input(format!("thread pool: {e}")))?;
    let mut steps_run = 0u64;
    let mut split = Split::default();
    // Pipelined chunk loop: the backend integrates chunk k+1 on its own thread while this one
    // computes chunk k's linear columns and writes its rows (in case order, as before).
    let mut pending: Option<Integrated> = None;
    let mut i = todo.start;
    loop {
        let next = if i < todo.end {
            let j = (i + chunk).min(todo.end);
            let mut params = Vec::with_capacity((j - i) as usize);
            let mut cases = Vec::with_capacity((j - i) as usize);
            for k in i..j {
                let (p, c) = resolve_case(plan, k)?;
                steps_run += c.n_steps as u64;
                params.push(p);
                cases.push(c);
            }
            Some((i, j, params, cases))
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
                    let r = backend.run(cases, &|n| pb.inc(n as u64));
                    (r, t.elapsed().as_secs_f64())
                })
            });
            let written = pending.take().map(|done| {
                write_chunk(
                    plan,
                    &linear_pool,
                    &done,
                    &mut file,
                    &cases_path,
                    &mut split,
                )
            });
            let ran = worker.map(|w| w.join().expect("backend thread"));
            (ran, written)
        });
        if let Some(w) = written {
            w?;
        }
        if let (Some((r, dt)), Some((first, j, params, cases))) = (ran, next) {
            split.integrate_s += dt;
            let metrics = r?;
            if metrics.len() != cases.len() {
                return Err(Error::Gpu(format!(
                    "backend returned {} results for {} cases",
                    metrics.len(),
                    cases.len()
                )));
            }
            pending = Some(Integrated {
                first,
                params,
                cases,
                metrics,
            });
            i = j;
        }
    }
    drop(file);
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let timing = Timing {
        wall_s: wall,
        cases_run: todo.end - todo.start,
        case_steps_run: steps_run,
        case_steps_per_s: if wall > 0.0 {
            steps_run as f64 / wall
        } else {
            0.0
        },
        chunk,
        integrate_s: split.integrate_s,
        columns_s: split.columns_s,
        io_s: split.io_s,
    };
    finish(
        plan,
        &state,
        validated.range_case_steps,
        out,
        &opts.sweep_file,
        &backend.info(),
        timing,
    )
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
    /// Index of its first case.
    first: u64,
    params: Vec<CaseParams>,
    cases: Vec<Case>,
    metrics: Vec<Metrics>,
}

/// Computes one integrated chunk's linear columns on `linear_pool` and appends its rows.
fn write_chunk(
    plan: &Plan,
    linear_pool: &rayon::ThreadPool,
    done: &Integrated,
    file: &mut std::io::BufWriter<std::fs::File>,
    cases_path: &Path,
    split: &mut Split,
) -> Result<(), Error> {
    let (first, params, cases, metrics) = (done.first, &done.params, &done.cases, &done.metrics);
    let t = std::time::Instant::now();
    let linear: Vec<Option<LinearResult>> = if plan.linear {
        use rayon::prelude::*;
        linear_pool.install(|| {
            cases
                .par_iter()
                .map(|c| Some(analyse(c, &IsoZones::default())))
                .collect()
        })
    } else {
        vec![None; cases.len()]
    };
    split.columns_s += t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let mut text = String::with_capacity(cases.len() * 400);
    for (n, m) in metrics.iter().enumerate() {
        let id = first + n as u64;
        let mut f = columns::row(id, &params[n], &cases[n], m, linear[n].as_ref());
        let extra = columns::plan_fields(plan, id, &f);
        f.extend(extra);
        text.push_str(&join(&f));
        text.push('\n');
    }
    file.write_all(text.as_bytes()).map_err(io(cases_path))?;
    file.flush().map_err(io(cases_path))?;
    split.io_s += t.elapsed().as_secs_f64();
    Ok(())
}

fn progress_bar(len: u64, done: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} cases  {per_sec}  elapsed {elapsed}  ETA {eta}",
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
        rotorsweep_version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: env!("ROTORSWEEP_GIT_REV").to_string(),
        timing,
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises") + "\n";
    write_atomic(out.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

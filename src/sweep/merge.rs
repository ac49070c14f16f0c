//! `merge`: joins the output folders of the shards of one sweep into the folder an unsharded
//! run writes: `cases.csv` and the maps byte for byte, `summary.json` equal except its
//! `timing` (summed over the shards).
//!
//! Shard contract: every input folder holds a finished run (`summary.json` present) of the same
//! sweep (same fingerprint and case count), and their case ranges tile [0, n_cases) exactly.

use super::cases::{CasesReader, Header, read_summary};
use super::engine::{self, State, Summary, Timing, read_state};
use super::file;
use crate::backend::BackendInfo;
use crate::error::Error;
use crate::output::AtomicFile;
use std::io::Write;
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Merges `dirs` into `out`; returns the merged summary.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, Error> {
    if dirs.is_empty() {
        return Err(Error::Input("merge: give at least one shard folder".into()));
    }
    let mut shards: Vec<(State, Summary, &PathBuf)> = Vec::new();
    for d in dirs {
        let state = read_state(d)?;
        let summary = read_summary(d)?;
        shards.push((state, summary, d));
    }
    shards.sort_by_key(|(s, _, _)| s.first_case);
    let (s0, sum0, d0) = &shards[0];
    for (s, _, d) in &shards[1..] {
        if s.fingerprint != s0.fingerprint || s.n_cases != s0.n_cases {
            return Err(Error::Input(format!(
                "{} and {} hold different sweeps (fingerprints {} and {}); merge shards of one sweep",
                d0.display(),
                d.display(),
                s0.fingerprint,
                s.fingerprint
            )));
        }
    }
    let mut next = 0;
    for (s, _, d) in &shards {
        if s.first_case != next {
            return Err(Error::Input(format!(
                "{}: covers cases {}..{}, expected the next shard to start at case {next}: a shard is missing or given twice",
                d.display(),
                s.first_case,
                s.end_case
            )));
        }
        next = s.end_case;
    }
    if next != s0.n_cases {
        return Err(Error::Input(format!(
            "the shards cover cases 0..{next} of {}: a shard is missing",
            s0.n_cases
        )));
    }
    let empty = match std::fs::read_dir(out) {
        Ok(mut it) => it.next().is_none(),
        Err(_) => true,
    };
    if !empty {
        return Err(Error::Input(format!(
            "{}: --out exists and is not empty; choose another",
            out.display()
        )));
    }
    let sweep_text =
        std::fs::read_to_string(d0.join("sweep.toml")).map_err(io(&d0.join("sweep.toml")))?;
    let plan = file::parse(&d0.join("sweep.toml"), &sweep_text)?;
    let validated = engine::validate(&plan, 0..plan.n_cases)?;
    if validated.fingerprint != s0.fingerprint {
        return Err(Error::Input(format!(
            "{}: its sweep.toml gives fingerprint {}, its cases {}: built by another rotorsweep version?",
            d0.display(),
            validated.fingerprint,
            s0.fingerprint
        )));
    }
    let infos: Vec<BackendInfo> = shards
        .iter()
        .map(|(_, s, _)| BackendInfo {
            backend: s.backend.clone(),
            precision: s.precision.clone(),
            adapter: s.adapter.clone(),
            device_type: s.device_type.clone(),
            threads: s.threads,
        })
        .collect();
    if infos.iter().any(|i| i != &infos[0]) {
        eprintln!(
            "notice: the shards ran on different backends or thread counts; summary.json records the first shard's"
        );
    }

    std::fs::create_dir_all(out).map_err(io(out))?;
    let cases_path = out.join("cases.csv");
    let mut w = AtomicFile::create(&cases_path)?;
    let mut header: Option<Header> = None;
    for (s, _, d) in &shards {
        let mut rd = CasesReader::open(&d.join("cases.csv"))?;
        let h = rd.header()?.clone();
        match &header {
            None => {
                writeln!(w.writer(), "{}", h.line()).map_err(io(&cases_path))?;
                header = Some(h);
            }
            Some(first) if first.names() != h.names() => {
                return Err(Error::Input(format!(
                    "{}: header differs from the first shard's",
                    rd.path().display()
                )));
            }
            Some(_) => {}
        }
        let writer = w.writer();
        rd.for_each_case(s.first_case, |_, _, row| {
            writeln!(writer, "{}", row.line).map_err(io(&cases_path))
        })?;
    }
    w.commit()?;
    crate::output::write_atomic(out.join("sweep.toml"), sweep_text.as_bytes())?;
    let state = State {
        fingerprint: s0.fingerprint.clone(),
        n_cases: s0.n_cases,
        shard: None,
        first_case: 0,
        end_case: s0.n_cases,
    };
    let json = serde_json::to_string_pretty(&state).expect("state serialises") + "\n";
    crate::output::write_atomic(out.join("state.json"), json.as_bytes())?;
    let mut timing = Timing::default();
    for (_, s, _) in &shards {
        timing.wall_s += s.timing.wall_s;
        timing.cases_run += s.timing.cases_run;
        timing.case_steps_run += s.timing.case_steps_run;
    }
    timing.case_steps_per_s = if timing.wall_s > 0.0 {
        timing.case_steps_run as f64 / timing.wall_s
    } else {
        0.0
    };
    engine::finish(
        &plan,
        &state,
        validated.case_steps,
        out,
        &sum0.sweep_file,
        &infos[0],
        timing,
    )
}

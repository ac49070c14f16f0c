//! `state.json`: what a resumed run and `merge` must agree on, written before the first case
//! runs ([`State`]), and the path that ran each row range ([`RunPath`]).

use super::names::STATE_FILE;
use model::backend::BackendInfo;
use model::error::Error;
use model::output::write_atomic;
use std::path::Path;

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
    pub(crate) fn same_range(&self, o: &State) -> bool {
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

/// Reads `state.json` of `dir`.
pub fn read_state(dir: &Path) -> Result<State, Error> {
    let p = dir.join(STATE_FILE);
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Input(format!(
            "{}: not a rotorsweep sweep folder (cannot read state.json: {e})",
            dir.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| Error::Input(format!("{}: not a rotorsweep state file: {e}", p.display())))
}

/// Writes `state.json` of `dir` (atomically).
pub fn write_state(dir: &Path, state: &State) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(state).expect("state serialises") + "\n";
    write_atomic(dir.join(STATE_FILE), json.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `state.json` written is read back equal; an older folder's (no `paths`) reads with
    /// none; a folder without one is not a sweep folder.
    #[test]
    fn write_then_read_and_older_folders() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        let e = read_state(d).expect_err("no state.json");
        assert!(
            e.to_string().contains("not a rotorsweep sweep folder"),
            "{e}"
        );
        let st = State {
            fingerprint: "12".into(),
            n_cases: 4,
            shard: Some("0/2".into()),
            first_case: 0,
            end_case: 2,
            paths: Vec::new(),
        };
        write_state(d, &st).expect("write");
        assert_eq!(read_state(d).expect("read"), st);
        let old = r#"{"fingerprint":"12","n_cases":4,"shard":null,"first_case":0,"end_case":4}"#;
        std::fs::write(d.join(STATE_FILE), old).expect("write");
        let got = read_state(d).expect("an older state.json");
        assert!(got.paths.is_empty() && got.shard.is_none());
    }
}

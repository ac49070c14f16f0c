//! Starting a run's folder: a fresh one, or `--resume` of a killed run (checked read-only
//! first, then cut back to its checked rows or, with `--repair`, its damaged rows recomputed).

use super::super::folder::{
    CASES_FILE, CasesWriter, RowCheck, RunPath, State, check_rows, cut_to_checked, damaged_error,
    read_state, write_header, write_state, write_sweep_file,
};
use super::super::plan::Plan;
use super::compute::Rows;
use super::options::RunOptions;
use model::backend::{Backend, BackendInfo};
use model::error::Error;
use std::path::Path;

/// What every step of `run_locked` reads: the sweep, its backend and the run's options.
pub(super) struct RunCtx<'a> {
    pub(super) plan: &'a Plan,
    pub(super) backend: &'a dyn Backend,
    pub(super) opts: &'a RunOptions,
    pub(super) info: BackendInfo,
    /// The sweep's `cases.csv` header line.
    pub(super) header: String,
}

impl RunCtx<'_> {
    /// A fresh folder: `state.json` first (from here on the folder can be resumed), then
    /// `sweep.toml`, the header of `cases.csv` and an empty `cases.sum`.
    pub(super) fn start_fresh(&self, state: &State) -> Result<(), Error> {
        let out = &self.opts.out;
        write_state(out, state)?;
        write_sweep_file(out, &self.opts.sweep_text)?;
        CasesWriter::create(out, &self.header)
    }

    /// `--resume`: checks the folder against this run, read-only first (a refused resume
    /// leaves the folder as it was), then records this run's path and cuts `cases.csv` and
    /// `cases.sum` back to their checked rows, or (`--repair`) recomputes the damaged ones.
    /// Returns the rows done and the case-steps a repair ran.
    pub(super) fn resume(&self, state: &mut State) -> Result<(u64, u64), Error> {
        let out = &self.opts.out;
        let old = read_state(out)?;
        check_same_run(out, &old, state)?;
        let cases_path = out.join(CASES_FILE);
        if !cases_path.exists() {
            write_header(out, &self.header)?;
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
        write_sweep_file(out, &self.opts.sweep_text)?;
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
    CasesWriter::rewrite(out, header, first_case, c.rows, &fixed)?;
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

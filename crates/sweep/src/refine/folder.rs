//! The output folder of a refined sweep, with the engine's machinery (docs/RELIABILITY.md):
//! the folder lock ([`DirLock`]), `state.json` ([`State`], written before the first case),
//! `cases.sum` (a checksum per row, see [`crate::refine::batch::Batches::open`]). A killed run is
//! finished by `--resume`: the refinement is a pure function of the sweep file, so the rows
//! on disk are the first rows it asks for again; they are replayed (checked, not computed)
//! and the run goes on from the first missing row, ending with a byte-identical folder.
//!
//! `state.json` of a refined sweep: `fingerprint` = FNV-1a 64 of the `cases.csv` header line
//! and the sweep file's bytes (any change of the file refuses the resume), `n_cases` = the
//! most cases the refinement can run (the dense finest grid, or every level's midpoints),
//! `shard` null (`K/N` for shard K of N, a block of lines or slices: a resume must give the
//! same `--shard`), `first_case` 0, `end_case` = `n_cases`, `paths` = the path that ran it (a
//! resume on another backend, precision or adapter is refused).

use crate::folder::{
    Fnv, RunPath, SUMMARY_FILE, State, lock_folder, read_state, write_state, write_sweep_file,
};
use model::backend::BackendInfo;
use model::error::Error;
use model::output::DirLock;
use std::path::Path;

/// The fingerprint of a refined run of `sweep_text` with `header`: FNV-1a 64 of the header
/// line and the sweep file's bytes.
pub fn fingerprint(header: &str, sweep_text: &str) -> String {
    let mut h = Fnv::default();
    h.write(header.as_bytes());
    h.write(b"\n");
    h.write(sweep_text.as_bytes());
    h.hex()
}

/// The state of a refined run of `sweep_text` with `header`, at most `n_cases` cases, on `info`.
pub fn state(header: &str, sweep_text: &str, n_cases: u64, info: &BackendInfo) -> State {
    State {
        fingerprint: fingerprint(header, sweep_text),
        n_cases,
        shard: None,
        first_case: 0,
        end_case: n_cases,
        paths: vec![RunPath::of(info, 0)],
    }
}

/// Prepares `out` for a run in `state`: runs `validate` (before anything is written), locks
/// the folder as the engine does ([`lock_folder`]: a folder that is neither empty nor, with
/// `resume`, a sweep's is refused, judged under the lock when it has one), refuses a resume
/// of another sweep, shard or path, and writes `state.json` then `sweep.toml` for a fresh
/// run. Returns the lock (hold it to the end) and whether the run is resumed.
pub(crate) fn prepare(
    out: &Path,
    sweep_text: &str,
    st: &State,
    resume: bool,
    validate: &dyn Fn() -> Result<(), Error>,
) -> Result<(DirLock, bool), Error> {
    validate()?;
    let (lock, fresh) = lock_folder(out, resume)?;
    if fresh {
        model::output::remove_stale_temps(out);
        write_state(out, st)?;
        write_sweep_file(out, sweep_text)?;
        return Ok((lock, false));
    }
    let old = read_state(out)?;
    if old.fingerprint == st.fingerprint && old.shard != st.shard {
        let name = |s: &Option<String>| {
            s.as_deref()
                .map_or("the whole run".into(), |k| format!("shard {k}"))
        };
        return Err(Error::Input(format!(
            "{}: the folder holds {}, this run is {}; cannot resume: resume with the same --shard (or none)",
            out.display(),
            name(&old.shard),
            name(&st.shard)
        )));
    }
    if old.fingerprint != st.fingerprint || old.n_cases != st.n_cases || old.shard != st.shard {
        return Err(Error::Input(format!(
            "{}: fingerprint mismatch: the folder holds sweep {}, the sweep file now gives {}; the sweep file changed, so the run cannot be resumed: use another --out",
            out.display(),
            old.fingerprint,
            st.fingerprint
        )));
    }
    if let (Some(p), Some(cur)) = (old.paths.first(), st.paths.first())
        && !p.same_path(cur)
    {
        return Err(Error::Input(format!(
            "{}: its rows ran on {}, this run is {}: results would mix paths; resume with the same --backend, --precision and --adapter",
            out.display(),
            p.describe(),
            cur.describe()
        )));
    }
    // accepted: a killed run's temporary files go (a refused resume changes nothing)
    model::output::remove_stale_temps(out);
    write_sweep_file(out, sweep_text)?;
    // stale until rewritten at the end
    let _ = std::fs::remove_file(out.join(SUMMARY_FILE));
    Ok((lock, true))
}

/// The merged folder `out` of a refined sweep's shards: writes the unsharded run's
/// `state.json` (`header`, `sweep_text`, `n_cases`, the path `info`) and `sweep.toml`.
pub(crate) fn write_merged(
    out: &Path,
    header: &str,
    sweep_text: &str,
    n_cases: u64,
    info: &BackendInfo,
) -> Result<(), Error> {
    write_state(out, &state(header, sweep_text, n_cases, info))?;
    write_sweep_file(out, sweep_text)
}

pub use crate::folder::write_summary;

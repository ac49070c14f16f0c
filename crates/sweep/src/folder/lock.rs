//! The folder lock: one process writes a results folder, and only a folder that is empty
//! or (with `--resume`) holds a sweep's `state.json` is written into.

use super::names::{CASES_FILE, STATE_FILE, SUMS_FILE};
use model::error::Error;
use std::path::Path;

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Whether `dir` is missing or holds nothing but its lock file and temporary files of a run
/// killed before it wrote `state.json` (see [`model::output::AtomicFile`]).
pub fn dir_is_empty(dir: &Path) -> Result<bool, Error> {
    match std::fs::read_dir(dir) {
        Ok(it) => {
            for e in it {
                let e = e.map_err(io(dir))?;
                let name = e.file_name().to_string_lossy().into_owned();
                let temp = model::output::temp_pid(&name).is_some();
                if name != model::output::LOCK_FILE && !temp {
                    return Ok(false);
                }
            }
            Ok(true)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(true),
        Err(e) => Err(Error::io(dir, e)),
    }
}

/// Locks `out` and says whether it is fresh (missing or empty). A folder no rotorsweep has
/// locked is refused before touching it (not even a lock file is left in it); one with a lock
/// file is judged under its lock, so that a second writer hears that the folder is in use. A
/// folder that is not empty is refused unless `resume` and it holds a sweep's `state.json`.
pub fn lock_folder(out: &Path, resume: bool) -> Result<(model::output::DirLock, bool), Error> {
    let state_path = out.join(STATE_FILE);
    let not_sweep = || {
        Error::Input(format!(
            "{}: not a rotorsweep sweep folder (no state.json); cannot resume",
            out.display()
        ))
    };
    if !out.join(model::output::LOCK_FILE).exists() && !dir_is_empty(out)? {
        if !resume {
            return Err(not_empty(out));
        }
        if !state_path.exists() {
            return Err(not_sweep());
        }
    }
    let lock = model::output::DirLock::acquire(out)?;
    let fresh = dir_is_empty(out)?;
    if !fresh && !state_path.exists() {
        return Err(if resume { not_sweep() } else { not_empty(out) });
    }
    if !fresh && !resume {
        return Err(not_empty(out));
    }
    // the files a run writes in place (truncates, appends to): a link would have it change
    // the file the link points to (the lock file is opened without following one)
    for name in [CASES_FILE, SUMS_FILE] {
        model::output::refuse_link(&out.join(name))?;
    }
    Ok((lock, fresh))
}

fn not_empty(out: &Path) -> Error {
    Error::Input(format!(
        "{}: output folder exists and is not empty; pass --resume to finish that run, or choose another --out (or delete it)",
        out.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An empty folder is fresh; a folder holding other files is refused (and, without a
    /// lock file, left without one); `--resume` of a folder without `state.json` is refused.
    #[test]
    fn fresh_refused_and_resumed_folders() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path().join("out");
        let (lock, fresh) = lock_folder(&d, false).expect("a missing folder is fresh");
        assert!(fresh);
        drop(lock);
        let other = dir.path().join("other");
        std::fs::create_dir(&other).expect("mkdir");
        std::fs::write(other.join("notes.txt"), "x").expect("write");
        let e = lock_folder(&other, false).expect_err("not empty");
        assert!(e.to_string().contains("not empty"), "{e}");
        assert!(!other.join(model::output::LOCK_FILE).exists());
        let e = lock_folder(&other, true).expect_err("no state.json");
        assert!(e.to_string().contains("no state.json"), "{e}");
        std::fs::write(other.join(STATE_FILE), "{}").expect("write");
        let (_lock, fresh) = lock_folder(&other, true).expect("a sweep folder resumes");
        assert!(!fresh);
    }
}

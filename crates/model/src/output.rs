//! Writing output files so that a failed or refused run leaves nothing half-written.

use crate::error::Error;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// Prefix of every temporary file rotorsweep makes beside a file it writes
/// (`.rotorsweep-tmp-<pid>-<n>`): short and fixed, so that the temporary name of any valid
/// file name stays within the file-name limit (NAME_MAX, 255 bytes), and recognisable, so that a
/// run can remove the ones a dead process left ([`remove_stale_temps`]).
pub const TEMP_PREFIX: &str = ".rotorsweep-tmp-";

static TEMP_COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// A temporary name beside `path` ([`TEMP_PREFIX`], this process's id, a counter).
fn temp_beside(path: &Path) -> PathBuf {
    let n = TEMP_COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    path.with_file_name(format!("{TEMP_PREFIX}{}-{n}", std::process::id()))
}

/// The process id in a temporary file name of rotorsweep: this version's
/// `.rotorsweep-tmp-<pid>-<n>` or an older one's `.NAME.tmp-<pid>` (`.NAME.tmp-<pid>.png`).
pub fn temp_pid(name: &str) -> Option<u32> {
    let digits = |s: &str| s.parse::<u32>().ok();
    if let Some(rest) = name.strip_prefix(TEMP_PREFIX) {
        let (pid, n) = rest.split_once('-')?;
        return digits(n).and(digits(pid));
    }
    let (_, pid) = name.strip_prefix('.')?.rsplit_once(".tmp-")?;
    digits(pid.strip_suffix(".png").unwrap_or(pid))
}

/// Removes the temporary files in `dir` ([`temp_pid`]) whose process no longer runs on this
/// host: a killed run's (SIGKILL, a full disk before this version cleaned up). Called by the
/// writer holding the folder's lock; a live process's temporary file is left alone.
pub fn remove_stale_temps(dir: &Path) {
    let Ok(it) = std::fs::read_dir(dir) else {
        return;
    };
    for e in it.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = temp_pid(&name) else {
            continue;
        };
        // kill(pid, 0): ESRCH says no such process (EPERM: one of another user's, alive)
        let alive = pid == std::process::id()
            || pid == 0
            || i32::try_from(pid).is_ok_and(|p| {
                // SAFETY: signal 0 only checks that the process exists.
                let sent = unsafe { libc::kill(p, 0) } == 0;
                sent || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
            });
        if !alive && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// A file written under a temporary name beside it and renamed into place by
/// [`AtomicFile::commit`]; dropped without commit, or when committing fails, the temporary file
/// is removed. Every error names the file asked for, never the temporary name.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Creates `path`'s temporary sibling (a new file: an existing name, or a symbolic link
    /// placed there, is never opened).
    pub fn create(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref().to_path_buf();
        loop {
            let tmp = temp_beside(&path);
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(file) => {
                    return Ok(AtomicFile {
                        path,
                        tmp,
                        file: Some(std::io::BufWriter::new(file)),
                    });
                }
                // a dead process's file of the same pid and counter: take the next name
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                // named by the file asked for: its folder is what failed, not the temporary name
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut std::io::BufWriter<std::fs::File> {
        self.file.as_mut().expect("AtomicFile used after commit")
    }

    /// Flushes and syncs the temporary file; on failure removes it, naming the file asked for.
    fn finish(&mut self) -> Result<(), Error> {
        let mut f = self.file.take().expect("committed twice");
        let r = f.flush().and_then(|()| f.get_ref().sync_all());
        // what a failed flush left in the buffer is dropped, not written again
        let (file, _) = f.into_parts();
        drop(file);
        r.map_err(|e| {
            let _ = std::fs::remove_file(&self.tmp);
            Error::io(&self.path, e)
        })
    }

    /// Flushes and renames into place.
    pub fn commit(mut self) -> Result<(), Error> {
        self.finish()?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| {
            let _ = std::fs::remove_file(&self.tmp);
            Error::io(&self.path, e)
        })
    }

    /// Flushes and puts the file at its path only if nothing is there yet (a hard link, which
    /// fails when the path exists, so two writers cannot both win); the temporary is removed.
    pub(crate) fn commit_new(mut self) -> Result<(), Error> {
        self.finish()?;
        let linked = std::fs::hard_link(&self.tmp, &self.path);
        let _ = std::fs::remove_file(&self.tmp);
        match linked {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(exists(&self.path)),
            Err(e) => Err(Error::io(&self.path, e)),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(f) = self.file.take() {
            drop(f.into_parts());
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: impl AsRef<Path>, contents: &[u8]) -> Result<(), Error> {
    let mut f = AtomicFile::create(path.as_ref())?;
    f.writer()
        .write_all(contents)
        .map_err(|e| Error::io(path.as_ref(), e))?;
    f.commit()
}

/// Refuses `path` when it is a symbolic link (exit 2, naming it, where it points and whether
/// that exists): rotorsweep neither writes through a link (into another place than the one
/// named) nor replaces one.
pub fn refuse_link(path: &Path) -> Result<(), Error> {
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if !is_link {
        return Ok(());
    }
    let to = std::fs::read_link(path).map_or("?".into(), |t| t.display().to_string());
    Err(Error::Input(if path.exists() {
        format!(
            "{}: is a symbolic link to {to}; refusing to write through it or replace it: give the real path, or remove the link",
            path.display()
        )
    } else {
        format!(
            "{}: is a symbolic link to a missing file ({to}); refusing to follow it: choose another name, or remove the link",
            path.display()
        )
    }))
}

/// Refuses `path` when it is a dangling symbolic link (exit 2, naming it): creating a folder
/// there would say only "File exists". A link to an existing folder is written through.
pub fn refuse_dangling_link(path: &Path) -> Result<(), Error> {
    if path.exists() {
        return Ok(());
    }
    refuse_link(path)
}

/// Opens `path` with `opts` without following a symbolic link (`O_NOFOLLOW`): for the files a
/// run writes in place inside its folder (the lock, `cases.csv`, `cases.sum`). A link there is
/// refused ([`refuse_link`]) instead of changing the file it points to.
pub fn open_no_follow(
    path: &Path,
    opts: &mut std::fs::OpenOptions,
) -> Result<std::fs::File, Error> {
    use std::os::unix::fs::OpenOptionsExt;
    opts.custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| match refuse_link(path) {
            Err(link) if e.raw_os_error() == Some(libc::ELOOP) => link,
            _ => Error::io(path, e),
        })
}

/// [`std::fs::File::create`] without following a symbolic link ([`open_no_follow`]).
pub fn create_no_follow(path: &Path) -> Result<std::fs::File, Error> {
    open_no_follow(
        path,
        std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true),
    )
}

fn exists(path: &Path) -> Error {
    Error::Input(format!(
        "{}: the file exists; pass --overwrite to replace it, or choose another name",
        path.display()
    ))
}

// The file names of a results folder, written once; the folder protocol itself (lock, state,
// summary, the writer and reader of the rows) is `sweep::folder`'s.

/// The rows: a header line, then one line per case.
pub const CASES_FILE: &str = "cases.csv";
/// The per-row checksums beside [`CASES_FILE`].
pub const SUMS_FILE: &str = "cases.sum";
/// What a resumed run and `merge` must agree on.
pub const STATE_FILE: &str = "state.json";
/// Written last: marks a finished run.
pub const SUMMARY_FILE: &str = "summary.json";
/// The sweep file as given.
pub const SWEEP_FILE: &str = "sweep.toml";

/// Where a single-file writer (`simulate --out`, `loop --out`, `plot` pictures) may write
/// `path`: never into a sweep output folder (one holding `state.json`), and over an existing
/// file only with `overwrite`; never over a symbolic link ([`refuse_link`]), dangling or not,
/// with or without `overwrite`. Checked before the work starts; [`AtomicFile::commit_new`]
/// checks again at the end.
pub fn check_target(path: &Path, overwrite: bool) -> Result<(), Error> {
    refuse_link(path)?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if parent.join(STATE_FILE).is_file() {
        return Err(Error::Input(format!(
            "{}: {} is a sweep output folder (it holds state.json); write elsewhere, outside it",
            path.display(),
            parent.display()
        )));
    }
    if path.is_dir() {
        return Err(Error::Input(format!(
            "{}: is a folder; give a file name",
            path.display()
        )));
    }
    if !overwrite && std::fs::symlink_metadata(path).is_ok() {
        return Err(exists(path));
    }
    Ok(())
}

/// Commits `f` to its path: replacing what is there with `overwrite`, else only if nothing is.
pub fn commit(f: AtomicFile, overwrite: bool) -> Result<(), Error> {
    if overwrite {
        f.commit()
    } else {
        f.commit_new()
    }
}

/// Name of the lock file inside every output folder.
pub const LOCK_FILE: &str = ".rotorsweep.lock";

/// An exclusive advisory lock (`flock`) on an output folder, held for the whole run: a
/// second writer is refused (exit 2) naming the holder's pid and host. The operating system
/// releases it when the process ends, however it ends, so a lock left by a dead process never
/// blocks. The lock file stays in the folder (deleting it would let a third process lock a
/// new file while a second still holds the old one).
#[derive(Debug)]
pub struct DirLock {
    _file: std::fs::File,
}

/// This machine's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else `unknown`).
pub(crate) fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

impl DirLock {
    /// Creates `dir` if missing and takes its lock, or says who holds it. `dir` may be a
    /// symbolic link to a folder (the run writes into that folder), not a dangling one.
    pub fn acquire(dir: &Path) -> Result<Self, Error> {
        // a link to a missing folder: creating it said only "File exists"
        refuse_dangling_link(dir)?;
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        // a link here would have the holder line written into the file it points to
        let mut file = open_no_follow(
            &path,
            std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false),
        )?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::Input(format!(
                    "{}: in use by another rotorsweep ({}); wait for it to end, or choose another folder",
                    dir.display(),
                    holder(&path)
                )));
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(&path, e)),
        }
        let me = format!("pid {} on host {}\n", std::process::id(), host_name());
        file.set_len(0).map_err(|e| Error::io(&path, e))?;
        file.seek(std::io::SeekFrom::Start(0))
            .map_err(|e| Error::io(&path, e))?;
        file.write_all(me.as_bytes())
            .map_err(|e| Error::io(&path, e))?;
        file.flush().map_err(|e| Error::io(&path, e))?;
        Ok(DirLock { _file: file })
    }

    /// Takes the lock of an existing folder that this process reads but must not see change
    /// (a shard being merged); a folder without a lock file was never written by a locking
    /// rotorsweep and is taken as idle.
    pub fn acquire_existing(dir: &Path) -> Result<Option<Self>, Error> {
        let path = dir.join(LOCK_FILE);
        let file = match open_no_follow(&path, std::fs::OpenOptions::new().read(true)) {
            Ok(f) => f,
            Err(Error::Io { cause, .. }) if cause.kind() == std::io::ErrorKind::NotFound => {
                return Ok(None);
            }
            Err(e) => return Err(e),
        };
        match file.try_lock_shared() {
            Ok(()) => Ok(Some(DirLock { _file: file })),
            Err(std::fs::TryLockError::WouldBlock) => Err(Error::Input(format!(
                "{}: still being written by another rotorsweep ({}); merge it when that run has finished",
                dir.display(),
                holder(&path)
            ))),
            Err(std::fs::TryLockError::Error(e)) => Err(Error::io(&path, e)),
        }
    }
}

/// The holder line of a lock file; the holder may not have written it yet (a race at start).
fn holder(path: &Path) -> String {
    for _ in 0..20 {
        if let Ok(s) = std::fs::read_to_string(path)
            && s.ends_with('\n')
        {
            return s.trim().to_string();
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    "pid and host not yet recorded".into()
}

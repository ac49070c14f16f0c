//! Writing output files so that a failed or refused run leaves nothing half-written.

use crate::error::Error;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// A file written under a temporary name and renamed into place by [`AtomicFile::commit`];
/// dropped without commit, the temporary file is removed.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Creates `path`'s temporary sibling.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref().to_path_buf();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
        // named by the file asked for: its folder is what failed, not the temporary name
        let file = std::fs::File::create(&tmp).map_err(|e| Error::io(&path, e))?;
        Ok(AtomicFile {
            path,
            tmp,
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut std::io::BufWriter<std::fs::File> {
        self.file.as_mut().expect("AtomicFile used after commit")
    }

    /// Flushes and renames into place.
    pub fn commit(mut self) -> Result<(), Error> {
        let mut f = self.file.take().expect("committed twice");
        f.flush().map_err(|e| Error::io(&self.tmp, e))?;
        f.get_ref()
            .sync_all()
            .map_err(|e| Error::io(&self.tmp, e))?;
        drop(f);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::io(&self.path, e))
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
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

impl AtomicFile {
    /// Flushes and puts the file at its path only if nothing is there yet (a hard link, which
    /// fails when the path exists, so two writers cannot both win); the temporary is removed.
    pub fn commit_new(mut self) -> Result<(), Error> {
        let mut f = self.file.take().expect("committed twice");
        f.flush().map_err(|e| Error::io(&self.tmp, e))?;
        f.get_ref()
            .sync_all()
            .map_err(|e| Error::io(&self.tmp, e))?;
        drop(f);
        let linked = std::fs::hard_link(&self.tmp, &self.path);
        let _ = std::fs::remove_file(&self.tmp);
        match linked {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(exists(&self.path)),
            Err(e) => Err(Error::io(&self.path, e)),
        }
    }
}

fn exists(path: &Path) -> Error {
    Error::Input(format!(
        "{}: the file exists; pass --overwrite to replace it, or choose another name",
        path.display()
    ))
}

/// Where a single-file writer (`simulate --out`, `loop --out`, `plot` pictures) may write
/// `path`: never into a sweep output folder (one holding `state.json`), and over an existing
/// file only with `overwrite`. Checked before the work starts; [`AtomicFile::commit_new`] checks
/// again at the end.
pub fn check_target(path: &Path, overwrite: bool) -> Result<(), Error> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if parent.join("state.json").is_file() {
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
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

impl DirLock {
    /// Creates `dir` if missing and takes its lock, or says who holds it.
    pub fn acquire(dir: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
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
        let file = match std::fs::File::open(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&path, e)),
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

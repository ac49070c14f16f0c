//! A folder of output files written whole (`campbell --out`): the files are made in a
//! temporary sibling folder and moved into place when every one is complete
//! ([`StagedFolder`]). The messages name the `--out` flag the folder came from.

use crate::error::Error;
use std::path::{Path, PathBuf};

/// Where `campbell` writes: the files go into a temporary sibling folder of `--out`
/// (`.rotorsweep-tmp-PID-campbell`), which is renamed into place when every file is complete; a failed run
/// (a full disk, say) removes it and every folder it created, and its error names the file
/// asked for. With `--overwrite` into a folder that is not empty, the finished files are
/// moved in one by one, under the folder's lock.
pub struct StagedFolder {
    out: PathBuf,
    tmp: PathBuf,
    /// `--out` holds files (`--overwrite`) or links to a folder: move the new files in.
    into_existing: bool,
    /// `--overwrite`.
    overwrite: bool,
    /// The first folder above `--out` that this run created (removed on failure).
    created: Option<PathBuf>,
}

impl StagedFolder {
    /// Refuses a sweep folder, a file, and (without `overwrite`) a folder that is not empty;
    /// creates the missing folders above `out`.
    pub fn check(out: &Path, overwrite: bool) -> Result<Self, Error> {
        out.file_name()
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                Error::Input(format!(
                    "--out {}: give a folder name (not {:?})",
                    out.display(),
                    out.display().to_string()
                ))
            })?;
        if out.join(crate::output::STATE_FILE).exists() {
            return Err(Error::Input(format!(
                "--out {}: a sweep output folder (it holds state.json); write the Campbell diagram elsewhere, outside it",
                out.display()
            )));
        }
        crate::output::refuse_dangling_link(out)?;
        let meta = std::fs::symlink_metadata(out).ok();
        if meta.as_ref().is_some_and(|m| !m.is_dir()) && !out.is_dir() {
            return Err(Error::Input(format!(
                "--out {}: exists and is not a folder; give a folder name",
                out.display()
            )));
        }
        let filled = out.is_dir()
            && std::fs::read_dir(out)
                .map_err(|e| Error::io(out, e))?
                .next()
                .is_some();
        if filled && !overwrite {
            return Err(Error::Input(format!(
                "--out {}: the folder exists and is not empty; pass --overwrite to replace its Campbell files, or choose another --out",
                out.display()
            )));
        }
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let created = first_missing(&parent);
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        // short, whatever the length of NAME (a 255-byte name is valid)
        let tmp = parent.join(format!(
            "{}{}-campbell",
            crate::output::TEMP_PREFIX,
            std::process::id()
        ));
        // a link to a folder is written through, not replaced by a folder
        let linked = meta.is_some_and(|m| m.file_type().is_symlink());
        Ok(StagedFolder {
            out: out.to_path_buf(),
            tmp,
            into_existing: filled || linked,
            overwrite,
            created,
        })
    }

    /// Runs `fill` on the temporary folder and puts its files in place; on failure nothing
    /// stays behind. The paths returned are the final ones.
    pub fn write<T>(
        &self,
        fill: impl FnOnce(&Path) -> Result<(T, Vec<PathBuf>), Error>,
    ) -> Result<(T, Vec<PathBuf>), Error> {
        let r = std::fs::create_dir(&self.tmp)
            .map_err(|e| Error::io(&self.out, e))
            .and_then(|()| fill(&self.tmp))
            .and_then(|(v, files)| self.publish(&files).map(|f| (v, f)));
        let _ = std::fs::remove_dir_all(&self.tmp);
        if r.is_err() {
            self.remove_created();
        }
        r.map_err(|e| self.named(e))
    }

    /// Renames the temporary folder to `out` (refused if `out` filled meanwhile), or with
    /// `into_existing` moves each file into it under its lock.
    fn publish(&self, files: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
        let finals: Vec<PathBuf> = files.iter().map(|f| self.final_path(f)).collect();
        if !self.into_existing {
            return match std::fs::rename(&self.tmp, &self.out) {
                Ok(()) => Ok(finals),
                Err(e) if matches!(e.raw_os_error(), Some(libc::ENOTEMPTY | libc::EEXIST)) => {
                    Err(filled_meanwhile(&self.out))
                }
                Err(e) => Err(Error::io(&self.out, e)),
            };
        }
        let _lock = crate::output::DirLock::acquire(&self.out)?;
        if !self.overwrite && !holds_only_lock(&self.out)? {
            return Err(filled_meanwhile(&self.out));
        }
        for (f, to) in files.iter().zip(&finals) {
            std::fs::rename(f, to).map_err(|e| Error::io(to, e))?;
        }
        Ok(finals)
    }

    /// `path` under the temporary folder, as it will be named under `out`.
    fn final_path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.tmp) {
            Ok(rest) => self.out.join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    /// `e` naming the files asked for, not their temporary names.
    fn named(&self, e: Error) -> Error {
        let (tmp, out) = (
            self.tmp.display().to_string(),
            self.out.display().to_string(),
        );
        match e {
            Error::Io { path, cause } => Error::Io {
                path: self.final_path(&path),
                cause,
            },
            Error::Input(m) => Error::Input(m.replace(&tmp, &out)),
            Error::Plot(m) => Error::Plot(m.replace(&tmp, &out)),
            e => e,
        }
    }

    /// Removes the folders this run created above `out` (only while they are empty).
    fn remove_created(&self) {
        let Some(top) = &self.created else { return };
        let mut d = self.tmp.parent().map(Path::to_path_buf);
        while let Some(p) = d {
            if std::fs::remove_dir(&p).is_err() || p == *top {
                break;
            }
            d = p.parent().map(Path::to_path_buf);
        }
    }
}

fn filled_meanwhile(out: &Path) -> Error {
    Error::Input(format!(
        "--out {}: another process wrote into it while this one ran; nothing was changed: pass --overwrite to replace its Campbell files, or choose another --out",
        out.display()
    ))
}

/// Whether `dir` holds nothing but the lock file.
fn holds_only_lock(dir: &Path) -> Result<bool, Error> {
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let e = e.map_err(|e| Error::io(dir, e))?;
        if e.file_name() != crate::output::LOCK_FILE {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The first missing folder on the way down to `dir` (`None`: it exists).
fn first_missing(dir: &Path) -> Option<PathBuf> {
    if dir.exists() {
        return None;
    }
    let mut top = dir.to_path_buf();
    while let Some(p) = top.parent() {
        if p.as_os_str().is_empty() || p.exists() {
            break;
        }
        top = p.to_path_buf();
    }
    Some(top)
}

//! A finished sweep folder as a whole ([`Finished`]: its plan, summary and `cases.csv`), and
//! the reader types of [`crate::folder`] under their older paths. Resume, repair, `merge`,
//! `plot`, `paper` and the map reduction read through [`crate::folder`].

pub use crate::folder::reader::{CasesReader, Header, RawRow, Row, Table};
pub use crate::folder::summary::read_summary;
pub use crate::folder::sums::{SumLine, Sums};
use crate::folder::{CASES_FILE, SWEEP_FILE, Summary};
use model::error::Error;
use std::path::{Path, PathBuf};

/// A finished, whole sweep folder: its plan (from `sweep.toml`), summary and `cases.csv`.
#[derive(Debug)]
pub struct Finished {
    /// The folder.
    pub dir: PathBuf,
    /// The sweep it ran.
    pub plan: crate::plan::Plan,
    /// Its `summary.json`.
    pub summary: Summary,
}

impl Finished {
    /// Opens `dir`: it must hold `sweep.toml`, `cases.csv` and `summary.json` (else an input
    /// error saying which is missing and what to give).
    pub fn open(dir: &Path) -> Result<Self, Error> {
        if !dir.is_dir() {
            return Err(Error::Input(format!("{}: no such folder", dir.display())));
        }
        for f in [CASES_FILE, SWEEP_FILE] {
            if !dir.join(f).is_file() {
                return Err(Error::Input(format!(
                    "{}: no {f} here; give the output folder of `rotorsweep sweep`",
                    dir.display()
                )));
            }
        }
        let plan = crate::file::load(&dir.join(SWEEP_FILE))?;
        let summary = read_summary(dir)?;
        Ok(Finished {
            dir: dir.to_path_buf(),
            plan,
            summary,
        })
    }

    /// A reader of its `cases.csv`.
    pub fn cases(&self) -> Result<CasesReader, Error> {
        CasesReader::open(&self.dir.join(CASES_FILE))
    }
}

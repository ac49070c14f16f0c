//! Running the points of one refinement batch through the backend and appending their
//! `cases.csv` rows: shared by the 2-D refinement ([`super::grid`]) and the 1-D bisection
//! ([`super::bisect`]).

use super::{Done, Point};
use crate::analysis::linear::{IsoZones, LinearResult, analyse};
use crate::backend::Backend;
use crate::case::{Case, CaseParams};
use crate::error::Error;
use crate::metrics::Outcome;
use crate::sweep::columns::{self, join};
use crate::sweep::engine::{Counts, Fnv};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Resolves a point to its case.
pub type Resolve<'a> = dyn Fn(Point) -> Result<(CaseParams, Case), Error> + Sync + 'a;

/// The columns a refinement appends to a point's row.
pub type Extra<'a> = dyn Fn(Point) -> Vec<(&'static str, String)> + 'a;

/// Every point run so far, and the open `cases.csv`.
pub struct Batches<'a> {
    /// Resolves a point.
    pub resolve: &'a Resolve<'a>,
    /// Appended columns of a point.
    pub extra: &'a Extra<'a>,
    /// Whether rows carry the linear-analysis columns.
    pub linear: bool,
    /// Every point run, with its row.
    pub done: BTreeMap<Point, Done>,
    /// The next case id (cases run so far).
    pub next_id: u64,
    file: Option<std::io::BufWriter<std::fs::File>>,
    cases_path: PathBuf,
    /// FNV-1a 64 of the header and every row.
    pub hash: Fnv,
    /// Cases per outcome.
    pub counts: Counts,
    /// Case-steps run.
    pub steps: u64,
    pool: rayon::ThreadPool,
}

impl<'a> Batches<'a> {
    /// Creates `cases.csv` in `out` with `header`; the linear columns run on `threads`.
    pub fn create(
        out: &Path,
        header: &str,
        threads: usize,
        linear: bool,
        resolve: &'a Resolve<'a>,
        extra: &'a Extra<'a>,
    ) -> Result<Self, Error> {
        let cases_path = out.join("cases.csv");
        let mut f = std::fs::File::create(&cases_path).map_err(|e| Error::io(&cases_path, e))?;
        writeln!(f, "{header}").map_err(|e| Error::io(&cases_path, e))?;
        let mut b = Self::in_memory(threads, linear, resolve, extra)?;
        b.hash.write(header.as_bytes());
        b.hash.write(b"\n");
        b.file = Some(std::io::BufWriter::new(f));
        b.cases_path = cases_path;
        Ok(b)
    }

    /// Keeps the rows in memory only (`rotorsweep boundary`): no `cases.csv`.
    pub fn in_memory(
        threads: usize,
        linear: bool,
        resolve: &'a Resolve<'a>,
        extra: &'a Extra<'a>,
    ) -> Result<Self, Error> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Input(format!("thread pool: {e}")))?;
        Ok(Batches {
            resolve,
            extra,
            linear,
            done: BTreeMap::new(),
            next_id: 0,
            file: None,
            cases_path: PathBuf::new(),
            hash: Fnv::default(),
            counts: Counts::default(),
            steps: 0,
            pool,
        })
    }

    /// Closes `cases.csv` (every row is flushed per chunk already).
    pub fn close(&mut self) {
        self.file = None;
    }

    /// Runs `points` (sorted, new) as one batch, in chunks of `chunk` cases.
    pub fn batch(
        &mut self,
        backend: &dyn Backend,
        points: &[Point],
        chunk: usize,
    ) -> Result<(), Error> {
        for part in points.chunks(chunk.max(1)) {
            let mut ps = Vec::with_capacity(part.len());
            let mut cs = Vec::with_capacity(part.len());
            for &pt in part {
                let (p, c) = (self.resolve)(pt)?;
                self.steps += c.n_steps as u64;
                ps.push(p);
                cs.push(c);
            }
            let metrics = backend.run(&cs, &|_| {})?;
            if metrics.len() != cs.len() {
                return Err(Error::Gpu(format!(
                    "backend returned {} results for {} cases",
                    metrics.len(),
                    cs.len()
                )));
            }
            let linear = self.linear_columns(&cs);
            let mut text = String::with_capacity(part.len() * 500);
            for (n, &pt) in part.iter().enumerate() {
                let id = self.next_id;
                self.next_id += 1;
                let mut f = columns::row(id, &ps[n], &cs[n], &metrics[n], linear[n].as_ref());
                f.extend((self.extra)(pt));
                let line = join(&f);
                text.push_str(&line);
                text.push('\n');
                let fields: Vec<String> = f.into_iter().map(|(_, v)| v).collect();
                self.record(pt, id, &line, fields)?;
            }
            self.append(&text)?;
        }
        Ok(())
    }

    /// The linear-analysis results of `cs` (None each when the sweep has `linear = false`).
    fn linear_columns(&self, cs: &[Case]) -> Vec<Option<LinearResult>> {
        if self.linear {
            use rayon::prelude::*;
            self.pool.install(|| {
                cs.par_iter()
                    .map(|c| Some(analyse(c, &IsoZones::default())))
                    .collect()
            })
        } else {
            vec![None; cs.len()]
        }
    }

    /// Records the row `line` (its `fields`) of point `pt`, case `id`.
    fn record(&mut self, pt: Point, id: u64, line: &str, fields: Vec<String>) -> Result<(), Error> {
        let outcome_col = columns::header()
            .iter()
            .position(|h| *h == "outcome")
            .expect("outcome column");
        self.hash.write(line.as_bytes());
        self.hash.write(b"\n");
        let outcome = Outcome::parse(&fields[outcome_col]).ok_or_else(|| {
            Error::Gpu(format!(
                "case {id}: unknown outcome {}",
                fields[outcome_col]
            ))
        })?;
        match outcome {
            Outcome::Stable => self.counts.stable += 1,
            Outcome::Unsettled => self.counts.unsettled += 1,
            Outcome::Diverged => self.counts.diverged += 1,
            Outcome::Touchdown => self.counts.touchdown += 1,
        }
        self.done.insert(
            pt,
            Done {
                case_id: id,
                outcome,
                fields,
            },
        );
        Ok(())
    }

    /// Appends rows `text` to `cases.csv` and flushes.
    fn append(&mut self, text: &str) -> Result<(), Error> {
        let path = &self.cases_path;
        let Some(f) = self.file.as_mut() else {
            return Ok(()); // in memory, or closed
        };
        f.write_all(text.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        f.flush().map_err(|e| Error::io(path, e))
    }
}

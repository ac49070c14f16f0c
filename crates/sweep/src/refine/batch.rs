//! Running the points of one refinement batch through the backend and appending their
//! `cases.csv` rows: shared by the 2-D refinement ([`super::grid`]) and the 1-D bisection
//! ([`super::bisect`]); and the shards of both ([`Units`]: a shard owns a contiguous block
//! of whole lines or slices; [`ShardRows`]: `merge` takes every row from its owner).

use crate::columns::{self, join};
use crate::engine::Shard;
use crate::folder::{
    CASES_FILE, CasesWriter, Counts, Fnv, RowSink, SUMS_FILE, State, Summary, SweepNames, Timing,
    check_rows, cut_to_checked, data_lines, open_sinks,
};
use crate::refine::spec::{Done, Point};
use model::analysis::linear::{IsoZones, LinearResult, SpeedRange, analyse_with};
use model::backend::{Backend, BackendInfo};
use model::case::{Case, CaseParams};
use model::error::Error;
use model::metrics::{Metrics, Outcome};
use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};

/// Resolves a point to its case.
pub(crate) type Resolve<'a> = dyn Fn(Point) -> Result<(CaseParams, Case), Error> + Sync + 'a;

/// The columns a refinement appends to a point's row.
pub type Extra<'a> = dyn Fn(Point) -> Vec<(&'static str, String)> + 'a;

/// How a refinement runs its batches: on which backend, in chunks of how many cases, and
/// whether it stays silent (no line per batch).
#[derive(Clone, Copy)]
pub struct Pass<'a> {
    /// The backend that runs the cases.
    pub backend: &'a dyn Backend,
    /// The most cases per backend call.
    pub chunk: usize,
    /// No progress line per batch.
    pub quiet: bool,
}

/// Every point run so far, and the open `cases.csv`.
pub struct Batches<'a> {
    /// Resolves a point.
    pub resolve: &'a Resolve<'a>,
    /// Appended columns of a point.
    pub extra: &'a Extra<'a>,
    /// Whether rows carry the linear-analysis columns.
    pub linear: bool,
    /// The sweep's `linear_speed_range` (fills the `worst_*` columns), as a dense sweep.
    pub speed_range: Option<SpeedRange>,
    /// The index of `outcome` in [`columns::header`] (found once, not per row).
    outcome_col: usize,
    /// Every point run, with its row.
    pub done: BTreeMap<Point, Done>,
    /// The next case id (cases run so far).
    pub next_id: u64,
    /// `cases.csv` and `cases.sum` (none in memory): a row's checksum is appended after its
    /// chunk's rows are flushed.
    writer: Option<Box<dyn RowSink>>,
    cases_path: PathBuf,
    /// Rows on disk of a resumed run, not yet replayed (they are the first rows the same
    /// refinement asks for, in order).
    replay: VecDeque<String>,
    /// `merge` of shards: every point's row comes from the shard owning its line or slice.
    shard_rows: Option<ShardRows>,
    /// Cases computed by this invocation (not replayed).
    pub cases_run: u64,
    /// Case-steps computed by this invocation.
    pub steps_run: u64,
    /// FNV-1a 64 of the header and every row.
    pub hash: Fnv,
    /// Cases per outcome.
    pub counts: Counts,
    /// Case-steps run.
    pub steps: u64,
    /// Where this invocation's time went (`summary.json` `timing`): the integration, the
    /// linear columns (beside it, [`Self::batch`]) and the rows' formatting and writing (s).
    pub split: (f64, f64, f64),
    pool: rayon::ThreadPool,
}

impl<'a> Batches<'a> {
    /// Opens `cases.csv` and `cases.sum` in `out` (locked by the caller): created with
    /// `header` for a fresh run; for a resumed one every row on disk is checked against its
    /// checksum (a damaged row is refused, nothing changed), a partial tail is cut off and
    /// the whole rows are kept to be replayed. The linear columns run on `threads`.
    pub fn open(
        out: &Path,
        header: &str,
        resumed: bool,
        threads: usize,
        linear: bool,
        resolve: &'a Resolve<'a>,
        extra: &'a Extra<'a>,
    ) -> Result<Self, Error> {
        let cases_path = out.join(CASES_FILE);
        let mut b = Self::in_memory(threads, linear, resolve, extra)?;
        b.hash.write(header.as_bytes());
        b.hash.write(b"\n");
        if !resumed || !cases_path.exists() {
            CasesWriter::create(out, header)?;
        } else {
            b.replay = rows_on_disk(out, header)?;
        }
        b.writer = Some(open_sinks(out, b.replay.len() as u64)?);
        b.cases_path = cases_path;
        Ok(b)
    }

    /// The `summary.json` part every refined sweep shares, after its last batch: the cases and
    /// case-steps run, the outcome counts, the backend path and the timing of `wall` seconds.
    pub fn summary(
        &self,
        plan: &crate::plan::Plan,
        sweep_file: &str,
        info: &model::backend::BackendInfo,
        wall: f64,
        maps: Vec<String>,
    ) -> Summary {
        let cases_run = self.next_id;
        let sweep = SweepNames {
            name: &plan.name,
            sweep_file,
            scenario: plan.scenario.name(),
            combine: "grid",
        };
        // one path ran every row (a resume on another is refused): no `mixed`
        let state = State {
            fingerprint: self.hash.hex(),
            n_cases: cases_run,
            shard: None,
            first_case: 0,
            end_case: cases_run,
            paths: Vec::new(),
        };
        let timing = Timing {
            wall_s: wall,
            cases_run: self.cases_run,
            case_steps_run: self.steps_run,
            case_steps_per_s: Timing::rate(self.steps_run, wall),
            integrate_s: self.split.0,
            columns_s: self.split.1,
            io_s: self.split.2,
            ..Default::default()
        };
        let counts = self.counts.clone();
        Summary::new(sweep, &state, self.steps, counts, maps, info, timing)
    }

    /// With the linear columns over `range` (a sweep's `linear_speed_range`).
    pub(crate) fn with_speed_range(mut self, range: Option<SpeedRange>) -> Self {
        self.speed_range = range;
        self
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
            speed_range: None,
            outcome_col: columns::header()
                .iter()
                .position(|h| *h == "outcome")
                .expect("outcome column"),
            done: BTreeMap::new(),
            next_id: 0,
            writer: None,
            cases_path: PathBuf::new(),
            replay: VecDeque::new(),
            shard_rows: None,
            cases_run: 0,
            steps_run: 0,
            hash: Fnv::default(),
            counts: Counts::default(),
            steps: 0,
            split: (0.0, 0.0, 0.0),
            pool,
        })
    }

    /// Closes `cases.csv` and `cases.sum` (every row is flushed per chunk already); a row
    /// on disk that the refinement never asked for is an error.
    pub fn close(&mut self) -> Result<(), Error> {
        self.writer = None;
        if !self.replay.is_empty() {
            return Err(Error::Input(format!(
                "{}: holds {} rows more than this refinement runs: not this sweep's folder; use another --out",
                self.cases_path.display(),
                self.replay.len()
            )));
        }
        if let Some(s) = &self.shard_rows
            && let Some(k) = s.rows.iter().position(|r| !r.is_empty())
        {
            return Err(Error::Input(format!(
                "{}: holds {} rows more than the refinement of its {}s runs: not a shard of this sweep",
                s.dirs[k].display(),
                s.rows[k].len(),
                s.unit
            )));
        }
        Ok(())
    }

    /// Takes every row from `shards` (`merge`): [`Self::batch`] then computes nothing.
    pub(crate) fn with_shard_rows(mut self, shards: ShardRows) -> Self {
        self.shard_rows = Some(shards);
        self
    }

    /// `merge`: the rows of `points` taken from the shards owning their lines or slices, in order,
    /// each checked to be the point's (its appended columns), renumbered from `next_id`.
    fn batch_from_shards(&mut self, points: &[Point]) -> Result<(), Error> {
        let (mut ids, mut lines) = (Vec::new(), Vec::new());
        for &pt in points {
            let s = self.shard_rows.as_mut().expect("merge mode");
            let k = s.owner(pt.slice);
            let tail: Vec<String> = (self.extra)(pt).into_iter().map(|(_, v)| v).collect();
            let row = s.rows[k].pop_front();
            let rest = row.as_deref().and_then(|r| r.split_once(',')).map(|r| r.1);
            let Some(rest) = rest.filter(|r| r.ends_with(&format!(",{}", tail.join(",")))) else {
                return Err(Error::Input(format!(
                    "{}: its rows are not those of the refinement of {}s {}..{} (expected a row with {} next): not a finished shard of this sweep",
                    s.dirs[k].display(),
                    s.unit,
                    s.ranges[k].start,
                    s.ranges[k].end,
                    tail.join(",")
                )));
            };
            let id = self.next_id;
            let line = format!("{id},{rest}");
            let (_, c) = (self.resolve)(pt)?;
            self.steps += c.n_steps as u64;
            let fields = line.split(',').map(String::from).collect();
            self.record(pt, id, &line, fields)?;
            ids.push(id);
            lines.push(line);
        }
        self.append(&ids, &lines)
    }

    /// Runs `points` (sorted, new) as one batch, in chunks of `chunk` cases; the first ones
    /// come from the rows on disk of a resumed run.
    pub fn batch(
        &mut self,
        backend: &dyn Backend,
        points: &[Point],
        chunk: usize,
    ) -> Result<(), Error> {
        if self.shard_rows.is_some() {
            return self.batch_from_shards(points);
        }
        let n = points.len().min(self.replay.len());
        for &pt in &points[..n] {
            self.replay_row(pt)?;
        }
        for part in points[n..].chunks(chunk.max(1)) {
            let mut ps = Vec::with_capacity(part.len());
            let mut cs = Vec::with_capacity(part.len());
            for &pt in part {
                let (p, c) = (self.resolve)(pt)?;
                self.steps += c.n_steps as u64;
                self.steps_run += c.n_steps as u64;
                self.cases_run += 1;
                ps.push(p);
                cs.push(c);
            }
            // the linear columns need the case alone: computed on this thread's pool while
            // the backend integrates on its own (each row's numbers do not depend on which
            // ran first or on how many threads)
            let (metrics, linear) = std::thread::scope(|sc| {
                let worker = sc.spawn(|| {
                    let t = std::time::Instant::now();
                    (backend.run(&cs, &|_| {}), t.elapsed().as_secs_f64())
                });
                let t = std::time::Instant::now();
                let linear = self.linear_columns(&cs);
                let columns_s = t.elapsed().as_secs_f64();
                let (metrics, integrate_s) = worker.join().expect("backend thread");
                self.split.0 += integrate_s;
                self.split.1 += columns_s;
                (metrics, linear)
            });
            let metrics = metrics?;
            if metrics.len() != cs.len() {
                return Err(Error::Gpu(format!(
                    "backend returned {} results for {} cases",
                    metrics.len(),
                    cs.len()
                )));
            }
            let t = std::time::Instant::now();
            let mut ids = Vec::with_capacity(part.len());
            let mut lines = Vec::with_capacity(part.len());
            for (n, &pt) in part.iter().enumerate() {
                let id = self.next_id;
                let mut f = columns::row(id, &ps[n], &cs[n], &metrics[n], linear[n].as_ref());
                f.extend((self.extra)(pt));
                let line = join(&f);
                let fields: Vec<String> = f.into_iter().map(|(_, v)| v).collect();
                self.record(pt, id, &line, fields)?;
                ids.push(id);
                lines.push(line);
            }
            self.append(&ids, &lines)?;
            self.split.2 += t.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// The linear-analysis results of `cs` (None each when the sweep has `linear = false`).
    fn linear_columns(&self, cs: &[Case]) -> Vec<Option<LinearResult>> {
        if self.linear {
            use rayon::prelude::*;
            let range = self.speed_range;
            self.pool.install(|| {
                cs.par_iter()
                    .map(|c| Some(analyse_with(c, &IsoZones::default(), range.as_ref())))
                    .collect()
            })
        } else {
            vec![None; cs.len()]
        }
    }

    /// Takes the next row on disk as point `pt`'s, after checking that it is (its case id
    /// and appended columns).
    fn replay_row(&mut self, pt: Point) -> Result<(), Error> {
        let line = self.replay.pop_front().expect("a row to replay");
        let id = self.next_id;
        let tail: Vec<String> = (self.extra)(pt).into_iter().map(|(_, v)| v).collect();
        let fields: Vec<String> = line.split(',').map(String::from).collect();
        let ok = fields.first().map(String::as_str) == Some(id.to_string().as_str())
            && fields.len() >= tail.len()
            && fields[fields.len() - tail.len()..] == tail[..];
        if !ok {
            return Err(Error::Input(format!(
                "{}: row {} is not case {id} of this refinement (expected its columns {}); not this sweep's folder: use another --out",
                self.cases_path.display(),
                id + 1,
                tail.join(",")
            )));
        }
        let (_, c) = (self.resolve)(pt)?;
        self.steps += c.n_steps as u64;
        self.record(pt, id, &line, fields)
    }

    /// Records the row `line` (its `fields`) of point `pt`, case `id`.
    fn record(&mut self, pt: Point, id: u64, line: &str, fields: Vec<String>) -> Result<(), Error> {
        let outcome_col = self.outcome_col;
        self.hash.write(line.as_bytes());
        self.hash.write(b"\n");
        let outcome = Outcome::parse(&fields[outcome_col]).ok_or_else(|| {
            Error::Gpu(format!(
                "case {id}: unknown outcome {}",
                fields[outcome_col]
            ))
        })?;
        self.counts.add(outcome);
        self.done.insert(
            pt,
            Done {
                case_id: id,
                outcome,
                fields,
            },
        );
        self.next_id += 1;
        Ok(())
    }

    /// Appends the rows `lines` of cases `ids` to `cases.csv` and flushes, then their
    /// checksums to `cases.sum`: a row counts as done once its checksum is on disk.
    fn append(&mut self, ids: &[u64], lines: &[String]) -> Result<(), Error> {
        match self.writer.as_mut() {
            Some(w) => w.append(ids, lines),
            None => Ok(()), // in memory
        }
    }
}

/// The rows of the shards of a refined sweep, for `merge`: shard k owns the lines (1-D) or
/// slices (map) `ranges[k]` and its rows are in its own run order.
pub struct ShardRows {
    /// `line` or `slice` (messages).
    pub unit: &'static str,
    /// The shard folders (messages).
    pub dirs: Vec<PathBuf>,
    /// The lines or slices each owns.
    pub ranges: Vec<std::ops::Range<u64>>,
    /// Its `cases.csv` rows not yet taken.
    pub rows: Vec<VecDeque<String>>,
}

impl ShardRows {
    /// The shard owning line or slice `unit`.
    fn owner(&self, unit: u64) -> usize {
        self.ranges
            .iter()
            .position(|r| r.contains(&unit))
            .expect("the shards' units tile the sweep's")
    }
}

/// The independent units of a refinement that shards own whole: the lines of a 1-D bisection
/// (a bracket looks only at points of its own line) or the slices of a map (a cell looks only
/// at points of its own slice). Shard K of N owns the contiguous block
/// `[K·count/N, (K+1)·count/N)` ([`Shard::range`]).
pub struct Units {
    /// How many.
    pub count: u64,
    /// `line` or `slice`.
    pub unit: &'static str,
    /// What they are (messages).
    pub what: &'static str,
    /// Why a shard owns whole units (messages; empty, or starting with a separator).
    pub why: &'static str,
    /// The `[refine]` budget.
    pub budget: u64,
    /// The most cases the unsharded refinement can run.
    pub max_cases: u64,
}

impl Units {
    /// The units `shard` owns, all without a shard. Refused: more shards than units, and a
    /// `budget` below the most cases the refinement can run (a budget is global to the whole
    /// run; a shard cannot know what the others spent).
    pub fn owned(&self, shard: Option<Shard>) -> Result<std::ops::Range<u64>, Error> {
        let Some(s) = shard else {
            return Ok(0..self.count);
        };
        self.check_shards(s.n, &format!("--shard {}", s.label()))?;
        Ok(s.range(self.count))
    }

    /// Whether the run can be split into `n` shards (`flag`: how the caller names them, e.g.
    /// `--shards 4` of `submit`): at most one shard per unit, and no budget.
    pub(crate) fn check_shards(&self, n: u64, flag: &str) -> Result<(), Error> {
        if n > self.count {
            let plural = |n: u64| if n == 1 { "" } else { "s" };
            return Err(Error::Input(format!(
                "{flag}: the sweep has {} {}{} ({}) and a shard owns whole {}s{}; use N <= {}",
                self.count,
                self.unit,
                plural(self.count),
                self.what,
                self.unit,
                self.why,
                self.count
            )));
        }
        if self.budget < self.max_cases {
            return Err(Error::Input(format!(
                "{flag}: [refine] budget = {} is global to the run and cannot be split among shards; leave budget out (or >= {}, the most cases the refinement runs) to shard it",
                self.budget, self.max_cases
            )));
        }
        Ok(())
    }
}

/// The backend of `merge`: every row comes from a shard, none is computed.
pub(crate) struct NoBackend(pub BackendInfo);

impl Backend for NoBackend {
    fn info(&self) -> BackendInfo {
        self.0.clone()
    }
    fn run(&self, _: &[Case], _: &(dyn Fn(usize) + Sync)) -> Result<Vec<Metrics>, Error> {
        Err(Error::Input(
            "merge: a case missing from the shards would have to be computed".into(),
        ))
    }
}

/// The whole rows on disk of a resumed run's `cases.csv` that pass their checksum, after
/// cutting both files back to them; a damaged row is refused with nothing changed.
fn rows_on_disk(out: &Path, header: &str) -> Result<VecDeque<String>, Error> {
    let cases_path = out.join(CASES_FILE);
    let chk = check_rows(out, header, 0)?;
    if !chk.damaged.is_empty() {
        return Err(Error::Input(format!(
            "{}: {} rows fail their checksum in {SUMS_FILE} (edited or damaged), the first row {}; nothing was changed: delete the folder and run again (a refined sweep has no --repair)",
            cases_path.display(),
            chk.damaged.len(),
            chk.damaged[0] + 1
        )));
    }
    cut_to_checked(out, &chk, header)?;
    if chk.csv_len == 0 {
        return Ok(VecDeque::new()); // killed before the header was complete: written again
    }
    data_lines(&cases_path)
}

//! The two refinement modes behind one trait ([`Mode`]): the map refinement of two axes
//! ([`super::grid`]) and the 1-D bisection ([`super::line`]) differ in their points, their
//! loop and their outputs; the run of a (sharded) folder and the `merge` of shards around them
//! are written once here ([`run`], [`merge`]).

use crate::engine::{Shard, Summary, Timing};
use crate::plan::Plan;
use crate::refine::batch::{Batches, NoBackend, Pass, ShardRows, Units};
use crate::refine::spec::{Point, RefineOptions};
use model::backend::{Backend, BackendInfo};
use model::case::{Case, CaseParams};
use model::error::Error;
use model::map_data::MarkedMap;
use std::ops::Range;
use std::path::Path;

/// What the outputs of a mode are written for, after the last batch.
pub(crate) struct Written<'a> {
    /// The path that ran the rows.
    pub info: BackendInfo,
    /// The sweep file as given.
    pub sweep_file: &'a str,
    /// The output folder.
    pub out: &'a Path,
    /// The units (slices or lines) run.
    pub own: Range<u64>,
    /// Build the map picture's data (a map of one slice only).
    pub picture: bool,
}

/// One refinement mode: its points, its loop over batches and its outputs.
pub(crate) trait Mode: Sync {
    /// The loop's result (the cells kept, the brackets found).
    type Found;
    /// `summary.json` of the mode.
    type Summary: serde::Serialize;
    /// The sweep refined.
    fn plan(&self) -> &Plan;
    /// The header of its `cases.csv`.
    fn header(&self) -> Vec<&'static str>;
    /// The most cases the refinement can run (the `n_cases` of `state.json`).
    fn max_cases(&self) -> u64;
    /// What its shards own.
    fn units(&self) -> Units;
    /// Resolves every point that can run before anything is written.
    fn validate(&self) -> Result<(), Error>;
    /// The case of point `pt`.
    fn resolve(&self, pt: Point) -> Result<(CaseParams, Case), Error>;
    /// The columns appended to the row of point `pt`.
    fn extra(&self, pt: Point) -> Vec<(&'static str, String)>;
    /// Runs the batches of the units `own`.
    fn refine(&self, own: Range<u64>, b: &mut Batches, pass: Pass) -> Result<Self::Found, Error>;
    /// Writes the outputs after the last batch; returns the summary (its timing: the cases
    /// this invocation computed, wall time 0) and the map picture's data when asked.
    fn write(
        &self,
        w: Written,
        b: &Batches,
        found: Self::Found,
    ) -> Result<(Self::Summary, Option<MarkedMap>), Error>;
    /// The sweep summary inside the mode's summary.
    fn base(s: &mut Self::Summary) -> &mut Summary;
}

/// Runs the units of `shard` (all without one) of mode `m` into `opts.out` (missing or empty,
/// or resumed; checked before anything is written): a shard's `cases.csv` numbers its own
/// rows from 0, and `state.json` records `shard` with the unsharded run's fingerprint and
/// `n_cases`, so the folder resumes only as the same shard. Writes `summary.json` last.
pub(crate) fn run<M: Mode>(
    m: &M,
    backend: &dyn Backend,
    opts: &RefineOptions,
    shard: Option<Shard>,
) -> Result<(M::Summary, Option<MarkedMap>), Error> {
    let start = std::time::Instant::now();
    let own = m.units().owned(shard)?;
    let out = &opts.out;
    let header = m.header().join(",");
    let mut st =
        crate::refine::folder::state(&header, &opts.sweep_text, m.max_cases(), &backend.info());
    st.shard = shard.map(|s| s.label());
    let (_lock, resumed) =
        crate::refine::folder::prepare(out, &opts.sweep_text, &st, opts.resume, &|| m.validate())?;
    let resolve = |pt: Point| m.resolve(pt);
    let extra = |pt: Point| m.extra(pt);
    let plan = m.plan();
    let mut b = Batches::open(
        out,
        &header,
        resumed,
        backend.info().threads,
        plan.linear,
        &resolve,
        &extra,
    )?
    .with_speed_range(plan.speed_range);
    let found = m.refine(
        own.clone(),
        &mut b,
        Pass {
            backend,
            chunk: opts.chunk,
            quiet: opts.quiet,
        },
    )?;
    b.close()?;
    let w = Written {
        info: backend.info(),
        sweep_file: &opts.sweep_file,
        out,
        own,
        picture: opts.picture,
    };
    let (mut s, picture) = m.write(w, &b, found)?;
    M::base(&mut s).shard = st.shard;
    M::base(&mut s)
        .timing
        .set_wall(start.elapsed().as_secs_f64());
    crate::refine::folder::write_summary(out, &s)?;
    Ok((s, picture))
}

/// `merge` of the shards of mode `m` (their rows in `shards`, checked by the caller) into
/// `out` (a fresh folder, locked): the unsharded run replayed over all units, every row taken
/// from the shard owning its unit and renumbered, so `cases.csv`, `cases.sum`, `state.json`,
/// the outputs and `summary.json` (but `timing`, set to `timing`) are the unsharded run's.
/// `sweep`: the sweep file as given and its text; `info`: the path that ran the shards.
/// Returns the sweep summary.
pub(super) fn merge<M: Mode>(
    m: &M,
    sweep: (&str, &str),
    info: &BackendInfo,
    shards: ShardRows,
    out: &Path,
    timing: Timing,
) -> Result<Summary, Error> {
    let (sweep_file, sweep_text) = sweep;
    let header = m.header().join(",");
    crate::refine::folder::write_merged(out, &header, sweep_text, m.max_cases(), info)?;
    let resolve = |pt: Point| m.resolve(pt);
    let extra = |pt: Point| m.extra(pt);
    let plan = m.plan();
    let mut b = Batches::open(out, &header, false, 1, plan.linear, &resolve, &extra)?
        .with_speed_range(plan.speed_range)
        .with_shard_rows(shards);
    let none = NoBackend(info.clone());
    let all = 0..m.units().count;
    let found = m.refine(
        all.clone(),
        &mut b,
        Pass {
            backend: &none,
            chunk: usize::MAX,
            quiet: true,
        },
    )?;
    b.close()?;
    let w = Written {
        info: info.clone(),
        sweep_file,
        out,
        own: all,
        picture: false,
    };
    let (mut s, _) = m.write(w, &b, found)?;
    M::base(&mut s).timing = timing;
    crate::refine::folder::write_summary(out, &s)?;
    Ok(M::base(&mut s).clone())
}

//! Running a plan into a folder: locked, started or resumed, the chunk loop, then finished.

use super::super::columns;
use super::super::folder::{
    RunPath, SUMMARY_FILE, State, Summary, Timing, lock_folder, open_sinks,
};
use super::super::plan::Plan;
use super::chunks::run_chunks;
use super::compute::Rows;
use super::finish::finish;
use super::options::{RunOptions, check_chunk};
use super::progress::Progress;
use super::resume::RunCtx;
use super::validate::Validated;
use model::backend::Backend;
use model::error::Error;

/// Runs the plan's cases in `validated.range` into `opts.out`, then writes the summary and
/// (full runs) the maps. The folder is locked for the whole run.
pub fn run(
    plan: &Plan,
    validated: &Validated,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<Summary, Error> {
    run_locked(plan, validated, backend, opts).map(|(s, _lock)| s)
}

/// [`run`], returning the folder's lock too, for a caller that writes more into the folder
/// (`sweep --check`'s `check.csv`).
pub fn run_locked(
    plan: &Plan,
    validated: &Validated,
    backend: &dyn Backend,
    opts: &RunOptions,
) -> Result<(Summary, model::output::DirLock), Error> {
    let start = std::time::Instant::now();
    let ctx = RunCtx {
        plan,
        backend,
        opts,
        info: backend.info(),
        header: columns::header_for(plan).join(","),
    };
    let range = validated.range.clone();
    let mut state = State {
        fingerprint: validated.fingerprint.clone(),
        n_cases: plan.n_cases,
        shard: opts.shard.map(|s| s.label()),
        first_case: range.start,
        end_case: range.end,
        paths: vec![RunPath::of(&ctx.info, range.start)],
    };
    let out = &opts.out;
    check_chunk(opts.chunk)?;
    let (lock, fresh) = lock_folder(out, opts.resume)?;
    let (done, repair_steps) = if fresh {
        ctx.start_fresh(&state)?;
        (0, 0)
    } else {
        ctx.resume(&mut state)?
    };
    // accepted: a killed run's temporary files go (a refused run changes nothing)
    model::output::remove_stale_temps(out);
    // A rerun summary/maps would be stale until rewritten at the end.
    let _ = std::fs::remove_file(out.join(SUMMARY_FILE));

    let todo = range.start + done..range.end;
    let total = range.end - range.start;
    let progress = Progress::new(total, done, opts.quiet);
    model::interrupt::watch(out, total, done);
    let mut files = open_sinks(out, done)?;
    let rows = Rows::new(plan, backend)?;
    let chunk = opts.chunk.max(1);
    let (chunk_steps, split) = run_chunks(&rows, todo.clone(), chunk, &progress, files.as_mut())?;
    drop(files);
    progress.finish();
    let steps_run = repair_steps.saturating_add(chunk_steps);
    let wall = start.elapsed().as_secs_f64();
    let timing = Timing {
        wall_s: wall,
        cases_run: todo.end - todo.start,
        case_steps_run: steps_run,
        case_steps_per_s: Timing::rate(steps_run, wall),
        chunk,
        integrate_s: split.integrate_s,
        columns_s: split.columns_s,
        io_s: split.io_s,
        ..Timing::from_sizing(backend.sizing())
    };
    let s = finish(
        plan,
        &state,
        validated.range_case_steps,
        out,
        &opts.sweep_file,
        &ctx.info,
        timing,
    );
    model::interrupt::done();
    s.map(|s| (s, lock))
}

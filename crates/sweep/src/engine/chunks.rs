//! The pipelined chunk loop of a run.

use super::super::folder::RowSink;
use super::compute::{Integrated, Rows, Split};
use super::progress::Progress;
use model::error::Error;
use std::ops::Range;

/// The pipelined chunk loop over cases `todo`: the backend integrates chunk k+1 on its own
/// thread while this one computes chunk k's linear columns and appends its rows and checksums
/// (in case order). Returns the case-steps run and where the time went.
pub(super) fn run_chunks(
    rows: &Rows,
    todo: Range<u64>,
    chunk: u64,
    progress: &Progress,
    files: &mut dyn RowSink,
) -> Result<(u64, Split), Error> {
    let mut split = Split::default();
    let mut steps_run = 0u64;
    let mut pending: Option<Integrated> = None;
    let mut i = todo.start;
    loop {
        let next = if i < todo.end {
            let j = i.saturating_add(chunk).min(todo.end);
            let ids: Vec<u64> = (i..j).collect();
            let (params, cases, st) = rows.resolve(&ids)?;
            steps_run = steps_run.saturating_add(st);
            Some((j, ids, params, cases))
        } else {
            None
        };
        if next.is_none() && pending.is_none() {
            break;
        }
        let (ran, written) = std::thread::scope(|s| {
            let worker = next.as_ref().map(|(_, _, _, cases)| {
                s.spawn(|| {
                    let t = std::time::Instant::now();
                    let r = rows.integrate(cases, &|n| progress.computing(n));
                    (r, t.elapsed().as_secs_f64())
                })
            });
            let written = pending.take().map(|done| -> Result<(), Error> {
                let lines = rows.lines(&done, &mut split);
                let t = std::time::Instant::now();
                files.append(&done.ids, &lines)?;
                model::interrupt::rows_on_disk(files.rows_on_disk());
                split.io_s += t.elapsed().as_secs_f64();
                Ok(())
            });
            let ran = worker.map(|w| w.join().expect("backend thread"));
            (ran, written)
        });
        if let Some(w) = written {
            w?;
            progress.on_disk(files.rows_on_disk());
        }
        // an embedded host (the Python package) asked to stop: the rows on disk stay for resume
        if model::interrupt::stopping() {
            return Err(model::interrupt::interrupted());
        }
        if let (Some((r, dt)), Some((j, ids, params, cases))) = (ran, next) {
            split.integrate_s += dt;
            pending = Some(Integrated {
                ids,
                params,
                cases,
                metrics: r?,
            });
            i = j;
        }
    }
    Ok((steps_run, split))
}

//! Cases to `cases.csv` rows: resolved, integrated by the backend, then their linear columns
//! and every column of the row.

use super::super::columns::{self, join};
use super::super::plan::Plan;
use super::validate::resolve_case;
use model::analysis::linear::{IsoZones, LinearResult, analyse_with};
use model::backend::Backend;
use model::case::{Case, CaseParams};
use model::error::Error;
use model::metrics::Metrics;

/// Runs cases to `cases.csv` rows: the backend, then the linear columns on a pool of the
/// backend's thread count (all cores for a GPU).
pub(super) struct Rows<'a> {
    plan: &'a Plan,
    backend: &'a dyn Backend,
    linear_pool: rayon::ThreadPool,
}

impl<'a> Rows<'a> {
    pub(super) fn new(plan: &'a Plan, backend: &'a dyn Backend) -> Result<Self, Error> {
        let linear_pool = rayon::ThreadPoolBuilder::new()
            .num_threads(backend.info().threads)
            .build()
            .map_err(|e| Error::Input(format!("thread pool: {e}")))?;
        Ok(Rows {
            plan,
            backend,
            linear_pool,
        })
    }

    /// The resolved cases `ids` and their case-steps.
    pub(super) fn resolve(&self, ids: &[u64]) -> Result<(Vec<CaseParams>, Vec<Case>, u64), Error> {
        let mut steps = 0u64;
        let mut params = Vec::with_capacity(ids.len());
        let mut cases = Vec::with_capacity(ids.len());
        for &k in ids {
            let (p, c) = resolve_case(self.plan, k)?;
            steps = steps.saturating_add(c.n_steps as u64);
            params.push(p);
            cases.push(c);
        }
        Ok((params, cases, steps))
    }

    /// The backend's metrics of `cases`.
    pub(super) fn integrate(
        &self,
        cases: &[Case],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<Metrics>, Error> {
        let metrics = self.backend.run(cases, progress)?;
        if metrics.len() != cases.len() {
            return Err(Error::Gpu(format!(
                "backend returned {} results for {} cases",
                metrics.len(),
                cases.len()
            )));
        }
        Ok(metrics)
    }

    /// The rows (no newline) of an integrated chunk: its linear columns (on the backend's
    /// thread count) and every column of [`columns::row`] and [`columns::plan_fields`].
    pub(super) fn lines(&self, done: &Integrated, split: &mut Split) -> Vec<String> {
        let t = std::time::Instant::now();
        let linear: Vec<Option<LinearResult>> = if self.plan.linear {
            use rayon::prelude::*;
            self.linear_pool.install(|| {
                done.cases
                    .par_iter()
                    .map(|c| {
                        Some(analyse_with(
                            c,
                            &IsoZones::default(),
                            self.plan.speed_range.as_ref(),
                        ))
                    })
                    .collect()
            })
        } else {
            vec![None; done.cases.len()]
        };
        split.columns_s += t.elapsed().as_secs_f64();
        done.metrics
            .iter()
            .enumerate()
            .map(|(n, m)| {
                let id = done.ids[n];
                let mut f =
                    columns::row(id, &done.params[n], &done.cases[n], m, linear[n].as_ref());
                let extra = columns::plan_fields(self.plan, id, &f);
                f.extend(extra);
                join(&f)
            })
            .collect()
    }

    /// The rows (no newline) of cases `ids` and their case-steps.
    pub(super) fn compute(
        &self,
        ids: &[u64],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(Vec<String>, u64), Error> {
        let (params, cases, steps) = self.resolve(ids)?;
        let metrics = self.integrate(&cases, progress)?;
        let done = Integrated {
            ids: ids.to_vec(),
            params,
            cases,
            metrics,
        };
        Ok((self.lines(&done, &mut Split::default()), steps))
    }
}

/// Where a run's host time went (`summary.json` `timing`).
#[derive(Debug, Default)]
pub(super) struct Split {
    pub(super) integrate_s: f64,
    pub(super) columns_s: f64,
    pub(super) io_s: f64,
}

/// A chunk the backend has integrated, waiting for its columns and rows.
pub(super) struct Integrated {
    /// Its cases' ids.
    pub(super) ids: Vec<u64>,
    pub(super) params: Vec<CaseParams>,
    pub(super) cases: Vec<Case>,
    pub(super) metrics: Vec<Metrics>,
}

//! The one narrow interface between the sweep engine and the paths that integrate cases:
//! validated cases in, metrics out (in the same order).

use crate::case::Case;
use crate::cpu;
use crate::error::Error;
use crate::metrics::Metrics;
use rayon::prelude::*;

/// What a backend reports about itself (recorded in `summary.json`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct BackendInfo {
    /// `cpu` or `gpu`.
    pub backend: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Adapter name (GPU) or a CPU description.
    pub adapter: String,
    /// Adapter device type (`Cpu`, `DiscreteGpu`, ...), or `host` for the CPU path.
    pub device_type: String,
    /// Worker threads (CPU path), 0 for the GPU.
    pub threads: usize,
    /// How the command line chose this path (`--backend cpu`, `--backend gpu`, or `auto: `
    /// with the reason), recorded as `summary.json` `backend_choice`; `None` where no command
    /// line chose it (a merged summary, a library caller).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choice: Option<String>,
}

impl BackendInfo {
    /// The description of a path that no command line chose yet (`choice` `None`).
    pub fn new(
        backend: &str,
        precision: &str,
        adapter: &str,
        device_type: &str,
        threads: usize,
    ) -> Self {
        BackendInfo {
            backend: backend.into(),
            precision: precision.into(),
            adapter: adapter.into(),
            device_type: device_type.into(),
            threads,
            choice: None,
        }
    }
}

/// The callback a backend's `run` calls with the number of cases that just completed.
pub type Progress<'a> = &'a (dyn Fn(usize) + Sync);

/// How a device backend laid out the cases it ran (recorded in `summary.json` `timing`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct DeviceSizing {
    /// Invocations per workgroup.
    pub workgroup_size: u32,
    /// Cases per device batch (the largest batch run).
    pub batch: u64,
    /// Device memory per case (bytes: parameters, state, rings, `x_A` history and delay line) of the
    /// largest case run.
    pub bytes_per_case: u64,
    /// Step-kernel slices (dispatches of `k_steps` steps) dispatched, summed over the batches:
    /// a batch stops dispatching once none of its cases is still running.
    pub slices_run: u64,
    /// The slices the same batches would take if each ran to its longest case's last step
    /// (`ceil(max n_steps / k_steps)` a batch, summed).
    pub slices_planned: u64,
    /// Steps per dispatch the last batch ended with: the requested `k_steps`, or less where
    /// the adapter's loop limit cut slices short (0: no batch ran).
    pub k_steps: u32,
    /// Step slices dispatched again, from the saved state with half the steps, after the
    /// adapter's loop limit cut one short (not in `slices_run`).
    pub slices_rerun: u64,
    /// Settling scans run again with half the history steps per dispatch, the same way.
    pub settle_reruns: u64,
}

impl DeviceSizing {
    /// Two runs' sizing together: the larger of each size, the sums of the slice counts.
    pub fn merge(self, o: DeviceSizing) -> DeviceSizing {
        DeviceSizing {
            workgroup_size: self.workgroup_size.max(o.workgroup_size),
            batch: self.batch.max(o.batch),
            bytes_per_case: self.bytes_per_case.max(o.bytes_per_case),
            slices_run: self.slices_run + o.slices_run,
            slices_planned: self.slices_planned + o.slices_planned,
            k_steps: match (self.k_steps, o.k_steps) {
                (0, k) | (k, 0) => k,
                (a, b) => a.min(b),
            },
            slices_rerun: self.slices_rerun + o.slices_rerun,
            settle_reruns: self.settle_reruns + o.settle_reruns,
        }
    }
}

/// A path that runs cases to metrics.
pub trait Backend: Send + Sync {
    /// Describes the backend.
    fn info(&self) -> BackendInfo;
    /// Runs `cases`, calling `progress(k)` as k more cases complete; results in input order.
    fn run(&self, cases: &[Case], progress: Progress) -> Result<Vec<Metrics>, Error>;
    /// How the cases run so far were laid out on the device; `None` for the CPU path.
    fn sizing(&self) -> Option<DeviceSizing> {
        None
    }
}

/// The f64 CPU reference path on a rayon pool of `threads` workers.
pub struct CpuBackend {
    pool: rayon::ThreadPool,
    threads: usize,
}

impl CpuBackend {
    /// A CPU backend with `threads` workers (0: one per core).
    pub fn new(threads: usize) -> Result<Self, Error> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Input(format!("--threads {threads}: {e}")))?;
        let threads = pool.current_num_threads();
        Ok(CpuBackend { pool, threads })
    }
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        let adapter = format!("rayon ({} threads)", self.threads);
        BackendInfo::new("cpu", "f64", &adapter, "host", self.threads)
    }

    fn run(&self, cases: &[Case], progress: Progress) -> Result<Vec<Metrics>, Error> {
        for c in cases {
            c.control.check_prepared()?;
        }
        // an embedded host's stop request (crate::interrupt::stopping) skips the cases not
        // yet started; outside embedded mode it is never set
        let ran: Vec<Option<Metrics>> = self.pool.install(|| {
            cases
                .par_iter()
                .with_max_len(1)
                .map(|c| {
                    if crate::interrupt::stopping() {
                        return None;
                    }
                    let m = cpu::run_case(c).0;
                    progress(1);
                    Some(m)
                })
                .collect()
        });
        ran.into_iter()
            .collect::<Option<Vec<Metrics>>>()
            .ok_or_else(crate::interrupt::interrupted)
    }
}

/// A shared backend runs as the backend it shares (a GPU backend kept for traces as well).
impl<B: Backend + ?Sized> Backend for std::sync::Arc<B>
where
    std::sync::Arc<B>: Send + Sync,
{
    fn info(&self) -> BackendInfo {
        (**self).info()
    }
    fn run(
        &self,
        cases: &[Case],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<Metrics>, Error> {
        (**self).run(cases, progress)
    }
    fn sizing(&self) -> Option<DeviceSizing> {
        (**self).sizing()
    }
}

/// A chosen backend and how it was chosen: `choice` goes into its `info().choice`.
pub struct Labelled {
    /// The backend.
    pub inner: Box<dyn Backend>,
    /// How it was chosen (e.g. "--backend cpu").
    pub choice: String,
}

impl Backend for Labelled {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            choice: Some(self.choice.clone()),
            ..self.inner.info()
        }
    }
    fn run(
        &self,
        cases: &[Case],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<Metrics>, Error> {
        self.inner.run(cases, progress)
    }
    fn sizing(&self) -> Option<DeviceSizing> {
        self.inner.sizing()
    }
}

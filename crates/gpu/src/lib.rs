//! The GPU path: one WGSL compute pipeline integrates a batch of cases, one invocation per
//! case, in slices of K steps per dispatch (`ensemble`), on an adapter picked by `context`.
//! `shader` assembles the kernel for f32 or f64 from `shaders/`; `layout` holds the host
//! twins of its structs.

// Every public item of the layer is documented: it is the API the layers above use.
#![warn(missing_docs)]

pub mod context;
pub mod ensemble;
pub mod layout;
pub mod limits;
pub mod shader;

pub use context::GpuContext;
use model::backend::{Backend, BackendInfo, DeviceSizing, Progress};
use model::case::Case;
use model::error::Error;
use model::metrics::{Metrics, finish};
pub use shader::Precision;

/// The GPU backend of the sweep engine.
pub struct GpuBackend {
    /// Device and kernels.
    pub ctx: GpuContext,
    /// Kernel precision.
    pub precision: Precision,
    /// Steps per dispatch.
    pub k_steps: u32,
    /// The largest of what the batches run so far used, and their slice counts summed.
    used: std::sync::Mutex<DeviceSizing>,
}

impl GpuBackend {
    /// Opens an adapter (by name substring) that can run `precision`.
    pub fn new(adapter: Option<&str>, precision: Precision) -> Result<Self, Error> {
        let ctx = GpuContext::new(adapter, precision == Precision::F64)?;
        let k_steps = ctx.default_k_steps();
        Ok(GpuBackend {
            ctx,
            precision,
            k_steps,
            used: Default::default(),
        })
    }

    /// Cases per chunk for a sweep whose largest case (ring, `x_A` history, delay line) is
    /// `largest`: one batch that fits the adapter's limits and the memory budget
    /// ([`ensemble::batch_capacity`]), at most the occupancy's `max_batch`.
    pub fn auto_chunk(&self, largest: ensemble::CaseSize) -> u64 {
        let cap = ensemble::batch_capacity(&self.ctx, self.precision, largest);
        cap.min(self.ctx.occupancy.max_batch).max(1)
    }

    /// Refuses (exit 2) a sweep whose largest case no batch can hold
    /// ([`ensemble::refuse_unfit`]): called before anything is written.
    pub fn refuse_unfit(&self, largest: ensemble::CaseSize) -> Result<(), Error> {
        ensemble::refuse_unfit(&self.ctx, self.precision, largest, 0)
    }
}

impl Backend for GpuBackend {
    fn info(&self) -> BackendInfo {
        let s = &self.ctx.summary;
        BackendInfo::new("gpu", self.precision.name(), &s.name, &s.device_type, 0)
    }

    fn run(&self, cases: &[Case], progress: Progress) -> Result<Vec<Metrics>, Error> {
        // batches within the memory budget and the adapter's limits
        // in order of expected work, so that the lanes of a SIMD group finish together; the
        // results go back to input order (each case's are independent of its neighbours)
        let order = ensemble::work_order(cases);
        let sorted: Vec<Case> = order.iter().map(|&i| cases[i].clone()).collect();
        let r = ensemble::run(&self.ctx, &sorted, self.precision, self.k_steps, None)?;
        let mut raw = vec![None; cases.len()];
        for (&i, m) in order.iter().zip(r.raw) {
            raw[i] = Some(m);
        }
        let out = cases
            .iter()
            .zip(raw)
            .map(|(c, m)| finish(c, &m.expect("every case ran")))
            .collect();
        let mut used = self.used.lock().expect("sizing");
        *used = used.merge(r.sizing);
        drop(used);
        progress(cases.len());
        Ok(out)
    }

    fn sizing(&self) -> Option<DeviceSizing> {
        Some(*self.used.lock().expect("sizing"))
    }
}

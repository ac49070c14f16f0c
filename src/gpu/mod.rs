//! The GPU path: one WGSL compute pipeline integrates a batch of cases, one invocation per
//! case, in slices of K steps per dispatch (`ensemble`), on an adapter picked by `context`.
//! `shader` assembles the kernel for f32 or f64 from `shaders/`; `layout` holds the host
//! twins of its structs.

pub mod context;
pub mod ensemble;
pub mod layout;
pub mod shader;

use crate::backend::{Backend, BackendInfo};
use crate::case::Case;
use crate::error::Error;
use crate::metrics::{Metrics, finish};
pub use context::GpuContext;
pub use shader::Precision;

/// The GPU backend of the sweep engine.
pub struct GpuBackend {
    /// Device and kernels.
    pub ctx: GpuContext,
    /// Kernel precision.
    pub precision: Precision,
    /// Steps per dispatch.
    pub k_steps: u32,
    /// Cases per submitted batch (progress granularity; limits split further).
    pub batch: usize,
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
            batch: 1 << 16,
        })
    }
}

impl Backend for GpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "gpu".into(),
            precision: self.precision.name().into(),
            adapter: self.ctx.summary.name.clone(),
            device_type: self.ctx.summary.device_type.clone(),
            threads: 0,
        }
    }

    fn run(
        &self,
        cases: &[Case],
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<Metrics>, Error> {
        let mut out = Vec::with_capacity(cases.len());
        for chunk in cases.chunks(self.batch.max(1)) {
            let r = ensemble::run(&self.ctx, chunk, self.precision, self.k_steps, None)?;
            out.extend(chunk.iter().zip(&r.raw).map(|(c, raw)| finish(c, raw)));
            progress(chunk.len());
        }
        Ok(out)
    }
}

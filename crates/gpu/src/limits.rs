//! The GPU path's low facts: workgroup sizes, batch budgets and [`Occupancy`] per adapter, the
//! trace row width and the settling scan's steps per dispatch. Read by the kernel source
//! (`shader`), the device set-up (`context`) and the batch runner (`ensemble`); imports neither.

/// Invocations per workgroup on a GPU unless the adapter allows fewer: the default of the
/// kernel's pipeline-overridable `WORKGROUP_SIZE` (the header's `override`), set per adapter
/// at pipeline creation from [`Occupancy::workgroup_size`].
pub const WORKGROUP_SIZE: u32 = 64;

/// Invocations per workgroup on a software adapter (lavapipe runs one workgroup on one host
/// thread, 8 lanes at a time: small groups spread a small chunk over all cores).
pub(crate) const SOFTWARE_WORKGROUP_SIZE: u32 = 8;

/// Device memory a batch's buffers may take together on a discrete GPU (bytes), unless
/// `--gpu-memory-mb` says otherwise. wgpu does not report an adapter's memory size; 2 GiB fits
/// every discrete GPU this targets.
pub(crate) const DISCRETE_BUDGET_BYTES: u64 = 2 << 30;

/// The same on integrated and virtual GPUs (they share host memory).
pub(crate) const INTEGRATED_BUDGET_BYTES: u64 = 512 << 20;

/// The same on software adapters (lavapipe: the "device" memory is the process's own).
pub(crate) const SOFTWARE_BUDGET_BYTES: u64 = 256 << 20;

/// Most cases in the default chunk on a hardware GPU: about what an H100 keeps resident
/// (132 SMs x 2048 threads).
pub(crate) const GPU_MAX_BATCH: u64 = 1 << 18;

/// Most cases in the default chunk on a software adapter: there small batches are as fast, use
/// less memory, and the host-side columns of one overlap the integration of the next
/// (docs/PERFORMANCE.md).
pub(crate) const SOFTWARE_MAX_BATCH: u64 = 256;

/// How the GPU path sizes its batches and workgroups, chosen per adapter
/// ([`Occupancy::for_adapter`]). Results do not depend on any of it (bitwise).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Occupancy {
    /// Invocations per workgroup (the kernel's `WORKGROUP_SIZE`).
    pub workgroup_size: u32,
    /// Bytes all buffers of one batch may take together.
    pub budget_bytes: u64,
    /// Most cases in the default chunk of a sweep (one batch; an explicit `--chunk` may be
    /// larger as long as it fits the adapter's buffers, as the batch runner checks).
    pub max_batch: u64,
}

impl Occupancy {
    /// The sizing for an adapter of `device_type` (wgpu's `DeviceType` as text) with `limits`.
    pub(crate) fn for_adapter(limits: &wgpu::Limits, device_type: &str) -> Self {
        let (wg, budget, max_batch) = match device_type {
            "Cpu" => (
                SOFTWARE_WORKGROUP_SIZE,
                SOFTWARE_BUDGET_BYTES,
                SOFTWARE_MAX_BATCH,
            ),
            "DiscreteGpu" => (WORKGROUP_SIZE, DISCRETE_BUDGET_BYTES, GPU_MAX_BATCH),
            _ => (WORKGROUP_SIZE, INTEGRATED_BUDGET_BYTES, GPU_MAX_BATCH),
        };
        Occupancy {
            workgroup_size: wg.min(max_workgroup_size(limits)).max(1),
            budget_bytes: budget,
            max_batch,
        }
    }
}

/// The largest workgroup the kernel may use under `limits` (x dimension, invocations).
pub fn max_workgroup_size(limits: &wgpu::Limits) -> u32 {
    limits
        .max_compute_workgroup_size_x
        .min(limits.max_compute_invocations_per_workgroup)
        .max(1)
}

/// Values of one trace row: `s`, `f_amb` and the coil currents (`TRACE_WIDTH` in the kernel
/// header).
pub const TRACE_WIDTH: usize = 16;

/// History steps one `settle_cases` invocation scans per dispatch (one loop back-edge each,
/// under lavapipe's 65535 per invocation).
pub(crate) const SETTLE_STEPS_PER_DISPATCH: u32 = 16_384;

//! Running a batch of cases on the GPU: upload, slices of K steps per dispatch, read back.
//!
//! The state lives in storage buffers between dispatches; only the per-case accumulators (and
//! the trace of a case that asks for one) come back. One integration pass: a step-scenario case
//! writes `x_A` of every step into its part of the `history` buffer (`real` a step), and once
//! the run has ended the host sets each settling case's band from its final mean (in f64, as
//! on the CPU) and `settle_cases` finds the last step outside it (see [`crate::metrics`]).
//! Batches beyond the adapter's buffer or dispatch limits are split.

use super::context::GpuContext;
use super::layout::{GpuDispatch, f32_layout, f64_layout};
use super::shader::Precision;
use crate::case::Case;
use crate::error::Error;
use crate::metrics::{RawMetrics, keeps_x_a_history};
use crate::physics::rotation::element_under;
use wgpu::util::DeviceExt;

/// Invocations per workgroup (the WGSL `@workgroup_size`, emitted into the kernel header).
pub const WORKGROUP_SIZE: u32 = 64;

/// Values of one trace row: `s`, `f_amb` and the coil currents (`TRACE_WIDTH` in the kernel
/// header).
pub const TRACE_WIDTH: usize = 16;

/// History steps one `settle_cases` invocation scans per dispatch (one loop back-edge each,
/// under lavapipe's 65535 per invocation).
pub const SETTLE_STEPS_PER_DISPATCH: u32 = 16_384;

/// A request for one case's trace.
#[derive(Debug, Clone, Copy)]
pub struct TraceRequest {
    /// Index of the case in the batch.
    pub case: usize,
    /// Every K-th step.
    pub every: u32,
}

/// The precision-specific side of the host: the Pod structs of one `layout` module.
trait Layout {
    type Case: bytemuck::Pod;
    type State: bytemuck::Pod;
    const REAL_BYTES: u64;
    fn case(
        c: &Case,
        ring_offset: u32,
        trace_every: u32,
        trace_offset: u32,
        history: (u32, u32),
        delay_offset: u32,
    ) -> Self::Case;
    fn initial(c: &Case) -> Self::State;
    fn set_band(s: &mut Self::State, centre: f64, band: f64);
    fn raw(s: &Self::State) -> Result<RawMetrics, Error>;
    fn hops(s: &Self::State) -> u32;
    fn widen(bytes: &[u8]) -> Vec<f64>;
}

macro_rules! impl_layout {
    ($marker:ident, $m:ident, $R:ty) => {
        struct $marker;
        impl Layout for $marker {
            type Case = $m::GpuCase;
            type State = $m::GpuState;
            const REAL_BYTES: u64 = std::mem::size_of::<$R>() as u64;
            fn case(
                c: &Case,
                ring_offset: u32,
                trace_every: u32,
                trace_offset: u32,
                history: (u32, u32),
                delay_offset: u32,
            ) -> Self::Case {
                $m::GpuCase::from_case(
                    c,
                    ring_offset,
                    trace_every,
                    trace_offset,
                    history,
                    delay_offset,
                )
            }
            fn initial(c: &Case) -> Self::State {
                $m::GpuState::initial(c)
            }
            fn set_band(s: &mut Self::State, centre: f64, band: f64) {
                s.set_band(centre, band)
            }
            fn raw(s: &Self::State) -> Result<RawMetrics, Error> {
                s.raw()
            }
            fn hops(s: &Self::State) -> u32 {
                s.hops
            }
            fn widen(bytes: &[u8]) -> Vec<f64> {
                bytemuck::cast_slice::<u8, $R>(bytes)
                    .iter()
                    .map(|v| *v as f64)
                    .collect()
            }
        }
    };
}

impl_layout!(F32, f32_layout, f32);
impl_layout!(F64, f64_layout, f64);

/// Trace rows of one case: `s`, `f_amb` and coil currents ([`TRACE_WIDTH`] values a row).
pub type Trace = Vec<[f64; TRACE_WIDTH]>;

/// The element strides (bytes) the host assumes for the kernel's storage buffers in precision
/// `p`: `cases` and `states` (one struct a case), `ring` (`(H, M)` a material element), `trace`
/// `history` and `delay` (one `real` a value). `tests/gpu_layout.rs` checks them against the
/// shader.
pub fn buffer_strides(p: Precision) -> [(&'static str, u64); 6] {
    fn of<L: Layout>() -> [(&'static str, u64); 6] {
        [
            ("cases", std::mem::size_of::<L::Case>() as u64),
            ("states", std::mem::size_of::<L::State>() as u64),
            ("ring", 2 * L::REAL_BYTES),
            ("trace", L::REAL_BYTES),
            ("history", L::REAL_BYTES),
            ("delay", L::REAL_BYTES),
        ]
    }
    match p {
        Precision::F32 => of::<F32>(),
        Precision::F64 => of::<F64>(),
    }
}

/// Result of a batch.
pub struct BatchResult {
    /// Accumulators per case, in input order.
    pub raw: Vec<RawMetrics>,
    /// The requested trace: rows of [`TRACE_WIDTH`] values (`s`, `f_amb`, coil currents), one per
    /// `every` steps from step 0, as far as the case ran.
    pub trace: Option<Trace>,
}

/// Runs `cases` in precision `p` with `k_steps` steps per dispatch.
pub fn run(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    trace: Option<TraceRequest>,
) -> Result<BatchResult, Error> {
    match p {
        Precision::F32 => run_layout::<F32>(ctx, cases, p, k_steps.max(1), trace),
        Precision::F64 => run_layout::<F64>(ctx, cases, p, k_steps.max(1), trace),
    }
}

/// Largest number of cases in one batch under the device's limits.
fn batch_capacity<L: Layout>(ctx: &GpuContext, cases: &[Case]) -> usize {
    let max_binding = ctx
        .limits
        .max_storage_buffer_binding_size
        .min(ctx.limits.max_buffer_size);
    let max_cells = cases.iter().map(|c| c.n_cells as u64).max().unwrap_or(4);
    let max_history = cases
        .iter()
        .map(|c| history_len(c) as u64)
        .max()
        .unwrap_or(0);
    let per_case = [
        std::mem::size_of::<L::Case>() as u64,
        std::mem::size_of::<L::State>() as u64,
        2 * max_cells * 2 * L::REAL_BYTES,
        (max_history * L::REAL_BYTES).max(1),
        (4 * cases
            .iter()
            .map(|c| c.chain.n_delay as u64)
            .max()
            .unwrap_or(0)
            * L::REAL_BYTES)
            .max(1),
    ];
    let by_memory = per_case.iter().map(|b| max_binding / b).min().unwrap_or(1);
    let by_dispatch =
        ctx.limits.max_compute_workgroups_per_dimension as u64 * WORKGROUP_SIZE as u64;
    by_memory.min(by_dispatch).clamp(1, 1 << 20) as usize
}

fn run_layout<L: Layout>(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    trace: Option<TraceRequest>,
) -> Result<BatchResult, Error> {
    let cap = batch_capacity::<L>(ctx, cases);
    let mut raw = Vec::with_capacity(cases.len());
    let mut trace_out = None;
    for (b, chunk) in cases.chunks(cap).enumerate() {
        let tr = trace.filter(|t| t.case / cap == b).map(|t| TraceRequest {
            case: t.case % cap,
            ..t
        });
        let (r, t) = run_batch::<L>(ctx, chunk, p, k_steps, tr)?;
        raw.extend(r);
        if t.is_some() {
            trace_out = t;
        }
    }
    Ok(BatchResult {
        raw,
        trace: trace_out,
    })
}

/// Steps of `c` kept in the x_A history buffer.
fn history_len(c: &Case) -> u32 {
    if keeps_x_a_history(c) { c.n_steps } else { 0 }
}

struct Buffers {
    states: wgpu::Buffer,
    ring: wgpu::Buffer,
    trace: wgpu::Buffer,
    dispatch: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

fn run_batch<L: Layout>(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    trace: Option<TraceRequest>,
) -> Result<(Vec<RawMetrics>, Option<Trace>), Error> {
    let kernels = ctx.pipeline(p)?;
    let dev = &ctx.device;
    let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let (mut ring_len, mut history_total, mut delay_total) = (0u64, 0u64, 0u64);
    let mut gpu_cases = Vec::with_capacity(cases.len());
    let mut ring_offsets = Vec::with_capacity(cases.len());
    let trace_rows = trace
        .map(|t| cases[t.case].n_steps.div_ceil(t.every))
        .unwrap_or(0);
    for (i, c) in cases.iter().enumerate() {
        let (every, offset) = match trace {
            Some(t) if t.case == i => (t.every, 0),
            _ => (0, 0),
        };
        let history = (history_total as u32, history_len(c));
        gpu_cases.push(L::case(
            c,
            ring_len as u32,
            every,
            offset,
            history,
            delay_total as u32,
        ));
        delay_total += 4 * c.chain.n_delay as u64;
        ring_offsets.push(ring_len as usize);
        ring_len += 2 * c.n_cells as u64;
        history_total += history.1 as u64;
    }
    let storage =
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    let case_buf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("cases"),
        contents: bytemuck::cast_slice(&gpu_cases),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
    });
    let initial: Vec<L::State> = cases.iter().map(L::initial).collect();
    let state_buf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("states"),
        contents: bytemuck::cast_slice(&initial),
        usage: storage,
    });
    // wgpu zero-initialises new buffers: the virgin material state (H, M) = (0, 0)
    let ring_buf = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ring"),
        size: ring_len * 2 * L::REAL_BYTES,
        usage: storage,
        mapped_at_creation: false,
    });
    let trace_buf = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("trace"),
        size: (trace_rows as u64 * TRACE_WIDTH as u64).max(1) * L::REAL_BYTES,
        usage: storage,
        mapped_at_creation: false,
    });
    let history_buf = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("x_a history"),
        size: history_total.max(1) * L::REAL_BYTES,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    // the delay lines (MODEL.md §3b), 4 n_d values a case, zero-initialised (no input yet)
    let delay_buf = dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some("delay lines"),
        size: delay_total.max(1) * L::REAL_BYTES,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let dispatch = GpuDispatch {
        n_cases: cases.len() as u32,
        k_steps,
        first_step: 0,
        _pad1: 0,
    };
    let dispatch_buf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("dispatch"),
        contents: bytemuck::bytes_of(&dispatch),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ensemble"),
        layout: &kernels.layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: case_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: state_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: ring_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: trace_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: dispatch_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: history_buf.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: delay_buf.as_entire_binding(),
            },
        ],
    });
    let bufs = Buffers {
        states: state_buf,
        ring: ring_buf,
        trace: trace_buf,
        dispatch: dispatch_buf,
        bind,
    };
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::Gpu(format!("buffer set-up: {e}")));
    }
    let max_steps = cases.iter().map(|c| c.n_steps).max().unwrap_or(0);
    let n_cases = cases.len() as u32;

    // the one integration pass
    advance(
        ctx,
        &kernels.step,
        &bufs,
        n_cases,
        max_steps,
        k_steps,
        false,
    )?;
    let mut states: Vec<L::State> = read_back(ctx, &bufs.states)?;
    let mut raw: Vec<RawMetrics> = states.iter().map(L::raw).collect::<Result<_, _>>()?;
    refuse_cut_short(ctx, &raw, k_steps)?;
    // Fig. 13: the final material state of bearing A's +x and -x magnets
    let ring = L::widen(&read_bytes(ctx, &bufs.ring)?);
    for (i, (r, c)) in raw.iter_mut().zip(cases).enumerate() {
        for (k, p) in [0u32, 2].into_iter().enumerate() {
            let e = ring_offsets[i] + element_under(p, L::hops(&states[i]), c.n_cells) as usize;
            r.fig13_final[k] = crate::physics::material::MaterialPoint {
                h: ring[2 * e],
                m: ring[2 * e + 1],
            };
        }
    }
    let trace_out = match trace {
        Some(t) => {
            let v = L::widen(&read_bytes(ctx, &bufs.trace)?);
            // steps that completed all six stages
            let ran = raw[t.case].current_steps;
            let rows = (ran.div_ceil(t.every) as usize).min(v.len() / TRACE_WIDTH);
            Some(
                (0..rows)
                    .map(|r| std::array::from_fn(|j| v[TRACE_WIDTH * r + j]))
                    .collect(),
            )
        }
        None => None,
    };

    // the settling step of the cases that need it, from their x_A history
    let mut any = false;
    for ((c, r), s) in cases.iter().zip(&raw).zip(states.iter_mut()) {
        if r.needs_settling(c) {
            let (centre, band) = r.settling_band();
            L::set_band(s, centre, band);
            any = true;
        }
    }
    if any {
        ctx.queue
            .write_buffer(&bufs.states, 0, bytemuck::cast_slice(&states));
        let steps = SETTLE_STEPS_PER_DISPATCH;
        advance(ctx, &kernels.settle, &bufs, n_cases, max_steps, steps, true)?;
        let settled: Vec<L::State> = read_back(ctx, &bufs.states)?;
        let settled_raw: Vec<RawMetrics> = settled.iter().map(L::raw).collect::<Result<_, _>>()?;
        refuse_cut_short(ctx, &settled_raw, steps)?;
        for (r, s) in raw.iter_mut().zip(&settled_raw) {
            r.last_exceed_step = s.last_exceed_step;
            r.settle_center = s.settle_center;
            r.settle_band = s.settle_band;
        }
    }
    Ok((raw, trace_out))
}

/// Refuses results of a slice that the adapter cut short (see `GpuContext::default_k_steps`).
fn refuse_cut_short(ctx: &GpuContext, raw: &[RawMetrics], k_steps: u32) -> Result<(), Error> {
    let cut = raw
        .iter()
        .filter(|r| r.status == crate::metrics::Status::LoopLimit)
        .count();
    if cut > 0 {
        return Err(Error::Gpu(format!(
            "{cut} case(s) were cut short by {}'s loop limit with {k_steps} steps per dispatch; use fewer steps per dispatch (--k-steps)",
            ctx.summary.name
        )));
    }
    Ok(())
}

/// Dispatches slices of `k_steps` until every case has run `max_steps` steps (or stopped).
/// `scan` (the settling scan) sets each slice's `first_step` (`k_steps` apart), one slice per
/// submission; the step kernel keeps its own position per case.
fn advance(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    bufs: &Buffers,
    n_cases: u32,
    max_steps: u32,
    k_steps: u32,
    scan: bool,
) -> Result<(), Error> {
    let groups = n_cases.div_ceil(WORKGROUP_SIZE);
    let slices = max_steps.div_ceil(k_steps);
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    // several slices per submission keep the queue fed; waiting after each group bounds the
    // work in flight
    let per_submit: u32 = if scan { 1 } else { 8 };
    let mut done = 0;
    while done < slices {
        if scan {
            let d = GpuDispatch {
                n_cases,
                k_steps,
                first_step: done * k_steps,
                _pad1: 0,
            };
            ctx.queue
                .write_buffer(&bufs.dispatch, 0, bytemuck::bytes_of(&d));
        }
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        let n = per_submit.min(slices - done);
        for _ in 0..n {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &bufs.bind, &[]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        ctx.queue.submit([enc.finish()]);
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu(format!("poll: {e}")))?;
        done += n;
    }
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(Error::Gpu(format!("dispatch: {e}")));
    }
    Ok(())
}

fn read_bytes(ctx: &GpuContext, src: &wgpu::Buffer) -> Result<Vec<u8>, Error> {
    let size = src.size();
    let staging = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read-back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
    ctx.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(format!("poll: {e}")))?;
    rx.recv()
        .map_err(|e| Error::Gpu(format!("map: {e}")))?
        .map_err(|e| Error::Gpu(format!("map: {e}")))?;
    let view = staging
        .get_mapped_range(..)
        .map_err(|e| Error::Gpu(format!("mapped range: {e:?}")))?;
    let out = view.to_vec();
    drop(view);
    staging.unmap();
    Ok(out)
}

fn read_back<T: bytemuck::Pod>(ctx: &GpuContext, src: &wgpu::Buffer) -> Result<Vec<T>, Error> {
    Ok(bytemuck::pod_collect_to_vec(&read_bytes(ctx, src)?))
}

//! Running a batch of cases on the GPU: upload, slices of K steps per dispatch, read back.
//!
//! The state lives in storage buffers between dispatches; only the per-case accumulators (and
//! the trace of a case that asks for one) come back. One integration pass: a step-scenario case
//! writes `x_A` of every step into its part of the `history` buffer (`real` a step), and once
//! the run has ended the host sets each settling case's band from its final mean (in f64, as
//! on the CPU) and `settle_cases` finds the last step outside it (see [`model::metrics`]).
//! Batches beyond the adapter's buffer or dispatch limits are split.
//!
//! Early stop: the step kernel counts the cases still running after a slice (`running`,
//! binding 7); the host reads that count every [`STEP_SLICES_PER_CHECK`] slices and dispatches
//! no more once it is 0 (every case touched down, diverged or reached its last step). The slices
//! skipped would have left every state unchanged, so results are bitwise those of a full run.
//!
//! Loop limit: each check starts by saving the step state (states, rings, delay lines) on the
//! device; a check in which an adapter's loop limit cut an invocation short (`cut`, binding 8)
//! is undone and run again with half the steps per dispatch (`advance`), the settling scan
//! likewise (`settle`), so results are bitwise those of an uncut run (docs/RELIABILITY.md,
//! guarantee 15).

use crate::context::GpuContext;
use crate::layout::{GpuDispatch, f32_layout, f64_layout};
use crate::limits::TRACE_WIDTH;
use crate::shader::Precision;
use model::case::Case;
use model::error::Error;
use model::metrics::{RawMetrics, keeps_x_a_history, whirl_window_start};
use model::physics::rotation::element_under;
use std::sync::atomic::Ordering;
use wgpu::util::DeviceExt;

/// A request for one case's trace.
#[derive(Debug, Clone, Copy)]
pub struct TraceRequest {
    /// Index of the case in the batch.
    pub case: usize,
    /// Every K-th step.
    pub every: u32,
}

/// Where a case's data lies in the batch's shared buffers (the arguments of
/// `GpuCase::from_case` after the case).
struct Placement {
    ring_offset: u32,
    trace_every: u32,
    trace_offset: u32,
    /// `(offset, length)` in the x_A history buffer.
    history: (u32, u32),
    delay_offset: u32,
    /// The step at which the kernel keeps the whirl angle (MODEL.md §11), when not the start of
    /// a full run's window ([`whirl_windows`]).
    whirl_n0: Option<u32>,
}

/// The precision-specific side of the host: the Pod structs of one `layout` module.
trait Layout {
    type Case: bytemuck::Pod;
    type State: bytemuck::Pod;
    const REAL_BYTES: u64;
    /// The precision the layout is of.
    const PRECISION: Precision;
    fn case(c: &Case, at: Placement) -> Self::Case;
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
            const PRECISION: Precision = Precision::$marker;
            fn case(c: &Case, at: Placement) -> Self::Case {
                let mut g = $m::GpuCase::from_case(
                    c,
                    at.ring_offset,
                    at.trace_every,
                    at.trace_offset,
                    at.history,
                    at.delay_offset,
                );
                if let Some(n0) = at.whirl_n0 {
                    g.whirl_n0 = n0;
                }
                g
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
    /// How the cases were laid out on the device, and the step slices run.
    pub sizing: model::backend::DeviceSizing,
}

/// Runs `cases` in precision `p` with `k_steps` steps per dispatch.
pub fn run(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    trace: Option<TraceRequest>,
) -> Result<BatchResult, Error> {
    for c in cases {
        c.control.check_prepared()?;
        if !c.control.anti_windup {
            return Err(Error::Input(
                "a case with the anti-windup rule switched off (a CPU-only test setting) cannot run on the GPU".into(),
            ));
        }
    }
    match p {
        Precision::F32 => run_layout::<F32>(ctx, cases, k_steps.max(1), trace),
        Precision::F64 => run_layout::<F64>(ctx, cases, k_steps.max(1), trace),
    }
}

/// What sizes a case on the device: its ring, its `x_A` history and its delay line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseSize {
    /// Material ring elements per bearing (`n_cells`).
    pub n_cells: u32,
    /// Steps of `x_A` history (step scenario; 0 otherwise).
    pub history_steps: u32,
    /// Delay steps `n_d` (MODEL.md §3b; the delay line holds `4 n_d` values).
    pub n_delay: u32,
    /// Backup bearings on (MODEL.md §11). They take no buffer of their own (the kernel keeps
    /// the whirl angle at one step, [`whirl_windows`]); kept for the sizing's callers.
    pub backup: bool,
}

impl CaseSize {
    /// Nothing: the start of a running [`CaseSize::max`].
    pub const NONE: CaseSize = CaseSize {
        n_cells: 0,
        history_steps: 0,
        n_delay: 0,
        backup: false,
    };

    /// The size of case `c`.
    pub fn of(c: &Case) -> Self {
        CaseSize {
            n_cells: c.n_cells,
            history_steps: history_len(c),
            n_delay: c.chain.n_delay,
            backup: c.backup.on,
        }
    }

    /// The larger of each part (a batch sized by the result holds either case).
    pub fn max(self, o: CaseSize) -> Self {
        CaseSize {
            n_cells: self.n_cells.max(o.n_cells),
            history_steps: self.history_steps.max(o.history_steps),
            n_delay: self.n_delay.max(o.n_delay),
            backup: self.backup || o.backup,
        }
    }
}

/// Device memory of one case, by buffer (bytes): the `cases`, `states`, `ring`, `history` and
/// `delay` buffers of the kernel and the saved copy of `states`, `ring` and `delay` (the trace
/// buffer holds one case's rows and is not per case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseBytes {
    /// `GpuCase` (parameters).
    pub case: u64,
    /// `GpuState` (state and accumulators).
    pub state: u64,
    /// The two rings of `n_cells` material elements `(H, M)`.
    pub ring: u64,
    /// The `x_A` history, one `real` a step (step scenario only).
    pub history: u64,
    /// The delay line, `4 n_d` `real`s (MODEL.md §3b; 0 without a delay).
    pub delay: u64,
    /// The copy of state, rings and delay line saved at each check, from which slices that a
    /// loop limit cut short are rerun (`state + ring + delay`).
    pub saved: u64,
}

impl CaseBytes {
    /// All buffers together.
    pub fn total(&self) -> u64 {
        self.case + self.state + self.ring + self.history + self.delay + self.saved
    }
}

/// The device memory of a case of `size` in precision `p`.
pub fn case_bytes(p: Precision, size: CaseSize) -> CaseBytes {
    fn of<L: Layout>(z: CaseSize) -> CaseBytes {
        let state = std::mem::size_of::<L::State>() as u64;
        let ring = 2 * z.n_cells as u64 * 2 * L::REAL_BYTES;
        let delay = 4 * z.n_delay as u64 * L::REAL_BYTES;
        CaseBytes {
            case: std::mem::size_of::<L::Case>() as u64,
            state,
            ring,
            history: z.history_steps as u64 * L::REAL_BYTES,
            delay,
            saved: state + ring + delay,
        }
    }
    match p {
        Precision::F32 => of::<F32>(size),
        Precision::F64 => of::<F64>(size),
    }
}

/// The largest ring, history and delay line of `cases`, part by part: what sizes a batch.
pub fn largest_case(cases: &[Case]) -> CaseSize {
    cases
        .iter()
        .map(CaseSize::of)
        .fold(CaseSize::NONE, CaseSize::max)
}

/// Most cases of `size` in one batch of precision `p` on `ctx`: every buffer within the
/// adapter's `max_storage_buffer_binding_size` and `max_buffer_size`, all of them together
/// within the occupancy's memory budget, the workgroups of one dispatch within
/// `max_compute_workgroups_per_dimension`, the kernel's `u32` element offsets (ring, history,
/// delay) within range. At least 1 (a single case beyond the limits is refused first by
/// [`refuse_unfit`]).
pub fn batch_capacity(ctx: &GpuContext, p: Precision, size: CaseSize) -> u64 {
    let bytes = case_bytes(p, size);
    let occ = &ctx.occupancy;
    let max_binding = max_binding(ctx);
    let by_binding = [
        bytes.case,
        bytes.state,
        bytes.ring,
        bytes.history,
        bytes.delay,
    ]
    .iter()
    .map(|b| max_binding / b.max(&1))
    .min()
    .unwrap_or(1);
    let by_budget = occ.budget_bytes / bytes.total().max(1);
    let by_dispatch =
        ctx.limits.max_compute_workgroups_per_dimension as u64 * occ.workgroup_size as u64;
    let elements = (size.history_steps as u64)
        .max(2 * size.n_cells as u64)
        .max(4 * size.n_delay as u64)
        .max(1);
    let by_offsets = u32::MAX as u64 / elements;
    by_binding
        .min(by_budget)
        .min(by_dispatch)
        .min(by_offsets)
        .max(1)
}

/// The largest buffer binding the adapter allows (bytes).
fn max_binding(ctx: &GpuContext) -> u64 {
    ctx.limits
        .max_storage_buffer_binding_size
        .min(ctx.limits.max_buffer_size)
}

/// Refuses (bad input, exit 2) a case of `size` in precision `p` that no batch on `ctx` can
/// hold: one of its buffers beyond the adapter's largest binding, or all of them together
/// beyond the memory budget (`--gpu-memory-mb`); also a trace of `trace_rows` rows beyond
/// the largest binding. Called before a sweep or `simulate` writes anything, and by [`run`].
pub fn refuse_unfit(
    ctx: &GpuContext,
    p: Precision,
    size: CaseSize,
    trace_rows: u64,
) -> Result<(), Error> {
    let bytes = case_bytes(p, size);
    let real = match p {
        Precision::F32 => F32::REAL_BYTES,
        Precision::F64 => F64::REAL_BYTES,
    };
    let max = max_binding(ctx);
    let name = &ctx.summary.name;
    let limit = format!(
        "{name}'s largest buffer binding ({max} B: max_storage_buffer_binding_size {}, max_buffer_size {})",
        ctx.limits.max_storage_buffer_binding_size, ctx.limits.max_buffer_size
    );
    let cpu = "or run on the CPU (--backend cpu)";
    if bytes.history > max {
        return Err(Error::Input(format!(
            "GPU: a step case's x_A history of {} steps takes {} B ({real} B a step, {}), beyond {limit}: at most {} steps fit; use a shorter t_end_s or a larger dt_s, {cpu}",
            size.history_steps,
            bytes.history,
            p.name(),
            max / real
        )));
    }
    for (what, b) in [
        ("parameters", bytes.case),
        ("state", bytes.state),
        ("material rings", bytes.ring),
        ("delay line", bytes.delay),
    ] {
        if b > max {
            return Err(Error::Input(format!(
                "GPU: a case's {what} take {b} B, beyond {limit}; {cpu}"
            )));
        }
    }
    let trace = trace_rows * TRACE_WIDTH as u64 * real;
    if trace > max {
        return Err(Error::Input(format!(
            "GPU: the trace of {trace_rows} rows takes {trace} B ({} B a row), beyond {limit}: at most {} rows fit; use a larger --every or a shorter t_end_s, {cpu}",
            TRACE_WIDTH as u64 * real,
            max / (TRACE_WIDTH as u64 * real)
        )));
    }
    let (total, budget) = (bytes.total(), ctx.occupancy.budget_bytes);
    if total > budget {
        return Err(Error::Input(format!(
            "GPU: the memory budget of a batch (--gpu-memory-mb, here {} MiB = {budget} B) is below one case ({total} B: {} B of x_A history, {} B of rings, {} B of delay line, {} B of parameters and state, {} B saved for reruns); give at least --gpu-memory-mb {}, use a shorter t_end_s or a larger dt_s, {cpu}",
            budget as f64 / (1u64 << 20) as f64,
            bytes.history,
            bytes.ring,
            bytes.delay,
            bytes.case + bytes.state,
            bytes.saved,
            total.div_ceil(1 << 20)
        )));
    }
    Ok(())
}

/// [`run`] in the precision of layout `L`.
fn run_layout<L: Layout>(
    ctx: &GpuContext,
    cases: &[Case],
    k_steps: u32,
    trace: Option<TraceRequest>,
) -> Result<BatchResult, Error> {
    let p = L::PRECISION;
    let size = largest_case(cases);
    let trace_rows = trace
        .and_then(|t| {
            cases
                .get(t.case)
                .map(|c| c.n_steps.div_ceil(t.every) as u64)
        })
        .unwrap_or(0);
    refuse_unfit(ctx, p, size, trace_rows)?;
    let cap = batch_capacity(ctx, p, size) as usize;
    let mut raw = Vec::with_capacity(cases.len());
    let mut trace_out = None;
    let mut sizing = model::backend::DeviceSizing {
        workgroup_size: ctx.occupancy.workgroup_size,
        batch: cap.min(cases.len()) as u64,
        bytes_per_case: case_bytes(p, size).total(),
        ..Default::default()
    };
    for (b, chunk) in cases.chunks(cap).enumerate() {
        let tr = trace.filter(|t| t.case / cap == b).map(|t| TraceRequest {
            case: t.case % cap,
            ..t
        });
        let (mut r, t, s) = run_batch::<L>(ctx, chunk, p, k_steps, tr, &[])?;
        let w = whirl_windows::<L>(ctx, chunk, p, k_steps, &mut r)?;
        sizing.slices_run += w.run;
        sizing.slices_planned += w.planned;
        raw.extend(r);
        if t.is_some() {
            trace_out = t;
        }
        sizing.slices_run += s.run;
        sizing.slices_planned += s.planned;
        sizing.slices_rerun += s.rerun;
        sizing.settle_reruns += s.settle_reruns;
        sizing.k_steps = s.k;
    }
    Ok(BatchResult {
        raw,
        trace: trace_out,
        sizing,
    })
}

/// The order in which a sweep's cases go to the GPU (indices into `cases`): by expected work
/// per step (issue 9 item 4), so that neighbouring lanes of one SIMD group (8 on lavapipe, 32
/// on NVIDIA) wait less for each other's solves: material (linear before Jiles–Atherton),
/// rotation speed (spinning takes more sub-steps), then force, P and D (operating point,
/// Newton work, touchdown), ties in input order. On lavapipe this saves about 7-11% of the
/// CPU time of a shuffled step sweep and nothing measurable on a grid (docs/PERFORMANCE-GPU.md).
/// Results do not depend on it: each case's are bitwise those it has in any order.
pub fn work_order(cases: &[Case]) -> Vec<usize> {
    let key = |c: &Case| {
        let ja = c.material_kind == model::case::MaterialKind::Ja;
        (
            ja,
            [c.omega, c.force_n, c.ctrl.p_a_per_m, c.ctrl.d_as_per_m],
        )
    };
    let mut idx: Vec<usize> = (0..cases.len()).collect();
    idx.sort_by(|&a, &b| {
        let (ka, kb) = (key(&cases[a]), key(&cases[b]));
        ka.0.cmp(&kb.0).then_with(|| {
            ka.1.iter()
                .zip(&kb.1)
                .map(|(x, y)| x.total_cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    idx
}

/// The whirl window of MODEL.md §11 (the last 20% of the steps run, from step
/// `floor(0.8 (S - 1))`) of the backup cases of a batch, exactly as on the CPU without a
/// per-step history: the kernel keeps the whirl angle at step `GpuCase::whirl_n0`, the start
/// of a full run's window. A case that stopped earlier (pole touchdown, or non-finite) ran
/// fewer steps S, so those cases run once more, alone, with `whirl_n0` their own window's
/// start; a case's steps are bitwise the same in any batch, so the rerun stops at the same S
/// (checked) and only its `whirl_turn` is taken. Sets `whirl_steps` of every backup case;
/// returns the step slices of the rerun.
fn whirl_windows<L: Layout>(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    raw: &mut [RawMetrics],
) -> Result<Slices, Error> {
    let mut again = Vec::new();
    for (i, (c, r)) in cases.iter().zip(raw.iter_mut()).enumerate() {
        if !c.backup.on || r.steps < 2 {
            r.whirl_turn = 0.0;
            continue;
        }
        let n0 = whirl_window_start(r.steps);
        if n0 == whirl_window_start(c.n_steps) {
            r.whirl_steps = r.steps - 1 - n0;
        } else {
            again.push(i);
        }
    }
    if again.is_empty() {
        return Ok(Slices::default());
    }
    let sub: Vec<Case> = again.iter().map(|&i| cases[i].clone()).collect();
    let n0: Vec<u32> = again
        .iter()
        .map(|&i| whirl_window_start(raw[i].steps))
        .collect();
    let (r2, _, s) = run_batch::<L>(ctx, &sub, p, k_steps, None, &n0)?;
    for ((&i, r), n0) in again.iter().zip(&r2).zip(&n0) {
        if r.steps != raw[i].steps || r.status != raw[i].status {
            return Err(Error::Gpu(format!(
                "the rerun of case {i} for its whirl window stopped after {} steps ({:?}), the first run after {} ({:?})",
                r.steps, r.status, raw[i].steps, raw[i].status
            )));
        }
        raw[i].whirl_turn = r.whirl_turn;
        raw[i].whirl_steps = raw[i].steps - 1 - n0;
    }
    Ok(s)
}

/// Steps of `c` kept in the x_A history buffer.
fn history_len(c: &Case) -> u32 {
    if keeps_x_a_history(c) { c.n_steps } else { 0 }
}

/// The buffers of one batch, in binding order (`shaders/step.wgsl` bindings 0-8), and their
/// bind group. The host never reads or writes `_cases` and `_history` after the upload (the
/// kernel reads the parameters and keeps the `x_A` history itself); they are held here with
/// the others for the batch's lifetime.
struct Buffers {
    _cases: wgpu::Buffer,
    states: wgpu::Buffer,
    ring: wgpu::Buffer,
    trace: wgpu::Buffer,
    dispatch: wgpu::Buffer,
    _history: wgpu::Buffer,
    delay: wgpu::Buffer,
    /// Cases still running after the last slice of a check (binding 7) and invocations cut
    /// short by a loop limit since the last saved state (binding 8, `cut`), one `u32` each;
    /// where the host reads both back; the saved state.
    counters: Counters,
    bind: wgpu::BindGroup,
}

/// The two counters of the kernel, where the host reads them, and the state saved at each
/// check to rerun the slices after it (docs/RELIABILITY.md, guarantee 15).
struct Counters {
    running: wgpu::Buffer,
    cut: wgpu::Buffer,
    /// `running` then `cut` (8 bytes, `MAP_READ`).
    read: wgpu::Buffer,
    /// Copies of `states`, `ring` and `delay`: everything a step slice changes that a rerun
    /// starts from (the `x_A` history and trace rows are written at step-indexed positions and
    /// rewritten alike by the rerun).
    saved: [wgpu::Buffer; 3],
}

impl Counters {
    fn new(
        dev: &wgpu::Device,
        states: &wgpu::Buffer,
        ring: &wgpu::Buffer,
        delay: &wgpu::Buffer,
    ) -> Self {
        let buffer = |label, size, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST;
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        Counters {
            running: buffer("running", 4, storage),
            cut: buffer("cut", 4, storage),
            read: buffer(
                "counters read-back",
                8,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            saved: [
                buffer("saved states", states.size(), copy),
                buffer("saved ring", ring.size(), copy),
                buffer("saved delay lines", delay.size(), copy),
            ],
        }
    }
}

impl Buffers {
    /// The buffers a step slice changes, each with its saved copy.
    fn saved_pairs(&self) -> [(&wgpu::Buffer, &wgpu::Buffer); 3] {
        let s = &self.counters.saved;
        [
            (&self.states, &s[0]),
            (&self.ring, &s[1]),
            (&self.delay, &s[2]),
        ]
    }

    /// Records the copy of the step state into the saved buffers (`restore: false`) or back.
    fn copy_state(&self, enc: &mut wgpu::CommandEncoder, restore: bool) {
        for (live, saved) in self.saved_pairs() {
            let (from, to) = if restore {
                (saved, live)
            } else {
                (live, saved)
            };
            enc.copy_buffer_to_buffer(from, 0, to, 0, live.size());
        }
    }

    /// Sets the steps per dispatch (and the settling scan's first step) of the next slices.
    fn set_dispatch(&self, ctx: &GpuContext, n_cases: u32, k_steps: u32, first_step: u32) {
        let d = GpuDispatch {
            n_cases,
            k_steps,
            first_step,
            _pad1: 0,
        };
        ctx.queue
            .write_buffer(&self.dispatch, 0, bytemuck::bytes_of(&d));
    }
}

/// The bind group of `buffers` (bindings 0-8, in order).
fn bind_group(
    dev: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    buffers: [&wgpu::Buffer; 9],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: i as u32,
            resource: b.as_entire_binding(),
        })
        .collect();
    dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("ensemble"),
        layout,
        entries: &entries,
    })
}

/// Creates the buffers of a batch: parameters with their ring, trace, history and delay-line
/// offsets, initial states, the zeroed rings (the virgin material state), trace, history and
/// delay lines, the counters and the saved state; and each case's first ring element.
fn upload<L: Layout>(
    ctx: &GpuContext,
    layout: &wgpu::BindGroupLayout,
    cases: &[Case],
    k_steps: u32,
    trace: Option<TraceRequest>,
    whirl_n0: &[u32],
) -> Result<(Buffers, Vec<usize>), Error> {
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
        let at = Placement {
            ring_offset: ring_len as u32,
            trace_every: every,
            trace_offset: offset,
            history,
            delay_offset: delay_total as u32,
            whirl_n0: whirl_n0.get(i).copied(),
        };
        gpu_cases.push(L::case(c, at));
        delay_total += 4 * c.chain.n_delay as u64;
        ring_offsets.push(ring_len as usize);
        ring_len += 2 * c.n_cells as u64;
        history_total += history.1 as u64;
    }
    let storage =
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    let init = |label, contents: &[u8], usage| {
        dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    // wgpu zero-initialises new buffers: the virgin material state (H, M) = (0, 0)
    let zeroed = |label, reals: u64, usage| {
        dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: reals.max(1) * L::REAL_BYTES,
            usage,
            mapped_at_creation: false,
        })
    };
    let initial: Vec<L::State> = cases.iter().map(L::initial).collect();
    let dispatch = GpuDispatch {
        n_cases: cases.len() as u32,
        k_steps,
        first_step: 0,
        _pad1: 0,
    };
    let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
    let cases_usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
    let trace_reals = trace_rows as u64 * TRACE_WIDTH as u64;
    let (cases, states) = (
        init("cases", bytemuck::cast_slice(&gpu_cases), cases_usage),
        init("states", bytemuck::cast_slice(&initial), storage),
    );
    let (ring, trace) = (
        zeroed("ring", ring_len * 2, storage),
        zeroed("trace", trace_reals, storage),
    );
    let dispatch = init("dispatch", bytemuck::bytes_of(&dispatch), uniform);
    let history = zeroed("x_a history", history_total, wgpu::BufferUsages::STORAGE);
    // the delay lines (MODEL.md §3b), 4 n_d values a case, zero-initialised (no input yet)
    let delay = zeroed("delay lines", delay_total, storage);
    let counters = Counters::new(dev, &states, &ring, &delay);
    let bind = bind_group(
        dev,
        layout,
        [
            &cases,
            &states,
            &ring,
            &trace,
            &dispatch,
            &history,
            &delay,
            &counters.running,
            &counters.cut,
        ],
    );
    pop_scope(scope, "buffer set-up")?;
    let bufs = Buffers {
        _cases: cases,
        states,
        ring,
        trace,
        dispatch,
        _history: history,
        delay,
        counters,
        bind,
    };
    Ok((bufs, ring_offsets))
}

/// How the step slices of a batch went.
#[derive(Debug, Clone, Copy, Default)]
struct Slices {
    /// Steps per dispatch at the end (after any halving).
    k: u32,
    /// Step slices whose results were kept.
    run: u64,
    /// The slices the batch takes without its early stop.
    planned: u64,
    /// Step slices dispatched again after a loop limit cut one short.
    rerun: u64,
    /// Settling scans run again after a loop limit cut one short.
    settle_reruns: u64,
}

/// The results of one batch: accumulators, the requested trace, and its step slices.
type BatchOut = (Vec<RawMetrics>, Option<Trace>, Slices);

/// Runs one batch; `whirl_n0`: per case the step at which the kernel keeps the whirl angle
/// (empty: each case's full-run window start).
fn run_batch<L: Layout>(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k_steps: u32,
    trace: Option<TraceRequest>,
    whirl_n0: &[u32],
) -> Result<BatchOut, Error> {
    let kernels = ctx.pipeline(p)?;
    // a batch starts from the size that fitted the adapter's loop limit so far
    let k_steps = ctx.loop_fit.step_k(k_steps);
    let (bufs, ring_offsets) = upload::<L>(ctx, &kernels.layout, cases, k_steps, trace, whirl_n0)?;
    let max_steps = cases.iter().map(|c| c.n_steps).max().unwrap_or(0);
    let n_cases = cases.len() as u32;
    // the one integration pass
    let step = Bound::new(ctx, &kernels.step, &bufs, n_cases);
    let mut slices = advance(&step, max_steps, k_steps)?;
    let mut states: Vec<L::State> = read_back(ctx, &bufs.states)?;
    let mut raw: Vec<RawMetrics> = states.iter().map(L::raw).collect::<Result<_, _>>()?;
    refuse_cut_short(ctx, &raw, slices.k)?;
    // Fig. 13: the final material state of bearing A's +x and -x magnets
    let ring = L::widen(&read_bytes(ctx, &bufs.ring)?);
    for (i, (r, c)) in raw.iter_mut().zip(cases).enumerate() {
        for (k, p) in [0u32, 2].into_iter().enumerate() {
            let hops = L::hops(&states[i]);
            let e = ring_offsets[i] + element_under(p, hops, c.n_cells) as usize;
            r.fig13_final[k] = model::physics::material::MaterialPoint {
                h: ring[2 * e],
                m: ring[2 * e + 1],
            };
        }
    }
    let trace_out = match trace {
        Some(t) => Some(read_trace::<L>(ctx, &bufs, t, raw[t.case].current_steps)?),
        None => None,
    };
    slices.settle_reruns = settle::<L>(ctx, &kernels.settle, &bufs, cases, &mut states, &mut raw)?;
    Ok((raw, trace_out, slices))
}

/// The trace rows of the steps that completed all six stages (`ran` of them).
fn read_trace<L: Layout>(
    ctx: &GpuContext,
    bufs: &Buffers,
    t: TraceRequest,
    ran: u32,
) -> Result<Trace, Error> {
    let v = L::widen(&read_bytes(ctx, &bufs.trace)?);
    let rows = (ran.div_ceil(t.every) as usize).min(v.len() / TRACE_WIDTH);
    Ok((0..rows)
        .map(|r| std::array::from_fn(|j| v[TRACE_WIDTH * r + j]))
        .collect())
}

/// The settling step of the cases that need it, from their x_A history: the host sets each
/// one's band from its final mean (f64, as on the CPU), `settle_cases` finds the last step
/// outside it. A scan that a loop limit cut short runs again from the same states with half
/// the history steps per dispatch (kept in `ctx.loop_fit`); returns the scans run again.
fn settle<L: Layout>(
    ctx: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    bufs: &Buffers,
    cases: &[Case],
    states: &mut [L::State],
    raw: &mut [RawMetrics],
) -> Result<u64, Error> {
    // the scan covers the longest history of a case that settles (the others return at once)
    let mut longest = None;
    for ((c, r), s) in cases.iter().zip(raw.iter()).zip(states.iter_mut()) {
        if r.needs_settling(c) {
            let (centre, band) = r.settling_band();
            L::set_band(s, centre, band);
            longest = longest.max(Some(history_len(c)));
        }
    }
    let Some(longest) = longest else {
        return Ok(0);
    };
    let settle = Bound::new(ctx, pipeline, bufs, cases.len() as u32);
    let mut steps = ctx.loop_fit.settle_k();
    let mut reruns = 0;
    loop {
        // the scan's input: the states with their bands (a rerun starts from the same)
        ctx.queue
            .write_buffer(&bufs.states, 0, bytemuck::cast_slice(states));
        let cut = scan(&settle, longest, steps)?;
        if cut == 0 {
            break;
        }
        reruns += 1;
        steps = halve(ctx, cut, steps, SETTLE_UNIT)?;
        ctx.loop_fit.settle.fetch_min(steps, Ordering::Relaxed);
    }
    let settled: Vec<L::State> = read_back(ctx, &bufs.states)?;
    let settled_raw: Vec<RawMetrics> = settled.iter().map(L::raw).collect::<Result<_, _>>()?;
    refuse_cut_short(ctx, &settled_raw, steps)?;
    for (r, s) in raw.iter_mut().zip(&settled_raw) {
        r.last_exceed_step = s.last_exceed_step;
        r.settle_center = s.settle_center;
        r.settle_band = s.settle_band;
    }
    Ok(reruns)
}

/// Refuses results that the adapter cut short after all (the reruns of [`advance`] and
/// [`settle`] leave none: a guard).
fn refuse_cut_short(ctx: &GpuContext, raw: &[RawMetrics], k_steps: u32) -> Result<(), Error> {
    let cut = raw
        .iter()
        .filter(|r| r.status == model::metrics::Status::LoopLimit)
        .count();
    if cut > 0 {
        return Err(Error::Gpu(format!(
            "{cut} case(s) were cut short by {}'s loop limit with {k_steps} steps per dispatch; use fewer steps per dispatch (--k-steps)",
            ctx.summary.name
        )));
    }
    Ok(())
}

/// What [`halve`] halves: the step kernel's steps per dispatch, or the settling scan's.
struct Unit {
    one: &'static str,
    many: &'static str,
}

const STEP_UNIT: Unit = Unit {
    one: "step per dispatch",
    many: "steps per dispatch",
};

const SETTLE_UNIT: Unit = Unit {
    one: "history step per settling-scan dispatch",
    many: "history steps per settling-scan dispatch",
};

/// The size to rerun with after `cut` invocations were cut short at `k` (of `unit`): half of
/// `k`, said on stderr; at 1 an error (a single step does not fit the adapter's loop limit).
fn halve(ctx: &GpuContext, cut: u32, k: u32, unit: Unit) -> Result<u32, Error> {
    let name = &ctx.summary.name;
    if k <= 1 {
        return Err(Error::Gpu(format!(
            "{cut} case(s) were cut short by {name}'s loop limit even at 1 {}: one step of such a case takes more loop iterations than the adapter allows; run them on the CPU (--backend cpu)",
            unit.one
        )));
    }
    let half = k / 2;
    eprintln!(
        "notice: GPU: {cut} case(s) cut short by {name}'s loop limit at {k} {}; rerun from the saved state at {half} (results are those of an uncut run)",
        unit.many
    );
    Ok(half)
}

/// Dispatches slices of `k_steps` until every case has run `max_steps` steps or stopped, in
/// checks of [`STEP_SLICES_PER_CHECK`] slices: each saves the step state first and reads the
/// two counters after its last slice. A check in which the adapter's loop limit cut a case
/// short is undone (the saved state restored) and run again with half the steps per dispatch
/// (a single step cut short is an error); the size that ran is kept in `ctx.loop_fit`. After a
/// check that leaves no case running no slice is dispatched (none would change anything).
fn advance(kernel: &Bound, max_steps: u32, k_steps: u32) -> Result<Slices, Error> {
    let (ctx, bufs) = (kernel.ctx, kernel.bufs);
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut s = Slices {
        k: k_steps,
        ..Slices::default()
    };
    let (max, mut covered) = (max_steps as u64, 0u64);
    while covered < max {
        let n = (max - covered)
            .div_ceil(s.k as u64)
            .min(STEP_SLICES_PER_CHECK as u64) as u32;
        let (running, cut) = check_slices(kernel, n)?;
        if cut > 0 {
            s.rerun += n as u64;
            s.k = halve(ctx, cut, s.k, STEP_UNIT)?;
            ctx.loop_fit.step.fetch_min(s.k, Ordering::Relaxed);
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            bufs.copy_state(&mut enc, true);
            ctx.queue.submit([enc.finish()]);
            bufs.set_dispatch(ctx, kernel.n_cases, s.k, 0);
            continue;
        }
        s.run += n as u64;
        covered += n as u64 * s.k as u64;
        if running == 0 {
            break;
        }
    }
    pop_scope(scope, "dispatch")?;
    s.planned = s.run + max.saturating_sub(covered).div_ceil(s.k as u64);
    Ok(s)
}

/// One check of `n` step slices of `kernel`: saves the step state, dispatches the
/// slices (a submission of up to [`STEP_SLICES_PER_SUBMIT`], the host waiting after each) and
/// returns the cases still running after the last slice and the invocations cut short in any.
fn check_slices(kernel: &Bound, n: u32) -> Result<(u32, u32), Error> {
    let (ctx, bufs) = (kernel.ctx, kernel.bufs);
    let c = &bufs.counters;
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    bufs.copy_state(&mut enc, false);
    enc.clear_buffer(&c.cut, 0, None);
    let mut left = n;
    loop {
        let m = left.min(STEP_SLICES_PER_SUBMIT);
        for s in 0..m {
            if m == left && s + 1 == m {
                // the count of the check's last slice is the one read back
                enc.clear_buffer(&c.running, 0, None);
            }
            kernel.record(&mut enc);
        }
        left -= m;
        if left == 0 {
            break;
        }
        // several slices per submission keep the queue fed; waiting after each bounds the
        // work in flight
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
        enc = ctx.device.create_command_encoder(&Default::default());
    }
    enc.copy_buffer_to_buffer(&c.running, 0, &c.read, 0, 4);
    enc.copy_buffer_to_buffer(&c.cut, 0, &c.read, 4, 4);
    ctx.queue.submit([enc.finish()]);
    read_counts(ctx, &c.read)
}

/// The settling scan over history steps `0..max_steps` in slices of `k_steps`, one slice per
/// submission (each sets its `first_step`); returns the invocations cut short.
fn scan(kernel: &Bound, max_steps: u32, k_steps: u32) -> Result<u32, Error> {
    let (ctx, bufs) = (kernel.ctx, kernel.bufs);
    let c = &bufs.counters;
    let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.clear_buffer(&c.cut, 0, None);
    ctx.queue.submit([enc.finish()]);
    let slices = max_steps.div_ceil(k_steps);
    for i in 0..slices {
        bufs.set_dispatch(ctx, kernel.n_cases, k_steps, i * k_steps);
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        kernel.record(&mut enc);
        ctx.queue.submit([enc.finish()]);
        wait(ctx)?;
    }
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(&c.cut, 0, &c.read, 4, 4);
    ctx.queue.submit([enc.finish()]);
    let (_, cut) = read_counts(ctx, &c.read)?;
    pop_scope(scope, "dispatch")?;
    Ok(cut)
}

/// A kernel bound to a batch's buffers: what every dispatch of it names.
struct Bound<'a> {
    ctx: &'a GpuContext,
    pipeline: &'a wgpu::ComputePipeline,
    bufs: &'a Buffers,
    n_cases: u32,
    /// Workgroups for one invocation a case.
    groups: u32,
}

impl<'a> Bound<'a> {
    fn new(
        ctx: &'a GpuContext,
        pipeline: &'a wgpu::ComputePipeline,
        bufs: &'a Buffers,
        n_cases: u32,
    ) -> Self {
        let groups = n_cases.div_ceil(ctx.occupancy.workgroup_size);
        Bound {
            ctx,
            pipeline,
            bufs,
            n_cases,
            groups,
        }
    }

    /// Records one pass of the kernel over every case into `enc`.
    fn record(&self, enc: &mut wgpu::CommandEncoder) {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(self.pipeline);
        pass.set_bind_group(0, &self.bufs.bind, &[]);
        pass.dispatch_workgroups(self.groups, 1, 1);
    }
}

/// Pops `scope`: a validation error it caught becomes the error `what: ...`.
fn pop_scope(scope: wgpu::ErrorScopeGuard, what: &str) -> Result<(), Error> {
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(Error::Gpu(format!("{what}: {e}"))),
        None => Ok(()),
    }
}

/// Waits until the queue is idle.
fn wait(ctx: &GpuContext) -> Result<(), Error> {
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| Error::Gpu(format!("poll: {e}")))
}

/// Step slices in one submission: enough to keep the queue fed; the host waits after each.
pub(crate) const STEP_SLICES_PER_SUBMIT: u32 = 8;

/// Step slices between two reads of the `running` count (a multiple of
/// [`STEP_SLICES_PER_SUBMIT`]): a batch whose cases have all stopped dispatches fewer than this
/// many slices more (about 0.1 ms each on lavapipe). Each read is a 4-byte copy and map; one
/// every 32 slices keeps that off the run of a batch that never stops early
/// (docs/PERFORMANCE-GPU.md).
pub const STEP_SLICES_PER_CHECK: u32 = 4 * STEP_SLICES_PER_SUBMIT;

/// Waits for the queue, maps `buf` (a `MAP_READ` buffer) and returns `read` of its bytes,
/// unmapping it after.
fn map_read<T>(
    ctx: &GpuContext,
    buf: &wgpu::Buffer,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, Error> {
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu(format!("poll: {e}")))?;
    rx.recv()
        .map_err(|e| Error::Gpu(format!("map: {e}")))?
        .map_err(|e| Error::Gpu(format!("map: {e}")))?;
    let view = buf
        .get_mapped_range(..)
        .map_err(|e| Error::Gpu(format!("mapped range: {e:?}")))?;
    let out = read(&view);
    drop(view);
    buf.unmap();
    Ok(out)
}

/// Waits for the queue and reads the two `u32`s in `buf` (an 8-byte `MAP_READ` buffer): the
/// `running` and `cut` counters.
fn read_counts(ctx: &GpuContext, buf: &wgpu::Buffer) -> Result<(u32, u32), Error> {
    map_read(ctx, buf, |b| {
        (
            bytemuck::pod_read_unaligned::<u32>(&b[..4]),
            bytemuck::pod_read_unaligned::<u32>(&b[4..8]),
        )
    })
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
    map_read(ctx, &staging, <[u8]>::to_vec)
}

fn read_back<T: bytemuck::Pod>(ctx: &GpuContext, src: &wgpu::Buffer) -> Result<Vec<T>, Error> {
    Ok(bytemuck::pod_collect_to_vec(&read_bytes(ctx, src)?))
}

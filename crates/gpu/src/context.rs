//! Adapter and device set-up, and the kernel's compute pipelines (one per precision).

use crate::limits::{Occupancy, SETTLE_STEPS_PER_DISPATCH, max_workgroup_size};
use crate::shader::{self, ENTRY_POINT, Precision, SETTLE_ENTRY_POINT, WORKGROUP_SIZE_OVERRIDE};
use model::error::Error;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

/// What was picked.
#[derive(Debug, Clone)]
pub struct AdapterSummary {
    /// Adapter name as the driver reports it.
    pub name: String,
    /// Backend (Vulkan, Metal, Dx12).
    pub backend: String,
    /// Device type (DiscreteGpu, Cpu, ...).
    pub device_type: String,
    /// Whether the adapter offers `SHADER_F64`.
    pub f64: bool,
}

/// A device, its queue and the compiled kernels.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What was picked.
    pub summary: AdapterSummary,
    /// The device's limits (the adapter's own).
    pub limits: wgpu::Limits,
    /// Workgroup size and batch sizing, chosen from the adapter ([`Occupancy::for_adapter`]);
    /// may be changed before a run (`--workgroup-size`, `--gpu-memory-mb`).
    pub occupancy: Occupancy,
    /// Steps per dispatch that the adapter's loop limit let through, learnt by the runs so far
    /// (see [`LoopFit`]).
    pub loop_fit: LoopFit,
    pipelines: std::sync::Mutex<Vec<(PipelineKey, Arc<Kernels>)>>,
}

/// What a context has learnt about its adapter's loop limit (lavapipe leaves every loop of an
/// invocation after about 65535 iterations): a slice cut short is rerun from its saved state
/// with half the steps, and the size that fitted is where the later batches of this context
/// start (docs/RELIABILITY.md, guarantee 15).
#[derive(Debug)]
pub struct LoopFit {
    /// The most steps per dispatch of the step kernel: `u32::MAX` until a slice is cut short,
    /// then the halved size that ran.
    pub step: AtomicU32,
    /// History steps per dispatch of the settling scan (starts at
    /// [`SETTLE_STEPS_PER_DISPATCH`], halved like `step`).
    pub settle: AtomicU32,
}

impl Default for LoopFit {
    fn default() -> Self {
        LoopFit {
            step: AtomicU32::new(u32::MAX),
            settle: AtomicU32::new(SETTLE_STEPS_PER_DISPATCH),
        }
    }
}

impl LoopFit {
    /// `k` steps per dispatch within what fitted so far.
    pub(crate) fn step_k(&self, k: u32) -> u32 {
        k.min(self.step.load(Ordering::Relaxed)).max(1)
    }

    /// Settling-scan steps per dispatch.
    pub fn settle_k(&self) -> u32 {
        self.settle.load(Ordering::Relaxed).max(1)
    }
}

/// A compiled kernel's precision and workgroup size.
type PipelineKey = (Precision, u32);

/// The kernel's two entry points for one precision, over one bind group layout.
pub struct Kernels {
    /// `step_cases`: slices of steps.
    pub step: wgpu::ComputePipeline,
    /// `settle_cases`: slices of the settling-step scan of the x_A history.
    pub settle: wgpu::ComputePipeline,
    /// Bindings 0-8 of `shaders/step.wgsl` (cases, states, ring, trace, dispatch, history,
    /// delay, running, cut).
    pub layout: wgpu::BindGroupLayout,
}

fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let rw = wgpu::BufferBindingType::Storage { read_only: false };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("ensemble"),
        entries: &[
            entry(0, wgpu::BufferBindingType::Storage { read_only: true }),
            entry(1, rw),
            entry(2, rw),
            entry(3, rw),
            entry(4, wgpu::BufferBindingType::Uniform),
            entry(5, rw),
            entry(6, rw),
            entry(7, rw),
            entry(8, rw),
        ],
    })
}

/// Mesa's device-select layer (the implicit Vulkan layer `VK_LAYER_MESA_device_select`, part
/// of mesa-vulkan-drivers) asks the window system for the default GPU once an instance enables
/// the surface extensions, which wgpu always does; without `XDG_RUNTIME_DIR` (a headless shell,
/// a test run) libwayland then prints `error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment.` for every instance. The layer only reorders adapters, and
/// [`GpuContext::new`] ranks them itself; so where neither `XDG_RUNTIME_DIR` nor
/// `NODEVICE_SELECT` is set, this sets `NODEVICE_SELECT=1` (the layer's own off switch) once,
/// before the first instance is created (docs/RELIABILITY.md, guarantee 16).
fn quiet_device_select() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let unset = |v| std::env::var_os(v).is_none();
        if unset("XDG_RUNTIME_DIR") && unset("NODEVICE_SELECT") {
            // SAFETY: the first GPU context, before any Vulkan instance (the one reader of
            // the variable) exists; other contexts wait for this `Once`.
            unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
        }
    });
}

fn describe(a: &wgpu::Adapter) -> AdapterSummary {
    let info = a.get_info();
    AdapterSummary {
        name: info.name.clone(),
        backend: format!("{:?}", info.backend),
        device_type: format!("{:?}", info.device_type),
        f64: a.features().contains(wgpu::Features::SHADER_F64),
    }
}

impl GpuContext {
    /// Opens the best adapter whose name contains `name_filter` (case-insensitive), one that
    /// offers `SHADER_F64` when `need_f64`. Prefers discrete, then integrated GPUs, then the
    /// rest (lavapipe reports `Cpu`).
    pub fn new(name_filter: Option<&str>, need_f64: bool) -> Result<Self, Error> {
        quiet_device_select();
        // only the backends whose adapters are used (no GL/EGL set-up)
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::PRIMARY));
        let all: Vec<String> = adapters.iter().map(|a| describe(a).name).collect();
        let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            _ => 3,
        };
        let mut candidates: Vec<wgpu::Adapter> = adapters
            .into_iter()
            .filter(|a| {
                name_filter
                    .is_none_or(|f| a.get_info().name.to_lowercase().contains(&f.to_lowercase()))
            })
            .filter(|a| !need_f64 || a.features().contains(wgpu::Features::SHADER_F64))
            .collect();
        candidates.sort_by_key(rank);
        let Some(adapter) = candidates.into_iter().next() else {
            let what = match (name_filter, need_f64) {
                (Some(f), true) => format!("no GPU adapter named like {f:?} with SHADER_F64"),
                (Some(f), false) => format!("no GPU adapter named like {f:?}"),
                (None, true) => {
                    "no GPU adapter with SHADER_F64 (f64 kernels); use --precision f32".to_string()
                }
                (None, false) => "no GPU adapter found (Vulkan/Metal/DX12)".to_string(),
            };
            let seen = if all.is_empty() {
                "none".to_string()
            } else {
                all.join(", ")
            };
            return Err(Error::NoAdapter(format!(
                "{what}; adapters seen: {seen}. On Linux without a GPU install mesa-vulkan-drivers and libvulkan1 (lavapipe), or use --backend cpu"
            )));
        };
        let summary = describe(&adapter);
        let mut features = wgpu::Features::empty();
        if summary.f64 {
            features |= wgpu::Features::SHADER_F64;
        }
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("rotorsweep"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| Error::Gpu(format!("request_device on {}: {e}", summary.name)))?;
        // Errors are caught with error scopes; anything uncaptured is reported, not a panic.
        device.on_uncaptured_error(Arc::new(|e| eprintln!("wgpu error: {e}")));
        let occupancy = Occupancy::for_adapter(&limits, &summary.device_type);
        Ok(GpuContext {
            device,
            queue,
            summary,
            limits,
            occupancy,
            loop_fit: LoopFit::default(),
            pipelines: std::sync::Mutex::new(Vec::new()),
        })
    }

    /// Steps per dispatch for this adapter. Mesa's software rasteriser (lavapipe) caps the loop
    /// iterations of one shader invocation at 65535 over all its loops together and then
    /// silently leaves every loop; one step takes ~60 back-edges, so slices there are short.
    /// The kernel detects a slice cut short and the host reruns it with fewer steps
    /// ([`LoopFit`]).
    pub fn default_k_steps(&self) -> u32 {
        if self.summary.device_type == "Cpu" {
            32
        } else {
            1000
        }
    }

    /// Sets the workgroup size, refusing one beyond the adapter's
    /// `max_compute_workgroup_size_x` or `max_compute_invocations_per_workgroup`.
    pub fn set_workgroup_size(&mut self, n: u32) -> Result<(), Error> {
        let max = max_workgroup_size(&self.limits);
        if !(1..=max).contains(&n) {
            return Err(Error::Input(format!(
                "--workgroup-size {n}: must be 1 to {max} on {} (its max_compute_workgroup_size_x and max_compute_invocations_per_workgroup)",
                self.summary.name
            )));
        }
        self.occupancy.workgroup_size = n;
        Ok(())
    }

    /// The kernels for precision `p` at the occupancy's workgroup size, compiled once each.
    pub fn pipeline(&self, p: Precision) -> Result<Arc<Kernels>, Error> {
        if p == Precision::F64 && !self.summary.f64 {
            return Err(Error::NoAdapter(format!(
                "adapter {} lacks SHADER_F64: use --precision f32",
                self.summary.name
            )));
        }
        let wg = self.occupancy.workgroup_size;
        let mut cache = self.pipelines.lock().expect("pipeline cache");
        if let Some((_, pl)) = cache.iter().find(|(q, _)| *q == (p, wg)) {
            return Ok(pl.clone());
        }
        let src = shader::source(p);
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(p.name()),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
        let layout = bind_group_layout(&self.device);
        let pipeline_layout = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("ensemble"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
        // the workgroup size is the kernel's one pipeline-overridable constant
        let constants = [(WORKGROUP_SIZE_OVERRIDE, wg as f64)];
        let make = |entry: &str| {
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    cache: None,
                })
        };
        let kernels = Kernels {
            step: make(ENTRY_POINT),
            settle: make(SETTLE_ENTRY_POINT),
            layout,
        };
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu(format!(
                "{} kernel on {}: {e}",
                p.name(),
                self.summary.name
            )));
        }
        let kernels = Arc::new(kernels);
        cache.push(((p, wg), kernels.clone()));
        Ok(kernels)
    }
}

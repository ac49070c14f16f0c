//! Choosing the path that integrates cases: `cpu`, `gpu` or `auto` with the precision, CPU
//! threads and GPU settings asked for (the command line's `--backend`, `--adapter`,
//! `--precision`, `--threads`, `--k-steps`, `--workgroup-size`, `--gpu-memory-mb`, and the
//! Python package's keywords). Every value is checked before an adapter is looked for; the
//! messages name the flags.

use gpu::{GpuBackend, Precision};
use model::backend::{Backend, CpuBackend};
use model::error::Error;

/// What a caller asks of the backend (every field as its command-line flag).
#[derive(Debug, Clone, Default)]
pub struct BackendChoice {
    /// `--backend`: gpu, cpu or auto; `None`: the command's default.
    pub backend: Option<String>,
    /// `--adapter`: the GPU adapter whose name contains this (case-insensitive).
    pub adapter: Option<String>,
    /// `--precision`: f32 (GPU default) or f64.
    pub precision: Option<String>,
    /// `--threads`: CPU worker threads (0: one per core; at most 4 per core).
    pub threads: usize,
    /// `--k-steps`: GPU steps per dispatch.
    pub k_steps: Option<u32>,
    /// `--workgroup-size`: GPU invocations per workgroup.
    pub workgroup_size: Option<u32>,
    /// `--gpu-memory-mb`: GPU memory one batch's buffers may take (MiB).
    pub gpu_memory_mb: Option<u64>,
}

/// A backend and a line saying which.
pub struct Chosen {
    /// The backend (its `info().choice` says how it was chosen).
    pub backend: Box<dyn Backend>,
    /// The GPU backend itself, when the GPU was chosen (for traces).
    pub gpu: Option<std::sync::Arc<GpuBackend>>,
}

impl Chosen {
    /// `self` with `choice` recorded in its backend's info.
    fn labelled(self, choice: String) -> Chosen {
        Chosen {
            backend: Box::new(model::backend::Labelled {
                inner: self.backend,
                choice,
            }),
            gpu: self.gpu,
        }
    }
}

/// The largest `--gpu-memory-mb` (1 TiB).
pub const MAX_GPU_MEMORY_MB: u64 = 1 << 20;

/// The largest `--k-steps`: 1000 steps per dispatch already keep a GPU busy, and a dispatch of
/// many more runs for seconds (beyond a desktop driver's watchdog) without being faster.
pub const MAX_K_STEPS: u32 = 100_000;

/// `--threads` may be at most this many times the cores this process may use: more threads than
/// cores only add switching (the integration is compute-bound), and a typo such as 100000
/// would otherwise spawn that many threads.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// The largest `--threads` here: [`MAX_THREADS_PER_CORE`] times the available cores.
pub fn max_threads() -> usize {
    MAX_THREADS_PER_CORE * std::thread::available_parallelism().map_or(1, |n| n.get())
}

impl BackendChoice {
    /// Checks these flags for backend `kind` (`cpu`, `gpu` or `auto`) without opening an
    /// adapter: everything [`BackendArgs::open`] refuses before it looks for one. `submit`
    /// runs it on the flags every array task will be given, so that a flag every task would
    /// refuse is refused at submit time. Returns the precision asked for.
    pub fn validate(&self, kind: &str) -> Result<Option<Precision>, Error> {
        if !["cpu", "gpu", "auto"].contains(&kind) {
            return Err(Error::Input(format!(
                "--backend {kind}: must be gpu, cpu or auto"
            )));
        }
        let max = max_threads();
        if self.threads > max {
            return Err(Error::Input(format!(
                "--threads {}: must be 0 (one per core) to {max} ({MAX_THREADS_PER_CORE} per core, {} cores here)",
                self.threads,
                max / MAX_THREADS_PER_CORE
            )));
        }
        if kind == "cpu" {
            for (flag, given) in [
                ("--adapter", self.adapter.is_some()),
                ("--k-steps", self.k_steps.is_some()),
                ("--workgroup-size", self.workgroup_size.is_some()),
                ("--gpu-memory-mb", self.gpu_memory_mb.is_some()),
            ] {
                if given {
                    return Err(Error::Input(format!(
                        "{flag} with --backend cpu: it sets the GPU path only; drop it, or use --backend gpu or auto"
                    )));
                }
            }
        }
        let precision = match self.precision.as_deref() {
            Some(p) => Some(Precision::parse(p)?),
            None => None,
        };
        if kind == "cpu" && precision == Some(Precision::F32) {
            return Err(Error::Input(
                "--precision f32 with --backend cpu: the CPU reference path is f64 only".into(),
            ));
        }
        if let Some(k) = self.k_steps
            && !(1..=MAX_K_STEPS).contains(&k)
        {
            return Err(Error::Input(format!(
                "--k-steps {k}: must be 1 to {MAX_K_STEPS} steps per dispatch"
            )));
        }
        if let Some(m) = self.gpu_memory_mb
            && !(1..=MAX_GPU_MEMORY_MB).contains(&m)
        {
            return Err(Error::Input(format!(
                "--gpu-memory-mb {m}: must be 1 to {MAX_GPU_MEMORY_MB} MiB"
            )));
        }
        Ok(precision)
    }

    /// Opens the backend these flags ask for; `default` is used without `--backend`.
    pub fn open(&self, default: &str, quiet: bool) -> Result<Chosen, Error> {
        let kind = self.backend.as_deref().unwrap_or(default);
        let precision = self.validate(kind)?;
        let cpu = |threads: usize| -> Result<Chosen, Error> {
            if precision == Some(Precision::F32) {
                return Err(Error::Input(
                    "--precision f32 with --backend cpu: the CPU reference path is f64 only".into(),
                ));
            }
            Ok(Chosen {
                backend: Box::new(CpuBackend::new(threads)?),
                gpu: None,
            })
        };
        let gpu = || -> Result<Chosen, Error> {
            let mut g =
                GpuBackend::new(self.adapter.as_deref(), precision.unwrap_or(Precision::F32))?;
            if let Some(k) = self.k_steps {
                g.k_steps = k;
            }
            if let Some(n) = self.workgroup_size {
                g.ctx.set_workgroup_size(n)?;
            }
            if let Some(m) = self.gpu_memory_mb {
                g.ctx.occupancy.budget_bytes = m << 20;
            }
            let g = std::sync::Arc::new(g);
            Ok(Chosen {
                backend: Box::new(g.clone()),
                gpu: Some(g),
            })
        };
        let chosen = match kind {
            "cpu" => cpu(self.threads)?,
            "gpu" => gpu()?,
            "auto" => return self.auto(precision, gpu, || cpu(self.threads), quiet),
            other => {
                return Err(Error::Input(format!(
                    "--backend {other}: must be gpu, cpu or auto"
                )));
            }
        };
        let choice = match self.backend {
            Some(_) => format!("--backend {kind}"),
            None => format!("{kind}, the command's default"),
        };
        Ok(chosen.labelled(choice))
    }

    /// `--backend auto`: a hardware GPU adapter when there is one; else the CPU path, which is
    /// faster than a software adapter (lavapipe), unless a flag asks for the GPU path
    /// (`--precision f32`, `--adapter`, `--k-steps`, `--workgroup-size`, `--gpu-memory-mb`).
    /// Says which it chose and why on stderr (unless `quiet`) and in `info().choice`.
    fn auto(
        &self,
        precision: Option<Precision>,
        gpu: impl FnOnce() -> Result<Chosen, Error>,
        cpu: impl FnOnce() -> Result<Chosen, Error>,
        quiet: bool,
    ) -> Result<Chosen, Error> {
        let (chosen, why) = match gpu() {
            Ok(c) => {
                let s = &c.gpu.as_ref().expect("the GPU was opened").ctx.summary;
                let (name, kind) = (&s.name, &s.device_type);
                if kind != "Cpu" {
                    let why =
                        format!("auto: GPU on {name}, a hardware adapter (device type {kind})");
                    (c, why)
                } else if let Some(flag) = self.gpu_flag(precision) {
                    let why = format!(
                        "auto: GPU on {name}, a software adapter (device type Cpu), because {flag} asks for the GPU path"
                    );
                    (c, why)
                } else {
                    let why = format!(
                        "auto: CPU f64, because the best GPU adapter found, {name}, is a software adapter (device type Cpu), slower than the CPU path; --backend gpu runs on it"
                    );
                    drop(c);
                    (cpu()?, why)
                }
            }
            Err(Error::NoAdapter(why)) => {
                if precision == Some(Precision::F32) {
                    return Err(Error::NoAdapter(format!(
                        "--precision f32 needs a GPU adapter: {why}"
                    )));
                }
                (cpu()?, format!("auto: CPU f64, because {why}"))
            }
            Err(e) => return Err(e),
        };
        if !quiet {
            eprintln!("notice: --backend {why}");
        }
        Ok(chosen.labelled(why))
    }

    /// The first flag given that sets the GPU path only.
    fn gpu_flag(&self, precision: Option<Precision>) -> Option<&'static str> {
        [
            ("--precision f32", precision == Some(Precision::F32)),
            ("--adapter", self.adapter.is_some()),
            ("--k-steps", self.k_steps.is_some()),
            ("--workgroup-size", self.workgroup_size.is_some()),
            ("--gpu-memory-mb", self.gpu_memory_mb.is_some()),
        ]
        .into_iter()
        .find(|(_, given)| *given)
        .map(|(flag, _)| flag)
    }
}

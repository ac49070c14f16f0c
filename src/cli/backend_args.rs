//! `--backend`, `--adapter`, `--precision`, `--threads`, `--k-steps`, `--workgroup-size`,
//! `--gpu-memory-mb`: choosing the path that integrates cases (shared by `sweep`, `simulate`
//! and `bench`); the checks and the opening are [`sweep::backend_choice`]'s.

use gpu::Precision;
use model::error::Error;
pub use sweep::backend_choice::{
    BackendChoice, Chosen, MAX_GPU_MEMORY_MB, MAX_K_STEPS, MAX_THREADS_PER_CORE, max_threads,
};

/// Flags that choose a backend.
#[derive(Debug, Clone, clap::Args)]
pub struct BackendArgs {
    /// gpu, cpu, or auto: a hardware GPU adapter when there is one, else the CPU (a software
    /// adapter such as lavapipe is slower than the CPU path; --backend gpu still runs on it).
    /// auto says on stderr and in summary.json which it chose and why.
    #[arg(long)]
    pub backend: Option<String>,
    /// Pick the GPU adapter whose name contains this (case-insensitive).
    #[arg(long, value_name = "NAME-SUBSTRING")]
    pub adapter: Option<String>,
    /// f32 (GPU default) or f64 (CPU; GPU adapters with SHADER_F64).
    #[arg(long)]
    pub precision: Option<String>,
    /// CPU worker threads (0: one per core; at most 4 per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// GPU steps per dispatch (default: 1000 on GPUs, 32 on software adapters; at most
    /// 100000). A slice that an adapter's loop limit cuts short is rerun with half as many.
    #[arg(long, value_name = "K")]
    pub k_steps: Option<u32>,
    /// GPU invocations per workgroup (default: 64 on GPUs, 8 on software adapters; at most the
    /// adapter's limit). Results do not depend on it.
    #[arg(long, value_name = "N")]
    pub workgroup_size: Option<u32>,
    /// GPU memory one batch's buffers may take (MiB; default 2048 on discrete GPUs, 512 on
    /// integrated, 256 on software adapters). Sets the default cases per chunk of a GPU sweep.
    #[arg(long, value_name = "MIB")]
    pub gpu_memory_mb: Option<u64>,
}

impl BackendArgs {
    /// These flags as the library's [`BackendChoice`].
    pub fn choice(&self) -> BackendChoice {
        BackendChoice {
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            precision: self.precision.clone(),
            threads: self.threads,
            k_steps: self.k_steps,
            workgroup_size: self.workgroup_size,
            gpu_memory_mb: self.gpu_memory_mb,
        }
    }

    /// Checks these flags for backend `kind` without opening an adapter
    /// ([`BackendChoice::validate`]); returns the precision asked for.
    pub fn validate(&self, kind: &str) -> Result<Option<Precision>, Error> {
        self.choice().validate(kind)
    }

    /// Opens the backend these flags ask for; `default` is used without `--backend`
    /// ([`BackendChoice::open`]).
    pub fn open(&self, default: &str, quiet: bool) -> Result<Chosen, Error> {
        self.choice().open(default, quiet)
    }
}

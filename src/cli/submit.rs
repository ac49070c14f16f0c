//! `rotorsweep submit FILE --shards N`: the sweep as a Slurm job array plus a merge job
//! (see [`crate::cluster`] for the job folder, [`sweep::cluster::slurm`] for the scripts).

use crate::cli::backend_args::BackendArgs;
use gpu::Precision;
use model::error::Error;
use std::path::PathBuf;
use sweep::cluster::slurm::{self, SlurmOptions, SubmitPlan};
use sweep::cluster::{Layout, sh_quote};
use sweep::engine;

/// Flags of `submit`.
#[derive(Debug, Clone, clap::Args)]
pub struct SubmitArgs {
    /// The sweep file (TOML; see sweeps/). The shards read it: leave it unchanged until the
    /// merge job has run.
    pub file: PathBuf,
    /// Number of shards = array tasks (1 to the sweep's case count, at most 100000).
    #[arg(long, value_name = "N")]
    pub shards: u64,
    /// Job folder (must not exist or be empty); default results/<name>/. The merged result is
    /// DIR/merged/.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Slurm partition of both jobs (default: the cluster's default).
    #[arg(long, value_name = "P")]
    pub partition: Option<String>,
    /// Time limit of each job, in Slurm's form (e.g. 30, 02:00:00, 1-12).
    #[arg(long, value_name = "T")]
    pub time: Option<String>,
    /// CPUs of each array task; a CPU shard runs that many threads (default 1).
    #[arg(long, value_name = "C")]
    pub cpus_per_task: Option<u32>,
    /// GPUs of each array task (implies --backend gpu; default 1 with --backend gpu).
    #[arg(long, value_name = "G")]
    pub gpus_per_task: Option<u32>,
    /// A further sbatch option for both jobs, e.g. --sbatch-arg=--account=phys (repeatable).
    #[arg(long = "sbatch-arg", value_name = "ARG", allow_hyphen_values = true)]
    pub sbatch_arg: Vec<String>,
    /// cpu or gpu: every shard runs on it (default cpu, gpu with --gpus-per-task).
    #[arg(long)]
    pub backend: Option<String>,
    /// f32 or f64, passed to every shard's `sweep`.
    #[arg(long)]
    pub precision: Option<String>,
    /// GPU adapter name substring, passed to every shard's `sweep`.
    #[arg(long, value_name = "NAME-SUBSTRING")]
    pub adapter: Option<String>,
    /// GPU steps per dispatch, passed to every shard's `sweep`.
    #[arg(long, value_name = "K")]
    pub k_steps: Option<u32>,
    /// Cases per chunk, passed to every shard's `sweep` (rows are written per chunk), 1 to
    /// 1048576.
    #[arg(long, value_name = "N")]
    pub chunk: Option<u64>,
    /// Print the two scripts and the sbatch commands; write and submit nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// Checks the flags and the whole sweep file into a [`SubmitPlan`].
pub fn plan(args: &SubmitArgs) -> Result<SubmitPlan, Error> {
    // the flags first (cheap): what every array task would refuse is refused here
    let (backend, precision) = shard_backend(args)?;
    check_job_flags(args)?;
    let job = sweep::cluster::job_sweep::sweep_for_shards(&args.file, args.shards)?;
    let plan = &job.plan;
    let dir = job_dir(args, &plan.name)?;
    let sweep_file = std::fs::canonicalize(&args.file).map_err(|e| Error::io(&args.file, e))?;
    let exe = std::env::current_exe()
        .and_then(std::fs::canonicalize)
        .map_err(|e| Error::Input(format!("cannot find the running rotorsweep binary: {e}")))?;
    Ok(SubmitPlan {
        exe,
        sweep_file,
        layout: Layout { dir },
        name: plan.name.clone(),
        n_cases: job.n_cases,
        refined: job.refined,
        fingerprint: job.fingerprint,
        shards: args.shards,
        backend: backend.to_string(),
        sweep_flags: sweep_flags(args, precision),
        slurm: SlurmOptions {
            partition: args.partition.clone(),
            time: args.time.clone(),
            cpus_per_task: args.cpus_per_task,
            gpus_per_task: if backend == "gpu" {
                Some(args.gpus_per_task.unwrap_or(1))
            } else {
                None
            },
            extra: args.sbatch_arg.clone(),
        },
    })
}

/// The one backend (`cpu` or `gpu`) and precision every shard runs on: merge joins one
/// backend's results, so `auto` is refused, and the CPU path takes no GPU and no f32.
fn shard_backend(args: &SubmitArgs) -> Result<(&'static str, Option<Precision>), Error> {
    let backend = match args.backend.as_deref() {
        None if args.gpus_per_task.is_some() => "gpu",
        None | Some("cpu") => "cpu",
        Some("gpu") => "gpu",
        Some("auto") => {
            return Err(Error::Input(
                "--backend auto: every shard must run on the same backend (merge joins one backend's results); choose cpu or gpu".into(),
            ));
        }
        Some(other) => {
            return Err(Error::Input(format!(
                "--backend {other}: must be cpu or gpu"
            )));
        }
    };
    let precision = args
        .precision
        .as_deref()
        .map(Precision::parse)
        .transpose()?;
    if backend == "cpu" {
        if args.gpus_per_task.is_some() {
            return Err(Error::Input(
                "--gpus-per-task with --backend cpu: the CPU backend uses no GPU; drop --gpus-per-task or use --backend gpu".into(),
            ));
        }
        if precision == Some(Precision::F32) {
            return Err(Error::Input(
                "--precision f32 with --backend cpu: the CPU reference path is f64 only".into(),
            ));
        }
    }
    // exactly the backend flags each task's `sweep` gets, checked as it checks them (its
    // --threads comes from Slurm's CPU count on the node, so it is not checked here)
    BackendArgs {
        backend: Some(backend.into()),
        adapter: args.adapter.clone(),
        precision: args.precision.clone(),
        threads: 0,
        k_steps: args.k_steps,
        workgroup_size: None,
        gpu_memory_mb: None,
    }
    .validate(backend)?;
    Ok((backend, precision))
}

/// The per-task counts (at least 1 when given) and the Slurm options, checked before
/// anything is written.
fn check_job_flags(args: &SubmitArgs) -> Result<(), Error> {
    if args.gpus_per_task == Some(0) {
        return Err(Error::Input("--gpus-per-task 0: must be at least 1".into()));
    }
    if args.cpus_per_task == Some(0) {
        return Err(Error::Input("--cpus-per-task 0: must be at least 1".into()));
    }
    if let Some(c) = args.chunk {
        engine::check_chunk(c)?;
    }
    if let Some(p) = &args.partition {
        slurm::check_partition(p)?;
    }
    if let Some(t) = &args.time {
        slurm::check_time(t)?;
    }
    for a in &args.sbatch_arg {
        slurm::check_extra(a)?;
    }
    Ok(())
}

/// The flags passed on to every shard's `sweep`.
fn sweep_flags(args: &SubmitArgs, precision: Option<Precision>) -> Vec<String> {
    let mut flags = Vec::new();
    if let Some(p) = precision {
        flags.extend(["--precision".to_string(), p.name().to_string()]);
    }
    if let Some(a) = &args.adapter {
        flags.extend(["--adapter".to_string(), a.clone()]);
    }
    if let Some(k) = args.k_steps {
        flags.extend(["--k-steps".to_string(), k.to_string()]);
    }
    if let Some(c) = args.chunk {
        flags.extend(["--chunk".to_string(), c.to_string()]);
    }
    flags
}

/// The job folder as an absolute path (`--out`, default results/<name>/): a path Slurm can
/// take, missing or empty.
fn job_dir(args: &SubmitArgs, name: &str) -> Result<PathBuf, Error> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(name));
    let dir = std::path::absolute(&out).map_err(|e| Error::io(&out, e))?;
    slurm::check_dir(&dir)?;
    if !dir.exists() {
        // a link to a missing folder: creating the job folder would say only "File exists"
        model::output::refuse_link(&dir)?;
    }
    if std::fs::read_dir(&dir).is_ok_and(|mut it| it.next().is_some()) {
        return Err(Error::Input(format!(
            "--out {}: exists and is not empty; choose another folder (or delete it)",
            dir.display()
        )));
    }
    Ok(dir)
}

/// Runs `submit`.
pub fn run(args: &SubmitArgs) -> Result<(), Error> {
    let p = plan(args)?;
    let l = &p.layout;
    if args.dry_run {
        print!(
            "# rotorsweep submit --dry-run: nothing written, nothing submitted\n\
             # ---- {} ----\n{}\
             # ---- {} ----\n{}\
             # ---- would run ----\n\
             # sbatch --parsable --hold {}\n\
             # sbatch --parsable --dependency=afterok:<array job> {}\n\
             # scontrol release <array job>\n",
            l.array_script().display(),
            p.array_script(),
            l.merge_script().display(),
            p.merge_script(),
            l.array_script().display(),
            l.merge_script().display()
        );
        return Ok(());
    }
    let s = slurm::submit(&p)?;
    let inner = format!(
        "squeue -j {},{}; {} status {}",
        s.array_job,
        s.merge_job,
        sh_quote(&s.rotorsweep),
        sh_quote(&l.dir.to_string_lossy())
    );
    println!(
        "array_job={}\nmerge_job={}\ndir={}\nsubmitted sweep {}: {} shards as array job {}, merged by job {} into {}\nwatch: watch -n 10 {}",
        s.array_job,
        s.merge_job,
        l.dir.display(),
        s.name,
        s.shards,
        s.array_job,
        s.merge_job,
        l.merged().display(),
        sh_quote(&inner)
    );
    Ok(())
}

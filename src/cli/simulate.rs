//! `rotorsweep simulate`: one case, its metrics as `key=value` lines and an optional trace.

use super::backend_args::BackendArgs;
use super::case_args::CaseArgs;
use crate::cpu::{self, StepTrace};
use crate::error::Error;
use crate::output::AtomicFile;
use crate::trace;
use crate::util::fmt_f64;
use std::io::Write;
use std::path::PathBuf;

/// Flags of `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub backend: BackendArgs,
    /// Write a trace CSV of every K-th step: t_s, the sensor displacements at A and B (m),
    /// the bearing forces (N) and the eight coil currents (A).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Trace decimation: every K-th step.
    #[arg(long, value_name = "K", default_value_t = 10)]
    pub every: u32,
    /// Replace an existing --out file (never one inside a sweep output folder). Not called
    /// --force: that is the step force of a case.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), Error> {
    let case = args.case.params()?.resolve()?;
    if args.every == 0 {
        return Err(Error::Input(
            "--every 0: must be a positive step count".into(),
        ));
    }
    if let Some(p) = &args.out {
        crate::output::check_target(p, args.overwrite)?;
    }
    let chosen = args.backend.open("cpu", false)?;
    if let Some(g) = &chosen.gpu {
        return run_gpu(args, &case, g);
    }
    let start = std::time::Instant::now();
    let mut file = match &args.out {
        Some(p) => {
            let mut f = AtomicFile::create(p)?;
            writeln!(f.writer(), "{}", trace::COLUMNS).map_err(|e| Error::io(p, e))?;
            Some(f)
        }
        None => None,
    };
    let mut io_err: Option<std::io::Error> = None;
    let (metrics, _raw) = if let Some(f) = file.as_mut() {
        let every = args.every;
        let dt = case.dt_s;
        let mut cb = |n: u32, tr: &StepTrace| {
            if n.is_multiple_of(every)
                && io_err.is_none()
                && let Err(e) = writeln!(
                    f.writer(),
                    "{}",
                    trace::row(n as f64 * dt, &trace::step_values(tr))
                )
            {
                io_err = Some(e);
            }
        };
        cpu::run_case_traced(&case, Some(&mut cb))
    } else {
        cpu::run_case(&case)
    };
    if let (Some(e), Some(p)) = (io_err, &args.out) {
        return Err(Error::io(p, e));
    }
    if let Some(f) = file {
        crate::output::commit(f, args.overwrite)?;
    }
    print_metrics(
        &metrics,
        start.elapsed().as_secs_f64(),
        &chosen.backend.info(),
    );
    Ok(())
}

fn print_metrics(metrics: &crate::metrics::Metrics, wall: f64, info: &crate::backend::BackendInfo) {
    let mut out = format!("outcome={}\n", metrics.outcome.name());
    for (k, v) in crate::metrics::METRIC_NAMES.iter().zip(metrics.values()) {
        out.push_str(&format!("{k}={v}\n"));
    }
    out.push_str(&format!("wall_s={}\n", fmt_f64(wall)));
    out.push_str(&format!(
        "backend={} precision={} adapter={}\n",
        info.backend, info.precision, info.adapter
    ));
    print!("{out}");
}

/// `simulate --backend gpu`: the case (and its trace) through the kernel.
fn run_gpu(
    args: &SimulateArgs,
    case: &crate::case::Case,
    g: &crate::gpu::GpuBackend,
) -> Result<(), Error> {
    use crate::backend::Backend;
    use crate::gpu::ensemble::{self, TraceRequest};
    let start = std::time::Instant::now();
    let trace_req = args.out.as_ref().map(|_| TraceRequest {
        case: 0,
        every: args.every,
    });
    let r = ensemble::run(
        &g.ctx,
        std::slice::from_ref(case),
        g.precision,
        g.k_steps,
        trace_req,
    )?;
    let metrics = crate::metrics::finish(case, &r.raw[0]);
    if let (Some(path), Some(rows)) = (&args.out, &r.trace) {
        let mut f = AtomicFile::create(path)?;
        let io = |e| Error::io(path, e);
        writeln!(f.writer(), "{}", trace::COLUMNS).map_err(io)?;
        for (k, row) in rows.iter().enumerate() {
            let t = (k as u64 * args.every as u64) as f64 * case.dt_s;
            writeln!(f.writer(), "{}", trace::row(t, row)).map_err(io)?;
        }
        crate::output::commit(f, args.overwrite)?;
    }
    print_metrics(&metrics, start.elapsed().as_secs_f64(), &g.info());
    Ok(())
}

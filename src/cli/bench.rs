//! `rotorsweep bench`: case-steps per second of the GPU and CPU paths on the same cases, their
//! ratio, and the work of one case-step (for the FLOP model in docs/PERFORMANCE.md).
//!
//! The cases are the grid of `sweeps/bench.toml`: P x D x F, Jiles–Atherton, 20,000 steps of
//! 1e-5 s, 16 x 16 x 16 = 4096 cases by default (`--cases N` takes the first N of a grid just
//! large enough); `--spinning` runs the same grid spinning at 18,000 rpm (unbalance).

use super::backend_args::BackendArgs;
use crate::backend::{Backend, CpuBackend};
use crate::case::{Case, CaseParams, Scenario};
use crate::error::Error;
use crate::physics::material::take_solve_work;

/// Flags of `bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub backend: BackendArgs,
    /// Number of cases.
    #[arg(long, default_value_t = 4096)]
    pub cases: usize,
    /// The spinning variant (unbalance at 18,000 rpm, n_cells 4) instead of the standstill step.
    #[arg(long)]
    pub spinning: bool,
    /// Skip the CPU reference run (GPU only).
    #[arg(long)]
    pub no_cpu: bool,
}

/// The bench grid (`sweeps/bench.toml`): P, D and F axes, `n` cases.
pub fn bench_cases(n: usize, spinning: bool) -> Result<Vec<Case>, Error> {
    let side = (1..).find(|s: &usize| s * s * s >= n).unwrap_or(1);
    let axis = |lo: f64, hi: f64, j: usize| {
        if side == 1 {
            lo
        } else {
            lo + (hi - lo) * j as f64 / (side - 1) as f64
        }
    };
    let mut out = Vec::with_capacity(n);
    'grid: for ip in 0..side {
        for id in 0..side {
            for iforce in 0..side {
                if out.len() == n {
                    break 'grid;
                }
                let mut p = CaseParams::new(if spinning {
                    Scenario::Unbalance
                } else {
                    Scenario::Step
                });
                p.p_a_per_m = axis(8000.0, 16000.0, ip);
                p.d_as_per_m = axis(60.0, 160.0, id);
                p.force_n = axis(50.0, 300.0, iforce);
                p.t_end_s = Some(0.2);
                out.push(p.resolve()?);
            }
        }
    }
    Ok(out)
}

fn timed(b: &dyn Backend, cases: &[Case]) -> Result<(f64, u64), Error> {
    let t = std::time::Instant::now();
    let m = b.run(cases, &|_| {})?;
    let wall = t.elapsed().as_secs_f64();
    Ok((wall, m.iter().map(|x| x.steps as u64).sum()))
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> Result<(), Error> {
    if args.cases == 0 {
        return Err(Error::Input("--cases 0: must be at least 1".into()));
    }
    let cases = bench_cases(args.cases, args.spinning)?;
    let chosen = args.backend.open("auto", false)?;
    let info = chosen.backend.info();
    let variant = if args.spinning {
        "spinning 18000 rpm"
    } else {
        "standstill step"
    };
    println!(
        "bench: {} cases x {} steps ({variant}), JA",
        cases.len(),
        cases[0].n_steps
    );
    let (wall, steps) = timed(chosen.backend.as_ref(), &cases)?;
    let rate = steps as f64 / wall;
    println!(
        "{} {} on {} ({}): {:.3} s, {:.4e} case-steps/s",
        info.backend, info.precision, info.adapter, info.device_type, wall, rate
    );
    if info.backend == "gpu" && !args.no_cpu {
        let cpu = CpuBackend::new(args.backend.threads)?;
        let (cw, cs) = timed(&cpu, &cases)?;
        let crate_ = cs as f64 / cw;
        println!(
            "cpu f64 on {}: {:.3} s, {:.4e} case-steps/s",
            cpu.info().adapter,
            cw,
            crate_
        );
        println!("ratio gpu/cpu = {:.3}", rate / crate_);
    }
    // work of one case-step, measured on the CPU path over a sample
    let sample: Vec<Case> = cases
        .iter()
        .step_by((cases.len() / 16).max(1))
        .cloned()
        .collect();
    take_solve_work();
    let steps: u64 = sample
        .iter()
        .map(|c| crate::cpu::run_case(c).0.steps as u64)
        .sum();
    let w = take_solve_work();
    let per = |x: u64| x as f64 / steps as f64;
    println!(
        "work per case-step (CPU, {} sampled cases, both passes): {:.2} JA solves, {:.2} Newton iterations, {:.2} RK4 sub-steps, {:.2} Langevin evaluations",
        sample.len(),
        per(w.solves),
        per(w.iterations),
        per(w.sub_steps),
        per(w.slopes)
    );
    Ok(())
}

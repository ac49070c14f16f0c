//! `rotorsweep bench`: case-steps per second of the GPU and CPU paths on the same cases, their
//! ratio, and the work of one case-step (for the FLOP model in docs/PERFORMANCE.md).
//!
//! The cases are `sweeps/bench.toml` (compiled in): P x D x F, Jiles–Atherton, 20,000 steps
//! of 1e-5 s, 16 x 16 x 16 = 4096 cases (`--cases N` takes the first N, repeating the grid
//! beyond 4096); `--spinning` runs the same grid spinning at 18,000 rpm (unbalance).

use super::backend_args::BackendArgs;
use crate::backend::{Backend, CpuBackend};
use crate::case::{Case, Scenario};
use crate::error::Error;
use crate::physics::material::SolveWork;
use crate::sweep::engine::resolve_case;
use crate::sweep::file;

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

/// The bench sweep, compiled in (the file `sweeps/bench.toml`).
pub const BENCH_TOML: &str = include_str!("../../sweeps/bench.toml");

/// The first `n` cases of `sweeps/bench.toml` (P x D x F, 4096 cases), repeated cyclically
/// when `n` is larger; `spinning` turns them into the unbalance scenario at 18,000 rpm.
pub fn bench_cases(n: usize, spinning: bool) -> Result<Vec<Case>, Error> {
    let mut plan = file::parse(std::path::Path::new("sweeps/bench.toml"), BENCH_TOML)?;
    if spinning {
        plan.scenario = Scenario::Unbalance;
        plan.base.scenario = Scenario::Unbalance;
        plan.base.rpm = Some(18_000.0);
    }
    let grid: Vec<Case> = (0..plan.n_cases.min(n as u64))
        .map(|i| resolve_case(&plan, i).map(|(_, c)| c))
        .collect::<Result<_, _>>()?;
    Ok((0..n).map(|i| grid[i % grid.len()].clone()).collect())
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
    let mut w = SolveWork::default();
    let steps: u64 = sample
        .iter()
        .map(|c| crate::cpu::run_case_counted(c, &mut w).0.steps as u64)
        .sum();
    let per = |x: u64| x as f64 / steps as f64;
    println!(
        "work per case-step (CPU, {} sampled cases, one pass): {:.2} JA solves, {:.2} Newton iterations, {:.2} RK4 sub-steps, {:.2} slope evaluations, {:.2} Langevin evaluations",
        sample.len(),
        per(w.solves),
        per(w.iterations),
        per(w.sub_steps),
        per(w.slopes),
        per(w.langevin)
    );
    Ok(())
}

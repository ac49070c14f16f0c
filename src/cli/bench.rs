//! `rotorsweep bench`: side by side in one run, for the chosen backend and (when that is a GPU)
//! the f64 CPU reference: case-steps per second of the integration work actually done (the
//! steps each case ran: one pass, touchdowns stop early), then the wall time of the whole
//! sweep `sweeps/bench.toml` through the sweep engine (linear-analysis columns and `cases.csv`
//! included, with its split into integration, columns and I/O), and the work of one case-step
//! (for the FLOP model in docs/PERFORMANCE-GPU.md).
//!
//! The cases are `sweeps/bench.toml` (compiled in): P x D x F, Jiles–Atherton, 20,000 steps
//! of 1e-5 s, 16 x 16 x 16 = 4096 cases (`--cases N` takes the first N, repeating the grid
//! beyond 4096 for the integration; the sweep runs the first min(N, 4096) cases);
//! `--spinning` runs the same grid spinning at 18,000 rpm (unbalance; integration only).
//!
//! Beside the integration it prints the linear columns' CPU cost per case (one thread, in
//! process, best of 3 over a 3 x 3 P x D grid of the paper rotor, JA): the standstill columns
//! and the speed-range columns (25 speeds, refined), each with the ideal chain and with the
//! realistic one (10 kHz sensor, 50 us delay, 1.5 kHz amplifier; issue 28).

use crate::cli::backend_args::BackendArgs;
use model::backend::{Backend, CpuBackend};
use model::case::{Case, Scenario};
use model::error::Error;
use model::physics::material::SolveWork;
use sweep::engine::resolve_case;
use sweep::file;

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
    /// Skip the whole-sweep runs (integration only).
    #[arg(long)]
    pub no_sweep: bool,
    /// Cases per chunk of the whole-sweep runs (default: as `sweep`).
    #[arg(long, value_name = "N")]
    pub chunk: Option<u64>,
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

/// A backend to time: its label and the backend.
struct Timed<'a> {
    label: String,
    backend: &'a dyn Backend,
    gpu: Option<&'a gpu::GpuBackend>,
}

/// The first `n` cases of `sweeps/bench.toml` run as a sweep through the engine into a
/// temporary folder (removed after): the summary's timing.
fn whole_sweep(path: &Timed, n: usize, chunk: Option<u64>) -> Result<sweep::engine::Timing, Error> {
    use sweep::engine::{self, DEFAULT_CHUNK, RunOptions};
    let plan = file::parse(std::path::Path::new("sweeps/bench.toml"), BENCH_TOML)?;
    let validated = engine::validate(&plan, 0..plan.n_cases.min(n as u64))?;
    let out = std::env::temp_dir().join(format!(
        "rotorsweep-bench-{}-{}",
        std::process::id(),
        path.backend.info().backend
    ));
    let _ = std::fs::remove_dir_all(&out);
    let chunk = chunk.unwrap_or(match path.gpu {
        Some(g) => g.auto_chunk(validated.largest),
        None => DEFAULT_CHUNK as u64,
    });
    let opts = RunOptions {
        out: out.clone(),
        sweep_file: "sweeps/bench.toml".into(),
        sweep_text: BENCH_TOML.into(),
        shard: None,
        resume: false,
        chunk,
        quiet: true,
        repair: false,
        allow_mixed: false,
    };
    let r = engine::run(&plan, &validated, path.backend, &opts);
    let _ = std::fs::remove_dir_all(&out);
    Ok(r?.timing)
}

/// Runs `bench`.
pub fn run(args: &BenchArgs) -> Result<(), Error> {
    if args.cases == 0 {
        return Err(Error::Input("--cases 0: must be at least 1".into()));
    }
    if let Some(c) = args.chunk
        && !(1..=sweep::engine::MAX_CHUNK).contains(&c)
    {
        return Err(Error::Input(format!(
            "--chunk {c}: must be 1 to {} cases",
            sweep::engine::MAX_CHUNK
        )));
    }
    let cases = bench_cases(args.cases, args.spinning)?;
    let chosen = args.backend.open("auto", false)?;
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
    let label = |b: &dyn Backend| {
        let i = b.info();
        format!(
            "{} {} on {} ({})",
            i.backend, i.precision, i.adapter, i.device_type
        )
    };
    let cpu;
    let mut paths = vec![Timed {
        label: label(chosen.backend.as_ref()),
        backend: chosen.backend.as_ref(),
        gpu: chosen.gpu.as_deref(),
    }];
    if chosen.gpu.is_some() && !args.no_cpu {
        cpu = CpuBackend::new(args.backend.threads)?;
        paths.push(Timed {
            label: label(&cpu),
            backend: &cpu,
            gpu: None,
        });
    }
    println!("integration (case-steps actually run, one pass):");
    let mut rates = Vec::new();
    for p in &paths {
        let (wall, steps) = timed(p.backend, &cases)?;
        rates.push(steps as f64 / wall);
        println!(
            "  {}: {wall:.3} s, {steps} case-steps, {:.4e} case-steps/s",
            p.label,
            steps as f64 / wall
        );
    }
    if let [gpu, cpu] = rates[..] {
        println!("  speed ratio gpu/cpu (case-steps/s) = {:.3}", gpu / cpu);
    }
    print_linear_cost()?;
    if !args.no_sweep && !args.spinning {
        print_sweeps(&paths, args.cases.min(4096), args.chunk)?;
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
        .map(|c| model::cpu::run_case_counted(c, &mut w).0.steps as u64)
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

/// The linear columns' cost per case (module doc): standstill and speed range, ideal and
/// realistic chain, best of 3 passes over 9 cases, one thread.
fn print_linear_cost() -> Result<(), Error> {
    use model::analysis::linear::{IsoZones, SpeedRange, analyse_with};
    use model::case::CaseParams;
    let mut ideal = Vec::new();
    let mut chain = Vec::new();
    for p_gain in [4000.0, 12039.0, 40000.0] {
        for d_gain in [30.0, 111.0, 400.0] {
            let mut p = CaseParams::new(Scenario::Step);
            p.p_a_per_m = p_gain;
            p.d_as_per_m = d_gain;
            ideal.push(p.resolve()?);
            p.sensor_cutoff_hz = 1e4;
            p.delay_s = 5e-5;
            p.amp_bandwidth_hz = 1.5e3;
            chain.push(p.resolve()?);
        }
    }
    let zones = IsoZones::default();
    let range = SpeedRange::default();
    let per_case = |cases: &[Case], r: Option<&SpeedRange>| {
        (0..3)
            .map(|_| {
                let t = std::time::Instant::now();
                for c in cases {
                    std::hint::black_box(analyse_with(c, &zones, r));
                }
                t.elapsed().as_secs_f64() / cases.len() as f64
            })
            .fold(f64::INFINITY, f64::min)
    };
    println!(
        "linear columns per case (CPU, one thread, 3 x 3 P x D of the paper rotor, best of 3):"
    );
    for (name, cases) in [("ideal chain", &ideal), ("realistic chain", &chain)] {
        println!(
            "  {name}: standstill {:.1} us, speed range (25 speeds, refined) {:.3} ms",
            1e6 * per_case(cases, None),
            1e3 * per_case(cases, Some(&range))
        );
    }
    Ok(())
}

/// The whole-sweep lines: each path's wall time of the first `n` cases of sweeps/bench.toml.
fn print_sweeps(paths: &[Timed], n: usize, chunk: Option<u64>) -> Result<(), Error> {
    println!("whole sweep (sweeps/bench.toml, {n} cases, linear columns and cases.csv included):");
    let mut walls = Vec::new();
    for p in paths {
        let t = whole_sweep(p, n, chunk)?;
        walls.push(t.wall_s);
        println!(
            "  {}: {:.3} s wall (integration {:.3} s, columns {:.3} s, io {:.3} s, overlapped; chunk {}{})",
            p.label,
            t.wall_s,
            t.integrate_s,
            t.columns_s,
            t.io_s,
            t.chunk,
            if t.workgroup_size > 0 {
                format!(
                    ", workgroup {}, gpu batch {}, {} B a case",
                    t.workgroup_size, t.gpu_batch, t.bytes_per_case
                )
            } else {
                String::new()
            }
        );
    }
    if let [gpu, cpu] = walls[..] {
        println!(
            "  speed ratio gpu/cpu (wall cpu / wall gpu) = {:.3}",
            cpu / gpu
        );
    }
    Ok(())
}

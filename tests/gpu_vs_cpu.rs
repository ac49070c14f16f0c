//! GPU kernel vs the f64 CPU reference on lavapipe (or a real GPU), MODEL.md §7-8: the same
//! step function on both paths. With `CI` set a missing adapter fails the test; without it the
//! test says so and skips.

mod common;
use common::gpu_context as context;

use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu;
use rotorsweep::gpu::ensemble::{self, TraceRequest};
use rotorsweep::gpu::{GpuContext, Precision};
use rotorsweep::metrics::{Metrics, Outcome, RawMetrics, finish};
use rotorsweep::sweep::check::{self, COMPARED, rel};
use rotorsweep::util::SplitMix64;

fn gpu_metrics(
    ctx: &GpuContext,
    cases: &[Case],
    p: Precision,
    k: u32,
) -> (Vec<Metrics>, Vec<RawMetrics>) {
    let r = ensemble::run(ctx, cases, p, k, None).expect("gpu run");
    assert_eq!(r.raw.len(), cases.len(), "GPU results: one per case");
    (
        cases
            .iter()
            .zip(&r.raw)
            .map(|(c, raw)| finish(c, raw))
            .collect(),
        r.raw,
    )
}

/// Random cases spanning stable, unsettled, touchdown and diverging outcomes, standstill and
/// spinning, linear and JA.
fn random_cases(rng: &mut SplitMix64, n: usize, t_end: f64) -> Vec<Case> {
    let mut out = Vec::new();
    while out.len() < n {
        let spin = rng.below(2) == 1;
        let mut p = CaseParams::new(if spin {
            Scenario::Unbalance
        } else {
            Scenario::Step
        });
        p.material = if rng.below(3) == 0 {
            MaterialKind::Linear
        } else {
            MaterialKind::Ja
        };
        p.p_a_per_m = rng.uniform(-2000.0, 30000.0);
        p.d_as_per_m = rng.uniform(5.0, 250.0);
        p.tau_d_s = rng.uniform(0.3e-3, 6e-3);
        p.force_n = rng.uniform(0.0, 350.0);
        p.i0_a = rng.uniform(1.0, 4.0);
        p.t_end_s = Some(t_end);
        p.t_step_s = 0.002;
        if spin {
            p.rpm = Some(rng.uniform(3000.0, 20000.0));
            p.n_cells = 4 * (1 + rng.below(4) as u32);
            p.unbalance_scale = rng.uniform(0.5, 200.0);
        }
        let diverging = rng.below(8) == 0;
        if let Ok(mut c) = p.resolve() {
            if diverging {
                make_diverge(&mut c);
            }
            out.push(c);
        }
    }
    out
}

/// Makes a resolved case diverge in the kernel: tau_d = 2e-6 s with dt = 1e-5 s, five times
/// the derivative filter's RK4 limit (dt / tau_d <= 2.785, `case::RK4_FILTER_LIMIT`), so the
/// filter state grows by R(5) = 13.7 a step until it is non-finite (MODEL.md §8:
/// `diverged`). `CaseParams::resolve` refuses such a case, so it is set on the resolved case:
/// these tests check how the kernel handles a non-finite state, not input checking.
fn make_diverge(c: &mut Case) {
    c.ctrl.tau_d_s = 2e-6;
    assert!(c.dt_s > rotorsweep::case::RK4_FILTER_LIMIT * c.ctrl.tau_d_s);
}

/// The `--check` bar of `sweep` (crates/sweep/src/check.rs) over every case: returns the worst
/// relative difference of a judged metric and the number of outcome mismatches (each allowed
/// only near a threshold, f32 only).
fn compare(cpu: &[Metrics], gpu: &[Metrics], cases: &[Case], p: Precision) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut mismatched_outcomes = 0;
    assert_eq!(
        (cpu.len(), gpu.len()),
        (cases.len(), cases.len()),
        "results per case"
    );
    for (i, ((a, b), c)) in cpu.iter().zip(gpu).zip(cases).enumerate() {
        for row in check::compare(i as u64, c, b, a, p) {
            assert!(
                !row.fails,
                "case {i} {}: gpu {} cpu {} rel {:e}\n{c:?}",
                row.metric, row.gpu, row.cpu, row.rel
            );
            if row.metric == "outcome" && row.gpu != row.cpu {
                println!(
                    "case {i}: outcome cpu {} gpu {} (allowed: near a threshold)",
                    row.cpu, row.gpu
                );
                mismatched_outcomes += 1;
            } else if row.rel.is_finite()
                && matches!(a.outcome, Outcome::Stable | Outcome::Unsettled)
                && a.outcome == b.outcome
            {
                let (x, y): (f64, f64) = (row.cpu.parse().unwrap(), row.gpu.parse().unwrap());
                let floor = if row.metric == "max_current_a" {
                    2e-4
                } else {
                    2e-8
                };
                if p == Precision::F64 || (x - y).abs() > floor {
                    worst = worst.max(row.rel);
                }
            }
        }
    }
    (worst, mismatched_outcomes)
}

fn outcome_counts(m: &[Metrics]) -> String {
    Outcome::ALL
        .iter()
        .map(|o| {
            format!(
                "{}={}",
                o.name(),
                m.iter().filter(|x| x.outcome == *o).count()
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// f64 kernel vs CPU: 1e-9 relative on every compared metric, outcomes identical.
#[test]
fn gpu_f64_matches_cpu() {
    let Some(ctx) = context(true) else { return };
    let mut rng = SplitMix64::from_time();
    println!("seed {}", rng.seed());
    let cases = random_cases(&mut rng, 48, 0.03);
    let cpu_m: Vec<Metrics> = cases.iter().map(|c| cpu::run_case(c).0).collect();
    let (gpu_m, _) = gpu_metrics(&ctx, &cases, Precision::F64, ctx.default_k_steps());
    println!("outcomes: {}", outcome_counts(&cpu_m));
    let (worst, mism) = compare(&cpu_m, &gpu_m, &cases, Precision::F64);
    println!("f64: worst relative difference {worst:.3e} (bar 1e-9), outcome mismatches {mism}");
    assert_eq!(mism, 0);
    // Fig. 13 quantities (the residual force needs the final ring state read back): the step
    // cases define them, both paths write NaN in the unbalance cases
    let mut worst13 = 0.0f64;
    let mut step13 = 0;
    for ((a, b), case) in cpu_m.iter().zip(&gpu_m).zip(&cases) {
        const FIG13: [&str; 4] = [
            "fig13_total_force_n",
            "fig13_residual_force_n",
            "fig13_current_a",
            "fig13_peak_current_a",
        ];
        if case.scenario != Scenario::Step {
            for n in FIG13 {
                assert!(
                    a.get(n).unwrap().is_nan() && b.get(n).unwrap().is_nan(),
                    "{n} defined in a {:?} case",
                    case.scenario
                );
            }
        } else if matches!(a.outcome, Outcome::Stable | Outcome::Unsettled) {
            step13 += 1;
            for n in FIG13 {
                let r = rel(a.get(n).unwrap(), b.get(n).unwrap());
                assert!(
                    r <= 1e-9 || (a.get(n).unwrap() - b.get(n).unwrap()).abs() < 1e-12,
                    "{n}: {r:e}"
                );
                worst13 = worst13.max(r);
            }
        }
    }
    println!(
        "f64 Fig. 13 quantities of {step13} settled step cases: worst relative difference {worst13:.3e} (bar 1e-9)"
    );
}

/// f32 kernel vs CPU: the --check bar (2e-3 relative or 2e-8 m / 2e-4 A absolute).
#[test]
fn gpu_f32_matches_cpu() {
    let Some(ctx) = context(false) else { return };
    let mut rng = SplitMix64::from_time();
    println!("seed {}", rng.seed());
    let cases = random_cases(&mut rng, 48, 0.03);
    let cpu_m: Vec<Metrics> = cases.iter().map(|c| cpu::run_case(c).0).collect();
    let (gpu_m, _) = gpu_metrics(&ctx, &cases, Precision::F32, ctx.default_k_steps());
    println!("outcomes: {}", outcome_counts(&cpu_m));
    let (worst, mism) = compare(&cpu_m, &gpu_m, &cases, Precision::F32);
    println!(
        "f32: worst relative difference beyond the absolute floors {worst:.3e} (bar 2e-3), outcome mismatches near thresholds {mism}"
    );
    let all_worst = cpu_m
        .iter()
        .zip(&gpu_m)
        .filter(|(a, b)| {
            a.outcome == b.outcome && matches!(a.outcome, Outcome::Stable | Outcome::Unsettled)
        })
        .flat_map(|(a, b)| COMPARED.map(|n| rel(a.get(n).unwrap(), b.get(n).unwrap())))
        .fold(0.0f64, f64::max);
    println!("f32: worst relative difference on any compared metric {all_worst:.3e}");
}

fn bits(m: &RawMetrics) -> Vec<u64> {
    let f = [
        m.peak_x_a,
        m.peak_orbit_a,
        m.peak_orbit_b,
        m.final_sum_x_a,
        m.final_orbit_a,
        m.final_orbit_b,
        m.max_current,
        m.sum_ctrl_sq,
    ];
    let mut v: Vec<u64> = f.iter().map(|x| x.to_bits()).collect();
    v.extend([
        m.steps as u64,
        m.solves as u64,
        m.solve_failures as u64,
        m.status.code() as u64,
        m.last_exceed_step as u64,
    ]);
    v
}

/// A case's result does not depend on its batch, its position in it, or the steps per
/// dispatch K (bitwise, on one adapter), and a diverging case leaves its neighbours untouched.
#[test]
fn gpu_results_independent_of_batch_position_and_k() {
    let Some(ctx) = context(false) else { return };
    let mut rng = SplitMix64::from_time();
    println!("seed {}", rng.seed());
    let mut cases = random_cases(&mut rng, 12, 0.01);
    let mut bad = CaseParams::new(Scenario::Step);
    bad.t_end_s = Some(0.01);
    bad.t_step_s = 0.002;
    let mut bad = bad.resolve().unwrap();
    make_diverge(&mut bad);
    cases.insert(5, bad);
    for p in [Precision::F32, Precision::F64] {
        if p == Precision::F64 && !ctx.summary.f64 {
            continue;
        }
        let k = ctx.default_k_steps();
        let base = ensemble::run(&ctx, &cases, p, k, None).unwrap().raw;
        let m = finish(&cases[5], &base[5]);
        println!(
            "{}: the inserted case is {:?} after {} steps",
            p.name(),
            m.outcome,
            m.steps
        );
        assert_eq!(m.outcome, Outcome::Diverged);
        for k2 in [1, 7, k / 2] {
            let other = ensemble::run(&ctx, &cases, p, k2, None).unwrap().raw;
            for (i, (a, b)) in base.iter().zip(&other).enumerate() {
                assert_eq!(
                    bits(a),
                    bits(b),
                    "{}: case {i} differs between K = {k} and K = {k2}",
                    p.name()
                );
            }
        }
        let reversed: Vec<Case> = cases.iter().rev().cloned().collect();
        let rev = ensemble::run(&ctx, &reversed, p, k, None).unwrap().raw;
        for (i, a) in base.iter().enumerate() {
            assert_eq!(
                bits(a),
                bits(&rev[cases.len() - 1 - i]),
                "{}: case {i} differs when reversed",
                p.name()
            );
        }
        for (i, c) in cases.iter().enumerate() {
            let alone = ensemble::run(&ctx, std::slice::from_ref(c), p, k, None)
                .unwrap()
                .raw;
            assert_eq!(
                bits(&base[i]),
                bits(&alone[0]),
                "{}: case {i} differs alone vs in the batch",
                p.name()
            );
        }
        println!(
            "{}: {} cases bitwise equal for K in {{1, 7, {}, {k}}}, reversed, and alone",
            p.name(),
            cases.len(),
            k / 2
        );
    }
}

/// The GPU trace of one case equals the CPU trace (f64: to 1e-9 relative).
#[test]
fn gpu_trace_matches_cpu_trace() {
    let Some(ctx) = context(true) else { return };
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.t_end_s = Some(0.01);
    let c = p.resolve().unwrap();
    let r = ensemble::run(
        &ctx,
        std::slice::from_ref(&c),
        Precision::F64,
        ctx.default_k_steps(),
        Some(TraceRequest { case: 0, every: 10 }),
    )
    .unwrap();
    let gpu = r.trace.unwrap();
    let mut cpu_rows = Vec::new();
    let mut cb = |n: u32, tr: &cpu::StepTrace| {
        if n.is_multiple_of(10) {
            let mut row = [0.0; 16];
            row[..4].copy_from_slice(&tr.s);
            row[4..8].copy_from_slice(&tr.f_amb);
            for j in 0..4 {
                row[8 + 2 * j] = tr.coil[j][0];
                row[9 + 2 * j] = tr.coil[j][1];
            }
            cpu_rows.push(row);
        }
    };
    cpu::run_case_traced(&c, Some(&mut cb));
    assert_eq!(gpu.len(), cpu_rows.len());
    let mut worst = 0.0f64;
    for (a, b) in cpu_rows.iter().zip(&gpu) {
        for j in 0..16 {
            if (a[j] - b[j]).abs() > 1e-15 {
                worst = worst.max(rel(a[j], b[j]));
            }
        }
    }
    println!(
        "trace rows {}: worst relative difference {worst:.3e} (bar 1e-9)",
        gpu.len()
    );
    assert!(worst <= 1e-9);
}

/// Batches beyond the adapter's buffer limits are split: with the binding limit lowered to a
/// few cases' state (or one case's x_A history or the trace, whichever is largest), the results are bitwise those of one batch (and a trace still maps to
/// its case).
#[test]
fn gpu_batches_split_at_buffer_limits() {
    let Some(mut ctx) = context(false) else {
        return;
    };
    let mut rng = SplitMix64::from_time();
    println!("seed {}", rng.seed());
    let cases = random_cases(&mut rng, 11, 0.005);
    let k = ctx.default_k_steps();
    let whole = ensemble::run(
        &ctx,
        &cases,
        Precision::F32,
        k,
        Some(TraceRequest { case: 9, every: 50 }),
    )
    .unwrap();
    let state_bytes = std::mem::size_of::<rotorsweep::gpu::layout::f32_layout::GpuState>() as u64;
    // one case's buffers and the trace must still fit a binding (else the run is refused)
    let history = ensemble::case_bytes(Precision::F32, ensemble::largest_case(&cases)).history;
    let trace =
        cases[9].n_steps.div_ceil(50) as u64 * rotorsweep::gpu::limits::TRACE_WIDTH as u64 * 4;
    let limit = (3 * state_bytes).max(history).max(trace);
    ctx.limits.max_storage_buffer_binding_size = limit;
    let split = ensemble::run(
        &ctx,
        &cases,
        Precision::F32,
        k,
        Some(TraceRequest { case: 9, every: 50 }),
    )
    .unwrap();
    for (i, (a, b)) in whole.raw.iter().zip(&split.raw).enumerate() {
        assert_eq!(
            bits(a),
            bits(b),
            "case {i} differs when split at a binding limit of 3 states"
        );
    }
    assert_eq!(whole.trace, split.trace, "trace of case 9");
    assert!(
        split.sizing.batch < cases.len() as u64,
        "split into batches of {}",
        split.sizing.batch
    );
    println!(
        "{} cases split at a binding limit of {} B (3 states, or the longest x_A history or the trace if larger): batches of {}, bitwise equal, trace of case 9 equal ({} rows)",
        cases.len(),
        limit,
        split.sizing.batch,
        split.trace.as_ref().map_or(0, |t| t.len())
    );
}

/// A small step sweep on the GPU (lavapipe here): 12 JA cases of 2,000 steps, the six at 600 N
/// touchdowns (cut short: they stop before the others).
const SIZING_SWEEP: &str = r#"
name = "sizing"
scenario = "step"
combine = "grid"
linear = false

[base]
material = "ja"
t_end_s = 0.02
t_step_s = 0.002

[[axis]]
param = "force_n"
values = [100.0, 600.0]

[[axis]]
param = "p_a_per_m"
values = [2000.0, 24000.0]

[[axis]]
param = "d_as_per_m"
values = [20.0, 100.0, 200.0]
"#;

/// Results never depend on how the GPU path sizes its work (issue 9 item 3): the same sweep
/// at two chunk sizes and two workgroup sizes (and the adapter's own choice of both) gives a
/// byte-identical `cases.csv`, and `summary.json` records the chunk, workgroup size and
/// device memory per case that were used; a workgroup size beyond the adapter's limit is
/// refused with exit code 2.
#[test]
fn gpu_sweep_is_independent_of_chunk_and_workgroup_size() {
    let Some(ctx) = context(false) else { return };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), SIZING_SWEEP).unwrap();
    let runs: [(&str, &[&str]); 5] = [
        ("auto", &[]),
        ("c3w1", &["--chunk", "3", "--workgroup-size", "1"]),
        ("c3w64", &["--chunk", "3", "--workgroup-size", "64"]),
        ("c12w1", &["--chunk", "12", "--workgroup-size", "1"]),
        ("c12w64", &["--chunk", "12", "--workgroup-size", "64"]),
    ];
    let mut first: Option<String> = None;
    for (name, flags) in runs {
        let mut args = vec![
            "sweep",
            "s.toml",
            "--backend",
            "gpu",
            "--out",
            name,
            "--quiet",
        ];
        args.extend_from_slice(flags);
        common::ok(&common::rotorsweep_in(&args, d), name);
        let csv = common::read(d.join(name).join("cases.csv"));
        let s: serde_json::Value =
            serde_json::from_str(&common::read(d.join(name).join("summary.json"))).unwrap();
        let t = &s["timing"];
        println!(
            "{name}: chunk {}, workgroup_size {}, gpu_batch {}, bytes_per_case {}, {} rows",
            t["chunk"],
            t["workgroup_size"],
            t["gpu_batch"],
            t["bytes_per_case"],
            csv.lines().count() - 1
        );
        // 2000 steps of x_A history, f32, n_cells 4, no delay
        let size = ensemble::CaseSize {
            n_cells: 4,
            history_steps: 2000,
            n_delay: 0,
            backup: false,
        };
        let expect = ensemble::case_bytes(Precision::F32, size).total();
        assert_eq!(t["bytes_per_case"].as_u64(), Some(expect), "{name}");
        if let [_, chunk, _, w] = flags {
            assert_eq!(t["workgroup_size"].as_u64(), w.parse().ok(), "{name}");
            assert_eq!(t["chunk"].as_u64(), chunk.parse().ok(), "{name}");
            assert_eq!(t["gpu_batch"].as_u64(), chunk.parse().ok(), "{name}");
        } else {
            assert_eq!(
                t["workgroup_size"].as_u64(),
                Some(ctx.occupancy.workgroup_size as u64)
            );
            let cap =
                ensemble::batch_capacity(&ctx, Precision::F32, size).min(ctx.occupancy.max_batch);
            assert_eq!(
                t["chunk"].as_u64(),
                Some(cap),
                "{name}: the adapter's batch"
            );
        }
        assert!(
            csv.contains(",touchdown,"),
            "{name}: the sweep has a touchdown"
        );
        match &first {
            None => first = Some(csv),
            Some(f) => assert!(
                *f == csv,
                "{name}: cases.csv differs from the adapter's choice"
            ),
        }
    }
    let too_big = (rotorsweep::gpu::limits::max_workgroup_size(&ctx.limits) + 1).to_string();
    for bad in ["0", too_big.as_str()] {
        let o = common::rotorsweep_in(
            &[
                "sweep",
                "s.toml",
                "--backend",
                "gpu",
                "--out",
                "bad",
                "--workgroup-size",
                bad,
            ],
            d,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        println!(
            "--workgroup-size {bad}: exit {:?}, {}",
            o.status.code(),
            err.trim()
        );
        assert_eq!(o.status.code(), Some(2), "--workgroup-size {bad}");
        assert!(err.contains("--workgroup-size"), "{err}");
        assert!(!d.join("bad").exists(), "nothing written for a refused run");
    }
}

/// The sweep path sends a chunk's cases to the GPU in order of expected work
/// (`ensemble::work_order`, issue 9 item 4) and returns them in input order: every case's
/// metrics are bitwise those of the unsorted batch.
#[test]
fn gpu_work_order_leaves_results_alone() {
    use rotorsweep::backend::Backend;
    let Some(ctx) = context(false) else { return };
    let mut rng = SplitMix64::from_time();
    println!("seed {}", rng.seed());
    let cases = random_cases(&mut rng, 16, 0.005);
    let order = ensemble::work_order(&cases);
    let moved = order.iter().enumerate().filter(|(k, i)| k != *i).count();
    println!(
        "work order {order:?}: {moved} of {} cases move",
        cases.len()
    );
    assert!(moved > 0, "random cases are not already in work order");
    let k = ctx.default_k_steps();
    let (plain, _) = gpu_metrics(&ctx, &cases, Precision::F32, k);
    let backend = rotorsweep::gpu::GpuBackend::new(None, Precision::F32).unwrap();
    let sorted = backend.run(&cases, &|_| {}).unwrap();
    assert_eq!(plain.len(), sorted.len(), "one result per case");
    for (i, (a, b)) in plain.iter().zip(&sorted).enumerate() {
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {i}");
    }
    println!(
        "{} cases: metrics equal in input and work order",
        cases.len()
    );
}

/// Cases with every combination of the sensor and amplifier chain's elements on and off
/// (MODEL.md §3b: sensor low-pass, delay, amplifier lag, slew limit), step and unbalance.
fn chain_cases() -> Vec<Case> {
    let mut out = Vec::new();
    for bits in 0..16u32 {
        for (k, scenario) in [Scenario::Step, Scenario::Unbalance]
            .into_iter()
            .enumerate()
        {
            let mut p = CaseParams::new(scenario);
            p.t_end_s = Some(0.03);
            p.t_step_s = 0.002;
            p.force_n = 200.0;
            p.material = if (bits + k as u32).is_multiple_of(3) {
                MaterialKind::Linear
            } else {
                MaterialKind::Ja
            };
            if bits & 1 != 0 {
                p.sensor_cutoff_hz = 10e3;
            }
            if bits & 2 != 0 {
                p.delay_s = 5e-5;
            }
            if bits & 4 != 0 {
                p.amp_bandwidth_hz = 1.5e3;
            }
            if bits & 8 != 0 {
                // 1 V (57 A/s): the slew limit binds after the force step
                p.v_dc_v = if k == 0 { 1.0 } else { 48.0 };
            }
            out.push(p.resolve().unwrap());
        }
    }
    out
}

/// The chain on the GPU is the CPU's (MODEL.md §3b): with every element on and off, f64 to
/// 1e-9 relative with the slew-limited step counts identical, f32 within the `--check` bar.
#[test]
fn gpu_matches_cpu_with_every_chain_element_on_and_off() {
    let Some(ctx) = context(false) else { return };
    let cases = chain_cases();
    let cpu_run: Vec<(Metrics, RawMetrics)> = cases.iter().map(cpu::run_case).collect();
    let cpu_m: Vec<Metrics> = cpu_run.iter().map(|r| r.0).collect();
    println!("outcomes: {}", outcome_counts(&cpu_m));
    let limited = cpu_run
        .iter()
        .filter(|r| r.1.slew_limited_steps > 0)
        .count();
    println!(
        "cases with slew-limited steps: {limited} of {}",
        cases.len()
    );
    assert!(limited > 0, "no case reached its slew limit");
    for p in [Precision::F32, Precision::F64] {
        if p == Precision::F64 && !ctx.summary.f64 {
            // as context(true): under CI an adapter without f64 is a failure, not a skip
            assert!(
                std::env::var("CI").is_err(),
                "CI=true: the adapter has no f64"
            );
            println!("f64: the adapter has no f64; skipped");
            continue;
        }
        let (gpu_m, gpu_raw) = gpu_metrics(&ctx, &cases, p, ctx.default_k_steps());
        let (worst, mism) = compare(&cpu_m, &gpu_m, &cases, p);
        println!(
            "{}: worst relative difference {worst:.3e} (bar {}), outcome mismatches {mism}",
            p.name(),
            if p == Precision::F64 { "1e-9" } else { "2e-3" }
        );
        if p == Precision::F64 {
            assert_eq!(mism, 0);
            assert!(worst <= 1e-9);
            for (i, (a, b)) in cpu_run.iter().zip(&gpu_raw).enumerate() {
                assert_eq!(
                    a.1.slew_limited_steps, b.slew_limited_steps,
                    "case {i}: slew-limited steps cpu vs gpu"
                );
            }
        }
    }
}

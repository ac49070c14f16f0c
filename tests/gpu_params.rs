//! The parameters issue 8 made settable (Jiles–Atherton coefficients of Table 6, pole area
//! `a_p_m2`, rotor path `l_r_m`) reach the GPU kernel: with non-default values the kernel
//! (lavapipe or a real GPU) matches the f64 CPU reference as closely as with the defaults
//! (MODEL.md §7-8), and the values change the result (so neither path ignores them). With `CI`
//! set a missing adapter fails the test; without it the test says so and skips.

mod common;
use common::gpu_context as context;

use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu;
use rotorsweep::gpu::ensemble;
use rotorsweep::gpu::{GpuContext, Precision};
use rotorsweep::metrics::{Metrics, Outcome, finish};
use rotorsweep::sweep::check::{self, COMPARED, rel};

/// Step and spinning JA cases, each with default and with changed coefficients.
fn cases() -> (Vec<Case>, Vec<Case>) {
    let mut default = Vec::new();
    let mut changed = Vec::new();
    for (k, scenario) in [Scenario::Step, Scenario::Unbalance, Scenario::Step]
        .into_iter()
        .enumerate()
    {
        let mut p = CaseParams::new(scenario);
        p.material = MaterialKind::Ja;
        p.t_end_s = Some(0.03);
        p.t_step_s = 0.002;
        p.force_n = 150.0;
        if scenario == Scenario::Unbalance {
            p.rpm = Some(12000.0);
            p.unbalance_scale = 50.0;
        }
        default.push(p.resolve().unwrap());
        p.ja_alpha = [0.12, 0.1, 0.14][k];
        p.ja_c = [0.3, 0.1, 0.25][k];
        p.ja_a_a_per_m = [8.5e4, 1.1e5, 9e4][k];
        p.ja_k_a_per_m = [4.5e4, 6e4, 5e4][k];
        p.ja_ms_a_per_m = [1.9e6, 2.1e6, 2.0e6][k];
        p.a_p_m2 = [1.8e-3, 2.2e-3, 2.0e-3][k];
        p.l_r_m = [30e-3, 40e-3, 36e-3][k];
        changed.push(p.resolve().unwrap());
    }
    (default, changed)
}

fn gpu(ctx: &GpuContext, cases: &[Case], p: Precision) -> Vec<Metrics> {
    let r = ensemble::run(ctx, cases, p, ctx.default_k_steps(), None).expect("gpu run");
    cases
        .iter()
        .zip(&r.raw)
        .map(|(c, raw)| finish(c, raw))
        .collect()
}

/// Worst relative GPU-CPU difference over the compared metrics of stable/unsettled cases;
/// outcomes must agree.
fn worst(cpu_m: &[Metrics], gpu_m: &[Metrics]) -> f64 {
    let (mut w, mut compared) = (0.0f64, 0);
    assert_eq!(cpu_m.len(), gpu_m.len(), "one result per case");
    for (i, (a, b)) in cpu_m.iter().zip(gpu_m).enumerate() {
        assert_eq!(a.outcome, b.outcome, "case {i}: outcome");
        if matches!(a.outcome, Outcome::Stable | Outcome::Unsettled) {
            for n in COMPARED {
                let (x, y) = (a.get(n).unwrap(), b.get(n).unwrap());
                assert_eq!(
                    x.is_finite(),
                    y.is_finite(),
                    "case {i} {n}: cpu {x}, gpu {y}"
                );
                if x.is_finite() {
                    w = w.max(rel(x, y));
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 0, "no finite metric was compared");
    w
}

/// f64 kernel with changed JA / a_p / l_r: within 1e-9 of the CPU, like the defaults; and the
/// changed values move peak_x_a_m (or the final orbit) by more than 1e-3 relative.
#[test]
fn gpu_f64_follows_changed_material_and_magnet_parameters() {
    let Some(ctx) = context(true) else { return };
    let (default, changed) = cases();
    let cpu_d: Vec<Metrics> = default.iter().map(|c| cpu::run_case(c).0).collect();
    let cpu_c: Vec<Metrics> = changed.iter().map(|c| cpu::run_case(c).0).collect();
    for (k, (a, b)) in cpu_d.iter().zip(&cpu_c).enumerate() {
        let n = if default[k].scenario == Scenario::Step {
            "peak_x_a_m"
        } else {
            "final_orbit_b_m"
        };
        let r = rel(a.get(n).unwrap(), b.get(n).unwrap());
        println!(
            "case {k}: {n} default {:e}, changed {:e} (rel {r:.3e})",
            a.get(n).unwrap(),
            b.get(n).unwrap()
        );
        assert!(
            r > 1e-3,
            "case {k}: the changed parameters do not change {n}"
        );
    }
    let wd = worst(&cpu_d, &gpu(&ctx, &default, Precision::F64));
    let wc = worst(&cpu_c, &gpu(&ctx, &changed, Precision::F64));
    println!(
        "f64 GPU vs CPU worst relative difference: defaults {wd:.3e}, changed {wc:.3e} (bar 1e-9)"
    );
    assert!(wd <= 1e-9 && wc <= 1e-9);
}

/// f32 kernel with changed JA / a_p / l_r: within the `sweep --check` bar of the CPU.
#[test]
fn gpu_f32_follows_changed_material_and_magnet_parameters() {
    let Some(ctx) = context(false) else { return };
    let (_, changed) = cases();
    let cpu_c: Vec<Metrics> = changed.iter().map(|c| cpu::run_case(c).0).collect();
    let gpu_c = gpu(&ctx, &changed, Precision::F32);
    let mut w = 0.0f64;
    for (i, ((a, b), c)) in cpu_c.iter().zip(&gpu_c).zip(&changed).enumerate() {
        for row in check::compare(i as u64, c, b, a, Precision::F32) {
            assert!(
                !row.fails,
                "case {i} {}: gpu {} cpu {} beyond the --check bar",
                row.metric, row.gpu, row.cpu
            );
            if row.rel.is_finite() {
                w = w.max(row.rel);
            }
        }
    }
    println!(
        "f32 GPU vs CPU, changed parameters: worst relative difference {w:.3e} (the --check bar)"
    );
}

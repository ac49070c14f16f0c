//! GPU kernel vs the f64 CPU reference with backup bearings (MODEL.md §11), on lavapipe (or a
//! real GPU): a frictionless bounce against the ring (magnets off, a small constant force),
//! the friction whirls of the failure scenario at 18,000 rpm (bore forward, journal backward;
//! one of them runs on to pole touchdown, so the whirl window's rerun is exercised), and
//! `sweep --check` on the small failure sweep `sweeps/paper_failure.toml` in both precisions.
//! With `CI` set a missing adapter fails the test; without it the test says so and skips.
//!
//! "Magnets off": bias i0 = 0 and gains P = D = 0 make every coil command 0, and with linear
//! material B = 0, so every bearing force is 0 (as in tests/backup_bearings.rs).

mod common;
use common::gpu_context as context;

use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu;
use rotorsweep::gpu::ensemble::{self, TraceRequest};
use rotorsweep::gpu::{GpuContext, Precision};
use rotorsweep::metrics::{Metrics, Outcome, finish};
use rotorsweep::physics::backup::Layout;
use rotorsweep::sweep::check::rel;

/// The contact metrics of MODEL.md §11, by name.
fn contact(m: &Metrics) -> [(&'static str, f64); 6] {
    [
        ("contact_fraction", m.contact_fraction),
        ("peak_contact_force_n", m.peak_contact_force_n),
        ("max_penetration_m", m.max_penetration_m),
        ("whirl_ratio", m.whirl_ratio),
        ("spin_loss_fraction", m.spin_loss_fraction),
        ("final_contact_fraction", m.final_contact_fraction),
    ]
}

/// Relative difference treating two NaNs as equal.
fn diff(a: f64, b: f64) -> f64 {
    if a.is_nan() && b.is_nan() {
        0.0
    } else {
        rel(a, b)
    }
}

/// The step scenario with the magnets off, the backup rings frictionless and a 2 N force at
/// the centre of mass from t = 0: the rotor drifts 0.4 mm onto both rings at 5.1 mm/s, bounces
/// and comes back (the force is 0.4% of the spring's during an impact, so each impact is
/// nearly free).
fn bounce_case() -> Case {
    let mut p = CaseParams::new(Scenario::Step);
    p.i0_a = 0.0;
    p.p_a_per_m = 0.0;
    p.d_as_per_m = 0.0;
    p.material = MaterialKind::Linear;
    p.backup = true;
    p.backup_mu = 0.0;
    p.force_n = 2.0;
    p.t_step_s = 0.0;
    p.t_end_s = Some(0.5);
    p.resolve().unwrap()
}

/// The lowest `x_A` between the first and the second contact of a trace of `x_A` (m).
fn first_apex(x_a: &[f64], c_b: f64) -> f64 {
    let first = x_a.iter().position(|&x| x > c_b).expect("a first contact");
    let after = first + x_a[first..].iter().position(|&x| x <= c_b).unwrap();
    let next = after
        + x_a[after..]
            .iter()
            .position(|&x| x > c_b)
            .expect("a second contact");
    x_a[after..next]
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
}

/// A free impact on the spring-damper rebounds with `e = exp(-pi zeta / sqrt(1 - zeta^2))`,
/// `zeta = c_k / (2 sqrt(k_b m_eff))`, `m_eff = m / 2` (both rings take the rotor in
/// translation); under a constant force the rebound from rest at distance c_b climbs back
/// `e^2 c_b`. The GPU trace of `x_A` in both precisions against the CPU's and that closed form.
#[test]
fn gpu_bounce_matches_cpu_and_restitution() {
    let Some(ctx) = context(true) else {
        return;
    };
    let case = bounce_case();
    let mut x_cpu = Vec::new();
    let mut cb = |_n: u32, tr: &cpu::StepTrace| x_cpu.push(tr.s[0]);
    let (m_cpu, _) = cpu::run_case_traced(&case, Some(&mut cb));
    let c_b = case.backup.clearance_m;
    let m_eff = 0.5 * case.rotor.m_kg;
    let zeta =
        case.backup.damping_ns_per_m / (2.0 * (case.backup.stiffness_n_per_m * m_eff).sqrt());
    let e = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    let want = e * e;
    let apex_cpu = (c_b - first_apex(&x_cpu, c_b)) / c_b;
    println!(
        "m_eff {m_eff:.2} kg, zeta {zeta:.5}, e^2 {want:.5}; CPU: climb-back ratio {apex_cpu:.5}, outcome {}",
        m_cpu.outcome.name()
    );
    // the step scenario ranks `unsettled` (it never settles on the ring) before `contact`
    assert!(m_cpu.contact_fraction > 0.0);
    assert!(
        (apex_cpu - want).abs() < 2e-3 * want,
        "CPU {apex_cpu} vs e^2 {want}"
    );
    for (p, bar) in [(Precision::F64, 1e-10), (Precision::F32, 1e-3)] {
        let r = ensemble::run(
            &ctx,
            std::slice::from_ref(&case),
            p,
            4096,
            Some(TraceRequest { case: 0, every: 1 }),
        )
        .expect("gpu run");
        let x_gpu: Vec<f64> = r.trace.unwrap().iter().map(|row| row[0]).collect();
        assert_eq!(x_gpu.len(), x_cpu.len(), "{}: trace rows", p.name());
        let worst = x_gpu
            .iter()
            .zip(&x_cpu)
            .map(|(g, c)| (g - c).abs() / c_b)
            .fold(0.0, f64::max);
        let apex = (c_b - first_apex(&x_gpu, c_b)) / c_b;
        let m = finish(&case, &r.raw[0]);
        let peak = diff(m.peak_contact_force_n, m_cpu.peak_contact_force_n);
        println!(
            "{}: worst |x_A GPU - CPU| / c_b {worst:.2e} (bar {bar:.0e}); climb-back ratio {apex:.5} (e^2 {want:.5}); peak contact force {:.3} N vs CPU {:.3} N (rel {peak:.1e}); contact fraction {} vs {}",
            p.name(),
            m.peak_contact_force_n,
            m_cpu.peak_contact_force_n,
            m.contact_fraction,
            m_cpu.contact_fraction
        );
        assert!(worst < bar, "{}: x_A differs by {worst:e} of c_b", p.name());
        assert!(
            (apex - want).abs() < 2e-3 * want,
            "{}: {apex} vs e^2 {want}",
            p.name()
        );
        assert!(peak < 10.0 * bar, "{}: peak force rel {peak:e}", p.name());
        assert_eq!(m.outcome, m_cpu.outcome);
    }
}

/// The failure case at 18,000 rpm with friction `mu` and `layout` (defaults otherwise).
fn failure(mu: f64, layout: Layout) -> Case {
    let mut p = CaseParams::new(Scenario::Failure);
    p.rpm = Some(18000.0);
    p.backup_mu = mu;
    p.backup_layout = layout;
    p.resolve().unwrap()
}

/// The friction whirls of the failure scenario: bore mu = 0.1 (bounces and whirls forward on
/// its rings to the end), bore mu = 0.3 (the forward whirl reaches the poles: touchdown, its
/// window found by the rerun), journal mu = 0.1 (backward whirl). f64: outcomes and step counts
/// identical and every contact metric within the `--check` bar 1e-4 (rounding amplified by the
/// impacts); f32: the whirl directions and the touchdown case's whirl ratio within 5e-2.
#[test]
fn gpu_failure_whirls_match_cpu() {
    let Some(ctx) = context(true) else {
        return;
    };
    let cases = vec![
        failure(0.1, Layout::Bore),
        failure(0.3, Layout::Bore),
        failure(0.1, Layout::Journal),
    ];
    let cpu: Vec<Metrics> = cases.iter().map(|c| cpu::run_case(c).0).collect();
    for m in &cpu {
        println!(
            "CPU: {} after {} steps, whirl_ratio {:.5}, peak contact {:.1} N",
            m.outcome.name(),
            m.steps,
            m.whirl_ratio,
            m.peak_contact_force_n
        );
    }
    assert_eq!(
        cpu[1].outcome,
        Outcome::Touchdown,
        "mu = 0.3 whirls onto the poles"
    );
    assert!(cpu[0].whirl_ratio > 0.0 && cpu[1].whirl_ratio > 0.0 && cpu[2].whirl_ratio < 0.0);
    for p in [Precision::F64, Precision::F32] {
        let r = ensemble::run(&ctx, &cases, p, 4096, None).expect("gpu run");
        let gpu: Vec<Metrics> = cases
            .iter()
            .zip(&r.raw)
            .map(|(c, raw)| finish(c, raw))
            .collect();
        let mut worst = 0.0f64;
        for (k, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
            println!(
                "{} case {k}: {} after {} steps (CPU {} after {}), whirl_ratio {:.5} (CPU {:.5})",
                p.name(),
                g.outcome.name(),
                g.steps,
                c.outcome.name(),
                c.steps,
                g.whirl_ratio,
                c.whirl_ratio
            );
            if p == Precision::F64 {
                assert_eq!((g.outcome, g.steps), (c.outcome, c.steps), "case {k}");
                for ((name, a), (_, b)) in contact(g).iter().zip(contact(c).iter()) {
                    let d = diff(*a, *b);
                    worst = worst.max(d);
                    assert!(d <= 1e-4, "case {k} {name}: GPU {a} CPU {b}");
                }
            }
            assert_eq!(
                g.whirl_ratio > 0.0,
                c.whirl_ratio > 0.0,
                "{} case {k}",
                p.name()
            );
        }
        if p == Precision::F64 {
            println!("f64: worst relative difference of a contact metric {worst:.2e} (bar 1e-4)");
        } else {
            let d = rel(gpu[1].whirl_ratio, cpu[1].whirl_ratio);
            println!("f32: touchdown case whirl_ratio rel {d:.2e} (bar 5e-2)");
            assert_eq!(gpu[1].outcome, Outcome::Touchdown);
            assert!(d <= 5e-2);
        }
    }
}

/// `sweep --check` on `sweeps/paper_failure.toml` (3 backup clearances x 3 mu at 18,000 rpm)
/// passes in both precisions with the contact bars of `crates/sweep/src/check.rs`; the check
/// table holds the six contact metrics of every case.
#[test]
fn sweep_check_passes_on_a_small_failure_sweep() {
    let Some(ctx) = context(true) else {
        return;
    };
    drop::<GpuContext>(ctx);
    let tmp = tempfile::tempdir().unwrap();
    for p in ["f64", "f32"] {
        let out = tmp.path().join(p);
        let o = common::run_at_root(&[
            "sweep",
            "sweeps/paper_failure.toml",
            "--backend",
            "gpu",
            "--precision",
            p,
            "--check",
            "--out",
            out.to_str().unwrap(),
        ]);
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        println!("{p}:\n{text}");
        assert!(o.status.success(), "{p}: --check failed");
        let check = std::fs::read_to_string(out.join("check.csv")).unwrap();
        let whirl_rows = check
            .lines()
            .filter(|l| l.contains(",whirl_ratio,"))
            .count();
        println!("{p}: {whirl_rows} whirl_ratio rows in check.csv");
        assert_eq!(whirl_rows, 9);
    }
}

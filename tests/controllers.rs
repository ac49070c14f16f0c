//! The controller elements beyond PD (MODEL.md §3c, issue 24) in the time domain: each law
//! against a closed form or an independent run, printing measured vs expected.

mod common;

use rotorsweep::analysis::controls::resolve_to_run;
use rotorsweep::case::{Case, CaseParams, Scenario};
use rotorsweep::cpu::{self, StepTrace};
use rotorsweep::metrics::{Metrics, Outcome};

/// Runs `c` on the CPU, keeping every step's trace.
fn traced(c: &Case) -> (Metrics, Vec<StepTrace>) {
    let mut rows = Vec::with_capacity(c.n_steps as usize);
    let mut keep = |_: u32, tr: &StepTrace| rows.push(*tr);
    let (m, _) = cpu::run_case_traced(c, Some(&mut keep));
    (m, rows)
}

fn case(p: &CaseParams) -> Case {
    resolve_to_run(p).unwrap()
}

/// Integral action removes the steady offset: the paper's 100 N step on the JA rotor keeps a
/// creeping offset under PD (the force of the slowly magnetising rotor, Fig. 11), and with
/// I > 0 its final x_A is below 1 µm (the integrator's only equilibrium is s_c = 0).
#[test]
fn integral_action_settles_the_step_to_zero_offset() {
    let pd = CaseParams::new(Scenario::Step);
    let m_pd = cpu::run_case(&case(&pd)).0;
    let mut pi = pd.clone();
    pi.i_gain_a_per_m_s = 3e5;
    let m_pi = cpu::run_case(&case(&pi)).0;
    println!(
        "PD: final_x_a {:.4e} m, outcome {:?}; PID (I = 3e5 A/(m s)): final_x_a {:.4e} m (expected |.| < 1e-6), settling {:.4} s, outcome {:?}",
        m_pd.final_x_a_m, m_pd.outcome, m_pi.final_x_a_m, m_pi.settling_time_s, m_pi.outcome
    );
    assert!(m_pd.final_x_a_m.abs() > 5e-6, "PD keeps the offset");
    assert!(m_pi.final_x_a_m.abs() < 1e-6);
    assert_eq!(m_pi.outcome, Outcome::Stable);
}

/// The synchronous rejection at 18000 rpm: the controller stops answering the 1x motion, so
/// the 1x bearing force falls to what the bearings' negative stiffness alone makes (>= 90%
/// less than PD's) and the rotor turns about its inertia axis. Closed form of that orbit
/// (eq. 12 with no 1x bearing force): x = -(m_eps/m) cos th, eta = U_c/(I_p - I_t) cos th
/// (and y, psi with sin), so the orbit radius at bearing k is |-(m_eps/m) + k U_c/(I_p - I_t)|
/// with k = a or b; the remaining negative stiffness k_x moves it by about
/// 2 k_x/(m Omega^2) (a few per cent), so the bar is 10%. With linear material the remaining
/// 1x force is that of the negative stiffness alone, k_x times the orbit at B (the larger),
/// within 5%. (JA: the transported material adds a 1x force of its own that the estimator
/// follows more slowly, so the JA case uses epsilon = 100 1/s, the linear one 20 1/s.)
#[test]
fn notch_removes_the_synchronous_force_and_frees_the_orbit() {
    let pd = CaseParams::new(Scenario::Unbalance);
    let c_pd = case(&pd);
    let m_pd = cpu::run_case(&c_pd).0;
    let mut nt = pd.clone();
    nt.notch_gain_per_s = 100.0;
    let c_nt = case(&nt);
    let m_nt = cpu::run_case(&c_nt).0;
    let r = &c_nt.rotor;
    let eps = r.m_eps_kgm / r.m_kg;
    let tilt = r.u_c_kgm2 / (r.ip_kgm2 - r.it_kgm2);
    let (free_a, free_b) = ((-eps + r.a_m * tilt).abs(), (-eps + r.b_m * tilt).abs());
    let drop = 1.0 - m_nt.sync_force_n / m_pd.sync_force_n;
    println!(
        "JA sync_force_n: PD {:.4} N, notch (eps 100 1/s) {:.4} N: drop {:.2}% (expected >= 90%)",
        m_pd.sync_force_n,
        m_nt.sync_force_n,
        100.0 * drop
    );
    println!(
        "final orbit A: PD {:.4e} m, notch {:.4e} m, free rotor {free_a:.4e} m; B: PD {:.4e} m, notch {:.4e} m, free rotor {free_b:.4e} m",
        m_pd.final_orbit_a_m, m_nt.final_orbit_a_m, m_pd.final_orbit_b_m, m_nt.final_orbit_b_m
    );
    assert_eq!(m_nt.outcome, Outcome::Stable);
    assert!(drop >= 0.9);
    for (got, want) in [
        (m_nt.final_orbit_a_m, free_a),
        (m_nt.final_orbit_b_m, free_b),
    ] {
        assert!((got - want).abs() <= 0.1 * want, "{got} vs {want}");
    }
}

/// x_A after the step's peak: `(peak, overshoot)`, the overshoot being how far x_A swings to
/// the other side of zero after the peak (m, >= 0), and the largest |w| of channel x_A.
fn step_swing(rows: &[StepTrace], n_step: usize) -> (f64, f64, f64) {
    let after = &rows[n_step..];
    let (k_peak, peak) = after
        .iter()
        .enumerate()
        .map(|(k, r)| (k, r.s[0]))
        .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let low = after[k_peak..]
        .iter()
        .map(|r| r.s[0])
        .fold(f64::MAX, f64::min);
    let w = rows.iter().map(|r| r.w[0].abs()).fold(0.0, f64::max);
    (peak, (-low).max(0.0), w)
}

/// Anti-windup by conditional integration: the paper's 300 N step saturates a coil (the
/// amplifier clamps at 10 A); while it is clamped and the error drives the integrator further
/// into the limit the integrator holds, so the rotor returns to 0 with an overshoot past zero
/// of at most 40% of the step's peak (the PID loop's own overshoot; measured 32%). With the
/// rule switched off (a CPU-only case setting) the integrator winds up during the clamp (more
/// than twice the largest |w|) and the overshoot is more than twice as large (measured 117%
/// of the peak): the rule matters.
#[test]
fn anti_windup_bounds_the_recovery_of_a_saturating_step() {
    let mut p = CaseParams::new(Scenario::Step);
    p.force_n = 300.0;
    p.i_gain_a_per_m_s = 3e5;
    let on = case(&p);
    let mut off = on.clone();
    off.control.anti_windup = false;
    let n_step = on.n_step as usize;
    let (m_on, rows_on) = traced(&on);
    let (m_off, rows_off) = traced(&off);
    let held = rows_on.iter().filter(|r| r.hold[0]).count();
    let (peak_on, over_on, w_on) = step_swing(&rows_on, n_step);
    let (peak_off, over_off, w_off) = step_swing(&rows_off, n_step);
    println!(
        "300 N step, I = 3e5 A/(m s): saturated {} ({:.3}% of steps), x_A integrator held on {held} steps",
        m_on.saturated,
        100.0 * m_on.saturated_fraction
    );
    println!(
        "anti-windup on: peak {peak_on:.4e} m, overshoot past 0 {over_on:.4e} m = {:.1}% of peak (bound 40%), max |w| {w_on:.3e} m s, final x_A {:.3e} m",
        100.0 * over_on / peak_on,
        m_on.final_x_a_m
    );
    println!(
        "anti-windup off: peak {peak_off:.4e} m, overshoot past 0 {over_off:.4e} m = {:.1}% of peak, max |w| {w_off:.3e} m s, final x_A {:.3e} m",
        100.0 * over_off / peak_off,
        m_off.final_x_a_m
    );
    assert!(m_on.saturated && held > 0);
    assert!(over_on <= 0.4 * peak_on);
    assert!(over_off > 2.0 * over_on && w_off > 2.0 * w_on);
    assert!(m_on.final_x_a_m.abs() < 1e-6);
}

/// Modal gains equal to (P, D) are the decentralised law up to rounding: sigma and delta with
/// (P, D) give i_A = i_sigma - i_delta = -(P s_A + D (s_A - z_A)/tau_d) in exact arithmetic
/// (the filters are linear). Standstill step and spinning unbalance, with integral action too.
#[test]
fn modal_gains_equal_to_pd_reproduce_the_decentralised_loops() {
    let mut worst = 0.0f64;
    for (scenario, i_gain) in [
        (Scenario::Step, 0.0),
        (Scenario::Unbalance, 0.0),
        (Scenario::Step, 3e5),
    ] {
        let mut p = CaseParams::new(scenario);
        p.t_end_s = Some(0.1);
        p.i_gain_a_per_m_s = i_gain;
        let dec = cpu::run_case(&case(&p)).0;
        p.p_tilt_a_per_m = Some(p.p_a_per_m);
        p.d_tilt_as_per_m = Some(p.d_as_per_m);
        let modal = cpu::run_case(&case(&p)).0;
        assert_eq!(dec.outcome, modal.outcome);
        for name in [
            "peak_x_a_m",
            "final_x_a_m",
            "final_orbit_a_m",
            "final_orbit_b_m",
        ] {
            let (a, b) = (dec.get(name).unwrap(), modal.get(name).unwrap());
            let r = rotorsweep::sweep::check::rel(a, b);
            println!(
                "{scenario:?} I {i_gain:e}: {name} decentralised {a:e}, modal {b:e}, rel {r:.2e}"
            );
            worst = worst.max(r);
        }
    }
    println!("worst relative difference {worst:.2e} (bar 1e-7: rounding, grown over 10^4 steps)");
    assert!(worst <= 1e-7);
}

/// Every element off is the PD law bit for bit (the default case's elements are the off
/// defaults), and the notch and cross-feedback at standstill are inert: a standstill step
/// with epsilon > 0 and kappa != 0 takes the elements' path but gives PD's metrics bit for bit
/// (e = s_c, the channels are the loops, the cross-feedback gain has Omega = 0 in it).
#[test]
fn elements_off_or_inert_are_pd_bit_for_bit() {
    let p = CaseParams::new(Scenario::Step);
    let c = case(&p);
    assert!(c.control.is_pd());
    let mut q = p.clone();
    q.t_end_s = Some(0.1);
    let pd = cpu::run_case(&case(&q)).0;
    q.notch_gain_per_s = 50.0;
    q.cross_feedback = 1.0;
    let inert = case(&q);
    assert!(!inert.control.is_pd());
    let m = cpu::run_case(&inert).0;
    println!(
        "standstill step: PD final_x_a {:e}, with notch and cross-feedback {:e}",
        pd.final_x_a_m, m.final_x_a_m
    );
    assert_eq!(pd.values(), m.values());
}

/// The WGSL twin with every element on matches the CPU: the checked metrics within `sweep
/// --check`'s bars (f64 1e-9 relative, f32 2e-3 beside its floors) and sync_force_n
/// (f64 within 1e-9 relative). Skipped without an adapter (with CI set it fails).
#[test]
fn gpu_matches_cpu_with_every_element_on() {
    use rotorsweep::gpu::{Precision, ensemble};
    let Some(ctx) = common::gpu_context(false) else {
        return;
    };
    let mut cases = Vec::new();
    for (scenario, material, force) in [
        (Scenario::Unbalance, rotorsweep::case::MaterialKind::Ja, 0.0),
        (
            Scenario::Unbalance,
            rotorsweep::case::MaterialKind::Linear,
            0.0,
        ),
        (Scenario::Step, rotorsweep::case::MaterialKind::Ja, 300.0),
    ] {
        let mut p = CaseParams::new(scenario);
        p.material = material;
        p.t_end_s = Some(0.04);
        p.t_step_s = 0.002;
        p.force_n = force;
        p.i_gain_a_per_m_s = 3e5;
        p.p_tilt_a_per_m = Some(14000.0);
        p.d_tilt_as_per_m = Some(130.0);
        p.cross_feedback = 0.5;
        p.notch_gain_per_s = 100.0;
        p.notch_phase_deg = rotorsweep::physics::control::NotchPhase::Deg(10.0);
        cases.push(case(&p));
    }
    let cpu_m: Vec<Metrics> = cases.iter().map(|c| cpu::run_case(c).0).collect();
    let mut precisions = vec![Precision::F32];
    if ctx.summary.f64 {
        precisions.push(Precision::F64);
    }
    for p in precisions {
        let r = ensemble::run(&ctx, &cases, p, ctx.default_k_steps(), None).unwrap();
        for (i, (c, raw)) in cases.iter().zip(&r.raw).enumerate() {
            let g = rotorsweep::metrics::finish(c, raw);
            for row in rotorsweep::sweep::check::compare(i as u64, c, &g, &cpu_m[i], p) {
                println!(
                    "{p:?} case {i} {}: gpu {} cpu {} rel {:.2e}",
                    row.metric, row.gpu, row.cpu, row.rel
                );
                assert!(!row.fails, "{p:?} case {i} {}", row.metric);
            }
            let r = rotorsweep::sweep::check::rel(g.sync_force_n, cpu_m[i].sync_force_n);
            println!(
                "{p:?} case {i} sync_force_n: gpu {} cpu {} rel {r:.2e}",
                g.sync_force_n, cpu_m[i].sync_force_n
            );
            assert!(r <= if p == Precision::F64 { 1e-9 } else { 2e-2 });
        }
    }
}

/// The anti-windup state in `simulate --out`'s trace (CPU): a case with integral action adds
/// the integrator `w_k` and `hold_k` of each channel after the 17 columns, row for row the
/// values of the step (`StepTrace::w`, `hold`) that an independent in-memory run gives, bit
/// for bit; on the saturating 300 N step `hold_1` is 1 on some of the steps the amplifier
/// clamps; `rotorsweep plot` reads the file. A PD case keeps exactly the 17 columns.
#[test]
fn simulate_trace_carries_the_anti_windup_state() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "simulate",
        "--scenario",
        "step",
        "--force",
        "300",
        "--i-gain",
        "3e5",
        "--t-end",
        "0.1",
        "--out",
        "pid.csv",
        "--every",
        "1",
    ];
    let o = common::run_in(&args, tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = tmp.path().join("pid.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let head = text.lines().next().unwrap();
    println!("PID trace header: {head}");
    assert_eq!(head, rotorsweep::trace::header(true));
    let file = rotorsweep::trace::read(&path).unwrap();
    let mut p = CaseParams::new(Scenario::Step);
    p.force_n = 300.0;
    p.i_gain_a_per_m_s = 3e5;
    p.t_end_s = Some(0.1);
    let (_, rows) = traced(&case(&p));
    assert_eq!(file.integral.len(), rows.len());
    let mut held = 0;
    for (k, (got, want)) in file.integral.iter().zip(&rows).enumerate() {
        let expect = rotorsweep::trace::integral_values(want);
        assert_eq!(got, &expect, "row {k}");
        held += (got[4] == 1.0) as usize;
    }
    let w_max = file.integral.iter().map(|r| r[0].abs()).fold(0.0, f64::max);
    let clamped = file
        .rows
        .iter()
        .filter(|r| r[8] >= 10.0 || r[9] >= 10.0)
        .count();
    println!(
        "{} rows: hold_1 = 1 on {held} rows, a coil of x_A at i_sat (10 A) on {clamped} rows, max |w_1| {w_max:.4e} m s (file = in-memory run on every row)",
        rows.len()
    );
    assert!(held > 0 && held <= clamped);
    // the plot command reads the longer form
    let o = common::run_in(&["plot", "pid.csv"], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(tmp.path().join("pid.png").is_file());
    let o = common::run_in(
        &["simulate", "--t-end", "0.02", "--out", "pd.csv"],
        tmp.path(),
    );
    assert!(o.status.success());
    let pd = std::fs::read_to_string(tmp.path().join("pd.csv")).unwrap();
    assert_eq!(pd.lines().next().unwrap(), rotorsweep::trace::COLUMNS);
}

//! The physics core against the paper (MODEL.md §1 and §9): Tables 2 and 4, eq. (10), and the
//! claims of Sec. 5 about the hysteretic suspension. Each test prints measured vs expected.

use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu::{self, StepTrace};
use rotorsweep::metrics::{Metrics, Outcome};
use rotorsweep::physics::flywheel::{FlywheelDesign, RHO_KG_M3, rad_s_to_rpm, sigma_lim_pa};

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Tables 2 and 4: beta = 0.9, h = 0.6 m gives m 61.2 kg, I_p 1.25, I_t 2.46 kg m^2,
/// I_p/I_t ~ 0.5, K 0.468, max speed ~18,000 rpm; eq. (10) equals E/m.
#[test]
fn design_reproduces_tables_2_and_4() {
    let d = FlywheelDesign::new(0.9, Some(0.6));
    let rpm = rad_s_to_rpm(d.omega_max);
    println!(
        "m {:.3} kg (61.2), I_p {:.4} (1.25), I_t {:.4} (2.46), I_p/I_t {:.4} (0.5), K {:.4} (0.468), max {:.1} rpm (18,000), r_i {:.4} m (0.135)",
        d.m_kg,
        d.ip_kgm2,
        d.it_kgm2,
        d.ip_over_it(),
        d.k_shape,
        rpm,
        d.r_i_m
    );
    assert!((d.m_kg - 61.2).abs() < 0.05);
    assert!((d.ip_kgm2 - 1.25).abs() < 0.005);
    assert!((d.it_kgm2 - 2.46).abs() < 0.005);
    assert!((d.ip_over_it() - 0.5).abs() < 0.01);
    assert!((d.k_shape - 0.468).abs() < 0.0005);
    assert!((rpm - 18_000.0).abs() < 15.0);
    assert!((d.r_i_m - 0.135).abs() < 1e-12);
    // eq. (10): E/m = K sigma_lim / rho, with E the kinetic energy at max speed
    let e_over_m = d.energy_wh / d.m_kg;
    let eq10 = d.k_shape * sigma_lim_pa() / RHO_KG_M3 / 3600.0;
    println!(
        "E/m = {e_over_m:.6} Wh/kg, eq. (10) = {eq10:.6} Wh/kg; E = {:.2} Wh (614.7)",
        d.energy_wh
    );
    assert!(rel(e_over_m, eq10) < 1e-12);
    assert!((d.energy_wh - 614.7).abs() < 0.1);
    // without a height, eq. (8) stores exactly 600 Wh
    let d8 = FlywheelDesign::new(0.9, None);
    println!("eq. (8): h = {:.4} m stores {:.6} Wh", d8.h_m, d8.energy_wh);
    assert!(rel(d8.energy_wh, 600.0) < 1e-12);
}

/// MODEL.md §2: the paper rotor's unbalance, m_eps = 2.048e-4 kg m and U_c = 4.506e-5 kg m^2.
#[test]
fn paper_rotor_unbalance() {
    let c = CaseParams::new(Scenario::Unbalance).resolve().unwrap();
    println!(
        "m_eps {:.4e} (2.048e-4), U_c {:.4e} (4.506e-5), a {} b {}",
        c.rotor.m_eps_kgm, c.rotor.u_c_kgm2, c.rotor.a_m, c.rotor.b_m
    );
    assert!(rel(c.rotor.m_eps_kgm, 2.048e-4) < 1e-3);
    assert!(rel(c.rotor.u_c_kgm2, 4.506e-5) < 1e-3);
    assert!((c.rotor.a_m + 0.220).abs() < 1e-12 && c.rotor.b_m == -c.rotor.a_m);
    assert_eq!(c.rpm, 18_000.0);
}

struct Run {
    m: Metrics,
    /// Mean over the final steps of the larger of the two x_A coil currents (A).
    steady_current: f64,
}

fn run(scenario: Scenario, material: MaterialKind, force: f64, dt: Option<f64>) -> Run {
    let mut p = CaseParams::new(scenario);
    p.material = material;
    p.force_n = force;
    if let Some(dt) = dt {
        p.dt_s = dt;
    }
    let c = p.resolve().unwrap();
    let (mut sum, mut n) = ([0.0f64; 2], 0u32);
    let n_final = c.n_final;
    let mut cb = |k: u32, tr: &StepTrace| {
        if k >= n_final {
            sum[0] += tr.coil[0][0];
            sum[1] += tr.coil[0][1];
            n += 1;
        }
    };
    let (m, _) = cpu::run_case_traced(&c, Some(&mut cb));
    Run {
        m,
        steady_current: sum[0].max(sum[1]) / n as f64,
    }
}

/// Sec. 5.1 / MODEL.md §9: at 300 N with JA material the coil current saturates at 10 A, and
/// the steady JA current is below the linear one at 300 N.
#[test]
fn step_300n_saturates_with_hysteresis() {
    let ja = run(Scenario::Step, MaterialKind::Ja, 300.0, None);
    let lin = run(Scenario::Step, MaterialKind::Linear, 300.0, None);
    println!(
        "300 N JA: max current {:.4} A (expected 10 A, saturated), outcome {:?}; steady current JA {:.4} A < linear {:.4} A",
        ja.m.max_current_a, ja.m.outcome, ja.steady_current, lin.steady_current
    );
    assert!(ja.m.saturated && ja.m.max_current_a == 10.0);
    assert!(ja.steady_current < lin.steady_current);
}

/// Sec. 5.1 / MODEL.md §9: at 100 N the JA peak displacement exceeds the linear one, and the
/// steady JA current is below the linear one.
#[test]
fn step_100n_hysteresis_peak_and_current() {
    let ja = run(Scenario::Step, MaterialKind::Ja, 100.0, None);
    let lin = run(Scenario::Step, MaterialKind::Linear, 100.0, None);
    println!(
        "100 N: peak x_A JA {:.4e} m > linear {:.4e} m; steady current JA {:.4} A < linear {:.4} A; outcomes {:?}/{:?}",
        ja.m.peak_x_a_m,
        lin.m.peak_x_a_m,
        ja.steady_current,
        lin.steady_current,
        ja.m.outcome,
        lin.m.outcome
    );
    assert!(ja.m.peak_x_a_m > lin.m.peak_x_a_m);
    assert!(ja.steady_current < lin.steady_current);
    assert_eq!(ja.m.outcome, Outcome::Stable);
    assert_eq!(lin.m.outcome, Outcome::Stable);
}

/// Sec. 5.2 / MODEL.md §9: at 18,000 rpm the steady orbit is an order of magnitude below the
/// 0.8 mm gap (< 0.08 mm), larger at bearing B, with currents below the 5 A rating.
#[test]
fn unbalance_at_18000_rpm() {
    let ja = run(Scenario::Unbalance, MaterialKind::Ja, 0.0, None).m;
    println!(
        "18,000 rpm JA: final orbit A {:.3e} m, B {:.3e} m (< 8e-5, B > A); max current {:.3} A (< 5 A); {:?}",
        ja.final_orbit_a_m, ja.final_orbit_b_m, ja.max_current_a, ja.outcome
    );
    assert!(ja.final_orbit_a_m < 8e-5 && ja.final_orbit_b_m < 8e-5);
    assert!(ja.final_orbit_b_m > ja.final_orbit_a_m);
    assert!(ja.max_current_a < 5.0);
    assert_eq!(ja.outcome, Outcome::Stable);
}

/// Time-step convergence: halving dt changes peak_x_a_m of the 100 N JA step by < 0.5%.
#[test]
fn halving_dt_changes_peak_by_less_than_half_a_percent() {
    let a = run(Scenario::Step, MaterialKind::Ja, 100.0, Some(1e-5))
        .m
        .peak_x_a_m;
    let b = run(Scenario::Step, MaterialKind::Ja, 100.0, Some(5e-6))
        .m
        .peak_x_a_m;
    println!(
        "peak x_A: dt 1e-5 -> {a:.6e} m, dt 5e-6 -> {b:.6e} m, change {:.4}% (bound 0.5%)",
        100.0 * rel(a, b)
    );
    assert!(rel(a, b) < 0.005);
}

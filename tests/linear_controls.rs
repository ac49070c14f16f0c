//! Issue 24: the controller elements of MODEL.md §3c in the linear model
//! (`model::analysis::linear_controls`), each law checked against a closed form or an
//! independent computation, measured vs expected printed.
//!
//! - cross-feedback: kappa = 1 with tau_x -> 0 gives the tilt eigenvalues at rest (the
//!   gyroscopic coupling cancelled, error O(tau_x)); kappa = -1 at Omega gives the
//!   eigenvalues of kappa = 0 at 2 Omega (the gyroscopic terms doubled);
//! - modal gains equal to (P, D) give the decentralised model's eigenvalues and peaks;
//! - integral action adds per loop a slow real pole at -k_i I / (k_i P - k_x) (quasi-static
//!   limit, small I);
//! - the notch: S_j(j Omega) = 1 (the controller ignores the 1x motion, the loop is open at
//!   Omega) and the control current's response to a 1x unbalance force is 0;
//! - the reduced-form sensitivity equals the direct 1 / (1 + L_j) of the state-space matrices
//!   at several frequencies, every element on, with the realistic chain;
//! - the "auto" notch phase puts every estimator pole in the left half plane.

use nalgebra::{Complex, DMatrix, DVector};
use rotorsweep::analysis::linear::{Model, analyse, s2_and_slope, small_signal_gains};
use rotorsweep::analysis::linear_chain::{Delay, build};
use rotorsweep::analysis::linear_controls::{loop_sensitivity, notch_auto_phase_rad};
use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::physics::control::TiltGains;
use std::f64::consts::PI;

fn unbalance(material: MaterialKind) -> Case {
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.material = material;
    p.resolve().unwrap()
}

fn realistic(mut p: CaseParams) -> Case {
    p.sensor_cutoff_hz = 1e4;
    p.delay_s = 5e-5;
    p.amp_bandwidth_hz = 1.5e3;
    p.v_dc_v = 48.0;
    p.resolve().unwrap()
}

/// Closed-loop eigenvalues of `case` at `omega` (rad/s) on both planes.
fn eig(case: &Case, omega: f64) -> Vec<Complex<f64>> {
    let m = Model::new(case, small_signal_gains(case), omega, 2);
    m.eigenvalues(m.a(None)).expect("solved")
}

/// Largest `|got - want| / |want|` over `want`, each matched to its nearest unused `got`.
fn worst_match(want: &[Complex<f64>], got: &[Complex<f64>]) -> f64 {
    let mut used = vec![false; got.len()];
    let mut worst: f64 = 0.0;
    for w in want {
        let k = (0..got.len())
            .filter(|&k| !used[k])
            .min_by(|&a, &b| (got[a] - w).norm().total_cmp(&(got[b] - w).norm()))
            .expect("as many eigenvalues");
        used[k] = true;
        worst = worst.max((got[k] - w).norm() / w.norm());
    }
    worst
}

/// `eig` without its `k` eigenvalues of largest modulus (the cross-feedback's filter poles
/// near -1/tau_x).
fn without_fastest(mut e: Vec<Complex<f64>>, k: usize) -> Vec<Complex<f64>> {
    e.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    e.truncate(e.len() - k);
    e
}

#[test]
fn cross_feedback_kappa_one_cancels_the_gyroscopic_coupling() {
    let mut c = unbalance(MaterialKind::Ja);
    let omega = c.omega;
    let rest = eig(&c, 0.0);
    let plain = worst_match(&rest, &eig(&c, omega));
    println!(
        "kappa = 0: eigenvalues at {:.0} rpm vs at rest differ by {plain:.3e} relative (the gyroscopic split)",
        c.rpm
    );
    c.control.cross_feedback = 1.0;
    let mut last = f64::NAN;
    for tau_x in [1e-5, 1e-6, 1e-7] {
        c.control.cross_feedback_tau_s = tau_x;
        let at_speed = without_fastest(eig(&c, omega), 2);
        let d = worst_match(&rest, &at_speed);
        println!(
            "kappa = 1, tau_x = {tau_x:e} s: at speed vs at rest {d:.3e} relative (expected O(tau_x Omega) = {:.1e})",
            tau_x * omega
        );
        if last.is_finite() {
            let ratio = last / d;
            println!("  error ratio for tau_x / 10: {ratio:.2} (expected ~10)");
            assert!((5.0..20.0).contains(&ratio), "not O(tau_x): {ratio}");
        }
        last = d;
    }
    assert!(last < 1e-3 && last < 1e-2 * plain, "{last} vs {plain}");
}

#[test]
fn cross_feedback_kappa_minus_one_doubles_the_gyroscopic_terms() {
    let mut c = unbalance(MaterialKind::Ja);
    let omega = c.omega;
    let twice = eig(&c, 2.0 * omega);
    let nutation = |e: &[Complex<f64>]| e.iter().map(|l| l.im).fold(0.0, f64::max) / (2.0 * PI);
    let f1 = nutation(&eig(&c, omega));
    c.control.cross_feedback = -1.0;
    c.control.cross_feedback_tau_s = 1e-7;
    let got = without_fastest(eig(&c, omega), 2);
    let d = worst_match(&twice, &got);
    let f2 = nutation(&got);
    println!(
        "kappa = -1 at Omega vs kappa = 0 at 2 Omega: {d:.3e} relative (expected O(tau_x Omega) = {:.1e})",
        1e-7 * omega
    );
    println!(
        "nutation (highest forward whirl) at {:.0} rpm: {f1:.2} Hz with kappa = 0, {f2:.2} Hz with kappa = -1, ratio {:.3} (Omega I_p/I_t dominated: ~2)",
        c.rpm,
        f2 / f1
    );
    assert!(d < 1e-3, "{d}");
    assert!(f2 / f1 > 1.5, "{}", f2 / f1);
}

#[test]
fn modal_gains_equal_to_p_d_are_the_decentralised_law() {
    for (name, c) in [
        ("ideal chain, JA", unbalance(MaterialKind::Ja)),
        ("realistic chain, linear", {
            let mut p = CaseParams::new(Scenario::Unbalance);
            p.material = MaterialKind::Linear;
            realistic(p)
        }),
    ] {
        let mut m = c.clone();
        m.control.tilt = Some(TiltGains {
            p_a_per_m: c.ctrl.p_a_per_m,
            d_as_per_m: c.ctrl.d_as_per_m,
        });
        for omega in [0.0, c.omega] {
            let d = worst_match(&eig(&c, omega), &eig(&m, omega));
            println!(
                "{name}, Omega {omega:.1} rad/s: modal (P, D) vs decentralised eigenvalues {d:.3e} relative (bar 1e-9)"
            );
            assert!(d < 1e-9, "{d}");
        }
        let (a, b) = (
            analyse(&c, &Default::default()),
            analyse(&m, &Default::default()),
        );
        println!(
            "{name}: sensitivity peak {:.12} dB decentralised, {:.12} dB modal",
            a.sensitivity_peak_db, b.sensitivity_peak_db
        );
        assert!((a.sensitivity_peak_db - b.sensitivity_peak_db).abs() < 1e-8);
    }
}

#[test]
fn integral_action_adds_the_quasi_static_pole() {
    let mut p = CaseParams::new(Scenario::Step);
    p.material = MaterialKind::Linear;
    let mut c = p.resolve().unwrap();
    let g = small_signal_gains(&c);
    let k_eff = g.k_i * c.ctrl.p_a_per_m - g.k_x;
    let mut last = f64::NAN;
    for i_gain in [1e4, 1e3, 1e2] {
        c.control.i_gain_a_per_m_s = i_gain;
        let m = Model::new(&c, g, 0.0, 1);
        let e = m.eigenvalues(m.a(None)).unwrap();
        let want = -g.k_i * i_gain / k_eff;
        let mut slow: Vec<f64> = e.iter().filter(|l| l.im == 0.0).map(|l| l.re).collect();
        slow.sort_by(|a, b| b.total_cmp(a));
        let err = slow[..2]
            .iter()
            .map(|l| ((l - want) / want).abs())
            .fold(0.0, f64::max);
        println!(
            "I = {i_gain:e} A/(m s): slowest real poles {:.6} {:.6} 1/s, closed form -k_i I/(k_i P - k_x) = {want:.6} 1/s, relative error {err:.2e}",
            slow[0], slow[1]
        );
        if last.is_finite() {
            assert!(err < 0.2 * last, "error not O(I): {err} after {last}");
        }
        last = err;
    }
    assert!(last < 1e-3, "{last}");
}

/// `(b_j, c_j)` with `A - A_j = b_j c_j^T` (rank one), `b_j` scaled to 1 at its largest entry.
fn rank_one(
    a: &DMatrix<Complex<f64>>,
    aj: &DMatrix<Complex<f64>>,
) -> (DVector<Complex<f64>>, DVector<Complex<f64>>) {
    let d = a - aj;
    let (mut r0, mut c0) = (0, 0);
    for r in 0..d.nrows() {
        for c in 0..d.ncols() {
            if d[(r, c)].norm() > d[(r0, c0)].norm() {
                (r0, c0) = (r, c);
            }
        }
    }
    let b = d.column(c0) / d[(r0, c0)];
    let c = d.row(r0).transpose();
    let resid = (&d - &b * c.transpose()).norm() / d.norm();
    assert!(resid < 1e-12, "A - A_j is not rank one: {resid}");
    (b, c)
}

/// `S_j(jw) = 1 / (1 - c_j^T (jw I - A_j)^-1 b_j)` from the state-space matrices, the
/// delay exact.
fn s_direct(case: &Case, omega: f64, j: usize, w: f64) -> Complex<f64> {
    let g = small_signal_gains(case);
    let a = build(case, &g, omega, 2, None, Delay::Exact(w));
    let aj = build(case, &g, omega, 2, Some(j), Delay::Exact(w));
    let (b, c) = rank_one(&a, &aj);
    let mut m = -aj;
    for d in 0..m.nrows() {
        m[(d, d)] += Complex::new(0.0, w);
    }
    let x = m.lu().solve(&b).unwrap();
    Complex::new(1.0, 0.0) / (Complex::new(1.0, 0.0) - (c.transpose() * x)[(0, 0)])
}

fn every_element(c: &mut Case) {
    c.control.i_gain_a_per_m_s = 2e4;
    c.control.tilt = Some(TiltGains {
        p_a_per_m: 1.2 * c.ctrl.p_a_per_m,
        d_as_per_m: 0.8 * c.ctrl.d_as_per_m,
    });
    c.control.cross_feedback = 0.7;
    c.control.notch_gain_per_s = 20.0;
    c.control.notch_phase_rad = 0.3;
}

#[test]
fn sensitivity_reduced_form_equals_the_direct_loop_form() {
    let mut worst: f64 = 0.0;
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.material = MaterialKind::Linear;
    for chain in [false, true] {
        for element in 0..5 {
            let mut c = if chain {
                realistic(p.clone())
            } else {
                p.clone().resolve().unwrap()
            };
            let mut all = c.clone();
            every_element(&mut all);
            match element {
                0 => c.control.i_gain_a_per_m_s = all.control.i_gain_a_per_m_s,
                1 => c.control.tilt = all.control.tilt,
                2 => c.control.cross_feedback = all.control.cross_feedback,
                3 => {
                    c.control.notch_gain_per_s = all.control.notch_gain_per_s;
                    c.control.notch_phase_rad = all.control.notch_phase_rad;
                }
                _ => c = all,
            }
            for j in 0..4 {
                for f in [3.0, 30.0, 155.0, 299.0, 1000.0, 5000.0] {
                    let w = 2.0 * PI * f;
                    let (a, b) = (
                        loop_sensitivity(&c, c.omega, j, w),
                        s_direct(&c, c.omega, j, w),
                    );
                    worst = worst.max((a - b).norm() / b.norm());
                }
            }
        }
    }
    println!(
        "S_j reduced form vs direct 1/(1 + L_j): worst relative difference {worst:.3e} (bar 1e-9)"
    );
    assert!(worst < 1e-9);
}

#[test]
fn product_form_equals_the_reduced_form_without_delay() {
    let mut c = unbalance(MaterialKind::Linear);
    every_element(&mut c);
    let m = Model::new(&c, small_signal_gains(&c), c.omega, 2);
    let r = m.solve();
    let mut worst: f64 = 0.0;
    for j in 0..4 {
        for f in [3.0, 30.0, 155.0, 299.0, 1000.0, 5000.0] {
            let w = 2.0 * PI * f;
            let prod = s2_and_slope(&r.eig, &r.zeros[j], w).0;
            let red = loop_sensitivity(&c, c.omega, j, w).norm_sqr();
            worst = worst.max((prod - red).abs() / red);
        }
    }
    println!(
        "|S_j|^2 poles/zeros vs reduced form, every element on: worst relative difference {worst:.3e} (bar 1e-6)"
    );
    assert!(worst < 1e-6);
}

#[test]
fn notch_opens_the_loop_at_the_1x_frequency() {
    let mut c = unbalance(MaterialKind::Ja);
    let omega = c.omega;
    let g = small_signal_gains(&c);
    // a forward-rotating unit force on the rotor's centre, x'' + j y'' ... at j Omega
    let response = |c: &Case, j: usize| {
        let a = build(c, &g, omega, 2, None, Delay::Pade);
        let (_, row) = rank_one(&a, &build(c, &g, omega, 2, Some(j), Delay::Pade));
        let mut m = -a;
        for d in 0..m.nrows() {
            m[(d, d)] += Complex::new(0.0, omega);
        }
        let mut f = DVector::zeros(m.nrows());
        f[5] = Complex::new(1.0 / c.rotor.m_kg, 0.0);
        f[7] = Complex::new(0.0, -1.0 / c.rotor.m_kg);
        (row.transpose() * m.lu().solve(&f).unwrap())[(0, 0)].norm()
    };
    let plain: Vec<f64> = (0..4).map(|j| response(&c, j)).collect();
    c.control.notch_gain_per_s = 20.0;
    c.control.notch_phase_rad = notch_auto_phase_rad(&c);
    for (j, plain_j) in plain.into_iter().enumerate() {
        let s = s_direct(&c, omega, j, omega);
        let s_red = loop_sensitivity(&c, omega, j, omega);
        let ratio = response(&c, j) / plain_j;
        println!(
            "loop {j}: S_j(j Omega) direct {s:.3e}, reduced {s_red:.3e} (expected 1: the loop is open at 1x); 1x control current with/without notch {ratio:.3e} (expected 0)"
        );
        assert!((s - 1.0).norm() < 1e-9 && (s_red - 1.0).norm() < 1e-12);
        assert!(ratio < 1e-9);
        // beside the 1x line the loop is closed again
        let off = loop_sensitivity(&c, omega, j, 0.5 * omega);
        assert!((off - 1.0).norm() > 1e-3, "{off}");
    }
}

/// The eigenvalues of `c` with Im > 0 nearest `j Omega` (the notch's estimator poles).
fn estimator_poles(c: &Case) -> Vec<Complex<f64>> {
    let target = Complex::new(0.0, c.omega);
    let mut e: Vec<Complex<f64>> = eig(c, c.omega).into_iter().filter(|l| l.im > 0.0).collect();
    e.sort_by(|a, b| (a - target).norm().total_cmp(&(b - target).norm()));
    e.truncate(4);
    e
}

fn max_re(c: &Case) -> f64 {
    eig(c, c.omega)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn auto_notch_phase_keeps_the_estimator_poles_stable() {
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.material = MaterialKind::Ja;
    for (name, c0) in [
        ("ideal chain", p.clone().resolve().unwrap()),
        ("realistic chain", realistic(p)),
    ] {
        let phi = notch_auto_phase_rad(&c0);
        let pd = max_re(&c0);
        println!(
            "{name}, {:.0} rpm: PD max Re {pd:.3} 1/s; auto phase {:.2} deg",
            c0.rpm,
            phi.to_degrees()
        );
        assert!(pd < 0.0);
        for eps in [5.0, 20.0, 50.0] {
            let mut c = c0.clone();
            c.control.notch_gain_per_s = eps;
            c.control.notch_phase_rad = phi;
            let poles = estimator_poles(&c);
            let want: Vec<Complex<f64>> = (0..4)
                .map(|j| {
                    let s = loop_sensitivity(&c0, c.omega, j, c.omega);
                    Complex::new(0.0, c.omega) - Complex::from_polar(eps, -phi) * s
                })
                .collect();
            let auto = max_re(&c);
            c.control.notch_phase_rad = 0.0;
            let zero = max_re(&c);
            println!(
                "  eps {eps} 1/s: estimator poles {poles:.3?}; single-loop estimate j Omega - eps e^(-j phi) S_j: {want:.3?}; max Re auto {auto:.4}, phi = 0 {zero:.4} 1/s"
            );
            assert!(auto < 0.0, "{name}, eps {eps}: {auto}");
        }
    }
}

/// Herzog's condition is first order in `eps`: with a small gain (2 1/s) the "auto" phase
/// keeps the estimator stable over the speeds, also below the paper rotor's range where
/// `arg S(j Omega)` passes 90 degrees and a phase of 0 fails.
#[test]
fn auto_notch_phase_over_the_speed_range() {
    let eps = 2.0;
    let mut zero_fails = 0;
    let rpms = [
        300.0, 600.0, 900.0, 1500.0, 3000.0, 6000.0, 9000.0, 12000.0, 18000.0,
    ];
    for chain in [false, true] {
        for rpm in rpms {
            let mut p = CaseParams::new(Scenario::Unbalance);
            p.rpm = Some(rpm);
            let c0 = if chain {
                realistic(p)
            } else {
                p.resolve().unwrap()
            };
            let mut c = c0.clone();
            c.control.notch_gain_per_s = eps;
            let phi = notch_auto_phase_rad(&c0);
            c.control.notch_phase_rad = phi;
            let auto = max_re(&c);
            c.control.notch_phase_rad = 0.0;
            let zero = max_re(&c);
            let s = loop_sensitivity(&c0, c0.omega, 0, c0.omega);
            println!(
                "{} {rpm:>6} rpm: S_xA(j Omega) = {:.3} at {:>7.2} deg, auto phase {:>7.2} deg; closed-loop max Re: PD {:.3}, notch auto {auto:.3}, notch phi = 0 {zero:.3} 1/s",
                if chain { "realistic" } else { "ideal    " },
                s.norm(),
                s.arg().to_degrees(),
                phi.to_degrees(),
                max_re(&c0)
            );
            assert!(max_re(&c0) < 0.0 && auto < 0.0, "{rpm} rpm: {auto}");
            zero_fails += (zero >= 0.0) as usize;
        }
    }
    println!(
        "phi = 0 unstable at {zero_fails} of {} speeds, auto at none",
        2 * rpms.len()
    );
    assert!(zero_fails > 0);
}

/// `notch_phase_deg = "auto"` through the parameter table: the case as its run gets it
/// ([`resolve_to_run`]) carries `notch_auto_phase_rad`, `cases.csv` holds that phase in degrees,
/// and the linear analysis of the unprepared case uses the same phase.
#[test]
fn auto_notch_phase_through_the_parameter_table() {
    use rotorsweep::analysis::controls::resolve_to_run;
    use rotorsweep::case::params::{Value, spec};
    use rotorsweep::physics::control::NotchPhase;
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.rpm = Some(300.0);
    p.notch_gain_per_s = 2.0;
    (spec("notch_phase_deg").unwrap().set)(&mut p, Value::Word("auto")).unwrap();
    assert_eq!(p.notch_phase_deg, NotchPhase::Auto);
    let c = resolve_to_run(&p).unwrap();
    let want = notch_auto_phase_rad(&c);
    let column = (spec("notch_phase_deg").unwrap().get)(&p, &c);
    println!(
        "300 rpm, eps 2 1/s: prepared phase {:.4} deg, notch_auto_phase_rad {:.4} deg, cases.csv value {column:?}",
        c.control.notch_phase_rad.to_degrees(),
        want.to_degrees()
    );
    assert_eq!(c.control.notch_phase_rad, want);
    assert_eq!(column, Value::Num(want.to_degrees()));
    assert!(
        want.to_degrees() > 90.0,
        "arg S(j Omega) at 300 rpm is past 90 deg"
    );
    let unprepared = p.resolve().unwrap();
    assert_eq!(unprepared.control.notch_phase_rad, 0.0);
    let (a, b) = (
        analyse(&unprepared, &Default::default()),
        analyse(&c, &Default::default()),
    );
    println!(
        "linear analysis max Re: unprepared {} 1/s, prepared {} 1/s",
        a.max_re_eig_per_s, b.max_re_eig_per_s
    );
    assert_eq!(a, b);
    assert!(b.max_re_eig_per_s < 0.0);
}

/// Over a speed range an "auto" notch phase is the phase of each speed (a speed-scheduled
/// estimator, `with_auto_phase_at`): a standstill case (the step study's, whose own "auto"
/// phase is 0) analysed over a range of one speed gives what the same case spinning at that
/// speed gives (P 20000, D 300, eps 100 1/s, the realistic chain, 9000 rpm); and over
/// 300-900 rpm, where `arg S(j Omega)` passes 90 degrees, the scheduled phase keeps every
/// speed stable where the standstill phase (0) does not (the paper's gains, eps 2 1/s).
#[test]
fn auto_notch_phase_is_scheduled_over_the_speed_range() {
    use rotorsweep::analysis::linear::{SpeedRange, analyse_with};
    use rotorsweep::physics::control::NotchPhase;
    let design = |scenario: Scenario, rpm: Option<f64>, gains: (f64, f64, f64), phase| {
        let mut p = CaseParams::new(scenario);
        p.rpm = rpm;
        (p.p_a_per_m, p.d_as_per_m, p.notch_gain_per_s) = gains;
        p.notch_phase_deg = phase;
        realistic(p)
    };
    let zones = Default::default();
    let g = (20000.0, 300.0, 100.0);
    let standstill = design(Scenario::Step, None, g, NotchPhase::Auto);
    let one = SpeedRange::parse("9000:9000.000001").unwrap();
    let w = analyse_with(&standstill, &zones, Some(&one))
        .worst
        .expect("range");
    let at = design(Scenario::Unbalance, Some(9000.0), g, NotchPhase::Auto);
    let at = analyse(&at, &zones);
    println!(
        "range 9000 rpm of the standstill case: min damping {:.6e}, peak {:.6} dB; the case at 9000 rpm: {:.6e}, {:.6} dB",
        w.min_damping_ratio, w.sensitivity_peak_db, at.min_damping_ratio, at.sensitivity_peak_db
    );
    assert!((w.min_damping_ratio - at.min_damping_ratio).abs() <= 1e-6 * at.min_damping_ratio);
    assert!((w.sensitivity_peak_db - at.sensitivity_peak_db).abs() <= 1e-3);
    let low = SpeedRange::parse("300:900:5").unwrap();
    let paper = (12039.0, 111.0, 2.0);
    let worst = |phase| {
        let c = design(Scenario::Step, None, paper, phase);
        analyse_with(&c, &zones, Some(&low)).worst.unwrap()
    };
    let (sched, fixed) = (worst(NotchPhase::Auto), worst(NotchPhase::Deg(0.0)));
    println!(
        "300-900 rpm: scheduled auto phase min damping {:.3e} (zone {}), phase fixed at 0 {:.3e} (zone {})",
        sched.min_damping_ratio, sched.iso_zone, fixed.min_damping_ratio, fixed.iso_zone
    );
    assert!(sched.min_damping_ratio > 0.0 && fixed.min_damping_ratio < 0.0);
}

/// Semi-major axis of the ellipse `(Re X e^{jwt}, Re Y e^{jwt})`: `(|X + jY| + |X - jY|) / 2`.
fn semi_major(x: Complex<f64>, y: Complex<f64>) -> f64 {
    let j = Complex::new(0.0, 1.0);
    0.5 * ((x + j * y).norm() + (x - j * y).norm())
}

/// The steady 1x response of the linear model to the unbalance of eq. (12) at the case's
/// speed: `X = (j Omega - A)^-1 F` with `F` the forces `Omega^2 [U_c, m_eps, U_c, m_eps]
/// (cos th, cos th, sin th, sin th)` as the phasors `(1, -j)`, then the sensors at A and B and
/// the bearing forces from the rotor's equations (12): `[f_A + f_B, a f_A + b f_B]` per plane
/// is what the accelerations, the gyroscopic terms and the unbalance leave. Returns the orbit
/// semi-major axes at A and B (m) and the larger bearing force semi-major axis (N).
fn linear_1x(c: &Case) -> (f64, f64, f64) {
    let (w, r) = (c.omega, &c.rotor);
    let a = build(c, &small_signal_gains(c), w, 2, None, Delay::Pade);
    let j = Complex::new(0.0, 1.0);
    let g = w * w;
    let mut f = DVector::zeros(a.nrows());
    let unb = [
        Complex::from(g * r.u_c_kgm2),
        Complex::from(g * r.m_eps_kgm),
        -j * g * r.u_c_kgm2,
        -j * g * r.m_eps_kgm,
    ];
    for k in 0..4 {
        f[4 + k] = unb[k] / if k % 2 == 0 { r.it_kgm2 } else { r.m_kg };
    }
    let mut m = -a;
    for d in 0..m.nrows() {
        m[(d, d)] += j * w;
    }
    let x = m.lu().solve(&f).expect("j Omega is not an eigenvalue");
    let (q, qd) = ([x[0], x[1], x[2], x[3]], [x[4], x[5], x[6], x[7]]);
    let s = |k: usize, pos: f64| q[2 * k + 1] + pos * q[2 * k];
    let orbit = |pos: f64| semi_major(s(0, pos), s(1, pos));
    let (ip, it, mass) = (r.ip_kgm2, r.it_kgm2, r.m_kg);
    // generalised bearing forces [eta, x, psi, y] = inertia q'' + gyroscopic - unbalance
    let bf = [
        it * j * w * qd[0] + w * ip * qd[2] - unb[0],
        mass * j * w * qd[1] - unb[1],
        it * j * w * qd[2] - w * ip * qd[0] - unb[2],
        mass * j * w * qd[3] - unb[3],
    ];
    let (pa, pb) = (r.a_m, r.b_m);
    let plane = |tilt: Complex<f64>, sum: Complex<f64>| {
        let fb = (tilt - pa * sum) / (pb - pa);
        (sum - fb, fb)
    };
    let ((fax, fbx), (fay, fby)) = (plane(bf[0], bf[1]), plane(bf[2], bf[3]));
    let force = semi_major(fax, fay).max(semi_major(fbx, fby));
    (orbit(pa), orbit(pb), force)
}

/// The notch in the linear model and in the time domain agree on the 1x response (linear
/// material at 18,000 rpm, the paper's gains): the final orbits at A and B and the 1x bearing
/// force `sync_force_n` of a 0.5 s run against the linear model's steady response at Omega
/// (`linear_1x`), with the notch off (PD) and on (eps 20 1/s, "auto" phase), where the 1x
/// force falls to the bearings' negative stiffness alone. Bars: 1% on the orbits and on the
/// force (the run's magnets are the nonlinear B^2 law; the orbit is 1.5% of the gap; measured
/// 0.2-0.6%).
#[test]
fn notch_1x_response_of_the_linear_model_matches_the_time_domain() {
    use rotorsweep::analysis::controls::resolve_to_run;
    use rotorsweep::physics::control::NotchPhase;
    let mut forces = Vec::new();
    for eps in [0.0, 20.0] {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.material = MaterialKind::Linear;
        if eps > 0.0 {
            p.notch_gain_per_s = eps;
            p.notch_phase_deg = NotchPhase::Auto;
        }
        let c = resolve_to_run(&p).unwrap();
        let m = rotorsweep::cpu::run_case(&c).0;
        let (oa, ob, f) = linear_1x(&c);
        println!(
            "eps {eps} 1/s: orbit A time {:.5e} m, linear {oa:.5e} m; orbit B time {:.5e} m, linear {ob:.5e} m; 1x force time {:.4} N, linear {f:.4} N",
            m.final_orbit_a_m, m.final_orbit_b_m, m.sync_force_n
        );
        for (got, want) in [(m.final_orbit_a_m, oa), (m.final_orbit_b_m, ob)] {
            assert!((got - want).abs() <= 0.01 * want, "orbit {got} vs {want}");
        }
        assert!(
            (m.sync_force_n - f).abs() <= 0.01 * f,
            "force {} vs {f}",
            m.sync_force_n
        );
        forces.push(f);
    }
    println!(
        "linear 1x force: PD {:.3} N, notch {:.3} N",
        forces[0], forces[1]
    );
    assert!(forces[1] < 0.1 * forces[0]);
}

//! Issue 10 item 2: the sensitivity peak is found, not sampled. For cases whose least-damped
//! mode has a damping ratio from 1e-2 down to 1e-4 (standstill and spinning, both materials,
//! and the beta = 0.6, D = 200 A s/m rotor near 18,700 rpm where issue 5's 2000-point grid
//! jumped by 6 dB), `sensitivity_peak_db` agrees within 0.01 dB with a brute-force maximum
//! over a million log-spaced frequencies (1 Hz - 10 kHz) and is never below it. The brute
//! force evaluates the same `|S_j| = |det(jw - A_j) / det(jw - A)|` (checked against the
//! direct loop form by the unit test `product_form_equals_direct_loop_form`); at zeta = 1e-4
//! its step (9.2e-6 relative) is 0.09 of the half-power width, so it may sit up to ~0.01 dB
//! under the true peak.

use rotorsweep::analysis::linear::{
    F_HI_HZ, F_LO_HZ, IsoZones, Model, analyse, s2_and_slope, small_signal_gains,
};
use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use std::f64::consts::PI;

/// `(largest |S| in dB over n log-spaced frequencies, its frequency in Hz)` over all loops.
fn brute_force_db(c: &Case, n: usize) -> (f64, f64) {
    let planes = if c.omega > 0.0 { 2 } else { 1 };
    let r = Model::new(c, small_signal_gains(c), c.omega, planes).solve();
    let (mut best, mut at) = (0.0f64, 0.0);
    let ratio = F_HI_HZ / F_LO_HZ;
    for z in &r.zeros {
        for k in 0..n {
            let f = F_LO_HZ * ratio.powf(k as f64 / (n - 1) as f64);
            let v = s2_and_slope(&r.eig, z, 2.0 * PI * f).0;
            if v > best {
                best = v;
                at = f;
            }
        }
    }
    (10.0 * best.log10(), at)
}

/// D (A s/m) in (0, d_hi) where the least damping ratio is `zeta` (bisection; zeta rises from 0
/// at D = 0).
fn d_for_zeta(p: &CaseParams, zeta: f64, d_hi: f64) -> f64 {
    let z = |d: f64| {
        let mut q = p.clone();
        q.d_as_per_m = d;
        analyse(&q.resolve().unwrap(), &IsoZones::default()).min_damping_ratio
    };
    let (mut lo, mut hi) = (0.0, d_hi);
    assert!(z(hi) > zeta, "zeta({d_hi}) = {} <= {zeta}", z(hi));
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if z(m) < zeta {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn found_peak_matches_a_million_frequency_brute_force() {
    let mut cases: Vec<(String, CaseParams)> = Vec::new();
    for (scenario, material) in [
        (Scenario::Step, MaterialKind::Linear),
        (Scenario::Step, MaterialKind::Ja),
        (Scenario::Unbalance, MaterialKind::Linear),
    ] {
        for zeta in [1e-2, 1e-3, 1e-4] {
            let mut p = CaseParams::new(scenario);
            p.material = material;
            p.d_as_per_m = d_for_zeta(&p, zeta, 111.0);
            cases.push((
                format!(
                    "{scenario:?} {material:?} D = {:.4} (zeta {zeta:e})",
                    p.d_as_per_m
                ),
                p,
            ));
        }
    }
    for rpm in [18_700.0, 18_735.0, 18_771.0] {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.beta = Some(0.6);
        p.d_as_per_m = 200.0;
        p.rpm = Some(rpm);
        cases.push((format!("beta 0.6 D 200 at {rpm} rpm (JA)"), p.clone()));
        p.material = MaterialKind::Linear;
        cases.push((format!("beta 0.6 D 200 at {rpm} rpm (linear)"), p));
    }
    cases.push((
        "paper unbalance (JA)".into(),
        CaseParams::new(Scenario::Unbalance),
    ));
    let mut worst = 0.0f64;
    for (name, p) in &cases {
        let c = p.resolve().unwrap();
        let r = analyse(&c, &IsoZones::default());
        let (brute, at) = brute_force_db(&c, 1_000_000);
        let (grid, _) = brute_force_db(&c, 2000);
        let diff = r.sensitivity_peak_db - brute;
        println!(
            "{name}: min zeta {:.3e}, found {:.5} dB at {:.4} Hz, brute force (1e6) {brute:.5} dB at {at:.4} Hz, diff {diff:+.2e} dB; a 2000-point grid: {grid:.3} dB",
            r.min_damping_ratio, r.sensitivity_peak_db, r.sensitivity_peak_hz
        );
        assert!(
            diff >= -1e-9,
            "{name}: found peak below a sampled value by {diff} dB"
        );
        assert!(
            diff <= 0.01,
            "{name}: found peak {diff} dB above the brute force"
        );
        worst = worst.max(diff.abs());
    }
    println!(
        "{} cases: worst |found - brute force| = {worst:.2e} dB (bound 0.01 dB)",
        cases.len()
    );
}

//! Issue 10 item 1 cross-check: with Jiles–Atherton material and a small (0.5 N) step, over a
//! P x D grid that crosses both stability boundaries (P below k_x/k_i ~ 470 A/m of the JA bias
//! state, D < 0), the nonlinear sweep's outcome is `stable` exactly where the JA small-signal
//! model's max Re(eig) < 0, except in the band |max Re| < 4 1/s where decay or growth slower
//! than e per 0.25 s neither settles nor touches down within t_end = 1 s (as for linear
//! material in `linear_crosscheck.rs`). The step is smaller than the 1-5 N of issue 10: the JA
//! bias state is a much softer bearing (k_i ~ 6.9 N/A, not 40), and at P = 800 A/m a 1 N step
//! already deflects the rotor by 0.2 mm, far out of the small-signal range.
//!
//! The same grid judged by the mu_r = 13 closed form (what `linear --material ja` printed
//! before issue 10) is contradicted by the nonlinear JA runs outside that band (e.g. P = 800
//! A/m, D = 30 A s/m: mu_r = 13 says max Re = +9.8 1/s, the run is stable), while the JA model
//! never is: the test asserts no outside-band contradiction for JA and at least one for mu_r.

use rotorsweep::analysis::linear::{IsoZones, analyse};
use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
mod common;

const BAND_PER_S: f64 = 4.0;

#[test]
fn ja_nonlinear_outcome_matches_ja_small_signal_stability_outside_a_thin_band() {
    let dir = tempfile::tempdir().unwrap();
    let mut rd = common::cpu_sweep_cases(
        dir.path(),
        r#"name = "xcja"
scenario = "step"
combine = "grid"
[base]
material = "ja"
force_n = 0.5
t_end_s = 1.0
[[axis]]
param = "p_a_per_m"
values = [300.0, 400.0, 650.0, 800.0, 1000.0, 1400.0, 3000.0, 12039.0]
[[axis]]
param = "d_as_per_m"
values = [-40.0, -5.0, 5.0, 30.0, 111.0]
"#,
    );
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (ci_out, ci_re, ci_at) = (
        col("outcome"),
        col("max_re_eig_per_s"),
        col("linearised_at"),
    );
    let (ci_p, ci_d) = (col("p_a_per_m"), col("d_as_per_m"));
    let (mut n, mut in_band, mut outside) = (0, 0, 0);
    let (mut agree_ja, mut agree_mu_r, mut mu_r_wrong) = (0, 0, 0);
    for r in rd.records() {
        let r = r.unwrap();
        assert_eq!(&r[ci_at], "ja_bias");
        let re: f64 = r[ci_re].parse().unwrap();
        let stable = &r[ci_out] == "stable";
        let mut p = CaseParams::new(Scenario::Step);
        p.material = MaterialKind::Linear;
        p.p_a_per_m = r[ci_p].parse().unwrap();
        p.d_as_per_m = r[ci_d].parse().unwrap();
        let mu_r = analyse(&p.resolve().unwrap(), &IsoZones::default()).max_re_eig_per_s;
        n += 1;
        agree_ja += usize::from(stable == (re < 0.0));
        agree_mu_r += usize::from(stable == (mu_r < 0.0));
        mu_r_wrong += usize::from(mu_r.abs() >= BAND_PER_S && stable != (mu_r < 0.0));
        println!(
            "P {:>7} D {:>5}: {:<9} JA max Re {re:>8.3} 1/s, mu_r = 13 max Re {mu_r:>8.3} 1/s",
            &r[ci_p], &r[ci_d], &r[ci_out]
        );
        if re.abs() < BAND_PER_S {
            in_band += 1;
            continue;
        }
        outside += 1;
        assert_eq!(
            stable,
            re < 0.0,
            "P {} D {}: outcome {} with JA max Re {re}",
            &r[ci_p],
            &r[ci_d],
            &r[ci_out]
        );
        if re > 0.0 {
            assert!(matches!(&r[ci_out], "touchdown" | "diverged"));
        }
    }
    println!(
        "{n} JA cases: stable exactly where the JA max Re < 0 for all {outside} outside |max Re| < {BAND_PER_S} 1/s ({in_band} in the band); sign agreement with the nonlinear outcome: JA small-signal {agree_ja}/{n}, mu_r = 13 closed form {agree_mu_r}/{n}; mu_r = 13 contradicted outside its band in {mu_r_wrong} cases (JA: 0)"
    );
    assert!(outside >= 10, "only {outside} cases outside the band");
    assert!(mu_r_wrong >= 1, "the mu_r = 13 model is never contradicted");
}

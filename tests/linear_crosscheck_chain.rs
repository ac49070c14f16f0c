//! Issue 14 cross-check (the issue 5 pattern of tests/linear_crosscheck.rs, repeated with the
//! realistic chain of MODEL.md §3b: f_s = 10 kHz, t_delay = 50 µs, f_a = 1.5 kHz, V_dc = 48 V).
//! With linear material and a 10 N step, over a P x D grid that crosses both boundaries (too
//! little D, and too much P: the upper gain limit the lags bring), the nonlinear run is
//! unstable exactly where the linear model's max Re(eig) > 0, outside a thin band
//! |max Re| < 4 1/s. "Unstable" in the nonlinear run: touchdown or diverged, or an orbit in
//! the final 20 % of the run more than 5 % above the final mean displacement (an oscillation
//! that grows from rounding-size excitation stays below the 5 µm settling band for 1 s, so
//! the outcome alone would call it stable). The points counted as beyond the upper limit are
//! by definition those the ideal chain's linear model calls stable and the chain's unstable;
//! the test asserts that there are some (the upper limit exists) and that the nonlinear runs
//! agree on them.

use rotorsweep::analysis::linear::{IsoZones, analyse};
use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
mod common;

const BAND_PER_S: f64 = 4.0;

#[test]
fn realistic_chain_bounds_the_gains_on_both_sides_in_both_models() {
    let dir = tempfile::tempdir().unwrap();
    let mut rd = common::cpu_sweep_cases(
        dir.path(),
        r#"name = "xc_realistic"
scenario = "step"
combine = "grid"
[base]
material = "linear"
force_n = 10.0
t_end_s = 1.0
sensor_cutoff_hz = 10000.0
delay_s = 5e-5
amp_bandwidth_hz = 1500.0
v_dc_v = 48.0
[[axis]]
param = "p_a_per_m"
values = [4000.0, 50000.0, 100000.0, 150000.0, 200000.0, 260000.0, 330000.0, 400000.0]
[[axis]]
param = "d_as_per_m"
values = [-10.0, 20.0, 111.0, 300.0, 1000.0]
"#,
    );
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let cols = [
        "outcome",
        "max_re_eig_per_s",
        "final_orbit_a_m",
        "final_x_a_m",
        "p_a_per_m",
        "d_as_per_m",
    ]
    .map(col);
    let (mut n, mut in_band, mut low_d, mut high_p) = (0, 0, 0, 0);
    for r in rd.records() {
        let r = r.unwrap();
        let num = |k: usize| r[cols[k]].parse::<f64>().unwrap();
        let (re, orbit, mean, p, d) = (num(1), num(2), num(3).abs(), num(4), num(5));
        let outcome = &r[cols[0]];
        let unstable =
            matches!(outcome, "touchdown" | "diverged") || orbit.is_nan() || orbit > 1.05 * mean;
        n += 1;
        if re.abs() < BAND_PER_S {
            in_band += 1;
            println!("P {p} D {d}: in the band (max Re {re:.2}), nonlinear {outcome}");
            continue;
        }
        assert_eq!(
            unstable,
            re > 0.0,
            "P {p} D {d}: nonlinear {outcome} (final orbit / mean {:.3}) with max Re {re}",
            orbit / mean
        );
        if re > 0.0 {
            let mut ideal = CaseParams::new(Scenario::Step);
            ideal.material = MaterialKind::Linear;
            ideal.p_a_per_m = p;
            ideal.d_as_per_m = d;
            let ideal_re =
                analyse(&ideal.resolve().unwrap(), &IsoZones::default()).max_re_eig_per_s;
            if ideal_re < 0.0 {
                high_p += 1;
                println!(
                    "P {p} D {d}: unstable with the chain (max Re {re:.2}, nonlinear {outcome}), stable ideal (max Re {ideal_re:.2}): beyond the upper limit"
                );
            } else {
                low_d += 1;
            }
        }
    }
    println!(
        "{n} cases: nonlinear unstable exactly where max Re > 0 outside |max Re| < {BAND_PER_S} 1/s ({in_band} in the band); unstable also ideally (too little D) {low_d}, unstable only with the chain (upper limit) {high_p}"
    );
    assert!(low_d >= 5 && high_p >= 5, "both boundaries crossed");
    assert!(in_band <= 6, "band holds {in_band} cases");
}

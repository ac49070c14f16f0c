//! Issue 5 cross-check: with linear material and a small (10 N) step, over a P x D grid that
//! crosses the stability boundary (D from -30 to 60 A s/m), the nonlinear sweep's outcome is
//! `stable` exactly where the linear model's max Re(eig) < 0, except in a thin band
//! |max Re| < 4 1/s: decay or growth slower than e per 0.25 s neither settles to the 5 µm band
//! nor reaches the clearance within t_end = 1 s. Both numbers come from one `sweep` run's
//! cases.csv (the linear columns are computed per row).

mod common;

const BAND_PER_S: f64 = 4.0;

#[test]
fn nonlinear_outcome_matches_linear_stability_outside_a_thin_band() {
    let dir = tempfile::tempdir().unwrap();
    let mut rd = common::cpu_sweep_cases(
        dir.path(),
        r#"name = "xc"
scenario = "step"
combine = "grid"
[base]
material = "linear"
force_n = 10.0
t_end_s = 1.0
[[axis]]
param = "p_a_per_m"
range = { start = 4000.0, stop = 20000.0, steps = 9 }
[[axis]]
param = "d_as_per_m"
range = { start = -30.0, stop = 60.0, steps = 19 }
"#,
    );
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (ci_out, ci_re) = (col("outcome"), col("max_re_eig_per_s"));
    let (mut n, mut in_band, mut stable_re_max, mut unstable_re_min) =
        (0, 0, f64::NEG_INFINITY, f64::INFINITY);
    for r in rd.records() {
        let r = r.unwrap();
        let re: f64 = r[ci_re].parse().unwrap();
        let stable = &r[ci_out] == "stable";
        n += 1;
        if stable {
            stable_re_max = stable_re_max.max(re);
        } else {
            unstable_re_min = unstable_re_min.min(re);
        }
        if re.abs() < BAND_PER_S {
            in_band += 1;
            continue;
        }
        assert_eq!(
            stable,
            re < 0.0,
            "case {}: outcome {} with max Re {re}",
            &r[0],
            &r[ci_out]
        );
        if re > 0.0 {
            assert!(
                matches!(&r[ci_out], "touchdown" | "diverged"),
                "case {}: {} at max Re {re}",
                &r[0],
                &r[ci_out]
            );
        }
    }
    println!(
        "{n} cases: stable exactly where max Re < 0 outside |max Re| < {BAND_PER_S} 1/s ({in_band} cases in the band); largest max Re of a stable case {stable_re_max:.3}, smallest of a non-stable case {unstable_re_min:.3e}"
    );
    assert!(
        stable_re_max < 0.0,
        "a case with max Re >= 0 came out stable"
    );
    assert!(in_band <= 2 * 9 + 9, "band holds {in_band} cases");
}

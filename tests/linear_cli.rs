//! `linear` (with `--speed-range` and `--bode`) and `campbell`, run as a user would: the real
//! binary in a temporary folder (issue 10 items 1, 4, 5, 6). Bad input exits with code 2, names
//! the flag and writes nothing.

mod common;
use common::run_in as rotorsweep;

use std::process::Output;

fn kv(o: &Output, key: &str) -> String {
    let text = String::from_utf8_lossy(&o.stdout);
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key}= in {text}"))
        .to_string()
}

fn num(o: &Output, key: &str) -> f64 {
    kv(o, key).parse().unwrap()
}

/// Item 1: `--material ja` and `--material linear` describe different bearings.
#[test]
fn ja_and_linear_material_differ() {
    let dir = tempfile::tempdir().unwrap();
    let ja = rotorsweep(&["linear", "--material", "ja"], dir.path());
    let lin = rotorsweep(&["linear", "--material", "linear"], dir.path());
    assert!(ja.status.success() && lin.status.success());
    println!(
        "ja: k_i {} N/A, k_x {} N/m, max Re {} 1/s; linear: k_i {} N/A, k_x {} N/m, max Re {} 1/s",
        kv(&ja, "k_i_n_per_a"),
        kv(&ja, "k_x_n_per_m"),
        kv(&ja, "max_re_eig_per_s"),
        kv(&lin, "k_i_n_per_a"),
        kv(&lin, "k_x_n_per_m"),
        kv(&lin, "max_re_eig_per_s")
    );
    assert_eq!(kv(&ja, "linearised_at"), "ja_bias");
    assert_eq!(kv(&lin, "linearised_at"), "mu_r");
    // the closed form of eq. (17), (23) with mu_r = 13 (issue 5's value)
    assert!((num(&lin, "k_i_n_per_a") - 40.0585).abs() < 1e-3);
    assert!(num(&ja, "k_i_n_per_a") < 0.5 * num(&lin, "k_i_n_per_a"));
    assert_ne!(kv(&ja, "max_re_eig_per_s"), kv(&lin, "max_re_eig_per_s"));
}

/// Item 6: the worst case over a speed range is at least as bad as each speed in it.
#[test]
fn speed_range_worst_case_bounds_every_speed() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["linear", "--scenario", "unbalance", "--material", "linear"];
    let mut args = base.to_vec();
    args.extend(["--speed-range", "6000:18000:7"]);
    let w = rotorsweep(&args, dir.path());
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    let (worst, zeta, at) = (
        num(&w, "worst_sensitivity_peak_db"),
        num(&w, "worst_min_damping_ratio"),
        num(&w, "worst_at_rpm"),
    );
    println!(
        "worst over 6000-18000 rpm: {worst} dB (zone {}) at {at} rpm, least damping {zeta}",
        kv(&w, "worst_iso_zone")
    );
    assert!((6000.0..=18000.0).contains(&at));
    for rpm in ["6000", "9000", "12000", "15000", "18000"] {
        let mut a = base.to_vec();
        a.extend(["--rpm", rpm]);
        let o = rotorsweep(&a, dir.path());
        let (p, z) = (num(&o, "sensitivity_peak_db"), num(&o, "min_damping_ratio"));
        println!("{rpm} rpm: {p} dB, least damping {z}");
        assert!(p <= worst + 1e-9 && z >= zeta - 1e-12);
    }
    // default range: the rotor's own (minimum speed at 89 % DoD to maximum speed)
    let mut a = base.to_vec();
    a.push("--speed-range");
    let d = rotorsweep(&a, dir.path());
    assert!(d.status.success());
    let range = kv(&d, "speed_range_rpm");
    println!("default range {range} rpm");
    let (lo, hi) = range.split_once(':').unwrap();
    let (lo, hi): (f64, f64) = (lo.parse().unwrap(), hi.parse().unwrap());
    assert!((hi - 17_990.2).abs() < 1.0 && (lo - hi * (1.0f64 - 0.89).sqrt()).abs() < 1e-6);
}

/// Item 5: `--bode STEM` writes the picture and a CSV whose curves never exceed the found peak
/// and reach it at the peak frequency.
#[test]
fn bode_writes_picture_and_csv_reaching_the_peak() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(
        &["linear", "--scenario", "unbalance", "--bode", "s"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["s.png", "s.svg", "s.csv"] {
        assert!(dir.path().join(f).is_file(), "{f} missing");
    }
    let peak = num(&o, "sensitivity_peak_db");
    let mut rd = csv::Reader::from_path(dir.path().join("s.csv")).unwrap();
    let h = rd.headers().unwrap().clone();
    assert_eq!(
        h.iter().collect::<Vec<_>>(),
        ["f_hz", "s_x_A_db", "s_x_B_db", "s_y_A_db", "s_y_B_db"]
    );
    let mut top = f64::NEG_INFINITY;
    for r in rd.records() {
        let r = r.unwrap();
        for v in r.iter().skip(1) {
            top = top.max(v.parse::<f64>().unwrap());
        }
    }
    println!("found peak {peak} dB, largest value in the CSV {top} dB");
    assert!(top <= peak + 1e-9 && top >= peak - 1e-6);
}

/// Item 4: `campbell` writes the modes, the critical speeds and the picture; the translational
/// mode (26.58 Hz with mu_r = 13, speed independent) crosses 1x at 60 x 26.58 = 1594.5 rpm.
#[test]
fn campbell_writes_modes_criticals_and_picture() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(
        &[
            "campbell",
            "--material",
            "linear",
            "--rpm-range",
            "0:6000:250",
            "--out",
            "c",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "campbell.csv",
        "critical_speeds.csv",
        "campbell.png",
        "campbell.svg",
    ] {
        assert!(dir.path().join("c").join(f).is_file(), "{f} missing");
    }
    let crit = std::fs::read_to_string(dir.path().join("c/critical_speeds.csv")).unwrap();
    println!("{crit}");
    assert!(crit.starts_with(
        "source,mode,whirl,engine_order,speed_rpm,frequency_hz,damping_ratio,rotor_participation\n"
    ));
    let rows: Vec<Vec<&str>> = crit
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        rows.iter()
            .filter(|r| r[3] == "1" && r[1] == "cylindrical")
            .filter(|r| (r[4].parse::<f64>().unwrap() - 1594.53).abs() < 0.1)
            .count(),
        2,
        "forward and backward translational crossings of 1x"
    );
    let modes = std::fs::read_to_string(dir.path().join("c/campbell.csv")).unwrap();
    assert!(
        modes.starts_with(
            "rpm,whirl,rank,freq_hz,damping_ratio,re_per_s,rotor_participation,shape\n"
        )
    );
    // 25 speeds, 4 to 6 oscillating modes each
    let rows = modes.lines().count() - 1;
    assert!((25 * 4..=25 * 6).contains(&rows), "{rows} rows");
}

/// Bad ranges: exit 2, the flag named, nothing written.
#[test]
fn bad_ranges_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (args, flag) in [
        (vec!["linear", "--speed-range", "5:3"], "--speed-range"),
        (vec!["linear", "--speed-range", "1:2:1"], "--speed-range"),
        (vec!["linear", "--speed-range", "a:b"], "--speed-range"),
        (
            vec!["campbell", "--rpm-range", "0:100", "--out", "c"],
            "--rpm-range",
        ),
        (
            vec!["campbell", "--rpm-range", "0:100:-1", "--out", "c"],
            "--rpm-range",
        ),
    ] {
        let o = rotorsweep(&args, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{args:?}: exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2));
        assert!(err.contains(flag));
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

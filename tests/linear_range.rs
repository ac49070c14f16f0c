//! Issue 28 item 1: the speed range's search (model::analysis::linear_range) against the
//! sampled definition it replaced (`worst_over_speed_golden`): on a P x D grid of the paper
//! rotor, ideal and realistic chain (and a §3c controller), the same worst speed sample, the
//! worst sensitivity peak within 0.01 dB, the least damping ratio within 1e-6 (relative), the
//! zone the same unless the peak is within 0.01 dB of a zone limit. A case unstable at some
//! speed is zone D by both, its peak (unbounded where a pole crosses the axis, both by the
//! golden section there) within 0.01 dB too.

use rotorsweep::analysis::linear::{IsoZones, SpeedRange, analyse_with, worst_over_speed_golden};
use rotorsweep::case::{CaseParams, Scenario};

mod common;

fn chains() -> Vec<(&'static str, CaseParams)> {
    let ideal = CaseParams::new(Scenario::Step);
    let mut realistic = ideal.clone();
    realistic.sensor_cutoff_hz = 1e4;
    realistic.delay_s = 5e-5;
    realistic.amp_bandwidth_hz = 1.5e3;
    let mut no_delay = realistic.clone();
    no_delay.delay_s = 0.0;
    // the notch with an "auto" phase: each speed takes its own phase in both definitions
    let mut notch = realistic.clone();
    notch.notch_gain_per_s = 20.0;
    notch.notch_phase_deg = rotorsweep::physics::control::NotchPhase::Auto;
    vec![
        ("ideal", ideal),
        ("realistic", realistic),
        ("lags, no delay", no_delay),
        ("realistic, notch eps 20 auto", notch),
    ]
}

#[test]
fn search_equals_the_sampled_definition() {
    let zones = IsoZones::default();
    let range = SpeedRange::default();
    for (name, base) in chains() {
        let (mut d_peak, mut d_zeta, mut d_rpm, mut cases, mut unstable) =
            (0.0f64, 0.0f64, 0.0f64, 0, 0);
        let mut d_unstable = 0.0f64;
        for pk in 0..6 {
            for dk in 0..6 {
                let mut p = base.clone();
                p.p_a_per_m = 4000.0 + 7200.0 * pk as f64;
                p.d_as_per_m = 30.0 + 80.0 * dk as f64;
                let c = p.resolve().unwrap();
                let new = analyse_with(&c, &zones, Some(&range)).worst.unwrap();
                let old = worst_over_speed_golden(&c, &zones, &range);
                let dp = (new.sensitivity_peak_db - old.sensitivity_peak_db).abs();
                let dz =
                    ((new.min_damping_ratio - old.min_damping_ratio) / old.min_damping_ratio).abs();
                if dp > 1e-6 || dz > 1e-9 {
                    println!(
                        "{name} P {} D {}: peak {:.9} vs {:.9} dB at {:.3} vs {:.3} rpm (sample {} vs {}), zeta {:.9e} vs {:.9e}",
                        p.p_a_per_m,
                        p.d_as_per_m,
                        new.sensitivity_peak_db,
                        old.sensitivity_peak_db,
                        new.at_rpm,
                        old.at_rpm,
                        new.at_sample,
                        old.at_sample,
                        new.min_damping_ratio,
                        old.min_damping_ratio
                    );
                }
                assert_eq!(new.at_sample, old.at_sample, "{name} {p:?}");
                assert_eq!(new.min_damping_ratio > 0.0, old.min_damping_ratio > 0.0);
                if old.min_damping_ratio <= 0.0 {
                    // unstable at some speed: zone D, and the peak grows without bound where a
                    // pole crosses the axis (both by the golden section over speed)
                    assert_eq!((new.iso_zone, old.iso_zone), ("D", "D"));
                    assert!(dp <= 0.01, "{name} unstable P {}: {dp} dB", p.p_a_per_m);
                    d_unstable = d_unstable.max(dp);
                    unstable += 1;
                    continue;
                }
                assert!(
                    dp <= 0.01,
                    "{name} P {} D {}: {dp} dB",
                    p.p_a_per_m,
                    p.d_as_per_m
                );
                assert!(dz <= 1e-6, "{name}: damping {dz:e}");
                let near_limit = [zones.a_b_db, zones.b_c_db, zones.c_d_db]
                    .iter()
                    .any(|l| (old.sensitivity_peak_db - l).abs() <= 0.01);
                if !near_limit {
                    assert_eq!(new.iso_zone, old.iso_zone);
                }
                d_peak = d_peak.max(dp);
                d_zeta = d_zeta.max(dz);
                d_rpm = d_rpm.max((new.at_rpm - old.at_rpm).abs());
                cases += 1;
            }
        }
        println!(
            "{name}: {cases} stable cases ({unstable} unstable, zone D both, peak within {d_unstable:.3e} dB), largest |difference| search vs sampled definition: peak {d_peak:.3e} dB (bar 0.01), damping {d_zeta:.3e} relative (bar 1e-6), worst_at_rpm {d_rpm:.3e} rpm"
        );
    }
}

/// Issue 28 item 2: a refined sweep with the speed range computes each batch's linear columns
/// beside its integration; `cases.csv` is byte-identical on 1, 2 and 3 threads, and
/// `summary.json` splits the wall time (integration, linear columns, I/O; each > 0).
#[test]
fn refined_columns_beside_the_integration_are_thread_independent() {
    let dir = tempfile::tempdir().unwrap();
    let text = "name = \"r\"\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\nlinear_speed_range = \"auto\"\n\
                [base]\nmaterial = \"linear\"\nt_end_s = 0.012\nsensor_cutoff_hz = 10000.0\n\
                delay_s = 5e-5\namp_bandwidth_hz = 1500.0\n\
                [[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 4000.0, stop = 40000.0, steps = 3 }\n\
                [[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 100.0, stop = 700.0, steps = 3 }\n\
                [refine]\nlevels = 1\non = [{ metric = \"worst_sensitivity_peak_db\", threshold = 12.0 }]\n";
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let mut csv = Vec::new();
    for threads in ["1", "2", "3"] {
        let out = format!("out{threads}");
        let o = common::run_cpu_quiet(
            &["sweep", "s.toml", "--out", &out, "--threads", threads],
            dir.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        csv.push(std::fs::read(dir.path().join(&out).join("cases.csv")).unwrap());
        let s = std::fs::read_to_string(dir.path().join(&out).join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        let t = &v["timing"];
        let part = |k: &str| t[k].as_f64().unwrap();
        println!(
            "{threads} threads: {} rows, wall {:.3} s, integration {:.3} s, linear columns {:.3} s, io {:.4} s",
            csv.last().unwrap().split(|&b| b == b'\n').count() - 2,
            part("wall_s"),
            part("integrate_s"),
            part("columns_s"),
            part("io_s")
        );
        for k in ["integrate_s", "columns_s", "io_s"] {
            assert!(part(k) > 0.0, "{k}: {s}");
        }
    }
    assert!(csv.len() == 3 && csv[0] == csv[1] && csv[1] == csv[2]);
}

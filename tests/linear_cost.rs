//! Issue 10 item 3: the cost of the linear analysis per case on one core: <= 100 us at
//! standstill and <= 300 us spinning (issue 5's direct form took 1.6-2 ms and 13-17 ms). The
//! figure is the median over cases of a P x D grid (each case timed as the best of 3 runs, so a
//! busy neighbour on the machine does not count). Release builds only: a debug build is ~20x
//! slower and says nothing about the budget.

use rotorsweep::analysis::linear::{IsoZones, analyse};
use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
use std::time::Instant;

fn median_us(scenario: Scenario, material: MaterialKind) -> (f64, f64) {
    let mut t = Vec::new();
    for p_k in 0..6 {
        for d_k in 0..6 {
            let mut p = CaseParams::new(scenario);
            p.material = material;
            p.p_a_per_m = 4000.0 + 3000.0 * p_k as f64;
            p.d_as_per_m = 20.0 + 40.0 * d_k as f64;
            let c = p.resolve().unwrap();
            let best = (0..3)
                .map(|_| {
                    let s = Instant::now();
                    std::hint::black_box(analyse(&c, &IsoZones::default()));
                    s.elapsed().as_secs_f64()
                })
                .fold(f64::INFINITY, f64::min);
            t.push(best * 1e6);
        }
    }
    t.sort_by(|a, b| a.total_cmp(b));
    (t[t.len() / 2], t[t.len() - 1])
}

#[test]
#[cfg_attr(debug_assertions, ignore = "timing: run with --release")]
fn linear_analysis_costs_at_most_100_us_standstill_and_300_us_spinning() {
    for (scenario, budget) in [(Scenario::Step, 100.0), (Scenario::Unbalance, 300.0)] {
        for material in [MaterialKind::Linear, MaterialKind::Ja] {
            let (med, worst) = median_us(scenario, material);
            println!(
                "{scenario:?} {material:?}: median {med:.1} us per case, slowest {worst:.1} us (budget {budget} us)"
            );
            assert!(
                med <= budget,
                "{scenario:?} {material:?}: {med:.1} us > {budget} us"
            );
        }
    }
}

/// Issue 28 item 1: the linear columns with the speed range (25 speeds, refined; the
/// standstill analysis of the case included), printed beside their budgets of 1 ms a case with
/// the ideal chain and 5 ms with the realistic one (sensor 10 kHz, delay 50 us, amplifier
/// 1.5 kHz), and asserted within 3x of them: the median over a 3 x 3 P x D grid of the paper rotor (the grid of `rotorsweep bench`), each case the best of
/// 5 runs on one core. The standstill columns with that chain (the delay's zeros left out
/// since issue 28, as over the speed range: 1.21e6 -> 0.48e6 instructions a case) are held to
/// their 100 us budget the same way.
#[test]
#[cfg_attr(debug_assertions, ignore = "timing: run with --release")]
fn speed_range_costs_within_3x_of_1_ms_ideal_and_5_ms_realistic() {
    use rotorsweep::analysis::linear::{SpeedRange, analyse_with};
    let range = SpeedRange::default();
    let median = |chain: bool, r: Option<&SpeedRange>| {
        let mut t = Vec::new();
        for pg in [4000.0, 12039.0, 40000.0] {
            for dg in [30.0, 111.0, 400.0] {
                let mut p = CaseParams::new(Scenario::Step);
                p.p_a_per_m = pg;
                p.d_as_per_m = dg;
                if chain {
                    p.sensor_cutoff_hz = 1e4;
                    p.delay_s = 5e-5;
                    p.amp_bandwidth_hz = 1.5e3;
                }
                let c = p.resolve().unwrap();
                let best = (0..5)
                    .map(|_| {
                        let s = Instant::now();
                        std::hint::black_box(analyse_with(&c, &IsoZones::default(), r));
                        s.elapsed().as_secs_f64()
                    })
                    .fold(f64::INFINITY, f64::min);
                t.push(best * 1e6);
            }
        }
        t.sort_by(|a, b| a.total_cmp(b));
        (t[t.len() / 2], t[t.len() - 1])
    };
    let mut over = Vec::new();
    for (what, chain, r, budget_us) in [
        ("ideal chain, speed range", false, Some(&range), 1000.0),
        ("realistic chain, speed range", true, Some(&range), 5000.0),
        ("realistic chain, standstill", true, None, 100.0),
    ] {
        let (med, worst) = median(chain, r);
        println!(
            "{what}: median {med:.1} us per case, slowest {worst:.1} us (budget {budget_us} us)"
        );
        // the budgets are benchmark figures (docs/PERFORMANCE-LINEAR.md, `rotorsweep bench`);
        // beside the other test binaries a median moves 2x, so the test guards against a
        // regression of the search (the full solves cost 5.6 and 13 ms) at 3x the budget
        if med > 3.0 * budget_us {
            over.push(format!("{what}: {med:.1} us > 3 x {budget_us} us"));
        }
    }
    assert!(over.is_empty(), "{over:?}");
}

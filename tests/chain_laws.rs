//! The sensor and amplifier chain (MODEL.md §3b, crates/model/src/physics/chain.rs) obeys its laws: a pure
//! delay of n_d steps shifts the controller input by exactly n_d steps; the amplifier's
//! response to a current-command step is the first-order exponential until the slew limit
//! binds, then a ramp of exactly V_dc / L_coil; the sensor low-pass follows its analytic
//! response to the traced displacement; every element at its default leaves the result of the
//! ideal chain bit for bit; bad chain parameters are refused with exit 2 naming the flag.

mod common;

use rotorsweep::case::{CaseParams, Scenario};
use rotorsweep::cpu::{self, StepTrace};
use rotorsweep::physics::chain::Chain;

/// `x`, asserted finite: `f64::max` drops a NaN, so a NaN error would leave `worst` unchanged.
fn finite(x: f64) -> f64 {
    assert!(x.is_finite(), "non-finite error {x}");
    x
}

fn step_case() -> CaseParams {
    let mut p = CaseParams::new(Scenario::Step);
    p.t_end_s = Some(0.03);
    p.t_step_s = 0.002;
    p.force_n = 200.0;
    p
}

fn traced(p: &CaseParams) -> Vec<StepTrace> {
    let c = p.resolve().unwrap();
    let mut rows = Vec::new();
    let mut cb = |_n: u32, tr: &StepTrace| rows.push(*tr);
    cpu::run_case_traced(&c, Some(&mut cb));
    rows
}

/// Law: with a delay of n_d steps (and no sensor low-pass) the controller's input at step n
/// is the sensor displacement of step n - n_d, bit for bit, and 0 before step n_d.
#[test]
fn delay_shifts_the_controller_input_by_exactly_n_d_steps() {
    for n_d in [1u32, 5, 64] {
        let mut p = step_case();
        p.delay_s = n_d as f64 * p.dt_s;
        let rows = traced(&p);
        let mut shifted = 0;
        for (n, r) in rows.iter().enumerate() {
            let want = if n < n_d as usize {
                [0.0; 4]
            } else {
                rows[n - n_d as usize].s
            };
            assert_eq!(r.ctrl_in, want, "n_d {n_d}: step {n}");
            shifted += (n >= n_d as usize) as usize;
        }
        let n = rows.len() - 1;
        println!(
            "n_d {n_d}: {shifted} steps, controller input = s(n - n_d) bitwise (step {n}: measured {:e}, expected {:e})",
            rows[n].ctrl_in[0],
            rows[n - n_d as usize].s[0]
        );
        assert!(shifted > 1000);
    }
}

/// Law: after a current-command step from i0 to i_cmd the coil current is
/// `i_cmd + (i0 - i_cmd) exp(-2 pi f_a k dt)` (to 1e-12 A in f64) without a slew limit; with
/// one it ramps by exactly dt V_dc / L_coil a step while the limit binds (1e-12 A), and
/// follows the first-order lag from where the ramp ended afterwards.
#[test]
fn amplifier_step_is_exponential_then_slew_ramp() {
    let (dt, f_a, l, i_sat) = (1e-5, 1.5e3, 17.5e-3, 10.0);
    let (i0, i_cmd) = (2.5, 7.5);
    let w = 2.0 * std::f64::consts::PI * f_a;
    // no slew limit: the exponential
    let lag = Chain::new(0.0, (0.0, 0), f_a, 0.0, l, dt);
    let mut i = i0;
    let mut worst: f64 = 0.0;
    for k in 1..=400 {
        let (next, limited) = lag.amp_update(i_cmd, i, i_sat);
        assert!(!limited);
        i = next;
        let want = i_cmd + (i0 - i_cmd) * (-w * k as f64 * dt).exp();
        worst = worst.max(finite((i - want).abs()));
    }
    println!("lag only: worst |i - exponential| {worst:.3e} A over 400 steps (bar 1e-12)");
    assert!(worst <= 1e-12);

    // 48 V: the first steps of the lag would exceed dt V_dc / L = 0.0274 A
    let v_dc = 48.0;
    let slewed = Chain::new(0.0, (0.0, 0), f_a, v_dc, l, dt);
    let ramp = dt * v_dc / l;
    let (mut i, mut ramp_steps, mut ramp_err, mut lag_err) = (i0, 0u32, 0.0f64, 0.0f64);
    let mut ramping = true;
    for k in 1..=2000 {
        let (next, limited) = slewed.amp_update(i_cmd, i, i_sat);
        if limited {
            assert!(
                ramping,
                "step {k}: the limit binds again after the ramp ended"
            );
            ramp_steps += 1;
            ramp_err = ramp_err.max((next - (i0 + k as f64 * ramp)).abs());
            ramp_err = ramp_err.max(((next - i) - ramp).abs());
        } else {
            ramping = false;
            lag_err = lag_err.max((next - (i_cmd + (i - i_cmd) * (-w * dt).exp())).abs());
        }
        i = next;
    }
    println!(
        "48 V: {ramp_steps} ramp steps of dI/dt = {:.1} A/s (expected V_dc/L = {:.1} A/s), worst ramp error {ramp_err:.3e} A, worst lag-step error after it {lag_err:.3e} A (bars 1e-12); final {i} A (command {i_cmd} A)",
        ramp / dt,
        v_dc / l
    );
    assert!(ramp_steps > 10 && ramp_err <= 1e-12 && lag_err <= 1e-12);
    assert!((i - i_cmd).abs() < 1e-9);
}

/// In a whole run with a slew limit no coil current changes by more than dt V_dc / L_coil in
/// one step, and `slew_limited_fraction` counts the steps where it bound.
#[test]
// index loops over the four loops' coil pairs, read as MODEL.md writes them
#[allow(clippy::needless_range_loop)]
fn coil_currents_never_exceed_the_slew_limit() {
    let mut p = step_case();
    p.v_dc_v = 1.0;
    let c = p.resolve().unwrap();
    let limit = c.chain.slew_max_a;
    let rows = traced(&p);
    let (mut worst, mut at_limit) = (0.0f64, 0usize);
    let mut prev = [[c.ctrl.i0_a; 2]; 4];
    for r in &rows {
        let mut any = false;
        for j in 0..4 {
            for side in 0..2 {
                let d = (r.coil[j][side] - prev[j][side]).abs();
                worst = worst.max(finite(d));
                any |= d >= limit * (1.0 - 1e-12);
            }
        }
        at_limit += any as usize;
        prev = r.coil;
    }
    let (m, _) = cpu::run_case(&c);
    println!(
        "1 V: largest step change {worst:.6e} A (limit {limit:.6e} A), steps at the limit {at_limit}, slew_limited_fraction {} (expected {})",
        m.slew_limited_fraction,
        at_limit as f64 / rows.len() as f64
    );
    assert!(worst <= limit * (1.0 + 1e-12));
    assert!(at_limit > 0);
    assert_eq!(m.slew_limited_fraction, at_limit as f64 / rows.len() as f64);
}

/// Law: the sensor state obeys s_m' = w_s (s - s_m). Integrated exactly with the traced s
/// taken linear over each step, `s_m(n+1) = e^-h s_m(n) + (1 - e^-h) s(n) + (s(n+1) - s(n))
/// (1 - (1 - e^-h)/h)`, h = w_s dt; the controller's input (s_m of the step) agrees within
/// 1e-6 of the largest |s| (RK4's error on the exponential, h^5/120 = 8e-9 at f_s = 1 kHz,
/// and the curvature of s within a step).
#[test]
// index loops over the four loops' parallel arrays, read as MODEL.md writes them
#[allow(clippy::needless_range_loop)]
fn sensor_low_pass_follows_its_analytic_response() {
    let mut p = step_case();
    p.sensor_cutoff_hz = 1e3;
    let rows = traced(&p);
    let h = 2.0 * std::f64::consts::PI * p.sensor_cutoff_hz * p.dt_s;
    let e = (-h).exp();
    let (mut s_m, mut worst, mut peak) = ([0.0f64; 4], 0.0f64, 0.0f64);
    for n in 0..rows.len() {
        for j in 0..4 {
            worst = worst.max(finite((rows[n].ctrl_in[j] - s_m[j]).abs()));
            peak = peak.max(rows[n].s[j].abs());
        }
        if n + 1 < rows.len() {
            for j in 0..4 {
                let (a, b) = (rows[n].s[j], rows[n + 1].s[j]);
                s_m[j] = e * s_m[j] + (1.0 - e) * a + (b - a) * (1.0 - (1.0 - e) / h);
            }
        }
    }
    println!(
        "f_s 1 kHz: worst |s_m - analytic| {worst:.3e} m, largest |s| {peak:.3e} m, ratio {:.3e} (bar 1e-6)",
        worst / peak
    );
    assert!(peak > 1e-6);
    assert!(worst <= 1e-6 * peak);
}

/// Every chain parameter at its default, or l_coil_h set without a supply voltage, gives the
/// ideal chain's results bit for bit (MODEL.md §3b).
#[test]
fn defaults_are_the_ideal_chain_bit_for_bit() {
    let mut base = step_case();
    base.material = rotorsweep::case::MaterialKind::Ja;
    let (m0, r0) = cpu::run_case(&base.resolve().unwrap());
    let mut p = base.clone();
    p.l_coil_h = Some(5e-3);
    p.delay_s = 0.0;
    let (m1, r1) = cpu::run_case(&p.resolve().unwrap());
    println!(
        "peak_x_a_m ideal {:e}, with l_coil_h set {:e}",
        m0.peak_x_a_m, m1.peak_x_a_m
    );
    assert_eq!(format!("{r0:?}"), format!("{r1:?}"));
    assert_eq!(m0.values(), m1.values());
    assert_eq!(m0.slew_limited_fraction, 0.0);
}

/// Bad chain parameters: exit 2, the flag named, what is allowed said.
#[test]
fn bad_chain_parameters_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (args, needle) in [
        (vec!["--delay", "1.5e-5"], "whole number"),
        (vec!["--delay", "6.5e-4"], "at most 64 steps"),
        (vec!["--delay", "-1e-5"], "in [0, 0.64]"),
        (vec!["--sensor-cutoff", "-1"], "0 or in [1.2e-38, 1e8]"),
        (vec!["--sensor-cutoff", "1e5"], "2 pi f_s dt"),
        (vec!["--amp-bandwidth", "-5"], "0 or in [1.2e-38, 1e9]"),
        (vec!["--v-dc", "-48"], "0 or in [1.2e-38, 1e6]"),
        // --l-coil acts only with --v-dc > 0 (refused without it)
        (vec!["--l-coil", "0", "--v-dc", "48"], "in [1e-9, 1000]"),
        (vec!["--sensor-cutoff", "1e-300"], "smallest normal"),
        (vec!["--v-dc", "1e-40"], "smallest normal"),
        (vec!["--amp-bandwidth", "1e-39"], "smallest normal"),
    ] {
        let mut a = vec!["simulate", "--t-end", "0.02"];
        a.extend(&args);
        let o = common::rotorsweep_in(&a, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{args:?}: exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(err.contains(args[0]), "{args:?}: names the flag: {err}");
        assert!(err.contains(needle), "{args:?}: says {needle}: {err}");
    }
}

/// The linear model's limit law (MODEL.md §3b, linear analysis): a lag whose pole runs away
/// (f_a or f_s to 1 GHz / 100 MHz) leaves the ideal chain, so the largest real part of the
/// closed-loop eigenvalues tends to the ideal model's. Before the chain's matrices were
/// balanced, f_a = 1 GHz gave +1193 1/s for the ideal -13.17 1/s (an ill-conditioned QR solve).
#[test]
fn fast_lags_tend_to_the_ideal_eigenvalues() {
    use rotorsweep::analysis::linear::{IsoZones, analyse};
    let mut p = CaseParams::new(Scenario::Step);
    p.dt_s = 1e-9;
    p.t_end_s = Some(200.0 * p.dt_s);
    p.t_step_s = 100.0 * p.dt_s;
    let ideal = analyse(&p.resolve().unwrap(), &IsoZones::default()).max_re_eig_per_s;
    for (name, f) in [
        ("amp_bandwidth_hz", 1e6),
        ("amp_bandwidth_hz", 1e9),
        ("sensor_cutoff_hz", 1e6),
        ("sensor_cutoff_hz", 1e8),
    ] {
        let mut q = p.clone();
        if name == "amp_bandwidth_hz" {
            q.amp_bandwidth_hz = f;
        } else {
            q.sensor_cutoff_hz = f;
        }
        let got = analyse(&q.resolve().unwrap(), &IsoZones::default()).max_re_eig_per_s;
        // the lag's own phase at the rotor modes (~10 Hz) is below 1e-4 rad at 1 MHz
        let rel = ((got - ideal) / ideal).abs();
        println!("{name} = {f:e}: max Re {got:.9} 1/s, ideal {ideal:.9} 1/s, rel {rel:.1e}");
        assert!(rel < 1e-3, "{name} = {f:e}: {got} vs ideal {ideal}");
    }
}

/// MODEL.md §8: `saturated` tests the coil *command* clamped at i_sat at stage (3), not the
/// current. Behind a 1.5 kHz amplifier lag a 300 N step's current only approaches 10 A (so no
/// step has a coil *at* i_sat, `saturated_fraction = 0`), yet its command is clamped; with the
/// ideal chain the command is the current, so the flag and the fraction agree.
#[test]
fn saturated_is_the_command_clamp_not_the_current() {
    let mut p = step_case();
    p.force_n = 300.0;
    p.amp_bandwidth_hz = 1500.0;
    let (lag, _) = cpu::run_case(&p.resolve().unwrap());
    println!(
        "300 N, 1.5 kHz lag: saturated {}, max_current_a {} (i_sat 10 A), saturated_fraction {}",
        lag.saturated, lag.max_current_a, lag.saturated_fraction
    );
    assert!(lag.saturated, "the command is clamped at i_sat");
    assert!(lag.max_current_a < 10.0 && lag.max_current_a > 9.0);
    assert_eq!(lag.saturated_fraction, 0.0);
    for force in [100.0, 300.0] {
        let mut q = step_case();
        q.force_n = force;
        let (m, _) = cpu::run_case(&q.resolve().unwrap());
        println!(
            "{force} N, ideal chain: saturated {}, saturated_fraction {}, max_current_a {}",
            m.saturated, m.saturated_fraction, m.max_current_a
        );
        assert_eq!(m.saturated, m.saturated_fraction > 0.0, "{force} N");
        assert_eq!(m.saturated, force == 300.0, "{force} N");
    }
}

//! The controller elements of MODEL.md §3c in the linear analysis (issue 24): each element
//! that is on adds its states to the closed loop of [`super::linear_chain`] (an element that
//! is off adds nothing, so a PD case keeps the model of [`super::linear`] bit for bit).
//!
//! Per loop j, `u_j` the chain's output (the controller input `s_c` of MODEL.md §3c):
//!
//! ```text
//! notch (eps, phi; Omega > 0):  n1' = 2 eps cos(phi) e + Omega n2,
//!                               n2' = 2 eps sin(phi) e - Omega n1,     e = u - n1
//!     (n1 = s_hat = a cos th + b sin th and n2 = -a sin th + b cos th of the time-domain
//!     estimator, whose equations are time-invariant in these coordinates: the filter is
//!     exactly e = u - G(s) e, G(s) = 2 eps (s cos phi + Omega sin phi) / (s^2 + Omega^2))
//! channels:  decentralised: c_j = e_j (j = x_A, x_B, y_A, y_B)
//!            modal gains:   c_sigma = (e_A + e_B)/2 with (P, D), c_delta = (e_B - e_A)/2
//!                           with (P_t, D_t), per plane
//! per channel k:  z_k' = (c_k - z_k) / tau,   w_k' = c_k (integral, I != 0)
//!                 i_k = -(P_k c_k + D_k (c_k - z_k) / tau + I w_k)
//!     modal: i_A = i_sigma - i_delta, i_B = i_sigma + i_delta (decentralised: i_j = i_k)
//! cross-feedback (kappa; Omega > 0), per plane: r' = (delta - r) / tau_x,
//!     delta_dot = (delta - r) / tau_x, delta = (e_B - e_A)/2;  g = kappa Omega I_p / (2 b^2 k_i)
//!     i_delta,x += g delta_dot_y,  i_delta,y -= g delta_dot_x  (i_A -= , i_B += the term)
//! ```
//!
//! with `k_i` the model's own small-signal gain ([`super::linear::small_signal_gains`]).
//! The anti-windup of the integral is nonlinear and left out (the linear model integrates
//! always). At a fixed frequency the controller is the transfer matrix `i_act = K(jw) s`
//! (`controller_matrix`), and the sensitivity of loop j, broken at its actuator with the
//! other loops closed, is by the matrix determinant lemma
//!
//! ```text
//! Z = (jw)^2 I + jw G - B (k_x I + k_i K) Sigma^T,   S_j = 1 + k_i K_j Sigma^T Z^-1 beta_j
//! ```
//!
//! (`Sigma` the sensor rows, `B = [beta_l]` the force columns, `K_j` row j of `K`), the
//! reduced form of `linear_chain::s2_exact` with a full `K`: the delay stays exact.
//!
//! **"auto" notch phase** ([`notch_auto_phase_rad`]): Herzog's single-loop condition puts
//! the estimator's poles near `j Omega - eps e^{-j phi} S(j Omega)`, so `phi = arg S(j Omega)`
//! (S of the loop without the notch) moves them straight left, by `eps |S|`. The four loops
//! have their own `S_j`; the phase is that of the sum of the unit phasors `S_j / |S_j|`.

use super::gains::Gains;
use super::state_layout::{Combo, Layout, add_row, re, scaled};
use crate::case::Case;
use nalgebra::{Complex, DMatrix, DVector};

/// The controller input `e` of loop `j`: `u` itself, or `u - n1` with the notch's states
/// (their rows added to `a`) when the notch is on at `omega`.
pub(crate) fn notch(
    a: &mut DMatrix<Complex<f64>>,
    case: &Case,
    lay: &Layout,
    omega: f64,
    j: usize,
    u: Combo,
) -> Combo {
    if !lay.notch {
        return u;
    }
    let k = &case.control;
    let (n1, n2) = (lay.notch(j), lay.notch(j) + 1);
    let mut e = u;
    e.push((n1, re(-1.0)));
    let two_eps = 2.0 * k.notch_gain_per_s;
    let phi = k.notch_phase_rad;
    add_row(a, n1, &e, re(two_eps * phi.cos()));
    a[(n1, n2)] += re(omega);
    add_row(a, n2, &e, re(two_eps * phi.sin()));
    a[(n2, n1)] -= re(omega);
    e
}

/// The controller currents of plane `pl`'s loops `[A, B]` from their inputs `e` (the PD law
/// with its filter, the integral and the modal gains; rows of the filter and integral states
/// added to `a`).
pub(crate) fn controller(
    a: &mut DMatrix<Complex<f64>>,
    case: &Case,
    lay: &Layout,
    pl: usize,
    e: [&Combo; 2],
) -> [Combo; 2] {
    let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
    let tilt = case.control.tilt;
    let (c, law): ([Combo; 2], [(f64, f64); 2]) = match tilt {
        None => ([e[0].clone(), e[1].clone()], [(p, dg), (p, dg)]),
        Some(t) => {
            let mut sigma = scaled(e[0], re(0.5));
            sigma.extend(scaled(e[1], re(0.5)));
            let mut delta = scaled(e[1], re(0.5));
            delta.extend(scaled(e[0], re(-0.5)));
            ([sigma, delta], [(p, dg), (t.p_a_per_m, t.d_as_per_m)])
        }
    };
    let mut out: [Combo; 2] = [Vec::new(), Vec::new()];
    for k in 0..2 {
        let ch = 2 * pl + k;
        let zk = lay.z(ch);
        let (pk, dk) = law[k];
        add_row(a, zk, &c[k], re(1.0 / tau));
        a[(zk, zk)] -= re(1.0 / tau);
        let mut i = scaled(&c[k], re(-(pk + dk / tau)));
        i.push((zk, re(dk / tau)));
        if lay.integral {
            let w = lay.integral(ch);
            add_row(a, w, &c[k], re(1.0));
            i.push((w, re(-case.control.i_gain_a_per_m_s)));
        }
        out[k] = i;
    }
    if tilt.is_some() {
        let [sigma, delta] = out;
        let mut i_a = sigma.clone();
        i_a.extend(scaled(&delta, re(-1.0)));
        let mut i_b = sigma;
        i_b.extend(delta);
        return [i_a, i_b];
    }
    out
}

/// `g = kappa Omega I_p / (2 b^2 k_i)` (A s/m), the cross-feedback's gain at `omega`.
pub(crate) fn cross_gain(case: &Case, gains: &Gains, omega: f64) -> f64 {
    let r = &case.rotor;
    case.control.cross_feedback * omega * r.ip_kgm2 / (2.0 * r.b_m * r.b_m * gains.k_i)
}

/// Adds the cross-feedback's currents to `i_c` (the loops' controller currents), with the
/// rows of its filter states, when it is on at `omega`.
pub(crate) fn cross_feedback(
    a: &mut DMatrix<Complex<f64>>,
    case: &Case,
    gains: &Gains,
    lay: &Layout,
    omega: f64,
    e: &[Combo],
    i_c: &mut [Combo],
) {
    if !lay.cross {
        return;
    }
    let tau_x = case.control.cross_feedback_tau_s;
    let g = cross_gain(case, gains, omega);
    let rate: Vec<Combo> = (0..2)
        .map(|pl| {
            let r = lay.cross(pl);
            let mut delta = scaled(&e[2 * pl + 1], re(0.5));
            delta.extend(scaled(&e[2 * pl], re(-0.5)));
            // delta_dot = (delta - r) / tau_x, r' = delta_dot
            let mut rate = scaled(&delta, re(1.0 / tau_x));
            rate.push((r, re(-1.0 / tau_x)));
            add_row(a, r, &rate, re(1.0));
            rate
        })
        .collect();
    // x plane: i_delta += g delta_dot_y; y plane: i_delta -= g delta_dot_x
    for (pl, (other, sign)) in [(1usize, 1.0), (0, -1.0)].into_iter().enumerate() {
        let t = scaled(&rate[other], re(sign * g));
        i_c[2 * pl].extend(scaled(&t, re(-1.0)));
        i_c[2 * pl + 1].extend(t);
    }
}

/// One channel's law at `jw`: `-(P_k + D_k/tau) + (D_k/tau)/(1 + jw tau) - I/(jw)`.
fn channel(case: &Case, (pk, dk): (f64, f64), jw: Complex<f64>) -> Complex<f64> {
    let tau = case.ctrl.tau_d_s;
    let mut c = re(-(pk + dk / tau)) + re(dk / tau) / (re(1.0) + jw * tau);
    if case.control.i_gain_a_per_m_s != 0.0 {
        c -= re(case.control.i_gain_a_per_m_s) / jw;
    }
    c
}

/// The notch's `e / u = 1 / (1 + G(jw)) = (s^2 + Omega^2) / (s^2 + Omega^2 + 2 eps (s cos phi
/// + Omega sin phi))` at `s = jw` (exactly 0 at `w = Omega`); 1 when off at `omega`.
pub(crate) fn notch_factor(case: &Case, omega: f64, w: f64) -> Complex<f64> {
    let k = &case.control;
    if k.notch_gain_per_s == 0.0 || omega <= 0.0 {
        return re(1.0);
    }
    let jw = Complex::new(0.0, w);
    let num = jw * jw + omega * omega;
    let phi = k.notch_phase_rad;
    num / (num + 2.0 * k.notch_gain_per_s * (jw * phi.cos() + omega * phi.sin()))
}

/// The controller's transfer matrix at `jw`, `i_act = K(jw) s` over the loops (sensor,
/// delay exact, notch, the channel laws with the modal gains, the cross-feedback, amplifier).
pub(crate) fn controller_matrix(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    w: f64,
) -> DMatrix<Complex<f64>> {
    let ch = &case.chain;
    let jw = Complex::new(0.0, w);
    let nq = 2 * planes;
    let (p, dg) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m);
    let mut k = DMatrix::<Complex<f64>>::zeros(nq, nq);
    let c_s = channel(case, (p, dg), jw);
    let c_t = match case.control.tilt {
        Some(t) => channel(case, (t.p_a_per_m, t.d_as_per_m), jw),
        None => c_s,
    };
    for pl in 0..planes {
        let (a, b) = (2 * pl, 2 * pl + 1);
        k[(a, a)] = (c_s + c_t) * 0.5;
        k[(b, b)] = (c_s + c_t) * 0.5;
        k[(a, b)] = (c_s - c_t) * 0.5;
        k[(b, a)] = (c_s - c_t) * 0.5;
    }
    if case.control.cross_feedback != 0.0 && omega > 0.0 && planes == 2 {
        let tau_x = case.control.cross_feedback_tau_s;
        // (g/2) delta_dot / delta = (g/2) jw / (1 + jw tau_x)
        let h = jw / (re(1.0) + jw * tau_x) * (0.5 * cross_gain(case, gains, omega));
        // x rows from delta_y = (e_yB - e_yA)/2: i_xA -= g dd_y, i_xB += g dd_y
        for (rows, cols, sign) in [((0, 1), (2, 3), 1.0), ((2, 3), (0, 1), -1.0)] {
            let t = h * sign;
            k[(rows.0, cols.0)] += t;
            k[(rows.0, cols.1)] -= t;
            k[(rows.1, cols.0)] -= t;
            k[(rows.1, cols.1)] += t;
        }
    }
    let mut f = notch_factor(case, omega, w);
    if ch.sensor_w_rad_s > 0.0 {
        f *= re(ch.sensor_w_rad_s) / (jw + ch.sensor_w_rad_s);
    }
    if ch.n_delay > 0 {
        f *= Complex::new(0.0, -w * ch.n_delay as f64 * case.dt_s).exp();
    }
    if ch.amp_w_rad_s > 0.0 {
        f *= re(ch.amp_w_rad_s) / (jw + ch.amp_w_rad_s);
    }
    k * f
}

/// `S_j(jw)` (complex) of loop `j` at speed `omega` on `planes` planes, broken at its
/// actuator with the other loops closed: the reduced form of the module doc, the delay exact.
/// Infinity when `jw` is a closed-loop eigenvalue (a singular `Z`).
pub(crate) fn s_reduced(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    j: usize,
    w: f64,
) -> Complex<f64> {
    let r = &case.rotor;
    let jw = Complex::new(0.0, w);
    let nq = 2 * planes;
    let k = controller_matrix(case, gains, omega, planes, w);
    let pos = [r.a_m, r.b_m];
    // Sigma^T: s_l = q[2pl+1] + pos_l q[2pl]; B: the force of loop l into (eta, x) of its plane
    let mut sig = DMatrix::<Complex<f64>>::zeros(nq, nq);
    let mut bm = DMatrix::<Complex<f64>>::zeros(nq, nq);
    for l in 0..nq {
        let pl = l / 2;
        sig[(l, 2 * pl + 1)] = re(1.0);
        sig[(l, 2 * pl)] = re(pos[l % 2]);
        bm[(2 * pl, l)] = re(pos[l % 2] / r.coordinate_mass(2 * pl));
        bm[(2 * pl + 1, l)] = re(1.0 / r.coordinate_mass(2 * pl + 1));
    }
    let mut gain = k.map(|v| v * gains.k_i);
    for l in 0..nq {
        gain[(l, l)] += gains.k_x;
    }
    let mut z = -(&bm * gain * &sig);
    for i in 0..nq {
        z[(i, i)] += jw * jw;
    }
    if planes == 2 {
        let g = omega * r.ip_kgm2 / r.it_kgm2;
        z[(0, 2)] += jw * g;
        z[(2, 0)] -= jw * g;
    }
    let rhs: DVector<Complex<f64>> = bm.column(j).into_owned();
    let Some(x) = z.lu().solve(&rhs) else {
        return Complex::new(f64::INFINITY, 0.0);
    };
    let row = k.row(j) * &sig;
    re(1.0) + (row * x)[(0, 0)] * gains.k_i
}

/// `S_j(j w)` (complex) of loop `j` (0..4: x_A, x_B, y_A, y_B; 0..2 at standstill) of
/// `case` at speed `omega` (rad/s), with every element of the case on: the sensitivity of
/// the module doc, the delay exact (an "auto" notch phase resolved, [`with_auto_phase`]).
pub fn loop_sensitivity(case: &Case, omega: f64, j: usize, w: f64) -> Complex<f64> {
    let case = &*with_auto_phase(case);
    let gains = super::gains::small_signal_gains(case);
    let planes = if omega > 0.0 { 2 } else { 1 };
    s_reduced(case, &gains, omega, planes, j, w)
}

/// The "auto" phase of the notch (rad): the phase of the sum over the four loops of
/// `S_j(j Omega) / |S_j(j Omega)|`, `S_j` the sensitivity of the loop without the notch at
/// the case's speed (module doc); 0 at standstill (the notch is inert there).
pub fn notch_auto_phase_rad(case: &Case) -> f64 {
    let omega = case.omega;
    if omega <= 0.0 {
        return 0.0;
    }
    let mut plain = case.clone();
    plain.control.notch_gain_per_s = 0.0;
    let gains = super::gains::small_signal_gains(&plain);
    let sum: Complex<f64> = (0..4)
        .map(|j| {
            let s = s_reduced(&plain, &gains, omega, 2, j, omega);
            s / s.norm()
        })
        .sum();
    sum.arg()
}

/// `case` with an "auto" notch phase taken at the speed `omega` (rad/s) rather than at the
/// case's own ([`notch_auto_phase_rad`] of the case moved to `omega`): the phase an estimator
/// scheduled with the speed uses there, which the linear analysis over a speed range solves
/// with (the phase of the case's own speed would open the notch's poles to the right where
/// `arg S` differs by more than 90 degrees). Any other case as it is.
pub fn with_auto_phase_at(case: &Case, omega: f64) -> std::borrow::Cow<'_, Case> {
    if case.control.notch_phase != crate::physics::control::NotchPhase::Auto {
        return std::borrow::Cow::Borrowed(case);
    }
    let mut c = case.clone();
    c.omega = omega;
    c.control.notch_phase_rad = notch_auto_phase_rad(&c);
    c.omega = case.omega;
    std::borrow::Cow::Owned(c)
}

/// `case` with an "auto" notch phase resolved ([`notch_auto_phase_rad`]; the value
/// [`super::controls::prepare`] gives a case before its run), so that an analysis of a case
/// that was not prepared uses the phase its run uses; any other case as it is.
pub fn with_auto_phase(case: &Case) -> std::borrow::Cow<'_, Case> {
    if case.control.notch_phase != crate::physics::control::NotchPhase::Auto {
        return std::borrow::Cow::Borrowed(case);
    }
    let mut c = case.clone();
    c.control.notch_phase_rad = notch_auto_phase_rad(case);
    std::borrow::Cow::Owned(c)
}

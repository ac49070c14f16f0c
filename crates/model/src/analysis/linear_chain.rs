//! The sensor and amplifier chain in the linear analysis (MODEL.md §3b, issue 14): the closed
//! loop of [`super::linear`] with the chain's lags as states, used when any linear element of
//! the chain is on (the slew limit is nonlinear and left out; without the lags the analysis
//! is the ideal one, unchanged), and when a controller element of MODEL.md §3c is on (its
//! states: [`super::linear_controls`]).
//!
//! Per loop j, with `s_j = B_T^T q` its sensor displacement:
//!
//! ```text
//! sensor low-pass:   s_m' = w_s (s - s_m),                 y = s_m   (else y = s)
//! delay t_d:         u = e^{-s t_d} y
//!     eigenvalues:   Pade (2,2), e^{-s t_d} ~ (s^2 - 6 s/t_d + 12/t_d^2) / (s^2 + 6 s/t_d + 12/t_d^2):
//!                    v1' = v2 / t_d,  v2' = (12/t_d) (y - v1 - v2/2),  u = y - v2
//!                    (the controllable form w1' = w2, w2' = -12/t_d^2 w1 - 6/t_d w2 + y,
//!                    u = y - (12/t_d) w2, scaled v1 = 12 w1/t_d^2, v2 = 12 w2/t_d so that no
//!                    entry is of order 1/t_d^2: the QR iteration then keeps the slow modes)
//!     frequency response: exactly, u = e^{-j w t_d} y at each frequency
//! filter, PD law:    z' = (u - z) / tau,   i_c = -(P + D/tau) u + (D/tau) z
//! amplifier lag:     i_d' = w_a (i_c - i_d)   on the differential current (else i_d = i_c)
//! bearing force:     f_j = k_x s_j + k_i i_d
//! ```
//!
//! The sensitivity of loop j (broken at its actuator, the force term `k_i i_d`; the other
//! loops closed) is at every frequency the ratio of determinants of
//! [`super::linear`] (`S_j = det(jw I - A_j) / det(jw I - A)`, the matrix determinant lemma,
//! which holds at each fixed w also with the complex delay factor), so the delay is exact in
//! the frequency response. At a fixed w the chain states are scalar factors, so the ratio is
//! evaluated on the rotor's 2- or 4-coordinate dynamic stiffness ([`s2_exact`]), not on the
//! extended matrix. Its peak over the band is searched on the frequencies of
//! [`super::linear::peak_of`] (a log grid plus the half-power widths of the Pade model's
//! poles and zeros) and refined by golden section around the largest samples.

use super::gains::Gains;
use super::linear_controls;
pub use super::state_layout::Delay;
use super::state_layout::{Combo, Layout, add_row, re, scaled};
pub(crate) use super::state_layout::{extended, n_states};
use crate::case::Case;
use nalgebra::{Complex, DMatrix};

/// The sensor row `s_j = x + pos_l eta` of loop `j` (`y`, `psi` in plane 1).
fn sensor_row(case: &Case, j: usize) -> Combo {
    let pos = [case.rotor.a_m, case.rotor.b_m];
    let pl = j / 2;
    vec![(2 * pl + 1, re(1.0)), (2 * pl, re(pos[j % 2]))]
}

/// The controller input `u` of loop `j`: its sensor value through the chain's low-pass and
/// delay (rows of those states added to `a`).
fn chain_input(
    a: &mut DMatrix<Complex<f64>>,
    case: &Case,
    lay: &Layout,
    j: usize,
    delay: Delay,
) -> Combo {
    let ch = &case.chain;
    let s = sensor_row(case, j);
    let y: Combo = if lay.sensor {
        let sm = lay.sensor(j);
        add_row(a, sm, &s, re(ch.sensor_w_rad_s));
        a[(sm, sm)] -= re(ch.sensor_w_rad_s);
        vec![(sm, re(1.0))]
    } else {
        s
    };
    let t_d = ch.n_delay as f64 * case.dt_s;
    if lay.pade {
        let (v1, v2) = (lay.pade(j), lay.pade(j) + 1);
        a[(v1, v2)] = re(1.0 / t_d);
        a[(v2, v1)] = re(-12.0 / t_d);
        a[(v2, v2)] = re(-6.0 / t_d);
        add_row(a, v2, &y, re(12.0 / t_d));
        let mut u = y;
        u.push((v2, re(-1.0)));
        u
    } else if let (Delay::Exact(w), true) = (delay, ch.n_delay > 0) {
        scaled(&y, Complex::new(0.0, -w * t_d).exp())
    } else {
        y
    }
}

/// `A` of the extended closed loop with loop `open` broken at its actuator.
pub fn build(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    open: Option<usize>,
    delay: Delay,
) -> DMatrix<Complex<f64>> {
    let ch = &case.chain;
    let r = &case.rotor;
    let (k_i, k_x) = (gains.k_i, gains.k_x);
    let lay = Layout::new(case, planes, omega, delay);
    let nq = lay.nq;
    let n = lay.n();
    let mut a = DMatrix::<Complex<f64>>::zeros(n, n);
    let pos = [r.a_m, r.b_m];
    for i in 0..nq {
        a[(i, nq + i)] = re(1.0);
    }
    // the controller's inputs e (the chain's output through the notch when it is on)
    let e: Vec<Combo> = (0..nq)
        .map(|j| {
            let u = chain_input(&mut a, case, &lay, j, delay);
            linear_controls::notch(&mut a, case, &lay, omega, j, u)
        })
        .collect();
    let mut i_c: Vec<Combo> = (0..planes)
        .flat_map(|pl| {
            linear_controls::controller(&mut a, case, &lay, pl, [&e[2 * pl], &e[2 * pl + 1]])
        })
        .collect();
    linear_controls::cross_feedback(&mut a, case, gains, &lay, omega, &e, &mut i_c);
    for (j, i_c) in i_c.into_iter().enumerate() {
        let (pl, l) = (j / 2, j % 2);
        let i_act: Combo = if lay.amp {
            let id = lay.amp(j);
            add_row(&mut a, id, &i_c, re(ch.amp_w_rad_s));
            a[(id, id)] -= re(ch.amp_w_rad_s);
            vec![(id, re(1.0))]
        } else {
            i_c
        };
        let s = sensor_row(case, j);
        let closed = open != Some(j);
        for (row, lever) in [(2 * pl, pos[l]), (2 * pl + 1, 1.0)] {
            let m = r.coordinate_mass(row);
            add_row(&mut a, nq + row, &s, re(lever * k_x / m));
            if closed {
                add_row(&mut a, nq + row, &i_act, re(lever * k_i / m));
            }
        }
    }
    if planes == 2 {
        a[(nq, nq + 2)] -= re(omega * r.ip_kgm2 / r.it_kgm2);
        a[(nq + 2, nq)] += re(omega * r.ip_kgm2 / r.it_kgm2);
    }
    a
}

/// `i_act = C(jw) s`: one loop's sensor, delay, PD law with its filter and amplifier at `jw`
/// (the chain states of [`build`] at a fixed frequency, the delay exact).
fn loop_gain(case: &Case, w: f64) -> Complex<f64> {
    let ch = &case.chain;
    let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
    let re = |x: f64| Complex::new(x, 0.0);
    let jw = Complex::new(0.0, w);
    // PD law: i_c = -(P + D/tau) u + (D/tau) z, z = u / (1 + jw tau)
    let mut c = re(-(p + dg / tau)) + re(dg / tau) / (re(1.0) + jw * tau);
    if ch.sensor_w_rad_s > 0.0 {
        c *= re(ch.sensor_w_rad_s) / (jw + ch.sensor_w_rad_s);
    }
    if ch.n_delay > 0 {
        c *= Complex::new(0.0, -w * ch.n_delay as f64 * case.dt_s).exp();
    }
    if ch.amp_w_rad_s > 0.0 {
        c *= re(ch.amp_w_rad_s) / (jw + ch.amp_w_rad_s);
    }
    c
}

/// `|S_j(jw)|^2` with the delay exact: `|det(jw I - A_j) / det(jw I - A)|^2`.
///
/// At a fixed `w` every chain state of [`build`] is its input times a scalar, so loop `l`'s
/// actuator current is `C(jw) s_l` ([`loop_gain`]) and the chain block, the same in `A` and
/// `A_j`, cancels from the ratio. What is left is the rotor's dynamic stiffness on the `nq`
/// coordinates `q` (tilt and translation per plane):
///
/// ```text
/// Z = (jw)^2 I - jw G - sum_l beta_l (k_x + k_i C) sigma_l^T,   Z_j = Z + beta_j k_i C sigma_j^T
/// S_j = det(Z_j) / det(Z) = 1 + k_i C sigma_j^T Z^-1 beta_j        (matrix determinant lemma)
/// ```
///
/// with `sigma_l` the sensor row (`s_l = sigma_l^T q`), `beta_l` the force's column (`lever /
/// mass` in the rows of its plane) and `G` the gyroscopic coupling. A singular `Z` (`jw` an
/// eigenvalue) gives infinity.
pub(crate) fn s2_exact(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    j: usize,
    w: f64,
) -> f64 {
    if !case.control.is_pd() {
        return linear_controls::s_reduced(case, gains, omega, planes, j, w).norm_sqr();
    }
    let mut out = [0.0];
    s2_exact_pd(case, gains, omega, planes, &[j], w, &mut out);
    out[0]
}

/// [`s2_exact`] of the x loops `[x_A, x_B]` at once (the PD law: one `Z` and one Schur
/// complement `M` serve both, the same numbers as two calls).
pub(crate) fn s2_exact_x_loops(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    w: f64,
) -> [f64; 2] {
    debug_assert!(case.control.is_pd());
    let mut out = [0.0; 2];
    s2_exact_pd(case, gains, omega, planes, &[0, 1], w, &mut out);
    out
}

/// [`s2_exact`] with the PD law of the loops `js` of one plane into `out`.
fn s2_exact_pd(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    js: &[usize],
    w: f64,
    out: &mut [f64],
) {
    let r = &case.rotor;
    let re = |x: f64| Complex::new(x, 0.0);
    let jw = Complex::new(0.0, w);
    let nq = 2 * planes;
    let c = loop_gain(case, w);
    let mass = |k: usize| r.coordinate_mass(k);
    let pos = [r.a_m, r.b_m];
    // loop l = 2 pl + b: sigma (column, weight) pairs and beta (row, lever / mass) pairs
    let sigma = |l: usize| [(2 * (l / 2) + 1, 1.0), (2 * (l / 2), pos[l % 2])];
    let beta = |l: usize| {
        let pl = l / 2;
        [
            (2 * pl, pos[l % 2] / mass(2 * pl)),
            (2 * pl + 1, 1.0 / mass(2 * pl + 1)),
        ]
    };
    // on the stack (nq is 2 or 4): this runs at every frequency of every loop's peak search
    let mut z = nalgebra::Matrix4::<Complex<f64>>::zeros();
    for i in 0..nq {
        z[(i, i)] = jw * jw;
    }
    if planes == 2 {
        // G: eta'' -= Omega I_p psi' / I_t, psi'' += Omega I_p eta' / I_t
        let g = omega * r.ip_kgm2 / r.it_kgm2;
        z[(0, 2)] += jw * g;
        z[(2, 0)] -= jw * g;
    }
    let kappa = re(gains.k_x) + c * gains.k_i;
    for l in 0..nq {
        for (row, b) in beta(l) {
            for (col, s) in sigma(l) {
                z[(row, col)] -= kappa * (b * s);
            }
        }
    }
    // Z = [[P, E], [-E, P]]: P the 2 x 2 block of a plane (the same in both), E = diag(e, 0)
    // the gyroscopic coupling. A load in one plane sees M = P + E P^-1 E (the Schur
    // complement, det Z = det P det M) in that plane, the same M in either plane, so
    // S_{y_A} = S_{x_A} and S_{y_B} = S_{x_B}
    let p = [[z[(0, 0)], z[(0, 1)]], [z[(1, 0)], z[(1, 1)]]];
    let det_p = p[0][0] * p[1][1] - p[0][1] * p[1][0];
    let e = if planes == 2 { z[(0, 2)] } else { re(0.0) };
    let mut m = p;
    if e != re(0.0) {
        if det_p == re(0.0) {
            for (o, &j) in out.iter_mut().zip(js) {
                *o = s2_lu(&z, nq, j, c * gains.k_i, &beta, &sigma);
            }
            return;
        }
        m[0][0] += e * e * p[1][1] / det_p;
    }
    let det_m = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    for (o, &j) in out.iter_mut().zip(js) {
        if det_m == re(0.0) {
            *o = f64::INFINITY;
            continue;
        }
        let l = j % 2;
        let [(_, r0), (_, r1)] = beta(j);
        let x0 = (m[1][1] * r0 - m[0][1] * r1) / det_m;
        let x1 = (m[0][0] * r1 - m[1][0] * r0) / det_m;
        // s_j = x + pos_l eta in the loop's plane
        let s = x1 + x0 * pos[l];
        *o = (re(1.0) + c * gains.k_i * s).norm_sqr();
    }
}

/// [`s2_exact`]'s last step by an LU solve of the whole `Z` (when the plane block `P` is
/// singular and the block form does not apply): `|1 + k_i C sigma_j^T Z^-1 beta_j|^2`.
fn s2_lu(
    z: &nalgebra::Matrix4<Complex<f64>>,
    nq: usize,
    j: usize,
    kc: Complex<f64>,
    beta: &dyn Fn(usize) -> [(usize, f64); 2],
    sigma: &dyn Fn(usize) -> [(usize, f64); 2],
) -> f64 {
    debug_assert_eq!(nq, 4);
    let mut rhs = nalgebra::Vector4::<Complex<f64>>::zeros();
    for (row, b) in beta(j) {
        rhs[row] = Complex::new(b, 0.0);
    }
    let Some(x) = z.lu().solve(&rhs) else {
        return f64::INFINITY;
    };
    let s = sigma(j)
        .iter()
        .fold(Complex::new(0.0, 0.0), |acc, &(col, v)| acc + x[col] * v);
    (Complex::new(1.0, 0.0) + kc * s).norm_sqr()
}

/// The largest `|S_j(jw)|` over `[w_lo, w_hi]` and where (rad/s), the delay exact: sampled on
/// `ws` (sorted), then golden section between the neighbours of the largest samples.
pub(crate) fn peak_exact(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    j: usize,
    ws: &[f64],
) -> (f64, f64) {
    let (peak, _) = peak_exact_and_maxima(case, gains, omega, planes, j, ws, Refine::Golden);
    peak
}

/// How [`peak_exact_and_maxima`] refines a local maximum between its neighbouring samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Refine {
    /// Golden section to a bracket of `1e-9 w` (the case's own columns).
    Golden,
    /// Brent's method to `1e-9 w` ([`super::search::brent_max`]; the speed range).
    Brent,
}

/// [`peak_exact`] with its refinement chosen, and the frequencies (rad/s) of the (up to four)
/// largest local maxima it refined: where the speed range's search over speed starts its
/// loop's peaks ([`super::linear_range`]).
pub(crate) fn peak_exact_and_maxima(
    case: &Case,
    gains: &Gains,
    omega: f64,
    planes: usize,
    j: usize,
    ws: &[f64],
    refine: Refine,
) -> ((f64, f64), Vec<f64>) {
    let f = |w: f64| s2_exact(case, gains, omega, planes, j, w);
    let v: Vec<f64> = ws.iter().map(|&w| f(w)).collect();
    peak_of_samples(&f, ws, &v, refine)
}

/// [`peak_exact_and_maxima`] after the samples `v = f(ws)` of `f = |S_j|^2`.
pub(crate) fn peak_of_samples(
    f: &dyn Fn(f64) -> f64,
    ws: &[f64],
    v: &[f64],
    refine: Refine,
) -> ((f64, f64), Vec<f64>) {
    let (mut best, mut best_w) = (f64::NEG_INFINITY, f64::NAN);
    let mut local: Vec<usize> = (0..ws.len())
        .filter(|&k| (k == 0 || v[k] >= v[k - 1]) && (k + 1 == ws.len() || v[k] >= v[k + 1]))
        .collect();
    local.sort_by(|&a, &b| v[b].total_cmp(&v[a]));
    local.truncate(4);
    for (k, &x) in v.iter().enumerate() {
        if x > best || x.is_nan() {
            best = if x.is_nan() { f64::INFINITY } else { x };
            best_w = ws[k];
        }
    }
    let mut maxima = Vec::with_capacity(local.len());
    for k in local {
        let (a, b) = (ws[k.saturating_sub(1)], ws[(k + 1).min(ws.len() - 1)]);
        if refine == Refine::Brent {
            let (fx, x) = super::search::brent_max(&mut |w| f(w), (a, b), 1e-9 * b);
            maxima.push(x);
            if fx > best {
                best = fx;
                best_w = x;
            }
            continue;
        }
        let [(x1, f1), (x2, f2)] =
            super::search::golden_section((a, b), f, &|a, b, _| b - a > 1e-9 * b);
        maxima.push(if f1 > f2 { x1 } else { x2 });
        for (x, fx) in [(x1, f1), (x2, f2)] {
            if fx > best {
                best = fx;
                best_w = x;
            }
        }
    }
    ((best.sqrt(), best_w), maxima)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::gains::small_signal_gains;
    use crate::analysis::linear_model::{Model, eigenvalues, s2_and_slope};
    use crate::case::{CaseParams, MaterialKind, Scenario};
    use std::f64::consts::PI;

    fn realistic(delay_s: f64) -> Case {
        let mut p = CaseParams::new(Scenario::Step);
        p.material = MaterialKind::Linear;
        p.sensor_cutoff_hz = 1e4;
        p.delay_s = delay_s;
        p.amp_bandwidth_hz = 1.5e3;
        p.resolve().unwrap()
    }

    /// Without a delay the chain's model is rational: the determinant ratio at jw (the exact
    /// path) equals the pole/zero product of the eigenvalues of A and A_j, within 1e-5
    /// relative (the eigenvalues of the 12-state model, whose states span m to A and 1/s to
    /// 6e4/s, carry relative errors of that order; the ideal 6-state model reaches 1e-8).
    #[test]
    fn determinant_ratio_equals_pole_zero_product_without_delay() {
        let c = realistic(0.0);
        let g = small_signal_gains(&c);
        let m = Model::new(&c, g, 0.0, 1);
        let eig = eigenvalues(m.a(None)).unwrap();
        let mut worst: f64 = 0.0;
        for j in 0..2 {
            let z = eigenvalues(m.a(Some(j))).unwrap();
            for f in [3.0, 30.0, 70.0, 300.0, 3000.0] {
                let w = 2.0 * PI * f;
                let (a, b) = (s2_and_slope(&eig, &z, w).0, s2_exact(&c, &g, 0.0, 1, j, w));
                worst = worst.max((a - b).abs() / a);
            }
        }
        println!(
            "|S|^2 pole/zero vs determinant ratio: worst relative difference {worst:.3e} (bar 1e-5)"
        );
        assert!(worst < 1e-5);
    }

    /// The reduced form of [`s2_exact`] (dynamic stiffness and the determinant lemma) equals
    /// the ratio of the state-space determinants `det(jw I - A_j) / det(jw I - A)` of
    /// [`build`] (nalgebra LU), with the delay exact and each lag on or off,
    /// spinning (2 planes, 4 loops, gyroscopic coupling) and at standstill, within 1e-12
    /// relative in |S|^2 (two factorisations of matrices whose entries span 1 to 1e8).
    #[test]
    fn reduced_form_equals_state_space_determinant_ratio() {
        let omega = 2.0 * PI * 200.0;
        let mut worst: f64 = 0.0;
        // the realistic chain, the delay alone, delay and sensor, delay and amplifier
        for (sensor, amp) in [(1e4, 1.5e3), (0.0, 0.0), (1e4, 0.0), (0.0, 1.5e3)] {
            let mut p = CaseParams::new(Scenario::Step);
            p.material = MaterialKind::Linear;
            p.sensor_cutoff_hz = sensor;
            p.delay_s = 5e-5;
            p.amp_bandwidth_hz = amp;
            let c = p.resolve().unwrap();
            let g = small_signal_gains(&c);
            for (om, planes) in [(0.0, 1), (omega, 2)] {
                for j in 0..2 * planes {
                    for f in [1.0, 9.6, 70.0, 300.0, 2000.0, 1e4] {
                        let w = 2.0 * PI * f;
                        let det = |open: Option<usize>| {
                            let mut m = -build(&c, &g, om, planes, open, Delay::Exact(w));
                            for i in 0..m.nrows() {
                                m[(i, i)] += Complex::new(0.0, w);
                            }
                            m.lu().determinant()
                        };
                        let reference = (det(Some(j)) / det(None)).norm_sqr();
                        let lemma = s2_exact(&c, &g, om, planes, j, w);
                        worst = worst.max((lemma - reference).abs() / reference);
                    }
                }
            }
        }
        println!(
            "|S|^2 reduced form vs state-space determinant ratio: worst relative difference {worst:.3e} (bar 1e-12)"
        );
        assert!(worst < 1e-12);
    }

    /// With every lag off the extended builder gives the ideal model's A (and A_j) of
    /// [`super::super::linear`], entry for entry (1e-12 relative: sums in another order).
    #[test]
    fn builder_without_lags_is_the_ideal_model() {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.material = MaterialKind::Linear;
        let c = p.resolve().unwrap();
        let g = small_signal_gains(&c);
        let m = Model::new(&c, g, c.omega, 2);
        let mut worst: f64 = 0.0;
        for open in [None, Some(0), Some(3)] {
            let a = m.a(open);
            let b = build(&c, &g, c.omega, 2, open, Delay::Pade).map(|x| x.re);
            assert_eq!(a.shape(), b.shape());
            for (x, y) in a.iter().zip(b.iter()) {
                if x != y {
                    worst = worst.max((x - y).abs() / x.abs().max(y.abs()));
                }
            }
        }
        println!(
            "ideal A vs extended builder without lags: worst relative difference {worst:.3e} (bar 1e-12)"
        );
        assert!(worst <= 1e-12);
    }

    /// Pade (2,2) is e^{-s t_d} to O((w t_d)^5): below w t_d = 0.3 the sensitivity of the
    /// Pade model's poles and zeros is the exact one within 1e-4 relative.
    #[test]
    fn pade_sensitivity_approaches_the_exact_delay_at_low_frequency() {
        let c = realistic(5e-5);
        let g = small_signal_gains(&c);
        let m = Model::new(&c, g, 0.0, 1);
        let eig = eigenvalues(m.a(None)).unwrap();
        let z = eigenvalues(m.a(Some(0))).unwrap();
        let t_d = 5e-5;
        let mut worst: f64 = 0.0;
        for f in [10.0, 60.0, 200.0, 500.0, 900.0] {
            let w = 2.0 * PI * f;
            let (a, b) = (s2_and_slope(&eig, &z, w).0, s2_exact(&c, &g, 0.0, 1, 0, w));
            println!(
                "f {f} Hz (w t_d {:.3}): |S| Pade {:.6} exact {:.6}",
                w * t_d,
                a.sqrt(),
                b.sqrt()
            );
            worst = worst.max((a.sqrt() - b.sqrt()).abs() / b.sqrt());
        }
        println!("worst relative difference {worst:.3e} (bar 1e-4)");
        assert!(worst < 1e-4);
    }
}

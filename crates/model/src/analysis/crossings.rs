//! Engine-order crossings of a Campbell diagram (issue 30): the speeds where a mode's whirl
//! frequency equals `k` times the rotation frequency, `f(rpm) = k rpm / 60`, for the engine
//! orders `k` of [`ENGINE_ORDERS`] (or any given), found by bracketing on the speed grid and
//! root finding between the grid points, so that the speeds do not depend on the grid.
//!
//! **Rotor modes** ([`super::campbell_modes`]). A branch is followed from one grid speed to the next
//! by a global greedy matching of the modes by the cost
//!
//! ```text
//! cost = |lambda_1 - lambda_0| / max(|lambda_0|, |lambda_1|) + (1 - MAC(q_0, q_1)) + [whirl differs]
//! MAC(q_0, q_1) = |q_0^H q_1|^2 / (|q_0|^2 |q_1|^2)      (q: the rotor displacement part)
//! ```
//!
//! (the pairs of least cost first, each mode used once; a link of cost above
//! [`MAX_LINK_COST`] ends the branch). The shape term keeps a cylindrical and a conical branch
//! apart where their frequencies cross, which index or frequency order does not. Where
//! `g = f - k rpm/60` changes sign along a branch between two grid speeds, Brent's zero finder
//! ([`super::search`]) solves `g = 0` on the continuous function: at each trial speed the
//! eigenproblem is solved again and the mode of least cost against the two bracketing modes
//! (their eigenvalue interpolated linearly in speed, the mean of the two MACs, the same whirl)
//! is taken. The frequency, damping ratio and rotor participation written are the matched
//! mode's at the root. A crossing is reported for rotor modes only (rotor participation at the
//! root at least [`super::campbell_modes::ROTOR_MODE_MIN`]).
//!
//! **Shell modes** (MODEL.md §10, [`crate::physics::shell`]): the n = 2, 3 modes' forward and
//! backward branches in the stationary frame (the frame of an excitation fixed to the housing),
//! from the closed form, with the same bracketing and root finding; they carry no damping.
//!
//! **Near misses.** Two crossings inside one grid interval (a branch dipping through the line
//! and back) give no sign change. Where `|g|` has a local minimum at a grid speed without a
//! sign change on either side, the least value of `sign(g) g` on the two intervals around it is
//! searched (Brent's minimiser); if it reaches 0 or below, both crossings are solved on either
//! side of it. A tangency that the minimum does not reach (`g` of one sign at that accuracy)
//! is not reported. This costs a search only at the local minima of `|g|`.

use crate::analysis::campbell_modes::{Mode, SpeedPoint, Whirl, modes_with};
use crate::analysis::gains::Gains;
use crate::analysis::search::{brent_max, brent_root};
use crate::case::Case;
use crate::physics::flywheel::rpm_to_rad_s;
use crate::physics::shell::{Frame, ShellKind, shell_modes};
use nalgebra::Complex;
use std::f64::consts::PI;

/// The engine orders of a Campbell diagram by default: 1x (unbalance), 2x and 4x.
pub const ENGINE_ORDERS: [u32; 3] = [1, 2, 4];

/// A link between grid speeds above this cost ends a branch (module doc).
pub const MAX_LINK_COST: f64 = 0.75;

/// Absolute tolerance of a crossing speed (rpm).
pub const RPM_TOL: f64 = 1e-4;

/// What a crossing mode belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A rigid-rotor mode of the closed loop.
    Rotor,
    /// A shell (deformation) mode of the rotor, MODEL.md §10.
    Shell,
}

impl Source {
    /// `rotor` or `shell`.
    pub fn name(self) -> &'static str {
        match self {
            Source::Rotor => "rotor",
            Source::Shell => "shell",
        }
    }
}

/// One crossing of an engine-order line.
#[derive(Debug, Clone, PartialEq)]
pub struct Critical {
    /// Rotor or shell mode.
    pub source: Source,
    /// The mode: `cylindrical` or `conical` (rotor, [`super::campbell_modes::Shape`]), or e.g.
    /// `n2_pure_radial` (shell).
    pub mode: String,
    /// Whirl (branch) direction.
    pub whirl: Whirl,
    /// Engine order `k` (-).
    pub order: u32,
    /// Speed (rpm).
    pub rpm: f64,
    /// Frequency there, `k rpm / 60` (Hz).
    pub freq_hz: f64,
    /// Damping ratio of the mode there (-); NaN for a shell mode (undamped closed form).
    pub damping_ratio: f64,
    /// Rotor participation of the mode there (-); NaN for a shell mode.
    pub rotor_participation: f64,
}

/// `MAC` of two rotor parts (module doc).
fn mac(a: &[Complex<f64>; 4], b: &[Complex<f64>; 4]) -> f64 {
    let dot: Complex<f64> = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|c| c.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|c| c.norm_sqr()).sum();
    if na > 0.0 && nb > 0.0 {
        dot.norm_sqr() / (na * nb)
    } else {
        0.0
    }
}

/// The link cost of modes `m0` and `m1` (module doc).
pub fn link_cost(m0: &Mode, m1: &Mode) -> f64 {
    let (l0, l1) = (m0.lambda(), m1.lambda());
    let scale = l0.norm().max(l1.norm());
    let dl = if scale > 0.0 {
        (l1 - l0).norm() / scale
    } else {
        0.0
    };
    dl + (1.0 - mac(&m0.q, &m1.q)) + if m0.whirl == m1.whirl { 0.0 } else { 1.0 }
}

/// For each mode of `p0`, the mode of `p1` it continues into (greedy matching, module doc).
fn links(p0: &SpeedPoint, p1: &SpeedPoint) -> Vec<Option<usize>> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, m0) in p0.modes.iter().enumerate() {
        for (j, m1) in p1.modes.iter().enumerate() {
            let c = link_cost(m0, m1);
            if c <= MAX_LINK_COST {
                pairs.push((c, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut to = vec![None; p0.modes.len()];
    let mut used = vec![false; p1.modes.len()];
    for (_, i, j) in pairs {
        if to[i].is_none() && !used[j] {
            to[i] = Some(j);
            used[j] = true;
        }
    }
    to
}

/// The branches of the rotor modes over `points`: runs of `(point, mode)` indices linked from
/// one speed to the next. Unsolved speeds end every branch.
pub fn branches(points: &[SpeedPoint]) -> Vec<Vec<(usize, usize)>> {
    let mut done: Vec<Vec<(usize, usize)>> = Vec::new();
    let mut open: Vec<Vec<(usize, usize)>> = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let mut next: Vec<Vec<(usize, usize)>> = Vec::new();
        let mut taken = vec![false; p.modes.len()];
        if i > 0 {
            let to = links(&points[i - 1], p);
            for mut b in open.drain(..) {
                let &(_, j0) = b.last().expect("a branch is never empty");
                match to[j0] {
                    Some(j1) => {
                        taken[j1] = true;
                        b.push((i, j1));
                        next.push(b);
                    }
                    None => done.push(b),
                }
            }
        }
        for (j, t) in taken.iter().enumerate() {
            if !t {
                next.push(vec![(i, j)]);
            }
        }
        open = next;
    }
    done.extend(open);
    done
}

/// The roots of `g` on the grid `x` (increasing) with the values `gx = g(x)`: every sign
/// change between neighbours, and the pairs of roots around a local minimum of `|g|` (module
/// doc). `eval(i, x)` is `g(x)` on interval `i` (`x[i] <= x <= x[i+1]`). Returns
/// `(root, interval)`, increasing.
pub fn grid_roots(
    x: &[f64],
    gx: &[f64],
    eval: &mut dyn FnMut(usize, f64) -> f64,
) -> Vec<(f64, usize)> {
    let mut roots = Vec::new();
    let n = x.len();
    for i in 0..n.saturating_sub(1) {
        let (g0, g1) = (gx[i], gx[i + 1]);
        if g0 == 0.0 {
            roots.push((x[i], i));
        } else if (g0 < 0.0) != (g1 < 0.0) && g1 != 0.0 {
            let mut f = |r: f64| eval(i, r);
            let r = brent_root(&mut f, (x[i], g0), (x[i + 1], g1), RPM_TOL);
            if r.is_finite() {
                roots.push((r, i));
            }
        }
    }
    if n >= 2 && gx[n - 1] == 0.0 {
        roots.push((x[n - 1], n - 2));
    }
    for i in 1..n.saturating_sub(1) {
        let (gl, g, gr) = (gx[i - 1], gx[i], gx[i + 1]);
        let one_sign = (gl > 0.0 && g > 0.0 && gr > 0.0) || (gl < 0.0 && g < 0.0 && gr < 0.0);
        if !(one_sign && g.abs() < gl.abs() && g.abs() <= gr.abs()) {
            continue;
        }
        let s = g.signum();
        let side = |r: f64| if r <= x[i] { i - 1 } else { i };
        let mut h = |r: f64| -s * eval(side(r), r);
        let (neg_min, at) = brent_max(&mut h, (x[i - 1], x[i + 1]), RPM_TOL);
        if -neg_min > 0.0 || !at.is_finite() {
            continue;
        }
        let gm = -neg_min * s;
        for (lo, glo, hi, ghi) in [(x[i - 1], gl, at, gm), (at, gm, x[i + 1], gr)] {
            let k = side(0.5 * (lo + hi));
            let mut f = |r: f64| eval(k, r);
            let r = brent_root(&mut f, (lo, glo), (hi, ghi), RPM_TOL);
            if r.is_finite() {
                roots.push((r, k));
            }
        }
    }
    roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    roots.dedup_by(|a, b| (a.0 - b.0).abs() <= 10.0 * RPM_TOL);
    roots
}

/// The mode of `case` at `rpm` that continues the branch through `m0` (at `r0`) and `m1` (at
/// `r1`): least cost against the interpolated eigenvalue and both shapes, the same whirl.
fn mode_between(
    (case, gains): (&Case, Gains),
    rpm: f64,
    (r0, m0): (f64, &Mode),
    (r1, m1): (f64, &Mode),
) -> Option<Mode> {
    let p = modes_with(case, gains, rpm);
    let t = if r1 > r0 { (rpm - r0) / (r1 - r0) } else { 0.0 };
    let lam = m0.lambda() + (m1.lambda() - m0.lambda()) * t;
    let cost = |m: &Mode| {
        let dl = (m.lambda() - lam).norm() / lam.norm().max(m.lambda().norm());
        dl + 1.0 - 0.5 * (mac(&m.q, &m0.q) + mac(&m.q, &m1.q))
    };
    p.modes
        .into_iter()
        .filter(|m| m.whirl == m0.whirl)
        .min_by(|a, b| cost(a).total_cmp(&cost(b)))
}

/// The engine-order crossings of the rotor modes of `case` over the diagram's `points` for the
/// orders `orders` (module doc), by speed within each order; `gains`: the small-signal gains
/// of `case`.
pub fn rotor_crossings(
    case: &Case,
    gains: Gains,
    points: &[SpeedPoint],
    orders: &[u32],
) -> Vec<Critical> {
    let mut out = Vec::new();
    for b in branches(points).iter().filter(|b| b.len() >= 2) {
        let x: Vec<f64> = b.iter().map(|&(i, _)| points[i].rpm).collect();
        let m: Vec<&Mode> = b.iter().map(|&(i, j)| &points[i].modes[j]).collect();
        for &k in orders {
            let line = |r: f64| f64::from(k) * r / 60.0;
            let gx: Vec<f64> = m
                .iter()
                .zip(&x)
                .map(|(m, &r)| m.freq_hz - line(r))
                .collect();
            let mut eval = |i: usize, r: f64| {
                mode_between((case, gains), r, (x[i], m[i]), (x[i + 1], m[i + 1]))
                    .map_or(f64::NAN, |md| md.freq_hz - line(r))
            };
            for (r, i) in grid_roots(&x, &gx, &mut eval) {
                let Some(md) = mode_between((case, gains), r, (x[i], m[i]), (x[i + 1], m[i + 1]))
                else {
                    continue;
                };
                if !md.is_rotor() {
                    continue;
                }
                out.push(Critical {
                    source: Source::Rotor,
                    mode: md.shape.name().into(),
                    whirl: md.whirl,
                    order: k,
                    rpm: r,
                    freq_hz: line(r),
                    damping_ratio: md.damping_ratio,
                    rotor_participation: md.rotor_participation,
                });
            }
        }
    }
    sort(&mut out);
    out
}

/// The engine-order crossings of the n = 2, 3 shell modes' stationary-frame branches of
/// `case` (MODEL.md §10, the case's `youngs_modulus_pa`), bracketed on the speeds `rpms`.
pub fn shell_crossings(case: &Case, rpms: &[f64], orders: &[u32]) -> Vec<Critical> {
    let mut out = Vec::new();
    for sm in shell_modes(&case.design, case.youngs_modulus_pa) {
        let kind = match sm.kind {
            ShellKind::A => "pure_radial",
            ShellKind::B => "radial_shearing",
        };
        for whirl in [Whirl::Forward, Whirl::Backward] {
            let f = |r: f64| {
                let b = sm.at_speed(rpm_to_rad_s(r), Frame::Stationary);
                let w = if whirl == Whirl::Forward {
                    b.fw_rad_s
                } else {
                    b.bw_rad_s
                };
                w / (2.0 * PI)
            };
            for &k in orders {
                let g = |r: f64| f(r) - f64::from(k) * r / 60.0;
                let gx: Vec<f64> = rpms.iter().map(|&r| g(r)).collect();
                for (r, _) in grid_roots(rpms, &gx, &mut |_, r| g(r)) {
                    out.push(Critical {
                        source: Source::Shell,
                        mode: format!("n{}_{kind}", sm.n),
                        whirl,
                        order: k,
                        rpm: r,
                        freq_hz: f64::from(k) * r / 60.0,
                        damping_ratio: f64::NAN,
                        rotor_participation: f64::NAN,
                    });
                }
            }
        }
    }
    sort(&mut out);
    out
}

/// By engine order, then speed.
fn sort(v: &mut [Critical]) {
    v.sort_by(|a, b| a.order.cmp(&b.order).then(a.rpm.total_cmp(&b.rpm)));
}

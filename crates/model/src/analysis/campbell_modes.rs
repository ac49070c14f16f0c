//! The modes of one case at one speed for the Campbell diagram ([`super::campbell`]): each
//! oscillating eigenvalue of the closed loop with its whirl direction, shape and rotor
//! participation (the equations are in [`super::campbell`]'s module doc).

use crate::analysis::gains::{Gains, small_signal_gains};
use crate::analysis::linear_model::Model;
use crate::case::Case;
use crate::physics::flywheel::rpm_to_rad_s;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// Whirl direction of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Whirl {
    /// Forward (with the spin).
    Forward,
    /// Backward (against the spin).
    Backward,
}

impl Whirl {
    /// `forward` or `backward`.
    pub fn name(self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
        }
    }
}

/// One oscillating mode at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Rank by frequency within its whirl class (1 = lowest).
    pub rank: usize,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Whirl frequency `Im(lambda)/2pi` (Hz).
    pub freq_hz: f64,
    /// Damping ratio `-Re/|lambda|` (-).
    pub damping_ratio: f64,
    /// Real part (1/s).
    pub re_per_s: f64,
    /// Rotor participation (-, 0 to 1): the share of the rotor's displacement and velocity
    /// states in the mode's participation factors `|w_k v_k|` (module doc).
    pub rotor_participation: f64,
    /// Shape of the rotor part: in phase (cylindrical) or opposite (conical) at the bearings.
    pub shape: Shape,
    /// The rotor displacement part `q` of the right eigenvector (4 states: tilt and
    /// translation of each plane), unit norm: what a branch is followed by.
    pub q: [Complex<f64>; 4],
}

impl Mode {
    /// The eigenvalue `Re + j 2 pi f` (1/s).
    pub fn lambda(&self) -> Complex<f64> {
        Complex::new(self.re_per_s, 2.0 * PI * self.freq_hz)
    }

    /// Whether this is a rotor mode: [`Mode::rotor_participation`] at least
    /// [`ROTOR_MODE_MIN`].
    pub fn is_rotor(&self) -> bool {
        self.rotor_participation >= ROTOR_MODE_MIN
    }
}

/// Least rotor participation of a rotor mode (-).
pub const ROTOR_MODE_MIN: f64 = 0.5;

/// The rotor part's shape at the bearings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The bearing motions in phase: `|x_A + x_B| >= |x_A - x_B|` summed over both planes.
    Cylindrical,
    /// In opposite phase (a tilt about a point between the bearings).
    Conical,
}

impl Shape {
    /// `cylindrical` or `conical`.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Cylindrical => "cylindrical",
            Shape::Conical => "conical",
        }
    }
}

/// The modes at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedPoint {
    /// Speed (rpm).
    pub rpm: f64,
    /// Oscillating modes (Im > 0), forward then backward, each by rank.
    pub modes: Vec<Mode>,
    /// Real (non-oscillating) eigenvalues (1/s).
    pub real_eig_per_s: Vec<f64>,
    /// Whether the eigenvalues were found ([`crate::analysis::linear::eigenvalues`], bounded
    /// iterations): an unsolved speed has no modes.
    pub solved: bool,
}

/// Right eigenvector of `a` for `lambda` (inverse iteration).
fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = a.nrows();
    let shift = lambda * (1.0 + 1e-10) + Complex::new(1e-300, 0.0);
    let mut m = a.map(|v| Complex::new(v, 0.0));
    for d in 0..n {
        m[(d, d)] -= shift;
    }
    let lu = m.lu();
    let mut v = DVector::from_fn(n, |k, _| Complex::new(1.0 + 0.1 * k as f64, 0.3));
    for _ in 0..2 {
        if let Some(x) = lu.solve(&v) {
            let norm = x.norm();
            if norm > 0.0 && norm.is_finite() {
                v = x / Complex::new(norm, 0.0);
            }
        }
    }
    v
}

/// The modes of `case` at `rpm` (both planes whatever the speed: 12 states, and the chain's
/// when it has any, solved as the linear analysis solves them, [`Model::eigenvalues`]).
pub fn modes_at(case: &Case, rpm: f64) -> SpeedPoint {
    modes_with(case, small_signal_gains(case), rpm)
}

/// [`modes_at`] with the small-signal gains `gains` of `case` (they do not depend on the
/// speed: a diagram finds them once).
pub fn modes_with(case: &Case, gains: Gains, rpm: f64) -> SpeedPoint {
    let omega = rpm_to_rad_s(rpm);
    let model = Model::new(case, gains, omega, 2);
    let a = model.a(None);
    let Some(eig) = model.eigenvalues(a.clone()) else {
        return SpeedPoint {
            rpm,
            modes: Vec::new(),
            real_eig_per_s: Vec::new(),
            solved: false,
        };
    };
    let (r_a, r_b) = (case.rotor.a_m, case.rotor.b_m);
    // |Im| <= 1e-9 |lambda|: a real eigenvalue (a repeated real pair may come out of the QR
    // iteration with an Im of rounding size)
    let real = |l: &Complex<f64>| l.im.abs() <= 1e-9 * l.norm();
    let mut osc: Vec<Complex<f64>> = eig
        .iter()
        .copied()
        .filter(|l| l.im > 0.0 && !real(l))
        .collect();
    osc.sort_by(|x, y| x.im.total_cmp(&y.im));
    let real_eig_per_s = eig.iter().filter(|l| real(l)).map(|l| l.re).collect();
    let at = a.transpose();
    // (whirl, eigenvalue, shape, rotor participation, rotor part)
    type Found = (Whirl, Complex<f64>, Shape, f64, [Complex<f64>; 4]);
    let mut found: Vec<Found> = Vec::new();
    let mut k = 0;
    while k < osc.len() {
        let v = eigenvector(&a, osc[k]);
        let w = eigenvector(&at, osc[k]);
        let (p, q, shape) = (
            participation(&v, &w, N_ROTOR_STATES),
            rotor_q(&v),
            shape_of(&v, r_a, r_b),
        );
        // a degenerate pair spans both circular motions
        if k + 1 < osc.len() && (osc[k + 1] - osc[k]).norm() <= 1e-9 * osc[k].norm() {
            found.push((Whirl::Forward, osc[k], shape, p, q));
            found.push((Whirl::Backward, osc[k + 1], shape, p, q));
            k += 2;
            continue;
        }
        found.push((whirl_of(&v, r_a, r_b), osc[k], shape, p, q));
        k += 1;
    }
    let mut modes = Vec::with_capacity(osc.len());
    for whirl in [Whirl::Forward, Whirl::Backward] {
        for (k, &(_, l, shape, p, q)) in found.iter().filter(|f| f.0 == whirl).enumerate() {
            modes.push(Mode {
                rank: k + 1,
                whirl,
                freq_hz: l.im / (2.0 * PI),
                damping_ratio: -l.re / l.norm(),
                re_per_s: l.re,
                rotor_participation: p,
                shape,
                q,
            });
        }
    }
    SpeedPoint {
        rpm,
        modes,
        real_eig_per_s,
        solved: true,
    }
}

/// The rotor's states of the two-plane model: its four generalised coordinates (tilt and
/// translation per plane) and their rates.
const N_ROTOR_STATES: usize = 8;

/// The rotor share of the participation factors `|w_k v_k|` of the right eigenvector `v` and
/// the left one `w` (`w^T A = lambda w^T`): the first `n_rotor` states (`q`, `q'`) against
/// all. Unchanged by any scaling of the states (units), unlike a share of `|v|^2`.
fn participation(v: &DVector<Complex<f64>>, w: &DVector<Complex<f64>>, n_rotor: usize) -> f64 {
    let p: Vec<f64> = v
        .iter()
        .zip(w.iter())
        .map(|(a, b)| (a * b).norm())
        .collect();
    let all: f64 = p.iter().sum();
    if all > 0.0 && all.is_finite() {
        p[..n_rotor].iter().sum::<f64>() / all
    } else {
        0.0
    }
}

/// The rotor displacement part of `v`, unit norm.
fn rotor_q(v: &DVector<Complex<f64>>) -> [Complex<f64>; 4] {
    let q = [v[0], v[1], v[2], v[3]];
    let n = q.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    if n > 0.0 && n.is_finite() {
        q.map(|c| c / n)
    } else {
        q
    }
}

/// The sensor motions `(x_l, y_l)` at the levers `r_a`, `r_b` of the eigenvector `v`.
fn sensor_motion(
    v: &DVector<Complex<f64>>,
    r_a: f64,
    r_b: f64,
) -> [(Complex<f64>, Complex<f64>); 2] {
    [r_a, r_b].map(|lever| (v[1] + v[0] * lever, v[3] + v[2] * lever))
}

/// Forward when `F >= B` (module doc).
fn whirl_of(v: &DVector<Complex<f64>>, r_a: f64, r_b: f64) -> Whirl {
    let j = Complex::new(0.0, 1.0);
    let (mut fw, mut bw) = (0.0, 0.0);
    for (x, y) in sensor_motion(v, r_a, r_b) {
        fw += (x + j * y).norm_sqr();
        bw += (x - j * y).norm_sqr();
    }
    if fw >= bw {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

/// Cylindrical when the bearing motions are in phase (summed over both planes).
fn shape_of(v: &DVector<Complex<f64>>, r_a: f64, r_b: f64) -> Shape {
    let [(xa, ya), (xb, yb)] = sensor_motion(v, r_a, r_b);
    let same = (xa + xb).norm_sqr() + (ya + yb).norm_sqr();
    let opposite = (xa - xb).norm_sqr() + (ya - yb).norm_sqr();
    if same >= opposite {
        Shape::Cylindrical
    } else {
        Shape::Conical
    }
}

/// Step of [`default_rpms`] (rpm).
pub const DEFAULT_RPM_STEP: f64 = 250.0;

/// The default speeds of a Campbell diagram: 0 to the rotor's maximum speed in steps of
/// [`DEFAULT_RPM_STEP`], the maximum speed itself last.
pub fn default_rpms(case: &Case) -> Vec<f64> {
    let max = crate::physics::flywheel::rad_s_to_rpm(case.design.omega_max);
    let n = (max / DEFAULT_RPM_STEP).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| k as f64 * DEFAULT_RPM_STEP).collect();
    if max - v[n] > 1e-9 * max {
        v.push(max);
    }
    v
}

//! Linearised closed loop of one case: stability, damping and the ISO 14839-3 sensitivity
//! (issue 5; MODEL.md §2-4 linearised).
//!
//! About the bias point (s = 0, i = i0) with linear rotor material (mu_r), each magnet pulls
//! `f_e = A_p mu0 mu_r^2 N^2 i^2 / (2 g mu_r + l_r)^2` (eq. 17, 23 with B = mu0 mu_r H), so an
//! axis of differential driving gives `f = k_i i_c + k_x s` with
//!
//! ```text
//! k_i = 4 f_e0 / i0 = 4 A_p mu0 mu_r^2 N^2 i0 / D^2,   k_x = 8 mu_r f_e0 / D,   D = 2 g0 mu_r + l_r
//! ```
//!
//! (k_x > 0: the negative stiffness of the bearing). With the PD law of MODEL.md §3 and the
//! rotor of eq. (12)-(13), the closed loop `x' = A x` has 12 states `x = [q, q', z]`:
//!
//! ```text
//! q''  = M^-1 ( -Omega G q' + B_T [ (k_x - k_i (P + D/tau)) B_T^T q + k_i (D/tau) z ] )
//! z'   = (B_T^T q - z) / tau
//! ```
//!
//! Reported: the largest real part of the eigenvalues, the damping ratio `-Re/|lambda|` and
//! frequency `|Im|/2pi` of the least-damped mode, and the sensitivity peak: for each loop j,
//! `L_j` is the loop broken at its controller output with the other three closed; over 2000
//! log-spaced frequencies from 1 Hz to 10 kHz, `sensitivity_peak_db` is the largest
//! `|1/(1 + L_j(jw))|` in dB, and `iso_zone` its zone (ISO 14839-3:2006, Mechanical vibration
//! — Vibration of rotating machinery equipped with active magnetic bearings — Part 3:
//! Evaluation of stability: zone limits 9.5, 12 and 14 dB, as [`IsoZones`]).
//!
//! At standstill the x and y planes are decoupled and identical, so the analysis runs on the
//! x plane (6 states) alone; spinning, on all 12.

use crate::case::Case;
use crate::physics::material::MU0;
use nalgebra::{Complex, DMatrix, DVector};

/// ISO 14839-3 sensitivity zone limits (dB). Defaults are the standard's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoZones {
    /// A/B limit (dB); default 9.5.
    pub a_b_db: f64,
    /// B/C limit (dB); default 12.
    pub b_c_db: f64,
    /// C/D limit (dB); default 14.
    pub c_d_db: f64,
}

impl Default for IsoZones {
    fn default() -> Self {
        IsoZones {
            a_b_db: 9.5,
            b_c_db: 12.0,
            c_d_db: 14.0,
        }
    }
}

impl IsoZones {
    /// The zone of a sensitivity peak; an unstable loop is zone D whatever its peak.
    pub fn zone(&self, peak_db: f64, stable: bool) -> &'static str {
        if !stable || !peak_db.is_finite() || peak_db >= self.c_d_db {
            "D"
        } else if peak_db >= self.b_c_db {
            "C"
        } else if peak_db >= self.a_b_db {
            "B"
        } else {
            "A"
        }
    }
}

/// Frequencies of the sensitivity sweep.
pub const N_FREQ: usize = 2000;
/// Lowest frequency (Hz).
pub const F_LO_HZ: f64 = 1.0;
/// Highest frequency (Hz).
pub const F_HI_HZ: f64 = 10_000.0;

/// What the linear analysis reports.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearResult {
    /// Force/current gain per axis (N/A).
    pub k_i: f64,
    /// Negative stiffness per axis (N/m).
    pub k_x: f64,
    /// Largest real part of the closed-loop eigenvalues (1/s); < 0 is stable.
    pub max_re_eig_per_s: f64,
    /// Smallest damping ratio -Re/|lambda| over the eigenvalues (-).
    pub min_damping_ratio: f64,
    /// Frequency |Im|/2pi of that least-damped mode (Hz).
    pub least_damped_hz: f64,
    /// Largest sensitivity |1/(1 + L_j)| over loops and frequencies (dB).
    pub sensitivity_peak_db: f64,
    /// ISO 14839-3 zone of the peak (A, B, C, D; D when unstable).
    pub iso_zone: &'static str,
}

/// Column names of [`LinearResult::values`], in order.
pub const LINEAR_NAMES: [&str; 5] = [
    "max_re_eig_per_s",
    "min_damping_ratio",
    "least_damped_hz",
    "sensitivity_peak_db",
    "iso_zone",
];

impl LinearResult {
    /// Values in [`LINEAR_NAMES`] order.
    pub fn values(&self) -> [String; 5] {
        use crate::util::fmt_f64 as f;
        [
            f(self.max_re_eig_per_s),
            f(self.min_damping_ratio),
            f(self.least_damped_hz),
            f(self.sensitivity_peak_db),
            self.iso_zone.to_string(),
        ]
    }
}

/// `(k_i, k_x)` of one axis at the bias point with linear material `mu_r`.
pub fn bearing_gains(case: &Case) -> (f64, f64) {
    let em = &case.magnet;
    let mu_r = case.mu_r;
    let i0 = case.ctrl.i0_a;
    let d = 2.0 * em.g0_m * mu_r + em.l_r_m;
    let c = em.a_p_m2 * MU0 * mu_r * mu_r * em.turns * em.turns;
    let f_e0 = c * i0 * i0 / (d * d);
    (4.0 * c * i0 / (d * d), 8.0 * mu_r * f_e0 / d)
}

/// The closed-loop model: `A`, and per loop j the input column `b_j` (actuator current of loop
/// j) and output row `c_j` (controller output of loop j), with loop `open` (if any) broken.
struct Model {
    n: usize,
    planes: usize,
}

impl Model {
    /// Builds `A` with loop `open` broken (its controller output no longer drives its magnets).
    fn a(&self, case: &Case, open: Option<usize>) -> DMatrix<f64> {
        let (k_i, k_x) = bearing_gains(case);
        let r = &case.rotor;
        let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
        let nq = 2 * self.planes; // generalised coordinates
        let n = self.n;
        let mut a = DMatrix::<f64>::zeros(n, n);
        // q indices: plane 0: eta = 0, x = 1; plane 1: psi = 2, y = 3. loops: plane 0: x_A = 0,
        // x_B = 1; plane 1: y_A = 2, y_B = 3 (the order of MODEL.md §3).
        let mass = |k: usize| {
            if k.is_multiple_of(2) {
                r.it_kgm2
            } else {
                r.m_kg
            }
        };
        // B_T^T: sensor l of plane pl = q[2pl+1] + pos_l * q[2pl]
        let pos = [r.a_m, r.b_m];
        for k in 0..nq {
            a[(k, nq + k)] = 1.0;
        }
        for pl in 0..self.planes {
            for l in 0..2 {
                let loop_j = 2 * pl + l;
                let closed = open != Some(loop_j);
                // force of loop j: k_x s_j + (closed) k_i (-(P + D/tau) s_j + (D/tau) z_j)
                let ks = k_x - if closed { k_i * (p + dg / tau) } else { 0.0 };
                let kz = if closed { k_i * dg / tau } else { 0.0 };
                // s_j = q[2pl+1] + pos[l] q[2pl]; the force enters eta/psi with pos[l], x/y with 1
                for (row, lever) in [(2 * pl, pos[l]), (2 * pl + 1, 1.0)] {
                    let m = mass(row);
                    a[(nq + row, 2 * pl + 1)] += lever * ks / m;
                    a[(nq + row, 2 * pl)] += lever * ks * pos[l] / m;
                    a[(nq + row, 2 * nq + loop_j)] += lever * kz / m;
                }
                // z_j' = (s_j - z_j) / tau
                a[(2 * nq + loop_j, 2 * pl + 1)] = 1.0 / tau;
                a[(2 * nq + loop_j, 2 * pl)] = pos[l] / tau;
                a[(2 * nq + loop_j, 2 * nq + loop_j)] = -1.0 / tau;
            }
        }
        if self.planes == 2 {
            // gyroscopics: eta'' -= Omega I_p psi' / I_t, psi'' += Omega I_p eta' / I_t
            a[(nq, nq + 2)] -= case.omega * r.ip_kgm2 / r.it_kgm2;
            a[(nq + 2, nq)] += case.omega * r.ip_kgm2 / r.it_kgm2;
        }
        a
    }

    /// Input column of loop j's actuator current (N/A into the accelerations).
    fn b(&self, case: &Case, j: usize) -> DVector<f64> {
        let (k_i, _) = bearing_gains(case);
        let r = &case.rotor;
        let nq = 2 * self.planes;
        let (pl, l) = (j / 2, j % 2);
        let pos = [r.a_m, r.b_m];
        let mut b = DVector::zeros(self.n);
        b[nq + 2 * pl] = pos[l] * k_i / r.it_kgm2;
        b[nq + 2 * pl + 1] = k_i / r.m_kg;
        b
    }

    /// Output row of loop j's controller: c_j = -(P s_j + (D/tau)(s_j - z_j)).
    fn c(&self, case: &Case, j: usize) -> DVector<f64> {
        let r = &case.rotor;
        let nq = 2 * self.planes;
        let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
        let (pl, l) = (j / 2, j % 2);
        let pos = [r.a_m, r.b_m];
        let mut c = DVector::zeros(self.n);
        let ks = -(p + dg / tau);
        c[2 * pl + 1] = ks;
        c[2 * pl] = ks * pos[l];
        c[2 * nq + j] = dg / tau;
        c
    }
}

/// Runs the linear analysis of `case`.
pub fn analyse(case: &Case, zones: &IsoZones) -> LinearResult {
    let planes = if case.omega > 0.0 { 2 } else { 1 };
    let model = Model {
        n: 6 * planes,
        planes,
    };
    let (k_i, k_x) = bearing_gains(case);
    let a = model.a(case, None);
    let eig = a.clone().complex_eigenvalues();
    let mut max_re = f64::NEG_INFINITY;
    let (mut min_zeta, mut zeta_hz) = (f64::INFINITY, f64::NAN);
    for l in eig.iter() {
        max_re = max_re.max(l.re);
        let mag = l.norm();
        if mag > 0.0 {
            let zeta = -l.re / mag;
            if zeta < min_zeta {
                min_zeta = zeta;
                zeta_hz = l.im.abs() / (2.0 * std::f64::consts::PI);
            }
        }
    }
    let mut peak = 0.0f64;
    for j in 0..2 * planes {
        let aj = model.a(case, Some(j)).map(|v| Complex::new(v, 0.0));
        let bj = model.b(case, j).map(|v| Complex::new(v, 0.0));
        let cj = model.c(case, j);
        for k in 0..N_FREQ {
            let f = F_LO_HZ * (F_HI_HZ / F_LO_HZ).powf(k as f64 / (N_FREQ - 1) as f64);
            let w = 2.0 * std::f64::consts::PI * f;
            let mut m = -aj.clone();
            for d in 0..model.n {
                m[(d, d)] += Complex::new(0.0, w);
            }
            let Some(x) = m.lu().solve(&bj) else { continue };
            let g: Complex<f64> = cj.iter().zip(x.iter()).map(|(c, x)| x * *c).sum();
            // the loop closes with u = c_j, so 1 + L = 1 - G
            let s = 1.0 / (Complex::new(1.0, 0.0) - g);
            peak = peak.max(s.norm());
        }
    }
    let peak_db = 20.0 * peak.log10();
    LinearResult {
        k_i,
        k_x,
        max_re_eig_per_s: max_re,
        min_damping_ratio: min_zeta,
        least_damped_hz: zeta_hz,
        sensitivity_peak_db: peak_db,
        iso_zone: zones.zone(peak_db, max_re < 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{CaseParams, Scenario};

    /// The paper's bearing at the bias point: k_i and k_x from eq. (17), (23) with mu_r = 13,
    /// checked against central differences of the magnet force.
    #[test]
    fn gains_match_finite_differences_of_the_force() {
        let c = CaseParams::new(Scenario::Step).resolve().unwrap();
        let (k_i, k_x) = bearing_gains(&c);
        let em = &c.magnet;
        let fe = |i: f64, g: f64| {
            let b = MU0 * c.mu_r * em.turns * i / (2.0 * g * c.mu_r + em.l_r_m);
            em.force(b)
        };
        let axis =
            |ic: f64, s: f64| fe(c.ctrl.i0_a + ic, em.g0_m - s) - fe(c.ctrl.i0_a - ic, em.g0_m + s);
        let (h_i, h_s) = (1e-4, 1e-8);
        let k_i_fd = (axis(h_i, 0.0) - axis(-h_i, 0.0)) / (2.0 * h_i);
        let k_x_fd = (axis(0.0, h_s) - axis(0.0, -h_s)) / (2.0 * h_s);
        println!("k_i {k_i:.4} N/A (FD {k_i_fd:.4}), k_x {k_x:.1} N/m (FD {k_x_fd:.1})");
        assert!(((k_i - k_i_fd) / k_i).abs() < 1e-6);
        assert!(((k_x - k_x_fd) / k_x).abs() < 1e-5);
    }

    /// The paper's gains are stable; P below the negative stiffness k_x/k_i is not.
    #[test]
    fn paper_gains_stable_and_low_p_unstable() {
        let c = CaseParams::new(Scenario::Step).resolve().unwrap();
        let r = analyse(&c, &IsoZones::default());
        println!("paper gains: {r:?}");
        assert!(r.max_re_eig_per_s < 0.0);
        assert!(r.sensitivity_peak_db > 0.0 && r.sensitivity_peak_db < 30.0);
        let (k_i, k_x) = bearing_gains(&c);
        let mut p = CaseParams::new(Scenario::Step);
        p.p_a_per_m = 0.5 * k_x / k_i;
        let low = analyse(&p.resolve().unwrap(), &IsoZones::default());
        println!(
            "P = {:.0} A/m (half of k_x/k_i): max Re {:.2} 1/s, zone {}",
            p.p_a_per_m, low.max_re_eig_per_s, low.iso_zone
        );
        assert!(low.max_re_eig_per_s > 0.0 && low.iso_zone == "D");
    }

    /// Spinning: 12 states with gyroscopic coupling; at Omega -> 0 it agrees with the x plane.
    #[test]
    fn spinning_model_reduces_to_the_plane_model() {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.rpm = Some(1e-6);
        let slow = analyse(&p.resolve().unwrap(), &IsoZones::default());
        let still = analyse(
            &CaseParams::new(Scenario::Step).resolve().unwrap(),
            &IsoZones::default(),
        );
        println!("1e-6 rpm (12 states): {slow:?}\nstandstill (6 states): {still:?}");
        assert!(
            (slow.max_re_eig_per_s - still.max_re_eig_per_s).abs()
                < 1e-6 * still.max_re_eig_per_s.abs()
        );
        assert!((slow.sensitivity_peak_db - still.sensitivity_peak_db).abs() < 1e-6);
    }
}

//! Rigid rotor on two radial bearings with gyroscopics and unbalance (paper Sec. 4, eq. 12-13,
//! Table 4, MODEL.md §2).
//!
//! ```text
//! M q'' + Omega G q' = f_unb + f_dist + B_T f_AMB                    (eq. 12)
//! q = [eta, x, psi, y],  M = diag(I_t, m, I_t, m),  G[0][2] = +I_p, G[2][0] = -I_p
//! B_T = [[a, b, 0, 0], [1, 1, 0, 0], [0, 0, a, b], [0, 0, 1, 1]],
//! f_AMB = [f_Ax, f_Bx, f_Ay, f_By]                                   (eq. 13)
//! s = B_T^T q:  x_A = x + a eta, x_B = x + b eta, y_A = y + a psi, y_B = y + b psi
//! f_unb = g(t) scale Omega^2 [U_c cos th, m_eps cos th, U_c sin th, m_eps sin th],
//! g(t) = min(1, t / 0.02 s)
//! ```
//!
//! Every rotor is derived from `(beta, h, G)`: `m, I_p, I_t` by [`FlywheelDesign`],
//! `a = -h (0.220/0.600)`, `b = -a`, static unbalance `m_eps = m G 1e-3 / Omega_max`
//! (ISO 1940 grade `G` in mm/s) and couple unbalance `U_c = (m_eps/2)(b - a) > 0` (MODEL.md §2
//! fixes the sign of eq. 12 so that the larger orbit is at bearing B, as the paper states).

use crate::physics::flywheel::FlywheelDesign;

/// Length of the unbalance ramp (s): the paper ramps the unbalance in over 0.02 s (Sec. 5.2).
pub const UNBALANCE_RAMP_S: f64 = 0.02;
/// Bearing position as a fraction of the height: the paper's 220 mm at h = 600 mm.
pub(crate) const BEARING_FRACTION_OF_HEIGHT: f64 = 0.220 / 0.600;
/// Default balance quality grade (mm/s): ISO 1940 G 6.3, the grade suggested for flywheels.
pub(crate) const DEFAULT_BALANCE_GRADE_MM_S: f64 = 6.3;

/// Mechanical parameters of one rigid rotor (Table 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotor {
    /// Mass `m` (kg).
    pub m_kg: f64,
    /// Transversal moment of inertia `I_t` (kg m^2).
    pub it_kgm2: f64,
    /// Polar moment of inertia `I_p` (kg m^2).
    pub ip_kgm2: f64,
    /// Axial coordinate of bearing A, `a` (m); negative.
    pub a_m: f64,
    /// Axial coordinate of bearing B, `b = -a` (m).
    pub b_m: f64,
    /// Static unbalance `m_eps` (kg m).
    pub m_eps_kgm: f64,
    /// Couple unbalance `U_c` (kg m^2), > 0.
    pub u_c_kgm2: f64,
}

impl Rotor {
    /// Derives the rotor of a sized flywheel with balance grade `grade_mm_s` (MODEL.md §2).
    pub(crate) fn from_design(d: &FlywheelDesign, grade_mm_s: f64) -> Self {
        let a = -d.h_m * BEARING_FRACTION_OF_HEIGHT;
        let b = -a;
        let m_eps = d.m_kg * grade_mm_s * 1e-3 / d.omega_max;
        Rotor {
            m_kg: d.m_kg,
            it_kgm2: d.it_kgm2,
            ip_kgm2: d.ip_kgm2,
            a_m: a,
            b_m: b,
            m_eps_kgm: m_eps,
            u_c_kgm2: 0.5 * m_eps * (b - a),
        }
    }

    /// The diagonal of the mass matrix `M` for coordinate `k` of `q = [eta, x, psi, y]`: `I_t`
    /// for a tilt (even `k`), `m` for a translation (odd `k`).
    #[inline]
    pub(crate) fn coordinate_mass(&self, k: usize) -> f64 {
        if k.is_multiple_of(2) {
            self.it_kgm2
        } else {
            self.m_kg
        }
    }

    /// Sensor displacements `s = B_T^T q` = `[x_A, x_B, y_A, y_B]` (m).
    #[inline]
    pub(crate) fn sensors(&self, q: &[f64; 4]) -> [f64; 4] {
        [
            q[1] + self.a_m * q[0],
            q[1] + self.b_m * q[0],
            q[3] + self.a_m * q[2],
            q[3] + self.b_m * q[2],
        ]
    }

    /// Generalised bearing forces `B_T f_AMB` with `f_amb = [f_Ax, f_Bx, f_Ay, f_By]` (N, N m).
    #[inline]
    pub(crate) fn generalised_forces(&self, f_amb: &[f64; 4]) -> [f64; 4] {
        [
            self.a_m * f_amb[0] + self.b_m * f_amb[1],
            f_amb[0] + f_amb[1],
            self.a_m * f_amb[2] + self.b_m * f_amb[3],
            f_amb[2] + f_amb[3],
        ]
    }

    /// Accelerations `q'' = M^-1 (f - Omega G q')`.
    #[inline]
    pub(crate) fn accelerations(&self, f: &[f64; 4], qd: &[f64; 4], omega: f64) -> [f64; 4] {
        [
            (f[0] - omega * self.ip_kgm2 * qd[2]) / self.it_kgm2,
            f[1] / self.m_kg,
            (f[2] + omega * self.ip_kgm2 * qd[0]) / self.it_kgm2,
            f[3] / self.m_kg,
        ]
    }

    /// Unbalance forces at time `t` (s) and rotation angle with `(cos th, sin th)`, eq. (12).
    #[inline]
    pub fn unbalance(&self, t: f64, omega: f64, scale: f64, cos_th: f64, sin_th: f64) -> [f64; 4] {
        let g = (t / UNBALANCE_RAMP_S).min(1.0) * scale * omega * omega;
        [
            g * self.u_c_kgm2 * cos_th,
            g * self.m_eps_kgm * cos_th,
            g * self.u_c_kgm2 * sin_th,
            g * self.m_eps_kgm * sin_th,
        ]
    }
}

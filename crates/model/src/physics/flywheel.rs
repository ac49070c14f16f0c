//! Flywheel sizing: a hollow FeCrCo 48/5 cylinder under centrifugal load (paper Sec. 3.1,
//! MODEL.md §1).
//!
//! Plane stress in a hollow disk of outer radius `r_o` and radius ratio `beta = r_i/r_o`,
//! spinning at `Omega` (eq. 1-2):
//!
//! ```text
//! sigma_r = rho Omega^2 F_r(r, beta),  sigma_h = rho Omega^2 F_h(r, beta)
//! F_r = (3+nu)/8 r_o^2 (1 + beta^2 (1 - (r_o/r)^2) - (r/r_o)^2)
//! F_h = (3+nu)/8 r_o^2 (1 + beta^2 (1 + (r_o/r)^2) - (1+3nu)/(3+nu) (r/r_o)^2)
//! Fbar = sqrt(F_r^2 - F_r F_h + F_h^2)                                  (eq. 4, von Mises)
//! Omega_burst = sqrt(S_UT / (rho Fbar(r_i)))                             (eq. 5)
//! Omega_max = Omega_burst / SF,  Omega_min = Omega_max sqrt(1 - DoD)
//! I_p = 1/2 pi h rho r_o^4 (1 - beta^4)                                 (eq. 7)
//! h(beta) = 4 E_max Fbar(r_i) / (pi r_o^4 (1 - beta^4) sigma_lim),  sigma_lim = S_UT/SF^2  (eq. 8)
//! I_t = m (r_o^2 (1 + beta^2)/4 + h^2/12)             (eq. 9 as corrected by MODEL.md §1)
//! m = pi h rho r_o^2 (1 - beta^2),  K = r_o^2 (1 + beta^2) / (4 Fbar(r_i))     (eq. 11)
//! E_max / m = K sigma_lim / rho                                          (eq. 10)
//! ```
//!
//! At `r = r_i` the radial stress vanishes exactly, so `Fbar(r_i) = F_h(r_i)
//! = r_o^2 ((3+nu) + (1-nu) beta^2) / 4`, which is what [`fbar_inner`] evaluates.

use std::f64::consts::PI;

/// Poisson ratio of FeCrCo 48/5 (Table 1).
pub(crate) const NU: f64 = 0.3;
/// Ultimate tensile strength (Pa), Table 1.
pub(crate) const S_UT_PA: f64 = 1150e6;
/// Mass density (kg/m^3), Table 1.
pub const RHO_KG_M3: f64 = 7600.0;
/// Safety factor on speed, `SF = Omega_burst / Omega_max` (Sec. 3.1).
pub(crate) const SAFETY_FACTOR: f64 = 1.4;
/// Outer radius (m), a design specification (Sec. 3.1).
pub const R_O_M: f64 = 0.150;
/// Storage capability (Wh), a design specification (Sec. 3.1).
pub const E_MAX_WH: f64 = 600.0;
/// Depth of discharge that sets the minimum speed (Sec. 3.1).
pub(crate) const DEPTH_OF_DISCHARGE: f64 = 0.89;
/// The paper's radius ratio (Table 2): `r_i = 135 mm`.
pub const PAPER_BETA: f64 = 0.9;
/// The paper's rounded height (m), Table 2.
pub const PAPER_HEIGHT_M: f64 = 0.600;

/// `sigma_lim = S_UT / SF^2` (Pa): the largest equivalent stress in normal operation.
pub fn sigma_lim_pa() -> f64 {
    S_UT_PA / (SAFETY_FACTOR * SAFETY_FACTOR)
}

/// Radial stress function `F_r(r, beta)` (m^2), eq. (2).
pub(crate) fn f_r(r: f64, beta: f64) -> f64 {
    let ro = R_O_M;
    (3.0 + NU) / 8.0 * ro * ro * (1.0 + beta * beta * (1.0 - (ro / r).powi(2)) - (r / ro).powi(2))
}

/// Hoop stress function `F_h(r, beta)` (m^2), eq. (2).
pub(crate) fn f_h(r: f64, beta: f64) -> f64 {
    let ro = R_O_M;
    (3.0 + NU) / 8.0
        * ro
        * ro
        * (1.0 + beta * beta * (1.0 + (ro / r).powi(2))
            - (1.0 + 3.0 * NU) / (3.0 + NU) * (r / ro).powi(2))
}

/// Von Mises stress function `Fbar(r, beta)` (m^2), eq. (4).
pub(crate) fn fbar(r: f64, beta: f64) -> f64 {
    let (fr, fh) = (f_r(r, beta), f_h(r, beta));
    (fr * fr - fr * fh + fh * fh).sqrt()
}

/// `Fbar(r_i, beta)` (m^2) with `F_r(r_i) = 0` taken exactly.
pub(crate) fn fbar_inner(beta: f64) -> f64 {
    R_O_M * R_O_M * ((3.0 + NU) + (1.0 - NU) * beta * beta) / 4.0
}

/// Plane-stress radial, hoop and von Mises stresses (Pa) at radius `r` (m) of a rotor of
/// radius ratio `beta` spinning at `omega` (rad/s): `rho Omega^2 (F_r, F_h, Fbar)`, eq. (1)-(4)
/// (paper Fig. 4).
pub fn stresses_pa(r: f64, beta: f64, omega: f64) -> (f64, f64, f64) {
    let k = RHO_KG_M3 * omega * omega;
    (k * f_r(r, beta), k * f_h(r, beta), k * fbar(r, beta))
}

/// Burst speed (rad/s), eq. (5).
pub fn omega_burst(beta: f64) -> f64 {
    (S_UT_PA / (RHO_KG_M3 * fbar_inner(beta))).sqrt()
}

/// Maximum operating speed (rad/s): burst speed over the safety factor, never rounded.
pub fn omega_max(beta: f64) -> f64 {
    omega_burst(beta) / SAFETY_FACTOR
}

/// Height (m) that stores `E_MAX_WH` at the maximum speed, eq. (8).
pub(crate) fn height_for_energy(beta: f64) -> f64 {
    let e_j = E_MAX_WH * 3600.0;
    4.0 * e_j * fbar_inner(beta) / (PI * R_O_M.powi(4) * (1.0 - pow4(beta)) * sigma_lim_pa())
}

/// Converts rad/s to rpm.
pub fn rad_s_to_rpm(omega: f64) -> f64 {
    omega * 60.0 / (2.0 * PI)
}

/// Converts rpm to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}

/// Everything Sec. 3.1 derives for one geometry `(beta, h)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlywheelDesign {
    /// Radius ratio `r_i/r_o` (-), in (0, 1).
    pub beta: f64,
    /// Inner radius (m).
    pub r_i_m: f64,
    /// Height (m).
    pub h_m: f64,
    /// Mass (kg), eq. (11).
    pub m_kg: f64,
    /// Polar moment of inertia (kg m^2), eq. (7).
    pub ip_kgm2: f64,
    /// Transversal moment of inertia about the barycentric axis (kg m^2), MODEL.md §1.
    pub it_kgm2: f64,
    /// Shape factor `K` (-), eq. (11).
    pub k_shape: f64,
    /// Burst speed (rad/s), eq. (5).
    pub omega_burst: f64,
    /// Maximum speed (rad/s).
    pub omega_max: f64,
    /// Minimum speed (rad/s) for the depth of discharge.
    pub omega_min: f64,
    /// Kinetic energy at the maximum speed (Wh), eq. (6).
    pub energy_wh: f64,
    /// Energy density `K sigma_lim / rho` (Wh/kg), eq. (10).
    pub energy_density_wh_per_kg: f64,
}

/// `x^4` as `(x^2)^2`: two roundings whether or not the compiler sees `x` as a constant.
/// `powi` has no fixed rounding: constant-folded (a call inlined with `beta = 0.9`) it rounded
/// once, 0.9^4 = 0.6561, at run time twice, 0.6561000000000001, so `ip_kgm2` of the paper
/// rotor changed in its last digit with the inlining of [`FlywheelDesign::new`].
fn pow4(x: f64) -> f64 {
    let x2 = x * x;
    x2 * x2
}

impl FlywheelDesign {
    /// Sizes the flywheel for `beta` with height `h_m`, or the eq. (8) height when `None`.
    pub fn new(beta: f64, h_m: Option<f64>) -> Self {
        let h = h_m.unwrap_or_else(|| height_for_energy(beta));
        let ro2 = R_O_M * R_O_M;
        let m = PI * h * RHO_KG_M3 * ro2 * (1.0 - beta * beta);
        let ip = 0.5 * PI * h * RHO_KG_M3 * ro2 * ro2 * (1.0 - pow4(beta));
        let it = m * (ro2 * (1.0 + beta * beta) / 4.0 + h * h / 12.0);
        let k = ro2 * (1.0 + beta * beta) / (4.0 * fbar_inner(beta));
        let w_max = omega_max(beta);
        FlywheelDesign {
            beta,
            r_i_m: beta * R_O_M,
            h_m: h,
            m_kg: m,
            ip_kgm2: ip,
            it_kgm2: it,
            k_shape: k,
            omega_burst: omega_burst(beta),
            omega_max: w_max,
            omega_min: w_max * (1.0 - DEPTH_OF_DISCHARGE).sqrt(),
            energy_wh: 0.5 * ip * w_max * w_max / 3600.0,
            energy_density_wh_per_kg: k * sigma_lim_pa() / RHO_KG_M3 / 3600.0,
        }
    }

    /// `I_p / I_t` (-): below 1 keeps the conical critical speed low (Sec. 3.1).
    pub fn ip_over_it(&self) -> f64 {
        self.ip_kgm2 / self.it_kgm2
    }
}

//! The rotor's own cross-section (shell) modes: circumferential wave number `n >= 2`,
//! free-free, against the spin speed (paper Sec. 3.2, Fig. 5; MODEL.md §10). The paper used a
//! 3-D FE model; this is MODEL.md's closed form (ring and Rayleigh modes of a thin cylinder
//! with a thick-wall factor), within about 1% of an independent 3-D FE for `beta >= 0.7`.
//!
//! Geometry from the case's `(beta, h)` (§1-2), `nu = 0.3`, `rho = 7600 kg/m^3`:
//!
//! ```text
//! R = r_o (1 + beta)/2   (mean radius),   t = r_o (1 - beta)   (wall),   lam = R/h
//! a = t^2 / (12 R^2)
//! chi = ((1 + a (n^2-1)^2/(n^2+1)) (1 + 3.43 a n^2))^(-1/2)        (thick-wall factor)
//! ```
//!
//! At rest (rad/s):
//!
//! ```text
//! mode A, ring-like ("pure radial", uniform along the axis):
//!   wA0 = chi (t/R^2) sqrt(E / (12 rho (1-nu^2))) n (n^2-1) / sqrt(n^2+1),   m_A = n^2 + 1
//! mode B ("radial shearing", linear along the axis):
//!   wB0 = wA0 sqrt((1 + 24 (1-nu) lam^2/n^2) / (1 + 12 lam^2 / (n^2 (n^2+1)))),
//!   m_B = n^2 + 1 + 12 lam^2/n^2
//! ```
//!
//! Spinning at `Omega`, with the mode's Coriolis factor `c = n (1 - 2/m)` (Coriolis, spin
//! softening and hoop prestress together):
//!
//! ```text
//! stationary (inertial) frame:  w_FW,BW = sqrt(w0^2 + c^2 Omega^2) +- c Omega
//!                               (w_FW w_BW = w0^2: no standing-wave critical speed)
//! rotating frame:               w_fw,bw = sqrt(w0^2 + c^2 Omega^2) -+ (n - c) Omega
//!                               (Bryan's effect: (w_bw - w_fw)/(2 n Omega) = 2/m)
//! w_FW = w_fw + n Omega,  w_BW = w_bw - n Omega                 (the frames differ by n Omega)
//! ```
//!
//! Per case ([`ShellSummary`]), n = 2 mode A at the rotor's maximum speed `Omega_max`:
//! `shell_f0_hz` (at rest), `shell_bw_hz` (stationary backward), `shell_fw_rot_hz`
//! (rotating-frame forward) and `shell_margin = shell_f0_hz / (Omega_max / 2 pi)`.
//!
//! Young's modulus `E` is not given by the paper: every function takes it explicitly (`e_pa`),
//! [`DEFAULT_YOUNGS_MODULUS_PA`] = 200 GPa is an assumption, and every frequency scales with
//! `sqrt(E)`. For the paper's rotor (beta = 0.9, h = 0.6 m, E = 200 GPa, chi = 0.9929) mode A
//! is 486.2 Hz at rest = 1.62x the top speed (17,990 rpm).

use super::flywheel::{FlywheelDesign, NU, R_O_M, RHO_KG_M3, omega_max};
use std::f64::consts::PI;

/// Young's modulus (Pa) assumed when none is given: the paper gives none for FeCrCo 48/5.
pub const DEFAULT_YOUNGS_MODULUS_PA: f64 = 200e9;

/// The circumferential wave numbers reported: the two lowest shell families.
pub(crate) const SHELL_NS: [u32; 2] = [2, 3];

/// The per-case columns of [`ShellSummary`], in order (cases.csv and `design`).
pub const SHELL_NAMES: [&str; 4] = [
    "shell_f0_hz",
    "shell_bw_hz",
    "shell_fw_rot_hz",
    "shell_margin",
];

/// The two axial shapes of MODEL.md §10.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellKind {
    /// Mode A: ring-like, uniform along the axis (the paper's "pure radial").
    A,
    /// Mode B: linear along the axis (the paper's "radial shearing").
    B,
}

impl ShellKind {
    /// The paper's name of the mode shape (Fig. 6).
    pub fn paper_name(self) -> &'static str {
        match self {
            ShellKind::A => "pure radial",
            ShellKind::B => "radial shearing",
        }
    }
}

/// The frame in which a frequency is observed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frame {
    /// Inertial (a stationary sensor or bearing sees these): `w_FW,BW`.
    Stationary,
    /// Co-rotating with the rotor (a strain gauge on the rotor sees these): `w_fw,bw`.
    Rotating,
}

impl Frame {
    /// `stationary` or `rotating`.
    pub fn name(self) -> &'static str {
        match self {
            Frame::Stationary => "stationary",
            Frame::Rotating => "rotating",
        }
    }

    /// Parses `stationary` or `rotating` (the `--frame` values of a Campbell command).
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "stationary" => Some(Frame::Stationary),
            "rotating" => Some(Frame::Rotating),
            _ => None,
        }
    }
}

/// The shell geometry of a hollow rotor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellGeometry {
    /// Mean radius `R = r_o (1 + beta)/2` (m).
    pub r_mean_m: f64,
    /// Wall thickness `t = r_o (1 - beta)` (m).
    pub t_m: f64,
    /// Height `h` (m).
    pub h_m: f64,
}

impl ShellGeometry {
    /// The geometry of radius ratio `beta` and height `h_m` (outer radius [`R_O_M`]).
    pub fn new(beta: f64, h_m: f64) -> Self {
        ShellGeometry {
            r_mean_m: R_O_M * (1.0 + beta) / 2.0,
            t_m: R_O_M * (1.0 - beta),
            h_m,
        }
    }

    /// The geometry of a sized flywheel.
    pub fn of(d: &FlywheelDesign) -> Self {
        Self::new(d.beta, d.h_m)
    }

    /// Slenderness `lam = R/h` (-).
    pub fn lam(&self) -> f64 {
        self.r_mean_m / self.h_m
    }

    /// `a = t^2 / (12 R^2)` (-), the thick-wall parameter.
    pub fn a(&self) -> f64 {
        self.t_m * self.t_m / (12.0 * self.r_mean_m * self.r_mean_m)
    }
}

/// Thick-wall factor `chi(n, a)` (-): shear and rotary inertia.
pub(crate) fn thick_wall_factor(n: u32, a: f64) -> f64 {
    let n2 = f64::from(n * n);
    ((1.0 + a * (n2 - 1.0).powi(2) / (n2 + 1.0)) * (1.0 + 3.43 * a * n2)).powf(-0.5)
}

/// Mode A at rest, `wA0` (rad/s).
pub fn mode_a_rest(g: &ShellGeometry, n: u32, e_pa: f64) -> f64 {
    debug_assert!(n >= 2, "shell modes have n >= 2");
    let nf = f64::from(n);
    let n2 = nf * nf;
    let wave = (e_pa / (12.0 * RHO_KG_M3 * (1.0 - NU * NU))).sqrt();
    thick_wall_factor(n, g.a()) * (g.t_m / (g.r_mean_m * g.r_mean_m)) * wave * nf * (n2 - 1.0)
        / (n2 + 1.0).sqrt()
}

/// Mode B at rest, `wB0` (rad/s).
pub fn mode_b_rest(g: &ShellGeometry, n: u32, e_pa: f64) -> f64 {
    let n2 = f64::from(n * n);
    let lam2 = g.lam() * g.lam();
    mode_a_rest(g, n, e_pa)
        * ((1.0 + 24.0 * (1.0 - NU) * lam2 / n2) / (1.0 + 12.0 * lam2 / (n2 * (n2 + 1.0)))).sqrt()
}

/// Modal mass factor `m` (-): `n^2 + 1` for mode A, `n^2 + 1 + 12 lam^2/n^2` for mode B.
pub fn mass_factor(kind: ShellKind, n: u32, lam: f64) -> f64 {
    let n2 = f64::from(n * n);
    match kind {
        ShellKind::A => n2 + 1.0,
        ShellKind::B => n2 + 1.0 + 12.0 * lam * lam / n2,
    }
}

/// One shell mode of a rotor: its rest frequency and Coriolis factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellMode {
    /// Circumferential wave number (-), >= 2.
    pub n: u32,
    /// Axial shape.
    pub kind: ShellKind,
    /// Natural frequency at rest `w0` (rad/s).
    pub w0_rad_s: f64,
    /// Coriolis factor `c = n (1 - 2/m)` (-).
    pub c: f64,
}

/// A mode's two branches at one speed (rad/s): `fw` is forward, `bw` backward, in the frame
/// asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branches {
    /// Forward branch (rad/s).
    pub fw_rad_s: f64,
    /// Backward branch (rad/s).
    pub bw_rad_s: f64,
}

impl ShellMode {
    /// Mode `kind` of wave number `n` of geometry `g` with Young's modulus `e_pa` (Pa).
    pub fn new(g: &ShellGeometry, n: u32, kind: ShellKind, e_pa: f64) -> Self {
        let w0 = match kind {
            ShellKind::A => mode_a_rest(g, n, e_pa),
            ShellKind::B => mode_b_rest(g, n, e_pa),
        };
        let m = mass_factor(kind, n, g.lam());
        ShellMode {
            n,
            kind,
            w0_rad_s: w0,
            c: f64::from(n) * (1.0 - 2.0 / m),
        }
    }

    /// The forward and backward branches at spin speed `omega` (rad/s) in `frame`.
    pub fn at_speed(&self, omega: f64, frame: Frame) -> Branches {
        let s = (self.w0_rad_s * self.w0_rad_s + self.c * self.c * omega * omega).sqrt();
        let split = match frame {
            Frame::Stationary => self.c * omega,
            Frame::Rotating => -(f64::from(self.n) - self.c) * omega,
        };
        Branches {
            fw_rad_s: s + split,
            bw_rad_s: s - split,
        }
    }
}

/// The n = 2, 3 modes A and B of a sized rotor, in the order (2 A, 2 B, 3 A, 3 B).
pub fn shell_modes(d: &FlywheelDesign, e_pa: f64) -> Vec<ShellMode> {
    let g = ShellGeometry::of(d);
    SHELL_NS
        .iter()
        .flat_map(|&n| [ShellKind::A, ShellKind::B].map(|k| ShellMode::new(&g, n, k, e_pa)))
        .collect()
}

/// One mode's two branches over a list of speeds: the shell lines of a Campbell diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellCurve {
    /// The mode.
    pub mode: ShellMode,
    /// The frame the frequencies are in.
    pub frame: Frame,
    /// Forward branch (Hz), one per speed.
    pub fw_hz: Vec<f64>,
    /// Backward branch (Hz), one per speed.
    pub bw_hz: Vec<f64>,
}

impl ShellCurve {
    /// A legend label, e.g. `n=2 pure radial (A)`.
    pub fn label(&self) -> String {
        let k = match self.mode.kind {
            ShellKind::A => "A",
            ShellKind::B => "B",
        };
        format!("n={} {} ({k})", self.mode.n, self.mode.kind.paper_name())
    }
}

/// The n = 2, 3 shell mode curves (modes A and B) of rotor `d` at the spin speeds
/// `speeds_rad_s` (rad/s), in `frame`, for the Campbell diagram (paper Fig. 5).
pub fn campbell_curves(
    d: &FlywheelDesign,
    e_pa: f64,
    speeds_rad_s: &[f64],
    frame: Frame,
) -> Vec<ShellCurve> {
    shell_modes(d, e_pa)
        .into_iter()
        .map(|mode| {
            let (fw, bw): (Vec<f64>, Vec<f64>) = speeds_rad_s
                .iter()
                .map(|&w| {
                    let b = mode.at_speed(w, frame);
                    (b.fw_rad_s / (2.0 * PI), b.bw_rad_s / (2.0 * PI))
                })
                .unzip();
            ShellCurve {
                mode,
                frame,
                fw_hz: fw,
                bw_hz: bw,
            }
        })
        .collect()
}

/// The per-case shell numbers: n = 2 mode A at the rotor's maximum speed (MODEL.md §10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShellSummary {
    /// At rest (Hz).
    pub f0_hz: f64,
    /// Stationary-frame backward branch at `Omega_max` (Hz).
    pub bw_hz: f64,
    /// Rotating-frame forward branch at `Omega_max` (Hz).
    pub fw_rot_hz: f64,
    /// `f0_hz / (Omega_max / 2 pi)` (-): below 1 the mode at rest lies inside the speed range.
    pub margin: f64,
}

impl ShellSummary {
    /// The summary of rotor `d` with Young's modulus `e_pa` (Pa).
    pub fn new(d: &FlywheelDesign, e_pa: f64) -> Self {
        let mode = ShellMode::new(&ShellGeometry::of(d), 2, ShellKind::A, e_pa);
        let w = d.omega_max;
        let hz = |x: f64| x / (2.0 * PI);
        ShellSummary {
            f0_hz: hz(mode.w0_rad_s),
            bw_hz: hz(mode.at_speed(w, Frame::Stationary).bw_rad_s),
            fw_rot_hz: hz(mode.at_speed(w, Frame::Rotating).fw_rad_s),
            margin: mode.w0_rad_s / w,
        }
    }

    /// The values in the order of [`SHELL_NAMES`].
    pub fn values(&self) -> [f64; 4] {
        [self.f0_hz, self.bw_hz, self.fw_rot_hz, self.margin]
    }
}

/// Whether rotor `d` has `shell_margin < 1` with Young's modulus `e_pa`: its n = 2 mode A at
/// rest lies below the top speed (a cell to mark in a beta map).
pub fn margin_below_one(d: &FlywheelDesign, e_pa: f64) -> bool {
    ShellSummary::new(d, e_pa).margin < 1.0
}

/// `shell_margin` of radius ratio `beta` (-). Mode A and the top speed do not depend on the
/// height, so neither does the margin.
pub fn margin_of_beta(beta: f64, e_pa: f64) -> f64 {
    // Any height: mode A is uniform along the axis.
    let g = ShellGeometry::new(beta, 1.0);
    mode_a_rest(&g, 2, e_pa) / omega_max(beta)
}

/// The radius ratio at which the n = 2 mode A at rest equals the top speed (`shell_margin =
/// 1`), by bisection on (0.5, 0.999); `None` when the margin does not cross 1 there.
pub fn beta_at_unit_margin(e_pa: f64) -> Option<f64> {
    let f = |b: f64| margin_of_beta(b, e_pa) - 1.0;
    let (mut lo, mut hi) = (0.5, 0.999);
    if f(lo) <= 0.0 || f(hi) >= 0.0 {
        return None;
    }
    // The margin falls monotonically with beta (the wall thins); 60 halvings reach f64.
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::flywheel::{PAPER_BETA, PAPER_HEIGHT_M};

    #[test]
    fn paper_rotor_thick_wall_factor() {
        // MODEL.md §10: chi = 0.9929 for the paper's rotor, n = 2.
        let g = ShellGeometry::new(PAPER_BETA, PAPER_HEIGHT_M);
        let chi = thick_wall_factor(2, g.a());
        println!("chi(n=2, beta=0.9): measured {chi:.5}, expected 0.9929");
        assert!((chi - 0.9929).abs() < 5e-5, "chi = {chi}");
    }

    #[test]
    fn frame_parse_roundtrip() {
        for f in [Frame::Stationary, Frame::Rotating] {
            assert_eq!(Frame::parse(f.name()), Some(f));
        }
        assert_eq!(Frame::parse("inertial"), None);
    }
}

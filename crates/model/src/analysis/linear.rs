//! Linearised closed loop of one case: stability, damping and the ISO 14839-3 sensitivity
//! (issues 5 and 10; MODEL.md §2-5 linearised).
//!
//! **Bearing gains.** An axis of differential driving gives `f = k_i i_c + k_x s` about the bias
//! point (s = 0, i = i0), with `k_x > 0` the negative stiffness of the bearing. Each magnet pulls
//! `f_e = A_p B^2 / mu0` (eq. 23) with `B` on the load line of eq. (17).
//!
//! - Linear material (`linearised_at = mu_r`): `B = mu0 mu_r H` gives the closed form
//!
//!   ```text
//!   k_i = 4 f_e0 / i0 = 4 A_p mu0 mu_r^2 N^2 i0 / D^2,   k_x = 8 mu_r f_e0 / D,   D = 2 g0 mu_r + l_r
//!   ```
//!
//! - Jiles–Atherton material (`linearised_at = ja_bias`): the small-signal model of the
//!   hysteretic bearing about its bias state. The operating point is the committed material
//!   state `P0` of a magnet after the bias current `i0` has been applied from the virgin state at
//!   the nominal gap `g0` (one load-line solve of MODEL.md §4 from (0, 0)): that is where every
//!   magnet of the step scenario stands when the step comes, and the state the ring inherits
//!   before unbalance builds up. From `P0`, without committing, each magnet is solved in its own
//!   direction for a small perturbation: the + magnet of an axis at `i0 + di` (or gap `g0 - ds`),
//!   the - magnet at `i0 - di` (or `g0 + ds`), so one climbs on from `P0` and the other reverses
//!   onto its recoil line, as they do in the simulation. Chord slopes of the axis force
//!   `f = f_e(+) - f_e(-)`:
//!
//!   ```text
//!   k_i = [F(P0; i0 + di, g0) - F(P0; i0 - di, g0)] / di            di = JA_DELTA_I_A = 0.01 A
//!   k_x = [F(P0; i0, g0 - ds) - F(P0; i0, g0 + ds)] / ds            ds = JA_DELTA_S_M = 1 um
//!   ```
//!
//!   (`F(P0; i, g)` the pull after the load-line solve from `P0`; the chord over `+-d` of the
//!   axis force is `(f(d) - f(-d)) / 2d = f(d) / d` since both magnets start at `P0`).
//!
//! **Closed loop.** With the PD law of MODEL.md §3 and the rotor of eq. (12)-(13), `x' = A x`
//! has 12 states `x = [q, q', z]`:
//!
//! ```text
//! q''  = M^-1 ( -Omega G q' + B_T [ (k_x - k_i (P + D/tau)) B_T^T q + k_i (D/tau) z ] )
//! z'   = (s - z) / tau,   s = B_T^T q
//! ```
//!
//! At standstill the x and y planes are decoupled and identical, so the analysis runs on the
//! x plane (6 states) alone; spinning, on all 12.
//!
//! The sensor and amplifier chain (MODEL.md §3b, [`super::linear_chain`]) and the controller
//! elements beyond PD (MODEL.md §3c, [`super::linear_controls`]: integral, modal gains,
//! cross-feedback, the notch) add their states when they are on; with all of them off `A` is
//! the 12-state matrix above, built as before.
//!
//! **Reported**: the largest real part of the eigenvalues of `A`, the damping ratio
//! `-Re/|lambda|` and frequency `|Im|/2pi` of the least-damped mode, and the sensitivity peak.
//! For loop j (broken at its controller output, the other loops closed), `A = A_j + b_j c_j`
//! with `b_j` the actuator column and `c_j` the controller row, so by the matrix determinant
//! lemma
//!
//! ```text
//! S_j(s) = 1 / (1 + L_j(s)) = 1 / (1 - c_j (sI - A_j)^-1 b_j) = det(sI - A_j) / det(sI - A)
//!        = prod_k (s - mu_jk) / prod_k (s - lambda_k)
//! ```
//!
//! with `lambda_k` the eigenvalues of `A` and `mu_jk` those of `A_j`. One eigenvalue
//! computation per matrix, then `|S_j(jw)|^2 = prod |jw - mu|^2 / |jw - lambda|^2` and
//! `d ln|S_j|^2 / dw` cost O(n) real operations per frequency. The peak is found, not sampled:
//! on the band 1 Hz - 10 kHz, a log grid of [`N_GRID`] frequencies plus, around every pole and
//! zero `r` with `|Im r|` in the band, the frequencies `|Im r| + t |Re r|` for `t` in
//! [`ROOT_OFFSETS`] (so a mode of any damping ratio is sampled across its half-power width);
//! every sign change + to - of the slope between neighbours is refined to the root of the slope
//! (Illinois regula falsi, to 1e-12 relative in w), and the band edges count. The peak is the
//! largest of these over the loops: `sensitivity_peak_db`, and `iso_zone` its zone
//! (ISO 14839-3:2006, Mechanical vibration — Vibration of rotating machinery equipped with
//! active magnetic bearings — Part 3: Evaluation of stability: zone limits 9.5, 12 and 14 dB,
//! as [`IsoZones`]; an unstable loop is zone D).
//!
//! **Speed range** ([`SpeedRange`]): the spinning analysis at evenly spaced speeds from the
//! rotor's minimum speed at 89 % depth of discharge (`Omega_max sqrt(1 - 0.89)`) to its maximum
//! speed, the worst sensitivity peak and the least damping ratio each refined between the
//! neighbours of the worst sample (by the search of [`super::linear_range`]; the golden
//! sections it replaced are kept as [`worst_over_speed_golden`]): `worst_sensitivity_peak_db`,
//! `worst_iso_zone` (D if any speed is unstable), `worst_min_damping_ratio`, `worst_at_rpm` (the
//! speed of the worst peak); a notch with an "auto" phase takes the phase of each speed
//! (`linear_controls::with_auto_phase_at`), as a speed-scheduled estimator would. Each speed is
//! solved by [`Model::solve_for_range`] (issue 28): the damping's search needs only the
//! eigenvalues of `A`; with a delay or the PD law the exact `|S_j|` is searched on the grid and
//! the half-power widths of the poles of `A` alone (the `A_j` are not solved); with the PD law
//! the y loops' sensitivity equals the x loops' and is not searched again. The worst values
//! agree with the full solve of every loop within 1e-9 dB (test).

pub use super::gains::{AT_JA_BIAS, AT_MU_R, Gains};
use super::linear_chain::{self, Delay};
use crate::case::Case;
use crate::physics::flywheel::rad_s_to_rpm;
use crate::physics::material::{
    JilesAtherton, MU0, Material, MaterialPoint, NoWork, SOLVE_TOL_F64, solve_ja,
};
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;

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

/// Log-spaced frequencies of the peak search's base grid.
pub(crate) const N_GRID: usize = 160;
/// Lowest frequency of the sensitivity band (Hz).
pub const F_LO_HZ: f64 = 1.0;
/// Highest frequency of the sensitivity band (Hz).
pub const F_HI_HZ: f64 = 10_000.0;
/// Offsets `t` (in units of `|Re r|`) of the frequencies placed about each pole and zero `r`.
pub(crate) const ROOT_OFFSETS: [f64; 11] =
    [-4.0, -2.0, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0, 4.0];
/// Current perturbation of the Jiles–Atherton small-signal chord (A).
pub(crate) const JA_DELTA_I_A: f64 = 0.01;
/// Gap perturbation of the Jiles–Atherton small-signal chord (m).
pub(crate) const JA_DELTA_S_M: f64 = 1e-6;
/// Names of the control loops, in the order of MODEL.md §3.
pub(crate) const LOOP_NAMES: [&str; 4] = ["x_A", "x_B", "y_A", "y_B"];

/// The speed range of [`analyse_with`]: `n` evenly spaced speeds from `lo_rpm` to `hi_rpm`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRange {
    /// Lowest speed (rpm); `None`: the rotor's minimum speed at 89 % depth of discharge.
    pub lo_rpm: Option<f64>,
    /// Highest speed (rpm); `None`: the rotor's maximum speed.
    pub hi_rpm: Option<f64>,
    /// Number of sampled speeds (>= 2); default 25.
    pub n: usize,
}

impl SpeedRange {
    /// Parses `auto` (the default range), `LO:HI` or `LO:HI:N` (rpm, 0 <= LO < HI <= 1e6, the
    /// limit of the `rpm` parameter; N >= 2 speeds, at most 10,000); the error says why, the
    /// caller names the flag or key.
    pub fn parse(s: &str) -> Result<SpeedRange, String> {
        if s == "auto" {
            return Ok(SpeedRange::default());
        }
        let parts: Vec<&str> = s.split(':').collect();
        if !(2..=3).contains(&parts.len()) {
            return Err("expected two or three fields separated by ':'".into());
        }
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| format!("{t:?} is not a number"))
        };
        let (lo, hi) = (num(parts[0])?, num(parts[1])?);
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err("need 0 <= LO < HI".into());
        }
        // the speeds of `--rpm` (its table limit): beyond, the worst case came from speeds no
        // rotor of the sizing reaches (1e300 gave an infinite peak "at 1e300 rpm")
        let rpm = crate::case::params::spec("rpm").expect("a table entry");
        if let Some(end) = [hi, lo].into_iter().find(|&x| !rpm.limit.contains(x)) {
            return Err(format!(
                "{} = {} rpm is outside the range of the rpm parameter, {} ({})",
                if end == hi { "HI" } else { "LO" },
                crate::case::params::short(end),
                rpm.limit.allowed(),
                rpm.limit.why
            ));
        }
        let n = match parts.get(2) {
            Some(t) => t
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (2..=10_000).contains(n))
                .ok_or_else(|| format!("N = {t:?} is not a whole number in 2..=10000"))?,
            None => SpeedRange::default().n,
        };
        Ok(SpeedRange {
            lo_rpm: Some(lo),
            hi_rpm: Some(hi),
            n,
        })
    }
}

impl Default for SpeedRange {
    fn default() -> Self {
        SpeedRange {
            lo_rpm: None,
            hi_rpm: None,
            n: 25,
        }
    }
}

/// The worst case over a speed range.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstOverSpeed {
    /// Largest sensitivity peak over the range (dB).
    pub sensitivity_peak_db: f64,
    /// Its ISO 14839-3 zone (D when any speed is unstable).
    pub iso_zone: &'static str,
    /// Smallest damping ratio over the range (-).
    pub min_damping_ratio: f64,
    /// Speed of the largest sensitivity peak (rpm).
    pub at_rpm: f64,
    /// Index of the sampled speed whose bracket was refined for that peak (0 = `lo_rpm`).
    pub at_sample: usize,
    /// The range evaluated (rpm).
    pub lo_rpm: f64,
    /// The range evaluated (rpm).
    pub hi_rpm: f64,
}

/// What the linear analysis reports.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearResult {
    /// Force/current gain per axis (N/A).
    pub k_i: f64,
    /// Negative stiffness per axis (N/m).
    pub k_x: f64,
    /// Operating point of the gains ([`AT_MU_R`] or [`AT_JA_BIAS`]).
    pub linearised_at: &'static str,
    /// Largest real part of the closed-loop eigenvalues (1/s); < 0 is stable.
    pub max_re_eig_per_s: f64,
    /// Smallest damping ratio -Re/|lambda| over the eigenvalues (-).
    pub min_damping_ratio: f64,
    /// Frequency |Im|/2pi of that least-damped mode (Hz).
    pub least_damped_hz: f64,
    /// Largest sensitivity |1/(1 + L_j)| over loops and the band (dB).
    pub sensitivity_peak_db: f64,
    /// Frequency of that peak (Hz).
    pub sensitivity_peak_hz: f64,
    /// ISO 14839-3 zone of the peak (A, B, C, D; D when unstable).
    pub iso_zone: &'static str,
    /// The worst case over a speed range, when asked for.
    pub worst: Option<WorstOverSpeed>,
}

/// Column names of [`LinearResult::values`], in order (new columns are appended at the end).
pub const LINEAR_NAMES: [&str; 12] = [
    "max_re_eig_per_s",
    "min_damping_ratio",
    "least_damped_hz",
    "sensitivity_peak_db",
    "iso_zone",
    "k_i_n_per_a",
    "k_x_n_per_m",
    "linearised_at",
    "worst_sensitivity_peak_db",
    "worst_iso_zone",
    "worst_min_damping_ratio",
    "worst_at_rpm",
];

/// The value a linear column holds when it was not computed: `-` for text, `NaN` for numbers.
pub fn missing_value(name: &str) -> &'static str {
    match name {
        "iso_zone" | "linearised_at" | "worst_iso_zone" => "-",
        _ => "NaN",
    }
}

impl LinearResult {
    /// Values in [`LINEAR_NAMES`] order.
    pub fn values(&self) -> Vec<String> {
        use crate::util::fmt_f64 as f;
        let mut v = vec![
            f(self.max_re_eig_per_s),
            f(self.min_damping_ratio),
            f(self.least_damped_hz),
            f(self.sensitivity_peak_db),
            self.iso_zone.to_string(),
            f(self.k_i),
            f(self.k_x),
            self.linearised_at.to_string(),
        ];
        match &self.worst {
            Some(w) => v.extend([
                f(w.sensitivity_peak_db),
                w.iso_zone.to_string(),
                f(w.min_damping_ratio),
                f(w.at_rpm),
            ]),
            None => v.extend(
                LINEAR_NAMES[8..]
                    .iter()
                    .map(|n| missing_value(n).to_string()),
            ),
        }
        v
    }
}

/// `(k_i, k_x)` of one axis at the bias point with linear material `mu_r` (closed form).
pub(crate) fn bearing_gains(case: &Case) -> (f64, f64) {
    let em = &case.magnet;
    let mu_r = case.mu_r;
    let i0 = case.ctrl.i0_a;
    let d = 2.0 * em.g0_m * mu_r + em.l_r_m;
    let c = em.a_p_m2 * MU0 * mu_r * mu_r * em.turns * em.turns;
    let f_e0 = c * i0 * i0 / (d * d);
    (4.0 * c * i0 / (d * d), 8.0 * mu_r * f_e0 / d)
}

/// The committed Jiles–Atherton state of a magnet after the bias current has been applied from
/// the virgin state at the nominal gap (the operating point of [`ja_gains`]).
pub(crate) fn ja_bias_state(case: &Case, ja: &JilesAtherton) -> MaterialPoint {
    let em = &case.magnet;
    let line = em.load_line(em.g0_m, case.ctrl.i0_a);
    solve_ja::<NoWork>(ja, MaterialPoint::default(), &line, SOLVE_TOL_F64).point
}

/// `(k_i, k_x)` of one axis of Jiles–Atherton material: chord slopes of the axis force about
/// the bias state (module doc), each magnet solved from that state in its own direction.
pub(crate) fn ja_gains(case: &Case, ja: &JilesAtherton) -> (f64, f64) {
    let em = &case.magnet;
    let (i0, g0) = (case.ctrl.i0_a, em.g0_m);
    let p0 = ja_bias_state(case, ja);
    let pull = |i: f64, g: f64| {
        let s = solve_ja::<NoWork>(ja, p0, &em.load_line(g, i), SOLVE_TOL_F64);
        em.force(s.point.b())
    };
    let (di, ds) = (JA_DELTA_I_A, JA_DELTA_S_M);
    let k_i = (pull(i0 + di, g0) - pull(i0 - di, g0)) / di;
    let k_x = (pull(i0, g0 - ds) - pull(i0, g0 + ds)) / ds;
    (k_i, k_x)
}

/// The small-signal gains of `case`'s bearing: closed form for linear material, chords about
/// the bias state for Jiles–Atherton material.
pub fn small_signal_gains(case: &Case) -> Gains {
    match &case.material {
        Material::Linear { .. } => {
            let (k_i, k_x) = bearing_gains(case);
            Gains {
                k_i,
                k_x,
                linearised_at: AT_MU_R,
            }
        }
        Material::JilesAtherton(ja) => {
            let (k_i, k_x) = ja_gains(case, ja);
            Gains {
                k_i,
                k_x,
                linearised_at: AT_JA_BIAS,
            }
        }
    }
}

/// The closed-loop model of one case at one speed: `A`, and `A_j` with loop j broken.
pub struct Model<'a> {
    case: &'a Case,
    gains: Gains,
    /// Spin speed (rad/s).
    omega: f64,
    /// Planes modelled: 1 (x only, standstill) or 2.
    planes: usize,
}

impl<'a> Model<'a> {
    /// The model of `case` with `gains` at speed `omega` (rad/s) on `planes` planes (1: the x
    /// plane alone, valid at standstill; 2: all 12 states).
    pub fn new(case: &'a Case, gains: Gains, omega: f64, planes: usize) -> Self {
        Model {
            case,
            gains,
            omega,
            planes,
        }
    }

    /// Number of states (with the chain's lags and the Pade delay states when the case has
    /// them, [`linear_chain`]).
    pub fn n(&self) -> usize {
        if linear_chain::extended(self.case) {
            return linear_chain::n_states(self.case, self.planes, self.omega, Delay::Pade);
        }
        6 * self.planes
    }

    /// Number of control loops.
    pub fn loops(&self) -> usize {
        2 * self.planes
    }

    /// Builds `A` with loop `open` broken (its controller output no longer drives its magnets).
    pub fn a(&self, open: Option<usize>) -> DMatrix<f64> {
        let case = self.case;
        if linear_chain::extended(case) {
            let m = linear_chain::build(
                case,
                &self.gains,
                self.omega,
                self.planes,
                open,
                Delay::Pade,
            );
            return m.map(|c| c.re);
        }
        let (k_i, k_x) = (self.gains.k_i, self.gains.k_x);
        let r = &case.rotor;
        let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
        let nq = 2 * self.planes; // generalised coordinates
        let n = self.n();
        let mut a = DMatrix::<f64>::zeros(n, n);
        // q indices: plane 0: eta = 0, x = 1; plane 1: psi = 2, y = 3. loops: plane 0: x_A = 0,
        // x_B = 1; plane 1: y_A = 2, y_B = 3 (the order of MODEL.md §3).
        let mass = |k: usize| r.coordinate_mass(k);
        // B_T^T: sensor l of plane pl = q[2pl+1] + pos_l * q[2pl]
        let pos = [r.a_m, r.b_m];
        for k in 0..nq {
            a[(k, nq + k)] = 1.0;
        }
        for pl in 0..self.planes {
            for (l, &pos_l) in pos.iter().enumerate() {
                let loop_j = 2 * pl + l;
                let closed = open != Some(loop_j);
                // force of loop j: k_x s_j + (closed) k_i (-(P + D/tau) s_j + (D/tau) z_j)
                let ks = k_x - if closed { k_i * (p + dg / tau) } else { 0.0 };
                let kz = if closed { k_i * dg / tau } else { 0.0 };
                // s_j = q[2pl+1] + pos[l] q[2pl]; the force enters eta/psi with pos[l], x/y with 1
                for (row, lever) in [(2 * pl, pos_l), (2 * pl + 1, 1.0)] {
                    let m = mass(row);
                    a[(nq + row, 2 * pl + 1)] += lever * ks / m;
                    a[(nq + row, 2 * pl)] += lever * ks * pos_l / m;
                    a[(nq + row, 2 * nq + loop_j)] += lever * kz / m;
                }
                // z_j' = (s_j - z_j) / tau
                a[(2 * nq + loop_j, 2 * pl + 1)] = 1.0 / tau;
                a[(2 * nq + loop_j, 2 * pl)] = pos_l / tau;
                a[(2 * nq + loop_j, 2 * nq + loop_j)] = -1.0 / tau;
            }
        }
        if self.planes == 2 {
            // gyroscopics: eta'' -= Omega I_p psi' / I_t, psi'' += Omega I_p eta' / I_t
            a[(nq, nq + 2)] -= self.omega * r.ip_kgm2 / r.it_kgm2;
            a[(nq + 2, nq)] += self.omega * r.ip_kgm2 / r.it_kgm2;
        }
        a
    }
}

/// `(|S|^2, d ln|S|^2 / dw)` at `w` (rad/s) of `S(s) = prod (s - zeros) / prod (s - poles)`.
#[inline]
pub fn s2_and_slope(poles: &[Complex<f64>], zeros: &[Complex<f64>], w: f64) -> (f64, f64) {
    let (mut r, mut g) = (1.0f64, 0.0f64);
    for (p, z) in poles.iter().zip(zeros) {
        let (ep, ez) = (w - p.im, w - z.im);
        let dp = p.re * p.re + ep * ep;
        let dz = z.re * z.re + ez * ez;
        r *= dz / dp;
        g += 2.0 * ez / dz - 2.0 * ep / dp;
    }
    (r, g)
}

/// The [`N_GRID`] log-spaced frequencies from `w_lo` to `w_hi` (rad/s).
fn log_grid(w_lo: f64, w_hi: f64) -> Vec<f64> {
    let ratio = w_hi / w_lo;
    let mut ws: Vec<f64> = (0..N_GRID)
        .map(|k| w_lo * ratio.powf(k as f64 / (N_GRID - 1) as f64))
        .collect();
    ws[N_GRID - 1] = w_hi;
    ws
}

/// The frequencies (rad/s, sorted) the peak search of the module doc samples first: the log
/// grid and the half-power widths of the poles and zeros in the band.
pub(crate) fn candidate_frequencies(
    poles: &[Complex<f64>],
    zeros: &[Complex<f64>],
    w_lo: f64,
    w_hi: f64,
) -> Vec<f64> {
    let mut ws: Vec<f64> = Vec::with_capacity(N_GRID + ROOT_OFFSETS.len() * poles.len() * 2);
    if (w_lo, w_hi) == (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ) {
        // the band of every analysis: its grid computed once (the same numbers)
        static BAND: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
        ws.extend_from_slice(BAND.get_or_init(|| log_grid(w_lo, w_hi)));
    } else {
        ws.extend(log_grid(w_lo, w_hi));
    }
    for r in poles.iter().chain(zeros) {
        if r.im <= 0.0 {
            continue; // conjugates share |Im|; a real root has no resonance on the axis
        }
        let sigma = r.re.abs();
        if r.im + 4.0 * sigma < w_lo || r.im - 4.0 * sigma > w_hi {
            continue;
        }
        for t in ROOT_OFFSETS {
            let w = r.im + t * sigma;
            if w > w_lo && w < w_hi {
                ws.push(w);
            }
        }
    }
    ws.sort_by(|a, b| a.total_cmp(b));
    ws.dedup();
    ws
}

/// The largest `|S(jw)|` over `[w_lo, w_hi]` (rad/s) and where: the search of the module doc.
pub(crate) fn peak_of(
    poles: &[Complex<f64>],
    zeros: &[Complex<f64>],
    w_lo: f64,
    w_hi: f64,
) -> (f64, f64) {
    let ws = candidate_frequencies(poles, zeros, w_lo, w_hi);
    let eval: Vec<(f64, f64)> = ws.iter().map(|&w| s2_and_slope(poles, zeros, w)).collect();
    let (mut best, mut best_w) = (f64::NEG_INFINITY, f64::NAN);
    for (k, &(v, _)) in eval.iter().enumerate() {
        if v > best || v.is_nan() {
            best = if v.is_nan() { f64::INFINITY } else { v };
            best_w = ws[k];
        }
    }
    for k in 0..ws.len() - 1 {
        let (ga, gb) = (eval[k].1, eval[k + 1].1);
        if ga > 0.0 && gb < 0.0 {
            let w = refine_slope_root(poles, zeros, ws[k], ga, ws[k + 1], gb);
            let (v, _) = s2_and_slope(poles, zeros, w);
            if v > best {
                best = v;
                best_w = w;
            }
        }
    }
    (best.sqrt(), best_w)
}

/// The root of the slope in `(a, b)` where it goes from `ga > 0` to `gb < 0` (Illinois).
fn refine_slope_root(
    poles: &[Complex<f64>],
    zeros: &[Complex<f64>],
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
) -> f64 {
    let mut side = 0i8;
    let mut c = 0.5 * (a + b);
    for _ in 0..200 {
        c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let (_, gc) = s2_and_slope(poles, zeros, c);
        if gc == 0.0 || !gc.is_finite() {
            return c;
        }
        if gc > 0.0 {
            if side == 1 {
                gb *= 0.5;
            }
            a = c;
            ga = gc;
            side = 1;
        } else {
            if side == -1 {
                ga *= 0.5;
            }
            b = c;
            gb = gc;
            side = -1;
        }
        if b - a <= 1e-12 * b {
            break;
        }
    }
    c
}

/// Eigenvalues, damping and the sensitivity peak of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelResult {
    /// Eigenvalues of the closed loop `A` (1/s).
    pub eig: Vec<Complex<f64>>,
    /// Largest real part (1/s).
    pub max_re: f64,
    /// Smallest damping ratio (-).
    pub min_zeta: f64,
    /// Frequency of the least-damped mode (Hz).
    pub zeta_hz: f64,
    /// Largest |S| over the loops and the band (-), and its frequency (Hz).
    pub peak: f64,
    /// Frequency of the peak (Hz).
    pub peak_hz: f64,
    /// Per loop: the eigenvalues of `A_j` (the zeros of `S_j`).
    pub zeros: Vec<Vec<Complex<f64>>>,
}

/// Most QR sweeps of one eigenvalue solve (a 24 x 24 `A` converges in a few hundred): the
/// bound that makes every accepted case finish (issue 16).
pub const MAX_SCHUR_ITERATIONS: usize = 10_000;

/// The eigenvalues of `m`, or `None` when `m` holds a non-finite entry or the Schur iteration
/// does not converge in [`MAX_SCHUR_ITERATIONS`] (nalgebra's `complex_eigenvalues` has no
/// bound: 1e200 turns made it spin for ever).
pub fn eigenvalues(m: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    nalgebra::linalg::Schur::try_new(m, f64::EPSILON, MAX_SCHUR_ITERATIONS)
        .map(|s| s.complex_eigenvalues().iter().copied().collect())
}

/// Most passes of [`balance`] (each pass scales every row/column pair once; a few suffice).
const MAX_BALANCE_PASSES: usize = 100;

/// `D^-1 m D` with `D` diagonal, powers of 2 (exact in floating point), chosen so that each
/// state's row and column have about the same 1-norm (Parlett & Reinsch 1969, the balancing
/// of LAPACK's `dgebal`): the same eigenvalues, found accurately by the QR iteration when the
/// states span many decades. The chain of MODEL.md §3b needs it: a 1 GHz amplifier pole
/// beside the 10 Hz rotor modes left the unbalanced solve with a max Re of +1193 1/s where the
/// ideal chain's is -13.2 1/s. (nalgebra's `balance_parlett_reinsch` does the same without a
/// bound on its passes; this one stops after [`MAX_BALANCE_PASSES`], as every solve here is
/// bounded, issue 16.)
///
/// Real or complex entries (a complex entry counts `|re| + |im|`, as LAPACK's `zgebal`).
pub fn balance<T: nalgebra::ComplexField<RealField = f64>>(mut m: DMatrix<T>) -> DMatrix<T> {
    let n = m.nrows();
    for _ in 0..MAX_BALANCE_PASSES {
        let mut changed = false;
        for i in 0..n {
            let c: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| m[(k, i)].clone().norm1())
                .sum();
            let r: f64 = (0..n)
                .filter(|&k| k != i)
                .map(|k| m[(i, k)].clone().norm1())
                .sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let mut f = 1.0f64;
            let (mut cs, mut rs) = (c, r);
            while cs < rs / 2.0 {
                f *= 2.0;
                cs *= 2.0;
                rs /= 2.0;
            }
            while cs > rs * 2.0 {
                f /= 2.0;
                cs /= 2.0;
                rs *= 2.0;
            }
            if (cs + rs) < 0.95 * (c + r) {
                changed = true;
                let f = T::from_real(f);
                for k in 0..n {
                    m[(i, k)] /= f.clone();
                    m[(k, i)] *= f.clone();
                }
            }
        }
        if !changed {
            break;
        }
    }
    m
}

impl ModelResult {
    /// The result of a model whose eigenvalues could not be found: every number NaN.
    fn unsolved() -> Self {
        ModelResult {
            eig: Vec::new(),
            max_re: f64::NAN,
            min_zeta: f64::NAN,
            zeta_hz: f64::NAN,
            peak: f64::NAN,
            peak_hz: f64::NAN,
            zeros: Vec::new(),
        }
    }

    /// Whether the eigenvalues were found ([`eigenvalues`]).
    pub fn solved(&self) -> bool {
        !self.max_re.is_nan()
    }
}

impl Model<'_> {
    /// [`eigenvalues`] of `m`, a matrix of this model; [`balance`]d first when the sensor and
    /// amplifier chain adds states (their poles sit decades above the rotor's). The ideal
    /// model is solved as it is (its results stay bit for bit as before the chain).
    pub fn eigenvalues(&self, m: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
        if linear_chain::extended(self.case) {
            eigenvalues(balance(m))
        } else {
            eigenvalues(m)
        }
    }

    /// Eigenvalues of `A` and of every `A_j`, damping, and the sensitivity peak; every number
    /// NaN when an eigenvalue solve fails ([`eigenvalues`]).
    pub fn solve(&self) -> ModelResult {
        let Some(eig) = self.eigenvalues(self.a(None)) else {
            return ModelResult::unsolved();
        };
        self.solve_loops(eig, self.loops())
    }

    /// [`Model::solve`] after the eigenvalues `eig` of `A`: the `A_j` of the first `loops`
    /// loops, their sensitivity peaks (the largest is the result's) and the damping.
    fn solve_loops(&self, eig: Vec<Complex<f64>>, loops: usize) -> ModelResult {
        let (max_re, min_zeta, zeta_hz) = damping_of(&eig);
        let (w_lo, w_hi) = (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ);
        let (mut peak, mut peak_w) = (0.0f64, f64::NAN);
        let mut zeros = Vec::with_capacity(loops);
        for j in 0..loops {
            let Some(z) = self.eigenvalues(self.a(Some(j))) else {
                return ModelResult::unsolved();
            };
            let (p, w) = self.loop_peak(j, &eig, &z, (w_lo, w_hi));
            if p > peak || p.is_nan() {
                peak = p;
                peak_w = w;
            }
            zeros.push(z);
        }
        ModelResult {
            eig,
            max_re,
            min_zeta,
            zeta_hz,
            peak,
            peak_hz: peak_w / (2.0 * PI),
            zeros,
        }
    }
}

impl Model<'_> {
    /// The eigenvalues of `A` for the speed range: spinning with the PD law the model is
    /// isotropic, `A = [[A_1, -B], [B, A_1]]` on the x-plane and y-plane states (the y plane's
    /// states the x plane's in the same order; `B` the gyroscopic coupling), so with
    /// `r = x + i y` the motion is `r' = (A_1 + i B) r` and the eigenvalues of `A` are those of
    /// the half-size complex matrix `A_1 + i B` and their conjugates (one complex Schur
    /// decomposition of `n/2` states instead of a real one of `n`). The structure is checked
    /// entry by entry; where it does not hold, [`Model::eigenvalues`] of `A`.
    pub fn eigenvalues_of_a(&self) -> Option<Vec<Complex<f64>>> {
        let a = self.a(None);
        let Some(c) = self.whirl_form(&a) else {
            return self.eigenvalues(a);
        };
        let c = if linear_chain::extended(self.case) {
            balance(c)
        } else {
            c
        };
        if !c.iter().all(|x| x.re.is_finite() && x.im.is_finite()) {
            return None;
        }
        let t = nalgebra::linalg::Schur::try_new(c, f64::EPSILON, MAX_SCHUR_ITERATIONS)?
            .unpack()
            .1;
        let half: Vec<Complex<f64>> = t.diagonal().iter().copied().collect();
        Some(
            half.iter()
                .copied()
                .chain(half.iter().map(|l| l.conj()))
                .collect(),
        )
    }

    /// `A_1 + i B` of [`Model::eigenvalues_of_a`], or `None` when `A` is not of that form.
    fn whirl_form(&self, a: &DMatrix<f64>) -> Option<DMatrix<Complex<f64>>> {
        if self.planes != 2 || !self.case.control.is_pd() {
            return None;
        }
        let n = a.nrows();
        // states: q, q', z (4 each, x plane at 0, 1 of each group), then per loop a block of
        // `per` chain states, loops x_A, x_B, y_A, y_B
        let per = n.checked_sub(12).filter(|m| m % 4 == 0)? / 4;
        let plane = |i: usize| {
            if i < 12 {
                (i % 4) / 2
            } else {
                (i - 12) / per / 2
            }
        };
        let partner = |i: usize| if i < 12 { i + 2 } else { i + 2 * per };
        let xs: Vec<usize> = (0..n).filter(|&i| plane(i) == 0).collect();
        let mut c = DMatrix::<Complex<f64>>::zeros(xs.len(), xs.len());
        for (r, &i) in xs.iter().enumerate() {
            for (k, &j) in xs.iter().enumerate() {
                let (yi, yj) = (partner(i), partner(j));
                if a[(yi, yj)] != a[(i, j)] || a[(i, yj)] != -a[(yi, j)] {
                    return None;
                }
                c[(r, k)] = Complex::new(a[(i, j)], a[(yi, j)]);
            }
        }
        Some(c)
    }
}

/// `(max Re, least damping ratio, its frequency in Hz)` of the eigenvalues `eig`.
fn damping_of(eig: &[Complex<f64>]) -> (f64, f64, f64) {
    let mut max_re = f64::NEG_INFINITY;
    let (mut min_zeta, mut zeta_hz) = (f64::INFINITY, f64::NAN);
    for l in eig.iter() {
        max_re = max_re.max(l.re);
        let mag = l.norm();
        if mag > 0.0 {
            let zeta = -l.re / mag;
            if zeta < min_zeta {
                min_zeta = zeta;
                zeta_hz = l.im.abs() / (2.0 * PI);
            }
        }
    }
    (max_re, min_zeta, zeta_hz)
}

impl Model<'_> {
    /// The least damping ratio of `A` alone (no `A_j`, no peak search): the
    /// [`ModelResult::min_zeta`] of [`Model::solve`], NaN when the eigenvalue solve fails.
    pub fn min_damping(&self) -> f64 {
        match self.eigenvalues_of_a() {
            Some(eig) => damping_of(&eig).1,
            None => f64::NAN,
        }
    }

    /// [`Model::solve`] as the speed range needs it (`max_re`, `min_zeta`, `peak`): the
    /// eigenvalues of the `A_j` (the zeros) only place search frequencies for the exact
    /// frequency response ([`linear_chain::s2_exact`], the delay exact; without a delay it
    /// equals the pole/zero product), so with a delay or the PD law they are not computed: the
    /// exact `|S_j|` is searched on the log grid and the half-power widths of the poles of `A`
    /// (`zeros` left empty), each local maximum refined by Brent's method
    /// ([`linear_chain::Refine::Brent`]). Otherwise (a §3c controller without a delay):
    /// [`Model::solve`].
    pub fn solve_for_range(&self) -> ModelResult {
        if self.case.chain.n_delay == 0 && !self.case.control.is_pd() {
            return self.solve();
        }
        let Some(eig) = self.eigenvalues_of_a() else {
            return ModelResult::unsolved();
        };
        let (max_re, min_zeta, zeta_hz) = damping_of(&eig);
        let (w_lo, w_hi) = (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ);
        let ws = candidate_frequencies(&eig, &[], w_lo, w_hi);
        let (mut peak, mut peak_w) = (0.0f64, f64::NAN);
        // with the PD law the y loops' |S_j| are the x loops' (the block form of
        // linear_chain::s2_exact gives the same numbers): their peaks are not searched again
        let loops = if self.case.control.is_pd() {
            2
        } else {
            self.loops()
        };
        // the PD law: both x loops sampled by one evaluation per frequency
        let pair: Vec<[f64; 2]> = if self.case.control.is_pd() {
            ws.iter()
                .map(|&w| {
                    linear_chain::s2_exact_x_loops(
                        self.case,
                        &self.gains,
                        self.omega,
                        self.planes,
                        w,
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        for j in 0..loops {
            let f = |w: f64| {
                linear_chain::s2_exact(self.case, &self.gains, self.omega, self.planes, j, w)
            };
            let v: Vec<f64> = if pair.is_empty() {
                ws.iter().map(|&w| f(w)).collect()
            } else {
                pair.iter().map(|s| s[j]).collect()
            };
            let ((p, w), _) =
                linear_chain::peak_of_samples(&f, &ws, &v, linear_chain::Refine::Brent);
            if p > peak || p.is_nan() {
                peak = p;
                peak_w = w;
            }
        }
        ModelResult {
            eig,
            max_re,
            min_zeta,
            zeta_hz,
            peak,
            peak_hz: peak_w / (2.0 * PI),
            zeros: Vec::new(),
        }
    }

    /// The sensitivity peak of loop `j` (`|S_j|`, rad/s) from the poles `eig` and zeros `z`;
    /// with a delay the frequency response is exact ([`linear_chain::peak_exact`]), sampled
    /// where the Pade model's poles and zeros say.
    fn loop_peak(
        &self,
        j: usize,
        eig: &[Complex<f64>],
        z: &[Complex<f64>],
        (w_lo, w_hi): (f64, f64),
    ) -> (f64, f64) {
        if self.case.chain.n_delay == 0 {
            return peak_of(eig, z, w_lo, w_hi);
        }
        let ws = candidate_frequencies(eig, z, w_lo, w_hi);
        linear_chain::peak_exact(self.case, &self.gains, self.omega, self.planes, j, &ws)
    }

    /// `|S_j(jw)|^2`: from the poles and zeros, or with the delay exact.
    fn loop_s2(&self, j: usize, eig: &[Complex<f64>], z: &[Complex<f64>], w: f64) -> f64 {
        if self.case.chain.n_delay == 0 {
            return s2_and_slope(eig, z, w).0;
        }
        linear_chain::s2_exact(self.case, &self.gains, self.omega, self.planes, j, w)
    }
}

/// Planes the analysis of `omega` needs: 1 at standstill, 2 spinning.
pub(crate) fn planes_at(omega: f64) -> usize {
    if omega > 0.0 { 2 } else { 1 }
}

/// Runs the linear analysis of `case` at its own speed.
pub fn analyse(case: &Case, zones: &IsoZones) -> LinearResult {
    analyse_with(case, zones, None)
}

/// Runs the linear analysis of `case`, and over `range` when given.
pub fn analyse_with(case: &Case, zones: &IsoZones, range: Option<&SpeedRange>) -> LinearResult {
    let case = &*super::linear_controls::with_auto_phase(case);
    let gains = small_signal_gains(case);
    let r = Model::new(case, gains, case.omega, planes_at(case.omega)).solve();
    let peak_db = 20.0 * r.peak.log10();
    LinearResult {
        k_i: gains.k_i,
        k_x: gains.k_x,
        linearised_at: gains.linearised_at,
        max_re_eig_per_s: r.max_re,
        min_damping_ratio: r.min_zeta,
        least_damped_hz: r.zeta_hz,
        sensitivity_peak_db: peak_db,
        sensitivity_peak_hz: r.peak_hz,
        // not solved (non-finite or unconverged): no zone, like a case without the analysis
        iso_zone: if r.solved() {
            zones.zone(peak_db, r.max_re < 0.0)
        } else {
            missing_value("iso_zone")
        },
        worst: range.map(|s| {
            if case.control.notch_phase == crate::physics::control::NotchPhase::Auto {
                // the phase is each speed's (`with_auto_phase_at`), which the range's
                // followed maxima do not rebuild: the sampled search, speed by speed
                worst_over_speed(case, gains, zones, s)
            } else {
                super::linear_range::worst_over_speed(case, gains, zones, s)
            }
        }),
    }
}

/// The bounds (rpm) of `range` for `case`'s rotor.
pub(crate) fn speed_bounds(case: &Case, range: &SpeedRange) -> (f64, f64) {
    (
        range
            .lo_rpm
            .unwrap_or_else(|| rad_s_to_rpm(case.design.omega_min)),
        range
            .hi_rpm
            .unwrap_or_else(|| rad_s_to_rpm(case.design.omega_max)),
    )
}

/// The worst case of `case` over `range` by the sampled definition (the golden sections of
/// [`super::linear_range`]'s module doc) as [`analyse_with`] reported it before issue 28's
/// search, each speed by the full [`Model::solve`] (every loop, the zeros' search
/// frequencies; the range's solves before issue 28 agreed with it within 1e-9 dB): kept for
/// the comparison (tests/linear_range.rs), independent of the range's shortcuts.
pub fn worst_over_speed_golden(
    case: &Case,
    zones: &IsoZones,
    range: &SpeedRange,
) -> WorstOverSpeed {
    let case = &*super::linear_controls::with_auto_phase(case);
    worst_over_speed(case, small_signal_gains(case), zones, range)
}

/// [`worst_over_speed_golden`] with the gains of `case` given.
fn worst_over_speed(
    case: &Case,
    gains: Gains,
    zones: &IsoZones,
    range: &SpeedRange,
) -> WorstOverSpeed {
    let (lo, hi) = speed_bounds(case, range);
    let n = range.n.max(2);
    // an "auto" notch phase is the one of each speed (a speed-scheduled estimator)
    let at = |rpm: f64| {
        let omega = crate::physics::flywheel::rpm_to_rad_s(rpm);
        let c = super::linear_controls::with_auto_phase_at(case, omega);
        Model::new(&c, gains, omega, planes_at(omega)).solve()
    };
    let rpms: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let res: Vec<ModelResult> = rpms.iter().map(|&r| at(r)).collect();
    let stable = res.iter().all(|r| r.max_re < 0.0);
    let arg = |f: &dyn Fn(&ModelResult) -> f64| {
        (0..n)
            .max_by(|&a, &b| f(&res[a]).total_cmp(&f(&res[b])))
            .unwrap_or(0)
    };
    // golden section for the largest f between the neighbours of sample k; `eval` computes
    // only what f needs (the damping needs the eigenvalues of A alone)
    let refine = |k: usize, f: &dyn Fn(&ModelResult) -> f64, eval: &dyn Fn(f64) -> f64| {
        let bracket = (rpms[k.saturating_sub(1)], rpms[(k + 1).min(n - 1)]);
        golden_max(bracket, (f(&res[k]), rpms[k]), eval)
    };
    let peak_f = |r: &ModelResult| r.peak;
    let at_sample = arg(&peak_f);
    let (peak, at_rpm) = refine(at_sample, &peak_f, &|rpm| at(rpm).peak);
    let zeta_f = |r: &ModelResult| -r.min_zeta;
    let neg_zeta_at = |rpm: f64| {
        let omega = crate::physics::flywheel::rpm_to_rad_s(rpm);
        let c = super::linear_controls::with_auto_phase_at(case, omega);
        let m = Model::new(&c, gains, omega, planes_at(omega));
        -m.eigenvalues(m.a(None))
            .map_or(f64::NAN, |e| damping_of(&e).1)
    };
    let (neg_zeta, _) = refine(arg(&zeta_f), &zeta_f, &neg_zeta_at);
    let peak_db = 20.0 * peak.log10();
    WorstOverSpeed {
        sensitivity_peak_db: peak_db,
        iso_zone: zones.zone(peak_db, stable),
        min_damping_ratio: -neg_zeta,
        at_rpm,
        at_sample,
        lo_rpm: lo,
        hi_rpm: hi,
    }
}

/// Golden section (24 steps) for the largest `f` on `(a, b)`; `(best, best_x)` is the sample
/// it starts from, kept when nothing larger is found. Returns `(max, where)`.
pub(crate) fn golden_max(
    (mut a, mut b): (f64, f64),
    (mut best, mut best_x): (f64, f64),
    f: &dyn Fn(f64) -> f64,
) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..24 {
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    for (x, v) in [(x1, f1), (x2, f2)] {
        if v > best {
            best = v;
            best_x = x;
        }
    }
    (best, best_x)
}

/// `|S_j(j 2 pi f)|` in dB of every loop of `case` at its own speed, at the frequencies `f_hz`,
/// with each loop's peak `(dB, Hz)` found as in [`analyse`].
pub fn sensitivity_curves(case: &Case, f_hz: &[f64]) -> Vec<LoopCurve> {
    let case = &*super::linear_controls::with_auto_phase(case);
    let gains = small_signal_gains(case);
    let m = Model::new(case, gains, case.omega, planes_at(case.omega));
    let r = m.solve();
    let (w_lo, w_hi) = (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ);
    r.zeros
        .iter()
        .enumerate()
        .map(|(j, z)| {
            let (p, w) = m.loop_peak(j, &r.eig, z, (w_lo, w_hi));
            LoopCurve {
                name: LOOP_NAMES[j],
                db: f_hz
                    .iter()
                    .map(|&f| 10.0 * m.loop_s2(j, &r.eig, z, 2.0 * PI * f).log10())
                    .collect(),
                peak_db: 20.0 * p.log10(),
                peak_hz: w / (2.0 * PI),
            }
        })
        .collect()
}

/// One loop's sensitivity curve.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopCurve {
    /// Loop name (x_A, x_B, y_A, y_B).
    pub name: &'static str,
    /// `20 log10 |S_j|` at each frequency (dB).
    pub db: Vec<f64>,
    /// The loop's peak (dB).
    pub peak_db: f64,
    /// Where (Hz).
    pub peak_hz: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{CaseParams, MaterialKind, Scenario};
    use nalgebra::DVector;

    fn lin(scenario: Scenario) -> CaseParams {
        let mut p = CaseParams::new(scenario);
        p.material = MaterialKind::Linear;
        p
    }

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

    /// The paper's gains are stable; P below the negative stiffness k_x/k_i is not (both
    /// materials, each with its own small-signal gains).
    #[test]
    fn paper_gains_stable_and_low_p_unstable() {
        for material in [MaterialKind::Linear, MaterialKind::Ja] {
            let mut p = CaseParams::new(Scenario::Step);
            p.material = material;
            let c = p.resolve().unwrap();
            let r = analyse(&c, &IsoZones::default());
            println!("paper gains, {material:?}: {r:?}");
            assert!(r.max_re_eig_per_s < 0.0);
            assert!(r.sensitivity_peak_db > 0.0 && r.sensitivity_peak_db < 30.0);
            let g = small_signal_gains(&c);
            p.p_a_per_m = 0.5 * g.k_x / g.k_i;
            let low = analyse(&p.resolve().unwrap(), &IsoZones::default());
            println!(
                "P = {:.0} A/m (half of k_x/k_i): max Re {:.2} 1/s, zone {}",
                p.p_a_per_m, low.max_re_eig_per_s, low.iso_zone
            );
            assert!(low.max_re_eig_per_s > 0.0 && low.iso_zone == "D");
        }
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

    /// Input column `b_j` (actuator current of loop j into the accelerations) and output row
    /// `c_j = -(P s_j + (D/tau)(s_j - z_j))` of loop j: the loop of issue 5's direct form.
    fn b_c(case: &Case, gains: &Gains, planes: usize, j: usize) -> (DVector<f64>, DVector<f64>) {
        let r = &case.rotor;
        let (n, nq) = (6 * planes, 2 * planes);
        let (p, dg, tau) = (case.ctrl.p_a_per_m, case.ctrl.d_as_per_m, case.ctrl.tau_d_s);
        let (pl, l) = (j / 2, j % 2);
        let pos = [r.a_m, r.b_m];
        let mut b = DVector::zeros(n);
        b[nq + 2 * pl] = pos[l] * gains.k_i / r.it_kgm2;
        b[nq + 2 * pl + 1] = gains.k_i / r.m_kg;
        let mut c = DVector::zeros(n);
        let ks = -(p + dg / tau);
        c[2 * pl + 1] = ks;
        c[2 * pl] = ks * pos[l];
        c[2 * nq + j] = dg / tau;
        (b, c)
    }

    /// `|S_j(jw)|` from the loop broken at its controller output, `1 / (1 - c_j (jw - A_j)^-1
    /// b_j)`, by a complex LU solve per frequency (the direct form of issue 5).
    fn s_direct(case: &Case, gains: &Gains, planes: usize, j: usize, w: f64) -> f64 {
        let m = Model::new(case, *gains, case.omega, planes);
        let aj = m.a(Some(j)).map(|v| Complex::new(v, 0.0));
        let (b, c) = b_c(case, gains, planes, j);
        let mut mm = -aj;
        for d in 0..m.n() {
            mm[(d, d)] += Complex::new(0.0, w);
        }
        let x = mm.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
        let g: Complex<f64> = c.iter().zip(x.iter()).map(|(c, x)| x * *c).sum();
        (1.0 / (Complex::new(1.0, 0.0) - g)).norm()
    }

    /// Matrix determinant lemma: `A = A_j + b_j c_j`, and the product form
    /// `det(jw - A_j) / det(jw - A)` equals the direct form at every frequency, standstill and
    /// spinning, both materials.
    #[test]
    fn product_form_equals_direct_loop_form() {
        let mut rng = crate::util::SplitMix64::from_time();
        println!("seed {}", rng.seed());
        let mut worst = 0.0f64;
        let mut cases = vec![lin(Scenario::Step), lin(Scenario::Unbalance)];
        cases.push(CaseParams::new(Scenario::Unbalance));
        let mut low_d = lin(Scenario::Unbalance);
        low_d.d_as_per_m = 5.0;
        cases.push(low_d);
        for p in cases {
            let c = p.resolve().unwrap();
            let g = small_signal_gains(&c);
            let planes = planes_at(c.omega);
            let m = Model::new(&c, g, c.omega, planes);
            let r = m.solve();
            for j in 0..m.loops() {
                // A = A_j + b_j c_j exactly as built
                let (b, cc) = b_c(&c, &g, planes, j);
                let diff = (m.a(Some(j)) + &b * cc.transpose() - m.a(None)).abs().max();
                assert!(
                    diff <= 1e-9 * m.a(None).abs().max(),
                    "A - A_j - b c = {diff}"
                );
                for _ in 0..200 {
                    let f = 10f64.powf(rng.uniform(0.0, 4.0));
                    let w = 2.0 * PI * f;
                    let direct = s_direct(&c, &g, planes, j, w);
                    let prod = s2_and_slope(&r.eig, &r.zeros[j], w).0.sqrt();
                    worst = worst.max(((prod - direct) / direct).abs());
                }
            }
        }
        println!("worst relative difference product vs direct form: {worst:.3e} (bound 1e-8)");
        assert!(worst < 1e-8);
    }

    /// The slope `d ln|S|^2 / dw` of [`s2_and_slope`] against central differences.
    #[test]
    fn slope_matches_central_differences() {
        let c = lin(Scenario::Unbalance).resolve().unwrap();
        let r = Model::new(&c, small_signal_gains(&c), c.omega, 2).solve();
        let mut worst = 0.0f64;
        for k in 0..50 {
            let w = 2.0 * PI * 10f64.powf(k as f64 * 4.0 / 49.0);
            let h = 1e-6 * w;
            let (_, g) = s2_and_slope(&r.eig, &r.zeros[0], w);
            let lp = s2_and_slope(&r.eig, &r.zeros[0], w + h).0.ln();
            let lm = s2_and_slope(&r.eig, &r.zeros[0], w - h).0.ln();
            let fd = (lp - lm) / (2.0 * h);
            worst = worst.max((g - fd).abs() / (g.abs() + 1e-6));
        }
        println!("slope vs central difference: worst relative error {worst:.3e} (bound 1e-5)");
        assert!(worst < 1e-5);
    }

    /// Issue 28: the speed range's solve ([`Model::solve_for_range`]: with the delay no `A_j`
    /// eigenvalues, without it the x loops' alone; the x loops only) finds the peak of the full
    /// [`Model::solve`] (all four loops, the zeros' search frequencies) within 1e-9 dB, and the
    /// same damping and max Re within 1e-8 relative (the complex whirl form's eigenvalues), ideal and realistic chain at speeds over the paper rotor's range; the y
    /// loops' exact |S| equal the x loops'.
    #[test]
    fn range_solve_equals_the_full_solve() {
        let (mut worst, mut worst_eig): (f64, f64) = (0.0, 0.0);
        let ideal = CaseParams::new(Scenario::Step);
        let mut realistic = ideal.clone();
        realistic.sensor_cutoff_hz = 1e4;
        realistic.delay_s = 5e-5;
        realistic.amp_bandwidth_hz = 1.5e3;
        let gains = [(12039.0, 111.0), (4000.0, 30.0), (40000.0, 400.0)];
        for (mut p, (pg, dg)) in [ideal, realistic]
            .into_iter()
            .flat_map(|p| gains.map(|g| (p.clone(), g)))
        {
            p.p_a_per_m = pg;
            p.d_as_per_m = dg;
            let c = p.resolve().unwrap();
            let g = small_signal_gains(&c);
            for rpm in [0.0, 6000.0, 9300.0, 14000.0, 18000.0] {
                let omega = crate::physics::flywheel::rpm_to_rad_s(rpm);
                let m = Model::new(&c, g, omega, planes_at(omega));
                let (full, fast) = (m.solve(), m.solve_for_range());
                let (a, b) = (20.0 * full.peak.log10(), 20.0 * fast.peak.log10());
                println!(
                    "delay {} s, P {pg} D {dg} {rpm} rpm: full {a:.12} dB at {:.4} Hz, range solve {b:.12} dB at {:.4} Hz",
                    p.delay_s, full.peak_hz, fast.peak_hz
                );
                worst = worst.max((a - b).abs());
                // the range's eigenvalues of A come from the complex whirl form
                let rel = |x: f64, y: f64| ((x - y) / y).abs();
                worst_eig = worst_eig
                    .max(rel(full.min_zeta, fast.min_zeta))
                    .max(rel(full.max_re, fast.max_re));
                for j in 0..2 * (planes_at(omega) - 1) {
                    for f in [3.0, 9.6, 70.0, 700.0] {
                        let w = 2.0 * PI * f;
                        let s2 = |j| linear_chain::s2_exact(&c, &g, omega, 2, j, w);
                        assert_eq!(s2(j), s2(j + 2));
                    }
                }
            }
        }
        println!("largest |difference| of the peak: {worst:.3e} dB (bar 1e-9)");
        println!("largest relative difference of damping and max Re: {worst_eig:.3e} (bar 1e-8)");
        assert!(worst < 1e-9);
        assert!(worst_eig < 1e-8);
    }

    /// Issue 10 item 1: JA and linear material differ where the physics says they must. The
    /// JA chords reproduce small nonlinear steps of the bias state within 1 % (the chord is the
    /// secant of those steps) and come out of the bias state from virgin.
    #[test]
    fn ja_gains_are_chords_of_the_load_line_solves() {
        let c = CaseParams::new(Scenario::Step).resolve().unwrap();
        let Material::JilesAtherton(ja) = c.material else {
            panic!("the default is JA")
        };
        let g = small_signal_gains(&c);
        let (lk_i, lk_x) = bearing_gains(&c);
        let p0 = ja_bias_state(&c, &ja);
        println!(
            "JA bias state H = {:.1} A/m, M = {:.1} A/m, B = {:.4} T; k_i {:.4} N/A (mu_r = 13: {lk_i:.4}), k_x {:.1} N/m (mu_r = 13: {lk_x:.1})",
            p0.h,
            p0.m,
            p0.b(),
            g.k_i,
            g.k_x
        );
        assert_eq!(g.linearised_at, AT_JA_BIAS);
        assert!(p0.b() > 0.0 && p0.m > 0.0);
        // an independent route to the same chord: the axis force with each magnet solved from
        // the bias state, + magnet at i0 + di, - magnet at i0 - di
        let em = &c.magnet;
        let pull = |i: f64, g0: f64| {
            em.force(
                crate::physics::material::solve_operating_point(
                    &c.material,
                    p0,
                    &em.load_line(g0, i),
                    SOLVE_TOL_F64,
                )
                .point
                .b(),
            )
        };
        for d in [0.005, 0.02] {
            let k_i_d = (pull(c.ctrl.i0_a + d, em.g0_m) - pull(c.ctrl.i0_a - d, em.g0_m)) / d;
            println!("chord over +-{d} A: k_i {k_i_d:.4} N/A");
            assert!(((k_i_d - g.k_i) / g.k_i).abs() < 0.01);
        }
        // the JA bearing is not the mu_r = 13 bearing
        assert!(((g.k_i - lk_i) / lk_i).abs() > 0.01 || ((g.k_x - lk_x) / lk_x).abs() > 0.01);
    }
}

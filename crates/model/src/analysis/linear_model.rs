//! The closed-loop linear model of one case at one speed ([`Model`]: `A` and the loops broken
//! one at a time, `A_j`; eigenvalues, damping and the sensitivity peak), the ISO zones, the
//! speed range's bounds and the small numeric pieces they share. The equations and the
//! analysis built on it are described in [`super::linear`], which re-exports every public
//! item here; the files of the model below the analysis import this one, not that.

pub use super::gains::{AT_JA_BIAS, AT_MU_R, Gains, small_signal_gains};
use super::linear_chain::{self, Delay};
use crate::case::Case;
use crate::physics::flywheel::rad_s_to_rpm;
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
    /// The zone limits by name, `[("A/B", a_b_db), ("B/C", b_c_db), ("C/D", c_d_db)]`: the
    /// lines the pictures draw.
    pub fn limits(&self) -> [(&'static str, f64); 3] {
        [
            ("A/B", self.a_b_db),
            ("B/C", self.b_c_db),
            ("C/D", self.c_d_db),
        ]
    }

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
pub(crate) fn damping_of(eig: &[Complex<f64>]) -> (f64, f64, f64) {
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
    pub(crate) fn loop_peak(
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
    pub(crate) fn loop_s2(
        &self,
        j: usize,
        eig: &[Complex<f64>],
        z: &[Complex<f64>],
        w: f64,
    ) -> f64 {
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

/// The `max(n, 2)` evenly spaced speeds (rpm) of `range` for `case`'s rotor, both bounds
/// included: the samples both definitions of the worst case over speed start from.
pub(crate) fn speed_samples(case: &Case, range: &SpeedRange) -> Vec<f64> {
    let (lo, hi) = speed_bounds(case, range);
    let n = range.n.max(2);
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

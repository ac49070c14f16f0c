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

pub use super::linear_model::*;
use super::linear_model::{damping_of, planes_at, speed_bounds, speed_samples};
use super::search::golden_max;
use crate::case::Case;
use std::f64::consts::PI;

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

    /// What `rotorsweep linear` prints (before `wall_s`), as (key, value) pairs: the
    /// [`LINEAR_NAMES`] values (the `worst_*` ones only with a speed range), then
    /// `sensitivity_peak_hz` and, with a range, `speed_range_rpm` = `LO:HI`.
    pub fn printed(&self) -> Vec<(String, String)> {
        use crate::util::fmt_f64 as f;
        let mut out: Vec<(String, String)> = LINEAR_NAMES
            .iter()
            .zip(self.values())
            .filter(|(k, _)| !(k.starts_with("worst_") && self.worst.is_none()))
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        out.push(("sensitivity_peak_hz".into(), f(self.sensitivity_peak_hz)));
        if let Some(w) = &self.worst {
            out.push((
                "speed_range_rpm".into(),
                format!("{}:{}", f(w.lo_rpm), f(w.hi_rpm)),
            ));
        }
        out
    }
}

/// Runs the linear analysis of `case` at its own speed.
pub fn analyse(case: &Case, zones: &IsoZones) -> LinearResult {
    analyse_with(case, zones, None)
}

/// Runs the linear analysis of `case`, and over `range` when given.
pub fn analyse_with(case: &Case, zones: &IsoZones, range: Option<&SpeedRange>) -> LinearResult {
    let case = &*super::linear_controls::with_auto_phase(case);
    let gains = small_signal_gains(case);
    let m = Model::new(case, gains, case.omega, planes_at(case.omega));
    // with a delay the zeros (the A_j eigenvalues) would only place search frequencies for the
    // exact |S_j|: the speed range's solve leaves them out (issue 28: the standstill columns
    // of the realistic chain in 0.4 of the instructions; the peak within 1e-9 dB of the full
    // solve's, test range_solve_equals_the_full_solve); without a delay the full solve, bit
    // for bit as before
    let r = if case.chain.n_delay > 0 {
        m.solve_for_range()
    } else {
        m.solve()
    };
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
        worst: range.map(|s| super::linear_range::worst_over_speed(case, gains, zones, s)),
    }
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
    let rpms = speed_samples(case, range);
    let n = rpms.len();
    // an "auto" notch phase is the one of each speed (a speed-scheduled estimator)
    let at = |rpm: f64| {
        let omega = crate::physics::flywheel::rpm_to_rad_s(rpm);
        let c = super::linear_controls::with_auto_phase_at(case, omega);
        Model::new(&c, gains, omega, planes_at(omega)).solve()
    };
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
    use crate::analysis::gains::{bearing_gains, ja_bias_state};
    use crate::analysis::linear_chain;
    use crate::case::{CaseParams, MaterialKind, Scenario};
    use crate::physics::material::{MU0, Material, SOLVE_TOL_F64};
    use nalgebra::{Complex, DVector};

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
    /// eigenvalues, without it the x loops' alone; the x loops only; with a delay also the
    /// standstill columns of [`analyse_with`], the 0 rpm rows) finds the peak of the full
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

//! The worst case over a speed range (issue 28): the search that refines the sampled speeds of
//! [`super::linear`]'s speed range at a fraction of the cost of its first definition.
//!
//! Both definitions sample the same `n` speeds (`Model::solve_for_range` at each: the
//! eigenvalues of `A`, the damping and the sensitivity peak) and refine the worst sample `k`
//! between its neighbours, the bracket `[rpm_{k-1}, rpm_{k+1}]` (one-sided at the ends of the
//! range). They differ in the refinement:
//!
//! - **Sampled definition** ([`super::linear::worst_over_speed_golden`], kept for the
//!   comparison): a golden section of 24 steps over speed (26 evaluations) for the peak, each a
//!   full solve (eigenvalues of `A`, the peak search on the log grid and the half-power widths),
//!   and another for the damping (eigenvalues of `A`): 52 eigenvalue solves a case besides the
//!   `n` samples.
//! - **Search** ([`worst_over_speed`]): Brent's method (parabolic steps, golden-section steps
//!   when a parabola is not accepted; Brent 1973, ch. 5) to an absolute tolerance of
//!   `1e-5 (b - a)` in speed, about the width golden's 24 steps leave (`0.618^24 = 9.3e-6`).
//!   When the worst sample is an end of the range, one probe at `1e-4 (b - a)` inside the end
//!   decides: lower than the end sample, the end is the maximum of a function unimodal on the
//!   bracket (the golden section's answer too: it keeps the sample when nothing in the bracket
//!   is larger); else Brent runs on the bracket.
//!
//!   The peak over speed needs no eigenvalues: `|S_j(jw)|^2` is evaluated directly
//!   ([`linear_chain::s2_exact`], the determinant ratio of the rotor's dynamic stiffness, the
//!   delay exact; without a delay it equals the pole/zero product of the module doc of
//!   [`super::linear`]). The local maxima of each loop's `|S_j|` that the peak search of the
//!   worst sample refined (up to four a loop) are followed from speed to speed: at a new speed
//!   each starts from its frequency at the nearest speed already evaluated, climbs uphill
//!   (steps from `1e-3 w` growing by the golden ratio until `|S|` falls) and is refined by
//!   Brent to `1e-9 w`, the tolerance of the sampled peak search. The peak at that speed is the
//!   largest of these maxima. A resonance that is not among the worst sample's maxima and
//!   overtakes them inside one sample spacing is missed (the sampled definition would find it);
//!   the damping's search evaluates the eigenvalues of `A` as before.
//!
//! A range unstable at some speed (zone D) keeps the sampled definition's golden section for
//! its peak (each evaluation [`Model::solve_for_range`]): there the peak grows without bound
//! where a pole crosses the axis, and its value is where the search stops.
//!
//! The test `search_equals_the_sampled_definition` (tests/linear_range.rs) compares both on a P
//! x D grid of the paper rotor, ideal and realistic chain: the same worst sample, the peak
//! within 0.01 dB.

use super::gains::Gains;
use super::linear_chain;
use super::linear_controls::with_auto_phase_at;
use super::linear_model::{
    F_HI_HZ, F_LO_HZ, IsoZones, Model, ModelResult, SpeedRange, WorstOverSpeed,
    candidate_frequencies, planes_at, speed_bounds, speed_samples,
};
use super::search::{MAX_EVALS, brent_max, golden_max};
use crate::case::Case;
use crate::physics::flywheel::rpm_to_rad_s;
use std::f64::consts::PI;

/// Relative tolerance of the search over speed (of the bracket's width).
const SPEED_TOL: f64 = 1e-5;
/// Where the probe of an end sample sits, inside the end (of the bracket's width).
const END_PROBE: f64 = 1e-4;
/// Relative tolerance in frequency of a followed maximum (that of the sampled peak search).
const FREQ_TOL: f64 = 1e-9;
/// First step of the uphill climb from a followed maximum (relative to its frequency).
const CLIMB_STEP: f64 = 1e-3;

/// The worst case of `case` over `range` by the search of the module doc.
pub(crate) fn worst_over_speed(
    case: &Case,
    gains: Gains,
    zones: &IsoZones,
    range: &SpeedRange,
) -> WorstOverSpeed {
    let (lo, hi) = speed_bounds(case, range);
    let rpms = speed_samples(case, range);
    let n = rpms.len();
    // an "auto" notch phase is the one of each speed (a speed-scheduled estimator)
    let solve = |rpm: f64| {
        let omega = rpm_to_rad_s(rpm);
        let c = with_auto_phase_at(case, omega);
        Model::new(&c, gains, omega, planes_at(omega)).solve_for_range()
    };
    let damping = |rpm: f64| {
        let omega = rpm_to_rad_s(rpm);
        let c = with_auto_phase_at(case, omega);
        Model::new(&c, gains, omega, planes_at(omega)).min_damping()
    };
    let res: Vec<ModelResult> = rpms.iter().map(|&r| solve(r)).collect();
    let stable = res.iter().all(|r| r.max_re < 0.0);
    let arg = |f: &dyn Fn(&ModelResult) -> f64| {
        (0..n)
            .max_by(|&a, &b| f(&res[a]).total_cmp(&f(&res[b])))
            .unwrap_or(0)
    };
    let bracket = |k: usize| (rpms[k.saturating_sub(1)], rpms[(k + 1).min(n - 1)]);
    let k = arg(&|r: &ModelResult| r.peak);
    let (peak, at_rpm) = if !stable {
        // unstable at some speed: the peak grows without bound where a pole crosses the axis,
        // and its value is where a search stops; the sampled definition's golden section keeps
        // it comparable (zone D either way)
        golden_max(bracket(k), (res[k].peak, rpms[k]), &|rpm| solve(rpm).peak)
    } else if res[k].solved() {
        let mut follow = Follower::new(case, gains, rpms[k], &res[k]);
        search_max(bracket(k), (res[k].peak, rpms[k]), &mut |rpm| {
            follow.peak_at(rpm)
        })
    } else {
        (res[k].peak, rpms[k])
    };
    let kz = arg(&|r: &ModelResult| -r.min_zeta);
    let (neg_zeta, _) = search_max(bracket(kz), (-res[kz].min_zeta, rpms[kz]), &mut |rpm| {
        -damping(rpm)
    });
    let peak_db = 20.0 * peak.log10();
    WorstOverSpeed {
        sensitivity_peak_db: peak_db,
        iso_zone: zones.zone(peak_db, stable),
        min_damping_ratio: -neg_zeta,
        at_rpm,
        at_sample: k,
        lo_rpm: lo,
        hi_rpm: hi,
    }
}

/// The largest `f` on `[a, b]` starting from the sample `(best, best_x)` (kept when nothing
/// larger is found): the end probe or Brent's method of the module doc. Returns `(max, where)`.
fn search_max(
    (a, b): (f64, f64),
    (best, best_x): (f64, f64),
    f: &mut dyn FnMut(f64) -> f64,
) -> (f64, f64) {
    if b <= a || a.is_nan() || b.is_nan() || best.is_nan() {
        return (best, best_x);
    }
    let width = b - a;
    let end = if best_x == a {
        Some(a + END_PROBE * width)
    } else if best_x == b {
        Some(b - END_PROBE * width)
    } else {
        None
    };
    if let Some(x) = end
        && f(x) < best
    {
        return (best, best_x);
    }
    let (v, x) = brent_max(f, (a, b), SPEED_TOL * width);
    if v > best { (v, x) } else { (best, best_x) }
}

/// The local maxima of each loop's `|S_j|^2` followed over speed (module doc).
struct Follower<'a> {
    case: &'a Case,
    gains: Gains,
    /// Per speed evaluated (rpm): its maxima `(loop, frequency in rad/s)`.
    seen: Vec<(f64, Vec<(usize, f64)>)>,
}

impl<'a> Follower<'a> {
    /// The maxima that the peak search of the sample `res` at `rpm` refined, every loop
    /// the range searches (the x loops with the PD law, [`Model::solve_for_range`]).
    fn new(case: &'a Case, gains: Gains, rpm: f64, res: &ModelResult) -> Self {
        let omega = rpm_to_rad_s(rpm);
        let planes = planes_at(omega);
        let c = with_auto_phase_at(case, omega);
        let (w_lo, w_hi) = (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ);
        let mut maxima = Vec::new();
        for j in 0..loops(case, planes) {
            let zeros = res.zeros.get(j).map_or(&[][..], |z| &z[..]);
            let ws = candidate_frequencies(&res.eig, zeros, w_lo, w_hi);
            let (_, m) = linear_chain::peak_exact_and_maxima(
                &c,
                &gains,
                omega,
                planes,
                j,
                &ws,
                linear_chain::Refine::Brent,
            );
            maxima.extend(m.into_iter().map(|w| (j, w)));
        }
        Follower {
            case,
            gains,
            seen: vec![(rpm, maxima)],
        }
    }

    /// The largest followed `|S_j|` at `rpm` (each maximum from the nearest speed seen).
    fn peak_at(&mut self, rpm: f64) -> f64 {
        let omega = rpm_to_rad_s(rpm);
        let planes = planes_at(omega);
        let c = with_auto_phase_at(self.case, omega);
        let (w_lo, w_hi) = (2.0 * PI * F_LO_HZ, 2.0 * PI * F_HI_HZ);
        let start = self
            .seen
            .iter()
            .min_by(|p, q| (p.0 - rpm).abs().total_cmp(&(q.0 - rpm).abs()))
            .map(|s| s.1.clone())
            .unwrap_or_default();
        let mut best = f64::NEG_INFINITY;
        let mut found: Vec<(usize, f64)> = Vec::with_capacity(start.len());
        for (j, w0) in start {
            let mut s2 = |w: f64| linear_chain::s2_exact(&c, &self.gains, omega, planes, j, w);
            let (v, w) = climb(&mut s2, w0, (w_lo, w_hi));
            best = best.max(if v.is_nan() { f64::INFINITY } else { v });
            // two maxima that climbed onto the same one are followed once from here on
            if !found
                .iter()
                .any(|&(i, u)| i == j && (u - w).abs() <= 1e-6 * w)
            {
                found.push((j, w));
            }
        }
        self.seen.push((rpm, found));
        best.sqrt()
    }
}

/// Loops the speed range searches at `planes` ([`Model::solve_for_range`]).
fn loops(case: &Case, planes: usize) -> usize {
    if case.control.is_pd() { 2 } else { 2 * planes }
}

/// The local maximum of `f` uphill from `w0` on `[w_lo, w_hi]` (module doc): `(max, where)`.
fn climb(f: &mut dyn FnMut(f64) -> f64, w0: f64, (w_lo, w_hi): (f64, f64)) -> (f64, f64) {
    let clamp = |w: f64| w.clamp(w_lo, w_hi);
    let step0 = CLIMB_STEP * w0;
    let f0 = f(w0);
    let (l, r) = (clamp(w0 - step0), clamp(w0 + step0));
    let (fl, fr) = (f(l), f(r));
    let (a, b) = if fl <= f0 && fr <= f0 {
        (l, r)
    } else {
        let dir = if fr > fl { 1.0 } else { -1.0 };
        let (mut prev, mut x, mut fx) = (w0, if dir > 0.0 { r } else { l }, fl.max(fr));
        let mut step = step0;
        let mut out = None;
        for _ in 0..MAX_EVALS {
            step *= 1.618_033_988_749_895;
            let next = clamp(x + dir * step);
            if next == x {
                return (fx, x); // the band's edge, still uphill
            }
            let fn_ = f(next);
            if fn_ < fx {
                out = Some((prev.min(next), prev.max(next)));
                break;
            }
            (prev, x, fx) = (x, next, fn_);
        }
        match out {
            Some(ab) => ab,
            None => return (fx, x),
        }
    };
    let (v, w) = brent_max(f, (a, b), FREQ_TOL * w0);
    if v >= f0 { (v, w) } else { (f0, w0) }
}

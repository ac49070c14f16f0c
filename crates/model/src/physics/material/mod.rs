//! The rotor material and its operating-point solve (paper eq. 17-22, MODEL.md §4-5).
//!
//! The operating point of an electromagnet is the intersection of a straight line in the
//! (H, M) plane with the material's B(H) (linear, or Jiles–Atherton from the element's previous
//! state). The line is written as a residual in the material's own field quantities:
//!
//! ```text
//! R(H, M) = w_h H + w_m M - t
//! ```
//!
//! The load line of eq. (17), `B = mu0 N i/(2g) - mu0 l_r/(2g) H`, with `B = mu0 (H + M)`, is
//! `w_h = 1 + lambda`, `w_m = 1`, `t = N i / (2g)`, `lambda = l_r / (2g)` (see
//! [`crate::physics::electromagnet`]). Driving the material at a set field `H*` (the `loop`
//! command) is `w_h = 1`, `w_m = 0`, `t = H*`; finding `B = 0` is `w_h = w_m = 1`, `t = 0`.
//!
//! **The solve** (identical on every path; WGSL twin `solve_operating_point` in
//! `shaders/material.wgsl`): safeguarded Newton on `H_eff` inside a bracket. Each trial
//! `H_eff` integrates `M` from the committed state `(H0, M0)` (see
//! [`jiles_atherton::JilesAtherton::integrate`]); `H = H_eff - alpha M`. Since `|M| <= M_s`,
//! the root lies in `t/w_h +- |w_m - alpha w_h| M_s / w_h` (see [`bracket`]). Stop when
//! `|R| <= tol (|t| + w_h |H| + w_m |M|)` (tol 1e-12 in f64, 4e-7 in f32), or when the bracket
//! is narrower than 4 ulp (converged to precision, the best iterate is taken); after 40
//! iterations the best bracketed iterate is committed and the solve counts as unconverged.

pub mod jiles_atherton;
pub mod langevin;
pub mod major_loop;

pub use jiles_atherton::{Anhysteretic, JilesAtherton};

/// Most Newton iterations of one solve (MODEL.md §4).
pub const MAX_SOLVE_ITERATIONS: u32 = 40;
/// Relative residual tolerance of the f64 solve (MODEL.md §4).
pub const SOLVE_TOL_F64: f64 = 1e-12;
/// Relative residual tolerance of the f32 solve (MODEL.md §4).
pub const SOLVE_TOL_F32: f64 = 4e-7;

/// Permeability of free space (H/m).
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

/// One material element's state: field `H` and magnetisation `M` (A/m). Virgin: (0, 0).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MaterialPoint {
    /// Field strength in the rotor `H_r` (A/m).
    pub h: f64,
    /// Magnetisation `M_r` (A/m).
    pub m: f64,
}

impl MaterialPoint {
    /// Flux density `B = mu0 (H + M)` (T), eq. (18).
    pub fn b(&self) -> f64 {
        MU0 * (self.h + self.m)
    }
}

/// The rotor material's B(H) law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// `B = mu0 mu_r H` (Sec. 5.1; the paper's mu_r = 13 is the first-magnetisation slope).
    Linear {
        /// Relative permeability (-); default 13.
        mu_r: f64,
    },
    /// Jiles–Atherton hysteresis (Table 6).
    JilesAtherton(JilesAtherton),
}

/// A straight line `w_h H + w_m M = t` in the material's (H, M) plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Weight of `H` (-), > 0.
    pub w_h: f64,
    /// Weight of `M` (-), >= 0.
    pub w_m: f64,
    /// Target (A/m).
    pub t: f64,
}

impl Line {
    /// The material held at field `h` (A/m).
    pub(crate) fn fixed_h(h: f64) -> Self {
        Line {
            w_h: 1.0,
            w_m: 0.0,
            t: h,
        }
    }
    /// The line `B = 0`.
    pub(crate) fn zero_b() -> Self {
        Line {
            w_h: 1.0,
            w_m: 1.0,
            t: 0.0,
        }
    }
}

/// Outcome of one operating-point solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solve {
    /// The operating point to commit.
    pub point: MaterialPoint,
    /// Whether the stopping rule was met (or the bracket closed to 4 ulp).
    pub converged: bool,
    /// The solve stopped because the bracket closed to 4 ulp (the residual rule unmet). This
    /// happens where `R(H_eff)` jumps: the RK4 sub-step count changes at multiples of the
    /// sub-step width, so the integrated M, and R, are only piecewise continuous.
    pub by_bracket: bool,
    /// Residual evaluations after the initial one.
    pub iterations: u32,
    /// RK4 sub-steps taken over all trials (for the FLOP model; counted when the solve's
    /// [`WorkCounter`] counts, else 0).
    pub sub_steps: u32,
    /// Langevin evaluations (as `sub_steps`).
    pub langevin: u32,
}

/// Margin on `M_s` in [`bracket`]: RK4 may overshoot the saturation slightly.
pub const BRACKET_MS_MARGIN: f64 = 1.02;

/// The bracket `[lo, hi]` on `H_eff` that holds the root of `R` for any `|M| <= M_s`.
///
/// `R = w_h H_eff + (w_m - alpha w_h) M - t`, so `R >= 0` for
/// `H_eff >= (t + |w_m - alpha w_h| M_s) / w_h` and `R <= 0` below the mirror image.
pub fn bracket(ja: &JilesAtherton, line: &Line) -> (f64, f64) {
    let centre = line.t / line.w_h;
    let half = (line.w_m - ja.alpha * line.w_h).abs() * BRACKET_MS_MARGIN * ja.ms / line.w_h;
    (centre - half, centre + half)
}

/// Work counts of operating-point solves (for the FLOP model of `rotorsweep bench`): solves,
/// Newton iterations, RK4 sub-steps, slope (`X`) and Langevin evaluations.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolveWork {
    /// Jiles–Atherton solves.
    pub solves: u64,
    /// Newton iterations (residual evaluations after the first).
    pub iterations: u64,
    /// RK4 sub-steps.
    pub sub_steps: u64,
    /// Evaluations of the slope `X` (eq. 19): the initial one, then 4 per sub-step (none when
    /// the committed state already meets the stopping rule; trials at `H_eff0` itself, which
    /// take one slope and no sub-step, are not counted).
    pub slopes: u64,
    /// Langevin evaluations: the one at `H_eff0` (shared by all trials of a solve), then the
    /// new `H_eff` values of each sub-step (see [`JilesAtherton::integrate`]).
    pub langevin: u64,
}

/// Where a solve reports its work. The sweep paths use [`NoWork`] (the counting compiles away,
/// the solve is monomorphised per counter); `bench` uses [`SolveWork`].
pub trait WorkCounter {
    /// Whether this counter counts (a constant, so the counting code is removed when not).
    const COUNTS: bool;
    /// Adds one Jiles–Atherton solve's work.
    fn record(&mut self, s: &Solve);
}

/// The counter that counts nothing.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct NoWork;

impl WorkCounter for NoWork {
    const COUNTS: bool = false;
    #[inline(always)]
    fn record(&mut self, _s: &Solve) {}
}

impl WorkCounter for SolveWork {
    const COUNTS: bool = true;
    fn record(&mut self, s: &Solve) {
        self.solves += 1;
        self.iterations += s.iterations as u64;
        self.sub_steps += s.sub_steps as u64;
        // a solve that stops at its initial residual evaluates no slope (and no Langevin)
        if s.langevin > 0 {
            self.slopes += 1 + 4 * s.sub_steps as u64;
        }
        self.langevin += s.langevin as u64;
    }
}

/// Solves the material's operating point on `line`, starting from the committed state `from`.
pub(crate) fn solve_operating_point(
    material: &Material,
    from: MaterialPoint,
    line: &Line,
    tol: f64,
) -> Solve {
    solve_operating_point_counted(material, from, line, tol, &mut NoWork)
}

/// [`solve_operating_point`], reporting the work of a Jiles–Atherton solve to `work`.
#[inline]
pub(crate) fn solve_operating_point_counted<W: WorkCounter>(
    material: &Material,
    from: MaterialPoint,
    line: &Line,
    tol: f64,
    work: &mut W,
) -> Solve {
    match material {
        Material::Linear { mu_r } => {
            // w_h H + w_m (mu_r - 1) H = t
            let h = line.t / (line.w_h + line.w_m * (mu_r - 1.0));
            Solve {
                point: MaterialPoint {
                    h,
                    m: (mu_r - 1.0) * h,
                },
                converged: true,
                by_bracket: false,
                iterations: 0,
                sub_steps: 0,
                langevin: 0,
            }
        }
        Material::JilesAtherton(ja) => {
            let s = solve_ja::<W>(ja, from, line, tol);
            work.record(&s);
            s
        }
    }
}

#[inline]
fn scale(line: &Line, h: f64, m: f64) -> f64 {
    line.t.abs() + line.w_h * h.abs() + line.w_m * m.abs()
}

/// The safeguarded Newton solve of the module doc for Jiles–Atherton material. The
/// anhysteretic values at `H_eff0` are evaluated once and shared by every trial. `W` only says
/// whether the work counts in [`Solve`] are kept.
#[inline]
pub(crate) fn solve_ja<W: WorkCounter>(
    ja: &JilesAtherton,
    from: MaterialPoint,
    line: &Line,
    tol: f64,
) -> Solve {
    let h_eff0 = from.h + ja.alpha * from.m;
    let r0 = line.w_h * from.h + line.w_m * from.m - line.t;
    let mut out = Solve {
        point: from,
        converged: true,
        by_bracket: false,
        iterations: 0,
        sub_steps: 0,
        langevin: 0,
    };
    if r0.abs() <= tol * scale(line, from.h, from.m) {
        return out;
    }
    let (mut lo, mut hi) = bracket(ja, line);
    if r0 < 0.0 {
        lo = lo.max(h_eff0);
    } else {
        hi = hi.min(h_eff0);
    }
    let delta0 = if r0 < 0.0 { 1.0 } else { -1.0 };
    let an0 = ja.anhysteretic(h_eff0);
    if W::COUNTS {
        out.langevin += 1;
    }
    let x0 = ja.slope(an0, from.m, delta0);
    // dR/dH_eff = w_h dH/dH_eff + w_m dM/dH_eff = w_h (1 - alpha X) + w_m X
    let mut dr = line.w_h * (1.0 - ja.alpha * x0) + line.w_m * x0;
    let (mut x, mut r) = (h_eff0, r0);
    let mut best_abs_r = r0.abs();
    for it in 1..=MAX_SOLVE_ITERATIONS {
        let mut xn = x - r / dr;
        if !(xn > lo && xn < hi) {
            xn = 0.5 * (lo + hi);
        }
        x = xn;
        let (m, slope, n_sub) = ja.integrate(h_eff0, an0, from.m, x, delta0);
        if W::COUNTS {
            out.sub_steps += n_sub;
            // k1 reuses an0 or the previous k4's; k2/k3 share one, k4 one
            out.langevin += 2 * n_sub;
        }
        let h = x - ja.alpha * m;
        r = line.w_h * h + line.w_m * m - line.t;
        dr = line.w_h * (1.0 - ja.alpha * slope) + line.w_m * slope;
        out.iterations = it;
        if r.abs() < best_abs_r {
            best_abs_r = r.abs();
            out.point = MaterialPoint { h, m };
        }
        if r.abs() <= tol * scale(line, h, m) {
            out.point = MaterialPoint { h, m };
            return out;
        }
        if r < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        if hi - lo <= 4.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            out.by_bracket = true;
            return out;
        }
    }
    out.converged = false;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::electromagnet::Electromagnet;
    use crate::util::SplitMix64;

    fn residual(line: &Line, p: &MaterialPoint) -> f64 {
        line.w_h * p.h + line.w_m * p.m - line.t
    }

    /// MODEL.md §4: the load-line solve meets its stopping rule for random reachable states,
    /// currents (zero included) and gaps.
    #[test]
    fn load_line_solve_meets_stopping_rule_on_random_walks() {
        let mut rng = SplitMix64::from_time();
        println!("seed {}", rng.seed());
        let em = Electromagnet::default();
        let mat = Material::JilesAtherton(JilesAtherton::default());
        let (mut worst, mut solves, mut iters) = (0.0f64, 0, 0u64);
        let (mut bracket_stops, mut worst_bracket) = (0u32, 0.0f64);
        for _walk in 0..40 {
            let mut state = MaterialPoint::default();
            for k in 0..200 {
                let i = match k % 7 {
                    0 => 0.0,
                    1 => 10.0,
                    _ => rng.uniform(0.0, 10.0),
                };
                let g = rng.uniform(0.05e-3, 1.6e-3);
                let line = em.load_line(g, i);
                let s = solve_operating_point(&mat, state, &line, SOLVE_TOL_F64);
                let rel = residual(&line, &s.point).abs()
                    / scale(&line, s.point.h, s.point.m).max(1e-300);
                assert!(s.converged, "unconverged: i={i} g={g} from {state:?}");
                if s.by_bracket {
                    bracket_stops += 1;
                    worst_bracket = worst_bracket.max(rel);
                } else {
                    worst = worst.max(rel);
                }
                solves += 1;
                iters += s.iterations as u64;
                state = s.point;
            }
        }
        println!(
            "{solves} solves: worst relative residual {worst:.3e} (tol 1e-12), mean iterations {:.2}; {bracket_stops} stopped on a 4-ulp bracket (worst residual there {worst_bracket:.3e}, at a sub-step-count jump)",
            iters as f64 / solves as f64
        );
        assert!(worst <= SOLVE_TOL_F64, "worst relative residual {worst:e}");
        assert!(
            bracket_stops as f64 <= 0.01 * solves as f64,
            "{bracket_stops} bracket stops"
        );
        assert!(
            worst_bracket <= 1e-6,
            "bracket stop residual {worst_bracket:e}"
        );
    }

    /// MODEL.md §4-5: with JA material (rate independent), many small current steps in one
    /// direction land where one large step does.
    #[test]
    fn small_current_steps_land_where_one_large_step_does() {
        let em = Electromagnet::default();
        let mat = Material::JilesAtherton(JilesAtherton::default());
        let g = em.g0_m;
        let mut rng = SplitMix64::from_time();
        println!("seed {}", rng.seed());
        let mut worst = 0.0f64;
        for _ in 0..20 {
            // a reachable start: some history
            let mut start = MaterialPoint::default();
            for _ in 0..3 {
                start = solve_operating_point(
                    &mat,
                    start,
                    &em.load_line(g, rng.uniform(0.0, 10.0)),
                    SOLVE_TOL_F64,
                )
                .point;
            }
            let i_from = {
                // the current whose load line passes through `start`
                (start.h * (1.0 + em.l_r_m / (2.0 * g)) + start.m) * 2.0 * g / em.turns
            };
            let i_to = if i_from < 5.0 {
                i_from + rng.uniform(1.0, 5.0)
            } else {
                i_from - rng.uniform(1.0, 5.0)
            };
            let one =
                solve_operating_point(&mat, start, &em.load_line(g, i_to), SOLVE_TOL_F64).point;
            let mut many = start;
            let n = 200;
            for j in 1..=n {
                let i = i_from + (i_to - i_from) * j as f64 / n as f64;
                many = solve_operating_point(&mat, many, &em.load_line(g, i), SOLVE_TOL_F64).point;
            }
            let rel = (one.b() - many.b()).abs() / one.b().abs().max(1e-3);
            worst = worst.max(rel);
        }
        // The one large step and the 200 small ones integrate M over different RK4 sub-steps
        // (n_sub = ceil(|dH_eff| / 200 A/m), MODEL.md §4), so they agree to the integrator's
        // accuracy, not to the solve tolerance: measured over 150 seeds, up to 2.7e-6. A rate
        // dependence (a bug) would be orders of magnitude larger.
        println!("worst relative B difference, one step vs 200 steps: {worst:.3e} (bound 1e-5)");
        assert!(worst <= 1e-5);
    }

    /// Eq. (17) with B = mu0 mu_r H: H = (N i / 2g) / (mu_r + lambda), closed form.
    #[test]
    fn linear_material_solve_equals_closed_form() {
        let em = Electromagnet::default();
        let mut rng = SplitMix64::from_time();
        println!("seed {}", rng.seed());
        let mut worst = 0.0f64;
        for _ in 0..1000 {
            let (i, g, mu_r) = (
                rng.uniform(0.0, 10.0),
                rng.uniform(0.1e-3, 1.6e-3),
                rng.uniform(1.0, 5000.0),
            );
            let s = solve_operating_point(
                &Material::Linear { mu_r },
                MaterialPoint::default(),
                &em.load_line(g, i),
                SOLVE_TOL_F64,
            );
            let lambda = em.l_r_m / (2.0 * g);
            let b_closed = MU0 * mu_r * (em.turns * i / (2.0 * g)) / (mu_r + lambda);
            let rel = if b_closed == 0.0 {
                s.point.b().abs()
            } else {
                ((s.point.b() - b_closed) / b_closed).abs()
            };
            worst = worst.max(rel);
        }
        println!(
            "linear material: worst relative B error vs closed form {worst:.3e} (bound 1e-14)"
        );
        assert!(worst <= 1e-14);
    }
}

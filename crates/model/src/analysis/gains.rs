//! The small-signal bearing gains of one axis ([`small_signal_gains`]): for linear material the
//! closed form in `mu_r` at the bias point; for Jiles–Atherton material the chord slopes of the
//! axis force about the bias state (the bias current applied from the virgin state at the
//! nominal gap, each magnet solved from there in its own direction with the current perturbed
//! by [`JA_DELTA_I_A`] and the gap by [`JA_DELTA_S_M`]). Read by the linear model's ideal loop
//! (`linear.rs`), the chain's and the controller's extended model (`linear_chain.rs`,
//! `linear_controls.rs`) and the preparation of a case (`controls.rs`); it names only the
//! case and the material, so all of them take it from below.

use crate::case::Case;
use crate::physics::material::{
    JilesAtherton, MU0, Material, MaterialPoint, NoWork, SOLVE_TOL_F64, solve_ja,
};

/// `linearised_at` of linear material: the closed form in `mu_r`.
pub const AT_MU_R: &str = "mu_r";
/// `linearised_at` of Jiles–Atherton material: chords about the bias state from virgin.
pub const AT_JA_BIAS: &str = "ja_bias";

/// Small-signal bearing gains of one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Force/current gain `k_i` (N/A).
    pub k_i: f64,
    /// Negative stiffness `k_x` (N/m).
    pub k_x: f64,
    /// Where they were taken: [`AT_MU_R`] or [`AT_JA_BIAS`].
    pub linearised_at: &'static str,
}

/// Current perturbation of the Jiles–Atherton small-signal chord (A).
pub(crate) const JA_DELTA_I_A: f64 = 0.01;
/// Gap perturbation of the Jiles–Atherton small-signal chord (m).
pub(crate) const JA_DELTA_S_M: f64 = 1e-6;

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

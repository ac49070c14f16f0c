//! What the controller elements of MODEL.md §3c need from the linear analysis before a run:
//! [`prepare`] fills the parts of [`crate::physics::control::ControlElements`] that
//! [`crate::case::CaseParams::resolve`] cannot (the case layer sits below the analysis).
//!
//! ```text
//! cross-feedback (kappa != 0):  cross_k_i_n_per_a = k_i of small_signal_gains(case)
//!     (closed form for linear material, chords about the bias state for JA), so that the
//!     tilt current kappa Omega I_p delta_dot / (2 b^2 k_i) cancels kappa times the
//!     gyroscopic moment Omega I_p (2 delta_dot / (2 b)) of the tilt mode
//! notch_phase_deg = "auto" (notch on):  notch_phase_rad = arg of the loops' S(j Omega)
//!     without the notch at the case's speed (linear_controls::notch_auto_phase_rad)
//! ```
//!
//! Every path that runs a case calls [`prepare`] right after `resolve()`; a case with
//! kappa != 0 that was not prepared is refused by the step's setup
//! ([`crate::physics::control::ControlElements::check_prepared`]), never divided by 0.

use crate::analysis::gains::small_signal_gains;
use crate::analysis::linear_controls::notch_auto_phase_rad;
use crate::case::Case;
use crate::error::Error;
use crate::physics::control::NotchPhase;

/// Fills `case.control`'s derived parts from the linear analysis of `case`: the
/// cross-feedback's `k_i` (only when `cross_feedback != 0`; otherwise the case is left
/// untouched, so a PD case is the same value before and after). An error when the bias state
/// gives no usable current gain (`k_i` not finite and > 0), or the cross-feedback gain is
/// beyond [`MAX_CROSS_GAIN_AS_PER_M`]. An "auto" notch phase gets its value from
/// [`crate::analysis::linear_controls::notch_auto_phase_rad`].
pub fn prepare(case: &mut Case) -> Result<(), Error> {
    if case.control.cross_feedback != 0.0 {
        let k_i = small_signal_gains(case).k_i;
        if !k_i.is_finite() || k_i <= 0.0 {
            return Err(Error::param(
                "cross_feedback",
                crate::case::params::short(case.control.cross_feedback),
                format!(
                    "0 for this case: its bias state has no positive current gain k_i (here {k_i} N/A), which the cross-feedback divides by"
                ),
            ));
        }
        case.control.cross_k_i_n_per_a = k_i;
        let g = case
            .control
            .cross_gain(case.omega, case.rotor.ip_kgm2, case.rotor.b_m);
        if g.abs() > MAX_CROSS_GAIN_AS_PER_M {
            return Err(Error::param(
                "cross_feedback",
                crate::case::params::short(case.control.cross_feedback),
                format!(
                    "smaller for this case: its gain kappa Omega I_p / (2 b^2 k_i) is {} A s/m at {} rpm, beyond {} A s/m (100 times d_as_per_m's largest value; the f32 kernel must hold it)",
                    crate::case::params::short(g),
                    crate::case::params::short(case.rpm),
                    crate::case::params::short(MAX_CROSS_GAIN_AS_PER_M)
                ),
            ));
        }
    }
    if case.control.notch_phase == NotchPhase::Auto {
        case.control.notch_phase_rad = notch_auto_phase_rad(case);
    }
    Ok(())
}

/// Largest cross-feedback gain `|kappa Omega I_p / (2 b^2 k_i)|` a case may have (A s/m):
/// 100 times `d_as_per_m`'s largest value, far inside f32.
pub const MAX_CROSS_GAIN_AS_PER_M: f64 = 1e9;

/// `p.resolve()` then [`prepare`]: the case as a run needs it.
pub fn resolve_to_run(p: &crate::case::CaseParams) -> Result<Case, Error> {
    let mut c = p.resolve()?;
    prepare(&mut c)?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{CaseParams, MaterialKind, Scenario};

    /// A case with kappa != 0 gets the linear analysis's k_i (linear material: the closed
    /// form 2 k_i = ... of the bearing gains); a PD case is untouched; an unprepared case with
    /// kappa != 0 is refused by `check_prepared`.
    #[test]
    fn prepare_fills_k_i_only_with_cross_feedback() {
        let mut p = CaseParams::new(Scenario::Unbalance);
        p.material = MaterialKind::Linear;
        let mut pd = p.resolve().unwrap();
        let before = pd.clone();
        prepare(&mut pd).unwrap();
        assert_eq!(pd, before);
        assert!(pd.control.check_prepared().is_ok());
        p.cross_feedback = 1.0;
        let mut c = p.resolve().unwrap();
        let e = c.control.check_prepared().unwrap_err().to_string();
        println!("unprepared: {e}");
        assert!(e.contains("cross_feedback"), "{e}");
        prepare(&mut c).unwrap();
        let want = small_signal_gains(&c).k_i;
        println!(
            "k_i prepared {} N/A, linear analysis {want} N/A",
            c.control.cross_k_i_n_per_a
        );
        assert_eq!(c.control.cross_k_i_n_per_a, want);
        assert!(want > 0.0);
        c.control.check_prepared().unwrap();
    }
}

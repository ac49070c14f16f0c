//! Controller elements beyond PD (MODEL.md §3c; beyond the paper). Each element is off by
//! default; with every element off the controller is the PD law of §3 bit for bit (the step
//! skips an element that is off rather than computing it with neutral numbers).
//!
//! The controller input of a loop is `s_c`: the sensor value as the chain of §3b delivers it
//! (filtered, delayed). Per loop or per mode:
//!
//! ```text
//! integral action (gain I):     w' = s_c,   i_c = -(P s_c + D (s_c - z)/tau_d + I w)
//!     anti-windup: w' = 0 over a step in which a coil of the loop was clamped at i_sat
//!     and s_c i_c < 0 (conditional integration)
//! modal gains (P_t, D_t):       sigma = (s_A + s_B)/2 with (P, D), delta = (s_B - s_A)/2 with
//!     (P_t, D_t), each with its own filter state; i_c,A = i_sigma - i_delta,
//!     i_c,B = i_sigma + i_delta
//! cross-feedback (kappa):       i_delta,x += +kappa Omega I_p delta_dot_y / (2 b^2 k_i)
//!                               i_delta,y += -kappa Omega I_p delta_dot_x / (2 b^2 k_i)
//!     delta_dot through its own first-order filter (tau_x, default 1e-4 s), one per plane
//! synchronous rejection (eps, phi):   s_hat = a cos th + b sin th,  e = s_c - s_hat,
//!     [a', b'] = 2 eps R(phi) [e cos th, e sin th]; the controller sees e; inert at Omega = 0
//! ```
//!
//! Order: the notch forms `e` per loop; the channels are the loops of `e` or, with modal
//! gains, its modes `[sigma_x, delta_x, sigma_y, delta_y]` (filters `z` and integrators `w`
//! per channel); the cross-feedback acts on `delta` of `e`. The integrators start at 0 at
//! t = 0 (bias on) and are never reset during a run. Anti-windup is decided per channel at
//! stage (3) (a coil of the loop, or of the mode's plane, commanded to `i_sat`, i.e.
//! `i0 + |i_c| >= i_sat`, and `c i_k < 0`) and holds over the step's RK4 stages.

/// The phase `phi` of the synchronous-rejection estimator (MODEL.md §3c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NotchPhase {
    /// A fixed phase (degrees); default 0.
    Deg(f64),
    /// The phase of the loop's sensitivity `S(j Omega)` at the case's speed, from the linear
    /// model before the run.
    Auto,
}

/// Modal gains of the tilt (conical) mode `delta = (s_B - s_A)/2` (MODEL.md §3c).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltGains {
    /// Proportional gain `P_tilt` (A/m).
    pub p_a_per_m: f64,
    /// Derivative gain `D_tilt` (A s/m); its filter has the PD filter's `tau_d`.
    pub d_as_per_m: f64,
}

/// The controller elements beyond PD of one case (MODEL.md §3c); [`Default`] is every element
/// off, the PD law of §3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlElements {
    /// Integral gain `I` (A/(m s)); default 0 (off).
    pub i_gain_a_per_m_s: f64,
    /// Modal gains of the tilt mode; default `None` (decentralised loops of §3).
    pub tilt: Option<TiltGains>,
    /// Cross-feedback gain `kappa` (-); default 0 (off).
    pub cross_feedback: f64,
    /// Time constant of the cross-feedback's derivative filter (s); default 1e-4.
    pub cross_feedback_tau_s: f64,
    /// Small-signal current gain `k_i` (N/A) at the bias state that scales the cross-feedback,
    /// resolved per case (JA or linear material, the linear analysis's `k_i`); 0 when the
    /// cross-feedback is off.
    pub cross_k_i_n_per_a: f64,
    /// Synchronous-rejection gain `epsilon` (1/s); default 0 (off).
    pub notch_gain_per_s: f64,
    /// Synchronous-rejection phase as set; default `Deg(0)`.
    pub notch_phase: NotchPhase,
    /// The phase the step uses (rad): `Deg` converted, or `Auto` resolved per case.
    pub notch_phase_rad: f64,
    /// Conditional-integration anti-windup on (default `true`; no parameter: `false` only
    /// where a test shows what the rule prevents; the GPU path refuses `false`).
    pub anti_windup: bool,
}

/// Default time constant of the cross-feedback's derivative filter (s), MODEL.md §3c.
pub const DEFAULT_CROSS_FEEDBACK_TAU_S: f64 = 1e-4;

impl Default for ControlElements {
    fn default() -> Self {
        ControlElements {
            i_gain_a_per_m_s: 0.0,
            tilt: None,
            cross_feedback: 0.0,
            cross_feedback_tau_s: DEFAULT_CROSS_FEEDBACK_TAU_S,
            cross_k_i_n_per_a: 0.0,
            notch_gain_per_s: 0.0,
            notch_phase: NotchPhase::Deg(0.0),
            notch_phase_rad: 0.0,
            anti_windup: true,
        }
    }
}

impl ControlElements {
    /// `Ok` unless the cross-feedback is on and its `k_i` was never filled in by
    /// [`crate::analysis::controls::prepare`] (a case built to run skipped it): an error
    /// rather than a division by 0.
    pub fn check_prepared(&self) -> Result<(), crate::error::Error> {
        let prepared = self.cross_k_i_n_per_a.is_finite() && self.cross_k_i_n_per_a > 0.0;
        if self.cross_feedback != 0.0 && !prepared {
            return Err(crate::error::Error::Input(format!(
                "cross_feedback = {}: the case's current gain k_i was not prepared (call model::analysis::controls::prepare after resolve; a bug of the caller)",
                crate::util::short(self.cross_feedback)
            )));
        }
        Ok(())
    }

    /// Whether every element is off (the PD law of §3 exactly).
    pub fn is_pd(&self) -> bool {
        self.i_gain_a_per_m_s == 0.0
            && self.tilt.is_none()
            && self.cross_feedback == 0.0
            && self.notch_gain_per_s == 0.0
    }
}

/// What the controller of one case computes from its inputs at stage (3) or at an RK4 stage
/// (MODEL.md §3c): the channel values the filters and integrators see. A channel is a loop
/// `[x_A, x_B, y_A, y_B]` of the decentralised law, or a mode `[sigma_x, delta_x, sigma_y,
/// delta_y]` with modal gains (the filter states `z` and integrators `w` follow the channels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channels {
    /// Channel inputs (m): the loops' `e`, or the modes `sigma = (e_A + e_B)/2`,
    /// `delta = (e_B - e_A)/2` of each plane.
    pub c: [f64; 4],
    /// The tilt coordinate `delta = (e_B - e_A)/2` of the planes x, y (m), for the
    /// cross-feedback (0 when it is off).
    pub delta: [f64; 2],
}

impl ControlElements {
    /// Whether the synchronous rejection acts: `epsilon > 0` and the rotor spins.
    #[inline]
    pub fn notch_on(&self, omega: f64) -> bool {
        self.notch_gain_per_s > 0.0 && omega > 0.0
    }

    /// The controller's loop inputs `e = s_c - (a cos th + b sin th)` (the notch on), or `s_c`.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn loop_inputs(
        &self,
        s_c: &[f64; 4],
        na: &[f64; 4],
        nb: &[f64; 4],
        cs: (f64, f64),
        notch: bool,
    ) -> [f64; 4] {
        if !notch {
            return *s_c;
        }
        let mut e = [0.0; 4];
        for j in 0..4 {
            e[j] = s_c[j] - (na[j] * cs.0 + nb[j] * cs.1);
        }
        e
    }

    /// The estimator rates `[a', b'] = 2 epsilon R(phi) [e cos th, e sin th]` of one loop,
    /// `phi_cs` = `(cos phi, sin phi)`.
    #[inline]
    pub(crate) fn notch_rates(&self, e: f64, cs: (f64, f64), phi_cs: (f64, f64)) -> (f64, f64) {
        let k = 2.0 * self.notch_gain_per_s;
        let (u, v) = (e * cs.0, e * cs.1);
        let (cp, sp) = phi_cs;
        (k * (cp * u - sp * v), k * (sp * u + cp * v))
    }

    /// The channels of loop inputs `e`: the loops themselves, or with modal gains the modes of
    /// each plane; the planes' tilt coordinates when the cross-feedback is on.
    #[inline]
    pub(crate) fn channels(&self, e: &[f64; 4]) -> Channels {
        let delta = if self.cross_feedback != 0.0 || self.tilt.is_some() {
            [0.5 * (e[1] - e[0]), 0.5 * (e[3] - e[2])]
        } else {
            [0.0; 2]
        };
        let c = if self.tilt.is_some() {
            [0.5 * (e[0] + e[1]), delta[0], 0.5 * (e[2] + e[3]), delta[1]]
        } else {
            *e
        };
        Channels { c, delta }
    }

    /// The cross-feedback's gain `kappa Omega I_p / (2 b^2 k_i)` (A s/m) at speed `omega`.
    #[inline]
    pub fn cross_gain(&self, omega: f64, ip_kgm2: f64, b_m: f64) -> f64 {
        self.cross_feedback * omega * ip_kgm2 / (2.0 * b_m * b_m * self.cross_k_i_n_per_a)
    }
}

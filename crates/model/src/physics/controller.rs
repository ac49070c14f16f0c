//! PD control with a filtered derivative and ideal current amplifiers (Tables 3 and 5,
//! MODEL.md §3).
//!
//! One loop per bearing axis (x_A, x_B, y_A, y_B), input the sensor displacement `s`:
//!
//! ```text
//! C(s) = P + D s / (1 + tau_d s)              (Table 5 as corrected by MODEL.md §3)
//! z' = (s - z) / tau_d,   i_c = -(P s + D (s - z) / tau_d)
//! i_plus = clamp(i0 + i_c, 0, i_sat),  i_minus = clamp(i0 - i_c, 0, i_sat)
//! ```
//!
//! `i_sat` is the amplifier limit (a clamp); `i_max` = 5 A is the continuous rating, a reported
//! criterion only.

/// PD gains, bias and amplifier limit. Defaults are the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdController {
    /// Proportional gain `P` (A/m); default 12039.
    pub p_a_per_m: f64,
    /// Derivative gain `D` (A s/m); default 111.
    pub d_as_per_m: f64,
    /// Derivative filter time constant `tau_d` (s); default 3.3e-3.
    pub tau_d_s: f64,
    /// Bias current `i0` (A); default 2.5.
    pub i0_a: f64,
    /// Amplifier saturation `i_sat` (A); default 10.
    pub i_sat_a: f64,
}

/// Continuous current rating `i_max` (A), Table 3: a reported criterion, not a clamp.
pub const I_MAX_CONTINUOUS_A: f64 = 5.0;

impl Default for PdController {
    fn default() -> Self {
        PdController {
            p_a_per_m: 12039.0,
            d_as_per_m: 111.0,
            tau_d_s: 3.3e-3,
            i0_a: 2.5,
            i_sat_a: 10.0,
        }
    }
}

impl PdController {
    /// Control current `i_c` (A) from displacement `s` (m) and filter state `z` (m).
    #[inline]
    pub(crate) fn control_current(&self, s: f64, z: f64) -> f64 {
        -(self.p_a_per_m * s + self.d_as_per_m * (s - z) / self.tau_d_s)
    }

    /// Coil currents `(i_plus, i_minus)` (A) of differential driving, clamped to `[0, i_sat]`.
    #[inline]
    pub(crate) fn coil_currents(&self, i_c: f64) -> (f64, f64) {
        (
            (self.i0_a + i_c).clamp(0.0, self.i_sat_a),
            (self.i0_a - i_c).clamp(0.0, self.i_sat_a),
        )
    }

    /// Filter state derivative `z' = (s - z) / tau_d` (m/s).
    #[inline]
    pub(crate) fn filter_rate(&self, s: f64, z: f64) -> f64 {
        (s - z) / self.tau_d_s
    }
}

//! The small-signal bearing gains of one axis: computed by the linear analysis (`linear.rs`,
//! `small_signal_gains`) and read by its ideal loop and by the chain's extended model
//! (`linear_chain.rs`). Imports nothing, so both take it from below.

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

//! Command-line flags for one case (shared by `simulate` and `linear`). Every flag left out
//! keeps the MODEL.md default; validation happens in [`crate::case::CaseParams::resolve`].

use crate::case::{CaseParams, MaterialKind, Scenario};
use crate::error::Error;

/// Flags that set one case's parameters.
#[derive(Debug, Clone, clap::Args)]
pub struct CaseArgs {
    /// Scenario: step (force step at standstill) or unbalance (spinning rotor).
    #[arg(long, default_value = "step")]
    pub scenario: String,
    /// Rotor material: ja (Jiles-Atherton) or linear.
    #[arg(long, default_value = "ja")]
    pub material: String,
    /// Relative permeability of linear material (-).
    #[arg(long, value_name = "MU_R", allow_hyphen_values = true)]
    pub mu_r: Option<f64>,
    /// Step force at the centre of mass (N); default 100.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub force: Option<f64>,
    /// Time of the force step (s); default 0.010.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub t_step: Option<f64>,
    /// Spin speed (rpm); default 0 (step) or 18,000 / the rotor's maximum speed (unbalance).
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub rpm: Option<f64>,
    /// Radius ratio r_i/r_o in (0, 1); when set, h comes from eq. (8) unless --height.
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// Flywheel height (m); default 0.600 (paper rotor).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub height: Option<f64>,
    /// Ring elements per bearing (multiple of 4, up to 64); default 4.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub n_cells: Option<u32>,
    /// Simulated time (s); default 0.4 (step) or 0.5 (unbalance).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Time step (s); default 1e-5.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Proportional gain (A/m); default 12039.
    #[arg(long, value_name = "A_PER_M", allow_hyphen_values = true)]
    pub p: Option<f64>,
    /// Derivative gain (A s/m); default 111.
    #[arg(long, value_name = "AS_PER_M", allow_hyphen_values = true)]
    pub d: Option<f64>,
    /// Derivative filter time constant (s); default 3.3e-3.
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub tau_d: Option<f64>,
    /// Bias current (A); default 2.5.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub i0: Option<f64>,
    /// Amplifier saturation current (A); default 10.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub i_sat: Option<f64>,
    /// Touchdown clearance (m); default g0 - 10e-6.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub clearance: Option<f64>,
    /// Unbalance multiplier (-); default 1.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub unbalance_scale: Option<f64>,
    /// ISO 1940 balance grade (mm/s); default 6.3.
    #[arg(long, value_name = "MM_S", allow_hyphen_values = true)]
    pub balance_grade: Option<f64>,
    /// Nominal air gap (m); default 0.8e-3.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub g0: Option<f64>,
    /// Turns per electromagnet (-); default 174.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub turns: Option<f64>,
}

impl CaseArgs {
    /// The case parameters these flags describe (not yet validated).
    pub fn params(&self) -> Result<CaseParams, Error> {
        let mut p = CaseParams::new(Scenario::parse(&self.scenario)?);
        p.material = MaterialKind::parse(&self.material)?;
        macro_rules! set {
            ($($flag:ident => $field:ident),*) => { $(if let Some(v) = self.$flag { p.$field = v; })* };
        }
        set!(mu_r => mu_r, force => force_n, t_step => t_step_s, n_cells => n_cells, dt => dt_s,
             p => p_a_per_m, d => d_as_per_m, tau_d => tau_d_s, i0 => i0_a, i_sat => i_sat_a,
             unbalance_scale => unbalance_scale, balance_grade => balance_grade_mm_s,
             g0 => g0_m, turns => turns);
        p.rpm = self.rpm;
        p.beta = self.beta;
        p.height_m = self.height;
        p.clearance_m = self.clearance;
        p.t_end_s = self.t_end;
        Ok(p)
    }
}

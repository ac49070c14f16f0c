//! The one metric table [`METRICS`]: per metric of MODEL.md §8 its name (the `cases.csv` column
//! and the map-file column), unit, doc line (docs/FORMATS.md), picture label, the scenarios
//! that define it, its `sweep --check` bar and how it is read from the finished [`Metrics`].
//!
//! `cases.csv`, the map files, `simulate`'s output, docs/FORMATS.md, `sweep --check`, the
//! numeric-column list of the pictures and their axis labels all read this table, so adding a
//! metric is one row here (at the END, see [`METRIC_BLOCK`]), its field in [`Metrics`] set by
//! [`super::finish`], and the accumulator of both twins.

use crate::case::Scenario;
use crate::metrics::record::Metrics;

/// How a metric is read from the finished [`Metrics`], and so how `cases.csv` writes it.
#[derive(Debug, Clone, Copy)]
pub enum Read {
    /// A real number: shortest round-trip form, `NaN` where not defined.
    Real(fn(&Metrics) -> f64),
    /// A whole count.
    Count(fn(&Metrics) -> u32),
    /// `true` or `false`: not a number (no picture shades or plots it).
    Flag(fn(&Metrics) -> bool),
}

/// The scenarios in which a metric is defined; in the others [`super::finish`] makes it NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defined {
    /// Every scenario.
    Always,
    /// These scenarios only.
    In(&'static [Scenario]),
}

impl Defined {
    /// Whether the metric is defined in scenario `s`.
    pub fn holds(&self, s: Scenario) -> bool {
        match self {
            Defined::Always => true,
            Defined::In(list) => list.contains(&s),
        }
    }
}

/// One metric.
#[derive(Debug, Clone, Copy)]
pub struct MetricSpec {
    /// The `cases.csv` column (and the [`Metrics`] field).
    pub name: &'static str,
    /// Unit as docs/FORMATS.md shows it (`-` for none).
    pub unit: &'static str,
    /// Meaning, one line of docs/FORMATS.md.
    pub doc: &'static str,
    /// Picture label with the shown unit, and the factor from the `cases.csv` value to the
    /// shown one (lengths in mm, times in ms).
    pub label: (&'static str, f64),
    /// The scenarios that define it.
    pub defined: Defined,
    /// `sweep --check` with f32: the absolute difference (in the metric's unit) that passes
    /// beside 2e-3 relative (docs/VALIDATION.md); `None`: not compared.
    pub check_abs: Option<f64>,
    /// How it is read.
    pub read: Read,
}

impl MetricSpec {
    /// Its value in `m` as a number (a flag as 0 or 1).
    pub fn number(&self, m: &Metrics) -> f64 {
        match self.read {
            Read::Real(f) => f(m),
            Read::Count(f) => f(m) as f64,
            Read::Flag(f) => f(m) as u8 as f64,
        }
    }

    /// Its value in `m` as `cases.csv` writes it.
    pub fn text(&self, m: &Metrics) -> String {
        match self.read {
            Read::Real(f) => crate::util::fmt_f64(f(m)),
            Read::Count(f) => f(m).to_string(),
            Read::Flag(f) => f(m).to_string(),
        }
    }

    /// Whether it holds a number (a picture may shade or plot it).
    pub fn is_numeric(&self) -> bool {
        !matches!(self.read, Read::Flag(_))
    }
}

/// The step scenario only (the settling measures of a force step).
const STEP_ONLY: Defined = Defined::In(&[Scenario::Step]);

/// The backup-bearing metrics (MODEL.md §11): defined in the failure scenario, which always
/// has backup bearings; a step or unbalance case with `backup = true` has them too (NaN in the
/// cases without).
const BACKUP: Defined = Defined::In(&[Scenario::Failure]);

/// Every metric, in `cases.csv` order (after `outcome`; rows from [`METRIC_BLOCK`] on come
/// after every other column of a plain sweep).
pub const METRICS: &[MetricSpec] = &[
    MetricSpec {
        name: "peak_x_a_m",
        unit: "m",
        doc: "max |x_A|",
        label: ("peak x_A (mm)", 1e3),
        defined: Defined::Always,
        check_abs: Some(2e-8),
        read: Read::Real(|m| m.peak_x_a_m),
    },
    MetricSpec {
        name: "final_x_a_m",
        unit: "m",
        doc: "Mean of x_A over the final steps (n >= ceil(0.8 N))",
        label: ("final x_A (mm)", 1e3),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Real(|m| m.final_x_a_m),
    },
    MetricSpec {
        name: "peak_orbit_a_m",
        unit: "m",
        doc: "max orbit radius sqrt(x^2 + y^2) at bearing A",
        label: ("peak orbit A (mm)", 1e3),
        defined: Defined::Always,
        check_abs: Some(2e-8),
        read: Read::Real(|m| m.peak_orbit_a_m),
    },
    MetricSpec {
        name: "peak_orbit_b_m",
        unit: "m",
        doc: "max orbit radius at bearing B",
        label: ("peak orbit B (mm)", 1e3),
        defined: Defined::Always,
        check_abs: Some(2e-8),
        read: Read::Real(|m| m.peak_orbit_b_m),
    },
    MetricSpec {
        name: "final_orbit_a_m",
        unit: "m",
        doc: "max orbit radius at A over the final steps",
        label: ("final orbit A (mm)", 1e3),
        defined: Defined::Always,
        check_abs: Some(2e-8),
        read: Read::Real(|m| m.final_orbit_a_m),
    },
    MetricSpec {
        name: "final_orbit_b_m",
        unit: "m",
        doc: "max orbit radius at B over the final steps",
        label: ("final orbit B (mm)", 1e3),
        defined: Defined::Always,
        check_abs: Some(2e-8),
        read: Read::Real(|m| m.final_orbit_b_m),
    },
    MetricSpec {
        name: "max_current_a",
        unit: "A",
        doc: "Largest coil current",
        label: ("max coil current (A)", 1.0),
        defined: Defined::Always,
        check_abs: Some(2e-4),
        read: Read::Real(|m| m.max_current_a),
    },
    MetricSpec {
        name: "saturated",
        unit: "-",
        doc: "`true` when any coil command was clamped at i_sat_a (stage 3, before the amplifiers: with an amplifier lag the current only approaches i_sat_a; MODEL.md §8)",
        label: ("saturated", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Flag(|m| m.saturated),
    },
    MetricSpec {
        name: "saturated_fraction",
        unit: "-",
        doc: "Fraction of steps with any coil current at i_sat_a",
        label: ("saturated_fraction", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Real(|m| m.saturated_fraction),
    },
    MetricSpec {
        name: "rms_control_current_a",
        unit: "A",
        doc: "RMS over steps and the four loops of the control current (i_plus - i_minus)/2",
        label: ("RMS control current (A)", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Real(|m| m.rms_control_current_a),
    },
    MetricSpec {
        name: "settling_time_s",
        unit: "s",
        doc: "Step scenario: time of the last step with |x_A - final_x_a_m| > max(5e-6 m, 0.02 |final_x_a_m|), minus t_step_s (0 if none); NaN otherwise",
        label: ("settling time (ms)", 1e3),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.settling_time_s),
    },
    MetricSpec {
        name: "overshoot_ratio",
        unit: "-",
        doc: "Step scenario: (peak_x_a_m - |final_x_a_m|) / |final_x_a_m|; NaN otherwise",
        label: ("overshoot_ratio", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.overshoot_ratio),
    },
    MetricSpec {
        name: "solve_failures",
        unit: "-",
        doc: "Unconverged load-line solves (MODEL.md §4)",
        label: ("solve_failures", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Count(|m| m.solve_failures),
    },
    MetricSpec {
        name: "steps",
        unit: "-",
        doc: "Steps simulated (fewer than n_steps when the case stopped early)",
        label: ("steps", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Count(|m| m.steps),
    },
    MetricSpec {
        name: "fig13_total_force_n",
        unit: "N",
        doc: "Step scenario (Fig. 13, the steady state after the step): mean pull over the final steps of bearing A's x-axis magnet with the larger mean pull; NaN otherwise",
        label: ("fig13_total_force_n (N)", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.fig13_total_force_n),
    },
    MetricSpec {
        name: "fig13_residual_force_n",
        unit: "N",
        doc: "Step scenario (Fig. 13): that magnet's pull at its final material state with its coil current set to zero; NaN otherwise",
        label: ("fig13_residual_force_n (N)", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.fig13_residual_force_n),
    },
    MetricSpec {
        name: "fig13_current_force_n",
        unit: "N",
        doc: "Step scenario (Fig. 13): total minus residual; NaN otherwise",
        label: ("fig13_current_force_n (N)", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.fig13_current_force_n),
    },
    MetricSpec {
        name: "fig13_current_a",
        unit: "A",
        doc: "Step scenario (Fig. 13): that coil's mean current over the final steps; NaN otherwise",
        label: ("fig13_current_a (A)", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.fig13_current_a),
    },
    MetricSpec {
        name: "fig13_peak_current_a",
        unit: "A",
        doc: "Step scenario (Fig. 13): that coil's largest current in the run; NaN otherwise",
        label: ("fig13_peak_current_a (A)", 1.0),
        defined: STEP_ONLY,
        check_abs: None,
        read: Read::Real(|m| m.fig13_peak_current_a),
    },
    MetricSpec {
        name: "slew_limited_fraction",
        unit: "-",
        doc: "Fraction of steps with any coil at its slew limit dt v_dc_v / l_coil_h (MODEL.md §3b); 0 without a slew limit. Written after the shell columns",
        label: ("slew_limited_fraction", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Real(|m| m.slew_limited_fraction),
    },
    MetricSpec {
        name: "hysteresis_loss_w",
        unit: "W",
        doc: "Rotor hysteresis loss of both bearings over the final steps: 4 A_p l_r / n_cells times the sum of mu0 (H_old + H_new)/2 (M_new - M_old) over the solves, divided by their time (MODEL.md §12; the JA model's loss after its minor loops have ratcheted; no eddy currents, stator iron loss or windage)",
        label: ("hysteresis loss (W)", 1.0),
        defined: Defined::Always,
        check_abs: Some(2e-3),
        read: Read::Real(|m| m.hysteresis_loss_w),
    },
    MetricSpec {
        name: "copper_loss_w",
        unit: "W",
        doc: "Coil copper loss over the final steps: r_coil_ohm times the mean sum of the 8 coil currents squared (MODEL.md §12)",
        label: ("copper loss (W)", 1.0),
        defined: Defined::Always,
        check_abs: Some(2e-3),
        read: Read::Real(|m| m.copper_loss_w),
    },
    MetricSpec {
        name: "drag_torque_nm",
        unit: "N m",
        doc: "hysteresis_loss_w / Omega, an upper bound on the hysteretic drag torque (part of the work is paid by the supply through the control currents); 0 at standstill (MODEL.md §12)",
        label: ("drag torque (mN m)", 1e3),
        defined: Defined::Always,
        check_abs: Some(1e-6),
        read: Read::Real(|m| m.drag_torque_nm),
    },
    MetricSpec {
        name: "self_discharge_pct_per_h",
        unit: "%/h",
        doc: "Standby self-discharge 100 * 3600 (hysteresis_loss_w + copper_loss_w) / (I_p Omega^2 / 2); 0 at standstill (MODEL.md §12; bearing losses only: no windage)",
        label: ("self-discharge (%/h)", 1.0),
        defined: Defined::Always,
        check_abs: Some(1e-4),
        read: Read::Real(|m| m.self_discharge_pct_per_h),
    },
    MetricSpec {
        name: "cross_force_n",
        unit: "N",
        doc: "Mean over the final steps of bearing B's force along (-y_B, x_B)/r_B (positive drives forward whirl; MODEL.md §12)",
        label: ("cross force at B (N)", 1.0),
        defined: Defined::Always,
        check_abs: Some(2e-2),
        read: Read::Real(|m| m.cross_force_n),
    },
    MetricSpec {
        name: "contact_fraction",
        unit: "-",
        doc: "Backup bearings (MODEL.md §11; backup = true, every failure case): fraction of the steps run with contact in A or B; NaN without backup bearings",
        label: ("contact fraction (-)", 1.0),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.contact_fraction),
    },
    MetricSpec {
        name: "peak_contact_force_n",
        unit: "N",
        doc: "Backup bearings: largest normal contact force F_n of a plane; NaN without backup bearings",
        label: ("peak contact force (kN)", 1e-3),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.peak_contact_force_n),
    },
    MetricSpec {
        name: "max_penetration_m",
        unit: "m",
        doc: "Backup bearings: largest penetration r - backup_clearance_m of a plane; NaN without backup bearings",
        label: ("max penetration (µm)", 1e6),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.max_penetration_m),
    },
    MetricSpec {
        name: "whirl_ratio",
        unit: "-",
        doc: "Backup bearings: mean whirl angular velocity of the orbit at B over the last 20% of the steps run (to a pole touchdown), over Omega: near 0 resting or bouncing, > 0 forward whirl (bore), < 0 backward (journal); NaN without backup bearings or at rpm = 0",
        label: ("whirl ratio (-)", 1.0),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.whirl_ratio),
    },
    MetricSpec {
        name: "spin_loss_fraction",
        unit: "-",
        doc: "Backup bearings: friction's angular impulse sum(mu F_n R_b dt) over I_p Omega, the spin it would take (not applied: Omega stays constant; above 1e-2 that assumption is poor); NaN without backup bearings or at rpm = 0",
        label: ("spin loss fraction (-)", 1.0),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.spin_loss_fraction),
    },
    MetricSpec {
        name: "final_contact_fraction",
        unit: "-",
        doc: "Backup bearings: fraction of the final steps with contact; NaN without backup bearings",
        label: ("final contact fraction (-)", 1.0),
        defined: BACKUP,
        check_abs: None,
        read: Read::Real(|m| m.final_contact_fraction),
    },
    MetricSpec {
        name: "sync_force_n",
        unit: "N",
        doc: "Amplitude of the 1x (synchronous) bearing force over the final steps, the larger of bearings A and B: the semi-major axis of the ellipse of the final steps' 1x Fourier projection of (f_x, f_y) at the rotation angle (MODEL.md §3c); 0 at standstill",
        label: ("1x bearing force (N)", 1.0),
        defined: Defined::Always,
        check_abs: None,
        read: Read::Real(|m| m.sync_force_n),
    },
];

/// Number of metrics.
pub const N_METRICS: usize = METRICS.len();

/// Number of [`METRICS`] rows written right after `outcome` in `cases.csv`; later rows (from
/// issue 14 on) come after every other column of a plain sweep, so older columns keep their
/// positions.
pub const METRIC_BLOCK: usize = 19;
const _: () = assert!(
    METRIC_BLOCK <= N_METRICS,
    "METRIC_BLOCK lies inside the table"
);

/// Number of [`METRICS`] rows written before the late block: rows from here on (issues 24-26)
/// come after the late parameters ([`crate::case::params::LATE_BLOCK`]), after every other
/// column of a plain sweep.
pub const LATE_METRIC_BLOCK: usize = 20;
const _: () = assert!(
    METRIC_BLOCK <= LATE_METRIC_BLOCK && LATE_METRIC_BLOCK <= N_METRICS,
    "LATE_METRIC_BLOCK lies inside the table, after METRIC_BLOCK"
);

/// Names of the metric columns, in table order.
pub const METRIC_NAMES: [&str; N_METRICS] = {
    let mut out = [""; N_METRICS];
    let mut k = 0;
    while k < N_METRICS {
        out[k] = METRICS[k].name;
        k += 1;
    }
    out
};

/// Number of metrics with a `sweep --check` bar.
pub const N_CHECKED: usize = {
    let (mut n, mut k) = (0, 0);
    while k < N_METRICS {
        if METRICS[k].check_abs.is_some() {
            n += 1;
        }
        k += 1;
    }
    n
};

/// The metrics `sweep --check` compares (those with a [`MetricSpec::check_abs`]), in table
/// order.
pub const CHECKED_NAMES: [&str; N_CHECKED] = {
    let mut out = [""; N_CHECKED];
    let (mut n, mut k) = (0, 0);
    while k < N_METRICS {
        if METRICS[k].check_abs.is_some() {
            out[n] = METRICS[k].name;
            n += 1;
        }
        k += 1;
    }
    out
};

/// The row of metric `name`.
pub fn spec(name: &str) -> Option<&'static MetricSpec> {
    METRICS.iter().find(|m| m.name == name)
}

/// The metrics scenario `s` defines (the others are NaN in its cases), in table order.
pub fn defined_in(s: Scenario) -> impl Iterator<Item = &'static MetricSpec> {
    METRICS.iter().filter(move |m| m.defined.holds(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names are unique, units are what the name ends in, and the checked names are the
    /// rows with a bar.
    #[test]
    fn rows_are_consistent() {
        for (k, m) in METRICS.iter().enumerate() {
            assert_eq!(spec(m.name).map(|s| s.name), Some(m.name), "row {k}");
            assert!(
                METRICS[..k].iter().all(|o| o.name != m.name),
                "{} twice",
                m.name
            );
            assert!(!m.doc.is_empty() && !m.label.0.is_empty(), "{}", m.name);
            let suffix = match m.unit {
                "m" => Some("_m"),
                "s" => Some("_s"),
                "A" => Some("_a"),
                "N" => Some("_n"),
                _ => None,
            };
            if let Some(s) = suffix {
                assert!(m.name.ends_with(s), "{} in {}", m.name, m.unit);
            }
        }
        assert_eq!(
            CHECKED_NAMES.len(),
            METRICS.iter().filter(|m| m.check_abs.is_some()).count()
        );
    }
}

//! The `cases.csv` columns, built from (name, value) pairs so a new column group is one more
//! function here, not edits in many places.
//!
//! Order: `case_id`, `scenario`, every parameter of [`super::params::PARAMS`] as resolved for
//! the case (defaults filled in), the derived rotor and run numbers, then `outcome` and every
//! metric of [`METRIC_NAMES`]. No wall time: the file is reproducible byte for byte.

use super::params::PARAMS;
use crate::analysis::linear::{LINEAR_NAMES, LinearResult, missing_value};
use crate::case::{Case, CaseParams, Scenario};
use crate::metrics::{METRIC_NAMES, Metrics};
use crate::physics::flywheel::rad_s_to_rpm;
use crate::util::fmt_f64;

/// One row as (column, value) pairs.
pub type Fields = Vec<(&'static str, String)>;

/// The case columns: id, scenario, resolved parameters, derived values.
pub fn case_fields(id: u64, p: &CaseParams, c: &Case) -> Fields {
    let mut f: Fields = Vec::with_capacity(40);
    f.push(("case_id", id.to_string()));
    f.push(("scenario", c.scenario.name().to_string()));
    for spec in PARAMS {
        let v = match spec.name {
            "p_a_per_m" => fmt_f64(c.ctrl.p_a_per_m),
            "d_as_per_m" => fmt_f64(c.ctrl.d_as_per_m),
            "tau_d_s" => fmt_f64(c.ctrl.tau_d_s),
            "i0_a" => fmt_f64(c.ctrl.i0_a),
            "i_sat_a" => fmt_f64(c.ctrl.i_sat_a),
            "force_n" => fmt_f64(c.force_n),
            "t_step_s" => fmt_f64(c.t_step_s),
            "rpm" => fmt_f64(c.rpm),
            "unbalance_scale" => fmt_f64(c.unbalance_scale),
            "balance_grade_mm_s" => fmt_f64(p.balance_grade_mm_s),
            "beta" => fmt_f64(c.design.beta),
            "height_m" => fmt_f64(c.design.h_m),
            "material" => c.material_kind.name().to_string(),
            "mu_r" => fmt_f64(p.mu_r),
            "n_cells" => c.n_cells.to_string(),
            "clearance_m" => fmt_f64(c.clearance_m),
            "t_end_s" => fmt_f64(c.t_end_s),
            "dt_s" => fmt_f64(c.dt_s),
            "g0_m" => fmt_f64(c.magnet.g0_m),
            "turns" => fmt_f64(c.magnet.turns),
            other => unreachable!("no column for parameter {other}"),
        };
        f.push((spec.name, v));
    }
    let r = &c.rotor;
    for (name, v) in [
        ("m_kg", r.m_kg),
        ("ip_kgm2", r.ip_kgm2),
        ("it_kgm2", r.it_kgm2),
        ("a_m", r.a_m),
        ("b_m", r.b_m),
        ("m_eps_kgm", r.m_eps_kgm),
        ("u_c_kgm2", r.u_c_kgm2),
        ("max_rpm", rad_s_to_rpm(c.design.omega_max)),
    ] {
        f.push((name, fmt_f64(v)));
    }
    f.push(("n_steps", c.n_steps.to_string()));
    f
}

/// The result columns: outcome, every metric, and the linear analysis (issue 5; NaN and `-`
/// when the sweep sets `linear = false`).
pub fn result_fields(m: &Metrics, linear: Option<&LinearResult>) -> Fields {
    let mut f: Fields = Vec::with_capacity(1 + METRIC_NAMES.len() + LINEAR_NAMES.len());
    f.push(("outcome", m.outcome.name().to_string()));
    f.extend(METRIC_NAMES.iter().copied().zip(m.values()));
    match linear {
        Some(l) => f.extend(LINEAR_NAMES.iter().copied().zip(l.values())),
        None => f.extend(
            LINEAR_NAMES
                .iter()
                .map(|n| (*n, missing_value(n).to_string())),
        ),
    }
    f
}

/// Column names, in order (the names [`case_fields`] and [`result_fields`] produce).
pub fn header() -> Vec<&'static str> {
    let p = CaseParams::new(Scenario::Step);
    let c = p.resolve().expect("the default case is valid");
    case_fields(0, &p, &c)
        .into_iter()
        .map(|(n, _)| n)
        .chain(["outcome"])
        .chain(METRIC_NAMES)
        .chain(LINEAR_NAMES)
        .collect()
}

/// Joins values into one CSV line (no newline); no value holds a comma or quote.
pub fn join(fields: &[(&'static str, String)]) -> String {
    let mut s = String::with_capacity(fields.len() * 12);
    for (k, (_, v)) in fields.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        s.push_str(v);
    }
    s
}

//! The columns of `rotorsweep design`, one table: each column's name (the CSV header), unit
//! (the table's header) and value for a rotor (paper Sec. 3.1 sizing, MODEL.md §10 shell
//! modes). The CSV and the table output both read it, so a column is added in one place.

use crate::physics::flywheel::{FlywheelDesign, rad_s_to_rpm};
use crate::physics::shell::ShellSummary;

/// One column of a rotor's design row.
pub struct DesignColumn {
    /// The CSV header name.
    pub name: &'static str,
    /// The unit the table's header shows.
    pub unit: &'static str,
    /// The table shows the value in scientific notation (`{:.4e}`), not fixed (`{:.4}`).
    pub scientific: bool,
    /// The value for a rotor, its n = 2 shell summary and the Young's modulus (Pa).
    pub value: fn(&FlywheelDesign, &ShellSummary, f64) -> f64,
}

/// The columns of `design`, in order.
pub const DESIGN_COLUMNS: [DesignColumn; 18] = [
    col("beta", "-", |d, _, _| d.beta),
    col("r_i_m", "m", |d, _, _| d.r_i_m),
    col("h_m", "m", |d, _, _| d.h_m),
    col("m_kg", "kg", |d, _, _| d.m_kg),
    col("ip_kgm2", "kg m^2", |d, _, _| d.ip_kgm2),
    col("it_kgm2", "kg m^2", |d, _, _| d.it_kgm2),
    col("ip_over_it", "-", |d, _, _| d.ip_over_it()),
    col("k_shape", "-", |d, _, _| d.k_shape),
    col("burst_rpm", "rpm", |d, _, _| rad_s_to_rpm(d.omega_burst)),
    col("max_rpm", "rpm", |d, _, _| rad_s_to_rpm(d.omega_max)),
    col("min_rpm", "rpm", |d, _, _| rad_s_to_rpm(d.omega_min)),
    col("energy_wh", "Wh", |d, _, _| d.energy_wh),
    col("energy_density_wh_per_kg", "Wh/kg", |d, _, _| {
        d.energy_density_wh_per_kg
    }),
    DesignColumn {
        name: "youngs_modulus_pa",
        unit: "Pa",
        scientific: true,
        value: |_, _, e| e,
    },
    col("shell_f0_hz", "Hz", |_, s, _| s.f0_hz),
    col("shell_bw_hz", "Hz", |_, s, _| s.bw_hz),
    col("shell_fw_rot_hz", "Hz", |_, s, _| s.fw_rot_hz),
    col("shell_margin", "-", |_, s, _| s.margin),
];

/// A column the table shows in fixed notation.
const fn col(
    name: &'static str,
    unit: &'static str,
    value: fn(&FlywheelDesign, &ShellSummary, f64) -> f64,
) -> DesignColumn {
    DesignColumn {
        name,
        unit,
        scientific: false,
        value,
    }
}

/// The row of rotor `d` for Young's modulus `e_pa`, in [`DESIGN_COLUMNS`] order.
pub fn design_row(d: &FlywheelDesign, e_pa: f64) -> Vec<f64> {
    let s = ShellSummary::new(d, e_pa);
    DESIGN_COLUMNS
        .iter()
        .map(|c| (c.value)(d, &s, e_pa))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_rotor_row_reads_its_design() {
        let d = FlywheelDesign::new(0.9, None);
        let r = design_row(&d, 200e9);
        let at = |n: &str| r[DESIGN_COLUMNS.iter().position(|c| c.name == n).unwrap()];
        println!(
            "beta {} (expected 0.9), m_kg {} (expected {})",
            at("beta"),
            at("m_kg"),
            d.m_kg
        );
        assert_eq!(r.len(), DESIGN_COLUMNS.len());
        assert_eq!(at("beta"), 0.9);
        assert_eq!(at("m_kg"), d.m_kg);
        assert_eq!(at("max_rpm"), rad_s_to_rpm(d.omega_max));
        assert_eq!(at("youngs_modulus_pa"), 200e9);
    }
}

//! `rotorsweep paper`, beyond the paper (issue 26, MODEL.md §12): what the semi-hard rotor
//! costs in standby. The built-in sweep `sweeps/paper_standby.toml` spins the paper's rotor at
//! its maximum and minimum speed with the bias at 2.5 A (Table 5) and 0.5 A, the ring elements
//! keeping their state between the poles or relaxing to H = 0, and the row gives per case the
//! self-discharge (hysteresis and copper loss over the kinetic energy, %/h) with its two parts.
//! The loss is the model's (the JA minor loops ratchet shut under unipolar pole passes; the
//! final 20% of a 0.5 s run); eddy currents in the solid rotor, stator iron loss and windage
//! are not modelled, so the figures are lower bounds of a real machine's.

use crate::paper::study::Run;
use crate::paper::table::{Level, Table, Verdict};
use model::error::Error;

/// The built-in standby-loss sweep: (name, file text).
pub const SWEEP: (&str, &str) = (
    "paper_standby",
    include_str!("../../sweeps/paper_standby.toml"),
);

/// Runs [`SWEEP`] into `out/paper_standby` and returns its REPORT.md row.
pub fn standby_rows(run: &Run) -> Result<Vec<Verdict>, Error> {
    let info = run.backend.info();
    run.say(&format!(
        "standby loss (2 speeds x 2 bias currents x keep/relax) on {} {}",
        info.backend, info.precision
    ));
    let (name, text) = SWEEP;
    run.built_in(name, text)?;
    let path = run.out.join(name).join("cases.csv");
    let cases = Table::read(&path)?;
    if cases.len() != 8 {
        return Err(Error::Input(format!(
            "{}: {} cases, expected 8",
            path.display(),
            cases.len()
        )));
    }
    let mut parts = Vec::new();
    for r in 0..cases.len() {
        let f = |c: &str| cases.num(r, c);
        parts.push(format!(
            "{:.0} rpm, i0 {} A, {}: {} {:.3} %/h (hysteresis {:.3} W, copper {:.2} W)",
            f("rpm"),
            cases.get(r, "i0_a"),
            cases.get(r, "between_poles"),
            cases.get(r, "outcome"),
            f("self_discharge_pct_per_h"),
            f("hysteresis_loss_w"),
            f("copper_loss_w"),
        ));
    }
    Ok(vec![Verdict {
        source: "Beyond the paper: standby self-discharge of the bearings at the rotor's maximum and minimum speed (MODEL.md §12; the JA model's loss; no eddy currents, stator iron loss or windage)".into(),
        paper: "\"the use of SHMM could lead to high hysteresis losses\" (no figure)".into(),
        measured: parts.join("; "),
        level: Level::New,
        picture: format!("{name}/cases.csv"),
        numbers: Vec::new(),
    }])
}

#[cfg(test)]
mod tests {
    /// The built-in file parses into the 8 cases of 2 speeds x 2 biases x keep/relax.
    #[test]
    fn built_in_sweep_is_8_cases() {
        let p =
            sweep::file::parse(std::path::Path::new("paper_standby.toml"), super::SWEEP.1).unwrap();
        assert_eq!(p.n_cases, 8);
        let names: Vec<&str> = p.axes.iter().map(|a| a.param).collect();
        assert_eq!(names, ["rpm", "i0_a", "between_poles"]);
    }
}

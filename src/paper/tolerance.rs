//! `rotorsweep paper`, beyond the paper (issue 12): the tolerance of the paper's design point.
//! The built-in sweep `sweeps/paper_tolerance.toml` runs the 100 N and 300 N steps of the paper
//! design (P = 12039 A/m, D = 111 A s/m, Table 5; JA rotor) with the bias current i0 and the
//! air gap g0 each uniform within ±10% of their Table 3/5 values, 256 Latin-hypercube samples
//! per force (the same samples for both forces). Its `designs.csv` gives per force the
//! touchdown probability with its Wilson 95% interval ([`sweep::designs::wilson`]) and
//! the 95th percentile of the peak coil current.

use crate::paper::study::Run;
use crate::paper::table::Table;
use crate::paper::table::{Level, Verdict};
use model::error::Error;

/// The built-in tolerance sweep: (name, file text).
pub const SWEEP: (&str, &str) = (
    "paper_tolerance",
    include_str!("../../sweeps/paper_tolerance.toml"),
);

/// Runs [`SWEEP`] into `out/paper_tolerance` and returns its REPORT.md row: per force,
/// p_touchdown [95% interval], p_feasible (peak current <= 8 A, no touchdown) and the p95
/// peak current.
pub fn tolerance_rows(run: &Run) -> Result<Vec<Verdict>, Error> {
    let info = run.backend.info();
    run.say(&format!(
        "tolerance of the paper design (2 forces x 256 LHS samples) on {} {}",
        info.backend, info.precision
    ));
    let (name, text) = SWEEP;
    run.built_in(name, text)?;
    let designs = Table::read(&run.out.join(name).join("designs.csv"))?;
    let mut parts = Vec::new();
    for r in 0..designs.len() {
        let f = |c: &str| designs.num(r, c);
        parts.push(format!(
            "{} N: p_touchdown {:.3} [{:.3}, {:.3}], p_feasible (<= 8 A, no touchdown) {:.3} [{:.3}, {:.3}], p95 peak current {:.2} A",
            designs.get(r, "force_n"),
            f("p_touchdown"),
            f("p_touchdown_lo"),
            f("p_touchdown_hi"),
            f("p_feasible"),
            f("p_feasible_lo"),
            f("p_feasible_hi"),
            f("max_current_a_p95"),
        ));
    }
    if parts.len() != 2 {
        return Err(Error::Input(format!(
            "{}: {} design rows, expected 2 (100 N and 300 N)",
            run.out.join(name).join("designs.csv").display(),
            parts.len()
        )));
    }
    Ok(vec![Verdict {
        source: "Beyond the paper: the design point under ±10% bias current and air gap (uniform, LHS, 256 samples, Wilson 95% intervals)".into(),
        paper: "(nominal values only: stable at 100 N and 300 N)".into(),
        measured: parts.join("; "),
        level: Level::New,
        picture: format!("{name}/designs.csv"),
        numbers: Vec::new(),
    }])
}

#[cfg(test)]
mod tests {
    /// The built-in file parses into 2 designs x 256 LHS samples of i0_a and g0_m.
    #[test]
    fn built_in_sweep_is_2_by_256() {
        let p = sweep::file::parse(std::path::Path::new("paper_tolerance.toml"), super::SWEEP.1)
            .unwrap();
        let u = p.uncertain.as_ref().unwrap();
        assert_eq!((p.n_designs(), u.samples, p.n_cases), (2, 256, 512));
        let names: Vec<&str> = u.params.iter().map(|x| x.param).collect();
        assert_eq!(names, ["g0_m", "i0_a"]);
        assert_eq!(u.method, sweep::uncertain::Method::Lhs);
    }
}

//! `rotorsweep paper`, beyond the paper (issue 25, MODEL.md §11): what a power loss at full
//! speed does to the paper's rotor. The built-in sweep `sweeps/paper_failure.toml` cuts every
//! coil command at t_fail = 0.05 s at 18,000 rpm and lets the rotor fall onto its backup rings
//! (layout bore: the outer rotor's bore around a ring on the inner stator) at 3 backup
//! clearances x 3 friction coefficients. Per clearance the row gives each case's outcome and
//! whirl ratio, and the friction whirl's onset: the interval of mu between the largest mu whose
//! rotor stays on its rings (`contact`) and the smallest mu whose forward friction whirl
//! reaches the poles (`touchdown`); the intervals are written to `paper_failure/onset.csv`
//! (`backup_clearance_m,contact_up_to_mu,touchdown_from_mu`, NaN where the grid holds none).
//! A single failure case is sensitive to its start (MODEL.md §11): the row is the coarse view
//! of the 480-case map `sweeps/failure_map.toml`.

use crate::paper::study::Run;
use crate::paper::table::{Level, Table, Verdict};
use model::error::Error;
use model::output::write_atomic;
use model::util::fmt_f64;

/// The built-in failure sweep: (name, file text).
pub const SWEEP: (&str, &str) = (
    "paper_failure",
    include_str!("../../sweeps/paper_failure.toml"),
);

/// Cases of [`SWEEP`].
const N_CASES: usize = 9;

/// One clearance's onset: `(c_b, largest mu with contact, smallest mu with touchdown)`; NaN
/// where the grid holds no such case. `cases`: `(c_b, mu, outcome)`.
pub fn onsets(cases: &[(f64, f64, String)]) -> Vec<(f64, f64, f64)> {
    let mut clearances: Vec<f64> = cases.iter().map(|c| c.0).collect();
    clearances.sort_by(f64::total_cmp);
    clearances.dedup();
    clearances
        .into_iter()
        .map(|cb| {
            let at = cases.iter().filter(|c| c.0 == cb);
            let contact = at
                .clone()
                .filter(|c| c.2 == "contact")
                .map(|c| c.1)
                .fold(f64::NAN, f64::max);
            let touchdown = at
                .filter(|c| c.2 == "touchdown")
                .map(|c| c.1)
                .fold(f64::NAN, f64::min);
            (cb, contact, touchdown)
        })
        .collect()
}

/// Runs [`SWEEP`] into `out/paper_failure`, writes its `onset.csv` and returns the REPORT.md row.
pub fn failure_rows(run: &Run) -> Result<Vec<Verdict>, Error> {
    let info = run.backend.info();
    run.say(&format!(
        "AMB failure at 18,000 rpm (3 backup clearances x 3 mu) on {} {}",
        info.backend, info.precision
    ));
    let (name, text) = SWEEP;
    run.built_in(name, text)?;
    let path = run.out.join(name).join("cases.csv");
    let t = Table::read(&path)?;
    if t.len() != N_CASES {
        return Err(Error::Input(format!(
            "{}: {} cases, expected {N_CASES}",
            path.display(),
            t.len()
        )));
    }
    let cases: Vec<(f64, f64, String)> = (0..t.len())
        .map(|r| {
            (
                t.num(r, "backup_clearance_m"),
                t.num(r, "backup_mu"),
                t.get(r, "outcome").to_string(),
            )
        })
        .collect();
    let onset = onsets(&cases);
    let mut csv = String::from("backup_clearance_m,contact_up_to_mu,touchdown_from_mu\n");
    let mut parts = Vec::new();
    for &(cb, contact, touchdown) in &onset {
        csv.push_str(&format!(
            "{},{},{}\n",
            fmt_f64(cb),
            fmt_f64(contact),
            fmt_f64(touchdown)
        ));
        let each: Vec<String> = (0..t.len())
            .filter(|&r| t.num(r, "backup_clearance_m") == cb)
            .map(|r| {
                format!(
                    "mu {} {} (whirl {:.3}, peak {:.1} kN)",
                    t.get(r, "backup_mu"),
                    t.get(r, "outcome"),
                    t.num(r, "whirl_ratio"),
                    1e-3 * t.num(r, "peak_contact_force_n")
                )
            })
            .collect();
        let onset = if contact.is_nan() || touchdown.is_nan() || contact > touchdown {
            format!("no clean onset (contact up to mu {contact}, touchdown from {touchdown})")
        } else {
            format!("friction whirl to the poles from mu in ({contact}, {touchdown}]")
        };
        parts.push(format!(
            "c_b {:.1} mm: {}; {onset}",
            cb * 1e3,
            each.join(", ")
        ));
    }
    write_atomic(run.out.join(name).join("onset.csv"), csv.as_bytes())?;
    Ok(vec![Verdict {
        source: "Beyond the paper: AMB power loss at 18,000 rpm onto the backup rings (bore layout), 3 backup clearances x 3 friction coefficients (MODEL.md §11; coarse view of sweeps/failure_map.toml)".into(),
        paper: "backup bearings shown (Fig. 1, item 5); no failure figure".into(),
        measured: format!(
            "{} ({name}/cases.csv; the onsets in {name}/onset.csv)",
            parts.join("; ")
        ),
        level: Level::New,
        picture: format!("{name}/onset.csv"),
        numbers: Vec::new(),
    }])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in file parses into the 9 cases of 3 clearances x 3 mu.
    #[test]
    fn built_in_sweep_is_9_cases() {
        let p =
            sweep::file::parse(std::path::Path::new("paper_failure.toml"), super::SWEEP.1).unwrap();
        assert_eq!(p.n_cases, N_CASES as u64);
        let names: Vec<&str> = p.axes.iter().map(|a| a.param).collect();
        assert_eq!(names, ["backup_clearance_m", "backup_mu"]);
    }

    /// The onset of a clearance: the largest contact mu and the smallest touchdown mu.
    #[test]
    fn onset_brackets_the_first_touchdown() {
        let c = |cb: f64, mu: f64, o: &str| (cb, mu, o.to_string());
        let cases = [
            c(2e-4, 0.0, "contact"),
            c(2e-4, 0.1, "touchdown"),
            c(2e-4, 0.3, "touchdown"),
            c(4e-4, 0.3, "touchdown"),
            c(4e-4, 0.0, "contact"),
            c(4e-4, 0.1, "contact"),
        ];
        let o = onsets(&cases);
        println!("{o:?}");
        assert_eq!(o[0], (2e-4, 0.0, 0.1));
        assert_eq!(o[1], (4e-4, 0.1, 0.3));
    }
}

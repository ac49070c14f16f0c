//! `rotorsweep linear [case flags] [--speed-range [LO:HI[:N]]] [--bode STEM]`: the linearised
//! closed loop of one case, its worst case over a speed range, and the picture of `|S(jw)|`.

use crate::cli::case_args::CaseArgs;
use model::analysis::linear::{IsoZones, analyse_with};
use model::error::Error;
use model::util::fmt_f64;
use std::path::{Path, PathBuf};

/// Flags of `linear`.
#[derive(Debug, Clone, clap::Args)]
pub struct LinearArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Also evaluate the spinning rotor over a speed range and print the worst case
    /// (worst_* lines): `auto` (the default when the flag has no value: the rotor's minimum
    /// speed at 89 % depth of discharge to its maximum speed, 25 speeds), `LO:HI` or `LO:HI:N`
    /// (rpm, 0 <= LO < HI <= 1e6, N >= 2 speeds).
    #[arg(long, value_name = "LO:HI[:N]", num_args = 0..=1, default_missing_value = "auto")]
    pub speed_range: Option<String>,
    /// Write the sensitivity |S(jw)| of every loop with the ISO 14839-3 zone limits:
    /// STEM.png, STEM.svg and STEM.csv.
    #[arg(long, value_name = "STEM")]
    pub bode: Option<PathBuf>,
    /// Replace existing --bode files (STEM.png, STEM.svg, STEM.csv; never inside a sweep
    /// output folder). Not called --force: that is the step force of a case.
    #[arg(long)]
    pub overwrite: bool,
}

/// The three files of `--bode STEM`, checked before anything is computed: STEM names a file
/// prefix (not `.`, `..`, a folder or a path ending in `/`, which wrote `..png` and `s/.png`),
/// and none of the files exists unless `overwrite` (issue 22: they were replaced silently).
fn bode_paths(stem: &Path, overwrite: bool) -> Result<(), Error> {
    let text = stem.as_os_str().to_string_lossy();
    let last = stem.file_name().map(|n| n.to_string_lossy().into_owned());
    if text.ends_with('/') || last.is_none() || matches!(last.as_deref(), Some("." | "..")) {
        return Err(Error::Input(format!(
            "--bode {text}: must be a file-name prefix (STEM.png, STEM.svg and STEM.csv are written), not a folder; e.g. --bode {}sensitivity",
            if text.ends_with('/') {
                text.to_string()
            } else {
                format!("{text}/")
            }
        )));
    }
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(Error::Input(format!(
            "--bode {text}: the folder {} does not exist; make it first, or give another STEM",
            dir.display()
        )));
    }
    if stem.is_dir() {
        return Err(Error::Input(format!(
            "--bode {text}: is a folder; give a file-name prefix, e.g. --bode {text}/sensitivity (STEM.png, STEM.svg and STEM.csv are written)"
        )));
    }
    for ext in ["png", "svg", "csv"] {
        let mut p = stem.as_os_str().to_owned();
        p.push(".");
        p.push(ext);
        model::output::check_target(Path::new(&p), overwrite)?;
    }
    Ok(())
}

/// Runs `linear`.
pub fn run(args: &LinearArgs) -> Result<(), Error> {
    let case = args.case.params()?.resolve()?;
    model::inputs::refuse_for_linear(&args.case.given)?;
    if let Some(stem) = &args.bode {
        bode_paths(stem, args.overwrite)?;
    } else if args.overwrite {
        return Err(Error::Input(
            "--overwrite: replaces existing --bode files, and no --bode is given; drop it".into(),
        ));
    }
    let range = args
        .speed_range
        .as_deref()
        .map(model::inputs::parse_speed_range)
        .transpose()?;
    let t = std::time::Instant::now();
    let r = analyse_with(&case, &IsoZones::default(), range.as_ref());
    let wall = t.elapsed().as_secs_f64();
    let mut out = String::new();
    for (k, v) in r.printed() {
        out.push_str(&format!("{k}={v}\n"));
    }
    out.push_str(&format!("wall_s={}\n", fmt_f64(wall)));
    if let Some(stem) = &args.bode {
        // with a speed range: its ends and its worst speed beside the case's own
        let speeds: Vec<plot::bode::BodeSpeed> = r.worst.as_ref().map_or(Vec::new(), |w| {
            [
                (w.lo_rpm, "low end"),
                (w.at_rpm, "worst"),
                (w.hi_rpm, "high end"),
            ]
            .into_iter()
            .map(|(rpm, what)| plot::bode::BodeSpeed {
                rpm,
                what: what.into(),
            })
            .collect()
        });
        for p in plot::bode::write_sensitivity(stem, &case, &speeds)? {
            out.push_str(&format!("wrote {}\n", p.display()));
        }
    }
    print!("{out}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::analysis::linear::SpeedRange;
    use model::case::params::{Value, set_param};
    use model::case::{CaseParams, Scenario};

    /// Each flag of [`model::inputs::LINEAR_IGNORED`] changes no number of the analysis (at standstill, spinning,
    /// and over the speed range), so refusing it loses nothing.
    #[test]
    fn ignored_flags_change_nothing() {
        let values = [
            ("force_n", 5.0),
            ("t_step_s", 0.02),
            ("t_end_s", 1.0),
            ("clearance_m", 5e-4),
            ("unbalance_scale", 3.0),
            ("balance_grade_mm_s", 40.0),
            ("n_cells", 8.0),
            ("i_sat_a", 20.0),
            ("v_dc_v", 48.0),
            ("l_coil_h", 5e-3),
            ("youngs_modulus_pa", 1e11),
        ];
        let names: Vec<&str> = values.iter().map(|v| v.0).collect();
        assert_eq!(
            names,
            model::inputs::LINEAR_IGNORED.map(|i| i.0),
            "one test value per entry"
        );
        let range = SpeedRange::default();
        for scenario in [Scenario::Step, Scenario::Unbalance] {
            let base = CaseParams::new(scenario);
            let want = analyse_with(&base.resolve().unwrap(), &IsoZones::default(), Some(&range));
            for (name, v) in values {
                if scenario == Scenario::Unbalance && matches!(name, "force_n" | "t_step_s") {
                    continue; // refused for unbalance cases anyway
                }
                let mut p = base.clone();
                set_param(&mut p, name, Value::Num(v)).unwrap();
                if name == "l_coil_h" {
                    set_param(&mut p, "v_dc_v", Value::Num(48.0)).unwrap();
                }
                let got = analyse_with(&p.resolve().unwrap(), &IsoZones::default(), Some(&range));
                println!(
                    "{scenario:?} {name} = {v}: peak {} dB, worst {:?}",
                    got.sensitivity_peak_db,
                    got.worst.as_ref().map(|w| w.sensitivity_peak_db)
                );
                assert_eq!(format!("{got:?}"), format!("{want:?}"), "{name}");
            }
        }
    }
}

//! `rotorsweep linear [case flags] [--speed-range [LO:HI[:N]]] [--bode STEM]`: the linearised
//! closed loop of one case, its worst case over a speed range, and the picture of `|S(jw)|`.

use super::case_args::CaseArgs;
use crate::analysis::linear::{IsoZones, LINEAR_NAMES, SpeedRange, analyse_with};
use crate::error::Error;
use crate::util::fmt_f64;
use std::path::PathBuf;

/// Flags of `linear`.
#[derive(Debug, Clone, clap::Args)]
pub struct LinearArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Also evaluate the spinning rotor over a speed range and print the worst case
    /// (worst_* lines): `auto` (the default when the flag has no value: the rotor's minimum
    /// speed at 89 % depth of discharge to its maximum speed, 25 speeds), `LO:HI` or `LO:HI:N`
    /// (rpm, N >= 2 speeds).
    #[arg(long, value_name = "LO:HI[:N]", num_args = 0..=1, default_missing_value = "auto")]
    pub speed_range: Option<String>,
    /// Write the sensitivity |S(jw)| of every loop with the ISO 14839-3 zone limits:
    /// STEM.png, STEM.svg and STEM.csv.
    #[arg(long, value_name = "STEM")]
    pub bode: Option<PathBuf>,
}

/// Parses `--speed-range`: `auto`, `LO:HI` or `LO:HI:N` ([`SpeedRange::parse`]).
pub fn parse_speed_range(s: &str) -> Result<SpeedRange, Error> {
    SpeedRange::parse(s).map_err(|why| {
        Error::Input(format!(
            "--speed-range {s:?}: {why}; allowed: auto, LO:HI or LO:HI:N (rpm, 0 <= LO < HI, N >= 2 speeds)"
        ))
    })
}

/// Runs `linear`.
pub fn run(args: &LinearArgs) -> Result<(), Error> {
    let case = args.case.params()?.resolve()?;
    let range = args
        .speed_range
        .as_deref()
        .map(parse_speed_range)
        .transpose()?;
    let t = std::time::Instant::now();
    let r = analyse_with(&case, &IsoZones::default(), range.as_ref());
    let wall = t.elapsed().as_secs_f64();
    let mut out = String::new();
    for (k, v) in LINEAR_NAMES.iter().zip(r.values()) {
        if k.starts_with("worst_") && r.worst.is_none() {
            continue;
        }
        out.push_str(&format!("{k}={v}\n"));
    }
    out.push_str(&format!(
        "sensitivity_peak_hz={}\n",
        fmt_f64(r.sensitivity_peak_hz)
    ));
    if let Some(w) = &r.worst {
        out.push_str(&format!(
            "speed_range_rpm={}:{}\n",
            fmt_f64(w.lo_rpm),
            fmt_f64(w.hi_rpm)
        ));
    }
    out.push_str(&format!("wall_s={}\n", fmt_f64(wall)));
    if let Some(stem) = &args.bode {
        for p in crate::plot::bode::write_sensitivity(stem, &case)? {
            out.push_str(&format!("wrote {}\n", p.display()));
        }
    }
    print!("{out}");
    Ok(())
}

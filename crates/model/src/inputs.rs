//! One case's inputs as text, as the command line's flags and the Python package's keywords
//! give them: the parameters by their table names ([`crate::case::params::PARAMS`]) with their
//! text, parsed and set exactly as a sweep file's values, the inputs each one-case command
//! refuses because it would ignore them (issues 16 and 22), and the speed ranges of `linear`
//! and `campbell`. The command line (`cli::case_args`, `cli::linear`, `cli::campbell`) and
//! the Python package (`python/src`) both call these, so a bad value gets the same message.

use crate::analysis::linear::SpeedRange;
use crate::case::params::ParamSpec;
use crate::case::{CaseParams, Scenario};
use crate::error::Error;
use crate::util::fmt_f64;

/// The table entry of parameter `name` (as in sweep files and `cases.csv`); an unknown name
/// is an [`Error::Input`] listing the known ones, as [`crate::case::params::set_param`] says.
pub fn param(name: &str) -> Result<&'static ParamSpec, Error> {
    crate::case::params::spec(name).ok_or_else(|| {
        Error::Input(format!(
            "unknown parameter \"{name}\": known are {}",
            crate::case::params::known_names()
        ))
    })
}

/// The case parameters of `scenario` (default: [`Scenario::default`]) with the `given` values
/// (table entry, text as written), not yet validated: each text is parsed by its entry
/// ([`ParamSpec::parse_text`]) and set; a value the setter refuses is an [`Error::Param`]
/// naming the parameter; an input the case would ignore is refused (each entry's
/// [`crate::case::params::Needs`]: `t_step_s` and `force_n` need the step scenario, `mu_r`
/// the linear material, `l_coil_h` a positive `v_dc_v`).
pub fn case_params(
    scenario: Option<&str>,
    given: &[(&'static ParamSpec, String)],
) -> Result<CaseParams, Error> {
    let scenario = match scenario {
        Some(s) => Scenario::parse(s)?,
        None => Scenario::default(),
    };
    let mut p = CaseParams::new(scenario);
    for (spec, text) in given {
        let v = spec.parse_text(text)?;
        (spec.set)(&mut p, v).map_err(|m| {
            let allowed = m.rsplit("must be ").next().unwrap_or(&m).to_string();
            Error::param(spec.name, text, allowed)
        })?;
    }
    for (spec, _) in given {
        if let Some(e) = spec.needs.and_then(|n| n.refuse_flag(spec, &p)) {
            return Err(e);
        }
    }
    Ok(p)
}

/// The case flags `linear` never reads, each with why: the linearised loop is the small-signal
/// model around the bias at one speed, without time, forcing or large-signal limits. Given,
/// each is refused (issue 22: they were accepted and did nothing).
pub const LINEAR_IGNORED: [(&str, &str); 11] = [
    (
        "force_n",
        "the step force drives the time simulation; the linear loop does not depend on a load",
    ),
    ("t_step_s", "the linear analysis has no time axis"),
    ("t_end_s", "the linear analysis has no time axis"),
    (
        "clearance_m",
        "the touchdown clearance is a limit of the time simulation",
    ),
    (
        "unbalance_scale",
        "unbalance forces drive the time simulation; the linear loop's eigenvalues and sensitivity do not depend on them",
    ),
    (
        "balance_grade_mm_s",
        "unbalance forces drive the time simulation; the linear loop's eigenvalues and sensitivity do not depend on them",
    ),
    (
        "n_cells",
        "the ring elements are the time step's memory of the rotor material; the linear loop linearises the material at the bias",
    ),
    (
        "i_sat_a",
        "the amplifier clamp is a large-signal limit; the linear loop is small-signal around the bias",
    ),
    (
        "v_dc_v",
        "the slew limit is a large-signal limit; the linear loop is small-signal around the bias",
    ),
    (
        "l_coil_h",
        "the slew limit is a large-signal limit; the linear loop is small-signal around the bias",
    ),
    (
        "youngs_modulus_pa",
        "it sets the shell modes of a sweep's rows and `campbell`, not the rigid-rotor loop",
    ),
];

/// Refuses a case input of [`LINEAR_IGNORED`]: `--force: does nothing in linear (...); drop it`.
pub fn refuse_for_linear(given: &[(&'static ParamSpec, String)]) -> Result<(), Error> {
    for (spec, _) in given {
        if let Some((_, why)) = LINEAR_IGNORED.iter().find(|(n, _)| *n == spec.name) {
            return Err(Error::Input(format!(
                "{}: does nothing in `linear` ({why}); drop it (it acts in `simulate` and sweeps)",
                spec.flag
            )));
        }
    }
    Ok(())
}

/// Parses `--speed-range`: `auto`, `LO:HI` or `LO:HI:N` ([`SpeedRange::parse`]).
pub fn parse_speed_range(s: &str) -> Result<SpeedRange, Error> {
    SpeedRange::parse(s).map_err(|why| {
        Error::Input(format!(
            "--speed-range {s:?}: {why}; allowed: auto, LO:HI or LO:HI:N (rpm, 0 <= LO < HI <= 1e6, N >= 2 speeds)"
        ))
    })
}

/// The case flags that change nothing in a Campbell diagram (the linearised closed loop's
/// eigenvalues against speed): measured, each leaves campbell.csv and shell_modes.csv
/// byte-identical; they are refused rather than ignored (issue 22).
pub const CAMPBELL_NO_EFFECT: [(&str, &str); 8] = [
    ("t_end_s", "sets the length of a time-domain simulation"),
    ("force_n", "sets the force of a time-domain step"),
    ("t_step_s", "sets the time of a time-domain step"),
    (
        "clearance_m",
        "sets the touchdown clearance of a time-domain simulation",
    ),
    (
        "unbalance_scale",
        "scales the unbalance forces of a time-domain simulation",
    ),
    (
        "balance_grade_mm_s",
        "sets the unbalance of a time-domain simulation",
    ),
    (
        "n_cells",
        "sets the ring elements of the time-domain material transport",
    ),
    ("rpm", "sets the speed of one case"),
];

/// Refuses the flags a Campbell diagram would ignore ([`CAMPBELL_NO_EFFECT`] and `--scenario`).
pub fn refuse_for_campbell(
    scenario: Option<&str>,
    given: &[(&'static ParamSpec, String)],
) -> Result<(), Error> {
    if let Some(s) = scenario {
        return Err(Error::Input(format!(
            "--scenario {s}: does nothing for campbell: the diagram is the linearised closed loop at each speed of --rpm-range, the same for every time-domain scenario; drop it"
        )));
    }
    for (spec, text) in given {
        if let Some((_, what)) = CAMPBELL_NO_EFFECT.iter().find(|(n, _)| *n == spec.name) {
            let why = if spec.name == "rpm" {
                "the diagram sweeps the speed: set it with --rpm-range LO:HI:STEP"
            } else {
                "the diagram is the linearised closed loop's modes, which no time-domain setting changes"
            };
            return Err(Error::Input(format!(
                "{} {text}: {what}, and does nothing for campbell ({why}); drop it",
                spec.flag
            )));
        }
    }
    Ok(())
}

/// Most speeds of one diagram.
pub const MAX_SPEEDS: usize = 10_000;

/// Parses `LO:HI:STEP` into the speeds LO, LO + STEP, ..., and HI itself.
pub fn parse_rpm_range(s: &str) -> Result<Vec<f64>, Error> {
    let bad = |why: String| {
        Error::Input(format!(
            "--rpm-range {s:?}: {why}; allowed: LO:HI:STEP in rpm with 0 <= LO < HI <= 1e6, STEP > 0, at most 10000 speeds"
        ))
    };
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(bad("expected three fields separated by ':'".into()));
    }
    let mut v = [0.0; 3];
    for (k, t) in parts.iter().enumerate() {
        v[k] = t
            .trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{t:?} is not a number")))?;
    }
    let [lo, hi, step] = v;
    if !(lo.is_finite() && hi.is_finite() && step.is_finite()) {
        return Err(bad("every field must be finite".into()));
    }
    for (k, field) in [(0, "LO"), (1, "HI")] {
        if v[k] < 0.0 {
            return Err(bad(format!(
                "a negative speed: {field} = {} rpm (the rotor turns one way; backward whirl is a branch of the diagram, not a negative speed)",
                parts[k].trim()
            )));
        }
    }
    if !(hi > lo && step > 0.0) {
        return Err(bad("need LO < HI and STEP > 0".into()));
    }
    // the speeds of `--rpm` (its table limit), as `linear --speed-range`: 0:1e300:1e298 drew
    // a diagram of speeds no rotor of the sizing reaches
    let rpm = crate::case::params::spec("rpm").expect("a table entry");
    if !rpm.limit.contains(hi) {
        return Err(bad(format!(
            "HI = {} rpm is outside the range of the rpm parameter, {} ({})",
            parts[1].trim(),
            rpm.limit.allowed(),
            rpm.limit.why
        )));
    }
    // counted in f64 first: a tiny STEP must not wrap the count (1e-300 gave no speeds at all)
    let count = ((hi - lo) / step * (1.0 + 1e-12)).floor() + 1.0;
    if count > MAX_SPEEDS as f64 {
        return Err(bad(format!(
            "{count:.4e} speeds; STEP must be at least {} rpm for this LO:HI",
            fmt_f64((hi - lo) / (MAX_SPEEDS - 1) as f64)
        )));
    }
    let n = count as usize;
    let mut rpms: Vec<f64> = (0..n).map(|k| lo + k as f64 * step).collect();
    if rpms.last().is_some_and(|&r| hi - r > 1e-9 * hi) {
        rpms.push(hi);
    }
    Ok(rpms)
}

/// Parses `campbell`'s `--engine-orders` (`1,2,4`): whole numbers 1 to 100, each once,
/// returned sorted.
pub fn parse_orders(s: &str) -> Result<Vec<u32>, Error> {
    let bad = |why: String| {
        Error::Input(format!(
            "--engine-orders {s:?}: {why}; allowed: whole numbers 1 to 100 separated by commas, each once (e.g. 1,2,4)"
        ))
    };
    let mut v = Vec::new();
    for t in s.split(',') {
        let k: u32 = t
            .trim()
            .parse()
            .map_err(|_| bad(format!("{:?} is not a whole number", t.trim())))?;
        if !(1..=100).contains(&k) {
            return Err(bad(format!("{k} is outside 1 to 100")));
        }
        if v.contains(&k) {
            return Err(bad(format!("{k} is given twice")));
        }
        v.push(k);
    }
    v.sort_unstable();
    Ok(v)
}

/// Parses the frame of `campbell`'s shell-mode lines: `stationary` or `rotating`.
pub fn parse_frame(s: &str) -> Result<crate::physics::shell::Frame, Error> {
    crate::physics::shell::Frame::parse(s)
        .ok_or_else(|| Error::Input(format!("--frame {s}: must be stationary or rotating")))
}

//! `rotorsweep campbell [case flags] [--rpm-range LO:HI:STEP] [--out DIR]`: the Campbell
//! diagram of one case ([`model::analysis::campbell`]) with the rotor's shell modes
//! (`--frame stationary|rotating`): DIR/campbell.csv (every rigid-body mode at every speed),
//! DIR/critical_speeds.csv (the crossings of the `--engine-orders` lines by the rotor modes and
//! the shell modes' stationary-frame branches, found by root finding between the speeds), DIR/shell_modes.csv, DIR/campbell.png and .svg. The case's own `--rpm` is not
//! used: the speed is what the diagram sweeps.

use crate::cli::case_args::CaseArgs;
use model::error::Error;
use model::util::fmt_f64;
use std::path::PathBuf;

/// Flags of `campbell`.
#[derive(Debug, Clone, clap::Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Speeds LO:HI:STEP (rpm, 0 <= LO < HI <= 1e6, STEP > 0, at most 10,000 speeds); default
    /// 0:MAX:250 with MAX the rotor's maximum speed.
    #[arg(long, value_name = "LO:HI:STEP", allow_hyphen_values = true)]
    pub rpm_range: Option<String>,
    /// Engine orders k whose lines f = k rpm/60 the crossings (critical speeds) are found for:
    /// whole numbers 1 to 100 separated by commas.
    #[arg(long, value_name = "K,K,...", default_value = "1,2,4")]
    pub engine_orders: String,
    /// Draw every oscillating pole in the picture (the chain's and the controller's in grey),
    /// not only the rotor modes (rotor participation at least 0.5).
    #[arg(long)]
    pub all_modes: bool,
    /// Frame of the shell-mode lines: stationary (inertial, the default) or rotating.
    #[arg(long, value_name = "FRAME", default_value = "stationary")]
    pub frame: String,
    /// Output folder (created if missing); default `campbell`. A folder that is not empty is
    /// refused unless --overwrite; a sweep output folder (holding state.json) always.
    #[arg(long, value_name = "DIR", default_value = "campbell")]
    pub out: PathBuf,
    /// Replace the Campbell files of a --out folder that is not empty (other files in it stay).
    #[arg(long)]
    pub overwrite: bool,
}

/// The case flags that change nothing in a Campbell diagram (the linearised closed loop's
/// eigenvalues against speed): measured, each leaves campbell.csv and shell_modes.csv
/// byte-identical; they are refused rather than ignored (issue 22).
const NO_EFFECT: [(&str, &str); 8] = [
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

/// Refuses the flags a Campbell diagram would ignore ([`NO_EFFECT`] and `--scenario`).
fn refuse_unused(case: &CaseArgs) -> Result<(), Error> {
    if let Some(s) = &case.scenario {
        return Err(Error::Input(format!(
            "--scenario {s}: does nothing for campbell: the diagram is the linearised closed loop at each speed of --rpm-range, the same for every time-domain scenario; drop it"
        )));
    }
    for (spec, text) in &case.given {
        if let Some((_, what)) = NO_EFFECT.iter().find(|(n, _)| *n == spec.name) {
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
    let rpm = model::case::params::spec("rpm").expect("a table entry");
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

/// Parses `--engine-orders` (`1,2,4`): whole numbers 1 to 100, each once.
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

/// Runs `campbell`.
pub fn run(args: &CampbellArgs) -> Result<(), Error> {
    // values first (a bad value is named as in every command), then the flags that do nothing
    let case = args.case.params()?.resolve()?;
    refuse_unused(&args.case)?;
    let rpms = match &args.rpm_range {
        Some(s) => parse_rpm_range(s)?,
        None => model::analysis::campbell::default_rpms(&case),
    };
    let orders = parse_orders(&args.engine_orders)?;
    let frame = model::physics::shell::Frame::parse(&args.frame).ok_or_else(|| {
        Error::Input(format!(
            "--frame {}: must be stationary or rotating",
            args.frame
        ))
    })?;
    let target = model::staged::StagedFolder::check(&args.out, args.overwrite)?;
    let (c, files) = target.write(|dir| {
        plot::campbell::write_campbell(dir, &case, &rpms, &orders, frame, args.all_modes)
    })?;
    let unsolved: Vec<String> = c
        .points
        .iter()
        .filter(|p| !p.solved)
        .map(|p| fmt_f64(p.rpm))
        .collect();
    if !unsolved.is_empty() {
        eprintln!(
            "warning: the eigenvalues were not found (a non-finite model or no convergence in {} QR sweeps) at {} of {} speeds, which have no modes: {} rpm",
            model::analysis::linear::MAX_SCHUR_ITERATIONS,
            unsolved.len(),
            c.points.len(),
            unsolved.join(", ")
        );
    }
    for k in &c.criticals {
        let damping = if k.damping_ratio.is_nan() {
            "undamped closed form".to_string()
        } else {
            format!(
                "damping ratio {:.4}, rotor participation {:.3}",
                k.damping_ratio, k.rotor_participation
            )
        };
        println!(
            "critical speed: {:.1} rpm on {}x ({} {} mode, {} whirl, {:.3} Hz, {damping})",
            k.rpm,
            k.order,
            k.source.name(),
            k.mode,
            k.whirl.name(),
            k.freq_hz
        );
    }
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

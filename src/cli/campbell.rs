//! `rotorsweep campbell [case flags] [--rpm-range LO:HI:STEP] [--out DIR]`: the Campbell
//! diagram of one case ([`crate::analysis::campbell`]) with the rotor's shell modes
//! (`--frame stationary|rotating`): DIR/campbell.csv (every rigid-body mode at every speed),
//! DIR/critical_speeds.csv, DIR/shell_modes.csv, DIR/campbell.png and .svg. The case's own `--rpm` is not
//! used: the speed is what the diagram sweeps.

use super::case_args::CaseArgs;
use crate::error::Error;
use crate::util::fmt_f64;
use std::path::PathBuf;

/// Flags of `campbell`.
#[derive(Debug, Clone, clap::Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Speeds LO:HI:STEP (rpm, 0 <= LO < HI, STEP > 0, at most 10,000 speeds); default
    /// 0:MAX:250 with MAX the rotor's maximum speed.
    #[arg(long, value_name = "LO:HI:STEP")]
    pub rpm_range: Option<String>,
    /// Frame of the shell-mode lines: stationary (inertial, the default) or rotating.
    #[arg(long, value_name = "FRAME", default_value = "stationary")]
    pub frame: String,
    /// Output folder (created if missing); default `campbell`.
    #[arg(long, value_name = "DIR", default_value = "campbell")]
    pub out: PathBuf,
}

/// Parses `LO:HI:STEP` into the speeds LO, LO + STEP, ..., and HI itself.
pub fn parse_rpm_range(s: &str) -> Result<Vec<f64>, Error> {
    let bad = |why: String| {
        Error::Input(format!(
            "--rpm-range {s:?}: {why}; allowed: LO:HI:STEP in rpm with 0 <= LO < HI, STEP > 0, at most 10000 speeds"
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
    if !(lo.is_finite() && hi.is_finite() && step.is_finite() && lo >= 0.0 && hi > lo && step > 0.0)
    {
        return Err(bad("need 0 <= LO < HI and STEP > 0".into()));
    }
    let n = ((hi - lo) / step * (1.0 + 1e-12)).floor() as usize + 1;
    if n > 10_000 {
        return Err(bad(format!("{n} speeds")));
    }
    let mut rpms: Vec<f64> = (0..n).map(|k| lo + k as f64 * step).collect();
    if rpms.last().is_some_and(|&r| hi - r > 1e-9 * hi) {
        rpms.push(hi);
    }
    Ok(rpms)
}

/// Runs `campbell`.
pub fn run(args: &CampbellArgs) -> Result<(), Error> {
    let case = args.case.params()?.resolve()?;
    let rpms = match &args.rpm_range {
        Some(s) => parse_rpm_range(s)?,
        None => crate::analysis::campbell::default_rpms(&case),
    };
    let frame = crate::physics::shell::Frame::parse(&args.frame).ok_or_else(|| {
        Error::Input(format!(
            "--frame {}: must be stationary or rotating",
            args.frame
        ))
    })?;
    let (c, files) = crate::plot::campbell::write_campbell(&args.out, &case, &rpms, frame)?;
    let unsolved: Vec<String> = c
        .points
        .iter()
        .filter(|p| !p.solved)
        .map(|p| fmt_f64(p.rpm))
        .collect();
    if !unsolved.is_empty() {
        eprintln!(
            "warning: the eigenvalues were not found (a non-finite model or no convergence in {} QR sweeps) at {} of {} speeds, which have no modes: {} rpm",
            crate::analysis::linear::MAX_SCHUR_ITERATIONS,
            unsolved.len(),
            c.points.len(),
            unsolved.join(", ")
        );
    }
    for k in &c.criticals {
        println!(
            "critical speed: {} rpm ({} whirl mode {}, {} Hz, damping ratio {})",
            fmt_f64(k.rpm),
            k.whirl.name(),
            k.rank,
            fmt_f64(k.freq_hz),
            fmt_f64(k.damping_ratio)
        );
    }
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

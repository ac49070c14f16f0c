//! `rotorsweep linear [case flags]`: the linearised closed loop of one case.

use super::case_args::CaseArgs;
use crate::analysis::linear::{IsoZones, LINEAR_NAMES, analyse};
use crate::error::Error;
use crate::util::fmt_f64;

/// Flags of `linear`.
#[derive(Debug, Clone, clap::Args)]
pub struct LinearArgs {
    #[command(flatten)]
    pub case: CaseArgs,
}

/// Runs `linear`.
pub fn run(args: &LinearArgs) -> Result<(), Error> {
    let case = args.case.params()?.resolve()?;
    let t = std::time::Instant::now();
    let r = analyse(&case, &IsoZones::default());
    let mut out = String::new();
    for (k, v) in LINEAR_NAMES.iter().zip(r.values()) {
        out.push_str(&format!("{k}={v}\n"));
    }
    out.push_str(&format!(
        "k_i_n_per_a={}\nk_x_n_per_m={}\n",
        fmt_f64(r.k_i),
        fmt_f64(r.k_x)
    ));
    out.push_str(&format!("wall_s={}\n", fmt_f64(t.elapsed().as_secs_f64())));
    print!("{out}");
    Ok(())
}

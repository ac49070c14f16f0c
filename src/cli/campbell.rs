//! `rotorsweep campbell [case flags] [--rpm-range LO:HI:STEP] [--out DIR]`: the Campbell
//! diagram of one case ([`model::analysis::campbell`]) with the rotor's shell modes
//! (`--frame stationary|rotating`): DIR/campbell.csv (every rigid-body mode at every speed),
//! DIR/critical_speeds.csv (the crossings of the `--engine-orders` lines by the rotor modes and
//! the shell modes' stationary-frame branches, found by root finding between the speeds), DIR/shell_modes.csv, DIR/campbell.png and .svg. The case's own `--rpm` is not
//! used: the speed is what the diagram sweeps.

use crate::cli::case_args::CaseArgs;
use model::error::Error;
use model::util::sig;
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

/// Runs `campbell`.
pub fn run(args: &CampbellArgs) -> Result<(), Error> {
    // values first (a bad value is named as in every command), then the flags that do nothing
    let case = args.case.params()?.resolve()?;
    model::inputs::refuse_for_campbell(args.case.scenario.as_deref(), &args.case.given)?;
    let rpms = match &args.rpm_range {
        Some(s) => model::inputs::parse_rpm_range(s)?,
        None => model::analysis::campbell::default_rpms(&case),
    };
    let orders = model::inputs::parse_orders(&args.engine_orders)?;
    let frame = model::inputs::parse_frame(&args.frame)?;
    let target = model::staged::StagedFolder::check(&args.out, args.overwrite)?;
    let (c, files) = target.write(|dir| {
        plot::campbell::write_campbell(dir, &case, &rpms, &orders, frame, args.all_modes)
    })?;
    let unsolved: Vec<String> = c
        .points
        .iter()
        .filter(|p| !p.solved)
        .map(|p| sig(p.rpm))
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
            "critical speed: {} rpm on {}x ({} {} mode, {} whirl, {} Hz, {damping})",
            sig(k.rpm),
            k.order,
            k.source.name(),
            k.mode,
            k.whirl.name(),
            sig(k.freq_hz)
        );
    }
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

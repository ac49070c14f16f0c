//! `rotorsweep plot PATH`: the pictures of a finished sweep folder (see
//! [`crate::plot::sweep_dir`]), or of one trace CSV written by `simulate --out` (see
//! [`crate::plot::trace_picture`]).

use crate::error::Error;
use crate::physics::electromagnet::Electromagnet;
use std::path::PathBuf;

/// Flags of `plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A finished sweep's output folder (holding sweep.toml, cases.csv and summary.json), or a
    /// trace CSV written by `simulate --out` (orbits with the clearance circle, displacements,
    /// forces and coil currents against time).
    pub path: PathBuf,
    /// Folder for the pictures; default the sweep folder itself, or the trace's folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Touchdown clearance drawn in a trace's orbit panels (m); default g0 - 10e-6 = 790e-6.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub clearance: Option<f64>,
    /// Tolerance studies: a designs.csv column to map over each map pair (repeatable; e.g.
    /// p_touchdown, p_feasible, max_current_a_p95); default p_touchdown and p_feasible.
    #[arg(long, value_name = "NAME")]
    pub column: Vec<String>,
    /// Tolerance studies: contour levels of the design maps, comma-separated; default 0.05,0.5.
    #[arg(
        long,
        value_name = "L,L",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub levels: Vec<f64>,
    /// Replace pictures that already exist in the output folder.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `plot`: prints each picture written.
pub fn run(args: &PlotArgs) -> Result<(), Error> {
    let stems = if args.path.is_file() {
        vec![plot_trace(args)?]
    } else {
        if args.clearance.is_some() {
            return Err(Error::Input(format!(
                "--clearance is for trace files; {} is a sweep folder",
                args.path.display()
            )));
        }
        let out = args.out.clone().unwrap_or_else(|| args.path.clone());
        use crate::plot::sweep_dir::{DEFAULT_DESIGN_COLUMNS, DEFAULT_LEVELS, plot_sweep_dir_with};
        let columns: Vec<String> = if args.column.is_empty() {
            DEFAULT_DESIGN_COLUMNS
                .iter()
                .map(|s| s.to_string())
                .collect()
        } else {
            args.column.clone()
        };
        let levels = if args.levels.is_empty() {
            DEFAULT_LEVELS.to_vec()
        } else {
            args.levels.clone()
        };
        if let Some(l) = levels.iter().find(|l| !l.is_finite()) {
            return Err(Error::Input(format!(
                "--levels {l}: must be finite numbers"
            )));
        }
        plot_sweep_dir_with(&args.path, &out, &columns, &levels, args.overwrite)?
    };
    for stem in stems {
        println!("{}.png", stem.display());
        println!("{}.svg", stem.display());
    }
    Ok(())
}

fn plot_trace(args: &PlotArgs) -> Result<PathBuf, Error> {
    let clearance = args
        .clearance
        .unwrap_or(Electromagnet::default().g0_m - 10e-6);
    if !(clearance.is_finite() && clearance > 0.0 && clearance < 0.1) {
        return Err(Error::Input(format!(
            "--clearance {clearance}: must be a length in (0, 0.1) m"
        )));
    }
    let tr = crate::trace::read(&args.path)?;
    let name = args
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trace".into());
    let dir = match &args.out {
        Some(d) => {
            std::fs::create_dir_all(d).map_err(|e| Error::io(d, e))?;
            d.clone()
        }
        None => args
            .path
            .parent()
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    let stem = dir.join(&name);
    if !args.overwrite {
        for ext in ["png", "svg"] {
            let p = dir.join(format!("{name}.{ext}"));
            if std::fs::symlink_metadata(&p).is_ok() {
                return Err(Error::Input(format!(
                    "{}: the picture exists; pass --overwrite to replace it, or choose another --out",
                    p.display()
                )));
            }
        }
    }
    let title = format!("Trace {name}");
    crate::plot::trace_picture(&stem, &title, &tr, clearance)?;
    Ok(stem)
}

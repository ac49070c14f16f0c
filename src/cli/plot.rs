//! `rotorsweep plot PATH`: the pictures of a finished sweep folder (see
//! [`crate::pictures::sweep_dir`]), or of one trace CSV written by `simulate --out` (see
//! [`plot::trace_picture`]).

use crate::pictures::sweep_dir::PlotOptions;
use model::error::Error;
use model::physics::electromagnet::Electromagnet;
use std::path::PathBuf;
use sweep::maps_spec::{self, ColourScale};

/// Flags of `plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// A finished sweep's output folder (holding sweep.toml, cases.csv and summary.json: its
    /// maps, small multiples over a third axis and line plots of a 1-D sweep), or a
    /// trace CSV written by `simulate --out` (orbits with the pole square, displacements,
    /// forces and coil currents against time).
    pub path: PathBuf,
    /// Folder for the pictures; default the sweep folder itself, or the trace's folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Touchdown clearance drawn in a trace's orbit panels as the pole square
    /// max(|x|, |y|) = clearance (m); default g0 - 10e-6 = 790e-6.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub clearance: Option<f64>,
    /// Backup ring clearance c_b drawn in a trace's orbit panels as a circle (m; MODEL.md
    /// §11); default none.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub backup_clearance: Option<f64>,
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
    /// Shade every map of a sweep folder by this numeric cases.csv column (e.g.
    /// max_current_a, sensitivity_peak_db, settling_time_s); default the sweep file's choice.
    #[arg(long, value_name = "COLUMN")]
    pub shade: Option<String>,
    /// Colour scale of the maps' shading: linear or log.
    #[arg(long, value_name = "linear|log")]
    pub scale: Option<String>,
    /// Colour range of the maps' shading, LO:HI in the column's cases.csv unit (e.g. metres);
    /// default the 2nd to 98th percentile of the stable cells.
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Draw every map also as small multiples, one panel per value of this third axis.
    #[arg(long, value_name = "AXIS")]
    pub panels: Option<String>,
    /// The metrics of every line plot (numeric cases.csv columns, comma-separated).
    #[arg(long, value_name = "COL,COL", value_delimiter = ',')]
    pub metrics: Option<Vec<String>>,
}

/// The sweep-folder flags, checked: an unknown column, a bad scale or an empty range is an
/// input error naming the flag and what is allowed.
fn plot_options(args: &PlotArgs) -> Result<PlotOptions, Error> {
    let bad = |flag: &str, m: String| Error::Input(format!("--{flag} {m}"));
    if let Some(c) = &args.shade {
        maps_spec::check_column(c).map_err(|m| bad("shade", m))?;
    }
    let scale = match &args.scale {
        None => None,
        Some(s) => Some(ColourScale::parse(s).map_err(|m| bad("scale", m))?),
    };
    let range = match &args.range {
        None => None,
        Some(r) => {
            let parsed = r
                .split_once(':')
                .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)));
            let Some((lo, hi)) = parsed else {
                return Err(bad("range", format!("{r}: must be LO:HI, two numbers")));
            };
            maps_spec::check_range(lo, hi, scale.unwrap_or_default())
                .map_err(|m| bad("range", m))?;
            Some((lo, hi))
        }
    };
    if let Some(m) = &args.metrics {
        if m.is_empty() || m.len() > maps_spec::MAX_METRICS {
            return Err(bad(
                "metrics",
                format!("give 1 to {} columns", maps_spec::MAX_METRICS),
            ));
        }
        for c in m {
            maps_spec::check_column(c).map_err(|e| bad("metrics", e))?;
        }
    }
    Ok(PlotOptions {
        shade: args.shade.clone(),
        scale,
        range,
        panels: args.panels.clone(),
        metrics: args.metrics.clone(),
    })
}

/// Runs `plot`: prints each picture written.
pub fn run(args: &PlotArgs) -> Result<(), Error> {
    let stems = if args.path.is_file() {
        if args.shade.is_some()
            || args.scale.is_some()
            || args.range.is_some()
            || args.panels.is_some()
            || args.metrics.is_some()
        {
            return Err(Error::Input(format!(
                "--shade, --scale, --range, --panels and --metrics are for sweep folders; {} is a trace file",
                args.path.display()
            )));
        }
        design_flags(args, "a trace file")?;
        vec![plot_trace(args)?]
    } else {
        if args.clearance.is_some() || args.backup_clearance.is_some() {
            return Err(Error::Input(format!(
                "--clearance and --backup-clearance are for trace files; {} is a sweep folder",
                args.path.display()
            )));
        }
        let out = args.out.clone().unwrap_or_else(|| args.path.clone());
        if sweep::refine::picture::is_refined(&args.path) {
            return refined(args, &out);
        }
        if sweep::optimize::is_optimized(&args.path) {
            return optimized(args, &out);
        }
        let opts = plot_options(args)?;
        if let Some(l) = args.levels.iter().find(|l| !l.is_finite()) {
            return Err(Error::Input(format!(
                "--levels {}: must be finite numbers",
                model::util::fmt_f64(*l)
            )));
        }
        crate::pictures::sweep_dir::plot_sweep_dir_with(
            &args.path,
            &out,
            &opts,
            &args.column,
            &args.levels,
            args.overwrite,
        )?
    };
    for stem in stems {
        println!("{}.png", stem.display());
        println!("{}.svg", stem.display());
    }
    Ok(())
}

/// Refuses the map flags for a folder that is not a plain sweep: `what` says what it is.
fn map_flags(args: &PlotArgs, what: &str) -> Result<(), Error> {
    if args.shade.is_some()
        || args.scale.is_some()
        || args.range.is_some()
        || args.panels.is_some()
        || args.metrics.is_some()
    {
        return Err(Error::Input(format!(
            "--shade, --scale, --range, --panels and --metrics are for plain sweep folders; {} is {what}",
            args.path.display()
        )));
    }
    Ok(())
}

/// `plot` of a refined sweep folder ([`crate::pictures::refined`]); the map flags do not
/// apply.
fn refined(args: &PlotArgs, out: &std::path::Path) -> Result<(), Error> {
    design_flags(args, "a refined sweep (no designs.csv)")?;
    map_flags(
        args,
        "a refined sweep (its picture shows the outcome, the computed points and the boundaries)",
    )?;
    for stem in crate::pictures::refined::plot_folder(&args.path, out, args.overwrite)? {
        println!("{}.png", stem.display());
        println!("{}.svg", stem.display());
    }
    Ok(())
}

/// `plot` of an optimisation folder ([`crate::pictures::optimized`]): its convergence and
/// candidate pictures redrawn; the map flags do not apply.
fn optimized(args: &PlotArgs, out: &std::path::Path) -> Result<(), Error> {
    design_flags(args, "an optimisation (no designs.csv)")?;
    map_flags(
        args,
        "an optimisation (its pictures are the convergence and the candidates)",
    )?;
    let (o, run) = sweep::optimize::read_folder(&args.path)?;
    let mut stems = vec![out.join("convergence")];
    if o.variables.len() == 2 {
        stems.push(out.join(format!(
            "candidates_{}__{}",
            o.variables[0].param, o.variables[1].param
        )));
    }
    if !args.overwrite {
        for st in &stems {
            plot::refuse_existing(st)?;
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    for stem in crate::pictures::optimized::draw(out, &o, &run)? {
        println!("{}.png", stem.display());
        println!("{}.svg", stem.display());
    }
    Ok(())
}

/// Refuses `--column` and `--levels` (the design maps of a tolerance study's sweep folder) for
/// a path that has no design maps, `what` it is: they would do nothing (issue 22).
fn design_flags(args: &PlotArgs, what: &str) -> Result<(), Error> {
    let flag = match (args.column.first(), args.levels.first()) {
        (Some(c), _) => format!("--column {c}"),
        (None, Some(l)) => format!("--levels {}", model::case::params::short(*l)),
        (None, None) => return Ok(()),
    };
    Err(Error::Input(format!(
        "{flag}: draws the design maps of a tolerance study's sweep folder, and {} is {what}: it would do nothing; drop it",
        args.path.display()
    )))
}

fn plot_trace(args: &PlotArgs) -> Result<PathBuf, Error> {
    let clearance = args
        .clearance
        .unwrap_or(Electromagnet::default().g0_m - 10e-6);
    if !(clearance.is_finite() && clearance > 0.0 && clearance < 0.1) {
        return Err(Error::Input(format!(
            "--clearance {}: must be a length in (0, 0.1) m",
            model::case::params::short(clearance)
        )));
    }
    if let Some(c) = args.backup_clearance
        && !(c.is_finite() && c > 0.0 && c < clearance)
    {
        return Err(Error::Input(format!(
            "--backup-clearance {}: must be a length in (0, --clearance = {}) m",
            model::case::params::short(c),
            model::case::params::short(clearance)
        )));
    }
    let tr = model::trace::read(&args.path)?;
    let name = args
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "trace".into());
    let dir = match &args.out {
        Some(d) => d.clone(),
        None => args
            .path
            .parent()
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    let stem = dir.join(&name);
    if !args.overwrite {
        plot::refuse_existing(&stem)?;
    }
    // only once the trace and the names are good: a refusal makes no folder
    if args.out.is_some() {
        model::output::refuse_dangling_link(&dir)?;
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    }
    let title = format!("Trace {name}");
    plot::trace_picture(&stem, &title, &tr, clearance, args.backup_clearance)?;
    Ok(stem)
}

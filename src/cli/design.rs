//! `rotorsweep design`: flywheel sizing for one beta or a range (paper Sec. 3.1, Tables 2, 4),
//! with the n = 2 shell mode of each rotor (paper Sec. 3.2, MODEL.md §10): its frequency at
//! rest, the stationary backward and rotating-frame forward branches at the maximum speed, and
//! the margin to the top speed, for Young's modulus `--youngs-modulus` (default 200 GPa, an
//! assumption the output states).

use model::case::params;
use model::design_table::{DESIGN_COLUMNS, design_row};
use model::error::Error;
use model::physics::flywheel::{self, FlywheelDesign};
use model::physics::shell::{DEFAULT_YOUNGS_MODULUS_PA, beta_at_unit_margin};
use model::util::fmt_f64;

/// Flags of `design`.
#[derive(Debug, Clone, clap::Args)]
pub struct DesignArgs {
    /// Radius ratio r_i/r_o in (0, 1); default 0.9 (the paper's).
    #[arg(long, allow_hyphen_values = true, value_name = "B")]
    pub beta: Option<f64>,
    /// Height (m); without it, h comes from eq. (8) for 600 Wh.
    #[arg(long, allow_hyphen_values = true, value_name = "M")]
    pub height: Option<f64>,
    /// A range of beta, START:STOP:STEP, both ends included.
    #[arg(long, allow_hyphen_values = true, value_name = "START:STOP:STEP")]
    pub beta_range: Option<String>,
    /// Young's modulus (Pa) for the shell modes; the paper gives none, so 200e9 is an
    /// assumption (every shell frequency scales with sqrt(E)).
    #[arg(long, allow_hyphen_values = true, value_name = "PA", default_value_t = DEFAULT_YOUNGS_MODULUS_PA)]
    pub youngs_modulus: f64,
    /// Output format: table or csv.
    #[arg(long, default_value = "table")]
    pub format: String,
    /// Also draw paper Fig. 4 (plane-stress radial, hoop and von Mises stresses against radius
    /// at the rotor's maximum speed) into STEM.png and STEM.svg; one beta only.
    #[arg(long, value_name = "STEM")]
    pub picture: Option<std::path::PathBuf>,
}

fn parse_range(s: &str) -> Result<Vec<f64>, Error> {
    let bad = || {
        Error::Input(format!(
            "--beta-range {s}: must be START:STOP:STEP with 0 < START <= STOP < 1 and STEP > 0"
        ))
    };
    let parts: Vec<f64> = s
        .split(':')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    let [start, stop, step] = parts[..] else {
        return Err(bad());
    };
    if !(start > 0.0 && stop < 1.0 && start <= stop && step > 0.0 && step.is_finite()) {
        return Err(bad());
    }
    let n = ((stop - start) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(Error::Input(format!(
            "--beta-range {s}: more than 100000 points"
        )));
    }
    Ok((0..=n).map(|j| start + j as f64 * step).collect())
}

/// Runs `design`, writing to stdout.
pub fn run(args: &DesignArgs) -> Result<(), Error> {
    if args.format != "table" && args.format != "csv" {
        return Err(Error::Input(format!(
            "--format {}: must be table or csv",
            args.format
        )));
    }
    let (designs, e_pa) = designs(args)?;
    if let Some(stem) = &args.picture {
        if designs.len() != 1 {
            return Err(Error::Input(
                "--picture draws one rotor: give --beta, not --beta-range".into(),
            ));
        }
        crate::paper::figures::fig04_stress(stem, &designs[0])?;
        eprintln!("picture: {0}.png, {0}.svg", stem.display());
    }
    let out = if args.format == "csv" {
        csv(&designs, e_pa)
    } else {
        table(&designs, e_pa) + &notes(&designs, e_pa, args.height.is_some())
    };
    print!("{out}");
    Ok(())
}

/// The rotors the flags ask for (each flag checked against its parameter's range) and the
/// Young's modulus (Pa).
fn designs(args: &DesignArgs) -> Result<(Vec<FlywheelDesign>, f64), Error> {
    let limit = |name: &str| params::spec(name).expect("in the table").limit;
    if let Some(h) = args.height {
        limit("height_m").check("height_m", h)?;
    }
    let e_pa = args.youngs_modulus;
    limit("youngs_modulus_pa").check("youngs_modulus_pa", e_pa)?;
    let betas = match (&args.beta_range, args.beta) {
        (Some(_), Some(_)) => {
            return Err(Error::Input(
                "--beta and --beta-range: give one, not both".into(),
            ));
        }
        (Some(r), None) => parse_range(r)?,
        (None, b) => vec![b.unwrap_or(flywheel::PAPER_BETA)],
    };
    for &b in &betas {
        limit("beta").check("beta", b)?;
    }
    let designs = betas
        .iter()
        .map(|&b| FlywheelDesign::new(b, args.height))
        .collect();
    Ok((designs, e_pa))
}

/// `--format csv`: the [`DESIGN_COLUMNS`] header, then one row per rotor.
fn csv(designs: &[FlywheelDesign], e_pa: f64) -> String {
    let names: Vec<&str> = DESIGN_COLUMNS.iter().map(|c| c.name).collect();
    let mut out = names.join(",");
    out.push('\n');
    for d in designs {
        out.push_str(
            &design_row(d, e_pa)
                .iter()
                .map(|v| fmt_f64(*v))
                .collect::<Vec<_>>()
                .join(","),
        );
        out.push('\n');
    }
    out
}

/// `--format table`: right-aligned columns headed by name and unit, one line per rotor,
/// numbers to 6 significant digits ([`model::util::sig`]; `--format csv` has them in full).
fn table(designs: &[FlywheelDesign], e_pa: f64) -> String {
    let heads: Vec<String> = DESIGN_COLUMNS
        .iter()
        .map(|c| format!("{} [{}]", c.name, c.unit))
        .collect();
    let cells: Vec<Vec<String>> = designs
        .iter()
        .map(|d| {
            design_row(d, e_pa)
                .iter()
                .zip(&DESIGN_COLUMNS)
                .map(|(v, c)| {
                    if c.scientific {
                        format!("{v:.4e}")
                    } else {
                        model::util::sig(*v)
                    }
                })
                .collect()
        })
        .collect();
    let widths: Vec<usize> = (0..DESIGN_COLUMNS.len())
        .map(|j| {
            cells
                .iter()
                .map(|r| r[j].len())
                .chain([heads[j].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |v: &[String]| {
        v.iter()
            .zip(&widths)
            .map(|(s, w)| format!("{s:>w$}"))
            .collect::<Vec<_>>()
            .join("  ")
    };
    let mut out = line(&heads);
    out.push('\n');
    for r in &cells {
        out.push_str(&line(r));
        out.push('\n');
    }
    out
}

/// The notes under the table: where h came from, the energy density of each rotor, and the
/// Young's modulus the shell columns assume.
fn notes(designs: &[FlywheelDesign], e_pa: f64, height_given: bool) -> String {
    let h_note = if height_given {
        "as given"
    } else {
        "from eq. (8) for 600 Wh"
    };
    let mut out = format!(
        "h: {h_note}. energy_wh: kinetic energy at max speed; energy density: eq. (10) = K sigma_lim/rho.\n"
    );
    for d in designs {
        out.push_str(&format!(
            "beta {:.4}: 600 Wh / m = {:.2} Wh/kg (the paper's 9.8 Wh/kg is this ratio at m = 61.2 kg); E_max/m by eq. (10) = {:.2} Wh/kg\n",
            d.beta,
            flywheel::E_MAX_WH / d.m_kg,
            d.energy_density_wh_per_kg
        ));
    }
    out.push_str(&format!(
        "shell_*: n = 2 ring mode (\"pure radial\", MODEL.md §10) of each rotor at its max speed, with E = {:.4e} Pa{} (every shell frequency scales with sqrt(E)); shell_margin = shell_f0_hz / max speed in Hz, below 1 the mode at rest lies inside the speed range.\n",
        e_pa,
        if e_pa == DEFAULT_YOUNGS_MODULUS_PA {
            " (the default: an assumption, the paper gives no E)"
        } else {
            " (as given)"
        },
    ));
    if let Some(b) = beta_at_unit_margin(e_pa) {
        out.push_str(&format!(
            "shell_margin = 1 at beta = {b:.4} with this E: thinner walls put the mode at rest inside the speed range.\n"
        ));
    }
    out
}

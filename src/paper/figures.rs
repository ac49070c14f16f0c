//! The paper's figures redrawn from rotorsweep's own results (plotters, PNG and SVG).

use crate::paper::table::Table;
use crate::pictures::sweep_dir::plot_sweep_dir;
use model::cpu::StepTrace;
use model::error::Error;
use model::physics::flywheel::FlywheelDesign;
use model::physics::material::major_loop::MajorLoop;
use model::physics::shell;
use model::trace::Trace;
use plot::{Panel, Series, Style, line_panels};
use std::path::Path;

fn series(label: &str, x: Vec<f64>, y: Vec<f64>, style: Style) -> Series {
    Series {
        label: label.into(),
        x,
        y,
        style,
    }
}

fn panel(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series,
        equal_axes: false,
    }
}

/// Max and min of `y` over consecutive whole windows of `w` samples.
fn envelope(y: &[f64], w: usize) -> (Vec<f64>, Vec<f64>) {
    y.chunks_exact(w.max(1))
        .map(|c| {
            (
                c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                c.iter().copied().fold(f64::INFINITY, f64::min),
            )
        })
        .unzip()
}

/// Paper Fig. 4: the plane-stress radial, hoop and von Mises stresses against radius at the
/// rotor's maximum speed, with sigma_lim = S_UT / SF^2 (`design --picture`, `paper`).
pub fn fig04_stress(stem: &Path, d: &FlywheelDesign) -> Result<(), Error> {
    use model::physics::flywheel::{R_O_M, rad_s_to_rpm, sigma_lim_pa, stresses_pa};
    let n = 200;
    let r: Vec<f64> = (0..=n)
        .map(|k| d.r_i_m + (R_O_M - d.r_i_m) * k as f64 / n as f64)
        .collect();
    let s: Vec<(f64, f64, f64)> = r
        .iter()
        .map(|&x| stresses_pa(x, d.beta, d.omega_max))
        .collect();
    let r_mm: Vec<f64> = r.iter().map(|x| 1e3 * x).collect();
    let mpa = |f: fn(&(f64, f64, f64)) -> f64| s.iter().map(|v| f(v) / 1e6).collect::<Vec<f64>>();
    let lim = sigma_lim_pa() / 1e6;
    line_panels(
        stem,
        &format!(
            "Plane stress at {:.0} rpm, beta = {} (paper Fig. 4)",
            rad_s_to_rpm(d.omega_max),
            model::util::fmt_f64(d.beta)
        ),
        &[panel(
            "at the maximum speed; FeCrCo 48/5, nu = 0.3, rho = 7600 kg/m^3",
            "r (mm)",
            "stress (MPa)",
            vec![
                series(
                    "von Mises, eq. (4)",
                    r_mm.clone(),
                    mpa(|v| v.2),
                    Style::solid(0),
                ),
                series(
                    "hoop, eq. (2)",
                    r_mm.clone(),
                    mpa(|v| v.1),
                    Style::dashed(1),
                ),
                series(
                    "radial, eq. (2)",
                    r_mm.clone(),
                    mpa(|v| v.0),
                    Style::dash_dotted(2),
                ),
                series(
                    &format!("sigma_lim = S_UT / SF^2 = {lim:.1} MPa"),
                    vec![r_mm[0], r_mm[n]],
                    vec![lim, lim],
                    Style::dotted(6),
                ),
            ],
        )],
    )
}

/// Fig. 3: I_p/I_t(beta) and h(beta), and beyond the paper the n = 2 shell margin (MODEL.md
/// §10, E = 200 GPa assumed) against beta with the line margin = 1.
fn fig03_design(path: &Path, designs: &[FlywheelDesign]) -> Result<(), Error> {
    let beta: Vec<f64> = designs.iter().map(|d| d.beta).collect();
    let e = shell::DEFAULT_YOUNGS_MODULUS_PA;
    let ends = match (beta.first(), beta.last()) {
        (Some(&a), Some(&b)) => vec![a, b],
        _ => Vec::new(),
    };
    line_panels(
        path,
        "Flywheel sizing for 600 Wh (paper Fig. 3, eq. 8)",
        &[
            panel(
                "(a) I_p / I_t",
                "beta = r_i / r_o (-)",
                "I_p / I_t (-)",
                vec![series(
                    "I_p / I_t",
                    beta.clone(),
                    designs.iter().map(|d| d.ip_over_it()).collect(),
                    Style::solid(0),
                )],
            ),
            panel(
                "(b) height for 600 Wh",
                "beta = r_i / r_o (-)",
                "h (mm)",
                vec![series(
                    "h, eq. (8)",
                    beta.clone(),
                    designs.iter().map(|d| 1e3 * d.h_m).collect(),
                    Style::solid(1),
                )],
            ),
            panel(
                &format!(
                    "(c) shell margin: n = 2 ring mode at rest / top speed (E = {:.0} GPa assumed)",
                    e / 1e9
                ),
                "beta = r_i / r_o (-)",
                "shell_margin (-)",
                vec![
                    series(
                        "shell_margin (MODEL.md 10)",
                        beta,
                        designs
                            .iter()
                            .map(|d| shell::ShellSummary::new(d, e).margin)
                            .collect(),
                        Style::solid(2),
                    ),
                    series("margin = 1", ends, vec![1.0, 1.0], Style::dotted(6)),
                ]
                .into_iter()
                .chain(shell::beta_at_unit_margin(e).map(|bc| {
                    series(
                        &format!("beta = {bc:.4}: margin = 1"),
                        vec![bc, bc],
                        vec![0.0, 2.0],
                        Style::dashed(1),
                    )
                }))
                .collect(),
            ),
        ],
    )
}

/// Draws every figure into `out` (replacing the sweep folders' pictures of an earlier try
/// with `resume`); returns the file names written (relative to `out`).
#[allow(clippy::too_many_arguments)]
pub fn render(
    out: &Path,
    resume: bool,
    designs: &[FlywheelDesign],
    lp: &MajorLoop,
    steps: &[Trace],
    unb: &Trace,
    step_table: &Table,
    _gains: &Table,
    _beta_gains: &Table,
) -> Result<Vec<String>, Error> {
    let mut names = Vec::new();
    let mut emit = |stem: &str| {
        names.push(format!("{stem}.png"));
        names.push(format!("{stem}.svg"));
        out.join(stem)
    };
    fig03_design(&emit("fig03_design"), designs)?;
    // Fig. 4: stresses of the paper's rotor at its maximum speed
    fig04_stress(
        &emit("fig04_stress"),
        &FlywheelDesign::new(
            model::physics::flywheel::PAPER_BETA,
            Some(model::physics::flywheel::PAPER_HEIGHT_M),
        ),
    )?;
    fig09_loop(&emit("fig09_loop"), lp)?;
    fig11_step_response(&emit("fig11_step_response"), steps)?;
    fig12_currents(&emit("fig12_currents"), steps)?;
    fig13_steady_state(&emit("fig13_steady_state"), step_table)?;
    fig14_unbalance(&emit("fig14_unbalance"), unb)?;
    // stability maps of the built-in sweeps, in their folders
    for dir in ["paper_gains_16", "paper_beta_gains"] {
        for p in plot_sweep_dir(&out.join(dir), &out.join(dir), resume)? {
            if let Ok(rel) = p.strip_prefix(out) {
                names.push(rel.display().to_string());
            }
        }
    }
    Ok(names)
}

/// A quantity of one trace row.
type Of<'a> = &'a dyn Fn(&StepTrace) -> f64;

/// Quantity `f` over every row of `tr`.
fn column(tr: &Trace, f: Of) -> Vec<f64> {
    tr.rows.iter().map(f).collect()
}

/// Fig. 9: the virgin curve and major loop of the JA material.
fn fig09_loop(path: &Path, lp: &MajorLoop) -> Result<(), Error> {
    let mut h = vec![0.0];
    let mut b = vec![0.0];
    h.extend(lp.points.iter().map(|p| p.h / 1e3));
    b.extend(lp.points.iter().map(|p| p.b));
    line_panels(
        path,
        "FeCrCo 48/5, Jiles-Atherton model (paper Fig. 9, Table 6)",
        &[panel(
            "virgin curve and major loop to 300 kA/m",
            "H (kA/m)",
            "B (T)",
            vec![series("JA model", h, b, Style::solid(0))],
        )],
    )
}

/// Quantity `f` of the step response `steps[k]` (JA, solid) and `steps[k + 1]` (linear,
/// dash-dotted).
fn ja_vs_linear(steps: &[Trace], k: usize, f: Of) -> Vec<Series> {
    vec![
        series(
            "hysteretic (JA)",
            steps[k].t.clone(),
            column(&steps[k], f),
            Style::solid(0),
        ),
        series(
            "linearised (mu_r = 13)",
            steps[k + 1].t.clone(),
            column(&steps[k + 1], f),
            Style::dash_dotted(1),
        ),
    ]
}

/// Figs. 11-12: two quantities `(what, y label, value)` of the step responses, the first in
/// panels (a) 100 N and (b) 300 N, the second in (c) and (d); JA against linear in each.
fn step_figure(
    path: &Path,
    title: &str,
    steps: &[Trace],
    quantities: [(&str, &str, Of); 2],
) -> Result<(), Error> {
    let letters = ["(a)", "(b)", "(c)", "(d)"];
    let mut panels = Vec::new();
    for (what, y_label, f) in quantities {
        for (k, force) in [(0, "100 N"), (2, "300 N")] {
            panels.push(panel(
                &format!("{} {what}, {force}", letters[panels.len()]),
                "t (s)",
                y_label,
                ja_vs_linear(steps, k, f),
            ));
        }
    }
    line_panels(path, title, &panels)
}

/// Fig. 11: displacement and bearing force at A after a force step at standstill.
fn fig11_step_response(path: &Path, steps: &[Trace]) -> Result<(), Error> {
    step_figure(
        path,
        "Response to a force step at standstill (paper Fig. 11)",
        steps,
        [
            ("displacement at A", "x_A (mm)", &|r| 1e3 * r.s[0]),
            ("bearing A force", "f_Ax (N)", &|r| r.f_amb[0]),
        ],
    )
}

/// Fig. 12: the two x-axis coil currents of bearing A after the step.
fn fig12_currents(path: &Path, steps: &[Trace]) -> Result<(), Error> {
    step_figure(
        path,
        "Coil currents of bearing A, x axis (paper Fig. 12)",
        steps,
        [
            ("i0 + ic", "current (A)", &|r| r.coil[0][0]),
            ("i0 - ic", "current (A)", &|r| r.coil[0][1]),
        ],
    )
}

/// Fig. 13: the most loaded magnet's steady force parts and currents against the step
/// amplitude, from the `paper_step` table.
fn fig13_steady_state(path: &Path, step_table: &Table) -> Result<(), Error> {
    let rows = |mat: &str| -> Vec<usize> {
        (0..step_table.len())
            .filter(|&r| step_table.get(r, "material") == mat)
            .collect()
    };
    let (ja, lin) = (rows("ja"), rows("linear"));
    // (label, rows, column, style) per series
    let lines = |entries: &[(&str, &[usize], &str, Style)]| {
        entries
            .iter()
            .map(|&(label, rs, c, style)| {
                let x = rs.iter().map(|&r| step_table.num(r, "force_n")).collect();
                let y = rs.iter().map(|&r| step_table.num(r, c)).collect();
                series(label, x, y, style)
            })
            .collect()
    };
    let total = "fig13_total_force_n";
    let current = "fig13_current_a";
    line_panels(
        path,
        "Most loaded magnet at steady state vs step amplitude (paper Fig. 13)",
        &[
            panel(
                "(a) force",
                "step force F (N)",
                "magnet force (N)",
                lines(&[
                    ("total (JA)", &ja, total, Style::line_markers(0)),
                    (
                        "residual (JA)",
                        &ja,
                        "fig13_residual_force_n",
                        Style::dash_dotted(0),
                    ),
                    (
                        "current-related (JA)",
                        &ja,
                        "fig13_current_force_n",
                        Style::dashed(0),
                    ),
                    ("total (linear)", &lin, total, Style::line_markers(1)),
                ]),
            ),
            panel(
                "(b) current",
                "step force F (N)",
                "coil current (A)",
                lines(&[
                    ("steady current (JA)", &ja, current, Style::line_markers(0)),
                    (
                        "peak current in the transient (JA)",
                        &ja,
                        "fig13_peak_current_a",
                        Style::dash_dotted(0),
                    ),
                    (
                        "steady current (linear)",
                        &lin,
                        current,
                        Style::line_markers(1),
                    ),
                ]),
            ),
        ],
    )
}

/// Fig. 14: unbalance at 18,000 rpm: the orbits, the orbit radii, and forces and currents as
/// per-revolution envelopes (the 300 Hz carrier is not legible over 0.5 s).
fn fig14_unbalance(path: &Path, unb: &Trace) -> Result<(), Error> {
    let dt_row = unb.t.get(1).copied().unwrap_or(1.0) - unb.t[0];
    let per_turn = ((60.0 / 18_000.0) / dt_row).round().max(1.0) as usize;
    let [force, current] = fig14_envelopes(unb, per_turn);
    line_panels(
        path,
        "Unbalance response at 18,000 rpm, hysteretic material (paper Fig. 14)",
        &[fig14_orbits(unb), fig14_radii(unb), force, current],
    )
}

/// Fig. 14 (a): the orbits of both bearings over the last 20% of the run.
fn fig14_orbits(unb: &Trace) -> Panel {
    let n = unb.rows.len();
    let last = n - n / 5;
    let um = |f: Of| unb.rows[last..].iter().map(f).collect::<Vec<f64>>();
    Panel {
        equal_axes: true,
        ..panel(
            "(a) orbits, last 20% of the run",
            "x (µm)",
            "y (µm)",
            vec![
                series(
                    "bearing A",
                    um(&|r| 1e6 * r.s[0]),
                    um(&|r| 1e6 * r.s[2]),
                    Style::solid(0),
                ),
                series(
                    "bearing B",
                    um(&|r| 1e6 * r.s[1]),
                    um(&|r| 1e6 * r.s[3]),
                    Style::solid(1),
                ),
            ],
        )
    }
}

/// Fig. 14 (b): the orbit radius of each bearing against time.
fn fig14_radii(unb: &Trace) -> Panel {
    panel(
        "(b) displacement magnitude",
        "t (s)",
        "orbit radius (µm)",
        vec![
            series(
                "A",
                unb.t.clone(),
                column(unb, &|r| 1e6 * (r.s[0] * r.s[0] + r.s[2] * r.s[2]).sqrt()),
                Style::solid(0),
            ),
            series(
                "B",
                unb.t.clone(),
                column(unb, &|r| 1e6 * (r.s[1] * r.s[1] + r.s[3] * r.s[3]).sqrt()),
                Style::solid(1),
            ),
        ],
    )
}

/// Fig. 14 (c), (d): the x-axis bearing force amplitude and the + coil's current range, per
/// revolution of `per_turn` rows.
fn fig14_envelopes(unb: &Trace, per_turn: usize) -> [Panel; 2] {
    let env_t: Vec<f64> = unb
        .t
        .chunks_exact(per_turn)
        .map(|c| c[c.len() / 2])
        .collect();
    let env = |f: Of| envelope(&column(unb, f), per_turn);
    let max = |label: &str, f: Of, style: Style| series(label, env_t.clone(), env(f).0, style);
    let min = |label: &str, f: Of, style: Style| series(label, env_t.clone(), env(f).1, style);
    [
        panel(
            "(c) bearing force amplitude per revolution, x axis",
            "t (s)",
            "max |f| over one turn (N)",
            vec![
                max("bearing A", &|r| r.f_amb[0].abs(), Style::solid(0)),
                max("bearing B", &|r| r.f_amb[1].abs(), Style::solid(1)),
            ],
        ),
        panel(
            "(d) coil current range per revolution, x axis (+ coil)",
            "t (s)",
            "current (A)",
            vec![
                max("bearing A, max", &|r| r.coil[0][0], Style::solid(0)),
                min("bearing A, min", &|r| r.coil[0][0], Style::dashed(0)),
                max("bearing B, max", &|r| r.coil[1][0], Style::solid(1)),
                min("bearing B, min", &|r| r.coil[1][0], Style::dashed(1)),
            ],
        ),
    ]
}

//! The paper's figures redrawn from rotorsweep's own results (plotters, PNG and SVG).

use crate::paper::table::Table;
use crate::pictures::sweep_dir::plot_sweep_dir;
use model::cpu::StepTrace;
use model::error::Error;
use model::physics::flywheel::FlywheelDesign;
use model::physics::material::major_loop::MajorLoop;
use model::physics::shell;
use model::trace::Trace;
use plot::{Line, Panel, Series, Style, line_panels, line_panels_in_columns};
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
    use model::physics::flywheel::rad_s_to_rpm;
    line_panels(
        stem,
        &format!(
            "Plane stress at {:.0} rpm, β = {} (paper Fig. 4)",
            rad_s_to_rpm(d.omega_max),
            model::util::fmt_f64(d.beta)
        ),
        &fig04_panels(d),
    )
}

/// Fig. 4's panels: (a) von Mises (solid) and hoop (dashed) stress with sigma_lim, on an axis
/// fitted to them; (b) on its own axis, the radial stress and von Mises - hoop (in a thin ring
/// the radial stress is a few MPa, so von Mises and hoop differ by about half of it and would
/// be one line on a common axis).
pub fn fig04_panels(d: &FlywheelDesign) -> Vec<Panel> {
    use model::physics::flywheel::{R_O_M, sigma_lim_pa, stresses_pa};
    let n = 200;
    let r: Vec<f64> = (0..=n)
        .map(|k| d.r_i_m + (R_O_M - d.r_i_m) * k as f64 / n as f64)
        .collect();
    let s: Vec<(f64, f64, f64)> = r
        .iter()
        .map(|&x| stresses_pa(x, d.beta, d.omega_max))
        .collect();
    let r_mm: Vec<f64> = r.iter().map(|x| 1e3 * x).collect();
    let mpa =
        |f: &dyn Fn(&(f64, f64, f64)) -> f64| s.iter().map(|v| f(v) / 1e6).collect::<Vec<f64>>();
    let lim = sigma_lim_pa() / 1e6;
    vec![
        panel(
            "(a) von Mises and hoop stress; FeCrCo 48/5, ν = 0.3, ρ = 7600 kg/m³",
            "r (mm)",
            "stress (MPa)",
            vec![
                series(
                    "von Mises, eq. (4)",
                    r_mm.clone(),
                    mpa(&|v| v.2),
                    Style::solid(0),
                ),
                series(
                    "hoop, eq. (2)",
                    r_mm.clone(),
                    mpa(&|v| v.1),
                    Style::dashed(1),
                ),
                series(
                    &format!("sigma_lim = S_UT / SF^2 = {lim:.1} MPa"),
                    vec![r_mm[0], r_mm[n]],
                    vec![lim, lim],
                    Style::dotted(6),
                ),
            ],
        ),
        panel(
            "(b) radial stress, and von Mises − hoop, on their own axis",
            "r (mm)",
            "stress (MPa)",
            vec![
                series(
                    "radial, eq. (2)",
                    r_mm.clone(),
                    mpa(&|v| v.0),
                    Style::dash_dotted(2),
                ),
                series(
                    "von Mises − hoop",
                    r_mm,
                    mpa(&|v| v.2 - v.1),
                    Style::solid(3),
                ),
            ],
        ),
    ]
}

/// Fig. 3: I_p/I_t(beta) and h(beta), and beyond the paper the n = 2 shell margin (MODEL.md
/// §10, E = 200 GPa assumed) against beta with the line margin = 1; two panels a row.
pub fn fig03_design(path: &Path, designs: &[FlywheelDesign]) -> Result<(), Error> {
    line_panels_in_columns(
        path,
        "Flywheel sizing for 600 Wh (paper Fig. 3, eq. 8)",
        &fig03_panels(designs),
        2,
    )
}

/// The legend text of the paper's design point in Fig. 3.
pub const DESIGN_POINT_LABEL: &str = "paper design, β = 0.9";

/// Fig. 3's panels over the designs `designs` (one per beta): (a) I_p/I_t, (b) h of eq. (8),
/// (c) the n = 2 shell margin with the line margin = 1 and a cross where the margin crosses
/// it; each panel marks the paper's design point beta = 0.9 (h from eq. 8) with a filled
/// circle ([`DESIGN_POINT_LABEL`]).
pub fn fig03_panels(designs: &[FlywheelDesign]) -> Vec<Panel> {
    use model::physics::flywheel::PAPER_BETA;
    let beta: Vec<f64> = designs.iter().map(|d| d.beta).collect();
    let e = shell::DEFAULT_YOUNGS_MODULUS_PA;
    let ends = match (beta.first(), beta.last()) {
        (Some(&a), Some(&b)) => vec![a, b],
        _ => Vec::new(),
    };
    let paper = FlywheelDesign::new(PAPER_BETA, None);
    let at_paper = |v: f64| {
        series(
            DESIGN_POINT_LABEL,
            vec![PAPER_BETA],
            vec![v],
            Style::markers(6),
        )
    };
    let margin = |d: &FlywheelDesign| shell::ShellSummary::new(d, e).margin;
    let x_label = "β = r_i / r_o (-)";
    let mut shell_series = vec![
        series(
            "shell_margin (MODEL.md §10)",
            beta.clone(),
            designs.iter().map(margin).collect(),
            Style::solid(2),
        ),
        series("margin = 1", ends, vec![1.0, 1.0], Style::dotted(6)),
    ];
    if let Some(bc) = shell::beta_at_unit_margin(e) {
        shell_series.push(series(
            &format!("margin = 1 at β = {bc:.4}"),
            vec![bc],
            vec![1.0],
            Style::new(Line::Crosses, 1),
        ));
    }
    shell_series.push(at_paper(margin(&paper)));
    vec![
        panel(
            "(a) I_p / I_t",
            x_label,
            "I_p / I_t (-)",
            vec![
                series(
                    "I_p / I_t",
                    beta.clone(),
                    designs.iter().map(|d| d.ip_over_it()).collect(),
                    Style::solid(0),
                ),
                at_paper(paper.ip_over_it()),
            ],
        ),
        panel(
            "(b) height for 600 Wh",
            x_label,
            "h (mm)",
            vec![
                series(
                    "h, eq. (8)",
                    beta,
                    designs.iter().map(|d| 1e3 * d.h_m).collect(),
                    Style::solid(1),
                ),
                at_paper(1e3 * paper.h_m),
            ],
        ),
        panel(
            &format!(
                "(c) shell margin: n = 2 ring mode at rest / top speed (E = {:.0} GPa assumed)",
                e / 1e9
            ),
            x_label,
            "shell_margin (-)",
            shell_series,
        ),
    ]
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
pub type Of<'a> = &'a dyn Fn(&StepTrace) -> f64;

/// Quantity `f` over every row of `tr`.
fn column(tr: &Trace, f: Of) -> Vec<f64> {
    tr.rows.iter().map(f).collect()
}

/// Fig. 9: the virgin curve and major loop of the JA material.
pub fn fig09_loop(path: &Path, lp: &MajorLoop) -> Result<(), Error> {
    line_panels(
        path,
        "FeCrCo 48/5, Jiles-Atherton model (paper Fig. 9, Table 6)",
        &[fig09_panel(lp)],
    )
}

/// Fig. 9's panel: the virgin curve (dashed, from the demagnetised state to the first +h_max)
/// and the major loop (solid, from there on) as two legend entries, with the remanence B_r
/// (square at H = 0) and the coercive field H_c (triangle at B = 0) of the descending branch.
pub fn fig09_panel(lp: &MajorLoop) -> Panel {
    let pts = &lp.points;
    let h_max = pts.iter().map(|p| p.h).fold(f64::NEG_INFINITY, f64::max);
    // the virgin curve ends at the first point at +h_max, where the loop starts
    let turn = pts.iter().position(|p| p.h >= h_max).unwrap_or(0);
    let virgin = &pts[..=turn];
    let mut h = vec![0.0];
    let mut b = vec![0.0];
    h.extend(virgin.iter().map(|p| p.h / 1e3));
    b.extend(virgin.iter().map(|p| p.b));
    let loop_h = pts[turn..].iter().map(|p| p.h / 1e3).collect();
    let loop_b = pts[turn..].iter().map(|p| p.b).collect();
    let (br, hc) = (lp.b_r_t, lp.h_c_a_per_m / 1e3);
    panel(
        "virgin curve and major loop to 300 kA/m",
        "H (kA/m)",
        "B (T)",
        vec![
            series("virgin curve", h, b, Style::dashed(1)),
            series("major loop", loop_h, loop_b, Style::solid(0)),
            series(
                &format!("B_r = {br:.3} T (H = 0)"),
                vec![0.0],
                vec![br],
                Style::new(Line::Squares, 6),
            ),
            series(
                &format!("H_c = {hc:.1} kA/m (B = 0)"),
                vec![-hc],
                vec![0.0],
                Style::new(Line::Triangles, 4),
            ),
        ],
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

/// The limit lines of one quantity of Figs. 11-12: `(label, value, style)`, drawn over the
/// whole time range of each panel.
pub type Limits<'a> = &'a [(String, f64, Style)];

/// Figs. 11-12: two quantities `(what, y label, value, limit lines)` of the step responses,
/// the first in panels (a) 100 N and (b) 300 N, the second in (c) and (d); JA against linear
/// in each.
pub fn step_panels(steps: &[Trace], quantities: [(&str, &str, Of, Limits); 2]) -> Vec<Panel> {
    let letters = ["(a)", "(b)", "(c)", "(d)"];
    let mut panels = Vec::new();
    for (what, y_label, f, limits) in quantities {
        for (k, force) in [(0, "100 N"), (2, "300 N")] {
            let t = &steps[k].t;
            let span = match (t.first(), t.last()) {
                (Some(&a), Some(&b)) => vec![a, b],
                _ => Vec::new(),
            };
            let mut ss = ja_vs_linear(steps, k, f);
            ss.extend(
                limits
                    .iter()
                    .map(|(label, v, style)| series(label, span.clone(), vec![*v; 2], *style)),
            );
            panels.push(panel(
                &format!("{} {what}, {force}", letters[panels.len()]),
                "t (s)",
                y_label,
                ss,
            ));
        }
    }
    panels
}

/// The default case's touchdown clearance (m), amplifier limit i_sat and continuous rating
/// i_max (A): the limit lines of Figs. 11-12.
fn step_limits() -> Result<(f64, f64, f64), Error> {
    let case = model::case::CaseParams::new(model::case::Scenario::Step).resolve()?;
    Ok((
        case.clearance_m,
        case.ctrl.i_sat_a,
        model::physics::controller::I_MAX_CONTINUOUS_A,
    ))
}

/// Fig. 11's panels: displacement and bearing force at A after a force step at standstill,
/// the displacement panels with the touchdown clearance (dotted, labelled with its value).
pub fn fig11_panels(steps: &[Trace]) -> Result<Vec<Panel>, Error> {
    let (clearance, _, _) = step_limits()?;
    let touchdown = [(
        format!("touchdown, clearance {:.2} mm", 1e3 * clearance),
        1e3 * clearance,
        Style::dotted(6),
    )];
    Ok(step_panels(
        steps,
        [
            (
                "displacement at A",
                "x_A (mm)",
                &|r| 1e3 * r.s[0],
                &touchdown,
            ),
            ("bearing A force", "f_Ax (N)", &|r| r.f_amb[0], &[]),
        ],
    ))
}

/// Fig. 11: displacement and bearing force at A after a force step at standstill.
pub fn fig11_step_response(path: &Path, steps: &[Trace]) -> Result<(), Error> {
    line_panels(
        path,
        "Response to a force step at standstill (paper Fig. 11)",
        &fig11_panels(steps)?,
    )
}

/// Fig. 12's panels: the two x-axis coil currents of bearing A after the step; the i0 - ic
/// panels, whose current rises, with the continuous rating i_max = 5 A and the amplifier limit
/// i_sat = 10 A (dotted and dashed black lines).
pub fn fig12_panels(steps: &[Trace]) -> Result<Vec<Panel>, Error> {
    let (_, i_sat, i_max) = step_limits()?;
    let limits = [
        (
            format!("continuous rating i_max = {i_max:.0} A"),
            i_max,
            Style::dotted(6),
        ),
        (
            format!("amplifier limit i_sat = {i_sat:.0} A"),
            i_sat,
            Style::dashed(6),
        ),
    ];
    Ok(step_panels(
        steps,
        [
            ("i0 + ic", "current (A)", &|r| r.coil[0][0], &[]),
            ("i0 - ic", "current (A)", &|r| r.coil[0][1], &limits),
        ],
    ))
}

/// Fig. 12: the two x-axis coil currents of bearing A after the step.
pub fn fig12_currents(path: &Path, steps: &[Trace]) -> Result<(), Error> {
    line_panels(
        path,
        "Coil currents of bearing A, x axis (paper Fig. 12)",
        &fig12_panels(steps)?,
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
pub fn fig14_unbalance(path: &Path, unb: &Trace) -> Result<(), Error> {
    line_panels(
        path,
        "Unbalance response at 18,000 rpm, hysteretic material (paper Fig. 14)",
        &fig14_panels(unb),
    )
}

/// The speed of the paper's unbalance case (rpm).
const UNBALANCE_RPM: f64 = 18_000.0;

/// Fig. 14's four panels of the unbalance trace `unb` (18,000 rpm).
pub fn fig14_panels(unb: &Trace) -> Vec<Panel> {
    let dt_row = unb.t.get(1).copied().unwrap_or(1.0) - unb.t.first().copied().unwrap_or(0.0);
    let per_turn = ((60.0 / UNBALANCE_RPM) / dt_row).round().max(1.0) as usize;
    let [force, current] = fig14_envelopes(unb, per_turn);
    vec![fig14_orbits(unb), fig14_radii(unb), force, current]
}

/// The rows of the last 20% of the run (the orbit's steady part).
fn last_fifth(unb: &Trace) -> &[StepTrace] {
    let n = unb.rows.len();
    &unb.rows[n - n / 5..]
}

/// Fig. 14 (a): the orbits of both bearings over the last 20% of the run.
fn fig14_orbits(unb: &Trace) -> Panel {
    let um = |f: Of| last_fifth(unb).iter().map(f).collect::<Vec<f64>>();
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

/// Fig. 14 (b): the orbit radius of each bearing against time. Its largest value is a real
/// one, the start transient as the unbalance force ramps in (the orbit overshoots its final
/// radius for a few turns): the title names it, with its time, when it lies above the largest
/// radius of the last 20% of the run.
fn fig14_radii(unb: &Trace) -> Panel {
    let radius = |r: &StepTrace| 1e6 * (r.s[1] * r.s[1] + r.s[3] * r.s[3]).sqrt();
    let (k_peak, peak) =
        unb.rows
            .iter()
            .map(radius)
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |a, (k, v)| if v > a.1 { (k, v) } else { a },
            );
    let last = last_fifth(unb)
        .iter()
        .map(radius)
        .fold(f64::NEG_INFINITY, f64::max);
    let title = if peak > last && k_peak < unb.t.len() {
        format!(
            "(b) orbit radius; start transient at B: {peak:.1} µm at {:.3} s",
            unb.t[k_peak]
        )
    } else {
        "(b) orbit radius".to_string()
    };
    panel(
        &title,
        "t (s)",
        "orbit radius (µm)",
        vec![
            series(
                "A",
                unb.t.clone(),
                column(unb, &|r| 1e6 * (r.s[0] * r.s[0] + r.s[2] * r.s[2]).sqrt()),
                Style::solid(0),
            ),
            series("B", unb.t.clone(), column(unb, &radius), Style::solid(1)),
        ],
    )
}

/// The x-axis force amplitude (N) and control current amplitude |i_c| = |i+ - i-| / 2 (A) of
/// bearing `b` (0 = A, 1 = B) over the last 20% of the run.
pub fn fig14_amplitudes(unb: &Trace, b: usize) -> (f64, f64) {
    last_fifth(unb).iter().fold((0.0f64, 0.0f64), |(f, i), r| {
        (
            f.max(r.f_amb[b].abs()),
            i.max(0.5 * (r.coil[b][0] - r.coil[b][1]).abs()),
        )
    })
}

/// |C(jΩ)| of the default PD controller `P + D jΩ / (1 + jΩ tau_d)` at the unbalance speed
/// (A/m): the control current amplitude per metre of orbit.
pub fn controller_gain_at_speed() -> f64 {
    let c = model::physics::controller::PdController::default();
    let w = model::physics::flywheel::rpm_to_rad_s(UNBALANCE_RPM);
    let (wt, d) = (w * c.tau_d_s, c.d_as_per_m / c.tau_d_s);
    // D jw / (1 + jw tau) = (D / tau) (w tau)^2 / (1 + (w tau)^2) + j (D / tau) w tau / (1 + ...)
    let re = c.p_a_per_m + d * wt * wt / (1.0 + wt * wt);
    let im = d * wt / (1.0 + wt * wt);
    re.hypot(im)
}

/// Fig. 14 (c), (d): the x-axis bearing force amplitude and the current range of the coil
/// that carries i0 + i_c, per revolution of `per_turn` rows. The force legend gives each
/// bearing's final force and control current amplitudes: at 18,000 rpm the current is the
/// controller's |C(jΩ)| times the orbit radius (about 45 A/mm), so ±0.6 A at B's 13.6 µm, and
/// the force is that current times the bearing's force per ampere (about 165 N/A).
fn fig14_envelopes(unb: &Trace, per_turn: usize) -> [Panel; 2] {
    let env_t: Vec<f64> = unb
        .t
        .chunks_exact(per_turn)
        .map(|c| c[c.len() / 2])
        .collect();
    let env = |f: Of| envelope(&column(unb, f), per_turn);
    let max = |label: &str, f: Of, style: Style| series(label, env_t.clone(), env(f).0, style);
    let min = |label: &str, f: Of, style: Style| series(label, env_t.clone(), env(f).1, style);
    let amp = |b: usize, name: &str| {
        let (f, i) = fig14_amplitudes(unb, b);
        format!(
            "bearing {name}: {f:.0} N at i_c = ±{i:.2} A ({:.0} N/A)",
            f / i
        )
    };
    [
        panel(
            &format!(
                "(c) x force amplitude per turn; i_c = |C(jΩ)| r = {:.1} A/mm × r",
                controller_gain_at_speed() / 1e3
            ),
            "t (s)",
            "max |f| over one turn (N)",
            vec![
                max(&amp(0, "A"), &|r| r.f_amb[0].abs(), Style::solid(0)),
                max(&amp(1, "B"), &|r| r.f_amb[1].abs(), Style::solid(1)),
            ],
        ),
        panel(
            "(d) current of the x coil carrying i0 + i_c, range per turn",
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

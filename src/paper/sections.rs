//! The sections of `rotorsweep paper`, one function per paper section: each runs what its
//! section needs and returns its verdict rows (and what the figures draw).

use crate::paper::study::{Run, rise_time, time_to_fraction_of_peak};
use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Table, Verdict};
use model::analysis::campbell::Source;
use model::case::{CaseParams, MaterialKind, Scenario};
use model::error::Error;
use model::output::write_atomic;
use model::physics::flywheel::{self, FlywheelDesign, rad_s_to_rpm};
use model::physics::material::JilesAtherton;
use model::physics::material::major_loop::{MajorLoop, major_loop};
use model::trace::{self, Trace};
use std::path::Path;

fn step_case(material: MaterialKind, force: f64) -> CaseParams {
    let mut p = CaseParams::new(Scenario::Step);
    p.material = material;
    p.force_n = force;
    p
}

/// The design rows' numbers (paper, measured at full precision, tolerance), in the output
/// folder.
pub const DESIGN_CSV: &str = "design_point.csv";

/// The paper's height (Table 2) and the tolerance its eq. (8) value is judged by (m).
const H_PAPER_M: f64 = 0.6;
const H_TOL_M: f64 = 0.005;

/// Sec. 3.1 (Tables 2 and 4, eq. 8-11) and the data of Fig. 3: writes `design_beta.csv`.
pub fn design(out: &Path) -> Result<(Vec<Verdict>, Vec<FlywheelDesign>), Error> {
    let mut v: Vec<Verdict> = Vec::new();
    let d = FlywheelDesign::new(flywheel::PAPER_BETA, Some(flywheel::PAPER_HEIGHT_M));
    let betas: Vec<f64> = (0..=45).map(|k| 0.5 + 0.01 * k as f64).collect();
    let designs: Vec<FlywheelDesign> = betas
        .iter()
        .map(|&b| FlywheelDesign::new(b, None))
        .collect();
    let mut csv = String::from("beta,h_m,ip_over_it,m_kg,max_rpm,energy_density_wh_per_kg\n");
    for x in &designs {
        csv.push_str(&format!(
            "{},{},{},{},{},{}\n",
            x.beta,
            x.h_m,
            x.ip_over_it(),
            x.m_kg,
            rad_s_to_rpm(x.omega_max),
            x.energy_density_wh_per_kg
        ));
    }
    write_atomic(out.join("design_beta.csv"), csv.as_bytes())?;
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
    let fig3 = "fig03_design.png";
    let mut nums = String::from("row,paper,measured,tolerance,unit\n");
    for (src, paper, val, tol, unit) in [
        ("Table 4: mass m", 61.2, d.m_kg, 0.05, "kg"),
        (
            "Table 4: polar inertia I_p",
            1.25,
            d.ip_kgm2,
            0.005,
            "kg m^2",
        ),
        (
            "Table 4: transversal inertia I_t (eq. 9 corrected)",
            2.46,
            d.it_kgm2,
            0.005,
            "kg m^2",
        ),
        ("Sec. 3.1: I_p/I_t", 0.5, d.ip_over_it(), 0.01, "-"),
        ("Sec. 3.1: shape factor K", 0.468, d.k_shape, 0.0005, "-"),
        (
            "Sec. 3.1: maximum speed",
            18_000.0,
            rad_s_to_rpm(d.omega_max),
            15.0,
            "rpm",
        ),
        (
            "Sec. 3.1: minimum speed (DoD 89%)",
            6_000.0,
            rad_s_to_rpm(d.omega_min),
            50.0,
            "rpm",
        ),
        (
            "Abstract: 600 Wh / m",
            9.8,
            flywheel::E_MAX_WH / d.m_kg,
            0.05,
            "Wh/kg",
        ),
    ] {
        nums.push_str(&format!("\"{src}\",{paper},{val},{tol},{unit}\n"));
        v.push(Verdict {
            source: src.into(),
            paper: format!("{paper} {unit}"),
            measured: format!("{val:.4} {unit} (tolerance ±{tol} {unit}; {DESIGN_CSV})"),
            level: Level::holds(close(val, paper, tol)),
            picture: if src.contains("I_p/I_t") {
                fig3.into()
            } else {
                String::new()
            },
            numbers: Vec::new(),
        });
    }
    v.push(Verdict {
        source: "eq. (10): energy density K sigma_lim / rho".into(),
        paper: "9.8 Wh/kg".into(),
        measured: format!(
            "{:.2} Wh/kg (= E/m with E = {:.1} Wh at max speed, h = 0.6 m; the paper's 9.8 is 600 Wh / 61.2 kg; {DESIGN_CSV})",
            d.energy_density_wh_per_kg, d.energy_wh
        ),
        level: Level::Differs,
        picture: String::new(),
        numbers: Vec::new(),
    });
    let h09 = FlywheelDesign::new(0.9, None).h_m;
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Table 2 / eq. (8): height for 600 Wh at beta = 0.9".into(),
        paper: "600 mm (\"the resulting height h is 600 mm\")".into(),
        measured: format!(
            "{:.1} mm from eq. (8), {} mm ({}%) below the paper's (tolerance ±{:.0} mm); \
             600 mm, which the paper and rotorsweep use, stores {:.1} Wh at max speed ({DESIGN_CSV}; {NUMBERS_CSV})",
            1e3 * h09,
            n.num("below the paper's height", 1e3 * (H_PAPER_M - h09), "mm", 1),
            n.num(
                "below the paper's height, share",
                100.0 * (H_PAPER_M - h09) / H_PAPER_M,
                "%",
                1
            ),
            1e3 * H_TOL_M,
            d.energy_wh
        ),
        level: Level::holds(close(h09, H_PAPER_M, H_TOL_M)),
        picture: fig3.into(),
        numbers: n.done(),
    });
    nums.push_str(&format!(
        "\"eq. (10): energy density\",9.8,{},0.05,Wh/kg\n\"eq. (10): kinetic energy at max speed, h = 0.6 m\",600,{},,Wh\n\"Table 2 / eq. (8): height for 600 Wh at beta = 0.9\",{},{},{},m\n",
        d.energy_density_wh_per_kg, d.energy_wh, H_PAPER_M, h09, H_TOL_M
    ));
    write_atomic(out.join(DESIGN_CSV), nums.as_bytes())?;
    v.push(fig4_verdict(&d));
    Ok((v, designs))
}

/// Sec. 3.1, Fig. 4: the plane-stress von Mises stress over the radius at maximum speed peaks
/// at the inner radius, where it equals sigma_lim = S_UT/SF^2 (eq. 5 with the safety factor).
fn fig4_verdict(d: &FlywheelDesign) -> Verdict {
    let n = 400;
    let (r_peak, s_peak) = (0..=n)
        .map(|k| d.r_i_m + (flywheel::R_O_M - d.r_i_m) * k as f64 / n as f64)
        .map(|r| (r, flywheel::stresses_pa(r, d.beta, d.omega_max).2))
        .fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    let lim = flywheel::sigma_lim_pa();
    let mut n = Numbers::default();
    Verdict {
        source: "Sec. 3.1, Fig. 4: von Mises stress against radius (plane stress)".into(),
        paper: "largest at the inner radius (judged); plane stress within 0.5% of the FE (not judged: no FE here)".into(),
        measured: format!(
            "largest {} MPa at r = {} mm (r_i = {} mm) at {} rpm; sigma_lim = {} MPa (the FE comparison is not reproduced; {NUMBERS_CSV})",
            n.num("largest von Mises stress", s_peak / 1e6, "MPa", 1),
            n.num("radius of the largest stress", 1e3 * r_peak, "mm", 1),
            n.num("inner radius r_i", 1e3 * d.r_i_m, "mm", 1),
            n.num("speed", rad_s_to_rpm(d.omega_max), "rpm", 0),
            n.num("sigma_lim = S_UT / SF^2", lim / 1e6, "MPa", 1)
        ),
        level: Level::holds(r_peak == d.r_i_m && (s_peak / lim - 1.0).abs() < 1e-9),
        picture: "fig04_stress.png".into(),
        numbers: n.done(),
    }
}

/// The largest field of the Fig. 9 loop (A/m).
const LOOP_H_MAX_A_PER_M: f64 = 3e5;

/// Fig. 9: the Jiles–Atherton major loop (Table 6); writes `loop.csv`.
pub fn major_loop_fig9(out: &Path) -> Result<(Vec<Verdict>, MajorLoop), Error> {
    let mut v: Vec<Verdict> = Vec::new();
    let lp: MajorLoop = major_loop(&JilesAtherton::default(), LOOP_H_MAX_A_PER_M, 1500);
    let mut csv = String::from("h_a_per_m,b_t,m_a_per_m\n0.0,0.0,0.0\n");
    for p in &lp.points {
        csv.push_str(&format!("{},{},{}\n", p.h, p.b, p.m));
    }
    write_atomic(out.join("loop.csv"), csv.as_bytes())?;
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Fig. 9: FeCrCo 48/5 loop (JA, Table 6)".into(),
        paper: "semi-hard loop (VSM measurement and JA fit)".into(),
        measured: format!(
            "B_max {} T at {} kA/m, B_r {} T, H_c {} kA/m (the loop in loop.csv; B_r and H_c in {NUMBERS_CSV})",
            n.num("B_max at the loop's largest field", lp.b_max_t, "T", 3),
            n.num("the loop's largest field", LOOP_H_MAX_A_PER_M / 1e3, "kA/m", 0),
            n.num("remanence B_r", lp.b_r_t, "T", 3),
            n.num("coercivity H_c", lp.h_c_a_per_m / 1e3, "kA/m", 1)
        ),
        level: Level::Shown,
        picture: "fig09_loop.png".into(),
        numbers: n.done(),
    });
    Ok((v, lp))
}

/// The traced step cases' metrics and timings (the numbers of the Figs. 11-12 rows).
pub const TRACE_STEP_CSV: &str = "trace_step_metrics.csv";
/// The traced unbalance case's metrics (the numbers of the Fig. 14 rows).
pub const TRACE_UNBALANCE_CSV: &str = "trace_unbalance_metrics.csv";
/// The timing columns of [`TRACE_STEP_CSV`] (s, A/s, s; 100 N cases only).
const TIMING_NAMES: [&str; 3] = [
    "force_half_change_s",
    "max_control_current_rate_a_per_s",
    "control_current_half_peak_s",
];

/// Writes [`TRACE_STEP_CSV`]: the four traced steps (JA and linear at 100 N, then at 300 N)
/// with the 100 N cases' timings (NaN at 300 N).
fn write_step_metrics(out: &Path, traces: &[Trace], timing: [[f64; 3]; 2]) -> Result<(), Error> {
    let names = ["ja_100n", "linear_100n", "ja_300n", "linear_300n"];
    let rows: Vec<_> = (0..4)
        .map(|k| {
            let extra = timing.get(k).map_or(vec![f64::NAN; 3], |t| t.to_vec());
            (names[k].to_string(), &traces[k].metrics, extra)
        })
        .collect();
    crate::paper::study::write_trace_metrics(out, TRACE_STEP_CSV, &TIMING_NAMES, &rows)
}

/// Sec. 5.1: the step sweep and the traced 100 N / 300 N steps (Figs. 11-12), then Fig. 13.
pub fn step_response(run: &Run) -> Result<(Vec<Verdict>, Vec<Trace>, Table), Error> {
    let mut v: Vec<Verdict> = Vec::new();
    let info = run.backend.info();
    run.say(&format!(
        "step sweep (F = 50..300 N, JA and linear) on {} {}",
        info.backend, info.precision
    ));
    let steps = run.sweep(0)?;
    run.say("traces: 100 N and 300 N, JA and linear");
    let mut traces = Vec::new();
    for (mat, f) in [
        (MaterialKind::Ja, 100.0),
        (MaterialKind::Linear, 100.0),
        (MaterialKind::Ja, 300.0),
        (MaterialKind::Linear, 300.0),
    ] {
        let tr = trace::trace(&step_case(mat, f), 10)?;
        trace::write(
            &run.out
                .join(format!("trace_step_{}_{}n.csv", mat.name(), f as u32)),
            &tr,
        )?;
        traces.push(tr);
    }
    let fx = |tr: &Trace| tr.rows.iter().map(|r| r.f_amb[0]).collect::<Vec<f64>>();
    let t_step = model::case::DEFAULT_T_STEP_S;
    let (f_ja, f_lin) = (
        rise_time(&traces[0].t, &fx(&traces[0]), t_step, 0.5),
        rise_time(&traces[1].t, &fx(&traces[1]), t_step, 0.5),
    );
    let mut n11 = Numbers::default();
    v.push(Verdict {
        source: "Sec. 5.1, Fig. 11c: with hysteresis the bearing force rises more slowly".into(),
        paper: "JA force lags the linear one".into(),
        measured: format!(
            "{} N: f_Ax reaches half its final change {:.1} ms after the step (JA) vs {:.1} ms (linear) ({TRACE_STEP_CSV}; {NUMBERS_CSV})",
            n11.num("step force", 100.0, "N", 0),
            1e3 * f_ja,
            1e3 * f_lin
        ),
        level: Level::holds(f_ja > f_lin),
        picture: "fig11_step_response.png".into(),
        numbers: n11.done(),
    });
    let (row, [r_ja, r_lin], [c_ja, c_lin]) = current_change_row(&traces, t_step);
    v.push(row);
    for (k, f) in [(0usize, 100.0), (2, 300.0)] {
        let (a, b) = (
            traces[k].metrics.peak_x_a_m,
            traces[k + 1].metrics.peak_x_a_m,
        );
        v.push(Verdict {
            source: format!("Sec. 5.1, Fig. 11: peak displacement larger with hysteresis ({f} N)"),
            paper: "JA peak > linear peak".into(),
            measured: format!(
                "peak x_A {:.3} mm (JA) vs {:.3} mm (linear) ({TRACE_STEP_CSV})",
                1e3 * a,
                1e3 * b
            ),
            level: Level::holds(a > b),
            picture: "fig11_step_response.png".into(),
            numbers: Vec::new(),
        });
    }
    let m300 = &traces[2].metrics;
    v.push(Verdict {
        source: "Sec. 5.1, Fig. 12b: at 300 N the coil current saturates at 10 A".into(),
        paper: "10 A".into(),
        measured: format!(
            "max coil current {:.3} A, saturated {:.1}% of steps ({TRACE_STEP_CSV})",
            m300.max_current_a,
            100.0 * m300.saturated_fraction
        ),
        level: Level::holds(m300.saturated && (m300.max_current_a - 10.0).abs() < 1e-9),
        picture: "fig12_currents.png".into(),
        numbers: Vec::new(),
    });
    write_step_metrics(
        run.out,
        &traces,
        [[f_ja, r_ja, c_ja], [f_lin, r_lin, c_lin]],
    )?;
    v.extend(crate::paper::steady::fig13_rows(run.out, &steps)?);
    Ok((v, traces, steps))
}

/// The control current `(i_plus - i_minus) / 2` of bearing A's x loop of a trace (A).
fn control_current(tr: &Trace) -> Vec<f64> {
    tr.rows
        .iter()
        .map(|r| 0.5 * (r.coil[0][0] - r.coil[0][1]))
        .collect()
}

/// The Fig. 12 row of the 100 N traces (JA `traces[0]`, linear `traces[1]`), with the largest
/// rates of change of the control current and its half-peak times (JA, linear).
fn current_change_row(traces: &[Trace], t_step: f64) -> (Verdict, [f64; 2], [f64; 2]) {
    // "the current change is quicker": the largest rate of change of the control current in
    // the transient (the first 0.1 s after the step)
    let max_rate = |tr: &Trace| {
        let y = control_current(tr);
        (1..y.len())
            .filter(|&k| tr.t[k] > t_step && tr.t[k] < t_step + 0.1)
            .map(|k| ((y[k] - y[k - 1]) / (tr.t[k] - tr.t[k - 1])).abs())
            .fold(0.0f64, f64::max)
    };
    let (r_ja, r_lin) = (max_rate(&traces[0]), max_rate(&traces[1]));
    let (c_ja, c_lin) = (
        time_to_fraction_of_peak(&traces[0].t, &control_current(&traces[0]), t_step, 0.5),
        time_to_fraction_of_peak(&traces[1].t, &control_current(&traces[1]), t_step, 0.5),
    );
    // the main quantity is the time (quicker = sooner); the peak rate is the second
    let (sooner, steeper) = (c_ja < c_lin, r_ja > r_lin);
    let (level, why) = match (sooner, steeper) {
        (true, true) => (Level::Agrees, "sooner and steeper"),
        (true, false) => (Level::Partly, "partly: sooner, but not steeper"),
        (false, true) => (
            Level::Differs,
            "differs: steeper, but the main measure, the time, says slower",
        ),
        (false, false) => (Level::Differs, "differs: later and less steep"),
    };
    let mut n12 = Numbers::default();
    let row = Verdict {
        source: "Sec. 5.1, Fig. 12: with hysteresis the current changes faster".into(),
        paper: "JA current change quicker".into(),
        measured: format!(
            "{} N: the control current reaches half its peak {:.1} ms after the step (JA) vs {:.1} ms (linear); largest |d i_c/dt| in the transient {:.0} A/s (JA) vs {:.0} A/s (linear); {why} ({TRACE_STEP_CSV}; {NUMBERS_CSV})",
            n12.num("step force", 100.0, "N", 0),
            1e3 * c_ja,
            1e3 * c_lin,
            r_ja,
            r_lin,
        ),
        level,
        picture: "fig12_currents.png".into(),
        numbers: n12.done(),
    };
    (row, [r_ja, r_lin], [c_ja, c_lin])
}

/// Sec. 5.2 (Fig. 14): the unbalance sweep and the traced JA case at 18,000 rpm; n_cells 16
/// against 4.
pub fn unbalance(run: &Run) -> Result<(Vec<Verdict>, Trace), Error> {
    let mut v: Vec<Verdict> = Vec::new();
    run.say("unbalance sweep (18,000 rpm, JA and linear, n_cells 4 and 16)");
    let unb = run.sweep(1)?;
    let mut p = CaseParams::new(Scenario::Unbalance);
    p.material = MaterialKind::Ja;
    let tr_unb = trace::trace(&p, 5)?;
    trace::write(&run.out.join("trace_unbalance_ja_18000rpm.csv"), &tr_unb)?;
    let m = &tr_unb.metrics;
    crate::paper::study::write_trace_metrics(
        run.out,
        TRACE_UNBALANCE_CSV,
        &[],
        &[("ja_18000rpm".into(), m, vec![])],
    )?;
    v.push(Verdict {
        source: "Sec. 5.2, Fig. 14a-b: steady orbit an order of magnitude below the 0.8 mm gap"
            .into(),
        paper: "< 0.08 mm".into(),
        measured: format!(
            "final orbit A {:.1} µm, B {:.1} µm ({TRACE_UNBALANCE_CSV})",
            1e6 * m.final_orbit_a_m,
            1e6 * m.final_orbit_b_m
        ),
        level: Level::holds(m.final_orbit_a_m.max(m.final_orbit_b_m) < 8e-5),
        picture: "fig14_unbalance.png".into(),
        numbers: Vec::new(),
    });
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Sec. 5.2, Fig. 14a-b: the larger orbit is at bearing B".into(),
        paper: "B > A".into(),
        measured: format!(
            "B / A = {} ({TRACE_UNBALANCE_CSV}; {NUMBERS_CSV})",
            n.num(
                "final orbit B / final orbit A",
                m.final_orbit_b_m / m.final_orbit_a_m,
                "-",
                2
            )
        ),
        level: Level::holds(m.final_orbit_b_m > m.final_orbit_a_m),
        picture: "fig14_unbalance.png".into(),
        numbers: n.done(),
    });
    v.push(Verdict {
        source: "Sec. 5.2, Fig. 14e-f: currents below the 5 A continuous rating".into(),
        paper: "< 5 A".into(),
        measured: format!(
            "max coil current {:.2} A ({TRACE_UNBALANCE_CSV})",
            m.max_current_a
        ),
        level: Level::holds(m.max_current_a < 5.0),
        picture: "fig14_unbalance.png".into(),
        numbers: Vec::new(),
    });
    let orbit_b = |mat: &str, cells: &str| {
        (0..unb.len())
            .find(|&r| unb.get(r, "material") == mat && unb.get(r, "n_cells") == cells)
            .map(|r| unb.num(r, "final_orbit_b_m"))
            .unwrap_or(f64::NAN)
    };
    v.push(Verdict {
        source: "Beyond the paper: ring resolution n_cells 16 vs 4 at 18,000 rpm (JA)".into(),
        paper: "(4 cells: one hop per quarter turn)".into(),
        measured: format!(
            "final orbit B {:.2} µm (4 cells) vs {:.2} µm (16 cells); linear material {:.2} µm (paper_unbalance/cases.csv)",
            1e6 * orbit_b("ja", "4"),
            1e6 * orbit_b("ja", "16"),
            1e6 * orbit_b("linear", "4")
        ),
        level: Level::New,
        picture: String::new(),
        numbers: Vec::new(),
    });
    Ok((v, tr_unb))
}

/// Beyond the paper: the 16 x 16 gains map and the 8 x 16 beta x P map.
pub fn maps(run: &Run) -> Result<(Vec<Verdict>, Table, Table), Error> {
    let mut v: Vec<Verdict> = Vec::new();
    let info = run.backend.info();
    run.say(&format!(
        "gains map 16 x 16 on {} {}",
        info.backend, info.precision
    ));
    let gains = run.sweep(2)?;
    let count = |t: &Table, o: &str| (0..t.len()).filter(|&r| t.get(r, "outcome") == o).count();
    let paper_zone = model::analysis::linear::analyse(
        &CaseParams::new(Scenario::Step).resolve()?,
        &Default::default(),
    );
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Beyond the paper: P x D map of the 100 N step with hysteresis (16 x 16)".into(),
        paper: "(one gain set: P = 12039 A/m, D = 111 A s/m)".into(),
        measured: format!(
            "{} stable, {} unsettled, {} touchdown, {} diverged (paper_gains_16/cases.csv); the paper's gains, linear model at standstill: max Re {} 1/s, sensitivity peak {} dB (ISO 14839-3 zone {}; {NUMBERS_CSV})",
            n.count("cells stable", count(&gains, "stable")),
            n.count("cells unsettled", count(&gains, "unsettled")),
            n.count("cells touchdown", count(&gains, "touchdown")),
            n.count("cells diverged", count(&gains, "diverged")),
            n.num(
                "paper gains: largest real part of the eigenvalues",
                paper_zone.max_re_eig_per_s,
                "1/s",
                1
            ),
            n.num(
                "paper gains: sensitivity peak",
                paper_zone.sensitivity_peak_db,
                "dB",
                2
            ),
            n.word("paper gains: ISO 14839-3 zone", paper_zone.iso_zone)
        ),
        level: Level::New,
        picture: "paper_gains_16/map_p_a_per_m__d_as_per_m.png".into(),
        numbers: n.done(),
    });
    run.say(&format!(
        "beta x P map 8 x 16 on {} {}",
        info.backend, info.precision
    ));
    let bg = run.sweep(3)?;
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Beyond the paper: beta x P at each rotor's maximum speed (8 x 16, unbalance)"
            .into(),
        paper: "(beta = 0.9 only)".into(),
        measured: format!(
            "{} stable, {} unsettled, {} touchdown, {} diverged (paper_beta_gains/cases.csv; {NUMBERS_CSV})",
            n.count("cells stable", count(&bg, "stable")),
            n.count("cells unsettled", count(&bg, "unsettled")),
            n.count("cells touchdown", count(&bg, "touchdown")),
            n.count("cells diverged", count(&bg, "diverged"))
        ),
        level: Level::New,
        picture: "paper_beta_gains/map_beta__p_a_per_m.png".into(),
        numbers: n.done(),
    });
    Ok((v, gains, bg))
}

/// Sec. 3.2 and Fig. 5: the Campbell diagram of the paper's design point (JA bearing, rigid-body
/// modes and the n = 2, 3 shell modes, stationary frame) into `out/campbell/`, its critical
/// speeds and the linear model's worst case over the operating speed range, then the shell-mode
/// rows (MODEL.md §10) with the beta x P cells they rule out. Returns the rows and the pictures.
pub fn rotor_modes(run: &Run, beta_gains: &Table) -> Result<(Vec<Verdict>, Vec<String>), Error> {
    use model::analysis::linear::{IsoZones, SpeedRange, analyse_with};
    use model::physics::shell::{DEFAULT_YOUNGS_MODULUS_PA, Frame};
    run.say("Campbell diagram of the design point");
    let case = CaseParams::new(Scenario::Unbalance).resolve()?;
    let rpms = model::analysis::campbell::default_rpms(&case);
    let (c, _) = plot::campbell::write_campbell(
        &run.out.join("campbell"),
        &case,
        &rpms,
        &model::analysis::campbell::ENGINE_ORDERS,
        Frame::Stationary,
        false,
    )?;
    let picture = "campbell/campbell.png";
    let lin = analyse_with(&case, &IsoZones::default(), Some(&SpeedRange::default()));
    let criticals = crossings_text(&c, Source::Rotor, |k| {
        format!("{:.0} ({} {})", k.rpm, k.whirl.name(), k.mode)
    });
    let mut n = Numbers::default();
    let k = format!(
        "k_i {} N/A, k_x {} N/m",
        n.num("current stiffness k_i at the bias state", lin.k_i, "N/A", 2),
        n.num(
            "position stiffness k_x at the bias state",
            lin.k_x,
            "N/m",
            0
        )
    );
    let worst = match lin.worst.as_ref() {
        None => "not computed".to_string(),
        Some(w) => format!(
            "worst over {} rpm: sensitivity peak {} dB (zone {}) at {} rpm, least damping ratio {} ({NUMBERS_CSV})",
            speed_range(&mut n, &case),
            n.num("worst sensitivity peak", w.sensitivity_peak_db, "dB", 2),
            n.word("worst ISO 14839-3 zone", w.iso_zone),
            n.num("speed of the worst sensitivity peak", w.at_rpm, "rpm", 0),
            n.num(
                "least damping ratio over the range",
                w.min_damping_ratio,
                "-",
                4
            )
        ),
    };
    let mut v = vec![Verdict {
        source:
            "Beyond the paper: Campbell diagram of the design point (JA bearing, 0 to max speed)"
                .into(),
        paper: "(rigid rotor assumed; no Campbell diagram of the bearing modes)".into(),
        measured: format!(
            "{k} about the bias state; rotor-mode critical speeds in rpm (engine-order crossings by root finding, campbell/critical_speeds.csv): {criticals}; {worst}",
        ),
        level: Level::New,
        picture: picture.into(),
        numbers: n.done(),
    }];
    let mut n = Numbers::default();
    v.push(Verdict {
        source: "Sec. 3.2 / Fig. 5: shell-mode branches against the engine orders (stationary frame)"
            .into(),
        paper: "(not stated; the backward branches meet the 1x line in Fig. 5)".into(),
        measured: format!(
            "crossings in rpm (root finding on the closed form of MODEL.md §10, campbell/critical_speeds.csv): {}; the operating range is {} rpm; {} ({NUMBERS_CSV})",
            crossings_text(&c, Source::Shell, |k| format!(
                "{:.0} ({} {})",
                k.rpm,
                k.mode.replace('_', " "),
                if k.whirl == model::analysis::campbell::Whirl::Forward { "FW" } else { "BW" }
            )),
            speed_range(&mut n, &case),
            crate::paper::shell::e_note(&mut n, case.youngs_modulus_pa)
        ),
        // the ring model with an assumed E against the paper's 3-D FE, as the shell rows
        level: Level::NotComparable,
        picture: picture.into(),
        numbers: n.done(),
    });
    v.extend(crate::paper::shell::shell_verdicts(
        DEFAULT_YOUNGS_MODULUS_PA,
        beta_gains,
        picture,
    ));
    Ok((v, vec![picture.into(), "campbell/campbell.svg".into()]))
}

/// The operating speed range of `case`, `5967-17990` (rpm), recorded in `n`.
fn speed_range(n: &mut Numbers, case: &model::case::Case) -> String {
    format!(
        "{}-{}",
        n.num(
            "operating range: lowest speed",
            flywheel::rad_s_to_rpm(case.design.omega_min),
            "rpm",
            0
        ),
        n.num(
            "operating range: top speed",
            flywheel::rad_s_to_rpm(case.design.omega_max),
            "rpm",
            0
        )
    )
}

/// The crossings of `c` from `source`, per engine order: `1x: A, B; 2x: C` with each crossing
/// written by `one`; `none` when there are none.
fn crossings_text(
    c: &model::analysis::campbell::Campbell,
    source: Source,
    one: impl Fn(&model::analysis::campbell::Critical) -> String,
) -> String {
    let mut parts = Vec::new();
    for &k in &c.orders {
        let these: Vec<String> = c
            .criticals
            .iter()
            .filter(|x| x.source == source && x.order == k)
            .map(&one)
            .collect();
        if !these.is_empty() {
            parts.push(format!("{k}x: {}", these.join(", ")));
        }
    }
    if parts.is_empty() {
        "none".into()
    } else {
        parts.join("; ")
    }
}

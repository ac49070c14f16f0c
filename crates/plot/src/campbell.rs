//! The Campbell diagram picture (issue 10 item 4): (a) whirl frequency against speed, forward
//! and backward whirl in two colours, the synchronous line `f = rpm/60` and its crossings
//! (critical speeds); (b) the rotor's n = 2, 3 shell modes (MODEL.md §10, paper Fig. 5) with
//! the 1x line, in the stationary frame or the rotating one; (c) the damping ratio of the
//! rigid-body modes.

use crate::figure::{Panel, Series, Style};
use crate::lines::line_panels;
use model::analysis::campbell::{Campbell, Source, Whirl, campbell_orders};
use model::case::Case;
use model::error::Error;
use model::physics::shell::{Frame, ShellCurve, campbell_curves};
use std::path::{Path, PathBuf};

/// Computes the Campbell diagram of `case` at `rpms` (crossings of the engine orders
/// `orders`) and writes `dir/campbell.csv` (every mode
/// at every speed), `dir/critical_speeds.csv`, `dir/shell_modes.csv` (the n = 2, 3 shell
/// branches in `frame`, with the case's `youngs_modulus_pa`), `dir/campbell.png` and
/// `dir/campbell.svg` (`dir` is created if missing). Returns the diagram and the paths written
/// (`campbell` and `paper` share it).
pub fn write_campbell(
    dir: &Path,
    case: &Case,
    rpms: &[f64],
    orders: &[u32],
    frame: Frame,
) -> Result<(Campbell, Vec<PathBuf>), Error> {
    let c = campbell_orders(case, rpms, orders);
    let omegas: Vec<f64> = rpms
        .iter()
        .map(|&r| model::physics::flywheel::rpm_to_rad_s(r))
        .collect();
    let shells = campbell_curves(&case.design, case.youngs_modulus_pa, &omegas, frame);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let modes = dir.join("campbell.csv");
    let crit = dir.join("critical_speeds.csv");
    let shell = dir.join("shell_modes.csv");
    let title = format!(
        "Campbell diagram ({} material, P = {} A/m, D = {} A s/m, beta = {})",
        case.material_kind.name(),
        case.ctrl.p_a_per_m,
        case.ctrl.d_as_per_m,
        case.design.beta
    );
    campbell_picture(&dir.join("campbell"), &title, &c, &shells, rpms)?;
    model::output::write_atomic(&modes, c.modes_csv().as_bytes())?;
    model::output::write_atomic(&crit, c.criticals_csv().as_bytes())?;
    model::output::write_atomic(&shell, shell_csv(&shells, rpms).as_bytes())?;
    let files = vec![
        modes,
        crit,
        shell,
        dir.join("campbell.png"),
        dir.join("campbell.svg"),
    ];
    Ok((c, files))
}

/// `rpm,frame,mode,n,fw_hz,bw_hz`: each shell mode's branches at each speed.
fn shell_csv(shells: &[ShellCurve], rpms: &[f64]) -> String {
    use model::util::fmt_f64;
    let mut s = String::from("rpm,frame,mode,n,fw_hz,bw_hz\n");
    for c in shells {
        for (k, r) in rpms.iter().enumerate() {
            s.push_str(&format!(
                "{},{},{},{},{},{}\n",
                fmt_f64(*r),
                c.frame.name(),
                c.mode.kind.paper_name().replace(' ', "_"),
                c.mode.n,
                fmt_f64(c.fw_hz[k]),
                fmt_f64(c.bw_hz[k])
            ));
        }
    }
    s
}

/// Draws `c` and the shell curves `shells` (at the speeds `rpms`) into `<stem>.png` and
/// `<stem>.svg` under `title`.
pub fn campbell_picture(
    stem: &Path,
    title: &str,
    c: &Campbell,
    shells: &[ShellCurve],
    rpms: &[f64],
) -> Result<(), Error> {
    let mut freq = Vec::new();
    let mut damp = Vec::new();
    // backward first, so the forward half of a degenerate pair is drawn on top
    for (colour, whirl) in [(1, Whirl::Backward), (0, Whirl::Forward)] {
        let (mut x, mut f, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for p in &c.points {
            for m in p.modes.iter().filter(|m| m.whirl == whirl) {
                x.push(p.rpm);
                f.push(m.freq_hz);
                z.push(m.damping_ratio);
            }
        }
        freq.push(Series {
            label: format!("{} whirl", whirl.name()),
            x: x.clone(),
            y: f,
            style: Style::markers(colour),
        });
        damp.push(Series {
            label: format!("{} whirl", whirl.name()),
            x,
            y: z,
            style: Style::markers(colour),
        });
    }
    let (lo, hi) = (
        c.points.first().map_or(0.0, |p| p.rpm),
        c.points.last().map_or(0.0, |p| p.rpm),
    );
    freq.push(Series {
        label: "1x (rpm/60)".into(),
        x: vec![lo, hi],
        y: vec![lo / 60.0, hi / 60.0],
        style: Style::dashed(6),
    });
    let one_x: Vec<_> = c
        .criticals
        .iter()
        .filter(|k| k.order == 1 && k.source == Source::Rotor)
        .collect();
    if !one_x.is_empty() {
        freq.push(Series {
            label: "critical speeds".into(),
            x: one_x.iter().map(|k| k.rpm).collect(),
            y: one_x.iter().map(|k| k.freq_hz).collect(),
            style: Style::markers(4),
        });
    }
    // Paper Fig. 5: the shell modes against speed with the 1x line, one colour per mode,
    // forward branch solid and backward dashed (one legend entry per mode).
    let mut shell = vec![Series {
        label: "1x (rpm/60)".into(),
        x: vec![lo, hi],
        y: vec![lo / 60.0, hi / 60.0],
        style: Style::dashed(6),
    }];
    for (k, sc) in shells.iter().enumerate() {
        for (label, y, line) in [
            (sc.label(), &sc.fw_hz, Style::solid(2 + k)),
            (String::new(), &sc.bw_hz, Style::dashed(2 + k)),
        ] {
            shell.push(Series {
                label,
                x: rpms.to_vec(),
                y: y.clone(),
                style: line,
            });
        }
    }
    let frame = match shells.first().map(|s| s.frame) {
        Some(Frame::Rotating) => "rotating frame",
        _ => "stationary frame",
    };
    let mut panels = vec![Panel {
        title: "(a) rigid-body whirl frequencies and the 1x line".into(),
        x_label: "speed (rpm)".into(),
        y_label: "frequency (Hz)".into(),
        series: freq,
        equal_axes: false,
    }];
    if !shells.is_empty() {
        panels.push(Panel {
            title: format!("(b) shell modes, {frame}: forward solid, backward dashed"),
            x_label: "speed (rpm)".into(),
            y_label: "frequency (Hz)".into(),
            series: shell,
            equal_axes: false,
        });
    }
    panels.push(Panel {
        title: format!(
            "({}) damping ratio of the rigid-body modes",
            if shells.is_empty() { 'b' } else { 'c' }
        ),
        x_label: "speed (rpm)".into(),
        y_label: "damping ratio -Re/|lambda| (-)".into(),
        series: damp,
        equal_axes: false,
    });
    line_panels(stem, title, &panels)
}

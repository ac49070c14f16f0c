//! The Campbell diagram picture (issue 10 item 4): (a) whirl frequency against speed, forward
//! and backward whirl in two colours, the synchronous line `f = rpm/60` and its crossings
//! (critical speeds); (b) the damping ratio of the same modes.

use super::{Panel, Series, Style, line_panels};
use crate::analysis::campbell::{Campbell, Whirl, campbell};
use crate::case::Case;
use crate::error::Error;
use std::path::{Path, PathBuf};

/// Computes the Campbell diagram of `case` at `rpms` and writes `dir/campbell.csv` (every mode
/// at every speed), `dir/critical_speeds.csv`, `dir/campbell.png` and `dir/campbell.svg`
/// (`dir` is created if missing). Returns the diagram and the paths written (`campbell` and
/// `paper` share it).
pub fn write_campbell(
    dir: &Path,
    case: &Case,
    rpms: &[f64],
) -> Result<(Campbell, Vec<PathBuf>), Error> {
    let c = campbell(case, rpms);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let modes = dir.join("campbell.csv");
    let crit = dir.join("critical_speeds.csv");
    let title = format!(
        "Campbell diagram ({} material, P = {} A/m, D = {} A s/m, beta = {})",
        case.material_kind.name(),
        case.ctrl.p_a_per_m,
        case.ctrl.d_as_per_m,
        case.design.beta
    );
    campbell_picture(&dir.join("campbell"), &title, &c)?;
    crate::output::write_atomic(&modes, c.modes_csv().as_bytes())?;
    crate::output::write_atomic(&crit, c.criticals_csv().as_bytes())?;
    let files = vec![
        modes,
        crit,
        dir.join("campbell.png"),
        dir.join("campbell.svg"),
    ];
    Ok((c, files))
}

/// Draws `c` into `<stem>.png` and `<stem>.svg` under `title`.
pub fn campbell_picture(stem: &Path, title: &str, c: &Campbell) -> Result<(), Error> {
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
    if !c.criticals.is_empty() {
        freq.push(Series {
            label: "critical speeds".into(),
            x: c.criticals.iter().map(|k| k.rpm).collect(),
            y: c.criticals.iter().map(|k| k.freq_hz).collect(),
            style: Style::markers(4),
        });
    }
    let panels = [
        Panel {
            title: "(a) whirl frequency".into(),
            x_label: "speed (rpm)".into(),
            y_label: "frequency (Hz)".into(),
            series: freq,
            equal_axes: false,
        },
        Panel {
            title: "(b) damping ratio".into(),
            x_label: "speed (rpm)".into(),
            y_label: "damping ratio -Re/|lambda| (-)".into(),
            series: damp,
            equal_axes: false,
        },
    ];
    line_panels(stem, title, &panels)
}

//! The Campbell diagram picture (issues 10 and 30): (a) the rotor modes' whirl frequency
//! against speed, forward and backward whirl in two colours, the engine-order lines
//! `f = k rpm/60` (1x solid, 2x dash-dotted, 4x dotted, black) and their crossings (critical
//! speeds, squares), the operating speed range `Omega_min` to `Omega_max` shaded; (b) the same
//! zoomed below 15 Hz (or 1.25 times the highest rotor crossing below 60 Hz), where the
//! bearing modes and their crossings sit; (c) the rotor's n = 2, 3 shell modes (MODEL.md §10,
//! paper Fig. 5) with the same lines, in the stationary frame (with their crossings) or the
//! rotating one; (d) the damping ratio of the rotor modes.
//!
//! A rotor mode is an oscillating eigenvalue whose rotor participation (the share of the
//! rotor's displacement and velocity states in its participation factors `|w_k v_k|`,
//! [`model::analysis::campbell`]) is at least
//! [`model::analysis::campbell::ROTOR_MODE_MIN`] = 0.5; the others (the
//! controller filter's, the sensor's, the delay's and the amplifier's poles, some near-real
//! pairs of damping ratio about 1) are drawn only with `all_modes`, in grey, without a whirl
//! direction.

use crate::figure::{Panel, Series, Style};
use crate::lines::line_panels;
use model::analysis::campbell::{Campbell, Source, Whirl, campbell_orders};
use model::case::Case;
use model::error::Error;
use model::physics::flywheel::rad_s_to_rpm;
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
    all_modes: bool,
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
    let options = PictureOptions {
        all_modes,
        range_rpm: Some((
            rad_s_to_rpm(case.design.omega_min),
            rad_s_to_rpm(case.design.omega_max),
        )),
    };
    campbell_picture(&dir.join("campbell"), &title, &c, &shells, rpms, &options)?;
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

/// What [`campbell_picture`] draws besides the diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PictureOptions {
    /// Draw every oscillating eigenvalue (grey where the rotor participation is below
    /// [`model::analysis::campbell::ROTOR_MODE_MIN`]); by default only the rotor modes.
    pub all_modes: bool,
    /// The operating speed range to shade (rpm), e.g. the case's `Omega_min` to `Omega_max`.
    pub range_rpm: Option<(f64, f64)>,
}

/// Upper frequency of the zoom panel (Hz): at least [`ZOOM_MIN_HZ`], and 1.25 times the
/// highest rotor-mode crossing below [`ZOOM_MAX_HZ`].
pub const ZOOM_MIN_HZ: f64 = 15.0;
/// Crossings above this frequency do not widen the zoom panel (Hz).
pub const ZOOM_MAX_HZ: f64 = 60.0;

/// The engine-order line style: 1x solid black, 2x dash-dotted, 4x (and others) dotted.
fn order_style(k: u32) -> Style {
    match k {
        1 => Style::solid(6),
        2 => Style::dash_dotted(6),
        _ => Style::dotted(6),
    }
}

/// The engine-order lines over `lo..hi` rpm, each clipped at `f_top` Hz.
fn order_lines(orders: &[u32], (lo, hi): (f64, f64), f_top: f64) -> Vec<Series> {
    orders
        .iter()
        .map(|&k| {
            let kf = f64::from(k);
            let end = hi.min(60.0 * f_top / kf).max(lo);
            Series {
                label: if k == 1 {
                    "1x (rpm/60)".into()
                } else {
                    format!("{k}x")
                },
                x: vec![lo, end],
                y: vec![kf * lo / 60.0, kf * end / 60.0],
                style: order_style(k),
            }
        })
        .collect()
}

/// Keeps `series` out of the legend (a panel that repeats another's lines).
fn unlabel(series: &mut [Series]) {
    for s in series {
        s.label.clear();
    }
}

/// The operating range band from 0 to `f_top` Hz.
fn band(range: Option<(f64, f64)>, f_top: f64) -> Option<Series> {
    range.map(|(a, b)| Series {
        label: format!("operating range {a:.0}-{b:.0} rpm"),
        x: vec![a, b, b, a],
        y: vec![0.0, 0.0, f_top, f_top],
        style: Style::band(7),
    })
}

/// The modes of `c` as marker series (forward, backward, and with `all_modes` the others),
/// frequency (`damping = false`) or damping ratio, keeping frequencies up to `f_top` Hz.
fn mode_series(c: &Campbell, all_modes: bool, damping: bool, f_top: f64) -> Vec<Series> {
    let mut out = Vec::new();
    // others first, then backward, so the forward half of a degenerate pair is on top
    let classes: [(usize, Option<Whirl>, &str); 3] = [
        (7, None, "other poles (rotor participation < 0.5)"),
        (1, Some(Whirl::Backward), "backward whirl (rotor mode)"),
        (0, Some(Whirl::Forward), "forward whirl (rotor mode)"),
    ];
    for (colour, whirl, label) in classes {
        if whirl.is_none() && !all_modes {
            continue;
        }
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for p in &c.points {
            for m in &p.modes {
                let class = if m.is_rotor() { Some(m.whirl) } else { None };
                if class == whirl && m.freq_hz <= f_top {
                    x.push(p.rpm);
                    y.push(if damping { m.damping_ratio } else { m.freq_hz });
                }
            }
        }
        out.push(Series {
            label: label.into(),
            x,
            y,
            style: Style::markers(colour),
        });
    }
    out
}

/// The crossings of `c` from `source` at or below `f_top` Hz as one marker series.
fn crossing_dots(c: &Campbell, source: Source, f_top: f64) -> Option<Series> {
    let k: Vec<_> = c
        .criticals
        .iter()
        .filter(|k| k.source == source && k.freq_hz <= f_top)
        .collect();
    (!k.is_empty()).then(|| Series {
        label: format!("critical speeds ({} engine-order crossings)", k.len()),
        x: k.iter().map(|k| k.rpm).collect(),
        y: k.iter().map(|k| k.freq_hz).collect(),
        style: Style::new(crate::figure::Line::Squares, 4),
    })
}

/// The frequency panels (a) and (b): all the rotor modes and, zoomed, those below the zoom
/// frequency, with the engine-order lines, the operating range and the crossing dots.
fn frequency_panels(c: &Campbell, o: &PictureOptions, span: (f64, f64)) -> [Panel; 2] {
    let top = mode_series(c, o.all_modes, false, f64::INFINITY)
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .fold(f64::NEG_INFINITY, f64::max)
        .max(f64::from(*c.orders.first().unwrap_or(&1)) * span.1 / 60.0 * 0.25);
    let zoom = c
        .criticals
        .iter()
        .filter(|k| k.source == Source::Rotor && k.freq_hz < ZOOM_MAX_HZ)
        .map(|k| 1.25 * k.freq_hz)
        .fold(ZOOM_MIN_HZ, f64::max);
    let panel = |f_top: f64, title: String, legend: bool| {
        let mut series: Vec<Series> = band(o.range_rpm, f_top).into_iter().collect();
        series.extend(mode_series(c, o.all_modes, false, f_top));
        series.extend(order_lines(&c.orders, span, f_top));
        series.extend(crossing_dots(c, Source::Rotor, f_top));
        if !legend {
            unlabel(&mut series);
        }
        Panel {
            title,
            x_label: "speed (rpm)".into(),
            y_label: "whirl frequency (Hz)".into(),
            series,
            equal_axes: false,
        }
    };
    [
        panel(
            top,
            "(a) rigid-body whirl frequencies and the engine orders".into(),
            true,
        ),
        panel(
            zoom,
            format!("(b) zoom below {zoom:.1} Hz (lines as in (a))"),
            false,
        ),
    ]
}

/// Draws `c` and the shell curves `shells` (at the speeds `rpms`) into `<stem>.png` and
/// `<stem>.svg` under `title`: (a) the rotor modes' whirl frequencies with the engine-order
/// lines, their crossings and the operating range; (b) the same below the zoom frequency;
/// (c) the shell modes (with their crossings in the stationary frame); (d) the damping ratio.
pub fn campbell_picture(
    stem: &Path,
    title: &str,
    c: &Campbell,
    shells: &[ShellCurve],
    rpms: &[f64],
    o: &PictureOptions,
) -> Result<(), Error> {
    let span = (
        c.points.first().map_or(0.0, |p| p.rpm),
        c.points.last().map_or(0.0, |p| p.rpm),
    );
    let mut panels: Vec<Panel> = frequency_panels(c, o, span).into();
    if !shells.is_empty() {
        panels.push(shell_panel(c, shells, rpms, o, span));
    }
    let mut damp = mode_series(c, o.all_modes, true, f64::INFINITY);
    let hi = damp
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .fold(0.0f64, f64::max);
    damp.splice(0..0, band(o.range_rpm, hi));
    panels.push(Panel {
        title: format!(
            "({}) damping ratio of the {}",
            (b'a' + panels.len() as u8) as char,
            if o.all_modes {
                "oscillating poles"
            } else {
                "rotor modes"
            }
        ),
        x_label: "speed (rpm)".into(),
        y_label: "damping ratio -Re/|lambda| (-)".into(),
        series: damp,
        equal_axes: false,
    });
    line_panels(stem, title, &panels)
}

/// Paper Fig. 5: the shell modes against speed with the engine-order lines, one colour per
/// mode, forward branch solid and backward dashed (one legend entry per mode), and in the
/// stationary frame their crossings.
fn shell_panel(
    c: &Campbell,
    shells: &[ShellCurve],
    rpms: &[f64],
    o: &PictureOptions,
    span: (f64, f64),
) -> Panel {
    let top = shells
        .iter()
        .flat_map(|s| s.fw_hz.iter().chain(&s.bw_hz).copied())
        .fold(0.0f64, f64::max);
    let mut shell: Vec<Series> = band(o.range_rpm, top).into_iter().collect();
    shell.extend(order_lines(&c.orders, span, top));
    unlabel(&mut shell);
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
    let stationary = shells.first().map(|s| s.frame) != Some(Frame::Rotating);
    if stationary {
        shell.extend(crossing_dots(c, Source::Shell, f64::INFINITY));
    }
    Panel {
        title: format!(
            "(c) shell modes, {} frame: forward solid, backward dashed (lines as in (a))",
            if stationary { "stationary" } else { "rotating" }
        ),
        x_label: "speed (rpm)".into(),
        y_label: "frequency (Hz)".into(),
        series: shell,
        equal_axes: false,
    }
}

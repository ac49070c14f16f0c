//! The sensitivity `|S_j(jw)|` of every control loop of one case with the ISO 14839-3 zone
//! limits (issue 10 item 5; `rotorsweep linear --bode STEM`).
//!
//! `S_j = det(jw - A_j) / det(jw - A)` as in [`model::analysis::linear`], on 1500 log-spaced
//! frequencies over 1 Hz - 10 kHz plus each loop's found peak (so the drawn curve reaches the
//! peak however narrow it is). The x axis is the frequency in Hz on a log scale (ticks at 1, 10,
//! 100, 1000 and 10000 Hz). With a speed range (`linear --bode STEM --speed-range`) a second
//! panel draws, at the range's low end, its worst speed and its high end, the largest `|S|` of
//! the four loops at each frequency.

use crate::figure::{Panel, Series, Style};
use crate::lines::line_panels_log_x;
use model::analysis::linear::{F_HI_HZ, F_LO_HZ, IsoZones, sensitivity_curves};
use model::case::Case;
use model::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Frequencies of the drawn curve (besides the peaks).
pub(crate) const N_BODE: usize = 1500;

/// A speed to draw besides the case's own (rpm) and what it is, e.g. `worst`.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeSpeed {
    /// Speed (rpm).
    pub rpm: f64,
    /// What the speed is (`low end`, `worst`, `high end`).
    pub what: String,
}

/// `case` at `rpm` (the speed and nothing else changed: the linear model reads `omega`).
fn at_rpm(case: &Case, rpm: f64) -> Case {
    let mut c = case.clone();
    c.rpm = rpm;
    c.omega = model::physics::flywheel::rpm_to_rad_s(rpm);
    c
}

/// The ISO 14839-3 zone limit lines over `x0..x1` (Hz).
fn iso_lines(x0: f64, x1: f64) -> Vec<Series> {
    IsoZones::default()
        .limits()
        .into_iter()
        .enumerate()
        .map(|(k, (name, level))| Series {
            label: format!("ISO 14839-3 {name} {level} dB"),
            x: vec![x0, x1],
            y: vec![level, level],
            style: Style::dotted(5 + k),
        })
        .collect()
}

/// The frequencies of the drawn curves: [`N_BODE`] log-spaced plus each loop's peak at every
/// speed of `cases`.
fn frequencies(cases: &[Case]) -> Vec<f64> {
    let mut f_hz: Vec<f64> = (0..N_BODE)
        .map(|k| F_LO_HZ * (F_HI_HZ / F_LO_HZ).powf(k as f64 / (N_BODE - 1) as f64))
        .collect();
    for c in cases {
        let first = sensitivity_curves(c, &[]);
        f_hz.extend(first.iter().map(|c| c.peak_hz).filter(|f| f.is_finite()));
    }
    f_hz.sort_by(|a, b| a.total_cmp(b));
    f_hz.dedup();
    f_hz
}

/// Writes `<stem>.png`, `<stem>.svg` (the picture) and `<stem>.csv` (columns `f_hz` and
/// `s_<loop>_db` per loop at the case's own speed, e.g. `s_x_A_db`, then per speed of
/// `speeds` the largest over the loops, `s_max_<rpm>rpm_db`, the speed rounded to 1 rpm); returns the paths written.
/// Panel (a) draws every loop at the case's speed; with `speeds`, panel (b) the largest
/// `|S|` over the loops at each of them. The frequency axis is in Hz on a log scale.
pub fn write_sensitivity(
    stem: &Path,
    case: &Case,
    speeds: &[BodeSpeed],
) -> Result<Vec<PathBuf>, Error> {
    let mut cases = vec![case.clone()];
    cases.extend(speeds.iter().map(|s| at_rpm(case, s.rpm)));
    let f_hz = frequencies(&cases);
    let curves = sensitivity_curves(case, &f_hz);
    let x = f_hz.clone();
    let mut series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(k, c)| Series {
            label: format!(
                "S {} (peak {:.2} dB at {:.1} Hz)",
                c.name, c.peak_db, c.peak_hz
            ),
            x: x.clone(),
            y: c.db.clone(),
            style: if k % 2 == 0 {
                Style::solid(k)
            } else {
                Style::dashed(k)
            },
        })
        .collect();
    series.extend(iso_lines(x[0], x[x.len() - 1]));
    let title = format!(
        "|S(jw)|: {}, {} rpm, P {} A/m, D {} A s/m",
        case.material_kind.name(),
        case.rpm,
        case.ctrl.p_a_per_m,
        case.ctrl.d_as_per_m
    );
    let mut panels = vec![Panel {
        title: format!(
            "{}at {} rpm: loop broken at its controller output, the others closed",
            if speeds.is_empty() { "" } else { "(a) " },
            case.rpm
        ),
        x_label: "frequency (Hz, log scale)".into(),
        y_label: "|S| (dB)".into(),
        series,
        equal_axes: false,
    }];
    // the largest |S| over the loops at each extra speed
    let envelopes: Vec<Vec<f64>> = cases[1..]
        .iter()
        .map(|c| {
            let cs = sensitivity_curves(c, &f_hz);
            (0..f_hz.len())
                .map(|k| cs.iter().map(|l| l.db[k]).fold(f64::NEG_INFINITY, f64::max))
                .collect()
        })
        .collect();
    if !speeds.is_empty() {
        panels.push(range_panel(speeds, &envelopes, &x));
    }
    line_panels_log_x(stem, &title, &panels)?;
    let mut csv = String::from("f_hz");
    for c in &curves {
        let _ = write!(csv, ",s_{}_db", c.name);
    }
    for s in speeds {
        let _ = write!(csv, ",s_max_{:.0}rpm_db", s.rpm);
    }
    csv.push('\n');
    for (k, f) in f_hz.iter().enumerate() {
        csv.push_str(&model::util::fmt_f64(*f));
        for c in &curves {
            csv.push(',');
            csv.push_str(&model::util::fmt_f64(c.db[k]));
        }
        for e in &envelopes {
            csv.push(',');
            csv.push_str(&model::util::fmt_f64(e[k]));
        }
        csv.push('\n');
    }
    let mut s = stem.as_os_str().to_owned();
    s.push(".csv");
    let csv_path = PathBuf::from(s);
    model::output::write_atomic(&csv_path, csv.as_bytes())?;
    Ok(["png", "svg"]
        .iter()
        .map(|e| {
            let mut s = stem.as_os_str().to_owned();
            s.push(".");
            s.push(e);
            PathBuf::from(s)
        })
        .chain([csv_path])
        .collect())
}

/// Panel (b) of a speed range: the largest `|S|` over the loops at each speed of `speeds`
/// (`envelopes`, dB at the frequencies `x`, Hz) with the ISO lines.
fn range_panel(speeds: &[BodeSpeed], envelopes: &[Vec<f64>], x: &[f64]) -> Panel {
    let mut series: Vec<Series> = speeds
        .iter()
        .zip(envelopes)
        .enumerate()
        .map(|(k, (s, db))| {
            let (peak, at) = db
                .iter()
                .zip(x)
                .fold((f64::NEG_INFINITY, f64::NAN), |m, (&d, &f)| {
                    if d > m.0 { (d, f) } else { m }
                });
            Series {
                label: format!(
                    "{:.0} rpm, {} (peak {peak:.2} dB at {at:.1} Hz)",
                    s.rpm, s.what
                ),
                x: x.to_vec(),
                y: db.clone(),
                style: [Style::solid(k), Style::dashed(k), Style::dash_dotted(k)][k % 3],
            }
        })
        .collect();
    series.extend(iso_lines(x[0], x[x.len() - 1]));
    Panel {
        title: "(b) over the speed range: the largest |S| of the four loops".into(),
        x_label: "frequency (Hz, log scale)".into(),
        y_label: "max |S| (dB)".into(),
        series,
        equal_axes: false,
    }
}

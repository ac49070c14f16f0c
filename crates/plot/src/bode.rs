//! The sensitivity `|S_j(jw)|` of every control loop of one case with the ISO 14839-3 zone
//! limits (issue 10 item 5; `rotorsweep linear --bode STEM`).
//!
//! `S_j = det(jw - A_j) / det(jw - A)` as in [`model::analysis::linear`], on 1500 log-spaced
//! frequencies over 1 Hz - 10 kHz plus each loop's found peak (so the drawn curve reaches the
//! peak however narrow it is). The x axis is `log10(f / 1 Hz)` (0 = 1 Hz, 4 = 10 kHz).

use crate::figure::{Panel, Series, Style};
use crate::lines::line_panels;
use model::analysis::linear::{F_HI_HZ, F_LO_HZ, IsoZones, sensitivity_curves};
use model::case::Case;
use model::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Frequencies of the drawn curve (besides the peaks).
pub(crate) const N_BODE: usize = 1500;

/// Writes `<stem>.png`, `<stem>.svg` (the picture) and `<stem>.csv` (columns `f_hz` and
/// `s_<loop>_db` per loop, e.g. `s_x_A_db`); returns the paths written.
pub fn write_sensitivity(stem: &Path, case: &Case) -> Result<Vec<PathBuf>, Error> {
    let mut f_hz: Vec<f64> = (0..N_BODE)
        .map(|k| F_LO_HZ * (F_HI_HZ / F_LO_HZ).powf(k as f64 / (N_BODE - 1) as f64))
        .collect();
    let first = sensitivity_curves(case, &[]);
    f_hz.extend(first.iter().map(|c| c.peak_hz).filter(|f| f.is_finite()));
    f_hz.sort_by(|a, b| a.total_cmp(b));
    f_hz.dedup();
    let curves = sensitivity_curves(case, &f_hz);
    let x: Vec<f64> = f_hz.iter().map(|f| f.log10()).collect();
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
    let z = IsoZones::default();
    for (k, (name, level)) in [("A/B", z.a_b_db), ("B/C", z.b_c_db), ("C/D", z.c_d_db)]
        .into_iter()
        .enumerate()
    {
        series.push(Series {
            label: format!("ISO 14839-3 {name} {level} dB"),
            x: vec![x[0], x[x.len() - 1]],
            y: vec![level, level],
            style: Style::dotted(5 + k),
        });
    }
    let title = format!(
        "|S(jw)|: {}, {} rpm, P {} A/m, D {} A s/m",
        case.material_kind.name(),
        case.rpm,
        case.ctrl.p_a_per_m,
        case.ctrl.d_as_per_m
    );
    let panel = Panel {
        title: "loop broken at its controller output, the others closed".into(),
        x_label: "log10(f / 1 Hz)".into(),
        y_label: "|S| (dB)".into(),
        series,
        equal_axes: false,
    };
    line_panels(stem, &title, &[panel])?;
    let mut csv = String::from("f_hz");
    for c in &curves {
        let _ = write!(csv, ",s_{}_db", c.name);
    }
    csv.push('\n');
    for (k, f) in f_hz.iter().enumerate() {
        csv.push_str(&model::util::fmt_f64(*f));
        for c in &curves {
            csv.push(',');
            csv.push_str(&model::util::fmt_f64(c.db[k]));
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

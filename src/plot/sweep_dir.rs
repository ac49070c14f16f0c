//! The pictures of a finished sweep folder (`rotorsweep plot DIR`): one [`stability_map`] per
//! map pair of its `sweep.toml`, built from `cases.csv`.
//!
//! Per (p1, p2) cell the other axes are reduced to their worst case as in
//! [`crate::sweep::map`]: the highest-ranked outcome wins, among equals the largest peak
//! displacement max(`peak_orbit_a_m`, `peak_orbit_b_m`) (NaN largest), on a tie the first
//! case; that case's metric shades a stable cell (`peak_x_a_m` for step sweeps,
//! `final_orbit_b_m` for unbalance sweeps, in mm). The contour fields, when `cases.csv` has
//! them, are the maximum over the other axes (the worst case): `max_re_eig_per_s` at 0 (the
//! linear stability boundary) and `sensitivity_peak_db` at the ISO 14839-3 zone limits.

use super::{Contour, MapData, stability_map};
use crate::case::Scenario;
use crate::error::Error;
use crate::sweep::cases::Finished;
use crate::sweep::map::{self, Cell, MAX_COLUMNS, MapAcc};
use crate::sweep::params::{self, Value};
use crate::sweep::plan::Plan;
use std::path::{Path, PathBuf};

/// ISO 14839-3 (2006) zone limits of the peak sensitivity function, dB: A/B, B/C, C/D (the
/// settings of [`crate::analysis::linear::IsoZones`]).
pub fn iso_14839_3_limits_db() -> [(&'static str, f64); 3] {
    let z = crate::analysis::linear::IsoZones::default();
    [("A/B", z.a_b_db), ("B/C", z.b_c_db), ("C/D", z.c_d_db)]
}

/// Axis label (with unit) and the factor from the `cases.csv` value to the shown value: the
/// parameter table's `label` ([`params::PARAMS`]).
pub fn param_label(name: &str) -> (String, f64) {
    match params::spec(name) {
        Some(s) => (s.label.0.to_string(), s.label.1),
        None => (name.to_string(), 1.0),
    }
}

/// One map of a sweep folder, ready for [`stability_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMap {
    /// File stem, `map_<p1>__<p2>`.
    pub stem: String,
    /// Picture title.
    pub title: String,
    /// The data.
    pub data: MapData,
}

/// One picture axis: the sorted unique shown values, per axis index its position among them,
/// and the label.
struct PlotAxis {
    values: Vec<f64>,
    pos: Vec<usize>,
    label: String,
}

/// The picture axis of plan axis `a`. A non-numeric axis (material) takes its list position
/// as value.
fn plot_axis(plan: &Plan, a: usize) -> PlotAxis {
    let ax = &plan.axes[a];
    let (mut label, scale) = param_label(ax.param);
    let n = ax.axis.len();
    let raw: Vec<Value> = (0..n).map(|k| ax.axis.value(k)).collect();
    let vals: Vec<f64> = if raw.iter().all(|v| v.num().is_some()) {
        raw.iter().map(|v| v.num().unwrap() * scale).collect()
    } else {
        let names: Vec<String> = raw
            .iter()
            .enumerate()
            .map(|(k, v)| match v {
                Value::Material(m) => format!("{k} = {}", m.name()),
                Value::Num(x) => format!("{k} = {x}"),
            })
            .collect();
        label = format!("{} ({})", ax.param, names.join(", "));
        (0..n).map(|k| k as f64).collect()
    };
    let mut sorted = vals.clone();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let pos = vals
        .iter()
        .map(|v| sorted.iter().position(|s| s == v).unwrap())
        .collect();
    PlotAxis {
        values: sorted,
        pos,
        label,
    }
}

/// Reads `dir` (a finished sweep folder: `sweep.toml`, `cases.csv`, `summary.json`) into its
/// maps. Bad input (no such folder, no `cases.csv`, an unfinished or sharded run, a sweep
/// without maps, a malformed row) is an input error naming the file.
pub fn sweep_maps(dir: &Path) -> Result<Vec<SweepMap>, Error> {
    let folder = Finished::open(dir)?;
    let plan = &folder.plan;
    if plan.maps.is_empty() {
        return Err(Error::Input(format!(
            "{}: the sweep names no maps (add e.g. maps = [[\"p_a_per_m\", \"d_as_per_m\"]] to the sweep file)",
            dir.join("sweep.toml").display()
        )));
    }
    let mut rd = folder.cases()?;
    let header = rd.header()?.clone();
    let shade = match plan.scenario {
        Scenario::Step => ("peak_x_a_m", "peak x_A (mm)"),
        Scenario::Unbalance => ("final_orbit_b_m", "final orbit B (mm)"),
    };
    header.col(shade.0)?;
    let mut maps: Vec<MapAcc> = plan
        .maps
        .iter()
        .map(|&(a1, a2)| MapAcc::new(plan, a1, a2, &header))
        .collect::<Result<_, _>>()?;
    map::reduce(plan, &mut rd, 0, &mut maps, |_, _| {})?;
    if rd.rows() != plan.n_cases {
        return Err(Error::Input(format!(
            "{}: {} rows, the sweep has {} cases",
            rd.path().display(),
            rd.rows(),
            plan.n_cases
        )));
    }
    let contours: Vec<bool> = MAX_COLUMNS
        .iter()
        .map(|c| header.find(c).is_some())
        .collect();
    Ok(maps
        .iter()
        .map(|m| picture(plan, m, shade, &contours))
        .collect())
}

/// The picture of one reduced map: cells placed on the sorted axis values (axis indices with
/// equal values fall on one picture cell, reduced again), the stable cells shaded by `shade`
/// (mm), the level lines of the [`MAX_COLUMNS`] present in `cases.csv`.
fn picture(plan: &Plan, m: &MapAcc, shade: (&str, &str), contours: &[bool]) -> SweepMap {
    let (a1, a2) = m.axes;
    // p1 on x, p2 on y.
    let (x, y) = (plot_axis(plan, a1), plot_axis(plan, a2));
    let (nx, ny) = (x.values.len(), y.values.len());
    let len2 = plan.axes[a2].axis.len() as usize;
    let mut cells: Vec<Option<Cell>> = vec![None; nx * ny];
    for (k, c) in m.cells().iter().enumerate() {
        let Some(c) = c else { continue };
        let j = y.pos[k % len2] * nx + x.pos[k / len2];
        match &mut cells[j] {
            Some(have) => have.merge(c),
            none => *none = Some(c.clone()),
        }
    }
    let grid = |f: &dyn Fn(&Cell) -> f64| -> Vec<Vec<f64>> {
        (0..ny)
            .map(|iy| {
                (0..nx)
                    .map(|ix| cells[iy * nx + ix].as_ref().map_or(f64::NAN, f))
                    .collect()
            })
            .collect()
    };
    let mut lines = Vec::new();
    if contours[0] {
        lines.push(Contour {
            label: "linear boundary max Re(eig) = 0".into(),
            values: grid(&|c| c.max[0]),
            level: 0.0,
        });
    }
    if contours[1] {
        for (zone, db) in iso_14839_3_limits_db() {
            lines.push(Contour {
                label: format!("ISO 14839-3 {zone} {db} dB"),
                values: grid(&|c| c.max[1]),
                level: db,
            });
        }
    }
    SweepMap {
        stem: m.stem(),
        title: title(plan, a1, a2),
        data: MapData {
            x_label: x.label,
            y_label: y.label,
            outcome: (0..ny)
                .map(|iy| {
                    (0..nx)
                        .map(|ix| cells[iy * nx + ix].as_ref().map(|c| c.outcome))
                        .collect()
                })
                .collect(),
            shade: Some((shade.1.to_string(), grid(&|c| c.metric(shade.0) * 1e3))),
            contours: lines,
            xs: x.values,
            ys: y.values,
        },
    }
}

/// `<name>: <scenario> sweep outcome (worst case over <the other axes>)`.
fn title(plan: &Plan, a1: usize, a2: usize) -> String {
    let others: Vec<&str> = plan
        .axes
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != a1 && *k != a2)
        .map(|(_, x)| x.param)
        .collect();
    let mut title = format!("{}: {} sweep outcome", plan.name, plan.scenario.name());
    if !others.is_empty() {
        title.push_str(&format!(" (worst case over {})", others.join(", ")));
    }
    title
}

/// Renders every map of the sweep folder `dir` into `out` (created if missing) as
/// `map_<p1>__<p2>.png` and `.svg`; returns the stems written. Nothing is written when `dir`
/// is bad input.
pub fn plot_sweep_dir(dir: &Path, out: &Path, overwrite: bool) -> Result<Vec<PathBuf>, Error> {
    let maps = sweep_maps(dir)?;
    if !overwrite {
        for m in &maps {
            for ext in ["png", "svg"] {
                let p = out.join(format!("{}.{ext}", m.stem));
                if std::fs::symlink_metadata(&p).is_ok() {
                    return Err(Error::Input(format!(
                        "{}: the picture exists; pass --overwrite to replace it, or choose another --out",
                        p.display()
                    )));
                }
            }
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut written = Vec::new();
    for m in &maps {
        let stem = out.join(&m.stem);
        stability_map(&stem, &m.title, &m.data)?;
        written.push(stem);
    }
    Ok(written)
}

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
//!
//! A tolerance study (`[uncertain]`, issue 12) also gets, per map pair, one [`field_map`] per
//! chosen `designs.csv` column (default `p_touchdown` and `p_feasible`) with level lines at the
//! chosen levels (default 0.05 and 0.5): `designs_<column>__<p1>__<p2>.png`. A sweep with
//! `[[constraint]]` tables draws the feasible region over its outcome maps: the level line 0.5
//! of a field that is 1 where every case of the cell is feasible and 0 elsewhere.

use super::{Contour, MapData, Panel, Series, Style, field_map, line_panels, stability_map};
use crate::case::Scenario;
use crate::error::Error;
use crate::metrics::Outcome;
use crate::sweep::cases::Finished;
use crate::sweep::cases::Table;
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
    if plan.maps.is_empty() && plan.scatters.is_empty() {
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
    let feasible = feasible_cells(&folder, &maps)?;
    Ok(maps
        .iter()
        .zip(&feasible)
        .map(|(m, f)| picture(plan, m, shade, &contours, f.as_deref()))
        .collect())
}

/// With `[[constraint]]` tables (a `feasible` column): per map and per map cell, 1 when every
/// case of the cell is feasible, else 0 (NaN: no case), for the feasible-region line.
fn feasible_cells(folder: &Finished, maps: &[MapAcc]) -> Result<Vec<Option<Vec<f64>>>, Error> {
    let plan = &folder.plan;
    let mut rd = folder.cases()?;
    let Some(fc) = rd.header()?.find("feasible") else {
        return Ok(vec![None; maps.len()]);
    };
    let mut grids: Vec<Vec<f64>> = maps
        .iter()
        .map(|m| vec![f64::NAN; m.cells().len()])
        .collect();
    rd.for_each_case(0, |_, id, row| {
        let ok = if row.get(fc) == "true" { 1.0 } else { 0.0 };
        for (g, m) in grids.iter_mut().zip(maps) {
            let (a1, a2) = m.axes;
            let len2 = plan.axes[a2].axis.len();
            let k = (plan.axis_index(id, a1) * len2 + plan.axis_index(id, a2)) as usize;
            g[k] = if g[k].is_nan() { ok } else { g[k].min(ok) };
        }
        Ok(())
    })?;
    Ok(grids.into_iter().map(Some).collect())
}

/// The picture of one reduced map: cells placed on the sorted axis values (axis indices with
/// equal values fall on one picture cell, reduced again), the stable cells shaded by `shade`
/// (mm), the level lines of the [`MAX_COLUMNS`] present in `cases.csv`.
fn picture(
    plan: &Plan,
    m: &MapAcc,
    shade: (&str, &str),
    contours: &[bool],
    feasible: Option<&[f64]>,
) -> SweepMap {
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
    // Issue 17: where the rotor's n = 2 shell mode at rest falls inside the speed range (the
    // rigid-rotor model's own assumption fails), drawn only when some cell is there.
    if contours[2]
        && cells
            .iter()
            .flatten()
            .any(|c| c.max[2].is_finite() && c.max[2] < 1.0)
    {
        lines.push(Contour {
            label: "shell margin = 1: n = 2 shell mode at rest = top speed (MODEL.md §10)".into(),
            values: grid(&|c| c.max[2]),
            level: 1.0,
        });
    }
    if let Some(f) = feasible {
        // picture cells: feasible only when every map cell falling on it is
        let mut g = vec![vec![f64::NAN; nx]; ny];
        for (k, v) in f.iter().enumerate() {
            if v.is_nan() {
                continue;
            }
            let (ix, iy) = (x.pos[k / len2], y.pos[k % len2]);
            g[iy][ix] = if g[iy][ix].is_nan() {
                *v
            } else {
                g[iy][ix].min(*v)
            };
        }
        let what: Vec<String> = plan.constraints.iter().map(|c| c.describe()).collect();
        lines.push(Contour {
            label: format!(
                "feasible region boundary (every case: no touchdown{}{})",
                if what.is_empty() { "" } else { ", " },
                what.join(", ")
            ),
            values: g,
            level: 0.5,
        });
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
/// `map_<p1>__<p2>.png` and `.svg`, and for a tolerance study the [`DEFAULT_DESIGN_COLUMNS`]
/// maps of `designs.csv` with contours at [`DEFAULT_LEVELS`]; returns the stems written.
/// Nothing is written when `dir` is bad input, nor when a picture exists and `overwrite` is
/// false.
pub fn plot_sweep_dir(dir: &Path, out: &Path, overwrite: bool) -> Result<Vec<PathBuf>, Error> {
    let cols: Vec<String> = DEFAULT_DESIGN_COLUMNS
        .iter()
        .map(|s| s.to_string())
        .collect();
    plot_sweep_dir_with(dir, out, &cols, &DEFAULT_LEVELS, overwrite)
}

/// [`plot_sweep_dir`] with the `designs.csv` columns and contour levels of the design maps.
pub fn plot_sweep_dir_with(
    dir: &Path,
    out: &Path,
    columns: &[String],
    levels: &[f64],
    overwrite: bool,
) -> Result<Vec<PathBuf>, Error> {
    let folder = Finished::open(dir)?;
    let designs = if folder.plan.uncertain.is_some() && !folder.plan.maps.is_empty() {
        design_maps(dir, &folder.plan, columns, levels)?
    } else {
        Vec::new()
    };
    let maps = sweep_maps(dir)?;
    let scatters = scatters(&folder)?;
    if !overwrite {
        let stems = maps
            .iter()
            .map(|m| m.stem.as_str())
            .chain(scatters.iter().map(|s| s.0.as_str()))
            .chain(designs.iter().map(|m| m.stem.as_str()));
        for stem in stems {
            for ext in ["png", "svg"] {
                let p = out.join(format!("{stem}.{ext}"));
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
    for (stem, title, panel) in &scatters {
        let stem = out.join(stem);
        line_panels(&stem, title, std::slice::from_ref(panel))?;
        written.push(stem);
    }
    for m in &designs {
        let stem = out.join(&m.stem);
        field_map(&stem, &m.title, &m.data)?;
        written.push(stem);
    }
    Ok(written)
}

/// The `designs.csv` columns mapped by default.
pub const DEFAULT_DESIGN_COLUMNS: [&str; 2] = ["p_touchdown", "p_feasible"];

/// The default contour levels of a design map (5% and 50%).
pub const DEFAULT_LEVELS: [f64; 2] = [0.05, 0.5];

/// Whether a smaller value of `designs.csv` column `c` is worse (the probabilities of good
/// outcomes), so that other axes reduce by minimum instead of maximum.
fn smaller_is_worse(c: &str) -> bool {
    c.starts_with("p_stable")
        || c.starts_with("p_feasible")
        || c.starts_with("n_stable")
        || c.starts_with("n_feasible")
}

/// The design maps of a tolerance study (issue 12): per map pair of the sweep and per
/// `designs.csv` column, one field over the two design axes with level lines at `levels`.
/// Other axes reduce to their worst design: the maximum of the column (the minimum for
/// `p_stable*`, `p_feasible*`, `n_stable`, `n_feasible`).
pub fn design_maps(
    dir: &Path,
    plan: &Plan,
    columns: &[String],
    levels: &[f64],
) -> Result<Vec<SweepMap>, Error> {
    let path = dir.join("designs.csv");
    let t = Table::read(&path)?;
    for c in columns {
        if t.header().find(c).is_none() || c == "design_id" {
            return Err(Error::Input(format!(
                "--column {c}: not a designs.csv column; allowed are {}",
                t.header().names()[1..].join(", ")
            )));
        }
    }
    if t.len() as u64 != plan.n_designs() {
        return Err(Error::Input(format!(
            "{}: {} rows, the sweep has {} design points",
            path.display(),
            t.len(),
            plan.n_designs()
        )));
    }
    let per = plan.samples_per_design();
    let mut out = Vec::new();
    for &(a1, a2) in &plan.maps {
        let (x, y) = (plot_axis(plan, a1), plot_axis(plan, a2));
        let (nx, ny) = (x.values.len(), y.values.len());
        for col in columns {
            let worse = |a: f64, b: f64| {
                if a.is_nan() {
                    b
                } else if smaller_is_worse(col) {
                    a.min(b)
                } else {
                    a.max(b)
                }
            };
            let mut grid = vec![vec![f64::NAN; nx]; ny];
            let mut seen = vec![vec![false; nx]; ny];
            for d in 0..t.len() {
                let i = d as u64 * per;
                let (ix, iy) = (
                    x.pos[plan.axis_index(i, a1) as usize],
                    y.pos[plan.axis_index(i, a2) as usize],
                );
                let v = t.num(d, col);
                grid[iy][ix] = if seen[iy][ix] {
                    worse(grid[iy][ix], v)
                } else {
                    v
                };
                seen[iy][ix] = true;
            }
            let (p1, p2) = (plan.axes[a1].param, plan.axes[a2].param);
            let mut title = format!("{}: {col} over {} samples per design", plan.name, per);
            let others: Vec<&str> = plan
                .axes
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != a1 && *k != a2)
                .map(|(_, a)| a.param)
                .collect();
            if !others.is_empty() {
                title.push_str(&format!(" (worst over {})", others.join(", ")));
            }
            out.push(SweepMap {
                stem: format!("designs_{col}__{p1}__{p2}"),
                title,
                data: MapData {
                    x_label: x.label.clone(),
                    y_label: y.label.clone(),
                    xs: x.values.clone(),
                    ys: y.values.clone(),
                    outcome: seen
                        .iter()
                        .map(|r| {
                            r.iter()
                                .map(|&s| s.then_some(crate::metrics::Outcome::Stable))
                                .collect()
                        })
                        .collect(),
                    contours: levels
                        .iter()
                        .map(|&l| Contour {
                            label: format!("{col} = {l}"),
                            values: grid.clone(),
                            level: l,
                        })
                        .collect(),
                    shade: Some((col.clone(), grid)),
                },
            });
        }
    }
    Ok(out)
}

/// The scatter pictures of a sweep (`maps` pairs of a zip or lhs sweep, or naming an
/// `[uncertain]` parameter): every case at its two parameter values (as the parameter table
/// labels and scales them), one marker colour per outcome. (stem `scatter_<p1>__<p2>`, title,
/// panel).
pub fn scatters(folder: &Finished) -> Result<Vec<(String, String, Panel)>, Error> {
    let plan = &folder.plan;
    if plan.scatters.is_empty() {
        return Ok(Vec::new());
    }
    let mut rd = folder.cases()?;
    let header = rd.header()?.clone();
    let oc = header.col("outcome")?;
    let cols: Vec<(usize, usize)> = plan
        .scatters
        .iter()
        .map(|(a, b)| Ok((header.col(a)?, header.col(b)?)))
        .collect::<Result<_, Error>>()?;
    const OUTCOMES: [(Outcome, usize); 4] = [
        (Outcome::Stable, 0),
        (Outcome::Unsettled, 2),
        (Outcome::Diverged, 3),
        (Outcome::Touchdown, 1),
    ];
    // per scatter, per outcome: (xs, ys)
    let mut pts: Vec<[(Vec<f64>, Vec<f64>); 4]> =
        vec![std::array::from_fn(|_| (Vec::new(), Vec::new())); cols.len()];
    let path = rd.path().to_path_buf();
    rd.for_each_case(0, |_, _, row| {
        let o = row.outcome(oc).ok_or_else(|| {
            Error::Input(format!(
                "{}: row {}: outcome {:?} is not stable/unsettled/diverged/touchdown",
                path.display(),
                row.index + 1,
                row.get(oc)
            ))
        })?;
        let k = OUTCOMES.iter().position(|(x, _)| *x == o).unwrap_or(0);
        for (n, &(cx, cy)) in cols.iter().enumerate() {
            pts[n][k].0.push(row.num(cx));
            pts[n][k].1.push(row.num(cy));
        }
        Ok(())
    })?;
    Ok(plan
        .scatters
        .iter()
        .zip(pts)
        .map(|(&(p1, p2), by_outcome)| {
            let ((lx, sx), (ly, sy)) = (param_label(p1), param_label(p2));
            let series = by_outcome
                .into_iter()
                .zip(OUTCOMES)
                .filter(|((x, _), _)| !x.is_empty())
                .map(|((x, y), (o, colour))| Series {
                    label: format!("{} ({})", o.name(), x.len()),
                    x: x.iter().map(|v| v * sx).collect(),
                    y: y.iter().map(|v| v * sy).collect(),
                    style: Style::markers(colour),
                })
                .collect();
            (
                format!("scatter_{p1}__{p2}"),
                format!(
                    "{}: {} sweep, {} cases by outcome",
                    plan.name,
                    plan.scenario.name(),
                    plan.n_cases
                ),
                Panel {
                    title: String::new(),
                    x_label: lx,
                    y_label: ly,
                    series,
                    equal_axes: false,
                },
            )
        })
        .collect())
}

//! The pictures of a finished sweep folder (`rotorsweep plot DIR`): one [`stability_map`] per
//! map pair of its `sweep.toml`, built from `cases.csv`.
//!
//! Per (p1, p2) cell the other axes are reduced to their worst case as in
//! [`sweep::map`]: the highest-ranked outcome wins, among equals the largest peak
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

use model::case::params::{self, Value};
use model::error::Error;
use model::metrics::Outcome;
use plot::{
    Contour, Line, MapData, MapPoint, Panel, Series, ShadeScale, Style, field_map, line_panels,
    stability_map, stability_map_point, stability_panels,
};
use std::path::{Path, PathBuf};
use sweep::cases::Finished;
use sweep::cases::Table;
use sweep::map::{self, Cell, MAX_COLUMNS, MapAcc};
use sweep::maps_spec::{self, ColourScale, LineSpec, MapSpec, Panels};
use sweep::plan::Plan;

/// One map of a sweep folder, ready for [`stability_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMap {
    /// File stem, `map_<p1>__<p2>`.
    pub stem: String,
    /// Picture title.
    pub title: String,
    /// The data.
    pub data: MapData,
    /// The base case's point (its values of the two axes' parameters), marked when it lies
    /// inside the map.
    pub point: Option<MapPoint>,
}

/// One picture of a sweep folder.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepPicture {
    /// A worst-case map, `map_<p1>__<p2>` (boxed: it is the large variant).
    Map(Box<SweepMap>),
    /// Small multiples `map_<p1>__<p2>__panels_<p3>`: (caption, map) per value of p3.
    Panels {
        /// File stem.
        stem: String,
        /// Picture title.
        title: String,
        /// The panels.
        panels: Vec<(String, MapData)>,
    },
    /// A line plot `lines_<axis>` (or `lines_<axis>__by_<by>`), one panel per metric.
    Lines {
        /// File stem.
        stem: String,
        /// Picture title.
        title: String,
        /// The panels.
        panels: Vec<Panel>,
    },
}

impl SweepPicture {
    /// The file stem.
    pub fn stem(&self) -> &str {
        match self {
            SweepPicture::Map(m) => &m.stem,
            SweepPicture::Panels { stem, .. } | SweepPicture::Lines { stem, .. } => stem,
        }
    }
}

/// `plot` flags that override the sweep file's picture keys (checked by the command line).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlotOptions {
    /// Shade every map by this numeric `cases.csv` column.
    pub shade: Option<String>,
    /// Colour scale of every map.
    pub scale: Option<ColourScale>,
    /// Colour range of every map, in the shade column's unit.
    pub range: Option<(f64, f64)>,
    /// Small multiples of every map over this axis.
    pub panels: Option<String>,
    /// The metrics of every line plot.
    pub metrics: Option<Vec<String>>,
}

/// Label (with the shown unit) and the factor from the `cases.csv` value to the shown value
/// of a numeric column: a parameter's from the parameter table, a metric's from the metric
/// table; for the other columns lengths in mm, times in ms, else the unit its name ends in.
pub fn column_label(name: &str) -> (String, f64) {
    if params::spec(name).is_some() {
        return params::label(name);
    }
    if let Some(m) = model::metrics::spec(name) {
        return (m.label.0.to_string(), m.label.1);
    }
    let known: &[(&str, &str)] = &[
        ("sensitivity_peak_db", "peak sensitivity"),
        ("max_re_eig_per_s", "max Re(eig)"),
    ];
    let text = known
        .iter()
        .find(|k| k.0 == name)
        .map_or(name, |k| k.1)
        .to_string();
    let units: &[(&str, &str, f64)] = &[
        ("_per_s", "1/s", 1.0),
        ("_kgm2", "kg m²", 1.0),
        ("_kgm", "kg m", 1.0),
        ("_kg", "kg", 1.0),
        ("_db", "dB", 1.0),
        ("_hz", "Hz", 1.0),
        ("_rpm", "rpm", 1.0),
        ("_m", "mm", 1e3),
        ("_s", "ms", 1e3),
        ("_a", "A", 1.0),
        ("_n", "N", 1.0),
    ];
    match units.iter().find(|u| name.ends_with(u.0)) {
        Some((_, unit, f)) => (format!("{text} ({unit})"), *f),
        None if name == "max_rpm" => (format!("{text} (rpm)"), 1.0),
        None => (text, 1.0),
    }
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
    let (mut label, scale) = params::label(ax.param);
    let n = ax.axis.len();
    let raw: Vec<Value> = (0..n).map(|k| ax.axis.value(k)).collect();
    let vals: Vec<f64> = if raw.iter().all(|v| v.num().is_some()) {
        raw.iter().map(|v| v.num().unwrap() * scale).collect()
    } else {
        let names: Vec<String> = raw
            .iter()
            .enumerate()
            .map(|(k, v)| match v {
                Value::Num(x) => format!("{k} = {x}"),
                other => format!("{k} = {}", other.text()),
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

/// One accumulator's role.
enum Job {
    Map(MapSpec, String),
    Panels(MapSpec, String, usize),
    Lines(LineSpec),
}

/// Reads `dir` (a finished sweep folder: `sweep.toml`, `cases.csv`, `summary.json`) into its
/// pictures: per map entry the worst-case map and, when it has a panel axis
/// ([`Panels`]), small multiples; per line entry a line plot. Bad input (no such folder, no
/// `cases.csv`, an unfinished or sharded run, a sweep with no map and no line plot, a column
/// or axis that is not there, a malformed row) is an input error naming the file or flag.
pub fn sweep_pictures(dir: &Path, opts: &PlotOptions) -> Result<Vec<SweepPicture>, Error> {
    let folder = Finished::open(dir)?;
    let plan = &folder.plan;
    if plan.pictures.maps.is_empty() && plan.pictures.lines.is_empty() && plan.scatters.is_empty() {
        return Err(Error::Input(format!(
            "{}: the sweep names no maps and has more than one varying axis (add e.g. maps = [[\"p_a_per_m\", \"d_as_per_m\"]] or lines = [{{ axis = \"force_n\" }}] to the sweep file)",
            dir.join(sweep::folder::SWEEP_FILE).display()
        )));
    }
    let mut rd = folder.cases()?;
    let header = rd.header()?.clone();
    let panel_axis = panel_axis(plan, dir, opts)?;
    let mut jobs = Vec::new();
    let mut accs = Vec::new();
    for spec in &plan.pictures.maps {
        let (spec, col) = map_entry(plan, spec, opts, panel_axis);
        let (a1, a2) = spec.axes;
        let third = panel_of(plan, &spec)?;
        accs.push(MapAcc::new(plan, a1, a2, &header)?.keep(&[&col], &header)?);
        jobs.push(Job::Map(spec.clone(), col.clone()));
        if let Some(p) = third {
            accs.push(MapAcc::group(plan, &[p, a1, a2], &header)?.keep(&[&col], &header)?);
            jobs.push(Job::Panels(spec, col, p));
        }
    }
    for spec in &plan.pictures.lines {
        let mut spec = spec.clone();
        if let Some(m) = &opts.metrics {
            spec.metrics = m.clone();
        }
        let group: Vec<usize> = spec.by.into_iter().chain([spec.axis]).collect();
        let cols: Vec<&str> = spec.metrics.iter().map(String::as_str).collect();
        accs.push(MapAcc::group(plan, &group, &header)?.keep(&cols, &header)?);
        jobs.push(Job::Lines(spec));
    }
    map::reduce(plan, &mut rd, 0, &mut accs, |_, _| {})?;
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
    let feasible = feasible_cells(&folder, &accs)?;
    let mut seen = std::collections::HashSet::new();
    Ok(jobs
        .into_iter()
        .zip(accs.iter().zip(&feasible))
        .map(|(job, (acc, feasible))| match job {
            Job::Map(spec, col) => {
                let cells: Vec<Option<&Cell>> = acc.cells().iter().map(Option::as_ref).collect();
                SweepPicture::Map(Box::new(SweepMap {
                    stem: map_stem(plan, &spec),
                    title: title(plan, &[spec.axes.0, spec.axes.1]),
                    point: base_point(plan, spec.axes),
                    data: picture(
                        plan,
                        spec.axes,
                        &cells,
                        &shade(&spec, &col),
                        &contours,
                        feasible.as_deref(),
                    ),
                }))
            }
            Job::Panels(spec, col, p) => {
                let sh = shade(&spec, &col);
                panels_picture(plan, &spec, p, acc, &sh, &contours, feasible.as_deref())
            }
            Job::Lines(spec) => line_picture(plan, &spec, acc),
        })
        // Two entries that come out alike (say after --shade) give one picture.
        .filter(|p| seen.insert(p.stem().to_string()))
        .collect())
}

/// The axis `--panels` names, if given (an input error naming the axes when it is none).
fn panel_axis(plan: &Plan, dir: &Path, opts: &PlotOptions) -> Result<Option<usize>, Error> {
    let Some(p) = &opts.panels else {
        return Ok(None);
    };
    let a = plan.axis_of(p).ok_or_else(|| {
        Error::Input(format!(
            "--panels {p}: not an axis of {}; axes are: {}",
            dir.join(sweep::folder::SWEEP_FILE).display(),
            plan.axes
                .iter()
                .map(|a| a.param)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    Ok(Some(a))
}

/// A map entry of the sweep file with the flags of `plot` applied (`--shade`, `--scale`,
/// `--range`, `--panels`), and the column that shades it.
fn map_entry(
    plan: &Plan,
    spec: &MapSpec,
    opts: &PlotOptions,
    panel_axis: Option<usize>,
) -> (MapSpec, String) {
    let mut spec = spec.clone();
    let sh = &mut spec.shading;
    if let Some(c) = &opts.shade {
        sh.column = Some(c.clone());
    }
    if let Some(s) = opts.scale {
        sh.scale = s;
    }
    if opts.range.is_some() {
        sh.range = opts.range;
    }
    if let Some(p) = panel_axis {
        spec.panels = Panels::Axis(p);
    }
    let col = spec
        .shading
        .column
        .clone()
        .unwrap_or_else(|| maps_spec::default_shade(plan.scenario).to_string());
    (spec, col)
}

/// The axis a map's small multiples run over: the one named (not an axis of the map itself,
/// at most [`maps_spec::MAX_PANELS`] values), or with `auto` the one other axis when it has
/// 2 to [`maps_spec::AUTO_PANELS`] values; `None` for no small multiples.
fn panel_of(plan: &Plan, spec: &MapSpec) -> Result<Option<usize>, Error> {
    let (a1, a2) = spec.axes;
    match spec.panels {
        Panels::Axis(p) if p == a1 || p == a2 => Err(Error::Input(format!(
            "--panels {}: an axis of the map {} x {} itself; name a third axis",
            plan.axes[p].param, plan.axes[a1].param, plan.axes[a2].param
        ))),
        Panels::Axis(p) if plan.axes[p].axis.len() > maps_spec::MAX_PANELS => {
            Err(Error::Input(format!(
                "--panels {}: {} values; at most {} panels",
                plan.axes[p].param,
                plan.axes[p].axis.len(),
                maps_spec::MAX_PANELS
            )))
        }
        Panels::Axis(p) => Ok(Some(p)),
        Panels::Auto => {
            let others: Vec<usize> = (0..plan.axes.len())
                .filter(|&k| k != a1 && k != a2)
                .collect();
            Ok(match others[..] {
                [p] if (2..=maps_spec::AUTO_PANELS).contains(&plan.axes[p].axis.len()) => Some(p),
                _ => None,
            })
        }
    }
}

/// The small multiples of map `spec` over axis `p`: one map per value of `p`, from the cells
/// of `acc` grouped by (p, a1, a2).
fn panels_picture(
    plan: &Plan,
    spec: &MapSpec,
    p: usize,
    acc: &MapAcc,
    sh: &Shade,
    contours: &[bool],
    feasible: Option<&[f64]>,
) -> SweepPicture {
    let (a1, a2) = spec.axes;
    let n = (plan.axes[a1].axis.len() * plan.axes[a2].axis.len()) as usize;
    let panels = acc
        .cells()
        .chunks(n)
        .enumerate()
        .map(|(k, chunk)| {
            let cells: Vec<Option<&Cell>> = chunk.iter().map(Option::as_ref).collect();
            (
                panel_caption(plan, p, k as u64),
                picture(
                    plan,
                    spec.axes,
                    &cells,
                    sh,
                    contours,
                    feasible.map(|f| &f[k * n..(k + 1) * n]),
                ),
            )
        })
        .collect();
    let t = title(plan, &[a1, a2, p]).replacen(
        " sweep outcome",
        &format!(" sweep outcome by {}", plan.axes[p].param),
        1,
    );
    SweepPicture::Panels {
        stem: format!("{}__panels_{}", map_stem(plan, spec), plan.axes[p].param),
        title: t,
        panels,
    }
}

/// The maps of `dir` only (the worst-case maps, as `rotorsweep sweep` writes their CSV).
pub fn sweep_maps(dir: &Path) -> Result<Vec<SweepMap>, Error> {
    Ok(sweep_pictures(dir, &PlotOptions::default())?
        .into_iter()
        .filter_map(|p| match p {
            SweepPicture::Map(m) => Some(*m),
            _ => None,
        })
        .collect())
}

/// `map_<p1>__<p2>`, and `__shade_<column>` when the entry (or `--shade`) names its shade
/// column.
fn map_stem(plan: &Plan, spec: &MapSpec) -> String {
    let (a1, a2) = spec.axes;
    let mut s = format!("map_{}__{}", plan.axes[a1].param, plan.axes[a2].param);
    if let Some(c) = &spec.shading.column {
        s.push_str(&format!("__shade_{c}"));
    }
    s
}

/// `<param> = <value>` of value `k` of axis `a`.
fn panel_caption(plan: &Plan, a: usize, k: u64) -> String {
    let ax = &plan.axes[a];
    format!("{} = {}", ax.param, ax.axis.value(k).text())
}

/// The shade of a map: (cases.csv column, shown label, factor, scale).
struct Shade {
    label: String,
    factor: f64,
    scale: ShadeScale,
}

fn shade(spec: &MapSpec, col: &str) -> Shade {
    let (label, factor) = column_label(col);
    let sh = &spec.shading;
    Shade {
        label,
        factor,
        scale: ShadeScale {
            log: sh.scale == ColourScale::Log,
            range: sh.range.map(|(a, b)| (a * factor, b * factor)),
        },
    }
}

/// The line plot of one [`LineSpec`]: one panel per metric against the axis, one line per
/// value of `by`, the stable points as open circles on the line and the other outcomes marked
/// (unsettled triangles, diverged crosses, touchdown squares; a point without a value drawn
/// at the panel's lowest value).
fn line_picture(plan: &Plan, spec: &LineSpec, acc: &MapAcc) -> SweepPicture {
    let x = plot_axis(plan, spec.axis);
    let nx = plan.axes[spec.axis].axis.len() as usize;
    let n_by = spec.by.map_or(1, |b| plan.axes[b].axis.len() as usize);
    let cells = acc.cells();
    let mut panels = Vec::new();
    for (m, metric) in spec.metrics.iter().enumerate() {
        let (y_label, factor) = column_label(metric);
        let mut series = Vec::new();
        let mut marks: [Vec<(f64, f64, bool)>; 3] = Default::default();
        let mut lowest = f64::INFINITY;
        for b in 0..n_by {
            let mut pts: Vec<(f64, f64)> = Vec::new();
            for i in 0..nx {
                let xv = x.values[x.pos[i]];
                let Some(c) = &cells[b * nx + i] else {
                    // no case: a gap in the line, never joined across
                    pts.push((xv, f64::NAN));
                    continue;
                };
                let y = c.kept[m] * factor;
                if y.is_finite() {
                    lowest = lowest.min(y);
                }
                // A touchdown or diverged case's value is that of a run cut short: the line
                // breaks there (its marker shows the point), so it never joins across.
                let cut = matches!(c.outcome, Outcome::Touchdown | Outcome::Diverged);
                pts.push((xv, if cut { f64::NAN } else { y }));
                let k = match c.outcome {
                    Outcome::Stable | Outcome::Contact => continue,
                    Outcome::Unsettled => 0,
                    Outcome::Diverged => 1,
                    Outcome::Touchdown => 2,
                };
                marks[k].push((xv, y, y.is_finite()));
            }
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            let label = match spec.by {
                Some(a) => panel_caption(plan, a, b as u64),
                None => String::new(),
            };
            let colour = [0, 2, 5, 6, 7, 3][b % 6];
            series.push(Series {
                label,
                x: pts.iter().map(|p| p.0).collect(),
                y: pts.iter().map(|p| p.1).collect(),
                style: Style::line_markers(colour),
            });
        }
        if !lowest.is_finite() {
            lowest = 0.0;
        }
        for (k, (name, line, colour)) in [
            ("unsettled", Line::Triangles, 4),
            ("diverged", Line::Crosses, 3),
            ("touchdown", Line::Squares, 1),
        ]
        .into_iter()
        .enumerate()
        {
            if marks[k].is_empty() {
                continue;
            }
            let moved = marks[k].iter().any(|p| !p.2);
            series.push(Series {
                label: if moved {
                    format!("{name} (no value: at the lowest)")
                } else {
                    name.to_string()
                },
                x: marks[k].iter().map(|p| p.0).collect(),
                y: marks[k]
                    .iter()
                    .map(|p| if p.2 { p.1 } else { lowest })
                    .collect(),
                style: Style::new(line, colour),
            });
        }
        panels.push(Panel {
            title: format!("({}) {y_label}", (b'a' + m as u8) as char),
            x_label: x.label.clone(),
            y_label,
            series,
            equal_axes: false,
        });
    }
    let mut axes = vec![spec.axis];
    let mut stem = format!("lines_{}", plan.axes[spec.axis].param);
    if let Some(b) = spec.by {
        axes.push(b);
        stem.push_str(&format!("__by_{}", plan.axes[b].param));
    }
    let t = title(plan, &axes).replacen(
        " sweep outcome",
        &format!(" sweep against {}", plan.axes[spec.axis].param),
        1,
    );
    SweepPicture::Lines {
        stem,
        title: t,
        panels,
    }
}

/// With `[[constraint]]` tables (a `feasible` column): per accumulator and per cell, 1 when every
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
            let k = m.cell_of(plan, id);
            g[k] = if g[k].is_nan() { ok } else { g[k].min(ok) };
        }
        Ok(())
    })?;
    Ok(grids.into_iter().map(Some).collect())
}

/// The picture of one reduced map (`cells`, p1 index slowest): cells placed on the sorted axis
/// values (axis indices with equal values fall on one picture cell, reduced again), the
/// stable cells shaded by the kept column, the level lines of the [`MAX_COLUMNS`] present
/// in `cases.csv`, and with `feasible` (per map cell, as `m`) the feasible-region line.
fn picture(
    plan: &Plan,
    (a1, a2): (usize, usize),
    m: &[Option<&Cell>],
    shade: &Shade,
    contours: &[bool],
    feasible: Option<&[f64]>,
) -> MapData {
    // p1 on x, p2 on y.
    let (x, y) = (plot_axis(plan, a1), plot_axis(plan, a2));
    let (nx, ny) = (x.values.len(), y.values.len());
    let len2 = plan.axes[a2].axis.len() as usize;
    let mut cells: Vec<Option<Cell>> = vec![None; nx * ny];
    for (k, c) in m.iter().enumerate() {
        let Some(c) = c else { continue };
        let j = y.pos[k % len2] * nx + x.pos[k / len2];
        match &mut cells[j] {
            Some(have) => have.merge(c),
            none => *none = Some((*c).clone()),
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
        for (zone, db) in model::analysis::linear::IsoZones::default().limits() {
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
    MapData {
        x_label: x.label,
        y_label: y.label,
        outcome: (0..ny)
            .map(|iy| {
                (0..nx)
                    .map(|ix| cells[iy * nx + ix].as_ref().map(|c| c.outcome))
                    .collect()
            })
            .collect(),
        shade: Some((shade.label.clone(), grid(&|c| c.kept[0] * shade.factor))),
        shade_scale: shade.scale,
        contours: lines,
        xs: x.values,
        ys: y.values,
    }
}

/// The base case's values of the map axes `(a1, a2)` (the sweep's `[base]` over the MODEL.md
/// defaults; a parameter derived by default, such as beta, takes its table default) as a
/// marked point, when both are numbers inside the axes' ranges: the design point that the
/// sweep varies around (the paper's P = 12039 A/m, D = 111 A s/m on a gains map).
fn base_point(plan: &Plan, (a1, a2): (usize, usize)) -> Option<MapPoint> {
    let value = |a: usize| -> Option<(f64, String)> {
        let name = plan.axes[a].param;
        let spec = params::spec(name)?;
        let v = (spec.raw)(&plan.base)
            .and_then(Value::num)
            .or_else(|| spec.default.split_whitespace().next()?.parse::<f64>().ok())?;
        let shown = plot_axis(plan, a);
        let (label, factor) = params::label(name);
        let x = v * factor;
        let (lo, hi) = (shown.values.first()?, shown.values.last()?);
        (x >= *lo && x <= *hi).then(|| (x, point_text(&label, x)))
    };
    let ((x, tx), (y, ty)) = (value(a1)?, value(a2)?);
    Some(MapPoint {
        x,
        y,
        label: format!("base case {tx}, {ty}"),
    })
}

/// `P gain = 12039 A/m`, `β = 0.9`: the axis label `label` (`P gain (A/m)`, `β = r_i / r_o
/// (-)`) as a symbol, `=`, the shown value `x` and its unit.
fn point_text(label: &str, x: f64) -> String {
    let (sym, unit) = match label.rsplit_once(" (") {
        Some((s, u)) => (s, u.trim_end_matches(')')),
        None => (label, "-"),
    };
    let sym = sym.split(" = ").next().unwrap_or(sym);
    let x = model::util::sig(x);
    if unit == "-" {
        format!("{sym} = {x}")
    } else {
        format!("{sym} = {x} {unit}")
    }
}

/// `<description>: <scenario> sweep outcome (worst case over <the axes not in `shown`>)`, the
/// sweep file's `description` or, without one, its `name`.
fn title(plan: &Plan, shown: &[usize]) -> String {
    let others: Vec<&str> = plan
        .axes
        .iter()
        .enumerate()
        .filter(|(k, _)| !shown.contains(k))
        .map(|(_, x)| x.param)
        .collect();
    let what = plan.description.as_deref().unwrap_or(&plan.name);
    let mut title = format!("{what}: {} sweep outcome", plan.scenario.name());
    if !others.is_empty() {
        title.push_str(&format!(" (worst case over {})", others.join(", ")));
    }
    title
}

/// Renders every picture of the sweep folder `dir` into `out` (created if missing) as
/// `<stem>.png` and `.svg`: the maps, small multiples and line plots, the scatter pictures,
/// and for a tolerance study the [`DEFAULT_DESIGN_COLUMNS`] maps of `designs.csv` with
/// contours at [`DEFAULT_LEVELS`]; returns the stems written. Nothing is written when `dir`
/// is bad input, nor when a picture exists and `overwrite` is false.
pub fn plot_sweep_dir(dir: &Path, out: &Path, overwrite: bool) -> Result<Vec<PathBuf>, Error> {
    plot_sweep_dir_with(dir, out, &PlotOptions::default(), &[], &[], overwrite)
}

/// [`plot_sweep_dir`] with the `plot` flags `opts` and the `designs.csv` columns and contour
/// levels of the design maps (`--column`, `--levels`; empty: the defaults). Columns or levels
/// given for a folder without design maps (not a tolerance study, or one without maps) are
/// refused, naming the flag: they would do nothing.
pub fn plot_sweep_dir_with(
    dir: &Path,
    out: &Path,
    opts: &PlotOptions,
    columns: &[String],
    levels: &[f64],
    overwrite: bool,
) -> Result<Vec<PathBuf>, Error> {
    let folder = Finished::open(dir)?;
    let plan = &folder.plan;
    let designs = if plan.uncertain.is_some() && !plan.maps.is_empty() {
        let given = !columns.is_empty();
        let cols: Vec<String> = if given {
            columns.to_vec()
        } else {
            DEFAULT_DESIGN_COLUMNS.map(String::from).to_vec()
        };
        let levels = if levels.is_empty() {
            &DEFAULT_LEVELS[..]
        } else {
            levels
        };
        design_maps(dir, plan, &cols, given, levels)?
    } else {
        let why = if plan.uncertain.is_none() {
            "is not a tolerance study (no [uncertain] table, so no designs.csv)"
        } else {
            "is a tolerance study without maps (no map pair to draw designs.csv over)"
        };
        let flag = match (columns.first(), levels.first()) {
            (Some(c), _) => Some(format!("--column {c}")),
            (None, Some(l)) => Some(format!("--levels {}", model::util::fmt_f64(*l))),
            (None, None) => None,
        };
        if let Some(flag) = flag {
            return Err(Error::Input(format!(
                "{flag}: draws the design maps of a tolerance study, and {} {why}: it would do nothing; drop it",
                dir.display()
            )));
        }
        Vec::new()
    };
    let pictures = sweep_pictures(dir, opts)?;
    idle_flags(dir, plan, opts, &pictures)?;
    let scatters = scatters(&folder)?;
    if !overwrite {
        let stems = pictures
            .iter()
            .map(|p| p.stem())
            .chain(scatters.iter().map(|s| s.0.as_str()))
            .chain(designs.iter().map(|m| m.stem.as_str()));
        for stem in stems {
            plot::refuse_existing(&out.join(stem))?;
        }
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut written = Vec::new();
    for p in &pictures {
        let stem = out.join(p.stem());
        match p {
            SweepPicture::Map(m) => match &m.point {
                Some(p) => stability_map_point(&stem, &m.title, &m.data, &[], p)?,
                None => stability_map(&stem, &m.title, &m.data)?,
            },
            SweepPicture::Panels { title, panels, .. } => stability_panels(&stem, title, panels)?,
            SweepPicture::Lines { title, panels, .. } => line_panels(&stem, title, panels)?,
        }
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

/// Refuses `plot` flags that would do nothing or draw an empty picture for the folder `dir`
/// of `plan` with these `pictures` (issue 22): `--shade`, `--scale`, `--range`, `--panels`
/// without a map, `--metrics` without a line plot, and a `--shade` or `--metrics` column that is NaN
/// in every row ([`sweep::maps_spec::unfilled_column`]).
fn idle_flags(
    dir: &Path,
    plan: &Plan,
    opts: &PlotOptions,
    pictures: &[SweepPicture],
) -> Result<(), Error> {
    let maps = pictures
        .iter()
        .any(|p| !matches!(p, SweepPicture::Lines { .. }));
    let lines = pictures
        .iter()
        .any(|p| matches!(p, SweepPicture::Lines { .. }));
    let map_flag = [
        (opts.shade.is_some(), "--shade"),
        (opts.scale.is_some(), "--scale"),
        (opts.range.is_some(), "--range"),
        (opts.panels.is_some(), "--panels"),
    ]
    .into_iter()
    .find(|f| f.0);
    let idle = match (map_flag, opts.metrics.is_some()) {
        (Some((_, flag)), _) if !maps => Some((flag, "sets the shading of the maps", "no map")),
        (_, true) if !lines => Some((
            "--metrics",
            "sets the metrics of the line plots",
            "no line plot",
        )),
        _ => None,
    };
    if let Some((flag, what, none)) = idle {
        return Err(Error::Input(format!(
            "{flag} {what}, and {} has {none}: it would do nothing; drop it",
            dir.display()
        )));
    }
    let speed_range = plan.speed_range.is_some();
    let cols = opts
        .shade
        .iter()
        .map(|c| ("--shade", c))
        .chain(opts.metrics.iter().flatten().map(|c| ("--metrics", c)));
    for (flag, col) in cols {
        if let Some(why) = sweep::maps_spec::unfilled_column(col, plan.linear, speed_range) {
            return Err(Error::Input(format!(
                "{flag} {col}: {why}; the column is NaN in every row of {}, the picture would be empty",
                dir.display()
            )));
        }
    }
    Ok(())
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
    given: bool,
    levels: &[f64],
) -> Result<Vec<SweepMap>, Error> {
    let path = dir.join("designs.csv");
    let t = Table::read(&path)?;
    for c in columns {
        if t.header().find(c).is_none() || c == "design_id" {
            // the default columns missing: the file is at fault, not a flag (issue 22)
            return Err(Error::Input(if given {
                format!(
                    "--column {c}: not a designs.csv column; allowed are {}",
                    t.header().names().get(1..).unwrap_or_default().join(", ")
                )
            } else {
                format!(
                    "{}: has no column {c} (every tolerance study's designs.csv has {}); the file is damaged or not written by rotorsweep: rerun the sweep, or restore designs.csv",
                    path.display(),
                    DEFAULT_DESIGN_COLUMNS.join(" and ")
                )
            }));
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
                point: None,
                data: MapData {
                    x_label: x.label.clone(),
                    y_label: y.label.clone(),
                    xs: x.values.clone(),
                    ys: y.values.clone(),
                    outcome: seen
                        .iter()
                        .map(|r| {
                            r.iter()
                                .map(|&s| s.then_some(model::metrics::Outcome::Stable))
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
                    shade_scale: ShadeScale::default(),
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
    rd.for_each_case(0, |h, _, row| {
        let o = row.outcome(h, oc)?;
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
            let ((lx, sx), (ly, sy)) = (params::label(p1), params::label(p2));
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

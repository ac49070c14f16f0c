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
use crate::metrics::Outcome;
use crate::sweep::map::rank;
use crate::sweep::params::Value;
use crate::sweep::plan::Plan;
use std::path::{Path, PathBuf};

/// ISO 14839-3 (2006) zone limits of the peak sensitivity function, dB: A/B, B/C, C/D (the
/// settings of [`crate::analysis::linear::IsoZones`]).
pub fn iso_14839_3_limits_db() -> [(&'static str, f64); 3] {
    let z = crate::analysis::linear::IsoZones::default();
    [("A/B", z.a_b_db), ("B/C", z.b_c_db), ("C/D", z.c_d_db)]
}

/// Axis label (with unit) and the factor from the `cases.csv` value to the shown value.
pub fn param_label(name: &str) -> (String, f64) {
    let (l, k) = match name {
        "p_a_per_m" => ("P gain (A/m)", 1.0),
        "d_as_per_m" => ("D gain (A·s/m)", 1.0),
        "tau_d_s" => ("derivative filter τ_d (ms)", 1e3),
        "i0_a" => ("bias current i_0 (A)", 1.0),
        "i_sat_a" => ("saturation current i_sat (A)", 1.0),
        "force_n" => ("step force (N)", 1.0),
        "t_step_s" => ("step time (s)", 1.0),
        "rpm" => ("speed (rpm)", 1.0),
        "unbalance_scale" => ("unbalance scale (-)", 1.0),
        "balance_grade_mm_s" => ("balance grade G (mm/s)", 1.0),
        "beta" => ("β = r_i / r_o (-)", 1.0),
        "height_m" => ("height h (mm)", 1e3),
        "mu_r" => ("linear μ_r (-)", 1.0),
        "n_cells" => ("material cells n_cells (-)", 1.0),
        "clearance_m" => ("clearance (mm)", 1e3),
        "t_end_s" => ("t_end (s)", 1.0),
        "dt_s" => ("time step dt (µs)", 1e6),
        "g0_m" => ("nominal gap g_0 (mm)", 1e3),
        "turns" => ("coil turns N (-)", 1.0),
        other => return (other.to_string(), 1.0),
    };
    (l.to_string(), k)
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

/// The sorted unique shown values of axis `a` and, per axis index, its position among them.
/// A non-numeric axis (material) takes its list position as value.
fn axis_values(plan: &Plan, a: usize) -> (Vec<f64>, Vec<usize>, String) {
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
    (sorted, pos, label)
}

#[derive(Clone, Copy)]
struct Cell {
    rank: u8,
    peak: f64,
    outcome: Outcome,
    shade: f64,
}

/// Reads `dir` (a finished sweep folder: `sweep.toml`, `cases.csv`, `summary.json`) into its
/// maps. Bad input (no such folder, no `cases.csv`, an unfinished or sharded run, a sweep
/// without maps, a malformed row) is an input error naming the file.
pub fn sweep_maps(dir: &Path) -> Result<Vec<SweepMap>, Error> {
    if !dir.is_dir() {
        return Err(Error::Input(format!("{}: no such folder", dir.display())));
    }
    let cases = dir.join("cases.csv");
    if !cases.is_file() {
        return Err(Error::Input(format!(
            "{}: no cases.csv here; give the output folder of `rotorsweep sweep`",
            dir.display()
        )));
    }
    let toml = dir.join("sweep.toml");
    if !toml.is_file() {
        return Err(Error::Input(format!(
            "{}: no sweep.toml here; give the output folder of `rotorsweep sweep`",
            dir.display()
        )));
    }
    let plan = crate::sweep::file::load(&toml)?;
    if !dir.join("summary.json").is_file() {
        return Err(Error::Input(format!(
            "{}: no summary.json: the sweep is unfinished or a shard (finish it with --resume, or merge the shards)",
            dir.display()
        )));
    }
    if plan.maps.is_empty() {
        return Err(Error::Input(format!(
            "{}: the sweep names no maps (add e.g. maps = [[\"p_a_per_m\", \"d_as_per_m\"]] to the sweep file)",
            toml.display()
        )));
    }

    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(&cases)
        .map_err(|e| Error::Input(format!("{}: {e}", cases.display())))?;
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| Error::Input(format!("{}: {e}", cases.display())))?
        .iter()
        .map(String::from)
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    let need = |name: &str| {
        col(name).ok_or_else(|| Error::Input(format!("{}: no column {name}", cases.display())))
    };
    let (shade_col, shade_label) = match plan.scenario {
        Scenario::Step => ("peak_x_a_m", "peak x_A (mm)"),
        Scenario::Unbalance => ("final_orbit_b_m", "final orbit B (mm)"),
    };
    let c_id = need("case_id")?;
    let c_out = need("outcome")?;
    let c_shade = need(shade_col)?;
    let c_pa = need("peak_orbit_a_m")?;
    let c_pb = need("peak_orbit_b_m")?;
    let c_eig = col("max_re_eig_per_s");
    let c_sens = col("sensitivity_peak_db");

    struct Acc {
        a1: usize,
        a2: usize,
        xs: Vec<f64>,
        ys: Vec<f64>,
        px: Vec<usize>,
        py: Vec<usize>,
        xl: String,
        yl: String,
        cells: Vec<Option<Cell>>,
        eig: Vec<f64>,
        sens: Vec<f64>,
    }
    let mut accs: Vec<Acc> = plan
        .maps
        .iter()
        .map(|&(a1, a2)| {
            // p1 on x, p2 on y.
            let (xs, px, xl) = axis_values(&plan, a1);
            let (ys, py, yl) = axis_values(&plan, a2);
            let n = xs.len() * ys.len();
            Acc {
                a1,
                a2,
                xs,
                ys,
                px,
                py,
                xl,
                yl,
                cells: vec![None; n],
                eig: vec![f64::NAN; n],
                sens: vec![f64::NAN; n],
            }
        })
        .collect();

    let mut rows = 0u64;
    for (k, rec) in rdr.records().enumerate() {
        let bad = |msg: String| Error::Input(format!("{}: row {}: {msg}", cases.display(), k + 2));
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let id: u64 = rec
            .get(c_id)
            .and_then(|s| s.parse().ok())
            .filter(|&i| i < plan.n_cases)
            .ok_or_else(|| {
                bad(format!(
                    "case_id is not a case of this sweep (0..{})",
                    plan.n_cases
                ))
            })?;
        let outcome = rec
            .get(c_out)
            .and_then(Outcome::parse)
            .ok_or_else(|| bad("outcome is not stable/unsettled/diverged/touchdown".into()))?;
        let num = |c: usize| {
            rec.get(c)
                .and_then(|s| s.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        let (pa, pb) = (num(c_pa), num(c_pb));
        let peak = if pa.is_nan() || pb.is_nan() {
            f64::INFINITY
        } else {
            pa.max(pb)
        };
        let cell = Cell {
            rank: rank(outcome),
            peak,
            outcome,
            shade: num(c_shade) * 1e3,
        };
        for a in &mut accs {
            let ix = a.px[plan.axis_index(id, a.a1) as usize];
            let iy = a.py[plan.axis_index(id, a.a2) as usize];
            let j = iy * a.xs.len() + ix;
            let worse = match &a.cells[j] {
                None => true,
                Some(c) => cell.rank > c.rank || (cell.rank == c.rank && cell.peak > c.peak),
            };
            if worse {
                a.cells[j] = Some(cell);
            }
            if let Some(c) = c_eig {
                a.eig[j] = a.eig[j].max(num(c));
            }
            if let Some(c) = c_sens {
                a.sens[j] = a.sens[j].max(num(c));
            }
        }
        rows += 1;
    }
    if rows != plan.n_cases {
        return Err(Error::Input(format!(
            "{}: {rows} rows, the sweep has {} cases",
            cases.display(),
            plan.n_cases
        )));
    }

    let out = accs
        .into_iter()
        .map(|a| {
            let (nx, ny) = (a.xs.len(), a.ys.len());
            let grid = |f: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
                (0..ny)
                    .map(|iy| (0..nx).map(|ix| f(iy * nx + ix)).collect())
                    .collect()
            };
            let mut contours = Vec::new();
            if c_eig.is_some() {
                contours.push(Contour {
                    label: "linear boundary max Re(eig) = 0".into(),
                    values: grid(&|j| a.eig[j]),
                    level: 0.0,
                });
            }
            if c_sens.is_some() {
                for (zone, db) in iso_14839_3_limits_db() {
                    contours.push(Contour {
                        label: format!("ISO 14839-3 {zone} {db} dB"),
                        values: grid(&|j| a.sens[j]),
                        level: db,
                    });
                }
            }
            let others: Vec<&str> = plan
                .axes
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != a.a1 && *k != a.a2)
                .map(|(_, x)| x.param)
                .collect();
            let (p1, p2) = (plan.axes[a.a1].param, plan.axes[a.a2].param);
            let mut title = format!("{}: {} sweep outcome", plan.name, plan.scenario.name());
            if !others.is_empty() {
                title.push_str(&format!(" (worst case over {})", others.join(", ")));
            }
            SweepMap {
                stem: format!("map_{p1}__{p2}"),
                title,
                data: MapData {
                    x_label: a.xl,
                    y_label: a.yl,
                    outcome: (0..ny)
                        .map(|iy| {
                            (0..nx)
                                .map(|ix| a.cells[iy * nx + ix].map(|c| c.outcome))
                                .collect()
                        })
                        .collect(),
                    shade: Some((
                        shade_label.to_string(),
                        grid(&|j| a.cells[j].map_or(f64::NAN, |c| c.shade)),
                    )),
                    contours,
                    xs: a.xs,
                    ys: a.ys,
                },
            }
        })
        .collect();
    Ok(out)
}

/// Renders every map of the sweep folder `dir` into `out` (created if missing) as
/// `map_<p1>__<p2>.png` and `.svg`; returns the stems written. Nothing is written when `dir`
/// is bad input.
pub fn plot_sweep_dir(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, Error> {
    let maps = sweep_maps(dir)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut written = Vec::new();
    for m in &maps {
        let stem = out.join(&m.stem);
        stability_map(&stem, &m.title, &m.data)?;
        written.push(stem);
    }
    Ok(written)
}

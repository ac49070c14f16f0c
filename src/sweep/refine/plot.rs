//! `rotorsweep plot` of a refined map folder ([`plot_folder`]): the pictures the run draws,
//! rebuilt from the folder's files (`sweep.toml`, `cases.csv`, the map at the finest
//! resolution with its `source` and `source_case` columns), one picture per slice: the outcome
//! per finest point, the computed points as dots, every criterion's boundaries as level lines.

use super::{Done, Table};
use crate::error::Error;
use crate::sweep::cases::{CasesReader, Table as Csv};
use crate::sweep::file;
use std::path::{Path, PathBuf};

/// Whether `dir` holds a refined sweep (its `sweep.toml` has a `[refine]` table).
pub fn is_refined(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("sweep.toml"))
        .ok()
        .and_then(|t| toml::from_str::<toml::Value>(&t).ok())
        .is_some_and(|v| v.get("refine").is_some())
}

/// Draws the pictures of the refined folder `dir` into `out` (refusing existing ones unless
/// `overwrite`): `map_<p1>__<p2>` for one slice, `map_<p1>__<p2>__slice<k>` per slice k
/// otherwise (the slice's values in the title). Returns the stems written.
pub fn plot_folder(dir: &Path, out: &Path, overwrite: bool) -> Result<Vec<PathBuf>, Error> {
    let path = dir.join("sweep.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let plan = file::parse(&path, &text)?;
    let r = match super::parse(&plan, &path, &text)? {
        Some(Table::Map(r)) => r,
        Some(Table::Line(_)) => {
            return Err(Error::Input(format!(
                "{}: a 1-D refined sweep has no map to draw; its brackets are in boundary_<axis>.csv",
                dir.display()
            )));
        }
        None => {
            return Err(Error::Input(format!(
                "{}: not a refined sweep",
                dir.display()
            )));
        }
    };
    if !dir.join("summary.json").exists() {
        return Err(Error::Input(format!(
            "{}: the run has not finished (no summary.json); finish it with --resume first",
            dir.display()
        )));
    }
    let state = dir.join("state.json").exists();
    if let Some(k) = state
        .then(|| crate::sweep::engine::read_state(dir))
        .transpose()?
        .and_then(|s| s.shard)
    {
        return Err(Error::Input(format!(
            "{}: shard {k} of a refined sweep (its map holds only its own slices); merge the shards with `rotorsweep merge` and plot the merged folder",
            dir.display()
        )));
    }
    let done = read_cases(&dir.join("cases.csv"))?;
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    let stem = format!("map_{n1}__{n2}");
    let map_path = dir.join(format!("{stem}.csv"));
    let map = Csv::read(&map_path)?;
    let per_slice = r.fine.0 as usize * r.fine.1 as usize;
    if map.len() != per_slice * r.slices as usize {
        return Err(Error::Input(format!(
            "{}: {} rows, expected {} (the finest grid times {} slices)",
            map_path.display(),
            map.len(),
            per_slice * r.slices as usize,
            r.slices
        )));
    }
    let src = sources(&map, &map_path, done.len())?;
    let stems: Vec<PathBuf> = (0..r.slices)
        .map(|s| {
            out.join(if r.slices == 1 {
                stem.clone()
            } else {
                format!("{stem}__slice{s}")
            })
        })
        .collect();
    if !overwrite {
        for st in &stems {
            for ext in ["png", "svg"] {
                let p = st.with_extension(ext);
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
    let fine = (r.fine_axis(&plan, 0), r.fine_axis(&plan, 1));
    for (s, st) in stems.iter().enumerate() {
        let base = s * per_slice;
        let get = |k: usize| {
            let (id, computed) = src[base + k];
            (&done[id], computed)
        };
        let label: Vec<String> = r
            .others
            .iter()
            .map(|&a| {
                format!(
                    "{} = {}",
                    plan.axes[a].param,
                    map.get(base, plan.axes[a].param)
                )
            })
            .collect();
        let slice = if label.is_empty() {
            String::new()
        } else {
            format!(" ({})", label.join(", "))
        };
        super::output::picture(&plan, &r, &fine, &get, st, &slice)?;
    }
    Ok(stems)
}

/// Each finest point's `(source_case, computed)` from the map CSV at `path`: `source_case` a
/// case id of `cases.csv` (`n_done` rows), `source` computed or inherited; anything else is
/// refused, naming the file and row.
fn sources(map: &Csv, map_path: &Path, n_done: usize) -> Result<Vec<(usize, bool)>, Error> {
    let mut src: Vec<(usize, bool)> = Vec::with_capacity(map.len());
    for k in 0..map.len() {
        let id = map.num(k, "source_case");
        if !(id >= 0.0 && id.fract() == 0.0 && (id as usize) < n_done) {
            return Err(Error::Input(format!(
                "{}: row {}: source_case {} is not a case of cases.csv",
                map_path.display(),
                k + 1,
                map.get(k, "source_case")
            )));
        }
        // anything else was drawn as inherited (source=imagined, exit 0: issue 22)
        let computed = match map.get(k, "source") {
            "computed" => true,
            "inherited" => false,
            other => {
                return Err(Error::Input(format!(
                    "{}: row {}: source = {other:?}: allowed are computed or inherited (the file is damaged or not written by rotorsweep)",
                    map_path.display(),
                    k + 1
                )));
            }
        };
        src.push((id as usize, computed));
    }
    Ok(src)
}

/// The rows of a refined `cases.csv`, by case id (= row order), read with the one
/// `cases.csv` reader ([`CasesReader`]: field counts and case ids checked).
fn read_cases(path: &Path) -> Result<Vec<Done>, Error> {
    let mut rd = CasesReader::open(path)?;
    if rd.header()?.line() != super::header().join(",") {
        return Err(Error::Input(format!(
            "{}: its header is not a refined map's cases.csv (written by another rotorsweep version?)",
            path.display()
        )));
    }
    let oc = rd.header()?.col("outcome")?;
    let mut done = Vec::new();
    rd.for_each_case(0, |h, case_id, row| {
        done.push(Done {
            case_id,
            outcome: row.outcome(h, oc)?,
            fields: row.fields().map(String::from).collect(),
        });
        Ok(())
    })?;
    Ok(done)
}

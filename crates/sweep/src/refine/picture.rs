//! The map pictures of a refined map folder as data ([`RefinedFolder`]), rebuilt from the
//! folder's files (`sweep.toml`, `cases.csv`, the map at the finest resolution with its
//! `source` and `source_case` columns), one per slice: the outcome per finest point, the
//! computed points as dots, every criterion's boundaries as level lines. The same data as the
//! run's own picture ([`crate::refine::output::picture`]); `rotorsweep plot` and `merge` draw it.

use crate::cases::{CasesReader, Table as Csv};
use crate::file;
use crate::folder::{CASES_FILE, STATE_FILE, SUMMARY_FILE, SWEEP_FILE};
use crate::plan::{Axis, Plan};
use crate::refine::parse::Table;
use crate::refine::spec::{Done, Refine};
use model::error::Error;
use model::map_data::MarkedMap;
use std::path::Path;

/// Whether `dir` holds a refined sweep (its `sweep.toml` has a `[refine]` table).
pub fn is_refined(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join(SWEEP_FILE))
        .ok()
        .and_then(|t| toml::from_str::<toml::Value>(&t).ok())
        .is_some_and(|v| v.get("refine").is_some())
}

/// A finished, unsharded refined map folder, read back: its plan, its `[refine]` table, the
/// rows of `cases.csv` and every finest point's source.
pub struct RefinedFolder {
    plan: Plan,
    r: Refine,
    fine: (Axis, Axis),
    done: Vec<Done>,
    /// Per finest point (all slices): `(case id, computed)`.
    src: Vec<(usize, bool)>,
    /// The map file, for the slices' values.
    map: Csv,
}

impl RefinedFolder {
    /// Reads the refined folder `dir`. Refused, naming the folder: a 1-D refined sweep (no
    /// map), a folder that is not refined, an unfinished run, a shard, a damaged map file.
    pub fn open(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(SWEEP_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        let plan = file::parse(&path, &text)?;
        let r = match crate::refine::parse::parse(&plan, &path, &text)? {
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
        finished_whole(dir)?;
        let done = read_cases(&dir.join(CASES_FILE))?;
        let map_path = dir.join(format!("{}.csv", map_stem(&plan, &r)));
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
        let fine = (r.fine_axis(&plan, 0), r.fine_axis(&plan, 1));
        Ok(RefinedFolder {
            plan,
            r,
            fine,
            done,
            src,
            map,
        })
    }

    /// The slices (one picture each).
    pub fn slices(&self) -> u64 {
        self.r.slices
    }

    /// The file stem of slice `s`'s picture: `map_<p1>__<p2>` for one slice,
    /// `map_<p1>__<p2>__slice<s>` otherwise.
    pub fn stem(&self, s: u64) -> String {
        let stem = map_stem(&self.plan, &self.r);
        if self.r.slices == 1 {
            stem
        } else {
            format!("{stem}__slice{s}")
        }
    }

    /// The picture of slice `s` (with several slices, the slice's values in the title).
    pub fn picture(&self, s: u64) -> MarkedMap {
        let (plan, r) = (&self.plan, &self.r);
        let per_slice = r.fine.0 as usize * r.fine.1 as usize;
        let base = s as usize * per_slice;
        let get = |k: usize| {
            let (id, computed) = self.src[base + k];
            (&self.done[id], computed)
        };
        let label: Vec<String> = r
            .others
            .iter()
            .map(|&a| {
                format!(
                    "{} = {}",
                    plan.axes[a].param,
                    self.map.get(base, plan.axes[a].param)
                )
            })
            .collect();
        let slice = if label.is_empty() {
            String::new()
        } else {
            format!(" ({})", label.join(", "))
        };
        crate::refine::output::picture(plan, r, &self.fine, &get, self.stem(s), &slice)
    }
}

/// `map_<p1>__<p2>`: the stem of the map file and of the one-slice picture.
fn map_stem(plan: &Plan, r: &Refine) -> String {
    let (n1, n2) = (plan.axes[r.axes.0].param, plan.axes[r.axes.1].param);
    format!("map_{n1}__{n2}")
}

/// Refuses a folder whose run has not finished (no `summary.json`) and a shard's folder.
fn finished_whole(dir: &Path) -> Result<(), Error> {
    if !dir.join(SUMMARY_FILE).exists() {
        return Err(Error::Input(format!(
            "{}: the run has not finished (no summary.json); finish it with --resume first",
            dir.display()
        )));
    }
    let state = dir.join(STATE_FILE).exists();
    if let Some(k) = state
        .then(|| crate::engine::read_state(dir))
        .transpose()?
        .and_then(|s| s.shard)
    {
        return Err(Error::Input(format!(
            "{}: shard {k} of a refined sweep (its map holds only its own slices); merge the shards with `rotorsweep merge` and plot the merged folder",
            dir.display()
        )));
    }
    Ok(())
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
    if rd.header()?.line() != crate::refine::spec::header().join(",") {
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

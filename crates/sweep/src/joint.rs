//! Designs joined across sweeps (issue 24). A sweep has one scenario, so a design question
//! that asks one controller to pass a step case *and* unbalance cases runs one sweep per
//! scenario over the same design axes, each with its `[[constraint]]`s, and joins the finished
//! folders here. With `keys` the design columns (e.g. the gains), design `d` is the tuple of
//! their values as written in `cases.csv`, and
//!
//! ```text
//! feasible_f(d) = AND over the cases i of folder f with key(i) = d of feasible_i
//! feasible(d)   = AND over the folders f of feasible_f(d)
//! ```
//!
//! (`feasible_i` the `cases.csv` column of the constraints: no touchdown and every constraint
//! holds). Every folder must be a finished sweep (its `summary.json` written), have the
//! `feasible` column and every key column, and hold the same designs; anything else is an
//! input error naming the folder and what is missing. `joint.csv` has one row per design in
//! the first folder's order: the key columns, then per folder k (1-based, in the order given)
//! `n_cases_k` and `feasible_k`, then `feasible`.

use crate::folder::{CASES_FILE, SUMMARY_FILE, Table};
use model::error::Error;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One design of a join.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesign {
    /// The values of the key columns, as written in `cases.csv`.
    pub key: Vec<String>,
    /// Cases of the design, per folder.
    pub n_cases: Vec<usize>,
    /// Whether every case of the design is feasible, per folder.
    pub feasible_in: Vec<bool>,
}

impl JointDesign {
    /// Feasible in every folder.
    pub fn feasible(&self) -> bool {
        self.feasible_in.iter().all(|&f| f)
    }
}

/// The designs of several finished sweeps joined on their key columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The key columns.
    pub keys: Vec<String>,
    /// The folders, in the order given.
    pub folders: Vec<PathBuf>,
    /// The designs, in the first folder's order of first appearance.
    pub designs: Vec<JointDesign>,
}

/// Feasible designs of one group of [`Joint::counts`].
#[derive(Debug, Clone, PartialEq)]
pub struct GroupCount {
    /// The values of the group's key columns (`keys[from..]`).
    pub key: Vec<String>,
    /// Designs in the group.
    pub designs: usize,
    /// Of them, feasible in folder k.
    pub feasible_in: Vec<usize>,
    /// Of them, feasible in every folder.
    pub feasible: usize,
}

/// Per design (in order of first appearance): its case count and whether all are feasible.
type Designs = (Vec<Vec<String>>, HashMap<Vec<String>, (usize, bool)>);

fn read_folder(dir: &Path, keys: &[String]) -> Result<Designs, Error> {
    if !dir.join(SUMMARY_FILE).is_file() {
        return Err(Error::Input(format!(
            "{}: not a finished sweep folder (no {SUMMARY_FILE})",
            dir.display()
        )));
    }
    let path = dir.join(CASES_FILE);
    let t = Table::read(&path)?;
    for c in keys.iter().map(String::as_str).chain(["feasible"]) {
        if t.header().find(c).is_none() {
            let why = if c == "feasible" {
                " (the sweep has no [[constraint]] table)"
            } else {
                ""
            };
            return Err(Error::Input(format!(
                "{}: no column {c}{why}; the columns are {}",
                path.display(),
                t.header().names().join(", ")
            )));
        }
    }
    let (mut order, mut map) = (Vec::new(), HashMap::new());
    for r in 0..t.len() {
        let key: Vec<String> = keys.iter().map(|k| t.get(r, k).to_string()).collect();
        let ok = match t.get(r, "feasible") {
            "true" => true,
            "false" => false,
            v => {
                return Err(Error::Input(format!(
                    "{}: row {}: feasible = {v:?}, expected true or false",
                    path.display(),
                    r + 1
                )));
            }
        };
        let e = map.entry(key.clone()).or_insert_with(|| {
            order.push(key);
            (0, true)
        });
        e.0 += 1;
        e.1 &= ok;
    }
    Ok((order, map))
}

fn describe(keys: &[String], key: &[String]) -> String {
    keys.iter()
        .zip(key)
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Joins the finished sweep folders `folders` on the columns `keys` (module doc).
pub fn join(folders: &[PathBuf], keys: &[String]) -> Result<Joint, Error> {
    if folders.is_empty() || keys.is_empty() {
        return Err(Error::Input(
            "join: give at least one folder and one key column".into(),
        ));
    }
    if let Some(k) = (1..keys.len()).find(|&k| keys[..k].contains(&keys[k])) {
        return Err(Error::Input(format!(
            "join: key column {} given twice",
            keys[k]
        )));
    }
    let read: Vec<Designs> = folders
        .iter()
        .map(|f| read_folder(f, keys))
        .collect::<Result<_, _>>()?;
    let (order, _) = &read[0];
    for (f, (o, m)) in folders.iter().zip(&read).skip(1) {
        let (a, b) = (&read[0].1, m);
        let missing = order
            .iter()
            .find(|k| !b.contains_key(*k))
            .map(|k| (k, &folders[0], f))
            .or_else(|| {
                o.iter()
                    .find(|k| !a.contains_key(*k))
                    .map(|k| (k, f, &folders[0]))
            });
        if let Some((k, has, lacks)) = missing {
            return Err(Error::Input(format!(
                "join: the design {} is in {} but not in {} (the folders must hold the same designs)",
                describe(keys, k),
                has.display(),
                lacks.display()
            )));
        }
    }
    let designs = order
        .iter()
        .map(|k| {
            let per: Vec<(usize, bool)> = read.iter().map(|(_, m)| m[k]).collect();
            JointDesign {
                key: k.clone(),
                n_cases: per.iter().map(|p| p.0).collect(),
                feasible_in: per.iter().map(|p| p.1).collect(),
            }
        })
        .collect();
    Ok(Joint {
        keys: keys.to_vec(),
        folders: folders.to_vec(),
        designs,
    })
}

impl Joint {
    /// `joint.csv` (module doc): header and one row per design.
    pub fn csv(&self) -> String {
        let mut head = self.keys.clone();
        for k in 1..=self.folders.len() {
            head.push(format!("n_cases_{k}"));
            head.push(format!("feasible_{k}"));
        }
        head.push("feasible".into());
        let mut s = head.join(",") + "\n";
        for d in &self.designs {
            let mut row = d.key.clone();
            for (n, f) in d.n_cases.iter().zip(&d.feasible_in) {
                row.push(n.to_string());
                row.push(f.to_string());
            }
            row.push(d.feasible().to_string());
            s += &(row.join(",") + "\n");
        }
        s
    }

    /// Writes [`Self::csv`] to `path` (atomically: the whole file or none).
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        model::output::write_atomic(path, self.csv().as_bytes())
    }

    /// The designs grouped by the values of the key columns from `from` on (e.g. `from = 2`
    /// after two map axes: one group per controller variant), in order of first appearance,
    /// each with its feasible counts per folder and overall.
    pub fn counts(&self, from: usize) -> Vec<GroupCount> {
        let mut out: Vec<GroupCount> = Vec::new();
        for d in &self.designs {
            let key = d.key[from.min(d.key.len())..].to_vec();
            let g = match out.iter().position(|g| g.key == key) {
                Some(i) => &mut out[i],
                None => {
                    out.push(GroupCount {
                        key,
                        designs: 0,
                        feasible_in: vec![0; self.folders.len()],
                        feasible: 0,
                    });
                    out.last_mut().expect("pushed")
                }
            };
            g.designs += 1;
            for (n, &f) in g.feasible_in.iter_mut().zip(&d.feasible_in) {
                *n += f as usize;
            }
            g.feasible += d.feasible() as usize;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(dir: &Path, name: &str, csv: &str, finished: bool) -> PathBuf {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(CASES_FILE), csv).unwrap();
        if finished {
            std::fs::write(d.join(SUMMARY_FILE), "{}").unwrap();
        }
        d
    }

    /// Two scenarios on the same 2 x 2 designs (key p, variant i): a design is feasible only
    /// when its one step case and all of its unbalance cases are; counted per variant.
    #[test]
    fn a_design_is_feasible_when_every_case_of_every_folder_is() {
        let dir = tempfile::tempdir().unwrap();
        let step = folder(
            dir.path(),
            "step",
            "case_id,p,i,outcome,feasible\n0,1.0,0.0,stable,true\n1,1.0,5.0,stable,true\n2,2.0,0.0,stable,false\n3,2.0,5.0,stable,true\n",
            true,
        );
        let unb = folder(
            dir.path(),
            "unb",
            "case_id,p,i,rpm,feasible\n0,1.0,0.0,6000.0,true\n1,1.0,0.0,9000.0,false\n2,1.0,5.0,6000.0,true\n3,1.0,5.0,9000.0,true\n4,2.0,0.0,6000.0,true\n5,2.0,0.0,9000.0,true\n6,2.0,5.0,6000.0,true\n7,2.0,5.0,9000.0,true\n",
            true,
        );
        let keys = vec!["p".to_string(), "i".to_string()];
        let j = join(&[step, unb], &keys).unwrap();
        print!("{}", j.csv());
        let got: Vec<bool> = j.designs.iter().map(JointDesign::feasible).collect();
        // (1, 0): unbalance at 9000 fails; (2, 0): the step fails; the I = 5 designs pass both
        assert_eq!(got, [false, true, false, true]);
        assert_eq!(j.designs[0].n_cases, [1, 2]);
        assert_eq!(
            j.csv().lines().next().unwrap(),
            "p,i,n_cases_1,feasible_1,n_cases_2,feasible_2,feasible"
        );
        let c = j.counts(1);
        println!("{c:?}");
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].key.clone(), c[0].designs), (vec!["0.0".into()], 2));
        assert_eq!((c[0].feasible_in.clone(), c[0].feasible), (vec![1, 1], 0));
        assert_eq!((c[1].feasible_in.clone(), c[1].feasible), (vec![2, 2], 2));
    }

    /// Unfinished folders, a sweep without constraints, an unknown key and folders with
    /// different designs are refused, naming the folder and what is missing.
    #[test]
    fn bad_folders_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let ok = folder(dir.path(), "ok", "case_id,p,feasible\n0,1.0,true\n", true);
        let keys = vec!["p".to_string()];
        let cases = [
            (
                folder(dir.path(), "run", "case_id,p,feasible\n0,1.0,true\n", false),
                "not a finished sweep folder",
            ),
            (
                folder(dir.path(), "nocon", "case_id,p\n0,1.0\n", true),
                "no column feasible (the sweep has no [[constraint]] table)",
            ),
            (
                folder(
                    dir.path(),
                    "other",
                    "case_id,p,feasible\n0,2.0,true\n",
                    true,
                ),
                "the design p = 1.0 is in",
            ),
            (
                folder(dir.path(), "bad", "case_id,p,feasible\n0,1.0,yes\n", true),
                "feasible = \"yes\"",
            ),
        ];
        for (f, want) in cases {
            let e = join(&[ok.clone(), f], &keys).unwrap_err().to_string();
            println!("{e}");
            assert!(e.contains(want), "{e}");
        }
        let e = join(std::slice::from_ref(&ok), &["q".to_string()])
            .unwrap_err()
            .to_string();
        println!("{e}");
        assert!(
            e.contains("no column q; the columns are case_id, p, feasible"),
            "{e}"
        );
        let e = join(&[ok], &[keys[0].clone(), keys[0].clone()]).unwrap_err();
        assert!(e.to_string().contains("given twice"), "{e}");
    }
}

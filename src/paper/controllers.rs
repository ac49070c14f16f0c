//! `rotorsweep paper`, beyond the paper (issue 24, MODEL.md §3c, docs/CONTROLLERS.md): which
//! controller passes the whole specification with the realistic chain: the 300 N step
//! settled within 0.1 s, ISO 14839-3 zone A/B over the speed range, and the unbalance at
//! 6,000-18,000 rpm without touchdown (orbit <= 0.3 of the clearance). Its four sweeps take
//! minutes of CPU (2,100 and 1,755 cases), far more than the paper run's seconds, so the row
//! is not rerun: it counts the feasible designs of the shipped joins
//! `docs/data/controller_design_joint.csv` and `docs/data/controller_design_fine_joint.csv`
//! (written by `rotorsweep join` from `sweeps/controller_design_*.toml`; the commands are in
//! docs/CONTROLLERS.md). A design's variant is its integral gain and notch gain.

use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Verdict};
use model::error::Error;

/// The shipped joins: (path in the repository, text).
pub const JOINS: [(&str, &str); 2] = [
    (
        "docs/data/controller_design_joint.csv",
        include_str!("../../docs/data/controller_design_joint.csv"),
    ),
    (
        "docs/data/controller_design_fine_joint.csv",
        include_str!("../../docs/data/controller_design_fine_joint.csv"),
    ),
];

/// Feasible designs per controller variant of a `joint.csv` text: `(I, eps, feasible,
/// designs)` in order of first appearance (I = 0 where the file has no integral column).
pub fn variant_counts(path: &str, text: &str) -> Result<Vec<(f64, f64, usize, usize)>, Error> {
    let bad = |m: String| Error::Input(format!("{path}: {m}"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n);
    let (Some(c_n), Some(c_f)) = (col("notch_gain_per_s"), col("feasible")) else {
        return Err(bad(
            "no notch_gain_per_s or feasible column (not a join of the controller sweeps)".into(),
        ));
    };
    let c_i = col("i_gain_a_per_m_s");
    let mut out: Vec<(f64, f64, usize, usize)> = Vec::new();
    for (k, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let num = |c: usize| f.get(c).and_then(|s| s.parse::<f64>().ok());
        let (Some(eps), Some(i), Some(ok)) = (
            num(c_n),
            c_i.map_or(Some(0.0), num),
            f.get(c_f).map(|s| *s == "true"),
        ) else {
            return Err(bad(format!("row {} is not a design row", k + 1)));
        };
        match out.iter_mut().find(|v| v.0 == i && v.1 == eps) {
            Some(v) => {
                v.2 += ok as usize;
                v.3 += 1;
            }
            None => out.push((i, eps, ok as usize, 1)),
        }
    }
    Ok(out)
}

/// The REPORT.md row of the controller design question (module doc).
pub fn controller_rows() -> Result<Vec<Verdict>, Error> {
    let mut parts = Vec::new();
    let mut n = Numbers::default();
    for (path, text) in JOINS {
        let v = variant_counts(path, text)?;
        let designs = n.count(
            &format!("{path}: designs"),
            v.iter().map(|x| x.3).sum::<usize>(),
        );
        let each = v
            .iter()
            .map(|(i, eps, ok, of)| {
                let notch = |n: &mut Numbers| n.num(&format!("{path}: notch gain"), *eps, "1/s", 0);
                let name = match (*i > 0.0, *eps > 0.0) {
                    (false, false) => "PD".to_string(),
                    (true, false) => format!("PD+I {i:e}"),
                    (false, true) => format!("PD+notch {}", notch(&mut n)),
                    (true, true) => format!("PD+I {i:e}+notch {}", notch(&mut n)),
                };
                let ok = n.count(&format!("{path}: {name}: feasible designs"), *ok);
                format!("{name} {ok}/{of}")
            })
            .collect::<Vec<_>>()
            .join(", ");
        parts.push(format!("{path} ({designs} designs): {each}"));
    }
    Ok(vec![Verdict {
        source: "Beyond the paper: a controller for the whole specification with the realistic chain (300 N step settled <= 0.1 s, ISO zone A/B at 5,970-18,000 rpm, unbalance at 6,000-18,000 rpm with orbit <= 237 um; MODEL.md §3c, docs/CONTROLLERS.md)".into(),
        paper: "PD gains only (Table 5)".into(),
        measured: format!(
            "feasible designs per controller (shipped joins, not rerun here; counts in {NUMBERS_CSV}): {}",
            parts.join("; ")
        ),
        level: Level::New,
        picture: String::new(),
        numbers: n.done(),
    }])
}

#[cfg(test)]
mod tests {
    /// The shipped joins parse: the coarse grid's 12 variants of 35 designs, the fine grid's
    /// 3 variants of 117; a text that is not a join is refused by name.
    #[test]
    fn shipped_joins_parse_per_variant() {
        let shapes = [(12, 35), (3, 117)];
        for ((path, text), (nv, nd)) in super::JOINS.into_iter().zip(shapes) {
            let v = super::variant_counts(path, text).unwrap();
            println!("{path}: {v:?}");
            assert_eq!(v.len(), nv);
            assert!(v.iter().all(|x| x.3 == nd && x.2 <= x.3));
        }
        let e = super::variant_counts("x.csv", "a,b\n1,2\n").unwrap_err();
        assert!(e.to_string().contains("x.csv: no notch_gain_per_s"), "{e}");
    }
}

//! REPORT.md rows of the paper's Sec. 5.1, Fig. 13: the steady state after the step, from the
//! step sweep's rows (`paper_step/cases.csv`), each judged force by force on the scale of
//! [`crate::paper::table::Level`], and `fig13_steady_state.csv` with every number they cite.
//!
//! Per force F the rows compare, for the most loaded magnet: the residual share
//! `r = F_res / F_tot` (JA; "mostly residual": `r > 0.5`); the total force JA against linear,
//! `(F_tot,JA - F_tot,lin) / F_tot,lin` (higher above [`EQUAL_FORCE_REL`], equal within it);
//! the steady coil current JA against linear (lower by more than [`EQUAL_CURRENT_A`], equal
//! within it); and the control current `i_c = i - i0` (JA), flat while within
//! [`EQUAL_CURRENT_A`] of its value at the smallest force.

use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Table, Verdict};
use model::error::Error;
use model::output::write_atomic;
use std::path::Path;

/// Two total forces are "equal" within this relative difference.
pub const EQUAL_FORCE_REL: f64 = 0.02;
/// Two currents are "equal" (and a control current "flat") within this difference (A).
pub const EQUAL_CURRENT_A: f64 = 0.1;
/// The paper's knee, "lower than 150 N" (N), and how far from it a knee still agrees (half
/// the sweep's 50 N step).
const PAPER_KNEE_N: f64 = 150.0;
const KNEE_TOL_N: f64 = 25.0;

/// The CSV the rows cite (in the output folder).
pub const CSV: &str = "fig13_steady_state.csv";
const PICTURE: &str = "fig13_steady_state.png";

/// One force of the step sweep, JA and linear.
#[derive(Debug, Clone, Copy)]
pub struct Point {
    /// Step force (N).
    pub force_n: f64,
    /// Bias current (A).
    pub i0_a: f64,
    /// Most loaded magnet's total force, JA and linear (N).
    pub total_ja_n: f64,
    /// The same, linear material (N).
    pub total_lin_n: f64,
    /// Its residual part (JA, N).
    pub residual_ja_n: f64,
    /// Steady coil current, JA (A).
    pub current_ja_a: f64,
    /// Steady coil current, linear (A).
    pub current_lin_a: f64,
}

impl Point {
    fn residual_share(&self) -> f64 {
        self.residual_ja_n / self.total_ja_n
    }
    fn total_rel(&self) -> f64 {
        (self.total_ja_n - self.total_lin_n) / self.total_lin_n
    }
    fn control_ja_a(&self) -> f64 {
        self.current_ja_a - self.i0_a
    }
}

/// The JA and linear rows of `steps` paired by force, in increasing force.
pub fn points(steps: &Table) -> Vec<Point> {
    let rows = |mat: &str| -> Vec<usize> {
        (0..steps.len())
            .filter(|&r| steps.get(r, "material") == mat)
            .collect()
    };
    let lin = rows("linear");
    let mut v: Vec<Point> = rows("ja")
        .into_iter()
        .filter_map(|a| {
            let f = steps.num(a, "force_n");
            let b = *lin.iter().find(|&&b| steps.num(b, "force_n") == f)?;
            Some(Point {
                force_n: f,
                i0_a: steps.num(a, "i0_a"),
                total_ja_n: steps.num(a, "fig13_total_force_n"),
                total_lin_n: steps.num(b, "fig13_total_force_n"),
                residual_ja_n: steps.num(a, "fig13_residual_force_n"),
                current_ja_a: steps.num(a, "fig13_current_a"),
                current_lin_a: steps.num(b, "fig13_current_a"),
            })
        })
        .collect();
    v.sort_by(|x, y| x.force_n.total_cmp(&y.force_n));
    v
}

/// Forces as "50, 100 N" (or "none").
fn forces(p: &[&Point]) -> String {
    if p.is_empty() {
        return "none".into();
    }
    let f: Vec<String> = p.iter().map(|x| format!("{:.0}", x.force_n)).collect();
    format!("{} N", f.join(", "))
}

/// The Fig. 13 rows of the step sweep `steps`; writes [`CSV`] into `out`.
pub fn fig13_rows(out: &Path, steps: &Table) -> Result<Vec<Verdict>, Error> {
    let p = points(steps);
    write_atomic(out.join(CSV), csv(&p).as_bytes())?;
    Ok(vec![
        residual_row(&p),
        total_row(&p),
        current_row(&p),
        flat_row(&p),
    ])
}

/// Every number the rows cite, at full precision.
fn csv(p: &[Point]) -> String {
    let mut s = String::from(
        "force_n,i0_a,total_force_ja_n,total_force_linear_n,residual_force_ja_n,residual_share_ja,total_force_rel_diff,current_ja_a,current_linear_a,current_diff_a,control_current_ja_a\n",
    );
    for x in p {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            x.force_n,
            x.i0_a,
            x.total_ja_n,
            x.total_lin_n,
            x.residual_ja_n,
            x.residual_share(),
            x.total_rel(),
            x.current_ja_a,
            x.current_lin_a,
            x.current_ja_a - x.current_lin_a,
            x.control_ja_a()
        ));
    }
    s
}

/// "The residual magnetization contributes mainly to the total force."
pub fn residual_row(p: &[Point]) -> Verdict {
    let not: Vec<&Point> = p.iter().filter(|x| x.residual_share() <= 0.5).collect();
    let level = Level::of_count(p.len() - not.len(), p.len());
    let list = p
        .iter()
        .map(|x| format!("{:.2} at {:.0} N", x.residual_share(), x.force_n))
        .collect::<Vec<_>>()
        .join(", ");
    let why = match level {
        Level::Partly => format!(
            "; partly: above one half at {} of {} forces, not at {}",
            p.len() - not.len(),
            p.len(),
            forces(&not)
        ),
        _ => String::new(),
    };
    Verdict {
        source: "Sec. 5.1, Fig. 13a: the most loaded magnet's steady force is mostly residual (JA)"
            .into(),
        paper: "residual force contributes mainly to the total (share > 0.5)".into(),
        measured: format!("residual / total = {list}{why} ({CSV})"),
        level,
        picture: PICTURE.into(),
        numbers: Vec::new(),
    }
}

/// "This force [JA] is higher than that required by the load ...; in the linearized rotor
/// material case ... the value of force is lower."
pub fn total_row(p: &[Point]) -> Verdict {
    let pick = |f: &dyn Fn(f64) -> bool| -> Vec<&Point> {
        p.iter().filter(|x| f(x.total_rel())).collect()
    };
    let higher = pick(&|r| r > EQUAL_FORCE_REL);
    let equal = pick(&|r| r.abs() <= EQUAL_FORCE_REL);
    let lower = pick(&|r| r < -EQUAL_FORCE_REL);
    let list = p
        .iter()
        .map(|x| {
            format!(
                "{:.0} N: {:.1} vs {:.1} N ({:+.1}%)",
                x.force_n,
                x.total_ja_n,
                x.total_lin_n,
                100.0 * x.total_rel()
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let level = Level::of_count(higher.len(), p.len());
    Verdict {
        source: "Sec. 5.1, Fig. 13a: the JA total force is higher than the linear material's"
            .into(),
        paper: format!(
            "JA total force higher; linear lower (equal within ±{:.0}%)",
            100.0 * EQUAL_FORCE_REL
        ),
        measured: format!(
            "total force JA vs linear: {list}; higher at {}, equal at {}, lower at {} ({CSV})",
            forces(&higher),
            forces(&equal),
            forces(&lower)
        ),
        level,
        picture: PICTURE.into(),
        numbers: Vec::new(),
    }
}

/// "The current ... in the hysteretic rotor material case is significantly lower than the
/// current needed in the linear rotor material case."
pub fn current_row(p: &[Point]) -> Verdict {
    let d = |x: &Point| x.current_lin_a - x.current_ja_a;
    let lower: Vec<&Point> = p.iter().filter(|x| d(x) > EQUAL_CURRENT_A).collect();
    let equal: Vec<&Point> = p.iter().filter(|x| d(x).abs() <= EQUAL_CURRENT_A).collect();
    let mut n = Numbers::default();
    let mut range = |v: &[&Point]| {
        let (lo, hi) = v
            .iter()
            .map(|x| d(x))
            .fold((f64::INFINITY, 0.0f64), |a, b| (a.0.min(b), a.1.max(b)));
        format!(
            "{}-{} A",
            n.num("least of the lower currents' differences", lo, "A", 1),
            n.num("largest of the lower currents' differences", hi, "A", 1)
        )
    };
    let level = Level::of_count(lower.len(), p.len());
    let why = if lower.is_empty() {
        String::new()
    } else {
        format!(
            "; lower by {} at {}, equal within {EQUAL_CURRENT_A} A at {}",
            range(&lower),
            forces(&lower),
            forces(&equal)
        )
    };
    Verdict {
        source:
            "Sec. 5.1, Fig. 13b: steady current lower with hysteresis than with linear material"
                .into(),
        paper: format!("JA current significantly lower (by more than {EQUAL_CURRENT_A} A)"),
        measured: format!(
            "{}{why} ({CSV}; {NUMBERS_CSV})",
            p.iter()
                .map(|x| format!(
                    "{:.0} N: {:.2} vs {:.2} A",
                    x.force_n, x.current_ja_a, x.current_lin_a
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        level,
        picture: PICTURE.into(),
        numbers: n.done(),
    }
}

/// "When the step amplitude is lower than 150 N ... the resulting control current is then
/// small. As the current overshoot starts saturating, [it rises]."
pub fn flat_row(p: &[Point]) -> Verdict {
    let base = p.first().map_or(f64::NAN, Point::control_ja_a);
    let flat = |x: &Point| (x.control_ja_a() - base).abs() <= EQUAL_CURRENT_A;
    let n_flat = p.iter().take_while(|x| flat(x)).count();
    let knee = p.get(n_flat.max(1) - 1);
    // rising: the largest force's current is above the last flat one's by more than the band
    let rises = match (knee, p.last()) {
        (Some(k), Some(l)) => l.current_ja_a - k.current_ja_a > EQUAL_CURRENT_A,
        _ => false,
    };
    let (level, why) = match knee {
        Some(k) if n_flat >= 2 && rises && (k.force_n - PAPER_KNEE_N).abs() <= KNEE_TOL_N => {
            (Level::Agrees, String::new())
        }
        Some(k) if n_flat >= 2 && rises => (
            Level::Partly,
            format!(
                "; partly: flat then rising holds, but it stays flat to {:.0} N, not ~{PAPER_KNEE_N:.0} N",
                k.force_n
            ),
        ),
        _ => (Level::Differs, "; differs: not flat, then rising".into()),
    };
    let list = p
        .iter()
        .map(|x| format!("{:.2} A at {:.0} N", x.control_ja_a(), x.force_n))
        .collect::<Vec<_>>()
        .join(", ");
    Verdict {
        source: "Sec. 5.1, Fig. 13b: up to ~150 N the control current barely grows; then it rises"
            .into(),
        paper: format!(
            "flat (within {EQUAL_CURRENT_A} A) below ~{PAPER_KNEE_N:.0} N (±{KNEE_TOL_N:.0} N), then rising once the overshoot saturates"
        ),
        measured: format!(
            "control current i - i0 (JA) = {list}: flat up to {} N{why} ({CSV})",
            knee.map_or("-".into(), |k| format!("{:.0}", k.force_n))
        ),
        level,
        picture: PICTURE.into(),
        numbers: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step sweep's Fig. 13 columns of the paper run at e6cf7f9 (paper_step/cases.csv),
    /// as (force, total JA, residual JA, current JA, total linear, current linear).
    const RUN: [(f64, f64, f64, f64, f64, f64); 6] = [
        (50.0, 30.0578, 12.8396, 3.19519, 38.7868, 3.19376),
        (100.0, 55.9320, 30.4053, 3.18862, 55.2734, 3.91435),
        (150.0, 81.6280, 48.7950, 3.20211, 75.4223, 4.70250),
        (200.0, 107.2897, 67.4179, 3.22790, 100.0, 5.58180),
        (250.0, 129.3208, 79.2821, 3.65660, 125.0, 6.41831),
        (300.0, 151.3536, 86.0827, 4.49226, 150.0, 7.21666),
    ];

    fn table(rows: &[(f64, f64, f64, f64, f64, f64)]) -> (tempfile::TempDir, Table) {
        let dir = tempfile::tempdir().unwrap();
        let mut s = String::from(
            "case_id,material,force_n,i0_a,fig13_total_force_n,fig13_residual_force_n,fig13_current_a\n",
        );
        for (k, r) in rows.iter().enumerate() {
            s.push_str(&format!(
                "{},ja,{},2.5,{},{},{}\n",
                2 * k,
                r.0,
                r.1,
                r.2,
                r.3
            ));
            s.push_str(&format!(
                "{},linear,{},2.5,{},0,{}\n",
                2 * k + 1,
                r.0,
                r.4,
                r.5
            ));
        }
        let path = dir.path().join("cases.csv");
        std::fs::write(&path, s).unwrap();
        let t = Table::read(&path).unwrap();
        (dir, t)
    }

    /// On the run's numbers every Fig. 13 row is "partly", naming its exceptions as the
    /// run gives them; the CSV holds the cited numbers.
    #[test]
    fn fig13_rows_on_the_run_are_partly_with_their_exceptions() {
        let (dir, t) = table(&RUN);
        let v = fig13_rows(dir.path(), &t).unwrap();
        for r in &v {
            println!("{:?}: {}", r.level, r.measured);
        }
        assert!(v.iter().all(|r| r.level == Level::Partly));
        assert!(
            v[0].measured
                .contains("above one half at 5 of 6 forces, not at 50 N")
        );
        assert!(
            v[0].measured
                .starts_with("residual / total = 0.43 at 50 N, 0.54 at 100 N")
        );
        assert!(
            v[1].measured
                .contains("higher at 150, 200, 250 N, equal at 100, 300 N, lower at 50 N"),
            "{}",
            v[1].measured
        );
        assert!(v[1].measured.contains("50 N: 30.1 vs 38.8 N (-22.5%)"));
        assert!(
            v[2].measured.contains(
                "lower by 0.7-2.8 A at 100, 150, 200, 250, 300 N, equal within 0.1 A at 50 N"
            ),
            "{}",
            v[2].measured
        );
        assert!(
            v[3].measured.contains("flat up to 200 N; partly"),
            "{}",
            v[3].measured
        );
        let csv = std::fs::read_to_string(dir.path().join(CSV)).unwrap();
        println!("{csv}");
        assert_eq!(csv.lines().count(), 7);
        assert!(
            csv.lines()
                .nth(1)
                .unwrap()
                .starts_with("50,2.5,30.0578,38.7868,12.8396,")
        );
    }

    /// Each row reaches "agrees" and "differs" on data made for it.
    #[test]
    fn fig13_rows_reach_agrees_and_differs() {
        // agrees: residual share > 0.5 and total higher everywhere, current lower everywhere,
        // flat to 150 N then rising
        let good: Vec<_> = RUN
            .iter()
            .map(|&(f, _, _, _, tl, _)| {
                let c = if f <= 150.0 {
                    3.2
                } else {
                    3.2 + (f - 150.0) / 100.0
                };
                (f, 1.1 * tl, 0.7 * tl, c, tl, c + 0.5)
            })
            .collect();
        let (dir, t) = table(&good);
        let v = fig13_rows(dir.path(), &t).unwrap();
        for r in &v {
            println!("{:?}: {}", r.level, r.measured);
        }
        assert!(v.iter().all(|r| r.level == Level::Agrees));
        // differs: residual share < 0.5, total lower, current higher, current rising at once
        let bad: Vec<_> = RUN
            .iter()
            .map(|&(f, _, _, _, tl, cl)| (f, 0.9 * tl, 0.3 * tl, 3.0 + f / 50.0, tl, cl))
            .collect();
        let (dir, t) = table(&bad);
        let v = fig13_rows(dir.path(), &t).unwrap();
        for r in &v {
            println!("{:?}: {}", r.level, r.measured);
        }
        assert!(v.iter().all(|r| r.level == Level::Differs));
    }
}

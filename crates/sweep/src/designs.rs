//! The per-design reduction of a tolerance study (issue 12); the `[[constraint]]` tables it
//! counts feasibility by are in [`crate::constraint`].
//!
//! `designs.csv` (sweeps with `[uncertain]`, written when the whole sweep has run, by the run
//! or by `merge`) has one row per design point `d` (cases `d S .. d S + S - 1`):
//! `design_id`, the design's axis values, `n_samples`, `n_stable`, `n_unsettled`,
//! `n_diverged`, `n_touchdown`, `n_feasible`, then for p in stable, touchdown, feasible:
//! `p_<p>`, `p_<p>_lo`, `p_<p>_hi` (the fraction and its Wilson 95% interval), then for each
//! of [`QUANTILE_METRICS`] `<m>_p05`, `<m>_p50`, `<m>_p95`, `<m>_max` over the design's samples
//! whose value is a number (linear interpolation between order statistics, "type 7").
//!
//! Wilson score interval (Wilson 1927) of k successes in n, z = 1.959964 (95%):
//! centre (p + z^2 / 2n) / (1 + z^2 / n), half width z sqrt(p (1 - p) / n + z^2 / 4n^2) /
//! (1 + z^2 / n), p = k / n.

pub use crate::constraint::{Constraint, RawConstraint, feasible, metric_names, parse_constraint};
use crate::folder::{CasesReader, Header};
use crate::plan::Plan;
use model::case::params;
use model::error::Error;
use model::metrics::Outcome;
use model::util::fmt_f64;

/// z of a two-sided 95% interval.
pub(crate) const Z95: f64 = 1.959_963_984_540_054;

/// The metrics whose quantiles `designs.csv` holds.
pub(crate) const QUANTILE_METRICS: [&str; 6] = [
    "peak_x_a_m",
    "max_current_a",
    "final_orbit_a_m",
    "final_orbit_b_m",
    "settling_time_s",
    "sensitivity_peak_db",
];

/// Wilson 95% score interval of `k` successes in `n` trials: (lo, hi); NaN when n = 0.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (n, p) = (n as f64, k as f64 / n as f64);
    let z2 = Z95 * Z95;
    let d = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / d;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / d;
    // k = 0 and k = n have the exact ends 0 and 1 (the formula gives them up to rounding)
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if p == 1.0 {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

/// Quantile `q` of sorted `xs` by linear interpolation between order statistics ("type 7");
/// NaN when empty.
pub(crate) fn quantile(xs: &[f64], q: f64) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let h = (xs.len() - 1) as f64 * q;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < xs.len() {
        xs[i] + f * (xs[i + 1] - xs[i])
    } else {
        xs[i]
    }
}

/// The `designs.csv` header of `plan`.
pub fn header(plan: &Plan) -> Vec<String> {
    let mut h = vec!["design_id".to_string()];
    h.extend(plan.axes.iter().map(|a| a.param.to_string()));
    for n in [
        "n_samples",
        "n_stable",
        "n_unsettled",
        "n_diverged",
        "n_touchdown",
        "n_feasible",
    ] {
        h.push(n.into());
    }
    for p in ["stable", "touchdown", "feasible"] {
        h.push(format!("p_{p}"));
        h.push(format!("p_{p}_lo"));
        h.push(format!("p_{p}_hi"));
    }
    for m in QUANTILE_METRICS {
        for q in ["p05", "p50", "p95", "max"] {
            h.push(format!("{m}_{q}"));
        }
    }
    h
}

/// One design's samples being reduced.
#[derive(Debug, Default)]
struct Acc {
    n: u64,
    counts: [u64; 4],
    feasible: u64,
    values: [Vec<f64>; QUANTILE_METRICS.len()],
}

impl Acc {
    fn row(&mut self, plan: &Plan, d: u64) -> String {
        let mut f: Vec<String> = vec![d.to_string()];
        let first = d * plan.samples_per_design();
        for a in 0..plan.axes.len() {
            let v = plan.axis_value(first, a);
            let text = match params::spec(plan.axes[a].param) {
                Some(s) => s.text(v),
                None => v.text(),
            };
            f.push(text);
        }
        f.push(self.n.to_string());
        f.extend(self.counts.iter().map(|c| c.to_string()));
        f.push(self.feasible.to_string());
        for k in [self.counts[0], self.counts[3], self.feasible] {
            let (lo, hi) = wilson(k, self.n);
            f.push(fmt_f64(k as f64 / self.n as f64));
            f.push(fmt_f64(lo));
            f.push(fmt_f64(hi));
        }
        for v in self.values.iter_mut() {
            v.sort_by(f64::total_cmp);
            for q in [0.05, 0.5, 0.95, 1.0] {
                f.push(fmt_f64(quantile(v, q)));
            }
        }
        f.join(",")
    }
}

fn outcome_slot(o: Outcome) -> usize {
    match o {
        // ended through backup contact (MODEL.md §11): counted with stable, as the map ranks it
        Outcome::Stable | Outcome::Contact => 0,
        Outcome::Unsettled => 1,
        Outcome::Diverged => 2,
        Outcome::Touchdown => 3,
    }
}

/// Reads the whole sweep's `cases.csv` (`rd`, freshly opened) and returns `designs.csv`'s text.
/// Rows come in case order, so one design is held at a time.
pub(crate) fn designs_csv(plan: &Plan, rd: &mut CasesReader) -> Result<String, Error> {
    let h: Header = rd.header()?.clone();
    let outcome_col = h.col("outcome")?;
    let feasible_col = h.find("feasible");
    let metric_cols: Vec<Option<usize>> = QUANTILE_METRICS.iter().map(|m| h.find(m)).collect();
    let per = plan.samples_per_design();
    let mut text = header(plan).join(",");
    text.push('\n');
    let mut acc = Acc::default();
    let mut current = 0u64;
    rd.for_each_case(0, |h, id, row| {
        let d = id / per;
        if d != current {
            text.push_str(&acc.row(plan, current));
            text.push('\n');
            acc = Acc::default();
            current = d;
        }
        let o = row.outcome(h, outcome_col)?;
        acc.n += 1;
        acc.counts[outcome_slot(o)] += 1;
        let ok = match feasible_col {
            Some(c) => row.get(c) == "true",
            None => o != Outcome::Touchdown,
        };
        acc.feasible += ok as u64;
        for (k, c) in metric_cols.iter().enumerate() {
            let x = c.map_or(f64::NAN, |c| row.num(c));
            if !x.is_nan() {
                acc.values[k].push(x);
            }
        }
        Ok(())
    })?;
    if acc.n > 0 {
        text.push_str(&acc.row(plan, current));
        text.push('\n');
    }
    Ok(text)
}

/// The `designs.csv` fields after `design_id` and the axes of one design whose sample rows
/// are `rows` (whole `cases.csv` rows, columns found by `col`; `feasible(row)` says whether a
/// case is feasible): what [`designs_csv`] writes for such a design (an `[optimize]`
/// candidate's objective, [`crate::optimize`]).
pub(crate) fn design_fields(
    plan: &Plan,
    rows: &[&[String]],
    col: &dyn Fn(&str) -> Option<usize>,
    feasible: &dyn Fn(&[String]) -> bool,
) -> Vec<String> {
    let mut acc = Acc::default();
    let outcome_col = col("outcome").expect("an outcome column");
    let metric_cols: Vec<Option<usize>> = QUANTILE_METRICS.iter().map(|m| col(m)).collect();
    for row in rows {
        let o = Outcome::parse(&row[outcome_col]).unwrap_or(Outcome::Diverged);
        acc.n += 1;
        acc.counts[outcome_slot(o)] += 1;
        acc.feasible += feasible(row) as u64;
        for (k, c) in metric_cols.iter().enumerate() {
            let x = c.map_or(f64::NAN, |c| row[c].parse().unwrap_or(f64::NAN));
            if !x.is_nan() {
                acc.values[k].push(x);
            }
        }
    }
    acc.row(plan, 0)
        .split(',')
        .skip(1 + plan.axes.len())
        .map(String::from)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wilson intervals against Newcombe (1998), Stat. Med. 17, Table I (method 3): 81/263 ->
    /// 0.2553 to 0.3662; 15/148 -> 0.0624 to 0.1605; 0/20 -> 0 to 0.1611; 1/29 -> 0.0061 to
    /// 0.1718.
    #[test]
    fn wilson_matches_newcombe_1998() {
        for (k, n, lo, hi) in [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ] {
            let (a, b) = wilson(k, n);
            println!("{k}/{n}: [{a:.4}, {b:.4}] (Newcombe [{lo}, {hi}])");
            assert!((a - lo).abs() < 5e-5 && (b - hi).abs() < 5e-5);
        }
    }

    /// All n successes: p = 1 with interval [n / (n + z^2), 1].
    #[test]
    fn wilson_all_successes() {
        let (lo, hi) = wilson(64, 64);
        let want = 64.0 / (64.0 + Z95 * Z95);
        println!("64/64: [{lo}, {hi}] (want [{want}, 1])");
        assert!((lo - want).abs() < 1e-12 && hi == 1.0);
    }

    /// Type-7 quantiles of 1..=5.
    #[test]
    fn quantiles_interpolate() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert!((quantile(&x, 0.05) - 1.2).abs() < 1e-12);
        assert!((quantile(&x, 0.95) - 4.8).abs() < 1e-12);
    }
}

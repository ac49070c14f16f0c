//! Constraints and the per-design reduction of a tolerance study (issue 12).
//!
//! `[[constraint]]` tables name what a feasible case must satisfy:
//!
//! ```toml
//! [[constraint]]
//! metric = "max_current_a"   # any numeric cases.csv metric or linear column
//! max = 8.0                  # and/or min = ...
//! [[constraint]]
//! outcome = ["stable"]       # the allowed outcomes
//! [[constraint]]
//! iso_zone = ["A", "B"]      # the allowed ISO 14839-3 zones (needs linear = true)
//! ```
//!
//! A case is *feasible* when it did not touch down and every constraint holds; a metric that is
//! not a number (NaN: a diverged run, a disabled linear column) satisfies no bound. The
//! metrics of a case that touched down describe its motion up to touchdown, so they may look
//! good: a touchdown case is never feasible, whatever the constraints say. Without
//! constraints, feasible means "did not touch down".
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

use super::cases::{CasesReader, Header};
use super::plan::Plan;
use crate::analysis::linear::LINEAR_NAMES;
use crate::case::params::{self, Value};
use crate::error::Error;
use crate::metrics::{METRIC_NAMES, Outcome};
use crate::util::fmt_f64;

/// z of a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The metrics whose quantiles `designs.csv` holds.
pub const QUANTILE_METRICS: [&str; 6] = [
    "peak_x_a_m",
    "max_current_a",
    "final_orbit_a_m",
    "final_orbit_b_m",
    "settling_time_s",
    "sensitivity_peak_db",
];

/// What one constraint asks.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// `min <= metric <= max` (either end may be open).
    Metric {
        /// A numeric column of `cases.csv`.
        metric: &'static str,
        /// Lower bound.
        min: Option<f64>,
        /// Upper bound.
        max: Option<f64>,
    },
    /// The outcome is one of these.
    Outcome(Vec<Outcome>),
    /// The ISO 14839-3 zone is one of these.
    IsoZone(Vec<String>),
}

impl Constraint {
    /// The constraint in words (`max_current_a <= 8`), for the fingerprint and messages.
    pub fn describe(&self) -> String {
        match self {
            Constraint::Metric { metric, min, max } => match (min, max) {
                (Some(a), Some(b)) => format!("{a} <= {metric} <= {b}"),
                (Some(a), None) => format!("{metric} >= {a}"),
                (None, Some(b)) => format!("{metric} <= {b}"),
                (None, None) => unreachable!("refused by the parser"),
            },
            Constraint::Outcome(o) => format!(
                "outcome in [{}]",
                o.iter().map(|o| o.name()).collect::<Vec<_>>().join(", ")
            ),
            Constraint::IsoZone(z) => format!("iso_zone in [{}]", z.join(", ")),
        }
    }

    /// Whether a case holds it; `get(column)` is the case's field as written.
    pub fn holds<'a>(&self, get: &dyn Fn(&str) -> Option<&'a str>) -> bool {
        match self {
            Constraint::Metric { metric, min, max } => {
                let x = get(metric).map_or(f64::NAN, |s| match s {
                    "true" => 1.0,
                    "false" => 0.0,
                    s => s.parse().unwrap_or(f64::NAN),
                });
                !x.is_nan() && min.is_none_or(|a| x >= a) && max.is_none_or(|b| x <= b)
            }
            Constraint::Outcome(allowed) => get("outcome")
                .and_then(Outcome::parse)
                .is_some_and(|o| allowed.contains(&o)),
            Constraint::IsoZone(z) => get("iso_zone").is_some_and(|s| z.iter().any(|a| a == s)),
        }
    }
}

/// Whether a case is feasible: not a touchdown, and every constraint holds.
pub fn feasible<'a>(constraints: &[Constraint], get: &dyn Fn(&str) -> Option<&'a str>) -> bool {
    let touchdown = get("outcome").and_then(Outcome::parse) == Some(Outcome::Touchdown);
    !touchdown && constraints.iter().all(|c| c.holds(get))
}

/// One `[[constraint]]` table as written.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConstraint {
    /// A numeric column.
    #[serde(default)]
    pub metric: Option<String>,
    /// Lower bound.
    #[serde(default)]
    pub min: Option<f64>,
    /// Upper bound.
    #[serde(default)]
    pub max: Option<f64>,
    /// Allowed outcomes.
    #[serde(default)]
    pub outcome: Option<Vec<String>>,
    /// Allowed ISO 14839-3 zones.
    #[serde(default)]
    pub iso_zone: Option<Vec<String>>,
}

/// The numeric columns a constraint may bound.
pub fn metric_names() -> Vec<&'static str> {
    METRIC_NAMES
        .iter()
        .chain(LINEAR_NAMES.iter())
        .copied()
        .filter(|n| *n != "iso_zone")
        .collect()
}

/// Whether the column `name` of a constraint holds values in this sweep: a linear column
/// needs `linear`, a `worst_*` column `linear_speed_range` (issue 22: NaN in every row made
/// every case infeasible). The error says what to set.
fn column_filled(name: &str, linear: bool, speed_range: bool) -> Result<(), String> {
    let what = "[[constraint]]";
    if !linear && (LINEAR_NAMES.contains(&name) || name == "iso_zone") {
        return Err(format!(
            "{what}: {name} is a linear-analysis column and this sweep sets linear = false"
        ));
    }
    if !speed_range && name.starts_with("worst_") {
        let own = &name["worst_".len()..];
        return Err(format!(
            "{what} metric = \"{name}\": a speed-range column, and this sweep has no linear_speed_range (the column would be NaN in every case, so no case could be feasible); set linear_speed_range = \"auto\" (or \"LO:HI\"){}",
            if LINEAR_NAMES.contains(&own) {
                format!(", or constrain {own} (at the case's own speed)")
            } else {
                String::new()
            }
        ));
    }
    Ok(())
}

/// Checks one `[[constraint]]` table at `line`; `linear` is the sweep's `linear` setting,
/// `speed_range` whether it sets `linear_speed_range`.
pub fn parse_constraint<E>(
    r: &RawConstraint,
    line: usize,
    linear: bool,
    speed_range: bool,
    err: &dyn Fn(usize, String) -> E,
) -> Result<Constraint, E> {
    let what = "[[constraint]]";
    let kinds = [
        r.metric.is_some(),
        r.outcome.is_some(),
        r.iso_zone.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if kinds != 1 {
        return Err(err(
            line,
            format!(
                "{what}: give exactly one of metric (with min and/or max), outcome = [...] or iso_zone = [...] (found {kinds})"
            ),
        ));
    }
    let needs_linear =
        |name: &str| column_filled(name, linear, speed_range).map_err(|m| err(line, m));
    if let Some(m) = &r.metric {
        let names = metric_names();
        let Some(&metric) = names.iter().find(|n| *n == m) else {
            return Err(err(
                line,
                format!(
                    "{what} metric = \"{m}\": unknown metric; allowed are {}",
                    names.join(", ")
                ),
            ));
        };
        needs_linear(metric)?;
        for (k, v) in [("min", r.min), ("max", r.max)] {
            if v.is_some_and(|x| !x.is_finite()) {
                return Err(err(line, format!("{what} {m}: {k} must be finite")));
            }
        }
        return match (r.min, r.max) {
            (None, None) => Err(err(
                line,
                format!("{what} metric = \"{m}\": give max and/or min"),
            )),
            (Some(a), Some(b)) if a > b => Err(err(
                line,
                format!("{what} metric = \"{m}\": empty range (min = {a} > max = {b})"),
            )),
            (min, max) => Ok(Constraint::Metric { metric, min, max }),
        };
    }
    if r.min.is_some() || r.max.is_some() {
        return Err(err(
            line,
            format!("{what}: min and max go with metric = \"...\""),
        ));
    }
    if let Some(o) = &r.outcome {
        if o.is_empty() {
            return Err(err(
                line,
                format!(
                    "{what}: outcome = []: empty, no case could be feasible; name at least one of \"stable\", \"unsettled\", \"diverged\""
                ),
            ));
        }
        let mut list = Vec::new();
        for s in o {
            match Outcome::parse(s) {
                Some(x) if x != Outcome::Touchdown => list.push(x),
                _ => {
                    return Err(err(
                        line,
                        format!(
                            "{what}: outcome \"{s}\": allowed are \"stable\", \"unsettled\", \"diverged\" (a touchdown is never feasible)"
                        ),
                    ));
                }
            }
        }
        return Ok(Constraint::Outcome(list));
    }
    let z = r.iso_zone.as_ref().expect("one of three");
    needs_linear("iso_zone")?;
    if z.is_empty() {
        return Err(err(
            line,
            format!(
                "{what}: iso_zone = []: empty; name at least one of \"A\", \"B\", \"C\", \"D\""
            ),
        ));
    }
    if let Some(bad) = z
        .iter()
        .find(|s| !["A", "B", "C", "D"].contains(&s.as_str()))
    {
        return Err(err(
            line,
            format!("{what}: iso_zone \"{bad}\": allowed are \"A\", \"B\", \"C\", \"D\""),
        ));
    }
    Ok(Constraint::IsoZone(z.clone()))
}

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
pub fn quantile(xs: &[f64], q: f64) -> f64 {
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
                None => match v {
                    Value::Num(x) => fmt_f64(x),
                    Value::Material(m) => m.name().to_string(),
                },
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
        Outcome::Stable => 0,
        Outcome::Unsettled => 1,
        Outcome::Diverged => 2,
        Outcome::Touchdown => 3,
    }
}

/// Reads the whole sweep's `cases.csv` (`rd`, freshly opened) and returns `designs.csv`'s text.
/// Rows come in case order, so one design is held at a time.
pub fn designs_csv(plan: &Plan, rd: &mut CasesReader) -> Result<String, Error> {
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

    /// Feasibility: bounds, outcomes, NaN and touchdown.
    #[test]
    fn feasibility_rules() {
        let cs = [Constraint::Metric {
            metric: "max_current_a",
            min: None,
            max: Some(8.0),
        }];
        let case = |o: &'static str, i: &'static str| {
            move |c: &str| match c {
                "outcome" => Some(o),
                "max_current_a" => Some(i),
                _ => None,
            }
        };
        assert!(feasible(&cs, &case("stable", "7.5")));
        assert!(!feasible(&cs, &case("stable", "8.5")));
        assert!(!feasible(&cs, &case("stable", "NaN")));
        assert!(!feasible(&cs, &case("touchdown", "1.0")), "touchdown");
        assert!(!feasible(&[], &case("touchdown", "1.0")));
        assert!(feasible(&[], &case("unsettled", "1.0")));
        let only_stable = [Constraint::Outcome(vec![Outcome::Stable])];
        assert!(!feasible(&only_stable, &case("unsettled", "1.0")));
    }
}

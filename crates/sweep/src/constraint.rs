//! The constraints of a tolerance study (issue 12; the per-design reduction is
//! `designs`).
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

use model::analysis::linear::LINEAR_NAMES;
use model::metrics::{METRIC_NAMES, Outcome};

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

#[cfg(test)]
mod tests {
    use super::*;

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

//! Sweep files: TOML read into raw structs close to the file (`serde(deny_unknown_fields)`),
//! then checked into a [`Plan`] (the lowargs/hiargs split of ripgrep). Every error names the
//! file, the key, the line where the TOML parser gives one, and what is allowed.
//!
//! ```toml
//! name = "gains_map"
//! scenario = "step"                  # step | unbalance
//! combine = "grid"                   # grid | zip | lhs (then lhs = { n = 100, seed = 1 })
//! maps = [["p_a_per_m", "d_as_per_m"]]  # or tables, and lines = [...]: see maps_spec
//! linear = true                      # linear-analysis columns (default true)
//! [base]                             # any case parameter; the rest keep MODEL.md defaults
//! force_n = 100.0
//! [[axis]]
//! param = "p_a_per_m"
//! range = { start = 4000.0, stop = 24000.0, steps = 32 }   # log = true for log spacing
//! [[axis]]
//! param = "d_as_per_m"
//! values = [40.0, 60.0]              # or random = { min, max, n, seed }
//! ```

use super::params;
use super::plan::{Axis, Combine, Plan, PlanAxis};
use crate::case::{CaseParams, Scenario};
use crate::error::Error;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// The most cases one sweep may hold.
pub const MAX_CASES: u64 = 1 << 40;

/// Keys allowed at the top level, before the first table.
pub const TOP_LEVEL: [&str; 8] = [
    "name",
    "description",
    "scenario",
    "combine",
    "lhs",
    "maps",
    "lines",
    "linear",
];

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSweep {
    /// Sweep name.
    pub name: Spanned<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// `step` or `unbalance` (default step).
    #[serde(default)]
    pub scenario: Option<Spanned<String>>,
    /// `grid`, `zip` or `lhs` (default grid).
    #[serde(default)]
    pub combine: Option<Spanned<String>>,
    /// Latin hypercube settings.
    #[serde(default)]
    pub lhs: Option<Spanned<RawLhs>>,
    /// Maps: pairs of axis parameters or tables (checked by [`super::maps_spec::check`]).
    #[serde(default)]
    pub maps: Vec<Spanned<toml::Value>>,
    /// Line plots (checked by [`super::maps_spec::check`]).
    #[serde(default)]
    pub lines: Vec<Spanned<toml::Value>>,
    /// Whether rows get the linear-analysis columns (default true; ~2 ms a standstill case,
    /// ~17 ms spinning, on one core).
    #[serde(default)]
    pub linear: Option<bool>,
    /// Base case parameters.
    #[serde(default)]
    pub base: BTreeMap<String, Spanned<toml::Value>>,
    /// Axes.
    #[serde(default)]
    pub axis: Vec<Spanned<RawAxis>>,
}

/// `lhs = { n, seed }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLhs {
    /// Number of cases.
    pub n: u64,
    /// Seed.
    pub seed: u64,
}

/// One `[[axis]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxis {
    /// Parameter name.
    pub param: Spanned<String>,
    /// Evenly (or log-) spaced points.
    #[serde(default)]
    pub range: Option<Spanned<RawRange>>,
    /// Explicit values.
    #[serde(default)]
    pub values: Option<Spanned<Vec<Spanned<toml::Value>>>>,
    /// Random draws.
    #[serde(default)]
    pub random: Option<Spanned<RawRandom>>,
}

/// `range = { start, stop, steps, log }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRange {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of points, both ends included (not with lhs).
    #[serde(default)]
    pub steps: Option<u64>,
    /// Log spacing.
    #[serde(default)]
    pub log: bool,
}

/// `random = { min, max, n, seed }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRandom {
    /// Lower bound.
    pub min: f64,
    /// Upper bound (exclusive).
    pub max: f64,
    /// Number of draws.
    pub n: u64,
    /// Seed.
    pub seed: u64,
}

/// 1-based line of byte offset `at` in `text`.
pub fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Reads and checks the sweep file at `path`.
pub fn load(path: &Path) -> Result<Plan, Error> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::SweepFile {
        path: path.to_path_buf(),
        msg: format!("cannot read the sweep file: {e}"),
    })?;
    parse(path, &text)
}

/// Parses and checks sweep-file `text` (read from `path`, named in errors).
pub fn parse(path: &Path, text: &str) -> Result<Plan, Error> {
    let err = |line: usize, msg: String| Error::SweepFile {
        path: path.to_path_buf(),
        msg: if line > 0 {
            format!("line {line}: {msg}")
        } else {
            msg
        },
    };
    let line = |span: std::ops::Range<usize>| line_of(text, span.start);
    let raw: RawSweep = toml::from_str(text).map_err(|e| {
        let l = e.span().map(|s| line_of(text, s.start)).unwrap_or(0);
        let src = text.lines().nth(l.max(1) - 1).unwrap_or("").trim();
        if l > 0 && !src.is_empty() {
            err(l, format!("`{src}`: {}", e.message().trim()))
        } else {
            err(l, e.message().trim().to_string())
        }
    })?;

    let name = raw.name.get_ref().clone();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
        || name.starts_with('.')
    {
        return Err(err(
            line(raw.name.span()),
            format!(
                "name = \"{name}\": must be a non-empty file name of letters, digits, '_', '-' or '.'"
            ),
        ));
    }
    let scenario = match &raw.scenario {
        None => Scenario::Step,
        Some(s) => Scenario::parse(s.get_ref()).map_err(|_| {
            err(
                line(s.span()),
                format!(
                    "scenario = \"{}\": unknown scenario; allowed are \"step\" or \"unbalance\"",
                    s.get_ref()
                ),
            )
        })?,
    };

    let mut base = CaseParams::new(scenario);
    let mut base_keys = Vec::new();
    for (key, v) in &raw.base {
        let l = line(v.span());
        let Some(spec) = params::spec(key) else {
            let hint = if TOP_LEVEL.contains(&key.as_str()) {
                " (top-level keys must come before the first table: in TOML a key after [base] belongs to [base])"
            } else {
                ""
            };
            return Err(err(
                l,
                format!(
                    "[base] {key}: unknown parameter{hint}; known are {}",
                    params::known_names()
                ),
            ));
        };
        let value = params::from_toml(spec, v.get_ref())
            .map_err(|m| err(l, format!("[base] {key}: {m}")))?;
        params::set_param(&mut base, key, value)
            .map_err(|m| err(l, format!("[base] {key}: {m}")))?;
        base_keys.push((spec.name, l));
    }

    let combine_name = raw
        .combine
        .as_ref()
        .map(|c| (c.get_ref().as_str(), line(c.span())))
        .unwrap_or(("grid", 0));
    let combine = match (combine_name.0, &raw.lhs) {
        ("grid", None) => Combine::Grid,
        ("zip", None) => Combine::Zip,
        ("lhs", Some(l)) => {
            let r = l.get_ref();
            if r.n == 0 {
                return Err(err(
                    line(l.span()),
                    "lhs.n = 0: empty sweep; must be >= 1".into(),
                ));
            }
            Combine::Lhs {
                n: r.n,
                seed: r.seed,
            }
        }
        ("lhs", None) => {
            return Err(err(
                combine_name.1,
                "combine = \"lhs\" needs lhs = { n = CASES, seed = SEED }".into(),
            ));
        }
        ("grid" | "zip", Some(l)) => {
            return Err(err(
                line(l.span()),
                format!(
                    "lhs: only used with combine = \"lhs\" (combine is \"{}\")",
                    combine_name.0
                ),
            ));
        }
        (other, _) => {
            return Err(err(
                combine_name.1,
                format!("combine = \"{other}\": allowed are \"grid\", \"zip\" or \"lhs\""),
            ));
        }
    };
    let is_lhs = matches!(combine, Combine::Lhs { .. });

    let mut axes: Vec<PlanAxis> = Vec::new();
    for a in &raw.axis {
        let al = line(a.span());
        let ra = a.get_ref();
        let pname = ra.param.get_ref();
        let pl = line(ra.param.span());
        let Some(spec) = params::spec(pname) else {
            return Err(err(
                pl,
                format!(
                    "[[axis]] param = \"{pname}\": unknown parameter; known are {}",
                    params::known_names()
                ),
            ));
        };
        let what = format!("[[axis]] param = \"{pname}\"");
        if axes.iter().any(|x| x.param == spec.name) {
            return Err(err(pl, format!("{what}: swept by two axes; sweep it once")));
        }
        if let Some((_, bl)) = base_keys.iter().find(|(k, _)| *k == spec.name) {
            return Err(err(
                pl,
                format!("{what}: also set in [base] (line {bl}); set it in one place"),
            ));
        }
        let given = [ra.range.is_some(), ra.values.is_some(), ra.random.is_some()]
            .iter()
            .filter(|&&g| g)
            .count();
        if given != 1 {
            return Err(err(
                al,
                format!("{what}: give exactly one of range, values or random (found {given})"),
            ));
        }
        let axis = if let Some(r) = &ra.range {
            let rl = line(r.span());
            let rr = r.get_ref();
            if spec.kind == params::Kind::Material {
                return Err(err(
                    rl,
                    format!("{what}: material takes values = [\"ja\", \"linear\"], not a range"),
                ));
            }
            if !(rr.start.is_finite() && rr.stop.is_finite()) {
                return Err(err(
                    rl,
                    format!("{what}: range start and stop must be finite"),
                ));
            }
            if rr.log && !(rr.start > 0.0 && rr.stop > 0.0) {
                return Err(err(
                    rl,
                    format!("{what}: log = true needs start > 0 and stop > 0"),
                ));
            }
            let steps = match (rr.steps, is_lhs) {
                (Some(_), true) => {
                    return Err(err(
                        rl,
                        format!(
                            "{what}: range.steps is not used with combine = \"lhs\" (lhs.n sets the case count); remove it"
                        ),
                    ));
                }
                (None, true) => 0,
                (None, false) => {
                    return Err(err(
                        rl,
                        format!(
                            "{what}: range needs steps (number of points, both ends included, >= 1)"
                        ),
                    ));
                }
                (Some(0), false) => {
                    return Err(err(
                        rl,
                        format!("{what}: empty axis (range.steps = 0); must be >= 1"),
                    ));
                }
                (Some(s), false) => s,
            };
            Axis::Range {
                start: rr.start,
                stop: rr.stop,
                steps,
                log: rr.log,
            }
        } else if let Some(v) = &ra.values {
            let vl = line(v.span());
            if v.get_ref().is_empty() {
                return Err(err(
                    vl,
                    format!("{what}: empty axis (values = []); give at least one value"),
                ));
            }
            let mut vals = Vec::with_capacity(v.get_ref().len());
            for (j, x) in v.get_ref().iter().enumerate() {
                let value = params::from_toml(spec, x.get_ref())
                    .map_err(|m| err(line(x.span()), format!("{what}: values[{j}]: {m}")))?;
                let mut probe = base.clone();
                params::set_param(&mut probe, spec.name, value)
                    .map_err(|m| err(line(x.span()), format!("{what}: values[{j}]: {m}")))?;
                vals.push(value);
            }
            Axis::Values(vals)
        } else {
            let r = ra.random.as_ref().expect("one of three");
            let rl = line(r.span());
            let rr = r.get_ref();
            if is_lhs {
                return Err(err(
                    rl,
                    format!(
                        "{what}: random axes are not used with combine = \"lhs\"; give range = {{ start, stop }}"
                    ),
                ));
            }
            if spec.kind != params::Kind::Number {
                return Err(err(
                    rl,
                    format!("{what}: random draws need a continuous parameter; use values"),
                ));
            }
            if rr.n == 0 {
                return Err(err(
                    rl,
                    format!("{what}: empty axis (random.n = 0); must be >= 1"),
                ));
            }
            if !(rr.min.is_finite() && rr.max.is_finite() && rr.min <= rr.max) {
                return Err(err(
                    rl,
                    format!(
                        "{what}: random needs finite min <= max (min = {}, max = {})",
                        rr.min, rr.max
                    ),
                ));
            }
            Axis::Random {
                min: rr.min,
                max: rr.max,
                n: rr.n,
                seed: rr.seed,
            }
        };
        axes.push(PlanAxis {
            param: spec.name,
            axis,
            line: al,
        });
    }

    let n_cases = match combine {
        Combine::Grid => axes
            .iter()
            .try_fold(1u64, |n, a| n.checked_mul(a.axis.len())),
        Combine::Zip => {
            if let Some(first) = axes.first() {
                if let Some(b) = axes.iter().find(|b| b.axis.len() != first.axis.len()) {
                    return Err(err(
                        b.line,
                        format!(
                            "combine = \"zip\" needs axes of equal length: {} has {} values, {} has {}",
                            first.param,
                            first.axis.len(),
                            b.param,
                            b.axis.len()
                        ),
                    ));
                }
                Some(first.axis.len())
            } else {
                Some(1)
            }
        }
        Combine::Lhs { n, .. } => Some(n),
    };
    let n_cases = match n_cases {
        Some(n) if n <= MAX_CASES => n,
        _ => {
            return Err(err(
                0,
                format!("more than {MAX_CASES} cases; split the sweep"),
            ));
        }
    };

    let pictures = super::maps_spec::check(&raw.maps, &raw.lines, &axes, combine, scenario, line)
        .map_err(|(l, m)| err(l, m))?;
    let maps = pictures.maps.iter().map(|m| m.axes).collect();

    Ok(Plan {
        path: path.to_path_buf(),
        name,
        scenario,
        base,
        base_keys,
        axes,
        combine,
        maps,
        pictures,
        n_cases,
        linear: raw.linear.unwrap_or(true),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::params::Value;

    fn plan(text: &str) -> Plan {
        parse(Path::new("t.toml"), text).unwrap()
    }

    /// grid: cartesian product with the last axis fastest; zip: value k of every axis.
    #[test]
    fn grid_last_axis_fastest_and_zip() {
        let axes = "[[axis]]\nparam = \"p_a_per_m\"\nvalues = [1.0, 2.0]\n[[axis]]\nparam = \"d_as_per_m\"\nvalues = [10.0, 20.0]\n";
        let g = plan(&format!("name = \"g\"\n{axes}"));
        assert_eq!(g.n_cases, 4);
        let pd = |p: &Plan, i| {
            let c = p.case_params(i).unwrap();
            (c.p_a_per_m, c.d_as_per_m)
        };
        assert_eq!(
            (0..4).map(|i| pd(&g, i)).collect::<Vec<_>>(),
            [(1.0, 10.0), (1.0, 20.0), (2.0, 10.0), (2.0, 20.0)]
        );
        let z = plan(&format!("name = \"z\"\ncombine = \"zip\"\n{axes}"));
        assert_eq!(z.n_cases, 2);
        assert_eq!(pd(&z, 1), (2.0, 20.0));
    }

    /// lhs: every axis's n strata are each hit exactly once (log strata for a log range), and a
    /// values axis is balanced.
    #[test]
    fn lhs_hits_every_stratum_once() {
        let n = 64u64;
        let p = plan(&format!(
            "name = \"l\"\ncombine = \"lhs\"\nlhs = {{ n = {n}, seed = 5 }}\n\
             [[axis]]\nparam = \"p_a_per_m\"\nrange = {{ start = 1000.0, stop = 3000.0 }}\n\
             [[axis]]\nparam = \"tau_d_s\"\nrange = {{ start = 1e-4, stop = 1e-2, log = true }}\n\
             [[axis]]\nparam = \"material\"\nvalues = [\"ja\", \"linear\"]\n"
        ));
        assert_eq!(p.n_cases, n);
        let (mut sp, mut st, mut ja) = (vec![0; n as usize], vec![0; n as usize], 0);
        let (mut order_p, mut order_t) = (Vec::new(), Vec::new());
        for i in 0..n {
            let c = p.case_params(i).unwrap();
            let kp = ((c.p_a_per_m - 1000.0) / 2000.0 * n as f64) as usize;
            let kt = ((c.tau_d_s / 1e-4).log10() / 2.0 * n as f64) as usize;
            sp[kp] += 1;
            st[kt] += 1;
            order_p.push(kp);
            order_t.push(kt);
            ja += (c.material == crate::case::MaterialKind::Ja) as u32;
        }
        assert!(sp.iter().all(|&k| k == 1), "P strata {sp:?}");
        assert!(st.iter().all(|&k| k == 1), "tau_d strata {st:?}");
        assert_eq!(ja, 32, "half the cases JA");
        assert_ne!(order_p, order_t, "axes must be permuted independently");
        assert_ne!(
            order_p,
            (0..n as usize).collect::<Vec<_>>(),
            "strata in case order"
        );
        assert!(matches!(p.axis_value(3, 2), Value::Material(_)));
    }
}

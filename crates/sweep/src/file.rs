//! Sweep files: TOML read into raw structs close to the file (`serde(deny_unknown_fields)`),
//! then checked into a [`Plan`] (the lowargs/hiargs split of ripgrep). Every error names the
//! file, the key, the line where the TOML parser gives one, and what is allowed.
//!
//! ```toml
//! name = "gains_map"
//! scenario = "step"                  # step | unbalance
//! combine = "grid"                   # grid | zip | lhs (then lhs = { n = 100, seed = 1 })
//! maps = [["p_a_per_m", "d_as_per_m"]]  # grid axes: outcome maps (or tables: see maps_spec);
//!                                    # else (zip, lhs, [uncertain] parameters) scatter
//!                                    # pictures of the cases; lines = [...]: see maps_spec
//! linear = true                      # linear-analysis columns (default true)
//! [base]                             # any case parameter; the rest keep MODEL.md defaults
//! force_n = 100.0
//! [[axis]]
//! param = "p_a_per_m"
//! range = { start = 4000.0, stop = 24000.0, steps = 32 }   # log = true for log spacing
//! [[axis]]
//! param = "d_as_per_m"
//! values = [40.0, 60.0]              # or random = { min, max, n, seed }
//! [uncertain]                        # tolerance study (docs/TOLERANCE.md, crate::uncertain)
//! method = "lhs"                     # random | lhs | corners
//! samples = 64
//! seed = 1
//! i0_a = { dist = "uniform", rel = 0.1 }
//! [[constraint]]                     # what a feasible case satisfies (crate::designs)
//! metric = "max_current_a"
//! max = 8.0
//! ```

use crate::plan::{Axis, Combine, Plan, PlanAxis};
use model::case::params::{self, ParamSpec, Value};
use model::case::{CaseParams, Scenario};
use model::error::Error;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// The most cases one sweep may hold: 10^8. The count is computed from the axes before any
/// case is resolved, so a larger sweep is refused at once (dry-run included). Every run
/// validates all cases first (about 3.5 µs a case on the 2-core sandbox: 10^8 cases take
/// about 6 minutes), and 10^8 rows of `cases.csv` are about 40 GB.
pub(crate) const MAX_CASES: u64 = 100_000_000;

/// Keys allowed at the top level, before the first table.
pub(crate) const TOP_LEVEL: [&str; 10] = [
    "name",
    "description",
    "scenario",
    "combine",
    "lhs",
    "maps",
    "lines",
    "linear",
    "linear_speed_range",
    "format",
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
    /// Maps: pairs of axis parameters or tables (checked by [`crate::maps_spec::check`]).
    #[serde(default)]
    pub maps: Vec<Spanned<toml::Value>>,
    /// Line plots (checked by [`crate::maps_spec::check`]).
    #[serde(default)]
    pub lines: Vec<Spanned<toml::Value>>,
    /// Whether rows get the linear-analysis columns (default true; ~2 ms a standstill case,
    /// ~17 ms spinning, on one core).
    #[serde(default)]
    pub linear: Option<bool>,
    /// The linear analysis' speed range (`"auto"`, `"LO:HI"`, `"LO:HI:N"`): fills the
    /// `worst_*` columns (issue 10 item 6).
    pub linear_speed_range: Option<Spanned<String>>,
    /// The files beside `cases.csv` (`"csv"`, `"parquet"`, `"csv,parquet"`; issue 29).
    #[serde(default)]
    pub format: Option<Spanned<String>>,
    /// Base case parameters.
    #[serde(default)]
    pub base: BTreeMap<String, Spanned<toml::Value>>,
    /// Axes.
    #[serde(default)]
    pub axis: Vec<Spanned<RawAxis>>,
    /// Tolerance study (issue 12; [`crate::uncertain`]).
    #[serde(default)]
    pub uncertain: Option<Spanned<BTreeMap<String, Spanned<toml::Value>>>>,
    /// Constraints of a feasible case ([`crate::designs`]).
    #[serde(default)]
    pub constraint: Vec<Spanned<crate::constraint::RawConstraint>>,
    /// Adaptive refinement, checked by [`crate::refine::parse`].
    #[serde(default)]
    pub refine: Option<toml::Value>,
    /// Design optimisation, checked by [`crate::optimize::parse`].
    #[serde(default)]
    pub optimize: Option<toml::Value>,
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

/// Where the errors of one table of a sweep file point (`[refine]`, `[optimize]`): the file,
/// its text and the table's name; each message reads `line N: [table] ...`.
pub(crate) struct TableCtx<'a> {
    /// The sweep file.
    pub path: &'a Path,
    /// Its text.
    pub text: &'a str,
    /// The table's name, without brackets.
    pub table: &'static str,
}

impl TableCtx<'_> {
    /// An error at `line` of the file: `line N: [table] msg`.
    pub(crate) fn err(&self, line: usize, msg: String) -> Error {
        Error::SweepFile {
            path: self.path.to_path_buf(),
            msg: format!("line {line}: [{}] {msg}", self.table),
        }
    }

    /// The line (1-based) of byte offset `at` of the text.
    pub(crate) fn line_of(&self, at: usize) -> usize {
        line_of(self.text, at)
    }

    /// The line of a spanned value.
    pub(crate) fn line<T>(&self, s: &Spanned<T>) -> usize {
        self.line_of(s.span().start)
    }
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

/// Parses and checks sweep-file `text` (read from `path`, named in errors), in named steps:
/// the TOML itself, the name, the scenario, `[base]`, `combine`, each `[[axis]]`, the case
/// count and the maps.
pub fn parse(path: &Path, text: &str) -> Result<Plan, Error> {
    let cx = Cx { path, text };
    let raw = cx.toml()?;
    let name = cx.name(&raw)?;
    let scenario = cx.scenario(&raw)?;
    let (base, base_keys) = cx.base(&raw, scenario)?;
    let combine = cx.combine(&raw)?;
    let mut axes: Vec<PlanAxis> = Vec::new();
    for a in &raw.axis {
        let axis = cx.axis(a, &axes, &base, &base_keys, combine)?;
        axes.push(axis);
    }
    let linear = raw.linear.unwrap_or(true);
    let speed_range = cx.speed_range(&raw, linear)?;
    let (uncertain, constraints) = cx.tolerance(&raw, linear)?;
    cx.unused(scenario, &base, &base_keys, &axes, uncertain.as_ref())?;
    let samples = uncertain.as_ref().map_or(1, |u| u.samples);
    let n_cases = cx.case_count(&axes, combine, samples)?;
    let (pictures, scatters) = cx.pictures(&raw, &axes, combine, scenario, uncertain.as_ref())?;
    cx.pictured_columns(&pictures, linear, speed_range.is_some())?;
    let maps = pictures.maps.iter().map(|m| m.axes).collect();
    let format = cx.format(&raw)?;
    Ok(Plan {
        path: path.to_path_buf(),
        name,
        description: raw.description.clone().filter(|d| !d.trim().is_empty()),
        scenario,
        base,
        base_keys,
        axes,
        combine,
        maps,
        scatters,
        pictures,
        n_cases,
        linear,
        speed_range,
        uncertain,
        constraints,
        format,
    })
}

/// `[base]` keys with their lines.
type BaseKeys = Vec<(&'static str, usize)>;

/// The file being parsed: its path and text, for errors with lines.
struct Cx<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Cx<'_> {
    /// A sweep-file error at `line` (0: no line).
    fn err(&self, line: usize, msg: String) -> Error {
        Error::SweepFile {
            path: self.path.to_path_buf(),
            msg: if line > 0 {
                format!("line {line}: {msg}")
            } else {
                msg
            },
        }
    }

    /// The top-level `format` key (default `"csv"`).
    fn format(&self, raw: &RawSweep) -> Result<crate::folder::OutputFormats, Error> {
        match &raw.format {
            None => Ok(Default::default()),
            Some(f) => crate::folder::OutputFormats::parse(f.get_ref())
                .map_err(|m| self.err(self.line(f.span()), format!("format = {m}"))),
        }
    }

    /// The line where `span` starts.
    fn line(&self, span: std::ops::Range<usize>) -> usize {
        line_of(self.text, span.start)
    }

    /// The TOML read into [`RawSweep`]; a parse error quotes the offending line.
    fn toml(&self) -> Result<RawSweep, Error> {
        toml::from_str(self.text).map_err(|e| {
            let l = e.span().map(|s| line_of(self.text, s.start)).unwrap_or(0);
            let src = self.text.lines().nth(l.max(1) - 1).unwrap_or("").trim();
            if l > 0 && !src.is_empty() {
                self.err(l, format!("`{src}`: {}", e.message().trim()))
            } else {
                self.err(l, e.message().trim().to_string())
            }
        })
    }

    /// `name`: a file name (the default output folder).
    fn name(&self, raw: &RawSweep) -> Result<String, Error> {
        let name = raw.name.get_ref().clone();
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
            || name.starts_with('.')
        {
            return Err(self.err(
                self.line(raw.name.span()),
                format!(
                    "name = \"{name}\": must be a non-empty file name of letters, digits, '_', '-' or '.'"
                ),
            ));
        }
        Ok(name)
    }

    /// `scenario` (default [`Scenario::default`], step).
    fn scenario(&self, raw: &RawSweep) -> Result<Scenario, Error> {
        match &raw.scenario {
            None => Ok(Scenario::default()),
            Some(s) => Scenario::parse(s.get_ref()).map_err(|_| {
                self.err(
                    self.line(s.span()),
                    format!(
                        "scenario = \"{}\": unknown scenario; allowed are {}",
                        s.get_ref(),
                        Scenario::names(|r| format!("\"{}\"", r.name))
                    ),
                )
            }),
        }
    }

    /// `[base]`: the MODEL.md defaults of `scenario` with every key applied, and the keys
    /// with their lines.
    fn base(&self, raw: &RawSweep, scenario: Scenario) -> Result<(CaseParams, BaseKeys), Error> {
        let mut base = CaseParams::new(scenario);
        let mut base_keys = Vec::new();
        for (key, v) in &raw.base {
            let l = self.line(v.span());
            let Some(spec) = params::spec(key) else {
                let hint = if TOP_LEVEL.contains(&key.as_str()) {
                    " (top-level keys must come before the first table: in TOML a key after [base] belongs to [base])"
                } else {
                    ""
                };
                return Err(self.err(
                    l,
                    format!(
                        "[base] {key}: unknown parameter{hint}; known are {}",
                        params::known_names()
                    ),
                ));
            };
            let value = params::from_toml(spec, v.get_ref())
                .map_err(|m| self.err(l, format!("[base] {key}: {m}")))?;
            (spec.set)(&mut base, value).map_err(|m| self.err(l, format!("[base] {key}: {m}")))?;
            base_keys.push((spec.name, l));
        }
        Ok((base, base_keys))
    }

    /// `combine` (default grid) with its `lhs` settings.
    fn combine(&self, raw: &RawSweep) -> Result<Combine, Error> {
        let (name, cl) = raw
            .combine
            .as_ref()
            .map(|c| (c.get_ref().as_str(), self.line(c.span())))
            .unwrap_or(("grid", 0));
        match (name, &raw.lhs) {
            ("grid", None) => Ok(Combine::Grid),
            ("zip", None) => Ok(Combine::Zip),
            ("lhs", Some(l)) => {
                let r = l.get_ref();
                if r.n == 0 {
                    return Err(self.err(
                        self.line(l.span()),
                        "lhs.n = 0: empty sweep; must be >= 1".into(),
                    ));
                }
                Ok(Combine::Lhs {
                    n: r.n,
                    seed: r.seed,
                })
            }
            ("lhs", None) => Err(self.err(
                cl,
                "combine = \"lhs\" needs lhs = { n = CASES, seed = SEED }".into(),
            )),
            ("grid" | "zip", Some(l)) => Err(self.err(
                self.line(l.span()),
                format!("lhs: only used with combine = \"lhs\" (combine is \"{name}\")"),
            )),
            (other, _) => Err(self.err(
                cl,
                format!("combine = \"{other}\": allowed are \"grid\", \"zip\" or \"lhs\""),
            )),
        }
    }

    /// One `[[axis]]`: a known parameter, swept once and not also in `[base]`, with exactly
    /// one of range, values or random.
    fn axis(
        &self,
        a: &Spanned<RawAxis>,
        earlier: &[PlanAxis],
        base: &CaseParams,
        base_keys: &[(&'static str, usize)],
        combine: Combine,
    ) -> Result<PlanAxis, Error> {
        let al = self.line(a.span());
        let ra = a.get_ref();
        let pname = ra.param.get_ref();
        let pl = self.line(ra.param.span());
        let Some(spec) = params::spec(pname) else {
            return Err(self.err(
                pl,
                format!(
                    "[[axis]] param = \"{pname}\": unknown parameter; known are {}",
                    params::known_names()
                ),
            ));
        };
        let what = format!("[[axis]] param = \"{pname}\"");
        if earlier.iter().any(|x| x.param == spec.name) {
            return Err(self.err(pl, format!("{what}: swept by two axes; sweep it once")));
        }
        if let Some((_, bl)) = base_keys.iter().find(|(k, _)| *k == spec.name) {
            return Err(self.err(
                pl,
                format!("{what}: also set in [base] (line {bl}); set it in one place"),
            ));
        }
        let given = [ra.range.is_some(), ra.values.is_some(), ra.random.is_some()]
            .iter()
            .filter(|&&g| g)
            .count();
        if given != 1 {
            return Err(self.err(
                al,
                format!("{what}: give exactly one of range, values or random (found {given})"),
            ));
        }
        let is_lhs = matches!(combine, Combine::Lhs { .. });
        let at = |span: std::ops::Range<usize>, msg: String| {
            self.err(self.line(span), format!("{what}: {msg}"))
        };
        let axis = if let Some(r) = &ra.range {
            Self::range_axis(r.get_ref(), spec, is_lhs).map_err(|m| at(r.span(), m))?
        } else if let Some(v) = &ra.values {
            self.values_axis(v, spec, &what, base)?
        } else {
            let r = ra.random.as_ref().expect("one of three");
            Self::random_axis(r.get_ref(), spec, is_lhs).map_err(|m| at(r.span(), m))?
        };
        Ok(PlanAxis {
            param: spec.name,
            axis,
            line: al,
        })
    }

    /// `range = { start, stop, steps, log }`.
    /// Refused: the message (the caller says where).
    fn range_axis(rr: &RawRange, spec: &ParamSpec, is_lhs: bool) -> Result<Axis, String> {
        if spec.kind == params::Kind::Material {
            return Err("material takes values = [\"ja\", \"linear\"], not a range".into());
        }
        if let params::Kind::Word(words) = spec.kind {
            return Err(format!(
                "{} takes values = [{}], not a range",
                spec.name,
                words
                    .iter()
                    .map(|w| format!("\"{w}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !(rr.start.is_finite() && rr.stop.is_finite()) {
            return Err("range start and stop must be finite".into());
        }
        if rr.log && !(rr.start > 0.0 && rr.stop > 0.0) {
            return Err("log = true needs start > 0 and stop > 0".into());
        }
        let steps = match (rr.steps, is_lhs) {
            (Some(_), true) => {
                return Err(
                    "range.steps is not used with combine = \"lhs\" (lhs.n sets the case count); remove it".into(),
                );
            }
            (None, true) => 0,
            (None, false) => {
                return Err(
                    "range needs steps (number of points, both ends included, >= 1)".into(),
                );
            }
            (Some(0), false) => return Err("empty axis (range.steps = 0); must be >= 1".into()),
            (Some(1), false) if rr.stop != rr.start => {
                return Err(format!(
                    "range.steps = 1 is the single point start = {}: stop = {} would be ignored; write values = [{}], or steps >= 2 for both ends",
                    params::short(rr.start),
                    params::short(rr.stop),
                    params::short(rr.start)
                ));
            }
            (Some(s), false) => s,
        };
        Ok(Axis::Range {
            start: rr.start,
            stop: rr.stop,
            steps,
            log: rr.log,
        })
    }

    /// `values = [...]`: each of the parameter's kind.
    fn values_axis(
        &self,
        v: &Spanned<Vec<Spanned<toml::Value>>>,
        spec: &ParamSpec,
        what: &str,
        base: &CaseParams,
    ) -> Result<Axis, Error> {
        if v.get_ref().is_empty() {
            return Err(self.err(
                self.line(v.span()),
                format!("{what}: empty axis (values = []); give at least one value"),
            ));
        }
        let mut vals = Vec::with_capacity(v.get_ref().len());
        for (j, x) in v.get_ref().iter().enumerate() {
            let bad =
                |m: String| self.err(self.line(x.span()), format!("{what}: values[{j}]: {m}"));
            let value = params::from_toml(spec, x.get_ref()).map_err(bad)?;
            (spec.set)(&mut base.clone(), value).map_err(bad)?;
            vals.push(value);
        }
        Ok(Axis::Values(vals))
    }

    /// `random = { min, max, n, seed }` (a continuous parameter, not with lhs).
    /// Refused: the message (the caller says where).
    fn random_axis(rr: &RawRandom, spec: &ParamSpec, is_lhs: bool) -> Result<Axis, String> {
        if is_lhs {
            return Err(
                "random axes are not used with combine = \"lhs\"; give range = { start, stop }"
                    .into(),
            );
        }
        if spec.kind != params::Kind::Number {
            return Err("random draws need a continuous parameter; use values".into());
        }
        if rr.n == 0 {
            return Err("empty axis (random.n = 0); must be >= 1".into());
        }
        if !(rr.min.is_finite() && rr.max.is_finite() && rr.min <= rr.max) {
            return Err(format!(
                "random needs finite min <= max (min = {}, max = {})",
                rr.min, rr.max
            ));
        }
        Ok(Axis::Random {
            min: rr.min,
            max: rr.max,
            n: rr.n,
            seed: rr.seed,
        })
    }

    /// Refuses a parameter that no case of the sweep would use (issue 16): each table entry's
    /// [`params::Needs`], met by no case (`t_step_s` and `force_n` with `scenario =
    /// "unbalance"`, `mu_r` when no case has `material = "linear"`, `l_coil_h` when no case
    /// has `v_dc_v > 0`).
    fn unused(
        &self,
        scenario: Scenario,
        base: &CaseParams,
        base_keys: &BaseKeys,
        axes: &[PlanAxis],
        uncertain: Option<&crate::uncertain::Uncertain>,
    ) -> Result<(), Error> {
        let given = base_keys
            .iter()
            .map(|&(n, l)| (n, l, "[base]"))
            .chain(axes.iter().map(|a| (a.param, a.line, "[[axis]]")))
            .chain(
                uncertain
                    .into_iter()
                    .flat_map(|u| u.params.iter().map(|p| (p.param, p.line, "[uncertain]"))),
            );
        for (name, line, table) in given {
            let Some(spec) = params::spec(name) else {
                continue;
            };
            let Some(needs) = spec.needs else { continue };
            if !some_case_meets(needs.when, scenario, base, axes, uncertain) {
                return Err(self.err(line, needs.refuse_key(spec, table)));
            }
        }
        Ok(())
    }

    /// The number of cases: design points times the `[uncertain]` samples (zip: axes of equal
    /// length; at most [`MAX_CASES`]).
    fn case_count(&self, axes: &[PlanAxis], combine: Combine, samples: u64) -> Result<u64, Error> {
        let n = match combine {
            Combine::Grid => axes
                .iter()
                .try_fold(1u64, |n, a| n.checked_mul(a.axis.len())),
            Combine::Zip => match axes.first() {
                Some(first) => {
                    if let Some(b) = axes.iter().find(|b| b.axis.len() != first.axis.len()) {
                        return Err(self.err(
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
                }
                None => Some(1),
            },
            Combine::Lhs { n, .. } => Some(n),
        };
        match n.and_then(|n| n.checked_mul(samples)) {
            Some(n) if n <= MAX_CASES => Ok(n),
            _ => Err(self.err(0, format!("more than {MAX_CASES} cases; split the sweep"))),
        }
    }

    /// `maps` and `lines` ([`crate::maps_spec::check`]): outcome maps of two grid axes (pairs
    /// or tables) and line plots; scatter pictures of the cases otherwise (zip, lhs, an
    /// `[uncertain]` parameter).
    fn pictures(
        &self,
        raw: &RawSweep,
        axes: &[PlanAxis],
        combine: Combine,
        scenario: Scenario,
        uncertain: Option<&crate::uncertain::Uncertain>,
    ) -> Result<(crate::maps_spec::Pictures, crate::maps_spec::Scatters), Error> {
        let uncertain_names: Vec<&'static str> =
            uncertain.map_or(Vec::new(), |u| u.params.iter().map(|p| p.param).collect());
        crate::maps_spec::check(
            &raw.maps,
            &raw.lines,
            axes,
            &uncertain_names,
            combine,
            scenario,
            |span| self.line(span),
        )
        .map_err(|(l, m)| self.err(l, m))
    }

    /// Refuses a map's `shade` or a line plot's metric that is NaN in every row: a linear
    /// column with `linear = false`, a `worst_*` column without `linear_speed_range` (issue
    /// 22: an empty picture with exit 0). The line is the first that names the column.
    fn pictured_columns(
        &self,
        pictures: &crate::maps_spec::Pictures,
        linear: bool,
        speed_range: bool,
    ) -> Result<(), Error> {
        let shades = pictures
            .maps
            .iter()
            .filter_map(|m| m.shading.column.as_deref().map(|c| ("maps", "shade", c)));
        let metrics = pictures
            .lines
            .iter()
            .flat_map(|l| l.metrics.iter().map(|c| ("lines", "metrics", c.as_str())));
        for (table, key, col) in shades.chain(metrics) {
            let Some(why) = crate::maps_spec::unfilled_column(col, linear, speed_range) else {
                continue;
            };
            let quoted = format!("\"{col}\"");
            let line = self
                .text
                .find(&quoted)
                .map_or(0, |at| line_of(self.text, at));
            return Err(self.err(
                line,
                format!("{table} {key} {quoted}: {why}; the column would be NaN in every row, the picture empty"),
            ));
        }
        Ok(())
    }

    /// `linear_speed_range`: the speed range of the linear analysis (needs `linear`).
    fn speed_range(
        &self,
        raw: &RawSweep,
        linear: bool,
    ) -> Result<Option<model::analysis::linear::SpeedRange>, Error> {
        let Some(v) = &raw.linear_speed_range else {
            return Ok(None);
        };
        let l = self.line(v.span());
        if !linear {
            return Err(self.err(
                l,
                "linear_speed_range needs the linear columns: remove it or `linear = false`".into(),
            ));
        }
        model::analysis::linear::SpeedRange::parse(v.get_ref())
            .map(Some)
            .map_err(|why| {
                self.err(
                    l,
                    format!(
                        "linear_speed_range = {:?}: {why}; allowed: \"auto\", \"LO:HI\" or \"LO:HI:N\" (rpm, 0 <= LO < HI <= 1e6, N >= 2 speeds)",
                        v.get_ref()
                    ),
                )
            })
    }

    /// The `[uncertain]` table and the `[[constraint]]` tables (issue 12), checked.
    #[allow(clippy::type_complexity)]
    fn tolerance(
        &self,
        raw: &RawSweep,
        linear: bool,
    ) -> Result<
        (
            Option<crate::uncertain::Uncertain>,
            Vec<crate::constraint::Constraint>,
        ),
        Error,
    > {
        let err = |line: usize, msg: String| self.err(line, msg);
        let uncertain = match &raw.uncertain {
            None => None,
            Some(t) => {
                let entries = t
                    .get_ref()
                    .iter()
                    .map(|(k, v)| (k.clone(), (v.get_ref().clone(), self.line(v.span()))))
                    .collect();
                Some(crate::uncertain::parse(
                    &entries,
                    self.line(t.span()),
                    &err,
                )?)
            }
        };
        let constraints = raw
            .constraint
            .iter()
            .map(|c| {
                crate::constraint::parse_constraint(
                    c.get_ref(),
                    self.line(c.span()),
                    linear,
                    raw.linear_speed_range.is_some(),
                    &err,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok((uncertain, constraints))
    }
}

/// Whether some case of the sweep meets `when`: the sweep's scenario; a value of the axis on
/// the parameter (or material), else its `[base]` value; a parameter drawn by `[uncertain]`
/// may meet a `Positive` or `NonZero` rule in any case, so it counts as met.
fn some_case_meets(
    when: params::When,
    scenario: Scenario,
    base: &CaseParams,
    axes: &[PlanAxis],
    uncertain: Option<&crate::uncertain::Uncertain>,
) -> bool {
    let on = match when {
        params::When::Scenario(s) => return scenario == s,
        params::When::Material(_) => "material",
        params::When::Positive(name)
        | params::When::NonZero(name)
        | params::When::Word(name, _) => name,
    };
    if uncertain.is_some_and(|u| u.params.iter().any(|p| p.param == on)) {
        return true;
    }
    let meets = |v: Value| match when {
        params::When::Material(m) => v == Value::Material(m),
        params::When::Word(_, word) => v == Value::Word(word),
        params::When::NonZero(_) => v.num().is_some_and(|x| x != 0.0),
        _ => v.num().is_some_and(|x| x > 0.0),
    };
    match axes.iter().find(|a| a.param == on) {
        Some(a) => (0..a.axis.len()).any(|k| meets(a.axis.value(k))),
        None => params::spec(on)
            .and_then(|s| (s.raw)(base))
            .is_some_and(meets),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::case::params::Value;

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
            ja += (c.material == model::case::MaterialKind::Ja) as u32;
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

//! Reading and checking the `[optimize]` table ([`parse`]): every error names the file, the
//! key as written, its line and what is allowed, and comes before anything is written.

use crate::optimize::{Direction, Method, Objective, Optimize, Variable};
use crate::plan::Plan;
use model::case::params::{self, Kind, Value};
use model::error::Error;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

#[derive(Debug, Deserialize)]
struct Doc {
    #[serde(default)]
    optimize: Option<Spanned<RawOptimize>>,
    #[serde(default)]
    refine: Option<toml::Value>,
}

/// `[optimize]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOptimize {
    #[serde(default)]
    minimize: Option<Spanned<String>>,
    #[serde(default)]
    maximize: Option<Spanned<String>>,
    #[serde(default)]
    method: Option<Spanned<String>>,
    #[serde(default)]
    budget: Option<Spanned<u64>>,
    #[serde(default)]
    generations: Option<Spanned<u64>>,
    #[serde(default)]
    seed: Option<u64>,
    #[serde(default)]
    population: Option<Spanned<u64>>,
    #[serde(default)]
    sigma0: Option<Spanned<f64>>,
    #[serde(default)]
    tol_x: Option<Spanned<f64>>,
    #[serde(default)]
    variable: Vec<Spanned<RawVariable>>,
}

/// One `[[optimize.variable]]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVariable {
    param: Spanned<String>,
    min: f64,
    max: f64,
    #[serde(default)]
    log: bool,
}

/// Where errors point ([`crate::file::TableCtx`]).
type Ctx<'a> = crate::file::TableCtx<'a>;

/// The most variables (CMA-ES works in dimensions far beyond; a sweep file's design space is
/// a handful of parameters, and 2^n corner checks stay cheap).
pub const MAX_VARIABLES: usize = 12;

/// Reads and checks the `[optimize]` table of sweep-file `text` (already parsed into `plan`);
/// `None` when there is none.
pub fn parse(plan: &Plan, path: &Path, text: &str) -> Result<Option<Optimize>, Error> {
    let cx = Ctx {
        path,
        text,
        table: "optimize",
    };
    let doc: Doc = toml::from_str(text).map_err(|e| {
        let l = e
            .span()
            .map(|s| crate::file::line_of(text, s.start))
            .unwrap_or(0);
        cx.err(l, e.message().trim().to_string())
    })?;
    let Some(raw) = doc.optimize else {
        return Ok(None);
    };
    let line = cx.line(&raw);
    let r = raw.get_ref();
    if doc.refine.is_some() {
        return Err(cx.err(
            line,
            "and [refine] in one sweep: an optimisation chooses its own points; run the refinement as its own sweep".into(),
        ));
    }
    if let Some(a) = plan.axes.first() {
        return Err(cx.err(
            a.line,
            format!(
                "and [[axis]] param = \"{}\": an optimisation sweeps only its [[optimize.variable]]s; fix the other parameters in [base] (or run one optimisation per value)",
                a.param
            ),
        ));
    }
    let method = method(&cx, r)?;
    let objective = objective(&cx, plan, r, line)?;
    let variables = variables(&cx, plan, r, line)?;
    let n = variables.len();
    let population = match &r.population {
        None => default_population(n),
        Some(p) if *p.get_ref() >= 2 => *p.get_ref(),
        Some(p) => {
            return Err(cx.err(
                cx.line(p),
                format!(
                    "population = {}: must be >= 2 candidates a generation (default 4 + floor(3 ln n) = {})",
                    p.get_ref(),
                    default_population(n)
                ),
            ));
        }
    };
    let sigma0 = positive(&cx, &r.sigma0, "sigma0", 0.3, 1.0)?;
    let tol_x = positive(&cx, &r.tol_x, "tol_x", 1e-3, 1.0)?;
    let budget = budget(&cx, r, line, population * plan.samples_per_design())?;
    let o = Optimize {
        objective,
        method,
        budget,
        seed: r.seed.unwrap_or(1),
        population,
        sigma0,
        tol_x,
        variables,
        line,
    };
    check_corners(&cx, plan, &o)?;
    Ok(Some(o))
}

/// The budget in cases: `budget`, or `generations` times the cases of one generation
/// (`generation`); exactly one, at least one generation.
fn budget(cx: &Ctx, r: &RawOptimize, line: usize, generation: u64) -> Result<u64, Error> {
    match (&r.budget, &r.generations) {
        (Some(b), None) if *b.get_ref() >= generation => Ok(*b.get_ref()),
        (Some(b), None) => Err(cx.err(
            cx.line(b),
            format!(
                "budget = {}: less than one generation (population x samples = {generation} cases); give budget >= {generation}",
                b.get_ref()
            ),
        )),
        (None, Some(g)) if *g.get_ref() >= 1 => g
            .get_ref()
            .checked_mul(generation)
            .filter(|&n| n <= crate::file::MAX_CASES)
            .ok_or_else(|| {
                cx.err(
                    cx.line(g),
                    format!(
                        "generations = {}: more than {} cases",
                        g.get_ref(),
                        crate::file::MAX_CASES
                    ),
                )
            }),
        (None, Some(g)) => Err(cx.err(cx.line(g), "generations = 0: must be >= 1".into())),
        (Some(_), Some(_)) => Err(cx.err(
            line,
            "budget and generations: give one (budget in cases, or generations)".into(),
        )),
        (None, None) => Err(cx.err(
            line,
            "needs budget = CASES (samples of [uncertain] included) or generations = N".into(),
        )),
    }
}

/// CMA-ES's default population for `n` variables: 4 + floor(3 ln n) (Hansen 2016, Table 1).
pub fn default_population(n: usize) -> u64 {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as u64
}

fn method(cx: &Ctx, r: &RawOptimize) -> Result<Method, Error> {
    match &r.method {
        None => Ok(Method::CmaEs),
        Some(m) => match m.get_ref().as_str() {
            "cmaes" => Ok(Method::CmaEs),
            "lhs" => Ok(Method::Lhs),
            other => Err(cx.err(
                cx.line(m),
                format!("method = \"{other}\": allowed are \"cmaes\" (default) or \"lhs\""),
            )),
        },
    }
}

/// `sigma0` / `tol_x`: in (0, `hi`], default `default`.
fn positive(
    cx: &Ctx,
    v: &Option<Spanned<f64>>,
    key: &str,
    default: f64,
    hi: f64,
) -> Result<f64, Error> {
    match v {
        None => Ok(default),
        Some(s) if *s.get_ref() > 0.0 && *s.get_ref() <= hi => Ok(*s.get_ref()),
        Some(s) => Err(cx.err(
            cx.line(s),
            format!(
                "{key} = {}: must be in (0, {hi}] (a fraction of each variable's range; default {default})",
                s.get_ref()
            ),
        )),
    }
}

/// `minimize` or `maximize` (exactly one): a numeric `cases.csv` column that this sweep fills,
/// or with `[uncertain]` a numeric `designs.csv` column.
fn objective(cx: &Ctx, plan: &Plan, r: &RawOptimize, line: usize) -> Result<Objective, Error> {
    let (col, direction) = match (&r.minimize, &r.maximize) {
        (Some(c), None) => (c, Direction::Minimize),
        (None, Some(c)) => (c, Direction::Maximize),
        (Some(_), Some(_)) => {
            return Err(cx.err(
                line,
                "minimize and maximize: give one objective (one of the two keys)".into(),
            ));
        }
        (None, None) => {
            return Err(cx.err(
                line,
                "needs an objective: minimize = \"COLUMN\" or maximize = \"COLUMN\"".into(),
            ));
        }
    };
    let (name, l) = (col.get_ref().as_str(), cx.line(col));
    let key = direction.key();
    let design_cols = design_columns(plan);
    if plan.uncertain.is_some() {
        let Some(c) = design_cols.iter().find(|c| *c == name) else {
            return Err(cx.err(
                l,
                format!(
                    "{key} = \"{name}\": with [uncertain] the objective is a designs.csv column (a candidate is all its samples); allowed are {}",
                    design_cols.join(", ")
                ),
            ));
        };
        return Ok(Objective {
            column: c.clone(),
            direction,
            designs: true,
        });
    }
    let names = crate::constraint::metric_names();
    let Some(&c) = names.iter().find(|n| **n == name) else {
        let hint = if design_cols.iter().any(|c| c == name) {
            " (a designs.csv column: it needs an [uncertain] table)"
        } else {
            ""
        };
        return Err(cx.err(
            l,
            format!(
                "{key} = \"{name}\": not a numeric cases.csv column{hint}; allowed are {}",
                names.join(", ")
            ),
        ));
    };
    if let Some(why) = crate::maps_spec::unfilled_column(c, plan.linear, plan.speed_range.is_some())
    {
        return Err(cx.err(
            l,
            format!("{key} = \"{name}\": {why}; the objective would be NaN in every case"),
        ));
    }
    Ok(Objective {
        column: c.to_string(),
        direction,
        designs: false,
    })
}

/// The numeric `designs.csv` columns an objective may name (every column after the axes).
pub(crate) fn design_columns(plan: &Plan) -> Vec<String> {
    crate::designs::header(plan)
        .into_iter()
        .skip(1 + plan.axes.len())
        .collect()
}

/// The `[[optimize.variable]]`s: at least one, each a numeric parameter of the table, once,
/// not in `[base]` or `[uncertain]`, with finite min < max (and min > 0 with log).
fn variables(cx: &Ctx, plan: &Plan, r: &RawOptimize, line: usize) -> Result<Vec<Variable>, Error> {
    if r.variable.is_empty() {
        return Err(cx.err(
            line,
            "needs at least one [[optimize.variable]] (param, min, max, optional log)".into(),
        ));
    }
    if r.variable.len() > MAX_VARIABLES {
        return Err(cx.err(
            line,
            format!("{} variables: at most {MAX_VARIABLES}", r.variable.len()),
        ));
    }
    let mut out: Vec<Variable> = Vec::new();
    for v in &r.variable {
        let vl = cx.line(v);
        let rv = v.get_ref();
        let name = rv.param.get_ref();
        let what = format!("variable param = \"{name}\"");
        let Some(spec) = params::spec(name) else {
            return Err(cx.err(
                vl,
                format!(
                    "{what}: unknown parameter; known are {}",
                    params::known_names()
                ),
            ));
        };
        if !matches!(spec.kind, Kind::Number | Kind::Whole) {
            return Err(cx.err(
                vl,
                format!(
                    "{what}: takes words or a material, not a range: only number and whole-number parameters can be optimised (set it in [base], or run one optimisation per value)"
                ),
            ));
        }
        if out.iter().any(|o| o.param == spec.name) {
            return Err(cx.err(vl, format!("{what}: given twice; give it once")));
        }
        if let Some((_, bl)) = plan.base_keys.iter().find(|(k, _)| *k == spec.name) {
            return Err(cx.err(
                vl,
                format!("{what}: also set in [base] (line {bl}); set it in one place"),
            ));
        }
        if let Some(u) = plan.uncertain.as_ref()
            && u.params.iter().any(|p| p.param == spec.name)
        {
            return Err(cx.err(
                vl,
                format!(
                    "{what}: also drawn by [uncertain]: a candidate's value is the nominal the draws spread around, so the draws would replace it; tolerance another parameter"
                ),
            ));
        }
        if !(rv.min.is_finite() && rv.max.is_finite() && rv.min < rv.max) {
            return Err(cx.err(
                vl,
                format!(
                    "{what}: needs finite min < max (min = {}, max = {})",
                    rv.min, rv.max
                ),
            ));
        }
        if rv.log && rv.min <= 0.0 {
            return Err(cx.err(
                vl,
                format!("{what}: log = true needs min > 0 (min = {})", rv.min),
            ));
        }
        let whole = spec.kind == Kind::Whole;
        if whole && rv.min.ceil() > rv.max.floor() {
            return Err(cx.err(
                vl,
                format!(
                    "{what}: a whole-number parameter and no whole number lies in [{}, {}]",
                    rv.min, rv.max
                ),
            ));
        }
        out.push(Variable {
            param: spec.name,
            min: rv.min,
            max: rv.max,
            log: rv.log,
            whole,
            line: vl,
        });
    }
    Ok(out)
}

/// Every corner of the box (2^n, n <= [`MAX_VARIABLES`]) and its centre resolve to a valid
/// case of the sweep (with `[uncertain]`, sample 0 of it), so a bound the model rejects is
/// refused before anything runs, naming the variables at that corner.
fn check_corners(cx: &Ctx, plan: &Plan, o: &Optimize) -> Result<(), Error> {
    let n = o.variables.len();
    let mut points: Vec<Vec<f64>> = vec![vec![0.5; n]];
    points.extend((0..1u32 << n).map(|c| (0..n).map(|j| ((c >> j) & 1) as f64).collect()));
    for u in points {
        let values = o.values(&u);
        let cand = o
            .candidate_plan(plan, &values)
            .map_err(|m| cx.err(o.line, m))?;
        if let Err(e) = crate::engine::resolve_case(&cand, 0) {
            let at = o
                .variables
                .iter()
                .zip(&values)
                .map(|(v, x)| format!("{} = {}", v.param, params::short(*x)))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(cx.err(
                o.line,
                format!("the box's point ({at}) is not a valid case: {e}; narrow the bounds"),
            ));
        }
    }
    Ok(())
}

/// Sets `name` to the number `x` in `p` (a whole-number parameter takes `x` rounded).
pub(crate) fn set_number(
    p: &mut model::case::CaseParams,
    name: &str,
    x: f64,
) -> Result<(), String> {
    let spec = params::spec(name).expect("checked by the parser");
    (spec.set)(p, Value::Num(x)).map_err(|m| format!("{name} = {}: {m}", params::short(x)))
}

//! `rotorsweep boundary --axis P --from A --to B --on C [case flags]`: the batched bisection
//! of [`sweep::refine::bisect`] on one line of one case's parameter: the brackets,
//! printed as the rows of `boundary_<axis>.csv` (docs/REFINE.md), nothing written.

use crate::cli::backend_args::BackendArgs;
use crate::cli::case_args::CaseArgs;
use model::case::params::{self, Value};
use model::error::Error;
use sweep::plan::Axis;
use sweep::refine::bisect::{self, Lines};
use sweep::refine::{self, Batches, Criterion, Point};

/// Flags of `boundary`.
#[derive(Debug, Clone, clap::Args)]
pub struct BoundaryArgs {
    /// The parameter along the line (a numeric case parameter, e.g. p_a_per_m).
    #[arg(long, value_name = "PARAM")]
    pub axis: String,
    /// First value of the line.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub from: f64,
    /// Last value of the line.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub to: f64,
    /// Criterion, repeatable: `outcome`, or `METRIC=THRESHOLD` on a numeric cases.csv column
    /// (e.g. max_current_a=8, max_re_eig_per_s=0).
    #[arg(long, value_name = "CRITERION", required = true)]
    pub on: Vec<String>,
    /// Level-0 points on the line (both ends included), 2 to 10000: neighbours whose classes
    /// differ are the brackets bisected.
    #[arg(long, value_name = "N", default_value_t = 9)]
    pub steps: u64,
    /// Log spacing of the level-0 points.
    #[arg(long)]
    pub log: bool,
    /// Relative bracket width to reach: |hi - lo| / min(|lo|, |hi|).
    #[arg(long, value_name = "X", default_value_t = refine::DEFAULT_REL_TOL)]
    pub rel_tol: f64,
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub backend: BackendArgs,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
}

/// Parses one `--on`: `outcome` or `METRIC=THRESHOLD`.
pub fn parse_on(s: &str) -> Result<Criterion, Error> {
    if s == "outcome" {
        return Ok(Criterion::Outcome);
    }
    let bad = |why: String| Error::Input(format!("--on {s}: {why}"));
    let Some((metric, t)) = s.split_once('=') else {
        return Err(bad(
            "allowed are outcome or METRIC=THRESHOLD (a numeric cases.csv column, e.g. max_current_a=8)".into(),
        ));
    };
    let threshold: f64 = t
        .trim()
        .parse()
        .map_err(|_| bad(format!("threshold {t:?} is not a number")))?;
    refine::threshold_criterion(metric.trim(), threshold, true, false).map_err(bad)
}

/// The line's axis, checked: a numeric parameter not also set by its own flag, finite ends
/// that differ and do not contain 0, 2 to 10000 steps, positive ends for `--log`.
fn line_axis(args: &BoundaryArgs) -> Result<(&'static params::ParamSpec, Axis), Error> {
    let spec = params::spec(&args.axis)
        .filter(|s| s.kind == params::Kind::Number)
        .ok_or_else(|| {
            Error::Input(format!(
                "--axis {}: not a real-valued case parameter; allowed are the parameters of `rotorsweep simulate --help` that take a number (e.g. p_a_per_m, d_as_per_m, force_n)",
                args.axis
            ))
        })?;
    if let Some(why) = spec.limit.discrete() {
        return Err(Error::Input(format!(
            "--axis {}",
            refine::not_bisectable(spec.name, &why)
        )));
    }
    if let Some((s, _)) = args.case.given.iter().find(|(s, _)| s.name == spec.name) {
        return Err(Error::Input(format!(
            "--axis {}: also set by its flag {}; give one of them",
            spec.name,
            params::flag_of(s.name).unwrap_or(s.name)
        )));
    }
    let (a, b) = (args.from, args.to);
    // numbers in messages in short form (Display wrote 1e-300 as 300 digits)
    let (sa, sb) = (params::short(a), params::short(b));
    if !(a.is_finite() && b.is_finite()) || a == b {
        return Err(Error::Input(format!(
            "--from {sa} --to {sb}: must be two different finite numbers"
        )));
    }
    if a.min(b) <= 0.0 && a.max(b) >= 0.0 {
        return Err(Error::Input(format!(
            "--from {sa} --to {sb}: the line must not contain 0 (--rel-tol is relative to |value|)"
        )));
    }
    if args.log && a.min(b) <= 0.0 {
        return Err(Error::Input(format!(
            "--log: needs positive --from and --to (got {sa}, {sb})"
        )));
    }
    if !(2..=10000).contains(&args.steps) {
        return Err(Error::Input(format!(
            "--steps {}: must be 2 to 10000 level-0 points",
            args.steps
        )));
    }
    if !(args.rel_tol.is_finite() && args.rel_tol > 0.0 && args.rel_tol < 1.0) {
        return Err(Error::Input(format!(
            "--rel-tol {}: must be a number in (0, 1), e.g. 1e-3",
            params::short(args.rel_tol)
        )));
    }
    let axis = Axis::Range {
        start: a,
        stop: b,
        steps: args.steps,
        log: args.log,
    };
    Ok((spec, axis))
}

/// The refusal of level-0 point `k` (value `x`) of the line, whose case failed with `e`: it
/// names the end the user gave (`--from` when the first point fails, else `--to`, the end the
/// line ran too far towards), not a flag of the axis parameter that was never given (issue
/// 22: `--axis p_a_per_m --to 2e9` blamed `--p = 1.000002e9`).
fn blame_end(args: &BoundaryArgs, spec: &params::ParamSpec, k: u64, x: Value, e: Error) -> Error {
    let on_axis = matches!(&e, Error::Param { name, .. } if *name == spec.name);
    let detail = match e {
        Error::Param {
            name,
            value,
            allowed,
        } if on_axis => format!("{name} = {value}: must be {allowed}"),
        other => crate::cli::case_args::name_flags(other).to_string(),
    };
    let (from, to) = (params::short(args.from), params::short(args.to));
    // the point's value, unless the message already starts with it
    let here = if on_axis {
        String::new()
    } else {
        let v = x.num().map_or_else(|| spec.text(x), params::short);
        format!(" ({} = {v})", spec.name)
    };
    Error::Input(if k == 0 {
        format!("--from {from}: the line's first point{here}: {detail}")
    } else {
        format!(
            "--to {to}: level-0 point {} of {}{here} of the line from --from {from}: {detail}; end the line before it",
            k + 1,
            args.steps
        )
    })
}

/// Runs `boundary`.
pub fn run(args: &BoundaryArgs) -> Result<(), Error> {
    let base = args.case.params()?;
    let (spec, axis) = line_axis(args)?;
    // an axis this case would ignore (`--l-coil` without `--v-dc > 0`) is refused like its flag
    if let Some(e) = spec.needs.and_then(|n| n.refuse_flag(spec, &base)) {
        return Err(Error::Input(format!("--axis {}: {e}", spec.name)));
    }
    let on = args
        .on
        .iter()
        .map(|s| parse_on(s))
        .collect::<Result<Vec<_>, _>>()?;
    let levels = bisect::levels_for(&axis, args.rel_tol).ok_or_else(|| {
        Error::Input(format!(
            "--rel-tol {}: {} steps would need more than u32 finest-grid indices; raise --rel-tol",
            params::short(args.rel_tol),
            args.steps
        ))
    })?;
    let linear = on.iter().any(|c| {
        model::analysis::linear::LINEAR_NAMES.contains(&c.name()) && c.name() != "outcome"
    });
    let mut l = Lines {
        on,
        n0: args.steps,
        levels,
        axis,
        rel_tol: args.rel_tol,
        lines: 1,
        budget: 0,
    };
    l.budget = l.max_cases();
    let fine = l.fine_axis();
    let resolve = |pt: Point| {
        let mut p = base.clone();
        let v = fine.value(pt.i as u64);
        (spec.set)(&mut p, v).map_err(|m| {
            let allowed = m.rsplit("must be ").next().unwrap_or(&m).to_string();
            Error::param(spec.name, spec.text(v), allowed)
        })?;
        let c = model::analysis::controls::resolve_to_run(&p)?;
        Ok((p, c))
    };
    // a bad case at a level-0 point is refused before any case runs, blaming the end given
    let big = 1u64 << levels;
    for k in 0..args.steps {
        let i = (k * big) as u32;
        if let Err(e) = resolve(Point { slice: 0, i, j: 0 }) {
            return Err(blame_end(args, spec, k, fine.value(i as u64), e));
        }
    }
    let extra = |_: Point| Vec::new();
    let chosen = args.backend.open("cpu", args.quiet)?;
    let threads = chosen.backend.info().threads;
    let mut b = Batches::in_memory(threads, linear, &resolve, &extra)?;
    let run = bisect::bisect_lines(
        &l,
        0..1,
        &mut b,
        refine::Pass {
            backend: chosen.backend.as_ref(),
            chunk: 16384,
            quiet: args.quiet,
        },
    )?;
    let mut out = bisect::boundary_header(spec.name);
    out.push('\n');
    out.push_str(&bisect::boundary_rows(
        &l,
        &run,
        &b.done,
        &|_| String::new(),
        &|x| spec.text(Value::Num(x)),
    ));
    print!("{out}");
    if !args.quiet {
        let converged = run.brackets.iter().filter(|k| k.converged).count();
        eprintln!(
            "{}: {} brackets ({converged} converged to rel_tol {}) from {} cases in {} batches{}",
            spec.name,
            run.brackets.len(),
            model::util::sig(args.rel_tol),
            b.next_id,
            run.batches.len(),
            if run.brackets.is_empty() {
                "; no boundary: every level-0 point agrees (more --steps, or another range)"
            } else {
                ""
            }
        );
    }
    Ok(())
}

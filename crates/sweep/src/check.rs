//! `sweep --check`: the GPU results of a finished sweep against the f64 CPU reference, case by
//! case, with the agreement bar of docs/VALIDATION.md.
//!
//! f32 bar: for every case stable or unsettled on both paths, the metrics with a bar in the
//! metric table ([`model::metrics::MetricSpec::check_abs`]: `peak_x_a_m`, `peak_orbit_a_m`,
//! `peak_orbit_b_m`, `final_orbit_a_m`, `final_orbit_b_m`, `max_current_a` and the losses of
//! MODEL.md §12: `hysteresis_loss_w`, `copper_loss_w`, `drag_torque_nm`,
//! `self_discharge_pct_per_h`, `cross_force_n`) agree within 2e-3 relative or their absolute
//! bar (2e-8 m / 2e-4 A; 2e-3 W, 1e-6 N m, 1e-4 %/h, 2e-2 N); outcomes agree except for cases whose largest
//! axis displacement comes within 2% of the clearance or whose settling time lies within 2% of
//! the unsettled threshold. f64 bar: 1e-9 relative, outcomes identical.
//!
//! Backup cases (MODEL.md §11, [`contact_rows`]) add rows for the six contact metrics, judged
//! when both paths give the same outcome. f64: 1e-4 relative (or 1e-12 absolute), for contact
//! amplifies the 1-ulp differences of the f64 kernel's own `exp`, `tanh` and `atan2`: a grazing
//! impact stretches a small difference in the approach into a larger one in the rebound
//! (measured on a 3 x 3 failure sweep at 18,000 rpm: worst 8.4e-6, counts identical). f32:
//! the trajectory is not followed through the impacts at all (a failure case's bouncing is
//! sensitive to its start, MODEL.md §11, and f32 starts it off by 1e-7 relative), so only the
//! run averages are judged: `contact_fraction` within 0.03 and `spin_loss_fraction` within
//! 1e-3 absolute (measured worst 0.012 and 1.7e-4), and `whirl_ratio` within 5e-2 relative on
//! cases that both end in pole touchdown (the friction whirl: measured worst 1.3e-2); the
//! peaks (`peak_contact_force_n`, `max_penetration_m`, off by up to 2x on bouncing cases), a
//! bouncing case's `whirl_ratio` and `final_contact_fraction` are written, not judged. A
//! `contact`/`touchdown` mismatch is excused in f32 when the touchdown came in the last 10% of
//! the run (the other path may have touched down just after its end).

use crate::engine::resolve_case;
use crate::plan::Plan;
use gpu::Precision;
use model::backend::{Backend, CpuBackend};
use model::error::Error;
use model::metrics::{CHECKED_NAMES, METRICS, Metrics, N_CHECKED, Outcome};
use model::output::AtomicFile;
use model::util::fmt_f64;
use std::io::Write;
use std::ops::Range;
use std::path::Path;

/// The compared metrics: those with an f32 bar in the metric table
/// ([`model::metrics::MetricSpec::check_abs`]), in table order.
pub const COMPARED: [&str; N_CHECKED] = CHECKED_NAMES;

/// One disagreement measure.
#[derive(Debug, Clone)]
pub struct Row {
    /// Case index.
    pub case_id: u64,
    /// Metric name, or `outcome`.
    pub metric: &'static str,
    /// GPU value.
    pub gpu: String,
    /// CPU value.
    pub cpu: String,
    /// Relative difference (NaN for outcomes).
    pub rel: f64,
    /// Whether this row breaks the bar.
    pub fails: bool,
}

/// Relative difference |a - b| / max(|a|, |b|) (0 when equal).
pub fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// Compares one case.
pub fn compare(
    case_id: u64,
    case: &model::case::Case,
    gpu: &Metrics,
    cpu: &Metrics,
    p: Precision,
) -> Vec<Row> {
    let mut rows = Vec::new();
    // a touchdown mismatch is excused only on a knife edge: both paths came within 2 % of
    // the retainer (a CPU touchdown alone always reaches it, so the CPU's peak proves nothing)
    let near = |m: &Metrics| {
        m.peak_x_a_m.max(m.peak_orbit_a_m).max(m.peak_orbit_b_m) > 0.98 * case.clearance_m
    };
    let near_clearance = near(cpu) && near(gpu);
    let thr = case.unsettled_threshold_s();
    let near_settle = (cpu.settling_time_s - thr).abs() <= 0.02 * thr.abs();
    let late_touchdown = case.backup.on && {
        let pair = [gpu.outcome, cpu.outcome];
        let td = if gpu.outcome == Outcome::Touchdown {
            gpu
        } else {
            cpu
        };
        pair.contains(&Outcome::Touchdown)
            && pair.contains(&Outcome::Contact)
            && td.steps as f64 >= 0.9 * case.n_steps as f64
    };
    let outcome_ok = gpu.outcome == cpu.outcome
        || (p == Precision::F32 && (near_clearance || near_settle || late_touchdown));
    rows.push(Row {
        case_id,
        metric: "outcome",
        gpu: gpu.outcome.name().into(),
        cpu: cpu.outcome.name().into(),
        rel: f64::NAN,
        fails: !outcome_ok,
    });
    let both_ok = |o: Outcome| matches!(o, Outcome::Stable | Outcome::Unsettled);
    for (m, abs) in METRICS.iter().filter_map(|m| Some((m, m.check_abs?))) {
        let (g, c) = (m.number(gpu), m.number(cpu));
        let r = rel(g, c);
        let judged = both_ok(gpu.outcome) && both_ok(cpu.outcome);
        let fails = judged
            && match p {
                Precision::F64 => r.is_nan() || r > 1e-9,
                Precision::F32 => {
                    let within = r <= 2e-3 || (g - c).abs() <= abs;
                    !within
                }
            };
        rows.push(Row {
            case_id,
            metric: m.name,
            gpu: fmt_f64(g),
            cpu: fmt_f64(c),
            rel: r,
            fails,
        });
    }
    if case.backup.on {
        rows.extend(contact_rows(case_id, gpu, cpu, p));
    }
    rows
}

/// The f32 bar of a contact metric (module doc): `(name, absolute, relative)`; `None`: not
/// judged in f32.
fn f32_contact_bar(name: &str, touchdown: bool) -> Option<(f64, f64)> {
    match name {
        "contact_fraction" => Some((0.03, 0.0)),
        "spin_loss_fraction" => Some((1e-3, 0.0)),
        "whirl_ratio" if touchdown => Some((0.0, 5e-2)),
        _ => None,
    }
}

/// The rows of the six contact metrics of a backup case (MODEL.md §11), judged when both paths
/// give the same outcome, with the bars of the module doc.
fn contact_rows(case_id: u64, gpu: &Metrics, cpu: &Metrics, p: Precision) -> Vec<Row> {
    let same = gpu.outcome == cpu.outcome;
    let touchdown = same && cpu.outcome == Outcome::Touchdown;
    let pairs: [(&'static str, f64, f64); 6] = [
        (
            "contact_fraction",
            gpu.contact_fraction,
            cpu.contact_fraction,
        ),
        (
            "peak_contact_force_n",
            gpu.peak_contact_force_n,
            cpu.peak_contact_force_n,
        ),
        (
            "max_penetration_m",
            gpu.max_penetration_m,
            cpu.max_penetration_m,
        ),
        ("whirl_ratio", gpu.whirl_ratio, cpu.whirl_ratio),
        (
            "spin_loss_fraction",
            gpu.spin_loss_fraction,
            cpu.spin_loss_fraction,
        ),
        (
            "final_contact_fraction",
            gpu.final_contact_fraction,
            cpu.final_contact_fraction,
        ),
    ];
    pairs
        .into_iter()
        .map(|(metric, g, c)| {
            let r = rel(g, c);
            let both_nan = g.is_nan() && c.is_nan();
            let fails = same
                && !both_nan
                && match p {
                    Precision::F64 => !(r <= 1e-4 || (g - c).abs() <= 1e-12),
                    Precision::F32 => match f32_contact_bar(metric, touchdown) {
                        Some((abs, relb)) => !((g - c).abs() <= abs || r <= relb),
                        None => false,
                    },
                };
            Row {
                case_id,
                metric,
                gpu: fmt_f64(g),
                cpu: fmt_f64(c),
                rel: r,
                fails,
            }
        })
        .collect()
}

/// Runs the cases `range` of `plan` on `gpu` and on the CPU reference and compares them;
/// writes `check.csv` in `out`; returns (rows compared, failures, the worst rows).
pub(crate) fn run_check(
    plan: &Plan,
    range: Range<u64>,
    gpu: &dyn Backend,
    precision: Precision,
    threads: usize,
    out: &Path,
) -> Result<(usize, usize, Vec<Row>), Error> {
    let resolve = |i: u64| resolve_case(plan, i).map(|(_, c)| c);
    check_cases(range, &resolve, gpu, precision, threads, out)
}

/// [`run_check`] of the cases `resolve(i)`, i in `range` (an optimisation's cases, which no
/// plan index names).
pub(crate) fn check_cases(
    range: Range<u64>,
    resolve: &dyn Fn(u64) -> Result<model::case::Case, Error>,
    gpu: &dyn Backend,
    precision: Precision,
    threads: usize,
    out: &Path,
) -> Result<(usize, usize, Vec<Row>), Error> {
    let cpu = CpuBackend::new(threads)?;
    let path = out.join("check.csv");
    let mut f = AtomicFile::create(&path)?;
    let io = |e| Error::io(&path, e);
    writeln!(f.writer(), "case_id,metric,gpu,cpu,rel_diff,fails").map_err(io)?;
    let (mut n, mut failures) = (0usize, 0usize);
    let mut worst: Vec<Row> = Vec::new();
    let chunk = 4096u64;
    let mut start = range.start;
    while start < range.end {
        let end = (start + chunk).min(range.end);
        let cases: Vec<model::case::Case> = (start..end).map(resolve).collect::<Result<_, _>>()?;
        let g = gpu.run(&cases, &|_| {})?;
        let c = cpu.run(&cases, &|_| {})?;
        for (k, case) in cases.iter().enumerate() {
            for row in compare(start + k as u64, case, &g[k], &c[k], precision) {
                writeln!(
                    f.writer(),
                    "{},{},{},{},{},{}",
                    row.case_id,
                    row.metric,
                    row.gpu,
                    row.cpu,
                    fmt_f64(row.rel),
                    row.fails
                )
                .map_err(io)?;
                n += 1;
                failures += row.fails as usize;
                if row.fails || row.rel.is_finite() {
                    worst.push(row);
                }
            }
        }
        worst.sort_by(|a, b| b.fails.cmp(&a.fails).then(b.rel.total_cmp(&a.rel)));
        worst.truncate(5);
        start = end;
    }
    f.commit()?;
    Ok((n, failures, worst))
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::case::{CaseParams, Scenario};

    /// `--check` (f32) excuses an outcome mismatch at the retainer only when both paths came
    /// within 2 % of the clearance: a CPU touchdown against an f32 run that stayed at half the
    /// clearance is a failure (it once passed, because a CPU touchdown always reaches it).
    #[test]
    fn touchdown_mismatch_is_excused_only_on_a_knife_edge() {
        let mut p = CaseParams::new(Scenario::Step);
        p.p_a_per_m = 1000.0;
        p.t_end_s = Some(0.05);
        let case = p.resolve().unwrap();
        let (cpu, _) = model::cpu::run_case(&case);
        assert_eq!(cpu.outcome, Outcome::Touchdown);
        let mut far = cpu;
        far.outcome = Outcome::Unsettled;
        far.peak_x_a_m = 0.5 * case.clearance_m;
        far.peak_orbit_a_m = far.peak_x_a_m;
        far.peak_orbit_b_m = far.peak_x_a_m;
        let mut edge = far;
        edge.peak_x_a_m = 0.99 * case.clearance_m;
        let fails = |g: &Metrics| compare(0, &case, g, &cpu, Precision::F32)[0].fails;
        println!(
            "cpu touchdown; gpu unsettled at 0.5 clearance: fails {}; at 0.99 clearance: fails {}",
            fails(&far),
            fails(&edge)
        );
        assert!(fails(&far), "a far miss must fail");
        assert!(!fails(&edge), "a knife edge is excused in f32");
    }

    /// The contact rows of a backup case (module doc): in f32 a peak force off by 2x is written,
    /// not judged, a contact fraction off by 0.05 fails; in f64 both fail; a contact/touchdown
    /// mismatch is excused in f32 only when the touchdown came in the last 10% of the run.
    #[test]
    fn contact_rows_follow_their_bars() {
        let mut p = CaseParams::new(Scenario::Failure);
        p.t_end_s = Some(0.06);
        let case = p.resolve().unwrap();
        let (cpu, _) = model::cpu::run_case(&case);
        let mut cpu = cpu;
        cpu.contact_fraction = 0.2;
        cpu.peak_contact_force_n = 5000.0;
        cpu.outcome = Outcome::Contact;
        let row = |g: &Metrics, p: Precision, name: &str| {
            compare(0, &case, g, &cpu, p)
                .into_iter()
                .find(|r| r.metric == name)
                .unwrap()
                .fails
        };
        let mut g = cpu;
        g.peak_contact_force_n = 10000.0;
        let (f32_peak, f64_peak) = (
            row(&g, Precision::F32, "peak_contact_force_n"),
            row(&g, Precision::F64, "peak_contact_force_n"),
        );
        g.contact_fraction = 0.25;
        let f32_frac = row(&g, Precision::F32, "contact_fraction");
        println!(
            "peak 2x: f32 fails {f32_peak}, f64 fails {f64_peak}; fraction +0.05: f32 fails {f32_frac}"
        );
        assert!(!f32_peak && f64_peak && f32_frac);
        let mut td = cpu;
        td.outcome = Outcome::Touchdown;
        td.steps = (0.95 * case.n_steps as f64) as u32;
        let late = row(&td, Precision::F32, "outcome");
        td.steps = case.n_steps / 2;
        let early = row(&td, Precision::F32, "outcome");
        println!("touchdown at 95% of the run: fails {late}; at 50%: fails {early}");
        assert!(!late && early);
    }
}

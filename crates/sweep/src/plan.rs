//! A validated sweep: the base case, the axes and how they combine ([`Plan`]). Cases are
//! generated on demand from their index ([`Plan::case_params`]), so no list of cases is ever
//! held in memory.
//!
//! - `grid`: the cartesian product of the axes, the LAST axis varying fastest.
//! - `zip`: case k takes value k of every axis (all axes the same length).
//! - `lhs`: Latin hypercube of `n` cases: each axis's interval is cut into n equal strata
//!   (in log space for `log = true`), case k takes stratum `perm_axis(k)` with a uniform
//!   jitter inside it. The permutation is a keyed Feistel bijection on [0, n) (cycle-walking),
//!   so it too is computed from k alone. A `values` axis maps the stratum onto its list.
//!
//! Range points: point k of `steps` is `start + k (stop - start) / (steps - 1)`, computed in
//! decimal from the numbers as written when that decimal terminates (so 0.5..0.95 in 10 steps
//! gives 0.8, which prints as 0.8, not 0.7999999999999999), else by binary interpolation
//! (thirds, 31sts: no short decimal exists); both ends exactly. Log ranges are geometric in
//! binary.
//!
//! Random axes (`random = { min, max, n, seed }`) take value k = the k-th draw of
//! `SplitMix64::new(seed)`, uniform in [min, max): computed directly from k.

use crate::constraint::Constraint;
use crate::uncertain::{Uncertain, mix, permute};
use model::case::params::{Value, set_param};
use model::case::{CaseParams, Scenario};
use model::util::SplitMix64;
use std::path::PathBuf;

/// SplitMix64's increment: the k-th draw of `SplitMix64::new(s)` is the first of
/// `SplitMix64::new(s + k*GAMMA)`.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// How an axis lists its values.
#[derive(Debug, Clone, PartialEq)]
pub enum Axis {
    /// `steps` points from `start` to `stop`, both included; log spacing when `log`.
    Range {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of points (for lhs: unused, 0).
        steps: u64,
        /// Log spacing.
        log: bool,
    },
    /// An explicit list.
    Values(Vec<Value>),
    /// `n` uniform draws in [min, max) from SplitMix64(seed).
    Random {
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
        /// Number of draws.
        n: u64,
        /// Seed.
        seed: u64,
    },
}

impl Axis {
    /// Number of values (grid and zip).
    pub fn len(&self) -> u64 {
        match self {
            Axis::Range { steps, .. } => *steps,
            Axis::Values(v) => v.len() as u64,
            Axis::Random { n, .. } => *n,
        }
    }

    /// Whether the axis has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `k` (0 <= k < len).
    pub fn value(&self, k: u64) -> Value {
        match self {
            Axis::Range {
                start,
                stop,
                steps,
                log,
            } => {
                if k + 1 >= *steps {
                    return Value::Num(if *steps <= 1 { *start } else { *stop });
                }
                if k == 0 {
                    // exp(ln(start)) is not always start (1e-8 came out 9.999999999999982e-9,
                    // below a range's lower end): both ends are the written numbers.
                    return Value::Num(*start);
                }
                let t = k as f64 / (*steps - 1) as f64;
                let x = lerp(*start, *stop, t, *log);
                if *log {
                    return Value::Num(x);
                }
                Value::Num(decimal_grid_point(*start, *stop, k, *steps - 1).unwrap_or(x))
            }
            Axis::Values(v) => v[k as usize],
            Axis::Random { min, max, seed, .. } => {
                let mut g = SplitMix64::new(seed.wrapping_add(k.wrapping_mul(GAMMA)));
                Value::Num(g.uniform(*min, *max))
            }
        }
    }

    /// The value at fraction `t` in [0, 1) of the axis (Latin hypercube).
    pub(crate) fn at_fraction(&self, t: f64) -> Value {
        match self {
            Axis::Range {
                start, stop, log, ..
            } => Value::Num(lerp(*start, *stop, t, *log)),
            Axis::Values(v) => {
                let j = ((t * v.len() as f64) as usize).min(v.len() - 1);
                v[j]
            }
            Axis::Random { .. } => unreachable!("random axes are refused with lhs"),
        }
    }
}

/// A decimal number `m * 10^e`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Decimal {
    m: i128,
    e: i32,
}

impl Decimal {
    /// The shortest decimal that reads back as `x` (what a person wrote, for a number written
    /// in a sweep file).
    fn of(x: f64) -> Option<Decimal> {
        if !x.is_finite() {
            return None;
        }
        let s = format!("{x:e}"); // d.ddde±x, shortest round trip
        let (mant, exp) = s.split_once('e')?;
        let exp: i32 = exp.parse().ok()?;
        let frac = mant.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
        let m: i128 = mant.replace('.', "").parse().ok()?;
        Some(Decimal { m, e: exp - frac })
    }

    /// The mantissa at exponent `e <= self.e`.
    fn at(self, e: i32) -> Option<i128> {
        10i128
            .checked_pow((self.e - e) as u32)
            .and_then(|p| self.m.checked_mul(p))
    }
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.abs()
}

/// Point `k` of `n + 1` evenly spaced points from `start` to `stop`, computed in decimal from
/// the numbers as written: `start + k (stop - start) / n`. When that is a terminating decimal
/// (e.g. 0.8 for 0.5..0.95 in 10 steps) it is returned correctly rounded, so it prints as that
/// decimal (not 0.7999999999999999); otherwise (e.g. thirds) `None`, and the caller keeps the
/// binary interpolation.
fn decimal_grid_point(start: f64, stop: f64, k: u64, n: u64) -> Option<f64> {
    let (a, b) = (Decimal::of(start)?, Decimal::of(stop)?);
    let e = a.e.min(b.e);
    let (sa, sb) = (a.at(e)?, b.at(e)?);
    let (k, n) = (k as i128, n as i128);
    let num = sa
        .checked_mul(n)?
        .checked_add(k.checked_mul(sb.checked_sub(sa)?)?)?;
    let g = gcd(num, n).max(1);
    let (mut num, mut den) = (num / g, n / g);
    let (mut twos, mut fives) = (0u32, 0u32);
    while den % 2 == 0 {
        den /= 2;
        twos += 1;
    }
    while den % 5 == 0 {
        den /= 5;
        fives += 1;
    }
    if den != 1 {
        return None;
    }
    let j = twos.max(fives);
    num = num
        .checked_mul(2i128.checked_pow(j - twos)?)?
        .checked_mul(5i128.checked_pow(j - fives)?)?;
    format!("{num}e{}", e - j as i32).parse().ok()
}

/// The point at fraction `t` from `a` to `b`: on a straight line, or with `log` on a
/// logarithmic one (`exp` of the straight line from `ln a` to `ln b`).
pub(crate) fn lerp(a: f64, b: f64, t: f64, log: bool) -> f64 {
    if log {
        (a.ln() + (b.ln() - a.ln()) * t).exp()
    } else {
        a + (b - a) * t
    }
}

/// How axes combine into cases.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// Cartesian product, last axis fastest.
    Grid,
    /// Value k of every axis.
    Zip,
    /// Latin hypercube of `n` cases.
    Lhs {
        /// Number of cases.
        n: u64,
        /// Seed.
        seed: u64,
    },
}

impl Combine {
    /// `grid`, `zip` or `lhs`.
    pub fn name(self) -> &'static str {
        match self {
            Combine::Grid => "grid",
            Combine::Zip => "zip",
            Combine::Lhs { .. } => "lhs",
        }
    }
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanAxis {
    /// Parameter name.
    pub param: &'static str,
    /// Its values.
    pub axis: Axis,
    /// Line of its `[[axis]]` table in the sweep file (1-based; 0 unknown).
    pub line: usize,
}

/// A validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The sweep file.
    pub path: PathBuf,
    /// Sweep name (default output folder `results/<name>/`).
    pub name: String,
    /// The sweep file's `description` (free text; the pictures' titles), if any.
    pub description: Option<String>,
    /// Scenario of every case.
    pub scenario: Scenario,
    /// The base case: MODEL.md defaults with `[base]` applied.
    pub base: CaseParams,
    /// `[base]` keys with their lines, for error messages.
    pub base_keys: Vec<(&'static str, usize)>,
    /// Axes, in file order.
    pub axes: Vec<PlanAxis>,
    /// How the axes combine.
    pub combine: Combine,
    /// Stability maps: pairs of axis indices (grid only).
    pub maps: Vec<(usize, usize)>,
    /// Scatter pictures of the cases (`maps` pairs of a zip or lhs sweep, or naming an
    /// `[uncertain]` parameter): pairs of parameter names.
    pub scatters: Vec<(&'static str, &'static str)>,
    /// The pictures: every map's shading and panels, and the line plots.
    pub pictures: crate::pictures::Pictures,
    /// Number of cases.
    pub n_cases: u64,
    /// Whether rows carry the linear-analysis columns (else they hold NaN and `-`).
    pub linear: bool,
    /// The linear analysis over a speed range (`linear_speed_range`): fills the `worst_*`
    /// columns; None leaves them NaN and `-`.
    pub speed_range: Option<model::analysis::linear::SpeedRange>,
    /// The tolerance study (`[uncertain]`): samples per design point; None: one case per
    /// design point.
    pub uncertain: Option<Uncertain>,
    /// `[[constraint]]` tables: what a feasible case satisfies.
    pub constraints: Vec<Constraint>,
    /// The files beside `cases.csv`: the sweep file's `format`, or `--format` (issue 29).
    pub format: crate::folder::OutputFormats,
}

impl Plan {
    /// Cases per design point: the `[uncertain]` samples, else 1.
    pub fn samples_per_design(&self) -> u64 {
        self.uncertain.as_ref().map_or(1, |u| u.samples)
    }

    /// Number of design points (combinations of the axes).
    pub fn n_designs(&self) -> u64 {
        self.n_cases / self.samples_per_design()
    }

    /// The design point and sample of case `i`: (i div S, i mod S).
    pub(crate) fn design_sample(&self, i: u64) -> (u64, u64) {
        let s = self.samples_per_design();
        (i / s, i % s)
    }

    /// The index of axis `a`'s value in case `i` (grid and zip).
    pub fn axis_index(&self, i: u64, a: usize) -> u64 {
        let i = self.design_sample(i).0;
        match self.combine {
            Combine::Zip => i,
            Combine::Grid => {
                let stride: u64 = self.axes[a + 1..].iter().map(|x| x.axis.len()).product();
                (i / stride) % self.axes[a].axis.len()
            }
            Combine::Lhs { .. } => unreachable!("lhs cases have no axis index"),
        }
    }

    /// The value of axis `a` in case `i` (the design point's value).
    pub(crate) fn axis_value(&self, i: u64, a: usize) -> Value {
        match self.combine {
            Combine::Grid | Combine::Zip => self.axes[a].axis.value(self.axis_index(i, a)),
            Combine::Lhs { n, seed } => {
                let i = self.design_sample(i).0;
                let key = mix(seed ^ mix(a as u64 + 1));
                let stratum = permute(i, n, key);
                let u = (mix(key ^ mix(i.wrapping_add(GAMMA))) >> 11) as f64 / (1u64 << 53) as f64;
                self.axes[a]
                    .axis
                    .at_fraction((stratum as f64 + u) / n as f64)
            }
        }
    }

    /// The parameters of case `i` (0 <= i < n_cases): the design point's, then the
    /// `[uncertain]` draws of its sample around the design's resolved values. An error names
    /// the axis (index `a`) or the uncertain parameter (index `axes.len() + j`) that could not
    /// be set and why.
    pub fn case_params(&self, i: u64) -> Result<CaseParams, (usize, String)> {
        let mut p = self.base.clone();
        for a in 0..self.axes.len() {
            set_param(&mut p, self.axes[a].param, self.axis_value(i, a)).map_err(|e| (a, e))?;
        }
        if let Some(u) = &self.uncertain {
            let n = self.axes.len();
            let design = p
                .resolve()
                .map_err(|e| (usize::MAX, format!("the design point: {e}")))?;
            let s = self.design_sample(i).1;
            let nominal: Vec<Value> = u
                .params
                .iter()
                .map(|up| {
                    let spec = model::case::params::spec(up.param).expect("checked by the parser");
                    (spec.get)(&p, &design)
                })
                .collect();
            for (j, up) in u.params.iter().enumerate() {
                set_param(&mut p, up.param, u.value(j, s, nominal[j])).map_err(|e| (n + j, e))?;
            }
        }
        Ok(p)
    }

    /// The `[uncertain]` parameter (its index) whose draw alone makes case `i` invalid while
    /// its design point resolves: a rule between a drawn and a fixed parameter is the draw's
    /// fault. `None` when the design point itself fails, or no single draw does.
    pub(crate) fn culprit_draw(&self, i: u64) -> Option<usize> {
        let u = self.uncertain.as_ref()?;
        let mut p = self.base.clone();
        for a in 0..self.axes.len() {
            set_param(&mut p, self.axes[a].param, self.axis_value(i, a)).ok()?;
        }
        let design = p.resolve().ok()?;
        let s = self.design_sample(i).1;
        (0..u.params.len()).find(|&j| {
            let up = &u.params[j];
            let spec = model::case::params::spec(up.param).expect("checked by the parser");
            let mut q = p.clone();
            set_param(&mut q, up.param, u.value(j, s, (spec.get)(&p, &design))).is_err()
                || q.resolve().is_err()
        })
    }

    /// The axis sweeping `name`, if any.
    pub fn axis_of(&self, name: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.param == name)
    }
}

/// The parameters that a rule of [`CaseParams::resolve`] reads together with another one
/// (`i_sat_a >= i0_a`, `dt_s <= 2.785 tau_d_s`, `clearance_m <= g0_m` and its default from
/// `g0_m`, `t_end_s`, `t_step_s` and `delay_s` whole numbers of `dt_s`, `t_step_s < t_end_s`,
/// the ring hops of `n_cells` at `rpm` (its default from `beta` and `height_m`) per `dt_s`,
/// `2 pi sensor_cutoff_hz dt_s <= 2.5`). Every other parameter is checked by its own range
/// alone, so [`Plan::factored`] checks its values one by one. A rule added to `resolve` must
/// add its parameters here (the test `factored_check_finds_the_walks_first_bad_case`
/// compares with the walk over every case).
pub(crate) const CROSS_RULE: [&str; 14] = [
    "i0_a",
    "i_sat_a",
    "dt_s",
    "tau_d_s",
    "clearance_m",
    "g0_m",
    "t_end_s",
    "t_step_s",
    "beta",
    "height_m",
    "rpm",
    "n_cells",
    "delay_s",
    "sensor_cutoff_hz",
];

/// The most combinations of the [`CROSS_RULE`] axes that [`Plan::factored`] resolves.
pub(crate) const MAX_FACTORED: u64 = 1_000_000;

/// What [`Plan::factored`] found without resolving every case.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Factored {
    /// The first invalid case, if any (resolve it for the message).
    pub first_invalid: Option<u64>,
    /// The axes of [`CROSS_RULE`] parameters.
    cross: Vec<usize>,
    /// Steps of every combination of the `cross` axes (last fastest); empty when
    /// `first_invalid` is set.
    steps: Vec<u32>,
}

impl Plan {
    /// Checks a grid sweep without resolving every case (issue 22: a 10^4 x 10^4 `--dry-run`
    /// ran over 60 s): each value of an axis whose parameter is in no rule with another
    /// ([`CROSS_RULE`]) on its own, and every combination of the other axes' values (the
    /// rest at their first value), each in case order, so the first invalid case is the one
    /// the walk over every case finds. `None` for zip, lhs or `[uncertain]` sweeps, or more
    /// than [`MAX_FACTORED`] combinations: walk every case then.
    pub(crate) fn factored(&self) -> Option<Factored> {
        if self.combine != Combine::Grid || self.uncertain.is_some() {
            return None;
        }
        let n = self.axes.len();
        let len: Vec<u64> = self.axes.iter().map(|a| a.axis.len()).collect();
        let stride: Vec<u64> = (0..n).map(|a| len[a + 1..].iter().product()).collect();
        let (cross, free): (Vec<usize>, Vec<usize>) =
            (0..n).partition(|&a| CROSS_RULE.contains(&self.axes[a].param));
        let combos = cross
            .iter()
            .try_fold(1u64, |m, &a| m.checked_mul(len[a]))
            .filter(|&m| m <= MAX_FACTORED)?;
        let mut first: Option<u64> = None;
        let mut at_start = self.base.clone();
        for &a in &free {
            let spec = model::case::params::spec(self.axes[a].param).expect("a table entry");
            let bad = (0..len[a]).find(|&k| {
                let mut p = self.base.clone();
                set_param(&mut p, spec.name, self.axes[a].axis.value(k)).is_err()
                    || spec.check(&p).is_err()
            });
            if let Some(k) = bad {
                first = Some(first.map_or(k * stride[a], |f| f.min(k * stride[a])));
            }
            let _ = set_param(&mut at_start, spec.name, self.axes[a].axis.value(0));
        }
        let mut steps = Vec::with_capacity(combos as usize);
        let mut idx = vec![0u64; cross.len()];
        for _ in 0..combos {
            let i: u64 = cross.iter().zip(&idx).map(|(&a, &k)| k * stride[a]).sum();
            if first.is_some_and(|f| i > f) {
                break;
            }
            let mut p = at_start.clone();
            let set = cross.iter().zip(&idx).try_for_each(|(&a, &k)| {
                set_param(&mut p, self.axes[a].param, self.axes[a].axis.value(k))
            });
            match set.ok().and_then(|_| p.resolve().ok()) {
                Some(c) => steps.push(c.n_steps),
                None => {
                    first = Some(first.map_or(i, |f| f.min(i)));
                    break;
                }
            }
            // odometer, the last axis fastest: combinations in case order
            for (j, &a) in cross.iter().enumerate().rev() {
                idx[j] += 1;
                if idx[j] < len[a] {
                    break;
                }
                idx[j] = 0;
            }
        }
        if first.is_some() {
            steps.clear();
        }
        Some(Factored {
            first_invalid: first,
            cross,
            steps,
        })
    }
}

impl Factored {
    /// The case-steps of cases `range` of `plan` (valid: `first_invalid` is None).
    pub fn case_steps(&self, plan: &Plan, range: std::ops::Range<u64>) -> u64 {
        let per_combo = |i: u64| {
            let mut c = 0u64;
            for &a in &self.cross {
                c = c * plan.axes[a].axis.len() + plan.axis_index(i, a);
            }
            self.steps[c as usize] as u64
        };
        if range == (0..plan.n_cases) {
            // each combination of the cross axes stands for the same number of cases
            let each = plan.n_cases / self.steps.len().max(1) as u64;
            return self.steps.iter().map(|&s| s as u64 * each).sum();
        }
        range.map(per_combo).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The on-demand random axis value k is the k-th draw of SplitMix64(seed).
    #[test]
    fn random_axis_equals_sequential_draws() {
        let axis = Axis::Random {
            min: 1.0,
            max: 2.0,
            n: 50,
            seed: 7,
        };
        let mut g = SplitMix64::new(7);
        for k in 0..50 {
            let want = g.uniform(1.0, 2.0);
            assert_eq!(axis.value(k), Value::Num(want), "draw {k}");
        }
    }

    /// Range axes include both ends exactly; log spacing is geometric.
    #[test]
    fn range_ends_and_log_spacing() {
        let a = Axis::Range {
            start: 4000.0,
            stop: 24000.0,
            steps: 32,
            log: false,
        };
        assert_eq!(a.value(0), Value::Num(4000.0));
        assert_eq!(a.value(31), Value::Num(24000.0));
        let l = Axis::Range {
            start: 1.0,
            stop: 100.0,
            steps: 3,
            log: true,
        };
        let mid = l.value(1).num().unwrap();
        println!("log midpoint {mid} (expected 10)");
        assert!((mid - 10.0).abs() < 1e-12);
        assert_eq!(l.value(2), Value::Num(100.0));
        // Both ends of a log range are the written numbers, also where exp(ln(x)) != x
        // (1e-8 came out 9.999999999999982e-9, 100 as 100.00000000000004).
        for (start, stop) in [(1e-8, 1.0), (100.0, 0.001), (1e-7, 7.9e-4), (10000.0, 2.5)] {
            let l = Axis::Range {
                start,
                stop,
                steps: 3,
                log: true,
            };
            println!(
                "log range {start}..{stop}: ends {:?}, {:?}",
                l.value(0),
                l.value(2)
            );
            assert_eq!(l.value(0), Value::Num(start));
            assert_eq!(l.value(2), Value::Num(stop));
        }
    }

    /// Item 8 of issue 8: a range prints the decimals a person wrote (0.8, not
    /// 0.7999999999999999), and points with no short decimal keep the binary interpolation.
    #[test]
    fn range_points_are_the_written_decimals() {
        let beta = Axis::Range {
            start: 0.5,
            stop: 0.95,
            steps: 10,
            log: false,
        };
        let got: Vec<String> = (0..10)
            .map(|k| model::util::fmt_f64(beta.value(k).num().unwrap()))
            .collect();
        println!("beta 0.5..0.95 in 10: {got:?}");
        assert_eq!(
            got,
            [
                "0.5", "0.55", "0.6", "0.65", "0.7", "0.75", "0.8", "0.85", "0.9", "0.95"
            ]
        );
        let mut lerp_spelling = 0.5 + (0.95 - 0.5) * (6.0 / 9.0);
        println!("binary interpolation of point 6: {lerp_spelling:?}");
        assert_ne!(
            model::util::fmt_f64(lerp_spelling),
            "0.8",
            "the case this fixes"
        );
        let p = Axis::Range {
            start: 4000.0,
            stop: 24000.0,
            steps: 32,
            log: false,
        };
        // 4000 + 20000/31 has no terminating decimal: the interpolation stays as it was
        lerp_spelling = 4000.0 + (24000.0 - 4000.0) * (1.0 / 31.0);
        assert_eq!(p.value(1), Value::Num(lerp_spelling));
        let small = Axis::Range {
            start: 1e-3,
            stop: 5e-3,
            steps: 5,
            log: false,
        };
        let got: Vec<f64> = (0..5).map(|k| small.value(k).num().unwrap()).collect();
        assert_eq!(got, [1e-3, 2e-3, 3e-3, 4e-3, 5e-3]);
        assert_eq!(decimal_grid_point(-1.5, 2.5, 1, 4), Some(-0.5));
        assert_eq!(decimal_grid_point(0.0, 1.0, 1, 3), None);
    }
}

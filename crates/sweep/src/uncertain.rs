//! Tolerance studies (issue 12): the `[uncertain]` table of a sweep file. Every design point
//! (each combination of the ordinary axes) is run `samples` times with some parameters drawn
//! from a distribution around the design's own (resolved) value, the *nominal* x0.
//!
//! ```toml
//! [uncertain]
//! method = "lhs"          # random | lhs | corners
//! samples = 256           # not with corners (2^k + 1)
//! seed = 1
//! i0_a = { dist = "uniform", rel = 0.10 }                  # x0 (1 + rel (2u - 1))
//! g0_m = { dist = "normal", rel_sd = 0.05, truncate = 3 }  # x0 + sd z, |z| <= 3
//! turns = { dist = "uniform", half_width = 4 }             # x0 + half_width (2u - 1)
//! n_cells = { dist = "values", values = [4, 8, 16] }       # one of the list
//! ```
//!
//! Case `i` of the sweep is sample `s = i mod S` of design `d = i div S` (S samples per
//! design): `design_id` and `sample_id` columns of `cases.csv`.
//!
//! Draws. For parameter j (the uncertain parameters in alphabetical order of their names) and
//! sample s a number u in (0, 1) is made:
//! - `random`: u = hash(seed, j, s), independent uniform;
//! - `lhs`: u = (pi_j(s) + v) / S with pi_j a keyed bijection of [0, S) (the Feistel
//!   permutation of the `lhs` combine) and v = hash(seed, j, s) a jitter inside the stratum,
//!   so each parameter's S strata are each hit exactly once;
//!
//! and mapped through the distribution's inverse CDF: uniform x0 - w + 2 w u (w = half_width,
//! or rel |x0|); normal x0 + sd Phi^-1(u) (sd, or rel_sd |x0|), with `truncate = k` the normal
//! truncated to |z| <= k (u mapped into [Phi(-k), Phi(k)]); values: entry floor(u n).
//! `corners`: sample 0 is the nominal, sample c = 1 .. 2^k takes for parameter j the lower end
//! x0 - w when bit j of c - 1 is 0, else the upper end x0 + w (k <= 12 uniform parameters).
//!
//! The u of (j, s) does not depend on the design: every design gets the same sample set (common
//! random numbers), so two designs are compared on the same draws. Nothing depends on thread
//! count, chunk size or shards: a case is a function of its index.

use model::case::params::{self, Kind, Value};
use std::collections::BTreeMap;

/// The most uniform parameters `corners` enumerates (2^12 + 1 = 4097 samples per design).
pub(crate) const MAX_CORNERS: usize = 12;

/// How samples are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Independent uniform numbers per (parameter, sample).
    Random,
    /// Latin hypercube over the samples.
    Lhs,
    /// The nominal and the 2^k extremes of the uniform ranges.
    Corners,
}

impl Method {
    /// `random`, `lhs` or `corners`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Random => "random",
            Method::Lhs => "lhs",
            Method::Corners => "corners",
        }
    }
}

/// A spread around the nominal: absolute or relative to |x0|.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// In the parameter's unit.
    Abs(f64),
    /// A fraction of |x0|.
    Rel(f64),
}

impl Spread {
    /// The spread at nominal `x0`.
    pub fn at(self, x0: f64) -> f64 {
        match self {
            Spread::Abs(w) => w,
            Spread::Rel(r) => r * x0.abs(),
        }
    }
}

/// One parameter's distribution.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Normal with standard deviation `sd`, truncated to |z| <= `truncate` when given.
    Normal {
        /// Standard deviation.
        sd: Spread,
        /// Truncation in standard deviations (None: untruncated).
        truncate: Option<f64>,
    },
    /// Uniform on [x0 - w, x0 + w].
    Uniform {
        /// Half width w.
        half_width: Spread,
    },
    /// One of a list, each equally likely.
    Values(Vec<Value>),
}

impl Dist {
    /// The value at probability `u` in (0, 1) around nominal `x0` (inverse CDF).
    pub fn at(&self, u: f64, x0: Value) -> Value {
        match self {
            Dist::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
            Dist::Uniform { half_width } => {
                let x0 = x0.num().unwrap_or(f64::NAN);
                let w = half_width.at(x0);
                Value::Num(x0 - w + 2.0 * w * u)
            }
            Dist::Normal { sd, truncate } => {
                let x0 = x0.num().unwrap_or(f64::NAN);
                let q = match truncate {
                    Some(k) => {
                        let lo = normal_cdf(-k);
                        lo + u * (normal_cdf(*k) - lo)
                    }
                    None => u,
                };
                Value::Num(x0 + sd.at(x0) * normal_quantile(q))
            }
        }
    }

    /// The lower and upper corner around `x0` (uniform only).
    pub fn corner(&self, upper: bool, x0: Value) -> Value {
        match self {
            Dist::Uniform { half_width } => {
                let x0 = x0.num().unwrap_or(f64::NAN);
                let w = half_width.at(x0);
                Value::Num(if upper { x0 + w } else { x0 - w })
            }
            _ => unreachable!("corners are refused for non-uniform distributions"),
        }
    }
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainParam {
    /// Parameter name (an entry of [`params::PARAMS`]).
    pub param: &'static str,
    /// Its distribution.
    pub dist: Dist,
    /// Line of its entry in the sweep file.
    pub line: usize,
}

/// The `[uncertain]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertain {
    /// How samples are drawn.
    pub method: Method,
    /// Samples per design point.
    pub samples: u64,
    /// Seed (0 for corners).
    pub seed: u64,
    /// The parameters, in alphabetical order of their names (the order of the draws).
    pub params: Vec<UncertainParam>,
    /// Line of the `[uncertain]` table.
    pub line: usize,
}

/// A 53-bit uniform number in (0, 1) from a hash.
fn unit(h: u64) -> f64 {
    ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

impl Uncertain {
    /// The number u in (0, 1) of parameter `j`, sample `s` (random and lhs).
    pub fn u(&self, j: usize, s: u64) -> f64 {
        let key = mix(self.seed ^ mix(0x7e57_0000 + j as u64));
        let jitter = unit(mix(key ^ mix(s.wrapping_add(0x9E37_79B9_7F4A_7C15))));
        match self.method {
            Method::Random => jitter,
            Method::Lhs => (permute(s, self.samples, key) as f64 + jitter) / self.samples as f64,
            Method::Corners => unreachable!("corners draw no numbers"),
        }
    }

    /// The value of parameter `j` in sample `s` around nominal `x0`.
    pub fn value(&self, j: usize, s: u64, x0: Value) -> Value {
        let d = &self.params[j].dist;
        match self.method {
            Method::Corners if s == 0 => x0,
            Method::Corners => d.corner(((s - 1) >> j) & 1 == 1, x0),
            _ => d.at(self.u(j, s), x0),
        }
    }
}

/// The standard normal CDF Phi(x) = erfc(-x / sqrt 2) / 2.
pub(crate) fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// The complementary error function (Chebyshev fit, fractional error below 1.2e-7 everywhere;
/// Numerical Recipes 2nd ed. §6.2 `erfcc`).
pub(crate) fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Phi^-1(q) for q in (0, 1): bisection of [`normal_cdf`] on [-12, 12] to 1e-12 (accurate to
/// about 1e-6 in z: the erfc fit's error).
pub(crate) fn normal_quantile(q: f64) -> f64 {
    let (mut lo, mut hi) = (-12.0f64, 12.0f64);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < q {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// One parameter entry of `[uncertain]` as written.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDist {
    dist: String,
    #[serde(default)]
    sd: Option<f64>,
    #[serde(default)]
    rel_sd: Option<f64>,
    #[serde(default)]
    truncate: Option<f64>,
    #[serde(default)]
    half_width: Option<f64>,
    #[serde(default)]
    rel: Option<f64>,
    #[serde(default)]
    values: Option<Vec<toml::Value>>,
}

/// Keys of `[uncertain]` that are settings, not parameters.
const SETTINGS: [&str; 3] = ["method", "samples", "seed"];

/// Checks the `[uncertain]` table `t` (its entries with their lines). `err(line, msg)` builds
/// the sweep-file error. A parameter may also be fixed in `[base]` or swept: its nominal is
/// then the design's value.
pub fn parse<E>(
    t: &BTreeMap<String, (toml::Value, usize)>,
    table_line: usize,
    err: &dyn Fn(usize, String) -> E,
) -> Result<Uncertain, E> {
    let (method, method_line) = parse_method(t, table_line, err)?;
    let samples = whole_setting(t, "samples", err)?;
    let seed = whole_setting(t, "seed", err)?;
    let mut list = Vec::new();
    for (key, (v, l)) in t {
        if !SETTINGS.contains(&key.as_str()) {
            list.push(Entry::new(key, v, *l, err)?.param()?);
        }
    }
    if list.is_empty() {
        return Err(err(
            table_line,
            "[uncertain]: names no parameter; add e.g. i0_a = { dist = \"uniform\", rel = 0.1 }"
                .into(),
        ));
    }
    let (samples, seed) = match method {
        Method::Corners => corners_count(&list, method_line, samples, seed, err)?,
        _ => drawn_count(method, samples, seed, table_line, err)?,
    };
    Ok(Uncertain {
        method,
        samples,
        seed,
        params: list,
        line: table_line,
    })
}

/// `method = "random" | "lhs" | "corners"` (required) and its line.
fn parse_method<E>(
    t: &BTreeMap<String, (toml::Value, usize)>,
    table_line: usize,
    err: &dyn Fn(usize, String) -> E,
) -> Result<(Method, usize), E> {
    match t.get("method") {
        None => Err(err(
            table_line,
            "[uncertain]: needs method = \"random\", \"lhs\" or \"corners\"".into(),
        )),
        Some((toml::Value::String(s), l)) => match s.as_str() {
            "random" => Ok((Method::Random, *l)),
            "lhs" => Ok((Method::Lhs, *l)),
            "corners" => Ok((Method::Corners, *l)),
            other => Err(err(
                *l,
                format!(
                    "[uncertain] method = \"{other}\": allowed are \"random\", \"lhs\" or \"corners\""
                ),
            )),
        },
        Some((v, l)) => Err(err(
            *l,
            format!(
                "[uncertain] method: expected a string (\"random\", \"lhs\" or \"corners\"), found {}",
                v.type_str()
            ),
        )),
    }
}

/// The whole-number setting `k` (`samples`, `seed`) and its line, if given.
fn whole_setting<E>(
    t: &BTreeMap<String, (toml::Value, usize)>,
    k: &str,
    err: &dyn Fn(usize, String) -> E,
) -> Result<Option<(u64, usize)>, E> {
    match t.get(k) {
        None => Ok(None),
        Some((toml::Value::Integer(n), l)) if *n >= 0 => Ok(Some((*n as u64, *l))),
        Some((v, l)) => Err(err(
            *l,
            format!(
                "[uncertain] {k} = {v}: must be a whole number >= 0{}",
                if k == "samples" { " (>= 1)" } else { "" }
            ),
        )),
    }
}

/// `corners`: no `samples` (it runs the nominal and the 2^k corners), uniform distributions
/// only, at most [`MAX_CORNERS`] of them. Returns the samples per design and the seed.
fn corners_count<E>(
    list: &[UncertainParam],
    method_line: usize,
    samples: Option<(u64, usize)>,
    seed: Option<(u64, usize)>,
    err: &dyn Fn(usize, String) -> E,
) -> Result<(u64, u64), E> {
    if let Some((_, l)) = samples {
        return Err(err(
            l,
            "[uncertain] samples: not used with method = \"corners\" (it runs the nominal and the 2^k corners); remove it".into(),
        ));
    }
    // it was accepted and did nothing (issue 22)
    if let Some((_, l)) = seed {
        return Err(err(
            l,
            "[uncertain] seed: not used with method = \"corners\" (its samples are the nominal and the 2^k corners, nothing is drawn); remove it".into(),
        ));
    }
    if let Some(p) = list
        .iter()
        .find(|p| !matches!(p.dist, Dist::Uniform { .. }))
    {
        return Err(err(
            p.line,
            format!(
                "[uncertain] {}: method = \"corners\" takes the ends of uniform ranges; give dist = \"uniform\"",
                p.param
            ),
        ));
    }
    if list.len() > MAX_CORNERS {
        return Err(err(
            method_line,
            format!(
                "[uncertain] method = \"corners\": {} parameters give 2^{} corners; at most {MAX_CORNERS} (use lhs)",
                list.len(),
                list.len()
            ),
        ));
    }
    Ok(((1u64 << list.len()) + 1, 0))
}

/// `random` and `lhs`: `samples = N` (>= 1) and `seed` are required.
fn drawn_count<E>(
    method: Method,
    samples: Option<(u64, usize)>,
    seed: Option<(u64, usize)>,
    table_line: usize,
    err: &dyn Fn(usize, String) -> E,
) -> Result<(u64, u64), E> {
    let Some((n, nl)) = samples else {
        return Err(err(
            table_line,
            format!(
                "[uncertain] method = \"{}\" needs samples = N (>= 1)",
                method.name()
            ),
        ));
    };
    if n == 0 {
        return Err(err(
            nl,
            "[uncertain] samples = 0: no samples; must be >= 1".into(),
        ));
    }
    let Some((s, _)) = seed else {
        return Err(err(
            table_line,
            format!(
                "[uncertain] method = \"{}\" needs seed = SEED (a whole number)",
                method.name()
            ),
        ));
    };
    Ok((n, s))
}

/// One parameter entry of `[uncertain]` being checked; its errors name the entry and its line.
struct Entry<'a, E> {
    key: &'a str,
    /// `[uncertain] <key>`, the start of every message.
    what: String,
    line: usize,
    spec: &'static params::ParamSpec,
    raw: RawDist,
    err: &'a dyn Fn(usize, String) -> E,
}

impl<'a, E> Entry<'a, E> {
    /// Entry `key = v` on line `l`: a known parameter and a table of [`RawDist`] keys.
    fn new(
        key: &'a str,
        v: &toml::Value,
        line: usize,
        err: &'a dyn Fn(usize, String) -> E,
    ) -> Result<Self, E> {
        let Some(spec) = params::spec(key) else {
            return Err(err(
                line,
                format!(
                    "[uncertain] {key}: unknown parameter (settings are method, samples, seed); known are {}",
                    params::known_names()
                ),
            ));
        };
        let what = format!("[uncertain] {key}");
        let raw: RawDist = v.clone().try_into().map_err(|e: toml::de::Error| {
            err(
                line,
                format!(
                    "{what}: {}; write e.g. {key} = {{ dist = \"uniform\", rel = 0.1 }}",
                    e.message().trim()
                ),
            )
        })?;
        Ok(Entry {
            key,
            what,
            line,
            spec,
            raw,
            err,
        })
    }

    fn fail(&self, msg: String) -> E {
        (self.err)(self.line, msg)
    }

    /// The checked parameter.
    fn param(&self) -> Result<UncertainParam, E> {
        Ok(UncertainParam {
            param: self.spec.name,
            dist: self.dist()?,
            line: self.line,
        })
    }

    /// The distribution, with exactly the keys it uses.
    fn dist(&self) -> Result<Dist, E> {
        let raw = &self.raw;
        match raw.dist.as_str() {
            "normal" => {
                self.continuous()?;
                self.uses(&["sd", "rel_sd", "truncate"])?;
                let sd = self.spread(("sd", raw.sd), ("rel_sd", raw.rel_sd))?;
                let truncate = raw
                    .truncate
                    .map(|k| self.positive("truncate", k))
                    .transpose()?;
                Ok(Dist::Normal { sd, truncate })
            }
            "uniform" => {
                self.continuous()?;
                self.uses(&["half_width", "rel"])?;
                Ok(Dist::Uniform {
                    half_width: self.spread(("half_width", raw.half_width), ("rel", raw.rel))?,
                })
            }
            "values" => self.values(),
            other => Err(self.fail(format!(
                "{}: dist = \"{other}\": allowed are \"normal\", \"uniform\" or \"values\"",
                self.what
            ))),
        }
    }

    /// `dist = "values"`: a non-empty list of values of the parameter's kind.
    fn values(&self) -> Result<Dist, E> {
        let raw = &self.raw;
        self.uses(&["values"])?;
        let vs = raw.values.as_deref().unwrap_or(&[]);
        if vs.is_empty() {
            return Err(self.fail(format!(
                "{}: dist = \"values\" needs values = [...] with at least one value",
                self.what
            )));
        }
        let mut out = Vec::new();
        for (k, x) in vs.iter().enumerate() {
            out.push(
                params::from_toml(self.spec, x)
                    .map_err(|m| self.fail(format!("{}: values[{k}]: {m}", self.what)))?,
            );
        }
        Ok(Dist::Values(out))
    }

    /// `x` when it is finite and > 0.
    fn positive(&self, name: &str, x: f64) -> Result<f64, E> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.fail(format!("{}: {name} = {x}: must be > 0", self.what)))
        }
    }

    /// Exactly one of the absolute spread `a` and the relative one `b`.
    fn spread(&self, a: (&str, Option<f64>), b: (&str, Option<f64>)) -> Result<Spread, E> {
        match (a.1, b.1) {
            (Some(x), None) => Ok(Spread::Abs(self.positive(a.0, x)?)),
            (None, Some(r)) => Ok(Spread::Rel(self.positive(b.0, r)?)),
            (n, _) => Err(self.fail(format!(
                "{}: dist = \"{}\" needs exactly one of {} (absolute) or {} (relative to the nominal), found {}",
                self.what,
                self.raw.dist,
                a.0,
                b.0,
                if n.is_some() { "both" } else { "neither" }
            ))),
        }
    }

    /// An error naming the first key that is set but not among the keys `used` by this
    /// `dist`.
    fn uses(&self, used: &[&str]) -> Result<(), E> {
        let r = &self.raw;
        let set = [
            ("sd", r.sd.is_some()),
            ("rel_sd", r.rel_sd.is_some()),
            ("truncate", r.truncate.is_some()),
            ("half_width", r.half_width.is_some()),
            ("rel", r.rel.is_some()),
            ("values", r.values.is_some()),
        ];
        match set.iter().find(|(n, s)| *s && !used.contains(n)) {
            Some((n, _)) => Err(self.fail(format!(
                "{}: {n} is not used with dist = \"{}\"",
                self.what, self.raw.dist
            ))),
            None => Ok(()),
        }
    }

    /// A continuous distribution needs a number parameter.
    fn continuous(&self) -> Result<(), E> {
        if self.spec.kind == Kind::Number {
            Ok(())
        } else {
            Err(self.fail(format!(
                "{}: {} is a {}; give it dist = \"values\", values = [...]",
                self.what,
                self.key,
                self.spec.kind.name()
            )))
        }
    }
}

/// SplitMix64's finaliser: a well-mixed 64-bit hash.
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A keyed bijection of [0, n): a 4-round Feistel network on the smallest even bit width
/// covering n, cycle-walking until the image falls inside [0, n).
pub(crate) fn permute(i: u64, n: u64, key: u64) -> u64 {
    debug_assert!(i < n);
    let bits = (64 - (n.max(2) - 1).leading_zeros()).max(2);
    let half = bits.div_ceil(2);
    let mask = (1u64 << half) - 1;
    let mut x = i;
    loop {
        let (mut l, mut r) = (x >> half, x & mask);
        for round in 0..4u64 {
            let f = mix(r ^ mix(key.wrapping_add(round))) & mask;
            (l, r) = (r, l ^ f);
        }
        x = (l << half) | r;
        if x < n {
            return x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uncertain(method: Method, samples: u64, seed: u64, dists: Vec<Dist>) -> Uncertain {
        Uncertain {
            method,
            samples,
            seed,
            params: dists
                .into_iter()
                .map(|dist| UncertainParam {
                    param: "i0_a",
                    dist,
                    line: 0,
                })
                .collect(),
            line: 0,
        }
    }

    /// Phi and Phi^-1 against table values: Phi(1.959964) = 0.975, Phi(-1) = 0.158655.
    #[test]
    fn normal_cdf_and_quantile() {
        let z = normal_quantile(0.975);
        println!("Phi^-1(0.975) = {z} (table 1.959964)");
        assert!((z - 1.959_964).abs() < 2e-6);
        let p = normal_cdf(-1.0);
        println!("Phi(-1) = {p} (table 0.158655)");
        assert!((p - 0.158_655_25).abs() < 1e-7);
        // the erfc fit's 1.2e-7 fractional error bounds the quantile's error near 0 to ~3e-7
        let m = normal_quantile(0.5);
        println!("Phi^-1(0.5) = {m} (0)");
        assert!(m.abs() < 1e-6);
    }

    /// Samples match their distribution: mean and spread within sampling error (4 standard
    /// errors) for normal (random), truncated normal (lhs) and uniform (random); the seed is
    /// printed so a failure can be replayed.
    #[test]
    fn samples_match_their_distribution() {
        let seed = model::util::SplitMix64::from_time().seed();
        println!("seed {seed} (ROTORSWEEP_SEED={seed} replays)");
        let n = 20_000u64;
        let x0 = Value::Num(2.5);
        let stats = |u: &Uncertain| {
            let xs: Vec<f64> = (0..n).map(|s| u.value(0, s, x0).num().unwrap()).collect();
            let m = xs.iter().sum::<f64>() / n as f64;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
            let (lo, hi) = xs
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            (m, v.sqrt(), lo, hi)
        };
        // normal, sd = 0.1 * 2.5 = 0.25
        let (m, sd, _, _) = stats(&uncertain(
            Method::Random,
            n,
            seed,
            vec![Dist::Normal {
                sd: Spread::Rel(0.1),
                truncate: None,
            }],
        ));
        let se_m = 0.25 / (n as f64).sqrt();
        let se_sd = 0.25 / (2.0 * (n as f64 - 1.0)).sqrt();
        println!("normal: mean {m} (2.5 +- {se_m}), sd {sd} (0.25 +- {se_sd})");
        assert!((m - 2.5).abs() < 4.0 * se_m && (sd - 0.25).abs() < 4.0 * se_sd);
        // truncated normal |z| <= 1, sd 0.25: sd of the truncated law is
        // 0.25 sqrt(1 - 2 phi(1) / (2 Phi(1) - 1)) = 0.25 * 0.53956
        let (m, sd, lo, hi) = stats(&uncertain(
            Method::Lhs,
            n,
            seed,
            vec![Dist::Normal {
                sd: Spread::Abs(0.25),
                truncate: Some(1.0),
            }],
        ));
        let phi1 = (-0.5f64).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let want = 0.25 * (1.0 - 2.0 * phi1 / (2.0 * normal_cdf(1.0) - 1.0)).sqrt();
        println!("truncated normal (lhs): mean {m}, sd {sd} (want {want}), range [{lo}, {hi}]");
        assert!((m - 2.5).abs() < 4.0 * want / (n as f64).sqrt());
        assert!((sd - want).abs() < 4.0 * want / (2.0 * n as f64).sqrt());
        assert!(lo >= 2.25 - 1e-9 && hi <= 2.75 + 1e-9);
        // uniform +-0.5: sd 0.5 / sqrt 3
        let (m, sd, lo, hi) = stats(&uncertain(
            Method::Random,
            n,
            seed,
            vec![Dist::Uniform {
                half_width: Spread::Abs(0.5),
            }],
        ));
        let want = 0.5 / 3f64.sqrt();
        println!("uniform: mean {m}, sd {sd} (want {want}), range [{lo}, {hi}]");
        assert!((m - 2.5).abs() < 4.0 * want / (n as f64).sqrt());
        assert!((sd - want).abs() < 4.0 * 0.5 * 0.5 / (n as f64).sqrt());
        assert!(lo >= 2.0 && hi <= 3.0);
    }

    /// LHS: every one of the S strata of each parameter is hit exactly once.
    #[test]
    fn lhs_strata_once_per_parameter() {
        let s = 97u64;
        let u = uncertain(
            Method::Lhs,
            s,
            3,
            vec![
                Dist::Uniform {
                    half_width: Spread::Abs(1.0),
                },
                Dist::Uniform {
                    half_width: Spread::Abs(1.0),
                },
            ],
        );
        for j in 0..2 {
            let mut hit = vec![0; s as usize];
            for k in 0..s {
                hit[(u.u(j, k) * s as f64) as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "parameter {j}: {hit:?}");
        }
    }

    /// Corners: sample 0 is the nominal, samples 1 .. 2^k are the 2^k distinct corners.
    #[test]
    fn corners_are_the_nominal_and_all_extremes() {
        let k = 3;
        let u = uncertain(
            Method::Corners,
            (1 << k) + 1,
            0,
            (0..k)
                .map(|_| Dist::Uniform {
                    half_width: Spread::Rel(0.1),
                })
                .collect(),
        );
        let x0 = Value::Num(10.0);
        assert!((0..k).all(|j| u.value(j, 0, x0) == x0));
        let mut seen = std::collections::BTreeSet::new();
        for s in 1..=(1u64 << k) {
            let c: Vec<i64> = (0..k)
                .map(|j| u.value(j, s, x0).num().unwrap().round() as i64)
                .collect();
            assert!(c.iter().all(|&v| v == 9 || v == 11), "{c:?}");
            seen.insert(c);
        }
        assert_eq!(seen.len(), 1 << k);
    }

    /// The Feistel permutation is a bijection of [0, n) for awkward n.
    #[test]
    fn permute_is_a_bijection() {
        for n in [1u64, 2, 3, 5, 17, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let j = permute(i, n, 42) as usize;
                assert!(!seen[j], "n={n}: {j} hit twice");
                seen[j] = true;
            }
        }
    }
}

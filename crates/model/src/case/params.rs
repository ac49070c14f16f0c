//! The one table of case parameters: [`PARAMS`]. Every per-case parameter is one entry, and
//! everything else about it comes from that entry:
//!
//! - its name: the `[base]` key and `[[axis]] param` of sweep files and the `cases.csv` column;
//! - its command-line flag and help (`simulate`, `linear`), which the command line reads;
//! - its kind (number, whole number, material name), unit, default and doc line (the reference
//!   page docs/FORMATS.md is generated from them: `rotorsweep formats`);
//! - its setter and its raw getter on [`CaseParams`] (the field of the same name), and the
//!   resolved value written to `cases.csv` (defaults filled in, from the [`Case`]);
//! - its validity range with the reason for the limit ([`Limit`]), checked by
//!   [`CaseParams::resolve`]; an error names the parameter and what is allowed
//!   ([`Error::Param`]), and the command line adds the flag.
//!
//! Adding a parameter: a field on [`CaseParams`] (default in [`CaseParams::new`]), its use in
//! [`CaseParams::resolve`], and one entry at the END of [`PARAMS`]. Entries from
//! [`CASE_BLOCK`] on are written after every other `cases.csv` column, so the columns of older
//! files keep their positions.
//!
//! Rules between parameters (i_sat_a >= i0_a, clearance_m <= g0_m, t_step_s < t_end_s, whole
//! numbers of time steps, at most one ring hop per step, dt_s <= 2.785 tau_d_s,
//! backup_clearance_m < clearance_m, the failure scenario needs backup = true, 50 steps per contact
//! period) are checked by
//! [`CaseParams::resolve`] after every entry's own range.

use super::{Case, CaseParams, MaterialKind, Scenario};
use crate::error::Error;
use crate::physics::backup::Layout;
use crate::physics::control::NotchPhase;
use crate::physics::losses::BetweenPoles;
use crate::util::fmt_f64;

/// What kind of value a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number (f64).
    Number,
    /// A whole number (`n_cells`).
    Whole,
    /// A material name.
    Material,
    /// One of these words (a switch `false`/`true` or a named choice). A sweep file may give a
    /// TOML boolean for the words `false`, `true`.
    Word(&'static [&'static str]),
    /// A number, or one of these words (`notch_phase_deg = "auto"`).
    NumberOr(&'static [&'static str]),
}

impl Kind {
    /// The word used in the reference page.
    pub fn name(self) -> String {
        match self {
            Kind::Number => "number".into(),
            Kind::Whole => "whole number".into(),
            Kind::Material => "\"ja\" or \"linear\"".into(),
            Kind::Word(words) => quoted(words),
            Kind::NumberOr(words) => format!("number or {}", quoted(words)),
        }
    }

    /// The allowed words of a [`Kind::Word`] or [`Kind::NumberOr`] (empty for the others).
    pub fn words(self) -> &'static [&'static str] {
        match self {
            Kind::Word(words) | Kind::NumberOr(words) => words,
            _ => &[],
        }
    }

    /// Whether the kind takes numbers only (a range, random draws and continuous tolerances
    /// need one).
    pub fn is_continuous(self) -> bool {
        self == Kind::Number
    }
}

/// `"a"`, `"a" or "b"`, `"a", "b" or "c"`.
pub fn quoted(words: &[&str]) -> String {
    let q: Vec<String> = words.iter().map(|w| format!("\"{w}\"")).collect();
    match q.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// A parameter's value in a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number (integers in the file are read as numbers too).
    Num(f64),
    /// A rotor material.
    Material(MaterialKind),
    /// A word of a [`Kind::Word`] or [`Kind::NumberOr`] parameter (the table's own spelling).
    Word(&'static str),
}

impl Value {
    /// The numeric value, if any.
    pub fn num(self) -> Option<f64> {
        match self {
            Value::Num(x) => Some(x),
            Value::Material(_) | Value::Word(_) => None,
        }
    }

    /// The value as `cases.csv` and messages spell it, without quotes: a material's or word's
    /// name, or the number in the shortest round-trip decimal.
    pub fn text(self) -> String {
        match self {
            Value::Num(x) => fmt_f64(x),
            Value::Material(m) => m.name().to_string(),
            Value::Word(w) => w.to_string(),
        }
    }

    /// The value as a sweep file spells it: words and materials quoted, numbers in the short
    /// form of messages ([`short`]).
    pub fn toml_text(self) -> String {
        match self {
            Value::Num(x) => short(x),
            _ => format!("\"{}\"", self.text()),
        }
    }
}

pub use crate::util::short;

/// One end of a validity range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// No limit on this side (the value must still be finite).
    Free,
    /// The end is allowed.
    Incl(f64),
    /// The end is not allowed.
    Excl(f64),
}

/// A parameter's own validity range (always finite), with the reason for the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Lower end.
    pub lo: End,
    /// Upper end.
    pub hi: End,
    /// Whole multiples of this only (0: any value).
    pub multiple_of: u32,
    /// 0 is allowed too, outside `[lo, hi]` ("0 or in [lo, hi]": 0 switches an element off,
    /// and a value > 0 must be large enough to be on).
    pub or_zero: bool,
    /// Only values on the time-step grid are allowed (with the other parameters held): why.
    /// Such a parameter (and one with `multiple_of`) takes discrete values, so a refinement or
    /// `boundary` cannot bisect it (a midpoint is in general not allowed).
    pub on_step_grid: Option<&'static str>,
    /// Why the limit is where it is (shown in errors and the reference page).
    pub why: &'static str,
}

const fn limit(lo: End, hi: End, why: &'static str) -> Limit {
    Limit {
        lo,
        hi,
        multiple_of: 0,
        or_zero: false,
        on_step_grid: None,
        why,
    }
}

/// `l`, allowed only on the time-step grid (`grid`: which rule, see [`Limit::on_step_grid`]).
const fn step_grid(l: Limit, grid: &'static str) -> Limit {
    Limit {
        on_step_grid: Some(grid),
        ..l
    }
}
/// 0 (off) or in `[F32_NORMAL_MIN, hi]`: an element that a value > 0 switches on in the kernel.
const fn off_or_normal(hi: f64, why: &'static str) -> Limit {
    Limit {
        or_zero: true,
        ..limit(End::Incl(F32_NORMAL_MIN), End::Incl(hi), why)
    }
}

/// Smallest value > 0 of a chain element (-): f32's smallest normal number (1.1755e-38)
/// rounded up. An element is on when its value is > 0 in the kernel; a value that f32 rounds
/// to 0 or to a subnormal would switch it off (or flush to 0) on the f32 GPU path only.
pub(crate) const F32_NORMAL_MIN: f64 = 1.2e-38;
const fn any(why: &'static str) -> Limit {
    limit(End::Free, End::Free, why)
}

impl Limit {
    /// Why the parameter takes discrete values only (a step grid or whole multiples), if so:
    /// such an axis cannot be bisected.
    pub fn discrete(&self) -> Option<String> {
        if let Some(g) = self.on_step_grid {
            Some(g.to_string())
        } else if self.multiple_of > 0 {
            Some(format!("a multiple of {}", self.multiple_of))
        } else {
            None
        }
    }

    /// The allowed values in words: `> 0`, `>= 1`, `in (0, 1)`, `a multiple of 4 in [4, 64]`.
    pub fn allowed(&self) -> String {
        let f = short;
        let range = match (self.lo, self.hi) {
            (End::Free, End::Free) => "a finite number".to_string(),
            (End::Excl(a), End::Free) => format!("> {}", f(a)),
            (End::Incl(a), End::Free) => format!(">= {}", f(a)),
            (End::Free, End::Excl(b)) => format!("< {}", f(b)),
            (End::Free, End::Incl(b)) => format!("<= {}", f(b)),
            (lo, hi) => {
                let (l, a) = match lo {
                    End::Incl(a) => ('[', a),
                    End::Excl(a) => ('(', a),
                    End::Free => unreachable!(),
                };
                let (h, b) = match hi {
                    End::Incl(b) => (']', b),
                    End::Excl(b) => (')', b),
                    End::Free => unreachable!(),
                };
                format!("in {l}{}, {}{h}", f(a), f(b))
            }
        };
        if self.multiple_of > 0 {
            format!("a multiple of {} {range}", self.multiple_of)
        } else if self.or_zero {
            format!("0 or {range}")
        } else {
            range
        }
    }

    /// Whether `x` is allowed.
    pub fn contains(&self, x: f64) -> bool {
        let lo = match self.lo {
            End::Free => true,
            End::Incl(a) => x >= a,
            End::Excl(a) => x > a,
        };
        let hi = match self.hi {
            End::Free => true,
            End::Incl(b) => x <= b,
            End::Excl(b) => x < b,
        };
        let multiple = self.multiple_of == 0 || (x / self.multiple_of as f64).fract() == 0.0;
        (self.or_zero && x == 0.0) || (x.is_finite() && lo && hi && multiple)
    }

    /// `Ok` when `x` is allowed, else an [`Error::Param`] naming `name`, the range and why.
    pub fn check(&self, name: &'static str, x: f64) -> Result<(), Error> {
        if self.contains(x) {
            Ok(())
        } else {
            Err(Error::param(
                name,
                short(x),
                format!("{} ({})", self.allowed(), self.why),
            ))
        }
    }
}

/// The setting under which a parameter has an effect ([`Needs`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum When {
    /// The sweep's or command's scenario is this one.
    Scenario(Scenario),
    /// The case's material is this one.
    Material(MaterialKind),
    /// The named parameter is > 0 (an element that 0 switches off).
    Positive(&'static str),
    /// The named word parameter has this word (`backup = true`).
    Word(&'static str, &'static str),
    /// The named parameter is != 0 (an element of either sign that 0 switches off).
    NonZero(&'static str),
}

/// A parameter that has an effect only under a setting of another (issue 16: an input no case
/// reads is refused, exit 2, not silently ignored; a refusal rather than a warning, because
/// each has a valid spelling that says what runs, and a warning scrolls past in a sweep log).
/// The command line checks it on the case given, a sweep file on every case of the sweep (the
/// table sits below both and names neither).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Needs {
    /// The setting it needs.
    pub when: When,
    /// What it does, completing "`flag` ..." (`sets the time of the force step`).
    pub what: &'static str,
    /// Why it does nothing otherwise.
    pub why: &'static str,
}

impl When {
    /// Whether the case `p` meets it.
    pub fn holds(&self, p: &CaseParams) -> bool {
        match *self {
            When::Scenario(s) => p.scenario == s,
            When::Material(m) => p.material == m,
            When::Positive(name) => {
                spec(name).and_then(|s| (s.raw)(p)).and_then(Value::num) > Some(0.0)
            }
            When::Word(name, word) => {
                spec(name).and_then(|s| (s.raw)(p)) == Some(Value::Word(word))
            }
            When::NonZero(name) => spec(name)
                .and_then(|s| (s.raw)(p))
                .and_then(Value::num)
                .is_some_and(|x| x != 0.0),
        }
    }

    /// The setting in command-line words: `--scenario step`, `--v-dc > 0`.
    pub(crate) fn flag_words(&self) -> String {
        match *self {
            When::Scenario(s) => format!("--scenario {}", s.name()),
            When::Material(m) => format!("--material {}", m.name()),
            When::Positive(name) => format!("{} > 0", flag_of(name).unwrap_or(name)),
            When::Word(name, word) => format!("{} {word}", flag_of(name).unwrap_or(name)),
            When::NonZero(name) => format!("{} != 0", flag_of(name).unwrap_or(name)),
        }
    }

    /// The setting in sweep-file words: `scenario = "step"`, `v_dc_v > 0`.
    pub fn key_words(&self) -> String {
        match *self {
            When::Scenario(s) => format!("scenario = \"{}\"", s.name()),
            When::Material(m) => format!("material = \"{}\"", m.name()),
            When::Positive(name) => format!("{name} > 0"),
            When::Word(name, word) => format!("{name} = {}", Value::Word(word).toml_text()),
            When::NonZero(name) => format!("{name} != 0"),
        }
    }

    /// What case `p` has instead, in command-line words: `--material ja (the default)`.
    fn flag_state(&self, p: &CaseParams) -> String {
        let default = CaseParams::new(p.scenario);
        let (text, is_default) = match *self {
            When::Scenario(_) => (format!("--scenario {}", p.scenario.name()), false),
            When::Material(_) => (
                format!("--material {}", p.material.name()),
                p.material == default.material,
            ),
            When::Positive(name) | When::NonZero(name) => {
                let s = spec(name).expect("a table entry");
                let v = (s.raw)(p).and_then(Value::num);
                (
                    format!("{} {}", s.flag, v.map_or("unset".into(), short)),
                    v == (s.raw)(&default).and_then(Value::num),
                )
            }
            When::Word(name, _) => {
                let s = spec(name).expect("a table entry");
                let v = (s.raw)(p);
                (
                    format!("{} {}", s.flag, v.map_or("unset".into(), Value::text)),
                    v == (s.raw)(&default),
                )
            }
        };
        if is_default {
            format!("{text} (the default)")
        } else {
            text
        }
    }

    /// How to meet it on the command line.
    fn flag_fix(&self) -> String {
        match *self {
            When::Scenario(_) => format!("use {}", self.flag_words()),
            When::Material(_) => format!("add {}", self.flag_words()),
            When::Positive(name) => format!("set {} > 0", flag_of(name).unwrap_or(name)),
            When::Word(..) => format!("add {}", self.flag_words()),
            When::NonZero(name) => format!("set {} != 0", flag_of(name).unwrap_or(name)),
        }
    }

    /// How to meet it in a sweep file.
    fn key_fix(&self) -> String {
        match *self {
            When::Scenario(_) => format!("use {}", self.key_words()),
            When::Material(_) => format!("add {} to [base] or a material axis", self.key_words()),
            When::Positive(name) => format!("set {name} > 0 in [base] or an axis"),
            When::Word(..) => format!("set {} in [base] or an axis", self.key_words()),
            When::NonZero(name) => format!("set {name} != 0 in [base] or an axis"),
        }
    }
}

impl Needs {
    /// The refusal of `spec`'s flag on the command line, when case `p` does not meet it:
    /// `--t-step sets the time of the force step, which acts only with --scenario step (an
    /// unbalance case never steps); this case has --scenario unbalance: use --scenario step,
    /// or drop it`. `None` when it is met.
    pub fn refuse_flag(&self, spec: &ParamSpec, p: &CaseParams) -> Option<Error> {
        if self.when.holds(p) {
            return None;
        }
        Some(Error::Input(format!(
            "{} {}, which acts only with {} ({}); this case has {}: {}, or drop it",
            spec.flag,
            self.what,
            self.when.flag_words(),
            self.why,
            self.when.flag_state(p),
            self.when.flag_fix()
        )))
    }

    /// The refusal of `spec` given as `table` (`[base]`, `[[axis]]`, `[uncertain]`) in a
    /// sweep file none of whose cases meets it (the caller knows; the file names the line).
    pub fn refuse_key(&self, spec: &ParamSpec, table: &str) -> String {
        format!(
            "{table} {} {}, which acts only with {} ({}), and no case of this sweep has it: {}, or remove it",
            spec.name,
            self.what,
            self.when.key_words(),
            self.why,
            self.when.key_fix()
        )
    }
}

/// One case parameter: everything about it, in one place.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// Name: sweep-file key, `cases.csv` column, [`CaseParams`] field.
    pub name: &'static str,
    /// Command-line flag (`--p`).
    pub flag: &'static str,
    /// The flag's value name in `--help`.
    pub value_name: &'static str,
    /// Value kind.
    pub kind: Kind,
    /// Unit (`-` for none).
    pub unit: &'static str,
    /// What it is (one line).
    pub doc: &'static str,
    /// The default, in words (the value, or how it is derived).
    pub default: &'static str,
    /// Its own validity range.
    pub limit: Limit,
    /// When it has an effect at all (`None`: always); set where no case meets it, it is
    /// refused, not ignored.
    pub needs: Option<Needs>,
    /// Axis label of pictures and the factor from the `cases.csv` value to the shown one.
    pub label: (&'static str, f64),
    /// The value as set (`None`: left to the derived default).
    pub raw: fn(&CaseParams) -> Option<Value>,
    /// Sets it; an error (wrong kind, not a whole number) says what is allowed.
    pub set: fn(&mut CaseParams, Value) -> Result<(), String>,
    /// The resolved value of a case (what `cases.csv` holds).
    pub get: fn(&CaseParams, &Case) -> Value,
}

/// A [`CaseParams`] field type a parameter may have.
pub trait Field {
    /// The kind of value.
    const KIND: Kind;
    /// The value as set (`None`: derived default).
    fn value(&self) -> Option<Value>;
    /// Sets it from `v`.
    fn put(&mut self, v: Value, name: &str) -> Result<(), String>;
}

fn number(v: Value, name: &str) -> Result<f64, String> {
    match v {
        Value::Num(x) => Ok(x),
        other => Err(format!("{name} = \"{}\": expected a number", other.text())),
    }
}

impl Field for f64 {
    const KIND: Kind = Kind::Number;
    fn value(&self) -> Option<Value> {
        Some(Value::Num(*self))
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        *self = number(v, name)?;
        Ok(())
    }
}

impl Field for Option<f64> {
    const KIND: Kind = Kind::Number;
    fn value(&self) -> Option<Value> {
        self.map(Value::Num)
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        *self = Some(number(v, name)?);
        Ok(())
    }
}

impl Field for u32 {
    const KIND: Kind = Kind::Whole;
    fn value(&self) -> Option<Value> {
        Some(Value::Num(*self as f64))
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        let x = number(v, name)?;
        if x.fract() != 0.0 || !x.is_finite() {
            return Err(format!("{name} = {}: must be a whole number", short(x)));
        }
        if !(0.0..=u32::MAX as f64).contains(&x) {
            // a whole number out of any u32: say the parameter's own range
            let allowed = spec(name).map_or("a whole number".to_string(), |s| {
                format!("{} ({})", s.limit.allowed(), s.limit.why)
            });
            return Err(format!("{name} = {}: must be {allowed}", short(x)));
        }
        *self = x as u32;
        Ok(())
    }
}

impl Field for MaterialKind {
    const KIND: Kind = Kind::Material;
    fn value(&self) -> Option<Value> {
        Some(Value::Material(*self))
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        match v {
            Value::Material(m) => {
                *self = m;
                Ok(())
            }
            other => Err(format!(
                "{name} = {}: expected \"ja\" or \"linear\"",
                other.toml_text()
            )),
        }
    }
}

/// A word-valued [`CaseParams`] field type: an enum spelled by the words of its table entry.
/// Declare one with [`word_field!`](crate::word_field) (which implements [`Field`] and
/// [`IntoValue`] from these two functions).
pub trait Word: Sized + Copy {
    /// The words, in the order of the variants.
    const WORDS: &'static [&'static str];
    /// The word of `self`.
    fn word(self) -> &'static str;
    /// The variant spelled `w` (one of [`Self::WORDS`]).
    fn from_word(w: &str) -> Option<Self>;
}

/// Implements [`Word`], [`Field`] and [`IntoValue`] for an enum whose variants are spelled by
/// words: `word_field!(BetweenPoles { Keep = "keep", Relax = "relax" });`. The enum itself lives
/// with its physics (a lower layer that does not know the table). `bool` is a word field
/// (`"false"`, `"true"`; a sweep file may give a TOML boolean).
#[macro_export]
macro_rules! word_field {
    ($ty:ty { $($var:ident = $word:literal),+ $(,)? }) => {
        impl $crate::case::params::Word for $ty {
            const WORDS: &'static [&'static str] = &[$($word),+];
            fn word(self) -> &'static str {
                match self { $(<$ty>::$var => $word),+ }
            }
            fn from_word(w: &str) -> Option<Self> {
                match w { $($word => Some(<$ty>::$var),)+ _ => None }
            }
        }
        impl $crate::case::params::Field for $ty {
            const KIND: $crate::case::params::Kind =
                $crate::case::params::Kind::Word(<$ty as $crate::case::params::Word>::WORDS);
            fn value(&self) -> Option<$crate::case::params::Value> {
                Some($crate::case::params::Value::Word(
                    $crate::case::params::Word::word(*self),
                ))
            }
            fn put(&mut self, v: $crate::case::params::Value, name: &str) -> Result<(), String> {
                *self = $crate::case::params::word_of::<$ty>(v, name)?;
                Ok(())
            }
        }
        impl $crate::case::params::IntoValue for $ty {
            fn into_value(self) -> $crate::case::params::Value {
                $crate::case::params::Value::Word($crate::case::params::Word::word(self))
            }
        }
    };
}

/// The variant of word field `T` that `v` spells; the error says what is allowed.
pub fn word_of<T: Word>(v: Value, name: &str) -> Result<T, String> {
    match v {
        Value::Word(w) => T::from_word(w),
        _ => None,
    }
    .ok_or_else(|| format!("{name} = {}: expected {}", v.toml_text(), quoted(T::WORDS)))
}

/// A switch: `false` (off) or `true`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Switch {
    False,
    True,
}
word_field!(Switch { False = "false", True = "true" });
word_field!(Layout {
    Bore = "bore",
    Journal = "journal"
});

impl Field for bool {
    const KIND: Kind = Kind::Word(Switch::WORDS);
    fn value(&self) -> Option<Value> {
        Some(self.into_value())
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        *self = word_of::<Switch>(v, name)? == Switch::True;
        Ok(())
    }
}

impl IntoValue for bool {
    fn into_value(self) -> Value {
        Value::Word(if self { "true" } else { "false" })
    }
}

/// The synchronous-rejection phase (MODEL.md §3c): degrees, or `"auto"`.
impl Field for NotchPhase {
    const KIND: Kind = Kind::NumberOr(&["auto"]);
    fn value(&self) -> Option<Value> {
        Some(self.into_value())
    }
    fn put(&mut self, v: Value, name: &str) -> Result<(), String> {
        *self = match v {
            Value::Num(x) => NotchPhase::Deg(x),
            Value::Word("auto") => NotchPhase::Auto,
            other => {
                return Err(format!(
                    "{name} = {}: expected {}",
                    other.toml_text(),
                    Self::KIND.name()
                ));
            }
        };
        Ok(())
    }
}

impl IntoValue for NotchPhase {
    fn into_value(self) -> Value {
        match self {
            NotchPhase::Deg(x) => Value::Num(x),
            NotchPhase::Auto => Value::Word("auto"),
        }
    }
}

/// A resolved value as a [`Value`].
pub trait IntoValue {
    /// The value.
    fn into_value(self) -> Value;
}
impl IntoValue for f64 {
    fn into_value(self) -> Value {
        Value::Num(self)
    }
}
impl IntoValue for u32 {
    fn into_value(self) -> Value {
        Value::Num(self as f64)
    }
}
impl IntoValue for MaterialKind {
    fn into_value(self) -> Value {
        Value::Material(self)
    }
}

/// An entry's optional `needs`: `None` when left out.
macro_rules! needs {
    () => {
        None
    };
    ($n:expr) => {
        Some($n)
    };
}

/// Builds [`PARAMS`]: one entry per [`CaseParams`] field (the entry's name is the field's).
macro_rules! param_table {
    ($(
        $field:ident : $ty:ty {
            flag: $flag:literal, value: $vn:literal, unit: $unit:literal,
            doc: $doc:literal, default: $default:literal,
            limit: $limit:expr, $(needs: $needs:expr,)? label: ($label:literal, $scale:expr),
            resolved: |$p:ident, $c:ident| $get:expr $(,)?
        }
    ),* $(,)?) => {
        /// Every case parameter, in sweep-file and `cases.csv` order (see the module doc).
        pub const PARAMS: &[ParamSpec] = &[$(
            ParamSpec {
                name: stringify!($field),
                flag: $flag,
                value_name: $vn,
                kind: <$ty as Field>::KIND,
                unit: $unit,
                doc: $doc,
                default: $default,
                limit: $limit,
                needs: needs!($($needs)?),
                label: ($label, $scale),
                raw: {
                    fn raw(p: &CaseParams) -> Option<Value> {
                        let f: &$ty = &p.$field;
                        f.value()
                    }
                    raw
                },
                set: {
                    fn set(p: &mut CaseParams, v: Value) -> Result<(), String> {
                        let f: &mut $ty = &mut p.$field;
                        f.put(v, stringify!($field))
                    }
                    set
                },
                get: {
                    #[allow(unused_variables)]
                    fn get($p: &CaseParams, $c: &Case) -> Value {
                        IntoValue::into_value($get)
                    }
                    get
                },
            },
        )*];
    };
}

param_table! {
    p_a_per_m: f64 {
        flag: "--p", value: "A_PER_M", unit: "A/m",
        doc: "Proportional gain P of the PD controllers", default: "12039 (Table 5)",
        limit: limit(End::Incl(-1e9), End::Incl(1e9), "any sign: a negative gain is a valid, unstable design; 1e9 A/m (1 A per nm, 10^5 times the paper's) saturates the amplifier at any displacement"),
        label: ("P gain (A/m)", 1.0),
        resolved: |p, c| c.ctrl.p_a_per_m,
    },
    d_as_per_m: f64 {
        flag: "--d", value: "AS_PER_M", unit: "A s/m",
        doc: "Derivative gain D of the PD controllers", default: "111 (Table 5)",
        limit: limit(End::Incl(-1e7), End::Incl(1e7), "any sign: a negative gain is a valid, unstable design; 1e7 A s/m is 10^5 times the paper's"),
        label: ("D gain (A·s/m)", 1.0),
        resolved: |p, c| c.ctrl.d_as_per_m,
    },
    tau_d_s: f64 {
        flag: "--tau-d", value: "S", unit: "s",
        doc: "Time constant of the derivative filter; must be >= dt_s / 2.785 (the filter's RK4 step is unstable beyond dt_s / tau_d_s = 2.785)", default: "3.3e-3 (Table 5)",
        limit: limit(End::Incl(1e-9), End::Incl(1e3), "the filter divides by it; from 1 ns (the shortest dt_s) to 1000 s (longer than any run)"),
        label: ("derivative filter τ_d (ms)", 1e3),
        resolved: |p, c| c.ctrl.tau_d_s,
    },
    i0_a: f64 {
        flag: "--i0", value: "A", unit: "A",
        doc: "Bias current of every coil", default: "2.5 (Table 3)",
        limit: limit(End::Incl(0.0), End::Incl(1e4), "a coil current is a magnitude, at most 10 kA (10^3 times the paper's amplifier); i_sat_a must be >= it"),
        label: ("bias current i_0 (A)", 1.0),
        resolved: |p, c| c.ctrl.i0_a,
    },
    i_sat_a: f64 {
        flag: "--i-sat", value: "A", unit: "A",
        doc: "Amplifier limit: coil currents are clamped to [0, i_sat_a]; must be >= i0_a",
        default: "10 (Sec. 5.1: the 300 N step saturates at 10 A)",
        limit: limit(End::Incl(1e-3), End::Incl(1e4), "the amplifier must pass the bias current; from 1 mA to 10 kA, as i0_a"),
        label: ("saturation current i_sat (A)", 1.0),
        resolved: |p, c| c.ctrl.i_sat_a,
    },
    force_n: f64 {
        flag: "--force", value: "N", unit: "N",
        doc: "Step force along x at the centre of mass (step scenario only)",
        default: "100",
        limit: limit(End::Incl(-1e7), End::Incl(1e7), "any sign: the direction of the step; 10 MN is 10^5 times the paper's largest step"),
        needs: Needs { when: When::Scenario(Scenario::Step), what: "sets the force of the step", why: "an unbalance case never steps" },
        label: ("step force (N)", 1.0),
        resolved: |p, c| c.force_n,
    },
    t_step_s: f64 {
        flag: "--t-step", value: "S", unit: "s",
        doc: "Time of the force step; must be < t_end_s and a whole number of dt_s",
        default: "0.010",
        limit: step_grid(limit(End::Incl(0.0), End::Incl(1e5), "a time from the start of the run, at most the longest t_end_s"), "a whole number of dt_s"),
        needs: Needs { when: When::Scenario(Scenario::Step), what: "sets the time of the force step", why: "an unbalance case never steps" },
        label: ("step time (s)", 1.0),
        resolved: |p, c| c.t_step_s,
    },
    rpm: Option<f64> {
        flag: "--rpm", value: "R", unit: "rpm",
        doc: "Spin speed; at most one ring hop per time step",
        default: "0 (step); 18000 (unbalance, paper rotor) or the rotor's maximum speed (unbalance with beta set)",
        limit: limit(End::Incl(0.0), End::Incl(1e6), "the rotor turns one way, from +x towards +y; 1e6 rpm is over 35 times the burst speed of every rotor of the sizing (at most about 27,300 rpm, eq. 5)"),
        label: ("speed (rpm)", 1.0),
        resolved: |p, c| c.rpm,
    },
    unbalance_scale: f64 {
        flag: "--unbalance-scale", value: "X", unit: "-",
        doc: "Multiplier of the unbalance forces", default: "1",
        limit: limit(End::Incl(0.0), End::Incl(1e6), "a multiplier of the ISO 1940 unbalance, at most 1e6 (beyond any grade)"),
        label: ("unbalance scale (-)", 1.0),
        resolved: |p, c| c.unbalance_scale,
    },
    balance_grade_mm_s: f64 {
        flag: "--balance-grade", value: "MM_S", unit: "mm/s",
        doc: "ISO 1940 balance grade G of the rotor", default: "6.3",
        limit: limit(End::Incl(0.0), End::Incl(4000.0), "a grade is a speed magnitude; ISO 1940 grades end at G 4000"),
        label: ("balance grade G (mm/s)", 1.0),
        resolved: |p, c| p.balance_grade_mm_s,
    },
    beta: Option<f64> {
        flag: "--beta", value: "B", unit: "-",
        doc: "Radius ratio r_i/r_o of the flywheel; when set, h comes from eq. (8) unless height_m is set",
        default: "0.9 (paper rotor, h = 0.6 m)",
        limit: limit(End::Excl(0.0), End::Incl(0.999), "an annulus: 0 < r_i < r_o; at 0.999 eq. (8) already asks for a 52 m tall rotor (h grows as 1 / (1 - beta^4))"),
        label: ("β = r_i / r_o (-)", 1.0),
        resolved: |p, c| c.design.beta,
    },
    height_m: Option<f64> {
        flag: "--height", value: "M", unit: "m",
        doc: "Flywheel height h", default: "0.600 (paper rotor); eq. (8) when beta is set",
        limit: limit(End::Incl(1e-3), End::Incl(100.0), "a length, from 1 mm to 100 m (the rotor's radius is 150 mm)"),
        label: ("height h (mm)", 1e3),
        resolved: |p, c| c.design.h_m,
    },
    material: MaterialKind {
        flag: "--material", value: "NAME", unit: "-",
        doc: "Rotor material: ja (Jiles-Atherton, Table 6) or linear (B = mu0 mu_r H)",
        default: "ja",
        limit: any("a name"),
        label: ("material", 1.0),
        resolved: |p, c| c.material_kind,
    },
    mu_r: f64 {
        flag: "--mu-r", value: "MU_R", unit: "-",
        doc: "Relative permeability of the linear material (B = mu0 mu_r H), in its time step and its linear analysis; ja cases never read it",
        default: "13",
        limit: limit(End::Incl(1.0), End::Incl(1e6), "the rotor is iron, not diamagnetic; 1e6 is about the most permeable alloy's"),
        needs: Needs { when: When::Material(MaterialKind::Linear), what: "sets the permeability of the linear material", why: "a Jiles–Atherton case never reads it, nor does its linear analysis, which takes chords of its loop" },
        label: ("linear μ_r (-)", 1.0),
        resolved: |p, c| p.mu_r,
    },
    n_cells: u32 {
        flag: "--n-cells", value: "N", unit: "-",
        doc: "Ring elements per bearing (the rotor material's memory under the 4 magnets)",
        default: "4",
        limit: Limit {
            lo: End::Incl(4.0),
            hi: End::Incl(super::MAX_N_CELLS as f64),
            multiple_of: 4,
            or_zero: false,
            on_step_grid: None,
            why: "the 4 magnets of a bearing share the ring equally; 64 is the kernel's ring size",
        },
        label: ("material cells n_cells (-)", 1.0),
        resolved: |p, c| c.n_cells,
    },
    clearance_m: Option<f64> {
        flag: "--clearance", value: "M", unit: "m",
        doc: "Touchdown (retainer) clearance; must be <= g0_m. Given explicitly it stays fixed while g0_m varies (it wins over the default)",
        default: "g0_m - 10e-6",
        limit: limit(End::Incl(1e-7), End::Incl(0.1), "a gap of at least 0.1 µm (a smaller one rounds to 0 in the f32 kernel) and at most the largest g0_m"),
        label: ("clearance (mm)", 1e3),
        resolved: |p, c| c.clearance_m,
    },
    t_end_s: Option<f64> {
        flag: "--t-end", value: "S", unit: "s",
        doc: "Simulated time; a whole number of dt_s, at most 2^31 steps",
        default: "0.4 (step) or 0.5 (unbalance)",
        limit: step_grid(limit(End::Excl(0.0), End::Incl(1e5), "a run of at least one step, at most 1e5 s (about 28 hours)"), "a whole number of dt_s"),
        label: ("t_end (s)", 1.0),
        resolved: |p, c| c.t_end_s,
    },
    dt_s: f64 {
        flag: "--dt", value: "S", unit: "s",
        doc: "Time step of the RK4 integration; must be <= 2.785 tau_d_s (the derivative filter's RK4 stability limit)", default: "1e-5",
        limit: step_grid(limit(End::Incl(1e-9), End::Incl(1e-2), "time runs forward; from 1 ns to 10 ms (the derivative filter and the bearing modes have ms time scales, which a longer RK4 step cannot follow)"), "t_end_s, t_step_s and delay_s are whole numbers of it"),
        label: ("time step dt (µs)", 1e6),
        resolved: |p, c| c.dt_s,
    },
    g0_m: f64 {
        flag: "--g0", value: "M", unit: "m",
        doc: "Nominal air gap g0 of the electromagnets", default: "0.8e-3 (Table 3)",
        limit: limit(End::Incl(1e-6), End::Incl(0.1), "the load line divides by the gap; from 1 µm to 100 mm (2/3 of the rotor's radius)"),
        label: ("nominal gap g_0 (mm)", 1e3),
        resolved: |p, c| c.magnet.g0_m,
    },
    turns: f64 {
        flag: "--turns", value: "N", unit: "-",
        doc: "Turns N per electromagnet", default: "174 (Table 3)",
        limit: limit(End::Incl(1.0), End::Incl(1e5), "at least one turn, at most 1e5 (the paper's coil has 174): far above, the load line's N^2 A_p mu0 overflows f32 on the GPU (and f64 from about 1e154 turns)"),
        label: ("coil turns N (-)", 1.0),
        resolved: |p, c| c.magnet.turns,
    },
    ja_alpha: f64 {
        flag: "--ja-alpha", value: "ALPHA", unit: "-",
        doc: "Jiles-Atherton interdomain coupling alpha (H_eff = H + alpha M); the load-line solve is unique while alpha X < 1 along the path (MODEL.md §4)",
        default: "0.15 (Table 6)",
        limit: limit(End::Incl(0.0), End::Excl(1.0), "a coupling fraction, not negative; alpha >= 1 feeds back more than the applied field"),
        label: ("JA α (-)", 1.0),
        resolved: |p, c| p.ja_alpha,
    },
    ja_c: f64 {
        flag: "--ja-c", value: "C", unit: "-",
        doc: "Jiles-Atherton reversibility c", default: "0.20 (Table 6)",
        limit: limit(End::Incl(0.0), End::Excl(1.0), "a fraction; M_irr = (M - c M_an) / (1 - c) divides by 1 - c"),
        label: ("JA c (-)", 1.0),
        resolved: |p, c| p.ja_c,
    },
    ja_a_a_per_m: f64 {
        flag: "--ja-a", value: "A_PER_M", unit: "A/m",
        doc: "Jiles-Atherton Langevin shape parameter a", default: "9.94e4 (Table 6)",
        limit: limit(End::Incl(100.0), End::Incl(1e8), "L(H_eff / a) divides by it; from 100 A/m (below, the loop is nearly a step and the load-line solves of the paper's bearing start failing) to 1e8 A/m (the paper's is 9.94e4)"),
        label: ("JA a (kA/m)", 1e-3),
        resolved: |p, c| p.ja_a_a_per_m,
    },
    ja_k_a_per_m: f64 {
        flag: "--ja-k", value: "A_PER_M", unit: "A/m",
        doc: "Jiles-Atherton pinning coefficient k", default: "5.16e4 (Table 6)",
        limit: limit(End::Incl(100.0), End::Incl(1e8), "eq. (19) divides by it; from 100 A/m (below, the load-line solves of the paper's bearing start failing) to 1e8 A/m (the paper's is 5.16e4)"),
        label: ("JA k (kA/m)", 1e-3),
        resolved: |p, c| p.ja_k_a_per_m,
    },
    ja_ms_a_per_m: f64 {
        flag: "--ja-ms", value: "A_PER_M", unit: "A/m",
        doc: "Jiles-Atherton saturation magnetisation M_s", default: "2.02e6 (Table 6)",
        limit: limit(End::Incl(1e3), End::Incl(1e7), "a magnetisation magnitude; 1e7 A/m (mu0 M_s = 12.6 T) is over five times any ferromagnet's"),
        label: ("JA M_s (MA/m)", 1e-6),
        resolved: |p, c| p.ja_ms_a_per_m,
    },
    a_p_m2: f64 {
        flag: "--a-p", value: "M2", unit: "m^2",
        doc: "Pole area A_p of an electromagnet (force A_p B^2 / mu0, eq. 23)",
        default: "2010e-6 (Table 3)",
        limit: limit(End::Incl(1e-8), End::Incl(1.0), "an area, from 0.01 mm^2 to 1 m^2 (the whole outer surface of the paper's rotor is 0.57 m^2)"),
        label: ("pole area A_p (mm²)", 1e6),
        resolved: |p, c| c.magnet.a_p_m2,
    },
    l_r_m: f64 {
        flag: "--l-r", value: "M", unit: "m",
        doc: "Flux path length l_r in the rotor (load line eq. 17)", default: "36e-3 (Table 3)",
        limit: limit(End::Incl(0.0), End::Incl(10.0), "lambda = l_r / (2 g) >= 0 keeps the load-line residual increasing in H; at most 10 m"),
        label: ("rotor path l_r (mm)", 1e3),
        resolved: |p, c| c.magnet.l_r_m,
    },
    youngs_modulus_pa: f64 {
        flag: "--youngs-modulus", value: "PA", unit: "Pa",
        doc: "Young's modulus E of the rotor, for the shell modes only (MODEL.md §10; every shell frequency scales with sqrt(E)); not used by the time step",
        default: "200e9 (an assumption: the paper gives none)",
        limit: limit(End::Incl(50e9), End::Incl(500e9), "structural metals span about 70-410 GPa; the range also catches a value typed in GPa (200 GPa is 200e9)"),
        label: ("Young's modulus E (GPa)", 1e-9),
        resolved: |p, c| c.youngs_modulus_pa,
    },
    sensor_cutoff_hz: f64 {
        flag: "--sensor-cutoff", value: "HZ", unit: "Hz",
        doc: "Cutoff f_s of the displacement sensors' first-order low-pass (MODEL.md §3b); 0: ideal sensor. 2 pi f_s dt must stay <= 2.5 (the RK4 step of the filter state)",
        default: "0 (none)",
        limit: off_or_normal(1e8, "a frequency, 0 switches the low-pass off; from 1.2e-38 (f32's smallest normal number: below, the f32 kernel would switch it off on the f32 GPU path only) to 100 MHz, far above any displacement sensor (eddy-current probes: 10-100 kHz; the rule 2 pi f_s dt <= 2.5 is checked per case)"),
        label: ("sensor cutoff f_s (kHz)", 1e-3),
        resolved: |p, c| c.chain.sensor_cutoff_hz,
    },
    delay_s: f64 {
        flag: "--delay", value: "S", unit: "s",
        doc: "Sensing/computation delay of the digital controller (MODEL.md §3b): a whole number n_d of steps dt_s (within 1e-6), n_d <= 64",
        default: "0 (none)",
        limit: step_grid(limit(End::Incl(0.0), End::Incl(0.64), "a delay, not a prediction; at most 64 steps of the largest dt_s (10 ms)"), "a whole number of dt_s"),
        label: ("delay t_delay (µs)", 1e6),
        resolved: |p, c| c.chain.delay_s,
    },
    amp_bandwidth_hz: f64 {
        flag: "--amp-bandwidth", value: "HZ", unit: "Hz",
        doc: "Bandwidth f_a of the current amplifiers' first-order lag (MODEL.md §3b, zero-order hold); 0: ideal current source",
        default: "0 (none)",
        limit: off_or_normal(1e9, "a frequency, 0 switches the lag off; from 1.2e-38 (f32's smallest normal number: below, the f32 kernel would switch it off on the f32 GPU path only) to 1 GHz, where exp(-2 pi f_a dt) is already 0 at the smallest dt (an ideal source)"),
        label: ("amplifier bandwidth f_a (kHz)", 1e-3),
        resolved: |p, c| c.chain.amp_bandwidth_hz,
    },
    v_dc_v: f64 {
        flag: "--v-dc", value: "V", unit: "V",
        doc: "Amplifier supply voltage V_dc: the coil currents slew at most V_dc / l_coil_h (MODEL.md §3b); 0: no slew limit",
        default: "0 (none)",
        limit: off_or_normal(1e6, "a supply voltage, 0 switches the slew limit off; from 1.2e-38 (f32's smallest normal number: below, the f32 kernel would switch it off on the f32 GPU path only) to 1 MV, beyond any amplifier"),
        label: ("supply voltage V_dc (V)", 1.0),
        resolved: |p, c| c.chain.v_dc_v,
    },
    l_coil_h: Option<f64> {
        flag: "--l-coil", value: "H", unit: "H",
        doc: "Coil inductance L_coil of the slew limit (MODEL.md §3b); used only with v_dc_v > 0",
        default: "mu0 N^2 A_p / (2 g0_m + l_r_m / mu_inc), mu_inc the material's relative incremental permeability at the bias point (MODEL.md §12): JA about 7 mH with Table 3, linear mu_r (17.5 mH)",
        limit: limit(End::Incl(1e-9), End::Incl(1e3), "an inductance, 1 nH to 1 kH: the slew limit divides by it, and V_dc / L_coil stays finite in f32"),
        needs: Needs { when: When::Positive("v_dc_v"), what: "sets the coil inductance of the slew limit", why: "with no supply voltage there is no slew limit, MODEL.md §3b" },
        label: ("coil inductance L_coil (mH)", 1e3),
        resolved: |p, c| c.chain.l_coil_h,
    },
    i_gain_a_per_m_s: f64 {
        flag: "--i-gain", value: "A_PER_M_S", unit: "A/(m s)",
        doc: "Integral gain I of the controllers (MODEL.md §3c): a state w' = s_c per loop (per mode with modal gains), i_c gains -I w; conditional-integration anti-windup; 0: PD",
        default: "0 (off)",
        limit: off_or_normal(1e11, "an integral gain, 0 switches it off; a negative I pushes the rotor away from the centre (unstable with any P > 0), not a design; from 1.2e-38 (f32's smallest normal number: below, the f32 kernel would switch it off on the f32 GPU path only) to 1e11 A/(m s) (10^7 s^-1 times the paper's P, an integrator far faster than the bearing)"),
        label: ("integral gain I (A/(m·s))", 1.0),
        resolved: |p, c| c.control.i_gain_a_per_m_s,
    },
    p_tilt_a_per_m: Option<f64> {
        flag: "--p-tilt", value: "A_PER_M", unit: "A/m",
        doc: "Proportional gain P_tilt of the tilt (conical) mode delta = (s_B - s_A)/2 (MODEL.md §3c modal gains; the cylindrical mode sigma keeps P, D); set together with d_tilt_as_per_m",
        default: "unset (decentralised loops of §3: the tilt mode sees P)",
        limit: limit(End::Incl(-1e9), End::Incl(1e9), "as p_a_per_m: any sign, a negative gain is a valid, unstable design; 1e9 A/m saturates the amplifier at any displacement"),
        label: ("tilt P gain (A/m)", 1.0),
        resolved: |p, c| c.control.tilt.map_or(c.ctrl.p_a_per_m, |t| t.p_a_per_m),
    },
    d_tilt_as_per_m: Option<f64> {
        flag: "--d-tilt", value: "AS_PER_M", unit: "A s/m",
        doc: "Derivative gain D_tilt of the tilt mode (MODEL.md §3c, filter tau_d_s); set together with p_tilt_a_per_m",
        default: "unset (decentralised loops of §3: the tilt mode sees D)",
        limit: limit(End::Incl(-1e7), End::Incl(1e7), "as d_as_per_m: any sign, a negative gain is a valid, unstable design; 1e7 A s/m is 10^5 times the paper's D"),
        label: ("tilt D gain (A·s/m)", 1.0),
        resolved: |p, c| c.control.tilt.map_or(c.ctrl.d_as_per_m, |t| t.d_as_per_m),
    },
    cross_feedback: f64 {
        flag: "--cross-feedback", value: "KAPPA", unit: "-",
        doc: "Gyroscopic cross-feedback gain kappa of the tilt velocity (MODEL.md §3c): i_delta,x += kappa Omega I_p delta_dot_y / (2 b^2 k_i), i_delta,y -= kappa Omega I_p delta_dot_x / (2 b^2 k_i); 1 cancels the gyroscopic coupling, 0: off; inert at standstill",
        default: "0 (off)",
        limit: limit(End::Incl(-10.0), End::Incl(10.0), "1 cancels the gyroscopic coupling, -1 doubles it (a sign check); beyond 10 times the coupling the loop only adds an artificial gyroscopic effect; |kappa| below 1.2e-38 other than 0 is refused per case (f32 would switch it off on the GPU only)"),
        label: ("cross-feedback κ (-)", 1.0),
        resolved: |p, c| c.control.cross_feedback,
    },
    cross_feedback_tau_s: f64 {
        flag: "--cross-feedback-tau", value: "S", unit: "s",
        doc: "Time constant of the cross-feedback's derivative filter, one state per plane (MODEL.md §3c); must be >= dt_s / 2.785 (its RK4 step, as tau_d_s)",
        default: "1e-4 (the PD filter's 3.3 ms would give the derivative 0.3 of its size, 73 degrees late, at the paper's 155 Hz nutation)",
        limit: limit(End::Incl(1e-9), End::Incl(1e3), "the filter divides by it; from 1 ns (the shortest dt_s) to 1000 s (longer than any run)"),
        needs: Needs { when: When::NonZero("cross_feedback"), what: "sets the cross-feedback's derivative filter", why: "with kappa = 0 there is no cross-feedback, MODEL.md §3c" },
        label: ("cross-feedback filter τ_x (ms)", 1e3),
        resolved: |p, c| c.control.cross_feedback_tau_s,
    },
    notch_gain_per_s: f64 {
        flag: "--notch-gain", value: "PER_S", unit: "1/s",
        doc: "Gain epsilon of the synchronous unbalance rejection (generalised notch, MODEL.md §3c): per loop s_hat = a cos th + b sin th, [a', b'] = 2 epsilon R(phi) [e cos th, e sin th], the controller sees e = s_c - s_hat; 0: off; inert at standstill (allowed there). 2 epsilon dt_s must stay <= 2.5 (its RK4 step)",
        default: "0 (off)",
        limit: off_or_normal(1e6, "an adaptation rate, 0 switches the notch off; from 1.2e-38 (f32's smallest normal number: below, the f32 kernel would switch it off on the f32 GPU path only) to 1e6 1/s (the estimator's time constant 1 µs, far faster than any rotation; the rule 2 epsilon dt <= 2.5 is checked per case)"),
        label: ("notch gain ε (1/s)", 1.0),
        resolved: |p, c| c.control.notch_gain_per_s,
    },
    notch_phase_deg: NotchPhase {
        flag: "--notch-phase", value: "DEG|auto", unit: "deg",
        doc: "Phase phi of the synchronous-rejection estimator (MODEL.md §3c): the rotation R(phi) of its update; \"auto\": the phase of the loop's sensitivity S(j Omega) at the case's speed, from the linear model before the run (Herzog's condition); cases.csv holds the degrees used",
        default: "0 (\"auto\": from the linear model)",
        limit: limit(End::Incl(-180.0), End::Incl(180.0), "a phase, one turn from -180 to 180 degrees"),
        needs: Needs { when: When::Positive("notch_gain_per_s"), what: "sets the phase of the synchronous rejection", why: "with notch_gain_per_s = 0 there is no notch, MODEL.md §3c" },
        label: ("notch phase φ (°)", 1.0),
        resolved: |p, c| match c.control.notch_phase {
            crate::physics::control::NotchPhase::Deg(d) => d,
            crate::physics::control::NotchPhase::Auto => c.control.notch_phase_rad.to_degrees(),
        },
    },
    r_coil_ohm: f64 {
        flag: "--r-coil", value: "OHM", unit: "ohm",
        doc: "Resistance of one coil, for copper_loss_w and self_discharge_pct_per_h only (MODEL.md §12); the dynamics never read it",
        default: "0.5 (an assumption: the paper gives none)",
        limit: limit(End::Incl(0.0), End::Incl(1e3), "a resistance, 0 for superconducting coils; at most 1 kohm, far above any bearing coil (a 174-turn coil of 1 mm^2 copper is about 0.1-1 ohm)"),
        label: ("coil resistance r_coil (Ω)", 1.0),
        resolved: |p, c| c.losses.r_coil_ohm,
    },
    backup: bool {
        flag: "--backup", value: "BOOL", unit: "-",
        doc: "Backup (catcher) bearings of MODEL.md §11: true adds per bearing plane the contact of a ring (normal spring-damper, Coulomb friction) to every RK4 stage; the case goes on through contact, pole touchdown still ends it. false: none (§7 exactly)",
        default: "false (none); true in the failure scenario, which refuses false",
        limit: any("a switch"),
        label: ("backup bearings", 1.0),
        resolved: |p, c| c.backup.on,
    },
    backup_clearance_m: Option<f64> {
        flag: "--backup-clearance", value: "M", unit: "m",
        doc: "Radial clearance c_b of the backup rings (MODEL.md §11); must be < clearance_m (the ring catches the rotor before the poles)",
        default: "g0_m / 2",
        limit: limit(End::Incl(1e-7), End::Incl(0.1), "a gap of at least 0.1 µm (a smaller one rounds to 0 in the f32 kernel) and at most the largest clearance_m"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the clearance of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup clearance c_b (mm)", 1e3),
        resolved: |p, c| c.backup.clearance_m,
    },
    backup_stiffness_n_per_m: f64 {
        flag: "--backup-stiffness", value: "N_PER_M", unit: "N/m",
        doc: "Contact stiffness k_b of a backup ring (MODEL.md §11); the contact period 2 pi sqrt(m_eff / k_b) must span at least 50 steps dt_s",
        default: "1e8",
        limit: limit(End::Excl(0.0), End::Incl(1e12), "a stiffness > 0: a negative one would pull the rotor into the ring; 1e12 N/m is 10^3 times a steel ring's (the step rule then asks for dt_s of a few ns)"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the contact stiffness of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup stiffness k_b (N/m)", 1.0),
        resolved: |p, c| c.backup.stiffness_n_per_m,
    },
    backup_damping_ns_per_m: f64 {
        flag: "--backup-damping", value: "NS_PER_M", unit: "N s/m",
        doc: "Contact damping c_k of a backup ring (MODEL.md §11): F_n = max(0, k_b d + c_k d')",
        default: "1e3",
        limit: limit(End::Incl(0.0), End::Incl(1e7), "a damper dissipates: not negative; 1e7 N s/m is far above critical damping of the default contact (1.1e5)"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the contact damping of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup damping c_k (N·s/m)", 1.0),
        resolved: |p, c| c.backup.damping_ns_per_m,
    },
    backup_mu: f64 {
        flag: "--backup-mu", value: "MU", unit: "-",
        doc: "Coulomb friction coefficient mu between rotor and backup ring (MODEL.md §11), regularised as tanh(v_s / 1e-3 m/s)",
        default: "0.1",
        limit: limit(End::Incl(0.0), End::Incl(2.0), "a friction coefficient: 0 (frictionless) up to 2, above any dry metal pair (steel on steel about 0.8)"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the friction of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup friction μ (-)", 1.0),
        resolved: |p, c| c.backup.mu,
    },
    backup_radius_m: Option<f64> {
        flag: "--backup-radius", value: "M", unit: "m",
        doc: "Radius R_b of the rotor surface that meets the backup ring (MODEL.md §11): the slip is Omega R_b",
        default: "r_i (the rotor's bore)",
        limit: limit(End::Incl(1e-3), End::Incl(1.0), "a radius from 1 mm to 1 m (the rotor's outer radius is 150 mm)"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the contact radius of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup radius R_b (mm)", 1e3),
        resolved: |p, c| c.backup.radius_m,
    },
    backup_layout: Layout {
        flag: "--backup-layout", value: "NAME", unit: "-",
        doc: "Backup layout (MODEL.md §11): bore (the rotor's bore around a fixed ring, the seed's outer rotor: friction drives a forward whirl) or journal (a journal inside the ring: backward whirl)",
        default: "bore",
        limit: any("a name"),
        needs: Needs { when: When::Word("backup", "true"), what: "sets the layout of the backup rings", why: "without backup bearings there is no ring, MODEL.md §11" },
        label: ("backup layout", 1.0),
        resolved: |p, c| c.backup.layout,
    },
    t_fail_s: f64 {
        flag: "--t-fail", value: "S", unit: "s",
        doc: "Failure scenario: time of the power loss, from which every coil command is 0 (MODEL.md §11); must be < t_end_s and a whole number of dt_s",
        default: "0.05",
        limit: step_grid(limit(End::Incl(0.0), End::Incl(1e5), "a time from the start of the run, at most the longest t_end_s"), "a whole number of dt_s"),
        needs: Needs { when: When::Scenario(Scenario::Failure), what: "sets the time of the power loss", why: "only the failure scenario loses power" },
        label: ("failure time t_fail (s)", 1.0),
        resolved: |p, c| c.t_fail_s,
    },
    between_poles: BetweenPoles {
        flag: "--between-poles", value: "WORD", unit: "-",
        doc: "What a ring element does between the poles (MODEL.md §12): \"keep\" its state (§6), or \"relax\": an element leaving a magnet is taken along its JA path to H = 0 (work counted in hysteresis_loss_w), the homopolar pole-passing loop; \"relax\" needs n_cells >= 8",
        default: "keep",
        limit: any("a word"),
        label: ("between poles", 1.0),
        resolved: |p, c| c.losses.between_poles,
    },
}

crate::word_field!(BetweenPoles { Keep = "keep", Relax = "relax" });

/// Number of [`PARAMS`] entries whose columns sit between `scenario` and the derived rotor
/// columns of `cases.csv`; later entries were added after the format was fixed and their
/// columns come after every other column.
pub const CASE_BLOCK: usize = 20;

/// Number of [`PARAMS`] entries written before the shell-mode columns; later entries (the
/// sensor and amplifier chain, issue 14) come after every other column of a plain sweep, so
/// the columns of older files keep their positions.
pub const SHELL_BLOCK: usize = 28;

/// Number of [`PARAMS`] entries written before the late block: the entries from here on (the
/// controller elements, backup bearings and losses of issues 24-26, MODEL.md §3c, §11, §12)
/// come after every other column of a plain sweep, followed by the metrics from
/// [`crate::metrics::LATE_METRIC_BLOCK`] on, so the columns of older files keep their
/// positions and an older file's row is a prefix of the new one.
pub const LATE_BLOCK: usize = 33;
const _: () = assert!(
    LATE_BLOCK <= PARAMS.len() && SHELL_BLOCK <= LATE_BLOCK,
    "LATE_BLOCK lies inside the table, after SHELL_BLOCK"
);

impl ParamSpec {
    /// The `cases.csv` text of value `v` (shortest round-trip decimal; whole numbers without a
    /// fraction; material names).
    pub fn text(&self, v: Value) -> String {
        match (self.kind, v) {
            (_, Value::Material(m)) => m.name().to_string(),
            (_, Value::Word(w)) => w.to_string(),
            (Kind::Whole, Value::Num(x)) => format!("{}", x as u64),
            (_, Value::Num(x)) => fmt_f64(x),
        }
    }

    /// Reads text (a `cases.csv` field or a command-line value) as a value of this parameter.
    pub fn parse_text(&self, s: &str) -> Result<Value, Error> {
        let s = s.trim();
        match self.kind {
            Kind::Material => MaterialKind::parse(s).map(Value::Material),
            Kind::Word(words) => words
                .iter()
                .find(|w| **w == s)
                .map(|w| Value::Word(w))
                .ok_or_else(|| Error::param(self.name, s, self.kind.name())),
            Kind::NumberOr(words) if words.contains(&s) => Ok(Value::Word(
                words.iter().find(|w| **w == s).expect("contains"),
            )),
            _ => s.parse::<f64>().map(Value::Num).map_err(|_| {
                Error::param(
                    self.name,
                    s,
                    format!("a {} ({})", self.kind.name(), self.unit),
                )
            }),
        }
    }

    /// Checks the value as set in `p` against [`Self::limit`] (a derived default is not
    /// checked here).
    pub fn check(&self, p: &CaseParams) -> Result<(), Error> {
        match (self.raw)(p) {
            Some(Value::Num(x)) => self.limit.check(self.name, x),
            _ => Ok(()),
        }
    }

    /// The help line of the command-line flag.
    pub fn help(&self) -> String {
        let unit = if self.unit == "-" {
            String::new()
        } else {
            format!(" [{}]", self.unit)
        };
        let allowed = match self.kind {
            Kind::Material => String::new(),
            Kind::Word(words) => format!("; allowed: {}", quoted(words)),
            Kind::NumberOr(words) => {
                format!("; allowed: {} or {}", self.limit.allowed(), quoted(words))
            }
            Kind::Number | Kind::Whole => format!("; allowed: {}", self.limit.allowed()),
        };
        format!("{}{unit}; default {}{allowed}", self.doc, self.default)
    }
}

/// The spec of parameter `name`.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    PARAMS.iter().find(|p| p.name == name)
}

/// The picture label of column `name` and the factor its values are multiplied by for the
/// axis (the table's `label`); a name outside the table is its own label, factor 1.
pub fn label(name: &str) -> (String, f64) {
    match spec(name) {
        Some(s) => (s.label.0.to_string(), s.label.1),
        None => (name.to_string(), 1.0),
    }
}

/// The command-line flag of parameter `name` (`scenario`, a sweep-level setting, included).
pub fn flag_of(name: &str) -> Option<&'static str> {
    if name == "scenario" {
        return Some("--scenario");
    }
    spec(name).map(|s| s.flag)
}

/// The list of known names, for error messages.
pub fn known_names() -> String {
    PARAMS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
}

/// Every entry's own range, on the values as set in `p`, in table order.
pub(crate) fn check_all(p: &CaseParams) -> Result<(), Error> {
    PARAMS.iter().try_for_each(|s| s.check(p))
}

/// Reads a TOML value as a value of parameter `spec`; the error says what is allowed.
pub fn from_toml(spec: &ParamSpec, v: &toml::Value) -> Result<Value, String> {
    let found = v.type_str();
    match (spec.kind, v) {
        (Kind::Material, toml::Value::String(s)) => MaterialKind::parse(s)
            .map(Value::Material)
            .map_err(|_| format!("unknown material \"{s}\": allowed are \"ja\" or \"linear\"")),
        (Kind::Material, _) => Err(format!(
            "expected a material name (\"ja\" or \"linear\"), found {found}"
        )),
        (Kind::Word(words), toml::Value::Boolean(b)) if words == Switch::WORDS => {
            Ok(b.into_value())
        }
        (Kind::Word(words) | Kind::NumberOr(words), toml::Value::String(w)) => words
            .iter()
            .find(|x| **x == w.as_str())
            .map(|x| Value::Word(x))
            .ok_or_else(|| format!("\"{w}\" is not allowed: expected {}", spec.kind.name())),
        (Kind::Word(_), _) => Err(format!("expected {}, found {found}", spec.kind.name())),
        (_, toml::Value::Integer(i)) => Ok(Value::Num(*i as f64)),
        (_, toml::Value::Float(x)) => Ok(Value::Num(*x)),
        (Kind::Whole, _) => Err(format!("expected a whole number, found {found}")),
        (Kind::Number, _) => Err(format!("expected a number, found {found}")),
        (Kind::NumberOr(_), _) => Err(format!("expected a {}, found {found}", spec.kind.name())),
    }
}

/// Sets parameter `name` of `p` to `v`. Errors (unknown name, wrong kind, `n_cells` not a
/// whole number) say what is allowed; ranges are left to [`CaseParams::resolve`].
pub fn set_param(p: &mut CaseParams, name: &str, v: Value) -> Result<(), String> {
    match spec(name) {
        Some(s) => (s.set)(p, v),
        None => Err(format!(
            "unknown parameter \"{name}\": known are {}",
            known_names()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Scenario;

    /// Every name in PARAMS is settable and lands in its own field (no two names alias), and
    /// reads back through its raw getter.
    #[test]
    fn every_param_is_settable_and_distinct() {
        let base = CaseParams::new(Scenario::Step);
        let value = |k: usize, spec: &ParamSpec| match spec.kind {
            Kind::Material => Value::Material(MaterialKind::Linear),
            Kind::Word(words) => Value::Word(words[words.len() - 1]),
            _ => Value::Num(1000.0 + 4.0 * k as f64),
        };
        for (k, spec) in PARAMS.iter().enumerate() {
            let mut p = base.clone();
            set_param(&mut p, spec.name, value(k, spec)).unwrap();
            assert_ne!(p, base, "{} changed nothing", spec.name);
            assert_eq!((spec.raw)(&p), Some(value(k, spec)), "{} raw", spec.name);
            for other in &PARAMS[k + 1..] {
                let mut q = base.clone();
                set_param(&mut q, other.name, value(k, other)).unwrap();
                assert_ne!(p, q, "{} and {} set the same field", spec.name, other.name);
            }
        }
        let mut p = base.clone();
        assert!(set_param(&mut p, "nope", Value::Num(1.0)).is_err());
        assert!(set_param(&mut p, "n_cells", Value::Num(4.5)).is_err());
        assert!(set_param(&mut p, "material", Value::Num(4.0)).is_err());
    }

    /// Names and flags are unique, flags are `--` + lowercase words, and the first
    /// CASE_BLOCK names are the columns of the format before issue 8 (their order is fixed).
    #[test]
    fn names_flags_unique_and_old_columns_fixed() {
        let old = [
            "p_a_per_m",
            "d_as_per_m",
            "tau_d_s",
            "i0_a",
            "i_sat_a",
            "force_n",
            "t_step_s",
            "rpm",
            "unbalance_scale",
            "balance_grade_mm_s",
            "beta",
            "height_m",
            "material",
            "mu_r",
            "n_cells",
            "clearance_m",
            "t_end_s",
            "dt_s",
            "g0_m",
            "turns",
        ];
        let names: Vec<&str> = PARAMS.iter().map(|s| s.name).collect();
        assert_eq!(&names[..CASE_BLOCK], &old[..]);
        for (k, s) in PARAMS.iter().enumerate() {
            assert!(
                s.flag.starts_with("--")
                    && s.flag[2..]
                        .chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'),
                "{}",
                s.flag
            );
            for t in &PARAMS[k + 1..] {
                assert_ne!(s.name, t.name);
                assert_ne!(s.flag, t.flag, "{} and {}", s.name, t.name);
            }
        }
    }

    /// The default written in each entry is the value CaseParams::new sets (for the
    /// parameters that have a plain default), so the reference page cannot drift from it.
    #[test]
    fn documented_defaults_are_the_defaults() {
        let p = CaseParams::new(Scenario::Step);
        for s in PARAMS {
            let first = s.default.split_whitespace().next().unwrap();
            match (s.raw)(&p) {
                Some(Value::Num(x)) => {
                    let doc: f64 = first
                        .parse()
                        .unwrap_or_else(|_| panic!("{}: {first}", s.name));
                    println!("{}: documented {doc}, CaseParams::new {x}", s.name);
                    assert_eq!(doc, x, "{}", s.name);
                }
                Some(Value::Material(m)) => assert_eq!(first, m.name()),
                Some(Value::Word(w)) => assert_eq!(first, w, "{}", s.name),
                None => {}
            }
        }
    }

    /// Every `needs` rule refers to a real setting: a `Positive` one to a numeric entry whose
    /// range starts at 0 (0 switches the element off), never to the entry itself; and the
    /// default case meets none of the Positive / Material rules (so the defaults of the
    /// parameters that need them are never read by a default case: they would be refused).
    #[test]
    fn needs_rules_name_real_settings() {
        let p = CaseParams::new(Scenario::Step);
        let mut n = 0;
        for s in PARAMS {
            let Some(needs) = s.needs else { continue };
            n += 1;
            println!("{}: acts only with {}", s.name, needs.when.key_words());
            match needs.when {
                When::Positive(on) | When::NonZero(on) => {
                    let t = spec(on).unwrap_or_else(|| panic!("{}: unknown {on}", s.name));
                    assert_ne!(t.name, s.name);
                    assert_eq!(t.kind, Kind::Number, "{on}");
                    assert!(t.limit.contains(0.0), "{on}: 0 must be allowed (off)");
                    assert!(!needs.when.holds(&p), "{on} is off by default");
                }
                When::Material(m) => assert_ne!(p.material, m),
                When::Word(on, word) => {
                    let t = spec(on).unwrap_or_else(|| panic!("{}: unknown {on}", s.name));
                    assert_ne!(t.name, s.name);
                    assert!(t.kind.words().contains(&word), "{on}: no word {word}");
                    assert!(!needs.when.holds(&p), "{on} = {word} is off by default");
                }
                When::Scenario(_) => {}
            }
        }
        assert_eq!(
            n, 13,
            "force_n, t_step_s, mu_r, l_coil_h, cross_feedback_tau_s, notch_phase_deg, the six backup_* (MODEL.md §11), t_fail_s"
        );
    }

    /// Word values: a sweep file's string or boolean, the command line's text, and what an
    /// error says is allowed.
    #[test]
    fn word_kinds_read_and_refuse() {
        let base = *spec("p_a_per_m").unwrap();
        let switch = ParamSpec {
            kind: Kind::Word(Switch::WORDS),
            ..base
        };
        let choice = ParamSpec {
            kind: Kind::NumberOr(&["auto"]),
            ..base
        };
        let t = |x: &str| x.parse::<toml::Value>().unwrap();
        let v = |x: &str| toml::from_str::<toml::Table>(&format!("v = {x}")).unwrap()["v"].clone();
        let _ = t;
        assert_eq!(from_toml(&switch, &v("true")), Ok(Value::Word("true")));
        assert_eq!(
            from_toml(&switch, &v("\"false\"")),
            Ok(Value::Word("false"))
        );
        let e = from_toml(&switch, &v("\"yes\"")).unwrap_err();
        println!("{e}");
        assert!(
            e.contains("\"yes\"") && e.contains("\"false\" or \"true\""),
            "{e}"
        );
        let e = from_toml(&switch, &v("1")).unwrap_err();
        assert!(e.contains("found integer"), "{e}");
        assert_eq!(from_toml(&choice, &v("\"auto\"")), Ok(Value::Word("auto")));
        assert_eq!(from_toml(&choice, &v("30.0")), Ok(Value::Num(30.0)));
        let e = from_toml(&choice, &v("\"manual\"")).unwrap_err();
        println!("{e}");
        assert!(e.contains("number or \"auto\""), "{e}");
        assert_eq!(switch.parse_text("true").unwrap(), Value::Word("true"));
        assert!(switch.parse_text("1").is_err());
        assert_eq!(choice.parse_text("auto").unwrap(), Value::Word("auto"));
        assert_eq!(choice.parse_text("-45").unwrap(), Value::Num(-45.0));
        assert_eq!(switch.text(Value::Word("true")), "true");
        let mut b = false;
        b.put(Value::Word("true"), "backup").unwrap();
        assert!(b);
        let e = b.put(Value::Num(1.0), "backup").unwrap_err();
        assert_eq!(e, "backup = 1: expected \"false\" or \"true\"");
        assert_eq!(quoted(&["a", "b", "c"]), "\"a\", \"b\" or \"c\"");
        assert_eq!(Kind::NumberOr(&["auto"]).name(), "number or \"auto\"");
    }

    /// Range words and checks: open and closed ends, multiples, finiteness.
    #[test]
    fn limits_say_what_they_check() {
        let beta = spec("beta").unwrap().limit;
        assert_eq!(beta.allowed(), "in (0, 0.999]");
        assert!(beta.contains(0.5) && !beta.contains(0.0) && !beta.contains(1.0));
        assert!(beta.contains(0.999) && !beta.contains(0.9991));
        let n = spec("n_cells").unwrap().limit;
        assert_eq!(n.allowed(), "a multiple of 4 in [4, 64]");
        assert!(n.contains(4.0) && n.contains(64.0) && !n.contains(6.0) && !n.contains(68.0));
        let p = spec("p_a_per_m").unwrap().limit;
        assert!(p.contains(-1.0) && !p.contains(f64::NAN) && !p.contains(f64::INFINITY));
        assert_eq!(spec("tau_d_s").unwrap().limit.allowed(), "in [1e-9, 1000]");
        assert_eq!(spec("mu_r").unwrap().limit.allowed(), "in [1, 1e6]");
        assert_eq!(any("").allowed(), "a finite number");
        let big = limit(End::Incl(50e9), End::Incl(500e9), "");
        assert_eq!(big.allowed(), "in [5e10, 5e11]");
        // 0 (off) or a value f32 holds as a normal number
        let f = spec("sensor_cutoff_hz").unwrap().limit;
        assert_eq!(f.allowed(), "0 or in [1.2e-38, 1e8]");
        assert!(f.contains(0.0) && f.contains(-0.0) && f.contains(1.2e-38) && f.contains(1e8));
        assert!(!f.contains(1e-300) && !f.contains(1.1e-38) && !f.contains(-1.0));
        assert!(!f.contains(f64::NAN) && !f.contains(1.1e8));
        assert!(F32_NORMAL_MIN >= f32::MIN_POSITIVE as f64);
        assert!((F32_NORMAL_MIN as f32).is_normal());
    }
}

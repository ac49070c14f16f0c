//! The case parameters a sweep file may set, by name: [`PARAMS`] and [`set_param`].
//!
//! The names are the sweep-file keys (`[base]` keys and `[[axis]] param`) and the `cases.csv`
//! columns. Values are numbers, except `material` (`"ja"` or `"linear"`); `n_cells` must be a
//! whole number. Ranges are checked by [`CaseParams::resolve`], not here.

use crate::case::{CaseParams, MaterialKind};

/// What kind of value a parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number (f64).
    Number,
    /// A whole number (`n_cells`).
    Whole,
    /// A material name.
    Material,
}

/// A parameter's value in a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number (integers in the file are read as numbers too).
    Num(f64),
    /// A rotor material.
    Material(MaterialKind),
}

impl Value {
    /// The numeric value, if any.
    pub fn num(self) -> Option<f64> {
        match self {
            Value::Num(x) => Some(x),
            Value::Material(_) => None,
        }
    }
}

/// One settable parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// Name (sweep-file key, CSV column).
    pub name: &'static str,
    /// Value kind.
    pub kind: Kind,
}

const fn num(name: &'static str) -> ParamSpec {
    ParamSpec {
        name,
        kind: Kind::Number,
    }
}

/// Every parameter a sweep file may set, in `cases.csv` column order.
pub const PARAMS: [ParamSpec; 20] = [
    num("p_a_per_m"),
    num("d_as_per_m"),
    num("tau_d_s"),
    num("i0_a"),
    num("i_sat_a"),
    num("force_n"),
    num("t_step_s"),
    num("rpm"),
    num("unbalance_scale"),
    num("balance_grade_mm_s"),
    num("beta"),
    num("height_m"),
    ParamSpec {
        name: "material",
        kind: Kind::Material,
    },
    num("mu_r"),
    ParamSpec {
        name: "n_cells",
        kind: Kind::Whole,
    },
    num("clearance_m"),
    num("t_end_s"),
    num("dt_s"),
    num("g0_m"),
    num("turns"),
];

/// The spec of parameter `name`.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    PARAMS.iter().find(|p| p.name == name)
}

/// The list of known names, for error messages.
pub fn known_names() -> String {
    PARAMS.map(|p| p.name).join(", ")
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
        (_, toml::Value::Integer(i)) => Ok(Value::Num(*i as f64)),
        (_, toml::Value::Float(x)) => Ok(Value::Num(*x)),
        (Kind::Whole, _) => Err(format!("expected a whole number, found {found}")),
        (Kind::Number, _) => Err(format!("expected a number, found {found}")),
    }
}

/// Sets parameter `name` of `p` to `v`. Errors (unknown name, wrong kind, `n_cells` not a
/// whole number) say what is allowed; ranges are left to [`CaseParams::resolve`].
pub fn set_param(p: &mut CaseParams, name: &str, v: Value) -> Result<(), String> {
    let Some(spec) = spec(name) else {
        return Err(format!(
            "unknown parameter \"{name}\": known are {}",
            known_names()
        ));
    };
    let x = match (spec.kind, v) {
        (Kind::Material, Value::Material(m)) => {
            p.material = m;
            return Ok(());
        }
        (Kind::Material, Value::Num(x)) => {
            return Err(format!("material = {x}: expected \"ja\" or \"linear\""));
        }
        (_, Value::Material(m)) => {
            return Err(format!("{name} = \"{}\": expected a number", m.name()));
        }
        (_, Value::Num(x)) => x,
    };
    match name {
        "p_a_per_m" => p.p_a_per_m = x,
        "d_as_per_m" => p.d_as_per_m = x,
        "tau_d_s" => p.tau_d_s = x,
        "i0_a" => p.i0_a = x,
        "i_sat_a" => p.i_sat_a = x,
        "force_n" => p.force_n = x,
        "t_step_s" => p.t_step_s = x,
        "rpm" => p.rpm = Some(x),
        "unbalance_scale" => p.unbalance_scale = x,
        "balance_grade_mm_s" => p.balance_grade_mm_s = x,
        "beta" => p.beta = Some(x),
        "height_m" => p.height_m = Some(x),
        "mu_r" => p.mu_r = x,
        "n_cells" => {
            if !(x.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&x)) {
                return Err(format!(
                    "n_cells = {x}: must be a whole number (a positive multiple of 4)"
                ));
            }
            p.n_cells = x as u32;
        }
        "clearance_m" => p.clearance_m = Some(x),
        "t_end_s" => p.t_end_s = Some(x),
        "dt_s" => p.dt_s = x,
        "g0_m" => p.g0_m = x,
        "turns" => p.turns = x,
        _ => unreachable!("{name} is in PARAMS but not set here"),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Scenario;

    /// Every name in PARAMS is settable and lands in its own field (no two names alias).
    #[test]
    fn every_param_is_settable_and_distinct() {
        let base = CaseParams::new(Scenario::Step);
        for (k, spec) in PARAMS.iter().enumerate() {
            let mut p = base.clone();
            let v = match spec.kind {
                Kind::Material => Value::Material(MaterialKind::Linear),
                _ => Value::Num(1000.0 + 4.0 * k as f64),
            };
            set_param(&mut p, spec.name, v).unwrap();
            assert_ne!(p, base, "{} changed nothing", spec.name);
            for other in &PARAMS[k + 1..] {
                let mut q = base.clone();
                let v2 = match other.kind {
                    Kind::Material => Value::Material(MaterialKind::Linear),
                    _ => Value::Num(1000.0 + 4.0 * k as f64),
                };
                set_param(&mut q, other.name, v2).unwrap();
                assert_ne!(p, q, "{} and {} set the same field", spec.name, other.name);
            }
        }
        let mut p = base.clone();
        assert!(set_param(&mut p, "nope", Value::Num(1.0)).is_err());
        assert!(set_param(&mut p, "n_cells", Value::Num(4.5)).is_err());
        assert!(set_param(&mut p, "material", Value::Num(4.0)).is_err());
    }
}

//! The typed Arrow form of a results folder's tables: `cases.csv` and, with `[uncertain]`,
//! `designs.csv` ([`Table`]), read through the one `cases.csv` reader ([`crate::folder`]) into
//! Arrow record batches ([`for_each_batch`], [`read_table`]) or an Arrow IPC stream
//! ([`ipc_stream`], what the Python package reads), and written as Parquet ([`parquet`]).
//!
//! Column types come from the tables the CSV is written from ([`ColumnKind`], [`cases_kind`],
//! [`designs_kind`]):
//! - ids, counts and whole-number parameters: `UInt64`;
//! - real numbers (parameters, derived values, metrics, linear and shell columns): `Float64`,
//!   NaN where the CSV writes `NaN` (and `-`); every value is the `f64` the CSV text parses
//!   to, so `fmt_f64(value)` gives the CSV text back;
//! - `true`/`false` (metric flags, switch parameters, `feasible`): `Boolean`;
//! - code columns (`outcome`, `scenario`, `material`, word parameters, ISO zones,
//!   `linearised_at`): `Dictionary(Int8, Utf8)` over the column's fixed list of words (every
//!   allowed word, in the table's order, so a file's codes do not depend on its rows); `-`
//!   (not computed) is null;
//! - a number-or-word parameter (`notch_phase_deg`) and any column this build does not know:
//!   `Utf8`, the text as written.
//!
//! Each field's metadata holds `unit` (`-` for none) and `meaning` (the docs/FORMATS.md line);
//! the schema's metadata holds [`META_TABLE`], [`META_FINGERPRINT`] (from `state.json`),
//! [`META_SWEEP_TOML`] (the folder's `sweep.toml`), the case range of `state.json` and the
//! writing version.
//!
//! Imports: this module sits on top of the layer beside [`crate::formats`] and
//! [`crate::merge`] (it reads the column docs of [`crate::formats`], [`crate::refine`] and
//! [`crate::optimize`]).

pub mod parquet;
mod read;

pub use read::{TableReader, for_each_batch, ipc_stream, read_table};

use crate::folder::{self, CASES_FILE, SWEEP_FILE};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use model::case::params::{self, Kind};
use model::error::Error;
use model::metrics::{self, Outcome, Read};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Schema metadata key: `cases` or `designs`.
pub const META_TABLE: &str = "rotorsweep.table";
/// Schema metadata key: the sweep's fingerprint (`state.json`).
pub const META_FINGERPRINT: &str = "rotorsweep.fingerprint";
/// Schema metadata key: the folder's `sweep.toml`, byte for byte.
pub const META_SWEEP_TOML: &str = "rotorsweep.sweep_toml";
/// Schema metadata keys of `state.json`'s case range: cases in the sweep, first case, one past
/// the last case, shard (`K/N`, or empty for the whole sweep).
pub const META_RANGE: [&str; 4] = [
    "rotorsweep.n_cases",
    "rotorsweep.first_case",
    "rotorsweep.end_case",
    "rotorsweep.shard",
];
/// Schema metadata key: the rotorsweep version that wrote the table.
pub const META_VERSION: &str = "rotorsweep.version";
/// Field metadata key: the column's unit (`-` for none).
pub const FIELD_UNIT: &str = "unit";
/// Field metadata key: what the column holds.
pub const FIELD_MEANING: &str = "meaning";

/// Rows per record batch of [`ipc_stream`] and of the Parquet writer (one row group each).
pub const BATCH_ROWS: usize = 65_536;

/// A table of a results folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Table {
    /// `cases.csv`: one row per case.
    Cases,
    /// `designs.csv` (sweeps with `[uncertain]`): one row per design point.
    Designs,
}

impl Table {
    /// `cases` or `designs` ([`META_TABLE`]).
    pub fn name(self) -> &'static str {
        match self {
            Table::Cases => "cases",
            Table::Designs => "designs",
        }
    }

    /// The CSV file it is read from.
    pub fn csv_file(self) -> &'static str {
        match self {
            Table::Cases => CASES_FILE,
            Table::Designs => "designs.csv",
        }
    }

    /// The Parquet file it is written to.
    pub fn parquet_file(self) -> &'static str {
        match self {
            Table::Cases => "cases.parquet",
            Table::Designs => "designs.parquet",
        }
    }

    /// The kind of its column `name`.
    pub fn kind(self, name: &str) -> ColumnKind {
        match self {
            Table::Cases => cases_kind(name),
            Table::Designs => designs_kind(name),
        }
    }

    /// The (unit, meaning) of its column `name`.
    pub fn doc(self, name: &str) -> (String, String) {
        match self {
            Table::Cases => cases_doc(name),
            Table::Designs => designs_doc(name),
        }
    }
}

/// How a column is typed in Arrow.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColumnKind {
    /// A whole number >= 0 (ids, counts, whole-number parameters): `UInt64`.
    UInt,
    /// A real number: `Float64`, NaN where the CSV writes `NaN` or `-`.
    Real,
    /// `true` or `false`: `Boolean`.
    Flag,
    /// One of these words: `Dictionary(Int8, Utf8)` over them, in this order; `-` is null.
    Code(Vec<&'static str>),
    /// Text as written: `Utf8`.
    Text,
}

impl ColumnKind {
    /// The Arrow type.
    pub fn data_type(&self) -> DataType {
        match self {
            ColumnKind::UInt => DataType::UInt64,
            ColumnKind::Real => DataType::Float64,
            ColumnKind::Flag => DataType::Boolean,
            ColumnKind::Code(_) => {
                DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8))
            }
            ColumnKind::Text => DataType::Utf8,
        }
    }

    /// Whether a cell may be null (a code column's `-`).
    pub fn nullable(&self) -> bool {
        matches!(self, ColumnKind::Code(_))
    }
}

/// The kind of a parameter column.
fn param_kind(kind: Kind) -> ColumnKind {
    match kind {
        Kind::Number => ColumnKind::Real,
        Kind::Whole => ColumnKind::UInt,
        Kind::Material => ColumnKind::Code(vec![
            model::case::MaterialKind::Ja.name(),
            model::case::MaterialKind::Linear.name(),
        ]),
        Kind::Word(&["false", "true"]) => ColumnKind::Flag,
        Kind::Word(words) => ColumnKind::Code(words.to_vec()),
        Kind::NumberOr(_) => ColumnKind::Text,
    }
}

/// Whole-number columns of `cases.csv` other than parameters and metrics: the case and plan
/// ids, the refinement's and the optimiser's appended columns, `n_steps`.
const UINT_COLUMNS: [&str; 9] = [
    "case_id",
    "design_id",
    "sample_id",
    "level",
    "fine_i",
    "fine_j",
    "generation",
    "candidate",
    "sample",
];

/// The kind of `cases.csv` column `name`.
pub fn cases_kind(name: &str) -> ColumnKind {
    use model::analysis::gains::{AT_JA_BIAS, AT_MU_R};
    match name {
        _ if UINT_COLUMNS.contains(&name) || name == "n_steps" => return ColumnKind::UInt,
        "scenario" => {
            return ColumnKind::Code(model::case::SCENARIOS.iter().map(|s| s.name).collect());
        }
        "outcome" => return ColumnKind::Code(Outcome::ALL.iter().map(|o| o.name()).collect()),
        "feasible" => return ColumnKind::Flag,
        "iso_zone" | "worst_iso_zone" => return ColumnKind::Code(vec!["A", "B", "C", "D"]),
        "linearised_at" => return ColumnKind::Code(vec![AT_MU_R, AT_JA_BIAS]),
        _ => {}
    }
    if let Some(p) = params::spec(name) {
        return param_kind(p.kind);
    }
    if let Some(m) = metrics::spec(name) {
        return match m.read {
            Read::Real(_) => ColumnKind::Real,
            Read::Count(_) => ColumnKind::UInt,
            Read::Flag(_) => ColumnKind::Flag,
        };
    }
    if crate::formats::column_doc(name).is_some() {
        // the derived, linear and shell columns: numbers
        return ColumnKind::Real;
    }
    ColumnKind::Text
}

/// Count columns of `designs.csv`.
const DESIGN_COUNTS: [&str; 7] = [
    "design_id",
    "n_samples",
    "n_stable",
    "n_unsettled",
    "n_diverged",
    "n_touchdown",
    "n_feasible",
];

/// The metric and quantile of a `designs.csv` quantile column `<m>_p05` .. `<m>_max`.
fn quantile_of(name: &str) -> Option<(&'static str, &'static str)> {
    crate::designs::QUANTILE_METRICS.iter().find_map(|m| {
        let q = name.strip_prefix(m)?.strip_prefix('_')?;
        let q = ["p05", "p50", "p95", "max"].into_iter().find(|x| *x == q)?;
        Some((*m, q))
    })
}

/// The fraction columns of `designs.csv`: `p_<p>`, `p_<p>_lo`, `p_<p>_hi`.
fn fraction_of(name: &str) -> Option<(&'static str, &'static str)> {
    let rest = name.strip_prefix("p_")?;
    ["stable", "touchdown", "feasible"]
        .into_iter()
        .find_map(|p| {
            let end = rest.strip_prefix(p)?;
            ["", "_lo", "_hi"]
                .into_iter()
                .find(|e| *e == end)
                .map(|e| (p, e))
        })
}

/// The kind of `designs.csv` column `name`.
pub fn designs_kind(name: &str) -> ColumnKind {
    if DESIGN_COUNTS.contains(&name) {
        ColumnKind::UInt
    } else if let Some(p) = params::spec(name) {
        param_kind(p.kind)
    } else if fraction_of(name).is_some() || quantile_of(name).is_some() {
        ColumnKind::Real
    } else {
        ColumnKind::Text
    }
}

/// Not known to this build.
const UNKNOWN: &str = "A column this rotorsweep version does not know (kept as text)";

/// (unit, meaning) of `cases.csv` column `name`.
pub fn cases_doc(name: &str) -> (String, String) {
    if let Some(d) = crate::formats::column_doc(name) {
        return d;
    }
    let plan = [
        (
            "design_id",
            "Tolerance study: the design point (cases design_id * samples .. of the sweep)",
        ),
        (
            "sample_id",
            "Tolerance study: the sample of the design point",
        ),
        (
            "feasible",
            "Whether the case meets every [[constraint]] of the sweep",
        ),
    ];
    plan.iter()
        .chain(crate::refine::docs::APPENDED_DOCS.iter())
        .chain(crate::optimize::docs::APPENDED_DOCS.iter())
        .find(|d| d.0 == name)
        .map_or(("-".into(), UNKNOWN.into()), |d| ("-".into(), d.1.into()))
}

/// (unit, meaning) of `designs.csv` column `name`.
pub fn designs_doc(name: &str) -> (String, String) {
    let s = |u: &str, m: String| (u.to_string(), m);
    if let Some(p) = params::spec(name) {
        return s(p.unit, format!("Axis value of the design point: {}", p.doc));
    }
    if let Some((m, q)) = quantile_of(name) {
        let unit = cases_doc(m).0;
        let what = match q {
            "max" => "Largest".to_string(),
            q => format!("{}% quantile of", &q[1..]),
        };
        return s(
            &unit,
            format!("{what} {m} over the design's samples where it is a number"),
        );
    }
    if let Some((p, end)) = fraction_of(name) {
        let what = match end {
            "" => "Fraction",
            "_lo" => "Lower end of the Wilson 95% interval of the fraction",
            _ => "Upper end of the Wilson 95% interval of the fraction",
        };
        return s("-", format!("{what} of the design's samples that are {p}"));
    }
    let m = match name {
        "design_id" => "Design point index, 0-based (its cases in cases.csv share design_id)",
        "n_samples" => "Samples of the design point",
        "n_stable" => "Samples stable (or ended through backup contact)",
        "n_unsettled" => "Samples unsettled",
        "n_diverged" => "Samples diverged",
        "n_touchdown" => "Samples touched down",
        "n_feasible" => "Samples feasible (every [[constraint]] met; else: no touchdown)",
        _ => UNKNOWN,
    };
    s("-", m.into())
}

/// The Arrow field of column `name` of `table`, with its unit and meaning in its metadata.
pub fn field(table: Table, name: &str) -> Field {
    let kind = table.kind(name);
    let (unit, meaning) = table.doc(name);
    Field::new(name, kind.data_type(), kind.nullable()).with_metadata(HashMap::from([
        (FIELD_UNIT.to_string(), unit),
        (FIELD_MEANING.to_string(), meaning),
    ]))
}

/// The schema metadata of folder `dir`'s `table`: the table, fingerprint and case range of
/// `state.json`, the `sweep.toml` text and the version.
pub fn folder_metadata(dir: &Path, table: Table) -> Result<HashMap<String, String>, Error> {
    let state = folder::read_state(dir)?;
    let toml_path = dir.join(SWEEP_FILE);
    let sweep_toml = std::fs::read_to_string(&toml_path).map_err(|e| Error::io(&toml_path, e))?;
    let mut m = HashMap::from([
        (META_TABLE.to_string(), table.name().to_string()),
        (META_FINGERPRINT.to_string(), state.fingerprint),
        (META_SWEEP_TOML.to_string(), sweep_toml),
        (
            META_VERSION.to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        ),
    ]);
    let range = [
        state.n_cases.to_string(),
        state.first_case.to_string(),
        state.end_case.to_string(),
        state.shard.unwrap_or_default(),
    ];
    for (k, v) in META_RANGE.iter().zip(range) {
        m.insert(k.to_string(), v);
    }
    Ok(m)
}

/// The schema of `table` with the CSV header `names` and schema metadata `meta`.
pub fn schema(table: Table, names: &[String], meta: HashMap<String, String>) -> SchemaRef {
    let fields: Vec<Field> = names.iter().map(|n| field(table, n)).collect();
    Arc::new(Schema::new_with_metadata(fields, meta))
}

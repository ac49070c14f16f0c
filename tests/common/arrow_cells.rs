//! Arrow cells as the CSV text they stand for, for the tests of the Arrow and Parquet forms of
//! a results folder (tests/arrow_table.rs, tests/parquet.rs), and the small real sweeps they
//! run. The test file names `mod common;` before this module.
#![allow(dead_code)]

use arrow_array::cast::AsArray;
use arrow_array::types::Int8Type;
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use std::path::Path;

/// The CSV text a cell of `batch` stands for (`-` for a null code), as the table's reader
/// must give it back.
pub fn cell_text(batch: &RecordBatch, c: usize, r: usize) -> String {
    let a = batch.column(c);
    match a.data_type() {
        DataType::UInt64 => a
            .as_primitive::<arrow_array::types::UInt64Type>()
            .value(r)
            .to_string(),
        DataType::Float64 => {
            rotorsweep::util::fmt_f64(a.as_primitive::<arrow_array::types::Float64Type>().value(r))
        }
        DataType::Boolean => a.as_boolean().value(r).to_string(),
        DataType::Utf8 => a.as_string::<i32>().value(r).to_string(),
        DataType::Dictionary(_, _) => {
            let d = a.as_dictionary::<Int8Type>();
            if d.is_null(r) {
                return "-".into();
            }
            let k = d.keys().value(r) as usize;
            d.values().as_string::<i32>().value(k).to_string()
        }
        t => panic!("unexpected type {t}"),
    }
}

/// Every cell of `batches` as text, row by row.
pub fn all_cells(batches: &[RecordBatch]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for b in batches {
        for r in 0..b.num_rows() {
            out.push((0..b.num_columns()).map(|c| cell_text(b, c, r)).collect());
        }
    }
    out
}

#[allow(unused_imports)]
pub use crate::common::MIXED;

/// Two power failures onto the backup rings (sweeps/paper_failure.toml's first column):
/// contact and touchdown, without the linear analysis (`-` cells).
pub const FAILURE: &str = r#"
name = "failure"
scenario = "failure"
combine = "zip"
linear = false
[base]
rpm = 18000.0
[[axis]]
param = "backup_clearance_m"
values = [0.2e-3, 0.2e-3]
[[axis]]
param = "backup_mu"
values = [0.0, 0.1]
"#;

/// A small tolerance study: `design_id`, `sample_id`, `feasible`, and `designs.csv`.
pub const TOLERANCE: &str = r#"
name = "tol"
scenario = "step"
[base]
t_end_s = 0.05
[[axis]]
param = "force_n"
values = [100.0, 300.0]
[uncertain]
method = "lhs"
samples = 3
seed = 5
i0_a = { dist = "uniform", rel = 0.1 }
[[constraint]]
metric = "max_current_a"
max = 8.0
"#;

/// Runs sweep `text` (file `name.toml`) on the CPU into `d/name`.
pub fn run_sweep(d: &Path, name: &str, text: &str) -> std::path::PathBuf {
    run_sweep_with(d, name, text, &[])
}

/// [`run_sweep`] with more flags (`--format parquet`, `--shard 0/2`, ...).
pub fn run_sweep_with(d: &Path, name: &str, text: &str, extra: &[&str]) -> std::path::PathBuf {
    std::fs::write(d.join(format!("{name}.toml")), text).unwrap();
    let file = format!("{name}.toml");
    let mut args = vec!["sweep", file.as_str(), "--out", name, "--quiet"];
    args.extend(extra);
    let o = super::common::rotorsweep_in(&args, d);
    super::common::ok(&o, name);
    d.join(name)
}

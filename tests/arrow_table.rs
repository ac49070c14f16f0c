//! The typed Arrow form of a results folder (`sweep::arrow_table`, issue 29): real runs with
//! every outcome, NaN and `-` cells, a tolerance study's `designs.csv`; every cell of the
//! Arrow table checked against the CSV text it was read from (numbers: `fmt_f64` of the value
//! is the CSV text, so each parses back to the same f64), the types, the field and schema
//! metadata, the IPC stream, and bad cells named with their file, row and column.

#[path = "common/arrow_cells.rs"]
mod arrow_cells;
mod common;

use arrow_array::cast::AsArray;
use arrow_array::types::Int8Type;
use arrow_array::{Array, RecordBatch};
use arrow_cells::{FAILURE, MIXED, TOLERANCE, cell_text, run_sweep};
use arrow_schema::DataType;
use common::read;
use rotorsweep::sweep::arrow_table::{self, ColumnKind, Table};
use std::collections::BTreeMap;
use std::path::Path;

/// Compares every cell of `table` of folder `dir` with its CSV text; returns the cells
/// compared per Arrow type, and the NaN and null (`-`) cells.
pub fn check_cells(dir: &Path, table: Table) -> BTreeMap<String, usize> {
    let batch = arrow_table::read_table(dir, table).unwrap();
    let text = read(dir.join(table.csv_file()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let schema = batch.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, header, "columns in CSV order");
    let mut seen = BTreeMap::new();
    let mut rows = 0;
    for (r, line) in lines.enumerate() {
        for (c, csv) in line.split(',').enumerate() {
            let got = cell_text(&batch, c, r);
            // a `-` in a number column reads as NaN
            let dash_nan = csv == "-" && got == "NaN";
            assert!(
                got == csv || dash_nan,
                "{}: row {}, column {}: Arrow {got:?}, CSV {csv:?}",
                table.csv_file(),
                r + 1,
                header[c]
            );
            if let DataType::Float64 = batch.column(c).data_type() {
                let v: f64 = csv.parse().unwrap_or(f64::NAN);
                let a = batch
                    .column(c)
                    .as_primitive::<arrow_array::types::Float64Type>()
                    .value(r);
                assert!(v.to_bits() == a.to_bits() || (v.is_nan() && a.is_nan()));
            }
            *seen
                .entry(format!("{}", batch.column(c).data_type()))
                .or_insert(0) += 1;
            if got == "NaN" {
                *seen.entry("NaN cells".into()).or_insert(0) += 1;
            }
            if csv == "-" {
                *seen.entry("- cells".into()).or_insert(0) += 1;
            }
        }
        rows += 1;
    }
    assert_eq!(rows, batch.num_rows());
    seen.insert("rows".into(), rows);
    seen
}

/// Every cell of three real runs (all five outcomes, NaN and `-` cells) and of a tolerance
/// study's `designs.csv` reads into Arrow as the CSV text says, with the types of the column
/// tables.
#[test]
fn every_cell_of_real_runs_is_the_csv_text() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut outcomes = std::collections::BTreeSet::new();
    for (name, text) in [("mixed", MIXED), ("failure", FAILURE), ("tol", TOLERANCE)] {
        let dir = run_sweep(d, name, text);
        let seen = check_cells(&dir, Table::Cases);
        println!("{name}/cases.csv: {seen:?}");
        let batch = arrow_table::read_table(&dir, Table::Cases).unwrap();
        let c = batch.schema().index_of("outcome").unwrap();
        for r in 0..batch.num_rows() {
            outcomes.insert(cell_text(&batch, c, r));
        }
        if name == "tol" {
            let seen = check_cells(&dir, Table::Designs);
            println!("{name}/designs.csv: {seen:?}");
        }
        if name == "failure" {
            assert!(seen["- cells"] > 0, "linear = false writes - cells");
        }
        assert!(seen["NaN cells"] > 0, "{name} has NaN cells");
    }
    println!("outcomes seen: {outcomes:?}");
    let all: std::collections::BTreeSet<String> = rotorsweep::metrics::Outcome::ALL
        .iter()
        .map(|o| o.name().to_string())
        .collect();
    assert_eq!(outcomes, all, "every outcome");
}

/// The column types and metadata: ids UInt64, numbers Float64, flags Boolean, codes a
/// dictionary over their fixed words, units and meanings in the fields, the fingerprint and
/// `sweep.toml` in the schema; the IPC stream decodes to the same table.
#[test]
fn types_metadata_and_ipc_stream() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_sweep(tmp.path(), "tol", TOLERANCE);
    let batch = arrow_table::read_table(&dir, Table::Cases).unwrap();
    let schema = batch.schema();
    let ty = |n: &str| schema.field_with_name(n).unwrap().data_type().clone();
    let dict = DataType::Dictionary(Box::new(DataType::Int8), Box::new(DataType::Utf8));
    for (n, t) in [
        ("case_id", DataType::UInt64),
        ("n_cells", DataType::UInt64),
        ("steps", DataType::UInt64),
        ("design_id", DataType::UInt64),
        ("peak_x_a_m", DataType::Float64),
        ("m_kg", DataType::Float64),
        ("shell_f0_hz", DataType::Float64),
        ("saturated", DataType::Boolean),
        ("backup", DataType::Boolean),
        ("feasible", DataType::Boolean),
        ("outcome", dict.clone()),
        ("scenario", dict.clone()),
        ("material", dict.clone()),
        ("iso_zone", dict.clone()),
        ("backup_layout", dict.clone()),
        ("notch_phase_deg", DataType::Utf8),
    ] {
        println!("{n}: {}", ty(n));
        assert_eq!(ty(n), t, "{n}");
    }
    let words = |n: &str| {
        let c = batch.column(schema.index_of(n).unwrap());
        let d = c.as_dictionary::<Int8Type>();
        let v = d.values().as_string::<i32>();
        (0..v.len())
            .map(|k| v.value(k).to_string())
            .collect::<Vec<_>>()
    };
    println!("outcome dictionary: {:?}", words("outcome"));
    assert_eq!(
        words("outcome"),
        ["stable", "unsettled", "diverged", "touchdown", "contact"]
    );
    assert_eq!(words("iso_zone"), ["A", "B", "C", "D"]);
    let meta = |n: &str, k: &str| schema.field_with_name(n).unwrap().metadata()[k].clone();
    println!(
        "peak_x_a_m: unit {:?}, meaning {:?}",
        meta("peak_x_a_m", "unit"),
        meta("peak_x_a_m", "meaning")
    );
    assert_eq!(meta("peak_x_a_m", "unit"), "m");
    assert_eq!(meta("d_as_per_m", "unit"), "A s/m");
    assert_eq!(meta("sensitivity_peak_db", "unit"), "dB");
    for f in schema.fields() {
        let m = f.metadata();
        assert!(
            m.contains_key("unit") && !m["meaning"].contains("does not know"),
            "{} documented",
            f.name()
        );
    }
    let state: serde_json::Value = serde_json::from_str(&read(dir.join("state.json"))).unwrap();
    let sm = schema.metadata();
    println!(
        "schema metadata: fingerprint {}, table {}, n_cases {}",
        sm[arrow_table::META_FINGERPRINT],
        sm[arrow_table::META_TABLE],
        sm["rotorsweep.n_cases"]
    );
    assert_eq!(sm[arrow_table::META_FINGERPRINT], state["fingerprint"]);
    assert_eq!(sm[arrow_table::META_SWEEP_TOML], TOLERANCE);
    assert_eq!(sm[arrow_table::META_TABLE], "cases");
    assert_eq!(sm["rotorsweep.n_cases"], "6");
    // designs.csv: counts UInt64, the axis as its parameter, fractions Float64, units
    let designs = arrow_table::read_table(&dir, Table::Designs).unwrap();
    let ds = designs.schema();
    assert_eq!(
        ds.field_with_name("n_touchdown").unwrap().data_type(),
        &DataType::UInt64
    );
    assert_eq!(
        ds.field_with_name("force_n").unwrap().metadata()["unit"],
        "N"
    );
    assert_eq!(
        ds.field_with_name("max_current_a_p95").unwrap().metadata()["unit"],
        "A"
    );
    assert_eq!(ds.metadata()[arrow_table::META_TABLE], "designs");
    // the IPC stream: the same table
    let bytes = arrow_table::ipc_stream(&dir, Table::Cases).unwrap();
    let rd = arrow_ipc::reader::StreamReader::try_new(std::io::Cursor::new(&bytes), None).unwrap();
    let got: Vec<RecordBatch> = rd.map(|b| b.unwrap()).collect();
    println!("IPC stream: {} bytes, {} batch(es)", bytes.len(), got.len());
    assert_eq!(got, vec![batch]);
}

/// A cell that is not of its column's kind is an error naming the file, row, column and what
/// is allowed; kinds of the columns come from the tables.
#[test]
fn bad_cells_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_sweep(tmp.path(), "failure", FAILURE);
    let csv = read(dir.join("cases.csv"));
    for (col, bad, allowed) in [
        (
            "outcome",
            "wobbly",
            "one of stable, unsettled, diverged, touchdown, contact or -",
        ),
        ("peak_x_a_m", "1.2.3", "a number, NaN or -"),
        ("saturated", "yes", "true or false"),
        ("steps", "-3", "a whole number >= 0"),
    ] {
        let mut lines: Vec<String> = csv.lines().map(String::from).collect();
        let c = lines[0].split(',').position(|h| h == col).unwrap();
        let mut f: Vec<String> = lines[2].split(',').map(String::from).collect();
        f[c] = bad.into();
        lines[2] = f.join(",");
        std::fs::write(dir.join("cases.csv"), lines.join("\n") + "\n").unwrap();
        let e = arrow_table::read_table(&dir, Table::Cases)
            .unwrap_err()
            .to_string();
        println!("{col} = {bad:?}: {e}");
        assert!(
            e.contains("cases.csv: row 2, column ")
                && e.contains(&format!("column {col}: \"{bad}\" is not {allowed}")),
            "{e}"
        );
    }
    std::fs::write(dir.join("cases.csv"), &csv).unwrap();
    assert!(arrow_table::read_table(&dir, Table::Cases).is_ok());
    for (n, k) in [
        ("notch_phase_deg", ColumnKind::Text),
        ("n_cells", ColumnKind::UInt),
        ("between_poles", ColumnKind::Code(vec!["keep", "relax"])),
        ("a_column_from_the_future", ColumnKind::Text),
    ] {
        assert_eq!(arrow_table::cases_kind(n), k, "{n}");
    }
}

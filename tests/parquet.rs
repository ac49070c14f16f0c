//! Parquet output (issue 29): `sweep --format parquet` (and the sweep file's `format`) writes
//! `cases.parquet` (and `designs.parquet`) from `cases.csv` when the run completes. Decoded
//! with the parquet crate's Arrow reader, every cell equals the CSV text; its types and
//! metadata (units, fingerprint, sweep.toml) are the Arrow table's; a merge of two shards
//! decodes to the unsharded run's table; `export` of an existing folder equals a run with
//! `--format parquet`; a resumed run after a kill writes the same file; bad values of
//! `--format`, the `format` key and `export --to`, and an unfinished or busy folder, exit 2
//! with nothing written.

#[path = "common/arrow_cells.rs"]
mod arrow_cells;
mod common;

use arrow_array::RecordBatch;
use arrow_cells::{TOLERANCE, all_cells, run_sweep, run_sweep_with};
use arrow_schema::SchemaRef;
use common::{ok, read, refused, rotorsweep_in as rotorsweep};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rotorsweep::sweep::arrow_table::{self, Table};
use std::path::Path;

/// Decodes `path` with the parquet crate's Arrow reader: the schema, the batches and the
/// Parquet file's own key-value metadata.
fn decode(path: &Path) -> (SchemaRef, Vec<RecordBatch>, Vec<(String, String)>) {
    let f = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let b = ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let kv = b
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let schema = b.schema().clone();
    let batches = b.build().unwrap().map(|r| r.unwrap()).collect();
    (schema, batches, kv)
}

/// The CSV rows of `path` as cells.
fn csv_cells(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = read(path);
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// Asserts that `<table>.parquet` of `dir` decodes to its CSV, cell by cell, with the Arrow
/// table's schema (types, field metadata) and the folder's metadata; returns the cells.
fn check_parquet(dir: &Path, table: Table) -> Vec<Vec<String>> {
    let (schema, batches, kv) = decode(&dir.join(table.parquet_file()));
    let (header, rows) = csv_cells(&dir.join(table.csv_file()));
    let want = arrow_table::read_table(dir, table).unwrap().schema();
    assert_eq!(schema.fields().len(), header.len());
    for (f, w) in schema.fields().iter().zip(want.fields()) {
        assert_eq!(f.name(), w.name());
        assert_eq!(f.data_type(), w.data_type(), "{}", f.name());
        assert_eq!(f.metadata(), w.metadata(), "{}", f.name());
    }
    assert_eq!(schema.metadata(), want.metadata());
    for k in [arrow_table::META_FINGERPRINT, arrow_table::META_SWEEP_TOML] {
        let v = kv.iter().find(|(key, _)| key == k).map(|(_, v)| v);
        assert_eq!(v, Some(&want.metadata()[k]), "file key-value {k}");
    }
    let cells = all_cells(&batches);
    assert_eq!(cells.len(), rows.len(), "rows");
    let mut nan = 0;
    for (r, (got, csv)) in cells.iter().zip(&rows).enumerate() {
        for (c, (g, t)) in got.iter().zip(csv).enumerate() {
            assert!(
                g == t || (t == "-" && g == "NaN"),
                "{}: row {}, column {}: Parquet {g:?}, CSV {t:?}",
                table.parquet_file(),
                r + 1,
                header[c]
            );
            nan += usize::from(g == "NaN");
        }
    }
    println!(
        "{}: {} rows x {} columns equal to the CSV ({nan} NaN cells); fingerprint {}",
        table.parquet_file(),
        rows.len(),
        header.len(),
        want.metadata()[arrow_table::META_FINGERPRINT]
    );
    cells
}

/// `--format parquet` on a tolerance study: both Parquet files decode to their CSV, cell by
/// cell, with the types and metadata; the outcome is a dictionary column; the units are in
/// the fields. Without `--format` no Parquet file is written.
#[test]
fn parquet_decodes_to_the_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let dir = run_sweep_with(d, "tol", TOLERANCE, &["--format", "csv,parquet"]);
    check_parquet(&dir, Table::Cases);
    check_parquet(&dir, Table::Designs);
    let (schema, _, _) = decode(&dir.join("cases.parquet"));
    let outcome = schema.field_with_name("outcome").unwrap();
    println!("outcome: {}", outcome.data_type());
    assert!(matches!(
        outcome.data_type(),
        arrow_schema::DataType::Dictionary(_, _)
    ));
    assert_eq!(
        schema.field_with_name("max_current_a").unwrap().metadata()["unit"],
        "A"
    );
    assert_eq!(
        schema.metadata()[arrow_table::META_SWEEP_TOML],
        read(dir.join("sweep.toml"))
    );
    let plain = run_sweep(d, "plain", TOLERANCE);
    assert!(!plain.join("cases.parquet").exists());
    assert!(!plain.join("designs.parquet").exists());
    assert_eq!(
        read(plain.join("cases.csv")),
        read(dir.join("cases.csv")),
        "--format does not change cases.csv"
    );
}

/// A smoke-sized sweep with the `format` key (so every shard and the merge ask for Parquet).
const KEYED: &str = r#"
name = "keyed"
scenario = "step"
format = "csv,parquet"
[base]
t_end_s = 0.05
[[axis]]
param = "p_a_per_m"
values = [4000.0, 12039.0, 24000.0]
[[axis]]
param = "d_as_per_m"
values = [20.0, 200.0]
"#;

/// Two shards of a sweep whose file asks for Parquet, merged: the merged `cases.parquet`
/// decodes to the unsharded run's table (cells and metadata); the shards hold their own.
#[test]
fn merged_shards_equal_the_unsharded_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let whole = run_sweep(d, "whole", KEYED);
    let s0 = run_sweep_with(d, "s0", KEYED, &["--shard", "0/2"]);
    let s1 = run_sweep_with(d, "s1", KEYED, &["--shard", "1/2"]);
    for s in [&s0, &s1] {
        assert!(
            s.join("cases.parquet").is_file(),
            "{} has its own",
            s.display()
        );
    }
    ok(
        &rotorsweep(&["merge", "s0", "s1", "--out", "m"], d),
        "merge",
    );
    let merged = check_parquet(&d.join("m"), Table::Cases);
    let single = check_parquet(&whole, Table::Cases);
    assert_eq!(merged, single, "merged cells equal the unsharded run's");
    let (ms, _, _) = decode(&d.join("m/cases.parquet"));
    let (ws, _, _) = decode(&whole.join("cases.parquet"));
    assert_eq!(ms, ws, "schemas with metadata equal");
    println!(
        "merged: {} rows, schema metadata {:?}",
        merged.len(),
        ms.metadata().keys().collect::<Vec<_>>()
    );
    // shards run with the flag (the file without the key): the merge sees their Parquet files
    let text = KEYED.replace("format = \"csv,parquet\"\n", "");
    run_sweep_with(d, "f0", &text, &["--shard", "0/2", "--format", "parquet"]);
    run_sweep_with(d, "f1", &text, &["--shard", "1/2", "--format", "parquet"]);
    ok(
        &rotorsweep(&["merge", "f0", "f1", "--out", "fm"], d),
        "merge",
    );
    assert_eq!(check_parquet(&d.join("fm"), Table::Cases), single);
    // shards without Parquet: none in the merge
    run_sweep_with(d, "n0", &text, &["--shard", "0/2"]);
    run_sweep_with(d, "n1", &text, &["--shard", "1/2"]);
    ok(
        &rotorsweep(&["merge", "n0", "n1", "--out", "nm"], d),
        "merge",
    );
    assert!(!d.join("nm/cases.parquet").exists());
}

/// `export DIR --to parquet` of a folder run without Parquet writes what a run with
/// `--format parquet` writes (decoded tables and metadata equal), and changes no other file.
#[test]
fn export_equals_a_run_with_format_parquet() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let run = run_sweep_with(d, "tol", TOLERANCE, &["--format", "parquet"]);
    let later = run_sweep(d, "later", TOLERANCE);
    let before = read(later.join("cases.csv"));
    let o = rotorsweep(&["export", "later", "--to", "parquet"], d);
    ok(&o, "export");
    println!("export: {}", common::err(&o).trim());
    assert_eq!(read(later.join("cases.csv")), before);
    for t in [Table::Cases, Table::Designs] {
        let a = check_parquet(&run, t);
        let b = check_parquet(&later, t);
        assert_eq!(a, b, "{}", t.parquet_file());
        let (sa, _, _) = decode(&run.join(t.parquet_file()));
        let (sb, _, _) = decode(&later.join(t.parquet_file()));
        assert_eq!(sa, sb, "{} schema", t.parquet_file());
    }
}

/// A run killed before it finished (its rows cut back as a kill leaves them: whole checked
/// rows, no summary, no Parquet) and resumed with `--format parquet` writes the uninterrupted
/// run's Parquet; a finished folder whose Parquet file went missing (a kill after summary.json)
/// gets it back from `--resume`.
#[test]
fn resume_after_a_kill_writes_the_same_parquet() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = KEYED.replace("format = \"csv,parquet\"\n", "");
    let full = run_sweep_with(d, "full", &text, &["--format", "parquet"]);
    let cut = run_sweep_with(d, "cut", &text, &["--format", "parquet"]);
    for f in ["cases.csv", "cases.sum"] {
        let t = read(cut.join(f));
        let keep = 2 + usize::from(f == "cases.csv");
        let kept: String = t.split_inclusive('\n').take(keep).collect();
        std::fs::write(cut.join(f), kept).unwrap();
    }
    std::fs::remove_file(cut.join("summary.json")).unwrap();
    std::fs::remove_file(cut.join("cases.parquet")).unwrap();
    let resume = ["--format", "parquet", "--resume"];
    run_sweep_with(d, "cut", &text, &resume);
    let want = check_parquet(&full, Table::Cases);
    assert_eq!(
        check_parquet(&cut, Table::Cases),
        want,
        "resumed after a kill"
    );
    std::fs::remove_file(cut.join("cases.parquet")).unwrap();
    run_sweep_with(d, "cut", &text, &resume);
    assert_eq!(
        check_parquet(&cut, Table::Cases),
        want,
        "resumed a finished run"
    );
    println!(
        "resumed runs: {} rows equal to the uninterrupted run's",
        want.len()
    );
}

/// Bad `--format`, `format` key and `--to` values, and an unfinished or busy folder: exit 2,
/// a message naming the value (or folder) and what is allowed, nothing written.
#[test]
fn bad_values_and_folders_exit_2_writing_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("k.toml"), KEYED).unwrap();
    for bad in ["json", "csv,json", "Parquet", ""] {
        let o = rotorsweep(&["sweep", "k.toml", "--out", "o", "--format", bad], d);
        refused(
            &o,
            "--format",
            &[
                &format!("--format {bad:?}: allowed are csv, parquet, csv,parquet"),
                "cases.csv is always written",
            ],
        );
        assert!(
            !d.join("o").exists(),
            "nothing written for --format {bad:?}"
        );
    }
    std::fs::write(d.join("x.toml"), KEYED.replace("csv,parquet", "xml")).unwrap();
    let o = rotorsweep(&["sweep", "x.toml", "--out", "o"], d);
    refused(
        &o,
        "format key",
        &["x.toml: line 4: format = \"xml\": allowed are csv, parquet, csv,parquet"],
    );
    assert!(!d.join("o").exists());
    let dir = run_sweep(d, "k", KEYED);
    std::fs::remove_file(dir.join("cases.parquet")).unwrap();
    let o = rotorsweep(&["export", "k", "--to", "csv"], d);
    refused(&o, "--to", &["--to \"csv\": allowed is parquet"]);
    let o = rotorsweep(&["export", "nowhere", "--to", "parquet"], d);
    refused(&o, "no folder", &["nowhere: no such folder"]);
    {
        let _busy = rotorsweep::output::DirLock::acquire(&dir).unwrap();
        let o = rotorsweep(&["export", "k", "--to", "parquet"], d);
        refused(&o, "busy folder", &["in use by another rotorsweep"]);
    }
    std::fs::remove_file(dir.join("summary.json")).unwrap();
    let o = rotorsweep(&["export", "k", "--to", "parquet"], d);
    refused(
        &o,
        "unfinished folder",
        &["the run is not finished (no summary.json)", "--resume"],
    );
    assert!(!dir.join("cases.parquet").exists(), "nothing written");
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("parquet"))
        .collect();
    assert!(left.is_empty(), "no temporary Parquet file left: {left:?}");
}

//! docs/FORMATS.md is generated from the parameter table (crates/sweep/src/formats.rs): this test
//! regenerates it and fails when the committed page differs (`UPDATE_FORMATS=1` rewrites it),
//! and checks that every `cases.csv` column and `summary.json` key of a real run is on it.

use rotorsweep::backend::CpuBackend;
use rotorsweep::sweep::formats::{SUMMARY_DOCS, column_doc, reference_page};
use rotorsweep::sweep::{engine, file};
use std::path::Path;

/// The committed page is the generated one.
#[test]
fn formats_page_is_up_to_date() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/FORMATS.md");
    let page = reference_page();
    if std::env::var_os("UPDATE_FORMATS").is_some() {
        std::fs::write(&path, &page).unwrap();
        println!("wrote {}", path.display());
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    println!(
        "generated {} bytes, committed {} bytes",
        page.len(),
        committed.len()
    );
    assert!(
        committed == page,
        "docs/FORMATS.md is out of date: run UPDATE_FORMATS=1 cargo test --release --test formats_page"
    );
}

/// Every column of a real `cases.csv` and every key of its `summary.json` is described.
#[test]
fn every_column_and_summary_key_is_documented() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"f\"\nlinear = false\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n[base]\nt_end_s = 0.001\nt_step_s = 0.0005\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [9000.0, 12000.0]\n[[axis]]\nparam = \"d_as_per_m\"\nvalues = [100.0]\n".to_string();
    let plan = file::parse(Path::new("f.toml"), &text).unwrap();
    let v = engine::validate(&plan, 0..plan.n_cases).unwrap();
    let opts = engine::RunOptions {
        out: tmp.path().join("out"),
        sweep_file: "f.toml".into(),
        sweep_text: text.clone(),
        shard: None,
        resume: false,
        chunk: 4,
        quiet: true,
        repair: false,
        allow_mixed: false,
    };
    engine::run(&plan, &v, &CpuBackend::new(1).unwrap(), &opts).unwrap();
    let csv = std::fs::read_to_string(tmp.path().join("out/cases.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for c in &header {
        assert!(
            column_doc(c).is_some(),
            "cases.csv column {c} is not documented"
        );
    }
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    let mut keys = Vec::new();
    for (k, v) in summary.as_object().unwrap() {
        keys.push(k.clone());
        if let Some(o) = v.as_object() {
            keys.extend(o.keys().map(|s| format!("{k}.{s}")));
        }
    }
    let documented: Vec<&str> = SUMMARY_DOCS.iter().map(|d| d.0).collect();
    println!(
        "{} columns, {} summary keys checked",
        header.len(),
        keys.len()
    );
    for k in &keys {
        assert!(
            documented.contains(&k.as_str()),
            "summary.json key {k} is not documented"
        );
    }
    for d in &documented {
        assert!(
            keys.iter().any(|k| k == d),
            "documented summary key {d} is not written"
        );
    }
}

/// The Parquet section names every schema metadata key the writer puts in a table (the page
/// spells them; the writer's constants are the keys).
#[test]
fn parquet_metadata_keys_are_the_writers() {
    use rotorsweep::sweep::arrow_table::{
        META_FINGERPRINT, META_RANGE, META_SWEEP_TOML, META_TABLE, META_VERSION,
    };
    let page = reference_page();
    let section = &page[page.find("## Parquet files").expect("a Parquet section")..];
    let keys: Vec<&str> = [META_TABLE, META_FINGERPRINT, META_SWEEP_TOML]
        .into_iter()
        .chain(META_RANGE)
        .chain([META_VERSION])
        .collect();
    println!("{} metadata keys: {keys:?}", keys.len());
    for k in keys {
        assert!(
            section.contains(&format!("`{k}`")),
            "{k} not in the Parquet section"
        );
    }
}

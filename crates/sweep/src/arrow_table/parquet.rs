//! A folder's table written as Parquet from its CSV ([`write_parquet`]): `cases.parquet` from
//! `cases.csv`, `designs.parquet` from `designs.csv`. The CSV stays the folder's record (the
//! journal that resume, repair and `merge` check); the Parquet file is rebuilt from it whole,
//! under a temporary name renamed into place ([`model::output::AtomicFile`]), so a reader never
//! sees half a file and a killed write leaves the previous file (or none).
//!
//! The file: the Arrow schema of [`super`] (types, field metadata `unit` and `meaning`), one
//! row group per [`BATCH_ROWS`] rows, Snappy pages, and the schema metadata (fingerprint,
//! `sweep.toml`, case range, version) both in the embedded Arrow schema and as the Parquet
//! file's own key-value metadata, so readers without Arrow see it too.

use super::{BATCH_ROWS, Table, TableReader};
use model::error::Error;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::path::{Path, PathBuf};

/// Writes `dir/<table>.parquet` from `dir/<table>.csv` (every complete row), atomically;
/// returns its path.
pub fn write_parquet(dir: &Path, table: Table) -> Result<PathBuf, Error> {
    let out = dir.join(table.parquet_file());
    let r = TableReader::open(dir, table)?;
    let schema = r.schema().clone();
    let pq = |e: parquet::errors::ParquetError| Error::Input(format!("{}: {e}", out.display()));
    let mut kv: Vec<KeyValue> = schema
        .metadata()
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    kv.sort_by(|a, b| a.key.cmp(&b.key));
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(BATCH_ROWS))
        .set_created_by(format!("rotorsweep {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata(Some(kv))
        .build();
    let mut file = model::output::AtomicFile::create(&out)?;
    let mut w = ArrowWriter::try_new(file.writer(), schema, Some(props)).map_err(pq)?;
    r.for_each_batch(BATCH_ROWS, |b| w.write(&b).map_err(pq))?;
    w.close().map_err(pq)?;
    file.commit()?;
    Ok(out)
}

/// The tables of folder `dir`: `cases`, and `designs` where `designs.csv` is there.
pub fn tables_of(dir: &Path) -> Vec<Table> {
    let mut t = vec![Table::Cases];
    if dir.join(Table::Designs.csv_file()).is_file() {
        t.push(Table::Designs);
    }
    t
}

/// Writes the Parquet file of every table of the finished folder `dir` ([`tables_of`],
/// [`write_parquet`]); returns their paths. The caller holds the folder's lock.
pub fn write_folder(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    tables_of(dir)
        .into_iter()
        .map(|t| write_parquet(dir, t))
        .collect()
}

/// `rotorsweep export DIR --to parquet`: the Parquet files of an existing finished folder.
/// Refused (an input error, nothing written) when `dir` is not a results folder, its run is
/// unfinished (no `summary.json`, or `cases.csv` ends in a killed run's partial row), or
/// another rotorsweep holds its lock.
pub fn export(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    use crate::folder::{CASES_FILE, CasesReader, STATE_FILE, SUMMARY_FILE};
    if !dir.is_dir() {
        return Err(Error::Input(format!("{}: no such folder", dir.display())));
    }
    for f in [CASES_FILE, STATE_FILE] {
        if !dir.join(f).is_file() {
            return Err(Error::Input(format!(
                "{}: not a rotorsweep results folder (no {f}); give the output folder of `rotorsweep sweep` or `merge`",
                dir.display()
            )));
        }
    }
    // taken before the checks, so a run cannot start (or end) between them and the writing
    let _lock = model::output::DirLock::acquire(dir)?;
    let unfinished = |why: &str| {
        Error::Input(format!(
            "{}: the run is not finished ({why}); finish it with `rotorsweep sweep FILE --out {} --resume` (or `merge` the shards), then export",
            dir.display(),
            dir.display()
        ))
    };
    if !dir.join(SUMMARY_FILE).is_file() {
        return Err(unfinished("no summary.json"));
    }
    for t in tables_of(dir) {
        let mut rd = CasesReader::open(&dir.join(t.csv_file()))?;
        rd.for_each_line(|_| Ok(()))?;
        if rd.partial_tail() {
            return Err(unfinished(&format!(
                "{} ends in a partial row",
                t.csv_file()
            )));
        }
    }
    write_folder(dir)
}

//! A folder's CSV table read into Arrow record batches through [`crate::folder::CasesReader`]
//! (strict: a row with the wrong number of fields, or a cell that is not of its column's
//! [`ColumnKind`], is an error naming the file, row and column), and the IPC stream of them.

use super::{BATCH_ROWS, ColumnKind, Table, folder_metadata, schema};
use crate::folder::{CasesReader, Row};
use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int8Builder, StringBuilder, UInt64Builder,
};
use arrow_array::types::Int8Type;
use arrow_array::{ArrayRef, DictionaryArray, RecordBatch, StringArray};
use arrow_schema::SchemaRef;
use model::error::Error;
use std::path::Path;
use std::sync::Arc;

/// One column being filled.
enum Builder {
    UInt(UInt64Builder),
    Real(Float64Builder),
    Flag(BooleanBuilder),
    Code(Int8Builder, Arc<StringArray>, Vec<&'static str>),
    Text(StringBuilder),
}

impl Builder {
    fn new(kind: &ColumnKind) -> Self {
        match kind {
            ColumnKind::UInt => Builder::UInt(UInt64Builder::new()),
            ColumnKind::Real => Builder::Real(Float64Builder::new()),
            ColumnKind::Flag => Builder::Flag(BooleanBuilder::new()),
            ColumnKind::Code(words) => Builder::Code(
                Int8Builder::new(),
                Arc::new(StringArray::from(words.clone())),
                words.clone(),
            ),
            ColumnKind::Text => Builder::Text(StringBuilder::new()),
        }
    }

    /// Appends cell `s`; `Err` says what the column allows.
    fn push(&mut self, s: &str) -> Result<(), String> {
        match self {
            Builder::UInt(b) => b.append_value(
                s.parse::<u64>()
                    .map_err(|_| "a whole number >= 0".to_string())?,
            ),
            Builder::Real(b) => b.append_value(match s {
                "-" => f64::NAN,
                s => s
                    .parse::<f64>()
                    .map_err(|_| "a number, NaN or -".to_string())?,
            }),
            Builder::Flag(b) => b.append_value(match s {
                "true" => true,
                "false" => false,
                _ => return Err("true or false".into()),
            }),
            Builder::Code(b, _, words) => match words.iter().position(|w| *w == s) {
                Some(k) => b.append_value(k as i8),
                None if s == "-" => b.append_null(),
                None => return Err(format!("one of {} or -", words.join(", "))),
            },
            Builder::Text(b) => b.append_value(s),
        }
        Ok(())
    }

    /// The column so far (the builder is emptied).
    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::UInt(b) => Arc::new(b.finish()),
            Builder::Real(b) => Arc::new(b.finish()),
            Builder::Flag(b) => Arc::new(b.finish()),
            Builder::Code(b, values, _) => Arc::new(
                DictionaryArray::<Int8Type>::try_new(b.finish(), values.clone())
                    .expect("keys index the column's words"),
            ),
            Builder::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// A folder's table open for reading: its schema is known before the first row is read.
pub struct TableReader {
    path: std::path::PathBuf,
    rd: CasesReader,
    names: Vec<String>,
    schema: SchemaRef,
    table: Table,
}

impl TableReader {
    /// Opens `table` of folder `dir`: its CSV header, `state.json` and `sweep.toml` (the
    /// schema metadata).
    pub fn open(dir: &Path, table: Table) -> Result<Self, Error> {
        let path = dir.join(table.csv_file());
        let rd = CasesReader::open(&path)?;
        let names = rd.header()?.names().to_vec();
        let schema = schema(table, &names, folder_metadata(dir, table)?);
        Ok(TableReader {
            path,
            rd,
            names,
            schema,
            table,
        })
    }

    /// The schema.
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// Reads the rows in record batches of at most `rows` rows (>= 1), in file order, calling
    /// `f` on each (never on an empty batch). Reads the complete rows on disk (a killed run's
    /// partial last line is not read); the caller decides whether the folder must be finished.
    pub fn for_each_batch(
        mut self,
        rows: usize,
        mut f: impl FnMut(RecordBatch) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let (path, names, schema) = (&self.path, &self.names, &self.schema);
        let mut cols: Vec<Builder> = names
            .iter()
            .map(|n| Builder::new(&self.table.kind(n)))
            .collect();
        let rows = rows.max(1);
        let mut in_batch = 0;
        let flush = |cols: &mut Vec<Builder>| {
            let arrays: Vec<ArrayRef> = cols.iter_mut().map(Builder::finish).collect();
            RecordBatch::try_new(schema.clone(), arrays)
                .map_err(|e| Error::Input(format!("{}: {e}", path.display())))
        };
        self.rd.for_each_row(|_, row: Row<'_>| {
            for (c, b) in cols.iter_mut().enumerate() {
                let s = row.get(c);
                b.push(s).map_err(|allowed| {
                    Error::Input(format!(
                        "{}: row {}, column {}: {s:?} is not {allowed}",
                        path.display(),
                        row.index + 1,
                        names[c]
                    ))
                })?;
            }
            in_batch += 1;
            if in_batch == rows {
                in_batch = 0;
                f(flush(&mut cols)?)?;
            }
            Ok(())
        })?;
        if in_batch > 0 {
            f(flush(&mut cols)?)?;
        }
        Ok(())
    }
}

/// Reads `table` of folder `dir` in record batches of at most `rows` rows, calling `f` on each
/// ([`TableReader::for_each_batch`]); returns the schema.
pub fn for_each_batch(
    dir: &Path,
    table: Table,
    rows: usize,
    f: impl FnMut(RecordBatch) -> Result<(), Error>,
) -> Result<SchemaRef, Error> {
    let r = TableReader::open(dir, table)?;
    let schema = r.schema().clone();
    r.for_each_batch(rows, f)?;
    Ok(schema)
}

/// `table` of folder `dir` as one record batch (every complete row; the schema's empty batch
/// when there is none).
pub fn read_table(dir: &Path, table: Table) -> Result<RecordBatch, Error> {
    let mut one = None;
    let schema = for_each_batch(dir, table, usize::MAX, |b| {
        one = Some(b);
        Ok(())
    })?;
    Ok(one.unwrap_or_else(|| RecordBatch::new_empty(schema)))
}

/// `table` of folder `dir` as an Arrow IPC stream (the schema with its metadata, then record
/// batches of [`BATCH_ROWS`] rows): what `pyarrow.ipc.open_stream(bytes).read_all()` reads.
pub fn ipc_stream(dir: &Path, table: Table) -> Result<Vec<u8>, Error> {
    let r = TableReader::open(dir, table)?;
    let path = r.path.clone();
    let arrow = |e: arrow_schema::ArrowError| Error::Input(format!("{}: {e}", path.display()));
    let mut out = Vec::new();
    let mut w = arrow_ipc::writer::StreamWriter::try_new(&mut out, r.schema()).map_err(arrow)?;
    r.for_each_batch(BATCH_ROWS, |b| w.write(&b).map_err(arrow))?;
    w.finish().map_err(arrow)?;
    drop(w);
    Ok(out)
}

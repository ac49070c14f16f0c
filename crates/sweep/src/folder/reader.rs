//! The one reader of `cases.csv`: typed rows ([`CasesReader`], streamed, so a million-row
//! file needs no memory; [`Table`] in memory for small files) or raw lines for the checksum
//! scan ([`CasesReader::for_each_line`]). Resume, repair, `merge`, `plot`, `paper`, the map
//! reduction and the tolerance reduction read through here.
//!
//! `cases.csv` is our own format (`sweep::columns`): a header line, then one line per case,
//! fields separated by commas, none quoted (no value holds a comma or quote). The reader is
//! strict: a row with another number of fields than the header is an error naming the file and
//! the row. A last line without its newline is a partial row of a killed run: the reader stops
//! before it and reports it ([`CasesReader::partial_tail`]).

use model::case::params::{ParamSpec, Value};
use model::case::{CaseParams, Scenario};
use model::error::Error;
use model::metrics::Outcome;
use std::collections::VecDeque;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// The columns of a `cases.csv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    path: PathBuf,
    names: Vec<String>,
}

impl Header {
    /// Column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The header line as written (without newline).
    pub fn line(&self) -> String {
        self.names.join(",")
    }

    /// The index of column `name`, if present.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|h| h == name)
    }

    /// The index of column `name`; an input error naming the file when it is missing.
    pub fn col(&self, name: &str) -> Result<usize, Error> {
        self.find(name)
            .ok_or_else(|| Error::Input(format!("{}: no column {name}", self.path.display())))
    }
}

/// One row of a `cases.csv`: its fields as written.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// 0-based row number (the case's position in the file).
    pub index: u64,
    /// The line without its newline.
    pub line: &'a str,
    spans: &'a [(usize, usize)],
}

impl<'a> Row<'a> {
    /// All fields, in order.
    pub fn fields(&self) -> impl Iterator<Item = &'a str> + '_ {
        self.spans.iter().map(|&(a, b)| &self.line[a..b])
    }

    /// Field `c` as written.
    pub fn get(&self, c: usize) -> &'a str {
        let (a, b) = self.spans[c];
        &self.line[a..b]
    }

    /// Field `c` as a number (NaN when it is not one: `NaN`, `-`).
    pub fn num(&self, c: usize) -> f64 {
        self.get(c).parse().unwrap_or(f64::NAN)
    }

    /// The `case_id` (the first column).
    pub fn case_id(&self) -> Option<u64> {
        self.get(0).parse().ok()
    }

    /// The outcome in column `c` of `header`; an input error naming the file and row when
    /// it is not one.
    pub fn outcome(&self, header: &Header, c: usize) -> Result<Outcome, Error> {
        Outcome::parse(self.get(c)).ok_or_else(|| {
            Error::Input(format!(
                "{}: row {}: outcome {:?} is not stable/unsettled/diverged/touchdown",
                header.path.display(),
                self.index + 1,
                self.get(c)
            ))
        })
    }

    /// The value of parameter `spec` (its column in `header`).
    pub fn param(&self, header: &Header, spec: &ParamSpec) -> Result<Value, Error> {
        spec.parse_text(self.get(header.col(spec.name)?))
    }

    /// The case parameters written in this row: every parameter of the table set to its
    /// resolved value (so `resolve()` gives the row's case again).
    pub fn case_params(&self, header: &Header) -> Result<CaseParams, Error> {
        let scenario = Scenario::parse(self.get(header.col("scenario")?))?;
        let mut p = CaseParams::new(scenario);
        for spec in model::case::params::PARAMS {
            let v = self.param(header, spec)?;
            (spec.set)(&mut p, v).map_err(Error::Input)?;
        }
        Ok(p)
    }
}

/// One row of a `cases.csv` as text ([`CasesReader::for_each_line`]).
#[derive(Debug, Clone, Copy)]
pub struct RawRow<'a> {
    /// 0-based row number.
    pub index: u64,
    /// The line without its newline.
    pub line: &'a str,
    /// Bytes of the file up to the end of this line (header included).
    pub end: u64,
}

/// A streaming reader of one `cases.csv`.
pub struct CasesReader {
    path: PathBuf,
    r: std::io::BufReader<std::fs::File>,
    header: Option<Header>,
    line: String,
    complete_bytes: u64,
    rows: u64,
    partial: bool,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

impl CasesReader {
    /// Opens `path` and reads its header line. A header without its newline (a run killed
    /// while writing it) leaves [`Self::header`] an error and [`Self::partial_tail`] true.
    pub fn open(path: &Path) -> Result<Self, Error> {
        let f = std::fs::File::open(path).map_err(io(path))?;
        let mut rd = CasesReader {
            path: path.to_path_buf(),
            r: std::io::BufReader::new(f),
            header: None,
            line: String::new(),
            complete_bytes: 0,
            rows: 0,
            partial: false,
        };
        if rd.read_line()? {
            rd.header = Some(Header {
                path: rd.path.clone(),
                names: rd.line.split(',').map(String::from).collect(),
            });
        }
        Ok(rd)
    }

    /// Reads the next complete line into `self.line` (without newline); false at the end or
    /// at a partial last line.
    fn read_line(&mut self) -> Result<bool, Error> {
        self.line.clear();
        let n = self.r.read_line(&mut self.line).map_err(io(&self.path))?;
        if n == 0 {
            return Ok(false);
        }
        if !self.line.ends_with('\n') {
            self.partial = true;
            return Ok(false);
        }
        self.complete_bytes += n as u64;
        self.line.pop();
        Ok(true)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The columns; an error when the file has no complete header line.
    pub fn header(&self) -> Result<&Header, Error> {
        self.header.as_ref().ok_or_else(|| {
            Error::Input(format!(
                "{}: no complete header line (not a finished rotorsweep cases.csv)",
                self.path.display()
            ))
        })
    }

    /// Calls `f` on every complete row's text as written, in order, without splitting it
    /// into fields (a damaged row is still a line): the checksum scan of resume and merge
    /// ([`RawRow`]). Nothing is called when the file has no complete header line.
    pub(crate) fn for_each_line(
        &mut self,
        mut f: impl FnMut(RawRow<'_>) -> Result<(), Error>,
    ) -> Result<(), Error> {
        if self.header.is_none() {
            return Ok(());
        }
        while self.read_line()? {
            let row = RawRow {
                index: self.rows,
                line: self.line.as_str(),
                end: self.complete_bytes,
            };
            f(row)?;
            self.rows += 1;
        }
        Ok(())
    }

    /// Calls `f` on every complete row, in order. A row whose field count differs from the
    /// header's is an error naming the file and row.
    pub(crate) fn for_each_row(
        &mut self,
        mut f: impl FnMut(&Header, Row<'_>) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let header = self.header()?.clone();
        let width = header.names.len();
        let mut spans: Vec<(usize, usize)> = Vec::with_capacity(width);
        loop {
            if !self.read_line()? {
                return Ok(());
            }
            let line = self.line.as_str();
            spans.clear();
            let mut at = 0;
            for field in line.split(',') {
                spans.push((at, at + field.len()));
                at += field.len() + 1;
            }
            if spans.len() != width {
                return Err(Error::Input(format!(
                    "{}: row {} has {} fields, the header {width}",
                    self.path.display(),
                    self.rows + 1,
                    spans.len()
                )));
            }
            let row = Row {
                index: self.rows,
                line,
                spans: &spans,
            };
            f(&header, row)?;
            self.rows += 1;
        }
    }

    /// Calls `f` on every row, checking that row k is case `first_case + k` (the rows of a
    /// sweep output, in case order).
    pub fn for_each_case(
        &mut self,
        first_case: u64,
        mut f: impl FnMut(&Header, u64, Row<'_>) -> Result<(), Error>,
    ) -> Result<(), Error> {
        let path = self.path.clone();
        self.for_each_row(|h, row| {
            let id = first_case + row.index;
            if row.case_id() != Some(id) {
                return Err(Error::Input(format!(
                    "{}: row {} has case_id {}, expected {id}",
                    path.display(),
                    row.index + 1,
                    row.get(0)
                )));
            }
            f(h, id, row)
        })
    }

    /// Complete rows read so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Bytes of the complete lines read so far (header included): where a resumed run cuts.
    pub(crate) fn complete_bytes(&self) -> u64 {
        self.complete_bytes
    }

    /// Whether the reader stopped at a line without its newline.
    pub(crate) fn partial_tail(&self) -> bool {
        self.partial
    }
}

/// A whole small `cases.csv` in memory (the `paper` sweeps), addressed by row and column name.
#[derive(Debug, Clone)]
pub struct Table {
    header: Header,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path` through [`CasesReader`].
    pub fn read(path: &Path) -> Result<Self, Error> {
        let mut rd = CasesReader::open(path)?;
        let mut rows = Vec::new();
        rd.for_each_row(|_, r| {
            rows.push(r.fields().map(String::from).collect());
            Ok(())
        })?;
        Ok(Table {
            header: rd.header()?.clone(),
            rows,
        })
    }

    /// The columns.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The text in row `r`, column `col` ("" when the column is missing).
    pub fn get(&self, r: usize, col: &str) -> &str {
        self.header
            .find(col)
            .map(|c| self.rows[r][c].as_str())
            .unwrap_or("")
    }

    /// The number in row `r`, column `col` (NaN when missing or not a number).
    pub fn num(&self, r: usize, col: &str) -> f64 {
        self.get(r, col).parse().unwrap_or(f64::NAN)
    }

    /// A whole numeric column.
    pub fn column(&self, col: &str) -> Vec<f64> {
        (0..self.len()).map(|r| self.num(r, col)).collect()
    }
}

/// The data lines of `path` (every line after the header, without its newline): the rows a
/// resumed refinement replays and `merge` takes from a refined shard, after their checksums
/// were checked.
pub fn data_lines(path: &Path) -> Result<VecDeque<String>, Error> {
    let f = std::fs::File::open(path).map_err(io(path))?;
    let mut rows = VecDeque::new();
    for (k, l) in std::io::BufReader::new(f).lines().enumerate() {
        let l = l.map_err(io(path))?;
        if k > 0 {
            rows.push_back(l);
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// damaged, not refused), ends before a partial last line, and gives each line's end.
    #[test]
    fn raw_lines_keep_damaged_rows_and_stop_before_a_partial_tail() {
        let dir = tempfile::tempdir().expect("temp dir");
        let p = dir.path().join(super::super::names::CASES_FILE);
        std::fs::write(&p, "case_id,x\n0,1\n1,2,extra\n2,").expect("write");
        let mut rd = CasesReader::open(&p).expect("open");
        let mut seen = Vec::new();
        rd.for_each_line(|r| {
            seen.push((r.index, r.line.to_string(), r.end));
            Ok(())
        })
        .expect("raw lines");
        println!("lines: {seen:?}, partial tail: {}", rd.partial_tail());
        assert_eq!(
            seen,
            vec![(0, "0,1".into(), 14), (1, "1,2,extra".into(), 24)]
        );
        assert!(rd.partial_tail());
        // the typed reader refuses the same row, naming it
        let err = CasesReader::open(&p)
            .expect("open")
            .for_each_row(|_, _| Ok(()))
            .expect_err("a row of 3 fields under a header of 2");
        println!("typed reader: {err}");
        assert!(err.to_string().contains("row 2 has 3 fields"), "{err}");
    }
}

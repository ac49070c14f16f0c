//! Writing `cases.csv` + `cases.sum`: the row sink seam ([`RowSink`]) and its one
//! implementation ([`CasesWriter`]), used by plain sweeps, both refinements, `--repair`
//! ([`CasesWriter::rewrite`]) and `merge` ([`CasesWriter::concat`]).
//!
//! A second format (e.g. a columnar file beside `cases.csv`) implements [`RowSink`]: the engine
//! hands every sink the same rows, in case order, as `cases.csv` text (fields in header order,
//! joined by commas, none holding a comma), so a sink never needs the engine's types.

use super::names::{CASES_FILE, SUMS_FILE};
use super::sums::sum_line;
use model::error::Error;
use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Where a run's rows go, in case order, one chunk at a time.
pub trait RowSink {
    /// Appends the rows of cases `ids` (`lines[k]`, no newline, is the row of case `ids[k]`)
    /// and makes them durable before returning: a row counts as done once a sink returned.
    fn append(&mut self, ids: &[u64], lines: &[String]) -> Result<(), Error>;

    /// Rows on disk so far (those found at open included).
    fn rows_on_disk(&self) -> u64;
}

/// `cases.csv` and `cases.sum` of a folder, open for appending: each chunk's rows are written
/// and flushed, then their checksums, so a killed run leaves whole checked rows (and at most a
/// partial line that a resume cuts off).
pub struct CasesWriter {
    file: BufWriter<std::fs::File>,
    cases_path: PathBuf,
    sums: BufWriter<std::fs::File>,
    sums_path: PathBuf,
    on_disk: u64,
}

/// Creates `dir/cases.csv` holding only the header line `header` (no link followed).
pub fn write_header(dir: &Path, header: &str) -> Result<(), Error> {
    let path = dir.join(CASES_FILE);
    let mut f = model::output::create_no_follow(&path)?;
    writeln!(f, "{header}").map_err(io(&path))
}

impl CasesWriter {
    /// A fresh folder's files: `cases.csv` with the header line `header` and an empty
    /// `cases.sum`.
    pub fn create(dir: &Path, header: &str) -> Result<(), Error> {
        write_header(dir, header)?;
        model::output::create_no_follow(&dir.join(SUMS_FILE))?;
        Ok(())
    }

    /// Opens the files of `dir` for appending (no link followed); they hold `on_disk` rows.
    pub fn open(dir: &Path, on_disk: u64) -> Result<Self, Error> {
        let open_append = |p: &Path| {
            model::output::open_no_follow(p, std::fs::OpenOptions::new().append(true))
                .map(BufWriter::new)
        };
        let cases_path = dir.join(CASES_FILE);
        let sums_path = dir.join(SUMS_FILE);
        Ok(CasesWriter {
            file: open_append(&cases_path)?,
            sums: open_append(&sums_path)?,
            cases_path,
            sums_path,
            on_disk,
        })
    }

    /// The `cases.csv` written to.
    pub fn path(&self) -> &Path {
        &self.cases_path
    }

    /// `--repair`: rewrites `dir/cases.csv` (header `header`, its first `rows` rows, those of
    /// the cases in `fixed` replaced) and `cases.sum` to match, each atomically; the rows are
    /// cases `first_case..`.
    pub(crate) fn rewrite(
        dir: &Path,
        header: &str,
        first_case: u64,
        rows: u64,
        fixed: &HashMap<u64, String>,
    ) -> Result<(), Error> {
        let cases_path = dir.join(CASES_FILE);
        let mut rd = super::reader::CasesReader::open(&cases_path)?;
        let mut w = model::output::AtomicFile::create(&cases_path)?;
        let mut sums = String::with_capacity(rows as usize * 24);
        writeln!(w.writer(), "{header}").map_err(io(&cases_path))?;
        rd.for_each_line(|r| {
            if r.index >= rows {
                return Ok(());
            }
            let id = first_case + r.index;
            let row = fixed.get(&id).map_or(r.line, |s| s.as_str());
            sums.push_str(&sum_line(id, row));
            writeln!(w.writer(), "{row}").map_err(io(&cases_path))
        })?;
        drop(rd);
        w.commit()?;
        model::output::write_atomic(dir.join(SUMS_FILE), sums.as_bytes())
    }

    /// `merge`: writes `dir/cases.csv` (`header`, then the rows of every folder of `parts` in
    /// order) and `dir/cases.sum` (theirs, joined), synced. `dir` is a fresh folder.
    pub fn concat(dir: &Path, header: &str, parts: &[&Path]) -> Result<(), Error> {
        let cases_path = dir.join(CASES_FILE);
        let sums_path = dir.join(SUMS_FILE);
        let mut w = BufWriter::new(std::fs::File::create(&cases_path).map_err(io(&cases_path))?);
        let mut ws = BufWriter::new(std::fs::File::create(&sums_path).map_err(io(&sums_path))?);
        writeln!(w, "{header}").map_err(io(&cases_path))?;
        for d in parts {
            let p = d.join(CASES_FILE);
            let mut r = std::io::BufReader::new(std::fs::File::open(&p).map_err(io(&p))?);
            let mut line = String::new();
            std::io::BufRead::read_line(&mut r, &mut line).map_err(io(&p))?;
            copy_named(&mut r, &p, &mut w, &cases_path)?;
            let p = d.join(SUMS_FILE);
            let mut r = std::fs::File::open(&p).map_err(io(&p))?;
            copy_named(&mut r, &p, &mut ws, &sums_path)?;
        }
        for (mut f, p) in [(w, &cases_path), (ws, &sums_path)] {
            f.flush().map_err(io(p))?;
            f.get_ref().sync_all().map_err(io(p))?;
        }
        Ok(())
    }
}

/// The row sinks of a run in `dir` that holds `on_disk` rows: today `cases.csv` + `cases.sum`
/// alone. A second format is opened here, beside them (a fan-out sink), and nowhere else: the
/// engine and the refinements append through what this returns.
pub fn open_sinks(dir: &Path, on_disk: u64) -> Result<Box<dyn RowSink>, Error> {
    Ok(Box::new(CasesWriter::open(dir, on_disk)?))
}

impl RowSink for CasesWriter {
    /// Appends `lines` to `cases.csv`, flushes, then their checksums to `cases.sum`.
    fn append(&mut self, ids: &[u64], lines: &[String]) -> Result<(), Error> {
        let mut text = String::with_capacity(lines.len() * 400);
        let mut sum_text = String::with_capacity(lines.len() * 24);
        for (k, l) in lines.iter().enumerate() {
            text.push_str(l);
            text.push('\n');
            sum_text.push_str(&sum_line(ids[k], l));
        }
        let (cases_path, sums_path) = (&self.cases_path, &self.sums_path);
        self.file
            .write_all(text.as_bytes())
            .map_err(io(cases_path))?;
        self.file.flush().map_err(io(cases_path))?;
        self.sums
            .write_all(sum_text.as_bytes())
            .map_err(io(sums_path))?;
        self.sums.flush().map_err(io(sums_path))?;
        self.on_disk += ids.len() as u64;
        Ok(())
    }

    fn rows_on_disk(&self) -> u64 {
        self.on_disk
    }
}

/// Copies `r` (the file `rp`) to the end of `w` (the file `wp`): an error names the file that
/// failed, the input read or the output written (a full disk is the output's).
fn copy_named(
    r: &mut impl std::io::Read,
    rp: &Path,
    w: &mut impl Write,
    wp: &Path,
) -> Result<(), Error> {
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = match r.read(&mut buf) {
            Ok(0) => return Ok(()),
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(Error::io(rp, e)),
        };
        w.write_all(&buf[..n]).map_err(io(wp))?;
    }
}

#[cfg(test)]
mod tests {
    use super::super::rows::check_rows;
    use super::*;

    fn lines(ids: &[u64]) -> Vec<String> {
        ids.iter().map(|i| format!("{i},x{i}")).collect()
    }

    /// Rows appended chunk by chunk pass their checksums; `rewrite` replaces exactly the
    /// rows given (and their checksums), keeping the others as they were.
    #[test]
    fn append_then_rewrite_keep_rows_and_sums_in_step() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        CasesWriter::create(d, "case_id,v").expect("create");
        let mut w = CasesWriter::open(d, 0).expect("open");
        w.append(&[0, 1], &lines(&[0, 1])).expect("append");
        w.append(&[2], &lines(&[2])).expect("append");
        assert_eq!(w.rows_on_disk(), 3);
        drop(w);
        let text = std::fs::read_to_string(d.join(CASES_FILE)).expect("read");
        assert_eq!(text, "case_id,v\n0,x0\n1,x1\n2,x2\n");
        let c = check_rows(d, "case_id,v", 0).expect("check");
        assert_eq!((c.rows, c.damaged.len()), (3, 0));
        let fixed = HashMap::from([(1, "1,y1".to_string())]);
        CasesWriter::rewrite(d, "case_id,v", 0, 3, &fixed).expect("rewrite");
        let text = std::fs::read_to_string(d.join(CASES_FILE)).expect("read");
        assert_eq!(text, "case_id,v\n0,x0\n1,y1\n2,x2\n");
        let c = check_rows(d, "case_id,v", 0).expect("check");
        println!("after rewrite: {c:?}");
        assert_eq!((c.rows, c.damaged.len()), (3, 0));
    }

    /// The sinks a run appends through write `cases.csv` and `cases.sum` as `CasesWriter`
    /// does, counting the rows found at open.
    #[test]
    fn open_sinks_appends_to_cases_csv() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        CasesWriter::create(d, "case_id,v").expect("create");
        let mut s = open_sinks(d, 5).expect("open");
        s.append(&[5], &lines(&[5])).expect("append");
        assert_eq!(s.rows_on_disk(), 6);
        drop(s);
        let text = std::fs::read_to_string(d.join(CASES_FILE)).expect("read");
        assert_eq!(text, "case_id,v\n5,x5\n");
        let sums = std::fs::read_to_string(d.join(SUMS_FILE)).expect("read");
        assert_eq!(sums, sum_line(5, "5,x5"));
    }

    /// `concat` joins the folders' rows and checksums in order under one header.
    #[test]
    fn concat_joins_parts_in_order() {
        let dir = tempfile::tempdir().expect("temp dir");
        let (a, b, m) = (
            dir.path().join("a"),
            dir.path().join("b"),
            dir.path().join("m"),
        );
        for (d, ids) in [(&a, vec![0u64, 1]), (&b, vec![2])] {
            std::fs::create_dir(d).expect("mkdir");
            CasesWriter::create(d, "case_id,v").expect("create");
            let mut w = CasesWriter::open(d, 0).expect("open");
            w.append(&ids, &lines(&ids)).expect("append");
        }
        std::fs::create_dir(&m).expect("mkdir");
        CasesWriter::concat(&m, "case_id,v", &[a.as_path(), b.as_path()]).expect("concat");
        let text = std::fs::read_to_string(m.join(CASES_FILE)).expect("read");
        assert_eq!(text, "case_id,v\n0,x0\n1,x1\n2,x2\n");
        let c = check_rows(&m, "case_id,v", 0).expect("check");
        assert_eq!((c.rows, c.sum_rows, c.damaged.len()), (3, 3, 0));
    }
}

//! Checking `cases.csv` against `cases.sum` ([`check_rows`], read-only), the refusal naming
//! damaged rows ([`damaged_error`]) and cutting both back to their checked rows
//! ([`cut_to_checked`]).

use super::names::{CASES_FILE, SUMS_FILE};
use super::reader::CasesReader;
use super::sums::{Sums, row_sum};
use model::error::Error;
use std::io::Write;
use std::path::Path;

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// What checking `cases.csv` against `cases.sum` found.
#[derive(Debug, Clone, Default)]
pub struct RowCheck {
    /// Rows that count as written: a complete line with its checksum line (all complete lines
    /// when `cases.sum` is missing).
    pub rows: u64,
    /// Complete data lines in `cases.csv`.
    pub csv_rows: u64,
    /// Complete lines in `cases.sum`.
    pub sum_rows: u64,
    /// Bytes of `cases.csv` up to the end of row `rows` (0: no complete header).
    pub csv_len: u64,
    /// Bytes of `cases.sum` up to the end of line `rows`.
    pub sum_len: u64,
    /// Cases among the first `rows` whose row fails its checksum (or has none).
    pub damaged: Vec<u64>,
    /// `cases.sum` does not exist (a folder of an older rotorsweep).
    pub sums_missing: bool,
}

/// Checks every row of `dir/cases.csv` (rows from case `first_case` on) against `cases.sum`;
/// reads only. A header that differs from `header` is an error.
pub fn check_rows(dir: &Path, header: &str, first_case: u64) -> Result<RowCheck, Error> {
    let sums = Sums::read(dir)?;
    let mut rd = CasesReader::open(&dir.join(CASES_FILE))?;
    let mut c = RowCheck {
        sum_rows: sums.len() as u64,
        sums_missing: sums.missing(),
        ..RowCheck::default()
    };
    let Ok(found) = rd.header() else {
        return Ok(c); // no complete header line
    };
    if found.line() != header {
        return Err(Error::Input(format!(
            "{}: its header differs from this sweep's columns (written by another rotorsweep version?); cannot resume",
            rd.path().display()
        )));
    }
    c.csv_len = rd.complete_bytes();
    let cases_path = rd.path().to_path_buf();
    rd.for_each_line(|row| {
        let id = first_case
            .checked_add(row.index)
            .ok_or_else(|| Error::Input(format!("{}: too many rows", cases_path.display())))?;
        c.csv_rows += 1;
        if c.sums_missing {
            c.damaged.push(id);
            c.csv_len = row.end;
            return Ok(());
        }
        let Some(want) = sums.get(row.index) else {
            return Ok(()); // written, but killed before its checksum: recomputed
        };
        if want.entry != Some((id, row_sum(row.line))) {
            c.damaged.push(id);
        }
        c.csv_len = row.end;
        c.sum_len = want.end;
        Ok(())
    })?;
    c.rows = if c.sums_missing {
        c.csv_rows
    } else {
        c.csv_rows.min(c.sum_rows)
    };
    Ok(c)
}

/// The error for damaged rows, naming the first few; nothing has been changed.
pub fn damaged_error(dir: &Path, c: &RowCheck, first_case: u64, how: &str) -> Error {
    let names: Vec<String> = c
        .damaged
        .iter()
        .take(8)
        .map(|id| format!("row {} (case {id})", id - first_case + 1))
        .collect();
    let more = if c.damaged.len() > names.len() {
        format!(" and {} more", c.damaged.len() - names.len())
    } else {
        String::new()
    };
    if c.sums_missing {
        return Error::Input(format!(
            "{}: no {SUMS_FILE} (a folder of an older rotorsweep?): its {} rows cannot be checked; {how}",
            dir.display(),
            c.damaged.len()
        ));
    }
    Error::Input(format!(
        "{}: {} rows fail their checksum in {SUMS_FILE} (edited or damaged): {}{more}; {how}",
        dir.join(CASES_FILE).display(),
        c.damaged.len(),
        names.join(", ")
    ))
}

/// Cuts `cases.csv` and `cases.sum` back to the rows `chk` found whole (a killed run's
/// partial line and rows without their checksum go; a header cut short is written again).
pub fn cut_to_checked(out: &Path, chk: &RowCheck, header: &str) -> Result<(), Error> {
    let cases_path = out.join(CASES_FILE);
    let f = model::output::open_no_follow(&cases_path, std::fs::OpenOptions::new().write(true))?;
    f.set_len(chk.csv_len).map_err(io(&cases_path))?;
    if chk.csv_len == 0 {
        // killed before the header was complete
        let mut f = &f;
        writeln!(f, "{header}").map_err(io(&cases_path))?;
    }
    let sums_path = out.join(SUMS_FILE);
    if chk.sums_missing {
        model::output::create_no_follow(&sums_path)?;
    } else {
        let f = model::output::open_no_follow(&sums_path, std::fs::OpenOptions::new().write(true))?;
        f.set_len(chk.sum_len).map_err(io(&sums_path))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::sums::sum_line;
    use super::*;

    /// An edited row is found as damaged (nothing changed); a partial last line and a row
    /// without its checksum are cut off by `cut_to_checked`.
    #[test]
    fn damaged_rows_are_named_and_tails_cut() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        let rows = ["0,a", "1,b", "2,c"];
        let sums: String = rows[..2]
            .iter()
            .enumerate()
            .map(|(i, r)| sum_line(i as u64, r))
            .collect();
        std::fs::write(d.join(SUMS_FILE), &sums).expect("write");
        std::fs::write(d.join(CASES_FILE), "case_id,v\n0,a\n1,B\n2,c\n3,").expect("write");
        let c = check_rows(d, "case_id,v", 0).expect("check");
        println!("{c:?}");
        assert_eq!((c.rows, c.csv_rows, c.sum_rows), (2, 3, 2));
        assert_eq!(c.damaged, vec![1]);
        let e = damaged_error(d, &c, 0, "nothing was changed");
        assert!(e.to_string().contains("row 2 (case 1)"), "{e}");
        std::fs::write(d.join(CASES_FILE), "case_id,v\n0,a\n1,b\n2,c\n3,").expect("write");
        let c = check_rows(d, "case_id,v", 0).expect("check");
        assert!(c.damaged.is_empty());
        cut_to_checked(d, &c, "case_id,v").expect("cut");
        let text = std::fs::read_to_string(d.join(CASES_FILE)).expect("read");
        assert_eq!(text, "case_id,v\n0,a\n1,b\n");
        assert!(
            check_rows(d, "other", 0).is_err(),
            "another header is refused"
        );
    }
}

//! `cases.sum`: one line `<case_id> <FNV-1a 64 of the row, hex>` per row of `cases.csv`
//! ([`sum_line`]), appended after the row is flushed; [`Sums`] reads it back.

use super::names::SUMS_FILE;
use model::error::Error;
use std::path::Path;

/// FNV-1a 64.
#[derive(Debug, Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    /// Hashes `bytes` in.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// The hash as 16 hex digits.
    pub(crate) fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// FNV-1a 64 of one `cases.csv` row (without its newline).
pub fn row_sum(row: &str) -> u64 {
    let mut h = Fnv::default();
    h.write(row.as_bytes());
    h.0
}

/// The `cases.sum` line of a row.
pub fn sum_line(case_id: u64, row: &str) -> String {
    format!("{case_id} {:016x}\n", row_sum(row))
}

/// The `cases.sum` of a sweep folder: one line `<case_id> <FNV-1a 64 of the row, hex>` per
/// row of `cases.csv` ([`sum_line`]), complete lines only.
#[derive(Debug, Clone, Default)]
pub struct Sums {
    lines: Vec<SumLine>,
    missing: bool,
}

/// One complete line of `cases.sum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SumLine {
    /// `(case_id, checksum)`, or `None` when the line does not read as one.
    pub entry: Option<(u64, u64)>,
    /// Bytes of the file up to the end of this line.
    pub end: u64,
}

impl Sums {
    /// Reads `dir/cases.sum`; a missing file is [`Self::missing`] (a folder of an older
    /// rotorsweep), not an error. A last line without its newline is left out.
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(SUMS_FILE);
        let text = match std::fs::read(&path) {
            Ok(b) => String::from_utf8_lossy(&b).into_owned(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Sums {
                    lines: Vec::new(),
                    missing: true,
                });
            }
            Err(e) => return Err(Error::io(&path, e)),
        };
        let mut lines = Vec::new();
        let mut end = 0u64;
        for l in text.split_inclusive('\n') {
            if !l.ends_with('\n') {
                break;
            }
            end += l.len() as u64;
            let entry = l
                .trim_end()
                .split_once(' ')
                .and_then(|(id, h)| Some((id.parse().ok()?, u64::from_str_radix(h, 16).ok()?)));
            lines.push(SumLine { entry, end });
        }
        Ok(Sums {
            lines,
            missing: false,
        })
    }

    /// Whether the folder has no `cases.sum`.
    pub fn missing(&self) -> bool {
        self.missing
    }

    /// Complete lines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there are no complete lines.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Line `k` (0-based, the checksum of row `k`).
    pub fn get(&self, k: u64) -> Option<SumLine> {
        usize::try_from(k)
            .ok()
            .and_then(|k| self.lines.get(k))
            .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `cases.sum`: complete lines with their byte ends, an unreadable line as `None`, a
    /// partial last line left out, a missing file as `missing`.
    #[test]
    fn sums_read_complete_lines_and_a_missing_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let none = Sums::read(dir.path()).expect("no cases.sum is not an error");
        assert!(none.missing() && none.is_empty());
        let text = "0 00000000000000ff\nnot a sum\n2 0000000000000001";
        std::fs::write(dir.path().join(SUMS_FILE), text).expect("write");
        let s = Sums::read(dir.path()).expect("read");
        let got: Vec<_> = (0..3).map(|k| s.get(k)).collect();
        println!("sums: {got:?}");
        assert!(!s.missing());
        assert_eq!(s.len(), 2);
        assert_eq!(
            got,
            vec![
                Some(SumLine {
                    entry: Some((0, 0xff)),
                    end: 19
                }),
                Some(SumLine {
                    entry: None,
                    end: 29
                }),
                None
            ]
        );
    }
}

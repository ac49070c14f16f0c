//! Which files a run writes beside `cases.csv` (issue 29): `--format` on `sweep` and the sweep
//! file's top-level `format` key. `cases.csv` (with `cases.sum`) is always written: it is the
//! journal that resume, repair and `merge` check; Parquet (`cases.parquet`, and
//! `designs.parquet` with `[uncertain]`) is rebuilt from it when the run completes
//! (`crate::arrow_table::parquet`).

/// The formats of a run's tables.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OutputFormats {
    /// Also write `cases.parquet` (and `designs.parquet`) when the run completes.
    pub parquet: bool,
}

/// The values `--format` and the sweep file's `format` take.
pub const FORMAT_VALUES: [&str; 3] = ["csv", "parquet", "csv,parquet"];

impl OutputFormats {
    /// Reads a `--format` value; the error (without the flag's name) says what is allowed.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "csv" => Ok(OutputFormats { parquet: false }),
            "parquet" | "csv,parquet" => Ok(OutputFormats { parquet: true }),
            _ => Err(format!(
                "{s:?}: allowed are {} (cases.csv is always written: it is the journal of resume and merge)",
                FORMAT_VALUES.join(", ")
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The three values read back as named; anything else is refused naming the value and
    /// the allowed ones.
    #[test]
    fn values_and_refusals() {
        for v in FORMAT_VALUES {
            let f = OutputFormats::parse(v).expect("allowed");
            println!("{v} -> parquet {}", f.parquet);
            assert_eq!(f.parquet, v.contains("parquet"));
        }
        for bad in ["", "Parquet", "json", "csv,json", "parquet,", "csv parquet"] {
            let e = OutputFormats::parse(bad).expect_err("refused");
            println!("{bad:?}: {e}");
            assert!(e.starts_with(&format!("{bad:?}: allowed are csv, parquet, csv,parquet")));
        }
    }
}

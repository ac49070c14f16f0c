//! `rotorsweep export DIR --to parquet`: the Parquet files of an existing finished results
//! folder (issue 29), rebuilt from its `cases.csv` (and `designs.csv`), written atomically.

use model::error::Error;
use std::path::PathBuf;

/// The formats `export --to` writes.
pub const TO_VALUES: [&str; 1] = ["parquet"];

/// Flags of `export`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// A finished results folder (of `sweep` or `merge`).
    pub dir: PathBuf,
    /// The format to write: parquet (cases.parquet, and designs.parquet with [uncertain]).
    #[arg(long, value_name = "FORMAT")]
    pub to: String,
}

/// Runs `export`.
pub fn run(args: &ExportArgs) -> Result<(), Error> {
    if !TO_VALUES.contains(&args.to.as_str()) {
        return Err(Error::Input(format!(
            "--to {:?}: allowed is {} (cases.csv is already there: it is the folder's record)",
            args.to,
            TO_VALUES.join(", ")
        )));
    }
    for p in sweep::arrow_table::parquet::export(&args.dir)? {
        eprintln!("{}", p.display());
    }
    Ok(())
}

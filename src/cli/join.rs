//! `rotorsweep join`: the designs of finished sweeps of different scenarios joined on their
//! design columns (`sweep::joint`): `joint.csv`, and the feasible counts per group.

use clap::Args;
use model::error::Error;
use std::path::PathBuf;

/// Flags of `join`.
#[derive(Debug, Args)]
pub struct JoinArgs {
    /// Finished sweep folders with [[constraint]] tables, over the same designs.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// The design columns, comma-separated (e.g. p_a_per_m,d_as_per_m,i_gain_a_per_m_s).
    #[arg(long, value_name = "COLUMNS", value_delimiter = ',', required = true)]
    pub on: Vec<String>,
    /// The joined table (one row per design), written whole or not at all.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Count feasible designs per value of the design columns from this one on (0-based; 2:
    /// after the two gains of a map).
    #[arg(long, value_name = "K", default_value_t = 2)]
    pub group_from: usize,
}

/// Runs `join` and prints the counts.
pub fn run(args: &JoinArgs) -> Result<(), Error> {
    if args.group_from >= args.on.len() {
        return Err(Error::Input(format!(
            "--group-from {}: must be below the number of --on columns ({})",
            args.group_from,
            args.on.len()
        )));
    }
    let j = sweep::joint::join(&args.dirs, &args.on)?;
    j.write(&args.out)?;
    for (k, d) in args.dirs.iter().enumerate() {
        println!("folder {}: {}", k + 1, d.display());
    }
    for g in j.counts(args.group_from) {
        let key = args.on[args.group_from..]
            .iter()
            .zip(&g.key)
            .map(|(c, v)| format!("{c}={}", model::util::sig_text(v)))
            .collect::<Vec<_>>()
            .join(" ");
        let per = g
            .feasible_in
            .iter()
            .enumerate()
            .map(|(k, n)| format!("folder {} {n}", k + 1))
            .collect::<Vec<_>>()
            .join(", ");
        println!(
            "{key}: {} of {} designs feasible ({per})",
            g.feasible, g.designs
        );
    }
    let n = j.designs.iter().filter(|d| d.feasible()).count();
    println!(
        "{}: {n} of {} designs feasible in every folder",
        args.out.display(),
        j.designs.len()
    );
    Ok(())
}

//! The command line: raw flags (clap) per command, each validated into a plan by its module.

pub mod backend_args;
pub mod bench;
pub mod boundary;
pub mod campbell;
pub mod case_args;
pub mod design;
pub mod export;
pub mod join;
pub mod linear;
pub mod loop_cmd;
pub mod paper;
pub mod plot;
pub mod simulate;
pub mod status;
pub mod submit;
pub mod sweep;

use clap::{Parser, Subcommand};

/// rotorsweep: design-space sweeps of a magnetically levitated FeCrCo 48/5 flywheel.
#[derive(Debug, Parser)]
#[command(version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)]
pub enum Command {
    /// Flywheel sizing (paper Sec. 3.1): mass, inertias, speeds, energy for one beta or a range.
    Design(design::DesignArgs),
    /// The Jiles-Atherton major loop of FeCrCo 48/5 (paper Fig. 9).
    Loop(loop_cmd::LoopArgs),
    /// Simulate one case (step or unbalance) and print its outcome and metrics.
    Simulate(simulate::SimulateArgs),
    /// Linearised closed loop of one case: stability, damping, ISO 14839-3 sensitivity.
    Linear(linear::LinearArgs),
    /// Campbell diagram of one case: whirl frequencies and damping of all modes against speed.
    Campbell(campbell::CampbellArgs),
    /// Reproduce the seed paper: built-in sweeps, pictures and REPORT.md with a verdict table.
    Paper(paper::PaperArgs),
    /// Run a sweep file's cases: cases.csv, summary.json and stability maps.
    Sweep(sweep::SweepArgs),
    /// Bisect the boundary of one case parameter between two values: the brackets per criterion.
    Boundary(boundary::BoundaryArgs),
    /// Join the output folders of a sharded sweep into one.
    Merge(sweep::MergeArgs),
    /// Convert a finished results folder's tables: cases.parquet (and designs.parquet) from its CSV.
    Export(export::ExportArgs),
    /// Join finished sweeps of different scenarios on their design columns: feasible per design.
    Join(join::JoinArgs),
    /// Submit a sweep to Slurm: one array task per shard, then a merge job.
    Submit(submit::SubmitArgs),
    /// Progress of a submitted sweep, read from its job folder: shards finished, running, missing.
    Status(status::StatusArgs),
    /// Render the pictures of a finished sweep folder: a stability map per map pair (PNG, SVG).
    Plot(plot::PlotArgs),
    /// Case-steps per second of the GPU and CPU paths on sweeps/bench.toml's grid.
    Bench(bench::BenchArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    let r = match cli.command {
        Command::Design(a) => design::run(&a),
        Command::Loop(a) => loop_cmd::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Linear(a) => linear::run(&a),
        Command::Campbell(a) => campbell::run(&a),
        Command::Paper(a) => paper::run(&a),
        Command::Sweep(a) => sweep::run(&a),
        Command::Boundary(a) => boundary::run(&a),
        Command::Merge(a) => sweep::run_merge(&a),
        Command::Export(a) => export::run(&a),
        Command::Join(a) => join::run(&a),
        Command::Submit(a) => submit::run(&a),
        Command::Status(a) => status::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Bench(a) => bench::run(&a),
    };
    r.map_err(case_args::name_flags)?;
    Ok(())
}

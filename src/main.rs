//! The `rotorsweep` command: parse, run, print the error chain, exit.

use clap::Parser;

fn main() {
    let cli = rotorsweep::cli::Cli::parse();
    if let Err(e) = rotorsweep::cli::run(cli) {
        eprintln!("error: {e:#}");
        let code = e
            .downcast_ref::<rotorsweep::Error>()
            .map(|e| e.exit_code())
            .unwrap_or(1);
        std::process::exit(code);
    }
}

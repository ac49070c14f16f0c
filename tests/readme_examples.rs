//! Every example command of README.md, as written, runs and exits 0: each ```sh block in a
//! fresh folder holding a copy of `sweeps/` and `results/` (as a clone has them), its lines in order through
//! `bash` with `cargo run --release --` standing for the built binary. A flag that a later
//! change refuses, or a renamed file, breaks the README's own examples, and this test names
//! the line. Not run here, and why: `paper` (tests/paper_default.rs runs it as written),
//! `submit` and `status` (they need a Slurm cluster: tests/slurm.rs runs them on one). A line
//! with `--backend gpu` needs an adapter: under `CI` a missing one fails (tests/common).

mod common;

use std::path::Path;
use std::process::Command;

/// The ```sh blocks of `text`, each a list of its command lines (comments and blank lines out).
fn sh_blocks(text: &str) -> Vec<Vec<String>> {
    let mut blocks = Vec::new();
    let mut current: Option<Vec<String>> = None;
    for line in text.lines() {
        let t = line.trim();
        match (&mut current, t) {
            (None, "```sh") => current = Some(Vec::new()),
            (Some(_), "```") => blocks.extend(current.take()),
            (Some(b), t) if !t.is_empty() && !t.starts_with('#') => b.push(t.to_string()),
            _ => {}
        }
    }
    blocks
}

/// Why a README line is not run here, if it is not.
fn skipped(line: &str) -> Option<&'static str> {
    let cmd = line.strip_prefix("cargo run --release -- ")?;
    match cmd.split(' ').next() {
        Some("paper") => Some("tests/paper_default.rs runs it as written"),
        Some("submit" | "status") => Some("needs a Slurm cluster: tests/slurm.rs"),
        _ => None,
    }
}

#[test]
fn readme_examples_run_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = common::read(root.join("README.md"));
    let bin = env!("CARGO_BIN_EXE_rotorsweep");
    let blocks = sh_blocks(&readme);
    let lines: usize = blocks.iter().map(Vec::len).sum();
    assert!(
        blocks.len() >= 5 && lines >= 30,
        "README.md: {} sh blocks, {lines} lines",
        blocks.len()
    );
    if readme.contains("--backend gpu") {
        // the GPU lines need an adapter: fails under CI without one, else skips the test
        let Some(ctx) = common::gpu_context(false) else {
            return;
        };
        drop(ctx);
    }
    let (mut ran, mut skips) = (0, Vec::new());
    for (b, block) in blocks.iter().enumerate() {
        let dir = tempfile::tempdir().unwrap();
        common::copy_dir(&root.join("sweeps"), &dir.path().join("sweeps"), &[]);
        // a clone has results/ (its README.md), where the examples write
        common::copy_dir(&root.join("results"), &dir.path().join("results"), &[]);
        for line in block {
            if let Some(why) = skipped(line) {
                skips.push(format!("{line} ({why})"));
                continue;
            }
            assert!(
                line.starts_with("cargo run --release -- ")
                    || line.starts_with("for ")
                    || line.starts_with("S=")
                    || line.starts_with("cargo test"),
                "README block {b}: a line that is not a rotorsweep command: {line}"
            );
            if line.starts_with("S=") || line.starts_with("cargo test") {
                skips.push(format!(
                    "{line} (the set-up's install line, or this test command)"
                ));
                continue;
            }
            let script = line.replace("cargo run --release --", bin);
            let t = std::time::Instant::now();
            let o = Command::new("bash")
                .args(["-c", &script])
                .current_dir(dir.path())
                .output()
                .unwrap();
            println!(
                "block {b}: {line}: exit {:?} in {:.1} s",
                o.status.code(),
                t.elapsed().as_secs_f64()
            );
            assert!(
                o.status.success(),
                "README block {b}: `{line}` failed: exit {:?}\nstderr: {}",
                o.status.code(),
                String::from_utf8_lossy(&o.stderr)
            );
            ran += 1;
        }
    }
    println!("ran {ran} README lines; not run here: {skips:#?}");
    assert!(ran >= 25, "only {ran} README lines ran");
}

//! Helpers shared by the integration tests (each test file that needs them says `mod common;`).
//! Every test file compiles this module whole and uses only some of it.
#![allow(dead_code)]

use rotorsweep::gpu::GpuContext;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The GPU adapter for a test (lavapipe in CI, or a real GPU). With `CI` set a missing adapter
/// fails the test; without it the test says so and skips (`None`).
pub fn gpu_context(need_f64: bool) -> Option<GpuContext> {
    match GpuContext::new(None, need_f64) {
        Ok(c) => {
            println!(
                "adapter: {} ({}, {}), f64 {}",
                c.summary.name, c.summary.backend, c.summary.device_type, c.summary.f64
            );
            Some(c)
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI is set and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("SKIPPED (no GPU adapter, CI unset): {e}");
            None
        }
    }
}

/// The `rotorsweep` binary run in `dir`; a `sweep` without `--backend` runs on the CPU
/// reference (these tests check the engine, not the GPU; `sweep`'s own default is auto).
pub fn rotorsweep_in(args: &[&str], dir: &Path) -> Output {
    let mut args: Vec<&str> = args.to_vec();
    if args.first() == Some(&"sweep") && !args.contains(&"--backend") {
        args.extend(["--backend", "cpu"]);
    }
    Command::new(env!("CARGO_BIN_EXE_rotorsweep"))
        .args(&args)
        .current_dir(dir)
        .output()
        .expect("run rotorsweep")
}

/// Asserts that `o` succeeded, showing its output when not.
pub fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A file's text (panics naming the file).
pub fn read(p: impl AsRef<Path>) -> String {
    let p = p.as_ref();
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Where sample pictures go: `ROTORSWEEP_KEEP_PLOTS` or a temporary folder.
pub fn out_dir() -> (PathBuf, Option<tempfile::TempDir>) {
    match std::env::var_os("ROTORSWEEP_KEEP_PLOTS") {
        Some(d) => {
            let d = PathBuf::from(d);
            std::fs::create_dir_all(&d).unwrap();
            (d, None)
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            (t.path().to_path_buf(), Some(t))
        }
    }
}

/// Decodes the PNG `path`; returns (width, height, distinct RGB colours).
pub fn png_info(path: &Path) -> (u32, u32, usize) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: PNG signature",
        path.display()
    );
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let colours: HashSet<[u8; 3]> = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, colours.len())
}

/// Writes `text` as `xc.toml` in `dir`, runs it with `sweep --backend cpu` into `dir/out`
/// (must succeed) and opens its `cases.csv`: the cross-check tests' one CPU sweep.
pub fn cpu_sweep_cases(dir: &Path, text: &str) -> csv::Reader<std::fs::File> {
    std::fs::write(dir.join("xc.toml"), text).unwrap();
    let o = rotorsweep_in(
        &[
            "sweep",
            "xc.toml",
            "--backend",
            "cpu",
            "--out",
            "out",
            "--quiet",
        ],
        dir,
    );
    ok(&o, "sweep xc.toml");
    csv::Reader::from_path(dir.join("out/cases.csv")).unwrap()
}

/// The names in `dir`, sorted (to show what a run left, or that it wrote nothing).
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

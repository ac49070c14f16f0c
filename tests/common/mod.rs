//! Helpers shared by the integration tests (each test file that needs them says `mod common;`).
//! Every test file compiles this module whole and uses only some of it.
#![allow(dead_code)]

pub mod svg;

use rotorsweep::gpu::GpuContext;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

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

/// The `rotorsweep` binary as a [`Command`] with nothing set yet: every test that runs the
/// binary starts here (for its own environment, limits or pipes).
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotorsweep"))
}

/// `args` with `--backend cpu` added to a `sweep` that names no backend (the engine tests run
/// on the CPU reference; `sweep`'s own default is auto); other commands as given.
pub fn cpu_args<'a>(args: &[&'a str]) -> Vec<&'a str> {
    let mut args: Vec<&str> = args.to_vec();
    if args.first() == Some(&"sweep") && !args.contains(&"--backend") {
        args.extend(["--backend", "cpu"]);
    }
    args
}

/// The `rotorsweep` binary run in `dir` with `args` exactly as given.
pub fn run_in(args: &[&str], dir: &Path) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rotorsweep")
}

/// The `rotorsweep` binary run in `dir`; a `sweep` without `--backend` runs on the CPU
/// reference ([`cpu_args`]).
pub fn rotorsweep_in(args: &[&str], dir: &Path) -> Output {
    run_in(&cpu_args(args), dir)
}

/// The `rotorsweep` binary run in `dir` with `args` and then `--backend cpu --quiet` (for a
/// command that takes both flags).
pub fn run_cpu_quiet(args: &[&str], dir: &Path) -> Output {
    let mut args: Vec<&str> = args.to_vec();
    args.extend(["--backend", "cpu", "--quiet"]);
    run_in(&args, dir)
}

/// The `rotorsweep` binary run in the repository root (where `sweeps/` and `examples/` are),
/// `args` as given.
pub fn run_at_root(args: &[&str]) -> Output {
    run_in(args, Path::new(env!("CARGO_MANIFEST_DIR")))
}

/// Runs the sweep file `toml` (written to `dir/<name>.toml`) on the CPU into `dir/<name>`
/// (removed first); returns the folder. A failed run fails the test with its stderr.
pub fn run_sweep(dir: &Path, name: &str, toml: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, toml).unwrap();
    let out = dir.join(name);
    let _ = std::fs::remove_dir_all(&out);
    let o = run_at_root(&[
        "sweep",
        file.to_str().unwrap(),
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "sweep failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// The `rotorsweep` binary started in `dir` with `args` as given, stdout to `stdout`, stderr
/// piped (to read the message after a signal).
pub fn spawn_in(args: &[&str], dir: &Path, stdout: Stdio) -> Child {
    bin()
        .args(args)
        .current_dir(dir)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn rotorsweep")
}

/// Limits every file that `cmd`'s process writes to `limit` bytes (RLIMIT_FSIZE, as a full
/// disk): a write past it fails with EFBIG instead of killing the process.
pub fn limit_file_size(cmd: &mut Command, limit: u64) {
    use std::os::unix::process::CommandExt;
    // SAFETY: only async-signal-safe calls (signal, setrlimit) between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

/// [`run_in`] with every file the run writes limited to `limit` bytes ([`limit_file_size`]).
pub fn run_limited(args: &[&str], dir: &Path, limit: u64) -> Output {
    let mut c = bin();
    c.args(args).current_dir(dir);
    limit_file_size(&mut c, limit);
    c.output().expect("run rotorsweep")
}

/// A run's stderr as text.
pub fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A run's stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A run's exit code, stdout and stderr, for an assertion's message.
pub fn show(o: &Output) -> String {
    format!(
        "exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        stdout(o),
        err(o)
    )
}

/// Asserts that `o` ended with exit `code` and a message (stderr) holding every one of
/// `needles` and none of `not`; prints and returns the message.
pub fn exits(o: &Output, code: i32, what: &str, needles: &[&str], not: &[&str]) -> String {
    let e = err(o);
    println!("{what}: exit {:?}: {}", o.status.code(), e.trim());
    assert_eq!(
        o.status.code(),
        Some(code),
        "{what}: expected exit {code}: {e}"
    );
    for n in needles {
        assert!(e.contains(n), "{what}: message lacks {n:?}: {e}");
    }
    for n in not {
        assert!(!e.contains(n), "{what}: message has {n:?}: {e}");
    }
    e
}

/// Asserts a refusal: exit 2 and a message holding every one of `needles`; returns it.
pub fn refused(o: &Output, what: &str, needles: &[&str]) -> String {
    exits(o, 2, what, needles, &[])
}

/// [`exits`] with 2, and no runaway number in the message (ten zeros in a row: a value
/// printed in full instead of as the user gave it).
pub fn refused_terse(o: &Output, what: &str, needles: &[&str], not: &[&str]) -> String {
    let e = exits(o, 2, what, needles, not);
    assert!(!e.contains("0000000000"), "{what}: a long number: {e}");
    e
}

/// [`refused_terse`], and the message is at most 400 characters.
pub fn refused_one_line(o: &Output, what: &str, needles: &[&str], not: &[&str]) -> String {
    let e = exits(o, 2, what, needles, not);
    assert!(e.trim().len() <= 400 && !e.contains("0000000000"), "{e}");
    e
}

/// [`refused`], and nothing was written at `never`.
pub fn refused_writing_nothing(o: &Output, what: &str, needles: &[&str], never: &Path) {
    refused(o, what, needles);
    assert!(!never.exists(), "{} was written", never.display());
}

/// Asserts that `o` succeeded, showing its output when not; returns its stdout.
pub fn ok(o: &Output, what: &str) -> String {
    assert!(o.status.success(), "{what}: {}", show(o));
    stdout(o)
}

/// A file's text (panics naming the file).
pub fn read(p: impl AsRef<Path>) -> String {
    let p = p.as_ref();
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A file's bytes (panics naming the file).
pub fn read_bytes(p: impl AsRef<Path>) -> Vec<u8> {
    let p = p.as_ref();
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Writes `text` as `name` in `dir`.
pub fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// The data rows of the CSV file `p` (its lines less the header; 0 where it is missing).
pub fn data_rows(p: &Path) -> usize {
    std::fs::read_to_string(p)
        .map(|t| t.matches('\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// A results folder's `summary.json` without its `timing` (what two equal runs share).
pub fn summary_sans_timing(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(&read(dir.join("summary.json"))).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

/// Rows of a CSV text as maps column -> value.
pub fn rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            head.iter()
                .map(|h| h.to_string())
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// Copies the files of folder `from` into a new folder `to` (one level), all but those named
/// in `skip`.
pub fn copy_dir(from: &Path, to: &Path, skip: &[&str]) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if !skip.iter().any(|s| e.file_name() == *s) {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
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

/// A random test's seed: `RELIABILITY_SEED` where set (to repeat a run), else the clock's
/// nanoseconds, made odd with `odd` (a xorshift state must not be 0).
pub fn seed(odd: bool) -> u64 {
    std::env::var("RELIABILITY_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64;
            if odd { t | 1 } else { t }
        })
}

/// A picture's two files `stem.png` and `stem.svg`: the PNG's (width, height, distinct
/// colours), printed, the SVG's path and its text.
pub fn picture(stem: &Path) -> ((u32, u32, usize), PathBuf, String) {
    let png = PathBuf::from(format!("{}.png", stem.display()));
    let svg = PathBuf::from(format!("{}.svg", stem.display()));
    let (w, h, n) = png_info(&png);
    println!("{}: {w} x {h} px, {n} distinct colours", png.display());
    let text = std::fs::read_to_string(&svg).unwrap();
    ((w, h, n), svg, text)
}

/// Asserts that `text`, the SVG file `svg`, holds every one of `texts` (XML-escaped).
pub fn svg_has(svg: &Path, text: &str, texts: &[&str]) {
    for t in texts {
        let esc = t
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        assert!(
            text.contains(&esc),
            "{} lacks the text {t:?}",
            svg.display()
        );
        println!("  svg has {t:?}");
    }
}

/// Four step cases: stable, unsettled, touchdown, diverged (tests/sweep_engine.rs's batch),
/// with the linear analysis (ISO zones, `linearised_at`).
pub const MIXED: &str = r#"
name = "mixed"
scenario = "step"
combine = "zip"
[[axis]]
param = "p_a_per_m"
values = [24000.0, 24000.0, 100.0, 12039.0]
[[axis]]
param = "d_as_per_m"
values = [200.0, 20.0, 111.0, 111.0]
[[axis]]
param = "ja_a_a_per_m"
values = [9.94e4, 9.94e4, 9.94e4, 100.0]
[[axis]]
param = "ja_k_a_per_m"
values = [5.16e4, 5.16e4, 5.16e4, 100.0]
[[axis]]
param = "ja_ms_a_per_m"
values = [2.02e6, 2.02e6, 2.02e6, 1e7]
[[axis]]
param = "t_end_s"
values = [0.1, 0.1, 0.1, 1e-3]
[[axis]]
param = "t_step_s"
values = [0.01, 0.01, 0.01, 5e-4]
"#;

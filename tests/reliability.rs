//! Reliability of the output folders (issue 16, docs/RELIABILITY.md): the real binary in a
//! temporary folder, one test per guarantee. Each reproduces a failure found on the old main
//! (concurrent writers, overwritten files, mixed backends, extreme flags, half-written merges,
//! damaged rows) and checks the fix: a refusal with exit 2 that names the cause and leaves the
//! folder as it was, or a result byte-identical to one uninterrupted single run.

mod common;
use common::{
    copy_dir, cpu_args, data_rows, err, ok, read, read_bytes, refused, rotorsweep_in as run,
    spawn_in, summary_sans_timing,
};

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// Every file of `a` (but the lock) equals `b`'s, byte for byte; summary.json less timing.
fn same_folder(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != ".rotorsweep.lock" && n != "summary.json")
        .collect();
    names.sort();
    for n in &names {
        assert!(
            read_bytes(a.join(n)) == read_bytes(b.join(n)),
            "{n} of {} and {} differ",
            a.display(),
            b.display()
        );
    }
    assert_eq!(summary_sans_timing(a), summary_sans_timing(b));
    println!(
        "{} equals {} ({} files byte for byte, summary.json less timing)",
        a.display(),
        b.display(),
        names.len()
    );
}

/// Runs `small.toml` as its two shards into `d/s0` and `d/s1`.
fn two_shards(d: &Path) {
    for k in 0..2 {
        let a = [
            "sweep",
            "small.toml",
            "--shard",
            &format!("{k}/2"),
            "--out",
            &format!("s{k}"),
            "--quiet",
        ];
        ok(&run(&a, d), "shard");
    }
}

/// 24 short cases with a map: under a second.
const SMALL: &str = r#"
name = "small"
scenario = "step"
combine = "grid"
maps = [["p_a_per_m", "d_as_per_m"]]
[base]
t_end_s = 0.02
[[axis]]
param = "p_a_per_m"
values = [3000.0, 8000.0, 12039.0, 24000.0]
[[axis]]
param = "material"
values = ["ja", "linear"]
[[axis]]
param = "d_as_per_m"
values = [60.0, 111.0, 150.0]
"#;

/// 96 cases of 5000 steps: a few seconds on one thread, long enough to interrupt.
const LONG: &str = r#"
name = "long"
scenario = "step"
[base]
t_end_s = 0.05
[[axis]]
param = "p_a_per_m"
range = { start = 8000.0, stop = 24000.0, steps = 12 }
[[axis]]
param = "d_as_per_m"
range = { start = 40.0, stop = 200.0, steps = 8 }
"#;

fn setup(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (n, t) in files {
        std::fs::write(dir.path().join(n), t).unwrap();
    }
    dir
}

/// Waits until `csv` has at least `n` rows while `child` runs.
fn wait_rows(child: &mut Child, csv: &Path, n: usize) {
    let t0 = Instant::now();
    while data_rows(csv) < n {
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the sweep ended ({st}) before {n} rows");
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no rows after 60 s");
        std::thread::sleep(Duration::from_millis(5));
    }
}

const LONG_RUN: [&str; 9] = [
    "sweep",
    "long.toml",
    "--out",
    "k",
    "--threads",
    "1",
    "--chunk",
    "2",
    "--quiet",
];

/// Item 1: a second writer on a folder in use (here a `--resume`, as a Slurm requeue starts
/// one) exits 2 naming the holder's pid and host; `merge` refuses a folder being written; once
/// the holder is SIGKILLed, its lock file is left behind but never blocks: `--resume` finishes
/// byte-identically to an uninterrupted run.
#[test]
fn a_second_writer_is_refused_and_a_dead_holder_never_blocks() {
    let dir = setup(&[("long.toml", LONG)]);
    let d = dir.path();
    let mut child = spawn_in(&cpu_args(&LONG_RUN), d, Stdio::null());
    wait_rows(&mut child, &d.join("k/cases.csv"), 2);
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    let holder = format!("pid {} on host {host}", child.id());
    let mut second = LONG_RUN.to_vec();
    second.push("--resume");
    let o = run(&second, d);
    refused(
        &o,
        "second writer",
        &["in use by another rotorsweep", &holder],
    );
    let o = run(&["merge", "k", "--out", "m"], d);
    refused(
        &o,
        "merge of a folder being written",
        &["still being written"],
    );
    assert!(!d.join("m").exists());
    child.kill().unwrap();
    child.wait().unwrap();
    let lock = read(d.join("k/.rotorsweep.lock"));
    println!(
        "killed at {} rows; lock file left: {}",
        data_rows(&d.join("k/cases.csv")),
        lock.trim()
    );
    assert!(lock.contains(&holder), "lock file records {lock:?}");
    ok(&run(&second, d), "resume after the holder died");
    let mut full = LONG_RUN.to_vec();
    full[3] = "full";
    ok(&run(&full, d), "uninterrupted");
    same_folder(&d.join("k"), &d.join("full"));
}

/// Item 1 / 9: two identical writers started together (no --resume, then both with
/// --resume, three trials each): never two writers at once; a loser exits 2 ("in use" or
/// "not empty"); the folder is byte-identical to a single run. The old main interleaved rows
/// in 2 of 6 such trials.
#[test]
fn two_writers_started_together_one_is_refused_result_identical() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    let base = [
        "sweep",
        "small.toml",
        "--threads",
        "1",
        "--chunk",
        "1",
        "--quiet",
    ];
    let mut single = base.to_vec();
    single.extend(["--out", "single"]);
    ok(&run(&single, d), "single run");
    let mut locked_out = 0;
    for trial in 0..6 {
        let resume = trial >= 3;
        let out = format!("race{trial}");
        let mut a = base.to_vec();
        a.extend(["--out", &out]);
        if resume {
            a.push("--resume");
        }
        let (c1, c2) = (
            spawn_in(&cpu_args(&a), d, Stdio::null()),
            spawn_in(&cpu_args(&a), d, Stdio::null()),
        );
        let (o1, o2) = (
            c1.wait_with_output().unwrap(),
            c2.wait_with_output().unwrap(),
        );
        let mut codes = [o1.status.code(), o2.status.code()];
        codes.sort();
        let msgs = format!("{}{}", err(&o1), err(&o2));
        println!(
            "trial {trial} (resume {resume}): exits {codes:?}: {}",
            msgs.trim()
        );
        if resume {
            // the second may start after the first ended: it then finds a finished run
            assert!(codes.contains(&Some(0)), "{codes:?}");
            assert!(codes.iter().all(|c| *c == Some(0) || *c == Some(2)));
        } else {
            assert_eq!(codes, [Some(0), Some(2)], "{msgs}");
            assert!(
                msgs.contains("in use") || msgs.contains("not empty"),
                "{msgs}"
            );
        }
        if msgs.contains("in use by another rotorsweep (pid") {
            locked_out += 1;
        }
        same_folder(&d.join(&out), &d.join("single"));
    }
    println!("{locked_out} of 6 trials refused by the lock itself (the rest: folder not empty)");
}

/// A xorshift64 generator: the kill moments of [`randomized_kills_then_resume`].
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// Item 9: several SIGKILLs at random moments (seed printed; RELIABILITY_SEED=N repeats a
/// run), each followed by `--resume`, end byte-identical to an uninterrupted run, whatever
/// moment each kill hit (mid-row, between rows and checksums, before the header).
#[test]
fn randomized_kills_then_resume_are_byte_identical() {
    let seed = common::seed(true);
    println!("seed {seed} (RELIABILITY_SEED={seed} repeats it)");
    let mut rng = Rng(seed);
    let dir = setup(&[("long.toml", LONG)]);
    let d = dir.path();
    let mut resume = LONG_RUN.to_vec();
    resume.push("--resume");
    let csv = d.join("k/cases.csv");
    for kill in 0..5 {
        let mut child = spawn_in(&cpu_args(&resume), d, Stdio::null());
        let wait = Duration::from_millis(rng.next() % 700);
        std::thread::sleep(wait);
        let ended = child.try_wait().unwrap().is_some();
        child.kill().unwrap();
        child.wait().unwrap();
        println!(
            "kill {kill} after {} ms: {} rows on disk{}",
            wait.as_millis(),
            data_rows(&csv),
            if ended { " (it had finished)" } else { "" }
        );
    }
    ok(&run(&resume, d), "final resume");
    let mut full = LONG_RUN.to_vec();
    full[3] = "full";
    ok(&run(&full, d), "uninterrupted");
    assert_eq!(data_rows(&csv), 96);
    same_folder(&d.join("k"), &d.join("full"));
}

/// Item 2: `simulate --out` and `loop --out` refuse an existing file (exit 2, file intact)
/// unless --overwrite, and never write into a sweep folder (not even with --overwrite); `plot`
/// refuses to replace its pictures without --overwrite. The old main overwrote a finished
/// sweep's cases.csv with a trace.
#[test]
fn single_file_writers_never_replace_files_or_write_into_sweep_folders() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    ok(
        &run(&["sweep", "small.toml", "--out", "s", "--quiet"], d),
        "sweep",
    );
    let before = read_bytes(d.join("s/cases.csv"));
    let sim = [
        "simulate",
        "--t-end",
        "0.02",
        "--material",
        "linear",
        "--out",
    ];
    for target in ["s/cases.csv", "s/trace.csv"] {
        for extra in [None, Some("--overwrite")] {
            let mut a = sim.to_vec();
            a.push(target);
            a.extend(extra);
            refused(
                &run(&a, d),
                &format!("simulate {target} {extra:?}"),
                &["sweep output folder"],
            );
        }
    }
    assert!(
        read_bytes(d.join("s/cases.csv")) == before,
        "cases.csv changed"
    );
    assert!(!d.join("s/trace.csv").exists());
    std::fs::write(d.join("mine.csv"), "precious\n").unwrap();
    let mut a = sim.to_vec();
    a.push("mine.csv");
    refused(
        &run(&a, d),
        "simulate over a file",
        &["mine.csv", "--overwrite"],
    );
    assert_eq!(read(d.join("mine.csv")), "precious\n");
    a.push("--overwrite");
    ok(&run(&a, d), "simulate --overwrite");
    assert!(read(d.join("mine.csv")).starts_with("t_s,"));
    let o = run(&["loop", "--out", "mine.csv"], d);
    refused(&o, "loop over a file", &["mine.csv", "--overwrite"]);
    ok(
        &run(&["loop", "--out", "mine.csv", "--overwrite"], d),
        "loop --overwrite",
    );
    refused(
        &run(&["loop", "--out", "s/loop.csv"], d),
        "loop into a sweep folder",
        &["sweep output folder"],
    );
    ok(&run(&["plot", "s"], d), "plot");
    refused(
        &run(&["plot", "s"], d),
        "plot again",
        &["--overwrite", "map_p_a_per_m__d_as_per_m.png"],
    );
    ok(&run(&["plot", "s", "--overwrite"], d), "plot --overwrite");
    let o = run(&["merge", "s", "--out", "s"], d);
    refused(&o, "merge onto a shard", &["not empty"]);
}

/// A finished CPU run of SMALL in `d/name`, cut back to its first `keep` rows as a kill
/// leaves it (rows and checksums whole, no summary).
fn partial(d: &Path, name: &str, keep: usize) {
    ok(
        &run(&["sweep", "small.toml", "--out", name, "--quiet"], d),
        "sweep",
    );
    let dir = d.join(name);
    for f in ["cases.csv", "cases.sum"] {
        let t = read(dir.join(f));
        let skip = usize::from(f == "cases.csv");
        let kept: String = t.split_inclusive('\n').take(keep + skip).collect();
        std::fs::write(dir.join(f), kept).unwrap();
    }
    std::fs::remove_file(dir.join("summary.json")).unwrap();
}

/// Rewrites the path that `state.json` of `dir` records, as another backend would have.
fn fake_gpu_path(dir: &Path) {
    let p = dir.join("state.json");
    let mut v: serde_json::Value = serde_json::from_str(&read(&p)).unwrap();
    let path = &mut v["paths"][0];
    path["backend"] = "gpu".into();
    path["precision"] = "f32".into();
    path["device_type"] = "DiscreteGpu".into();
    path["adapter"] = "Some GPU".into();
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// Item 3: rows written on one path (backend, precision, adapter kind) are never silently
/// continued or merged with another: `--resume` and `merge` exit 2 and change nothing;
/// `--allow-mixed` accepts it and summary.json `mixed` records which path ran which rows.
/// (The other path is written into state.json here, so this runs without a GPU; the next test
/// does it with a real one.)
#[test]
fn resume_and_merge_refuse_another_path_unless_allow_mixed() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    ok(
        &run(&["sweep", "small.toml", "--out", "ref", "--quiet"], d),
        "ref",
    );
    partial(d, "p", 10);
    fake_gpu_path(&d.join("p"));
    let before = read_bytes(d.join("p/cases.csv"));
    let o = run(
        &["sweep", "small.toml", "--out", "p", "--resume", "--quiet"],
        d,
    );
    refused(
        &o,
        "resume on another path",
        &[
            "gpu f32 (DiscreteGpu: Some GPU)",
            "cpu f64 (host)",
            "mix paths",
            "--allow-mixed",
        ],
    );
    assert!(
        read_bytes(d.join("p/cases.csv")) == before,
        "a refused resume changed cases.csv"
    );
    let a = [
        "sweep",
        "small.toml",
        "--out",
        "p",
        "--resume",
        "--allow-mixed",
        "--quiet",
    ];
    ok(&run(&a, d), "resume --allow-mixed");
    let s: serde_json::Value = serde_json::from_str(&read(d.join("p/summary.json"))).unwrap();
    let m = &s["mixed"];
    println!("summary.json mixed: {m}");
    assert_eq!(m[0]["first_case"], 0);
    assert_eq!(m[0]["end_case"], 10);
    assert_eq!(m[0]["backend"], "gpu");
    assert_eq!(m[1]["first_case"], 10);
    assert_eq!(m[1]["end_case"], 24);
    assert_eq!(m[1]["precision"], "f64");
    assert!(summary_sans_timing(&d.join("ref")).get("mixed").is_none());

    two_shards(d);
    fake_gpu_path(&d.join("s1"));
    let o = run(&["merge", "s0", "s1", "--out", "m"], d);
    refused(&o, "merge of mixed shards", &["mix paths", "--allow-mixed"]);
    assert!(!d.join("m").exists(), "a refused merge left --out");
    ok(
        &run(&["merge", "s0", "s1", "--out", "m", "--allow-mixed"], d),
        "merge --allow-mixed",
    );
    let s: serde_json::Value = serde_json::from_str(&read(d.join("m/summary.json"))).unwrap();
    println!("merged mixed: {}", s["mixed"]);
    assert_eq!(s["mixed"][1]["first_case"], 12);
    assert_eq!(s["mixed"][1]["backend"], "gpu");
    assert!(read_bytes(d.join("m/cases.csv")) == read_bytes(d.join("ref/cases.csv")));
}

/// Item 3 on a real adapter (lavapipe in CI): a CPU run's rows are not continued by
/// `--backend gpu --precision f32`. Needs a GPU adapter: without one the message is a
/// no-adapter error, not the path refusal, and the test fails.
#[test]
fn resume_on_the_gpu_after_a_cpu_run_is_refused() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    partial(d, "p", 8);
    let before = read_bytes(d.join("p/cases.csv"));
    let a = [
        "sweep",
        "small.toml",
        "--out",
        "p",
        "--resume",
        "--backend",
        "gpu",
        "--precision",
        "f32",
        "--quiet",
    ];
    refused(
        &run(&a, d),
        "gpu resume of cpu rows",
        &["cpu f64 (host)", "gpu f32", "mix paths"],
    );
    assert!(read_bytes(d.join("p/cases.csv")) == before);
}

/// Items 4 and 5: extreme chunk, shard and thread values end in exit 2 with the allowed range
/// (the old main panicked with exit 101 on `--chunk 18446744073709551615` with --resume or
/// --shard, and spawned 100000 threads); an extreme shard of a small sweep is a valid, empty
/// or one-case range.
#[test]
fn extreme_chunk_shard_and_thread_values_exit_2() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    let max = "18446744073709551615";
    for extra in [
        &["--resume"][..],
        &["--shard", "1/2"][..],
        &["--shard", "1/2", "--resume"][..],
        &[][..],
    ] {
        let mut a = vec![
            "sweep",
            "small.toml",
            "--out",
            "c",
            "--chunk",
            max,
            "--quiet",
        ];
        a.extend_from_slice(extra);
        refused(
            &run(&a, d),
            &format!("--chunk max {extra:?}"),
            &["--chunk", "1 to 1048576"],
        );
        assert!(!d.join("c").exists());
    }
    let a = [
        "sweep",
        "small.toml",
        "--chunk",
        "18446744073709551616",
        "--dry-run",
    ];
    assert_eq!(run(&a, d).status.code(), Some(2), "chunk beyond u64");
    let a = ["sweep", "small.toml", "--chunk", "0", "--dry-run"];
    refused(&run(&a, d), "--chunk 0", &["--chunk 0", "1 to 1048576"]);
    for shard in [
        "18446744073709551614/18446744073709551615",
        "0/18446744073709551615",
    ] {
        let a = ["sweep", "small.toml", "--shard", shard, "--dry-run"];
        let o = run(&a, d);
        println!(
            "--shard {shard}: {}",
            String::from_utf8_lossy(&o.stdout).trim()
        );
        ok(&o, shard);
        // k*24/N rounds down: the last shard of 2^64-1 holds the last case, the first none
        let want = if shard.starts_with("0/") {
            "cases=0"
        } else {
            "cases=1"
        };
        assert!(String::from_utf8_lossy(&o.stdout).contains(want));
    }
    let a = [
        "sweep",
        "small.toml",
        "--shard",
        "18446744073709551615/18446744073709551615",
    ];
    refused(&run(&a, d), "shard K = N", &["--shard", "0 <= K < N"]);
    let a = [
        "sweep",
        "small.toml",
        "--out",
        "t",
        "--threads",
        "100000",
        "--quiet",
    ];
    let t0 = Instant::now();
    refused(
        &run(&a, d),
        "--threads 100000",
        &["--threads 100000", "per core"],
    );
    println!("refused in {:.3} s", t0.elapsed().as_secs_f64());
    assert!(!d.join("t").exists());
    let o = run(&["simulate", "--t-end", "0.02", "--threads", "100000"], d);
    refused(&o, "simulate --threads", &["--threads"]);
    let o = run(&["simulate", "--t-end", "0.02", "--adapter", "llvmpipe"], d);
    refused(
        &o,
        "--adapter with the cpu backend",
        &["--adapter", "--backend cpu"],
    );
}

/// Item 4: the case count is computed from the axes and refused above 10^8 before any case is
/// resolved, dry-run included, in well under a second (the old main validated a 10^12 grid
/// case by case for days).
#[test]
fn huge_plans_are_refused_at_once() {
    let grid = r#"
name = "huge"
scenario = "step"
[[axis]]
param = "p_a_per_m"
range = { start = 4000.0, stop = 24000.0, steps = 1000000 }
[[axis]]
param = "d_as_per_m"
range = { start = 20.0, stop = 200.0, steps = 1000000 }
"#;
    let lhs = r#"
name = "huge_lhs"
scenario = "step"
combine = "lhs"
lhs = { n = 1000000000000, seed = 1 }
[[axis]]
param = "p_a_per_m"
range = { start = 4000.0, stop = 24000.0 }
"#;
    let dir = setup(&[("grid.toml", grid), ("lhs.toml", lhs)]);
    let d = dir.path();
    for f in ["grid.toml", "lhs.toml"] {
        let t0 = Instant::now();
        let o = run(&["sweep", f, "--dry-run"], d);
        let s = t0.elapsed().as_secs_f64();
        refused(&o, f, &["more than 100000000 cases"]);
        println!("{f}: refused in {s:.3} s (bar: 1 s)");
        assert!(s < 1.0, "{f}: took {s} s");
    }
}

/// Item 6: a merge refused because one shard has a damaged row leaves no --out and no
/// temporary folder (the old main left cases.csv, state.json and sweep.toml); repairing the
/// shard with `--resume --repair` makes the merge byte-identical to a single run.
#[test]
fn refused_merge_leaves_nothing_and_a_repaired_shard_merges() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    ok(
        &run(&["sweep", "small.toml", "--out", "ref", "--quiet"], d),
        "ref",
    );
    two_shards(d);
    damage_row(&d.join("s1/cases.csv"), 3);
    let o = run(&["merge", "s0", "s1", "--out", "m"], d);
    refused(
        &o,
        "merge with a damaged row",
        &["s1", "row 3 (case 14)", "--repair", "--shard 1/2"],
    );
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('m') || n.contains("merge-tmp"))
        .collect();
    assert!(left.is_empty(), "a refused merge left {left:?}");
    let a = [
        "sweep",
        "small.toml",
        "--shard",
        "1/2",
        "--out",
        "s1",
        "--resume",
        "--repair",
        "--quiet",
    ];
    ok(&run(&a, d), "repair the shard");
    ok(&run(&["merge", "s1", "s0", "--out", "m"], d), "merge");
    same_folder(&d.join("m"), &d.join("ref"));
}

/// Changes one digit of data row `row` (1-based) of a cases.csv, keeping its shape.
fn damage_row(csv: &Path, row: usize) {
    let t = read(csv);
    let mut lines: Vec<String> = t.lines().map(String::from).collect();
    let l = &mut lines[row];
    let at = l.rfind(|c: char| c.is_ascii_digit()).unwrap();
    let old = l.as_bytes()[at];
    let new = if old == b'9' { '1' } else { (old + 1) as char };
    l.replace_range(at..at + 1, &new.to_string());
    std::fs::write(csv, lines.join("\n") + "\n").unwrap();
}

/// Item 7: an edited middle row is found and named by `--resume` (exit 2, nothing changed);
/// `--resume --repair` recomputes exactly the damaged rows (a deleted line, a damaged
/// checksum line and a missing checksum file too) and the folder is byte-identical to an
/// undamaged run. The old main accepted an edited value silently.
#[test]
fn damaged_rows_are_named_and_repair_recomputes_exactly_them() {
    let dir = setup(&[("small.toml", SMALL)]);
    let d = dir.path();
    let a = ["sweep", "small.toml", "--out", "ref", "--quiet"];
    ok(&run(&a, d), "ref");
    copy_dir(&d.join("ref"), &d.join("x"), &[".rotorsweep.lock"]);
    damage_row(&d.join("x/cases.csv"), 5);
    let before = read_bytes(d.join("x/cases.csv"));
    let resume = ["sweep", "small.toml", "--out", "x", "--resume"];
    let o = run(&resume, d);
    refused(
        &o,
        "edited row",
        &["1 rows fail their checksum", "row 5 (case 4)", "--repair"],
    );
    assert!(
        read_bytes(d.join("x/cases.csv")) == before,
        "a refused resume changed cases.csv"
    );
    let mut repair = resume.to_vec();
    repair.push("--repair");
    let o = run(&repair, d);
    ok(&o, "repair");
    println!("{}", err(&o).trim());
    assert!(err(&o).contains("repaired 1 rows (cases 4)"), "{}", err(&o));
    same_folder(&d.join("x"), &d.join("ref"));

    // a deleted middle line and a damaged checksum line
    let t = read(d.join("x/cases.csv"));
    let kept: String = t
        .split_inclusive('\n')
        .enumerate()
        .filter(|(i, _)| *i != 20)
        .map(|(_, l)| l)
        .collect();
    std::fs::write(d.join("x/cases.csv"), kept).unwrap();
    let s = read(d.join("x/cases.sum")).replacen("2 ", "2 x", 1);
    std::fs::write(d.join("x/cases.sum"), s).unwrap();
    let o = run(&resume, d);
    refused(
        &o,
        "deleted line",
        &["fail their checksum", "row 3 (case 2)"],
    );
    let o = run(&repair, d);
    ok(&o, "repair 2");
    println!("{}", err(&o).trim());
    same_folder(&d.join("x"), &d.join("ref"));

    // a folder without checksums (an older rotorsweep's) cannot be checked
    std::fs::remove_file(d.join("x/cases.sum")).unwrap();
    refused(
        &run(&resume, d),
        "no cases.sum",
        &["no cases.sum", "--repair"],
    );
    ok(&run(&repair, d), "repair 3");
    same_folder(&d.join("x"), &d.join("ref"));
    ok(&run(&resume, d), "resume of a finished, intact folder");
    same_folder(&d.join("x"), &d.join("ref"));
}

/// Item 8: an I/O error names the file and says the operating system's words once, with the
/// project's exit code for I/O failures (1); the old main printed
/// `Not a directory (os error 20): Not a directory (os error 20)`.
#[test]
fn io_errors_say_the_cause_once() {
    let dir = setup(&[("small.toml", SMALL), ("afile", "x")]);
    let d = dir.path();
    let o = run(&["sweep", "small.toml", "--out", "afile/sub", "--quiet"], d);
    let e = err(&o);
    println!("exit {:?}: {}", o.status.code(), e.trim());
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(e.matches("os error 20").count(), 1, "{e}");
    assert!(e.contains("afile/sub"));
    let o = run(&["simulate", "--t-end", "0.02", "--out", "nodir/t.csv"], d);
    let e = err(&o);
    println!("exit {:?}: {}", o.status.code(), e.trim());
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(e.matches("os error 2)").count(), 1, "{e}");
}

/// Item 8: Ctrl-C (SIGINT) says how many rows are on disk and how to finish, exits 130; the
/// count is never more than the rows on disk, and `--resume` finishes byte-identically. (The
/// old main printed nothing, and its progress bar counted rows not yet written.)
#[test]
fn ctrl_c_says_rows_on_disk_and_resume_finishes() {
    let dir = setup(&[("long.toml", LONG)]);
    let d = dir.path();
    let mut child = spawn_in(&cpu_args(&LONG_RUN), d, Stdio::null());
    let csv = d.join("k/cases.csv");
    wait_rows(&mut child, &csv, 4);
    let pid = child.id() as libc::pid_t;
    // SAFETY: signals our own child, which is still running (not yet waited for).
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let o = child.wait_with_output().unwrap();
    let e = err(&o);
    println!("exit {:?}: {}", o.status.code(), e.trim());
    assert_eq!(o.status.code(), Some(130));
    let n: usize = e
        .split("interrupted: ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no row count in {e:?}"));
    let on_disk = data_rows(&csv);
    println!("message: {n} rows; on disk: {on_disk} lines");
    assert!(n >= 4 && n <= on_disk, "{n} rows said, {on_disk} on disk");
    assert!(
        e.contains("of 96 rows are on disk") && e.contains("--resume"),
        "{e}"
    );
    let mut resume = LONG_RUN.to_vec();
    resume.push("--resume");
    ok(&run(&resume, d), "resume");
    let mut full = LONG_RUN.to_vec();
    full[3] = "full";
    ok(&run(&full, d), "uninterrupted");
    same_folder(&d.join("k"), &d.join("full"));
}

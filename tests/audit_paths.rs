//! Issue 22 item 5, the hostile audit's failing inputs about paths and files, each against the
//! real binary in a temporary folder (CPU backend): `submit` flags every array task refuses,
//! `status` of an absurd shard count, the folder lock (and the other files written in place)
//! followed through a symbolic link, a full disk (temporary files left, the wrong file named),
//! raw picture-writer errors, valid long names refused, `--out` to a symbolic link.
//!
//! A full disk is simulated two ways: a file-size limit (RLIMIT_FSIZE with SIGXFSZ ignored, so
//! a write past it fails with EFBIG; runs everywhere) and, when the test runs as root, a
//! 200 KiB tmpfs (ENOSPC; said and skipped otherwise).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

mod common;
use common::{bin, err, exits, names, ok, run_in as run, run_limited};

/// Temporary files of any rotorsweep (this one's `.rotorsweep-tmp-*`, `.rotorsweep-merge-tmp-*`
/// and an older one's `.NAME.tmp-PID`) in `dir`.
fn temps(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.contains("tmp-"))
        .collect()
}

const TINY: &str = "name = \"tiny\"\nscenario = \"step\"\n[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [12039.0, 24000.0]\n";

fn tiny(dir: &Path) {
    std::fs::write(dir.join("tiny.toml"), TINY).unwrap();
}

fn sweep_tiny(dir: &Path, out: &str, extra: &[&str]) -> Output {
    let mut a = vec![
        "sweep",
        "tiny.toml",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    run(&a, dir)
}

/// `submit --dry-run` of tiny.toml in 2 shards with `extra` (no scheduler on PATH: a refusal
/// must come before it is looked for).
fn submit_dry(dir: &Path, extra: &[&str]) -> Output {
    let mut a = vec![
        "submit",
        "tiny.toml",
        "--shards",
        "2",
        "--out",
        "job",
        "--dry-run",
    ];
    a.extend_from_slice(extra);
    bin()
        .args(&a)
        .current_dir(dir)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap()
}

/// The array script `submit --dry-run` printed.
fn array_script(out: &str) -> String {
    let start = out.find("array.sbatch ----\n").expect("array script") + 18;
    let end = out[start..]
        .find("# ---- ")
        .expect("end of the array script")
        + start;
    out[start..end].to_string()
}

/// `submit` accepted `--backend cpu --k-steps 5`, `--backend cpu --adapter x` and `--chunk
/// 18446744073709551615`, which every array task's `sweep` then refused. Now `submit` runs the
/// tasks' own checks (`BackendArgs::validate`, `engine::check_chunk`): each is refused by both,
/// with the same message; what `submit` accepts, the task it writes runs (its script run here
/// as array task 0).
#[test]
fn submit_refuses_what_every_array_task_would_refuse() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    let cases: &[(&[&str], &str)] = &[
        (
            &["--backend", "cpu", "--k-steps", "5"],
            "--k-steps with --backend cpu",
        ),
        (
            &["--backend", "cpu", "--adapter", "x"],
            "--adapter with --backend cpu",
        ),
        (
            &["--chunk", "18446744073709551615"],
            "--chunk 18446744073709551615: must be 1 to 1048576",
        ),
        (
            &["--chunk", "1048577"],
            "--chunk 1048577: must be 1 to 1048576",
        ),
        (&["--chunk", "0"], "--chunk 0: must be 1 to 1048576"),
        (&["--backend", "gpu", "--k-steps", "0"], "--k-steps 0"),
        (&["--backend", "gpu", "--precision", "f16"], "f16"),
    ];
    for (flags, want) in cases {
        let o = submit_dry(d, flags);
        exits(&o, 2, &format!("submit {flags:?}"), &[want], &[]);
        assert!(!d.join("job").exists());
        // the same flags as the array task gives them to `sweep`
        let mut a = vec![
            "sweep",
            "tiny.toml",
            "--shard",
            "0/2",
            "--out",
            "task",
            "--resume",
        ];
        a.extend_from_slice(flags);
        if !flags.contains(&"--backend") {
            a.extend(["--backend", "cpu"]);
        }
        let o = run(&a, d);
        exits(&o, 2, &format!("task {flags:?}"), &[want], &[]);
        assert!(!d.join("task").exists());
    }
    // the job folder a dangling link: refused naming it (creating it said "File exists")
    std::os::unix::fs::symlink("nowhere", d.join("job")).unwrap();
    let o = submit_dry(d, &[]);
    exits(
        &o,
        2,
        "submit --out a dangling link",
        &["job: is a symbolic link to a missing file (nowhere)"],
        &[],
    );
    std::fs::remove_file(d.join("job")).unwrap();
    // accepted: the script's task runs
    let o = submit_dry(d, &["--backend", "cpu", "--chunk", "1048576"]);
    ok(&o, "submit --chunk 1048576");
    let script = array_script(&String::from_utf8_lossy(&o.stdout));
    assert!(script.contains("--chunk 1048576"), "{script}");
    let o = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(d)
        .env("SLURM_ARRAY_TASK_ID", "0")
        .env("SLURM_CPUS_PER_TASK", "1")
        .output()
        .unwrap();
    ok(&o, "array task 0 of the accepted submit");
    assert!(d.join("job/shards/0/summary.json").is_file());
    println!("array task 0 ran: {:?}", names(&d.join("job/shards/0")));
    // a GPU shard's flags are passed on as given
    std::fs::remove_dir_all(d.join("job")).unwrap();
    let o = submit_dry(d, &["--backend", "gpu", "--k-steps", "5", "--adapter", "x"]);
    ok(&o, "submit --backend gpu --k-steps 5 --adapter x");
    let script = array_script(&String::from_utf8_lossy(&o.stdout));
    assert!(
        script.contains("--backend gpu --adapter x --k-steps 5"),
        "{script}"
    );
}

/// `--sbatch-arg=--arr=0-5` was accepted: sbatch reads it as `--array` (getopt_long takes any
/// unambiguous prefix of a long option). Every option `submit` sets, any abbreviation of one,
/// a short one inside a group (`-vH`) and one in a later word of the argument are refused;
/// options of their own that look alike (`--gpus`, `--time-min`, `--ntasks-per-node`) pass.
#[test]
fn submit_refuses_sbatch_args_it_sets_and_their_abbreviations() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    for (arg, long) in [
        ("--arr=0-5", "--array"),
        ("--array=0-5", "--array"),
        ("--dep=afterok:1", "--dependency"),
        ("--job-name=x", "--job-name"),
        ("-Jx", "--job-name"),
        ("--output=x.log", "--output"),
        ("--out=x.log", "--output"),
        ("--ch=/tmp", "--chdir"),
        ("-vH", "--hold"),
        ("--qos=low --arr=1", "--array"),
        ("--no-requeue", "--no-requeue"),
        ("--ntasks=4", "--ntasks"),
        ("--kill-on-inv=no", "--kill-on-invalid-dep"),
        ("--gpus-per=2", "--gpus-per-task"),
    ] {
        let o = submit_dry(d, &[&format!("--sbatch-arg={arg}")]);
        exits(&o, 2, arg, &[&format!("{long} is not allowed here")], &[]);
        assert!(!d.join("job").exists());
    }
    let o = submit_dry(
        d,
        &[
            "--sbatch-arg=--account=phys",
            "--sbatch-arg=--gpus=1",
            "--sbatch-arg=--time-min=10",
            "--sbatch-arg=--ntasks-per-node=1",
            "--sbatch-arg=-A phys",
        ],
    );
    ok(&o, "options of their own");
    let out = String::from_utf8_lossy(&o.stdout);
    for want in [
        "--gpus=1",
        "--time-min=10",
        "--ntasks-per-node=1",
        "-A phys",
    ] {
        assert!(out.contains(&format!("#SBATCH {want}\n")), "{want}: {out}");
    }
}

/// A job folder's `submit.json`.
fn job_with(dir: &Path, shards: &str, n_cases: u64, refined: bool) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("submit.json"),
        format!(
            "{{\"name\":\"tiny\",\"sweep_file\":\"/x/tiny.toml\",\"fingerprint\":\"0123456789abcdef\",\"n_cases\":{n_cases},\"refined\":{refined},\"shards\":{shards},\"backend\":\"cpu\",\"rotorsweep\":\"/x/rotorsweep\",\"array_job\":\"1\",\"merge_job\":\"2\"}}\n"
        ),
    )
    .unwrap();
}

/// `status` of `"shards": 18446744073709551615` panicked (capacity overflow), of 100000000
/// took 1 GB and ran for minutes. The shard count is bounded (`cluster::MAX_SHARDS`, 100000) at
/// `submit` and at `status`; a plain sweep's shards are at most its cases. The largest count
/// allowed finishes in seconds.
#[test]
fn status_and_submit_bound_the_shard_count() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    for (shards, n, refined, want) in [
        (
            "18446744073709551615",
            100_000_000,
            false,
            "must be 1 to 100000 shards",
        ),
        (
            "100000000",
            100_000_000,
            false,
            "must be 1 to 100000 shards",
        ),
        ("100000000", 100_000_000, true, "must be 1 to 100000 shards"),
        ("0", 6, false, "must be 1 to 100000 shards"),
        ("7", 6, false, "more shards than the sweep's 6 cases"),
    ] {
        let job = d.join(format!("job-{shards}-{refined}"));
        job_with(&job, shards, n, refined);
        let start = Instant::now();
        let o = run(&["status", job.to_str().unwrap()], d);
        let s = start.elapsed().as_secs_f64();
        exits(
            &o,
            2,
            &format!("status of shards {shards}"),
            &[want, "submit.json", &format!("\"shards\": {shards}")],
            &["panicked"],
        );
        println!("  in {s:.3} s (bar 2 s)");
        assert!(s < 2.0);
    }
    let job = d.join("job-max");
    job_with(&job, "100000", 100_000_000, false);
    let start = Instant::now();
    let o = run(&["status", job.to_str().unwrap()], d);
    let s = start.elapsed().as_secs_f64();
    ok(&o, "status of 100000 shards");
    println!("status of 100000 missing shards: {s:.2} s (bar 30 s)");
    assert!(String::from_utf8_lossy(&o.stdout).contains("100000 missing"));
    assert!(s < 30.0);
    // submit: 317 x 317 = 100489 cases, 100001 shards
    std::fs::write(
        d.join("big.toml"),
        "name = \"big\"\n[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 4000.0, stop = 24000.0, steps = 317 }\n[[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 20.0, stop = 200.0, steps = 317 }\n",
    )
    .unwrap();
    let o = bin()
        .args([
            "submit",
            "big.toml",
            "--shards",
            "100001",
            "--out",
            "bigjob",
            "--dry-run",
        ])
        .current_dir(d)
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    exits(
        &o,
        2,
        "submit --shards 100001",
        &["--shards 100001: must be 1 to 100000 shards"],
        &[],
    );
}

/// `--resume` where `DIR/.rotorsweep.lock` was a symbolic link overwrote the file it points
/// to with the holder line; a linked `cases.csv` was cut and appended to through the link.
/// The lock is opened without following links (O_NOFOLLOW) and the files a run writes in place
/// are refused when they are links: exit 2 naming the link, the other file unchanged.
#[test]
fn links_in_a_sweep_folder_are_never_written_through() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    ok(&sweep_tiny(d, "s", &[]), "sweep");
    std::fs::write(d.join("victim.txt"), "precious\n").unwrap();
    let victim = || std::fs::read_to_string(d.join("victim.txt")).unwrap();
    // the lock a link to another file
    std::fs::remove_file(d.join("s/.rotorsweep.lock")).unwrap();
    std::os::unix::fs::symlink(d.join("victim.txt"), d.join("s/.rotorsweep.lock")).unwrap();
    let o = sweep_tiny(d, "s", &["--resume"]);
    exits(
        &o,
        2,
        "resume, lock a link",
        &["s/.rotorsweep.lock: is a symbolic link to", "victim.txt"],
        &[],
    );
    assert_eq!(victim(), "precious\n");
    // merge takes a shared lock of the same file: also refused
    let o = run(&["merge", "s", "--out", "m"], d);
    exits(
        &o,
        2,
        "merge, lock a link",
        &["s/.rotorsweep.lock: is a symbolic link"],
        &[],
    );
    assert!(!d.join("m").exists());
    // a dangling link as the lock of a fresh folder: its target is not created
    std::fs::create_dir(d.join("f")).unwrap();
    std::os::unix::fs::symlink(d.join("made.txt"), d.join("f/.rotorsweep.lock")).unwrap();
    let o = sweep_tiny(d, "f", &[]);
    exits(
        &o,
        2,
        "fresh, lock a dangling link",
        &["f/.rotorsweep.lock: is a symbolic link to a missing file"],
        &[],
    );
    assert!(!d.join("made.txt").exists());
    // cases.csv and cases.sum links: the run would cut and append to the linked files
    for name in ["cases.csv", "cases.sum"] {
        let s2 = d.join(format!("s2-{name}"));
        ok(&sweep_tiny(d, s2.to_str().unwrap(), &[]), "sweep");
        std::fs::remove_file(s2.join("summary.json")).unwrap();
        let other = d.join(format!("other-{name}"));
        std::fs::rename(s2.join(name), &other).unwrap();
        std::os::unix::fs::symlink(&other, s2.join(name)).unwrap();
        let before = std::fs::read(&other).unwrap();
        let o = sweep_tiny(d, s2.to_str().unwrap(), &["--resume"]);
        exits(
            &o,
            2,
            &format!("resume, {name} a link"),
            &[&format!("{name}: is a symbolic link to")],
            &[],
        );
        assert_eq!(
            std::fs::read(&other).unwrap(),
            before,
            "{name} target changed"
        );
    }
}

/// A run killed or failed while writing `sweep.toml` left `.sweep.toml.tmp-PID`, which even a
/// later successful `--resume` kept. The writer holding the lock now removes the temporary
/// files of processes that no longer run (a live one's, e.g. a `plot` drawing into the folder,
/// stays).
#[test]
fn a_resume_removes_temporary_files_of_dead_processes() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    ok(&sweep_tiny(d, "s", &[]), "sweep");
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let live = std::process::id();
    for n in [
        format!(".sweep.toml.tmp-{dead}"),
        format!(".rotorsweep-tmp-{dead}-0"),
        format!(".map_x.tmp-{dead}.png"),
        format!(".rotorsweep-tmp-{live}-0"),
    ] {
        std::fs::write(d.join("s").join(n), "x").unwrap();
    }
    std::fs::remove_file(d.join("s/summary.json")).unwrap();
    // a refused resume (another sweep file) changes nothing, not even those
    std::fs::write(d.join("other.toml"), TINY.replace("24000.0", "23000.0")).unwrap();
    let o = run(
        &[
            "sweep",
            "other.toml",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            "s",
            "--resume",
        ],
        d,
    );
    exits(&o, 2, "resume of another sweep", &["fingerprint"], &[]);
    assert_eq!(temps(&d.join("s")).len(), 4, "{:?}", temps(&d.join("s")));
    ok(&sweep_tiny(d, "s", &["--resume"]), "resume");
    let left = temps(&d.join("s"));
    println!("left after the resume: {left:?} (this test's pid {live}, dead pid {dead})");
    assert_eq!(left, vec![format!(".rotorsweep-tmp-{live}-0")]);
}

/// A tmpfs of 200 KiB mounted on a fresh folder (the second field, removed after the unmount),
/// filled to `free_pages` free 4 KiB pages; None (with a notice) when this test cannot mount
/// (not root). Unmounted on drop.
struct Tmpfs(PathBuf, #[allow(dead_code)] tempfile::TempDir);

impl Tmpfs {
    fn new() -> Option<Tmpfs> {
        let t = tempfile::tempdir().unwrap();
        let p = t.path().join("full");
        std::fs::create_dir(&p).unwrap();
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=200k", "tmpfs"])
            .arg(&p)
            .output();
        match st {
            Ok(o) if o.status.success() => Some(Tmpfs(p, t)),
            _ => {
                eprintln!("SKIPPED the tmpfs part (cannot mount a tmpfs: not root?)");
                None
            }
        }
    }

    fn fill(&self, free_pages: u64) {
        for n in names(&self.0) {
            let p = self.0.join(n);
            let _ = std::fs::remove_dir_all(&p).or_else(|_| std::fs::remove_file(&p));
        }
        let _ = std::fs::write(
            self.0.join("filler"),
            vec![0u8; ((50 - free_pages) * 4096) as usize],
        );
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A full disk left `.sweep.toml.tmp-PID` (kept even by a later successful resume) and one
/// error named that temporary file; `merge` out of space blamed its input shard's
/// `cases.csv`. Every write error now removes the temporary file and names the output being
/// written, and `merge` leaves nothing.
#[test]
fn a_full_disk_leaves_no_temporary_file_and_names_the_output() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    for k in 0..2 {
        ok(
            &sweep_tiny(d, &format!("sh{k}"), &["--shard", &format!("{k}/2")]),
            "shard",
        );
    }
    // file-size limits: the lock fits each; state.json (about 270 bytes) not in 64 or 200, the
    // cases.csv header not in 300
    for limit in [64u64, 200, 300] {
        let out = d.join(format!("lim{limit}"));
        let o = run_limited(
            &[
                "sweep",
                "tiny.toml",
                "--backend",
                "cpu",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ],
            d,
            limit,
        );
        let e = exits(
            &o,
            1,
            &format!("sweep, files limited to {limit} bytes"),
            &[&format!("lim{limit}/")],
            &["tmp-"],
        );
        assert_eq!(e.matches("os error").count(), 1, "{e}");
        assert!(temps(&out).is_empty(), "left {:?}", temps(&out));
    }
    let o = run_limited(&["merge", "sh0", "sh1", "--out", "m"], d, 300);
    exits(
        &o,
        1,
        "merge, files limited",
        &["m/cases.csv: File too large"],
        &["sh0", "sh1", "tmp-"],
    );
    assert!(
        !d.join("m").exists() && temps(d).is_empty(),
        "{:?}",
        names(d)
    );
    let Some(fs) = Tmpfs::new() else {
        return;
    };
    for free in [1, 2, 3] {
        fs.fill(free);
        let out = fs.0.join("s");
        let o = run(
            &[
                "sweep",
                "tiny.toml",
                "--backend",
                "cpu",
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ],
            d,
        );
        exits(
            &o,
            1,
            &format!("sweep, {free} free pages"),
            &["full/s/", "No space left on device"],
            &["tmp-"],
        );
        assert!(temps(&out).is_empty(), "left {:?}", temps(&out));
        fs.fill(free);
        let m = fs.0.join("m");
        let o = run(&["merge", "sh0", "sh1", "--out", m.to_str().unwrap()], d);
        exits(
            &o,
            1,
            &format!("merge, {free} free pages"),
            &["full/m", "No space left on device"],
            &["sh0", "sh1", "tmp-"],
        );
        assert!(!m.exists() && temps(&fs.0).is_empty(), "{:?}", names(&fs.0));
    }
    // after a failed fresh run, a resume with space finishes and keeps no temporary file
    fs.fill(2);
    let out = fs.0.join("r");
    let o = run(
        &[
            "sweep",
            "tiny.toml",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    std::fs::remove_file(fs.0.join("filler")).unwrap();
    let o = run(
        &[
            "sweep",
            "tiny.toml",
            "--backend",
            "cpu",
            "--quiet",
            "--resume",
            "--out",
            out.to_str().unwrap(),
        ],
        d,
    );
    ok(&o, "resume with space");
    assert!(temps(&out).is_empty(), "left {:?}", temps(&out));
}

/// The picture writer printed `Drawing backend error: ImageError(IoError(Os { code: 2 ...`
/// for a missing folder, a read-only one or a full disk. Now one I/O error (exit 1) names the
/// picture and gives the operating system's words once, for every command that draws: `plot`
/// of a trace and of a sweep folder, `design --picture`; nothing is left behind.
#[test]
fn picture_write_errors_name_the_picture_and_the_cause() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    std::fs::write(d.join("afile"), "x").unwrap();
    let o = run(&["design", "--picture", "afile/fig4"], d);
    exits(
        &o,
        1,
        "design --picture afile/fig4",
        &["afile/fig4.png: Not a directory (os error 20)"],
        &["Drawing", "ImageError", "backend"],
    );
    let o = run(&["design", "--picture", "nodir/fig4"], d);
    exits(
        &o,
        1,
        "design --picture nodir/fig4",
        &["nodir/fig4.png: No such file or directory (os error 2)"],
        &["Drawing", "ImageError"],
    );
    ok(
        &run(&["simulate", "--t-end", "0.02", "--out", "t.csv"], d),
        "simulate",
    );
    ok(&sweep_tiny(d, "s", &[]), "sweep");
    for (args, dir, want) in [
        (
            &["plot", "t.csv", "--out", "pt"][..],
            "pt",
            "pt/t.png: File too large",
        ),
        (&["plot", "s", "--out", "ps"][..], "ps", "ps/"),
        (
            &["design", "--picture", "fig4"][..],
            ".",
            "fig4.png: File too large",
        ),
    ] {
        let o = run_limited(args, d, 1000);
        let e = exits(
            &o,
            1,
            &format!("{args:?}, files limited"),
            &[want, ".png: File too large (os error 27)"],
            &["Drawing", "ImageError", "tmp-"],
        );
        assert_eq!(e.matches("os error").count(), 1, "{e}");
        assert!(
            temps(&d.join(dir)).is_empty(),
            "left {:?}",
            temps(&d.join(dir))
        );
    }
    if let Some(fs) = Tmpfs::new() {
        let ro = fs.0.join("ro");
        std::fs::create_dir(&ro).unwrap();
        let st = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&fs.0)
            .status()
            .unwrap();
        assert!(st.success());
        let o = run(&["plot", "t.csv", "--out", ro.to_str().unwrap()], d);
        exits(
            &o,
            1,
            "plot into a read-only folder",
            &["ro/t.png: Read-only file system (os error 30)"],
            &["Drawing", "ImageError"],
        );
    }
}

/// `simulate --out` of a 255-byte name and `merge --out` of 240 bytes failed: the temporary
/// name (`.NAME.tmp-PID`, `.NAME.merge-tmp-PID`) grew past NAME_MAX. The temporary names are
/// short and fixed now; every valid name is written, one byte more is the system's refusal.
#[test]
fn the_longest_valid_names_are_written() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    let n255 = format!("{}.csv", "a".repeat(251));
    ok(
        &run(&["simulate", "--t-end", "0.02", "--out", &n255], d),
        "simulate --out 255 bytes",
    );
    ok(
        &run(&["loop", "--out", &n255.replace('a', "l")], d),
        "loop --out 255 bytes",
    );
    for k in 0..2 {
        ok(
            &sweep_tiny(d, &format!("sh{k}"), &["--shard", &format!("{k}/2")]),
            "shard",
        );
    }
    let m255 = "m".repeat(255);
    ok(
        &run(&["merge", "sh0", "sh1", "--out", &m255], d),
        "merge --out 255 bytes",
    );
    ok(
        &sweep_tiny(d, &"s".repeat(255), &[]),
        "sweep --out 255 bytes",
    );
    let stem = "p".repeat(251);
    ok(
        &run(&["design", "--picture", &stem], d),
        "design --picture 251 + .png",
    );
    assert!(d.join(&n255).is_file() && d.join(&m255).join("summary.json").is_file());
    assert!(d.join(format!("{stem}.png")).is_file());
    assert!(temps(d).is_empty(), "{:?}", temps(d));
    println!("written: 255-byte simulate, loop, merge and sweep names, a 255-byte picture");
    let n256 = format!("{}.csv", "a".repeat(252));
    let o = run(&["simulate", "--t-end", "0.02", "--out", &n256], d);
    exits(
        &o,
        1,
        "simulate --out 256 bytes",
        &["File name too long"],
        &["tmp-"],
    );
}

/// `--out` to a dangling symbolic link said `File exists` (sweep) or `the file exists`
/// (simulate), and `simulate --overwrite` replaced the link. Every file writer now refuses a
/// link at its `--out` (exit 2, naming it and where it points), with or without `--overwrite`,
/// and writes nothing; `sweep --out` may be a link to an existing folder (written into),
/// `merge --out` may not (the merged folder is renamed into place).
#[test]
fn out_to_a_symbolic_link_is_refused_naming_it() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    let link = |name: &str, to: &str| std::os::unix::fs::symlink(to, d.join(name)).unwrap();
    link("dang.csv", "missing.csv");
    std::fs::write(d.join("real.csv"), "keep\n").unwrap();
    link("live.csv", "real.csv");
    for extra in [&[][..], &["--overwrite"][..]] {
        let mut a = vec!["simulate", "--t-end", "0.02", "--out", "dang.csv"];
        a.extend_from_slice(extra);
        exits(
            &run(&a, d),
            2,
            &format!("simulate --out dang.csv {extra:?}"),
            &[
                "dang.csv: is a symbolic link to a missing file (missing.csv); refusing to follow it",
            ],
            &["File exists"],
        );
        let mut a = vec!["simulate", "--t-end", "0.02", "--out", "live.csv"];
        a.extend_from_slice(extra);
        exits(
            &run(&a, d),
            2,
            &format!("simulate --out live.csv {extra:?}"),
            &["live.csv: is a symbolic link to real.csv"],
            &[],
        );
        let mut a = vec!["loop", "--out", "dang.csv"];
        a.extend_from_slice(extra);
        exits(
            &run(&a, d),
            2,
            &format!("loop --out dang.csv {extra:?}"),
            &["dang.csv: is a symbolic link to a missing file"],
            &[],
        );
    }
    assert!(!d.join("missing.csv").exists());
    assert_eq!(
        std::fs::read_to_string(d.join("real.csv")).unwrap(),
        "keep\n"
    );
    assert!(
        std::fs::symlink_metadata(d.join("dang.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    link("dangdir", "missingdir");
    let o = sweep_tiny(d, "dangdir", &[]);
    exits(
        &o,
        2,
        "sweep --out dangling link",
        &["dangdir: is a symbolic link to a missing file (missingdir)"],
        &["File exists"],
    );
    assert!(!d.join("missingdir").exists());
    for k in 0..2 {
        ok(
            &sweep_tiny(d, &format!("sh{k}"), &["--shard", &format!("{k}/2")]),
            "shard",
        );
    }
    let o = run(&["merge", "sh0", "sh1", "--out", "dangdir"], d);
    exits(
        &o,
        2,
        "merge --out dangling link",
        &["dangdir: is a symbolic link to a missing file"],
        &[],
    );
    assert!(temps(d).is_empty(), "{:?}", temps(d));
    std::fs::create_dir(d.join("realdir")).unwrap();
    link("dirlink", "realdir");
    ok(
        &sweep_tiny(d, "dirlink", &[]),
        "sweep --out a link to a folder",
    );
    assert!(d.join("realdir/summary.json").is_file());
    // a picture at a link: refused, with or without --overwrite
    ok(
        &run(&["simulate", "--t-end", "0.02", "--out", "t.csv"], d),
        "simulate",
    );
    std::fs::create_dir(d.join("pics")).unwrap();
    std::os::unix::fs::symlink("nowhere.png", d.join("pics/t.png")).unwrap();
    for extra in [&[][..], &["--overwrite"][..]] {
        let mut a = vec!["plot", "t.csv", "--out", "pics"];
        a.extend_from_slice(extra);
        exits(
            &run(&a, d),
            2,
            &format!("plot, t.png a link {extra:?}"),
            &["pics/t.png: is a symbolic link to a missing file (nowhere.png)"],
            &[],
        );
    }
    assert!(!d.join("pics/nowhere.png").exists());
}

/// The folder writers of other commands (`campbell --out`, `plot --out`, `paper --out`) meet a
/// dangling link with the same refusal as `sweep` (they said only "File exists"), and
/// `campbell`'s temporary folder has a short name, so a 255-byte `--out` is written.
#[test]
fn folder_writers_refuse_a_dangling_out_and_take_the_longest_name() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    tiny(d);
    std::os::unix::fs::symlink("missingdir", d.join("dangdir")).unwrap();
    let campbell = [
        "campbell",
        "--material",
        "linear",
        "--rpm-range",
        "0:1000:500",
    ];
    let mut a = campbell.to_vec();
    a.extend(["--out", "dangdir"]);
    exits(
        &run(&a, d),
        2,
        "campbell --out dangling link",
        &["dangdir: is a symbolic link to a missing file (missingdir)"],
        &["File exists"],
    );
    exits(
        &run(&["paper", "--out", "dangdir", "--backend", "cpu"], d),
        2,
        "paper --out dangling link",
        &["dangdir: is a symbolic link to a missing file (missingdir)"],
        &["File exists", "not empty"],
    );
    ok(
        &run(&["simulate", "--t-end", "0.02", "--out", "tr.csv"], d),
        "simulate for plot",
    );
    exits(
        &run(&["plot", "tr.csv", "--out", "dangdir"], d),
        2,
        "plot --out dangling link",
        &["dangdir: is a symbolic link to a missing file (missingdir)"],
        &["File exists"],
    );
    assert!(!d.join("missingdir").exists());
    let long = "c".repeat(255);
    let mut a = campbell.to_vec();
    a.extend(["--out", &long]);
    ok(&run(&a, d), "campbell --out 255 bytes");
    assert!(d.join(&long).join("campbell.csv").is_file());
    assert!(temps(d).is_empty(), "{:?}", temps(d));
    println!("refused: campbell, paper, plot --out to a dangling link; written: 255-byte campbell");
}

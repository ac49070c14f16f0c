//! Issue 22 item 5, the hostile audit's failing inputs about paths and files, each against the
//! real binary in a temporary folder (CPU backend): `submit` flags every array task refuses,
//! `status` of an absurd shard count.

use std::path::Path;
use std::process::{Command, Output};
use std::time::Instant;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rotorsweep"))
}

fn run(args: &[&str], dir: &Path) -> Output {
    bin()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rotorsweep")
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: exit {:?}\nstdout: {}\nstderr: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        err(o)
    );
}

/// Exit `code` with a message holding every one of `needles` and none of `not`; the message.
fn fails(o: &Output, code: i32, what: &str, needles: &[&str], not: &[&str]) -> String {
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

/// The names in `dir` (sorted).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

const TINY: &str = "name = \"tiny\"\nscenario = \"step\"\n[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [12039.0, 24000.0]\n";

fn tiny(dir: &Path) {
    std::fs::write(dir.join("tiny.toml"), TINY).unwrap();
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
        fails(&o, 2, &format!("submit {flags:?}"), &[want], &[]);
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
        fails(&o, 2, &format!("task {flags:?}"), &[want], &[]);
        assert!(!d.join("task").exists());
    }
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
        fails(&o, 2, arg, &[&format!("{long} is not allowed here")], &[]);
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
        fails(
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
    fails(
        &o,
        2,
        "submit --shards 100001",
        &["--shards 100001: must be 1 to 100000 shards"],
        &[],
    );
}

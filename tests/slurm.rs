//! `rotorsweep submit` and `status` against a real Slurm, and their refusals against a fake one.
//!
//! Law checked: a case's result depends only on the sweep file and its index (the shard
//! contract of docs/CLUSTER.md), so a sweep run as 4 Slurm array tasks and merged by the
//! dependent merge job equals the unsharded run byte for byte (`cases.csv`, the maps;
//! `summary.json` except `timing`), also when one task is cancelled mid-run (`scancel`) and
//! resubmitted: its `--resume` keeps the rows written before the cancel.
//!
//! The real-cluster test needs a running Slurm (`scripts/slurm-local.sh up`; `.ci/run` starts
//! one). Without one it skips with a message, except under `CI` (env var set), where it fails.
//! The fake-scheduler tests (sbatch, scontrol, scancel as small scripts on PATH) always run.

mod common;
use common::{bin, copy_dir, ok, read, show, summary_sans_timing};

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// 16 cases of 0.5 s simulated time (50 000 steps each, about 0.15 s of CPU): 4 per shard,
/// long enough for a shard to be cancelled between two rows.
const SWEEP: &str = r#"
name = "slurm_e2e"
scenario = "step"
combine = "grid"
maps = [["p_a_per_m", "d_as_per_m"]]
[base]
material = "ja"
force_n = 100.0
t_end_s = 0.5
[[axis]]
param = "p_a_per_m"
values = [4000.0, 12039.0, 24000.0, 30000.0]
[[axis]]
param = "d_as_per_m"
values = [20.0, 60.0, 120.0, 200.0]
"#;

// ---------------------------------------------------------------- fake scheduler

/// A folder with fake `sbatch`, `scontrol` and `scancel` that log their arguments to `log`;
/// `sbatch` prints job id 101 for the array (as `101;cluster`) and 102 for the merge job,
/// or fails as `FAKE_FAIL` says (`array` or `merge`).
fn fake_scheduler(dir: &Path) -> (PathBuf, PathBuf) {
    use std::os::unix::fs::PermissionsExt;
    let bin_dir = dir.join("fakebin");
    std::fs::create_dir_all(&bin_dir).unwrap();
    let log = dir.join("scheduler.log");
    let scripts = [
        (
            "sbatch",
            r#"#!/bin/bash
echo "sbatch $*" >> "$FAKE_LOG"
case "$*" in
  *merge.sbatch*) if [ "${FAKE_FAIL:-}" = merge ]; then echo "sbatch: error: Batch job submission failed: Invalid qos specification" >&2; exit 1; fi; echo 102 ;;
  *) if [ "${FAKE_FAIL:-}" = array ]; then echo "sbatch: error: invalid partition specified: nope" >&2; exit 1; fi; echo "101;cluster" ;;
esac
"#,
        ),
        (
            "scontrol",
            "#!/bin/bash\necho \"scontrol $*\" >> \"$FAKE_LOG\"\n",
        ),
        (
            "scancel",
            "#!/bin/bash\necho \"scancel $*\" >> \"$FAKE_LOG\"\n",
        ),
    ];
    for (name, text) in scripts {
        let p = bin_dir.join(name);
        std::fs::write(&p, text).unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    (bin_dir, log)
}

fn submit_with(path: &str, log: &Path, fail: &str, args: &[&str], cwd: &Path) -> Output {
    bin()
        .arg("submit")
        .args(args)
        .env("PATH", path)
        .env("FAKE_LOG", log)
        .env("FAKE_FAIL", fail)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn tiny_sweep(dir: &Path) -> PathBuf {
    let f = dir.join("tiny.toml");
    std::fs::write(
        &f,
        "name = \"tiny\"\nscenario = \"step\"\n[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [12039.0, 24000.0]\n",
    )
    .unwrap();
    f
}

#[test]
fn submit_without_sbatch_on_path_exits_2_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let f = tiny_sweep(t.path());
    let empty = t.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let job = t.path().join("job");
    let o = submit_with(
        empty.to_str().unwrap(),
        &t.path().join("log"),
        "",
        &[
            f.to_str().unwrap(),
            "--shards",
            "2",
            "--out",
            job.to_str().unwrap(),
        ],
        t.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    println!("no sbatch: exit {:?}, {err}", o.status.code());
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(err.contains("sbatch not found on PATH"), "{err}");
    assert!(!job.exists(), "{} was written", job.display());
}

#[test]
fn submit_sbatch_refusal_exits_2_and_leaves_nothing() {
    let t = tempfile::tempdir().unwrap();
    let f = tiny_sweep(t.path());
    let (fake, log) = fake_scheduler(t.path());
    let path = format!("{}:/usr/bin:/bin", fake.display());
    let job = t.path().join("job");
    let args = [
        f.to_str().unwrap(),
        "--shards",
        "2",
        "--out",
        job.to_str().unwrap(),
    ];

    // the array refused: nothing submitted, nothing to cancel
    let o = submit_with(&path, &log, "array", &args, t.path());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    println!("array refused: exit {:?}, {err}", o.status.code());
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(err.contains("invalid partition specified: nope"), "{err}");
    assert!(err.contains("nothing was submitted"), "{err}");
    assert!(!job.exists());
    assert!(!read(&log).contains("scancel"), "{}", read(&log));

    // the merge job refused: the held array is cancelled, and the message says so
    std::fs::remove_file(&log).unwrap();
    let o = submit_with(&path, &log, "merge", &args, t.path());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    println!("merge refused: exit {:?}, {err}", o.status.code());
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(err.contains("Invalid qos specification"), "{err}");
    assert!(err.contains("job 101 was cancelled"), "{err}");
    assert!(!job.exists());
    let calls = read(&log);
    println!("scheduler calls:\n{calls}");
    let lines: Vec<&str> = calls.lines().collect();
    assert!(
        lines[0].starts_with("sbatch --parsable --hold ")
            && lines[0].ends_with("/job/array.sbatch"),
        "{calls}"
    );
    assert!(
        lines[1].starts_with("sbatch --parsable --dependency=afterok:101 "),
        "{calls}"
    );
    assert_eq!(lines[2], "scancel 101", "{calls}");
    assert!(
        !calls.contains("scontrol release"),
        "a refused merge must not release the array: {calls}"
    );

    // accepted: held array, merge after it, then the release; ids printed, submit.json written
    std::fs::remove_file(&log).unwrap();
    let out = ok(
        &submit_with(&path, &log, "", &args, t.path()),
        "fake submit",
    );
    assert!(out.contains("array_job=101\nmerge_job=102\n"), "{out}");
    assert!(out.contains("squeue -j 101,102"), "{out}");
    let calls = read(&log);
    assert!(calls.ends_with("scontrol release 101\n"), "{calls}");
    let sub: serde_json::Value = serde_json::from_str(&read(job.join("submit.json"))).unwrap();
    assert_eq!(sub["array_job"], "101");
    assert_eq!(sub["merge_job"], "102");
    assert_eq!(sub["shards"], 2);
    let script = read(job.join("array.sbatch"));
    let exe = std::fs::canonicalize(env!("CARGO_BIN_EXE_rotorsweep")).unwrap();
    assert!(
        script.contains(&format!("exec {} sweep ", exe.display())),
        "array.sbatch must call the binary that ran submit, {}:\n{script}",
        exe.display()
    );
    assert!(script.contains("#SBATCH --array=0-1\n"), "{script}");

    // a second submit into the same folder is refused
    let o = submit_with(&path, &log, "", &args, t.path());
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not empty"));
}

#[test]
fn submit_bad_flags_exit_2_naming_the_flag() {
    let t = tempfile::tempdir().unwrap();
    let f = tiny_sweep(t.path());
    let (fake, log) = fake_scheduler(t.path());
    let path = format!("{}:/usr/bin:/bin", fake.display());
    let job = t.path().join("job");
    let (fs, js) = (f.to_str().unwrap(), job.to_str().unwrap());
    let cases: &[(&[&str], &str)] = &[
        (
            &["--shards", "0"],
            "--shards 0: must be between 1 and the sweep's 2 cases",
        ),
        (
            &["--shards", "3"],
            "--shards 3: must be between 1 and the sweep's 2 cases",
        ),
        (&["--shards", "2", "--backend", "auto"], "--backend auto"),
        (
            &["--shards", "2", "--backend", "cpu", "--gpus-per-task", "1"],
            "--gpus-per-task with --backend cpu",
        ),
        (
            &["--shards", "2", "--sbatch-arg", "--array=0-9"],
            "--array is not allowed here",
        ),
        (&["--shards", "2", "--time", "2h"], "--time 2h"),
        (&["--shards", "2", "--partition", "a b"], "--partition"),
    ];
    for (extra, want) in cases {
        let mut args = vec![fs, "--out", js];
        args.extend_from_slice(extra);
        let o = submit_with(&path, &log, "", &args, t.path());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{extra:?}: exit {:?}, {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", show(&o));
        assert!(err.contains(want), "{extra:?}: expected {want:?} in {err}");
        assert!(!job.exists(), "{extra:?} wrote {}", job.display());
    }
    // a refined sweep's shards own whole lines (docs/REFINE.md): 3 lines, 4 shards refused
    let refined = t.path().join("line.toml");
    std::fs::write(
        &refined,
        "name = \"line\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.02\n[[axis]]\nparam = \"d_as_per_m\"\nvalues = [60.0, 111.0, 160.0]\n[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 2000.0, stop = 24000.0, steps = 5 }\n[refine]\naxes = [\"p_a_per_m\"]\non = [\"outcome\"]\n",
    )
    .unwrap();
    let args = [refined.to_str().unwrap(), "--out", js, "--shards", "4"];
    let o = submit_with(&path, &log, "", &args, t.path());
    let err = String::from_utf8_lossy(&o.stderr);
    println!(
        "refined, --shards 4: exit {:?}, {}",
        o.status.code(),
        err.trim()
    );
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(err.contains("--shards 4: the sweep has 3 lines") && err.contains("use N <= 3"));
    assert!(!job.exists());
    assert!(
        !log.exists(),
        "a refused submit called the scheduler: {}",
        read(&log)
    );
}

#[test]
fn submit_dry_run_prints_both_scripts_and_writes_nothing() {
    let t = tempfile::tempdir().unwrap();
    let f = tiny_sweep(t.path());
    let job = t.path().join("job");
    let out = ok(
        &bin()
            .args(["submit", f.to_str().unwrap(), "--shards", "2", "--out"])
            .arg(&job)
            .args([
                "--dry-run",
                "--gpus-per-task",
                "1",
                "--time",
                "10:00",
                "--sbatch-arg=--account=phys",
            ])
            .env("PATH", "/nonexistent")
            .output()
            .unwrap(),
        "dry run",
    );
    assert!(!job.exists());
    for want in [
        "#SBATCH --array=0-1\n",
        "#SBATCH --gpus-per-task=1\n",
        "#SBATCH --time=10:00\n",
        "#SBATCH --account=phys\n",
        "--resume --backend gpu",
        "#SBATCH --kill-on-invalid-dep=yes\n",
        " merge \"${shards[@]}\" --out ",
        "sbatch --parsable --dependency=afterok:<array job> ",
    ] {
        assert!(out.contains(want), "dry run lacks {want:?}:\n{out}");
    }
}

#[test]
fn status_of_a_folder_that_is_no_job_folder_exits_2() {
    let t = tempfile::tempdir().unwrap();
    let o = bin().arg("status").arg(t.path()).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", show(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("submit.json"));
}

// ---------------------------------------------------------------- the real cluster

/// Whether a Slurm controller answers with a usable node; under CI, a panic when not.
fn cluster_up() -> bool {
    let state = Command::new("sinfo")
        .args(["-h", "-o", "%T"])
        .output()
        .map_err(|e| format!("sinfo: {e}"))
        .and_then(|o| {
            let s = String::from_utf8_lossy(&o.stdout).trim().to_string();
            if o.status.success() && ["idle", "mixed", "allocated"].contains(&s.as_str()) {
                Ok(s)
            } else {
                Err(format!(
                    "sinfo: {} (state {s:?}) {}",
                    o.status,
                    String::from_utf8_lossy(&o.stderr).trim()
                ))
            }
        });
    match state {
        Ok(_) => true,
        Err(why) if std::env::var_os("CI").is_some() => {
            panic!(
                "CI is set but no Slurm cluster answers ({why}); .ci/run starts one with scripts/slurm-local.sh up"
            )
        }
        Err(why) => {
            // Straight to stderr, past the test harness's capture, so the skip is seen.
            use std::io::Write;
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED tests/slurm.rs real-cluster test: no Slurm cluster ({why}); start one with `sudo scripts/slurm-local.sh up`"
            );
            false
        }
    }
}

fn tool(program: &str, args: &[&str]) -> String {
    let o = Command::new(program).args(args).output().unwrap();
    ok(&o, &format!("{program} {}", args.join(" ")))
}

/// Polls `squeue -h -j ID` every 0.5 s until the job has left the queue.
fn wait_gone(id: &str, limit: Duration, job_dir: &Path) {
    let t0 = Instant::now();
    loop {
        let q = tool("squeue", &["-h", "-j", id]);
        if q.trim().is_empty() {
            println!(
                "job {id} left the queue after {:.1} s",
                t0.elapsed().as_secs_f64()
            );
            return;
        }
        if t0.elapsed() > limit {
            let _ = Command::new("scancel").arg(id).status();
            let logs = std::fs::read_dir(job_dir.join("logs"))
                .map(|it| {
                    it.flatten()
                        .map(|e| format!("{}:\n{}", e.path().display(), read(e.path())))
                        .collect::<Vec<_>>()
                        .join("\n")
                })
                .unwrap_or_default();
            panic!("job {id} still queued after {limit:?}:\n{q}\nlogs:\n{logs}");
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn scontrol_state(id: &str) -> String {
    let s = tool("scontrol", &["show", "job", id]);
    s.split_whitespace()
        .find_map(|w| w.strip_prefix("JobState="))
        .unwrap_or("?")
        .to_string()
}

fn kv<'a>(out: &'a str, key: &str) -> &'a str {
    out.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key}= in\n{out}"))
}

/// The merged folder equals the unsharded one: cases.csv and every map byte for byte,
/// summary.json except timing.
fn assert_same(reference: &Path, merged: &Path, what: &str) {
    let mut files = vec!["cases.csv".to_string()];
    for e in std::fs::read_dir(reference).unwrap().flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with("map_") {
            files.push(n);
        }
    }
    assert!(files.len() >= 2, "the reference wrote no map: {files:?}");
    for f in &files {
        let (a, b) = (
            std::fs::read(reference.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap_or_default(),
        );
        println!(
            "{what}: {f}: merged {} bytes, unsharded {} bytes, identical: {}",
            b.len(),
            a.len(),
            a == b
        );
        assert!(a == b, "{what}: {f} differs from the unsharded run");
    }
    let (a, b) = (summary_sans_timing(reference), summary_sans_timing(merged));
    assert_eq!(b, a, "{what}: summary.json (less timing) differs");
}

#[test]
fn submit_on_a_real_slurm_equals_the_unsharded_run_also_after_a_cancelled_task() {
    if !cluster_up() {
        return;
    }
    let t0 = Instant::now();
    let t = tempfile::tempdir().unwrap();
    let sweep = t.path().join("slurm_e2e.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let sweep = std::fs::canonicalize(&sweep).unwrap();
    // What each array task runs, unsharded: same file path, backend and thread count (1 CPU
    // per task), since summary.json records them.
    let reference = t.path().join("unsharded");
    ok(
        &bin()
            .arg("sweep")
            .arg(&sweep)
            .args(["--backend", "cpu", "--threads", "1", "--quiet", "--out"])
            .arg(&reference)
            .output()
            .unwrap(),
        "unsharded sweep",
    );
    println!("unsharded run: {:.1} s", t0.elapsed().as_secs_f64());

    let submit = |job: &Path| {
        let out = ok(
            &bin()
                .arg("submit")
                .arg(&sweep)
                .args([
                    "--shards",
                    "4",
                    "--cpus-per-task",
                    "1",
                    "--chunk",
                    "1",
                    "--time",
                    "5",
                    "--out",
                ])
                .arg(job)
                .output()
                .unwrap(),
            "submit",
        );
        println!("{out}");
        (
            kv(&out, "array_job").to_string(),
            kv(&out, "merge_job").to_string(),
        )
    };
    let status = |job: &Path| ok(&bin().arg("status").arg(job).output().unwrap(), "status");
    let limit = Duration::from_secs(120);

    // 1. submit, wait for the merge job, compare
    let job1 = t.path().join("job1");
    let (array, merge) = submit(&job1);
    wait_gone(&merge, limit, &job1);
    assert_eq!(scontrol_state(&array), "COMPLETED", "array job {array}");
    assert_eq!(scontrol_state(&merge), "COMPLETED", "merge job {merge}");
    let st = status(&job1);
    println!("{st}");
    assert!(
        st.contains(
            "shards: 4 finished, 0 running, 0 missing, 0 other (of 4); cases done: 16 of 16"
        ),
        "{st}"
    );
    assert!(st.contains("merged: yes"), "{st}");
    assert_same(&reference, &job1.join("merged"), "4 array tasks");
    println!("run 1 done at {:.1} s", t0.elapsed().as_secs_f64());

    // 2. submit again, cancel task 3 once it has written a row, resubmit it as status says
    let job2 = t.path().join("job2");
    let (array, merge) = submit(&job2);
    let task = format!("{array}_3");
    let csv = job2.join("shards/3/cases.csv");
    let t1 = Instant::now();
    loop {
        let rows =
            std::fs::read_to_string(&csv).map_or(0, |s| s.matches('\n').count().saturating_sub(1));
        if rows >= 1 {
            assert!(
                !job2.join("shards/3/summary.json").exists(),
                "shard 3 finished before it could be cancelled"
            );
            tool("scancel", &[&task]);
            println!("cancelled task {task} with {rows} of 4 rows written");
            break;
        }
        assert!(t1.elapsed() < limit, "shard 3 wrote no row in {limit:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
    wait_gone(&array, limit, &job2);
    // --kill-on-invalid-dep: the merge job of a cancelled array is cancelled, not left pending
    wait_gone(&merge, Duration::from_secs(30), &job2);
    assert_eq!(
        scontrol_state(&merge),
        "CANCELLED",
        "merge job {merge} after a cancelled shard"
    );
    assert!(
        !job2.join("merged").exists(),
        "merged/ written although shard 3 was cancelled"
    );
    let p = rotorsweep::cluster::status::read(&job2).unwrap();
    let kept = p.shards[3].rows;
    let st = status(&job2);
    println!("{st}");
    assert!(
        st.contains("shards: 3 finished, 1 running, 0 missing, 0 other (of 4)"),
        "{st}"
    );
    assert!(
        (1..4).contains(&kept),
        "shard 3 keeps {kept} rows, expected 1..3"
    );

    // the commands status printed, with --parsable to read the new job id
    let lines: Vec<&str> = st
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("sbatch "))
        .collect();
    assert_eq!(lines.len(), 2, "{st}");
    assert!(lines[0].starts_with("sbatch --array=3 "), "{st}");
    let resubmit: Vec<&str> = lines[0].split_whitespace().skip(1).collect();
    let mut args = vec!["--parsable"];
    args.extend(&resubmit);
    let new_array = tool("sbatch", &args).trim().to_string();
    let dep = format!("--dependency=afterok:{new_array}");
    let merge_script = lines[1].split_whitespace().last().unwrap();
    let new_merge = tool("sbatch", &["--parsable", &dep, merge_script])
        .trim()
        .to_string();
    println!("resubmitted shard 3 as job {new_array}, merge job {new_merge}");
    wait_gone(&new_merge, limit, &job2);
    assert_eq!(
        scontrol_state(&new_merge),
        "COMPLETED",
        "merge job {new_merge}"
    );
    let s3: serde_json::Value =
        serde_json::from_str(&read(job2.join("shards/3/summary.json"))).unwrap();
    let ran = s3["timing"]["cases_run"].as_u64().unwrap();
    println!(
        "resumed shard 3 ran {ran} cases, kept {kept}: expected {} = 4 - {kept}",
        4 - kept
    );
    assert_eq!(
        ran,
        4 - kept,
        "the resubmitted task must resume, not start over"
    );
    assert_same(
        &reference,
        &job2.join("merged"),
        "cancelled and resubmitted",
    );
    println!("real-cluster test: {:.1} s", t0.elapsed().as_secs_f64());
}

/// A refined sweep through `submit` (fake scheduler): `submit.json` records the refinement's
/// identity, the shards run as the array tasks would (`sweep --shard K/N --resume` into
/// `shards/K`), `status` counts their rows as finished (not as case ranges, which a refined
/// shard does not have), and `merge` of the shards equals the unsharded run (docs/REFINE.md).
#[test]
fn submitted_refined_sweep_status_counts_its_shards_rows() {
    let t = tempfile::tempdir().unwrap();
    let (fake, log) = fake_scheduler(t.path());
    let path = format!("{}:/usr/bin:/bin", fake.display());
    let f = t.path().join("line.toml");
    std::fs::write(
        &f,
        "name = \"line\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.02\n[[axis]]\nparam = \"d_as_per_m\"\nvalues = [60.0, 111.0, 160.0]\n[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 2000.0, stop = 24000.0, steps = 5 }\n[refine]\naxes = [\"p_a_per_m\"]\non = [\"outcome\"]\nrel_tol = 1e-2\n",
    )
    .unwrap();
    let job = t.path().join("job");
    let (fs, js) = (f.to_str().unwrap(), job.to_str().unwrap());
    ok(
        &submit_with(
            &path,
            &log,
            "",
            &[fs, "--shards", "2", "--out", js],
            t.path(),
        ),
        "submit of a refined sweep",
    );
    let sub: serde_json::Value = serde_json::from_str(&read(job.join("submit.json"))).unwrap();
    assert_eq!(sub["refined"], serde_json::Value::Bool(true), "{sub}");
    // shard 0 finished, shard 1 not started
    let shard = |k: &str| job.join("shards").join(k);
    let run = |args: &[&str]| bin().args(args).current_dir(t.path()).output().unwrap();
    let s0 = shard("0");
    ok(
        &run(&[
            "sweep",
            fs,
            "--shard",
            "0/2",
            "--resume",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            s0.to_str().unwrap(),
        ]),
        "shard 0",
    );
    let status = ok(&run(&["status", js]), "status, one shard finished");
    println!("{status}");
    let rows0 = read(s0.join("cases.csv")).lines().count() - 1;
    assert!(
        status.contains(&format!("shard 0: finished {rows0} cases")),
        "{status}"
    );
    assert!(
        status.contains("1 finished, 0 running, 1 missing, 0 other"),
        "{status}"
    );
    let s1 = shard("1");
    ok(
        &run(&[
            "sweep",
            fs,
            "--shard",
            "1/2",
            "--resume",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            s1.to_str().unwrap(),
        ]),
        "shard 1",
    );
    let status = ok(&run(&["status", js]), "status, both finished");
    println!("{status}");
    let rows1 = read(s1.join("cases.csv")).lines().count() - 1;
    assert!(
        status.contains("2 finished, 0 running, 0 missing, 0 other"),
        "{status}"
    );
    assert!(
        status.contains(&format!("cases done: {} of at most", rows0 + rows1)),
        "{status}"
    );
    // a shard folder in the wrong place (shard 1's rows as shard 0) is not counted
    let swapped = t.path().join("swapped");
    std::fs::rename(&s0, &swapped).unwrap();
    copy_dir(&s1, &s0, &[]);
    let status = ok(&run(&["status", js]), "status, shard 1 in place of 0");
    println!("{status}");
    assert!(
        status.contains("shard 0: other") && status.contains("holds shard 1/2, this is shard 0/2"),
        "{status}"
    );
    std::fs::remove_dir_all(&s0).unwrap();
    std::fs::rename(&swapped, &s0).unwrap();
    // the merge job's command, and the unsharded run
    let merged = job.join("merged");
    ok(
        &run(&[
            "merge",
            s0.to_str().unwrap(),
            s1.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ]),
        "merge",
    );
    let full = t.path().join("full");
    ok(
        &run(&[
            "sweep",
            fs,
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            full.to_str().unwrap(),
        ]),
        "unsharded",
    );
    assert_eq!(read(merged.join("cases.csv")), read(full.join("cases.csv")));
    assert_eq!(
        read(merged.join("boundary_p_a_per_m.csv")),
        read(full.join("boundary_p_a_per_m.csv"))
    );
}

//! Issue 22: no run fails on an adapter's loop limit (lavapipe leaves every loop of an
//! invocation after about 65535 iterations, counted over the 8 lanes it runs together). A
//! slice cut short is rerun from the state saved at its check with half the steps per
//! dispatch, so the results are bitwise those of an uncut run (`--k-steps 1`); the settling
//! scan and `simulate --backend gpu` the same. Also: `--backend auto` passes over a software
//! adapter for the faster CPU path and says so; `--k-steps` is bounded; no GPU context prints
//! `error: XDG_RUNTIME_DIR ...` without that variable. Runs on lavapipe (or a real GPU); with
//! `CI` set a missing adapter fails the tests, without it they say so and skip.

mod common;
use common::{bin, err as stderr};

use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
use rotorsweep::gpu::{GpuContext, Precision, ensemble};
use std::path::Path;
use std::process::Command;

/// Four cases of the 300 N JA map of issue 22 (129 x 129 over P 4000-24000, D 20-200, t_end
/// 0.25 s, dt 2e-5: P index 16, D indices 108-111). Each alone fits lavapipe's loop limit at
/// its default 32 steps per dispatch; the four together in one group of 8 lanes do not (the
/// lanes run in lockstep, so the group iterates as often as its slowest lane's Newton solves
/// in every step): at 48f10ad `sweep --backend gpu` of them failed with "4 case(s) were cut
/// short by llvmpipe (LLVM 15.0.6, 256 bits)'s loop limit with 32 steps per dispatch".
const HARD: &str = r#"
name = "hard_300n"
description = "P 6500, D 171.875-176.09375 of the 129 x 129 JA map at 300 N"
scenario = "step"
combine = "grid"

[base]
material = "ja"
force_n = 300.0
t_end_s = 0.25
dt_s = 2e-5

[[axis]]
param = "p_a_per_m"
values = [6500.0]

[[axis]]
param = "d_as_per_m"
values = [171.875, 173.28125, 174.6875, 176.09375]
"#;

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&common::read(dir.join("summary.json"))).unwrap()
}

/// The adapter the tests run on, or `None` (skip) without one and without `CI`.
fn adapter() -> Option<GpuContext> {
    common::gpu_context(false)
}

/// (b) The hard cases on the GPU at the adapter's default steps per dispatch and at 100000
/// (the largest allowed; beyond the limit for any case on lavapipe) give a `cases.csv`
/// byte-identical to `--k-steps 1` (no slice can be cut there); on a software adapter the
/// summary reports the reruns and the smaller size that ran, and stderr says so.
#[test]
fn cut_slices_are_rerun_and_results_equal_one_step_dispatches() {
    let Some(ctx) = adapter() else { return };
    let software = ctx.summary.device_type == "Cpu";
    drop(ctx);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("hard.toml"), HARD).unwrap();
    let runs: [(&str, &[&str]); 3] = [
        ("k1", &["--k-steps", "1"]),
        ("default", &[]),
        ("k100000", &["--k-steps", "100000"]),
    ];
    let mut reference = None;
    for (name, flags) in runs {
        let mut args = vec!["sweep", "hard.toml", "--backend", "gpu", "--out", name];
        args.extend_from_slice(flags);
        args.push("--quiet");
        let o = common::rotorsweep_in(&args, d);
        common::ok(&o, name);
        let csv = common::read(d.join(name).join("cases.csv"));
        let s = summary(&d.join(name));
        let t = &s["timing"];
        println!(
            "{name}: gpu_k_steps {}, gpu_slices_run {}, gpu_slices_rerun {}, gpu_slices_planned {}; stderr {:?}",
            t["gpu_k_steps"],
            t["gpu_slices_run"],
            t["gpu_slices_rerun"],
            t["gpu_slices_planned"],
            stderr(&o)
        );
        assert_eq!(s["backend_choice"], "--backend gpu", "{name}");
        let Some(r) = &reference else {
            assert_eq!(t["gpu_k_steps"], 1, "k1");
            assert_eq!(
                t["gpu_slices_rerun"], 0,
                "k1: one step never exceeds the limit"
            );
            assert_eq!(csv.lines().count(), 5, "k1: a header and 4 rows");
            reference = Some(csv);
            continue;
        };
        assert!(
            &csv == r,
            "{name}: cases.csv differs from --k-steps 1\n{csv}\nvs\n{r}"
        );
        if software {
            let asked = if name == "default" { 32 } else { 100_000 };
            let k = t["gpu_k_steps"].as_u64().unwrap();
            assert!(k < asked, "{name}: ran at {k}, not below {asked}");
            assert!(t["gpu_slices_rerun"].as_u64().unwrap() > 0, "{name}");
            let notice = format!("loop limit at {asked} steps per dispatch; rerun");
            assert!(stderr(&o).contains(&notice), "{name}: {}", stderr(&o));
        }
    }
}

/// (c) The settling scan: with more history steps per dispatch than lavapipe's limit
/// (131072, beyond its 65535), a scan of a 70,000-step history is cut short and rerun with
/// half as many until it fits; every field of the results equals the run at the default
/// 16384, and the context keeps the size that ran.
#[test]
fn settling_scan_cut_short_is_rerun_with_the_same_results() {
    let Some(ctx) = adapter() else { return };
    let mut cases = Vec::new();
    for (material, d) in [(MaterialKind::Linear, 111.0), (MaterialKind::Ja, 60.0)] {
        let mut c = CaseParams::new(Scenario::Step);
        c.material = material;
        c.d_as_per_m = d;
        c.t_end_s = Some(0.7);
        cases.push(c.resolve().expect("a valid case"));
    }
    let k = ctx.default_k_steps();
    let uncut = ensemble::run(&ctx, &cases, Precision::F32, k, None).expect("gpu run");
    assert_eq!(uncut.sizing.settle_reruns, 0);
    let asked = 1u32 << 17;
    ctx.loop_fit
        .settle
        .store(asked, std::sync::atomic::Ordering::Relaxed);
    let rerun = ensemble::run(&ctx, &cases, Precision::F32, k, None).expect("gpu run");
    let kept = ctx.loop_fit.settle_k();
    println!(
        "history {} steps; scans rerun {}, settling-scan steps per dispatch {asked} -> {kept}; last_exceed_step {:?}",
        cases[0].n_steps,
        rerun.sizing.settle_reruns,
        rerun
            .raw
            .iter()
            .map(|r| r.last_exceed_step)
            .collect::<Vec<_>>()
    );
    for (a, b) in uncut.raw.iter().zip(&rerun.raw) {
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
    }
    assert!(
        uncut.raw.iter().any(|r| r.last_exceed_step > 0),
        "the cases settle: the scan has work"
    );
    if ctx.summary.device_type == "Cpu" {
        assert!(rerun.sizing.settle_reruns >= 1, "131072 is cut");
        assert!(kept <= 1 << 16, "ran at {kept}");
        assert_eq!(
            kept,
            asked >> rerun.sizing.settle_reruns,
            "halved once a rerun"
        );
    }
}

/// (c) `simulate --backend gpu` of a hard case at `--k-steps 100000`: its trace and metrics
/// equal those at `--k-steps 1` byte for byte (but `wall_s`); on a software adapter stderr
/// says that slices were rerun.
#[test]
fn simulate_gpu_cut_short_is_rerun_trace_included() {
    let Some(ctx) = adapter() else { return };
    let software = ctx.summary.device_type == "Cpu";
    drop(ctx);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut outs = Vec::new();
    for k in ["1", "100000"] {
        let file = format!("trace_k{k}.csv");
        let args = [
            "simulate",
            "--backend",
            "gpu",
            "--p",
            "6500",
            "--d",
            "173.28125",
            "--force",
            "300",
            "--t-end",
            "0.25",
            "--dt",
            "2e-5",
            "--every",
            "5",
            "--k-steps",
            k,
            "--out",
            file.as_str(),
        ];
        let o = common::rotorsweep_in(&args, d);
        common::ok(&o, &format!("simulate --k-steps {k}"));
        let metrics: String = String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| !l.starts_with("wall_s="))
            .map(|l| format!("{l}\n"))
            .collect();
        let trace = common::read(d.join(&file));
        println!(
            "--k-steps {k}: {} trace rows, stderr {:?}",
            trace.lines().count() - 1,
            stderr(&o)
        );
        if software && k != "1" {
            assert!(
                stderr(&o).contains("loop limit at 100000 steps per dispatch; rerun"),
                "{}",
                stderr(&o)
            );
        }
        outs.push((metrics, trace));
    }
    assert_eq!(
        outs[0].1.lines().count(),
        2501,
        "a header and 12500 / 5 rows"
    );
    assert!(
        outs[0].0 == outs[1].0,
        "metrics differ:\n{}\nvs\n{}",
        outs[0].0,
        outs[1].0
    );
    assert!(outs[0].1 == outs[1].1, "the traces differ");
}

/// (d) `--backend auto` (sweep's default) records what it chose and why in `summary.json`
/// `backend_choice` and says it on stderr: on a software adapter (lavapipe) the CPU, unless a
/// GPU-only flag asks for the GPU; `--backend cpu` is recorded as such.
#[test]
fn auto_says_what_it_chose_and_why() {
    let Some(ctx) = adapter() else { return };
    let (software, name) = (ctx.summary.device_type == "Cpu", ctx.summary.name.clone());
    drop(ctx);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("hard.toml"), HARD.replace("0.25", "0.02")).unwrap();
    let run = |out: &str, flags: &[&str]| {
        let mut args = vec!["sweep", "hard.toml", "--out", out];
        args.extend_from_slice(flags);
        let o = bin().args(&args).current_dir(d).output().unwrap();
        common::ok(&o, out);
        let s = summary(&d.join(out));
        let choice = s["backend_choice"].as_str().unwrap().to_string();
        println!("{out}: backend {}, choice {choice:?}", s["backend"]);
        (s, choice, stderr(&o))
    };
    let (s, choice, err) = run("auto", &[]);
    assert!(choice.starts_with("auto: "), "{choice}");
    assert!(
        err.contains(&format!("notice: --backend {choice}")),
        "{err}"
    );
    if software {
        assert_eq!(s["backend"], "cpu");
        assert!(
            choice.contains(&name) && choice.contains("software adapter"),
            "{choice}"
        );
        let (s, choice, _) = run("auto_k", &["--k-steps", "16", "--quiet"]);
        assert_eq!(s["backend"], "gpu");
        assert!(
            choice.contains("because --k-steps asks for the GPU path"),
            "{choice}"
        );
    } else {
        assert_eq!(s["backend"], "gpu");
        assert!(choice.contains("hardware adapter"), "{choice}");
    }
    let (s, choice, err) = run("cpu", &["--backend", "cpu", "--quiet"]);
    assert_eq!(
        (s["backend"].as_str(), choice.as_str()),
        (Some("cpu"), "--backend cpu")
    );
    assert!(!err.contains("notice"), "{err}");
}

/// `--k-steps` beyond its documented maximum (100000) is refused before any folder is made,
/// exit 2, naming the flag and the range (4294967295 made a header-only folder and exited 1).
#[test]
fn k_steps_beyond_the_maximum_is_refused_first() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("hard.toml"), HARD).unwrap();
    for k in ["4294967295", "100001", "0"] {
        let o = common::rotorsweep_in(
            &[
                "sweep",
                "hard.toml",
                "--backend",
                "gpu",
                "--k-steps",
                k,
                "--out",
                "o",
            ],
            d,
        );
        let err = stderr(&o);
        println!("--k-steps {k}: exit {:?}, {err:?}", o.status.code());
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&format!("--k-steps {k}: must be 1 to 100000")),
            "{err}"
        );
        assert!(!d.join("o").exists(), "--k-steps {k}: a folder was made");
    }
}

/// Issue 22 item 6: GPU contexts created in a process without `XDG_RUNTIME_DIR` (as the tests
/// create theirs) print no `XDG_RUNTIME_DIR` line. This test runs itself again as a child
/// without the variable; the child opens three contexts.
#[test]
fn gpu_contexts_print_no_xdg_line_without_the_variable() {
    if std::env::var_os("ROTORSWEEP_XDG_CHILD").is_some() {
        for _ in 0..3 {
            let ctx = adapter();
            if std::env::var_os("CI").is_some() {
                assert!(ctx.is_some());
            }
        }
        return;
    }
    let o = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "gpu_contexts_print_no_xdg_line_without_the_variable",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env("ROTORSWEEP_XDG_CHILD", "1")
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), stderr(&o));
    println!("child stdout: {out}\nchild stderr: {err}");
    assert!(o.status.success(), "the child failed: {err}");
    assert!(out.contains("1 passed"), "the child ran no test: {out}");
    assert!(
        !err.contains("XDG_RUNTIME_DIR") && !out.contains("XDG_RUNTIME_DIR"),
        "{err}"
    );
}

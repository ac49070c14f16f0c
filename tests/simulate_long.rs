//! Issue 22 item 7: a long single case (`simulate --t-end 20000 --dt 1e-5`, 2e9 steps) ran
//! with no sign of life and Ctrl-C killed it with whatever it had written. Now: a progress bar
//! on stderr when it is a terminal and the case has run a second; Ctrl-C (SIGINT) ends it
//! with `interrupted: simulate stopped at step N of M ...; nothing written`, exit 130 (as a
//! sweep does), and no `--out` file, temporary or final. CPU and GPU paths.

mod common;
use common::{names, spawn_in};

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Waits until `ready()` or `limit`, then sends SIGINT; returns (exit code, stderr).
fn interrupt(mut child: Child, ready: &dyn Fn() -> bool, limit: Duration) -> (Option<i32>, String) {
    let t = Instant::now();
    while !ready() && t.elapsed() < limit {
        if let Ok(Some(s)) = child.try_wait() {
            panic!("ended before the signal: {s:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child.id() as libc::pid_t;
    // SAFETY: signals our own child, which is still running (not yet waited for).
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let sent = Instant::now();
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    println!(
        "SIGINT after {:.2} s, ended {:.3} s later: exit {:?}: {}",
        sent.duration_since(t).as_secs_f64(),
        sent.elapsed().as_secs_f64(),
        o.status.code(),
        e.trim()
    );
    assert!(
        sent.elapsed() < Duration::from_secs(5),
        "took {:?} to stop",
        sent.elapsed()
    );
    (o.status.code(), e)
}

/// 2e8 steps (about 10 minutes on one core): stopped by SIGINT while its trace is being
/// written, and again without a trace file.
#[test]
fn ctrl_c_ends_a_long_cpu_simulate_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let long = [
        "simulate",
        "--scenario",
        "unbalance",
        "--t-end",
        "2000",
        "--dt",
        "1e-5",
    ];
    let mut a = long.to_vec();
    a.extend(["--out", "trace.csv", "--every", "1"]);
    let child = spawn_in(&a, d, Stdio::piped());
    // the temporary trace file appears when the steps start; let it grow a while
    let tmp_grown = || {
        std::fs::read_dir(d).unwrap().any(|e| {
            let e = e.unwrap();
            e.file_name().to_string_lossy().contains(".tmp-")
                && e.metadata().unwrap().len() > 100_000
        })
    };
    let (code, e) = interrupt(child, &tmp_grown, Duration::from_secs(20));
    assert_eq!(code, Some(130), "{e}");
    assert!(
        e.contains("interrupted: simulate stopped at step ")
            && e.contains(" of 200000000 (t = ")
            && e.contains("nothing written"),
        "{e}"
    );
    assert_eq!(names(d), Vec::<String>::new(), "left behind");
    let child = spawn_in(&long, d, Stdio::piped());
    let t = Instant::now();
    let (code, e) = interrupt(
        child,
        &|| t.elapsed() > Duration::from_millis(800),
        Duration::from_secs(5),
    );
    assert_eq!(code, Some(130), "{e}");
    assert!(e.contains("interrupted: simulate stopped at step "), "{e}");
    assert_eq!(names(d), Vec::<String>::new(), "left behind");
}

/// The GPU path (lavapipe in CI): the kernel runs to its end unasked, so the signal ends the
/// process: exit 130, the message, no trace file.
#[test]
fn ctrl_c_ends_a_long_gpu_simulate_cleanly() {
    if common::gpu_context(false).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = [
        "simulate",
        "--backend",
        "gpu",
        "--scenario",
        "unbalance",
        "--t-end",
        "2000",
        "--dt",
        "1e-5",
        "--out",
        "trace.csv",
        "--every",
        "1000",
    ];
    let child = spawn_in(&a, d, Stdio::piped());
    let t = Instant::now();
    let (code, e) = interrupt(
        child,
        &|| t.elapsed() > Duration::from_secs(3),
        Duration::from_secs(5),
    );
    assert_eq!(code, Some(130), "{e}");
    assert!(
        e.contains("interrupted: simulate stopped") && e.contains("nothing written"),
        "{e}"
    );
    assert_eq!(names(d), Vec::<String>::new(), "left behind");
}

/// On a terminal (a pseudo-terminal from `script`), a case that runs over a second shows a
/// bar of steps with rate and ETA; a short one shows none; and the metrics are those of a run
/// without a terminal, byte for byte apart from `wall_s` (the bar only watches).
#[test]
fn a_long_case_shows_progress_on_a_terminal_only() {
    if Command::new("script").arg("--version").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set and `script` (util-linux) is missing"
        );
        eprintln!("SKIPPED: no `script` to make a pseudo-terminal");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = env!("CARGO_BIN_EXE_rotorsweep");
    let on_tty = |args: &str| {
        let o = Command::new("script")
            .args(["-qec", &format!("{bin} {args}"), "/dev/null"])
            .current_dir(d)
            .env("COLUMNS", "150")
            .stdin(Stdio::null())
            .output()
            .unwrap();
        assert!(o.status.success(), "{args}: {o:?}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    // 2.4e6 steps: about 4 s on a quiet 2-core machine, well past the bar's 1 s delay (8 s of
    // simulated time, 1.3 s, was too close to it)
    let long = "simulate --scenario unbalance --t-end 24 --dt 1e-5";
    let t = Instant::now();
    let shown = on_tty(long);
    let took = t.elapsed().as_secs_f64();
    let bar_lines = shown
        .lines()
        .filter(|l| l.contains("/2400000 steps"))
        .count();
    println!("{long}: {took:.1} s on a terminal, bar text seen {bar_lines} times");
    assert!(
        took > 1.5,
        "the case ran only {took} s: too short to show the bar"
    );
    assert!(
        shown.contains("/2400000 steps") && shown.contains("ETA"),
        "{shown}"
    );
    let short = on_tty("simulate --t-end 0.02");
    assert!(!short.contains(" steps "), "{short}");
    // the same metrics without a terminal
    let plain = Command::new(bin)
        .args(long.split(' '))
        .current_dir(d)
        .output()
        .unwrap();
    let plain = String::from_utf8_lossy(&plain.stdout).into_owned();
    let lines: Vec<&str> = plain
        .lines()
        .filter(|l| l.contains('=') && !l.starts_with("wall_s="))
        .collect();
    assert!(lines.len() > 10, "{plain}");
    for l in lines {
        assert!(shown.contains(l), "the terminal run lacks {l:?}: {shown}");
    }
}

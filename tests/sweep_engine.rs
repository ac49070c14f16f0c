//! The sweep engine run as a user would: the real binary in a temporary folder. Checks that
//! results never depend on threads, chunk size, shards or a kill-and-resume; that a sweep case
//! equals `simulate` with the same flags; and that touchdown and divergence are outcomes.

mod common;

use common::{
    MIXED, bin, data_rows, ok, read, rotorsweep_in as rotorsweep, rows, summary_sans_timing,
};
use std::path::PathBuf;
use std::process::Stdio;

const GRID: &str = r#"
name = "det"
scenario = "step"
combine = "grid"
maps = [["p_a_per_m", "d_as_per_m"]]
[base]
t_end_s = 0.05
[[axis]]
param = "p_a_per_m"
values = [3000.0, 12039.0, 24000.0]
[[axis]]
param = "material"
values = ["ja", "linear"]
[[axis]]
param = "d_as_per_m"
values = [60.0, 150.0]
"#;

/// cases.csv, the map and summary.json (less timing) are byte-identical for --threads 1 and 2,
/// for different chunk sizes, and for 3 shards merged (given in any order); the map reduces
/// the material axis by worst case; the grid runs its last axis fastest.
#[test]
fn threads_chunks_and_merged_shards_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("det.toml"), GRID).unwrap();
    let q = "--quiet";
    ok(
        &rotorsweep(
            &[
                "sweep",
                "det.toml",
                "--out",
                "a",
                "--threads",
                "1",
                "--chunk",
                "5",
                q,
            ],
            d,
        ),
        "threads 1",
    );
    ok(
        &rotorsweep(
            &[
                "sweep",
                "det.toml",
                "--out",
                "b",
                "--threads",
                "2",
                "--chunk",
                "2",
                q,
            ],
            d,
        ),
        "threads 2",
    );
    for k in 0..3 {
        let shard = format!("{k}/3");
        let out = format!("s{k}");
        ok(
            &rotorsweep(
                &[
                    "sweep",
                    "det.toml",
                    "--out",
                    &out,
                    "--shard",
                    &shard,
                    "--threads",
                    "2",
                    "--chunk",
                    "3",
                    q,
                ],
                d,
            ),
            &shard,
        );
        assert!(
            !d.join(&out).join("map_p_a_per_m__d_as_per_m.csv").exists(),
            "a shard writes no partial map"
        );
    }
    ok(
        &rotorsweep(&["merge", "s2", "s0", "s1", "--out", "m"], d),
        "merge",
    );

    let a = read(d.join("a/cases.csv"));
    let n_rows = a.lines().count() - 1;
    println!("cases.csv: {n_rows} rows (expected 12)");
    assert_eq!(n_rows, 12);
    for other in ["b", "m"] {
        assert_eq!(
            a,
            read(d.join(other).join("cases.csv")),
            "cases.csv of a and {other} differ"
        );
        assert_eq!(
            read(d.join("a/map_p_a_per_m__d_as_per_m.csv")),
            read(d.join(other).join("map_p_a_per_m__d_as_per_m.csv")),
            "map of a and {other} differ"
        );
    }
    assert_eq!(
        summary_sans_timing(&d.join("b")),
        summary_sans_timing(&d.join("m")),
        "summary of b and merged"
    );

    // Grid order: last axis (D) fastest, then material, then P.
    let r = rows(&a);
    let order: Vec<(String, String, String)> = r
        .iter()
        .take(4)
        .map(|x| {
            (
                x["p_a_per_m"].clone(),
                x["material"].clone(),
                x["d_as_per_m"].clone(),
            )
        })
        .collect();
    println!("first cases: {order:?}");
    assert_eq!(order[1], ("3000.0".into(), "ja".into(), "150.0".into()));
    assert_eq!(order[2], ("3000.0".into(), "linear".into(), "60.0".into()));

    // Worst-case reduction over material: rank, then peak displacement.
    let rank = |o: &str| {
        ["stable", "unsettled", "diverged", "touchdown"]
            .iter()
            .position(|x| *x == o)
            .unwrap()
    };
    let peak = |x: &std::collections::HashMap<String, String>| {
        let a: f64 = x["peak_orbit_a_m"].parse().unwrap();
        let b: f64 = x["peak_orbit_b_m"].parse().unwrap();
        a.max(b)
    };
    let map = rows(&read(d.join("a/map_p_a_per_m__d_as_per_m.csv")));
    assert_eq!(map.len(), 6);
    let mut outcomes = std::collections::BTreeSet::new();
    for cell in &map {
        let cands: Vec<_> = r
            .iter()
            .filter(|x| {
                x["p_a_per_m"] == cell["p_a_per_m"] && x["d_as_per_m"] == cell["d_as_per_m"]
            })
            .collect();
        assert_eq!(cands.len(), 2);
        let worst = cands
            .iter()
            .max_by(|x, y| {
                (rank(&x["outcome"]), peak(x))
                    .partial_cmp(&(rank(&y["outcome"]), peak(y)))
                    .unwrap()
            })
            .unwrap();
        println!(
            "map cell P={} D={}: {} peak {} (cases: {} / {})",
            cell["p_a_per_m"],
            cell["d_as_per_m"],
            cell["outcome"],
            cell["peak_x_a_m"],
            cands[0]["outcome"],
            cands[1]["outcome"]
        );
        assert_eq!(cell["outcome"], worst["outcome"]);
        assert_eq!(cell["peak_x_a_m"], worst["peak_x_a_m"]);
        outcomes.insert(cell["outcome"].clone());
    }
    assert!(
        outcomes.len() >= 2,
        "the map should show more than one outcome: {outcomes:?}"
    );
    let s = summary_sans_timing(&d.join("a"));
    let c = &s["counts"];
    let total: u64 = ["stable", "unsettled", "diverged", "touchdown"]
        .iter()
        .map(|k| c[k].as_u64().unwrap())
        .sum();
    assert_eq!(total, 12, "counts {c}");
}

const LONG: &str = r#"
name = "long"
scenario = "step"
[base]
t_end_s = 0.05
[[axis]]
param = "p_a_per_m"
range = { start = 8000.0, stop = 24000.0, steps = 20 }
[[axis]]
param = "d_as_per_m"
range = { start = 40.0, stop = 200.0, steps = 16 }
"#;

/// A real sweep process killed mid-run leaves whole rows; a partial last line (as a kill
/// during a write leaves) is truncated; `--resume` finishes byte-identically to an
/// uninterrupted run. A changed sweep file refuses to resume (exit 2, "fingerprint"), and a
/// non-empty folder without --resume is refused (exit 2).
#[test]
fn resume_after_kill_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("long.toml"), LONG).unwrap();
    let total = 320;
    let mut child = bin()
        .args([
            "sweep",
            "long.toml",
            "--out",
            "k",
            "--threads",
            "1",
            "--chunk",
            "4",
            "--quiet",
            "--backend",
            "cpu",
        ])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let csv = d.join("k/cases.csv");
    let t0 = std::time::Instant::now();
    loop {
        let n = data_rows(&csv);
        if n >= 8 {
            break;
        }
        if let Some(st) = child.try_wait().unwrap() {
            panic!("the sweep finished ({st}) before it could be killed; rows {n}");
        }
        assert!(t0.elapsed().as_secs() < 60, "no rows after 60 s");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let left = data_rows(&csv);
    println!("killed with {left} of {total} rows written");
    assert!(left < total, "the run was not interrupted");
    assert!(
        !d.join("k/summary.json").exists(),
        "a killed run has no summary"
    );
    // A kill during a write leaves a partial line: simulate one.
    let mut f = std::fs::OpenOptions::new().append(true).open(&csv).unwrap();
    std::io::Write::write_all(&mut f, format!("{left},step,8000.0,4").as_bytes()).unwrap();
    drop(f);

    let o = rotorsweep(&["sweep", "long.toml", "--out", "k", "--quiet"], d);
    assert_eq!(o.status.code(), Some(2), "no --resume into a used folder");
    let msg = String::from_utf8_lossy(&o.stderr);
    println!("refusal: {msg}");
    assert!(msg.contains("--resume"));

    ok(
        &rotorsweep(
            &[
                "sweep",
                "long.toml",
                "--out",
                "k",
                "--resume",
                "--threads",
                "2",
                "--quiet",
            ],
            d,
        ),
        "resume",
    );
    ok(
        &rotorsweep(
            &[
                "sweep",
                "long.toml",
                "--out",
                "full",
                "--threads",
                "2",
                "--quiet",
            ],
            d,
        ),
        "uninterrupted",
    );
    let (a, b) = (read(d.join("k/cases.csv")), read(d.join("full/cases.csv")));
    println!(
        "resumed rows {} vs uninterrupted {}",
        a.lines().count() - 1,
        b.lines().count() - 1
    );
    assert_eq!(a.lines().count() - 1, total);
    assert!(
        a == b,
        "resumed cases.csv differs from the uninterrupted one"
    );
    assert_eq!(
        summary_sans_timing(&d.join("k")),
        summary_sans_timing(&d.join("full"))
    );

    std::fs::write(
        d.join("long.toml"),
        LONG.replace("t_end_s = 0.05", "t_end_s = 0.05\nforce_n = 120.0"),
    )
    .unwrap();
    let o = rotorsweep(
        &["sweep", "long.toml", "--out", "k", "--resume", "--quiet"],
        d,
    );
    let msg = String::from_utf8_lossy(&o.stderr);
    println!("changed file: exit {:?}: {msg}", o.status.code());
    assert_eq!(o.status.code(), Some(2));
    assert!(msg.contains("fingerprint mismatch"), "{msg}");
    assert_eq!(
        read(d.join("k/cases.csv")),
        b,
        "a refused resume leaves the folder as it was"
    );
}

/// One gains_map case (shard 517 of 1024 runs exactly case 517) equals `simulate` with the
/// same flags, metric for metric, as the same strings.
#[test]
fn gains_map_case_equals_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file: PathBuf = [env!("CARGO_MANIFEST_DIR"), "sweeps", "gains_map.toml"]
        .iter()
        .collect();
    let file = file.to_str().unwrap();
    ok(
        &rotorsweep(
            &[
                "sweep", file, "--shard", "517/1024", "--out", "one", "--quiet",
            ],
            d,
        ),
        "one case",
    );
    let r = rows(&read(d.join("one/cases.csv")));
    assert_eq!(r.len(), 1);
    let row = &r[0];
    assert_eq!(row["case_id"], "517");
    let o = rotorsweep(
        &[
            "simulate",
            "--scenario",
            "step",
            "--material",
            "ja",
            "--force",
            "100",
            "--p",
            &row["p_a_per_m"],
            "--d",
            &row["d_as_per_m"],
        ],
        d,
    );
    ok(&o, "simulate");
    let text = String::from_utf8_lossy(&o.stdout);
    let mut compared = 0;
    for line in text.lines() {
        let (k, v) = line.split_once('=').unwrap();
        if matches!(k, "wall_s" | "backend" | "precision" | "adapter") {
            continue;
        }
        println!("{k}: sweep {} simulate {v}", row[k]);
        assert_eq!(row[k], v, "{k}");
        compared += 1;
    }
    let step = rotorsweep::metrics::defined_in(rotorsweep::case::Scenario::Step).count();
    assert_eq!(
        compared,
        1 + step,
        "outcome and every metric a step case defines"
    );
}

/// Issue 30: `simulate --scenario unbalance` prints the metrics the metric table defines for
/// the unbalance scenario (`Defined`), every one of them, and not the step-only ones
/// (`settling_time_s`, `overshoot_ratio` and the Fig. 13 steady state `fig13_*`, NaN there).
#[test]
fn simulate_prints_only_the_scenarios_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(
        &["simulate", "--scenario", "unbalance", "--t-end", "0.05"],
        dir.path(),
    );
    ok(&o, "simulate unbalance");
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    let keys: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_once('=').map(|(k, _)| k))
        .collect();
    let want: Vec<&str> = rotorsweep::metrics::defined_in(rotorsweep::case::Scenario::Unbalance)
        .map(|m| m.name)
        .collect();
    for w in &want {
        assert!(keys.contains(w), "{w} missing");
    }
    for k in [
        "settling_time_s",
        "overshoot_ratio",
        "fig13_total_force_n",
        "fig13_residual_force_n",
        "fig13_current_force_n",
        "fig13_current_a",
        "fig13_peak_current_a",
    ] {
        assert!(!keys.contains(&k), "{k} printed: {keys:?}");
    }
    assert_eq!(
        keys.len(),
        1 + want.len() + 2,
        "outcome, the metrics, wall_s, backend"
    );
}

/// A batch mixing a stable case, an unsettled one (D too low), a touchdown (P = 100 A/m:
/// below the negative stiffness) and a divergence runs to the end and reports each outcome on
/// its own row. The divergence is MODEL.md §8's "more than 1 % of the solves failed": a
/// Jiles–Atherton rotor at the table's ends (a = k = 100 A/m, M_s = 1e7 A/m) whose loop is so
/// steep that alpha X >> 1 and no f64 load-line solve converges (the f32 kernel's looser
/// tolerance accepts them, so this is a CPU f64 case; the GPU tests make their divergence in
/// the kernel). It runs all 100 steps; the touchdown stops early.
#[test]
fn mixed_outcomes_are_reported_not_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("mixed.toml"), MIXED).unwrap();
    ok(
        &rotorsweep(&["sweep", "mixed.toml", "--out", "o", "--quiet"], d),
        "mixed",
    );
    let r = rows(&read(d.join("o/cases.csv")));
    let got: Vec<&str> = r.iter().map(|x| x["outcome"].as_str()).collect();
    println!("outcomes {got:?} (expected stable, unsettled, touchdown, diverged)");
    for x in &r {
        println!(
            "  case {}: steps {} of {}, peak_x_a_m {}, solve_failures {}",
            x["case_id"], x["steps"], x["n_steps"], x["peak_x_a_m"], x["solve_failures"]
        );
    }
    assert_eq!(got, ["stable", "unsettled", "touchdown", "diverged"]);
    let num =
        |x: &std::collections::HashMap<String, String>, k: &str| -> u64 { x[k].parse().unwrap() };
    assert!(
        num(&r[2], "steps") < num(&r[2], "n_steps"),
        "a touchdown stops early"
    );
    // one load-line solve per magnet (8) and step: more than 1 % of them failed
    let (fails, steps) = (num(&r[3], "solve_failures"), num(&r[3], "steps"));
    println!(
        "diverged case: {fails} failed solves of {} (bar: > 1 %)",
        8 * steps
    );
    assert!(
        steps > 0 && fails * 100 > 8 * steps,
        "{fails} of {}",
        8 * steps
    );
    for x in &r[..2] {
        assert_eq!(x["solve_failures"], "0");
    }
    let s = summary_sans_timing(&d.join("o"));
    println!("counts {}", s["counts"]);
    for k in ["stable", "unsettled", "touchdown", "diverged"] {
        assert_eq!(s["counts"][k], 1, "{k}");
    }
}

/// `--dry-run` prints the case count and case-steps (whole sweep and shard) and writes nothing.
#[test]
fn dry_run_counts_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("det.toml"), GRID).unwrap();
    let o = rotorsweep(&["sweep", "det.toml", "--dry-run", "--out", "x"], d);
    ok(&o, "dry run");
    let t = String::from_utf8_lossy(&o.stdout);
    println!("{t}");
    assert!(
        t.contains("cases=12\n") && t.contains("case_steps=60000\n"),
        "12 cases of 5000 steps"
    );
    let o = rotorsweep(&["sweep", "det.toml", "--dry-run", "--shard", "1/5"], d);
    let t = String::from_utf8_lossy(&o.stdout);
    println!("{t}");
    assert!(t.contains("cases=2\n") && t.contains("first_case=2\n") && t.contains("end_case=4\n"));
    assert!(
        !d.join("x").exists() && !d.join("results").exists(),
        "dry run wrote a folder"
    );
}

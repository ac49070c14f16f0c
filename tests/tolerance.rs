//! Tolerance studies (issue 12) run as a user would: the real binary in a temporary folder.
//! `[uncertain]` samples per design point with common random numbers, `design_id` /
//! `sample_id` / `feasible` columns, `designs.csv` (counts, Wilson intervals, quantiles),
//! corners, shards and merge, and bad `[uncertain]` / `[[constraint]]` tables refused with exit
//! code 2 before anything is written.

mod common;

use common::{ok, read, refused_writing_nothing, rotorsweep_in as rotorsweep, rows};
use std::collections::HashMap;

fn num(r: &HashMap<String, String>, k: &str) -> f64 {
    r[k].parse()
        .unwrap_or_else(|_| panic!("{k} = {:?} is not a number", r[k]))
}

const STUDY: &str = r#"
name = "tol"
[base]
t_end_s = 0.03
[[axis]]
param = "force_n"
values = [100.0, 300.0]
[[axis]]
param = "d_as_per_m"
values = [80.0, 111.0]
[uncertain]
method = "lhs"
samples = 6
seed = 11
i0_a = { dist = "uniform", rel = 0.1 }
g0_m = { dist = "normal", rel_sd = 0.05, truncate = 2 }
[[constraint]]
metric = "max_current_a"
max = 8.0
"#;

/// Every design point gets the same draws (common random numbers): sample s has the same
/// i0_a and g0_m in all four designs (their nominals are equal); design_id / sample_id follow
/// the case index; `feasible` follows the constraint and touchdown; designs.csv counts agree
/// with cases.csv; and 3 shards (splitting designs) merged give cases.csv and designs.csv byte
/// for byte as the unsharded run with 1 or 2 threads.
#[test]
fn common_random_numbers_designs_and_merged_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("tol.toml"), STUDY).unwrap();
    ok(
        &rotorsweep(&["sweep", "tol.toml", "--out", "all", "--quiet"], d),
        "whole",
    );
    let cases = rows(&read(d.join("all/cases.csv")));
    assert_eq!(cases.len(), 24, "4 designs x 6 samples");
    for (i, r) in cases.iter().enumerate() {
        assert_eq!(num(r, "design_id") as usize, i / 6);
        assert_eq!(num(r, "sample_id") as usize, i % 6);
        let s = i % 6;
        for p in ["i0_a", "g0_m"] {
            assert_eq!(
                r[p], cases[s][p],
                "case {i}: {p} differs from design 0's sample {s}"
            );
        }
        let want = r["outcome"] != "touchdown" && num(r, "max_current_a") <= 8.0;
        assert_eq!(r["feasible"], want.to_string(), "case {i}");
    }
    let i0: Vec<f64> = cases[..6].iter().map(|r| num(r, "i0_a")).collect();
    println!("i0_a draws of design 0: {i0:?}");
    assert!(i0.iter().all(|x| (2.25..=2.75).contains(x)));
    // lhs: the 6 strata of [2.25, 2.75] are each hit once
    let mut strata: Vec<usize> = i0
        .iter()
        .map(|x| ((x - 2.25) / 0.5 * 6.0) as usize)
        .collect();
    strata.sort();
    assert_eq!(strata, [0, 1, 2, 3, 4, 5]);

    let designs = rows(&read(d.join("all/designs.csv")));
    assert_eq!(designs.len(), 4);
    for (k, dr) in designs.iter().enumerate() {
        let mine = &cases[k * 6..k * 6 + 6];
        let count = |o: &str| mine.iter().filter(|r| r["outcome"] == o).count() as f64;
        assert_eq!(num(dr, "n_samples"), 6.0);
        assert_eq!(num(dr, "n_touchdown"), count("touchdown"));
        assert_eq!(num(dr, "n_stable"), count("stable"));
        let feas = mine.iter().filter(|r| r["feasible"] == "true").count() as f64;
        assert_eq!(num(dr, "n_feasible"), feas);
        assert_eq!(num(dr, "p_feasible"), feas / 6.0);
        assert!(num(dr, "p_feasible_lo") <= feas / 6.0 && feas / 6.0 <= num(dr, "p_feasible_hi"));
        assert_eq!(dr["force_n"], mine[0]["force_n"]);
        assert_eq!(dr["d_as_per_m"], mine[0]["d_as_per_m"]);
        let max_i = mine
            .iter()
            .map(|r| num(r, "max_current_a"))
            .fold(f64::MIN, f64::max);
        assert_eq!(num(dr, "max_current_a_max"), max_i);
        println!(
            "design {k}: force {} D {}: p_touchdown {} [{}, {}], max current p95 {}",
            dr["force_n"],
            dr["d_as_per_m"],
            dr["p_touchdown"],
            dr["p_touchdown_lo"],
            dr["p_touchdown_hi"],
            dr["max_current_a_p95"]
        );
    }

    ok(
        &rotorsweep(
            &[
                "sweep",
                "tol.toml",
                "--out",
                "t1",
                "--threads",
                "1",
                "--chunk",
                "5",
                "--quiet",
            ],
            d,
        ),
        "threads 1",
    );
    for k in 0..3 {
        let shard = format!("{k}/3");
        let out = format!("s{k}");
        ok(
            &rotorsweep(
                &[
                    "sweep", "tol.toml", "--shard", &shard, "--out", &out, "--quiet",
                ],
                d,
            ),
            &shard,
        );
        assert!(
            !d.join(&out).join("designs.csv").exists(),
            "a shard writes no designs.csv"
        );
    }
    ok(
        &rotorsweep(&["merge", "s2", "s0", "s1", "--out", "merged"], d),
        "merge",
    );
    for f in ["cases.csv", "designs.csv"] {
        let want = read(d.join("all").join(f));
        assert_eq!(read(d.join("t1").join(f)), want, "{f}: threads 1, chunk 5");
        assert_eq!(read(d.join("merged").join(f)), want, "{f}: merged shards");
    }
}

/// Corners of k = 2 uniform parameters: exactly 2^k + 1 = 5 samples per design, sample 0 the
/// nominal and samples 1..4 the four (lo/hi, lo/hi) combinations; a design whose samples are
/// all stable (tiny tolerances around the paper's design at 100 N) has p_stable = 1 with the
/// Wilson interval [n / (n + z^2), 1].
#[test]
fn corners_enumerate_and_all_stable_interval() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = r#"
name = "corners"
[base]
force_n = 100.0
[uncertain]
method = "corners"
i0_a = { dist = "uniform", rel = 0.01 }
turns = { dist = "uniform", half_width = 1.0 }
"#;
    std::fs::write(d.join("c.toml"), text).unwrap();
    let dry = rotorsweep(&["sweep", "c.toml", "--dry-run"], d);
    ok(&dry, "dry run");
    let out = String::from_utf8_lossy(&dry.stdout);
    println!("{out}");
    assert!(out.contains("cases=5\n"), "2^2 + 1 cases: {out}");
    ok(
        &rotorsweep(&["sweep", "c.toml", "--out", "o", "--quiet"], d),
        "corners",
    );
    let cases = rows(&read(d.join("o/cases.csv")));
    assert_eq!(cases.len(), 5);
    assert_eq!(num(&cases[0], "i0_a"), 2.5);
    assert_eq!(num(&cases[0], "turns"), 174.0);
    let mut corners: Vec<(f64, f64)> = cases[1..]
        .iter()
        .map(|r| (num(r, "i0_a"), num(r, "turns")))
        .collect();
    corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("corners {corners:?}");
    let (lo, hi) = (2.5 - 0.025, 2.5 + 0.025);
    let want = [(lo, 173.0), (lo, 175.0), (hi, 173.0), (hi, 175.0)];
    for (c, w) in corners.iter().zip(want) {
        assert!((c.0 - w.0).abs() < 1e-12 && c.1 == w.1, "{c:?} vs {w:?}");
    }
    let designs = rows(&read(d.join("o/designs.csv")));
    assert_eq!(designs.len(), 1);
    let dr = &designs[0];
    let outcomes: Vec<&str> = cases.iter().map(|r| r["outcome"].as_str()).collect();
    println!("outcomes {outcomes:?}");
    assert!(
        outcomes.iter().all(|o| *o == "stable"),
        "the paper design at 100 N is stable"
    );
    let z = 1.959_963_984_540_054f64;
    let want_lo = 5.0 / (5.0 + z * z);
    println!(
        "p_stable {} [{}, {}] (want 1 [{want_lo}, 1])",
        dr["p_stable"], dr["p_stable_lo"], dr["p_stable_hi"]
    );
    assert_eq!(num(dr, "p_stable"), 1.0);
    assert!((num(dr, "p_stable_lo") - want_lo).abs() < 1e-12);
    assert_eq!(num(dr, "p_stable_hi"), 1.0);
    assert_eq!(num(dr, "p_touchdown"), 0.0);
    assert_eq!(
        num(dr, "p_feasible"),
        1.0,
        "no constraints: feasible = not touchdown"
    );
}

/// Bad `[uncertain]` and `[[constraint]]` tables: exit code 2, a message naming the key and
/// what is allowed, and no output folder.
#[test]
fn bad_tolerance_tables_exit_2_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let head = "name = \"bad\"\n[[axis]]\nparam = \"force_n\"\nvalues = [100.0]\n";
    let unc = "[uncertain]\nmethod = \"lhs\"\nsamples = 4\nseed = 1\ni0_a = { dist = \"uniform\", rel = 0.1 }\n";
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown constraint metric",
            format!("{head}{unc}[[constraint]]\nmetric = \"peak_current\"\nmax = 8.0\n"),
            vec!["line 10", "peak_current", "unknown metric", "max_current_a"],
        ),
        (
            "empty constraint range",
            format!(
                "{head}{unc}[[constraint]]\nmetric = \"max_current_a\"\nmin = 9.0\nmax = 8.0\n"
            ),
            vec!["line 10", "empty range", "min = 9", "max = 8"],
        ),
        (
            "constraint without bounds",
            format!("{head}[[constraint]]\nmetric = \"max_current_a\"\n"),
            vec!["max and/or min"],
        ),
        (
            "empty outcome list",
            format!("{head}[[constraint]]\noutcome = []\n"),
            vec!["outcome = []", "empty"],
        ),
        (
            "touchdown is no feasible outcome",
            format!("{head}[[constraint]]\noutcome = [\"touchdown\"]\n"),
            vec!["touchdown", "never feasible"],
        ),
        (
            "linear constraint without linear columns",
            format!(
                "linear = false\n{head}[[constraint]]\nmetric = \"sensitivity_peak_db\"\nmax = 9.5\n"
            ),
            vec!["sensitivity_peak_db", "linear = false"],
        ),
        (
            "unknown uncertain parameter",
            format!(
                "{head}[uncertain]\nmethod = \"lhs\"\nsamples = 4\nseed = 1\nbias = {{ dist = \"uniform\", rel = 0.1 }}\n"
            ),
            vec!["line 9", "[uncertain] bias", "unknown parameter", "i0_a"],
        ),
        (
            "unknown distribution",
            format!(
                "{head}[uncertain]\nmethod = \"lhs\"\nsamples = 4\nseed = 1\ni0_a = {{ dist = \"gauss\", sd = 0.1 }}\n"
            ),
            vec!["[uncertain] i0_a", "gauss", "normal"],
        ),
        (
            "uniform with both widths",
            format!(
                "{head}[uncertain]\nmethod = \"random\"\nsamples = 4\nseed = 1\ni0_a = {{ dist = \"uniform\", rel = 0.1, half_width = 0.2 }}\n"
            ),
            vec!["half_width", "rel", "both"],
        ),
        (
            "zero samples",
            format!(
                "{head}[uncertain]\nmethod = \"lhs\"\nsamples = 0\nseed = 1\ni0_a = {{ dist = \"uniform\", rel = 0.1 }}\n"
            ),
            vec!["samples = 0"],
        ),
        (
            "unknown method",
            format!(
                "{head}[uncertain]\nmethod = \"sobol\"\nsamples = 4\nseed = 1\ni0_a = {{ dist = \"uniform\", rel = 0.1 }}\n"
            ),
            vec!["sobol", "corners"],
        ),
        (
            "corners of a normal",
            format!(
                "{head}[uncertain]\nmethod = \"corners\"\ni0_a = {{ dist = \"normal\", sd = 0.1 }}\n"
            ),
            vec!["corners", "uniform"],
        ),
        (
            "material drawn from a uniform",
            format!(
                "{head}[uncertain]\nmethod = \"lhs\"\nsamples = 4\nseed = 1\nmaterial = {{ dist = \"uniform\", rel = 0.1 }}\n"
            ),
            vec!["material", "values"],
        ),
        (
            "a draw outside the parameter's range",
            format!(
                "{head}[uncertain]\nmethod = \"lhs\"\nsamples = 64\nseed = 1\ntau_d_s = {{ dist = \"uniform\", half_width = 1.0 }}\n"
            ),
            vec!["[uncertain] tau_d_s", "sample", "in [1e-9, 1000]"],
        ),
    ];
    for (what, text, want) in cases {
        std::fs::write(d.join("bad.toml"), &text).unwrap();
        let o = rotorsweep(&["sweep", "bad.toml", "--out", "out", "--quiet"], d);
        refused_writing_nothing(&o, what, &want, &d.join("out"));
    }
}

/// `plot` of a tolerance study with a map pair: the outcome map plus one design map per chosen
/// designs.csv column (default p_touchdown and p_feasible; `--column` picks others); an unknown
/// column is exit code 2 naming the allowed ones.
#[test]
fn plot_draws_design_maps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = r#"
name = "dm"
maps = [["p_a_per_m", "force_n"]]
[base]
t_end_s = 0.02
[[axis]]
param = "p_a_per_m"
values = [8000.0, 16000.0]
[[axis]]
param = "force_n"
values = [100.0, 400.0]
[uncertain]
method = "random"
samples = 3
seed = 3
i0_a = { dist = "uniform", rel = 0.1 }
"#;
    std::fs::write(d.join("dm.toml"), text).unwrap();
    ok(
        &rotorsweep(&["sweep", "dm.toml", "--out", "o", "--quiet"], d),
        "sweep",
    );
    let p = rotorsweep(&["plot", "o", "--out", "pics"], d);
    ok(&p, "plot");
    let listed = String::from_utf8_lossy(&p.stdout);
    println!("{listed}");
    for stem in [
        "map_p_a_per_m__force_n",
        "designs_p_touchdown__p_a_per_m__force_n",
        "designs_p_feasible__p_a_per_m__force_n",
    ] {
        let png = d.join("pics").join(format!("{stem}.png"));
        assert!(
            std::fs::metadata(&png)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{stem}.png"
        );
    }
    let p = rotorsweep(
        &[
            "plot",
            "o",
            "--out",
            "pics2",
            "--column",
            "max_current_a_p95",
            "--levels",
            "5,7",
        ],
        d,
    );
    ok(&p, "plot --column");
    assert!(
        d.join("pics2/designs_max_current_a_p95__p_a_per_m__force_n.png")
            .is_file()
    );
    let bad = rotorsweep(&["plot", "o", "--out", "pics3", "--column", "p_nope"], d);
    let err = String::from_utf8_lossy(&bad.stderr);
    println!("{}", err.trim());
    assert_eq!(bad.status.code(), Some(2));
    assert!(err.contains("p_nope") && err.contains("p_touchdown_hi"));
    assert!(
        !d.join("pics3").exists(),
        "nothing written for a bad column"
    );
}

/// Maps of a non-grid sweep are scatter pictures, not a refusal: an lhs sweep's `maps` pair
/// and a pair of `[uncertain]` parameters give `scatter_<p1>__<p2>.png`, one marker colour per
/// outcome.
#[test]
fn non_grid_maps_are_scatter_pictures() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = r#"
name = "sc"
combine = "lhs"
lhs = { n = 6, seed = 2 }
maps = [["p_a_per_m", "force_n"], ["i0_a", "g0_m"]]
[base]
t_end_s = 0.02
[[axis]]
param = "p_a_per_m"
range = { start = 6000.0, stop = 18000.0 }
[[axis]]
param = "force_n"
range = { start = 100.0, stop = 400.0 }
[uncertain]
method = "random"
samples = 2
seed = 5
i0_a = { dist = "uniform", rel = 0.1 }
g0_m = { dist = "uniform", rel = 0.1 }
"#;
    std::fs::write(d.join("sc.toml"), text).unwrap();
    ok(
        &rotorsweep(&["sweep", "sc.toml", "--out", "o", "--quiet"], d),
        "sweep",
    );
    assert!(
        !d.join("o/map_p_a_per_m__force_n.csv").exists(),
        "no cell map of an lhs sweep"
    );
    let p = rotorsweep(&["plot", "o", "--out", "pics"], d);
    ok(&p, "plot");
    println!("{}", String::from_utf8_lossy(&p.stdout));
    for stem in ["scatter_p_a_per_m__force_n", "scatter_i0_a__g0_m"] {
        let png = d.join("pics").join(format!("{stem}.png"));
        assert!(
            std::fs::metadata(&png)
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{stem}.png"
        );
    }
}

/// A plain grid sweep with a constraint: every row gets `feasible`, there is no designs.csv,
/// and its outcome map carries the feasible-region line, whose field is 1 exactly in the cells
/// whose case is feasible.
#[test]
fn plain_sweep_with_constraint_draws_feasible_region() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = r#"
name = "fr"
maps = [["p_a_per_m", "force_n"]]
[base]
t_end_s = 0.02
t_step_s = 0.005
[[axis]]
param = "p_a_per_m"
values = [4000.0, 12039.0, 20000.0]
[[axis]]
param = "force_n"
values = [50.0, 200.0, 400.0]
[[constraint]]
metric = "max_current_a"
max = 6.0
"#;
    std::fs::write(d.join("fr.toml"), text).unwrap();
    ok(
        &rotorsweep(&["sweep", "fr.toml", "--out", "o", "--quiet"], d),
        "sweep",
    );
    assert!(
        !d.join("o/designs.csv").exists(),
        "designs.csv only with [uncertain]"
    );
    let cases = rows(&read(d.join("o/cases.csv")));
    let maps = rotorsweep::pictures::sweep_dir::sweep_maps(&d.join("o")).unwrap();
    let c = maps[0]
        .data
        .contours
        .iter()
        .find(|c| c.label.starts_with("feasible region boundary"))
        .expect("a feasible-region line");
    println!("{}: {:?}", c.label, c.values);
    assert!(c.label.contains("max_current_a <= 6"));
    let mut n_feasible = 0;
    for (i, r) in cases.iter().enumerate() {
        let (ix, iy) = (i / 3, i % 3); // p_a_per_m on x, force_n on y (values sorted)
        let want = r["feasible"] == "true";
        n_feasible += want as usize;
        assert_eq!(c.values[iy][ix], if want { 1.0 } else { 0.0 }, "case {i}");
        assert_eq!(
            want,
            r["outcome"] != "touchdown" && num(r, "max_current_a") <= 6.0,
            "case {i}"
        );
    }
    println!("{n_feasible} of 9 feasible");
    assert!(n_feasible > 0 && n_feasible < 9, "a boundary to draw");
}

//! Design optimisation (issue 27, `[optimize]`), through the real binary on the CPU reference
//! backend: a constrained optimum known in closed form, the Latin-hypercube baseline,
//! determinism over threads and chunks, kill/resume byte-identity, the outputs, and bad
//! tables refused with exit 2 before anything is written.

mod common;
use common::{
    bin, ok, read, read_bytes, refused_writing_nothing, rows, run_cpu_quiet as rotorsweep,
};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rotorsweep-opt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Linear material, short runs: maximise k_i over the bias i0 subject to k_x <= 20000 N/m.
/// With linear material k_i = c_i i0 and k_x = c_x i0^2 (crates/model/src/analysis/linear.rs:
/// k_i = 4 f_e0 / i0, k_x = 8 mu_r f_e0 / D, f_e0 ∝ i0^2), so the optimum is on the constraint,
/// i0* = sqrt(20000 / c_x).
const BIAS: &str = "name = \"bias\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.005\nt_step_s = 0.001\n\
[optimize]\nmaximize = \"k_i_n_per_a\"\nbudget = 120\nseed = 2\n\
[[optimize.variable]]\nparam = \"i0_a\"\nmin = 0.5\nmax = 2.5\n\
[[constraint]]\nmetric = \"k_x_n_per_m\"\nmax = 20000.0\n";

/// Files of two folders are byte-identical (summary.json but its timing and thread count).
fn same_folder(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    for n in &names {
        if n == "summary.json" {
            let strip = |d: &Path| {
                let mut v = common::summary_sans_timing(d);
                for k in ["adapter", "threads"] {
                    v.as_object_mut().unwrap().remove(k);
                }
                v
            };
            assert_eq!(
                strip(a),
                strip(b),
                "summary.json differs beyond timing and threads"
            );
        } else {
            let (x, y) = (
                std::fs::read(a.join(n)).unwrap(),
                std::fs::read(b.join(n)).unwrap(),
            );
            assert!(x == y, "{n} differs ({} vs {} bytes)", x.len(), y.len());
        }
    }
    println!("{} files identical: {names:?}", names.len());
}

/// The constrained optimum: CMA-ES's best i0 is within 0.1% of the closed-form i0* (c_x
/// measured from the rows, which also confirms k_x / i0^2 constant), it is feasible, every
/// candidate stays inside [0.5, 2.5], infeasible candidates rank after feasible ones, and the
/// Latin-hypercube baseline with the same budget does no better.
#[test]
fn constrained_optimum_matches_the_closed_form() {
    let dir = tmp("closed");
    std::fs::write(dir.join("c.toml"), BIAS).unwrap();
    std::fs::write(
        dir.join("l.toml"),
        BIAS.replace("budget = 120", "generations = 30\nmethod = \"lhs\""),
    )
    .unwrap();
    ok(
        &rotorsweep(&["sweep", "c.toml", "--out", "c"], &dir),
        "cmaes",
    );
    ok(&rotorsweep(&["sweep", "l.toml", "--out", "l"], &dir), "lhs");
    let cases = rows(&read(dir.join("c/cases.csv")));
    let cx: Vec<f64> = cases
        .iter()
        .map(|r| {
            r["k_x_n_per_m"].parse::<f64>().unwrap() / r["i0_a"].parse::<f64>().unwrap().powi(2)
        })
        .collect();
    let spread = cx
        .iter()
        .fold(0.0f64, |m, c| m.max((c / cx[0] - 1.0).abs()));
    assert!(spread < 1e-9, "k_x / i0^2 not constant: {spread}");
    let want = (20000.0 / cx[0]).sqrt();
    let s: serde_json::Value = serde_json::from_str(&read(dir.join("c/summary.json"))).unwrap();
    let best = s["optimize"]["best"]["i0_a"].as_f64().unwrap();
    let l: serde_json::Value = serde_json::from_str(&read(dir.join("l/summary.json"))).unwrap();
    let lbest = l["optimize"]["best"]["i0_a"].as_f64().unwrap();
    println!(
        "i0*: cmaes {best} lhs {lbest} (closed form {want}); k_i: cmaes {} lhs {}; cases {} / {}, stopped {}",
        s["optimize"]["best_objective"],
        l["optimize"]["best_objective"],
        s["optimize"]["cases_run"],
        l["optimize"]["cases_run"],
        s["optimize"]["stopped"]
    );
    assert!(best <= want * (1.0 + 1e-12), "best is feasible");
    assert!((best / want - 1.0).abs() < 1e-3);
    assert!(lbest <= want * (1.0 + 1e-12) && lbest <= best + 1e-12);
    assert!(s["optimize"]["feasible_found"].as_bool().unwrap());
    // the baseline's generations = 30 is the budget 30 x 4 = 120
    assert_eq!(l["optimize"]["budget"].as_u64(), Some(120));
    assert_eq!(l["optimize"]["cases_run"].as_u64(), Some(120));
    let cands = rows(&read(dir.join("c/candidates.csv")));
    for c in &cands {
        let i0: f64 = c["i0_a"].parse().unwrap();
        assert!(
            (0.5..=2.5).contains(&i0),
            "candidate outside the bounds: {i0}"
        );
        let feasible = c["feasible"] == "true";
        assert_eq!(
            feasible,
            i0 <= want * (1.0 + 1e-12),
            "feasibility of i0 = {i0}"
        );
        if !feasible {
            assert!(c["violation"].parse::<f64>().unwrap() > 0.0);
        }
    }
    // per generation, every feasible candidate ranks before every infeasible one
    for g in 0..cands.len() / 4 {
        let one = &cands[g * 4..g * 4 + 4];
        let worst_feasible = one
            .iter()
            .filter(|c| c["feasible"] == "true")
            .map(|c| c["rank"].parse::<u32>().unwrap())
            .max();
        let best_infeasible = one
            .iter()
            .filter(|c| c["feasible"] != "true")
            .map(|c| c["rank"].parse::<u32>().unwrap())
            .min();
        if let (Some(a), Some(b)) = (worst_feasible, best_infeasible) {
            assert!(
                a < b,
                "generation {g}: a feasible candidate ranked {a}, an infeasible {b}"
            );
        }
    }
    let hist = rows(&read(dir.join("c/history.csv")));
    assert_eq!(
        hist.len() as u64,
        s["optimize"]["generations"].as_u64().unwrap()
    );
    let best_col: Vec<f64> = hist.iter().map(|h| h["best"].parse().unwrap()).collect();
    assert!(
        best_col.windows(2).all(|w| w[1] >= w[0]),
        "best so far never falls"
    );
    // best.toml reruns the best design as a plain sweep
    let bt = read(dir.join("c/best.toml"));
    assert!(bt.contains("i0_a = ") && !bt.contains("[optimize]"), "{bt}");
    ok(
        &rotorsweep(&["sweep", "c/best.toml", "--out", "b"], &dir),
        "best.toml",
    );
    let b = rows(&read(dir.join("b/cases.csv")));
    assert_eq!(b.len(), 1);
    assert_eq!(b[0]["i0_a"].parse::<f64>().unwrap(), best);
    for p in ["c/convergence.png", "c/convergence.svg"] {
        assert!(dir.join(p).exists(), "{p}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two variables on the JA rotor's 100 N step: the same folder whatever the thread count and
/// chunk size, the candidates picture drawn; and a run cut part-way (rows and checksums cut
/// at several points, as a kill leaves them) or SIGKILLed resumes byte-identical.
#[test]
fn deterministic_and_resumable() {
    let dir = tmp("resume");
    let text = "name = \"pd\"\n[base]\nforce_n = 100.0\nt_end_s = 0.03\n\
[optimize]\nminimize = \"max_current_a\"\nbudget = 60\nseed = 5\n\
[[optimize.variable]]\nparam = \"p_a_per_m\"\nmin = 6000.0\nmax = 40000.0\nlog = true\n\
[[optimize.variable]]\nparam = \"d_as_per_m\"\nmin = 60.0\nmax = 600.0\n\
[[constraint]]\nmetric = \"peak_x_a_m\"\nmax = 0.0002\n";
    std::fs::write(dir.join("s.toml"), text).unwrap();
    ok(
        &rotorsweep(&["sweep", "s.toml", "--out", "full"], &dir),
        "full",
    );
    let o = bin()
        .args([
            "sweep",
            "s.toml",
            "--out",
            "t1",
            "--backend",
            "cpu",
            "--threads",
            "1",
            "--chunk",
            "1",
            "--quiet",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    ok(&o, "threads 1 chunk 1");
    same_folder(&dir.join("t1"), &dir.join("full"));
    assert!(
        dir.join("full/candidates_p_a_per_m__d_as_per_m.png")
            .exists()
    );
    // `plot` redraws the run's own pictures byte for byte, and refuses to replace them
    let o = common::run_in(&["plot", "full"], &dir);
    common::refused(&o, "plot over the pictures", &["--overwrite"]);
    ok(
        &common::run_in(&["plot", "full", "--out", "redrawn"], &dir),
        "plot",
    );
    for f in ["convergence", "candidates_p_a_per_m__d_as_per_m"] {
        for ext in ["png", "svg"] {
            let n = format!("{f}.{ext}");
            assert!(
                read_bytes(dir.join("full").join(&n)) == read_bytes(dir.join("redrawn").join(&n)),
                "{n} redrawn differently"
            );
        }
    }
    let full_rows = common::data_rows(&dir.join("full/cases.csv"));
    for (n_rows, n_sums) in [(0, 0), (7, 7), (13, 11), (full_rows - 1, full_rows - 1)] {
        let cut = dir.join(format!("cut{n_rows}"));
        std::fs::create_dir(&cut).unwrap();
        for f in ["sweep.toml", "state.json", "cases.csv", "cases.sum"] {
            std::fs::copy(dir.join("full").join(f), cut.join(f)).unwrap();
        }
        for (f, keep) in [("cases.csv", n_rows + 1), ("cases.sum", n_sums)] {
            let t = read(cut.join(f));
            let kept: String = t.lines().take(keep).map(|l| format!("{l}\n")).collect();
            std::fs::write(cut.join(f), kept).unwrap();
        }
        let name = cut.file_name().unwrap().to_string_lossy().into_owned();
        ok(
            &rotorsweep(&["sweep", "s.toml", "--out", &name, "--resume"], &dir),
            "resume",
        );
        println!("cut at {n_rows} rows / {n_sums} checksums, resumed:");
        same_folder(&cut, &dir.join("full"));
    }
    let mut child = bin()
        .args([
            "sweep",
            "s.toml",
            "--out",
            "k",
            "--backend",
            "cpu",
            "--threads",
            "1",
            "--chunk",
            "1",
            "--quiet",
        ])
        .current_dir(&dir)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(150));
    child.kill().unwrap();
    child.wait().unwrap();
    println!(
        "killed after 150 ms: {} rows on disk",
        common::data_rows(&dir.join("k/cases.csv"))
    );
    ok(
        &rotorsweep(&["sweep", "s.toml", "--out", "k", "--resume"], &dir),
        "resume after kill",
    );
    same_folder(&dir.join("k"), &dir.join("full"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad `[optimize]` tables: exit 2, the key as written and what is allowed, nothing written.
#[test]
fn bad_tables_refused() {
    let dir = tmp("bad");
    let good = "name = \"b\"\n[base]\nt_end_s = 0.02\n[optimize]\nminimize = \"max_current_a\"\nbudget = 60\n\
[[optimize.variable]]\nparam = \"p_a_per_m\"\nmin = 6000.0\nmax = 40000.0\n";
    std::fs::write(dir.join("good.toml"), good).unwrap();
    ok(
        &rotorsweep(&["sweep", "good.toml", "--dry-run"], &dir),
        "good",
    );
    let var = "[[optimize.variable]]\nparam = \"p_a_per_m\"\nmin = 6000.0\nmax = 40000.0\n";
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "unknown key",
            good.replace("budget = 60", "budget = 60\nbudgit = 3"),
            vec!["budgit", "budget"],
        ),
        (
            "unknown param",
            good.replace("param = \"p_a_per_m\"", "param = \"p_gain\""),
            vec!["p_gain", "unknown parameter"],
        ),
        (
            "word param",
            good.replace(
                var,
                "[[optimize.variable]]\nparam = \"material\"\nmin = 0.0\nmax = 1.0\n",
            ),
            vec!["material", "not a range"],
        ),
        (
            "min >= max",
            good.replace("min = 6000.0", "min = 50000.0"),
            vec!["p_a_per_m", "min < max"],
        ),
        (
            "log with min <= 0",
            good.replace("min = 6000.0", "min = 0.0\nlog = true"),
            vec!["log = true needs min > 0"],
        ),
        (
            "unknown objective",
            good.replace("max_current_a", "max_curent_a"),
            vec!["minimize = \"max_curent_a\"", "allowed are"],
        ),
        (
            "worst_ without range",
            good.replace("max_current_a", "worst_sensitivity_peak_db"),
            vec!["worst_sensitivity_peak_db", "linear_speed_range"],
        ),
        (
            "budget below a generation",
            good.replace("budget = 60", "budget = 3"),
            vec!["budget = 3", "one generation", ">= 4"],
        ),
        (
            "budget and generations",
            good.replace("budget = 60", "budget = 60\ngenerations = 3"),
            vec!["budget and generations"],
        ),
        (
            "no budget",
            good.replace("budget = 60", ""),
            vec!["needs budget", "generations"],
        ),
        (
            "generations = 0",
            good.replace("budget = 60", "generations = 0"),
            vec!["generations = 0", ">= 1"],
        ),
        (
            "both objectives",
            good.replace("budget = 60", "budget = 60\nmaximize = \"k_i_n_per_a\""),
            vec!["minimize and maximize"],
        ),
        (
            "designs column without [uncertain]",
            good.replace("max_current_a", "p_feasible_lo"),
            vec!["p_feasible_lo", "[uncertain]"],
        ),
        (
            "with [refine]",
            format!("{good}[refine]\nlevels = 2\non = [\"outcome\"]\n"),
            vec!["[refine]"],
        ),
        (
            "with an axis",
            good.replace(
                "[optimize]",
                "[[axis]]\nparam = \"d_as_per_m\"\nvalues = [100.0]\n[optimize]",
            ),
            vec!["[[axis]] param = \"d_as_per_m\""],
        ),
        (
            "also in [base]",
            good.replace("t_end_s = 0.02", "t_end_s = 0.02\np_a_per_m = 9000.0"),
            vec!["p_a_per_m", "also set in [base]"],
        ),
        (
            "no variable",
            good.replace(var, ""),
            vec!["[[optimize.variable]]"],
        ),
        (
            "unknown method",
            good.replace("budget = 60", "budget = 60\nmethod = \"nelder\""),
            vec!["method = \"nelder\"", "\"cmaes\"", "\"lhs\""],
        ),
        (
            "population 1",
            good.replace("budget = 60", "budget = 60\npopulation = 1"),
            vec!["population = 1", ">= 2"],
        ),
        (
            "an invalid corner",
            good.replace("t_end_s = 0.02", "t_end_s = 0.005"),
            vec!["narrow the bounds"],
        ),
        ("--shard", good.to_string(), vec!["--shard", "[optimize]"]),
        (
            "--check on the CPU",
            good.to_string(),
            vec!["--check", "--backend gpu"],
        ),
    ];
    for (what, text, needles) in cases {
        std::fs::write(dir.join("bad.toml"), &text).unwrap();
        let mut args = vec!["sweep", "bad.toml", "--out", "never"];
        if what == "--shard" {
            args.extend(["--shard", "1/2"]);
        }
        if what == "--check on the CPU" {
            args.push("--check");
        }
        refused_writing_nothing(&rotorsweep(&args, &dir), what, &needles, &dir.join("never"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// With `[uncertain]` (±10 % gap, 16 samples a candidate): every candidate meets the same
/// draws (sample s has the same g0_m in every generation and candidate), a candidate's
/// objective `p_feasible` is the fraction of its samples with k_x <= 20000 N/m counted from
/// `cases.csv`, the best reaches P(feasible) = 1, and `best.toml` keeps the tolerance study:
/// its `designs.csv` gives the same p_feasible.
#[test]
fn robust_objective_uses_common_draws() {
    let dir = tmp("robust");
    let text = BIAS
        .replace("maximize = \"k_i_n_per_a\"\nbudget = 120", "maximize = \"p_feasible\"\nbudget = 320")
        .replace("[optimize]", "[uncertain]\nmethod = \"lhs\"\nsamples = 16\nseed = 4\ng0_m = { dist = \"uniform\", rel = 0.1 }\n[optimize]");
    std::fs::write(dir.join("r.toml"), &text).unwrap();
    ok(
        &rotorsweep(&["sweep", "r.toml", "--out", "r"], &dir),
        "robust",
    );
    let cases = rows(&read(dir.join("r/cases.csv")));
    let cands = rows(&read(dir.join("r/candidates.csv")));
    assert_eq!(cases.len(), cands.len() * 16);
    for (k, c) in cases.iter().enumerate() {
        assert_eq!(c["sample"], (k % 16).to_string());
        assert_eq!(
            c["g0_m"],
            cases[k % 16]["g0_m"],
            "case {k}: not the common draw"
        );
    }
    for (n, c) in cands.iter().enumerate() {
        let own = &cases[n * 16..n * 16 + 16];
        let ok_n = own
            .iter()
            .filter(|r| r["k_x_n_per_m"].parse::<f64>().unwrap() <= 20000.0)
            .count();
        let want = ok_n as f64 / 16.0;
        let got: f64 = c["objective"].parse().unwrap();
        assert!(
            (got - want).abs() < 1e-12,
            "candidate {n}: p_feasible {got}, counted {want}"
        );
    }
    let s: serde_json::Value = serde_json::from_str(&read(dir.join("r/summary.json"))).unwrap();
    let best = s["optimize"]["best_objective"].as_f64().unwrap();
    let ps: Vec<f64> = cands
        .iter()
        .map(|c| c["objective"].parse().unwrap())
        .collect();
    println!(
        "robust: {} candidates, p_feasible from {} to {}, best {best} at i0 = {}",
        cands.len(),
        ps.iter().cloned().fold(f64::INFINITY, f64::min),
        ps.iter().cloned().fold(0.0, f64::max),
        s["optimize"]["best"]["i0_a"]
    );
    assert_eq!(best, 1.0);
    let bt = read(dir.join("r/best.toml"));
    assert!(bt.contains("[uncertain]"), "{bt}");
    ok(
        &rotorsweep(&["sweep", "r/best.toml", "--out", "b"], &dir),
        "best.toml",
    );
    let d = rows(&read(dir.join("b/designs.csv")));
    assert_eq!(d[0]["p_feasible"].parse::<f64>().unwrap(), best);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--check` of an optimisation on a GPU: every case of every generation run again on the GPU
/// and the f64 CPU reference, `check.csv` holding each case's comparisons, all within the bar;
/// on the GPU a chunk size changes no byte and a cut run resumes byte-identical (skipped
/// without an adapter unless CI is set, tests/common).
#[test]
fn check_on_a_gpu_compares_every_case() {
    if common::gpu_context(false).is_none() {
        return;
    }
    let dir = tmp("check");
    std::fs::write(
        dir.join("c.toml"),
        BIAS.replace("budget = 120", "budget = 16"),
    )
    .unwrap();
    let o = bin()
        .args([
            "sweep",
            "c.toml",
            "--out",
            "g",
            "--backend",
            "gpu",
            "--check",
            "--quiet",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    let text = ok(&o, "--check");
    println!("{text}");
    let check = rows(&read(dir.join("g/check.csv")));
    let cases = common::data_rows(&dir.join("g/cases.csv"));
    let ids: std::collections::BTreeSet<&str> =
        check.iter().map(|r| r["case_id"].as_str()).collect();
    println!(
        "check.csv: {} comparisons over {} of {cases} cases",
        check.len(),
        ids.len()
    );
    assert_eq!(ids.len(), cases);
    assert!(check.iter().all(|r| r["fails"] == "false"));
    // on the GPU too: chunk size changes no byte, and a cut run resumes byte-identical
    let gpu = |out: &str, extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "c.toml",
            "--out",
            out,
            "--backend",
            "gpu",
            "--quiet",
        ];
        a.extend(extra);
        ok(&bin().args(&a).current_dir(&dir).output().unwrap(), out);
    };
    gpu("g3", &["--chunk", "3"]);
    let cut = dir.join("cut");
    std::fs::create_dir(&cut).unwrap();
    for (f, keep) in [
        ("sweep.toml", 99),
        ("state.json", 99),
        ("cases.csv", 7),
        ("cases.sum", 5),
    ] {
        let t = read(dir.join("g").join(f));
        let kept: String = t.lines().take(keep).map(|l| format!("{l}\n")).collect();
        std::fs::write(cut.join(f), kept).unwrap();
    }
    gpu("cut", &["--resume"]);
    for f in [
        "cases.csv",
        "cases.sum",
        "candidates.csv",
        "history.csv",
        "best.toml",
    ] {
        let a = read(dir.join("g").join(f));
        assert_eq!(a, read(dir.join("g3").join(f)), "{f}: --chunk 3 differs");
        assert_eq!(a, read(cut.join(f)), "{f}: the resumed run differs");
    }
    println!("GPU: --chunk 3 and a resume after 6 rows give the same files");
    let _ = std::fs::remove_dir_all(&dir);
}

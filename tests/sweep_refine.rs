//! Adaptive refinement of a map (issue 11, `[refine]`), through the real binary on the CPU
//! reference backend: the known linear stability limit, equality with the dense sweep,
//! determinism, and bad tables refused with exit 2 before anything is written.

mod common;
use common::{bin, ok, refused_writing_nothing, run_cpu_quiet as rotorsweep, run_in};

use rotorsweep::analysis::linear::{IsoZones, analyse};
use rotorsweep::case::{CaseParams, MaterialKind, Scenario};
use rotorsweep::sweep::cases::Table;
use std::path::Path;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("rotorsweep-refine-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Linear material, short runs: P 500..2500 (5 points) x D 40..200 (3 points), 3 levels
/// (33 x 17 finest points).
const LINEAR: &str = "name = \"lin\"\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n\
[base]\nmaterial = \"linear\"\nt_end_s = 0.02\n\
[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 500.0, stop = 2500.0, steps = 5 }\n\
[[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 40.0, stop = 200.0, steps = 3 }\n";

const REFINE: &str =
    "[refine]\nlevels = 3\non = [{ metric = \"max_re_eig_per_s\", threshold = 0.0 }]\n";

/// The linear stability limit P = k_x / k_i (MODEL.md's linear analysis, crates/model/src/analysis/linear.rs:
/// the bearing stiffness k_x − k_i P must be negative) is bracketed on every D line of the
/// refined map by two computed neighbours one finest cell apart, and every boundary point lies
/// within one finest cell of it.
#[test]
fn linear_limit_located_within_one_finest_cell() {
    let dir = tmp("known");
    std::fs::write(dir.join("s.toml"), format!("{LINEAR}{REFINE}")).unwrap();
    let o = rotorsweep(&["sweep", "s.toml", "--out", "out"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut p = CaseParams::new(Scenario::Step);
    p.material = MaterialKind::Linear;
    let lin = analyse(&p.resolve().unwrap(), &IsoZones::default());
    let pc = lin.k_x / lin.k_i;
    let cell = 2000.0 / 32.0;
    let map = Table::read(&dir.join("out/map_p_a_per_m__d_as_per_m.csv")).unwrap();
    assert_eq!(map.len(), 33 * 17, "finest-grid rows");
    let (ps, ds, eig) = (
        map.column("p_a_per_m"),
        map.column("d_as_per_m"),
        map.column("max_re_eig_per_s"),
    );
    for j in 0..17 {
        let line: Vec<usize> = (0..33).map(|i| i * 17 + j).collect();
        let lo = *line
            .iter()
            .rev()
            .find(|&&k| eig[k] > 0.0)
            .expect("an unstable point on the line");
        let hi = lo + 17;
        println!(
            "D = {}: bracket P in [{}, {}] ({} / {}), expected P = k_x/k_i = {pc:.3}",
            ds[lo],
            ps[lo],
            ps[hi],
            map.get(lo, "source"),
            map.get(hi, "source")
        );
        assert!(eig[hi] < 0.0, "D = {}: stable after the bracket", ds[lo]);
        assert!(
            ps[lo] < pc && pc <= ps[hi],
            "D = {}: bracket misses P_c",
            ds[lo]
        );
        assert!((ps[hi] - ps[lo] - cell).abs() < 1e-9, "one finest cell");
        assert_eq!(map.get(lo, "source"), "computed");
        assert_eq!(map.get(hi, "source"), "computed");
    }
    let b =
        Table::read(&dir.join("out/boundary_p_a_per_m__d_as_per_m__max_re_eig_per_s.csv")).unwrap();
    assert!(
        b.len() >= 17,
        "a boundary point per D line, found {}",
        b.len()
    );
    let worst = b
        .column("p_a_per_m")
        .iter()
        .map(|x| (x - pc).abs())
        .fold(0.0, f64::max);
    println!(
        "boundary: {} points, worst |P - P_c| = {worst:.3} (one finest cell {cell})",
        b.len()
    );
    assert!(worst < cell);
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let run = s["refine"]["cases_run"].as_u64().unwrap();
    let levels: u64 = s["refine"]["per_level"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["cases"].as_u64().unwrap())
        .sum();
    println!("cases run {run} of the dense {}", 33 * 17);
    assert_eq!(run, levels, "cases per level add up");
    assert_eq!(s["n_cases"].as_u64().unwrap(), run);
    assert!(run < 33 * 17 / 4, "refinement ran {run} cases");
    let cases = Table::read(&dir.join("out/cases.csv")).unwrap();
    assert_eq!(cases.len() as u64, run);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every refined case is exactly the dense sweep's case at the same finest-grid point (same
/// parameters and results, byte for byte), and a rerun with another chunk size gives
/// byte-identical files.
#[test]
fn refined_points_equal_dense_sweep_and_runs_repeat() {
    let dir = tmp("dense");
    // with the speed range, so that the worst_* columns are compared too (a refined sweep
    // once left them NaN)
    let linear = format!("linear_speed_range = \"auto\"\n{LINEAR}");
    std::fs::write(dir.join("r.toml"), format!("{linear}{REFINE}")).unwrap();
    let dense = linear
        .replace("steps = 3 }", "steps = 17 }")
        .replace("steps = 5 }", "steps = 33 }");
    std::fs::write(dir.join("d.toml"), dense).unwrap();
    for (f, out, chunk) in [
        ("r.toml", "r1", "256"),
        ("r.toml", "r2", "7"),
        ("d.toml", "d", "256"),
    ] {
        let o = rotorsweep(&["sweep", f, "--out", out, "--chunk", chunk], &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "cases.csv",
        "map_p_a_per_m__d_as_per_m.csv",
        "boundary_p_a_per_m__d_as_per_m__max_re_eig_per_s.csv",
    ] {
        let (a, b) = (
            std::fs::read(dir.join("r1").join(f)).unwrap(),
            std::fs::read(dir.join("r2").join(f)).unwrap(),
        );
        println!(
            "{f}: {} bytes, chunk 256 vs 7 identical: {}",
            a.len(),
            a == b
        );
        assert!(a == b, "{f} differs between chunk sizes");
    }
    let r = Table::read(&dir.join("r1/cases.csv")).unwrap();
    let d = Table::read(&dir.join("d/cases.csv")).unwrap();
    let width = d.header().names().len();
    assert_eq!(
        &r.header().names()[..width],
        d.header().names(),
        "existing columns first"
    );
    assert_eq!(&r.header().names()[width..], ["level", "fine_i", "fine_j"]);
    for k in 0..r.len() {
        let (i, j) = (r.num(k, "fine_i") as usize, r.num(k, "fine_j") as usize);
        let dk = i * 17 + j;
        for name in &d.header().names()[1..] {
            assert_eq!(
                r.get(k, name),
                d.get(dk, name),
                "refined case {k} (fine {i}, {j}) column {name} vs dense case {dk}"
            );
        }
    }
    let worst = r.num(0, "worst_sensitivity_peak_db");
    assert!(worst.is_finite(), "worst_* filled: {worst}");
    println!(
        "{} refined cases equal their dense cases in all {width} columns (worst_sensitivity_peak_db of case 0: {worst})",
        r.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad `[refine]` tables: exit 2, a message naming `[refine]`, the key and what is allowed,
/// and no output folder.
#[test]
fn bad_refine_tables_are_refused_before_anything_is_written() {
    let dir = tmp("bad");
    let bad = [
        (
            "unknown metric",
            format!("{LINEAR}[refine]\nlevels = 2\non = [{{ metric = \"max_curent_a\", threshold = 8.0 }}]\n"),
            vec!["[refine]", "max_curent_a", "not a cases.csv column", "max_current_a"],
        ),
        (
            "threshold on a text column",
            format!("{LINEAR}[refine]\nlevels = 2\non = [{{ metric = \"iso_zone\", threshold = 1.0 }}]\n"),
            vec!["iso_zone", "text column"],
        ),
        (
            "unknown key in a criterion",
            format!("{LINEAR}[refine]\nlevels = 2\non = [{{ metric = \"max_current_a\", threshold = 1.0, foo = 1 }}]\n"),
            vec!["[refine]", "both keys, no others"],
        ),
        (
            "constraints with [refine]",
            format!("{LINEAR}[[constraint]]\nmetric = \"max_current_a\"\nmax = 8.0\n[refine]\nlevels = 2\non = [\"outcome\"]\n"),
            vec!["[refine]", "[[constraint]]", "tolerance study as its own sweep"],
        ),
        (
            "unknown criterion name",
            format!("{LINEAR}[refine]\nlevels = 2\non = [\"outcomes\"]\n"),
            vec!["outcomes", "\"outcome\""],
        ),
        (
            "refine axis is a values axis",
            "name = \"b\"\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [1000.0, 2000.0]\n[[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 40.0, stop = 200.0, steps = 3 }\n[refine]\naxes = [\"p_a_per_m\", \"d_as_per_m\"]\nlevels = 1\non = [\"outcome\"]\n".to_string(),
            vec!["p_a_per_m", "not a range axis"],
        ),
        (
            "refine axis not swept",
            format!("{LINEAR}[refine]\naxes = [\"p_a_per_m\", \"tau_d_s\"]\nlevels = 1\non = [\"outcome\"]\n"),
            vec!["tau_d_s", "not an axis"],
        ),
        (
            "1-D refinement of a parameter on the time-step grid",
            "name = \"b\"\n[[axis]]\nparam = \"delay_s\"\nrange = { start = 1e-5, stop = 5e-4, steps = 3 }\n[refine]\naxes = [\"delay_s\"]\non = [\"outcome\"]\n".to_string(),
            vec!["[refine]", "delay_s takes discrete values only", "a whole number of dt_s", "grid axis"],
        ),
        (
            "1-D refinement of the time step",
            "name = \"b\"\n[[axis]]\nparam = \"dt_s\"\nrange = { start = 1e-6, stop = 1e-5, steps = 3 }\n[refine]\naxes = [\"dt_s\"]\non = [\"outcome\"]\n".to_string(),
            vec!["dt_s takes discrete values only", "t_end_s, t_step_s and delay_s are whole numbers of it"],
        ),
        (
            "no axis",
            format!("{LINEAR}[refine]\naxes = []\nlevels = 1\non = [\"outcome\"]\n"),
            vec!["two range axes", "or one"],
        ),
        (
            "levels on a 1-D refinement",
            format!("{LINEAR}[refine]\naxes = [\"p_a_per_m\"]\nlevels = 1\non = [\"outcome\"]\n"),
            vec!["levels", "rel_tol"],
        ),
        (
            "rel_tol on a map refinement",
            format!("{LINEAR}[refine]\nlevels = 1\nrel_tol = 1e-3\non = [\"outcome\"]\n"),
            vec!["rel_tol", "1-D"],
        ),
        (
            "1-D rel_tol out of range",
            format!("{LINEAR}[refine]\naxes = [\"p_a_per_m\"]\nrel_tol = 0.0\non = [\"outcome\"]\n"),
            vec!["rel_tol = 0", "(0, 1)"],
        ),
        (
            "levels beyond the budget",
            format!("{LINEAR}[refine]\nlevels = 4\nmin_level = 3\nbudget = 100\non = [\"outcome\"]\n"),
            vec!["budget = 100", "561"],
        ),
        (
            "levels beyond u32 indices",
            format!("{LINEAR}[refine]\nlevels = 31\non = [\"outcome\"]\n"),
            vec!["levels = 31", "u32"],
        ),
        (
            "linear metric with linear = false",
            format!("linear = false\n{LINEAR}{REFINE}"),
            vec!["max_re_eig_per_s", "linear = false"],
        ),
        (
            "unknown key",
            format!("{LINEAR}[refine]\nlevels = 1\nlevel_min = 1\non = [\"outcome\"]\n"),
            vec!["[refine]", "level_min"],
        ),
    ];
    for (what, text, want) in bad {
        std::fs::write(dir.join("b.toml"), &text).unwrap();
        let o = rotorsweep(&["sweep", "b.toml", "--out", "out"], &dir);
        refused_writing_nothing(&o, what, &want, &dir.join("out"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// 1-D refinement (`[refine]` on one axis): the linear stability limit P = k_x / k_i is
/// bracketed on every D line to the relative width rel_tol, the bracket's ends are computed
/// cases on either side, the midpoints of a level form one batch, and `rotorsweep boundary`
/// on one line prints the same bracket.
#[test]
fn bisection_brackets_linear_limit_to_rel_tol() {
    let dir = tmp("bisect");
    let rel_tol = 1e-4;
    let text = format!(
        "{LINEAR}[refine]\naxes = [\"p_a_per_m\"]\nrel_tol = {rel_tol}\non = [{{ metric = \"max_re_eig_per_s\", threshold = 0.0 }}]\n"
    );
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    let o = rotorsweep(&["sweep", "s.toml", "--out", "out"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut p = CaseParams::new(Scenario::Step);
    p.material = MaterialKind::Linear;
    let lin = analyse(&p.resolve().unwrap(), &IsoZones::default());
    let pc = lin.k_x / lin.k_i;
    let b = Table::read(&dir.join("out/boundary_p_a_per_m.csv")).unwrap();
    assert_eq!(b.len(), 3, "one bracket per D line");
    for k in 0..b.len() {
        let (lo, hi) = (b.num(k, "p_a_per_m_lo"), b.num(k, "p_a_per_m_hi"));
        let w = (hi - lo) / lo.min(hi);
        println!(
            "D = {}: P in [{lo}, {hi}], rel width {w:.3e} (rel_tol {rel_tol}), expected P = k_x/k_i = {pc:.4}; at ends {} / {}",
            b.get(k, "d_as_per_m"),
            b.get(k, "at_lo"),
            b.get(k, "at_hi")
        );
        assert!(lo < pc && pc <= hi, "bracket misses P_c");
        assert!(
            w <= rel_tol && (hi - lo) / pc <= rel_tol,
            "bracket too wide"
        );
        assert_eq!(b.get(k, "converged"), "true");
        assert!(b.num(k, "at_lo") > 0.0 && b.num(k, "at_hi") < 0.0);
    }
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let batches: Vec<u64> = s["bisect"]["batches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    println!("batches {batches:?}");
    assert_eq!(batches[0], 15, "level 0: 5 points on 3 lines");
    assert!(
        batches[1..].iter().all(|&n| n == 3),
        "one midpoint per line per batch"
    );
    let cases = Table::read(&dir.join("out/cases.csv")).unwrap();
    assert_eq!(cases.len() as u64, batches.iter().sum::<u64>());
    assert_eq!(s["n_cases"].as_u64().unwrap(), cases.len() as u64);
    // the same line from the command line (D = 120)
    let o = rotorsweep(
        &[
            "boundary",
            "--axis",
            "p_a_per_m",
            "--from",
            "500",
            "--to",
            "2500",
            "--steps",
            "5",
            "--rel-tol",
            "1e-4",
            "--on",
            "max_re_eig_per_s=0",
            "--material",
            "linear",
            "--t-end",
            "0.02",
            "--d",
            "120",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let row = out.lines().nth(1).expect("a bracket row");
    let f: Vec<&str> = row.split(',').collect();
    println!("boundary: {row}");
    assert_eq!(f[2], b.get(1, "p_a_per_m_lo"));
    assert_eq!(f[3], b.get(1, "p_a_per_m_hi"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `rotorsweep boundary` refuses bad input with exit 2 and a message naming the flag.
#[test]
fn boundary_command_refuses_bad_input() {
    let dir = tmp("bcli");
    for (args, want) in [
        (
            vec![
                "--axis", "delay_s", "--from", "1e-5", "--to", "5e-4", "--on", "outcome",
            ],
            "delay_s takes discrete values only (a whole number of dt_s)",
        ),
        (
            vec![
                "--axis", "t_end_s", "--from", "0.1", "--to", "0.2", "--on", "outcome",
            ],
            "t_end_s takes discrete values only",
        ),
        (
            vec![
                "--axis", "l_coil_h", "--from", "1e-3", "--to", "1e-1", "--on", "outcome",
            ],
            "--axis l_coil_h: --l-coil sets the coil inductance of the slew limit, which acts only with --v-dc > 0",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "1",
                "--to",
                "2",
                "--on",
                "max_curent_a=8",
            ],
            "max_curent_a",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "1",
                "--to",
                "2",
                "--on",
                "linearised_at=0",
            ],
            "a text column",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "1",
                "--to",
                "2",
                "--on",
                "worst_sensitivity_peak_db=9",
            ],
            "no linear_speed_range",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "1",
                "--to",
                "2",
                "--on",
                "outcomes",
            ],
            "outcome or METRIC=THRESHOLD",
        ),
        (
            vec![
                "--axis", "material", "--from", "1", "--to", "2", "--on", "outcome",
            ],
            "--axis material",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "-1",
                "--to",
                "2",
                "--on",
                "outcome",
            ],
            "must not contain 0",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "10",
                "--to",
                "20",
                "--on",
                "outcome",
                "--p",
                "5",
            ],
            "--p",
        ),
        (
            vec![
                "--axis",
                "p_a_per_m",
                "--from",
                "10",
                "--to",
                "20",
                "--on",
                "outcome",
                "--rel-tol",
                "2",
            ],
            "--rel-tol",
        ),
    ] {
        let mut a = vec!["boundary"];
        a.extend(args);
        let o = rotorsweep(&a, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{a:?}: exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2));
        assert!(err.contains(want), "message lacks {want:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// JA 100 N step, short runs: a 9 x 9 P x D grid refined by 3 levels on the outcome (about a
/// second on two cores), and a 1-D bisection along P on 9 D lines.
const JA: &str = "name = \"ja\"\nlinear = false\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n\
[base]\nmaterial = \"ja\"\nforce_n = 100.0\nt_end_s = 0.05\ndt_s = 2e-5\n\
[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 4000.0, stop = 24000.0, steps = 9 }\n\
[[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 20.0, stop = 200.0, steps = 9 }\n";

/// Every file of `a` equals `b`'s byte for byte, `summary.json` except its `timing`.
fn same_folder(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    for n in &names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
        );
        if n == "summary.json" {
            let mut x: serde_json::Value = serde_json::from_slice(&x).unwrap();
            let mut y: serde_json::Value = serde_json::from_slice(&y).unwrap();
            x.as_object_mut().unwrap().remove("timing");
            y.as_object_mut().unwrap().remove("timing");
            assert_eq!(x, y, "summary.json differs beyond timing");
        } else {
            assert!(x == y, "{n} differs ({} vs {} bytes)", x.len(), y.len());
        }
    }
    println!("{} files identical: {names:?}", names.len());
}

/// Item 4 of issue 11: a refined sweep (map and 1-D) SIGKILLed at random moments and
/// `--resume`d ends byte-identical to an uninterrupted run (summary.json but its timing);
/// without `--resume` a started folder is refused, and a changed sweep file cannot resume.
#[test]
fn refined_sweeps_killed_and_resumed_are_byte_identical() {
    let dir = tmp("resume");
    let map = format!("{JA}[refine]\nlevels = 3\non = [\"outcome\"]\n");
    let line =
        JA.to_string() + "[refine]\naxes = [\"p_a_per_m\"]\nrel_tol = 1e-3\non = [\"outcome\"]\n";
    std::fs::write(dir.join("m.toml"), &map).unwrap();
    std::fs::write(dir.join("l.toml"), &line).unwrap();
    let mut seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos() as u64
        | 1;
    println!("seed {seed}");
    for (file, kills) in [("m.toml", 4), ("l.toml", 2)] {
        let full = format!("{file}.full");
        let o = rotorsweep(&["sweep", file, "--out", &full], &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let k = format!("{file}.k");
        for n in 0..kills {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let wait = std::time::Duration::from_millis(100 + seed % 600);
            let mut child = bin()
                .args([
                    "sweep",
                    file,
                    "--out",
                    &k,
                    "--resume",
                    "--backend",
                    "cpu",
                    "--quiet",
                ])
                .current_dir(&dir)
                .spawn()
                .unwrap();
            std::thread::sleep(wait);
            let ended = child.try_wait().unwrap().is_some();
            child.kill().unwrap();
            child.wait().unwrap();
            let rows = std::fs::read_to_string(dir.join(&k).join("cases.csv"))
                .map(|s| s.lines().count().saturating_sub(1))
                .unwrap_or(0);
            println!(
                "{file}: kill {n} after {} ms: {rows} rows on disk{}",
                wait.as_millis(),
                if ended { " (it had finished)" } else { "" }
            );
        }
        // whether the kills left a started folder, seen before the rerun (which may itself
        // start and finish a folder that the kills left without state.json)
        let started = dir.join(&k).join("state.json").exists();
        let o = rotorsweep(&["sweep", file, "--out", &k], &dir);
        if started {
            assert_eq!(
                o.status.code(),
                Some(2),
                "a started folder without --resume"
            );
            assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
        }
        let o = rotorsweep(&["sweep", file, "--out", &k, "--resume"], &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        same_folder(&dir.join(&k), &dir.join(&full));
    }
    // a changed sweep file cannot resume the folder
    std::fs::write(dir.join("m.toml"), map.replace("levels = 3", "levels = 2")).unwrap();
    let o = rotorsweep(&["sweep", "m.toml", "--out", "m.toml.k", "--resume"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("changed file: exit {:?}: {}", o.status.code(), err.trim());
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("fingerprint mismatch"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `rotorsweep plot` of a refined folder redraws the run's own picture byte for byte (outcome,
/// computed points, boundaries), refuses to replace it without --overwrite, and draws one
/// picture per slice when the other axes give slices.
#[test]
fn plot_of_refined_folders_redraws_and_draws_slices() {
    let dir = tmp("plot");
    std::fs::write(dir.join("one.toml"), format!("{LINEAR}{REFINE}")).unwrap();
    let sliced = LINEAR.replace(
        "[[axis]]\nparam = \"p_a_per_m\"",
        "[[axis]]\nparam = \"force_n\"\nvalues = [50.0, 300.0]\n[[axis]]\nparam = \"p_a_per_m\"",
    );
    std::fs::write(dir.join("two.toml"), format!("{sliced}{REFINE}")).unwrap();
    for f in ["one", "two"] {
        let o = rotorsweep(&["sweep", &format!("{f}.toml"), "--out", f], &dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let stem = "map_p_a_per_m__d_as_per_m";
    let o = run_in(&["plot", "one"], &dir);
    assert_eq!(o.status.code(), Some(2), "replacing without --overwrite");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--overwrite"));
    let o = run_in(&["plot", "one", "--out", "redrawn"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for ext in ["png", "svg"] {
        let (a, b) = (
            std::fs::read(dir.join(format!("one/{stem}.{ext}"))).unwrap(),
            std::fs::read(dir.join(format!("redrawn/{stem}.{ext}"))).unwrap(),
        );
        println!(
            "{stem}.{ext}: run {} bytes, plot {} bytes, equal {}",
            a.len(),
            b.len(),
            a == b
        );
        assert!(a == b, "plot's {ext} differs from the run's");
    }
    let o = run_in(&["plot", "two"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    println!("{out}");
    for s in 0..2 {
        let p = dir.join(format!("two/{stem}__slice{s}.png"));
        let n = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(n > 1000, "{} is {n} bytes", p.display());
    }
    let svg = std::fs::read_to_string(dir.join(format!("two/{stem}__slice1.svg"))).unwrap();
    assert!(svg.contains("force_n = 300"), "slice values in the title");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Copies shard folder `from` of sweep file `file` to `dir/cut` with `cases.csv` cut to `rows`
/// rows and `cases.sum` to `sums` checksums (a kill part-way, no summary); resuming it as shard
/// `other` is refused (exit 2), as shard `own` it finishes byte-identical to `from`.
fn cut_shard_and_resume(
    dir: &Path,
    file: &str,
    from: &str,
    rows: (usize, usize),
    shards: (&str, &str),
) {
    let ((n_rows, n_sums), (own, other)) = (rows, shards);
    let cut = dir.join("cut");
    std::fs::create_dir(&cut).unwrap();
    for f in ["sweep.toml", "state.json", "cases.csv", "cases.sum"] {
        std::fs::copy(dir.join(from).join(f), cut.join(f)).unwrap();
    }
    for (f, keep) in [("cases.csv", n_rows + 1), ("cases.sum", n_sums)] {
        let t = std::fs::read_to_string(cut.join(f)).unwrap();
        let kept: String = t.lines().take(keep).map(|l| format!("{l}\n")).collect();
        std::fs::write(cut.join(f), kept).unwrap();
    }
    let o = rotorsweep(
        &["sweep", file, "--out", "cut", "--resume", "--shard", other],
        dir,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    println!(
        "resume of shard {own} as {other}: exit {:?}: {}",
        o.status.code(),
        err.trim()
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains(&format!("shard {own}")) && err.contains("same --shard"));
    ok(
        &rotorsweep(
            &["sweep", file, "--out", "cut", "--resume", "--shard", own],
            dir,
        ),
        "sweep",
    );
    println!("shard {own} cut at row {n_rows} and resumed:");
    same_folder(&cut, &dir.join(from));
}

#[test]
fn sharded_bisection_merges_byte_identical() {
    let dir = tmp("shard");
    // JA 100 N step, 9 D lines x 9 P points: the lines 20..87.5 have a touchdown boundary
    // (of different depths), the others none, so the shards end at different batches
    let text = format!(
        "{JA}[refine]\naxes = [\"p_a_per_m\"]\nrel_tol = 1e-3\non = [\"outcome\", {{ metric = \"max_current_a\", threshold = 8.0 }}]\n"
    );
    std::fs::write(dir.join("s.toml"), &text).unwrap();
    ok(
        &rotorsweep(&["sweep", "s.toml", "--out", "full"], &dir),
        "sweep",
    );
    let full_rows = std::fs::read_to_string(dir.join("full/cases.csv")).unwrap();
    for n in [2, 3] {
        let mut names = Vec::new();
        for k in 0..n {
            let name = format!("sh{k}_{n}");
            let shard = format!("{k}/{n}");
            ok(
                &rotorsweep(
                    &[
                        "sweep", "s.toml", "--out", &name, "--shard", &shard, "--chunk", "4",
                    ],
                    &dir,
                ),
                "sweep",
            );
            let rows = std::fs::read_to_string(dir.join(&name).join("cases.csv")).unwrap();
            println!(
                "shard {shard}: {} of the {} rows",
                rows.lines().count() - 1,
                full_rows.lines().count() - 1
            );
            assert!(rows.len() < full_rows.len(), "a shard runs only its lines");
            names.push(name);
        }
        // given in any order
        names.reverse();
        let merged = format!("merged_{n}");
        let mut args = vec!["merge"];
        args.extend(names.iter().map(String::as_str));
        args.extend(["--out", &merged]);
        ok(&run_in(&args, &dir), "merge");
        println!("{n} shards merged:");
        same_folder(&dir.join(&merged), &dir.join("full"));
    }
    // a shard killed part-way (rows cut to 7, no summary) resumes to the same folder
    cut_shard_and_resume(&dir, "s.toml", "sh1_3", (7, 7), ("1/3", "2/3"));
    // refused merges: exit 2, a message naming why, no --out
    let other = text.replace("rel_tol = 1e-3", "rel_tol = 2e-3");
    std::fs::write(dir.join("o.toml"), &other).unwrap();
    ok(
        &rotorsweep(
            &["sweep", "o.toml", "--out", "o1_2", "--shard", "1/2"],
            &dir,
        ),
        "sweep",
    );
    for (dirs, want) in [
        (&["sh0_2", "sh1_3"][..], "different splits"),
        (&["sh0_3", "sh2_3"][..], "missing"),
        (&["sh0_2", "sh0_2"][..], "given twice"),
        (&["sh0_2", "o1_2"][..], "different sweeps"),
        (&["full"][..], "not a shard"),
    ] {
        let mut args = vec!["merge"];
        args.extend(dirs);
        args.extend(["--out", "bad"]);
        let o = run_in(&args, &dir);
        refused_writing_nothing(&o, &format!("merge {dirs:?}"), &[want], &dir.join("bad"));
    }
    // more shards than slices of a one-slice map, more shards than lines and a budget are
    // refused with --shard
    std::fs::write(dir.join("m.toml"), format!("{LINEAR}{REFINE}")).unwrap();
    std::fs::write(dir.join("b.toml"), format!("{text}budget = 100\n")).unwrap();
    for (file, shard, want) in [
        ("m.toml", "0/2", "has 1 slice ("),
        ("s.toml", "0/10", "9 lines"),
        ("b.toml", "0/2", "budget = 100"),
    ] {
        let o = rotorsweep(&["sweep", file, "--out", "x", "--shard", shard], &dir);
        refused_writing_nothing(
            &o,
            &format!("{file} --shard {shard}"),
            &[want],
            &dir.join("x"),
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Item 4 of issue 11 for a map refinement: `--shard K/N` of a sweep with a 2-D `[refine]`
/// owns a contiguous block of whole slices (docs/REFINE.md, "Shards of a map refinement");
/// `merge` of the 2 or 3 shards (given in any order) is byte-identical to the unsharded run:
/// cases.csv, cases.sum, state.json, sweep.toml, the map and both boundary files, and
/// summary.json but its timing. The three slices (JA, 50 / 100 / 300 N steps) end at
/// different batches (checked; 1, 4 and 6 batches at a07f6e1: 50 N has no boundary, 300 N
/// cells reopened by hanging nodes), so a shard's batches are not the whole run's. A shard cut part-way resumes to
/// the same folder; a resume as another shard, a merge with a shard missing, a plot of a
/// shard, more shards than slices and a budget are refused with exit 2 and nothing written.
#[test]
fn sharded_map_refinement_merges_byte_identical() {
    let dir = tmp("shard2d");
    let text = "name = \"ja3\"\nlinear = false\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n\
        [base]\nmaterial = \"ja\"\nt_end_s = 0.05\ndt_s = 2e-5\n\
        [[axis]]\nparam = \"force_n\"\nvalues = [50.0, 100.0, 300.0]\n\
        [[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 4000.0, stop = 24000.0, steps = 5 }\n\
        [[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 20.0, stop = 200.0, steps = 5 }\n\
        [refine]\nlevels = 3\non = [\"outcome\", { metric = \"max_current_a\", threshold = 8.0 }]\n";
    std::fs::write(dir.join("m.toml"), text).unwrap();
    ok(
        &rotorsweep(&["sweep", "m.toml", "--out", "full"], &dir),
        "sweep",
    );
    let rows = |d: &str, f: &str| {
        std::fs::read_to_string(dir.join(d).join(f))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    let full_rows = rows("full", "cases.csv");
    let per_slice = 33 * 33;
    assert_eq!(rows("full", "map_p_a_per_m__d_as_per_m.csv"), 3 * per_slice);
    for n in [2u64, 3] {
        let mut names = Vec::new();
        let mut sum = 0;
        for k in 0..n {
            let name = format!("sh{k}_{n}");
            let shard = format!("{k}/{n}");
            ok(
                &rotorsweep(
                    &[
                        "sweep", "m.toml", "--out", &name, "--shard", &shard, "--chunk", "7",
                    ],
                    &dir,
                ),
                "sweep",
            );
            // shard k of n owns slices [k·3/n, (k+1)·3/n)
            let owned = ((k + 1) * 3 / n - k * 3 / n) as usize;
            let (r, m) = (
                rows(&name, "cases.csv"),
                rows(&name, "map_p_a_per_m__d_as_per_m.csv"),
            );
            println!(
                "shard {shard}: {owned} slices, {r} of the {full_rows} rows, map {m} rows (expected {})",
                owned * per_slice
            );
            assert!(r < full_rows, "a shard runs only its slices");
            assert_eq!(m, owned * per_slice, "a shard's map holds its own slices");
            sum += r;
            names.push(name);
        }
        assert_eq!(sum, full_rows, "the shards' rows add up to the whole run's");
        if n == 3 {
            // one slice each: they must stop at different batches for the test to have its
            // subject (a shard's batches are not the whole run's)
            let ends: Vec<usize> = names
                .iter()
                .map(|d| {
                    let t = std::fs::read_to_string(dir.join(d).join("summary.json")).unwrap();
                    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    v["refine"]["batches"].as_array().unwrap().len()
                })
                .collect();
            println!("batches per slice: {ends:?}");
            assert!(
                ends[0] < ends[1] && ends[1] < ends[2],
                "slices end at different batches"
            );
        }
        names.reverse();
        let merged = format!("merged_{n}");
        let mut args = vec!["merge"];
        args.extend(names.iter().map(String::as_str));
        args.extend(["--out", &merged]);
        ok(&run_in(&args, &dir), "merge");
        println!("{n} shards merged:");
        same_folder(&dir.join(&merged), &dir.join("full"));
    }
    // a shard's folder holds only its slices: plot refuses it
    let o = run_in(&["plot", "sh0_3", "--out", "pics"], &dir);
    let err = String::from_utf8_lossy(&o.stderr);
    println!(
        "plot of a shard: exit {:?}: {}",
        o.status.code(),
        err.trim()
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("shard 0/3") && err.contains("merge"));
    // shard 1/2 (slices 1 and 2) cut part-way (100 rows, 99 checksums, no summary) resumes
    // to the same folder; resuming it as shard 0/2 is refused
    cut_shard_and_resume(&dir, "m.toml", "sh1_2", (100, 99), ("1/2", "0/2"));
    // a shard missing from the merge is refused, nothing written
    let o = run_in(&["merge", "sh0_3", "sh1_3", "--out", "bad"], &dir);
    let bad = dir.join("bad");
    refused_writing_nothing(&o, "merge of 2 of 3 shards", &["missing", "3 slices"], &bad);
    // more shards than slices, and a budget, are refused before anything is written
    std::fs::write(dir.join("b.toml"), format!("{text}budget = 1000\n")).unwrap();
    for (file, shard, want) in [
        ("m.toml", "0/4", "has 3 slices ("),
        ("m.toml", "3/4", "not cells"),
        ("b.toml", "0/2", "budget = 1000"),
    ] {
        let o = rotorsweep(&["sweep", file, "--out", "x", "--shard", shard], &dir);
        refused_writing_nothing(
            &o,
            &format!("{file} --shard {shard}"),
            &[want, "--shard"],
            &dir.join("x"),
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

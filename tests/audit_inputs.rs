//! The failing inputs of issue 22's second hostile audit in `linear`, `plot`, `boundary` and
//! sweep files (item 5), through the real binary: each was exit 0 with wrong science, a
//! silently ignored flag or file, a silent overwrite, a message blaming an input never given,
//! or a `--dry-run` that ran for minutes. Each is now refused with exit 2, naming the input as
//! given, with nothing written.

mod common;
use common::{err, names, refused_terse, rotorsweep_in as run, write};

use std::path::Path;
use std::time::Instant;

/// A `[[constraint]]` on a `worst_*` column without `linear_speed_range` made every case
/// infeasible (the column is NaN) with exit 0; it is refused, naming the line, the column and
/// the key to set. With the key it is accepted.
#[test]
fn constraint_on_a_worst_column_needs_a_speed_range() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let body = "[base]\nt_end_s = 0.02\n[[constraint]]\nmetric = \"worst_sensitivity_peak_db\"\nmax = 12.0\n";
    write(d, "w.toml", &format!("name = \"w\"\n{body}"));
    let o = run(&["sweep", "w.toml", "--dry-run"], d);
    refused_terse(
        &o,
        "worst_* constraint without a speed range",
        &[
            "w.toml",
            "line 4",
            "worst_sensitivity_peak_db",
            "linear_speed_range",
            "sensitivity_peak_db (at the case's own speed)",
        ],
        &[],
    );
    write(
        d,
        "w2.toml",
        &format!("name = \"w\"\nlinear_speed_range = \"auto\"\n{body}"),
    );
    let o = run(&["sweep", "w2.toml", "--dry-run"], d);
    println!("with linear_speed_range: exit {:?}", o.status.code());
    assert!(o.status.success(), "{}", err(&o));
    // the same for pictures: a map shaded or a line plot of a column NaN in every row
    let axes = "[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [8000.0, 12000.0]\n\
                [[axis]]\nparam = \"d_as_per_m\"\nvalues = [100.0, 150.0]\n";
    for (top, line, col) in [
        (
            "maps = [{ axes = [\"p_a_per_m\", \"d_as_per_m\"], shade = \"worst_sensitivity_peak_db\" }]\n",
            "line 2",
            "worst_sensitivity_peak_db",
        ),
        (
            "linear = false\nlines = [{ axis = \"p_a_per_m\", metrics = [\"sensitivity_peak_db\"] }]\n",
            "line 3",
            "sensitivity_peak_db",
        ),
    ] {
        write(d, "p.toml", &format!("name = \"p\"\n{top}{axes}"));
        let o = run(&["sweep", "p.toml", "--dry-run"], d);
        refused_terse(&o, col, &["p.toml", line, col, "NaN in every row"], &[]);
    }
}

/// `--speed-range 0:1e300` (and the sweep key) gave an infinite peak "worst at 1e300 rpm" with
/// exit 0; an end beyond the rpm parameter's range [0, 1e6] is refused, naming the flag or key
/// and the value; 1e6 itself is accepted and gives a finite worst case.
#[test]
fn speed_ranges_beyond_the_rpm_range_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for (range, value) in [("0:1e300", "1e300"), ("0:2e6", "2e6"), ("1e7:2e7", "2e7")] {
        let arg = format!("--speed-range={range}");
        let o = run(&["linear", &arg], d);
        refused_terse(
            &o,
            &arg,
            &["--speed-range", range, value, "[0, 1e6]"],
            &["inf"],
        );
        write(
            d,
            "s.toml",
            &format!("name = \"s\"\nlinear_speed_range = \"{range}\"\n[base]\nt_end_s = 0.02\n"),
        );
        let o = run(&["sweep", "s.toml", "--dry-run"], d);
        refused_terse(
            &o,
            &format!("linear_speed_range = {range}"),
            &["s.toml", "line 2", "linear_speed_range", value, "[0, 1e6]"],
            &[],
        );
    }
    let o = run(&["linear", "--speed-range=0:1e6:5"], d);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", err(&o));
    let worst: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("worst_sensitivity_peak_db="))
        .expect("a worst line")
        .parse()
        .unwrap();
    println!("0:1e6: worst peak {worst} dB (expected finite)");
    assert!(worst.is_finite());
}

/// A trace whose `t_s` is all NaN drew an empty picture with exit 0; a non-finite or
/// non-increasing time is refused, naming the file and line, and no picture is written.
#[test]
fn plot_of_a_trace_with_bad_times_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let zeros = vec!["0"; rotorsweep::trace::VALUES_PER_STEP].join(",");
    for (name, times, line, shown) in [
        ("nan.csv", ["NaN", "NaN", "NaN"], "line 2", "t_s = NaN"),
        ("inf.csv", ["0", "inf", "2e-5"], "line 3", "t_s = inf"),
        ("back.csv", ["0", "2e-5", "1e-5"], "line 4", "t_s = 1e-5"),
    ] {
        let mut text = format!("{}\n", rotorsweep::trace::COLUMNS);
        for t in times {
            text.push_str(&format!("{t},{zeros}\n"));
        }
        write(d, name, &text);
        let before = names(d);
        let o = run(&["plot", name], d);
        refused_terse(&o, name, &[name, line, shown, "increasing"], &[]);
        assert_eq!(names(d), before, "{name}: nothing written");
    }
    let mut good = format!("{}\n", rotorsweep::trace::COLUMNS);
    for t in ["0", "1e-5", "2e-5"] {
        good.push_str(&format!("{t},{zeros}\n"));
    }
    write(d, "good.csv", &good);
    let o = run(&["plot", "good.csv"], d);
    assert!(o.status.success(), "good trace: {}", err(&o));
}

/// A plain sweep folder (2 cases, 20 ms) in `d/name`.
fn plain_folder(d: &Path, name: &str) {
    write(
        d,
        &format!("{name}.toml"),
        &format!(
            "name = \"{name}\"\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n[base]\nt_end_s = 0.02\n\
             [[axis]]\nparam = \"p_a_per_m\"\nvalues = [8000.0, 12000.0]\n\
             [[axis]]\nparam = \"d_as_per_m\"\nvalues = [100.0, 150.0]\n"
        ),
    );
    let o = run(
        &[
            "sweep",
            &format!("{name}.toml"),
            "--out",
            name,
            "--backend",
            "cpu",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
}

/// `plot` flags that did nothing where they were given: `--levels` and `--column` of a trace
/// file, of a plain sweep folder (not a tolerance study: also `--column bogus`), of a
/// refined folder. Each is refused naming the flag and why, and nothing is written.
#[test]
fn plot_refuses_design_map_flags_where_there_are_no_design_maps() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let zeros = vec!["0"; rotorsweep::trace::VALUES_PER_STEP].join(",");
    write(
        d,
        "t.csv",
        &format!("{}\n0,{zeros}\n1e-5,{zeros}\n", rotorsweep::trace::COLUMNS),
    );
    plain_folder(d, "plain");
    let before = (names(d), names(&d.join("plain")));
    for (path, flags, want) in [
        ("t.csv", &["--levels", "0.3"][..], "--levels 0.3"),
        (
            "t.csv",
            &["--column", "p_touchdown"][..],
            "--column p_touchdown",
        ),
        ("plain", &["--column", "bogus"][..], "--column bogus"),
        ("plain", &["--levels", "0.3,0.6"][..], "--levels 0.3"),
    ] {
        let mut a = vec!["plot", path];
        a.extend_from_slice(flags);
        let o = run(&a, d);
        let what = format!("{a:?}");
        refused_terse(
            &o,
            &what,
            &[want, path, "tolerance study", "would do nothing"],
            &[],
        );
    }
    // neighbours: --metrics without a line plot, --shade of a column NaN in every row
    for (flags, want) in [
        (&["--metrics", "max_current_a"][..], "no line plot"),
        (
            &["--shade", "worst_sensitivity_peak_db"][..],
            "NaN in every row",
        ),
    ] {
        let mut a = vec!["plot", "plain", "--out", "pics"];
        a.extend_from_slice(flags);
        refused_terse(&run(&a, d), &format!("{a:?}"), &[flags[0], want], &[]);
    }
    assert_eq!(
        (names(d), names(&d.join("plain"))),
        before,
        "nothing written"
    );
}

/// A refined map folder (1 level, linear material, 20 ms runs) in `d/r`.
fn refined_folder(d: &Path) {
    write(
        d,
        "r.toml",
        "name = \"r\"\nmaps = [[\"p_a_per_m\", \"d_as_per_m\"]]\n\
         [base]\nmaterial = \"linear\"\nt_end_s = 0.02\n\
         [[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 500.0, stop = 2500.0, steps = 3 }\n\
         [[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 40.0, stop = 200.0, steps = 2 }\n\
         [refine]\nlevels = 1\non = [{ metric = \"max_re_eig_per_s\", threshold = 0.0 }]\n",
    );
    let o = run(
        &[
            "sweep",
            "r.toml",
            "--out",
            "r",
            "--backend",
            "cpu",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
}

/// A refined map CSV whose `source` is neither `computed` nor `inherited` (`imagined`) was drawn
/// as inherited with exit 0; it is refused naming the file, the row and the value, as is a
/// `source_case` that is not a whole case id. `--column` / `--levels` of a refined folder are
/// refused too. Nothing is written.
#[test]
fn refined_map_with_an_unknown_source_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    refined_folder(d);
    let map = d.join("r/map_p_a_per_m__d_as_per_m.csv");
    let text = std::fs::read_to_string(&map).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let (sc, cc) = (
        header.iter().position(|c| *c == "source").unwrap(),
        header.iter().position(|c| *c == "source_case").unwrap(),
    );
    let edit = |row: usize, col: usize, value: &str| {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut f: Vec<String> = lines[row].split(',').map(String::from).collect();
        f[col] = value.into();
        lines[row] = f.join(",");
        std::fs::write(&map, lines.join("\n") + "\n").unwrap();
    };
    let before = names(&d.join("r"));
    edit(2, sc, "imagined");
    let o = run(&["plot", "r", "--out", "p"], d);
    refused_terse(
        &o,
        "source=imagined",
        &[
            "map_p_a_per_m__d_as_per_m.csv",
            "row 2",
            "\"imagined\"",
            "computed or inherited",
        ],
        &[],
    );
    edit(3, cc, "1.5");
    let o = run(&["plot", "r", "--out", "p"], d);
    refused_terse(&o, "source_case=1.5", &["row 3", "source_case 1.5"], &[]);
    std::fs::write(&map, &text).unwrap();
    let o = run(&["plot", "r", "--out", "p", "--column", "p_touchdown"], d);
    refused_terse(
        &o,
        "refined --column",
        &["--column p_touchdown", "refined sweep"],
        &[],
    );
    assert!(!d.join("p").exists(), "no picture folder made");
    assert_eq!(names(&d.join("r")), before, "nothing written in the folder");
    let o = run(&["plot", "r", "--out", "p"], d);
    assert!(o.status.success(), "the intact map plots: {}", err(&o));
}

/// `method = "corners"` took `seed` and did nothing with it; it is refused naming the line.
#[test]
fn corners_refuse_a_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    write(
        d,
        "c.toml",
        "name = \"c\"\n[base]\nt_end_s = 0.02\n[uncertain]\nmethod = \"corners\"\nseed = 7\ni0_a = { dist = \"uniform\", rel = 0.01 }\n",
    );
    let o = run(&["sweep", "c.toml", "--dry-run"], d);
    refused_terse(
        &o,
        "corners with seed",
        &[
            "c.toml",
            "line 6",
            "[uncertain] seed",
            "corners",
            "remove it",
        ],
        &[],
    );
}

/// Issue 22: `linear --force / --t-end / --clearance / --unbalance-scale` (and the other case
/// flags the linearised loop never reads) were accepted and did nothing; each is refused,
/// naming the flag and why. The library test `ignored_flags_change_nothing` shows that each
/// really changes no number of the analysis.
#[test]
fn linear_refuses_the_case_flags_it_never_reads() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    for flags in [
        &["--force", "5"][..],
        &["--t-end", "1"][..],
        &["--clearance", "5e-4"][..],
        &["--unbalance-scale", "3"][..],
        &["--t-step", "0.02"][..],
        &["--balance-grade", "40"][..],
        &["--n-cells", "8"][..],
        &["--i-sat", "20"][..],
        &["--v-dc", "48", "--l-coil", "5e-3"][..],
        &["--youngs-modulus", "1e11"][..],
    ] {
        let mut a = vec!["linear"];
        a.extend_from_slice(flags);
        refused_terse(
            &run(&a, d),
            &format!("{a:?}"),
            &[flags[0], "does nothing in `linear`", "drop it"],
            &[],
        );
    }
    for fine in [
        &["--rpm", "6000"][..],
        &["--delay", "2e-5", "--dt", "1e-5"][..],
    ] {
        let mut a = vec!["linear"];
        a.extend_from_slice(fine);
        let o = run(&a, d);
        println!("{a:?}: exit {:?}", o.status.code());
        assert!(o.status.success(), "{a:?}: {}", err(&o));
    }
}

/// `linear --bode STEM` replaced STEM.png/.svg/.csv silently and wrote `..png` for `--bode .`
/// and `s/.png` for `--bode s/`: an existing file is refused unless `--overwrite` (as
/// `simulate --out`), and a STEM that is `.`, `..`, ends in `/` or is a folder is refused;
/// nothing is written by a refusal.
#[test]
fn bode_refuses_existing_files_and_folder_stems() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::create_dir(d.join("s")).unwrap();
    let o = run(&["linear", "--bode", "b"], d);
    assert!(o.status.success(), "{}", err(&o));
    let csv = std::fs::read(d.join("b.csv")).unwrap();
    std::fs::write(d.join("b.csv"), "mine\n").unwrap();
    let before = names(d);
    let o = run(&["linear", "--bode", "b"], d);
    refused_terse(
        &o,
        "--bode b again",
        &["b.png", "exists", "--overwrite"],
        &[],
    );
    assert_eq!(std::fs::read(d.join("b.csv")).unwrap(), b"mine\n");
    for stem in [".", "..", "s/", "s", "./"] {
        let o = run(&["linear", "--bode", stem], d);
        refused_terse(
            &o,
            &format!("--bode {stem}"),
            &[&format!("--bode {stem}"), "file-name prefix"],
            &[],
        );
    }
    // the picture writer's raw error for a missing folder (ImageError(IoError(...)))
    refused_terse(
        &run(&["linear", "--bode", "nodir/s"], d),
        "--bode nodir/s",
        &["--bode nodir/s", "the folder nodir does not exist"],
        &["ImageError"],
    );
    assert_eq!(names(d), before, "nothing written by a refusal");
    assert!(names(&d.join("s")).is_empty(), "nothing written in s/");
    let o = run(&["linear", "--overwrite"], d);
    refused_terse(
        &o,
        "--overwrite without --bode",
        &["--overwrite", "--bode"],
        &[],
    );
    let o = run(&["linear", "--bode", "b", "--overwrite"], d);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read(d.join("b.csv")).unwrap(), csv, "replaced");
}

/// Messages that blamed an input never given: `boundary --rel-tol 1e-300` printed a 300-digit
/// decimal; `--axis p_a_per_m --to 2e9` blamed `--p = 1.000002e9` and `--axis i0_a --to 20`
/// blamed `--i0 = 10.5`: the end given (`--to`) is named, in its own spelling.
#[test]
fn boundary_names_the_end_given() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let line = |axis: &str, from: &str, to: &str, extra: &[&str]| {
        let mut a = vec![
            "boundary", "--axis", axis, "--from", from, "--to", to, "--on", "outcome",
        ];
        a.extend_from_slice(extra);
        a.extend(["--t-end", "0.02", "--backend", "cpu", "--quiet"]);
        run(&a, d)
    };
    refused_terse(
        &line("p_a_per_m", "4000", "20000", &["--rel-tol", "1e-300"]),
        "--rel-tol 1e-300",
        &["--rel-tol 1e-300"],
        &[],
    );
    refused_terse(
        &line("p_a_per_m", "4000", "2e9", &[]),
        "--to 2e9",
        &["--to 2e9", "p_a_per_m = 1.000002e9", "[-1e9, 1e9]"],
        &["(--p)"],
    );
    refused_terse(
        &line("i0_a", "1", "20", &[]),
        "--axis i0_a --to 20",
        &["--to 20", "i0_a = 10.5"],
        &["(--i0)"],
    );
    refused_terse(
        &line("p_a_per_m", "2e9", "4000", &[]),
        "--from 2e9",
        &["--from 2e9", "p_a_per_m = 2e9"],
        &["(--p)"],
    );
}

/// An `[uncertain] dt_s` draw that breaks the rule "t_end_s a whole number of dt_s" was blamed
/// on `[base] t_end_s`; the draw is named.
#[test]
fn an_uncertain_draw_is_blamed_for_the_rule_it_breaks() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    write(
        d,
        "u.toml",
        "name = \"u\"\n[base]\nt_end_s = 0.02\n[uncertain]\nmethod = \"random\"\nsamples = 4\nseed = 1\ndt_s = { dist = \"uniform\", rel = 0.3 }\n",
    );
    let o = run(&["sweep", "u.toml", "--dry-run"], d);
    refused_terse(
        &o,
        "uncertain dt_s draw",
        &["u.toml", "line 8", "[uncertain] dt_s", "t_end_s"],
        &["[base] t_end_s"],
    );
}

/// A garbage designs.csv (no p_touchdown column) was blamed on `--column`, which was not
/// given: the file is named. A `--column` given and missing still names the flag.
#[test]
fn a_damaged_designs_csv_is_blamed_not_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    write(
        d,
        "dm.toml",
        "name = \"dm\"\nmaps = [[\"p_a_per_m\", \"force_n\"]]\n[base]\nt_end_s = 0.02\n\
         [[axis]]\nparam = \"p_a_per_m\"\nvalues = [8000.0, 16000.0]\n\
         [[axis]]\nparam = \"force_n\"\nvalues = [100.0, 400.0]\n\
         [uncertain]\nmethod = \"random\"\nsamples = 2\nseed = 3\ni0_a = { dist = \"uniform\", rel = 0.1 }\n",
    );
    let o = run(
        &[
            "sweep",
            "dm.toml",
            "--out",
            "o",
            "--backend",
            "cpu",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
    write(
        &d.join("o"),
        "designs.csv",
        "design_id,garbage\n0,1\n1,2\n2,3\n3,4\n",
    );
    let o = run(&["plot", "o", "--out", "p"], d);
    refused_terse(
        &o,
        "garbage designs.csv",
        &["designs.csv", "no column p_touchdown", "damaged"],
        &["--column"],
    );
    let o = run(&["plot", "o", "--out", "p", "--column", "nope"], d);
    refused_terse(&o, "--column nope", &["--column nope", "garbage"], &[]);
    assert!(!d.join("p").exists());
}

/// `sweep --dry-run` of a grid at exactly the case limit (10^4 x 10^4) resolved every case
/// (over 60 s, no output); it is checked per axis value and per combination of the values a
/// rule reads together, so it answers in about a second, and a bad case far down the grid
/// (case 5e7, which the walk reached after some 3 minutes) is refused at once, naming it.
#[test]
fn dry_run_of_a_grid_at_the_case_limit_is_quick() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pd = "[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 4000.0, stop = 24000.0, steps = 10000 }\n\
              [[axis]]\nparam = \"d_as_per_m\"\nrange = { start = 20.0, stop = 200.0, steps = 10000 }\n";
    write(d, "big.toml", &format!("name = \"big\"\n{pd}"));
    let t = Instant::now();
    let o = run(&["sweep", "big.toml", "--dry-run"], d);
    let s = t.elapsed().as_secs_f64();
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    println!(
        "1e4 x 1e4 dry run: {s:.2} s (bar 20 s, was over 60 s):\n{out}{}",
        err(&o)
    );
    assert!(o.status.success(), "{}", err(&o));
    assert!(out.contains("cases=100000000\n"), "{out}");
    assert!(
        out.contains(&format!("case_steps={}\n", 100_000_000u64 * 40_000)),
        "{out}"
    );
    assert!(s < 20.0, "{s} s");
    let o = run(&["sweep", "big.toml", "--dry-run", "--shard", "3/4"], d);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    println!("shard 3/4:\n{out}");
    assert!(
        out.contains("cases=25000000\ncase_steps=1000000000000\n"),
        "{out}"
    );
    assert!(out.contains("sweep_case_steps=4000000000000\n"), "{out}");
    // tau_d_s = 2e-6 breaks dt_s <= 2.785 tau_d_s: first at case 5e7 (tau index 1, others 0)
    let head = "[[axis]]\nparam = \"tau_d_s\"\nvalues = [3.3e-3, 2e-6]\n";
    let half = pd.replace("steps = 10000 }\n[[axis]]", "steps = 5000 }\n[[axis]]");
    write(d, "bad.toml", &format!("name = \"bad\"\n{head}{half}"));
    let t = Instant::now();
    let o = run(&["sweep", "bad.toml", "--dry-run"], d);
    let s = t.elapsed().as_secs_f64();
    refused_terse(
        &o,
        &format!("bad case 5e7 ({s:.2} s)"),
        &["bad.toml", "line 2", "tau_d_s", "case 50000000 ("],
        &[],
    );
    assert!(s < 20.0, "{s} s");
    // a value beyond its own range on an axis in no rule: D = 2e7 at index 1 of the last axis
    let free = pd.replace(
        "range = { start = 20.0, stop = 200.0, steps = 10000 }",
        "values = [100.0, 2e7]",
    );
    write(d, "free.toml", &format!("name = \"free\"\n{free}"));
    let o = run(&["sweep", "free.toml", "--dry-run"], d);
    refused_terse(
        &o,
        "D = 2e7",
        &["free.toml", "d_as_per_m", "case 1 (", "2e7"],
        &[],
    );
}

/// Numbers in messages are in short form, as in every parameter message: `--t-end 1e-300`
/// printed 300 digits (the resolved case's rules wrote numbers with `Display`), as did
/// `plot --clearance -1e-300`.
#[test]
fn messages_print_numbers_in_short_form() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    refused_terse(
        &run(&["simulate", "--t-end", "1e-300"], d),
        "--t-end 1e-300",
        &["t_end_s (--t-end) = 1e-300"],
        &[],
    );
    refused_terse(
        &run(&["simulate", "--t-end", "0.0200001"], d),
        "--t-end 0.0200001",
        &["t_end_s (--t-end) = 0.0200001", "dt = 1e-5 s"],
        &[],
    );
    let zeros = vec!["0"; rotorsweep::trace::VALUES_PER_STEP].join(",");
    write(
        d,
        "t.csv",
        &format!("{}\n0,{zeros}\n", rotorsweep::trace::COLUMNS),
    );
    refused_terse(
        &run(&["plot", "t.csv", "--clearance=-1e-300", "--out", "o"], d),
        "--clearance -1e-300",
        &["--clearance -1e-300"],
        &[],
    );
    assert!(!d.join("o").exists(), "no folder made by a refusal");
}

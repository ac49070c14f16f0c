//! `campbell --out DIR` (issue 22 items 3 and 5) run as a user would: a folder that is not
//! empty is refused unless `--overwrite` (the old main replaced `campbell.csv` in it, exit 0),
//! a sweep folder always; a run that fails midway (a file-size limit standing in for a full
//! disk) leaves nothing, not even an empty folder, and names the output, not a temporary
//! name; flags that do nothing for a Campbell diagram and speed ranges that give no speeds or
//! negative ones are refused, exit 2, naming the input.

use std::path::Path;
use std::process::Output;

mod common;
use common::{err, names, refused, rotorsweep_in as rotorsweep, run_limited};

const FAST: [&str; 4] = ["--material", "linear", "--rpm-range", "0:6000:1000"];

fn campbell(extra: &[&str], dir: &Path) -> Output {
    let mut a = vec!["campbell"];
    a.extend(FAST);
    a.extend(extra);
    rotorsweep(&a, dir)
}

/// A folder that is not empty: refused, exit 2, nothing in it changed (the old main wrote its
/// five files next to `keep.txt`, exit 0); `--overwrite` replaces the Campbell files and keeps
/// the rest; a finished sweep folder is refused with or without `--overwrite`.
#[test]
fn out_folder_with_files_is_refused_unless_overwrite_and_a_sweep_folder_always() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("c")).unwrap();
    std::fs::write(d.join("c/keep.txt"), "mine").unwrap();
    std::fs::write(d.join("c/campbell.csv"), "old").unwrap();
    let o = campbell(&["--out", "c"], d);
    refused(
        &o,
        "campbell into a folder with files",
        &["--out c", "not empty", "--overwrite"],
    );
    assert_eq!(names(&d.join("c")), ["campbell.csv", "keep.txt"]);
    assert_eq!(
        std::fs::read_to_string(d.join("c/campbell.csv")).unwrap(),
        "old"
    );
    let o = campbell(&["--out", "c", "--overwrite"], d);
    assert!(o.status.success(), "{}", err(&o));
    let csv = std::fs::read_to_string(d.join("c/campbell.csv")).unwrap();
    assert!(csv.starts_with("rpm,") && csv.lines().count() > 7, "{csv}");
    assert_eq!(
        std::fs::read_to_string(d.join("c/keep.txt")).unwrap(),
        "mine"
    );
    println!("after --overwrite: {:?}", names(&d.join("c")));
    // the same diagram as into a fresh folder, byte for byte
    let o = campbell(&["--out", "fresh"], d);
    assert!(o.status.success(), "{}", err(&o));
    for f in ["campbell.csv", "critical_speeds.csv", "shell_modes.csv"] {
        assert_eq!(
            std::fs::read(d.join("c").join(f)).unwrap(),
            std::fs::read(d.join("fresh").join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(
        !names(d).iter().any(|n| n.contains(".tmp-")),
        "{:?}",
        names(d)
    );

    std::fs::write(
        d.join("tiny.toml"),
        "name = \"tiny\"\n[base]\nt_end_s = 0.02\n[[axis]]\nparam = \"p_a_per_m\"\nvalues = [12039.0, 14000.0]\n",
    )
    .unwrap();
    let o = rotorsweep(
        &[
            "sweep",
            "tiny.toml",
            "--out",
            "s",
            "--backend",
            "cpu",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
    let before = names(&d.join("s"));
    for extra in [&[][..], &["--overwrite"][..]] {
        let mut a = vec!["--out", "s"];
        a.extend(extra);
        let o = campbell(&a, d);
        refused(
            &o,
            &format!("campbell into a sweep folder {extra:?}"),
            &["--out s", "state.json"],
        );
        assert_eq!(names(&d.join("s")), before);
    }
}

/// A failed write (the file-size limit RLIMIT_FSIZE of 4 kB, as a full disk: every picture is
/// larger) leaves no folder behind, not even the folders above `--out` that the run created,
/// and the error names the output, not the temporary folder. The old main left an empty
/// `campbell` folder (measured on a 64 kB tmpfs: `c/` empty, exit 1).
#[test]
fn a_failed_write_leaves_nothing_and_names_the_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for out in ["c", "a/b/c"] {
        let mut args = vec!["campbell"];
        args.extend(FAST);
        args.extend(["--out", out]);
        let o = run_limited(&args, d, 4096);
        let e = err(&o);
        println!(
            "--out {out} with a 4 kB file limit: exit {:?}: {}",
            o.status.code(),
            e.trim()
        );
        assert!(!o.status.success());
        assert!(e.contains(&format!("{out}/")), "{e}");
        assert!(!e.contains(".tmp-"), "{e}");
        assert_eq!(names(d), Vec::<String>::new(), "left behind");
    }
}

/// Flags that change nothing in the diagram (each measured: campbell.csv and shell_modes.csv
/// byte-identical with and without it on the old main, which accepted them, exit 0): refused,
/// exit 2, naming the flag and why; nothing written.
#[test]
fn flags_that_do_nothing_for_campbell_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (flag, value, why) in [
        ("--rpm", "5000", "--rpm-range"),
        ("--t-end", "1", "time-domain"),
        ("--force", "300", "time-domain"),
        ("--scenario", "unbalance", "every time-domain scenario"),
        ("--t-step", "0.02", "time-domain"),
        ("--clearance", "5e-4", "time-domain"),
        ("--unbalance-scale", "2", "time-domain"),
        ("--balance-grade", "2.5", "time-domain"),
        ("--n-cells", "16", "time-domain"),
    ] {
        let o = campbell(&[flag, value, "--out", "c"], d);
        refused(
            &o,
            &format!("campbell {flag} {value}"),
            &[&format!("{flag} {value}"), "does nothing for campbell", why],
        );
    }
    // a value still counts first: a bad one is named as by every command
    let o = campbell(&["--t-end", "-1", "--out", "c"], d);
    refused(&o, "campbell --t-end -1", &["--t-end"]);
    assert_eq!(names(d), Vec::<String>::new());
}

/// `--rpm-range 0:100:1e-300` wrapped the count of speeds to 0 and wrote a header-only CSV
/// (exit 0); `-100:100:10` was read as the flag `-1` ("unexpected argument"); `0:1e300:1e298`
/// drew speeds beyond the `rpm` parameter's 1e6. Each refused,
/// exit 2, naming `--rpm-range` and the reason; nothing written.
#[test]
fn rpm_ranges_without_speeds_or_with_negative_ones_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (range, needles) in [
        (
            "0:100:1e-300",
            &[
                "--rpm-range \"0:100:1e-300\"",
                "speeds",
                "STEP must be at least",
            ][..],
        ),
        ("0:100:1e-3", &["1.0000e5 speeds", "at most 10000"][..]),
        (
            "-100:100:10",
            &[
                "--rpm-range \"-100:100:10\"",
                "negative speed: LO = -100 rpm",
            ][..],
        ),
        ("0:-5:1", &["negative speed: HI = -5 rpm"][..]),
        ("0:inf:1", &["finite"][..]),
        // speeds beyond the rpm parameter's range (it drew 0:1e300:1e298, exit 0)
        (
            "0:1e300:1e298",
            &["HI = 1e300 rpm is outside the range of the rpm parameter"][..],
        ),
    ] {
        let o = rotorsweep(
            &[
                "campbell",
                "--material",
                "linear",
                "--rpm-range",
                range,
                "--out",
                "c",
            ],
            d,
        );
        let e = refused(&o, &format!("--rpm-range {range}"), needles);
        assert!(!e.contains("unexpected argument"), "{e}");
    }
    assert_eq!(names(d), Vec::<String>::new());
    // the largest range allowed still runs: 10000 speeds
    let o = rotorsweep(
        &[
            "campbell",
            "--material",
            "linear",
            "--rpm-range",
            "0:9999:1",
            "--out",
            "c",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
    let rows: std::collections::BTreeSet<String> =
        std::fs::read_to_string(d.join("c/campbell.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().to_string())
            .collect();
    println!("0:9999:1: {} speeds", rows.len());
    assert_eq!(rows.len(), 10000);
}

/// `--engine-orders`: a bad list is refused, exit 2, naming the flag and what is allowed, and
/// nothing written; `--engine-orders 3` writes only 3x crossings, which the run prints
/// (the cylindrical mode of the linear material, 26.58 Hz, meets 3x at 60 x 26.58 / 3 =
/// 531.5 rpm, forward and backward).
#[test]
fn engine_orders_are_parsed_refused_and_used() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (list, needle) in [
        ("0", "0 is outside 1 to 100"),
        ("1,x", "\"x\" is not a whole number"),
        ("2,2", "2 is given twice"),
        ("", "is not a whole number"),
        ("101", "outside 1 to 100"),
    ] {
        let o = campbell(&["--engine-orders", list, "--out", "c"], d);
        refused(
            &o,
            &format!("--engine-orders {list:?}"),
            &[&format!("--engine-orders {list:?}"), needle, "allowed"],
        );
    }
    assert_eq!(names(d), Vec::<String>::new());
    let o = campbell(&["--engine-orders", "3", "--out", "c"], d);
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    println!("{out}");
    let csv = std::fs::read_to_string(d.join("c/critical_speeds.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r[3] == "3"), "{csv}");
    let cyl: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] == "rotor" && r[1] == "cylindrical")
        .map(|r| r[4].parse().unwrap())
        .collect();
    println!("3x cylindrical crossings {cyl:?} rpm, expected 531.51 rpm twice");
    assert_eq!(cyl.len(), 2);
    assert!(cyl.iter().all(|r| (r - 531.51).abs() < 0.01));
    assert_eq!(
        out.lines()
            .filter(|l| l.starts_with("critical speed:"))
            .count(),
        rows.len()
    );
    assert!(out.contains("rpm on 3x (rotor cylindrical mode, forward whirl"));
}

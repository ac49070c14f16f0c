//! `rotorsweep paper` (issue 5): on the CPU it writes REPORT.md with one verdict row per paper
//! number or statement, the CSVs and the pictures; an existing non-empty --out is refused.
//! Issue 22 item 3: a run that fails midway leaves only `OUT.partial`, and `--resume` finishes
//! it to the REPORT.md of an uninterrupted run.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::{Mutex, OnceLock};

fn paper(args: &[&str], dir: &Path) -> Output {
    common::bin()
        .arg("paper")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// One uninterrupted `paper --backend cpu` run into `<tmp>/p`, shared by the tests of this file
/// (a run takes a minute or two); the last test that uses it removes it.
static REFERENCE: OnceLock<(PathBuf, String)> = OnceLock::new();
static USERS_LEFT: Mutex<usize> = Mutex::new(2);

fn reference() -> &'static (PathBuf, String) {
    REFERENCE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap().keep();
        let t = std::time::Instant::now();
        let o = paper(&["--out", "p", "--backend", "cpu", "--quiet"], &dir);
        let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
        println!("{stdout}(took {:.1} s)", t.elapsed().as_secs_f64());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (dir, stdout)
    })
}

/// Called by each user of [`reference`] when done with it.
fn release_reference() {
    let mut n = USERS_LEFT.lock().unwrap_or_else(|e| e.into_inner());
    *n -= 1;
    if *n == 0
        && let Some((dir, _)) = REFERENCE.get()
    {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn paper_writes_report_pictures_and_data() {
    let (root, _) = reference();
    let dir = tempfile::tempdir().unwrap();
    let p = root.join("p");
    let report = std::fs::read_to_string(p.join("REPORT.md")).unwrap();
    let rows = report
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| source") && !l.starts_with("| ---"))
        .count();
    let yes = report.lines().filter(|l| l.contains("| agrees |")).count();
    println!("REPORT.md: {rows} verdict rows, {yes} agree");
    assert!(rows >= 20, "{rows} rows");
    for must in [
        "Table 4: mass m",
        "300 N the coil current saturates at 10 A",
        "larger orbit is at bearing B",
        "n_cells 16 vs 4",
        "beta x P",
        "Fig. 4: von Mises stress against radius",
        "Campbell diagram of the design point",
        "300 N touchdown boundary in P x D",
    ] {
        assert!(report.contains(must), "REPORT.md lacks {must:?}");
    }
    for f in [
        "fig03_design.png",
        "fig04_stress.png",
        "campbell/campbell.png",
        "campbell/shell_modes.csv",
        "fig09_loop.svg",
        "fig11_step_response.png",
        "fig12_currents.png",
        "fig13_steady_state.png",
        "fig14_unbalance.png",
        "paper_gains_16/map_p_a_per_m__d_as_per_m.png",
        "paper_beta_gains/map_beta__p_a_per_m.png",
        "paper_boundary.png",
        "paper_boundary/boundary_p_a_per_m__d_as_per_m__outcome.csv",
        "paper_boundary_d111/cases.csv",
        "paper_step/cases.csv",
        "loop.csv",
        "trace_step_ja_100n.csv",
    ] {
        let m = std::fs::metadata(p.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(m.len() > 500, "{f} is {} bytes", m.len());
    }
    // issue 30: the engine-order crossings by root finding, rotor modes in the Campbell row
    // (the backward conical 1x crossing at 434 rpm that the 250 rpm grid missed) and the shell
    // branches' crossings in their own row (1x at 15822 and 17174 rpm)
    let campbell = report
        .lines()
        .find(|l| l.contains("Campbell diagram of the design point"))
        .unwrap();
    println!("{campbell}");
    assert!(
        campbell.contains("1x: 434 (backward conical)"),
        "{campbell}"
    );
    let shell = report
        .lines()
        .find(|l| l.contains("shell-mode branches against the engine orders"))
        .expect("the shell crossings row");
    println!("{shell}");
    for must in [
        "1x: 15822 (n2 pure radial BW), 17174 (n2 radial shearing BW)",
        "2x: 9835 (n2 pure radial BW)",
        "4x: 5766 (n2 pure radial BW)",
    ] {
        assert!(shell.contains(must), "{must:?} not in {shell}");
    }
    let csv = std::fs::read_to_string(p.join("campbell/critical_speeds.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.starts_with("shell,n2_pure_radial,backward,1,15822."))
    );
    // the table's design rows agree with the paper (Tables 2 and 4)
    for row in [
        "Table 4: mass m",
        "Table 4: polar inertia",
        "Table 4: transversal inertia",
        "maximum speed",
        "Fig. 4: von Mises stress against radius",
    ] {
        let line = report.lines().find(|l| l.contains(row)).unwrap();
        assert!(line.contains("| agrees |"), "{line}");
    }
    cited_files_exist_and_hold_the_numbers(&p, &report);
    rows_print_only_numbers_their_files_hold(&p, &report);
    pictures_line_counts_the_written_pngs(&p, &root_stdout());
    // the finished folder holds no trace of its working name
    assert!(!root.join("p.partial").exists());
    // refusing a non-empty folder: exit 2, nothing changed
    std::fs::create_dir(dir.path().join("p")).unwrap();
    std::fs::write(dir.path().join("p/keep.txt"), "mine").unwrap();
    let o = paper(&["--out", "p", "--backend", "cpu"], dir.path());
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--out"));
    assert_eq!(std::fs::read_dir(dir.path().join("p")).unwrap().count(), 1);
    assert!(!dir.path().join("p.partial").exists());
    release_reference();
}

fn root_stdout() -> String {
    reference().1.clone()
}

/// A CSV as rows of (column -> text); quotes around a cell dropped.
fn csv_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|_| panic!("{}", path.display()));
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(|c| c.trim_matches('"').to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::HashMap<String, String>, c: &str) -> f64 {
    row[c]
        .parse()
        .unwrap_or_else(|_| panic!("{c}: {:?}", row[c]))
}

/// The report line whose source starts with `source`.
fn line<'a>(report: &'a str, source: &str) -> &'a str {
    report
        .lines()
        .find(|l| l.starts_with(&format!("| {source}")))
        .unwrap_or_else(|| panic!("no row {source:?}"))
}

/// Issue 30: every file a row names (a `.csv` or `.png` in its cells) is in the folder, and
/// the numbers of a few rows, as REPORT.md prints them, are the cited files' numbers rounded
/// as printed.
fn cited_files_exist_and_hold_the_numbers(p: &Path, report: &str) {
    let mut cited = 0;
    for l in report.lines().filter(|l| l.starts_with("| ")) {
        for w in l.split(|c: char| c.is_whitespace() || "()[];|,".contains(c)) {
            let w = w.trim_end_matches(':');
            if (w.ends_with(".csv") || w.ends_with(".png")) && !w.starts_with("docs/") {
                assert!(
                    p.join(w).is_file(),
                    "{w} cited in REPORT.md is missing: {l}"
                );
                cited += 1;
            }
        }
    }
    println!("{cited} file citations in REPORT.md, all present");
    // Fig. 13: residual share, total force and current per force
    let f13 = csv_rows(&p.join("fig13_steady_state.csv"));
    let res = line(report, "Sec. 5.1, Fig. 13a: the most loaded magnet");
    let tot = line(report, "Sec. 5.1, Fig. 13a: the JA total force");
    let cur = line(report, "Sec. 5.1, Fig. 13b: steady current lower");
    for r in &f13 {
        let f = num(r, "force_n");
        let want = format!("{:.2} at {f:.0} N", num(r, "residual_share_ja"));
        assert!(res.contains(&want), "{want} not in {res}");
        let want = format!(
            "{f:.0} N: {:.1} vs {:.1} N ({:+.1}%)",
            num(r, "total_force_ja_n"),
            num(r, "total_force_linear_n"),
            100.0 * num(r, "total_force_rel_diff")
        );
        assert!(tot.contains(&want), "{want} not in {tot}");
        let want = format!(
            "{f:.0} N: {:.2} vs {:.2} A",
            num(r, "current_ja_a"),
            num(r, "current_linear_a")
        );
        assert!(cur.contains(&want), "{want} not in {cur}");
    }
    // the realistic chain's stable areas, from both maps
    let stable = |rows: &[std::collections::HashMap<String, String>]| {
        rows.iter().filter(|r| r["outcome"] == "stable").count()
    };
    let ideal = stable(&csv_rows(&p.join("realistic_gains/ideal_chain_map.csv")));
    let real = stable(&csv_rows(&p.join("realistic_gains/cases.csv")));
    let rl = line(report, "Beyond the paper: sensor low-pass");
    println!("realistic row: ideal {ideal} cells, realistic {real} cells");
    assert!(rl.contains(&format!("ideal {ideal} cells")), "{rl}");
    assert!(rl.contains(&format!("realistic {real} cells")), "{rl}");
    // the design point's mass; the traced unbalance orbit and step peak
    let d = csv_rows(&p.join("design_point.csv"));
    let m = d.iter().find(|r| r["row"] == "Table 4: mass m").unwrap();
    let want = format!("{:.4} kg", num(m, "measured"));
    assert!(line(report, "Table 4: mass m").contains(&want), "{want}");
    let u = &csv_rows(&p.join("trace_unbalance_metrics.csv"))[0];
    let want = format!(
        "final orbit A {:.1} µm, B {:.1} µm",
        1e6 * num(u, "final_orbit_a_m"),
        1e6 * num(u, "final_orbit_b_m")
    );
    assert!(report.contains(&want), "{want}");
    let s = csv_rows(&p.join("trace_step_metrics.csv"));
    let want = format!(
        "peak x_A {:.3} mm (JA) vs {:.3} mm (linear)",
        1e3 * num(&s[2], "peak_x_a_m"),
        1e3 * num(&s[3], "peak_x_a_m")
    );
    assert!(report.contains(&want), "{want}");
    println!(
        "numbers of the Fig. 13, realistic, design, unbalance and step rows found in their files"
    );
}

/// Issue 30: `pictures=N` on stdout is the number of PNG files the run wrote.
fn pictures_line_counts_the_written_pngs(p: &Path, stdout: &str) {
    let mut n = 0;
    let mut todo = vec![p.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let f = e.unwrap().path();
            if f.is_dir() {
                todo.push(f);
            } else if f.extension().is_some_and(|x| x == "png") {
                n += 1;
            }
        }
    }
    println!("{n} PNG files written; stdout: {stdout}");
    assert!(
        stdout.lines().any(|l| l == format!("pictures={n}")),
        "{stdout}"
    );
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("verdicts=") && l.contains(" paper statements: ")),
        "{stdout}"
    );
}

/// Waits until `path` exists (panics naming it after `limit_s`, or when `child` ended).
fn wait_for(path: &Path, child: &mut std::process::Child, limit_s: f64) {
    let t = std::time::Instant::now();
    while !path.exists() {
        if let Ok(Some(s)) = child.try_wait() {
            panic!("paper ended ({s:?}) before {} appeared", path.display());
        }
        assert!(
            t.elapsed().as_secs_f64() < limit_s,
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// A `paper` run killed (SIGKILL) while its second sweep runs leaves `q.partial` and no `q`;
/// a second `paper` on the same --out while the first runs is refused (exit 2, in use); after
/// the kill a rerun without --resume is refused, naming `q.partial` and --resume (the old main
/// left a `q` without REPORT.md and refused every rerun until it was deleted by hand); the
/// rerun with --resume finishes, and its REPORT.md equals the uninterrupted run's byte for byte
/// (REPORT.md has no timing lines: verdicts, the path, the version, the pictures), as do the
/// finished sweep's cases.csv and the resumed one's.
#[test]
fn a_killed_paper_run_resumes_to_the_same_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut child = common::bin()
        .args(["paper", "--out", "q", "--backend", "cpu", "--quiet"])
        .current_dir(d)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(
        &d.join("q.partial/paper_unbalance/state.json"),
        &mut child,
        600.0,
    );
    for extra in [&[][..], &["--resume"][..]] {
        let mut a = vec!["--out", "q", "--backend", "cpu", "--quiet"];
        a.extend(extra);
        let o = paper(&a, d);
        let e = String::from_utf8_lossy(&o.stderr);
        println!(
            "a second paper {extra:?} while the first runs: exit {:?}: {}",
            o.status.code(),
            e.trim()
        );
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(
            e.contains("q.partial: in use by another rotorsweep (pid "),
            "{e}"
        );
    }
    child.kill().unwrap();
    let killed = child.wait_with_output().unwrap();
    println!("killed: {:?}", killed.status);
    assert!(!d.join("q").exists(), "a half folder q was left");
    assert!(!d.join("q.partial/REPORT.md").exists());
    let o = paper(&["--out", "q", "--backend", "cpu", "--quiet"], d);
    let e = String::from_utf8_lossy(&o.stderr);
    println!(
        "rerun without --resume: exit {:?}: {}",
        o.status.code(),
        e.trim()
    );
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("q.partial: holds an unfinished run") && e.contains("--resume"),
        "{e}"
    );
    let t = std::time::Instant::now();
    let o = paper(
        &["--out", "q", "--backend", "cpu", "--quiet", "--resume"],
        d,
    );
    println!(
        "--resume: exit {:?} in {:.1} s: {}",
        o.status.code(),
        t.elapsed().as_secs_f64(),
        String::from_utf8_lossy(&o.stdout).trim()
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!d.join("q.partial").exists());
    let (root, stdout) = reference();
    let want = std::fs::read(root.join("p/REPORT.md")).unwrap();
    let got = std::fs::read(d.join("q/REPORT.md")).unwrap();
    println!(
        "REPORT.md: {} bytes uninterrupted, {} resumed",
        want.len(),
        got.len()
    );
    assert!(got == want, "REPORT.md of the resumed run differs");
    for f in [
        "paper_step/cases.csv",
        "paper_unbalance/cases.csv",
        "paper_boundary/cases.csv",
    ] {
        assert!(
            std::fs::read(root.join("p").join(f)).unwrap()
                == std::fs::read(d.join("q").join(f)).unwrap(),
            "{f} differs"
        );
    }
    // the same verdict lines on stdout, apart from the folder and the wall time
    let lines = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| !l.starts_with("wall_s=") && !l.starts_with("report="))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(lines(stdout), lines(&String::from_utf8_lossy(&o.stdout)));
    release_reference();
}

/// The cells of a REPORT.md table line (a `\|` inside a cell is not a separator).
fn cells(line: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut prev = ' ';
    for c in line.chars() {
        if c == '|' && prev != '\\' {
            out.push(String::new());
        } else {
            out.last_mut().unwrap().push(c);
        }
        prev = c;
    }
    out.iter().map(|c| c.trim().to_string()).collect()
}

/// The numbers of `text` as printed (`-13.2`, `0.0027`, `5967`, `5.2e-5`), leaving out the
/// digits of names (`paper_gains_16`, `n2`, `§10`, `ISO 14839-3`) and lone digits (`n = 2`,
/// `1x`).
fn printed_numbers(text: &str) -> Vec<String> {
    let text = text.replace("ISO 14839-3", "ISO");
    let c: Vec<char> = text.chars().collect();
    let at = |k: usize| c.get(k).copied().unwrap_or(' ');
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let before = if i > 0 { c[i - 1] } else { ' ' };
        if !c[i].is_ascii_digit() {
            i += 1;
            continue;
        }
        if before.is_alphanumeric() || "_.§/".contains(before) {
            // the digits of a name
            while at(i).is_alphanumeric() || at(i) == '_' {
                i += 1;
            }
            continue;
        }
        let start = i;
        while at(i).is_ascii_digit() || (at(i) == '.' && at(i + 1).is_ascii_digit()) {
            i += 1;
        }
        if at(i) == 'e'
            && (at(i + 1).is_ascii_digit() || (at(i + 1) == '-' && at(i + 2).is_ascii_digit()))
        {
            i += 2;
            while at(i).is_ascii_digit() {
                i += 1;
            }
        }
        let t: String = c[start..i].iter().collect();
        // a minus sign, not the dash of a range like 5967-17990
        let neg = before == '-' && (start < 2 || " (".contains(c[start - 2]));
        if t.contains(['.', 'e']) || t.len() > 1 {
            out.push(if neg { format!("-{t}") } else { t });
        }
    }
    out
}

/// Whether `v`, times one of `scales`, is `printed` rounded to its digits.
fn prints_as(v: f64, printed: &str, scales: &[f64]) -> bool {
    scales.iter().any(|s| {
        let x = v * s;
        match printed.split_once('e') {
            Some((m, _)) => {
                let d = m.split_once('.').map_or(0, |(_, f)| f.len());
                format!("{x:.d$e}") == printed
            }
            None => {
                let d = printed.split_once('.').map_or(0, |(_, f)| f.len());
                format!("{x:.d$}") == printed
            }
        }
    })
}

/// What a row may print a file's number in: as is, milli, micro, per cent, kilo (`m` as mm
/// and µm, a fraction as %, N as kN).
const FILE_UNITS: [f64; 5] = [1.0, 1e3, 1e6, 1e2, 1e-3];

/// Issue 30: every number a REPORT.md row prints is in a file of the folder: in the files the
/// row names, or in `report_numbers.csv` (what the rows compute themselves) under the row's
/// source. Each printed number must equal one of them, in one of the printed units, rounded
/// to the digits printed.
fn rows_print_only_numbers_their_files_hold(p: &Path, report: &str) {
    // the matcher: rounding as printed, not nearness
    assert!(prints_as(586.7347, "586.7", &[1.0]) && !prints_as(586.7347, "586.8", &[1.0]));
    assert!(prints_as(5.2e-5, "5.2e-5", &[1.0]) && !prints_as(5.2e-5, "52", &[1.0]));
    assert!(prints_as(0.000344, "0.344", &FILE_UNITS));
    assert_eq!(
        printed_numbers("max Re -13.2 1/s, 5967-17990 rpm (paper_gains_16/cases.csv, n2, 1x)"),
        ["-13.2", "5967", "17990"]
    );
    let mut own: std::collections::HashMap<String, Vec<f64>> = Default::default();
    let mut rd = csv::Reader::from_path(p.join("report_numbers.csv")).unwrap();
    assert_eq!(
        rd.headers().unwrap().iter().collect::<Vec<_>>(),
        ["row", "quantity", "value", "unit"]
    );
    let mut lines = 0;
    for r in rd.records() {
        let r = r.unwrap();
        lines += 1;
        if let Ok(v) = r[2].parse::<f64>() {
            own.entry(r[0].to_string()).or_default().push(v);
        }
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (mut rows, mut checked, mut citing) = (0, 0, 0);
    for l in report
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| source") && !l.starts_with("| ---"))
    {
        let c = cells(l);
        let (source, measured) = (&c[1], &c[3]);
        // the row's own numbers are in the unit it prints; a file's in the file's unit
        let recorded = own.get(source).cloned().unwrap_or_default();
        assert_eq!(
            measured.contains("report_numbers.csv"),
            !recorded.is_empty(),
            "{source}: cites report_numbers.csv exactly when the file has numbers of it"
        );
        citing += usize::from(!recorded.is_empty());
        let mut values = Vec::new();
        for w in l.split(|ch: char| ch.is_whitespace() || "()[];,|".contains(ch)) {
            let w = w.trim_end_matches(':');
            if w.ends_with(".csv") && w != "report_numbers.csv" {
                let f = if w.starts_with("docs/") {
                    repo.join(w)
                } else {
                    p.join(w)
                };
                let mut f = csv::Reader::from_path(&f).unwrap_or_else(|e| panic!("{w}: {e}"));
                // a case's id is no measured number (any count below the case count has one)
                let id = f.headers().unwrap().iter().position(|h| h == "case_id");
                for r in f.records() {
                    let r = r.unwrap();
                    values.extend(
                        r.iter()
                            .enumerate()
                            .filter(|&(c, _)| Some(c) != id)
                            .filter_map(|(_, x)| x.parse::<f64>().ok()),
                    );
                }
            }
        }
        for t in printed_numbers(measured) {
            assert!(
                recorded.iter().any(|&v| prints_as(v, &t, &[1.0]))
                    || values.iter().any(|&v| prints_as(v, &t, &FILE_UNITS)),
                "{source}: {t} printed, in no file it names: {measured}"
            );
            checked += 1;
        }
        rows += 1;
    }
    println!(
        "{rows} rows, {checked} printed numbers, each found in the files the row names; report_numbers.csv: {lines} numbers of {citing} rows"
    );
    assert!(
        rows >= 40 && citing >= 15 && checked >= 350,
        "{rows} rows, {citing} cite report_numbers.csv"
    );
}

//! `rotorsweep paper` (issue 5): on the CPU it writes REPORT.md with one verdict row per paper
//! number or statement, the CSVs and the pictures; an existing non-empty --out is refused.

use std::process::Command;

#[test]
fn paper_writes_report_pictures_and_data() {
    let dir = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_rotorsweep"))
        .args(["paper", "--out", "p", "--backend", "cpu", "--quiet"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}(took {:.1} s)", t.elapsed().as_secs_f64());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = dir.path().join("p");
    let report = std::fs::read_to_string(p.join("REPORT.md")).unwrap();
    let rows = report
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| source") && !l.starts_with("| ---"))
        .count();
    let yes = report.lines().filter(|l| l.contains("| yes |")).count();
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
    // the table's design rows agree with the paper (Tables 2 and 4)
    for row in [
        "Table 4: mass m",
        "Table 4: polar inertia",
        "Table 4: transversal inertia",
        "maximum speed",
        "Fig. 4: von Mises stress against radius",
    ] {
        let line = report.lines().find(|l| l.contains(row)).unwrap();
        assert!(line.contains("| yes |"), "{line}");
    }
    // refusing a non-empty folder: exit 2, nothing changed
    let o = Command::new(env!("CARGO_BIN_EXE_rotorsweep"))
        .args(["paper", "--out", "p", "--backend", "cpu"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--out"));
}

//! The `design`, `loop` and `simulate` commands, run as a user would: the real binary in a
//! temporary folder. Bad input must exit with code 2, name the flag and leave no file.

mod common;
use common::{run_in as rotorsweep, stdout};

fn kv(text: &str, key: &str) -> String {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{key}=")))
        .unwrap_or_else(|| panic!("no {key}= in {text}"))
        .to_string()
}

/// `design --format csv` has the documented columns, and the paper rotor's Table 2/4 numbers.
#[test]
fn design_csv_columns_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(
        &[
            "design", "--beta", "0.9", "--height", "0.6", "--format", "csv",
        ],
        dir.path(),
    );
    assert!(o.status.success());
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "beta,r_i_m,h_m,m_kg,ip_kgm2,it_kgm2,ip_over_it,k_shape,burst_rpm,max_rpm,min_rpm,energy_wh,energy_density_wh_per_kg,youngs_modulus_pa,shell_f0_hz,shell_bw_hz,shell_fw_rot_hz,shell_margin"
    );
    let row: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    println!("design row: {row:?}");
    assert!(
        (row[3] - 61.2).abs() < 0.05
            && (row[5] - 2.46).abs() < 0.005
            && (row[10] - 6000.0).abs() < 50.0
    );
    // MODEL.md §10, E = 200 GPa: mode A 486.2 Hz at rest, BW 245.1 Hz (stationary) and fw
    // 365.0 Hz (rotating) at 17,990 rpm, margin 1.62.
    println!(
        "shell: E {} Pa, f0 {} Hz (486.2), bw {} Hz (245.1), fw_rot {} Hz (365.0), margin {} (1.62)",
        row[13], row[14], row[15], row[16], row[17]
    );
    assert_eq!(row[13], 200e9);
    assert!(
        (row[14] - 486.2).abs() < 0.5
            && (row[15] - 245.1).abs() < 0.25
            && (row[16] - 365.0).abs() < 0.4
            && (row[17] - 1.62).abs() < 0.005
    );
    // Every shell frequency scales with sqrt(E): at 450 GPa the margin is 1.5x.
    let o = rotorsweep(
        &[
            "design",
            "--beta",
            "0.9",
            "--youngs-modulus",
            "450e9",
            "--format",
            "csv",
        ],
        dir.path(),
    );
    assert!(o.status.success());
    let m450: f64 = stdout(&o)
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(17)
        .unwrap()
        .parse()
        .unwrap();
    println!(
        "margin at 450 GPa: measured {m450}, expected 1.5 x {}",
        row[17]
    );
    assert!((m450 / row[17] - 1.5).abs() < 1e-9);
    let o = rotorsweep(
        &["design", "--beta-range", "0.5:0.95:0.05", "--format", "csv"],
        dir.path(),
    );
    assert_eq!(stdout(&o).lines().count(), 11, "{}", stdout(&o));
}

/// `loop` prints its fingerprint line and writes the loop CSV ending on +h_max.
#[test]
fn loop_writes_csv_and_fingerprint() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(&["loop", "--out", "loop.csv"], dir.path());
    assert!(o.status.success());
    let text = stdout(&o);
    println!("{text}");
    let b_r: f64 = text
        .split_whitespace()
        .find_map(|t| t.strip_prefix("b_r_t="))
        .unwrap()
        .parse()
        .unwrap();
    assert!(b_r > 0.3);
    let csv = std::fs::read_to_string(dir.path().join("loop.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "h_a_per_m,b_t,m_a_per_m");
    assert!(csv.lines().last().unwrap().starts_with("300000.0,"));
}

/// `simulate` prints every MODEL.md §8 metric and writes the trace with its columns.
#[test]
fn simulate_prints_metrics_and_trace() {
    let dir = tempfile::tempdir().unwrap();
    let o = rotorsweep(
        &[
            "simulate",
            "--scenario",
            "step",
            "--t-end",
            "0.05",
            "--out",
            "t.csv",
            "--every",
            "50",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = stdout(&o);
    for k in [
        "outcome",
        "peak_x_a_m",
        "final_x_a_m",
        "peak_orbit_a_m",
        "peak_orbit_b_m",
        "final_orbit_a_m",
        "final_orbit_b_m",
        "max_current_a",
        "saturated",
        "saturated_fraction",
        "rms_control_current_a",
        "settling_time_s",
        "overshoot_ratio",
        "solve_failures",
        "steps",
        "wall_s",
    ] {
        kv(&text, k);
    }
    assert_eq!(kv(&text, "steps"), "5000");
    let trace = std::fs::read_to_string(dir.path().join("t.csv")).unwrap();
    assert!(trace.starts_with(
        "t_s,x_a_m,x_b_m,y_a_m,y_b_m,f_ax_n,f_bx_n,f_ay_n,f_by_n,i_ax_pos_a,i_ax_neg_a,"
    ));
    assert_eq!(trace.lines().count(), 1 + 100);
}

/// Bad input: exit code 2, a message naming the flag and what is allowed, no output file.
#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--beta", "1.2"], "--beta"),
        (&["--beta", "0"], "--beta"),
        (&["--dt", "0"], "--dt"),
        (&["--dt", "-1e-5"], "--dt"),
        (&["--t-end", "0"], "--t-end"),
        (&["--dt", "3e-5"], "--t-end"),
        (&["--t-step", "0.0100001"], "--t-step"),
        (&["--g0", "0"], "--g0"),
        (&["--turns", "-3"], "--turns"),
        (&["--clearance", "0"], "--clearance"),
        (&["--i-sat", "2"], "--i-sat"),
        (&["--n-cells", "6"], "--n-cells"),
        (&["--n-cells", "0"], "--n-cells"),
        (
            &["--scenario", "unbalance", "--n-cells", "64", "--dt", "1e-3"],
            "--rpm",
        ),
        (&["--material", "steel"], "--material"),
        (&["--scenario", "spin"], "--scenario"),
    ];
    for (args, flag) in cases {
        let mut all = vec!["simulate", "--out", "trace.csv"];
        all.extend_from_slice(args);
        let o = rotorsweep(&all, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{args:?} -> exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            err.contains(flag),
            "{args:?}: message does not name {flag}: {err}"
        );
        assert!(
            err.contains("must be"),
            "{args:?}: message does not say what is allowed: {err}"
        );
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{args:?} left files behind: {left:?}");
    }
    let o = rotorsweep(&["design", "--beta", "1.5"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    for bad in ["-1", "200", "NaN", "1e13"] {
        let o = rotorsweep(&["design", "--youngs-modulus", bad], dir.path());
        assert_eq!(o.status.code(), Some(2), "--youngs-modulus {bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("youngs_modulus_pa") && err.contains("--youngs-modulus"),
            "{err}"
        );
    }
    let o = rotorsweep(&["loop", "--h-max", "-1", "--out", "l.csv"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(!dir.path().join("l.csv").exists());
}

/// Issue 8 item 7, issue 22 item 6: a clean run without `XDG_RUNTIME_DIR` prints no `error:`
/// line (Mesa's device-select Vulkan layer asked the window system for the default GPU, and
/// libwayland complained, for every GPU context: `GpuContext::new` now switches that layer off
/// where the variable is unset). `--backend gpu` opens an instance, which is what printed the
/// lines; `--backend auto` probes the adapters too.
#[test]
fn no_error_lines_without_xdg_runtime_dir() {
    let dir = tempfile::tempdir().unwrap();
    for backend in ["auto", "gpu"] {
        let o = common::bin()
            .args(["simulate", "--backend", backend, "--t-end", "0.02"])
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("NODEVICE_SELECT")
            .current_dir(dir.path())
            .output()
            .expect("run rotorsweep");
        let err = String::from_utf8_lossy(&o.stderr);
        println!("--backend {backend}: stderr without XDG_RUNTIME_DIR: {err:?}");
        if backend == "gpu" && !o.status.success() && std::env::var_os("CI").is_none() {
            println!("SKIPPED --backend gpu (no GPU adapter, CI unset): {err}");
            continue;
        }
        assert!(
            o.status.success(),
            "simulate --backend {backend} failed: {err}"
        );
        assert!(
            !err.lines().any(|l| l.contains("error")),
            "error lines on a clean run (--backend {backend}): {err}"
        );
        assert_eq!(kv(&stdout(&o), "outcome"), "unsettled");
        let out = stdout(&o);
        println!(
            "backend line: {:?}",
            out.lines().find(|l| l.starts_with("backend="))
        );
        // under CI (lavapipe installed) the gpu run must be the GPU's, or it checked nothing
        if backend == "gpu" {
            assert!(
                out.lines().any(|l| l.starts_with("backend=gpu")),
                "--backend gpu did not run on the GPU: {out}"
            );
        }
    }
}

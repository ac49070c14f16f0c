//! Pictures of every sweep (issue 13 items 1-3, 7): maps shaded by any numeric column on a
//! linear or log scale over a robust (2nd-98th percentile) or given range, small multiples
//! over a third axis, and line plots of a 1-D sweep with outcome markers. Each picture is
//! rendered from a real sweep run by the binary, as PNG and SVG, and checked to be non-empty
//! and of the size its layout states; bad picture keys and flags exit 2 before anything runs
//! or is written.
//!
//! Set `ROTORSWEEP_KEEP_PLOTS=DIR` to keep the sweep folders and pictures for looking at.

mod common;

use common::{out_dir, picture, run_at_root as rotorsweep, run_sweep, svg_has};
use std::path::Path;

/// Checks both files of a picture: the PNG is `size(w, h)`-true and has at least
/// `min_colours` colours (something was drawn), the SVG holds every `texts` and has the same
/// size. Returns the PNG's size.
fn check_picture(
    stem: &Path,
    size: impl Fn(u32, u32) -> bool,
    texts: &[&str],
    min_colours: usize,
) -> (u32, u32) {
    let ((w, h, n), svg, text) = picture(stem);
    assert!(
        size(w, h),
        "{}: {w} x {h} is not the stated size",
        stem.display()
    );
    assert!(n >= min_colours, "only {n} colours: nothing drawn?");
    assert!(
        text.starts_with(&format!("<svg width=\"{w}\" height=\"{h}\"")),
        "{}: not an SVG of {w} x {h}",
        svg.display()
    );
    svg_has(&svg, &text, texts);
    (w, h)
}

/// P x D x F, 3 x 2 x 3 short JA steps: touchdown at low P, unsettled at low D.
const GRID3: &str = r#"name = "grid3"
scenario = "step"
maps = [
  ["p_a_per_m", "d_as_per_m"],
  { axes = ["p_a_per_m", "d_as_per_m"], shade = "max_current_a", scale = "log", range = [2.0, 10.0], panels = "force_n" },
]
lines = [{ axis = "force_n", metrics = ["peak_x_a_m", "max_current_a"], by = "p_a_per_m" }]
[base]
material = "ja"
t_end_s = 0.1
[[axis]]
param = "p_a_per_m"
values = [4000.0, 12039.0, 24000.0]
[[axis]]
param = "d_as_per_m"
values = [20.0, 200.0]
[[axis]]
param = "force_n"
values = [50.0, 100.0, 200.0]
"#;

/// Item 1 and 3: the pair map (worst case over F, shaded by peak_x_a_m), its automatic small
/// multiples (F has 3 values), the table map shaded by max_current_a on a log scale over a
/// given range with its small multiples, and the line plot; every picture of the stated
/// size: small multiples 470 x 430 px a panel (3 in a row) plus the 150 px colour bar, a
/// 56 px title and 30 px legend rows; line plots 760 x 500 px a panel plus the title.
#[test]
fn maps_small_multiples_and_lines_of_a_3_axis_sweep() {
    let (dir, _keep) = out_dir();
    let sweep = run_sweep(&dir, "grid3", GRID3);
    let o = rotorsweep(&["plot", sweep.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("plot:\n{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success());
    let stems = [
        "map_p_a_per_m__d_as_per_m",
        "map_p_a_per_m__d_as_per_m__panels_force_n",
        "map_p_a_per_m__d_as_per_m__shade_max_current_a",
        "map_p_a_per_m__d_as_per_m__shade_max_current_a__panels_force_n",
        "lines_force_n__by_p_a_per_m",
    ];
    for s in stems {
        assert!(
            stdout.contains(&format!("{s}.png")),
            "plot did not print {s}.png"
        );
    }
    let map = |w: u32, h: u32| w == 970 && h == 800;
    let panels = |w: u32, h: u32| {
        w == 3 * 470 + 150 && h > 56 + 430 && (h - 56 - 430 - 14).is_multiple_of(30)
    };
    check_picture(
        &sweep.join(stems[0]),
        map,
        &[
            "grid3: step sweep outcome (worst case over force_n)",
            "peak x_A (mm)",
        ],
        10,
    );
    check_picture(
        &sweep.join(stems[1]),
        panels,
        &[
            "grid3: step sweep outcome by force_n",
            "force_n = 50.0",
            "force_n = 100.0",
            "force_n = 200.0",
            "P gain (A/m)",
            "touchdown",
        ],
        10,
    );
    check_picture(
        &sweep.join(stems[2]),
        map,
        &[
            "max coil current (A), log scale",
            "stable (shade: max coil current (A))",
        ],
        10,
    );
    check_picture(
        &sweep.join(stems[3]),
        panels,
        &["max coil current (A), log scale", "force_n = 200.0"],
        10,
    );
    check_picture(
        &sweep.join(stems[4]),
        |w, h| w == 2 * 760 && h == 500 + 56,
        &[
            "grid3: step sweep against force_n (worst case over d_as_per_m)",
            "(a) peak x_A (mm)",
            "(b) max coil current (A)",
            "p_a_per_m = 24000.0",
            "touchdown",
            "unsettled",
            "step force (N)",
        ],
        10,
    );
    // Issue 30: P = 4000 touches down at every force, and a touchdown breaks the line, so
    // that line has no drawn segment (its touchdown markers show the cases) and is not listed.
    let svg = std::fs::read_to_string(format!("{}.svg", sweep.join(stems[4]).display())).unwrap();
    assert!(
        !svg.contains("p_a_per_m = 4000.0"),
        "a line with nothing drawn is listed"
    );
    println!("  p_a_per_m = 4000.0 (touchdown at every force): no line, not listed");
    // The plot flags override the file: shade every map by settling time, linear over a range.
    let out = dir.join("grid3_flags");
    let _ = std::fs::remove_dir_all(&out);
    let o = rotorsweep(&[
        "plot",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--shade",
        "settling_time_s",
        "--range",
        "0:0.05",
        "--metrics",
        "rms_control_current_a",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Both map entries now shade by settling time: one picture (and its panels) per name.
    let stem = out.join("map_p_a_per_m__d_as_per_m__shade_settling_time_s");
    check_picture(&stem, map, &["settling time (ms)"], 10);
    assert!(!out.join(format!("{}.png", stems[0])).exists());
    check_picture(
        &out.join(stems[4]),
        |w, h| w == 760 && h == 556,
        &["(a) RMS control current (A)"],
        10,
    );
}

/// Item 2: a sweep with one varying axis and no `lines` key gets the default line plot
/// (unbalance: final orbit B, peak orbit A, max coil current against the axis), 3 panels of
/// 760 x 500 px in a row under a 56 px title.
#[test]
fn one_axis_sweep_gets_line_plots() {
    let (dir, _keep) = out_dir();
    let sweep = run_sweep(
        &dir,
        "orbit_d",
        "name = \"orbit_d\"\nscenario = \"unbalance\"\nlinear = false\n[base]\nrpm = 18000.0\nt_end_s = 0.05\n[[axis]]\nparam = \"d_as_per_m\"\nvalues = [20.0, 60.0, 111.0, 200.0]\n",
    );
    let o = rotorsweep(&["plot", sweep.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_picture(
        &sweep.join("lines_d_as_per_m"),
        |w, h| w == 3 * 760 && h == 556,
        &[
            "orbit_d: unbalance sweep against d_as_per_m",
            "(a) final orbit B (mm)",
            "(b) peak orbit A (mm)",
            "(c) max coil current (A)",
            "D gain (A·s/m)",
        ],
        8,
    );
}

/// Bad picture keys in a sweep file exit 2 naming the key before any case runs (no output
/// folder); bad `plot` flags exit 2 naming the flag and write no picture.
#[test]
fn bad_picture_keys_and_flags_exit_2() {
    let (dir, _keep) = out_dir();
    let base = GRID3.split("[base]").nth(1).unwrap();
    let bad = [
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], shade = "no_such" }]"#,
            "maps[0].shade",
        ),
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], scale = "cubic" }]"#,
            "maps[0].scale",
        ),
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], range = [5, 1] }]"#,
            "maps[0].range",
        ),
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], scale = "log", range = [0, 8] }]"#,
            "maps[0].range",
        ),
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], panels = "d_as_per_m" }]"#,
            "maps[0].panels",
        ),
        (
            r#"maps = [{ axes = ["p_a_per_m", "d_as_per_m"], colour = "red" }]"#,
            "maps[0].colour",
        ),
        (r#"lines = [{ axis = "rpm" }]"#, "lines[0].axis"),
        (
            r#"lines = [{ axis = "force_n", metrics = ["outcome"] }]"#,
            "lines[0].metrics",
        ),
    ];
    for (k, (key, want)) in bad.iter().enumerate() {
        let file = dir.join(format!("bad{k}.toml"));
        std::fs::write(&file, format!("name = \"bad{k}\"\n{key}\n[base]{base}")).unwrap();
        let out = dir.join(format!("bad{k}"));
        let o = rotorsweep(&[
            "sweep",
            file.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{key}\n  -> exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2), "{key}");
        assert!(err.contains(want), "{key}: message does not name {want}");
        assert!(!out.exists(), "{key}: output folder written");
    }
    let sweep = run_sweep(&dir, "grid3_ok", &GRID3.replace("grid3", "grid3_ok"));
    let flags: [(&[&str], &str); 5] = [
        (&["--shade", "material"], "--shade"),
        (&["--scale", "cubic"], "--scale"),
        (&["--range", "3:1"], "--range"),
        (&["--scale", "log", "--range", "-1:8"], "--range"),
        (&["--panels", "rpm"], "--panels"),
    ];
    for (args, want) in flags {
        let out = dir.join("flags_out");
        let mut a = vec![
            "plot",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(args);
        let o = rotorsweep(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{args:?} -> exit {:?}: {}", o.status.code(), err.trim());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(err.contains(want), "{args:?}: message does not name {want}");
        assert!(!out.exists(), "{args:?}: pictures written");
    }
}

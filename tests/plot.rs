//! Pictures (issue 5 item 4): the rendering functions write a real PNG (signature, size, more
//! than a handful of colours, so something was drawn) and an SVG holding the title, the axis
//! labels and the legend text; `rotorsweep plot` renders the maps of a real sweep folder and
//! refuses bad folders with exit code 2, writing nothing.
//!
//! Set `ROTORSWEEP_KEEP_PLOTS=DIR` to keep the sample pictures for looking at.

mod common;

use common::svg::assert_tags_clear;
use common::{out_dir, picture, run_at_root as rotorsweep, svg_has};
use rotorsweep::metrics::Outcome;
use rotorsweep::plot::{Contour, Line, MapData, Panel, Series, Style, line_panels, stability_map};
use std::path::{Path, PathBuf};

/// Checks both files of a picture and that the SVG holds every `texts`.
fn check_picture(stem: &Path, texts: &[&str], min_colours: usize) {
    let ((w, h, n), svg, text) = picture(stem);
    assert!(w >= 600 && h >= 400, "picture too small");
    assert!(n >= min_colours, "only {n} colours: nothing drawn?");
    assert!(text.starts_with("<svg"), "{}: not an SVG", svg.display());
    svg_has(&svg, &text, texts);
    let left: Vec<_> = std::fs::read_dir(stem.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| {
            n.starts_with(rotorsweep::output::TEMP_PREFIX)
                || n.starts_with(&format!(
                    ".{}.tmp-",
                    stem.file_name().unwrap().to_string_lossy()
                ))
        })
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// x(t) of a damped oscillator after a step at t0: amplitude a, f Hz, damping ratio z (mm).
fn step_response(t: &[f64], t0: f64, a: f64, f: f64, z: f64) -> Vec<f64> {
    let w = 2.0 * std::f64::consts::PI * f;
    t.iter()
        .map(|&t| {
            if t < t0 {
                0.0
            } else {
                let s = t - t0;
                a * (1.0 - (-z * w * s).exp() * (w * (1.0 - z * z).sqrt() * s).cos())
            }
        })
        .collect()
}

fn panels(n: usize) -> Vec<Panel> {
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 2e-4).collect();
    let styles = [
        ("JA (hysteretic)", Style::solid(0)),
        ("linear material", Style::dash_dotted(1)),
    ];
    (0..n)
        .map(|k| {
            let amp = 0.02 * (k + 1) as f64;
            let mut series: Vec<Series> = styles
                .iter()
                .enumerate()
                .map(|(j, (label, style))| Series {
                    label: label.to_string(),
                    x: t.clone(),
                    y: step_response(
                        &t,
                        0.05,
                        amp * (1.0 + 0.3 * j as f64),
                        40.0 + 15.0 * j as f64,
                        0.15 + 0.1 * j as f64,
                    ),
                    style: *style,
                })
                .collect();
            if k == 1 {
                // Every line kind, a NaN gap, an empty series.
                let tt: Vec<f64> = (0..25).map(|j| j as f64 * 0.016).collect();
                let mut y: Vec<f64> = tt
                    .iter()
                    .map(|&t| amp * 0.5 * (1.0 + (t * 20.0).sin()))
                    .collect();
                y[12] = f64::NAN;
                series.push(Series {
                    label: "markers".into(),
                    x: tt.clone(),
                    y: y.clone(),
                    style: Style::markers(2),
                });
                series.push(Series {
                    label: "line + markers".into(),
                    x: tt.clone(),
                    y: y.iter().map(|v| v * 0.6).collect(),
                    style: Style::line_markers(3),
                });
                series.push(Series {
                    label: "dashed".into(),
                    x: tt.clone(),
                    y: y.iter().map(|v| v * 0.3).collect(),
                    style: Style::new(Line::Dashed, 4),
                });
                series.push(Series {
                    label: "empty".into(),
                    x: vec![],
                    y: vec![],
                    style: Style::dotted(5),
                });
            }
            Panel {
                title: format!("({}) {} N step", (b'a' + k as u8) as char, 100 * (k + 1)),
                x_label: "t (s)".into(),
                y_label: if k % 2 == 0 {
                    "x_A (mm)".into()
                } else {
                    "x_B (mm)".into()
                },
                series,
                equal_axes: false,
            }
        })
        .collect()
}

/// 1, 2, 4 and 6 panels of damped step responses: PNG + SVG with title, units and legend.
#[test]
fn line_panels_write_png_and_svg() {
    let (dir, _keep) = out_dir();
    for n in [1usize, 2, 4, 6] {
        let stem = dir.join(format!("lines_{n}"));
        let title = format!("Step response, {n} panel(s)");
        line_panels(&stem, &title, &panels(n)).unwrap();
        let mut texts = vec![
            title.as_str(),
            "t (s)",
            "x_A (mm)",
            "JA (hysteretic)",
            "linear material",
        ];
        if n >= 2 {
            texts.extend(["x_B (mm)", "line + markers", "(b) 200 N step"]);
        }
        check_picture(&stem, &texts, 20);
    }
}

/// A panel with no points at all still renders (empty axes), without error.
#[test]
fn empty_panel_renders() {
    let (dir, _keep) = out_dir();
    let stem = dir.join("lines_empty");
    let p = Panel {
        title: "nothing".into(),
        x_label: "t (s)".into(),
        y_label: "y (-)".into(),
        series: vec![],
        equal_axes: false,
    };
    line_panels(&stem, "Empty", &[p]).unwrap();
    check_picture(&stem, &["Empty", "t (s)", "y (-)"], 2);
}

/// A synthetic 16 x 16 map: every outcome, a shaded stable region, and four contours of
/// analytic fields (one never crossed, labelled so).
#[test]
fn stability_map_writes_png_and_svg() {
    let (dir, _keep) = out_dir();
    let xs: Vec<f64> = (0..16)
        .map(|k| 4000.0 + k as f64 * 20000.0 / 15.0)
        .collect();
    let ys: Vec<f64> = (0..16)
        .map(|k| 20.0 * 10f64.powf(k as f64 / 15.0))
        .collect();
    let field = |f: &dyn Fn(f64, f64) -> f64| -> Vec<Vec<f64>> {
        ys.iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect()
    };
    let eig = field(&|x, y| 1.0 - x / 7000.0 - y / 60.0 + x * y / 2.0e6 * 0.0);
    let sens = field(&|x, y| 6.0 + x / 2000.0 - y / 40.0);
    let outcome: Vec<Vec<Option<Outcome>>> = ys
        .iter()
        .enumerate()
        .map(|(iy, &y)| {
            xs.iter()
                .enumerate()
                .map(|(ix, &x)| {
                    if ix == 15 && iy == 15 {
                        None
                    } else if x < 6000.0 {
                        Some(Outcome::Touchdown)
                    } else if y < 30.0 {
                        Some(Outcome::Unsettled)
                    } else if x > 22000.0 && y > 150.0 {
                        Some(Outcome::Diverged)
                    } else {
                        Some(Outcome::Stable)
                    }
                })
                .collect()
        })
        .collect();
    let map = MapData {
        x_label: "P gain (A/m)".into(),
        y_label: "D gain (A·s/m)".into(),
        xs: xs.clone(),
        ys: ys.clone(),
        outcome,
        shade: Some((
            "peak x_A (mm)".into(),
            field(&|x, y| 0.2 - x / 2e5 + y / 4000.0),
        )),
        shade_scale: Default::default(),
        contours: vec![
            Contour {
                label: "linear boundary max Re(eig) = 0".into(),
                values: eig,
                level: 0.0,
            },
            Contour {
                label: "ISO 14839-3 A/B 9.5 dB".into(),
                values: sens.clone(),
                level: 9.5,
            },
            Contour {
                label: "ISO 14839-3 B/C 12 dB".into(),
                values: sens.clone(),
                level: 12.0,
            },
            Contour {
                label: "ISO 14839-3 C/D 14 dB".into(),
                values: sens,
                level: 40.0,
            },
        ],
    };
    let stem = dir.join("map_synthetic");
    stability_map(&stem, "Synthetic P x D map", &map).unwrap();
    check_picture(
        &stem,
        &[
            "Synthetic P x D map",
            "P gain (A/m)",
            "D gain (A·s/m), log scale",
            "peak x_A (mm)",
            "colours span the",
            "2nd–98th percentile",
            "touchdown",
            "unsettled",
            "diverged",
            "no case",
            "linear boundary max Re(eig) = 0",
            "ISO 14839-3 B/C 12 dB",
        ],
        30,
    );
    // Issue 30: a level not reached on the grid is drawn nowhere, so the legend does not list
    // it (it said "(not crossed)" before).
    let svg = std::fs::read_to_string(format!("{}.svg", stem.display())).unwrap();
    assert!(!svg.contains("C/D 14 dB"), "a line not drawn is listed");
    println!("  the C/D 14 dB level (40 dB here: not reached) is not listed");
    assert_tags_clear("map_synthetic", &svg);
    // A grid of the wrong shape is refused and writes nothing.
    let mut bad = map.clone();
    bad.outcome.pop();
    let stem = dir.join("map_bad");
    let e = stability_map(&stem, "bad", &bad).unwrap_err();
    println!("wrong grid refused: {e}");
    assert!(!PathBuf::from(format!("{}.png", stem.display())).exists());
    assert!(!PathBuf::from(format!("{}.svg", stem.display())).exists());
}

/// `rotorsweep plot` on the smoke sweep writes its P x D map, in DIR and in --out.
#[test]
fn plot_command_renders_a_sweep() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = tmp.path().join("smoke");
    let o = rotorsweep(&[
        "sweep",
        "sweeps/smoke.toml",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "sweep failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = rotorsweep(&["plot", sweep.to_str().unwrap()]);
    println!(
        "plot: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success());
    let stem = sweep.join("map_p_a_per_m__d_as_per_m");
    check_picture(
        &stem,
        &[
            // issue 30: the title is the sweep's description, not its folder name
            "tiny P x D grid for checking an install: step sweep outcome",
            "P gain (A/m)",
            "D gain (A·s/m)",
            "peak x_A (mm)",
            "touchdown",
        ],
        10,
    );
    let other = tmp.path().join("pictures");
    let o = rotorsweep(&[
        "plot",
        sweep.to_str().unwrap(),
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    check_picture(
        &other.join("map_p_a_per_m__d_as_per_m"),
        &["tiny P x D grid for checking an install"],
        10,
    );

    // With the linear-analysis columns in cases.csv, the map gains the boundary and ISO
    // contours (synthetic values here: max Re(eig) crosses 0 between P = 4000 and 12039).
    let cases = sweep.join("cases.csv");
    let text = std::fs::read_to_string(&cases).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let ip = header.iter().position(|h| *h == "p_a_per_m").unwrap();
    let mut out = format!(
        "{},max_re_eig_per_s,sensitivity_peak_db\n",
        header.join(",")
    );
    for l in lines {
        let p: f64 = l.split(',').nth(ip).unwrap().parse().unwrap();
        out.push_str(&format!("{l},{},{}\n", 8000.0 - p, 6.0 + p / 2000.0));
    }
    std::fs::write(&cases, out).unwrap();
    // The pictures exist: replacing them needs --overwrite.
    let o = rotorsweep(&["plot", sweep.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "plot replaced pictures without --overwrite"
    );
    let o = rotorsweep(&["plot", sweep.to_str().unwrap(), "--overwrite"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_picture(
        &stem,
        &["ISO 14839-3 A/B 9.5 dB", "ISO 14839-3 C/D 14 dB"],
        10,
    );
    // cases.csv already has the real max_re_eig_per_s (the appended copy is not read): every
    // smoke case is linearly stable, so the boundary is drawn nowhere and, since issue 30, not
    // listed either (it read "(not crossed)" before).
    let svg = std::fs::read_to_string(format!("{}.svg", stem.display())).unwrap();
    assert!(!svg.contains("linear boundary") && !svg.contains("not crossed"));
    println!("  the linear boundary (not reached on the smoke grid) is not listed");
}

/// A missing folder, or one without cases.csv, is bad input: exit 2, a message naming it, and
/// nothing written (not even the --out folder).
#[test]
fn plot_refuses_bad_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no_such_sweep");
    let out = tmp.path().join("out");
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    for (dir, why) in [(&missing, "no such folder"), (&empty, "no cases.csv")] {
        let o = rotorsweep(&[
            "plot",
            dir.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{}: exit {:?}, {err}", dir.display(), o.status.code());
        assert_eq!(o.status.code(), Some(2));
        assert!(
            err.contains(why) && err.contains(dir.to_str().unwrap()),
            "message: {err}"
        );
        assert!(!out.exists(), "--out created for bad input");
        let o = rotorsweep(&["plot", dir.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2));
    }
    assert_eq!(
        std::fs::read_dir(&empty).unwrap().count(),
        0,
        "wrote into the bad folder"
    );
}

/// Issue 13 item 4: `rotorsweep plot TRACE.csv` draws a trace written by `simulate --out`:
/// orbits with the pole square of the clearance, displacements, forces and coil currents against time. A
/// file that is not a trace is refused with exit 2, writing nothing.
#[test]
fn plot_command_renders_a_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let trace = tmp.path().join("step300.csv");
    let o = rotorsweep(&[
        "simulate",
        "--force",
        "300",
        "--t-end",
        "0.1",
        "--every",
        "20",
        "--out",
        trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pics = tmp.path().join("pics");
    let o = rotorsweep(&[
        "plot",
        trace.to_str().unwrap(),
        "--out",
        pics.to_str().unwrap(),
    ]);
    println!("plot: {}", String::from_utf8_lossy(&o.stdout));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_picture(
        &pics.join("step300"),
        &[
            "Trace step300",
            "orbit at bearing A",
            "orbit at bearing B",
            "clearance 790 µm",
            "sensor displacements",
            "bearing forces",
            "f_Ax",
            "x_A +",
            "current (A)",
        ],
        20,
    );
    let bad = tmp.path().join("bad.csv");
    std::fs::write(&bad, "a,b\n1,2\n").unwrap();
    let out = tmp.path().join("nothing");
    let o = rotorsweep(&[
        "plot",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("bad trace: exit {:?}, {err}", o.status.code());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("not a rotorsweep trace") && err.contains("bad.csv"),
        "{err}"
    );
    assert!(!out.exists(), "--out created for bad input");
}

/// `Panel::equal_axes`: one unit spans as many pixels on x as on y, so a circle drawn in data
/// units is round on the picture even when the data span 4:1 in x and y. Measured: the
/// width and height (pixels) of the circle's colour in the PNG.
#[test]
fn equal_axes_draw_circles_round() {
    let (dir, _keep) = out_dir();
    let (cx, cy): (Vec<f64>, Vec<f64>) = (0..=360)
        .map(|k| {
            let a = (k as f64).to_radians();
            (a.cos(), a.sin())
        })
        .unzip();
    let p = Panel {
        title: "equal axes".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        series: vec![
            Series {
                label: String::new(),
                x: cx,
                y: cy,
                style: Style::solid(1),
            },
            Series {
                label: String::new(),
                x: vec![-4.0, 4.0],
                y: vec![0.0, 0.0],
                style: Style::solid(2),
            },
        ],
        equal_axes: true,
    };
    let stem = dir.join("equal_axes");
    line_panels(&stem, "Equal axes", &[p]).unwrap();
    let bytes = std::fs::read(format!("{}.png", stem.display())).unwrap();
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    // Okabe-Ito vermillion (colour 1) is the circle.
    let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
    for (k, p) in buf[..info.buffer_size()].chunks(ch).enumerate() {
        if [p[0], p[1], p[2]] == [213, 94, 0] {
            let (x, y) = (k as u32 % info.width, k as u32 / info.width);
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    let (w, h) = ((x1 - x0) as f64, (y1 - y0) as f64);
    println!("circle on the picture: {w} x {h} px (expected equal, within 2%)");
    assert!(w > 50.0 && h > 50.0, "circle not found");
    assert!(
        (w / h - 1.0).abs() < 0.02,
        "circle drawn as an ellipse: {w} x {h}"
    );
}

/// Issue 13 item 6: `design --picture` draws paper Fig. 4, the plane-stress profile at the
/// rotor's maximum speed, with sigma_lim.
#[test]
fn design_picture_is_fig4() {
    let tmp = tempfile::tempdir().unwrap();
    let stem = tmp.path().join("fig04");
    let o = rotorsweep(&[
        "design",
        "--beta",
        "0.9",
        "--height",
        "0.6",
        "--picture",
        stem.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_picture(
        &stem,
        &[
            "paper Fig. 4",
            "von Mises, eq. (4)",
            "hoop, eq. (2)",
            "radial, eq. (2)",
            "sigma_lim = S_UT / SF^2 = 586.7 MPa",
            "r (mm)",
        ],
        10,
    );
    let o = rotorsweep(&[
        "design",
        "--beta-range",
        "0.5:0.9:0.1",
        "--picture",
        stem.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

/// Issue 17 item 4: a beta x P map whose rotors' n = 2 shell mode at rest falls inside the
/// speed range (shell_margin < 1 above beta ~0.937, MODEL.md §10) draws the margin = 1 line;
/// a map where no cell is there does not.
#[test]
fn beta_map_marks_shell_margin_below_one() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = tmp.path().join("beta.toml");
    std::fs::write(
        &sweep,
        "name = \"beta_shell\"\nscenario = \"unbalance\"\nmaps = [[\"beta\", \"p_a_per_m\"]]\n\
         [base]\nt_end_s = 0.002\n[[axis]]\nparam = \"beta\"\nvalues = [0.9, 0.93, 0.95]\n\
         [[axis]]\nparam = \"p_a_per_m\"\nvalues = [8000.0, 12000.0]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = rotorsweep(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = rotorsweep(&["plot", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(out.join("map_beta__p_a_per_m.svg")).unwrap();
    let found = svg.contains("shell margin = 1");
    println!("beta 0.9-0.95 map: shell margin line drawn: {found} (expected true)");
    assert!(found);
    let smoke = tmp.path().join("smoke");
    let o = rotorsweep(&[
        "sweep",
        "sweeps/smoke.toml",
        "--backend",
        "cpu",
        "--quiet",
        "--out",
        smoke.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = rotorsweep(&["plot", smoke.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(smoke.join("map_p_a_per_m__d_as_per_m.svg")).unwrap();
    assert!(
        !svg.contains("shell margin"),
        "the paper rotor (beta 0.9) has margin 1.62"
    );
}

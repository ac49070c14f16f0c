//! Sweep-folder pictures and maps checked from their data and SVG (issue 30): the base case
//! (the design point) marked on a map with the same glyph in the legend; the title from the
//! sweep's description; the legend listing only the level lines drawn; level tags only where
//! a field is drawn at several levels, never overlapping, each on its own line only with no
//! short end of it poking out (the clipped-looking tag of the beta x P map); a fifth level
//! line in a colour of its own; plain tick numbers ("4000", not "4.00e3"); line plots broken
//! at touchdown cases, never joined across them.
//!
//! Set `ROTORSWEEP_KEEP_PLOTS=DIR` to keep the pictures for looking at.

mod common;

use common::svg::{assert_inside, assert_no_overlap, assert_tags_clear, tag_problems, texts};
use common::{out_dir, run_at_root as rotorsweep, run_sweep};
use rotorsweep::pictures::sweep_dir::{PlotOptions, SweepPicture, sweep_pictures};
use rotorsweep::plot::{
    CellOutcome, Contour, MapData, MapPoint, stability_map, stability_map_point,
};
use std::path::Path;

/// The text elements of the SVG of `stem`.
fn svg_texts(stem: &Path) -> (String, Vec<String>) {
    let svg = std::fs::read_to_string(format!("{}.svg", stem.display())).unwrap();
    let t = texts(&svg).into_iter().map(|t| t.text).collect();
    (svg, t)
}

/// A synthetic 10 x 10 map with a linear boundary, three ISO levels of one sensitivity field
/// that meet near the top (their tags would sit on one spot), one level not reached, and a
/// fifth line of another field (the shell margin).
fn crowded_map() -> MapData {
    let xs: Vec<f64> = (0..10).map(|k| 4000.0 + 16000.0 * k as f64).collect();
    let ys: Vec<f64> = (0..10).map(|k| -20.0 + 50.0 * k as f64).collect();
    let field = |f: &dyn Fn(f64, f64) -> f64| -> Vec<Vec<f64>> {
        ys.iter()
            .map(|&y| xs.iter().map(|&x| f(x, y)).collect())
            .collect()
    };
    // a bowl: the ISO lines are nested arcs whose tops are close together
    let sens = field(&|x, y| 6.0 + 40.0 * ((x - 76000.0) / 90000.0).powi(2) + 0.004 * (430.0 - y));
    let contours = vec![
        Contour {
            label: "linear boundary max Re(eig) = 0".into(),
            values: field(&|x, y| y - 30.0 - x / 4000.0),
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
            values: sens.clone(),
            level: 14.0,
        },
        Contour {
            label: "shell margin = 1".into(),
            values: field(&|x, _| 1.5 - x / 100000.0),
            level: 1.0,
        },
        Contour {
            label: "never reached".into(),
            values: sens,
            level: 1000.0,
        },
    ];
    MapData {
        x_label: "P gain (A/m)".into(),
        y_label: "D gain (A·s/m)".into(),
        outcome: ys
            .iter()
            .map(|&y| {
                xs.iter()
                    .map(|&x| {
                        Some(if y < 30.0 + x / 4000.0 {
                            CellOutcome::Touchdown
                        } else {
                            CellOutcome::Stable
                        })
                    })
                    .collect()
            })
            .collect(),
        shade: Some((
            "peak x_A (mm)".into(),
            field(&|x, y| 0.1 + x / 1e6 + y / 1e4),
        )),
        shade_scale: Default::default(),
        contours,
        xs,
        ys,
    }
}

/// Tags: only the ISO family (one field at three levels) is tagged, no tag overlaps another
/// text; the legend lists the drawn lines only; the 5th line has its own colour; ticks are
/// plain numbers; the point is a black dot in a white ring in the chart and in the legend.
#[test]
fn map_tags_legend_colours_and_point() {
    let (dir, _keep) = out_dir();
    let map = crowded_map();
    let stem = dir.join("map_crowded");
    let point = MapPoint {
        x: 12039.0,
        y: 111.0,
        label: "design point P = 12039 A/m, D = 111 A s/m".into(),
    };
    stability_map_point(&stem, "crowded map", &map, &[], &point).unwrap();
    let (svg, t) = svg_texts(&stem);
    let tags: Vec<&String> = t
        .iter()
        .filter(|s| ["0", "1", "9.5", "12", "14", "1000"].contains(&s.as_str()))
        .collect();
    println!("level tags drawn: {tags:?}");
    assert!(
        tags.iter()
            .all(|s| ["9.5", "12", "14"].contains(&s.as_str()))
    );
    assert!(!tags.is_empty());
    assert_no_overlap("map_crowded", &svg);
    assert_inside("map_crowded", &svg, 1.0);
    assert_tags_clear("map_crowded", &svg);
    assert!(t.iter().any(|s| s == "shell margin = 1"));
    assert!(
        !t.iter().any(|s| s.contains("never reached")),
        "a line not drawn is listed"
    );
    // the fifth line (index 4) in green, the first four black
    let green = svg.matches("stroke=\"#008250\"").count();
    println!("green strokes (the 5th line and its legend sample): {green}");
    assert!(green >= 2);
    for want in ["4000", "148000", "-20", "430"] {
        assert!(t.iter().any(|s| s == want), "no tick {want:?}: {t:?}");
    }
    assert!(!t.iter().any(|s| s.contains("e3") || s.contains("e5")));
    // the point: a black r = 5 disc over a white r = 8 one, in the chart and the legend
    let black = svg.matches("r=\"5\"").count();
    let white = svg.matches("r=\"8\"").count();
    println!("point glyphs: {black} black discs, {white} white rings");
    assert_eq!((black, white), (2, 2));
    assert!(t.iter().any(|s| s == &point.label));
    // without a point, no glyph
    let stem = dir.join("map_crowded_nopoint");
    stability_map(&stem, "crowded map", &map).unwrap();
    let (svg, _) = svg_texts(&stem);
    assert_eq!(svg.matches("r=\"8\"").count(), 0);
}

/// The tag check finds the clipped-looking tag of the beta x P map of main 8f5513e: its
/// "9.5" box was put 4 px below the line's top end, so the end poked out above the box. The
/// excerpt is that picture's chart frame, the line's last points and the tag as written.
#[test]
fn tag_check_flags_a_line_end_beside_a_tag() {
    let old = r##"<svg width="970" height="800">
<polyline fill="none" opacity="0.8" stroke="#FFFFFF" stroke-width="6" points="486,125 488,121 490,117 492,113 493,109 495,105 495,105 496,101 497,97 498,93 499,89 "/>
<rect x="100" y="72" width="703" height="515" opacity="1" fill="none" stroke="#000000"/>
<rect x="488" y="93" width="22" height="14" opacity="1" fill="#FFFFFF" stroke="none"/>
<rect x="488" y="93" width="22" height="14" opacity="1" fill="none" stroke="#000000"/>
<text x="499" y="100" dy="0.5ex" text-anchor="middle" font-family="sans-serif" font-size="10.483870967741936" opacity="1" fill="#000000">
9.5
</text>
</svg>"##;
    let (n, l, bad) = tag_problems(old, 8.0);
    println!("old placement: {n} tag on {l} line: {bad:#?}");
    assert_eq!((n, l), (1, 1));
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("piece of line 0 beside it"));
    // the same tag centred on the line's end covers it: nothing to report
    let fixed = old
        .replace(r#"y="93" width"#, r#"y="82" width"#)
        .replace(r#"y="100" dy"#, r#"y="89" dy"#);
    let (_, _, bad) = tag_problems(&fixed, 8.0);
    println!("tag centred on the end: {bad:?}");
    assert!(bad.is_empty());
}

/// A P x D sweep around the paper's gains with a description: the title is the
/// description, the base case (P = 12039, D = 111) is the marked point; its 1-D line plot
/// over P at 300 N breaks at the touchdown cases (NaN in the line, a marker there).
#[test]
fn sweep_map_title_point_and_line_gaps() {
    let (dir, _keep) = out_dir();
    let toml = r#"name = "gains_tiny"
description = "4 x 2 P x D, 300 N step, JA rotor, a test of a description too long for 24 px"
scenario = "step"
maps = [["p_a_per_m", "d_as_per_m"]]
lines = [{ axis = "p_a_per_m", metrics = ["peak_x_a_m"] }]
[base]
material = "ja"
force_n = 300.0
t_end_s = 0.07
[[axis]]
param = "p_a_per_m"
values = [3000.0, 4000.0, 12039.0, 20000.0]
[[axis]]
param = "d_as_per_m"
values = [60.0, 150.0]
"#;
    let sweep = run_sweep(&dir, "gains_tiny", toml);
    let pics = sweep_pictures(&sweep, &PlotOptions::default()).unwrap();
    let map = pics
        .iter()
        .find_map(|p| match p {
            SweepPicture::Map(m) => Some(m),
            _ => None,
        })
        .unwrap();
    println!("title {:?}, point {:?}", map.title, map.point);
    assert!(map.title.starts_with(
        "4 x 2 P x D, 300 N step, JA rotor, a test of a description too long for 24 px: step \
         sweep outcome"
    ));
    let p = map.point.as_ref().unwrap();
    assert_eq!((p.x, p.y), (12039.0, 111.0));
    assert_eq!(p.label, "base case P gain = 12039 A/m, D gain = 111 A·s/m");
    let o = rotorsweep(&["plot", sweep.to_str().unwrap(), "--overwrite"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (svg, t) = svg_texts(&sweep.join("map_p_a_per_m__d_as_per_m"));
    assert!(t.iter().any(|s| s == &p.label));
    assert_eq!(svg.matches("r=\"8\"").count(), 2);
    assert_no_overlap("gains_tiny map", &svg);
    assert_inside("gains_tiny map", &svg, 1.0);
    // the line plot: worst case over D per P; touchdown cells break the line
    let SweepPicture::Lines { panels, .. } = pics
        .iter()
        .find(|p| matches!(p, SweepPicture::Lines { .. }))
        .unwrap()
    else {
        unreachable!()
    };
    let line = &panels[0].series[0];
    let marks = panels[0]
        .series
        .iter()
        .find(|s| s.label.starts_with("touchdown"))
        .expect("no touchdown marker: the test needs a touchdown cell");
    println!(
        "line x {:?}\nline y {:?}\ntouchdown at {:?}",
        line.x, line.y, marks.x
    );
    for x in &marks.x {
        let k = line.x.iter().position(|v| v == x).unwrap();
        assert!(
            line.y[k].is_nan(),
            "the line runs through the touchdown at P = {x}"
        );
    }
    assert!(line.y.iter().any(|v| v.is_finite()));
    let (svg, _) = svg_texts(&sweep.join("lines_p_a_per_m"));
    assert_no_overlap("gains_tiny lines", &svg);
    assert_inside("gains_tiny lines", &svg, 1.0);
}

/// The paper's refined boundary picture from a small synthetic refined map: the design point
/// is the point glyph (chart and legend alike, no ring contour), and no level tag ("0.5",
/// "1") is written on the touchdown boundary.
#[test]
fn boundary_picture_marks_the_design_point() {
    let (dir, _keep) = out_dir();
    let folder = dir.join("boundary_synthetic");
    std::fs::create_dir_all(&folder).unwrap();
    let mut csv = String::from("p_a_per_m,d_as_per_m,outcome,source\n");
    let ps: Vec<f64> = (0..9).map(|k| 4000.0 + 2500.0 * k as f64).collect();
    let ds: Vec<f64> = (0..9).map(|k| 20.0 + 22.5 * k as f64).collect();
    for p in &ps {
        for d in &ds {
            // touchdown below the line D = 230 - p / 100
            let o = if *d < 230.0 - p / 100.0 {
                "touchdown"
            } else {
                "stable"
            };
            let src = if ((p / 2500.0) as u64).is_multiple_of(2) {
                "computed"
            } else {
                "interpolated"
            };
            csv.push_str(&format!("{p:?},{d:?},{o},{src}\n"));
        }
    }
    std::fs::write(folder.join("map_p_a_per_m__d_as_per_m.csv"), csv).unwrap();
    let stem = dir.join("paper_boundary");
    rotorsweep::paper::boundary::boundary_picture(&folder, &stem).unwrap();
    let (svg, t) = svg_texts(&stem);
    let tags: Vec<&String> = t.iter().filter(|s| *s == "0.5" || *s == "1").collect();
    println!("level tags: {tags:?}");
    assert!(tags.is_empty());
    assert!(
        t.iter()
            .any(|s| s == "paper design point P = 12039 A/m, D = 111 A s/m")
    );
    assert!(t.iter().any(|s| s == "refined touchdown boundary (300 N)"));
    let (black, white) = (
        svg.matches("r=\"5\"").count(),
        svg.matches("r=\"8\"").count(),
    );
    println!("point glyphs: {black} black, {white} white (chart + legend)");
    assert_eq!((black, white), (2, 2));
    assert_no_overlap("paper_boundary", &svg);
    assert_inside("paper_boundary", &svg, 1.0);
}

/// The trace picture of a step along x (y stays 0 at both bearings): the zoomed orbit panel
/// says the motion is along x only and gives each axis its own scale, instead of a line in an
/// empty square; an unbalance orbit (both axes move) keeps equal scales and its old title.
#[test]
fn trace_zoom_of_one_axis_motion() {
    let (dir, _keep) = out_dir();
    for (name, args, want) in [
        (
            "step",
            vec!["--t-end", "0.05"],
            "orbits, zoomed: x motion only (y = 0, own scale)",
        ),
        (
            "unbalance",
            vec!["--scenario", "unbalance", "--t-end", "0.05"],
            "orbits, zoomed to the motion",
        ),
    ] {
        let csv = dir.join(format!("trace_{name}.csv"));
        let _ = std::fs::remove_file(&csv);
        let mut a = vec!["simulate", "--out", csv.to_str().unwrap()];
        a.extend(args);
        let o = rotorsweep(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let o = rotorsweep(&["plot", csv.to_str().unwrap(), "--overwrite"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stem = dir.join(format!("trace_{name}"));
        let (svg, t) = svg_texts(&stem);
        println!(
            "{name}: zoomed panel title {:?}",
            t.iter().find(|s| s.starts_with("orbits, zoomed"))
        );
        assert!(t.iter().any(|s| s == want), "{name}: no {want:?}");
        assert_no_overlap(name, &svg);
        assert_inside(name, &svg, 1.0);
    }
}

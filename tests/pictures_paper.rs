//! The paper's figures checked from their data and their SVG (issue 30): the design point
//! marked in Fig. 3, its § and β drawn as such and no stray segment; Fig. 4's hoop and von
//! Mises apart from the radial stress; Fig. 9's virgin curve and loop as two entries with B_r
//! and H_c marked where the loop crosses the axes; the 0.79 mm touchdown line in Fig. 11; the
//! 5 A and 10 A lines in Fig. 12; Fig. 14's peak and current explained from the trace. Every
//! figure: legend entries are exactly the drawn series, and no two text labels overlap
//! (boxes from the embedded font's metrics).
//!
//! Set `ROTORSWEEP_KEEP_PLOTS=DIR` to keep the pictures for looking at.

mod common;

use common::out_dir;
use common::svg::{assert_inside, assert_legend_is_drawn, assert_no_overlap, texts};
use rotorsweep::case::{CaseParams, Scenario};
use rotorsweep::paper::figures as fig;
use rotorsweep::physics::flywheel::FlywheelDesign;
use rotorsweep::physics::material::JilesAtherton;
use rotorsweep::physics::material::major_loop::major_loop;
use rotorsweep::plot::{Line, Panel, Series};
use rotorsweep::trace::{Trace, trace};
use std::path::Path;

/// The SVG of the picture `stem` and its PNG size.
fn svg_of(stem: &Path) -> (String, (u32, u32)) {
    let (size, _, text) = common::picture(stem);
    (text, (size.0, size.1))
}

/// The series labelled `label` in `p`.
fn find<'a>(p: &'a Panel, label: &str) -> &'a Series {
    p.series
        .iter()
        .find(|s| s.label == label)
        .unwrap_or_else(|| panic!("panel {:?} has no series {label:?}", p.title))
}

/// The series whose label starts with `prefix` in `p`.
fn find_prefix<'a>(p: &'a Panel, prefix: &str) -> &'a Series {
    p.series
        .iter()
        .find(|s| s.label.starts_with(prefix))
        .unwrap_or_else(|| panic!("panel {:?} has no series {prefix:?}...", p.title))
}

/// Fig. 3: a marker at beta = 0.9 on each curve at the curve's own value there (h of eq. 8 =
/// 585.6 mm), "MODEL.md §10" and "β" in the text, no vertical segment, a 2-column layout.
#[test]
fn fig03_marks_the_design_point() {
    let (dir, _keep) = out_dir();
    let designs: Vec<FlywheelDesign> = (0..=45)
        .map(|k| FlywheelDesign::new(0.5 + 0.01 * k as f64, None))
        .collect();
    let stem = dir.join("fig03_design");
    fig::fig03_design(&stem, &designs).unwrap();
    let panels = fig::fig03_panels(&designs);
    let (svg, (w, h)) = svg_of(&stem);
    assert!(w <= 1600, "still a wide strip: {w} x {h}");
    for p in &panels {
        let m = find(p, fig::DESIGN_POINT_LABEL);
        assert_eq!(m.style.line, Line::Markers);
        assert_eq!(m.x, [0.9]);
        // the curve's value at the grid point beta = 0.90 (the first series of the panel)
        let curve = &p.series[0];
        let k = curve.x.iter().position(|b| (b - 0.9).abs() < 1e-9).unwrap();
        println!(
            "{}: marker y = {:.6}, curve at beta 0.90 = {:.6}",
            p.title, m.y[0], curve.y[k]
        );
        assert!((m.y[0] - curve.y[k]).abs() <= 1e-9 * curve.y[k].abs().max(1.0));
        for s in &p.series {
            let vertical = s.x.len() >= 2 && s.x.iter().all(|x| *x == s.x[0]);
            assert!(!vertical, "{}: vertical segment {:?}", p.title, s.label);
        }
    }
    let h_mm = find(&panels[1], fig::DESIGN_POINT_LABEL).y[0];
    println!("h(0.9) marked at {h_mm:.1} mm (REPORT: 585.6 mm)");
    assert!((h_mm - 585.6).abs() < 0.05);
    let cross = find_prefix(&panels[2], "margin = 1 at β = ");
    assert_eq!(cross.y, [1.0]);
    let all: Vec<String> = texts(&svg).into_iter().map(|t| t.text).collect();
    for want in ["shell_margin (MODEL.md §10)", "β = r_i / r_o (-)"] {
        assert!(all.iter().any(|t| t == want), "no text {want:?}");
    }
    assert!(
        !all.iter()
            .any(|t| t.contains("beta") || t.contains("MODEL.md 1")),
        "{all:?}"
    );
    // three design markers drawn (filled black circles) plus their legend samples
    let dots = svg.matches("<circle").count();
    println!("fig03: {dots} circles in the SVG");
    assert!(dots >= 6);
    assert_legend_is_drawn("fig03", &svg, &panels);
    assert_no_overlap("fig03", &svg);
    assert_inside("fig03", &svg, 1.0);
}

/// Fig. 4: von Mises and hoop on an axis fitted to them (their span is a small part of the
/// stress, so they are apart by pixels that show), the radial stress in its own panel.
#[test]
fn fig04_separates_radial_from_hoop() {
    let (dir, _keep) = out_dir();
    let d = FlywheelDesign::new(0.9, Some(0.6));
    let stem = dir.join("fig04_stress");
    fig::fig04_stress(&stem, &d).unwrap();
    let panels = fig::fig04_panels(&d);
    let (svg, _) = svg_of(&stem);
    assert_eq!(panels.len(), 2);
    assert!(panels[0].series.iter().all(|s| !s.label.contains("radial")));
    let radial = find(&panels[1], "radial, eq. (2)");
    let diff = find(&panels[1], "von Mises − hoop");
    let vm = find(&panels[0], "von Mises, eq. (4)");
    let span = |y: &[f64]| {
        y.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - y.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let peak_radial = radial.y.iter().copied().fold(0.0f64, |m, v| m.max(v.abs()));
    println!(
        "fig04: von Mises spans {:.1} MPa, radial peaks at {peak_radial:.2} MPa, \
         von Mises - hoop spans {:.2} MPa",
        span(&vm.y),
        span(&diff.y)
    );
    // the radial curve fills its own axis: its span is most of that panel's data span
    assert!(span(&radial.y) > 0.3 * (span(&radial.y) + span(&diff.y)).max(1e-9));
    // von Mises - hoop = -radial/2 to first order in radial/hoop (eq. 4 expanded)
    let worst = radial
        .y
        .iter()
        .zip(&diff.y)
        .map(|(r, dv)| (dv + 0.5 * r).abs())
        .fold(0.0f64, f64::max);
    println!("fig04: |(von Mises - hoop) + radial/2| <= {worst:.2e} MPa");
    assert!(worst <= 0.02 * peak_radial);
    assert_legend_is_drawn("fig04", &svg, &panels);
    assert_no_overlap("fig04", &svg);
    assert_inside("fig04", &svg, 1.0);
}

/// Fig. 9: the virgin curve and the loop are two legend entries; B_r and H_c sit on the
/// loop's descending branch where it crosses the axes.
#[test]
fn fig09_marks_remanence_and_coercivity() {
    let (dir, _keep) = out_dir();
    let lp = major_loop(&JilesAtherton::default(), 3e5, 300);
    let stem = dir.join("fig09_loop");
    fig::fig09_loop(&stem, &lp).unwrap();
    let p = fig::fig09_panel(&lp);
    let (svg, _) = svg_of(&stem);
    let virgin = find(&p, "virgin curve");
    let lop = find(&p, "major loop");
    assert_eq!((virgin.x[0], virgin.y[0]), (0.0, 0.0));
    assert_eq!(virgin.x.last(), Some(&300.0));
    assert_eq!(lop.x[0], 300.0);
    // the descending branch: from +300 kA/m to the first -300 kA/m
    let end = lop.x.iter().position(|h| *h <= -300.0).unwrap();
    let desc: Vec<(f64, f64)> = lop.x[..=end]
        .iter()
        .copied()
        .zip(lop.y[..=end].iter().copied())
        .collect();
    let cross = |f: &dyn Fn(&(f64, f64)) -> f64, g: &dyn Fn(&(f64, f64)) -> f64| {
        desc.windows(2)
            .find(|w| f(&w[0]) > 0.0 && f(&w[1]) <= 0.0)
            .map(|w| {
                let t = f(&w[0]) / (f(&w[0]) - f(&w[1]));
                g(&w[0]) + t * (g(&w[1]) - g(&w[0]))
            })
            .unwrap()
    };
    let br_grid = cross(&|p| p.0, &|p| p.1);
    let hc_grid = cross(&|p| p.1, &|p| p.0);
    let br = find_prefix(&p, "B_r = ");
    let hc = find_prefix(&p, "H_c = ");
    println!(
        "B_r marked {:.4} T, loop crosses H = 0 at {br_grid:.4} T; H_c marked {:.3} kA/m, \
         loop crosses B = 0 at {hc_grid:.3} kA/m",
        br.y[0], hc.x[0]
    );
    assert_eq!(br.x, [0.0]);
    assert_eq!(hc.y, [0.0]);
    assert!((br.y[0] - br_grid).abs() < 5e-3);
    assert!((hc.x[0] - hc_grid).abs() < 0.5);
    assert_legend_is_drawn("fig09", &svg, std::slice::from_ref(&p));
    assert_no_overlap("fig09", &svg);
    assert_inside("fig09", &svg, 1.0);
}

/// The four traced step cases of the paper (100 N and 300 N, JA and linear), shortened to
/// `t_end` seconds.
fn step_traces(t_end: f64) -> Vec<Trace> {
    use rotorsweep::case::MaterialKind;
    [
        (MaterialKind::Ja, 100.0),
        (MaterialKind::Linear, 100.0),
        (MaterialKind::Ja, 300.0),
        (MaterialKind::Linear, 300.0),
    ]
    .into_iter()
    .map(|(m, f)| {
        let mut p = CaseParams::new(Scenario::Step);
        p.material = m;
        p.force_n = f;
        p.t_end_s = Some(t_end);
        trace(&p, 10).unwrap()
    })
    .collect()
}

/// A horizontal limit line of `p` labelled `label` at `value`, over the panel's time span.
fn assert_limit(p: &Panel, prefix: &str, value: f64) {
    let s = find_prefix(p, prefix);
    let t = &p.series[0].x;
    println!("{}: {:?} at {:?} over {:?}", p.title, s.label, s.y, s.x);
    assert_eq!(s.y, [value, value]);
    assert_eq!(s.x, [t[0], *t.last().unwrap()]);
}

/// Figs. 11 and 12: the touchdown clearance (0.79 mm) in the displacement panels, 5 A and
/// 10 A in the current panels that approach them; the 300 N JA peaks below and at them.
#[test]
fn fig11_fig12_draw_their_limits() {
    let (dir, _keep) = out_dir();
    let steps = step_traces(0.12);
    let stem = dir.join("fig11_step_response");
    fig::fig11_step_response(&stem, &steps).unwrap();
    let p11 = fig::fig11_panels(&steps).unwrap();
    let (svg, _) = svg_of(&stem);
    for p in &p11[..2] {
        assert_limit(p, "touchdown, clearance 0.79 mm", 0.79);
    }
    let peak = p11[1].series[0].y.iter().copied().fold(0.0f64, f64::max);
    println!("300 N JA peak x_A = {peak:.3} mm, below the 0.79 mm line");
    assert!(peak > 0.7 && peak < 0.79);
    assert_legend_is_drawn("fig11", &svg, &p11);
    assert_no_overlap("fig11", &svg);
    assert_inside("fig11", &svg, 1.0);

    let stem = dir.join("fig12_currents");
    fig::fig12_currents(&stem, &steps).unwrap();
    let p12 = fig::fig12_panels(&steps).unwrap();
    let (svg, _) = svg_of(&stem);
    for p in &p12[2..] {
        assert_limit(p, "continuous rating i_max = 5 A", 5.0);
        assert_limit(p, "amplifier limit i_sat = 10 A", 10.0);
    }
    let peak = p12[3].series[0].y.iter().copied().fold(0.0f64, f64::max);
    println!("300 N JA peak i0 - ic = {peak:.4} A, at the 10 A line");
    assert!((peak - 10.0).abs() < 1e-9);
    assert_legend_is_drawn("fig12", &svg, &p12);
    assert_no_overlap("fig12", &svg);
    assert_inside("fig12", &svg, 1.0);
}

/// Fig. 14: (b)'s title names the start-transient peak with the values of the trace; (c)'s
/// legend gives the current amplitude, which equals |C(jΩ)| times the final orbit radius
/// (closed form of the PD controller at 18,000 rpm); no "(+ coil)".
#[test]
fn fig14_explains_its_peaks_and_currents() {
    let (dir, _keep) = out_dir();
    let p = CaseParams::new(Scenario::Unbalance);
    let unb = trace(&p, 5).unwrap();
    let stem = dir.join("fig14_unbalance");
    fig::fig14_unbalance(&stem, &unb).unwrap();
    let panels = fig::fig14_panels(&unb);
    let (svg, _) = svg_of(&stem);
    let n = unb.rows.len();
    let last = &unb.rows[n - n / 5..];
    let r_b = last
        .iter()
        .map(|r| r.s[1].hypot(r.s[3]))
        .fold(0.0f64, f64::max);
    let (f_b, i_b) = fig::fig14_amplitudes(&unb, 1);
    let expected = fig::controller_gain_at_speed() * r_b;
    println!(
        "bearing B: orbit {:.2} µm, current amplitude {i_b:.4} A, |C(jΩ)| r = {expected:.4} A, \
         force {f_b:.1} N",
        1e6 * r_b
    );
    assert!((i_b - expected).abs() < 0.05 * expected);
    assert!(panels[2].title.contains("|C(jΩ)|"));
    let peak = unb
        .rows
        .iter()
        .map(|r| 1e6 * r.s[1].hypot(r.s[3]))
        .fold(0.0f64, f64::max);
    println!(
        "(b) title: {:?}; peak radius at B {peak:.2} µm",
        panels[1].title
    );
    assert!(panels[1].title.contains(&format!("{peak:.1} µm")));
    let all: Vec<String> = texts(&svg).into_iter().map(|t| t.text).collect();
    assert!(!all.iter().any(|t| t.contains("(+ coil)")));
    assert_legend_is_drawn("fig14", &svg, &panels);
    assert_no_overlap("fig14", &svg);
    assert_inside("fig14", &svg, 1.0);
}

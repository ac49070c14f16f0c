//! The rotor's shell modes (MODEL.md §10, paper Sec. 3.2 / Fig. 5): the laws the closed form
//! obeys, and the paper rotor's numbers of §10 to 0.1%.
//!
//! Laws checked:
//! - ring limit: as `lam = R/h -> 0` mode B tends to mode A (`wB0 -> wA0`, `m_B -> n^2 + 1`);
//! - stationary frame: `w_FW w_BW = w0^2` at every speed (no standing-wave critical speed);
//! - the frames differ by exactly `n Omega`: `w_FW = w_fw + n Omega`, `w_BW = w_bw - n Omega`;
//! - Bryan's effect: in the rotating frame `(w_bw - w_fw) / (2 n Omega) -> 2/(n^2+1)`
//!   (= 0.4 for n = 2) as `Omega -> 0`;
//! - every frequency scales with `sqrt(E)`.

use rotorsweep::physics::flywheel::{
    FlywheelDesign, PAPER_BETA, PAPER_HEIGHT_M, rad_s_to_rpm, rpm_to_rad_s,
};
use rotorsweep::physics::shell::{
    DEFAULT_YOUNGS_MODULUS_PA, Frame, ShellGeometry, ShellKind, ShellMode, ShellSummary,
    beta_at_unit_margin, campbell_curves, mass_factor, mode_a_rest, mode_b_rest,
};
use std::f64::consts::PI;

const E: f64 = DEFAULT_YOUNGS_MODULUS_PA;

fn paper() -> FlywheelDesign {
    FlywheelDesign::new(PAPER_BETA, Some(PAPER_HEIGHT_M))
}

fn hz(w: f64) -> f64 {
    w / (2.0 * PI)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn ring_limit_mode_b_equals_mode_a() {
    for n in [2u32, 3] {
        for h in [1e2, 1e4, 1e6] {
            let g = ShellGeometry::new(PAPER_BETA, h);
            let (a, b) = (mode_a_rest(&g, n, E), mode_b_rest(&g, n, E));
            let (ma, mb) = (
                mass_factor(ShellKind::A, n, g.lam()),
                mass_factor(ShellKind::B, n, g.lam()),
            );
            println!(
                "n={n} lam={:.1e}: wB0/wA0 measured {:.12}, expected -> 1; m_B {mb:.9} vs m_A {ma}",
                g.lam(),
                b / a
            );
            // The corrections are O(lam^2).
            let tol = 20.0 * g.lam() * g.lam();
            assert!(rel(b, a) <= tol, "n={n} h={h}: wB0 {b} vs wA0 {a}");
            assert!(rel(mb, ma) <= tol, "n={n} h={h}: m_B {mb} vs m_A {ma}");
        }
    }
}

#[test]
fn stationary_product_is_w0_squared() {
    let d = paper();
    let g = ShellGeometry::of(&d);
    for n in [2u32, 3] {
        for kind in [ShellKind::A, ShellKind::B] {
            let m = ShellMode::new(&g, n, kind, E);
            for k in 0..=10 {
                let w = d.omega_max * 3.0 * k as f64 / 10.0;
                let b = m.at_speed(w, Frame::Stationary);
                let p = b.fw_rad_s * b.bw_rad_s;
                let w02 = m.w0_rad_s * m.w0_rad_s;
                println!(
                    "n={n} {kind:?} Omega={w:.0} rad/s: w_FW w_BW / w0^2 measured {:.15}, expected 1",
                    p / w02
                );
                assert!(rel(p, w02) < 1e-12, "product {p} vs {w02}");
            }
        }
    }
}

#[test]
fn frames_differ_by_n_omega() {
    let d = paper();
    let g = ShellGeometry::of(&d);
    for n in [2u32, 3] {
        for kind in [ShellKind::A, ShellKind::B] {
            let m = ShellMode::new(&g, n, kind, E);
            for k in 1..=8 {
                let w = d.omega_max * k as f64 / 4.0;
                let s = m.at_speed(w, Frame::Stationary);
                let r = m.at_speed(w, Frame::Rotating);
                let nw = f64::from(n) * w;
                println!(
                    "n={n} {kind:?} Omega={w:.0}: w_FW - w_fw = {:.9}, w_bw - w_BW = {:.9}, expected n Omega = {nw:.9}",
                    s.fw_rad_s - r.fw_rad_s,
                    r.bw_rad_s - s.bw_rad_s
                );
                assert!((s.fw_rad_s - r.fw_rad_s - nw).abs() <= 1e-9 * nw);
                assert!((r.bw_rad_s - s.bw_rad_s - nw).abs() <= 1e-9 * nw);
            }
        }
    }
}

#[test]
fn bryan_factor_n2_rotating_frame() {
    let g = ShellGeometry::of(&paper());
    let m = ShellMode::new(&g, 2, ShellKind::A, E);
    let expected = 2.0 / (2.0 * 2.0 + 1.0);
    for w in [1e-3, 1e-1, 1.0] {
        let r = m.at_speed(w, Frame::Rotating);
        let bryan = (r.bw_rad_s - r.fw_rad_s) / (2.0 * 2.0 * w);
        println!(
            "Omega={w} rad/s: (w_bw - w_fw)/(2 n Omega) measured {bryan:.12}, expected 2/(n^2+1) = {expected}"
        );
        assert!((bryan - expected).abs() < 1e-9, "Bryan factor {bryan}");
    }
    // Stationary frame: the pattern turns with (n^2-1)/(n^2+1) = 0.6 of the spin.
    let s = m.at_speed(1e-3, Frame::Stationary);
    let inertial = (s.fw_rad_s - s.bw_rad_s) / (2.0 * 2.0 * 1e-3);
    println!("stationary (w_FW - w_BW)/(2 n Omega) measured {inertial:.9}, expected 0.6");
    assert!((inertial - 0.6).abs() < 1e-9);
}

#[test]
fn frequencies_scale_with_sqrt_e() {
    let d = paper();
    let a = ShellSummary::new(&d, E);
    let b = ShellSummary::new(&d, 4.0 * E);
    println!(
        "f0 at 4E / f0 at E: measured {:.12}, expected 2",
        b.f0_hz / a.f0_hz
    );
    assert!((b.f0_hz / a.f0_hz - 2.0).abs() < 1e-12);
    assert!((b.margin / a.margin - 2.0).abs() < 1e-12);
}

#[test]
fn paper_rotor_numbers_of_model_section_10() {
    let d = paper();
    let top_rpm = rad_s_to_rpm(d.omega_max);
    println!("top speed: measured {top_rpm:.1} rpm, expected 17,990");
    assert!(rel(top_rpm, 17_990.0) < 1e-3);

    let g = ShellGeometry::of(&d);
    let a = ShellMode::new(&g, 2, ShellKind::A, E);
    let b = ShellMode::new(&g, 2, ShellKind::B, E);
    let w = d.omega_max;
    let (sa, ra) = (
        a.at_speed(w, Frame::Stationary),
        a.at_speed(w, Frame::Rotating),
    );
    let s = ShellSummary::new(&d, E);
    let checks = [
        ("mode A at rest (Hz)", hz(a.w0_rad_s), 486.2),
        ("stationary FW at top speed (Hz)", hz(sa.fw_rad_s), 964.7),
        ("stationary BW at top speed (Hz)", hz(sa.bw_rad_s), 245.1),
        ("rotating fw at top speed (Hz)", hz(ra.fw_rad_s), 365.0),
        ("rotating bw at top speed (Hz)", hz(ra.bw_rad_s), 844.8),
        ("mode B at rest (Hz)", hz(b.w0_rad_s), 531.9),
        ("shell_f0_hz", s.f0_hz, 486.2),
        ("shell_bw_hz", s.bw_hz, 245.1),
        ("shell_fw_rot_hz", s.fw_rot_hz, 365.0),
        (
            "beta with mode A at rest = top speed",
            beta_at_unit_margin(E).expect("the margin crosses 1"),
            0.936,
        ),
    ];
    let mut bad = Vec::new();
    for (what, measured, expected) in checks {
        let r = rel(measured, expected);
        println!("{what}: measured {measured:.4}, expected {expected} (rel {r:.2e})");
        // a NaN measurement fails too (r > bar alone is false for NaN)
        if r.is_nan() || r > 1e-3 {
            bad.push(what);
        }
    }
    assert!(bad.is_empty(), "off by more than 0.1%: {bad:?}");
    // §10 prints the margin to three digits ("1.62x"): checked to that precision.
    println!(
        "margin f0 / top speed: measured {:.4}, expected 1.62 (to +-0.005)",
        s.margin
    );
    assert!((s.margin - 1.62).abs() <= 0.005, "margin {}", s.margin);
}

#[test]
fn campbell_curves_match_the_modes() {
    let d = paper();
    let speeds: Vec<f64> = (0..=18).map(|k| rpm_to_rad_s(1000.0 * k as f64)).collect();
    for frame in [Frame::Stationary, Frame::Rotating] {
        let curves = campbell_curves(&d, E, &speeds, frame);
        let kinds: Vec<(u32, ShellKind)> = curves.iter().map(|c| (c.mode.n, c.mode.kind)).collect();
        assert_eq!(
            kinds,
            [
                (2, ShellKind::A),
                (2, ShellKind::B),
                (3, ShellKind::A),
                (3, ShellKind::B)
            ]
        );
        for c in &curves {
            assert_eq!(c.frame, frame);
            assert_eq!(c.fw_hz.len(), speeds.len());
            // At rest both branches are the rest frequency.
            let f0 = hz(c.mode.w0_rad_s);
            assert!(rel(c.fw_hz[0], f0) < 1e-12 && rel(c.bw_hz[0], f0) < 1e-12);
            let last = c.mode.at_speed(speeds[18], frame);
            println!(
                "{} {}: at 18,000 rpm fw {:.1} Hz, bw {:.1} Hz",
                c.label(),
                frame.name(),
                c.fw_hz[18],
                c.bw_hz[18]
            );
            assert_eq!(c.fw_hz[18], hz(last.fw_rad_s));
            assert_eq!(c.bw_hz[18], hz(last.bw_rad_s));
        }
    }
}

/// The Sec. 3.2 / Fig. 5 verdict rows: what MODEL.md §10 says the model finds (first mode
/// 1.62x, not "nearly twice"; the pure-radial split not negligible; the radial-shearing
/// forward branch falls and stays above 1x in the rotating frame), and the map cells past
/// beta ~ 0.9366 counted.
#[test]
fn shell_verdict_rows() {
    use rotorsweep::paper::shell::{cell_margin_below_one, shell_verdicts};
    use rotorsweep::paper::table::{Level, Table};
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cases.csv");
    // Two P values at each of three betas; heights from eq. (8).
    let mut csv = String::from("case_id,beta,height_m,p_a_per_m\n");
    let mut id = 0;
    for b in [0.9, 0.93, 0.95] {
        for p in [2000.0, 24000.0] {
            let h = FlywheelDesign::new(b, None).h_m;
            csv.push_str(&format!("{id},{b},{h},{p}\n"));
            id += 1;
        }
    }
    std::fs::write(&path, csv).unwrap();
    let t = Table::read(&path).unwrap();
    let v = shell_verdicts(E, &t, "fig05_campbell.png");
    for r in &v {
        println!(
            "{} | {} | {} | {:?}",
            r.source, r.paper, r.measured, r.level
        );
    }
    assert_eq!(v.len(), 5);
    let levels: Vec<Level> = v.iter().map(|r| r.level).collect();
    assert_eq!(
        levels,
        [
            Level::NotComparable,
            Level::NotComparable,
            Level::NotComparable,
            Level::New,
            Level::New
        ],
        "the paper's 3-D FE is not comparable with the ring model and an assumed E"
    );
    // what the ring model alone says: twice not reproduced, split contradicted, shearing FW
    // holds (rotating)
    for (r, says) in v.iter().zip(["differs", "differs", "agrees"]) {
        assert!(
            r.measured
                .ends_with(&format!("the ring model alone would say: {says}")),
            "{}",
            r.measured
        );
    }
    assert!(v[0].measured.contains("1.62x"), "{}", v[0].measured);
    assert!(v[2].measured.starts_with("rotating frame: fw falls"));
    assert!(v[3].measured.contains("beta = 0.9366"), "{}", v[3].measured);
    assert!(
        v[4].measured.starts_with("2 of 6 cells (beta = 0.950)"),
        "{}",
        v[4].measured
    );
    assert!(cell_margin_below_one(0.95, 1.0, E) && !cell_margin_below_one(0.93, 1.0, E));
    // 2x needs E ~ 300 GPa (MODEL.md §10): at 304 GPa the first row agrees.
    let v304 = shell_verdicts(304e9, &t, "");
    println!("{}", v304[0].measured);
    assert!(
        v304[0]
            .measured
            .ends_with("the ring model alone would say: agrees"),
        "{}",
        v304[0].measured
    );
}

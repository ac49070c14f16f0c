//! Issue 30: what the Campbell and Bode pictures must show, checked in their SVGs against the
//! run's own data: every engine-order crossing of critical_speeds.csv drawn as a square (in
//! the full panel, in the zoom below its top and among the shell modes), the operating speed
//! range shaded, only rotor modes by default (the grey "other poles" only with `--all-modes`),
//! the engine-order lines labelled; the Bode frequency axis in Hz with decade ticks, and with
//! `--speed-range` a panel with the range's ends and worst speed, whose worst curve reaches the
//! printed worst peak.

use std::path::Path;

mod common;
use common::{err, rotorsweep_in as rotorsweep};

/// The text contents of the SVG's `<text>` elements, trimmed and unescaped.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            let raw = body[..body.find("</text>")?].trim();
            Some(
                raw.replace("&lt;", "<")
                    .replace("&gt;", ">")
                    .replace("&amp;", "&"),
            )
        })
        .collect()
}

/// How many filled squares of the crossing colour (orange, palette 4) the SVG holds.
fn squares(svg: &str) -> usize {
    svg.matches("<rect")
        .zip(svg.split("<rect").skip(1))
        .filter(|(_, r)| {
            let tag = &r[..r.find('>').unwrap_or(r.len())];
            tag.contains("fill=\"#E69F00\"")
        })
        .count()
}

/// Grey filled circles (the non-rotor poles' markers, palette 7).
fn grey_circles(svg: &str) -> usize {
    svg.split("<circle")
        .skip(1)
        .filter(|c| c[..c.find('>').unwrap_or(c.len())].contains("fill=\"#787878\""))
        .count()
}

/// The band polygons (translucent fills).
fn bands(svg: &str) -> usize {
    svg.matches("<polygon opacity=\"0.15\"").count()
}

fn read(d: &Path, f: &str) -> String {
    std::fs::read_to_string(d.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
}

/// The design point (JA bias state) over 0 to its top speed: 12 rotor crossings, all below
/// the zoom's top, and 10 shell crossings; each drawn once in its panel and once more in the
/// zoom (rotor), plus one legend sample per legend (panels (a) and (c)); the operating range
/// 5967-17990 rpm shaded in all four panels; only rotor modes. With the realistic chain and
/// `--all-modes` the other poles appear in grey and are named in the legend; without it there
/// are none.
#[test]
fn campbell_picture_shows_crossings_range_and_rotor_modes_only() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let chain = [
        "--sensor-cutoff",
        "10000",
        "--delay",
        "5e-5",
        "--amp-bandwidth",
        "1500",
    ];
    for (out, extra) in [("d", &[][..]), ("r", &chain[..])] {
        let mut a = vec!["campbell", "--out", out];
        a.extend(extra);
        let o = rotorsweep(&a, d);
        assert!(o.status.success(), "{}", err(&o));
        let csv = read(&d.join(out), "critical_speeds.csv");
        let rows: Vec<Vec<&str>> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .collect();
        let rotor = rows.iter().filter(|r| r[0] == "rotor").count();
        let shell = rows.iter().filter(|r| r[0] == "shell").count();
        let top_rotor = rows
            .iter()
            .filter(|r| r[0] == "rotor")
            .map(|r| r[5].parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        let svg = read(&d.join(out), "campbell.svg");
        let t = texts(&svg);
        let zoom = t
            .iter()
            .find(|s| s.starts_with("(b) zoom below"))
            .expect("a zoom panel");
        let zoom_hz: f64 = zoom["(b) zoom below ".len()..]
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        println!(
            "{out}: {rotor} rotor and {shell} shell crossings, the highest rotor one at {top_rotor:.2} Hz; zoom to {zoom_hz} Hz; {} squares, {} bands, {} grey circles",
            squares(&svg),
            bands(&svg),
            grey_circles(&svg)
        );
        assert!(zoom_hz >= 15.0 && zoom_hz >= top_rotor);
        assert_eq!((rotor, shell), (12, 10), "{csv}");
        assert_eq!(squares(&svg), 2 * rotor + shell + 2);
        assert_eq!(bands(&svg), 4);
        assert_eq!(grey_circles(&svg), 0, "non-rotor poles drawn by default");
        for must in [
            "operating range 5967-17990 rpm",
            "1x (rpm/60)",
            "2x",
            "4x",
            "forward whirl (rotor mode)",
            "backward whirl (rotor mode)",
            "critical speeds (12 engine-order crossings)",
            "critical speeds (10 engine-order crossings)",
            "speed (rpm)",
            "whirl frequency (Hz)",
        ] {
            assert!(t.iter().any(|s| s == must), "{out}: no text {must:?}");
        }
        assert!(!t.iter().any(|s| s.contains("other poles")));
    }
    let mut a = vec!["campbell", "--out", "ra", "--all-modes"];
    a.extend(chain);
    let o = rotorsweep(&a, d);
    assert!(o.status.success(), "{}", err(&o));
    let svg = read(&d.join("ra"), "campbell.svg");
    println!("ra (--all-modes): {} grey circles", grey_circles(&svg));
    assert!(grey_circles(&svg) > 100);
    assert!(
        texts(&svg)
            .iter()
            .any(|s| s == "other poles (rotor participation < 0.5)")
    );
}

/// `linear --bode` labels the frequency axis in Hz with ticks at the decades 1 to 10000 (not
/// log10 units); with `--speed-range` it draws the range's low end, worst speed and high end
/// in a second panel, and the worst speed's curve in the CSV reaches the printed
/// `worst_sensitivity_peak_db` (12.74 dB at 9302 rpm for the design point).
#[test]
fn bode_axis_in_hz_and_speed_range_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = rotorsweep(&["linear", "--scenario", "unbalance", "--bode", "s"], d);
    assert!(o.status.success(), "{}", err(&o));
    let t = texts(&read(d, "s.svg"));
    for tick in ["1", "10", "100", "1000", "10000"] {
        assert!(t.iter().any(|s| s == tick), "no tick {tick:?}: {t:?}");
    }
    assert!(t.iter().any(|s| s == "frequency (Hz, log scale)"));
    assert!(!t.iter().any(|s| s.contains("log10")));
    assert!(!t.iter().any(|s| s.contains("over the speed range")));

    let o = rotorsweep(
        &[
            "linear",
            "--scenario",
            "unbalance",
            "--speed-range",
            "--bode",
            "r",
        ],
        d,
    );
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let num = |k: &str| -> f64 {
        out.lines()
            .find_map(|l| l.strip_prefix(&format!("{k}=")))
            .unwrap_or_else(|| panic!("{k} not printed: {out}"))
            .parse()
            .unwrap()
    };
    let (worst, at) = (num("worst_sensitivity_peak_db"), num("worst_at_rpm"));
    let t = texts(&read(d, "r.svg"));
    let labels: Vec<&String> = t.iter().filter(|s| s.contains(" rpm, ")).collect();
    println!("speed-range legend: {labels:?}");
    for what in ["low end", "worst", "high end"] {
        assert!(
            labels
                .iter()
                .any(|s| s.contains(&format!("rpm, {what} (peak"))),
            "{what}"
        );
    }
    assert!(
        t.iter()
            .any(|s| s == "(b) over the speed range: the largest |S| of the four loops")
    );
    let mut rd = csv::Reader::from_path(d.join("r.csv")).unwrap();
    let h: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    println!("{h:?}");
    let col = h
        .iter()
        .position(|c| c == &format!("s_max_{at:.0}rpm_db"))
        .expect("the worst speed's column");
    assert_eq!(h.len(), 5 + 3);
    let top = rd
        .records()
        .map(|r| r.unwrap()[col].parse::<f64>().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "worst speed {at} rpm: printed worst peak {worst} dB, largest in its CSV column {top} dB"
    );
    assert!((top - worst).abs() < 1e-3);
}

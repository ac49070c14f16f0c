//! Reading the pictures' SVG files back for picture tests: the text elements with their boxes
//! (from the embedded font's metrics, as plotters lays text out), pairwise overlap of those
//! boxes, and the legend entries of line panels.

use rotorsweep::plot::{Panel, text_extent};

/// One `<text>` element of an SVG written by the pictures.
#[derive(Debug, Clone)]
pub struct SvgText {
    /// The text (XML entities decoded).
    pub text: String,
    /// Left, top, right, bottom (pixels).
    pub bbox: (f64, f64, f64, f64),
    /// Drawn rotated (axis labels of y axes); its box is the rotated one.
    pub rotated: bool,
}

/// The value of attribute `name` in the tag `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let at = tag.find(&key)? + key.len();
    let end = tag[at..].find('"')? + at;
    Some(&tag[at..end])
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Every text element of `svg` with its box. plotters writes `font-size` as the font's pixel
/// size / 1.24 and places the box by `text-anchor` (x) and `dy` (y: 0.76em = top, 0.5ex =
/// centre, -0.5ex = bottom, none = baseline).
pub fn texts(svg: &str) -> Vec<SvgText> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(a) = rest.find("<text ") {
        let tag_end = rest[a..].find('>').unwrap() + a;
        let tag = &rest[a..tag_end];
        let close = rest[tag_end..].find("</text>").unwrap() + tag_end;
        let text = unescape(rest[tag_end + 1..close].trim());
        rest = &rest[close..];
        let num = |n: &str| {
            attr(tag, n)
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        let (x, y, size) = (num("x"), num("y"), num("font-size") * 1.24);
        let (w, h) = text_extent(&text, size).unwrap();
        let (w, h) = (w as f64, h as f64);
        let left = match attr(tag, "text-anchor") {
            Some("middle") => x - w / 2.0,
            Some("end") => x - w,
            _ => x,
        };
        let top = match attr(tag, "dy") {
            Some("0.76em") => y,
            Some("0.5ex") => y - h / 2.0,
            Some("-0.5ex") => y - h,
            _ => y - 0.8 * h,
        };
        let rotated = attr(tag, "transform").is_some();
        let bbox = if rotated {
            // rotate(270) about (x, y): the text runs upwards from the anchor
            let (l, t) = (left - x, top - y);
            (x + t, y - (l + w), x + t + h, y - l)
        } else {
            (left, top, left + w, top + h)
        };
        out.push(SvgText {
            text,
            bbox,
            rotated,
        });
    }
    out
}

/// The pairs of texts of `svg` whose boxes overlap by more than `slack` pixels both ways
/// (glyph boxes include some blank room, so touching labels are not counted).
pub fn overlapping(svg: &str, slack: f64) -> Vec<(String, String)> {
    let t = texts(svg);
    let mut out = Vec::new();
    for (i, a) in t.iter().enumerate() {
        for b in &t[i + 1..] {
            let ox = a.bbox.2.min(b.bbox.2) - a.bbox.0.max(b.bbox.0);
            let oy = a.bbox.3.min(b.bbox.3) - a.bbox.1.max(b.bbox.1);
            if ox > slack && oy > slack {
                out.push((a.text.clone(), b.text.clone()));
            }
        }
    }
    out
}

/// Asserts that no two texts of the picture `name` overlap, printing how many were checked.
pub fn assert_no_overlap(name: &str, svg: &str) {
    let n = texts(svg).len();
    let bad = overlapping(svg, 1.0);
    println!("{name}: {n} text boxes, {} overlapping pairs", bad.len());
    assert!(bad.is_empty(), "{name}: overlapping labels {bad:?}");
}

/// Asserts that the legend texts of `panels` in `svg` are exactly their drawn series: every
/// labelled series with a finite point has its label in the SVG, and a labelled series with
/// none has not (nothing drawn, nothing listed). Returns the number of legend entries.
pub fn assert_legend_is_drawn(name: &str, svg: &str, panels: &[Panel]) -> usize {
    let all: Vec<String> = texts(svg).into_iter().map(|t| t.text).collect();
    let mut n = 0;
    for p in panels {
        for s in p.series.iter().filter(|s| !s.label.is_empty()) {
            let drawn =
                s.x.iter()
                    .zip(&s.y)
                    .any(|(x, y)| x.is_finite() && y.is_finite());
            let listed = all.iter().any(|t| t == &s.label);
            assert_eq!(
                drawn, listed,
                "{name}: series {:?} drawn = {drawn} but listed = {listed}",
                s.label
            );
            n += usize::from(listed);
        }
    }
    println!("{name}: {n} legend entries, each a drawn series");
    n
}

/// Asserts that every text box of `svg` lies inside the picture (its `<svg width height>`),
/// within `slack` pixels: no title or label runs off the edge.
pub fn assert_inside(name: &str, svg: &str, slack: f64) {
    let tag = &svg[..svg.find('>').unwrap()];
    let (w, h): (f64, f64) = (
        attr(tag, "width").unwrap().parse().unwrap(),
        attr(tag, "height").unwrap().parse().unwrap(),
    );
    let t = texts(svg);
    let out: Vec<&SvgText> = t
        .iter()
        .filter(|t| {
            t.bbox.0 < -slack || t.bbox.1 < -slack || t.bbox.2 > w + slack || t.bbox.3 > h + slack
        })
        .collect();
    println!(
        "{name}: {} texts inside {w} x {h}, {} outside",
        t.len(),
        out.len()
    );
    assert!(out.is_empty(), "{name}: texts off the picture: {out:?}");
}

//! Reading the pictures' SVG files back for picture tests: the text elements with their boxes
//! (from the embedded font's metrics, as plotters lays text out), pairwise overlap of those
//! boxes, the legend entries of line panels, and the level tags of maps against their lines
//! (inside the chart, on their own line only, no short piece of it poking out).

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

/// The numbers of attribute `name` of `tag` (0 where missing).
fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).and_then(|v| v.parse().ok()).unwrap_or(0.0)
}

/// The elements of `svg` in order: (name, the start tag, the text up to the next element).
fn elements(svg: &str) -> Vec<(&str, &str, &str)> {
    svg.split('<')
        .skip(1)
        .filter(|e| !e.starts_with('/'))
        .map(|e| {
            let end = e.find('>').unwrap_or(e.len());
            let name = e.split([' ', '>', '/']).next().unwrap_or("");
            (name, &e[..end], e.get(end + 1..).unwrap_or(""))
        })
        .collect()
}

/// A box in pixels: left, top, right, bottom.
pub type Bbox = (f64, f64, f64, f64);

/// A level tag of a map: its text and its box (left, top, right, bottom).
#[derive(Debug, Clone)]
pub struct SvgTag {
    /// The tag's text.
    pub text: String,
    /// Left, top, right, bottom (pixels).
    pub bbox: Bbox,
}

/// The rectangle of a `<rect>` start tag.
fn rect_box(tag: &str) -> Bbox {
    let (x, y) = (num(tag, "x"), num(tag, "y"));
    (x, y, x + num(tag, "width"), y + num(tag, "height"))
}

/// The level tags of a map SVG (a white box, its black outline, then its text, as
/// `draw_level_tags` writes them) and the other black outlines (chart frames).
pub fn level_tags(svg: &str) -> (Vec<SvgTag>, Vec<Bbox>) {
    let el = elements(svg);
    let (mut tags, mut frames) = (Vec::new(), Vec::new());
    let outline = |t: &str| attr(t, "fill") == Some("none") && attr(t, "stroke") == Some("#000000");
    for (i, (name, tag, _)) in el.iter().enumerate() {
        if *name != "rect" {
            continue;
        }
        let white = attr(tag, "fill") == Some("#FFFFFF");
        match (el.get(i + 1), el.get(i + 2)) {
            (Some(("rect", o, _)), Some(("text", _, body)))
                if white && outline(o) && rect_box(o) == rect_box(tag) =>
            {
                tags.push(SvgTag {
                    text: unescape(body.trim()),
                    bbox: rect_box(tag),
                })
            }
            _ if outline(tag)
                && !(i > 0 && el[i - 1].0 == "rect" && rect_box(el[i - 1].1) == rect_box(tag)) =>
            {
                frames.push(rect_box(tag))
            }
            _ => {}
        }
    }
    (tags, frames)
}

/// The level lines of a map SVG: the white 6 px halos drawn under each whole line.
pub fn level_lines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    elements(svg)
        .into_iter()
        .filter(|(n, t, _)| {
            *n == "polyline"
                && attr(t, "stroke") == Some("#FFFFFF")
                && attr(t, "stroke-width") == Some("6")
        })
        .map(|(_, t, _)| {
            attr(t, "points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| {
                    let (x, y) = p.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect()
        })
        .collect()
}

/// The lengths (pixels) of the runs of polyline `p` outside box `b`, found by walking the
/// line in steps of 1/8 px (the runs at both ends and between visits of the box; none when
/// the line never enters it).
fn runs_outside(p: &[(f64, f64)], b: Bbox) -> (bool, Vec<f64>) {
    const STEP: f64 = 0.125;
    let inside = |q: (f64, f64)| q.0 >= b.0 && q.0 <= b.2 && q.1 >= b.1 && q.1 <= b.3;
    let (mut runs, mut cur, mut entered) = (Vec::new(), 0.0, false);
    for w in p.windows(2) {
        let len = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        let n = (len / STEP).ceil().max(1.0) as usize;
        for s in 0..n {
            let t = s as f64 / n as f64;
            let q = (
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            );
            if inside(q) {
                entered = true;
                if cur > 0.0 {
                    runs.push(cur);
                }
                cur = 0.0;
            } else {
                cur += len / n as f64;
            }
        }
    }
    if cur > 0.0 {
        runs.push(cur);
    }
    (entered, runs)
}

/// What is wrong with the level tags of a map SVG, one line each: a tag not wholly inside a
/// chart frame; a tag on no line, or touching (within 1.5 px, a line's half width) more
/// than one line, so it hides or names another; a piece of its own line between 1 and
/// `min_piece` px long beside the box (an end poking out reads as a clipped tag). Also the
/// number of tags and lines checked.
pub fn tag_problems(svg: &str, min_piece: f64) -> (usize, usize, Vec<String>) {
    let (tags, frames) = level_tags(svg);
    let lines = level_lines(svg);
    let mut bad = Vec::new();
    for t in &tags {
        let b = t.bbox;
        if !frames
            .iter()
            .any(|f| b.0 >= f.0 && b.1 >= f.1 && b.2 <= f.2 && b.3 <= f.3)
        {
            bad.push(format!(
                "tag {:?} at {b:?} is not inside a chart frame",
                t.text
            ));
        }
        let grown = (b.0 - 1.5, b.1 - 1.5, b.2 + 1.5, b.3 + 1.5);
        let on: Vec<usize> = (0..lines.len())
            .filter(|&i| runs_outside(&lines[i], grown).0)
            .collect();
        if on.len() != 1 {
            bad.push(format!(
                "tag {:?} at {b:?} touches {} lines (its own only is allowed)",
                t.text,
                on.len()
            ));
        }
        for &i in &on {
            let (_, runs) = runs_outside(&lines[i], b);
            for r in runs.iter().filter(|&&r| r >= 1.0 && r < min_piece) {
                bad.push(format!(
                    "tag {:?} at {b:?}: a {r:.1} px piece of line {i} beside it",
                    t.text
                ));
            }
        }
    }
    (tags.len(), lines.len(), bad)
}

/// Asserts that the level tags of map `name` are clear ([`tag_problems`] with 8 px: the
/// placement keeps 10), printing what it checked.
pub fn assert_tags_clear(name: &str, svg: &str) {
    let (n, l, bad) = tag_problems(svg, 8.0);
    println!(
        "{name}: {n} level tags on {l} lines, {} problems {bad:#?}",
        bad.len()
    );
    assert!(bad.is_empty(), "{name}: level tags {bad:#?}");
}

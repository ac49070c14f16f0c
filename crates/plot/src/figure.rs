//! The drawing kit every picture shares: the embedded font, the line styles and series of line
//! panels, writing a figure's PNG and SVG all-or-nothing, the palette, ticks and dashes.

use model::error::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// DejaVu Sans (Bitstream Vera license, `assets/fonts/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/fonts/DejaVuSans.ttf"
));

/// The font family every picture uses (registered from [`FONT`]).
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters once.
fn register_font() -> Result<(), Error> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        ["sans-serif", "serif", "monospace"]
            .iter()
            .all(|name| plotters::style::register_font(name, FontStyle::Normal, FONT).is_ok())
    });
    if ok {
        Ok(())
    } else {
        Err(Error::Plot(
            "the embedded font DejaVuSans.ttf is not a valid font".into(),
        ))
    }
}

/// The width and height in pixels of `text` set in the embedded font at `font_px` pixels, as
/// plotters lays it out (its glyph boxes): what the pictures' label placement uses, and what a
/// test needs to tell whether two labels of a picture overlap.
pub fn text_extent(text: &str, font_px: f64) -> Result<(u32, u32), Error> {
    register_font()?;
    let font: FontDesc = (FAMILY, font_px).into();
    let ((x0, y0), (x1, y1)) = font
        .box_size(text)
        .map(|(w, h)| ((0, 0), (w as i32, h as i32)))
        .map_err(|e| Error::Plot(format!("measuring {text:?}: {e}")))?;
    Ok(((x1 - x0) as u32, (y1 - y0) as u32))
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Line {
    /// A solid line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// A dash-dotted line.
    DashDotted,
    /// A dotted line.
    Dotted,
    /// Filled circles at the points, no line.
    Markers,
    /// A solid line with open circles at the points (at most about 40 circles are drawn on a
    /// long series, evenly spaced, so they stay legible).
    LineMarkers,
    /// Filled triangles at the points, no line (outcome markers of line plots).
    Triangles,
    /// Filled squares at the points, no line.
    Squares,
    /// Crosses at the points, no line.
    Crosses,
    /// A translucent filled polygon through the points (a shaded band, e.g. an operating
    /// range: its four corners), no line.
    Band,
}

/// A series' look: line kind and colour (an index into a colour-blind-safe palette, Okabe–Ito;
/// indices wrap).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Style {
    /// Line kind.
    pub line: Line,
    /// Colour index (0 blue, 1 vermillion, 2 green, 3 purple, 4 orange, 5 sky blue, 6 black,
    /// 7 grey).
    pub colour: usize,
}

impl Style {
    /// A style of `line` in colour `colour`.
    pub fn new(line: Line, colour: usize) -> Self {
        Style { line, colour }
    }
    /// Solid line.
    pub fn solid(colour: usize) -> Self {
        Self::new(Line::Solid, colour)
    }
    /// Dashed line.
    pub fn dashed(colour: usize) -> Self {
        Self::new(Line::Dashed, colour)
    }
    /// Dash-dotted line.
    pub fn dash_dotted(colour: usize) -> Self {
        Self::new(Line::DashDotted, colour)
    }
    /// Dotted line.
    pub fn dotted(colour: usize) -> Self {
        Self::new(Line::Dotted, colour)
    }
    /// Markers only.
    pub fn markers(colour: usize) -> Self {
        Self::new(Line::Markers, colour)
    }
    /// Solid line with circles.
    pub fn line_markers(colour: usize) -> Self {
        Self::new(Line::LineMarkers, colour)
    }
    /// A shaded band.
    pub fn band(colour: usize) -> Self {
        Self::new(Line::Band, colour)
    }
}

/// One x-y series. Points with a non-finite coordinate are skipped (a line is broken there);
/// `x` and `y` pair up to the shorter length. An empty `label` keeps it out of the legend.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Look.
    pub style: Style,
}

/// One panel of [`line_panels`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel title, e.g. "(a) 100 N step".
    pub title: String,
    /// x-axis label with unit, e.g. "t (s)".
    pub x_label: String,
    /// y-axis label with unit, e.g. "x_A (mm)".
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// One unit is as long on x as on y (orbits: a circle stays a circle). The ranges fitted
    /// to the data are widened about their centres until the scales match.
    pub equal_axes: bool,
}

/// `stem` + `.ext` (the stem may hold dots, so no `with_extension`).
fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Result of drawing on one backend.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A picture that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Refuses to draw over the picture `<stem>.png` / `<stem>.svg` when either exists (the
/// commands without `--overwrite`): an input error naming the file (a symbolic link there,
/// dangling or not, is named as one: [`model::output::refuse_link`]).
pub fn refuse_existing(stem: &Path) -> Result<(), Error> {
    for ext in ["png", "svg"] {
        let p = with_ext(stem, ext);
        model::output::refuse_link(&p)?;
        if std::fs::symlink_metadata(&p).is_ok() {
            return Err(Error::Input(format!(
                "{}: the picture exists; pass --overwrite to replace it, or choose another --out",
                p.display()
            )));
        }
    }
    Ok(())
}

/// Renders `fig` to `<stem>.png` and `<stem>.svg`, both or neither. Both are rendered in
/// memory (the PNG encoded as plotters' bitmap backend encodes it, byte for byte) and written
/// with [`model::output::AtomicFile`], so a missing or read-only folder or a full disk is one
/// I/O error naming the picture and the operating system's cause, and leaves no temporary file;
/// a symbolic link at either name is refused.
pub(crate) fn write_figure(stem: &Path, fig: &impl Figure) -> Result<(), Error> {
    use image::ImageEncoder;
    use std::io::Write;
    register_font()?;
    let png = with_ext(stem, "png");
    let svg = with_ext(stem, "svg");
    for p in [&png, &svg] {
        model::output::refuse_link(p)?;
    }
    let fail = |path: &Path, e: Box<dyn std::error::Error>| {
        Error::Plot(format!("{}: {e}", path.display()))
    };
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(|e| fail(&png, e))?;
        root.present().map_err(|e| fail(&png, e.into()))?;
    }
    let mut png_bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png_bytes)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| fail(&png, e.into()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(|e| fail(&svg, e))?;
        root.present().map_err(|e| fail(&svg, e.into()))?;
    }
    let mut png_file = model::output::AtomicFile::create(&png)?;
    png_file
        .writer()
        .write_all(&png_bytes)
        .map_err(|e| Error::io(&png, e))?;
    model::output::write_atomic(&svg, text.as_bytes())?;
    png_file.commit().inspect_err(|_| {
        let _ = std::fs::remove_file(&svg);
    })
}

/// The series palette (Okabe & Ito, colour-blind safe).
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(120, 120, 120),
];

/// Colour `k` of [`PALETTE`] (wrapping).
pub(crate) fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// Tick values on a linear axis `lo..hi`: multiples of the smallest step from
/// {1, 2, 2.5, 5} × 10^k giving at most `max_n` ticks.
pub(crate) fn linear_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return vec![lo];
    }
    let base = 10f64.powf((span / max_n as f64).log10().floor() - 1.0);
    let step = [1.0, 2.0, 2.5, 5.0]
        .iter()
        .flat_map(|m| (0..4).map(move |e| m * base * 10f64.powi(e)))
        .filter(|st| ((span / st).floor() as usize) < max_n)
        .fold(f64::INFINITY, f64::min);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Ticks on a log axis whose drawing coordinate is `u = log10(value)`, `ulo..uhi`: at
/// {1, 2, 5} × 10^k, or decades only when those are too many, or 1..9 × 10^k when too few.
pub(crate) fn log_ticks(ulo: f64, uhi: f64, max_n: usize) -> Vec<f64> {
    let at = |ms: &[f64]| -> Vec<f64> {
        let (k0, k1) = (ulo.floor() as i32 - 1, uhi.ceil() as i32 + 1);
        (k0..=k1)
            .flat_map(|k| ms.iter().map(move |m| (m * 10f64.powi(k)).log10()))
            .filter(|u| *u >= ulo - 1e-12 && *u <= uhi + 1e-12)
            .collect()
    };
    let t = at(&[1.0, 2.0, 5.0]);
    if t.len() > max_n {
        return at(&[1.0]);
    }
    if t.len() < 3 {
        return at(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    }
    t
}

/// A linear f64 axis with given tick positions (plotters' `WithKeyPoints` lacks a label
/// formatter for f64, so this is the small equivalent; labels come from the mesh's formatter).
pub(crate) struct TickAxis {
    inner: plotters::coord::types::RangedCoordf64,
    ticks: Vec<f64>,
}

impl TickAxis {
    /// `lo..hi` with ticks at `ticks`.
    pub(crate) fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Self {
        TickAxis {
            inner: (lo..hi).into(),
            ticks,
        }
    }
}

impl Ranged for TickAxis {
    type ValueType = f64;
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }
}

/// The shortest label of `v` (fixed notation, or scientific for magnitudes >= 1e5 or < 1e-3)
/// that reads back within `tol`.
pub(crate) fn short_label(v: f64, tol: f64) -> String {
    if v == 0.0 || v.abs() < tol * 1e-3 {
        return "0".into();
    }
    let sci = v.abs() >= 1e5 || v.abs() < 1e-3;
    for d in 0..=8 {
        let s = if sci {
            format!("{v:.d$e}")
        } else {
            format!("{v:.d$}")
        };
        if s.parse::<f64>().is_ok_and(|r| (r - v).abs() <= tol) {
            return s;
        }
    }
    format!("{v:e}")
}

/// A tick-label formatter for a linear axis with ticks `ticks`: one number of decimals for
/// every label, the fewest that write each tick exactly (within a thousandth of the step);
/// scientific notation when the largest tick is >= 1e6 or < 1e-3 in magnitude (so gains up to
/// 148000 A/m read "4000", "148000", not "4.00e3").
pub(crate) fn tick_format(ticks: &[f64]) -> impl Fn(&f64) -> String + use<> {
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let mag = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = if step.is_finite() {
        step * 1e-3
    } else {
        mag * 1e-3
    };
    let sci = mag >= 1e6 || (mag > 0.0 && mag < 1e-3);
    let fmt = move |v: f64, d: usize| {
        if sci {
            format!("{v:.d$e}")
        } else {
            format!("{v:.d$}")
        }
    };
    let d = (0..=8)
        .find(|&d| {
            ticks
                .iter()
                .all(|&v| fmt(v, d).parse::<f64>().is_ok_and(|r| (r - v).abs() <= tol))
        })
        .unwrap_or(8);
    move |v: &f64| {
        // Avoid "-0.00".
        if v.abs() <= tol {
            if sci { "0".to_string() } else { fmt(0.0, d) }
        } else {
            fmt(*v, d)
        }
    }
}

/// Splits a polyline (backend pixel lengths measured by `to_px`) into dashes: `pattern` is
/// on/off lengths in pixels. Returns the "on" pieces, in data coordinates (interpolated
/// linearly, exact for linear axes).
pub(crate) fn dashes(
    pts: &[(f64, f64)],
    pattern: &[f64],
    to_px: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    if pts.len() < 2 || pattern.is_empty() {
        return out;
    }
    let mut k = 0; // pattern index (even: on)
    let mut left = pattern[0]; // pixels left in the current pattern piece
    let mut cur: Vec<(f64, f64)> = vec![pts[0]];
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (pa, pb) = (to_px(&a), to_px(&b));
        let len = (((pb.0 - pa.0) as f64).powi(2) + ((pb.1 - pa.1) as f64).powi(2)).sqrt();
        let mut t0 = 0.0;
        let mut rem = len;
        while rem > left {
            let t = t0 + left / len;
            let p = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if k % 2 == 0 {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![p];
            }
            rem -= left;
            t0 = t;
            k = (k + 1) % pattern.len();
            left = pattern[k];
        }
        left -= rem;
        if k % 2 == 0 {
            cur.push(b);
        }
    }
    if k % 2 == 0 && cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// Dash pattern (pixels) of a line kind; `None` for solid lines and markers.
pub(crate) fn pattern(line: Line) -> Option<&'static [f64]> {
    match line {
        Line::Dashed => Some(&[12.0, 7.0]),
        Line::DashDotted => Some(&[14.0, 5.0, 3.0, 5.0]),
        Line::Dotted => Some(&[3.0, 4.0]),
        Line::Solid
        | Line::Markers
        | Line::LineMarkers
        | Line::Triangles
        | Line::Squares
        | Line::Crosses
        | Line::Band => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 100-pixel straight line with a 10 on / 10 off pattern gives 5 dashes of 10 px.
    #[test]
    fn dashes_follow_the_pattern() {
        let pts = [(0.0, 0.0), (50.0, 0.0), (100.0, 0.0)];
        let d = dashes(&pts, &[10.0, 10.0], |p| (p.0 as i32, p.1 as i32));
        println!("dashes: {d:?}");
        assert_eq!(d.len(), 5);
        for (k, piece) in d.iter().enumerate() {
            let (x0, x1) = (piece[0].0, piece[piece.len() - 1].0);
            assert!((x0 - 20.0 * k as f64).abs() < 1e-9 && (x1 - x0 - 10.0).abs() < 1e-9);
        }
    }

    /// Ticks are round numbers and their labels carry as many decimals as the step needs.
    #[test]
    fn ticks_and_labels() {
        let t = linear_ticks(0.0, 0.046, 8);
        let f = tick_format(&t);
        let labels: Vec<String> = t.iter().map(&f).collect();
        println!("0..0.046: {labels:?}");
        assert_eq!(labels, ["0.00", "0.01", "0.02", "0.03", "0.04"]);
        let t = linear_ticks(4000.0, 24000.0, 8);
        println!("4000..24000: {t:?}");
        assert_eq!(t, [5000.0, 10000.0, 15000.0, 20000.0]);
        assert_eq!(tick_format(&t)(&10000.0), "10000");
        // the realistic chain's P axis (cell values 4000 .. 148000): plain numbers
        let t: Vec<f64> = (0..10).map(|k| 4000.0 + 16000.0 * k as f64).collect();
        let labels: Vec<String> = t.iter().map(|v| tick_format(&t)(v)).collect();
        println!("4000..148000: {labels:?}");
        assert_eq!((labels[0].as_str(), labels[9].as_str()), ("4000", "148000"));
        let t = linear_ticks(0.0, 0.1, 8);
        let labels: Vec<String> = t.iter().map(|v| tick_format(&t)(v)).collect();
        println!("0..0.1: {labels:?}");
        assert_eq!(labels, ["0.00", "0.02", "0.04", "0.06", "0.08", "0.10"]);
        let t = [0.0, 0.025, 0.05];
        assert_eq!(tick_format(&t)(&0.025), "0.025");
        assert_eq!(tick_format(&[0.0, 1e-4, 2e-4])(&1e-4), "1e-4");
        assert_eq!(short_label(2.5e-4, 1e-7), "2.5e-4");
        let u = log_ticks(20f64.log10(), 200f64.log10(), 8);
        let v: Vec<String> = u
            .iter()
            .map(|u| short_label(10f64.powf(*u), 1e-6))
            .collect();
        println!("log 20..200: {v:?}");
        assert_eq!(v, ["20", "50", "100", "200"]);
    }
}

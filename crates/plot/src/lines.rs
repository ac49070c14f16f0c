//! [`line_panels`]: x-y panels in a grid.

use crate::figure::{
    DrawResult, FAMILY, Figure, Line, Panel, Series, TickAxis, colour, dashes, linear_ticks,
    pattern, tick_format, write_figure,
};
use model::error::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of one panel.
const PANEL: (u32, u32) = (760, 500);
/// Height of the figure title strip.
const TITLE_H: u32 = 56;

/// Rows and columns for `n` panels: 1 → 1×1, 2 → 1×2, 3 → 1×3, 4 → 2×2, 5-6 → 3×2,
/// more → 3 columns.
fn grid(n: usize) -> (usize, usize) {
    match n {
        0 | 1 => (1, 1),
        2 => (1, 2),
        3 => (1, 3),
        4 => (2, 2),
        5 | 6 => (3, 2),
        _ => (n.div_ceil(3), 3),
    }
}

struct LinePanels<'a> {
    title: &'a str,
    panels: &'a [Panel],
    /// x on a log10 scale (x > 0), ticks at the decades written as numbers.
    log_x: bool,
    /// Rows and columns of the grid.
    grid: (usize, usize),
}

/// Draws `panels` in a grid under `title` into `<stem>.png` and `<stem>.svg`. Each panel has
/// its own axes (ranges fitted to its finite points, 5 % headroom) and, when any series is
/// labelled, a legend in the corner with the fewest points, listing only the series that have
/// a finite point (a series with nothing drawn is not listed). Non-finite points are skipped
/// and break the line (a gap in the data, such as a touchdown, is a NaN point between the
/// runs, never joined); empty series and panels draw empty axes.
pub fn line_panels(stem: &Path, title: &str, panels: &[Panel]) -> Result<(), Error> {
    draw_lines(stem, title, panels, grid(panels.len()), false)
}

/// [`line_panels`] with x on a log10 scale: the series carry x itself (x <= 0 is skipped),
/// the ticks sit at the decades and read as the values (`1`, `10`, `100`, ...).
pub fn line_panels_log_x(stem: &Path, title: &str, panels: &[Panel]) -> Result<(), Error> {
    draw_lines(stem, title, panels, grid(panels.len()), true)
}

/// [`line_panels`] with `cols` panels per row (at least 1), filled row by row; a last row
/// that is not full leaves its right cells empty (three panels in two columns keep a strip
/// from growing three panels wide).
pub fn line_panels_in_columns(
    stem: &Path,
    title: &str,
    panels: &[Panel],
    cols: usize,
) -> Result<(), Error> {
    let cols = cols.clamp(1, panels.len().max(1));
    let grid = (panels.len().max(1).div_ceil(cols), cols);
    draw_lines(stem, title, panels, grid, false)
}

/// The three entry points' one writer: `panels` in `grid` (rows, columns), x linear or log10.
fn draw_lines(
    stem: &Path,
    title: &str,
    panels: &[Panel],
    grid: (usize, usize),
    log_x: bool,
) -> Result<(), Error> {
    write_figure(
        stem,
        &LinePanels {
            title,
            panels,
            log_x,
            grid,
        },
    )
}

/// `p` with every x replaced by `log10 x` (NaN for x <= 0).
fn to_log_x(p: &Panel) -> Panel {
    let mut q = p.clone();
    for s in &mut q.series {
        for x in &mut s.x {
            *x = if *x > 0.0 { x.log10() } else { f64::NAN };
        }
    }
    q
}

/// The decade ticks of a log10 range `lo..hi` and their labels (`10^k` as a plain number).
fn decade_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let (a, b) = (lo.ceil() as i32, hi.floor() as i32);
    if b < a {
        return linear_ticks(lo, hi, 6);
    }
    (a..=b).map(f64::from).collect()
}

/// The label of decade tick `v` (log10 of the value): `0.1`, `1`, `10`, `1000`, `1e+06`.
fn decade_label(v: &f64) -> String {
    let x = 10f64.powf(*v);
    if (1e-3..1e6).contains(&x) {
        let s = format!("{x:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:e}")
    }
}

impl Figure for LinePanels<'_> {
    fn size(&self) -> (u32, u32) {
        let (r, c) = self.grid;
        (PANEL.0 * c as u32, PANEL.1 * r as u32 + TITLE_H)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (top, body) = root.split_vertically(TITLE_H);
        // 26 px, or the largest size down to 10 px that fits the width (a long description)
        let width = top.dim_in_pixel().0;
        let px = (10..=26)
            .rev()
            .find(|&px| {
                top.estimate_text_size(self.title, &(FAMILY, px).into())
                    .is_ok_and(|(tw, _)| tw + 32 <= width)
            })
            .unwrap_or(10);
        top.draw(&Text::new(
            self.title.to_string(),
            (width as i32 / 2, TITLE_H as i32 / 2),
            (FAMILY, px)
                .into_font()
                .color(&BLACK)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                )),
        ))?;
        let areas = body.split_evenly(self.grid);
        for (p, area) in self.panels.iter().zip(&areas) {
            if self.log_x {
                draw_panel(area, &to_log_x(p), true)?;
            } else {
                draw_panel(area, p, false)?;
            }
        }
        root.present()?;
        Ok(())
    }
}

/// The finite points of a series.
fn finite(s: &Series) -> impl Iterator<Item = (f64, f64)> + '_ {
    s.x.iter()
        .zip(&s.y)
        .map(|(&x, &y)| (x, y))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// Whether a series has a legend entry: it is labelled and has a finite point to draw (a
/// series with nothing drawn is never listed).
fn in_legend(s: &Series) -> bool {
    !s.label.is_empty() && finite(s).next().is_some()
}

/// Runs of consecutive finite points (a non-finite point breaks the line).
fn runs(s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if x.is_finite() && y.is_finite() {
            out.last_mut().unwrap().push((x, y));
        } else if !out.last().unwrap().is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// A padded range covering `lo..hi`; a degenerate range is widened.
fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * lo.abs().max(1.0) * 16.0 {
        let w = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - w, hi + w);
    }
    let pad = (hi - lo) * frac;
    (lo - pad, hi + pad)
}

/// The legend corner holding the fewest points: a box about 40 % wide and tall enough for
/// `n` entries, in normalised axes coordinates.
fn legend_corner(
    pts: &[(f64, f64)],
    x: (f64, f64),
    y: (f64, f64),
    n: usize,
) -> SeriesLabelPosition {
    let w = 0.42;
    let h = (0.07 * n as f64 + 0.04).min(0.9);
    let count = |right: bool, upper: bool| {
        pts.iter()
            .filter(|(px, py)| {
                let u = (px - x.0) / (x.1 - x.0);
                let v = (py - y.0) / (y.1 - y.0);
                let inx = if right { u > 1.0 - w } else { u < w };
                let iny = if upper { v > 1.0 - h } else { v < h };
                inx && iny
            })
            .count()
    };
    let candidates = [
        (true, true, SeriesLabelPosition::UpperRight),
        (false, true, SeriesLabelPosition::UpperLeft),
        (true, false, SeriesLabelPosition::LowerRight),
        (false, false, SeriesLabelPosition::LowerLeft),
    ];
    candidates
        .into_iter()
        .min_by_key(|(r, u, _)| count(*r, *u))
        .map(|(_, _, p)| p)
        .unwrap()
}

/// Caption size, margins and label areas of a panel's chart (pixels), as [`draw_panel`]
/// builds it.
const CAPTION_FONT: u32 = 20;
const CHART_MARGIN: u32 = 14;
const CHART_MARGIN_RIGHT: u32 = 24;
const X_LABEL_AREA: u32 = 54;
const Y_LABEL_AREA: u32 = 84;

/// Widens `xr` or `yr` about its centre so that one unit spans as many pixels on x as on y
/// in the plotting area that [`draw_panel`] will build on `area` (caption as plotters lays
/// it out: text height plus twice min(height/2, 5) pixels).
fn equal_scales<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xr: (f64, f64),
    yr: (f64, f64),
) -> ((f64, f64), (f64, f64)) {
    let (w, h) = area.dim_in_pixel();
    let th = if title.is_empty() {
        0
    } else {
        let font: TextStyle = (FAMILY, CAPTION_FONT).into();
        let t = area.estimate_text_size(title, &font).map_or(20, |s| s.1);
        t + 2 * (t / 2).min(5)
    };
    let pw = w.saturating_sub(CHART_MARGIN + CHART_MARGIN_RIGHT + Y_LABEL_AREA);
    let ph = h.saturating_sub(th + 2 * CHART_MARGIN + X_LABEL_AREA);
    if pw == 0 || ph == 0 {
        return (xr, yr);
    }
    let per_px = ((xr.1 - xr.0) / pw as f64).max((yr.1 - yr.0) / ph as f64);
    let widen = |r: (f64, f64), px: u32| {
        let (c, half) = (0.5 * (r.0 + r.1), 0.5 * per_px * px as f64);
        (c - half, c + half)
    };
    (widen(xr, pw), widen(yr, ph))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    log_x: bool,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let pts: Vec<(f64, f64)> = p.series.iter().flat_map(finite).collect();
    let (xr, yr) = data_ranges(p, &pts);
    let n_labels = p.series.iter().filter(|s| in_legend(s)).count();
    let (mut xr, (mut yr, corner)) = (xr, place_legend(&pts, xr, yr, n_labels));
    if p.equal_axes {
        (xr, yr) = equal_scales(area, &p.title, xr, yr);
    }
    let tx = if log_x {
        decade_ticks(xr.0, xr.1)
    } else {
        linear_ticks(xr.0, xr.1, 9)
    };
    let ty = linear_ticks(yr.0, yr.1, 8);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FAMILY, CAPTION_FONT))
        .margin(CHART_MARGIN)
        .margin_right(CHART_MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(
            TickAxis::new(xr.0, xr.1, tx.clone()),
            TickAxis::new(yr.0, yr.1, ty.clone()),
        )?;
    let linear_fx = tick_format(&tx);
    let fx = move |v: &f64| {
        if log_x { decade_label(v) } else { linear_fx(v) }
    };
    let fy = tick_format(&ty);
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .bold_line_style(RGBColor(225, 225, 225))
        .axis_style(BLACK.stroke_width(1))
        .draw()?;
    for s in &p.series {
        draw_series(&mut chart, s)?;
    }
    if n_labels > 0 {
        chart
            .configure_series_labels()
            .position(corner)
            .legend_area_size(40)
            .margin(10)
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(150, 150, 150))
            .draw()?;
    }
    Ok(())
}

/// The x and y ranges of a panel: its finite points `pts` padded (x only when markers sit at
/// the ends, so they stay whole inside the frame), or the unit square without points.
fn data_ranges(p: &Panel, pts: &[(f64, f64)]) -> ((f64, f64), (f64, f64)) {
    if pts.is_empty() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let fold = |f: fn(&(f64, f64)) -> f64| {
        pts.iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            })
    };
    let (x0, x1) = fold(|p| p.0);
    let (y0, y1) = fold(|p| p.1);
    let markers = p
        .series
        .iter()
        .any(|s| s.style.line != Line::Solid && pattern(s.style.line).is_none());
    let xpad = if markers { 0.03 } else { 0.0 };
    (padded(x0, x1, xpad), padded(y0, y1, 0.06))
}

/// The legend corner for `n_labels` entries and the y range: when the legend would cover
/// points in every corner, room is made above the data for it.
fn place_legend(
    pts: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
    n_labels: usize,
) -> ((f64, f64), SeriesLabelPosition) {
    let mut yr = yr;
    let mut corner = legend_corner(pts, xr, yr, n_labels);
    if n_labels == 0 {
        return (yr, corner);
    }
    let h = (0.07 * n_labels as f64 + 0.04).min(0.9);
    let busy = |c: &SeriesLabelPosition, yr: (f64, f64)| {
        let (r, u) = match c {
            SeriesLabelPosition::UpperRight => (true, true),
            SeriesLabelPosition::UpperLeft => (false, true),
            SeriesLabelPosition::LowerRight => (true, false),
            _ => (false, false),
        };
        pts.iter().any(|(px, py)| {
            let uu = (px - xr.0) / (xr.1 - xr.0);
            let vv = (py - yr.0) / (yr.1 - yr.0);
            (if r { uu > 0.58 } else { uu < 0.42 }) && (if u { vv > 1.0 - h } else { vv < h })
        })
    };
    if busy(&corner, yr) {
        yr.1 += (yr.1 - yr.0) * h / (1.0 - h);
        corner = SeriesLabelPosition::UpperRight;
        let alt = legend_corner(pts, xr, yr, n_labels);
        if !busy(&alt, yr) {
            corner = alt;
        }
    }
    (yr, corner)
}

/// Draws one series: its line (solid or dashed; broken at non-finite points) and its markers
/// (shapes at every point, or dots at up to 40 points over a line). The legend entry goes
/// with the last element drawn for the series.
fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<TickAxis, TickAxis>>,
    s: &Series,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let c = colour(s.style.colour);
    if s.style.line == Line::Band {
        let pts: Vec<(f64, f64)> = finite(s).collect();
        let a = chart.draw_series(std::iter::once(Polygon::new(pts, c.mix(0.15).filled())))?;
        attach(a, s, c);
        return Ok(());
    }
    let line = c.stroke_width(2);
    let runs = runs(s);
    let only_markers = matches!(
        s.style.line,
        Line::Markers | Line::Triangles | Line::Squares | Line::Crosses
    );
    let has_markers = only_markers || s.style.line == Line::LineMarkers;
    let pieces: Vec<Vec<(f64, f64)>> = match pattern(s.style.line) {
        Some(pat) => runs
            .iter()
            .flat_map(|r| dashes(r, pat, |q| chart.backend_coord(q)))
            .collect(),
        None if only_markers => Vec::new(),
        None => runs,
    };
    let lines = chart.draw_series(pieces.into_iter().map(|r| PathElement::new(r, line)))?;
    if !has_markers {
        attach(lines, s, c);
        return Ok(());
    }
    let all: Vec<(f64, f64)> = finite(s).collect();
    let shape = s.style.line;
    if matches!(shape, Line::Triangles | Line::Squares | Line::Crosses) {
        let a = chart.draw_series(all.into_iter().map(|q| {
            EmptyElement::at(q)
                + Shape {
                    line: shape,
                    colour: c,
                }
        }))?;
        attach(a, s, c);
        return Ok(());
    }
    let every = if s.style.line == Line::LineMarkers {
        all.len().div_ceil(40).max(1)
    } else {
        1
    };
    let filled = s.style.line == Line::Markers;
    let a = chart.draw_series(all.into_iter().step_by(every).map(|q| {
        // Filled dots, or open circles (white inside) over the line.
        let (inner, rim) = if filled {
            (c.filled(), c.filled())
        } else {
            (WHITE.filled(), c.stroke_width(2))
        };
        EmptyElement::at(q) + Circle::new((0, 0), 4, inner) + Circle::new((0, 0), 4, rim)
    }))?;
    attach(a, s, c);
    Ok(())
}

use plotters::chart::SeriesAnno;
use plotters::element::{Drawable, PointCollection};
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// Gives the series' legend entry to `a` (none for an empty label or nothing drawn).
fn attach<'a, DB: DrawingBackend + 'a>(a: &mut SeriesAnno<'a, DB>, s: &Series, c: RGBColor) {
    if in_legend(s) {
        let style = s.style.line;
        a.label(&s.label)
            .legend(move |(x, y)| legend_glyph(style, c, x, y));
    }
}

/// The legend sample of a line kind: a 32-pixel stroke (or marker) starting at the anchor.
struct Glyph {
    at: BackendCoord,
    line: Line,
    colour: RGBColor,
}

fn legend_glyph(line: Line, colour: RGBColor, x: i32, y: i32) -> Glyph {
    Glyph {
        at: (x, y),
        line,
        colour,
    }
}

/// Makes `$t` a plotters element of the one point `$point` (with `$s` for `self`), drawn by
/// its `draw_at(backend, at)` where plotters puts that point.
macro_rules! one_point_element {
    ($t:ty, $s:ident => $point:expr) => {
        impl<'a> PointCollection<'a, BackendCoord> for &'a $t {
            type Point = &'a BackendCoord;
            type IntoIter = std::iter::Once<&'a BackendCoord>;
            fn point_iter(self) -> Self::IntoIter {
                let $s = self;
                std::iter::once($point)
            }
        }

        impl<DB: DrawingBackend> Drawable<DB> for $t {
            fn draw<I: Iterator<Item = BackendCoord>>(
                &self,
                mut pos: I,
                backend: &mut DB,
                _: (u32, u32),
            ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
                match pos.next() {
                    Some(at) => self.draw_at(backend, at),
                    None => Ok(()),
                }
            }
        }
    };
}

one_point_element!(Glyph, g => &g.at);

impl Glyph {
    /// Draws the legend sample with its left end at `(x, y)`.
    fn draw_at<DB: DrawingBackend>(
        &self,
        backend: &mut DB,
        (x, y): BackendCoord,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let st = self.colour.stroke_width(2);
        let segs: &[(i32, i32)] = match self.line {
            Line::Solid | Line::LineMarkers => &[(0, 32)],
            Line::Dashed => &[(0, 12), (19, 32)],
            Line::DashDotted => &[(0, 11), (15, 18), (22, 32)],
            Line::Dotted => &[(0, 3), (7, 10), (14, 17), (21, 24), (28, 31)],
            Line::Markers | Line::Triangles | Line::Squares | Line::Crosses | Line::Band => &[],
        };
        for &(a, b) in segs {
            backend.draw_line((x + a, y), (x + b, y), &st)?;
        }
        match self.line {
            Line::Markers => backend.draw_circle((x + 16, y), 4, &self.colour.filled(), true)?,
            Line::LineMarkers => {
                backend.draw_circle((x + 16, y), 4, &WHITE.filled(), true)?;
                backend.draw_circle((x + 16, y), 4, &st, false)?;
            }
            Line::Triangles | Line::Squares | Line::Crosses => {
                draw_shape(backend, (x + 16, y), self.line, self.colour)?
            }
            Line::Band => backend.draw_rect(
                (x + 2, y - 6),
                (x + 30, y + 6),
                &self.colour.mix(0.3).filled(),
                true,
            )?,
            _ => {}
        }
        Ok(())
    }
}

/// A marker of shape `line` (triangle, square or cross), 7 pixels from centre to corner.
struct Shape {
    line: Line,
    colour: RGBColor,
}

one_point_element!(Shape, _s => &(0, 0));

impl Shape {
    /// Draws the marker centred at `at`.
    fn draw_at<DB: DrawingBackend>(
        &self,
        backend: &mut DB,
        at: BackendCoord,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        draw_shape(backend, at, self.line, self.colour)
    }
}

/// Draws the marker of `line` centred at `(x, y)`: a triangle (point up), a square, or an
/// x-cross, with a white rim so it stands out on a line.
fn draw_shape<DB: DrawingBackend>(
    backend: &mut DB,
    (x, y): BackendCoord,
    line: Line,
    colour: RGBColor,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    let r = 7;
    match line {
        Line::Triangles => {
            let pts = [(x, y - r - 1), (x - r, y + r - 1), (x + r, y + r - 1)];
            backend.fill_polygon(pts, &colour.filled())?;
            backend.draw_path([pts[0], pts[1], pts[2], pts[0]], &WHITE.stroke_width(1))
        }
        Line::Squares => {
            let (a, b) = ((x - r + 1, y - r + 1), (x + r - 1, y + r - 1));
            backend.draw_rect(a, b, &colour.filled(), true)?;
            backend.draw_rect(a, b, &WHITE.stroke_width(1), false)
        }
        _ => {
            let st = colour.stroke_width(3);
            backend.draw_line((x - r, y - r), (x + r, y + r), &st)?;
            backend.draw_line((x - r, y + r), (x + r, y - r), &st)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented layouts for 1, 2, 4 and 6 panels.
    #[test]
    fn grid_layouts() {
        for (n, want) in [
            (1, (1, 1)),
            (2, (1, 2)),
            (4, (2, 2)),
            (6, (3, 2)),
            (7, (3, 3)),
        ] {
            println!("{n} panels -> {:?}", grid(n));
            assert_eq!(grid(n), want);
        }
    }

    /// NaN splits a series into runs.
    #[test]
    fn nan_breaks_runs() {
        let s = Series {
            x: vec![0.0, 1.0, 2.0, 3.0, 4.0],
            y: vec![0.0, 1.0, f64::NAN, 3.0, 4.0],
            ..Default::default()
        };
        let r = runs(&s);
        println!("{r:?}");
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].len(), 2);
        assert_eq!(r[1].len(), 2);
    }
}

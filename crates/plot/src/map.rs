//! [`stability_map`]: outcome cells, a shaded metric with a colour bar, and level lines.

use crate::figure::{
    DrawResult, FAMILY, Figure, Line, TickAxis, dashes, linear_ticks, log_ticks, pattern,
    short_label, tick_format, write_figure,
};
use crate::tags::{Scene, px_box};
use model::contour::{marching_squares, smooth_field};
use model::error::Error;
use model::map_data::{CellOutcome, MapData, ShadeScale};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

pub(super) const TITLE_H: u32 = 56;
pub(super) const BAR_W: u32 = 150;
pub(super) const MARGIN: u32 = 16;
const X_AREA: u32 = 62;
pub(super) const Y_AREA: u32 = 84;
pub(super) const ROW_H: u32 = 30;
/// Subdivisions per cell of the field that level lines are drawn from (coarse grids).
const SMOOTH_FACTOR: usize = 8;
/// Grids of at most this many values per axis get a tick at every value.
const SMALL_GRID: usize = 12;

/// Cell colours of the unstable outcomes and of cells without a case.
const UNSETTLED: RGBColor = RGBColor(240, 168, 48);
const DIVERGED: RGBColor = RGBColor(118, 42, 131);
const TOUCHDOWN: RGBColor = RGBColor(202, 32, 38);
const NO_DATA: RGBColor = RGBColor(225, 225, 225);
/// The stable colour when no metric shades it.
const STABLE: RGBColor = RGBColor(107, 174, 214);

/// The sequential scale of stable cells: light (small metric) to dark blue (large).
fn blues(t: f64) -> RGBColor {
    let stops = [
        (0.0, (222.0, 235.0, 247.0)),
        (0.35, (140.0, 190.0, 222.0)),
        (0.7, (49.0, 130.0, 189.0)),
        (1.0, (8.0, 48.0, 107.0)),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let k = stops
        .iter()
        .rposition(|s| s.0 <= t)
        .unwrap()
        .min(stops.len() - 2);
    let (t0, a) = stops[k];
    let (t1, b) = stops[k + 1];
    let f = (t - t0) / (t1 - t0);
    let m = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// Whether grid values are log-spaced: at least 3, positive, spanning a decade or more, with
/// equal ratios.
fn is_log(v: &[f64]) -> bool {
    if v.len() < 3 || v.iter().any(|x| x.is_nan() || *x <= 0.0) || v[v.len() - 1] / v[0] < 10.0 {
        return false;
    }
    let r0 = (v[1] / v[0]).ln();
    v.windows(2)
        .all(|w| ((w[1] / w[0]).ln() - r0).abs() <= 1e-6 * r0.abs())
}

/// One axis in drawing units: `log10` of the values on a log axis.
pub(super) struct AxisT {
    log: bool,
    u: Vec<f64>,
    edges: Vec<f64>,
}

impl AxisT {
    pub(super) fn new(v: &[f64]) -> Self {
        let log = is_log(v);
        let u: Vec<f64> = v.iter().map(|&x| if log { x.log10() } else { x }).collect();
        let mut edges = Vec::with_capacity(u.len() + 1);
        match u.len() {
            0 => edges.extend([0.0, 1.0]),
            1 => {
                let w = if u[0] == 0.0 { 0.5 } else { u[0].abs() * 0.1 };
                edges.extend([u[0] - w, u[0] + w]);
            }
            n => {
                edges.push(u[0] - (u[1] - u[0]) / 2.0);
                for k in 0..n - 1 {
                    edges.push((u[k] + u[k + 1]) / 2.0);
                }
                edges.push(u[n - 1] + (u[n - 1] - u[n - 2]) / 2.0);
            }
        }
        // A positive quantity's first cell does not reach below zero.
        if !log && u.first().is_some_and(|&x| x > 0.0) && edges[0] < 0.0 {
            edges[0] = 0.0;
        }
        AxisT { log, u, edges }
    }

    pub(super) fn range(&self) -> (f64, f64) {
        (self.edges[0], self.edges[self.edges.len() - 1])
    }

    /// Tick positions (drawing units): the grid values themselves on a small grid (so each
    /// cell is labelled with its value), round numbers otherwise.
    fn ticks(&self) -> Vec<f64> {
        let (lo, hi) = self.range();
        if self.u.len() <= SMALL_GRID {
            self.u.clone()
        } else if self.log {
            log_ticks(lo, hi, 9)
        } else {
            linear_ticks(lo, hi, 8)
        }
    }

    fn formatter(&self, ticks: &[f64]) -> Box<dyn Fn(&f64) -> String> {
        if self.log {
            let tol = if self.u.len() <= SMALL_GRID {
                1e-4
            } else {
                1e-6
            };
            Box::new(move |u: &f64| {
                let v = 10f64.powf(*u);
                short_label(v, v.abs() * tol)
            })
        } else {
            Box::new(tick_format(ticks))
        }
    }
}

/// Legend entries under the map.
pub(super) enum Entry {
    Swatch(RGBColor, String),
    /// A level line: its dash pattern and colour.
    Line(Line, RGBColor, String),
    /// The marked point ([`MapPoint`]), drawn with the glyph the chart uses.
    Point(String),
}

/// A point marked on a map (a design point): its coordinates in the grid's units and its
/// legend text. Drawn as a black dot in a white ring, the same glyph in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// x (the units of `MapData::xs`).
    pub x: f64,
    /// y (the units of `MapData::ys`).
    pub y: f64,
    /// Legend text.
    pub label: String,
}

/// Draws the point glyph centred at `at` (pixels): a white disc of radius 8 under a black
/// one of radius 5.
fn point_glyph<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, at: (i32, i32)) -> DrawResult
where
    DB::ErrorType: 'static,
{
    area.draw(&Circle::new(at, 8, WHITE.filled()))?;
    area.draw(&Circle::new(at, 5, BLACK.filled()))?;
    Ok(())
}

pub(super) struct Map<'a> {
    pub(super) title: &'a str,
    pub(super) m: &'a MapData,
    /// The shade's colour scale (shared by the panels of small multiples).
    pub(super) scale: Option<Scale>,
    /// A caption over the chart (a panel of small multiples).
    pub(super) caption: Option<String>,
    /// Whether the x and y axes carry their descriptions (inner panels leave them out).
    pub(super) desc: (bool, bool),
    /// A field map ([`field_map`]): every cell with data shows the shade, the legend names no
    /// outcomes.
    pub(super) field_only: bool,
    /// Grid points `(ix, iy)` marked with a dot (the computed points of a refined map).
    pub(super) marks: &'a [(usize, usize)],
    /// A marked point (a design point), with its legend entry.
    pub(super) point: Option<&'a MapPoint>,
}

/// Draws `map` under `title` into `<stem>.png` and `<stem>.svg`: one cell per grid point
/// (edges halfway between grid values), coloured by outcome; stable cells shaded by
/// `map.shade` with a colour bar; each contour as marching-squares polylines over the cells
/// (white halo, black line, one dash pattern per contour); a legend below the axes names the
/// outcomes and the contours that are drawn (a level not reached on the grid is drawn nowhere,
/// so it is not listed). A level is written on its line (in a box, placed where it overlaps
/// no other tag) only for a field drawn at several levels, where the tag tells the lines
/// apart; a field drawn once is named by the legend alone.
pub fn stability_map(stem: &Path, title: &str, map: &MapData) -> Result<(), Error> {
    stability_map_marked(stem, title, map, &[])
}

/// [`stability_map`] with the point `point` marked (a black dot in a white ring) and listed in
/// the legend with the same glyph, and the grid points `marks` as in
/// [`stability_map_marked`].
pub fn stability_map_point(
    stem: &Path,
    title: &str,
    map: &MapData,
    marks: &[(usize, usize)],
    point: &MapPoint,
) -> Result<(), Error> {
    map_with(stem, title, map, marks, Some(point))
}

/// Draws a field over a grid (a `designs.csv` column such as `p_touchdown` over two design
/// axes, issue 12) as [`stability_map`] does, but every cell whose `outcome` is `Some(_)` is
/// shaded by `map.shade` and the legend names only the shade and the contours.
pub fn field_map(stem: &Path, title: &str, map: &MapData) -> Result<(), Error> {
    check_grids(stem, map)?;
    write_figure(
        stem,
        &Map {
            title,
            m: map,
            field_only: true,
            marks: &[],
            point: None,
            scale: shade_scale(&[map], true),
            caption: None,
            desc: (true, true),
        },
    )
}

/// [`stability_map`] with the grid points `marks` (`(ix, iy)` into `xs`, `ys`) marked by a
/// small black dot, drawn over the cells and under the contours (issue 11: the points a
/// refined map computed).
pub fn stability_map_marked(
    stem: &Path,
    title: &str,
    map: &MapData,
    marks: &[(usize, usize)],
) -> Result<(), Error> {
    map_with(stem, title, map, marks, None)
}

/// The maps with marks and an optional point.
fn map_with(
    stem: &Path,
    title: &str,
    map: &MapData,
    marks: &[(usize, usize)],
    point: Option<&MapPoint>,
) -> Result<(), Error> {
    check_grids(stem, map)?;
    let (nx, ny) = (map.xs.len(), map.ys.len());
    if let Some(&(ix, iy)) = marks.iter().find(|&&(ix, iy)| ix >= nx || iy >= ny) {
        return Err(Error::Plot(format!(
            "{}: mark ({ix}, {iy}) outside the {nx} x {ny} grid",
            stem.display()
        )));
    }
    write_figure(
        stem,
        &Map {
            title,
            m: map,
            field_only: false,
            marks,
            point,
            scale: shade_scale(&[map], false),
            caption: None,
            desc: (true, true),
        },
    )
}

/// The colour scale of the shade over a set of maps (one map, or the panels of small
/// multiples that share one colour bar), in drawing units (log10 on a log scale).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Scale {
    /// Colour bar label.
    pub(super) label: String,
    /// Range, drawing units.
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// Log colours.
    pub(super) log: bool,
    /// Lines written under the bar when the default range leaves cells out.
    pub(super) note: Option<[String; 2]>,
}

/// The nearest-rank `p`-th percentile of sorted `v` (non-empty).
fn percentile(v: &[f64], p: f64) -> f64 {
    let k = ((p / 100.0 * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[k - 1]
}

/// The shade's [`Scale`] over `maps` (the first one's label and [`ShadeScale`]): the given
/// range, or the percentiles of the stable cells' values; `None` without a shaded stable cell.
/// A field map (`field_only`) shades every cell with data, and its default range is the full
/// range of those cells.
pub(super) fn shade_scale(maps: &[&MapData], field_only: bool) -> Option<Scale> {
    let first = maps.first()?;
    let (label, _) = first.shade.as_ref()?;
    let sc = first.shade_scale;
    let to_u = |x: f64| if sc.log { x.log10() } else { x };
    let mut v: Vec<f64> = Vec::new();
    for m in maps {
        let Some((_, s)) = &m.shade else { continue };
        for (iy, row) in m.outcome.iter().enumerate() {
            for (ix, o) in row.iter().enumerate() {
                let x = s[iy][ix];
                let shaded = if field_only {
                    o.is_some()
                } else {
                    matches!(o, Some(CellOutcome::Stable | CellOutcome::Contact))
                };
                if shaded && x.is_finite() && (!sc.log || x > 0.0) {
                    v.push(to_u(x));
                }
            }
        }
    }
    v.sort_by(f64::total_cmp);
    let mut note = None;
    let (mut lo, mut hi) = match sc.range {
        Some((a, b)) => (to_u(a), to_u(b)),
        None => {
            if v.is_empty() {
                return None;
            }
            let (p0, p1) = if field_only {
                (0.0, 100.0)
            } else {
                ShadeScale::PERCENTILES
            };
            let (lo, hi) = (percentile(&v, p0), percentile(&v, p1));
            if lo > v[0] || hi < v[v.len() - 1] {
                note = Some([
                    "colours span the".to_string(),
                    format!("{p0}nd–{p1}th percentile"),
                ]);
            }
            (lo, hi)
        }
    };
    if hi - lo <= lo.abs() * 1e-9 {
        let w = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        (lo, hi) = (lo - w, hi + w);
    }
    let log = if sc.log { ", log scale" } else { "" };
    Some(Scale {
        label: format!("{label}{log}"),
        lo,
        hi,
        log: sc.log,
        note,
    })
}

impl Scale {
    /// The colour of value `x` (shown units): the end colours beyond the range, the low end
    /// for x <= 0 on a log scale.
    pub(super) fn colour(&self, x: f64) -> RGBColor {
        if x.is_nan() {
            return blues(0.5);
        }
        let u = if self.log {
            if x > 0.0 {
                x.log10()
            } else {
                f64::NEG_INFINITY
            }
        } else {
            x
        };
        let t = if u == f64::NEG_INFINITY {
            0.0
        } else {
            (u - self.lo) / (self.hi - self.lo)
        };
        blues(t)
    }
}

/// Checks that every grid of `map` is `ys` rows by `xs` columns.
pub(super) fn check_grids(stem: &Path, map: &MapData) -> Result<(), Error> {
    let (nx, ny) = (map.xs.len(), map.ys.len());
    let grid_ok = |g: usize, row: &dyn Fn(usize) -> usize| g == ny && (0..ny).all(|k| row(k) == nx);
    if !grid_ok(map.outcome.len(), &|k| map.outcome[k].len()) {
        return Err(Error::Plot(format!(
            "{}: outcome grid is not {ny} rows x {nx} columns",
            stem.display()
        )));
    }
    if let Some((_, s)) = &map.shade
        && !grid_ok(s.len(), &|k| s[k].len())
    {
        return Err(Error::Plot(format!(
            "{}: shade grid is not {ny} x {nx}",
            stem.display()
        )));
    }
    for c in &map.contours {
        if !grid_ok(c.values.len(), &|k| c.values[k].len()) {
            return Err(Error::Plot(format!(
                "{}: contour \"{}\" grid is not {ny} x {nx}",
                stem.display(),
                c.label
            )));
        }
    }
    Ok(())
}

impl Map<'_> {
    pub(super) fn contour_style(k: usize) -> Line {
        [Line::Solid, Line::Dashed, Line::DashDotted, Line::Dotted][k % 4]
    }

    /// The colour of contour `k`: black for the first four (told apart by their dashes), then
    /// green, sky blue, grey (no outcome colour), so that a fifth line never looks like the
    /// first.
    pub(super) fn contour_colour(k: usize) -> RGBColor {
        match k / 4 {
            0 => BLACK,
            1 => RGBColor(0, 130, 80),
            2 => RGBColor(86, 180, 233),
            _ => RGBColor(110, 110, 110),
        }
    }

    /// Whether contour `k`'s level is tagged on its line: when another contour is drawn from
    /// the same field (the ISO zone limits of one sensitivity field), the tag tells them apart.
    pub(super) fn tagged(&self, k: usize) -> bool {
        let c = &self.m.contours;
        let same = |a: &[Vec<f64>], b: &[Vec<f64>]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(r, q)| {
                    r.len() == q.len() && r.iter().zip(q).all(|(x, y)| x.to_bits() == y.to_bits())
                })
        };
        (0..c.len()).any(|j| j != k && same(&c[j].values, &c[k].values))
    }

    /// The legend: the outcomes (and "no case" when `no_case`), then the contours.
    pub(super) fn entries(&self, crossed: &[bool], no_case: bool) -> Vec<Entry> {
        let shade = self.m.shade.as_ref().map(|s| s.0.as_str());
        if self.field_only {
            let mut e = vec![Entry::Swatch(
                blues(0.55),
                format!("shade: {}", shade.unwrap_or("-")),
            )];
            if self.m.outcome.iter().flatten().any(|o| o.is_none()) {
                e.push(Entry::Swatch(NO_DATA, "no design".into()));
            }
            e.extend(self.contour_entries(crossed));
            return e;
        }
        // backup-bearing contact (MODEL.md §11) is drawn as stable is: say so where there is some
        let contact = self
            .m
            .outcome
            .iter()
            .flatten()
            .any(|o| *o == Some(CellOutcome::Contact));
        let ok = if contact {
            "stable or contact"
        } else {
            "stable"
        };
        let mut e = vec![Entry::Swatch(
            if shade.is_some() { blues(0.55) } else { STABLE },
            match shade {
                Some(l) => format!("{ok} (shade: {l})"),
                None => ok.into(),
            },
        )];
        e.push(Entry::Swatch(UNSETTLED, "unsettled".into()));
        e.push(Entry::Swatch(DIVERGED, "diverged".into()));
        e.push(Entry::Swatch(TOUCHDOWN, "touchdown".into()));
        if no_case {
            e.push(Entry::Swatch(NO_DATA, "no case".into()));
        }
        e.extend(self.contour_entries(crossed));
        e.extend(self.point.map(|p| Entry::Point(p.label.clone())));
        e
    }

    /// The legend's contour lines: those drawn (`crossed`) only.
    fn contour_entries<'b>(&'b self, crossed: &'b [bool]) -> impl Iterator<Item = Entry> + 'b {
        self.m
            .contours
            .iter()
            .enumerate()
            .filter(|(k, _)| crossed[*k])
            .map(|(k, c)| {
                Entry::Line(
                    Self::contour_style(k),
                    Self::contour_colour(k),
                    c.label.clone(),
                )
            })
    }

    /// Lays the legend out in rows of width `w` (pixels): (row, x offset) per entry.
    pub(super) fn layout<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        entries: &[Entry],
        w: i32,
    ) -> Vec<(i32, i32)> {
        let font: TextStyle = (FAMILY, 16).into();
        let mut out = Vec::new();
        let (mut row, mut x) = (0, 0);
        let mut last_swatch = true;
        for e in entries {
            let (glyph, text) = match e {
                Entry::Swatch(_, t) | Entry::Point(t) => (26, t),
                Entry::Line(_, _, t) => (44, t),
            };
            let is_swatch = !matches!(e, Entry::Line(..));
            let tw = area
                .estimate_text_size(text, &font)
                .map(|s| s.0 as i32)
                .unwrap_or(8 * text.len() as i32);
            let width = glyph + 8 + tw + 26;
            // Contours start on a new row after the outcome swatches.
            if (x > 0 && x + width > w) || (last_swatch && !is_swatch && x > 0) {
                row += 1;
                x = 0;
            }
            out.push((row, x));
            x += width;
            last_swatch = is_swatch;
        }
        out
    }
}

/// The map's chart: both axes in drawing units (log10 on a log axis).
type MapChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<TickAxis, TickAxis>>;

impl Figure for Map<'_> {
    fn size(&self) -> (u32, u32) {
        let w = 820 + if self.m.shade.is_some() { BAR_W } else { 0 };
        (w, 800)
    }

    /// Title, then the chart (cells, cell grid, contours, frame, level tags), the colour bar
    /// and the legend below.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let m = self.m;
        root.fill(&WHITE)?;
        let (w, h) = root.dim_in_pixel();
        let ax = AxisT::new(&m.xs);
        let ay = AxisT::new(&m.ys);
        let lines = self.contour_lines(&ax, &ay);
        let crossed: Vec<bool> = lines.iter().map(|l| !l.is_empty()).collect();
        let no_case = m.outcome.iter().flatten().any(|o| o.is_none());
        let entries = self.entries(&crossed, no_case);
        let legend_w = w as i32 - Y_AREA as i32 - 2 * MARGIN as i32;
        let layout = Self::layout(root, &entries, legend_w);
        let rows = layout.last().map_or(1, |l| l.0 + 1) as u32;
        let legend_h = rows * ROW_H + 14;

        let (top, rest) = root.split_vertically(TITLE_H);
        let (body, legend) = rest.split_vertically(h - TITLE_H - legend_h);
        draw_title(&top, self.title, w)?;
        let (main, bar) = if m.shade.is_some() {
            let (a, b) = body.split_horizontally(w - BAR_W);
            (a, Some(b))
        } else {
            (body, None)
        };
        self.draw_chart(root, &main, &ax, &ay, &lines)?;
        if let (Some(bar), Some(scale)) = (bar, &self.scale) {
            draw_colour_bar(&bar, scale)?;
        }
        draw_legend(&legend, &entries, &layout)?;
        root.present()?;
        Ok(())
    }
}

impl Map<'_> {
    /// Level lines from the smoothed field (coarse grids), so they do not follow the cell
    /// staircase; the cells below stay as computed.
    pub(super) fn contour_lines(&self, ax: &AxisT, ay: &AxisT) -> Vec<Vec<Vec<(f64, f64)>>> {
        self.m
            .contours
            .iter()
            .map(|c| {
                let (u, v, f) = smooth_field(&ax.u, &ay.u, &c.values, SMOOTH_FACTOR);
                marching_squares(&u, &v, &f, c.level)
            })
            .collect()
    }

    /// The chart on `main`: axes, cells, cell grid, contours, frame, and (on `root`) the
    /// level tags.
    pub(super) fn draw_chart<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        main: &DrawingArea<DB, Shift>,
        ax: &AxisT,
        ay: &AxisT,
        lines: &[Vec<Vec<(f64, f64)>>],
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let m = self.m;
        let mut chart = self.axes(main, ax, ay)?;
        self.draw_cells(&mut chart, ax, ay)?;
        let (px, py) = main.dim_in_pixel();
        if m.xs.len() <= 40 && m.ys.len() <= 40 && px > 0 && py > 0 {
            // Thin white lines between cells.
            let white = WHITE.mix(0.6).stroke_width(1);
            for lines in cell_grid(ax, ay) {
                chart.draw_series(lines.into_iter().map(|l| PathElement::new(l, white)))?;
            }
        }
        chart.draw_series(
            self.marks
                .iter()
                .map(|&(ix, iy)| Circle::new((ax.u[ix], ay.u[iy]), 2, BLACK.filled())),
        )?;
        draw_contours(&mut chart, lines)?;
        let ((x0, x1), (y0, y1)) = (ax.range(), ay.range());
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x0, y0), (x1, y1)],
            BLACK.stroke_width(1),
        )))?;
        let u = |a: &AxisT, v: f64| if a.log { v.log10() } else { v };
        let point = self
            .point
            .map(|p| chart.backend_coord(&(u(ax, p.x), u(ay, p.y))));
        if let Some(at) = point {
            point_glyph(root, at)?;
        }
        // Tags after all lines, so that no line crosses a tag.
        self.draw_level_tags(root, &chart, lines, point)
    }

    /// The chart over `main` with both axes labelled (a log axis says so).
    fn axes<'a, DB: DrawingBackend>(
        &self,
        main: &'a DrawingArea<DB, Shift>,
        ax: &AxisT,
        ay: &AxisT,
    ) -> Result<MapChart<'a, DB>, Box<dyn std::error::Error>>
    where
        DB::ErrorType: 'static,
    {
        let m = self.m;
        let ((x0, x1), (y0, y1)) = (ax.range(), ay.range());
        let (tx, ty) = (ax.ticks(), ay.ticks());
        let mut builder = ChartBuilder::on(main);
        if let Some(c) = &self.caption {
            builder.caption(c, (FAMILY, 18));
        }
        let mut chart = builder
            .margin(MARGIN)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(
                TickAxis::new(x0, x1, tx.clone()),
                TickAxis::new(y0, y1, ty.clone()),
            )?;
        let (fx, fy) = (ax.formatter(&tx), ay.formatter(&ty));
        let log_note = |l: &str, log: bool| {
            if log {
                format!("{l}, log scale")
            } else {
                l.to_string()
            }
        };
        let desc = |l: &str, log: bool, show: bool| {
            if show {
                log_note(l, log)
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(desc(&m.x_label, ax.log, self.desc.0))
            .y_desc(desc(&m.y_label, ay.log, self.desc.1))
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 17))
            .draw()?;
        Ok(chart)
    }

    /// One rectangle per grid point, coloured by outcome (stable cells by the shade).
    fn draw_cells<DB: DrawingBackend>(
        &self,
        chart: &mut MapChart<'_, DB>,
        ax: &AxisT,
        ay: &AxisT,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let m = self.m;
        let shade_of = |ix: usize, iy: usize| -> RGBColor {
            match (&m.shade, &self.scale) {
                (Some((_, v)), Some(scale)) => scale.colour(v[iy][ix]),
                _ => STABLE,
            }
        };
        let mut cells = Vec::with_capacity(m.xs.len() * m.ys.len());
        for iy in 0..m.ys.len() {
            for ix in 0..m.xs.len() {
                let c = match m.outcome[iy][ix] {
                    Some(_) if self.field_only => shade_of(ix, iy),
                    Some(CellOutcome::Stable | CellOutcome::Contact) => shade_of(ix, iy),
                    Some(CellOutcome::Unsettled) => UNSETTLED,
                    Some(CellOutcome::Diverged) => DIVERGED,
                    Some(CellOutcome::Touchdown) => TOUCHDOWN,
                    None => NO_DATA,
                };
                cells.push(Rectangle::new(
                    [
                        (ax.edges[ix], ay.edges[iy]),
                        (ax.edges[ix + 1], ay.edges[iy + 1]),
                    ],
                    c.filled(),
                ));
            }
        }
        chart.draw_series(cells)?;
        Ok(())
    }

    /// A boxed level tag on each polyline of a [`Map::tagged`] contour, where
    /// [`Scene::free_spot`] finds room on the line (clear of the tags placed before, the
    /// marked point at `point` (pixels) and every other line), else none (the legend still
    /// names the line).
    fn draw_level_tags<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        chart: &MapChart<'_, DB>,
        lines: &[Vec<Vec<(f64, f64)>>],
        point: Option<(i32, i32)>,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let tag_font = (FAMILY, 13).into_font().color(&BLACK);
        let to_px = |q: &(f64, f64)| {
            let (x, y) = chart.backend_coord(q);
            (x as f64, y as f64)
        };
        let px: Vec<Vec<Vec<(f64, f64)>>> = lines
            .iter()
            .map(|polys| {
                polys
                    .iter()
                    .map(|p| p.iter().map(to_px).collect())
                    .collect()
            })
            .collect();
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let mut scene = Scene {
            area: [
                xr.start as f64,
                yr.start as f64,
                xr.end as f64,
                yr.end as f64,
            ],
            lines: &px,
            placed: point
                .map(|(x, y)| px_box([(x - 8, y - 8), (x + 8, y + 8)]))
                .into_iter()
                .collect(),
        };
        for (k, polys) in lines.iter().enumerate() {
            if !self.tagged(k) {
                continue;
            }
            let level = self.m.contours[k].level;
            let tag = short_label(level, level.abs() * 1e-6 + 1e-12);
            let (tw, th) = root
                .estimate_text_size(&tag, &tag_font)
                .unwrap_or((8 * tag.len() as u32, 13));
            for (i, _) in polys.iter().enumerate().filter(|(_, p)| p.len() >= 3) {
                let Some(bounds) = scene.free_spot((k, i), (tw as i32, th as i32)) else {
                    continue;
                };
                scene.placed.push(px_box(bounds));
                let centre = (
                    (bounds[0].0 + bounds[1].0) / 2,
                    (bounds[0].1 + bounds[1].1) / 2,
                );
                root.draw(&Rectangle::new(bounds, WHITE.filled()))?;
                root.draw(&Rectangle::new(bounds, BLACK.stroke_width(1)))?;
                root.draw(&Text::new(
                    tag.clone(),
                    centre,
                    tag_font.pos(Pos::new(HPos::Center, VPos::Center)),
                ))?;
            }
        }
        Ok(())
    }
}

/// The picture's title, centred in the strip `top` of a picture `w` pixels wide (maps and
/// small multiples), at 24 px or smaller (down to 10 px) where that is too wide for the picture.
pub(super) fn draw_title<DB: DrawingBackend>(
    top: &DrawingArea<DB, Shift>,
    title: &str,
    w: u32,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    // the largest size from 24 px down to 10 px that fits the width (a long description)
    let fits = |px: u32| {
        top.estimate_text_size(title, &(FAMILY, px).into())
            .is_ok_and(|(tw, _)| tw + 2 * MARGIN <= w)
    };
    let px = (10..=24).rev().find(|&px| fits(px)).unwrap_or(10);
    top.draw(&Text::new(
        title.to_string(),
        (w as i32 / 2, TITLE_H as i32 / 2 + 4),
        (FAMILY, px)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))?;
    Ok(())
}

/// The lines between cells: at the inner edges of `ax` (vertical), then of `ay`
/// (horizontal), each across the whole chart.
fn cell_grid(ax: &AxisT, ay: &AxisT) -> [Vec<Vec<(f64, f64)>>; 2] {
    let ((x0, x1), (y0, y1)) = (ax.range(), ay.range());
    let inner = |a: &AxisT| a.edges[1..a.edges.len() - 1].to_vec();
    [
        inner(ax)
            .into_iter()
            .map(|e| vec![(e, y0), (e, y1)])
            .collect(),
        inner(ay)
            .into_iter()
            .map(|e| vec![(x0, e), (x1, e)])
            .collect(),
    ]
}

/// Each contour: a white halo, then its black dash pattern.
fn draw_contours<DB: DrawingBackend>(
    chart: &mut MapChart<'_, DB>,
    lines: &[Vec<Vec<(f64, f64)>>],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    for (k, polys) in lines.iter().enumerate() {
        let style = Map::contour_style(k);
        chart.draw_series(
            polys
                .iter()
                .map(|p| PathElement::new(p.clone(), WHITE.mix(0.8).stroke_width(6))),
        )?;
        let pieces: Vec<Vec<(f64, f64)>> = match pattern(style) {
            Some(pat) => polys
                .iter()
                .flat_map(|p| dashes(p, pat, |q| chart.backend_coord(q)))
                .collect(),
            None => polys.to_vec(),
        };
        let colour = Map::contour_colour(k);
        chart.draw_series(
            pieces
                .into_iter()
                .map(|p| PathElement::new(p, colour.stroke_width(3))),
        )?;
    }
    Ok(())
}

/// The colour bar of the shade's [`Scale`] (log ticks on a log scale).
pub(super) fn draw_colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    scale: &Scale,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = (scale.lo, scale.hi);
    let tb = if scale.log {
        log_ticks(lo, hi, 8)
    } else {
        linear_ticks(lo, hi, 8)
    };
    let mut cb = ChartBuilder::on(bar)
        .margin_top(MARGIN)
        .margin_bottom(MARGIN + X_AREA)
        .margin_left(6)
        .margin_right(MARGIN)
        .set_label_area_size(LabelAreaPosition::Right, 78)
        .build_cartesian_2d(0.0..1.0, TickAxis::new(lo, hi, tb.clone()))?;
    let fb: Box<dyn Fn(&f64) -> String> = if scale.log {
        Box::new(|u: &f64| {
            let v = 10f64.powf(*u);
            short_label(v, v.abs() * 1e-6)
        })
    } else {
        Box::new(tick_format(&tb))
    };
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .x_labels(0)
        .y_label_formatter(&fb)
        .y_desc(scale.label.as_str())
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    let n = 120;
    cb.draw_series((0..n).map(|k| {
        let a = lo + (hi - lo) * k as f64 / n as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            blues((k as f64 + 0.5) / n as f64).filled(),
        )
    }))?;
    cb.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))?;
    // The percentile note, in the space under the bar (beside the x-axis labels).
    if let Some(note) = &scale.note {
        let (bw, bh) = bar.dim_in_pixel();
        let font = (FAMILY, 13).into_font().color(&BLACK);
        for (k, line) in note.iter().enumerate() {
            bar.draw(&Text::new(
                line.clone(),
                (bw as i32 / 2, bh as i32 - X_AREA as i32 + 8 + 17 * k as i32),
                font.pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        }
    }
    Ok(())
}

/// The legend rows under the chart, as laid out by [`Map::layout`].
pub(super) fn draw_legend<DB: DrawingBackend>(
    legend: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    layout: &[(i32, i32)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let font = (FAMILY, 16).into_font().color(&BLACK);
    let x_base = (MARGIN + Y_AREA) as i32;
    for (e, &(row, dx)) in entries.iter().zip(layout) {
        let y = 8 + row * ROW_H as i32 + ROW_H as i32 / 2;
        let x = x_base + dx;
        let glyph = match e {
            Entry::Swatch(c, _) => {
                legend.draw(&Rectangle::new([(x, y - 9), (x + 26, y + 9)], c.filled()))?;
                legend.draw(&Rectangle::new(
                    [(x, y - 9), (x + 26, y + 9)],
                    RGBColor(90, 90, 90).stroke_width(1),
                ))?;
                26
            }
            Entry::Point(_) => {
                point_glyph(legend, (x + 13, y))?;
                26
            }
            Entry::Line(style, colour, _) => {
                let pts = [(x as f64, y as f64), ((x + 44) as f64, y as f64)];
                let pieces = match pattern(*style) {
                    Some(pat) => dashes(&pts, pat, |q| (q.0 as i32, q.1 as i32)),
                    None => vec![pts.to_vec()],
                };
                for p in pieces {
                    let p: Vec<(i32, i32)> =
                        p.iter().map(|q| (q.0.round() as i32, q.1 as i32)).collect();
                    legend.draw(&PathElement::new(p, colour.stroke_width(3)))?;
                }
                44
            }
        };
        let text = match e {
            Entry::Swatch(_, t) | Entry::Line(_, _, t) | Entry::Point(t) => t,
        };
        legend.draw(&Text::new(
            text.clone(),
            (x + glyph + 8, y),
            font.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Geometric grids are detected as log axes; linear and short grids are not.
    #[test]
    fn log_axis_detection() {
        let geo: Vec<f64> = (0..8).map(|k| 10f64.powf(k as f64 * 0.5)).collect();
        let lin: Vec<f64> = (0..8).map(|k| 1.0 + k as f64 * 10.0).collect();
        println!("geo {:?} -> {}, lin -> {}", geo, is_log(&geo), is_log(&lin));
        assert!(is_log(&geo));
        assert!(!is_log(&lin));
        assert!(!is_log(&[1.0, 100.0]));
    }

    /// The default colour range is the nearest-rank 2nd-98th percentile of the stable cells:
    /// one 900 µm outlier among 99 cells of 1..99 µm leaves the range at 2..98 µm (and the
    /// bar says so); with 40 cells the percentiles are the extremes, nothing is left out and
    /// the bar says nothing. A given log range is kept, in log10 units.
    #[test]
    fn robust_default_range() {
        let map = |v: Vec<f64>| MapData {
            x_label: "x".into(),
            y_label: "y".into(),
            xs: (0..v.len()).map(|k| k as f64).collect(),
            ys: vec![0.0],
            outcome: vec![vec![Some(CellOutcome::Stable); v.len()]],
            shade: Some(("orbit (µm)".into(), vec![v])),
            shade_scale: ShadeScale::default(),
            contours: vec![],
        };
        let mut v: Vec<f64> = (1..=99).map(f64::from).collect();
        v.push(900.0);
        let s = shade_scale(&[&map(v)], false).unwrap();
        println!("100 cells, one outlier: {} .. {} ({})", s.lo, s.hi, s.label);
        assert_eq!((s.lo, s.hi), (2.0, 98.0));
        assert_eq!(s.label, "orbit (µm)");
        let note = s.note.expect("the bar says the range leaves cells out");
        assert_eq!(note[1], "2nd–98th percentile");
        let s = shade_scale(&[&map((1..=40).map(f64::from).collect())], false).unwrap();
        println!("40 cells: {} .. {} ({})", s.lo, s.hi, s.label);
        assert_eq!((s.lo, s.hi, s.label.as_str()), (1.0, 40.0, "orbit (µm)"));
        assert_eq!(s.note, None);
        let mut m = map(vec![1.0, 10.0]);
        m.shade_scale = ShadeScale {
            log: true,
            range: Some((0.1, 100.0)),
        };
        let s = shade_scale(&[&m], false).unwrap();
        println!("log range: {} .. {} ({})", s.lo, s.hi, s.label);
        assert!((s.lo + 1.0).abs() < 1e-12 && (s.hi - 2.0).abs() < 1e-12);
        assert_eq!(s.label, "orbit (µm), log scale");
        assert_eq!(s.colour(1e-3), blues(0.0));
        assert_eq!(s.colour(-1.0), blues(0.0));
    }

    /// The colour scale runs from light to dark, monotonically darker.
    #[test]
    fn blues_darken() {
        let lum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        let mut prev = u32::MAX;
        for k in 0..=10 {
            let l = lum(blues(k as f64 / 10.0));
            assert!(l < prev, "step {k}: {l} !< {prev}");
            prev = l;
        }
    }
}

//! [`stability_panels`]: small multiples of stability maps, one panel per value of a third
//! axis, drawn as [`crate::stability_map`] draws one map, with shared axes (every panel has
//! the same grid; the axis descriptions stand on the left column and the bottom row), one
//! shared colour bar over all panels' stable cells, and one legend.

use crate::figure::{DrawResult, Figure, write_figure};
use crate::map::{
    AxisT, BAR_W, MARGIN, Map, ROW_H, TITLE_H, Y_AREA, check_grids, draw_colour_bar, draw_legend,
    draw_title, shade_scale,
};
use model::error::Error;
use model::map_data::MapData;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Pixel size of one panel.
const PANEL: (u32, u32) = (470, 430);

/// Rows and columns for `n` panels: one row up to 3, else the fewest columns c with
/// c >= rows, at most 5.
fn grid(n: usize) -> (usize, usize) {
    if n <= 3 {
        return (1, n.max(1));
    }
    let c = (1..=5).find(|c| c * c >= n).unwrap_or(5);
    (n.div_ceil(c), c)
}

/// Legend rows for `entries` in `w` pixels, estimating 9 pixels a character (the drawn
/// layout, [`Map::layout`], measures the text and needs no more).
fn legend_rows(m: &MapData, w: u32) -> u32 {
    let mut widths: Vec<(bool, u32)> = vec![(true, 200), (true, 130), (true, 120), (true, 130)];
    widths.push((true, 120));
    widths.extend(
        m.contours
            .iter()
            .map(|c| (false, 44 + 34 + 9 * (c.label.len() as u32 + 14))),
    );
    let (mut rows, mut x, mut last_swatch) = (1, 0, true);
    for (swatch, wd) in widths {
        if (x > 0 && x + wd > w) || (last_swatch && !swatch && x > 0) {
            rows += 1;
            x = 0;
        }
        x += wd;
        last_swatch = swatch;
    }
    rows
}

struct Panels<'a> {
    title: &'a str,
    panels: &'a [(String, MapData)],
}

/// Draws `panels` (caption, map) under `title` into `<stem>.png` and `<stem>.svg`. Every map
/// must have the same axes (values and labels) and shade label; the first panel's
/// [`crate::ShadeScale`] sets the shared colour range. An empty list or maps of unequal grids
/// are refused, writing nothing.
pub fn stability_panels(
    stem: &Path,
    title: &str,
    panels: &[(String, MapData)],
) -> Result<(), Error> {
    let Some((_, first)) = panels.first() else {
        return Err(Error::Plot(format!("{}: no panels", stem.display())));
    };
    for (cap, m) in panels {
        check_grids(stem, m)?;
        if m.xs != first.xs || m.ys != first.ys || m.x_label != first.x_label {
            return Err(Error::Plot(format!(
                "{}: panel \"{cap}\" has other axes than the first",
                stem.display()
            )));
        }
    }
    write_figure(stem, &Panels { title, panels })
}

impl Figure for Panels<'_> {
    fn size(&self) -> (u32, u32) {
        let (r, c) = grid(self.panels.len());
        let bar = if self.panels[0].1.shade.is_some() {
            BAR_W
        } else {
            0
        };
        let w = PANEL.0 * c as u32 + bar;
        let rows = legend_rows(&self.panels[0].1, w - Y_AREA - 2 * MARGIN);
        (w, TITLE_H + PANEL.1 * r as u32 + rows * ROW_H + 14)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (w, h) = root.dim_in_pixel();
        let (rows, cols) = grid(self.panels.len());
        let maps: Vec<&MapData> = self.panels.iter().map(|p| &p.1).collect();
        let scale = shade_scale(&maps, false);
        let first = maps[0];
        let ax = AxisT::new(&first.xs);
        let ay = AxisT::new(&first.ys);
        let views: Vec<Map> = self
            .panels
            .iter()
            .enumerate()
            .map(|(k, (cap, m))| Map {
                title: "",
                m,
                scale: scale.clone(),
                caption: Some(cap.clone()),
                desc: (
                    k / cols == rows - 1 || k + cols >= self.panels.len(),
                    k % cols == 0,
                ),
                field_only: false,
                marks: &[],
                point: None,
            })
            .collect();
        let lines: Vec<_> = views.iter().map(|v| v.contour_lines(&ax, &ay)).collect();
        let n_contours = first.contours.len();
        let crossed: Vec<bool> = (0..n_contours)
            .map(|k| {
                lines
                    .iter()
                    .any(|l| l.get(k).is_some_and(|p| !p.is_empty()))
            })
            .collect();
        let no_case = maps
            .iter()
            .any(|m| m.outcome.iter().flatten().any(|o| o.is_none()));
        let entries = views[0].entries(&crossed, no_case);
        let legend_w = w as i32 - Y_AREA as i32 - 2 * MARGIN as i32;
        let layout = Map::layout(root, &entries, legend_w);

        let (top, rest) = root.split_vertically(TITLE_H);
        let body_h = PANEL.1 * rows as u32;
        let (body, legend) = rest.split_vertically(body_h.min(h - TITLE_H));
        draw_title(&top, self.title, w)?;
        let (grid_area, bar) = if first.shade.is_some() {
            let (a, b) = body.split_horizontally(w - BAR_W);
            (a, Some(b))
        } else {
            (body, None)
        };
        let areas = grid_area.split_evenly((rows, cols));
        for ((v, area), l) in views.iter().zip(&areas).zip(&lines) {
            v.draw_chart(root, area, &ax, &ay, l)?;
        }
        if let (Some(bar), Some(scale)) = (bar, &scale) {
            draw_colour_bar(&bar, scale)?;
        }
        draw_legend(&legend, &entries, &layout)?;
        root.present()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::grid;

    /// Near-square layouts, at most 5 columns.
    #[test]
    fn panel_grid() {
        for (n, want) in [
            (1, (1, 1)),
            (2, (1, 2)),
            (3, (1, 3)),
            (4, (2, 2)),
            (6, (2, 3)),
            (10, (3, 4)),
            (24, (5, 5)),
        ] {
            let (r, c) = grid(n);
            println!("{n} panels -> {r} x {c}");
            assert!(r * c >= n);
            assert_eq!(grid(n), want);
        }
    }
}

//! Marching squares: the level set `f = level` of a field sampled on a rectilinear grid, as
//! polylines.
//!
//! Each grid cell (4 corners) is classified by which corners are >= level; an edge whose two
//! corners lie on opposite sides is crossed at the linearly interpolated point
//! `t = (level - f0) / (f1 - f0)`. The two saddle cases are resolved by the cell-centre mean
//! (the usual "asymptotic decider" simplification). Cells with a non-finite corner are skipped,
//! so a contour ends where the data end. Segments are then chained into polylines through their
//! shared edges.

use std::collections::HashMap;

/// Grids with fewer points than this along an axis are refined before contouring.
pub(crate) const SMOOTH_BELOW: usize = 64;

/// A finer copy of a field for contouring (issue 13 item 5): on a coarse grid, marching
/// squares follows the cell staircase, so each axis with fewer than [`SMOOTH_BELOW`] points is
/// subdivided `factor` times per cell and the field interpolated by Catmull–Rom cubics in the
/// grid index (separable: along x in each row, then along y in each column; the end intervals
/// repeat the end slope). Grid values themselves are kept exactly, positions are linear in the
/// index between grid values. Where any of the four values a cubic needs is not finite, the
/// linear interpolation is used, and a non-finite end value stays non-finite, so a contour
/// still ends where the data end. The map's cells are drawn from the original values; only
/// the level lines use this.
pub fn smooth_field(
    xs: &[f64],
    ys: &[f64],
    values: &[Vec<f64>],
    factor: usize,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let fx = if xs.len() < SMOOTH_BELOW {
        factor.max(1)
    } else {
        1
    };
    let fy = if ys.len() < SMOOTH_BELOW {
        factor.max(1)
    } else {
        1
    };
    let rows: Vec<Vec<f64>> = values.iter().map(|r| refine_1d(r, fx)).collect();
    let ny2 = refine_len(ys.len(), fy);
    let nx2 = rows.first().map_or(0, |r| r.len());
    let mut out = vec![vec![f64::NAN; nx2]; ny2];
    for ix in 0..nx2 {
        let col: Vec<f64> = rows.iter().map(|r| r[ix]).collect();
        for (iy, v) in refine_1d(&col, fy).into_iter().enumerate() {
            out[iy][ix] = v;
        }
    }
    (refine_positions(xs, fx), refine_positions(ys, fy), out)
}

fn refine_len(n: usize, f: usize) -> usize {
    if n < 2 { n } else { (n - 1) * f + 1 }
}

/// Positions between grid values, linear in the index.
fn refine_positions(v: &[f64], f: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(refine_len(v.len(), f));
    for w in v.windows(2) {
        for k in 0..f {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / f as f64);
        }
    }
    out.extend(v.last());
    out
}

/// Catmull–Rom interpolation of `v` at `f` points per interval (linear where a neighbour is
/// not finite). Where the four values around an interval are monotone, each value is clamped
/// between the interval's two grid values, so that a level line of the smooth field crosses
/// such an interval only where its grid values straddle the level (no overshoot); at an
/// extremum the cubic is kept.
fn refine_1d(v: &[f64], f: usize) -> Vec<f64> {
    let n = v.len();
    if n < 2 || f == 1 {
        return v.to_vec();
    }
    let mut out = Vec::with_capacity(refine_len(n, f));
    for i in 0..n - 1 {
        let (p1, p2) = (v[i], v[i + 1]);
        let p0 = if i > 0 { v[i - 1] } else { 2.0 * p1 - p2 };
        let p3 = if i + 2 < n { v[i + 2] } else { 2.0 * p2 - p1 };
        let cubic = [p0, p1, p2, p3].iter().all(|x| x.is_finite());
        for k in 0..f {
            let t = k as f64 / f as f64;
            out.push(if k == 0 {
                p1
            } else if cubic {
                let (t2, t3) = (t * t, t * t * t);
                let c = 0.5
                    * (2.0 * p1
                        + (p2 - p0) * t
                        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2
                        + (3.0 * (p1 - p2) + p3 - p0) * t3);
                // Where the four values are monotone, the interval stays between its own
                // values: there a cubic overshoots where the field bends hard (max Re(eig) of
                // -0.003 and -0.013 next to -0.16 rises above 0 between them), and a level
                // line would appear where no grid value crosses it. At an extremum (p1, p2
                // both above or below their outer neighbours) the cubic is kept: the field's
                // own peak or trough lies between them.
                let (a, b, d) = (p1 - p0, p2 - p1, p3 - p2);
                let monotone =
                    (a >= 0.0 && b >= 0.0 && d >= 0.0) || (a <= 0.0 && b <= 0.0 && d <= 0.0);
                if monotone {
                    c.clamp(p1.min(p2), p1.max(p2))
                } else {
                    c
                }
            } else {
                p1 + (p2 - p1) * t
            });
        }
    }
    out.push(v[n - 1]);
    out
}

/// An edge of the grid: horizontal `(ix, iy)`–`(ix+1, iy)` or vertical `(ix, iy)`–`(ix, iy+1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// The polylines where `values` crosses `level`. `values[iy][ix]` is the field at
/// `(xs[ix], ys[iy])`; `xs` and `ys` are increasing. Points are `(x, y)` in the units of `xs`
/// and `ys`. A closed contour is returned with its first point repeated at the end.
pub fn marching_squares(
    xs: &[f64],
    ys: &[f64],
    values: &[Vec<f64>],
    level: f64,
) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (xs.len(), ys.len());
    if nx < 2 || ny < 2 || values.len() != ny || values.iter().any(|r| r.len() != nx) {
        return Vec::new();
    }
    let f = |ix: usize, iy: usize| values[iy][ix];
    let point = |e: Edge| -> (f64, f64) {
        let (a, b, pa, pb) = match e {
            Edge::H(ix, iy) => (
                f(ix, iy),
                f(ix + 1, iy),
                (xs[ix], ys[iy]),
                (xs[ix + 1], ys[iy]),
            ),
            Edge::V(ix, iy) => (
                f(ix, iy),
                f(ix, iy + 1),
                (xs[ix], ys[iy]),
                (xs[ix], ys[iy + 1]),
            ),
        };
        let t = ((level - a) / (b - a)).clamp(0.0, 1.0);
        (pa.0 + (pb.0 - pa.0) * t, pa.1 + (pb.1 - pa.1) * t)
    };

    // Segments as pairs of crossed edges.
    let mut segs: Vec<(Edge, Edge)> = Vec::new();
    for iy in 0..ny - 1 {
        for ix in 0..nx - 1 {
            // Corners counter-clockwise from bottom-left: 0 (ix,iy), 1 (ix+1,iy),
            // 2 (ix+1,iy+1), 3 (ix,iy+1).
            let c = [f(ix, iy), f(ix + 1, iy), f(ix + 1, iy + 1), f(ix, iy + 1)];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let above = c.map(|v| v >= level);
            // Edges: bottom (0-1), right (1-2), top (3-2), left (0-3).
            let edges = [
                Edge::H(ix, iy),
                Edge::V(ix + 1, iy),
                Edge::H(ix, iy + 1),
                Edge::V(ix, iy),
            ];
            let crossed: Vec<usize> = (0..4).filter(|&k| above[k] != above[(k + 1) % 4]).collect();
            match crossed.len() {
                2 => segs.push((edges[crossed[0]], edges[crossed[1]])),
                4 => {
                    // Saddle: corners 0 and 2 on one side, 1 and 3 on the other.
                    let centre_above = c.iter().sum::<f64>() / 4.0 >= level;
                    if centre_above == above[0] {
                        // Corners 0, 2 connected through the centre: cut off corners 1 and 3.
                        segs.push((edges[0], edges[1]));
                        segs.push((edges[2], edges[3]));
                    } else {
                        // Cut off corners 0 and 2.
                        segs.push((edges[3], edges[0]));
                        segs.push((edges[1], edges[2]));
                    }
                }
                _ => {}
            }
        }
    }

    // Chain segments through shared edges (each edge belongs to at most two segments).
    let mut at: HashMap<Edge, Vec<usize>> = HashMap::new();
    for (k, &(a, b)) in segs.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let next = |e: Edge, used: &[bool]| -> Option<usize> {
        at.get(&e)?.iter().copied().find(|&k| !used[k])
    };
    let mut lines = Vec::new();
    // Start from open ends first (edges with one segment) so open contours come out whole.
    let mut order: Vec<usize> = (0..segs.len())
        .filter(|&k| at[&segs[k].0].len() == 1 || at[&segs[k].1].len() == 1)
        .collect();
    order.extend(0..segs.len());
    for start in order {
        if used[start] {
            continue;
        }
        used[start] = true;
        let (a, b) = segs[start];
        // Orient so the line starts at an open end when there is one.
        let (first, mut tip) = if at[&b].len() == 1 && at[&a].len() != 1 {
            (b, a)
        } else {
            (a, b)
        };
        let mut edges = vec![first, tip];
        while let Some(k) = next(tip, &used) {
            used[k] = true;
            let (p, q) = segs[k];
            tip = if p == tip { q } else { p };
            edges.push(tip);
        }
        lines.push(edges.into_iter().map(point).collect());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 / (n - 1) as f64).collect()
    }

    /// Issue 30: the max Re(eig) of the beta x P map's P = 2000 A/m column (all below 0,
    /// bending hard at beta = 0.95) gives no 0 level line after smoothing; without the clamp
    /// the cubic rose to +8e-4 between -0.0033 and -0.0129.
    #[test]
    fn smoothing_adds_no_level_crossing() {
        let ys = [0.0, 1.0];
        let row = vec![-0.0005, -0.0007, -0.0014, -0.0033, -0.0129, -0.1571];
        let xs: Vec<f64> = (0..row.len()).map(|k| k as f64).collect();
        let (u, v, f) = smooth_field(&xs, &ys, &[row.clone(), row], 8);
        let top = f[0].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!("smoothed max {top:e} (grid max -5e-4)");
        assert!(top <= -0.0005);
        assert!(marching_squares(&u, &v, &f, 0.0).is_empty());
    }

    /// f = x - 0.5 on the unit square: the level-0 set is the vertical line x = 0.5, one
    /// polyline from y = 0 to y = 1.
    #[test]
    fn plane_gives_vertical_line() {
        let (xs, ys) = (grid(11), grid(7));
        let v: Vec<Vec<f64>> = ys
            .iter()
            .map(|_| xs.iter().map(|x| x - 0.5).collect())
            .collect();
        let lines = marching_squares(&xs, &ys, &v, 0.0);
        println!("lines: {lines:?}");
        assert_eq!(lines.len(), 1, "one polyline");
        let l = &lines[0];
        assert_eq!(l.len(), ys.len(), "one point per grid row");
        for &(x, _) in l {
            assert!((x - 0.5).abs() < 1e-12, "x = {x}, expected 0.5");
        }
        let (y0, y1) = (l[0].1.min(l[l.len() - 1].1), l[0].1.max(l[l.len() - 1].1));
        assert!(y0 == 0.0 && y1 == 1.0, "spans y 0..1: {y0}..{y1}");
    }

    /// Linear interpolation along an edge: f = x^2 at level 0.25 crosses at the chord point,
    /// not the true root 0.5, between grid points 0.4 and 0.6: t = (0.25-0.16)/(0.36-0.16).
    #[test]
    fn crossing_is_linearly_interpolated() {
        let xs = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        let ys = [0.0, 1.0];
        let v: Vec<Vec<f64>> = ys
            .iter()
            .map(|_| xs.iter().map(|x| x * x).collect())
            .collect();
        let lines = marching_squares(&xs, &ys, &v, 0.25);
        let want = 0.4 + 0.2 * (0.25 - 0.16) / (0.36 - 0.16);
        println!("crossing at x = {:?}, expected {want}", lines[0][0].0);
        assert!((lines[0][0].0 - want).abs() < 1e-12);
    }

    /// A bump f = r^2 inside the grid gives one closed loop near radius 0.3.
    #[test]
    fn circle_is_closed() {
        let xs: Vec<f64> = (0..41).map(|k| -1.0 + k as f64 * 0.05).collect();
        let v: Vec<Vec<f64>> = xs
            .iter()
            .map(|y| xs.iter().map(|x| x * x + y * y).collect())
            .collect();
        let lines = marching_squares(&xs, &xs, &v, 0.09);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        println!("closed loop of {} points", l.len());
        assert_eq!(l.first(), l.last(), "closed");
        for &(x, y) in l {
            let r = (x * x + y * y).sqrt();
            assert!((r - 0.3).abs() < 0.01, "r = {r}");
        }
    }

    /// Non-finite cells are skipped: the contour stops where NaN begins.
    /// Issue 13 item 5: on a coarse 6 x 6 grid the level line of a circular field follows the
    /// true circle more closely from the smoothed field than from the raw one (marching
    /// squares on the raw grid cuts corners between grid points). Measured: the largest
    /// distance of the contour's points from the circle, raw against smoothed.
    #[test]
    fn smoothing_follows_a_circle_closer_than_the_staircase() {
        let g: Vec<f64> = (0..6).map(|k| -1.0 + 0.4 * k as f64).collect();
        let f: Vec<Vec<f64>> = g
            .iter()
            .map(|&y| g.iter().map(|&x| (x * x + y * y).sqrt()).collect())
            .collect();
        let err = |lines: &Vec<Vec<(f64, f64)>>| {
            lines
                .iter()
                .flatten()
                .map(|(x, y)| ((x * x + y * y).sqrt() - 0.7).abs())
                .fold(0.0f64, f64::max)
        };
        let raw = err(&marching_squares(&g, &g, &f, 0.7));
        let (sx, sy, sf) = smooth_field(&g, &g, &f, 8);
        assert_eq!((sx.len(), sy.len()), (41, 41));
        // grid values are kept exactly
        assert_eq!(sf[8][16], f[1][2]);
        let smooth = err(&marching_squares(&sx, &sy, &sf, 0.7));
        println!("largest distance from the r = 0.7 circle: raw {raw:.4}, smoothed {smooth:.4}");
        assert!(
            smooth < 0.5 * raw,
            "smoothing did not help: {smooth} vs {raw}"
        );
    }

    /// A NaN in the field stays a hole after smoothing (contours end where the data end).
    #[test]
    fn smoothing_keeps_nan_holes() {
        let g: Vec<f64> = (0..4).map(|k| k as f64).collect();
        let mut f = vec![vec![1.0; 4]; 4];
        f[2][2] = f64::NAN;
        let (_, _, sf) = smooth_field(&g, &g, &f, 4);
        assert!(sf[8][8].is_nan());
        assert!(sf[0][0].is_finite() && sf[12][12].is_finite());
    }

    #[test]
    fn nan_cells_are_skipped() {
        let (xs, ys) = (grid(5), grid(5));
        let mut v: Vec<Vec<f64>> = ys
            .iter()
            .map(|_| xs.iter().map(|x| x - 0.5).collect())
            .collect();
        v[4][2] = f64::NAN;
        let lines = marching_squares(&xs, &ys, &v, 0.0);
        let ymax = lines.iter().flatten().map(|p| p.1).fold(f64::MIN, f64::max);
        println!("contour reaches y = {ymax} (top row has NaN)");
        assert!((ymax - 0.75).abs() < 1e-12);
    }
}

//! Where a level tag goes on its line (maps): a box on a point of the line, the line's
//! points tried from the highest on the picture down, first with the box centred on the
//! point, then (where lines run close together) shifted up, down, left or right so that the
//! point lies [`EDGE_ROOM`] pixels inside the box's edge; the first box accepted that
//! - lies inside the plot area,
//! - keeps [`GAP`] pixels from every box placed before (tags, the marked point),
//! - keeps [`LINE_GAP`] pixels from the centre of every other level line (the drawn line is
//!   3 px wide), so a tag hides no line but its own,
//! - leaves no visible piece of its own line shorter than [`MIN_PIECE`] pixels beside it: a
//!   line end poking a few pixels out of a box reads as a clipped tag (issue 30).
//!
//! Lengths are along the line in pixels; a segment's part inside a box is found by
//! Liang–Barsky clipping (t in [0, 1] along the segment).

/// A box in pixels: left, top, right, bottom.
pub(crate) type PxBox = [f64; 4];

/// Room kept between a tag and another box (pixels).
pub(crate) const GAP: f64 = 2.0;
/// Room kept between a tag and the centre of another level line (pixels): the line's half
/// width, 1.5 px, and half a pixel (its white halo, 6 px wide, may touch the white box).
pub(crate) const LINE_GAP: f64 = 2.0;
/// The shortest piece of its own line a tag may leave beside it (pixels).
pub(crate) const MIN_PIECE: f64 = 10.0;
/// How far inside a shifted box's edge its point of the line lies (pixels).
pub(crate) const EDGE_ROOM: i32 = 3;
/// Pieces shorter than this (pixels) are not seen beside a box and are let pass.
const UNSEEN: f64 = 1.0;

/// The tag box (integer pixels) of a text `tw` x `th` pixels centred at `c`: 3 px of room
/// left and right, 2 px above and below.
pub(crate) fn tag_box(c: (i32, i32), (tw, th): (i32, i32)) -> [(i32, i32); 2] {
    [
        (c.0 - tw / 2 - 3, c.1 - th / 2 - 2),
        (c.0 + tw / 2 + 3, c.1 + th / 2 + 2),
    ]
}

/// `b` as a [`PxBox`].
pub(crate) fn px_box(b: [(i32, i32); 2]) -> PxBox {
    [b[0].0 as f64, b[0].1 as f64, b[1].0 as f64, b[1].1 as f64]
}

/// What a tag must keep clear of.
pub(crate) struct Scene<'a> {
    /// The plot area.
    pub(crate) area: PxBox,
    /// Every level line in pixels: per contour, its polylines.
    pub(crate) lines: &'a [Vec<Vec<(f64, f64)>>],
    /// Boxes placed so far (tags, the marked point).
    pub(crate) placed: Vec<PxBox>,
}

impl Scene<'_> {
    /// The tag box for a text of `size` on polyline `own = (contour, polyline)`, or `None`
    /// where no point of the line gives an acceptable box.
    pub(crate) fn free_spot(
        &self,
        own: (usize, usize),
        size: (i32, i32),
    ) -> Option<[(i32, i32); 2]> {
        let p = &self.lines[own.0][own.1];
        let mut order: Vec<(i32, i32)> = p
            .iter()
            .map(|c| (c.0.round() as i32, c.1.round() as i32))
            .collect();
        order.sort_by_key(|c| c.1);
        let b = tag_box((0, 0), size);
        let (ox, oy) = (b[1].0 - EDGE_ROOM, b[1].1 - EDGE_ROOM);
        [(0, 0), (0, -oy), (0, oy), (-ox, 0), (ox, 0)]
            .into_iter()
            .flat_map(|(dx, dy)| order.iter().map(move |c| (c.0 + dx, c.1 + dy)))
            .map(|c| tag_box(c, size))
            .find(|b| self.fits(&px_box(*b), own))
    }

    /// Whether box `b` on polyline `own` meets every rule of the module.
    fn fits(&self, b: &PxBox, own: (usize, usize)) -> bool {
        let a = &self.area;
        let inside = b[0] >= a[0] && b[1] >= a[1] && b[2] <= a[2] && b[3] <= a[3];
        let grown = |g: f64| [b[0] - g, b[1] - g, b[2] + g, b[3] + g];
        let (gb, gl) = (grown(GAP), grown(LINE_GAP));
        let apart = |q: &PxBox| gb[2] <= q[0] || q[2] <= gb[0] || gb[3] <= q[1] || q[3] <= gb[1];
        let others_clear = self.lines.iter().enumerate().all(|(k, polys)| {
            polys
                .iter()
                .enumerate()
                .all(|(i, p)| (k, i) == own || !touches(p, &gl))
        });
        inside
            && self.placed.iter().all(apart)
            && others_clear
            && outside_pieces(&self.lines[own.0][own.1], b)
                .iter()
                .all(|&l| !(UNSEEN..MIN_PIECE).contains(&l))
    }
}

/// The part `[t0, t1]` of the segment `a`→`b` inside box `r`, if any.
fn clip(a: (f64, f64), b: (f64, f64), r: &PxBox) -> Option<(f64, f64)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - r[0]),
        (dx, r[2] - a.0),
        (-dy, a.1 - r[1]),
        (dy, r[3] - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Whether polyline `p` has a point inside box `r`.
fn touches(p: &[(f64, f64)], r: &PxBox) -> bool {
    match p {
        [q] => clip(*q, *q, r).is_some(),
        _ => p.windows(2).any(|w| clip(w[0], w[1], r).is_some()),
    }
}

/// The lengths (pixels) of the pieces of polyline `p` outside box `r`, in order along the
/// line (zero where the line starts or ends inside, or goes in and out at one point).
fn outside_pieces(p: &[(f64, f64)], r: &PxBox) -> Vec<f64> {
    let mut pieces = Vec::new();
    let mut cur = 0.0;
    for w in p.windows(2) {
        let len = (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1);
        match clip(w[0], w[1], r) {
            None => cur += len,
            Some((t0, t1)) => {
                pieces.push(cur + len * t0);
                cur = len * (1.0 - t1);
            }
        }
    }
    pieces.push(cur);
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Clipping a segment through a box gives the closed-form entry and exit; the pieces
    /// outside add up with the inside part to the whole length.
    #[test]
    fn pieces_outside_a_box() {
        let r = [10.0, 10.0, 20.0, 20.0];
        // horizontal through the middle: in at x = 10, out at x = 20 of 0..40
        let (t0, t1) = clip((0.0, 15.0), (40.0, 15.0), &r).unwrap();
        println!("clip: t0 = {t0} (expected 0.25), t1 = {t1} (expected 0.5)");
        assert!((t0 - 0.25).abs() < 1e-12 && (t1 - 0.5).abs() < 1e-12);
        assert!(clip((0.0, 0.0), (40.0, 0.0), &r).is_none());
        // a line ending 4 px above the box top after running through it: the old placement
        let p = [(15.0, 40.0), (15.0, 30.0), (15.0, 6.0)];
        let pieces = outside_pieces(&p, &r);
        println!("pieces outside: {pieces:?} (expected [20, 4])");
        assert_eq!(pieces.len(), 2);
        assert!((pieces[0] - 20.0).abs() < 1e-12 && (pieces[1] - 4.0).abs() < 1e-12);
        let line = [vec![Vec::from(p)]];
        let scene = Scene {
            area: [0.0, 0.0, 100.0, 100.0],
            lines: &line,
            placed: Vec::new(),
        };
        assert!(
            !scene.fits(&r, (0, 0)),
            "a 4 px end beside the box is accepted"
        );
        // the box centred on the end covers it: nothing pokes out
        let at_end = px_box(tag_box((15, 6), (10, 6)));
        println!(
            "box on the end {at_end:?}: {:?}",
            outside_pieces(&p, &at_end)
        );
        assert!(scene.fits(&at_end, (0, 0)));
    }

    /// The first spot tried is the highest point; a box there that would cover another line,
    /// leave the plot area or meet a placed box is passed over for a lower one.
    #[test]
    fn spot_avoids_other_lines_and_edges() {
        let own: Vec<(f64, f64)> = (0..=20).map(|k| (50.0, 20.0 + 4.0 * k as f64)).collect();
        let other = vec![(40.0, 0.0), (60.0, 40.0)]; // crosses the own line near y = 20
        let lines = [vec![own], vec![other]];
        let mut scene = Scene {
            area: [0.0, 0.0, 100.0, 200.0],
            lines: &lines,
            placed: Vec::new(),
        };
        let b = px_box(scene.free_spot((0, 0), (10, 6)).unwrap());
        println!("tag box {b:?}");
        let g = LINE_GAP;
        assert!(!touches(
            &lines[1][0],
            &[b[0] - g, b[1] - g, b[2] + g, b[3] + g]
        ));
        assert!(scene.fits(&b, (0, 0)));
        scene.placed.push(b);
        let c = px_box(scene.free_spot((0, 0), (10, 6)).unwrap());
        println!("second tag box {c:?} (below the first, {GAP} px apart)");
        assert!(c[1] >= b[3] + GAP);
        scene.area = [0.0, 0.0, 100.0, 50.0];
        scene.placed.clear();
        assert!(scene.free_spot((0, 0), (10, 60)).is_none());
    }

    /// Two level lines 9 px apart leave no room for a 14 px box centred on either; the box
    /// shifted up off the lower neighbour fits, its line 3 px inside its bottom edge.
    #[test]
    fn shifted_off_a_close_neighbour() {
        let row = |y: f64| -> Vec<(f64, f64)> { (0..=25).map(|k| (4.0 * k as f64, y)).collect() };
        let lines = [vec![row(50.0)], vec![row(59.0)]];
        let scene = Scene {
            area: [0.0, 0.0, 100.0, 100.0],
            lines: &lines,
            placed: Vec::new(),
        };
        let size = (10, 10);
        let centred = px_box(tag_box((48, 50), size));
        assert!(!scene.fits(&centred, (0, 0)));
        let b = px_box(scene.free_spot((0, 0), size).unwrap());
        println!(
            "centred {centred:?} refused; placed {b:?}: line at y = 50, {} px above the bottom \
             edge (expected {EDGE_ROOM}), neighbour at y = 59, {} px below (at least {LINE_GAP})",
            b[3] - 50.0,
            59.0 - b[3]
        );
        assert_eq!(b[3] - 50.0, EDGE_ROOM as f64);
        assert!(59.0 - b[3] >= LINE_GAP);
    }
}

//! [`trace_picture`]: the picture of one traced case (`rotorsweep plot TRACE.csv`): the orbits
//! at bearings A and B with the pole square `max(|x|, |y|) = clearance` that the touchdown test
//! of MODEL.md §7 uses and, with backup bearings, the backup ring circle `r = c_b` of §11
//! (equal axis scales), the orbits
//! zoomed to the motion (each axis on its own scale when the motion is along one axis only, as
//! in a step along x, where equal scales would leave a line in an empty square), and the
//! displacements, bearing forces and coil currents against time.

use crate::figure::{Panel, Series, Style};
use crate::lines::line_panels;
use model::error::Error;
use model::trace::TraceTable;
use std::path::Path;

/// The square `max(|x|, |y|) = h` (closed polyline).
fn square(h: f64) -> (Vec<f64>, Vec<f64>) {
    (vec![h, -h, -h, h, h], vec![h, h, -h, -h, h])
}

/// Points of a circle of radius `r` about the origin (closed polyline).
fn circle(r: f64) -> (Vec<f64>, Vec<f64>) {
    (0..=180)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 180.0;
            (r * a.cos(), r * a.sin())
        })
        .unzip()
}

fn series(label: &str, x: Vec<f64>, y: Vec<f64>, style: Style) -> Series {
    Series {
        label: label.into(),
        x,
        y,
        style,
    }
}

fn panel(title: &str, x: &str, y: &str, series: Vec<Series>, equal_axes: bool) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
        equal_axes,
    }
}

/// The largest |v| of the finite values of `cols`.
fn peak(cols: &[Vec<f64>]) -> f64 {
    cols.iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The orbits of both bearings zoomed to the motion (`xs`, `ys`: x and y of A and B, µm), on
/// equal scales. Motion along one axis only (the other's largest value under 1e-3 of this
/// one's: a step along x) would be a line on an otherwise empty square, so that axis gets its
/// own range instead and the title says which axis moves and how small the other is.
fn zoomed(xs: &[Vec<f64>], ys: &[Vec<f64>]) -> Panel {
    let (px, py) = (peak(xs), peak(ys));
    let one_d = |a: f64, b: f64| a > 0.0 && b <= 1e-3 * a;
    let rest = |v: f64, a: &str| {
        if v == 0.0 {
            format!("{a} = 0")
        } else {
            format!("|{a}| ≤ {v:.1e} µm")
        }
    };
    let title = if one_d(px, py) {
        format!(
            "orbits, zoomed: x motion only ({}, own scale)",
            rest(py, "y")
        )
    } else if one_d(py, px) {
        format!(
            "orbits, zoomed: y motion only ({}, own scale)",
            rest(px, "x")
        )
    } else {
        "orbits, zoomed to the motion".to_string()
    };
    let equal = !(one_d(px, py) || one_d(py, px));
    panel(
        &title,
        "x (µm)",
        "y (µm)",
        vec![
            series("bearing A", xs[0].clone(), ys[0].clone(), Style::solid(0)),
            series("bearing B", xs[1].clone(), ys[1].clone(), Style::solid(1)),
        ],
        equal,
    )
}

/// Draws the trace `tr` into `<stem>.png` and `<stem>.svg` under `title`; `clearance_m` is the
/// touchdown clearance (m) drawn as the pole square in the orbit panels, `backup_m` the backup
/// ring clearance (m) drawn as a circle, if any.
pub fn trace_picture(
    stem: &Path,
    title: &str,
    tr: &TraceTable,
    clearance_m: f64,
    backup_m: Option<f64>,
) -> Result<(), Error> {
    let um = |k: usize| {
        tr.column(k)
            .into_iter()
            .map(|v| 1e6 * v)
            .collect::<Vec<f64>>()
    };
    // Columns after t_s: x_A x_B y_A y_B, f_Ax f_Bx f_Ay f_By, then (+, -) coils of the loops
    // x_A x_B y_A y_B.
    let (cx, cy) = square(1e6 * clearance_m);
    let clearance = format!("pole clearance {:.0} µm (touchdown)", 1e6 * clearance_m);
    let ring = backup_m.map(|c| {
        let (x, y) = circle(1e6 * c);
        series(
            &format!("backup ring {:.0} µm", 1e6 * c),
            x,
            y,
            Style::dashed(3),
        )
    });
    let orbit = |name: &str, kx: usize, ky: usize, colour: usize| {
        let mut s = vec![series(&clearance, cx.clone(), cy.clone(), Style::dashed(7))];
        s.extend(ring.clone());
        s.push(series(
            &format!("bearing {name}"),
            um(kx),
            um(ky),
            Style::solid(colour),
        ));
        panel(
            &format!("orbit at bearing {name}"),
            "x (µm)",
            "y (µm)",
            s,
            true,
        )
    };
    let t = || tr.t.clone();
    let names = ["x_A", "x_B", "y_A", "y_B"];
    let displacement = names
        .iter()
        .enumerate()
        .map(|(k, n)| series(n, t(), um(k), Style::solid(k)))
        .collect();
    let forces = ["f_Ax", "f_Bx", "f_Ay", "f_By"]
        .iter()
        .enumerate()
        .map(|(k, n)| series(n, t(), tr.column(4 + k), Style::solid(k)))
        .collect();
    let mut currents = Vec::new();
    for (k, n) in names.iter().enumerate() {
        currents.push(series(
            &format!("{n} +"),
            t(),
            tr.column(8 + 2 * k),
            Style::solid(k),
        ));
        currents.push(series(
            &format!("{n} −"),
            t(),
            tr.column(9 + 2 * k),
            Style::dashed(k),
        ));
    }
    let panels = [
        orbit("A", 0, 2, 0),
        orbit("B", 1, 3, 1),
        zoomed(&[um(0), um(1)], &[um(2), um(3)]),
        panel(
            "sensor displacements",
            "t (s)",
            "displacement (µm)",
            displacement,
            false,
        ),
        panel("bearing forces", "t (s)", "force (N)", forces, false),
        panel(
            "coil currents (+ and − coil of each loop)",
            "t (s)",
            "current (A)",
            currents,
            false,
        ),
    ];
    line_panels(stem, title, &panels)
}

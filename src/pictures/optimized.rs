//! The pictures of an optimisation ([`sweep::optimize`]), drawn from the data the run returns:
//! `convergence` (best-so-far and generation median of the objective, and the CMA-ES spread,
//! against the cases run) and, for two variables, `candidates_<p1>__<p2>` (every candidate
//! over the plane of the two variables, coloured by the fifth of the run it came from,
//! infeasible ones as crosses, the best as a square).

use model::error::Error;
use plot::{Line, Panel, Series, Style};
use std::path::{Path, PathBuf};
use sweep::optimize::{Optimize, OptimizeRun};

/// Draws the pictures of `run` (of `o`) into `out`; returns the stems written.
pub fn draw(out: &Path, o: &Optimize, run: &OptimizeRun) -> Result<Vec<PathBuf>, Error> {
    let h = &run.history;
    let x: Vec<f64> = h.iter().map(|r| r.evaluations as f64).collect();
    let col = &o.objective.column;
    let series = |label: &str, y: Vec<f64>, style| Series {
        label: label.into(),
        x: x.clone(),
        y,
        style,
    };
    let objective = Panel {
        title: format!("(a) {} {col}", o.objective.direction.key()),
        x_label: "cases run".into(),
        y_label: col.clone(),
        series: vec![
            series(
                "best so far",
                h.iter().map(|r| r.best).collect(),
                Style::solid(0),
            ),
            series(
                "generation median",
                h.iter().map(|r| r.median).collect(),
                Style::dashed(1),
            ),
        ],
        equal_axes: false,
    };
    let spread = Panel {
        title: "(b) search spread and feasible fraction".into(),
        x_label: "cases run".into(),
        y_label: "fraction of the range".into(),
        series: vec![
            series(
                "spread (CMA-ES)",
                h.iter().map(|r| r.sigma).collect(),
                Style::solid(2),
            ),
            series(
                "feasible fraction",
                h.iter().map(|r| r.feasible_fraction).collect(),
                Style::dashed(3),
            ),
        ],
        equal_axes: false,
    };
    let title = format!(
        "{}: {} convergence",
        run.summary.summary.name,
        o.method.name()
    );
    let stem = out.join("convergence");
    plot::line_panels(&stem, &title, &[objective, spread])?;
    let mut stems = vec![stem];
    if o.variables.len() == 2 {
        stems.push(plane(out, o, run)?);
    }
    Ok(stems)
}

/// The candidates over the plane of the two variables.
fn plane(out: &Path, o: &Optimize, run: &OptimizeRun) -> Result<PathBuf, Error> {
    let (p1, p2) = (o.variables[0].param, o.variables[1].param);
    let gens = run.history.len().max(1) as u64;
    let mut series: Vec<Series> = (0..5)
        .map(|q| Series {
            style: Style::markers(q),
            ..Default::default()
        })
        .collect();
    let mut spans = [(u64::MAX, 0u64); 5];
    let mut infeasible = Series {
        label: "infeasible".into(),
        style: Style::new(Line::Crosses, 7),
        ..Default::default()
    };
    for c in &run.candidates {
        let s = if c.feasible {
            let q = ((c.generation * 5) / gens).min(4) as usize;
            spans[q] = (spans[q].0.min(c.generation), spans[q].1.max(c.generation));
            &mut series[q]
        } else {
            &mut infeasible
        };
        s.x.push(c.values[0]);
        s.y.push(c.values[1]);
    }
    for (s, (a, b)) in series.iter_mut().zip(spans) {
        s.label = span(a, b);
    }
    series.push(infeasible);
    series.retain(|s| !s.x.is_empty());
    let best = &run.summary.optimize.best;
    series.push(Series {
        label: "best".into(),
        x: vec![best[p1]],
        y: vec![best[p2]],
        style: Style::new(Line::Squares, 6),
    });
    let panel = Panel {
        title: format!("{} candidates", run.candidates.len()),
        x_label: p1.into(),
        y_label: p2.into(),
        series,
        equal_axes: false,
    };
    let stem = out.join(format!("candidates_{p1}__{p2}"));
    let title = format!("{}: candidates over ({p1}, {p2})", run.summary.summary.name);
    plot::line_panels(&stem, &title, &[panel])?;
    Ok(stem)
}

/// The legend text of generations `a..=b`.
fn span(a: u64, b: u64) -> String {
    if a == b {
        format!("generation {a}")
    } else {
        format!("generations {a} to {b}")
    }
}

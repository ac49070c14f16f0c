//! The Campbell diagram picture (issue 10 item 4): (a) whirl frequency against speed, forward
//! and backward whirl in two colours, the synchronous line `f = rpm/60` and its crossings
//! (critical speeds); (b) the damping ratio of the same modes.

use super::{Panel, Series, Style, line_panels};
use crate::analysis::campbell::{Campbell, Whirl};
use crate::error::Error;
use std::path::Path;

/// Draws `c` into `<stem>.png` and `<stem>.svg` under `title`.
pub fn campbell_picture(stem: &Path, title: &str, c: &Campbell) -> Result<(), Error> {
    let mut freq = Vec::new();
    let mut damp = Vec::new();
    // backward first, so the forward half of a degenerate pair is drawn on top
    for (colour, whirl) in [(1, Whirl::Backward), (0, Whirl::Forward)] {
        let (mut x, mut f, mut z) = (Vec::new(), Vec::new(), Vec::new());
        for p in &c.points {
            for m in p.modes.iter().filter(|m| m.whirl == whirl) {
                x.push(p.rpm);
                f.push(m.freq_hz);
                z.push(m.damping_ratio);
            }
        }
        freq.push(Series {
            label: format!("{} whirl", whirl.name()),
            x: x.clone(),
            y: f,
            style: Style::markers(colour),
        });
        damp.push(Series {
            label: format!("{} whirl", whirl.name()),
            x,
            y: z,
            style: Style::markers(colour),
        });
    }
    let (lo, hi) = (
        c.points.first().map_or(0.0, |p| p.rpm),
        c.points.last().map_or(0.0, |p| p.rpm),
    );
    freq.push(Series {
        label: "1x (rpm/60)".into(),
        x: vec![lo, hi],
        y: vec![lo / 60.0, hi / 60.0],
        style: Style::dashed(6),
    });
    if !c.criticals.is_empty() {
        freq.push(Series {
            label: "critical speeds".into(),
            x: c.criticals.iter().map(|k| k.rpm).collect(),
            y: c.criticals.iter().map(|k| k.freq_hz).collect(),
            style: Style::markers(4),
        });
    }
    let panels = [
        Panel {
            title: "(a) whirl frequency".into(),
            x_label: "speed (rpm)".into(),
            y_label: "frequency (Hz)".into(),
            series: freq,
        },
        Panel {
            title: "(b) damping ratio".into(),
            x_label: "speed (rpm)".into(),
            y_label: "damping ratio -Re/|lambda| (-)".into(),
            series: damp,
        },
    ];
    line_panels(stem, title, &panels)
}

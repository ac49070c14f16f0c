//! `rotorsweep paper`, beyond the paper (issue 11): where the 300 N step starts to touch down
//! around the paper's design point (P = 12039 A/m, D = 111 A s/m, Table 5; JA rotor).
//!
//! Two built-in refined sweeps ([`sweep::refine`]): `sweeps/paper_boundary.toml`, the
//! P × D map over the paper's range (9 × 9 refined by 3 levels on the outcome, 65 × 65 finest),
//! whose picture `paper_boundary.png` shows the refined outcome, the computed points, the
//! touchdown boundary and the design point (a marker); and
//! `sweeps/paper_boundary_d111.toml`, the bisection along P at D = 111 to a relative bracket
//! width of 1e-4, which gives the design point's distance from the boundary in P:
//! `(P_design − P_b) / P_b` with `P_b` the bracket's midpoint (known to ±half its width).

use crate::paper::study::Run;
use crate::paper::table::Table;
use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Style, Verdict};
use model::error::Error;
use model::metrics::Outcome;
use std::path::{Path, PathBuf};
use sweep::refine::{self, RefineOptions};

/// The built-in refined map: (name, file text).
pub const MAP: (&str, &str) = (
    "paper_boundary",
    include_str!("../../sweeps/paper_boundary.toml"),
);

/// The built-in bisection at D = 111: (name, file text).
pub const LINE: (&str, &str) = (
    "paper_boundary_d111",
    include_str!("../../sweeps/paper_boundary_d111.toml"),
);

/// The paper's design point (Table 5): P (A/m), D (A s/m).
pub const DESIGN: (f64, f64) = (12039.0, 111.0);

/// Runs a built-in refined sweep into `out/<name>`.
fn run_refined(run: &Run, (name, text): (&str, &str)) -> Result<PathBuf, Error> {
    let path = PathBuf::from(format!("sweeps/{name}.toml"));
    let plan = sweep::file::parse(&path, text)?;
    let dir = run.out.join(name);
    let opts = RefineOptions {
        out: dir.clone(),
        sweep_file: format!("built-in {}", path.display()),
        sweep_text: text.to_string(),
        chunk: 4096,
        quiet: run.quiet,
        picture: false,
        resume: run.resume,
    };
    match refine::parse(&plan, &path, text)? {
        Some(refine::Table::Map(r)) => refine::run(&plan, &r, run.backend, &opts).map(|_| ()),
        Some(refine::Table::Line(b)) => {
            refine::run_line(&plan, &b, run.backend, &opts, None).map(|_| ())
        }
        None => Err(Error::Input(format!("{name}: no [refine] table"))),
    }?;
    Ok(dir)
}

/// Runs [`MAP`] and [`LINE`] and returns the REPORT.md row and the picture written.
pub fn boundary_rows(run: &Run) -> Result<(Vec<Verdict>, Vec<String>), Error> {
    run.say("300 N touchdown boundary: refined P x D map and bisection at D = 111");
    let map_dir = run_refined(run, MAP)?;
    let line_dir = run_refined(run, LINE)?;
    let b = Table::read(&line_dir.join("boundary_p_a_per_m.csv"))?;
    // the touchdown bracket nearest the design point
    let touch = |r: usize, c: &str| b.get(r, c) == Outcome::Touchdown.name();
    let k = (0..b.len())
        .filter(|&r| touch(r, "at_lo") != touch(r, "at_hi"))
        .min_by(|&x, &y| {
            let d = |r: usize| {
                ((b.num(r, "p_a_per_m_lo") + b.num(r, "p_a_per_m_hi")) / 2.0 - DESIGN.0).abs()
            };
            d(x).total_cmp(&d(y))
        })
        .ok_or_else(|| {
            Error::Input(format!(
                "{}: no touchdown bracket on the D = 111 line",
                line_dir.display()
            ))
        })?;
    let (lo, hi) = (b.num(k, "p_a_per_m_lo"), b.num(k, "p_a_per_m_hi"));
    let pb = (lo + hi) / 2.0;
    let dist = (DESIGN.0 - pb) / pb;
    let stable_side = if DESIGN.0 > hi {
        touch(k, "at_lo")
    } else {
        touch(k, "at_hi")
    };
    let (s, ls) = (summary(&map_dir)?, summary(&line_dir)?);
    let picture = format!("{}.png", MAP.0);
    boundary_picture(&map_dir, &run.out.join(MAP.0))?;
    let mut n = Numbers::default();
    let (first, second) = if touch(k, "at_lo") {
        (lo, hi)
    } else {
        (hi, lo)
    };
    let first = n.styled("bracket: the touchdown end", first, "A/m", Style::Sig);
    let second = n.styled("bracket: the other end", second, "A/m", Style::Sig);
    let measured = format!(
        "at D = {} A s/m the 300 N step touches down {} P = {first} A/m and is {} from P = {second} A/m (bracket rel. width {}, {} cases in {} batches; {}/boundary_p_a_per_m.csv, {NUMBERS_CSV}): the design point P = {} A/m lies {}% ({} A/m, ±{}%) from the boundary, {}; refined P x D map: {} cases = {}% of the dense {} x {} grid, boundary in {}/boundary_p_a_per_m__d_as_per_m__outcome.csv",
        n.num("design point: D", DESIGN.1, "A s/m", 0),
        if touch(k, "at_lo") { "up to" } else { "from" },
        b.get(k, if touch(k, "at_lo") { "at_hi" } else { "at_lo" }),
        n.styled(
            "bracket: relative width",
            b.num(k, "rel_width"),
            "-",
            Style::Sci(1)
        ),
        n.count(
            "bisection: cases run",
            ls["bisect"]["cases_run"].as_u64().unwrap_or(0) as usize
        ),
        n.count(
            "bisection: batches",
            ls["bisect"]["batches"].as_array().map_or(0, |a| a.len())
        ),
        LINE.0,
        n.num("design point: P", DESIGN.0, "A/m", 0),
        n.styled(
            "design point from the boundary",
            100.0 * dist,
            "%",
            Style::Signed(2)
        ),
        n.styled(
            "design point from the boundary",
            DESIGN.0 - pb,
            "A/m",
            Style::Signed(0)
        ),
        n.num("half the bracket", 100.0 * (hi - lo) / 2.0 / pb, "%", 3),
        if stable_side {
            "on the side without touchdown"
        } else {
            "on the touchdown side"
        },
        n.count(
            "refined map: cases run",
            s["refine"]["cases_run"].as_u64().unwrap_or(0) as usize
        ),
        n.num(
            "refined map: share of the dense grid",
            100.0
                * s["refine"]["fraction_of_dense"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
            "%",
            1
        ),
        n.count(
            "refined map: finest grid, P points",
            s["refine"]["finest_grid"][0].as_u64().unwrap_or(0) as usize
        ),
        n.count(
            "refined map: finest grid, D points",
            s["refine"]["finest_grid"][1].as_u64().unwrap_or(0) as usize
        ),
        MAP.0,
    );
    let row = Verdict {
        source: "Beyond the paper: the 300 N touchdown boundary in P x D (adaptive refinement and bisection, issue 11)".into(),
        paper: "design point P = 12039 A/m, D = 111 A s/m holds the 300 N step without touchdown (Table 5, Sec. 5.1)".into(),
        measured,
        level: Level::holds(stable_side),
        picture: picture.clone(),
        numbers: n.done(),
    };
    Ok((vec![row], vec![picture, format!("{}.svg", MAP.0)]))
}

/// The `summary.json` of the finished folder `dir`.
fn summary(dir: &Path) -> Result<serde_json::Value, Error> {
    let path = dir.join(sweep::folder::SUMMARY_FILE);
    serde_json::from_slice(&std::fs::read(&path).map_err(|e| Error::io(&path, e))?)
        .map_err(|e| Error::Input(format!("{}: {e}", path.display())))
}

/// The picture of the refined map `dir` at `stem` (.png, .svg): the outcome per finest point,
/// the computed points as dots, the touchdown boundary (its level, 0.5 of a 0/1 touchdown
/// field, is not written on it: the legend names the line), and the design point as a marker
/// with the same glyph in the legend.
pub fn boundary_picture(dir: &Path, stem: &Path) -> Result<(), Error> {
    let map = Table::read(&dir.join("map_p_a_per_m__d_as_per_m.csv"))?;
    let (ps, ds) = (map.column("p_a_per_m"), map.column("d_as_per_m"));
    let mut xs = ps.clone();
    xs.dedup();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    let mut ys = ds.clone();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let (nx, ny) = (xs.len(), ys.len());
    if nx * ny != map.len() {
        return Err(Error::Input(format!(
            "{}: {} rows, not a {nx} x {ny} grid",
            dir.display(),
            map.len()
        )));
    }
    // rows: p slowest, d fastest, both increasing
    let at = |ix: usize, iy: usize| ix * ny + iy;
    let outcome: Vec<Vec<Option<Outcome>>> = (0..ny)
        .map(|iy| {
            (0..nx)
                .map(|ix| Outcome::parse(map.get(at(ix, iy), "outcome")))
                .collect()
        })
        .collect();
    let touch: Vec<Vec<f64>> = (0..ny)
        .map(|iy| {
            (0..nx)
                .map(|ix| (outcome[iy][ix] == Some(Outcome::Touchdown)) as u8 as f64)
                .collect()
        })
        .collect();
    let marks: Vec<(usize, usize)> = (0..nx)
        .flat_map(|ix| (0..ny).map(move |iy| (ix, iy)))
        .filter(|&(ix, iy)| map.get(at(ix, iy), "source") == "computed")
        .collect();
    let (x_label, xf) = model::case::params::label("p_a_per_m");
    let (y_label, yf) = model::case::params::label("d_as_per_m");
    let data = plot::MapData {
        x_label,
        y_label,
        xs: xs.iter().map(|x| x * xf).collect(),
        ys: ys.iter().map(|y| y * yf).collect(),
        outcome,
        shade: None,
        shade_scale: Default::default(),
        contours: vec![plot::Contour {
            label: "refined touchdown boundary (300 N)".into(),
            values: touch,
            level: 0.5,
        }],
    };
    let point = plot::MapPoint {
        x: DESIGN.0 * xf,
        y: DESIGN.1 * yf,
        label: "paper design point P = 12039 A/m, D = 111 A s/m".into(),
    };
    let title = format!(
        "300 N step, JA: refined outcome, {} of {} points run (dots)",
        marks.len(),
        nx * ny
    );
    plot::stability_map_point(stem, &title, &data, &marks, &point)
}

//! `rotorsweep paper`, beyond the paper (issue 14): the gain map with a realistic sensor and
//! amplifier chain (MODEL.md §3b). The built-in sweep `sweeps/realistic_gains.toml` is the
//! paper's P x D map (100 N step, JA rotor) widened until both boundaries show, with
//! f_s = 10 kHz, t_delay = 50 µs, f_a = 1.5 kHz and V_dc = 48 V. The same grid is run again
//! with the ideal chain (§3, the paper's) through the same backend, so the two stable areas
//! compare like with like. The design point's margin is the gain margin of the linear model
//! (MODEL.md §3b: lags as states, the delay by Pade (2,2)): the factors k by which P and D
//! together may be scaled, `k_lo < 1 < k_hi`, before the largest real part of the closed-loop
//! eigenvalues reaches 0, found by bisection on ln k.

use crate::paper::study::Run;
use crate::paper::table::{Level, Verdict};
use crate::pictures::sweep_dir::plot_sweep_dir;
use model::analysis::linear::{IsoZones, analyse};
use model::case::{Case, CaseParams};
use model::error::Error;
use model::metrics::Outcome;
use model::physics::controller::PdController;
use sweep::{engine, file};

/// The built-in realistic gain map: (name, file text).
pub const SWEEP: (&str, &str) = (
    "realistic_gains",
    include_str!("../../sweeps/realistic_gains.toml"),
);

/// Largest gain scaling searched for the upper margin (beyond it: "none found").
const K_MAX: f64 = 1000.0;

/// `p` with every chain element off (the ideal chain of MODEL.md §3).
fn ideal(p: &CaseParams) -> CaseParams {
    CaseParams {
        sensor_cutoff_hz: 0.0,
        delay_s: 0.0,
        amp_bandwidth_hz: 0.0,
        v_dc_v: 0.0,
        ..p.clone()
    }
}

/// Whether the linear model of `p` with P and D scaled by `k` is stable.
fn stable_scaled(p: &CaseParams, k: f64) -> Result<bool, Error> {
    let mut q = p.clone();
    q.p_a_per_m *= k;
    q.d_as_per_m *= k;
    let r = analyse(&q.resolve()?, &IsoZones::default());
    Ok(r.max_re_eig_per_s < 0.0)
}

/// The gain margin `(k_lo, k_hi)` of `p` (module doc); `None` where no boundary lies within
/// `[1/K_MAX, K_MAX]`.
pub fn gain_margin(p: &CaseParams) -> Result<(Option<f64>, Option<f64>), Error> {
    if !stable_scaled(p, 1.0)? {
        return Ok((Some(1.0), Some(1.0)));
    }
    let bisect = |far: f64| -> Result<Option<f64>, Error> {
        if stable_scaled(p, far)? {
            return Ok(None);
        }
        let (mut inside, mut outside) = (0.0f64, far.ln());
        for _ in 0..40 {
            let mid = 0.5 * (inside + outside);
            if stable_scaled(p, mid.exp())? {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        Ok(Some((0.5 * (inside + outside)).exp()))
    };
    Ok((bisect(1.0 / K_MAX)?, bisect(K_MAX)?))
}

fn margin_text((lo, hi): (Option<f64>, Option<f64>)) -> String {
    let f = |k: Option<f64>, none: &str| match k {
        Some(k) => format!("x{k:.3} ({:+.1} dB)", 20.0 * k.log10()),
        None => none.to_string(),
    };
    format!(
        "gain margin down {}, up {}",
        f(lo, "none above x1/1000"),
        f(hi, "none below x1000")
    )
}

/// Runs [`SWEEP`] into `out/realistic_gains` with its map pictures, the same grid with the
/// ideal chain, and returns the REPORT.md row: the stable area (share of the grid's cells,
/// nonlinear outcome `stable`) ideal vs realistic, and the paper design point's gain margin
/// (linear model) ideal vs realistic.
pub fn realistic_rows(run: &Run) -> Result<Vec<Verdict>, Error> {
    let info = run.backend.info();
    run.say(&format!(
        "realistic sensor and amplifier chain: P x D map, realistic and ideal, on {} {}",
        info.backend, info.precision
    ));
    let (name, text) = SWEEP;
    let table = run.built_in(name, text)?;
    let dir = run.out.join(name);
    let pictures = plot_sweep_dir(&dir, &dir, run.resume)?;
    let plan = file::parse(std::path::Path::new("sweeps/realistic_gains.toml"), text)?;
    let (mut params, mut ideal_cases) = (Vec::new(), Vec::<Case>::new());
    for i in 0..plan.n_cases {
        let (p, _) = engine::resolve_case(&plan, i)?;
        ideal_cases.push(model::analysis::controls::resolve_to_run(&ideal(&p))?);
        params.push(p);
    }
    let ideal_m = run.backend.run(&ideal_cases, &|_| {})?;
    write_ideal_map(&dir, &params, &ideal_m)?;
    let n = table.len();
    let realistic_stable = (0..n)
        .filter(|&r| table.get(r, "outcome") == Outcome::Stable.name())
        .count();
    let ideal_stable = ideal_m
        .iter()
        .filter(|m| m.outcome == Outcome::Stable)
        .count();
    let slew = (0..n)
        .filter(|&r| table.num(r, "slew_limited_fraction") > 0.0)
        .count();
    let mut design = params
        .first()
        .cloned()
        .ok_or_else(|| Error::Input("realistic_gains: no cases".into()))?;
    let paper = PdController::default();
    design.p_a_per_m = paper.p_a_per_m;
    design.d_as_per_m = paper.d_as_per_m;
    let real_margin = gain_margin(&design)?;
    let ideal_margin = gain_margin(&ideal(&design))?;
    write_margins(&dir, &design, ideal_margin, real_margin)?;
    let pct = |k: usize| 100.0 * k as f64 / n.max(1) as f64;
    let measured = format!(
        "stable area of the {n}-cell map (P {}-{} A/m, D {}-{} A s/m): ideal {} cells ({:.0}%), realistic {} cells ({:.0}%; {slew} cells slew-limited, the upper boundary is where the 48 V limit binds; the ideal chain's map in {name}/{IDEAL_MAP}); design point (P {}, D {}): ideal {}; realistic {} ({name}/{MARGINS})",
        fmt_min(&table, "p_a_per_m"),
        fmt_max(&table, "p_a_per_m"),
        fmt_min(&table, "d_as_per_m"),
        fmt_max(&table, "d_as_per_m"),
        ideal_stable,
        pct(ideal_stable),
        realistic_stable,
        pct(realistic_stable),
        crate::paper::table::sig(paper.p_a_per_m),
        crate::paper::table::sig(paper.d_as_per_m),
        margin_text(ideal_margin),
        margin_text(real_margin),
    );
    Ok(vec![Verdict {
        source: "Beyond the paper: sensor low-pass 10 kHz, delay 50 µs, amplifiers 1.5 kHz on 48 V (docs/MODEL.md §3b)".into(),
        paper: "(ideal chain: no upper limit on the gains)".into(),
        measured,
        level: Level::New,
        picture: pictures
            .first()
            .and_then(|p| p.strip_prefix(run.out).ok())
            .map(|p| format!("{}.png", p.display()))
            .unwrap_or_else(|| format!("{name}/cases.csv")),
        numbers: Vec::new(),
    }])
}

/// The ideal chain's run of the map (in the sweep's folder): its cells and outcomes.
pub const IDEAL_MAP: &str = "ideal_chain_map.csv";
/// The design point's gain margins, ideal and realistic (in the sweep's folder).
pub const MARGINS: &str = "design_gain_margin.csv";

/// Writes [`IDEAL_MAP`]: one row per cell of the grid, run with the ideal chain.
fn write_ideal_map(
    dir: &std::path::Path,
    params: &[CaseParams],
    m: &[model::metrics::Metrics],
) -> Result<(), Error> {
    let mut s = String::from(
        "case_id,p_a_per_m,d_as_per_m,outcome,peak_x_a_m,max_current_a,settling_time_s\n",
    );
    for (k, (p, m)) in params.iter().zip(m).enumerate() {
        s.push_str(&format!(
            "{k},{},{},{},{},{},{}\n",
            p.p_a_per_m,
            p.d_as_per_m,
            m.outcome.name(),
            m.peak_x_a_m,
            m.max_current_a,
            m.settling_time_s
        ));
    }
    model::output::write_atomic(dir.join(IDEAL_MAP), s.as_bytes())
}

/// Writes [`MARGINS`]: the gain margins (factors and dB; empty where none was found).
fn write_margins(
    dir: &std::path::Path,
    design: &CaseParams,
    ideal: (Option<f64>, Option<f64>),
    real: (Option<f64>, Option<f64>),
) -> Result<(), Error> {
    let f = |k: Option<f64>| k.map_or(",".to_string(), |k| format!("{k},{}", 20.0 * k.log10()));
    let mut s = String::from("chain,p_a_per_m,d_as_per_m,k_down,k_down_db,k_up,k_up_db\n");
    for (name, (lo, hi)) in [("ideal", ideal), ("realistic", real)] {
        s.push_str(&format!(
            "{name},{},{},{},{}\n",
            design.p_a_per_m,
            design.d_as_per_m,
            f(lo),
            f(hi)
        ));
    }
    model::output::write_atomic(dir.join(MARGINS), s.as_bytes())
}

fn fmt_min(t: &sweep::cases::Table, c: &str) -> String {
    crate::paper::table::sig(t.column(c).into_iter().fold(f64::INFINITY, f64::min))
}

fn fmt_max(t: &sweep::cases::Table, c: &str) -> String {
    crate::paper::table::sig(t.column(c).into_iter().fold(f64::NEG_INFINITY, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::case::Scenario;

    /// The built-in file parses into a 10 x 10 grid with the realistic set of §3b.
    #[test]
    fn built_in_sweep_is_10_by_10_realistic() {
        let p = file::parse(std::path::Path::new("realistic_gains.toml"), SWEEP.1).unwrap();
        assert_eq!(p.n_cases, 100);
        let (_, c) = engine::resolve_case(&p, 0).unwrap();
        let ch = c.chain;
        println!("{ch:?}");
        assert_eq!(
            (
                ch.sensor_cutoff_hz,
                ch.n_delay,
                ch.amp_bandwidth_hz,
                ch.v_dc_v
            ),
            (1e4, 5, 1.5e3, 48.0)
        );
    }

    /// The design point's linear gain margin: the ideal chain has no upper limit within
    /// x1000, the realistic one has; both are stable at x1.
    #[test]
    fn realistic_chain_caps_the_gain_margin() {
        let mut p = CaseParams::new(Scenario::Step);
        p.material = model::case::MaterialKind::Linear;
        let ideal_m = gain_margin(&p).unwrap();
        p.sensor_cutoff_hz = 1e4;
        p.delay_s = 5e-5;
        p.amp_bandwidth_hz = 1.5e3;
        let real_m = gain_margin(&p).unwrap();
        println!(
            "ideal {} | realistic {}",
            margin_text(ideal_m),
            margin_text(real_m)
        );
        assert!(ideal_m.1.is_none());
        let hi = real_m.1.expect("an upper limit");
        assert!(hi > 1.0 && hi < K_MAX);
    }
}

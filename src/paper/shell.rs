//! REPORT.md rows for the paper's Sec. 3.2 / Fig. 5 (the rotor's own deformation modes), from
//! the closed form of MODEL.md §10 ([`model::physics::shell`]), and the beta limit those modes
//! set beyond the paper.
//!
//! The paper's 3-D FE gives no Young's modulus: every row names the `E` it used and whether it
//! is the 200 GPa assumption; every frequency scales with `sqrt(E)`. Each statement about
//! speed dependence names its frame (stationary = inertial, rotating = on the rotor).

use crate::paper::table::Table;
use crate::paper::table::{Level, Verdict};
use model::physics::flywheel::{FlywheelDesign, PAPER_BETA, PAPER_HEIGHT_M};
use model::physics::shell::{
    Branches, DEFAULT_YOUNGS_MODULUS_PA, Frame, ShellGeometry, ShellKind, ShellMode, ShellSummary,
    beta_at_unit_margin, margin_below_one, margin_of_beta, shell_modes,
};
use std::f64::consts::PI;

/// Speeds sampled from rest to the top speed to judge "falls with speed" and "crosses 1x".
const N_SPEEDS: usize = 200;

/// "Nearly twice": a margin within 10% of 2.
const NEARLY_TWICE: (f64, f64) = (1.8, 2.2);

/// "Negligible": a split below 5% of the frequency at rest.
const NEGLIGIBLE_SPLIT: f64 = 0.05;

fn hz(w: f64) -> f64 {
    w / (2.0 * PI)
}

fn e_note(e_pa: f64) -> String {
    if e_pa == DEFAULT_YOUNGS_MODULUS_PA {
        format!("E = {:.0} GPa (assumed: the paper gives none)", e_pa / 1e9)
    } else {
        format!("E = {:.0} GPa (given)", e_pa / 1e9)
    }
}

/// Whether the case of radius ratio `beta` and height `h_m` has `shell_margin < 1` with
/// Young's modulus `e_pa` (a beta-map cell to mark).
pub fn cell_margin_below_one(beta: f64, h_m: f64, e_pa: f64) -> bool {
    margin_below_one(&FlywheelDesign::new(beta, Some(h_m)), e_pa)
}

/// The verdict rows of Sec. 3.2 / Fig. 5 and the shell rows beyond the paper.
///
/// `e_pa`: Young's modulus (Pa). `beta_gains`: the `paper_beta_gains` sweep's cases.csv (its
/// `beta` and `height_m` columns), whose cells with `shell_margin < 1` are counted.
/// `campbell_picture`: the Campbell diagram's file name ("" when none is drawn).
pub fn shell_verdicts(e_pa: f64, beta_gains: &Table, campbell_picture: &str) -> Vec<Verdict> {
    let rotor = PaperRotor::new(e_pa, campbell_picture);
    vec![
        not_comparable(rotor.first_mode()),
        not_comparable(rotor.radial_split()),
        not_comparable(rotor.shearing_branch()),
        beta_limit(e_pa),
        marked_cells(e_pa, beta_gains),
    ]
}

/// A Sec. 3.2 row judged by the ring model, made "not comparable": the paper's numbers come
/// from a 3-D FE of a rotor whose Young's modulus it does not give, ours from the closed-form
/// ring model (MODEL.md §10); the row keeps what the ring model alone would say.
fn not_comparable(mut v: Verdict) -> Verdict {
    v.measured.push_str(&format!(
        "; not comparable: the paper's 3-D FE against the ring model of MODEL.md §10 with this E; the ring model alone would say: {}",
        v.level.name()
    ));
    v.level = Level::NotComparable;
    v
}

/// The paper's rotor (beta = 0.9) with Young's modulus `e_pa`: what its Sec. 3.2 / Fig. 5 rows
/// share.
struct PaperRotor {
    d: FlywheelDesign,
    e_pa: f64,
    /// [`e_note`] of `e_pa`.
    e: String,
    /// The top speed (Hz).
    top_hz: f64,
    /// n = 2 mode A (pure radial) and its branches at the top speed in both frames.
    a: ShellMode,
    a_stationary: Branches,
    a_rotating: Branches,
    /// n = 2 mode B (radial shearing).
    b: ShellMode,
    picture: String,
}

impl PaperRotor {
    fn new(e_pa: f64, campbell_picture: &str) -> Self {
        let d = FlywheelDesign::new(PAPER_BETA, Some(PAPER_HEIGHT_M));
        let g = ShellGeometry::of(&d);
        let a = ShellMode::new(&g, 2, ShellKind::A, e_pa);
        PaperRotor {
            e: e_note(e_pa),
            top_hz: hz(d.omega_max),
            a_stationary: a.at_speed(d.omega_max, Frame::Stationary),
            a_rotating: a.at_speed(d.omega_max, Frame::Rotating),
            a,
            b: ShellMode::new(&g, 2, ShellKind::B, e_pa),
            d,
            e_pa,
            picture: campbell_picture.into(),
        }
    }

    /// The first deformation mode: the lowest at rest of n = 2, 3, modes A and B, against
    /// "the pure radial mode, nearly twice the top speed".
    fn first_mode(&self) -> Verdict {
        let (e, top_hz) = (&self.e, self.top_hz);
        let s = ShellSummary::new(&self.d, self.e_pa);
        let lowest = shell_modes(&self.d, self.e_pa)
            .into_iter()
            .min_by(|x, y| x.w0_rad_s.total_cmp(&y.w0_rad_s))
            .expect("four modes");
        let e_for_twice = self.e_pa * (2.0 / s.margin).powi(2);
        let (sa, ra) = (&self.a_stationary, &self.a_rotating);
        Verdict {
            source: "Sec. 3.2 / Fig. 5: first deformation mode vs top speed".into(),
            paper: "the pure radial mode, nearly twice the top speed (3-D FE)".into(),
            measured: format!(
                "n = {} {} {:.1} Hz at rest (any frame) = {:.2}x the top speed ({:.1} Hz) with {e}; \
                 2x needs E ~ {:.0} GPa. At top speed its lowest branch: stationary BW {:.1} Hz \
                 ({:.2}x), rotating fw {:.1} Hz ({:.2}x)",
                lowest.n,
                lowest.kind.paper_name(),
                hz(lowest.w0_rad_s),
                s.margin,
                top_hz,
                e_for_twice / 1e9,
                hz(sa.bw_rad_s),
                hz(sa.bw_rad_s) / top_hz,
                hz(ra.fw_rad_s),
                hz(ra.fw_rad_s) / top_hz,
            ),
            level: Level::holds(
                lowest.n == 2
                    && lowest.kind == ShellKind::A
                    && (NEARLY_TWICE.0..=NEARLY_TWICE.1).contains(&s.margin),
            ),
            picture: self.picture.clone(),
        }
    }

    /// The pure-radial FW/BW split at the top speed, both frames.
    fn radial_split(&self) -> Verdict {
        let (sa, ra) = (&self.a_stationary, &self.a_rotating);
        let split_s = hz(sa.fw_rad_s - sa.bw_rad_s);
        let split_r = hz(ra.bw_rad_s - ra.fw_rad_s);
        let f0 = hz(self.a.w0_rad_s);
        Verdict {
            source: "Sec. 3.2 / Fig. 5: pure radial (n = 2 mode A) FW/BW split".into(),
            paper: "negligible; FW and BW almost constant over the speed range".into(),
            measured: format!(
                "at top speed, stationary frame FW/BW {:.1}/{:.1} Hz (split {split_s:.1} Hz = \
                 {:.2} x f0 = {f0:.1} Hz); rotating frame fw/bw {:.1}/{:.1} Hz (split {split_r:.1} \
                 Hz); Coriolis factor c = {:.3}, radial shearing's {:.3}: contradicted in every \
                 frame; {}",
                hz(sa.fw_rad_s),
                hz(sa.bw_rad_s),
                split_s / f0,
                hz(ra.fw_rad_s),
                hz(ra.bw_rad_s),
                self.a.c,
                self.b.c,
                self.e,
            ),
            level: Level::holds(split_s / f0 < NEGLIGIBLE_SPLIT && split_r / f0 < NEGLIGIBLE_SPLIT),
            picture: self.picture.clone(),
        }
    }

    /// The radial-shearing forward branch from rest to the top speed, both frames: does it
    /// fall with speed and stay above the synchronous line?
    fn shearing_branch(&self) -> Verdict {
        let speeds: Vec<f64> = (0..=N_SPEEDS)
            .map(|k| self.d.omega_max * k as f64 / N_SPEEDS as f64)
            .collect();
        let fw = |frame: Frame| -> Vec<f64> {
            speeds
                .iter()
                .map(|&w| self.b.at_speed(w, frame).fw_rad_s)
                .collect()
        };
        let falls = |y: &[f64]| y.windows(2).all(|p| p[1] < p[0]);
        // Smallest fw / Omega over the range (Omega > 0): above 1 it never meets the 1x line.
        let min_ratio = |y: &[f64]| {
            y.iter()
                .zip(&speeds)
                .skip(1)
                .map(|(f, w)| f / w)
                .fold(f64::INFINITY, f64::min)
        };
        let (fw_r, fw_s) = (fw(Frame::Rotating), fw(Frame::Stationary));
        let holds_r = falls(&fw_r) && min_ratio(&fw_r) > 1.0;
        let holds_s = falls(&fw_s) && min_ratio(&fw_s) > 1.0;
        Verdict {
            source: "Sec. 3.2 / Fig. 5: radial shearing (n = 2 mode B) forward branch".into(),
            paper: "FW falls with speed and never crosses the synchronous line".into(),
            measured: format!(
                "rotating frame: fw {} from {:.1} Hz at rest to {:.1} Hz at top speed, least \
                 fw/Omega {:.2} ({}); stationary frame: FW {} to {:.1} Hz ({}); {}",
                if falls(&fw_r) {
                    "falls"
                } else {
                    "does not fall"
                },
                hz(fw_r[0]),
                hz(fw_r[N_SPEEDS]),
                min_ratio(&fw_r),
                if holds_r { "holds" } else { "does not hold" },
                if falls(&fw_s) { "falls" } else { "rises" },
                hz(fw_s[N_SPEEDS]),
                if holds_s { "holds" } else { "does not hold" },
                self.e,
            ),
            level: Level::holds(holds_r),
            picture: self.picture.clone(),
        }
    }
}

/// Beyond the paper: the beta at which the n = 2 pure radial mode at rest reaches the top
/// speed.
fn beta_limit(e_pa: f64) -> Verdict {
    let e = e_note(e_pa);
    Verdict {
        source: "Beyond the paper: beta at which the n = 2 pure radial mode at rest reaches \
                 the top speed (shell_margin = 1)"
            .into(),
        paper: "(beta = 0.9 only; the rotor is taken as rigid)".into(),
        measured: match beta_at_unit_margin(e_pa) {
            Some(bc) => format!(
                "beta = {bc:.4} with {e}; shell_margin {:.2} at beta = 0.9, {:.2} at 0.95 \
                 (thinner walls put the mode at rest inside the speed range)",
                margin_of_beta(0.9, e_pa),
                margin_of_beta(0.95, e_pa)
            ),
            None => format!("shell_margin does not cross 1 for beta in (0.5, 0.999) with {e}"),
        },
        level: Level::New,
        picture: "fig03_design.png".into(),
    }
}

/// Beyond the paper: the cells of the beta x P map past the beta limit.
fn marked_cells(e_pa: f64, beta_gains: &Table) -> Verdict {
    let e = e_note(e_pa);
    let n = beta_gains.len();
    let marked: Vec<usize> = (0..n)
        .filter(|&r| {
            cell_margin_below_one(
                beta_gains.num(r, "beta"),
                beta_gains.num(r, "height_m"),
                e_pa,
            )
        })
        .collect();
    let mut betas: Vec<f64> = marked.iter().map(|&r| beta_gains.num(r, "beta")).collect();
    betas.sort_by(f64::total_cmp);
    betas.dedup();
    Verdict {
        source: "Beyond the paper: beta x P map cells with shell_margin < 1".into(),
        paper: "(beta = 0.9 only)".into(),
        measured: format!(
            "{} of {n} cells ({}) with {e}: there the rigid-rotor model is outside its own \
             assumption",
            marked.len(),
            if betas.is_empty() {
                "none".to_string()
            } else {
                betas
                    .iter()
                    .map(|b| format!("beta = {b:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        ),
        level: Level::New,
        picture: "paper_beta_gains/map_beta__p_a_per_m.png".into(),
    }
}

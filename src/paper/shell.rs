//! REPORT.md rows for the paper's Sec. 3.2 / Fig. 5 (the rotor's own deformation modes), from
//! the closed form of MODEL.md §10 ([`model::physics::shell`]), and the beta limit those modes
//! set beyond the paper.
//!
//! The paper's 3-D FE gives no Young's modulus: every row names the `E` it used and whether it
//! is the 200 GPa assumption; every frequency scales with `sqrt(E)`. Each statement about
//! speed dependence names its frame (stationary = inertial, rotating = on the rotor).

use crate::paper::table::Table;
use crate::paper::table::{Level, NUMBERS_CSV, Numbers, Verdict};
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

/// `E = 200 GPa (assumed: the paper gives none)`, or `(given)` for another `e_pa` (Pa),
/// recorded in `n`.
pub fn e_note(n: &mut Numbers, e_pa: f64) -> String {
    let e = n.num("Young's modulus E", e_pa / 1e9, "GPa", 0);
    if e_pa == DEFAULT_YOUNGS_MODULUS_PA {
        format!("E = {e} GPa (assumed: the paper gives none)")
    } else {
        format!("E = {e} GPa (given)")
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
        let top_hz = self.top_hz;
        let mut n = Numbers::default();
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
                "n = {} {} {} Hz at rest (any frame) = {}x the top speed ({} Hz) with {}; \
                 2x needs E ~ {} GPa. At top speed its lowest branch: stationary BW {} Hz \
                 ({}x), rotating fw {} Hz ({}x) ({NUMBERS_CSV})",
                lowest.n,
                lowest.kind.paper_name(),
                n.num("lowest mode at rest", hz(lowest.w0_rad_s), "Hz", 1),
                n.num(
                    "lowest mode at rest / top speed (shell_margin)",
                    s.margin,
                    "-",
                    2
                ),
                n.num("top speed", top_hz, "Hz", 1),
                e_note(&mut n, self.e_pa),
                n.num("E for a shell_margin of 2", e_for_twice / 1e9, "GPa", 0),
                n.num("top speed: stationary BW", hz(sa.bw_rad_s), "Hz", 1),
                n.num(
                    "top speed: stationary BW / top speed",
                    hz(sa.bw_rad_s) / top_hz,
                    "-",
                    2
                ),
                n.num("top speed: rotating fw", hz(ra.fw_rad_s), "Hz", 1),
                n.num(
                    "top speed: rotating fw / top speed",
                    hz(ra.fw_rad_s) / top_hz,
                    "-",
                    2
                ),
            ),
            level: Level::holds(
                lowest.n == 2
                    && lowest.kind == ShellKind::A
                    && (NEARLY_TWICE.0..=NEARLY_TWICE.1).contains(&s.margin),
            ),
            picture: self.picture.clone(),
            numbers: n.done(),
        }
    }

    /// The pure-radial FW/BW split at the top speed, both frames.
    fn radial_split(&self) -> Verdict {
        let (sa, ra) = (&self.a_stationary, &self.a_rotating);
        let split_s = hz(sa.fw_rad_s - sa.bw_rad_s);
        let split_r = hz(ra.bw_rad_s - ra.fw_rad_s);
        let f0 = hz(self.a.w0_rad_s);
        let mut n = Numbers::default();
        Verdict {
            source: "Sec. 3.2 / Fig. 5: pure radial (n = 2 mode A) FW/BW split".into(),
            paper: "negligible; FW and BW almost constant over the speed range".into(),
            measured: format!(
                "at top speed, stationary frame FW/BW {}/{} Hz (split {} Hz = {} x f0 = {} Hz); \
                 rotating frame fw/bw {}/{} Hz (split {} Hz); Coriolis factor c = {}, radial \
                 shearing's {}: contradicted in every frame; {} ({NUMBERS_CSV})",
                n.num("top speed: stationary FW", hz(sa.fw_rad_s), "Hz", 1),
                n.num("top speed: stationary BW", hz(sa.bw_rad_s), "Hz", 1),
                n.num("top speed: stationary FW - BW", split_s, "Hz", 1),
                n.num("top speed: stationary split / f0", split_s / f0, "-", 2),
                n.num("f0: the mode at rest", f0, "Hz", 1),
                n.num("top speed: rotating fw", hz(ra.fw_rad_s), "Hz", 1),
                n.num("top speed: rotating bw", hz(ra.bw_rad_s), "Hz", 1),
                n.num("top speed: rotating bw - fw", split_r, "Hz", 1),
                n.num("Coriolis factor c, pure radial", self.a.c, "-", 3),
                n.num("Coriolis factor c, radial shearing", self.b.c, "-", 3),
                e_note(&mut n, self.e_pa),
            ),
            level: Level::holds(split_s / f0 < NEGLIGIBLE_SPLIT && split_r / f0 < NEGLIGIBLE_SPLIT),
            picture: self.picture.clone(),
            numbers: n.done(),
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
        let mut n = Numbers::default();
        Verdict {
            source: "Sec. 3.2 / Fig. 5: radial shearing (n = 2 mode B) forward branch".into(),
            paper: "FW falls with speed and never crosses the synchronous line".into(),
            measured: format!(
                "rotating frame: fw {} from {} Hz at rest to {} Hz at top speed, least \
                 fw/Omega {} ({}); stationary frame: FW {} to {} Hz ({}); {} ({NUMBERS_CSV})",
                if falls(&fw_r) {
                    "falls"
                } else {
                    "does not fall"
                },
                n.num("rotating fw at rest", hz(fw_r[0]), "Hz", 1),
                n.num("top speed: rotating fw", hz(fw_r[N_SPEEDS]), "Hz", 1),
                n.num("least rotating fw / Omega", min_ratio(&fw_r), "-", 2),
                if holds_r { "holds" } else { "does not hold" },
                if falls(&fw_s) { "falls" } else { "rises" },
                n.num("top speed: stationary FW", hz(fw_s[N_SPEEDS]), "Hz", 1),
                if holds_s { "holds" } else { "does not hold" },
                e_note(&mut n, self.e_pa),
            ),
            level: Level::holds(holds_r),
            picture: self.picture.clone(),
            numbers: n.done(),
        }
    }
}

/// The thinner wall whose shell margin the beta-limit row shows beside the paper's.
const THIN_BETA: f64 = 0.95;

/// Beyond the paper: the beta at which the n = 2 pure radial mode at rest reaches the top
/// speed.
fn beta_limit(e_pa: f64) -> Verdict {
    let mut n = Numbers::default();
    let e = e_note(&mut n, e_pa);
    Verdict {
        source: "Beyond the paper: beta at which the n = 2 pure radial mode at rest reaches \
                 the top speed (shell_margin = 1)"
            .into(),
        paper: "(beta = 0.9 only; the rotor is taken as rigid)".into(),
        measured: match beta_at_unit_margin(e_pa) {
            Some(bc) => format!(
                "beta = {} with {e}; shell_margin {} at beta = {}, {} at {} \
                 (thinner walls put the mode at rest inside the speed range; {NUMBERS_CSV})",
                n.num("beta of shell_margin = 1", bc, "-", 4),
                n.num(
                    "shell_margin at the paper's beta",
                    margin_of_beta(PAPER_BETA, e_pa),
                    "-",
                    2
                ),
                n.num("the paper's beta", PAPER_BETA, "-", 1),
                n.num(
                    "shell_margin at the thinner beta",
                    margin_of_beta(THIN_BETA, e_pa),
                    "-",
                    2
                ),
                n.num("the thinner beta", THIN_BETA, "-", 2)
            ),
            None => format!("shell_margin does not cross 1 for beta in (0.5, 0.999) with {e}"),
        },
        level: Level::New,
        picture: "fig03_design.png".into(),
        numbers: n.done(),
    }
}

/// Beyond the paper: the cells of the beta x P map past the beta limit.
fn marked_cells(e_pa: f64, beta_gains: &Table) -> Verdict {
    let mut n = Numbers::default();
    let e = e_note(&mut n, e_pa);
    let marked: Vec<usize> = (0..beta_gains.len())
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
            "{} of {} cells ({}) with {e}: there the rigid-rotor model is outside its own \
             assumption (paper_beta_gains/cases.csv; {NUMBERS_CSV})",
            n.count("cells with shell_margin < 1", marked.len()),
            n.count("cells", beta_gains.len()),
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
        numbers: n.done(),
    }
}

//! Case outcomes and metrics (MODEL.md §8), the same on every path.
//!
//! The step function (CPU or GPU) only accumulates [`RawMetrics`]; [`finish`] turns them into
//! [`Metrics`] and the outcome, once, in f64, whatever path produced them. Displacement and
//! current metrics use steps n = 0..N-1 as seen at step stages (2) and (3); "final" means
//! n >= ceil(0.8 N).
//!
//! `settling_time_s` needs `final_x_a_m` before it can be measured: a step-scenario case keeps
//! `x_A` of every step in a per-case history (CPU: the case's own buffer; GPU: a storage buffer,
//! `history_offset` in `GpuCase`), and when the case has ended [`last_exceed_step`] finds the
//! last step outside the band around the final mean (MODEL.md §8). One integration pass.
//!
//! Every metric's name, unit, doc, picture label, scenarios and read-out are one row of the
//! table [`METRICS`] (`metrics/table.rs`); everything that lists metrics reads it.

mod record;
mod table;

pub use record::{Metrics, Outcome};
pub use table::{
    CHECKED_NAMES, Defined, LATE_METRIC_BLOCK, METRIC_BLOCK, METRIC_NAMES, METRICS, MetricSpec,
    N_CHECKED, N_METRICS, Read, defined_in, spec,
};

use crate::case::Case;
use crate::physics::losses::{LossMetrics, LossSums};
use crate::physics::material::{MaterialPoint, SOLVE_TOL_F64, solve_operating_point};

/// Where a case's run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Status {
    /// Still running / ran to the end.
    #[default]
    Running,
    /// Stopped at stage (2) by a touchdown.
    Touchdown,
    /// Stopped at stage (2) by a non-finite state.
    NonFinite,
    /// GPU only: the adapter cut the kernel's loops short (a software adapter's loop limit);
    /// the case's numbers are not valid and the driver refuses them.
    LoopLimit,
}

impl Status {
    /// Every status, in code order.
    pub const ALL: [Status; 4] = [
        Status::Running,
        Status::Touchdown,
        Status::NonFinite,
        Status::LoopLimit,
    ];

    /// Integer code shared with the WGSL kernel (emitted into its header as `STATUS_*`).
    pub const fn code(self) -> u32 {
        match self {
            Status::Running => 0,
            Status::Touchdown => 1,
            Status::NonFinite => 2,
            Status::LoopLimit => 3,
        }
    }

    /// The kernel's constant name of this status.
    pub const fn wgsl_name(self) -> &'static str {
        match self {
            Status::Running => "STATUS_RUNNING",
            Status::Touchdown => "STATUS_TOUCHDOWN",
            Status::NonFinite => "STATUS_NON_FINITE",
            Status::LoopLimit => "STATUS_LOOP_LIMIT",
        }
    }

    /// Inverse of [`Status::code`]; an unknown code (a kernel that wrote garbage) is an error.
    pub fn from_code(c: u32) -> Result<Self, crate::Error> {
        Status::ALL
            .into_iter()
            .find(|s| s.code() == c)
            .ok_or_else(|| {
                crate::Error::Gpu(format!(
                    "unknown case status code {c} from the kernel (known: 0-{})",
                    Status::ALL.len() - 1
                ))
            })
    }
}

/// Accumulators updated by the step function (the WGSL twin is `Accumulators` in
/// `shaders/common.wgsl`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawMetrics {
    /// Where the run stopped.
    pub status: Status,
    /// Steps seen at stage (2) (the touchdown step included).
    pub steps: u32,
    /// Steps that reached stage (3).
    pub current_steps: u32,
    /// max |x_A| (m).
    pub peak_x_a: f64,
    /// max orbit radius at A (m).
    pub peak_orbit_a: f64,
    /// max orbit radius at B (m).
    pub peak_orbit_b: f64,
    /// Sum of x_A over the final steps (m).
    pub final_sum_x_a: f64,
    /// Number of final steps seen.
    pub final_count: u32,
    /// max orbit radius at A over the final steps (m).
    pub final_orbit_a: f64,
    /// max orbit radius at B over the final steps (m).
    pub final_orbit_b: f64,
    /// Largest coil current (A).
    pub max_current: f64,
    /// Steps with any coil at i_sat.
    pub saturated_steps: u32,
    /// Steps with any coil *command* clamped at i_sat at stage (3), before the amplifiers
    /// (MODEL.md §8: the `saturated` flag).
    pub clamp_steps: u32,
    /// Steps with any coil at its slew limit (MODEL.md §3b).
    pub slew_limited_steps: u32,
    /// Sum over steps and loops of ((i_plus - i_minus)/2)^2 (A^2).
    pub sum_ctrl_sq: f64,
    /// Unconverged load-line solves.
    pub solve_failures: u32,
    /// Load-line solves done.
    pub solves: u32,
    /// Centre of the settling band (m), once the case has ended (step scenario).
    pub settle_center: f64,
    /// Half-width of the settling band (m); negative: no band (not measured).
    pub settle_band: f64,
    /// Last step with |x_A - centre| > band; -1 if none.
    pub last_exceed_step: i32,
    /// Fig. 13: sums over the final steps of the pull of bearing A's +x and -x magnets (N).
    pub fig13_sum_force: [f64; 2],
    /// Fig. 13: sums over the final steps of the x_A coil currents (i_plus, i_minus) (A).
    pub fig13_sum_current: [f64; 2],
    /// Fig. 13: largest x_A coil currents over the run (A).
    pub fig13_peak_current: [f64; 2],
    /// Fig. 13: final material state of bearing A's +x and -x magnets (set by the driver).
    pub fig13_final: [MaterialPoint; 2],
    /// MODEL.md §12: sum over the final steps' solves of `(H_old + H_new)/2 (M_new - M_old)`
    /// ((A/m)^2; [`crate::physics::losses::h_dm`]).
    pub final_h_dm: f64,
    /// MODEL.md §12: sum over the final steps of the 8 coil currents squared (A^2).
    pub final_coil_sq: f64,
    /// MODEL.md §12: sum over the final steps of bearing B's tangential force (N).
    pub final_cross_force: f64,
    /// Backup bearings (MODEL.md §11): steps with contact in A or B.
    pub contact_steps: u32,
    /// Final steps with contact in A or B.
    pub final_contact_steps: u32,
    /// Largest normal contact force of a plane (N).
    pub peak_contact_force: f64,
    /// Largest penetration `r - c_b` of a plane (m).
    pub max_penetration: f64,
    /// Sum over steps and planes of the normal contact force (N).
    pub sum_contact_normal: f64,
    /// Unwrapped whirl angle of the orbit at B so far (rad).
    pub whirl_angle: f64,
    /// The orbit point at B of the previous step `(x_B, y_B)` (m).
    pub whirl_prev: [f64; 2],
    /// Whirl angle turned over the last 20% of the steps run (rad) (set by the driver).
    pub whirl_turn: f64,
    /// Steps of that window (set by the driver; 0: none).
    pub whirl_steps: u32,
    /// 1x Fourier sums of the bearing forces over the final steps (N; spinning cases only):
    /// `[sum f_j cos th, sum f_j sin th]` of loop j at `2 j`, `2 j + 1` (MODEL.md §3c).
    pub sync_sum: [f64; 8],
}

impl Default for RawMetrics {
    fn default() -> Self {
        RawMetrics {
            status: Status::Running,
            steps: 0,
            current_steps: 0,
            peak_x_a: 0.0,
            peak_orbit_a: 0.0,
            peak_orbit_b: 0.0,
            final_sum_x_a: 0.0,
            final_count: 0,
            final_orbit_a: 0.0,
            final_orbit_b: 0.0,
            max_current: 0.0,
            saturated_steps: 0,
            clamp_steps: 0,
            slew_limited_steps: 0,
            sum_ctrl_sq: 0.0,
            solve_failures: 0,
            solves: 0,
            settle_center: 0.0,
            settle_band: -1.0,
            last_exceed_step: -1,
            fig13_sum_force: [0.0; 2],
            fig13_sum_current: [0.0; 2],
            fig13_peak_current: [0.0; 2],
            fig13_final: [MaterialPoint::default(); 2],
            final_h_dm: 0.0,
            final_coil_sq: 0.0,
            final_cross_force: 0.0,
            contact_steps: 0,
            final_contact_steps: 0,
            peak_contact_force: 0.0,
            max_penetration: 0.0,
            sum_contact_normal: 0.0,
            whirl_angle: 0.0,
            whirl_prev: [0.0; 2],
            whirl_turn: 0.0,
            whirl_steps: 0,
            sync_sum: [0.0; 8],
        }
    }
}

impl RawMetrics {
    /// Mean of x_A over the final steps (m); NaN when the run stopped before them.
    pub(crate) fn final_x_a(&self) -> f64 {
        if self.final_count == 0 {
            f64::NAN
        } else {
            self.final_sum_x_a / self.final_count as f64
        }
    }

    /// The settling band half-width for final value `f` (m): max(5e-6 m, 0.02 |f|).
    pub(crate) fn band_for(f: f64) -> f64 {
        (0.02 * f.abs()).max(5e-6)
    }

    /// Whether the settling time is measured: a scenario that settles (the step), the run
    /// reached its end.
    pub fn needs_settling(&self, case: &Case) -> bool {
        case.scenario.spec().settles && self.status == Status::Running && self.final_count > 0
    }

    /// The settling band `(centre, half-width)` of a case that [`RawMetrics::needs_settling`].
    pub fn settling_band(&self) -> (f64, f64) {
        let centre = self.final_x_a();
        (centre, RawMetrics::band_for(centre))
    }
}

/// Whether a case keeps its per-step `x_A` history: its scenario measures the settling time
/// ([`crate::case::ScenarioSpec::settles`]).
pub fn keeps_x_a_history(case: &Case) -> bool {
    case.scenario.spec().settles
}

/// The first step `floor(0.8 (S - 1))` of the whirl window of MODEL.md §11 of a case that ran
/// `steps_run` = S >= 2 steps (0 below). The GPU kernel records the whirl angle at this step.
pub fn whirl_window_start(steps_run: u32) -> u32 {
    if steps_run < 2 {
        return 0;
    }
    (0.8 * (steps_run - 1) as f64).floor() as u32
}

/// The whirl window of MODEL.md §11 from the unwrapped angles at B of the steps run
/// (`whirl_history[n]`, n = 0..S-1): from step `floor(0.8 (S - 1))` to `S - 1`, the angle
/// turned and the steps between (`(0, 0)` for fewer than 2 steps).
pub fn whirl_window(whirl_history: &[f64]) -> (f64, u32) {
    let s = whirl_history.len();
    if s < 2 {
        return (0.0, 0);
    }
    let n0 = whirl_window_start(s as u32) as usize;
    let n1 = s - 1;
    (whirl_history[n1] - whirl_history[n0], (n1 - n0) as u32)
}

/// The last step `n` of `x_a_history` with `|x_A(n) - centre| > band`, or -1 (MODEL.md §8).
/// The WGSL twin is `settle_cases` in `shaders/step.wgsl`, which makes the same test on every
/// step of its slice.
pub fn last_exceed_step(x_a_history: &[f64], centre: f64, band: f64) -> i32 {
    x_a_history
        .iter()
        .rposition(|x| (x - centre).abs() > band)
        .map_or(-1, |n| n as i32)
}

impl Metrics {
    /// Metric values as `cases.csv` writes them, in [`METRICS`] order.
    pub fn values(&self) -> [String; N_METRICS] {
        std::array::from_fn(|k| METRICS[k].text(self))
    }

    /// The metrics that `simulate` reports for a case of `scenario`, `(name, text as in
    /// cases.csv)` in [`METRICS`] order: those the scenario defines (the table's `Defined`),
    /// and one it does not define only where the case computed it (not `NaN`: e.g. the
    /// backup metrics of a step case with `backup = true`). The command line and the Python
    /// package print and return these.
    pub fn reported(&self, scenario: crate::case::Scenario) -> Vec<(&'static str, String)> {
        METRICS
            .iter()
            .zip(self.values())
            .filter(|(spec, v)| spec.defined.holds(scenario) || v != "NaN")
            .map(|(spec, v)| (spec.name, v))
            .collect()
    }

    /// A numeric metric by name (a flag as 0 or 1; for maps and checks); `None` for unknown
    /// names.
    pub fn get(&self, name: &str) -> Option<f64> {
        spec(name).map(|s| s.number(self))
    }
}

/// Turns the accumulators of a finished case into metrics and its outcome (MODEL.md §8).
pub fn finish(case: &Case, raw: &RawMetrics) -> Metrics {
    let final_x_a = raw.final_x_a();
    let settles = case.scenario.spec().settles;
    let settling_time_s = if !settles || raw.status != Status::Running || raw.final_count == 0 {
        f64::NAN
    } else if raw.last_exceed_step < 0 {
        0.0
    } else {
        (raw.last_exceed_step as f64 * case.dt_s - case.t_step_s).max(0.0)
    };
    let overshoot_ratio = if settles {
        (raw.peak_x_a - final_x_a.abs()) / final_x_a.abs()
    } else {
        f64::NAN
    };
    let cs = raw.current_steps.max(1) as f64;
    let finite = [
        raw.peak_x_a,
        raw.peak_orbit_a,
        raw.peak_orbit_b,
        raw.max_current,
        raw.sum_ctrl_sq,
    ]
    .iter()
    .all(|v| v.is_finite());
    let outcome = if raw.status == Status::Touchdown {
        Outcome::Touchdown
    } else if raw.status == Status::NonFinite
        || raw.status == Status::LoopLimit
        || !finite
        || raw.solve_failures as f64 > 0.01 * raw.solves as f64
    {
        Outcome::Diverged
    } else if settles && settling_time_s > case.unsettled_threshold_s() {
        Outcome::Unsettled
    } else if case.backup.on && raw.contact_steps > 0 {
        Outcome::Contact
    } else {
        Outcome::Stable
    };
    // Fig. 13 is the steady state after a force step: the step scenario only (metric table)
    let fig13 = if settles {
        fig13(case, raw, final_x_a)
    } else {
        [f64::NAN; 4]
    };
    let contact = contact(case, raw);
    let losses = LossMetrics::new(
        &LossSums {
            h_dm: raw.final_h_dm,
            coil_sq: raw.final_coil_sq,
            cross_force: raw.final_cross_force,
            steps: raw.final_count,
        },
        &case.losses,
        &case.magnet,
        case.n_cells,
        case.dt_s,
        case.rotor.ip_kgm2,
        case.omega,
    );
    Metrics {
        outcome,
        peak_x_a_m: raw.peak_x_a,
        final_x_a_m: final_x_a,
        peak_orbit_a_m: raw.peak_orbit_a,
        peak_orbit_b_m: raw.peak_orbit_b,
        final_orbit_a_m: if raw.final_count == 0 {
            f64::NAN
        } else {
            raw.final_orbit_a
        },
        final_orbit_b_m: if raw.final_count == 0 {
            f64::NAN
        } else {
            raw.final_orbit_b
        },
        max_current_a: raw.max_current,
        saturated: raw.clamp_steps > 0,
        saturated_fraction: raw.saturated_steps as f64 / cs,
        rms_control_current_a: (raw.sum_ctrl_sq / (4.0 * cs)).sqrt(),
        settling_time_s,
        overshoot_ratio,
        solve_failures: raw.solve_failures,
        steps: raw.steps,
        fig13_total_force_n: fig13[0],
        fig13_residual_force_n: fig13[1],
        fig13_current_force_n: fig13[0] - fig13[1],
        fig13_current_a: fig13[2],
        fig13_peak_current_a: fig13[3],
        slew_limited_fraction: raw.slew_limited_steps as f64 / cs,
        hysteresis_loss_w: losses.hysteresis_loss_w,
        copper_loss_w: losses.copper_loss_w,
        drag_torque_nm: losses.drag_torque_nm,
        self_discharge_pct_per_h: losses.self_discharge_pct_per_h,
        cross_force_n: losses.cross_force_n,
        contact_fraction: contact.contact_fraction,
        peak_contact_force_n: contact.peak_contact_force_n,
        max_penetration_m: contact.max_penetration_m,
        whirl_ratio: contact.whirl_ratio,
        spin_loss_fraction: contact.spin_loss_fraction,
        final_contact_fraction: contact.final_contact_fraction,
        sync_force_n: sync_force(case, raw),
    }
}

/// The backup-bearing metrics of MODEL.md §11 (NaN without backup bearings).
struct Contact {
    contact_fraction: f64,
    peak_contact_force_n: f64,
    max_penetration_m: f64,
    whirl_ratio: f64,
    spin_loss_fraction: f64,
    final_contact_fraction: f64,
}

/// The backup-bearing metrics of MODEL.md §11 of a finished case.
fn contact(case: &Case, raw: &RawMetrics) -> Contact {
    let nan = f64::NAN;
    let mut m = Contact {
        contact_fraction: nan,
        peak_contact_force_n: nan,
        max_penetration_m: nan,
        whirl_ratio: nan,
        spin_loss_fraction: nan,
        final_contact_fraction: nan,
    };
    if !case.backup.on {
        return m;
    }
    let b = &case.backup;
    m.contact_fraction = raw.contact_steps as f64 / raw.steps.max(1) as f64;
    m.peak_contact_force_n = raw.peak_contact_force;
    m.max_penetration_m = raw.max_penetration;
    if case.omega > 0.0 {
        if raw.whirl_steps > 0 {
            m.whirl_ratio = raw.whirl_turn / (raw.whirl_steps as f64 * case.dt_s * case.omega);
        }
        m.spin_loss_fraction = b.mu * b.radius_m * raw.sum_contact_normal * case.dt_s
            / (case.rotor.ip_kgm2 * case.omega);
    }
    if raw.final_count > 0 {
        m.final_contact_fraction = raw.final_contact_steps as f64 / raw.final_count as f64;
    }
    m
}

/// `sync_force_n` (MODEL.md §3c): the amplitude of the 1x bearing force over the final steps,
/// the larger of bearings A and B. Per bearing the final steps' 1x projection
/// `f(t) ~ M [cos th, sin th]^T`, `M = (2/N_f) [[C_x, S_x], [C_y, S_y]]` (the sums of
/// [`RawMetrics::sync_sum`]), traces an ellipse; its semi-major axis is the largest singular
/// value of M, `sqrt((T + sqrt(T^2 - 4 det^2)) / 2)`, `T = |M|_F^2` (a circular 1x force of
/// radius F gives F). 0 at standstill (no 1x); NaN when the run stopped before its final
/// steps.
fn sync_force(case: &Case, raw: &RawMetrics) -> f64 {
    if raw.final_count == 0 {
        return f64::NAN;
    }
    if case.omega <= 0.0 {
        return 0.0;
    }
    let k = 2.0 / raw.final_count as f64;
    let bearing = |x: usize, y: usize| {
        let m = [
            k * raw.sync_sum[2 * x],
            k * raw.sync_sum[2 * x + 1],
            k * raw.sync_sum[2 * y],
            k * raw.sync_sum[2 * y + 1],
        ];
        let t = m.iter().map(|v| v * v).sum::<f64>();
        let det = m[0] * m[3] - m[1] * m[2];
        (0.5 * (t + (t * t - 4.0 * det * det).max(0.0).sqrt())).sqrt()
    };
    bearing(0, 2).max(bearing(1, 3))
}

/// Fig. 13 quantities `[total, residual, current, peak current]` of the x-axis magnet of
/// bearing A with the larger mean pull (NaN when the run stopped before its final steps).
fn fig13(case: &Case, raw: &RawMetrics, final_x_a: f64) -> [f64; 4] {
    if raw.final_count == 0 {
        return [f64::NAN; 4];
    }
    let n = raw.final_count as f64;
    let k = if raw.fig13_sum_force[1] > raw.fig13_sum_force[0] {
        1
    } else {
        0
    };
    let total = raw.fig13_sum_force[k] / n;
    // the + magnet (k = 0) has gap g0 - s, the - magnet g0 + s (MODEL.md §4)
    let sign = if k == 0 { 1.0 } else { -1.0 };
    let line = case
        .magnet
        .load_line(case.magnet.g0_m - sign * final_x_a, 0.0);
    let residual = case.magnet.force(
        solve_operating_point(&case.material, raw.fig13_final[k], &line, SOLVE_TOL_F64)
            .point
            .b(),
    );
    [
        total,
        residual,
        raw.fig13_sum_current[k] / n,
        raw.fig13_peak_current[k],
    ]
}

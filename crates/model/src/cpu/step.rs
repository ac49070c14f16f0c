//! One time step of one case, in f64: the CPU twin of `shaders/step.wgsl` (same names, same
//! order of operations; read them side by side).
//!
//! Step n, always in this order (MODEL.md §7):
//! 1. hop the ring if due (§6); with `between_poles = "relax"` the elements leaving the
//!    magnets are first taken to `H = 0` (§12);
//! 2. sensor displacements `s_n = B_T^T q`; non-finite and touchdown checks; accumulate
//!    displacement metrics (a touchdown step included); keep `x_A` in the case's history
//!    (step scenario: the settling time is found from it when the case ends, see
//!    [`crate::metrics`]); with backup bearings, the contact metrics and the whirl angle at B
//!    (MODEL.md §11);
//! 3. controller currents and amplifier clamps (§3), through the delay line and the coil
//!    current states of the sensor and amplifier chain (§3b, [`crate::physics::chain`]);
//!    accumulate current metrics (of the actual coil currents; over the final steps the sum
//!    of their squares, §12); in the failure scenario every coil command is 0 from step
//!    `n_fail` on (the amplifier lag of §3b still decays);
//! 4. the 8 operating-point solves and bearing forces (§4-5), committing each magnet's
//!    ring element; over the final steps, each solve's trapezoid work and bearing B's
//!    tangential force (§12, [`crate::physics::losses`]);
//! 5. generalised forces `B_T f_AMB` plus the step force, both held over the step;
//! 6. one classical RK4 step of `(q, q', z, s_m)` (`s_m`: the sensor low-pass, §3b), with
//!    `f_unb` and its ramp at the stage times (`t_n`, `t_n + dt/2`, `t_n + dt`) and
//!    `s = B_T^T q` at each stage, plus the backup contact forces of `(q, q')` at each stage
//!    (MODEL.md §11, [`crate::physics::backup`]); the filter `z` is driven by the held delayed input when
//!    there is a delay, else by `s_m` (or `s`) at each stage.
//!
//! Every element of the chain that is off is skipped, so the ideal chain's arithmetic is the
//! one of §3 exactly.
//!
//! The controller elements of MODEL.md §3c ([`crate::physics::control`]) add their states to
//! the RK4 step: the integrators `w` of the channels, the synchronous-rejection estimator
//! `(a, b)` of each loop and the cross-feedback filters `x_f` of the planes; with modal gains
//! `z` holds the modes' filters. At (3) `control_currents` gives the loops' currents and the
//! anti-windup holds for the step; `control_rates` gives the states' rates at each stage.
//! With every element off (`ControlElements::is_pd`) both are skipped. The integrators start
//! at 0 with the bias at t = 0 and are never reset during a run (in the step scenario they
//! keep their bias-settling value through the force step, as a real controller that does not
//! know when a load arrives). (4) also accumulates the 1x Fourier sums of the bearing forces
//! over the final steps of a spinning case (`sync_force_n`).

use crate::case::{Case, MAX_N_CELLS};
use crate::metrics::{RawMetrics, Status, keeps_x_a_history};
use crate::physics::losses::{BetweenPoles, h_dm, tangential};
use crate::physics::material::{
    Line, MaterialPoint, SOLVE_TOL_F64, WorkCounter, solve_operating_point_counted,
};
use crate::physics::rotation::{angle, element_under, hop_due};

/// The state of one case between steps.
#[derive(Debug, Clone)]
pub struct CaseState {
    /// Generalised coordinates `[eta, x, psi, y]` (rad, m, rad, m).
    pub q: [f64; 4],
    /// Their rates (rad/s, m/s).
    pub qd: [f64; 4],
    /// Derivative-filter states of the loops `[x_A, x_B, y_A, y_B]` (m).
    pub z: [f64; 4],
    /// Sensor low-pass states of the loops (m); 0 without the low-pass (MODEL.md §3b).
    pub s_m: [f64; 4],
    /// Actual coil currents `(i_plus, i_minus)` of the loops (A), the amplifier states;
    /// start at the bias i0.
    pub coil: [[f64; 2]; 4],
    /// Integrator states `w` of the channels (m s; loops, or modes with modal gains), MODEL.md
    /// §3c; 0 at t = 0 and never reset during the run (see the module doc).
    pub w: [f64; 4],
    /// Synchronous-rejection estimator states `a` (cosine part) of the loops (m), §3c.
    pub na: [f64; 4],
    /// Synchronous-rejection estimator states `b` (sine part) of the loops (m), §3c.
    pub nb: [f64; 4],
    /// Cross-feedback derivative-filter states of the planes' tilt coordinates `[x, y]` (m).
    pub xf: [f64; 2],
    /// Anti-windup: the channels whose integrator holds over this step (decided at (3)).
    pub hold: [bool; 4],
    /// Delay line: `4 n_d` controller inputs (m), slot `n mod n_d` at `4 slot + j`; empty
    /// without a delay.
    pub delay: Vec<f64>,
    /// Ring hops so far, mod n_cells.
    pub hops: u32,
    /// Material elements of the rings under bearings A and B (only `n_cells` of each used).
    pub ring: [[MaterialPoint; MAX_N_CELLS as usize]; 2],
    /// Metric accumulators.
    pub acc: RawMetrics,
    /// `x_A` (m) of every step seen at stage (2), for the settling time (step scenario only,
    /// see [`keeps_x_a_history`]; empty otherwise). 8 bytes a step.
    pub x_a_history: Vec<f64>,
    /// Unwrapped whirl angle of the orbit at B (rad) of every step seen at stage (2), for the
    /// whirl ratio (backup bearings on only, MODEL.md §11; empty otherwise). 8 bytes a step.
    pub whirl_history: Vec<f64>,
}

impl CaseState {
    /// Rotor centred at rest, virgin material everywhere (paper Sec. 5), coils at the bias,
    /// empty sensor filters and delay line (MODEL.md §3b). Panics on a case whose
    /// cross-feedback was not prepared ([`crate::analysis::controls::prepare`]; the backends
    /// refuse such a case with an error before this).
    pub fn new(case: &Case) -> Self {
        if let Err(e) = case.control.check_prepared() {
            panic!("{e}");
        }
        let i0 = case.ctrl.i0_a;
        CaseState {
            q: [0.0; 4],
            qd: [0.0; 4],
            z: [0.0; 4],
            s_m: [0.0; 4],
            coil: [[i0; 2]; 4],
            w: [0.0; 4],
            na: [0.0; 4],
            nb: [0.0; 4],
            xf: [0.0; 2],
            hold: [false; 4],
            delay: vec![0.0; 4 * case.chain.n_delay as usize],
            hops: 0,
            ring: [[MaterialPoint::default(); MAX_N_CELLS as usize]; 2],
            acc: RawMetrics::default(),
            x_a_history: Vec::new(),
            whirl_history: Vec::new(),
        }
    }
}

/// What one step computed at stages (2)-(4), for traces.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepTrace {
    /// Sensor displacements `[x_A, x_B, y_A, y_B]` (m).
    pub s: [f64; 4],
    /// Bearing forces `[f_Ax, f_Bx, f_Ay, f_By]` (N).
    pub f_amb: [f64; 4],
    /// Coil currents `(i_plus, i_minus)` of the loops `[x_A, x_B, y_A, y_B]` (A).
    pub coil: [[f64; 2]; 4],
    /// Operating points of the magnets `[bearing][p]` after the step's solves.
    pub point: [[MaterialPoint; 4]; 2],
    /// The controller's input of the step (m): `s`, the low-passed `s_m` or the delayed value.
    /// CPU only: the GPU trace row (`TRACE_WIDTH`) holds `s`, `f_amb` and `coil`, so the chain's
    /// input is checked on the CPU (`tests/chain_laws.rs`) and GPU = CPU through the metrics.
    pub ctrl_in: [f64; 4],
    /// The channels' integrator states at the step's start (m s; MODEL.md §3c), CPU only.
    pub w: [f64; 4],
    /// The channels whose integrator holds over the step (anti-windup, §3c), CPU only.
    pub hold: [bool; 4],
}

/// The variables the RK4 step integrates, or their rates.
#[derive(Debug, Clone, Copy)]
struct Vars {
    q: [f64; 4],
    qd: [f64; 4],
    z: [f64; 4],
    s_m: [f64; 4],
    w: [f64; 4],
    na: [f64; 4],
    nb: [f64; 4],
    xf: [f64; 2],
}

/// Derivatives of `(q, q', z, s_m)` (and of the §3c controller states) at one RK4 stage.
/// `held`: the delayed controller input, held over the step; `None`: the controller sees `s_m`
/// (or `s`) of the stage. `hold`: the channels whose integrator holds (anti-windup).
#[inline]
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn stage_rates(
    case: &Case,
    q_gen: &[f64; 4],
    (t, th): (f64, f64),
    y: &Vars,
    held: Option<&[f64; 4]>,
    hold: &[bool; 4],
) -> Vars {
    let mut f = *q_gen;
    let mut cs = (1.0, 0.0);
    if case.omega > 0.0 {
        cs = (th.cos(), th.sin());
        let f_unb = case
            .rotor
            .unbalance(t, case.omega, case.unbalance_scale, cs.0, cs.1);
        for j in 0..4 {
            f[j] += f_unb[j];
        }
    }
    if case.backup.on {
        let (f_c, _) = case.backup.forces(&case.rotor, &y.q, &y.qd, case.omega);
        let g_c = case.rotor.generalised_forces(&f_c);
        for j in 0..4 {
            f[j] += g_c[j];
        }
    }
    let qdd = case.rotor.accelerations(&f, &y.qd, case.omega);
    let s = case.rotor.sensors(&y.q);
    let sensor_on = case.chain.sensor_w_rad_s > 0.0;
    let mut out = Vars {
        q: y.qd,
        qd: qdd,
        z: [0.0; 4],
        s_m: [0.0; 4],
        w: [0.0; 4],
        na: [0.0; 4],
        nb: [0.0; 4],
        xf: [0.0; 2],
    };
    let pd = case.control.is_pd();
    let mut input = [0.0; 4];
    for j in 0..4 {
        input[j] = match held {
            Some(u) => u[j],
            None if sensor_on => y.s_m[j],
            None => s[j],
        };
        if pd {
            out.z[j] = case.ctrl.filter_rate(input[j], y.z[j]);
        }
        if sensor_on {
            out.s_m[j] = case.chain.sensor_rate(s[j], y.s_m[j]);
        }
    }
    if !pd {
        control_rates(case, cs, y, &input, hold, &mut out);
    }
    out
}

/// The rates of the controller states with an element of MODEL.md §3c on, at one RK4 stage
/// with loop inputs `input` (`s_c`) and `cs` = `(cos th, sin th)` of the stage's angle: the notch's `(a, b)` driven by
/// `e = s_c - s_hat`, the filters `z` and integrators `w` of the channels of `e` (a holding
/// integrator stays), the cross-feedback filters of the planes' tilt coordinates.
#[inline]
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn control_rates(
    case: &Case,
    cs: (f64, f64),
    y: &Vars,
    input: &[f64; 4],
    hold: &[bool; 4],
    out: &mut Vars,
) {
    let ce = &case.control;
    let notch = ce.notch_on(case.omega);
    let e = ce.loop_inputs(input, &y.na, &y.nb, cs, notch);
    if notch {
        let phi_cs = (ce.notch_phase_rad.cos(), ce.notch_phase_rad.sin());
        for j in 0..4 {
            (out.na[j], out.nb[j]) = ce.notch_rates(e[j], cs, phi_cs);
        }
    }
    let ch = ce.channels(&e);
    let integral = ce.i_gain_a_per_m_s > 0.0;
    for k in 0..4 {
        out.z[k] = case.ctrl.filter_rate(ch.c[k], y.z[k]);
        if integral && !hold[k] {
            out.w[k] = ch.c[k];
        }
    }
    if ce.cross_feedback != 0.0 {
        for p in 0..2 {
            out.xf[p] = (ch.delta[p] - y.xf[p]) / ce.cross_feedback_tau_s;
        }
    }
}

/// Advances `st` by step `n` (MODEL.md §7). Returns `false` when the case stopped at (2).
/// The solves report their work to `work` ([`crate::physics::material::NoWork`] outside
/// `bench`).
pub fn step<W: WorkCounter>(
    case: &Case,
    st: &mut CaseState,
    n: u32,
    trace: Option<&mut StepTrace>,
    work: &mut W,
) -> bool {
    // (1) hop the ring if due (relaxing the elements that leave the magnets, §12)
    if hop_due(n, case.phase.hop_r) {
        if case.losses.between_poles == BetweenPoles::Relax {
            relax_leaving(case, st, n, work);
        }
        st.hops = (st.hops + 1) % case.n_cells;
    }

    // (2) sensors, checks, displacement metrics
    let s = case.rotor.sensors(&st.q);
    if !sense(case, st, n, &s) {
        return false;
    }

    // (3) controller input (delay line), currents, amplifiers and clamps; current metrics
    let (ctrl_in, held) = controller_input(case, st, &s, n);
    let coil = coil_currents(case, st, &ctrl_in, n);

    // (4) operating-point solves and bearing forces
    let (f_amb, point) = bearing_forces(case, st, &s, &coil, n, work);
    if case.omega > 0.0 && n >= case.n_final {
        sync_accumulate(case, &mut st.acc, n, &f_amb);
    }

    // (5) generalised forces, held over the step; the step force acts at the centre of mass
    let mut q_gen = case.rotor.generalised_forces(&f_amb);
    if n >= case.n_step {
        q_gen[1] += case.force_n;
    }

    // (6) classical RK4 of (q, q', z, s_m) and the §3c controller states
    let w_start = st.w;
    rk4_step(
        case,
        st,
        &q_gen,
        if held { Some(&ctrl_in) } else { None },
        n,
    );

    if let Some(tr) = trace {
        *tr = StepTrace {
            s,
            f_amb,
            coil,
            point,
            ctrl_in,
            w: w_start,
            hold: st.hold,
        };
    }
    true
}

/// The 1x Fourier sums of the bearing forces over the final steps (MODEL.md §3c
/// `sync_force_n`): `sum f_j cos th_n`, `sum f_j sin th_n` per loop j, th_n the step's angle.
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn sync_accumulate(case: &Case, acc: &mut RawMetrics, n: u32, f_amb: &[f64; 4]) {
    let th = angle(n, case.phase.angle_w);
    let (c, s) = (th.cos(), th.sin());
    for j in 0..4 {
        acc.sync_sum[2 * j] += f_amb[j] * c;
        acc.sync_sum[2 * j + 1] += f_amb[j] * s;
    }
}

/// Stage (1) with `between_poles = "relax"` (MODEL.md §12), before the hop: each element under
/// a magnet (bearing by bearing, magnet p = 0..3), which the hop moves between the poles, is
/// taken from its committed state to `H = 0` by one solve; the solve is counted, and over the
/// final steps its trapezoid work.
fn relax_leaving<W: WorkCounter>(case: &Case, st: &mut CaseState, n: u32, work: &mut W) {
    let acc = &mut st.acc;
    for bearing in 0..2 {
        for p in 0..4u32 {
            let e = element_under(p, st.hops, case.n_cells) as usize;
            let old = st.ring[bearing][e];
            let solve = solve_operating_point_counted(
                &case.material,
                old,
                &Line::fixed_h(0.0),
                SOLVE_TOL_F64,
                work,
            );
            acc.solves += 1;
            if !solve.converged {
                acc.solve_failures += 1;
            }
            if n >= case.n_final {
                acc.final_h_dm += h_dm(old, solve.point);
            }
            st.ring[bearing][e] = solve.point;
        }
    }
}

/// Stage (2): the non-finite and touchdown checks and the displacement metrics of the sensor
/// displacements `s`. False: the case stopped here.
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn sense(case: &Case, st: &mut CaseState, n: u32, s: &[f64; 4]) -> bool {
    let acc = &mut st.acc;
    let mut finite = true;
    for j in 0..4 {
        finite = finite
            && s[j].is_finite()
            && st.qd[j].is_finite()
            && st.z[j].is_finite()
            && st.s_m[j].is_finite();
    }
    if !finite {
        acc.status = Status::NonFinite;
        return false;
    }
    acc.steps += 1;
    let orbit_a = (s[0] * s[0] + s[2] * s[2]).sqrt();
    let orbit_b = (s[1] * s[1] + s[3] * s[3]).sqrt();
    acc.peak_x_a = acc.peak_x_a.max(s[0].abs());
    acc.peak_orbit_a = acc.peak_orbit_a.max(orbit_a);
    acc.peak_orbit_b = acc.peak_orbit_b.max(orbit_b);
    if n >= case.n_final {
        acc.final_sum_x_a += s[0];
        acc.final_count += 1;
        acc.final_orbit_a = acc.final_orbit_a.max(orbit_a);
        acc.final_orbit_b = acc.final_orbit_b.max(orbit_b);
    }
    if keeps_x_a_history(case) {
        st.x_a_history.push(s[0]);
    }
    if case.backup.on {
        contact_metrics(case, acc, &mut st.whirl_history, n, s, &st.q, &st.qd);
    }
    let max_s = s[0].abs().max(s[1].abs()).max(s[2].abs()).max(s[3].abs());
    if max_s >= case.clearance_m {
        acc.status = Status::Touchdown;
        return false;
    }
    true
}

/// Stage (2), backup bearings on (MODEL.md §11): the contact of both planes at the state of
/// step `n`, the contact metrics, and the unwrapped whirl angle of the orbit at B (its
/// increment `atan2(p x s, p . s)` from the previous step's point `p`), kept per step for the
/// whirl ratio of the last 20% of the steps run.
fn contact_metrics(
    case: &Case,
    acc: &mut RawMetrics,
    whirl_history: &mut Vec<f64>,
    n: u32,
    s: &[f64; 4],
    q: &[f64; 4],
    qd: &[f64; 4],
) {
    let (_, c) = case.backup.forces(&case.rotor, q, qd, case.omega);
    let touching = c[0].penetration_m > 0.0 || c[1].penetration_m > 0.0;
    if touching {
        acc.contact_steps += 1;
        if n >= case.n_final {
            acc.final_contact_steps += 1;
        }
    }
    for p in &c {
        acc.peak_contact_force = acc.peak_contact_force.max(p.normal_n);
        acc.max_penetration = acc.max_penetration.max(p.penetration_m);
        acc.sum_contact_normal += p.normal_n;
    }
    let (px, py) = (acc.whirl_prev[0], acc.whirl_prev[1]);
    acc.whirl_angle += (px * s[3] - py * s[1]).atan2(px * s[1] + py * s[3]);
    acc.whirl_prev = [s[1], s[3]];
    whirl_history.push(acc.whirl_angle);
}

/// Stage (3), first part: what the controller sees at step `n` (MODEL.md §3b): `s`, or the
/// low-passed `s_m`, delayed by `n_d` steps through the delay line (slot `n mod n_d` is read,
/// then written). Returns the input and whether it is held over the step (a delay).
fn controller_input(case: &Case, st: &mut CaseState, s: &[f64; 4], n: u32) -> ([f64; 4], bool) {
    let y = if case.chain.sensor_w_rad_s > 0.0 {
        st.s_m
    } else {
        *s
    };
    let n_d = case.chain.n_delay;
    if n_d == 0 {
        return (y, false);
    }
    let slot = 4 * (n % n_d) as usize;
    let mut u = [0.0; 4];
    u.copy_from_slice(&st.delay[slot..slot + 4]);
    st.delay[slot..slot + 4].copy_from_slice(&y);
    (u, true)
}

/// Stage (3): controller currents and clamps (§3) (the `saturated` flag counts the clamped
/// commands), then the amplifiers (lag, slew limit, clamp; §3b) when they are not ideal; the
/// current metrics of the actual coil currents.
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn coil_currents(case: &Case, st: &mut CaseState, ctrl_in: &[f64; 4], n: u32) -> [[f64; 2]; 4] {
    let amp_on = case.chain.amp_on();
    let i_sat = case.ctrl.i_sat_a;
    let mut coil = [[0.0f64; 2]; 4];
    let mut saturated = false;
    let mut clamped = false;
    let mut slew_limited = false;
    let mut coil_sq = 0.0;
    let elements = if case.control.is_pd() {
        None
    } else {
        Some(control_currents(case, st, ctrl_in, n))
    };
    let acc = &mut st.acc;
    for j in 0..4 {
        let i_c = match elements {
            None => case.ctrl.control_current(ctrl_in[j], st.z[j]),
            Some(i) => i[j],
        };
        let (mut i_plus, mut i_minus) = case.ctrl.coil_currents(i_c);
        if n >= case.n_fail {
            // failure scenario (MODEL.md §11): the power is lost, every command is 0
            (i_plus, i_minus) = (0.0, 0.0);
        }
        clamped = clamped || i_plus >= i_sat || i_minus >= i_sat;
        if amp_on {
            let (a, limited_plus) = case.chain.amp_update(i_plus, st.coil[j][0], i_sat);
            let (b, limited_minus) = case.chain.amp_update(i_minus, st.coil[j][1], i_sat);
            (i_plus, i_minus) = (a, b);
            slew_limited = slew_limited || limited_plus || limited_minus;
        }
        st.coil[j] = [i_plus, i_minus];
        coil[j] = [i_plus, i_minus];
        acc.max_current = acc.max_current.max(i_plus).max(i_minus);
        saturated = saturated || i_plus >= i_sat || i_minus >= i_sat;
        let i_ctrl = 0.5 * (i_plus - i_minus);
        acc.sum_ctrl_sq += i_ctrl * i_ctrl;
        coil_sq += i_plus * i_plus + i_minus * i_minus;
    }
    acc.current_steps += 1;
    if n >= case.n_final {
        acc.final_coil_sq += coil_sq;
    }
    if saturated {
        acc.saturated_steps += 1;
    }
    if clamped {
        acc.clamp_steps += 1;
    }
    if slew_limited {
        acc.slew_limited_steps += 1;
    }
    // Fig. 13: the x_A coils (+, -)
    for side in 0..2 {
        acc.fig13_peak_current[side] = acc.fig13_peak_current[side].max(coil[0][side]);
        if n >= case.n_final {
            acc.fig13_sum_current[side] += coil[0][side];
        }
    }
    coil
}

/// Stage (3) with an element of MODEL.md §3c on: the loops' control currents `i_c` from the
/// loop inputs `ctrl_in` (`s_c`) at the step's angle, and per channel whether its integrator
/// holds over this step (conditional integration: a coil of the channel's loop, or of its
/// plane for a mode, commanded to i_sat while the channel's input and current have opposite
/// signs).
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn control_currents(case: &Case, st: &mut CaseState, ctrl_in: &[f64; 4], n: u32) -> [f64; 4] {
    let (ce, pd) = (&case.control, &case.ctrl);
    let notch = ce.notch_on(case.omega);
    let cs = if notch {
        let th = angle(n, case.phase.angle_w);
        (th.cos(), th.sin())
    } else {
        (1.0, 0.0)
    };
    let e = ce.loop_inputs(ctrl_in, &st.na, &st.nb, cs, notch);
    let ch = ce.channels(&e);
    let integral = ce.i_gain_a_per_m_s > 0.0;
    let mut i_k = [0.0f64; 4];
    for k in 0..4 {
        let (p, d) = match ce.tilt {
            Some(t) if k % 2 == 1 => (t.p_a_per_m, t.d_as_per_m),
            _ => (pd.p_a_per_m, pd.d_as_per_m),
        };
        let mut i = p * ch.c[k] + d * (ch.c[k] - st.z[k]) / pd.tau_d_s;
        if integral {
            i += ce.i_gain_a_per_m_s * st.w[k];
        }
        i_k[k] = -i;
    }
    // the cross-feedback: i_delta,x += g delta_dot_y, i_delta,y -= g delta_dot_x
    let mut cross = [0.0f64; 2];
    if ce.cross_feedback != 0.0 {
        let g = ce.cross_gain(case.omega, case.rotor.ip_kgm2, case.rotor.b_m);
        let tau = ce.cross_feedback_tau_s;
        let dd = [
            (ch.delta[0] - st.xf[0]) / tau,
            (ch.delta[1] - st.xf[1]) / tau,
        ];
        cross = [g * dd[1], -g * dd[0]];
    }
    let mut i_c = [0.0f64; 4];
    for p in 0..2 {
        let (a, b) = (2 * p, 2 * p + 1);
        if ce.tilt.is_some() {
            i_k[b] += cross[p];
            (i_c[a], i_c[b]) = (i_k[a] - i_k[b], i_k[a] + i_k[b]);
        } else {
            (i_c[a], i_c[b]) = (i_k[a] - cross[p], i_k[b] + cross[p]);
            (i_k[a], i_k[b]) = (i_c[a], i_c[b]);
        }
    }
    if integral {
        let clamped = |i: f64| pd.i0_a + i.abs() >= pd.i_sat_a;
        for k in 0..4 {
            let sat = if ce.tilt.is_some() {
                clamped(i_c[k & !1]) || clamped(i_c[k | 1])
            } else {
                clamped(i_c[k])
            };
            st.hold[k] = ce.anti_windup && sat && ch.c[k] * i_k[k] < 0.0;
        }
    }
    i_c
}

/// Stage (4): operating-point solves and bearing forces. Loop j = 2 axis + bearing; the +
/// magnet of axis `axis` is p = axis (+x, +y), the - magnet p = axis + 2 (-x, -y).
fn bearing_forces<W: WorkCounter>(
    case: &Case,
    st: &mut CaseState,
    s: &[f64; 4],
    coil: &[[f64; 2]; 4],
    n: u32,
    work: &mut W,
) -> ([f64; 4], [[MaterialPoint; 4]; 2]) {
    let acc = &mut st.acc;
    let is_final = n >= case.n_final;
    let mut f_amb = [0.0f64; 4];
    let mut point = [[MaterialPoint::default(); 4]; 2];
    for j in 0..4 {
        let (axis, bearing) = (j as u32 / 2, j % 2);
        let mut f_axis = 0.0;
        for side in 0..2u32 {
            let p = axis + 2 * side;
            let sign = if side == 0 { 1.0 } else { -1.0 };
            let g = case.magnet.g0_m - sign * s[j];
            let line = case.magnet.load_line(g, coil[j][side as usize]);
            let e = element_under(p, st.hops, case.n_cells) as usize;
            let solve = solve_operating_point_counted(
                &case.material,
                st.ring[bearing][e],
                &line,
                SOLVE_TOL_F64,
                work,
            );
            if is_final {
                acc.final_h_dm += h_dm(st.ring[bearing][e], solve.point);
            }
            st.ring[bearing][e] = solve.point;
            point[bearing][p as usize] = solve.point;
            acc.solves += 1;
            if !solve.converged {
                acc.solve_failures += 1;
            }
            let f_e = case.magnet.force(solve.point.b());
            if j == 0 && is_final {
                acc.fig13_sum_force[side as usize] += f_e;
            }
            f_axis += sign * f_e;
        }
        f_amb[j] = f_axis;
    }
    // MODEL.md §12: bearing B's force across its displacement
    if is_final {
        acc.final_cross_force += tangential(s[1], s[3], f_amb[1], f_amb[3]);
    }
    (f_amb, point)
}

/// Stage (6): one classical RK4 step of `(q, q', z, s_m)`.
fn rk4_step(case: &Case, st: &mut CaseState, q_gen: &[f64; 4], held: Option<&[f64; 4]>, n: u32) {
    let dt = case.dt_s;
    let t = n as f64 * dt;
    let th = angle(n, case.phase.angle_w);
    let y = Vars {
        q: st.q,
        qd: st.qd,
        z: st.z,
        s_m: st.s_m,
        w: st.w,
        na: st.na,
        nb: st.nb,
        xf: st.xf,
    };
    let ctl = !case.control.is_pd();
    let hold = st.hold;
    let k1 = stage_rates(case, q_gen, (t, th), &y, held, &hold);
    let th_half = th + 0.5 * case.omega * dt;
    let k2 = stage_rates(
        case,
        q_gen,
        (t + 0.5 * dt, th_half),
        &vars_axpy(&y, 0.5 * dt, &k1, ctl),
        held,
        &hold,
    );
    let k3 = stage_rates(
        case,
        q_gen,
        (t + 0.5 * dt, th_half),
        &vars_axpy(&y, 0.5 * dt, &k2, ctl),
        held,
        &hold,
    );
    let th_full = th + case.omega * dt;
    let k4 = stage_rates(
        case,
        q_gen,
        (t + dt, th_full),
        &vars_axpy(&y, dt, &k3, ctl),
        held,
        &hold,
    );
    st.q = rk4_combine(&y.q, dt, &k1.q, &k2.q, &k3.q, &k4.q);
    st.qd = rk4_combine(&y.qd, dt, &k1.qd, &k2.qd, &k3.qd, &k4.qd);
    st.z = rk4_combine(&y.z, dt, &k1.z, &k2.z, &k3.z, &k4.z);
    if case.chain.sensor_w_rad_s > 0.0 {
        st.s_m = rk4_combine(&y.s_m, dt, &k1.s_m, &k2.s_m, &k3.s_m, &k4.s_m);
    }
    if ctl {
        st.w = rk4_combine(&y.w, dt, &k1.w, &k2.w, &k3.w, &k4.w);
        st.na = rk4_combine(&y.na, dt, &k1.na, &k2.na, &k3.na, &k4.na);
        st.nb = rk4_combine(&y.nb, dt, &k1.nb, &k2.nb, &k3.nb, &k4.nb);
        st.xf = rk4_combine(&y.xf, dt, &k1.xf, &k2.xf, &k3.xf, &k4.xf);
    }
}

/// `y + a k`; the §3c controller states only when `ctl` (an element is on).
#[inline]
fn vars_axpy(y: &Vars, a: f64, k: &Vars, ctl: bool) -> Vars {
    let mut out = Vars {
        q: axpy(&y.q, a, &k.q),
        qd: axpy(&y.qd, a, &k.qd),
        z: axpy(&y.z, a, &k.z),
        s_m: axpy(&y.s_m, a, &k.s_m),
        w: y.w,
        na: y.na,
        nb: y.nb,
        xf: y.xf,
    };
    if ctl {
        out.w = axpy(&y.w, a, &k.w);
        out.na = axpy(&y.na, a, &k.na);
        out.nb = axpy(&y.nb, a, &k.nb);
        out.xf = axpy(&y.xf, a, &k.xf);
    }
    out
}

#[inline]
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn axpy<const N: usize>(y: &[f64; N], a: f64, x: &[f64; N]) -> [f64; N] {
    let mut out = [0.0; N];
    for j in 0..N {
        out[j] = y[j] + a * x[j];
    }
    out
}

#[inline]
// Index loops over the four loops' parallel arrays read line by line against the WGSL twin.
#[allow(clippy::needless_range_loop)]
fn rk4_combine<const N: usize>(
    y: &[f64; N],
    dt: f64,
    k1: &[f64; N],
    k2: &[f64; N],
    k3: &[f64; N],
    k4: &[f64; N],
) -> [f64; N] {
    let mut out = [0.0; N];
    for j in 0..N {
        out[j] = y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    out
}

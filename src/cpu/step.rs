//! One time step of one case, in f64: the CPU twin of `shaders/step.wgsl` (same names, same
//! order of operations; read them side by side).
//!
//! Step n, always in this order (MODEL.md §7):
//! 1. hop the ring if due (§6);
//! 2. sensor displacements `s_n = B_T^T q`; non-finite and touchdown checks; accumulate
//!    displacement metrics (a touchdown step included); keep `x_A` in the case's history
//!    (step scenario: the settling time is found from it when the case ends, see
//!    [`crate::metrics`]);
//! 3. controller currents and amplifier clamps (§3); accumulate current metrics;
//! 4. the 8 operating-point solves and bearing forces (§4-5), committing each magnet's
//!    ring element;
//! 5. generalised forces `B_T f_AMB` plus the step force, both held over the step;
//! 6. one classical RK4 step of `(q, q', z)`, with `f_unb` and its ramp at the stage times
//!    (`t_n`, `t_n + dt/2`, `t_n + dt`) and `s = B_T^T q` at each stage.

use crate::case::{Case, MAX_N_CELLS};
use crate::metrics::{RawMetrics, Status, keeps_x_a_history};
use crate::physics::material::{
    MaterialPoint, SOLVE_TOL_F64, WorkCounter, solve_operating_point_counted,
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
    /// Ring hops so far, mod n_cells.
    pub hops: u32,
    /// Material elements of the rings under bearings A and B (only `n_cells` of each used).
    pub ring: [[MaterialPoint; MAX_N_CELLS as usize]; 2],
    /// Metric accumulators.
    pub acc: RawMetrics,
    /// `x_A` (m) of every step seen at stage (2), for the settling time (step scenario only,
    /// see [`keeps_x_a_history`]; empty otherwise). 8 bytes a step.
    pub x_a_history: Vec<f64>,
}

impl Default for CaseState {
    /// Rotor centred at rest, virgin material everywhere (paper Sec. 5).
    fn default() -> Self {
        CaseState {
            q: [0.0; 4],
            qd: [0.0; 4],
            z: [0.0; 4],
            hops: 0,
            ring: [[MaterialPoint::default(); MAX_N_CELLS as usize]; 2],
            acc: RawMetrics::default(),
            x_a_history: Vec::new(),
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
}

/// Derivatives of `(q, q', z)` at one RK4 stage.
#[inline]
fn stage_rates(
    case: &Case,
    q_gen: &[f64; 4],
    t: f64,
    th: f64,
    q: &[f64; 4],
    qd: &[f64; 4],
    z: &[f64; 4],
) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let mut f = *q_gen;
    if case.omega > 0.0 {
        let f_unb = case
            .rotor
            .unbalance(t, case.omega, case.unbalance_scale, th.cos(), th.sin());
        for j in 0..4 {
            f[j] += f_unb[j];
        }
    }
    let qdd = case.rotor.accelerations(&f, qd, case.omega);
    let s = case.rotor.sensors(q);
    let mut zd = [0.0; 4];
    for j in 0..4 {
        zd[j] = case.ctrl.filter_rate(s[j], z[j]);
    }
    (*qd, qdd, zd)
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
    // (1) hop the ring if due
    if hop_due(n, case.phase.hop_r) {
        st.hops = (st.hops + 1) % case.n_cells;
    }

    // (2) sensors, checks, displacement metrics
    let s = case.rotor.sensors(&st.q);
    let acc = &mut st.acc;
    let mut finite = true;
    for j in 0..4 {
        finite = finite && s[j].is_finite() && st.qd[j].is_finite() && st.z[j].is_finite();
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
    let max_s = s[0].abs().max(s[1].abs()).max(s[2].abs()).max(s[3].abs());
    if max_s >= case.clearance_m {
        acc.status = Status::Touchdown;
        return false;
    }

    // (3) controller currents and clamps; current metrics
    let mut coil = [[0.0f64; 2]; 4];
    let mut saturated = false;
    for j in 0..4 {
        let i_c = case.ctrl.control_current(s[j], st.z[j]);
        let (i_plus, i_minus) = case.ctrl.coil_currents(i_c);
        coil[j] = [i_plus, i_minus];
        acc.max_current = acc.max_current.max(i_plus).max(i_minus);
        saturated = saturated || i_plus >= case.ctrl.i_sat_a || i_minus >= case.ctrl.i_sat_a;
        let i_ctrl = 0.5 * (i_plus - i_minus);
        acc.sum_ctrl_sq += i_ctrl * i_ctrl;
    }
    acc.current_steps += 1;
    if saturated {
        acc.saturated_steps += 1;
    }
    // Fig. 13: the x_A coils (+, -)
    for side in 0..2 {
        acc.fig13_peak_current[side] = acc.fig13_peak_current[side].max(coil[0][side]);
        if n >= case.n_final {
            acc.fig13_sum_current[side] += coil[0][side];
        }
    }

    // (4) operating-point solves and bearing forces. Loop j = 2 axis + bearing; the + magnet of
    // axis `axis` is p = axis (+x, +y), the - magnet p = axis + 2 (-x, -y).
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
            st.ring[bearing][e] = solve.point;
            point[bearing][p as usize] = solve.point;
            acc.solves += 1;
            if !solve.converged {
                acc.solve_failures += 1;
            }
            let f_e = case.magnet.force(solve.point.b());
            if j == 0 && n >= case.n_final {
                acc.fig13_sum_force[side as usize] += f_e;
            }
            f_axis += sign * f_e;
        }
        f_amb[j] = f_axis;
    }

    // (5) generalised forces, held over the step; the step force acts at the centre of mass
    let mut q_gen = case.rotor.generalised_forces(&f_amb);
    if n >= case.n_step {
        q_gen[1] += case.force_n;
    }

    // (6) classical RK4 of (q, q', z)
    let dt = case.dt_s;
    let t = n as f64 * dt;
    let th = angle(n, case.phase.angle_w);
    let (q, qd, z) = (st.q, st.qd, st.z);
    let (k1q, k1v, k1z) = stage_rates(case, &q_gen, t, th, &q, &qd, &z);
    let (q2, v2, z2) = (
        axpy(&q, 0.5 * dt, &k1q),
        axpy(&qd, 0.5 * dt, &k1v),
        axpy(&z, 0.5 * dt, &k1z),
    );
    let th_half = th + 0.5 * case.omega * dt;
    let (k2q, k2v, k2z) = stage_rates(case, &q_gen, t + 0.5 * dt, th_half, &q2, &v2, &z2);
    let (q3, v3, z3) = (
        axpy(&q, 0.5 * dt, &k2q),
        axpy(&qd, 0.5 * dt, &k2v),
        axpy(&z, 0.5 * dt, &k2z),
    );
    let (k3q, k3v, k3z) = stage_rates(case, &q_gen, t + 0.5 * dt, th_half, &q3, &v3, &z3);
    let (q4, v4, z4) = (axpy(&q, dt, &k3q), axpy(&qd, dt, &k3v), axpy(&z, dt, &k3z));
    let th_full = th + case.omega * dt;
    let (k4q, k4v, k4z) = stage_rates(case, &q_gen, t + dt, th_full, &q4, &v4, &z4);
    st.q = rk4_combine(&q, dt, &k1q, &k2q, &k3q, &k4q);
    st.qd = rk4_combine(&qd, dt, &k1v, &k2v, &k3v, &k4v);
    st.z = rk4_combine(&z, dt, &k1z, &k2z, &k3z, &k4z);

    if let Some(tr) = trace {
        *tr = StepTrace {
            s,
            f_amb,
            coil,
            point,
        };
    }
    true
}

#[inline]
fn axpy(y: &[f64; 4], a: f64, x: &[f64; 4]) -> [f64; 4] {
    [
        y[0] + a * x[0],
        y[1] + a * x[1],
        y[2] + a * x[2],
        y[3] + a * x[3],
    ]
}

#[inline]
fn rk4_combine(
    y: &[f64; 4],
    dt: f64,
    k1: &[f64; 4],
    k2: &[f64; 4],
    k3: &[f64; 4],
    k4: &[f64; 4],
) -> [f64; 4] {
    let mut out = [0.0; 4];
    for j in 0..4 {
        out[j] = y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    out
}

// The ensemble kernel: one invocation = one case, advanced by up to `k_steps` steps per
// dispatch. CPU twin: `src/cpu/step.rs` (`step`, `sense`, `controller_input`, `coil_currents`,
// `bearing_forces`, `rk4_step`, `stage_rates`, `contact_metrics`), `src/physics/chain.rs`
// (`sensor_rate`, `amp_update`) and `src/physics/backup.rs` (`plane_force`), same names, same order: (1) hop (with between_poles = "relax",
// `relax_leaving` first), (2) sensors/checks/displacement metrics, (3) controller input (delay
// line), currents, amplifiers/current metrics, (4) operating-point solves and forces (and the
// loss sums of MODEL.md §12 over the final steps), (5) generalised forces, (6) RK4 of
// (q, q', z, s_m) (MODEL.md §3b, §7) with the backup contact forces at every stage (§11,
// only when `c.backup` is 1: off, the contact is skipped).
// A chain element that is off is skipped, so the ideal chain's arithmetic is §3's. The
// controller elements of §3c (`control_currents`, `control_rates`; CPU twins in
// src/cpu/step.rs and src/physics/control.rs) run only when `c.control` has CTRL_ON.
// `settle_cases` then finds each step-scenario case's settling step in its x_A history.
// `running` counts the cases still running after a slice (the host clears it before the last
// slice of a submission and stops dispatching once it reads 0). `cut` counts the invocations
// that an adapter's loop limit cut short (the host clears it at each saved state and reruns
// the slices since then with fewer steps when it reads more than 0; src/gpu/ensemble.rs).

@group(0) @binding(0) var<storage, read> cases: array<GpuCase>;
@group(0) @binding(1) var<storage, read_write> states: array<GpuState>;
@group(0) @binding(2) var<storage, read_write> ring: array<vec2<real>>;
@group(0) @binding(3) var<storage, read_write> trace: array<real>;
@group(0) @binding(4) var<uniform> dispatch: GpuDispatch;
@group(0) @binding(5) var<storage, read_write> history: array<real>;
@group(0) @binding(6) var<storage, read_write> delay: array<real>;
@group(0) @binding(7) var<storage, read_write> running: atomic<u32>;
@group(0) @binding(8) var<storage, read_write> cut: atomic<u32>;

fn hop_due(n: u32, hop_r: u32) -> bool {
    return n >= 1u && n * hop_r < (n - 1u) * hop_r;
}

fn element_under(p: u32, hops: u32, n_cells: u32) -> u32 {
    return (p * (n_cells / 4u) + n_cells - hops % n_cells) % n_cells;
}

// MODEL.md §12: the trapezoid (H_old + H_new)/2 (M_new - M_old) of one element's move from
// `p_old` to `p_new` (x = H, y = M). CPU twin: `h_dm` in crates/model/src/physics/losses.rs.
fn h_dm(p_old: vec2<real>, p_new: vec2<real>) -> real {
    return 0.5 * (p_old.x + p_new.x) * (p_new.y - p_old.y);
}

// The component of the force (fx, fy) along (-y, x)/r at the displacement (x, y); 0 at r = 0.
// CPU twin: `tangential` in crates/model/src/physics/losses.rs.
fn tangential(x: real, y: real, fx: real, fy: real) -> real {
    let r = sqrt(x * x + y * y);
    if r > 0.0 {
        return (x * fy - y * fx) / r;
    }
    return 0.0;
}

fn sensors(c: GpuCase, q: array<real, 4>) -> array<real, 4> {
    return array<real, 4>(q[1] + c.a_m * q[0], q[1] + c.b_m * q[0], q[3] + c.a_m * q[2], q[3] + c.b_m * q[2]);
}

fn is_finite(x: real) -> bool {
    // NaN fails both comparisons; Inf fails the magnitude test
    return x == x && abs(x) <= MAX_REAL;
}

// The variables the RK4 step integrates, or their rates.
struct Vars {
    q: array<real, 4>,
    qd: array<real, 4>,
    z: array<real, 4>,
    s_m: array<real, 4>,
    w: array<real, 4>,
    na: array<real, 4>,
    nb: array<real, 4>,
    xf: array<real, 2>,
}

// The controller's channel inputs (MODEL.md §3c): the loops' e, or with modal gains the
// modes [sigma_x, delta_x, sigma_y, delta_y]; the planes' tilt coordinates.
struct Channels {
    c: array<real, 4>,
    delta: array<real, 2>,
}

// e = s_c - (a cos th + b sin th) with the notch acting, else s_c.
fn loop_inputs(c: GpuCase, s_c: array<real, 4>, na: array<real, 4>, nb: array<real, 4>, cs: vec2<real>) -> array<real, 4> {
    if (c.control & CTRL_NOTCH) == 0u {
        return s_c;
    }
    var e: array<real, 4>;
    for (var j = 0u; j < 4u; j++) {
        e[j] = s_c[j] - (na[j] * cs.x + nb[j] * cs.y);
    }
    return e;
}

// [a', b'] = 2 epsilon R(phi) [e cos th, e sin th] of one loop.
fn notch_rates(c: GpuCase, e: real, cs: vec2<real>) -> vec2<real> {
    let k = 2.0 * c.notch_gain;
    let u = e * cs.x;
    let v = e * cs.y;
    return vec2<real>(k * (c.notch_cos * u - c.notch_sin * v), k * (c.notch_sin * u + c.notch_cos * v));
}

fn channels(c: GpuCase, e: array<real, 4>) -> Channels {
    var delta = array<real, 2>(0.0, 0.0);
    if (c.control & (CTRL_CROSS | CTRL_TILT)) != 0u {
        delta = array<real, 2>(0.5 * (e[1] - e[0]), 0.5 * (e[3] - e[2]));
    }
    var ch = e;
    if (c.control & CTRL_TILT) != 0u {
        ch = array<real, 4>(0.5 * (e[0] + e[1]), delta[0], 0.5 * (e[2] + e[3]), delta[1]);
    }
    return Channels(ch, delta);
}

// The rates of the §3c controller states at one RK4 stage (CPU twin `control_rates`).
fn control_rates(c: GpuCase, cs: vec2<real>, y: Vars, input: array<real, 4>, hold: u32, out: ptr<function, Vars>) {
    let notch = (c.control & CTRL_NOTCH) != 0u;
    let e = loop_inputs(c, input, y.na, y.nb, cs);
    if notch {
        for (var j = 0u; j < 4u; j++) {
            let r = notch_rates(c, e[j], cs);
            (*out).na[j] = r.x;
            (*out).nb[j] = r.y;
        }
    }
    let ch = channels(c, e);
    let integral = (c.control & CTRL_INTEGRAL) != 0u;
    for (var k = 0u; k < 4u; k++) {
        (*out).z[k] = (ch.c[k] - y.z[k]) / c.tau_d_s;
        if integral && (hold & (1u << k)) == 0u {
            (*out).w[k] = ch.c[k];
        }
    }
    if (c.control & CTRL_CROSS) != 0u {
        (*out).xf[0] = (ch.delta[0] - y.xf[0]) / c.cross_tau_s;
        (*out).xf[1] = (ch.delta[1] - y.xf[1]) / c.cross_tau_s;
    }
}

// Sensor low-pass rate s_m' = w_s (s - s_m) (MODEL.md §3b).
fn sensor_rate(c: GpuCase, s: real, s_m: real) -> real {
    return c.sensor_w_rad_s * (s - s_m);
}

struct Amp {
    i: real,
    limited: bool,
}

// One step of a coil current from i_old towards the clamped command i_cmd: amplifier lag,
// slew limit, clamp to [0, i_sat], in that order (MODEL.md §3b). Only when an amplifier
// element is on.
fn amp_update(c: GpuCase, i_cmd: real, i_old: real, i_sat: real) -> Amp {
    var i = i_cmd;
    if c.amp_w_rad_s > 0.0 {
        i = i_cmd + (i_old - i_cmd) * c.amp_decay;
    }
    var limited = false;
    if c.slew_max_a > 0.0 {
        if i - i_old > c.slew_max_a {
            i = i_old + c.slew_max_a;
            limited = true;
        } else if i - i_old < -c.slew_max_a {
            i = i_old - c.slew_max_a;
            limited = true;
        }
    }
    return Amp(clamp(i, 0.0, i_sat), limited);
}

fn amp_on(c: GpuCase) -> bool {
    return c.amp_w_rad_s > 0.0 || c.slew_max_a > 0.0;
}

// The contact of one backup plane (MODEL.md §11): penetration d = r - c_b, normal force F_n,
// friction force along t, all 0 without contact. CPU twin: `Contact` in
// crates/model/src/physics/backup.rs.
struct Contact {
    penetration: real,
    normal: real,
    fx: real,
    fy: real,
}

// The force on the rotor in one plane at displacement (x, y), rates (xd, yd) (CPU twin
// `Backup::plane_force`): F_n = max(0, k_b d + c_k d'), v_s = (x y' - y x')/r -+ Omega R_b,
// F_t = -mu F_n tanh(v_s / v_reg), f = -F_n n + F_t t.
fn plane_force(c: GpuCase, x: real, y: real, xd: real, yd: real) -> Contact {
    let r = sqrt(x * x + y * y);
    let d = r - c.bk_clearance_m;
    if d <= 0.0 {
        return Contact(0.0, 0.0, 0.0, 0.0);
    }
    let nx = x / r;
    let ny = y / r;
    let d_rate = nx * xd + ny * yd;
    let f_n = max(c.bk_stiffness * d + c.bk_damping * d_rate, 0.0);
    let v_s = nx * yd - ny * xd + c.bk_spin_sign * c.omega * c.bk_radius_m;
    let f_t = -c.bk_mu * f_n * tanh_real(v_s / BACKUP_V_REG);
    // t = (-ny, nx)
    return Contact(d, f_n, -f_n * nx - f_t * ny, -f_n * ny + f_t * nx);
}

// The contacts [A, B] of both planes at state (q, qd) (CPU twin `Backup::forces`).
fn contacts(c: GpuCase, q: array<real, 4>, qd: array<real, 4>) -> array<Contact, 2> {
    let s = sensors(c, q);
    let sd = sensors(c, qd);
    return array<Contact, 2>(plane_force(c, s[0], s[2], sd[0], sd[2]), plane_force(c, s[1], s[3], sd[1], sd[3]));
}

// Derivatives of (q, q', z, s_m) at one RK4 stage. `held`: the controller input `u` is the
// delayed one, held over the step; else the controller sees s_m (or s) of the stage.
fn stage_rates(c: GpuCase, q_gen: array<real, 4>, t: real, th: real, y: Vars, held: bool, u: array<real, 4>, hold: u32) -> Vars {
    var f = q_gen;
    var cs = vec2<real>(1.0, 0.0);
    if c.omega > 0.0 {
        let g = min(t / UNBALANCE_RAMP_S, 1.0) * c.unbalance_scale * c.omega * c.omega;
        cs = cos_sin_real(th);
        f[0] += g * c.u_c_kgm2 * cs.x;
        f[1] += g * c.m_eps_kgm * cs.x;
        f[2] += g * c.u_c_kgm2 * cs.y;
        f[3] += g * c.m_eps_kgm * cs.y;
    }
    if c.backup != 0u {
        // the backup contact forces of (q, q') of the stage, B_T f_c (MODEL.md §11)
        let k = contacts(c, y.q, y.qd);
        f[0] += c.a_m * k[0].fx + c.b_m * k[1].fx;
        f[1] += k[0].fx + k[1].fx;
        f[2] += c.a_m * k[0].fy + c.b_m * k[1].fy;
        f[3] += k[0].fy + k[1].fy;
    }
    let qd = y.qd;
    var qdd: array<real, 4>;
    qdd[0] = (f[0] - c.omega * c.ip_kgm2 * qd[2]) / c.it_kgm2;
    qdd[1] = f[1] / c.m_kg;
    qdd[2] = (f[2] + c.omega * c.ip_kgm2 * qd[0]) / c.it_kgm2;
    qdd[3] = f[3] / c.m_kg;
    let s = sensors(c, y.q);
    let sensor_on = c.sensor_w_rad_s > 0.0;
    let zero4 = array<real, 4>(0.0, 0.0, 0.0, 0.0);
    var out = Vars(qd, qdd, zero4, zero4, zero4, zero4, zero4, array<real, 2>(0.0, 0.0));
    let pd = c.control == 0u;
    var input: array<real, 4>;
    for (var j = 0u; j < 4u; j++) {
        input[j] = s[j];
        if held {
            input[j] = u[j];
        } else if sensor_on {
            input[j] = y.s_m[j];
        }
        if pd {
            out.z[j] = (input[j] - y.z[j]) / c.tau_d_s;
        }
        if sensor_on {
            out.s_m[j] = sensor_rate(c, s[j], y.s_m[j]);
        }
    }
    if !pd {
        control_rates(c, cs, y, input, hold, &out);
    }
    return out;
}

fn axpy(y: array<real, 4>, a: real, x: array<real, 4>) -> array<real, 4> {
    return array<real, 4>(y[0] + a * x[0], y[1] + a * x[1], y[2] + a * x[2], y[3] + a * x[3]);
}

fn vars_axpy(y: Vars, a: real, k: Vars, ctl: bool) -> Vars {
    var out = Vars(axpy(y.q, a, k.q), axpy(y.qd, a, k.qd), axpy(y.z, a, k.z), axpy(y.s_m, a, k.s_m), y.w, y.na, y.nb, y.xf);
    if ctl {
        out.w = axpy(y.w, a, k.w);
        out.na = axpy(y.na, a, k.na);
        out.nb = axpy(y.nb, a, k.nb);
        out.xf = array<real, 2>(y.xf[0] + a * k.xf[0], y.xf[1] + a * k.xf[1]);
    }
    return out;
}

fn rk4_combine(y: array<real, 4>, dt: real, k1: array<real, 4>, k2: array<real, 4>, k3: array<real, 4>, k4: array<real, 4>) -> array<real, 4> {
    var out: array<real, 4>;
    for (var j = 0u; j < 4u; j++) {
        out[j] = y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    return out;
}

// Advances the case by step n. Returns false when it stopped at (2).
fn step(c: GpuCase, st: ptr<function, GpuState>, n: u32) -> bool {
    // (1) hop the ring if due (relaxing the elements that leave the magnets, §12)
    if hop_due(n, c.hop_r) {
        if c.between_poles == 1u {
            relax_leaving(c, st, n);
        }
        (*st).hops = ((*st).hops + 1u) % c.n_cells;
    }

    // (2) sensors, checks, displacement metrics
    let s = sensors(c, (*st).q);
    if !sense(c, st, n, s) {
        return false;
    }

    // (3) controller input (delay line), currents, amplifiers and clamps; current metrics
    let ctrl = controller_input(c, st, s, n);
    let coil = coil_currents(c, st, ctrl.u, n);

    // (4) operating-point solves and bearing forces
    let f_amb = bearing_forces(c, st, s, coil, n);
    if c.omega > 0.0 && n >= c.n_final {
        sync_accumulate(c, st, n, f_amb);
    }

    // (5) generalised forces B_T f_AMB, held over the step; the step force at the centre of mass
    var q_gen = array<real, 4>(c.a_m * f_amb[0] + c.b_m * f_amb[1], f_amb[0] + f_amb[1], c.a_m * f_amb[2] + c.b_m * f_amb[3], f_amb[2] + f_amb[3]);
    if n >= c.n_step {
        q_gen[1] += c.force_n;
    }

    // (6) classical RK4 of (q, q', z, s_m)
    rk4_step(c, st, q_gen, ctrl.held, ctrl.u, n);

    if c.trace_every > 0u && n % c.trace_every == 0u {
        let row = c.trace_offset + (n / c.trace_every) * TRACE_WIDTH;
        for (var j = 0u; j < 4u; j++) {
            trace[row + j] = s[j];
            trace[row + 4u + j] = f_amb[j];
            trace[row + 8u + 2u * j] = coil[j].x;
            trace[row + 9u + 2u * j] = coil[j].y;
        }
    }
    return true;
}

// The 1x Fourier sums of the bearing forces over the final steps (MODEL.md §3c sync_force_n).
fn sync_accumulate(c: GpuCase, st: ptr<function, GpuState>, n: u32, f_amb: array<real, 4>) {
    let th = 2.0 * PI * real(n * c.angle_w) / 4294967296.0;
    let cs = cos_sin_real(th);
    for (var j = 0u; j < 4u; j++) {
        (*st).sync_sum[2u * j] += f_amb[j] * cs.x;
        (*st).sync_sum[2u * j + 1u] += f_amb[j] * cs.y;
    }
}

// Stage (1) with between_poles = "relax" (MODEL.md §12), before the hop: each element under a
// magnet (bearing by bearing, magnet p = 0..3), which the hop moves between the poles, is
// taken from its committed state to H = 0 by one solve; the solve is counted, and over the
// final steps its trapezoid work.
fn relax_leaving(c: GpuCase, st: ptr<function, GpuState>, n: u32) {
    let ja = Ja(c.ja_alpha, c.ja_c, c.ja_a, c.ja_k, c.ja_ms, c.ja_sub_step);
    for (var bearing = 0u; bearing < 2u; bearing++) {
        for (var p = 0u; p < 4u; p++) {
            let e = c.ring_offset + bearing * c.n_cells + element_under(p, (*st).hops, c.n_cells);
            let committed = ring[e];
            let solve = solve_operating_point(c.material, c.mu_r, ja, committed.x, committed.y, Line(1.0, 0.0, 0.0));
            (*st).solves += 1u;
            if !solve.converged {
                (*st).solve_failures += 1u;
            }
            if n >= c.n_final {
                (*st).final_h_dm += h_dm(committed, vec2<real>(solve.h, solve.m));
            }
            ring[e] = vec2<real>(solve.h, solve.m);
        }
    }
}

// Stage (2): checks and displacement metrics of the sensor displacements s. False: the case
// stopped here.
fn sense(c: GpuCase, st: ptr<function, GpuState>, n: u32, s: array<real, 4>) -> bool {
    var finite = true;
    for (var j = 0u; j < 4u; j++) {
        finite = finite && is_finite(s[j]) && is_finite((*st).qd[j]) && is_finite((*st).z[j]) && is_finite((*st).s_m[j]);
    }
    if !finite {
        (*st).status = STATUS_NON_FINITE;
        return false;
    }
    (*st).steps += 1u;
    let orbit_a = sqrt(s[0] * s[0] + s[2] * s[2]);
    let orbit_b = sqrt(s[1] * s[1] + s[3] * s[3]);
    (*st).peak_x_a = max((*st).peak_x_a, abs(s[0]));
    (*st).peak_orbit_a = max((*st).peak_orbit_a, orbit_a);
    (*st).peak_orbit_b = max((*st).peak_orbit_b, orbit_b);
    if n >= c.n_final {
        (*st).final_sum_x_a += s[0];
        (*st).final_count += 1u;
        (*st).final_orbit_a = max((*st).final_orbit_a, orbit_a);
        (*st).final_orbit_b = max((*st).final_orbit_b, orbit_b);
    }
    if c.history_len > 0u {
        history[c.history_offset + n] = s[0];
    }
    if c.backup != 0u {
        contact_metrics(c, st, n, s);
    }
    let max_s = max(max(abs(s[0]), abs(s[1])), max(abs(s[2]), abs(s[3])));
    if max_s >= c.clearance_m {
        (*st).status = STATUS_TOUCHDOWN;
        return false;
    }
    return true;
}

// Stage (2), backup bearings on (MODEL.md §11): the contact of both planes at the state of
// step n, the contact metrics, and the unwrapped whirl angle of the orbit at B (its increment
// atan2(p x s, p . s) from the previous step's point p), kept at step whirl_n0 for the whirl
// window (CPU twin `contact_metrics`, which keeps every step's angle instead).
fn contact_metrics(c: GpuCase, st: ptr<function, GpuState>, n: u32, s: array<real, 4>) {
    let k = contacts(c, (*st).q, (*st).qd);
    if k[0].penetration > 0.0 || k[1].penetration > 0.0 {
        (*st).contact_steps += 1u;
        if n >= c.n_final {
            (*st).final_contact_steps += 1u;
        }
    }
    for (var p = 0u; p < 2u; p++) {
        (*st).peak_contact_force = max((*st).peak_contact_force, k[p].normal);
        (*st).max_penetration = max((*st).max_penetration, k[p].penetration);
        (*st).sum_contact_normal += k[p].normal;
    }
    let px = (*st).whirl_prev[0];
    let py = (*st).whirl_prev[1];
    (*st).whirl_angle += atan2_real(px * s[3] - py * s[1], px * s[1] + py * s[3]);
    (*st).whirl_prev = array<real, 2>(s[1], s[3]);
    if n == c.whirl_n0 {
        (*st).whirl_start = (*st).whirl_angle;
    }
}

struct CtrlIn {
    u: array<real, 4>,
    held: bool,
}

// Stage (3), first part: what the controller sees at step n (MODEL.md §3b): s, or the
// low-passed s_m, delayed by n_d steps through the delay line (slot n mod n_d is read, then
// written); `held` when there is a delay.
fn controller_input(c: GpuCase, st: ptr<function, GpuState>, s: array<real, 4>, n: u32) -> CtrlIn {
    var y = s;
    if c.sensor_w_rad_s > 0.0 {
        y = (*st).s_m;
    }
    let n_d = c.n_delay;
    if n_d == 0u {
        return CtrlIn(y, false);
    }
    let slot = c.delay_offset + 4u * (n % n_d);
    var u: array<real, 4>;
    for (var j = 0u; j < 4u; j++) {
        u[j] = delay[slot + j];
        delay[slot + j] = y[j];
    }
    return CtrlIn(u, true);
}

// Stage (3): controller currents and clamps (§3) (the `saturated` flag counts the clamped
// commands), then the amplifiers (lag, slew limit, clamp; §3b) when they are not ideal; the
// current metrics of the actual coil currents.
fn coil_currents(c: GpuCase, st: ptr<function, GpuState>, ctrl_in: array<real, 4>, n: u32) -> array<vec2<real>, 4> {
    let amp = amp_on(c);
    var coil: array<vec2<real>, 4>;
    var saturated = false;
    var clamped = false;
    var slew_limited = false;
    var coil_sq: real = 0.0;
    var elements: array<real, 4>;
    if c.control != 0u {
        elements = control_currents(c, st, ctrl_in, n);
    }
    for (var j = 0u; j < 4u; j++) {
        var i_c: real;
        if c.control == 0u {
            i_c = -(c.p_a_per_m * ctrl_in[j] + c.d_as_per_m * (ctrl_in[j] - (*st).z[j]) / c.tau_d_s);
        } else {
            i_c = elements[j];
        }
        var i_plus = clamp(c.i0_a + i_c, 0.0, c.i_sat_a);
        var i_minus = clamp(c.i0_a - i_c, 0.0, c.i_sat_a);
        if n >= c.n_fail {
            // failure scenario (MODEL.md §11): the power is lost, every command is 0
            i_plus = 0.0;
            i_minus = 0.0;
        }
        clamped = clamped || i_plus >= c.i_sat_a || i_minus >= c.i_sat_a;
        if amp {
            let a = amp_update(c, i_plus, (*st).coil[2u * j], c.i_sat_a);
            let b = amp_update(c, i_minus, (*st).coil[2u * j + 1u], c.i_sat_a);
            i_plus = a.i;
            i_minus = b.i;
            slew_limited = slew_limited || a.limited || b.limited;
        }
        (*st).coil[2u * j] = i_plus;
        (*st).coil[2u * j + 1u] = i_minus;
        coil[j] = vec2<real>(i_plus, i_minus);
        (*st).max_current = max(max((*st).max_current, i_plus), i_minus);
        saturated = saturated || i_plus >= c.i_sat_a || i_minus >= c.i_sat_a;
        let i_ctrl = 0.5 * (i_plus - i_minus);
        (*st).sum_ctrl_sq += i_ctrl * i_ctrl;
        coil_sq += i_plus * i_plus + i_minus * i_minus;
    }
    (*st).current_steps += 1u;
    if n >= c.n_final {
        (*st).final_coil_sq += coil_sq;
    }
    if saturated {
        (*st).saturated_steps += 1u;
    }
    if clamped {
        (*st).clamp_steps += 1u;
    }
    if slew_limited {
        (*st).slew_limited_steps += 1u;
    }
    // Fig. 13: the x_A coils (+, -)
    (*st).fig13_peak_current_pos = max((*st).fig13_peak_current_pos, coil[0].x);
    (*st).fig13_peak_current_neg = max((*st).fig13_peak_current_neg, coil[0].y);
    if n >= c.n_final {
        (*st).fig13_sum_current_pos += coil[0].x;
        (*st).fig13_sum_current_neg += coil[0].y;
    }
    return coil;
}

// Stage (3) with a §3c element on: the loops' control currents and the channels' anti-windup
// holds for this step (CPU twin `control_currents`).
fn control_currents(c: GpuCase, st: ptr<function, GpuState>, ctrl_in: array<real, 4>, n: u32) -> array<real, 4> {
    var cs = vec2<real>(1.0, 0.0);
    if (c.control & CTRL_NOTCH) != 0u {
        cs = cos_sin_real(2.0 * PI * real(n * c.angle_w) / 4294967296.0);
    }
    let e = loop_inputs(c, ctrl_in, (*st).na, (*st).nb, cs);
    let ch = channels(c, e);
    let integral = (c.control & CTRL_INTEGRAL) != 0u;
    let tilt = (c.control & CTRL_TILT) != 0u;
    var i_k: array<real, 4>;
    for (var k = 0u; k < 4u; k++) {
        var p = c.p_a_per_m;
        var d = c.d_as_per_m;
        if tilt && k % 2u == 1u {
            p = c.p_tilt;
            d = c.d_tilt;
        }
        var i = p * ch.c[k] + d * (ch.c[k] - (*st).z[k]) / c.tau_d_s;
        if integral {
            i += c.i_gain * (*st).w[k];
        }
        i_k[k] = -i;
    }
    // the cross-feedback: i_delta,x += g delta_dot_y, i_delta,y -= g delta_dot_x
    var cross = array<real, 2>(0.0, 0.0);
    if (c.control & CTRL_CROSS) != 0u {
        let dd0 = (ch.delta[0] - (*st).xf[0]) / c.cross_tau_s;
        let dd1 = (ch.delta[1] - (*st).xf[1]) / c.cross_tau_s;
        cross = array<real, 2>(c.cross_gain * dd1, -c.cross_gain * dd0);
    }
    var i_c: array<real, 4>;
    for (var p = 0u; p < 2u; p++) {
        let a = 2u * p;
        let b = 2u * p + 1u;
        if tilt {
            i_k[b] += cross[p];
            i_c[a] = i_k[a] - i_k[b];
            i_c[b] = i_k[a] + i_k[b];
        } else {
            i_c[a] = i_k[a] - cross[p];
            i_c[b] = i_k[b] + cross[p];
            i_k[a] = i_c[a];
            i_k[b] = i_c[b];
        }
    }
    if integral {
        var hold = 0u;
        for (var k = 0u; k < 4u; k++) {
            var sat = c.i0_a + abs(i_c[k]) >= c.i_sat_a;
            if tilt {
                sat = c.i0_a + abs(i_c[k & ~1u]) >= c.i_sat_a || c.i0_a + abs(i_c[k | 1u]) >= c.i_sat_a;
            }
            if sat && ch.c[k] * i_k[k] < 0.0 {
                hold |= 1u << k;
            }
        }
        (*st).hold = hold;
    }
    return i_c;
}

// Stage (4): operating-point solves and bearing forces; loop j = 2 axis + bearing, the +
// magnet of an axis is p = axis, the - magnet p = axis + 2
fn bearing_forces(c: GpuCase, st: ptr<function, GpuState>, s: array<real, 4>, coil: array<vec2<real>, 4>, n: u32) -> array<real, 4> {
    let ja = Ja(c.ja_alpha, c.ja_c, c.ja_a, c.ja_k, c.ja_ms, c.ja_sub_step);
    let is_final = n >= c.n_final;
    var f_amb: array<real, 4>;
    for (var j = 0u; j < 4u; j++) {
        let axis = j / 2u;
        let bearing = j % 2u;
        var f_axis: real = 0.0;
        for (var side = 0u; side < 2u; side++) {
            let p = axis + 2u * side;
            let sgn = select(real(-1.0), real(1.0), side == 0u);
            let g = c.g0_m - sgn * s[j];
            let line = Line(1.0 + c.l_r_m / (2.0 * g), 1.0, c.turns * coil[j][side] / (2.0 * g));
            let e = c.ring_offset + bearing * c.n_cells + element_under(p, (*st).hops, c.n_cells);
            let committed = ring[e];
            let solve = solve_operating_point(c.material, c.mu_r, ja, committed.x, committed.y, line);
            if is_final {
                (*st).final_h_dm += h_dm(committed, vec2<real>(solve.h, solve.m));
            }
            ring[e] = vec2<real>(solve.h, solve.m);
            (*st).solves += 1u;
            if !solve.converged {
                (*st).solve_failures += 1u;
            }
            let b = MU0 * (solve.h + solve.m);
            let f_e = c.a_p_m2 * b * b / MU0;
            if j == 0u && is_final {
                if side == 0u {
                    (*st).fig13_sum_force_pos += f_e;
                } else {
                    (*st).fig13_sum_force_neg += f_e;
                }
            }
            f_axis += sgn * f_e;
        }
        f_amb[j] = f_axis;
    }
    // MODEL.md §12: bearing B's force across its displacement
    if is_final {
        (*st).final_cross_force += tangential(s[1], s[3], f_amb[1], f_amb[3]);
    }
    return f_amb;
}

// Stage (6): one classical RK4 step of (q, q', z, s_m).
fn rk4_step(c: GpuCase, st: ptr<function, GpuState>, q_gen: array<real, 4>, held: bool, u: array<real, 4>, n: u32) {
    let dt = c.dt_s;
    let t = real(n) * dt;
    let th = 2.0 * PI * real(n * c.angle_w) / 4294967296.0;
    let y = Vars((*st).q, (*st).qd, (*st).z, (*st).s_m, (*st).w, (*st).na, (*st).nb, (*st).xf);
    let ctl = c.control != 0u;
    let hold = (*st).hold;
    let k1 = stage_rates(c, q_gen, t, th, y, held, u, hold);
    let th_half = th + 0.5 * c.omega * dt;
    let k2 = stage_rates(c, q_gen, t + 0.5 * dt, th_half, vars_axpy(y, 0.5 * dt, k1, ctl), held, u, hold);
    let k3 = stage_rates(c, q_gen, t + 0.5 * dt, th_half, vars_axpy(y, 0.5 * dt, k2, ctl), held, u, hold);
    let th_full = th + c.omega * dt;
    let k4 = stage_rates(c, q_gen, t + dt, th_full, vars_axpy(y, dt, k3, ctl), held, u, hold);
    (*st).q = rk4_combine(y.q, dt, k1.q, k2.q, k3.q, k4.q);
    (*st).qd = rk4_combine(y.qd, dt, k1.qd, k2.qd, k3.qd, k4.qd);
    (*st).z = rk4_combine(y.z, dt, k1.z, k2.z, k3.z, k4.z);
    if c.sensor_w_rad_s > 0.0 {
        (*st).s_m = rk4_combine(y.s_m, dt, k1.s_m, k2.s_m, k3.s_m, k4.s_m);
    }
    if ctl {
        (*st).w = rk4_combine(y.w, dt, k1.w, k2.w, k3.w, k4.w);
        (*st).na = rk4_combine(y.na, dt, k1.na, k2.na, k3.na, k4.na);
        (*st).nb = rk4_combine(y.nb, dt, k1.nb, k2.nb, k3.nb, k4.nb);
        for (var p = 0u; p < 2u; p++) {
            (*st).xf[p] = y.xf[p] + dt / 6.0 * (k1.xf[p] + 2.0 * k2.xf[p] + 2.0 * k3.xf[p] + k4.xf[p]);
        }
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn step_cases(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= dispatch.n_cases {
        return;
    }
    let c = cases[i];
    var st = states[i];
    // A software adapter may cut loops short (lavapipe leaves every loop after 65535
    // iterations per invocation); `left_normally` tells that apart from the exits below.
    var left_normally = false;
    var k = 0u;
    loop {
        if k >= dispatch.k_steps {
            left_normally = true;
            break;
        }
        let n = st.n_next;
        if n >= c.n_steps || st.status != STATUS_RUNNING {
            left_normally = true;
            break;
        }
        let running = step(c, &st, n);
        st.n_next = n + 1u;
        if !running {
            left_normally = true;
            break;
        }
        k += 1u;
    }
    if !left_normally {
        st.status = STATUS_LOOP_LIMIT;
        atomicAdd(&cut, 1u);
    }
    states[i] = st;
    // a case that the next slice would advance
    if st.status == STATUS_RUNNING && st.n_next < c.n_steps {
        atomicAdd(&running, 1u);
    }
}

// The settling step (MODEL.md §8) of the cases whose band the host has set after the run
// (`settle_band` >= 0; centre and band from the final mean, as on the CPU): the last step of
// this slice [first_step, first_step + k_steps) of the case's x_A history with
// |x_A - centre| > band. Slices run in increasing order, so the last one that finds a step
// wins. CPU twin: `last_exceed_step` in src/metrics.rs (the same test on every step).
@compute @workgroup_size(WORKGROUP_SIZE)
fn settle_cases(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= dispatch.n_cases {
        return;
    }
    let band = states[i].settle_band;
    if band < 0.0 {
        return;
    }
    let centre = states[i].settle_center;
    let offset = cases[i].history_offset;
    let end = min(dispatch.first_step + dispatch.k_steps, cases[i].history_len);
    var last = states[i].last_exceed_step;
    var left_normally = false;
    var n = dispatch.first_step;
    loop {
        if n >= end {
            left_normally = true;
            break;
        }
        if abs(history[offset + n] - centre) > band {
            last = i32(n);
        }
        n += 1u;
    }
    if !left_normally {
        states[i].status = STATUS_LOOP_LIMIT;
        atomicAdd(&cut, 1u);
    }
    states[i].last_exceed_step = last;
}

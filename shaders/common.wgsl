// Shared structs of the ensemble kernel. Rust twins: `src/gpu/layout.rs` (`GpuCase`,
// `GpuState`, `GpuDispatch`); a test checks every member's offset against them with naga.
//
// `real` is f32 or f64: the host prepends `alias real = ...;` and the precision constants
// (SOLVE_TOL, SERIES_BELOW, LONG_SERIES_BELOW, EPS, MU0, PI, LN2_HI, LN2_LO, PIO2_HI, PIO2_LO)
// and the integer constants shared with the host (STATUS_*, TRACE_WIDTH, WORKGROUP_SIZE,
// MAX_SOLVE_ITERATIONS, MAX_SUB_STEPS) before this file (`src/gpu/shader.rs`). Every literal here is an abstract float, so the same
// text serves both precisions.

// One case's parameters, derived on the host in f64 (MODEL.md §1-7).
struct GpuCase {
    m_kg: real,
    it_kgm2: real,
    ip_kgm2: real,
    a_m: real,
    b_m: real,
    m_eps_kgm: real,
    u_c_kgm2: real,
    omega: real,
    unbalance_scale: real,
    p_a_per_m: real,
    d_as_per_m: real,
    tau_d_s: real,
    i0_a: real,
    i_sat_a: real,
    force_n: real,
    dt_s: real,
    clearance_m: real,
    a_p_m2: real,
    g0_m: real,
    l_r_m: real,
    turns: real,
    mu_r: real,
    ja_alpha: real,
    ja_c: real,
    ja_a: real,
    ja_k: real,
    ja_ms: real,
    ja_sub_step: real,
    sensor_w_rad_s: real, // 2 pi f_s; 0: no sensor low-pass (MODEL.md §3b)
    amp_w_rad_s: real,    // 2 pi f_a; 0: ideal amplifier
    amp_decay: real,      // exp(-2 pi f_a dt)
    slew_max_a: real,     // dt V_dc / L_coil; 0: no slew limit
    i_gain: real,         // integral gain I (MODEL.md §3c)
    p_tilt: real,         // modal gains of the tilt mode (CTRL_TILT)
    d_tilt: real,
    cross_gain: real,     // kappa Omega I_p / (2 b^2 k_i) (CTRL_CROSS)
    cross_tau_s: real,    // the cross-feedback's derivative filter
    notch_gain: real,     // synchronous rejection epsilon (CTRL_NOTCH)
    notch_cos: real,      // cos phi, sin phi
    notch_sin: real,
    bk_clearance_m: real, // MODEL.md §11, backup bearings (when `backup` = 1): c_b
    bk_stiffness: real,   // k_b (N/m)
    bk_damping: real,     // c_k (N s/m)
    bk_mu: real,          // friction coefficient
    bk_radius_m: real,    // R_b
    bk_spin_sign: real,   // -1 bore, +1 journal: the sign of Omega R_b in the slip
    n_steps: u32,
    n_step: u32,
    n_final: u32,
    hop_r: u32,
    angle_w: u32,
    n_cells: u32,
    material: u32,      // 0 linear, 1 Jiles-Atherton
    ring_offset: u32,   // first ring element of this case in `ring` (2 n_cells elements)
    trace_every: u32,   // 0: no trace
    trace_offset: u32,  // first trace row of this case in `trace`
    history_offset: u32, // first x_A of this case in `history`
    history_len: u32,   // steps kept in `history` (n_steps for the step scenario, else 0)
    n_delay: u32,       // delay n_d (steps); 0: none
    delay_offset: u32,  // first value of this case's delay line in `delay` (4 n_d values)
    control: u32,       // CTRL_* bits of the §3c elements; 0: the PD law of §3
    _pad1: u32,
    between_poles: u32, // MODEL.md §12: 0 keep, 1 relax (elements leaving a magnet go to H = 0)
    _pad_case: u32,
    backup: u32,        // MODEL.md §11: 1 backup bearings on, 0 off (skipped)
    n_fail: u32,        // failure scenario: every coil command 0 from this step on (u32 max: never)
    whirl_n0: u32,      // the whirl window's first step floor(0.8 (S - 1)), S the steps run
    _pad_backup: u32,
}

// One case's state between dispatches; the accumulators are `RawMetrics` (src/metrics.rs).
struct GpuState {
    q: array<real, 4>,
    qd: array<real, 4>,
    z: array<real, 4>,
    s_m: array<real, 4>,  // sensor low-pass states (MODEL.md §3b)
    coil: array<real, 8>, // actual coil currents, i_plus of loop j at 2 j, i_minus at 2 j + 1
    w: array<real, 4>,    // integrators of the channels (MODEL.md §3c)
    na: array<real, 4>,   // synchronous-rejection estimator (a, b) of the loops
    nb: array<real, 4>,
    xf: array<real, 2>,   // cross-feedback filters of the planes' tilt coordinates
    sync_sum: array<real, 8>, // 1x Fourier sums of the bearing forces over the final steps
    whirl_prev: array<real, 2>, // MODEL.md §11: the orbit point at B of the previous step
    peak_x_a: real,
    peak_orbit_a: real,
    peak_orbit_b: real,
    final_sum_x_a: real,
    final_orbit_a: real,
    final_orbit_b: real,
    max_current: real,
    sum_ctrl_sq: real,
    settle_center: real,
    settle_band: real,
    fig13_sum_force_pos: real,
    fig13_sum_force_neg: real,
    fig13_sum_current_pos: real,
    fig13_sum_current_neg: real,
    fig13_peak_current_pos: real,
    fig13_peak_current_neg: real,
    final_h_dm: real,        // MODEL.md §12: sum of (H_old + H_new)/2 (M_new - M_old) over the final solves
    final_coil_sq: real,     // sum over the final steps of the 8 coil currents squared
    final_cross_force: real, // sum over the final steps of bearing B's tangential force
    peak_contact_force: real, // MODEL.md §11: largest normal contact force of a plane
    max_penetration: real,    // largest r - c_b of a plane
    sum_contact_normal: real, // sum over steps and planes of the normal contact force
    whirl_angle: real,        // unwrapped whirl angle of the orbit at B so far
    whirl_start: real,        // the whirl angle at step whirl_n0
    status: u32,          // STATUS_* (header)
    steps: u32,
    current_steps: u32,
    final_count: u32,
    saturated_steps: u32,
    solve_failures: u32,
    solves: u32,
    hops: u32,
    last_exceed_step: i32,
    n_next: u32,          // next step to run
    slew_limited_steps: u32,
    hold: u32,            // anti-windup: bit k set when channel k's integrator holds
    contact_steps: u32,   // MODEL.md §11: steps with contact in A or B
    final_contact_steps: u32,
    clamp_steps: u32,     // steps with a coil command clamped at i_sat (MODEL.md §8: saturated)
    _pad_state: u32,
}

struct GpuDispatch {
    n_cases: u32,
    k_steps: u32,         // steps per dispatch (a slice)
    first_step: u32,      // settle_cases: the slice's first step
    _pad1: u32,
}


// The straight line `w_h H + w_m M = t` in the material's (H, M) plane (src/physics/material).
struct Line {
    w_h: real,
    w_m: real,
    t: real,
}

// Jiles-Atherton parameters (Table 6) and the RK4 sub-step width.
struct Ja {
    alpha: real,
    c: real,
    a: real,
    k: real,
    ms: real,
    sub_step: real,
}

struct Solve {
    h: real,
    m: real,
    converged: bool,
}

//! Host twins of the WGSL structs in `shaders/common.wgsl` (`GpuCase`, `GpuState`,
//! `GpuDispatch`), once per precision. `#[repr(C)]` + bytemuck `Pod`: the derive refuses any
//! implicit padding, so the member order is chosen to need none (reals first, then u32s, with
//! an even count of u32s; `GpuState` ends in `_pad0` for that), and `GpuDispatch` spells its
//! padding out. The test `tests/gpu_layout.rs` checks every member offset and struct size
//! against naga's layout of the shader.

use model::case::Case;
use model::metrics::{RawMetrics, Status};
use model::physics::losses::BetweenPoles;
use model::physics::material::Material;

/// A `#[repr(C)]` Pod struct plus `layout()`: its members' names and byte offsets.
macro_rules! pod_struct {
    ($(#[$m:meta])* $name:ident { $($(#[$fm:meta])* $f:ident : $t:ty),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        // the members mirror the WGSL struct the doc names, which documents them
        #[allow(missing_docs)]
        pub struct $name { $($(#[$fm])* pub $f: $t),* }
        impl $name {
            /// Member names and byte offsets, in declaration order.
            pub fn layout() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($f), std::mem::offset_of!($name, $f))),*]
            }
            /// Member names and Rust types (`f32`, `u32`, `[f64; 4]`, ...), in declaration order.
            pub fn member_types() -> Vec<(&'static str, &'static str)> {
                vec![$((stringify!($f), stringify!($t))),*]
            }
        }
    };
}

pod_struct! {
    /// Twin of `GpuDispatch` (shaders/common.wgsl): the uniform of one dispatch.
    GpuDispatch {
        /// Cases in this batch.
        n_cases: u32,
        /// Steps per dispatch.
        k_steps: u32,
        /// `settle_cases`: the first step of the slice.
        first_step: u32,
        /// Explicit padding.
        _pad1: u32,
    }
}

/// `GpuCase::control`: any element of MODEL.md §3c on (the kernel's `CTRL_ON`).
pub const CTRL_ON: u32 = 1;
/// Modal gains on (`CTRL_TILT`).
pub const CTRL_TILT: u32 = 2;
/// Cross-feedback on (`CTRL_CROSS`).
pub const CTRL_CROSS: u32 = 4;
/// Synchronous rejection acting (epsilon > 0 and Omega > 0; `CTRL_NOTCH`).
pub const CTRL_NOTCH: u32 = 8;
/// Integral action on (`CTRL_INTEGRAL`).
pub const CTRL_INTEGRAL: u32 = 16;

/// The kernel's `control` bits of case `c` (0: the PD law of §3, every element skipped).
pub fn control_flags(c: &Case) -> u32 {
    let ce = &c.control;
    if ce.is_pd() {
        return 0;
    }
    let mut f = CTRL_ON;
    if ce.tilt.is_some() {
        f |= CTRL_TILT;
    }
    if ce.cross_feedback != 0.0 {
        f |= CTRL_CROSS;
    }
    if ce.notch_on(c.omega) {
        f |= CTRL_NOTCH;
    }
    if ce.i_gain_a_per_m_s > 0.0 {
        f |= CTRL_INTEGRAL;
    }
    f
}

macro_rules! precision_layout {
    ($modname:ident, $R:ty, $wgsl:literal) => {
        #[doc = concat!("The structs with `real = ", $wgsl, "`.")]
        pub mod $modname {
            use crate::layout::*;

            pod_struct! {
                #[doc = concat!("Twin of `GpuCase` in shaders/common.wgsl, `real = ", $wgsl, "`; fields as in [`Case`].")]
                GpuCase {
                    m_kg: $R, it_kgm2: $R, ip_kgm2: $R, a_m: $R, b_m: $R, m_eps_kgm: $R, u_c_kgm2: $R,
                    omega: $R, unbalance_scale: $R, p_a_per_m: $R, d_as_per_m: $R, tau_d_s: $R, i0_a: $R,
                    i_sat_a: $R, force_n: $R, dt_s: $R, clearance_m: $R, a_p_m2: $R, g0_m: $R, l_r_m: $R,
                    turns: $R, mu_r: $R, ja_alpha: $R, ja_c: $R, ja_a: $R, ja_k: $R, ja_ms: $R, ja_sub_step: $R,
                    sensor_w_rad_s: $R, amp_w_rad_s: $R, amp_decay: $R, slew_max_a: $R,
                    i_gain: $R, p_tilt: $R, d_tilt: $R, cross_gain: $R, cross_tau_s: $R,
                    notch_gain: $R, notch_cos: $R, notch_sin: $R,
                    bk_clearance_m: $R, bk_stiffness: $R, bk_damping: $R, bk_mu: $R, bk_radius_m: $R,
                    bk_spin_sign: $R,
                    n_steps: u32, n_step: u32, n_final: u32, hop_r: u32, angle_w: u32, n_cells: u32,
                    material: u32, ring_offset: u32, trace_every: u32, trace_offset: u32,
                    history_offset: u32, history_len: u32, n_delay: u32, delay_offset: u32,
                    control: u32, _pad1: u32,
                    between_poles: u32, _pad_case: u32,
                    backup: u32, n_fail: u32, whirl_n0: u32, _pad_backup: u32,
                }
            }

            pod_struct! {
                #[doc = concat!("Twin of `GpuState` in shaders/common.wgsl, `real = ", $wgsl, "`; accumulators as in [`RawMetrics`].")]
                GpuState {
                    q: [$R; 4], qd: [$R; 4], z: [$R; 4], s_m: [$R; 4], coil: [$R; 8],
                    w: [$R; 4], na: [$R; 4], nb: [$R; 4], xf: [$R; 2], sync_sum: [$R; 8],
                    whirl_prev: [$R; 2],
                    peak_x_a: $R, peak_orbit_a: $R, peak_orbit_b: $R, final_sum_x_a: $R, final_orbit_a: $R,
                    final_orbit_b: $R, max_current: $R, sum_ctrl_sq: $R, settle_center: $R, settle_band: $R,
                    fig13_sum_force_pos: $R, fig13_sum_force_neg: $R, fig13_sum_current_pos: $R,
                    fig13_sum_current_neg: $R, fig13_peak_current_pos: $R, fig13_peak_current_neg: $R,
                    final_h_dm: $R, final_coil_sq: $R, final_cross_force: $R,
                    peak_contact_force: $R, max_penetration: $R, sum_contact_normal: $R,
                    whirl_angle: $R, whirl_start: $R,
                    status: u32, steps: u32, current_steps: u32, final_count: u32, saturated_steps: u32,
                    solve_failures: u32, solves: u32, hops: u32, last_exceed_step: i32, n_next: u32,
                    slew_limited_steps: u32, hold: u32,
                    contact_steps: u32, final_contact_steps: u32, clamp_steps: u32, _pad_state: u32,
                }
            }

            impl GpuCase {
                /// The kernel's view of `c` (host-derived in f64, then rounded once).
                /// `history` is the case's `(offset, length)` in the x_A history buffer,
                /// `delay_offset` its first value in the delay-line buffer (`4 n_d` values).
                pub fn from_case(c: &Case, ring_offset: u32, trace_every: u32, trace_offset: u32, history: (u32, u32), delay_offset: u32) -> Self {
                    let (material, mu_r, ja) = match c.material {
                        Material::Linear { mu_r } => (0, mu_r, Default::default()),
                        Material::JilesAtherton(ja) => (1, 1.0, ja),
                    };
                    let cross_gain = if c.control.cross_feedback != 0.0 {
                        c.control.cross_gain(c.omega, c.rotor.ip_kgm2, c.rotor.b_m)
                    } else {
                        0.0
                    };
                    GpuCase {
                        m_kg: c.rotor.m_kg as $R,
                        it_kgm2: c.rotor.it_kgm2 as $R,
                        ip_kgm2: c.rotor.ip_kgm2 as $R,
                        a_m: c.rotor.a_m as $R,
                        b_m: c.rotor.b_m as $R,
                        m_eps_kgm: c.rotor.m_eps_kgm as $R,
                        u_c_kgm2: c.rotor.u_c_kgm2 as $R,
                        omega: c.omega as $R,
                        unbalance_scale: c.unbalance_scale as $R,
                        p_a_per_m: c.ctrl.p_a_per_m as $R,
                        d_as_per_m: c.ctrl.d_as_per_m as $R,
                        tau_d_s: c.ctrl.tau_d_s as $R,
                        i0_a: c.ctrl.i0_a as $R,
                        i_sat_a: c.ctrl.i_sat_a as $R,
                        force_n: c.force_n as $R,
                        dt_s: c.dt_s as $R,
                        clearance_m: c.clearance_m as $R,
                        a_p_m2: c.magnet.a_p_m2 as $R,
                        g0_m: c.magnet.g0_m as $R,
                        l_r_m: c.magnet.l_r_m as $R,
                        turns: c.magnet.turns as $R,
                        mu_r: mu_r as $R,
                        ja_alpha: ja.alpha as $R,
                        ja_c: ja.c as $R,
                        ja_a: ja.a as $R,
                        ja_k: ja.k as $R,
                        ja_ms: ja.ms as $R,
                        ja_sub_step: ja.sub_step as $R,
                        sensor_w_rad_s: c.chain.sensor_w_rad_s as $R,
                        amp_w_rad_s: c.chain.amp_w_rad_s as $R,
                        amp_decay: c.chain.amp_decay as $R,
                        slew_max_a: c.chain.slew_max_a as $R,
                        i_gain: c.control.i_gain_a_per_m_s as $R,
                        p_tilt: c.control.tilt.map_or(0.0, |t| t.p_a_per_m) as $R,
                        d_tilt: c.control.tilt.map_or(0.0, |t| t.d_as_per_m) as $R,
                        cross_gain: cross_gain as $R,
                        cross_tau_s: c.control.cross_feedback_tau_s as $R,
                        notch_gain: c.control.notch_gain_per_s as $R,
                        notch_cos: c.control.notch_phase_rad.cos() as $R,
                        notch_sin: c.control.notch_phase_rad.sin() as $R,
                        bk_clearance_m: c.backup.clearance_m as $R,
                        bk_stiffness: c.backup.stiffness_n_per_m as $R,
                        bk_damping: c.backup.damping_ns_per_m as $R,
                        bk_mu: c.backup.mu as $R,
                        bk_radius_m: c.backup.radius_m as $R,
                        bk_spin_sign: c.backup.layout.spin_sign() as $R,
                        n_steps: c.n_steps,
                        n_step: c.n_step,
                        n_final: c.n_final,
                        hop_r: c.phase.hop_r,
                        angle_w: c.phase.angle_w,
                        n_cells: c.n_cells,
                        material,
                        ring_offset,
                        trace_every,
                        trace_offset,
                        history_offset: history.0,
                        history_len: history.1,
                        n_delay: c.chain.n_delay,
                        delay_offset,
                        control: control_flags(c),
                        _pad1: 0,
                        between_poles: match c.losses.between_poles {
                            BetweenPoles::Keep => 0,
                            BetweenPoles::Relax => 1,
                        },
                        _pad_case: 0,
                        backup: c.backup.on as u32,
                        n_fail: c.n_fail,
                        whirl_n0: model::metrics::whirl_window_start(c.n_steps),
                        _pad_backup: 0,
                    }
                }
            }

            impl GpuState {
                /// Rotor at rest, virgin material, no settling band, coils at the bias of `c`
                /// (MODEL.md §3b).
                pub fn initial(c: &Case) -> Self {
                    let mut s: GpuState = bytemuck::Zeroable::zeroed();
                    s.coil = [c.ctrl.i0_a as $R; 8];
                    s.settle_band = -1.0;
                    s.last_exceed_step = -1;
                    s
                }

                /// Sets the settling band that `settle_cases` tests the case's history against.
                pub(crate) fn set_band(&mut self, centre: f64, band: f64) {
                    self.settle_center = centre as $R;
                    self.settle_band = band as $R;
                }

                /// The accumulators, widened to f64; an unknown status code is an error.
                pub fn raw(&self) -> Result<RawMetrics, model::Error> {
                    Ok(RawMetrics {
                        status: Status::from_code(self.status)?,
                        steps: self.steps,
                        current_steps: self.current_steps,
                        peak_x_a: self.peak_x_a as f64,
                        peak_orbit_a: self.peak_orbit_a as f64,
                        peak_orbit_b: self.peak_orbit_b as f64,
                        final_sum_x_a: self.final_sum_x_a as f64,
                        final_count: self.final_count,
                        final_orbit_a: self.final_orbit_a as f64,
                        final_orbit_b: self.final_orbit_b as f64,
                        max_current: self.max_current as f64,
                        saturated_steps: self.saturated_steps,
                        clamp_steps: self.clamp_steps,
                        slew_limited_steps: self.slew_limited_steps,
                        sum_ctrl_sq: self.sum_ctrl_sq as f64,
                        solve_failures: self.solve_failures,
                        solves: self.solves,
                        settle_center: self.settle_center as f64,
                        settle_band: self.settle_band as f64,
                        last_exceed_step: self.last_exceed_step,
                        fig13_sum_force: [self.fig13_sum_force_pos as f64, self.fig13_sum_force_neg as f64],
                        fig13_sum_current: [self.fig13_sum_current_pos as f64, self.fig13_sum_current_neg as f64],
                        fig13_peak_current: [self.fig13_peak_current_pos as f64, self.fig13_peak_current_neg as f64],
                        // read from the ring buffer by the driver
                        fig13_final: Default::default(),
                        final_h_dm: self.final_h_dm as f64,
                        final_coil_sq: self.final_coil_sq as f64,
                        final_cross_force: self.final_cross_force as f64,
                        sync_sum: self.sync_sum.map(|v| v as f64),
                        contact_steps: self.contact_steps,
                        final_contact_steps: self.final_contact_steps,
                        peak_contact_force: self.peak_contact_force as f64,
                        max_penetration: self.max_penetration as f64,
                        sum_contact_normal: self.sum_contact_normal as f64,
                        whirl_angle: self.whirl_angle as f64,
                        whirl_prev: self.whirl_prev.map(|v| v as f64),
                        // the angle turned since step `whirl_n0`; the driver sets the window's
                        // steps once it knows that `whirl_n0` was the window's start
                        // (`ensemble::whirl_windows`)
                        whirl_turn: (self.whirl_angle - self.whirl_start) as f64,
                        whirl_steps: 0,
                    })
                }
            }
        }
    };
}

precision_layout!(f32_layout, f32, "f32");
precision_layout!(f64_layout, f64, "f64");

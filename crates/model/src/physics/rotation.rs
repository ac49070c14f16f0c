//! Rotation angle and material transport with integer phases (paper Sec. 4 and Fig. 10,
//! MODEL.md §6).
//!
//! Spinning, the rotor ring under each bearing is `n_cells` material elements (a positive
//! multiple of 4; the paper's value is 4, one hop per quarter turn). Rotation is from +x
//! towards +y; magnets p = 0..3 sit at +x, +y, -x, -y, and after k hops magnet p holds ring
//! element `(p n_cells/4 - k) mod n_cells`. At standstill nothing hops, so each magnet keeps
//! its own element.
//!
//! Timing is integer arithmetic so that every precision hops on the same step. The host
//! computes, in f64,
//!
//! ```text
//! r = round(2^32 n_cells Omega dt / (2 pi)),   w = round(2^32 Omega dt / (2 pi))   (u32)
//! phi_n = n r,  theta_n = n w    (wrapping u32 products)
//! hop due at step n >= 1  iff  phi_n < phi_(n-1)
//! th_n = 2 pi theta_n / 2^32   (+ Omega dt/2 or Omega dt at the RK4 stages)
//! ```
//!
//! and refuses a case with `r >= 2^32` (more than one hop per step).

use std::f64::consts::PI;

const TWO_POW_32: f64 = 4294967296.0;

/// Per-step phase increments of a spinning rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseIncrements {
    /// Ring-phase increment per step `r` (1/2^32 of an element hop).
    pub hop_r: u32,
    /// Angle increment per step `w` (1/2^32 of a turn).
    pub angle_w: u32,
}

/// Computes `(r, w)`; `Err(r)` when `r >= 2^32` (more than one hop per step).
pub(crate) fn phase_increments(n_cells: u32, omega: f64, dt: f64) -> Result<PhaseIncrements, f64> {
    let turns_per_step = omega * dt / (2.0 * PI);
    let r = (TWO_POW_32 * n_cells as f64 * turns_per_step).round();
    if r >= TWO_POW_32 {
        return Err(r / TWO_POW_32);
    }
    let w = (TWO_POW_32 * turns_per_step).round();
    Ok(PhaseIncrements {
        hop_r: r as u32,
        angle_w: w as u32,
    })
}

/// Whether a hop is due at step `n`: the wrapping phase `n r` fell below `(n-1) r`.
#[inline]
pub(crate) fn hop_due(n: u32, hop_r: u32) -> bool {
    n >= 1 && n.wrapping_mul(hop_r) < (n - 1).wrapping_mul(hop_r)
}

/// Rotation angle (rad) at step `n`, in [0, 2 pi).
#[inline]
pub(crate) fn angle(n: u32, angle_w: u32) -> f64 {
    2.0 * PI * (n.wrapping_mul(angle_w) as f64) / TWO_POW_32
}

/// Ring element under magnet `p` (0..3) after `hops` hops (taken mod `n_cells`).
#[inline]
pub fn element_under(p: u32, hops: u32, n_cells: u32) -> u32 {
    (p * (n_cells / 4) + n_cells - hops % n_cells) % n_cells
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MODEL.md §6: after n steps the number of hops is floor(n r / 2^32), for random speeds.
    #[test]
    fn hop_count_is_floor_of_phase() {
        let mut rng = crate::util::SplitMix64::from_time();
        println!("seed {}", rng.seed());
        for _ in 0..200 {
            let n_cells = 4 * (1 + rng.below(8) as u32);
            let rpm = rng.uniform(0.0, 30_000.0);
            let dt = rng.uniform(2e-6, 2e-5);
            let Ok(inc) =
                phase_increments(n_cells, crate::physics::flywheel::rpm_to_rad_s(rpm), dt)
            else {
                continue;
            };
            let mut hops = 0u64;
            for n in 0..5000u32 {
                if hop_due(n, inc.hop_r) {
                    hops += 1;
                }
                let expected = (n as u64 * inc.hop_r as u64) >> 32;
                assert_eq!(hops, expected, "n={n} r={} rpm={rpm} dt={dt}", inc.hop_r);
            }
        }
    }

    /// MODEL.md §6 with n_cells = 4: +y inherits +x's state, -x +y's, -y -x's, +x -y's.
    #[test]
    fn transport_order_for_four_cells() {
        let before: Vec<u32> = (0..4).map(|p| element_under(p, 0, 4)).collect();
        let after: Vec<u32> = (0..4).map(|p| element_under(p, 1, 4)).collect();
        println!("elements under +x,+y,-x,-y: before {before:?}, after one hop {after:?}");
        assert_eq!(before, vec![0, 1, 2, 3]);
        assert_eq!(after, vec![3, 0, 1, 2]);
    }

    /// More than one hop per step is refused.
    #[test]
    fn too_fast_is_refused() {
        let omega = crate::physics::flywheel::rpm_to_rad_s(18_000.0);
        assert!(phase_increments(4, omega, 1e-5).is_ok());
        let e = phase_increments(64, omega, 1e-3).unwrap_err();
        println!("hops per step at 64 cells, 1 ms: {e}");
        assert!(e >= 1.0);
    }
}

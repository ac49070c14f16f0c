//! Jiles–Atherton hysteresis of the FeCrCo 48/5 rotor (paper eq. 18-21, Table 6, MODEL.md §5).
//!
//! ```text
//! B = mu0 (H + M)                                                   (eq. 18)
//! H_eff = H + alpha M                                               (eq. 20)
//! M_an = M_s L(H_eff / a)                                           (eq. 21)
//! M = c M_an + (1 - c) M_irr        =>  M_irr = (M - c M_an) / (1 - c)
//! X = dM/dH_eff = c dM_an/dH_eff + (1 - c) delta* (M_an - M_irr) / (k delta)   (eq. 19)
//! delta = sign(dH_eff),  delta* = 1 if (M_an - M_irr) delta > 0 else 0
//! dM/dH = X / (1 - alpha X)
//! ```
//!
//! As computed: `(1 - c)(M_an - M_irr) = M_an - M` (substitute `M_irr`), and `1 - c > 0`
//! gives the two differences the same sign, so eq. (19) is evaluated as
//!
//! ```text
//! X = c dM_an/dH_eff + delta* (M_an - M) (delta / k),   delta* = 1 if (M_an - M) delta > 0
//! ```
//!
//! (no division on the RK4 stage chain: `delta / k` is `+-1/k`, the same for every stage).
//!
//! A material element's whole state is `(H, M)`. `M` is integrated in `H_eff` (where `X` stays
//! below ~6.5 on the major loop, while `dM/dH` reaches ~260 near the coercive field) with
//! classical RK4 sub-steps, always from a committed state in one direction:
//! `n_sub = clamp(ceil(|H_eff - H_eff0| / 200 A/m), 1, 256)`. The WGSL twin is
//! `ja_anhysteretic` / `ja_slope` / `ja_integrate` in `shaders/material.wgsl`.

use super::langevin::langevin;

/// Jiles–Atherton parameters (Table 6). Defaults are the paper's FeCrCo 48/5 fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JilesAtherton {
    /// Interdomain coupling `alpha` (-); default 0.15.
    pub alpha: f64,
    /// Reversibility `c` (-); default 0.20.
    pub c: f64,
    /// Langevin shape parameter `a` (A/m); default 9.94e4.
    pub a: f64,
    /// Pinning coefficient `k` (A/m); default 5.16e4.
    pub k: f64,
    /// Saturation magnetisation `M_s` (A/m); default 2.02e6.
    pub ms: f64,
    /// Largest RK4 sub-step in `H_eff` (A/m); default 200 (MODEL.md §4).
    pub sub_step: f64,
}

/// Most RK4 sub-steps one integration takes (MODEL.md §4).
pub const MAX_SUB_STEPS: u32 = 256;

impl Default for JilesAtherton {
    fn default() -> Self {
        JilesAtherton {
            alpha: 0.15,
            c: 0.20,
            a: 9.94e4,
            k: 5.16e4,
            ms: 2.02e6,
            sub_step: 200.0,
        }
    }
}

/// The anhysteretic magnetisation at one `H_eff` (eq. 21): `M_an = M_s L(H_eff / a)` (A/m) and
/// `dM_an/dH_eff = (M_s / a) L'(H_eff / a)` (-). It depends on `H_eff` only, not on `M`, so a
/// solve evaluates it once per distinct `H_eff` (one Langevin evaluation each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anhysteretic {
    /// `M_an` (A/m).
    pub m_an: f64,
    /// `dM_an/dH_eff` (-).
    pub dm_an: f64,
}

impl JilesAtherton {
    /// `M_an` and its slope at `h_eff` (one Langevin evaluation). The argument is
    /// `h_eff (1 / a)`: the reciprocal is the same for every evaluation of a case.
    #[inline]
    pub(crate) fn anhysteretic(&self, h_eff: f64) -> Anhysteretic {
        let (l, dl) = langevin(h_eff * (1.0 / self.a));
        Anhysteretic {
            m_an: self.ms * l,
            dm_an: self.ms / self.a * dl,
        }
    }

    /// `X = dM/dH_eff` at `M` moving in direction `delta` (+1 or -1), eq. (19), from the
    /// anhysteretic values `an` at the same `H_eff`.
    ///
    /// Evaluated in the module doc's form, `diff = M_an - M`. With `delta* = 0` the
    /// irreversible term is `0 diff`, a signed zero (or NaN for a non-finite `diff`).
    #[inline]
    pub fn slope(&self, an: Anhysteretic, m: f64, delta: f64) -> f64 {
        let diff = an.m_an - m;
        if diff * delta > 0.0 {
            self.c * an.dm_an + diff * (delta / self.k)
        } else {
            self.c * an.dm_an + 0.0 * diff
        }
    }

    /// Number of RK4 sub-steps from `H_eff0` to `H_eff1`.
    #[inline]
    ///
    /// A span no wider than one sub-step is 1 without the division (`|d| <= w` gives
    /// `|d|/w <= 1`, so the same count).
    pub fn sub_steps(&self, h_eff0: f64, h_eff1: f64) -> u32 {
        let span = (h_eff1 - h_eff0).abs();
        if span <= self.sub_step {
            return 1;
        }
        let n = (span / self.sub_step).ceil();
        n.clamp(1.0, MAX_SUB_STEPS as f64) as u32
    }

    /// Integrates `M` from `(H_eff0, M0)` to `H_eff1` in one direction; `an0` is
    /// [`JilesAtherton::anhysteretic`] at `H_eff0` (shared by every Newton trial of a solve).
    ///
    /// Returns `(M1, X, n_sub)` with `X` the last stage slope (the Newton derivative of the
    /// solve) and `n_sub` the RK4 sub-steps taken. For `H_eff1 == H_eff0` it returns `M0`, the
    /// slope in direction `delta_if_equal` and 0 sub-steps.
    ///
    /// Sub-step j runs from `he = H_eff0 + j step` to `H_eff0 + (j + 1) step` (both spelled
    /// so); k2 and k3 share the anhysteretic values at `he + step/2`, and k1 takes those of the
    /// previous sub-step's k4 (or `an0`), so a sub-step takes two Langevin evaluations.
    #[inline]
    pub fn integrate(
        &self,
        h_eff0: f64,
        an0: Anhysteretic,
        m0: f64,
        h_eff1: f64,
        delta_if_equal: f64,
    ) -> (f64, f64, u32) {
        if h_eff1 == h_eff0 {
            return (m0, self.slope(an0, m0, delta_if_equal), 0);
        }
        let delta = if h_eff1 > h_eff0 { 1.0 } else { -1.0 };
        let n_sub = self.sub_steps(h_eff0, h_eff1);
        // (x / 1 is x: one sub-step needs no division)
        let step = if n_sub > 1 {
            (h_eff1 - h_eff0) / n_sub as f64
        } else {
            h_eff1 - h_eff0
        };
        let mut m = m0;
        let mut k4 = 0.0;
        let mut an_start = an0;
        for j in 0..n_sub {
            let he = h_eff0 + j as f64 * step;
            let k1 = self.slope(an_start, m, delta);
            let an_mid = self.anhysteretic(he + 0.5 * step);
            let k2 = self.slope(an_mid, m + 0.5 * step * k1, delta);
            let k3 = self.slope(an_mid, m + 0.5 * step * k2, delta);
            // the end of sub-step j is spelled as the start of sub-step j + 1
            let an_end = self.anhysteretic(h_eff0 + (j + 1) as f64 * step);
            k4 = self.slope(an_end, m + step * k3, delta);
            m += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            an_start = an_end;
        }
        (m, k4, n_sub)
    }
}

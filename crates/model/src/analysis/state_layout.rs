//! The state layout of the extended linear model (issue 14 and MODEL.md §3b-§3c): where the
//! chain's lag states and the controller elements' states sit beside the rotor's `q`, `q'` and
//! the derivative filters `z` ([`Layout`]), how the delay enters ([`Delay`]), and the small
//! helpers that write a linear combination of states into a row of the system matrix
//! ([`Combo`], [`add_row`], [`scaled`], [`re`]). The lowest of the linear model's files: both
//! [`super::linear_controls`] (the controller's rows) and [`super::linear_chain`] (the chain's
//! rows and the whole matrix) build on it.

use crate::case::Case;
use nalgebra::{Complex, DMatrix};

/// How the delay enters a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Delay {
    /// Pade (2,2) states (a real matrix: eigenvalues).
    Pade,
    /// The exact factor at frequency `w` (rad/s): `e^{-j w t_d}` (frequency response).
    Exact(f64),
}

/// Whether the linear analysis of `case` needs the extended model: a lag of the chain (a
/// sensor low-pass, a delay or an amplifier lag) or a controller element of MODEL.md §3c
/// ([`super::linear_controls`]).
pub(crate) fn extended(case: &Case) -> bool {
    let c = &case.chain;
    c.sensor_w_rad_s > 0.0 || c.n_delay > 0 || c.amp_w_rad_s > 0.0 || !case.control.is_pd()
}

/// Where the states of the extended model sit: `q`, `q'`, the filter states `z` (one per
/// loop, or per mode with modal gains), then per loop a block `[s_m][v1, v2][n1, n2][w][i_d]`
/// of the elements that are on, then one cross-feedback filter state per plane. The notch and
/// the cross-feedback are inert at `omega = 0` and have no states there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    /// Generalised coordinates (2 per plane).
    pub(crate) nq: usize,
    pub(crate) per_loop: usize,
    pub(crate) sensor: bool,
    pub(crate) pade: bool,
    pub(crate) notch: bool,
    pub(crate) integral: bool,
    pub(crate) amp: bool,
    pub(crate) cross: bool,
}

impl Layout {
    /// The layout of `case`'s model on `planes` planes at `omega` (rad/s) in `delay` form.
    pub(crate) fn new(case: &Case, planes: usize, omega: f64, delay: Delay) -> Layout {
        let (c, k) = (&case.chain, &case.control);
        let sensor = c.sensor_w_rad_s > 0.0;
        let pade = c.n_delay > 0 && delay == Delay::Pade;
        let notch = k.notch_gain_per_s != 0.0 && omega > 0.0;
        let integral = k.i_gain_a_per_m_s != 0.0;
        let amp = c.amp_w_rad_s > 0.0;
        let cross = k.cross_feedback != 0.0 && omega > 0.0 && planes == 2;
        Layout {
            nq: 2 * planes,
            per_loop: sensor as usize
                + 2 * pade as usize
                + 2 * notch as usize
                + integral as usize
                + amp as usize,
            sensor,
            pade,
            notch,
            integral,
            amp,
            cross,
        }
    }

    /// Number of states.
    pub(crate) fn n(&self) -> usize {
        3 * self.nq + self.per_loop * self.nq + if self.cross { self.nq / 2 } else { 0 }
    }

    /// The filter state `z` of loop (or mode) `j`.
    pub(crate) fn z(&self, j: usize) -> usize {
        2 * self.nq + j
    }

    pub(crate) fn block(&self, j: usize) -> usize {
        3 * self.nq + self.per_loop * j
    }

    pub(crate) fn sensor(&self, j: usize) -> usize {
        self.block(j)
    }

    pub(crate) fn pade(&self, j: usize) -> usize {
        self.sensor(j) + self.sensor as usize
    }

    /// The notch states `(n1, n2)` of loop `j` start here.
    pub(crate) fn notch(&self, j: usize) -> usize {
        self.pade(j) + 2 * self.pade as usize
    }

    /// The integral state `w` of loop (or mode) `j`.
    pub(crate) fn integral(&self, j: usize) -> usize {
        self.notch(j) + 2 * self.notch as usize
    }

    pub(crate) fn amp(&self, j: usize) -> usize {
        self.integral(j) + self.integral as usize
    }

    /// The cross-feedback's filter state of plane `pl`.
    pub(crate) fn cross(&self, pl: usize) -> usize {
        3 * self.nq + self.per_loop * self.nq + pl
    }
}

/// Number of states of the extended model on `planes` planes at `omega` (rad/s).
pub(crate) fn n_states(case: &Case, planes: usize, omega: f64, delay: Delay) -> usize {
    Layout::new(case, planes, omega, delay).n()
}

/// A linear combination of states.
pub(crate) type Combo = Vec<(usize, Complex<f64>)>;

pub(crate) fn scaled(c: &Combo, k: Complex<f64>) -> Combo {
    c.iter().map(|&(i, v)| (i, v * k)).collect()
}

pub(crate) fn add_row(a: &mut DMatrix<Complex<f64>>, row: usize, c: &Combo, k: Complex<f64>) {
    for &(i, v) in c {
        a[(row, i)] += v * k;
    }
}

pub(crate) fn re(x: f64) -> Complex<f64> {
    Complex::new(x, 0.0)
}

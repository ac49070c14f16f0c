//! Electromagnets of the radial bearings and their forces (paper eq. 14-17, 23, Table 3,
//! MODEL.md §4).
//!
//! One-dimensional magnetic circuit (stator reluctance neglected, eq. 15-16) gives the load
//! line of the rotor material (eq. 17):
//!
//! ```text
//! B = mu0 N i / (2 g) - mu0 (l_r / (2 g)) H_r
//! ```
//!
//! i.e. the [`Line`] `(1 + lambda) H + M = N i / (2 g)`, `lambda = l_r / (2 g)`. The magnet's
//! pull is the Maxwell stress over the pole area (eq. 23), `f_e = A_p B^2 / mu0`, and an axis
//! force is `f = f_e(+) - f_e(-)` (eq. 14). Per bearing four magnets sit at +x, +y, -x, -y
//! (index p = 0..3); the + magnet of an axis has gap `g0 - s`, the - magnet `g0 + s`, so the +
//! magnet pulls towards +s.

use crate::physics::material::{Line, MU0};

/// Electromagnet geometry (Table 3). Defaults are the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Electromagnet {
    /// Pole area `A_p` (m^2); default 2010e-6.
    pub a_p_m2: f64,
    /// Nominal gap `g0` (m); default 0.8e-3.
    pub g0_m: f64,
    /// Flux path length in the rotor `l_r` (m); default 36e-3.
    pub l_r_m: f64,
    /// Turns per electromagnet `N` (-); default 174.
    pub turns: f64,
}

impl Default for Electromagnet {
    fn default() -> Self {
        Electromagnet {
            a_p_m2: 2010e-6,
            g0_m: 0.8e-3,
            l_r_m: 36e-3,
            turns: 174.0,
        }
    }
}

impl Electromagnet {
    /// The load line (eq. 17) of a magnet with gap `g` (m) carrying current `i` (A).
    #[inline]
    pub(crate) fn load_line(&self, g: f64, i: f64) -> Line {
        let lambda = self.l_r_m / (2.0 * g);
        Line {
            w_h: 1.0 + lambda,
            w_m: 1.0,
            t: self.turns * i / (2.0 * g),
        }
    }

    /// Pull `f_e = A_p B^2 / mu0` (N) at flux density `b` (T), eq. (23).
    #[inline]
    pub fn force(&self, b: f64) -> f64 {
        self.a_p_m2 * b * b / MU0
    }
}

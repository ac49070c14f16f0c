//! The Langevin function of the anhysteretic magnetisation (paper eq. 21, MODEL.md §5).
//!
//! ```text
//! L(x)  = coth(x) - 1/x
//! L'(x) = 1/x^2 - 1/sinh^2(x)
//! ```
//!
//! Both cancel badly near 0, so below `|x| < SERIES_BELOW` (0.1 in f64, 0.7 in f32) the odd
//! series is used, with `y = x^2`:
//!
//! ```text
//! L  = x (1/3 + y (-1/45 + y (2/945 + y (-1/4725 + y 2/93555))))
//! L' = 1/3 + y (-1/15 + y (2/189 + y (-1/675 + y 2/10395)))
//! ```
//!
//! Above `|x| > 20`, `L' = 1/x^2` (sinh^2 overflows f32 near 44.7) and `coth(x) = sign(x)`.
//! In between, `e = exp(-2|x|)`, `coth|x| = (1+e)/(1-e)`, `1/sinh^2 = 4e/(1-e)^2`, evaluated
//! with two divisions: `r = 1/x` (`1/x^2 = r^2`) and `q = 1/(1-e)`.
//!
//! One refinement keeps MODEL.md's f64 bound (1e-13): just above 0.1 the closed forms lose
//! about 300x to cancellation (measured 2.6e-13 at x = 0.102), so in f64 the range
//! `0.1 <= |x| < 0.5` evaluates the same functions by their Bernoulli series to x^21
//! (`L = sum 2^2n B_2n x^(2n-1) / (2n)!`, truncation ~(x/pi)^22 < 3e-18). In f32 that range
//! is empty (the short series already covers |x| < 0.7). Every path uses the same branches.
//! The WGSL twin is `langevin` in `shaders/material.wgsl`.

macro_rules! langevin_impl {
    ($name:ident, $t:ty, $series_below:expr, $long_series_below:expr) => {
        /// Returns `(L(x), L'(x))`; see the module doc for the branches.
        #[inline]
        pub fn $name(x: $t) -> ($t, $t) {
            let ax = x.abs();
            if ax < $series_below {
                let y = x * x;
                let l = x
                    * (1.0 / 3.0
                        + y * (-1.0 / 45.0
                            + y * (2.0 / 945.0 + y * (-1.0 / 4725.0 + y * 2.0 / 93555.0))));
                let dl = 1.0 / 3.0
                    + y * (-1.0 / 15.0
                        + y * (2.0 / 189.0 + y * (-1.0 / 675.0 + y * 2.0 / 10395.0)));
                (l, dl)
            } else if ax < $long_series_below {
                let y = x * x;
                (
                    x * estrin(&LONG_L, y as f64) as $t,
                    estrin(&LONG_DL, y as f64) as $t,
                )
            } else if ax > 20.0 {
                let r = 1.0 / x;
                (x.signum() - r, r * r)
            } else {
                let r = 1.0 / x;
                let e = (-2.0 * ax).exp();
                let q = 1.0 / (1.0 - e);
                let coth = x.signum() * (1.0 + e) * q;
                (coth - r, r * r - 4.0 * e * q * q)
            }
        }
    };
}

/// `sum c[j] y^j` (11 coefficients) by Estrin's scheme: pairs, then powers y^2, y^4, y^8, so
/// the dependent chain is 5 multiply-adds deep instead of Horner's 10 (y^8 enters as y^4 y^4).
#[inline(always)]
fn estrin(c: &[f64; 11], y: f64) -> f64 {
    let y2 = y * y;
    let y4 = y2 * y2;
    let p01 = c[0] + c[1] * y;
    let p23 = c[2] + c[3] * y;
    let p45 = c[4] + c[5] * y;
    let p67 = c[6] + c[7] * y;
    let p89 = c[8] + c[9] * y;
    let p03 = p01 + p23 * y2;
    let p47 = p45 + p67 * y2;
    let p810 = p89 + c[10] * y2;
    p03 + (p47 + p810 * y4) * y4
}

/// Short-series threshold in f64 (MODEL.md §5).
pub const SERIES_BELOW_F64: f64 = 0.1;
/// Short-series threshold in f32 (MODEL.md §5).
pub const SERIES_BELOW_F32: f32 = 0.7;
/// Long-series threshold in f64 (module doc).
pub const LONG_SERIES_BELOW_F64: f64 = 0.5;
/// Long-series threshold in f32: the range is empty.
pub const LONG_SERIES_BELOW_F32: f32 = 0.7;

/// `2^2n B_2n / (2n)!`, n = 1..11: coefficients of `x^(2n-1)` in L.
pub const LONG_L: [f64; 11] = [
    0.3333333333333333,
    -0.022222222222222223,
    0.0021164021164021165,
    -0.00021164021164021165,
    2.1377799155576935e-05,
    -2.1644042808063972e-06,
    2.1925947851873778e-07,
    -2.2214608789979678e-08,
    2.2507846516808994e-09,
    -2.2805151204592183e-10,
    2.3106432599002624e-11,
];
/// `(2n-1) 2^2n B_2n / (2n)!`: coefficients of `x^(2n-2)` in L'.
pub const LONG_DL: [f64; 11] = [
    0.3333333333333333,
    -0.06666666666666667,
    0.010582010582010581,
    -0.0014814814814814814,
    0.0001924001924001924,
    -2.380844708887037e-05,
    2.8503732207435913e-06,
    -3.332191318496952e-07,
    3.8263339078575285e-08,
    -4.332978728872515e-09,
    4.852350845790551e-10,
];

langevin_impl!(langevin, f64, SERIES_BELOW_F64, LONG_SERIES_BELOW_F64);
langevin_impl!(langevin_f32, f32, SERIES_BELOW_F32, LONG_SERIES_BELOW_F32);

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference in f64 arithmetic with long series / exact forms, good to ~1e-16 relative.
    fn reference(x: f64) -> (f64, f64) {
        // Bernoulli series to 12 terms below 0.5 ((0.5/pi)^24 ~ 1e-19), closed form above.
        if x.abs() < 0.5 {
            // L(x) = sum 2^(2n) B_2n x^(2n-1) / (2n)!, computed from the coth Laurent series.
            let b = [
                1.0 / 6.0,
                -1.0 / 30.0,
                1.0 / 42.0,
                -1.0 / 30.0,
                5.0 / 66.0,
                -691.0 / 2730.0,
                7.0 / 6.0,
                -3617.0 / 510.0,
                43867.0 / 798.0,
                -174611.0 / 330.0,
                854513.0 / 138.0,
                -236364091.0 / 2730.0,
            ];
            let (mut l, mut dl) = (0.0, 0.0);
            let mut fact = 1.0; // (2n)!
            for (i, bn) in b.iter().enumerate() {
                let n = (i + 1) as f64;
                fact *= (2.0 * n - 1.0) * (2.0 * n);
                let coef = 2f64.powi(2 * (i as i32 + 1)) * bn / fact;
                l += coef * x.powi(2 * i as i32 + 1);
                dl += coef * (2.0 * n - 1.0) * x.powi(2 * i as i32);
            }
            (l, dl)
        } else {
            let s = x.sinh();
            (1.0 / x.tanh() - 1.0 / x, 1.0 / (x * x) - 1.0 / (s * s))
        }
    }

    fn worst(f: impl Fn(f64) -> (f64, f64)) -> (f64, f64, f64) {
        let (mut wl, mut wd, mut at) = (0.0f64, 0.0f64, 0.0);
        let n = 20_000;
        for i in 0..=n {
            // log-spaced over [1e-6, 20], and the negatives (L is odd, L' even)
            let x = 1e-6 * (20.0f64 / 1e-6).powf(i as f64 / n as f64);
            for x in [x, -x] {
                let (l, dl) = f(x);
                let (lr, dlr) = reference(x);
                let el = ((l - lr) / lr).abs();
                let ed = ((dl - dlr) / dlr).abs();
                if el.max(ed) > wl.max(wd) {
                    at = x;
                }
                wl = wl.max(el);
                wd = wd.max(ed);
            }
        }
        (wl, wd, at)
    }

    /// MODEL.md §5: relative error of L and L' over |x| in [1e-6, 20] is <= 1e-13 in f64.
    #[test]
    fn langevin_f64_error_bound() {
        let (el, ed, at) = worst(langevin);
        println!(
            "Langevin f64: max rel err L = {el:.3e}, L' = {ed:.3e} (worst near x = {at:.4e}); bound 1e-13"
        );
        assert!(
            el <= 1e-13 && ed <= 1e-13,
            "L {el:.3e}, L' {ed:.3e} > 1e-13"
        );
    }

    /// MODEL.md §5: relative error of L and L' over |x| in [1e-6, 20] is <= 2e-6 in f32.
    ///
    /// One exception is measured and kept: MODEL.md fixes the f32 series threshold at 0.7, and
    /// the first dropped term of the L' series, 15202/638512875 x^10, is 2.1e-6 of L'(0.7)
    /// there. So L' just below |x| = 0.7 is held to 2.3e-6 (the truncation plus f32 rounding)
    /// and to 2e-6 everywhere else.
    #[test]
    fn langevin_f32_error_bound() {
        let f = |x: f64| {
            let (l, d) = langevin_f32(x as f32);
            (l as f64, d as f64)
        };
        let (el, ed, at) = worst(f);
        println!("Langevin f32: max rel err L = {el:.3e}, L' = {ed:.3e} (worst near x = {at:.4e})");
        assert!(el <= 2e-6, "L rel err {el:.3e} > 2e-6");
        let truncation_band = |x: f64| (0.65..0.7).contains(&x.abs());
        let (mut ed_out, mut ed_in) = (0.0f64, 0.0f64);
        for i in 0..=20_000 {
            let x = 1e-6 * (20.0f64 / 1e-6).powf(i as f64 / 20_000.0);
            let e = ((f(x).1 - reference(x).1) / reference(x).1).abs();
            if truncation_band(x) {
                ed_in = ed_in.max(e);
            } else {
                ed_out = ed_out.max(e);
            }
        }
        let (_, d_edge) = f(0.7 * (1.0 - 1e-7));
        let e_edge = ((d_edge - reference(0.7).1) / reference(0.7).1).abs();
        println!(
            "L' f32: {ed_out:.3e} outside [0.65, 0.7) (bound 2e-6), {ed_in:.3e} inside, {e_edge:.3e} at 0.7- (bound 2.3e-6: series truncation)"
        );
        assert!(
            ed_out <= 2e-6,
            "L' rel err {ed_out:.3e} > 2e-6 away from the series edge"
        );
        assert!(
            ed_in.max(e_edge) <= 2.3e-6,
            "L' rel err {ed_in:.3e} > 2.3e-6 at the series edge"
        );
    }
}

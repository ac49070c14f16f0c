//! One-dimensional searches for the largest value of a function on an interval, shared by the
//! linear model's peak searches over frequency and speed:
//!
//! - [`golden_max`]: a golden section of a fixed 24 steps (26 evaluations), the bracket shrinking
//!   by `(sqrt 5 - 1)/2` a step; the sampled definition of the worst case over a speed range.
//! - [`brent_max`]: Brent's method (Brent 1973, ch. 5, the bounded form) to an absolute
//!   tolerance, at most [`MAX_EVALS`] evaluations.
//! - [`brent_root`]: Brent's zero finder (Brent 1973, ch. 4, `zero`) on a bracket with a sign
//!   change: inverse quadratic interpolation or the secant, a bisection whenever the step would
//!   leave the bracket or shrink it too slowly; the Campbell diagram's engine-order crossings.

/// Most evaluations of one Brent search (and most steps of one climb of the speed range's
/// followed maxima).
pub(crate) const MAX_EVALS: usize = 200;

/// Golden section (24 steps) for the largest `f` on `(a, b)`; `(best, best_x)` is the sample
/// it starts from, kept when nothing larger is found. Returns `(max, where)`.
pub(crate) fn golden_max(
    (a, b): (f64, f64),
    (mut best, mut best_x): (f64, f64),
    f: &dyn Fn(f64) -> f64,
) -> (f64, f64) {
    for (x, v) in golden_section((a, b), f, &|_, _, k| k < 24) {
        if v > best {
            best = v;
            best_x = x;
        }
    }
    (best, best_x)
}

/// The golden-section iteration for the largest `f` on `(a, b)`, shared by [`golden_max`]
/// (24 steps) and the frequency peak refinement of `linear_chain` (to a relative bracket): the
/// bracket shrinks by `(sqrt 5 - 1)/2` a step while `more(a, b, steps done)`. Returns the two
/// final interior points with their values, `[(x1, f1), (x2, f2)]`.
pub(crate) fn golden_section(
    (mut a, mut b): (f64, f64),
    f: &dyn Fn(f64) -> f64,
    more: &dyn Fn(f64, f64, usize) -> bool,
) -> [(f64, f64); 2] {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut steps = 0;
    while more(a, b, steps) {
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
        steps += 1;
    }
    [(x1, f1), (x2, f2)]
}

/// Brent's method for the largest `f` on `[a, b]` to the absolute tolerance `xatol` (plus
/// `1.5e-8 |x|`), at most [`MAX_EVALS`] evaluations: parabolic interpolation through the best
/// three points, a golden-section step into the larger part when the parabola's step is not
/// accepted (Brent 1973, ch. 5, the bounded form). Returns `(max, where)`.
pub(crate) fn brent_max(
    f: &mut dyn FnMut(f64) -> f64,
    (mut a, mut b): (f64, f64),
    xatol: f64,
) -> (f64, f64) {
    let sqrt_eps = f64::EPSILON.sqrt();
    let cgold = 0.5 * (3.0 - 5f64.sqrt());
    let mut g = |x: f64| {
        let v = f(x);
        if v.is_nan() { f64::NEG_INFINITY } else { -v }
    };
    let x0 = a + cgold * (b - a);
    let (mut v, mut w, mut x) = (x0, x0, x0);
    let mut fx = g(x);
    let (mut fv, mut fw) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..MAX_EVALS {
        let xm = 0.5 * (a + b);
        let tol1 = sqrt_eps * x.abs() + xatol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_old = e;
            e = d;
            if p.abs() < (0.5 * q * e_old).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if xm >= x { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = cgold * e;
        }
        let u = x + if d.abs() >= tol1 { d } else { tol1.copysign(d) };
        let fu = g(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (-fx, x)
}

/// Brent's zero finder (Brent 1973, ch. 4) for `f(x) = 0` on `[a, b]` with `fa = f(a)` and
/// `fb = f(b)` of opposite signs (or one of them 0), to the absolute tolerance `xatol` (plus
/// `2 eps |x|`), at most [`MAX_EVALS`] evaluations. A NaN value of `f` stops the search: NaN.
pub(crate) fn brent_root(
    f: &mut dyn FnMut(f64) -> f64,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    xatol: f64,
) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..MAX_EVALS {
        if fb.is_nan() {
            return f64::NAN;
        }
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xatol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let (qa, r) = (fa / fc, fb / fc);
                (
                    s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brent's zero finder against closed forms: the root of `x^3 - 2` (2^(1/3)) and of
    /// `cos x - x` (the Dottie number 0.7390851332151607), each to 1e-12, with the count of
    /// evaluations printed.
    #[test]
    fn brent_root_finds_closed_form_roots() {
        for (name, f, (a, b), want) in [
            (
                "x^3 - 2",
                (|x: f64| x * x * x - 2.0) as fn(f64) -> f64,
                (0.0, 3.0),
                2f64.cbrt(),
            ),
            (
                "cos x - x",
                |x: f64| x.cos() - x,
                (0.0, 2.0),
                0.739_085_133_215_160_7,
            ),
        ] {
            let mut n = 0;
            let mut g = |x: f64| {
                n += 1;
                f(x)
            };
            let r = brent_root(&mut g, (a, f(a)), (b, f(b)), 1e-13);
            println!("{name}: root {r:.15} in {n} evaluations, expected {want:.15}");
            assert!((r - want).abs() < 1e-12, "{name}: {r} vs {want}");
            assert!(n < 40);
        }
    }
}

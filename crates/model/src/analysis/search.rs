//! One-dimensional searches for the largest value of a function on an interval, shared by the
//! linear model's peak searches over frequency and speed:
//!
//! - [`golden_max`]: a golden section of a fixed 24 steps (26 evaluations), the bracket shrinking
//!   by `(sqrt 5 - 1)/2` a step; the sampled definition of the worst case over a speed range.
//! - [`brent_max`]: Brent's method (Brent 1973, ch. 5, the bounded form) to an absolute
//!   tolerance, at most [`MAX_EVALS`] evaluations.

/// Most evaluations of one Brent search (and most steps of one climb of the speed range's
/// followed maxima).
pub(crate) const MAX_EVALS: usize = 200;

/// Golden section (24 steps) for the largest `f` on `(a, b)`; `(best, best_x)` is the sample
/// it starts from, kept when nothing larger is found. Returns `(max, where)`.
pub(crate) fn golden_max(
    (mut a, mut b): (f64, f64),
    (mut best, mut best_x): (f64, f64),
    f: &dyn Fn(f64) -> f64,
) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..24 {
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
    }
    for (x, v) in [(x1, f1), (x2, f2)] {
        if v > best {
            best = v;
            best_x = x;
        }
    }
    (best, best_x)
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

// Elementary functions the f64 kernel brings itself: GLSL.std.450 exp, sin, cos, tanh and atan2 are 32-bit
// only (GPU-NOTES.md). The CPU twin uses Rust's f64 exp/cos/sin, which agree with these to
// ~1 ulp.

// The kernel calls exp_real, cos_sin_real, tanh_real and atan2_real; the f32 header maps them
// to the built-ins (exp, cos, sin, tanh, atan2: 32-bit GLSL.std.450, fast), the f64 header to
// exp_poly, cos_sin_poly, tanh_poly and atan2_poly below.

// exp(x) by x = k ln2 + r, |r| <= ln2/2, a degree-13 Taylor polynomial (error < 4e-18), and
// ldexp (exact). Used for x in [-40, 0] (the Langevin closed form).
fn exp_poly(x: real) -> real {
    let k = round(x * 1.4426950408889634);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    var p: real = 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    return ldexp(p, i32(k));
}

// (cos x, sin x) for x >= 0 of a few turns: x = k pi/2 + r, |r| <= pi/4, Taylor to r^18.
fn cos_sin_poly(x: real) -> vec2<real> {
    let k = round(x * 0.6366197723675814);
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let y = r * r;
    var s: real = -1.0 / 121645100408832000.0;
    s = s * y + 1.0 / 355687428096000.0;
    s = s * y - 1.0 / 1307674368000.0;
    s = s * y + 1.0 / 6227020800.0;
    s = s * y - 1.0 / 39916800.0;
    s = s * y + 1.0 / 362880.0;
    s = s * y - 1.0 / 5040.0;
    s = s * y + 1.0 / 120.0;
    s = s * y - 1.0 / 6.0;
    s = r + r * y * s;
    var c: real = 1.0 / 6402373705728000.0;
    c = c * y - 1.0 / 20922789888000.0;
    c = c * y + 1.0 / 87178291200.0;
    c = c * y - 1.0 / 479001600.0;
    c = c * y + 1.0 / 3628800.0;
    c = c * y - 1.0 / 40320.0;
    c = c * y + 1.0 / 720.0;
    c = c * y - 1.0 / 24.0;
    c = c * y + 0.5;
    c = 1.0 - y * c;
    let quadrant = u32(i32(k) & 3);
    switch quadrant {
        case 0u: { return vec2<real>(c, s); }
        case 1u: { return vec2<real>(-s, c); }
        case 2u: { return vec2<real>(-c, -s); }
        default: { return vec2<real>(s, -c); }
    }
}

// exp(x) - 1 for |x| <= 0.35 by its Taylor polynomial to x^14 (error < 2e-19): no
// cancellation near 0, where exp_poly(x) - 1 would lose the low digits.
fn expm1_small(x: real) -> real {
    var p: real = 1.0 / 87178291200.0;
    p = p * x + 1.0 / 6227020800.0;
    p = p * x + 1.0 / 479001600.0;
    p = p * x + 1.0 / 39916800.0;
    p = p * x + 1.0 / 3628800.0;
    p = p * x + 1.0 / 362880.0;
    p = p * x + 1.0 / 40320.0;
    p = p * x + 1.0 / 5040.0;
    p = p * x + 1.0 / 720.0;
    p = p * x + 1.0 / 120.0;
    p = p * x + 1.0 / 24.0;
    p = p * x + 1.0 / 6.0;
    p = p * x + 0.5;
    p = p * x + 1.0;
    return p * x;
}

// tanh(x) = -expm1(-2|x|) / (2 + expm1(-2|x|)) with the sign of x; +-1 beyond |x| = 20
// (1 - tanh(20) = 8e-18 is below half an f64 ulp of 1). Friction regularisation of MODEL.md §11.
fn tanh_poly(x: real) -> real {
    let ax = abs(x);
    if ax > 20.0 {
        return sign(x);
    }
    var em: real;
    if ax < 0.17 {
        em = expm1_small(-2.0 * ax);
    } else {
        em = exp_poly(-2.0 * ax) - 1.0;
    }
    return sign(x) * (-em / (2.0 + em));
}

// atan(t) for 0 <= t <= 1: t > tan(pi/8) shifted by pi/4 ((t - 1)/(t + 1)), then halved once
// (u / (1 + sqrt(1 + u^2)), |u| <= 0.2), an odd Taylor polynomial to u^25 (error < 2e-19).
fn atan01(t: real) -> real {
    var base: real = 0.0;
    var u = t;
    if t > 0.41421356237309503 {
        base = 0.25 * PI;
        u = (t - 1.0) / (t + 1.0);
    }
    let h = u / (1.0 + sqrt(1.0 + u * u));
    let y = h * h;
    var p: real = 1.0 / 25.0;
    p = -p * y + 1.0 / 23.0;
    p = -p * y + 1.0 / 21.0;
    p = -p * y + 1.0 / 19.0;
    p = -p * y + 1.0 / 17.0;
    p = -p * y + 1.0 / 15.0;
    p = -p * y + 1.0 / 13.0;
    p = -p * y + 1.0 / 11.0;
    p = -p * y + 1.0 / 9.0;
    p = -p * y + 1.0 / 7.0;
    p = -p * y + 1.0 / 5.0;
    p = -p * y + 1.0 / 3.0;
    p = -p * y + 1.0;
    return base + 2.0 * h * p;
}

// atan2(y, x) in (-pi, pi] (0 at the origin), from atan01 of the smaller over the larger
// magnitude. The whirl angle of MODEL.md §11.
fn atan2_poly(y: real, x: real) -> real {
    let ax = abs(x);
    let ay = abs(y);
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    var a: real;
    if ay > ax {
        a = 0.5 * PI - atan01(ax / ay);
    } else {
        a = atan01(ay / ax);
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 {
        a = -a;
    }
    return a;
}

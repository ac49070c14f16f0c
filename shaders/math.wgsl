// Elementary functions the f64 kernel brings itself: GLSL.std.450 exp, sin and cos are 32-bit
// only (GPU-NOTES.md). The CPU twin uses Rust's f64 exp/cos/sin, which agree with these to
// ~1 ulp.

// The kernel calls exp_real and cos_sin_real; the f32 header maps them to the built-ins
// (exp, cos, sin: 32-bit GLSL.std.450, fast), the f64 header to exp_poly and cos_sin_poly below.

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

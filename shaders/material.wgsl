// Rotor material and the operating-point solve. CPU twins: `src/physics/material/langevin.rs`
// (`langevin`), `jiles_atherton.rs` (`anhysteretic`, `slope`, `sub_steps`, `integrate`) and `mod.rs`
// (`bracket`, `solve_ja`, `solve_operating_point`). Equations: MODEL.md §4-5, paper eq. 17-21.

// LONG_L and LONG_DL, the long series' coefficients (f64 only), come from the header
// (src/gpu/shader.rs, from langevin.rs's tables).

// sum c[j] y^j by Estrin's scheme (pairs, then y^2 and y^4), as `estrin` in langevin.rs.
fn estrin(c: array<real, 11>, y: real) -> real {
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
    return p03 + (p47 + p810 * y4) * y4;
}

// (L(x), L'(x)): short series below SERIES_BELOW, long series below LONG_SERIES_BELOW (f64
// only; empty in f32), 1/x^2 above 20, closed forms in between.
fn langevin(x: real) -> vec2<real> {
    let ax = abs(x);
    if ax < SERIES_BELOW {
        let y = x * x;
        let l = x * (1.0 / 3.0 + y * (-1.0 / 45.0 + y * (2.0 / 945.0 + y * (-1.0 / 4725.0 + y * 2.0 / 93555.0))));
        let dl = 1.0 / 3.0 + y * (-1.0 / 15.0 + y * (2.0 / 189.0 + y * (-1.0 / 675.0 + y * 2.0 / 10395.0)));
        return vec2<real>(l, dl);
    } else if ax < LONG_SERIES_BELOW {
        let y = x * x;
        return vec2<real>(x * estrin(LONG_L, y), estrin(LONG_DL, y));
    } else if ax > 20.0 {
        let r = 1.0 / x;
        return vec2<real>(sign(x) - r, r * r);
    }
    let r = 1.0 / x;
    let e = exp_real(-2.0 * ax);
    let q = 1.0 / (1.0 - e);
    let coth = sign(x) * (1.0 + e) * q;
    return vec2<real>(coth - r, r * r - 4.0 * e * q * q);
}

// (M_an, dM_an/dH_eff) at H_eff, eq. (21): one Langevin evaluation; depends on H_eff only.
fn ja_anhysteretic(ja: Ja, h_eff: real) -> vec2<real> {
    let ld = langevin(h_eff * (1.0 / ja.a));
    return vec2<real>(ja.ms * ld.x, ja.ms / ja.a * ld.y);
}

// X = dM/dH_eff at M moving in direction delta (+1 or -1), eq. (19), from the anhysteretic
// values `an` = (M_an, dM_an/dH_eff) at the same H_eff.
fn ja_slope(ja: Ja, an: vec2<real>, m: real, delta: real) -> real {
    let m_an = an.x;
    let dm_an = an.y;
    // (1 - c)(M_an - M_irr) = M_an - M, with the same sign (1 - c > 0)
    let diff = m_an - m;
    // delta* = 0: the irreversible term is a signed zero (NaN for a non-finite diff)
    if diff * delta > 0.0 {
        return ja.c * dm_an + diff * (delta / ja.k);
    }
    return ja.c * dm_an + 0.0 * diff;
}

// A span no wider than one sub-step is 1 without the division (the same count).
fn ja_sub_steps(ja: Ja, h_eff0: real, h_eff1: real) -> u32 {
    let span = abs(h_eff1 - h_eff0);
    if span <= ja.sub_step {
        return 1u;
    }
    let n = ceil(span / ja.sub_step);
    return u32(clamp(n, 1.0, real(MAX_SUB_STEPS)));
}

// Integrates M from (H_eff0, M0) to H_eff1 in one direction with RK4 sub-steps; `an0` is
// ja_anhysteretic at H_eff0 (shared by the solve's trials). Returns (M1, last stage slope), or
// (M0, slope in direction delta_if_equal) when H_eff1 == H_eff0. k2 and k3 share the values
// at he + step/2; k1 takes those of the previous k4 (an0 in sub-step 0): two Langevin
// evaluations a sub-step.
fn ja_integrate(ja: Ja, h_eff0: real, an0: vec2<real>, m0: real, h_eff1: real, delta_if_equal: real) -> vec2<real> {
    if h_eff1 == h_eff0 {
        return vec2<real>(m0, ja_slope(ja, an0, m0, delta_if_equal));
    }
    let delta = select(real(-1.0), real(1.0), h_eff1 > h_eff0);
    let n_sub = ja_sub_steps(ja, h_eff0, h_eff1);
    // (x / 1 is x: one sub-step needs no division)
    var step = h_eff1 - h_eff0;
    if n_sub > 1u {
        step = step / real(n_sub);
    }
    var m = m0;
    var k4: real = 0.0;
    var an_start = an0;
    for (var j = 0u; j < n_sub; j++) {
        let he = h_eff0 + real(j) * step;
        let k1 = ja_slope(ja, an_start, m, delta);
        let an_mid = ja_anhysteretic(ja, he + 0.5 * step);
        let k2 = ja_slope(ja, an_mid, m + 0.5 * step * k1, delta);
        let k3 = ja_slope(ja, an_mid, m + 0.5 * step * k2, delta);
        // the end of sub-step j is spelled as the start of sub-step j + 1
        let an_end = ja_anhysteretic(ja, h_eff0 + real(j + 1u) * step);
        k4 = ja_slope(ja, an_end, m + step * k3, delta);
        m += step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        an_start = an_end;
    }
    return vec2<real>(m, k4);
}

fn solve_scale(line: Line, h: real, m: real) -> real {
    return abs(line.t) + line.w_h * abs(h) + line.w_m * abs(m);
}

// The safeguarded Newton solve on H_eff (MODEL.md §4), from the committed state (h0, m0).
fn solve_ja(ja: Ja, h0: real, m0: real, line: Line) -> Solve {
    let h_eff0 = h0 + ja.alpha * m0;
    let r0 = line.w_h * h0 + line.w_m * m0 - line.t;
    var out = Solve(h0, m0, true);
    if abs(r0) <= SOLVE_TOL * solve_scale(line, h0, m0) {
        return out;
    }
    // bracket: R >= 0 above (t + |w_m - alpha w_h| M_s) / w_h, mirror below
    let centre = line.t / line.w_h;
    let half = abs(line.w_m - ja.alpha * line.w_h) * BRACKET_MS_MARGIN * ja.ms / line.w_h;
    var lo = centre - half;
    var hi = centre + half;
    if r0 < 0.0 {
        lo = max(lo, h_eff0);
    } else {
        hi = min(hi, h_eff0);
    }
    let delta0 = select(real(-1.0), real(1.0), r0 < 0.0);
    let an0 = ja_anhysteretic(ja, h_eff0);
    let x0 = ja_slope(ja, an0, m0, delta0);
    var dr = line.w_h * (1.0 - ja.alpha * x0) + line.w_m * x0;
    var x = h_eff0;
    var r = r0;
    var best_abs_r = abs(r0);
    for (var it = 1u; it <= MAX_SOLVE_ITERATIONS; it++) {
        var xn = x - r / dr;
        if !(xn > lo && xn < hi) {
            xn = 0.5 * (lo + hi);
        }
        x = xn;
        let ms = ja_integrate(ja, h_eff0, an0, m0, x, delta0);
        let m = ms.x;
        let slope = ms.y;
        let h = x - ja.alpha * m;
        r = line.w_h * h + line.w_m * m - line.t;
        dr = line.w_h * (1.0 - ja.alpha * slope) + line.w_m * slope;
        if abs(r) < best_abs_r {
            best_abs_r = abs(r);
            out.h = h;
            out.m = m;
        }
        if abs(r) <= SOLVE_TOL * solve_scale(line, h, m) {
            out.h = h;
            out.m = m;
            return out;
        }
        if r < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        if hi - lo <= 4.0 * EPS * max(abs(lo), abs(hi)) {
            return out;
        }
    }
    out.converged = false;
    return out;
}

// Linear material closed form, or the Jiles-Atherton solve.
fn solve_operating_point(material: u32, mu_r: real, ja: Ja, h0: real, m0: real, line: Line) -> Solve {
    if material == 0u {
        let h = line.t / (line.w_h + line.w_m * (mu_r - 1.0));
        return Solve(h, (mu_r - 1.0) * h, true);
    }
    return solve_ja(ja, h0, m0, line);
}

//! The search methods of `[optimize]`: CMA-ES ([`CmaEs`]) and the Latin-hypercube baseline
//! ([`lhs_point`]), both in the unit box u ∈ [0, 1]^n of the normalised variables.
//!
//! CMA-ES follows N. Hansen, "The CMA Evolution Strategy: A Tutorial" (arXiv:1604.00772,
//! 2016), Table 1 and Fig. 7, with positive recombination weights only (the classic
//! (μ/μ_W, λ)-CMA-ES):
//! - λ = 4 + ⌊3 ln n⌋ (or `population`), μ = ⌊λ/2⌋, w'_i = ln((λ+1)/2) − ln i, w_i = w'_i / Σ w',
//!   μ_eff = 1 / Σ w_i²;
//! - c_σ = (μ_eff + 2)/(n + μ_eff + 5), d_σ = 1 + 2 max(0, √((μ_eff − 1)/(n + 1)) − 1) + c_σ,
//!   c_c = (4 + μ_eff/n)/(n + 4 + 2 μ_eff/n), c_1 = 2/((n + 1.3)² + μ_eff),
//!   c_μ = min(1 − c_1, 2 (μ_eff − 2 + 1/μ_eff)/((n + 2)² + μ_eff)),
//!   E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21n²));
//! - sampling: z_k ~ N(0, I), y_k = B D z_k, x_k = m + σ y_k (C = B D² Bᵀ, nalgebra
//!   `SymmetricEigen` each generation);
//! - selection: the candidates ranked best first (the caller's ranking), y_w = Σ_{i≤μ} w_i y_{i:λ};
//! - m ← m + σ y_w; p_σ ← (1 − c_σ) p_σ + √(c_σ (2 − c_σ) μ_eff) C^{−1/2} y_w;
//!   σ ← σ exp((c_σ/d_σ)(‖p_σ‖/E‖N(0, I)‖ − 1));
//!   h_σ = 1 if ‖p_σ‖/√(1 − (1 − c_σ)^{2(g+1)}) < (1.4 + 2/(n + 1)) E‖N(0, I)‖, else 0;
//!   p_c ← (1 − c_c) p_c + h_σ √(c_c (2 − c_c) μ_eff) y_w;
//!   C ← (1 + c_1 δ(h_σ) − c_1 − c_μ) C + c_1 p_c p_cᵀ + c_μ Σ w_i y_{i:λ} y_{i:λ}ᵀ with
//!   δ(h_σ) = (1 − h_σ) c_c (2 − c_c).
//!
//! Start: m = (½, …, ½), σ = `sigma0` (default 0.3 of each range), C = I.
//!
//! Bounds: a sampled x_k outside [0, 1] is *reflected* back (mirror at each face, period 2:
//! t = x mod 2, u = t for t ≤ 1 else 2 − t), and the step of the reflected point,
//! y_k = (u_k − m)/σ, is the one that enters the update (Hansen 2016, App. B: a repaired
//! solution used in the update), so the mean never leaves the box and an optimum on a bound is
//! approached from inside. Whole-number parameters are rounded when the case is made; the
//! search keeps the unrounded u.
//!
//! Random numbers: z_{g,k,d} = Φ^{−1}(u) with u a 53-bit uniform from the splitmix64 hash of
//! (seed, generation g, candidate k, coordinate d) ([`crate::uncertain::mix`]): a counter-based
//! generator, so generation g's candidates are a function of the seed and the rankings of
//! generations 0..g only: a resumed run rebuilds the same state by replaying them.
//!
//! "Converged": σ·√(max eig C) < `tol_x`: the search distribution's largest standard deviation
//! is below `tol_x` of every variable's (normalised) range.

use crate::uncertain::{mix, normal_quantile, permute};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// A 53-bit uniform number in (0, 1) of the hash of `parts`.
pub(crate) fn unit(parts: &[u64]) -> f64 {
    let mut h = 0x0123_4567_89AB_CDEFu64;
    for &p in parts {
        h = mix(h ^ mix(p.wrapping_add(0x9E37_79B9_7F4A_7C15)));
    }
    ((h >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

/// Reflects `x` into [0, 1] (mirror at 0 and 1, period 2).
pub fn reflect(x: f64) -> f64 {
    let t = x.rem_euclid(2.0);
    if t > 1.0 { 2.0 - t } else { t }
}

/// Point `k` of an `n_points`-point Latin hypercube in [0, 1]^`dims` of `seed`: coordinate d
/// is (π_d(k) + v)/N with π_d a keyed bijection of [0, N) (the Feistel permutation of the lhs
/// combine) and v a uniform jitter inside the stratum, so each coordinate's N strata are each
/// hit once.
pub fn lhs_point(k: u64, n_points: u64, dims: usize, seed: u64) -> Vec<f64> {
    (0..dims)
        .map(|d| {
            let key = mix(seed ^ mix(0x1a5_0000 + d as u64));
            (permute(k, n_points, key) as f64 + unit(&[key, k])) / n_points as f64
        })
        .collect()
}

/// The CMA-ES state (see the module docs for the equations).
#[derive(Debug, Clone)]
pub struct CmaEs {
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    chi_n: f64,
    mean: DVector<f64>,
    sigma: f64,
    c: DMatrix<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    b: DMatrix<f64>,
    d: DVector<f64>,
    seed: u64,
    generation: u64,
    /// The steps y_k of the last generation asked (reflected).
    steps: Vec<DVector<f64>>,
}

impl CmaEs {
    /// A fresh state in `n` dimensions, `lambda` candidates a generation, step `sigma0`.
    pub fn new(n: usize, lambda: usize, sigma0: f64, seed: u64) -> Self {
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let nf = n as f64;
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        CmaEs {
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n: nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf)),
            mean: DVector::from_element(n, 0.5),
            sigma: sigma0,
            c: DMatrix::identity(n, n),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            b: DMatrix::identity(n, n),
            d: DVector::from_element(n, 1.0),
            seed,
            generation: 0,
            steps: Vec::new(),
        }
    }

    /// The candidates of the next generation, in [0, 1]^n (reflected at the faces).
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        let g = self.generation;
        let mut out = Vec::with_capacity(self.lambda);
        self.steps.clear();
        for k in 0..self.lambda {
            let z = DVector::from_fn(self.n, |d, _| {
                normal_quantile(unit(&[self.seed, g, k as u64, d as u64]))
            });
            let y = &self.b * z.component_mul(&self.d);
            let u: Vec<f64> = (0..self.n)
                .map(|d| reflect(self.mean[d] + self.sigma * y[d]))
                .collect();
            let step = DVector::from_fn(self.n, |d, _| (u[d] - self.mean[d]) / self.sigma);
            self.steps.push(step);
            out.push(u);
        }
        out
    }

    /// Updates the state with the ranking `order` of the last generation (candidate indices,
    /// best first).
    pub fn tell(&mut self, order: &[usize]) {
        let nf = self.n as f64;
        let mut y_w = DVector::zeros(self.n);
        for (w, &k) in self.weights.iter().zip(order) {
            y_w += &self.steps[k] * *w;
        }
        self.mean += &y_w * self.sigma;
        let inv_sqrt = &self.b
            * DMatrix::from_diagonal(&self.d.map(|x| 1.0 / x.max(1e-300)))
            * self.b.transpose();
        let cs = self.c_sigma;
        self.p_sigma = &self.p_sigma * (1.0 - cs)
            + (&inv_sqrt * &y_w) * (cs * (2.0 - cs) * self.mu_eff).sqrt();
        let ps_norm = self.p_sigma.norm();
        let g1 = (self.generation + 1) as f64;
        let h_sigma = ps_norm / (1.0 - (1.0 - cs).powf(2.0 * g1)).sqrt()
            < (1.4 + 2.0 / (nf + 1.0)) * self.chi_n;
        let cc = self.c_c;
        let h = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = &self.p_c * (1.0 - cc) + &y_w * (h * (cc * (2.0 - cc) * self.mu_eff).sqrt());
        let delta = (1.0 - h) * cc * (2.0 - cc);
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, &k) in self.weights.iter().zip(order) {
            let y = &self.steps[k];
            rank_mu += y * y.transpose() * *w;
        }
        self.c = &self.c * (1.0 + self.c_1 * delta - self.c_1 - self.c_mu)
            + &self.p_c * self.p_c.transpose() * self.c_1
            + rank_mu * self.c_mu;
        self.sigma *= ((cs / self.d_sigma) * (ps_norm / self.chi_n - 1.0)).exp();
        self.eigen();
        self.generation += 1;
    }

    /// B and D of the current C (made symmetric first).
    fn eigen(&mut self) {
        let sym = (&self.c + self.c.transpose()) * 0.5;
        let e = SymmetricEigen::new(sym.clone());
        self.c = sym;
        self.b = e.eigenvectors;
        self.d = e.eigenvalues.map(|x| x.max(0.0).sqrt());
    }

    /// σ·√(max eig C): the largest standard deviation of the search distribution, in units
    /// of the normalised ranges.
    pub fn spread(&self) -> f64 {
        self.sigma * self.d.max()
    }

    /// The mean, in [0, 1]^n.
    pub fn mean(&self) -> Vec<f64> {
        self.mean.iter().copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hansen's Table 1 settings for n = 2 (λ = 6, μ = 3) against the values worked out by
    /// hand (4 decimals): w = 0.6370, 0.2846, 0.0784, μ_eff = 2.0286, c_σ = 0.4462,
    /// d_σ = 1 + c_σ (μ_eff < n + 2), c_c = 0.6246, c_1 = 0.1548, c_μ = 0.0579.
    #[test]
    fn settings_match_the_tutorial_for_n2() {
        let s = CmaEs::new(2, 6, 0.3, 1);
        let got = [
            s.weights[0],
            s.weights[1],
            s.weights[2],
            s.mu_eff,
            s.c_sigma,
            s.d_sigma,
            s.c_c,
            s.c_1,
            s.c_mu,
        ];
        let want = [
            0.6370, 0.2846, 0.0784, 2.0286, 0.4462, 1.4462, 0.6246, 0.1548, 0.0579,
        ];
        println!("n=2 settings: {got:.4?} (want {want:?})");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 6e-5, "{g} vs {w}");
        }
        assert!((s.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    /// The sphere Σ (u_d − 0.3)² in 4 dimensions: CMA-ES finds the centre to 1e-4 within 120
    /// generations, every candidate inside the box.
    #[test]
    fn sphere_converges_inside_the_box() {
        let mut s = CmaEs::new(4, 8, 0.3, 7);
        let f = |u: &[f64]| u.iter().map(|x| (x - 0.3).powi(2)).sum::<f64>();
        let mut g = 0;
        while s.spread() > 1e-6 && g < 400 {
            let xs = s.ask();
            assert!(xs.iter().flatten().all(|x| (0.0..=1.0).contains(x)));
            let mut order: Vec<usize> = (0..xs.len()).collect();
            order.sort_by(|&a, &b| f(&xs[a]).total_cmp(&f(&xs[b])));
            s.tell(&order);
            g += 1;
        }
        let m = s.mean();
        println!(
            "sphere: {g} generations, mean {m:?} (want 0.3 each), spread {}",
            s.spread()
        );
        assert!(m.iter().all(|x| (x - 0.3).abs() < 1e-4));
        assert!(g < 200);
    }

    /// The minimum of a monotone function on a bound: u_0 → 0 (reflection keeps it inside).
    #[test]
    fn optimum_on_a_bound() {
        let mut s = CmaEs::new(2, 6, 0.3, 3);
        let f = |u: &[f64]| u[0] + (u[1] - 0.6).powi(2);
        for _ in 0..150 {
            let xs = s.ask();
            let mut order: Vec<usize> = (0..xs.len()).collect();
            order.sort_by(|&a, &b| f(&xs[a]).total_cmp(&f(&xs[b])));
            s.tell(&order);
        }
        let m = s.mean();
        println!("bound: mean {m:?} (want [0, 0.6])");
        assert!(m[0] >= 0.0 && m[0] < 1e-3 && (m[1] - 0.6).abs() < 1e-2);
    }

    /// The Latin hypercube hits each of the N strata of every coordinate once.
    #[test]
    fn lhs_strata() {
        let n = 37;
        for d in 0..3 {
            let mut hit = vec![0; n as usize];
            for k in 0..n {
                hit[(lhs_point(k, n, 3, 5)[d] * n as f64) as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "coordinate {d}: {hit:?}");
        }
        assert_eq!(reflect(1.25), 0.75);
        assert_eq!(reflect(-0.25), 0.25);
        assert_eq!(reflect(2.5), 0.5);
    }
}

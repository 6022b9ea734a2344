//! CMA-ES (Hansen's covariance matrix adaptation evolution strategy) on
//! nalgebra, for a noisy, step-shaped objective in the unit cube.
//!
//! Why CMA-ES: the objective counts failed expectations (flat between
//! steps) plus a small slope, so gradients mean nothing; CMA-ES ranks
//! candidates only, learns the scale and correlation of the parameters
//! (a step size and its threshold trade off), and evaluates a whole
//! generation at once, which spreads over cores. Nelder-Mead, the other
//! candidate, is sequential and stalls on plateaus.
//!
//! Deterministic: the normal samples come from a ChaCha8 stream of the
//! seed, drawn in a fixed order before a generation is evaluated; the
//! caller evaluates in any order and returns the values by index. The
//! update follows Hansen's tutorial ("The CMA Evolution Strategy: A
//! Tutorial", 2016), with the mean's learning rate 1. Candidates outside
//! the cube are scored at their projection onto it, plus a penalty for
//! the distance, so the search comes back inside.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// The state of a search.
pub struct Cmaes {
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
    cov: DMatrix<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    generation: u64,
    rng: ChaCha8Rng,
    /// The last generation's steps `y = B D z`, to update from.
    steps: Vec<DVector<f64>>,
}

impl Cmaes {
    /// A search in `[0, 1]^n` from `start`, with step size `sigma`, a
    /// population of `lambda` (at least 4; `None`: 4 + 3 ln n, at least 8)
    /// and a seed.
    pub fn new(start: &[f64], sigma: f64, lambda: Option<usize>, seed: u64) -> Self {
        let n = start.len().max(1);
        let nf = n as f64;
        let lambda = population(n, lambda);
        let mu = lambda / 2;
        let raw: Vec<f64> = (0..mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - ((i + 1) as f64).ln())
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut mean = DVector::from_element(n, 0.5);
        for (m, s) in mean.iter_mut().zip(start) {
            *m = s.clamp(0.0, 1.0);
        }
        Cmaes {
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
            mean,
            sigma,
            cov: DMatrix::identity(n, n),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            generation: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            steps: Vec::new(),
        }
    }

    /// Candidates per generation.
    pub fn population(&self) -> usize {
        self.lambda
    }

    /// The current step size.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The mean, projected into the cube.
    pub fn mean(&self) -> Vec<f64> {
        self.mean.iter().map(|x| x.clamp(0.0, 1.0)).collect()
    }

    /// Sample the next generation: the candidates as drawn (maybe outside
    /// the cube; see [`project`]).
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        let (b, d) = self.eigen();
        let bd = &b * DMatrix::from_diagonal(&d);
        self.steps.clear();
        let mut out = Vec::with_capacity(self.lambda);
        for _ in 0..self.lambda {
            let z = DVector::from_iterator(self.n, (0..self.n).map(|_| normal(&mut self.rng)));
            let y = &bd * z;
            let x = &self.mean + &y * self.sigma;
            out.push(x.iter().copied().collect());
            self.steps.push(y);
        }
        out
    }

    /// Update from the values of the last generation's candidates, by
    /// index (lower is better; ties keep the sampling order).
    pub fn tell(&mut self, values: &[f64]) {
        if values.len() != self.steps.len() || self.steps.is_empty() {
            return;
        }
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&a, &b| {
            values
                .get(a)
                .unwrap_or(&f64::INFINITY)
                .total_cmp(values.get(b).unwrap_or(&f64::INFINITY))
        });
        let mut y_w = DVector::zeros(self.n);
        for (w, &i) in self.weights.iter().zip(&order) {
            if let Some(y) = self.steps.get(i) {
                y_w += y * *w;
            }
        }
        self.mean += &y_w * self.sigma;
        let (b, d) = self.eigen();
        let inv_d = d.map(|x| if x > 0.0 { 1.0 / x } else { 0.0 });
        let c_inv_sqrt = &b * DMatrix::from_diagonal(&inv_d) * b.transpose();
        self.p_sigma = &self.p_sigma * (1.0 - self.c_sigma)
            + (&c_inv_sqrt * &y_w) * (self.c_sigma * (2.0 - self.c_sigma) * self.mu_eff).sqrt();
        self.generation += 1;
        let decay = (1.0 - self.c_sigma).powi(2 * self.generation.min(i32::MAX as u64 / 2) as i32);
        let norm = self.p_sigma.norm();
        let h_sigma = norm / (1.0 - decay).sqrt() < (1.4 + 2.0 / (self.n as f64 + 1.0)) * self.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        self.p_c = &self.p_c * (1.0 - self.c_c) + &y_w * (h * (self.c_c * (2.0 - self.c_c) * self.mu_eff).sqrt());
        let mut rank_mu = DMatrix::zeros(self.n, self.n);
        for (w, &i) in self.weights.iter().zip(&order) {
            if let Some(y) = self.steps.get(i) {
                rank_mu += (y * y.transpose()) * *w;
            }
        }
        let rank_one = &self.p_c * self.p_c.transpose() + &self.cov * ((1.0 - h) * self.c_c * (2.0 - self.c_c));
        self.cov = &self.cov * (1.0 - self.c_1 - self.c_mu) + rank_one * self.c_1 + rank_mu * self.c_mu;
        // Keep it symmetric against rounding.
        self.cov = (&self.cov + self.cov.transpose()) * 0.5;
        self.sigma *= ((self.c_sigma / self.d_sigma) * (norm / self.chi_n - 1.0)).exp();
        self.sigma = self.sigma.clamp(1e-12, 1.0);
    }

    /// B and D of C = B D² Bᵀ (D: the square roots of the eigenvalues).
    /// The decomposition is bounded in iterations; should it fail (a
    /// covariance gone non-finite), the search starts its shape afresh.
    fn eigen(&mut self) -> (DMatrix<f64>, DVector<f64>) {
        let finite = self.cov.iter().all(|x| x.is_finite());
        let eig = if finite {
            SymmetricEigen::try_new(self.cov.clone(), f64::EPSILON, 10_000)
        } else {
            None
        };
        match eig {
            Some(eig) => {
                let d = eig.eigenvalues.map(|v| v.max(1e-20).sqrt());
                (eig.eigenvectors, d)
            }
            None => {
                self.cov = DMatrix::identity(self.n, self.n);
                self.p_c = DVector::zeros(self.n);
                (DMatrix::identity(self.n, self.n), DVector::from_element(self.n, 1.0))
            }
        }
    }
}

/// Candidates per generation for `n` parameters: `lambda` if given (at
/// least 4), else 4 + 3 ln n (at least 8, so that both cores have work).
pub fn population(n: usize, lambda: Option<usize>) -> usize {
    match lambda {
        Some(l) => l.max(4),
        None => ((4.0 + (3.0 * (n.max(1) as f64).ln()).floor()) as usize).max(8),
    }
}

/// A candidate projected into the cube, and the penalty for how far it
/// was outside (squared distance).
pub fn project(x: &[f64]) -> (Vec<f64>, f64) {
    let inside: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let penalty = x.iter().zip(&inside).map(|(a, b)| (a - b) * (a - b)).sum();
    (inside, penalty)
}

/// A standard normal sample (Box-Muller, one of the pair).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let uniform = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let (u1, u2) = (uniform(rng), uniform(rng));
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]

    use super::*;

    /// A shifted, badly scaled ellipsoid: CMA-ES must find its minimum.
    #[test]
    fn it_minimises_an_ill_conditioned_quadratic() {
        let target = [0.3, 0.7, 0.55];
        let f = |x: &[f64]| {
            x.iter()
                .zip(target)
                .enumerate()
                .map(|(i, (a, b))| 10f64.powi(i as i32 * 2) * (a - b) * (a - b))
                .sum::<f64>()
        };
        let mut es = Cmaes::new(&[0.9, 0.1, 0.2], 0.3, None, 1);
        for _ in 0..300 {
            let xs = es.ask();
            let values: Vec<f64> = xs.iter().map(|x| f(&project(x).0) + project(x).1).collect();
            es.tell(&values);
        }
        let m = es.mean();
        for (a, b) in m.iter().zip(target) {
            assert!((a - b).abs() < 1e-3, "{m:?}");
        }
    }

    #[test]
    fn the_same_seed_draws_the_same_candidates() {
        let mut a = Cmaes::new(&[0.5, 0.5], 0.2, Some(6), 9);
        let mut b = Cmaes::new(&[0.5, 0.5], 0.2, Some(6), 9);
        assert_eq!(a.ask(), b.ask());
        let mut c = Cmaes::new(&[0.5, 0.5], 0.2, Some(6), 10);
        assert_ne!(a.ask(), c.ask());
    }
}

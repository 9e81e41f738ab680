//! The hand-written factorisations at run-time size: the algorithms of
//! [`Cholesky`](crate::cholesky::Cholesky) and of
//! [`accelerations`](crate::dynamics::accelerations), on row-major slices.
//!
//! Cholesky A = L Lᵀ column by column (Golub & Van Loan alg. 4.2.1):
//!
//! ```text
//! d_j = a_jj − Σ_{k<j} l_jk²,   l_jj = √d_j,   l_ij = (a_ij − Σ_{k<j} l_ik l_jk) / l_jj   (i > j)
//! ```
//!
//! Every sum runs in the same order as in the fixed-size code, so for the same
//! matrix both give the same bits (the tests check it).

// Triangular algorithms read best with the indices of the textbook.
#![allow(clippy::needless_range_loop)]

use super::{FactorError, Saddle, SaddleSolution};
use crate::dynamics::RANK_TOLERANCE;

/// L of A = L Lᵀ for a run-time n (row-major, lower triangle; the rest zero).
#[derive(Clone, Debug)]
pub struct HandCholesky {
    n: usize,
    l: Vec<f64>,
    /// 1 / L_jj, so that the solves multiply instead of divide.
    inv: Vec<f64>,
    ratio: f64,
}

impl HandCholesky {
    /// Factorises the symmetric n × n `a` (row-major; only its lower triangle
    /// is read). A pivot that is not positive (or NaN) makes the ratio 0 and
    /// stops the factorisation there.
    ///
    /// # Panics
    /// If `a.len() != n * n`.
    pub fn new(a: &[f64], n: usize) -> Self {
        assert_eq!(a.len(), n * n, "a is not n × n");
        let mut l = vec![0.0; n * n];
        let mut inv = vec![0.0; n];
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for j in 0..n {
            let mut d = a[j * n + j];
            for k in 0..j {
                d -= l[j * n + k] * l[j * n + k];
            }
            if d.is_nan() || d <= 0.0 {
                return HandCholesky { n, l, inv, ratio: 0.0 };
            }
            let djj = d.sqrt();
            l[j * n + j] = djj;
            inv[j] = 1.0 / djj;
            lo = lo.min(d);
            hi = hi.max(d);
            for i in j + 1..n {
                let mut s = a[i * n + j];
                for k in 0..j {
                    s -= l[i * n + k] * l[j * n + k];
                }
                l[i * n + j] = s * inv[j];
            }
        }
        let ratio = if n == 0 { 1.0 } else { lo / hi };
        HandCholesky { n, l, inv, ratio }
    }

    /// The size n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The smallest pivot d_j = L_jj² over the largest: 0 when A is not
    /// positive definite, of the order of 1/cond(A) otherwise.
    pub fn pivot_ratio(&self) -> f64 {
        self.ratio
    }

    /// Solves A x = b in place. Meaningful only when the pivot ratio is not 0.
    pub fn solve(&self, b: &mut [f64]) {
        self.forward(b);
        self.backward(b);
    }

    /// Solves L y = b in place.
    pub fn forward(&self, b: &mut [f64]) {
        let (n, l) = (self.n, &self.l);
        assert_eq!(b.len(), n);
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i * n + k] * b[k];
            }
            b[i] = s * self.inv[i];
        }
    }

    /// Solves Lᵀ x = y in place.
    pub fn backward(&self, b: &mut [f64]) {
        let (n, l) = (self.n, &self.l);
        assert_eq!(b.len(), n);
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in i + 1..n {
                s -= l[k * n + i] * b[k];
            }
            b[i] = s * self.inv[i];
        }
    }
}

/// The saddle-point solve by the Schur complement with the hand-written
/// Cholesky, in the operations and order of
/// [`accelerations`](crate::dynamics::accelerations):
/// W = L⁻¹ Φ_zᵀ (by rows), S = W Wᵀ, (S) λ = W g − γ with g = L⁻¹ f,
/// z̈ = L⁻ᵀ (g − Wᵀ λ).
pub fn saddle(p: &Saddle<'_>) -> Result<SaddleSolution, FactorError> {
    let (n, m) = p.check()?;
    let mass = HandCholesky::new(p.mass, n);
    if mass.pivot_ratio() < RANK_TOLERANCE {
        return Err(FactorError::NotDefinite { pivot_ratio: mass.pivot_ratio() });
    }
    let mut w = p.jac.to_vec();
    for row in w.chunks_exact_mut(n.max(1)).take(m) {
        mass.forward(row);
    }
    let mut s = vec![0.0; m * m];
    for i in 0..m {
        for j in 0..=i {
            let v: f64 = (0..n).map(|k| w[i * n + k] * w[j * n + k]).sum();
            s[i * m + j] = v;
            s[j * m + i] = v;
        }
    }
    let schur = HandCholesky::new(&s, m);
    if schur.pivot_ratio() < RANK_TOLERANCE {
        return Err(FactorError::Singular { pivot_ratio: schur.pivot_ratio() });
    }
    let mut g = p.force.to_vec();
    mass.forward(&mut g);
    let mut lambda: Vec<f64> = (0..m).map(|r| (0..n).map(|k| w[r * n + k] * g[k]).sum::<f64>() - p.gamma[r]).collect();
    schur.solve(&mut lambda);
    let mut zdd = g;
    for (r, l) in lambda.iter().enumerate() {
        for k in 0..n {
            zdd[k] -= l * w[r * n + k];
        }
    }
    mass.backward(&mut zdd);
    Ok(SaddleSolution { zdd, lambda, mass_pivot_ratio: mass.pivot_ratio(), schur_pivot_ratio: schur.pivot_ratio() })
}

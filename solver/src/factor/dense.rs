//! The dense factorisations through faer (`faer::linalg::cholesky::llt`, its
//! blocked, SIMD left-looking Cholesky; triangular solves and `matmul`).
//!
//! The same equations as the hand-written path ([`super::hand`]): A = L Lᵀ,
//! and for the saddle point W = L⁻¹ Φ_zᵀ (n × m, by columns here),
//! S = Wᵀ W, S λ = Wᵀ g − γ with g = L⁻¹ f, z̈ = L⁻ᵀ (g − W λ). The sums run
//! in faer's order (blocked, vectorised), so the results agree with the
//! hand-written path to rounding, not bit for bit.
//!
//! Everything runs with `Par::Seq`: the solver's parallelism is across
//! independent sweeps and runs (rayon in `sweep`), and a factorisation nested
//! inside one would only compete with it for the same cores.

use faer::linalg::cholesky::llt::factor::{LltParams, cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Accum, Mat, MatMut, MatRef, Par};

use super::{FactorError, Saddle, SaddleSolution};
use crate::dynamics::RANK_TOLERANCE;
use faer::dyn_stack::{MemBuffer, MemStack};

/// L of A = L Lᵀ held as a faer matrix (column-major, lower triangle).
#[derive(Clone, Debug)]
pub struct FaerCholesky {
    l: Mat<f64>,
    ratio: f64,
}

impl FaerCholesky {
    /// Factorises the symmetric n × n `a` (row-major; only its lower triangle is read).
    ///
    /// # Panics
    /// If `a.len() != n * n`.
    pub fn new(a: &[f64], n: usize) -> Self {
        assert_eq!(a.len(), n * n, "a is not n × n");
        Self::from_mat(MatRef::from_row_major_slice(a, n, n))
    }

    /// Factorises a faer matrix (square, symmetric; only its lower triangle is read).
    ///
    /// # Panics
    /// If `a` is not square.
    pub fn from_mat(a: MatRef<'_, f64>) -> Self {
        assert_eq!(a.nrows(), a.ncols(), "a is not square");
        let n = a.nrows();
        let mut l = Mat::zeros(n, n);
        l.copy_from_triangular_lower(a);
        let params: faer::Spec<LltParams, f64> = Default::default();
        let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(n, Par::Seq, params));
        let ok = cholesky_in_place(l.as_mut(), Default::default(), Par::Seq, MemStack::new(&mut mem), params).is_ok();
        // faer leaves the strict upper triangle as it found it (zero here) and
        // stops at the first pivot that is not positive.
        let ratio = if !ok {
            0.0
        } else if n == 0 {
            1.0
        } else {
            let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
            for j in 0..n {
                let d = l[(j, j)] * l[(j, j)];
                lo = lo.min(d);
                hi = hi.max(d);
            }
            if lo.is_nan() || hi == 0.0 { 0.0 } else { lo / hi }
        };
        FaerCholesky { l, ratio }
    }

    /// The size n.
    pub fn dim(&self) -> usize {
        self.l.nrows()
    }

    /// The smallest pivot L_jj² over the largest, as [`super::hand::HandCholesky::pivot_ratio`].
    pub fn pivot_ratio(&self) -> f64 {
        self.ratio
    }

    /// The factor L (lower triangular).
    pub fn l(&self) -> MatRef<'_, f64> {
        self.l.as_ref()
    }

    /// Solves A x = b in place. Meaningful only when the pivot ratio is not 0.
    pub fn solve(&self, b: &mut [f64]) {
        self.forward(b);
        self.backward(b);
    }

    /// Solves L y = b in place.
    pub fn forward(&self, b: &mut [f64]) {
        let n = b.len();
        solve_lower_triangular_in_place(self.l.as_ref(), MatMut::from_column_major_slice_mut(b, n, 1), Par::Seq);
    }

    /// Solves Lᵀ x = y in place.
    pub fn backward(&self, b: &mut [f64]) {
        let n = b.len();
        solve_upper_triangular_in_place(self.l.transpose(), MatMut::from_column_major_slice_mut(b, n, 1), Par::Seq);
    }
}

/// The saddle-point solve by the Schur complement on faer's Cholesky,
/// triangular solve and matrix product.
pub fn saddle(p: &Saddle<'_>) -> Result<SaddleSolution, FactorError> {
    let (n, m) = p.check()?;
    let mass = FaerCholesky::new(p.mass, n);
    if mass.pivot_ratio() < RANK_TOLERANCE {
        return Err(FactorError::NotDefinite { pivot_ratio: mass.pivot_ratio() });
    }
    // Φ_z row-major m × n read as column-major n × m is Φ_zᵀ.
    let mut w = MatRef::from_column_major_slice(p.jac, n, m).to_owned();
    solve_lower_triangular_in_place(mass.l(), w.as_mut(), Par::Seq);
    let mut s = Mat::<f64>::zeros(m, m);
    matmul(s.as_mut(), Accum::Replace, w.transpose(), w.as_ref(), 1.0, Par::Seq);
    let schur = FaerCholesky::from_mat(s.as_ref());
    if schur.pivot_ratio() < RANK_TOLERANCE {
        return Err(FactorError::Singular { pivot_ratio: schur.pivot_ratio() });
    }
    let mut g = p.force.to_vec();
    mass.forward(&mut g);
    let mut lambda = p.gamma.iter().map(|x| -x).collect::<Vec<f64>>();
    matmul(
        MatMut::from_column_major_slice_mut(&mut lambda, m, 1),
        Accum::Add,
        w.transpose(),
        MatRef::from_column_major_slice(&g, n, 1),
        1.0,
        Par::Seq,
    );
    schur.solve(&mut lambda);
    let mut zdd = g;
    matmul(
        MatMut::from_column_major_slice_mut(&mut zdd, n, 1),
        Accum::Add,
        w.as_ref(),
        MatRef::from_column_major_slice(&lambda, m, 1),
        -1.0,
        Par::Seq,
    );
    mass.backward(&mut zdd);
    Ok(SaddleSolution { zdd, lambda, mass_pivot_ratio: mass.pivot_ratio(), schur_pivot_ratio: schur.pivot_ratio() })
}

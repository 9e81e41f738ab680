//! Sparse factorisations through faer (`faer::sparse::linalg`), for large
//! systems whose M̄ and Φ_z are mostly zeros: many independent arms (M̄
//! block diagonal, Φ_z block diagonal) or bodies in absolute coordinates
//! joined in a chain (M̄ block diagonal, Φ_z banded).
//!
//! - [`SparseCholesky`]: M = P L Lᵀ Pᵀ with an approximate-minimum-degree
//!   ordering P (Amestoy, Davis & Duff 1996), simplicial or supernodal as faer
//!   chooses by its flop-ratio heuristic. The symbolic analysis (ordering,
//!   elimination tree, the pattern of L) is done once per pattern;
//!   [`SparseCholesky::refactor`] redoes only the numbers, as a simulation does
//!   at every step.
//! - [`SparseKkt`]: the saddle-point matrix itself,
//!
//!   ```text
//!   K = [ M    Φ_zᵀ ]   [ z̈ ]   [ f ]
//!       [ Φ_z  0    ] · [ λ  ] = [ γ ],
//!   ```
//!
//!   by a sparse LU with partial pivoting (column ordering COLAMD, Davis et
//!   al. 2004), never forming the dense Schur complement Φ_z M⁻¹ Φ_zᵀ.
//! - [`schur`]: the Schur-complement method of the dense paths with the
//!   sparse Cholesky of M: X = M⁻¹ Φ_zᵀ (m solves), S = Φ_z X dense m × m
//!   through [`Spd`], λ = S⁻¹ (Φ_z M⁻¹ f − γ), z̈ = M⁻¹ f − X λ.
//!
//! Rank loss: the Cholesky factorisations report their pivot ratio (the
//! smallest L_jj² over the largest, after the ordering), so [`schur`] fails as
//! the dense paths do. The LU of K has no such report through faer's public
//! interface: [`SparseKkt`] fails only on a structurally singular K or a
//! result that is not finite (exactly dependent constraint rows), and does not
//! see a nearly singular posture; use [`schur`] where that matters.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::LuError;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
    supernodal::SupernodalLltRef,
};
use faer::sparse::linalg::lu::{LuRef, LuSymbolicParams, NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

use super::{FactorError, SaddleSolution, Spd};
use crate::dynamics::RANK_TOLERANCE;

/// A sparse M = P L Lᵀ Pᵀ, its symbolic analysis kept for refactoring.
#[derive(Debug)]
pub struct SparseCholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    ratio: f64,
}

impl SparseCholesky {
    /// Analyses the pattern of the symmetric `a` (both triangles stored, or
    /// at least the lower one; only the lower is read) and factorises it. A
    /// pivot that is not positive gives [`FactorError::NotDefinite`] with
    /// pivot ratio 0.
    pub fn new(a: SparseColMatRef<'_, usize, f64>) -> Result<Self, FactorError> {
        if a.nrows() != a.ncols() {
            return Err(FactorError::Shape("the sparse matrix is not square"));
        }
        let symbolic = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
            .map_err(|_| FactorError::Shape("sparse symbolic analysis failed (out of memory or index overflow)"))?;
        let mut c = SparseCholesky { values: vec![0.0; symbolic.len_val()], symbolic, ratio: 0.0 };
        c.refactor(a)?;
        Ok(c)
    }

    /// Factorises `a` again with the pattern analysed by [`SparseCholesky::new`]
    /// (the same nonzero positions; the values may change).
    pub fn refactor(&mut self, a: SparseColMatRef<'_, usize, f64>) -> Result<(), FactorError> {
        let params = Default::default();
        let mut mem = MemBuffer::new(self.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, params));
        let reg = LltRegularization::default();
        let ok =
            self.symbolic.factorize_numeric_llt(&mut self.values, a, Side::Lower, reg, Par::Seq, MemStack::new(&mut mem), params).is_ok();
        self.ratio = if ok { pivot_ratio(&self.symbolic, &self.values) } else { 0.0 };
        if self.ratio < RANK_TOLERANCE {
            return Err(FactorError::NotDefinite { pivot_ratio: self.ratio });
        }
        Ok(())
    }

    /// The size n.
    pub fn dim(&self) -> usize {
        self.symbolic.nrows()
    }

    /// The number of stored entries of L (fill included).
    pub fn factor_len(&self) -> usize {
        self.values.len()
    }

    /// The smallest pivot L_jj² over the largest, in the ordering's order.
    pub fn pivot_ratio(&self) -> f64 {
        self.ratio
    }

    /// The product of the pivots as Σ ln L_jj² = ln det M (independent of the ordering).
    pub fn log_det(&self) -> f64 {
        diagonal(&self.symbolic, &self.values).iter().map(|l| (l * l).ln()).sum()
    }

    /// Solves M X = B in place for the columns of `b`.
    pub fn solve_in_place(&self, b: MatMut<'_, f64>) {
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(b.ncols(), Par::Seq));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(Conj::No, b, Par::Seq, MemStack::new(&mut mem));
    }

    /// Solves M x = b in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        self.solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
    }
}

/// L_jj for every j, from either storage faer chose.
fn diagonal(symbolic: &SymbolicCholesky<usize>, values: &[f64]) -> Vec<f64> {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            // Each column of a simplicial L starts with its diagonal entry.
            let (ptr, row) = (s.col_ptr(), s.row_idx());
            (0..s.nrows())
                .map(|j| {
                    let k = (ptr[j]..ptr[j + 1]).find(|&k| row[k] == j);
                    k.map_or(0.0, |k| values[k])
                })
                .collect()
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            // A supernode's values are its columns, the dense diagonal block on top.
            let l = SupernodalLltRef::new(s, values);
            let mut d = Vec::with_capacity(s.nrows());
            for k in 0..s.n_supernodes() {
                let v = l.supernode(k).val();
                d.extend((0..v.ncols()).map(|j| v[(j, j)]));
            }
            d
        }
    }
}

fn pivot_ratio(symbolic: &SymbolicCholesky<usize>, values: &[f64]) -> f64 {
    let d = diagonal(symbolic, values);
    if d.is_empty() {
        return 1.0;
    }
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for l in d {
        let p = l * l;
        if p.is_nan() {
            return 0.0;
        }
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if hi == 0.0 { 0.0 } else { lo / hi }
}

/// The saddle-point system as one sparse matrix K = \[\[M, Φ_zᵀ\], \[Φ_z, 0\]\]
/// and its sparse LU, the symbolic analysis kept for refactoring.
#[derive(Debug)]
pub struct SparseKkt {
    n: usize,
    m: usize,
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
}

/// K from M (n × n, both triangles) and Φ_z (m × n).
pub fn kkt_matrix(
    mass: SparseColMatRef<'_, usize, f64>,
    jac: SparseColMatRef<'_, usize, f64>,
) -> Result<SparseColMat<usize, f64>, FactorError> {
    let (n, m) = (mass.nrows(), jac.nrows());
    if mass.ncols() != n || jac.ncols() != n {
        return Err(FactorError::Shape("M is not n × n or Φ_z not m × n"));
    }
    let mut t = Vec::with_capacity(mass.compute_nnz() + 2 * jac.compute_nnz());
    for j in 0..n {
        for (i, v) in mass.row_idx_of_col(j).zip(mass.val_of_col(j)) {
            t.push(Triplet::new(i, j, *v));
        }
        for (r, v) in jac.row_idx_of_col(j).zip(jac.val_of_col(j)) {
            t.push(Triplet::new(n + r, j, *v));
            t.push(Triplet::new(j, n + r, *v));
        }
    }
    SparseColMat::try_new_from_triplets(n + m, n + m, &t).map_err(|_| FactorError::Shape("could not assemble the KKT matrix"))
}

impl SparseKkt {
    /// Analyses and factorises K (from [`kkt_matrix`]) for n coordinates.
    pub fn new(kkt: SparseColMatRef<'_, usize, f64>, n: usize) -> Result<Self, FactorError> {
        if kkt.nrows() != kkt.ncols() || n > kkt.nrows() {
            return Err(FactorError::Shape("the KKT matrix is not square or n exceeds its size"));
        }
        let symbolic = factorize_symbolic_lu(kkt.symbolic(), LuSymbolicParams::default())
            .map_err(|_| FactorError::Shape("sparse symbolic analysis failed (out of memory or index overflow)"))?;
        let mut k = SparseKkt { n, m: kkt.nrows() - n, symbolic, numeric: NumericLu::new() };
        k.refactor(kkt)?;
        Ok(k)
    }

    /// Factorises K again with the pattern analysed by [`SparseKkt::new`].
    pub fn refactor(&mut self, kkt: SparseColMatRef<'_, usize, f64>) -> Result<(), FactorError> {
        let params = Default::default();
        let mut mem = MemBuffer::new(self.symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, params));
        self.symbolic.factorize_numeric_lu(&mut self.numeric, kkt, Par::Seq, MemStack::new(&mut mem), params).map_err(|e| match e {
            LuError::SymbolicSingular { .. } => FactorError::Singular { pivot_ratio: 0.0 },
            LuError::Generic(_) => FactorError::Shape("sparse LU failed (out of memory or index overflow)"),
        })?;
        Ok(())
    }

    /// Solves K \[z̈; λ\] = \[f; γ\]. A result that is not finite (a zero pivot:
    /// dependent constraint rows) is [`FactorError::Singular`]. The pivot ratios
    /// of the solution are NaN: this path does not compute them.
    pub fn solve(&self, force: &[f64], gamma: &[f64]) -> Result<SaddleSolution, FactorError> {
        if force.len() != self.n || gamma.len() != self.m {
            return Err(FactorError::Shape("f must have n entries and γ m"));
        }
        let mut x: Vec<f64> = force.iter().chain(gamma).copied().collect();
        let len = x.len();
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
        LuRef::new_unchecked(&self.symbolic, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut x, len, 1),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        if x.iter().any(|v| !v.is_finite()) {
            return Err(FactorError::Singular { pivot_ratio: 0.0 });
        }
        let lambda = x.split_off(self.n);
        Ok(SaddleSolution { zdd: x, lambda, mass_pivot_ratio: f64::NAN, schur_pivot_ratio: f64::NAN })
    }
}

/// The Schur-complement solve on a sparse Cholesky of M (already factorised)
/// and a sparse Φ_z (m × n): X = M⁻¹ Φ_zᵀ, S = Φ_z X (dense, through
/// [`Spd`]), λ = S⁻¹ (Φ_z M⁻¹ f − γ), z̈ = M⁻¹ f − X λ.
pub fn schur(
    mass: &SparseCholesky,
    jac: SparseColMatRef<'_, usize, f64>,
    force: &[f64],
    gamma: &[f64],
) -> Result<SaddleSolution, FactorError> {
    let (n, m) = (mass.dim(), jac.nrows());
    if jac.ncols() != n || force.len() != n || gamma.len() != m {
        return Err(FactorError::Shape("Φ_z must be m × n, f have n entries and γ m"));
    }
    let mut x = jac.transpose().to_dense();
    mass.solve_in_place(x.as_mut());
    let mut s = Mat::<f64>::zeros(m, m);
    sparse_dense_matmul(s.as_mut(), Accum::Replace, jac, x.as_ref(), 1.0, Par::Seq);
    // S is symmetric up to rounding; the Cholesky reads its lower triangle.
    let s_rows: Vec<f64> = (0..m * m).map(|k| s[(k / m, k % m)]).collect();
    let schur = Spd::new(&s_rows, m);
    if schur.pivot_ratio() < RANK_TOLERANCE {
        return Err(FactorError::Singular { pivot_ratio: schur.pivot_ratio() });
    }
    let mut y = force.to_vec();
    mass.solve(&mut y);
    let mut lambda: Vec<f64> = gamma.iter().map(|g| -g).collect();
    sparse_dense_matmul(
        MatMut::from_column_major_slice_mut(&mut lambda, m, 1),
        Accum::Add,
        jac,
        MatRef::from_column_major_slice(&y, n, 1),
        1.0,
        Par::Seq,
    );
    schur.solve(&mut lambda);
    let mut zdd = y;
    faer::linalg::matmul::matmul(
        MatMut::from_column_major_slice_mut(&mut zdd, n, 1),
        Accum::Add,
        x.as_ref(),
        MatRef::from_column_major_slice(&lambda, m, 1),
        -1.0,
        Par::Seq,
    );
    Ok(SaddleSolution { zdd, lambda, mass_pivot_ratio: mass.pivot_ratio(), schur_pivot_ratio: schur.pivot_ratio() })
}

/// The structural nonzeros of a dense row-major `nrows × ncols` matrix (every
/// entry that is not exactly zero, as generated kernels write their structural
/// zeros) as a sparse column matrix.
///
/// # Panics
/// If `a.len() != nrows * ncols`.
pub fn from_row_major(a: &[f64], nrows: usize, ncols: usize) -> SparseColMat<usize, f64> {
    assert_eq!(a.len(), nrows * ncols, "a is not nrows × ncols");
    let t: Vec<Triplet<usize, usize, f64>> =
        (0..nrows * ncols).filter(|&k| a[k] != 0.0).map(|k| Triplet::new(k / ncols, k % ncols, a[k])).collect();
    SparseColMat::try_new_from_triplets(nrows, ncols, &t).expect("indices within the shape")
}

//! LU factorisation with partial pivoting of a small fixed-size matrix, on the stack.
//!
//! Written out rather than taken from nalgebra so that it is generic over a
//! plain `const N` with no trait bounds to carry through every caller, and so
//! that it reports its pivots, from which the Newton solver detects rank loss
//! (a stretched arm). `P A = L U` (Golub & Van Loan, alg. 3.4.1); `L` has a unit
//! diagonal and both factors share the storage of `A`.
//!
//! Rows whose multiplier is exactly zero are skipped: a zero multiplier
//! updates nothing, so skipping it changes no bit of the result. Generated
//! Jacobians write their structural zeros as exact zeros, so a block-diagonal
//! matrix (the arm's two hands: each constraint row depends on its own arm's
//! three coordinates only) eliminates no row across its blocks, with no
//! structure passed in.

/// The factors of `P A = L U` and the row permutation.
#[derive(Clone, Copy, Debug)]
pub struct Lu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorises `a` (row-major).
    ///
    /// The update of a row has no test on each entry (a zero there costs a
    /// multiplication, not a branch): for the arm's 6 × 6 Φ_u, 1045
    /// instructions a call against 1300 with the test (callgrind, on the rig
    /// run, before the partitioned solve took Φ_u's blocks with
    /// [`crate::blocks::BlockLu`], about 560 a call).
    pub fn new(mut a: [[f64; N]; N]) -> Self {
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        for k in 0..N {
            let (mut p, mut best) = (k, a[k][k].abs());
            for (i, row) in a.iter().enumerate().skip(k + 1) {
                if row[k].abs() > best {
                    (p, best) = (i, row[k].abs());
                }
            }
            if p != k {
                a.swap(k, p);
                perm.swap(k, p);
            }
            let pivot = a[k][k];
            if pivot == 0.0 {
                continue;
            }
            let pivot_row = a[k];
            for row in a.iter_mut().skip(k + 1) {
                if row[k] == 0.0 {
                    continue;
                }
                let f = row[k] / pivot;
                row[k] = f;
                for j in k + 1..N {
                    row[j] -= f * pivot_row[j];
                }
            }
        }
        Lu { lu: a, perm }
    }

    /// The smallest |U_kk| over the largest: 0 for a singular matrix, 1 for the
    /// best conditioned; a cheap lower bound on the reciprocal condition number's order.
    pub fn pivot_ratio(&self) -> f64 {
        pivot_ratio(&self.lu)
    }

    /// The smallest |U_kk| (0 for a singular matrix): against the scale of
    /// a larger matrix A is a block of, the block's distance from rank loss.
    pub fn smallest_pivot(&self) -> f64 {
        smallest_pivot(&self.lu)
    }

    /// Solves `A x = b` in place (`b` becomes `x`). Meaningful only when
    /// [`pivot_ratio`](Self::pivot_ratio) is not zero.
    pub fn solve(&self, b: &mut [f64; N]) {
        let mut x: [f64; N] = std::array::from_fn(|i| b[self.perm[i]]);
        for i in 0..N {
            for j in 0..i {
                x[i] -= self.lu[i][j] * x[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                x[i] -= self.lu[i][j] * x[j];
            }
            x[i] /= self.lu[i][i];
        }
        *b = x;
    }

    /// Solves `Aᵀ x = b` in place: with `P A = L U`, `Aᵀ = Uᵀ Lᵀ P`, so
    /// `Uᵀ y = b`, `Lᵀ w = y` and `x = Pᵀ w` (the constraint forces of a
    /// partitioned solve, `Φ_depᵀ λ = r`, take it).
    pub fn solve_transpose(&self, b: &mut [f64; N]) {
        let mut y = *b;
        for i in 0..N {
            for j in 0..i {
                y[i] -= self.lu[j][i] * y[j];
            }
            y[i] /= self.lu[i][i];
        }
        for i in (0..N).rev() {
            for j in i + 1..N {
                y[i] -= self.lu[j][i] * y[j];
            }
        }
        for (i, &p) in self.perm.iter().enumerate() {
            b[p] = y[i];
        }
    }
}

/// The smallest |U_kk| of the factors `lu` (U on and above the diagonal): 0
/// when a pivot is not finite, +∞ for N = 0.
pub(crate) fn smallest_pivot<const N: usize>(lu: &[[f64; N]; N]) -> f64 {
    lu.iter().enumerate().fold(f64::INFINITY, |m, (k, row)| if row[k].is_finite() { m.min(row[k].abs()) } else { 0.0 })
}

/// The smallest |U_kk| over the largest of the factors `lu` (U on and above
/// the diagonal): 0 when a pivot vanishes or is not finite, 1 for N = 0.
pub(crate) fn pivot_ratio<const N: usize>(lu: &[[f64; N]; N]) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (k, row) in lu.iter().enumerate() {
        let d = row[k].abs();
        lo = lo.min(d);
        hi = hi.max(d);
    }
    if N == 0 {
        1.0
    } else if hi == 0.0 || !lo.is_finite() {
        0.0
    } else {
        lo / hi
    }
}

#[cfg(test)]
mod tests {
    use super::Lu;
    use nalgebra::SMatrix;

    #[test]
    fn solves_like_nalgebra() {
        let a = [[2.0, -1.0, 0.5, 3.0], [1.0, 4.0, -2.0, 0.0], [0.0, 0.5, 1.0, -1.0], [3.0, 0.0, 1.0, 2.0]];
        let mut b = [1.0, -2.0, 0.5, 4.0];
        let m = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[i][j]);
        let want = m.lu().solve(&nalgebra::Vector4::from_column_slice(&b)).unwrap();
        let lu = Lu::new(a);
        lu.solve(&mut b);
        for i in 0..4 {
            assert!((b[i] - want[i]).abs() < 1e-14, "{b:?} vs {want:?}");
        }
        assert!(lu.pivot_ratio() > 0.1);
    }

    /// Aᵀ x = b against nalgebra's LU of the transpose, on a matrix that needs row exchanges.
    #[test]
    fn solves_the_transpose_like_nalgebra() {
        let a = [[0.0, -1.0, 0.5, 3.0], [1.0, 4.0, -2.0, 0.0], [0.0, 0.5, 1.0, -1.0], [3.0, 0.0, 1.0, 2.0]];
        let mut b = [1.0, -2.0, 0.5, 4.0];
        let m = SMatrix::<f64, 4, 4>::from_fn(|i, j| a[j][i]);
        let want = m.lu().solve(&nalgebra::Vector4::from_column_slice(&b)).unwrap();
        Lu::new(a).solve_transpose(&mut b);
        for i in 0..4 {
            assert!((b[i] - want[i]).abs() < 1e-14, "{b:?} vs {want:?}");
        }
    }

    #[test]
    fn needs_pivoting() {
        let a = [[0.0, 1.0], [1.0, 0.0]];
        let mut b = [2.0, 3.0];
        Lu::new(a).solve(&mut b);
        assert_eq!(b, [3.0, 2.0]);
    }

    #[test]
    fn reports_rank_loss() {
        let singular = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]];
        assert_eq!(Lu::new(singular).pivot_ratio(), 0.0);
        let nearly = [[1.0, 2.0], [1.0, 2.0 + 1e-14]];
        assert!(Lu::new(nearly).pivot_ratio() < 1e-13);
    }
}

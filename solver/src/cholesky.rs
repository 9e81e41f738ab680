//! Cholesky factorisation A = L Lᵀ of a small symmetric positive definite
//! matrix, on the stack (Golub & Van Loan alg. 4.2.1).
//!
//! Used for the generalized mass matrix M̄ (positive definite for any
//! configuration of a tree with positive masses) and for the Schur complement
//! C_q M̄⁻¹ C_qᵀ of the constrained equations of motion (positive definite while
//! the constraint rows are independent). Like [`Lu`](crate::lu::Lu) it reports
//! the ratio of its smallest to largest pivot, so that a caller detects rank
//! loss instead of dividing by it.

// Triangular algorithms read best with the indices of the textbook.
#![allow(clippy::needless_range_loop)]

/// The factor L of A = L Lᵀ (lower triangle of `l`; the upper part is unused).
#[derive(Clone, Copy, Debug)]
pub struct Cholesky<const N: usize> {
    l: [[f64; N]; N],
    /// 1 / L_jj, so that the solves multiply instead of divide.
    inv: [f64; N],
    ratio: f64,
}

impl<const N: usize> Cholesky<N> {
    /// Factorises the symmetric `a` (only its lower triangle is read). A pivot
    /// that is not positive (A not positive definite) makes the ratio 0.
    pub fn new(a: &[[f64; N]; N]) -> Self {
        let mut l = [[0.0; N]; N];
        let mut inv = [0.0; N];
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for j in 0..N {
            let mut d = a[j][j];
            for k in 0..j {
                d -= l[j][k] * l[j][k];
            }
            if d.is_nan() || d <= 0.0 {
                return Cholesky { l, inv, ratio: 0.0 };
            }
            let djj = d.sqrt();
            l[j][j] = djj;
            inv[j] = 1.0 / djj;
            lo = lo.min(d);
            hi = hi.max(d);
            for i in j + 1..N {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= l[i][k] * l[j][k];
                }
                l[i][j] = s * inv[j];
            }
        }
        let ratio = if N == 0 { 1.0 } else { lo / hi };
        Cholesky { l, inv, ratio }
    }

    /// The smallest pivot d_j = L_jj² over the largest: 0 when A is not
    /// positive definite, of the order of 1/cond(A) otherwise.
    pub fn pivot_ratio(&self) -> f64 {
        self.ratio
    }

    /// Solves A x = b in place. Meaningful only when the pivot ratio is not 0.
    pub fn solve(&self, b: &mut [f64; N]) {
        self.forward(b);
        self.backward(b);
    }

    /// Solves L y = b in place.
    pub fn forward(&self, b: &mut [f64; N]) {
        let l = &self.l;
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * b[k];
            }
            b[i] = s * self.inv[i];
        }
    }

    /// Solves Lᵀ x = y in place.
    pub fn backward(&self, b: &mut [f64; N]) {
        let l = &self.l;
        for i in (0..N).rev() {
            let mut s = b[i];
            for k in i + 1..N {
                s -= l[k][i] * b[k];
            }
            b[i] = s * self.inv[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Cholesky;
    use nalgebra::SMatrix;

    #[test]
    fn solves_like_nalgebra() {
        let b = SMatrix::<f64, 4, 4>::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 1.5 + if i == j { 3.0 } else { 0.0 });
        let a = b * b.transpose();
        let arr: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| a[(i, j)]));
        let mut x = [1.0, -2.0, 0.5, 4.0];
        let want = a.cholesky().unwrap().solve(&nalgebra::Vector4::from_column_slice(&x));
        let c = Cholesky::new(&arr);
        assert!(c.pivot_ratio() > 0.0);
        c.solve(&mut x);
        for i in 0..4 {
            assert!((x[i] - want[i]).abs() < 1e-12 * want[i].abs().max(1.0), "{x:?} vs {want:?}");
        }
    }

    #[test]
    fn reports_indefinite_and_singular() {
        assert_eq!(Cholesky::new(&[[1.0, 2.0], [2.0, 1.0]]).pivot_ratio(), 0.0);
        assert_eq!(Cholesky::new(&[[1.0, 1.0], [1.0, 1.0]]).pivot_ratio(), 0.0);
        assert_eq!(Cholesky::new(&[[f64::NAN, 0.0], [0.0, 1.0]]).pivot_ratio(), 0.0);
        assert!(Cholesky::new(&[[1.0, 0.0], [0.0, 1e-14]]).pivot_ratio() < 1e-13);
    }
}

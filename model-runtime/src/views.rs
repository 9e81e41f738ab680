//! nalgebra views of the generated kernels' outputs (feature `nalgebra`): the
//! same memory seen as fixed-size nalgebra matrices and vectors, with no copy.
//!
//! The kernels write row-major arrays: a matrix of `R` rows and `C` columns is
//! `[[f64; C]; R]` (M̄ is `[[f64; NQ]; NQ]`, C_q `[[f64; NQ]; NC]`, a body's frame
//! Jacobian `[[f64; NQ]; 6]` inside `[[[f64; NQ]; 6]; NB]`, a rotation
//! `[[f64; 3]; 3]`). nalgebra stores column-major, so the same memory read as an
//! nalgebra matrix is the transpose, `C × R`, contiguous: [`AsMatrix::as_transpose`].
//! That is the view every nalgebra operation handles, and the one dynamics uses
//! most: Jᵀ f is `j.as_transpose() * f`, J q̇ is `j.as_transpose().tr_mul(&qd)`, and
//! a symmetric output (M̄, a stiffness) is its own transpose.
//!
//! Why not a strided `R × C` view of the array (row stride `C`, column stride 1)?
//! nalgebra can describe it, but its matrix-vector product loops over the bounding
//! slice of a strided column instead of its rows and reads and writes out of bounds
//! (dimforge/nalgebra#1616, open for 0.34 and 0.35): `a * x` with such a view is
//! undefined behaviour. A view that is unsound to multiply is not offered here.
//!
//! ```
//! use model_runtime::views::{AsMatrix, AsVector};
//!
//! // What a kernel such as `frame_jacobians` writes for one frame: rows of q's length.
//! let j = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
//! let qd = [1.0, 0.0, -1.0];
//! let jt = j.as_transpose(); // 3 × 2, over j's memory
//! assert_eq!(jt[(2, 1)], j[1][2]);
//! let v = jt.tr_mul(&qd.as_vector()); // J q̇, an owned 2-vector
//! assert_eq!((v[0], v[1]), (-2.0, -2.0));
//! let f = [0.5, -1.0];
//! let tau = jt * f.as_vector(); // Jᵀ f
//! assert_eq!((tau[0], tau[1], tau[2]), (-3.5, -4.0, -4.5));
//! ```

use nalgebra::{Const, MatrixView, MatrixViewMut, U1, VectorView, VectorViewMut};

/// The column-major view of a row-major `[[f64; C]; R]`: its transpose, `C × R`.
pub type Transposed<'a, const R: usize, const C: usize> = MatrixView<'a, f64, Const<C>, Const<R>>;

/// The mutable column-major view of a row-major `[[f64; C]; R]`.
pub type TransposedMut<'a, const R: usize, const C: usize> = MatrixViewMut<'a, f64, Const<C>, Const<R>>;

/// A kernel's row-major matrix output seen as an nalgebra matrix.
pub trait AsMatrix<const R: usize, const C: usize> {
    /// The `C × R` view of the array's memory: the transpose of the `R × C` matrix
    /// the array holds, (j, i) being `array[i][j]`.
    fn as_transpose(&self) -> Transposed<'_, R, C>;
    /// The mutable `C × R` view: writes go to the array.
    fn as_transpose_mut(&mut self) -> TransposedMut<'_, R, C>;
}

impl<const R: usize, const C: usize> AsMatrix<R, C> for [[f64; C]; R] {
    fn as_transpose(&self) -> Transposed<'_, R, C> {
        MatrixView::from_slice_generic(self.as_flattened(), Const::<C>, Const::<R>)
    }

    fn as_transpose_mut(&mut self) -> TransposedMut<'_, R, C> {
        MatrixViewMut::from_slice_generic(self.as_flattened_mut(), Const::<C>, Const::<R>)
    }
}

/// A kernel's vector output (or input) seen as an nalgebra column vector.
pub trait AsVector<const N: usize> {
    /// The column vector over the array's memory.
    fn as_vector(&self) -> VectorView<'_, f64, Const<N>>;
    /// The mutable column vector: writes go to the array.
    fn as_vector_mut(&mut self) -> VectorViewMut<'_, f64, Const<N>>;
}

impl<const N: usize> AsVector<N> for [f64; N] {
    fn as_vector(&self) -> VectorView<'_, f64, Const<N>> {
        VectorView::from_slice_generic(self, Const::<N>, U1)
    }

    fn as_vector_mut(&mut self) -> VectorViewMut<'_, f64, Const<N>> {
        VectorViewMut::from_slice_generic(self, Const::<N>, U1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2x3, SMatrix, Vector2, Vector3};

    #[test]
    fn the_view_is_the_transpose_over_the_same_memory() {
        let mut m = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let want = Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        assert_eq!(m.as_transpose().transpose(), want);
        for (i, row) in m.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!(std::ptr::eq(&m.as_transpose()[(j, i)], x), "({i}, {j}) is not the array's element");
            }
        }
        m.as_transpose_mut()[(0, 1)] = -4.0;
        assert_eq!(m[1][0], -4.0);
    }

    #[test]
    fn products_through_the_view_agree_with_owned_matrices() {
        let a = [[1.0, -2.0, 0.5], [3.0, 0.0, 4.0]];
        let owned = SMatrix::<f64, 2, 3>::from_fn(|i, j| a[i][j]);
        let x = [0.25, -1.0, 3.0];
        let f = [2.0, -0.5];
        assert_eq!(a.as_transpose().tr_mul(&x.as_vector()), owned * Vector3::from(x));
        assert_eq!(a.as_transpose() * f.as_vector(), owned.transpose() * Vector2::from(f));
        let mut y = [0.0; 3];
        y.as_vector_mut().copy_from(&(owned.transpose() * Vector2::from(f)));
        assert_eq!(y.as_vector(), a.as_transpose() * f.as_vector());
    }
}

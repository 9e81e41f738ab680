//! Decoupled diagonal blocks of a square system, and its LU factorisation block by block.
//!
//! When the structural nonzeros of a Jacobian split its rows and columns into
//! groups that do not touch (the arm's two hands: each hand's three
//! constraint rows depend on its own arm's three coordinates only), the
//! system is, after permuting rows and columns, block diagonal:
//!
//! ```text
//! P_r A P_c = diag(A₁, A₂, …),    A x = b  ⇔  A_k x_k = b_k for every block k
//! ```
//!
//! [`BlockLu`] factorises each block with partial pivoting inside it (Golub &
//! Van Loan alg. 3.4.1 on A_k), so the loops run over a block's size rather
//! than N and test no entry for zero. The blocks come from the pattern the
//! generator knows (`CONSTRAINT_JACOBIAN_NONZEROS`), never from the values at
//! one point, where an entry such as sin β may vanish by chance.

/// A partition of the rows and columns of an N × N matrix into diagonal
/// blocks: position k of the permuted matrix is row `rows[k]` and column
/// `cols[k]` of the original, and belongs to the block `start[k]..end[k]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Blocks<const N: usize> {
    rows: [usize; N],
    cols: [usize; N],
    start: [usize; N],
    end: [usize; N],
}

impl<const N: usize> Blocks<N> {
    /// One block: the whole matrix, in its own order.
    pub fn dense() -> Self {
        let identity = std::array::from_fn(|i| i);
        Blocks { rows: identity, cols: identity, start: [0; N], end: [N; N] }
    }

    /// The finest partition that keeps every structural nonzero `(row, col)`
    /// inside a block: the connected components of the bipartite graph of rows
    /// and columns, ordered by their first row, rows and columns ascending
    /// within each. A component with unequal numbers of rows and columns (a
    /// structurally singular matrix) gives [`Blocks::dense`], whose
    /// factorisation then reports the rank loss.
    pub fn from_pattern(nonzeros: impl IntoIterator<Item = (usize, usize)>) -> Self {
        // Union–find over 2N nodes: rows 0..N, columns N..2N.
        let mut parent: Vec<usize> = (0..2 * N).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for (r, c) in nonzeros {
            if r >= N || c >= N {
                return Self::dense();
            }
            let (a, b) = (root(&mut parent, r), root(&mut parent, N + c));
            parent[a.max(b)] = a.min(b);
        }
        let mut blocks = Blocks { rows: [0; N], cols: [0; N], start: [0; N], end: [0; N] };
        let mut placed = 0;
        for first in 0..N {
            if root(&mut parent, first) != first {
                continue;
            }
            let rows: Vec<usize> = (0..N).filter(|&r| root(&mut parent, r) == first).collect();
            let cols: Vec<usize> = (0..N).filter(|&c| root(&mut parent, N + c) == first).collect();
            if rows.len() != cols.len() {
                return Self::dense();
            }
            let end = placed + rows.len();
            for (k, (&r, &c)) in rows.iter().zip(&cols).enumerate() {
                blocks.rows[placed + k] = r;
                blocks.cols[placed + k] = c;
                blocks.start[placed + k] = placed;
                blocks.end[placed + k] = end;
            }
            placed = end;
        }
        // Columns in no component with a row (an all-zero column) make the count fall short.
        if placed == N { blocks } else { Self::dense() }
    }

    /// The number of blocks.
    pub fn count(&self) -> usize {
        (0..N).filter(|&k| self.start[k] == k).count()
    }

    /// The size of every block, in order.
    pub fn sizes(&self) -> Vec<usize> {
        (0..N).filter(|&k| self.start[k] == k).map(|k| self.end[k] - k).collect()
    }
}

/// The LU factors of every diagonal block of `P_r A P_c`, each with partial
/// pivoting inside its block.
#[derive(Clone, Copy, Debug)]
pub struct BlockLu<const N: usize> {
    lu: [[f64; N]; N],
    perm: [usize; N],
    blocks: Blocks<N>,
}

/// The factors of the zero matrix in one block: singular (a placeholder for
/// storage that is factorised before it is solved with).
impl<const N: usize> Default for BlockLu<N> {
    fn default() -> Self {
        BlockLu { lu: [[0.0; N]; N], perm: std::array::from_fn(|i| i), blocks: Blocks::dense() }
    }
}

impl<const N: usize> BlockLu<N> {
    /// Factorises `a` (row-major), whose entries outside the blocks must be
    /// zero (they are not read).
    pub fn new(a: &[[f64; N]; N], blocks: &Blocks<N>) -> Self {
        Self::from_columns(a, &std::array::from_fn(|k| k), blocks)
    }

    /// Factorises the N × N matrix whose column k is column `columns[k]` of
    /// the wider `a` (for a posture: C_q restricted to the free coordinates),
    /// reading the block entries straight from `a`, so the square matrix is
    /// never copied out first.
    pub fn from_columns<const M: usize>(a: &[[f64; M]; N], columns: &[usize; N], blocks: &Blocks<N>) -> Self {
        let b = blocks;
        let mut m = [[0.0; N]; N];
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        let mut k = 0;
        while k < N {
            let start = k;
            k = b.end[start];
            // Sizes known at compile time unroll, on a copy of the block with
            // no bounds to check; the arm's blocks are 3 × 3.
            let entry = |i: usize, j: usize| a[b.rows[start + i]][columns[b.cols[start + j]]];
            match k - start {
                1 => factor_fixed::<1, N>(&mut m, &mut perm, start, entry),
                2 => factor_fixed::<2, N>(&mut m, &mut perm, start, entry),
                3 => factor_fixed::<3, N>(&mut m, &mut perm, start, entry),
                4 => factor_fixed::<4, N>(&mut m, &mut perm, start, entry),
                _ => {
                    for (i, row) in m[start..k].iter_mut().enumerate() {
                        for (j, x) in row[start..k].iter_mut().enumerate() {
                            *x = entry(i, j);
                        }
                    }
                    factor_block(&mut m, &mut perm, start, k)
                }
            }
        }
        BlockLu { lu: m, perm, blocks: *blocks }
    }

    /// The smallest |U_kk| over the largest, as [`crate::lu::Lu::pivot_ratio`].
    pub fn pivot_ratio(&self) -> f64 {
        crate::lu::pivot_ratio(&self.lu)
    }

    /// The smallest |U_kk| (0 for a singular matrix), as
    /// [`crate::lu::Lu::smallest_pivot`]: against the scale of a larger matrix
    /// A is a block of, the block's distance from rank loss.
    pub fn smallest_pivot(&self) -> f64 {
        crate::lu::smallest_pivot(&self.lu)
    }

    /// Solves `A x = b` in place (`b` becomes `x`). Meaningful only when the
    /// pivot ratio is not zero.
    pub fn solve(&self, b: &mut [f64; N]) {
        let s = &self.blocks;
        // Row k of the factors is row perm[k] of the permuted matrix, row rows[perm[k]] of A.
        let mut y: [f64; N] = std::array::from_fn(|k| b[s.rows[self.perm[k]]]);
        for i in 0..N {
            for j in s.start[i]..i {
                y[i] -= self.lu[i][j] * y[j];
            }
        }
        for i in (0..N).rev() {
            for j in i + 1..s.end[i] {
                y[i] -= self.lu[i][j] * y[j];
            }
            y[i] /= self.lu[i][i];
        }
        for (k, &c) in s.cols.iter().enumerate() {
            b[c] = y[k];
        }
    }

    /// Solves `Aᵀ x = b` in place. With B the permuted matrix
    /// (`B[k][l] = A[rows[k]][cols[l]]`) and `P B = L U` block by block,
    /// `Bᵀ = Uᵀ Lᵀ P`: `Uᵀ y = b[cols]`, `Lᵀ w = y`, then `x[rows] = Pᵀ w`
    /// (the constraint forces of a partitioned solve, `Φ_depᵀ λ = r`, take it).
    pub fn solve_transpose(&self, b: &mut [f64; N]) {
        let s = &self.blocks;
        let mut y: [f64; N] = std::array::from_fn(|l| b[s.cols[l]]);
        for i in 0..N {
            for j in s.start[i]..i {
                y[i] -= self.lu[j][i] * y[j];
            }
            y[i] /= self.lu[i][i];
        }
        for i in (0..N).rev() {
            for j in i + 1..s.end[i] {
                y[i] -= self.lu[j][i] * y[j];
            }
        }
        for (k, &p) in self.perm.iter().enumerate() {
            b[s.rows[p]] = y[k];
        }
    }
}

/// LU with partial pivoting of the S × S block whose entry (i, j) is
/// `entry(i, j)`, factorised on the stack and written to `m` and `perm` at
/// rows and columns `o..o + S`.
// The elimination in its textbook index form (Golub & Van Loan alg. 3.4.1), as `factor_block`.
#[allow(clippy::needless_range_loop)]
fn factor_fixed<const S: usize, const N: usize>(
    m: &mut [[f64; N]; N],
    perm: &mut [usize; N],
    o: usize,
    entry: impl Fn(usize, usize) -> f64,
) {
    // Plain loops: `array::from_fn` with a closure inside is not inlined here
    // (a call per entry, measured with callgrind on the rig run).
    let mut a = [[0.0; S]; S];
    let mut p = [0; S];
    for (i, (row, pi)) in a.iter_mut().zip(&mut p).enumerate() {
        *pi = i;
        for (j, x) in row.iter_mut().enumerate() {
            *x = entry(i, j);
        }
    }
    for k in 0..S {
        let mut pivot_row = k;
        let mut best = a[k][k].abs();
        for i in k + 1..S {
            if a[i][k].abs() > best {
                best = a[i][k].abs();
                pivot_row = i;
            }
        }
        if pivot_row != k {
            a.swap(k, pivot_row);
            p.swap(k, pivot_row);
        }
        let pivot = a[k][k];
        if pivot == 0.0 {
            continue;
        }
        for i in k + 1..S {
            let f = a[i][k] / pivot;
            a[i][k] = f;
            for j in k + 1..S {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    for (i, row) in a.iter().enumerate() {
        m[o + i][o..o + S].copy_from_slice(row);
        perm[o + i] = o + p[i];
    }
}

/// [`factor_fixed`] for a block of any size, rows and columns `start..end`.
fn factor_block<const N: usize>(m: &mut [[f64; N]; N], perm: &mut [usize; N], start: usize, end: usize) {
    for k in start..end {
        let mut p = k;
        let mut best = m[k][k].abs();
        for (i, row) in m.iter().enumerate().take(end).skip(k + 1) {
            if row[k].abs() > best {
                best = row[k].abs();
                p = i;
            }
        }
        if p != k {
            let (upper, lower) = m.split_at_mut(p);
            upper[k][start..end].swap_with_slice(&mut lower[0][start..end]);
            perm.swap(k, p);
        }
        let pivot = m[k][k];
        if pivot == 0.0 {
            continue;
        }
        let (top, below) = m.split_at_mut(k + 1);
        let pivot_row = &top[k];
        for row in &mut below[..end - k - 1] {
            let f = row[k] / pivot;
            row[k] = f;
            for j in k + 1..end {
                row[j] -= f * pivot_row[j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lu::Lu;

    /// Two interleaved 2 × 2 blocks: rows {0, 2} × columns {1, 3} and rows {1, 3} × columns {0, 2}.
    const A: [[f64; 4]; 4] = [[0.0, 2.0, 0.0, -1.0], [3.0, 0.0, 0.5, 0.0], [0.0, 0.25, 0.0, 4.0], [-1.0, 0.0, 2.0, 0.0]];

    fn pattern<const N: usize>(a: &[[f64; N]; N]) -> Vec<(usize, usize)> {
        (0..N).flat_map(|i| (0..N).map(move |j| (i, j))).filter(|&(i, j)| a[i][j] != 0.0).collect()
    }

    #[test]
    fn finds_interleaved_blocks() {
        let b = Blocks::<4>::from_pattern(pattern(&A));
        assert_eq!(b.sizes(), vec![2, 2]);
        assert_eq!((b.rows, b.cols), ([0, 2, 1, 3], [1, 3, 0, 2]));
    }

    #[test]
    fn solves_like_the_dense_lu() {
        let blocks = Blocks::<4>::from_pattern(pattern(&A));
        let lu = BlockLu::new(&A, &blocks);
        let (mut x, mut want) = ([1.0, -2.0, 0.5, 4.0], [1.0, -2.0, 0.5, 4.0]);
        lu.solve(&mut x);
        Lu::new(A).solve(&mut want);
        for i in 0..4 {
            assert!((x[i] - want[i]).abs() < 1e-15, "{x:?} against {want:?}");
        }
        // And the residual, independently of either factorisation.
        for (row, b) in A.iter().zip([1.0, -2.0, 0.5, 4.0]) {
            let r: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum::<f64>() - b;
            assert!(r.abs() < 1e-14);
        }
        assert!(lu.pivot_ratio() > 0.01);
    }

    #[test]
    fn a_block_of_five_factors_like_the_dense_lu() {
        // Sizes above four take the loop of any size; with a 1 × 1 block beside it.
        let mut a: [[f64; 6]; 6] = std::array::from_fn(|i| {
            std::array::from_fn(|j| if i < 5 && j < 5 { ((3 * i + 7 * j) % 11) as f64 - 5.0 + if i == j { 0.5 } else { 0.0 } } else { 0.0 })
        });
        a[5][5] = -2.0;
        let blocks = Blocks::<6>::from_pattern(pattern(&a));
        assert_eq!(blocks.sizes(), vec![5, 1]);
        let b = [1.0, -2.0, 0.5, 4.0, 3.0, -1.0];
        let (mut x, mut want) = (b, b);
        BlockLu::new(&a, &blocks).solve(&mut x);
        Lu::new(a).solve(&mut want);
        for i in 0..6 {
            assert!((x[i] - want[i]).abs() < 1e-12 * want[i].abs().max(1.0), "{x:?} against {want:?}");
        }
    }

    #[test]
    fn factors_chosen_columns_of_a_wider_matrix_as_the_matrix_of_those_columns() {
        // A with two columns of zeros interleaved: columns 0, 2, 4, 5 of `wide` are A's.
        let wide: [[f64; 6]; 4] = std::array::from_fn(|i| [A[i][0], 0.0, A[i][1], 0.0, A[i][2], A[i][3]]);
        let blocks = Blocks::<4>::from_pattern(pattern(&A));
        let (mut x, mut want) = ([1.0, -2.0, 0.5, 4.0], [1.0, -2.0, 0.5, 4.0]);
        BlockLu::from_columns(&wide, &[0, 2, 4, 5], &blocks).solve(&mut x);
        BlockLu::new(&A, &blocks).solve(&mut want);
        assert_eq!(x, want);
    }

    #[test]
    fn solves_the_transpose_like_the_dense_lu() {
        // Interleaved blocks, so that the row and column permutations both act.
        let blocks = Blocks::<4>::from_pattern(pattern(&A));
        let lu = BlockLu::new(&A, &blocks);
        let b = [1.0, -2.0, 0.5, 4.0];
        let (mut x, mut want) = (b, b);
        lu.solve_transpose(&mut x);
        Lu::new(A).solve_transpose(&mut want);
        for i in 0..4 {
            assert!((x[i] - want[i]).abs() < 1e-15, "{x:?} against {want:?}");
        }
        // Aᵀ x = b, independently of either factorisation.
        for (j, b) in b.iter().enumerate() {
            let r: f64 = (0..4).map(|i| A[i][j] * x[i]).sum::<f64>() - b;
            assert!(r.abs() < 1e-14, "column {j}: {r}");
        }
        assert_eq!(lu.smallest_pivot(), Lu::new(A).smallest_pivot());
    }

    #[test]
    fn pivots_inside_a_block() {
        // The first block needs a row swap: its (0, 0) entry is zero.
        let a = [[0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]];
        let blocks = Blocks::<3>::from_pattern(pattern(&a));
        assert_eq!(blocks.sizes(), vec![2, 1]);
        let mut x = [1.0, 2.0, 4.0];
        BlockLu::new(&a, &blocks).solve(&mut x);
        assert_eq!(x, [1.0, 1.0, 2.0]);
    }

    #[test]
    fn a_structurally_singular_pattern_is_one_dense_block() {
        // Column 2 appears in no row: no perfect partition.
        let b = Blocks::<3>::from_pattern([(0, 0), (1, 1), (2, 0), (2, 1)]);
        assert_eq!(b, Blocks::dense());
        assert_eq!(Blocks::<3>::from_pattern([(0, 0), (1, 1), (2, 5)]), Blocks::dense());
    }

    #[test]
    fn reports_rank_loss_in_a_block() {
        let a = [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]];
        let blocks = Blocks::<3>::from_pattern([(0, 0), (0, 1), (1, 0), (1, 1), (2, 2)]);
        assert_eq!(BlockLu::new(&a, &blocks).pivot_ratio(), 0.0);
    }
}

//! Factorisations at run-time sizes: the Cholesky factorisation of a
//! symmetric positive definite matrix (the mass matrix M̄) and the solve of the
//! saddle-point system of the constrained equations of motion, each
//! dispatched by size between the hand-written code and faer.
//!
//! The saddle-point system, with the sign conventions of
//! [`accelerations`](crate::dynamics::accelerations) (thesis ch. 4 eq. 10–22):
//!
//! ```text
//! [ M    Φ_zᵀ ] [ z̈ ]   [ f ]
//! [ Φ_z  0    ] [ λ  ] = [ γ ]
//! ```
//!
//! solved by the range-space (Schur complement) method, M = L Lᵀ,
//! W = L⁻¹ Φ_zᵀ, S = Wᵀ W = Φ_z M⁻¹ Φ_zᵀ, S λ = Wᵀ L⁻¹ f − γ,
//! z̈ = L⁻ᵀ (L⁻¹ f − W λ) (Nocedal & Wright, *Numerical Optimization*,
//! 2nd ed., §16.2).
//!
//! | path | what | where it is used |
//! |---|---|---|
//! | [`hand`] | the algorithms of [`Cholesky`](crate::cholesky::Cholesky) and `accelerations` on slices, same operation order | [`Spd`] and [`saddle_point`] below their crossover |
//! | [`dense`] | faer's blocked Cholesky, triangular solves and `matmul` | at and above the crossover |
//! | [`sparse`] | faer's sparse Cholesky (AMD ordering) and sparse LU of the whole KKT matrix | chosen by the caller, for sparse M̄ and Φ_z |
//!
//! The fixed-size code (`Cholesky<N>`, `accelerations::<N, M>`) is unchanged
//! and still what the arm runs: at its sizes (N ≤ 16) it is the fastest of
//! all, 1.5–14× faster than the run-time paths (`solver/README.md` has the
//! figures), and keeping it keeps the arm's results bit for bit.
//!
//! The sparse paths are not dispatched to: whether they pay depends on the
//! pattern. Measured (same README): [`sparse::SparseKkt`] beats dense faer
//! from n ≈ 100 on for a chain of bodies (block-tridiagonal M̄, two rows per
//! joint; 3.5× at n = 192, 45× at n = 768) and for independent arms (block
//! diagonal; 1.6× at n = 128, 6.7× at 256), and loses below (3× slower at
//! n = 32).
//!
//! Every path reports rank loss as the fixed-size code does, through the
//! pivot ratio (smallest over largest Cholesky pivot) against
//! [`RANK_TOLERANCE`](crate::dynamics::RANK_TOLERANCE): a matrix that is not
//! positive definite or a dependent constraint row is an error, never a NaN.

pub mod dense;
pub mod hand;
pub mod sparse;

#[cfg(test)]
mod tests;

use crate::dynamics::DynamicsError;

/// From this size n on, [`Spd::new`] factorises with faer; below it with the
/// hand-written Cholesky.
///
/// Measured by `cargo bench -p bench --bench factor -- --quick --warm-up-time 1`
/// (group `cholesky`: factor and one solve of a random SPD matrix, seeded),
/// one run on the shared 2-core VM at load 4 (2026-12-17): hand-written
/// against faer 1.57 / 2.15 µs at n = 16, 2.37 / 2.52 µs at 20, 3.77 / 3.35 µs
/// at 24, 8.1 / 5.5 µs at 32, 58 / 20 µs at 64 (every n in `solver/README.md`).
/// An earlier run without n = 20 put it between 16 and 24 as well.
pub const CHOLESKY_CROSSOVER: usize = 24;

/// From this number of coordinates n on, [`saddle_point`] solves with faer;
/// below it with the hand-written Schur complement.
///
/// Measured by the same command (group `saddle`: m = n/2 dense constraint
/// rows), the same run: hand-written against faer 4.6 / 6.1 µs at n = 16,
/// 8.3 / 6.4 µs at 20, 11.9 / 9.7 µs at 24, 42 / 20 µs at 32, 300 / 40 µs at 64.
/// The earlier run: 3.1 / 3.0 µs at 16, 8.2 / 5.2 µs at 24.
pub const SADDLE_CROSSOVER: usize = 20;

/// Why a factorisation or solve failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FactorError {
    /// M is not positive definite (or a pivot was NaN).
    #[error("the matrix is not positive definite (pivot ratio {pivot_ratio:.2e})")]
    NotDefinite {
        /// Smallest over largest Cholesky pivot.
        pivot_ratio: f64,
    },
    /// The constraint rows are dependent: S = Φ_z M⁻¹ Φ_zᵀ is singular.
    #[error("the constraint Jacobian lost rank (pivot ratio {pivot_ratio:.2e} of Φ_z M⁻¹ Φ_zᵀ)")]
    Singular {
        /// Smallest over largest Cholesky pivot of the Schur complement (0 from the sparse LU).
        pivot_ratio: f64,
    },
    /// The inputs do not have the sizes they claim.
    #[error("bad shapes: {0}")]
    Shape(&'static str),
}

impl FactorError {
    /// As the error the dynamics report at time `t`
    /// ([`DynamicsError::MassNotDefinite`], [`DynamicsError::Singular`]).
    pub fn at(self, t: f64) -> DynamicsError {
        match self {
            FactorError::NotDefinite { pivot_ratio } => DynamicsError::MassNotDefinite { t, pivot_ratio },
            FactorError::Singular { pivot_ratio } => DynamicsError::Singular { t, pivot_ratio },
            FactorError::Shape(s) => DynamicsError::Options(s),
        }
    }
}

/// A Cholesky factorisation at run-time size, by the path [`CHOLESKY_CROSSOVER`] picks.
#[derive(Clone, Debug)]
pub enum Spd {
    /// Below the crossover.
    Hand(hand::HandCholesky),
    /// At or above it.
    Faer(dense::FaerCholesky),
}

impl Spd {
    /// Factorises the symmetric n × n `a` (row-major; its lower triangle is read).
    ///
    /// # Panics
    /// If `a.len() != n * n`.
    pub fn new(a: &[f64], n: usize) -> Self {
        if n < CHOLESKY_CROSSOVER { Spd::Hand(hand::HandCholesky::new(a, n)) } else { Spd::Faer(dense::FaerCholesky::new(a, n)) }
    }

    /// The smallest pivot over the largest: 0 if A is not positive definite.
    pub fn pivot_ratio(&self) -> f64 {
        match self {
            Spd::Hand(c) => c.pivot_ratio(),
            Spd::Faer(c) => c.pivot_ratio(),
        }
    }

    /// Solves A x = b in place. Meaningful only when the pivot ratio is not 0.
    pub fn solve(&self, b: &mut [f64]) {
        match self {
            Spd::Hand(c) => c.solve(b),
            Spd::Faer(c) => c.solve(b),
        }
    }
}

/// The saddle-point system at run-time sizes: n coordinates, m constraint
/// rows, row-major slices.
#[derive(Clone, Copy, Debug)]
pub struct Saddle<'a> {
    /// n.
    pub n: usize,
    /// m.
    pub m: usize,
    /// M, n × n, symmetric positive definite (its lower triangle is read).
    pub mass: &'a [f64],
    /// Φ_z, m × n.
    pub jac: &'a [f64],
    /// f, n.
    pub force: &'a [f64],
    /// γ, m.
    pub gamma: &'a [f64],
}

impl Saddle<'_> {
    /// (n, m) if every slice has its size.
    pub(crate) fn check(&self) -> Result<(usize, usize), FactorError> {
        let (n, m) = (self.n, self.m);
        if self.mass.len() != n * n || self.jac.len() != m * n || self.force.len() != n || self.gamma.len() != m {
            return Err(FactorError::Shape("M must be n × n, Φ_z m × n, f of n entries and γ of m"));
        }
        Ok((n, m))
    }
}

/// z̈ and λ, and the pivot ratios of the two factorisations.
#[derive(Clone, Debug, PartialEq)]
pub struct SaddleSolution {
    /// z̈ (n).
    pub zdd: Vec<f64>,
    /// λ (m).
    pub lambda: Vec<f64>,
    /// The pivot ratio of M's Cholesky (NaN from the sparse LU, which has none).
    pub mass_pivot_ratio: f64,
    /// The pivot ratio of S's Cholesky (NaN from the sparse LU).
    pub schur_pivot_ratio: f64,
}

/// Solves the saddle-point system by the path [`SADDLE_CROSSOVER`] picks.
pub fn saddle_point(p: &Saddle<'_>) -> Result<SaddleSolution, FactorError> {
    if p.n < SADDLE_CROSSOVER { hand::saddle(p) } else { dense::saddle(p) }
}

//! Newton's method for a square system r(x) = 0 with its analytic Jacobian,
//! a backtracking line search and explicit failure modes.
//!
//! ```text
//! J(x_k) Δ = −r(x_k),   x_{k+1} = x_k + λ Δ,   λ = 1, ½, ¼, … until ‖r(x_{k+1})‖₂ ≤ (1 − 10⁻⁴ λ) ‖r(x_k)‖₂
//! ```
//!
//! (the Armijo condition on ½‖r‖², Dennis & Schnabel alg. 6.3.1). Converged
//! when ‖r‖∞ ≤ tolerance. The Jacobian is factorised on the stack ([`Lu`]); a
//! pivot ratio below `rank_tolerance` is reported as rank loss, never solved.

use crate::lu::Lu;

/// A square system of N equations in N unknowns.
pub trait SquareSystem<const N: usize> {
    /// Writes r(x) and J = ∂r/∂x (row-major) at `x`.
    fn residual_and_jacobian(&self, x: &[f64; N], r: &mut [f64; N], j: &mut [[f64; N]; N]);
}

/// Settings of [`newton`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct NewtonOptions {
    /// Converged when ‖r‖∞ is at most this.
    pub tolerance: f64,
    /// At most this many Newton steps.
    pub max_iterations: usize,
    /// The line search gives up below this step fraction.
    pub min_step: f64,
    /// A Jacobian whose smallest pivot over its largest is below this has lost rank.
    pub rank_tolerance: f64,
}

impl Default for NewtonOptions {
    /// Tolerance 1e-12, 30 iterations, steps down to 2⁻²⁰, rank tolerance 1e-12.
    fn default() -> Self {
        NewtonOptions { tolerance: 1e-12, max_iterations: 30, min_step: 1.0 / 1_048_576.0, rank_tolerance: 1e-12 }
    }
}

impl NewtonOptions {
    /// With another residual tolerance.
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// With another iteration limit.
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }
}

/// How a converged solve went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NewtonInfo {
    /// Newton steps taken (0 if the start already satisfied the tolerance).
    pub iterations: usize,
    /// Evaluations of r and J.
    pub evaluations: usize,
    /// ‖r‖∞ at the solution.
    pub residual: f64,
}

/// Why a solve failed; every variant carries where it stopped.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NewtonError {
    /// The iteration limit was reached.
    #[error("Newton did not converge in {iterations} iterations: the residual is {residual:.3e}, the tolerance {tolerance:.1e}")]
    MaxIterations {
        /// Steps taken.
        iterations: usize,
        /// ‖r‖∞ where it stopped.
        residual: f64,
        /// The tolerance asked for.
        tolerance: f64,
    },
    /// The Jacobian lost rank (for a posture: a stretched or locked limb).
    #[error("the Jacobian lost rank at iteration {iteration} (pivot ratio {pivot_ratio:.2e}), with the residual at {residual:.3e}")]
    Singular {
        /// The step at which it happened.
        iteration: usize,
        /// ‖r‖∞ there.
        residual: f64,
        /// Smallest over largest pivot of the LU factorisation.
        pivot_ratio: f64,
    },
    /// No step fraction down to `min_step` reduced the residual.
    #[error("the line search found no decrease at iteration {iteration}, with the residual at {residual:.3e}")]
    Stalled {
        /// The step at which it happened.
        iteration: usize,
        /// ‖r‖∞ there.
        residual: f64,
    },
    /// The residual or the Jacobian was not finite.
    #[error("the residual or its Jacobian is not finite at iteration {iteration}")]
    NonFinite {
        /// The step at which it happened.
        iteration: usize,
    },
}

impl NewtonError {
    /// ‖r‖∞ where the solve stopped (infinite if not finite).
    pub fn residual(&self) -> f64 {
        match *self {
            NewtonError::MaxIterations { residual, .. }
            | NewtonError::Singular { residual, .. }
            | NewtonError::Stalled { residual, .. } => residual,
            NewtonError::NonFinite { .. } => f64::INFINITY,
        }
    }
}

fn norm_inf<const N: usize>(r: &[f64; N]) -> f64 {
    r.iter().fold(0.0f64, |a, v| if v.is_nan() { f64::NAN } else { a.max(v.abs()) })
}

fn norm2<const N: usize>(r: &[f64; N]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn finite<const N: usize>(r: &[f64; N], j: &[[f64; N]; N]) -> bool {
    r.iter().all(|v| v.is_finite()) && j.iter().flatten().all(|v| v.is_finite())
}

/// Solves `sys` from the start `x` (overwritten with the solution, or left at
/// the last iterate on failure).
pub fn newton<S: SquareSystem<N>, const N: usize>(sys: &S, x: &mut [f64; N], opts: &NewtonOptions) -> Result<NewtonInfo, NewtonError> {
    newton_with_jacobian(sys, x, opts, &mut [[0.0; N]; N])
}

/// [`newton`], leaving in `j` the Jacobian at the solution (evaluated there
/// for the convergence test anyway), for a caller that needs it next.
pub fn newton_with_jacobian<S: SquareSystem<N>, const N: usize>(
    sys: &S,
    x: &mut [f64; N],
    opts: &NewtonOptions,
    j: &mut [[f64; N]; N],
) -> Result<NewtonInfo, NewtonError> {
    let mut r = [0.0; N];
    sys.residual_and_jacobian(x, &mut r, j);
    let mut evaluations = 1;
    if !finite(&r, j) {
        return Err(NewtonError::NonFinite { iteration: 0 });
    }
    let mut residual = norm_inf(&r);
    if residual <= opts.tolerance {
        return Ok(NewtonInfo { iterations: 0, evaluations, residual });
    }
    for iteration in 1..=opts.max_iterations {
        let lu = Lu::new(*j);
        let pivot_ratio = lu.pivot_ratio();
        if pivot_ratio < opts.rank_tolerance {
            return Err(NewtonError::Singular { iteration, residual, pivot_ratio });
        }
        let mut step = r.map(|v| -v);
        lu.solve(&mut step);
        let base = *x;
        let norm = norm2(&r);
        let mut lambda = 1.0;
        loop {
            for k in 0..N {
                x[k] = base[k] + lambda * step[k];
            }
            sys.residual_and_jacobian(x, &mut r, j);
            evaluations += 1;
            if finite(&r, j) && norm2(&r) <= (1.0 - 1e-4 * lambda) * norm {
                break;
            }
            lambda *= 0.5;
            if lambda < opts.min_step {
                *x = base;
                return Err(NewtonError::Stalled { iteration, residual });
            }
        }
        residual = norm_inf(&r);
        if residual <= opts.tolerance {
            return Ok(NewtonInfo { iterations: iteration, evaluations, residual });
        }
    }
    Err(NewtonError::MaxIterations { iterations: opts.max_iterations, residual, tolerance: opts.tolerance })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x² + y² = 4, x y = 1: a circle and a hyperbola.
    struct Circle;
    impl SquareSystem<2> for Circle {
        fn residual_and_jacobian(&self, x: &[f64; 2], r: &mut [f64; 2], j: &mut [[f64; 2]; 2]) {
            *r = [x[0] * x[0] + x[1] * x[1] - 4.0, x[0] * x[1] - 1.0];
            *j = [[2.0 * x[0], 2.0 * x[1]], [x[1], x[0]]];
        }
    }

    #[test]
    fn converges_quadratically_to_the_closed_form() {
        let mut x = [2.0, 0.3];
        let info = newton(&Circle, &mut x, &NewtonOptions::default()).unwrap();
        // x = √(2 + √3), y = 1/x.
        let want = (2.0 + 3f64.sqrt()).sqrt();
        assert!((x[0] - want).abs() < 1e-14 && (x[1] - 1.0 / want).abs() < 1e-14, "{x:?}");
        assert!(info.residual <= 1e-12 && info.iterations <= 7, "{info:?}");
    }

    #[test]
    fn a_converged_start_takes_no_step() {
        let s = (2.0 + 3f64.sqrt()).sqrt();
        let mut x = [s, 1.0 / s];
        let info = newton(&Circle, &mut x, &NewtonOptions::default().with_tolerance(1e-9)).unwrap();
        assert_eq!(info.iterations, 0);
    }

    #[test]
    fn reports_rank_loss_on_the_symmetry_line() {
        // On x = y the Jacobian [[2x, 2x], [x, x]] is singular.
        let mut x = [1.0, 1.0];
        let err = newton(&Circle, &mut x, &NewtonOptions::default()).unwrap_err();
        assert!(matches!(err, NewtonError::Singular { iteration: 1, .. }), "{err}");
        assert!(err.to_string().contains("lost rank"));
    }

    /// x² + 1 = 0 has no real root: Newton wanders and the line search stalls.
    struct NoRoot;
    impl SquareSystem<1> for NoRoot {
        fn residual_and_jacobian(&self, x: &[f64; 1], r: &mut [f64; 1], j: &mut [[f64; 1]; 1]) {
            *r = [x[0] * x[0] + 1.0];
            *j = [[2.0 * x[0]]];
        }
    }

    #[test]
    fn reports_failure_with_the_residual() {
        let mut x = [0.7];
        let err = newton(&NoRoot, &mut x, &NewtonOptions::default()).unwrap_err();
        assert!(err.residual() >= 1.0, "{err}");
        assert!(matches!(err, NewtonError::Stalled { .. } | NewtonError::MaxIterations { .. } | NewtonError::Singular { .. }), "{err}");
    }

    struct Nan;
    impl SquareSystem<1> for Nan {
        fn residual_and_jacobian(&self, _: &[f64; 1], r: &mut [f64; 1], j: &mut [[f64; 1]; 1]) {
            *r = [f64::NAN];
            *j = [[1.0]];
        }
    }

    #[test]
    fn a_nan_is_an_error_not_a_number() {
        let mut x = [0.0];
        assert_eq!(newton(&Nan, &mut x, &NewtonOptions::default()), Err(NewtonError::NonFinite { iteration: 0 }));
    }
}

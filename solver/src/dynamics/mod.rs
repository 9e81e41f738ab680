//! Constrained dynamics: the index-1 equations of motion, projection onto the
//! constraint manifold, and time integration (thesis ch. 4 eq. 10–22, 28–31;
//! spec §6).
//!
//! A [`Dae`] is a mechanical system of N coordinates z with M holonomic
//! constraints Φ(z, t) = 0 and multipliers λ:
//!
//! ```text
//! M(z) z̈ + Φ_zᵀ λ = f(t, z, ż)          (the applied, gravity and velocity-dependent inertial forces)
//! Φ_z z̈            = γ(t, z, ż)          (Φ differentiated twice: γ = −Φ_zz(ż, ż) − 2 Φ_zt ż − Φ_tt)
//! ```
//!
//! [`accelerations`] solves this saddle-point system by the range-space
//! (Schur complement) method: with M = L Lᵀ,
//!
//! ```text
//! M = L Lᵀ,   W = L⁻¹ Φ_zᵀ,   g = L⁻¹ f,   (Wᵀ W) λ = Wᵀ g − γ,   z̈ = L⁻ᵀ (g − W λ)
//! ```
//!
//! two fixed-size Cholesky factorisations (N × N and M × M) instead of one
//! indefinite (N + M) × (N + M) solve, which stable const generics cannot size.
//! The integrators ([`Integrator`], run by [`simulate`]) integrate this ODE and hold the drift down by
//! projecting z and ż back onto Φ = 0 and Φ_z ż + Φ_t = 0 after every step
//! ([`project`]), in the metric of the mass matrix — all but
//! [`Integrator::PartitionedRk4`], which integrates the N − M independent
//! coordinates only and solves the others onto the constraints at every stage
//! (generalized coordinate partitioning, Wehage & Haug 1982; Haug 1989 ch. 13):
//! [`partitioned_motion`] is its solve at one state.

mod adams;
mod integrate;
mod partitioned;

pub use adams::MAX_ADAMS_ORDER;
pub use integrate::{Integrator, RunOptions, RunReport, Sample, Stepper, simulate};
pub use partitioned::{DEPENDENT_RANK_TOLERANCE, Independent, PartitionedMotion, partitioned_motion};

use crate::cholesky::Cholesky;

/// The terms of the constrained equations of motion at one (t, z, ż).
#[derive(Clone, Debug, PartialEq)]
pub struct Terms<const N: usize, const M: usize> {
    /// M(z), symmetric positive definite.
    pub mass: [[f64; N]; N],
    /// f(t, z, ż): applied forces, gravity, minus the velocity-dependent inertial forces.
    pub force: [f64; N],
    /// Φ(z, t).
    pub phi: [f64; M],
    /// Φ_z (M × N).
    pub jac: [[f64; N]; M],
    /// ∂Φ/∂t, so that the velocity constraint is Φ_z ż + Φ_t = 0.
    pub phi_t: [f64; M],
    /// γ, the right-hand side of the acceleration constraint Φ_z z̈ = γ.
    pub gamma: [f64; M],
}

impl<const N: usize, const M: usize> Default for Terms<N, M> {
    fn default() -> Self {
        Terms { mass: [[0.0; N]; N], force: [0.0; N], phi: [0.0; M], jac: [[0.0; N]; M], phi_t: [0.0; M], gamma: [0.0; M] }
    }
}

/// The position and velocity levels of the constraints at one (t, z): what a
/// Newton solve of Φ(z, t) = 0 and the velocity constraint Φ_z ż + Φ_t = 0
/// need, without the masses, forces and second derivatives of [`Terms`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintTerms<const N: usize, const M: usize> {
    /// Φ(z, t).
    pub phi: [f64; M],
    /// Φ_z (M × N).
    pub jac: [[f64; N]; M],
    /// ∂Φ/∂t.
    pub phi_t: [f64; M],
}

impl<const N: usize, const M: usize> Default for ConstraintTerms<N, M> {
    fn default() -> Self {
        ConstraintTerms { phi: [0.0; M], jac: [[0.0; N]; M], phi_t: [0.0; M] }
    }
}

/// A constrained mechanical system, as the integrators see it.
pub trait Dae<const N: usize, const M: usize> {
    /// Writes every field of `out` at (t, z, ż).
    fn terms(&self, t: f64, z: &[f64; N], zd: &[f64; N], out: &mut Terms<N, M>);

    /// Writes Φ, Φ_z and Φ_t at (t, z). The partitioned integrator calls it
    /// in its Newton iterations on the dependent coordinates, so a system
    /// with a cheaper constraint-only evaluation should provide it (a
    /// generated model does: [`crate::multibody::Multibody`] calls its
    /// `constraints_and_jacobians` kernel). By default, from [`Dae::terms`] at ż = 0.
    fn constraints(&self, t: f64, z: &[f64; N], out: &mut ConstraintTerms<N, M>) {
        let mut terms = Terms::default();
        self.terms(t, z, &[0.0; N], &mut terms);
        (out.phi, out.jac, out.phi_t) = (terms.phi, terms.jac, terms.phi_t);
    }

    /// The structural nonzeros of Φ_z, if the system knows them: `true` where
    /// an entry may be nonzero at some state, `false` where it is zero at
    /// every state. The partitioned integrator splits the dependent block Φ_u
    /// into decoupled blocks by it (the arm's two hands) and factorises them
    /// one by one. By default `None`: Φ_z dense.
    fn jacobian_pattern(&self) -> Option<[[bool; N]; M]> {
        None
    }

    /// The potential energy of the conservative forces, if the system has one
    /// (so that ½ żᵀ M ż + V is conserved when nothing else acts).
    fn potential(&self, _t: f64, _z: &[f64; N]) -> Option<f64> {
        None
    }
}

/// Accelerations and multipliers at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<const N: usize, const M: usize> {
    /// z̈.
    pub zdd: [f64; N],
    /// λ: the constraint forces, Φ_zᵀ λ being the generalized force the
    /// constraints take from the system (M z̈ = f − Φ_zᵀ λ).
    pub lambda: [f64; M],
}

/// Why a dynamics computation failed, and when.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// The mass matrix is not positive definite.
    #[error("at t = {t:.6} s the mass matrix is not positive definite (pivot ratio {pivot_ratio:.2e})")]
    MassNotDefinite {
        /// The time.
        t: f64,
        /// Smallest over largest Cholesky pivot.
        pivot_ratio: f64,
    },
    /// The constraint rows became dependent (for an arm: stretched or locked).
    #[error(
        "at t = {t:.6} s the constraint Jacobian lost rank (pivot ratio {pivot_ratio:.2e} of Φ_z M⁻¹ Φ_zᵀ): a singular posture, \
         where the constraints no longer determine the constraint forces"
    )]
    Singular {
        /// The time.
        t: f64,
        /// Smallest over largest Cholesky pivot of the Schur complement.
        pivot_ratio: f64,
    },
    /// The projection back onto Φ = 0 did not converge.
    #[error("at t = {t:.6} s the projection onto the constraints did not converge: |Φ| = {residual:.3e} after {iterations} iterations")]
    Projection {
        /// The time.
        t: f64,
        /// ‖Φ‖∞ where it stopped.
        residual: f64,
        /// Iterations taken.
        iterations: usize,
    },
    /// The implicit step's Newton iteration did not converge.
    #[error(
        "at t = {t:.6} s the implicit step of {h:.3e} s did not converge ({iterations} iterations, update {update:.3e}): \
         take a smaller step"
    )]
    StepNotConverged {
        /// The time at the start of the step.
        t: f64,
        /// The step size.
        h: f64,
        /// Newton iterations taken.
        iterations: usize,
        /// The size of the last update.
        update: f64,
    },
    /// The adaptive step size fell below its floor.
    #[error("at t = {t:.6} s the error control asks for a step of {h:.3e} s, below the floor of {h_min:.1e} s")]
    StepTooSmall {
        /// The time.
        t: f64,
        /// The step asked for.
        h: f64,
        /// The floor.
        h_min: f64,
    },
    /// A state, force or acceleration was NaN or infinite.
    #[error("at t = {t:.6} s the state or its derivatives are not finite: the step is too large for this system, or an input is")]
    NonFinite {
        /// The time.
        t: f64,
    },
    /// The run's options are inconsistent.
    #[error("bad run options: {0}")]
    Options(&'static str),
    /// The partitioned method's dependent block of Φ_z lost rank.
    #[error(
        "at t = {t:.6} s the dependent coordinates' block of the constraint Jacobian lost rank (pivot ratio {pivot_ratio:.2e}): \
         the independent coordinates no longer determine the others; choose other independent coordinates"
    )]
    DependentSingular {
        /// The time.
        t: f64,
        /// Smallest LU pivot of the dependent block over the largest entry of Φ_z.
        pivot_ratio: f64,
    },
    /// The partitioned method's Newton solve for the dependent coordinates did not converge.
    #[error(
        "at t = {t:.6} s the dependent coordinates did not converge onto the constraints: |Φ| = {residual:.3e} after {iterations} \
         Newton iterations (take a smaller step)"
    )]
    DependentNotConverged {
        /// The time.
        t: f64,
        /// ‖Φ‖∞ where it stopped.
        residual: f64,
        /// Iterations taken.
        iterations: usize,
    },
}

/// The factorised mass matrix M = L Lᵀ, W = L⁻¹ Φ_zᵀ (stored by rows: row r
/// is L⁻¹ times row r of Φ_z) and the factorised Schur complement
/// Φ_z M⁻¹ Φ_zᵀ = Wᵀ W. Only forward substitutions build it; each use needs
/// one back substitution.
pub(crate) struct Factored<const N: usize, const M: usize> {
    pub(crate) mass: Cholesky<N>,
    pub(crate) w: [[f64; N]; M],
    pub(crate) schur: Cholesky<M>,
}

/// Below this pivot ratio a factorisation is taken as singular.
pub const RANK_TOLERANCE: f64 = 1e-13;

pub(crate) fn factor<const N: usize, const M: usize>(t: f64, terms: &Terms<N, M>) -> Result<Factored<N, M>, DynamicsError> {
    let mass = Cholesky::new(&terms.mass);
    if mass.pivot_ratio() < RANK_TOLERANCE {
        return Err(DynamicsError::MassNotDefinite { t, pivot_ratio: mass.pivot_ratio() });
    }
    let mut w = terms.jac;
    for row in &mut w {
        mass.forward(row);
    }
    let mut s = [[0.0; M]; M];
    for i in 0..M {
        for j in 0..=i {
            let v: f64 = (0..N).map(|k| w[i][k] * w[j][k]).sum();
            s[i][j] = v;
            s[j][i] = v;
        }
    }
    let schur = Cholesky::new(&s);
    if schur.pivot_ratio() < RANK_TOLERANCE {
        return Err(DynamicsError::Singular { t, pivot_ratio: schur.pivot_ratio() });
    }
    Ok(Factored { mass, w, schur })
}

impl<const N: usize, const M: usize> Factored<N, M> {
    /// The minimum-norm correction in the metric of M: Δ = −M⁻¹ Φ_zᵀ (Φ_z M⁻¹ Φ_zᵀ)⁻¹ r,
    /// so that Φ_z Δ = −r.
    pub(crate) fn correction(&self, r: &[f64; M]) -> [f64; N] {
        let mut mu = *r;
        self.schur.solve(&mut mu);
        let mut d = [0.0; N];
        for (m, w) in mu.iter().zip(&self.w) {
            for k in 0..N {
                d[k] -= m * w[k];
            }
        }
        self.mass.backward(&mut d);
        d
    }
}

/// Solves the index-1 equations of motion for z̈ and λ.
///
/// From [`crate::factor::SADDLE_CROSSOVER`] coordinates on, by faer
/// ([`crate::factor::saddle_point`], the same range-space method), which is
/// the faster there; below it by the fixed-size code on the stack.
pub fn accelerations<const N: usize, const M: usize>(t: f64, terms: &Terms<N, M>) -> Result<Motion<N, M>, DynamicsError> {
    if N >= crate::factor::SADDLE_CROSSOVER {
        let mass: Vec<f64> = terms.mass.iter().flatten().copied().collect();
        let jac: Vec<f64> = terms.jac.iter().flatten().copied().collect();
        let p = crate::factor::Saddle { n: N, m: M, mass: &mass, jac: &jac, force: &terms.force, gamma: &terms.gamma };
        let s = crate::factor::saddle_point(&p).map_err(|e| e.at(t))?;
        return Ok(Motion { zdd: std::array::from_fn(|k| s.zdd[k]), lambda: std::array::from_fn(|r| s.lambda[r]) });
    }
    let f = factor(t, terms)?;
    Ok(solve_factored(&f, terms))
}

/// With g = L⁻¹ f: (Wᵀ W) λ = W g − γ, then z̈ = L⁻ᵀ (g − W λ).
pub(crate) fn solve_factored<const N: usize, const M: usize>(f: &Factored<N, M>, terms: &Terms<N, M>) -> Motion<N, M> {
    let mut g = terms.force;
    f.mass.forward(&mut g);
    let mut lambda: [f64; M] = std::array::from_fn(|r| (0..N).map(|k| f.w[r][k] * g[k]).sum::<f64>() - terms.gamma[r]);
    f.schur.solve(&mut lambda);
    let mut zdd = g;
    for (l, w) in lambda.iter().zip(&f.w) {
        for k in 0..N {
            zdd[k] -= l * w[k];
        }
    }
    f.mass.backward(&mut zdd);
    Motion { zdd, lambda }
}

/// Settings of [`project`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionOptions {
    /// Position projection stops when ‖Φ‖∞ is at most this.
    pub tolerance: f64,
    /// The velocity is corrected when ‖Φ_z ż + Φ_t‖∞ exceeds this.
    pub velocity_tolerance: f64,
    /// At most this many Gauss–Newton corrections.
    pub max_iterations: usize,
}

impl Default for ProjectionOptions {
    /// ‖Φ‖∞ ≤ 1e-12, ‖Φ_z ż + Φ_t‖∞ ≤ 1e-12, at most 8 corrections.
    fn default() -> Self {
        ProjectionOptions { tolerance: 1e-12, velocity_tolerance: 1e-12, max_iterations: 8 }
    }
}

/// Projects (z, ż) onto the constraint manifold: z by Gauss–Newton
/// corrections in the mass metric until ‖Φ‖∞ ≤ tolerance, then ż onto
/// Φ_z ż + Φ_t = 0 (the orthogonal projection in that metric) unless it
/// already holds within the velocity tolerance. Leaves in `terms` the terms at
/// the projected position and the velocity before its correction (so, when
/// ż needed none, those of the final state: [`Projected::current`]).
pub fn project<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z: &mut [f64; N],
    zd: &mut [f64; N],
    terms: &mut Terms<N, M>,
    opts: &ProjectionOptions,
) -> Result<Projected, DynamicsError> {
    project_factored(sys, t, z, zd, terms, opts).map(|(p, _)| p)
}

/// [`project`], also returning the factorisation of `terms` (that of the
/// final state when [`Projected::current`]).
pub(crate) fn project_factored<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z: &mut [f64; N],
    zd: &mut [f64; N],
    terms: &mut Terms<N, M>,
    opts: &ProjectionOptions,
) -> Result<(Projected, Factored<N, M>), DynamicsError> {
    let mut iterations = 0;
    let mut before = f64::NAN;
    loop {
        sys.terms(t, z, zd, terms);
        let residual = norm_inf(&terms.phi);
        if !residual.is_finite() {
            return Err(DynamicsError::NonFinite { t });
        }
        if iterations == 0 {
            before = residual;
        }
        let f = factor(t, terms)?;
        if residual <= opts.tolerance {
            let r: [f64; M] = std::array::from_fn(|i| (0..N).map(|k| terms.jac[i][k] * zd[k]).sum::<f64>() + terms.phi_t[i]);
            let velocity_moved = norm_inf(&r) > opts.velocity_tolerance;
            if velocity_moved {
                let d = f.correction(&r);
                for k in 0..N {
                    zd[k] += d[k];
                }
            }
            return Ok((Projected { before, after: residual, evaluations: iterations + 1, current: !velocity_moved }, f));
        }
        if iterations >= opts.max_iterations {
            return Err(DynamicsError::Projection { t, residual, iterations });
        }
        let d = f.correction(&terms.phi);
        for k in 0..N {
            z[k] += d[k];
        }
        iterations += 1;
    }
}

/// What a projection did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    /// ‖Φ‖∞ before.
    pub before: f64,
    /// ‖Φ‖∞ after.
    pub after: f64,
    /// Evaluations of the terms.
    pub evaluations: usize,
    /// Whether `terms` are those of the projected state (ż needed no correction).
    pub current: bool,
}

/// ½ żᵀ M ż.
pub fn kinetic_energy<const N: usize>(mass: &[[f64; N]; N], zd: &[f64; N]) -> f64 {
    let mut e = 0.0;
    for i in 0..N {
        let mz: f64 = (0..N).map(|j| mass[i][j] * zd[j]).sum();
        e += zd[i] * mz;
    }
    0.5 * e
}

pub(crate) fn norm_inf<const N: usize>(v: &[f64; N]) -> f64 {
    v.iter().fold(0.0f64, |a, x| if x.is_nan() { f64::NAN } else { a.max(x.abs()) })
}

#[cfg(test)]
mod adams_tests;
#[cfg(test)]
mod partitioned_tests;
#[cfg(test)]
mod tests;

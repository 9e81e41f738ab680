//! The posture of a redundant model: more free coordinates than constraint
//! rows, so the constraints alone leave a family of postures, and the one
//! taken is the static equilibrium of joint springs, gravity and point loads
//! with the constraints holding.
//!
//! With K the joint stiffness (symmetric), q_r the rest posture, τ_r the
//! torque the joints hold at rest, V_g the potential of gravity
//! ([`Potential`]) and constant forces F_k at points p_k(q), the posture is a
//! constrained minimum of
//!
//! ```text
//! Π(q) = ½ (q − q_r)ᵀ K (q − q_r) − τ_rᵀ (q − q_r) + V_g(q) − Σ_k F_k · p_k(q)     subject to C(q, u) = 0
//! ```
//!
//! over the free coordinates (the others held). Its KKT conditions, with the
//! constraint forces λ, are the static equilibrium τ_joint + Q_g + Σ J_kᵀ F_k
//! = C_qᵀ λ with τ_joint = τ_r − K (q − q_r):
//!
//! ```text
//! r(q_f, λ) = [ (∇Π + C_qᵀ λ)_f ]  = 0        J = [ H_ff    (C_q)_fᵀ ]
//!             [ C(q, u)          ]                 [ (C_q)_f     0    ]
//! ```
//!
//! solved by [`newton`](crate::newton::newton) on the (NF + NC)-square system (each torque row divided
//! by max(1, K_ii) so that stiff joints converge to their rounding floor), with the exact
//! Hessian of the Lagrangian H = K − K_g − Σ F_k · ∂²p_k/∂q² + Σ λ_i ∂²C_i/∂q²
//! (K_g = ∂Q_g/∂q from [`Potential::gravity_stiffness`]). The second
//! derivatives of the points and constraints come from the convective kernels
//! by polarisation: for a quadratic form P(v) = (∂(J v)/∂q) v,
//! ∂²p(e_a, e_b) = ½ [P(e_a + e_b) − P(e_a) − P(e_b)], exact up to rounding
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., §18.1 for the
//! Newton–KKT step; the polarisation identity of a symmetric bilinear form).
//!
//! A stationary point is a minimum when the Hessian is positive definite on
//! the constraints' tangent space, i.e. when the KKT matrix has NF positive
//! and NC negative eigenvalues (its inertia; Nocedal & Wright thm. 16.3 and
//! §16.2): [`minimum_check`] counts them, and a saddle or a maximum is an
//! error, never a posture. With NF = NC the constraints fix the posture alone
//! and the springs only set λ.

use crate::model::{Constraints, MassProperties, PointKinematics, Potential};
use crate::newton::{NewtonError, NewtonInfo, NewtonOptions, SquareSystem, newton_with_jacobian};
use crate::posture::BranchTest;

/// What a model needs for its equilibrium posture: constraints, gravity as a
/// force and as a potential, and the points the loads act on.
pub trait EquilibriumModel<const NQ: usize, const NU: usize, const NC: usize, const NPX: usize>:
    Constraints<NQ, NU, NC> + MassProperties<NQ> + Potential<NQ> + PointKinematics<NQ, NPX>
{
}

impl<M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize> EquilibriumModel<NQ, NU, NC, NPX> for M where
    M: Constraints<NQ, NU, NC> + MassProperties<NQ> + Potential<NQ> + PointKinematics<NQ, NPX>
{
}

/// Joint springs about a rest posture: τ_joint = τ_r − K (q − q_r).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Springs<const NQ: usize> {
    /// K [N·m/rad], symmetric; row i is the torque on joint i per radian of each joint.
    pub stiffness: [[f64; NQ]; NQ],
    /// q_r, the rest posture.
    pub rest: [f64; NQ],
    /// τ_r, the torque the joints hold at the rest posture.
    pub rest_torque: [f64; NQ],
}

impl<const NQ: usize> Springs<NQ> {
    /// Diagonal springs of stiffness `k` about `rest`, holding `rest_torque` there.
    pub fn diagonal(k: &[f64; NQ], rest: [f64; NQ], rest_torque: [f64; NQ]) -> Self {
        let mut stiffness = [[0.0; NQ]; NQ];
        for i in 0..NQ {
            stiffness[i][i] = k[i];
        }
        Springs { stiffness, rest, rest_torque }
    }

    /// τ_joint = τ_r − K (q − q_r).
    pub fn torque(&self, q: &[f64; NQ]) -> [f64; NQ] {
        std::array::from_fn(|i| self.rest_torque[i] - (0..NQ).map(|j| self.stiffness[i][j] * (q[j] - self.rest[j])).sum::<f64>())
    }
}

/// A constant force on a point of the model (index into its points, as `point::NAME`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointForce {
    /// The point's index (its coordinates are rows 3·point … 3·point + 2 of the point kernels).
    pub point: usize,
    /// The force in the world frame \[N\].
    pub force: [f64; 3],
}

/// The potential Π of a model under springs and point loads.
#[derive(Clone, Copy, Debug)]
pub struct Energy<'a, M, const NQ: usize, const NPX: usize, const NL: usize> {
    /// The model.
    pub model: &'a M,
    /// The joint springs.
    pub springs: &'a Springs<NQ>,
    /// The point loads.
    pub loads: [PointForce; NL],
}

impl<M, const NQ: usize, const NPX: usize, const NL: usize> Energy<'_, M, NQ, NPX, NL>
where
    M: MassProperties<NQ> + Potential<NQ> + PointKinematics<NQ, NPX>,
{
    /// Π(q).
    pub fn potential(&self, q: &[f64; NQ]) -> f64 {
        let s = self.springs;
        let dq: [f64; NQ] = std::array::from_fn(|i| q[i] - s.rest[i]);
        let elastic: f64 =
            (0..NQ).map(|i| dq[i] * (0.5 * (0..NQ).map(|j| s.stiffness[i][j] * dq[j]).sum::<f64>() - s.rest_torque[i])).sum();
        let mut p = [0.0; NPX];
        self.model.point_positions(q, &mut p);
        elastic + self.model.potential_energy(q) - self.work(&p)
    }

    /// ∇Π(q) = K (q − q_r) − τ_r − Q_g − Σ J_kᵀ F_k.
    pub fn gradient(&self, q: &[f64; NQ]) -> [f64; NQ] {
        let mut qg = [0.0; NQ];
        self.model.generalized_gravity(q, &mut qg);
        let mut jp = [[0.0; NQ]; NPX];
        self.model.point_jacobians(q, &mut jp);
        let tau = self.springs.torque(q);
        std::array::from_fn(|i| {
            -tau[i] - qg[i] - self.loads.iter().map(|l| (0..3).map(|k| l.force[k] * jp[3 * l.point + k][i]).sum::<f64>()).sum::<f64>()
        })
    }

    /// Σ F_k · p_k for the stacked points `p` (or any stacked point quantity).
    fn work(&self, p: &[f64; NPX]) -> f64 {
        self.loads.iter().map(|l| (0..3).map(|k| l.force[k] * p[3 * l.point + k]).sum::<f64>()).sum()
    }
}

/// The KKT system of the constrained minimum over the free coordinates:
/// unknowns x = (q_f, λ), NK = NF + NC of them (a [`SquareSystem`]).
#[derive(Clone, Copy, Debug)]
pub struct EquilibriumSystem<'a, M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize, const NL: usize, const NF: usize> {
    /// The potential.
    pub energy: Energy<'a, M, NQ, NPX, NL>,
    /// The coordinates the solve moves.
    pub free: [usize; NF],
    /// The configuration whose other coordinates are held.
    pub q: [f64; NQ],
    /// The inputs.
    pub u: [f64; NU],
}

impl<M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize, const NL: usize, const NF: usize>
    EquilibriumSystem<'_, M, NQ, NU, NC, NPX, NL, NF>
where
    M: EquilibriumModel<NQ, NU, NC, NPX>,
{
    /// `q` with the free coordinates set to the first NF entries of `x`.
    pub fn configuration<const NK: usize>(&self, x: &[f64; NK]) -> [f64; NQ] {
        let mut q = self.q;
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    /// x = (q_f, λ).
    pub fn unknowns<const NK: usize>(&self, q: &[f64; NQ], lambda: &[f64; NC]) -> [f64; NK] {
        std::array::from_fn(|k| if k < NF { q[self.free[k]] } else { lambda[k - NF] })
    }

    /// The scale a torque row of coordinate `i` is divided by, max(1, K_ii) in
    /// N·m/rad: a stiff joint's residual is measured in radians of its spring,
    /// since its rounding floor is K_ii times the ulp of q (a soft joint's
    /// stays in N·m). The equations and their solution do not change.
    fn row_scale(&self, i: usize) -> f64 {
        self.energy.springs.stiffness[i][i].max(1.0)
    }

    /// The Hessian of the Lagrangian over the free coordinates, H_ff (NF × NF):
    /// K − K_g plus the second-order parts of the constraint forces and the loads.
    pub fn hessian(&self, q: &[f64; NQ], lambda: &[f64; NC]) -> [[f64; NF]; NF] {
        let model = self.energy.model;
        let mut kg = [[0.0; NQ]; NQ];
        model.gravity_stiffness(q, &mut kg);
        // s(v) = λᵀ C_qq(v, v) − Σ F_k · p_k,qq(v, v), a quadratic form in v.
        let s = |v: &[f64; NQ]| -> f64 {
            let (mut cc, mut pc) = ([0.0; NC], [0.0; NPX]);
            model.constraint_convective(q, v, &self.u, &mut cc);
            model.point_convective(q, v, &mut pc);
            (0..NC).map(|i| lambda[i] * cc[i]).sum::<f64>() - self.energy.work(&pc)
        };
        let unit = |a: usize| -> [f64; NQ] { std::array::from_fn(|i| if i == a { 1.0 } else { 0.0 }) };
        let diagonal: [f64; NF] = self.free.map(|a| s(&unit(a)));
        let mut h = [[0.0; NF]; NF];
        for (a, &ia) in self.free.iter().enumerate() {
            for (b, &ib) in self.free.iter().enumerate().skip(a) {
                let second = if a == b {
                    diagonal[a]
                } else {
                    let mut v = unit(ia);
                    v[ib] = 1.0;
                    0.5 * (s(&v) - diagonal[a] - diagonal[b])
                };
                h[a][b] = self.energy.springs.stiffness[ia][ib] - kg[ia][ib] + second;
                h[b][a] = h[a][b];
            }
        }
        h
    }
}

impl<M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize, const NL: usize, const NF: usize, const NK: usize>
    SquareSystem<NK> for EquilibriumSystem<'_, M, NQ, NU, NC, NPX, NL, NF>
where
    M: EquilibriumModel<NQ, NU, NC, NPX>,
{
    fn residual_and_jacobian(&self, x: &[f64; NK], r: &mut [f64; NK], j: &mut [[f64; NK]; NK]) {
        let q = self.configuration(x);
        let lambda: [f64; NC] = std::array::from_fn(|i| x[NF + i]);
        let (mut c, mut c_q) = ([0.0; NC], [[0.0; NQ]; NC]);
        self.energy.model.constraints_and_jacobian(&q, &self.u, &mut c, &mut c_q);
        let g = self.energy.gradient(&q);
        let h = self.hessian(&q, &lambda);
        *j = [[0.0; NK]; NK];
        for (a, &ia) in self.free.iter().enumerate() {
            let w = 1.0 / self.row_scale(ia);
            r[a] = w * (g[ia] + (0..NC).map(|i| c_q[i][ia] * lambda[i]).sum::<f64>());
            for b in 0..NF {
                j[a][b] = w * h[a][b];
            }
            for i in 0..NC {
                j[a][NF + i] = w * c_q[i][ia];
                j[NF + i][a] = c_q[i][ia];
            }
        }
        r[NF..NF + NC].copy_from_slice(&c);
    }
}

/// Why no equilibrium posture is returned.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EquilibriumError {
    /// The sizes do not make a KKT system (NK ≠ NF + NC) or fewer free coordinates than constraint rows.
    #[error(
        "the KKT system of {free} free coordinates and {constraints} constraint rows has {want} unknowns, not {got}; and it needs at least as many free coordinates as rows"
    )]
    Sizes {
        /// NF.
        free: usize,
        /// NC.
        constraints: usize,
        /// NF + NC.
        want: usize,
        /// NK as given.
        got: usize,
    },
    /// Newton on the KKT conditions failed (a singular KKT matrix: the
    /// constraints lost rank, or the Hessian is singular on their tangent space).
    #[error("no equilibrium: {0}")]
    Newton(#[from] NewtonError),
    /// The KKT point is not a minimum: the Hessian has `negative` directions
    /// (or `zero`) on the constraints' tangent space.
    #[error(
        "the equilibrium is not a minimum of the potential: the Hessian has {negative} negative and {zero} zero curvature(s) on the constraints' tangent space (an unstable or indifferent posture)"
    )]
    NotMinimum {
        /// Tangent directions of negative curvature.
        negative: usize,
        /// Tangent directions of (numerically) zero curvature.
        zero: usize,
    },
}

/// The KKT matrix's inertia test: NF − NC positive curvatures on the tangent
/// space means NF positive and NC negative eigenvalues of the KKT matrix
/// (Nocedal & Wright §16.2, Gould 1985). Eigenvalues within 1e-10 of the
/// largest in magnitude count as zero.
pub fn minimum_check<const NK: usize>(kkt: &[[f64; NK]; NK], free: usize) -> Result<(), EquilibriumError> {
    let m = nalgebra::DMatrix::from_fn(NK, NK, |i, j| 0.5 * (kkt[i][j] + kkt[j][i]));
    let eig = nalgebra::SymmetricEigen::new(m).eigenvalues;
    let scale = eig.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let positive = eig.iter().filter(|&&v| v > 1e-10 * scale).count();
    let zero = eig.iter().filter(|&&v| v.abs() <= 1e-10 * scale).count();
    if positive == free && zero == 0 {
        return Ok(());
    }
    // Each negative or zero curvature on the tangent space takes one positive eigenvalue away.
    Err(EquilibriumError::NotMinimum { negative: free.saturating_sub(positive + zero), zero })
}

/// Solves the equilibrium posture from the start `q` and multipliers `lambda`
/// (both overwritten on success; a start from the last solution of a sweep
/// converges in a step or two). NK must be NF + NC.
pub fn solve_equilibrium<
    M,
    const NQ: usize,
    const NU: usize,
    const NC: usize,
    const NPX: usize,
    const NL: usize,
    const NF: usize,
    const NK: usize,
>(
    energy: Energy<'_, M, NQ, NPX, NL>,
    free: &[usize; NF],
    q: &mut [f64; NQ],
    lambda: &mut [f64; NC],
    u: &[f64; NU],
    opts: &NewtonOptions,
) -> Result<NewtonInfo, EquilibriumError>
where
    M: EquilibriumModel<NQ, NU, NC, NPX>,
{
    if NK != NF + NC || NF < NC {
        return Err(EquilibriumError::Sizes { free: NF, constraints: NC, want: NF + NC, got: NK });
    }
    let sys = EquilibriumSystem::<M, NQ, NU, NC, NPX, NL, NF> { energy, free: *free, q: *q, u: *u };
    let mut x: [f64; NK] = sys.unknowns(q, lambda);
    let mut j = [[0.0; NK]; NK];
    let info = newton_with_jacobian(&sys, &mut x, opts, &mut j)?;
    // Undo the rows' scaling: the inertia is that of the symmetric KKT matrix.
    for (a, &ia) in free.iter().enumerate() {
        let scale = sys.row_scale(ia);
        j[a].iter_mut().for_each(|v| *v *= scale);
    }
    minimum_check(&j, NF)?;
    *q = sys.configuration(&x);
    *lambda = std::array::from_fn(|i| x[NF + i]);
    Ok(info)
}

/// A solved equilibrium on a path along one input, with the one before it
/// for the next step's predictor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathState<const NQ: usize, const NU: usize, const NC: usize> {
    /// The posture.
    pub q: [f64; NQ],
    /// Its constraint forces.
    pub lambda: [f64; NC],
    /// The inputs it is the equilibrium for.
    pub u: [f64; NU],
    /// The previous solved point (input value, posture, forces), if any.
    previous: Option<(f64, [f64; NQ], [f64; NC])>,
}

impl<const NQ: usize, const NU: usize, const NC: usize> PathState<NQ, NU, NC> {
    /// A solved point without history.
    pub fn new(q: [f64; NQ], lambda: [f64; NC], u: [f64; NU]) -> Self {
        PathState { q, lambda, u, previous: None }
    }
}

/// Why the path could not be followed to an input value.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// No equilibrium there at any step size tried (the constraints cannot be
    /// met, or the posture stops being a minimum).
    #[error("no equilibrium at {value}: the path ends after {last_reached} ({cause})")]
    Unreachable {
        /// The input value asked for.
        value: f64,
        /// The last input value reached.
        last_reached: f64,
        /// Why the last attempt failed.
        cause: EquilibriumError,
    },
    /// The posture left its branch (the branch test failed, or the corrector
    /// moved a coordinate farther than the jump limit from the prediction) at every step size.
    #[error("the equilibrium jumps off its branch at {value} (followed up to {last_reached})")]
    BranchJump {
        /// The input value asked for.
        value: f64,
        /// The last input value reached.
        last_reached: f64,
    },
}

/// Follows the equilibrium as one input moves: a secant predictor through the
/// last two solved points, the KKT Newton corrector, the step halved when it
/// fails, leaves the branch or jumps.
pub struct Path<'a, M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize, const NL: usize, const NF: usize> {
    /// The model.
    pub model: &'a M,
    /// The joint springs.
    pub springs: &'a Springs<NQ>,
    /// The coordinates the solve moves.
    pub free: [usize; NF],
    /// The input that moves.
    pub input: usize,
    /// The point loads at given inputs.
    pub loads: &'a dyn Fn(&[f64; NU]) -> [PointForce; NL],
    /// A branch test, if any.
    pub branch: Option<BranchTest<'a, NQ>>,
    /// Settings of each Newton correction.
    pub newton: NewtonOptions,
    /// How many times a failing step is halved before giving up (10: down to 1/1024).
    pub max_halvings: u32,
    /// A correction larger than this (rad) beyond the prediction is a jump (0.2).
    pub jump: f64,
}

impl<'a, M, const NQ: usize, const NU: usize, const NC: usize, const NPX: usize, const NL: usize, const NF: usize>
    Path<'a, M, NQ, NU, NC, NPX, NL, NF>
where
    M: EquilibriumModel<NQ, NU, NC, NPX>,
{
    /// A path with the defaults (no branch test).
    pub fn new(
        model: &'a M,
        springs: &'a Springs<NQ>,
        free: [usize; NF],
        input: usize,
        loads: &'a dyn Fn(&[f64; NU]) -> [PointForce; NL],
    ) -> Self {
        Path { model, springs, free, input, loads, branch: None, newton: NewtonOptions::default(), max_halvings: 10, jump: 0.2 }
    }

    /// The equilibrium at the inputs `u` from the start `q`, `lambda` (the first point of a path).
    pub fn solve<const NK: usize>(&self, q: [f64; NQ], lambda: [f64; NC], u: [f64; NU]) -> Result<PathState<NQ, NU, NC>, EquilibriumError> {
        let (mut q, mut lambda) = (q, lambda);
        let energy = Energy { model: self.model, springs: self.springs, loads: (self.loads)(&u) };
        solve_equilibrium::<M, NQ, NU, NC, NPX, NL, NF, NK>(energy, &self.free, &mut q, &mut lambda, &u, &self.newton)?;
        Ok(PathState::new(q, lambda, u))
    }

    /// Moves the solved `state` to input value `target`; on error `state` is
    /// left at the last value reached. Returns the Newton iterations taken.
    pub fn advance<const NK: usize>(&self, state: &mut PathState<NQ, NU, NC>, target: f64) -> Result<usize, PathError> {
        let mut iterations = 0;
        let mut h = target - state.u[self.input];
        let mut halvings = 0;
        while state.u[self.input] != target {
            let from = state.u[self.input];
            let next = if (target - from).abs() <= h.abs() { target } else { from + h };
            match self.step::<NK>(state, next) {
                Ok(n) => iterations += n,
                Err(failure) => {
                    if halvings >= self.max_halvings {
                        return Err(match failure {
                            Some(cause) => PathError::Unreachable { value: target, last_reached: from, cause },
                            None => PathError::BranchJump { value: target, last_reached: from },
                        });
                    }
                    halvings += 1;
                    h *= 0.5;
                }
            }
        }
        Ok(iterations)
    }

    /// One predictor–corrector step; `state` changes only on success. The
    /// error is the solver's, or `None` for leaving the branch.
    fn step<const NK: usize>(&self, state: &mut PathState<NQ, NU, NC>, next: f64) -> Result<usize, Option<EquilibriumError>> {
        let from = state.u[self.input];
        let (mut q, mut lambda) = (state.q, state.lambda);
        if let Some((before, q0, l0)) = state.previous {
            let t = (next - from) / (from - before);
            for i in 0..NQ {
                q[i] += t * (state.q[i] - q0[i]);
            }
            for i in 0..NC {
                lambda[i] += t * (state.lambda[i] - l0[i]);
            }
        }
        let predicted = q;
        let mut u = state.u;
        u[self.input] = next;
        let energy = Energy { model: self.model, springs: self.springs, loads: (self.loads)(&u) };
        let info =
            solve_equilibrium::<M, NQ, NU, NC, NPX, NL, NF, NK>(energy, &self.free, &mut q, &mut lambda, &u, &self.newton).map_err(Some)?;
        let moved = (0..NQ).fold(0.0f64, |a, i| a.max((q[i] - predicted[i]).abs()));
        if moved > self.jump || !self.branch.is_none_or(|b| b(&q)) {
            return Err(None);
        }
        state.previous = Some((from, state.q, state.lambda));
        (state.q, state.lambda, state.u) = (q, lambda, u);
        Ok(info.iterations)
    }
}

//! Static optimisation: the muscle activations that balance given joint
//! torques at least effort.
//!
//! ```text
//! minimise   Σᵢ aᵢᵖ
//! subject to Σᵢ Rⱼᵢ (aᵢ F_act,ᵢ + F_pas,ᵢ) = τⱼ   for every joint j
//!            a_min ≤ aᵢ ≤ 1
//! ```
//!
//! R is NJ × NM (rows: the joints the muscles must balance; columns: the
//! muscles), F_act the force along the tendon at full activation and F_pas the
//! passive force (both from [`crate::hill::at_length`]), τ the joint torques.
//! The criterion Σ aᵖ with p = 2 is OpenSim's default (`activation_exponent`
//! 2 in `OpenSim/Analyses/StaticOptimization.cpp`, `setNull`); Crowninshield &
//! Brand 1981, "A physiologically based criterion of muscle force prediction
//! in locomotion", J. Biomech. 14(11):793–801, minimised the sum of cubed
//! muscle stresses, the reason p = 3 is the usual alternative. Any p ≥ 2 is
//! accepted.
//!
//! **The co-contraction floor** a_min (default 0) keeps every muscle at least
//! that active. A lower bound on activation is how OpenSim's static
//! optimisation takes one too (each actuator's `min_control` is its lower
//! bound, `StaticOptimization.cpp`, `record`), but a *uniform* floor as a
//! stand-in for the co-contraction a driver holds the wheel with is this
//! crate's choice: it is not a model of how co-contraction is chosen, and no
//! published value stands behind any particular number.
//!
//! # The method
//!
//! With A = R diag(F_act) and c = τ − R F_pas the problem is
//! min Σ aᵖ s.t. A a = c, a ∈ [a_min, 1]ᴺᴹ: strictly convex and separable, so
//! its dual is concave in the NJ multipliers λ alone (Bertsekas, *Nonlinear
//! Programming*, 2nd ed., §6.1, separable problems). For a given λ each
//! activation minimises aᵖ − gᵢ a over the box, gᵢ = (Aᵀλ)ᵢ:
//!
//! ```text
//! aᵢ(λ) = clamp((gᵢ / p)^(1/(p−1)), a_min, 1)      (a_min when gᵢ ≤ 0)
//! ∇d(λ) = c − A a(λ),     −∇²d(λ) = A D Aᵀ,   Dᵢ = ∂aᵢ/∂gᵢ = aᵢ / ((p − 1) gᵢ) for a free muscle, 0 at a bound
//! ```
//!
//! and Newton's method on the dual solves (A D Aᵀ + μI) Δλ = c − A a(λ), an
//! NJ × NJ system, per step by a Cholesky factorisation on the stack. The
//! step is taken by a backtracking line search on d with the Armijo
//! condition, backtracking by quadratic interpolation (Dennis & Schnabel
//! 1996, *Numerical Methods for Unconstrained Optimization and Nonlinear
//! Equations*, §6.3.2); near the solution, where round-off hides the dual's
//! change, a step that halves the residual without lowering d beyond its
//! round-off is taken too. μ = 10⁻¹⁰ maxⱼ Σᵢ Aⱼᵢ² keeps the matrix definite when
//! fewer than NJ muscles are free and does not move the fixed point
//! (Δλ = 0 ⇔ A a = c). For p = 2 the dual is piecewise quadratic and a
//! step with the final active set lands on the exact solution. Every iterate
//! satisfies the stationarity a(λ) and the bounds by construction; it stops
//! when ‖A a − c‖∞ ≤ tolerance × scale, scale = max(‖τ‖∞, maxⱼ Σᵢ |Rⱼᵢ| (F_act,ᵢ + |F_pas,ᵢ|)).
//!
//! The solution satisfies the KKT conditions with the multipliers λ of the
//! equality (the "price" of torque at each joint: ∂(Σ aᵖ)/∂τⱼ = λⱼ) and
//! νᵢ = p aᵢ^(p−1) − gᵢ of the bounds (νᵢ ≥ 0 at a_min, νᵢ ≤ 0 at 1, 0 in between).
//!
//! Warm start: the previous solution's λ, which fixes its activations and
//! active set; along a sweep it converges in one or two steps.
//!
//! When Newton fails (torques the muscles cannot produce make the dual
//! unbounded), the best achievable torques are found by minimising
//! ‖A a − c‖₂ over the box (cyclic coordinate descent, each step exact) and
//! the joint that falls short most is reported as
//! [`StaticOptError::Shortfall`].
//!
//! No allocation: every array is sized by the const generics NJ and NM.

// Index loops over the matrices' rows and columns read as the equations do.
#![allow(clippy::needless_range_loop)]

/// What static optimisation is asked to solve: references to the caller's arrays.
#[derive(Clone, Copy, Debug)]
pub struct StaticOptProblem<'a, const NJ: usize, const NM: usize> {
    /// R (NJ × NM, m): `moment_arms[j][i]` is muscle i's moment arm about joint j.
    pub moment_arms: &'a [[f64; NM]; NJ],
    /// F_act,ᵢ ≥ 0 (N): each muscle's force along the tendon at full activation.
    pub active_forces: &'a [f64; NM],
    /// F_pas,ᵢ (N): each muscle's passive force along the tendon.
    pub passive_forces: &'a [f64; NM],
    /// τⱼ (N·m): the torque the muscles must produce about each joint.
    pub torques: &'a [f64; NJ],
}

/// Settings of [`static_optimization`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct StaticOptOptions {
    /// p of the criterion Σ aᵖ, at least 2.
    pub exponent: f64,
    /// a_min, the co-contraction floor on every activation, in 0 ≤ a_min < 1.
    pub min_activation: f64,
    /// Converged when ‖A a − c‖∞ ≤ tolerance × scale (see the [module docs](self)).
    pub tolerance: f64,
    /// At most this many Newton steps.
    pub max_iterations: usize,
}

impl Default for StaticOptOptions {
    /// p = 2, no floor, tolerance 1e-12, 50 Newton steps.
    fn default() -> Self {
        StaticOptOptions { exponent: 2.0, min_activation: 0.0, tolerance: 1e-12, max_iterations: 50 }
    }
}

impl StaticOptOptions {
    /// With another exponent p.
    pub fn with_exponent(mut self, p: f64) -> Self {
        self.exponent = p;
        self
    }

    /// With a co-contraction floor a_min.
    pub fn with_min_activation(mut self, a_min: f64) -> Self {
        self.min_activation = a_min;
        self
    }

    /// With another tolerance.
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

/// The solution of [`static_optimization`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticOptSolution<const NJ: usize, const NM: usize> {
    /// aᵢ in [a_min, 1].
    pub activations: [f64; NM],
    /// Fᵢ = aᵢ F_act,ᵢ + F_pas,ᵢ (N).
    pub forces: [f64; NM],
    /// Σ aᵢᵖ.
    pub objective: f64,
    /// λⱼ, the multipliers of the equality: the marginal cost ∂(Σ aᵖ)/∂τⱼ of
    /// torque at each joint (1/(N·m)). Pass them back as the warm start of the next solve.
    pub multipliers: [f64; NJ],
    /// νᵢ = p aᵢ^(p−1) − F_act,ᵢ (Rᵀλ)ᵢ, the multipliers of the bounds:
    /// ≥ 0 at a_min, ≤ 0 at 1, 0 for a muscle strictly between.
    pub bound_multipliers: [f64; NM],
    /// Newton steps taken.
    pub iterations: usize,
    /// Evaluations of a(λ) and the residual (one per trial point of the line search, and the start).
    pub evaluations: usize,
    /// ‖R (a F_act + F_pas) − τ‖∞ at the solution (N·m).
    pub residual: f64,
}

/// Why static optimisation failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StaticOptError {
    /// The muscles cannot produce the torques: `joint` falls short most.
    #[error(
        "the muscles cannot produce the torque about joint {joint}: {required:.6e} N·m is required, the best they reach is {best:.6e} N·m (short by {shortfall:.3e} N·m); lower the load, add muscles or strength about that joint, or check the moment arms' signs"
    )]
    Shortfall {
        /// The joint (row of R) that falls short most, at the best achievable torques.
        joint: usize,
        /// τ at that joint (N·m).
        required: f64,
        /// The torque the muscles reach there at the least-squares best (N·m).
        best: f64,
        /// required − best (N·m).
        shortfall: f64,
    },
    /// An input is NaN or infinite.
    #[error("{input}[{index}] is {value}, not a finite number; check how it was computed")]
    NonFinite {
        /// Which input: `moment_arms`, `active_forces`, `passive_forces` or `torques`
        /// (for `moment_arms`, the index is j·NM + i).
        input: &'static str,
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A force at full activation is negative.
    #[error(
        "active_forces[{index}] is {value} N; a muscle pulls, so the force at full activation must be ≥ 0 (check the muscle's parameters and length)"
    )]
    NegativeActiveForce {
        /// The muscle.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The co-contraction floor is outside 0 ≤ a_min < 1.
    #[error("the minimum activation is {value}; it must be in 0 ≤ a_min < 1 (0 for no co-contraction)")]
    MinActivation {
        /// The value given.
        value: f64,
    },
    /// The exponent is below 2 or not finite.
    #[error("the exponent p of Σ aᵖ is {value}; it must be a finite number ≥ 2 (2 or 3 are usual)")]
    Exponent {
        /// The value given.
        value: f64,
    },
    /// The tolerance or the iteration limit is unusable.
    #[error(
        "the tolerance is {tolerance} and the iteration limit {max_iterations}; the tolerance must be positive and finite and the limit at least 1"
    )]
    Settings {
        /// The tolerance given.
        tolerance: f64,
        /// The limit given.
        max_iterations: usize,
    },
    /// A joint index given to [`moment_arm_rows`] is not a coordinate of the model.
    #[error(
        "joints[{joint}] is {index}, but the model has {coordinates} coordinates (0…{coordinates} − 1); use the model's coordinate indices"
    )]
    JointIndex {
        /// The position in `joints`.
        joint: usize,
        /// The index given.
        index: usize,
        /// NQ.
        coordinates: usize,
    },
    /// The torques are within reach (the least-squares best meets them) but
    /// Newton did not converge: a solution at the edge of what the muscles can do.
    #[error(
        "static optimisation did not converge in {iterations} steps: the torque residual is {residual:.3e} N·m; the torques are at the edge of what the muscles can produce"
    )]
    NotConverged {
        /// Steps taken.
        iterations: usize,
        /// ‖A a − c‖∞ where it stopped (N·m).
        residual: f64,
    },
}

/// The rows of R for the joints `joints` (indices of coordinates) from the
/// moment arms of a [`MuscleData`](model_runtime::model::MuscleData)
/// (`moment_arms[m][q]`, NM × NQ): `out[j][m] = moment_arms[m][joints[j]]`.
///
/// Errors: [`StaticOptError::JointIndex`] for an index not below NQ.
pub fn moment_arm_rows<const NQ: usize, const NM: usize, const NJ: usize>(
    moment_arms: &[[f64; NQ]; NM],
    joints: &[usize; NJ],
) -> Result<[[f64; NM]; NJ], StaticOptError> {
    let mut out = [[0.0; NM]; NJ];
    for (j, (row, &q)) in out.iter_mut().zip(joints).enumerate() {
        if q >= NQ {
            return Err(StaticOptError::JointIndex { joint: j, index: q, coordinates: NQ });
        }
        for (x, arms) in row.iter_mut().zip(moment_arms) {
            *x = arms[q];
        }
    }
    Ok(out)
}

/// The activations aᵢ(λ) and their slopes Dᵢ for the dual's g = Aᵀλ, and the residual c − A a.
struct Dual<const NJ: usize, const NM: usize> {
    a: [f64; NM],
    d: [f64; NM],
    g: [f64; NM],
    r: [f64; NJ],
    value: f64,
    /// The sum of the magnitudes of the terms of `value`: its round-off is ε times this.
    value_scale: f64,
}

struct Solver<'a, const NJ: usize, const NM: usize> {
    a_mat: [[f64; NM]; NJ],
    c: [f64; NJ],
    p: f64,
    lb: f64,
    problem: &'a StaticOptProblem<'a, NJ, NM>,
}

impl<const NJ: usize, const NM: usize> Solver<'_, NJ, NM> {
    /// argmin over [lb, 1] of aᵖ − g a, and ∂a/∂g.
    fn activation(&self, g: f64) -> (f64, f64) {
        let (p, lb) = (self.p, self.lb);
        if g <= 0.0 {
            return (lb, 0.0);
        }
        let a = if p == 2.0 {
            0.5 * g
        } else if p == 3.0 {
            (g / 3.0).sqrt()
        } else {
            (g / p).powf(1.0 / (p - 1.0))
        };
        if a < lb {
            (lb, 0.0)
        } else if a > 1.0 {
            (1.0, 0.0)
        } else {
            (a, a / ((p - 1.0) * g))
        }
    }

    /// d(aᵖ)/da = p a^(p−1).
    fn gradient(&self, a: f64) -> f64 {
        if self.p == 2.0 {
            2.0 * a
        } else if self.p == 3.0 {
            3.0 * a * a
        } else {
            self.p * a.powf(self.p - 1.0)
        }
    }

    fn power(&self, a: f64) -> f64 {
        if self.p == 2.0 {
            a * a
        } else if self.p == 3.0 {
            a * a * a
        } else {
            a.powf(self.p)
        }
    }

    fn evaluate(&self, lambda: &[f64; NJ]) -> Dual<NJ, NM> {
        let mut out = Dual { a: [0.0; NM], d: [0.0; NM], g: [0.0; NM], r: self.c, value: 0.0, value_scale: 0.0 };
        // g = Aᵀλ row by row, so that the inner loop runs along a row (contiguous, independent sums)
        for j in 0..NJ {
            for i in 0..NM {
                out.g[i] += self.a_mat[j][i] * lambda[j];
            }
        }
        for i in 0..NM {
            let g = out.g[i];
            let (a, d) = self.activation(g);
            out.a[i] = a;
            out.d[i] = d;
            out.value += self.power(a) - g * a;
            out.value_scale += self.power(a) + (g * a).abs();
        }
        // r = c − A a column by column: NJ independent sums
        for i in 0..NM {
            for j in 0..NJ {
                out.r[j] -= self.a_mat[j][i] * out.a[i];
            }
        }
        for j in 0..NJ {
            out.value += lambda[j] * self.c[j];
            out.value_scale += (lambda[j] * self.c[j]).abs();
        }
        out
    }
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Solves H x = b in place for a symmetric positive definite H (NJ × NJ) by
/// Cholesky; false if a pivot is not positive.
fn cholesky_solve<const N: usize>(h: &mut [[f64; N]; N], b: &mut [f64; N]) -> bool {
    for j in 0..N {
        let mut s = h[j][j];
        for k in 0..j {
            s -= h[j][k] * h[j][k];
        }
        if s.is_nan() || s <= 0.0 {
            return false;
        }
        let l = s.sqrt();
        h[j][j] = l;
        for i in j + 1..N {
            let mut s = h[i][j];
            for k in 0..j {
                s -= h[i][k] * h[j][k];
            }
            h[i][j] = s / l;
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= h[i][k] * b[k];
        }
        b[i] = s / h[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= h[k][i] * b[k];
        }
        b[i] = s / h[i][i];
    }
    true
}

/// The Newton step (A D Aᵀ + μI)⁻¹ r, raising μ until the factorisation succeeds.
fn newton_step<const NJ: usize, const NM: usize>(a_mat: &[[f64; NM]; NJ], d: &[f64; NM], r: &[f64; NJ], mu: f64) -> [f64; NJ] {
    let mut mu = mu;
    loop {
        // H = A D Aᵀ + μI, the lower triangle summed over the muscles in the
        // outer loop (NJ(NJ+1)/2 independent sums), then mirrored
        let mut h = [[0.0; NJ]; NJ];
        for i in 0..NM {
            if d[i] == 0.0 {
                continue;
            }
            for j in 0..NJ {
                let w = a_mat[j][i] * d[i];
                for k in 0..=j {
                    h[j][k] += w * a_mat[k][i];
                }
            }
        }
        for j in 0..NJ {
            for k in 0..j {
                h[k][j] = h[j][k];
            }
            h[j][j] += mu;
        }
        let mut x = *r;
        if cholesky_solve(&mut h, &mut x) {
            return x;
        }
        mu = if mu > 0.0 { mu * 100.0 } else { f64::MIN_POSITIVE };
    }
}

fn check_finite(input: &'static str, values: &[f64]) -> Result<(), StaticOptError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(StaticOptError::NonFinite { input, index, value: values[index] }),
        None => Ok(()),
    }
}

/// Static optimisation of the activations (the problem and the method are in
/// the [module docs](self)); `warm_start` is the previous solution's
/// [`StaticOptSolution::multipliers`] (or `None` for a cold start from the
/// least-norm p = 2 solution without bounds).
///
/// Errors: [`StaticOptError::NonFinite`], [`StaticOptError::NegativeActiveForce`],
/// [`StaticOptError::MinActivation`], [`StaticOptError::Exponent`] and
/// [`StaticOptError::Settings`] for bad input (a non-finite warm start is
/// `NonFinite` with input `warm_start`); [`StaticOptError::Shortfall`] when
/// the muscles cannot produce the torques; [`StaticOptError::NotConverged`]
/// when they can only just.
pub fn static_optimization<const NJ: usize, const NM: usize>(
    problem: &StaticOptProblem<'_, NJ, NM>,
    options: &StaticOptOptions,
    warm_start: Option<&[f64; NJ]>,
) -> Result<StaticOptSolution<NJ, NM>, StaticOptError> {
    let (p, lb) = (options.exponent, options.min_activation);
    if !(p.is_finite() && p >= 2.0) {
        return Err(StaticOptError::Exponent { value: p });
    }
    if !(lb.is_finite() && (0.0..1.0).contains(&lb)) {
        return Err(StaticOptError::MinActivation { value: lb });
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0 && options.max_iterations >= 1) {
        return Err(StaticOptError::Settings { tolerance: options.tolerance, max_iterations: options.max_iterations });
    }
    check_finite("moment_arms", problem.moment_arms.as_flattened())?;
    check_finite("active_forces", problem.active_forces)?;
    check_finite("passive_forces", problem.passive_forces)?;
    check_finite("torques", problem.torques)?;
    if let Some(w) = warm_start {
        check_finite("warm_start", w)?;
    }
    if let Some(index) = problem.active_forces.iter().position(|&f| f < 0.0) {
        return Err(StaticOptError::NegativeActiveForce { index, value: problem.active_forces[index] });
    }

    let r_mat = problem.moment_arms;
    let mut a_mat = [[0.0; NM]; NJ];
    let mut c = *problem.torques;
    let mut scale = max_abs(problem.torques);
    let mut h_scale: f64 = 0.0;
    for j in 0..NJ {
        let mut reach = 0.0;
        let mut h = 0.0;
        for i in 0..NM {
            a_mat[j][i] = r_mat[j][i] * problem.active_forces[i];
            c[j] -= r_mat[j][i] * problem.passive_forces[i];
            reach += r_mat[j][i].abs() * (problem.active_forces[i] + problem.passive_forces[i].abs());
            h += a_mat[j][i] * a_mat[j][i];
        }
        scale = scale.max(reach);
        h_scale = h_scale.max(h);
    }
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let tol = options.tolerance * scale;
    // (no muscle has any active force: any positive μ, the step only has to be finite)
    let mu = if h_scale > 0.0 { 1e-10 * h_scale } else { 1.0 };
    let solver = Solver { a_mat, c, p, lb, problem };

    let mut lambda = match warm_start {
        Some(w) => *w,
        // the least-norm solution of A a = c at p = 2 with every muscle free: ½ A Aᵀ λ = c
        None => newton_step(&solver.a_mat, &[0.5; NM], &solver.c, mu),
    };
    let mut state = solver.evaluate(&lambda);
    let mut iterations = 0;
    let mut evaluations = 1;
    while max_abs(&state.r) > tol {
        if iterations == options.max_iterations {
            return Err(failure(&solver, &state, iterations, scale));
        }
        iterations += 1;
        let step = newton_step(&solver.a_mat, &state.d, &state.r, mu);
        let slope: f64 = (0..NJ).map(|j| step[j] * state.r[j]).sum();
        let r_norm = max_abs(&state.r);
        let mut t = 1.0;
        loop {
            let trial: [f64; NJ] = std::array::from_fn(|j| lambda[j] + t * step[j]);
            let next = solver.evaluate(&trial);
            evaluations += 1;
            // Armijo on the concave dual or, when round-off hides the dual's
            // change near the solution, a residual halved with the dual not
            // lower beyond its round-off
            let round_off = 1e-13 * state.value_scale.max(next.value_scale);
            if next.value >= state.value + 1e-4 * t * slope || (next.value >= state.value - round_off && max_abs(&next.r) <= 0.5 * r_norm) {
                lambda = trial;
                state = next;
                break;
            }
            // the maximiser of the quadratic through d(λ), its slope and d(λ + tΔ),
            // kept within [t/10, t/2] (Dennis & Schnabel 1996, §6.3.2, for a minimum)
            let curvature = (next.value - state.value - slope * t) / (t * t);
            let t_quad = if curvature < 0.0 { -slope / (2.0 * curvature) } else { 0.5 * t };
            t = t_quad.clamp(0.1 * t, 0.5 * t);
            if t < 1e-12 {
                return Err(failure(&solver, &state, iterations, scale));
            }
        }
    }

    let mut forces = [0.0; NM];
    let mut bound_multipliers = [0.0; NM];
    let mut objective = 0.0;
    for i in 0..NM {
        let a = state.a[i];
        forces[i] = a * problem.active_forces[i] + problem.passive_forces[i];
        objective += solver.power(a);
        if state.d[i] == 0.0 {
            bound_multipliers[i] = solver.gradient(a) - state.g[i];
        }
    }
    Ok(StaticOptSolution {
        activations: state.a,
        forces,
        objective,
        multipliers: lambda,
        bound_multipliers,
        iterations,
        evaluations,
        residual: max_abs(&state.r),
    })
}

/// Why Newton stopped: the best achievable torques (min ‖A a − c‖₂ over the
/// box by cyclic coordinate descent, each coordinate minimised exactly, from
/// the last iterate) decide between a shortfall and a failure to converge.
fn failure<const NJ: usize, const NM: usize>(
    solver: &Solver<'_, NJ, NM>,
    state: &Dual<NJ, NM>,
    iterations: usize,
    scale: f64,
) -> StaticOptError {
    let a_mat = &solver.a_mat;
    let mut a = state.a;
    // e = A a − c
    let mut e: [f64; NJ] = std::array::from_fn(|j| -state.r[j]);
    let norms: [f64; NM] = std::array::from_fn(|i| (0..NJ).map(|j| a_mat[j][i] * a_mat[j][i]).sum());
    for _ in 0..20_000 {
        let mut largest: f64 = 0.0;
        for i in 0..NM {
            if norms[i] == 0.0 {
                continue;
            }
            let grad: f64 = (0..NJ).map(|j| a_mat[j][i] * e[j]).sum();
            let new = (a[i] - grad / norms[i]).clamp(solver.lb, 1.0);
            let delta = new - a[i];
            if delta != 0.0 {
                a[i] = new;
                for j in 0..NJ {
                    e[j] += delta * a_mat[j][i];
                }
                largest = largest.max(delta.abs());
            }
        }
        if largest < 1e-15 {
            break;
        }
    }
    let (joint, worst) = e.iter().enumerate().fold((0, 0.0), |(jm, m), (j, v)| if v.abs() > m { (j, v.abs()) } else { (jm, m) });
    if worst > 1e-9 * scale {
        let required = solver.problem.torques[joint];
        let best = required + e[joint];
        StaticOptError::Shortfall { joint, required, best, shortfall: required - best }
    } else {
        StaticOptError::NotConverged { iterations, residual: max_abs(&state.r) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    const NJ: usize = 4;
    const NM: usize = 12;

    /// A random problem whose torques come from activations inside the box, so it is feasible.
    struct Case {
        r: [[f64; NM]; NJ],
        f_act: [f64; NM],
        f_pas: [f64; NM],
        tau: [f64; NJ],
    }

    impl Case {
        fn random(rng: &mut SmallRng, lb: f64, passive: bool) -> Case {
            let r: [[f64; NM]; NJ] =
                std::array::from_fn(|_| std::array::from_fn(|_| if rng.random_bool(0.7) { rng.random_range(-0.05..0.05) } else { 0.0 }));
            let f_act: [f64; NM] = std::array::from_fn(|_| rng.random_range(100.0..1500.0));
            let f_pas: [f64; NM] = std::array::from_fn(|_| if passive { rng.random_range(0.0..80.0) } else { 0.0 });
            let a: [f64; NM] = std::array::from_fn(|_| rng.random_range(lb..(lb + 0.5 * (1.0 - lb))));
            let tau = std::array::from_fn(|j| (0..NM).map(|i| r[j][i] * (a[i] * f_act[i] + f_pas[i])).sum());
            Case { r, f_act, f_pas, tau }
        }

        fn problem(&self) -> StaticOptProblem<'_, NJ, NM> {
            StaticOptProblem { moment_arms: &self.r, active_forces: &self.f_act, passive_forces: &self.f_pas, torques: &self.tau }
        }
    }

    /// Checks the equality, the bounds and the KKT conditions, independently of the solver's own ν.
    fn check_kkt(case: &Case, o: &StaticOptOptions, s: &StaticOptSolution<NJ, NM>) {
        let (p, lb) = (o.exponent, o.min_activation);
        for j in 0..NJ {
            let t: f64 = (0..NM).map(|i| case.r[j][i] * (s.activations[i] * case.f_act[i] + case.f_pas[i])).sum();
            let reach: f64 = (0..NM).map(|i| case.r[j][i].abs() * (case.f_act[i] + case.f_pas[i])).sum();
            assert!((t - case.tau[j]).abs() <= 1e-9 * reach.max(case.tau[j].abs()), "joint {j}: {t} vs {}", case.tau[j]);
        }
        let mut grad_scale: f64 = 0.0;
        let g: [f64; NM] = std::array::from_fn(|i| case.f_act[i] * (0..NJ).map(|j| case.r[j][i] * s.multipliers[j]).sum::<f64>());
        for i in 0..NM {
            grad_scale = grad_scale.max(g[i].abs()).max(p);
        }
        let tol = 1e-9 * grad_scale;
        for i in 0..NM {
            let a = s.activations[i];
            assert!((lb..=1.0).contains(&a), "a[{i}] = {a} outside [{lb}, 1]");
            // stationarity: p a^(p−1) − g = ν, ν ≥ 0 at the floor, ≤ 0 at 1, 0 between
            let nu = p * a.powf(p - 1.0) - g[i];
            if a > lb + 1e-12 && a < 1.0 - 1e-12 {
                assert!(nu.abs() <= tol, "muscle {i} free at {a}: stationarity residual {nu}");
            } else if a <= lb + 1e-12 {
                assert!(nu >= -tol, "muscle {i} at the floor with ν = {nu} < 0");
            } else {
                assert!(nu <= tol, "muscle {i} at 1 with ν = {nu} > 0");
            }
            assert!((s.bound_multipliers[i] - nu).abs() <= tol, "ν[{i}]: {} vs {nu}", s.bound_multipliers[i]);
        }
        let objective: f64 = s.activations.iter().map(|a| a.powf(p)).sum();
        assert!((objective - s.objective).abs() <= 1e-12 * objective.max(1.0));
    }

    #[test]
    fn random_feasible_problems_satisfy_kkt() {
        let mut rng = SmallRng::seed_from_u64(13);
        let mut solved = 0;
        for p in [2.0, 3.0, 2.5] {
            for lb in [0.0, 0.05] {
                for k in 0..40 {
                    let case = Case::random(&mut rng, lb, k % 2 == 0);
                    let o = StaticOptOptions::default().with_exponent(p).with_min_activation(lb);
                    let s = static_optimization(&case.problem(), &o, None).unwrap_or_else(|e| panic!("p {p} floor {lb} case {k}: {e}"));
                    check_kkt(&case, &o, &s);
                    for i in 0..NM {
                        assert_eq!(s.forces[i], s.activations[i] * case.f_act[i] + case.f_pas[i]);
                    }
                    solved += 1;
                }
            }
        }
        assert_eq!(solved, 240);
    }

    #[test]
    fn some_muscles_reach_their_bounds_in_the_random_set() {
        // so that the KKT test exercises the bound multipliers and not only free muscles
        let mut rng = SmallRng::seed_from_u64(13);
        let (mut at_floor, mut at_one) = (0, 0);
        for k in 0..80 {
            let case = Case::random(&mut rng, 0.05, k % 2 == 0);
            let mut tau = case.tau;
            tau.iter_mut().for_each(|t| *t *= 1.8);
            let case = Case { tau, ..case };
            let o = StaticOptOptions::default().with_min_activation(0.05);
            match static_optimization(&case.problem(), &o, None) {
                Ok(s) => {
                    check_kkt(&case, &o, &s);
                    at_floor += s.activations.iter().filter(|&&a| a == 0.05).count();
                    at_one += s.activations.iter().filter(|&&a| a == 1.0).count();
                }
                Err(StaticOptError::Shortfall { .. }) => {}
                Err(e) => panic!("case {k}: {e}"),
            }
        }
        assert!(at_floor > 10 && at_one > 10, "floor {at_floor}, one {at_one}");
    }

    #[test]
    fn zero_torque_without_passive_force_or_floor_needs_no_activation() {
        let r = [[0.03, -0.02, 0.01], [0.0, 0.04, -0.03]];
        let s = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &[500.0, 800.0, 300.0], passive_forces: &[0.0; 3], torques: &[0.0; 2] },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap();
        assert_eq!(s.activations, [0.0; 3]);
        assert_eq!(s.objective, 0.0);
        assert_eq!(s.iterations, 0);
        // with a floor the floor's torques must be cancelled by raising some muscles
        let o = StaticOptOptions::default().with_min_activation(0.1);
        let s = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &[500.0, 800.0, 300.0], passive_forces: &[0.0; 3], torques: &[0.0; 2] },
            &o,
            None,
        )
        .unwrap();
        assert!(s.activations.iter().all(|&a| a >= 0.1) && s.activations.iter().any(|&a| a > 0.1), "{:?}", s.activations);
        assert!(s.residual <= 1e-12 * 40.0, "{}", s.residual);
    }

    #[test]
    fn warm_start_gives_the_cold_answer() {
        let mut rng = SmallRng::seed_from_u64(5);
        for p in [2.0, 3.0] {
            for k in 0..20 {
                let case = Case::random(&mut rng, 0.02, true);
                let o = StaticOptOptions::default().with_exponent(p).with_min_activation(0.02);
                let cold = static_optimization(&case.problem(), &o, None).unwrap();
                // warm from the solution of a nearby problem (torques 2 % off), as along a sweep
                let near =
                    Case { tau: case.tau.map(|t| 1.02 * t), ..Case { r: case.r, f_act: case.f_act, f_pas: case.f_pas, tau: case.tau } };
                let prev = static_optimization(&near.problem(), &o, None).unwrap();
                let warm = static_optimization(&case.problem(), &o, Some(&prev.multipliers)).unwrap();
                for i in 0..NM {
                    assert!((warm.activations[i] - cold.activations[i]).abs() <= 1e-9, "p {p} case {k} muscle {i}");
                }
                // from its own solution it is already converged
                let again = static_optimization(&case.problem(), &o, Some(&cold.multipliers)).unwrap();
                assert_eq!(again.iterations, 0);
                assert!(warm.iterations <= cold.iterations + 1, "p {p} case {k}: warm {} cold {}", warm.iterations, cold.iterations);
            }
        }
    }

    #[test]
    fn unreachable_torque_names_the_joint_that_falls_short() {
        // two joints, two muscles each, uncoupled: joint 1's muscles reach at most 0.04·1000 + 0.03·500 = 55 N·m
        let r = [[0.05, -0.04, 0.0, 0.0], [0.0, 0.0, 0.04, 0.03]];
        let f_act = [800.0, 600.0, 1000.0, 500.0];
        let tau = [10.0, 70.0];
        let e = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &f_act, passive_forces: &[0.0; 4], torques: &tau },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap_err();
        match e {
            StaticOptError::Shortfall { joint, required, best, shortfall } => {
                assert_eq!(joint, 1);
                assert_eq!(required, 70.0);
                assert!((best - 55.0).abs() < 1e-9, "{best}");
                assert!((shortfall - 15.0).abs() < 1e-9, "{shortfall}");
            }
            other => panic!("{other}"),
        }
        assert!(e.to_string().contains("joint 1"), "{e}");
        // a joint no muscle crosses cannot take any torque
        let r = [[0.05, 0.0], [0.0, 0.0]];
        let e = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &[800.0, 600.0], passive_forces: &[0.0; 2], torques: &[1.0, -2.0] },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap_err();
        assert!(matches!(e, StaticOptError::Shortfall { joint: 1, .. }), "{e}");
    }

    #[test]
    fn muscles_without_active_force_fall_short_cleanly() {
        let r = [[0.05, -0.04]];
        let e = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &[0.0; 2], passive_forces: &[10.0, 0.0], torques: &[3.0] },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap_err();
        // the passive force gives 0.5 N·m and nothing more is available
        assert_eq!(e, StaticOptError::Shortfall { joint: 0, required: 3.0, best: 0.5, shortfall: 2.5 });
        let e = static_optimization(
            &StaticOptProblem::<'_, 1, 0> { moment_arms: &[[]], active_forces: &[], passive_forces: &[], torques: &[3.0] },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap_err();
        assert_eq!(e, StaticOptError::Shortfall { joint: 0, required: 3.0, best: 0.0, shortfall: 3.0 });
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let r = [[0.05, -0.04]];
        let ok = |f_act: [f64; 2], tau: [f64; 1], o: StaticOptOptions| {
            static_optimization(
                &StaticOptProblem { moment_arms: &r, active_forces: &f_act, passive_forces: &[0.0; 2], torques: &tau },
                &o,
                None,
            )
        };
        let d = StaticOptOptions::default();
        assert!(matches!(ok([800.0, f64::NAN], [1.0], d), Err(StaticOptError::NonFinite { input: "active_forces", index: 1, .. })));
        assert!(matches!(ok([800.0, 600.0], [f64::INFINITY], d), Err(StaticOptError::NonFinite { input: "torques", index: 0, .. })));
        assert!(matches!(ok([800.0, -1.0], [1.0], d), Err(StaticOptError::NegativeActiveForce { index: 1, .. })));
        assert!(matches!(ok([800.0, 600.0], [1.0], d.with_min_activation(1.0)), Err(StaticOptError::MinActivation { .. })));
        assert!(matches!(ok([800.0, 600.0], [1.0], d.with_min_activation(-0.1)), Err(StaticOptError::MinActivation { .. })));
        assert!(matches!(ok([800.0, 600.0], [1.0], d.with_exponent(1.5)), Err(StaticOptError::Exponent { .. })));
        assert!(matches!(ok([800.0, 600.0], [1.0], d.with_tolerance(0.0)), Err(StaticOptError::Settings { .. })));
        let bad_r = [[0.05, f64::NAN]];
        let e = static_optimization(
            &StaticOptProblem { moment_arms: &bad_r, active_forces: &[1.0; 2], passive_forces: &[0.0; 2], torques: &[0.0] },
            &d,
            None,
        );
        assert!(matches!(e, Err(StaticOptError::NonFinite { input: "moment_arms", index: 1, .. })));
        let e = static_optimization(
            &StaticOptProblem { moment_arms: &r, active_forces: &[1.0; 2], passive_forces: &[0.0; 2], torques: &[0.0] },
            &d,
            Some(&[f64::NAN]),
        );
        assert!(matches!(e, Err(StaticOptError::NonFinite { input: "warm_start", index: 0, .. })));
    }

    #[test]
    fn one_muscle_one_joint_is_solved_by_hand() {
        // a = (τ − r F_pas) / (r F_act) = (12 − 0.04·50) / (0.04·1000) = 0.25
        let s = static_optimization(
            &StaticOptProblem { moment_arms: &[[0.04]], active_forces: &[1000.0], passive_forces: &[50.0], torques: &[12.0] },
            &StaticOptOptions::default(),
            None,
        )
        .unwrap();
        assert!((s.activations[0] - 0.25).abs() < 1e-15);
        assert!((s.forces[0] - 300.0).abs() < 1e-12);
        // λ: 2a = λ r F_act
        assert!((s.multipliers[0] - 0.5 / 40.0).abs() < 1e-15);
    }

    #[test]
    fn moment_arm_rows_pick_the_joints() {
        let arms = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        assert_eq!(moment_arm_rows(&arms, &[2, 0]), Ok([[3.0, 6.0], [1.0, 4.0]]));
        assert_eq!(moment_arm_rows(&arms, &[1, 3]), Err(StaticOptError::JointIndex { joint: 1, index: 3, coordinates: 3 }));
    }

    /// The same p = 2 problem through clarabel (an interior-point conic solver)
    /// with its tolerances tightened from 1e-8 to 1e-12:
    /// min ½ aᵀ(2I)a s.t. A a = c, a_min ≤ a ≤ 1.
    fn clarabel_qp(case: &Case, lb: f64) -> Vec<f64> {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
        let p_mat = CscMatrix::new(NM, NM, (0..=NM).collect(), (0..NM).collect(), vec![2.0; NM]);
        let q = vec![0.0; NM];
        // rows: NJ equalities, then a ≤ 1 (NM), then −a ≤ −lb (NM)
        let m = NJ + 2 * NM;
        let mut colptr = vec![0];
        let (mut rowval, mut nzval) = (vec![], vec![]);
        for i in 0..NM {
            for j in 0..NJ {
                if case.r[j][i] != 0.0 {
                    rowval.push(j);
                    nzval.push(case.r[j][i] * case.f_act[i]);
                }
            }
            rowval.push(NJ + i);
            nzval.push(1.0);
            rowval.push(NJ + NM + i);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
        let a_mat = CscMatrix::new(m, NM, colptr, rowval, nzval);
        let mut b: Vec<f64> = (0..NJ).map(|j| case.tau[j] - (0..NM).map(|i| case.r[j][i] * case.f_pas[i]).sum::<f64>()).collect();
        b.extend(std::iter::repeat_n(1.0, NM));
        b.extend(std::iter::repeat_n(-lb, NM));
        let cones = [SupportedConeT::ZeroConeT(NJ), SupportedConeT::NonnegativeConeT(2 * NM)];
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-12,
            tol_gap_rel: 1e-12,
            tol_feas: 1e-12,
            tol_ktratio: 1e-10,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings).expect("clarabel set-up");
        solver.solve();
        assert_eq!(solver.solution.status, SolverStatus::Solved);
        solver.solution.x.clone()
    }

    #[test]
    fn p2_agrees_with_clarabel() {
        let mut rng = SmallRng::seed_from_u64(2016);
        let (mut compared, mut worst) = (0, 0.0_f64);
        for lb in [0.0, 0.05] {
            for k in 0..20 {
                let case = Case::random(&mut rng, lb, k % 2 == 1);
                let mut case = case;
                // push some muscles to their bounds
                case.tau.iter_mut().for_each(|t| *t *= 1.5);
                let o = StaticOptOptions::default().with_min_activation(lb);
                let ours = match static_optimization(&case.problem(), &o, None) {
                    Ok(s) => s,
                    Err(StaticOptError::Shortfall { .. }) => continue,
                    Err(e) => panic!("{e}"),
                };
                let theirs = clarabel_qp(&case, lb);
                compared += 1;
                for i in 0..NM {
                    worst = worst.max((ours.activations[i] - theirs[i]).abs());
                    // clarabel's tolerances tightened to 1e-12 (its defaults, 1e-8, leave
                    // differences up to 9e-7 on this set; at 1e-12 the largest is 9e-11)
                    assert!(
                        (ours.activations[i] - theirs[i]).abs() <= 1e-9,
                        "floor {lb} case {k} muscle {i}: {} vs {}",
                        ours.activations[i],
                        theirs[i]
                    );
                }
            }
        }
        eprintln!("clarabel: {compared} problems compared, largest activation difference {worst:.2e}");
        assert!(compared >= 30, "only {compared} of 40 problems were feasible");
    }
}

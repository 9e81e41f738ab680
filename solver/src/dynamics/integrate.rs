//! Time integration of a [`Dae`] with projection after every step.
//!
//! Three methods, all integrating the index-1 ODE (z, ż)' = (ż, z̈(t, z, ż))
//! and projecting onto the position and velocity constraints after each step:
//!
//! - [`Integrator::Rk4`]: the classical 4th-order Runge–Kutta, fixed step. The
//!   default for smooth, non-stiff runs (the rig at 1 kHz).
//! - [`Integrator::ImplicitMidpoint`]: y₁ = y₀ + h F(t + h/2, (y₀ + y₁)/2),
//!   fixed step, solved by simplified Newton on the midpoint velocity with a
//!   finite-difference Jacobian kept across steps. Chosen for the stiff case
//!   (high joint impedance) because it is A-stable, and symmetric, so it adds no
//!   numerical damping: BDF2 or HHT-α would damp the oscillation they
//!   integrate and bias an identified b_arm, which is the quantity of interest.
//! - [`Integrator::Dopri5`]: Dormand–Prince 5(4) with error control
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5), adaptive step.
//!
//! And one that integrates the independent coordinates only:
//!
//! - [`Integrator::PartitionedRk4`]: RK4 on (v, v̇) of generalized coordinate
//!   partitioning (Wehage & Haug 1982; the module `partitioned`): the
//!   dependent coordinates solved by Newton onto Φ = 0 at every stage, so no
//!   projection. Fixed step. For a system of few degrees of freedom (the arm
//!   on the rig has one) its stages cost an LU of the dependent block instead
//!   of the saddle-point solve and the projection.
//! - [`Integrator::PartitionedAdams`]: the same equations by the Adams
//!   methods (fixed step and order, the module `adams`): two solves a step
//!   (PECE) or one (PE) where RK4 takes four.
//!
//! Every failure — a singular posture, a projection or an implicit step that
//! does not converge, a non-finite state — is an error carrying the time.

use std::ops::ControlFlow;

use super::adams::Adams;
use super::partitioned::{self, Independent, Partition, Scratch, Solved};
use super::{
    Dae, DynamicsError, Motion, ProjectionOptions, Terms, accelerations, kinetic_energy, norm_inf, project_factored, solve_factored,
};
use crate::lu::Lu;

/// The integration method and its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical Runge–Kutta 4, fixed step `h` (s).
    Rk4 {
        /// Step (s).
        h: f64,
    },
    /// Implicit midpoint rule, fixed step `h` (s).
    ImplicitMidpoint {
        /// Step (s).
        h: f64,
    },
    /// Classical Runge–Kutta 4 in the independent coordinates, the others
    /// solved onto the constraints at every stage (generalized coordinate
    /// partitioning), fixed step `h` (s). The start's independent
    /// coordinates and velocities are kept and the others solved from them
    /// (not projected in the mass metric as the other methods do).
    PartitionedRk4 {
        /// Step (s).
        h: f64,
        /// Which coordinates are integrated.
        independent: Independent,
    },
    /// The Adams methods of order `order` (1 to 8) in the independent
    /// coordinates as [`Integrator::PartitionedRk4`], fixed step `h` (s):
    /// with `corrector`, Adams–Bashforth–Moulton in PECE mode (two solves a
    /// step), else Adams–Bashforth alone (PE, one solve a step); the first
    /// `order − 1` steps by partitioned RK4 (the module `adams`). For loads
    /// smooth in time; after a load jumps, [`Stepper::restart`]. The report's
    /// `max_local_error` is the largest local-error estimate of a step.
    PartitionedAdams {
        /// Step (s).
        h: f64,
        /// The order k: the predictor's and the corrector's.
        order: usize,
        /// PECE (true) or PE (false).
        corrector: bool,
        /// Which coordinates are integrated.
        independent: Independent,
    },
    /// Dormand–Prince 5(4), adaptive.
    Dopri5 {
        /// Relative tolerance of the local error.
        rtol: f64,
        /// Absolute tolerance of the local error.
        atol: f64,
        /// Largest step (s).
        h_max: f64,
    },
}

impl Integrator {
    /// The step of a fixed-step method; `None` for the adaptive Dopri5.
    pub fn fixed_step(&self) -> Option<f64> {
        match *self {
            Integrator::Rk4 { h }
            | Integrator::ImplicitMidpoint { h }
            | Integrator::PartitionedRk4 { h, .. }
            | Integrator::PartitionedAdams { h, .. } => Some(h),
            Integrator::Dopri5 { .. } => None,
        }
    }
}

/// Settings of [`simulate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// The method.
    pub integrator: Integrator,
    /// The projection after every step; for the partitioned method, the
    /// tolerance and iterations of its Newton solve on the dependent coordinates.
    pub projection: ProjectionOptions,
    /// The smallest step the adaptive method may take (s).
    pub h_min: f64,
    /// Newton iterations of one implicit step before the Jacobian is refreshed, and again before failing.
    pub max_newton: usize,
    /// Whether to evaluate the energy at every sample (when the system has a potential).
    pub energy: bool,
}

impl RunOptions {
    /// `integrator` with projection to 1e-12, a step floor of 1e-10 s, 8 Newton
    /// iterations, and the energy tracked.
    pub fn new(integrator: Integrator) -> Self {
        RunOptions { integrator, projection: ProjectionOptions::default(), h_min: 1e-10, max_newton: 8, energy: true }
    }

    /// Without evaluating the energy (a driven or damped run, where it is not conserved).
    pub fn without_energy(mut self) -> Self {
        self.energy = false;
        self
    }
}

/// The state after a step (or at the start), handed to the observer.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, const N: usize, const M: usize> {
    /// Time (s).
    pub t: f64,
    /// z.
    pub z: &'a [f64; N],
    /// ż.
    pub zd: &'a [f64; N],
    /// z̈ and λ at (t, z, ż).
    pub motion: &'a Motion<N, M>,
    /// The terms at (t, z, ż).
    pub terms: &'a Terms<N, M>,
    /// ½ żᵀ M ż + V, when the system has a potential.
    pub energy: Option<f64>,
}

/// What a run did, and how well it held the constraints and the energy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunReport {
    /// Steps accepted.
    pub steps: usize,
    /// Steps rejected by the error control (adaptive method).
    pub rejected: usize,
    /// Evaluations of the system's terms.
    pub evaluations: usize,
    /// Evaluations of the constraints alone ([`Dae::constraints`], the partitioned method).
    pub constraint_evaluations: usize,
    /// Newton iterations of the implicit method, or of the partitioned method's dependent coordinates.
    pub newton_iterations: usize,
    /// Finite-difference Jacobians computed by the implicit method.
    pub jacobians: usize,
    /// The largest ‖Φ‖∞ of an accepted state (after projection).
    pub max_residual: f64,
    /// The largest ‖Φ‖∞ a step produced before its projection: the method's
    /// own drift (for the partitioned method, the predictor's at the new state, before Newton).
    pub max_drift: f64,
    /// The largest estimate of a step's local error in the independent
    /// coordinates, ∞-norm (the Adams methods; 0 for the others).
    pub max_local_error: f64,
    /// The energy at the start, when the system has a potential.
    pub initial_energy: Option<f64>,
    /// The largest |E(t) − E(0)|.
    pub max_energy_error: f64,
    /// The largest kinetic energy reached: the scale of the energy exchanged.
    pub max_kinetic: f64,
    /// The time reached.
    pub t_end: f64,
    /// Whether the observer stopped the run.
    pub stopped: bool,
}

impl RunReport {
    /// max |E − E₀| over the largest kinetic energy, a drift measure that does
    /// not depend on the potential's datum (NaN without a potential or motion).
    pub fn relative_energy_error(&self) -> f64 {
        if self.initial_energy.is_some() && self.max_kinetic > 0.0 { self.max_energy_error / self.max_kinetic } else { f64::NAN }
    }
}

struct Run<'s, S, const N: usize, const M: usize> {
    sys: &'s S,
    opts: RunOptions,
    terms: Terms<N, M>,
    report: RunReport,
}

impl<S: Dae<N, M>, const N: usize, const M: usize> Run<'_, S, N, M> {
    /// z̈ at (t, z, ż).
    fn accel(&mut self, t: f64, z: &[f64; N], zd: &[f64; N]) -> Result<[f64; N], DynamicsError> {
        self.sys.terms(t, z, zd, &mut self.terms);
        self.report.evaluations += 1;
        let m = accelerations(t, &self.terms)?;
        if m.zdd.iter().all(|a| a.is_finite()) { Ok(m.zdd) } else { Err(DynamicsError::NonFinite { t }) }
    }

    /// Projects the new state and evaluates it (its terms stay in `self.terms`);
    /// returns its motion and energy.
    fn settle(&mut self, t: f64, z: &mut [f64; N], zd: &mut [f64; N]) -> Result<(Motion<N, M>, Option<f64>), DynamicsError> {
        if !z.iter().chain(zd.iter()).all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite { t });
        }
        let (p, f) = project_factored(self.sys, t, z, zd, &mut self.terms, &self.opts.projection)?;
        self.report.evaluations += p.evaluations;
        self.report.max_drift = self.report.max_drift.max(p.before);
        let motion = if p.current {
            solve_factored(&f, &self.terms)
        } else {
            self.sys.terms(t, z, zd, &mut self.terms);
            self.report.evaluations += 1;
            accelerations(t, &self.terms)?
        };
        let energy = self.record(t, z, zd, &motion)?;
        Ok((motion, energy))
    }

    /// The bookkeeping of an accepted state whose terms are in `self.terms`:
    /// its residual, its energy, the time reached.
    fn record(&mut self, t: f64, z: &[f64; N], zd: &[f64; N], motion: &Motion<N, M>) -> Result<Option<f64>, DynamicsError> {
        let residual = norm_inf(&self.terms.phi);
        if !residual.is_finite() || !motion.zdd.iter().chain(motion.lambda.iter()).all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite { t });
        }
        self.report.max_residual = self.report.max_residual.max(residual);
        let energy = if self.opts.energy { self.sys.potential(t, z) } else { None };
        let energy = energy.map(|v| {
            let k = kinetic_energy(&self.terms.mass, zd);
            self.report.max_kinetic = self.report.max_kinetic.max(k);
            k + v
        });
        match (energy, self.report.initial_energy) {
            (Some(e), None) => self.report.initial_energy = Some(e),
            (Some(e), Some(e0)) => self.report.max_energy_error = self.report.max_energy_error.max((e - e0).abs()),
            _ => {}
        }
        self.report.t_end = t;
        Ok(energy)
    }

    /// Moves the partitioned solve's counts into the report.
    fn count(&mut self, scratch: &mut Scratch<N, M>) {
        let c = std::mem::take(&mut scratch.counts);
        self.report.evaluations += c.evaluations;
        self.report.constraint_evaluations += c.constraint_evaluations;
        self.report.newton_iterations += c.newton_iterations;
    }
}

/// The partitioned method's state within a [`Stepper`]: the current solved
/// point and the next (`points[now]`, `points[1 - now]`, swapped by index
/// when a step succeeds), and the inner stages' storage.
struct PartitionedState<const N: usize, const M: usize> {
    partition: Partition<N, M>,
    points: [Solved<N, M>; 2],
    now: usize,
    stages: [Solved<N, M>; 3],
    scratch: Scratch<N, M>,
    /// The multistep method's state, for [`Integrator::PartitionedAdams`].
    adams: Option<Adams<N, M>>,
}

/// Fixed-step integration one step at a time: for a loop that acts on the
/// system between steps (a steering controller reading θ and setting a torque
/// through loads with interior mutability), or that wants no callback.
pub struct Stepper<'s, S, const N: usize, const M: usize> {
    run: Run<'s, S, N, M>,
    t0: f64,
    h: f64,
    steps: u64,
    z: [f64; N],
    zd: [f64; N],
    motion: Motion<N, M>,
    energy: Option<f64>,
    implicit: Implicit<N>,
    partitioned: Option<Box<PartitionedState<N, M>>>,
}

impl<'s, S: Dae<N, M>, const N: usize, const M: usize> Stepper<'s, S, N, M> {
    /// Projects (z, ż) at t0 onto the constraints and evaluates it. The
    /// integrator must be a fixed-step one.
    pub fn new(sys: &'s S, t0: f64, z: [f64; N], zd: [f64; N], opts: &RunOptions) -> Result<Self, DynamicsError> {
        let Some(h) = opts.integrator.fixed_step() else {
            return Err(DynamicsError::Options("a stepper takes fixed steps: use any method but the adaptive Dopri5"));
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(DynamicsError::Options("the step must be positive and finite"));
        }
        if !t0.is_finite() {
            return Err(DynamicsError::Options("the start time must be finite"));
        }
        let mut run = Run { sys, opts: *opts, terms: Terms::default(), report: RunReport::default() };
        let partitioned = match opts.integrator {
            Integrator::PartitionedRk4 { independent, .. } => Some((independent, None)),
            Integrator::PartitionedAdams { order, corrector, independent, .. } => Some((independent, Some(Adams::new(order, corrector)?))),
            _ => None,
        };
        if let Some((independent, adams)) = partitioned {
            let mut scratch = Scratch::default();
            if !z.iter().all(|x| x.is_finite()) {
                return Err(DynamicsError::NonFinite { t: t0 });
            }
            sys.constraints(t0, &z, &mut scratch.cons);
            run.report.constraint_evaluations += 1;
            let partition = Partition::new(independent, &scratch.cons.jac, sys.jacobian_pattern()).map_err(|e| partitioned::at(e, t0))?;
            let newton = (opts.projection.tolerance, opts.projection.max_iterations);
            let mut state =
                Box::new(PartitionedState { partition, points: Default::default(), now: 0, stages: Default::default(), scratch, adams });
            let current = &mut state.points[0];
            partitioned::solve(sys, &partition, t0, z, &zd, newton, true, &mut state.scratch, &mut run.terms, current)?;
            run.count(&mut state.scratch);
            if let Some(adams) = state.adams.as_mut() {
                adams.restart(&current.zd, &current.zdd);
            }
            let motion = current.motion();
            let energy = run.record(t0, &current.z, &current.zd, &motion)?;
            let (z, zd) = (current.z, current.zd);
            let partitioned = Some(state);
            return Ok(Stepper { run, t0, h, steps: 0, z, zd, motion, energy, implicit: Implicit::default(), partitioned });
        }
        let (mut z, mut zd) = (z, zd);
        let (motion, energy) = run.settle(t0, &mut z, &mut zd)?;
        // The start's own residual is the caller's, not the method's drift.
        run.report.max_drift = 0.0;
        Ok(Stepper { run, t0, h, steps: 0, z, zd, motion, energy, implicit: Implicit::default(), partitioned: None })
    }

    /// One step of h: integrate, project, evaluate.
    pub fn step(&mut self) -> Result<(), DynamicsError> {
        let t = self.t();
        let t_next = self.t0 + (self.steps + 1) as f64 * self.h;
        if let Some(state) = self.partitioned.as_mut() {
            let newton = (self.run.opts.projection.tolerance, self.run.opts.projection.max_iterations);
            let PartitionedState { partition, points, now, stages, scratch, adams } = &mut **state;
            let [first, second] = points;
            let (current, next) = if *now == 0 { (&*first, second) } else { (&*second, first) };
            let (sys, terms) = (self.run.sys, &mut self.run.terms);
            let result = match adams {
                Some(adams) => adams.step(sys, partition, current, stages, (self.h, t_next), newton, scratch, terms, next),
                None => partitioned::rk4_step(sys, partition, current, stages, self.h, t_next, newton, scratch, terms, next).map(|()| 0.0),
            };
            self.run.count(scratch);
            let estimate = result?;
            self.run.report.max_local_error = self.run.report.max_local_error.max(estimate);
            self.run.report.max_drift = self.run.report.max_drift.max(scratch.predicted_residual);
            self.run.report.steps += 1;
            self.motion = next.motion();
            self.energy = self.run.record(t_next, &next.z, &next.zd, &self.motion)?;
            (self.z, self.zd, *now) = (next.z, next.zd, 1 - *now);
            self.steps += 1;
            return Ok(());
        }
        match self.run.opts.integrator {
            Integrator::Rk4 { .. } => rk4_step(&mut self.run, t, self.h, &mut self.z, &mut self.zd, &self.motion.zdd)?,
            _ => self.implicit.step(&mut self.run, t, self.h, &mut self.z, &mut self.zd, &self.motion.zdd)?,
        }
        self.run.report.steps += 1;
        (self.motion, self.energy) = self.run.settle(t_next, &mut self.z, &mut self.zd)?;
        self.steps += 1;
        Ok(())
    }

    /// Starts a multistep method ([`Integrator::PartitionedAdams`]) again
    /// from the current state: its next `order − 1` steps are RK4 steps, as
    /// at the start. Call it after a load jumps between steps (a controller
    /// that sets a new torque): the history would otherwise straddle the jump
    /// and its extrapolation carry the old load on for `order` steps. Nothing
    /// for the one-step methods.
    pub fn restart(&mut self) {
        if let Some(adams) = self.partitioned.as_mut().and_then(|s| s.adams.as_mut()) {
            adams.restart(&self.zd, &self.motion.zdd);
        }
    }

    /// The time reached, t0 + k h.
    pub fn t(&self) -> f64 {
        self.t0 + self.steps as f64 * self.h
    }

    /// The current state, its motion, terms and energy.
    pub fn sample(&self) -> Sample<'_, N, M> {
        Sample { t: self.t(), z: &self.z, zd: &self.zd, motion: &self.motion, terms: &self.run.terms, energy: self.energy }
    }

    /// What the run did so far.
    pub fn report(&self) -> &RunReport {
        &self.run.report
    }

    /// The system.
    pub fn system(&self) -> &'s S {
        self.run.sys
    }
}

/// Integrates `sys` from (t0, z, ż) to t1, calling `observer` at the start and
/// after every accepted step; (z, ż) is left at the last state reached. The
/// start is projected onto the constraints first. The observer may stop the
/// run early by returning `ControlFlow::Break`.
pub fn simulate<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t0: f64,
    t1: f64,
    z: &mut [f64; N],
    zd: &mut [f64; N],
    opts: &RunOptions,
    mut observer: impl FnMut(&Sample<N, M>) -> ControlFlow<()>,
) -> Result<RunReport, DynamicsError> {
    if !(t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(DynamicsError::Options("the end time must be finite and not before the start"));
    }
    match opts.integrator {
        Integrator::Rk4 { h }
        | Integrator::ImplicitMidpoint { h }
        | Integrator::PartitionedRk4 { h, .. }
        | Integrator::PartitionedAdams { h, .. } => {
            if !(h.is_finite() && h > 0.0) {
                return Err(DynamicsError::Options("the step must be positive and finite"));
            }
            let n = ((t1 - t0) / h).round();
            if (n * h - (t1 - t0)).abs() > 1e-9 * (t1 - t0).abs().max(h) {
                return Err(DynamicsError::Options("the duration must be a whole number of steps"));
            }
            let mut stepper = Stepper::new(sys, t0, *z, *zd, opts)?;
            let mut stopped = observer(&stepper.sample()).is_break();
            let mut result = Ok(());
            for _ in 0..n as usize {
                if stopped {
                    break;
                }
                result = stepper.step();
                if result.is_err() {
                    break;
                }
                stopped = observer(&stepper.sample()).is_break();
            }
            (*z, *zd) = (stepper.z, stepper.zd);
            result?;
            let mut report = *stepper.report();
            report.stopped = stopped;
            Ok(report)
        }
        Integrator::Dopri5 { rtol, atol, h_max } => {
            if !(rtol > 0.0 && atol > 0.0 && h_max > 0.0) {
                return Err(DynamicsError::Options("the tolerances and the largest step must be positive"));
            }
            let mut run = Run { sys, opts: *opts, terms: Terms::default(), report: RunReport::default() };
            let (motion, energy) = run.settle(t0, z, zd)?;
            run.report.max_drift = 0.0;
            let sample = Sample { t: t0, z, zd, motion: &motion, terms: &run.terms, energy };
            run.report.stopped = observer(&sample).is_break();
            dopri5(&mut run, t0, t1, z, zd, motion, (rtol, atol, h_max), &mut observer)?;
            Ok(run.report)
        }
    }
}

fn axpy<const N: usize>(x: &[f64; N], h: f64, d: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + h * d[i])
}

fn rk4_step<S: Dae<N, M>, const N: usize, const M: usize>(
    run: &mut Run<'_, S, N, M>,
    t: f64,
    h: f64,
    z: &mut [f64; N],
    zd: &mut [f64; N],
    a1: &[f64; N],
) -> Result<(), DynamicsError> {
    let v1 = *zd;
    let (z2, v2) = (axpy(z, 0.5 * h, &v1), axpy(zd, 0.5 * h, a1));
    let a2 = run.accel(t + 0.5 * h, &z2, &v2)?;
    let (z3, v3) = (axpy(z, 0.5 * h, &v2), axpy(zd, 0.5 * h, &a2));
    let a3 = run.accel(t + 0.5 * h, &z3, &v3)?;
    let (z4, v4) = (axpy(z, h, &v3), axpy(zd, h, &a3));
    let a4 = run.accel(t + h, &z4, &v4)?;
    for i in 0..N {
        z[i] += h / 6.0 * (v1[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        zd[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
    Ok(())
}

/// The implicit midpoint rule on the midpoint velocity w:
/// R(w) = w − ż₀ − (h/2) z̈(t + h/2, z₀ + (h/2) w, w) = 0, then
/// z₁ = z₀ + h w and ż₁ = 2w − ż₀.
#[derive(Default)]
struct Implicit<const N: usize> {
    /// The factorised ∂R/∂w and the step it was computed for.
    jacobian: Option<(Lu<N>, f64)>,
}

/// The start of one implicit step.
struct Start<const N: usize> {
    t: f64,
    h: f64,
    z0: [f64; N],
    v0: [f64; N],
}

impl<const N: usize> Start<N> {
    fn residual<S: Dae<N, M>, const M: usize>(&self, run: &mut Run<'_, S, N, M>, w: &[f64; N]) -> Result<[f64; N], DynamicsError> {
        let zm = axpy(&self.z0, 0.5 * self.h, w);
        let a = run.accel(self.t + 0.5 * self.h, &zm, w)?;
        Ok(std::array::from_fn(|i| w[i] - self.v0[i] - 0.5 * self.h * a[i]))
    }
}

impl<const N: usize> Implicit<N> {
    /// ∂R/∂w by forward differences at w (where R is `r`), factorised.
    fn refresh<S: Dae<N, M>, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, N, M>,
        start: &Start<N>,
        w: &[f64; N],
        r: &[f64; N],
    ) -> Result<(), DynamicsError> {
        let mut jac = [[0.0; N]; N];
        for j in 0..N {
            let eps = 1e-7 * (1.0 + w[j].abs());
            let mut wp = *w;
            wp[j] += eps;
            let rp = start.residual(run, &wp)?;
            for i in 0..N {
                jac[i][j] = (rp[i] - r[i]) / eps;
            }
        }
        run.report.jacobians += 1;
        let lu = Lu::new(jac);
        if lu.pivot_ratio() < 1e-14 {
            return Err(DynamicsError::StepNotConverged { t: start.t, h: start.h, iterations: 0, update: f64::INFINITY });
        }
        self.jacobian = Some((lu, start.h));
        Ok(())
    }

    fn step<S: Dae<N, M>, const M: usize>(
        &mut self,
        run: &mut Run<'_, S, N, M>,
        t: f64,
        h: f64,
        z: &mut [f64; N],
        zd: &mut [f64; N],
        a0: &[f64; N],
    ) -> Result<(), DynamicsError> {
        let start = Start { t, h, z0: *z, v0: *zd };
        let predictor = axpy(&start.v0, 0.5 * h, a0);
        let mut w = predictor;
        let max = run.opts.max_newton;
        let mut fresh = false;
        if self.jacobian.is_none_or(|(_, hj)| hj != h) {
            let r = start.residual(run, &w)?;
            self.refresh(run, &start, &w, &r)?;
            fresh = true;
        }
        let mut iterations = 0;
        let mut last_update = f64::INFINITY;
        loop {
            let r = start.residual(run, &w)?;
            let mut d = r;
            if let Some((lu, _)) = &self.jacobian {
                lu.solve(&mut d);
            }
            let update = norm_inf(&d);
            let scale = 1.0 + norm_inf(&w);
            for i in 0..N {
                w[i] -= d[i];
            }
            iterations += 1;
            run.report.newton_iterations += 1;
            if !update.is_finite() {
                return Err(DynamicsError::NonFinite { t });
            }
            if update <= 1e-12 * scale {
                break;
            }
            let slow = iterations > 1 && update > 0.5 * last_update;
            if slow || iterations >= max {
                if fresh {
                    return Err(DynamicsError::StepNotConverged { t, h, iterations, update });
                }
                // Start again from the predictor with a Jacobian at this step.
                w = predictor;
                let r = start.residual(run, &w)?;
                self.refresh(run, &start, &w, &r)?;
                fresh = true;
                iterations = 0;
                last_update = f64::INFINITY;
                continue;
            }
            last_update = update;
        }
        for i in 0..N {
            z[i] = start.z0[i] + h * w[i];
            zd[i] = 2.0 * w[i] - start.v0[i];
        }
        Ok(())
    }
}

// Dormand–Prince 5(4) coefficients (Hairer, Nørsett & Wanner, table II.5.2).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// 5th-order weights (the last row of A; the 7th stage is FSAL).
const B: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
/// 4th-order embedded weights.
const E: [f64; 7] = [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];

#[allow(clippy::too_many_arguments)]
fn dopri5<S: Dae<N, M>, const N: usize, const M: usize>(
    run: &mut Run<'_, S, N, M>,
    t0: f64,
    t1: f64,
    z: &mut [f64; N],
    zd: &mut [f64; N],
    mut motion: Motion<N, M>,
    (rtol, atol, h_max): (f64, f64, f64),
    observer: &mut impl FnMut(&Sample<N, M>) -> ControlFlow<()>,
) -> Result<(), DynamicsError> {
    let mut t = t0;
    // Initial step from the size of the accelerations (Hairer II.4, simplified).
    let scale = |x: f64| atol + rtol * x.abs();
    let d0 = (0..N).map(|i| (zd[i] / scale(z[i])).powi(2) + (motion.zdd[i] / scale(zd[i])).powi(2)).sum::<f64>().sqrt().max(1e-10);
    let mut h = (0.01 / d0).clamp(run.opts.h_min, h_max).min(t1 - t0);
    while t < t1 && !run.report.stopped {
        if t + h > t1 || t1 - (t + h) < 1e-12 * t1.abs().max(1.0) {
            h = t1 - t;
        }
        let mut kz = [[0.0; N]; 7];
        let mut kv = [[0.0; N]; 7];
        kz[0] = *zd;
        kv[0] = motion.zdd;
        for s in 1..7 {
            let zs: [f64; N] = std::array::from_fn(|i| z[i] + h * (0..s).map(|j| A[s][j] * kz[j][i]).sum::<f64>());
            let vs: [f64; N] = std::array::from_fn(|i| zd[i] + h * (0..s).map(|j| A[s][j] * kv[j][i]).sum::<f64>());
            kv[s] = run.accel(t + C[s] * h, &zs, &vs)?;
            kz[s] = vs;
        }
        let mut err = 0.0;
        let mut z1 = *z;
        let mut v1 = *zd;
        for i in 0..N {
            let (mut dz, mut dv, mut ez, mut ev) = (0.0, 0.0, 0.0, 0.0);
            for s in 0..7 {
                dz += B[s] * kz[s][i];
                dv += B[s] * kv[s][i];
                ez += (B[s] - E[s]) * kz[s][i];
                ev += (B[s] - E[s]) * kv[s][i];
            }
            z1[i] += h * dz;
            v1[i] += h * dv;
            err += (h * ez / (atol + rtol * z[i].abs().max(z1[i].abs()))).powi(2);
            err += (h * ev / (atol + rtol * zd[i].abs().max(v1[i].abs()))).powi(2);
        }
        let err = (err / (2 * N) as f64).sqrt();
        if !err.is_finite() {
            return Err(DynamicsError::NonFinite { t });
        }
        let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
        if err <= 1.0 {
            t = if h == t1 - t { t1 } else { t + h };
            *z = z1;
            *zd = v1;
            run.report.steps += 1;
            let energy;
            (motion, energy) = run.settle(t, z, zd)?;
            let sample = Sample { t, z, zd, motion: &motion, terms: &run.terms, energy };
            run.report.stopped = observer(&sample).is_break();
            h = (h * factor).min(h_max);
        } else {
            run.report.rejected += 1;
            h *= factor.min(1.0);
            if h < run.opts.h_min {
                return Err(DynamicsError::StepTooSmall { t, h, h_min: run.opts.h_min });
            }
        }
    }
    Ok(())
}

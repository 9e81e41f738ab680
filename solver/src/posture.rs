//! Quasi-static posture: the free coordinates that satisfy the constraints for
//! given inputs, and its continuation along an input (thesis ch. 4 §2.9, spec §4).
//!
//! With `free` the indices of the coordinates the solve may move (for the arm:
//! the six β and γ; the shoulder abductions α stay locked), the posture solves
//!
//! ```text
//! C(q, u) = 0        with J = C_q[:, free]   (square: as many free coordinates as constraint rows)
//! ```
//!
//! by [`newton`]. Moving the input u_k along a path, the branch is followed by
//! a predictor (Hermite extrapolation through the last solved postures and
//! their tangents dq_free/du_k = −J⁻¹ C_u[:, k], [`crate::predictor`]) and a
//! Newton corrector on the decoupled blocks of J ([`crate::blocks`]); a step
//! that fails, leaves the branch or jumps is halved, and an input value no
//! halving reaches is reported with the reason.

use crate::blocks::{BlockLu, Blocks};
use crate::model::Constraints;
use crate::predictor::{History, Node};
use std::cell::RefCell;

use crate::newton::{NewtonError, NewtonInfo, NewtonOptions, SquareSystem, newton};

/// The posture equations of a model, over its free coordinates.
#[derive(Clone, Copy, Debug)]
pub struct PostureSystem<'m, M, const NQ: usize, const NU: usize, const NC: usize> {
    /// The model.
    pub model: &'m M,
    /// The coordinates the solve moves, one per constraint row.
    pub free: [usize; NC],
    /// The configuration whose other coordinates are held.
    pub q: [f64; NQ],
    /// The inputs.
    pub u: [f64; NU],
}

impl<M: Constraints<NQ, NU, NC>, const NQ: usize, const NU: usize, const NC: usize> PostureSystem<'_, M, NQ, NU, NC> {
    /// `q` with the free coordinates set to `x`.
    pub fn configuration(&self, x: &[f64; NC]) -> [f64; NQ] {
        let mut q = self.q;
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    /// The free coordinates of `q`.
    pub fn unknowns(&self, q: &[f64; NQ]) -> [f64; NC] {
        self.free.map(|i| q[i])
    }
}

impl<M: Constraints<NQ, NU, NC>, const NQ: usize, const NU: usize, const NC: usize> SquareSystem<NC> for PostureSystem<'_, M, NQ, NU, NC> {
    fn residual_and_jacobian(&self, x: &[f64; NC], r: &mut [f64; NC], j: &mut [[f64; NC]; NC]) {
        let q = self.configuration(x);
        let mut c_q = [[0.0; NQ]; NC];
        self.model.constraints_and_jacobian(&q, &self.u, r, &mut c_q);
        for (row, full) in j.iter_mut().zip(&c_q) {
            for (k, &i) in self.free.iter().enumerate() {
                row[k] = full[i];
            }
        }
    }
}

/// Solves the posture from the start `q` (overwritten with the solution).
///
/// `free` lists the coordinates to move; the others keep their values in `q`.
pub fn solve_posture<M, const NQ: usize, const NU: usize, const NC: usize>(
    model: &M,
    free: &[usize; NC],
    q: &mut [f64; NQ],
    u: &[f64; NU],
    opts: &NewtonOptions,
) -> Result<NewtonInfo, NewtonError>
where
    M: Constraints<NQ, NU, NC>,
{
    let sys = PostureSystem { model, free: *free, q: *q, u: *u };
    let mut x = sys.unknowns(q);
    let result = newton(&sys, &mut x, opts);
    *q = sys.configuration(&x);
    result
}

/// dq_free/du_k = −J⁻¹ C_u[:, k] at a solved posture: how the free
/// coordinates move with input k.
pub fn posture_tangent<M, const NQ: usize, const NU: usize, const NC: usize>(
    model: &M,
    free: &[usize; NC],
    q: &[f64; NQ],
    u: &[f64; NU],
    input: usize,
    opts: &NewtonOptions,
) -> Result<[f64; NC], NewtonError>
where
    M: Constraints<NQ, NU, NC>,
{
    // The continuation's own evaluation and solve: one fused kernel call, the blocks of J.
    let mut cont = Continuation::new(model, *free, input);
    cont.newton = *opts;
    let mut terms = Terms::default();
    cont.terms(q, u, &mut terms);
    cont.tangent(&terms)
}

/// A solved posture: the configuration and the inputs it satisfies the constraints for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<const NQ: usize, const NU: usize> {
    /// The configuration.
    pub q: [f64; NQ],
    /// The inputs.
    pub u: [f64; NU],
}

/// Why the branch could not be followed to an input value.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// No posture on the branch satisfies the constraints there (for the arm:
    /// the hands cannot reach the wheel at that angle).
    #[error("unreachable at {value}: the branch ends after {last_reached} ({cause})")]
    Unreachable {
        /// The input value asked for.
        value: f64,
        /// The last input value reached on the branch.
        last_reached: f64,
        /// Why the last attempt failed.
        cause: NewtonError,
    },
    /// The posture left its branch (the branch test failed, or the corrector
    /// jumped far from the prediction) at every step size tried.
    #[error("the posture jumps off its branch at {value} (followed up to {last_reached})")]
    BranchJump {
        /// The input value asked for.
        value: f64,
        /// The last input value reached on the branch.
        last_reached: f64,
    },
}

impl ContinuationError {
    /// The input value the error is about.
    pub fn value(&self) -> f64 {
        match *self {
            ContinuationError::Unreachable { value, .. } | ContinuationError::BranchJump { value, .. } => value,
        }
    }

    /// The same error, said of another input value.
    pub fn at(mut self, v: f64) -> Self {
        match &mut self {
            ContinuationError::Unreachable { value, .. } | ContinuationError::BranchJump { value, .. } => *value = v,
        }
        self
    }
}

/// How one advance went.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepInfo {
    /// Newton iterations over all sub-steps.
    pub iterations: usize,
    /// Sub-steps taken (1 when the whole step succeeded at once).
    pub substeps: usize,
}

/// The branch test a posture must pass (for the arm, spec §4: elbows below
/// the shoulder–hand line, β2 and β3 within ±π/2, γ within (−π, π]).
pub type BranchTest<'a, const NQ: usize> = &'a (dyn Fn(&[f64; NQ]) -> bool + Sync);

/// The posture terms at one point: C, the full C_q (the solver reads its
/// free columns in place) and C_u's column of the moving input.
#[derive(Clone, Copy, Debug)]
struct Terms<const NQ: usize, const NC: usize> {
    c: [f64; NC],
    c_q: [[f64; NQ]; NC],
    c_u: [f64; NC],
}

impl<const NQ: usize, const NC: usize> Default for Terms<NQ, NC> {
    fn default() -> Self {
        Terms { c: [0.0; NC], c_q: [[0.0; NQ]; NC], c_u: [0.0; NC] }
    }
}

/// What a continuation keeps of the last posture it solved, so that the next
/// step starts without evaluating anything: the state, and the predictor's
/// history of solved postures with their tangents, newest (this state) first.
#[derive(Clone, Copy, Debug)]
struct Memory<const NQ: usize, const NU: usize, const NC: usize> {
    state: State<NQ, NU>,
    history: History<NC>,
}

/// Follows the posture branch as one input moves.
#[derive(Clone)]
pub struct Continuation<'m, M, const NQ: usize, const NU: usize, const NC: usize> {
    /// The model.
    pub model: &'m M,
    /// The coordinates the solve moves (fixed at [`Continuation::new`], which splits C_q's columns into blocks by them).
    free: [usize; NC],
    /// The input that moves.
    pub input: usize,
    /// Settings of each Newton correction.
    pub newton: NewtonOptions,
    /// How many times a failing step is halved before giving up.
    pub max_halvings: u32,
    /// A correction larger than this (in the coordinates' units, rad) beyond
    /// the predicted step is taken as a jump to another branch.
    pub jump: f64,
    /// The branch test, if any.
    pub branch: Option<BranchTest<'m, NQ>>,
    /// The decoupled blocks of C_q[:, free], from the model's structural nonzeros.
    blocks: Blocks<NC>,
    /// The last posture this continuation solved and its tangent, so that the
    /// next step's predictor evaluates nothing.
    last: RefCell<Option<Memory<NQ, NU, NC>>>,
}

impl<'m, M, const NQ: usize, const NU: usize, const NC: usize> Continuation<'m, M, NQ, NU, NC>
where
    M: Constraints<NQ, NU, NC>,
{
    /// Defaults: 10 halvings (a step down to 1/1024 of the asked one), jumps of
    /// 0.2 rad beyond the prediction, Newton to 1e-12, no branch test.
    pub fn new(model: &'m M, free: [usize; NC], input: usize) -> Self {
        Continuation {
            model,
            free,
            input,
            newton: NewtonOptions::default(),
            max_halvings: 10,
            jump: 0.2,
            branch: None,
            blocks: free_blocks(model, &free),
            last: RefCell::new(None),
        }
    }

    /// The coordinates the solve moves, one per constraint row.
    pub fn free(&self) -> &[usize; NC] {
        &self.free
    }

    /// The decoupled blocks of C_q[:, free] the corrector solves one by one.
    pub fn blocks(&self) -> &Blocks<NC> {
        &self.blocks
    }

    /// With a branch test.
    pub fn with_branch(mut self, branch: BranchTest<'m, NQ>) -> Self {
        self.branch = Some(branch);
        self
    }

    /// Whether a posture passes the branch test.
    pub fn on_branch(&self, q: &[f64; NQ]) -> bool {
        self.branch.is_none_or(|b| b(q))
    }

    /// Moves the solved `state` to input value `target`: predictor, Newton
    /// corrector, the step halved when it fails. On error `state` is
    /// left at the last value reached.
    pub fn advance(&self, state: &mut State<NQ, NU>, target: f64) -> Result<StepInfo, ContinuationError> {
        let mut info = StepInfo::default();
        let mut h = target - state.u[self.input];
        let mut halvings = 0;
        while state.u[self.input] != target {
            let from = state.u[self.input];
            let next = if (target - from).abs() <= h.abs() { target } else { from + h };
            match self.try_step(state, next) {
                Ok(iterations) => {
                    info.iterations += iterations;
                    info.substeps += 1;
                }
                Err(failure) => {
                    if halvings >= self.max_halvings {
                        return Err(match failure {
                            Failure::Newton(cause) => ContinuationError::Unreachable { value: target, last_reached: from, cause },
                            Failure::OffBranch => ContinuationError::BranchJump { value: target, last_reached: from },
                        });
                    }
                    halvings += 1;
                    h *= 0.5;
                }
            }
        }
        Ok(info)
    }

    /// One predictor–corrector step from `state` to `next`; `state` changes only on success.
    ///
    /// The predictor extrapolates the last solved postures and their tangents
    /// ([`History::predict`]: of order 2m − 1 from m postures), so that at a
    /// sweep's small steps the predicted posture often meets the tolerance as
    /// it is, or after one Newton correction. Each correction evaluates C, C_q
    /// and C_u in one kernel call; at the solution, C_q's factors and C_u give
    /// the tangent for the next step at no further evaluation. If the
    /// corrections stop contracting (halving the residual each time), Newton
    /// with line search takes over from the prediction.
    fn try_step(&self, state: &mut State<NQ, NU>, next: f64) -> Result<usize, Failure> {
        let mut slot = self.last.borrow_mut();
        let memory = match &mut *slot {
            Some(m) if m.state == *state => m,
            empty => {
                let mut terms = Terms::default();
                self.terms(&state.q, &state.u, &mut terms);
                let t = self.tangent(&terms).map_err(Failure::Newton)?;
                let history = History::new(Node { u: state.u[self.input], x: self.free.map(|i| state.q[i]), t });
                empty.insert(Memory { state: *state, history })
            }
        };
        let mut trial = *state;
        trial.u[self.input] = next;
        let x = memory.history.predict(next);
        let mut predicted_step = 0.0f64;
        for (&i, &xk) in self.free.iter().zip(&x) {
            predicted_step = predicted_step.max((xk - trial.q[i]).abs());
            trial.q[i] = xk;
        }
        let predicted = trial.q;
        let mut terms = Terms::default();
        let iterations = match self.correct(&mut trial, &mut terms) {
            Some(iterations) => iterations,
            None => {
                trial.q = predicted;
                let info = solve_posture(self.model, &self.free, &mut trial.q, &trial.u, &self.newton).map_err(Failure::Newton)?;
                // The rare way: the terms at its solution, evaluated once more.
                self.terms(&trial.q, &trial.u, &mut terms);
                info.iterations
            }
        };
        let correction = self.free.iter().fold(0.0f64, |a, &i| a.max((trial.q[i] - predicted[i]).abs()));
        if correction > self.jump + predicted_step || !self.on_branch(&trial.q) {
            return Err(Failure::OffBranch);
        }
        *state = trial;
        // The next step's predictor needs the tangent here, −J⁻¹ C_u, from the
        // factors of the J the corrector ended with. The same factors refine the
        // node it extrapolates from by one more Newton step, x − J⁻¹ C: only the
        // predictor sees that node (its error is the square of the state's), the
        // state returned is the one whose residual was checked. A Jacobian
        // singular here is not kept: the next step evaluates it again and
        // reports the rank loss there.
        let lu = self.factor(&terms);
        if lu.pivot_ratio() < self.newton.rank_tolerance {
            *slot = None;
        } else {
            let mut t = terms.c_u.map(|v| -v);
            lu.solve(&mut t);
            let mut d = terms.c.map(|v| -v);
            lu.solve(&mut d);
            let x = std::array::from_fn(|k| trial.q[self.free[k]] + d[k]);
            memory.history.push(Node { u: next, x, t });
            memory.state = trial;
        }
        Ok(iterations)
    }

    /// C, C_q and C_u[:, input] at (q, u), from one kernel call.
    fn terms(&self, q: &[f64; NQ], u: &[f64; NU], terms: &mut Terms<NQ, NC>) {
        let mut c_u = [[0.0; NU]; NC];
        self.model.constraints_and_jacobians(q, u, &mut terms.c, &mut terms.c_q, &mut c_u);
        for (v, row) in terms.c_u.iter_mut().zip(&c_u) {
            *v = row[self.input];
        }
    }

    /// The factors of J = C_q[:, free], block by block, read from C_q in place.
    fn factor(&self, terms: &Terms<NQ, NC>) -> BlockLu<NC> {
        BlockLu::from_columns(&terms.c_q, &self.free, &self.blocks)
    }

    /// The tangent −J⁻¹ C_u[:, input], or the rank loss of J.
    fn tangent(&self, terms: &Terms<NQ, NC>) -> Result<[f64; NC], NewtonError> {
        let lu = self.factor(terms);
        let pivot_ratio = lu.pivot_ratio();
        if pivot_ratio < self.newton.rank_tolerance {
            let residual = terms.c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            return Err(NewtonError::Singular { iteration: 0, residual, pivot_ratio });
        }
        let mut t = terms.c_u.map(|v| -v);
        lu.solve(&mut t);
        Ok(t)
    }

    /// Newton corrections x ← x − J(x)⁻¹ C(x) from the prediction in `trial`,
    /// leaving in `terms` those at the solution; the iterations. `None` (and
    /// `trial` unspecified) when they do not converge, contracting by half at
    /// least at every step, within eight iterations, or meet a singular Jacobian.
    fn correct(&self, trial: &mut State<NQ, NU>, terms: &mut Terms<NQ, NC>) -> Option<usize> {
        let mut last = f64::INFINITY;
        for iteration in 0..8 {
            self.terms(&trial.q, &trial.u, terms);
            let residual = terms.c.iter().fold(0.0f64, |a, v| if v.is_nan() { f64::NAN } else { a.max(v.abs()) });
            if !residual.is_finite() || residual > 0.5 * last {
                return None;
            }
            if residual <= self.newton.tolerance {
                return Some(iteration);
            }
            last = residual;
            let lu = self.factor(terms);
            if lu.pivot_ratio() < self.newton.rank_tolerance {
                return None;
            }
            let mut d = terms.c.map(|v| -v);
            lu.solve(&mut d);
            for (&i, dk) in self.free.iter().zip(&d) {
                trial.q[i] += dk;
            }
        }
        None
    }
}

/// The blocks of C_q[:, free]: the model's structural nonzeros in the free columns.
fn free_blocks<M, const NQ: usize, const NU: usize, const NC: usize>(model: &M, free: &[usize; NC]) -> Blocks<NC>
where
    M: Constraints<NQ, NU, NC>,
{
    match model.constraint_jacobian_nonzeros() {
        Some(nonzeros) => {
            Blocks::from_pattern(nonzeros.iter().filter_map(|&(row, col)| free.iter().position(|&f| f == col).map(|k| (row, k))))
        }
        None => Blocks::dense(),
    }
}

enum Failure {
    Newton(NewtonError),
    OffBranch,
}

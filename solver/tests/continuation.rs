//! Posture solving, continuation and sweeps on a closed-form model: a planar
//! two-link arm whose tip is held at (u, h) as u moves.

use solver::model::Constraints;
use solver::newton::{NewtonError, NewtonOptions};
use solver::posture::{Continuation, ContinuationError, State, posture_tangent, solve_posture};
use solver::sweep::{grid, sweep};

const L1: f64 = 1.0;
const L2: f64 = 0.8;
const H: f64 = 0.5;

struct TwoLink;

impl Constraints<2, 1, 2> for TwoLink {
    fn constraints(&self, q: &[f64; 2], u: &[f64; 1], c: &mut [f64; 2]) {
        let (a, b) = (q[0], q[0] + q[1]);
        *c = [L1 * a.cos() + L2 * b.cos() - u[0], L1 * a.sin() + L2 * b.sin() - H];
    }
    fn constraint_jacobian(&self, q: &[f64; 2], _u: &[f64; 1], j: &mut [[f64; 2]; 2]) {
        let (a, b) = (q[0], q[0] + q[1]);
        *j = [[-L1 * a.sin() - L2 * b.sin(), -L2 * b.sin()], [L1 * a.cos() + L2 * b.cos(), L2 * b.cos()]];
    }
    fn constraints_and_jacobian(&self, q: &[f64; 2], u: &[f64; 1], c: &mut [f64; 2], j: &mut [[f64; 2]; 2]) {
        self.constraints(q, u, c);
        self.constraint_jacobian(q, u, j);
    }
    fn constraint_convective(&self, _: &[f64; 2], _: &[f64; 2], _: &[f64; 1], _: &mut [f64; 2]) {
        unimplemented!("not used by posture solving")
    }
    fn constraint_input_jacobian(&self, _q: &[f64; 2], _u: &[f64; 1], c_u: &mut [[f64; 1]; 2]) {
        *c_u = [[-1.0], [0.0]];
    }
    fn constraint_bias(&self, _: &[f64; 2], _: &[f64; 2], _: &[f64; 1], _: &[f64; 1], _: &mut [f64; 2]) {
        unimplemented!("not used by posture solving")
    }
}

/// The elbow-up inverse kinematics of the two-link arm.
fn closed_form(u: f64) -> [f64; 2] {
    let d2 = u * u + H * H;
    let c2 = (d2 - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
    let q2 = -c2.acos();
    let q1 = H.atan2(u) - (L2 * q2.sin()).atan2(L1 + L2 * q2.cos());
    [q1, q2]
}

const FREE: [usize; 2] = [0, 1];

#[test]
fn the_posture_is_the_closed_form() {
    let mut q = [1.2, -1.0];
    let info = solve_posture(&TwoLink, &FREE, &mut q, &[1.0], &NewtonOptions::default()).unwrap();
    let want = closed_form(1.0);
    assert!((q[0] - want[0]).abs() < 1e-12 && (q[1] - want[1]).abs() < 1e-12, "{q:?} vs {want:?}");
    assert!(info.residual <= 1e-12);
}

#[test]
fn the_tangent_is_the_derivative_of_the_closed_form() {
    let q = closed_form(0.9);
    let t = posture_tangent(&TwoLink, &FREE, &q, &[0.9], 0, &NewtonOptions::default()).unwrap();
    let h = 1e-6;
    let (p, m) = (closed_form(0.9 + h), closed_form(0.9 - h));
    for k in 0..2 {
        assert!((t[k] - (p[k] - m[k]) / (2.0 * h)).abs() < 1e-8);
    }
}

/// Reach: √(u² + h²) ≤ L1 + L2, so u ≤ √(1.8² − 0.5²) ≈ 1.7292.
#[test]
fn past_the_reach_limit_is_unreachable_and_the_rest_is_solved_in_order() {
    let cont = Continuation::new(&TwoLink, FREE, 0);
    let start = State { q: closed_form(0.5), u: [0.5] };
    let values = grid(-1.0, 2.0, 0.05);
    let mut seen = Vec::new();
    let summary = sweep(&cont, &start, &values, |u, r| -> Result<(), ()> {
        match r {
            Ok(s) => {
                let want = closed_form(u);
                assert!((s.q[0] - want[0]).abs() < 1e-10 && (s.q[1] - want[1]).abs() < 1e-10, "u = {u}");
            }
            Err(e) => {
                assert!(u > 1.729, "unreachable only past the reach limit, not at {u}");
                assert!(matches!(e, ContinuationError::Unreachable { .. }), "{e}");
                assert_eq!(e.value(), u);
            }
        }
        seen.push(u);
        Ok(())
    })
    .unwrap();
    assert_eq!(seen, values, "every value once, ascending");
    let limit = (1.8f64 * 1.8 - H * H).sqrt();
    let (lo, hi) = summary.reached.unwrap();
    assert_eq!(lo, -1.0);
    assert!(hi <= limit && hi > limit - 0.05, "last solved {hi}, limit {limit}");
    assert_eq!(summary.solved + summary.unreachable, values.len());
}

/// A branch test that fails beyond u = 1.2 (the elbow straightening past
/// q2 = −0.6): the continuation reports a branch jump there, not a posture.
#[test]
fn leaving_the_branch_is_reported() {
    let test = |q: &[f64; 2]| q[1] < -1.0;
    let cont = Continuation::new(&TwoLink, FREE, 0).with_branch(&test);
    let mut state = State { q: closed_form(0.5), u: [0.5] };
    let err = cont.advance(&mut state, 1.6).unwrap_err();
    assert!(matches!(err, ContinuationError::BranchJump { value, .. } if value == 1.6), "{err}");
    // The state stays at the last posture that passed the test.
    assert!(state.q[1] < -1.0 && state.u[0] < 1.6);
}

#[test]
fn a_stretched_arm_loses_rank() {
    // Straight (q2 = 0) and asked to move along its own direction: the Jacobian is singular.
    let mut q = [0.0, 0.0];
    let err = solve_posture(&TwoLink, &FREE, &mut q, &[1.7], &NewtonOptions::default()).unwrap_err();
    assert!(matches!(err, NewtonError::Singular { iteration: 1, .. }), "{err}");
}

/// A fine sweep up and back down again: every posture, whether the predictor
/// hit it or Newton corrected it, has its residual within the tolerance
/// (evaluated here, independently of the solver) and is the closed form; and
/// the extrapolation through the last postures is good enough that most steps
/// need no correction. Coming back over the same values exercises the history
/// dropping a node at an input it meets again.
#[test]
fn a_fine_sweep_there_and_back_is_exact_and_mostly_needs_no_correction() {
    let cont = Continuation::new(&TwoLink, FREE, 0);
    let mut state = State { q: closed_form(0.5), u: [0.5] };
    let up = grid(0.5, 1.2, 0.001);
    let path: Vec<f64> = up.iter().chain(up.iter().rev().skip(1)).copied().collect();
    let mut iterations = 0;
    for &u in &path {
        iterations += cont.advance(&mut state, u).unwrap().iterations;
        let mut c = [0.0; 2];
        TwoLink.constraints(&state.q, &state.u, &mut c);
        assert!(c.iter().all(|v| v.abs() <= 1e-12), "u = {u}: residual {c:?}");
        let want = closed_form(u);
        assert!((state.q[0] - want[0]).abs() < 1e-11 && (state.q[1] - want[1]).abs() < 1e-11, "u = {u}: {:?} vs {want:?}", state.q);
    }
    let per_step = iterations as f64 / path.len() as f64;
    assert!(per_step < 0.1, "{per_step} Newton corrections per step");
}

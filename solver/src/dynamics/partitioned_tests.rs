//! The partitioned method on the Cartesian pendulum of `tests`: against the
//! index-1 solve at one state, the exact period, the order of RK4 against a
//! Dopri5 reference, and its failures.

use super::tests::{G, L, MASS, Pendulum, exact_period, period, start};
use super::*;
use std::ops::ControlFlow;

/// x is the pendulum's independent coordinate, y (below the pivot, y < 0) the dependent one.
const X: Independent = Independent::Given(&[0]);

fn partitioned(h: f64) -> Integrator {
    Integrator::PartitionedRk4 { h, independent: X }
}

/// At a state off the circle, the solve puts y back on it with x kept, makes
/// ż tangent, and gives the z̈ and λ of the index-1 saddle-point solve
/// (`accelerations`) at that state: two routes to the same numbers, to
/// rounding (1e-13 of the largest, the 2 × 2 and 1 × 1 solves being well
/// conditioned), and the rod tension of the closed form.
#[test]
fn the_reduced_equation_gives_the_index_1_motion() {
    let sys = Pendulum { damping: 0.3 };
    for (independent, x, xd) in [(X, 0.4, 1.1), (Independent::Pivoted, -0.55, -0.7), (X, 0.0, 2.0)] {
        let z = [x, -(L * L - x * x).sqrt() + 1e-4];
        let s = partitioned_motion(&sys, 0.0, &z, &[xd, 5.0], independent, 1e-13, 8).unwrap();
        assert!((s.z[0] * s.z[0] + s.z[1] * s.z[1] - L * L).abs() < 2e-13, "{s:?}");
        assert!((s.z[0] * s.zd[0] + s.z[1] * s.zd[1]).abs() < 1e-13, "tangent {s:?}");
        let mut terms = Terms::default();
        sys.terms(0.0, &s.z, &s.zd, &mut terms);
        let want = accelerations(0.0, &terms).unwrap();
        let scale = want.zdd.iter().chain(&want.lambda).fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in s.motion.zdd.iter().chain(&s.motion.lambda).zip(want.zdd.iter().chain(&want.lambda)) {
            assert!((a - b).abs() <= 1e-13 * scale, "{s:?} against {want:?}");
        }
        // The rod pulls with m (v²/L + g cos φ) along the rod; λ Φ_zᵀ is minus that force, and Φ_z = z.
        let v2 = s.zd[0] * s.zd[0] + s.zd[1] * s.zd[1];
        let tension = MASS * (v2 / L - G * s.z[1] / L);
        assert!((L * s.motion.lambda[0] - tension).abs() < 1e-12 * tension, "{} vs {tension}", L * s.motion.lambda[0]);
        if independent == Independent::Pivoted {
            // Full pivoting takes the larger entry of Φ_z = (x, y) as the dependent coordinate.
            assert_eq!(s.dependent, [if z[0].abs() > z[1].abs() { 0 } else { 1 }]);
        }
    }
}

/// The period of a swing of 1.2 rad to 1e-9 of the exact one (measured
/// 2.9e-11, which includes the linear interpolation of the crossings), the
/// constraint held at every step to the Newton tolerance without projection,
/// the energy to 1e-10 of the largest kinetic energy (measured 9.4e-12).
#[test]
fn partitioned_period_energy_and_constraint() {
    let theta0 = 1.2;
    let (t, report) = period(partitioned(1e-3), theta0, 10.0);
    let want = exact_period(theta0);
    assert!((t - want).abs() < 1e-9 * want, "period {t} vs {want}");
    assert!(report.max_residual <= 1e-12, "{report:?}");
    assert!(report.relative_energy_error() < 1e-10, "{report:?}");
    assert_eq!(report.steps, 10_000);
    // Five solves a step (three stages and the new state; the start once), each one combined evaluation.
    assert_eq!(report.evaluations, 4 * 10_000 + 1, "{report:?}");
    assert!(report.constraint_evaluations >= report.evaluations, "{report:?}");
}

/// The state after 1 s against Dopri5 at rtol 1e-13 (the index-1 ODE with
/// projection, another formulation): the error falls as h⁴, a halving of the
/// step dividing it by 16 (between 12 and 20 allowed: the ratios measured
/// are 14.2 and 15.2, errors 1.7e-7, 1.2e-8 and 7.8e-10 at h = 20, 10 and
/// 5 ms), so both methods converge to the same solution.
#[test]
fn partitioned_rk4_is_fourth_order_towards_the_index_1_solution() {
    let sys = Pendulum { damping: 0.2 };
    let end = |integrator: Integrator| {
        let (mut z, mut zd) = start(1.0);
        simulate(&sys, 0.0, 1.0, &mut z, &mut zd, &RunOptions::new(integrator).without_energy(), |_| ControlFlow::Continue(())).unwrap();
        z[0]
    };
    let reference = end(Integrator::Dopri5 { rtol: 1e-13, atol: 1e-15, h_max: 1e-3 });
    let errors: Vec<f64> = [2e-2, 1e-2, 5e-3].iter().map(|&h| (end(partitioned(h)) - reference).abs()).collect();
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((12.0..20.0).contains(&ratio), "errors {errors:?}: ratio {ratio}");
    }
    assert!(errors[2] < 2e-9, "{errors:?}");
}

#[test]
fn bad_partitions_are_refused() {
    let sys = Pendulum { damping: 0.0 };
    let (z, zd) = start(0.5);
    for list in [&[0usize, 1][..], &[2][..], &[][..]] {
        let opts = RunOptions::new(Integrator::PartitionedRk4 { h: 1e-3, independent: Independent::Given(list) });
        let err = Stepper::new(&sys, 0.0, z, zd, &opts).err().unwrap();
        assert!(matches!(err, DynamicsError::Options(_)), "{list:?}: {err}");
    }
}

/// With y independent, x is dependent and its block Φ_x = x vanishes at the
/// bottom of the swing, where y reaches −L and RK4 steps past it to where
/// no x solves the constraint: an error at that time, not a number (the
/// Newton solve's, at t = 0.63 s, measured).
#[test]
fn a_dependent_block_that_loses_rank_is_an_error_at_its_time() {
    let sys = Pendulum { damping: 0.0 };
    let (mut z, mut zd) = start(0.8);
    let opts = RunOptions::new(Integrator::PartitionedRk4 { h: 1e-3, independent: Independent::Given(&[1]) });
    let err = simulate(&sys, 0.0, 2.0, &mut z, &mut zd, &opts, |_| ControlFlow::Continue(())).unwrap_err();
    assert!(
        matches!(
            err,
            DynamicsError::DependentSingular { .. } | DynamicsError::DependentNotConverged { .. } | DynamicsError::NonFinite { .. }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("at t = "), "{err}");
}

/// Two pendulums side by side (lengths L and 1.5 L), z = (x₁, x₂, y₁, y₂):
/// Φ_u for u = (y₁, y₂) is diagonal, two 1 × 1 blocks, when the pattern is
/// known; with `pattern` false the system hides it and Φ_u is one dense block.
struct Pair {
    pattern: bool,
}

impl Dae<4, 2> for Pair {
    fn terms(&self, _t: f64, z: &[f64; 4], zd: &[f64; 4], out: &mut Terms<4, 2>) {
        let l2 = 1.5 * L;
        out.mass = std::array::from_fn(|i| std::array::from_fn(|j| if i == j { MASS } else { 0.0 }));
        out.force = [-0.1 * zd[0], -0.2 * zd[1], -MASS * G - 0.1 * zd[2], -MASS * G - 0.2 * zd[3]];
        out.phi = [0.5 * (z[0] * z[0] + z[2] * z[2] - L * L), 0.5 * (z[1] * z[1] + z[3] * z[3] - l2 * l2)];
        out.jac = [[z[0], 0.0, z[2], 0.0], [0.0, z[1], 0.0, z[3]]];
        out.phi_t = [0.0; 2];
        out.gamma = [-(zd[0] * zd[0] + zd[2] * zd[2]), -(zd[1] * zd[1] + zd[3] * zd[3])];
    }

    fn jacobian_pattern(&self) -> Option<[[bool; 4]; 2]> {
        self.pattern.then_some([[true, false, true, false], [false, true, false, true]])
    }
}

/// The dependent block split by the system's pattern gives the trajectory
/// and λ of the dense factorisation to the bit (the same pivots; the zeros
/// outside the blocks only add exact zeros), and the split is one block per
/// pendulum, as the arm's is one per hand.
#[test]
fn a_block_diagonal_dependent_block_factorises_block_by_block() {
    let z0 = [L * 0.9f64.sin(), 1.5 * L * 0.4f64.sin(), -L * 0.9f64.cos(), -1.5 * L * 0.4f64.cos()];
    let independent = Independent::Given(&[0, 1]);
    let run = |pattern: bool| {
        let (mut z, mut zd) = (z0, [0.0, 0.3, 0.0, 0.0]);
        let opts = RunOptions::new(Integrator::PartitionedRk4 { h: 1e-3, independent }).without_energy();
        let mut log = Vec::new();
        simulate(&Pair { pattern }, 0.0, 2.0, &mut z, &mut zd, &opts, |s| {
            log.push((*s.z, s.motion.lambda));
            ControlFlow::Continue(())
        })
        .unwrap();
        log
    };
    let mut scratch = partitioned::Scratch::default();
    Pair { pattern: true }.constraints(0.0, &z0, &mut scratch.cons);
    let p = partitioned::Partition::new(independent, &scratch.cons.jac, Pair { pattern: true }.jacobian_pattern()).unwrap();
    assert_eq!(p.blocks.sizes(), vec![1, 1]);
    let dense = partitioned::Partition::new(independent, &scratch.cons.jac, None).unwrap();
    assert_eq!(dense.blocks.sizes(), vec![2]);
    let (blocked, whole) = (run(true), run(false));
    assert_eq!(blocked.len(), 2001);
    assert_eq!(blocked, whole);
}

/// The pendulum with a NaN in one column of Φ_z.
struct NanColumn(usize);

impl Dae<2, 1> for NanColumn {
    fn terms(&self, t: f64, z: &[f64; 2], zd: &[f64; 2], out: &mut Terms<2, 1>) {
        Pendulum { damping: 0.0 }.terms(t, z, zd, out);
        out.jac[0][self.0] = f64::NAN;
    }
}

/// A NaN in Φ_z is an error, never a number: in the dependent column it
/// makes the pivot not finite, in the independent one V and so ż.
#[test]
fn a_nan_in_the_constraint_jacobian_is_an_error() {
    let (z, _) = start(0.5);
    let err = partitioned_motion(&NanColumn(1), 0.0, &z, &[0.3, 0.0], X, 1e-12, 8).unwrap_err();
    assert!(matches!(err, DynamicsError::DependentSingular { .. }), "{err}");
    let err = partitioned_motion(&NanColumn(0), 0.0, &z, &[0.3, 0.0], X, 1e-12, 8).unwrap_err();
    assert!(matches!(err, DynamicsError::NonFinite { .. }), "{err}");
}

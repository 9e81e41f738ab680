//! The partitioned Adams methods on the Cartesian pendulum of `tests`: the
//! order of their error and of their error estimate against a Dopri5
//! reference, the solves a step, the period and energy, the restart, the
//! options.

use super::tests::{Pendulum, exact_period, period, start};
use super::*;
use std::ops::ControlFlow;

/// x is the pendulum's independent coordinate, as in `partitioned_tests`.
const X: Independent = Independent::Given(&[0]);

fn adams(h: f64, order: usize, corrector: bool) -> Integrator {
    Integrator::PartitionedAdams { h, order, corrector, independent: X }
}

/// x after 1 s of the damped pendulum from 1 rad, and the run's report.
fn end(integrator: Integrator) -> (f64, RunReport) {
    let sys = Pendulum { damping: 0.2 };
    let (mut z, mut zd) = start(1.0);
    let opts = RunOptions::new(integrator).without_energy();
    let report = simulate(&sys, 0.0, 1.0, &mut z, &mut zd, &opts, |_| ControlFlow::Continue(())).unwrap();
    (z[0], report)
}

/// Against Dopri5 at rtol 1e-14 (the index-1 ODE with projection, another
/// formulation): halving the step divides the error by 2^k (orders 1, 3, 5,
/// where the error stays above the reference's and Newton's 1e-13; measured
/// 2.0, 7.8 and 32.5 for PECE, 2.0, 8.0 and 30.8 for PE from 5 to 2.5 ms),
/// and the largest local-error estimate by 2^{k+1} (every order; measured
/// within 7 % from 10 to 5 ms, before the finest steps reach the rounding),
/// which checks the weights and both estimates against their theory.
#[test]
fn each_order_converges_as_h_to_the_k_and_its_estimate_as_h_to_the_k_plus_1() {
    let reference = end(Integrator::Dopri5 { rtol: 1e-14, atol: 1e-16, h_max: 5e-4 }).0;
    for corrector in [true, false] {
        for k in 1..=MAX_ADAMS_ORDER {
            let [coarse, fine, finer] = [1e-2, 5e-3, 2.5e-3].map(|h| end(adams(h, k, corrector)));
            let want = 2f64.powi(k as i32);
            if k % 2 == 1 && k <= 5 {
                let ratio = (fine.0 - reference).abs() / (finer.0 - reference).abs();
                assert!((0.75 * want..1.25 * want).contains(&ratio), "PECE {corrector}, order {k}: error ratio {ratio}");
            }
            // PE at order 8 is not yet in its asymptotic range at 10 ms (near its stability limit).
            if corrector || k < 8 {
                let ratio = coarse.1.max_local_error / fine.1.max_local_error;
                assert!((0.9 * 2.0 * want..1.1 * 2.0 * want).contains(&ratio), "PECE {corrector}, order {k}: estimate ratio {ratio}");
            }
        }
    }
    // The high orders reach the reference: 2.7e-13 … 5.2e-13 at 5 ms (RK4: 7.8e-10).
    for k in 6..=8 {
        let error = (end(adams(5e-3, k, true)).0 - reference).abs();
        assert!(error < 1e-12, "order {k}: {error}");
    }
}

/// Two solves a step with the corrector, one without, after the order − 1
/// starting steps of four RK4 substeps of four solves; the start once.
#[test]
fn the_solves_a_step() {
    for (corrector, per_step) in [(true, 2), (false, 1)] {
        for k in [1, 4, 8] {
            let (_, report) = end(adams(1e-3, k, corrector));
            assert_eq!(report.steps, 1000);
            let start = (k - 1) * 4 * 4;
            assert_eq!(report.evaluations, 1 + start + (1000 - (k - 1)) * per_step, "order {k}: {report:?}");
        }
    }
}

/// The period of a swing of 1.2 rad to 1e-9 of the exact one and the energy
/// to 1e-10 of the largest kinetic energy, as partitioned RK4 does, with PE
/// at order 8 and PECE at order 6, at 1 ms; no projection: the constraint
/// held to the Newton tolerance.
#[test]
fn adams_period_energy_and_constraint() {
    let theta0 = 1.2;
    let want = exact_period(theta0);
    for (order, corrector) in [(8, false), (6, true)] {
        let (t, report) = period(adams(1e-3, order, corrector), theta0, 10.0);
        assert!((t - want).abs() < 1e-9 * want, "order {order}: period {t} vs {want}");
        assert!(report.max_residual <= 1e-12, "{report:?}");
        assert!(report.relative_energy_error() < 1e-10, "{report:?}");
        assert!(report.max_local_error > 0.0 && report.max_local_error < 1e-10, "{report:?}");
    }
}

/// A restart before every step makes every step a starting step: four RK4
/// substeps of h/4, which is partitioned RK4 at h/4 (to rounding: the
/// substeps' times are s.t + i h/4, not t0 + n h/4, a few ulp apart).
#[test]
fn a_restart_before_every_step_is_rk4_at_a_quarter_step() {
    let sys = Pendulum { damping: 0.2 };
    let (z0, zd0) = start(1.0);
    let opts = RunOptions::new(adams(4e-3, 5, false)).without_energy();
    let mut stepper = Stepper::new(&sys, 0.0, z0, zd0, &opts).unwrap();
    let quarter = RunOptions::new(Integrator::PartitionedRk4 { h: 1e-3, independent: X }).without_energy();
    let mut rk4 = Stepper::new(&sys, 0.0, z0, zd0, &quarter).unwrap();
    for _ in 0..100 {
        stepper.restart();
        stepper.step().unwrap();
        for _ in 0..4 {
            rk4.step().unwrap();
        }
        let (a, b) = (stepper.sample(), rk4.sample());
        for (x, y) in a.z.iter().chain(a.zd).zip(b.z.iter().chain(b.zd)) {
            assert!((x - y).abs() < 1e-14, "at t = {}: {:?} vs {:?}", a.t, a.z, b.z);
        }
    }
    assert_eq!(stepper.report().evaluations, 1 + 100 * 16);
    assert_eq!(stepper.report().max_local_error, 0.0);
}

#[test]
fn an_order_out_of_range_is_refused() {
    let (z, zd) = start(0.5);
    for order in [0, MAX_ADAMS_ORDER + 1] {
        let err = Stepper::new(&Pendulum { damping: 0.0 }, 0.0, z, zd, &RunOptions::new(adams(1e-3, order, true))).err().unwrap();
        assert!(matches!(err, DynamicsError::Options(m) if m.contains("order")), "{order}: {err}");
    }
}

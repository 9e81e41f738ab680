//! The DAE solver on generated reference models: closed forms, energy,
//! constraint drift and the linearisation (spec §6).

use std::ops::ControlFlow;

use solver::dynamics::{Integrator, RunOptions, simulate};
use solver::linearize::linearize;
use solver::model::{Constraints, MassProperties, Potential};
use solver::multibody::{Dof, Multibody, NoLoads};
use solver::newton::NewtonOptions;
use solver::posture::solve_posture;
use tests::models::four_bar::q::{Q1, Q2, Q3};
use tests::models::{four_bar, pendulum};

/// The complete elliptic integral of the first kind, by the arithmetic–geometric mean.
fn ellip_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Upward zero crossings of a sampled signal, linearly interpolated.
fn crossings(samples: &[(f64, f64)]) -> Vec<f64> {
    samples
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (-w[0].1) / (w[1].1 - w[0].1))
        .collect()
}

/// The generated pendulum (with rotational inertia) against its exact period
/// 4 √(I/(m g l)) K(sin(φ₀/2)), I = m l² + I_yy, and its energy.
#[test]
fn generated_pendulum_period_and_energy() {
    let p = pendulum::Model::default();
    let sys = Multibody::new(&p, [Dof::Coordinate(pendulum::q::PHI)], [0.0], [], [], NoLoads).unwrap();
    let phi0 = 1.0;
    let (mut z, mut zd) = ([phi0], [0.0]);
    let mut samples = Vec::new();
    let opts = RunOptions::new(Integrator::Rk4 { h: 1e-3 });
    let report = simulate(&sys, 0.0, 10.0, &mut z, &mut zd, &opts, |s| {
        samples.push((s.t, s.z[0]));
        ControlFlow::Continue(())
    })
    .unwrap();
    let c = crossings(&samples);
    let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let inertia = p.m * p.l * p.l + p.i_yy;
    let want = 4.0 * (inertia / (p.m * p.g * p.l)).sqrt() * ellip_k((phi0 / 2.0).sin());
    assert!((period - want).abs() < 1e-8 * want, "period {period} vs {want}");
    assert!(report.relative_energy_error() < 1e-6, "{report:?}");
}

/// A closed configuration of the four-bar near crank angle q1.
fn four_bar_closed(p: &four_bar::Model, q1: f64) -> [f64; 3] {
    let mut q = [0.0; 3];
    (q[Q1], q[Q2], q[Q3]) = (q1, 1.2, 1.9);
    solve_posture(p, &[Q2, Q3], &mut q, &[], &NewtonOptions::default()).unwrap();
    q
}

fn four_bar_system(p: &four_bar::Model) -> Multibody<'_, four_bar::Model, NoLoads, 3, 0, 9, 2, 3> {
    // The state is q itself: z[Q1] is q1, and so on.
    Multibody::new(p, [Dof::Coordinate(Q1), Dof::Coordinate(Q2), Dof::Coordinate(Q3)], [0.0; 3], [], [], NoLoads).unwrap()
}

/// The closed-loop four-bar swinging under gravity for 10 s: energy conserved
/// to 1e-6 of the kinetic energy exchanged, the loop closed to 1e-12, with
/// every integrator.
#[test]
fn four_bar_conserves_energy_and_stays_closed() {
    let p = four_bar::Model::default();
    let sys = four_bar_system(&p);
    for integrator in [
        Integrator::Rk4 { h: 1e-3 },
        Integrator::ImplicitMidpoint { h: 1e-3 },
        Integrator::Dopri5 { rtol: 1e-11, atol: 1e-13, h_max: 0.01 },
    ] {
        let (mut z, mut zd) = (four_bar_closed(&p, 0.3), [0.0; 3]);
        let mut worst = 0.0f64;
        let report = simulate(&sys, 0.0, 10.0, &mut z, &mut zd, &RunOptions::new(integrator), |s| {
            let mut c = [0.0; 2];
            p.constraints(s.z, &[], &mut c);
            worst = worst.max(c[0].abs().max(c[1].abs()));
            ControlFlow::Continue(())
        })
        .unwrap();
        if let Integrator::ImplicitMidpoint { h } = integrator {
            // Second order: 2e-5 at 1 ms on this fast swing; the error falls as h².
            let (mut z2, mut zd2) = (four_bar_closed(&p, 0.3), [0.0; 3]);
            let half = simulate(&sys, 0.0, 10.0, &mut z2, &mut zd2, &RunOptions::new(Integrator::ImplicitMidpoint { h: h / 2.0 }), |_| {
                ControlFlow::Continue(())
            })
            .unwrap();
            let ratio = report.relative_energy_error() / half.relative_energy_error();
            assert!((3.5..4.5).contains(&ratio), "energy error ratio {ratio} for h and h/2: {report:?}");
            assert!(report.relative_energy_error() < 1e-4, "{report:?}");
        } else {
            assert!(report.relative_energy_error() < 1e-6, "{integrator:?}: {report:?}");
        }
        assert!(report.max_kinetic > 0.1, "it swings: {report:?}");
        assert!(worst <= 1e-12 && report.max_residual <= 1e-12, "{integrator:?}: |C| up to {worst}");
    }
}

/// The four-bar's small oscillation about its equilibrium: the linearised
/// frequency against the simulated period, and the linearised stiffness
/// against −dF/dη from postures solved either side (a second formulation).
#[test]
fn four_bar_linearisation_matches_the_simulation_and_the_path() {
    let p = four_bar::Model::default();
    let sys = four_bar_system(&p);
    // The equilibrium: the crank angle where the reduced gravity force vanishes (bisection).
    let reduced_force = |q1: f64| -> f64 {
        let q = four_bar_closed(&p, q1);
        let r = linearize(&sys, 0.0, &q, 0, 1e-6).unwrap();
        let mut g = [0.0; 3];
        p.generalized_gravity(&q, &mut g);
        r.mode.iter().zip(&g).map(|(v, f)| v * f).sum()
    };
    let (mut lo, mut hi) = (-1.5, 1.5);
    assert!(reduced_force(lo).signum() != reduced_force(hi).signum());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if reduced_force(mid).signum() == reduced_force(lo).signum() { lo = mid } else { hi = mid }
    }
    let q_eq = four_bar_closed(&p, 0.5 * (lo + hi));
    let r = linearize(&sys, 0.0, &q_eq, Q1, 1e-6).unwrap();
    assert!(r.residual_acceleration < 1e-9, "{r:?}");
    assert!(r.stiffness > 0.0, "a stable equilibrium: {r:?}");
    // Second formulation: c = −dF/dη with F(η) = v(η)ᵀ Q_g along the closed loop.
    let h = 1e-4;
    let c_path = -(reduced_force(q_eq[Q1] + h) - reduced_force(q_eq[Q1] - h)) / (2.0 * h);
    assert!((r.stiffness - c_path).abs() < 1e-6 * r.stiffness, "{} vs {c_path}", r.stiffness);
    // Third, from the generated kernels directly: J = vᵀ M̄ v and
    // c = −vᵀ K_g v + λ₀ᵀ (∂(C_q v)/∂q) v, with λ₀ the loop's load at rest
    // (C_qᵀ λ₀ = Q_g, solved here by the normal equations).
    let (mut m, mut kg, mut cq, mut g, mut conv) = ([[0.0; 3]; 3], [[0.0; 3]; 3], [[0.0; 3]; 2], [0.0; 3], [0.0; 2]);
    p.mass_matrix(&q_eq, &mut m);
    p.gravity_stiffness(&q_eq, &mut kg);
    p.constraint_jacobian(&q_eq, &[], &mut cq);
    p.generalized_gravity(&q_eq, &mut g);
    p.constraint_convective(&q_eq, &r.mode, &[], &mut conv);
    let a = nalgebra::Matrix2x3::from_fn(|i, j| cq[i][j]);
    let lambda = (a * a.transpose()).lu().solve(&(a * nalgebra::Vector3::from(g))).unwrap();
    let quad = |a: &[[f64; 3]; 3]| -> f64 { (0..3).map(|i| (0..3).map(|j| r.mode[i] * a[i][j] * r.mode[j]).sum::<f64>()).sum() };
    let c_kernels = -quad(&kg) + lambda[0] * conv[0] + lambda[1] * conv[1];
    assert!((r.inertia - quad(&m)).abs() < 1e-12 * r.inertia);
    assert!((r.stiffness - c_kernels).abs() < 1e-7 * r.stiffness, "{} vs {c_kernels}", r.stiffness);
    // The simulated small oscillation.
    let amplitude = 1e-3;
    let (mut z, mut zd) = (four_bar_closed(&p, q_eq[Q1] + amplitude), [0.0; 3]);
    let mut samples = Vec::new();
    simulate(&sys, 0.0, 10.0, &mut z, &mut zd, &RunOptions::new(Integrator::Rk4 { h: 1e-3 }), |s| {
        samples.push((s.t, s.z[Q1] - q_eq[Q1]));
        ControlFlow::Continue(())
    })
    .unwrap();
    let c = crossings(&samples);
    let period = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let f_sim = 1.0 / period;
    // The frequency shifts by O(amplitude²) from the linear one.
    assert!((f_sim - r.natural_frequency_hz()).abs() < 1e-5 * f_sim, "{f_sim} Hz vs {} Hz", r.natural_frequency_hz());
}

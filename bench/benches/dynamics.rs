//! The constrained dynamics of the driver arm on the rig (spec §6).
//!
//! - `dynamics/terms`: the system's terms at one state (the combined kernel,
//!   the impedance and the assembly of M, f, Φ_z, γ for the 7 coordinates).
//! - `dynamics/accelerations`: the index-1 solve for z̈ and λ from those terms
//!   (Cholesky of M, W = L⁻¹ Φ_zᵀ, the 6 × 6 Schur complement).
//! - `dynamics/evaluate`, `dynamics/constraints`: one call of the combined
//!   kernel (`Combined::evaluate`) and of the constraint-only kernel
//!   (`Constraints::constraints_and_jacobians`) at the rig's state, the units
//!   a step's cost is counted in.
//! - `dynamics/step-rk4`, `dynamics/step-midpoint`: one 1 ms step of the rig
//!   (RK4 or implicit midpoint) with its projection and the evaluation of the
//!   new state, within a run from the equilibrium at SWA 30° under the
//!   thesis's sweep (a `Stepper`).
//! - `dynamics/step-partitioned`: the same step by RK4 in the wheel angle
//!   alone (`Integrator::PartitionedRk4`), the arm solved onto the hands at
//!   every stage and at the new state.
//! - `dynamics/step-adams8`, `dynamics/step-ab8`: the same by the Adams
//!   methods of order 8 (`Integrator::PartitionedAdams`): Adams–Bashforth–Moulton
//!   (PECE, two solves a step) and Adams–Bashforth (PE, one).
//! - `rig/20s-1kHz-rk4`, `rig/20s-1kHz-midpoint`, `rig/20s-1kHz-partitioned`,
//!   `rig/20s-1kHz-adams8`, `rig/20s-1kHz-ab8`: the rig run of the thesis's sweep, 20 s of
//!   the 0.1–20 Hz sweep at 1 N·m sampled every 1 ms (20 000 steps), one core.
//! - `linearize`: J_arm, b_arm, c_arm at one posture (posture already solved).

use std::hint::black_box;
use std::ops::ControlFlow;

use arm_dynamics::experiments::rig::{self, Excitation, Rig, WHEEL};
use arm_dynamics::model::generated::{NC, NQ, NU};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use criterion::{Criterion, criterion_group, criterion_main};
use solver::dynamics::{Dae, Integrator, RunOptions, Stepper, Terms, accelerations, simulate};
use solver::linearize::linearize;
use solver::model::{Combined, Constraints, KernelData};

fn bench(c: &mut Criterion) {
    let arm = Arm::new(Params::default());
    let rig = Rig { swa_deg: 30.0, ..Rig::default() };
    let (sys, z0) = rig.system(&arm, Excitation::THESIS).expect("the default rig");
    let zd = [0.05, -0.02, 0.03, 0.01, -0.04, 0.02, 0.1];

    let mut g = c.benchmark_group("dynamics");
    let cfg = sys.configuration(0.1, &z0, &zd);
    let mut data = KernelData::default();
    g.bench_function("evaluate", |b| {
        b.iter(|| {
            arm.model.evaluate(black_box(&cfg.q), black_box(&cfg.qd), black_box(&cfg.u), black_box(&cfg.ud), &mut data);
            black_box(&data);
        })
    });
    let (mut cc, mut cq, mut cu) = ([0.0; NC], [[0.0; NQ]; NC], [[0.0; NU]; NC]);
    g.bench_function("constraints", |b| {
        b.iter(|| {
            arm.model.constraints_and_jacobians(black_box(&cfg.q), black_box(&cfg.u), &mut cc, &mut cq, &mut cu);
            black_box((&cc, &cq, &cu));
        })
    });
    let mut terms = Terms::default();
    g.bench_function("terms", |b| {
        b.iter(|| {
            sys.terms(black_box(0.1), black_box(&z0), black_box(&zd), &mut terms);
            black_box(&terms);
        })
    });
    sys.terms(0.1, &z0, &zd, &mut terms);
    g.bench_function("accelerations", |b| b.iter(|| black_box(accelerations(0.1, black_box(&terms)).expect("regular"))));
    for (name, integrator) in [
        ("step-rk4", Integrator::Rk4 { h: 1e-3 }),
        ("step-midpoint", Integrator::ImplicitMidpoint { h: 1e-3 }),
        ("step-partitioned", rig::partitioned(1e-3)),
        ("step-adams8", rig::adams(1e-3, 8, true)),
        ("step-ab8", rig::adams(1e-3, 8, false)),
    ] {
        // Steps of a running simulation under the sweep (the implicit method's
        // Jacobian, computed at its first step, is kept); restarted every 20 s.
        let opts = RunOptions::new(integrator).without_energy();
        let mut stepper = Stepper::new(&sys, 0.0, z0, [0.0; 7], &opts).expect("the start");
        g.bench_function(name, |b| {
            b.iter(|| {
                if stepper.t() >= 20.0 {
                    stepper = Stepper::new(&sys, 0.0, z0, [0.0; 7], &opts).expect("the start");
                }
                stepper.step().expect("a step");
                black_box(stepper.sample().z[WHEEL])
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("rig");
    g.sample_size(20);
    for (name, integrator) in [
        ("20s-1kHz-rk4", Integrator::Rk4 { h: 1e-3 }),
        ("20s-1kHz-midpoint", Integrator::ImplicitMidpoint { h: 1e-3 }),
        ("20s-1kHz-partitioned", rig::partitioned(1e-3)),
        ("20s-1kHz-adams8", rig::adams(1e-3, 8, true)),
        ("20s-1kHz-ab8", rig::adams(1e-3, 8, false)),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let (mut z, mut zd) = (z0, [0.0; 7]);
                let mut sum = 0.0;
                simulate(&sys, 0.0, 20.0, &mut z, &mut zd, &RunOptions::new(integrator).without_energy(), |s| {
                    sum += s.z[WHEEL];
                    ControlFlow::Continue(())
                })
                .expect("the rig run");
                black_box(sum)
            })
        });
    }
    g.finish();

    let (free, z_free) = rig.system(&arm, Excitation::None).expect("the default rig");
    c.bench_function("linearize", |b| b.iter(|| black_box(linearize(&free, 0.0, black_box(&z_free), WHEEL, 1e-6).expect("regular"))));
}

criterion_group!(benches, bench);
criterion_main!(benches);

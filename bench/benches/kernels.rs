//! The generated driver-arm kernels against the hand-written nalgebra reference.
//!
//! One group `kernels/<name>` per kernel, each with a `generated` function
//! (the free function of `arm_dynamics::model::generated`) and a `nalgebra` function
//! ([`bench::NalgebraArm`] computing the same quantity). Every iteration
//! evaluates one of 1024 seeded states, cycled through; the inputs and the
//! outputs go through `black_box`, the parameters too (so nothing that
//! depends only on them is hoisted out of the loop), and the output buffers
//! are allocated before the timed loop.

use std::f64::consts::FRAC_PI_3;
use std::hint::black_box;

use arm_dynamics::model::generated as arm;
use bench::{C6, Cq, Mbar, NalgebraArm, Q, T, X};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::Rng;
use solver::model::KernelData;

/// States per run (a power of two: the index wraps with a mask).
const STATES: usize = 1024;

/// One input state, in the generated kernels' arrays and in nalgebra vectors.
struct State {
    q: [f64; 8],
    qd: [f64; 8],
    u: [f64; 1],
    ud: [f64; 1],
    nq: Q,
    nqd: Q,
}

fn states() -> Vec<State> {
    let mut rng = model_check::check::rng(0xbe4c);
    model_check::check::states::<8>(0x5eed, STATES)
        .into_iter()
        .map(|(q, qd)| State {
            q,
            qd,
            u: [rng.random_range(-FRAC_PI_3..FRAC_PI_3)],
            ud: [rng.random_range(-1.0..1.0)],
            nq: Q::from(q),
            nqd: Q::from(qd),
        })
        .collect()
}

/// The two functions of one group; `generated` and `nalgebra` evaluate state `s`
/// into buffers they own.
fn pair(c: &mut Criterion, name: &str, states: &[State], mut generated: impl FnMut(&State), mut nalgebra: impl FnMut(&State)) {
    let mut group = c.benchmark_group(format!("kernels/{name}"));
    group.bench_function("generated", |b| {
        let mut i = 0;
        b.iter(|| {
            generated(black_box(&states[i]));
            i = (i + 1) & (STATES - 1);
        });
    });
    group.bench_function("nalgebra", |b| {
        let mut i = 0;
        b.iter(|| {
            nalgebra(black_box(&states[i]));
            i = (i + 1) & (STATES - 1);
        });
    });
    group.finish();
}

fn kernels(c: &mut Criterion) {
    let p = tests::worked::arm_params();
    let reference = NalgebraArm::new(&p);
    let s = states();
    let (p, r) = (&p, &reference);

    let (mut x, mut nx) = ([0.0; 15], X::zeros());
    pair(
        c,
        "com_positions",
        &s,
        |s| {
            arm::com_positions(black_box(p), &s.q, &mut x);
            black_box(&mut x);
        },
        |s| {
            nx = black_box(r).com_positions(&s.nq);
            black_box(&mut nx);
        },
    );

    let (mut t, mut nt) = ([[0.0; 8]; 15], T::zeros());
    pair(
        c,
        "com_jacobian",
        &s,
        |s| {
            arm::com_jacobian(black_box(p), &s.q, &mut t);
            black_box(&mut t);
        },
        |s| {
            nt = black_box(r).com_jacobian(&s.nq);
            black_box(&mut nt);
        },
    );

    let (mut g, mut ng) = ([0.0; 15], X::zeros());
    pair(
        c,
        "com_convective",
        &s,
        |s| {
            arm::com_convective(black_box(p), &s.q, &s.qd, &mut g);
            black_box(&mut g);
        },
        |s| {
            ng = black_box(r).com_convective(&s.nq, &s.nqd);
            black_box(&mut ng);
        },
    );

    let (mut cc, mut c_q, mut ncc) = ([0.0; 6], [[0.0; 8]; 6], (C6::zeros(), Cq::zeros()));
    pair(
        c,
        "constraints_and_jacobian",
        &s,
        |s| {
            arm::constraints_and_jacobian(black_box(p), &s.q, &s.u, &mut cc, &mut c_q);
            black_box((&mut cc, &mut c_q));
        },
        |s| {
            ncc = black_box(r).constraints_and_jacobian(&s.nq, s.u[arm::u::THETA]);
            black_box(&mut ncc);
        },
    );

    let (mut conv, mut nconv) = ([0.0; 6], C6::zeros());
    pair(
        c,
        "constraint_convective",
        &s,
        |s| {
            arm::constraint_convective(black_box(p), &s.q, &s.qd, &s.u, &mut conv);
            black_box(&mut conv);
        },
        |s| {
            nconv = black_box(r).constraint_convective(&s.nq, &s.nqd);
            black_box(&mut nconv);
        },
    );

    let (mut m, mut nm) = ([[0.0; 8]; 8], Mbar::zeros());
    pair(
        c,
        "mass_matrix",
        &s,
        |s| {
            arm::mass_matrix(black_box(p), &s.q, &mut m);
            black_box(&mut m);
        },
        |s| {
            nm = black_box(r).mass_matrix(&s.nq);
            black_box(&mut nm);
        },
    );

    let (mut data, mut ndata) = (KernelData::<8, 1, 15, 6>::default(), bench::Combined::default());
    pair(
        c,
        "evaluate",
        &s,
        |s| {
            arm::evaluate(black_box(p), &s.q, &s.qd, &s.u, &s.ud, &mut data);
            black_box(&mut data);
        },
        |s| {
            ndata = black_box(r).combined(&s.nq, &s.nqd, s.u[arm::u::THETA]);
            black_box(&mut ndata);
        },
    );
}

criterion_group!(benches, kernels);
criterion_main!(benches);

//! The posture solver and the static evaluation of the driver arm.
//!
//! - `posture/cold`: Newton from the default start (upper arms pitched 0.5 rad
//!   forward, forearms ahead) to the posture at SWA 30° — no continuation.
//! - `posture/warm`: one continuation step of 0.1° from a solved state the
//!   continuation has no history of (so the tangent is evaluated there and the
//!   prediction is of first order); states cycled over −60°…60°. Inside a
//!   sweep a step costs less (`sweep/thesis-posture-only` per posture).
//! - `posture/statics`: τ and the four joint reactions at a solved posture.
//! - `posture/warm+statics`: both, what a sweep pays per angle.
//! - `sweep/thesis`: the three shoulder settings over −60°…60° in 0.1° steps
//!   (3 × 1201 postures with τ and reactions), on one core; `sweep/thesis-2-cores`
//!   the same three sweeps in parallel; `sweep/thesis-posture-only` the
//!   postures alone, on one core.
//! - `sweep/16-parameter-sets`: 16 independent sweeps (drivers of 60…100 kg)
//!   of 121 angles each, sequentially and on both cores.
//! - `variants/…` (issue 14), −90°…90° in 5° at α = ∓20°, one core:
//!   `eight-hinge-postures` and `free-abduction-postures` the posture sweeps
//!   (the continuation; the equilibrium on the rim with the abductions free),
//!   `eight-hinge-stiffness` and `free-abduction-stiffness` the stiffness
//!   tables of the three settings (`stiffness::table`, `table_free_abduction`);
//!   `wrist-stiffness`, `girdle-stiffness`, `wrist-girdle-stiffness` those of
//!   the variants (12, 12 and 16 coordinates, `experiments::variants`).

use std::hint::black_box;

use arm_dynamics::experiments::rig::Rig;
use arm_dynamics::experiments::stiffness::{table, table_free_abduction};
use arm_dynamics::experiments::study::SETTINGS;
use arm_dynamics::experiments::variants::{NewJoints, Variant};
use arm_dynamics::model::generated::{q, u};
use arm_dynamics::model::impedance::Impedance;
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::redundant::{PostureLaw, free_abduction, with_abduction};
use arm_dynamics::model::statics::statics;
use criterion::{Criterion, criterion_group, criterion_main};
use solver::model::StaticsData;
use solver::newton::NewtonOptions;
use solver::posture::{State, solve_posture};
use solver::sweep::{grid, sweep_many};

/// Every posture of a sweep, with τ and the reactions; returns a checksum.
fn thesis_sweep(arm: &Arm, angles: &[f64]) -> f64 {
    let mut data = StaticsData::default();
    let mut sum = 0.0;
    arm.sweep(angles, |swa, r| -> Result<(), ()> {
        if let Ok(q) = r {
            sum += statics(&arm.params, &arm.model, q, swa, &mut data).tau[q::BETA1];
        }
        Ok(())
    })
    .unwrap_or_else(|()| unreachable!())
    .expect("the default driver reaches −60°…60°");
    sum
}

/// Every posture of a sweep, without the statics; returns a checksum.
fn posture_sweep(arm: &Arm, angles: &[f64]) -> f64 {
    let mut sum = 0.0;
    arm.sweep(angles, |_, r| -> Result<(), ()> {
        if let Ok(q) = r {
            sum += q[q::BETA1];
        }
        Ok(())
    })
    .unwrap_or_else(|()| unreachable!())
    .expect("the default driver reaches −60°…60°");
    sum
}

fn bench(c: &mut Criterion) {
    let arm = Arm::new(Params::default());
    let options = NewtonOptions::default();

    // Solved postures every 0.1° over −60°…60°, for the warm steps.
    let angles = grid(-60.0, 60.0, 0.1);
    let mut solved: Vec<State<8, 1>> = Vec::with_capacity(angles.len());
    arm.sweep(&angles, |swa, r| -> Result<(), ()> {
        solved.push(State { q: *r.expect("reachable"), u: [swa.to_radians()] });
        Ok(())
    })
    .unwrap_or_else(|()| unreachable!())
    .unwrap();

    let mut g = c.benchmark_group("posture");
    g.bench_function("cold", |b| {
        b.iter(|| {
            let mut q = arm.initial_guess();
            let info = solve_posture(&arm.model, &arm_dynamics::model::posture::FREE, &mut q, &[black_box(30f64.to_radians())], &options);
            black_box((q, info))
        })
    });
    arm.with_continuation(|cont| {
        let mut k = 0;
        g.bench_function("warm", |b| {
            b.iter(|| {
                k = (k + 1) % (solved.len() - 1);
                let mut s = solved[k];
                let target = solved[k + 1].u[u::THETA];
                let info = cont.advance(&mut s, black_box(target));
                black_box((s, info))
            })
        });
        let mut data = StaticsData::default();
        g.bench_function("statics", |b| {
            b.iter(|| {
                k = (k + 1) % solved.len();
                let s = &solved[k];
                black_box(statics(&arm.params, &arm.model, black_box(&s.q), angles[k], &mut data))
            })
        });
        g.bench_function("warm+statics", |b| {
            b.iter(|| {
                k = (k + 1) % (solved.len() - 1);
                let mut s = solved[k];
                let info = cont.advance(&mut s, black_box(solved[k + 1].u[u::THETA]));
                black_box((statics(&arm.params, &arm.model, &s.q, angles[k + 1], &mut data), info))
            })
        });
    });
    g.finish();

    let mut g = c.benchmark_group("sweep");
    g.sample_size(20);
    let arms: Vec<Arm> = SETTINGS.iter().map(|&(a1, a4)| Arm::new(Params::default().with_shoulders(a1, a4))).collect();
    g.bench_function("thesis", |b| b.iter(|| black_box(arms.iter().map(|a| thesis_sweep(a, &angles)).sum::<f64>())));
    g.bench_function("thesis-2-cores", |b| b.iter(|| black_box(sweep_many(&arms, |a| thesis_sweep(a, &angles)))));
    g.bench_function("thesis-posture-only", |b| b.iter(|| black_box(arms.iter().map(|a| posture_sweep(a, &angles)).sum::<f64>())));
    let coarse = grid(-60.0, 60.0, 1.0);
    let drivers: Vec<Arm> = (0..16).map(|k| Arm::new(Params::anthropometric(60.0 + 2.5 * k as f64, 1.77))).collect();
    g.bench_function("16-parameter-sets", |b| b.iter(|| black_box(drivers.iter().map(|a| thesis_sweep(a, &coarse)).sum::<f64>())));
    g.bench_function("16-parameter-sets-2-cores", |b| b.iter(|| black_box(sweep_many(&drivers, |a| thesis_sweep(a, &coarse)))));
    g.finish();

    let mut g = c.benchmark_group("variants");
    g.sample_size(10);
    let wide = grid(-90.0, 90.0, 5.0);
    let arm = Arm::new(Params::default());
    let k = with_abduction(Impedance::default()).stiffness;
    let rig = Rig::default();
    g.bench_function("eight-hinge-postures", |b| b.iter(|| black_box(posture_sweep(&arm, &wide))));
    g.bench_function("free-abduction-postures", |b| {
        b.iter(|| black_box(free_abduction(&arm, &k, PostureLaw::Equilibrium, &wide).expect("the rest posture").len()))
    });
    g.bench_function("eight-hinge-stiffness", |b| b.iter(|| black_box(table(&arm.params, &rig, &wide).len())));
    g.bench_function("free-abduction-stiffness", |b| {
        b.iter(|| black_box(table_free_abduction(&arm.params, &rig, &wide, PostureLaw::Equilibrium).len()))
    });
    for (name, variant) in
        [("wrist-stiffness", Variant::Wrist), ("girdle-stiffness", Variant::Girdle), ("wrist-girdle-stiffness", Variant::WristGirdle)]
    {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    variant
                        .csv(&arm.params, &rig, &NewJoints::default(), &wide, PostureLaw::Equilibrium)
                        .expect("the default parameters split")
                        .lines
                        .len(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The identification of a rig log (spec §7): a 20 s log at 1 kHz (20 001
//! samples) of the 3-D arm on the rig at SWA 45° under the thesis's sweep,
//! simulated once before the timing.
//!
//! - `identify/welch`: the H1 estimate of H_adm with its coherence (eight
//!   Hann-windowed segments of 4096 samples, two signals).
//! - `identify/fit`: the Levenberg–Marquardt fit of J_arm, b_arm, c_arm on the
//!   coherent band, with the covariance.
//! - `identify/welch+fit`: both, what `driver-arm frf` pays per log before writing.

use std::hint::black_box;

use arm_dynamics::experiments::rig::{self, Excitation, Rig};
use arm_dynamics::identify::fit::{FitOptions, fit};
use arm_dynamics::identify::identify;
use arm_dynamics::identify::log::Log;
use arm_dynamics::identify::welch::{WelchOptions, spectra};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let arm = Arm::new(Params::default());
    let (sys, z0) = Rig { swa_deg: 45.0, ..Rig::default() }.system(&arm, Excitation::THESIS).expect("the default rig");
    let (mut torque, mut angle, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    rig::run(&sys, &z0, 20.0, solver::dynamics::Integrator::Rk4 { h: 1e-3 }, |s| {
        torque.push(s.m_dist);
        angle.push(s.theta);
        velocity.push(s.omega);
        Ok::<(), ()>(())
    })
    .expect("no sink error")
    .expect("the rig run");
    let log = Log { source: "rig_45.csv".into(), t0: 0.0, dt: 1e-3, torque, angle: Some(angle), velocity: Some(velocity) };
    let (welch, options) = (WelchOptions::default(), FitOptions::default());
    let velocity = log.velocity.as_deref().expect("velocity");

    let mut g = c.benchmark_group("identify");
    g.bench_function("welch", |b| b.iter(|| black_box(spectra(black_box(&log.torque), &[velocity], 1000.0, &welch).expect("long enough"))));
    let frf = spectra(&log.torque, &[velocity], 1000.0, &welch).expect("long enough").frf(0);
    g.bench_function("fit", |b| b.iter(|| black_box(fit(black_box(&frf), &options).expect("a fit"))));
    g.bench_function("welch+fit", |b| b.iter(|| black_box(identify(black_box(&log), &welch, &options).expect("identified"))));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

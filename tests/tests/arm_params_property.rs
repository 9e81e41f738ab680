//! Random parameter sets of the arm (proptest, seeded and shrinking): the
//! posture solver either meets its tolerance on the wheel, on the natural
//! branch, or returns a typed error; never an answer that violates the
//! constraints, never a panic.
//!
//! The drivers drawn span Winter's fractions for a body mass of 40…130 kg
//! and a stature of 1.45…2.05 m, each segment length and centre of mass
//! moved by up to ±25 % of it, the wheel's radius 0.15…0.25 m, its centre
//! moved by up to ±15 cm from where the lengths place it, the shoulders
//! locked anywhere in ±30°, and the steering wheel angle anywhere in ±180°.
//! Those that `Params::validate` refuses are counted and must be refused with
//! a message; the rest are solved.

use arm_dynamics::model::generated::{self as arm, NC};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::{Arm, PostureError, natural_branch};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngAlgorithm, TestRng, TestRunner};
use solver::newton::NewtonOptions;

/// A driver as the strategy draws it.
#[derive(Clone, Debug)]
struct Driver {
    body_mass: f64,
    stature: f64,
    /// Factors on l2, l3, l4, l5 and on cg2…cg5.
    lengths: [f64; 4],
    coms: [f64; 4],
    r_sw: f64,
    wheel_shift: [f64; 3],
    shoulders: (f64, f64),
}

impl Driver {
    fn params(&self) -> Params {
        let mut p = Params::anthropometric(self.body_mass, self.stature);
        let [a, b, c, d] = self.lengths;
        (p.l2, p.l3, p.l4, p.l5) = (p.l2 * a, p.l3 * b, p.l4 * c, p.l5 * d);
        let [e, f, g, h] = self.coms;
        (p.cg2, p.cg3, p.cg4, p.cg5) = (p.cg2 * e, p.cg3 * f, p.cg4 * g, p.cg5 * h);
        p.r_sw = self.r_sw;
        p.place_wheel();
        for (c, s) in p.c_sw.iter_mut().zip(self.wheel_shift) {
            *c += s;
        }
        p.with_shoulders(self.shoulders.0, self.shoulders.1)
    }
}

fn driver() -> impl Strategy<Value = Driver> {
    let factor = || 0.75..1.25f64;
    (
        (40.0..130.0f64, 1.45..2.05f64),
        [factor(), factor(), factor(), factor()],
        [factor(), factor(), factor(), factor()],
        0.15..0.25f64,
        [-0.15..0.15f64, -0.15..0.15f64, -0.15..0.15f64],
        (-30.0..30.0f64, -30.0..30.0f64),
    )
        .prop_map(|((body_mass, stature), lengths, coms, r_sw, wheel_shift, shoulders)| Driver {
            body_mass,
            stature,
            lengths,
            coms,
            r_sw,
            wheel_shift,
            shoulders,
        })
}

/// Cases run (each one driver and one angle); a fixed seed, so a failure
/// repeats on every machine, and proptest's shrinking finds the simplest.
const CASES: u32 = 1000;

/// What one case ended in.
#[derive(Debug, Default)]
struct Tally {
    refused: u32,
    solved: u32,
    unreachable: u32,
}

/// A runner of `cases` cases from a fixed seed; no persistence file (the
/// seed is the record: a failure repeats wherever the test runs).
fn runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config { cases, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]))
}

/// The largest |C| of the hand constraints at `q`, with θ = `swa_deg`.
fn residual(arm: &Arm, q: &[f64; arm::NQ], swa_deg: f64) -> f64 {
    let mut c = [0.0; NC];
    arm::constraints(&arm.model, q, &[swa_deg.to_radians()], &mut c);
    c.iter().fold(0.0f64, |a, v| if v.is_nan() { f64::NAN } else { a.max(v.abs()) })
}

#[test]
fn the_posture_meets_its_tolerance_or_says_why_not() {
    let mut runner = runner(CASES, 15);
    let tally = std::cell::RefCell::new(Tally::default());
    let tolerance = NewtonOptions::default().tolerance;
    runner
        .run(&(driver(), -180.0..180.0f64), |(d, swa)| {
            let p = d.params();
            if let Err(e) = p.validate() {
                prop_assert!(!e.to_string().is_empty());
                tally.borrow_mut().refused += 1;
                return Ok(());
            }
            let arm = Arm::new(p);
            match arm.posture(swa) {
                Ok(q) => {
                    prop_assert!(q.iter().all(|v| v.is_finite()), "{q:?}");
                    let worst = residual(&arm, &q, swa);
                    prop_assert!(worst <= tolerance, "|C| = {worst:e} at SWA {swa}° for {d:?}");
                    prop_assert!(natural_branch(&arm.model, &q), "off the natural branch at SWA {swa}° for {d:?}");
                    tally.borrow_mut().solved += 1;
                }
                Err(e) => {
                    let said = e.to_string();
                    prop_assert!(!said.contains("NaN"), "{said}");
                    match e {
                        PostureError::Unreachable { swa_deg, .. } | PostureError::BranchJump { swa_deg, .. } => {
                            prop_assert!((swa_deg - swa).abs() < 1e-9, "{said}")
                        }
                        _ => {}
                    }
                    tally.borrow_mut().unreachable += 1;
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let t = tally.into_inner();
    eprintln!("{CASES} random drivers and angles: {t:?}");
    // The draw must exercise each outcome, or the property says little.
    assert!(t.solved >= CASES / 4 && t.unreachable > 0 && t.refused > 0, "{t:?}");
}

/// Sweeps of random drivers over random grids: every angle given a posture
/// meets the tolerance on the natural branch, every other is named, and the
/// angles come in the grid's order, once each.
#[test]
fn every_posture_of_a_sweep_meets_its_tolerance() {
    const SWEEPS: u32 = 100;
    let mut runner = runner(SWEEPS, 16);
    let tolerance = NewtonOptions::default().tolerance;
    let grid = (-150.0..0.0f64, 0.0..150.0f64, 0.5..10.0f64);
    runner
        .run(&(driver(), grid), |(d, (from, to, step))| {
            let p = d.params();
            if p.validate().is_err() {
                return Ok(());
            }
            let arm = Arm::new(p);
            let angles = solver::sweep::grid(from, to, step);
            let mut seen = Vec::new();
            let ran = arm.sweep(&angles, |swa, r| {
                seen.push(swa);
                match r {
                    Ok(q) if residual(&arm, q, swa) <= tolerance && natural_branch(&arm.model, q) => Ok(()),
                    Ok(q) => {
                        Err(format!("SWA {swa}°: |C| = {:e}, on the branch: {}", residual(&arm, q, swa), natural_branch(&arm.model, q)))
                    }
                    Err(e) => match e.to_string().contains("NaN") {
                        false => Ok(()),
                        true => Err(format!("SWA {swa}°: {e}")),
                    },
                }
            });
            match ran {
                Err(bad) => prop_assert!(false, "{bad} for {d:?}"),
                Ok(Err(_no_start)) => {}
                Ok(Ok(_)) => prop_assert_eq!(&seen, &angles),
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

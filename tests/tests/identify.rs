//! The identification round trip (spec §7): logs from a known inertia–spring–
//! damper, and from the 3-D rig simulation, give their parameters back.

use arm_dynamics::experiments::rig::{self, Excitation, Rig, RigSample};
use arm_dynamics::experiments::variant_rig::{RigRun, VariantSample};
use arm_dynamics::experiments::variants::{NewJoints, Variant};
use arm_dynamics::identify::fit::{self, FitOptions, fit};
use arm_dynamics::identify::log::{self, Columns, Log};
use arm_dynamics::identify::welch::{Frf, WelchOptions};
use arm_dynamics::identify::{self, Identification};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::redundant::PostureLaw;
use rand::{Rng, SeedableRng};

/// J_tot θ̈ + b_tot θ̇ + c θ = M(t) under the thesis's sweep, by RK4 at 1 kHz
/// (the torque evaluated at the stage times), with uniform measurement noise of
/// `noise` times the signal's RMS on θ and ω (seeded).
fn one_dof_log(p: [f64; 3], noise: f64, seed: u64) -> Log {
    let opts = FitOptions::default();
    let (j, b, c) = (p[0] + opts.j_str, p[1] + opts.b_str, p[2]);
    let m = |t: f64| Excitation::THESIS.at(t);
    let acc = |t: f64, x: f64, v: f64| (m(t) - b * v - c * x) / j;
    let h = 1e-3;
    let (mut x, mut v) = (0.0, 0.0);
    let (mut torque, mut angle, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=20_000 {
        let t = k as f64 * h;
        torque.push(m(t));
        angle.push(x);
        velocity.push(v);
        let (k1x, k1v) = (v, acc(t, x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(t + h, x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    let rms = |s: &[f64]| (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let (ra, rv) = (rms(&angle), rms(&velocity));
    // Uniform noise in ±a has the RMS a/√3.
    for a in &mut angle {
        *a += noise * ra * 3f64.sqrt() * rng.random_range(-1.0..1.0);
    }
    for w in &mut velocity {
        *w += noise * rv * 3f64.sqrt() * rng.random_range(-1.0..1.0);
    }
    Log { source: "one_dof.csv".into(), t0: 0.0, dt: h, torque, angle: Some(angle), velocity: Some(velocity) }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The round trip: with 2 % measurement noise the parameters come
/// back within 2 % and the eigenfrequency within 1 %.
#[test]
fn a_known_inertia_spring_damper_comes_back() {
    let opts = FitOptions::default();
    for (p, seed) in [([0.076, 0.285, 7.26], 1), ([0.206, 3.1, 67.3], 2), ([0.05, 0.5, 20.0], 3)] {
        let log = one_dof_log(p, 0.02, seed);
        let id = identify::identify(&log, &WelchOptions::default(), &opts).unwrap();
        let f = id.fit;
        let f_n = (p[2] / (p[0] + opts.j_str)).sqrt() / std::f64::consts::TAU;
        eprintln!(
            "{p:?}: errors J {:.4} b {:.4} c {:.4} f_n {:.4}",
            rel(f.j_arm, p[0]),
            rel(f.b_arm, p[1]),
            rel(f.c_arm, p[2]),
            rel(f.f_n, f_n)
        );
        assert!(rel(f.j_arm, p[0]) < 0.02 && rel(f.b_arm, p[1]) < 0.02 && rel(f.c_arm, p[2]) < 0.02, "{p:?}: {f:?}");
        assert!(rel(f.f_n, f_n) < 0.01, "{p:?}: f_n {} vs {f_n}", f.f_n);
        // The stated uncertainty is of the size of the error of the debiased estimate (the
        // centre of the stated interval), not orders below it.
        let d = f.debiased();
        for (k, (got, want)) in [(d[0], p[0]), (d[1], p[1]), (d[2], p[2])].into_iter().enumerate() {
            assert!((got - want).abs() < 10.0 * f.sigma[k] + 1e-3 * want, "{p:?}: parameter {k}: error {} vs σ {}", got - want, f.sigma[k]);
        }
    }
}

/// Noise-free, the angle alone (H_adm = jω · torque → angle) gives the same answer as the velocity.
#[test]
fn the_angle_alone_is_enough() {
    let p = [0.076, 0.285, 7.26];
    let mut log = one_dof_log(p, 0.0, 0);
    let with_velocity = identify::identify(&log, &WelchOptions::default(), &FitOptions::default()).unwrap().fit;
    log.velocity = None;
    let from_angle = identify::identify(&log, &WelchOptions::default(), &FitOptions::default()).unwrap().fit;
    for (a, b) in
        [(with_velocity.c_arm, from_angle.c_arm), (with_velocity.j_arm, from_angle.j_arm), (with_velocity.b_arm, from_angle.b_arm)]
    {
        assert!(rel(a, b) < 0.01, "{a} vs {b}");
    }
    assert!(rel(from_angle.c_arm, p[2]) < 0.01);
}

/// The rig's log of the 3-D arm against the linearisation of the same arm
/// (`driver-arm stiffness`), at SWA 0°, 45° and 90°: at 0.1 N·m, where the arm
/// stays in its linear range, within 2 % (measured: at most 0.9 %, b_arm at
/// 0°); at the thesis's 1 N·m, where the resonance swings the wheel by about
/// ±0.3 rad, within 3 % (measured: at most 2.2 %, b_arm at 0°).
#[test]
fn the_rig_simulation_gives_the_linearised_arm_back() {
    let arm = Arm::new(Params::default());
    for swa in [0.0, 45.0, 90.0] {
        let rig = Rig { swa_deg: swa, ..Rig::default() };
        let lin = rig.admittance(&arm).unwrap();
        for (amplitude, tol) in [(0.1, 0.02), (1.0, 0.03)] {
            let excitation = Excitation::Chirp { amplitude, f_start: 0.1, f_end: 20.0, duration: 20.0 };
            let (sys, z0) = rig.system(&arm, excitation).unwrap();
            let (mut torque, mut angle, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
            rig::run(&sys, &z0, 20.0, solver::dynamics::Integrator::Rk4 { h: 1e-3 }, |s: &RigSample| {
                torque.push(s.m_dist);
                angle.push(s.theta);
                velocity.push(s.omega);
                Ok::<(), ()>(())
            })
            .unwrap()
            .unwrap();
            let log = Log { source: format!("rig_{swa}.csv"), t0: 0.0, dt: 1e-3, torque, angle: Some(angle), velocity: Some(velocity) };
            let f = identify::identify(&log, &WelchOptions::default(), &FitOptions::default()).unwrap().fit;
            let errors = [rel(f.j_arm, lin.j_arm), rel(f.b_arm, lin.b_arm), rel(f.c_arm, lin.c_arm), rel(f.f_n, lin.f_n)];
            eprintln!(
                "SWA {swa}°, {amplitude} N·m: J {:.4}/{:.4} b {:.4}/{:.4} c {:.3}/{:.3} f_n {:.4}/{:.4} errors {errors:.4?}",
                f.j_arm, lin.j_arm, f.b_arm, lin.b_arm, f.c_arm, lin.c_arm, f.f_n, lin.f_n
            );
            assert!(errors.iter().all(|&e| e < tol), "SWA {swa}°, {amplitude} N·m: fit {f:?} against {lin:?}");
        }
    }
}

/// The rig logs of redundant arms (`rig --model`): the free-abduction arm
/// and the girdle variant at SWA 45°, 0.1 N·m (the linear range), every
/// coordinate free.
///
/// What holds, asserted: the identified J_arm, b_arm, c_arm are, within the
/// 2 % of `the_rig_simulation_gives_the_linearised_arm_back`, the fit at the
/// same points of the arm's exact linear response with every mode
/// ([`Variant::rig_response`]): the log is that linear arm and the
/// identification is faithful to it (measured: at most 0.35 % for
/// free-abduction, 1.2 % for the girdle, c_arm). Point by point the measured
/// H_adm is off the exact response by up to 4.4 % (free-abduction) and 10 %
/// (girdle), at 0.6–1.3 Hz only, where the sweep crosses the resonance in
/// less than one Welch segment (coherence down to 0.89): the estimator's
/// bias, printed, not asserted.
///
/// What does not hold: the stiffness table's admittance ([`Variant::csv`],
/// the static condensation: the abductions and new joints following the
/// wheel quasi-statically) is not what the rig shows. Its c_arm is the exact
/// static stiffness (the exact response's low-frequency limit, checked in
/// `experiments::variant_rig`), but the internal modes lie in the 0.5–20 Hz
/// band, so the one-degree-of-freedom fit differs from the condensation, the
/// exact response's fit as much as the log's (measured, identified /
/// condensed: free-abduction J_arm 0.0675 / 0.0780 −13 %, b_arm 0.578 /
/// 0.475 +22 %, c_arm 9.49 / 10.84 −12 %; girdle J_arm 0.0748 / 0.0942
/// −21 %, b_arm 0.370 / 0.215 +72 %, c_arm 3.71 / 4.76 −22 %). The condensed
/// values are printed beside the fit, not asserted: a rig would measure the
/// fitted ones.
#[test]
fn the_redundant_rigs_give_their_full_linear_arm_back() {
    let (p, joints, law) = (Params::default(), NewJoints::default(), PostureLaw::Equilibrium);
    let swa = 45.0;
    let rig = Rig { swa_deg: swa, ..Rig::default() };
    let excitation = Excitation::Chirp { amplitude: 0.1, f_start: 0.1, f_end: 20.0, duration: 20.0 };
    let how = RigRun { excitation, duration: 20.0, integrator: solver::dynamics::Integrator::Rk4 { h: 1e-3 } };
    let opts = FitOptions::default();
    for variant in [Variant::FreeAbduction, Variant::Girdle] {
        let (mut torque, mut angle, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
        variant
            .rig(&p, &rig, &joints, law, &how, |s: &VariantSample<'_>| {
                torque.push(s.rig.m_dist);
                angle.push(s.rig.theta);
                velocity.push(s.rig.omega);
                Ok::<(), ()>(())
            })
            .unwrap()
            .unwrap();
        let log = Log { source: format!("{variant:?}.csv"), t0: 0.0, dt: 1e-3, torque, angle: Some(angle), velocity: Some(velocity) };
        let id = identify::identify(&log, &WelchOptions::default(), &opts).unwrap();
        let f = id.fit;
        let exact = variant.rig_response(&p, &rig, &joints, law, &id.adm.freq).unwrap();
        let exact: Vec<nalgebra::Complex<f64>> = exact.iter().map(|&(re, im)| nalgebra::Complex::new(re, im)).collect();
        let used = |i: usize| {
            let fr = id.adm.freq[i];
            fr >= f.band_used.0 && fr <= f.band_used.1 && id.adm.coherence[i] >= opts.coherence
        };
        let worst = (0..exact.len()).filter(|&i| used(i)).map(|i| (id.adm.h[i] - exact[i]).norm() / exact[i].norm()).fold(0.0, f64::max);
        let of_exact = fit(&Frf { freq: id.adm.freq.clone(), h: exact.clone(), coherence: id.adm.coherence.clone() }, &opts).unwrap();
        let csv = variant.csv(&p, &Rig::default(), &joints, &[swa], law).unwrap();
        let row: Vec<f64> = csv
            .lines
            .iter()
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect::<Vec<f64>>())
            .find(|r| (r[0], r[1]) == (p.alpha1_deg, p.alpha4_deg))
            .unwrap();
        let condensed = [row[3], row[4], row[5]];
        let errors = [rel(f.j_arm, of_exact.j_arm), rel(f.b_arm, of_exact.b_arm), rel(f.c_arm, of_exact.c_arm)];
        eprintln!(
            "{variant:?} at {swa}°: identified J {:.4} b {:.4} c {:.3}; fit of the exact response J {:.4} b {:.4} c {:.3} (errors {errors:.4?}); condensed J {:.4} b {:.4} c {:.3}; H_adm against the exact response: worst {worst:.4} over {} points",
            f.j_arm, f.b_arm, f.c_arm, of_exact.j_arm, of_exact.b_arm, of_exact.c_arm, condensed[0], condensed[1], condensed[2], f.points
        );
        assert!(errors.iter().all(|&e| e < 0.02), "{variant:?}: fit {f:?} against the exact response's {of_exact:?}");
    }
}

/// A log written to a file reads back and identifies as the one in memory.
#[test]
fn a_log_file_round_trips() {
    let log = one_dof_log([0.076, 0.285, 7.26], 0.01, 9);
    let dir = std::env::temp_dir().join(format!("identify-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rig_log.csv");
    let mut text = String::from("t,m_dist,m_driver,theta,omega\n");
    for i in 0..log.len() {
        text.push_str(&format!(
            "{},{},0,{},{}\n",
            i as f64 * 1e-3,
            log.torque[i],
            log.angle.as_ref().unwrap()[i],
            log.velocity.as_ref().unwrap()[i]
        ));
    }
    std::fs::write(&path, text).unwrap();
    let read = log::read(&path, &Columns::default()).unwrap();
    let a: Identification = identify::identify(&read, &WelchOptions::default(), &FitOptions::default()).unwrap();
    let b = identify::identify(&log, &WelchOptions::default(), &FitOptions::default()).unwrap();
    assert!(rel(a.fit.c_arm, b.fit.c_arm) < 1e-9, "{} vs {}", a.fit.c_arm, b.fit.c_arm);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Torque → angle is estimated too, and it is H_adm / jω (the two outputs of one rig).
#[test]
fn the_angle_response_is_h_adm_over_j_omega() {
    let log = one_dof_log([0.076, 0.285, 7.26], 0.0, 0);
    let id = identify::identify(&log, &WelchOptions::default(), &FitOptions::default()).unwrap();
    let angle = id.angle.as_ref().expect("the log has the angle");
    let mut worst = 0.0f64;
    for i in 0..id.adm.freq.len() {
        let f = id.adm.freq[i];
        if (1.0..15.0).contains(&f) {
            // |H_θ| ω = |H_adm| and arg H_θ + 90° = arg H_adm.
            let w = std::f64::consts::TAU * f;
            let gain = (angle.h[i].norm() * w / id.adm.h[i].norm() - 1.0).abs();
            let mut phase = angle.h[i].arg() + std::f64::consts::FRAC_PI_2 - id.adm.h[i].arg();
            phase = (phase + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            worst = worst.max(gain).max(phase.abs());
        }
    }
    // ω is θ̇, but the windowed transforms are not: d(w θ)/dt = w θ̇ + w' θ, and the
    // window's slope term is the same estimator bias the defaults keep small
    // (measured: 0.74 % worst over 1–15 Hz).
    assert!(worst < 0.02, "H_θ jω against H_adm: worst relative gain or phase (rad) error {worst}");
    assert!(id.frf_csv().lines().next().unwrap().ends_with(",used,angle_gain_db,angle_phase_deg,angle_coherence"));
}

/// A standard normal number (Box–Muller; `rand` 0.9 without `rand_distr`).
fn normal(rng: &mut rand::rngs::SmallRng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The noise of a simulated log: white Gaussian measurement noise on θ and ω of `measurement` times
/// each signal's noise-free RMS, and an unlogged white torque on the wheel of `process` times
/// the logged torque's RMS.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Noise {
    measurement: f64,
    process: f64,
}

/// A 20 s, 1 kHz log of J_tot θ̈ + b_tot θ̇ + c θ = M(t) + w(t) under the thesis's sweep M,
/// simulated exactly: the torque
/// (logged M and unlogged w) is the straight line between its samples (first-order hold), and
/// over a step the state moves by the exact exponential of the augmented system
/// d/dt (θ, ω, u, u̇) = (ω, (u − b ω − c θ)/J, u̇, 0), so the samples are those of the continuous
/// arm to rounding. The truth the fit should find is then exact up to the hold's effect on the
/// sampled transfer function, a gain of sinc²(ω h/2) (1 − 1.3·10⁻³ at 20 Hz).
fn exact_log(p: [f64; 3], noise: Noise, seed: u64) -> Log {
    use nalgebra::{Matrix4, Vector2, Vector4};
    let opts = FitOptions::default();
    let (j, b, c) = (p[0] + opts.j_str, p[1] + opts.b_str, p[2]);
    let h = 1e-3;
    let n = 20_001;
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let torque: Vec<f64> = (0..n).map(|k| Excitation::THESIS.at(k as f64 * h)).collect();
    // The sweep's RMS is 1/√2 N·m.
    let w: Vec<f64> = (0..n).map(|_| noise.process * normal(&mut rng) / 2f64.sqrt()).collect();
    #[rustfmt::skip]
    let m = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -c / j, -b / j, 1.0 / j, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, 0.0, 0.0,
    );
    let e = (m * h).exp();
    let mut z = Vector2::new(0.0, 0.0);
    let (mut angle, mut velocity) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        angle.push(z[0]);
        velocity.push(z[1]);
        if k + 1 < n {
            let (u0, u1) = (torque[k] + w[k], torque[k + 1] + w[k + 1]);
            let next = e * Vector4::new(z[0], z[1], u0, (u1 - u0) / h);
            z = Vector2::new(next[0], next[1]);
        }
    }
    let rms = |s: &[f64]| (s.iter().map(|v| v * v).sum::<f64>() / s.len() as f64).sqrt();
    let (ra, rv) = (rms(&angle), rms(&velocity));
    for a in &mut angle {
        *a += noise.measurement * ra * normal(&mut rng);
    }
    for v in &mut velocity {
        *v += noise.measurement * rv * normal(&mut rng);
    }
    Log { source: format!("exact_{seed}.csv"), t0: 0.0, dt: h, torque, angle: Some(angle), velocity: Some(velocity) }
}

/// The truth (J_arm, b_arm, c_arm, f_n) of `p`.
fn truth(p: [f64; 3]) -> [f64; 4] {
    let j_str = FitOptions::default().j_str;
    [p[0], p[1], p[2], (p[2] / (p[0] + j_str)).sqrt() / std::f64::consts::TAU]
}

/// How often, over `seeds`, each 95 % interval held the truth, per J_arm, b_arm, c_arm, f_n:
/// the reported interval (debiased estimate ± 1.96 σ propagated) and the old one (fitted value ±
/// 1.96 σ of independent residuals); and the median |error|/σ of both (0.674 for a correct σ).
fn coverage(p: [f64; 3], noise: Noise, seeds: std::ops::Range<u64>) -> ([usize; 4], [usize; 4], [f64; 4], [f64; 4]) {
    let want = truth(p);
    let (mut new, mut old) = ([0; 4], [0; 4]);
    let (mut z_new, mut z_old): (Vec<[f64; 4]>, Vec<[f64; 4]>) = (Vec::new(), Vec::new());
    for seed in seeds {
        let f = identify::identify(&exact_log(p, noise, seed), &WelchOptions::default(), &FitOptions::default()).unwrap().fit;
        let (got, deb, ci) = ([f.j_arm, f.b_arm, f.c_arm, f.f_n], f.debiased(), f.ci95());
        let sig_old = [f.sigma_iid[0], f.sigma_iid[1], f.sigma_iid[2], f.sigma_f_n_iid];
        let sig_new = [f.sigma[0], f.sigma[1], f.sigma[2], f.sigma_f_n];
        for k in 0..4 {
            new[k] += usize::from(ci[k].0 <= want[k] && want[k] <= ci[k].1);
            old[k] += usize::from((got[k] - want[k]).abs() <= fit::Z95 * sig_old[k]);
        }
        z_new.push(std::array::from_fn(|k| (deb[k] - want[k]).abs() / sig_new[k]));
        z_old.push(std::array::from_fn(|k| (got[k] - want[k]).abs() / sig_old[k]));
    }
    let median = |z: &[[f64; 4]]| -> [f64; 4] {
        std::array::from_fn(|k| {
            let mut v: Vec<f64> = z.iter().map(|r| r[k]).collect();
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
    };
    (new, old, median(&z_new), median(&z_old))
}

/// The noise of the coverage runs: 2 % white measurement noise on θ and ω and an unlogged white
/// torque of 5 % of the sweep's RMS.
const COVERAGE_NOISE: Noise = Noise { measurement: 0.02, process: 0.05 };

/// The check: on 200 simulated logs of known truth (the model's own arm at 0°, the rig's
/// sweep, [`COVERAGE_NOISE`], seeds 0–199) the reported 95 % intervals of J_arm, b_arm, c_arm and
/// f_n hold the truth in about 95 % of them. Accepted: 181–198 of 200 (90.5–99 %), the band
/// outside which a true 95 % interval falls with probability 0.3 % (binomial: P(X ≤ 180) = 0.27 %,
/// P(X ≥ 199) = 0.04 % for X ~ B(200, 0.95)), so too wide an interval fails as well as too
/// narrow a one. The old intervals (fitted value ± 1.96 σ of independent residuals) must fail it.
/// Measured (README, identification): new 195, 183, 192, 190 of 200 (J_arm, b_arm, c_arm, f_n),
/// old 110, 98, 1, 3; median |error|/σ new 0.73, 0.73, 0.58, 0.57, old 1.85, 1.97, 3.38, 2.99.
#[test]
#[ignore = "heavy: 200 simulated 20 s logs, each identified with its bias and uncertainty (measured 20 min in a debug build on 2 cores shared with other builds); run with `cargo test -p tests --test identify -- --ignored coverage`"]
fn coverage_of_the_95_percent_intervals_on_200_seeds() {
    let start = std::time::Instant::now();
    let (new, old, z_new, z_old) = coverage([0.076, 0.285, 7.26], COVERAGE_NOISE, 0..200);
    eprintln!(
        "200 seeds, J_arm b_arm c_arm f_n: new {new:?} old {old:?}; median |error|/σ new {z_new:.2?} old {z_old:.2?}; {:.0?}",
        start.elapsed()
    );
    for k in 0..4 {
        assert!((181..=198).contains(&new[k]), "parameter {k}: the 95 % interval held the truth in {} of 200", new[k]);
        assert!(old[k] < 181, "parameter {k}: the old interval held the truth in {} of 200", old[k]);
    }
}

/// A light version of the coverage check that runs with the suite: 12 seeds (200–211). Over 12
/// seeds a true 95 % interval misses at most twice per parameter with probability 98 %
/// (binomial). The median |error|/σ of a right σ is 0.674, the median of 12 having a standard
/// error of about 0.23 (1/(2 f √12), f = 0.64 the density of |Z| there); accepted 0.3–1.3, so a σ
/// too small by a factor 2 (median 1.35) fails, one too large by 2 (0.34) only nearly. The old
/// σ's medians of b, c, f_n are far above it.
#[test]
fn the_intervals_cover_the_truth_on_a_few_seeds() {
    let (new, old, z_new, z_old) = coverage([0.076, 0.285, 7.26], COVERAGE_NOISE, 200..212);
    eprintln!("12 seeds, J_arm b_arm c_arm f_n: new {new:?} old {old:?}; median |error|/σ new {z_new:.2?} old {z_old:.2?}");
    for k in 0..4 {
        assert!(new[k] >= 10, "parameter {k}: {} of 12", new[k]);
        assert!((0.3..1.3).contains(&z_new[k]), "parameter {k}: median |error|/σ {}", z_new[k]);
    }
    assert!(z_old[1..].iter().all(|&z| z > 1.5), "the old σ of b, c, f_n: median |error|/σ {z_old:?}");
}

/// Three logs of one truth (seeds 300…), pooled: the pooled σ is about 1/√3 of the single logs'
/// (accepted 0.75–1.33 times σ_single/√3 on average) and the pooled intervals still hold the truth
/// (at least 7 of the 8 parameter-seed cases over two seeds: a true 95 % interval misses more
/// than once in 8 with probability 5.7 %; the seeds are fixed, so the test is repeatable).
#[test]
fn a_pooled_fit_is_narrower_and_still_covers() {
    let p = [0.076, 0.285, 7.26];
    let want = truth(p);
    let (welch, opts) = (WelchOptions::default(), FitOptions::default());
    let mut held = 0;
    for seed in [300, 303] {
        let logs: Vec<Log> = (0..3).map(|k| exact_log(p, COVERAGE_NOISE, seed + k)).collect();
        let single: Vec<_> = logs.iter().map(|l| identify::identify(l, &welch, &opts).unwrap().fit).collect();
        let pooled = identify::identify_pooled(&logs, &welch, &opts).unwrap();
        assert_eq!((pooled.source.as_str(), pooled.logs), ("pooled", 3));
        let f = pooled.fit;
        let sig = |g: &arm_dynamics::identify::fit::Fit| [g.sigma[0], g.sigma[1], g.sigma[2], g.sigma_f_n];
        let ci = f.ci95();
        for k in 0..4 {
            let mean_single = single.iter().map(|g| sig(g)[k]).sum::<f64>() / 3.0;
            let ratio = sig(&f)[k] * 3f64.sqrt() / mean_single;
            eprintln!("seed {seed} parameter {k}: pooled σ {:.3e}, single σ {mean_single:.3e}, ratio to 1/√3: {ratio:.3}", sig(&f)[k]);
            assert!((0.75..1.33).contains(&ratio), "seed {seed} parameter {k}: {ratio}");
            assert!(single.iter().all(|g| sig(&f)[k] < sig(g)[k]), "seed {seed} parameter {k}: the pooled interval is not narrower");
            held += usize::from(ci[k].0 <= want[k] && want[k] <= ci[k].1);
        }
    }
    assert!(held >= 7, "the pooled intervals held the truth in {held} of 8");
}

/// Logs that cannot be pooled are refused, naming both.
#[test]
fn logs_of_different_rates_are_not_pooled() {
    let a = exact_log([0.076, 0.285, 7.26], COVERAGE_NOISE, 1);
    let mut b = a.clone();
    b.source = "other.csv".into();
    b.dt = 2e-3;
    let e = identify::identify_pooled(&[a, b], &WelchOptions::default(), &FitOptions::default()).unwrap_err().to_string();
    assert!(e.contains("exact_1.csv") && e.contains("other.csv") && e.contains("500 Hz"), "{e}");
}

/// A fit band beyond what the log resolves is an error that names the edge and the limit.
#[test]
fn a_band_beyond_the_log_is_an_error_naming_the_limit() {
    let log = exact_log([0.076, 0.285, 7.26], COVERAGE_NOISE, 5);
    let welch = WelchOptions::default();
    for (band, says) in [
        ((0.5, 600.0), "upper edge 600 Hz is above the Nyquist frequency 500 Hz"),
        ((0.05, 20.0), "lower edge 0.05 Hz is below the frequency resolution fs/segment = 1000/8192 = 0.1221 Hz"),
        ((0.5, 40.0), "upper edge 40 Hz is above the excitation band"),
    ] {
        let opts = FitOptions { band, ..FitOptions::default() };
        let e = identify::identify(&log, &welch, &opts).unwrap_err().to_string();
        assert!(e.contains(says), "{band:?}: {e}");
    }
    // The sweep covers 0.1–20 Hz: the default band is inside it.
    identify::identify(&log, &welch, &FitOptions::default()).unwrap();
}

/// A segment too short for the resonance: a warning with the resolution, the bandwidth and the
/// segment that would do; the default segment gives none for the model's arm (4.3 bins).
#[test]
fn a_segment_too_short_for_the_resonance_is_warned_of() {
    let log = exact_log([0.076, 0.285, 7.26], COVERAGE_NOISE, 6);
    let opts = FitOptions::default();
    assert!(identify::identify(&log, &WelchOptions::default(), &opts).unwrap().warnings.is_empty());
    let short = WelchOptions { segment: 2048, ..WelchOptions::default() };
    let id = identify::identify(&log, &short, &opts).unwrap();
    let w = id.warnings.join("\n");
    // The bandwidth is the fitted arm's, b_tot/(2π J_tot), and the segment that would put 4 bins across it.
    let f = id.fit;
    let b_r = (f.b_arm + f.b_str) / (std::f64::consts::TAU * (f.j_arm + f.j_str));
    let need = format!("--segment {}", (4.0 * 1000.0 / b_r).ceil());
    assert!(
        w.contains("segment of 2048 samples resolves 0.4883 Hz")
            && w.contains(&format!("half-power bandwidth of {b_r:.4} Hz"))
            && w.contains("fewer than 4")
            && w.contains(&need),
        "{w}"
    );
}

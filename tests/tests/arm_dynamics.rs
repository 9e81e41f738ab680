//! The arm in time: the free wheel under gravity, the rig, the manoeuvre's
//! inverse dynamics and the linearised admittance, each against an
//! independent formulation (spec §6–7).

// Component-wise comparisons read best indexed.
#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;

use arm_dynamics::experiments::manoeuvre::{Manoeuvre, ManoeuvreError};
use arm_dynamics::experiments::rig::{self, Excitation, Preload, Rig, RigSample, WHEEL};
use arm_dynamics::model::generated::{NC, NQ, NU, NX, u};
use arm_dynamics::model::impedance::Impedance;
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::{Arm, FREE};
use arm_dynamics::model::statics::statics;
use solver::dynamics::{Dae, Integrator, RunOptions, Terms, accelerations, simulate};
use solver::model::{MassProperties, Potential, StaticsData};
use solver::multibody::{Dof, Loads, Multibody};
use solver::posture::posture_tangent;

fn arm() -> Arm {
    Arm::new(Params::default())
}

/// No joint torques, no wheel damping: the arms and the free wheel swing under
/// gravity alone, a conservative closed-chain system with one degree of freedom.
#[test]
fn the_free_wheel_conserves_energy_and_holds_the_hands() {
    let arm = arm();
    let rig = Rig {
        swa_deg: 20.0,
        wheel_damping: 0.0,
        impedance: Impedance { stiffness: [[0.0; NQ]; NQ], damping: [[0.0; NQ]; NQ] },
        ..Rig::default()
    };
    let (mut sys, z0) = rig.system(&arm, Excitation::None).unwrap();
    sys.loads.tau0 = [0.0; NQ];
    let (mut z, mut zd) = (z0, [0.0; 7]);
    let mut theta = (f64::INFINITY, f64::NEG_INFINITY);
    let report = simulate(&sys, 0.0, 10.0, &mut z, &mut zd, &RunOptions::new(Integrator::Rk4 { h: 1e-3 }), |s| {
        theta = (theta.0.min(s.z[WHEEL]), theta.1.max(s.z[WHEEL]));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(theta.1 - theta.0 > 0.1, "the wheel swings: θ in {theta:?}");
    assert!(report.relative_energy_error() < 1e-6, "{report:?}");
    assert!(report.max_residual < 1e-9, "{report:?}");
}

/// The rig at small amplitude against the linearised model: the steady-state
/// response of θ to a sine of the motor torque has the gain and phase of
/// 1/(c_arm − J_tot ω² + j b_tot ω) (spec §7, eq. 40 divided by jω).
#[test]
fn small_amplitude_response_matches_the_linearisation() {
    let arm = arm();
    let rig = Rig { swa_deg: 30.0, ..Rig::default() };
    let a = rig.admittance(&arm).unwrap();
    for f in [0.7, a.f_n, 4.0] {
        let amplitude = 1e-3;
        let (sys, z0) = rig.system(&arm, Excitation::Sine { amplitude, frequency: f }).unwrap();
        // 10 s lets the transient decay to e^(−ζ ω_n 10) < 1e-6; fit the last whole cycles.
        let (h, duration) = (1e-3, 10.0);
        let cycles = (2.0 * f).ceil();
        let t_fit = duration - cycles / f;
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let theta0 = z0[WHEEL];
        rig::run(&sys, &z0, duration, Integrator::Rk4 { h }, |s: &RigSample| {
            if s.t >= t_fit {
                let (sn, cs) = (std::f64::consts::TAU * f * s.t).sin_cos();
                let y = s.theta - theta0;
                (ss, sc, cc, ys, yc) = (ss + sn * sn, sc + sn * cs, cc + cs * cs, ys + y * sn, yc + y * cs);
            }
            Ok::<(), ()>(())
        })
        .unwrap()
        .unwrap();
        // Least squares y ≈ p sin + r cos.
        let det = ss * cc - sc * sc;
        let (p, r) = ((ys * cc - yc * sc) / det, (yc * ss - ys * sc) / det);
        let w = std::f64::consts::TAU * f;
        let (re, im) = (a.c_arm - a.j_tot * w * w, a.b_tot * w);
        let d = re * re + im * im;
        // θ = A Im[e^{jωt} / (re + j im)] = A (re sin − im cos)/d.
        let (p_lin, r_lin) = (amplitude * re / d, -amplitude * im / d);
        let gain = (p * p + r * r).sqrt();
        let gain_lin = (p_lin * p_lin + r_lin * r_lin).sqrt();
        let phase_err = (r.atan2(p) - r_lin.atan2(p_lin)).abs();
        assert!((gain - gain_lin).abs() < 1e-3 * gain_lin, "f = {f} Hz: gain {gain} vs {gain_lin}");
        assert!(phase_err < 1e-3, "f = {f} Hz: phase off by {phase_err} rad");
    }
}

/// The linearised stiffness three ways: the solver's linearisation; the
/// generated gravity stiffness and the posture tangent, c = Σ K v² − v_qᵀ K_g v_q − λᵀγ(v);
/// and J_arm = v_qᵀ M̄ v_q with v from the posture solver's own tangent.
#[test]
fn linearised_admittance_three_ways() {
    let arm = arm();
    for swa in [-60.0, 0.0, 45.0, 90.0] {
        let rig = Rig { swa_deg: swa, ..Rig::default() };
        let a = rig.admittance(&arm).unwrap();
        let q = arm.posture(swa).unwrap();
        let u = [f64::to_radians(swa)];
        let t = posture_tangent(&arm.model, &FREE, &q, &u, u::THETA, &Default::default()).unwrap();
        for k in 0..FREE.len() {
            assert!((t[k] - a.mode[k]).abs() < 1e-9 * t[k].abs().max(1.0), "mode {k} at {swa}°: {} vs {}", a.mode[k], t[k]);
        }
        let mut v = [0.0; NQ];
        for (k, &i) in FREE.iter().enumerate() {
            v[i] = t[k];
        }
        let (mut m, mut kg) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
        arm.model.mass_matrix(&q, &mut m);
        arm.model.gravity_stiffness(&q, &mut kg);
        let quad = |a: &[[f64; NQ]; NQ]| -> f64 { (0..NQ).map(|i| (0..NQ).map(|j| v[i] * a[i][j] * v[j]).sum::<f64>()).sum() };
        let k_joints: f64 = (0..NQ).map(|i| rig.impedance.stiffness[i][i] * v[i] * v[i]).sum();
        let c = k_joints - quad(&kg);
        assert!((a.j_arm - quad(&m)).abs() < 1e-12 * a.j_arm, "J_arm at {swa}°: {} vs {}", a.j_arm, quad(&m));
        assert!((a.c_arm - c).abs() < 1e-7 * a.c_arm, "c_arm at {swa}°: {} vs {c}", a.c_arm);
        let b: f64 = (0..NQ).map(|i| rig.impedance.damping[i][i] * v[i] * v[i]).sum();
        assert!((a.b_arm - b).abs() < 1e-9 * b, "b_arm at {swa}°: {} vs {b}", a.b_arm);
        assert!((a.c_joints - k_joints).abs() < 1e-12 * k_joints);
    }
    // The mirror: the shoulders are symmetric (−20°, 20°), so ±θ feel the same.
    let (l, r) = (
        Rig { swa_deg: -45.0, ..Rig::default() }.admittance(&arm).unwrap(),
        Rig { swa_deg: 45.0, ..Rig::default() }.admittance(&arm).unwrap(),
    );
    assert!((l.c_arm - r.c_arm).abs() < 1e-7 * r.c_arm && (l.j_arm - r.j_arm).abs() < 1e-12 * r.j_arm);
}

/// With a preload the hands carry λ ≠ 0 and its geometric stiffness −λᵀγ(v)
/// appears; checked against the path derivative of the reduced force.
#[test]
fn preload_stiffness_matches_the_path_derivative() {
    let arm = arm();
    let swa = 60.0;
    let rig = Rig { swa_deg: swa, preload: Preload::Profile, ..Rig::default() };
    let a = rig.admittance(&arm).unwrap();
    assert!(a.c_preload.abs() > 1e-3, "{a:?}");
    let (sys, _) = rig.system(&arm, Excitation::None).unwrap();
    // F(θ) = vᵀ f at the posture solved at θ (τ and the motor's bias as at θ0).
    let force_at = |deg: f64| -> f64 {
        let q = arm.posture(deg).unwrap();
        let z = sys.state(&q, &[deg.to_radians()]);
        let mut t = Terms::default();
        sys.terms(0.0, &z, &[0.0; 7], &mut t);
        let u = [deg.to_radians()];
        let tan = posture_tangent(&arm.model, &FREE, &q, &u, u::THETA, &Default::default()).unwrap();
        (0..FREE.len()).map(|k| tan[k] * t.force[k]).sum::<f64>() + t.force[WHEEL]
    };
    assert!(force_at(swa).abs() < 1e-9, "an equilibrium: F = {}", force_at(swa));
    let h = 1e-3;
    let c_path = -(force_at(swa + h) - force_at(swa - h)) / (2.0 * h.to_radians());
    assert!((a.c_arm - c_path).abs() < 1e-5 * a.c_arm, "{} vs {c_path}", a.c_arm);
}

/// The implicit midpoint and RK4 integrate the same rig run alike, and both
/// agree with Dormand–Prince at a tight tolerance.
#[test]
fn implicit_and_explicit_agree_on_the_rig() {
    let arm = arm();
    let (sys, z0) = Rig { swa_deg: -30.0, ..Rig::default() }.system(&arm, Excitation::Sine { amplitude: 0.5, frequency: 2.0 }).unwrap();
    let end = |integrator: Integrator| -> [f64; 7] {
        let (mut z, mut zd) = (z0, [0.0; 7]);
        simulate(&sys, 0.0, 2.0, &mut z, &mut zd, &RunOptions::new(integrator), |_| ControlFlow::Continue(())).unwrap();
        z
    };
    let rk4 = end(Integrator::Rk4 { h: 1e-3 });
    let mid = end(Integrator::ImplicitMidpoint { h: 1e-3 });
    let dp = end(Integrator::Dopri5 { rtol: 1e-12, atol: 1e-14, h_max: 1e-2 });
    let swing = (rk4[WHEEL] - z0[WHEEL]).abs();
    assert!(swing > 1e-3, "it moves: {swing}");
    for k in 0..7 {
        assert!((rk4[k] - dp[k]).abs() < 1e-9, "RK4 vs DOPRI5, coordinate {k}: {} vs {}", rk4[k], dp[k]);
        // Second order at ω h ≈ 0.013: a few 1e-5 of the motion.
        assert!(
            (mid[k] - dp[k]).abs() < 1e-4 * swing.max((z0[k] - dp[k]).abs()),
            "midpoint vs DOPRI5, coordinate {k}: {} vs {}",
            mid[k],
            dp[k]
        );
    }
}

/// A stiff joint impedance with an explicit step too large for it: the
/// solution blows up, and the run says so at the time it happens.
#[test]
fn a_step_too_large_is_an_error_with_its_time() {
    let arm = arm();
    let stiff = Impedance::symmetric([1e6, 1e6, 1e6], [0.0; 3]);
    let (sys, z0) = Rig { impedance: stiff, ..Rig::default() }.system(&arm, Excitation::THESIS).unwrap();
    let err = rig::run(&sys, &z0, 1.0, Integrator::Rk4 { h: 1e-2 }, |_| Ok::<(), ()>(())).unwrap().unwrap_err();
    let text = err.to_string();
    assert!(text.contains("at t = "), "{text}");
    // The same stiffness is stable with the implicit midpoint rule.
    let report = rig::run(&sys, &z0, 1.0, Integrator::ImplicitMidpoint { h: 1e-2 }, |_| Ok::<(), ()>(())).unwrap().unwrap();
    assert!(report.max_residual < 1e-9, "{report:?}");
}

/// The manoeuvre at a standstill is the sweep's statics; in motion its q̇ and
/// q̈ are the time derivatives of its postures, and its torques balance the
/// forward equations of motion with the hands' multipliers equal to the
/// spec §5 hand loads (a second formulation of the same dynamics).
#[test]
fn manoeuvre_inverse_dynamics() {
    let arm = arm();
    let m = Manoeuvre { amplitude_deg: 40.0, frequency_hz: 0.5, duration_s: 1.25, dt: 0.005 };
    let mut samples = Vec::new();
    let n = m
        .run(&arm, |s| {
            samples.push(*s);
            Ok::<(), ()>(())
        })
        .unwrap()
        .unwrap();
    assert_eq!(n, samples.len());
    assert_eq!(n, 251);
    let mut data = StaticsData::default();
    for s in &samples {
        let want = statics(&arm.params, &arm.model, &arm.posture(s.theta.to_degrees()).unwrap(), s.theta.to_degrees(), &mut data);
        for i in 0..NQ {
            assert!((s.tau_static[i] - want.tau[i]).abs() < 1e-9, "τ_static[{i}] at t = {}", s.t);
        }
    }
    // At the turning point t = 1/(4f) the wheel stands still, and so do the joints.
    let turn = samples.iter().find(|s| (s.t - 0.5).abs() < 1e-12).unwrap();
    assert!(turn.omega.abs() < 1e-12 && turn.qd.iter().all(|v| v.abs() < 1e-12));
    // q̇ against central differences of the postures.
    for w in samples.windows(3).step_by(10) {
        let (a, b, c) = (&w[0], &w[1], &w[2]);
        for i in 0..NQ {
            let fd = (c.q[i] - a.q[i]) / (c.t - a.t);
            assert!((b.qd[i] - fd).abs() < 2e-3 * (1.0 + b.qd[i].abs()), "q̇[{i}] at t = {}: {} vs {fd}", b.t, b.qd[i]);
        }
    }
    // The forward DAE with θ prescribed, the six arm joints free and the
    // manoeuvre's τ applied: z̈ must be the manoeuvre's q̈ and λ the spec §5 hand loads.
    struct Applied {
        tau: [f64; NQ],
        path: Manoeuvre,
    }
    impl Loads<NQ, NU> for Applied {
        fn inputs(&self, t: f64, u: &mut [f64; NU], ud: &mut [f64; NU], udd: &mut [f64; NU]) {
            (u[u::THETA], ud[u::THETA], udd[u::THETA]) = self.path.path(t);
        }
        fn forces(&self, _: f64, _: &[f64; NQ], _: &[f64; NQ], _: &[f64; NU], _: &[f64; NU], on_q: &mut [f64; NQ], _: &mut [f64; NU]) {
            *on_q = self.tau;
        }
    }
    for s in samples.iter().step_by(37) {
        let dofs = FREE.map(Dof::Coordinate);
        let sys: Multibody<'_, _, _, NQ, NU, NX, NC, 6> =
            Multibody::new(&arm.model, dofs, s.q, [s.theta], [0.0], Applied { tau: s.tau, path: m }).unwrap();
        let z = sys.state(&s.q, &[s.theta]);
        let zd = sys.rates(&s.qd, &[s.omega]);
        let mut t = Terms::default();
        sys.terms(s.t, &z, &zd, &mut t);
        let motion = accelerations(s.t, &t).unwrap();
        // q̈ from the constraint's acceleration level, through the inverse dynamics.
        let mut state = arm.start().unwrap();
        let (theta, omega, alpha) = m.path(s.t);
        let inv =
            arm.with_continuation(|c| solver::inverse::follow::<_, NQ, NU, NX, NC>(c, &mut state, s.t, theta, &[omega], &[alpha])).unwrap();
        for (k, &i) in FREE.iter().enumerate() {
            assert!((motion.zdd[k] - inv.qdd[i]).abs() < 1e-8 * (1.0 + inv.qdd[i].abs()), "q̈[{i}] at t = {}", s.t);
        }
        let hands = [s.f_rh, s.f_lh].concat();
        for r in 0..NC {
            assert!(
                (motion.lambda[r] + hands[r]).abs() < 1e-8 * (1.0 + hands[r].abs()),
                "λ[{r}] at t = {}: {} vs {}",
                s.t,
                motion.lambda[r],
                -hands[r]
            );
        }
    }
}

/// A manoeuvre beyond the hands' reach stops at the first sample past it, and says when.
#[test]
fn a_manoeuvre_out_of_reach_is_an_error_at_its_time() {
    let arm = arm();
    let m = Manoeuvre { amplitude_deg: 150.0, frequency_hz: 0.5, duration_s: 2.0, dt: 0.01 };
    let mut last = 0.0;
    let err = m
        .run(&arm, |s| {
            last = s.t;
            Ok::<(), ()>(())
        })
        .unwrap()
        .unwrap_err();
    match err {
        ManoeuvreError::Unreachable { t, swa_deg, last_deg } => {
            assert!((t - last - 0.01).abs() < 1e-12, "stops at the first sample past the reach: {t} after {last}");
            assert!(swa_deg > last_deg && last_deg > 90.0, "{swa_deg} {last_deg}");
            assert!((m.path(t).0.to_degrees() - swa_deg).abs() < 1e-9);
        }
        other => panic!("{other}"),
    }
}

/// The energy of the Multibody adapter is the generated potential plus the
/// loads': at a displaced state, ½ Σ K (q − q₀)² − τ₀ · (q − q₀) − bias θ on top of gravity's V.
#[test]
fn rig_potential_is_gravity_plus_springs() {
    let arm = arm();
    let rig = Rig { swa_deg: 30.0, preload: Preload::Profile, ..Rig::default() };
    let (sys, z0) = rig.system(&arm, Excitation::None).unwrap();
    let z: [f64; 7] = std::array::from_fn(|k| z0[k] + 0.01 * (k as f64 + 1.0));
    let c = sys.configuration(0.0, &z, &[0.0; 7]);
    let l = &sys.loads;
    let springs: f64 = (0..NQ)
        .map(|i| {
            let d = c.q[i] - l.q0[i];
            0.5 * l.impedance.stiffness[i][i] * d * d - l.tau0[i] * d
        })
        .sum();
    assert!(l.bias != 0.0 && springs != 0.0, "both parts are exercised");
    let want = arm.model.potential_energy(&c.q) + springs - l.bias * c.u[u::THETA];
    let v = sys.potential(0.0, &z).unwrap();
    assert!((v - want).abs() < 1e-12 * want.abs().max(1.0), "{v} vs {want}");
}

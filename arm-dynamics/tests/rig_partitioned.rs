//! The rig by generalized coordinate partitioning (`Integrator::PartitionedRk4`
//! and the Adams methods, `Integrator::PartitionedAdams`, θ independent)
//! against the index-1 RK4 with projection: both against a
//! converged reference over the thesis's 20 s sweep, their order, the same
//! limit, the energy of the free, undamped arm, and CasADi's IDAS on the same
//! equations (the fixture `arm-dynamics/tests/fixtures/rig_casadi.csv`, written by `bench/peers/rig.py`).

use std::ops::ControlFlow;

use arm_dynamics::experiments::rig::{self, Excitation, Rig, WHEEL};
use arm_dynamics::model::generated::{NC, NQ, NU};
use arm_dynamics::model::impedance::Impedance;
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use solver::dynamics::{Integrator, RunOptions, simulate};
use solver::multibody::Loads;

/// What is compared, every 1 ms: θ, the torque of the hands on the wheel and
/// the six joint torques of the impedance, τ₀ − K (q − q₀) − B q̇.
#[derive(Clone, Copy, Debug)]
struct Row {
    theta: f64,
    m_driver: f64,
    tau: [f64; 6],
}

/// The thesis's sweep at SWA 30° (the bench's rig), sampled every 1 ms
/// whatever the step (a whole number of steps per millisecond).
fn sweep(arm: &Arm, integrator: Integrator, duration: f64) -> Vec<Row> {
    let rig = Rig { swa_deg: 30.0, ..Rig::default() };
    let (sys, z0) = rig.system(arm, Excitation::THESIS).unwrap();
    let h = integrator.fixed_step().expect("a fixed-step method");
    let every = (1e-3 / h).round() as usize;
    let mut rows = Vec::new();
    let mut k = 0;
    let (mut z, mut zd) = (z0, [0.0; 7]);
    simulate(&sys, 0.0, duration, &mut z, &mut zd, &RunOptions::new(integrator).without_energy(), |s| {
        if k % every == 0 {
            let c = sys.configuration(s.t, s.z, s.zd);
            let (mut on_q, mut on_u) = ([0.0; NQ], [0.0; NU]);
            sys.loads.forces(s.t, &c.q, &c.qd, &c.u, &c.ud, &mut on_q, &mut on_u);
            let m_driver = -(0..NC).map(|r| s.terms.jac[r][WHEEL] * s.motion.lambda[r]).sum::<f64>();
            let tau = std::array::from_fn(|i| match rig::DOFS[i] {
                solver::multibody::Dof::Coordinate(j) => on_q[j],
                _ => unreachable!(),
            });
            rows.push(Row { theta: s.z[WHEEL], m_driver, tau });
        }
        k += 1;
        ControlFlow::Continue(())
    })
    .unwrap();
    rows
}

/// The largest differences of θ, m_driver and the joint torques.
fn max_error(a: &[Row], b: &[Row]) -> (f64, f64, f64) {
    assert_eq!(a.len(), b.len());
    let mut e = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        e.0 = e.0.max((x.theta - y.theta).abs());
        e.1 = e.1.max((x.m_driver - y.m_driver).abs());
        e.2 = x.tau.iter().zip(&y.tau).fold(e.2, |m, (p, q)| m.max((p - q).abs()));
    }
    e
}

/// Over the 20 s of the thesis's sweep: each method at 1 ms and 0.5 ms
/// against its own run at 1/8 ms (the reference; RK4's error there is
/// 8⁴ ≈ 4000 times below that at 1 ms). Both are fourth order: halving the
/// step divides the error by 16 (12…20 allowed; measured by `rig-run` on θ:
/// 1.73e-10 → 1.17e-11 rad, 14.7×, partitioned; 1.65e-10 → 1.19e-11 rad,
/// 13.9×, RK4). The two references agree to 1e-11 rad (measured 4.7e-12:
/// the level of the two methods' 1e-12 constraint tolerances over 20 s,
/// 3 % of either error at 1 ms), so both converge to the same solution, and
/// the partitioned method is as accurate as the index-1 RK4 at the same step
/// (within 2× either way). The joint torques' error is printed, not bounded.
#[test]
fn both_methods_converge_to_one_solution_over_the_sweep() {
    let arm = Arm::new(Params::default());
    let d = 20.0;
    let part = |h| sweep(&arm, rig::partitioned(h), d);
    let full = |h| sweep(&arm, Integrator::Rk4 { h }, d);
    let (p_ref, f_ref) = (part(1.25e-4), full(1.25e-4));
    let refs = max_error(&p_ref, &f_ref);
    let (p1, p2) = (max_error(&part(1e-3), &p_ref), max_error(&part(5e-4), &p_ref));
    let (f1, f2) = (max_error(&full(1e-3), &f_ref), max_error(&full(5e-4), &f_ref));
    eprintln!("MEASURE refs {refs:?}\n partitioned 1ms {p1:?} 0.5ms {p2:?}\n rk4 1ms {f1:?} 0.5ms {f2:?}");
    for (name, e1, e2) in [("partitioned", p1, p2), ("rk4", f1, f2)] {
        let ratio = e1.0 / e2.0;
        assert!((12.0..20.0).contains(&ratio), "{name}: θ error {e1:?} at 1 ms, {e2:?} at 0.5 ms: ratio {ratio}");
    }
    assert!(refs.0 < 1e-11, "the references differ by {refs:?}: {p1:?}, {f1:?}");
    assert!(p1.0 < 2.0 * f1.0 && f1.0 < 2.0 * p1.0, "θ error at 1 ms: partitioned {p1:?}, rk4 {f1:?}");
}

/// The Adams methods on the same 20 s against the partitioned RK4's 1/8 ms
/// reference: at 1 ms, Adams–Bashforth–Moulton of order 8 (two solves a
/// step) is within the references' own agreement (1e-11; measured 4.7e-12
/// rad, RK4 1.73e-10), Adams–Bashforth of order 8 (one solve) under a quarter
/// of RK4's error (measured 2.3e-11); order 5 falls by 2⁵ from 1 to 0.5 ms
/// (24…40 allowed), so the rig runs in the methods' asymptotic range and the
/// high orders' accuracy is the method's, not the reference's.
#[test]
fn the_adams_methods_meet_rk4s_error_with_fewer_solves() {
    let arm = Arm::new(Params::default());
    let d = 20.0;
    let reference = sweep(&arm, rig::partitioned(1.25e-4), d);
    let error = |integrator| max_error(&sweep(&arm, integrator, d), &reference);
    let rk4 = error(rig::partitioned(1e-3));
    let (pece, pe) = (error(rig::adams(1e-3, 8, true)), error(rig::adams(1e-3, 8, false)));
    let (coarse, fine) = (error(rig::adams(1e-3, 5, true)), error(rig::adams(5e-4, 5, true)));
    eprintln!("MEASURE rk4 {rk4:?}\n abm8 {pece:?}\n ab8 {pe:?}\n abm5 1 ms {coarse:?} 0.5 ms {fine:?}");
    assert!(pece.0 < 1e-11, "ABM8 {pece:?} against RK4 {rk4:?}");
    assert!(pe.0 < 0.25 * rk4.0, "AB8 {pe:?} against RK4 {rk4:?}");
    let ratio = coarse.0 / fine.0;
    assert!((24.0..40.0).contains(&ratio), "ABM5: {coarse:?} at 1 ms, {fine:?} at 0.5 ms: ratio {ratio}");
}

/// No joint torques, no wheel damping, no motor (the free wheel of
/// `arm_dynamics.rs`): a conservative system of one degree of freedom,
/// released from 20° with the arms at rest; over 10 s at 1 ms the energy
/// drifts by less than 1e-6 of the largest kinetic energy (the bound of the
/// RK4 test `the_free_wheel_conserves_energy_and_holds_the_hands`; this one
/// has not yet been run), with the hands held to the Newton tolerance.
#[test]
fn the_partitioned_free_wheel_conserves_energy() {
    let arm = Arm::new(Params::default());
    let rig = Rig {
        swa_deg: 20.0,
        wheel_damping: 0.0,
        impedance: Impedance { stiffness: [[0.0; NQ]; NQ], damping: [[0.0; NQ]; NQ] },
        ..Rig::default()
    };
    let (mut sys, z0) = rig.system(&arm, Excitation::None).unwrap();
    sys.loads.tau0 = [0.0; NQ];
    let run = |integrator| {
        let (mut z, mut zd) = (z0, [0.0; 7]);
        let mut theta = (f64::INFINITY, f64::NEG_INFINITY);
        let report = simulate(&sys, 0.0, 10.0, &mut z, &mut zd, &RunOptions::new(integrator), |s| {
            theta = (theta.0.min(s.z[WHEEL]), theta.1.max(s.z[WHEEL]));
            ControlFlow::Continue(())
        })
        .unwrap();
        (report, theta)
    };
    let (p, theta) = run(rig::partitioned(1e-3));
    let (f, _) = run(Integrator::Rk4 { h: 1e-3 });
    eprintln!("MEASURE energy partitioned {} rk4 {} {p:?}", p.relative_energy_error(), f.relative_energy_error());
    assert!(theta.1 - theta.0 > 0.1, "the wheel swings: θ in {theta:?}");
    assert!(p.max_residual <= 1e-12, "{p:?}");
    assert!(p.relative_energy_error() < 1e-6, "{p:?}");
}

/// CasADi's IDAS at rtol 1e-11 on the same equations, derived apart from
/// model-gen (`bench/peers/rig.py`, the index-1 DAE with the algebraic z̈
/// and λ): θ and m_driver at every 0.5 s of the sweep against the
/// partitioned RK4 at 1 ms, within 1e-8 rad and 2e-9 N·m. rig.py measured
/// IDAS at rtol 1e-11 against the Rust reference (1/8 ms) at every 1 ms:
/// 2.6e-9 rad and 4.2e-10 N·m, IDAS's own error (the Rust methods at 1 ms
/// are 1.7e-10 rad from that reference).
#[test]
fn casadi_idas_on_the_same_equations_agrees() {
    let text = include_str!("fixtures/rig_casadi.csv");
    let mut rows = text.lines().filter(|l| !l.starts_with('#')).skip(1).map(|l| {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
        (v[0], v[1], v[2])
    });
    let arm = Arm::new(Params::default());
    let ours = sweep(&arm, rig::partitioned(1e-3), 20.0);
    let (mut e_theta, mut e_m, mut n) = (0.0f64, 0.0f64, 0);
    for (t, theta, m_driver) in rows.by_ref() {
        let k = (t / 1e-3).round() as usize;
        e_theta = e_theta.max((ours[k].theta - theta).abs());
        e_m = e_m.max((ours[k].m_driver - m_driver).abs());
        n += 1;
    }
    assert_eq!(n, 41, "a row every 0.5 s");
    assert!(e_theta < 1e-8, "θ against CasADi: {e_theta}");
    assert!(e_m < 2e-9, "m_driver against CasADi: {e_m}");
}

/// The rig's system with Φ_z's pattern hidden: the partitioned method then
/// factorises Φ_u as one dense 6 × 6 block.
struct Dense<'s, S>(&'s S);

impl<S: solver::dynamics::Dae<7, NC>> solver::dynamics::Dae<7, NC> for Dense<'_, S> {
    fn terms(&self, t: f64, z: &[f64; 7], zd: &[f64; 7], out: &mut solver::dynamics::Terms<7, NC>) {
        self.0.terms(t, z, zd, out)
    }

    fn constraints(&self, t: f64, z: &[f64; 7], out: &mut solver::dynamics::ConstraintTerms<7, NC>) {
        self.0.constraints(t, z, out)
    }
}

/// Φ_u factorised as the two hands' 3 × 3 blocks (the model's pattern, as
/// `driver-arm rig --method partitioned` runs) against one dense 6 × 6 LU:
/// the same pivots and values, so the 2 s log (z, ż and λ at every step)
/// is the same to the bit.
#[test]
fn the_hands_blocks_give_the_dense_partitioned_run_to_the_bit() {
    use solver::dynamics::Dae;
    let arm = Arm::new(Params::default());
    let rig = Rig { swa_deg: 30.0, ..Rig::default() };
    let (sys, z0) = rig.system(&arm, Excitation::THESIS).unwrap();
    let pattern = sys.jacobian_pattern().expect("the generated model gives C_q's pattern");
    // Over the six arm coordinates (the wheel, the last, is independent) the hands' rows fall in two 3 × 3 blocks.
    let blocks = solver::blocks::Blocks::<NC>::from_pattern(
        pattern.iter().enumerate().flat_map(|(r, row)| (0..6).filter(move |&c| row[c]).map(move |c| (r, c))),
    );
    assert_eq!(blocks.sizes(), vec![3, 3], "{pattern:?}");
    assert!(Dense(&sys).jacobian_pattern().is_none());
    let (blocked, whole) = (partitioned_log(&sys, z0), partitioned_log(&Dense(&sys), z0));
    assert_eq!(blocked.len(), 2001);
    assert!(blocked == whole, "the logs differ");
}

/// z, ż and λ at every 1 ms step of a 2 s partitioned run from rest at z₀.
fn partitioned_log<S: solver::dynamics::Dae<7, NC>>(sys: &S, z0: [f64; 7]) -> Vec<([f64; 7], [f64; 7], [f64; NC])> {
    let opts = RunOptions::new(rig::partitioned(1e-3)).without_energy();
    let (mut z, mut zd) = (z0, [0.0; 7]);
    let mut out = Vec::new();
    simulate(sys, 0.0, 2.0, &mut z, &mut zd, &opts, |x| {
        out.push((*x.z, *x.zd, x.motion.lambda));
        ControlFlow::Continue(())
    })
    .unwrap();
    out
}

//! The arm with free shoulder abductions (issue 14): its admittance at the
//! wheel by static condensation, against the equilibrium solved either side
//! of the angle (a second formulation) and against the eight-hinge arm as
//! the abductions stiffen.

// Component-wise comparisons read best indexed.
#![allow(clippy::needless_range_loop)]

use arm_dynamics::experiments::rig::{Equilibrium, Rig};
use arm_dynamics::model::generated::{Model, NPX, NQ, q};
use arm_dynamics::model::impedance::Impedance;
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::redundant::{ALL, PostureLaw, free_abduction, with_abduction};
use arm_dynamics::model::statics::statics_with_torque;
use solver::equilibrium::{Energy, Springs, solve_equilibrium};
use solver::model::{Constraints, MassProperties, StaticsData};
use solver::newton::NewtonOptions;

/// The free-abduction equilibrium at `swa` and the rig's equilibrium there (no preload).
fn equilibrium(arm: &Arm, impedance: &Impedance, swa: f64) -> Equilibrium {
    let (q0, _) = free_abduction(arm, &impedance.stiffness, PostureLaw::Equilibrium, &[0.0, swa]).unwrap()[1].unwrap();
    let mut data = StaticsData::default();
    let tau0 = statics_with_torque(&arm.params, &arm.model, &q0, swa, 0.0, &mut data).tau;
    Equilibrium { q0, tau0, m_str: 0.0 }
}

/// c_arm and the static mode against a second formulation: hold the springs
/// K about (q₀, τ₀) and solve the constrained equilibrium at θ₀ ± h with the
/// KKT solver; the torque that holds the wheel there is λᵀ C_θ (the hands
/// push the rim with λ), so c_arm = d(λᵀ C_θ)/dθ, and the mode the joints
/// follow is dq/dθ. J_arm is then vᵀ M̄ v with that mode.
#[test]
fn the_condensed_admittance_is_the_derivative_of_the_equilibrium() {
    let arm = Arm::new(Params::default());
    let impedance = with_abduction(Impedance::default());
    for swa in [-50.0, 20.0, 70.0] {
        let eq = equilibrium(&arm, &impedance, swa);
        let rig = Rig { swa_deg: swa, impedance, ..Rig::default() };
        let a = rig.admittance_free_abduction(&arm, &eq).unwrap();
        let springs = Springs { stiffness: impedance.stiffness, rest: eq.q0, rest_torque: eq.tau0 };
        let energy = Energy::<Model, NQ, NPX, 0> { model: &arm.model, springs: &springs, loads: [] };
        let hold = |theta: f64| -> (f64, [f64; NQ]) {
            let (mut q, mut lambda) = (eq.q0, [0.0; 6]);
            solve_equilibrium::<_, NQ, 1, 6, NPX, 0, NQ, 14>(energy, &ALL, &mut q, &mut lambda, &[theta], &NewtonOptions::default())
                .unwrap();
            let mut c_u = [[0.0; 1]; 6];
            arm.model.constraint_input_jacobian(&q, &[theta], &mut c_u);
            ((0..6).map(|i| lambda[i] * c_u[i][0]).sum(), q)
        };
        let (theta0, h) = (f64::to_radians(swa), 1e-5);
        let ((mp, qp), (mm, qm)) = (hold(theta0 + h), hold(theta0 - h));
        let c_fd = (mp - mm) / (2.0 * h);
        assert!((a.c_arm - c_fd).abs() <= 1e-6 * c_fd.abs(), "SWA {swa}: c_arm {} vs {c_fd}", a.c_arm);
        let mode_fd: [f64; NQ] = std::array::from_fn(|i| (qp[i] - qm[i]) / (2.0 * h));
        for i in 0..NQ {
            assert!((a.joint_mode[i] - mode_fd[i]).abs() <= 1e-6, "SWA {swa}: mode[{i}] {} vs {}", a.joint_mode[i], mode_fd[i]);
        }
        let mut m = [[0.0; NQ]; NQ];
        arm.model.mass_matrix(&eq.q0, &mut m);
        let j: f64 = (0..NQ).map(|i| mode_fd[i] * (0..NQ).map(|k| m[i][k] * mode_fd[k]).sum::<f64>()).sum();
        assert!((a.j_arm - j).abs() <= 1e-6 * j, "SWA {swa}: J_arm {} vs {j}", a.j_arm);
        assert!(a.joint_mode[q::ALPHA1].abs() > 1e-4, "the abductions follow the wheel");
    }
}

/// As the abductions' springs stiffen, the free-abduction arm becomes the
/// eight-hinge one: c_arm's difference falls as 1/K_α.
#[test]
fn stiff_abductions_give_the_eight_hinge_admittance() {
    let arm = Arm::new(Params::default());
    let swa = 45.0;
    let eight = Rig { swa_deg: swa, ..Rig::default() }.admittance(&arm).unwrap();
    let gap = |k_alpha: f64| {
        let mut impedance = with_abduction(Impedance::default());
        for a in [q::ALPHA1, q::ALPHA4] {
            impedance.stiffness[a][a] = k_alpha;
        }
        let eq = equilibrium(&arm, &impedance, swa);
        let a = Rig { swa_deg: swa, impedance, ..Rig::default() }.admittance_free_abduction(&arm, &eq).unwrap();
        ((a.c_arm - eight.c_arm) / eight.c_arm, (a.j_arm - eight.j_arm) / eight.j_arm)
    };
    let (soft, stiff) = (gap(1e4), gap(1e6));
    assert!(soft.0.abs() < 1e-2 && soft.0.abs() > 1e-7, "{soft:?}");
    let ratio = soft.0 / stiff.0;
    assert!((60.0..160.0).contains(&ratio), "c_arm's gap falls as 1/K_α: {soft:?} {stiff:?} ratio {ratio}");
    assert!(stiff.1.abs() < 1e-5, "J_arm: {stiff:?}");
}

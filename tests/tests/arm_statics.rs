//! The arm on the wheel: posture, joint torques and reactions against the
//! spec's worked sweep row, against each other (τ_i = e_iᵀ M_P), under mirror
//! symmetry, and along the branch.

use arm_dynamics::experiments::sweep::{HEADER, Row};
use arm_dynamics::model::generated::{self as arm, NQ, q};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::{Arm, natural_branch};
use arm_dynamics::model::statics::{JOINTS, statics};
use model_check::check::assert_close;
use solver::model::StaticsData;
use tests::worked;

fn row_at(arm: &Arm, swa_deg: f64) -> Row {
    let q = arm.posture(swa_deg).unwrap_or_else(|e| panic!("{e}"));
    let mut data = StaticsData::default();
    Row { swa_deg, q, statics: statics(&arm.params, &arm.model, &q, swa_deg, &mut data) }
}

/// The worked sweep row (α = ∓20°, SWA 30°) of an independent implementation of the spec.
#[test]
fn the_worked_sweep_row() {
    let v = worked::values();
    let want = &v["sweep_row"]["row"];
    let arm = Arm::new(Params::default());
    let got = row_at(&arm, 30.0).values();
    let names: Vec<&str> = HEADER.split(',').collect();
    let want: Vec<f64> = names.iter().map(|n| worked::num(&want[*n])).collect();
    // The posture is solved to a residual of 1e-12 m, so angles agree to about
    // 1e-11. Each quantity is compared as a whole (q, τ, each force and moment),
    // so that an entry that is zero up to rounding (elbow M_x ≈ 1e-16) is
    // measured against its vector.
    let groups = [(0, 2), (2, 10), (10, 18), (18, 21), (21, 24), (24, 27), (27, 30), (30, 33), (33, 36), (36, 39), (39, 42)];
    for (a, b) in groups {
        assert_close(&names[a..b].join(","), &got[a..b], &want[a..b], 1e-9);
    }
}

/// τ_i = e_iᵀ M_P: the torque of each coordinate equals the reaction moment
/// at its joint about its world axis (two formulations of spec §5).
#[test]
fn torques_equal_the_reaction_moments_about_the_joint_axes() {
    let arm = Arm::new(Params::default());
    for swa in [-60.0, -25.0, 0.0, 10.0, 45.0, 60.0] {
        let row = row_at(&arm, swa);
        let mut axes = [[0.0; 3]; NQ];
        arm::joint_axes(&arm.model, &row.q, &mut axes);
        let mut data = StaticsData::default();
        arm::statics(&arm.model, &row.q, &[swa.to_radians()], &mut data);
        for (j, (body, name)) in JOINTS.iter().enumerate() {
            let r = &data.rotations[*body];
            let local = row.statics.reactions[j].moment;
            // Back to the world frame: M = R M_local.
            let world: Vec<f64> = (0..3).map(|i| r[i][0] * local[0] + r[i][1] * local[1] + r[i][2] * local[2]).collect();
            for &i in arm::DESCRIPTION.bodies[*body].coordinates {
                let e = axes[i];
                let about = e[0] * world[0] + e[1] * world[1] + e[2] * world[2];
                assert_close(&format!("{name}: τ_{} at {swa}°", arm::COORDINATES[i]), &[row.statics.tau[i]], &[about], 1e-12);
            }
        }
    }
}

/// Mirroring the driver in the plane y = l1/2 maps the left arm at θ onto the
/// right arm at −θ: β4(θ) = β1(−θ), β3(θ) = β2(−θ), γ3(θ) = −γ2(−θ), with the
/// torques mirrored likewise (α about x and γ about z change sign).
#[test]
fn left_and_right_are_mirror_images() {
    for (a1, a4) in [(0.0, 0.0), (-10.0, 10.0), (-20.0, 20.0)] {
        let arm = Arm::new(Params::default().with_shoulders(a1, a4));
        for swa in [5.0, 20.0, 40.0, 60.0] {
            let (l, r) = (row_at(&arm, swa), row_at(&arm, -swa));
            let pairs = [(q::BETA4, q::BETA1, 1.0), (q::BETA3, q::BETA2, 1.0), (q::GAMMA3, q::GAMMA2, -1.0), (q::ALPHA4, q::ALPHA1, -1.0)];
            for (left, right, sign) in pairs {
                assert_close("mirrored angle", &[l.q[left]], &[sign * r.q[right]], 1e-10);
                assert_close("mirrored torque", &[l.statics.tau[left]], &[sign * r.statics.tau[right]], 1e-9);
            }
            // Reactions: the left shoulder at θ against the right shoulder at −θ, y mirrored.
            let (fl, fr) = (l.statics.reactions[2].force, r.statics.reactions[0].force);
            assert_close("mirrored force", &fl, &[fr[0], -fr[1], fr[2]], 1e-9);
        }
    }
}

/// Along −90°…90° the branch is continuous: every posture satisfies the
/// constraints to 1e-12, stays on the natural branch, and moves by a bounded
/// amount per degree.
#[test]
fn the_branch_is_continuous_from_minus_90_to_90() {
    for (a1, a4) in [(0.0, 0.0), (-10.0, 10.0), (-20.0, 20.0)] {
        let arm = Arm::new(Params::default().with_shoulders(a1, a4));
        let grid = solver::sweep::grid(-90.0, 90.0, 0.5);
        let mut last: Option<(f64, [f64; NQ])> = None;
        let mut solved = 0;
        let summary = arm
            .sweep(&grid, |swa, r| -> Result<(), ()> {
                let Ok(q) = r else { return Ok(()) };
                solved += 1;
                let mut c = [0.0; 6];
                arm::constraints(&arm.model, q, &[swa.to_radians()], &mut c);
                assert!(c.iter().all(|v| v.abs() <= 1e-12), "residual {c:?} at {swa}°");
                assert!(natural_branch(&arm.model, q), "off the branch at {swa}°");
                if let Some((prev, pq)) = last {
                    if (swa - prev - 0.5).abs() < 1e-9 {
                        let jump = q.iter().zip(&pq).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
                        assert!(jump < 0.05, "a jump of {jump} rad between {prev}° and {swa}°");
                    }
                }
                last = Some((swa, *q));
                Ok(())
            })
            .unwrap()
            .unwrap();
        assert_eq!(summary.solved, solved);
        // The spec's study range is reachable for every shoulder setting.
        let (lo, hi) = summary.reached.unwrap();
        assert!(lo <= -60.0 && hi >= 60.0, "reached {lo}°..{hi}° for ({a1}, {a4})");
    }
}

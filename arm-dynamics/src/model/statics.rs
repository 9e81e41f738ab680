//! Loads, static joint torques and joint reactions of the arm on the wheel (spec §5).
//!
//! The driver turns the wheel with M_str(θ) = M_max θ/θ_max (thesis appendix
//! A-4), pushing each grip point along its tangent with M_str/(2 r_sw); the
//! wheel pushes back on each hand with
//!
//! ```text
//! F_rh = −(M_str / 2 r_sw) t̂_R        F_lh = −(M_str / 2 r_sw) t̂_L        t̂ = (dp/dθ)/r_sw = −C_θ/r_sw
//! ```
//!
//! With gravity m_k g at every CoM, the joint torques the muscles supply are
//! τ = −Q_ext = −(Q_g + J_Cᵀ F_rh + J_Dᵀ F_lh) (thesis eq. 12, 28–32), and the
//! reactions at the shoulders A, F and elbows B, E are those of
//! [`solver::statics::joint_reactions`]: forces in the world frame, moments in
//! the upper-arm frame (shoulders) and forearm frame (elbows), R_bᵀ M_P.

use solver::model::StaticsData;
use solver::statics::{PointLoad, Reaction, add_generalized_force, joint_reactions};

use crate::model::generated::{self as arm, NB, NC, NPX, NQ, NU, NX, body, constraint_row, point, u};
use crate::model::params::Params;

/// The joints reported, in the order of spec §8: (body whose joint it is, name).
pub const JOINTS: [(usize, &str); 4] =
    [(body::UPPER_ARM_R, "shoulder_r"), (body::FOREARM_R, "elbow_r"), (body::UPPER_ARM_L, "shoulder_l"), (body::FOREARM_L, "elbow_l")];

/// The static state of the arm at one posture.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Statics {
    /// The driver torque M_str at this angle [N·m].
    pub m_str: f64,
    /// The reaction force of the wheel on the right hand [N, world].
    pub f_rh: [f64; 3],
    /// The reaction force of the wheel on the left hand [N, world].
    pub f_lh: [f64; 3],
    /// τ, one per coordinate [N·m].
    pub tau: [f64; NQ],
    /// The reactions at A, B, F, E: forces in the world frame \[N\], moments
    /// in the frame of the body whose joint it is [N·m].
    pub reactions: [Reaction; 4],
}

/// M_str(θ) = M_max θ/θ_max, with θ in degrees (so that grid angles give round torques).
pub fn driver_torque(p: &Params, swa_deg: f64) -> f64 {
    p.m_max * swa_deg / p.theta_max_deg
}

/// The static torques and reactions at posture `q` and steering wheel angle
/// `swa_deg` (degrees). `data` is scratch for the statics kernel.
pub fn statics(p: &Params, model: &arm::Model, q: &[f64; NQ], swa_deg: f64, data: &mut StaticsData<NQ, NU, NX, NPX, NC, NB>) -> Statics {
    statics_with_torque(p, model, q, swa_deg, driver_torque(p, swa_deg), data)
}

/// [`statics`] with a driver torque `m_str` [N·m] other than the profile's
/// (the rig's preload, or none).
pub fn statics_with_torque(
    p: &Params,
    model: &arm::Model,
    q: &[f64; NQ],
    swa_deg: f64,
    m_str: f64,
    data: &mut StaticsData<NQ, NU, NX, NPX, NC, NB>,
) -> Statics {
    arm::statics(model, q, &[swa_deg.to_radians()], data);
    // F = −(M_str / 2r) t̂ with t̂ = −C_θ / r: F = (M_str / 2r²) C_θ.
    let k = m_str / (2.0 * p.r_sw * p.r_sw);
    let force = |rows: [usize; 3]| rows.map(|r| k * data.c_u[r][u::THETA]);
    let f_rh = force([constraint_row::HAND_R_X, constraint_row::HAND_R_Y, constraint_row::HAND_R_Z]);
    let f_lh = force([constraint_row::HAND_L_X, constraint_row::HAND_L_Y, constraint_row::HAND_L_Z]);
    // Point i is rows 3i..3i + 3 of the point kernels.
    let rows = |i: usize| 3 * i..3 * i + 3;
    let mut q_ext = data.gravity;
    add_generalized_force(&mut q_ext, &data.point_jacobians[rows(point::HAND_R)], &f_rh);
    add_generalized_force(&mut q_ext, &data.point_jacobians[rows(point::HAND_L)], &f_lh);
    let tau = q_ext.map(|v| -v);

    let mut loads = [PointLoad { body: 0, at: [0.0; 3], force: [0.0; 3] }; NB + 2];
    let masses = [model.m1, model.m2, model.m3, model.m4, model.m5];
    for (b, (load, mass)) in loads.iter_mut().zip(masses).enumerate() {
        *load = PointLoad { body: b, at: [data.x[3 * b], data.x[3 * b + 1], data.x[3 * b + 2]], force: [0.0, 0.0, -mass * model.g] };
    }
    let at = |i: usize| [data.points[3 * i], data.points[3 * i + 1], data.points[3 * i + 2]];
    loads[NB] = PointLoad { body: body::FOREARM_R, at: at(point::HAND_R), force: f_rh };
    loads[NB + 1] = PointLoad { body: body::FOREARM_L, at: at(point::HAND_L), force: f_lh };
    let all = joint_reactions(&PARENTS, &data.origins, &loads);
    let reactions = JOINTS.map(|(b, _)| {
        let r = &data.rotations[b];
        let m = all[b].moment;
        // R_bᵀ M: the moment in the body's frame.
        let local = [0, 1, 2].map(|i| r[0][i] * m[0] + r[1][i] * m[1] + r[2][i] * m[2]);
        Reaction { force: all[b].force, moment: local }
    });
    Statics { m_str, f_rh, f_lh, tau, reactions }
}

/// The body tree of the model.
const PARENTS: [Option<usize>; NB] = {
    let mut p = [None; NB];
    let mut b = 0;
    while b < NB {
        p[b] = arm::DESCRIPTION.bodies[b].parent;
        b += 1;
    }
    p
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::generated::q;

    #[test]
    fn the_tree_is_that_of_the_topology() {
        let mut want = [None; NB];
        want[body::UPPER_ARM_R] = Some(body::GIRDLE);
        want[body::FOREARM_R] = Some(body::UPPER_ARM_R);
        want[body::UPPER_ARM_L] = Some(body::GIRDLE);
        want[body::FOREARM_L] = Some(body::UPPER_ARM_L);
        assert_eq!(PARENTS, want);
        // The hands are on the forearms their loads are put on.
        assert_eq!([point::HAND_R, point::HAND_L].map(|i| arm::DESCRIPTION.points[i].body), [body::FOREARM_R, body::FOREARM_L]);
    }

    /// All angles zero (upper arms down, forearms forward), no wheel torque:
    /// only the forearm weights pull, at cg3 in front of the shoulder and elbow.
    #[test]
    fn gravity_moments_by_hand() {
        let p = Params::default();
        let m = p.model();
        let mut data = StaticsData::default();
        let s = statics(&p, &m, &[0.0; NQ], 0.0, &mut data);
        let (w3, w5) = (p.m3 * p.g, p.m5 * p.g);
        // About the shoulder's y axis (the axis of β1 at q = 0) the forearm weight at
        // r = (cg3, 0, −l2) has the moment (r × F)_y = cg3 m3 g, so τ_β1 = −Q_β1 = −cg3 m3 g.
        let want_beta1 = -p.cg3 * w3;
        assert!((s.tau[q::BETA1] - want_beta1).abs() < 1e-12, "{} vs {want_beta1}", s.tau[q::BETA1]);
        assert!((s.tau[q::BETA2] - want_beta1).abs() < 1e-12, "the elbow β2 carries the same moment");
        assert!((s.tau[q::BETA4] + p.cg5 * w5).abs() < 1e-12 && (s.tau[q::BETA3] + p.cg5 * w5).abs() < 1e-12);
        for i in [q::ALPHA1, q::ALPHA4, q::GAMMA2, q::GAMMA3] {
            assert!(s.tau[i].abs() < 1e-12, "τ[{i}] = {}", s.tau[i]);
        }
        // The shoulder carries the whole arm's weight.
        assert!((s.reactions[0].force[2] - (p.m2 + p.m3) * p.g).abs() < 1e-12);
        assert!((s.reactions[1].force[2] - p.m3 * p.g).abs() < 1e-12);
    }
}

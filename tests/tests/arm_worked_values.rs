//! The driver-arm kernels against the worked values of the spec
//! (`tests/fixtures/worked-values.json`, computed by an independent
//! implementation of the spec, `docs/spec.md` §9): one evaluation at a given
//! (q, q̇, SWA), to 1e-12 relative.

use arm_dynamics::model::generated::{self as arm, NC, NQ, NX, constraint, point, u};
use model_check::check::{assert_close, flat};
use tests::worked::{self, matrix, num, vector};

const TOL: f64 = 1e-12;

fn eval_point() -> ([f64; NQ], [f64; NQ], [f64; 1]) {
    let v = worked::values();
    let e = &v["eval"];
    let q: [f64; NQ] = vector(&e["q"]).try_into().unwrap();
    let qd: [f64; NQ] = vector(&e["qdot"]).try_into().unwrap();
    (q, qd, [num(&e["swa_deg"]).to_radians()])
}

#[test]
fn positions_jacobian_and_convective_term() {
    let m = worked::arm_params();
    let (q, qd, _) = eval_point();
    let r = &worked::values()["eval"]["result"];
    let mut x = [0.0; NX];
    arm::com_positions(&m, &q, &mut x);
    assert_close("x", &x, &vector(&r["x"]), TOL);
    let mut t = [[0.0; NQ]; NX];
    arm::com_jacobian(&m, &q, &mut t);
    assert_close("T", &flat(&t), &matrix(&r["T"]), TOL);
    let mut g = [0.0; NX];
    arm::com_convective(&m, &q, &qd, &mut g);
    assert_close("g", &g, &vector(&r["g_conv"]), TOL);
}

#[test]
fn hands_and_constraints() {
    let m = worked::arm_params();
    let (q, qd, u) = eval_point();
    let r = &worked::values()["eval"]["result"];
    let mut p = [0.0; arm::NPX];
    arm::point_positions(&m, &q, &mut p);
    let hands: Vec<f64> = [point::HAND_R, point::HAND_L].iter().flat_map(|&i| p[3 * i..3 * i + 3].to_vec()).collect();
    assert_close("hands (C, D)", &hands, &vector(&r["hands"]), TOL);
    let mut c = [0.0; NC];
    let mut c_q = [[0.0; NQ]; NC];
    arm::constraints_and_jacobian(&m, &q, &u, &mut c, &mut c_q);
    assert_close("C", &c, &vector(&r["C"]), TOL);
    assert_close("C_q", &flat(&c_q), &matrix(&r["C_q"]), TOL);
    let mut cc = [0.0; NC];
    arm::constraint_convective(&m, &q, &qd, &u, &mut cc);
    assert_close("C convective", &cc, &vector(&r["C_conv"]), TOL);
}

#[test]
fn mass_matrix() {
    let m = worked::arm_params();
    let (q, _, _) = eval_point();
    let r = &worked::values()["eval"]["result"];
    let mut mm = [[0.0; NQ]; NQ];
    arm::mass_matrix(&m, &q, &mut mm);
    // Entries of the worked M̄ such as 7.4e-19 are rounding residues of exact
    // zeros (the generator finds them structurally zero); the norm-relative
    // comparison treats them as the zeros they are.
    assert_close("Mbar", &flat(&mm), &matrix(&r["Mbar"]), TOL);
}

/// τ = −(Q_g + J_Cᵀ F_rh + J_Dᵀ F_lh) with the hand reactions of spec §5:
/// F = −(M_str / 2 r_sw) t̂, M_str = M_max θ/θ_max, and t̂ = dp/dθ / r_sw = −C_θ / r_sw.
#[test]
fn static_joint_torques() {
    let v = worked::values();
    let m = worked::arm_params();
    let (q, _, u) = eval_point();
    let (m_max, theta_max) = (num(&v["params"]["M_max"]), num(&v["params"]["theta_max_deg"]).to_radians());
    let m_str = m_max * u[u::THETA] / theta_max;
    let mut qg = [0.0; NQ];
    arm::generalized_gravity(&m, &q, &mut qg);
    let mut c_u = [[0.0; 1]; NC];
    arm::constraint_input_jacobian(&m, &q, &u, &mut c_u);
    let mut jp = [[0.0; NQ]; arm::NPX];
    arm::point_jacobians(&m, &q, &mut jp);
    let mut tau = [0.0; NQ];
    for i in 0..NQ {
        let mut qext = qg[i];
        for (hand, rows) in [(point::HAND_R, constraint::HAND_R), (point::HAND_L, constraint::HAND_L)] {
            for k in 0..3 {
                let tangent = -c_u[rows + k][u::THETA] / m.r_sw;
                let force = -(m_str / (2.0 * m.r_sw)) * tangent;
                qext += jp[3 * hand + k][i] * force;
            }
        }
        tau[i] = -qext;
    }
    assert_close("tau_static", &tau, &vector(&v["eval"]["result"]["tau_static"]), TOL);
}

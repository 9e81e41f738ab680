//! The example's model through `model_check::check_model` (the test the
//! recipe shows), and its hand against the closed form of the arm.

use model_check::EXACT_TOL;
use model_check::check::{assert_close, flat, states};
use model_runtime::model::{Constraints, PointKinematics};
use spatial_arm::spatial_arm::Model;

#[test]
fn every_kernel_against_the_reference() {
    let model = Model::default();
    let topology = model_check::topology_file(concat!(env!("CARGO_MANIFEST_DIR"), "/models/spatial_arm.toml"));
    let reference = model_check::Reference::new(&topology, &model.to_array());
    model_check::check_model(&model, &reference, 1, 100);
}

/// The hand at yaw ψ, pitch β, elbow ε: in the vertical plane of the yaw,
/// r = l2 cos(β + ε) − l1 sin β out and z = −l2 sin(β + ε) − l1 cos β; its yaw
/// column of the Jacobian is e_z × hand; the table constraint is z + h.
#[test]
fn the_hand_in_closed_form() {
    let m = Model::default();
    for (q, _) in states::<3>(2, 50) {
        let [yaw, pitch, elbow] = q;
        let r = m.l2 * (pitch + elbow).cos() - m.l1 * pitch.sin();
        let z = -m.l2 * (pitch + elbow).sin() - m.l1 * pitch.cos();
        let hand = [r * yaw.cos(), r * yaw.sin(), z];
        let mut p = [0.0; 3];
        m.point_positions(&q, &mut p);
        assert_close("hand", &p, &hand, EXACT_TOL);
        let mut j = [[0.0; 3]; 3];
        m.point_jacobians(&q, &mut j);
        let yaw_column: Vec<f64> = flat(&j).iter().step_by(3).copied().collect();
        assert_close("hand Jacobian, yaw column", &yaw_column, &[-hand[1], hand[0], 0.0], EXACT_TOL);
        let mut c = [0.0; 1];
        m.constraints(&q, &[0.2], &mut c);
        assert_close("C", &c, &[z + 0.2], EXACT_TOL);
    }
}

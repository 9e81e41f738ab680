//! The driver-arm kernels: every kernel through the conformance check (run-time
//! rotation chains, central differences at 1e-7, second formulations) and the
//! potential check (V, −∂V/∂q = Q_g, K_g = ∂Q_g/∂q), and the symmetry of the two arms.

use arm_dynamics::model::generated::{self as arm, NPX, NQ, point, q};
use model_check::check::{self, assert_close};
use model_check::conformance::{EXACT_TOL, check_model};
use model_check::reference::Reference;

#[test]
fn every_kernel_against_the_reference_and_finite_differences() {
    let m = tests::worked::arm_params();
    let topo = tests::arm_topology();
    let reference = Reference::new(&topo, &m.to_array());
    check_model(&m, &reference, 40, 200);
}

/// Mirror symmetry: mirroring the configuration in the sagittal plane
/// (y → l1 − y) maps the right arm onto the left one.
#[test]
fn the_two_arms_are_mirror_images() {
    let m = tests::worked::arm_params();
    for (q, _) in check::states::<NQ>(7, 50) {
        // Right arm angles (α1, β1, β2, γ2) → left arm (−α1, β1, β2, −γ2).
        let mut mirrored = q;
        mirrored[q::ALPHA4] = -q[q::ALPHA1];
        mirrored[q::BETA4] = q[q::BETA1];
        mirrored[q::BETA3] = q[q::BETA2];
        mirrored[q::GAMMA3] = -q[q::GAMMA2];
        let (mut a, mut b) = ([0.0; NPX], [0.0; NPX]);
        arm::point_positions(&m, &q, &mut a);
        arm::point_positions(&m, &mirrored, &mut b);
        // The left hand D of the mirrored posture is the mirror of the right hand C.
        let (c, d) = (3 * point::HAND_R, 3 * point::HAND_L);
        let want = [a[c], m.l1 - a[c + 1], a[c + 2]];
        assert_close("mirrored hand", &b[d..d + 3], &want, EXACT_TOL);
    }
}

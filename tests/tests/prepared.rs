//! `Prepared` against `Model`: every generated model's kernels through the
//! traits, with the constants (what a kernel computes from the parameters
//! alone) computed once or at every call, give the same bits at seeded
//! random states. The two run the same expressions (the hoisting moves them,
//! it does not rewrite them), so nothing less than equality is right.

use model_check::check;
use solver::model::{Combined, Constraints, ForwardDynamics, Frames, KernelData, Kinematics, MassProperties, Potential, RobotDynamics};
use tests::models::{double_pendulum, four_bar, general_joints, panda, pendulum, solo, ur5};

/// Asserts that two evaluations are the same bits.
fn same(what: &str, a: &[f64], b: &[f64]) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a), bits(b), "{what}: {a:?} against {b:?}");
}

macro_rules! same_kernels {
    ($name:ident) => {{
        use $name::{NB, NQ, NX};
        let m = $name::Model::default();
        let p = $name::Prepared::new(m);
        assert_eq!(p.model(), &m);
        let what = |k: &str| format!("{} {k}", stringify!($name));
        for (q, qd) in check::states::<NQ>(61, 8) {
            let (mut a, mut b) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
            m.mass_matrix(&q, &mut a);
            p.mass_matrix(&q, &mut b);
            same(&what("mass_matrix"), a.as_flattened(), b.as_flattened());
            let (mut a, mut b) = ([0.0; NQ], [0.0; NQ]);
            m.inertial_bias(&q, &qd, &mut a);
            p.inertial_bias(&q, &qd, &mut b);
            same(&what("inertial_bias"), &a, &b);
            m.generalized_gravity(&q, &mut a);
            p.generalized_gravity(&q, &mut b);
            same(&what("generalized_gravity"), &a, &b);
            m.inverse_dynamics(&q, &qd, &qd, &mut a);
            p.inverse_dynamics(&q, &qd, &qd, &mut b);
            same(&what("inverse_dynamics"), &a, &b);
            m.forward_dynamics(&q, &qd, &qd, &mut a);
            p.forward_dynamics(&q, &qd, &qd, &mut b);
            same(&what("forward_dynamics"), &a, &b);
            same(&what("potential_energy"), &[m.potential_energy(&q)], &[p.potential_energy(&q)]);
            let (mut xa, mut xb) = ([0.0; NX], [0.0; NX]);
            let (mut ta, mut tb) = ([[0.0; NQ]; NX], [[0.0; NQ]; NX]);
            m.com_positions_and_jacobian(&q, &mut xa, &mut ta);
            p.com_positions_and_jacobian(&q, &mut xb, &mut tb);
            same(&what("com_positions"), &xa, &xb);
            same(&what("com_jacobian"), ta.as_flattened(), tb.as_flattened());
            let (mut ra, mut rb) = ([[[0.0; 3]; 3]; NB], [[[0.0; 3]; 3]; NB]);
            let (mut oa, mut ob) = ([[0.0; 3]; NB], [[0.0; 3]; NB]);
            m.body_frames(&q, &mut ra, &mut oa);
            p.body_frames(&q, &mut rb, &mut ob);
            same(&what("body_frames"), ra.as_flattened().as_flattened(), rb.as_flattened().as_flattened());
            same(&what("body_frames"), oa.as_flattened(), ob.as_flattened());
            let (mut wa, mut la) = ([[[0.0; NQ]; 6]; NB], [[[0.0; NQ]; 6]; NB]);
            let (mut wb, mut lb) = ([[[0.0; NQ]; 6]; NB], [[[0.0; NQ]; 6]; NB]);
            m.frame_jacobians(&q, &mut wa, &mut la);
            p.frame_jacobians(&q, &mut wb, &mut lb);
            same(&what("frame_jacobians"), wa.as_flattened().as_flattened(), wb.as_flattened().as_flattened());
            same(&what("frame_jacobians"), la.as_flattened().as_flattened(), lb.as_flattened().as_flattened());
        }
    }};
}

#[test]
fn prepared_models_compute_the_same_bits() {
    same_kernels!(pendulum);
    same_kernels!(double_pendulum);
    same_kernels!(four_bar);
    same_kernels!(general_joints);
    same_kernels!(ur5);
    same_kernels!(panda);
    same_kernels!(solo);
}

/// The driver arm's combined kernel and constraints, prepared or not.
#[test]
fn the_prepared_arm_computes_the_same_bits() {
    use arm_dynamics::model::generated::{self as arm, NC, NQ, NU, NX};
    let m = arm_dynamics::model::params::Params::default().model();
    let p = arm::Prepared::from(m);
    let u = [0.3];
    for (q, qd) in check::states::<NQ>(62, 8) {
        let (mut a, mut b) = (KernelData::<NQ, NU, NX, NC>::default(), KernelData::<NQ, NU, NX, NC>::default());
        m.evaluate(&q, &qd, &u, &[0.0; NU], &mut a);
        p.evaluate(&q, &qd, &u, &[0.0; NU], &mut b);
        assert!(format!("{a:?}") == format!("{b:?}"), "the arm's evaluate");
        let (mut ca, mut cb) = ([0.0; NC], [0.0; NC]);
        let (mut ja, mut jb) = ([[0.0; NQ]; NC], [[0.0; NQ]; NC]);
        m.constraints_and_jacobian(&q, &u, &mut ca, &mut ja);
        p.constraints_and_jacobian(&q, &u, &mut cb, &mut jb);
        same("the arm's constraints", &ca, &cb);
        same("the arm's constraint Jacobian", ja.as_flattened(), jb.as_flattened());
        let (mut ma, mut mb) = ([[0.0; NQ]; NQ], [[0.0; NQ]; NQ]);
        m.mass_matrix(&q, &mut ma);
        p.mass_matrix(&q, &mut mb);
        same("the arm's mass_matrix", ma.as_flattened(), mb.as_flattened());
    }
}

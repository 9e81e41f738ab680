//! The kernels generated from three URDFs nobody here wrote (the UR5, the
//! Panda, the Solo-12 quadruped; tests/build.rs) against Pinocchio 4.1.0 at
//! the fixture's seeded states (written by bench/peers/pinocchio/generate.sh
//! and checked in), against model-check's independent evaluation and finite
//! differences (the conformance check), and against the interpreter.
//!
//! model-gen/tests/pinocchio.rs checks every supported URDF through the
//! interpreter; this checks the compiled code of three of them.

use model_check::check::{self, assert_close, flat};
use model_check::conformance::{EXACT_TOL, check_model};
use model_check::reference::Reference;
use model_gen::eval::{Evaluator, State};
use serde_json::Value;
use solver::model::{ForwardDynamics, Frames, MassProperties, RobotDynamics};
use tests::models::{panda, solo, ur5};

/// The bound, relative to the largest entry of each quantity.
const TOL: f64 = 1e-10;

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(numbers).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap_or(f64::NAN)],
        other => panic!("not a number: {other}"),
    }
}

fn agree(what: &str, got: &[f64], want: &[f64]) {
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs())).max(f64::MIN_POSITIVE);
    let err = got.iter().zip(want).fold(0.0f64, |m, (g, w)| m.max((g - w).abs())) / scale;
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    assert!(err <= TOL, "{what}: {err:.3e} of its largest entry from Pinocchio (tolerance {TOL:e})");
}

macro_rules! robot {
    ($name:ident, $file:expr) => {{
        use $name::{NB, NQ};
        let m = $name::Model::default();
        let fixture = tests::robot_fixture($file);
        let coordinates: Vec<String> = fixture["coordinates"].as_array().unwrap().iter().map(|c| c.as_str().unwrap().to_owned()).collect();
        assert_eq!($name::COORDINATES.to_vec(), coordinates, "{}: the coordinates in Pinocchio's order", $file);
        for s in fixture["states"].as_array().unwrap() {
            let q: [f64; NQ] = numbers(&s["q"]).try_into().unwrap();
            let qd: [f64; NQ] = numbers(&s["qdot"]).try_into().unwrap();
            let qdd: [f64; NQ] = numbers(&s["qddot"]).try_into().unwrap();
            let tau_in: [f64; NQ] = numbers(&s["tau"]).try_into().unwrap();
            let mut mm = [[0.0; NQ]; NQ];
            m.mass_matrix(&q, &mut mm);
            agree(concat!(stringify!($name), " mass_matrix"), &flat(&mm), &numbers(&s["mass_matrix"]));
            let mut tau = [0.0; NQ];
            m.inverse_dynamics(&q, &qd, &qdd, &mut tau);
            agree(concat!(stringify!($name), " inverse_dynamics"), &tau, &numbers(&s["inverse_dynamics"]));
            let mut qg = [0.0; NQ];
            m.generalized_gravity(&q, &mut qg);
            agree(concat!(stringify!($name), " gravity"), &qg.map(|g| -g), &numbers(&s["gravity"]));
            let mut a = [0.0; NQ];
            m.forward_dynamics(&q, &qd, &tau_in, &mut a);
            agree(concat!(stringify!($name), " forward_dynamics"), &a, &numbers(&s["forward_dynamics"]));
            let mut rot = [[[0.0; 3]; 3]; NB];
            let mut org = [[0.0; 3]; NB];
            m.body_frames(&q, &mut rot, &mut org);
            let (mut world, mut local) = ([[[0.0; NQ]; 6]; NB], [[[0.0; NQ]; 6]; NB]);
            m.frame_jacobians(&q, &mut world, &mut local);
            for (b, name) in $name::BODIES.iter().enumerate() {
                let f = &s["frames"][name];
                agree(&format!("{} frame of {name}", stringify!($name)), &org[b], &numbers(&f["translation"]));
                agree(&format!("{} rotation of {name}", stringify!($name)), &flat(&rot[b]), &numbers(&f["rotation"]));
                if let Some(j) = s["jacobians"].get(name) {
                    agree(&format!("{} world Jacobian of {name}", stringify!($name)), &flat(&world[b]), &numbers(&j["world"]));
                    agree(&format!("{} local Jacobian of {name}", stringify!($name)), &flat(&local[b]), &numbers(&j["local"]));
                }
            }
        }
        let topo = tests::robot_topology($file);
        let reference = Reference::new(&topo, &m.to_array());
        check_model(&m, &reference, 41, 12);
        check::check_potential(&m, &reference, 42, 6);
        // The compiled recursive kernels against the interpreter of the same expressions.
        let evaluator = Evaluator::new(&topo);
        let accelerations = check::states::<NQ>(43, 6);
        for (k, (q, qd)) in check::states::<NQ>(44, 6).into_iter().enumerate() {
            let qdd = accelerations[k].1;
            let e = evaluator
                .at(&State { q: q.to_vec(), qdot: qd.to_vec(), qddot: qdd.to_vec(), tau: qd.to_vec(), ..State::default() })
                .unwrap();
            let mut tau = [0.0; NQ];
            m.inverse_dynamics(&q, &qd, &qdd, &mut tau);
            assert_close(concat!(stringify!($name), " τ"), &tau, &e.recursive.inverse_dynamics, EXACT_TOL);
            let mut a = [0.0; NQ];
            m.forward_dynamics(&q, &qd, &qd, &mut a);
            assert_close(concat!(stringify!($name), " q̈"), &a, e.recursive.forward_dynamics.as_ref().unwrap(), EXACT_TOL);
            // And τ(q, q̇, q̈(τ)) = τ: the two recursive kernels invert each other.
            let mut back = [0.0; NQ];
            m.inverse_dynamics(&q, &qd, &a, &mut back);
            agree(concat!(stringify!($name), " τ(q̈(τ))"), &back, &qd);
        }
    }};
}

#[test]
fn the_ur5_agrees_with_pinocchio() {
    robot!(ur5, "ur_description__ur5_robot");
}

#[test]
fn the_panda_agrees_with_pinocchio() {
    robot!(panda, "panda_description__panda__no_mimic");
}

#[test]
fn the_solo_agrees_with_pinocchio() {
    robot!(solo, "solo_description__solo12");
}

/// The nalgebra views (model-runtime's feature `nalgebra`) over the UR5's kernel
/// outputs: M̄ seen through its view and factored by nalgebra's Cholesky solves
/// M̄ q̈ = τ − h for the same q̈ as the generated forward dynamics, and the last
/// body's world Jacobian times q̇ through the view is the J q̇ written out by hand.
#[test]
fn nalgebra_views_of_the_ur5_outputs_do_dynamics() {
    use model_runtime::views::{AsMatrix, AsVector};
    use ur5::{NB, NQ};
    let m = ur5::Model::default();
    for (q, qd) in check::states::<NQ>(51, 4) {
        let tau = qd.map(|x| 3.0 * x - 1.0);
        let mut mm = [[0.0; NQ]; NQ];
        m.mass_matrix(&q, &mut mm);
        let mut h = [0.0; NQ];
        m.inverse_dynamics(&q, &qd, &[0.0; NQ], &mut h);
        let rhs = tau.as_vector() - h.as_vector();
        let qdd = mm.as_transpose().clone_owned().cholesky().expect("M̄ is positive definite").solve(&rhs);
        let mut want = [0.0; NQ];
        m.forward_dynamics(&q, &qd, &tau, &mut want);
        assert_close("q̈ through the views", qdd.as_slice(), &want, 1e-12);

        let (mut world, mut local) = ([[[0.0; NQ]; 6]; NB], [[[0.0; NQ]; 6]; NB]);
        m.frame_jacobians(&q, &mut world, &mut local);
        let end = &world[NB - 1];
        let v = end.as_transpose().tr_mul(&qd.as_vector());
        let by_hand: Vec<f64> = end.iter().map(|row| row.iter().zip(&qd).map(|(j, x)| j * x).sum()).collect();
        assert_close("J q̇ through the view", v.as_slice(), &by_hand, 1e-15);
    }
}

//! `model-gen eval`'s interpreter (`model_gen::eval`) against the emitted
//! Rust of every reference model: the mass matrix (and the CRBA's and unit
//! accelerations' whichever it was built from), τ = M̄ q̈ + h − Q_g, the
//! gravity torques −Q_g and the body frames agree to rounding at random
//! states. The two share the derivation (`kinematics::derive`) and nothing
//! after it: the interpreter walks the expression graph, the kernels are
//! the graph simplified, scheduled, emitted and compiled.

use model_check::check::{self, assert_close, flat};
use model_check::conformance::EXACT_TOL;
use model_gen::eval::{State, evaluate};
use solver::model::{ForwardDynamics, Frames, MassProperties, RobotDynamics};
use tests::models::{double_pendulum, four_bar, general_joints, muscle_hinge, muscle_swivel, pendulum};

macro_rules! agree {
    ($name:ident) => {{
        let m = $name::Model::default();
        let topo = tests::topology(stringify!($name));
        const N: usize = $name::NQ;
        let accelerations = check::states::<N>(7, 20);
        for (k, (q, qd)) in check::states::<N>(3, 20).into_iter().enumerate() {
            let qdd = accelerations[k].1;
            let e = evaluate(&topo, &State { q: q.to_vec(), qdot: qd.to_vec(), qddot: qdd.to_vec(), ..State::default() })
                .unwrap_or_else(|e| panic!("{}: {e}", stringify!($name)));
            let mut mm = [[0.0; N]; N];
            m.mass_matrix(&q, &mut mm);
            let mut h = [0.0; N];
            m.inertial_bias(&q, &qd, &mut h);
            let mut qg = [0.0; N];
            m.generalized_gravity(&q, &mut qg);
            let tau: Vec<f64> = (0..N).map(|i| (0..N).map(|j| mm[i][j] * qdd[j]).sum::<f64>() + h[i] - qg[i]).collect();
            let interpreted: Vec<f64> = e.mass_matrix.iter().flatten().copied().collect();
            assert_close(concat!(stringify!($name), " M"), &interpreted, &flat(&mm), EXACT_TOL);
            // M̄ by both recursive algorithms, whichever the kernel was built from.
            let crba: Vec<f64> = e.recursive.crba_mass_matrix.iter().flatten().copied().collect();
            let unit: Vec<f64> = e.recursive.unit_mass_matrix.iter().flatten().copied().collect();
            assert_close(concat!(stringify!($name), " CRBA M"), &crba, &flat(&mm), EXACT_TOL);
            assert_close(concat!(stringify!($name), " unit-acceleration M"), &unit, &flat(&mm), EXACT_TOL);
            assert_close(concat!(stringify!($name), " τ"), &e.inverse_dynamics, &tau, EXACT_TOL);
            assert_close(concat!(stringify!($name), " gravity"), &e.gravity, &qg.map(|g| -g), EXACT_TOL);
            let mut rot = [[[0.0; 3]; 3]; $name::NB];
            let mut org = [[0.0; 3]; $name::NB];
            m.body_frames(&q, &mut rot, &mut org);
            for (b, (_, o, r)) in e.frames.iter().enumerate() {
                assert_close(concat!(stringify!($name), " O_b"), o, &org[b], EXACT_TOL);
                assert_close(concat!(stringify!($name), " R_b"), &flat(r), &flat(&rot[b]), EXACT_TOL);
            }
            // The recursive kernels, and the interpreter's TMT τ against the RNEA's;
            // the forward dynamics gives back the accelerations it is given the forces of.
            let mut a = [0.0; N];
            m.forward_dynamics(&q, &qd, &tau.clone().try_into().unwrap(), &mut a);
            assert_close(concat!(stringify!($name), " q̈(τ(q̈))"), &a, &qdd, 1e-9);
            let mut rnea = [0.0; N];
            m.inverse_dynamics(&q, &qd, &qdd, &mut rnea);
            assert_close(concat!(stringify!($name), " RNEA τ"), &rnea, &e.recursive.inverse_dynamics, EXACT_TOL);
            assert_close(concat!(stringify!($name), " RNEA τ against TMT τ"), &rnea, &tau, EXACT_TOL);
            let (mut world, mut local) = ([[[0.0; N]; 6]; $name::NB], [[[0.0; N]; 6]; $name::NB]);
            m.frame_jacobians(&q, &mut world, &mut local);
            for (b, (_, w, l)) in e.recursive.jacobians.iter().enumerate() {
                let (w, l): (Vec<f64>, Vec<f64>) = (w.iter().flatten().copied().collect(), l.iter().flatten().copied().collect());
                assert_close(concat!(stringify!($name), " world Jacobian"), &flat(&world[b]), &w, EXACT_TOL);
                assert_close(concat!(stringify!($name), " local Jacobian"), &flat(&local[b]), &l, EXACT_TOL);
            }
        }
    }};
}

#[test]
fn the_interpreter_agrees_with_the_emitted_kernels() {
    agree!(pendulum);
    agree!(double_pendulum);
    agree!(four_bar);
    agree!(muscle_hinge);
    agree!(muscle_swivel);
    agree!(general_joints);
}

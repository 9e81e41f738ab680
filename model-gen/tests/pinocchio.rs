//! Every URDF of example-robot-data 6.0.0 that model-gen supports, against
//! Pinocchio 4.1.0 (fixtures written by `bench/peers/pinocchio/generate.sh`
//! from Pinocchio's Python bindings and checked in; see its README).
//!
//! Per robot, at the fixture's two seeded states, through the interpreter of
//! the derived expression graph (`model_gen::eval`, the quantities the
//! emitted kernels are made of; `tests/tests/interpreter.rs` checks that the
//! kernels equal the interpreter):
//!
//! | quantity | Pinocchio |
//! |---|---|
//! | the frame of every link (translation, rotation) | `framesForwardKinematics`, `oMf` of the BODY frames |
//! | M̄ (TMT; recursive: the CRBA and the RNEA at unit accelerations) | `crba` |
//! | τ = M̄ q̈ + h − Q_g | `rnea(q, q̇, q̈)` |
//! | −Q_g | `computeGeneralizedGravity` |
//! | forward dynamics | `aba(q, q̇, τ)`: τ(q, q̇, aba) must give back τ |
//!
//! Each to 1e-10 of the largest magnitude of that quantity (the issue's
//! "1e-10 relative"; a per-entry relative error is meaningless for entries
//! that are zero up to rounding).

use std::path::{Path, PathBuf};

use model_gen::Topology;
use model_gen::eval::{Evaluation, Evaluator, State};
use serde_json::Value;

const TOL: f64 = 1e-10;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pinocchio")
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(numbers).collect(),
        Value::Number(n) => vec![n.as_f64().unwrap_or(f64::NAN)],
        other => panic!("not a number: {other}"),
    }
}

/// The worst difference of `got` from `want`, over the largest |want| (1 when all are zero).
fn relative(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    got.iter().zip(want).fold(0.0f64, |m, (g, w)| m.max((g - w).abs())) / scale
}

struct Worst {
    by: [(f64, String); 13],
}

impl Worst {
    fn see(&mut self, k: usize, err: f64, robot: &str) {
        assert!(err <= TOL, "{robot}: {} differs from Pinocchio by {err:.3e} of its largest entry (tolerance {TOL:e})", QUANTITIES[k]);
        if err >= self.by[k].0 {
            self.by[k] = (err, robot.to_owned());
        }
    }
}

const QUANTITIES: [&str; 13] = [
    "frames",
    "mass_matrix",
    "inverse_dynamics",
    "gravity",
    "forward_dynamics",
    "recursive: mass_matrix",
    "rnea: inverse_dynamics",
    "rnea: gravity",
    "ltdl: forward_dynamics",
    "jacobians: world",
    "jacobians: local",
    "crba: mass_matrix",
    "unit rnea: mass_matrix",
];

fn check_robot(fixture: &Value, worst: &mut Worst) {
    let robot = fixture["urdf"].as_str().unwrap_or_default().to_owned();
    let file = fixtures().join("urdf").join(fixture["fixture"].as_str().unwrap().replace(".json", ".urdf"));
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let topo = Topology::parse(&file.to_string_lossy(), &text).unwrap_or_else(|e| panic!("{robot}: {e}"));
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(fixtures().join(fixture["fixture"].as_str().unwrap())).unwrap()).unwrap();
    let coordinates: Vec<String> = topo.coordinates.iter().map(|c| c.label.clone()).collect();
    let want: Vec<String> = data["coordinates"].as_array().unwrap().iter().map(|c| c.as_str().unwrap().to_owned()).collect();
    assert_eq!(coordinates, want, "{robot}: the coordinates in Pinocchio's order");
    assert_eq!(numbers(&data["gravity"]), [0.0, 0.0, -9.81], "{robot}: the fixtures' gravity");
    let evaluator = Evaluator::new(&topo);
    for s in data["states"].as_array().unwrap() {
        let state = State { q: numbers(&s["q"]), qdot: numbers(&s["qdot"]), qddot: numbers(&s["qddot"]), ..State::default() };
        let e = evaluator.at(&state).unwrap_or_else(|e| panic!("{robot}: {e}"));
        let frames = s["frames"].as_object().unwrap();
        let (mut got, mut wanted) = (Vec::new(), Vec::new());
        for (name, o, r) in &e.frames {
            let f = frames.get(name).unwrap_or_else(|| panic!("{robot}: Pinocchio has no frame `{name}`"));
            got.extend_from_slice(o);
            got.extend(r.iter().flatten());
            wanted.extend(numbers(&f["translation"]));
            wanted.extend(numbers(&f["rotation"]));
        }
        assert_eq!(e.frames.len(), frames.len(), "{robot}: one frame per link");
        worst.see(0, relative(&got, &wanted), &robot);
        let mass: Vec<f64> = e.mass_matrix.iter().flatten().copied().collect();
        worst.see(1, relative(&mass, &numbers(&s["mass_matrix"])), &robot);
        worst.see(2, relative(&e.inverse_dynamics, &numbers(&s["inverse_dynamics"])), &robot);
        worst.see(3, relative(&e.gravity, &numbers(&s["gravity"])), &robot);
        let r = &e.recursive;
        let mass: Vec<f64> = r.mass_matrix.iter().flatten().copied().collect();
        worst.see(5, relative(&mass, &numbers(&s["mass_matrix"])), &robot);
        let mass: Vec<f64> = r.crba_mass_matrix.iter().flatten().copied().collect();
        worst.see(11, relative(&mass, &numbers(&s["mass_matrix"])), &robot);
        let mass: Vec<f64> = r.unit_mass_matrix.iter().flatten().copied().collect();
        worst.see(12, relative(&mass, &numbers(&s["mass_matrix"])), &robot);
        worst.see(6, relative(&r.inverse_dynamics, &numbers(&s["inverse_dynamics"])), &robot);
        worst.see(7, relative(&r.gravity, &numbers(&s["gravity"])), &robot);
        // Pinocchio's Jacobians of the leaf links.
        let jac = s["jacobians"].as_object().unwrap();
        let (mut gw, mut ww, mut gl, mut wl) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (name, world, local) in &r.jacobians {
            if let Some(j) = jac.get(name) {
                gw.extend(world.iter().flatten());
                ww.extend(numbers(&j["world"]));
                gl.extend(local.iter().flatten());
                wl.extend(numbers(&j["local"]));
            }
        }
        assert_eq!(gw.len(), jac.len() * 6 * coordinates.len(), "{robot}: every leaf link's Jacobian");
        worst.see(9, relative(&gw, &ww), &robot);
        worst.see(10, relative(&gl, &wl), &robot);
        // Forward dynamics: τ at Pinocchio's aba(q, q̇, τ) is τ again (none
        // where massless moving links make M̄ singular: the fixture says why).
        if s["forward_dynamics"].is_null() {
            assert!(s["forward_dynamics_note"].is_string(), "{robot}: no forward dynamics and no reason");
            continue;
        }
        let back: Evaluation =
            evaluator.at(&State { qddot: numbers(&s["forward_dynamics"]), ..state.clone() }).unwrap_or_else(|e| panic!("{robot}: {e}"));
        worst.see(4, relative(&back.inverse_dynamics, &numbers(&s["tau"])), &robot);
        // The generated forward dynamics at Pinocchio's τ, against aba.
        let fd = evaluator.at(&State { tau: numbers(&s["tau"]), ..state.clone() }).unwrap_or_else(|e| panic!("{robot}: {e}"));
        let q_ddot = fd.recursive.forward_dynamics.as_ref().unwrap_or_else(|| panic!("{robot}: no forward dynamics"));
        worst.see(8, relative(q_ddot, &numbers(&s["forward_dynamics"])), &robot);
    }
}

#[test]
fn every_supported_urdf_agrees_with_pinocchio() {
    let index: Value = serde_json::from_str(&std::fs::read_to_string(fixtures().join("index.json")).unwrap()).unwrap();
    let passed = index["passed"].as_array().unwrap();
    assert!(passed.len() >= 60, "the fixtures hold {} robots", passed.len());
    let mut worst = Worst { by: Default::default() };
    for fixture in passed {
        check_robot(fixture, &mut worst);
    }
    for (k, (err, robot)) in worst.by.iter().enumerate() {
        println!("{:<17} worst {err:.2e} ({robot})", QUANTITIES[k]);
    }
}

//! The C++ harness of the `pinocchio` bench computes what Pinocchio's Python
//! bindings computed for the fixtures (`bench/peers/pinocchio/generate.py`):
//! at both states of every fixture in `model-gen/tests/fixtures/pinocchio/`
//! (every URDF of example-robot-data that passed, 66), crba (made symmetric),
//! rnea, the generalised gravity, aba and the LOCAL frame Jacobian of every
//! leaf link, each to 1e-12 relative (`model_check::check::assert_close`: entry
//! by entry, to 1e-12 of the entry plus the largest entry of the output); and
//! crba and aba in Pinocchio's WORLD convention (the bench's `pinocchio-world`,
//! another recursion than the fixtures' LOCAL) to 1e-10.
//!
//! Two fixtures have no forward dynamics: `romeo_description__romeo__no_mimic`
//! and `__romeo_laas_small`, whose gripper bodies have no mass or inertia, so
//! that M is singular and Python's aba gave NaN (21 of 33 entries);
//! `generate.py` writes `null` there with a `forward_dynamics_note`. There the
//! harness's aba must give NaN too.
//!
//! `cargo test -p bench --features pinocchio --test pinocchio` (needs the
//! wheel; `bench/peers/pinocchio/bench.sh`).

use bench::pinocchio::{self, Convention, Pinocchio, ROBOTS};
use model_check::check::assert_close;
use serde_json::Value;

const TOL: f64 = 1e-12;
/// For the WORLD convention of crba and aba, another recursion than the fixtures'
/// (LOCAL, Pinocchio's default): the same quantities with other rounding.
const TOL_WORLD: f64 = 1e-10;

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().flat_map(numbers).collect(),
        Value::Number(n) => vec![n.as_f64().expect("a number")],
        other => panic!("not a number or an array: {other}"),
    }
}

/// A fixture (strict JSON: generate.py writes no NaN or infinity).
fn read(path: &std::path::Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `assert_close`; returns the worst |got − want| / (|want| + ‖want‖∞).
fn close(what: &str, got: &[f64], want: &[f64], tol: f64) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: length");
    assert_close(what, got, want, tol);
    let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs())).max(f64::MIN_POSITIVE);
    got.iter().zip(want).map(|(g, w)| (g - w).abs() / (w.abs() + scale)).fold(0.0, f64::max)
}

/// The worst relative difference of each quantity over the fixtures checked.
#[derive(Default)]
struct Worst {
    crba: f64,
    rnea: f64,
    gravity: f64,
    aba: f64,
    jacobian: f64,
    crba_world: f64,
    aba_world: f64,
}

/// The fixtures of index.json's `passed` list.
fn fixtures() -> Vec<String> {
    let index = std::fs::read_to_string(pinocchio::fixtures().join("index.json")).expect("index.json");
    let index: Value = serde_json::from_str(&index).expect("index.json is JSON");
    index["passed"]
        .as_array()
        .expect("passed")
        .iter()
        .map(|p| p["fixture"].as_str().expect("fixture").trim_end_matches(".json").to_owned())
        .collect()
}

/// Checks one fixture; returns the number of leaf Jacobians compared.
fn check(stem: &str, worst: &mut Worst) -> usize {
    let dir = pinocchio::fixtures();
    let json = read(&dir.join(format!("{stem}.json")));
    let mut pin = Pinocchio::load(dir.join("urdf").join(format!("{stem}.urdf"))).unwrap_or_else(|e| panic!("{stem}: {e}"));
    let nv = pin.nv();
    assert_eq!(json["coordinates"].as_array().unwrap().len(), nv, "{stem}: coordinates");
    let mut jacobians = 0;
    for (k, s) in json["states"].as_array().unwrap().iter().enumerate() {
        let at = |what: &str| format!("{stem} state {k} {what}");
        let q = pin.q_from_angles(&numbers(&s["q"]));
        let (v, a, tau) = (numbers(&s["qdot"]), numbers(&s["qddot"]), numbers(&s["tau"]));

        let mut m = vec![0.0; nv * nv];
        pin.crba_into(&q, &mut m).unwrap();
        worst.crba = worst.crba.max(close(&at("crba"), &m, &numbers(&s["mass_matrix"]), TOL));
        pin.crba_as(Convention::World, &q, Some(&mut m)).unwrap();
        worst.crba_world = worst.crba_world.max(close(&at("crba WORLD"), &m, &numbers(&s["mass_matrix"]), TOL_WORLD));

        let mut out = vec![0.0; nv];
        pin.rnea_into(&q, &v, &a, &mut out).unwrap();
        worst.rnea = worst.rnea.max(close(&at("rnea"), &out, &numbers(&s["inverse_dynamics"]), TOL));
        pin.gravity_into(&q, &mut out).unwrap();
        worst.gravity = worst.gravity.max(close(&at("gravity"), &out, &numbers(&s["gravity"]), TOL));
        pin.aba_into(&q, &v, &tau, &mut out).unwrap();
        if s["forward_dynamics"].is_null() {
            // Python's aba gave NaN (M singular); generate.py wrote null and why.
            assert!(s["forward_dynamics_note"].is_string(), "{}: no forward dynamics and no reason", at("aba"));
            assert!(out.iter().any(|x| x.is_nan()), "{}: the fixture has no forward dynamics, the harness's aba {out:?}", at("aba"));
        } else {
            worst.aba = worst.aba.max(close(&at("aba"), &out, &numbers(&s["forward_dynamics"]), TOL));
            pin.aba_as(Convention::World, &q, &v, &tau, Some(&mut out)).unwrap();
            worst.aba_world = worst.aba_world.max(close(&at("aba WORLD"), &out, &numbers(&s["forward_dynamics"]), TOL_WORLD));
        }

        let mut j = vec![0.0; 6 * nv];
        for (link, want) in s["jacobians"].as_object().unwrap() {
            let frame = pin.frame(link).unwrap_or_else(|| panic!("{stem}: no frame {link}"));
            pin.frame_jacobian_into(&q, frame, &mut j).unwrap();
            let d = close(&at(&format!("J {link} local")), &j, &numbers(&want["local"]), TOL);
            worst.jacobian = worst.jacobian.max(d);
            jacobians += 1;
        }
    }
    jacobians
}

#[test]
fn every_fixture_agrees_with_pythons_pinocchio() {
    let stems = fixtures();
    assert_eq!(stems.len(), 66, "index.json's passed fixtures");
    let (mut jacobians, mut worst) = (0, Worst::default());
    for stem in &stems {
        jacobians += check(stem, &mut worst);
    }
    assert!(jacobians > 300, "{jacobians} leaf Jacobians");
    println!(
        "{} fixtures, {jacobians} leaf Jacobians; worst relative differences: crba {:.1e}, rnea {:.1e}, gravity {:.1e}, \
         aba {:.1e}, J local {:.1e}; WORLD convention: crba {:.1e}, aba {:.1e}",
        stems.len(),
        worst.crba,
        worst.rnea,
        worst.gravity,
        worst.aba,
        worst.jacobian,
        worst.crba_world,
        worst.aba_world
    );
}

#[test]
fn the_bench_robots_and_frames_are_there() {
    for r in ROBOTS {
        let pin = Pinocchio::load(r.urdf()).unwrap();
        let frame = pin.frame(r.frame).unwrap_or_else(|| panic!("{}: no frame {}", r.name, r.frame));
        assert!(frame.index() < pin.nframes());
        let json = read(&r.json());
        assert!(json["states"][0]["jacobians"].get(r.frame).is_some(), "{}: {} is a leaf of the fixture", r.name, r.frame);
        assert_eq!(pin.nq(), pin.nv(), "{}: no continuous joint", r.name);
    }
    let talos = Pinocchio::load(ROBOTS[3].urdf()).unwrap();
    assert!(talos.nv() >= 12);
}

#[test]
fn a_continuous_joint_is_cos_sin() {
    let pin = Pinocchio::load(pinocchio::fixtures().join("urdf/double_pendulum_description__double_pendulum_continuous.urdf")).unwrap();
    assert_eq!((pin.nq(), pin.nv()), (4, 2));
    let q = pin.q_from_angles(&[0.5, -2.0]);
    assert_eq!(q, vec![0.5f64.cos(), 0.5f64.sin(), (-2.0f64).cos(), (-2.0f64).sin()]);
}

#[test]
fn an_unreadable_urdf_is_an_error() {
    let missing = Pinocchio::load("/nonexistent/robot.urdf").unwrap_err();
    assert!(missing.0.contains("/nonexistent/robot.urdf"), "{missing}");
    let dir = std::env::temp_dir().join(format!("pinocchio-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, "<robot name=\"r\"><link name=\"a\"/><joint").unwrap();
    let err = Pinocchio::load(&bad).unwrap_err();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(!err.0.is_empty(), "{err}");
    let pin = Pinocchio::load(ROBOTS[0].urdf()).unwrap();
    assert!(pin.frame("no such link").is_none());
}

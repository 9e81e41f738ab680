//! Prints, as JSON, the numbers the OpenSim peer (`bench/peers/opensim/`) builds
//! its model from and checks it at: the generated model's parameter values (in
//! the order of `Model::to_array`, with their names) and the postures, each with
//! its q and the static joint torques τ that the muscles must supply.
//!
//! * `driver_arm`: `Params::default()`; for each shoulder setting of the thesis
//!   (`experiments::study::SETTINGS`) and SWA −90°…90° in steps of 5°, the
//!   posture on the wheel (`Arm::posture`), the statics of `model::statics`
//!   (τ; the wheel's forces on the hands F_rh, F_lh in the world frame as
//!   `point_forces`, keyed by the topology's point; the driver torque M_str)
//!   and the hands' world positions (`points`). An angle the hands
//!   cannot reach on the natural branch is listed under `unreached` with the
//!   error.
//! * `muscle_hinge` (the reference model of `tests/models`): its defaults, θ
//!   −90°…90° in steps of 5°, τ = −Q_g (gravity is the only load).
//!
//! * `muscle_swivel` (the reference model of `tests/models` with path points
//!   in the intermediate frame, `after = "psi"`): its defaults, ψ and θ each
//!   −90°…90° in steps of 30° (49 postures), τ = −Q_g.
//!
//! Usage: `cargo run -p bench --bin peer-input -- driver_arm|muscle_hinge|muscle_swivel > input.json`.
//! The output is deterministic (the shortest round-trip form of every number).

use arm_dynamics::experiments::study::SETTINGS;
use arm_dynamics::model::generated as arm;
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::statics::statics;
use serde_json::{Value, json};
use solver::model::{MassProperties, StaticsData};
use tests::models::{muscle_hinge, muscle_swivel};

/// The SWA grid of the driver arm and the θ grid of the hinge, degrees: −90…90 in steps of 5.
fn grid_deg() -> Vec<f64> {
    (-18..=18).map(|k| f64::from(k) * 5.0).collect()
}

/// `[[name, value], …]` in the order of the model's parameter array.
fn parameters(names: &[&str], values: &[f64]) -> Value {
    assert_eq!(names.len(), values.len(), "one value per parameter");
    Value::Array(names.iter().zip(values).map(|(n, v)| json!([n, v])).collect())
}

fn driver_arm() -> Value {
    let params = Params::default();
    let model = params.model();
    let mut postures = Vec::new();
    let mut unreached = Vec::new();
    for (a1, a4) in SETTINGS {
        let p = params.clone().with_shoulders(a1, a4);
        let arm = Arm::new(p.clone());
        for swa in grid_deg() {
            match arm.posture(swa) {
                Ok(q) => {
                    let mut data = StaticsData::default();
                    let s = statics(&p, &arm.model, &q, swa, &mut data);
                    let at = |i: usize| [data.points[3 * i], data.points[3 * i + 1], data.points[3 * i + 2]];
                    postures.push(json!({
                        "setting_deg": [a1, a4],
                        "swa_deg": swa,
                        "q": q,
                        "tau": s.tau,
                        "m_str": s.m_str,
                        "point_forces": { "hand_r": s.f_rh, "hand_l": s.f_lh },
                        "points": { "hand_r": at(arm::point::HAND_R), "hand_l": at(arm::point::HAND_L) },
                    }));
                }
                Err(e) => unreached.push(json!({ "setting_deg": [a1, a4], "swa_deg": swa, "error": e.to_string() })),
            }
        }
    }
    json!({
        "model": "driver_arm",
        "topology": "arm-dynamics/models/driver_arm.toml",
        "parameters": parameters(&arm::PARAMETERS, &model.to_array()),
        "coordinates": arm::COORDINATES[..],
        "muscles": arm::MUSCLES[..],
        "locked": ["alpha1", "alpha4"],
        "loads": "gravity, and the wheel's forces on the hands (point_forces: point name -> force, world frame)",
        "postures": postures,
        "unreached": unreached,
    })
}

fn muscle_hinge() -> Value {
    let model = muscle_hinge::Model::default();
    let postures: Vec<Value> = grid_deg()
        .into_iter()
        .map(|deg| {
            let q = [deg.to_radians()];
            let mut q_g = [0.0; muscle_hinge::NQ];
            model.generalized_gravity(&q, &mut q_g);
            json!({ "theta_deg": deg, "q": q, "tau": q_g.map(|v| -v), "point_forces": {}, "points": {} })
        })
        .collect();
    json!({
        "model": "muscle_hinge",
        "topology": "tests/models/muscle_hinge.toml",
        "parameters": parameters(&muscle_hinge::PARAMETERS, &model.to_array()),
        "coordinates": muscle_hinge::COORDINATES[..],
        "muscles": muscle_hinge::MUSCLES[..],
        "locked": [],
        "loads": "gravity",
        "postures": postures,
        "unreached": [],
    })
}

fn muscle_swivel() -> Value {
    let model = muscle_swivel::Model::default();
    let grid: Vec<f64> = (-3..=3).map(|k| f64::from(k) * 30.0).collect();
    let mut postures = Vec::new();
    for &psi in &grid {
        for &theta in &grid {
            let mut q = [0.0; muscle_swivel::NQ];
            q[muscle_swivel::q::PSI] = f64::to_radians(psi);
            q[muscle_swivel::q::THETA] = f64::to_radians(theta);
            let mut q_g = [0.0; muscle_swivel::NQ];
            model.generalized_gravity(&q, &mut q_g);
            postures.push(json!({ "grid_deg": [psi, theta], "q": q, "tau": q_g.map(|v| -v), "point_forces": {}, "points": {} }));
        }
    }
    json!({
        "model": "muscle_swivel",
        "topology": "tests/models/muscle_swivel.toml",
        "parameters": parameters(&muscle_swivel::PARAMETERS, &model.to_array()),
        "coordinates": muscle_swivel::COORDINATES[..],
        "muscles": muscle_swivel::MUSCLES[..],
        "locked": [],
        "loads": "gravity",
        "postures": postures,
        "unreached": [],
    })
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let out = match which.as_str() {
        "driver_arm" => driver_arm(),
        "muscle_hinge" => muscle_hinge(),
        "muscle_swivel" => muscle_swivel(),
        other => {
            eprintln!("peer-input: unknown model {other:?}; usage: peer-input driver_arm|muscle_hinge|muscle_swivel");
            std::process::exit(2);
        }
    };
    println!("{}", serde_json::to_string_pretty(&out).expect("JSON of numbers and strings"));
}

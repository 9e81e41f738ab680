//! The generated muscle kernels against OpenSim 4.6, the peer of issue 13.
//!
//! `bench/peers/opensim/generate.sh` builds each model in OpenSim from its
//! topology file (PinJoint chains, DeGrooteFregly2016Muscle paths through the
//! same points) and writes OpenSim's muscle lengths and moment arms at many
//! postures to `tests/fixtures/opensim/<model>_paths.json`. Here the generated
//! `muscle_lengths` and `muscle_moment_arms` are evaluated at the same q and
//! compared with them:
//!
//! * lengths: |l − l_OpenSim| ≤ 1e-9 max(|l|, |l_OpenSim|);
//! * moment arms: |r − r_OpenSim| ≤ 1e-9 max(|r|, |r_OpenSim|, 1e-3 R_m), with
//!   R_m the largest |r_OpenSim| of that muscle over all postures and
//!   coordinates: a floor for the moment arms that are zero in exact
//!   arithmetic (a coordinate the muscle does not span, a posture where the
//!   path passes through the axis), where both sides are rounding noise.
//!
//! The fixture's parameter values must be the model's exactly, and its
//! coordinates and muscles the model's, in order.
//!
//! `driver_arm_static_opt.json` also holds the state of every OpenSim muscle at
//! each posture of the sweep (rigid tendon, zero velocity); the last test checks
//! `muscles::hill` against it: the normalised fibre length, cos α, f_L and f_PE
//! to 1e-9 (relative for l̃, absolute for cos α and the multipliers, which are of
//! order one). The static optimisation is compared in the last test, on
//! OpenSim's own definition of the muscle force (see its doc).

use arm_dynamics::model::generated as arm;
use arm_dynamics::model::params::Params;
use model_runtime::model::MuscleData;
use muscles::hill;
use serde_json::Value;
use solver::model::MusclePaths;
use tests::models::{muscle_hinge, muscle_swivel};

/// The relative tolerance of every comparison.
const REL: f64 = 1e-9;
/// The floor of the moment arms, as a share of the muscle's largest.
const FLOOR: f64 = 1e-3;

fn fixture(name: &str) -> Value {
    let path = format!("{}/fixtures/opensim/{name}_paths.json", env!("CARGO_MANIFEST_DIR"));
    let text =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e} (bench/peers/opensim/generate.sh writes it)"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn numbers(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("{what}: {x} is not a number")))
        .collect()
}

fn strings(v: &Value, what: &str) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|x| x.as_str().unwrap_or_else(|| panic!("{what}: {x} is not a string")).to_owned())
        .collect()
}

/// The largest errors found, relative to the tolerance's scale.
#[derive(Debug, Default)]
struct Agreement {
    postures: usize,
    length: f64,
    moment_arm: f64,
    /// The largest |a − b| / max(|a|, |b|) of the moment arms above the floor.
    moment_arm_above_floor: f64,
}

/// Checks one model's kernels against its fixture.
fn check<const NQ: usize, const NM: usize>(
    name: &str,
    model: &impl MusclePaths<NQ, NM>,
    parameters: (&[&str], &[f64]),
    coordinates: &[&str],
    muscles: &[&str],
) -> Agreement {
    let f = fixture(name);
    assert_eq!(f["model"], name);
    assert!(
        f["moment_arm_convention"].as_str().is_some_and(|c| c.starts_with("r = -dl/dq")),
        "{name}: OpenSim's moment arms are not -dl/dq: {}",
        f["moment_arm_convention"]
    );
    // The fixture is of this model at these parameter values, exactly.
    let given: Vec<(String, f64)> = f["parameters"]
        .as_array()
        .expect("parameters")
        .iter()
        .map(|p| (p[0].as_str().expect("a parameter's name").to_owned(), p[1].as_f64().expect("a parameter's value")))
        .collect();
    let want: Vec<(String, f64)> = parameters.0.iter().zip(parameters.1).map(|(n, v)| ((*n).to_owned(), *v)).collect();
    assert_eq!(given, want, "{name}: the fixture's parameters are not the model's; run bench/peers/opensim/generate.sh");
    assert_eq!(strings(&f["coordinates"], "coordinates"), coordinates);
    assert_eq!(strings(&f["muscles"], "muscles"), muscles);

    let postures = f["postures"].as_array().expect("postures");
    assert!(!postures.is_empty(), "{name}: no postures");
    // R_m: the muscle's largest |r| in the fixture.
    let mut largest = [0.0f64; NM];
    for p in postures {
        for (i, row) in p["moment_arms"].as_array().expect("moment_arms").iter().enumerate() {
            largest[i] = numbers(row, "moment arms").iter().fold(largest[i], |a, r| a.max(r.abs()));
        }
    }
    let mut agreement = Agreement { postures: postures.len(), ..Agreement::default() };
    for (k, p) in postures.iter().enumerate() {
        let q: [f64; NQ] =
            numbers(&p["q"], "q").try_into().unwrap_or_else(|q: Vec<f64>| panic!("{name} posture {k}: q has {} entries", q.len()));
        let lengths = numbers(&p["lengths"], "lengths");
        let arms = p["moment_arms"].as_array().expect("moment_arms");
        assert_eq!((lengths.len(), arms.len()), (NM, NM), "{name} posture {k}: one length and one row of moment arms per muscle");
        let mut l = [0.0; NM];
        let mut r = [[0.0; NQ]; NM];
        model.muscle_lengths(&q, &mut l);
        model.muscle_moment_arms(&q, &mut r);
        for i in 0..NM {
            let (a, b) = (l[i], lengths[i]);
            let scale = a.abs().max(b.abs());
            let err = (a - b).abs() / scale;
            assert!(
                err <= REL,
                "{name} posture {k} (q = {q:?}): the length of {} is {a}, OpenSim's {b} (relative error {err:e})",
                muscles[i]
            );
            agreement.length = agreement.length.max(err);
            let row = numbers(&arms[i], "moment arms");
            assert_eq!(row.len(), NQ, "{name} posture {k}: one moment arm per coordinate");
            for j in 0..NQ {
                let (a, b) = (r[i][j], row[j]);
                let scale = a.abs().max(b.abs()).max(FLOOR * largest[i]);
                let err = (a - b).abs() / scale;
                assert!(
                    err <= REL,
                    "{name} posture {k} (q = {q:?}): the moment arm of {} about {} is {a}, OpenSim's {b} (error {err:e} of max(|r|, {FLOOR} R_m))",
                    muscles[i],
                    coordinates[j]
                );
                agreement.moment_arm = agreement.moment_arm.max(err);
                if a.abs().max(b.abs()) > FLOOR * largest[i] {
                    agreement.moment_arm_above_floor = agreement.moment_arm_above_floor.max((a - b).abs() / a.abs().max(b.abs()));
                }
            }
        }
    }
    println!(
        "{name}: {} postures, max relative error: lengths {:.2e}, moment arms {:.2e} ({:.2e} of those above the floor)",
        agreement.postures, agreement.length, agreement.moment_arm, agreement.moment_arm_above_floor
    );
    agreement
}

#[test]
fn muscle_hinge_agrees_with_opensim() {
    let m = muscle_hinge::Model::default();
    let a = check("muscle_hinge", &m, (&muscle_hinge::PARAMETERS, &m.to_array()), &muscle_hinge::COORDINATES, &muscle_hinge::MUSCLES);
    assert!(a.postures >= 100, "the fixture has the θ grid and random postures around it");
}

/// Path points in the intermediate frame of a two-rotation joint (`after = "psi"`) and
/// one named after the last rotation (the body frame).
#[test]
fn muscle_swivel_agrees_with_opensim() {
    let m = muscle_swivel::Model::default();
    let a = check("muscle_swivel", &m, (&muscle_swivel::PARAMETERS, &m.to_array()), &muscle_swivel::COORDINATES, &muscle_swivel::MUSCLES);
    assert!(a.postures >= 100, "the fixture has the (ψ, θ) grid and random postures around it");
}

/// The driver arm with its muscles: `Params::default()`, the thesis sweep of the three
/// shoulder settings and random postures around it.
#[test]
fn driver_arm_agrees_with_opensim() {
    let m = Params::default().model();
    let a = check("driver_arm", &m, (&arm::PARAMETERS, &m.to_array()), &arm::COORDINATES, &arm::MUSCLES);
    assert!(a.postures >= 3 * 37, "the fixture has the sweep of the three settings and random postures around it");
}

/// The muscle model: `muscles::hill` at the generated lengths against the state
/// OpenSim's DeGrooteFregly2016Muscle reports at the same posture.
#[test]
fn driver_arm_muscle_states_agree_with_opensim() {
    let path = format!("{}/fixtures/opensim/driver_arm_static_opt.json", env!("CARGO_MANIFEST_DIR"));
    let text =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e} (bench/peers/opensim/generate.sh writes it)"));
    let f: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(strings(&f["muscles"], "muscles"), arm::MUSCLES);
    let m = Params::default().model();
    let given: Vec<f64> = f["parameters"].as_array().expect("parameters").iter().map(|p| p[1].as_f64().expect("a value")).collect();
    assert_eq!(given, m.to_array(), "the fixture's parameters are not the model's; run bench/peers/opensim/generate.sh");
    let mut params = [[0.0; 4]; arm::NM];
    m.muscle_parameters(&mut params);
    let mut worst = [0.0f64; 4];
    let postures = f["postures"].as_array().expect("postures");
    for (k, p) in postures.iter().enumerate() {
        let q: [f64; arm::NQ] = numbers(&p["q"], "q").try_into().expect("8 coordinates");
        let mut data = MuscleData::<{ arm::NQ }, { arm::NM }>::default();
        m.muscle_paths(&q, &mut data);
        let mut states = [hill::MuscleState::default(); arm::NM];
        hill::states_at(&params, &data.lengths, &mut states).unwrap_or_else(|e| panic!("posture {k}: {e}"));
        let fields = ["normalized_fiber_length", "pennation_angle", "active_force_length_multiplier", "passive_force_multiplier"];
        let [lt, alpha, fl, fpe] = fields.map(|key| numbers(&p[key], key));
        for (i, s) in states.iter().enumerate() {
            let f_max_cos = params[i][0] * s.cos_pennation;
            let errors = [
                (s.normalized_fiber_length - lt[i]).abs() / lt[i],
                (s.cos_pennation - alpha[i].cos()).abs(),
                (s.active_force_length_multiplier - fl[i]).abs(),
                (s.passive_force / f_max_cos - fpe[i]).abs(),
            ];
            for (w, (e, key)) in worst.iter_mut().zip(errors.iter().zip(fields)) {
                assert!(*e <= REL, "posture {k}, {}: {key} differs from OpenSim's by {e:e}", arm::MUSCLES[i]);
                *w = w.max(*e);
            }
        }
    }
    println!(
        "driver_arm muscle states, {} postures: l~ {:.2e} (relative), cos α {:.2e}, f_L {:.2e}, f_PE {:.2e}",
        postures.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3]
    );
}

/// `muscles::static_opt` on the driver arm against OpenSim's `StaticOptimization`
/// at the 110 sweep postures where it converged (criterion 1e-10).
///
/// The problem is made OpenSim's: its SO takes a muscle's force as
/// a · F_max f_L(l̃) (`calcInextensibleTendonActiveFiberForce` of
/// `DeGrooteFregly2016Muscle` in 4.6: along the fibre, without cos α, and no
/// passive force; bench/peers/opensim/README.md), so the Rust optimiser is given
/// F_act = F_max f_L from `muscles::hill` and F_pas = 0, the moment arms of
/// the generated kernels about the free coordinates and τ of the Rust statics
/// (recomputed here, and checked against OpenSim's inverse dynamics). The
/// activations agree to 1e-5: OpenSim's IPOPT stops at its constraint
/// tolerance (`constr_viol_tol` 1e-4 in acceleration units), which leaves
/// activations a few 1e-6 from the optimum; the Rust side meets τ to 1e-12.
#[test]
fn driver_arm_static_optimisation_agrees_with_opensim() {
    use arm_dynamics::model::muscles::FREE_JOINTS;
    use arm_dynamics::model::statics::statics;
    use muscles::static_opt::{StaticOptOptions, StaticOptProblem, moment_arm_rows, static_optimization};
    use solver::model::StaticsData;

    let path = format!("{}/fixtures/opensim/driver_arm_static_opt.json", env!("CARGO_MANIFEST_DIR"));
    let text =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e} (bench/peers/opensim/generate.sh writes it)"));
    let f: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(strings(&f["free_coordinates"], "free_coordinates"), FREE_JOINTS.map(|j| arm::COORDINATES[j]));
    let (mut worst_a, mut worst_tau, mut compared) = (0.0f64, 0.0f64, 0);
    for p in f["postures"].as_array().expect("postures") {
        let label = &p["posture"];
        let setting = numbers(&label["setting_deg"], "setting_deg");
        let swa = label["swa_deg"].as_f64().expect("swa_deg");
        let params = Params::default().with_shoulders(setting[0], setting[1]);
        let m = params.model();
        let q: [f64; arm::NQ] = numbers(&p["q"], "q").try_into().expect("8 coordinates");
        let tau = statics(&params, &m, &q, swa, &mut StaticsData::default()).tau;
        for (a, b) in tau.iter().zip(numbers(&p["tau_opensim_id"], "tau_opensim_id")) {
            worst_tau = worst_tau.max((a - b).abs());
        }
        if p["converged"].as_bool() != Some(true) {
            continue;
        }
        let mut data = MuscleData::<{ arm::NQ }, { arm::NM }>::default();
        m.muscle_paths(&q, &mut data);
        let mut rows = [[0.0; 4]; arm::NM];
        m.muscle_parameters(&mut rows);
        let mut states = [hill::MuscleState::default(); arm::NM];
        hill::states_at(&rows, &data.lengths, &mut states).expect("the muscles at the sweep's lengths");
        let active: [f64; arm::NM] = std::array::from_fn(|i| rows[i][0] * states[i].active_force_length_multiplier);
        let r = moment_arm_rows(&data.moment_arms, &FREE_JOINTS).unwrap();
        let torques = FREE_JOINTS.map(|j| tau[j]);
        let problem = StaticOptProblem { moment_arms: &r, active_forces: &active, passive_forces: &[0.0; arm::NM], torques: &torques };
        let s = static_optimization(&problem, &StaticOptOptions::default(), None).unwrap_or_else(|e| panic!("{label}: {e}"));
        let theirs = numbers(&p["activations"], "activations");
        for (i, (a, b)) in s.activations.iter().zip(&theirs).enumerate() {
            assert!((a - b).abs() <= 1e-5, "{label}, {}: activation {a} here, {b} in OpenSim", arm::MUSCLES[i]);
            worst_a = worst_a.max((a - b).abs());
        }
        compared += 1;
    }
    assert!(worst_tau <= 1e-12, "OpenSim's inverse dynamics differs from the statics by {worst_tau:e} N·m");
    assert!(compared >= 100, "only {compared} converged postures in the fixture");
    println!(
        "driver_arm static optimisation, {compared} postures: activations within {worst_a:.2e} of OpenSim's; τ within {worst_tau:.2e} N·m"
    );
}

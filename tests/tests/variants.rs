//! The redundant variants of the driver arm (`arm_dynamics::model::variants`):
//! every kernel through the conformance check, and each variant with its new
//! joints at zero against the eight-hinge model.

use arm_dynamics::model::generated::{self as arm, body, q};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::model::variants::{Split, girdle, wrist, wrist_girdle};
use arm_dynamics::model::wheel::{Hand, Wheel};
use model_check::check;
use model_check::conformance::check_model;
use model_check::reference::Reference;
use solver::model::{Constraints, Frames, Kinematics, MassProperties, PointKinematics, Potential};

/// Random eight-hinge configurations (angles over [−π, π]) and wheel angles.
fn states(seed: u64, count: usize) -> Vec<([f64; arm::NQ], [f64; 1])> {
    use rand::Rng;
    let mut rng = check::rng(seed);
    check::states::<{ arm::NQ }>(seed, count).into_iter().map(|(q8, _)| (q8, [rng.random_range(-1.5..1.5)])).collect()
}

/// `got` equals `want` to rounding: within 1e-14 of the largest entry of `want`.
fn assert_same(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}");
    let scale = want.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= 1e-14 * scale, "{what}[{k}]: {g:e} against {w:e} (largest entry {scale:e})");
    }
}

/// The first eight columns of each row.
fn eight_columns<const N: usize>(rows: &[[f64; N]]) -> Vec<f64> {
    rows.iter().flat_map(|r| r[..arm::NQ].iter().copied()).collect()
}

/// The 8×8 block of an N×N matrix, flattened.
fn eight_block<const N: usize>(m: &[[f64; N]; N]) -> Vec<f64> {
    eight_columns(&m[..arm::NQ])
}

/// The rotational inertia of the two point masses of a split forearm+hand
/// about their common CoM, μ d² (1 − e eᵀ) with μ = m_f m_h/(m_f + m_h), d
/// the distance of the two CoMs and e the forearm's axis, as an 8×8 term of
/// M̄: J_ωᵀ μ d² (1 − e eᵀ) J_ω with J_ω the joint axes of each forearm's
/// chain (the eight-hinge model's own axes and frames). What the wrist
/// variant's M̄ has over the eight-hinge model's, whose forearm+hand is one
/// point mass.
fn forearm_dumbbells(m: &arm::Model, p: &Params, q8: &[f64; arm::NQ]) -> [[f64; arm::NQ]; arm::NQ] {
    let mut axes = [[0.0; 3]; arm::NQ];
    m.joint_axes(q8, &mut axes);
    let mut rot = [[[0.0; 3]; 3]; arm::NB];
    let mut org = [[0.0; 3]; arm::NB];
    m.body_frames(q8, &mut rot, &mut org);
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut dm = [[0.0; arm::NQ]; arm::NQ];
    for (hand, forearm, chain) in [
        (Hand::Right, body::FOREARM_R, [q::ALPHA1, q::BETA1, q::GAMMA2, q::BETA2]),
        (Hand::Left, body::FOREARM_L, [q::ALPHA4, q::BETA4, q::GAMMA3, q::BETA3]),
    ] {
        let s = Split::of(p, hand).unwrap();
        let mu = s.forearm_mass * s.hand_mass / s.mass();
        let d = s.forearm + s.hand_com - s.forearm_com;
        let e = [rot[forearm][0][0], rot[forearm][1][0], rot[forearm][2][0]];
        for &i in &chain {
            for &j in &chain {
                let (ai, aj) = (&axes[i], &axes[j]);
                dm[i][j] += mu * d * d * (dot(ai, aj) - dot(ai, &e) * dot(aj, &e));
            }
        }
    }
    dm
}

/// A variant with its new coordinates at zero (`embed`) against the
/// eight-hinge model at random q8 and θ: the hand and elbow points and their
/// Jacobians' eight columns, C(q, θ) and C_q's eight columns, M̄'s 8×8 block
/// (plus `extra_mass`, what the variant's bodies add to it), Q_g's eight
/// entries and K_g's 8×8 block, each to 1e-14 of its largest entry (all but
/// the wrists' M̄ are within 2 ulps of it), and V to 1e-14 of the sum of its
/// terms' sizes.
macro_rules! same_as_eight_hinge {
    ($variant:ident, $model:expr, $extra_mass:expr, $seed:expr) => {{
        use $variant::{NPX, NQ};
        let p = Params::default();
        let eight = p.model();
        let model = $model;
        for (q8, u) in states($seed, 100) {
            let qv = $variant::embed(&q8);
            let points = 3 * arm::NPX;
            let (mut p8, mut pv) = ([0.0; arm::NPX], [0.0; NPX]);
            eight.point_positions(&q8, &mut p8);
            model.point_positions(&qv, &mut pv);
            assert_same("points", &pv[..points / 3], &p8);
            let (mut j8, mut jv) = ([[0.0; arm::NQ]; arm::NPX], [[0.0; NQ]; NPX]);
            eight.point_jacobians(&q8, &mut j8);
            model.point_jacobians(&qv, &mut jv);
            assert_same("point Jacobians", &eight_columns(&jv[..arm::NPX]), &check::flat(&j8));

            let (mut c8, mut cv) = ([0.0; arm::NC], [0.0; arm::NC]);
            let (mut cq8, mut cqv) = ([[0.0; arm::NQ]; arm::NC], [[0.0; NQ]; arm::NC]);
            eight.constraints_and_jacobian(&q8, &u, &mut c8, &mut cq8);
            model.constraints_and_jacobian(&qv, &u, &mut cv, &mut cqv);
            assert_same("C", &cv, &c8);
            assert_same("C_q", &eight_columns(&cqv), &check::flat(&cq8));

            let (mut m8, mut mv) = ([[0.0; arm::NQ]; arm::NQ], [[0.0; NQ]; NQ]);
            eight.mass_matrix(&q8, &mut m8);
            model.mass_matrix(&qv, &mut mv);
            let extra: [[f64; arm::NQ]; arm::NQ] = $extra_mass(&eight, &p, &q8);
            let want: Vec<f64> = check::flat(&m8).iter().zip(check::flat(&extra)).map(|(a, b)| a + b).collect();
            assert_same("M̄", &eight_block(&mv), &want);

            let (mut g8, mut gv) = ([0.0; arm::NQ], [0.0; NQ]);
            eight.generalized_gravity(&q8, &mut g8);
            model.generalized_gravity(&qv, &mut gv);
            assert_same("Q_g", &gv[..arm::NQ], &g8);
            let (mut k8, mut kv) = ([[0.0; arm::NQ]; arm::NQ], [[0.0; NQ]; NQ]);
            eight.gravity_stiffness(&q8, &mut k8);
            model.gravity_stiffness(&qv, &mut kv);
            assert_same("K_g", &eight_block(&kv), &check::flat(&k8));
            // V = Σ m g z is a sum of terms of both signs: to rounding of its terms.
            let (v8, vv) = (eight.potential_energy(&q8), model.potential_energy(&qv));
            let mut x = [0.0; arm::NX];
            eight.com_positions(&q8, &mut x);
            let masses = [eight.m1, eight.m2, eight.m3, eight.m4, eight.m5];
            let terms: f64 = masses.iter().enumerate().map(|(b, m)| m * eight.g * x[3 * b + 2].abs()).sum();
            assert!((vv - v8).abs() <= 1e-14 * terms, "V: {vv:e} against {v8:e} (terms {terms:e})");
        }
    }};
}

/// Nothing: the girdle variant's clavicles do not move with the eight.
fn no_mass(_: &arm::Model, _: &Params, _: &[f64; arm::NQ]) -> [[f64; arm::NQ]; arm::NQ] {
    [[0.0; arm::NQ]; arm::NQ]
}

#[test]
fn wrist_at_zero_is_the_eight_hinge_model() {
    same_as_eight_hinge!(wrist, wrist::model(&Params::default()).unwrap(), forearm_dumbbells, 71);
}

#[test]
fn girdle_at_zero_is_the_eight_hinge_model() {
    same_as_eight_hinge!(girdle, girdle::model(&Params::default()).unwrap(), no_mass, 72);
    // With clavicles of mass too: at zero girdle angles they lie at the
    // shoulders' height and do not move with the eight.
    let heavy = girdle::Model { m_clav_r: 0.3, m_clav_l: 0.35, ..girdle::model(&Params::default()).unwrap() };
    same_as_eight_hinge!(girdle, heavy, no_mass, 73);
}

#[test]
fn wrist_girdle_at_zero_is_the_eight_hinge_model() {
    same_as_eight_hinge!(wrist_girdle, wrist_girdle::model(&Params::default()).unwrap(), forearm_dumbbells, 74);
}

/// The dumbbell term the wrist variant adds to M̄ is not rounding: it is a
/// third of the elbow's diagonal entry, so the test above would fail without it.
#[test]
fn the_wrist_variant_adds_the_dumbbell_inertia() {
    let p = Params::default();
    let q8 = Arm::new(p.clone()).posture(0.0).unwrap();
    let extra = forearm_dumbbells(&p.model(), &p, &q8);
    let s = Split::of(&p, Hand::Right).unwrap();
    let inertia = s.forearm_mass * s.hand_mass / s.mass() * (s.forearm + s.hand_com - s.forearm_com).powi(2);
    assert!((inertia - 0.0194).abs() < 1e-4, "{inertia}");
    // The elbow flexion axis is normal to the forearm: the whole μ d².
    assert!((extra[q::BETA2][q::BETA2] - inertia).abs() < 1e-15, "{extra:?}");
    assert!(inertia > 0.3 * p.m3 * p.cg3 * p.cg3);
}

#[test]
fn every_kernel_against_the_reference() {
    // The muscle kernels are checked too (lengths, moment arms and their
    // derivatives against finite differences, the parameters against the
    // file's formulas): every variant has the eight-hinge model's muscles
    // with their parameters, the wrist variants four wrist muscles per arm more.
    use solver::model::MusclePaths;
    const {
        assert!(<wrist::Model as MusclePaths<{ wrist::NQ }, { wrist::NM }>>::HAS_MUSCLE_PARAMETERS);
        assert!(<girdle::Model as MusclePaths<{ girdle::NQ }, { girdle::NM }>>::HAS_MUSCLE_PARAMETERS);
        assert!(<wrist_girdle::Model as MusclePaths<{ wrist_girdle::NQ }, { wrist_girdle::NM }>>::HAS_MUSCLE_PARAMETERS);
    }
    assert_eq!((wrist::NM, girdle::NM, wrist_girdle::NM), (arm::NM + 8, arm::NM, arm::NM + 8));
    let p = Params::default();
    let m = wrist::model(&p).unwrap();
    let topo = tests::arm_variant_topology("driver_arm_wrist.toml");
    check_model(&m, &Reference::new(&topo, &m.to_array()), 81, 60);

    let topo = tests::arm_variant_topology("driver_arm_girdle.toml");
    let m = girdle::model(&p).unwrap();
    check_model(&m, &Reference::new(&topo, &m.to_array()), 82, 60);
    // The clavicles' own terms, with a mass (and the two sides different).
    let m = girdle::Model { m_clav_r: 0.3, m_clav_l: 0.35, ..m };
    check_model(&m, &Reference::new(&topo, &m.to_array()), 83, 30);

    let topo = tests::arm_variant_topology("driver_arm_wrist_girdle.toml");
    let m = wrist_girdle::model(&p).unwrap();
    check_model(&m, &Reference::new(&topo, &m.to_array()), 84, 40);
    let m = wrist_girdle::Model { m_clav_r: 0.3, m_clav_l: 0.35, ..m };
    check_model(&m, &Reference::new(&topo, &m.to_array()), 85, 20);
}

/// The wrist axes as the topology file says: in the quarter-to-three grip
/// (the eight-hinge posture at θ = 0) each forearm's z points up (the
/// thumb), and its y toward the wheel's centre from the right grip and away
/// from it from the left one (the palms face the centre: flexion turns the
/// right hand toward +y, the left toward −y). Away from θ = 0 the eight-hinge
/// forearms do not turn with the rim (at −60° the right forearm's y is
/// normal to the direction of the centre), so the palms' direction there is
/// the wrists' to take.
#[test]
fn in_the_grip_the_forearm_z_is_the_thumb_and_y_the_palm_normal() {
    let p = Params::default();
    let (a, m, wheel) = (Arm::new(p.clone()), p.model(), Wheel::new(&p));
    for swa in [0.0f64, -10.0, 10.0] {
        let q8 = a.posture(swa).unwrap();
        let mut rot = [[[0.0; 3]; 3]; arm::NB];
        let mut org = [[0.0; 3]; arm::NB];
        m.body_frames(&q8, &mut rot, &mut org);
        for (hand, forearm, palm) in [(Hand::Right, body::FOREARM_R, 1.0), (Hand::Left, body::FOREARM_L, -1.0)] {
            let grip = wheel.grip(hand, swa.to_radians());
            let to_centre: Vec<f64> = (0..3).map(|k| wheel.centre[k] - grip[k]).collect();
            let n = (to_centre.iter().map(|v| v * v).sum::<f64>()).sqrt();
            let y_toward_centre = (0..3).map(|k| rot[forearm][k][1] * to_centre[k] / n).sum::<f64>();
            assert!(palm * y_toward_centre > 0.6, "{hand:?} at {swa}°: y·(to the centre) = {y_toward_centre}");
            assert!(rot[forearm][2][2] > 0.6, "{hand:?} at {swa}°: z up {}", rot[forearm][2][2]);
        }
    }
}

/// The girdle's signs as the topology file says, from the shoulder points.
#[test]
fn the_girdle_signs() {
    let m = girdle::model(&Params::default()).unwrap();
    let mut q = girdle::embed(&[0.0; arm::NQ]);
    let shoulders = |q: &[f64; girdle::NQ]| {
        let mut p = [0.0; girdle::NPX];
        m.point_positions(q, &mut p);
        let at = |i: usize| [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        (at(girdle::point::SHOULDER_R), at(girdle::point::SHOULDER_L))
    };
    let (a0, f0) = shoulders(&q);
    assert_eq!((a0, f0), ([0.0, 0.0, 0.0], [0.0, m.l1, 0.0]), "A and F of the eight-hinge model");
    let moved = |q: &mut [f64; girdle::NQ], i: usize| {
        q[i] = 0.1;
        let s = shoulders(q);
        q[i] = 0.0;
        s
    };
    assert!(moved(&mut q, girdle::q::CLAV_PROT_R).0[0] > 0.0, "right protraction: A forward");
    assert!(moved(&mut q, girdle::q::CLAV_PROT_L).1[0] < 0.0, "left retraction: F backward");
    assert!(moved(&mut q, girdle::q::CLAV_ELEV_R).0[2] < 0.0, "right depression: A down");
    assert!(moved(&mut q, girdle::q::CLAV_ELEV_L).1[2] > 0.0, "left elevation: F up");
}

/// The wrist's signs as the topology file says, from the grip points at the
/// zero posture (forearms straight ahead, frames those of the world).
#[test]
fn the_wrist_signs() {
    let m = wrist::model(&Params::default()).unwrap();
    let mut q = wrist::embed(&[0.0; arm::NQ]);
    let grips = |q: &[f64; wrist::NQ]| {
        let mut p = [0.0; wrist::NPX];
        m.point_positions(q, &mut p);
        let at = |i: usize| [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        (at(wrist::point::HAND_R), at(wrist::point::HAND_L))
    };
    let (c0, d0) = grips(&q);
    let moved = |q: &mut [f64; wrist::NQ], i: usize| {
        q[i] = 0.1;
        let s = grips(q);
        q[i] = 0.0;
        s
    };
    assert!(moved(&mut q, wrist::q::WRIST_FLEX_R).0[1] > c0[1], "right flexion: toward the palm, +y");
    assert!(moved(&mut q, wrist::q::WRIST_FLEX_L).1[1] > d0[1], "left extension: toward the back of the hand, +y");
    assert!(moved(&mut q, wrist::q::WRIST_DEV_R).0[2] < c0[2], "right ulnar deviation: down");
    assert!(moved(&mut q, wrist::q::WRIST_DEV_L).1[2] < d0[2], "left ulnar deviation: down");
}

/// At zero new angles every muscle of the eight-hinge model is in each
/// variant, under its name and at its index, with the same length, the same
/// moment arms about the eight hinges and the same derivatives of them (8×8)
/// to 1e-12 (m, m/rad) at random configurations; the variants' own muscles
/// (the wrists') come after the 38. The same Hill parameters, exactly.
macro_rules! same_muscles_as_eight_hinge {
    ($variant:ident, $seed:expr) => {{
        use solver::model::{MuscleData, MusclePaths};
        let p = Params::default();
        let (eight, model) = (p.model(), $variant::model(&p).unwrap());
        assert_eq!(&$variant::MUSCLES[..arm::NM], &arm::MUSCLES[..], "the first 38 in the eight-hinge order");
        let (mut p8, mut pv) = ([[0.0; 4]; arm::NM], [[0.0; 4]; $variant::NM]);
        eight.muscle_parameters(&mut p8);
        model.muscle_parameters(&mut pv);
        assert_eq!(&pv[..arm::NM], &p8[..]);
        let mut d8 = MuscleData::<{ arm::NQ }, { arm::NM }>::default();
        let mut dv = Box::new(MuscleData::<{ $variant::NQ }, { $variant::NM }>::default());
        for (q8, _) in states($seed, 50) {
            eight.muscle_paths(&q8, &mut d8);
            model.muscle_paths(&$variant::embed(&q8), &mut dv);
            for m in 0..arm::NM {
                let name = arm::MUSCLES[m];
                assert!((dv.lengths[m] - d8.lengths[m]).abs() <= 1e-12, "{name}: l {} against {}", dv.lengths[m], d8.lengths[m]);
                for i in 0..arm::NQ {
                    let (r, r8) = (dv.moment_arms[m][i], d8.moment_arms[m][i]);
                    assert!((r - r8).abs() <= 1e-12, "{name}: r about {} {r} against {r8}", arm::COORDINATES[i]);
                    for j in 0..arm::NQ {
                        let (d, d8) = (dv.moment_arm_derivatives[m][i][j], d8.moment_arm_derivatives[m][i][j]);
                        assert!((d - d8).abs() <= 1e-12, "{name}: dr[{i}][{j}] {d} against {d8}");
                    }
                }
            }
        }
    }};
}

#[test]
fn at_zero_the_variants_muscles_are_the_eight_hinge_muscles() {
    same_muscles_as_eight_hinge!(wrist, 91);
    same_muscles_as_eight_hinge!(girdle, 92);
    same_muscles_as_eight_hinge!(wrist_girdle, 93);
}

/// The wrist muscles the wrist variants add hold both wrist coordinates in
/// both directions at the grip posture (SWA 0, wrists at zero): for each of
/// wrist_flex and wrist_dev of each arm some muscle has a positive and some a
/// negative moment arm of at least 5 mm; and without them (the eight-hinge
/// set: FCR alone crosses the wrist) one direction of each is missing.
#[test]
fn the_wrist_muscles_hold_the_wrist_both_ways() {
    use solver::model::{MuscleData, MusclePaths};
    let p = Params::default();
    let model = wrist::model(&p).unwrap();
    let q = wrist::embed(&Arm::new(p.clone()).posture(0.0).unwrap());
    let mut d = Box::new(MuscleData::<{ wrist::NQ }, { wrist::NM }>::default());
    model.muscle_paths(&q, &mut d);
    for &j in &wrist::EXTRA {
        let arms = |muscles: std::ops::Range<usize>| -> (f64, f64) {
            let r: Vec<f64> = muscles.map(|m| d.moment_arms[m][j]).collect();
            (r.iter().copied().fold(f64::NEG_INFINITY, f64::max), r.iter().copied().fold(f64::INFINITY, f64::min))
        };
        let (most, least) = arms(0..wrist::NM);
        assert!(most > 5e-3 && least < -5e-3, "{}: moment arms {least} to {most}", wrist::COORDINATES[j]);
        let (most, least) = arms(0..arm::NM);
        assert!(most < 1e-12 || least > -1e-12, "{}: the 38 alone span {least} to {most}", wrist::COORDINATES[j]);
    }
}

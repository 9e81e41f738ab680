//! Finite differences, seeded random states and comparisons with tolerances
//! that follow from the step; [`check_potential`], the conformance check
//! of the `Potential` kernels (V and K_g); and [`check_muscles`], that of the
//! `MusclePaths` kernels.

use model_runtime::model::{MassProperties, MuscleData, MusclePaths, Potential};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use crate::conformance::{EXACT_TOL, FD_TOL};
use crate::reference::Reference;

/// Central difference step for first derivatives: truncation h² ≈ 1e-10 and
/// rounding ε/h ≈ 1e-11, both well below the 1e-7 relative tolerance.
pub const H: f64 = 1e-5;

/// ∂f/∂x by central differences, row-major (rows: outputs of f).
pub fn jacobian(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64]) -> Vec<Vec<f64>> {
    let n = x.len();
    let m = f(x).len();
    let mut jac = vec![vec![0.0; n]; m];
    for j in 0..n {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[j] += H;
        xm[j] -= H;
        let (fp, fm) = (f(&xp), f(&xm));
        for i in 0..m {
            jac[i][j] = (fp[i] - fm[i]) / (2.0 * H);
        }
    }
    jac
}

/// d/ds f(x + s v) at s = 0, by central differences.
pub fn directional(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], v: &[f64]) -> Vec<f64> {
    let xp: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + H * b).collect();
    let xm: Vec<f64> = x.iter().zip(v).map(|(a, b)| a - H * b).collect();
    f(&xp).iter().zip(f(&xm)).map(|(p, m)| (p - m) / (2.0 * H)).collect()
}

/// Asserts |got − want| ≤ tol · (|want| + ‖want‖∞) entry by entry: relative to
/// the entry, with the size of the whole quantity as the floor for entries near zero.
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_close_floor(what, got, want, tol, 0.0);
}

/// Like [`assert_close`], with the floor at least `floor`. A reference
/// obtained by finite differences carries an error relative to the size of the
/// quantities that were differenced, not to its own size (which may be zero):
/// `floor` is that size.
pub fn assert_close_floor(what: &str, got: &[f64], want: &[f64], tol: f64, floor: f64) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(floor, |a, b| a.max(b.abs())).max(f64::MIN_POSITIVE);
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g.is_finite(), "{what}[{i}] is {g}");
        assert!(
            (g - w).abs() <= tol * (w.abs() + scale),
            "{what}[{i}]: got {g:e}, want {w:e} (difference {:e}, tolerance {:e})",
            (g - w).abs(),
            tol * (w.abs() + scale)
        );
    }
}

/// A slice as a fixed-size array (the finite differences work on slices, the kernels on arrays).
pub fn to_array<const N: usize>(v: &[f64]) -> [f64; N] {
    v.try_into().unwrap_or_else(|_| panic!("a vector of {N}, found {}", v.len()))
}

/// The largest magnitude in `v`: the size a relative tolerance is taken of.
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Flattens a row-major nested array.
pub fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// Seeded random states (q, q̇): angles in [−π, π], rates in [−2, 2] rad/s.
pub fn states<const N: usize>(seed: u64, count: usize) -> Vec<([f64; N], [f64; N])> {
    let mut rng = SmallRng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let q = std::array::from_fn(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
            let qd = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
            (q, qd)
        })
        .collect()
}

/// A seeded generator for other random inputs.
pub fn rng(seed: u64) -> SmallRng {
    SmallRng::seed_from_u64(seed)
}

/// Checks the `Potential` kernels of `model` at `count` seeded random states
/// (thesis eq. 14, with Q_g of eq. 9 and 12):
///
/// * V against −Σ m_b gravity · x_b of the run-time `reference`, to the
///   rounding of the sum (relative to Σ m_b |gravity|₁ ‖x‖∞, the size of its terms);
/// * −∂V/∂q, by central differences of the generated V, against Q_g;
/// * K_g against central differences of Q_g, and symmetric bit for bit.
///
/// The differences are good relative to the size of what was differenced (V
/// and Q_g; the coordinates are angles, so all three have the unit of an
/// energy), which is their floor.
pub fn check_potential<M, const NQ: usize>(model: &M, reference: &Reference<'_>, seed: u64, count: usize)
where
    M: Potential<NQ> + MassProperties<NQ>,
{
    let masses = reference.masses();
    let gravity = reference.gravity();
    for (q, _) in states::<NQ>(seed, count) {
        // V against the reference.
        let v = model.potential_energy(&q);
        let x = reference.com(&q);
        let x_size = max_abs(&x);
        let v_size = masses.iter().sum::<f64>() * gravity.abs().sum() * x_size;
        assert_close_floor("V", &[v], &[reference.potential(&q)], EXACT_TOL, v_size);

        // Q_g = −∂V/∂q.
        let mut qg = [0.0; NQ];
        model.generalized_gravity(&q, &mut qg);
        let grad = jacobian(&|w: &[f64]| vec![model.potential_energy(&to_array::<NQ>(w))], &q);
        let want: Vec<f64> = grad[0].iter().map(|d| -d).collect();
        assert_close_floor("-dV/dq", &qg, &want, FD_TOL, v_size);

        // K_g = ∂Q_g/∂q.
        let mut k = [[0.0; NQ]; NQ];
        model.gravity_stiffness(&q, &mut k);
        let of_q = |w: &[f64]| {
            let mut out = [0.0; NQ];
            model.generalized_gravity(&to_array::<NQ>(w), &mut out);
            out.to_vec()
        };
        let qg_size = max_abs(&qg);
        assert_close_floor("K_g", &flat(&k), &jacobian(&of_q, &q).concat(), FD_TOL, qg_size);
        for (i, row) in k.iter().enumerate() {
            for (j, kij) in row.iter().enumerate() {
                assert_eq!(*kij, k[j][i], "K_g is symmetric ({i}, {j})");
            }
        }
    }
}

/// Checks the `MusclePaths` kernels of `model` at `count` seeded random states:
///
/// * the lengths l against the run-time `reference` (the path points placed
///   by its nalgebra frames), to the rounding of the sum (relative to the
///   longest muscle);
/// * the moment arms r against −∂l/∂q by central differences of the
///   generated lengths, and ∂r/∂q against central differences of the
///   generated moment arms, both to [`FD_TOL`] relative to the longest muscle
///   (the size of what was differenced: the coordinates are angles);
/// * ∂r/∂q symmetric in its last two indices, bit for bit, and `muscle_paths`
///   equal to the three separate kernels, bit for bit;
/// * `muscle_parameters` against the reference's evaluation of the same
///   formulas, to [`EXACT_TOL`], and all zero when the model has none
///   (`HAS_MUSCLE_PARAMETERS` false).
///
/// A model without muscles (NM = 0) passes trivially.
pub fn check_muscles<M, const NQ: usize, const NM: usize>(model: &M, reference: &Reference<'_>, seed: u64, count: usize)
where
    M: MusclePaths<NQ, NM>,
{
    let mut p = [[f64::NAN; 4]; NM];
    model.muscle_parameters(&mut p);
    let want = reference.muscle_parameters();
    assert_eq!(want.len(), NM, "the reference has NM muscles");
    if M::HAS_MUSCLE_PARAMETERS {
        for (m, (got, want)) in p.iter().zip(&want).enumerate() {
            let size = max_abs(&want[..]);
            assert_close_floor(&format!("parameters of muscle {m}"), got, want, EXACT_TOL, size);
        }
    } else {
        assert!(p.iter().flatten().all(|&v| v == 0.0), "a model without muscle parameters gives zeros: {p:?}");
    }

    for (q, _) in states::<NQ>(seed ^ 0x6d75, count) {
        let mut l = [0.0; NM];
        model.muscle_lengths(&q, &mut l);
        let want = reference.muscle_lengths(&q);
        let l_size = max_abs(&want);
        assert_close_floor("muscle lengths", &l, &want, EXACT_TOL, l_size);

        // r = −∂l/∂q.
        let mut r = [[0.0; NQ]; NM];
        model.muscle_moment_arms(&q, &mut r);
        let lengths = |w: &[f64]| {
            let mut out = [0.0; NM];
            model.muscle_lengths(&to_array::<NQ>(w), &mut out);
            out.to_vec()
        };
        let want: Vec<f64> = jacobian(&lengths, &q).concat().iter().map(|d| -d).collect();
        assert_close_floor("moment arms", &flat(&r), &want, FD_TOL, l_size);

        // ∂r/∂q, and its symmetry.
        let mut dr = [[[0.0; NQ]; NQ]; NM];
        model.muscle_moment_arm_derivatives(&q, &mut dr);
        let arms = |w: &[f64]| {
            let mut out = [[0.0; NQ]; NM];
            model.muscle_moment_arms(&to_array::<NQ>(w), &mut out);
            flat(&out)
        };
        let got: Vec<f64> = dr.iter().flat_map(|m| flat(m)).collect();
        assert_close_floor("moment arm derivatives", &got, &jacobian(&arms, &q).concat(), FD_TOL, l_size);
        for (m, d) in dr.iter().enumerate() {
            for (i, row) in d.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    assert_eq!(*v, d[j][i], "dr/dq of muscle {m} is symmetric ({i}, {j})");
                }
            }
        }

        let mut data = MuscleData::default();
        model.muscle_paths(&q, &mut data);
        let separate = MuscleData { lengths: l, moment_arms: r, moment_arm_derivatives: dr };
        assert_eq!(data, separate, "muscle_paths equals the separate kernels");
    }
}

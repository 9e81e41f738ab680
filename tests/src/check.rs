//! Finite differences, seeded random states and comparisons with tolerances that follow from the step.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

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

//! Each path against the others, against the fixed-size code, against closed
//! forms, and on inputs that must fail.
//!
//! Tolerances. The random matrices are A = B Bᵀ / n + I with B's entries in
//! ±1, so A's eigenvalues lie in \[1, ~5\] and cond(A) ≲ 5; Cholesky is
//! backward stable with ‖ΔA‖ ≤ c n ε ‖A‖ (Higham, *Accuracy and Stability*,
//! thm. 10.3), so two correct factorisations that round differently give
//! solutions apart by about cond · n · ε ≈ 5 · 128 · 1.1e-16 ≈ 7e-14 of ‖x‖:
//! the tests allow 1e-12 relative (measured: at most 1.3e-15, at n = 128).
//! The saddle-point systems multiply that by cond(S) for S = Φ_z M⁻¹ Φ_zᵀ,
//! which the generator keeps of order 1e2 at most by adding 2 to one entry of
//! each row of Φ_z (rows ±0.5 otherwise): 5 · 1e2 · 96 · 1.1e-16 ≈ 5e-12, so
//! they allow 1e-11 relative (measured: at most 8.7e-15), and check each
//! solution's backward error ‖K x − r‖∞ / (‖K‖∞ ‖x‖∞ + ‖r‖∞) against 1e-14
//! (measured: at most 4.9e-16; a backward-stable solve gives a few n ε).

#![allow(clippy::needless_range_loop)]

use super::dense::FaerCholesky;
use super::hand::HandCholesky;
use super::sparse::{SparseCholesky, SparseKkt, from_row_major, kkt_matrix};
use super::*;
use crate::cholesky::Cholesky;
use crate::dynamics::{Terms, accelerations};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

/// A = B Bᵀ / n + I, row-major.
fn spd(rng: &mut SmallRng, n: usize) -> Vec<f64> {
    let b: Vec<f64> = (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            let s: f64 = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum();
            a[i * n + j] = s / n as f64 + if i == j { 1.0 } else { 0.0 };
        }
    }
    a
}

/// Φ_z, m × n: random entries in ±0.5 plus 1 at (r, r · n / m), so the rows
/// are independent and S well conditioned.
fn jacobian(rng: &mut SmallRng, m: usize, n: usize) -> Vec<f64> {
    let mut j: Vec<f64> = (0..m * n).map(|_| rng.random_range(-0.5..0.5)).collect();
    for r in 0..m {
        j[r * n + r * n / m] += 2.0;
    }
    j
}

fn vector(rng: &mut SmallRng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    norm(&d) / norm(b).max(f64::MIN_POSITIVE)
}

/// ‖K x − r‖∞ / (‖K‖∞ ‖x‖∞ + ‖r‖∞) of a saddle-point solution.
fn residual(p: &Saddle<'_>, s: &SaddleSolution) -> f64 {
    let (n, m) = (p.n, p.m);
    let mut worst = 0.0f64;
    let mut knorm = 0.0f64;
    for i in 0..n {
        let r: f64 = (0..n).map(|k| p.mass[i * n + k] * s.zdd[k]).sum::<f64>()
            + (0..m).map(|r| p.jac[r * n + i] * s.lambda[r]).sum::<f64>()
            - p.force[i];
        worst = worst.max(r.abs());
        knorm = knorm.max((0..n).map(|k| p.mass[i * n + k].abs()).sum::<f64>() + (0..m).map(|r| p.jac[r * n + i].abs()).sum::<f64>());
    }
    for r in 0..m {
        let v: f64 = (0..n).map(|k| p.jac[r * n + k] * s.zdd[k]).sum::<f64>() - p.gamma[r];
        worst = worst.max(v.abs());
    }
    let x = norm(&s.zdd).max(norm(&s.lambda));
    worst / (knorm * x + norm(p.force).max(norm(p.gamma)))
}

fn sparse_solutions(p: &Saddle<'_>) -> (SaddleSolution, SaddleSolution) {
    let (mass, jac) = (from_row_major(p.mass, p.n, p.n), from_row_major(p.jac, p.m, p.n));
    let chol = SparseCholesky::new(mass.as_ref()).expect("positive definite");
    let schur = sparse::schur(&chol, jac.as_ref(), p.force, p.gamma).expect("regular");
    let kkt = kkt_matrix(mass.as_ref(), jac.as_ref()).expect("shapes");
    let lu = SparseKkt::new(kkt.as_ref(), p.n).expect("regular").solve(p.force, p.gamma).expect("regular");
    (schur, lu)
}

#[test]
fn the_hand_path_gives_the_fixed_size_bits() {
    fn check<const N: usize>(rng: &mut SmallRng) {
        let a = spd(rng, N);
        let fixed_a: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| a[i * N + j]));
        let b = vector(rng, N);
        let (fixed, hand) = (Cholesky::new(&fixed_a), HandCholesky::new(&a, N));
        assert_eq!(fixed.pivot_ratio().to_bits(), hand.pivot_ratio().to_bits());
        let mut x: [f64; N] = std::array::from_fn(|i| b[i]);
        let mut y = b.clone();
        fixed.solve(&mut x);
        hand.solve(&mut y);
        assert_eq!(x.map(f64::to_bits).to_vec(), y.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "N = {N}");
    }
    let mut rng = SmallRng::seed_from_u64(0xfac7);
    check::<1>(&mut rng);
    check::<3>(&mut rng);
    check::<7>(&mut rng);
    check::<16>(&mut rng);
}

#[test]
fn the_hand_saddle_gives_the_bits_of_accelerations() {
    fn check<const N: usize, const M: usize>(rng: &mut SmallRng) {
        let (a, j, f, g) = (spd(rng, N), jacobian(rng, M, N), vector(rng, N), vector(rng, M));
        let terms = Terms::<N, M> {
            mass: std::array::from_fn(|r| std::array::from_fn(|c| a[r * N + c])),
            force: std::array::from_fn(|i| f[i]),
            jac: std::array::from_fn(|r| std::array::from_fn(|c| j[r * N + c])),
            gamma: std::array::from_fn(|i| g[i]),
            ..Terms::default()
        };
        let want = accelerations(0.0, &terms).expect("regular");
        let got = hand::saddle(&Saddle { n: N, m: M, mass: &a, jac: &j, force: &f, gamma: &g }).expect("regular");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&want.zdd), bits(&got.zdd), "z̈, N = {N}, M = {M}");
        assert_eq!(bits(&want.lambda), bits(&got.lambda), "λ, N = {N}, M = {M}");
    }
    let mut rng = SmallRng::seed_from_u64(0x5add);
    check::<7, 6>(&mut rng);
    check::<8, 6>(&mut rng);
    check::<16, 8>(&mut rng);
    check::<3, 0>(&mut rng);
}

#[test]
fn every_cholesky_agrees_with_the_others() {
    let mut rng = SmallRng::seed_from_u64(0xc40);
    for n in [1, 2, 5, 16, 31, 32, 33, 64, 128] {
        let (a, b) = (spd(&mut rng, n), vector(&mut rng, n));
        let solve = |f: &dyn Fn(&mut [f64])| {
            let mut x = b.clone();
            f(&mut x);
            x
        };
        let hand = HandCholesky::new(&a, n);
        let faer = FaerCholesky::new(&a, n);
        let sparse = SparseCholesky::new(from_row_major(&a, n, n).as_ref()).expect("positive definite");
        let (xh, xf, xs) = (solve(&|x| hand.solve(x)), solve(&|x| faer.solve(x)), solve(&|x| sparse.solve(x)));
        assert!(rel(&xf, &xh) < 1e-12, "n = {n}: faer against hand {:e}", rel(&xf, &xh));
        assert!(rel(&xs, &xh) < 1e-12, "n = {n}: sparse against hand {:e}", rel(&xs, &xh));
        // The pivots of one factorisation, the product of the other's.
        assert!((hand.pivot_ratio() - faer.pivot_ratio()).abs() < 1e-12 * hand.pivot_ratio(), "n = {n}");
        let log_det: f64 = (0..n).map(|j| (1.0 / (hand_inv(&hand, j) * hand_inv(&hand, j))).ln()).sum();
        assert!(
            (sparse.log_det() - log_det).abs() < 1e-12 * log_det.abs().max(1.0),
            "n = {n}: ln det {} against {log_det}",
            sparse.log_det()
        );
        // A x = b to rounding.
        let r: f64 = (0..n).map(|i| ((0..n).map(|k| a[i * n + k] * xh[k]).sum::<f64>() - b[i]).abs()).fold(0.0, f64::max);
        assert!(r < 1e-13 * n as f64, "n = {n}: residual {r:e}");
    }
}

/// 1 / L_jj of the hand-written factor, by solving with e_j (L⁻¹ e_j has L_jj⁻¹ at j).
fn hand_inv(c: &HandCholesky, j: usize) -> f64 {
    let mut e = vec![0.0; c.dim()];
    e[j] = 1.0;
    c.forward(&mut e);
    e[j]
}

#[test]
fn every_saddle_path_agrees_with_the_others() {
    let mut rng = SmallRng::seed_from_u64(0x5ad2);
    for case in 0..40 {
        let n = [2, 3, 4, 8, 12, 23, 24, 25, 48, 96][case % 10];
        let m = rng.random_range(0..=n / 2).max(if case % 3 == 0 { n / 2 } else { 0 });
        let (a, j, f, g) = (spd(&mut rng, n), jacobian(&mut rng, m, n), vector(&mut rng, n), vector(&mut rng, m));
        let p = Saddle { n, m, mass: &a, jac: &j, force: &f, gamma: &g };
        let hand = hand::saddle(&p).expect("regular");
        let faer = dense::saddle(&p).expect("regular");
        let (schur, lu) = sparse_solutions(&p);
        for (name, s) in [("hand", &hand), ("faer", &faer), ("sparse Schur", &schur), ("sparse KKT", &lu)] {
            assert!(residual(&p, s) < 1e-14, "case {case} n = {n} m = {m}: {name} residual {:e}", residual(&p, s));
            assert!(rel(&s.zdd, &hand.zdd) < 1e-11, "case {case}: {name} z̈ {:e}", rel(&s.zdd, &hand.zdd));
            assert!(m == 0 || rel(&s.lambda, &hand.lambda) < 1e-11, "case {case}: {name} λ {:e}", rel(&s.lambda, &hand.lambda));
        }
        assert!((faer.schur_pivot_ratio - hand.schur_pivot_ratio).abs() < 1e-11 * hand.schur_pivot_ratio, "case {case}");
        assert_eq!(saddle_point(&p).expect("regular"), if n < SADDLE_CROSSOVER { hand } else { faer });
    }
}

#[test]
fn closed_forms() {
    // A = [[4, 2], [2, 3]] = L Lᵀ with L = [[2, 0], [1, √2]]; A⁻¹ = [[3, −2], [−2, 4]] / 8.
    let a = [4.0, 2.0, 2.0, 3.0];
    let want = [(3.0 * 1.0 - 2.0 * 5.0) / 8.0, (-2.0 * 1.0 + 4.0 * 5.0) / 8.0];
    let hand = HandCholesky::new(&a, 2);
    let faer = FaerCholesky::new(&a, 2);
    let sparse = SparseCholesky::new(from_row_major(&a, 2, 2).as_ref()).expect("positive definite");
    assert_eq!(faer.l()[(0, 0)], 2.0);
    assert_eq!(faer.l()[(1, 0)], 1.0);
    assert!((faer.l()[(1, 1)] - 2f64.sqrt()).abs() < 3e-16);
    // Pivots 4 and 2: ratio 1/2 (exact in both).
    assert_eq!(hand.pivot_ratio(), 0.5);
    assert!((faer.pivot_ratio() - 0.5).abs() < 1e-15);
    for (name, solve) in
        [("hand", &(|x: &mut [f64]| hand.solve(x)) as &dyn Fn(&mut [f64])), ("faer", &|x| faer.solve(x)), ("sparse", &|x| sparse.solve(x))]
    {
        let mut x = [1.0, 5.0];
        solve(&mut x);
        assert!(rel(&x, &want) < 4e-16, "{name}: {x:?} against {want:?}");
    }
    // A diagonal A: x_i = b_i / a_ii (to the rounding of 1/√a twice).
    let d = [2.0, 0.0, 0.0, 0.0, 8.0, 0.0, 0.0, 0.0, 0.5];
    for x in [Spd::new(&d, 3), Spd::Faer(FaerCholesky::new(&d, 3))].map(|c| {
        let mut b = [1.0, 1.0, 1.0];
        c.solve(&mut b);
        b
    }) {
        assert!(rel(&x, &[0.5, 0.125, 2.0]) < 3e-16, "{x:?}");
    }
    // Two masses m₁, m₂ held together (z₁ − z₂ = 0) under forces f₁, f₂:
    // z̈₁ = z̈₂ = (f₁ + f₂)/(m₁ + m₂), λ = f₁ − m₁ z̈ (m₁ z̈₁ + λ = f₁).
    // Each result is some ten rounded operations (two square roots, their
    // reciprocals, S, two substitutions each way) from the data: 10 ε.
    let (m1, m2, f1, f2) = (2.0, 3.0, 1.0, -4.0);
    let acc = (f1 + f2) / (m1 + m2);
    let p = Saddle { n: 2, m: 1, mass: &[m1, 0.0, 0.0, m2], jac: &[1.0, -1.0], force: &[f1, f2], gamma: &[0.0] };
    let (schur, lu) = sparse_solutions(&p);
    for (name, s) in
        [("hand", hand::saddle(&p).unwrap()), ("faer", dense::saddle(&p).unwrap()), ("sparse Schur", schur), ("sparse KKT", lu)]
    {
        assert!(rel(&s.zdd, &[acc, acc]) < 10.0 * f64::EPSILON, "{name}: {:?}", s.zdd);
        assert!(rel(&s.lambda, &[f1 - m1 * acc]) < 10.0 * f64::EPSILON, "{name}: {:?}", s.lambda);
    }
}

#[test]
fn not_positive_definite_is_an_error_with_its_pivot_ratio() {
    let indefinite = [1.0, 2.0, 2.0, 1.0];
    let singular = [1.0, 1.0, 1.0, 1.0];
    let nan = [f64::NAN, 0.0, 0.0, 1.0];
    for a in [indefinite, singular, nan] {
        assert_eq!(HandCholesky::new(&a, 2).pivot_ratio(), 0.0, "{a:?}");
        assert_eq!(FaerCholesky::new(&a, 2).pivot_ratio(), 0.0, "{a:?}");
        let sparse = SparseCholesky::new(from_row_major(&a, 2, 2).as_ref());
        assert!(matches!(sparse, Err(FactorError::NotDefinite { pivot_ratio }) if pivot_ratio == 0.0), "{a:?}: {sparse:?}");
        let p = Saddle { n: 2, m: 1, mass: &a, jac: &[1.0, 0.0], force: &[1.0, 1.0], gamma: &[0.0] };
        for r in [hand::saddle(&p), dense::saddle(&p), saddle_point(&p)] {
            assert!(
                matches!(r, Err(FactorError::NotDefinite { pivot_ratio }) if pivot_ratio < crate::dynamics::RANK_TOLERANCE),
                "{a:?}: {r:?}"
            );
        }
    }
    // Large n through the faer path of the dispatch: an indefinite 64 × 64 (one negative diagonal entry).
    let mut rng = SmallRng::seed_from_u64(0x1def);
    let mut a = spd(&mut rng, 64);
    a[40 * 64 + 40] = -3.0;
    assert!(matches!(Spd::new(&a, 64), Spd::Faer(_)));
    assert_eq!(Spd::new(&a, 64).pivot_ratio(), 0.0);
    assert!(matches!(SparseCholesky::new(from_row_major(&a, 64, 64).as_ref()), Err(FactorError::NotDefinite { .. })));
    assert!(matches!(FactorError::NotDefinite { pivot_ratio: 0.0 }.at(1.5), DynamicsError::MassNotDefinite { t: 1.5, pivot_ratio: 0.0 }));
}

#[test]
fn dependent_constraint_rows_are_singular() {
    let mut rng = SmallRng::seed_from_u64(0xdead);
    for n in [6, 40] {
        let m = n / 2;
        let (a, mut j, f, g) = (spd(&mut rng, n), jacobian(&mut rng, m, n), vector(&mut rng, n), vector(&mut rng, m));
        // The last row a copy of the first.
        for k in 0..n {
            j[(m - 1) * n + k] = j[k];
        }
        let p = Saddle { n, m, mass: &a, jac: &j, force: &f, gamma: &g };
        for (name, r) in [("hand", hand::saddle(&p)), ("faer", dense::saddle(&p)), ("dispatch", saddle_point(&p))] {
            assert!(
                matches!(r, Err(FactorError::Singular { pivot_ratio }) if pivot_ratio < crate::dynamics::RANK_TOLERANCE),
                "n = {n} {name}: {r:?}"
            );
        }
        let (mass, jac) = (from_row_major(&a, n, n), from_row_major(&j, m, n));
        let chol = SparseCholesky::new(mass.as_ref()).expect("positive definite");
        let r = sparse::schur(&chol, jac.as_ref(), &f, &g);
        assert!(matches!(r, Err(FactorError::Singular { .. })), "n = {n} sparse Schur: {r:?}");
        let kkt = kkt_matrix(mass.as_ref(), jac.as_ref()).expect("shapes");
        let r = SparseKkt::new(kkt.as_ref(), n).and_then(|k| k.solve(&f, &g));
        assert!(matches!(r, Err(FactorError::Singular { .. })), "n = {n} sparse KKT: {r:?}");
    }
}

#[test]
fn a_zero_constraint_row_is_singular() {
    // Φ_z's second row all zeros: K has an empty row and column, S a zero pivot.
    let (a, j) = ([2.0, 0.5, 0.5, 1.0], [1.0, 1.0, 0.0, 0.0]);
    let p = Saddle { n: 2, m: 2, mass: &a, jac: &j, force: &[1.0, 0.0], gamma: &[0.0, 0.0] };
    for r in [hand::saddle(&p), dense::saddle(&p)] {
        assert!(matches!(r, Err(FactorError::Singular { pivot_ratio }) if pivot_ratio == 0.0), "{r:?}");
    }
    let (mass, jac) = (from_row_major(&a, 2, 2), from_row_major(&j, 2, 2));
    let r = sparse::schur(&SparseCholesky::new(mass.as_ref()).expect("positive definite"), jac.as_ref(), p.force, p.gamma);
    assert!(matches!(r, Err(FactorError::Singular { .. })), "{r:?}");
    let kkt = kkt_matrix(mass.as_ref(), jac.as_ref()).expect("shapes");
    let r = SparseKkt::new(kkt.as_ref(), 2).and_then(|k| k.solve(p.force, p.gamma));
    assert!(matches!(r, Err(FactorError::Singular { .. })), "{r:?}");
}

#[test]
fn wrong_shapes_are_errors() {
    let p = Saddle { n: 2, m: 1, mass: &[1.0, 0.0, 0.0, 1.0], jac: &[1.0], force: &[1.0, 1.0], gamma: &[0.0] };
    assert!(matches!(saddle_point(&p), Err(FactorError::Shape(_))));
    assert!(matches!(dense::saddle(&p), Err(FactorError::Shape(_))));
    let rect = from_row_major(&[1.0, 0.0], 1, 2);
    assert!(matches!(SparseCholesky::new(rect.as_ref()), Err(FactorError::Shape(_))));
}

#[test]
fn the_dispatch_switches_at_the_crossover() {
    let mut rng = SmallRng::seed_from_u64(7);
    let below = spd(&mut rng, CHOLESKY_CROSSOVER - 1);
    let at = spd(&mut rng, CHOLESKY_CROSSOVER);
    assert!(matches!(Spd::new(&below, CHOLESKY_CROSSOVER - 1), Spd::Hand(_)));
    assert!(matches!(Spd::new(&at, CHOLESKY_CROSSOVER), Spd::Faer(_)));
}

//! The factorisations of `solver::factor`: where faer overtakes the
//! hand-written code, and where the sparse paths pay.
//!
//! - `cholesky/{fixed,hand,faer}/n`: factor and one solve of a random SPD
//!   n × n matrix, A = B Bᵀ / n + I with B's entries in ±1 (seeded
//!   `SmallRng`, 0xfac7), for n = 2, 4, 6, 8, 12, 16, 20, 24, 32, 48, 64, 96, 128; `fixed` is `solver::cholesky::Cholesky<N>`
//!   on the stack (n ≤ 16, the arm's sizes), `hand` its algorithm at run-time
//!   size (`factor::hand::HandCholesky`), `faer` `factor::dense::FaerCholesky`.
//! - `saddle/{fixed,hand,faer}/n`: the saddle-point solve for z̈ and λ with
//!   m = n/2 dense constraint rows (entries in ±0.5, plus 2 at one entry per
//!   row); `fixed` is `dynamics::accelerations::<N, M>`, `hand` and `faer`
//!   `factor::hand::saddle` and `factor::dense::saddle`.
//! - `chain/{hand,faer,sparse-schur,sparse-kkt}/bodies`: a chain of bodies of
//!   three coordinates each, M̄ block tridiagonal (3 × 3 blocks, B Bᵀ + I with
//!   B block lower bidiagonal), two constraint rows per joint on the
//!   coordinates of the two bodies it joins (the first joint to the ground),
//!   so n = 3 · bodies and m = 2 · bodies; 16 … 256 bodies (the hand-written
//!   path up to 128).
//! - `arms/{hand,faer,sparse-schur,sparse-kkt}/arms`: independent arms of 8
//!   coordinates and 4 constraint rows each, M̄ and Φ_z block diagonal (dense
//!   blocks as in `saddle`), 4 … 32 arms (n = 32 … 256).
//!
//! The dense paths take M̄ and Φ_z as row-major slices; the sparse ones as
//! faer column matrices built once before timing, with their symbolic
//! analysis done once (as a simulation does: the pattern stays, the values
//! change), so each iteration times `SparseCholesky::refactor` + `schur`, or
//! the assembly of K + `SparseKkt::refactor` + `solve`.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use solver::cholesky::Cholesky;
use solver::dynamics::{Terms, accelerations};
use solver::factor::dense::{self, FaerCholesky};
use solver::factor::hand::{self, HandCholesky};
use solver::factor::sparse::{self, SparseCholesky, SparseKkt, from_row_major, kkt_matrix};
use solver::factor::{Saddle, SaddleSolution};

const SIZES: [usize; 13] = [2, 4, 6, 8, 12, 16, 20, 24, 32, 48, 64, 96, 128];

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

/// m × n, entries in ±0.5 and 2 added at (r, r · n / m).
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

/// A saddle-point problem, owned.
struct Problem {
    n: usize,
    m: usize,
    mass: Vec<f64>,
    jac: Vec<f64>,
    force: Vec<f64>,
    gamma: Vec<f64>,
}

impl Problem {
    fn view(&self) -> Saddle<'_> {
        Saddle { n: self.n, m: self.m, mass: &self.mass, jac: &self.jac, force: &self.force, gamma: &self.gamma }
    }

    fn dense(rng: &mut SmallRng, n: usize, m: usize) -> Self {
        Problem { n, m, mass: spd(rng, n), jac: jacobian(rng, m, n), force: vector(rng, n), gamma: vector(rng, m) }
    }

    /// The chain: block-tridiagonal M̄, two rows per joint on its two bodies.
    fn chain(rng: &mut SmallRng, bodies: usize) -> Self {
        let (n, m) = (3 * bodies, 2 * bodies);
        let mut b = vec![0.0; n * n];
        for body in 0..bodies {
            for i in 0..3 {
                let row = 3 * body + i;
                for c in 3 * body.saturating_sub(1)..3 * body + i + 1 {
                    b[row * n + c] = rng.random_range(-1.0..1.0) / 6f64.sqrt();
                }
            }
        }
        let mut mass = vec![0.0; n * n];
        for i in 0..n {
            for j in i.saturating_sub(5)..(i + 6).min(n) {
                let s: f64 = (0..n).map(|k| b[i * n + k] * b[j * n + k]).sum();
                mass[i * n + j] = s + if i == j { 1.0 } else { 0.0 };
            }
        }
        let mut jac = vec![0.0; m * n];
        for joint in 0..bodies {
            for c in 0..2 {
                let r = 2 * joint + c;
                for col in 3 * joint.saturating_sub(1)..3 * joint + 3 {
                    jac[r * n + col] = rng.random_range(-0.5..0.5);
                }
                jac[r * n + 3 * joint + c] += 2.0;
            }
        }
        Problem { n, m, mass, jac, force: vector(rng, n), gamma: vector(rng, m) }
    }

    /// Independent arms of 8 coordinates and 4 constraint rows.
    fn arms(rng: &mut SmallRng, arms: usize) -> Self {
        let (na, ma) = (8, 4);
        let (n, m) = (na * arms, ma * arms);
        let (mut mass, mut jac) = (vec![0.0; n * n], vec![0.0; m * n]);
        for k in 0..arms {
            let (a, j) = (spd(rng, na), jacobian(rng, ma, na));
            for r in 0..na {
                mass[(k * na + r) * n + k * na..][..na].copy_from_slice(&a[r * na..][..na]);
            }
            for r in 0..ma {
                jac[(k * ma + r) * n + k * na..][..na].copy_from_slice(&j[r * na..][..na]);
            }
        }
        Problem { n, m, mass, jac, force: vector(rng, n), gamma: vector(rng, m) }
    }
}

fn cholesky(c: &mut Criterion) {
    let mut rng = SmallRng::seed_from_u64(0xfac7);
    let mut g = c.benchmark_group("cholesky");
    for n in SIZES {
        let (a, b) = (spd(&mut rng, n), vector(&mut rng, n));
        macro_rules! fixed {
            ($($k:literal)*) => {$(
                if n == $k {
                    let fa: [[f64; $k]; $k] = std::array::from_fn(|i| std::array::from_fn(|j| a[i * $k + j]));
                    let fb: [f64; $k] = std::array::from_fn(|i| b[i]);
                    g.bench_function(BenchmarkId::new("fixed", n), |bch| bch.iter(|| {
                        let f = Cholesky::new(black_box(&fa));
                        let mut x = fb;
                        f.solve(&mut x);
                        black_box(x)
                    }));
                }
            )*};
        }
        fixed!(2 4 6 8 12 16);
        g.bench_function(BenchmarkId::new("hand", n), |bch| {
            bch.iter(|| {
                let f = HandCholesky::new(black_box(&a), n);
                let mut x = b.clone();
                f.solve(&mut x);
                black_box(x)
            })
        });
        g.bench_function(BenchmarkId::new("faer", n), |bch| {
            bch.iter(|| {
                let f = FaerCholesky::new(black_box(&a), n);
                let mut x = b.clone();
                f.solve(&mut x);
                black_box(x)
            })
        });
    }
    g.finish();
}

fn saddle(c: &mut Criterion) {
    let mut rng = SmallRng::seed_from_u64(0x5add);
    let mut g = c.benchmark_group("saddle");
    for n in SIZES {
        let p = Problem::dense(&mut rng, n, n / 2);
        macro_rules! fixed {
            ($($k:literal, $mk:literal);*) => {$(
                if n == $k {
                    let terms = Terms::<$k, $mk> {
                        mass: std::array::from_fn(|r| std::array::from_fn(|c| p.mass[r * $k + c])),
                        force: std::array::from_fn(|i| p.force[i]),
                        jac: std::array::from_fn(|r| std::array::from_fn(|c| p.jac[r * $k + c])),
                        gamma: std::array::from_fn(|i| p.gamma[i]),
                        ..Terms::default()
                    };
                    g.bench_function(BenchmarkId::new("fixed", n), |bch| {
                        bch.iter(|| black_box(accelerations(0.0, black_box(&terms)).expect("regular")))
                    });
                }
            )*};
        }
        fixed!(2, 1; 4, 2; 6, 3; 8, 4; 12, 6; 16, 8);
        dense_paths(&mut g, n, &p);
    }
    g.finish();
}

fn dense_paths(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, id: usize, p: &Problem) {
    let view = p.view();
    g.bench_function(BenchmarkId::new("hand", id), |b| b.iter(|| black_box(hand::saddle(black_box(&view)).expect("regular"))));
    g.bench_function(BenchmarkId::new("faer", id), |b| b.iter(|| black_box(dense::saddle(black_box(&view)).expect("regular"))));
}

fn sparse_paths(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, id: usize, p: &Problem) {
    let (mass, jac) = (from_row_major(&p.mass, p.n, p.n), from_row_major(&p.jac, p.m, p.n));
    let mut chol = SparseCholesky::new(mass.as_ref()).expect("positive definite");
    g.bench_function(BenchmarkId::new("sparse-schur", id), |b| {
        b.iter(|| {
            chol.refactor(black_box(mass.as_ref())).expect("positive definite");
            black_box(sparse::schur(&chol, jac.as_ref(), &p.force, &p.gamma).expect("regular"))
        })
    });
    let mut kkt = SparseKkt::new(kkt_matrix(mass.as_ref(), jac.as_ref()).expect("shapes").as_ref(), p.n).expect("regular");
    g.bench_function(BenchmarkId::new("sparse-kkt", id), |b| {
        b.iter(|| {
            let k = kkt_matrix(black_box(mass.as_ref()), jac.as_ref()).expect("shapes");
            kkt.refactor(k.as_ref()).expect("regular");
            black_box(kkt.solve(&p.force, &p.gamma).expect("regular"))
        })
    });
}

/// The four paths agree on a problem before it is timed (relative 1e-9).
fn agree(p: &Problem) {
    let want = hand::saddle(&p.view()).expect("regular");
    let (mass, jac) = (from_row_major(&p.mass, p.n, p.n), from_row_major(&p.jac, p.m, p.n));
    let chol = SparseCholesky::new(mass.as_ref()).expect("positive definite");
    let kkt = SparseKkt::new(kkt_matrix(mass.as_ref(), jac.as_ref()).expect("shapes").as_ref(), p.n).expect("regular");
    let got: [SaddleSolution; 3] = [
        dense::saddle(&p.view()).expect("regular"),
        sparse::schur(&chol, jac.as_ref(), &p.force, &p.gamma).expect("regular"),
        kkt.solve(&p.force, &p.gamma).expect("regular"),
    ];
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    for s in got {
        let d: Vec<f64> =
            s.zdd.iter().zip(&want.zdd).map(|(a, b)| a - b).chain(s.lambda.iter().zip(&want.lambda).map(|(a, b)| a - b)).collect();
        assert!(norm(&d) <= 1e-9 * norm(&want.zdd).max(norm(&want.lambda)), "n = {}: the paths disagree by {:e}", p.n, norm(&d));
    }
}

fn chain(c: &mut Criterion) {
    let mut rng = SmallRng::seed_from_u64(0xc4a1);
    let mut g = c.benchmark_group("chain");
    for bodies in [16, 32, 64, 128, 256] {
        let p = Problem::chain(&mut rng, bodies);
        if bodies <= 128 {
            agree(&p);
            dense_paths(&mut g, bodies, &p);
        } else {
            let view = p.view();
            g.bench_function(BenchmarkId::new("faer", bodies), |b| b.iter(|| black_box(dense::saddle(black_box(&view)).expect("regular"))));
        }
        sparse_paths(&mut g, bodies, &p);
    }
    g.finish();
}

fn arms(c: &mut Criterion) {
    let mut rng = SmallRng::seed_from_u64(0xa445);
    let mut g = c.benchmark_group("arms");
    for arms in [4, 8, 16, 32] {
        let p = Problem::arms(&mut rng, arms);
        agree(&p);
        dense_paths(&mut g, arms, &p);
        sparse_paths(&mut g, arms, &p);
    }
    g.finish();
}

criterion_group!(benches, cholesky, saddle, chain, arms);
criterion_main!(benches);

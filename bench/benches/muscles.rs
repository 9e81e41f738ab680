//! Static optimisation at the arm's size: 6 joints, 26 muscles.
//!
//! - `muscles/static_opt-p2-cold`: Σ a² from no history (the least-norm start).
//! - `muscles/static_opt-p2-warm`: the same problem warm-started from the
//!   solution at torques 1 % lower, as the previous step of a sweep along SWA.
//! - `muscles/static_opt-p3-cold` and `-p3-warm`: the same with Σ a³.
//!
//! On the driver arm (38 muscles, 8 coordinates):
//!
//! - `muscles/arm-muscle_paths`: the fused kernel, l, r and ∂r/∂q of all 38 muscles at one posture.
//! - `muscles/arm-solve-cold` and `-warm`: the muscles at one held posture
//!   (`model::muscles::solve`: paths, Hill states, static optimisation, K and B),
//!   cold and warm-started from the neighbouring angle.
//! - `muscles/arm-static_opt-cold` and `-warm`: the static optimisation alone
//!   at that posture (38 muscles about the free joints), and
//!   `muscles/arm-static_opt-clarabel` the same p = 2 problem as a QP through
//!   clarabel (interior point, its default tolerances, set-up included), the
//!   well-kept alternative the crate's own Newton-on-the-dual was measured against.
//! - `muscles/arm-sweep-without` and `-with`: the thesis sweep −60…60° step 1°
//!   of postures and static torques (`sweep::sweep_rows`), and the same with the
//!   muscles at every angle (`model::muscles::sweep`, warm-started).
//!
//! The synthetic problem is seeded (fixed seed 0x6d75): each muscle crosses
//! one joint or two neighbouring ones with moment arms of 1–5 cm of either
//! sign, F_max 150–1500 N, F_act = F_max f_L(l̃) cos α at l̃ in 0.8–1.2 and
//! α_opt up to 0.3 rad through `muscles::hill::at_length`, the passive force
//! at that length, and torques made by activations in 0.05–0.35, so it is
//! feasible with some muscles at the floor a_min = 0.02.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use muscles::hill::{MuscleParameters, at_length};
use muscles::static_opt::{StaticOptOptions, StaticOptProblem, static_optimization};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

const NJ: usize = 6;
const NM: usize = 26;

struct Problem {
    r: [[f64; NM]; NJ],
    f_act: [f64; NM],
    f_pas: [f64; NM],
    tau: [f64; NJ],
}

fn problem() -> Problem {
    let mut rng = SmallRng::seed_from_u64(0x6d75);
    let mut r = [[0.0; NM]; NJ];
    let (mut f_act, mut f_pas) = ([0.0; NM], [0.0; NM]);
    for i in 0..NM {
        let j = i % NJ;
        r[j][i] = rng.random_range(0.01..0.05) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        if i >= 2 * NJ && j + 1 < NJ {
            r[j + 1][i] = rng.random_range(0.01..0.04) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        }
        let p = MuscleParameters {
            max_isometric_force: rng.random_range(150.0..1500.0),
            optimal_fiber_length: rng.random_range(0.05..0.2),
            tendon_slack_length: rng.random_range(0.05..0.25),
            pennation_angle: rng.random_range(0.0..0.3),
        };
        let l = rng.random_range(0.8..1.2) * p.optimal_fiber_length;
        let h = p.optimal_fiber_length * p.pennation_angle.sin();
        let l_mt = p.tendon_slack_length + (l * l - h * h).sqrt();
        let s = at_length(i, &p, l_mt).expect("the synthetic muscle is within the curves' domain");
        f_act[i] = s.active_force_at_full_activation;
        f_pas[i] = s.passive_force;
    }
    let a: [f64; NM] = std::array::from_fn(|_| rng.random_range(0.05..0.35));
    let tau = std::array::from_fn(|j| (0..NM).map(|i| r[j][i] * (a[i] * f_act[i] + f_pas[i])).sum());
    Problem { r, f_act, f_pas, tau }
}

fn bench(c: &mut Criterion) {
    let pr = problem();
    let near = pr.tau.map(|t| 0.99 * t);
    let problem = StaticOptProblem { moment_arms: &pr.r, active_forces: &pr.f_act, passive_forces: &pr.f_pas, torques: &pr.tau };
    let previous = StaticOptProblem { torques: &near, ..problem };
    let mut g = c.benchmark_group("muscles");
    for p in [2.0, 3.0] {
        let o = StaticOptOptions::default().with_exponent(p).with_min_activation(0.02);
        let warm = static_optimization(&previous, &o, None).expect("the previous step solves").multipliers;
        let cold = static_optimization(&problem, &o, None).expect("the problem solves");
        let again = static_optimization(&problem, &o, Some(&warm)).expect("the warm start solves");
        eprintln!(
            "p = {p}: {} Newton steps and {} evaluations cold, {} and {} warm",
            cold.iterations, cold.evaluations, again.iterations, again.evaluations
        );
        g.bench_function(format!("static_opt-p{p}-cold"), |b| {
            b.iter(|| black_box(static_optimization(black_box(&problem), black_box(&o), None)))
        });
        g.bench_function(format!("static_opt-p{p}-warm"), |b| {
            b.iter(|| black_box(static_optimization(black_box(&problem), black_box(&o), Some(black_box(&warm)))))
        });
    }
    g.finish();
}

fn arm(c: &mut Criterion) {
    use arm_dynamics::experiments::sweep::sweep_rows;
    use arm_dynamics::model::muscles::{self as arm_muscles, MuscleOptions};
    use arm_dynamics::model::params::Params;
    use arm_dynamics::model::posture::Arm;
    use solver::model::{MuscleData, MusclePaths};

    let arm = Arm::new(Params::default());
    let options = MuscleOptions::default();
    let at = arm_muscles::at_angle(&arm, 30.0, &options, None).expect("the muscles hold the arm at 30°");
    let near = arm_muscles::at_angle(&arm, 29.0, &options, None).expect("and at 29°");
    let grid: Vec<f64> = (-60..=60).map(f64::from).collect();
    let mut g = c.benchmark_group("muscles");
    let mut data = MuscleData::default();
    g.bench_function("arm-muscle_paths", |b| b.iter(|| arm.model.muscle_paths(black_box(&at.q), &mut data)));
    g.bench_function("arm-lengths-and-moment_arms", |b| {
        b.iter(|| {
            arm.model.muscle_lengths(black_box(&at.q), &mut data.lengths);
            arm.model.muscle_moment_arms(black_box(&at.q), &mut data.moment_arms);
        })
    });
    {
        use muscles::static_opt::moment_arm_rows;
        let r = moment_arm_rows(&at.muscles.map(|m| m.moment_arms), &arm_muscles::FREE_JOINTS).expect("the free joints");
        let (act, pas) = (at.muscles.map(|m| m.active_force_at_full_activation), at.muscles.map(|m| m.passive_force));
        let torques = arm_muscles::FREE_JOINTS.map(|j| at.tau[j]);
        let problem = StaticOptProblem { moment_arms: &r, active_forces: &act, passive_forces: &pas, torques: &torques };
        let o = StaticOptOptions::default();
        let warm = arm_muscles::FREE_JOINTS.map(|j| near.multipliers[j]);
        g.bench_function("arm-static_opt-cold", |b| b.iter(|| black_box(static_optimization(black_box(&problem), &o, None))));
        g.bench_function("arm-static_opt-warm", |b| b.iter(|| black_box(static_optimization(black_box(&problem), &o, Some(&warm)))));
        let ours = static_optimization(&problem, &o, None).expect("the arm's problem solves");
        let theirs = clarabel_qp(&r, &act, &pas, &torques);
        let worst = (0..theirs.len()).map(|i| (theirs[i] - ours.activations[i]).abs()).fold(0.0, f64::max);
        eprintln!("clarabel at its default tolerances: largest activation difference {worst:.1e}");
        g.bench_function("arm-static_opt-clarabel", |b| b.iter(|| black_box(clarabel_qp(black_box(&r), &act, &pas, &torques))));
    }
    g.bench_function("arm-solve-cold", |b| b.iter(|| black_box(arm_muscles::solve(&arm, 30.0, black_box(&at.q), &at.tau, &options, None))));
    g.bench_function("arm-solve-warm", |b| {
        b.iter(|| black_box(arm_muscles::solve(&arm, 30.0, black_box(&at.q), &at.tau, &options, Some(&near.multipliers))))
    });
    g.sample_size(10);
    g.bench_function("arm-sweep-without", |b| b.iter(|| black_box(sweep_rows(&arm, black_box(&grid), |_| Ok::<(), ()>(())))));
    g.bench_function("arm-sweep-with", |b| b.iter(|| black_box(arm_muscles::sweep(&arm, black_box(&grid), &options))));
    g.finish();
}

/// min Σ a² s.t. R (a F_act + F_pas) = τ, 0 ≤ a ≤ 1, as clarabel's QP
/// min ½ aᵀ(2I)a s.t. A a + s = b, s in the zero cone (NJ) × the non-negative cone (2 NM).
fn clarabel_qp<const NJ: usize, const NM: usize>(r: &[[f64; NM]; NJ], act: &[f64; NM], pas: &[f64; NM], tau: &[f64; NJ]) -> Vec<f64> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    let p_mat = CscMatrix::new(NM, NM, (0..=NM).collect(), (0..NM).collect(), vec![2.0; NM]);
    let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
    for i in 0..NM {
        for (j, row) in r.iter().enumerate() {
            if row[i] != 0.0 {
                rowval.push(j);
                nzval.push(row[i] * act[i]);
            }
        }
        rowval.extend([NJ + i, NJ + NM + i]);
        nzval.extend([1.0, -1.0]);
        colptr.push(rowval.len());
    }
    let a_mat = CscMatrix::new(NJ + 2 * NM, NM, colptr, rowval, nzval);
    let mut b: Vec<f64> = (0..NJ).map(|j| tau[j] - (0..NM).map(|i| r[j][i] * pas[i]).sum::<f64>()).collect();
    b.extend(std::iter::repeat_n(1.0, NM));
    b.extend(std::iter::repeat_n(0.0, NM));
    let cones = [SupportedConeT::ZeroConeT(NJ), SupportedConeT::NonnegativeConeT(2 * NM)];
    let settings = DefaultSettings { verbose: false, ..DefaultSettings::default() };
    let mut solver = DefaultSolver::new(&p_mat, &vec![0.0; NM], &a_mat, &b, &cones, settings).expect("clarabel set-up");
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    solver.solution.x.clone()
}

criterion_group!(benches, bench, arm);
criterion_main!(benches);

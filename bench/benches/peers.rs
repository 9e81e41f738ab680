//! The generated Rust kernels side by side with CasADi's and SymPy's generated
//! C (issue 7), on the same kernels and inputs, in one run:
//! `cargo bench -p bench --features peers --bench peers`.
//!
//! First, before anything is timed, the three are checked to give the same
//! numbers: every output of every kernel at the 1024 seeded states, to 1e-12
//! relative (|a − b| ≤ 1e-12 (|b| + ‖b‖∞) entry by entry, b the Rust value and
//! ‖b‖∞ the size of the whole output, as `model_check::check::assert_close`); a
//! difference beyond that panics with the kernel, the tool, the output, the
//! state and the entry. The worst differences are printed. The C Newton sweep
//! is checked against the Rust continuation and against the same loop on the
//! Rust kernel the same way (every posture converged, the postures equal to 1e-10 rad).
//!
//! Then one criterion group per kernel, `peers/<kernel>/{rust,casadi,sympy}`:
//!
//! | kernel | Rust (`arm_dynamics::model::generated`) | C (`bench/peers/c`, wrapper of `peers.h`) |
//! |---|---|---|
//! | `com` | `com_positions_and_jacobian` | `*_com` |
//! | `com_convective` | `com_convective` | `*_com_convective` |
//! | `constraints` | `constraints_jacobian_and_convective` | `*_constraints` |
//! | `mass_matrix` | `mass_matrix` | `*_mass_matrix` |
//! | `evaluate` | `tmt_terms` (the same outputs; the full `evaluate`, which also fills C_u, the constraint bias, Q_g and h, is in `--bench kernels`) | `*_evaluate` |
//! | `newton_kernel` | `constraints_and_jacobian`, the six free columns copied into a 6 × 6 | `*_newton_kernel` |
//!
//! Inputs as in `benches/kernels.rs`: `tests::worked::arm_params()`, 1024
//! states of `model_check::check::states::<8>(0x5eed, 1024)`, θ in ±π/3 from
//! `model_check::check::rng(0xbe4c)` (as there), cycled; parameters, inputs and
//! outputs through `black_box`, buffers allocated before the timed loop.
//!
//! And the posture, `peers/posture/{rust,casadi,rust-newton}`: the 1201 postures at
//! 0…60° and 0…−60° in 0.1° steps for α = ∓20° (each leg from the solved
//! posture at 0°), each from the previous one, to ‖C‖∞ ≤ 1e-12. `rust` is the
//! solver's continuation (`Arm::with_continuation`, `Continuation::advance`:
//! the Hermite predictor through the last three postures and tangents, Newton
//! corrections on the hands' 3 × 3 blocks with the fused C/C_q/C_u kernel,
//! Newton with line search if they stall, and the branch test; no statics);
//! `casadi` is `newton.c` on the CasADi kernel (f) (no predictor, as the issue's
//! reference loop); `rust-newton` is the same loop as `newton.c` on the Rust
//! kernel (dense 6 × 6 LU), which separates the kernels' share of the ratio
//! from the algorithm's. `rust-arm-sweep` is `Arm::sweep` over −60…60° (the way a
//! user calls it: the start solved cold, the downward pass in strides, then
//! every angle ascending). Each figure is for the whole sweep; the table
//! divides by 1201.
//!
//! At the end, the markdown table of medians and ratios (also
//! `cargo run --release -p bench --features peers --bin peers-report`).

use std::f64::consts::FRAC_PI_3;
use std::hint::black_box;
use std::time::SystemTime;

use arm_dynamics::model::generated::{self as arm, Model};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::{Arm, FREE};
use bench::peers::{self, Evaluate, casadi, sympy};
use criterion::Criterion;
use rand::Rng;
use solver::model::TmtData;
use solver::posture::{Continuation, State as Posture};
use solver::sweep::grid;

/// States per run (a power of two: the index wraps with a mask).
const STATES: usize = 1024;
/// The agreement asked of the three: relative, as `model_check::check::assert_close`.
const AGREE: f64 = 1e-12;
/// Newton's tolerance on ‖C‖∞, both sides.
const TOL: f64 = 1e-12;
/// How far the postures of the two posture loops may differ, rad.
const POSTURE_AGREE: f64 = 1e-10;

/// One input state.
struct State {
    q: [f64; 8],
    qd: [f64; 8],
    u: [f64; 1],
}

/// The states of `benches/kernels.rs`.
fn states() -> Vec<State> {
    let mut rng = model_check::check::rng(0xbe4c);
    model_check::check::states::<8>(0x5eed, STATES)
        .into_iter()
        .map(|(q, qd)| {
            let u = [rng.random_range(-FRAC_PI_3..FRAC_PI_3)];
            // θ̇, unused here, drawn as `benches/kernels.rs` draws it so that θ matches its states one for one.
            rng.random_range(-1.0..1.0);
            State { q, qd, u }
        })
        .collect()
}

/// One kernel's outputs, each flattened row-major, with its name.
type Outputs = Vec<(&'static str, Vec<f64>)>;

fn flat<const C: usize>(m: &[[f64; C]]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// The free columns of C_q (β1, β2, β3, β4, γ2, γ3), as the solver's posture system picks them.
fn pick_free(c_q: &[[f64; 8]; 6], j: &mut [[f64; 6]; 6]) {
    for (row, full) in j.iter_mut().zip(c_q) {
        for (k, &i) in FREE.iter().enumerate() {
            row[k] = full[i];
        }
    }
}

/// The generated Rust's outputs of `kernel` at `s`.
fn rust_outputs(kernel: &str, m: &Model, s: &State) -> Outputs {
    match kernel {
        "com" => {
            let (mut x, mut t) = ([0.0; 15], [[0.0; 8]; 15]);
            arm::com_positions_and_jacobian(m, &s.q, &mut x, &mut t);
            vec![("x", x.to_vec()), ("T", flat(&t))]
        }
        "com_convective" => {
            let mut g = [0.0; 15];
            arm::com_convective(m, &s.q, &s.qd, &mut g);
            vec![("g", g.to_vec())]
        }
        "constraints" => {
            let (mut c, mut c_q, mut conv) = ([0.0; 6], [[0.0; 8]; 6], [0.0; 6]);
            arm::constraints_jacobian_and_convective(m, &s.q, &s.qd, &s.u, &mut c, &mut c_q, &mut conv);
            vec![("C", c.to_vec()), ("C_q", flat(&c_q)), ("C conv", conv.to_vec())]
        }
        "mass_matrix" => {
            let mut mm = [[0.0; 8]; 8];
            arm::mass_matrix(m, &s.q, &mut mm);
            vec![("M", flat(&mm))]
        }
        "evaluate" => {
            let mut d = TmtData::<8, 15, 6>::default();
            arm::tmt_terms(m, &s.q, &s.qd, &s.u, &mut d);
            vec![
                ("x", d.x.to_vec()),
                ("T", flat(&d.t)),
                ("g", d.g.to_vec()),
                ("C", d.c.to_vec()),
                ("C_q", flat(&d.c_q)),
                ("C conv", d.c_conv.to_vec()),
                ("M", flat(&d.mass)),
            ]
        }
        "newton_kernel" => {
            let (mut c, mut c_q, mut j) = ([0.0; 6], [[0.0; 8]; 6], [[0.0; 6]; 6]);
            arm::constraints_and_jacobian(m, &s.q, &s.u, &mut c, &mut c_q);
            pick_free(&c_q, &mut j);
            vec![("C", c.to_vec()), ("J", flat(&j))]
        }
        _ => unreachable!("{kernel}"),
    }
}

type Com = fn(&[f64; 21], &[f64; 8], &mut [f64; 15], &mut [[f64; 8]; 15]);
type ComConvective = fn(&[f64; 21], &[f64; 8], &[f64; 8], &mut [f64; 15]);
type Constraints = fn(&[f64; 21], &[f64; 8], &[f64; 8], f64, &mut [f64; 6], &mut [[f64; 8]; 6], &mut [f64; 6]);
type MassMatrix = fn(&[f64; 21], &[f64; 8], &mut [[f64; 8]; 8]);
type Evaluation = fn(&[f64; 21], &[f64; 8], &[f64; 8], f64, &mut Evaluate);
type NewtonKernel = fn(&[f64; 21], &[f64; 8], f64, &mut [f64; 6], &mut [[f64; 6]; 6]);

/// One tool's C kernels, as plain function pointers (only for the check; the timed loops call them directly).
struct Tool {
    name: &'static str,
    com: Com,
    com_convective: ComConvective,
    constraints: Constraints,
    mass_matrix: MassMatrix,
    evaluate: Evaluation,
    newton_kernel: NewtonKernel,
}

const TOOLS: [Tool; 2] = [
    Tool {
        name: "casadi",
        com: casadi::com,
        com_convective: casadi::com_convective,
        constraints: casadi::constraints,
        mass_matrix: casadi::mass_matrix,
        evaluate: casadi::evaluate,
        newton_kernel: casadi::newton_kernel,
    },
    Tool {
        name: "sympy",
        com: sympy::com,
        com_convective: sympy::com_convective,
        constraints: sympy::constraints,
        mass_matrix: sympy::mass_matrix,
        evaluate: sympy::evaluate,
        newton_kernel: sympy::newton_kernel,
    },
];

/// A tool's outputs of `kernel` at `s`, in the order of [`rust_outputs`].
fn tool_outputs(tool: &Tool, kernel: &str, p: &[f64; 21], s: &State) -> Outputs {
    let theta = s.u[arm::u::THETA];
    match kernel {
        "com" => {
            let (mut x, mut t) = ([f64::NAN; 15], [[f64::NAN; 8]; 15]);
            (tool.com)(p, &s.q, &mut x, &mut t);
            vec![("x", x.to_vec()), ("T", flat(&t))]
        }
        "com_convective" => {
            let mut g = [f64::NAN; 15];
            (tool.com_convective)(p, &s.q, &s.qd, &mut g);
            vec![("g", g.to_vec())]
        }
        "constraints" => {
            let (mut c, mut c_q, mut conv) = ([f64::NAN; 6], [[f64::NAN; 8]; 6], [f64::NAN; 6]);
            (tool.constraints)(p, &s.q, &s.qd, theta, &mut c, &mut c_q, &mut conv);
            vec![("C", c.to_vec()), ("C_q", flat(&c_q)), ("C conv", conv.to_vec())]
        }
        "mass_matrix" => {
            let mut m = [[f64::NAN; 8]; 8];
            (tool.mass_matrix)(p, &s.q, &mut m);
            vec![("M", flat(&m))]
        }
        "evaluate" => {
            let nan = |v: &mut Evaluate| {
                v.x = [f64::NAN; 15];
                v.t = [[f64::NAN; 8]; 15];
                v.g = [f64::NAN; 15];
                v.c = [f64::NAN; 6];
                v.c_q = [[f64::NAN; 8]; 6];
                v.c_conv = [f64::NAN; 6];
                v.m = [[f64::NAN; 8]; 8];
            };
            let mut d = Evaluate::default();
            nan(&mut d);
            (tool.evaluate)(p, &s.q, &s.qd, theta, &mut d);
            vec![
                ("x", d.x.to_vec()),
                ("T", flat(&d.t)),
                ("g", d.g.to_vec()),
                ("C", d.c.to_vec()),
                ("C_q", flat(&d.c_q)),
                ("C conv", d.c_conv.to_vec()),
                ("M", flat(&d.m)),
            ]
        }
        "newton_kernel" => {
            let (mut c, mut j) = ([f64::NAN; 6], [[f64::NAN; 6]; 6]);
            (tool.newton_kernel)(p, &s.q, theta, &mut c, &mut j);
            vec![("C", c.to_vec()), ("J", flat(&j))]
        }
        _ => unreachable!("{kernel}"),
    }
}

/// The worst difference of one kernel and tool: relative (as [`AGREE`]) and absolute.
#[derive(Default)]
struct Worst {
    relative: f64,
    absolute: f64,
    /// Entries that differ at all.
    differing: usize,
    entries: usize,
}

/// Checks that CasADi's and SymPy's C give the generated Rust's numbers to
/// [`AGREE`] at every state, for every kernel; prints the worst differences.
fn check_agreement(m: &Model, p: &[f64; 21], states: &[State]) {
    println!("Agreement with the generated Rust over {} states (|a − b| / (|b| + ‖b‖∞), worst entry; b Rust):", states.len());
    println!();
    println!("| kernel | CasADi C | SymPy C | entries differing at all (CasADi, SymPy) |");
    println!("|---|---:|---:|---:|");
    for (kernel, label) in peers::KERNELS {
        let mut worst: Vec<Worst> = TOOLS.iter().map(|_| Worst::default()).collect();
        for (k, s) in states.iter().enumerate() {
            let want = rust_outputs(kernel, m, s);
            for (tool, w) in TOOLS.iter().zip(&mut worst) {
                let got = tool_outputs(tool, kernel, p, s);
                for ((name, b), (_, a)) in want.iter().zip(&got) {
                    let scale = b.iter().fold(0.0f64, |acc, v| acc.max(v.abs())).max(f64::MIN_POSITIVE);
                    for (i, (&a, &b)) in a.iter().zip(b).enumerate() {
                        let diff = (a - b).abs();
                        let rel = diff / (b.abs() + scale);
                        assert!(
                            rel <= AGREE,
                            "peers/{kernel}: {} differs from the generated Rust in {name}[{i}] at state {k}: {a:e} against {b:e} \
                             (difference {diff:e}, {rel:.2e} relative > {AGREE:e})",
                            tool.name
                        );
                        w.relative = w.relative.max(rel);
                        w.absolute = w.absolute.max(diff);
                        w.differing += usize::from(a != b);
                        w.entries += 1;
                    }
                }
            }
        }
        println!(
            "| {label} | {:.1e} ({:.1e} abs) | {:.1e} ({:.1e} abs) | {:.0} %, {:.0} % of {} |",
            worst[0].relative,
            worst[0].absolute,
            worst[1].relative,
            worst[1].absolute,
            100.0 * worst[0].differing as f64 / worst[0].entries as f64,
            100.0 * worst[1].differing as f64 / worst[1].entries as f64,
            worst[0].entries
        );
    }
    println!();
}

/// The posture grid: 0…60° (0 first) and, from 0° again, −0.1…−60°, in radians.
fn posture_legs() -> (Vec<f64>, Vec<f64>) {
    let up: Vec<f64> = grid(0.0, 60.0, 0.1).iter().map(|d| d.to_radians()).collect();
    let down: Vec<f64> = grid(-60.0, 0.0, 0.1).iter().rev().skip(1).map(|d| d.to_radians()).collect();
    assert_eq!(up.len() + down.len(), peers::SWEEP_POSTURES);
    (up, down)
}

/// The solver's continuation over both legs from `start`; the Newton iterations
/// (postures into `out` when given, up leg then down leg).
fn rust_sweep(
    cont: &Continuation<'_, Model, 8, 1, 6>,
    start: &Posture<8, 1>,
    legs: &(Vec<f64>, Vec<f64>),
    mut out: Option<&mut Vec<[f64; 8]>>,
) -> usize {
    let mut iterations = 0;
    for leg in [&legs.0, &legs.1] {
        let mut s = *start;
        for &v in leg {
            iterations += cont.advance(&mut s, v).expect("the arm reaches 0…±60°").iterations;
            if let Some(o) = out.as_deref_mut() {
                o.push(s.q);
            }
        }
    }
    iterations
}

/// `newton.c`'s algorithm on the generated Rust kernel: at each angle Newton
/// from the previous posture, no predictor, no line search, the dense LU
/// ([`solver::lu::Lu`]) of the 6 × 6 free columns, until ‖C‖∞ ≤ [`TOL`]; over
/// both legs from `start`, the iterations (postures into `out` when given).
fn rust_newton_sweep(m: &Model, start: &[f64; 8], legs: &(Vec<f64>, Vec<f64>), mut out: Option<&mut Vec<[f64; 8]>>) -> usize {
    let mut iterations = 0;
    let (mut c, mut c_q, mut j) = ([0.0; 6], [[0.0; 8]; 6], [[0.0; 6]; 6]);
    for leg in [&legs.0, &legs.1] {
        let mut q = *start;
        for &theta in leg {
            for it in 0.. {
                arm::constraints_and_jacobian(m, &q, &[theta], &mut c, &mut c_q);
                let r = c.iter().fold(0.0f64, |a, v| if v.is_nan() { f64::NAN } else { a.max(v.abs()) });
                if r <= TOL {
                    break;
                }
                assert!(r.is_finite() && it < 30, "Newton on the Rust kernel did not converge at SWA {:.1}°", theta.to_degrees());
                pick_free(&c_q, &mut j);
                let mut d = c.map(|v| -v);
                solver::lu::Lu::new(j).solve(&mut d);
                for (&i, dk) in FREE.iter().zip(&d) {
                    q[i] += dk;
                }
                iterations += 1;
            }
            if let Some(o) = out.as_deref_mut() {
                o.push(q);
            }
        }
    }
    iterations
}

/// `newton.c` over both legs from `start`; the Newton iterations (postures into `out` when given).
fn c_sweep(p: &[f64; 21], start: &[f64; 8], legs: &(Vec<f64>, Vec<f64>), out: Option<&mut Vec<[f64; 8]>>) -> usize {
    let mut rows = out;
    if let Some(o) = rows.as_deref_mut() {
        o.clear();
        o.resize(peers::SWEEP_POSTURES, [0.0; 8]);
    }
    let mut iterations = 0;
    let mut offset = 0;
    for leg in [&legs.0, &legs.1] {
        let mut q = *start;
        let rows = rows.as_deref_mut().map(|o| &mut o[offset..offset + leg.len()]);
        iterations += peers::newton_sweep(p, &mut q, leg, TOL, 30, rows)
            .unwrap_or_else(|k| panic!("newton.c did not converge at SWA {:.1}°", leg[k].to_degrees()));
        offset += leg.len();
    }
    iterations
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg").map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" ")).unwrap_or_default()
}

fn main() {
    let since = SystemTime::now();
    let m = tests::worked::arm_params();
    let p = peers::params(&m);
    let s = states();
    println!("peers: C compiled with {}", peers::C_COMPILER);
    println!(
        "peers: Rust built with RUSTFLAGS = {:?}{}",
        peers::RUSTFLAGS,
        if peers::RUSTFLAGS.contains("target-cpu") { "" } else { " (no target-cpu)" }
    );
    println!("peers: load average at the start {}", load());
    println!();
    check_agreement(&m, &p, &s);

    // The posture: the arm with exactly the kernels' parameters, α = ∓20° (the default shoulders).
    let mut posture_arm = Arm::new(Params::default());
    posture_arm.model = m;
    assert_eq!(posture_arm.params.shoulders(), ((-20f64).to_radians(), 20f64.to_radians()));
    let start = posture_arm.start().expect("the posture at SWA 0°");
    let legs = posture_legs();
    posture_arm.with_continuation(|cont| {
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        let rust_iterations = rust_sweep(cont, &start, &legs, Some(&mut ours));
        let c_iterations = c_sweep(&p, &start.q, &legs, Some(&mut theirs));
        let mut same_algorithm = Vec::new();
        let newton_iterations = rust_newton_sweep(&m, &start.q, &legs, Some(&mut same_algorithm));
        let mut worst = 0.0f64;
        for (k, ((a, b), n)) in ours.iter().zip(&theirs).zip(&same_algorithm).enumerate() {
            for i in 0..arm::NQ {
                let d = (n[i] - b[i]).abs();
                assert!(d <= POSTURE_AGREE, "posture {k}: q[{i}] {} (Rust Newton) against {} (newton.c), difference {d:e}", n[i], b[i]);
            }
            for i in 0..arm::NQ {
                let d = (a[i] - b[i]).abs();
                assert!(d <= POSTURE_AGREE, "posture {k}: q[{i}] {} (Rust) against {} (newton.c), difference {d:e}", a[i], b[i]);
                worst = worst.max(d);
            }
        }
        let n = peers::SWEEP_POSTURES as f64;
        println!(
            "Posture sweep ({} postures): corrector iterations per posture {:.2} (Rust continuation, Hermite predictor) and {:.2} (newton.c, \
             previous posture as the start) and {:.2} (the same loop on the Rust kernel); the postures agree to {worst:.1e} rad",
            peers::SWEEP_POSTURES,
            rust_iterations as f64 / n,
            c_iterations as f64 / n,
            newton_iterations as f64 / n
        );
        println!();

        let mut c = Criterion::default().configure_from_args();
        kernels(&mut c, &m, &p, &s);
        let mut g = c.benchmark_group("peers/posture");
        g.bench_function("rust", |b| b.iter(|| black_box(rust_sweep(cont, black_box(&start), &legs, None))));
        g.bench_function("casadi", |b| b.iter(|| black_box(c_sweep(black_box(&p), black_box(&start.q), &legs, None))));
        g.bench_function("rust-newton", |b| b.iter(|| black_box(rust_newton_sweep(black_box(&m), black_box(&start.q), &legs, None))));
        let all = grid(-60.0, 60.0, 0.1);
        g.bench_function("rust-arm-sweep", |b| {
            b.iter(|| {
                let mut sum = 0.0;
                posture_arm
                    .sweep(black_box(&all), |_, r| -> Result<(), ()> {
                        sum += r.expect("reachable")[2];
                        Ok(())
                    })
                    .unwrap_or_else(|()| unreachable!())
                    .expect("the arm reaches −60…60°");
                black_box(sum)
            })
        });
        g.finish();
        c.final_summary();
    });

    println!();
    println!("peers: load average at the end {}", load());
    println!();
    print!("{}", peers::report(&peers::criterion_dir(), Some(since)));
}

/// One group `peers/<name>`: `rust`, `casadi`, `sympy` each evaluate state `s` into buffers they own.
fn three(
    c: &mut Criterion,
    name: &str,
    states: &[State],
    mut rust: impl FnMut(&State),
    mut casadi: impl FnMut(&State),
    mut sympy: impl FnMut(&State),
) {
    let mut group = c.benchmark_group(format!("peers/{name}"));
    for (side, f) in [("rust", &mut rust as &mut dyn FnMut(&State)), ("casadi", &mut casadi), ("sympy", &mut sympy)] {
        group.bench_function(side, |b| {
            let mut i = 0;
            b.iter(|| {
                f(black_box(&states[i]));
                i = (i + 1) & (STATES - 1);
            });
        });
    }
    group.finish();
}

fn kernels(c: &mut Criterion, m: &Model, p: &[f64; 21], s: &[State]) {
    let (mut x, mut t) = ([0.0; 15], [[0.0; 8]; 15]);
    let (mut cx, mut ct) = ([0.0; 15], [[0.0; 8]; 15]);
    let (mut sx, mut st) = ([0.0; 15], [[0.0; 8]; 15]);
    three(
        c,
        "com",
        s,
        |s| {
            let m = black_box(m);
            arm::com_positions_and_jacobian(m, &s.q, &mut x, &mut t);
            black_box((&mut x, &mut t));
        },
        |s| {
            casadi::com(black_box(p), &s.q, &mut cx, &mut ct);
            black_box((&mut cx, &mut ct));
        },
        |s| {
            sympy::com(black_box(p), &s.q, &mut sx, &mut st);
            black_box((&mut sx, &mut st));
        },
    );

    let (mut g, mut cg, mut sg) = ([0.0; 15], [0.0; 15], [0.0; 15]);
    three(
        c,
        "com_convective",
        s,
        |s| {
            arm::com_convective(black_box(m), &s.q, &s.qd, &mut g);
            black_box(&mut g);
        },
        |s| {
            casadi::com_convective(black_box(p), &s.q, &s.qd, &mut cg);
            black_box(&mut cg);
        },
        |s| {
            sympy::com_convective(black_box(p), &s.q, &s.qd, &mut sg);
            black_box(&mut sg);
        },
    );

    let mut r = ([0.0; 6], [[0.0; 8]; 6], [0.0; 6]);
    let mut rc = r;
    let mut rs = r;
    three(
        c,
        "constraints",
        s,
        |s| {
            let m = black_box(m);
            arm::constraints_jacobian_and_convective(m, &s.q, &s.qd, &s.u, &mut r.0, &mut r.1, &mut r.2);
            black_box(&mut r);
        },
        |s| {
            casadi::constraints(black_box(p), &s.q, &s.qd, s.u[arm::u::THETA], &mut rc.0, &mut rc.1, &mut rc.2);
            black_box(&mut rc);
        },
        |s| {
            sympy::constraints(black_box(p), &s.q, &s.qd, s.u[arm::u::THETA], &mut rs.0, &mut rs.1, &mut rs.2);
            black_box(&mut rs);
        },
    );

    let (mut mm, mut cm, mut sm) = ([[0.0; 8]; 8], [[0.0; 8]; 8], [[0.0; 8]; 8]);
    three(
        c,
        "mass_matrix",
        s,
        |s| {
            arm::mass_matrix(black_box(m), &s.q, &mut mm);
            black_box(&mut mm);
        },
        |s| {
            casadi::mass_matrix(black_box(p), &s.q, &mut cm);
            black_box(&mut cm);
        },
        |s| {
            sympy::mass_matrix(black_box(p), &s.q, &mut sm);
            black_box(&mut sm);
        },
    );

    let mut data = TmtData::<8, 15, 6>::default();
    let (mut ce, mut se) = (Evaluate::default(), Evaluate::default());
    three(
        c,
        "evaluate",
        s,
        |s| {
            arm::tmt_terms(black_box(m), &s.q, &s.qd, &s.u, &mut data);
            black_box(&mut data);
        },
        |s| {
            casadi::evaluate(black_box(p), &s.q, &s.qd, s.u[arm::u::THETA], &mut ce);
            black_box(&mut ce);
        },
        |s| {
            sympy::evaluate(black_box(p), &s.q, &s.qd, s.u[arm::u::THETA], &mut se);
            black_box(&mut se);
        },
    );

    let (mut rn, mut c_q) = (([0.0; 6], [[0.0; 6]; 6]), [[0.0; 8]; 6]);
    let mut cn = rn;
    let mut sn = rn;
    three(
        c,
        "newton_kernel",
        s,
        |s| {
            arm::constraints_and_jacobian(black_box(m), &s.q, &s.u, &mut rn.0, &mut c_q);
            pick_free(&c_q, &mut rn.1);
            black_box(&mut rn);
        },
        |s| {
            casadi::newton_kernel(black_box(p), &s.q, s.u[arm::u::THETA], &mut cn.0, &mut cn.1);
            black_box(&mut cn);
        },
        |s| {
            sympy::newton_kernel(black_box(p), &s.q, s.u[arm::u::THETA], &mut sn.0, &mut sn.1);
            black_box(&mut sn);
        },
    );
}

//! Property tests (proptest: seeded, shrinking) over random valid topologies.
//!
//! A topology here is a chain or a tree of 1–12 bodies, each with one to
//! three elementary rotations about random body-frame axes (the file format
//! has no other joints: the world axis of a later rotation is turned by all
//! the rotations before it, so at a random posture every axis is a random
//! unit vector), random joint offsets, centres of mass, masses and positive
//! definite inertias, and none, one or two loop constraints: a point held at
//! a fixed target (moved by an input in some cases) or at a point of another
//! body, on a random subset of the world components.
//!
//! For each, the generator must accept the file (`model_gen::generate`, the
//! whole pipeline), and the derived expressions must agree with central
//! finite differences of the derived positions and constraint vectors:
//! T = ∂x/∂q, the point Jacobians, C_q, C_u, the angular velocity Jacobian
//! (against Ṙ Rᵀ), and the convective terms, which are the second time
//! derivatives along q(t) = q + t q̇, u(t) = u + t u̇ (q̈ = ü = 0).
//!
//! The expressions are evaluated by [`Interpreter`], written here against the
//! public `Node` DAG and sharing no code with the emitter (nor with
//! `Arena::eval`). One test, [`generated_code_compiles_and_agrees`], emits
//! the Rust of three random topologies, compiles it with `rustc` against
//! `model-runtime` and checks the compiled kernels against the interpreter.
//!
//! The seeds are fixed, so every run sees the same cases; failure
//! persistence is off on purpose: a failing case is reproduced by the seed
//! itself and shrunk in the failure message, and a regressions file would
//! only replay what the seed already replays.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

use model_gen::expr::{Arena, ExprId, Node, SymbolKind};
use model_gen::kinematics::{Derived, derive};
use model_gen::{Options, Topology, generate};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestCaseError, TestRunner};

/// Cases of [`derived_quantities_match_finite_differences`].
const CASES: u32 = 64;

/// One body of a random topology.
#[derive(Clone, Debug)]
struct BodySpec {
    /// Index of the parent among the earlier bodies, `None` for the ground.
    parent: Option<usize>,
    joint: [f64; 3],
    /// Axes (0 = x, 1 = y, 2 = z) of the body's elementary rotations, in order.
    rotations: Vec<usize>,
    com: [f64; 3],
    mass: f64,
    /// I_xx, I_yy, I_zz, I_xy, I_xz, I_yz of a positive definite matrix, or none.
    inertia: Option<[f64; 6]>,
}

/// What a constrained point is held at.
#[derive(Clone, Debug)]
enum TargetSpec {
    /// A fixed world point; with `true` it moves with the input `s`
    /// (x + 0.3 cos s, y, z + 0.2 s) so that C_u and the bias are exercised.
    Fixed([f64; 3], bool),
    /// A point of another body.
    Point(usize, [f64; 3]),
}

#[derive(Clone, Debug)]
struct ConstraintSpec {
    body: usize,
    at: [f64; 3],
    target: TargetSpec,
    /// A non-empty subset of the world components, in order.
    components: Vec<usize>,
}

#[derive(Clone, Debug)]
struct Spec {
    bodies: Vec<BodySpec>,
    constraints: Vec<ConstraintSpec>,
    gravity: f64,
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    [-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64]
}

/// I = L Lᵀ with L lower triangular and a positive diagonal: positive definite.
fn inertia() -> impl Strategy<Value = [f64; 6]> {
    ([0.1..1.0f64, 0.1..1.0f64, 0.1..1.0f64], [-0.5..0.5f64, -0.5..0.5f64, -0.5..0.5f64]).prop_map(|(d, o)| {
        let l = [[d[0], 0.0, 0.0], [o[0], d[1], 0.0], [o[1], o[2], d[2]]];
        let e = |r: usize, c: usize| (0..3).map(|k| l[r][k] * l[c][k]).sum::<f64>();
        [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]
    })
}

/// A body whose parent is drawn from `0..=index` (`index` itself standing for
/// the ground); `chain` makes every parent the body just before.
fn body(index: usize, chain: bool) -> impl Strategy<Value = BodySpec> {
    let parent = (0..=index).prop_map(move |p| {
        if index == 0 {
            None
        } else if chain {
            Some(index - 1)
        } else if p == index {
            None
        } else {
            Some(p)
        }
    });
    (parent, vec3(), prop::collection::vec(0..3usize, 1..=3), vec3(), 0.1..5.0f64, prop::option::of(inertia()))
        .prop_map(|(parent, joint, rotations, com, mass, inertia)| BodySpec { parent, joint, rotations, com, mass, inertia })
}

fn constraint(bodies: usize) -> impl Strategy<Value = ConstraintSpec> {
    let target = prop_oneof![
        (vec3(), any::<bool>()).prop_map(|(p, input)| TargetSpec::Fixed(p, input)),
        (0..bodies, vec3()).prop_map(|(b, at)| TargetSpec::Point(b, at)),
    ];
    (0..bodies, vec3(), target, 1..8usize).prop_map(move |(body, at, target, mask)| {
        // A point of the same body is no loop: hold it at a fixed point instead.
        let target = match target {
            TargetSpec::Point(b, p) if b == body => TargetSpec::Fixed(p, false),
            t => t,
        };
        ConstraintSpec { body, at, target, components: (0..3).filter(|k| mask & (1 << k) != 0).collect() }
    })
}

/// Topologies of `sizes` bodies, chains and trees, with 0–2 constraints.
fn spec(sizes: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Spec> {
    (sizes, any::<bool>())
        .prop_flat_map(|(n, chain)| {
            let bodies: Vec<_> = (0..n).map(|i| body(i, chain)).collect();
            (bodies, prop::collection::vec(constraint(n), 0..=2), 1.0..10.0f64)
        })
        .prop_map(|(bodies, constraints, gravity)| Spec { bodies, constraints, gravity })
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// A TOML float that reads back as exactly `v` (`{:?}` is the shortest such).
fn num(v: f64) -> String {
    format!("{v:?}")
}

fn toml_vec(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

impl Spec {
    fn uses_input(&self) -> bool {
        self.constraints.iter().any(|c| matches!(c.target, TargetSpec::Fixed(_, true)))
    }

    /// The topology file. Each body's mass and the x of its joint are
    /// parameters with defaults (so that formulas of parameters are lowered),
    /// the rest literal numbers.
    fn toml(&self) -> String {
        let mut coords = Vec::new();
        let mut s = String::new();
        let mut bodies = String::new();
        let mut params = format!("g = {}\n", num(self.gravity));
        for (i, b) in self.bodies.iter().enumerate() {
            let _ = writeln!(params, "m{i} = {}\nl{i} = {}", num(b.mass), num(b.joint[0]));
            let rotations: Vec<String> = b
                .rotations
                .iter()
                .map(|&a| {
                    coords.push(format!("\"q{}\"", coords.len()));
                    format!("[\"{}\", {}]", AXES[a], coords.last().map_or("", String::as_str))
                })
                .collect();
            let parent = b.parent.map_or("ground".to_owned(), |p| format!("b{p}"));
            let _ = write!(
                bodies,
                "\n[[bodies]]\nname = \"b{i}\"\nparent = \"{parent}\"\njoint = [\"l{i}\", {}, {}]\nrotations = [{}]\ncom = {}\nmass = \"m{i}\"\n",
                num(b.joint[1]),
                num(b.joint[2]),
                rotations.join(", "),
                toml_vec(&b.com)
            );
            if let Some(i) = b.inertia {
                let _ = writeln!(
                    bodies,
                    "inertia = {{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
                    num(i[0]),
                    num(i[1]),
                    num(i[2]),
                    num(i[3]),
                    num(i[4]),
                    num(i[5])
                );
            }
        }
        let _ = writeln!(s, "name = \"random\"\ncoordinates = [{}]\ngravity = [0, 0, \"-g\"]\n", coords.join(", "));
        let _ = write!(s, "[parameters]\n{params}");
        if self.uses_input() {
            s.push_str("\n[inputs]\ns = { doc = \"moves the fixed targets\" }\n");
        }
        s.push_str(&bodies);
        let mut constraints = String::new();
        let mut npoints = 0;
        let mut point = |s: &mut String, body: usize, at: &[f64; 3]| {
            let _ = write!(s, "\n[[points]]\nname = \"p{npoints}\"\nbody = \"b{body}\"\nat = {}\n", toml_vec(at));
            npoints += 1;
            npoints - 1
        };
        for (k, c) in self.constraints.iter().enumerate() {
            let p = point(&mut s, c.body, &c.at);
            let target = match &c.target {
                TargetSpec::Fixed(t, false) => format!("target = {}", toml_vec(t)),
                TargetSpec::Fixed(t, true) => {
                    format!("target = [\"{} + 0.3*cos(s)\", {}, \"{} + 0.2*s\"]", num(t[0]), num(t[1]), num(t[2]))
                }
                TargetSpec::Point(b, at) => format!("target_point = \"p{}\"", point(&mut s, *b, at)),
            };
            let comps: String = c.components.iter().map(|&k| AXES[k]).collect();
            let _ = write!(constraints, "\n[[constraints]]\nname = \"c{k}\"\npoint = \"p{p}\"\n{target}\ncomponents = \"{comps}\"\n");
        }
        s + &constraints
    }
}

/// Evaluates the expressions reachable from some roots: each node once, in
/// the order of its id (children come before parents), straight from the
/// public `Node`s. No code of the emitter, nor `Arena::eval`.
struct Interpreter<'a> {
    arena: &'a Arena,
    /// The reachable nodes, ascending.
    order: Vec<ExprId>,
}

/// The values the symbols take in one evaluation.
#[derive(Clone, Debug)]
struct Point {
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    ud: Vec<f64>,
}

impl<'a> Interpreter<'a> {
    fn new(arena: &'a Arena, roots: &[ExprId]) -> Self {
        let mut seen = vec![false; arena.len()];
        let mut stack = roots.to_vec();
        let mut order = Vec::new();
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            order.push(e);
            stack.extend_from_slice(arena.node(e).children());
        }
        order.sort();
        Interpreter { arena, order }
    }

    /// The value of every reachable node (indexed by node), with the
    /// parameters at their defaults.
    fn eval(&self, topo: &Topology, at: &Point) -> Vec<f64> {
        let mut v = vec![f64::NAN; self.arena.len()];
        for &e in &self.order {
            let x = match self.arena.node(e) {
                Node::Const(n) => n.value(),
                Node::Sym(s) => match self.arena.symbol_info(*s).kind {
                    SymbolKind::Parameter(i) => topo.parameters[i].default.expect("every parameter has a default"),
                    SymbolKind::Coordinate(i) => at.q[i],
                    SymbolKind::Rate(i) => at.qd[i],
                    SymbolKind::Input(i) => at.u[i],
                    SymbolKind::InputRate(i) => at.ud[i],
                    SymbolKind::Acceleration(_) | SymbolKind::Effort(_) => panic!("the properties cover the kernels in q, q̇, u and u̇"),
                    SymbolKind::Free => panic!("a free symbol in a derived expression"),
                },
                Node::Add(t) => t.iter().map(|c| v[c.index()]).sum(),
                Node::Mul(f) => f.iter().map(|c| v[c.index()]).product(),
                Node::Pow(b, n) => v[b.index()].powi(*n),
                Node::Sin(x) => v[x.index()].sin(),
                Node::Cos(x) => v[x.index()].cos(),
                Node::Sqrt(x) => v[x.index()].sqrt(),
            };
            v[e.index()] = x;
        }
        v
    }
}

fn pick(values: &[f64], exprs: &[ExprId]) -> Vec<f64> {
    exprs.iter().map(|e| values[e.index()]).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `derived` against `fd`, entry by entry: |derived − fd| ≤ rtol·(1 + max |fd|).
/// The scale is that of the whole quantity, so that an entry that should be
/// zero is held to the same absolute bound as its neighbours.
fn agree(what: &str, derived: &[f64], fd: &[f64], rtol: f64) -> Result<(), TestCaseError> {
    prop_assert_eq!(derived.len(), fd.len(), "{}: lengths", what);
    let bound = rtol * (1.0 + max_abs(fd));
    for (k, (d, f)) in derived.iter().zip(fd).enumerate() {
        prop_assert!(d.is_finite(), "{}[{}] = {} is not finite", what, k, d);
        prop_assert!((d - f).abs() <= bound, "{}[{}]: derived {} against finite differences {} (bound {:e})", what, k, d, f, bound);
    }
    Ok(())
}

/// Relative tolerance of the first central differences (error ~ h² and ε/h
/// with h = 1e-5). Over the 64 cases the worst error is 3 % of it (in ω).
const RTOL_JACOBIAN: f64 = 1e-8;
/// Relative tolerance of the second central differences (error ~ s² and ε/s²
/// with s = 1e-3 / (1 + Σ|q̇|)). Over the 64 cases the worst error is 8 % of it.
const RTOL_CONVECTIVE: f64 = 2e-6;

/// Everything the properties need of one topology.
struct Case {
    topo: Topology,
    derived: Derived,
}

impl Case {
    fn new(spec: &Spec) -> Result<Case, TestCaseError> {
        let source = spec.toml();
        let topo = Topology::parse("random.toml", &source)
            .map_err(|e| TestCaseError::fail(format!("the checker refused a valid topology:\n{source}\n{e}")))?;
        let derived = derive(&topo);
        Ok(Case { topo, derived })
    }
}

/// A random posture, rates, input and input rate, from a seed of the case.
fn posture(nq: usize, nu: usize) -> impl Strategy<Value = Point> {
    (
        prop::collection::vec(-3.0..3.0f64, nq),
        prop::collection::vec(-1.0..1.0f64, nq),
        prop::collection::vec(-2.0..2.0f64, nu),
        prop::collection::vec(-1.0..1.0f64, nu),
    )
        .prop_map(|(q, qd, u, ud)| Point { q, qd, u, ud })
}

/// Checks every derived quantity of `case` at `at` against finite differences.
fn check_case(case: &Case, at: &Point) -> Result<(), TestCaseError> {
    let d = &case.derived;
    let topo = &case.topo;
    let (nq, nu) = (topo.coordinates.len(), topo.inputs.len());
    let rot_flat: Vec<ExprId> = d.rotations.iter().flat_map(|r| r.iter().flatten().copied()).collect();
    let axes_flat: Vec<ExprId> = d.axes.iter().flatten().copied().collect();
    let groups: [&[ExprId]; 15] = [
        &d.com,
        &d.com_jacobian,
        &d.com_convective,
        &d.points,
        &d.point_jacobian,
        &d.point_convective,
        &d.constraints,
        &d.constraint_jacobian,
        &d.constraint_convective,
        &d.constraint_input_jacobian,
        &d.constraint_bias,
        &d.angular_jacobian,
        &d.angular_convective,
        &rot_flat,
        &axes_flat,
    ];
    let roots: Vec<ExprId> = groups.iter().flat_map(|g| g.iter().copied()).collect();
    let here = Interpreter::new(&d.arena, &roots).eval(topo, at);
    // The finite differences need only the positions, the constraints and the
    // frames (a small part of the DAG), and J_ω for α.
    let positions: Vec<ExprId> = [&d.com[..], &d.points, &d.constraints, &rot_flat].iter().flat_map(|g| g.iter().copied()).collect();
    let interp = Interpreter::new(&d.arena, &positions);
    let angular = Interpreter::new(&d.arena, &d.angular_jacobian);
    let moved = |dq: &[f64], du: &[f64], t: f64| Point {
        q: at.q.iter().zip(dq).map(|(q, v)| q + t * v).collect(),
        qd: at.qd.clone(),
        u: at.u.iter().zip(du).map(|(u, v)| u + t * v).collect(),
        ud: at.ud.clone(),
    };

    // The world axes are unit vectors and the frames rotations.
    for (i, axis) in pick(&here, &axes_flat).chunks(3).enumerate() {
        let norm = axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        prop_assert!((norm - 1.0).abs() < 1e-12, "axis {} has length {}", i, norm);
    }

    // Jacobians: ∂f/∂q_j ≈ (f(q + h e_j) − f(q − h e_j)) / 2h, and ∂C/∂u the same way.
    let h = 1e-5;
    let position_groups =
        [(&d.com, &d.com_jacobian, "T"), (&d.points, &d.point_jacobian, "point Jacobian"), (&d.constraints, &d.constraint_jacobian, "C_q")];
    for (f, jac, what) in position_groups {
        let n = f.len();
        let mut fd = vec![0.0; n * nq];
        for j in 0..nq {
            let mut e = vec![0.0; nq];
            e[j] = 1.0;
            let plus = pick(&interp.eval(topo, &moved(&e, &vec![0.0; nu], h)), f);
            let minus = pick(&interp.eval(topo, &moved(&e, &vec![0.0; nu], -h)), f);
            for r in 0..n {
                fd[r * nq + j] = (plus[r] - minus[r]) / (2.0 * h);
            }
        }
        agree(what, &pick(&here, jac), &fd, RTOL_JACOBIAN)?;
    }
    let nc = d.constraints.len();
    let mut fd = vec![0.0; nc * nu];
    for j in 0..nu {
        let mut e = vec![0.0; nu];
        e[j] = 1.0;
        let plus = pick(&interp.eval(topo, &moved(&vec![0.0; nq], &e, h)), &d.constraints);
        let minus = pick(&interp.eval(topo, &moved(&vec![0.0; nq], &e, -h)), &d.constraints);
        for r in 0..nc {
            fd[r * nu + j] = (plus[r] - minus[r]) / (2.0 * h);
        }
    }
    agree("C_u", &pick(&here, &d.constraint_input_jacobian), &fd, RTOL_JACOBIAN)?;

    // Convective terms: d²f/dt² along q + t q̇ (u fixed), by the second
    // central difference, with a step short against the fastest turning.
    let speed = 1.0 + at.qd.iter().map(|v| v.abs()).sum::<f64>() + at.ud.iter().map(|v| v.abs()).sum::<f64>();
    let s = 1e-3 / speed;
    let zero_u = vec![0.0; nu];
    let (plus, minus) = (interp.eval(topo, &moved(&at.qd, &zero_u, s)), interp.eval(topo, &moved(&at.qd, &zero_u, -s)));
    let second = |f: &[ExprId]| -> Vec<f64> {
        let (p, c, m) = (pick(&plus, f), pick(&here, f), pick(&minus, f));
        (0..f.len()).map(|k| (p[k] - 2.0 * c[k] + m[k]) / (s * s)).collect()
    };
    agree("g (CoM convective)", &pick(&here, &d.com_convective), &second(&d.com), RTOL_CONVECTIVE)?;
    agree("point convective", &pick(&here, &d.point_convective), &second(&d.points), RTOL_CONVECTIVE)?;
    agree("C convective", &pick(&here, &d.constraint_convective), &second(&d.constraints), RTOL_CONVECTIVE)?;
    // The bias: d²C/dt² with the inputs moving too, u + t u̇ (ü = 0).
    let (bplus, bminus) = (interp.eval(topo, &moved(&at.qd, &at.ud, s)), interp.eval(topo, &moved(&at.qd, &at.ud, -s)));
    let (p, c, m) = (pick(&bplus, &d.constraints), pick(&here, &d.constraints), pick(&bminus, &d.constraints));
    let fd: Vec<f64> = (0..nc).map(|k| (p[k] - 2.0 * c[k] + m[k]) / (s * s)).collect();
    agree("constraint bias", &pick(&here, &d.constraint_bias), &fd, RTOL_CONVECTIVE)?;

    // Angular velocity: [ω]× = Ṙ Rᵀ with Ṙ by central differences along q̇;
    // its convective term α = d(J_ω(q) q̇)/dt along the same path.
    let omega = |values: &[f64]| -> Vec<f64> {
        let jw = pick(values, &d.angular_jacobian);
        (0..jw.len() / nq.max(1)).map(|r| (0..nq).map(|j| jw[r * nq + j] * at.qd[j]).sum()).collect()
    };
    let (wplus, wminus) = (interp.eval(topo, &moved(&at.qd, &zero_u, h)), interp.eval(topo, &moved(&at.qd, &zero_u, -h)));
    let mut fd_omega = Vec::new();
    for &b in &d.inertial_bodies {
        let r = |values: &[f64]| pick(values, &rot_flat[9 * b..9 * b + 9]);
        let (rp, r0, rm) = (r(&wplus), r(&here), r(&wminus));
        let rdot: Vec<f64> = (0..9).map(|k| (rp[k] - rm[k]) / (2.0 * h)).collect();
        // W = Ṙ Rᵀ; ω = (W₂₁, W₀₂, W₁₀).
        let w = |i: usize, j: usize| (0..3).map(|k| rdot[3 * i + k] * r0[3 * j + k]).sum::<f64>();
        fd_omega.extend([w(2, 1), w(0, 2), w(1, 0)]);
    }
    agree("ω = J_ω q̇", &omega(&here), &fd_omega, RTOL_JACOBIAN)?;
    let (op, om) = (omega(&angular.eval(topo, &moved(&at.qd, &zero_u, h))), omega(&angular.eval(topo, &moved(&at.qd, &zero_u, -h))));
    let fd_alpha: Vec<f64> = op.iter().zip(&om).map(|(p, m)| (p - m) / (2.0 * h)).collect();
    agree("angular convective", &pick(&here, &d.angular_convective), &fd_alpha, RTOL_JACOBIAN)?;
    Ok(())
}

fn config(cases: u32, seed: u64) -> Config {
    Config { cases, rng_algorithm: RngAlgorithm::ChaCha, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}

/// Topologies with the postures they are checked at.
fn spec_and_postures(sizes: std::ops::RangeInclusive<usize>, postures: usize) -> impl Strategy<Value = (Spec, Vec<Point>)> {
    spec(sizes).prop_flat_map(move |s| {
        let nq = s.bodies.iter().map(|b| b.rotations.len()).sum();
        let nu = usize::from(s.uses_input());
        (Just(s), prop::collection::vec(posture(nq, nu), postures))
    })
}

#[test]
fn derived_quantities_match_finite_differences() {
    let cases = AtomicUsize::new(0);
    let start = std::time::Instant::now();
    let mut runner = TestRunner::new(config(CASES, 0x15_f022));
    let result = runner.run(&spec_and_postures(1..=12, 2), |(spec, postures)| {
        cases.fetch_add(1, Ordering::Relaxed);
        let case = Case::new(&spec)?;
        for at in &postures {
            check_case(&case, at)?;
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!("{} topologies (2 postures each) in {:.1} s", cases.load(Ordering::Relaxed), start.elapsed().as_secs_f64());
    assert_eq!(cases.load(Ordering::Relaxed), CASES as usize, "every case ran, none was shrunk");
}

/// The comparison itself can fail: a Jacobian with one entry off by a part
/// in 10⁴ of its scale, and one with two columns swapped, are refused.
#[test]
fn the_comparison_refuses_a_wrong_jacobian() {
    let fd = [0.5, -1.25, 2.0, 0.0];
    assert!(agree("J", &fd, &fd, RTOL_JACOBIAN).is_ok());
    let off = [0.5, -1.25, 2.0 + 3e-4, 0.0];
    assert!(agree("J", &off, &fd, RTOL_CONVECTIVE).is_err());
    let swapped = [-1.25, 0.5, 2.0, 0.0];
    assert!(agree("J", &swapped, &fd, RTOL_JACOBIAN).is_err());
    assert!(agree("J", &[f64::NAN, -1.25, 2.0, 0.0], &fd, RTOL_JACOBIAN).is_err());
}

/// Cases of [`the_generator_accepts_random_topologies`]: fewer, since the
/// whole pipeline spends four fifths of its time in emission (about 1 s for
/// twelve bodies in a debug build).
const GENERATE_CASES: u32 = 16;

/// The whole pipeline, as the command line and build scripts run it, accepts
/// every valid topology.
#[test]
fn the_generator_accepts_random_topologies() {
    let cases = AtomicUsize::new(0);
    let start = std::time::Instant::now();
    let mut runner = TestRunner::new(config(GENERATE_CASES, 0x15_9e4));
    let result = runner.run(&spec(1..=12), |spec| {
        cases.fetch_add(1, Ordering::Relaxed);
        let source = spec.toml();
        let file = generate("random.toml", &source, &Options::default())
            .map_err(|e| TestCaseError::fail(format!("the generator refused a valid topology:\n{source}\n{e}")))?;
        prop_assert!(file.content.starts_with("// @generated by model-gen"));
        // Every kernel, forward dynamics apart where a coordinate moves no mass (M̄ singular at every q).
        let all = model_gen::kernels::KERNELS.len();
        prop_assert!(file.kernels.len() == all || (file.kernels.len() == all - 1 && !file.content.contains("pub fn forward_dynamics(")));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!("{} topologies generated in {:.1} s", cases.load(Ordering::Relaxed), start.elapsed().as_secs_f64());
    assert_eq!(cases.load(Ordering::Relaxed), GENERATE_CASES as usize);
}

/// The kernels the compiled harness calls, with the derived expressions each
/// one writes (row-major, as the kernels' nested arrays flatten), and how.
fn compared(d: &Derived) -> Vec<(&'static str, Vec<ExprId>, &'static str)> {
    let axes: Vec<ExprId> = d.axes.iter().flatten().copied().collect();
    vec![
        ("com_positions", d.com.clone(), "let mut o = [0.0; NX]; com_positions(&m, &q, &mut o); o.to_vec()"),
        ("com_jacobian", d.com_jacobian.clone(), "let mut o = [[0.0; NQ]; NX]; com_jacobian(&m, &q, &mut o); flat(&o)"),
        ("com_convective", d.com_convective.clone(), "let mut o = [0.0; NX]; com_convective(&m, &q, &qd, &mut o); o.to_vec()"),
        ("point_positions", d.points.clone(), "let mut o = [0.0; NPX]; point_positions(&m, &q, &mut o); o.to_vec()"),
        ("point_jacobians", d.point_jacobian.clone(), "let mut o = [[0.0; NQ]; NPX]; point_jacobians(&m, &q, &mut o); flat(&o)"),
        ("point_convective", d.point_convective.clone(), "let mut o = [0.0; NPX]; point_convective(&m, &q, &qd, &mut o); o.to_vec()"),
        ("joint_axes", axes, "let mut o = [[0.0; 3]; NQ]; joint_axes(&m, &q, &mut o); flat(&o)"),
        (
            "angular_velocity_jacobian",
            d.angular_jacobian.clone(),
            "let mut o = [[0.0; NQ]; NW]; angular_velocity_jacobian(&m, &q, &mut o); flat(&o)",
        ),
        ("angular_convective", d.angular_convective.clone(), "let mut o = [0.0; NW]; angular_convective(&m, &q, &qd, &mut o); o.to_vec()"),
        ("constraints", d.constraints.clone(), "let mut o = [0.0; NC]; constraints(&m, &q, &u, &mut o); o.to_vec()"),
        (
            "constraint_jacobian",
            d.constraint_jacobian.clone(),
            "let mut o = [[0.0; NQ]; NC]; constraint_jacobian(&m, &q, &u, &mut o); flat(&o)",
        ),
        (
            "constraint_convective",
            d.constraint_convective.clone(),
            "let mut o = [0.0; NC]; constraint_convective(&m, &q, &qd, &u, &mut o); o.to_vec()",
        ),
        (
            "constraint_input_jacobian",
            d.constraint_input_jacobian.clone(),
            "let mut o = [[0.0; NU]; NC]; constraint_input_jacobian(&m, &q, &u, &mut o); flat(&o)",
        ),
        ("constraint_bias", d.constraint_bias.clone(), "let mut o = [0.0; NC]; constraint_bias(&m, &q, &qd, &u, &ud, &mut o); o.to_vec()"),
        ("mass_matrix", d.mass_matrix.clone(), "let mut o = [[0.0; NQ]; NQ]; mass_matrix(&m, &q, &mut o); flat(&o)"),
        ("generalized_gravity", d.gravity.clone(), "let mut o = [0.0; NQ]; generalized_gravity(&m, &q, &mut o); o.to_vec()"),
        ("inertial_bias", d.inertial_bias.clone(), "let mut o = [0.0; NQ]; inertial_bias(&m, &q, &qd, &mut o); o.to_vec()"),
        ("potential_energy", vec![d.potential_energy], "let mut o = 0.0; potential_energy(&m, &q, &mut o); vec![o]"),
    ]
}

/// Runs `program` with `args`, failing the test (never skipping it) when it
/// cannot be started or fails.
fn run(program: &str, args: &[&std::ffi::OsStr]) -> String {
    let out = std::process::Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{program}` (this test needs rustc): {e}"));
    assert!(out.status.success(), "`{program} {args:?}` failed:\n{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Emits the Rust of three random topologies (1–6 bodies, so that the debug
/// compilation stays within seconds), compiles it with `rustc` against
/// `model-runtime` (compiled here too: it has no dependencies) into one
/// harness, runs the harness at a random posture of each and compares every
/// output of the kernels above with the interpreter. They are the same
/// expressions evaluated in different orders and with the runtime's own
/// sines and cosines, hence a tolerance of 10⁻¹² of each output's scale.
#[test]
fn generated_code_compiles_and_agrees() {
    let start = std::time::Instant::now();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("model-gen-properties");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let mut runner = TestRunner::new(config(3, 0x15_c0de));
    let strategy = spec_and_postures(1..=6, 1);
    let mut harness = String::from(
        "#![allow(dead_code, unused)]\nfn flat<const R: usize, const C: usize>(a: &[[f64; C]; R]) -> Vec<f64> { a.iter().flatten().copied().collect() }\n\
         fn out(name: &str, v: Vec<f64>) { print!(\"{name}\"); for x in v { print!(\" {x:?}\"); } println!(); }\n",
    );
    let mut main = String::from("fn main() {\n");
    let mut expected = Vec::new();
    for k in 0..3 {
        let (spec, postures) = strategy.new_tree(&mut runner).expect("a case").current();
        let source = spec.toml();
        let file = generate("random.toml", &source, &Options::default()).unwrap_or_else(|e| panic!("{source}\n{e}"));
        std::fs::write(dir.join(format!("m{k}.rs")), &file.content).expect("write the model");
        let topo = Topology::parse("random.toml", &source).expect("valid");
        let d = derive(&topo);
        let at = &postures[0];
        let list = |v: &[f64]| v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ");
        let _ = write!(
            harness,
            "mod m{k} {{ include!(\"m{k}.rs\"); }}\nfn run_m{k}() {{\n    use m{k}::*;\n    let m = Model::default();\n    \
             let q: [f64; NQ] = [{}];\n    let qd: [f64; NQ] = [{}];\n    let u: [f64; NU] = [{}];\n    let ud: [f64; NU] = [{}];\n",
            list(&at.q),
            list(&at.qd),
            list(&at.u),
            list(&at.ud)
        );
        let kernels = compared(&d);
        let roots: Vec<ExprId> = kernels.iter().flat_map(|(_, e, _)| e.iter().copied()).collect();
        let values = Interpreter::new(&d.arena, &roots).eval(&topo, at);
        for (name, exprs, call) in kernels {
            let _ = writeln!(harness, "    out(\"m{k}.{name}\", {{ {call} }});");
            expected.push((format!("m{k}.{name}"), pick(&values, &exprs)));
        }
        harness.push_str("}\n");
        let _ = writeln!(main, "    run_m{k}();");
    }
    harness.push_str(&main);
    harness.push_str("}\n");
    std::fs::write(dir.join("harness.rs"), &harness).expect("write the harness");

    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_owned());
    let runtime_src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-runtime/src/lib.rs");
    let rlib = dir.join("libmodel_runtime.rlib");
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    run(
        &rustc,
        &[
            os("--edition=2024"),
            os("--crate-type=rlib"),
            os("--crate-name=model_runtime"),
            runtime_src.as_os_str(),
            os("-o"),
            rlib.as_os_str(),
        ],
    );
    let extern_arg = std::ffi::OsString::from(format!("model_runtime={}", rlib.display()));
    let exe = dir.join("harness");
    run(&rustc, &[os("--edition=2024"), os("--extern"), &extern_arg, dir.join("harness.rs").as_os_str(), os("-o"), exe.as_os_str()]);
    let printed = run(exe.to_str().expect("a UTF-8 path"), &[]);

    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines.len(), expected.len(), "one line per kernel:\n{printed}");
    for (line, (name, want)) in lines.iter().zip(&expected) {
        let mut words = line.split(' ');
        assert_eq!(words.next(), Some(name.as_str()));
        let got: Vec<f64> = words.map(|w| w.parse().expect("a number")).collect();
        assert_eq!(got.len(), want.len(), "{name}: entries");
        let bound = 1e-12 * (1.0 + max_abs(want));
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!((g - w).abs() <= bound, "{name}[{k}]: compiled {g}, interpreted {w}");
        }
    }
    eprintln!("3 topologies compiled and compared ({} kernels) in {:.1} s", expected.len(), start.elapsed().as_secs_f64());
}

//! Pinocchio 4.1.0's C++ on robots of example-robot-data (issue 17), the peer
//! of the kernels model-gen generates from the same URDFs:
//! `cargo bench -p bench --features pinocchio --bench pinocchio`.
//!
//! One criterion group per robot and algorithm, `pinocchio/<robot>/<algorithm>`
//! (robots: `bench::pinocchio::ROBOTS`, the UR5, the Panda, Solo-12 and TALOS;
//! algorithms: `crba`, `rnea`, `aba`, `gravity`, `jacobian`), with the function
//! `pinocchio` (the C++ harness, `bench/peers/pinocchio/harness.cpp`, as
//! Pinocchio's users call it), `pinocchio-world` for crba and aba (the same in
//! Pinocchio's WORLD convention, in case it is the faster), and, when a robot
//! has them, `rust` (the generated kernel for the same quantity, given to
//! `Peer::bench` as a `Rust`), so that all are timed in the same run and
//! reported side by side.
//!
//! What a `pinocchio` iteration is: one FFI call into the harness, which runs
//! exactly one Pinocchio call on the robot's preallocated `Data`, with the
//! inputs as `Eigen::Map` views (no copy in) and the result left in `Data`
//! (no copy out):
//!
//! | algorithm | Pinocchio call |
//! |---|---|
//! | `crba` | `crba(model, data, q)` (LOCAL convention, the default; the upper triangle of M); `pinocchio-world`: `crba(model, data, q, Convention::WORLD)` |
//! | `rnea` | `rnea(model, data, q, v, a)` |
//! | `aba` | `aba(model, data, q, v, tau)` (LOCAL convention, the default); `pinocchio-world`: `aba(model, data, q, v, tau, Convention::WORLD)` |
//! | `gravity` | `computeGeneralizedGravity(model, data, q)` |
//! | `jacobian` | `computeFrameJacobian(model, data, q, frame, LOCAL, J)`: from q alone, the placements of the frame's supporting joints and their columns (the frame of `Robot::frame`) |
//!
//! Inputs: 256 seeded states per robot (`bench::pinocchio::states`, seed
//! 0x9170), cycled, each passed through `black_box`; the continuous-joint
//! conversion to Pinocchio's q is done before timing (none of these robots has
//! one).

use std::hint::black_box;

use bench::pinocchio::{self, Convention, Frame, Pinocchio, ROBOTS, Robot, State};
use criterion::Criterion;
use solver::model::{ForwardDynamics, MassProperties, RobotDynamics};
use tests::models::{panda, solo, ur5};

/// States per robot (a power of two: the index wraps with a mask).
const STATES: usize = 256;
const SEED: u64 = 0x9170;

/// One group: `pinocchio/<robot>/<algorithm>` with a function per Pinocchio convention
/// given (`pinocchio` for LOCAL, Pinocchio's default; `pinocchio-world` for WORLD) and,
/// if given, `rust`. Each closure computes the quantity at state `i` (the bench cycles i
/// over the states); Pinocchio's also takes the convention.
fn group<P, R>(c: &mut Criterion, robot: &Robot, algorithm: &str, conventions: &[Convention], mut pin: P, rust: Option<R>)
where
    P: FnMut(Convention, usize),
    R: FnMut(usize),
{
    let mut g = c.benchmark_group(format!("pinocchio/{}/{algorithm}", robot.name));
    for &convention in conventions {
        let name = match convention {
            Convention::Local => "pinocchio",
            Convention::World => "pinocchio-world",
        };
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                pin(convention, i);
                i = (i + 1) & (STATES - 1);
            })
        });
    }
    if let Some(mut rust) = rust {
        let mut i = 0;
        g.bench_function("rust", |b| {
            b.iter(|| {
                rust(i);
                i = (i + 1) & (STATES - 1);
            })
        });
    }
    g.finish();
}

/// The generated Rust side of one robot: a closure per algorithm computing the same
/// quantity as Pinocchio at state `i` of the robot's states ([`State::angles`], v, a,
/// tau, in the order of the URDF's moving joints as the fixtures list them), into its
/// own output buffers, inputs and outputs through `black_box`. `None`: the group has
/// only the `pinocchio` function.
struct Rust<C, R, A, G, J> {
    crba: Option<C>,
    rnea: Option<R>,
    aba: Option<A>,
    gravity: Option<G>,
    jacobian: Option<J>,
}

/// No Rust side.
type Absent = fn(usize);

impl Rust<Absent, Absent, Absent, Absent, Absent> {
    fn none() -> Self {
        Rust { crba: None, rnea: None, aba: None, gravity: None, jacobian: None }
    }
}

/// A robot's Pinocchio side: the model and the timed frame.
struct Peer {
    robot: Robot,
    pin: Pinocchio,
    frame: Frame,
}

impl Peer {
    fn load(robot: &Robot) -> Self {
        let pin = Pinocchio::load(robot.urdf()).unwrap_or_else(|e| panic!("{}: {e}", robot.name));
        let frame = pin.frame(robot.frame).unwrap_or_else(|| panic!("{}: no frame {}", robot.name, robot.frame));
        println!(
            "pinocchio/{}: nq = {}, nv = {}, {} frames; the Jacobian of {} (frame {})",
            robot.name,
            pin.nq(),
            pin.nv(),
            pin.nframes(),
            robot.frame,
            frame.index()
        );
        Peer { robot: *robot, pin, frame }
    }

    /// The states both sides are timed at.
    fn states(&self) -> Vec<State> {
        pinocchio::states(&self.pin, SEED, STATES)
    }

    /// The robot's five groups, with `rust`'s closures beside Pinocchio's.
    fn bench<C, R, A, G, J>(&mut self, c: &mut Criterion, states: &[State], rust: Rust<C, R, A, G, J>)
    where
        C: FnMut(usize),
        R: FnMut(usize),
        A: FnMut(usize),
        G: FnMut(usize),
        J: FnMut(usize),
    {
        let Peer { robot, pin, frame } = self;
        let frame = *frame;
        // The harness reports a C++ exception as an error; there is none with these sizes.
        let ok = |r: Result<(), pinocchio::Error>| r.expect("Pinocchio");
        const BOTH: &[Convention] = &[Convention::Local, Convention::World];
        const LOCAL: &[Convention] = &[Convention::Local];
        group(c, robot, "crba", BOTH, |cv, i| ok(pin.crba_as(cv, black_box(&states[i].q), None)), rust.crba);
        group(
            c,
            robot,
            "rnea",
            LOCAL,
            |_, i| {
                let s = &states[i];
                ok(pin.rnea(black_box(&s.q), black_box(&s.v), black_box(&s.a)))
            },
            rust.rnea,
        );
        group(
            c,
            robot,
            "aba",
            BOTH,
            |cv, i| {
                let s = &states[i];
                ok(pin.aba_as(cv, black_box(&s.q), black_box(&s.v), black_box(&s.tau), None))
            },
            rust.aba,
        );
        group(c, robot, "gravity", LOCAL, |_, i| ok(pin.gravity(black_box(&states[i].q))), rust.gravity);
        group(c, robot, "jacobian", LOCAL, |_, i| ok(pin.frame_jacobian(black_box(&states[i].q), frame)), rust.jacobian);
    }
}

/// One state in the generated kernels' arrays.
struct Input<const N: usize> {
    q: [f64; N],
    v: [f64; N],
    a: [f64; N],
    tau: [f64; N],
}

fn inputs<const N: usize>(states: &[State]) -> Vec<Input<N>> {
    let arr = |x: &[f64]| -> [f64; N] { x.try_into().expect("the generated model has the URDF's moving joints") };
    states.iter().map(|s| Input { q: arr(&s.angles), v: arr(&s.v), a: arr(&s.a), tau: arr(&s.tau) }).collect()
}

/// The generated kernels of `model` as the Rust side of a robot's groups: `mass_matrix`
/// (the whole matrix, where crba fills the upper triangle), `inverse_dynamics`,
/// `forward_dynamics`, `generalized_gravity` and `frame_jacobians`. The last computes
/// the world and the local Jacobians of all `NB` frames at once (the generated code has
/// no single-frame kernel), where Pinocchio's call computes one frame's LOCAL one: the
/// Rust side does more work in that group.
#[allow(clippy::type_complexity)]
fn rust<'a, M, const N: usize, const NB: usize>(
    model: &'a M,
    inputs: &'a [Input<N>],
) -> Rust<impl FnMut(usize) + 'a, impl FnMut(usize) + 'a, impl FnMut(usize) + 'a, impl FnMut(usize) + 'a, impl FnMut(usize) + 'a>
where
    M: MassProperties<N> + RobotDynamics<N, NB> + ForwardDynamics<N>,
{
    Rust {
        crba: Some(move |i: usize| {
            let mut m = [[0.0; N]; N];
            model.mass_matrix(black_box(&inputs[i].q), &mut m);
            black_box(&m);
        }),
        rnea: Some(move |i: usize| {
            let s = &inputs[i];
            let mut tau = [0.0; N];
            model.inverse_dynamics(black_box(&s.q), black_box(&s.v), black_box(&s.a), &mut tau);
            black_box(&tau);
        }),
        aba: Some(move |i: usize| {
            let s = &inputs[i];
            let mut a = [0.0; N];
            model.forward_dynamics(black_box(&s.q), black_box(&s.v), black_box(&s.tau), &mut a);
            black_box(&a);
        }),
        gravity: Some(move |i: usize| {
            let mut g = [0.0; N];
            model.generalized_gravity(black_box(&inputs[i].q), &mut g);
            black_box(&g);
        }),
        jacobian: Some(move |i: usize| {
            let (mut world, mut local) = ([[[0.0; N]; 6]; NB], [[[0.0; N]; 6]; NB]);
            model.frame_jacobians(black_box(&inputs[i].q), &mut world, &mut local);
            black_box((&world, &local));
        }),
    }
}

fn main() {
    println!("Pinocchio {} (C++), {}", pinocchio::VERSION, pinocchio::PREFIX);
    println!("harness compiled with: {}", pinocchio::CXX);
    let mut c = Criterion::default().configure_from_args();
    for r in &ROBOTS {
        let mut peer = Peer::load(r);
        let states = peer.states();
        // The robots tests/build.rs generates from the same URDFs (tests::ROBOTS).
        match r.name {
            "ur5" => {
                let (model, inputs) = (ur5::Model::default(), inputs(&states));
                peer.bench(&mut c, &states, rust::<_, { ur5::NQ }, { ur5::NB }>(&model, &inputs));
            }
            "panda" => {
                let (model, inputs) = (panda::Model::default(), inputs(&states));
                peer.bench(&mut c, &states, rust::<_, { panda::NQ }, { panda::NB }>(&model, &inputs));
            }
            "solo12" => {
                let (model, inputs) = (solo::Model::default(), inputs(&states));
                peer.bench(&mut c, &states, rust::<_, { solo::NQ }, { solo::NB }>(&model, &inputs));
            }
            _ => peer.bench(&mut c, &states, Rust::none()),
        }
    }
    c.final_summary();
}

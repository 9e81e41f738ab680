//! The topology file: its format, its validation, and the checked [`Topology`].
//!
//! A model is a TOML file (the driver arm is `arm-dynamics/models/driver_arm.toml`):
//!
//! ```toml
//! name = "pendulum"                 # a snake_case identifier: the generated file's name
//! doc = "A point mass on a rod."
//! coordinates = [                   # the generalized coordinates q, in this order:
//!     { name = "phi", doc = "the rod's angle from the vertical" },   # with a doc,
//! ]                                 # or a bare name, coordinates = ["phi"]
//! # A coordinate's table may also give `label` (its name in the source it came
//! # from, a URDF joint's: COORDINATES and `model-gen eval` give it) and limits
//! # `lower`, `upper` (rad or m), `effort`, `velocity` (the generated
//! # POSITION_LIMITS, EFFORT_LIMITS, VELOCITY_LIMITS; infinite when left out).
//! # A body may give `label` likewise (BODIES and eval's frames).
//! gravity = [0, 0, "-g"]            # world gravity vector (default: none)
//!
//! [parameters]                      # run-time constants: fields of the generated `Model`
//! l = { doc = "rod length", unit = "m" }
//! m = { doc = "mass", unit = "kg", default = 1.0 }
//! g = 9.81                          # a bare number is the default value
//!
//! [inputs]                          # run-time inputs u that drive constraints (with rates u̇)
//! # theta = { doc = "wheel angle", unit = "rad" }
//!
//! [definitions]                     # named formulas, substituted where used
//! half = "l/2"
//!
//! [[bodies]]
//! name = "rod"
//! doc = "the rod and its bob"      # (bodies, points, constraints: optional docs)
//! parent = "ground"                 # `ground` or another body
//! joint = [0, 0, 0]                 # joint point in the parent's frame (default: origin)
//! rotations = [["y", "phi"]]        # rotations applied in order: axis, coordinate
//! com = [0, 0, "-l"]                # centre of mass in the body's own frame
//! mass = "m"
//! inertia = { xx = 0, yy = "m*half^2/3", zz = 0 }   # optional, about the CoM, body frame
//!
//! # A joint may also be turned at its point before it moves, turn about any
//! # unit axis, and slide (the joints of a URDF):
//! # orientation = [0, 0, 1.5708]    # fixed roll, pitch, yaw: R_z(yaw) R_y(pitch) R_x(roll)
//! # rotations = [[[0, 0.6, 0.8], "phi"]]   # about a unit vector of the frame
//! # translations = [["z", "d"]]     # slides along an axis (or a unit vector), after the rotations
//! # inertia = { xx = …, yy = …, zz = …, rpy = [0, 0, 0.3] }  # in an inertial frame turned by rpy
//!
//! [[points]]                        # named points (hands, tips)
//! name = "tip"
//! body = "rod"
//! at = [0, 0, "-l"]
//!
//! # [[constraints]]                 # a point held at a target: C = point − target = 0
//! # name = "hold"
//! # point = "tip"
//! # target = ["x0", 0, "-l"]        # formulas of parameters and inputs, or target_point = "…"
//! # components = "xz"               # which world components (default "xyz")
//!
//! # [[muscles]]                     # a muscle-tendon path: straight segments through
//! # name = "flexor"                 # fixed points, origin first, insertion last
//! # doc = "spans the hinge"
//! # path = [{ body = "ground", at = [0, 0, "0.1*l"] }, { body = "rod", at = [0, 0, "-l/2"] }]
//! # max_isometric_force = "100*m"  # optional, all four or none: F_max (N),
//! # optimal_fiber_length = "l/4"   # (m),
//! # tendon_slack_length = "l/2"    # (m),
//! # pennation_angle = 0.1          # (rad) at the optimal fibre length
//! ```
//!
//! A muscle's `path` lists two or more points, each fixed in a body (or in
//! `ground`) at `at` in that body's frame, formulas of the parameters as for
//! `[[points]]`. The generated kernels give its length l(q), the sum of the
//! distances between consecutive points in the world frame, its moment arms
//! r = −∂l/∂q (positive when the muscle's tension drives the coordinate
//! positive: shortening along q) and ∂r/∂q.
//!
//! A body's frame is built from its parent's: its origin moved to `joint`
//! (in the parent's frame), turned by the fixed `orientation` (roll, pitch,
//! yaw about the fixed axes x, y, z: R = R_z(yaw) R_y(pitch) R_x(roll), as a
//! URDF `<origin rpy>`), turned by each of its `rotations` in order (about an
//! axis `"x"`, `"y"`, `"z"` or a unit vector `[ax, ay, az]` of the frame built
//! so far: R = I + sin q \[a\]× + (1 − cos q) \[a\]×², Rodrigues), and moved
//! by each of its `translations` (a length q along such a direction). A
//! vector that is not of unit length is normalised; a zero one is refused.
//! Every coordinate drives exactly one rotation or translation. A body with
//! neither is welded to its parent (a URDF fixed joint), and the generated
//! kernels still give its frame.
//!
//! A path point may name one of its body's own rotation coordinates,
//! `{ body = "forearm", after = "gamma", at = […] }`: it is then fixed in the
//! body's intermediate frame after the rotations up to and including that
//! one — at the body's joint, turned by the parent's rotations and the
//! body's first rotations, but not its later ones. A joint of several
//! rotations is then several anatomical frames without an extra body: a
//! humerus whose long-axis rotation is written at the elbow carries its
//! rotator-cuff insertions in the frame after that rotation.
//!
//! A muscle may give the parameters of a Hill-type muscle, each a formula of
//! the parameters or a number: `max_isometric_force` (N),
//! `optimal_fiber_length` (m), `tendon_slack_length` (m) and
//! `pennation_angle` (rad, at the optimal fibre length). They are optional as
//! a group: all four or none in a muscle, and in all the muscles of a model or
//! in none; either mistake names the muscle and the missing key. A number that
//! is not positive and finite (the force, the lengths) or outside 0 ≤ α < π/2 (the
//! angle) is refused here; a formula's value is known only at run time, and
//! the consumer validates it. The kernel `muscle_parameters` writes them, in
//! the columns of [`MUSCLE_PARAMETERS`] (`model_runtime::model::muscle_parameter`),
//! zeros for a model whose muscles give none (`HAS_MUSCLE_PARAMETERS` false).
//!
//! Every mistake is reported with the file, line and column, and what to write
//! instead; validation goes on after the first so that all are listed.
//!
//! # Names in the generated code
//!
//! Every name is a snake_case identifier (lower-case letters, digits and `_`,
//! not a Rust keyword, not `_` alone) and unique among its kind (coordinates,
//! inputs, parameters and definitions share one namespace). Beside the name
//! lists (`COORDINATES`, …) the generated module has one module of index
//! constants per kind, named the SCREAMING_SNAKE of the name as written, each
//! with the `doc` of the file:
//!
//! | module | constant | value |
//! |---|---|---|
//! | `q` | `q::PHI` | the index into q (and q̇, τ, the columns of T and C_q) |
//! | `u` | `u::THETA` | the index into u (and u̇, the columns of C_u) |
//! | `param` | `param::L` | the index into `Model::to_array`, `PARAMETERS` |
//! | `body` | `body::ROD` | the index into `BODIES` (its CoM is x[3 b..3 b + 3]) |
//! | `point` | `point::TIP` | the index into `POINTS` (it is at p[3 i..3 i + 3]) |
//! | `constraint` | `constraint::HOLD` | the first row of C of that constraint |
//! | `constraint_row` | `constraint_row::HOLD_X` | one row of C: the constraint's name, `_`, its component |
//! | `muscle` | `muscle::FLEXOR` | the index into `MUSCLES` (and the rows of the muscle kernels) |
//!
//! Upper-casing is one-to-one on such names, so two constants of one module
//! differ whenever their names do; and the rows cannot collide either, since a
//! row constant ends in exactly one `_X`, `_Y` or `_Z` that takes it back to
//! its constraint (`hold_x`'s row x is `HOLD_X_X`, `hold`'s is `HOLD_X`). The
//! first rows and the rows live in two modules so that a constraint named
//! `hold_x` cannot meet the row x of `hold`.
//!
//! The names stay as written everywhere (the fields of `Model`, the name
//! lists, `DESCRIPTION`, the locals of the kernels), with one exception: inside
//! a kernel, a symbol named like one of the kernel's arguments (`m`, `q`, `qd`,
//! `u`, `ud`, `data`, or an output such as `out`, `x`, `g`, `c`) is bound to
//! that name with a suffix (`let u_2 = u[0];`, `let g_2 = m.g;`). A local of
//! the argument's own name would shadow the argument, which the kernel still
//! reads (`u[1]`) or writes (`g[3] = …`) after the bindings.

mod check;
mod raw;

/// "did you mean …?", for names outside the topology file too (the kernels).
pub(crate) use check::{is_keyword, suggest};

use crate::error::{Diagnostic, Error};
use crate::formula::Ast;

/// One of the three body-frame axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x
    X,
    /// y
    Y,
    /// z
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// A declared parameter or input.
#[derive(Clone, Debug, PartialEq)]
pub struct Declared {
    /// Its name (a snake_case identifier).
    pub name: String,
    /// What it means.
    pub doc: String,
    /// Its unit, as written (may be empty).
    pub unit: String,
    /// Its default value, if the file gives one.
    pub default: Option<f64>,
}

/// The direction of a joint step in the frame built so far: one of its
/// axes, or any unit vector (normalised by validation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Direction {
    /// One of the frame's axes, written `"x"`, `"y"` or `"z"`.
    Axis(Axis),
    /// A unit vector, written `[ax, ay, az]` (a URDF `<axis xyz>`).
    Unit([f64; 3]),
}

impl Direction {
    /// The direction as a unit vector of the frame.
    pub fn vector(self) -> [f64; 3] {
        match self {
            Direction::Axis(a) => {
                let mut v = [0.0; 3];
                v[a.index()] = 1.0;
                v
            }
            Direction::Unit(v) => v,
        }
    }
}

/// What a joint step does with its coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Motion {
    /// Turns the frame about the direction by the coordinate's angle (a revolute joint).
    Rotation,
    /// Moves the frame's origin along the direction by the coordinate's length (a prismatic joint).
    Translation,
}

/// A generalized coordinate: the one joint step it drives.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Its name.
    pub name: String,
    /// Its name as its source knows it (a URDF joint's name, which need not
    /// be an identifier): the generated `COORDINATES` and `model-gen eval`
    /// give it. The name when the file gives none.
    pub label: String,
    /// What it is (may be empty).
    pub doc: String,
    /// Its limits (URDF's `<limit>`): lower and upper position, the largest
    /// effort and speed; infinite where the file gives none.
    pub limits: Limits,
    /// The body whose joint it moves.
    pub body: usize,
    /// The position of its step in that body's `steps`.
    pub step: usize,
    /// The direction of that step.
    pub axis: Direction,
    /// Whether it turns or slides.
    pub motion: Motion,
}

/// A coordinate's limits, infinite where none is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// The lower position limit \[rad or m\] (−∞ for none).
    pub lower: f64,
    /// The upper position limit (+∞ for none).
    pub upper: f64,
    /// The largest effort \[N·m or N\] (+∞ for none).
    pub effort: f64,
    /// The largest speed \[rad/s or m/s\] (+∞ for none).
    pub velocity: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { lower: f64::NEG_INFINITY, upper: f64::INFINITY, effort: f64::INFINITY, velocity: f64::INFINITY }
    }
}

/// One step of a joint: a rotation about, or a translation along, a
/// direction of the frame built so far, by a coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The direction.
    pub axis: Direction,
    /// Whether it turns or slides.
    pub motion: Motion,
    /// The coordinate that gives the angle or the length.
    pub coordinate: usize,
}

/// Rotational inertia about the CoM (symmetric), in the body frame or in an
/// inertial frame turned from it by `rpy`.
#[derive(Clone, Debug, PartialEq)]
pub struct Inertia {
    /// I_xx, I_yy, I_zz, I_xy, I_xz, I_yz.
    pub entries: [Ast; 6],
    /// The inertial frame's roll, pitch and yaw in the body frame
    /// (R = R_z(yaw) R_y(pitch) R_x(roll), URDF's `<inertial><origin rpy>`),
    /// `None` when the entries are in the body frame. The body-frame inertia
    /// is R I Rᵀ.
    pub rpy: Option<[Ast; 3]>,
}

impl Inertia {
    /// The (row, column) entry of the symmetric matrix.
    pub fn entry(&self, r: usize, c: usize) -> &Ast {
        let k = match (r.min(c), r.max(c)) {
            (0, 0) => 0,
            (1, 1) => 1,
            (2, 2) => 2,
            (0, 1) => 3,
            (0, 2) => 4,
            _ => 5,
        };
        &self.entries[k]
    }
}

/// A rigid body.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Its name.
    pub name: String,
    /// Its name as its source knows it (a URDF link's name): the generated
    /// `BODIES` and `model-gen eval`'s frames give it. The name when the file gives none.
    pub label: String,
    /// What it is.
    pub doc: String,
    /// The parent body, `None` for ground.
    pub parent: Option<usize>,
    /// The joint point in the parent's frame.
    pub joint: [Ast; 3],
    /// A fixed rotation of the joint frame from the parent's, as roll, pitch
    /// and yaw (R_z(yaw) R_y(pitch) R_x(roll), URDF's `<origin rpy>`), applied
    /// before the steps; `None` for none.
    pub orientation: Option<[Ast; 3]>,
    /// The steps of the joint, applied in order: its rotations as written,
    /// then its translations.
    pub steps: Vec<Step>,
    /// The CoM in the body's frame.
    pub com: [Ast; 3],
    /// The mass.
    pub mass: Ast,
    /// The rotational inertia, if given.
    pub inertia: Option<Inertia>,
}

/// A named point on a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// The body it is fixed to.
    pub body: usize,
    /// Its position in the body's frame.
    pub at: [Ast; 3],
}

/// A point of a muscle path, fixed in a body.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// The body it is fixed to, `None` for ground.
    pub body: Option<usize>,
    /// `Some(k)`: fixed in the body's intermediate frame after its first `k`
    /// steps only (`after = "<coordinate>"`), not in the body frame.
    pub after: Option<usize>,
    /// Its position in the body's frame (in the world frame for ground).
    pub at: [Ast; 3],
}

/// A muscle-tendon path: straight segments through fixed points.
#[derive(Clone, Debug, PartialEq)]
pub struct Muscle {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// Its points, origin first and insertion last (at least two).
    pub path: Vec<PathPoint>,
    /// Its Hill-type parameters, formulas of the parameters, in the column
    /// order of [`MUSCLE_PARAMETERS`]: all four or none.
    pub parameters: Option<[Ast; 4]>,
}

/// The keys of a muscle's parameters in the file, in the column order of the
/// `muscle_parameters` kernel (that of `model_runtime::model::muscle_parameter`).
pub const MUSCLE_PARAMETERS: [&str; 4] = ["max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle"];

impl Topology {
    /// Whether every muscle has its parameters (true for a model without muscles).
    pub fn has_muscle_parameters(&self) -> bool {
        self.muscles.iter().all(|m| m.parameters.is_some())
    }
}

/// What a constrained point is held at.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A world position given by formulas of parameters and inputs.
    Formula([Ast; 3]),
    /// Another named point (a loop closure).
    Point(usize),
}

/// A constraint `point − target = 0` on some world components.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// Its name.
    pub name: String,
    /// What it is.
    pub doc: String,
    /// The constrained point.
    pub point: usize,
    /// Where it is held.
    pub target: Target,
    /// The world components constrained (0 = x, 1 = y, 2 = z), in order.
    pub components: Vec<usize>,
}

/// A validated model: every name resolved, bodies ordered, formulas parsed.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// The model's name (a snake_case identifier).
    pub name: String,
    /// What it models.
    pub doc: String,
    /// The file it came from, as named to the generator.
    pub source_name: String,
    /// FNV-1a 64-bit hash of the file's bytes.
    pub source_hash: u64,
    /// Parameters, in file order.
    pub parameters: Vec<Declared>,
    /// Inputs, in file order.
    pub inputs: Vec<Declared>,
    /// Coordinates, in the order of the `coordinates` list.
    pub coordinates: Vec<Coordinate>,
    /// Definitions, each after those it uses.
    pub definitions: Vec<(String, Ast)>,
    /// The gravity vector (zero if not given).
    pub gravity: [Ast; 3],
    /// Bodies, in file order.
    pub bodies: Vec<Body>,
    /// Body indices with every parent before its children.
    pub order: Vec<usize>,
    /// Named points, in file order.
    pub points: Vec<Point>,
    /// Constraints, in file order.
    pub constraints: Vec<Constraint>,
    /// Muscle paths, in file order.
    pub muscles: Vec<Muscle>,
}

impl Topology {
    /// Reads and validates a topology from its text: a topology file (TOML),
    /// or a URDF (text whose first non-blank character is `<`, which no TOML
    /// file starts with; see [`crate::urdf`]). `file` names it in diagnostics
    /// and in the generated header.
    pub fn parse(file: &str, source: &str) -> Result<Topology, Error> {
        if source.trim_start().starts_with('<') {
            return crate::urdf::to_topology(file, source);
        }
        Topology::parse_toml(file, source)
    }

    /// Reads and validates a topology file (TOML).
    pub fn parse_toml(file: &str, source: &str) -> Result<Topology, Error> {
        let raw: raw::RawFile = match toml::from_str(source) {
            Ok(r) => r,
            Err(e) => {
                let span = e.span().unwrap_or(0..0);
                let msg = e.message().trim().to_owned();
                let mut d = Diagnostic::new(file, source, span, msg.clone());
                if let Some(h) = check::toml_help(&msg) {
                    d = d.with_help(h);
                }
                return Err(Error::Invalid(vec![d]));
            }
        };
        let mut c = check::Checker::new(file, source);
        let topo = c.check(raw);
        match topo {
            Some(t) if c.errors.is_empty() => Ok(Topology { source_hash: fnv1a64(source.as_bytes()), ..t }),
            _ => Err(Error::Invalid(c.errors)),
        }
    }

    /// The number of constraint equations.
    pub fn constraint_rows(&self) -> usize {
        self.constraints.iter().map(|c| c.components.len()).sum()
    }

    /// The coordinates that move body `b`: those of its joint and of all its ancestors, root first.
    pub fn chain(&self, b: usize) -> Vec<usize> {
        let mut bodies = vec![b];
        while let Some(p) = self.bodies[*bodies.last().unwrap_or(&b)].parent {
            bodies.push(p);
        }
        bodies.iter().rev().flat_map(|&k| self.bodies[k].steps.iter().map(|r| r.coordinate)).collect()
    }
}

/// FNV-1a, 64 bit: the hash named in generated headers.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

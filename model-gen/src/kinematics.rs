//! The TMT quantities of a topology, derived symbolically.
//!
//! For every body b (thesis ch. 4 §2.3, spec §1), walking the tree from the ground:
//!
//! ```text
//! R_b = R_parent · R_a1(q_i) · R_a2(q_j) ⋯        rotation chain (thesis eq. 1, A-1, A-2)
//! O_b = O_parent + R_parent · joint_b             joint point
//! x_b = O_b + R_b · com_b                         CoM (eq. 2–7, A-3)
//! ```
//!
//! and from those, with q̇ the rates and the time derivatives taken at q̈ = 0
//! (the convective parts) along the tree, Ṙ_b = \[ω_b\]× R_b:
//!
//! ```text
//! ω_b = ω_parent + Σ a_i q̇_i                      a_i the world axis of coordinate i
//! α_b = α_parent + Σ (ω_i⁻ × a_i) q̇_i             ω_i⁻ the angular velocity of the frame a_i is fixed in
//! p̈ = ä_O + α_b × r + ω_b × (ω_b × r)             any point p = O_b + r of body b, r = R_b · local
//! ```
//!
//! This is the directional derivative d/dt = Σ q̇_i ∂/∂q_i applied twice to
//! the positions, taken on the frames rather than on the expanded entries (it
//! forms no third-order tensor, and costs a few products per point), so
//!
//! ```text
//! T = ∂x/∂q                                       (eq. 10, 17; symbolic differentiation)
//! g = (∂(T q̇)/∂q) q̇ = ẍ at q̈ = 0                  ẍ = T q̈ + g
//! C = point − target(u),  C_q = ∂C/∂q,  C_u = ∂C/∂u        (eq. 23–27, 39, A-5)
//! (∂(C_q q̇)/∂q) q̇ = p̈ (− p̈ of a target point)
//! bias = d²C/dt² at q̈ = ü = 0 = (∂(C_q q̇)/∂q) q̇ − D_u(D_u target)   (eq. 22; D_u the time derivative of the formula)
//! M̄ = Tᵀ M T + Σ J_bᵀ I_b J_b                     (eq. 10, 19; J_b body-frame angular velocity Jacobian)
//! Q_g = Tᵀ f,  f = m_b · gravity                  (eq. 9, 12)
//! V = −Σ_b m_b gravity · x_b                      so that Q_g = −∂V/∂q  (eq. 14, 18)
//! K_g = ∂Q_g/∂q = −∂²V/∂q²                        (symmetric; differentiated for i ≤ j, mirrored)
//! h = Tᵀ M g + Σ J_bᵀ (I_b α̃_b + ω̃_b × I_b ω̃_b)   so that M̄ q̈ + h = Q  (eq. 20–21; ~ body frame)
//! l = Σ_k |p_{k+1} − p_k|                         muscle length over its path points (world frame)
//! r = −∂l/∂q,  ∂r/∂q                              moment arms (positive: tension drives q positive); symmetric
//! ```
//!
//! The world axis of coordinate i is the column a of the frame in which its
//! elementary rotation about axis a is applied.

use crate::diff::TimeDerivative;
use crate::expr::{Arena, ExprId, SymbolId, SymbolKind};
use crate::formula::{Ast, Func};
use crate::hash::FxHashMap;
use crate::topology::{Axis, Direction, Motion, PathPoint, Target, Topology};

/// The symbols of a model, by role, in declaration order.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    /// Parameters.
    pub params: Vec<SymbolId>,
    /// Coordinates q.
    pub q: Vec<SymbolId>,
    /// Rates q̇.
    pub qd: Vec<SymbolId>,
    /// Accelerations q̈ (the inverse dynamics' argument).
    pub qdd: Vec<SymbolId>,
    /// Generalized forces τ (the forward dynamics' argument).
    pub tau: Vec<SymbolId>,
    /// Inputs u.
    pub u: Vec<SymbolId>,
    /// Input rates u̇.
    pub ud: Vec<SymbolId>,
}

/// A 3×3 matrix of expressions, row-major.
pub type Mat3 = [[ExprId; 3]; 3];

/// Every derived quantity, as expressions in one arena. Matrices are row-major
/// and flat (`rows × cols`).
#[derive(Clone, Debug)]
pub struct Derived {
    /// The arena that holds all expressions.
    pub arena: Arena,
    /// The symbols.
    pub syms: Symbols,
    /// R_b of every body (file order).
    pub rotations: Vec<Mat3>,
    /// O_b, the world position of every body's joint point.
    pub origins: Vec<[ExprId; 3]>,
    /// The world axis of every coordinate.
    pub axes: Vec<[ExprId; 3]>,
    /// x: CoM positions, 3 per body.
    pub com: Vec<ExprId>,
    /// T = ∂x/∂q, (3·bodies) × nq.
    pub com_jacobian: Vec<ExprId>,
    /// g = (∂(T q̇)/∂q) q̇.
    pub com_convective: Vec<ExprId>,
    /// Named points, 3 per point.
    pub points: Vec<ExprId>,
    /// Their Jacobians, (3·points) × nq.
    pub point_jacobian: Vec<ExprId>,
    /// Their convective accelerations.
    pub point_convective: Vec<ExprId>,
    /// The bodies that have rotational inertia, in file order.
    pub inertial_bodies: Vec<usize>,
    /// World angular velocity Jacobians of those bodies, (3·inertial) × nq.
    pub angular_jacobian: Vec<ExprId>,
    /// Their convective angular accelerations (∂(J_ω q̇)/∂q) q̇.
    pub angular_convective: Vec<ExprId>,
    /// C(q, u).
    pub constraints: Vec<ExprId>,
    /// C_q, nc × nq.
    pub constraint_jacobian: Vec<ExprId>,
    /// (∂(C_q q̇)/∂q) q̇.
    pub constraint_convective: Vec<ExprId>,
    /// C_u, nc × nu.
    pub constraint_input_jacobian: Vec<ExprId>,
    /// d²C/dt² at q̈ = 0, ü = 0.
    pub constraint_bias: Vec<ExprId>,
    /// M̄, nq × nq.
    pub mass_matrix: Vec<ExprId>,
    /// Q_g = Tᵀ f.
    pub gravity: Vec<ExprId>,
    /// V = −Σ_b m_b gravity · x_b, the potential of gravity: Q_g = −∂V/∂q (thesis eq. 14, 18).
    pub potential_energy: ExprId,
    /// K_g = ∂Q_g/∂q = −∂²V/∂q², nq × nq, symmetric: the geometric stiffness of gravity.
    pub gravity_stiffness: Vec<ExprId>,
    /// h, the velocity-dependent generalized inertial force.
    pub inertial_bias: Vec<ExprId>,
    /// l(q), the length of every muscle path.
    pub muscle_lengths: Vec<ExprId>,
    /// r = −∂l/∂q, nm × nq: the moment arms.
    pub muscle_moment_arms: Vec<ExprId>,
    /// ∂r/∂q, nm × nq × nq, symmetric in its last two indices.
    pub muscle_moment_arm_derivatives: Vec<ExprId>,
    /// nm × 4: the muscles' parameters in the order of `topology::MUSCLE_PARAMETERS`,
    /// zero where the file gives none.
    pub muscle_parameters: Vec<ExprId>,
    /// Which expressions the mass properties were taken from, and why.
    pub choices: Vec<Choice>,
    /// τ = M̄ q̈ + h − Q_g by the RNEA ([`crate::recursive`]), in q, q̇, q̈.
    pub inverse_dynamics: Vec<ExprId>,
    /// M̄ by the cheaper of the CRBA and the RNEA at unit accelerations, nq × nq.
    pub recursive_mass_matrix: Vec<ExprId>,
    /// M̄ by the CRBA ([`crate::recursive`]), nq × nq, whether taken or not.
    pub crba_mass_matrix: Vec<ExprId>,
    /// M̄ by the RNEA at unit accelerations, nq × nq, whether taken or not.
    pub unit_mass_matrix: Vec<ExprId>,
    /// h − Q_g by the RNEA at q̈ = 0: the bias of the equations of motion.
    pub bias: Vec<ExprId>,
    /// −Q_g by the RNEA at q̇ = q̈ = 0.
    pub gravity_torque: Vec<ExprId>,
    /// q̈ = M̄⁻¹ (τ − h + Q_g), by the sparse Lᵀ D L factorisation of M̄, in q, q̇, τ;
    /// `Err(i)` when coordinate i moves no mass or inertia (M̄ singular at every q).
    pub forward_dynamics: Result<Vec<ExprId>, usize>,
    /// The frame Jacobians of every body, world (Pinocchio's `WORLD`), NB × 6 × nq.
    pub frame_jacobians_world: Vec<ExprId>,
    /// The frame Jacobians of every body, local (Pinocchio's `LOCAL`), NB × 6 × nq.
    pub frame_jacobians_local: Vec<ExprId>,
}

/// Above this many coordinates the TMT method's M̄, h and Q_g are not
/// derived at all: their expressions grow as the cube of the coordinates and
/// the recursive ones (`crate::recursive`) as their square or slower, and of
/// the models measured (model-gen/README.md, "Which algorithm") the TMT ones
/// were the cheaper only for the smallest (the pendulums); at 16 coordinates
/// the chain's TMT M̄ costs 2.4 times the recursive one.
pub const TMT_LIMIT: usize = 16;

/// The choice between the TMT and the recursive expressions of one quantity.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Choice {
    /// `mass_matrix`, `inertial_bias` or `generalized_gravity`.
    pub quantity: &'static str,
    /// The operations of the TMT expressions (`None`: not derived, above [`TMT_LIMIT`]).
    pub tmt_ops: Option<usize>,
    /// The operations of the recursive ones.
    pub recursive_ops: usize,
    /// Which recursive algorithm gave them: `RNEA` (h and Q_g), and for M̄ the
    /// cheaper of `CRBA` and `unit-vector RNEA` ([`crate::recursive`]).
    pub recursive: &'static str,
    /// Every recursive algorithm weighed, with its operations: the one taken
    /// first, then those passed over.
    pub candidates: Vec<(&'static str, usize)>,
    /// Whether the TMT expressions were taken (the cheaper, or as cheap).
    pub tmt: bool,
}

struct Lowering {
    arena: Arena,
    names: FxHashMap<String, ExprId>,
}

impl Lowering {
    fn lower(&mut self, ast: &Ast) -> ExprId {
        match ast {
            Ast::Num(v) => self.arena.num(*v),
            Ast::Name(n, _) => *self.names.get(n).unwrap_or_else(|| unreachable!("names are resolved by validation: `{n}`")),
            Ast::Neg(x) => {
                let x = self.lower(x);
                self.arena.neg(x)
            }
            Ast::Add(x, y) | Ast::Sub(x, y) | Ast::Mul(x, y) | Ast::Div(x, y) => {
                let (lx, ly) = (self.lower(x), self.lower(y));
                let a = &mut self.arena;
                match ast {
                    Ast::Add(..) => a.add2(lx, ly),
                    Ast::Sub(..) => a.sub(lx, ly),
                    Ast::Mul(..) => a.mul2(lx, ly),
                    _ => a.div(lx, ly),
                }
            }
            Ast::Pow(x, n) => {
                let x = self.lower(x);
                self.arena.pow(x, *n)
            }
            Ast::Call(f, x) => {
                let x = self.lower(x);
                match f {
                    Func::Sin => self.arena.sin(x),
                    Func::Cos => self.arena.cos(x),
                    Func::Sqrt => self.arena.sqrt(x),
                }
            }
        }
    }

    fn lower3(&mut self, v: &[Ast; 3]) -> [ExprId; 3] {
        [self.lower(&v[0]), self.lower(&v[1]), self.lower(&v[2])]
    }
}

pub(crate) fn identity(a: &Arena) -> Mat3 {
    let (z, o) = (a.zero(), a.one());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// The elementary rotation about `axis` by the angle with sine `s` and cosine `c` (thesis eq. 1).
pub(crate) fn elementary(a: &mut Arena, axis: Axis, s: ExprId, c: ExprId) -> Mat3 {
    let (z, o) = (a.zero(), a.one());
    let ms = a.neg(s);
    match axis {
        Axis::X => [[o, z, z], [z, c, ms], [z, s, c]],
        Axis::Y => [[c, z, s], [z, o, z], [ms, z, c]],
        Axis::Z => [[c, ms, z], [s, c, z], [z, z, o]],
    }
}

/// The rotation of a step about `dir` by the angle with sine `s` and cosine
/// `c`: elementary about an axis of the frame (a unit vector along minus an
/// axis is the elementary rotation by −q), otherwise Rodrigues' formula
/// R = c I + s \[a\]× + (1 − c) a aᵀ (Murray, Li & Sastry 1994, eq. 2.14).
pub(crate) fn step_rotation(a: &mut Arena, dir: Direction, s: ExprId, c: ExprId) -> Mat3 {
    let v = match dir {
        Direction::Axis(axis) => return elementary(a, axis, s, c),
        Direction::Unit(v) => v,
    };
    let along = [Axis::X, Axis::Y, Axis::Z].into_iter().find(|x| v[x.index()] == -1.0);
    if let Some(axis) = along {
        let ms = a.neg(s);
        return elementary(a, axis, ms, c);
    }
    let one = a.one();
    let versine = a.sub(one, c);
    let mut r = identity(a);
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let outer = a.num(v[i] * v[j]);
            let mut terms = vec![a.mul2(versine, outer)];
            if i == j {
                terms.push(c);
            } else {
                // [a]×_ij = −ε_ijk a_k: +a_k for (i, j, k) cyclic, −a_k otherwise.
                let k = 3 - i - j;
                let sign = if (j + 3 - i) % 3 == 1 { -1.0 } else { 1.0 };
                let coef = a.num(sign * v[k]);
                terms.push(a.mul2(coef, s));
            }
            *e = a.add(&terms);
        }
    }
    r
}

/// The fixed rotation of roll, pitch and yaw about the fixed axes x, y, z:
/// R = R_z(yaw) R_y(pitch) R_x(roll) (the URDF convention, ROS REP 103).
///
/// Of angles that are numbers, the entries within 2⁻⁵³ of 0 or ±1 are taken
/// as 0 or ±1: π/2 is not exactly π/2 in floating point, and cos(π/2) =
/// 6.1e-17 would make every product by the matrix dense, for a difference
/// below the rounding of the sums it enters (half an ulp of 1 is 2⁻⁵³).
pub(crate) fn roll_pitch_yaw(a: &mut Arena, rpy: &[ExprId; 3]) -> Mat3 {
    if let [Some(roll), Some(pitch), Some(yaw)] = rpy.map(|e| a.as_const(e)) {
        let e = |axis: usize, t: f64| -> [[f64; 3]; 3] {
            let (s, c) = t.sin_cos();
            match axis {
                0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
                1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
                _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            }
        };
        let mul = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
            std::array::from_fn(|i| std::array::from_fn(|j| x[i][0] * y[0][j] + x[i][1] * y[1][j] + x[i][2] * y[2][j]))
        };
        let r = mul(mul(e(2, yaw), e(1, pitch)), e(0, roll));
        let snap = |v: f64| -> f64 {
            const HALF_ULP: f64 = f64::EPSILON / 2.0;
            if v.abs() <= HALF_ULP {
                0.0
            } else if (v.abs() - 1.0).abs() <= HALF_ULP {
                v.signum()
            } else {
                v
            }
        };
        return r.map(|row| row.map(|v| a.num(snap(v))));
    }
    let mut r = identity(a);
    for (axis, angle) in [(Axis::Z, rpy[2]), (Axis::Y, rpy[1]), (Axis::X, rpy[0])] {
        if a.as_const(angle) == Some(0.0) {
            continue;
        }
        let (s, c) = (a.sin(angle), a.cos(angle));
        let e = elementary(a, axis, s, c);
        r = matmul(a, &r, &e);
    }
    r
}

/// The world direction of a step in the frame `r`: a column of `r` for an
/// axis, `r v` for a unit vector.
fn world_direction(a: &mut Arena, r: &Mat3, dir: Direction) -> [ExprId; 3] {
    match dir {
        Direction::Axis(axis) => {
            let k = axis.index();
            [r[0][k], r[1][k], r[2][k]]
        }
        Direction::Unit(v) => {
            let v = v.map(|x| a.num(x));
            matvec(a, r, &v)
        }
    }
}

/// Sᵀ v for the direction `dir`: a row of S for an axis.
fn transposed_times(a: &mut Arena, s: &Mat3, dir: Direction) -> [ExprId; 3] {
    match dir {
        Direction::Axis(axis) => s[axis.index()],
        Direction::Unit(v) => {
            let v = v.map(|x| a.num(x));
            matvec(a, &transpose(s), &v)
        }
    }
}

pub(crate) fn matmul(a: &mut Arena, x: &Mat3, y: &Mat3) -> Mat3 {
    let mut r = identity(a);
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let terms = [a.mul2(x[i][0], y[0][j]), a.mul2(x[i][1], y[1][j]), a.mul2(x[i][2], y[2][j])];
            *e = a.add(&terms);
        }
    }
    r
}

pub(crate) fn matvec(a: &mut Arena, m: &Mat3, v: &[ExprId; 3]) -> [ExprId; 3] {
    let mut out = [a.zero(); 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = a.dot(&m[i], v);
    }
    out
}

pub(crate) fn add3(a: &mut Arena, x: &[ExprId; 3], y: &[ExprId; 3]) -> [ExprId; 3] {
    [a.add2(x[0], y[0]), a.add2(x[1], y[1]), a.add2(x[2], y[2])]
}

pub(crate) fn cross(a: &mut Arena, x: &[ExprId; 3], y: &[ExprId; 3]) -> [ExprId; 3] {
    let mut out = [a.zero(); 3];
    for (i, o) in out.iter_mut().enumerate() {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = a.mul2(x[j], y[k]);
        let m = a.mul2(x[k], y[j]);
        *o = a.sub(p, m);
    }
    out
}

/// ∂v/∂s for every entry of `v` and every symbol of `vars`, row-major.
fn jacobian(a: &mut Arena, v: &[ExprId], vars: &[SymbolId]) -> Vec<ExprId> {
    let mut out = Vec::with_capacity(v.len() * vars.len());
    for &e in v {
        for &s in vars {
            out.push(a.diff(e, s));
        }
    }
    out
}

const XYZ: [&str; 3] = ["x", "y", "z"];

/// Derives every quantity of the module docs for `topo`.
pub fn derive(topo: &Topology) -> Derived {
    let mut low = Lowering { arena: Arena::new(), names: FxHashMap::default() };
    let syms = declare_symbols(topo, &mut low);
    let nb = topo.bodies.len();
    let nq = topo.coordinates.len();
    let ident = identity(&low.arena);
    let zero3 = [low.arena.zero(); 3];
    let qd_e: Vec<ExprId> = syms.qd.iter().map(|&s| low.arena.sym(s)).collect();

    // The tree, from the ground: frames, angular velocities and convective
    // accelerations (α_b, and ä_O of each joint point).
    let mut rotations: Vec<Mat3> = vec![ident; nb];
    let mut origins: Vec<[ExprId; 3]> = vec![zero3; nb];
    let mut omega: Vec<[ExprId; 3]> = vec![zero3; nb];
    let mut alpha: Vec<[ExprId; 3]> = vec![zero3; nb];
    let mut origin_acc: Vec<[ExprId; 3]> = vec![zero3; nb];
    let mut axes: Vec<[ExprId; 3]> = vec![zero3; nq];
    // The rotation matrix of every rotation coordinate (identity for a
    // translation), and every body's fixed orientation, for the body-frame axes.
    let mut elem: Vec<Mat3> = vec![ident; nq];
    let mut fixed: Vec<Option<Mat3>> = vec![None; nb];
    // partial[b][k]: the frame and origin of body b after its first k steps (k = 0: the joint frame).
    let mut partial: Vec<Vec<(Mat3, [ExprId; 3])>> = vec![Vec::new(); nb];
    let mut joints: Vec<[ExprId; 3]> = vec![zero3; nb];
    for &b in &topo.order {
        let body = &topo.bodies[b];
        let parent = body.parent.map(|p| (rotations[p], origins[p], omega[p], alpha[p], origin_acc[p]));
        let (r_parent, o_parent, w_parent, al_parent, acc_parent) = parent.unwrap_or((ident, zero3, zero3, zero3, zero3));
        let joint = low.lower3(&body.joint);
        joints[b] = joint;
        let orientation = body.orientation.as_ref().map(|rpy| low.lower3(rpy));
        let a = &mut low.arena;
        let offset = matvec(a, &r_parent, &joint);
        let mut o = add3(a, &o_parent, &offset);
        let mut acc = point_acceleration(a, &acc_parent, &w_parent, &al_parent, &offset);
        let (mut r, mut w, mut al) = (r_parent, w_parent, al_parent);
        if let Some(rpy) = orientation {
            let turn = roll_pitch_yaw(a, &rpy);
            r = matmul(a, &r, &turn);
            fixed[b] = Some(turn);
        }
        partial[b].push((r, o));
        for step in &body.steps {
            let i = step.coordinate;
            let axis = world_direction(a, &r, step.axis);
            axes[i] = axis;
            let q = a.sym(syms.q[i]);
            match step.motion {
                Motion::Rotation => {
                    // α += (ω × a_i) q̇_i with ω the frame's angular velocity before this rotation.
                    let turning = cross(a, &w, &axis);
                    let turning = scale3(a, &turning, qd_e[i]);
                    al = add3(a, &al, &turning);
                    let spin = scale3(a, &axis, qd_e[i]);
                    w = add3(a, &w, &spin);
                    let (s, c) = (a.sin(q), a.cos(q));
                    elem[i] = step_rotation(a, step.axis, s, c);
                    r = matmul(a, &r, &elem[i]);
                }
                Motion::Translation => {
                    // o += d q_i along the world direction d, fixed in a frame that
                    // turns with ω: ä_O gains α × d q + ω × (ω × d q) + 2 ω × d q̇.
                    let slide = scale3(a, &axis, q);
                    acc = point_acceleration(a, &acc, &w, &al, &slide);
                    let coriolis = cross(a, &w, &axis);
                    let two = a.num(2.0);
                    let rate = a.mul2(two, qd_e[i]);
                    let coriolis = scale3(a, &coriolis, rate);
                    acc = add3(a, &acc, &coriolis);
                    o = add3(a, &o, &slide);
                }
            }
            partial[b].push((r, o));
        }
        for (i, row) in r.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                a.set_hint(e, format!("r_{}_{i}{j}", body.name));
            }
        }
        for k in 0..3 {
            a.set_hint(o[k], format!("{}_origin_{}", body.name, XYZ[k]));
            a.set_hint(w[k], format!("omega_{}_{}", body.name, XYZ[k]));
            a.set_hint(al[k], format!("alpha_{}_{}", body.name, XYZ[k]));
        }
        rotations[b] = r;
        origins[b] = o;
        origin_acc[b] = acc;
        omega[b] = w;
        alpha[b] = al;
    }

    // A point of body b at `local` in its frame: its position and its convective acceleration.
    let attached = |low: &mut Lowering, b: usize, local: &[Ast; 3], name: &str| {
        let local = low.lower3(local);
        let a = &mut low.arena;
        let r = matvec(a, &rotations[b], &local);
        let x = add3(a, &origins[b], &r);
        let acc = point_acceleration(a, &origin_acc[b], &omega[b], &alpha[b], &r);
        for k in 0..3 {
            a.set_hint(x[k], format!("{name}_{}", XYZ[k]));
        }
        (x, acc)
    };
    let mut com = Vec::with_capacity(3 * nb);
    let mut com_convective = Vec::with_capacity(3 * nb);
    for (b, body) in topo.bodies.iter().enumerate() {
        let (x, acc) = attached(&mut low, b, &body.com, &format!("com_{}", body.name));
        com.extend_from_slice(&x);
        com_convective.extend_from_slice(&acc);
    }
    let mut points = Vec::with_capacity(3 * topo.points.len());
    let mut point_convective = Vec::with_capacity(3 * topo.points.len());
    for p in &topo.points {
        let (x, acc) = attached(&mut low, p.body, &p.at, &p.name);
        points.extend_from_slice(&x);
        point_convective.extend_from_slice(&acc);
    }
    let masses: Vec<ExprId> = topo.bodies.iter().map(|b| low.lower(&b.mass)).collect();
    let coms: Vec<[ExprId; 3]> = topo.bodies.iter().map(|b| low.lower3(&b.com)).collect();

    // Muscle paths: l = Σ_k |p_{k+1} − p_k| over the path points in the world
    // frame; two consecutive points of one body are a segment of fixed length,
    // taken in that body's frame.
    let mut muscle_lengths = Vec::with_capacity(topo.muscles.len());
    for m in &topo.muscles {
        let mut local = Vec::with_capacity(m.path.len());
        let mut world = Vec::with_capacity(m.path.len());
        for p in &m.path {
            let at = low.lower3(&p.at);
            local.push(at);
            world.push(match p.body {
                None => at,
                Some(b) => {
                    let a = &mut low.arena;
                    let (frame, origin) = match p.after {
                        Some(k) => (&partial[b][k].0, &partial[b][k].1),
                        None => (&rotations[b], &origins[b]),
                    };
                    let r = matvec(a, frame, &at);
                    add3(a, origin, &r)
                }
            });
        }
        let a = &mut low.arena;
        let frame = |p: &PathPoint| (p.body, p.after.filter(|&k| p.body.is_some_and(|b| k < topo.bodies[b].steps.len())));
        let segments: Vec<ExprId> = (1..m.path.len())
            .map(|k| {
                let same = frame(&m.path[k]) == frame(&m.path[k - 1]);
                let (x, y) = if same { (&local[k - 1], &local[k]) } else { (&world[k - 1], &world[k]) };
                let d = [a.sub(y[0], x[0]), a.sub(y[1], x[1]), a.sub(y[2], x[2])];
                let squared = a.dot(&d, &d);
                a.sqrt(squared)
            })
            .collect();
        muscle_lengths.push(a.add(&segments));
    }
    let mut muscle_parameters = Vec::with_capacity(4 * topo.muscles.len());
    for m in &topo.muscles {
        match &m.parameters {
            Some(p) => muscle_parameters.extend(p.iter().map(|f| low.lower(f))),
            None => muscle_parameters.extend([low.arena.zero(); 4]),
        }
    }

    // Constraints: C = p − target, its convective term p̈ − p̈_target, and the
    // bias with the inputs moving, where a formula target contributes D_u(D_u target).
    let ud_e: Vec<ExprId> = syms.ud.iter().map(|&s| low.arena.sym(s)).collect();
    let mut du = TimeDerivative::new(syms.u.iter().copied().zip(ud_e.iter().copied()));
    let mut constraints = Vec::new();
    let mut constraint_convective = Vec::new();
    let mut constraint_bias = Vec::new();
    for c in &topo.constraints {
        let (target, target_acc, target_input_acc) = match &c.target {
            Target::Formula(f) => {
                let t = low.lower3(f);
                let a = &mut low.arena;
                let tacc = t.map(|e| {
                    let v = du.apply(a, e);
                    du.apply(a, v)
                });
                (t, zero3, tacc)
            }
            Target::Point(j) => {
                let j = *j;
                (
                    [points[3 * j], points[3 * j + 1], points[3 * j + 2]],
                    [point_convective[3 * j], point_convective[3 * j + 1], point_convective[3 * j + 2]],
                    zero3,
                )
            }
        };
        let a = &mut low.arena;
        for &k in &c.components {
            constraints.push(a.sub(points[3 * c.point + k], target[k]));
            let conv = a.sub(point_convective[3 * c.point + k], target_acc[k]);
            constraint_convective.push(conv);
            constraint_bias.push(a.sub(conv, target_input_acc[k]));
        }
    }

    let gravity_vec = low.lower3(&topo.gravity);
    let inertias: Vec<Option<Mat3>> = topo
        .bodies
        .iter()
        .map(|b| {
            b.inertia.as_ref().map(|i| {
                let mut m = [[low.arena.zero(); 3]; 3];
                for (r, row) in m.iter_mut().enumerate() {
                    for (c, e) in row.iter_mut().enumerate() {
                        *e = low.lower(i.entry(r, c));
                    }
                }
                match &i.rpy {
                    // In the body frame: R I Rᵀ, R the inertial frame's orientation.
                    Some(rpy) => {
                        let rpy = low.lower3(rpy);
                        let a = &mut low.arena;
                        let turn = roll_pitch_yaw(a, &rpy);
                        let turned = matmul(a, &turn, &m);
                        matmul(a, &turned, &transpose(&turn))
                    }
                    None => m,
                }
            })
        })
        .collect();

    let mut a = low.arena;
    let q_e: Vec<ExprId> = syms.q.iter().map(|&s| a.sym(s)).collect();
    let tree = crate::recursive::Tree {
        topo,
        joints,
        fixed: fixed.clone(),
        elem: elem.clone(),
        q: q_e,
        coms,
        masses: masses.clone(),
        inertias: inertias.clone(),
        gravity: gravity_vec,
    };
    let qdd_e: Vec<ExprId> = syms.qdd.iter().map(|&s| a.sym(s)).collect();
    let tau_e: Vec<ExprId> = syms.tau.iter().map(|&s| a.sym(s)).collect();
    let zeros = vec![a.zero(); nq];
    let inverse_dynamics = tree.rnea(&mut a, &qd_e, &qdd_e, true);
    let bias = tree.rnea(&mut a, &qd_e, &zeros, true);
    let gravity_torque = tree.rnea(&mut a, &zeros, &zeros, true);
    // M̄ two recursive ways, the cheaper kept: the unit accelerations pay on short
    // branches (Solo-12: 844 operations against the CRBA's 908), the CRBA on long
    // chains (the Panda: 1414 against 3615).
    let unit_mass_matrix = tree.mass_matrix(&mut a);
    let crba_mass_matrix = tree.crba(&mut a);
    let (unit_ops, crba_ops) = (a.op_count(&unit_mass_matrix), a.op_count(&crba_mass_matrix));
    let (recursive_mass_matrix, mass_matrix_algorithm, passed_over) = if crba_ops <= unit_ops {
        (crba_mass_matrix.clone(), "CRBA", ("unit-vector RNEA", unit_ops))
    } else {
        (unit_mass_matrix.clone(), "unit-vector RNEA", ("CRBA", crba_ops))
    };
    // A point on every coordinate's axis: its body's joint point (rotations come before translations).
    let axis_points: Vec<[ExprId; 3]> = topo.coordinates.iter().map(|c| partial[c.body][0].1).collect();
    let frame_jacobians = crate::recursive::frame_jacobians(&mut a, topo, &rotations, &origins, &axes, &axis_points);
    let com_jacobian = jacobian(&mut a, &com, &syms.q);
    let point_jacobian = jacobian(&mut a, &points, &syms.q);
    let constraint_jacobian = jacobian(&mut a, &constraints, &syms.q);
    let constraint_input_jacobian = jacobian(&mut a, &constraints, &syms.u);

    // Angular velocity Jacobians: world frame (output) and body frame (mass matrix).
    let inertial_bodies: Vec<usize> = (0..nb).filter(|&b| inertias[b].is_some()).collect();
    let mut angular_jacobian = Vec::new();
    let mut angular_convective = Vec::new();
    let mut body_jacobians: Vec<Vec<[ExprId; 3]>> = Vec::new(); // per inertial body, per coordinate
    for &b in &inertial_bodies {
        let chain = topo.chain(b);
        let mut jw = vec![zero3; nq];
        for &i in &chain {
            if topo.coordinates[i].motion == Motion::Rotation {
                jw[i] = axes[i];
            }
        }
        // Body-frame axis of rotation coordinate i: Sᵀ a_i, S the product of
        // the rotations after i (the steps' and the bodies' fixed orientations),
        // walked from the body to the ground.
        let mut jb = vec![zero3; nq];
        let mut s = identity(&a);
        let mut k = Some(b);
        while let Some(body) = k {
            for step in topo.bodies[body].steps.iter().rev() {
                if step.motion == Motion::Rotation {
                    let i = step.coordinate;
                    jb[i] = transposed_times(&mut a, &s, step.axis);
                    s = matmul(&mut a, &elem[i], &s);
                }
            }
            if let Some(turn) = &fixed[body] {
                s = matmul(&mut a, turn, &s);
            }
            k = topo.bodies[body].parent;
        }
        for r in 0..3 {
            for col in &jw {
                angular_jacobian.push(col[r]);
            }
        }
        angular_convective.extend_from_slice(&alpha[b]);
        body_jacobians.push(jb);
    }

    // The TMT terms, where they may be the cheaper (see `TMT_LIMIT`).
    let tmt = (nq <= TMT_LIMIT).then(|| {
        // M̄ = Tᵀ M T + Σ J_bᵀ I J_b, symmetric: computed for i ≤ j.
        let mut mass_matrix = vec![a.zero(); nq * nq];
        for i in 0..nq {
            for j in i..nq {
                let mut terms = Vec::new();
                for b in 0..nb {
                    let col = |k: usize, c: usize| com_jacobian[(3 * b + k) * nq + c];
                    let s: Vec<ExprId> = (0..3).map(|k| a.mul2(col(k, i), col(k, j))).collect();
                    let dot = a.add(&s);
                    terms.push(a.mul2(masses[b], dot));
                }
                for (n, &b) in inertial_bodies.iter().enumerate() {
                    let inertia = inertias[b].unwrap_or_else(|| unreachable!("inertial body"));
                    let (ji, jj) = (body_jacobians[n][i], body_jacobians[n][j]);
                    let ij = matvec(&mut a, &inertia, &jj);
                    terms.push(a.dot(&ji, &ij));
                }
                let e = a.add(&terms);
                mass_matrix[i * nq + j] = e;
                mass_matrix[j * nq + i] = e;
            }
        }

        // Q_g = Σ_b T_bᵀ m_b gravity and h = Σ_b T_bᵀ m_b g_b + Σ J_bᵀ (I α̃ + ω̃ × I ω̃),
        // with ω̃ = J_b q̇ and α̃ = R_bᵀ α_b in the body frame.
        let mut rot_terms: Vec<[ExprId; 3]> = Vec::new();
        for (n, &b) in inertial_bodies.iter().enumerate() {
            let inertia = inertias[b].unwrap_or_else(|| unreachable!("inertial body"));
            let mut w = zero3;
            for (r, wr) in w.iter_mut().enumerate() {
                let terms: Vec<ExprId> = (0..nq).map(|i| a.mul2(body_jacobians[n][i][r], qd_e[i])).collect();
                *wr = a.add(&terms);
            }
            let rt = transpose(&rotations[b]);
            let wdot = matvec(&mut a, &rt, &alpha[b]);
            let iw = matvec(&mut a, &inertia, &w);
            let iwdot = matvec(&mut a, &inertia, &wdot);
            let gyro = cross(&mut a, &w, &iw);
            rot_terms.push(add3(&mut a, &iwdot, &gyro));
        }
        let mut gravity = Vec::with_capacity(nq);
        let mut inertial_bias = Vec::with_capacity(nq);
        for i in 0..nq {
            let (mut gterms, mut hterms) = (Vec::new(), Vec::new());
            for b in 0..nb {
                let col = |k: usize| com_jacobian[(3 * b + k) * nq + i];
                let gs: Vec<ExprId> = (0..3).map(|k| a.mul2(col(k), gravity_vec[k])).collect();
                let hs: Vec<ExprId> = (0..3).map(|k| a.mul2(col(k), com_convective[3 * b + k])).collect();
                let (gd, hd) = (a.add(&gs), a.add(&hs));
                gterms.push(a.mul2(masses[b], gd));
                hterms.push(a.mul2(masses[b], hd));
            }
            for (n, t) in rot_terms.iter().enumerate() {
                hterms.push(a.dot(&body_jacobians[n][i], t));
            }
            gravity.push(a.add(&gterms));
            inertial_bias.push(a.add(&hterms));
        }
        (mass_matrix, inertial_bias, gravity)
    });
    // Per quantity, the TMT expressions or the recursive ones, whichever costs
    // fewer operations (`Arena::op_count`); both are exact, and agree to rounding.
    let recursive_bias = tree.rnea(&mut a, &qd_e, &zeros, false);
    let recursive_gravity: Vec<ExprId> = gravity_torque.iter().map(|&g| a.neg(g)).collect();
    let mut choices = Vec::new();
    let mut choose = |a: &Arena,
                      quantity: &'static str,
                      tmt: Option<Vec<ExprId>>,
                      recursive: Vec<ExprId>,
                      algorithm: &'static str,
                      passed_over: &[(&'static str, usize)]|
     -> Vec<ExprId> {
        let rec_ops = a.op_count(&recursive);
        let candidates = std::iter::once((algorithm, rec_ops)).chain(passed_over.iter().copied()).collect();
        let tmt_ops = tmt.as_ref().map(|t| a.op_count(t));
        let use_tmt = tmt_ops.is_some_and(|t| t <= rec_ops);
        choices.push(Choice { quantity, tmt_ops, recursive_ops: rec_ops, recursive: algorithm, candidates, tmt: use_tmt });
        match tmt {
            Some(t) if use_tmt => t,
            _ => recursive,
        }
    };
    let (tmt_mass, tmt_bias, tmt_gravity) = match tmt {
        Some((m, h, g)) => (Some(m), Some(h), Some(g)),
        None => (None, None, None),
    };
    let mass_matrix = choose(&a, "mass_matrix", tmt_mass, recursive_mass_matrix.clone(), mass_matrix_algorithm, &[passed_over]);
    let inertial_bias = choose(&a, "inertial_bias", tmt_bias, recursive_bias, "RNEA", &[]);
    let gravity = choose(&a, "generalized_gravity", tmt_gravity, recursive_gravity, "RNEA", &[]);
    // Forward dynamics from the cheaper M̄ and the RNEA's bias h − Q_g.
    let rhs: Vec<ExprId> = tau_e.iter().zip(&bias).map(|(&t, &b)| a.sub(t, b)).collect();
    let forward_dynamics = crate::recursive::solve_ltdl(&mut a, &mass_matrix, &tree.coordinate_parents(), &rhs);

    // V = −Σ_b m_b gravity · x_b, and K_g = ∂Q_g/∂q: the Hessian −∂²V/∂q² is
    // symmetric, so ∂Q_g,i/∂q_j is differentiated for i ≤ j and mirrored (the
    // two orders of differentiation would give equal values but not always
    // equal expressions, and so not equal roundings).
    let vterms: Vec<ExprId> = (0..nb)
        .map(|b| {
            let gx = a.dot(&gravity_vec, &com[3 * b..3 * b + 3]);
            a.mul2(masses[b], gx)
        })
        .collect();
    let weight_height = a.add(&vterms);
    let potential_energy = a.neg(weight_height);
    let mut gravity_stiffness = vec![a.zero(); nq * nq];
    for i in 0..nq {
        for j in i..nq {
            let e = a.diff(gravity[i], syms.q[j]);
            gravity_stiffness[i * nq + j] = e;
            gravity_stiffness[j * nq + i] = e;
        }
    }

    // r = −∂l/∂q, and ∂r/∂q differentiated for i ≤ j and mirrored, as K_g.
    let nm = muscle_lengths.len();
    let mut muscle_moment_arms = Vec::with_capacity(nm * nq);
    for &l in &muscle_lengths {
        for &s in &syms.q {
            let dl = a.diff(l, s);
            muscle_moment_arms.push(a.neg(dl));
        }
    }
    let mut muscle_moment_arm_derivatives = vec![a.zero(); nm * nq * nq];
    for m in 0..nm {
        for i in 0..nq {
            for j in i..nq {
                let e = a.diff(muscle_moment_arms[m * nq + i], syms.q[j]);
                muscle_moment_arm_derivatives[(m * nq + i) * nq + j] = e;
                muscle_moment_arm_derivatives[(m * nq + j) * nq + i] = e;
            }
        }
    }

    Derived {
        arena: a,
        syms,
        rotations,
        origins,
        axes,
        com,
        com_jacobian,
        com_convective,
        points,
        point_jacobian,
        point_convective,
        inertial_bodies,
        angular_jacobian,
        angular_convective,
        constraints,
        constraint_jacobian,
        constraint_convective,
        constraint_input_jacobian,
        constraint_bias,
        mass_matrix,
        gravity,
        potential_energy,
        gravity_stiffness,
        inertial_bias,
        muscle_lengths,
        muscle_moment_arms,
        muscle_moment_arm_derivatives,
        muscle_parameters,
        choices,
        inverse_dynamics,
        recursive_mass_matrix,
        crba_mass_matrix,
        unit_mass_matrix,
        bias,
        gravity_torque,
        forward_dynamics,
        frame_jacobians_world: frame_jacobians.world,
        frame_jacobians_local: frame_jacobians.local,
    }
}

/// Declares parameters, coordinates and their rates, inputs and their rates,
/// and lowers the definitions.
fn declare_symbols(topo: &Topology, low: &mut Lowering) -> Symbols {
    let mut syms = Symbols::default();
    for (i, p) in topo.parameters.iter().enumerate() {
        let s = low.arena.symbol(&p.name, SymbolKind::Parameter(i));
        syms.params.push(s);
        let e = low.arena.sym(s);
        low.names.insert(p.name.clone(), e);
    }
    for (i, c) in topo.coordinates.iter().enumerate() {
        syms.q.push(low.arena.symbol(&c.name, SymbolKind::Coordinate(i)));
    }
    for (i, c) in topo.coordinates.iter().enumerate() {
        syms.qd.push(low.arena.symbol(&format!("{}_dot", c.name), SymbolKind::Rate(i)));
    }
    for (i, c) in topo.coordinates.iter().enumerate() {
        syms.qdd.push(low.arena.symbol(&format!("{}_ddot", c.name), SymbolKind::Acceleration(i)));
    }
    for (i, c) in topo.coordinates.iter().enumerate() {
        syms.tau.push(low.arena.symbol(&format!("tau_{}", c.name), SymbolKind::Effort(i)));
    }
    for (i, u) in topo.inputs.iter().enumerate() {
        let s = low.arena.symbol(&u.name, SymbolKind::Input(i));
        syms.u.push(s);
        let e = low.arena.sym(s);
        low.names.insert(u.name.clone(), e);
    }
    for (i, u) in topo.inputs.iter().enumerate() {
        syms.ud.push(low.arena.symbol(&format!("{}_dot", u.name), SymbolKind::InputRate(i)));
    }
    for (name, ast) in &topo.definitions {
        let e = low.lower(ast);
        low.arena.set_hint(e, name.clone());
        low.names.insert(name.clone(), e);
    }
    syms
}

/// The convective acceleration of a point at r from a frame origin with
/// convective acceleration `origin`: ä_O + α × r + ω × (ω × r).
pub(crate) fn point_acceleration(a: &mut Arena, origin: &[ExprId; 3], w: &[ExprId; 3], al: &[ExprId; 3], r: &[ExprId; 3]) -> [ExprId; 3] {
    let tangential = cross(a, al, r);
    let wr = cross(a, w, r);
    let centripetal = cross(a, w, &wr);
    let sum = add3(a, &tangential, &centripetal);
    add3(a, origin, &sum)
}

pub(crate) fn scale3(a: &mut Arena, v: &[ExprId; 3], k: ExprId) -> [ExprId; 3] {
    [a.mul2(v[0], k), a.mul2(v[1], k), a.mul2(v[2], k)]
}

pub(crate) fn transpose(m: &Mat3) -> Mat3 {
    [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]]
}

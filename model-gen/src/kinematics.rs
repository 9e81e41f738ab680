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
//! and from those, with q̇ the rates and D the time derivative at q̈ = 0
//! ([`TimeDerivative`]):
//!
//! ```text
//! T = ∂x/∂q                                       (eq. 10, 17)
//! g = D(D x) = (∂(T q̇)/∂q) q̇                      convective acceleration, ẍ = T q̈ + g
//! C = point − target(u),  C_q = ∂C/∂q,  C_u = ∂C/∂u        (eq. 23–27, 39, A-5)
//! (∂(C_q q̇)/∂q) q̇ = D_q(D_q C),  bias = D(D C) with u moving too (eq. 22)
//! M̄ = Tᵀ M T + Σ J_bᵀ I_b J_b                     (eq. 10, 19; J_b body-frame angular velocity Jacobian)
//! Q_g = Tᵀ f,  f = m_b · gravity                  (eq. 9, 12)
//! h = Tᵀ M g + Σ J_bᵀ (I_b D(ω_b) + ω_b × I_b ω_b)   so that M̄ q̈ + h = Q  (eq. 20–21)
//! ```
//!
//! The world axis of coordinate i is the column a of the frame in which its
//! elementary rotation about axis a is applied.

use std::collections::HashMap;

use crate::diff::TimeDerivative;
use crate::expr::{Arena, ExprId, SymbolId, SymbolKind};
use crate::formula::{Ast, Func};
use crate::topology::{Axis, Target, Topology};

/// The symbols of a model, by role, in declaration order.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    /// Parameters.
    pub params: Vec<SymbolId>,
    /// Coordinates q.
    pub q: Vec<SymbolId>,
    /// Rates q̇.
    pub qd: Vec<SymbolId>,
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
    /// h, the velocity-dependent generalized inertial force.
    pub inertial_bias: Vec<ExprId>,
}

struct Lowering {
    arena: Arena,
    names: HashMap<String, ExprId>,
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

fn identity(a: &Arena) -> Mat3 {
    let (z, o) = (a.zero(), a.one());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// The elementary rotation about `axis` by the angle with sine `s` and cosine `c` (thesis eq. 1).
fn elementary(a: &mut Arena, axis: Axis, s: ExprId, c: ExprId) -> Mat3 {
    let (z, o) = (a.zero(), a.one());
    let ms = a.neg(s);
    match axis {
        Axis::X => [[o, z, z], [z, c, ms], [z, s, c]],
        Axis::Y => [[c, z, s], [z, o, z], [ms, z, c]],
        Axis::Z => [[c, ms, z], [s, c, z], [z, z, o]],
    }
}

fn matmul(a: &mut Arena, x: &Mat3, y: &Mat3) -> Mat3 {
    let mut r = identity(a);
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let terms = [a.mul2(x[i][0], y[0][j]), a.mul2(x[i][1], y[1][j]), a.mul2(x[i][2], y[2][j])];
            *e = a.add(&terms);
        }
    }
    r
}

fn matvec(a: &mut Arena, m: &Mat3, v: &[ExprId; 3]) -> [ExprId; 3] {
    let mut out = [a.zero(); 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = a.dot(&m[i], v);
    }
    out
}

fn add3(a: &mut Arena, x: &[ExprId; 3], y: &[ExprId; 3]) -> [ExprId; 3] {
    [a.add2(x[0], y[0]), a.add2(x[1], y[1]), a.add2(x[2], y[2])]
}

fn cross(a: &mut Arena, x: &[ExprId; 3], y: &[ExprId; 3]) -> [ExprId; 3] {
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
    let mut low = Lowering { arena: Arena::new(), names: HashMap::new() };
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

    let nb = topo.bodies.len();
    let nq = topo.coordinates.len();
    let ident = identity(&low.arena);
    let zero3 = [low.arena.zero(); 3];
    let mut rotations: Vec<Mat3> = vec![ident; nb];
    let mut origins: Vec<[ExprId; 3]> = vec![zero3; nb];
    let mut axes: Vec<[ExprId; 3]> = vec![zero3; nq];
    // The elementary rotation matrix of every coordinate, for the body-frame axes.
    let mut elem: Vec<Mat3> = vec![ident; nq];

    for &b in &topo.order {
        let body = &topo.bodies[b];
        let (r_parent, o_parent) = match body.parent {
            Some(p) => (rotations[p], origins[p]),
            None => (ident, zero3),
        };
        let joint = low.lower3(&body.joint);
        let a = &mut low.arena;
        let offset = matvec(a, &r_parent, &joint);
        let origin = add3(a, &o_parent, &offset);
        let mut r = r_parent;
        for rot in &body.rotations {
            let q = a.sym(syms.q[rot.coordinate]);
            let (s, c) = (a.sin(q), a.cos(q));
            let e = elementary(a, rot.axis, s, c);
            elem[rot.coordinate] = e;
            r = matmul(a, &r, &e);
            let k = rot.axis.index();
            axes[rot.coordinate] = [r[0][k], r[1][k], r[2][k]];
        }
        for (i, row) in r.iter().enumerate() {
            for (j, &e) in row.iter().enumerate() {
                a.set_hint(e, format!("r_{}_{i}{j}", body.name));
            }
        }
        for (k, &e) in origin.iter().enumerate() {
            a.set_hint(e, format!("{}_origin_{}", body.name, XYZ[k]));
        }
        rotations[b] = r;
        origins[b] = origin;
    }

    // CoMs and points.
    let mut com = Vec::with_capacity(3 * nb);
    let mut masses = Vec::with_capacity(nb);
    for (b, body) in topo.bodies.iter().enumerate() {
        let local = low.lower3(&body.com);
        masses.push(low.lower(&body.mass));
        let a = &mut low.arena;
        let off = matvec(a, &rotations[b], &local);
        let x = add3(a, &origins[b], &off);
        for (k, &e) in x.iter().enumerate() {
            a.set_hint(e, format!("com_{}_{}", body.name, XYZ[k]));
        }
        com.extend_from_slice(&x);
    }
    let mut points = Vec::with_capacity(3 * topo.points.len());
    for p in &topo.points {
        let local = low.lower3(&p.at);
        let a = &mut low.arena;
        let off = matvec(a, &rotations[p.body], &local);
        let x = add3(a, &origins[p.body], &off);
        for (k, &e) in x.iter().enumerate() {
            a.set_hint(e, format!("{}_{}", p.name, XYZ[k]));
        }
        points.extend_from_slice(&x);
    }

    // Constraints.
    let mut constraints = Vec::new();
    for c in &topo.constraints {
        let target = match &c.target {
            Target::Formula(f) => low.lower3(f),
            Target::Point(j) => [points[3 * j], points[3 * j + 1], points[3 * j + 2]],
        };
        let a = &mut low.arena;
        for &k in &c.components {
            let p = points[3 * c.point + k];
            constraints.push(a.sub(p, target[k]));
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
                m
            })
        })
        .collect();

    let mut a = low.arena;
    let qd_e: Vec<ExprId> = syms.qd.iter().map(|&s| a.sym(s)).collect();
    let ud_e: Vec<ExprId> = syms.ud.iter().map(|&s| a.sym(s)).collect();
    let mut dq = TimeDerivative::new(syms.q.iter().copied().zip(qd_e.iter().copied()));
    let mut dfull =
        TimeDerivative::new(syms.q.iter().copied().zip(qd_e.iter().copied()).chain(syms.u.iter().copied().zip(ud_e.iter().copied())));

    let com_jacobian = jacobian(&mut a, &com, &syms.q);
    let com_convective: Vec<ExprId> = com
        .iter()
        .map(|&x| {
            let v = dq.apply(&mut a, x);
            dq.apply(&mut a, v)
        })
        .collect();
    let point_jacobian = jacobian(&mut a, &points, &syms.q);
    let point_convective: Vec<ExprId> = points
        .iter()
        .map(|&x| {
            let v = dq.apply(&mut a, x);
            dq.apply(&mut a, v)
        })
        .collect();
    let constraint_jacobian = jacobian(&mut a, &constraints, &syms.q);
    let constraint_input_jacobian = jacobian(&mut a, &constraints, &syms.u);
    let constraint_convective: Vec<ExprId> = constraints
        .iter()
        .map(|&c| {
            let v = dq.apply(&mut a, c);
            dq.apply(&mut a, v)
        })
        .collect();
    let constraint_bias: Vec<ExprId> = constraints
        .iter()
        .map(|&c| {
            let v = dfull.apply(&mut a, c);
            dfull.apply(&mut a, v)
        })
        .collect();

    // Angular velocity Jacobians: world frame (output) and body frame (mass matrix).
    let inertial_bodies: Vec<usize> = (0..nb).filter(|&b| inertias[b].is_some()).collect();
    let mut angular_jacobian = Vec::new();
    let mut angular_convective = Vec::new();
    let mut body_jacobians: Vec<Vec<[ExprId; 3]>> = Vec::new(); // per inertial body, per coordinate
    for &b in &inertial_bodies {
        let chain = topo.chain(b);
        let mut jw = vec![zero3; nq];
        for &i in &chain {
            jw[i] = axes[i];
        }
        // Body-frame axis of coordinate i: Sᵀ e_a, S the product of the rotations after i.
        let mut jb = vec![zero3; nq];
        let mut s = identity(&a);
        for &i in chain.iter().rev() {
            let k = topo.coordinates[i].axis.index();
            jb[i] = s[k];
            s = matmul(&mut a, &elem[i], &s);
        }
        for r in 0..3 {
            for col in &jw {
                angular_jacobian.push(col[r]);
            }
        }
        for r in 0..3 {
            let terms: Vec<ExprId> = (0..nq).map(|i| a.mul2(jw[i][r], qd_e[i])).collect();
            let w = a.add(&terms);
            angular_convective.push(dq.apply(&mut a, w));
        }
        body_jacobians.push(jb);
    }

    // M̄ = Tᵀ M T + Σ J_bᵀ I J_b, symmetric: computed for i ≤ j.
    let mut mass_matrix = vec![a.zero(); nq * nq];
    for i in 0..nq {
        for j in i..nq {
            let mut terms = Vec::new();
            for b in 0..nb {
                let mut s = Vec::new();
                for k in 0..3 {
                    let (ti, tj) = (com_jacobian[(3 * b + k) * nq + i], com_jacobian[(3 * b + k) * nq + j]);
                    s.push(a.mul2(ti, tj));
                }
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

    // Q_g = Σ_b T_bᵀ m_b gravity.
    let mut gravity = Vec::with_capacity(nq);
    for i in 0..nq {
        let mut terms = Vec::new();
        for b in 0..nb {
            let mut s = Vec::new();
            for (k, &gk) in gravity_vec.iter().enumerate() {
                s.push(a.mul2(com_jacobian[(3 * b + k) * nq + i], gk));
            }
            let dot = a.add(&s);
            terms.push(a.mul2(masses[b], dot));
        }
        gravity.push(a.add(&terms));
    }

    // h = Tᵀ M g + Σ J_bᵀ (I D(ω_b) + ω_b × I ω_b).
    let mut rot_terms: Vec<[ExprId; 3]> = Vec::new();
    for (n, &b) in inertial_bodies.iter().enumerate() {
        let inertia = inertias[b].unwrap_or_else(|| unreachable!("inertial body"));
        let mut w = zero3;
        for (r, wr) in w.iter_mut().enumerate() {
            let terms: Vec<ExprId> = (0..nq).map(|i| a.mul2(body_jacobians[n][i][r], qd_e[i])).collect();
            *wr = a.add(&terms);
        }
        let wdot = [dq.apply(&mut a, w[0]), dq.apply(&mut a, w[1]), dq.apply(&mut a, w[2])];
        let iw = matvec(&mut a, &inertia, &w);
        let iwdot = matvec(&mut a, &inertia, &wdot);
        let gyro = cross(&mut a, &w, &iw);
        rot_terms.push(add3(&mut a, &iwdot, &gyro));
    }
    let mut inertial_bias = Vec::with_capacity(nq);
    for i in 0..nq {
        let mut terms = Vec::new();
        for b in 0..nb {
            let mut s = Vec::new();
            for k in 0..3 {
                s.push(a.mul2(com_jacobian[(3 * b + k) * nq + i], com_convective[3 * b + k]));
            }
            let dot = a.add(&s);
            terms.push(a.mul2(masses[b], dot));
        }
        for (n, t) in rot_terms.iter().enumerate() {
            terms.push(a.dot(&body_jacobians[n][i], t));
        }
        inertial_bias.push(a.add(&terms));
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
        inertial_bias,
    }
}

//! The recursive algorithms of rigid-body dynamics, unrolled over the tree at
//! generation time: the recursive Newton–Euler algorithm (RNEA) for inverse
//! dynamics; the mass matrix by the composite-rigid-body algorithm (CRBA) and
//! by unit accelerations; the sparse
//! Lᵀ D L factorisation of the mass matrix for forward dynamics; and the
//! frame Jacobians.
//!
//! Their expressions grow linearly with the bodies (RNEA) or with the
//! entries of the result (the mass matrix, the Jacobians), where the TMT expressions of
//! [`crate::kinematics`] grow with the cube of the coordinates; the kernels
//! are built from whichever costs fewer operations ([`crate::kinematics::Choice`]).
//!
//! # RNEA (Featherstone 2008, *Rigid Body Dynamics Algorithms*, §5.3; Luh, Walker & Paul 1980)
//!
//! Every quantity in the frame of the body (or joint step) it belongs to.
//! Forward, from the ground, whose frame "accelerates" at −gravity so that
//! gravity needs no term of its own (Luh, Walker & Paul's trick):
//!
//! ```text
//! joint point p, fixed turn E₀:  a ← E₀ᵀ (a + α × p + ω × (ω × p)),  ω ← E₀ᵀ ω,  α ← E₀ᵀ α
//! rotation step (axis s, E(q)):  ω ← Eᵀω,  α ← Eᵀα + (Eᵀω) × s q̇ + s q̈,  a ← Eᵀa,  ω ← ω + s q̇
//! translation step (axis d):     a ← a + α × d q + ω × (ω × d q) + 2 ω × d q̇ + d q̈
//! body (CoM c, mass m, I):       F = m (a + α × c + ω × (ω × c)),  N = I α + ω × (I ω)
//! ```
//!
//! and backward, from the leaves, with f the force and n the moment about
//! the frame's origin, the children's added in:
//!
//! ```text
//! body:              f = F + Σ f_child,  n = N + c × F + Σ n_child
//! translation step:  τ = d · f,  n ← n + d q × f
//! rotation step:     τ = s · n,  f ← E f,  n ← E n
//! joint point:       f ← E₀ f,  n ← E₀ n + p × f     (into the parent's frame)
//! ```
//!
//! so τ = M̄ q̈ + h − Q_g, the TMT method's equation (thesis eq. 20–21) solved for
//! the joint forces.
//!
//! # The mass matrix, two ways
//!
//! By unit accelerations (Walker & Orin 1982, method 1): column j of M̄ is τ at
//! q̇ = 0, q̈ = e_j, without gravity. The zeros fold at generation: only the
//! bodies that coordinate j moves accelerate, so the column costs those bodies
//! and the path back to the root.
//!
//! By the composite-rigid-body algorithm (Walker & Orin's method 3;
//! Featherstone 2008, §6.2): the inertia of everything each coordinate moves,
//! gathered once from the leaves, times the coordinate's motion, carried to the
//! root (`Tree::crba`). It wins on long chains (the Panda's M̄: 1414
//! operations against 3615), the unit accelerations on short branches (Solo-12:
//! 844 against 908); the generator builds both and keeps the cheaper.
//!
//! # Forward dynamics (Featherstone 2008, §6.5, the L^T D L factorisation)
//!
//! With every coordinate after its parent (its joint's previous step, or the
//! last step of the nearest moving ancestor), M̄ = Lᵀ D L with L unit lower
//! triangular and nonzero only where M̄ is: there is no fill-in, and the
//! factorisation and the two triangular solves of q̈ = M̄⁻¹ (τ − h + Q_g)
//! touch only the pairs (i, ancestor of i).

use crate::expr::{Arena, ExprId};
use crate::kinematics::{Mat3, add3, cross, matmul, matvec, scale3, transpose};
use crate::topology::{Motion, Topology};

/// What the recursions need of every body, lowered to expressions.
pub(crate) struct Tree<'t> {
    /// The topology.
    pub topo: &'t Topology,
    /// The joint point in the parent's frame.
    pub joints: Vec<[ExprId; 3]>,
    /// The fixed turn of the joint frame, if any.
    pub fixed: Vec<Option<Mat3>>,
    /// The rotation of every rotation coordinate's step (identity for a translation).
    pub elem: Vec<Mat3>,
    /// q, as expressions.
    pub q: Vec<ExprId>,
    /// The CoM in the body frame.
    pub coms: Vec<[ExprId; 3]>,
    /// The masses.
    pub masses: Vec<ExprId>,
    /// The rotational inertia about the CoM in the body frame, if any.
    pub inertias: Vec<Option<Mat3>>,
    /// The gravity vector in the world (ground) frame.
    pub gravity: [ExprId; 3],
}

type V3 = [ExprId; 3];

/// Fixed vector of numbers as expressions.
fn numbers(a: &mut Arena, v: [f64; 3]) -> V3 {
    v.map(|x| a.num(x))
}

fn dot3(a: &mut Arena, x: &V3, y: &V3) -> ExprId {
    a.dot(x, y)
}

fn sub3(a: &mut Arena, x: &V3, y: &V3) -> V3 {
    [a.sub(x[0], y[0]), a.sub(x[1], y[1]), a.sub(x[2], y[2])]
}

/// ω × (ω × r) + α × r: the acceleration of a point at r relative to a frame origin.
fn relative_acceleration(a: &mut Arena, w: &V3, al: &V3, r: &V3) -> V3 {
    let t = cross(a, al, r);
    let wr = cross(a, w, r);
    let c = cross(a, w, &wr);
    add3(a, &t, &c)
}

/// A spatial inertia about a frame's origin, in the frame's axes: the mass m,
/// the first moment h = m c (c the centre of mass) and the rotational inertia
/// J about the origin (symmetric; both halves are the same expressions).
#[derive(Clone)]
struct SpatialInertia {
    m: ExprId,
    h: V3,
    j: Mat3,
}

impl SpatialInertia {
    fn add(&self, a: &mut Arena, o: &SpatialInertia) -> SpatialInertia {
        let j = symmetric(|r, s| a.add2(self.j[r][s], o.j[r][s]));
        SpatialInertia { m: a.add2(self.m, o.m), h: add3(a, &self.h, &o.h), j }
    }

    /// The same inertia in axes turned by E (E's columns: these axes in the new ones):
    /// h ← E h, J ← E J Eᵀ.
    fn turned(&self, a: &mut Arena, e: &Mat3) -> SpatialInertia {
        let ej = matmul(a, e, &self.j);
        let j = symmetric(|r, s| a.dot(&ej[r], &e[s]));
        SpatialInertia { m: self.m, h: matvec(a, e, &self.h), j }
    }

    /// The same inertia about an origin from which this frame's origin is at r
    /// (parallel axes): h ← h + m r, J ← J + m (|r|² 1 − r rᵀ) + 2 (r·h) 1 − h rᵀ − r hᵀ.
    fn moved(&self, a: &mut Arena, r: &V3) -> SpatialInertia {
        if r.iter().all(|&x| a.is_zero(x)) {
            return self.clone();
        }
        let mr = scale3(a, r, self.m);
        let rr = a.dot(r, r);
        let mrr = a.mul2(self.m, rr);
        let rh = a.dot(r, &self.h);
        let two = a.num(2.0);
        let trace = a.mul2(two, rh);
        let diagonal = a.add2(mrr, trace);
        let j = symmetric(|p, s| {
            let cross_terms = [a.mul2(mr[p], r[s]), a.mul2(self.h[p], r[s]), a.mul2(r[p], self.h[s])];
            let off = a.add(&cross_terms);
            let base = if p == s { a.add2(self.j[p][s], diagonal) } else { self.j[p][s] };
            a.sub(base, off)
        });
        SpatialInertia { m: self.m, h: add3(a, &self.h, &mr), j }
    }
}

/// A symmetric 3 × 3 matrix from its upper triangle: `entry(r, s)` for r ≤ s,
/// in row order, mirrored below the diagonal.
fn symmetric(mut entry: impl FnMut(usize, usize) -> ExprId) -> Mat3 {
    let upper: [ExprId; 6] = [entry(0, 0), entry(0, 1), entry(0, 2), entry(1, 1), entry(1, 2), entry(2, 2)];
    let [xx, xy, xz, yy, yz, zz] = upper;
    [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
}

impl Tree<'_> {
    /// The RNEA's joint forces τ for the rates `qd`, the accelerations `qdd`
    /// (expressions: symbols, or constants for the CRBA's unit columns) and
    /// gravity or none.
    pub(crate) fn rnea(&self, a: &mut Arena, qd: &[ExprId], qdd: &[ExprId], gravity: bool) -> Vec<ExprId> {
        let topo = self.topo;
        let nb = topo.bodies.len();
        let zero = [a.zero(); 3];
        let base = if gravity { self.gravity.map(|g| a.neg(g)) } else { zero };
        let mut omega = vec![zero; nb];
        let mut alpha = vec![zero; nb];
        let mut acc = vec![zero; nb];
        for &b in &topo.order {
            let body = &topo.bodies[b];
            let (mut w, mut al, mut ac) = match body.parent {
                Some(p) => (omega[p], alpha[p], acc[p]),
                None => (zero, zero, base),
            };
            let rel = relative_acceleration(a, &w, &al, &self.joints[b]);
            ac = add3(a, &ac, &rel);
            if let Some(e0) = &self.fixed[b] {
                let t = transpose(e0);
                w = matvec(a, &t, &w);
                al = matvec(a, &t, &al);
                ac = matvec(a, &t, &ac);
            }
            for step in &body.steps {
                let i = step.coordinate;
                let s = numbers(a, step.axis.vector());
                match step.motion {
                    Motion::Rotation => {
                        let t = transpose(&self.elem[i]);
                        w = matvec(a, &t, &w);
                        al = matvec(a, &t, &al);
                        ac = matvec(a, &t, &ac);
                        let spin = scale3(a, &s, qd[i]);
                        let turning = cross(a, &w, &spin);
                        let push = scale3(a, &s, qdd[i]);
                        al = add3(a, &al, &turning);
                        al = add3(a, &al, &push);
                        w = add3(a, &w, &spin);
                    }
                    Motion::Translation => {
                        let slide = scale3(a, &s, self.q[i]);
                        let rel = relative_acceleration(a, &w, &al, &slide);
                        let rate = scale3(a, &s, qd[i]);
                        let coriolis = cross(a, &w, &rate);
                        let two = a.num(2.0);
                        let coriolis = scale3(a, &coriolis, two);
                        let push = scale3(a, &s, qdd[i]);
                        ac = add3(a, &ac, &rel);
                        ac = add3(a, &ac, &coriolis);
                        ac = add3(a, &ac, &push);
                    }
                }
            }
            omega[b] = w;
            alpha[b] = al;
            acc[b] = ac;
        }
        // Backward: each body's force and moment about its origin, its children's added in.
        let mut force = vec![zero; nb];
        let mut moment = vec![zero; nb];
        for &b in &topo.order {
            let c = &self.coms[b];
            let rel = relative_acceleration(a, &omega[b], &alpha[b], c);
            let ac = add3(a, &acc[b], &rel);
            let f = scale3(a, &ac, self.masses[b]);
            let mut n = cross(a, c, &f);
            if let Some(inertia) = &self.inertias[b] {
                let ia = matvec(a, inertia, &alpha[b]);
                let iw = matvec(a, inertia, &omega[b]);
                let gyro = cross(a, &omega[b], &iw);
                n = add3(a, &n, &ia);
                n = add3(a, &n, &gyro);
            }
            force[b] = f;
            moment[b] = n;
        }
        let mut tau = vec![a.zero(); topo.coordinates.len()];
        for &b in topo.order.iter().rev() {
            let body = &topo.bodies[b];
            let (mut f, mut n) = (force[b], moment[b]);
            for step in body.steps.iter().rev() {
                let i = step.coordinate;
                let s = numbers(a, step.axis.vector());
                match step.motion {
                    Motion::Translation => {
                        tau[i] = dot3(a, &s, &f);
                        let slide = scale3(a, &s, self.q[i]);
                        let m = cross(a, &slide, &f);
                        n = add3(a, &n, &m);
                    }
                    Motion::Rotation => {
                        tau[i] = dot3(a, &s, &n);
                        f = matvec(a, &self.elem[i], &f);
                        n = matvec(a, &self.elem[i], &n);
                    }
                }
            }
            if let Some(e0) = &self.fixed[b] {
                f = matvec(a, e0, &f);
                n = matvec(a, e0, &n);
            }
            let m = cross(a, &self.joints[b], &f);
            n = add3(a, &n, &m);
            if let Some(p) = body.parent {
                force[p] = add3(a, &force[p], &f);
                moment[p] = add3(a, &moment[p], &n);
            }
        }
        tau
    }

    /// M̄ by the RNEA at q̇ = 0 without gravity, column j at q̈ = e_j: the
    /// unit-vector method (Walker & Orin 1982, method 1), whose zeros fold so
    /// that column j costs the bodies that coordinate j moves and their
    /// ancestors. Symmetric: the upper triangle is mirrored from the lower.
    pub(crate) fn mass_matrix(&self, a: &mut Arena) -> Vec<ExprId> {
        let nq = self.topo.coordinates.len();
        let zeros = vec![a.zero(); nq];
        let mut m = vec![a.zero(); nq * nq];
        for j in 0..nq {
            let mut unit = zeros.clone();
            unit[j] = a.one();
            let column = self.rnea(a, &zeros, &unit, false);
            for i in 0..nq {
                if i >= j {
                    m[i * nq + j] = column[i];
                    m[j * nq + i] = column[i];
                }
            }
        }
        m
    }

    /// M̄ by the composite-rigid-body algorithm (Featherstone 2008, §6.2,
    /// table 6.2), in the frames of the RNEA's backward pass. Backward from the
    /// leaves, the composite inertia of everything a step moves, in the step's
    /// frame (after it), as ([`SpatialInertia`]) mass, first moment and
    /// rotational inertia about the frame's origin:
    ///
    /// ```text
    /// body (CoM c, mass m, I):   m,  h = m c,  J = I + m (|c|² 1 − c cᵀ),  plus the children's
    /// rotation step E (axis s):   record it for s;  h ← E h,  J ← E J Eᵀ
    /// translation step d q:       record it for d;  origin moved by r = d q
    /// fixed turn E₀, joint point p: turned by E₀, origin moved by p
    /// origin moved by r:          h ← h + m r,  J ← J + m (|r|² 1 − r rᵀ) + 2 (r·h) 1 − h rᵀ − r hᵀ
    /// ```
    ///
    /// Then column i: the momentum of the composite moving along coordinate i
    /// alone, (L, H) = (s × h, J s) for a rotation about s, (m d, h × d) for a
    /// translation along d, carried toward the root as the RNEA carries a force
    /// and moment (`f ← E f`, `n ← E n + p × f`); at every step k on the way,
    /// M̄_ik = s_k · H (rotation) or d_k · L (translation). Only the pairs
    /// (i, ancestor of i) are visited, and the composite inertias are shared by
    /// all columns, where the unit accelerations of [`Tree::mass_matrix`] carry
    /// each column's accelerations down and its forces up.
    pub(crate) fn crba(&self, a: &mut Arena) -> Vec<ExprId> {
        let topo = self.topo;
        let nq = topo.coordinates.len();
        let nb = topo.bodies.len();
        let mut composite: Vec<SpatialInertia> = (0..nb).map(|b| self.own_inertia(a, b)).collect();
        let mut at_step: Vec<Option<SpatialInertia>> = vec![None; nq];
        for &b in topo.order.iter().rev() {
            let body = &topo.bodies[b];
            let mut inertia = composite[b].clone();
            for step in body.steps.iter().rev() {
                let i = step.coordinate;
                at_step[i] = Some(inertia.clone());
                inertia = match step.motion {
                    Motion::Rotation => inertia.turned(a, &self.elem[i]),
                    Motion::Translation => {
                        let s = numbers(a, step.axis.vector());
                        let r = scale3(a, &s, self.q[i]);
                        inertia.moved(a, &r)
                    }
                };
            }
            if let Some(e0) = &self.fixed[b] {
                inertia = inertia.turned(a, e0);
            }
            inertia = inertia.moved(a, &self.joints[b]);
            if let Some(p) = body.parent {
                composite[p] = composite[p].add(a, &inertia);
            }
        }
        let mut m = vec![a.zero(); nq * nq];
        for (i, inertia) in at_step.iter().enumerate() {
            let inertia = inertia.as_ref().expect("every coordinate drives one step");
            let c = &topo.coordinates[i];
            let step = &topo.bodies[c.body].steps[c.step];
            let s = numbers(a, step.axis.vector());
            let (mut f, mut n) = match step.motion {
                Motion::Rotation => (cross(a, &s, &inertia.h), matvec(a, &inertia.j, &s)),
                Motion::Translation => (scale3(a, &s, inertia.m), cross(a, &inertia.h, &s)),
            };
            // Toward the root: the steps before i in its body, then every ancestor's.
            let mut b = c.body;
            let mut k = c.step + 1;
            loop {
                let body = &topo.bodies[b];
                for step in body.steps[..k].iter().rev() {
                    let j = step.coordinate;
                    let axis = numbers(a, step.axis.vector());
                    let entry = match step.motion {
                        Motion::Rotation => dot3(a, &axis, &n),
                        Motion::Translation => dot3(a, &axis, &f),
                    };
                    m[i * nq + j] = entry;
                    m[j * nq + i] = entry;
                    match step.motion {
                        Motion::Rotation => {
                            f = matvec(a, &self.elem[j], &f);
                            n = matvec(a, &self.elem[j], &n);
                        }
                        Motion::Translation => {
                            let r = scale3(a, &axis, self.q[j]);
                            let moment = cross(a, &r, &f);
                            n = add3(a, &n, &moment);
                        }
                    }
                }
                let Some(parent) = body.parent else { break };
                if let Some(e0) = &self.fixed[b] {
                    f = matvec(a, e0, &f);
                    n = matvec(a, e0, &n);
                }
                let moment = cross(a, &self.joints[b], &f);
                n = add3(a, &n, &moment);
                b = parent;
                k = topo.bodies[b].steps.len();
            }
        }
        m
    }

    /// A body's own spatial inertia about its frame's origin, in its axes.
    fn own_inertia(&self, a: &mut Arena, b: usize) -> SpatialInertia {
        let m = self.masses[b];
        let c = &self.coms[b];
        let zero = a.zero();
        let about_com = SpatialInertia { m, h: [zero; 3], j: self.inertias[b].unwrap_or([[zero; 3]; 3]) };
        about_com.moved(a, c)
    }

    /// The parent of every coordinate in the tree: the previous step of its
    /// joint, or the last step of its nearest ancestor that has one.
    pub(crate) fn coordinate_parents(&self) -> Vec<Option<usize>> {
        let topo = self.topo;
        let mut last: Vec<Option<usize>> = vec![None; topo.bodies.len()];
        let mut parent = vec![None; topo.coordinates.len()];
        for &b in &topo.order {
            let body = &topo.bodies[b];
            let mut prev = body.parent.and_then(|p| last[p]);
            for step in &body.steps {
                parent[step.coordinate] = prev;
                prev = Some(step.coordinate);
            }
            last[b] = prev;
        }
        parent
    }
}

/// The coordinates in an order in which every coordinate comes after its
/// parent (the tree's), and each coordinate's parent in that order.
pub(crate) fn tree_order(parents: &[Option<usize>]) -> (Vec<usize>, Vec<Option<usize>>) {
    let n = parents.len();
    let mut depth = vec![0usize; n];
    for i in 0..n {
        let (mut d, mut k) = (0, parents[i]);
        while let Some(p) = k {
            d += 1;
            k = parents[p];
        }
        depth[i] = d;
    }
    // A stable sort by depth puts every parent before its children.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| depth[i]);
    let mut position = vec![0; n];
    for (k, &i) in order.iter().enumerate() {
        position[i] = k;
    }
    let lambda = order.iter().map(|&i| parents[i].map(|p| position[p])).collect();
    (order, lambda)
}

/// q̈ = M̄⁻¹ r by M̄ = Lᵀ D L (Featherstone 2008, table 6.3), unrolled over the
/// tree: `m` row-major in the coordinates' order, `parents` the tree's.
///
/// `Err(i)` when the pivot of coordinate i is the number 0: a coordinate that
/// moves no mass and no inertia, whose M̄ is singular at every q, so that
/// there is no forward dynamics to generate.
pub(crate) fn solve_ltdl(a: &mut Arena, m: &[ExprId], parents: &[Option<usize>], r: &[ExprId]) -> Result<Vec<ExprId>, usize> {
    let n = parents.len();
    let (order, lambda) = tree_order(parents);
    // H in the tree order, H[k][i] = M̄[order k][order i], kept as the terms
    // of each entry's sum until the entry is final: row k is final when the
    // rows below it have been eliminated, and one sum of all its terms is
    // cheaper to build than a sum rebuilt at every update.
    let mut terms: Vec<Vec<Vec<ExprId>>> = (0..n).map(|k| (0..n).map(|i| vec![m[order[k] * n + order[i]]]).collect()).collect();
    let mut h: Vec<Vec<ExprId>> = vec![vec![a.zero(); n]; n];
    for k in (0..n).rev() {
        let mut j = Some(k);
        while let Some(jj) = j {
            h[k][jj] = a.add(&terms[k][jj]);
            j = lambda[jj];
        }
        if a.as_const(h[k][k]) == Some(0.0) {
            return Err(order[k]);
        }
        let mut i = lambda[k];
        while let Some(ii) = i {
            let ratio = a.div(h[k][ii], h[k][k]);
            let mut j = Some(ii);
            while let Some(jj) = j {
                let p = a.mul2(h[k][jj], ratio);
                let minus = a.neg(p);
                terms[ii][jj].push(minus);
                j = lambda[jj];
            }
            h[k][ii] = ratio;
            i = lambda[ii];
        }
    }
    let mut x: Vec<ExprId> = order.iter().map(|&i| r[i]).collect();
    // Lᵀ y = r, from the leaves.
    for i in (0..n).rev() {
        let mut j = lambda[i];
        while let Some(jj) = j {
            let p = a.mul2(h[i][jj], x[i]);
            x[jj] = a.sub(x[jj], p);
            j = lambda[jj];
        }
    }
    for i in 0..n {
        x[i] = a.div(x[i], h[i][i]);
    }
    // L x = y, from the root.
    for i in 0..n {
        let mut j = lambda[i];
        while let Some(jj) = j {
            let p = a.mul2(h[i][jj], x[jj]);
            x[i] = a.sub(x[i], p);
            j = lambda[jj];
        }
    }
    let mut out = vec![a.zero(); n];
    for (k, &i) in order.iter().enumerate() {
        out[i] = x[k];
    }
    Ok(out)
}

/// The frame Jacobians of every body at its origin, 6 rows (linear, then
/// angular) by NQ, as Pinocchio's `getFrameJacobian`: `world`, the spatial
/// velocity of the body expressed at the world's origin in world axes
/// (v_O = v_p − ω × p, Pinocchio's `WORLD`), and `local`, the body's twist at
/// its origin in its own axes (`LOCAL`). A rotation coordinate of world axis s
/// through the point P gives (P × s, s) at the world origin and
/// Rᵀ(s × (O − P)), Rᵀ s at the body's origin O; a translation along d gives
/// (d, 0) and (Rᵀ d, 0).
pub(crate) struct FrameJacobians {
    /// NB × 6 × NQ, row-major.
    pub world: Vec<ExprId>,
    /// NB × 6 × NQ, row-major.
    pub local: Vec<ExprId>,
}

/// See [`FrameJacobians`]: `points[i]` is a point on coordinate i's axis (its
/// joint point), `axes[i]` its world direction.
pub(crate) fn frame_jacobians(
    a: &mut Arena,
    topo: &Topology,
    rotations: &[Mat3],
    origins: &[V3],
    axes: &[V3],
    points: &[V3],
) -> FrameJacobians {
    let nq = topo.coordinates.len();
    let nb = topo.bodies.len();
    let mut world = vec![a.zero(); nb * 6 * nq];
    let mut local = vec![a.zero(); nb * 6 * nq];
    for b in 0..nb {
        let rt = transpose(&rotations[b]);
        for i in topo.chain(b) {
            let s = &axes[i];
            let (w_lin, w_ang, l_lin, l_ang) = match topo.coordinates[i].motion {
                Motion::Rotation => {
                    let w_lin = cross(a, &points[i], s);
                    let arm = sub3(a, &origins[b], &points[i]);
                    let v = cross(a, s, &arm);
                    let l_lin = matvec(a, &rt, &v);
                    let l_ang = matvec(a, &rt, s);
                    (w_lin, *s, l_lin, l_ang)
                }
                Motion::Translation => {
                    let z = [a.zero(); 3];
                    let l_lin = matvec(a, &rt, s);
                    (*s, z, l_lin, z)
                }
            };
            for k in 0..3 {
                world[(b * 6 + k) * nq + i] = w_lin[k];
                world[(b * 6 + 3 + k) * nq + i] = w_ang[k];
                local[(b * 6 + k) * nq + i] = l_lin[k];
                local[(b * 6 + 3 + k) * nq + i] = l_ang[k];
            }
        }
    }
    FrameJacobians { world, local }
}

#[cfg(test)]
mod tests {
    use super::tree_order;

    #[test]
    fn the_tree_order_puts_parents_first() {
        // 0 ← 2 ← 1, and 3 a root: depth order 0, 3, 2, 1.
        let parents = [None, Some(2), Some(0), None];
        let (order, lambda) = tree_order(&parents);
        assert_eq!(order, [0, 3, 2, 1]);
        assert_eq!(lambda, [None, None, Some(0), Some(2)]);
    }
}

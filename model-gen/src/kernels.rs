//! The kernels every model gets: which derived expressions each one writes, and where.

use crate::expr::ExprId;
use crate::kinematics::Derived;
use crate::topology::Topology;

/// A run-time argument of a kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Arg {
    /// `q: &[f64; NQ]`
    Q,
    /// `qd: &[f64; NQ]`
    Qd,
    /// `u: &[f64; NU]`
    U,
    /// `ud: &[f64; NU]`
    Ud,
}

impl Arg {
    /// The argument's name in generated code.
    pub fn name(self) -> &'static str {
        match self {
            Arg::Q => "q",
            Arg::Qd => "qd",
            Arg::U => "u",
            Arg::Ud => "ud",
        }
    }
}

/// One output array: its name, dimensions (each with the constant that names
/// it in generated code) and its entries in row-major order. No dimensions: a
/// scalar (`out: &mut f64`, one entry).
#[derive(Clone, Debug)]
pub struct Output {
    /// The argument name (or the field of `KernelData` for the combined kernel).
    pub name: &'static str,
    /// Dimensions, outermost first, as (constant name, size); empty for a scalar.
    pub dims: Vec<(&'static str, usize)>,
    /// Entries, row-major.
    pub exprs: Vec<ExprId>,
}

/// A kernel: one generated function.
#[derive(Clone, Debug)]
pub struct Kernel {
    /// The function's name.
    pub name: &'static str,
    /// Its documentation: the first line is the summary.
    pub doc: String,
    /// Its run-time arguments, in order.
    pub args: Vec<Arg>,
    /// Its outputs, in order.
    pub outputs: Vec<Output>,
    /// When the outputs are the fields of one `data: &mut T` argument: the type
    /// `T` of the runtime crate's `model` module (`"KernelData<NQ, NU, NX, NC>"`).
    pub data: Option<&'static str>,
}

fn out(name: &'static str, dims: &[(&'static str, usize)], exprs: &[ExprId]) -> Output {
    debug_assert_eq!(dims.iter().map(|d| d.1).product::<usize>(), exprs.len());
    Output { name, dims: dims.to_vec(), exprs: exprs.to_vec() }
}

/// The kernels of a model, in the order they are emitted.
pub fn kernels(topo: &Topology, d: &Derived) -> Vec<Kernel> {
    let nq = ("NQ", topo.coordinates.len());
    let nu = ("NU", topo.inputs.len());
    let nx = ("NX", 3 * topo.bodies.len());
    let npx = ("NPX", 3 * topo.points.len());
    let nc = ("NC", d.constraints.len());
    let nb = ("NB", topo.bodies.len());
    let nw = ("NW", d.angular_convective.len());
    let three = ("3", 3);
    let rot: Vec<ExprId> = d.rotations.iter().flat_map(|r| r.iter().flatten().copied()).collect();
    let orig: Vec<ExprId> = d.origins.iter().flatten().copied().collect();
    let axes: Vec<ExprId> = d.axes.iter().flatten().copied().collect();
    let k = |name, doc: &str, args: &[Arg], outputs: Vec<Output>| Kernel {
        name,
        doc: doc.to_owned(),
        args: args.to_vec(),
        outputs,
        data: None,
    };
    use Arg::*;
    let mut list = vec![
        k(
            "com_positions",
            "x(q): the CoM of every body, stacked (x₁, y₁, z₁, x₂, …) in body order.\n\n\
             x_b = O_b + R_b · com_b, with R_b the product of the elementary rotations from the ground \
             (thesis ch. 4 eq. 2–7 and A-3; spec §1).",
            &[Q],
            vec![out("out", &[nx], &d.com)],
        ),
        k(
            "com_jacobian",
            "T = ∂x/∂q, the TMT transformation matrix (NX × NQ, row-major).\n\n\
             Derived symbolically; the structural zeros are listed in `COM_JACOBIAN_NONZEROS` \
             (thesis eq. 10, 17).",
            &[Q],
            vec![out("out", &[nx, nq], &d.com_jacobian)],
        ),
        k(
            "com_positions_and_jacobian",
            "x and T in one pass, sharing their subexpressions (the sines and cosines above all).",
            &[Q],
            vec![out("x", &[nx], &d.com), out("t", &[nx, nq], &d.com_jacobian)],
        ),
        k(
            "com_convective",
            "g = (∂(T q̇)/∂q) q̇, the convective CoM acceleration: ẍ = T q̈ + g.\n\n\
             Computed as the second directional derivative of x along q̇ (no third-order tensor); spec §6.",
            &[Q, Qd],
            vec![out("out", &[nx], &d.com_convective)],
        ),
        k("point_positions", "The named points, stacked 3 per point in `POINTS` order.", &[Q], vec![out("out", &[npx], &d.points)]),
        k("point_jacobians", "The point Jacobians ∂p/∂q (NPX × NQ, row-major).", &[Q], vec![out("out", &[npx, nq], &d.point_jacobian)]),
        k(
            "point_convective",
            "(∂(J q̇)/∂q) q̇ for every named point: p̈ = J q̈ + this.",
            &[Q, Qd],
            vec![out("out", &[npx], &d.point_convective)],
        ),
        k(
            "body_frames",
            "The rotation R_b (body to world, row-major) and the joint point O_b of every body \
             (thesis eq. 1, A-1, A-2).",
            &[Q],
            vec![out("rotations", &[nb, three, three], &rot), out("origins", &[nb, three], &orig)],
        ),
        k(
            "joint_axes",
            "The world axis of every coordinate: the axis of its elementary rotation in the frame it is applied in.",
            &[Q],
            vec![out("out", &[nq, three], &axes)],
        ),
        k(
            "angular_velocity_jacobian",
            "J_ω: world angular velocities ω = J_ω q̇ of the bodies with rotational inertia, 3 rows per body.",
            &[Q],
            vec![out("out", &[nw, nq], &d.angular_jacobian)],
        ),
        k(
            "angular_convective",
            "(∂(J_ω q̇)/∂q) q̇: ω̇ = J_ω q̈ + this, for the bodies with rotational inertia.",
            &[Q, Qd],
            vec![out("out", &[nw], &d.angular_convective)],
        ),
        k(
            "constraints",
            "C(q, u) = point − target, the constraint vector (thesis eq. 23–27, 39; spec §3).",
            &[Q, U],
            vec![out("out", &[nc], &d.constraints)],
        ),
        k("constraint_jacobian", "C_q = ∂C/∂q (NC × NQ, row-major).", &[Q, U], vec![out("out", &[nc, nq], &d.constraint_jacobian)]),
        k(
            "constraints_and_jacobian",
            "C and C_q in one pass, sharing their subexpressions: what a Newton step needs.",
            &[Q, U],
            vec![out("c", &[nc], &d.constraints), out("c_q", &[nc, nq], &d.constraint_jacobian)],
        ),
        k(
            "constraints_and_jacobians",
            "C, C_q and C_u in one pass: a posture step, whose Newton correction needs C and C_q and whose \
             tangent predictor dq/du = −C_q⁻¹ C_u needs C_u at the same point.",
            &[Q, U],
            vec![
                out("c", &[nc], &d.constraints),
                out("c_q", &[nc, nq], &d.constraint_jacobian),
                out("c_u", &[nc, nu], &d.constraint_input_jacobian),
            ],
        ),
        k(
            "constraints_jacobian_and_convective",
            "C, C_q and (∂(C_q q̇)/∂q) q̇ in one pass: the constraint terms of a dynamics step with the inputs held.",
            &[Q, Qd, U],
            vec![
                out("c", &[nc], &d.constraints),
                out("c_q", &[nc, nq], &d.constraint_jacobian),
                out("conv", &[nc], &d.constraint_convective),
            ],
        ),
        k(
            "constraint_convective",
            "(∂(C_q q̇)/∂q) q̇, the convective term of the constraints with the inputs held (thesis eq. 22, 31; spec §6).",
            &[Q, Qd, U],
            vec![out("out", &[nc], &d.constraint_convective)],
        ),
        k(
            "constraint_input_jacobian",
            "C_u = ∂C/∂u (NC × NU, row-major): for the arm, C_θ.",
            &[Q, U],
            vec![out("out", &[nc, nu], &d.constraint_input_jacobian)],
        ),
        k(
            "constraint_bias",
            "d²C/dt² at q̈ = 0 and ü = 0 with q and u both moving: (∂(C_q q̇)/∂q) q̇ + 2 (∂(C_q q̇)/∂u) u̇ + (∂(C_u u̇)/∂u) u̇.\n\n\
             The acceleration-level constraint is C_q q̈ + C_u ü = −bias; with q̇ = 0 and u̇ = θ̇ this is C_θθ θ̇² (thesis eq. 22).",
            &[Q, Qd, U, Ud],
            vec![out("out", &[nc], &d.constraint_bias)],
        ),
        k(
            "mass_matrix",
            "M̄ = Tᵀ M T + Σ J_bᵀ I_b J_b, the generalized mass matrix (NQ × NQ, symmetric; thesis eq. 10, 19).",
            &[Q],
            vec![out("out", &[nq, nq], &d.mass_matrix)],
        ),
        k(
            "generalized_gravity",
            "Q_g = Tᵀ f, the generalized force of gravity, f = m_b · gravity at every CoM (thesis eq. 9, 12).",
            &[Q],
            vec![out("out", &[nq], &d.gravity)],
        ),
        k(
            "potential_energy",
            "V(q) = −Σ_b m_b gravity · x_b, the potential energy of gravity, so that Q_g = −∂V/∂q (thesis eq. 9, 12).\n\n\
             A scalar; V = 0 with every CoM at the world origin.",
            &[Q],
            vec![out("out", &[], &[d.potential_energy])],
        ),
        k(
            "gravity_stiffness",
            "K_g = ∂Q_g/∂q, the geometric stiffness of gravity (NQ × NQ, row-major, symmetric; thesis eq. 9, 12).\n\n\
             K_g = −∂²V/∂q², derived symbolically from Q_g, so that Q_g(q + δq) ≈ Q_g(q) + K_g δq: the gravity term of a \
             linearisation about an equilibrium (with constraints, the curvature of the constraints under their reaction \
             forces adds to it).",
            &[Q],
            vec![out("out", &[nq, nq], &d.gravity_stiffness)],
        ),
        k(
            "inertial_bias",
            "h(q, q̇) = Tᵀ M g + Σ J_bᵀ (I_b ω̇_b + ω_b × I_b ω_b) at q̈ = 0, so that M̄ q̈ + h = Q.\n\n\
             Equal to the Lagrange form h_i = (∂M̄_ij/∂q_k − ½ ∂M̄_jk/∂q_i) q̇_j q̇_k of thesis eq. 20–21.",
            &[Q, Qd],
            vec![out("out", &[nq], &d.inertial_bias)],
        ),
    ];
    list.push(Kernel {
        name: "statics",
        doc: "Every field of `StaticsData` in one pass: x, the named points and their Jacobians, the body frames, Q_g and C_u — \
              what the static joint torques and the joint reactions need."
            .to_owned(),
        args: vec![Q, U],
        outputs: vec![
            out("x", &[nx], &d.com),
            out("points", &[npx], &d.points),
            out("point_jacobians", &[npx, nq], &d.point_jacobian),
            out("rotations", &[nb, three, three], &rot),
            out("origins", &[nb, three], &orig),
            out("gravity", &[nq], &d.gravity),
            out("c_u", &[nc, nu], &d.constraint_input_jacobian),
        ],
        data: Some("StaticsData<NQ, NU, NX, NPX, NC, NB>"),
    });
    list.push(Kernel {
        name: "tmt_terms",
        doc: "Every field of `TmtData` in one pass: x, T, g, C, C_q, (∂(C_q q̇)/∂q) q̇ and M̄, the kinematic and mass terms \
              of a TMT step without the forces.\n\n\
              The combined kernel of the peer comparison (bench/peers: CasADi's and SymPy's `evaluate` have these outputs)."
            .to_owned(),
        args: vec![Q, Qd, U],
        outputs: vec![
            out("x", &[nx], &d.com),
            out("t", &[nx, nq], &d.com_jacobian),
            out("g", &[nx], &d.com_convective),
            out("c", &[nc], &d.constraints),
            out("c_q", &[nc, nq], &d.constraint_jacobian),
            out("c_conv", &[nc], &d.constraint_convective),
            out("mass", &[nq, nq], &d.mass_matrix),
        ],
        data: Some("TmtData<NQ, NX, NC>"),
    });
    list.push(Kernel {
        name: "evaluate",
        doc: "Every field of `KernelData` in one pass: x, T, g, C, C_q, (∂(C_q q̇)/∂q) q̇, C_u, the constraint bias, M̄, Q_g and h.\n\n\
              Subexpressions shared between the quantities are computed once."
            .to_owned(),
        args: vec![Q, Qd, U, Ud],
        outputs: vec![
            out("x", &[nx], &d.com),
            out("t", &[nx, nq], &d.com_jacobian),
            out("g", &[nx], &d.com_convective),
            out("c", &[nc], &d.constraints),
            out("c_q", &[nc, nq], &d.constraint_jacobian),
            out("c_conv", &[nc], &d.constraint_convective),
            out("c_u", &[nc, nu], &d.constraint_input_jacobian),
            out("c_bias", &[nc], &d.constraint_bias),
            out("mass", &[nq, nq], &d.mass_matrix),
            out("gravity", &[nq], &d.gravity),
            out("bias", &[nq], &d.inertial_bias),
        ],
        data: Some("KernelData<NQ, NU, NX, NC>"),
    });
    list
}

//! One check of every kernel of any generated model against the run-time
//! reference, finite differences and second formulations. A model generated
//! for a new topology can be checked with one call to [`check_model`].

use model_runtime::model::{
    AngularKinematics, Combined, Constraints, Frames, KernelData, Kinematics, MassProperties, MusclePaths, PointKinematics, Potential,
    StaticsData, StaticsKernel, TmtData,
};
use nalgebra::{Matrix3, Vector3};

use crate::check::{self, assert_close, assert_close_floor, flat, max_abs, to_array};
use crate::reference::Reference;

/// Finite differences (h = 1e-5) are good to about 1e-10 of the quantity.
pub const FD_TOL: f64 = 1e-7;
/// Two exact evaluations of the same quantity in different orders.
pub const EXACT_TOL: f64 = 1e-12;

/// Every kernel trait of a generated model, so that [`check_model`] has one
/// bound. Every model `model-gen` writes with all its kernels implements it;
/// one generated with a subset (`Config::kernels`) does not, and is checked
/// with the pieces of [`crate::check`] instead.
pub trait GeneratedModel<
    const NQ: usize,
    const NU: usize,
    const NX: usize,
    const NPX: usize,
    const NC: usize,
    const NB: usize,
    const NW: usize,
    const NM: usize,
>:
    Kinematics<NQ, NX>
    + PointKinematics<NQ, NPX>
    + Frames<NQ, NB>
    + AngularKinematics<NQ, NW>
    + Constraints<NQ, NU, NC>
    + MassProperties<NQ>
    + Combined<NQ, NU, NX, NC>
    + StaticsKernel<NQ, NU, NX, NPX, NC, NB>
    + Potential<NQ>
    + MusclePaths<NQ, NM>
{
}

impl<
    M,
    const NQ: usize,
    const NU: usize,
    const NX: usize,
    const NPX: usize,
    const NC: usize,
    const NB: usize,
    const NW: usize,
    const NM: usize,
> GeneratedModel<NQ, NU, NX, NPX, NC, NB, NW, NM> for M
where
    M: Kinematics<NQ, NX>
        + PointKinematics<NQ, NPX>
        + Frames<NQ, NB>
        + AngularKinematics<NQ, NW>
        + Constraints<NQ, NU, NC>
        + MassProperties<NQ>
        + Combined<NQ, NU, NX, NC>
        + StaticsKernel<NQ, NU, NX, NPX, NC, NB>
        + Potential<NQ>
        + MusclePaths<NQ, NM>,
{
}

fn mat_vec<const C: usize>(m: &[[f64; C]], v: &[f64; C]) -> Vec<f64> {
    m.iter().map(|row| row.iter().zip(v).map(|(a, b)| a * b).sum()).collect()
}

/// A kernel with a vector output as a function of a slice, for the finite differences.
fn vector_kernel<const N: usize, const M: usize>(f: impl Fn(&[f64; N], &mut [f64; M])) -> impl Fn(&[f64]) -> Vec<f64> {
    move |v| {
        let mut out = [0.0; M];
        f(&to_array(v), &mut out);
        out.to_vec()
    }
}

/// A matrix kernel times a fixed vector, J(x) w, as a function of a slice.
fn matrix_times<const N: usize, const C: usize, const R: usize>(
    f: impl Fn(&[f64; N], &mut [[f64; C]; R]),
    w: [f64; C],
) -> impl Fn(&[f64]) -> Vec<f64> {
    move |v| {
        let mut m = [[0.0; C]; R];
        f(&to_array(v), &mut m);
        mat_vec(&m, &w)
    }
}

/// Checks every kernel of `model` at `count` seeded random states (inputs u
/// drawn in [−1, 1]): positions, frames, axes and constraints against
/// `reference`; Jacobians, convective terms, C_u and the constraint bias
/// against central differences; M̄ against Tᵀ M T + Σ J_ωᵀ R I Rᵀ J_ω of the
/// reference; Q_g against −∂V/∂q; h against the Lagrange form; J_ω against
/// the skew part of Ṙ Rᵀ; and the combined kernel against the separate ones, bit for bit.
/// [`crate::check::check_potential`] checks V and K_g at the same states, and
/// [`crate::check::check_muscles`] the muscle paths.
///
/// `reference` is the same topology file with the same parameter values,
/// `Reference::new(&topology, &model.to_array())`: the check is then of the
/// generator, not of the numbers chosen. The states are seeded by `seed`, so
/// a failure is reproducible; `count` of them, drawn over the whole range
/// (angles in [−π, π], rates in [−2, 2] rad/s), so that a kernel that is wrong
/// away from one posture is caught too.
///
/// # Panics
///
/// At the first quantity that disagrees, with its name, the entry, both values
/// and the tolerance; and if the reference's body count does not match the
/// model's angular velocity rows (a reference of another topology).
pub fn check_model<
    M,
    const NQ: usize,
    const NU: usize,
    const NX: usize,
    const NPX: usize,
    const NC: usize,
    const NB: usize,
    const NW: usize,
    const NM: usize,
>(
    model: &M,
    reference: &Reference<'_>,
    seed: u64,
    count: usize,
) where
    M: GeneratedModel<NQ, NU, NX, NPX, NC, NB, NW, NM>,
{
    use rand::Rng;
    check::check_potential(model, reference, seed, count);
    check::check_muscles(model, reference, seed, count);
    let mut rng = check::rng(seed ^ 0x5eed);
    let masses = reference.masses();
    let inertial: Vec<usize> = (0..NB).filter(|&b| reference.has_inertia(b)).collect();
    assert_eq!(3 * inertial.len(), NW, "one angular velocity block per body with inertia");
    for (q, qd) in check::states::<NQ>(seed, count) {
        let u: [f64; NU] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let ud: [f64; NU] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));

        // Positions, frames and axes against the run-time rotation chains.
        let mut x = [0.0; NX];
        model.com_positions(&q, &mut x);
        assert_close("x", &x, &reference.com(&q), EXACT_TOL);
        let mut p = [0.0; NPX];
        model.point_positions(&q, &mut p);
        assert_close("points", &p, &reference.points(&q), EXACT_TOL);
        let mut c = [0.0; NC];
        model.constraints(&q, &u, &mut c);
        assert_close("C", &c, &reference.constraints(&q, &u), EXACT_TOL);
        let frames = reference.frames(&q);
        let mut rot = [[[0.0; 3]; 3]; NB];
        let mut org = [[0.0; 3]; NB];
        model.body_frames(&q, &mut rot, &mut org);
        for b in 0..NB {
            let want: Vec<f64> = (0..9).map(|i| frames.rotation[b][(i / 3, i % 3)]).collect();
            assert_close("R_b", &flat(&rot[b]), &want, EXACT_TOL);
            assert_close("O_b", &org[b], frames.origin[b].as_slice(), EXACT_TOL);
        }
        let mut axes = [[0.0; 3]; NQ];
        model.joint_axes(&q, &mut axes);
        for (axis, want) in axes.iter().zip(&frames.axis) {
            assert_close("axis", axis, want.as_slice(), EXACT_TOL);
        }

        // Jacobians against central differences.
        let pos = vector_kernel(|v: &[f64; NQ], out: &mut [f64; NX]| model.com_positions(v, out));
        let mut t = [[0.0; NQ]; NX];
        model.com_jacobian(&q, &mut t);
        assert_close("T", &flat(&t), &check::jacobian(&pos, &q).concat(), FD_TOL);
        let pts = vector_kernel(|v: &[f64; NQ], out: &mut [f64; NPX]| model.point_positions(v, out));
        let mut jp = [[0.0; NQ]; NPX];
        model.point_jacobians(&q, &mut jp);
        assert_close("point Jacobians", &flat(&jp), &check::jacobian(&pts, &q).concat(), FD_TOL);
        let cons = vector_kernel(|v: &[f64; NQ], out: &mut [f64; NC]| model.constraints(v, &u, out));
        let mut c_q = [[0.0; NQ]; NC];
        let mut c2 = [0.0; NC];
        model.constraints_and_jacobian(&q, &u, &mut c2, &mut c_q);
        assert_eq!(c, c2, "constraints and constraints_and_jacobian agree bitwise");
        assert_close("C_q", &flat(&c_q), &check::jacobian(&cons, &q).concat(), FD_TOL);
        let of_u = vector_kernel(|v: &[f64; NU], out: &mut [f64; NC]| model.constraints(&q, v, out));
        let mut c_u = [[0.0; NU]; NC];
        model.constraint_input_jacobian(&q, &u, &mut c_u);
        if NU > 0 {
            assert_close("C_u", &flat(&c_u), &check::jacobian(&of_u, &u).concat(), FD_TOL);
        }

        // Convective terms: derivatives of the velocities along q̇ (and u̇).
        let tqd = matrix_times(|v: &[f64; NQ], m: &mut [[f64; NQ]; NX]| model.com_jacobian(v, m), qd);
        let mut g = [0.0; NX];
        model.com_convective(&q, &qd, &mut g);
        assert_close("g", &g, &check::directional(&tqd, &q, &qd), FD_TOL);
        let jqd = matrix_times(|v: &[f64; NQ], m: &mut [[f64; NQ]; NPX]| model.point_jacobians(v, m), qd);
        let mut pc = [0.0; NPX];
        model.point_convective(&q, &qd, &mut pc);
        assert_close("point convective", &pc, &check::directional(&jqd, &q, &qd), FD_TOL);
        let cqd = matrix_times(|v: &[f64; NQ], m: &mut [[f64; NQ]; NC]| model.constraint_jacobian(v, &u, m), qd);
        let mut cc = [0.0; NC];
        model.constraint_convective(&q, &qd, &u, &mut cc);
        assert_close("C convective", &cc, &check::directional(&cqd, &q, &qd), FD_TOL);
        let state: Vec<f64> = q.iter().chain(&u).copied().collect();
        let rate: Vec<f64> = qd.iter().chain(&ud).copied().collect();
        let vel = |s: &[f64]| {
            let (qs, us): ([f64; NQ], [f64; NU]) = (s[..NQ].try_into().unwrap(), s[NQ..].try_into().unwrap());
            let mut jq = [[0.0; NQ]; NC];
            model.constraint_jacobian(&qs, &us, &mut jq);
            let mut ju = [[0.0; NU]; NC];
            model.constraint_input_jacobian(&qs, &us, &mut ju);
            let a = mat_vec(&jq, &qd);
            let b = mat_vec(&ju, &ud);
            a.iter().zip(b).map(|(x, y)| x + y).collect::<Vec<f64>>()
        };
        let mut cb = [0.0; NC];
        model.constraint_bias(&q, &qd, &u, &ud, &mut cb);
        assert_close("C bias", &cb, &check::directional(&vel, &state, &rate), FD_TOL);

        // Angular velocities: J_ω against the reference axes and against Ṙ Rᵀ.
        let mut jw = [[0.0; NQ]; NW];
        model.angular_velocity_jacobian(&q, &mut jw);
        for (n, &b) in inertial.iter().enumerate() {
            let w = reference.angular_velocity(&q, &qd, b);
            let got = mat_vec(&jw[3 * n..3 * n + 3], &qd);
            assert_close("omega (axes)", &got, w.as_slice(), EXACT_TOL);
            let rdot = check::directional(&|v: &[f64]| reference.frames(v).rotation[b].as_slice().to_vec(), &q, &qd);
            let rdot = Matrix3::from_column_slice(&rdot);
            let s = rdot * frames.rotation[b].transpose();
            assert_close("omega (R' R^T)", &got, &[s[(2, 1)], s[(0, 2)], s[(1, 0)]], FD_TOL);
        }
        let jwqd = matrix_times(|v: &[f64; NQ], m: &mut [[f64; NQ]; NW]| model.angular_velocity_jacobian(v, m), qd);
        let mut wc = [0.0; NW];
        model.angular_convective(&q, &qd, &mut wc);
        if NW > 0 {
            assert_close("angular convective", &wc, &check::directional(&jwqd, &q, &qd), FD_TOL);
        }

        // M̄ against the reference: Σ m T_bᵀ T_b + Σ J_ωᵀ R I Rᵀ J_ω.
        let tref = check::jacobian(&|v: &[f64]| reference.com(v), &q);
        let mut want = vec![0.0; NQ * NQ];
        for i in 0..NQ {
            for j in 0..NQ {
                want[i * NQ + j] = (0..NX).map(|k| masses[k / 3] * tref[k][i] * tref[k][j]).sum();
            }
        }
        for &b in &inertial {
            let iw = frames.rotation[b] * reference.inertia(b) * frames.rotation[b].transpose();
            let chain = reference.turning_chain(b);
            for &i in &chain {
                for &j in &chain {
                    let (ai, aj): (Vector3<f64>, Vector3<f64>) = (frames.axis[i], frames.axis[j]);
                    want[i * NQ + j] += ai.dot(&(iw * aj));
                }
            }
        }
        let mut mm = [[0.0; NQ]; NQ];
        model.mass_matrix(&q, &mut mm);
        assert_close("Mbar", &flat(&mm), &want, FD_TOL);
        for (i, row) in mm.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert_eq!(*v, mm[j][i], "M̄ is symmetric");
            }
        }

        // Q_g = −∂V/∂q.
        let grad = check::jacobian(&|v: &[f64]| vec![reference.potential(v)], &q);
        let want: Vec<f64> = grad[0].iter().map(|d| -d).collect();
        let mut qg = [0.0; NQ];
        model.generalized_gravity(&q, &mut qg);
        assert_close("Q_g", &qg, &want, FD_TOL);

        // h against thesis eq. 21: h_i = (∂M̄_ij/∂q_k − ½ ∂M̄_jk/∂q_i) q̇_j q̇_k.
        let mass = |v: &[f64]| {
            let mut m = [[0.0; NQ]; NQ];
            model.mass_matrix(&to_array(v), &mut m);
            flat(&m)
        };
        let dm = check::jacobian(&mass, &q);
        let mut want = vec![0.0; NQ];
        for (i, w) in want.iter_mut().enumerate() {
            for j in 0..NQ {
                for k in 0..NQ {
                    *w += (dm[i * NQ + j][k] - 0.5 * dm[j * NQ + k][i]) * qd[j] * qd[k];
                }
            }
        }
        let mut h = [0.0; NQ];
        model.inertial_bias(&q, &qd, &mut h);
        // The differences of M̄ are good relative to |M̄| |q̇|², which is the floor.
        let m_norm = max_abs(&flat(&mm));
        let qd_norm = max_abs(&qd);
        assert_close_floor("h", &h, &want, FD_TOL, m_norm * qd_norm * qd_norm);

        // The kernels that combine others, bit for bit.
        let (mut x2, mut t2) = ([0.0; NX], [[0.0; NQ]; NX]);
        model.com_positions_and_jacobian(&q, &mut x2, &mut t2);
        assert_eq!((x2, t2), (x, t), "com_positions_and_jacobian equals com_positions and com_jacobian");
        let (mut c3, mut c_q3, mut cc3) = ([0.0; NC], [[0.0; NQ]; NC], [0.0; NC]);
        model.constraints_jacobian_and_convective(&q, &qd, &u, &mut c3, &mut c_q3, &mut cc3);
        assert_eq!((c3, c_q3, cc3), (c, c_q, cc), "constraints_jacobian_and_convective equals the separate kernels");
        let (mut c4, mut c_q4, mut c_u4) = ([0.0; NC], [[0.0; NQ]; NC], [[0.0; NU]; NC]);
        model.constraints_and_jacobians(&q, &u, &mut c4, &mut c_q4, &mut c_u4);
        assert_eq!((c4, c_q4, c_u4), (c, c_q, c_u), "constraints_and_jacobians equals the separate kernels");
        let mut data = KernelData::default();
        model.evaluate(&q, &qd, &u, &ud, &mut data);
        let separate = KernelData { x, t, g, c, c_q, c_conv: cc, c_u, c_bias: cb, mass: mm, gravity: qg, bias: h };
        assert_eq!(data, separate, "the combined kernel equals the separate kernels");
        let mut tmt = TmtData::default();
        model.tmt_terms(&q, &qd, &u, &mut tmt);
        let separate = TmtData { x, t, g, c, c_q, c_conv: cc, mass: mm };
        assert_eq!(tmt, separate, "tmt_terms equals the separate kernels");
        let mut st = StaticsData::default();
        model.statics(&q, &u, &mut st);
        let separate = StaticsData { x, points: p, point_jacobians: jp, rotations: rot, origins: org, gravity: qg, c_u };
        assert_eq!(st, separate, "the statics kernel equals the separate kernels");
    }
}

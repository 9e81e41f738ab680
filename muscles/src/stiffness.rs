//! The joint stiffness and damping that muscles give at a posture.
//!
//! The muscles' generalized force is τ = Σᵢ rᵢ(q) Fᵢ, with the moment arms
//! r = −∂l/∂q of [`MusclePaths`](model_runtime::model::MusclePaths). At fixed
//! activation each force depends on its path length, ∂Fᵢ/∂lᵢ = kᵢ, so
//! ∂Fᵢ/∂q = kᵢ ∂lᵢ/∂q = −kᵢ rᵢ and
//!
//! ```text
//! ∂τ/∂q = Σᵢ (Fᵢ ∂rᵢ/∂q − kᵢ rᵢ rᵢᵀ)
//! K = −∂τ/∂q = Σᵢ kᵢ rᵢ rᵢᵀ − Σᵢ Fᵢ ∂rᵢ/∂q
//! ```
//!
//! The first term is the muscles' own stiffness mapped to the joints; the
//! second, the geometric term, comes from moment arms that change with the
//! posture. (The issue's text wrote "+ Σ F ∂r/∂q"; with K = −∂τ/∂q and
//! r = −∂l/∂q the sign is minus, and the tests check it against a finite
//! difference of τ(q).) K is symmetric because ∂rᵢ/∂q = −∂²lᵢ/∂q² is.
//! This is the usual muscle contribution to joint stiffness (e.g. Hogan 1990,
//! "Mechanical impedance of single- and multi-articular systems", in
//! Winters & Woo (eds.), *Multiple Muscle Systems*, Springer).
//!
//! The damping follows the same way from Fᵢ = Fᵢ⁰ + bᵢ l̇ᵢ with l̇ = −rᵀq̇:
//! τ = Σ rᵢ Fᵢ gives ∂τ/∂q̇ = −Σᵢ bᵢ rᵢ rᵢᵀ, so B = Σᵢ bᵢ rᵢ rᵢᵀ with τ = τ⁰ − B q̇
//! (no geometric term: the moment arms do not depend on q̇).
//!
//! kᵢ may be the [short-range stiffness](crate::hill::short_range_stiffness)
//! (with or without the tendon in series) or the slope of the static curves
//! ([`MuscleState::force_length_stiffness`](crate::hill::MuscleState::force_length_stiffness));
//! bᵢ is [`hill::damping`](crate::hill::damping).

// Index loops over the matrices' rows and columns read as the equations do.
#![allow(clippy::needless_range_loop)]

use model_runtime::model::MuscleData;

/// An input of [`joint_stiffness`] or [`joint_damping`] is NaN or infinite.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{input}[{index}] is {value}, not a finite number; check how it was computed")]
pub struct NonFiniteInput {
    /// Which input: `forces`, `stiffness`, `damping`, `moment_arms` or
    /// `moment_arm_derivatives` (flattened in row-major order).
    pub input: &'static str,
    /// Its index.
    pub index: usize,
    /// The value.
    pub value: f64,
}

fn check(input: &'static str, values: &[f64]) -> Result<(), NonFiniteInput> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(NonFiniteInput { input, index, value: values[index] }),
        None => Ok(()),
    }
}

/// K = Σᵢ kᵢ rᵢ rᵢᵀ − Σᵢ Fᵢ ∂rᵢ/∂q (NQ × NQ, N·m/rad for hinges) into `k`, from
/// the moment arms and their derivatives in `data` (the lengths are not
/// used), the tensions `forces` (N) and the muscles' stiffness `stiffness`
/// (N/m) along their paths (the derivation is in the [module docs](self)).
pub fn joint_stiffness<const NQ: usize, const NM: usize>(
    data: &MuscleData<NQ, NM>,
    forces: &[f64; NM],
    stiffness: &[f64; NM],
    k: &mut [[f64; NQ]; NQ],
) -> Result<(), NonFiniteInput> {
    check("forces", forces)?;
    check("stiffness", stiffness)?;
    check("moment_arms", data.moment_arms.as_flattened())?;
    check("moment_arm_derivatives", data.moment_arm_derivatives.as_flattened().as_flattened())?;
    *k = [[0.0; NQ]; NQ];
    for m in 0..NM {
        let (r, dr) = (&data.moment_arms[m], &data.moment_arm_derivatives[m]);
        for a in 0..NQ {
            for b in 0..NQ {
                k[a][b] += stiffness[m] * r[a] * r[b] - forces[m] * dr[a][b];
            }
        }
    }
    Ok(())
}

/// B = Σᵢ bᵢ rᵢ rᵢᵀ (NQ × NQ, N·m·s/rad for hinges) into `b`, from the moment
/// arms in `data` and each muscle's damping `damping` (N·s/m) along its path,
/// so that the muscles' torque is τ⁰ − B q̇ (the derivation is in the [module docs](self)).
pub fn joint_damping<const NQ: usize, const NM: usize>(
    data: &MuscleData<NQ, NM>,
    damping: &[f64; NM],
    b: &mut [[f64; NQ]; NQ],
) -> Result<(), NonFiniteInput> {
    check("damping", damping)?;
    check("moment_arms", data.moment_arms.as_flattened())?;
    *b = [[0.0; NQ]; NQ];
    for m in 0..NM {
        let r = &data.moment_arms[m];
        for i in 0..NQ {
            for j in 0..NQ {
                b[i][j] += damping[m] * r[i] * r[j];
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_runtime::model::MusclePaths;

    /// One hinge θ with a muscle from a point at distance a from the axis on
    /// one segment to a point at distance b on the other:
    /// l(θ) = sqrt(a² + b² + 2ab sin θ), r = −ab cos θ / l,
    /// ∂r/∂θ = ab sin θ / l + (ab cos θ)² / l³.
    struct Hinge {
        a: f64,
        b: f64,
    }

    impl MusclePaths<1, 1> for Hinge {
        const HAS_MUSCLE_PARAMETERS: bool = false;
        fn muscle_lengths(&self, q: &[f64; 1], l: &mut [f64; 1]) {
            let (a, b) = (self.a, self.b);
            l[0] = (a * a + b * b + 2.0 * a * b * q[0].sin()).sqrt();
        }
        fn muscle_moment_arms(&self, q: &[f64; 1], r: &mut [[f64; 1]; 1]) {
            let mut l = [0.0];
            self.muscle_lengths(q, &mut l);
            r[0][0] = -self.a * self.b * q[0].cos() / l[0];
        }
        fn muscle_moment_arm_derivatives(&self, q: &[f64; 1], dr: &mut [[[f64; 1]; 1]; 1]) {
            let mut l = [0.0];
            self.muscle_lengths(q, &mut l);
            let ab = self.a * self.b;
            dr[0][0][0] = ab * q[0].sin() / l[0] + (ab * q[0].cos()).powi(2) / l[0].powi(3);
        }
        fn muscle_parameters(&self, p: &mut [[f64; 4]; 1]) {
            *p = [[0.0; 4]];
        }
    }

    /// A planar two-link arm (link 1 of length `l1` from the origin) with a
    /// monoarticular muscle from a point on link 1 to a point on link 2 and a
    /// biarticular one from a ground point to link 2: l = |P(q) − O|, and with
    /// J = ∂P/∂q, ∂l/∂q = dᵀJ / l and ∂²l/∂qₐ∂q_b = (Jₐ·J_b + d·∂²P/∂qₐ∂q_b − lₐ l_b) / l.
    struct TwoLink {
        l1: f64,
    }

    impl TwoLink {
        /// (origin, insertion, ∂P/∂q, ∂²P/∂q²) of muscle m at q.
        #[allow(clippy::type_complexity)]
        fn points(&self, m: usize, q: &[f64; 2]) -> ([f64; 2], [f64; 2], [[f64; 2]; 2], [[[f64; 2]; 2]; 2]) {
            let (s1, c1) = q[0].sin_cos();
            let (s12, c12) = (q[0] + q[1]).sin_cos();
            let c = 0.08; // the insertion's distance along link 2 (m)
            let p = [self.l1 * c1 + c * c12, self.l1 * s1 + c * s12];
            // columns: ∂P/∂q1, ∂P/∂q2
            let j = [[-self.l1 * s1 - c * s12, -c * s12], [self.l1 * c1 + c * c12, c * c12]];
            // hess[k][a][b] = ∂²P_k/∂q_a∂q_b
            let h0 = [[-self.l1 * c1 - c * c12, -c * c12], [-c * c12, -c * c12]];
            let h1 = [[-self.l1 * s1 - c * s12, -c * s12], [-c * s12, -c * s12]];
            match m {
                // origin on link 1 at 0.1 from the shoulder, 0.03 off the link
                0 => {
                    let o = [0.1 * c1 - 0.03 * s1, 0.1 * s1 + 0.03 * c1];
                    let jo = [[-0.1 * s1 - 0.03 * c1, 0.0], [0.1 * c1 - 0.03 * s1, 0.0]];
                    let ho0 = [[-0.1 * c1 + 0.03 * s1, 0.0], [0.0, 0.0]];
                    let ho1 = [[-0.1 * s1 - 0.03 * c1, 0.0], [0.0, 0.0]];
                    let sub2 = |x: [[f64; 2]; 2], y: [[f64; 2]; 2]| {
                        [[x[0][0] - y[0][0], x[0][1] - y[0][1]], [x[1][0] - y[1][0], x[1][1] - y[1][1]]]
                    };
                    (o, p, sub2(j, jo), [sub2(h0, ho0), sub2(h1, ho1)])
                }
                // origin in the ground
                _ => ([-0.05, 0.12], p, j, [h0, h1]),
            }
        }

        /// l, ∂l/∂q and ∂²l/∂q² of muscle m (the insertion-minus-origin derivatives in `points`).
        fn length(&self, m: usize, q: &[f64; 2]) -> (f64, [f64; 2], [[f64; 2]; 2]) {
            let (o, p, j, h) = self.points(m, q);
            let d = [p[0] - o[0], p[1] - o[1]];
            let l = d[0].hypot(d[1]);
            let dl: [f64; 2] = std::array::from_fn(|a| (d[0] * j[0][a] + d[1] * j[1][a]) / l);
            let ddl = std::array::from_fn(|a| {
                std::array::from_fn(|b| (j[0][a] * j[0][b] + j[1][a] * j[1][b] + d[0] * h[0][a][b] + d[1] * h[1][a][b] - dl[a] * dl[b]) / l)
            });
            (l, dl, ddl)
        }
    }

    impl MusclePaths<2, 2> for TwoLink {
        const HAS_MUSCLE_PARAMETERS: bool = false;
        fn muscle_lengths(&self, q: &[f64; 2], l: &mut [f64; 2]) {
            *l = std::array::from_fn(|m| self.length(m, q).0);
        }
        fn muscle_moment_arms(&self, q: &[f64; 2], r: &mut [[f64; 2]; 2]) {
            *r = std::array::from_fn(|m| self.length(m, q).1.map(|x| -x));
        }
        fn muscle_moment_arm_derivatives(&self, q: &[f64; 2], dr: &mut [[[f64; 2]; 2]; 2]) {
            *dr = std::array::from_fn(|m| self.length(m, q).2.map(|row| row.map(|x| -x)));
        }
        fn muscle_parameters(&self, p: &mut [[f64; 4]; 2]) {
            *p = [[0.0; 4]; 2];
        }
    }

    /// τ(q) = Σ rᵢ(q) Fᵢ(lᵢ(q)) with Fᵢ(l) = F⁰ᵢ + kᵢ (l − l⁰ᵢ) linear about q0.
    fn torque<M: MusclePaths<NQ, NM>, const NQ: usize, const NM: usize>(
        m: &M,
        q: &[f64; NQ],
        q0: &[f64; NQ],
        f0: &[f64; NM],
        k: &[f64; NM],
    ) -> [f64; NQ] {
        let (mut l, mut l0, mut r) = ([0.0; NM], [0.0; NM], [[0.0; NQ]; NM]);
        m.muscle_lengths(q, &mut l);
        m.muscle_lengths(q0, &mut l0);
        m.muscle_moment_arms(q, &mut r);
        std::array::from_fn(|a| (0..NM).map(|i| r[i][a] * (f0[i] + k[i] * (l[i] - l0[i]))).sum())
    }

    /// Checks the model's own r and ∂r/∂q against central differences, then K
    /// against −(central difference of τ); h = 1e-5 rad leaves a truncation
    /// error of about h²/6 |∂³τ/∂q³| (about 1e-10 relative here) and a round-off of
    /// about ε |τ| / h, which the tolerance on K allows ten times over.
    fn check_model<M: MusclePaths<NQ, NM>, const NQ: usize, const NM: usize>(m: &M, q0: [f64; NQ], f0: [f64; NM], k: [f64; NM]) {
        let h = 1e-5;
        let mut data = MuscleData::<NQ, NM>::default();
        m.muscle_paths(&q0, &mut data);
        let mut kq = [[0.0; NQ]; NQ];
        joint_stiffness(&data, &f0, &k, &mut kq).unwrap();
        let mut scale: f64 = 0.0;
        kq.iter().flatten().for_each(|x| scale = scale.max(x.abs()));
        let tau_max = torque(m, &q0, &q0, &f0, &k).iter().fold(0.0_f64, |t, x| t.max(x.abs()));
        let tol = 1e-8 * scale + 10.0 * f64::EPSILON * tau_max / h;
        for b in 0..NQ {
            let (mut qp, mut qm) = (q0, q0);
            qp[b] += h;
            qm[b] -= h;
            let (mut lp, mut lm, mut rp, mut rm) = ([0.0; NM], [0.0; NM], [[0.0; NQ]; NM], [[0.0; NQ]; NM]);
            m.muscle_lengths(&qp, &mut lp);
            m.muscle_lengths(&qm, &mut lm);
            m.muscle_moment_arms(&qp, &mut rp);
            m.muscle_moment_arms(&qm, &mut rm);
            for i in 0..NM {
                let fd = -(lp[i] - lm[i]) / (2.0 * h);
                assert!((data.moment_arms[i][b] - fd).abs() < 1e-9, "r[{i}][{b}]: {} vs {fd}", data.moment_arms[i][b]);
                for a in 0..NQ {
                    let fd = (rp[i][a] - rm[i][a]) / (2.0 * h);
                    assert!(
                        (data.moment_arm_derivatives[i][a][b] - fd).abs() < 1e-8,
                        "dr[{i}][{a}][{b}]: {} vs {fd}",
                        data.moment_arm_derivatives[i][a][b]
                    );
                }
            }
            let (tp, tm) = (torque(m, &qp, &q0, &f0, &k), torque(m, &qm, &q0, &f0, &k));
            for a in 0..NQ {
                let fd = -(tp[a] - tm[a]) / (2.0 * h);
                assert!((kq[a][b] - fd).abs() <= tol, "K[{a}][{b}]: {} vs −∂τ/∂q {fd}", kq[a][b]);
            }
        }
        for a in 0..NQ {
            for b in 0..NQ {
                assert!((kq[a][b] - kq[b][a]).abs() <= 1e-12 * scale, "K is not symmetric");
            }
        }
    }

    #[test]
    fn stiffness_is_minus_the_torque_derivative_over_one_hinge() {
        let hinge = Hinge { a: 0.05, b: 0.25 };
        for theta in [-1.0, -0.2, 0.4, 1.3] {
            check_model(&hinge, [theta], [400.0], [20_000.0]);
            // the geometric term alone (k = 0) has the sign −F ∂r/∂θ
            check_model(&hinge, [theta], [400.0], [0.0]);
        }
    }

    #[test]
    fn the_geometric_term_has_a_minus_sign() {
        // with k = 0, K = −F ∂r/∂θ; the "+" of the issue text would give the opposite sign
        let hinge = Hinge { a: 0.05, b: 0.25 };
        let mut data = MuscleData::<1, 1>::default();
        hinge.muscle_paths(&[0.7], &mut data);
        let mut k = [[0.0]];
        joint_stiffness(&data, &[400.0], &[0.0], &mut k).unwrap();
        assert!(data.moment_arm_derivatives[0][0][0] != 0.0);
        assert_eq!(k[0][0], -400.0 * data.moment_arm_derivatives[0][0][0]);
    }

    #[test]
    fn stiffness_is_minus_the_torque_derivative_over_two_coordinates() {
        let arm = TwoLink { l1: 0.3 };
        for q in [[0.3, 0.9], [-0.4, 1.6], [1.0, 0.2]] {
            check_model(&arm, q, [300.0, 500.0], [15_000.0, 40_000.0]);
            check_model(&arm, q, [300.0, 500.0], [0.0, 0.0]);
        }
    }

    #[test]
    fn damping_is_minus_the_torque_derivative_in_the_velocity() {
        // τ(q̇) = Σ rᵢ (F⁰ᵢ + bᵢ l̇ᵢ), l̇ = −r·q̇: exact in q̇, so a difference of two points is exact
        let arm = TwoLink { l1: 0.3 };
        let mut data = MuscleData::<2, 2>::default();
        arm.muscle_paths(&[0.3, 0.9], &mut data);
        let damping = [120.0, 75.0];
        let mut b = [[0.0; 2]; 2];
        joint_damping(&data, &damping, &mut b).unwrap();
        let tau = |qd: [f64; 2]| -> [f64; 2] {
            let r = &data.moment_arms;
            std::array::from_fn(|a| (0..2).map(|i| r[i][a] * (50.0 + damping[i] * -(r[i][0] * qd[0] + r[i][1] * qd[1]))).sum())
        };
        for c in 0..2 {
            let mut qd = [0.0; 2];
            qd[c] = 1.0;
            let (t1, t0) = (tau(qd), tau([0.0; 2]));
            for a in 0..2 {
                assert!((b[a][c] + (t1[a] - t0[a])).abs() < 1e-12, "B[{a}][{c}]");
            }
        }
        assert!(b[0][0] > 0.0 && b[1][1] > 0.0 && b[0][0] * b[1][1] >= b[0][1] * b[1][0]);
    }

    #[test]
    fn non_finite_input_names_itself() {
        let mut data = MuscleData::<2, 2>::default();
        TwoLink { l1: 0.3 }.muscle_paths(&[0.3, 0.9], &mut data);
        let mut k = [[0.0; 2]; 2];
        assert_eq!(joint_stiffness(&data, &[1.0, f64::NAN], &[0.0; 2], &mut k).unwrap_err().input, "forces");
        assert_eq!(joint_stiffness(&data, &[1.0; 2], &[f64::INFINITY, 0.0], &mut k).unwrap_err().index, 0);
        data.moment_arm_derivatives[1][1][0] = f64::NAN;
        let e = joint_stiffness(&data, &[1.0; 2], &[0.0; 2], &mut k).unwrap_err();
        assert_eq!((e.input, e.index), ("moment_arm_derivatives", 6));
        assert_eq!(joint_damping(&data, &[f64::NAN, 0.0], &mut k).unwrap_err().input, "damping");
    }
}

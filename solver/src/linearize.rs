//! Linearisation of a constrained system about an equilibrium, reduced to its
//! one remaining degree of freedom (spec §6, §7).
//!
//! With N coordinates and N − 1 independent constraints the motion near an
//! equilibrium z₀ (ż = 0, z̈ = 0, multipliers λ₀) runs along the null vector v
//! of Φ_z, normalised so that v_s = 1 on a chosen coordinate s (for the rig:
//! the wheel angle, so that the result is what the wheel feels). Writing the
//! manifold as z = φ(η) with φ' = v and the reduced force F(η) = vᵀ f(φ(η), 0),
//!
//! ```text
//! J = vᵀ M v        b = −vᵀ (∂f/∂ż) v        c = −dF/dη = −vᵀ (∂f/∂z) v − λ₀ᵀ γ(z₀, v)
//! ```
//!
//! since vᵀ f₀ = 0 is not enough: f₀ = Φ_zᵀ λ₀ and Φ_z v' = −Φ_zz(v, v) = γ(z₀, ż = v)
//! (differentiate Φ_z v = 0 along the manifold). The last term is the
//! geometric stiffness of the preload carried by the constraints; the gravity
//! and load stiffness are in ∂f/∂z. Both directional derivatives are central
//! differences along v (f is quadratic in ż, so the one in ż is exact up to
//! rounding).

use crate::dynamics::{Dae, DynamicsError, Terms, accelerations};
use crate::lu::Lu;

/// The one-degree-of-freedom model felt along coordinate s: J s̈ + b ṡ + c s = (applied at s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reduced<const N: usize, const M: usize> {
    /// The null vector of Φ_z, with 1 at the chosen coordinate.
    pub mode: [f64; N],
    /// J = vᵀ M v.
    pub inertia: f64,
    /// b = −vᵀ ∂f/∂ż v.
    pub damping: f64,
    /// c = −vᵀ ∂f/∂z v − λ₀ᵀ γ(v).
    pub stiffness: f64,
    /// The part of c from the preload in the constraints, −λ₀ᵀ γ(v).
    pub preload_stiffness: f64,
    /// λ₀.
    pub lambda: [f64; M],
    /// ‖z̈‖∞ at (z₀, 0): zero at an equilibrium.
    pub residual_acceleration: f64,
}

impl<const N: usize, const M: usize> Reduced<N, M> {
    /// The undamped natural frequency √(c/J)/2π in Hz (NaN for c ≤ 0: no oscillation).
    pub fn natural_frequency_hz(&self) -> f64 {
        if self.stiffness > 0.0 { (self.stiffness / self.inertia).sqrt() / (2.0 * std::f64::consts::PI) } else { f64::NAN }
    }

    /// The damping ratio b / (2 √(c J)).
    pub fn damping_ratio(&self) -> f64 {
        self.damping / (2.0 * (self.stiffness * self.inertia).sqrt())
    }
}

/// Why a linearisation failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// Not one degree of freedom.
    #[error("the linearisation reduces to one degree of freedom: {n} coordinates need {want} constraints, the system has {m}")]
    NotOneDof {
        /// Coordinates.
        n: usize,
        /// Constraints.
        m: usize,
        /// Constraints needed.
        want: usize,
    },
    /// The chosen coordinate is not in the state.
    #[error("coordinate {0} is not in the state")]
    Coordinate(usize),
    /// The other coordinates cannot follow the chosen one (the constraints
    /// lock it, or the posture is singular).
    #[error(
        "the constraint Jacobian without coordinate {coordinate} lost rank (pivot ratio {pivot_ratio:.2e}): the posture is singular or the coordinate is locked"
    )]
    Singular {
        /// The chosen coordinate.
        coordinate: usize,
        /// Smallest over largest LU pivot.
        pivot_ratio: f64,
    },
    /// The reduced stiffness of a system with more than one degree of freedom
    /// is not positive definite: no static shape follows a torque at the
    /// coordinate (the posture is unstable or indifferent in some motion).
    #[error(
        "the stiffness on the constraints' null space is not positive definite: the posture is unstable or indifferent in a motion the wheel does not fix"
    )]
    NotPositive,
    /// The equations of motion could not be solved there.
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

/// Linearises `sys` at (t, z₀, ż = 0) along coordinate `s`. `step` is the
/// central-difference step along v (1e-6 is right for coordinates of order 1).
pub fn linearize<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z0: &[f64; N],
    s: usize,
    step: f64,
) -> Result<Reduced<N, M>, LinearizeError> {
    if N != M + 1 {
        return Err(LinearizeError::NotOneDof { n: N, m: M, want: N.saturating_sub(1) });
    }
    if s >= N {
        return Err(LinearizeError::Coordinate(s));
    }
    let rest: [usize; M] = std::array::from_fn(|k| if k < s { k } else { k + 1 });
    let mut terms = Terms::default();
    let zero = [0.0; N];
    sys.terms(t, z0, &zero, &mut terms);
    let motion = accelerations(t, &terms)?;
    let jr: [[f64; M]; M] = std::array::from_fn(|r| rest.map(|k| terms.jac[r][k]));
    let lu = Lu::new(jr);
    if lu.pivot_ratio() < 1e-13 {
        return Err(LinearizeError::Singular { coordinate: s, pivot_ratio: lu.pivot_ratio() });
    }
    let mut vr: [f64; M] = std::array::from_fn(|r| -terms.jac[r][s]);
    lu.solve(&mut vr);
    let mut v = [0.0; N];
    v[s] = 1.0;
    for (k, &i) in rest.iter().enumerate() {
        v[i] = vr[k];
    }
    let dot = |a: &[f64; N], b: &[f64; N]| -> f64 { (0..N).map(|i| a[i] * b[i]).sum() };
    let inertia: f64 = (0..N).map(|i| v[i] * dot(&terms.mass[i], &v)).sum();
    let lambda = motion.lambda;

    // ∂f/∂ż v and ∂f/∂z v by central differences along v.
    let scale = step / v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let mut plus = Terms::default();
    let mut minus = Terms::default();
    let vd: [f64; N] = v.map(|x| x * scale);
    sys.terms(t, z0, &vd, &mut plus);
    sys.terms(t, z0, &vd.map(|x| -x), &mut minus);
    let fzd_v: [f64; N] = std::array::from_fn(|i| (plus.force[i] - minus.force[i]) / (2.0 * scale));
    let zp: [f64; N] = std::array::from_fn(|i| z0[i] + vd[i]);
    let zm: [f64; N] = std::array::from_fn(|i| z0[i] - vd[i]);
    sys.terms(t, &zp, &zero, &mut plus);
    sys.terms(t, &zm, &zero, &mut minus);
    let fz_v: [f64; N] = std::array::from_fn(|i| (plus.force[i] - minus.force[i]) / (2.0 * scale));

    // γ(z₀, ż = v) = −Φ_zz(v, v) for a system at rest in its inputs.
    let mut at_v = Terms::default();
    sys.terms(t, z0, &v, &mut at_v);
    let gamma_rest = terms.gamma;
    let preload_stiffness = -(0..M).map(|r| lambda[r] * (at_v.gamma[r] - gamma_rest[r])).sum::<f64>();
    let residual_acceleration = motion.zdd.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    Ok(Reduced {
        mode: v,
        inertia,
        damping: -dot(&v, &fzd_v),
        stiffness: -dot(&v, &fz_v) + preload_stiffness,
        preload_stiffness,
        lambda,
        residual_acceleration,
    })
}

/// Linearises `sys` at (t, z₀, ż = 0) as felt at coordinate `s` when the
/// constraints leave d = N − M ≥ 1 degrees of freedom: the static
/// (Guyan) condensation onto s.
///
/// With V an orthonormal basis of the null space of Φ_z (from its SVD), the
/// reduced matrices are M_r = Vᵀ M V, B_r = −Vᵀ (∂f/∂ż) V and
/// K_r = −Vᵀ (∂f/∂z) V − λ₀ᵀ Φ_zz(V, V) (symmetrised; Φ_zz(a, b) by
/// polarisation of γ). The other d − 1 motions follow the wheel
/// quasi-statically: the static mode w is the null-space motion with w_s = 1
/// that minimises wᵀ K w, i.e. the constrained deflection under a torque at s
/// alone (Guyan 1965, "Reduction of stiffness and mass matrices", AIAA J.
/// 3(2):380), and
///
/// ```text
/// J = wᵀ M w        b = wᵀ B w        c = wᵀ K w = 1 / (e_sᵀ V K_r⁻¹ Vᵀ e_s)
/// ```
///
/// c is exact for the static stiffness felt at s; J and b are the inertia and
/// damping of that shape (exact when d = 1, where w is the null vector of
/// [`linearize`] and the two agree; an approximation of the lowest mode
/// otherwise). K_r must be positive definite for a static mode to exist.
pub fn condense<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z0: &[f64; N],
    s: usize,
    step: f64,
) -> Result<Reduced<N, M>, LinearizeError> {
    null_space(sys, t, z0, s, step)?.condense()
}

/// The linear model at (t, z₀, ż = 0) on the null space of Φ_z, d = N − M
/// degrees of freedom: what [`condense`] reduces to one. With V an
/// orthonormal basis of the null space, M_r = Vᵀ M V, B_r = −Vᵀ (∂f/∂ż) V,
/// K_r = −Vᵀ (∂f/∂z) V − λ₀ᵀ Φ_zz(V, V), all d × d and symmetric.
#[derive(Clone, Debug, PartialEq)]
pub struct NullSpace<const N: usize, const M: usize> {
    /// The coordinate s the model is felt at (where [`NullSpace::admittance`] applies its force).
    pub coordinate: usize,
    /// V: d orthonormal vectors spanning the null space of Φ_z.
    pub basis: Vec<[f64; N]>,
    /// M_r.
    pub mass: Vec<Vec<f64>>,
    /// B_r.
    pub damping: Vec<Vec<f64>>,
    /// K_r.
    pub stiffness: Vec<Vec<f64>>,
    /// The part of K_r from the preload in the constraints, −λ₀ᵀ Φ_zz(V, V).
    pub preload_stiffness: Vec<Vec<f64>>,
    /// λ₀.
    pub lambda: [f64; M],
    /// ‖z̈‖∞ at (z₀, 0): zero at an equilibrium.
    pub residual_acceleration: f64,
}

/// The [`NullSpace`] model of `sys` at (t, z₀, ż = 0), felt at coordinate
/// `s`; `step` as for [`linearize`]. Errors as [`condense`]'s, but for the
/// stiffness, which is not factorised here.
pub fn null_space<S: Dae<N, M>, const N: usize, const M: usize>(
    sys: &S,
    t: f64,
    z0: &[f64; N],
    s: usize,
    step: f64,
) -> Result<NullSpace<N, M>, LinearizeError> {
    if N <= M {
        return Err(LinearizeError::NotOneDof { n: N, m: M, want: N.saturating_sub(1) });
    }
    if s >= N {
        return Err(LinearizeError::Coordinate(s));
    }
    let d = N - M;
    let mut terms = Terms::default();
    let zero = [0.0; N];
    sys.terms(t, z0, &zero, &mut terms);
    let motion = accelerations(t, &terms)?;
    let lambda = motion.lambda;
    // The null space of Φ_z: the last d right singular vectors (the full V of Φ_zᵀ Φ_z's eigenvectors).
    let jac = nalgebra::DMatrix::from_fn(M, N, |r, c| terms.jac[r][c]);
    let gram = jac.transpose() * &jac;
    let eig = nalgebra::SymmetricEigen::new(gram);
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let largest = eig.eigenvalues[order[N - 1]].max(f64::MIN_POSITIVE);
    // The d-th smallest must be zero and the (d+1)-th not: Φ_z has full rank M.
    let rank_gap = eig.eigenvalues[order[d]] / largest;
    if rank_gap < 1e-13 {
        return Err(LinearizeError::Singular { coordinate: s, pivot_ratio: rank_gap.max(0.0).sqrt() });
    }
    let basis: Vec<[f64; N]> = order[..d].iter().map(|&k| std::array::from_fn(|i| eig.eigenvectors[(i, k)])).collect();
    let dot = |a: &[f64; N], b: &[f64; N]| -> f64 { (0..N).map(|i| a[i] * b[i]).sum() };
    let mat = |m: &[[f64; N]; N], a: &[f64; N], b: &[f64; N]| -> f64 { (0..N).map(|i| a[i] * dot(&m[i], b)).sum() };

    // Directional derivatives of f along each basis vector, in z and in ż.
    let scale = step;
    let (mut plus, mut minus) = (Terms::default(), Terms::default());
    let mut fz = Vec::with_capacity(d);
    let mut fzd = Vec::with_capacity(d);
    for v in &basis {
        let vd: [f64; N] = v.map(|x| x * scale);
        sys.terms(t, z0, &vd, &mut plus);
        sys.terms(t, z0, &vd.map(|x| -x), &mut minus);
        fzd.push(std::array::from_fn::<f64, N, _>(|i| (plus.force[i] - minus.force[i]) / (2.0 * scale)));
        let zp: [f64; N] = std::array::from_fn(|i| z0[i] + vd[i]);
        let zm: [f64; N] = std::array::from_fn(|i| z0[i] - vd[i]);
        sys.terms(t, &zp, &zero, &mut plus);
        sys.terms(t, &zm, &zero, &mut minus);
        fz.push(std::array::from_fn::<f64, N, _>(|i| (plus.force[i] - minus.force[i]) / (2.0 * scale)));
    }
    // λ₀ᵀ Φ_zz(a, b) = −λ₀ᵀ (γ(a, b) − γ₀) by polarisation: γ(ż) − γ₀ = −Φ_zz(ż, ż) at rest in the inputs.
    let gamma_at = |zd: &[f64; N]| -> f64 {
        let mut at = Terms::default();
        sys.terms(t, z0, zd, &mut at);
        (0..M).map(|r| lambda[r] * (at.gamma[r] - terms.gamma[r])).sum()
    };
    let diag: Vec<f64> = basis.iter().map(&gamma_at).collect();
    let (mut mr, mut br, mut kr, mut kpre) = (vec![vec![0.0; d]; d], vec![vec![0.0; d]; d], vec![vec![0.0; d]; d], vec![vec![0.0; d]; d]);
    for a in 0..d {
        for b in a..d {
            let lg = if a == b {
                diag[a]
            } else {
                let sum: [f64; N] = std::array::from_fn(|i| basis[a][i] + basis[b][i]);
                0.5 * (gamma_at(&sum) - diag[a] - diag[b])
            };
            mr[a][b] = mat(&terms.mass, &basis[a], &basis[b]);
            br[a][b] = -0.5 * (dot(&basis[a], &fzd[b]) + dot(&basis[b], &fzd[a]));
            kpre[a][b] = -lg;
            kr[a][b] = -0.5 * (dot(&basis[a], &fz[b]) + dot(&basis[b], &fz[a])) + kpre[a][b];
            for m in [&mut mr, &mut br, &mut kr, &mut kpre] {
                m[b][a] = m[a][b];
            }
        }
    }
    Ok(NullSpace {
        coordinate: s,
        basis,
        mass: mr,
        damping: br,
        stiffness: kr,
        preload_stiffness: kpre,
        lambda,
        residual_acceleration: motion.zdd.iter().fold(0.0f64, |a, x| a.max(x.abs())),
    })
}

impl<const N: usize, const M: usize> NullSpace<N, M> {
    /// The static (Guyan) condensation onto the coordinate ([`condense`]).
    pub fn condense(&self) -> Result<Reduced<N, M>, LinearizeError> {
        let (s, d, basis) = (self.coordinate, self.basis.len(), &self.basis);
        let (mr, br, kr, kpre) = (&self.mass, &self.damping, &self.stiffness, &self.preload_stiffness);
        // The static mode: η = K_r⁻¹ Vᵀ e_s scaled so that w_s = (V η)_s = 1.
        let k = nalgebra::DMatrix::from_fn(d, d, |a, b| kr[a][b]);
        let chol = nalgebra::Cholesky::new(k).ok_or(LinearizeError::NotPositive)?;
        let rhs = nalgebra::DVector::from_fn(d, |a, _| basis[a][s]);
        let eta = chol.solve(&rhs);
        let ws: f64 = (0..d).map(|a| basis[a][s] * eta[a]).sum();
        if ws.abs() < 1e-13 {
            return Err(LinearizeError::Singular { coordinate: s, pivot_ratio: ws.abs() });
        }
        let eta: Vec<f64> = eta.iter().map(|e| e / ws).collect();
        let quad = |m: &Vec<Vec<f64>>| -> f64 { (0..d).map(|a| eta[a] * (0..d).map(|b| m[a][b] * eta[b]).sum::<f64>()).sum() };
        let mode: [f64; N] = std::array::from_fn(|i| (0..d).map(|a| basis[a][i] * eta[a]).sum());
        Ok(Reduced {
            mode,
            inertia: quad(mr),
            damping: quad(br),
            stiffness: quad(kr),
            preload_stiffness: quad(kpre),
            lambda: self.lambda,
            residual_acceleration: self.residual_acceleration,
        })
    }

    /// The exact admittance of the linear model at the coordinate, as (re,
    /// im): the rate ṡ per unit force at s at angular frequency ω \[rad/s\],
    ///
    /// ```text
    /// H(jω) = jω e_sᵀ V (K_r − ω² M_r + jω B_r)⁻¹ Vᵀ e_s,
    /// ```
    ///
    /// every mode included (the condensation keeps the static one); NaN
    /// where the matrix is singular.
    pub fn admittance(&self, omega: f64) -> (f64, f64) {
        use nalgebra::Complex;
        let d = self.basis.len();
        let a = nalgebra::DMatrix::from_fn(d, d, |i, j| {
            Complex::new(self.stiffness[i][j] - omega * omega * self.mass[i][j], omega * self.damping[i][j])
        });
        let e = nalgebra::DVector::from_fn(d, |i, _| Complex::new(self.basis[i][self.coordinate], 0.0));
        match a.lu().solve(&e) {
            Some(x) => {
                let h = Complex::new(0.0, omega) * e.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<Complex<f64>>();
                (h.re, h.im)
            }
            None => (f64::NAN, f64::NAN),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three masses on a line: z₀ on a spring k₁ and damper b₁ to the ground,
    /// z₁ on a spring k₂ to z₀, z₂ tied to z₁ by the constraint z₂ − z₁ = 0
    /// (N = 3, M = 1, two degrees of freedom), with a preload P through a
    /// constraint that is linear, so its geometric term vanishes.
    struct Chain {
        m: [f64; 3],
        k: [f64; 2],
        b1: f64,
    }

    impl Dae<3, 1> for Chain {
        fn terms(&self, _: f64, z: &[f64; 3], zd: &[f64; 3], out: &mut Terms<3, 1>) {
            out.mass = [[self.m[0], 0.0, 0.0], [0.0, self.m[1], 0.0], [0.0, 0.0, self.m[2]]];
            let stretch = z[1] - z[0];
            out.force = [-self.k[0] * z[0] - self.b1 * zd[0] + self.k[1] * stretch, -self.k[1] * stretch, 0.0];
            out.phi = [z[2] - z[1]];
            out.jac = [[0.0, -1.0, 1.0]];
            out.phi_t = [0.0];
            out.gamma = [0.0];
        }
    }

    /// The wheel-like coordinate z₀ feels k₁ alone (the rest follows it
    /// without force), the inertia of all three masses and the damper b₁.
    #[test]
    fn the_static_condensation_of_a_chain_is_its_closed_form() {
        let sys = Chain { m: [1.0, 2.0, 0.5], k: [300.0, 50.0], b1: 4.0 };
        let r = condense(&sys, 0.0, &[0.0; 3], 0, 1e-6).unwrap();
        assert!((r.stiffness - 300.0).abs() < 1e-8, "{r:?}");
        assert!((r.inertia - 3.5).abs() < 1e-12, "{r:?}");
        assert!((r.damping - 4.0).abs() < 1e-8, "{r:?}");
        assert!((r.mode[0] - 1.0).abs() < 1e-15 && (r.mode[1] - 1.0).abs() < 1e-12 && (r.mode[2] - 1.0).abs() < 1e-12, "{:?}", r.mode);
        // Felt at z₁ instead, the chain is k₁ and k₂ in series.
        let r1 = condense(&sys, 0.0, &[0.0; 3], 1, 1e-6).unwrap();
        let series = 1.0 / (1.0 / 300.0 + 1.0 / 50.0);
        assert!((r1.stiffness - series).abs() < 1e-8, "{} vs {series}", r1.stiffness);
    }

    /// The null-space model's admittance at z₀ is the chain's closed form:
    /// the two motions z₀ and z₁ = z₂ with Z(jω) = [[k₁ + k₂ − ω² m₀ + jω b₁,
    /// −k₂], [−k₂, k₂ − ω² (m₁ + m₂)]], H = jω (Z⁻¹)₀₀; at low frequency it
    /// tends to the condensation's jω/c.
    #[test]
    fn the_null_space_admittance_of_a_chain_is_its_closed_form() {
        let sys = Chain { m: [1.0, 2.0, 0.5], k: [300.0, 50.0], b1: 4.0 };
        let n = null_space(&sys, 0.0, &[0.0; 3], 0, 1e-6).unwrap();
        assert_eq!(n.basis.len(), 2);
        for omega in [0.1, 3.0, 4.47, 12.0, 40.0] {
            let (z00, z01, z11) = (
                (sys.k[0] + sys.k[1] - omega * omega * sys.m[0], omega * sys.b1),
                -sys.k[1],
                sys.k[1] - omega * omega * (sys.m[1] + sys.m[2]),
            );
            // (Z⁻¹)₀₀ = z11 / (z00 z11 − z01²), then times jω.
            let det = (z00.0 * z11 - z01 * z01, z00.1 * z11);
            let inv = (z11 * det.0 / (det.0 * det.0 + det.1 * det.1), -z11 * det.1 / (det.0 * det.0 + det.1 * det.1));
            let want = (-omega * inv.1, omega * inv.0);
            let got = n.admittance(omega);
            let size = (want.0 * want.0 + want.1 * want.1).sqrt();
            assert!((got.0 - want.0).abs() < 1e-8 * size && (got.1 - want.1).abs() < 1e-8 * size, "ω {omega}: {got:?} vs {want:?}");
        }
        let c = n.condense().unwrap().stiffness;
        let (re, im) = n.admittance(1e-3);
        assert!(re.abs() < 1e-9 && (im / 1e-3 - 1.0 / c).abs() < 1e-6 / c, "the static compliance is the condensation's");
    }

    /// With one degree of freedom the condensation is the null-vector linearisation.
    #[test]
    fn with_one_degree_of_freedom_it_is_the_linearisation() {
        struct Tied(Chain);
        impl Dae<3, 2> for Tied {
            fn terms(&self, t: f64, z: &[f64; 3], zd: &[f64; 3], out: &mut Terms<3, 2>) {
                let mut one = Terms::<3, 1>::default();
                self.0.terms(t, z, zd, &mut one);
                out.mass = one.mass;
                out.force = one.force;
                // z₁ = 2 z₀ besides z₂ = z₁.
                out.phi = [one.phi[0], z[1] - 2.0 * z[0]];
                out.jac = [one.jac[0], [-2.0, 1.0, 0.0]];
                out.phi_t = [0.0; 2];
                out.gamma = [0.0; 2];
            }
        }
        let sys = Tied(Chain { m: [1.0, 2.0, 0.5], k: [300.0, 50.0], b1: 4.0 });
        let a = linearize(&sys, 0.0, &[0.0; 3], 0, 1e-6).unwrap();
        let b = condense(&sys, 0.0, &[0.0; 3], 0, 1e-6).unwrap();
        for (x, y) in [(a.stiffness, b.stiffness), (a.inertia, b.inertia), (a.damping, b.damping)] {
            assert!((x - y).abs() <= 1e-10 * x.abs(), "{x} vs {y}");
        }
        // J = m₀ + 4 (m₁ + m₂), c = k₁ + k₂ (2 − 1)².
        assert!((a.inertia - 11.0).abs() < 1e-12 && (a.stiffness - 350.0).abs() < 1e-8, "{a:?}");
    }
}

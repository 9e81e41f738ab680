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

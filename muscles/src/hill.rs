//! A Hill-type muscle with a **rigid tendon**, for the quasi-static case.
//!
//! The curves are those of De Groote, Kinney, Rao & Fregly 2016, "Evaluation
//! of direct collocation optimal control problem formulations for solving the
//! muscle redundancy problem", Ann. Biomed. Eng. 44(10):2922–2936
//! (supplement), exactly as OpenSim implements them in
//! `OpenSim/Actuators/DeGrooteFregly2016Muscle.h` and `.cpp`
//! (opensim-core; every constant below was checked against that file, whose
//! values differ slightly from the supplement's so that f_L(1) = 1,
//! f_V(0) = 1 and f_V(−1) = 0).
//!
//! With a rigid tendon the tendon length is its slack length l_ts, so the
//! fibre length follows from the path length l_mt alone (no equilibrium to
//! solve), which is what static optimisation at a posture needs. The
//! pennation model is OpenSim's constant thickness
//! (`calcMuscleLengthInfoHelper`; Millard et al. 2013's fixed-width model):
//!
//! ```text
//! h = l_opt sin α_opt                 (the fibre width, constant)
//! l_m cos α = l_mt − l_ts             (rigid tendon)
//! l_m = sqrt((l_mt − l_ts)² + h²),    cos α = (l_mt − l_ts) / l_m,   l̃ = l_m / l_opt
//! ```
//!
//! and the force along the tendon at activation a and zero fibre velocity is
//!
//! ```text
//! F = F_max (a f_L(l̃) + f_PE(l̃)) cos α
//! ```
//!
//! What it leaves out: tendon compliance (except in
//! [`short_range_stiffness`]'s optional series tendon), activation dynamics,
//! fibre damping, and the `active_force_width_scale` of OpenSim (taken as 1).

use model_runtime::model::muscle_parameter;

/// b₁₁ of the active force–length curve (OpenSim `DeGrooteFregly2016Muscle.h`,
/// modified from the supplement so that f_L(1) = 1).
pub const B11: f64 = 0.8150671134243542;
/// b₂₁ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B21: f64 = 1.055033428970575;
/// b₃₁ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B31: f64 = 0.162384573599574;
/// b₄₁ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B41: f64 = 0.063303448465465;
/// b₁₂ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B12: f64 = 0.433004984392647;
/// b₂₂ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B22: f64 = 0.716775413397760;
/// b₃₂ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B32: f64 = -0.029947116970696;
/// b₄₂ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B42: f64 = 0.200356847296188;
/// b₁₃ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B13: f64 = 0.1;
/// b₂₃ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B23: f64 = 1.0;
/// b₃₃ = 0.5·sqrt(0.5) (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B33: f64 = 0.353553390593274;
/// b₄₃ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const B43: f64 = 0.0;

/// kPE, the exponential shape factor of the passive force–length curve
/// (OpenSim `DeGrooteFregly2016Muscle.h`; De Groote et al. 2016 supplement).
pub const K_PE: f64 = 4.0;
/// e₀, the passive fibre strain at one normalised force: OpenSim's default of
/// `passive_fiber_strain_at_one_norm_force` (`DeGrooteFregly2016Muscle.cpp`,
/// `constructProperties`).
pub const PASSIVE_FIBER_STRAIN_AT_ONE_NORM_FORCE: f64 = 0.6;
/// The smallest normalised fibre length of the curves' domain, where the
/// passive curve passes through zero (OpenSim `m_minNormFiberLength`).
pub const MIN_NORM_FIBER_LENGTH: f64 = 0.2;
/// The largest normalised fibre length of the curves' domain (OpenSim `m_maxNormFiberLength`).
pub const MAX_NORM_FIBER_LENGTH: f64 = 1.8;

/// d₁ of the force–velocity curve (OpenSim `DeGrooteFregly2016Muscle.h`,
/// re-solved from the supplement's so that f_V(−1) = 0 and f_V(0) = 1).
pub const D1: f64 = -0.3211346127989808;
/// d₂ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const D2: f64 = -8.149;
/// d₃ (OpenSim `DeGrooteFregly2016Muscle.h`).
pub const D3: f64 = -0.374;
/// d₄ (OpenSim `DeGrooteFregly2016Muscle.h`, re-solved as d₁).
pub const D4: f64 = 0.8825327733249912;
/// v_max in optimal fibre lengths per second: OpenSim's default of the
/// `max_contraction_velocity` property (`OpenSim/Simulation/Model/Muscle.cpp`,
/// `constructProperties`, 10.0); the fibre velocity is normalised as
/// ṽ = v_m / (v_max l_opt) (`DeGrooteFregly2016Muscle.cpp`, `calcFiberVelocityInfoHelper`).
pub const MAX_CONTRACTION_VELOCITY: f64 = 10.0;

/// c₁ of OpenSim's tendon force–length curve f_T(l̃_T) = c₁ exp(k_T (l̃_T − c₂)) − c₃
/// (`DeGrooteFregly2016Muscle.h`).
pub const TENDON_C1: f64 = 0.2;
/// c₂ of the tendon curve (OpenSim uses 1.0 where the supplement has 0.995).
pub const TENDON_C2: f64 = 1.0;
/// c₃ of the tendon curve (OpenSim uses 0.2 where the supplement has 0.25).
pub const TENDON_C3: f64 = 0.2;
/// The tendon strain at one normalised force: OpenSim's default of
/// `tendon_strain_at_one_norm_force` (`DeGrooteFregly2016Muscle.cpp`), 0.049.
pub const TENDON_STRAIN_AT_ONE_NORM_FORCE: f64 = 0.049;

/// γ of the short-range stiffness k = γ F / l_opt: 23.4, the value that Cui,
/// Perreault, Maas & Sandercock 2008, "Modeling short-range stiffness of
/// feline lower hindlimb muscles", J. Biomech. 41(9):1945–1952, found uniform
/// across muscles, as used for human muscles by De Groote, Allen & Ting 2017,
/// "Contribution of muscle short-range stiffness to initial changes in joint
/// kinetics and kinematics during perturbations to standing balance: a
/// simulation study", J. Biomech. 55:71–77. (The number is the one the issue
/// gives with these citations; only the papers' abstracts could be read here,
/// so the value was not checked against their tables.)
pub const SHORT_RANGE_STIFFNESS_GAMMA: f64 = 23.4;

/// What is wrong with a muscle's parameters or its length.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MuscleError {
    /// A parameter is not finite, or out of its range.
    #[error(
        "muscle {muscle}: {parameter} is {value}, it must be {expected}; fix the muscle's parameters in the topology file (or the row given to MuscleParameters::from_row)"
    )]
    BadParameter {
        /// The muscle's index.
        muscle: usize,
        /// The parameter's name, as in the topology file.
        parameter: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// The path length is not finite.
    #[error("muscle {muscle}: the path length is {length}, not a finite number; check the posture it was evaluated at")]
    NonFiniteLength {
        /// The muscle's index.
        muscle: usize,
        /// The length given.
        length: f64,
    },
    /// The path is not longer than the tendon slack length: with a rigid
    /// tendon the fibre would have no length along the tendon.
    #[error(
        "muscle {muscle}: the path is {path_length} m long, not longer than the tendon slack length {tendon_slack_length} m, so a rigid tendon leaves no fibre; shorten tendon_slack_length below the shortest path length over the postures used, or check the path's points"
    )]
    PathShorterThanTendon {
        /// The muscle's index.
        muscle: usize,
        /// l_mt (m).
        path_length: f64,
        /// l_ts (m).
        tendon_slack_length: f64,
    },
    /// The normalised fibre length is outside the curves' domain
    /// [`MIN_NORM_FIBER_LENGTH`]…[`MAX_NORM_FIBER_LENGTH`] (outside it the
    /// passive curve turns negative, and OpenSim warns that the forces "may be incorrect").
    #[error(
        "muscle {muscle}: the normalised fibre length is {normalized_fiber_length:.4}, outside the curves' domain {min}…{max} (path {path_length} m); fit optimal_fiber_length and tendon_slack_length so that l_mt − l_ts stays near l_opt cos α_opt over the postures used"
    )]
    FiberLengthOutOfRange {
        /// The muscle's index.
        muscle: usize,
        /// l̃ = l_m / l_opt.
        normalized_fiber_length: f64,
        /// l_mt (m).
        path_length: f64,
        /// The domain's lower end.
        min: f64,
        /// The domain's upper end.
        max: f64,
    },
}

/// The Hill-type parameters of one muscle, in the columns of
/// [`model_runtime::model::muscle_parameter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleParameters {
    /// F_max, the maximum isometric force (N).
    pub max_isometric_force: f64,
    /// l_opt, the optimal fibre length (m).
    pub optimal_fiber_length: f64,
    /// l_ts, the tendon slack length (m).
    pub tendon_slack_length: f64,
    /// α_opt, the pennation angle at the optimal fibre length (rad).
    pub pennation_angle: f64,
}

impl MuscleParameters {
    /// From one row of [`MusclePaths::muscle_parameters`](model_runtime::model::MusclePaths::muscle_parameters).
    /// Nothing is checked here: call [`MuscleParameters::validate`].
    pub fn from_row(row: &[f64; 4]) -> Self {
        MuscleParameters {
            max_isometric_force: row[muscle_parameter::MAX_ISOMETRIC_FORCE],
            optimal_fiber_length: row[muscle_parameter::OPTIMAL_FIBER_LENGTH],
            tendon_slack_length: row[muscle_parameter::TENDON_SLACK_LENGTH],
            pennation_angle: row[muscle_parameter::PENNATION_ANGLE],
        }
    }

    /// Checks that F_max, l_opt and l_ts are positive and finite and that
    /// 0 ≤ α_opt < π/2 (OpenSim's range, `extendFinalizeFromProperties`);
    /// `muscle` is the index the error names.
    pub fn validate(&self, muscle: usize) -> Result<(), MuscleError> {
        let positive = [
            (muscle_parameter::NAMES[muscle_parameter::MAX_ISOMETRIC_FORCE], self.max_isometric_force),
            (muscle_parameter::NAMES[muscle_parameter::OPTIMAL_FIBER_LENGTH], self.optimal_fiber_length),
            (muscle_parameter::NAMES[muscle_parameter::TENDON_SLACK_LENGTH], self.tendon_slack_length),
        ];
        for (parameter, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(MuscleError::BadParameter { muscle, parameter, value, expected: "positive and finite" });
            }
        }
        let alpha = self.pennation_angle;
        if !(alpha.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&alpha)) {
            return Err(MuscleError::BadParameter {
                muscle,
                parameter: muscle_parameter::NAMES[muscle_parameter::PENNATION_ANGLE],
                value: alpha,
                expected: "in 0 ≤ α < π/2 (radians)",
            });
        }
        Ok(())
    }
}

/// One Gaussian-like term of f_L: b₁ exp(−½ (x − b₂)² / (b₃ + b₄ x)²) and its
/// derivative (OpenSim `calcGaussianLikeCurve` and `…Derivative`; the
/// supplement's denominator should be squared, as OpenSim notes).
fn gaussian_like(x: f64, b1: f64, b2: f64, b3: f64, b4: f64) -> (f64, f64) {
    let s = b3 + b4 * x;
    let d = x - b2;
    let g = b1 * (-0.5 * d * d / (s * s)).exp();
    // d/dx: g · (−d/s² + d² b4 / s³) = g (b2 − x)(b3 + b2 b4) / s³ (OpenSim's form).
    (g, g * (b2 - x) * (b3 + b2 * b4) / (s * s * s))
}

/// f_L(l̃), the active force–length multiplier: the sum of three
/// Gaussian-like terms with (b₁ⱼ, b₂ⱼ, b₃ⱼ, b₄ⱼ), j = 1…3 (De Groote et al.
/// 2016 supplement; OpenSim `calcActiveForceLengthMultiplier`). f_L(1) = 1.
pub fn active_force_length(l: f64) -> f64 {
    active_force_length_and_derivative(l).0
}

/// f_L(l̃) and df_L/dl̃ (OpenSim `calcActiveForceLengthMultiplierDerivative`).
pub fn active_force_length_and_derivative(l: f64) -> (f64, f64) {
    let (g1, d1) = gaussian_like(l, B11, B21, B31, B41);
    let (g2, d2) = gaussian_like(l, B12, B22, B32, B42);
    let (g3, d3) = gaussian_like(l, B13, B23, B33, B43);
    (g1 + g2 + g3, d1 + d2 + d3)
}

/// f_PE(l̃), the passive force–length multiplier, shifted so that it is zero
/// at [`MIN_NORM_FIBER_LENGTH`] (OpenSim `calcPassiveForceMultiplier`):
///
/// ```text
/// f_PE = (exp(kPE (l̃ − 1)/e₀) − o) / (exp(kPE) − o),   o = exp(kPE (0.2 − 1)/e₀)
/// ```
pub fn passive_force_length(l: f64) -> f64 {
    passive_force_length_and_derivative(l).0
}

/// f_PE(l̃) and df_PE/dl̃ = (kPE/e₀) exp(kPE (l̃ − 1)/e₀) / (exp(kPE) − o)
/// (OpenSim `calcPassiveForceMultiplierDerivative`).
pub fn passive_force_length_and_derivative(l: f64) -> (f64, f64) {
    let e0 = PASSIVE_FIBER_STRAIN_AT_ONE_NORM_FORCE;
    let offset = (K_PE * (MIN_NORM_FIBER_LENGTH - 1.0) / e0).exp();
    let denom = K_PE.exp() - offset;
    let e = (K_PE * (l - 1.0) / e0).exp();
    ((e - offset) / denom, K_PE / e0 * e / denom)
}

/// f_V(ṽ), the force–velocity multiplier at the normalised fibre velocity
/// ṽ = v_m / (v_max l_opt), positive when lengthening (OpenSim
/// `calcForceVelocityMultiplier`):
///
/// ```text
/// f_V = d₁ ln(t + sqrt(t² + 1)) + d₄,   t = d₂ ṽ + d₃
/// ```
pub fn force_velocity(v: f64) -> f64 {
    let t = D2 * v + D3;
    D1 * (t + (t * t + 1.0).sqrt()).ln() + D4
}

/// df_V/dṽ at ṽ = 0: d(asinh t)/dt = 1/sqrt(t² + 1), so f_V'(0) = d₁ d₂ / sqrt(d₃² + 1)
/// (≈ 2.45, the derivative of [`force_velocity`]; positive: the force rises
/// with the lengthening velocity).
pub fn force_velocity_slope_at_zero() -> f64 {
    D1 * D2 / (D3 * D3 + 1.0).sqrt()
}

/// A muscle at a path length, at zero fibre velocity (the output of [`at_length`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MuscleState {
    /// l_m, the fibre length (m).
    pub fiber_length: f64,
    /// l̃ = l_m / l_opt.
    pub normalized_fiber_length: f64,
    /// cos α, the cosine of the pennation angle at this length.
    pub cos_pennation: f64,
    /// f_L(l̃), the active force–length multiplier.
    pub active_force_length_multiplier: f64,
    /// F_max f_L(l̃) cos α (N): the force along the tendon at full activation
    /// without the passive part, at zero velocity.
    pub active_force_at_full_activation: f64,
    /// d/dl_mt of [`Self::active_force_at_full_activation`] (N/m).
    pub active_force_derivative: f64,
    /// F_max f_PE(l̃) cos α (N): the passive force along the tendon.
    pub passive_force: f64,
    /// d/dl_mt of [`Self::passive_force`] (N/m).
    pub passive_force_derivative: f64,
}

impl MuscleState {
    /// The force along the tendon at activation a: a F_act + F_pas (N).
    pub fn force(&self, activation: f64) -> f64 {
        activation * self.active_force_at_full_activation + self.passive_force
    }

    /// The stiffness of the force–length curves at activation a,
    /// dF/dl_mt = a dF_act/dl_mt + dF_pas/dl_mt (N/m): the slope of the
    /// static curves, an alternative to the [`short_range_stiffness`] for
    /// slow changes.
    pub fn force_length_stiffness(&self, activation: f64) -> f64 {
        activation * self.active_force_derivative + self.passive_force_derivative
    }
}

/// The muscle `muscle` (its index, for the errors) with parameters `p` at
/// the path length `l_mt` (m), with a rigid tendon and zero fibre velocity
/// (the equations are in the [module docs](self)).
///
/// The derivatives with respect to l_mt follow from dl_m/dl_mt = cos α and
/// d cos α/dl_mt = sin²α / l_m:
///
/// ```text
/// dF_act/dl_mt = F_max (f_L'(l̃) cos²α / l_opt + f_L(l̃) sin²α / l_m)
/// ```
///
/// and the same with f_PE for the passive force.
///
/// Errors: [`MuscleError::BadParameter`] (from [`MuscleParameters::validate`]),
/// [`MuscleError::NonFiniteLength`], [`MuscleError::PathShorterThanTendon`]
/// when l_mt ≤ l_ts, and [`MuscleError::FiberLengthOutOfRange`] when l̃ is
/// outside 0.2…1.8.
pub fn at_length(muscle: usize, p: &MuscleParameters, l_mt: f64) -> Result<MuscleState, MuscleError> {
    p.validate(muscle)?;
    if !l_mt.is_finite() {
        return Err(MuscleError::NonFiniteLength { muscle, length: l_mt });
    }
    let along = l_mt - p.tendon_slack_length;
    if along <= 0.0 {
        return Err(MuscleError::PathShorterThanTendon { muscle, path_length: l_mt, tendon_slack_length: p.tendon_slack_length });
    }
    let h = p.optimal_fiber_length * p.pennation_angle.sin();
    let l_m = along.hypot(h);
    let cos = along / l_m;
    let sin2 = (h / l_m) * (h / l_m);
    let l = l_m / p.optimal_fiber_length;
    if !(MIN_NORM_FIBER_LENGTH..=MAX_NORM_FIBER_LENGTH).contains(&l) {
        return Err(MuscleError::FiberLengthOutOfRange {
            muscle,
            normalized_fiber_length: l,
            path_length: l_mt,
            min: MIN_NORM_FIBER_LENGTH,
            max: MAX_NORM_FIBER_LENGTH,
        });
    }
    let (fl, dfl) = active_force_length_and_derivative(l);
    let (fpe, dfpe) = passive_force_length_and_derivative(l);
    let fmax = p.max_isometric_force;
    let along_derivative = |f: f64, df: f64| fmax * (df * cos * cos / p.optimal_fiber_length + f * sin2 / l_m);
    Ok(MuscleState {
        fiber_length: l_m,
        normalized_fiber_length: l,
        cos_pennation: cos,
        active_force_length_multiplier: fl,
        active_force_at_full_activation: fmax * fl * cos,
        active_force_derivative: along_derivative(fl, dfl),
        passive_force: fmax * fpe * cos,
        passive_force_derivative: along_derivative(fpe, dfpe),
    })
}

/// Every muscle of a model at once: `params` are the rows of
/// [`MusclePaths::muscle_parameters`](model_runtime::model::MusclePaths::muscle_parameters),
/// `lengths` the path lengths (`MuscleData::lengths`); the first muscle that
/// fails stops it with its error (which names it).
pub fn states_at<const NM: usize>(params: &[[f64; 4]; NM], lengths: &[f64; NM], out: &mut [MuscleState; NM]) -> Result<(), MuscleError> {
    for m in 0..NM {
        out[m] = at_length(m, &MuscleParameters::from_row(&params[m]), lengths[m])?;
    }
    Ok(())
}

/// The slope of OpenSim's normalised tendon curve at the normalised tendon
/// force f̃_T, df_T/dl̃_T = c₁ k_T exp(k_T (l̃_T − c₂)) = k_T (f̃_T + c₃)
/// (from `calcTendonForceMultiplierDerivative` with f̃_T = c₁ exp(…) − c₃),
/// with k_T = ln((1 + c₃)/c₁) / (1 + ε₀ − c₂) (`getTendonStiffnessParameter`)
/// for ε₀ = [`TENDON_STRAIN_AT_ONE_NORM_FORCE`]: k_T = ln 6 / 0.049 ≈ 36.6.
pub fn normalized_tendon_slope(normalized_force: f64) -> f64 {
    let k_t = ((1.0 + TENDON_C3) / TENDON_C1).ln() / (1.0 + TENDON_STRAIN_AT_ONE_NORM_FORCE - TENDON_C2);
    k_t * (normalized_force + TENDON_C3)
}

/// The tendon stiffness in series: k_t = (F_max / l_ts) df_T/dl̃_T at the
/// tendon force F (OpenSim `calcTendonStiffness`; the slope is
/// [`normalized_tendon_slope`] at f̃_T = F / F_max), N/m.
pub fn tendon_stiffness(p: &MuscleParameters, force: f64) -> f64 {
    p.max_isometric_force / p.tendon_slack_length * normalized_tendon_slope(force / p.max_isometric_force)
}

/// The short-range stiffness of a muscle that carries the force `force` (N):
/// k_m = γ F / l_opt (N/m), with γ = [`SHORT_RANGE_STIFFNESS_GAMMA`] for the
/// value of Cui et al. 2008, as De Groote, Allen & Ting 2017 use it. The force
/// is meant to be the active part (De Groote et al. 2017 scale it by the
/// active fibre force); the caller chooses. `optimal_fiber_length` must be
/// positive (as [`MuscleParameters::validate`] checks).
pub fn short_range_stiffness(force: f64, optimal_fiber_length: f64, gamma: f64) -> f64 {
    gamma * force / optimal_fiber_length
}

/// The short-range stiffness of the fibre in series with the tendon,
/// 1/k = 1/k_m + 1/k_t, with k_m from [`short_range_stiffness`] at the
/// muscle's active force and k_t from [`tendon_stiffness`] at its total force
/// (series springs carry the same force). Zero when k_m is zero. `p` must
/// have passed [`MuscleParameters::validate`].
pub fn short_range_stiffness_with_tendon(p: &MuscleParameters, active_force: f64, total_force: f64, gamma: f64) -> f64 {
    let k_m = short_range_stiffness(active_force, p.optimal_fiber_length, gamma);
    let k_t = tendon_stiffness(p, total_force);
    if k_m == 0.0 { 0.0 } else { k_m * k_t / (k_m + k_t) }
}

/// The damping of a muscle about zero velocity, along the path (N·s/m).
///
/// With a rigid tendon the fibre velocity is v_m = v_mt cos α
/// (`calcFiberVelocityInfoHelper`), normalised ṽ = v_m / (v_max l_opt); the
/// force along the tendon is F = F_max (a f_L f_V(ṽ) + f_PE) cos α, so
///
/// ```text
/// b = ∂F/∂v_mt |ṽ=0 = a F_max f_L cos²α f_V'(0) / (v_max l_opt)
/// ```
///
/// with f_V'(0) = [`force_velocity_slope_at_zero`] and v_max =
/// [`MAX_CONTRACTION_VELOCITY`] (l_opt/s). b ≥ 0: the tension rises when the
/// muscle lengthens, so it resists lengthening (in joint terms
/// τ = −B q̇ with B = Σ b r rᵀ, see [`crate::stiffness`]).
pub fn damping(activation: f64, p: &MuscleParameters, state: &MuscleState) -> f64 {
    let c = state.cos_pennation;
    activation * p.max_isometric_force * state.active_force_length_multiplier * c * c * force_velocity_slope_at_zero()
        / (MAX_CONTRACTION_VELOCITY * p.optimal_fiber_length)
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: MuscleParameters =
        MuscleParameters { max_isometric_force: 800.0, optimal_fiber_length: 0.12, tendon_slack_length: 0.2, pennation_angle: 0.3 };

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn curves_pass_through_their_key_points() {
        // f_L(1) = 1 (OpenSim's reason for b11), f_V(0) = 1 and f_V(−1) = 0 (for d1, d4).
        assert!(close(active_force_length(1.0), 1.0, 1e-9), "{}", active_force_length(1.0));
        assert!(close(force_velocity(0.0), 1.0, 1e-12));
        assert!(force_velocity(-1.0).abs() < 1e-12, "{}", force_velocity(-1.0));
        // f_PE(0.2) = 0 by the offset, f_PE(1 + e0) = 1 up to the offset's share.
        assert!(passive_force_length(MIN_NORM_FIBER_LENGTH).abs() < 1e-15);
        let e0 = PASSIVE_FIBER_STRAIN_AT_ONE_NORM_FORCE;
        assert!(close(passive_force_length(1.0 + e0), 1.0, 1e-12));
        // f_L peaks near 1: its derivative changes sign there.
        assert!(active_force_length_and_derivative(0.95).1 > 0.0 && active_force_length_and_derivative(1.1).1 < 0.0);
    }

    #[test]
    fn curve_derivatives_match_central_differences() {
        let h = 1e-6;
        for i in 0..=32 {
            let l = 0.3 + 1.4 * f64::from(i) / 32.0;
            let (_, d) = active_force_length_and_derivative(l);
            let fd = (active_force_length(l + h) - active_force_length(l - h)) / (2.0 * h);
            // central difference: error ~ h² f''' / 6 ≪ 1e-7 for these smooth curves
            assert!(close(d, fd, 1e-7), "f_L' at {l}: {d} vs {fd}");
            let (_, d) = passive_force_length_and_derivative(l);
            let fd = (passive_force_length(l + h) - passive_force_length(l - h)) / (2.0 * h);
            assert!(close(d, fd, 1e-7), "f_PE' at {l}: {d} vs {fd}");
        }
        let fd = (force_velocity(h) - force_velocity(-h)) / (2.0 * h);
        assert!(close(force_velocity_slope_at_zero(), fd, 1e-8), "{} vs {fd}", force_velocity_slope_at_zero());
    }

    #[test]
    fn pennation_keeps_the_thickness_and_the_tendon_rigid() {
        let l_mt = 0.31;
        let s = at_length(0, &P, l_mt).unwrap();
        let sin = (1.0 - s.cos_pennation * s.cos_pennation).sqrt();
        assert!(close(s.fiber_length * sin, P.optimal_fiber_length * P.pennation_angle.sin(), 1e-14));
        assert!(close(s.fiber_length * s.cos_pennation, l_mt - P.tendon_slack_length, 1e-14));
        assert!(close(
            s.active_force_at_full_activation,
            P.max_isometric_force * active_force_length(s.normalized_fiber_length) * s.cos_pennation,
            1e-14
        ));
        // at l_mt = l_ts + l_opt cos α_opt the fibre is at its optimal length
        let s = at_length(0, &P, P.tendon_slack_length + P.optimal_fiber_length * P.pennation_angle.cos()).unwrap();
        assert!(close(s.normalized_fiber_length, 1.0, 1e-14));
        assert!(close(s.cos_pennation, P.pennation_angle.cos(), 1e-14));
    }

    #[test]
    fn force_derivatives_match_central_differences() {
        let h = 1e-7;
        for p in [P, MuscleParameters { pennation_angle: 0.0, ..P }, MuscleParameters { pennation_angle: 0.8, ..P }] {
            for i in 0..=20 {
                let l_mt = 0.2 + 0.04 + 0.14 * f64::from(i) / 20.0;
                let s = at_length(3, &p, l_mt).unwrap();
                let (a, b) = (at_length(3, &p, l_mt + h).unwrap(), at_length(3, &p, l_mt - h).unwrap());
                let fd_act = (a.active_force_at_full_activation - b.active_force_at_full_activation) / (2.0 * h);
                let fd_pas = (a.passive_force - b.passive_force) / (2.0 * h);
                // forces ~1e3 N, round-off ~1e-13·1e3/1e-7 = 1e-3 N/m against slopes ~1e4 N/m
                assert!(
                    close(s.active_force_derivative, fd_act, 1e-6),
                    "α {} l_mt {l_mt}: {} vs {fd_act}",
                    p.pennation_angle,
                    s.active_force_derivative
                );
                assert!(
                    close(s.passive_force_derivative, fd_pas, 1e-6),
                    "α {} l_mt {l_mt}: {} vs {fd_pas}",
                    p.pennation_angle,
                    s.passive_force_derivative
                );
            }
        }
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        assert_eq!(
            at_length(7, &P, 0.15),
            Err(MuscleError::PathShorterThanTendon { muscle: 7, path_length: 0.15, tendon_slack_length: 0.2 })
        );
        let e = at_length(7, &P, 0.15).unwrap_err().to_string();
        assert!(e.contains("muscle 7") && e.contains("0.15") && e.contains("tendon_slack_length"), "{e}");
        assert!(matches!(at_length(2, &P, f64::NAN), Err(MuscleError::NonFiniteLength { muscle: 2, .. })));
        assert!(matches!(at_length(2, &P, 0.9), Err(MuscleError::FiberLengthOutOfRange { muscle: 2, .. })));
        let bad = MuscleParameters { optimal_fiber_length: -0.1, ..P };
        assert!(matches!(at_length(4, &bad, 0.3), Err(MuscleError::BadParameter { muscle: 4, parameter: "optimal_fiber_length", .. })));
        let bad = MuscleParameters { pennation_angle: 2.0, ..P };
        assert!(matches!(bad.validate(1), Err(MuscleError::BadParameter { parameter: "pennation_angle", .. })));
        let bad = MuscleParameters { max_isometric_force: f64::INFINITY, ..P };
        assert!(matches!(bad.validate(1), Err(MuscleError::BadParameter { parameter: "max_isometric_force", .. })));
    }

    #[test]
    fn rows_map_to_named_fields_and_states_at_names_the_failing_muscle() {
        let rows = [[800.0, 0.12, 0.2, 0.3], [500.0, 0.1, 0.25, 0.0]];
        assert_eq!(MuscleParameters::from_row(&rows[0]), P);
        let mut out = [MuscleState::default(); 2];
        states_at(&rows, &[0.31, 0.35], &mut out).unwrap();
        assert_eq!(out[1], at_length(1, &MuscleParameters::from_row(&rows[1]), 0.35).unwrap());
        assert!(matches!(states_at(&rows, &[0.31, 0.2], &mut out), Err(MuscleError::PathShorterThanTendon { muscle: 1, .. })));
    }

    #[test]
    fn stiffness_and_damping_follow_their_formulas() {
        let s = at_length(0, &P, 0.31).unwrap();
        let f = 0.4 * s.active_force_at_full_activation;
        let k_m = short_range_stiffness(f, P.optimal_fiber_length, SHORT_RANGE_STIFFNESS_GAMMA);
        assert!(close(k_m, 23.4 * f / 0.12, 1e-15));
        // the tendon curve's slope against a central difference of f_T(l̃_T)
        let k_t_curve = ((1.0 + TENDON_C3) / TENDON_C1).ln() / (1.0 + TENDON_STRAIN_AT_ONE_NORM_FORCE - TENDON_C2);
        let f_t = |l: f64| TENDON_C1 * (k_t_curve * (l - TENDON_C2)).exp() - TENDON_C3;
        let l_t = 1.03;
        let fd = (f_t(l_t + 1e-7) - f_t(l_t - 1e-7)) / 2e-7;
        assert!(close(normalized_tendon_slope(f_t(l_t)), fd, 1e-7), "{} vs {fd}", normalized_tendon_slope(f_t(l_t)));
        // at one normalised force the tendon is at 4.9 % strain
        assert!(close(f_t(1.0 + TENDON_STRAIN_AT_ONE_NORM_FORCE), 1.0, 1e-12));
        let k_t = tendon_stiffness(&P, f);
        let k = short_range_stiffness_with_tendon(&P, f, f, SHORT_RANGE_STIFFNESS_GAMMA);
        assert!(close(1.0 / k, 1.0 / k_m + 1.0 / k_t, 1e-14) && k < k_m && k < k_t);
        assert_eq!(short_range_stiffness_with_tendon(&P, 0.0, 10.0, SHORT_RANGE_STIFFNESS_GAMMA), 0.0);
        // damping: the derivative of F(v_mt) = F_max (a f_L f_V(v_mt cos α/(v_max l_opt))) cos α
        let a = 0.3;
        let force_at = |v_mt: f64| {
            let v = v_mt * s.cos_pennation / (MAX_CONTRACTION_VELOCITY * P.optimal_fiber_length);
            P.max_isometric_force * a * s.active_force_length_multiplier * force_velocity(v) * s.cos_pennation
        };
        let fd = (force_at(1e-6) - force_at(-1e-6)) / 2e-6;
        let b = damping(a, &P, &s);
        assert!(b > 0.0 && close(b, fd, 1e-7), "{b} vs {fd}");
    }
}

//! The joint impedance of the driver's arms about a held posture (spec §6):
//! τ = τ₀ − K (q − q₀) − B q̇, with K and B symmetric NQ × NQ matrices.
//!
//! The thesis gives no joint impedance (it fits only the effective J_arm,
//! b_arm, c_arm at the wheel), so the defaults are of the order measured for a
//! maintained arm posture: single-joint stiffness of the shoulder and elbow
//! of order 10–40 N·m/rad and viscosity of order 1 N·m·s/rad, rising roughly in
//! proportion to the joint torque and with co-contraction (Gomi & Osu 1998,
//! "Task-dependent viscoelasticity of human multijoint arm", J. Neurosci.
//! 18(21):8965–8978). They are a plausible relaxed grip, not values fitted to
//! the thesis's participants; the rig's "maximum resistance" task of the
//! thesis would be several times stiffer. Change them with `--stiffness` and
//! `--damping`.
//!
//! The defaults are diagonal (one spring and one damper per joint). The
//! matrices are full because a muscle model couples the joints: a muscle i of
//! stiffness kᵢ, damping bᵢ, tension Fᵢ and moment arms rᵢ(q) = −∂lᵢ/∂q gives
//!
//! ```text
//! K = Σᵢ kᵢ rᵢ rᵢᵀ − Σᵢ Fᵢ ∂rᵢ/∂q        B = Σᵢ bᵢ rᵢ rᵢᵀ
//! ```
//!
//! (the joint torque is τ = Σᵢ Fᵢ rᵢ and a tension grows with its muscle's
//! length, ∂Fᵢ/∂q = kᵢ ∂lᵢ/∂q = −kᵢ rᵢᵀ, so K = −∂τ/∂q is the sum above). Both
//! are symmetric since ∂rᵢ/∂q = −∂²lᵢ/∂q² is a Hessian. What is required of them, and why:
//!
//! * every entry finite, and each matrix symmetric to a relative 1e-12 of its
//!   largest entry (rounding in Σ Fᵢ ∂rᵢ/∂q may break the symmetry by a few
//!   ulps; more than that is a wrong matrix, not rounding);
//! * nothing more of K: the geometric term −Σ Fᵢ ∂rᵢ/∂q may make K
//!   indefinite, and the rig reports what follows (a c_arm ≤ 0, an
//!   eigenfrequency of NaN) rather than refusing it;
//! * B positive semidefinite, q̇ᵀ B q̇ ≥ 0 for every q̇ (to −1e-12 of its
//!   largest entry): a damping that feeds energy into some joint motion is
//!   not a damping, and Σ bᵢ rᵢ rᵢᵀ with bᵢ ≥ 0 always is one.
//!
//! The per-joint values a user gives (`--stiffness`, `--damping`, the three
//! numbers of [`Impedance::try_symmetric`]) are single-joint springs and
//! dampers, each ≥ 0: a single-joint spring of negative stiffness is no
//! muscle's.

use nalgebra::SMatrix;

use crate::model::generated::{COORDINATES, NQ, q};
use crate::model::posture::Arm;

/// Stiffness [N·m/rad] and damping [N·m·s/rad] between the coordinates' joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance {
    /// K, symmetric, row and column in the q order of spec §1: K\[i\]\[j\] is the
    /// torque on joint i per radian of joint j.
    pub stiffness: [[f64; NQ]; NQ],
    /// B, symmetric and positive semidefinite, in the same order.
    pub damping: [[f64; NQ]; NQ],
}

/// Default stiffness (shoulder flexion β1/β4, humeral rotation γ2/γ3, elbow flexion β2/β3) [N·m/rad].
pub const DEFAULT_STIFFNESS: [f64; 3] = [20.0, 10.0, 15.0];
/// Default damping in the same order [N·m·s/rad].
pub const DEFAULT_DAMPING: [f64; 3] = [1.0, 0.5, 0.8];

/// The relative tolerance of the symmetry (and of B's least eigenvalue):
/// 1e-12 of the matrix's largest entry.
pub const SYMMETRY_TOLERANCE: f64 = 1e-12;

impl Default for Impedance {
    fn default() -> Self {
        Impedance::symmetric(DEFAULT_STIFFNESS, DEFAULT_DAMPING)
    }
}

/// A bad impedance: which matrix, which entry, and what to give instead.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ImpedanceError {
    /// A single-joint spring or damper that is negative or not finite.
    #[error("the {what} of joint {joint} is {value}: give a finite value ≥ 0")]
    Joint {
        /// Stiffness or damping.
        what: &'static str,
        /// The coordinate's name.
        joint: &'static str,
        /// The value given.
        value: f64,
    },
    /// A matrix entry that is not finite.
    #[error("the {what} matrix entry ({row}, {column}) is {value}: give finite values")]
    NotFinite {
        /// Stiffness or damping.
        what: &'static str,
        /// The row's coordinate.
        row: &'static str,
        /// The column's coordinate.
        column: &'static str,
        /// The value given.
        value: f64,
    },
    /// A matrix that is not symmetric.
    #[error(
        "the {what} matrix is not symmetric: entry ({row}, {column}) is {upper} but ({column}, {row}) is {lower}, \
         more apart than 1e-12 of its largest entry {scale}; give a symmetric matrix (for instance (M + Mᵀ)/2)"
    )]
    NotSymmetric {
        /// Stiffness or damping.
        what: &'static str,
        /// The row's coordinate of the upper entry.
        row: &'static str,
        /// Its column's coordinate.
        column: &'static str,
        /// The entry (row, column).
        upper: f64,
        /// The entry (column, row).
        lower: f64,
        /// The largest |entry| of the matrix.
        scale: f64,
    },
    /// A damping matrix with a negative eigenvalue.
    #[error(
        "the damping matrix is not positive semidefinite: its least eigenvalue is {eigenvalue} (largest entry {scale}), \
         so it would feed energy into some joint motion; give B = Σ bᵢ rᵢ rᵢᵀ with every bᵢ ≥ 0"
    )]
    NotDissipative {
        /// The least eigenvalue of B [N·m·s/rad].
        eigenvalue: f64,
        /// The largest |entry| of B.
        scale: f64,
    },
}

/// Why a posture-dependent impedance source gave no impedance at an angle.
#[derive(Debug, thiserror::Error)]
#[error("the joint impedance of {source_name} at SWA {swa_deg}°: {error}")]
pub struct ImpedanceSourceError {
    /// The source (a muscle model's name).
    pub source_name: &'static str,
    /// The angle \[deg\].
    pub swa_deg: f64,
    /// What went wrong.
    pub error: Box<dyn std::error::Error + Send + Sync>,
}

/// The joint impedance at a held posture, for a model in which it depends on
/// the posture and the torque held (a muscle model: its activations from τ₀,
/// its moment arms from q₀, then K = Σ kᵢ rᵢ rᵢᵀ − Σ Fᵢ ∂rᵢ/∂q).
///
/// Any `FnMut(&Arm, f64, &[f64; NQ], &[f64; NQ]) -> Result<Impedance, ImpedanceSourceError>`
/// is one; [`Constant`] is the impedance that depends on nothing.
pub trait JointImpedance {
    /// K and B at the posture `q0` the arm holds at `swa_deg` \[deg\] with the
    /// static joint torques `tau0` [N·m]. They are checked afterwards
    /// ([`Impedance::validate`]).
    fn at(&mut self, arm: &Arm, swa_deg: f64, q0: &[f64; NQ], tau0: &[f64; NQ]) -> Result<Impedance, ImpedanceSourceError>;
}

impl<F> JointImpedance for F
where
    F: FnMut(&Arm, f64, &[f64; NQ], &[f64; NQ]) -> Result<Impedance, ImpedanceSourceError>,
{
    fn at(&mut self, arm: &Arm, swa_deg: f64, q0: &[f64; NQ], tau0: &[f64; NQ]) -> Result<Impedance, ImpedanceSourceError> {
        self(arm, swa_deg, q0, tau0)
    }
}

/// The same impedance at every posture (what `driver-arm stiffness --joints constant` uses).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constant(pub Impedance);

impl JointImpedance for Constant {
    fn at(&mut self, _: &Arm, _: f64, _: &[f64; NQ], _: &[f64; NQ]) -> Result<Impedance, ImpedanceSourceError> {
        Ok(self.0)
    }
}

/// A diagonal matrix.
fn diagonal_matrix(d: &[f64; NQ]) -> [[f64; NQ]; NQ] {
    let mut m = [[0.0; NQ]; NQ];
    for i in 0..NQ {
        m[i][i] = d[i];
    }
    m
}

/// vᵀ M v = Σᵢ Σⱼ (Mᵢⱼ vᵢ) vⱼ, rows outer. For a diagonal M it is exactly the
/// Σᵢ (Mᵢᵢ vᵢ) vᵢ of the diagonal impedance before matrices (every term off
/// the diagonal is a signed zero, which does not change a sum).
pub fn quadratic(m: &[[f64; NQ]; NQ], v: &[f64; NQ]) -> f64 {
    (0..NQ).map(|i| (0..NQ).map(|j| m[i][j] * v[i] * v[j]).sum::<f64>()).sum()
}

/// M v, each row summed in column order. For a diagonal M, row i is exactly Mᵢᵢ vᵢ.
pub fn product(m: &[[f64; NQ]; NQ], v: &[f64; NQ]) -> [f64; NQ] {
    std::array::from_fn(|i| (0..NQ).map(|j| m[i][j] * v[j]).sum())
}

impl Impedance {
    /// The same values for both arms: [shoulder β, humeral rotation γ, elbow β]
    /// for stiffness and damping, on the diagonal. The locked shoulder
    /// abductions α get none. Not checked: see [`Impedance::try_symmetric`].
    pub fn symmetric(k: [f64; 3], b: [f64; 3]) -> Self {
        let spread = |[shoulder, rotation, elbow]: [f64; 3]| {
            let mut per_joint = [0.0; NQ];
            for (joints, value) in [([q::BETA1, q::BETA4], shoulder), ([q::GAMMA2, q::GAMMA3], rotation), ([q::BETA2, q::BETA3], elbow)] {
                for j in joints {
                    per_joint[j] = value;
                }
            }
            per_joint
        };
        Impedance::diagonal(spread(k), spread(b))
    }

    /// [`Impedance::symmetric`] with its six values checked: each a single-joint
    /// spring or damper, finite and ≥ 0 (the error names the first joint that is not).
    pub fn try_symmetric(k: [f64; 3], b: [f64; 3]) -> Result<Self, ImpedanceError> {
        let imp = Impedance::symmetric(k, b);
        for (what, m) in [("stiffness", &imp.stiffness), ("damping", &imp.damping)] {
            for (i, joint) in COORDINATES.iter().enumerate() {
                let value = m[i][i];
                if !(value.is_finite() && value >= 0.0) {
                    return Err(ImpedanceError::Joint { what, joint, value });
                }
            }
        }
        Ok(imp)
    }

    /// One spring and one damper per coordinate, in the q order: K = diag(k), B = diag(b). Not checked.
    pub fn diagonal(k: [f64; NQ], b: [f64; NQ]) -> Self {
        Impedance { stiffness: diagonal_matrix(&k), damping: diagonal_matrix(&b) }
    }

    /// Full matrices (a muscle model's K = Σ kᵢ rᵢ rᵢᵀ − Σ Fᵢ ∂rᵢ/∂q and
    /// B = Σ bᵢ rᵢ rᵢᵀ), checked as [`Impedance::validate`] says.
    pub fn from_matrices(stiffness: [[f64; NQ]; NQ], damping: [[f64; NQ]; NQ]) -> Result<Self, ImpedanceError> {
        let imp = Impedance { stiffness, damping };
        imp.validate()?;
        Ok(imp)
    }

    /// The stiffness felt along a joint motion v, vᵀ K v [N·m/rad per rad²]
    /// (the joint part of c_arm when v = ∂q/∂θ).
    pub fn stiffness_along(&self, v: &[f64; NQ]) -> f64 {
        quadratic(&self.stiffness, v)
    }

    /// The torque of the impedance, τ₀ − K d − B q̇ with d = q − q₀ (spec §6).
    pub fn torque(&self, tau0: &[f64; NQ], d: &[f64; NQ], qd: &[f64; NQ]) -> [f64; NQ] {
        let (kd, bqd) = (product(&self.stiffness, d), product(&self.damping, qd));
        std::array::from_fn(|i| tau0[i] - kd[i] - bqd[i])
    }

    /// The potential of the springs and of the constant torque, ½ dᵀ K d − τ₀ · d,
    /// whose gradient −(τ₀ − K d) is the elastic part of [`Impedance::torque`]
    /// (K symmetric). Summed per coordinate as ½ (K d)ᵢ dᵢ − τ₀ᵢ dᵢ.
    pub fn potential(&self, tau0: &[f64; NQ], d: &[f64; NQ]) -> f64 {
        let kd = product(&self.stiffness, d);
        (0..NQ).map(|i| 0.5 * kd[i] * d[i] - tau0[i] * d[i]).sum()
    }

    /// Every entry finite, both matrices symmetric to [`SYMMETRY_TOLERANCE`]
    /// of their largest entry, and B positive semidefinite (each diagonal
    /// entry ≥ 0 first, named by its joint, then the least eigenvalue). K may
    /// be indefinite (see the module's documentation).
    pub fn validate(&self) -> Result<(), ImpedanceError> {
        for (what, m) in [("stiffness", &self.stiffness), ("damping", &self.damping)] {
            for (i, row) in m.iter().enumerate() {
                for (j, &value) in row.iter().enumerate() {
                    if !value.is_finite() {
                        return Err(ImpedanceError::NotFinite { what, row: COORDINATES[i], column: COORDINATES[j], value });
                    }
                }
            }
            let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
            for i in 0..NQ {
                for j in i + 1..NQ {
                    let (upper, lower) = (m[i][j], m[j][i]);
                    if (upper - lower).abs() > SYMMETRY_TOLERANCE * scale {
                        return Err(ImpedanceError::NotSymmetric {
                            what,
                            row: COORDINATES[i],
                            column: COORDINATES[j],
                            upper,
                            lower,
                            scale,
                        });
                    }
                }
            }
        }
        let b = &self.damping;
        for (i, joint) in COORDINATES.iter().enumerate() {
            if b[i][i] < 0.0 {
                return Err(ImpedanceError::Joint { what: "damping", joint, value: b[i][i] });
            }
        }
        let scale = b.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
        // A diagonal B with entries ≥ 0 is semidefinite: no eigenvalues needed
        // (and none computed for the default impedance).
        let off_diagonal = (0..NQ).any(|i| (0..NQ).any(|j| i != j && b[i][j] != 0.0));
        if off_diagonal {
            let eigenvalue = SMatrix::<f64, NQ, NQ>::from_fn(|i, j| 0.5 * (b[i][j] + b[j][i])).symmetric_eigenvalues().min();
            if eigenvalue < -SYMMETRY_TOLERANCE * scale {
                return Err(ImpedanceError::NotDissipative { eigenvalue, scale });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_symmetric_impedance_is_the_diagonal_of_its_values() {
        let imp = Impedance::default();
        let want = [0.0, 0.0, 20.0, 15.0, 15.0, 20.0, 10.0, 10.0];
        for i in 0..NQ {
            for j in 0..NQ {
                assert_eq!(imp.stiffness[i][j], if i == j { want[i] } else { 0.0 }, "({i}, {j})");
            }
        }
        assert_eq!(imp.damping[q::GAMMA3][q::GAMMA3], 0.5);
        assert_eq!(Impedance::from_matrices(imp.stiffness, imp.damping), Ok(imp));
        assert_eq!(Impedance::try_symmetric(DEFAULT_STIFFNESS, DEFAULT_DAMPING), Ok(imp));
    }

    /// The matrix forms give, for a diagonal K, exactly the per-joint sums
    /// they replace: Σ (Kᵢ vᵢ) vᵢ, τ₀ᵢ − Kᵢ dᵢ − Bᵢ q̇ᵢ and Σ ½ Kᵢ dᵢ² − τ₀ᵢ dᵢ.
    #[test]
    fn diagonal_matrices_give_the_per_joint_numbers_bit_for_bit() {
        let imp = Impedance::default();
        let v: [f64; NQ] = std::array::from_fn(|i| (i as f64 * 0.37 - 1.1).sin());
        let d: [f64; NQ] = std::array::from_fn(|i| 0.01 * (i as f64 * 1.3).cos());
        let tau0: [f64; NQ] = std::array::from_fn(|i| (i as f64 + 0.5).ln());
        let diag = |m: &[[f64; NQ]; NQ]| -> [f64; NQ] { std::array::from_fn(|i| m[i][i]) };
        let (k, b) = (diag(&imp.stiffness), diag(&imp.damping));
        let old: f64 = (0..NQ).map(|i| k[i] * v[i] * v[i]).sum();
        assert_eq!(imp.stiffness_along(&v).to_bits(), old.to_bits());
        let torque = imp.torque(&tau0, &d, &v);
        for i in 0..NQ {
            assert_eq!(torque[i].to_bits(), (tau0[i] - k[i] * d[i] - b[i] * v[i]).to_bits(), "τ[{i}]");
        }
        let old: f64 = (0..NQ).map(|i| 0.5 * k[i] * d[i] * d[i] - tau0[i] * d[i]).sum();
        assert_eq!(imp.potential(&tau0, &d).to_bits(), old.to_bits());
    }

    /// The potential's gradient is minus the elastic torque, with a full K:
    /// central differences of ½ dᵀKd − τ₀·d against −(τ₀ − K d).
    #[test]
    fn the_potential_of_a_full_stiffness_is_that_of_its_torque() {
        let mut k = [[0.0; NQ]; NQ];
        for i in 0..NQ {
            for j in 0..NQ {
                k[i][j] = if i == j { 30.0 + i as f64 } else { 2.0 / (1.0 + (i + j) as f64) };
            }
        }
        let imp = Impedance::from_matrices(k, [[0.0; NQ]; NQ]).unwrap();
        let tau0: [f64; NQ] = std::array::from_fn(|i| i as f64 - 3.0);
        let d: [f64; NQ] = std::array::from_fn(|i| 0.02 * (i as f64).sin());
        let torque = imp.torque(&tau0, &d, &[0.0; NQ]);
        let h = 1e-6;
        for i in 0..NQ {
            let (mut p, mut m) = (d, d);
            p[i] += h;
            m[i] -= h;
            let grad = (imp.potential(&tau0, &p) - imp.potential(&tau0, &m)) / (2.0 * h);
            // A quadratic: central differences are exact but for rounding (|V| ~ 1, h = 1e-6).
            assert!((grad + torque[i]).abs() < 1e-8, "∂V/∂q[{i}] = {grad}, −τ = {}", -torque[i]);
        }
    }

    #[test]
    fn bad_matrices_are_refused_with_the_entry_and_the_fix() {
        let ok = Impedance::default();
        let mut k = ok.stiffness;
        k[q::BETA1][q::BETA2] = 1.0;
        let e = Impedance::from_matrices(k, ok.damping).unwrap_err();
        assert_eq!(
            e,
            ImpedanceError::NotSymmetric { what: "stiffness", row: "beta1", column: "beta2", upper: 1.0, lower: 0.0, scale: 20.0 }
        );
        assert!(e.to_string().contains("(beta1, beta2) is 1 but (beta2, beta1) is 0") && e.to_string().contains("(M + Mᵀ)/2"), "{e}");
        // Within 1e-12 of the largest entry is rounding, not asymmetry.
        k[q::BETA2][q::BETA1] = 1.0 + 1e-12;
        assert!(Impedance::from_matrices(k, ok.damping).is_ok());
        k[q::BETA2][q::BETA1] = 1.0 + 1e-10;
        assert!(Impedance::from_matrices(k, ok.damping).is_err());
        k[q::GAMMA3][q::ALPHA1] = f64::NAN;
        let e = Impedance::from_matrices(k, ok.damping).unwrap_err();
        assert!(e.to_string().starts_with("the stiffness matrix entry (gamma3, alpha1) is NaN"), "{e}");
        // An indefinite K is a stiffness (a geometric one can be): accepted.
        let mut k = ok.stiffness;
        k[q::BETA1][q::BETA1] = -5.0;
        assert!(Impedance::from_matrices(k, ok.damping).is_ok());
        // A damping must dissipate: a negative diagonal entry names its joint…
        let mut b = ok.damping;
        b[q::BETA3][q::BETA3] = -0.1;
        let e = Impedance::from_matrices(ok.stiffness, b).unwrap_err();
        assert_eq!(e.to_string(), "the damping of joint beta3 is -0.1: give a finite value ≥ 0");
        // …and a coupling larger than the diagonal allows makes an eigenvalue negative.
        let mut b = ok.damping;
        (b[q::BETA1][q::BETA2], b[q::BETA2][q::BETA1]) = (0.9, 0.9);
        let e = Impedance::from_matrices(ok.stiffness, b).unwrap_err();
        let ImpedanceError::NotDissipative { eigenvalue, .. } = e else { panic!("{e}") };
        // The 2 × 2 block [[1, 0.9], [0.9, 0.8]] of (β1, β2): λ = 0.9 − √(0.01 + 0.81).
        let want = 0.9 - (0.01f64 + 0.81).sqrt();
        assert!((eigenvalue - want).abs() < 1e-12, "{eigenvalue} vs {want}");
        assert!(e.to_string().contains("Σ bᵢ rᵢ rᵢᵀ"), "{e}");
        // The per-joint values of the command line: each ≥ 0.
        let e = Impedance::try_symmetric([-1.0, 10.0, 15.0], DEFAULT_DAMPING).unwrap_err();
        assert_eq!(e.to_string(), "the stiffness of joint beta1 is -1: give a finite value ≥ 0");
    }
}

//! The joint impedance of the driver's arms about a held posture (spec §6):
//! τ = τ₀ − K (q − q₀) − B q̇, per joint.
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

use crate::model::generated::{NQ, q};

/// Stiffness [N·m/rad] and damping [N·m·s/rad] of each coordinate's joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance {
    /// K, diagonal, one per coordinate (q order of spec §1).
    pub stiffness: [f64; NQ],
    /// B, diagonal, one per coordinate.
    pub damping: [f64; NQ],
}

/// Default stiffness (shoulder flexion β1/β4, humeral rotation γ2/γ3, elbow flexion β2/β3) [N·m/rad].
pub const DEFAULT_STIFFNESS: [f64; 3] = [20.0, 10.0, 15.0];
/// Default damping in the same order [N·m·s/rad].
pub const DEFAULT_DAMPING: [f64; 3] = [1.0, 0.5, 0.8];

impl Default for Impedance {
    fn default() -> Self {
        Impedance::symmetric(DEFAULT_STIFFNESS, DEFAULT_DAMPING)
    }
}

/// A bad impedance value.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the {what} of joint {joint} is {value}: give a finite value ≥ 0")]
pub struct ImpedanceError {
    /// Stiffness or damping.
    pub what: &'static str,
    /// The coordinate's name.
    pub joint: &'static str,
    /// The value given.
    pub value: f64,
}

impl Impedance {
    /// The same values for both arms: [shoulder β, humeral rotation γ, elbow β]
    /// for stiffness and damping. The locked shoulder abductions α get none.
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
        Impedance { stiffness: spread(k), damping: spread(b) }
    }

    /// Every value finite and not negative.
    pub fn validate(&self) -> Result<(), ImpedanceError> {
        for (what, values) in [("stiffness", &self.stiffness), ("damping", &self.damping)] {
            for (i, &value) in values.iter().enumerate() {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(ImpedanceError { what, joint: crate::model::generated::COORDINATES[i], value });
                }
            }
        }
        Ok(())
    }
}

//! One row of a sweep: the posture, τ and the joint reactions at one angle, and
//! its CSV form (spec §8).

use crate::generated::NQ;
use crate::statics::Statics;

/// The header of spec §8, in order.
pub const HEADER: &str = "swa_deg,m_str,\
alpha1,alpha4,beta1,beta2,beta3,beta4,gamma2,gamma3,\
tau_alpha1,tau_alpha4,tau_beta1,tau_beta2,tau_beta3,tau_beta4,tau_gamma2,tau_gamma3,\
shoulder_r_Fx,shoulder_r_Fy,shoulder_r_Fz,shoulder_r_Mx,shoulder_r_My,shoulder_r_Mz,\
elbow_r_Fx,elbow_r_Fy,elbow_r_Fz,elbow_r_Mx,elbow_r_My,elbow_r_Mz,\
shoulder_l_Fx,shoulder_l_Fy,shoulder_l_Fz,shoulder_l_Mx,shoulder_l_My,shoulder_l_Mz,\
elbow_l_Fx,elbow_l_Fy,elbow_l_Fz,elbow_l_Mx,elbow_l_My,elbow_l_Mz";

/// A solved angle of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The steering wheel angle [deg].
    pub swa_deg: f64,
    /// The posture q [rad].
    pub q: [f64; NQ],
    /// Torques and reactions there.
    pub statics: Statics,
}

impl Row {
    /// The 42 values in the order of [`HEADER`].
    pub fn values(&self) -> [f64; 42] {
        let mut v = [0.0; 42];
        v[0] = self.swa_deg;
        v[1] = self.statics.m_str;
        v[2..10].copy_from_slice(&self.q);
        v[10..18].copy_from_slice(&self.statics.tau);
        for (j, r) in self.statics.reactions.iter().enumerate() {
            v[18 + 6 * j..21 + 6 * j].copy_from_slice(&r.force);
            v[21 + 6 * j..24 + 6 * j].copy_from_slice(&r.moment);
        }
        v
    }

    /// The CSV line (no newline); numbers in the shortest form that reads back exactly.
    pub fn csv(&self) -> String {
        let mut s = String::with_capacity(42 * 22);
        for (i, x) in self.values().iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            s.push_str(&format!("{x}"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_has_the_42_names_of_the_spec() {
        let names: Vec<&str> = HEADER.split(',').collect();
        assert_eq!(names.len(), 42);
        assert_eq!((names[0], names[10], names[18], names[41]), ("swa_deg", "tau_alpha1", "shoulder_r_Fx", "elbow_l_Mz"));
    }
}

//! The linearised arm against steering wheel angle for the three shoulder
//! settings of the thesis: the model's prediction of the experiment's central
//! observation (the eigenfrequency drops with SWA, above all from 45° to 90°;
//! thesis ch. 4 §4.4, figure 15).

use crate::experiments::rig::{Admittance, Rig, RigError};
use crate::experiments::study::SETTINGS;
use crate::model::impedance::{Constant, JointImpedance};
use crate::model::params::Params;
use crate::model::posture::Arm;

/// The CSV header of the stiffness table.
pub const HEADER: &str = "alpha1_deg,alpha4_deg,swa_deg,j_arm,b_arm,c_arm,c_joints,c_gravity,c_preload,f_n_hz,zeta";

/// One row: a shoulder setting and the arm's admittance at one angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessRow {
    /// Locked α1, α4 \[deg\].
    pub setting: (f64, f64),
    /// The linearised arm.
    pub admittance: Admittance,
}

impl StiffnessRow {
    /// The CSV row of [`HEADER`].
    pub fn csv(&self) -> String {
        let a = &self.admittance;
        format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            self.setting.0, self.setting.1, a.swa_deg, a.j_arm, a.b_arm, a.c_arm, a.c_joints, a.c_gravity, a.c_preload, a.f_n, a.zeta
        )
    }
}

/// A shoulder setting and angle \[deg\] where no admittance could be computed, and why.
pub type Failure = ((f64, f64), f64, RigError);

/// The admittance at every angle of `grid_deg` for every shoulder setting, in
/// order, with the rig's own (constant) impedance; an angle the hands cannot
/// reach (or where the linearisation fails) is its error, never a row of NaN.
/// [`table_with`] of [`Constant`]`(rig.impedance)`.
pub fn table(params: &Params, rig: &Rig, grid_deg: &[f64]) -> Vec<Result<StiffnessRow, Failure>> {
    table_with(params, rig, grid_deg, Constant(rig.impedance))
}

/// [`table`] with the joint impedance of `impedance` at each posture: per
/// angle, the posture q₀ and static torque τ₀ the rig holds
/// ([`Rig::equilibrium`]), the impedance there (`impedance.at`), then the
/// linearisation with it. The rig's own `impedance` is not used. An angle at
/// which any step fails (the source too) is reported and the table goes on.
pub fn table_with(params: &Params, rig: &Rig, grid_deg: &[f64], mut impedance: impl JointImpedance) -> Vec<Result<StiffnessRow, Failure>> {
    let mut rows = Vec::new();
    for setting in SETTINGS {
        let arm = Arm::new(params.clone().with_shoulders(setting.0, setting.1));
        for &swa in grid_deg {
            let r = Rig { swa_deg: swa, ..*rig };
            let admittance = r.equilibrium(&arm).and_then(|eq| {
                let at = Rig { impedance: impedance.at(&arm, swa, &eq.q0, &eq.tau0)?, ..r };
                at.admittance_at(&arm, &eq)
            });
            rows.push(admittance.map(|admittance| StiffnessRow { setting, admittance }).map_err(|e| (setting, swa, e)));
        }
    }
    rows
}

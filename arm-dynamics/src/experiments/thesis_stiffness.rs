//! The thesis's own stiffness estimate (thesis ch. 4 §4.1, eq. 42–45): the
//! joint torque–joint angle relation M_j(φ_j) along the posture path over SWA,
//! its secant and tangent as joint stiffnesses, and eq. 43 mapping them to the
//! wheel, beside the linearised c_arm of [`Rig::admittance`] with the same
//! joint stiffness.
//!
//! # What is computed
//!
//! Along the sweep (spec §5, the steering torque profile M_str(θ) = M_max θ/θ_max
//! held by the hands), at each angle θ and for each free joint j (β1, β2, β3,
//! β4, γ2, γ3), with φ_j = q_j and M_j = τ_j the sweep's columns:
//!
//! ```text
//! K_secant,j  = M_j / φ_j                                   (eq. 44)
//! K_tangent,j = ∂M_j/∂φ_j = (dM_j/dθ) / (dφ_j/dθ)            (eq. 45, along the path)
//! ```
//!
//! dφ/dθ = v is the posture solver's analytic tangent −J⁻¹ C_θ
//! ([`solver::posture::posture_tangent`]); dM_j/dθ is a central difference
//! along the path, (τ(θ + h) − τ(θ − h)) / 2h with the posture solved at θ ± h
//! and h = [`STEP_DEG`] (checked against h/2 by a test: the two differ by
//! less than 1e-7 of the torque's rate).
//!
//! # Reading eq. 43
//!
//! ```text
//! ∂M_str/∂θ_str = Σ_j  (∂M_str/∂M_j) / (∂θ_str/∂φ_j) · ∂M_j/∂φ_j        (eq. 43)
//! ```
//!
//! ∂θ_str/∂φ_j is 1/v_j. The thesis says ∂M_str/∂M_j comes from the statics,
//! which give τ as a function of M_str and the posture, τ = τ_g(q) + M_str a(q)
//! (a = ∂τ/∂M_str at a fixed posture). Two readings of it:
//!
//! * the reciprocal 1/a_j, "M_str per unit of joint torque j" as if joint j
//!   alone carried it. Then without gravity and at a posture that does not
//!   move (dM_j/dθ = a_j M_str′), every joint returns M_str′ on its own and the
//!   sum is six times the wheel's stiffness: that reading does not sum.
//! * the partial derivative of M_str as a function of all the joint torques,
//!   which the statics give by virtual work: the hands move along the wheel, so
//!   the torques' power is the wheel's, Σ_j τ_j φ̇_j = M_str θ̇ (for the part of
//!   τ the wheel torque makes), M_str = Σ_j v_j M_j and ∂M_str/∂M_j = v_j
//!   (and Σ_j v_j a_j = 1, which a test checks). Then the same case sums to
//!   M_str′ exactly.
//!
//! This module takes the second. Eq. 43 becomes
//!
//! ```text
//! c_thesis = Σ_j v_j² K_tangent,j = Σ_j v_j dM_j/dθ
//! ```
//!
//! which is, for a diagonal joint stiffness K = diag(K_tangent), exactly the
//! joint part c_joints = vᵀ K v of the linearised c_arm.
//!
//! Its left side, the profile's slope M_str′ = M_max/θ_max (`dm_str`), is not
//! its right side: differentiating the virtual work M_str = vᵀ (τ − τ_g) along
//! the path (τ_g = −Q_g, ∂τ_g/∂q = −K_g, the part of τ the wheel torque makes
//! is M_str a) gives
//!
//! ```text
//! Σ_j v_j dM_j/dθ = M_str′ − vᵀ K_g v − M_str v′ᵀ a = M_str′ + c_gravity + c_preload
//! ```
//!
//! with the two geometric parts of the linearised c_arm (gravity's, and the
//! hand forces' −λᵀγ(v)), which a test checks. So the thesis's stiffness is the
//! slope of the static torque path, fixed by the load and the geometry: any
//! arm that follows the path under the profile shows it, whatever its muscles.
//! The rig's c_arm = vᵀ K v + c_gravity + c_preload is the stiffness about a
//! held posture, and its joint part is the muscles' K. With K = diag(K_tangent)
//! the rig counts the geometric parts twice: c_arm = M_str′ + 2 (c_gravity + c_preload).
//!
//! # Where it is ill-posed
//!
//! K_tangent,j divides by v_j: where a joint hardly moves with the wheel
//! (|v_j| < [`V_MIN`]) it is not reported (None; an empty CSV cell). The sum
//! c_thesis is computed as Σ v_j dM_j/dθ, finite at every joint; `c_thesis_defined`
//! is the sum over the joints whose K_tangent is reported, what the rig's
//! c_joints with K = diag(K_tangent) (zero at the others) is. K_secant,j
//! divides by φ_j and is not reported where |φ_j| < [`PHI_MIN`].

use solver::newton::NewtonError;
use solver::posture::{State, posture_tangent};

use crate::experiments::rig::{Admittance, Equilibrium, Preload, Rig, RigError};
use crate::experiments::study::SETTINGS;
use crate::experiments::sweep::{Row, sweep_each};
use crate::model::generated::{COORDINATES, NQ, NU, u};
use crate::model::impedance::Impedance;
use crate::model::params::Params;
use crate::model::posture::{Arm, FREE, PostureError};
use crate::model::statics::statics;
use solver::sweep::Values;

/// The step h of the central difference dM_j/dθ along the path \[deg\]: small
/// enough that the truncation (h²/6 M_j‴ ≈ 1e-9 of M_j′) is below the noise of
/// the postures solved at θ ± h (Newton's 1e-12 residual over 2h ≈ 3.5e-4 rad).
pub const STEP_DEG: f64 = 0.01;
/// The least |dφ_j/dθ| at which K_tangent,j is reported \[rad/rad\].
pub const V_MIN: f64 = 1e-3;
/// The least |φ_j| at which K_secant,j is reported \[rad\].
pub const PHI_MIN: f64 = 1e-3;

/// One angle of one shoulder setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThesisRow {
    /// Locked α1, α4 \[deg\].
    pub setting: (f64, f64),
    /// The sweep's row: the posture φ and the joint torques M_j.
    pub row: Row,
    /// dφ_j/dθ of the free joints (order of [`FREE`]) \[rad/rad\].
    pub dphi: [f64; 6],
    /// dM_j/dθ of the free joints [N·m/rad].
    pub dtau: [f64; 6],
    /// K_secant,j = M_j/φ_j [N·m/rad] (eq. 44), None where |φ_j| < [`PHI_MIN`].
    pub k_secant: [Option<f64>; 6],
    /// K_tangent,j = (dM_j/dθ)/(dφ_j/dθ) [N·m/rad] (eq. 45), None where |dφ_j/dθ| < [`V_MIN`].
    pub k_tangent: [Option<f64>; 6],
    /// The left side of eq. 43, the profile's slope dM_str/dθ = M_max/θ_max [N·m/rad].
    pub dm_str: f64,
    /// Eq. 43 read as virtual work, Σ_j v_j dM_j/dθ over the six joints [N·m/rad].
    pub c_thesis: f64,
    /// The same over the joints with a K_tangent, Σ v_j² K_tangent,j [N·m/rad].
    pub c_thesis_defined: f64,
    /// The linearised rig at the same posture and torque (preload: the profile)
    /// with K = diag(K_tangent), zero where it is not reported.
    pub rig: Admittance,
}

/// Why an angle has no row.
#[derive(Debug, thiserror::Error)]
pub enum ThesisError {
    /// No posture at the angle (or at θ ± h).
    #[error(transparent)]
    Posture(#[from] PostureError),
    /// The posture's tangent: the constraint Jacobian loses rank.
    #[error("the posture's tangent dq/dθ at SWA {swa_deg}°: {cause}")]
    Tangent {
        /// The angle \[deg\].
        swa_deg: f64,
        /// Newton's rank test.
        cause: NewtonError,
    },
    /// The linearised rig.
    #[error(transparent)]
    Rig(#[from] RigError),
}

/// A shoulder setting and angle \[deg\] with no row, and why.
pub type Failure = ((f64, f64), f64, ThesisError);

/// The names of the free joints, in the order of [`FREE`].
pub fn joint_names() -> [&'static str; 6] {
    FREE.map(|i| COORDINATES[i])
}

/// The CSV header; the per-joint columns repeat for β1, β2, β3, β4, γ2, γ3.
pub fn header() -> String {
    let mut h = String::from("alpha1_deg,alpha4_deg,swa_deg,m_str,dm_str,c_thesis,c_thesis_defined,c_arm,c_joints,c_gravity,c_preload");
    for j in joint_names() {
        for c in ["dphi", "dtau", "k_secant", "k_tangent"] {
            h.push_str(&format!(",{c}_{j}"));
        }
    }
    h
}

impl ThesisRow {
    /// The CSV row of [`header`]; a K not reported is an empty cell.
    pub fn csv(&self) -> String {
        let a = &self.rig;
        let mut s = format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            self.setting.0,
            self.setting.1,
            self.row.swa_deg,
            self.row.statics.m_str,
            self.dm_str,
            self.c_thesis,
            self.c_thesis_defined,
            a.c_arm,
            a.c_joints,
            a.c_gravity,
            a.c_preload
        );
        let cell = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        for k in 0..6 {
            s.push_str(&format!(",{},{},{},{}", self.dphi[k], self.dtau[k], cell(self.k_secant[k]), cell(self.k_tangent[k])));
        }
        s
    }
}

/// The posture and joint torques at `swa_deg`, continued from a solved state.
fn torques_at(arm: &Arm, from: &State<NQ, NU>, swa_deg: f64) -> Result<[f64; NQ], ThesisError> {
    let mut s = *from;
    arm.with_continuation(|c| c.advance(&mut s, swa_deg.to_radians())).map_err(PostureError::from)?;
    let mut data = solver::model::StaticsData::default();
    Ok(statics(&arm.params, &arm.model, &s.q, swa_deg, &mut data).tau)
}

/// The estimate at one sweep row, the difference step `h_deg` \[deg\].
pub fn at_row(arm: &Arm, setting: (f64, f64), row: &Row, rig: &Rig, h_deg: f64) -> Result<ThesisRow, ThesisError> {
    let swa = row.swa_deg;
    let u0 = [swa.to_radians()];
    let dphi = posture_tangent(&arm.model, &FREE, &row.q, &u0, u::THETA, &Default::default())
        .map_err(|cause| ThesisError::Tangent { swa_deg: swa, cause })?;
    let state = State { q: row.q, u: u0 };
    let (plus, minus) = (torques_at(arm, &state, swa + h_deg)?, torques_at(arm, &state, swa - h_deg)?);
    let h = h_deg.to_radians();
    let dtau: [f64; 6] = std::array::from_fn(|k| (plus[FREE[k]] - minus[FREE[k]]) / (2.0 * h));
    let k_secant: [Option<f64>; 6] = std::array::from_fn(|k| {
        let (phi, tau) = (row.q[FREE[k]], row.statics.tau[FREE[k]]);
        (phi.abs() >= PHI_MIN).then(|| tau / phi)
    });
    let k_tangent: [Option<f64>; 6] = std::array::from_fn(|k| (dphi[k].abs() >= V_MIN).then(|| dtau[k] / dphi[k]));
    let c_thesis: f64 = (0..6).map(|k| dphi[k] * dtau[k]).sum();
    let c_thesis_defined: f64 = (0..6).filter_map(|k| k_tangent[k].map(|kt| kt * dphi[k] * dphi[k])).sum();
    let mut k_diag = [0.0; NQ];
    let mut b_diag = [0.0; NQ];
    for k in 0..6 {
        k_diag[FREE[k]] = k_tangent[k].unwrap_or(0.0);
        b_diag[FREE[k]] = rig.impedance.damping[FREE[k]][FREE[k]];
    }
    let linear = Rig { swa_deg: swa, impedance: Impedance::diagonal(k_diag, b_diag), preload: Preload::Profile, ..*rig };
    let eq = Equilibrium { q0: row.q, tau0: row.statics.tau, m_str: row.statics.m_str };
    let rig = linear.admittance_at(arm, &eq)?;
    let dm_str = arm.params.m_max / arm.params.theta_max_deg.to_radians();
    Ok(ThesisRow { setting, row: *row, dphi, dtau, k_secant, k_tangent, dm_str, c_thesis, c_thesis_defined, rig })
}

/// The estimate at every angle of the ascending `grid_deg` for every shoulder
/// setting, in order (the sweep's order), with the difference step
/// [`STEP_DEG`]; the rig's wheel and damping are `rig`'s (its stiffness and
/// preload are replaced: K = diag(K_tangent), the profile's preload). An angle
/// with no posture, or whose estimate fails, is its error, and the table goes on.
/// The rows collected from [`each`].
pub fn table(params: &Params, rig: &Rig, grid_deg: &(impl Values + ?Sized)) -> Vec<Result<ThesisRow, Failure>> {
    let mut out = Vec::new();
    let Ok(()) = each(params, rig, grid_deg, |r| {
        out.push(r);
        Ok::<(), std::convert::Infallible>(())
    });
    out
}

/// The rows of [`table`], each passed to `sink` in the table's order as it
/// is computed and not kept (memory does not grow with the grid). The sweep
/// hands over solved and unreachable angles alike in the grid's order, so no
/// sorting is needed. A sink error stops the table.
pub fn each<E>(
    params: &Params,
    rig: &Rig,
    grid_deg: &(impl Values + ?Sized),
    mut sink: impl FnMut(Result<ThesisRow, Failure>) -> Result<(), E>,
) -> Result<(), E> {
    for setting in SETTINGS {
        let arm = Arm::new(params.clone().with_shoulders(setting.0, setting.1));
        let swept = sweep_each(&arm, grid_deg, |r| match r {
            Ok(row) => sink(at_row(&arm, setting, row, rig, STEP_DEG).map_err(|e| (setting, row.swa_deg, e))),
            Err((swa, e)) => sink(Err((setting, swa, ThesisError::from(e)))),
        })?;
        if let Err(e) = swept {
            // No start at θ = 0: every angle of the setting fails.
            for k in 0..grid_deg.len() {
                sink(Err((setting, grid_deg.at(k), ThesisError::from(e))))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_names_every_column_of_a_row() {
        let h = header();
        assert_eq!(h.split(',').count(), 11 + 4 * 6);
        assert!(h.ends_with("dphi_gamma3,dtau_gamma3,k_secant_gamma3,k_tangent_gamma3"), "{h}");
        let rows = table(&Params::default(), &Rig::default(), &[30.0]);
        let row = rows[2].as_ref().unwrap();
        assert_eq!(row.setting, (-20.0, 20.0));
        assert_eq!(row.csv().split(',').count(), h.split(',').count());
    }

    /// Without gravity, at SWA 0 (M_str = 0, so τ = M_str a(q) vanishes),
    /// eq. 43 read as virtual work is the profile's slope exactly:
    /// Σ v_j dM_j/dθ = Σ v_j (M_str′ a_j + M_str a_j′) = M_str′ Σ v_j a_j = M_str′.
    /// The other reading, Σ (dM_j/dθ)/a_j, would give M_str′ once per joint.
    #[test]
    fn without_gravity_at_zero_eq_43_is_the_profile_slope() {
        let p = Params { g: 0.0, ..Params::default() };
        let rows = table(&p, &Rig::default(), &[-5.0, 0.0, 5.0]);
        for setting in 0..3 {
            let r = rows[3 * setting + 1].as_ref().unwrap();
            assert_eq!(r.row.swa_deg, 0.0);
            let slope = p.m_max / p.theta_max_deg.to_radians();
            assert_eq!(r.dm_str, slope);
            assert!((r.c_thesis - slope).abs() < 1e-7 * slope, "{} vs {slope}", r.c_thesis);
            // The joint torques vanish, so every defined secant is 0.
            assert!(r.k_secant.iter().flatten().all(|k| *k == 0.0), "{:?}", r.k_secant);
        }
    }

    /// Σ_j v_j a_j = 1 with a = ∂τ/∂M_str at a fixed posture: the joints'
    /// power is the wheel's, the identity that makes ∂M_str/∂M_j = v_j.
    #[test]
    fn the_joint_torques_of_the_wheel_torque_do_its_work() {
        let arm = Arm::new(Params::default());
        for swa in [-40.0, 0.0, 25.0, 60.0] {
            let q = arm.posture(swa).unwrap();
            let v = posture_tangent(&arm.model, &FREE, &q, &[f64::to_radians(swa)], u::THETA, &Default::default()).unwrap();
            let mut data = solver::model::StaticsData::default();
            let (with, without) = (
                crate::model::statics::statics_with_torque(&arm.params, &arm.model, &q, swa, 1.0, &mut data).tau,
                crate::model::statics::statics_with_torque(&arm.params, &arm.model, &q, swa, 0.0, &mut data).tau,
            );
            let work: f64 = (0..6).map(|k| v[k] * (with[FREE[k]] - without[FREE[k]])).sum();
            assert!((work - 1.0).abs() < 1e-12, "Σ v a = {work} at {swa}°");
        }
    }

    /// The difference step: halving h moves dM_j/dθ by less than 1e-7 of its
    /// largest value (the truncation error is h²-small, the postures' noise too).
    #[test]
    fn the_path_derivative_does_not_depend_on_the_step() {
        let arm = Arm::new(Params::default());
        let mut rows = Vec::new();
        crate::experiments::sweep::sweep_rows(&arm, &[-60.0, 10.0, 75.0], |r| {
            rows.push(*r);
            Ok::<(), ()>(())
        })
        .unwrap()
        .unwrap();
        for row in &rows {
            let a = at_row(&arm, (-20.0, 20.0), row, &Rig::default(), STEP_DEG).unwrap();
            let b = at_row(&arm, (-20.0, 20.0), row, &Rig::default(), STEP_DEG / 2.0).unwrap();
            let scale = a.dtau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for k in 0..6 {
                assert!((a.dtau[k] - b.dtau[k]).abs() < 1e-7 * scale, "joint {k} at {}°: {} vs {}", row.swa_deg, a.dtau[k], b.dtau[k]);
            }
        }
    }

    /// Eq. 43's right side is its left side plus the linearisation's
    /// geometric parts, c_thesis = M_str′ + c_gravity + c_preload (the module's
    /// derivation), with and without gravity: two independent finite
    /// differences (along the path, h = 0.01°; the linearisation's, 1e-6),
    /// each good to about 1e-7 of what it differentiates.
    #[test]
    fn eq_43_is_the_profile_slope_plus_the_geometric_stiffness() {
        let no_gravity = Params { g: 0.0, ..Params::default() };
        for p in [Params::default(), no_gravity] {
            for row in table(&p, &Rig::default(), &solver::sweep::grid(-90.0, 90.0, 15.0)) {
                let r = row.unwrap();
                let want = r.dm_str + r.rig.c_gravity + r.rig.c_preload;
                let scale = r.dm_str.abs() + r.rig.c_gravity.abs() + r.rig.c_preload.abs();
                assert!((r.c_thesis - want).abs() < 1e-6 * scale, "{:?} at {}°: {} vs {want}", r.setting, r.row.swa_deg, r.c_thesis);
            }
        }
    }

    /// Eq. 43 with K = diag(K_tangent) is the rig's c_joints = vᵀ K v: the
    /// same posture, the linearisation's mode against the posture's tangent.
    #[test]
    fn eq_43_is_the_joint_part_of_the_linearised_stiffness() {
        for row in table(&Params::default(), &Rig::default(), &[-45.0, 0.0, 45.0, 80.0]) {
            let r = row.unwrap();
            let (c, want) = (r.rig.c_joints, r.c_thesis_defined);
            assert!((c - want).abs() < 1e-12 * want.abs().max(1.0), "{:?} at {}°: {c} vs {want}", r.setting, r.row.swa_deg);
            let skipped: f64 = (0..6).filter(|&k| r.k_tangent[k].is_none()).map(|k| r.dphi[k] * r.dtau[k]).sum();
            assert!((r.c_thesis - r.c_thesis_defined - skipped).abs() < 1e-9 * r.c_thesis.abs().max(1.0));
        }
    }
}

#[cfg(test)]
mod against_the_sweep {
    use super::*;
    use crate::experiments::sweep::{HEADER, write_sweep};

    /// The sweep's CSV (`driver-arm sweep`) read back: every row's numbers by column name.
    fn sweep_csv(arm: &Arm, grid: &[f64]) -> Vec<std::collections::HashMap<String, f64>> {
        let mut out = Vec::new();
        write_sweep(arm, grid, &mut out, |_| {}).unwrap().unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        let names: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(names.join(","), HEADER);
        lines.map(|l| names.iter().map(|n| n.to_string()).zip(l.split(',').map(|v| v.parse().unwrap())).collect()).collect()
    }

    /// K_secant,j = M_j/φ_j exactly, from the numbers the sweep's CSV prints
    /// (it prints each in the shortest form that reads back to the same bits).
    #[test]
    fn the_secant_is_the_sweeps_torque_over_its_angle() {
        let grid = solver::sweep::grid(-60.0, 60.0, 20.0);
        let rows = table(&Params::default(), &Rig::default(), &grid);
        let arm = Arm::new(Params::default().with_shoulders(SETTINGS[2].0, SETTINGS[2].1));
        let csv = sweep_csv(&arm, &grid);
        let ours: Vec<&ThesisRow> = rows.iter().flatten().filter(|r| r.setting == SETTINGS[2]).collect();
        assert_eq!(ours.len(), csv.len());
        let mut compared = 0;
        for (r, c) in ours.iter().zip(&csv) {
            assert_eq!(r.row.swa_deg, c["swa_deg"]);
            for (k, j) in joint_names().iter().enumerate() {
                let (phi, tau) = (c[*j], c[&format!("tau_{j}")]);
                match r.k_secant[k] {
                    Some(ks) => {
                        assert_eq!(ks.to_bits(), (tau / phi).to_bits(), "{j} at {}°", r.row.swa_deg);
                        compared += 1;
                    }
                    None => assert!(phi.abs() < PHI_MIN),
                }
            }
        }
        assert!(compared > 30, "{compared} secants compared");
    }

    /// K_tangent,j against the sweep's own rows a step δ either side:
    /// (M_j(θ+δ) − M_j(θ−δ)) / (φ_j(θ+δ) − φ_j(θ−δ)), whose error is O(δ²).
    #[test]
    fn the_tangent_is_the_slope_of_the_sweeps_rows() {
        let delta = 0.05;
        let arm = Arm::new(Params::default());
        for swa in [-70.0, -20.0, 5.0, 50.0] {
            let grid = [swa - delta, swa, swa + delta];
            let csv = sweep_csv(&arm, &grid);
            let rows: Vec<ThesisRow> =
                table(&Params::default(), &Rig::default(), &grid).into_iter().flatten().filter(|r| r.setting == SETTINGS[2]).collect();
            let r = &rows[1];
            for (k, j) in joint_names().iter().enumerate() {
                let tau = format!("tau_{j}");
                let fd = (csv[2][&tau] - csv[0][&tau]) / (csv[2][*j] - csv[0][*j]);
                let Some(kt) = r.k_tangent[k] else { continue };
                assert!((kt - fd).abs() < 1e-5 * kt.abs().max(1.0), "{j} at {swa}°: {kt} vs the sweep's {fd}");
            }
        }
    }
}

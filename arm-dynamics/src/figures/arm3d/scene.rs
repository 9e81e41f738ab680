//! The scene: the geometry of the arms on the wheel at each posture, from the generated
//! kernels of the model in the world frame N, and the rim, for the rows of the main setting's
//! sweep nearest to the angles asked for (the posture is the row's q, never solved again).

use super::projection::View;
use super::{DEFAULT_SIZE, PANEL_SWA_DEG};
use crate::figures::FigureData;
use crate::figures::engine::format_tick;
use crate::model::generated::{self as arm, NB, NPX, NQ, NX, body, point};
use crate::model::wheel::{Hand, Wheel};

/// Indices into [`ArmPanel::joints`].
pub(super) const A: usize = 0;
pub(super) const B: usize = 1;
pub(super) const C: usize = 2;
pub(super) const D: usize = 3;
pub(super) const E: usize = 4;
pub(super) const F: usize = 5;

/// How many points of the rim are drawn (a closed polygon).
pub(super) const RIM_SAMPLES: usize = 180;

/// The length of the axis arrows at the origin [m].
pub(super) const AXIS_LENGTH: f64 = 0.1;

/// One posture of the arms on the wheel, in N \[m\].
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPanel {
    /// The steering wheel angle θ of the row \[deg\].
    pub swa_deg: f64,
    /// The row's posture q = (α1, α4, β1, β2, β3, β4, γ2, γ3) \[rad\].
    pub q: [f64; NQ],
    /// The joints A, B, C, D, E, F (the order of [`JOINT_NAMES`](super::JOINT_NAMES); C and D are the hands).
    pub joints: [[f64; 3]; 6],
    /// The CoMs of the five bodies: girdle, right upper arm, right forearm, left upper arm, left forearm.
    pub coms: [[f64; 3]; NB],
    /// The grip points p_R(θ), p_L(θ) of the wheel at this angle.
    pub grips: [[f64; 3]; 2],
}

/// The picture of the arms on the wheel: its geometry, view, titles and size.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPicture {
    /// The figure's title (names the shoulder setting).
    pub title: String,
    /// The locked shoulder setting (α1, α4) of the sweep drawn \[deg\].
    pub setting: (f64, f64),
    /// The wheel centre c_sw \[m\].
    pub wheel_centre: [f64; 3],
    /// The rim, a closed polygon (the last point is the first) \[m\].
    pub rim: Vec<[f64; 3]>,
    /// The panels, left to right, ascending in SWA.
    pub panels: Vec<ArmPanel>,
    /// The projection.
    pub view: View,
    /// The figure size \[px\] (at least [`MIN_SIZE`](super::MIN_SIZE)).
    pub size: (u32, u32),
}

/// Why the picture of the arms cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ArmPictureError {
    /// `FigureData::main` names no sweep.
    #[error("there is no sweep {main} to draw the arms from: the figure data has {count}")]
    NoSweep {
        /// The index asked for.
        main: usize,
        /// How many sweeps there are.
        count: usize,
    },
    /// The sweep has no row.
    #[error("the sweep of α1 = {}°, α4 = {}° has no solved angle to draw the arms at", format_tick(setting.0), format_tick(setting.1))]
    EmptySweep {
        /// Its shoulder setting (α1, α4) \[deg\].
        setting: (f64, f64),
    },
    /// No angle was asked for.
    #[error("no steering wheel angle was asked for")]
    NoAngles,
}

/// The picture at the angles of [`PANEL_SWA_DEG`], from the main setting's sweep.
pub fn arm_3d(data: &FigureData) -> Result<ArmPicture, ArmPictureError> {
    arm_3d_at(data, &PANEL_SWA_DEG)
}

/// The picture with one panel per angle of `swa_deg` \[deg\], each at the row of the main
/// setting's sweep nearest to it (an angle whose nearest row is already drawn adds no panel;
/// the panels are in the order of the rows).
pub fn arm_3d_at(data: &FigureData, swa_deg: &[f64]) -> Result<ArmPicture, ArmPictureError> {
    let sweep = data.sweeps.get(data.main).ok_or(ArmPictureError::NoSweep { main: data.main, count: data.sweeps.len() })?;
    if sweep.rows.is_empty() {
        return Err(ArmPictureError::EmptySweep { setting: sweep.setting });
    }
    if swa_deg.is_empty() {
        return Err(ArmPictureError::NoAngles);
    }
    let mut picked: Vec<usize> = swa_deg
        .iter()
        .map(|&target| {
            let distance = |i: usize| (sweep.rows[i].swa_deg - target).abs();
            (0..sweep.rows.len()).min_by(|&i, &j| distance(i).total_cmp(&distance(j))).unwrap_or(0)
        })
        .collect();
    picked.sort_unstable();
    picked.dedup();

    let model = data.params.model();
    let wheel = Wheel::new(&data.params);
    let panels = picked
        .into_iter()
        .map(|i| {
            let row = &sweep.rows[i];
            panel(&model, &wheel, row.swa_deg, &row.q)
        })
        .collect();
    let rim =
        (0..=RIM_SAMPLES).map(|k| wheel.grip(Hand::Left, std::f64::consts::TAU * (k % RIM_SAMPLES) as f64 / RIM_SAMPLES as f64)).collect();
    let (a1, a4) = sweep.setting;
    Ok(ArmPicture {
        title: format!("The arms on the steering wheel, shoulders locked at α1 = {}°, α4 = {}°", format_tick(a1), format_tick(a4)),
        setting: sweep.setting,
        wheel_centre: wheel.centre,
        rim,
        panels,
        view: View::default(),
        size: DEFAULT_SIZE,
    })
}

/// The geometry of one posture, from the generated kernels.
fn panel(model: &arm::Model, wheel: &Wheel, swa_deg: f64, q: &[f64; NQ]) -> ArmPanel {
    let mut rotations = [[[0.0; 3]; 3]; NB];
    let mut origins = [[0.0; 3]; NB];
    arm::body_frames(model, q, &mut rotations, &mut origins);
    let mut points = [0.0; NPX];
    arm::point_positions(model, q, &mut points);
    let mut x = [0.0; NX];
    arm::com_positions(model, q, &mut x);
    let at = |k: usize| [points[3 * k], points[3 * k + 1], points[3 * k + 2]];
    let mut joints = [[0.0; 3]; 6];
    joints[A] = origins[body::UPPER_ARM_R];
    joints[B] = at(point::ELBOW_R);
    joints[C] = at(point::HAND_R);
    joints[D] = at(point::HAND_L);
    joints[E] = at(point::ELBOW_L);
    joints[F] = origins[body::UPPER_ARM_L];
    let coms = std::array::from_fn(|b| [x[3 * b], x[3 * b + 1], x[3 * b + 2]]);
    let theta = swa_deg.to_radians();
    ArmPanel { swa_deg, q: *q, joints, coms, grips: [wheel.grip(Hand::Right, theta), wheel.grip(Hand::Left, theta)] }
}

#[cfg(test)]
pub(super) mod tests {
    use super::super::JOINT_NAMES;
    use super::super::projection::dot;
    use super::*;
    use crate::model::params::Params;

    /// The figure data of the three shoulder settings over −60…60° in 5° steps, as
    /// `driver-arm figures` collects them.
    pub(crate) fn figure_data() -> FigureData {
        crate::figures::collect(&Params::default(), &crate::figures::SweepRange { from: -60.0, to: 60.0, step: 5.0 }).unwrap()
    }

    fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    #[test]
    fn the_panels_are_the_rows_and_the_hands_are_on_the_grip_points() {
        let data = figure_data();
        let picture = arm_3d(&data).unwrap();
        let rows = &data.sweeps[2].rows;
        let wheel = Wheel::new(&data.params);
        let p = &data.params;
        assert_eq!(picture.panels.iter().map(|p| p.swa_deg).collect::<Vec<_>>(), PANEL_SWA_DEG);
        assert!(picture.title.contains("α1 = −20°, α4 = 20°"), "{}", picture.title);
        assert_eq!(picture.setting, (-20.0, 20.0));
        for panel in &picture.panels {
            let row = rows.iter().find(|r| r.swa_deg == panel.swa_deg).unwrap();
            assert_eq!(panel.q, row.q, "the posture is the row's, bit for bit");
            let theta = panel.swa_deg.to_radians();
            let (p_r, p_l) = (wheel.grip(Hand::Right, theta), wheel.grip(Hand::Left, theta));
            assert!(distance(&panel.joints[C], &p_r) < 1e-9, "SWA {}: C {:?}, p_R {p_r:?}", panel.swa_deg, panel.joints[C]);
            assert!(distance(&panel.joints[D], &p_l) < 1e-9, "SWA {}: D {:?}, p_L {p_l:?}", panel.swa_deg, panel.joints[D]);
            assert_eq!(panel.grips, [p_r, p_l]);
            // The segments have the model's lengths, the shoulders are where spec §1 puts them.
            let j = &panel.joints;
            assert_eq!((j[A], j[F]), ([0.0; 3], [0.0, p.l1, 0.0]));
            for (a, b, length) in [(A, B, p.l2), (B, C, p.l3), (F, E, p.l4), (E, D, p.l5)] {
                assert!((distance(&j[a], &j[b]) - length).abs() < 1e-12, "{}–{}", JOINT_NAMES[a], JOINT_NAMES[b]);
            }
            // Each CoM on its segment at its distance from the joint.
            assert!(distance(&panel.coms[0], &[0.0, p.l1 / 2.0, 0.0]) < 1e-15);
            for (com, joint, length, cg) in [(1, A, p.l2, p.cg2), (2, B, p.l3, p.cg3), (3, F, p.l4, p.cg4), (4, E, p.l5, p.cg5)] {
                let far = [B, C, E, D][com - 1];
                assert!((distance(&panel.coms[com], &j[joint]) - cg).abs() < 1e-12);
                assert!((distance(&panel.coms[com], &j[far]) - (length - cg)).abs() < 1e-12);
            }
        }
        // The rim: closed, every point on the circle of radius r_sw about c_sw in the wheel plane.
        assert_eq!(picture.rim.first(), picture.rim.last());
        for r in &picture.rim {
            assert!((distance(r, &wheel.centre) - p.r_sw).abs() < 1e-12);
            let off = [r[0] - wheel.centre[0], r[1] - wheel.centre[1], r[2] - wheel.centre[2]];
            assert!(dot(&off, &wheel.axis).abs() < 1e-12);
        }
    }

    #[test]
    fn angles_take_the_nearest_rows_once_each() {
        let data = figure_data();
        let picture = arm_3d_at(&data, &[12.0, -100.0, 13.0, -58.0, 80.0]).unwrap();
        assert_eq!(picture.panels.iter().map(|p| p.swa_deg).collect::<Vec<_>>(), [-60.0, 10.0, 15.0, 60.0]);
        assert_eq!(arm_3d_at(&data, &[]), Err(ArmPictureError::NoAngles));
        let other = FigureData { main: 0, ..data.clone() };
        assert!(arm_3d(&other).unwrap().title.contains("α1 = 0°, α4 = 0°"));
        let missing = FigureData { main: 3, ..data };
        assert_eq!(arm_3d(&missing), Err(ArmPictureError::NoSweep { main: 3, count: 3 }));
    }
}

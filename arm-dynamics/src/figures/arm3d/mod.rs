//! The arms on the steering wheel at several steering wheel angles, in a parallel projection
//! (thesis figures 5, A-9, A-11, A-13).
//!
//! One panel per posture, each taken from a row of the main shoulder setting's sweep (the row
//! nearest to each of [`PANEL_SWA_DEG`]; the posture is the row's q, never solved again). In each
//! panel, drawn from the generated kernels of the model in the world frame N (spec §1: x forward
//! from the driver to the wheel, y to the driver's left, z up):
//!
//! - the shoulder girdle A–F, the right arm A–B–C and the left arm F–E–D as segments, one
//!   colour each, the joints as circles (labelled in the first panel), the five segment CoMs as
//!   small black diamonds;
//! - the steering wheel rim (spec §3, sampled with [`Wheel::grip`](crate::model::wheel::Wheel::grip)), its centre, and the grip
//!   points p_R(θ), p_L(θ) at the panel's SWA as green rings joined by a dashed diameter — the
//!   hands C and D sit in the rings when the posture satisfies the hand constraints, a visual
//!   check of the posture;
//! - the axes x, y, z of N as small arrows at the origin A;
//! - under the scene, the row's joint angles β1, β2, γ2 (right arm) and β4, β3, γ3 (left arm) in
//!   degrees (α1, α4 are the setting's, in the figure title).
//!
//! The projection is orthographic ([`View`]: seen from the driver's right, behind and above,
//! azimuth −127.5° from x and elevation 45°), with one scale for both screen directions and every
//! panel, so that a circle is drawn as its projected ellipse and the panels compare directly.
//! The segments and the rim are painted far to near (the rim's far side behind the arms, its
//! near side in front); the labels go where they cover the least of the lines and markers.
//! The panels are in one row, or in several when that draws them larger (a tall figure).
//!

mod drawing;
mod labels;
mod layout;
pub mod projection;
pub mod scene;

use std::path::{Path, PathBuf};

use crate::figures::engine::backend::{self, PlotError};
use layout::Canvas;

pub use projection::View;
pub use scene::{ArmPanel, ArmPicture, ArmPictureError, arm_3d, arm_3d_at};

/// The file stem of the figure: `arm_3d.png`, `arm_3d.svg`.
pub const STEM: &str = "arm_3d";

/// The steering wheel angles \[deg\] that [`arm_3d`] draws (each at the sweep's nearest row).
pub const PANEL_SWA_DEG: [f64; 5] = [-60.0, -30.0, 0.0, 30.0, 60.0];

/// The figure size \[px\] for five panels; the text, margins and lines are sized for it and scale
/// with [`ArmPicture::size`].
pub const DEFAULT_SIZE: (u32, u32) = (1600, 600);

/// The smallest figure [`draw`] accepts \[px\]: below it the labels no longer fit.
pub const MIN_SIZE: (u32, u32) = (800, 400);

/// The joints in the order of [`ArmPanel::joints`].
pub const JOINT_NAMES: [&str; 6] = ["A", "B", "C", "D", "E", "F"];

/// Draws `picture` into `dir/arm_3d.png` and `dir/arm_3d.svg` (whole or not at all) and returns
/// the two paths.
pub fn draw(dir: &Path, picture: &ArmPicture) -> Result<[PathBuf; 2], PlotError> {
    let stem = dir.join(STEM);
    let canvas = Canvas::new(picture).map_err(|reason| PlotError::data(&stem, reason))?;
    backend::write_png_svg(&stem, &canvas)
}

/// What the picture shows, found as [`draw`] finds it: for tests that check the picture by
/// what it says and where it puts the arms rather than by its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// The figure's title.
    pub title: String,
    /// The legend's entries, in order.
    pub legend: Vec<&'static str>,
    /// The panels, in order.
    pub panels: Vec<PanelShown>,
}

/// What one panel of the picture shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelShown {
    /// Its title ("SWA −60°").
    pub title: String,
    /// The joint angles under the scene: the right arm's, the left arm's.
    pub angles: [[String; 3]; 2],
    /// The pixels of the joints A…F (the order of [`JOINT_NAMES`]).
    pub joints: [(i32, i32); 6],
    /// The pixels of the grip points p_R, p_L.
    pub grips: [(i32, i32); 2],
    /// The drawing area below the title \[px\]: left, top, width, height.
    pub area: (f64, f64, f64, f64),
}

/// What `picture` shows, or why it cannot be drawn.
pub fn shown(picture: &ArmPicture) -> Result<Shown, String> {
    let canvas = Canvas::new(picture)?;
    let panels = picture
        .panels
        .iter()
        .zip(&canvas.panels)
        .map(|(panel, (_, area))| PanelShown {
            title: drawing::panel_title(panel),
            angles: labels::angle_lines(panel),
            joints: panel.joints.map(|p| canvas.pixel(area, &p)),
            grips: panel.grips.map(|p| canvas.pixel(area, &p)),
            area: (area.x, area.y, area.w, area.h),
        })
        .collect();
    Ok(Shown { title: picture.title.clone(), legend: drawing::LEGEND.iter().map(|(_, text)| *text).collect(), panels })
}

#[cfg(test)]
mod tests {
    use super::scene::tests::figure_data;
    use super::*;
    use crate::figures::engine::backend::test_support::{clean, files_in, scratch};
    use crate::figures::sweep::{FREE_JOINTS, SYMBOLS};

    #[test]
    fn the_picture_shows_each_rows_posture_with_the_hands_in_the_grip_rings() {
        let data = figure_data();
        let picture = arm_3d(&data).unwrap();
        let shown = shown(&picture).unwrap();
        assert_eq!(shown.title, "The arms on the steering wheel, shoulders locked at α1 = −20°, α4 = 20°");
        assert_eq!(
            shown.legend,
            [
                "right arm A–B–C",
                "left arm F–E–D",
                "shoulder girdle A–F",
                "wheel rim and centre",
                "grip points p_R(θ), p_L(θ)",
                "joint",
                "segment CoM"
            ]
        );
        let titles: Vec<&str> = shown.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(titles, ["SWA −60°", "SWA −30°", "SWA 0°", "SWA 30°", "SWA 60°"]);
        let rows = &data.sweeps[data.main].rows;
        for (p, panel) in shown.panels.iter().zip(&picture.panels) {
            let row = rows.iter().find(|r| r.swa_deg == panel.swa_deg).unwrap();
            // The angles under the scene are the row's, to a tenth of a degree.
            for (lines, joints) in p.angles.iter().zip([&FREE_JOINTS[..3], &FREE_JOINTS[3..]]) {
                for (line, &j) in lines.iter().zip(joints) {
                    let value: f64 =
                        line.trim_start_matches(&format!("{} = ", SYMBOLS[j])).trim_end_matches('°').replace('−', "-").parse().unwrap();
                    assert!((value - row.q[j].to_degrees()).abs() <= 0.05 + 1e-12, "{line} against {}", row.q[j].to_degrees());
                }
            }
            // The hands C, D drawn in the grip rings, every joint inside the drawing area.
            assert!((p.joints[2].0 - p.grips[0].0).abs() <= 1 && (p.joints[2].1 - p.grips[0].1).abs() <= 1, "{p:?}");
            assert!((p.joints[3].0 - p.grips[1].0).abs() <= 1 && (p.joints[3].1 - p.grips[1].1).abs() <= 1, "{p:?}");
            let (x, y, w, h) = p.area;
            assert!(
                p.joints.iter().all(|&(px, py)| f64::from(px) > x && f64::from(px) < x + w && f64::from(py) > y && f64::from(py) < y + h)
            );
            // The shoulders are fixed in N: at the same place in every panel.
            let first = &shown.panels[0];
            let offset = |q: &PanelShown, k: usize| (f64::from(q.joints[k].0) - q.area.0, f64::from(q.joints[k].1) - q.area.1);
            for k in [0, 5] {
                let (a, b) = (offset(p, k), offset(first, k));
                assert!((a.0 - b.0).abs() <= 1.0 && (a.1 - b.1).abs() <= 1.0, "{} {a:?} {b:?}", JOINT_NAMES[k]);
            }
        }
        assert_eq!(shown.panels[0].angles[0][0], "β1 = −17.1°");
        assert_eq!(shown.panels[4].angles[1][2], "γ3 = −37.0°");
    }

    #[test]
    fn every_label_is_drawn() {
        let dir = scratch("arm3d", "drawn");
        let picture = arm_3d(&figure_data()).unwrap();
        let [png, svg] = draw(&dir, &picture).unwrap();
        assert_eq!((png, svg.clone()), (dir.join("arm_3d.png"), dir.join("arm_3d.svg")));
        assert_eq!(files_in(&dir), ["arm_3d.png", "arm_3d.svg"], "no partial file is left");
        let svg = std::fs::read_to_string(&svg).unwrap();
        let texts: Vec<&str> = svg.split("<text").skip(1).filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim())).collect();
        let title = "The arms on the steering wheel, shoulders locked at α1 = −20°, α4 = 20°";
        let labels = [title, "SWA −60°", "SWA −30°", "SWA 0°", "SWA 30°", "SWA 60°", "right arm A–B–C", "β1 = −17.1°", "γ3 = −37.0°"];
        for label in labels.iter().chain(&JOINT_NAMES) {
            assert!(texts.contains(label), "the SVG lacks {label:?}: {texts:?}");
        }
        // The axes named in every panel, the joints in the first only.
        for (name, n) in [("x", 5), ("y", 5), ("z", 5), ("A", 1), ("E", 1)] {
            assert_eq!(texts.iter().filter(|t| **t == name).count(), n, "{name}");
        }
        clean(&dir);
    }

    #[test]
    fn an_empty_sweep_is_an_error_and_leaves_no_file() {
        let dir = scratch("arm3d", "empty");
        let mut data = figure_data();
        data.sweeps[2].rows.clear();
        let err = arm_3d(&data).unwrap_err();
        assert_eq!(err, ArmPictureError::EmptySweep { setting: (-20.0, 20.0) });
        assert!(err.to_string().contains("α1 = −20°, α4 = 20°"), "{err}");

        data.main = 1;
        let mut picture = arm_3d(&data).unwrap();
        picture.panels.clear();
        let err = draw(&dir, &picture).unwrap_err();
        assert!(matches!(err, PlotError::Data { .. }) && err.to_string().contains("arm_3d.png"), "{err}");
        assert!(err.to_string().contains("no posture"), "{err}");

        let mut picture = arm_3d(&data).unwrap();
        picture.panels[1].joints[scene::B][2] = f64::NAN;
        assert!(draw(&dir, &picture).unwrap_err().to_string().contains("not finite"));
        picture = arm_3d(&data).unwrap();
        picture.size = (300, 200);
        assert!(draw(&dir, &picture).unwrap_err().to_string().contains("300 × 200 px"));
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }
}

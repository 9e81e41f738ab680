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
//! - the steering wheel rim (spec §3, sampled with [`Wheel::grip`]), its centre, and the grip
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
//! [`arm_3d`] builds the geometry (pure, tested); [`draw`] writes `arm_3d.png` and `arm_3d.svg`.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FigureData;
use crate::figures::plotting::{self, Drawing, FAMILY, PlotError, format_tick};
use crate::model::generated::{self as arm, NB, NPX, NQ, NX};
use crate::model::wheel::{Hand, Wheel};

/// The file stem of the figure: `arm_3d.png`, `arm_3d.svg`.
pub const STEM: &str = "arm_3d";

/// The steering wheel angles [deg] that [`arm_3d`] draws (each at the sweep's nearest row).
pub const PANEL_SWA_DEG: [f64; 5] = [-60.0, -30.0, 0.0, 30.0, 60.0];

/// The figure size [px] for five panels; the text, margins and lines are sized for it and scale
/// with [`ArmPicture::size`].
pub const DEFAULT_SIZE: (u32, u32) = (1600, 600);

/// The smallest figure [`draw`] accepts [px]: below it the labels no longer fit.
pub const MIN_SIZE: (u32, u32) = (800, 400);

/// The joints in the order of [`ArmPanel::joints`].
pub const JOINT_NAMES: [&str; 6] = ["A", "B", "C", "D", "E", "F"];

/// Indices into [`ArmPanel::joints`].
const A: usize = 0;
const B: usize = 1;
const C: usize = 2;
const D: usize = 3;
const E: usize = 4;
const F: usize = 5;

/// The points of `models/driver_arm.toml` in `point_positions` (checked by a test against
/// `generated::POINTS`): C, D, B, E.
const HAND_R: usize = 0;
const HAND_L: usize = 1;
const ELBOW_R: usize = 2;
const ELBOW_L: usize = 3;

/// The bodies whose joints are the shoulders A and F (checked by a test).
const UPPER_ARM_R: usize = 1;
const UPPER_ARM_L: usize = 3;

/// How many points of the rim are drawn (a closed polygon).
const RIM_SAMPLES: usize = 180;

/// The length of the axis arrows at the origin [m].
const AXIS_LENGTH: f64 = 0.1;

/// The direction the projection looks from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The azimuth of the viewer about z, from the x axis towards y [deg].
    pub azimuth_deg: f64,
    /// The elevation of the viewer above the x–y plane [deg].
    pub elevation_deg: f64,
}

impl Default for View {
    /// From the driver's right, behind and above (azimuth −127.5°, elevation 45°): the left arm
    /// clear of the girdle and the right arm, the rim an open ellipse.
    fn default() -> Self {
        View { azimuth_deg: -127.5, elevation_deg: 45.0 }
    }
}

impl View {
    /// The screen's right and up directions and the direction towards the viewer, in N (an
    /// orthonormal right-handed basis).
    pub fn basis(&self) -> [[f64; 3]; 3] {
        let (sa, ca) = self.azimuth_deg.to_radians().sin_cos();
        let (se, ce) = self.elevation_deg.to_radians().sin_cos();
        let right = [-sa, ca, 0.0];
        let up = [-se * ca, -se * sa, ce];
        let towards = [ce * ca, ce * sa, se];
        [right, up, towards]
    }

    /// The point `p` of N on the screen [m]: (right, up, towards the viewer).
    pub fn project(&self, p: &[f64; 3]) -> [f64; 3] {
        self.basis().map(|e| dot(&e, p))
    }
}

/// One posture of the arms on the wheel, in N [m].
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPanel {
    /// The steering wheel angle θ of the row [deg].
    pub swa_deg: f64,
    /// The row's posture q = (α1, α4, β1, β2, β3, β4, γ2, γ3) [rad].
    pub q: [f64; NQ],
    /// The joints A, B, C, D, E, F (the order of [`JOINT_NAMES`]; C and D are the hands).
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
    /// The locked shoulder setting (α1, α4) of the sweep drawn [deg].
    pub setting: (f64, f64),
    /// The wheel centre c_sw [m].
    pub wheel_centre: [f64; 3],
    /// The rim, a closed polygon (the last point is the first) [m].
    pub rim: Vec<[f64; 3]>,
    /// The panels, left to right, ascending in SWA.
    pub panels: Vec<ArmPanel>,
    /// The projection.
    pub view: View,
    /// The figure size [px] (at least [`MIN_SIZE`]).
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
        /// Its shoulder setting (α1, α4) [deg].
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

/// The picture with one panel per angle of `swa_deg` [deg], each at the row of the main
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
    let point = |k: usize| [points[3 * k], points[3 * k + 1], points[3 * k + 2]];
    let mut joints = [[0.0; 3]; 6];
    joints[A] = origins[UPPER_ARM_R];
    joints[B] = point(ELBOW_R);
    joints[C] = point(HAND_R);
    joints[D] = point(HAND_L);
    joints[E] = point(ELBOW_L);
    joints[F] = origins[UPPER_ARM_L];
    let coms = std::array::from_fn(|b| [x[3 * b], x[3 * b + 1], x[3 * b + 2]]);
    let theta = swa_deg.to_radians();
    ArmPanel { swa_deg, q: *q, joints, coms, grips: [wheel.grip(Hand::Right, theta), wheel.grip(Hand::Left, theta)] }
}

/// Draws `picture` into `dir/arm_3d.png` and `dir/arm_3d.svg` (whole or not at all) and returns
/// the two paths.
pub fn draw(dir: &Path, picture: &ArmPicture) -> Result<[PathBuf; 2], PlotError> {
    let stem = dir.join(STEM);
    let scene = Scene::new(picture).map_err(|reason| PlotError::data(&stem, reason))?;
    plotting::write_png_svg(&stem, &scene)
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The colours: one per arm, the girdle, the wheel, the grip points.
const RIGHT_ARM: RGBColor = plotting::PALETTE[0];
const LEFT_ARM: RGBColor = plotting::PALETTE[1];
const GIRDLE: RGBColor = plotting::PALETTE[4];
const GRIP: RGBColor = plotting::PALETTE[2];
const RIM: RGBColor = RGBColor(105, 105, 105);
const INK: RGBColor = RGBColor(25, 25, 25);
const FRAME: RGBColor = RGBColor(215, 215, 215);

/// Sizes [px] at [`DEFAULT_SIZE`], scaled with the figure.
#[derive(Clone, Copy, Debug)]
struct Layout {
    scale: f64,
}

impl Layout {
    const TITLE_FONT: f64 = 25.0;
    const TITLE_HEIGHT: f64 = 46.0;
    const LEGEND_FONT: f64 = 16.0;
    const LEGEND_ROW: f64 = 28.0;
    const PANEL_TITLE_FONT: f64 = 20.0;
    const PANEL_TITLE_HEIGHT: f64 = 34.0;
    /// The posture's joint angles under each scene: three lines and a gap.
    const TABLE_FONT: f64 = 15.0;
    const TABLE_LINE: f64 = 21.0;
    const TABLE_HEIGHT: f64 = 3.0 * Self::TABLE_LINE + 12.0;
    const LABEL_FONT: f64 = 17.0;
    const AXIS_FONT: f64 = 15.0;
    const MARGIN: f64 = 10.0;
    /// Space kept free inside a panel around the scene, for the labels.
    const PAD: f64 = 24.0;
    const ARM_WIDTH: f64 = 4.0;
    const RIM_WIDTH: f64 = 2.0;
    const JOINT_RADIUS: f64 = 5.5;
    const COM_SIZE: f64 = 4.5;
    const GRIP_RADIUS: f64 = 10.0;
    const ARROW_HEAD: f64 = 8.0;
    const KEY_WIDTH: f64 = 30.0;
    const KEY_GAP: f64 = 7.0;
    const ENTRY_GAP: f64 = 26.0;

    fn of((w, h): (u32, u32)) -> Self {
        Layout { scale: (f64::from(w) / f64::from(DEFAULT_SIZE.0)).min(f64::from(h) / f64::from(DEFAULT_SIZE.1)) }
    }

    fn f(self, at_default: f64) -> f64 {
        at_default * self.scale
    }

    fn px(self, at_default: f64) -> u32 {
        (at_default * self.scale).round().max(1.0) as u32
    }

    fn font(self, at_default: f64, pos: Pos) -> TextStyle<'static> {
        TextStyle::from((FAMILY, at_default * self.scale).into_font()).color(&INK).pos(pos)
    }

    fn line(self, colour: RGBColor, width: f64) -> ShapeStyle {
        colour.stroke_width(self.px(width))
    }
}

/// A rectangle of the figure [px]: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rect {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

/// The checked picture and where everything goes, shared by the PNG and the SVG.
struct Scene<'a> {
    picture: &'a ArmPicture,
    layout: Layout,
    /// The panels' outlines, and their drawing areas below the panel titles.
    panels: Vec<(Rect, Rect)>,
    /// Pixels per metre, the same in both directions and every panel.
    scale: f64,
    /// The screen point [m] that goes to the centre of each drawing area.
    centre: (f64, f64),
}

/// Where the legend and the panels start (below the title and the legend) at a layout [px].
fn panels_top(layout: Layout) -> f64 {
    layout.f(Layout::TITLE_HEIGHT + Layout::LEGEND_ROW + Layout::MARGIN)
}

/// The panels of a figure of `size` px, in the rows and columns that draw a scene of `span` m
/// (width, height on the screen) largest, the last row centred; and that scale [px/m]. Each
/// panel is its outline and its drawing area below the panel title.
fn grid(layout: Layout, (w, h): (u32, u32), n: usize, span: [f64; 2]) -> (Vec<(Rect, Rect)>, f64) {
    let margin = layout.f(Layout::MARGIN);
    let top = panels_top(layout);
    let (width, height) = (f64::from(w) - 2.0 * margin, f64::from(h) - top - margin);
    let (title_h, pad) = (layout.f(Layout::PANEL_TITLE_HEIGHT), layout.f(Layout::PAD));
    let table_h = layout.f(Layout::TABLE_HEIGHT);
    let scale_of = |rows: usize| {
        let columns = n.div_ceil(rows);
        let (cell_w, cell_h) = (width / columns as f64, height / rows as f64);
        ((cell_w - 2.0 * pad) / span[0]).min((cell_h - title_h - table_h - 2.0 * pad) / span[1])
    };
    // The fewest rows among those that give the largest scale.
    let rows = (1..=n.max(1)).fold(1, |best, rows| if scale_of(rows) > scale_of(best) * (1.0 + 1e-9) { rows } else { best });
    let columns = n.div_ceil(rows);
    let (cell_w, cell_h) = (width / columns as f64, height / rows as f64);
    let panels = (0..n)
        .map(|i| {
            let (row, column) = (i / columns, i % columns);
            let in_row = columns.min(n - row * columns);
            let left = margin + 0.5 * (width - in_row as f64 * cell_w);
            let outline = Rect { x: left + column as f64 * cell_w, y: top + row as f64 * cell_h, w: cell_w, h: cell_h };
            (outline, Rect { x: outline.x, y: outline.y + title_h, w: cell_w, h: cell_h - title_h - table_h })
        })
        .collect();
    (panels, scale_of(rows))
}

impl<'a> Scene<'a> {
    fn new(picture: &'a ArmPicture) -> Result<Self, String> {
        let (w, h) = picture.size;
        if w < MIN_SIZE.0 || h < MIN_SIZE.1 {
            return Err(format!("a figure of {w} × {h} px is smaller than the {} × {} px its labels need", MIN_SIZE.0, MIN_SIZE.1));
        }
        if picture.panels.is_empty() {
            return Err("there is no posture to draw".into());
        }
        if picture.rim.len() < 3 {
            return Err(format!("the wheel rim has {} points; it needs at least 3", picture.rim.len()));
        }
        let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        if !picture.rim.iter().all(finite) || !finite(&picture.wheel_centre) {
            return Err("the wheel has a coordinate that is not finite".into());
        }
        if let Some(p) =
            picture.panels.iter().find(|p| !p.swa_deg.is_finite() || !p.joints.iter().chain(&p.coms).chain(&p.grips).all(finite))
        {
            return Err(format!("the posture at SWA {}° has a point that is not finite", format_tick(p.swa_deg)));
        }

        let layout = Layout::of(picture.size);
        // The extent of everything drawn, over all panels, on the screen [m].
        let view = picture.view;
        let axes = (0..3).map(|k| {
            let mut tip = [0.0; 3];
            tip[k] = AXIS_LENGTH;
            tip
        });
        let points = picture
            .panels
            .iter()
            .flat_map(|p| p.joints.iter().chain(&p.coms).chain(&p.grips).copied())
            .chain(picture.rim.iter().copied())
            .chain([picture.wheel_centre])
            .chain(axes);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            let s = view.project(&p);
            for k in 0..2 {
                lo[k] = lo[k].min(s[k]);
                hi[k] = hi[k].max(s[k]);
            }
        }
        let span = [(hi[0] - lo[0]).max(1e-6), (hi[1] - lo[1]).max(1e-6)];
        let (panels, scale) = grid(layout, picture.size, picture.panels.len(), span);
        if !(scale.is_finite() && scale > 0.0) {
            return Err("the scene has no extent to draw".into());
        }
        let centre = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
        Ok(Scene { picture, layout, panels, scale, centre })
    }

    /// The pixel of the point `p` of N in the drawing area `area`.
    fn pixel(&self, area: &Rect, p: &[f64; 3]) -> (i32, i32) {
        let s = self.picture.view.project(p);
        let x = area.x + 0.5 * area.w + self.scale * (s[0] - self.centre.0);
        let y = area.y + 0.5 * area.h - self.scale * (s[1] - self.centre.1);
        (x.round() as i32, y.round() as i32)
    }

    /// The depth of `p` towards the viewer [m].
    fn depth(&self, p: &[f64; 3]) -> f64 {
        self.picture.view.project(p)[2]
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        panel: &ArmPanel,
        (outline, area): (Rect, Rect),
        first: bool,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let inset = l.f(3.0);
        let corner = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
        root.draw(&Rectangle::new(
            [corner(outline.x + inset, outline.y + inset), corner(outline.x + outline.w - inset, outline.y + outline.h - inset)],
            FRAME.stroke_width(1),
        ))?;
        let font = l.font(Layout::PANEL_TITLE_FONT, Pos::new(HPos::Center, VPos::Center));
        let title = format!("SWA {}°", format_tick(panel.swa_deg));
        root.draw_text(&title, &font, corner(outline.x + 0.5 * outline.w, outline.y + 0.5 * l.f(Layout::PANEL_TITLE_HEIGHT)))?;

        let px = |p: &[f64; 3]| self.pixel(&area, p);
        let j = &panel.joints;

        // The segments and the rim, far to near.
        let segment = |a: [f64; 3], b: [f64; 3], colour, width| Segment { depth: self.depth(&mid(&a, &b)), a, b, colour, width };
        let mut segments: Vec<Segment> = [(A, F, GIRDLE), (A, B, RIGHT_ARM), (B, C, RIGHT_ARM), (F, E, LEFT_ARM), (E, D, LEFT_ARM)]
            .into_iter()
            .map(|(a, b, colour)| segment(j[a], j[b], colour, Layout::ARM_WIDTH))
            .chain(self.picture.rim.windows(2).map(|w| segment(w[0], w[1], RIM, Layout::RIM_WIDTH)))
            .collect();
        segments.sort_by(|a, b| a.depth.total_cmp(&b.depth));
        for s in &segments {
            thick_line(root, px(&s.a), px(&s.b), s.colour, l.f(s.width))?;
        }

        // The wheel centre and the diameter through the grip points.
        let c = self.picture.wheel_centre;
        for g in &panel.grips {
            root.draw(&DashedPathElement::new(vec![px(g), px(&c)], l.px(6.0), l.px(4.0), l.line(RIM, 1.2)))?;
        }
        root.draw(&Circle::new(px(&c), l.px(3.5), RIM.filled()))?;

        // Joints, CoMs and grip points on top, far to near.
        let mut marks: Vec<(f64, Mark, [f64; 3])> = Vec::new();
        marks.extend(j.iter().map(|p| (self.depth(p), Mark::Joint, *p)));
        marks.extend(panel.coms.iter().map(|p| (self.depth(p), Mark::Com, *p)));
        marks.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, mark, p) in &marks {
            self.draw_mark(root, *mark, px(p))?;
        }
        for g in &panel.grips {
            self.draw_mark(root, Mark::Grip, px(g))?;
        }

        self.draw_angles(root, panel, &outline, &area)?;
        let o = px(&[0.0; 3]);
        let tips: [(i32, i32); 3] = std::array::from_fn(|k| {
            let mut tip = [0.0; 3];
            tip[k] = AXIS_LENGTH;
            px(&tip)
        });
        self.draw_axes(root, o, &tips)?;

        // The labels, where they cover the least of the lines, the markers and each other.
        let mut lines: Vec<[(i32, i32); 2]> = segments.iter().map(|s| [px(&s.a), px(&s.b)]).collect();
        lines.extend(panel.grips.iter().map(|g| [px(g), px(&c)]));
        lines.extend(tips.iter().map(|&t| [o, t]));
        let joint_r = l.f(Layout::JOINT_RADIUS + 1.0);
        let mut markers: Vec<LabelBox> = j.iter().chain(&panel.coms).map(|p| LabelBox::around(px(p), joint_r, joint_r)).collect();
        let grip_r = l.f(Layout::GRIP_RADIUS + 1.0);
        markers.extend(panel.grips.iter().map(|g| LabelBox::around(px(g), grip_r, grip_r)));
        let mut placer = Placer::new(area, &lines, markers, l);
        let axis_font = l.font(Layout::AXIS_FONT, Pos::new(HPos::Center, VPos::Center));
        for (name, t) in ["x", "y", "z"].iter().zip(tips) {
            let direction = f64::from(t.1 - o.1).atan2(f64::from(t.0 - o.0));
            let size = root.estimate_text_size(name, &axis_font)?;
            let label = placer.place(t, direction, size, l.f(3.0));
            root.draw_text(name, &axis_font, label.centre())?;
        }
        if first {
            let font = l.font(Layout::LABEL_FONT, Pos::new(HPos::Center, VPos::Center));
            let neighbours: [&[usize]; 6] = [&[B, F], &[A, C], &[B], &[E], &[F, D], &[A, E]];
            for (i, name) in JOINT_NAMES.iter().enumerate() {
                let p = px(&j[i]);
                // Away from the segments that meet at the joint.
                let (mut dx, mut dy) = (0.0, 0.0);
                for &n in neighbours[i] {
                    let q = px(&j[n]);
                    let (ex, ey) = (f64::from(p.0 - q.0), f64::from(p.1 - q.1));
                    let len = ex.hypot(ey).max(1.0);
                    dx += ex / len;
                    dy += ey / len;
                }
                let direction = if dx.hypot(dy) > 0.2 { dy.atan2(dx) } else { -std::f64::consts::FRAC_PI_2 };
                let clearance = if i == C || i == D { grip_r } else { joint_r } + l.f(5.0);
                let size = root.estimate_text_size(name, &font)?;
                let label = placer.place(p, direction, size, clearance);
                root.draw_text(name, &font, label.centre())?;
            }
        }
        Ok(())
    }

    fn draw_mark<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        mark: Mark,
        (x, y): (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        match mark {
            Mark::Joint => {
                root.draw(&Circle::new((x, y), l.px(Layout::JOINT_RADIUS), WHITE.filled()))?;
                root.draw(&Circle::new((x, y), l.px(Layout::JOINT_RADIUS), INK.stroke_width(l.px(1.5))))
            }
            Mark::Com => {
                let s = l.px(Layout::COM_SIZE) as i32;
                root.draw(&Polygon::new(vec![(x, y - s), (x + s, y), (x, y + s), (x - s, y)], INK.filled()))
            }
            Mark::Grip => root.draw(&Circle::new((x, y), l.px(Layout::GRIP_RADIUS), GRIP.stroke_width(l.px(2.5)))),
        }
    }

    /// The posture's joint angles under the scene: the right arm's in its colour on the left,
    /// the left arm's on the right (α1, α4 are the setting's, in the figure title).
    fn draw_angles<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        panel: &ArmPanel,
        outline: &Rect,
        area: &Rect,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        // Indices into q = (α1, α4, β1, β2, β3, β4, γ2, γ3).
        let columns = [(RIGHT_ARM, [(2, "β1"), (3, "β2"), (6, "γ2")]), (LEFT_ARM, [(5, "β4"), (4, "β3"), (7, "γ3")])];
        let font = l.font(Layout::TABLE_FONT, Pos::new(HPos::Left, VPos::Center));
        let lines = columns.map(|(_, angles)| angles.map(|(i, name)| format!("{name} = {}°", format_angle(panel.q[i].to_degrees()))));
        let mut widths = [0.0; 2];
        for (width, column) in widths.iter_mut().zip(&lines) {
            for text in column {
                *width = f64::max(*width, f64::from(root.estimate_text_size(text, &font)?.0));
            }
        }
        // The blocks centred at 30 % and 70 % of the panel, or side by side in the middle when
        // that would bring them closer than the gap; the lines of a block aligned on the left.
        let gap = l.f(Layout::ENTRY_GAP);
        let centre = outline.x + 0.5 * outline.w;
        let mut left = [outline.x + 0.3 * outline.w - 0.5 * widths[0], outline.x + 0.7 * outline.w - 0.5 * widths[1]];
        if left[0] + widths[0] + gap > left[1] {
            left[0] = centre - 0.5 * (widths[0] + gap + widths[1]);
            left[1] = left[0] + widths[0] + gap;
        }
        for ((column, (colour, _)), x) in lines.iter().zip(&columns).zip(left) {
            let font = font.color(colour);
            for (line, text) in column.iter().enumerate() {
                let y = area.y + area.h + l.f(Layout::TABLE_LINE) * (line as f64 + 0.5);
                root.draw_text(text, &font, (x.round() as i32, y.round() as i32))?;
            }
        }
        Ok(())
    }

    /// The axes of N as arrows from the origin `o` to `tips` [px].
    fn draw_axes<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        o: (i32, i32),
        tips: &[(i32, i32); 3],
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        for &t in tips {
            let (dx, dy) = (f64::from(t.0 - o.0), f64::from(t.1 - o.1));
            let len = dx.hypot(dy).max(1.0);
            let (ux, uy) = (dx / len, dy / len);
            let head = l.f(Layout::ARROW_HEAD);
            let barb = |side: f64| {
                let (bx, by) = (-ux * head + side * uy * head * 0.45, -uy * head - side * ux * head * 0.45);
                (t.0 + bx.round() as i32, t.1 + by.round() as i32)
            };
            root.draw(&PathElement::new(vec![o, t], INK.stroke_width(l.px(1.5))))?;
            root.draw(&Polygon::new(vec![t, barb(1.0), barb(-1.0)], INK.filled()))?;
        }
        Ok(())
    }

    /// The legend under the title: one entry per kind of thing drawn, in one centred row (about
    /// 1200 px of the 1600 at the default size; the text scales with the width at most, so it
    /// always fits).
    fn draw_legend<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let font = l.font(Layout::LEGEND_FONT, Pos::new(HPos::Left, VPos::Center));
        let entries: [(Key, &str); 7] = [
            (Key::Line(RIGHT_ARM), "right arm A–B–C"),
            (Key::Line(LEFT_ARM), "left arm F–E–D"),
            (Key::Line(GIRDLE), "shoulder girdle A–F"),
            (Key::Rim, "wheel rim and centre"),
            (Key::Mark(Mark::Grip), "grip points p_R(θ), p_L(θ)"),
            (Key::Mark(Mark::Joint), "joint"),
            (Key::Mark(Mark::Com), "segment CoM"),
        ];
        let (key_w, key_gap, gap) = (l.f(Layout::KEY_WIDTH), l.f(Layout::KEY_GAP), l.f(Layout::ENTRY_GAP));
        let mut widths = Vec::with_capacity(entries.len());
        for (_, text) in &entries {
            widths.push(key_w + key_gap + f64::from(root.estimate_text_size(text, &font)?.0));
        }
        let total: f64 = widths.iter().sum::<f64>() + gap * (entries.len() - 1) as f64;
        let width = f64::from(self.picture.size.0);
        let mut x = (0.5 * (width - total)).max(l.f(Layout::MARGIN));
        let y = (l.f(Layout::TITLE_HEIGHT) + 0.5 * l.f(Layout::LEGEND_ROW)).round() as i32;
        for ((key, text), w) in entries.iter().zip(&widths) {
            let (x0, x1) = (x.round() as i32, (x + key_w).round() as i32);
            match key {
                Key::Line(colour) => thick_line(root, (x0, y), (x1, y), *colour, l.f(Layout::ARM_WIDTH))?,
                Key::Rim => {
                    root.draw(&PathElement::new(vec![(x0, y), (x1, y)], l.line(RIM, Layout::RIM_WIDTH)))?;
                    root.draw(&Circle::new(((x0 + x1) / 2, y), l.px(3.5), RIM.filled()))?;
                }
                Key::Mark(mark) => self.draw_mark(root, *mark, ((x0 + x1) / 2, y))?,
            }
            root.draw_text(text, &font, ((x + key_w + key_gap).round() as i32, y))?;
            x += w + gap;
        }
        Ok(())
    }
}

/// A line of the scene: an arm's segment or a piece of the rim.
struct Segment {
    /// Of its midpoint, towards the viewer [m].
    depth: f64,
    a: [f64; 3],
    b: [f64; 3],
    colour: RGBColor,
    /// At the default size [px].
    width: f64,
}

/// The kinds of point drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mark {
    Joint,
    Com,
    Grip,
}

/// A legend key.
#[derive(Clone, Copy, Debug)]
enum Key {
    Line(RGBColor),
    Rim,
    Mark(Mark),
}

/// An angle [deg] to one decimal, with a true minus ("−48.2", "0.6").
fn format_angle(deg: f64) -> String {
    let text = format!("{deg:.1}");
    if text == "-0.0" { "0.0".into() } else { text.replace('-', "−") }
}

/// A line of `width` px from `a` to `b` with round ends, as a filled polygon: the same width at
/// every slope (plotters' bitmap strokes are thinner on a diagonal) and joints without gaps.
/// Lines under 3 px are plain strokes.
fn thick_line<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: (i32, i32),
    b: (i32, i32),
    colour: RGBColor,
    width: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    if width < 3.0 {
        return root.draw(&PathElement::new(vec![a, b], colour.stroke_width(width.round().max(1.0) as u32)));
    }
    let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
    let len = dx.hypot(dy);
    let half = 0.5 * width;
    if len > 0.5 {
        let (nx, ny) = (-dy / len * half, dx / len * half);
        let corner = |p: (i32, i32), side: f64| ((f64::from(p.0) + side * nx).round() as i32, (f64::from(p.1) + side * ny).round() as i32);
        root.draw(&Polygon::new(vec![corner(a, 1.0), corner(b, 1.0), corner(b, -1.0), corner(a, -1.0)], colour.filled()))?;
    }
    let r = (half - 0.5).max(1.0).round() as u32;
    root.draw(&Circle::new(a, r, colour.filled()))?;
    root.draw(&Circle::new(b, r, colour.filled()))
}

/// A label's box [px]: its centre and half its width and height.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LabelBox {
    x: f64,
    y: f64,
    hw: f64,
    hh: f64,
}

impl LabelBox {
    fn around((x, y): (i32, i32), hw: f64, hh: f64) -> Self {
        LabelBox { x: f64::from(x), y: f64::from(y), hw, hh }
    }

    fn centre(&self) -> (i32, i32) {
        (self.x.round() as i32, self.y.round() as i32)
    }

    /// The area [px²] this box shares with `other`.
    fn overlap(&self, other: &LabelBox) -> f64 {
        let w = (self.hw + other.hw - (self.x - other.x).abs()).max(0.0);
        let h = (self.hh + other.hh - (self.y - other.y).abs()).max(0.0);
        w * h
    }

    fn contains(&self, (x, y): (f64, f64)) -> bool {
        (x - self.x).abs() <= self.hw && (y - self.y).abs() <= self.hh
    }

    /// How far [px] the box reaches out of `area`.
    fn outside(&self, area: &Rect) -> f64 {
        (area.x - (self.x - self.hw)).max(0.0)
            + ((self.x + self.hw) - (area.x + area.w)).max(0.0)
            + (area.y - (self.y - self.hh)).max(0.0)
            + ((self.y + self.hh) - (area.y + area.h)).max(0.0)
    }
}

/// Places labels in a drawing area where they cover the least of its lines, its markers and
/// the labels placed before.
struct Placer {
    area: Rect,
    layout: Layout,
    /// Points along every line, every 2 px.
    samples: Vec<(f64, f64)>,
    /// The markers and the labels placed so far.
    taken: Vec<LabelBox>,
}

impl Placer {
    fn new(area: Rect, lines: &[[(i32, i32); 2]], markers: Vec<LabelBox>, layout: Layout) -> Self {
        let samples = lines
            .iter()
            .flat_map(|[a, b]| {
                let (a, b) = ((f64::from(a.0), f64::from(a.1)), (f64::from(b.0), f64::from(b.1)));
                let n = ((b.0 - a.0).hypot(b.1 - a.1) / 2.0).ceil().max(1.0) as usize;
                (0..=n).map(move |k| {
                    let t = k as f64 / n as f64;
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                })
            })
            .collect();
        Placer { area, layout, samples, taken: markers }
    }

    /// The box of a label of `(w, h)` px beside the point `at`, `clearance` px from it, in the
    /// direction `preferred` [rad, screen] or the nearest one around it that is freer.
    fn place(&mut self, at: (i32, i32), preferred: f64, (w, h): (u32, u32), clearance: f64) -> LabelBox {
        let (hw, hh) = (0.5 * f64::from(w), 0.5 * f64::from(h));
        let mut best: Option<(f64, LabelBox)> = None;
        for ring in 0..3 {
            for k in 0..16 {
                let turn = f64::from((k + 1) / 2) * if k % 2 == 1 { 1.0 } else { -1.0 };
                let angle = preferred + turn * std::f64::consts::PI / 8.0;
                let (c, s) = (angle.cos(), angle.sin());
                let distance = clearance + c.abs() * hw + s.abs() * hh + self.layout.f(5.0) * f64::from(ring);
                let candidate = LabelBox { x: f64::from(at.0) + distance * c, y: f64::from(at.1) + distance * s, hw, hh };
                let cover: f64 = self.taken.iter().map(|b| candidate.overlap(b)).sum();
                let crossed = self.samples.iter().filter(|p| candidate.contains(**p)).count() as f64;
                let score = cover + 6.0 * crossed + 100.0 * candidate.outside(&self.area) + 3.0 * turn.abs() + 10.0 * f64::from(ring);
                if best.as_ref().is_none_or(|(b, _)| score < *b) {
                    best = Some((score, candidate));
                }
            }
        }
        let label = best.map_or(LabelBox::around(at, hw, hh), |(_, b)| b);
        self.taken.push(label);
        label
    }
}

fn mid(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])]
}

impl Drawing for Scene<'_> {
    fn size(&self) -> (u32, u32) {
        self.picture.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let l = self.layout;
        let font = l.font(Layout::TITLE_FONT, Pos::new(HPos::Center, VPos::Center));
        let (w, _) = root.dim_in_pixel();
        root.draw_text(&self.picture.title, &font, ((w / 2) as i32, (l.f(Layout::TITLE_HEIGHT) * 0.55).round() as i32))?;
        self.draw_legend(root)?;
        for (i, (panel, rects)) in self.picture.panels.iter().zip(&self.panels).enumerate() {
            self.draw_panel(root, panel, *rects, i == 0)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;
    /// The figure data of the three shoulder settings over −60…60° in 5° steps, as
    /// `driver-arm figures` collects them.
    fn figure_data() -> FigureData {
        crate::figures::collect(&Params::default(), &crate::figures::SweepRange { from: -60.0, to: 60.0, step: 5.0 }).unwrap()
    }

    use crate::figures::plotting::test_support::{clean, files_in};

    fn scratch(test: &str) -> PathBuf {
        crate::figures::plotting::test_support::scratch("arm3d", test)
    }

    fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    #[test]
    fn indices_match_the_topology() {
        assert_eq!(
            [arm::POINTS[HAND_R], arm::POINTS[HAND_L], arm::POINTS[ELBOW_R], arm::POINTS[ELBOW_L]],
            ["hand_r", "hand_l", "elbow_r", "elbow_l"]
        );
        assert_eq!([arm::BODIES[UPPER_ARM_R], arm::BODIES[UPPER_ARM_L]], ["upper_arm_r", "upper_arm_l"]);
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

    #[test]
    fn the_projection_keeps_lengths_in_the_screen_plane() {
        let view = View::default();
        let [r, u, t] = view.basis();
        for (a, b, expected) in [(&r, &r, 1.0), (&u, &u, 1.0), (&t, &t, 1.0), (&r, &u, 0.0), (&r, &t, 0.0), (&u, &t, 0.0)] {
            assert!((dot(a, b) - expected).abs() < 1e-15);
        }
        // Right-handed, z drawn up, x to the right, y to the left (seen from behind on the right).
        let cross = [r[1] * u[2] - r[2] * u[1], r[2] * u[0] - r[0] * u[2], r[0] * u[1] - r[1] * u[0]];
        assert!(distance(&cross, &t) < 1e-15);
        assert!(view.project(&[0.0, 0.0, 1.0])[1] > 0.0 && view.project(&[1.0, 0.0, 0.0])[0] > 0.0);
        assert!(view.project(&[0.0, 1.0, 0.0])[0] < 0.0);
        // A circle's projection: its largest screen radius is its radius (orthographic, one scale).
        let data = figure_data();
        let picture = arm_3d(&data).unwrap();
        let c = view.project(&picture.wheel_centre);
        let radius = picture.rim.iter().map(|p| {
            let s = view.project(p);
            (s[0] - c[0]).hypot(s[1] - c[1])
        });
        let largest = radius.fold(0.0, f64::max);
        assert!((largest - data.params.r_sw).abs() < 1e-4 * data.params.r_sw, "{largest}");
        // In pixels too: one scale for both directions, and every panel the same picture of N.
        let scene = Scene::new(&picture).unwrap();
        let rim_px = picture.rim.iter().map(|p| {
            let (x, y) = scene.pixel(&scene.panels[0].1, p);
            let (cx, cy) = scene.pixel(&scene.panels[0].1, &picture.wheel_centre);
            f64::from(x - cx).hypot(f64::from(y - cy))
        });
        assert!((rim_px.fold(0.0, f64::max) - scene.scale * data.params.r_sw).abs() <= 1.5);
        let offsets: Vec<(f64, f64)> = scene
            .panels
            .iter()
            .map(|(_, area)| {
                let (x, y) = scene.pixel(area, &[0.0; 3]);
                (f64::from(x) - area.x, f64::from(y) - area.y)
            })
            .collect();
        for o in &offsets {
            assert!((o.0 - offsets[0].0).abs() <= 1.0 && (o.1 - offsets[0].1).abs() <= 1.0, "{offsets:?}");
        }
    }

    #[test]
    fn the_panels_go_in_the_rows_that_draw_them_largest() {
        let rows = |size: (u32, u32), n: usize| {
            let (panels, scale) = grid(Layout::of(size), size, n, [0.7, 0.6]);
            assert!(scale > 0.0);
            let mut tops: Vec<i64> = panels.iter().map(|(outline, _)| outline.y.round() as i64).collect();
            tops.dedup();
            tops.len()
        };
        assert_eq!(rows(DEFAULT_SIZE, 5), 1);
        assert_eq!(rows((1000, 1000), 4), 2);
        // A short last row is centred.
        let size = (1000, 1000);
        let (panels, _) = grid(Layout::of(size), size, 3, [0.7, 0.6]);
        assert_eq!(panels.len(), 3);
        let (first, last) = (panels[0].0, panels[2].0);
        assert!(last.y > first.y && (last.x + 0.5 * last.w - 500.0).abs() < 1e-9, "{last:?}");
    }

    #[test]
    fn the_picture_is_drawn_in_every_panel() {
        let dir = scratch("drawn");
        let picture = arm_3d(&figure_data()).unwrap();
        let [png, svg] = draw(&dir, &picture).unwrap();
        assert_eq!((png.clone(), svg.clone()), (dir.join("arm_3d.png"), dir.join("arm_3d.svg")));
        assert_eq!(files_in(&dir), ["arm_3d.png", "arm_3d.svg"], "no partial file is left");

        let image = image::load_from_memory_with_format(&std::fs::read(&png).unwrap(), image::ImageFormat::Png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), DEFAULT_SIZE);
        let scene = Scene::new(&picture).unwrap();
        for ((_, area), panel) in scene.panels.iter().zip(&picture.panels) {
            let pixels = || {
                let (x0, x1) = (area.x.ceil() as u32, (area.x + area.w).floor() as u32);
                let (y0, y1) = (area.y.ceil() as u32, (area.y + area.h).floor() as u32);
                (x0..x1).flat_map(move |x| (y0..y1).map(move |y| (x, y))).map(|(x, y)| image.get_pixel(x, y).0)
            };
            let inked = pixels().filter(|p| *p != [255, 255, 255]).count();
            assert!(inked > 5000, "SWA {}: only {inked} pixels drawn", panel.swa_deg);
            for colour in [RIGHT_ARM, LEFT_ARM, GIRDLE, GRIP, RIM] {
                let n = pixels().filter(|p| *p == [colour.0, colour.1, colour.2]).count();
                assert!(n > 100, "SWA {}: only {n} pixels of {colour:?}", panel.swa_deg);
            }
        }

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
        let dir = scratch("empty");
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
        picture.panels[1].joints[B][2] = f64::NAN;
        assert!(draw(&dir, &picture).unwrap_err().to_string().contains("not finite"));
        picture = arm_3d(&data).unwrap();
        picture.size = (300, 200);
        assert!(draw(&dir, &picture).unwrap_err().to_string().contains("300 × 200 px"));
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }
}

//! Where everything goes: the sizes of text, lines and marks (scaled with the figure), the
//! grid of panels that draws the scene largest, and the one scale from metres to pixels that
//! every panel shares.

use plotters::prelude::*;
use plotters::style::text_anchor::Pos;

use super::scene::{AXIS_LENGTH, ArmPicture};
use super::{DEFAULT_SIZE, MIN_SIZE};
use crate::figures::engine::backend::{self, FAMILY};
use crate::figures::engine::format_tick;

/// The colours: one per arm, the girdle, the wheel, the grip points.
pub(super) const RIGHT_ARM: RGBColor = backend::PALETTE[0];
pub(super) const LEFT_ARM: RGBColor = backend::PALETTE[1];
pub(super) const GIRDLE: RGBColor = backend::PALETTE[4];
pub(super) const GRIP: RGBColor = backend::PALETTE[2];
pub(super) const RIM: RGBColor = RGBColor(105, 105, 105);
pub(super) const INK: RGBColor = RGBColor(25, 25, 25);
pub(super) const FRAME: RGBColor = RGBColor(215, 215, 215);

/// Sizes [px] at [`DEFAULT_SIZE`], scaled with the figure.
#[derive(Clone, Copy, Debug)]
pub(super) struct Layout {
    pub(super) scale: f64,
}

impl Layout {
    pub(super) const TITLE_FONT: f64 = 25.0;
    pub(super) const TITLE_HEIGHT: f64 = 46.0;
    pub(super) const LEGEND_FONT: f64 = 16.0;
    pub(super) const LEGEND_ROW: f64 = 28.0;
    pub(super) const PANEL_TITLE_FONT: f64 = 20.0;
    pub(super) const PANEL_TITLE_HEIGHT: f64 = 34.0;
    /// The posture's joint angles under each scene: three lines and a gap.
    pub(super) const TABLE_FONT: f64 = 15.0;
    pub(super) const TABLE_LINE: f64 = 21.0;
    pub(super) const TABLE_HEIGHT: f64 = 3.0 * Self::TABLE_LINE + 12.0;
    pub(super) const LABEL_FONT: f64 = 17.0;
    pub(super) const AXIS_FONT: f64 = 15.0;
    pub(super) const MARGIN: f64 = 10.0;
    /// Space kept free inside a panel around the scene, for the labels.
    pub(super) const PAD: f64 = 24.0;
    pub(super) const ARM_WIDTH: f64 = 4.0;
    pub(super) const RIM_WIDTH: f64 = 2.0;
    pub(super) const JOINT_RADIUS: f64 = 5.5;
    pub(super) const COM_SIZE: f64 = 4.5;
    pub(super) const GRIP_RADIUS: f64 = 10.0;
    pub(super) const ARROW_HEAD: f64 = 8.0;
    pub(super) const KEY_WIDTH: f64 = 30.0;
    pub(super) const KEY_GAP: f64 = 7.0;
    pub(super) const ENTRY_GAP: f64 = 26.0;

    pub(super) fn of((w, h): (u32, u32)) -> Self {
        Layout { scale: (f64::from(w) / f64::from(DEFAULT_SIZE.0)).min(f64::from(h) / f64::from(DEFAULT_SIZE.1)) }
    }

    pub(super) fn f(self, at_default: f64) -> f64 {
        at_default * self.scale
    }

    pub(super) fn px(self, at_default: f64) -> u32 {
        (at_default * self.scale).round().max(1.0) as u32
    }

    pub(super) fn font(self, at_default: f64, pos: Pos) -> TextStyle<'static> {
        TextStyle::from((FAMILY, at_default * self.scale).into_font()).color(&INK).pos(pos)
    }

    pub(super) fn line(self, colour: RGBColor, width: f64) -> ShapeStyle {
        colour.stroke_width(self.px(width))
    }
}

/// A rectangle of the figure [px]: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) w: f64,
    pub(super) h: f64,
}

/// The checked picture and where everything goes, shared by the PNG and the SVG.
pub(super) struct Canvas<'a> {
    pub(super) picture: &'a ArmPicture,
    pub(super) layout: Layout,
    /// The panels' outlines, and their drawing areas below the panel titles.
    pub(super) panels: Vec<(Rect, Rect)>,
    /// Pixels per metre, the same in both directions and every panel.
    scale: f64,
    /// The screen point [m] that goes to the centre of each drawing area.
    pub(super) centre: (f64, f64),
}

/// Where the legend and the panels start (below the title and the legend) at a layout [px].
pub(super) fn panels_top(layout: Layout) -> f64 {
    layout.f(Layout::TITLE_HEIGHT + Layout::LEGEND_ROW + Layout::MARGIN)
}

/// The panels of a figure of `size` px, in the rows and columns that draw a scene of `span` m
/// (width, height on the screen) largest, the last row centred; and that scale [px/m]. Each
/// panel is its outline and its drawing area below the panel title.
pub(super) fn grid(layout: Layout, (w, h): (u32, u32), n: usize, span: [f64; 2]) -> (Vec<(Rect, Rect)>, f64) {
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

impl<'a> Canvas<'a> {
    pub(super) fn new(picture: &'a ArmPicture) -> Result<Self, String> {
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
        Ok(Canvas { picture, layout, panels, scale, centre })
    }

    /// The pixel of the point `p` of N in the drawing area `area`.
    pub(super) fn pixel(&self, area: &Rect, p: &[f64; 3]) -> (i32, i32) {
        let s = self.picture.view.project(p);
        let x = area.x + 0.5 * area.w + self.scale * (s[0] - self.centre.0);
        let y = area.y + 0.5 * area.h - self.scale * (s[1] - self.centre.1);
        (x.round() as i32, y.round() as i32)
    }

    /// The depth of `p` towards the viewer [m].
    pub(super) fn depth(&self, p: &[f64; 3]) -> f64 {
        self.picture.view.project(p)[2]
    }
}

#[cfg(test)]
mod tests {
    use super::super::projection::View;
    use super::super::scene::arm_3d;
    use super::super::scene::tests::figure_data;
    use super::*;

    #[test]
    fn one_scale_maps_metres_to_pixels_in_both_directions_and_every_panel() {
        let view = View::default();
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
        let scene = Canvas::new(&picture).unwrap();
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
}

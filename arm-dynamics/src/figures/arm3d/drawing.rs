//! The drawing of the picture: per panel its frame and title, the segments and the rim far to
//! near, the wheel's centre and grip points, the joints and CoMs, the axes of N, the labels and
//! the joint angles; and the legend under the title.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::JOINT_NAMES;
use super::labels::{LabelBox, Placer, angle_lines};
use super::layout::{Canvas, FRAME, GIRDLE, GRIP, INK, LEFT_ARM, Layout, RIGHT_ARM, RIM, Rect};
use super::projection::mid;
use super::scene::{A, AXIS_LENGTH, ArmPanel, B, C, D, E, F};
use crate::figures::engine::backend::Drawing;
use crate::figures::engine::format_tick;

impl Drawing for Canvas<'_> {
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

impl Canvas<'_> {
    pub(super) fn draw_panel<DB: DrawingBackend>(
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
        let title = panel_title(panel);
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

    pub(super) fn draw_mark<DB: DrawingBackend>(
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
    pub(super) fn draw_angles<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        panel: &ArmPanel,
        outline: &Rect,
        area: &Rect,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let font = l.font(Layout::TABLE_FONT, Pos::new(HPos::Left, VPos::Center));
        let lines = angle_lines(panel);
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
        for ((column, colour), x) in lines.iter().zip([RIGHT_ARM, LEFT_ARM]).zip(left) {
            let font = font.color(&colour);
            for (line, text) in column.iter().enumerate() {
                let y = area.y + area.h + l.f(Layout::TABLE_LINE) * (line as f64 + 0.5);
                root.draw_text(text, &font, (x.round() as i32, y.round() as i32))?;
            }
        }
        Ok(())
    }

    /// The axes of N as arrows from the origin `o` to `tips` [px].
    pub(super) fn draw_axes<DB: DrawingBackend>(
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
    pub(super) fn draw_legend<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let font = l.font(Layout::LEGEND_FONT, Pos::new(HPos::Left, VPos::Center));
        let entries = LEGEND;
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
pub(super) struct Segment {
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
pub(super) enum Mark {
    Joint,
    Com,
    Grip,
}

/// A panel's title: its steering wheel angle ("SWA −60°").
pub(super) fn panel_title(panel: &ArmPanel) -> String {
    format!("SWA {}°", format_tick(panel.swa_deg))
}

/// The legend's entries: one per kind of thing drawn.
pub(super) const LEGEND: [(Key, &str); 7] = [
    (Key::Line(RIGHT_ARM), "right arm A–B–C"),
    (Key::Line(LEFT_ARM), "left arm F–E–D"),
    (Key::Line(GIRDLE), "shoulder girdle A–F"),
    (Key::Rim, "wheel rim and centre"),
    (Key::Mark(Mark::Grip), "grip points p_R(θ), p_L(θ)"),
    (Key::Mark(Mark::Joint), "joint"),
    (Key::Mark(Mark::Com), "segment CoM"),
];

/// A legend key.
#[derive(Clone, Copy, Debug)]
pub(super) enum Key {
    Line(RGBColor),
    Rim,
    Mark(Mark),
}

/// A line of `width` px from `a` to `b` with round ends, as a filled polygon: the same width at
/// every slope (plotters' bitmap strokes are thinner on a diagonal) and joints without gaps.
/// Lines under 3 px are plain strokes.
pub(super) fn thick_line<DB: DrawingBackend>(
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

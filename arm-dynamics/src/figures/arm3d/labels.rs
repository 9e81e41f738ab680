//! The labels of the picture: where a label goes so that it covers the least of the lines,
//! markers and other labels, the joint angles under each scene, and the legend's entries.

use super::layout::{Layout, Rect};
use super::scene::ArmPanel;
use crate::figures::sweep::{FREE_JOINTS, SYMBOLS};

/// The posture's joint angles under a scene [deg], as drawn: the right arm's free joints
/// (β1, β2, γ2) and the left arm's (β4, β3, γ3), one line each ("β1 = −17.1°"); α1, α4 are the
/// setting's, in the figure title.
pub fn angle_lines(panel: &ArmPanel) -> [[String; 3]; 2] {
    let line = |j: usize| format!("{} = {}°", SYMBOLS[j], format_angle(panel.q[j].to_degrees()));
    [std::array::from_fn(|i| line(FREE_JOINTS[i])), std::array::from_fn(|i| line(FREE_JOINTS[3 + i]))]
}

/// An angle [deg] to one decimal, with a true minus ("−48.2", "0.6").
pub(super) fn format_angle(deg: f64) -> String {
    let text = format!("{deg:.1}");
    if text == "-0.0" { "0.0".into() } else { text.replace('-', "−") }
}

/// A label's box [px]: its centre and half its width and height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LabelBox {
    x: f64,
    y: f64,
    hw: f64,
    hh: f64,
}

impl LabelBox {
    pub(super) fn around((x, y): (i32, i32), hw: f64, hh: f64) -> Self {
        LabelBox { x: f64::from(x), y: f64::from(y), hw, hh }
    }

    pub(super) fn centre(&self) -> (i32, i32) {
        (self.x.round() as i32, self.y.round() as i32)
    }

    /// The area [px²] this box shares with `other`.
    pub(super) fn overlap(&self, other: &LabelBox) -> f64 {
        let w = (self.hw + other.hw - (self.x - other.x).abs()).max(0.0);
        let h = (self.hh + other.hh - (self.y - other.y).abs()).max(0.0);
        w * h
    }

    pub(super) fn contains(&self, (x, y): (f64, f64)) -> bool {
        (x - self.x).abs() <= self.hw && (y - self.y).abs() <= self.hh
    }

    /// How far [px] the box reaches out of `area`.
    pub(super) fn outside(&self, area: &Rect) -> f64 {
        (area.x - (self.x - self.hw)).max(0.0)
            + ((self.x + self.hw) - (area.x + area.w)).max(0.0)
            + (area.y - (self.y - self.hh)).max(0.0)
            + ((self.y + self.hh) - (area.y + area.h)).max(0.0)
    }
}

/// Places labels in a drawing area where they cover the least of its lines, its markers and
/// the labels placed before.
pub(super) struct Placer {
    area: Rect,
    layout: Layout,
    /// Points along every line, every 2 px.
    samples: Vec<(f64, f64)>,
    /// The markers and the labels placed so far.
    taken: Vec<LabelBox>,
}

impl Placer {
    pub(super) fn new(area: Rect, lines: &[[(i32, i32); 2]], markers: Vec<LabelBox>, layout: Layout) -> Self {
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
    pub(super) fn place(&mut self, at: (i32, i32), preferred: f64, (w, h): (u32, u32), clearance: f64) -> LabelBox {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_have_one_decimal_and_a_true_minus() {
        assert_eq!([format_angle(-48.21), format_angle(0.6), format_angle(-0.04)], ["−48.2", "0.6", "0.0"]);
    }

    #[test]
    fn a_label_goes_where_it_covers_nothing() {
        let layout = Layout::of((1600, 600));
        let area = Rect { x: 0.0, y: 0.0, w: 400.0, h: 400.0 };
        // A line from the point to the right, and a marker above it: the label goes elsewhere.
        let marker = LabelBox::around((200, 170), 10.0, 10.0);
        let mut placer = Placer::new(area, &[[(200, 200), (390, 200)]], vec![marker], layout);
        let label = placer.place((200, 200), 0.0, (20, 14), 5.0);
        assert!(label.overlap(&marker) == 0.0 && !label.contains((220.0, 200.0)) && label.outside(&area) == 0.0, "{label:?}");
        // A second label avoids the first.
        let second = placer.place((200, 200), 0.0, (20, 14), 5.0);
        assert_eq!(second.overlap(&label), 0.0, "{second:?} {label:?}");
    }
}

//! The axes of a chart: how a panel's data become a range with round ticks, on a linear or a
//! logarithmic scale, and how a tick is labelled.
//!
//! One set of rules for every figure, so that the thesis's charts and the Bode plots read
//! alike: [`Scale`] says which rule an axis follows, [`Axis::of`] applies it to the data, and
//! [`Ticked`] hands the chosen ticks to plotters (whose own tick finder knows nothing of
//! degrees, decibels or decades).

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// How an axis is found from the data it shows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Scale {
    /// Linear, ticks at 1, 2 or 5 × 10^k: an x axis spans the data (widened by 2 % unless both
    /// ends fall on ticks, as −60°…60° does; at most 9 ticks), a y axis the data padded by 5 %
    /// (at most 7 ticks).
    #[default]
    Linear,
    /// Linear, rounded out to ticks at a multiple of one of `steps` × 10^k (the smallest giving
    /// at most 6 intervals), at least `min_span` wide: dB in 10s, degrees of phase in 45s.
    Steps {
        /// The step mantissas, ascending (`[15, 30, 45, 90, 180]` for degrees).
        steps: &'static [f64],
        /// The least span shown, so that a flat curve does not fill the panel with noise.
        min_span: f64,
    },
    /// A fixed range with ticks at the multiples of `step` in it (a coherence's 0…1).
    Fixed {
        /// The range's low end.
        lo: f64,
        /// The range's high end.
        hi: f64,
        /// The tick step.
        step: f64,
    },
    /// Logarithmic over the positive data: labels at 1, 2, 5 × 10^k (or finer or coarser, to
    /// get 3…9 of them), unlabelled grid lines at every n × 10^k. Points at or below zero are
    /// not drawn.
    Log,
}

impl Scale {
    /// Whether `v` can sit on this axis (finite, and positive on a log axis).
    pub fn accepts(self, v: f64) -> bool {
        v.is_finite() && (self != Scale::Log || v > 0.0)
    }
}

/// Which of a panel's axes: the rules of [`Scale::Linear`] differ between them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The horizontal axis.
    X,
    /// The vertical axis.
    Y,
}

/// A chart axis: its range, the values that get a tick label and a grid line, and the scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The range shown.
    pub range: Range<f64>,
    /// The values with a tick label and a grid line.
    pub ticks: Vec<f64>,
    /// Grid lines without a label (the 2…9 of each decade on a log axis).
    pub minor: Vec<f64>,
    /// The scale (linear or logarithmic) the axis maps with.
    pub log: bool,
    /// The step of the ticks, which fixes the decimals of every label (`None` on a log axis:
    /// each label has the digits it needs).
    pub step: Option<f64>,
}

impl Axis {
    /// The axis of `scale` over data spanning `(lo, hi)` (`None`: no data).
    pub fn of(scale: Scale, direction: Direction, data: Option<(f64, f64)>) -> Axis {
        match scale {
            Scale::Linear => {
                let (lo, hi) = widen(data.unwrap_or((0.0, 1.0)));
                match direction {
                    Direction::X => {
                        let step = tick_step(lo..hi, 9);
                        let on_tick = |v: f64| ((v / step).round() * step - v).abs() <= 1e-9 * step;
                        let pad = if on_tick(lo) && on_tick(hi) { 0.0 } else { 0.02 * (hi - lo) };
                        linear(lo - pad..hi + pad, 9)
                    }
                    Direction::Y => {
                        let pad = 0.05 * (hi - lo);
                        linear(lo - pad..hi + pad, 7)
                    }
                }
            }
            Scale::Steps { steps, min_span } => stepped(data.unwrap_or((-0.5 * min_span, 0.5 * min_span)), steps, min_span),
            Scale::Fixed { lo, hi, step } => {
                let (first, last) = tick_indices(&(lo..hi), step);
                Axis {
                    range: lo..hi,
                    ticks: (first..=last).map(|k| k as f64 * step).collect(),
                    minor: vec![],
                    log: false,
                    step: Some(step),
                }
            }
            Scale::Log => {
                let (lo, hi) = data.unwrap_or((1.0, 10.0));
                log(lo, hi)
            }
        }
    }

    /// The label of the tick at `v` ("−2.5", "0.0", "40" on a linear axis of step 0.5, 0.5 or
    /// 20; "0.5", "20" on a log axis).
    pub fn label(&self, v: f64) -> String {
        match self.step {
            Some(step) => tick_label(v, step),
            None => format_tick(v),
        }
    }

    /// The labels of the ticks, in order.
    pub fn labels(&self) -> Vec<String> {
        self.ticks.iter().map(|&v| self.label(v)).collect()
    }

    /// The axis as a logarithmic plotters coordinate with these ticks.
    pub fn log_coord(&self) -> Ticked<LogCoord<f64>> {
        Ticked { inner: self.range.clone().log_scale().into(), axis: self.clone() }
    }

    /// The axis as a linear plotters coordinate with these ticks.
    pub fn linear_coord(&self) -> Ticked<RangedCoordf64> {
        Ticked { inner: self.range.clone().into(), axis: self.clone() }
    }
}

/// A plotters coordinate with the ticks of an [`Axis`]. (plotters' own `WithKeyPoints` has no
/// label formatter over an `f64` range, so the mesh could not be drawn with it.)
pub struct Ticked<R> {
    inner: R,
    axis: Axis,
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticked<R> {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() { self.axis.minor.clone() } else { self.axis.ticks.clone() }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// The smallest and largest of `values`, `None` if there are none.
pub fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// `(lo, hi)` widened to a span of at least 10⁻³ of its magnitude (±1 around zero), so that a
/// constant gets an axis.
fn widen((lo, hi): (f64, f64)) -> (f64, f64) {
    let magnitude = lo.abs().max(hi.abs());
    let min_span = if magnitude < 1e-12 { 2.0 } else { 1e-3 * magnitude };
    if hi - lo >= min_span {
        (lo, hi)
    } else {
        let centre = 0.5 * (lo + hi);
        (centre - 0.5 * min_span, centre + 0.5 * min_span)
    }
}

/// A linear axis over `range` with ticks at the multiples of [`tick_step`].
fn linear(range: Range<f64>, max_ticks: usize) -> Axis {
    let step = tick_step(range.clone(), max_ticks);
    let (first, last) = tick_indices(&range, step);
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    Axis { range, ticks, minor: vec![], log: false, step: Some(step) }
}

/// The smallest 1, 2 or 5 × 10^k whose multiples within `range` are at most `max_ticks`.
fn tick_step(range: Range<f64>, max_ticks: usize) -> f64 {
    let span = range.end - range.start;
    let decade = 10f64.powf((span / max_ticks as f64).log10().floor());
    (0..3)
        .flat_map(|k| [1.0, 2.0, 5.0].map(|m| m * decade * 10f64.powi(k)))
        .find(|&step| {
            let (first, last) = tick_indices(&range, step);
            last - first < max_ticks as i64
        })
        .unwrap_or(span)
}

/// The first and last k with k · step within `range`.
fn tick_indices(range: &Range<f64>, step: f64) -> (i64, i64) {
    ((range.start / step - 1e-9).ceil() as i64, (range.end / step + 1e-9).floor() as i64)
}

/// [`Scale::Steps`]: around [lo, hi] (at least `min_span` wide), padded by 2 % and rounded out
/// to a multiple of the smallest step of `steps` × 10^k that gives at most 6 intervals.
fn stepped((lo, hi): (f64, f64), steps: &[f64], min_span: f64) -> Axis {
    const MAX_INTERVALS: f64 = 6.0;
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo).max(min_span) * 1.02;
    let span = 2.0 * half;
    let largest = steps.iter().fold(0.0f64, |a, &b| a.max(b));
    let decade = 10f64.powf((span / MAX_INTERVALS / largest).log10().floor());
    let step = (0..3)
        .flat_map(|k| steps.iter().map(move |s| s * decade * 10f64.powi(k)))
        .find(|&step| span / step <= MAX_INTERVALS)
        .unwrap_or(span / MAX_INTERVALS);
    let (lo, hi) = (((centre - half) / step).floor() * step, ((centre + half) / step).ceil() * step);
    let n = ((hi - lo) / step).round() as usize;
    Axis { range: lo..hi, ticks: (0..=n).map(|i| lo + i as f64 * step).collect(), minor: vec![], log: false, step: Some(step) }
}

/// [`Scale::Log`] over [lo, hi] (widened when it is a single value).
fn log(lo: f64, hi: f64) -> Axis {
    let (lo, hi) = if hi > lo * 1.01 { (lo, hi) } else { (lo / 1.5, hi * 1.5) };
    let decade_points = |mantissas: &[f64]| -> Vec<f64> {
        let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (k0..=k1)
            .flat_map(|k| mantissas.iter().map(move |m| m * 10f64.powi(k)))
            .filter(|&v| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9))
            .collect()
    };
    const ALL: [f64; 9] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    let choices: [&[f64]; 4] = [&[1.0], &[1.0, 2.0, 5.0], &[1.0, 2.0, 3.0, 5.0], &ALL];
    let ticks = choices.iter().map(|m| decade_points(m)).find(|t| (3..=9).contains(&t.len())).unwrap_or_else(|| decade_points(&ALL));
    Axis { range: lo..hi, ticks, minor: decade_points(&ALL), log: true, step: None }
}

/// A tick label with the decimals the step needs and a true minus ("−2.5", "0", "40").
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (0..=6).find(|&d| {
        let scaled = step * 10f64.powi(d);
        (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
    });
    let decimals = decimals.unwrap_or(6) as usize;
    let text = format!("{v:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_owned()
    } else {
        text.replace('-', "−")
    }
}

/// A number as short as it can be: as few digits as the value needs, with a true minus ("0.5",
/// "2", "−135", "0.25"), for titles and log-axis labels.
pub fn format_tick(v: f64) -> String {
    let v = if v.abs() < 1e-9 { 0.0 } else { v };
    let text = format!("{v:.3}");
    text.trim_end_matches('0').trim_end_matches('.').replace('-', "−")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x(lo: f64, hi: f64) -> Axis {
        Axis::of(Scale::Linear, Direction::X, Some((lo, hi)))
    }

    #[test]
    fn linear_axes_get_round_ticks() {
        let swa = x(-60.0, 60.0);
        assert_eq!((swa.range, swa.ticks, swa.step), (-60.0..60.0, vec![-60.0, -40.0, -20.0, 0.0, 20.0, 40.0, 60.0], Some(20.0)));
        // Not on ticks: widened by 2 % of the span.
        let r = x(0.0, 19.9).range;
        assert!((r.start + 0.398).abs() < 1e-12 && (r.end - 20.298).abs() < 1e-12, "{r:?}");
        assert_eq!(linear(-3.3..3.3, 7).ticks, [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(linear(-1.1..1.1, 7).ticks, [-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(linear(-8.4..22.0, 7).ticks, [-5.0, 0.0, 5.0, 10.0, 15.0, 20.0]);
        assert_eq!(linear(0.0011..0.0049, 7).step, Some(0.0005));
        // y: the data padded by 5 %; a constant widened first.
        let y = Axis::of(Scale::Linear, Direction::Y, Some((0.0, 10.0)));
        assert_eq!((y.range, y.ticks.len()), (-0.5..10.5, 6));
        assert_eq!(widen((38.0, 38.0)), (37.981, 38.019));
        assert_eq!(widen((0.0, 0.0)), (-1.0, 1.0));
        assert_eq!(Axis::of(Scale::Linear, Direction::Y, None).range, -0.05..1.05);
    }

    #[test]
    fn stepped_and_fixed_axes_round_out_to_their_steps() {
        const DEGREES: Scale = Scale::Steps { steps: &[15.0, 30.0, 45.0, 90.0, 180.0], min_span: 90.0 };
        const DB: Scale = Scale::Steps { steps: &[1.0, 2.0, 5.0], min_span: 10.0 };
        let phase = Axis::of(DEGREES, Direction::Y, Some((-88.0, 89.0)));
        assert_eq!((phase.range, phase.ticks), (-90.0..135.0, vec![-90.0, -45.0, 0.0, 45.0, 90.0, 135.0]));
        let gain = Axis::of(DB, Direction::Y, Some((-38.0, -6.0)));
        assert_eq!((gain.range, gain.ticks), (-40.0..0.0, vec![-40.0, -30.0, -20.0, -10.0, 0.0]));
        assert_eq!(Axis::of(DB, Direction::Y, Some((3.0, 3.0))).range, -4.0..10.0);
        assert_eq!(stepped((0.0, 0.03), &[1.0, 2.0, 5.0], 0.001).ticks.len(), 6);
        let coherence = Axis::of(Scale::Fixed { lo: 0.0, hi: 1.05, step: 0.2 }, Direction::Y, Some((0.3, 0.4)));
        assert_eq!(
            (coherence.range.clone(), coherence.labels()),
            (0.0..1.05, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"].map(String::from).to_vec())
        );
    }

    #[test]
    fn log_axes_label_decades_and_grid_every_unit() {
        let f = Axis::of(Scale::Log, Direction::X, Some((0.3, 20.0)));
        assert_eq!((f.ticks.as_slice(), f.log, f.step), ([0.5, 1.0, 2.0, 5.0, 10.0, 20.0].as_slice(), true, None));
        assert!(f.minor.len() == 18 && f.minor[1..3] == [0.4, 0.5] && (f.minor[0] - 0.3).abs() < 1e-15, "{:?}", f.minor);
        assert_eq!(f.labels(), ["0.5", "1", "2", "5", "10", "20"]);
        assert_eq!(log(0.1, 1000.0).ticks, [0.1, 1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log(2.0, 4.0).ticks, [2.0, 3.0, 4.0]);
        assert_eq!(log(5.0, 5.0).range, 5.0 / 1.5..7.5);
        assert!(Scale::Log.accepts(0.1) && !Scale::Log.accepts(0.0) && Scale::Linear.accepts(-1.0) && !Scale::Linear.accepts(f64::NAN));
    }

    #[test]
    fn labels_are_short_with_a_true_minus() {
        assert_eq!(
            [tick_label(-2.5, 0.5), tick_label(0.0, 0.5), tick_label(-1e-17, 0.5), tick_label(40.0, 20.0), tick_label(0.0015, 0.0005)],
            ["−2.5", "0.0", "0.0", "40", "0.0015"]
        );
        assert_eq!([format_tick(0.5), format_tick(20.0), format_tick(-135.0), format_tick(1e-17)], ["0.5", "20", "−135", "0"]);
        assert_eq!(min_max([3.0, -1.0, 2.0].into_iter()), Some((-1.0, 3.0)));
        assert_eq!(min_max(std::iter::empty()), None);
    }
}

//! The Bode plot of the arm admittance, as PNG and SVG (spec §7; thesis figure 15 and appendix B-13…B-20).
//!
//! An engineer who tunes steering feel reads the identification off this figure: where the
//! measured admittance H_adm = ω̂/T̂ of the arm on the wheel has its resonance, how well the
//! inertia–spring–damper model fits it, and over which band the estimate can be trusted. So it
//! draws, for one or more frequency responses (one [`BodeSeries`] each, one colour each), three
//! stacked panels over a shared logarithmic frequency axis:
//!
//! 1. the gain |H_adm| in dB re 1 rad/(N·m·s),
//! 2. the phase in degrees,
//! 3. the coherence γ² (0…1) that says where the H1 estimate is reliable,
//!
//! with the measurement as a solid line, the fitted model as a dashed line in a darker shade of
//! the same colour, the band the fit used shaded light grey with its edges in the series'
//! colour, and a legend under the title ("<label> measured", "<label> fit", "fit band …").
//!
//! Everything is pure Rust: the text is drawn with the DejaVu Sans embedded in the crate
//! ([`register_font`]), so no system font or library is needed. The files are written under a
//! temporary name and renamed only when both are complete, so a failed plot never leaves a
//! file that looks finished.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::BodeSeries;
use crate::figures::plotting::{Axis, Drawing, FAMILY, PALETTE, Ticked, format_tick, write_png_svg};
pub use crate::figures::plotting::{PlotError, register_font};

/// The figure size [px] that [`bode`] draws; the text, margins and lines are sized for it and
/// scale with [`bode_sized`]'s size.
pub const DEFAULT_SIZE: (u32, u32) = (1000, 900);

/// The smallest figure [`bode_sized`] accepts [px]: below it the labels no longer fit.
pub const MIN_SIZE: (u32, u32) = (500, 450);

/// The share of the figure below the legend that each panel gets: gain, phase, coherence.
const PANEL_SHARES: [f64; 3] = [0.38, 0.35, 0.27];

/// The shade of a fitted band (light, so that coinciding bands of several series stay readable;
/// each series marks its band's edges with thin lines of its colour).
const BAND_SHADE: RGBAColor = RGBAColor(0, 0, 0, 0.05);

/// Draws `series` (one or more FRFs, see `super::BodeSeries`) into `<stem>.png` and `<stem>.svg`
/// and returns the two paths. `title` is the figure's title.
///
/// The figure is [`DEFAULT_SIZE`]; [`bode_sized`] draws another size.
pub fn bode(stem: &Path, title: &str, series: &[BodeSeries]) -> Result<[PathBuf; 2], PlotError> {
    bode_sized(stem, title, series, DEFAULT_SIZE)
}

/// [`bode`] at a figure size of `(width, height)` px (at least [`MIN_SIZE`]).
///
/// The SVG is written through `<stem>.svg.partial`; the PNG through `<stem>.partial.png`
/// (plotters' encoder picks the format from the extension, so that name has to end in `.png`).
/// Each is renamed to its final name once both are drawn, and removed on error.
pub fn bode_sized(stem: &Path, title: &str, series: &[BodeSeries], size: (u32, u32)) -> Result<[PathBuf; 2], PlotError> {
    let figure = Figure::new(title, series, size).map_err(|reason| PlotError::data(stem, reason))?;
    write_png_svg(stem, &figure)
}

/// Sizes [px] at [`DEFAULT_SIZE`], scaled with the figure.
#[derive(Clone, Copy, Debug)]
struct Layout {
    scale: f64,
}

impl Layout {
    const TITLE_FONT: f64 = 26.0;
    const DESC_FONT: f64 = 17.0;
    const TICK_FONT: f64 = 15.0;
    const LEGEND_FONT: f64 = 16.0;
    /// Space left of and below each panel's plot for the tick labels and the axis description;
    /// the same for every panel, so that the frequency axes line up.
    const Y_LABEL_AREA: f64 = 92.0;
    const X_LABEL_AREA: f64 = 46.0;
    const MARGIN_LEFT: f64 = 10.0;
    const MARGIN_RIGHT: f64 = 30.0;
    const MARGIN_TOP: f64 = 8.0;
    const LINE_WIDTH: f64 = 2.0;
    /// The fitted model's dash and gap.
    const DASH: (f64, f64) = (9.0, 5.0);
    /// A legend key's width, the gap to its text, the gap between entries.
    const KEY_WIDTH: f64 = 36.0;
    const KEY_GAP: f64 = 8.0;
    const ENTRY_GAP: f64 = 28.0;

    fn of((w, h): (u32, u32)) -> Self {
        Layout { scale: (f64::from(w) / f64::from(DEFAULT_SIZE.0)).min(f64::from(h) / f64::from(DEFAULT_SIZE.1)) }
    }

    fn px(self, at_default: f64) -> u32 {
        (at_default * self.scale).round().max(1.0) as u32
    }

    fn font(self, at_default: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, at_default * self.scale).into_font())
    }

    fn line(self, colour: RGBColor) -> ShapeStyle {
        colour.stroke_width(self.px(Self::LINE_WIDTH))
    }

    /// The fitted model's line: the series' colour, darkened so that the dashes stand out on
    /// the measured line they follow.
    fn fit_line(self, colour: RGBColor) -> ShapeStyle {
        self.line(fit_colour(colour))
    }

    /// The thin line at either edge of a series' fitted band.
    fn band_edge(self, colour: RGBColor) -> ShapeStyle {
        colour.mix(0.7).stroke_width(self.px(1.0))
    }
}

/// The quantity a panel shows.
#[derive(Clone, Copy, Debug)]
enum Quantity {
    Gain,
    Phase,
    Coherence,
}

impl Quantity {
    const ALL: [Quantity; 3] = [Quantity::Gain, Quantity::Phase, Quantity::Coherence];

    /// The axis description, with the unit.
    fn desc(self) -> &'static str {
        match self {
            Quantity::Gain => "|H_adm| [dB re 1 rad/(N·m·s)]",
            Quantity::Phase => "Phase of H_adm [°]",
            Quantity::Coherence => "Coherence γ² [–]",
        }
    }

    /// The measured values of `s` and the model's, if any.
    fn of(self, s: &BodeSeries) -> (&[f64], Option<&[f64]>) {
        match self {
            Quantity::Gain => (&s.gain_db, s.model_gain_db.as_deref()),
            Quantity::Phase => (&s.phase_deg, s.model_phase_deg.as_deref()),
            Quantity::Coherence => (&s.coherence, None),
        }
    }
}

/// The checked data, the axes and the sizes, shared by the PNG and the SVG.
struct Figure<'a> {
    title: &'a str,
    series: &'a [BodeSeries],
    size: (u32, u32),
    layout: Layout,
    freq: Axis,
    /// The y axes of gain, phase and coherence.
    y: [Axis; 3],
    /// The union of the series' fitted bands within the frequency axis, shaded once (so that
    /// coinciding bands do not darken each other).
    bands: Vec<(f64, f64)>,
}

impl<'a> Figure<'a> {
    /// Checks the data and the size, and finds the axes.
    fn new(title: &'a str, series: &'a [BodeSeries], size: (u32, u32)) -> Result<Self, String> {
        if size.0 < MIN_SIZE.0 || size.1 < MIN_SIZE.1 {
            let (w, h) = MIN_SIZE;
            return Err(format!("a figure of {} × {} px is smaller than the {w} × {h} px its labels need", size.0, size.1));
        }
        if series.is_empty() {
            return Err("there is no series to plot".into());
        }
        series.iter().try_for_each(check_series)?;
        let (f_lo, f_hi) = min_max(series.iter().flat_map(usable_freqs)).ok_or("there is no finite point to plot")?;
        let values = |q: Quantity| {
            min_max(series.iter().flat_map(move |s| {
                let (measured, model) = q.of(s);
                finite_values(s, measured).chain(model.into_iter().flat_map(|m| finite_values(s, m)))
            }))
        };
        let gain = linear_axis(values(Quantity::Gain).unwrap_or((-20.0, 0.0)), &[1.0, 2.0, 5.0], 10.0);
        let phase = linear_axis(values(Quantity::Phase).unwrap_or((-90.0, 90.0)), &[15.0, 30.0, 45.0, 90.0, 180.0], 90.0);
        let coherence = Axis { range: 0.0..1.05, ticks: vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0], minor: vec![] };
        let freq = log_axis(f_lo, f_hi);
        let bands = band_union(series, &freq.range);
        Ok(Figure { title, series, size, layout: Layout::of(size), freq, y: [gain, phase, coherence], bands })
    }
}

impl Drawing for Figure<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Draws title, legend and the three panels onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let title_h = self.layout.px(Layout::TITLE_FONT * 2.0);
        let (title, body) = root.split_vertically(title_h);
        let (w, _) = title.dim_in_pixel();
        let font = self.layout.font(Layout::TITLE_FONT).pos(Pos::new(HPos::Center, VPos::Center));
        title.draw_text(self.title, &font, (w as i32 / 2, title_h as i32 * 11 / 20))?;
        let legend = Legend::new(&body, self.series, self.layout)?;
        let (legend_area, panels) = body.split_vertically(legend.height());
        legend.draw(&legend_area)?;
        let (_, h) = panels.dim_in_pixel();
        let (gain, rest) = panels.split_vertically((f64::from(h) * PANEL_SHARES[0]).round() as u32);
        let (phase, coherence) = rest.split_vertically((f64::from(h) * PANEL_SHARES[1]).round() as u32);
        let areas = [gain, phase, coherence];
        for ((area, y), quantity) in areas.iter().zip(&self.y).zip(Quantity::ALL) {
            self.draw_panel(area, y, quantity)?;
        }
        Ok(())
    }
}

impl Figure<'_> {
    /// One panel: the grid, the fitted bands, then every series' curves of one quantity.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y: &Axis,
        quantity: Quantity,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let mut chart = ChartBuilder::on(area)
            .margin_top(l.px(Layout::MARGIN_TOP))
            .margin_left(l.px(Layout::MARGIN_LEFT))
            .margin_right(l.px(Layout::MARGIN_RIGHT))
            .x_label_area_size(l.px(Layout::X_LABEL_AREA))
            .y_label_area_size(l.px(Layout::Y_LABEL_AREA))
            .build_cartesian_2d(self.freq.log(), y.linear())?;
        chart
            .configure_mesh()
            .x_desc("Frequency [Hz]")
            .y_desc(quantity.desc())
            .x_label_formatter(&|v| format_tick(*v))
            .y_label_formatter(&|v| format_tick(*v))
            .label_style(l.font(Layout::TICK_FONT))
            .axis_desc_style(l.font(Layout::DESC_FONT))
            .bold_line_style(BLACK.mix(0.18))
            .light_line_style(BLACK.mix(0.07))
            .draw()?;
        self.draw_bands(&mut chart, &y.range)?;
        self.draw_curves(&mut chart, quantity)
    }

    /// The fitted bands: their union shaded, each series' band edges in its colour.
    fn draw_bands<DB: DrawingBackend>(&self, chart: &mut Chart<DB>, y: &Range<f64>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (y0, y1) = (y.start, y.end);
        for &(a, b) in &self.bands {
            chart.draw_series([Rectangle::new([(a, y0), (b, y1)], BAND_SHADE.filled())])?;
        }
        for (s, colour) in self.series.iter().zip(colours()) {
            for edge in s.band.iter().flat_map(|&(a, b)| [a, b]).filter(|f| self.freq.range.contains(f)) {
                chart.draw_series([PathElement::new(vec![(edge, y0), (edge, y1)], self.layout.band_edge(colour))])?;
            }
        }
        Ok(())
    }

    /// Every series' measured curve, solid, then the fits, dashed, on top of all of them.
    fn draw_curves<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<DB>,
        quantity: Quantity,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        for (s, colour) in self.series.iter().zip(colours()) {
            for run in runs(&s.freq, quantity.of(s).0) {
                chart.draw_series(LineSeries::new(run, l.line(colour)))?;
            }
        }
        let (dash, gap) = (l.px(Layout::DASH.0), l.px(Layout::DASH.1));
        for (s, colour) in self.series.iter().zip(colours()) {
            for run in quantity.of(s).1.map(|m| runs(&s.freq, m)).unwrap_or_default() {
                chart.draw_series(DashedLineSeries::new(run, dash, gap, l.fit_line(colour)))?;
            }
        }
        Ok(())
    }
}

/// A panel's chart: logarithmic frequency, linear value.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked<LogCoord<f64>>, Ticked<RangedCoordf64>>>;

/// The colour of a series' fit: its own, 35 % towards black.
fn fit_colour(RGBColor(r, g, b): RGBColor) -> RGBColor {
    let darken = |c: u8| (f64::from(c) * 0.65).round() as u8;
    RGBColor(darken(r), darken(g), darken(b))
}

/// One colour per series, in order.
fn colours() -> impl Iterator<Item = RGBColor> {
    PALETTE.iter().copied().cycle()
}

/// One value per frequency in every vector, and at least one point to draw.
fn check_series(s: &BodeSeries) -> Result<(), String> {
    let expected = s.freq.len();
    let fields = [
        ("gain_db", Some(&s.gain_db)),
        ("phase_deg", Some(&s.phase_deg)),
        ("coherence", Some(&s.coherence)),
        ("model_gain_db", s.model_gain_db.as_ref()),
        ("model_phase_deg", s.model_phase_deg.as_ref()),
    ];
    for (field, values) in fields {
        if let Some(values) = values.filter(|v| v.len() != expected) {
            return Err(format!("series `{}` has {} values of {field} for {expected} frequencies", s.label, values.len()));
        }
    }
    if usable_freqs(s).next().is_none() {
        return Err(format!("series `{}` has no finite point (a frequency > 0 with a finite gain, phase or coherence)", s.label));
    }
    Ok(())
}

/// The bands of `series` clipped to `range`, overlapping ones merged, in order.
fn band_union(series: &[BodeSeries], range: &Range<f64>) -> Vec<(f64, f64)> {
    let mut bands: Vec<(f64, f64)> = series
        .iter()
        .filter_map(|s| s.band.filter(|(a, b)| a.is_finite() && b.is_finite()))
        .map(|(a, b)| (a.max(range.start), b.min(range.end)))
        .filter(|(a, b)| a < b)
        .collect();
    bands.sort_by(|p, q| p.0.total_cmp(&q.0));
    let mut union: Vec<(f64, f64)> = Vec::with_capacity(bands.len());
    for (a, b) in bands {
        match union.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => union.push((a, b)),
        }
    }
    union
}

/// Whether frequency `f` can sit on the log axis.
fn usable(f: f64) -> bool {
    f.is_finite() && f > 0.0
}

/// The frequencies of `s` with something to draw: > 0, with a finite measured gain, phase or coherence.
fn usable_freqs(s: &BodeSeries) -> impl Iterator<Item = f64> + '_ {
    (0..s.freq.len())
        .filter(|&i| usable(s.freq[i]) && [&s.gain_db, &s.phase_deg, &s.coherence].iter().any(|v| v[i].is_finite()))
        .map(|i| s.freq[i])
}

/// The finite values of `values` at usable frequencies.
fn finite_values<'s>(s: &'s BodeSeries, values: &'s [f64]) -> impl Iterator<Item = f64> + 's {
    s.freq.iter().zip(values).filter(|&(&f, v)| usable(f) && v.is_finite()).map(|(_, &v)| v)
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// The runs of consecutive drawable points (frequency > 0, value finite): a line breaks where data is missing.
fn runs(freq: &[f64], values: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![];
    let mut run = vec![];
    for (&f, &v) in freq.iter().zip(values) {
        if usable(f) && v.is_finite() {
            run.push((f, v));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The frequency axis over [lo, hi] (widened when it is a single frequency): labels at
/// 1, 2, 5 × 10^k (or finer or coarser, to get 3…9 of them), grid lines at every n × 10^k.
fn log_axis(lo: f64, hi: f64) -> Axis {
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
    Axis { range: lo..hi, ticks, minor: decade_points(&ALL) }
}

/// A linear axis around [lo, hi] (at least `min_span` wide), padded by 2 % and rounded out to a
/// multiple of the smallest step of `steps` × 10^k that gives at most 6 intervals.
fn linear_axis((lo, hi): (f64, f64), steps: &[f64], min_span: f64) -> Axis {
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
    Axis { range: lo..hi, ticks: (0..=n).map(|i| lo + i as f64 * step).collect(), minor: vec![] }
}

/// `v` to two significant digits, for the band in the legend ("0.49", "7.8", "12").
fn format_2sig(v: f64) -> String {
    let digits = (1 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

/// A legend entry's kind, which is also its column within a series' cell.
#[derive(Clone, Copy, Debug)]
enum Key {
    Measured = 0,
    Fit = 1,
    Band = 2,
}

/// The legend entries of one series: measured, and the fit and its band when there are.
fn legend_entries(s: &BodeSeries) -> Vec<(Key, String)> {
    let mut entries = vec![(Key::Measured, format!("{} measured", s.label))];
    if s.model_gain_db.is_some() || s.model_phase_deg.is_some() {
        entries.push((Key::Fit, format!("{} fit", s.label)));
    }
    if let Some((a, b)) = s.band.filter(|(a, b)| a.is_finite() && b.is_finite()) {
        entries.push((Key::Band, format!("fit band {}–{} Hz", format_2sig(a), format_2sig(b))));
    }
    entries
}

/// The legend under the title: per series a cell of entries (measured, fit, fit band), the
/// cells in as many columns as fit the width, each kind of entry at the same place in every cell.
struct Legend {
    layout: Layout,
    font: TextStyle<'static>,
    /// Per series: its entries and its colour.
    cells: Vec<(Vec<(Key, String)>, RGBColor)>,
    /// Where each kind of entry starts within a cell [px].
    offsets: [i32; 3],
    /// A cell's width, the gap between cells, the x of the first [px].
    cell: i32,
    cell_gap: i32,
    left: i32,
    columns: usize,
}

impl Legend {
    /// Measures the entries and lays the cells out over the width of `area`.
    fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        series: &[BodeSeries],
        layout: Layout,
    ) -> Result<Self, DrawingAreaErrorKind<DB::ErrorType>> {
        let font = layout.font(Layout::LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
        let cells: Vec<_> = series.iter().map(legend_entries).zip(colours()).collect();
        let key = layout.px(Layout::KEY_WIDTH + Layout::KEY_GAP) as i32;
        let gap = layout.px(Layout::ENTRY_GAP) as i32;
        let mut widths = [0i32; 3];
        for (key_kind, text) in cells.iter().flat_map(|(entries, _)| entries) {
            let (w, _) = area.estimate_text_size(text, &font)?;
            widths[*key_kind as usize] = widths[*key_kind as usize].max(key + w as i32);
        }
        let mut offsets = [0i32; 3];
        let mut x = 0;
        for (offset, width) in offsets.iter_mut().zip(widths) {
            *offset = x;
            x += if width > 0 { width + gap } else { 0 };
        }
        let cell = x - gap;
        let cell_gap = 2 * gap;
        let width = area.dim_in_pixel().0 as i32;
        let columns = ((width - 2 * gap + cell_gap) / (cell + cell_gap)).clamp(1, cells.len() as i32);
        let total = columns * cell + (columns - 1) * cell_gap;
        let left = ((width - total) / 2).max(gap / 2);
        Ok(Legend { layout, font, cells, offsets, cell, cell_gap, left, columns: columns as usize })
    }

    fn row_height(&self) -> u32 {
        self.layout.px(Layout::LEGEND_FONT * 1.5)
    }

    /// The height of the strip: the rows and half a row of space below.
    fn height(&self) -> u32 {
        let rows = self.cells.len().div_ceil(self.columns) as u32;
        self.row_height() * rows + self.row_height() / 2
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let row_h = self.row_height() as i32;
        let (key_w, key_gap) = (self.layout.px(Layout::KEY_WIDTH) as i32, self.layout.px(Layout::KEY_GAP) as i32);
        for (i, (entries, colour)) in self.cells.iter().enumerate() {
            let (row, column) = ((i / self.columns) as i32, (i % self.columns) as i32);
            let y = row_h / 2 + row * row_h;
            let cell_x = self.left + column * (self.cell + self.cell_gap);
            for (key, text) in entries {
                let x = cell_x + self.offsets[*key as usize];
                self.draw_key(area, *key, *colour, (x, y), key_w)?;
                area.draw_text(text, &self.font, (x + key_w + key_gap, y))?;
            }
        }
        Ok(())
    }

    /// A legend key of width `w` whose left end is at `(x, y)`.
    fn draw_key<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        key: Key,
        colour: RGBColor,
        (x, y): (i32, i32),
        w: i32,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        match key {
            Key::Measured => area.draw(&PathElement::new(vec![(x, y), (x + w, y)], l.line(colour))),
            Key::Fit => {
                let (dash, gap) = (l.px(Layout::DASH.0), l.px(Layout::DASH.1));
                area.draw(&DashedPathElement::new(vec![(x, y), (x + w, y)], dash, gap, l.fit_line(colour)))
            }
            Key::Band => {
                let half = l.px(7.0) as i32;
                area.draw(&Rectangle::new([(x, y - half), (x + w, y + half)], BAND_SHADE.filled()))?;
                for edge in [x, x + w] {
                    area.draw(&PathElement::new(vec![(edge, y - half), (edge, y + half)], l.band_edge(colour)))?;
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::figures::plotting::test_support::{clean, files_in};

    fn scratch(test: &str) -> PathBuf {
        crate::figures::plotting::test_support::scratch("plot", test)
    }

    /// H_adm(jω) = jω / (c − J ω² + j b ω): gain [dB] and phase [deg] at `f` [Hz].
    fn admittance(j: f64, b: f64, c: f64, f: f64) -> (f64, f64) {
        let w = std::f64::consts::TAU * f;
        let (re, im) = (c - j * w * w, b * w);
        (20.0 * (w / re.hypot(im)).log10(), 90.0 - im.atan2(re).to_degrees())
    }

    /// A deterministic noise in [−1, 1] (splitmix64 of `i` and `seed`).
    fn noise(i: usize, seed: usize) -> f64 {
        let mut z = (i as u64 ^ (seed as u64) << 32).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64 * 2.0 - 1.0
    }

    /// The inertia–spring–damper over 0.3…20 Hz, "measured" with a little noise, fitted exactly.
    fn sample(label: &str, (j, b, c): (f64, f64, f64), seed: usize) -> BodeSeries {
        let n = 200;
        let freq: Vec<f64> = (0..n).map(|i| 0.3 * (20.0f64 / 0.3).powf(i as f64 / (n - 1) as f64)).collect();
        let model: Vec<(f64, f64)> = freq.iter().map(|&f| admittance(j, b, c, f)).collect();
        let coherence = freq
            .iter()
            .enumerate()
            .map(|(i, &f)| (0.97 - 0.45 * (-f / 0.35).exp() - 0.3 * (f / 20.0).powi(2) + 0.02 * noise(i, seed + 2)).clamp(0.0, 1.0))
            .collect();
        BodeSeries {
            label: label.into(),
            gain_db: model.iter().enumerate().map(|(i, m)| m.0 + 0.6 * noise(i, seed)).collect(),
            phase_deg: model.iter().enumerate().map(|(i, m)| m.1 + 3.0 * noise(i, seed + 1)).collect(),
            coherence,
            model_gain_db: Some(model.iter().map(|m| m.0).collect()),
            model_phase_deg: Some(model.iter().map(|m| m.1).collect()),
            band: Some((0.5, 8.0)),
            freq,
        }
    }

    fn two_settings() -> Vec<BodeSeries> {
        vec![sample("SWA 0°", (0.106, 0.35, 7.3), 1), sample("SWA 45°", (0.10, 0.59, 11.4), 7)]
    }

    /// The opaque polylines of an SVG (the curves and legend keys; the band edges are translucent)
    /// as (stroke colour, number of points).
    fn polylines(svg: &str) -> Vec<(String, usize)> {
        let attribute = |tag: &str, name: &str| -> String {
            let start = tag.find(&format!(" {name}=\"")).map(|i| i + name.len() + 3);
            start.and_then(|s| tag[s..].find('"').map(|e| tag[s..s + e].to_owned())).unwrap_or_default()
        };
        svg.split("<polyline")
            .skip(1)
            .map(|tag| &tag[..tag.find("/>").unwrap_or(tag.len())])
            .filter(|tag| attribute(tag, "opacity") == "1")
            .map(|tag| (attribute(tag, "stroke"), attribute(tag, "points").split_whitespace().count()))
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Width and height from the IHDR chunk, read by hand; `None` unless the file starts as a PNG.
    fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        (bytes.len() > 24 && bytes.starts_with(b"\x89PNG\r\n\x1a\n") && &bytes[12..16] == b"IHDR").then(|| (be(16), be(20)))
    }

    #[test]
    fn two_series_with_fits_write_a_png_and_an_svg() {
        let dir = scratch("two-series");
        let title = "Arm admittance H_adm at two wheel angles";
        let series = two_settings();
        let [png, svg] = bode(&dir.join("bode"), title, &series).unwrap();
        assert_eq!((png.clone(), svg.clone()), (dir.join("bode.png"), dir.join("bode.svg")));
        assert_eq!(files_in(&dir), ["bode.png", "bode.svg"], "no partial file is left");

        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(png_size(&bytes), Some(DEFAULT_SIZE));
        let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), DEFAULT_SIZE);
        let inked = image.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(inked > image.len() / 3 / 50, "only {inked} pixels are not white");
        for (s, colour) in series.iter().zip(colours()) {
            let n = image.pixels().filter(|p| p.0 == [colour.0, colour.1, colour.2]).count();
            assert!(n > 2000, "{}: only {n} pixels of its colour", s.label);
        }

        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains(title));
        let lines = polylines(&text);
        let of_colour = |c: RGBColor| -> Vec<usize> { lines.iter().filter(|(stroke, _)| *stroke == hex(c)).map(|&(_, n)| n).collect() };
        for (s, colour) in series.iter().zip(colours()) {
            // The measured gain, phase and coherence: one polyline each, through every point; and the legend key.
            assert_eq!(of_colour(colour).iter().filter(|&&n| n == s.freq.len()).count(), 3, "{}", s.label);
            assert_eq!(of_colour(colour).len(), 4, "{}", s.label);
            // The fitted gain and phase, dashed in the darker shade: many short polylines.
            assert!(of_colour(fit_colour(colour)).len() > 20, "{}", s.label);
        }
        for label in ["SWA 0° measured", "SWA 0° fit", "SWA 45° measured", "SWA 45° fit", "fit band 0.50–8.0 Hz", "Frequency [Hz]"] {
            assert!(text.contains(label), "the SVG lacks {label:?}");
        }
        clean(&dir);
    }

    #[test]
    fn an_empty_series_list_is_an_error_and_leaves_no_file() {
        let dir = scratch("empty");
        let err = bode(&dir.join("bode"), "nothing", &[]).unwrap_err();
        assert!(matches!(err, PlotError::Data { .. }), "{err}");
        assert!(err.to_string().contains("bode.png") && err.to_string().contains("no series"), "{err}");
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn a_series_without_a_finite_point_is_an_error_and_leaves_no_file() {
        let dir = scratch("no-finite");
        let mut broken = sample("broken", (0.106, 0.35, 7.3), 3);
        broken.freq.iter_mut().for_each(|f| *f = -f.abs());
        let err = bode(&dir.join("bode"), "broken", &[two_settings().remove(0), broken]).unwrap_err();
        assert!(err.to_string().contains("`broken` has no finite point"), "{err}");
        let mut empty = sample("empty", (0.106, 0.35, 7.3), 3);
        for v in [&mut empty.gain_db, &mut empty.phase_deg, &mut empty.coherence] {
            v.iter_mut().for_each(|x| *x = f64::NAN);
        }
        assert!(bode(&dir.join("bode"), "empty", &[empty]).is_err());
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn non_finite_points_are_skipped_and_break_the_line() {
        let dir = scratch("gaps");
        let mut s = sample("gappy", (0.106, 0.35, 7.3), 5);
        s.freq[0] = 0.0; // a DC bin
        s.gain_db[0] = f64::NEG_INFINITY;
        s.gain_db[100] = f64::NAN;
        s.model_gain_db = None;
        s.model_phase_deg = None;
        s.band = None;
        let [_, svg] = bode(&dir.join("bode"), "gaps", &[s.clone()]).unwrap();
        let text = std::fs::read_to_string(svg).unwrap();
        let mut mine: Vec<usize> = polylines(&text).into_iter().filter(|(stroke, _)| *stroke == hex(PALETTE[0])).map(|(_, n)| n).collect();
        mine.sort();
        // The legend key; the gain in two runs around the gap; phase and coherence without the DC bin.
        assert_eq!(mine, [2, 99, 99, 199, 199]);
        assert!(!text.contains("fit band") && !text.contains("gappy fit"));
        clean(&dir);
    }

    #[test]
    fn vectors_of_different_lengths_are_an_error() {
        let dir = scratch("lengths");
        let mut s = sample("short", (0.106, 0.35, 7.3), 5);
        s.model_phase_deg.as_mut().unwrap().pop();
        let err = bode(&dir.join("bode"), "lengths", &[s]).unwrap_err();
        assert!(err.to_string().contains("`short` has 199 values of model_phase_deg for 200 frequencies"), "{err}");
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn a_missing_folder_is_an_error_naming_the_file() {
        let dir = scratch("missing");
        let stem = dir.join("no-such-folder").join("bode");
        let err = bode(&stem, "missing", &two_settings()).unwrap_err();
        assert!(err.to_string().contains(&stem.with_extension("png").display().to_string()), "{err}");
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn a_dot_in_the_stem_is_kept_and_other_sizes_are_drawn() {
        let dir = scratch("sizes");
        let [png, svg] = bode_sized(&dir.join("run.v2_bode"), "a smaller figure", &two_settings(), (640, 560)).unwrap();
        assert_eq!((png.clone(), svg), (dir.join("run.v2_bode.png"), dir.join("run.v2_bode.svg")));
        assert_eq!(png_size(&std::fs::read(png).unwrap()), Some((640, 560)));
        let err = bode_sized(&dir.join("tiny"), "tiny", &two_settings(), (200, 100)).unwrap_err();
        assert!(err.to_string().contains("200 × 100 px"), "{err}");
        assert_eq!(files_in(&dir), ["run.v2_bode.png", "run.v2_bode.svg"]);
        clean(&dir);
    }

    #[test]
    fn axes_get_round_ticks() {
        assert_eq!(log_axis(0.3, 20.0).ticks, [0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        assert_eq!(log_axis(0.1, 1000.0).ticks, [0.1, 1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log_axis(2.0, 4.0).ticks, [2.0, 3.0, 4.0]);
        assert_eq!(log_axis(5.0, 5.0).range, 5.0 / 1.5..7.5);
        let phase = linear_axis((-88.0, 89.0), &[15.0, 30.0, 45.0, 90.0, 180.0], 90.0);
        assert_eq!((phase.range, phase.ticks), (-90.0..135.0, vec![-90.0, -45.0, 0.0, 45.0, 90.0, 135.0]));
        let gain = linear_axis((-38.0, -6.0), &[1.0, 2.0, 5.0], 10.0);
        assert_eq!((gain.range, gain.ticks), (-40.0..0.0, vec![-40.0, -30.0, -20.0, -10.0, 0.0]));
        assert_eq!(linear_axis((3.0, 3.0), &[1.0, 2.0, 5.0], 10.0).range, -4.0..10.0);
        assert_eq!(linear_axis((0.0, 0.03), &[1.0, 2.0, 5.0], 0.001).ticks.len(), 6);
        assert_eq!([format_tick(0.5), format_tick(20.0), format_tick(-135.0), format_tick(1e-17)], ["0.5", "20", "−135", "0"]);
        let banded = |band| BodeSeries { band, ..two_settings().remove(0) };
        let series =
            [banded(Some((2.0, 5.0))), banded(Some((0.1, 1.0))), banded(None), banded(Some((0.8, 1.5))), banded(Some((f64::NAN, 3.0)))];
        assert_eq!(band_union(&series, &(0.3..20.0)), [(0.3, 1.5), (2.0, 5.0)]);
        assert_eq!([format_2sig(0.48828125), format_2sig(7.8125), format_2sig(12.5)], ["0.49", "7.8", "12"]);
    }
}

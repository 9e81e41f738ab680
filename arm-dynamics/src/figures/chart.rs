//! Multi-panel line charts, as PNG and SVG.
//!
//! A [`Figure`] is a title over a grid of [`Panel`]s, `columns` wide, filled row by row. Each
//! panel has its own title, axis labels (with their units, in the text) and a legend strip
//! between its title and its plot area, so the legend never covers a curve. A [`Series`] is a
//! line through its `(x, y)` points in the order given (x need not increase: a torque against
//! its joint angle is a curve parametrised by the wheel angle); a non-finite point is skipped
//! and breaks the line there.
//!
//! Colours: a series' colour (the palette of [`crate::figures::plotting`]) is its rank among the series of
//! its panel that have the same [`Style`]. With only solid lines that is its index; a dashed
//! series takes the colour of the solid series of the same rank, so that pairs read as pairs
//! (the right arm's joints solid, the left arm's mirror joints dashed in the same colours).
//!
//! The axes: x spans the finite x values of the panel (widened by 2 % unless both ends fall on
//! round ticks, as −60°…60° does), y the finite y values padded by 5 %, both with round ticks
//! (1, 2 or 5 × 10^k, at most 9 on x and 7 on y). Text, margins and lines are sized for a 1400 × 1000 px figure of
//! 2 × 2 panels and scale with the figure's area or, if larger, its panels' size (and down for
//! panels shorter than 300 px).
//!
//! [`draw`] writes `<dir>/<name>.png` and `.svg` whole or not at all (see
//! [`crate::figures::plotting::write_png_svg`]); [`plot_areas`] says where each panel's plot area lies in
//! the image, for tests that look at the pixels.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::figures::plotting::{Axis, Drawing, FAMILY, PlotError, colour, register_font, write_png_svg};

/// The size of a 2 × 2 figure [px], for which the text is sized.
pub const DEFAULT_SIZE: (u32, u32) = (1400, 1000);

/// The smallest panel [px] (the figure's size over its grid) that [`draw`] accepts: below it
/// the labels no longer fit.
pub const MIN_PANEL: (u32, u32) = (400, 300);

/// How a series' line is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Dots.
    Dotted,
}

/// One curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend's name for it (the thesis's symbols: `β1`, `τ_β1`, `F_x`).
    pub label: String,
    /// The x values, one per point.
    pub x: Vec<f64>,
    /// The y values, one per point.
    pub y: Vec<f64>,
    /// Solid, dashed or dotted (and with it the colour, see the module's text).
    pub style: Style,
}

impl Series {
    /// A solid series coloured by its place in the panel.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { label: label.into(), x, y, style: Style::Solid }
    }

    /// The same series drawn in `style`.
    pub fn with_style(self, style: Style) -> Self {
        Series { style, ..self }
    }
}

/// One chart of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The panel's title.
    pub title: String,
    /// The x axis' description, with its unit (`Steering wheel angle θ [deg]`).
    pub x_label: String,
    /// The y axis' description, with its unit.
    pub y_label: String,
    /// The curves, drawn in order (the last on top), named in the legend in order.
    pub series: Vec<Series>,
}

impl Panel {
    /// A panel of `series`.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Panel { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series }
    }
}

/// A figure: a title over a grid of panels.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The file stem (`<name>.png`, `<name>.svg`), also the name `driver-arm figures --only` takes.
    pub name: &'static str,
    /// The figure's title.
    pub title: String,
    /// The panels, filling the grid row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (at least 1).
    pub columns: usize,
    /// The image size [px] (each panel at least [`MIN_PANEL`]).
    pub size: (u32, u32),
}

impl Figure {
    /// The grid (rows, columns).
    pub fn grid(&self) -> (usize, usize) {
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        (self.panels.len().div_ceil(columns), columns)
    }
}

/// Draws `fig` into `<dir>/<name>.png` and `<dir>/<name>.svg` and returns the two paths.
///
/// A figure without panels, a panel without series, a series whose x and y differ in length or
/// that has no finite point, zero columns or panels smaller than [`MIN_PANEL`] are
/// [`PlotError::Data`], and no file is written.
pub fn draw(dir: &Path, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    let stem = dir.join(fig.name);
    let prepared = Prepared::new(fig).map_err(|reason| PlotError::data(&stem, reason))?;
    write_png_svg(&stem, &prepared)
}

/// A pixel rectangle of the image: `(x range, y range)`, y from the top.
pub type PixelRect = (Range<i32>, Range<i32>);

/// Where each panel's plot area (inside its axes) lies in the image [px], in the order of
/// `fig.panels`: the layout [`draw`] uses, found by drawing into memory.
pub fn plot_areas(fig: &Figure) -> Result<Vec<PixelRect>, PlotError> {
    register_font();
    let stem = Path::new(fig.name);
    let prepared = Prepared::new(fig).map_err(|reason| PlotError::data(stem, reason))?;
    let (w, h) = fig.size;
    let mut buffer = vec![0u8; w as usize * h as usize * 3];
    let root = BitMapBackend::with_buffer(&mut buffer, fig.size).into_drawing_area();
    prepared.render(&root).map_err(|e| PlotError::Draw { path: stem.with_extension("png"), message: e.to_string() })
}

/// Sizes [px] at [`DEFAULT_SIZE`], scaled with the figure.
#[derive(Clone, Copy, Debug)]
struct Layout {
    scale: f64,
}

impl Layout {
    const TITLE_FONT: f64 = 26.0;
    const PANEL_TITLE_FONT: f64 = 19.0;
    const DESC_FONT: f64 = 16.0;
    const TICK_FONT: f64 = 15.0;
    const LEGEND_FONT: f64 = 15.0;
    /// Space around each panel's content.
    const PANEL_PAD: f64 = 12.0;
    const LINE_WIDTH: f64 = 2.2;
    const DASH: (f64, f64) = (11.0, 6.0);
    const DOT: (f64, f64) = (2.0, 5.0);
    /// A legend key's width, the gap to its text, the gap between entries.
    const KEY_WIDTH: f64 = 34.0;
    const KEY_GAP: f64 = 7.0;
    const ENTRY_GAP: f64 = 22.0;
    /// The tick mark (plotters' default) and the distance of a tick label from the axis.
    const TICK_DIST: f64 = 10.0;

    /// The larger of the scale of the figure's area to [`DEFAULT_SIZE`]'s and of a panel to a
    /// 2 × 2 grid's (so that a small figure of one panel keeps readable text), but at most 1 per
    /// 300 px of a panel's height.
    fn of(fig: &Figure) -> Self {
        let (rows, columns) = fig.grid();
        let (w, h) = (f64::from(fig.size.0), f64::from(fig.size.1));
        let (w0, h0) = (f64::from(DEFAULT_SIZE.0), f64::from(DEFAULT_SIZE.1));
        let area = (w * h / (w0 * h0)).sqrt();
        let panel = (w / columns as f64 / (w0 / 2.0)).min(h / rows as f64 / (h0 / 2.0));
        Layout { scale: area.max(panel).min(h / rows as f64 / 300.0).clamp(0.6, 1.6) }
    }

    fn px(self, at_reference: f64) -> u32 {
        (at_reference * self.scale).round().max(1.0) as u32
    }

    fn font(self, at_reference: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, at_reference * self.scale).into_font())
    }

    fn line(self, colour: RGBColor) -> ShapeStyle {
        colour.stroke_width(self.px(Self::LINE_WIDTH))
    }

    /// The dash and gap of a style, `None` for a solid line.
    fn dashes(self, style: Style) -> Option<(u32, u32)> {
        match style {
            Style::Solid => None,
            Style::Dashed => Some((self.px(Self::DASH.0), self.px(Self::DASH.1))),
            Style::Dotted => Some((self.px(Self::DOT.0), self.px(Self::DOT.1))),
        }
    }
}

/// A panel's axes and their tick steps.
struct Axes {
    x: Axis,
    y: Axis,
    x_step: f64,
    y_step: f64,
}

/// The checked figure with its axes, shared by the PNG and the SVG.
struct Prepared<'a> {
    fig: &'a Figure,
    layout: Layout,
    axes: Vec<Axes>,
}

impl<'a> Prepared<'a> {
    /// Checks the figure and finds the axes.
    fn new(fig: &'a Figure) -> Result<Self, String> {
        if fig.panels.is_empty() {
            return Err("the figure has no panel".into());
        }
        if fig.columns == 0 {
            return Err("a figure needs at least one column of panels".into());
        }
        let (rows, columns) = fig.grid();
        let panel = (fig.size.0 / columns as u32, fig.size.1 / rows as u32);
        if panel.0 < MIN_PANEL.0 || panel.1 < MIN_PANEL.1 {
            return Err(format!(
                "a figure of {} × {} px gives {rows} × {columns} panels of {} × {} px, smaller than the {} × {} px their labels need",
                fig.size.0, fig.size.1, panel.0, panel.1, MIN_PANEL.0, MIN_PANEL.1
            ));
        }
        let axes = fig.panels.iter().map(panel_axes).collect::<Result<_, _>>()?;
        Ok(Prepared { fig, layout: Layout::of(fig), axes })
    }

    /// Draws the figure onto `root` and returns each panel's plot area.
    fn render<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<Vec<PixelRect>, DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        root.fill(&WHITE)?;
        let title_h = l.px(Layout::TITLE_FONT * 2.0);
        let (title, body) = root.split_vertically(title_h);
        let (w, _) = title.dim_in_pixel();
        let font = fitted(&title, &self.fig.title, l.font(Layout::TITLE_FONT), w.saturating_sub(2 * l.px(Layout::PANEL_PAD)))?;
        title.draw_text(&self.fig.title, &font.pos(Pos::new(HPos::Center, VPos::Center)), (w as i32 / 2, title_h as i32 * 11 / 20))?;
        let cells = body.split_evenly(self.fig.grid());
        let mut areas = Vec::with_capacity(self.fig.panels.len());
        for ((panel, axes), cell) in self.fig.panels.iter().zip(&self.axes).zip(&cells) {
            areas.push(self.draw_panel(cell, panel, axes)?);
        }
        Ok(areas)
    }

    /// One panel: its title, the legend strip, the axes and the curves.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        cell: &DrawingArea<DB, Shift>,
        panel: &Panel,
        axes: &Axes,
    ) -> Result<PixelRect, DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let pad = l.px(Layout::PANEL_PAD);
        let cell = cell.margin(pad / 2, pad / 2, pad, pad);
        let (w, _) = cell.dim_in_pixel();

        let title_h = l.px(Layout::PANEL_TITLE_FONT * 1.7);
        let (title, rest) = cell.split_vertically(title_h);
        let font = fitted(&title, &panel.title, l.font(Layout::PANEL_TITLE_FONT), w)?;
        title.draw_text(&panel.title, &font.pos(Pos::new(HPos::Center, VPos::Center)), (w as i32 / 2, title_h as i32 / 2))?;

        let legend = Legend::new(&rest, panel, l)?;
        let (legend_area, plot) = rest.split_vertically(legend.height());
        legend.draw(&legend_area)?;

        let tick_font = l.font(Layout::TICK_FONT);
        let desc_font = l.font(Layout::DESC_FONT);
        let mut widest_y = 0;
        for &v in &axes.y.ticks {
            widest_y = widest_y.max(plot.estimate_text_size(&tick_label(v, axes.y_step), &tick_font)?.0);
        }
        let last_x = axes.x.ticks.last().map_or(Ok((0, 0)), |&v| plot.estimate_text_size(&tick_label(v, axes.x_step), &tick_font))?;
        let (_, desc_h) = plot.estimate_text_size("Mg[", &desc_font)?;
        let (_, tick_h) = plot.estimate_text_size("0123456789", &tick_font)?;
        let gap = l.px(8.0);
        let y_area = widest_y + l.px(Layout::TICK_DIST) + gap + desc_h + l.px(2.0);
        let x_area = tick_h + l.px(Layout::TICK_DIST) + gap + desc_h + l.px(4.0);
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(l.px(8.0) + tick_h / 2)
            .margin_right((last_x.0 / 2 + l.px(6.0)).max(l.px(14.0)))
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(axes.x.linear(), axes.y.linear())?;
        let (x_step, y_step) = (axes.x_step, axes.y_step);
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .x_label_formatter(&|v| tick_label(*v, x_step))
            .y_label_formatter(&|v| tick_label(*v, y_step))
            .label_style(tick_font)
            .axis_desc_style(desc_font)
            .bold_line_style(BLACK.mix(0.15))
            .light_line_style(TRANSPARENT)
            .draw()?;
        for (s, c) in panel.series.iter().zip(series_colours(panel)) {
            let style = l.line(c);
            for run in runs(&s.x, &s.y) {
                match l.dashes(s.style) {
                    None => chart.draw_series(LineSeries::new(run, style))?,
                    Some((dash, gap)) => chart.draw_series(DashedLineSeries::new(run, dash, gap, style))?,
                };
            }
        }
        Ok(chart.plotting_area().get_pixel_range())
    }
}

impl Drawing for Prepared<'_> {
    fn size(&self) -> (u32, u32) {
        self.fig.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        self.render(root).map(|_| ())
    }
}

/// `font`, made smaller (to at most half) if `text` would be wider than `width` in it.
fn fitted<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    font: TextStyle<'static>,
    width: u32,
) -> Result<TextStyle<'static>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = area.estimate_text_size(text, &font)?;
    if w <= width || w == 0 {
        return Ok(font);
    }
    let size = font.font.get_size() * (f64::from(width) / f64::from(w)).max(0.5);
    Ok(TextStyle::from((FAMILY, size).into_font()))
}

/// The colours of a panel's series: each one's rank among the series of its style.
fn series_colours(panel: &Panel) -> Vec<RGBColor> {
    let mut seen: Vec<Style> = Vec::with_capacity(panel.series.len());
    panel
        .series
        .iter()
        .map(|s| {
            let rank = seen.iter().filter(|&&t| t == s.style).count();
            seen.push(s.style);
            colour(rank)
        })
        .collect()
}

/// The legend strip of a panel: one entry (key and label) per series, in as many equal
/// columns as fit the width, the rows balanced, centred.
struct Legend {
    layout: Layout,
    font: TextStyle<'static>,
    entries: Vec<(String, Style, RGBColor)>,
    /// The width of a column, the number of columns, the x of the first [px].
    column: i32,
    columns: usize,
    left: i32,
    key_width: i32,
    key_gap: i32,
}

impl Legend {
    fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        layout: Layout,
    ) -> Result<Self, DrawingAreaErrorKind<DB::ErrorType>> {
        let entries: Vec<_> = panel.series.iter().zip(series_colours(panel)).map(|(s, c)| (s.label.clone(), s.style, c)).collect();
        let width = area.dim_in_pixel().0 as i32;
        let mut font = layout.font(Layout::LEGEND_FONT);
        let (mut key_width, mut key_gap, mut gap) =
            (layout.px(Layout::KEY_WIDTH) as i32, layout.px(Layout::KEY_GAP) as i32, layout.px(Layout::ENTRY_GAP) as i32);
        let mut widest = 0;
        for (text, _, _) in &entries {
            widest = widest.max(area.estimate_text_size(text, &font)?.0 as i32);
        }
        let mut column = key_width + key_gap + widest + gap;
        if column - gap > width {
            // Not even one entry fits: shrink the whole legend to the width.
            let f = f64::from(width) / f64::from(column - gap);
            font = TextStyle::from((FAMILY, font.font.get_size() * f).into_font());
            (key_width, key_gap, gap) = ((f64::from(key_width) * f) as i32, (f64::from(key_gap) * f) as i32, (f64::from(gap) * f) as i32);
            column = ((f64::from(column) * f) as i32).max(1);
        }
        let fit = (((width + gap) / column).max(1) as usize).min(entries.len().max(1));
        let rows = entries.len().div_ceil(fit).max(1);
        let columns = entries.len().div_ceil(rows).max(1);
        let total = columns as i32 * column - gap;
        let left = ((width - total) / 2).max(0);
        Ok(Legend { layout, font: font.pos(Pos::new(HPos::Left, VPos::Center)), entries, column, columns, left, key_width, key_gap })
    }

    fn row_height(&self) -> u32 {
        (self.font.font.get_size() * 1.5).round() as u32
    }

    /// The rows and a little space below.
    fn height(&self) -> u32 {
        let rows = self.entries.len().div_ceil(self.columns) as u32;
        self.row_height() * rows + self.layout.px(4.0)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let row_h = self.row_height() as i32;
        let l = self.layout;
        for (i, (text, style, colour)) in self.entries.iter().enumerate() {
            let (row, column) = ((i / self.columns) as i32, (i % self.columns) as i32);
            let (x, y) = (self.left + column * self.column, row_h / 2 + row * row_h);
            let key = vec![(x, y), (x + self.key_width, y)];
            match l.dashes(*style) {
                None => area.draw(&PathElement::new(key, l.line(*colour)))?,
                Some((dash, gap)) => area.draw(&DashedPathElement::new(key, dash, gap, l.line(*colour)))?,
            }
            area.draw_text(text, &self.font, (x + self.key_width + self.key_gap, y))?;
        }
        Ok(())
    }
}

/// The checked data of a panel and its axes.
fn panel_axes(panel: &Panel) -> Result<Axes, String> {
    if panel.series.is_empty() {
        return Err(format!("panel `{}` has no series", panel.title));
    }
    for s in &panel.series {
        if s.x.len() != s.y.len() {
            return Err(format!("series `{}` of panel `{}` has {} x values but {} y values", s.label, panel.title, s.x.len(), s.y.len()));
        }
        if !s.x.iter().zip(&s.y).any(|(x, y)| x.is_finite() && y.is_finite()) {
            return Err(format!("series `{}` of panel `{}` has no finite point", s.label, panel.title));
        }
    }
    let points = || panel.series.iter().flat_map(|s| s.x.iter().zip(&s.y)).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (x_lo, x_hi) = min_max(points().map(|(&x, _)| x)).unwrap_or((0.0, 1.0));
    let (y_lo, y_hi) = widen(min_max(points().map(|(_, &y)| y)).unwrap_or((0.0, 1.0)));
    let pad = 0.05 * (y_hi - y_lo);
    let (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    let (x_lo, x_hi) = widen((x_lo, x_hi));
    let x_step = tick_step(x_lo..x_hi, 9);
    let on_ticks = |v: f64| ((v / x_step).round() * x_step - v).abs() <= 1e-9 * x_step;
    let pad = if on_ticks(x_lo) && on_ticks(x_hi) { 0.0 } else { 0.02 * (x_hi - x_lo) };
    let (x, x_step) = linear_axis(x_lo - pad..x_hi + pad, 9);
    let (y, y_step) = linear_axis(y_lo..y_hi, 7);
    Ok(Axes { x, y, x_step, y_step })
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

/// An axis over `range` with ticks at the multiples of [`tick_step`]; and that step.
fn linear_axis(range: Range<f64>, max_ticks: usize) -> (Axis, f64) {
    let step = tick_step(range.clone(), max_ticks);
    let (first, last) = tick_indices(&range, step);
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    (Axis { range, ticks, minor: vec![] }, step)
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

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// The runs of consecutive finite points: a line breaks where a value is missing.
fn runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![];
    let mut run = vec![];
    for (&x, &y) in x.iter().zip(y) {
        if x.is_finite() && y.is_finite() {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::plotting::PALETTE;

    use crate::figures::plotting::test_support::{clean, files_in};

    fn scratch(test: &str) -> PathBuf {
        crate::figures::plotting::test_support::scratch("chart", test)
    }

    fn wave(label: &str, f: impl Fn(f64) -> f64) -> Series {
        let x: Vec<f64> = (0..=120).map(|i| f64::from(i) - 60.0).collect();
        let y = x.iter().map(|&x| f(x)).collect();
        Series::new(label, x, y)
    }

    /// Four panels of different scales, the last with a dashed and a dotted curve.
    fn sample() -> Figure {
        let panel = |title: &str, y: &str, series| Panel::new(title, "Steering wheel angle θ [deg]", y, series);
        Figure {
            name: "sample",
            title: "A sample figure with four panels".into(),
            panels: vec![
                panel("Angles", "Joint angle [deg]", vec![wave("β1", |x| -20.0 + 0.3 * x), wave("β2", |x| 5.0 * (x / 20.0).sin())]),
                panel(
                    "Forces",
                    "Reaction force [N]",
                    vec![wave("F_x", |x| x * x / 100.0), wave("F_y", |x| -x / 10.0), wave("F_z", |_| 38.0)],
                ),
                panel("Small numbers", "τ_γ2 [N·m]", vec![wave("τ_γ2", |x| 1e-3 * x)]),
                panel(
                    "Styles",
                    "M [N·m]",
                    vec![
                        wave("M_x solid", |x| x / 60.0),
                        wave("M_x dashed", |x| -x / 60.0).with_style(Style::Dashed),
                        wave("M_y dotted", |x| (x / 30.0).cos()).with_style(Style::Dotted),
                    ],
                ),
            ],
            columns: 2,
            size: DEFAULT_SIZE,
        }
    }

    #[test]
    fn a_figure_is_a_png_of_its_size_with_curves_inside_every_plot_area() {
        let dir = scratch("sample");
        let fig = sample();
        let [png, svg] = draw(&dir, &fig).unwrap();
        assert_eq!((png.clone(), svg.clone()), (dir.join("sample.png"), dir.join("sample.svg")));
        assert_eq!(files_in(&dir), ["sample.png", "sample.svg"], "no partial file is left");
        let image = image::load_from_memory_with_format(&std::fs::read(&png).unwrap(), image::ImageFormat::Png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), fig.size);

        let areas = plot_areas(&fig).unwrap();
        assert_eq!(areas.len(), 4);
        for (((x, y), panel), colours) in areas.iter().zip(&fig.panels).zip(fig.panels.iter().map(series_colours)) {
            assert!(x.start >= 0 && y.start >= 0 && x.end <= fig.size.0 as i32 && y.end <= fig.size.1 as i32, "{x:?} {y:?}");
            assert!(x.end - x.start > 450 && y.end - y.start > 250, "panel `{}`: a plot area of {x:?} × {y:?}", panel.title);
            for (s, c) in panel.series.iter().zip(colours) {
                let n = (y.start..y.end)
                    .flat_map(|py| (x.start..x.end).map(move |px| (px as u32, py as u32)))
                    .filter(|&(px, py)| image.get_pixel(px, py).0 == [c.0, c.1, c.2])
                    .count();
                assert!(n > 200, "panel `{}`: only {n} pixels of `{}`", panel.title, s.label);
            }
        }
        // The plot areas do not overlap, and nothing touches the image's edge (no clipped text).
        for (i, a) in areas.iter().enumerate() {
            for b in &areas[i + 1..] {
                assert!(a.0.end <= b.0.start || b.0.end <= a.0.start || a.1.end <= b.1.start || b.1.end <= a.1.start);
            }
        }
        let (w, h) = fig.size;
        let edge = (0..w)
            .flat_map(|x| [(x, 0), (x, 1), (x, h - 2), (x, h - 1)])
            .chain((0..h).flat_map(|y| [(0, y), (1, y), (w - 2, y), (w - 1, y)]));
        assert!(edge.into_iter().all(|(x, y)| image.get_pixel(x, y).0 == [255, 255, 255]), "something is drawn at the image's edge");

        let text = std::fs::read_to_string(&svg).unwrap();
        for label in ["A sample figure with four panels", "Small numbers", "Reaction force [N]", "τ_γ2", "M_y dotted", "−60"] {
            assert!(text.contains(label), "the SVG lacks {label:?}");
        }
        clean(&dir);
    }

    #[test]
    fn an_empty_figure_is_an_error_and_leaves_no_file() {
        let dir = scratch("empty");
        let empty = Figure { panels: vec![], ..sample() };
        let err = draw(&dir, &empty).unwrap_err();
        assert!(matches!(err, PlotError::Data { .. }), "{err}");
        assert!(err.to_string().contains("sample.png") && err.to_string().contains("no panel"), "{err}");
        assert!(plot_areas(&empty).is_err());

        let mut broken = sample();
        broken.panels[1].series.clear();
        assert!(draw(&dir, &broken).unwrap_err().to_string().contains("panel `Forces` has no series"));
        let mut broken = sample();
        broken.panels[0].series[1].y.pop();
        assert!(draw(&dir, &broken).unwrap_err().to_string().contains("series `β2` of panel `Angles` has 121 x values but 120 y values"));
        let mut broken = sample();
        broken.panels[2].series[0].y.iter_mut().for_each(|y| *y = f64::NAN);
        assert!(draw(&dir, &broken).unwrap_err().to_string().contains("series `τ_γ2` of panel `Small numbers` has no finite point"));
        let err = draw(&dir, &Figure { size: (700, 500), ..sample() }).unwrap_err();
        assert!(err.to_string().contains("panels of 350 × 250 px"), "{err}");
        assert!(draw(&dir, &Figure { columns: 0, ..sample() }).is_err());
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn a_missing_folder_is_an_error_naming_the_file() {
        let dir = scratch("missing");
        let err = draw(&dir.join("no-such-folder"), &sample()).unwrap_err();
        assert!(err.to_string().contains("no-such-folder/sample.png"), "{err}");
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    /// The opaque polylines of an SVG as (stroke colour, number of points).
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

    #[test]
    fn non_finite_points_are_skipped_and_break_the_line() {
        let dir = scratch("gaps");
        let mut s = wave("gappy", |x| x);
        s.y[10] = f64::NAN;
        s.x[50] = f64::INFINITY;
        s.y[120] = f64::NEG_INFINITY;
        let fig = Figure {
            name: "gaps",
            title: "gaps".into(),
            panels: vec![Panel::new("one", "x [–]", "y [–]", vec![s])],
            columns: 1,
            size: (800, 600),
        };
        let [_, svg] = draw(&dir, &fig).unwrap();
        let blue = format!("#{:02X}{:02X}{:02X}", PALETTE[0].0, PALETTE[0].1, PALETTE[0].2);
        let mut mine: Vec<usize> =
            polylines(&std::fs::read_to_string(svg).unwrap()).into_iter().filter(|(c, _)| *c == blue).map(|(_, n)| n).collect();
        mine.sort();
        // The legend key; then the points 0–9, 11–49 and 51–119.
        assert_eq!(mine, [2, 10, 39, 69]);
        clean(&dir);
    }

    #[test]
    fn dashed_and_dotted_series_take_the_colours_of_the_solid_ones_by_rank() {
        let styles = [Style::Solid, Style::Solid, Style::Dashed, Style::Dotted, Style::Dashed, Style::Solid];
        let panel = Panel::new("p", "x", "y", styles.iter().map(|&s| wave("s", |x| x).with_style(s)).collect());
        assert_eq!(series_colours(&panel), [PALETTE[0], PALETTE[1], PALETTE[0], PALETTE[0], PALETTE[1], PALETTE[2]]);
    }

    #[test]
    fn axes_get_round_ticks() {
        let ticks = |lo: f64, hi: f64, n| linear_axis(lo..hi, n);
        assert_eq!(
            ticks(-60.0, 60.0, 9),
            (Axis { range: -60.0..60.0, ticks: vec![-60.0, -40.0, -20.0, 0.0, 20.0, 40.0, 60.0], minor: vec![] }, 20.0)
        );
        assert_eq!(ticks(-3.3, 3.3, 7).0.ticks, [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(ticks(-1.1, 1.1, 7).0.ticks, [-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(ticks(-8.4, 22.0, 7).0.ticks, [-5.0, 0.0, 5.0, 10.0, 15.0, 20.0]);
        assert_eq!(ticks(0.0011, 0.0049, 7).1, 0.0005);
        assert_eq!(widen((38.0, 38.0)), (37.981, 38.019));
        assert_eq!(widen((0.0, 0.0)), (-1.0, 1.0));
        assert_eq!(
            [tick_label(-2.5, 0.5), tick_label(0.0, 0.5), tick_label(-1e-17, 0.5), tick_label(40.0, 20.0), tick_label(0.0015, 0.0005)],
            ["−2.5", "0.0", "0.0", "40", "0.0015"]
        );
    }
}

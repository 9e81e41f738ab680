//! Drawing a [`Figure`]: the title, the legend (per panel or shared), the grid of panels with
//! their axes, bands and curves, onto the PNG and the SVG of [`super::backend`].
//!
//! Everything a figure shows is decided before a pixel is drawn, in [`shown`] (the axes, the
//! legends, the lines as drawn); the drawing only places it. The panels of one column share the
//! width of their tick labels, so that their plot areas line up.
//!
//! [`draw`] writes `<dir>/<name>.png` and `.svg` whole or not at all; [`plot_areas`] says where
//! each panel's plot area lies in the image.

use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Axis, Direction, min_max};
use super::backend::{Drawing, PlotError, register_font, write_png_svg};
use super::figure::{Figure, LegendPlace, Panel, check_panel, drawable, runs};
use super::layout::{BAND_SHADE, Layout, fitted, series_colours};
use super::legend::{Entry, Key, Strip, panel_entries, shared_entries};

/// The smallest panel \[px\] (the figure's size over its grid) that [`draw`] accepts: below it
/// the labels no longer fit.
pub const MIN_PANEL: (u32, u32) = (400, 300);

/// What a figure shows, found from its data as [`draw`] finds it: for tests that check a
/// figure by what it says rather than by its pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Shown {
    /// The figure's title.
    pub title: String,
    /// The legend under the title ([`LegendPlace::Shared`]; empty otherwise).
    pub legend: Vec<Entry>,
    /// The panels, in order.
    pub panels: Vec<PanelShown>,
}

/// What one panel shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelShown {
    /// Its title.
    pub title: String,
    /// The x axis' description.
    pub x_label: String,
    /// The y axis' description.
    pub y_label: String,
    /// The x axis (range, ticks, labels through [`Axis::labels`]).
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// Its own legend ([`LegendPlace::PerPanel`]; empty otherwise).
    pub legend: Vec<Entry>,
    /// The shaded bands of x, overlapping ones merged, within the x axis.
    pub bands: Vec<(f64, f64)>,
    /// The curves, in the order drawn.
    pub curves: Vec<Curve>,
}

/// One series as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Its label.
    pub label: String,
    /// Its line and colour.
    pub key: Key,
    /// The pieces of line, each through consecutive drawable points.
    pub runs: Vec<Vec<(f64, f64)>>,
    /// Its band's edges within the x axis, drawn in its colour.
    pub band_edges: Vec<f64>,
}

/// What `fig` shows, or why it cannot be drawn: a figure without panels, a panel without
/// series, a series whose x and y differ in length or that has no drawable point, zero columns
/// or panels smaller than [`MIN_PANEL`].
pub fn shown(fig: &Figure) -> Result<Shown, String> {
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
    let shared = fig.legend == LegendPlace::Shared;
    let panels = fig.panels.iter().map(|p| panel_shown(p, shared)).collect::<Result<_, _>>()?;
    Ok(Shown { title: fig.title.clone(), legend: if shared { shared_entries(&fig.panels) } else { vec![] }, panels })
}

fn panel_shown(panel: &Panel, shared: bool) -> Result<PanelShown, String> {
    check_panel(panel)?;
    let points = || panel.series.iter().flat_map(|s| s.x.iter().zip(&s.y)).filter(|&(&x, &y)| drawable(panel, x, y));
    let x = Axis::of(panel.x_scale, Direction::X, min_max(points().map(|(&x, _)| x)));
    let y = Axis::of(panel.y_scale, Direction::Y, min_max(points().map(|(_, &y)| y)));
    let in_x = |v: f64| x.range.start <= v && v <= x.range.end;
    let curves = panel
        .series
        .iter()
        .zip(series_colours(panel))
        .map(|(s, ink)| Curve {
            label: s.label.clone(),
            key: Key::Line { style: s.style, colour: ink.rgb },
            runs: runs(panel, s),
            band_edges: s.band.iter().flat_map(|b| [b.from, b.to]).filter(|&v| in_x(v)).collect(),
        })
        .collect();
    let bands = band_union(panel.series.iter().filter_map(|s| s.band.as_ref()).map(|b| (b.from, b.to)), &x.range);
    let legend = if shared { vec![] } else { panel_entries(panel) };
    Ok(PanelShown {
        title: panel.title.clone(),
        x_label: panel.x_label.clone(),
        y_label: panel.y_label.clone(),
        x,
        y,
        legend,
        bands,
        curves,
    })
}

/// The finite `bands` clipped to `range`, overlapping ones merged, in order.
fn band_union(bands: impl Iterator<Item = (f64, f64)>, range: &Range<f64>) -> Vec<(f64, f64)> {
    let mut bands: Vec<(f64, f64)> = bands
        .filter(|(a, b)| a.is_finite() && b.is_finite())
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

/// Draws `fig` into `<dir>/<name>.png` and `<dir>/<name>.svg` and returns the two paths; a
/// figure [`shown`] refuses is [`PlotError::Data`], and no file is written.
pub fn draw(dir: &Path, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    draw_at(&dir.join(fig.name), fig)
}

/// [`draw`] into `<stem>.png` and `<stem>.svg` (the `frf` command names its plots by its logs).
pub fn draw_at(stem: &Path, fig: &Figure) -> Result<[PathBuf; 2], PlotError> {
    let prepared = Prepared::new(fig).map_err(|reason| PlotError::data(stem, reason))?;
    write_png_svg(stem, &prepared)
}

/// A pixel rectangle of the image: `(x range, y range)`, y from the top.
pub type PixelRect = (Range<i32>, Range<i32>);

/// Where each panel's plot area (inside its axes) lies in the image \[px\], in the order of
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

/// The checked figure with what it shows, shared by the PNG and the SVG.
struct Prepared<'a> {
    fig: &'a Figure,
    layout: Layout,
    shown: Shown,
}

impl<'a> Prepared<'a> {
    fn new(fig: &'a Figure) -> Result<Self, String> {
        Ok(Prepared { fig, layout: Layout::of(fig), shown: shown(fig)? })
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
        let body = if self.shown.legend.is_empty() {
            body
        } else {
            let pad = l.px(Layout::PANEL_PAD);
            let strip = Strip::new(&body.margin(0, 0, pad, pad), &self.shown.legend, l, true)?;
            let (legend, rest) = body.split_vertically(strip.height());
            strip.draw(&legend.margin(0, 0, pad, pad))?;
            rest
        };
        let (_, columns) = self.fig.grid();
        let tick_font = l.font(Layout::TICK_FONT);
        let mut widest_y = vec![0; columns];
        for (i, p) in self.shown.panels.iter().enumerate() {
            for label in p.y.labels() {
                widest_y[i % columns] = widest_y[i % columns].max(root.estimate_text_size(&label, &tick_font)?.0);
            }
        }
        let cells = body.split_evenly(self.fig.grid());
        let mut areas = Vec::with_capacity(self.fig.panels.len());
        for (i, (panel, cell)) in self.shown.panels.iter().zip(&cells).enumerate() {
            areas.push(self.draw_panel(cell, panel, widest_y[i % columns])?);
        }
        Ok(areas)
    }

    /// One panel: its title, its legend strip, the axes, the bands and the curves.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        cell: &DrawingArea<DB, Shift>,
        panel: &PanelShown,
        widest_y: u32,
    ) -> Result<PixelRect, DrawingAreaErrorKind<DB::ErrorType>> {
        let l = self.layout;
        let pad = l.px(Layout::PANEL_PAD);
        let cell = cell.margin(pad / 2, pad / 2, pad, pad);
        let (w, _) = cell.dim_in_pixel();

        let title_h = l.px(Layout::PANEL_TITLE_FONT * 1.7);
        let (title, rest) = cell.split_vertically(title_h);
        let font = fitted(&title, &panel.title, l.font(Layout::PANEL_TITLE_FONT), w)?;
        title.draw_text(&panel.title, &font.pos(Pos::new(HPos::Center, VPos::Center)), (w as i32 / 2, title_h as i32 / 2))?;

        let strip = Strip::new(&rest, &panel.legend, l, false)?;
        let (legend_area, plot) = rest.split_vertically(strip.height());
        strip.draw(&legend_area)?;

        match (panel.x.log, panel.y.log) {
            (false, false) => self.plot(&plot, panel, widest_y, panel.x.linear_coord(), panel.y.linear_coord()),
            (true, false) => self.plot(&plot, panel, widest_y, panel.x.log_coord(), panel.y.linear_coord()),
            (false, true) => self.plot(&plot, panel, widest_y, panel.x.linear_coord(), panel.y.log_coord()),
            (true, true) => self.plot(&plot, panel, widest_y, panel.x.log_coord(), panel.y.log_coord()),
        }
    }

    /// The axes, the grid, the bands and the curves of a panel, on coordinates `x` and `y`.
    fn plot<DB: DrawingBackend, X, Y>(
        &self,
        plot: &DrawingArea<DB, Shift>,
        panel: &PanelShown,
        widest_y: u32,
        x: X,
        y: Y,
    ) -> Result<PixelRect, DrawingAreaErrorKind<DB::ErrorType>>
    where
        X: Ranged<ValueType = f64, FormatOption = DefaultFormatting> + ValueFormatter<f64>,
        Y: Ranged<ValueType = f64, FormatOption = DefaultFormatting> + ValueFormatter<f64>,
    {
        let l = self.layout;
        let tick_font = l.font(Layout::TICK_FONT);
        let desc_font = l.font(Layout::DESC_FONT);
        let last_x = panel.x.ticks.last().map_or(Ok((0, 0)), |&v| plot.estimate_text_size(&panel.x.label(v), &tick_font))?;
        let (_, desc_h) = plot.estimate_text_size("Mg[", &desc_font)?;
        let (_, tick_h) = plot.estimate_text_size("0123456789", &tick_font)?;
        let gap = l.px(8.0);
        let y_area = widest_y + l.px(Layout::TICK_DIST) + gap + desc_h + l.px(2.0);
        let x_area = tick_h + l.px(Layout::TICK_DIST) + gap + desc_h + l.px(4.0);
        let mut chart = ChartBuilder::on(plot)
            .margin_top(l.px(8.0) + tick_h / 2)
            .margin_right((last_x.0 / 2 + l.px(6.0)).max(l.px(14.0)))
            .x_label_area_size(x_area)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x, y)?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .x_label_formatter(&|v| panel.x.label(*v))
            .y_label_formatter(&|v| panel.y.label(*v))
            .label_style(tick_font)
            .axis_desc_style(desc_font)
            .bold_line_style(BLACK.mix(0.15))
            .light_line_style(BLACK.mix(0.07))
            .draw()?;
        let (y0, y1) = (panel.y.range.start, panel.y.range.end);
        for &(a, b) in &panel.bands {
            chart.draw_series([Rectangle::new([(a, y0), (b, y1)], BAND_SHADE.filled())])?;
        }
        for curve in &panel.curves {
            let Key::Line { colour, .. } = curve.key else { continue };
            for &edge in &curve.band_edges {
                chart.draw_series([PathElement::new(vec![(edge, y0), (edge, y1)], l.band_edge(colour))])?;
            }
        }
        for curve in &panel.curves {
            let Key::Line { style, colour } = curve.key else { continue };
            let pen = l.line(colour);
            for run in &curve.runs {
                match l.dashes(style) {
                    None => chart.draw_series(LineSeries::new(run.iter().copied(), pen))?,
                    Some((dash, gap)) => chart.draw_series(DashedLineSeries::new(run.iter().copied(), dash, gap, pen))?,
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

#[cfg(test)]
mod tests {
    use super::super::backend::test_support::{clean, files_in, scratch};
    use super::super::backend::{FAMILY, PALETTE};
    use super::super::figure::{Band, Colour, Scale, Series, Style};
    use super::super::layout::DEFAULT_SIZE;
    use super::*;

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
                panel("Forces", "Reaction force [N]", vec![wave("F_x", |x| x * x / 100.0), wave("F_y", |x| -x / 10.0)]),
                panel("Small numbers", "τ_γ2 [N·m]", vec![wave("τ_γ2", |x| 1e-3 * x)]),
                panel("Styles", "M [N·m]", vec![wave("M_x", |x| x / 60.0), wave("M_y", |x| -x / 60.0).with_style(Style::Dashed)]),
            ],
            columns: 2,
            size: DEFAULT_SIZE,
            legend: LegendPlace::PerPanel,
        }
    }

    #[test]
    fn a_figure_shows_its_series_on_axes_around_the_data() {
        let shown = shown(&sample()).unwrap();
        assert_eq!(shown.title, "A sample figure with four panels");
        assert!(shown.legend.is_empty());
        let angles = &shown.panels[0];
        assert_eq!(angles.x.labels(), ["−60", "−40", "−20", "0", "20", "40", "60"]);
        assert_eq!(angles.x.range, -60.0..60.0, "round ends are not widened");
        assert!(angles.y.range.start < -38.0 && angles.y.range.end > -2.0, "{:?}", angles.y.range);
        let texts: Vec<&str> = angles.legend.iter().map(|e| e.text.as_str()).collect();
        assert_eq!(texts, ["β1", "β2"]);
        assert_eq!(
            angles.curves[1].runs,
            [sample().panels[0].series[1].x.iter().copied().zip(sample().panels[0].series[1].y.iter().copied()).collect::<Vec<_>>()]
        );
        let small = &shown.panels[2];
        assert_eq!(small.y.step, Some(0.02));
        assert_eq!(small.y.labels().first().map(String::as_str), Some("−0.06"));
        let styles = &shown.panels[3];
        assert_eq!(styles.curves[1].key, Key::Line { style: Style::Dashed, colour: PALETTE[0] });
    }

    #[test]
    fn a_shared_legend_and_a_log_axis_with_bands() {
        let f: Vec<f64> = (0..50).map(|i| 0.2 * 1.1f64.powi(i)).collect();
        let series = |label: &str, i: usize| Series::new(label, f.clone(), f.iter().map(|v| -v).collect()).with_colour(Colour::Palette(i));
        let band = |from, to| Band { label: format!("band {from}"), from, to };
        let panel = |title: &str| {
            Panel::new(
                title,
                "Frequency [Hz]",
                "y",
                vec![series("a", 0).with_band(band(0.5, 2.0)), series("b", 1).with_band(band(1.0, 99.0))],
            )
            .with_scales(Scale::Log, Scale::Linear)
        };
        let fig = Figure {
            name: "shared",
            title: "shared".into(),
            panels: vec![panel("one"), panel("two")],
            columns: 1,
            size: (1000, 900),
            legend: LegendPlace::Shared,
        };
        let shown = shown(&fig).unwrap();
        assert_eq!(shown.legend.iter().map(|e| e.text.as_str()).collect::<Vec<_>>(), ["a", "band 0.5", "b", "band 1"]);
        let p = &shown.panels[1];
        assert!(p.legend.is_empty() && p.x.log);
        assert_eq!(p.x.labels(), ["0.2", "0.5", "1", "2", "5", "10", "20"]);
        let top = *f.last().unwrap();
        assert_eq!(p.bands, [(0.5, top)], "merged and clipped to the axis");
        assert_eq!((p.curves[0].band_edges.as_slice(), p.curves[1].band_edges.as_slice()), ([0.5, 2.0].as_slice(), [1.0].as_slice()));
        assert_eq!(band_union([(2.0, 5.0), (0.1, 1.0), (0.8, 1.5), (f64::NAN, 3.0)].into_iter(), &(0.3..20.0)), [(0.3, 1.5), (2.0, 5.0)]);
    }

    #[test]
    fn a_figure_that_cannot_be_drawn_is_an_error_and_leaves_no_file() {
        let dir = scratch("render", "empty");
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
    fn the_panels_of_a_column_line_up_and_stay_inside_the_image() {
        register_font();
        let fig = sample();
        let areas = plot_areas(&fig).unwrap();
        assert_eq!(areas.len(), 4);
        for (i, (x, y)) in areas.iter().enumerate() {
            assert!(x.start >= 0 && y.start >= 0 && x.end <= fig.size.0 as i32 && y.end <= fig.size.1 as i32, "{x:?} {y:?}");
            assert!(x.end - x.start > 450 && y.end - y.start > 250, "panel {i}: a plot area of {x:?} × {y:?}");
        }
        // Same column, same left edge (the tick labels' width is shared); no overlap.
        assert_eq!((areas[0].0.start, areas[1].0.start), (areas[2].0.start, areas[3].0.start));
        assert!(areas[0].0.end <= areas[1].0.start && areas[0].1.end <= areas[2].1.start);
        // The text is the embedded font's (the title fits the width it is given).
        let font = Layout::of(&fig).font(Layout::TITLE_FONT);
        assert_eq!(font.font.get_name(), FAMILY);
    }

    #[test]
    fn drawing_writes_both_files_and_a_stem_of_its_own() {
        let dir = scratch("render", "stem");
        let [png, svg] = draw_at(&dir.join("run.v2_bode"), &sample()).unwrap();
        assert_eq!((png, svg.clone()), (dir.join("run.v2_bode.png"), dir.join("run.v2_bode.svg")));
        let text = std::fs::read_to_string(svg).unwrap();
        for label in ["A sample figure with four panels", "Small numbers", "τ_γ2", "−60"] {
            assert!(text.contains(label), "the SVG lacks {label:?}");
        }
        clean(&dir);
    }
}

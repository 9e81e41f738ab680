//! What a chart is, as data: a [`Figure`] is a title over a grid of [`Panel`]s, `columns` wide,
//! filled row by row; a panel has its title, axis labels (with their units, in the text), the
//! [`Scale`] of each axis and its [`Series`].
//!
//! A series is a line through its `(x, y)` points in the order given (x need not increase: a
//! torque against its joint angle is a curve parametrised by the wheel angle); a point that
//! cannot sit on the axes (not finite, or not positive on a log axis) is skipped and breaks the
//! line there; a series may also break where consecutive points lie further apart in x than
//! its `gap` (an angle of a sweep left out because nothing was solved there). A series may mark a
//! band of x (the frequencies a fit used), shaded behind the curves.
//!
//! Colours ([`Colour::Rank`], the default): a series' colour is its rank among the series of its
//! panel that have the same [`Style`]. With only solid lines that is its index; a dashed
//! series takes the colour of the solid series of the same rank, so that pairs read as pairs
//! (the right arm's joints solid, the left arm's mirror joints dashed in the same colours). A
//! series can also name its colour ([`Colour::Palette`]) or a darker shade of it
//! ([`Colour::Darker`]: a fit drawn over the measurement it follows).
//!
//! The figures are plain data so that a test reads what a figure shows (its curves, axes and
//! legend: [`super::render::shown`]) without looking at a pixel.

pub use super::axis::Scale;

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

/// Which colour of the palette a series takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Colour {
    /// Its rank among the series of its panel with the same style (see the module's text).
    #[default]
    Rank,
    /// The `i`-th colour of the palette, cyclically.
    Palette(usize),
    /// The `i`-th colour, 35 % towards black, so that dashes stand out on a line of colour `i`.
    Darker(usize),
}

/// A band of x marked behind the curves: shaded, its edges in its series' colour, and named in
/// the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// The legend's name for it.
    pub label: String,
    /// Its low end (x).
    pub from: f64,
    /// Its high end (x).
    pub to: f64,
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
    /// Its colour.
    pub colour: Colour,
    /// A band of x it marks, if any.
    pub band: Option<Band>,
    /// The line breaks between consecutive points more than this far apart in x (a sweep's
    /// angles with no value left out); `None`: it never breaks for that.
    pub gap: Option<f64>,
}

impl Series {
    /// A solid series coloured by its place in the panel.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { label: label.into(), x, y, style: Style::Solid, colour: Colour::Rank, band: None, gap: None }
    }

    /// The same series drawn in `style`.
    pub fn with_style(self, style: Style) -> Self {
        Series { style, ..self }
    }

    /// The same series in `colour`.
    pub fn with_colour(self, colour: Colour) -> Self {
        Series { colour, ..self }
    }

    /// The same series marking `band`.
    pub fn with_band(self, band: Band) -> Self {
        Series { band: Some(band), ..self }
    }

    /// The same series breaking its line between consecutive points more than `gap` apart in x:
    /// a sweep's curve with an angle left out gets a gap there rather than a line across it.
    pub fn with_gaps(self, gap: f64) -> Self {
        Series { gap: Some(gap), ..self }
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
    /// How the x axis is found from the data.
    pub x_scale: Scale,
    /// How the y axis is found from the data.
    pub y_scale: Scale,
    /// The curves, drawn in order (the last on top), named in the legend in order.
    pub series: Vec<Series>,
}

impl Panel {
    /// A panel of `series` on linear axes.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series,
        }
    }

    /// The same panel with these scales.
    pub fn with_scales(self, x_scale: Scale, y_scale: Scale) -> Self {
        Panel { x_scale, y_scale, ..self }
    }
}

/// Where a figure's legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPlace {
    /// In each panel, between its title and its plot, naming that panel's series in order.
    #[default]
    PerPanel,
    /// Once, under the figure's title, for panels that show the same series (the Bode plot's
    /// gain, phase and coherence): every distinct entry of the panels, ordered by colour, so
    /// that a measurement, its fit and its band stand together.
    Shared,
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
    /// The image size \[px\] (each panel at least [`super::render::MIN_PANEL`]).
    pub size: (u32, u32),
    /// Where the legend goes.
    pub legend: LegendPlace,
}

impl Figure {
    /// The grid (rows, columns).
    pub fn grid(&self) -> (usize, usize) {
        let columns = self.columns.clamp(1, self.panels.len().max(1));
        (self.panels.len().div_ceil(columns), columns)
    }
}

/// Whether `(x, y)` can be drawn in `panel`.
pub(crate) fn drawable(panel: &Panel, x: f64, y: f64) -> bool {
    panel.x_scale.accepts(x) && panel.y_scale.accepts(y)
}

/// The runs of consecutive drawable points of `s` in `panel`: a line breaks where a value is
/// missing, and between points further apart in x than the series' `gap`.
pub(crate) fn runs(panel: &Panel, s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![];
    let mut run: Vec<(f64, f64)> = vec![];
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if drawable(panel, x, y) {
            if let (Some(gap), Some(&(last, _))) = (s.gap, run.last()) {
                if (x - last).abs() > gap {
                    runs.push(std::mem::take(&mut run));
                }
            }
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

/// Why `panel` cannot be drawn: no series, x and y of different lengths, a series with no
/// drawable point.
pub(crate) fn check_panel(panel: &Panel) -> Result<(), String> {
    if panel.series.is_empty() {
        return Err(format!("panel `{}` has no series", panel.title));
    }
    for s in &panel.series {
        if s.x.len() != s.y.len() {
            return Err(format!("series `{}` of panel `{}` has {} x values but {} y values", s.label, panel.title, s.x.len(), s.y.len()));
        }
        if !s.x.iter().zip(&s.y).any(|(&x, &y)| drawable(panel, x, y)) {
            let what = if panel.x_scale == Scale::Log { "finite point with x > 0" } else { "finite point" };
            return Err(format!("series `{}` of panel `{}` has no {what}", s.label, panel.title));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_breaks_at_points_its_axes_cannot_show() {
        let mut s = Series::new("s", vec![1.0, 2.0, 0.0, 4.0, 5.0, -1.0, 7.0], vec![1.0, f64::NAN, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let linear = Panel::new("p", "x", "y", vec![s.clone()]);
        assert_eq!(runs(&linear, &s), [vec![(1.0, 1.0)], vec![(0.0, 3.0), (4.0, 4.0), (5.0, 5.0), (-1.0, 6.0), (7.0, 7.0)]]);
        let log = linear.clone().with_scales(Scale::Log, Scale::Linear);
        assert_eq!(runs(&log, &s), [vec![(1.0, 1.0)], vec![(4.0, 4.0), (5.0, 5.0)], vec![(7.0, 7.0)]]);
        s.x.iter_mut().for_each(|x| *x = -x.abs());
        let err = check_panel(&Panel { series: vec![s], ..log }).unwrap_err();
        assert_eq!(err, "series `s` of panel `p` has no finite point with x > 0");
    }

    #[test]
    fn a_line_breaks_where_points_lie_further_apart_than_its_gap() {
        let s = Series::new("s", vec![0.0, 2.5, 5.0, 12.5, 15.0, 17.5], vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let panel = Panel::new("p", "x", "y", vec![s.clone()]);
        assert_eq!(runs(&panel, &s).len(), 1, "no gap: one line");
        let gapped = s.with_gaps(1.5 * 2.5);
        assert_eq!(runs(&panel, &gapped), [vec![(0.0, 1.0), (2.5, 2.0), (5.0, 3.0)], vec![(12.5, 4.0), (15.0, 5.0), (17.5, 6.0)]]);
    }

    #[test]
    fn the_builders_set_one_field_each() {
        let band = Band { label: "b".into(), from: 1.0, to: 2.0 };
        let s = Series::new("s", vec![], vec![])
            .with_style(Style::Dotted)
            .with_colour(Colour::Darker(2))
            .with_band(band.clone())
            .with_gaps(2.0);
        assert_eq!((s.style, s.colour, s.band, s.gap), (Style::Dotted, Colour::Darker(2), Some(band), Some(2.0)));
        let p = Panel::new("p", "x", "y", vec![]);
        assert_eq!((p.x_scale, p.y_scale), (Scale::Linear, Scale::Linear));
        assert_eq!(check_panel(&p).unwrap_err(), "panel `p` has no series");
    }
}

//! The sizes and pens of a chart: text, margins and lines are sized for a 1400 × 1000 px figure
//! of 2 × 2 panels ([`DEFAULT_SIZE`]) and scale with the figure, so that every figure, the
//! Bode plots included, has the same fonts at the same size of panel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::backend::{FAMILY, colour};
use super::figure::{Colour, Figure, Panel, Style};

/// The size of a 2 × 2 figure \[px\], for which the text is sized.
pub const DEFAULT_SIZE: (u32, u32) = (1400, 1000);

/// The shade behind a band (light, so that coinciding bands of several series stay readable;
/// each series marks its band's edges with thin lines of its colour).
pub const BAND_SHADE: RGBAColor = RGBAColor(0, 0, 0, 0.05);

/// Sizes \[px\] at [`DEFAULT_SIZE`], scaled with the figure.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    scale: f64,
}

impl Layout {
    /// The figure's title.
    pub const TITLE_FONT: f64 = 26.0;
    /// A panel's title.
    pub const PANEL_TITLE_FONT: f64 = 19.0;
    /// An axis description.
    pub const DESC_FONT: f64 = 16.0;
    /// A tick label.
    pub const TICK_FONT: f64 = 15.0;
    /// A legend entry.
    pub const LEGEND_FONT: f64 = 15.0;
    /// Space around each panel's content.
    pub const PANEL_PAD: f64 = 12.0;
    /// A curve's width.
    pub const LINE_WIDTH: f64 = 2.2;
    /// A dashed line's dash and gap.
    pub const DASH: (f64, f64) = (11.0, 6.0);
    /// A dotted line's dot and gap.
    pub const DOT: (f64, f64) = (2.0, 5.0);
    /// A legend key's width.
    pub const KEY_WIDTH: f64 = 34.0;
    /// The gap from a legend key to its text.
    pub const KEY_GAP: f64 = 7.0;
    /// The gap between legend entries.
    pub const ENTRY_GAP: f64 = 22.0;
    /// The tick mark (plotters' default) and the distance of a tick label from the axis.
    pub const TICK_DIST: f64 = 10.0;

    /// The larger of the scale of the figure's area to [`DEFAULT_SIZE`]'s and of a panel to a
    /// 2 × 2 grid's (so that a small figure of one panel keeps readable text), but at most 1 per
    /// 300 px of a panel's height.
    pub fn of(fig: &Figure) -> Self {
        let (rows, columns) = fig.grid();
        let (w, h) = (f64::from(fig.size.0), f64::from(fig.size.1));
        let (w0, h0) = (f64::from(DEFAULT_SIZE.0), f64::from(DEFAULT_SIZE.1));
        let area = (w * h / (w0 * h0)).sqrt();
        let panel = (w / columns as f64 / (w0 / 2.0)).min(h / rows as f64 / (h0 / 2.0));
        Layout { scale: area.max(panel).min(h / rows as f64 / 300.0).clamp(0.6, 1.6) }
    }

    /// A size at the default, in pixels of this figure (at least 1).
    pub fn px(self, at_reference: f64) -> u32 {
        (at_reference * self.scale).round().max(1.0) as u32
    }

    /// The font of a size at the default.
    pub fn font(self, at_reference: f64) -> TextStyle<'static> {
        TextStyle::from((FAMILY, at_reference * self.scale).into_font())
    }

    /// A curve's pen.
    pub fn line(self, colour: RGBColor) -> ShapeStyle {
        colour.stroke_width(self.px(Self::LINE_WIDTH))
    }

    /// The thin line at either edge of a band.
    pub fn band_edge(self, colour: RGBColor) -> ShapeStyle {
        colour.mix(0.7).stroke_width(self.px(1.0))
    }

    /// The dash and gap of a style, `None` for a solid line.
    pub fn dashes(self, style: Style) -> Option<(u32, u32)> {
        match style {
            Style::Solid => None,
            Style::Dashed => Some((self.px(Self::DASH.0), self.px(Self::DASH.1))),
            Style::Dotted => Some((self.px(Self::DOT.0), self.px(Self::DOT.1))),
        }
    }
}

/// `font`, made smaller (to at most half) if `text` would be wider than `width` in it.
pub fn fitted<DB: DrawingBackend>(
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

/// A resolved colour: the palette index (what a shared legend orders by) and the colour drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Ink {
    /// The index into the palette.
    pub index: usize,
    /// The colour drawn.
    pub rgb: RGBColor,
}

/// The colours of a panel's series (see [`Colour`]).
pub fn series_colours(panel: &Panel) -> Vec<Ink> {
    let mut seen: Vec<Style> = Vec::with_capacity(panel.series.len());
    panel
        .series
        .iter()
        .map(|s| {
            let rank = seen.iter().filter(|&&t| t == s.style).count();
            seen.push(s.style);
            match s.colour {
                Colour::Rank => Ink { index: rank, rgb: colour(rank) },
                Colour::Palette(i) => Ink { index: i, rgb: colour(i) },
                Colour::Darker(i) => Ink { index: i, rgb: darker(colour(i)) },
            }
        })
        .collect()
}

/// `c`, 35 % towards black.
fn darker(RGBColor(r, g, b): RGBColor) -> RGBColor {
    let darken = |c: u8| (f64::from(c) * 0.65).round() as u8;
    RGBColor(darken(r), darken(g), darken(b))
}

#[cfg(test)]
mod tests {
    use super::super::backend::PALETTE;
    use super::super::figure::Series;
    use super::*;

    #[test]
    fn dashed_and_dotted_series_take_the_colours_of_the_solid_ones_by_rank() {
        let styles = [Style::Solid, Style::Solid, Style::Dashed, Style::Dotted, Style::Dashed, Style::Solid];
        let panel = Panel::new("p", "x", "y", styles.iter().map(|&s| Series::new("s", vec![], vec![]).with_style(s)).collect());
        let rgb: Vec<RGBColor> = series_colours(&panel).iter().map(|i| i.rgb).collect();
        assert_eq!(rgb, [PALETTE[0], PALETTE[1], PALETTE[0], PALETTE[0], PALETTE[1], PALETTE[2]]);
    }

    #[test]
    fn a_named_colour_overrides_the_rank() {
        let panel = Panel::new(
            "p",
            "x",
            "y",
            vec![
                Series::new("a", vec![], vec![]).with_colour(Colour::Palette(3)),
                Series::new("b", vec![], vec![]).with_colour(Colour::Darker(3)).with_style(Style::Dashed),
            ],
        );
        let RGBColor(r, g, b) = PALETTE[3];
        let dark = |c: u8| (f64::from(c) * 0.65).round() as u8;
        assert_eq!(series_colours(&panel), [Ink { index: 3, rgb: PALETTE[3] }, Ink { index: 3, rgb: RGBColor(dark(r), dark(g), dark(b)) }]);
    }
}

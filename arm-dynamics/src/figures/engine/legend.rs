//! The legend: which entries a panel (or a figure) names, and their strip of keys and labels,
//! in as many equal columns as fit the width, the rows balanced, centred. It sits in a strip of
//! its own (under a panel's title, or under the figure's), so it never covers a curve.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::backend::FAMILY;
use super::figure::{Panel, Style};
use super::layout::{BAND_SHADE, Layout, series_colours};

/// What a legend entry's key shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// A short piece of a series' line.
    Line {
        /// Solid, dashed or dotted.
        style: Style,
        /// Its colour.
        colour: RGBColor,
    },
    /// A shaded band with its edges.
    Band {
        /// The colour of its edges.
        colour: RGBColor,
    },
}

impl Key {
    /// The key's colour.
    pub fn colour(&self) -> RGBColor {
        match *self {
            Key::Line { colour, .. } | Key::Band { colour } => colour,
        }
    }
}

/// One entry: its key and its text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The text (a series' or a band's label).
    pub text: String,
    /// The key.
    pub key: Key,
}

/// The entries of a panel with the palette index of each: per series its line, then its band
/// if it has one with finite ends.
fn indexed(panel: &Panel) -> Vec<(usize, Entry)> {
    let mut entries = Vec::new();
    for (s, ink) in panel.series.iter().zip(series_colours(panel)) {
        entries.push((ink.index, Entry { text: s.label.clone(), key: Key::Line { style: s.style, colour: ink.rgb } }));
        if let Some(band) = s.band.as_ref().filter(|b| b.from.is_finite() && b.to.is_finite()) {
            entries.push((ink.index, Entry { text: band.label.clone(), key: Key::Band { colour: ink.rgb } }));
        }
    }
    entries
}

/// A panel's own legend, in the order of its series.
pub fn panel_entries(panel: &Panel) -> Vec<Entry> {
    indexed(panel).into_iter().map(|(_, e)| e).collect()
}

/// The legend of panels that share one: every distinct entry, ordered by colour (lines before
/// bands, otherwise in order of appearance), so that a measurement, its fit and its band stand
/// together.
pub fn shared_entries(panels: &[Panel]) -> Vec<Entry> {
    let mut all: Vec<(usize, Entry)> = Vec::new();
    for (index, entry) in panels.iter().flat_map(indexed) {
        if !all.iter().any(|(_, e)| *e == entry) {
            all.push((index, entry));
        }
    }
    all.sort_by_key(|(index, e)| (*index, matches!(e.key, Key::Band { .. })));
    all.into_iter().map(|(_, e)| e).collect()
}

/// A legend laid out for the width of its area.
pub struct Strip<'a> {
    layout: Layout,
    font: TextStyle<'static>,
    entries: &'a [Entry],
    /// The width of a column, the number of columns, the x of the first [px].
    column: i32,
    columns: usize,
    left: i32,
    key_width: i32,
    key_gap: i32,
}

impl<'a> Strip<'a> {
    /// Measures the entries and lays them out over the width of `area` (shrunk to it if not even
    /// one entry fits).
    pub fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        entries: &'a [Entry],
        layout: Layout,
    ) -> Result<Self, DrawingAreaErrorKind<DB::ErrorType>> {
        let width = area.dim_in_pixel().0 as i32;
        let mut font = layout.font(Layout::LEGEND_FONT);
        let (mut key_width, mut key_gap, mut gap) =
            (layout.px(Layout::KEY_WIDTH) as i32, layout.px(Layout::KEY_GAP) as i32, layout.px(Layout::ENTRY_GAP) as i32);
        let mut widest = 0;
        for e in entries {
            widest = widest.max(area.estimate_text_size(&e.text, &font)?.0 as i32);
        }
        let mut column = key_width + key_gap + widest + gap;
        if column - gap > width {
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
        Ok(Strip { layout, font: font.pos(Pos::new(HPos::Left, VPos::Center)), entries, column, columns, left, key_width, key_gap })
    }

    fn row_height(&self) -> u32 {
        (self.font.font.get_size() * 1.5).round() as u32
    }

    /// The rows and a little space below (nothing for no entries).
    pub fn height(&self) -> u32 {
        if self.entries.is_empty() {
            return 0;
        }
        let rows = self.entries.len().div_ceil(self.columns) as u32;
        self.row_height() * rows + self.layout.px(4.0)
    }

    /// Draws the entries onto `area` (the strip, [`height`](Strip::height) high).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let row_h = self.row_height() as i32;
        let l = self.layout;
        for (i, e) in self.entries.iter().enumerate() {
            let (row, column) = ((i / self.columns) as i32, (i % self.columns) as i32);
            let (x, y) = (self.left + column * self.column, row_h / 2 + row * row_h);
            let key = vec![(x, y), (x + self.key_width, y)];
            match e.key {
                Key::Line { style, colour } => match l.dashes(style) {
                    None => area.draw(&PathElement::new(key, l.line(colour)))?,
                    Some((dash, gap)) => area.draw(&DashedPathElement::new(key, dash, gap, l.line(colour)))?,
                },
                Key::Band { colour } => {
                    let half = l.px(7.0) as i32;
                    area.draw(&Rectangle::new([(x, y - half), (x + self.key_width, y + half)], BAND_SHADE.filled()))?;
                    for edge in [x, x + self.key_width] {
                        area.draw(&PathElement::new(vec![(edge, y - half), (edge, y + half)], l.band_edge(colour)))?;
                    }
                }
            }
            area.draw_text(&e.text, &self.font, (x + self.key_width + self.key_gap, y))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::backend::PALETTE;
    use super::super::figure::{Band, Colour, Series};
    use super::*;

    fn line(text: &str, style: Style, colour: RGBColor) -> Entry {
        Entry { text: text.into(), key: Key::Line { style, colour } }
    }

    #[test]
    fn a_panel_names_its_series_in_order_and_their_bands() {
        let band = Band { label: "fit band 1–2 Hz".into(), from: 1.0, to: 2.0 };
        let s = |l: &str| Series::new(l, vec![], vec![]);
        let panel = Panel::new("p", "x", "y", vec![s("a").with_band(band.clone()), s("b"), s("c").with_style(Style::Dashed)]);
        assert_eq!(
            panel_entries(&panel),
            [
                line("a", Style::Solid, PALETTE[0]),
                Entry { text: band.label.clone(), key: Key::Band { colour: PALETTE[0] } },
                line("b", Style::Solid, PALETTE[1]),
                line("c", Style::Dashed, PALETTE[0]),
            ]
        );
        let open = Panel::new("p", "x", "y", vec![s("a").with_band(Band { from: f64::NAN, ..band })]);
        assert_eq!(panel_entries(&open).len(), 1, "a band without finite ends is not named");
    }

    #[test]
    fn a_shared_legend_groups_by_colour_once_each() {
        let s = |l: &str, i| Series::new(l, vec![], vec![]).with_colour(Colour::Palette(i));
        let band = |l: &str| Band { label: l.into(), from: 1.0, to: 2.0 };
        let gain = Panel::new(
            "gain",
            "f",
            "g",
            vec![
                s("0 measured", 0).with_band(band("band 0")),
                s("1 measured", 1).with_band(band("band 1")),
                s("0 fit", 0).with_style(Style::Dashed),
                s("1 fit", 1).with_style(Style::Dashed),
            ],
        );
        let coherence = Panel::new("coherence", "f", "c", vec![s("0 measured", 0).with_band(band("band 0")), s("1 measured", 1)]);
        let texts: Vec<String> = shared_entries(&[gain, coherence]).into_iter().map(|e| e.text).collect();
        assert_eq!(texts, ["0 measured", "0 fit", "band 0", "1 measured", "1 fit", "band 1"]);
    }
}

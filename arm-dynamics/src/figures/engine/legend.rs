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
    /// The palette index of its colour: a shared legend gives each a row of its own.
    pub group: usize,
}

/// A panel's own legend, in the order of its series: per series its line, then its band if it
/// has one with finite ends.
pub fn panel_entries(panel: &Panel) -> Vec<Entry> {
    let mut entries = Vec::new();
    for (s, ink) in panel.series.iter().zip(series_colours(panel)) {
        entries.push(Entry { text: s.label.clone(), key: Key::Line { style: s.style, colour: ink.rgb }, group: ink.index });
        if let Some(band) = s.band.as_ref().filter(|b| b.from.is_finite() && b.to.is_finite()) {
            entries.push(Entry { text: band.label.clone(), key: Key::Band { colour: ink.rgb }, group: ink.index });
        }
    }
    entries
}

/// The legend of panels that share one: every distinct entry, ordered by colour (lines before
/// bands, otherwise in order of appearance), so that a measurement, its fit and its band stand
/// together.
pub fn shared_entries(panels: &[Panel]) -> Vec<Entry> {
    let mut all: Vec<Entry> = Vec::new();
    for entry in panels.iter().flat_map(panel_entries) {
        if !all.contains(&entry) {
            all.push(entry);
        }
    }
    all.sort_by_key(|e| (e.group, matches!(e.key, Key::Band { .. })));
    all
}

/// A legend laid out for the width of its area.
pub struct Strip<'a> {
    layout: Layout,
    font: TextStyle<'static>,
    entries: &'a [Entry],
    /// Each entry's row and column.
    cells: Vec<(usize, usize)>,
    /// The width of a column and the x of the first [px].
    column: i32,
    left: i32,
    key_width: i32,
    key_gap: i32,
}

impl<'a> Strip<'a> {
    /// Measures the entries and lays them out over the width of `area` (shrunk to it if not even
    /// one entry fits): `by_group`, a row per [`Entry::group`] when those rows fit the width;
    /// otherwise in as many equal columns as fit, the rows balanced.
    pub fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        entries: &'a [Entry],
        layout: Layout,
        by_group: bool,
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
        // By group: entry i's row is its group's rank, its column its place in the group.
        let mut grouped = Vec::with_capacity(entries.len());
        for (i, e) in entries.iter().enumerate() {
            let cell = match (i.checked_sub(1).map(|j| &entries[j]), grouped.last()) {
                (Some(previous), Some(&(row, col))) if previous.group == e.group => (row, col + 1),
                (Some(_), Some(&(row, _))) => (row + 1, 0),
                _ => (0, 0),
            };
            grouped.push(cell);
        }
        let group_columns = grouped.iter().map(|&(_, c)| c + 1).max().unwrap_or(1);
        let (cells, columns) = if by_group && group_columns as i32 * column - gap <= width {
            (grouped, group_columns)
        } else {
            let fit = (((width + gap) / column).max(1) as usize).min(entries.len().max(1));
            let rows = entries.len().div_ceil(fit).max(1);
            let columns = entries.len().div_ceil(rows).max(1);
            ((0..entries.len()).map(|i| (i / columns, i % columns)).collect(), columns)
        };
        let total = columns as i32 * column - gap;
        let left = ((width - total) / 2).max(0);
        Ok(Strip { layout, font: font.pos(Pos::new(HPos::Left, VPos::Center)), entries, cells, column, left, key_width, key_gap })
    }

    fn row_height(&self) -> u32 {
        (self.font.font.get_size() * 1.5).round() as u32
    }

    /// The rows and a little space below (nothing for no entries).
    pub fn height(&self) -> u32 {
        match self.cells.iter().map(|&(row, _)| row + 1).max() {
            None => 0,
            Some(rows) => self.row_height() * rows as u32 + self.layout.px(4.0),
        }
    }

    /// Draws the entries onto `area` (the strip, [`height`](Strip::height) high).
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let row_h = self.row_height() as i32;
        let l = self.layout;
        for (e, &(row, column)) in self.entries.iter().zip(&self.cells) {
            let (x, y) = (self.left + column as i32 * self.column, row_h / 2 + row as i32 * row_h);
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

    fn line(text: &str, style: Style, colour: RGBColor, group: usize) -> Entry {
        Entry { text: text.into(), key: Key::Line { style, colour }, group }
    }

    #[test]
    fn a_panel_names_its_series_in_order_and_their_bands() {
        let band = Band { label: "fit band 1–2 Hz".into(), from: 1.0, to: 2.0 };
        let s = |l: &str| Series::new(l, vec![], vec![]);
        let panel = Panel::new("p", "x", "y", vec![s("a").with_band(band.clone()), s("b"), s("c").with_style(Style::Dashed)]);
        assert_eq!(
            panel_entries(&panel),
            [
                line("a", Style::Solid, PALETTE[0], 0),
                Entry { text: band.label.clone(), key: Key::Band { colour: PALETTE[0] }, group: 0 },
                line("b", Style::Solid, PALETTE[1], 1),
                line("c", Style::Dashed, PALETTE[0], 0),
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

    #[test]
    fn a_shared_legend_gives_each_colour_a_row_when_they_fit() {
        super::super::backend::register_font();
        let entries: Vec<Entry> = [(0, "0 measured"), (0, "0 fit"), (0, "band"), (1, "1 measured"), (1, "1 fit"), (2, "2 measured")]
            .into_iter()
            .map(|(g, t)| line(t, Style::Solid, PALETTE[g], g))
            .collect();
        let fig = super::super::figure::Figure {
            name: "f",
            title: String::new(),
            panels: vec![],
            columns: 1,
            size: (1000, 800),
            legend: super::super::figure::LegendPlace::Shared,
        };
        let mut buffer = vec![0u8; 1000 * 100 * 3];
        let area = BitMapBackend::with_buffer(&mut buffer, (1000, 100)).into_drawing_area();
        let strip = Strip::new(&area, &entries, Layout::of(&fig), true).unwrap();
        assert_eq!(strip.cells, [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (2, 0)]);
        let flowing = Strip::new(&area, &entries, Layout::of(&fig), false).unwrap();
        assert_eq!(flowing.cells.iter().map(|c| c.0).max(), Some(1), "two balanced rows of three");
        let mut small = vec![0u8; 300 * 100 * 3];
        let narrow = BitMapBackend::with_buffer(&mut small, (300, 100)).into_drawing_area();
        let squeezed = Strip::new(&narrow, &entries, Layout::of(&fig), true).unwrap();
        assert_eq!(squeezed.cells.iter().map(|c| c.1).max(), Some(0), "one column when a group's row does not fit");
    }
}

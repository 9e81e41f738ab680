//! The backend every figure of the crate is drawn on: the embedded font, the error type, the
//! palette, and the writing of a figure as PNG and SVG, whole or not at all.
//!
//! Everything is pure Rust (plotters): the text is drawn with the DejaVu Sans embedded in the
//! crate ([`register_font`], licence in `assets/DejaVuSans.LICENSE`), so no system font or
//! library is needed. A figure is anything that can draw itself onto a plotters drawing area
//! ([`Drawing`]); [`write_png_svg`] draws it twice, into `<stem>.png` and `<stem>.svg`, each under
//! a temporary name renamed only when both are complete, so a failed plot never leaves a file
//! that looks finished.

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::output::AtomicFile;

/// DejaVu Sans (licence in `assets/DejaVuSans.LICENSE`).
static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// The font family every figure's text asks for; [`register_font`] puts DejaVu Sans behind it.
pub const FAMILY: &str = "sans-serif";

/// Series colours (the Tableau 10 palette), repeated when there are more series ([`colour`]).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The `i`-th colour of [`PALETTE`], cyclically.
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Why a plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be drawn: there is nothing to draw, a series has no finite point or
    /// vectors that differ in length, or the figure is too small for its labels.
    #[error("cannot draw {path}: {reason}")]
    Data {
        /// The file that was to be drawn.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// plotters failed while drawing or encoding the image.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The file that was being drawn.
        path: PathBuf,
        /// plotters' error.
        message: String,
    },
    /// Writing or renaming a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

impl PlotError {
    /// A [`PlotError::Data`] for the figure of `stem` (named by its PNG, `<stem>.png`).
    pub fn data(stem: &Path, reason: impl Into<String>) -> Self {
        PlotError::Data { path: with_suffix(stem, ".png"), reason: reason.into() }
    }
}

/// Registers the embedded DejaVu Sans as [`FAMILY`] once (std::sync::Once); every drawing
/// function calls it ([`write_png_svg`] does).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded file is a valid TrueType font (the tests draw text with it). Were it not,
        // drawing would fail with plotters' `FontUnavailable`, reported as `PlotError::Draw`.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// `stem` with `suffix` appended (not `with_extension`, which would eat a dot in the stem).
pub fn with_suffix(stem: &Path, suffix: &str) -> PathBuf {
    let mut name = OsString::from(stem.as_os_str());
    name.push(suffix);
    PathBuf::from(name)
}

/// A figure that can be drawn on any plotters backend (the PNG's and the SVG's).
pub trait Drawing {
    /// The figure's size \[px\].
    fn size(&self) -> (u32, u32);

    /// Draws the whole figure onto `root` (which has [`size`](Drawing::size)).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Draws `drawing` into `<stem>.png` and `<stem>.svg` and returns the two paths.
///
/// The SVG is written through `<stem>.svg.partial`; the PNG through `<stem>.partial.png`
/// (plotters' encoder picks the format from the extension, so that name has to end in `.png`).
/// Each is renamed to its final name once both are drawn, and removed on error.
pub fn write_png_svg(stem: &Path, drawing: &impl Drawing) -> Result<[PathBuf; 2], PlotError> {
    register_font();
    let png = with_suffix(stem, ".png");
    let svg = with_suffix(stem, ".svg");
    let partial_png = with_suffix(stem, ".partial.png");
    let written = (|| {
        draw_png(drawing, &partial_png).map_err(|message| PlotError::Draw { path: png.clone(), message })?;
        let svg_file = write_svg(drawing, &svg)?;
        std::fs::rename(&partial_png, &png).map_err(|source| PlotError::Io { path: png.clone(), source })?;
        svg_file.commit().map_err(|source| PlotError::Io { path: svg.clone(), source })
    })();
    if written.is_err() {
        // Best effort (the files may not exist): the error being reported is the one that matters.
        let _ = std::fs::remove_file(&partial_png);
        let _ = std::fs::remove_file(with_suffix(stem, ".svg.partial"));
    }
    written.map(|()| [png, svg])
}

/// Draws the figure into a PNG file at `path`. (On error plotters still saves what it has when
/// the backend is dropped; the caller removes that file.)
fn draw_png(drawing: &impl Drawing, path: &Path) -> Result<(), String> {
    let root = BitMapBackend::new(path, drawing.size()).into_drawing_area();
    drawing.draw(&root).and_then(|()| root.present()).map_err(|e| e.to_string())
}

/// Draws the figure as SVG and writes it to `<path>.partial`, to be committed by the caller.
fn write_svg(drawing: &impl Drawing, path: &Path) -> Result<AtomicFile, PlotError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, drawing.size()).into_drawing_area();
        drawing
            .draw(&root)
            .and_then(|()| root.present())
            .map_err(|e| PlotError::Draw { path: path.to_path_buf(), message: e.to_string() })?;
    }
    let io = |source| PlotError::Io { path: path.to_path_buf(), source };
    let mut file = AtomicFile::create(path).map_err(io)?;
    file.write_all(text.as_bytes()).map_err(io)?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    use test_support::{clean, files_in, scratch};

    /// A line in the first colour and a line of text.
    struct Sample;

    impl Drawing for Sample {
        fn size(&self) -> (u32, u32) {
            (400, 200)
        }

        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
            root.fill(&WHITE)?;
            root.draw(&PathElement::new(vec![(20, 150), (380, 150)], colour(0).stroke_width(3)))?;
            let font = TextStyle::from((FAMILY, 30.0).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
            root.draw_text("Ag −60°", &font, (20, 60))
        }
    }

    /// The one test that looks at pixels: the backend writes both files whole, the embedded font
    /// draws text, and what is drawn lands in the image.
    #[test]
    fn the_png_and_the_svg_are_written_whole_with_the_embedded_font() {
        let dir = scratch("backend", "sample");
        let [png, svg] = write_png_svg(&dir.join("run.v2"), &Sample).unwrap();
        assert_eq!((png.clone(), svg.clone()), (dir.join("run.v2.png"), dir.join("run.v2.svg")), "a dot in the stem is kept");
        assert_eq!(files_in(&dir), ["run.v2.png", "run.v2.svg"], "no partial file is left");
        let image = image::load_from_memory_with_format(&std::fs::read(&png).unwrap(), image::ImageFormat::Png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), (400, 200));
        let c = colour(0);
        let line = (20..380).filter(|&x| (148..=152).any(|y| image.get_pixel(x, y).0 == [c.0, c.1, c.2])).count();
        assert!(line > 350, "the line: {line} columns");
        // The text: dark glyph pixels in its band, none elsewhere above the line.
        let dark = |ys: std::ops::Range<u32>| {
            ys.flat_map(|y| (0..400).map(move |x| (x, y))).filter(|&(x, y)| image.get_pixel(x, y).0[0] < 100).count()
        };
        assert!(dark(40..80) > 300 && dark(0..30) == 0, "glyphs: {} in the text's band", dark(40..80));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>") && text.contains("Ag −60°"), "{text}");
        assert_eq!(colour(12), PALETTE[2]);
        clean(&dir);
    }

    #[test]
    fn a_failed_drawing_leaves_no_file() {
        let dir = scratch("backend", "missing");
        let err = write_png_svg(&dir.join("no-such-folder").join("x"), &Sample).unwrap_err();
        assert!(err.to_string().contains("no-such-folder/x.png"), "{err}");
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }
}

/// What the drawing modules' tests share: a scratch folder per test, its
/// cleaning, and the names in it.
#[cfg(test)]
pub(crate) mod test_support {
    use std::path::{Path, PathBuf};

    /// A fresh folder `arm-dynamics-<module>-<test>-<pid>` under the system's temp dir. Removed by
    /// [`clean`] when the test passes, unless `ARM_DYNAMICS_KEEP_PLOTS` is set (to look at the figures).
    pub(crate) fn scratch(module: &str, test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("arm-dynamics-{module}-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Removes `dir` unless `ARM_DYNAMICS_KEEP_PLOTS` is set.
    pub(crate) fn clean(dir: &Path) {
        if std::env::var_os("ARM_DYNAMICS_KEEP_PLOTS").is_none() {
            std::fs::remove_dir_all(dir).unwrap();
        }
    }

    /// The names of the files in `dir`, sorted.
    pub(crate) fn files_in(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }
}

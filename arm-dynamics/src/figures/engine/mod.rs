//! The one chart engine every figure of the crate is drawn with, in the parts plotters' own
//! examples build a chart from:
//!
//! - [`figure`]: what a chart is, as data (figure, panels, series, bands, scales, legend place);
//! - [`axis`]: the axes found from the data (linear, stepped, fixed, logarithmic) and their labels;
//! - [`layout`]: the sizes, fonts and pens, scaled with the figure;
//! - [`legend`]: the entries a legend names and their strip;
//! - [`render`]: what a figure shows ([`shown`]) and its drawing ([`draw`]);
//! - [`backend`]: the embedded font, the palette, and the PNG and SVG written whole or not at all.
//!
//! The thesis's charts ([`super::sweep`], [`super::dynamics`]) and the Bode plots
//! ([`super::bode`]) are all [`Figure`]s; the picture of the arms ([`super::arm3d`]), a scene
//! rather than a chart, shares the backend and the palette.

pub mod axis;
pub mod backend;
pub mod figure;
pub mod layout;
pub mod legend;
pub mod render;

pub use axis::{Axis, Scale, format_tick};
pub use backend::{PALETTE, PlotError, colour};
pub use figure::{Band, Colour, Figure, LegendPlace, Panel, Series, Style};
pub use legend::{Entry, Key};
pub use render::{Curve, PanelShown, Shown, draw, draw_at, plot_areas, shown};

//! The Bode plot of the arm admittance (spec §7; thesis figure 15 and figures B-13…B-20 of appendix B-2), as a
//! figure of the one chart engine, and the `frf` command's files with their plots.
//!
//! An engineer who tunes steering feel reads the identification off this figure: where the
//! measured admittance H_adm = ω̂/T̂ of the arm on the wheel has its resonance, how well the
//! inertia–spring–damper model fits it, and over which band the estimate can be trusted. So it
//! shows, for one or more frequency responses ([`BodeSeries`], one colour each), three stacked
//! panels over a logarithmic frequency axis:
//!
//! 1. the gain |H_adm| in dB re 1 rad/(N·m·s) (ticks in 1, 2, 5 × 10^k dB, at least 10 dB),
//! 2. the phase in degrees (ticks in 15°, 30°, 45°, 90° or 180°, at least 90°),
//! 3. the coherence γ² (0…1) that says where the H1 estimate is reliable,
//!
//! with the measurement as a solid line, the fitted model dashed in a darker shade of the same
//! colour (drawn over every measurement), the band the fit used shaded with its edges in the
//! series' colour, and one legend under the title ("`<label> measured`", "`<label> fit`",
//! "fit band …").
//!
//! The identification computes ([`crate::identify`]); this module plots what it computed.

use std::path::{Path, PathBuf};

use super::engine::{self, Band, Colour, Figure, LegendPlace, Panel, PlotError, Scale, Series, Style};
use crate::identify::fit::FitOptions;
use crate::identify::log::Log;
use crate::identify::welch::WelchOptions;
use crate::identify::{self, BodeSeries, Identification, IdentifyError};

/// The figure size \[px\] (three panels of 1200 × 330 px under the title and the legend).
pub const SIZE: (u32, u32) = (1200, 1100);

/// The frequency axis' description.
const FREQUENCY: &str = "Frequency [Hz]";

/// The gain in dB: ticks at 1, 2, 5 × 10^k, at least 10 dB shown.
const GAIN: Scale = Scale::Steps { steps: &[1.0, 2.0, 5.0], min_span: 10.0 };

/// The phase in degrees: ticks at the angles one reads a phase by, at least 90° shown.
const PHASE: Scale = Scale::Steps { steps: &[15.0, 30.0, 45.0, 90.0, 180.0], min_span: 90.0 };

/// The coherence, 0…1, with room above 1 for the curve that touches it.
const COHERENCE: Scale = Scale::Fixed { lo: 0.0, hi: 1.05, step: 0.2 };

/// The Bode figure of `series` (one colour each, in order) titled `title`; `name` is its file
/// stem.
pub fn figure(name: &'static str, title: impl Into<String>, series: &[BodeSeries]) -> Figure {
    let measured = |values: fn(&BodeSeries) -> &Vec<f64>| {
        series.iter().enumerate().map(move |(i, s)| {
            let curve = Series::new(format!("{} measured", s.label), s.freq.clone(), values(s).clone()).with_colour(Colour::Palette(i));
            match s.band.filter(|(a, b)| a.is_finite() && b.is_finite()) {
                Some((from, to)) => {
                    curve.with_band(Band { label: format!("fit band {}–{} Hz", format_2sig(from), format_2sig(to)), from, to })
                }
                None => curve,
            }
        })
    };
    let fits = |values: fn(&BodeSeries) -> Option<&Vec<f64>>| {
        series.iter().enumerate().filter_map(move |(i, s)| {
            let model = values(s)?;
            Some(
                Series::new(format!("{} fit", s.label), s.freq.clone(), model.clone())
                    .with_style(Style::Dashed)
                    .with_colour(Colour::Darker(i)),
            )
        })
    };
    let panel = |title: &str, y_label: &str, scale: Scale, curves: Vec<Series>| {
        Panel::new(title, FREQUENCY, y_label, curves).with_scales(Scale::Log, scale)
    };
    Figure {
        name,
        title: title.into(),
        panels: vec![
            panel(
                "Gain of H_adm",
                "|H_adm| [dB re 1 rad/(N·m·s)]",
                GAIN,
                measured(|s| &s.gain_db).chain(fits(|s| s.model_gain_db.as_ref())).collect(),
            ),
            panel(
                "Phase of H_adm",
                "Phase of H_adm [°]",
                PHASE,
                measured(|s| &s.phase_deg).chain(fits(|s| s.model_phase_deg.as_ref())).collect(),
            ),
            panel("Coherence of the H1 estimate", "Coherence γ² [–]", COHERENCE, measured(|s| &s.coherence).collect()),
        ],
        columns: 1,
        size: SIZE,
        legend: LegendPlace::Shared,
    }
}

/// Draws the Bode figure of `series` into `<stem>.png` and `<stem>.svg` and returns the two paths.
pub fn draw(stem: &Path, title: &str, series: &[BodeSeries]) -> Result<[PathBuf; 2], PlotError> {
    engine::draw_at(stem, &figure("bode", title, series))
}

/// The highest frequency a Bode plot of an identification over `options.band` shows \[Hz\]: a
/// quarter above the band (or 20 Hz), so that the fit's edge is seen.
pub fn f_max(options: &FitOptions) -> f64 {
    options.band.1.max(20.0) * 1.25
}

/// What the `frf` command writes: [`identify::write_tables`] (per log `<stem>_frf.csv` and
/// `<stem>_fit.json`, with `pooled` those of the pooled fit, with several logs `fits.csv`), and
/// the Bode plots of what it identified: per log `<stem>_bode.png`/`.svg`, for the pooled fit
/// `pooled_bode.png`/`.svg`, with several logs `bode_all.png`/`.svg` (the logs in order of SWA).
/// Returns the identifications (the pooled fit last) and the files, each log's tables followed
/// by its plot.
pub fn write_identification(
    logs: &[Log],
    welch: &WelchOptions,
    options: &FitOptions,
    pooled: bool,
    dir: &Path,
) -> Result<(Vec<Identification>, Vec<PathBuf>), IdentifyError> {
    let tables = identify::write_tables(logs, welch, options, pooled, dir)?;
    let write_err = |path: &Path, e: &PlotError| IdentifyError::Write { path: path.display().to_string(), error: e.to_string() };
    let f_max = f_max(options);
    let mut files = Vec::with_capacity(tables.files.len() + 2 * logs.len() + 4);
    let mut tables_files = tables.files.into_iter();
    let each =
        tables.results.iter().zip(tables.stems.iter().cloned()).chain(tables.pooled.iter().map(|p| (p, identify::POOLED.to_owned())));
    for (id, stem) in each {
        files.extend(tables_files.by_ref().take(2));
        let label = id.swa_deg.map_or_else(|| stem.clone(), |a| format!("SWA {a:.0}°"));
        let plot_stem = dir.join(format!("{stem}_bode"));
        let plot =
            draw(&plot_stem, &format!("Arm admittance H_adm: {stem}"), &[id.bode(&label, f_max)]).map_err(|e| write_err(&plot_stem, &e))?;
        files.extend(plot);
    }
    files.extend(tables_files);
    if tables.results.len() > 1 {
        let series: Vec<BodeSeries> = tables
            .by_swa
            .iter()
            .map(|&i| {
                let id = &tables.results[i];
                let label = id.swa_deg.map_or_else(|| id.source.clone(), |a| format!("SWA {a:.0}°"));
                id.bode(&label, f_max)
            })
            .collect();
        let stem = dir.join("bode_all");
        files.extend(draw(&stem, "Arm admittance H_adm against SWA", &series).map_err(|e| write_err(&stem, &e))?);
    }
    let mut results = tables.results;
    results.extend(tables.pooled);
    Ok((results, files))
}

/// `v` to two significant digits, for the band in the legend ("0.49", "7.8", "12").
fn format_2sig(v: f64) -> String {
    let digits = (1 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{v:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::engine::backend::test_support::{clean, files_in, scratch};
    use crate::figures::engine::{Key, PALETTE, shown};

    /// H_adm(jω) = jω / (c − J ω² + j b ω): gain [dB] and phase [deg] at `f` [Hz].
    fn admittance(j: f64, b: f64, c: f64, f: f64) -> (f64, f64) {
        let w = std::f64::consts::TAU * f;
        let (re, im) = (c - j * w * w, b * w);
        (20.0 * (w / re.hypot(im)).log10(), 90.0 - im.atan2(re).to_degrees())
    }

    /// The inertia–spring–damper over 0.3…20 Hz with a DC bin, "measured" as the model plus a
    /// ripple, fitted exactly over 0.5…8 Hz.
    fn sample(label: &str, (j, b, c): (f64, f64, f64)) -> BodeSeries {
        let n = 200;
        let freq: Vec<f64> = std::iter::once(0.0).chain((0..n).map(|i| 0.3 * (20.0f64 / 0.3).powf(i as f64 / (n - 1) as f64))).collect();
        let model: Vec<(f64, f64)> = freq.iter().map(|&f| admittance(j, b, c, f)).collect();
        BodeSeries {
            label: label.into(),
            gain_db: model.iter().enumerate().map(|(i, m)| m.0 + 0.5 * (i as f64).sin()).collect(),
            phase_deg: model.iter().enumerate().map(|(i, m)| m.1 + 2.0 * (i as f64).cos()).collect(),
            coherence: freq.iter().map(|&f| (0.97 - 0.45 * (-f / 0.35).exp()).clamp(0.0, 1.0)).collect(),
            model_gain_db: Some(model.iter().map(|m| m.0).collect()),
            model_phase_deg: Some(model.iter().map(|m| m.1).collect()),
            band: Some((0.48828125, 7.8125)),
            freq,
        }
    }

    fn two_settings() -> Vec<BodeSeries> {
        vec![sample("SWA 0°", (0.106, 0.35, 7.3)), sample("SWA 45°", (0.10, 0.59, 11.4))]
    }

    #[test]
    fn the_figure_shows_gain_phase_and_coherence_over_log_frequency() {
        let series = two_settings();
        let fig = figure("bode", "Arm admittance", &series);
        let shown = shown(&fig).unwrap();
        let legend: Vec<&str> = shown.legend.iter().map(|e| e.text.as_str()).collect();
        assert_eq!(
            legend,
            ["SWA 0° measured", "SWA 0° fit", "fit band 0.49–7.8 Hz", "SWA 45° measured", "SWA 45° fit", "fit band 0.49–7.8 Hz"]
        );
        assert_eq!(
            (shown.legend[2].key.colour(), shown.legend[5].key.colour()),
            (PALETTE[0], PALETTE[1]),
            "each band in its series' colour"
        );
        assert_eq!(shown.legend[1].key, shown.panels[0].curves[2].key, "the fit's key is its curve's line");
        assert!(matches!(shown.legend[1].key, Key::Line { style: Style::Dashed, colour } if colour != PALETTE[0]), "darker");
        for (p, y_label) in shown.panels.iter().zip(["|H_adm| [dB re 1 rad/(N·m·s)]", "Phase of H_adm [°]", "Coherence γ² [–]"]) {
            assert_eq!((p.x_label.as_str(), p.y_label.as_str(), p.x.log), (FREQUENCY, y_label, true));
            assert!(p.legend.is_empty(), "one legend for the figure");
            assert_eq!(p.x.labels(), ["0.5", "1", "2", "5", "10", "20"]);
            assert_eq!(p.bands, [(0.48828125, 7.8125)], "the two equal bands shaded once");
            // The DC bin cannot sit on the log axis: each measured curve is the other 200 points.
            let curve = &p.curves[0];
            assert_eq!(curve.runs.len(), 1);
            assert_eq!(curve.runs[0].iter().map(|pt| pt.0).collect::<Vec<_>>(), series[0].freq[1..]);
        }
        let [gain, phase, coherence] = [&shown.panels[0], &shown.panels[1], &shown.panels[2]];
        assert_eq!(
            gain.curves.iter().map(|c| c.label.as_str()).collect::<Vec<_>>(),
            ["SWA 0° measured", "SWA 45° measured", "SWA 0° fit", "SWA 45° fit"]
        );
        assert_eq!(gain.curves[3].runs[0].iter().map(|pt| pt.1).collect::<Vec<_>>(), series[1].model_gain_db.as_ref().unwrap()[1..]);
        assert_eq!(phase.curves[1].runs[0].iter().map(|pt| pt.1).collect::<Vec<_>>(), series[1].phase_deg[1..]);
        assert_eq!(coherence.curves.len(), 2, "no fit of the coherence");
        // The axes in their units' steps, around the data.
        let step = |a: &engine::Axis| a.step.unwrap();
        assert!(step(&phase.y) % 15.0 == 0.0 && phase.y.range.start <= -90.0 && phase.y.range.end >= 90.0, "{:?}", phase.y);
        assert!(step(&gain.y) % 1.0 == 0.0 && gain.y.range.end - gain.y.range.start >= 10.0, "{:?}", gain.y);
        assert_eq!((coherence.y.range.clone(), coherence.y.labels().last().unwrap().as_str()), (0.0..1.05, "1.0"));
        assert_eq!(gain.curves[0].key.colour(), PALETTE[0]);
    }

    #[test]
    fn a_series_without_a_fit_or_a_band_shows_its_measurement_alone() {
        let mut s = sample("gappy", (0.106, 0.35, 7.3));
        s.gain_db[100] = f64::NAN;
        s.model_gain_db = None;
        s.model_phase_deg = None;
        s.band = None;
        let shown = shown(&figure("bode", "gaps", &[s])).unwrap();
        assert_eq!(shown.legend.iter().map(|e| e.text.as_str()).collect::<Vec<_>>(), ["gappy measured"]);
        let gain = &shown.panels[0];
        assert_eq!(gain.curves.len(), 1);
        assert_eq!(gain.curves[0].runs.iter().map(Vec::len).collect::<Vec<_>>(), [99, 100], "the gap breaks the line");
        assert!(gain.bands.is_empty() && gain.curves[0].band_edges.is_empty());
    }

    #[test]
    fn bad_series_are_errors_and_leave_no_file() {
        let dir = scratch("bode", "bad");
        let err = draw(&dir.join("bode"), "nothing", &[]).unwrap_err();
        assert!(matches!(err, PlotError::Data { .. }), "{err}");
        assert!(err.to_string().contains("bode.png") && err.to_string().contains("has no series"), "{err}");
        let mut short = sample("short", (0.106, 0.35, 7.3));
        short.model_phase_deg.as_mut().unwrap().pop();
        let err = draw(&dir.join("bode"), "lengths", &[short]).unwrap_err();
        assert!(err.to_string().contains("series `short fit` of panel `Phase of H_adm` has 201 x values but 200 y values"), "{err}");
        let mut negative = sample("broken", (0.106, 0.35, 7.3));
        negative.freq.iter_mut().for_each(|f| *f = -f.abs());
        let err = draw(&dir.join("bode"), "broken", &[negative]).unwrap_err();
        assert!(err.to_string().contains("`broken measured` of panel `Gain of H_adm` has no finite point with x > 0"), "{err}");
        let missing = dir.join("no-such-folder").join("bode");
        assert!(draw(&missing, "missing", &two_settings()).unwrap_err().to_string().contains("no-such-folder/bode.png"));
        assert!(files_in(&dir).is_empty());
        clean(&dir);
    }

    #[test]
    fn band_limits_have_two_digits() {
        assert_eq!([format_2sig(0.48828125), format_2sig(7.8125), format_2sig(12.5)], ["0.49", "7.8", "12"]);
        assert_eq!(f_max(&FitOptions::default()), 25.0);
    }
}

//! The redundant arm models (issue 14): the eigenfrequency √(c_arm/J_tot)/2π
//! against SWA for each arm model side by side, and the figures of one model
//! that `driver-arm figures --model NAME` draws — what `driver-arm sweep` and
//! `stiffness --model NAME` write.
//!
//! | function | thesis | what it shows |
//! |---|---|---|
//! | [`stiffness_variants`] | figure 15's f_n | f_n over SWA of the eight-hinge arm, the free abductions, the wrists, the girdle and both |
//! | [`joint_angles`] | A-10, A-12, A-14 | a redundant model's every joint angle over SWA, a panel per shoulder setting |
//! | [`joint_torques`] | A-45…A-50 | its joint torques (spec §5) over SWA, a panel per setting |
//! | [`stiffness()`] | figure 15 | its J_arm, b_arm, c_arm and f_n over SWA, the three settings in each panel |
//!
//! A model's figures are written as `<name>_<model>.png` and `.svg`
//! (`joint_angles_girdle.png`), so that they sit beside the eight-hinge
//! model's in one folder.

use std::path::Path;

use super::dynamics::admittance_panels;
use super::engine::{self, Figure, LegendPlace, Panel, Series, Style, format_tick};
use super::sweep::LEFT;
use super::sweep::{SWA, setting_name};
use super::{Drawn, FigureError, SweepRange};
use crate::experiments::rig::Rig;
use crate::experiments::stiffness::{self, StiffnessRow};
use crate::experiments::study::SETTINGS;
use crate::experiments::variant_study::Model;
use crate::experiments::variants::{NewJoints, Variant, VariantSweep};
use crate::model::generated::COORDINATES;
use crate::model::params::Params;
use crate::model::redundant::PostureLaw;

/// The models drawn, with their panel titles.
const MODELS: [(Option<Variant>, &str); 5] = [
    (None, "eight hinges (the thesis's)"),
    (Some(Variant::FreeAbduction), "free abductions"),
    (Some(Variant::Wrist), "free abductions, wrists"),
    (Some(Variant::Girdle), "free abductions, shoulder girdle"),
    (Some(Variant::WristGirdle), "free abductions, wrists and girdle"),
];

/// The figures of one redundant model, in the order they are drawn (the `--only` names with `--model`).
pub const NAMES: [&str; 4] = ["joint_angles", "joint_torques", "stiffness", "stiffness_variants"];

/// The solved rows of one model's table at the default springs, and how many angles have none.
fn rows(params: &Params, model: Option<Variant>, grid: &[f64]) -> (Vec<StiffnessRow>, usize) {
    let rig = Rig::default();
    match model {
        None => {
            let t = stiffness::table(params, &rig, grid);
            let failed = t.iter().filter(|r| r.is_err()).count();
            (t.into_iter().flatten().collect(), failed)
        }
        Some(v) => match v.csv(params, &rig, &NewJoints::default(), grid, PostureLaw::Equilibrium) {
            Ok(csv) => (csv.solved, csv.failures.len()),
            Err(_) => (Vec::new(), grid.len() * SETTINGS.len()),
        },
    }
}

/// f_n against SWA, a panel per model, the three settings in each.
pub fn stiffness_variants(params: &Params, from: f64, to: f64, step: f64) -> Figure {
    let grid = solver::sweep::grid(from, to, step);
    let mut panels = Vec::new();
    let mut missing = Vec::new();
    for (model, title) in MODELS {
        let (rows, failed) = rows(params, model, &grid);
        if failed > 0 {
            missing.push(format!("{failed} of {} angles for {title}", grid.len() * SETTINGS.len()));
        }
        let mut panel = Panel::new(title, "SWA [deg]", "f_n [Hz]", Vec::new());
        for setting in SETTINGS {
            let mine: Vec<&StiffnessRow> = rows.iter().filter(|r| r.setting == setting).collect();
            let label = format!("α1 = {}°, α4 = {}°", format_tick(setting.0), format_tick(setting.1));
            let (x, y) = (mine.iter().map(|r| r.admittance.swa_deg).collect(), mine.iter().map(|r| r.admittance.f_n).collect());
            panel.series.push(Series::new(label, x, y).with_gaps(1.5 * step));
        }
        panels.push(panel);
    }
    let note = if missing.is_empty() { String::new() } else { format!(" (left out: {})", missing.join("; ")) };
    Figure {
        name: "stiffness_variants",
        title: format!("The arm at the wheel for each arm model: the eigenfrequency against SWA, default springs, no preload{note}"),
        panels,
        columns: 3,
        size: (2100, 1200),
        legend: LegendPlace::PerPanel,
    }
}

/// The title of a redundant model in the figures.
fn title(variant: Variant) -> &'static str {
    MODELS.iter().find(|(m, _)| *m == Some(variant)).map_or("", |(_, t)| t)
}

/// A shoulder setting (α1, α4 of the rest posture \[deg\]) and a redundant model's sweep at it.
pub type SettingSweep = ((f64, f64), VariantSweep);

/// The sweeps of a redundant model over `range` for the three settings.
fn sweeps(model: &Model, params: &Params, range: &SweepRange) -> Result<Vec<SettingSweep>, FigureError> {
    let grid = solver::sweep::grid(range.from, range.to, range.step);
    SETTINGS
        .iter()
        .map(|&setting| {
            let p = params.clone().with_shoulders(setting.0, setting.1);
            let found =
                model.variant.sweep(&p, &Rig::default(), &model.joints, &grid, model.law).map_err(|e| FigureError::Model(e.to_string()))?;
            let sweep = found.map_err(|error| FigureError::Posture { setting, error })?;
            if sweep.rows.len() < 2 {
                return Err(FigureError::TooFew { setting, rows: sweep.rows.len() });
            }
            Ok((setting, sweep))
        })
        .collect()
}

/// Whether a coordinate is the left arm's (drawn dashed): the eight-hinge
/// model's left coordinates (α4, β4, β3, γ3) and the new ones, whose names end in `_l`.
fn is_left(name: &str) -> bool {
    name.ends_with("_l") || LEFT.iter().any(|&i| COORDINATES[i] == name)
}

/// A panel per setting with one series per coordinate of `value(row, i)`: the right arm solid, the left dashed.
fn per_setting(sweeps: &[SettingSweep], y: &str, value: impl Fn(&crate::experiments::variants::Posed, usize) -> f64) -> Vec<Panel> {
    sweeps
        .iter()
        .map(|(setting, sweep)| {
            let x: Vec<f64> = sweep.rows.iter().map(|r| r.swa_deg).collect();
            let series = sweep
                .coordinates
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let style = if is_left(name) { Style::Dashed } else { Style::Solid };
                    Series::new(*name, x.clone(), sweep.rows.iter().map(|r| value(r, i)).collect()).with_style(style)
                })
                .collect();
            Panel::new(setting_name(*setting), SWA, y, series)
        })
        .collect()
}

/// `joint_angles` of a redundant model: every coordinate \[deg\] over SWA, a panel per setting.
pub fn joint_angles(variant: Variant, sweeps: &[SettingSweep]) -> Figure {
    Figure {
        name: "joint_angles",
        title: format!("Joint angles over the steering wheel angle, {}: right arm solid, left arm dashed", title(variant)),
        panels: per_setting(sweeps, "Joint angle [deg]", |r, i| r.q[i].to_degrees()),
        columns: 3,
        size: (1800, 760),
        legend: LegendPlace::PerPanel,
    }
}

/// `joint_torques` of a redundant model: spec §5's joint torques [N·m] with the profile's hand loads over SWA.
pub fn joint_torques(variant: Variant, sweeps: &[SettingSweep]) -> Figure {
    Figure {
        name: "joint_torques",
        title: format!("Joint torques over the steering wheel angle, {}: right arm solid, left arm dashed", title(variant)),
        panels: per_setting(sweeps, "Joint torque [N·m]", |r, i| r.tau[i]),
        columns: 3,
        size: (1800, 760),
        legend: LegendPlace::PerPanel,
    }
}

/// `stiffness` of a redundant model: its table's J_arm, b_arm, c_arm and f_n over
/// SWA `from..=to` in `step`, the three settings in each panel (`driver-arm
/// stiffness --model NAME`).
pub fn stiffness(model: &Model, params: &Params, from: f64, to: f64, step: f64) -> Result<Figure, FigureError> {
    let grid = solver::sweep::grid(from, to, step);
    let csv = model.variant.csv(params, &Rig::default(), &model.joints, &grid, model.law).map_err(|e| FigureError::Model(e.to_string()))?;
    let note =
        if csv.failures.is_empty() { String::new() } else { format!(" ({} angles without an equilibrium left out)", csv.failures.len()) };
    Ok(Figure {
        name: "stiffness",
        title: format!("The linearised arm at the wheel, {}, condensed onto the wheel (no preload){note}", title(model.variant)),
        panels: admittance_panels(csv.solved.iter().map(|r| (r.setting, &r.admittance))),
        columns: 2,
        size: (1400, 1000),
        legend: LegendPlace::PerPanel,
    })
}

/// Draws the figures of a redundant model (or only `only`, one of [`NAMES`]) into `dir`.
pub fn run(model: &Model, params: &Params, range: &SweepRange, only: Option<&str>, dir: &Path) -> Result<Drawn, FigureError> {
    if let Some(name) = only {
        if !NAMES.contains(&name) {
            return Err(FigureError::UnknownForModel { name: name.to_owned(), model: model.variant.name() });
        }
    }
    range.check()?;
    model.joints.validate().map_err(FigureError::Model)?;
    std::fs::create_dir_all(dir).map_err(|error| FigureError::Io { path: dir.display().to_string(), error })?;
    let wanted = |name: &str| only.is_none_or(|o| o == name);
    let sweeps = if wanted("joint_angles") || wanted("joint_torques") { sweeps(model, params, range)? } else { Vec::new() };
    let mut files = Vec::new();
    for name in NAMES.into_iter().filter(|n| wanted(n)) {
        let fig = match name {
            "joint_angles" => joint_angles(model.variant, &sweeps),
            "joint_torques" => joint_torques(model.variant, &sweeps),
            "stiffness" => stiffness(model, params, -90.0, 90.0, 5.0)?,
            _ => stiffness_variants(params, -90.0, 90.0, 5.0),
        };
        let stem = dir.join(format!("{}_{}", fig.name, model.variant.name().replace('-', "_")));
        files.extend(engine::draw_at(&stem, &fig)?);
    }
    let unreachable = sweeps
        .iter()
        .filter(|(_, s)| !s.missing.is_empty())
        .map(|(setting, s)| (*setting, s.missing.iter().map(|(a, _)| *a).collect()))
        .collect();
    Ok(Drawn { files, unreachable })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A panel per model, three settings each, every angle of the grid drawn,
    /// and the girdle's f_n at 90° below its f_n at 45° as the table says.
    #[test]
    fn every_model_has_its_panel() {
        let fig = stiffness_variants(&Params::default(), 0.0, 90.0, 45.0);
        assert_eq!(fig.panels.len(), 5);
        for p in &fig.panels {
            assert_eq!(p.series.len(), 3, "{}", p.title);
            assert!(p.series.iter().all(|s| s.x == vec![0.0, 45.0, 90.0]), "{}", p.title);
        }
        let girdle = &fig.panels[3].series[0].y;
        assert!(girdle[2] < girdle[1], "{girdle:?}");
        let eight = &fig.panels[0].series[0].y;
        assert!(eight[2] > eight[1], "{eight:?}");
    }

    /// A redundant model's figures show its sweep and its table: a series per
    /// coordinate and setting with the sweep's angles and torques, the left
    /// arm dashed; the stiffness panels are the CSV's columns.
    #[test]
    fn a_models_figures_show_its_sweep_and_table() {
        let model = Model { variant: Variant::Girdle, joints: NewJoints::default(), law: PostureLaw::Equilibrium };
        let p = Params::default();
        let sweeps = sweeps(&model, &p, &SweepRange { from: -30.0, to: 30.0, step: 30.0 }).unwrap();
        let (angles, torques) = (joint_angles(model.variant, &sweeps), joint_torques(model.variant, &sweeps));
        assert_eq!(angles.panels.len(), 3);
        for ((panel, tpanel), (_, sweep)) in angles.panels.iter().zip(&torques.panels).zip(&sweeps) {
            assert_eq!(panel.series.len(), 12);
            for (i, (s, t)) in panel.series.iter().zip(&tpanel.series).enumerate() {
                assert_eq!(s.label, sweep.coordinates[i]);
                assert_eq!(s.x, vec![-30.0, 0.0, 30.0]);
                assert_eq!(s.y, sweep.rows.iter().map(|r| r.q[i].to_degrees()).collect::<Vec<_>>());
                assert_eq!(t.y, sweep.rows.iter().map(|r| r.tau[i]).collect::<Vec<_>>());
                assert_eq!(
                    s.style == Style::Dashed,
                    s.label.ends_with("_l") || ["alpha4", "beta3", "beta4", "gamma3"].contains(&s.label.as_str())
                );
            }
        }
        let fig = stiffness(&model, &p, 0.0, 90.0, 45.0).unwrap();
        let csv = model.variant.csv(&p, &Rig::default(), &model.joints, &[0.0, 45.0, 90.0], model.law).unwrap();
        let column = csv.header.split(',').position(|h| h == "f_n_hz").unwrap();
        let f_n: Vec<f64> = csv.lines.iter().map(|l| l.split(',').nth(column).unwrap().parse().unwrap()).collect();
        let drawn: Vec<f64> = fig.panels[3].series.iter().flat_map(|s| s.y.clone()).collect();
        assert_eq!(drawn, f_n, "f_n as the CSV writes it, the settings in order");
    }

    /// `--only` with a figure the model does not draw names the model's figures.
    #[test]
    fn an_eight_hinge_figure_is_refused_for_a_model() {
        let model = Model { variant: Variant::Wrist, joints: NewJoints::default(), law: PostureLaw::Equilibrium };
        let dir = std::env::temp_dir().join("never-created-by-this-test");
        let e = run(&model, &Params::default(), &SweepRange::default(), Some("bode"), &dir).unwrap_err();
        assert!(e.to_string().starts_with("there is no figure `bode` for --model wrist; its figures are: joint_angles"), "{e}");
        assert!(!dir.exists());
    }
}

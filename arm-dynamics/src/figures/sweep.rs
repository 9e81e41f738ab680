//! The figures of the static study (thesis appendix A-4…A-6, ch. 4 figures 7, 8, 11, 12), one
//! function per figure, each a [`Figure`] built from the sweep rows of [`FigureData`] and
//! nothing else: every curve is a column of the rows that `driver-arm sweep` writes (angles
//! converted to degrees; in [`normalised`] divided by their largest magnitude; the hands' |F|
//! in [`steering_torque`] the norm of the row's force).
//!
//! | function | thesis | what it shows |
//! |---|---|---|
//! | [`joint_angles`] | A-10, A-12, A-14 | the eight joint angles over SWA, a panel per shoulder setting |
//! | [`reaction_forces`] | A-15…A-26 | the reaction forces at A, B, F, E in the global frame over SWA |
//! | [`reaction_moments_swa`] | A-27…A-32, fig. 7, 11 | the reaction moments in the upper-arm and forearm frames over SWA |
//! | [`reaction_moments_torque`] | A-33…A-38 | the same over the steering torque M_str |
//! | [`torque_joint_angle`] | A-39…A-44, fig. 8, 12 | each free joint's torque over its own angle, a colour per setting, solid θ ≥ 0, dashed θ ≤ 0 |
//! | [`normalised`] | A-45…A-56 | the joint torques over SWA and joint angle, all normalised |
//! | [`steering_torque`] | A-1…A-4 | the torque profile M_str(θ) and the wheel's forces on the hands |
//!
//! The single-setting figures show `data.sweeps[data.main]` and name its setting in the title;
//! they need its rows (`super::collect` refuses a setting with fewer than two). The figures of
//! all settings leave out a setting without rows.

use std::sync::LazyLock;

use super::engine::{Figure, LegendPlace, Panel, Series, Style, format_tick};
use super::{FigureData, SettingSweep};
use crate::experiments::sweep::Row;
use crate::model::generated::{COORDINATES, NQ, q};

/// The x axis of the figures over SWA.
pub(crate) const SWA: &str = "Steering wheel angle θ [deg]";

/// The coordinates' symbols, in the order of q: the generated names with their Greek letter
/// (`alpha1` → α1, `beta2` → β2, `gamma3` → γ3).
pub(crate) static SYMBOLS: LazyLock<[String; NQ]> =
    LazyLock::new(|| COORDINATES.map(|name| name.replacen("alpha", "α", 1).replacen("beta", "β", 1).replacen("gamma", "γ", 1)));

/// The right arm's coordinates and their mirror images on the left, in matching order: shoulder
/// abduction (locked), shoulder flexion, elbow flexion, humeral rotation.
const RIGHT: [usize; 4] = [q::ALPHA1, q::BETA1, q::BETA2, q::GAMMA2];
pub(crate) const LEFT: [usize; 4] = [q::ALPHA4, q::BETA4, q::BETA3, q::GAMMA3];

/// The free joints whose torque is drawn against their angle: the right arm's shoulder β1,
/// elbow β2, γ2, then the left arm's β4, β3, γ3.
pub(crate) const FREE_JOINTS: [usize; 6] = [q::BETA1, q::BETA2, q::GAMMA2, q::BETA4, q::BETA3, q::GAMMA3];

/// The four joints of the reactions, in the order of `Statics::reactions`, with the frame their
/// moment is given in.
const JOINTS: [(&str, &str); 4] = [
    ("Right shoulder A", "upper-arm frame"),
    ("Right elbow B", "forearm frame"),
    ("Left shoulder F", "upper-arm frame"),
    ("Left elbow E", "forearm frame"),
];

/// Every figure of the static study, in the order of the module's table.
pub fn all(data: &FigureData) -> Vec<Figure> {
    vec![
        joint_angles(data),
        reaction_forces(data),
        reaction_moments_swa(data),
        reaction_moments_torque(data),
        torque_joint_angle(data),
        normalised(data),
        steering_torque(data),
    ]
}

/// `joint_angles`: the joint angles \[deg\] over SWA, one panel per shoulder setting; the right
/// arm's α1, β1, β2, γ2 solid, the left arm's α4, β4, β3, γ3 dashed in the same colours.
pub fn joint_angles(data: &FigureData) -> Figure {
    let panels = data
        .sweeps
        .iter()
        .filter(|sweep| !sweep.rows.is_empty())
        .map(|sweep| {
            let rows = &sweep.rows;
            let arm = |joints: [usize; 4], style| {
                joints.map(|j| Series::new(SYMBOLS[j].as_str(), swa(rows), column(rows, |r| r.q[j].to_degrees())).with_style(style))
            };
            let series = arm(RIGHT, Style::Solid).into_iter().chain(arm(LEFT, Style::Dashed)).collect();
            Panel::new(setting_name(sweep.setting), SWA, "Joint angle [deg]", series)
        })
        .collect::<Vec<_>>();
    // The three settings side by side; a fourth (the parameters' own) makes it 2 × 2.
    let (columns, size) = if panels.len() <= 3 { (3, (1800, 760)) } else { (2, (1400, 500 * panels.len().div_ceil(2) as u32)) };
    Figure {
        name: "joint_angles",
        title: "Joint angles over the steering wheel angle: right arm solid, left arm dashed".into(),
        panels,
        columns,
        size,
        legend: LegendPlace::PerPanel,
    }
}

/// `reaction_forces`: the reaction forces F_x, F_y, F_z \[N\] in the global frame at the four
/// joints over SWA, for the main setting.
pub fn reaction_forces(data: &FigureData) -> Figure {
    let main = &data.sweeps[data.main];
    per_joint(main, "reaction_forces", "Joint reaction forces in the global frame N", |j| {
        let panel = reaction_panel(&main.rows, j, "F", "Reaction force [N]", |r| r.swa_deg, SWA, |r, k| r.statics.reactions[j].force[k]);
        Panel { title: format!("{} (global frame)", JOINTS[j].0), ..panel }
    })
}

/// `reaction_moments_swa`: the reaction moments M_x, M_y, M_z [N·m] at the four joints over
/// SWA, in the upper-arm frame at the shoulders and the forearm frame at the elbows, for the
/// main setting.
pub fn reaction_moments_swa(data: &FigureData) -> Figure {
    let main = &data.sweeps[data.main];
    per_joint(main, "reaction_moments_swa", "Joint reaction moments in the body frames", |j| {
        reaction_panel(&main.rows, j, "M", "Reaction moment [N·m]", |r| r.swa_deg, SWA, |r, k| r.statics.reactions[j].moment[k])
    })
}

/// `reaction_moments_torque`: [`reaction_moments_swa`] over the steering torque M_str [N·m].
pub fn reaction_moments_torque(data: &FigureData) -> Figure {
    let main = &data.sweeps[data.main];
    per_joint(main, "reaction_moments_torque", "Joint reaction moments in the body frames over the steering torque", |j| {
        reaction_panel(
            &main.rows,
            j,
            "M",
            "Reaction moment [N·m]",
            |r| r.statics.m_str,
            "Steering torque M_str [N·m]",
            |r, k| r.statics.reactions[j].moment[k],
        )
    })
}

/// `torque_joint_angle`: each free joint's torque τ [N·m] over its own angle \[deg\] (β1, β2, γ2
/// of the right arm, β4, β3, γ3 of the left), one colour per shoulder setting. A torque need not
/// be a function of its own angle alone (the curve may loop), so each curve is drawn solid for
/// θ ≥ 0 and dashed for θ ≤ 0 (both halves through θ = 0, a half of fewer than two rows left out).
pub fn torque_joint_angle(data: &FigureData) -> Figure {
    let panels = FREE_JOINTS
        .iter()
        .map(|&j| {
            let half = |style: Style| {
                let side = if style == Style::Solid { "θ ≥ 0" } else { "θ ≤ 0" };
                data.sweeps.iter().filter_map(move |s| {
                    let rows: Vec<Row> = s
                        .rows
                        .iter()
                        .filter(|r| if style == Style::Solid { r.swa_deg >= 0.0 } else { r.swa_deg <= 0.0 })
                        .copied()
                        .collect();
                    let label = format!("{}, {side}", setting_short(s.setting));
                    (rows.len() >= 2).then(|| {
                        Series::new(label, column(&rows, |r| r.q[j].to_degrees()), column(&rows, |r| r.statics.tau[j])).with_style(style)
                    })
                })
            };
            let series = half(Style::Solid).chain(half(Style::Dashed)).collect();
            let symbol = SYMBOLS[j].as_str();
            let title = format!("{}: τ_{symbol} over {symbol}", joint_role(j));
            Panel::new(title, format!("{symbol} [deg]"), format!("τ_{symbol} [N·m]"), series)
        })
        .collect();
    Figure {
        name: "torque_joint_angle",
        title: format!(
            "Joint torque over its joint angle, θ = {}: a colour per shoulder setting α1/α4, solid θ ≥ 0, dashed θ ≤ 0",
            sweep_span(data.sweeps.iter().flat_map(|s| s.rows.iter()))
        ),
        panels,
        columns: 3,
        size: (1800, 1050),
        legend: LegendPlace::PerPanel,
    }
}

/// `normalised`: the free joints' torques divided by their largest magnitude over the sweep,
/// over the normalised SWA θ/max|θ| in one panel and over the normalised joint angle
/// (φ − φ₀)/max|φ − φ₀| (φ₀ at the angle nearest θ = 0, the quarter-to-three posture) in the
/// other, for the main setting; the right arm solid, the left dashed.
pub fn normalised(data: &FigureData) -> Figure {
    let main = &data.sweeps[data.main];
    let rows = &main.rows;
    let theta = normalise(&swa(rows), 0.0);
    let start = rows.iter().min_by(|a, b| a.swa_deg.abs().total_cmp(&b.swa_deg.abs()));
    let series = |x: &dyn Fn(usize) -> Vec<f64>| -> Vec<Series> {
        FREE_JOINTS
            .iter()
            .enumerate()
            .map(|(i, &j)| {
                let style = if i < 3 { Style::Solid } else { Style::Dashed };
                let tau = normalise(&column(rows, |r| r.statics.tau[j]), 0.0);
                Series::new(format!("τ_{}", SYMBOLS[j]), x(j), tau).with_style(style)
            })
            .collect()
    };
    let over_swa = series(&|_| theta.clone());
    let over_angle = series(&|j| normalise(&column(rows, |r| r.q[j]), start.map_or(0.0, |r| r.q[j])));
    let y = "τ / max|τ| [–]";
    Figure {
        name: "normalised",
        title: format!("Normalised joint torques, {}: right arm solid, left arm dashed", setting_name(main.setting)),
        panels: vec![
            Panel::new("Over the normalised steering wheel angle", "θ / max|θ| [–]", y, over_swa),
            Panel::new("Over the normalised joint angle (φ₀ at θ = 0)", "(φ − φ₀) / max|φ − φ₀| [–]", y, over_angle),
        ],
        columns: 2,
        size: (1600, 760),
        legend: LegendPlace::PerPanel,
    }
}

/// `steering_torque`: the driver's torque profile M_str(θ) [N·m], the magnitudes of the wheel's
/// forces on the hands, and their components F_rh, F_lh \[N\] in the global frame, over SWA.
pub fn steering_torque(data: &FigureData) -> Figure {
    let main = &data.sweeps[data.main];
    let rows = &main.rows;
    let x = swa(rows);
    let norm = |f: [f64; 3]| f.iter().map(|v| v * v).sum::<f64>().sqrt();
    let hand = |side: &str, symbol: &str, force: fn(&Row) -> [f64; 3]| {
        let series =
            ["x", "y", "z"].iter().enumerate().map(|(k, c)| Series::new(format!("F_{c}"), x.clone(), column(rows, |r| force(r)[k])));
        Panel::new(format!("Wheel on the {side} hand (global frame)"), SWA, format!("{symbol} [N]"), series.collect())
    };
    let p = &data.params;
    Figure {
        name: "steering_torque",
        title: format!(
            "Steering torque profile M_str = M_max θ/θ_max (M_max = {} N·m, θ_max = {}°) and the wheel's forces on the hands",
            format_tick(p.m_max),
            format_tick(p.theta_max_deg)
        ),
        panels: vec![
            Panel::new(
                "Driver torque on the wheel",
                SWA,
                "M_str [N·m]",
                vec![Series::new("M_str", x.clone(), column(rows, |r| r.statics.m_str))],
            ),
            Panel::new(
                "Total force on each hand",
                SWA,
                "|F| [N]",
                vec![
                    Series::new("|F_rh| right hand", x.clone(), column(rows, |r| norm(r.statics.f_rh))),
                    Series::new("|F_lh| left hand", x.clone(), column(rows, |r| norm(r.statics.f_lh))).with_style(Style::Dashed),
                ],
            ),
            hand("right", "F_rh", |r| r.statics.f_rh),
            hand("left", "F_lh", |r| r.statics.f_lh),
        ],
        columns: 2,
        size: (1400, 1000),
        legend: LegendPlace::PerPanel,
    }
}

/// A 2 × 2 figure of the four joints (right arm on top) for one setting.
fn per_joint(sweep: &SettingSweep, name: &'static str, title: &str, panel: impl Fn(usize) -> Panel) -> Figure {
    Figure {
        name,
        title: format!("{title}, {}", setting_name(sweep.setting)),
        panels: (0..4).map(panel).collect(),
        columns: 2,
        size: (1400, 1000),
        legend: LegendPlace::PerPanel,
    }
}

/// The panel of joint `j`'s reaction (`quantity` "F" or "M") components over `x`.
fn reaction_panel(
    rows: &[Row],
    j: usize,
    quantity: &str,
    y_label: &str,
    x: fn(&Row) -> f64,
    x_label: &str,
    component: impl Fn(&Row, usize) -> f64,
) -> Panel {
    let xs = column(rows, x);
    let series = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, c)| Series::new(format!("{quantity}_{c}"), xs.clone(), column(rows, |r| component(r, k))));
    let (joint, frame) = JOINTS[j];
    Panel::new(format!("{joint} ({frame})"), x_label, y_label, series.collect())
}

/// "α1 = −20°, α4 = 20°".
pub(crate) fn setting_name((a1, a4): (f64, f64)) -> String {
    format!("α1 = {}°, α4 = {}°", format_tick(a1), format_tick(a4))
}

/// "−20°/20°", for legends under a title that says what it is.
fn setting_short((a1, a4): (f64, f64)) -> String {
    format!("{}°/{}°", format_tick(a1), format_tick(a4))
}

/// The joint a coordinate turns, for a panel's title.
fn joint_role(j: usize) -> &'static str {
    match j {
        0 | 2 => "Right shoulder",
        3 | 6 => "Right elbow",
        1 | 5 => "Left shoulder",
        _ => "Left elbow",
    }
}

/// "−60°…60°": the SWA range of the rows.
fn sweep_span<'a>(rows: impl Iterator<Item = &'a Row>) -> String {
    let (lo, hi) = rows.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r.swa_deg), hi.max(r.swa_deg)));
    if lo <= hi { format!("{}°…{}°", format_tick(lo), format_tick(hi)) } else { "no angle".into() }
}

/// The SWAs of the rows [deg].
fn swa(rows: &[Row]) -> Vec<f64> {
    column(rows, |r| r.swa_deg)
}

/// One value per row.
fn column(rows: &[Row], f: impl Fn(&Row) -> f64) -> Vec<f64> {
    rows.iter().map(f).collect()
}

/// (v − origin) / max|v − origin| (unchanged differences if they are all zero).
fn normalise(values: &[f64], origin: f64) -> Vec<f64> {
    let largest = values.iter().map(|v| (v - origin).abs()).fold(0.0, f64::max);
    let scale = if largest > 0.0 { largest } else { 1.0 };
    values.iter().map(|v| (v - origin) / scale).collect()
}

#[cfg(test)]
mod tests {
    use super::super::engine::shown;
    use super::*;
    use crate::model::params::Params;
    /// The figure data of the three shoulder settings over −60…60° in 5° steps, as
    /// `driver-arm figures` collects them.
    fn figure_data() -> FigureData {
        crate::figures::collect(&Params::default(), &crate::figures::SweepRange { from: -60.0, to: 60.0, step: 5.0 }).unwrap()
    }

    fn series<'a>(fig: &'a Figure, panel: usize, label: &str) -> &'a Series {
        let p = &fig.panels[panel];
        p.series.iter().find(|s| s.label == label).unwrap_or_else(|| panic!("{}: panel `{}` has no `{label}`", fig.name, p.title))
    }

    fn of(rows: &[Row], f: impl Fn(&Row) -> f64) -> Vec<f64> {
        rows.iter().map(f).collect()
    }

    #[test]
    fn the_symbols_are_the_generated_names_in_greek() {
        assert_eq!(*SYMBOLS, ["α1", "α4", "β1", "β2", "β3", "β4", "γ2", "γ3"]);
    }

    #[test]
    fn the_joint_angles_are_the_rows_angles_in_degrees() {
        let data = figure_data();
        let fig = joint_angles(&data);
        assert_eq!(fig.panels.len(), 3);
        for (p, sweep) in fig.panels.iter().zip(&data.sweeps) {
            assert!(p.title.contains(&setting_name(sweep.setting)), "{}", p.title);
        }
        assert_eq!(fig.panels[2].title, "α1 = −20°, α4 = 20°");
        for (i, sweep) in data.sweeps.iter().enumerate() {
            for (j, symbol) in SYMBOLS.iter().enumerate() {
                let s = series(&fig, i, symbol);
                assert_eq!(s.x, of(&sweep.rows, |r| r.swa_deg));
                assert_eq!(s.y, of(&sweep.rows, |r| r.q[j].to_degrees()), "{symbol}");
                assert_eq!(s.style, if RIGHT.contains(&j) { Style::Solid } else { Style::Dashed });
            }
        }
        // β1 of the −20°/20° setting, and the locked α1 at −20°.
        assert_eq!(series(&fig, 2, "β1").y, of(&data.sweeps[2].rows, |r| r.q[q::BETA1].to_degrees()));
        assert!(series(&fig, 2, "α1").y.iter().all(|a| (a + 20.0).abs() < 1e-9));
    }

    #[test]
    fn the_reactions_are_the_rows_reactions() {
        let data = figure_data();
        let rows = &data.sweeps[data.main].rows;
        let forces = reaction_forces(&data);
        let swa_moments = reaction_moments_swa(&data);
        let torque_moments = reaction_moments_torque(&data);
        for fig in [&forces, &swa_moments, &torque_moments] {
            assert_eq!(fig.panels.len(), 4, "{}", fig.name);
            assert!(fig.title.contains("α1 = −20°, α4 = 20°"), "{}", fig.title);
        }
        // The brief's example: F_z at the right shoulder.
        assert_eq!(series(&forces, 0, "F_z").y, of(rows, |r| r.statics.reactions[0].force[2]));
        for j in 0..4 {
            for (k, c) in ["x", "y", "z"].iter().enumerate() {
                let f = series(&forces, j, &format!("F_{c}"));
                assert_eq!((&f.x, &f.y), (&of(rows, |r| r.swa_deg), &of(rows, |r| r.statics.reactions[j].force[k])));
                let m = series(&swa_moments, j, &format!("M_{c}"));
                assert_eq!((&m.x, &m.y), (&of(rows, |r| r.swa_deg), &of(rows, |r| r.statics.reactions[j].moment[k])));
                let t = series(&torque_moments, j, &format!("M_{c}"));
                assert_eq!((&t.x, &t.y), (&of(rows, |r| r.statics.m_str), &m.y));
            }
        }
        assert!(forces.panels[3].title.starts_with("Left elbow E") && swa_moments.panels[0].title.contains("upper-arm frame"));
    }

    #[test]
    fn each_torque_is_drawn_over_its_own_angle_for_every_setting() {
        let data = figure_data();
        let fig = torque_joint_angle(&data);
        assert_eq!(fig.panels.len(), 6);
        for (panel, &j) in fig.panels.iter().zip(&FREE_JOINTS) {
            assert_eq!(panel.x_label, format!("{} [deg]", SYMBOLS[j]));
            assert_eq!(panel.series.len(), 6);
            let (solid, dashed) = panel.series.split_at(3);
            for ((s, d), sweep) in solid.iter().zip(dashed).zip(&data.sweeps) {
                let (positive, negative) = (&sweep.rows[12..], &sweep.rows[..=12]);
                assert_eq!((positive[0].swa_deg, negative[12].swa_deg), (0.0, 0.0));
                assert_eq!((s.style, d.style), (Style::Solid, Style::Dashed));
                assert_eq!(s.label, format!("{}, θ ≥ 0", setting_short(sweep.setting)));
                assert_eq!(d.label, format!("{}, θ ≤ 0", setting_short(sweep.setting)));
                assert_eq!((&s.x, &s.y), (&of(positive, |r| r.q[j].to_degrees()), &of(positive, |r| r.statics.tau[j])));
                assert_eq!((&d.x, &d.y), (&of(negative, |r| r.q[j].to_degrees()), &of(negative, |r| r.statics.tau[j])));
            }
        }
        assert_eq!(fig.panels[0].title, "Right shoulder: τ_β1 over β1");
        assert_eq!(solid_labels(&fig.panels[4])[2], "−20°/20°, θ ≥ 0");
        assert!(fig.title.contains("θ = −60°…60°"), "{}", fig.title);
    }

    fn solid_labels(panel: &Panel) -> Vec<&str> {
        panel.series.iter().filter(|s| s.style == Style::Solid).map(|s| s.label.as_str()).collect()
    }

    #[test]
    fn the_normalised_curves_are_the_rows_divided_by_their_largest_magnitude() {
        let data = figure_data();
        let rows = &data.sweeps[data.main].rows;
        let fig = normalised(&data);
        let at_zero = rows.iter().find(|r| r.swa_deg == 0.0).unwrap();
        for &j in &FREE_JOINTS {
            let tau = of(rows, |r| r.statics.tau[j]);
            let peak = tau.iter().fold(0.0f64, |m, t| m.max(t.abs()));
            let expected: Vec<f64> = tau.iter().map(|t| t / peak).collect();
            let angle = of(rows, |r| r.q[j] - at_zero.q[j]);
            let span = angle.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            let over_swa = series(&fig, 0, &format!("τ_{}", SYMBOLS[j]));
            let over_angle = series(&fig, 1, &format!("τ_{}", SYMBOLS[j]));
            assert_eq!(over_swa.y, expected);
            assert_eq!(over_angle.y, expected);
            assert_eq!(over_swa.x, of(rows, |r| r.swa_deg / 60.0));
            assert_eq!(over_angle.x, angle.iter().map(|a| a / span).collect::<Vec<_>>());
            assert!(over_swa.y.iter().any(|v| v.abs() == 1.0) && over_angle.x.iter().any(|v| v.abs() == 1.0));
        }
    }

    #[test]
    fn the_steering_torque_and_hand_forces_are_the_rows() {
        let data = figure_data();
        let rows = &data.sweeps[data.main].rows;
        let fig = steering_torque(&data);
        assert_eq!(series(&fig, 0, "M_str").y, of(rows, |r| r.statics.m_str));
        assert_eq!(*series(&fig, 0, "M_str").y.last().unwrap(), 3.0, "M_max at θ_max");
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            assert_eq!(series(&fig, 2, &format!("F_{c}")).y, of(rows, |r| r.statics.f_rh[k]));
            assert_eq!(series(&fig, 3, &format!("F_{c}")).y, of(rows, |r| r.statics.f_lh[k]));
        }
        let magnitude = &series(&fig, 1, "|F_rh| right hand").y;
        assert!(magnitude.iter().zip(rows).all(|(m, r)| (m - r.statics.m_str.abs() / (2.0 * data.params.r_sw)).abs() < 1e-9));
        assert!(fig.title.contains("M_max = 3 N·m, θ_max = 60°"), "{}", fig.title);
    }

    #[test]
    fn a_setting_without_rows_gets_no_curve() {
        let mut data = figure_data();
        data.sweeps[0].rows.clear();
        let fig = torque_joint_angle(&data);
        assert!(fig.panels.iter().all(|p| p.series.len() == 4));
        assert_eq!(joint_angles(&data).panels.len(), 2);
        // A sweep over θ ≥ 0 only has no dashed half.
        let mut data = figure_data();
        data.sweeps.iter_mut().for_each(|s| s.rows.retain(|r| r.swa_deg >= 0.0));
        assert!(torque_joint_angle(&data).panels.iter().all(|p| p.series.iter().all(|s| s.style == Style::Solid && s.x.len() == 13)));
    }

    #[test]
    fn every_figure_shows_its_series_named_on_axes_that_hold_them() {
        let data = figure_data();
        let figures = all(&data);
        let names: Vec<&str> = figures.iter().map(|f| f.name).collect();
        // The sweep's charts are the first seven of the `--only` names, in that order.
        assert_eq!(names, crate::figures::NAMES[..7]);
        for fig in &figures {
            let shown = shown(fig).unwrap_or_else(|e| panic!("{}: {e}", fig.name));
            assert_eq!((shown.title.as_str(), shown.panels.len()), (fig.title.as_str(), fig.panels.len()));
            for (p, panel) in shown.panels.iter().zip(&fig.panels) {
                let legend: Vec<&str> = p.legend.iter().map(|e| e.text.as_str()).collect();
                let labels: Vec<&str> = panel.series.iter().map(|s| s.label.as_str()).collect();
                assert_eq!(legend, labels, "{}: panel `{}` names each curve", fig.name, panel.title);
                assert_eq!((p.x_label.as_str(), p.y_label.as_str()), (panel.x_label.as_str(), panel.y_label.as_str()));
                assert!(!p.x.log && !p.y.log && p.x.ticks.len() >= 3 && p.y.ticks.len() >= 3, "{}: `{}`", fig.name, panel.title);
                for (s, curve) in panel.series.iter().zip(&p.curves) {
                    // Every point of the rows is drawn (none is lost), inside the axes.
                    assert_eq!(curve.runs.concat(), s.x.iter().copied().zip(s.y.iter().copied()).collect::<Vec<_>>());
                    for &(x, y) in curve.runs.concat().iter() {
                        assert!(p.x.range.contains(&x) || x == p.x.range.end, "{}: `{}` x {x} out of {:?}", fig.name, s.label, p.x.range);
                        assert!(p.y.range.contains(&y), "{}: `{}` y {y} out of {:?}", fig.name, s.label, p.y.range);
                    }
                }
            }
        }
        // The SWA axis of the joint angles, in full; the steering torque's y axis around ±3 N·m.
        let angles = shown(&joint_angles(&data)).unwrap();
        assert_eq!(angles.panels[0].x.labels(), ["−60", "−40", "−20", "0", "20", "40", "60"]);
        let torque = shown(&steering_torque(&data)).unwrap();
        assert_eq!((torque.panels[0].y.range.clone(), torque.panels[0].y.step), (-3.3..3.3, Some(1.0)));
    }
}

//! The figures of the muscle model ([`crate::model::muscles`]): the activations of the muscles
//! whose EMG the thesis measured, the joint stiffness the muscles give, and the linearised arm
//! at the wheel with that stiffness beside the constant one.
//!
//! | function | thesis | what it shows |
//! |---|---|---|
//! | [`muscle_activations`] | figures 10, 14 (the model's side), table B-1 | the activations of BB (both heads), FC, DA, DP of each arm over SWA |
//! | [`joint_stiffness`] | — | the diagonal of the muscles' K over SWA, with the constant defaults |
//! | [`stiffness_muscles`] | figure 15's f_n | c_arm and f_n over SWA with constant and with muscle stiffness, three settings |
//!
//! Their data are the library's own calls: [`muscles::sweep`] (what `driver-arm muscles`
//! writes) for the first two, [`stiffness::table_with`] with [`muscle_impedance`] (what
//! `driver-arm stiffness --joints muscles` writes) for the third. An angle at which there is no
//! posture or static optimisation fails is left out of every curve, and the line has a gap
//! there ([`Series::with_gaps`]); the figure's title names those angles.

use super::FigureData;
use super::engine::{Colour, Figure, LegendPlace, Panel, Series, Style, format_tick};
use super::sweep::{SWA, SYMBOLS, setting_name};
use crate::experiments::rig::Rig;
use crate::experiments::stiffness::{self, StiffnessRow};
use crate::model::generated::{MUSCLES, NQ, muscle, q};
use crate::model::impedance::{DEFAULT_STIFFNESS, Impedance, ImpedanceSourceError, JointImpedance};
use crate::model::muscles::{self, MuscleFailure, MuscleOptions, MusclesAt};
use crate::model::posture::Arm;

/// The SWA step of the muscle figures when the figures' own sweep is the default one \[deg\].
pub const DEFAULT_STEP: f64 = 2.5;

/// The muscles whose EMG the thesis measured (table B-1), one panel each: the panel's title and
/// the (right, left) muscles of the model drawn in it. The biceps brachii is drawn as its two
/// heads, each on its own (not their force-weighted mean).
pub const MEASURED: [(&str, &[(usize, usize)]); 4] = [
    ("Biceps brachii (BB), long and short head", &[(muscle::BIC_LONG_R, muscle::BIC_LONG_L), (muscle::BIC_SHORT_R, muscle::BIC_SHORT_L)]),
    ("Flexor carpi radialis (FC)", &[(muscle::FCR_R, muscle::FCR_L)]),
    ("Deltoideus anterior (DA)", &[(muscle::DELT_ANT_R, muscle::DELT_ANT_L)]),
    ("Deltoideus posterior (DP)", &[(muscle::DELT_POST_R, muscle::DELT_POST_L)]),
];

/// The joints of [`joint_stiffness`], one panel each: title, (right, left) coordinates, and the
/// index of their constant default in [`DEFAULT_STIFFNESS`] (shoulder β, rotation γ, elbow β).
const JOINTS: [(&str, (usize, usize), usize); 3] = [
    ("Shoulder flexion", (q::BETA1, q::BETA4), 0),
    ("Elbow flexion", (q::BETA2, q::BETA3), 2),
    ("Humeral rotation", (q::GAMMA2, q::GAMMA3), 1),
];

/// The muscles of the main setting's arm over a sweep of SWA.
#[derive(Debug)]
pub struct MuscleSweep {
    /// Locked (α1, α4) \[deg\].
    pub setting: (f64, f64),
    /// The angles \[deg\], ascending.
    pub grid: Vec<f64>,
    /// The step of `grid` \[deg\].
    pub step: f64,
    /// Per angle of `grid`, the muscles there or why there are none.
    pub results: Vec<Result<MusclesAt, MuscleFailure>>,
}

impl MuscleSweep {
    /// The angles solved with what was solved there.
    fn solved(&self) -> impl Iterator<Item = &MusclesAt> {
        self.results.iter().filter_map(|r| r.as_ref().ok())
    }

    /// The angles of the grid with no muscle forces \[deg\].
    pub fn failed(&self) -> Vec<f64> {
        self.grid.iter().zip(&self.results).filter(|(_, r)| r.is_err()).map(|(&swa, _)| swa).collect()
    }

    /// A curve of `value` over the solved angles, breaking where an angle is left out.
    fn curve(&self, label: impl Into<String>, value: impl Fn(&MusclesAt) -> f64, style: Style) -> Series {
        let x = self.solved().map(|m| m.swa_deg).collect();
        let y = self.solved().map(value).collect();
        Series::new(label, x, y).with_style(style).with_gaps(1.5 * self.step)
    }

    /// " (no solution at SWA …°: left out)" for the title, or nothing.
    fn failures_note(&self) -> String {
        failures_note(&self.failed())
    }
}

/// " (no solution at SWA a°, b°: left out)", or nothing if `failed` is empty.
fn failures_note(failed: &[f64]) -> String {
    if failed.is_empty() { String::new() } else { format!(" (no solution at SWA {}: left out)", angle_list(failed)) }
}

/// The muscles of the main setting's arm at every angle of `from`…`to` in steps of `step`
/// \[deg\], with the default options ([`muscles::sweep`], each angle warm-started from the last
/// solved: the rows of `driver-arm muscles`).
pub fn muscle_sweep(data: &FigureData, from: f64, to: f64, step: f64) -> MuscleSweep {
    let setting = data.sweeps[data.main].setting;
    let arm = Arm::new(data.params.clone().with_shoulders(setting.0, setting.1));
    let grid = solver::sweep::grid(from, to, step);
    let results = muscles::sweep(&arm, &grid, &MuscleOptions::default());
    MuscleSweep { setting, grid, step, results }
}

/// `muscle_activations`: the activations of the four muscles of the thesis's EMG (table B-1:
/// biceps brachii, drawn as its long and short head, flexor carpi radialis, deltoideus anterior
/// and posterior) over SWA, one panel per muscle, the right arm solid and the left dashed in the
/// same colour: the model's side of thesis figures 10 (DA) and 14 (FC).
pub fn muscle_activations(sweep: &MuscleSweep) -> Figure {
    let panels = MEASURED
        .iter()
        .map(|&(title, pairs)| {
            let arm = |right: bool, style| {
                pairs.iter().map(move |&(r, l)| {
                    let m = if right { r } else { l };
                    let side = if right { "right" } else { "left" };
                    sweep.curve(format!("{side}: {}", MUSCLES[m]), move |at| at.muscles[m].activation, style)
                })
            };
            let series = arm(true, Style::Solid).chain(arm(false, Style::Dashed)).collect();
            Panel::new(title, SWA, "Activation a [–]", series)
        })
        .collect();
    Figure {
        name: "muscle_activations",
        title: format!(
            "Muscle activations from static optimisation (min Σ a²), {}{}: right arm solid, left arm dashed",
            setting_name(sweep.setting),
            sweep.failures_note()
        ),
        panels,
        columns: 2,
        size: (1400, 1000),
        legend: LegendPlace::PerPanel,
    }
}

/// `joint_stiffness`: the diagonal of the muscles' joint stiffness K = Σ k r rᵀ − Σ F ∂r/∂q
/// [N·m/rad] over SWA — β1, β2, γ2 of the right arm solid, β4, β3, γ3 of the left dashed, one
/// panel per joint — with the constant default ([`DEFAULT_STIFFNESS`]) dotted.
pub fn joint_stiffness(sweep: &MuscleSweep) -> Figure {
    let span = [sweep.grid.first().copied().unwrap_or(0.0), sweep.grid.last().copied().unwrap_or(0.0)];
    let panels = JOINTS
        .iter()
        .map(|&(title, (r, l), default)| {
            let k = DEFAULT_STIFFNESS[default];
            let diagonal = |j: usize| move |at: &MusclesAt| at.stiffness[j][j];
            let series = vec![
                sweep.curve(format!("K_{0}{0} (right)", SYMBOLS[r]), diagonal(r), Style::Solid),
                sweep.curve(format!("K_{0}{0} (left)", SYMBOLS[l]), diagonal(l), Style::Dashed),
                Series::new(format!("constant default {} N·m/rad", format_tick(k)), span.to_vec(), vec![k; 2])
                    .with_style(Style::Dotted)
                    .with_colour(Colour::Palette(7)),
            ];
            Panel::new(format!("{title}: {} and {}", SYMBOLS[r], SYMBOLS[l]), SWA, "Joint stiffness K_jj [N·m/rad]", series)
        })
        .collect();
    Figure {
        name: "joint_stiffness",
        title: format!(
            "The muscles' joint stiffness K = Σ k r rᵀ − Σ F ∂r/∂q (diagonal), {}{}: right arm solid, left arm dashed, constant defaults dotted",
            setting_name(sweep.setting),
            sweep.failures_note()
        ),
        panels,
        columns: 3,
        size: (1800, 760),
        legend: LegendPlace::PerPanel,
    }
}

/// The muscles' joint impedance at each posture the rig holds, as `driver-arm stiffness --joints
/// muscles` takes it: K and B of static optimisation on the rig's (q₀, τ₀) with `options`, each
/// posture warm-started from the last solved.
pub fn muscle_impedance(options: MuscleOptions) -> impl JointImpedance {
    let mut warm: Option<[f64; NQ]> = None;
    move |arm: &Arm, swa_deg: f64, q0: &[f64; NQ], tau0: &[f64; NQ]| -> Result<Impedance, ImpedanceSourceError> {
        let source = |e: MuscleFailure| ImpedanceSourceError { source_name: "the muscle model", swa_deg, error: Box::new(e) };
        let at = muscles::solve(arm, swa_deg, q0, tau0, &options, warm.as_ref()).map_err(source)?;
        warm = Some(at.multipliers);
        at.impedance().map_err(source)
    }
}

/// `stiffness_muscles`: the linearised arm at the wheel over SWA (`from`…`to` in steps of `step`
/// \[deg\]) for the three shoulder settings, with the constant joint stiffness (solid: the
/// `stiffness` figure's) and with the muscles' K and B (dashed, [`muscle_impedance`] with the
/// default options): c_arm and the eigenfrequency f_n.
pub fn stiffness_muscles(data: &FigureData, from: f64, to: f64, step: f64) -> Figure {
    let grid = solver::sweep::grid(from, to, step);
    let rig = Rig::default();
    let constant = stiffness::table(&data.params, &rig, &grid);
    let muscle = stiffness::table_with(&data.params, &rig, &grid, muscle_impedance(MuscleOptions::default()));
    let mut panels: Vec<Panel> = [("Effective arm stiffness", "c_arm [N·m/rad]"), ("Eigenfrequency √(c_arm/J_tot)/2π", "f_n [Hz]")]
        .iter()
        .map(|(title, y)| Panel::new(*title, "SWA [deg]", *y, Vec::new()))
        .collect();
    let mut failed = Vec::new();
    // Per setting the constant curve, then the muscles' (the legend pairs them; the colour is the setting's).
    for setting in crate::experiments::study::SETTINGS {
        for (rows, style, what) in [(&constant, Style::Solid, "constant"), (&muscle, Style::Dashed, "muscles")] {
            let ok: Vec<&StiffnessRow> = rows.iter().filter_map(|r| r.as_ref().ok()).filter(|r| r.setting == setting).collect();
            let missing: Vec<f64> = rows.iter().filter_map(|r| r.as_ref().err()).filter(|e| e.0 == setting).map(|e| e.1).collect();
            if !missing.is_empty() {
                failed.push(format!("{what} {}°/{}° at {}", format_tick(setting.0), format_tick(setting.1), angle_list(&missing)));
            }
            let x: Vec<f64> = ok.iter().map(|r| r.admittance.swa_deg).collect();
            let label = format!("α1 = {}°, α4 = {}°, {what}", setting.0, setting.1);
            let values: [Vec<f64>; 2] = [ok.iter().map(|r| r.admittance.c_arm).collect(), ok.iter().map(|r| r.admittance.f_n).collect()];
            for (panel, y) in panels.iter_mut().zip(values) {
                panel.series.push(Series::new(label.clone(), x.clone(), y).with_style(style).with_gaps(1.5 * step));
            }
        }
    }
    let note = if failed.is_empty() { String::new() } else { format!(" (left out, no solution: {})", failed.join("; ")) };
    Figure {
        name: "stiffness_muscles",
        title: format!("The arm at the wheel: constant joint stiffness solid, the muscles' K and B dashed{note}"),
        panels,
        columns: 2,
        size: (1800, 800),
        legend: LegendPlace::PerPanel,
    }
}

/// "−90°, −85°, 90°".
fn angle_list(angles: &[f64]) -> String {
    angles.iter().map(|&a| format!("{}°", format_tick(a))).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::super::engine::shown;
    use super::*;
    use crate::figures::{SweepRange, collect};
    use crate::model::params::Params;

    /// The figure data of −60…60° in 10° steps and the muscles over −60…60° in 5° steps.
    fn sweep() -> (FigureData, MuscleSweep) {
        let data = collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 10.0 }).unwrap();
        let sweep = muscle_sweep(&data, -60.0, 60.0, 5.0);
        (data, sweep)
    }

    #[test]
    fn the_activations_are_the_muscle_sweeps_of_the_main_setting() {
        let (data, sweep) = sweep();
        assert_eq!(sweep.setting, data.sweeps[data.main].setting);
        assert!(sweep.failed().is_empty(), "{:?}", sweep.failed());
        let fig = muscle_activations(&sweep);
        assert_eq!(fig.panels.len(), 4);
        assert_eq!(
            fig.panels[0].series.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(),
            ["right: bic_long_r", "right: bic_short_r", "left: bic_long_l", "left: bic_short_l"]
        );
        let activation = |m: usize| sweep.results.iter().map(|at| at.as_ref().unwrap().muscles[m].activation).collect::<Vec<_>>();
        for (panel, &(_, pairs)) in fig.panels.iter().zip(&MEASURED) {
            assert_eq!(panel.series.len(), 2 * pairs.len());
            for (i, &(r, l)) in pairs.iter().enumerate() {
                let (right, left) = (&panel.series[i], &panel.series[pairs.len() + i]);
                assert_eq!((right.label.as_str(), right.style), (format!("right: {}", MUSCLES[r]).as_str(), Style::Solid));
                assert_eq!((left.label.as_str(), left.style), (format!("left: {}", MUSCLES[l]).as_str(), Style::Dashed));
                assert_eq!((&right.x, &left.x), (&sweep.grid, &sweep.grid));
                assert_eq!((&right.y, &left.y), (&activation(r), &activation(l)), "{}", panel.title);
            }
        }
        assert!(fig.title.contains("α1 = −20°, α4 = 20°") && !fig.title.contains("no solution"), "{}", fig.title);
    }

    #[test]
    fn the_joint_stiffness_is_the_diagonal_of_k_with_the_defaults_as_reference() {
        let (_, sweep) = sweep();
        let fig = joint_stiffness(&sweep);
        for (p, (panel, &(_, (r, l), d))) in fig.panels.iter().zip(&JOINTS).enumerate() {
            assert_eq!(panel.series.len(), 3);
            for (i, j) in [r, l].into_iter().enumerate() {
                let s = &panel.series[i];
                assert_eq!(s.y, sweep.solved().map(|m| m.stiffness[j][j]).collect::<Vec<_>>(), "panel {p}: {}", s.label);
            }
            let reference = &panel.series[2];
            assert_eq!(
                (reference.style, reference.x.as_slice(), reference.y.as_slice()),
                (Style::Dotted, &[-60.0, 60.0][..], &[DEFAULT_STIFFNESS[d]; 2][..])
            );
        }
        assert_eq!(fig.panels[1].series[2].label, "constant default 15 N·m/rad");
        assert_eq!(fig.panels[2].series[0].label, "K_γ2γ2 (right)");
    }

    #[test]
    fn an_angle_without_muscle_forces_is_a_gap_in_every_curve() {
        let (_, mut sweep) = sweep();
        let k = sweep.grid.iter().position(|&a| a == 20.0).unwrap();
        sweep.results[k] = Err(MuscleFailure::Shortfall { joint: "beta1", swa_deg: 20.0, required: 2.0, best: 1.0, shortfall: 1.0 });
        assert_eq!(sweep.failed(), [20.0]);
        for fig in [muscle_activations(&sweep), joint_stiffness(&sweep)] {
            assert!(fig.title.contains("(no solution at SWA 20°: left out)"), "{}", fig.title);
            let s = shown(&fig).unwrap();
            for (p, panel) in s.panels.iter().zip(&fig.panels) {
                for (c, series) in p.curves.iter().zip(&panel.series).filter(|(_, s)| s.style != Style::Dotted) {
                    assert!(series.y.iter().all(|v| v.is_finite()) && !series.x.contains(&20.0), "{}: left out, not NaN", c.label);
                    let ends: Vec<(f64, f64)> = c.runs.iter().map(|r| (r[0].0, r[r.len() - 1].0)).collect();
                    assert_eq!(ends, [(-60.0, 15.0), (25.0, 60.0)], "{}: `{}`", fig.name, c.label);
                }
            }
        }
    }

    /// The muscle curves are the rows of `driver-arm stiffness --joints muscles`, the constant
    /// ones those of `driver-arm stiffness` (and of the `stiffness` figure).
    #[cfg(feature = "cli")]
    #[test]
    fn the_muscle_stiffness_curves_are_the_stiffness_commands_rows() {
        use crate::cli::args::{Joints, MuscleArgs, joint_impedance};
        let (data, _) = sweep();
        let grid = solver::sweep::grid(-90.0, 90.0, 15.0);
        let rig = Rig::default();
        let args = MuscleArgs { cocontraction: 0.0, exponent: 2.0, abduction: false, tendon: false };
        let mut source = joint_impedance(Joints::Muscles, &rig, &args).unwrap();
        let cli = stiffness::table_with(&data.params, &rig, &grid, |arm: &Arm, swa, q0: &_, tau0: &_| source.at(arm, swa, q0, tau0));
        let constant = stiffness::table(&data.params, &rig, &grid);
        let fig = stiffness_muscles(&data, -90.0, 90.0, 15.0);
        for (i, setting) in crate::experiments::study::SETTINGS.into_iter().enumerate() {
            for (k, rows) in [&constant, &cli].into_iter().enumerate() {
                let ok: Vec<&StiffnessRow> = rows.iter().filter_map(|r| r.as_ref().ok()).filter(|r| r.setting == setting).collect();
                let s = &fig.panels[1].series[2 * i + k];
                assert_eq!(s.style, if k == 0 { Style::Solid } else { Style::Dashed }, "{}", s.label);
                assert_eq!(s.x, ok.iter().map(|r| r.admittance.swa_deg).collect::<Vec<_>>(), "{}", s.label);
                assert_eq!(s.y, ok.iter().map(|r| r.admittance.f_n).collect::<Vec<_>>(), "{}", s.label);
                assert_eq!(fig.panels[0].series[2 * i + k].y, ok.iter().map(|r| r.admittance.c_arm).collect::<Vec<_>>());
            }
        }
        // At α = ∓20° the muscles cannot hold ±90° (γ2's torque), said in the title.
        assert!(fig.title.contains("muscles −20°/20° at −90°, 90°"), "{}", fig.title);
    }
}

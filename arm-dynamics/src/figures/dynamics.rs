//! The figures of the dynamics and the identification: the rig in time, the
//! linearised arm against SWA, and the Bode plots of simulated rig logs.
//!
//! Their data come from the library's own runs — `rig::run`, `stiffness::table`,
//! `identify::identify` — the same calls the `rig`, `stiffness` and `frf`
//! commands make.

use super::FigureData;
use super::engine::{Figure, LegendPlace, Panel, Series, Style};
use crate::experiments::rig::{self, Admittance, Excitation, Rig, RigError};
use crate::experiments::stiffness;
use crate::identify::fit::FitOptions;
use crate::identify::log::Log;
use crate::identify::welch::WelchOptions;
use crate::identify::{self, Identification};
use crate::model::posture::Arm;

/// The SWAs of the thesis's rig experiment \[deg\].
pub const RIG_ANGLES: [f64; 3] = [0.0, 45.0, 90.0];

/// A simulated rig log (the columns of `driver-arm rig`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigRun {
    /// The held SWA \[deg\].
    pub swa_deg: f64,
    /// t \[s\].
    pub t: Vec<f64>,
    /// The motor's excitation [N·m].
    pub m_dist: Vec<f64>,
    /// The torque of the hands on the wheel [N·m].
    pub m_driver: Vec<f64>,
    /// θ \[rad\].
    pub theta: Vec<f64>,
    /// θ̇ [rad/s].
    pub omega: Vec<f64>,
}

/// The rig run of the thesis's sweep (0.1 → 20 Hz at 1 N·m, 1 kHz; over 20 s, this project's
/// choice: the thesis gives no duration) of the main setting's arm at `swa_deg`.
pub fn rig_run(data: &FigureData, swa_deg: f64) -> Result<RigRun, RigError> {
    let setting = data.sweeps[data.main].setting;
    let arm = Arm::new(data.params.clone().with_shoulders(setting.0, setting.1));
    let (sys, z0) = Rig { swa_deg, ..Rig::default() }.system(&arm, Excitation::THESIS)?;
    let mut run = RigRun { swa_deg, ..RigRun::default() };
    let report = rig::run(&sys, &z0, 20.0, solver::dynamics::Integrator::Rk4 { h: 1e-3 }, |s| {
        run.t.push(s.t);
        run.m_dist.push(s.m_dist);
        run.m_driver.push(s.m_driver);
        run.theta.push(s.theta);
        run.omega.push(s.omega);
        Ok::<(), std::convert::Infallible>(())
    });
    match report {
        Ok(r) => r.map(|_| run),
        Err(never) => match never {},
    }
}

fn series(label: &str, x: &[f64], y: impl IntoIterator<Item = f64>, style: Style) -> Series {
    Series::new(label, x.to_vec(), y.into_iter().collect()).with_style(style)
}

/// `rig_time`: the rig log in time — the excitation and the hands' torque on
/// the wheel, the wheel angle about the held angle, and the wheel's rate.
pub fn rig_time(run: &RigRun, setting: (f64, f64)) -> Figure {
    let theta0 = run.theta.first().copied().unwrap_or(0.0);
    Figure {
        name: "rig_time",
        title: format!("The rig in time: SWA {}°, α1 = {}°, α4 = {}°, sweep 0.1→20 Hz at 1 N·m", run.swa_deg, setting.0, setting.1),
        panels: vec![
            Panel::new(
                "Torques on the wheel",
                "t [s]",
                "torque [N·m]",
                vec![
                    series("M_dist (motor excitation)", &run.t, run.m_dist.iter().copied(), Style::Solid),
                    series("M_driver (hands on the wheel)", &run.t, run.m_driver.iter().copied(), Style::Solid),
                ],
            ),
            Panel::new(
                "Wheel angle about the held angle",
                "t [s]",
                "θ − θ₀ [deg]",
                vec![series("θ − θ₀", &run.t, run.theta.iter().map(|v| (v - theta0).to_degrees()), Style::Solid)],
            ),
            Panel::new(
                "Wheel angular velocity",
                "t [s]",
                "ω [rad/s]",
                vec![series("ω = θ̇", &run.t, run.omega.iter().copied(), Style::Solid)],
            ),
        ],
        columns: 1,
        size: (1400, 1100),
        legend: LegendPlace::PerPanel,
    }
}

/// `stiffness`: the linearised arm at the wheel against SWA for the three
/// shoulder settings (`driver-arm stiffness`): J_arm, b_arm, c_arm and f_n.
pub fn stiffness(data: &FigureData, from: f64, to: f64, step: f64) -> Figure {
    let grid = solver::sweep::grid(from, to, step);
    let rows = stiffness::table(&data.params, &Rig::default(), &grid);
    let solved = rows.iter().filter_map(|r| r.as_ref().ok()).map(|r| (r.setting, &r.admittance));
    Figure {
        name: "stiffness",
        title: format!(
            "The linearised arm at the wheel (joint stiffness {:?} N·m/rad, no preload)",
            crate::model::impedance::DEFAULT_STIFFNESS
        ),
        panels: admittance_panels(solved),
        columns: 2,
        size: (1400, 1000),
        legend: LegendPlace::PerPanel,
    }
}

/// J_arm, b_arm, c_arm and f_n against SWA, a panel each, a series per shoulder
/// setting of [`crate::experiments::study::SETTINGS`], from a table's solved rows.
pub(crate) fn admittance_panels<'a>(solved: impl Iterator<Item = ((f64, f64), &'a Admittance)> + Clone) -> Vec<Panel> {
    let mut panels: Vec<Panel> = [
        ("Effective arm inertia at the wheel", "J_arm [kg·m²]"),
        ("Effective arm damping", "b_arm [N·m·s/rad]"),
        ("Effective arm stiffness", "c_arm [N·m/rad]"),
        ("Eigenfrequency √(c_arm/J_tot)/2π", "f_n [Hz]"),
    ]
    .iter()
    .map(|(title, y)| Panel::new(*title, "SWA [deg]", *y, Vec::new()))
    .collect();
    for setting in crate::experiments::study::SETTINGS {
        let ok: Vec<&Admittance> = solved.clone().filter(|(s, _)| *s == setting).map(|(_, a)| a).collect();
        let x: Vec<f64> = ok.iter().map(|a| a.swa_deg).collect();
        let label = format!("α1 = {}°, α4 = {}°", setting.0, setting.1);
        let values: [Vec<f64>; 4] = [
            ok.iter().map(|a| a.j_arm).collect(),
            ok.iter().map(|a| a.b_arm).collect(),
            ok.iter().map(|a| a.c_arm).collect(),
            ok.iter().map(|a| a.f_n).collect(),
        ];
        for (panel, y) in panels.iter_mut().zip(values) {
            panel.series.push(Series::new(label.clone(), x.clone(), y));
        }
    }
    panels
}

/// The identification of each rig run (the `frf` command's).
pub fn identifications(runs: &[RigRun]) -> Result<Vec<Identification>, identify::IdentifyError> {
    runs.iter()
        .map(|run| {
            let log = Log {
                source: format!("rig_{}.csv", run.swa_deg),
                t0: 0.0,
                dt: 1e-3,
                torque: run.m_dist.clone(),
                angle: Some(run.theta.clone()),
                velocity: Some(run.omega.clone()),
            };
            identify::identify(&log, &WelchOptions::default(), &FitOptions::default())
        })
        .collect()
}

/// `bode`: the Bode plots of the simulated rig logs at the thesis's SWAs, measured and fitted
/// (figure 15), up to 25 Hz.
pub fn bode(ids: &[Identification]) -> Figure {
    let series: Vec<_> = ids.iter().map(|id| id.bode(&format!("SWA {:.0}°", id.swa_deg.unwrap_or(f64::NAN)), 25.0)).collect();
    super::bode::figure("bode", "Arm admittance H_adm of the simulated rig at SWA 0°, 45°, 90°", &series)
}

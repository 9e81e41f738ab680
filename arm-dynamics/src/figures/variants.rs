//! The redundant variants at the wheel (issue 14): the eigenfrequency
//! √(c_arm/J_tot)/2π against SWA for each arm model, the three shoulder
//! settings in each panel — what `driver-arm stiffness --model …` writes.
//!
//! | function | thesis | what it shows |
//! |---|---|---|
//! | [`stiffness_variants`] | figure 15's f_n | f_n over SWA of the eight-hinge arm, the free abductions, the wrists, the girdle and both |

use super::FigureData;
use super::engine::{Figure, LegendPlace, Panel, Series, format_tick};
use crate::experiments::rig::Rig;
use crate::experiments::stiffness;
use crate::experiments::study::SETTINGS;
use crate::experiments::variants::{NewJoints, Variant};
use crate::model::redundant::PostureLaw;

/// The models drawn, with their panel titles.
const MODELS: [(Option<Variant>, &str); 5] = [
    (None, "eight hinges (the thesis's)"),
    (Some(Variant::FreeAbduction), "free abductions"),
    (Some(Variant::Wrist), "free abductions, wrists"),
    (Some(Variant::Girdle), "free abductions, shoulder girdle"),
    (Some(Variant::WristGirdle), "free abductions, wrists and girdle"),
];

/// A solved point of a table: (setting α1, α4 \[deg\], SWA \[deg\], f_n \[Hz\]).
type Point = ((f64, f64), f64, f64);

/// The solved points of one model's table, and how many angles have none.
fn rows(data: &FigureData, model: Option<Variant>, grid: &[f64]) -> (Vec<Point>, usize) {
    let rig = Rig::default();
    match model {
        None => {
            let t = stiffness::table(&data.params, &rig, grid);
            let failed = t.iter().filter(|r| r.is_err()).count();
            (t.into_iter().flatten().map(|r| (r.setting, r.admittance.swa_deg, r.admittance.f_n)).collect(), failed)
        }
        Some(v) => match v.csv(&data.params, &rig, &NewJoints::default(), grid, PostureLaw::Equilibrium) {
            Ok(csv) => {
                let col = |name: &str| csv.header.split(',').position(|h| h == name).expect("a stiffness column");
                let (a1, a4, swa, f) = (col("alpha1_deg"), col("alpha4_deg"), col("swa_deg"), col("f_n_hz"));
                let parsed = csv
                    .lines
                    .iter()
                    .map(|l| {
                        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
                        ((v[a1], v[a4]), v[swa], v[f])
                    })
                    .collect();
                (parsed, csv.failures.len())
            }
            Err(_) => (Vec::new(), grid.len() * SETTINGS.len()),
        },
    }
}

/// f_n against SWA, a panel per model, the three settings in each.
pub fn stiffness_variants(data: &FigureData, from: f64, to: f64, step: f64) -> Figure {
    let grid = solver::sweep::grid(from, to, step);
    let mut panels = Vec::new();
    let mut missing = Vec::new();
    for (model, title) in MODELS {
        let (rows, failed) = rows(data, model, &grid);
        if failed > 0 {
            missing.push(format!("{failed} of {} angles for {title}", grid.len() * SETTINGS.len()));
        }
        let mut panel = Panel::new(title, "SWA [deg]", "f_n [Hz]", Vec::new());
        for setting in SETTINGS {
            let mine: Vec<&Point> = rows.iter().filter(|r| r.0 == setting).collect();
            let label = format!("α1 = {}°, α4 = {}°", format_tick(setting.0), format_tick(setting.1));
            panel
                .series
                .push(Series::new(label, mine.iter().map(|r| r.1).collect(), mine.iter().map(|r| r.2).collect()).with_gaps(1.5 * step));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::{SweepRange, collect};
    use crate::model::params::Params;

    /// A panel per model, three settings each, every angle of the grid drawn,
    /// and the girdle's f_n at 90° below its f_n at 45° as the table says.
    #[test]
    fn every_model_has_its_panel() {
        let data = collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 30.0 }).unwrap();
        let fig = stiffness_variants(&data, 0.0, 90.0, 45.0);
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
}

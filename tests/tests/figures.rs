//! The figures are drawn from the sweep's own rows: the numbers behind every
//! curve are those `driver-arm sweep` writes.

use arm_dynamics::experiments::sweep::write_sweep;
use arm_dynamics::figures::{self, SweepRange};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;

#[test]
fn the_figure_data_are_the_sweep_rows() {
    let params = Params::default();
    let range = SweepRange { from: -60.0, to: 60.0, step: 2.0 };
    let data = figures::collect(&params, &range).unwrap();
    assert_eq!(data.sweeps.len(), 3);
    assert_eq!(data.sweeps[data.main].setting, (params.alpha1_deg, params.alpha4_deg));
    for s in &data.sweeps {
        let arm = Arm::new(params.clone().with_shoulders(s.setting.0, s.setting.1));
        let grid = solver::sweep::grid(range.from, range.to, range.step);
        let mut csv = Vec::new();
        write_sweep(&arm, &grid, &mut csv, |_| {}).unwrap().unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let lines: Vec<&str> = csv.lines().skip(1).collect();
        assert_eq!(lines.len(), s.rows.len(), "{:?}", s.setting);
        for (line, row) in lines.iter().zip(&s.rows) {
            assert_eq!(*line, row.csv(), "the same digits");
        }
    }
    // And each chart's curves are made of those rows (one check per kind of figure).
    let all = figures::sweep::all(&data);
    let names: Vec<&str> = all.iter().map(|f| f.name).collect();
    for &name in &figures::NAMES[..7] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    let main = &data.sweeps[data.main].rows;
    let forces = all.iter().find(|f| f.name == "reaction_forces").unwrap();
    let xs: Vec<f64> = main.iter().map(|r| r.swa_deg).collect();
    let fz: Vec<f64> = main.iter().map(|r| r.statics.reactions[0].force[2]).collect();
    assert!(
        forces.panels.iter().flat_map(|p| &p.series).any(|s| s.x == xs && s.y == fz),
        "the right shoulder's F_z curve is the rows' reactions[0].force[2]"
    );
}

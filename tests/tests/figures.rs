//! The figures are drawn from the sweep's own rows: the numbers behind every
//! curve are those `driver-arm sweep` writes.

use arm_dynamics::experiments::sweep::write_sweep;
use arm_dynamics::figures::{self, SweepRange};
use arm_dynamics::model::generated::q;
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

use arm_dynamics::experiments::rig::Rig;
use arm_dynamics::experiments::stiffness;
use arm_dynamics::figures::engine::{Key, Shown, Style, shown};
use arm_dynamics::figures::{arm3d, dynamics};

/// The texts of a legend.
fn texts(legend: &[arm_dynamics::figures::engine::Entry]) -> Vec<&str> {
    legend.iter().map(|e| e.text.as_str()).collect()
}

/// Every drawn point of every curve lies on its panel's axes.
fn on_axes(shown: &Shown) {
    for p in &shown.panels {
        for c in &p.curves {
            for &(x, y) in c.runs.iter().flatten() {
                assert!(p.x.range.start <= x && x <= p.x.range.end, "`{}` of `{}`: x {x} off {:?}", c.label, p.title, p.x.range);
                assert!(p.y.range.start <= y && y <= p.y.range.end, "`{}` of `{}`: y {y} off {:?}", c.label, p.title, p.y.range);
            }
        }
    }
}

#[test]
fn the_sweep_charts_show_the_rows_on_swa_axes() {
    let params = Params::default();
    let data = figures::collect(&params, &SweepRange { from: -60.0, to: 60.0, step: 5.0 }).unwrap();
    let main = &data.sweeps[data.main].rows;
    let swa: Vec<f64> = main.iter().map(|r| r.swa_deg).collect();
    for fig in figures::sweep::all(&data) {
        let s = shown(&fig).unwrap();
        on_axes(&s);
        assert!(s.legend.is_empty(), "{}: a legend per panel", fig.name);
        for (p, panel) in s.panels.iter().zip(&fig.panels) {
            assert_eq!(texts(&p.legend), panel.series.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(), "{}", fig.name);
        }
    }
    // The reaction forces: F_x, F_y, F_z at each joint over −60°…60°, the curve the rows' values.
    let forces = shown(figures::sweep::all(&data).iter().find(|f| f.name == "reaction_forces").unwrap()).unwrap();
    assert_eq!(forces.panels.len(), 4);
    for (j, p) in forces.panels.iter().enumerate() {
        assert_eq!((p.x.range.clone(), p.x_label.as_str()), (-60.0..60.0, "Steering wheel angle θ [deg]"));
        assert_eq!(texts(&p.legend), ["F_x", "F_y", "F_z"]);
        for (k, c) in p.curves.iter().enumerate() {
            let expected: Vec<(f64, f64)> = swa.iter().zip(main).map(|(&x, r)| (x, r.statics.reactions[j].force[k])).collect();
            assert_eq!(c.runs, [expected], "joint {j}, F_{k}");
        }
    }
    // The joint angles: right arm solid, its mirror joints dashed in the same colours.
    let angles = shown(&figures::sweep::joint_angles(&data)).unwrap();
    let keys: Vec<Key> = angles.panels[0].legend.iter().map(|e| e.key).collect();
    assert_eq!(texts(&angles.panels[0].legend), ["α1", "β1", "β2", "γ2", "α4", "β4", "β3", "γ3"]);
    for i in 0..4 {
        match (keys[i], keys[i + 4]) {
            (Key::Line { style: Style::Solid, colour: a }, Key::Line { style: Style::Dashed, colour: b }) => assert_eq!(a, b),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn the_stiffness_figure_shows_the_linearised_arm_for_each_setting() {
    let data = figures::collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 10.0 }).unwrap();
    let fig = dynamics::stiffness(&data, -90.0, 90.0, 45.0);
    let s = shown(&fig).unwrap();
    on_axes(&s);
    let settings = ["α1 = 0°, α4 = 0°", "α1 = -10°, α4 = 10°", "α1 = -20°, α4 = 20°"];
    let rows = stiffness::table(&data.params, &Rig::default(), &solver::sweep::grid(-90.0, 90.0, 45.0));
    let y_labels: Vec<&str> = s.panels.iter().map(|p| p.y_label.as_str()).collect();
    assert_eq!(y_labels, ["J_arm [kg·m²]", "b_arm [N·m·s/rad]", "c_arm [N·m/rad]", "f_n [Hz]"]);
    for p in &s.panels {
        assert_eq!(texts(&p.legend), settings);
        assert!(p.x.range.start < -90.0 && p.x.range.end > 90.0 && p.x.labels().contains(&"0".to_owned()), "{:?}", p.x);
    }
    // f_n at α = ∓20°, the README's 1.32 → 1.69 → 2.69 Hz rise, as drawn.
    let f_n: Vec<f64> =
        rows.iter().filter_map(|r| r.as_ref().ok()).filter(|r| r.setting == (-20.0, 20.0)).map(|r| r.admittance.f_n).collect();
    let drawn: Vec<f64> = s.panels[3].curves[2].runs.concat().iter().map(|p| p.1).collect();
    assert_eq!(drawn, f_n);
    assert!(drawn.windows(2).skip(2).all(|w| w[1] > w[0]), "rises from 0° to 90°: {drawn:?}");
}

#[test]
fn the_rig_and_bode_figures_show_the_run_and_its_identification() {
    let data = figures::collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 10.0 }).unwrap();
    let run = dynamics::rig_run(&data, 45.0).unwrap();
    let rig = shown(&dynamics::rig_time(&run, (-20.0, 20.0))).unwrap();
    on_axes(&rig);
    assert_eq!(texts(&rig.panels[0].legend), ["M_dist (motor excitation)", "M_driver (hands on the wheel)"]);
    assert_eq!(rig.panels.iter().map(|p| p.x.range.clone()).collect::<Vec<_>>(), [0.0..20.0, 0.0..20.0, 0.0..20.0]);
    let omega: Vec<f64> = rig.panels[2].curves[0].runs.concat().iter().map(|p| p.1).collect();
    assert_eq!(omega, run.omega);

    let ids = dynamics::identifications(std::slice::from_ref(&run)).unwrap();
    let bode = shown(&dynamics::bode(&ids)).unwrap();
    on_axes(&bode);
    assert_eq!(texts(&bode.legend), ["SWA 45° measured", "SWA 45° fit", "fit band 0.61–20 Hz"]);
    let id = &ids[0];
    for (p, y) in bode.panels.iter().zip(["|H_adm| [dB re 1 rad/(N·m·s)]", "Phase of H_adm [°]", "Coherence γ² [–]"]) {
        assert!(p.x.log && p.legend.is_empty(), "{}", p.title);
        assert_eq!((p.x_label.as_str(), p.y_label.as_str()), ("Frequency [Hz]", y));
        // Every measured frequency up to 25 Hz but the DC bin, which a log axis cannot show.
        let freq: Vec<f64> = p.curves[0].runs.concat().iter().map(|q| q.0).collect();
        let expected: Vec<f64> = id.adm.freq.iter().copied().filter(|&f| f > 0.0 && f <= 25.0).collect();
        assert_eq!(freq, expected, "{}", p.title);
        assert_eq!(p.bands, [id.fit.band_used]);
    }
    // The resonance near f_n in the drawn gain, the phase through 0° near it.
    let gain = &bode.panels[0].curves[0].runs.concat();
    let peak = gain.iter().fold((0.0, f64::NEG_INFINITY), |m, &q| if q.1 > m.1 { q } else { m });
    assert!((peak.0 - id.fit.f_n).abs() < 0.15 * id.fit.f_n, "peak at {} Hz, f_n {}", peak.0, id.fit.f_n);
    assert!(bode.panels[1].y.ticks.contains(&0.0) && bode.panels[1].y.ticks.iter().all(|t| t % 45.0 == 0.0));
}

#[test]
fn the_arm_picture_shows_the_posture_of_each_row() {
    let data = figures::collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 30.0 }).unwrap();
    let picture = arm3d::arm_3d(&data).unwrap();
    let s = arm3d::shown(&picture).unwrap();
    assert!(s.title.contains("α1 = −20°, α4 = 20°"), "{}", s.title);
    assert_eq!(s.panels.iter().map(|p| p.title.as_str()).collect::<Vec<_>>(), ["SWA −60°", "SWA −30°", "SWA 0°", "SWA 30°", "SWA 60°"]);
    assert_eq!(s.legend.len(), 7);
    for (p, panel) in s.panels.iter().zip(&picture.panels) {
        let row = data.sweeps[data.main].rows.iter().find(|r| r.swa_deg == panel.swa_deg).unwrap();
        assert_eq!(panel.q, row.q, "the row's posture, not solved again");
        assert_eq!(p.angles[0][0], format!("β1 = {:.1}°", row.q[q::BETA1].to_degrees()).replace('-', "−"));
        for (hand, grip) in [(2, 0), (3, 1)] {
            let (a, b) = (p.joints[hand], p.grips[grip]);
            assert!((a.0 - b.0).abs() <= 1 && (a.1 - b.1).abs() <= 1, "SWA {}: hand {a:?}, grip {b:?}", panel.swa_deg);
        }
    }
}

use arm_dynamics::figures::muscle;
use arm_dynamics::model::generated::muscle as m;
use arm_dynamics::model::muscles::{MuscleOptions, at_angle};

/// The muscle figures draw, on their axes, and at SWA 0° show what the muscle model gives there.
#[test]
fn the_muscle_figures_show_the_muscle_model() {
    let data = figures::collect(&Params::default(), &SweepRange { from: -60.0, to: 60.0, step: 10.0 }).unwrap();
    let sweep = muscle::muscle_sweep(&data, -60.0, 60.0, 2.5);
    let (activations, stiffness_k) = (muscle::muscle_activations(&sweep), muscle::joint_stiffness(&sweep));
    let versus = muscle::stiffness_muscles(&data, -90.0, 90.0, 5.0);
    for fig in [&activations, &stiffness_k, &versus] {
        assert!(figures::NAMES.contains(&fig.name), "{}", fig.name);
        let s = shown(fig).unwrap_or_else(|e| panic!("{}: {e}", fig.name));
        on_axes(&s);
        for (p, panel) in s.panels.iter().zip(&fig.panels) {
            assert_eq!(texts(&p.legend), panel.series.iter().map(|s| s.label.as_str()).collect::<Vec<_>>(), "{}", fig.name);
            assert!(p.curves.iter().all(|c| !c.runs.is_empty()), "{}: `{}`", fig.name, p.title);
        }
    }
    // The model at SWA 0° for the main setting (−20°/20°), solved on its own.
    let setting = data.sweeps[data.main].setting;
    let arm = Arm::new(data.params.clone().with_shoulders(setting.0, setting.1));
    let at = at_angle(&arm, 0.0, &MuscleOptions::default(), None).unwrap();
    let at_zero = |fig: &arm_dynamics::figures::engine::Figure, panel: usize, label: &str| {
        let s = fig.panels[panel].series.iter().find(|s| s.label == label).unwrap_or_else(|| panic!("no `{label}`"));
        s.y[s.x.iter().position(|&x| x == 0.0).unwrap()]
    };
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{what}: drawn {a}, the model {b}");
    for (panel, label, muscle) in [
        (0, "right: bic_long_r", m::BIC_LONG_R),
        (0, "left: bic_short_l", m::BIC_SHORT_L),
        (1, "right: fcr_r", m::FCR_R),
        (2, "right: delt_ant_r", m::DELT_ANT_R),
        (2, "left: delt_ant_l", m::DELT_ANT_L),
        (3, "left: delt_post_l", m::DELT_POST_L),
    ] {
        close(at_zero(&activations, panel, label), at.muscles[muscle].activation, label);
    }
    assert!(at.muscles[m::DELT_ANT_R].activation > 0.1, "DA holds the wheel at 0°: {}", at.muscles[m::DELT_ANT_R].activation);
    for (panel, label, j) in [(0, "K_β1β1 (right)", q::BETA1), (1, "K_β3β3 (left)", q::BETA3), (2, "K_γ2γ2 (right)", q::GAMMA2)] {
        close(at_zero(&stiffness_k, panel, label), at.stiffness[j][j], label);
    }
    // f_n at 0° with the muscles: the rig's equilibrium there, the muscles solved on its (q₀, τ₀).
    let rig = Rig::default();
    let solve = |arm: &Arm, swa: f64, q0: &[f64; 8], tau0: &[f64; 8]| {
        arm_dynamics::model::muscles::solve(arm, swa, q0, tau0, &MuscleOptions::default(), None).and_then(|m| m.impedance()).map_err(|e| {
            arm_dynamics::model::impedance::ImpedanceSourceError { source_name: "the muscle model", swa_deg: swa, error: Box::new(e) }
        })
    };
    let rows = stiffness::table_with(&data.params, &rig, &[0.0], solve);
    let constant = stiffness::table(&data.params, &rig, &[0.0]);
    for (row, fixed) in rows.iter().zip(&constant) {
        let (row, fixed) = (row.as_ref().unwrap(), fixed.as_ref().unwrap());
        let name = format!("α1 = {}°, α4 = {}°", row.setting.0, row.setting.1);
        close(at_zero(&versus, 1, &format!("{name}, muscles")), row.admittance.f_n, &name);
        assert_eq!(at_zero(&versus, 1, &format!("{name}, constant")), fixed.admittance.f_n, "{name}");
        assert!(row.admittance.f_n > 2.0 * fixed.admittance.f_n, "{name}: the muscles stiffen the arm");
    }
}

//! `driver-arm study --model NAME`: the thesis's study (the three shoulder
//! settings over SWA −60°…60°, [`crate::experiments::study`]) for a redundant
//! arm model (issue 14), whose postures are equilibria of its joint springs
//! ([`crate::model::redundant`]) rather than the unique solution of the
//! eight-hinge arm.
//!
//! Per setting it writes what `driver-arm sweep --model NAME` writes (spec §8
//! with the reactions for the free-abduction arm; every coordinate and its
//! torque for the variants with new joints) and finds: the reach of the
//! continuation over ±180°, and per coordinate the range it moves through, its
//! peak |τ| and how linear τ is in its own angle. The range is the question
//! the thesis leaves open (ch. 4 §4): which joints take up the wheel's motion.

use std::fmt;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use solver::equilibrium::PathError;
use solver::sweep::{grid, sweep_many};

use crate::experiments::rig::Rig;
use crate::experiments::study::{LineFit, SETTINGS, StudyError, file_name};
use crate::experiments::sweep::{HEADER, Row};
use crate::experiments::variants::{NewJoints, Variant, VariantSweep};
use crate::model::generated::NQ;
use crate::model::params::Params;
use crate::model::redundant::PostureLaw;
use crate::model::statics::statics;
use crate::output::{AtomicFile, FiniteCsv};

/// The variant, its springs and its posture law: what the study is run on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    /// The arm model.
    pub variant: Variant,
    /// The new joints' springs and dampers.
    pub joints: NewJoints,
    /// How the posture is chosen on the rim.
    pub law: PostureLaw,
}

/// What one setting's sweep of a redundant model shows.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantFindings {
    /// (α1, α4) of the rest posture, in degrees.
    pub setting: (f64, f64),
    /// The CSV written.
    pub file: PathBuf,
    /// The coordinates, in the model's order.
    pub coordinates: Vec<&'static str>,
    /// Rows written.
    pub rows: usize,
    /// The angles of the grid with no equilibrium, and why.
    pub unreachable: Vec<(f64, PathError)>,
    /// The continuation's range over ±180° \[deg\].
    pub reach: Option<(f64, f64)>,
    /// Per coordinate: the least and the largest angle over the sweep \[deg\].
    pub range: Vec<(f64, f64)>,
    /// Per coordinate: the largest |τ| over the sweep [N·m] and the SWA where it occurs \[deg\].
    pub peak_tau: Vec<(f64, f64)>,
    /// Per coordinate: τ against its own angle (degrees).
    pub linearity: Vec<LineFit>,
}

impl VariantFindings {
    fn new(setting: (f64, f64), file: PathBuf, sweep: &VariantSweep) -> Self {
        let n = sweep.coordinates.len();
        let mut f = VariantFindings {
            setting,
            file,
            coordinates: sweep.coordinates.clone(),
            rows: 0,
            unreachable: sweep.missing.clone(),
            reach: None,
            range: vec![(f64::INFINITY, f64::NEG_INFINITY); n],
            peak_tau: vec![(0.0, 0.0); n],
            linearity: vec![LineFit::default(); n],
        };
        for row in &sweep.rows {
            f.rows += 1;
            for i in 0..n {
                let (deg, t) = (row.q[i].to_degrees(), row.tau[i]);
                f.range[i] = (f.range[i].0.min(deg), f.range[i].1.max(deg));
                if t.abs() > f.peak_tau[i].0 {
                    f.peak_tau[i] = (t.abs(), row.swa_deg);
                }
                f.linearity[i].add(deg, t);
            }
        }
        f
    }
}

/// Runs the study of `model` for `params` (its shoulder angles replaced by
/// each setting): one CSV per setting in `dir` (the files of the eight-hinge
/// study, [`file_name`]), over `from..=to` in `step` degrees, the reach over
/// ±180° in `reach_step` degrees (the command's `--reach-step`), the
/// settings in parallel.
pub fn run(
    model: &Model,
    params: &Params,
    dir: &Path,
    [from, to, step]: [f64; 3],
    reach_step: f64,
) -> Result<Vec<VariantFindings>, StudyError> {
    model.joints.validate().map_err(StudyError::Model)?;
    std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.to_owned(), source })?;
    let (angles, wide) = (grid(from, to, step), grid(-180.0, 180.0, reach_step));
    let rig = Rig::default();
    let results = sweep_many(&SETTINGS, |&setting| -> Result<VariantFindings, StudyError> {
        let p = params.clone().with_shoulders(setting.0, setting.1);
        let solve = |grid: &[f64]| -> Result<VariantSweep, StudyError> {
            let found = model.variant.sweep(&p, &rig, &model.joints, grid, model.law).map_err(|e| StudyError::Model(e.to_string()))?;
            found.map_err(|source| StudyError::Posture { setting, source })
        };
        let sweep = solve(&angles)?;
        let path = dir.join(file_name(setting));
        let io = |source| StudyError::of_io(&path, source);
        let mut file = AtomicFile::create(&path).map_err(io)?;
        let mut csv = FiniteCsv::new(&mut file);
        write_csv(model.variant, &p, &sweep, &mut csv).and_then(|()| csv.flush()).map_err(io)?;
        file.commit().map_err(io)?;
        let mut findings = VariantFindings::new(setting, path.clone(), &sweep);
        findings.reach = solve(&wide)?.reached();
        Ok(findings)
    });
    results.into_iter().collect()
}

/// The CSV of `driver-arm sweep --model`: spec §8 with the reactions for the
/// free-abduction arm (the eight-hinge kernels' statics at each equilibrium),
/// [`VariantSweep::header`]'s columns for the others.
fn write_csv(variant: Variant, p: &Params, sweep: &VariantSweep, out: &mut impl std::io::Write) -> std::io::Result<()> {
    if variant == Variant::FreeAbduction {
        let model = p.model();
        let mut data = Default::default();
        writeln!(out, "{HEADER}")?;
        for posed in &sweep.rows {
            let q: [f64; NQ] = std::array::from_fn(|i| posed.q[i]);
            let row = Row { swa_deg: posed.swa_deg, q, statics: statics(p, &model, &q, posed.swa_deg, &mut data) };
            writeln!(out, "{}", row.csv())?;
        }
    } else {
        writeln!(out, "{}", sweep.header())?;
        for posed in &sweep.rows {
            writeln!(out, "{}", VariantSweep::line(posed))?;
        }
    }
    Ok(())
}

/// The table of a redundant model's study for the terminal and `findings.txt`.
pub struct VariantTable<'a>(pub &'a [VariantFindings]);

impl fmt::Display for VariantTable<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Some(first) = self.0.first() else { return Ok(()) };
        let row = |f: &mut fmt::Formatter<'_>, label: &str, cell: &dyn Fn(&VariantFindings) -> String| -> fmt::Result {
            write!(f, "  {label:<20}")?;
            for s in self.0 {
                write!(f, "{:>24}", cell(s))?;
            }
            writeln!(f)
        };
        write!(f, "{:<22}", "rest shoulders (α1, α4)")?;
        for s in self.0 {
            write!(f, "{:>24}", format!("({}°, {}°)", s.setting.0, s.setting.1))?;
        }
        writeln!(f)?;
        write!(f, "{:<22}", "reach over ±180°")?;
        for s in self.0 {
            let r = s.reach.map_or("none".to_owned(), |(lo, hi)| format!("{lo:.1}° … {hi:.1}°"));
            write!(f, "{r:>24}")?;
        }
        writeln!(f)?;
        let names = &first.coordinates;
        writeln!(f, "range over the sweep [deg]")?;
        for (i, name) in names.iter().enumerate() {
            row(f, name, &|s| format!("{:.2} … {:.2}", s.range[i].0, s.range[i].1))?;
        }
        writeln!(f, "peak |τ| [N·m] (at SWA)")?;
        for (i, name) in names.iter().enumerate() {
            row(f, name, &|s| format!("{:.3} ({:.0}°)", s.peak_tau[i].0, s.peak_tau[i].1))?;
        }
        writeln!(f, "τ against its own angle: slope [N·m/deg], R²")?;
        for (i, name) in names.iter().enumerate() {
            row(f, name, &|s| match (s.linearity[i].slope(), s.linearity[i].r2()) {
                (Some(b), Some(r2)) => format!("{b:+.4}, {r2:.4}"),
                _ => "—".to_owned(),
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::posture::Arm;

    /// The free-abduction study's CSV is the eight-hinge study's format with
    /// the abductions moving; its postures are those of `sweep --model
    /// free-abduction` (model::redundant's own path, other code), and the
    /// findings are the CSV's columns.
    #[test]
    fn the_free_abduction_study_writes_the_sweep_of_its_postures() {
        let dir = std::env::temp_dir().join(format!("variant-study-{}", std::process::id()));
        let model = Model { variant: Variant::FreeAbduction, joints: NewJoints::default(), law: PostureLaw::Equilibrium };
        let (p, from, to, step) = (Params::default(), -60.0, 60.0, 30.0);
        let found = run(&model, &p, &dir, [from, to, step], 2.0).unwrap();
        assert_eq!(found.len(), 3);
        for f in &found {
            let arm = Arm::new(p.clone().with_shoulders(f.setting.0, f.setting.1));
            let mut direct = Vec::new();
            crate::experiments::sweep::write_sweep_free_abduction(&arm, &grid(from, to, step), PostureLaw::Equilibrium, &mut direct)
                .unwrap()
                .unwrap();
            let ours = std::fs::read_to_string(&f.file).unwrap();
            let (ours, direct) = (ours.lines().collect::<Vec<_>>(), String::from_utf8(direct).unwrap());
            assert_eq!(ours.len(), 6, "the header and 5 angles");
            for (a, b) in ours.iter().zip(direct.lines()).skip(1) {
                let (a, b): (Vec<f64>, Vec<f64>) =
                    (a.split(',').map(|v| v.parse().unwrap()).collect(), b.split(',').map(|v| v.parse().unwrap()).collect());
                for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                    assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "setting {:?}, column {k}: {x} vs {y}", f.setting);
                }
            }
            assert_eq!(f.rows, 5);
            let alpha1: Vec<f64> = ours[1..].iter().map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap().to_degrees()).collect();
            let lo = alpha1.iter().copied().fold(f64::INFINITY, f64::min);
            assert_eq!(f.range[0].0, lo, "the range is the column's");
            assert!(f.range[0].1 - f.range[0].0 > 1.0, "the free abduction moves: {:?}", f.range[0]);
            let (lo, hi) = f.reach.unwrap();
            assert!(lo < -100.0 && hi > 100.0, "past the locked arm's reach: {lo} … {hi}");
        }
        let table = VariantTable(&found).to_string();
        assert!(table.contains("alpha1") && table.contains("reach over ±180°"), "{table}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}

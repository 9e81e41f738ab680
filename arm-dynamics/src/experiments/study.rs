//! The thesis's study (ch. 4 §4.1–4.3, appendix ): the three shoulder
//! settings (α1, α4) = (0°, 0°), (−10°, 10°), (−20°, 20°) over SWA −60°…60°,
//! their reach limits, and what the model shows: peak joint torques, shoulder
//! against elbow, and how linear each joint's torque is in its own angle.
//!
//! The statistics are accumulated row by row while the CSV is written, so the
//! study's memory does not grow with the number of angles.

use std::fmt;
use std::path::{Path, PathBuf};

use solver::sweep::{grid, sweep_many};

use crate::experiments::sweep::Row;
use crate::experiments::sweep::{SweepReport, write_sweep};
use crate::model::generated::NQ;
use crate::model::params::Params;
use crate::model::posture::{Arm, PostureError};
use crate::output::{AtomicFile, FiniteCsv, NonFiniteCell, non_finite};

/// The shoulder settings of the thesis, degrees.
pub const SETTINGS: [(f64, f64); 3] = [(0.0, 0.0), (-10.0, 10.0), (-20.0, 20.0)];

/// A least-squares line y = a + b x accumulated point by point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LineFit {
    n: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
}

impl LineFit {
    /// Adds a point.
    pub fn add(&mut self, x: f64, y: f64) {
        self.n += 1.0;
        self.sx += x;
        self.sy += y;
        self.sxx += x * x;
        self.sxy += x * y;
        self.syy += y * y;
    }

    /// The slope b, if x varied.
    pub fn slope(&self) -> Option<f64> {
        let d = self.n * self.sxx - self.sx * self.sx;
        (self.n >= 2.0 && d > 1e-12 * self.n * self.sxx.max(1e-300)).then(|| (self.n * self.sxy - self.sx * self.sy) / d)
    }

    /// R², the share of the variance of y the line explains (1: exactly linear).
    pub fn r2(&self) -> Option<f64> {
        let dx = self.n * self.sxx - self.sx * self.sx;
        let dy = self.n * self.syy - self.sy * self.sy;
        let c = self.n * self.sxy - self.sx * self.sy;
        (self.slope().is_some() && dy > 0.0).then(|| c * c / (dx * dy))
    }
}

/// What one setting's sweep shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Findings {
    /// (α1, α4) in degrees.
    pub setting: (f64, f64),
    /// The CSV written.
    pub file: PathBuf,
    /// Rows written.
    pub rows: usize,
    /// The angles of the grid with no posture, and why.
    pub unreachable: Vec<(f64, PostureError)>,
    /// The natural branch's range over ±180° (degrees, at the study's reach step).
    pub reach: Option<(f64, f64)>,
    /// Per coordinate: the largest |τ| over the sweep and the SWA where it occurs.
    pub peak_tau: [(f64, f64); NQ],
    /// Per coordinate: τ against its own angle (degrees).
    pub linearity: [LineFit; NQ],
    /// The largest reaction moment magnitude at A, B, F, E [N·m].
    pub peak_moment: [f64; 4],
}

impl Findings {
    fn new(setting: (f64, f64), file: PathBuf) -> Self {
        Findings {
            setting,
            file,
            rows: 0,
            unreachable: Vec::new(),
            reach: None,
            peak_tau: [(0.0, 0.0); NQ],
            linearity: [LineFit::default(); NQ],
            peak_moment: [0.0; 4],
        }
    }

    fn add(&mut self, row: &Row) {
        self.rows += 1;
        for i in 0..NQ {
            let t = row.statics.tau[i];
            if t.abs() > self.peak_tau[i].0 {
                self.peak_tau[i] = (t.abs(), row.swa_deg);
            }
            self.linearity[i].add(row.q[i].to_degrees(), t);
        }
        for (j, r) in row.statics.reactions.iter().enumerate() {
            let m = r.moment;
            self.peak_moment[j] = self.peak_moment[j].max((m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt());
        }
    }
}

/// Why the study stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A file could not be written.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// No posture at θ = 0 for a setting.
    #[error("shoulders ({}°, {}°): {source}", setting.0, setting.1)]
    Posture {
        /// The setting.
        setting: (f64, f64),
        /// The cause.
        source: PostureError,
    },
    /// A redundant model could not be set up (its parameters or springs).
    #[error("{0}")]
    Model(String),
    /// A number of a setting's sweep is not finite; its file is not written.
    #[error("`{}`: {cell}", path.display())]
    NonFinite {
        /// The file not written.
        path: PathBuf,
        /// The cell.
        cell: NonFiniteCell,
    },
}

impl StudyError {
    /// An error writing `path`: [`StudyError::NonFinite`] if a [`FiniteCsv`] refused a cell, else [`StudyError::Io`].
    pub(crate) fn of_io(path: &Path, source: std::io::Error) -> Self {
        match non_finite(&source) {
            Some(cell) => StudyError::NonFinite { path: path.to_owned(), cell: cell.clone() },
            None => StudyError::Io { path: path.to_owned(), source },
        }
    }
}

/// The file name of a setting's sweep: `alpha_-10_10.csv`.
pub fn file_name(setting: (f64, f64)) -> String {
    format!("alpha_{}_{}.csv", setting.0, setting.1)
}

/// The resolution of the reach search over ±180° \[deg\] (`study --reach-step`'s default).
pub const REACH_STEP: f64 = 0.1;

/// Runs the study for `params` (its shoulder angles replaced by each
/// setting): one CSV per setting in `dir`, over `from..=to` in `step`
/// degrees, the reach over ±180° in `reach_step` degrees ([`REACH_STEP`] for
/// the command's default), the settings in parallel.
pub fn run(params: &Params, dir: &Path, [from, to, step]: [f64; 3], reach_step: f64) -> Result<Vec<Findings>, StudyError> {
    std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.to_owned(), source })?;
    let angles = grid(from, to, step);
    let wide = grid(-180.0, 180.0, reach_step);
    let results = sweep_many(&SETTINGS, |&setting| -> Result<Findings, StudyError> {
        let arm = Arm::new(params.clone().with_shoulders(setting.0, setting.1));
        let path = dir.join(file_name(setting));
        let io = |source| StudyError::of_io(&path, source);
        let mut findings = Findings::new(setting, path.clone());
        let mut file = AtomicFile::create(&path).map_err(io)?;
        let report: SweepReport = write_sweep(&arm, &angles, &mut FiniteCsv::new(&mut file), |row| findings.add(row))
            .map_err(io)?
            .map_err(|source| StudyError::Posture { setting, source })?;
        file.commit().map_err(io)?;
        findings.unreachable = report.unreachable;
        // The reach limits: the branch over ±180°, nothing kept but the range.
        let reach = arm.sweep(&wide, |_, _| Ok::<(), ()>(())).unwrap_or_else(|()| unreachable!("the sink never fails"));
        findings.reach = reach.map_err(|source| StudyError::Posture { setting, source })?.reached;
        Ok(findings)
    });
    results.into_iter().collect()
}

/// The study's table for the terminal and `findings.txt`.
pub struct Table<'a>(pub &'a [Findings]);

impl fmt::Display for Table<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let joints = [
            (2, "β1 shoulder R"),
            (3, "β2 elbow R"),
            (6, "γ2 elbow R"),
            (0, "α1 shoulder R"),
            (5, "β4 shoulder L"),
            (4, "β3 elbow L"),
            (7, "γ3 elbow L"),
            (1, "α4 shoulder L"),
        ];
        write!(f, "{:<22}", "shoulders (α1, α4)")?;
        for s in self.0 {
            write!(f, "{:>20}", format!("({}°, {}°)", s.setting.0, s.setting.1))?;
        }
        writeln!(f)?;
        write!(f, "{:<22}", "reach on the branch")?;
        for s in self.0 {
            let r = s.reach.map_or("none".to_owned(), |(lo, hi)| format!("{lo:.1}° … {hi:.1}°"));
            write!(f, "{r:>20}")?;
        }
        writeln!(f)?;
        writeln!(f, "peak |τ| [N·m] (at SWA)")?;
        for (i, name) in joints {
            write!(f, "  {name:<20}")?;
            for s in self.0 {
                let (t, at) = s.peak_tau[i];
                write!(f, "{:>20}", format!("{t:.3} ({at:.0}°)"))?;
            }
            writeln!(f)?;
        }
        writeln!(f, "peak |M| at the joint [N·m]")?;
        for (j, name) in ["A shoulder R", "B elbow R", "F shoulder L", "E elbow L"].iter().enumerate() {
            write!(f, "  {name:<20}")?;
            for s in self.0 {
                write!(f, "{:>20.3}", s.peak_moment[j])?;
            }
            writeln!(f)?;
        }
        writeln!(f, "τ against its own angle: slope [N·m/deg], R²")?;
        for (i, name) in joints {
            if i < 2 {
                continue; // α is locked: its angle does not vary.
            }
            write!(f, "  {name:<20}")?;
            for s in self.0 {
                let fit = &s.linearity[i];
                let cell = match (fit.slope(), fit.r2()) {
                    (Some(b), Some(r2)) => format!("{b:+.4}, {r2:.4}"),
                    _ => "—".to_owned(),
                };
                write!(f, "{cell:>20}")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::LineFit;

    #[test]
    fn a_line_is_fitted_exactly() {
        let mut fit = LineFit::default();
        for x in [-2.0, 0.0, 1.0, 5.0] {
            fit.add(x, 3.0 - 0.5 * x);
        }
        assert!((fit.slope().unwrap() + 0.5).abs() < 1e-12);
        assert!((fit.r2().unwrap() - 1.0).abs() < 1e-12);
        let mut flat = LineFit::default();
        flat.add(1.0, 2.0);
        flat.add(1.0, 3.0);
        assert_eq!(flat.slope(), None, "x did not vary");
    }

    #[test]
    fn a_parabola_is_not_linear() {
        let mut fit = LineFit::default();
        for k in -10..=10 {
            let x = k as f64;
            fit.add(x, x * x);
        }
        assert!(fit.r2().unwrap() < 0.01);
    }
}

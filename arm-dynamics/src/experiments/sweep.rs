//! The sweep over SWA: one row per angle (the posture, τ and the joint
//! reactions) and its CSV form (spec §8), the rows streamed as they are solved.

use std::io::{self, Write};

use solver::model::StaticsData;
use solver::sweep::{SweepSummary, Values};

use solver::equilibrium::PathError;

use crate::model::generated::NQ;
use crate::model::impedance::Impedance;
use crate::model::posture::{Arm, PostureError};
use crate::model::redundant::{PostureLaw, free_abduction, with_abduction};
use crate::model::statics::{Statics, statics};

/// The header of spec §8, in order.
pub const HEADER: &str = "swa_deg,m_str,\
alpha1,alpha4,beta1,beta2,beta3,beta4,gamma2,gamma3,\
tau_alpha1,tau_alpha4,tau_beta1,tau_beta2,tau_beta3,tau_beta4,tau_gamma2,tau_gamma3,\
shoulder_r_Fx,shoulder_r_Fy,shoulder_r_Fz,shoulder_r_Mx,shoulder_r_My,shoulder_r_Mz,\
elbow_r_Fx,elbow_r_Fy,elbow_r_Fz,elbow_r_Mx,elbow_r_My,elbow_r_Mz,\
shoulder_l_Fx,shoulder_l_Fy,shoulder_l_Fz,shoulder_l_Mx,shoulder_l_My,shoulder_l_Mz,\
elbow_l_Fx,elbow_l_Fy,elbow_l_Fz,elbow_l_Mx,elbow_l_My,elbow_l_Mz";

/// A solved angle of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The steering wheel angle \[deg\].
    pub swa_deg: f64,
    /// The posture q \[rad\].
    pub q: [f64; NQ],
    /// Torques and reactions there.
    pub statics: Statics,
}

impl Row {
    /// The 42 values in the order of [`HEADER`]: SWA, M_str, q, τ (both in the
    /// order of the generated coordinates), then force and moment of each reaction.
    pub fn values(&self) -> [f64; 42] {
        const Q: usize = 2;
        const TAU: usize = Q + NQ;
        const REACTIONS: usize = TAU + NQ;
        let mut v = [0.0; 42];
        v[0] = self.swa_deg;
        v[1] = self.statics.m_str;
        v[Q..TAU].copy_from_slice(&self.q);
        v[TAU..REACTIONS].copy_from_slice(&self.statics.tau);
        for (j, r) in self.statics.reactions.iter().enumerate() {
            let at = REACTIONS + 6 * j;
            v[at..at + 3].copy_from_slice(&r.force);
            v[at + 3..at + 6].copy_from_slice(&r.moment);
        }
        v
    }

    /// The CSV line (no newline); numbers in the shortest form that reads back exactly.
    pub fn csv(&self) -> String {
        let mut s = String::with_capacity(42 * 22);
        for (i, x) in self.values().iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            s.push_str(&format!("{x}"));
        }
        s
    }
}

/// What a sweep wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepReport {
    /// The solver's summary (the range in degrees).
    pub summary: SweepSummary,
    /// The angles that got no row, with the reason, in order.
    pub unreachable: Vec<(f64, PostureError)>,
}

/// Writes the CSV of spec §8 for every angle of `grid` (degrees) to `out`:
/// the header, then one row per reachable angle as it is solved; `each` is
/// called with every row (for statistics or progress), after it is written.
/// The unreachable angles are kept, every one ([`stream_sweep`] keeps a few).
pub fn write_sweep<V: Values + ?Sized>(
    arm: &Arm,
    grid: &V,
    out: &mut dyn Write,
    mut each: impl FnMut(&Row),
) -> io::Result<Result<SweepReport, PostureError>> {
    writeln!(out, "{HEADER}")?;
    sweep_rows(arm, grid, |row| {
        writeln!(out, "{}", row.csv())?;
        each(row);
        Ok(())
    })
}

/// The rows of a sweep (posture, τ and reactions at every reachable angle of
/// `grid`, degrees), each passed to `sink` in order as it is solved: what
/// [`write_sweep`] writes and the figures draw. A sink error stops the sweep.
pub fn sweep_rows<E, V: Values + ?Sized>(
    arm: &Arm,
    grid: &V,
    mut sink: impl FnMut(&Row) -> Result<(), E>,
) -> Result<Result<SweepReport, PostureError>, E> {
    let mut unreachable = Vec::new();
    let result = sweep_each(arm, grid, |r| match r {
        Ok(row) => sink(row),
        Err(missing) => {
            unreachable.push(missing);
            Ok(())
        }
    })?;
    Ok(result.map(|summary| SweepReport { summary, unreachable }))
}

/// The sweep itself: every angle of `grid` (degrees) in order to `sink`, a
/// solved one as its [`Row`], an unreachable one as the angle and the reason.
/// Nothing is kept: memory does not grow with the grid. A sink error stops
/// the sweep.
pub fn sweep_each<E, V: Values + ?Sized>(
    arm: &Arm,
    grid: &V,
    mut sink: impl FnMut(Result<&Row, (f64, PostureError)>) -> Result<(), E>,
) -> Result<Result<SweepSummary, PostureError>, E> {
    let mut data = StaticsData::default();
    arm.sweep(grid, |swa, r| match r {
        Ok(q) => sink(Ok(&Row { swa_deg: swa, q: *q, statics: statics(&arm.params, &arm.model, q, swa, &mut data) })),
        Err(e) => sink(Err((swa, e))),
    })
}

/// Angles with no row, kept in bounded memory: how many, the first with its
/// reason, and the first [`Missing::RUNS`] runs of consecutive angles (a sweep
/// of 10⁸ angles past the arm's reach has 10⁸ of them, and usually two runs).
#[derive(Clone, Debug, PartialEq)]
pub struct Missing<E> {
    /// How many angles.
    pub count: usize,
    /// The first, and why.
    pub first: Option<(f64, E)>,
    /// Runs of consecutive grid angles `(lowest, highest)`, in order, at most [`Missing::RUNS`].
    pub runs: Vec<(f64, f64)>,
    /// Runs after those (their angles are in `count`).
    pub more_runs: usize,
    step: f64,
    last: Option<f64>,
}

impl<E> Missing<E> {
    /// The most runs kept.
    pub const RUNS: usize = 20;

    /// None yet, on a grid of `step`.
    pub fn new(step: f64) -> Self {
        Missing { count: 0, first: None, runs: Vec::new(), more_runs: 0, step, last: None }
    }

    /// One more angle (angles come in ascending order).
    pub fn push(&mut self, swa: f64, e: E) {
        let step = self.step;
        let continues = self.last.is_some_and(|hi| (swa - hi - step).abs() < 1e-9 * step.max(1.0));
        self.count += 1;
        self.last = Some(swa);
        if self.first.is_none() {
            self.first = Some((swa, e));
        }
        if continues {
            // A run past those kept is only counted.
            if let (Some((_, hi)), 0) = (self.runs.last_mut(), self.more_runs) {
                *hi = swa;
            }
        } else if self.runs.len() < Self::RUNS {
            self.runs.push((swa, swa));
        } else {
            self.more_runs += 1;
        }
    }

    /// The runs as "−90° … −75.5°, 80°", and ", and N more runs" past those kept.
    pub fn ranges(&self) -> String {
        let mut parts: Vec<String> =
            self.runs.iter().map(|&(lo, hi)| if hi > lo { format!("{lo}° … {hi}°") } else { format!("{lo}°") }).collect();
        if self.more_runs > 0 {
            parts.push(format!("and {} more runs", self.more_runs));
        }
        parts.join(", ")
    }
}

/// What [`stream_sweep`] wrote: the solver's summary and the angles with no
/// row, in bounded memory.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamReport {
    /// The solver's summary (the range in degrees).
    pub summary: SweepSummary,
    /// The angles that got no row.
    pub unreachable: Missing<PostureError>,
}

/// [`write_sweep`] in memory that does not grow with the grid: the same CSV,
/// row by row, and of the unreachable angles only a bounded [`Missing`]
/// (`step` joins them into runs). What `driver-arm sweep` writes.
pub fn stream_sweep<V: Values + ?Sized>(
    arm: &Arm,
    grid: &V,
    step: f64,
    out: &mut dyn Write,
    mut each: impl FnMut(&Row),
) -> io::Result<Result<StreamReport, PostureError>> {
    writeln!(out, "{HEADER}")?;
    let mut unreachable = Missing::new(step);
    let found = sweep_each(arm, grid, |r| {
        match r {
            Ok(row) => {
                writeln!(out, "{}", row.csv())?;
                each(row);
            }
            Err((swa, e)) => unreachable.push(swa, e),
        }
        Ok::<(), io::Error>(())
    })?;
    Ok(found.map(|summary| StreamReport { summary, unreachable }))
}

/// The rows a redundant sweep wrote, and the angles without an equilibrium with the reason.
pub type RedundantSweep = (usize, Vec<(f64, PathError)>);

/// [`write_sweep`] for the arm with free shoulder abductions (issue 14): the
/// same columns (the abductions now move), the posture of each angle the
/// equilibrium of [`free_abduction`] under `law` with the default joint
/// springs ([`with_abduction`]). Returns the rows written and the angles
/// without an equilibrium, with the reason.
pub fn write_sweep_free_abduction(
    arm: &Arm,
    grid: &[f64],
    law: PostureLaw,
    out: &mut dyn Write,
) -> io::Result<Result<RedundantSweep, PostureError>> {
    let found = match free_abduction(arm, &with_abduction(Impedance::default()).stiffness, law, grid) {
        Ok(f) => f,
        Err(e) => return Ok(Err(e)),
    };
    writeln!(out, "{HEADER}")?;
    let (mut data, mut rows, mut missing) = (StaticsData::default(), 0, Vec::new());
    for (&swa, f) in grid.iter().zip(found) {
        match f {
            Ok((q, _)) => {
                let row = Row { swa_deg: swa, q, statics: statics(&arm.params, &arm.model, &q, swa, &mut data) };
                writeln!(out, "{}", row.csv())?;
                rows += 1;
            }
            Err(e) => missing.push((swa, e)),
        }
    }
    Ok(Ok((rows, missing)))
}

/// Unreachable angles as ranges: "−90° … −75.5°, 80°" (consecutive grid values joined).
pub fn angle_ranges(angles: &[f64], step: f64) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < angles.len() {
        let mut j = i;
        while j + 1 < angles.len() && (angles[j + 1] - angles[j] - step).abs() < 1e-9 * step.max(1.0) {
            j += 1;
        }
        parts.push(if j > i { format!("{}° … {}°", angles[i], angles[j]) } else { format!("{}°", angles[i]) });
        i = j + 1;
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of spec §8 names the coordinates and their torques in the
    /// order of the generated model's q, so the columns of [`Row::values`] are theirs.
    #[test]
    fn the_header_follows_the_generated_coordinates() {
        let columns: Vec<&str> = HEADER.split(',').collect();
        assert_eq!(columns.len(), 42);
        assert_eq!(columns[2..2 + NQ], crate::model::generated::COORDINATES);
        let torques: Vec<String> = crate::model::generated::COORDINATES.iter().map(|c| format!("tau_{c}")).collect();
        assert_eq!(columns[2 + NQ..2 + 2 * NQ], torques);
    }

    #[test]
    fn the_header_has_the_42_names_of_the_spec() {
        let names: Vec<&str> = HEADER.split(',').collect();
        assert_eq!(names.len(), 42);
        assert_eq!((names[0], names[10], names[18], names[41]), ("swa_deg", "tau_alpha1", "shoulder_r_Fx", "elbow_l_Mz"));
    }

    /// The missing angles are kept as runs, at most [`Missing::RUNS`], however many there are.
    #[test]
    fn missing_angles_are_runs_in_bounded_memory() {
        let mut m = Missing::new(0.5);
        for a in [-90.0, -89.5, -89.0, 80.0] {
            m.push(a, a as i32);
        }
        assert_eq!((m.count, m.first, m.ranges()), (4, Some((-90.0, -90)), "-90° … -89°, 80°".to_owned()));
        let mut many = Missing::new(1.0);
        for k in 0..1000 {
            // Runs of three angles with a gap of one: 250 runs.
            if k % 4 != 3 {
                many.push(k as f64, ());
            }
        }
        assert_eq!((many.count, many.runs.len(), many.more_runs), (750, Missing::<()>::RUNS, 250 - Missing::<()>::RUNS));
        assert_eq!(many.runs[19], (76.0, 78.0));
        assert!(many.ranges().ends_with("76° … 78°, and 230 more runs"), "{}", many.ranges());
        assert_eq!(m.ranges(), angle_ranges(&[-90.0, -89.5, -89.0, 80.0], 0.5), "as the report of every angle says it");
    }

    #[test]
    fn ranges_join_consecutive_angles() {
        assert_eq!(angle_ranges(&[-90.0, -89.5, -89.0, 80.0], 0.5), "-90° … -89°, 80°");
        assert_eq!(angle_ranges(&[], 1.0), "");
    }
}

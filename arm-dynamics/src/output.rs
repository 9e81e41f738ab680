//! Files that are either complete or absent, and the sweep as CSV.
//!
//! An output file is written to `<name>.partial` beside its target and renamed
//! into place only when everything was written; on any error (or a panic
//! unwinding through) the partial file is removed, so a file with the target's
//! name is always complete.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use solver::model::StaticsData;
use solver::sweep::SweepSummary;

use crate::posture::{Arm, PostureError};
use crate::row::{HEADER, Row};
use crate::statics::statics;

/// A file being written, renamed into place by [`commit`](AtomicFile::commit).
pub struct AtomicFile {
    target: PathBuf,
    partial: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `target` (through `target.partial`).
    pub fn create(target: &Path) -> io::Result<Self> {
        let mut partial = target.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let writer = BufWriter::new(File::create(&partial)?);
        Ok(AtomicFile { target: target.to_owned(), partial, writer: Some(writer) })
    }

    /// Flushes and moves the file into place.
    pub fn commit(mut self) -> io::Result<()> {
        if let Some(w) = self.writer.take() {
            w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        }
        std::fs::rename(&self.partial, &self.target)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.as_mut().map_or(Ok(0), |w| w.write(buf))
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer.as_mut().map_or(Ok(()), |w| w.flush())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.partial);
        }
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
pub fn write_sweep(
    arm: &Arm,
    grid: &[f64],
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
pub fn sweep_rows<E>(arm: &Arm, grid: &[f64], mut sink: impl FnMut(&Row) -> Result<(), E>) -> Result<Result<SweepReport, PostureError>, E> {
    let mut data = StaticsData::default();
    let mut unreachable = Vec::new();
    let result = arm.sweep(grid, |swa, r| -> Result<(), E> {
        match r {
            Ok(q) => sink(&Row { swa_deg: swa, q: *q, statics: statics(&arm.params, &arm.model, q, swa, &mut data) })?,
            Err(e) => unreachable.push((swa, e)),
        }
        Ok(())
    })?;
    Ok(result.map(|summary| SweepReport { summary, unreachable }))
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

    #[test]
    fn a_failed_write_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("arm-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.csv");
        {
            let mut f = AtomicFile::create(&target).unwrap();
            writeln!(f, "half").unwrap();
            // Dropped without commit: as if an error had stopped the sweep.
        }
        assert!(!target.exists() && !dir.join("out.csv.partial").exists());
        let mut f = AtomicFile::create(&target).unwrap();
        writeln!(f, "whole").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "whole\n");
    }

    #[test]
    fn ranges_join_consecutive_angles() {
        assert_eq!(angle_ranges(&[-90.0, -89.5, -89.0, 80.0], 0.5), "-90° … -89°, 80°");
        assert_eq!(angle_ranges(&[], 1.0), "");
    }
}

//! What the commands say besides their files: the text on standard output
//! (the study's table, the fits, the files written) and the notes on
//! standard error (unreachable angles, the rig's speed). Kept apart from the
//! commands so that the wording of each report is in one place, and each is a
//! `String` a test can read.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use solver::dynamics::RunReport;

use crate::experiments::stiffness::Failure;
use crate::experiments::study::{Findings, Table};
use crate::experiments::sweep::{SweepReport, angle_ranges};
use crate::experiments::variant_study::{VariantFindings, VariantTable};
use crate::figures::Drawn;
use crate::identify::Identification;

/// "wrote:" and the files, one a line.
pub fn files(written: &[PathBuf]) -> String {
    let mut s = "wrote:\n".to_owned();
    for p in written {
        let _ = writeln!(s, "  {}", p.display());
    }
    s
}

/// The study's table, then the files it wrote with their rows, the table's own file last.
pub fn study(findings: &[Findings], table_file: &Path) -> String {
    Table(findings).to_string() + &study_files(findings.iter().map(|f| (&f.file, f.rows)), table_file)
}

/// A redundant model's study table ([`VariantTable`]), then its files as [`study`].
pub fn variant_study(findings: &[VariantFindings], table_file: &Path) -> String {
    VariantTable(findings).to_string() + &study_files(findings.iter().map(|f| (&f.file, f.rows)), table_file)
}

fn study_files<'a>(files: impl Iterator<Item = (&'a PathBuf, usize)>, table_file: &Path) -> String {
    let mut s = "wrote:\n".to_owned();
    for (file, rows) in files {
        let _ = writeln!(s, "  {} ({rows} rows)", file.display());
    }
    let _ = writeln!(s, "  {}", table_file.display());
    s
}

/// Per shoulder setting, the angles of the study with no posture and why the first failed.
pub fn study_unreachable(findings: &[Findings], step: f64) -> String {
    unreachable_settings(findings.iter().map(|f| (f.setting, &f.unreachable[..])), step)
}

/// [`study_unreachable`] for a redundant model's study: the angles with no equilibrium.
pub fn variant_study_unreachable(findings: &[VariantFindings], step: f64) -> String {
    unreachable_settings(findings.iter().map(|f| (f.setting, &f.unreachable[..])), step)
}

fn unreachable_settings<'a, E: std::fmt::Display + 'a>(settings: impl Iterator<Item = ((f64, f64), &'a [(f64, E)])>, step: f64) -> String {
    let mut s = String::new();
    for (setting, unreachable) in settings.filter(|(_, u)| !u.is_empty()) {
        let angles: Vec<f64> = unreachable.iter().map(|(a, _)| *a).collect();
        let _ =
            writeln!(s, "shoulders ({}°, {}°): unreachable at {}: {}", setting.0, setting.1, angle_ranges(&angles, step), unreachable[0].1);
    }
    s
}

/// The angles of a sweep with no row, and why the first failed.
pub fn sweep_unreachable(report: &SweepReport, angles: usize, step: f64) -> String {
    if report.unreachable.is_empty() {
        return String::new();
    }
    let missing: Vec<f64> = report.unreachable.iter().map(|(a, _)| *a).collect();
    format!(
        "unreachable ({} of {angles} angles, no row): {}\n  first: {}\n",
        missing.len(),
        angle_ranges(&missing, step),
        report.unreachable[0].1
    )
}

/// The stiffness table's angles with no row.
pub fn stiffness_failures(failed: &[&Failure]) -> String {
    let mut s = String::new();
    for (setting, swa, e) in failed {
        let _ = writeln!(s, "shoulders ({}°, {}°), SWA {swa}°: no row: {e}", setting.0, setting.1);
    }
    s
}

/// The muscle sweep's angles with no row (unreachable, or a torque the muscles cannot produce).
pub fn muscle_failures(failed: &[&crate::model::muscles::MuscleFailure]) -> String {
    failed.iter().map(|e| format!("no row: {e}\n")).collect()
}

/// The thesis estimate's angles with no row.
pub fn thesis_stiffness_failures(failed: &[&crate::experiments::thesis_stiffness::Failure]) -> String {
    let mut s = String::new();
    for (setting, swa, e) in failed {
        let _ = writeln!(s, "shoulders ({}°, {}°), SWA {swa}°: no row: {e}", setting.0, setting.1);
    }
    s
}

/// The rig's run: steps, speed, constraint residual.
pub fn rig_run(report: &RunReport, dt: f64, wall: Duration) -> String {
    let wall = wall.as_secs_f64();
    format!(
        "{} steps of {dt} s: {:.1} s simulated in {:.3} s ({:.0}× real time); largest constraint residual {:.1e} m\n",
        report.steps,
        report.t_end,
        wall,
        report.t_end / wall,
        report.max_residual
    )
}

/// The figures drawn, with the time they took.
pub fn figures(drawn: &Drawn, wall: Duration) -> String {
    let mut s = format!("wrote {} files in {:.2} s:\n", drawn.files.len(), wall.as_secs_f64());
    for f in &drawn.files {
        let _ = writeln!(s, "  {}", f.display());
    }
    s
}

/// Per shoulder setting, the angles left out of the figures' curves.
pub fn figures_unreachable(drawn: &Drawn, step: f64) -> String {
    let mut s = String::new();
    for (setting, angles) in &drawn.unreachable {
        let _ =
            writeln!(s, "shoulders ({}°, {}°): unreachable, left out of the curves: {}", setting.0, setting.1, angle_ranges(angles, step));
    }
    s
}

/// The fits, one row per log, and the files written.
pub fn fits(results: &[Identification], written: &[PathBuf]) -> String {
    let mut s = format!(
        "{:<28} {:>8} {:>20} {:>20} {:>20} {:>14} {:>6} {:>16}\n",
        "log", "SWA °", "J_arm kg·m²", "b_arm N·m·s/rad", "c_arm N·m/rad", "f_n Hz", "ζ", "RMS dB / °"
    );
    for id in results {
        let f = &id.fit;
        let _ = writeln!(
            s,
            "{:<28} {:>8} {:>9.5} ± {:<8.5} {:>9.4} ± {:<8.4} {:>9.3} ± {:<8.3} {:>6.3} ± {:<5.3} {:>6.3} {:>7.2} / {:<6.2}",
            id.source,
            id.swa_deg.map_or("-".into(), |a| format!("{a:.1}")),
            f.j_arm,
            f.sigma[0],
            f.b_arm,
            f.sigma[1],
            f.c_arm,
            f.sigma[2],
            f.f_n,
            f.sigma_f_n,
            f.zeta,
            f.rms_gain_db,
            f.rms_phase_deg
        );
    }
    if let Some(f) = results.first().map(|id| &id.fit) {
        let _ = writeln!(
            s,
            "± one standard uncertainty ({}); the 95 % intervals (± {:.2} σ) are in each _fit.json and in fits.csv",
            f.method.name(),
            crate::identify::fit::Z95
        );
    }
    s + &files(written)
}

/// What the identification warns of, one a line, for standard error.
pub fn frf_warnings(results: &[Identification]) -> String {
    results.iter().flat_map(|id| &id.warnings).map(|w| format!("{w}\n")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_names_its_unreachable_ranges() {
        let e = crate::model::posture::PostureError::OffBranchAtStart;
        let report = SweepReport { unreachable: vec![(99.0, e), (100.0, e), (105.0, e)], ..Default::default() };
        let text = sweep_unreachable(&report, 11, 1.0);
        assert!(text.starts_with("unreachable (3 of 11 angles, no row): 99° … 100°, 105°\n  first: the posture at SWA 0°"), "{text}");
        assert_eq!(sweep_unreachable(&SweepReport::default(), 11, 1.0), "");
    }

    #[test]
    fn files_are_listed_one_a_line() {
        assert_eq!(files(&["a.csv".into(), "b/c.png".into()]), "wrote:\n  a.csv\n  b/c.png\n");
    }
}

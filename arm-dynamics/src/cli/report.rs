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
use crate::experiments::sweep::{StreamReport, angle_ranges};
use crate::experiments::variant_study::{VariantFindings, VariantTable};
use crate::figures::Drawn;
use crate::figures::engine::format_tick;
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

/// The angles of a sweep with no row, as runs, and why the first failed.
pub fn sweep_unreachable(report: &StreamReport, angles: usize) -> String {
    let m = &report.unreachable;
    let Some((_, first)) = &m.first else { return String::new() };
    format!("unreachable ({} of {angles} angles, no row): {}\n  first: {first}\n", m.count, m.ranges())
}

/// The failures of a run over many angles, in memory that does not grow
/// with them: the first [`Failures::KEEP`] lines as they were said, then
/// only how many more. A run of 10⁸ angles past the arm's reach must not
/// keep, nor print, 10⁸ messages.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Failures {
    text: String,
    count: usize,
}

impl Failures {
    /// The most lines kept.
    pub const KEEP: usize = 20;

    /// One more failure, said as `line`.
    pub fn push(&mut self, line: impl std::fmt::Display) {
        if self.count < Self::KEEP {
            let _ = writeln!(self.text, "{line}");
        }
        self.count += 1;
    }

    /// How many failures.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The lines kept, and a last one with how many more there were.
    pub fn text(&self) -> String {
        let mut s = self.text.clone();
        if self.count > Self::KEEP {
            let _ = writeln!(s, "… and {} more angles with no row ({} in all)", self.count - Self::KEEP, self.count);
        }
        s
    }
}

/// A stiffness table's angle with no row.
pub fn stiffness_failure((setting, swa, e): &Failure) -> String {
    format!("shoulders ({}°, {}°), SWA {swa}°: no row: {e}", setting.0, setting.1)
}

/// The muscle sweep's angle with no row (unreachable, or a torque the muscles cannot produce).
pub fn muscle_failure(e: &crate::model::muscles::MuscleFailure) -> String {
    format!("no row: {e}")
}

/// The thesis estimate's angle with no row.
pub fn thesis_stiffness_failure((setting, swa, e): &crate::experiments::thesis_stiffness::Failure) -> String {
    format!("shoulders ({}°, {}°), SWA {swa}°: no row: {e}", setting.0, setting.1)
}

/// What a run would cost if it is absurd, said before it starts: `count`
/// units (samples, angles) at `seconds_each` and `bytes_each` of output each
/// (rough bounds measured on a release build), and `change`, the options
/// that make it smaller. `None` below 10 minutes and 1 GB, a run nobody need
/// be warned of.
pub fn long_run(count: f64, unit: &str, seconds_each: f64, bytes_each: f64, change: &str) -> Option<String> {
    let (seconds, bytes) = (count * seconds_each, count * bytes_each);
    if seconds < 600.0 && bytes < 1e9 {
        return None;
    }
    let time = match seconds {
        s if s < 3600.0 => format!("{:.0} min", s / 60.0),
        s if s < 2.0 * 86400.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.0} days", s / 86400.0),
    };
    let size = if bytes < 1e9 { format!("{:.0} MB", bytes / 1e6) } else { format!("{:.1} GB", bytes / 1e9) };
    Some(format!(
        "warning: {count:.3e} {unit}: this run will take about {time} and write about {size}; {change} to make it smaller (Ctrl-C stops it and leaves no file)\n"
    ))
}

/// The rig's run: steps, speed, constraint residual, and the Adams methods'
/// largest local-error estimate.
pub fn rig_run(report: &RunReport, dt: f64, wall: Duration) -> String {
    let wall = wall.as_secs_f64();
    // The Adams methods estimate their local error; the others report none (0).
    let estimate = if report.max_local_error > 0.0 {
        format!("; largest local-error estimate {:.1e} rad", report.max_local_error)
    } else {
        String::new()
    };
    format!(
        "{} steps of {dt} s: {:.1} s simulated in {:.3} s ({:.0}× real time); largest constraint residual {:.1e} m{estimate}\n",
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

/// `driver-arm emg`'s table on standard output: per log and channel, how its
/// envelope goes with the measured SWA and torque and with the model's
/// activation and joint torque (r, and the linearity R²), then the files.
pub fn emg(analyses: &[crate::emg::LogAnalysis], written: &[PathBuf]) -> String {
    let mut s = String::new();
    let cell =
        |f: &Option<crate::emg::Fit>| f.map_or_else(|| format!("{:>13}", "–"), |f| format!("{:>6.3} {:>6.3}", f.r, f.line.r_squared));
    for a in analyses {
        let _ = writeln!(
            s,
            "{} ({:.1} s at {} Hz envelopes): r and R² of each envelope against",
            a.source,
            a.t.last().copied().unwrap_or(0.0) - a.t.first().copied().unwrap_or(0.0),
            envelope_rate(a)
        );
        let _ = writeln!(s, "  {:<6} {:<8} {:>13} {:>13} {:>13} {:>13}  model muscles", "", "label", "SWA", "M_str", "model a", "model τ");
        for (c, r) in a.channels.iter().zip(&a.relations) {
            let _ = writeln!(
                s,
                "  {:<6} {:<8} {} {} {} {}  {} ({})",
                c.name(),
                c.label,
                cell(&r.swa),
                cell(&r.torque),
                cell(&r.model_activation),
                cell(&r.model_torque),
                c.model_names(),
                crate::model::generated::COORDINATES[c.muscle.joint(c.side)]
            );
        }
    }
    s + &files(written)
}

/// The envelopes' rate of `a` [Hz], from its time base.
fn envelope_rate(a: &crate::emg::LogAnalysis) -> String {
    match a.t[..] {
        [t0, t1, ..] => format_tick(1.0 / (t1 - t0)),
        _ => "–".into(),
    }
}

/// `driver-arm assist`'s table on standard output: per speed, the angles
/// covered and, at the last of them, F_rack·R_p, M_str and M_in, with the
/// boost curve's largest assist; then the cells left out and the files.
pub fn assist(rows: &[steering::AssistRow], curves: &[steering::BoostCurve], failed: usize, written: &[PathBuf]) -> String {
    let mut s = format!("{:>10} {:>17} {:>12} {:>12} {:>12} {:>14}\n", "speed", "SWA", "F_rack·R_p", "M_str", "M_in", "max boost");
    for v in crate::experiments::assist::distinct(rows.iter().map(|r| r.v_mps)) {
        let at: Vec<&steering::AssistRow> = rows.iter().filter(|r| r.v_mps == v).collect();
        let (Some(first), Some(last)) = (at.first(), at.last()) else { continue };
        let boost = curves.iter().find(|c| c.v_mps == v).and_then(|c| c.assist_nm.iter().copied().reduce(f64::max));
        let _ = writeln!(
            s,
            "{:>6} km/h {:>7.1}…{:>6.1}° {:>9.3} N·m {:>8.3} N·m {:>8.3} N·m {:>14}",
            format_tick(v * 3.6),
            first.swa_rad.to_degrees(),
            last.swa_rad.to_degrees(),
            last.rack_torque_nm,
            last.m_str_nm,
            last.m_in_nm,
            boost.map_or_else(|| "–".to_owned(), |b| format!("{b:.3} N·m"))
        );
    }
    if failed > 0 {
        let _ = writeln!(s, "{failed} cells of the grid have no steady state or no value (said on standard error)");
    }
    s + &files(written)
}

/// `driver-arm population`'s note on standard output: how many drivers in
/// how long on how many threads, how many failed, then the files.
pub fn population(
    p: &crate::experiments::population::Population,
    timing: crate::experiments::population::Timing,
    written: &[PathBuf],
) -> String {
    let wall = timing.wall.as_secs_f64();
    let n = p.options.n;
    let mut s = format!(
        "{n} drivers over {} angles in {wall:.2} s on {} threads: {:.1} drivers/s, {:.2} ms a driver per thread\n",
        p.options.grid_deg.len(),
        timing.threads,
        n as f64 / wall.max(1e-9),
        1e3 * wall * timing.threads as f64 / n as f64
    );
    let f = &p.failures;
    if f.drivers > 0 {
        let _ = writeln!(
            s,
            "{} drivers failed at some angle ({} at every one): their values there are left out of the bands (said on standard error and in summary.json)",
            f.drivers, f.drivers_without_any
        );
    }
    s + &files(written)
}

/// The drivers of a population that failed somewhere, for standard error:
/// the first [`crate::experiments::population::Failures::KEEP`] with their
/// first failure, then how many more.
pub fn population_failures(p: &crate::experiments::population::Population) -> String {
    let f = &p.failures;
    let angles = p.options.grid_deg.len();
    let mut s = String::new();
    for d in &f.first {
        let _ = writeln!(
            s,
            "driver {} ({}, {} m, {} kg): no τ at {} and no c_arm at {} of {angles} angles; first at SWA {}°: {}",
            d.index,
            d.sex.name(),
            d.stature_m,
            d.body_mass_kg,
            d.tau_angles,
            d.c_arm_angles,
            d.first.0,
            d.first.1
        );
    }
    if f.drivers > f.first.len() as u64 {
        let _ = writeln!(s, "… and {} more drivers with failures ({} in all)", f.drivers - f.first.len() as u64, f.drivers);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::sweep::Missing;

    #[test]
    fn a_sweep_names_its_unreachable_ranges() {
        let e = crate::model::posture::PostureError::OffBranchAtStart;
        let mut unreachable = Missing::new(1.0);
        for a in [99.0, 100.0, 105.0] {
            unreachable.push(a, e);
        }
        let report = StreamReport { summary: Default::default(), unreachable };
        let text = sweep_unreachable(&report, 11);
        assert!(text.starts_with("unreachable (3 of 11 angles, no row): 99° … 100°, 105°\n  first: the posture at SWA 0°"), "{text}");
        assert_eq!(sweep_unreachable(&StreamReport { summary: Default::default(), unreachable: Missing::new(1.0) }, 11), "");
    }

    /// However many failures, the first [`Failures::KEEP`] are said and the rest counted.
    #[test]
    fn failures_are_bounded() {
        let mut f = Failures::default();
        assert_eq!(f.text(), "");
        for k in 0..1_000_000 {
            f.push(format_args!("SWA {k}°: no row"));
        }
        let text = f.text();
        assert_eq!((f.count(), text.lines().count()), (1_000_000, Failures::KEEP + 1));
        assert!(text.starts_with("SWA 0°: no row\nSWA 1°: no row\n"), "{text}");
        assert!(text.ends_with("SWA 19°: no row\n… and 999980 more angles with no row (1000000 in all)\n"), "{text}");
        assert!(f.text.len() < 1000, "the lines past the first are not kept");
    }

    #[test]
    fn an_absurd_run_is_said_before_it_starts() {
        assert_eq!(long_run(20_001.0, "samples", 1e-5, 100.0, "use a larger --dt"), None);
        let w = long_run(2e10 / 1e3, "samples", 1e-5, 100.0, "use a larger --dt").unwrap();
        assert_eq!(
            w,
            "warning: 2.000e7 samples: this run will take about 3 min and write about 2.0 GB; use a larger --dt to make it smaller (Ctrl-C stops it and leaves no file)\n"
        );
        let w = long_run(1e8, "angles", 1e-4, 800.0, "use a larger --step").unwrap();
        assert!(w.contains("about 2.8 h and write about 80.0 GB; use a larger --step"), "{w}");
    }

    #[test]
    fn files_are_listed_one_a_line() {
        assert_eq!(files(&["a.csv".into(), "b/c.png".into()]), "wrote:\n  a.csv\n  b/c.png\n");
    }
}

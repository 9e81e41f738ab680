//! Arm admittance identification: from a rig log to J_arm, b_arm, c_arm
//! (thesis ch. 4 §3, eq. 40–41, appendix B-2; spec §7).
//!
//! The pipeline, one module per stage:
//!
//! 1. [`log`]: read a CSV log (time, the torque the rig's motor applies, the
//!    wheel angle and/or angular velocity), with uniform sampling checked.
//! 2. [`welch`]: the Welch-averaged H1 estimate of the frequency responses
//!    torque → angle and torque → angular velocity, with the coherence.
//! 3. [`fit`]: J_arm, b_arm, c_arm of H_adm(jω) = jω / (c_arm − J_tot ω² + j b_tot ω)
//!    with J_tot = J_arm + J_str and b_tot = b_arm + b_str, by Levenberg–Marquardt
//!    on the log gain and the phase over the band where the coherence is high.
//!
//! It computes and writes tables; the Bode plots of what it found are figures
//! (`crate::figures::bode`).

pub mod fit;
pub mod log;
pub mod welch;

/// One curve of a Bode plot: a measured FRF and the fitted model at the same frequencies.
#[derive(Clone, Debug, PartialEq)]
pub struct BodeSeries {
    /// The legend's name (for example `SWA 45°`).
    pub label: String,
    /// Frequencies \[Hz\], ascending, all > 0.
    pub freq: Vec<f64>,
    /// Measured gain of H_adm [dB re 1 rad/(N·m·s)].
    pub gain_db: Vec<f64>,
    /// Measured phase of H_adm \[deg\].
    pub phase_deg: Vec<f64>,
    /// Coherence, 0…1.
    pub coherence: Vec<f64>,
    /// The fitted model's gain at `freq` \[dB\], if a fit was made.
    pub model_gain_db: Option<Vec<f64>>,
    /// The fitted model's phase at `freq` \[deg\].
    pub model_phase_deg: Option<Vec<f64>>,
    /// The band the fit used \[Hz\], shaded or marked on the plot.
    pub band: Option<(f64, f64)>,
}

use std::io::Write;
use std::path::{Path, PathBuf};

use realfft::num_complex::Complex64;

use crate::output::AtomicFile;
use fit::{Fit, FitError, FitOptions, h_adm};
use log::{Log, LogError};
use welch::{Frf, WelchError, WelchOptions};

/// What the identification of one log found.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The log's source.
    pub source: String,
    /// The mean wheel angle of the log \[deg\], when it has the angle.
    pub swa_deg: Option<f64>,
    /// The measured H_adm, torque → angular velocity [rad/(N·m·s)].
    pub adm: Frf,
    /// The measured torque → angle response [rad/(N·m)], when the log has the angle.
    pub angle: Option<Frf>,
    /// The fitted arm.
    pub fit: Fit,
    /// The fit's options.
    pub options: FitOptions,
    /// The estimator's options.
    pub welch: WelchOptions,
    /// Segments averaged.
    pub segments: usize,
    /// The sampling frequency \[Hz\].
    pub fs: f64,
}

/// Why a log could not be identified.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    /// The log.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The estimator.
    #[error("`{source_name}`: {error}")]
    Welch {
        /// The log.
        source_name: String,
        /// Why.
        error: WelchError,
    },
    /// The fit.
    #[error("`{source_name}`: {error}")]
    Fit {
        /// The log.
        source_name: String,
        /// Why.
        error: FitError,
    },
    /// Writing a result.
    #[error("cannot write `{path}`: {error}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        error: String,
    },
}

/// Estimates H_adm from a log and fits the arm to it. With an angular velocity
/// column H_adm is torque → velocity; with the angle only it is jω times torque → angle.
pub fn identify(log: &Log, welch: &WelchOptions, options: &FitOptions) -> Result<Identification, IdentifyError> {
    let source_name = log.source.clone();
    let response: &[f64] = match (&log.velocity, &log.angle) {
        (Some(v), _) => v,
        (None, Some(a)) => a,
        (None, None) => return Err(LogError::NoResponse(source_name).into()),
    };
    // Torque → velocity (or angle) for H_adm, and torque → angle as well when both are logged.
    let mut outputs = vec![response];
    if let (Some(_), Some(a)) = (&log.velocity, &log.angle) {
        outputs.push(a);
    }
    let s = welch::spectra(&log.torque, &outputs, log.fs(), welch)
        .map_err(|error| IdentifyError::Welch { source_name: source_name.clone(), error })?;
    let mut adm = s.frf(0);
    let angle = if outputs.len() == 2 {
        Some(s.frf(1))
    } else {
        // Only the angle was logged: torque → angle is what was measured (H_adm is jω times it, below).
        log.velocity.is_none().then(|| adm.clone())
    };
    if log.velocity.is_none() {
        for (h, f) in adm.h.iter_mut().zip(&adm.freq) {
            *h *= Complex64::new(0.0, std::f64::consts::TAU * f);
        }
    }
    let fit = fit::fit(&adm, options).map_err(|error| IdentifyError::Fit { source_name: source_name.clone(), error })?;
    Ok(Identification {
        source: source_name,
        swa_deg: log.mean_angle_deg(),
        adm,
        angle,
        fit,
        options: *options,
        welch: *welch,
        segments: s.segments,
        fs: log.fs(),
    })
}

fn db(h: Complex64) -> f64 {
    20.0 * h.norm().log10()
}

impl Identification {
    /// The fitted model at the measured frequencies.
    pub fn model(&self) -> Vec<Complex64> {
        let f = &self.fit;
        self.adm.freq.iter().map(|&x| h_adm(f.j_arm, f.b_arm, f.c_arm, f.j_str, f.b_str, x)).collect()
    }

    /// Whether the fit used frequency i.
    pub fn used(&self, i: usize) -> bool {
        let (lo, hi) = self.options.band;
        let f = self.adm.freq[i];
        f >= lo && f <= hi && self.adm.coherence[i] >= self.options.coherence
    }

    /// The curve of a Bode plot, up to `f_max` \[Hz\].
    pub fn bode(&self, label: &str, f_max: f64) -> BodeSeries {
        let model = self.model();
        let keep: Vec<usize> = (0..self.adm.freq.len()).filter(|&i| self.adm.freq[i] <= f_max).collect();
        BodeSeries {
            label: label.to_owned(),
            freq: keep.iter().map(|&i| self.adm.freq[i]).collect(),
            gain_db: keep.iter().map(|&i| db(self.adm.h[i])).collect(),
            phase_deg: keep.iter().map(|&i| self.adm.h[i].arg().to_degrees()).collect(),
            coherence: keep.iter().map(|&i| self.adm.coherence[i]).collect(),
            model_gain_db: Some(keep.iter().map(|&i| db(model[i])).collect()),
            model_phase_deg: Some(keep.iter().map(|&i| model[i].arg().to_degrees()).collect()),
            band: Some(self.fit.band_used),
        }
    }

    /// The FRF as CSV: `freq_hz, gain_db, phase_deg, coherence, model_gain_db, model_phase_deg, used`
    /// (gain of H_adm in dB re 1 rad/(N·m·s), phases in degrees, `used` 1 where the fit used the
    /// frequency), then, when the log has the angle, `angle_gain_db, angle_phase_deg, angle_coherence`
    /// of torque → angle (dB re 1 rad/(N·m)).
    pub fn frf_csv(&self) -> String {
        let model = self.model();
        let mut s = String::from("freq_hz,gain_db,phase_deg,coherence,model_gain_db,model_phase_deg,used");
        if self.angle.is_some() {
            s.push_str(",angle_gain_db,angle_phase_deg,angle_coherence");
        }
        s.push('\n');
        for (i, (h, m)) in self.adm.h.iter().zip(&model).enumerate() {
            s.push_str(&format!(
                "{},{},{},{},{},{},{}",
                self.adm.freq[i],
                db(*h),
                h.arg().to_degrees(),
                self.adm.coherence[i],
                db(*m),
                m.arg().to_degrees(),
                u8::from(self.used(i))
            ));
            if let Some(a) = &self.angle {
                s.push_str(&format!(",{},{},{}", db(a.h[i]), a.h[i].arg().to_degrees(), a.coherence[i]));
            }
            s.push('\n');
        }
        s
    }

    /// The fitted values as JSON.
    pub fn json(&self) -> serde_json::Value {
        let f = &self.fit;
        serde_json::json!({
            "log": self.source,
            "swa_deg": self.swa_deg,
            "j_arm": f.j_arm, "b_arm": f.b_arm, "c_arm": f.c_arm,
            "sigma_j_arm": f.sigma[0], "sigma_b_arm": f.sigma[1], "sigma_c_arm": f.sigma[2],
            "j_str": f.j_str, "b_str": f.b_str,
            "f_n_hz": f.f_n, "sigma_f_n_hz": f.sigma_f_n, "zeta": f.zeta,
            "rms_gain_db": f.rms_gain_db, "rms_phase_deg": f.rms_phase_deg,
            "points": f.points, "band_used_hz": [f.band_used.0, f.band_used.1],
            "band_hz": [self.options.band.0, self.options.band.1], "coherence_threshold": self.options.coherence,
            "segment": self.welch.segment, "overlap": self.welch.overlap, "segments": self.segments, "fs_hz": self.fs,
            "units": {"j": "kg m^2", "b": "N m s/rad", "c": "N m/rad", "f": "Hz", "gain": "dB re 1 rad/(N m s)"}
        })
    }
}

/// The header of the table of several logs.
pub const TABLE_HEADER: &str =
    "log,swa_deg,j_arm,sigma_j_arm,b_arm,sigma_b_arm,c_arm,sigma_c_arm,f_n_hz,sigma_f_n_hz,zeta,rms_gain_db,rms_phase_deg,points";

impl Identification {
    /// The row of [`TABLE_HEADER`].
    pub fn table_row(&self) -> String {
        let f = &self.fit;
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.source,
            self.swa_deg.map_or(String::new(), |v| v.to_string()),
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
            f.rms_phase_deg,
            f.points
        )
    }
}

/// Writes `text` to `path` whole or not at all.
pub fn write_text(path: &Path, text: &str) -> Result<(), IdentifyError> {
    let err = |e: std::io::Error| IdentifyError::Write { path: path.display().to_string(), error: e.to_string() };
    let mut f = AtomicFile::create(path).map_err(err)?;
    f.write_all(text.as_bytes()).map_err(err)?;
    f.commit().map_err(err)
}

/// What [`write_tables`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Tables {
    /// The identifications, in the order of the logs.
    pub results: Vec<Identification>,
    /// The stem each log's files are named by (`rig_45` for `rig_45.csv`).
    pub stems: Vec<String>,
    /// The logs in order of their mean SWA (the order of `fits.csv`).
    pub by_swa: Vec<usize>,
    /// The files written: per log its `_frf.csv` and `_fit.json`, then `fits.csv`.
    pub files: Vec<PathBuf>,
}

/// Identifies every log and writes, into `dir`: per log `<stem>_frf.csv` and
/// `<stem>_fit.json`; with more than one log, `fits.csv` (one row per log,
/// ordered by SWA). The first log that fails stops the run with its error.
pub fn write_tables(logs: &[Log], welch: &WelchOptions, options: &FitOptions, dir: &Path) -> Result<Tables, IdentifyError> {
    let mut results = Vec::new();
    let mut files = Vec::new();
    let write_err =
        |path: &Path, e: &dyn std::fmt::Display| IdentifyError::Write { path: path.display().to_string(), error: e.to_string() };
    let stems: Vec<String> =
        logs.iter().map(|l| Path::new(&l.source).file_stem().map_or_else(|| "log".into(), |s| s.to_string_lossy().into_owned())).collect();
    for (i, s) in stems.iter().enumerate() {
        if let Some(j) = stems[..i].iter().position(|t| t == s) {
            return Err(IdentifyError::Write {
                path: dir.join(format!("{s}_frf.csv")).display().to_string(),
                error: format!("`{}` and `{}` would both write it: give the logs different names", logs[j].source, logs[i].source),
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| write_err(dir, &e))?;
    for (log, stem) in logs.iter().zip(&stems) {
        let id = identify(log, welch, options)?;
        let csv = dir.join(format!("{stem}_frf.csv"));
        write_text(&csv, &id.frf_csv())?;
        let json = dir.join(format!("{stem}_fit.json"));
        write_text(&json, &(serde_json::to_string_pretty(&id.json()).map_err(|e| write_err(&json, &e))? + "\n"))?;
        files.extend([csv, json]);
        results.push(id);
    }
    let mut by_swa: Vec<usize> = (0..results.len()).collect();
    by_swa.sort_by(|&a, &b| results[a].swa_deg.unwrap_or(f64::NAN).total_cmp(&results[b].swa_deg.unwrap_or(f64::NAN)));
    if results.len() > 1 {
        let mut table = format!("{TABLE_HEADER}\n");
        for &i in &by_swa {
            table.push_str(&results[i].table_row());
            table.push('\n');
        }
        let path = dir.join("fits.csv");
        write_text(&path, &table)?;
        files.push(path);
    }
    Ok(Tables { results, stems, by_swa, files })
}

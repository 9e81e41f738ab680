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
pub mod uncertainty;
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
use welch::{Frf, Spectra, WelchError, WelchOptions};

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
    /// The logs fitted together (1, or more for [`identify_pooled`]).
    pub logs: usize,
    /// Risks the identification saw but did not refuse (for standard error), each naming its values.
    pub warnings: Vec<String>,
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
    /// The fit band reaches beyond what the log resolves.
    #[error("`{source_name}`: {message}")]
    Band {
        /// The log.
        source_name: String,
        /// The edge, the limit and what to do.
        message: String,
    },
    /// Logs that cannot be pooled.
    #[error("`{source_name}`: {message}")]
    Pool {
        /// The pooled fit's name.
        source_name: String,
        /// Why.
        message: String,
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

/// The name of the pooled fit of several logs: its row in `fits.csv`, its files' stem.
pub const POOLED: &str = "pooled";

/// The fewest Welch bins across the resonance's half-power bandwidth without a warning (see
/// [`resolution_warning`]).
pub const MIN_BINS_ACROSS_RESONANCE: f64 = 4.0;

/// The excitation band of a log: where S_xx is within this factor (−40 dB) of its peak. Below
/// it the response is 40 dB or more under what the peak excitation gives, and H1 rests on
/// whatever noise and leakage are there.
pub const EXCITATION_FLOOR: f64 = 1e-4;

/// Estimates H_adm from a log and fits the arm to it. With an angular velocity
/// column H_adm is torque → velocity; with the angle only it is jω times torque → angle.
pub fn identify(log: &Log, welch: &WelchOptions, options: &FitOptions) -> Result<Identification, IdentifyError> {
    identify_logs(std::slice::from_ref(log), &log.source, welch, options)
}

/// The pooled fit of several logs of one setting: their cross- and auto-spectra summed (the
/// segments of all logs averaged together, which is the H1 estimate of all the data, Bendat &
/// Piersol §9.2), one fit to that H1, and an uncertainty to which every log's noise contributes
/// ([`uncertainty`]). Named [`POOLED`]; its SWA is the mean of the logs'. The logs must have one
/// sampling frequency and the same response columns.
pub fn identify_pooled(logs: &[Log], welch: &WelchOptions, options: &FitOptions) -> Result<Identification, IdentifyError> {
    identify_logs(logs, POOLED, welch, options)
}

/// The response H_adm is read from: the velocity if logged, else the angle.
fn response(log: &Log) -> Result<&[f64], IdentifyError> {
    match (&log.velocity, &log.angle) {
        (Some(v), _) => Ok(v),
        (None, Some(a)) => Ok(a),
        (None, None) => Err(LogError::NoResponse(log.source.clone()).into()),
    }
}

fn identify_logs(logs: &[Log], source_name: &str, welch: &WelchOptions, options: &FitOptions) -> Result<Identification, IdentifyError> {
    let pool_err = |message: String| IdentifyError::Pool { source_name: source_name.to_owned(), message };
    let Some(first) = logs.first() else { return Err(pool_err("no log to fit".into())) };
    let with_velocity = first.velocity.is_some();
    let both = first.velocity.is_some() && first.angle.is_some();
    let mut all: Vec<Spectra> = Vec::with_capacity(logs.len());
    for log in logs {
        let r = response(log)?;
        if (log.velocity.is_some(), log.velocity.is_some() && log.angle.is_some()) != (with_velocity, both) {
            return Err(pool_err(format!(
                "`{}` and `{}` log different responses (angle, velocity): pool logs with the same columns",
                first.source, log.source
            )));
        }
        if (log.fs() - first.fs()).abs() > log::STEP_TOLERANCE * first.fs() {
            return Err(pool_err(format!(
                "`{}` is sampled at {} Hz and `{}` at {} Hz: pool logs of one sampling frequency",
                first.source,
                first.fs(),
                log.source,
                log.fs()
            )));
        }
        // Torque → velocity (or angle) for H_adm, and torque → angle as well when both are logged.
        let mut outputs = vec![r];
        if let (Some(_), Some(a)) = (&log.velocity, &log.angle) {
            outputs.push(a);
        }
        let s = welch::spectra(&log.torque, &outputs, log.fs(), welch)
            .map_err(|error| IdentifyError::Welch { source_name: log.source.clone(), error })?;
        all.push(s);
    }
    let mut s = all[0].clone();
    for other in &all[1..] {
        s.sxx.iter_mut().zip(&other.sxx).for_each(|(a, b)| *a += b);
        for k in 0..s.sxy.len() {
            s.sxy[k].iter_mut().zip(&other.sxy[k]).for_each(|(a, b)| *a += b);
            s.syy[k].iter_mut().zip(&other.syy[k]).for_each(|(a, b)| *a += b);
        }
        s.segments += other.segments;
    }
    let fs = first.fs();
    check_band(source_name, options, fs, welch.segment, &s)?;
    let mut adm = s.frf(0);
    let angle = if both {
        Some(s.frf(1))
    } else {
        // Only the angle was logged: torque → angle is what was measured (H_adm is jω times it, below).
        (!with_velocity).then(|| adm.clone())
    };
    if !with_velocity {
        for (h, f) in adm.h.iter_mut().zip(&adm.freq) {
            *h *= Complex64::new(0.0, std::f64::consts::TAU * f);
        }
    }
    let fit_err = |error: FitError| IdentifyError::Fit { source_name: source_name.to_owned(), error };
    let fit = fit::fit(&adm, options).map_err(fit_err)?;
    let fit = propagated(&fit, &adm, options, welch, logs, &s, with_velocity).map_err(fit_err)?;
    let swa: Vec<f64> = logs.iter().filter_map(Log::mean_angle_deg).collect();
    let swa_deg = (swa.len() == logs.len()).then(|| swa.iter().sum::<f64>() / swa.len() as f64);
    let mut warnings: Vec<String> = resolution_warning(source_name, &fit, fs, welch.segment).into_iter().collect();
    if let (Some(lo), Some(hi)) = (swa.iter().copied().reduce(f64::min), swa.iter().copied().reduce(f64::max))
        && hi - lo > 1.0
    {
        warnings.push(format!(
            "`{source_name}`: the pooled logs' mean wheel angles span {lo:.1}°…{hi:.1}°: a pooled fit is meant for logs of one setting"
        ));
    }
    Ok(Identification {
        source: source_name.to_owned(),
        swa_deg,
        adm,
        angle,
        fit,
        options: *options,
        welch: *welch,
        segments: s.segments,
        fs,
        logs: logs.len(),
        warnings,
    })
}

/// The fit with the covariance [`uncertainty`] propagates from the logs' noise.
fn propagated(
    fit: &Fit,
    adm: &Frf,
    options: &FitOptions,
    welch: &WelchOptions,
    logs: &[Log],
    pooled: &Spectra,
    with_velocity: bool,
) -> Result<Fit, FitError> {
    let used = fit::used(adm, options);
    let freq: Vec<f64> = used.iter().map(|&i| adm.freq[i]).collect();
    let a = fit.sensitivity(&freq).ok_or_else(|| {
        FitError::NotConverged("J_arm, b_arm and c_arm are not determined by the data (the fit's JᵀJ is singular)".into())
    })?;
    // Frf index i is Welch bin i + 1 (the 0 Hz bin is left out).
    let bins: Vec<usize> = used.iter().map(|&i| i + 1).collect();
    let h: Vec<Complex64> = bins.iter().map(|&i| pooled.sxy[0][i] / pooled.sxx[i]).collect();
    let sxx: Vec<f64> = bins.iter().map(|&i| pooled.sxx[i]).collect();
    // The estimator's own bias, by indirect inference: the same estimate made on the noise-free
    // response of an arm p̃ to the logged torque gives est(p̃); p̃ is moved until est(p̃) = p̂, and
    // the bias is p̂ − p̃ (see `Fit::bias`).
    let p_hat = [fit.j_arm, fit.b_arm, fit.c_arm];
    let mut p_tilde = p_hat;
    for _ in 0..BIAS_ITERATIONS {
        let again = simulated_estimate(p_tilde, fit, adm, options, welch, logs, with_velocity)?;
        for k in 0..3 {
            p_tilde[k] -= again[k] - p_hat[k];
        }
    }
    let mut noise = Vec::with_capacity(logs.len());
    for log in logs {
        let y = response(log).map_err(|e| FitError::NotConverged(e.to_string()))?;
        let r = uncertainty::residual(&log.torque, y, log.dt, uncertainty::Arm::of(p_tilde, fit), with_velocity)
            .ok_or_else(|| unstable(p_tilde))?;
        let psd = uncertainty::noise_psd(&r, welch).map_err(|e| FitError::NotConverged(e.to_string()))?;
        noise.push(uncertainty::LogNoise { torque: &log.torque, psd });
    }
    let cov = uncertainty::covariance(&noise, welch, &bins, &h, &sxx, &a);
    if cov.iter().flatten().any(|v| !v.is_finite()) {
        return Err(FitError::NotConverged("the propagated covariance of J_arm, b_arm, c_arm is not finite".into()));
    }
    Ok(fit.with_covariance(cov, fit::SigmaMethod::WelchPropagated).with_bias(std::array::from_fn(|k| p_hat[k] - p_tilde[k])))
}

/// Fixed-point steps of the bias estimate: each divides the error left by about the bias's own
/// relative size (a percent), so two leave a ten-thousandth of it.
const BIAS_ITERATIONS: usize = 2;

fn unstable(p: [f64; 3]) -> FitError {
    FitError::NotConverged(format!(
        "the arm J_arm {}, b_arm {}, c_arm {} is not stable, so its response to the log cannot be compared with the log",
        p[0], p[1], p[2]
    ))
}

/// The estimate the pipeline makes on the noise-free response of the arm `p` to the logs'
/// torques (each with the initial state that fits its log best), over the same frequencies
/// as the fit of the measurement (its coherence is used to select them).
fn simulated_estimate(
    p: [f64; 3],
    fit: &Fit,
    adm: &Frf,
    options: &FitOptions,
    welch: &WelchOptions,
    logs: &[Log],
    with_velocity: bool,
) -> Result<[f64; 3], FitError> {
    let mut pooled: Option<Spectra> = None;
    for log in logs {
        let y = response(log).map_err(|e| FitError::NotConverged(e.to_string()))?;
        let (sim, _) =
            uncertainty::simulate(&log.torque, y, log.dt, uncertainty::Arm::of(p, fit), with_velocity).ok_or_else(|| unstable(p))?;
        let s = welch::spectra(&log.torque, &[&sim], log.fs(), welch).map_err(|e| FitError::NotConverged(e.to_string()))?;
        match &mut pooled {
            None => pooled = Some(s),
            Some(t) => {
                t.sxx.iter_mut().zip(&s.sxx).for_each(|(a, b)| *a += b);
                t.sxy[0].iter_mut().zip(&s.sxy[0]).for_each(|(a, b)| *a += b);
                t.syy[0].iter_mut().zip(&s.syy[0]).for_each(|(a, b)| *a += b);
            }
        }
    }
    let Some(s) = pooled else { return Err(FitError::NotConverged("no log".into())) };
    let mut frf = s.frf(0);
    if !with_velocity {
        for (h, f) in frf.h.iter_mut().zip(&frf.freq) {
            *h *= Complex64::new(0.0, std::f64::consts::TAU * f);
        }
    }
    frf.coherence.clone_from(&adm.coherence);
    let again = fit::fit(&frf, options)?;
    Ok([again.j_arm, again.b_arm, again.c_arm])
}

/// The fit band against what the log resolves: an error naming the edge and the limit if the
/// band reaches above the Nyquist frequency fs/2, below the frequency resolution fs/N (the
/// lowest bin above 0 Hz), or beyond the excitation band (where S_xx is within
/// [`EXCITATION_FLOOR`] of its peak). A band that is not positive and ascending is left to the
/// fit's own message.
fn check_band(source_name: &str, options: &FitOptions, fs: f64, segment: usize, s: &Spectra) -> Result<(), IdentifyError> {
    let (lo, hi) = options.band;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
        return Ok(());
    }
    let err = |message: String| Err(IdentifyError::Band { source_name: source_name.to_owned(), message });
    let nyquist = fs / 2.0;
    if hi > nyquist {
        return err(format!(
            "the fit band's upper edge {hi} Hz is above the Nyquist frequency {nyquist} Hz of a log sampled at {fs} Hz; give --band with HI ≤ {nyquist}"
        ));
    }
    let resolution = fs / segment as f64;
    if lo < resolution {
        return err(format!(
            "the fit band's lower edge {lo} Hz is below the frequency resolution fs/segment = {fs}/{segment} = {resolution:.4} Hz, the lowest frequency the estimate resolves; give --band with LO ≥ {resolution:.4} or a longer --segment"
        ));
    }
    let peak = s.sxx.iter().skip(1).copied().fold(0.0, f64::max);
    let excited: Vec<usize> = (1..s.sxx.len()).filter(|&i| s.sxx[i] >= EXCITATION_FLOOR * peak).collect();
    if let (Some(&a), Some(&b)) = (excited.first(), excited.last()) {
        let (f_a, f_b) = (s.freq[a], s.freq[b]);
        if lo < f_a || hi > f_b {
            let edge = if lo < f_a { format!("lower edge {lo} Hz is below") } else { format!("upper edge {hi} Hz is above") };
            return err(format!(
                "the fit band's {edge} the excitation band {f_a:.3}–{f_b:.3} Hz (where the torque's spectrum is within 40 dB of its peak); give --band within it, or excite the band you want to fit"
            ));
        }
    }
    Ok(())
}

/// A warning if the Welch segment is too short to resolve the fitted resonance. The velocity
/// admittance jω/(c − J ω² + j b ω) has the half-power bandwidth B_r = b_tot/(2π J_tot) Hz exactly
/// (ω₂ − ω₁ = b/J); the Hann window smooths the spectra over its effective bandwidth
/// B_e = 1.5 fs/N, which flattens the peak of |H| by about (1/6)(B_e/B_r)² (the resolution bias
/// of a spectral peak, ≈ (1/3)(B_e/B_r)² in |H|² (Bendat & Piersol, *Random Data*, the resolution
/// bias error of spectral density estimates), half of it in |H|). With fewer than
/// [`MIN_BINS_ACROSS_RESONANCE`] bins (fs/N apart) across B_r that is above 2.3 %.
pub fn resolution_warning(source_name: &str, fit: &Fit, fs: f64, segment: usize) -> Option<String> {
    let b_r = (fit.b_arm + fit.b_str) / (std::f64::consts::TAU * (fit.j_arm + fit.j_str));
    let df = fs / segment as f64;
    let bins = b_r / df;
    if !(b_r.is_finite() && b_r > 0.0) || bins >= MIN_BINS_ACROSS_RESONANCE {
        return None;
    }
    let bias = (1.5 * df / b_r).powi(2) / 6.0;
    let need = (MIN_BINS_ACROSS_RESONANCE * fs / b_r).ceil();
    Some(format!(
        "warning: `{source_name}`: the Welch segment of {segment} samples resolves {df:.4} Hz, but the fitted resonance at {:.3} Hz has a half-power bandwidth of {b_r:.4} Hz: {bins:.1} bins across it (fewer than {MIN_BINS_ACROSS_RESONANCE}), so the peak is smoothed by about {:.1} % and J_arm, b_arm, c_arm are biased; use --segment {need} or longer (a longer log if it has fewer samples)",
        fit.f_n,
        100.0 * bias
    ))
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
        let ci = f.ci95();
        let mut json = serde_json::json!({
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
        });
        let uncertainty = serde_json::json!({
            "sigma_method": f.method.name(),
            "j_arm_ci95_lo": ci[0].0, "j_arm_ci95_hi": ci[0].1, "b_arm_ci95_lo": ci[1].0, "b_arm_ci95_hi": ci[1].1,
            "c_arm_ci95_lo": ci[2].0, "c_arm_ci95_hi": ci[2].1, "f_n_ci95_lo_hz": ci[3].0, "f_n_ci95_hi_hz": ci[3].1,
            "sigma_j_arm_iid": f.sigma_iid[0], "sigma_b_arm_iid": f.sigma_iid[1], "sigma_c_arm_iid": f.sigma_iid[2],
            "sigma_f_n_hz_iid": f.sigma_f_n_iid, "logs": self.logs, "warnings": self.warnings,
        });
        if let (Some(all), serde_json::Value::Object(more)) = (json.as_object_mut(), uncertainty) {
            all.extend(more);
        }
        json
    }
}

/// The header of the table of several logs: the columns it always had, then the 95 % intervals
/// (estimate ± 1.96 σ) and how σ was obtained ([`fit::SigmaMethod::name`]).
pub const TABLE_HEADER: &str = "log,swa_deg,j_arm,sigma_j_arm,b_arm,sigma_b_arm,c_arm,sigma_c_arm,f_n_hz,sigma_f_n_hz,zeta,rms_gain_db,rms_phase_deg,points,\
j_arm_ci95_lo,j_arm_ci95_hi,b_arm_ci95_lo,b_arm_ci95_hi,c_arm_ci95_lo,c_arm_ci95_hi,f_n_ci95_lo_hz,f_n_ci95_hi_hz,sigma_method";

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
        ) + &f.ci95().iter().map(|(lo, hi)| format!(",{lo},{hi}")).collect::<String>()
            + ","
            + f.method.name()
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
    /// The pooled fit of all logs, when asked for.
    pub pooled: Option<Identification>,
    /// The stem each log's files are named by (`rig_45` for `rig_45.csv`).
    pub stems: Vec<String>,
    /// The logs in order of their mean SWA (the order of `fits.csv`).
    pub by_swa: Vec<usize>,
    /// The files written: per log its `_frf.csv` and `_fit.json`, then those of the pooled fit,
    /// then `fits.csv`.
    pub files: Vec<PathBuf>,
}

/// Identifies every log and writes, into `dir`: per log `<stem>_frf.csv` and
/// `<stem>_fit.json`; with `pooled` (at least two logs) the pooled fit of all of them
/// ([`identify_pooled`]) as `pooled_frf.csv` and `pooled_fit.json`; with more than one log,
/// `fits.csv` (one row per log, ordered by SWA, then the row `pooled`). The first log that
/// fails stops the run with its error.
pub fn write_tables(logs: &[Log], welch: &WelchOptions, options: &FitOptions, pooled: bool, dir: &Path) -> Result<Tables, IdentifyError> {
    let mut results = Vec::new();
    let mut files = Vec::new();
    let write_err =
        |path: &Path, e: &dyn std::fmt::Display| IdentifyError::Write { path: path.display().to_string(), error: e.to_string() };
    if pooled && logs.len() < 2 {
        return Err(IdentifyError::Pool {
            source_name: POOLED.into(),
            message: format!("--pooled fits several logs of one setting together, but {} log was given: give two or more", logs.len()),
        });
    }
    let stems: Vec<String> =
        logs.iter().map(|l| Path::new(&l.source).file_stem().map_or_else(|| "log".into(), |s| s.to_string_lossy().into_owned())).collect();
    for (i, s) in stems.iter().enumerate() {
        let clash =
            stems[..i].iter().position(|t| t == s).map(|j| logs[j].source.as_str()).or((pooled && s == POOLED).then_some("--pooled"));
        if let Some(other) = clash {
            return Err(IdentifyError::Write {
                path: dir.join(format!("{s}_frf.csv")).display().to_string(),
                error: format!("`{other}` and `{}` would both write it: give the logs different names", logs[i].source),
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| write_err(dir, &e))?;
    let write = |id: &Identification, stem: &str, files: &mut Vec<PathBuf>| -> Result<(), IdentifyError> {
        let csv = dir.join(format!("{stem}_frf.csv"));
        write_text(&csv, &id.frf_csv())?;
        let json = dir.join(format!("{stem}_fit.json"));
        write_text(&json, &(serde_json::to_string_pretty(&id.json()).map_err(|e| write_err(&json, &e))? + "\n"))?;
        files.extend([csv, json]);
        Ok(())
    };
    for (log, stem) in logs.iter().zip(&stems) {
        let id = identify(log, welch, options)?;
        write(&id, stem, &mut files)?;
        results.push(id);
    }
    let pooled = if pooled {
        let id = identify_pooled(logs, welch, options)?;
        write(&id, POOLED, &mut files)?;
        Some(id)
    } else {
        None
    };
    let mut by_swa: Vec<usize> = (0..results.len()).collect();
    by_swa.sort_by(|&a, &b| results[a].swa_deg.unwrap_or(f64::NAN).total_cmp(&results[b].swa_deg.unwrap_or(f64::NAN)));
    if results.len() > 1 {
        let mut table = format!("{TABLE_HEADER}\n");
        for id in by_swa.iter().map(|&i| &results[i]).chain(&pooled) {
            table.push_str(&id.table_row());
            table.push('\n');
        }
        let path = dir.join("fits.csv");
        write_text(&path, &table)?;
        files.push(path);
    }
    Ok(Tables { results, pooled, stems, by_swa, files })
}

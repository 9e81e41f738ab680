//! The inertia–spring–damper fit of the arm admittance (thesis eq. 40–41; spec §7).
//!
//! ```text
//! Ĥ_adm(jω) = jω / (c_arm − J_tot ω² + j b_tot ω),   J_tot = J_arm + J_str,   b_tot = b_arm + b_str
//! ```
//!
//! with J_str and b_str the rig's own wheel (known). The parameters
//! p = (J_arm, b_arm, c_arm) minimise the mean square of the complex log error
//!
//! ```text
//! r_i = ln(Ĥ(jω_i) / H(jω_i)) = ln|Ĥ/H| + j (∠Ĥ − ∠H)     (gain error in nepers, phase error in radians)
//! ```
//!
//! over the frequencies of the band where the coherence is at least the
//! threshold: the thesis's "RMS error in gain and phase", with 1 Np (8.7 dB)
//! weighted as 1 rad (57°). Levenberg–Marquardt (the `levenberg-marquardt`
//! crate, MINPACK's algorithm) from a start read off the data: c from the
//! lowest band frequency's angle gain, J_tot from the gain's peak frequency,
//! b_tot from the peak. The Jacobian is analytic, ∂r/∂p = −(∂D/∂p)/D with
//! D = c − J_tot ω² + j b_tot ω.
//!
//! The uncertainty [`fit`] itself can give, from the residuals alone, is the
//! textbook s² (JᵀJ)⁻¹ at the optimum (s² the residual variance): it assumes
//! independent residuals, which neighbouring Welch bins of overlapping
//! Hann-windowed segments are not (adjacent bins of one Hann-windowed segment
//! correlate by 2/3, and a chirp excites each bin in only one or two of the
//! overlapping segments). On simulated logs of known truth its 95 % interval
//! covered the truth far less often than 95 % (`tests/tests/identify.rs`,
//! the README's identification section), so it is kept as [`Fit::sigma_iid`]
//! only. The uncertainty a log reports is the one [`super::uncertainty`]
//! propagates from the log's noise through the Welch estimator and this fit
//! ([`Fit::with_covariance`]); [`Fit::sensitivity`] is the fit's part of it.

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{Dyn, OMatrix, OVector, Owned, U3, Vector3};
use realfft::num_complex::Complex64;

use super::welch::Frf;

/// The rig's wheel and the fit's band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// J_str [kg·m²].
    pub j_str: f64,
    /// b_str [N·m·s/rad].
    pub b_str: f64,
    /// The frequency band \[Hz\] the fit may use.
    pub band: (f64, f64),
    /// The least coherence of a frequency the fit uses.
    pub coherence: f64,
}

impl Default for FitOptions {
    /// The wheel of the thesis's rig, J_str = 0.03 kg·m² and b_str = 0.065
    /// N·m·s/rad (thesis ch. 4 §3.2, spec §7); the band 0.5–20 Hz and the least coherence 0.8
    /// are this project's choices (the thesis's sweep spans 0.1–20 Hz).
    /// The wheel is an input of the fit, not a property of the model: the
    /// numbers are the thesis's, written here rather than taken from
    /// `experiments::rig` so that identification depends on no model (the
    /// command line passes the rig's own values).
    fn default() -> Self {
        FitOptions { j_str: 0.03, b_str: 0.065, band: (0.5, 20.0), coherence: 0.8 }
    }
}

/// The fitted arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// J_arm [kg·m²].
    pub j_arm: f64,
    /// b_arm [N·m·s/rad].
    pub b_arm: f64,
    /// c_arm [N·m/rad].
    pub c_arm: f64,
    /// One standard uncertainty of (J_arm, b_arm, c_arm): the square roots of the diagonal of
    /// [`Fit::cov`], by [`Fit::method`].
    pub sigma: [f64; 3],
    /// The covariance of (J_arm, b_arm, c_arm) that `sigma` and the 95 % intervals are read from.
    pub cov: [[f64; 3]; 3],
    /// How `cov` was obtained.
    pub method: SigmaMethod,
    /// The estimator's own bias in (J_arm, b_arm, c_arm), estimated by indirect inference
    /// (Gouriéroux, Monfort & Renault, *J. Appl. Econometrics* 8, 1993): the arm p̃ whose
    /// noise-free response to the logged torque, put through the same estimator, gives the
    /// fitted p̂; the bias is p̂ − p̃. Under a sweep the Welch estimate is biased where the
    /// windows cut the arm's ringing (about a percent in b_arm and c_arm at the defaults, of one
    /// sign in every seed and an order of magnitude above the scatter between seeds with a 2 %
    /// noise), and no spread of the data shows that. Zero until
    /// [`Fit::with_bias`]; the 95 % intervals are centred on p̂ − bias.
    pub bias: [f64; 3],
    /// s² (JᵀJ)⁻¹ at the optimum, s² the residual variance: the uncertainty if the residuals
    /// were independent (they are not; kept for comparison, see the module's documentation).
    pub sigma_iid: [f64; 3],
    /// The uncertainty of f_n from the same independent-residual covariance.
    pub sigma_f_n_iid: f64,
    /// The rig's J_str and b_str used.
    pub j_str: f64,
    /// b_str.
    pub b_str: f64,
    /// The undamped eigenfrequency √(c_arm / J_tot) / 2π \[Hz\].
    pub f_n: f64,
    /// Its uncertainty (first order, from [`Fit::cov`] of c_arm and J_arm).
    pub sigma_f_n: f64,
    /// The damping ratio b_tot / (2 √(c_arm J_tot)).
    pub zeta: f64,
    /// RMS of the gain error \[dB\].
    pub rms_gain_db: f64,
    /// RMS of the phase error \[deg\].
    pub rms_phase_deg: f64,
    /// Frequencies used.
    pub points: usize,
    /// The lowest and highest frequency used \[Hz\].
    pub band_used: (f64, f64),
    /// Evaluations of the residuals by the minimiser.
    pub evaluations: usize,
}

/// Where a fit's covariance came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SigmaMethod {
    /// s² (JᵀJ)⁻¹, independent residuals assumed (all [`fit`] alone can give).
    IndependentResiduals,
    /// The log's noise propagated through the Welch estimator and the fit ([`super::uncertainty`]).
    WelchPropagated,
}

impl SigmaMethod {
    /// The name written into the tables (`sigma_method`).
    pub fn name(self) -> &'static str {
        match self {
            SigmaMethod::IndependentResiduals => "independent-residuals",
            SigmaMethod::WelchPropagated => "welch-propagated",
        }
    }
}

/// The two-sided 95 % quantile of the standard normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

impl Fit {
    /// The variance of f_n = √(c_arm/J_tot)/2π from a covariance of (J_arm, b_arm, c_arm), to
    /// first order: ∂f/∂J = −f/(2 J_tot), ∂f/∂c = f/(2 c_arm).
    fn f_n_variance(&self, cov: &[[f64; 3]; 3]) -> f64 {
        let g = [-self.f_n / (2.0 * (self.j_arm + self.j_str)), 0.0, self.f_n / (2.0 * self.c_arm)];
        let mut v = 0.0;
        for (ga, row) in g.iter().zip(cov) {
            for (gb, c) in g.iter().zip(row) {
                v += ga * c * gb;
            }
        }
        v
    }

    /// The fit with `cov` as its covariance: `sigma`, `sigma_f_n` and the intervals follow it.
    pub fn with_covariance(mut self, cov: [[f64; 3]; 3], method: SigmaMethod) -> Fit {
        self.sigma = [cov[0][0].sqrt(), cov[1][1].sqrt(), cov[2][2].sqrt()];
        self.sigma_f_n = self.f_n_variance(&cov).sqrt();
        self.cov = cov;
        self.method = method;
        self
    }

    /// The fit with the estimator's bias `bias` (see [`Fit::bias`]).
    pub fn with_bias(mut self, bias: [f64; 3]) -> Fit {
        self.bias = bias;
        self
    }

    /// J_arm, b_arm, c_arm with the estimator's bias removed, and f_n of them.
    pub fn debiased(&self) -> [f64; 4] {
        let p: [f64; 3] = [self.j_arm - self.bias[0], self.b_arm - self.bias[1], self.c_arm - self.bias[2]];
        [p[0], p[1], p[2], (p[2] / (p[0] + self.j_str)).sqrt() / std::f64::consts::TAU]
    }

    /// The 95 % intervals (lo, hi) of J_arm, b_arm, c_arm and f_n: the estimate less its bias
    /// ([`Fit::debiased`]) ± [`Z95`] σ.
    /// The estimator is, to first order in the noise, a linear function of Gaussian-distributed
    /// segment spectra (a sum over many segments and samples: the central limit theorem), so the
    /// normal quantile is the one that applies; the coverage is checked, not assumed
    /// (`tests/tests/identify.rs`).
    pub fn ci95(&self) -> [(f64, f64); 4] {
        let at = |v: f64, s: f64| (v - Z95 * s, v + Z95 * s);
        let d = self.debiased();
        [at(d[0], self.sigma[0]), at(d[1], self.sigma[1]), at(d[2], self.sigma[2]), at(d[3], self.sigma_f_n)]
    }

    /// The first-order sensitivity of (J_arm, b_arm, c_arm) to the complex log residuals at
    /// `freq` \[Hz\] (the frequencies the fit used, in its order): with r the residuals as
    /// (Re r₀, Im r₀, Re r₁, …) and 𝐉 = ∂r/∂p at the optimum, a change δr of the data moves the
    /// optimum by δp = −(𝐉ᵀ𝐉)⁻¹𝐉ᵀ δr (Gauss–Newton linearisation at the minimum; Seber & Wild,
    /// *Nonlinear Regression*, 1989, §2.1). Returned per frequency i as three complex numbers
    /// a_qi = A_q,2i + j A_q,2i+1 with A = (𝐉ᵀ𝐉)⁻¹𝐉ᵀ, so that δp_q = −Re Σ_i conj(a_qi) δr_i.
    /// `None` if 𝐉ᵀ𝐉 is singular.
    pub fn sensitivity(&self, freq: &[f64]) -> Option<Vec<[Complex64; 3]>> {
        let p = Vector3::new(self.j_arm, self.b_arm, self.c_arm);
        let problem = Problem { freq, h: &[], j_str: self.j_str, b_str: self.b_str, p };
        let jac = problem.jacobian()?;
        let a = (jac.transpose() * &jac).try_inverse()? * jac.transpose();
        Some((0..freq.len()).map(|i| std::array::from_fn(|q| Complex64::new(a[(q, 2 * i)], a[(q, 2 * i + 1)]))).collect())
    }
}

/// The indices of the frequencies of `frf` the fit uses: in the band, with at least the
/// coherence threshold, and a finite, non-zero response.
pub fn used(frf: &Frf, opts: &FitOptions) -> Vec<usize> {
    let (lo, hi) = opts.band;
    (0..frf.freq.len())
        .filter(|&i| {
            let f = frf.freq[i];
            f >= lo && f <= hi && frf.coherence[i] >= opts.coherence && frf.h[i].norm() > 0.0 && frf.h[i].is_finite()
        })
        .collect()
}

/// Why no fit could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few frequencies pass the band and coherence test.
    #[error(
        "only {points} frequencies in {lo}–{hi} Hz have a coherence of at least {threshold}; the fit needs 6. \
         Widen --band, lower --coherence, or use a longer log or a shorter --segment"
    )]
    TooFewPoints {
        /// Frequencies that passed.
        points: usize,
        /// The band.
        lo: f64,
        /// The band.
        hi: f64,
        /// The coherence threshold.
        threshold: f64,
    },
    /// The minimiser failed.
    #[error("the fit did not converge: {0}")]
    NotConverged(String),
    /// Bad options.
    #[error("{0}")]
    Options(String),
}

/// Ĥ_adm(j 2π f) of the inertia–spring–damper (eq. 40).
pub fn h_adm(j_arm: f64, b_arm: f64, c_arm: f64, j_str: f64, b_str: f64, f: f64) -> Complex64 {
    let w = std::f64::consts::TAU * f;
    Complex64::new(0.0, w) / denominator([j_arm, b_arm, c_arm], j_str, b_str, w)
}

fn denominator(p: [f64; 3], j_str: f64, b_str: f64, w: f64) -> Complex64 {
    Complex64::new(p[2] - (p[0] + j_str) * w * w, (p[1] + b_str) * w)
}

/// The least-squares problem of the log error.
struct Problem<'a> {
    freq: &'a [f64],
    h: &'a [Complex64],
    j_str: f64,
    b_str: f64,
    p: Vector3<f64>,
}

impl Problem<'_> {
    fn errors(&self) -> impl Iterator<Item = Complex64> + '_ {
        self.freq.iter().zip(self.h).map(move |(&f, &h)| {
            let w = std::f64::consts::TAU * f;
            let model = Complex64::new(0.0, w) / denominator([self.p[0], self.p[1], self.p[2]], self.j_str, self.b_str, w);
            (model / h).ln()
        })
    }
}

impl LeastSquaresProblem<f64, Dyn, U3> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, U3>;
    type ParameterStorage = Owned<f64, U3>;

    fn set_params(&mut self, x: &Vector3<f64>) {
        self.p = *x;
    }

    fn params(&self) -> Vector3<f64> {
        self.p
    }

    fn residuals(&self) -> Option<OVector<f64, Dyn>> {
        let mut r = OVector::<f64, Dyn>::zeros(2 * self.freq.len());
        for (i, e) in self.errors().enumerate() {
            r[2 * i] = e.re;
            r[2 * i + 1] = e.im;
        }
        r.iter().all(|v| v.is_finite()).then_some(r)
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U3>> {
        let mut jac = OMatrix::<f64, Dyn, U3>::zeros(2 * self.freq.len());
        for (i, &f) in self.freq.iter().enumerate() {
            let w = std::f64::consts::TAU * f;
            let d = denominator([self.p[0], self.p[1], self.p[2]], self.j_str, self.b_str, w);
            // r = ln(jω) − ln D − ln H: ∂r/∂p = −(∂D/∂p) / D.
            let dd = [Complex64::new(-w * w, 0.0), Complex64::new(0.0, w), Complex64::new(1.0, 0.0)];
            for (k, dk) in dd.iter().enumerate() {
                let g = -dk / d;
                jac[(2 * i, k)] = g.re;
                jac[(2 * i + 1, k)] = g.im;
            }
        }
        Some(jac)
    }
}

impl FitOptions {
    /// The options alone, before any log is read: a band 0 < LO < HI, a
    /// coherence threshold in 0…1, a rig's J_str and b_str finite and ≥ 0.
    pub fn check(&self) -> Result<(), FitError> {
        let (lo, hi) = self.band;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
            return Err(FitError::Options(format!("--band {lo},{hi}: the band must be positive with LO < HI, in Hz")));
        }
        if !(0.0..=1.0).contains(&self.coherence) {
            return Err(FitError::Options(format!("--coherence {}: the least coherence must be within 0…1", self.coherence)));
        }
        if !(self.j_str.is_finite() && self.j_str >= 0.0 && self.b_str.is_finite() && self.b_str >= 0.0) {
            return Err(FitError::Options(format!(
                "--j-str {} and --b-str {}: the rig's wheel inertia and damping must be finite and ≥ 0",
                self.j_str, self.b_str
            )));
        }
        Ok(())
    }
}

/// Fits the admittance to the measured H_adm (torque → angular velocity).
pub fn fit(frf: &Frf, opts: &FitOptions) -> Result<Fit, FitError> {
    opts.check()?;
    let (lo, hi) = opts.band;
    let keep = used(frf, opts);
    let freq: Vec<f64> = keep.iter().map(|&i| frf.freq[i]).collect();
    let h: Vec<Complex64> = keep.iter().map(|&i| frf.h[i]).collect();
    if freq.len() < 6 {
        return Err(FitError::TooFewPoints { points: freq.len(), lo, hi, threshold: opts.coherence });
    }
    let start = start(&freq, &h, opts);
    let problem = Problem { freq: &freq, h: &h, j_str: opts.j_str, b_str: opts.b_str, p: start };
    let (problem, report) = LevenbergMarquardt::new().with_patience(200).minimize(problem);
    if !report.termination.was_successful() {
        return Err(FitError::NotConverged(format!("{:?} after {} evaluations", report.termination, report.number_of_evaluations)));
    }
    let p = problem.p;
    let m = 2 * freq.len();
    let (mut sum_gain, mut sum_phase) = (0.0, 0.0);
    for e in problem.errors() {
        sum_gain += e.re * e.re;
        sum_phase += e.im * e.im;
    }
    let s2 = (sum_gain + sum_phase) / (m - 3) as f64;
    let jac = problem.jacobian().unwrap_or_else(|| unreachable!("the Jacobian is always computed"));
    let cov = (jac.transpose() * &jac).try_inverse().map(|c| c * s2);
    let cov: [[f64; 3]; 3] = cov.map_or([[f64::NAN; 3]; 3], |c| std::array::from_fn(|a| std::array::from_fn(|b| c[(a, b)])));
    let (j_arm, b_arm, c_arm) = (p[0], p[1], p[2]);
    let j_tot = j_arm + opts.j_str;
    let f_n = (c_arm / j_tot).sqrt() / std::f64::consts::TAU;
    let n = freq.len() as f64;
    let fit = Fit {
        j_arm,
        b_arm,
        c_arm,
        sigma: [f64::NAN; 3],
        cov,
        method: SigmaMethod::IndependentResiduals,
        sigma_iid: [f64::NAN; 3],
        sigma_f_n_iid: f64::NAN,
        bias: [0.0; 3],
        j_str: opts.j_str,
        b_str: opts.b_str,
        f_n,
        sigma_f_n: f64::NAN,
        zeta: (b_arm + opts.b_str) / (2.0 * (c_arm * j_tot).sqrt()),
        rms_gain_db: (sum_gain / n).sqrt() * 20.0 / std::f64::consts::LN_10,
        rms_phase_deg: (sum_phase / n).sqrt().to_degrees(),
        points: freq.len(),
        band_used: (freq[0], freq[freq.len() - 1]),
        evaluations: report.number_of_evaluations,
    }
    .with_covariance(cov, SigmaMethod::IndependentResiduals);
    Ok(Fit { sigma_iid: fit.sigma, sigma_f_n_iid: fit.sigma_f_n, ..fit })
}

/// A start read off the data: |H_adm| = ω/|D| peaks at ω_n = √(c/J_tot) with
/// the value 1/b_tot, and at the lowest frequency |D| ≈ c.
fn start(freq: &[f64], h: &[Complex64], opts: &FitOptions) -> Vector3<f64> {
    let peak = (0..freq.len()).max_by(|&a, &b| h[a].norm().total_cmp(&h[b].norm())).unwrap_or(0);
    let w_n = std::f64::consts::TAU * freq[peak];
    let b_tot = 1.0 / h[peak].norm();
    let w0 = std::f64::consts::TAU * freq[0];
    let c = (w0 / h[0].norm()).max(1e-6);
    let j_tot = c / (w_n * w_n);
    Vector3::new(j_tot - opts.j_str, b_tot - opts.b_str, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(p: [f64; 3], opts: &FitOptions) -> Frf {
        let freq: Vec<f64> = (1..200).map(|i| i as f64 * 0.1).collect();
        let h = freq.iter().map(|&f| h_adm(p[0], p[1], p[2], opts.j_str, opts.b_str, f)).collect();
        Frf { coherence: vec![1.0; freq.len()], freq, h }
    }

    #[test]
    fn an_exact_response_gives_its_parameters_back() {
        let opts = FitOptions::default();
        let p = [0.076, 0.285, 7.26];
        let fit = fit(&exact(p, &opts), &opts).unwrap();
        assert!((fit.j_arm - p[0]).abs() < 1e-9 && (fit.b_arm - p[1]).abs() < 1e-9 && (fit.c_arm - p[2]).abs() < 1e-8, "{fit:?}");
        assert!(fit.rms_gain_db < 1e-6 && fit.rms_phase_deg < 1e-6);
        let want_fn = (p[2] / (p[0] + opts.j_str)).sqrt() / std::f64::consts::TAU;
        assert!((fit.f_n - want_fn).abs() < 1e-9);
        assert!((fit.band_used.0 - 0.5).abs() < 1e-12 && (fit.band_used.1 - 19.9).abs() < 1e-12);
    }

    #[test]
    fn low_coherence_frequencies_are_left_out() {
        let opts = FitOptions::default();
        let p = [0.1, 0.5, 20.0];
        let mut frf = exact(p, &opts);
        // Corrupt every frequency above 5 Hz but mark it incoherent: the fit must ignore it.
        for i in 0..frf.freq.len() {
            if frf.freq[i] > 5.0 {
                frf.h[i] *= 3.0;
                frf.coherence[i] = 0.5;
            }
        }
        let fit = fit(&frf, &opts).unwrap();
        assert!((fit.c_arm - p[2]).abs() < 1e-7 && fit.band_used.1 <= 5.0, "{fit:?}");
    }

    #[test]
    fn too_few_points_is_an_error_that_says_what_to_change() {
        let opts = FitOptions { band: (0.5, 0.9), ..FitOptions::default() };
        let e = fit(&exact([0.1, 0.5, 20.0], &opts), &opts).unwrap_err().to_string();
        assert!(e.contains("only 5 frequencies") && e.contains("--band"), "{e}");
    }
}

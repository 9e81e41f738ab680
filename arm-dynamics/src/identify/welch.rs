//! Frequency responses from sampled signals by Welch's method: the H1
//! estimator with its coherence (Bendat & Piersol, *Random Data*, §9.2;
//! Welch 1967).
//!
//! The signals are cut into segments of `segment` samples overlapping by
//! `overlap`; each has its mean removed and a Hann window applied, and is
//! transformed (a real FFT). With X_k and Y_k the transforms of segment k,
//!
//! ```text
//! S_xx = Σ_k |X_k|²     S_xy = Σ_k conj(X_k) Y_k     S_yy = Σ_k |Y_k|²
//! H1 = S_xy / S_xx      γ² = |S_xy|² / (S_xx S_yy)
//! ```
//!
//! H1 is unbiased by noise on the output y; γ² is 1 where y is a linear,
//! noise-free response of x and falls where noise or nonlinearity enter.
//! Window and FFT scaling cancel in both, so the spectra are left unscaled.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

/// Segmenting of the estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WelchOptions {
    /// Samples per segment (the frequency resolution is fs / segment).
    pub segment: usize,
    /// The fraction by which consecutive segments overlap, 0 ≤ overlap < 1.
    pub overlap: f64,
    /// Extend each signal by half a segment at both ends with its edge value
    /// (scipy's `boundary="constant"`), so that the first and last half
    /// segment are seen at the middle of a window as well as at its edge.
    pub pad: bool,
}

impl Default for WelchOptions {
    /// 8192 samples (8.2 s and 0.12 Hz at 1 kHz), 87.5 % overlap, padded:
    /// 20 segments for the rig's 20 s log. For a sweep, every frequency is
    /// excited only while the sweep passes it, and a window that rises or
    /// falls over the response's memory (the arm rings for 1/(ζ ω_n) ≈ 0.6 s)
    /// biases H1 there: long, densely overlapping segments and the padding put
    /// each passage near the middle of some windows, where the bias cancels to
    /// first order. With 4096 samples and 50 % overlap unpadded the damping of
    /// a 1.3 Hz arm came out 33 % low on noise-free data; with these defaults
    /// within 1 % (tests/tests/identify.rs).
    fn default() -> Self {
        WelchOptions { segment: 8192, overlap: 0.875, pad: true }
    }
}

/// Why no estimate could be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WelchError {
    /// Fewer samples than one segment.
    #[error("{samples} samples are fewer than one segment of {segment}: use a longer log or a shorter --segment")]
    TooShort {
        /// Samples of the signals.
        samples: usize,
        /// The segment length.
        segment: usize,
    },
    /// Bad options.
    #[error("{0}")]
    Options(String),
}

/// The averaged auto- and cross-spectra of one input and several outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectra {
    /// Frequencies \[Hz\] of the bins, 0 … fs/2.
    pub freq: Vec<f64>,
    /// S_xx.
    pub sxx: Vec<f64>,
    /// S_xy for each output.
    pub sxy: Vec<Vec<Complex64>>,
    /// S_yy for each output.
    pub syy: Vec<Vec<f64>>,
    /// Segments averaged.
    pub segments: usize,
}

/// A frequency response: H1 and the coherence at each frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct Frf {
    /// Frequencies \[Hz\].
    pub freq: Vec<f64>,
    /// H(j 2π f).
    pub h: Vec<Complex64>,
    /// γ², 0…1.
    pub coherence: Vec<f64>,
}

impl Spectra {
    /// The H1 estimate and coherence of output `k`, without the 0 Hz bin.
    pub fn frf(&self, k: usize) -> Frf {
        let mut out = Frf { freq: Vec::new(), h: Vec::new(), coherence: Vec::new() };
        for i in 1..self.freq.len() {
            let (sxx, sxy, syy) = (self.sxx[i], self.sxy[k][i], self.syy[k][i]);
            out.freq.push(self.freq[i]);
            out.h.push(sxy / sxx);
            let coh = sxy.norm_sqr() / (sxx * syy);
            out.coherence.push(if coh.is_finite() { coh.min(1.0) } else { 0.0 });
        }
        out
    }
}

/// How [`spectra`] cuts a signal: the segments' length, the padding at each end, the step
/// between segment starts and the number of segments, for `len` samples and `opts`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Samples per segment, N.
    pub n: usize,
    /// Samples added at each end (N/2 with padding, else 0).
    pub pad: usize,
    /// The signal's own samples.
    pub len: usize,
    /// Samples from one segment's start to the next.
    pub step: usize,
    /// Segments.
    pub segments: usize,
}

impl Layout {
    /// The layout of `len` ≥ `opts.segment` samples.
    pub fn new(len: usize, opts: &WelchOptions) -> Layout {
        let n = opts.segment;
        let pad = if opts.pad { n / 2 } else { 0 };
        let step = ((n as f64 * (1.0 - opts.overlap)).round() as usize).max(1);
        Layout { n, pad, len, step, segments: (len + 2 * pad - n) / step + 1 }
    }

    /// `s` extended by [`Layout::pad`] samples of its edge values at both ends.
    pub fn padded(&self, s: &[f64]) -> Vec<f64> {
        let (first, last) = (s[0], s[s.len() - 1]);
        std::iter::repeat_n(first, self.pad).chain(s.iter().copied()).chain(std::iter::repeat_n(last, self.pad)).collect()
    }

    /// The first sample (in the padded signal) of segment k.
    pub fn start(&self, k: usize) -> usize {
        k * self.step
    }
}

impl WelchOptions {
    /// The options alone, before any log is read: a segment of at least 16
    /// samples, an overlap in 0 ≤ overlap < 1.
    pub fn check(&self) -> Result<(), WelchError> {
        if self.segment < 16 {
            return Err(WelchError::Options(format!("--segment {} is too short: give at least 16 samples", self.segment)));
        }
        if !(0.0..1.0).contains(&self.overlap) {
            return Err(WelchError::Options(format!("--overlap {} must be at least 0 and below 1", self.overlap)));
        }
        Ok(())
    }
}

/// The periodic Hann window of `n` samples, w_i = sin²(π i / n).
pub fn hann(n: usize) -> Vec<f64> {
    (0..n).map(|i| (std::f64::consts::PI * i as f64 / n as f64).sin().powi(2)).collect()
}

/// The averaged spectra of input `x` and `outputs`, all sampled at `fs` \[Hz\].
pub fn spectra(x: &[f64], outputs: &[&[f64]], fs: f64, opts: &WelchOptions) -> Result<Spectra, WelchError> {
    opts.check()?;
    let n = opts.segment;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(WelchError::Options(format!("the sampling frequency {fs} Hz must be positive")));
    }
    if let Some(y) = outputs.iter().find(|y| y.len() != x.len()) {
        return Err(WelchError::Options(format!("the signals differ in length ({} and {})", x.len(), y.len())));
    }
    if x.len() < n {
        return Err(WelchError::TooShort { samples: x.len(), segment: n });
    }
    let layout = Layout::new(x.len(), opts);
    let (x_owned, outputs_owned): (Vec<f64>, Vec<Vec<f64>>);
    let (x, outputs): (&[f64], Vec<&[f64]>) = if opts.pad {
        x_owned = layout.padded(x);
        outputs_owned = outputs.iter().map(|y| layout.padded(y)).collect();
        (&x_owned, outputs_owned.iter().map(|v| v.as_slice()).collect())
    } else {
        (x, outputs.to_vec())
    };
    let (step, segments) = (layout.step, layout.segments);
    let window = hann(n);
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut buffer = fft.make_input_vec();
    let mut xs = fft.make_output_vec();
    let mut ys = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let bins = xs.len();
    let mut out = Spectra {
        freq: (0..bins).map(|i| i as f64 * fs / n as f64).collect(),
        sxx: vec![0.0; bins],
        sxy: vec![vec![Complex64::new(0.0, 0.0); bins]; outputs.len()],
        syy: vec![vec![0.0; bins]; outputs.len()],
        segments,
    };
    let mut transform = |signal: &[f64], spectrum: &mut Vec<Complex64>| {
        let mean = signal.iter().sum::<f64>() / n as f64;
        for ((b, s), w) in buffer.iter_mut().zip(signal).zip(&window) {
            *b = (s - mean) * w;
        }
        fft.process_with_scratch(&mut buffer, spectrum, &mut scratch).unwrap_or_else(|_| unreachable!("buffers made by the plan"));
    };
    for k in 0..segments {
        let range = k * step..k * step + n;
        transform(&x[range.clone()], &mut xs);
        for (s, v) in out.sxx.iter_mut().zip(&xs) {
            *s += v.norm_sqr();
        }
        for (j, y) in outputs.iter().enumerate() {
            transform(&y[range.clone()], &mut ys);
            for i in 0..bins {
                out.sxy[j][i] += xs[i].conj() * ys[i];
                out.syy[j][i] += ys[i].norm_sqr();
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// White noise through the FIR filter y_n = x_n + a x_{n−1} + b x_{n−2},
    /// whose response is 1 + a e^{−jωT} + b e^{−2jωT} exactly.
    fn filtered(noise: f64) -> (Vec<f64>, Vec<f64>, (f64, f64)) {
        let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
        let (a, b) = (0.6, -0.3);
        let x: Vec<f64> = (0..40_000).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y: Vec<f64> = (0..x.len())
            .map(|i| {
                let xm1 = if i >= 1 { x[i - 1] } else { 0.0 };
                let xm2 = if i >= 2 { x[i - 2] } else { 0.0 };
                x[i] + a * xm1 + b * xm2 + noise * rng.random_range(-1.0..1.0)
            })
            .collect();
        (x, y, (a, b))
    }

    #[test]
    fn h1_is_the_filter_response_and_the_coherence_is_one() {
        let (x, y, (a, b)) = filtered(0.0);
        let fs = 1000.0;
        let s = spectra(&x, &[&y], fs, &WelchOptions { segment: 1024, overlap: 0.5, pad: false }).unwrap();
        assert_eq!(s.segments, 77);
        let frf = s.frf(0);
        for (i, &f) in frf.freq.iter().enumerate() {
            let w = std::f64::consts::TAU * f / fs;
            let want = Complex64::new(1.0, 0.0) + a * Complex64::from_polar(1.0, -w) + b * Complex64::from_polar(1.0, -2.0 * w);
            // The filter's two-sample memory leaks across the window edges: an error of
            // order 2/1024 of the signal (whose gain is of order 1), not of the response.
            assert!((frf.h[i] - want).norm() < 3e-3, "f = {f}: {} vs {want}", frf.h[i]);
            assert!(frf.coherence[i] > 0.995, "f = {f}: γ² = {}", frf.coherence[i]);
        }
    }

    #[test]
    fn noise_lowers_the_coherence_but_not_h1() {
        let (x, y, (a, b)) = filtered(1.0);
        let fs = 1000.0;
        let frf = spectra(&x, &[&y], fs, &WelchOptions { segment: 512, overlap: 0.5, pad: false }).unwrap().frf(0);
        let mean_coh = frf.coherence.iter().sum::<f64>() / frf.coherence.len() as f64;
        // Input power 1/3, noise power 1/3, filter gain² between 0.1 and 3.6: γ² = |H|²/(|H|² + 1) on average.
        assert!(mean_coh < 0.9 && mean_coh > 0.2, "mean γ² = {mean_coh}");
        // The random error of H1 has the standard deviation √((1 − γ²)/(2 n γ²)) |H|
        // for n averages (Bendat & Piersol eq. 9.90); with 50 % overlap n is about
        // the number of disjoint segments, 78. Nearly all bins fall within 3 of them.
        let (mut within, mut total) = (0, 0);
        for (i, &f) in frf.freq.iter().enumerate() {
            let w = std::f64::consts::TAU * f / fs;
            let want = Complex64::new(1.0, 0.0) + a * Complex64::from_polar(1.0, -w) + b * Complex64::from_polar(1.0, -2.0 * w);
            let g = frf.coherence[i];
            let sigma = ((1.0 - g) / (2.0 * 78.0 * g)).sqrt() * want.norm();
            total += 1;
            if (frf.h[i] - want).norm() < 3.0 * sigma {
                within += 1;
            }
        }
        assert!(within as f64 >= 0.97 * total as f64, "{within} of {total} bins within 3σ");
    }

    #[test]
    fn bad_options_and_short_signals_are_errors() {
        let x = vec![0.0; 100];
        assert!(matches!(
            spectra(&x, &[&x], 1000.0, &WelchOptions { segment: 128, overlap: 0.5, pad: false }),
            Err(WelchError::TooShort { .. })
        ));
        assert!(spectra(&x, &[&x], 1000.0, &WelchOptions { segment: 64, overlap: 1.0, pad: false }).is_err());
        assert!(spectra(&x, &[&x[..50]], 1000.0, &WelchOptions { segment: 32, overlap: 0.5, pad: false }).is_err());
    }
}

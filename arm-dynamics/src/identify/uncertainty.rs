//! The uncertainty of the fitted J_arm, b_arm, c_arm: the noise of the log propagated, to first
//! order, through the Welch estimator and the fit.
//!
//! Why not s² (𝐉ᵀ𝐉)⁻¹: that formula holds for independent residuals. The residuals of the fit
//! are the log errors of H1 at neighbouring bins, and those are strongly correlated: one
//! Hann-windowed segment correlates adjacent bins by 2/3 and the next ones by 1/6, consecutive
//! segments overlap by 87.5 %, and under a sweep each bin is excited only in the one or two
//! segments the sweep crosses it in, so a 20 s log has far fewer independent averages per bin
//! than its 20 segments. Counting those averages (Welch 1967 for overlapped Hann segments;
//! Harris 1978) fixes the number but not the correlation between bins; a jackknife over
//! segments or over stretches of the log needs stretches that each excite the whole band,
//! which a sweep does not do. What is used instead is exact to first order for any excitation:
//!
//! The noise e(t) on the logged response y (angular velocity, or the angle) enters each
//! segment's transform linearly, δY_ki = Σ_n (e_{s_k+n} − ē_k) w_n e^{−j2πin/N}, hence H1 at bin
//! i as δH_i = Σ_k conj(X_ki) δY_ki / S_xx,i, the complex log residual as δr_i = −δH_i / H_i, and
//! the optimum as δp = −(𝐉ᵀ𝐉)⁻¹𝐉ᵀ δr ([`super::fit::Fit::sensitivity`]). The chain is linear
//! in the noise, so each parameter's error is a weighted sum of the noise samples,
//!
//! ```text
//! δp_q = Σ_t G_q(t) e(t),     Cov(δp_q, δp_r) = ∫ Ĝ_q(ν) conj(Ĝ_r(ν)) S_e(ν) dν
//! ```
//!
//! (Ĝ the transform of the weights, S_e the noise's spectral density): the delta method, the
//! "propagation of distributions" to first order of JCGM 100:2008 (GUM) §5.2 with the full
//! covariance of the inputs, here written out through the estimator. The weights G_q are built
//! exactly from the logged torque (the X_ki), the window, the overlap, the padding and the
//! fit's sensitivity. The only thing estimated is S_e: from each bin's residual of the fitted
//! model over the segments, Σ_k |Y_ki − M_i X_ki|², which is S_yy − 2 Re(conj(M) S_xy) + |M|² S_xx
//! (Bendat & Piersol, *Random Data*, the noise output spectrum S_yy(1 − γ²) of §9.1 with the
//! model in place of H1), divided by the windows' energy over the log's own samples. The residual
//! holds what the model does not explain as well as the noise, so a misfit widens the interval
//! rather than narrowing it. Process noise (a torque on the wheel that is not logged) reaches y
//! through the arm and is coloured: S_e is estimated per bin, so it is covered too. Noise on
//! the logged torque is not (H1 is biased by it; Bendat & Piersol §9.2).
//!
//! Several logs of one setting (the pooled fit) add their spectra; their noise is independent,
//! so their covariances add, each log's weights built with the pooled S_xx and H.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

use super::welch::{Layout, WelchOptions, hann};

/// One log's part of a fit: its excitation and the spectral density of its response's noise.
#[derive(Clone, Debug, PartialEq)]
pub struct LogNoise<'a> {
    /// The logged torque (the input of the estimator).
    pub torque: &'a [f64],
    /// S_e at the Welch bins 0 … N/2, per sample and cycle/sample (white noise of variance σ²
    /// has S_e = σ²), in the response's units squared.
    pub psd: Vec<f64>,
}

/// S_e of one log at the Welch bins: the residual of the model `model` (the response per unit
/// torque at each bin 0 … N/2) over the segments, Σ_k |Y_ki − M_i X_ki|², from the summed spectra
/// `sxx`, `sxy`, `syy`, divided by the window energy that fell on the log's own samples
/// (padding copies an edge value and brings no new noise), Σ_k Σ_n w_n² over real samples.
pub fn noise_psd(sxx: &[f64], sxy: &[Complex64], syy: &[f64], model: &[Complex64], layout: &Layout) -> Vec<f64> {
    let w = hann(layout.n);
    let mut energy = 0.0;
    for k in 0..layout.segments {
        for (i, wi) in w.iter().enumerate() {
            let t = layout.start(k) + i;
            if t >= layout.pad && t < layout.pad + layout.len {
                energy += wi * wi;
            }
        }
    }
    (0..sxx.len())
        .map(|i| {
            let m = model[i];
            let r = syy[i] - 2.0 * (m.conj() * sxy[i]).re + m.norm_sqr() * sxx[i];
            if r.is_finite() && energy > 0.0 { r.max(0.0) / energy } else { 0.0 }
        })
        .collect()
}

/// The covariance of (J_arm, b_arm, c_arm) from the noise of `logs`, for a fit that used the
/// Welch bins `bins` (indices into 0 … N/2) where the (pooled) H1 of the response is `h` and the
/// (pooled) S_xx is `sxx`, with the fit's sensitivity `a` ([`super::fit::Fit::sensitivity`]).
pub fn covariance(logs: &[LogNoise<'_>], opts: &WelchOptions, bins: &[usize], h: &[Complex64], sxx: &[f64], a: &[[Complex64; 3]]) -> [[f64; 3]; 3] {
    let mut cov = [[0.0; 3]; 3];
    for log in logs {
        let g = weights(log.torque, opts, bins, h, sxx, a);
        let part = quadratic_form(&g, &log.psd, opts.segment);
        for (c, p) in cov.iter_mut().zip(part) {
            for (c, p) in c.iter_mut().zip(p) {
                *c += p;
            }
        }
    }
    cov
}

/// The weights G_q(t), q = J, b, c, of the log's samples: δp_q = Σ_t G_q(t) e(t).
fn weights(torque: &[f64], opts: &WelchOptions, bins: &[usize], h: &[Complex64], sxx: &[f64], a: &[[Complex64; 3]]) -> [Vec<f64>; 3] {
    let layout = Layout::new(torque.len(), opts);
    let n = layout.n;
    let x = if opts.pad { layout.padded(torque) } else { torque.to_vec() };
    let window = hann(n);
    let mut planner = RealFftPlanner::<f64>::new();
    let (forward, inverse) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let mut buffer = forward.make_input_vec();
    let mut xs = forward.make_output_vec();
    let mut spectrum = inverse.make_input_vec();
    let mut out = inverse.make_output_vec();
    let last = spectrum.len() - 1;
    let nyquist = n % 2 == 0;
    let mut g_pad: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; x.len()]);
    for k in 0..layout.segments {
        let s = layout.start(k);
        let seg = &x[s..s + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for ((b, v), w) in buffer.iter_mut().zip(seg).zip(&window) {
            *b = (v - mean) * w;
        }
        forward.process(&mut buffer, &mut xs).unwrap_or_else(|_| unreachable!("buffers made by the plan"));
        for (q, g) in g_pad.iter_mut().enumerate() {
            // δp_q = −Re Σ_i conj(a_qi) δr_i = Re Σ_i c_i δY_ki with c_i = conj(a_qi) conj(X_ki) / (H_i S_xx,i);
            // Re(c e^{−jθ}) = Re(d e^{jθ}) with d = conj(c), summed by the inverse transform.
            spectrum.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            let (mut nyquist_re, mut bin1_re) = (0.0, 0.0);
            for (j, &i) in bins.iter().enumerate().filter(|(_, i)| **i > 0) {
                let d = a[j][q] * xs[i] / (h[j].conj() * sxx[j]);
                if i == 1 {
                    bin1_re = d.re;
                }
                if nyquist && i == last {
                    nyquist_re = d.re;
                } else {
                    spectrum[i] = d;
                }
            }
            // The inverse transform of a half spectrum Z is Z_0 + 2 Re Σ Z_i e^{j2πin/N} (+ the Nyquist term).
            inverse.process(&mut spectrum, &mut out).unwrap_or_else(|_| unreachable!("buffers made by the plan, edge bins real"));
            for (t, (&o, &w)) in out.iter().zip(&window).enumerate() {
                let sign = if t % 2 == 0 { 1.0 } else { -1.0 };
                // The segment's mean removal: −ē W_i with W_1 = −N/4 for the periodic Hann window
                // (W_i = 0 for i ≥ 2), so each sample of the segment carries Re(c_1)/4.
                g[s + t] += w * (o / 2.0 + nyquist_re * sign) + bin1_re / 4.0;
            }
        }
    }
    // Back to the log's samples: a padded sample is a copy of the first or last one.
    g_pad.map(|gp| {
        let mut g = gp[layout.pad..layout.pad + layout.len].to_vec();
        g[0] += gp[..layout.pad].iter().sum::<f64>();
        let end = layout.len - 1;
        g[end] += gp[layout.pad + layout.len..].iter().sum::<f64>();
        g
    })
}

/// ∫ Ĝ_q conj(Ĝ_r) S_e dν over the log's DFT frequencies (Parseval: exact for white noise),
/// with S_e interpolated linearly between the Welch bins of a segment of `n` samples.
fn quadratic_form(g: &[Vec<f64>; 3], psd: &[f64], n: usize) -> [[f64; 3]; 3] {
    let len = g[0].len();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
    let transforms: Vec<Vec<Complex64>> = g
        .iter()
        .map(|gq| {
            let mut input = gq.clone();
            let mut spectrum = fft.make_output_vec();
            fft.process(&mut input, &mut spectrum).unwrap_or_else(|_| unreachable!("buffers made by the plan"));
            spectrum
        })
        .collect();
    let bins = transforms[0].len();
    let mut cov = [[0.0; 3]; 3];
    for m in 0..bins {
        // Each frequency but 0 and (for an even length) len/2 stands for itself and its negative.
        let weight = if m == 0 || (len % 2 == 0 && m == bins - 1) { 1.0 } else { 2.0 };
        let at = m as f64 * n as f64 / len as f64;
        let lo = (at.floor() as usize).min(psd.len() - 1);
        let hi = (lo + 1).min(psd.len() - 1);
        let frac = at - lo as f64;
        let s = psd[lo] * (1.0 - frac) + psd[hi] * frac.min(1.0);
        for q in 0..3 {
            for r in q..3 {
                let v = weight * s * (transforms[q][m] * transforms[r][m].conj()).re / len as f64;
                cov[q][r] += v;
                if r != q {
                    cov[r][q] += v;
                }
            }
        }
    }
    cov
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The weights are the estimator's linearisation: H1 is linear in the response, so a noise
    /// added to it moves the linear functional −Re Σ conj(a_i) δr_i (δr = −δH/H) by exactly Σ G e,
    /// to rounding, whatever the padding, the overlap, the parity of N and the bins (bin 1 with
    /// its share of the mean removal, the Nyquist bin).
    #[test]
    fn the_weights_are_the_linearised_estimator() {
        let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
        let len = 3000;
        let x: Vec<f64> = (0..len).map(|_| rng.random_range(-1.0..1.0)).collect();
        let y: Vec<f64> = (0..len).map(|i| x[i] + if i > 0 { 0.5 * x[i - 1] } else { 0.0 }).collect();
        let e: Vec<f64> = (0..len).map(|_| 0.1 * rng.random_range(-1.0..1.0)).collect();
        let noisy: Vec<f64> = y.iter().zip(&e).map(|(a, b)| a + b).collect();
        for opts in [WelchOptions { segment: 256, overlap: 0.875, pad: true }, WelchOptions { segment: 255, overlap: 0.5, pad: false }] {
            let s0 = super::super::welch::spectra(&x, &[&y], 1.0, &opts).unwrap();
            let s1 = super::super::welch::spectra(&x, &[&noisy], 1.0, &opts).unwrap();
            let mut bins: Vec<usize> = (1..s0.freq.len() - 1).step_by(3).collect();
            bins.push(s0.freq.len() - 1);
            let h: Vec<Complex64> = bins.iter().map(|&i| s0.sxy[0][i] / s0.sxx[i]).collect();
            let sxx: Vec<f64> = bins.iter().map(|&i| s0.sxx[i]).collect();
            // Any sensitivity will do: δp_q = −Re Σ conj(a_qi) δr_i, δr = −δH/H.
            let a: Vec<[Complex64; 3]> =
                bins.iter().map(|_| std::array::from_fn(|_| Complex64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))).collect();
            let g = weights(&x, &opts, &bins, &h, &sxx, &a);
            for q in 0..3 {
                let direct: f64 = bins
                    .iter()
                    .enumerate()
                    .map(|(j, &i)| {
                        let dh = s1.sxy[0][i] / s1.sxx[i] - h[j];
                        (a[j][q].conj() * dh / h[j]).re
                    })
                    .sum();
                let linear: f64 = g[q].iter().zip(&e).map(|(g, e)| g * e).sum();
                assert!((direct - linear).abs() < 1e-9 * direct.abs().max(1e-12) + 1e-15, "{opts:?} q {q}: {direct} vs {linear}");
            }
        }
    }
}

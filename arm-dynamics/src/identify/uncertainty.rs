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
//! fit's sensitivity. The only thing estimated is S_e, from the log's [`residual`]: the logged
//! response minus the fitted arm's exact response to the logged torque, whose Welch spectrum
//! ([`noise_psd`]) is S_e. The residual holds what the model does not explain as well as the
//! noise, so a misfit widens the interval rather than narrowing it. Process noise (a torque on
//! the wheel that is not logged) reaches y through the arm and is coloured: S_e is estimated per
//! bin, so it is covered too. Noise on the logged torque is not (H1 is biased by it; Bendat &
//! Piersol, *Random Data*, §9.2), nor is the estimator's own bias, which is not random: that of
//! a segment too short for the resonance is warned of ([`super::resolution_warning`]).
//!
//! Several logs of one setting (the pooled fit) add their spectra; their noise is independent,
//! so their covariances add, each log's weights built with the pooled S_xx and H.

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use super::fit::Fit;
use super::welch::{Layout, WelchError, WelchOptions, hann, spectra};

/// One log's part of a fit: its excitation and the spectral density of its response's noise.
#[derive(Clone, Debug, PartialEq)]
pub struct LogNoise<'a> {
    /// The logged torque (the input of the estimator).
    pub torque: &'a [f64],
    /// S_e at the Welch bins 0 … N/2, per sample and cycle/sample (white noise of variance σ²
    /// has S_e = σ²), in the response's units squared.
    pub psd: Vec<f64>,
}

/// The part of the logged response `y` the fitted arm does not explain: y minus the arm's exact
/// response to the logged torque, with the free response from the best initial state and a
/// constant (the angle's equilibrium, an offset of the velocity) fitted to y by least squares.
///
/// The arm is J_tot θ̈ + b_tot θ̇ + c θ = u with the torque u the straight line between its
/// samples (first-order hold); over a step of `dt` the state moves by the exponential of the
/// augmented system d/dt (θ, ω, u, u̇) = (ω, (u − b_tot ω − c θ)/J_tot, u̇, 0), exact for that
/// torque. The residual is taken in time and not per segment of the estimator (Y_k − M X_k)
/// because a windowed segment of a sweep's response also holds the ringing of what the window
/// cut off, which is not noise and, at the resonance, is larger than it. `None` if the fitted
/// arm is not stable (its response then grows without bound over the log).
pub fn residual(torque: &[f64], y: &[f64], dt: f64, arm: Arm, velocity: bool) -> Option<Vec<f64>> {
    simulate(torque, y, dt, arm, velocity).map(|(_, r)| r)
}

/// A 1-DOF arm: J_tot, b_tot, c.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    /// J_tot = J_arm + J_str [kg·m²].
    pub j_tot: f64,
    /// b_tot = b_arm + b_str [N·m·s/rad].
    pub b_tot: f64,
    /// c [N·m/rad].
    pub c: f64,
}

impl Arm {
    /// The arm of (J_arm, b_arm, c_arm) on the wheel of `fit`.
    pub fn of(p: [f64; 3], fit: &Fit) -> Arm {
        Arm { j_tot: p[0] + fit.j_str, b_tot: p[1] + fit.b_str, c: p[2] }
    }
}

/// The arm's response to the logged torque as [`residual`] fits it to `y` (forced response,
/// free response from the best initial state, constant), and the residual y minus it.
pub fn simulate(torque: &[f64], y: &[f64], dt: f64, arm: Arm, velocity: bool) -> Option<(Vec<f64>, Vec<f64>)> {
    let Arm { j_tot: j, b_tot: b, c } = arm;
    if !(j > 0.0 && b > 0.0 && c > 0.0 && dt > 0.0) {
        return None;
    }
    #[rustfmt::skip]
    let m = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -c / j, -b / j, 1.0 / j, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, 0.0, 0.0,
    );
    let e = (m * dt).exp();
    let out = usize::from(velocity);
    let n = y.len();
    // The forced response from rest and the free responses from θ(0) = 1 and ω(0) = 1.
    let mut columns = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut z = [Vector4::zeros(), Vector4::new(1.0, 0.0, 0.0, 0.0), Vector4::new(0.0, 1.0, 0.0, 0.0)];
    for k in 0..n {
        for (col, zc) in columns.iter_mut().zip(&z) {
            col[k] = zc[out];
        }
        if k + 1 < n {
            z[0][2] = torque[k];
            z[0][3] = (torque[k + 1] - torque[k]) / dt;
            for zc in &mut z {
                *zc = e * *zc;
            }
        }
    }
    // y − forced = α free_θ + β free_ω + γ + residual, by the normal equations.
    let d: Vec<f64> = y.iter().zip(&columns[0]).map(|(a, f)| a - f).collect();
    let basis = [&columns[1][..], &columns[2][..]];
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for k in 0..n {
        let row = Vector3::new(basis[0][k], basis[1][k], 1.0);
        ata += row * row.transpose();
        atb += row * d[k];
    }
    let coef = ata.try_inverse().map_or_else(|| Vector3::new(0.0, 0.0, d.iter().sum::<f64>() / n as f64), |inv| inv * atb);
    let fitted: Vec<f64> = (0..n).map(|k| columns[0][k] + coef[0] * basis[0][k] + coef[1] * basis[1][k] + coef[2]).collect();
    let r: Vec<f64> = y.iter().zip(&fitted).map(|(a, f)| a - f).collect();
    (r.iter().chain(&fitted).all(|v| v.is_finite())).then_some((fitted, r))
}

/// S_e of one log at the Welch bins 0 … N/2 from its [`residual`] `r`: the residual's own Welch
/// auto-spectrum Σ_k |R_k|² (segments as the estimator's), divided by the window energy that fell
/// on the log's own samples, Σ_k Σ_n w_n² (padding copies an edge value and brings no new noise):
/// white noise of variance σ² gives σ².
pub fn noise_psd(r: &[f64], opts: &WelchOptions) -> Result<Vec<f64>, WelchError> {
    let s = spectra(r, &[r], 1.0, opts)?;
    let layout = Layout::new(r.len(), opts);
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
    Ok(s.sxx.iter().map(|v| if energy > 0.0 { v / energy } else { 0.0 }).collect())
}

/// The covariance of (J_arm, b_arm, c_arm) from the noise of `logs`, for a fit that used the
/// Welch bins `bins` (indices into 0 … N/2) where the (pooled) H1 of the response is `h` and the
/// (pooled) S_xx is `sxx`, with the fit's sensitivity `a` ([`super::fit::Fit::sensitivity`]).
pub fn covariance(
    logs: &[LogNoise<'_>],
    opts: &WelchOptions,
    bins: &[usize],
    h: &[Complex64],
    sxx: &[f64],
    a: &[[Complex64; 3]],
) -> [[f64; 3]; 3] {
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
    let nyquist = n.is_multiple_of(2);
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
    for (m, ((t0, t1), t2)) in transforms[0].iter().zip(&transforms[1]).zip(&transforms[2]).enumerate() {
        let t = [*t0, *t1, *t2];
        // Each frequency but 0 and (for an even length) len/2 stands for itself and its negative.
        let weight = if m == 0 || (len.is_multiple_of(2) && m == bins - 1) { 1.0 } else { 2.0 };
        let at = m as f64 * n as f64 / len as f64;
        let lo = (at.floor() as usize).min(psd.len() - 1);
        let hi = (lo + 1).min(psd.len() - 1);
        let frac = (at - lo as f64).clamp(0.0, 1.0);
        let s = psd[lo] * (1.0 - frac) + psd[hi] * frac;
        for q in 0..3 {
            for r in q..3 {
                let v = weight * s * (t[q] * t[r].conj()).re / len as f64;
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
            let a: Vec<[Complex64; 3]> = bins
                .iter()
                .map(|_| std::array::from_fn(|_| Complex64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))))
                .collect();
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

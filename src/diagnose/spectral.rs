//! Spectral tools of the comparison: a radix-2 FFT, the analytic signal's
//! envelope, and the continuous wavelet transform (Morlet, `omega0 = 6`)
//! from which the time-frequency envelope and phase misfits are taken
//! (Kristekova, Kristek, Moczo and Day 2006, "Misfit criteria for
//! quantitative comparison of seismograms", BSSA 96(5)).

use std::f64::consts::PI;

/// A complex number as `(re, im)`.
pub type C = (f64, f64);

/// In-place radix-2 FFT of `a` (length a power of two), on the far field's
/// transform; `inverse` uses `e^{+i}` (by conjugation) and divides by the
/// length.
pub fn fft(a: &mut [C], inverse: bool) {
    let n = a.len();
    let sign = if inverse { -1.0 } else { 1.0 };
    let mut re: Vec<f64> = a.iter().map(|v| v.0).collect();
    let mut im: Vec<f64> = a.iter().map(|v| sign * v.1).collect();
    far_field::spectrum::fft(&mut re, &mut im);
    let f = if inverse { 1.0 / n as f64 } else { 1.0 };
    for (k, v) in a.iter_mut().enumerate() {
        *v = (re[k] * f, sign * im[k] * f);
    }
}

/// Spectrum of `x` zero-padded to twice the next power of two (so the
/// transforms below do not wrap around).
fn spectrum(x: &[f64]) -> Vec<C> {
    let n = (2 * x.len()).next_power_of_two().max(2);
    let mut a: Vec<C> = x.iter().map(|&v| (v, 0.0)).collect();
    a.resize(n, (0.0, 0.0));
    fft(&mut a, false);
    a
}

/// Envelope `|x + i H(x)|` of `x`.
pub fn envelope(x: &[f64]) -> Vec<f64> {
    let mut a = spectrum(x);
    let n = a.len();
    for (k, v) in a.iter_mut().enumerate() {
        let w = if k == 0 || k == n / 2 {
            1.0
        } else if k < n / 2 {
            2.0
        } else {
            0.0
        };
        v.0 *= w;
        v.1 *= w;
    }
    fft(&mut a, true);
    a[..x.len()]
        .iter()
        .map(|v| (v.0 * v.0 + v.1 * v.1).sqrt())
        .collect()
}

/// Morlet centre frequency parameter.
pub const OMEGA0: f64 = 6.0;

/// Continuous wavelet transform of `x` (sample interval `dt`) at the
/// frequencies `freqs` (Hz): `W[f][t]`, complex, analytic Morlet wavelet
/// normalised so that a sine of amplitude A at a frequency in the set has
/// |W| = A there.
pub fn cwt(x: &[f64], dt: f64, freqs: &[f64]) -> Vec<Vec<C>> {
    let spec = spectrum(x);
    let n = spec.len();
    freqs
        .iter()
        .map(|&f| {
            // Scale s with peak of psi_hat(s omega) at omega = 2 pi f.
            let s = OMEGA0 / (2.0 * PI * f);
            let mut a: Vec<C> = (0..n)
                .map(|k| {
                    if k == 0 || k > n / 2 {
                        return (0.0, 0.0);
                    }
                    let w = 2.0 * PI * k as f64 / (n as f64 * dt);
                    let g = (-0.5 * (s * w - OMEGA0).powi(2)).exp();
                    // Peak gain 2 on the positive side recovers amplitude A.
                    (spec[k].0 * g * 2.0, spec[k].1 * g * 2.0)
                })
                .collect();
            fft(&mut a, true);
            a.truncate(x.len());
            a
        })
        .collect()
}

/// `n` frequencies spaced evenly in log between `f_lo` and `f_hi`.
pub fn log_freqs(f_lo: f64, f_hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| f_lo * (f_hi / f_lo).powf(i as f64 / (n.max(2) - 1) as f64))
        .collect()
}

/// Single-valued time-frequency envelope and phase misfits of `model`
/// against the reference `obs` (Kristekova et al. 2006, eqs. 5-6 with the
/// global normalisation): `EM = sqrt(sum (|W_m| - |W_o|)^2 / sum |W_o|^2)`,
/// `PM = sqrt(sum (|W_o| dphi / pi)^2 / sum |W_o|^2)` with `dphi` the
/// phase difference in (-pi, pi]. Also the envelope misfit per frequency
/// (signed: positive where the model is too strong), over the time-frequency
/// points where either envelope exceeds `floor` (the noise: below it the
/// data's envelope is the noise's, and the comparison says nothing); NaN
/// at a frequency with no such point.
pub fn tf_misfits(
    obs: &[f64],
    model: &[f64],
    dt: f64,
    freqs: &[f64],
    floor: f64,
) -> (f64, f64, Vec<f64>) {
    let wo = cwt(obs, dt, freqs);
    let wm = cwt(model, dt, freqs);
    let (mut se, mut sp, mut so) = (0.0, 0.0, 0.0);
    let mut per_f = Vec::with_capacity(freqs.len());
    for (ro, rm) in wo.iter().zip(&wm) {
        let (mut e_f, mut o_f) = (0.0, 0.0);
        for (a, b) in ro.iter().zip(rm) {
            let ao = (a.0 * a.0 + a.1 * a.1).sqrt();
            let am = (b.0 * b.0 + b.1 * b.1).sqrt();
            // Phase difference arg(W_m conj(W_o)).
            let re = b.0 * a.0 + b.1 * a.1;
            let im = b.1 * a.0 - b.0 * a.1;
            let dphi = im.atan2(re);
            se += (am - ao).powi(2);
            sp += (ao * dphi / PI).powi(2);
            so += ao * ao;
            if ao.max(am) > floor {
                e_f += am - ao;
                o_f += ao;
            }
        }
        per_f.push(if o_f > 0.0 { e_f / o_f } else { f64::NAN });
    }
    if so == 0.0 {
        return (0.0, 0.0, per_f);
    }
    ((se / so).sqrt(), (sp / so).sqrt(), per_f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_matches_the_direct_transform_and_inverts() {
        let x: Vec<C> = (0..16)
            .map(|i| ((i as f64 * 0.7).sin(), (i as f64).cos()))
            .collect();
        let mut a = x.clone();
        fft(&mut a, false);
        for k in 0..16 {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in x.iter().enumerate() {
                let ang = -2.0 * PI * (j * k) as f64 / 16.0;
                re += v.0 * ang.cos() - v.1 * ang.sin();
                im += v.0 * ang.sin() + v.1 * ang.cos();
            }
            assert!((a[k].0 - re).abs() < 1e-12 && (a[k].1 - im).abs() < 1e-12);
        }
        fft(&mut a, true);
        for (u, v) in a.iter().zip(&x) {
            assert!((u.0 - v.0).abs() < 1e-12 && (u.1 - v.1).abs() < 1e-12);
        }
    }

    #[test]
    fn envelope_of_a_sine_is_its_amplitude() {
        let x: Vec<f64> = (0..1000).map(|i| 3.0 * (i as f64 * 0.2).sin()).collect();
        let e = envelope(&x);
        for v in &e[200..800] {
            assert!((v - 3.0).abs() < 0.03, "{v}");
        }
    }

    #[test]
    fn tf_misfits_of_a_scaled_and_a_shifted_wavelet() {
        // Kristekova et al. 2006: a model 10 % too strong has EM = 0.1 and
        // PM = 0; a model delayed by a small dt at frequency f has
        // PM ~ 2 f dt (phase 2 pi f dt over pi) and a smaller EM.
        let dt = 1e-5;
        let f0 = 2000.0;
        let w = |t: f64| {
            let a = PI * f0 * (t - 2e-3);
            (1.0 - 2.0 * a * a) * (-a * a).exp()
        };
        let obs: Vec<f64> = (0..400).map(|i| w(i as f64 * dt)).collect();
        let strong: Vec<f64> = obs.iter().map(|v| 1.1 * v).collect();
        let freqs = log_freqs(500.0, 8000.0, 20);
        let (em, pm, _) = tf_misfits(&obs, &strong, dt, &freqs, 0.0);
        assert!((em - 0.1).abs() < 1e-6 && pm < 1e-9, "{em} {pm}");
        let shift = 2e-5;
        let late: Vec<f64> = (0..400).map(|i| w(i as f64 * dt - shift)).collect();
        let (em, pm, _) = tf_misfits(&obs, &late, dt, &freqs, 0.0);
        // A shift is mostly phase: its envelope misfit is the envelope's own
        // shift, here about a third of the phase misfit.
        assert!(em < 0.5 * pm, "{em} {pm}");
        assert!(
            (pm - 2.0 * f0 * shift).abs() < 0.35 * 2.0 * f0 * shift,
            "{pm}"
        );
    }
}

//! Instrument response: a gain (counts per physical unit) and a band given
//! by Butterworth high- and low-pass corners, applied as causal digital
//! filters (bilinear transform with pre-warped corners), as an analog
//! accelerometer and its anti-alias filter act on the signal.
//!
//! The diagnosis never deconvolves the data: it passes the model through the
//! same response and compares in the data's band (the stable direction; a
//! deconvolution would amplify noise outside the band).

/// A channel's response.
#[derive(Clone, Debug, PartialEq)]
pub struct Response {
    /// Counts per physical unit (per m/s^2 for an accelerometer).
    pub sensitivity: f64,
    /// High-pass corner, Hz (none when absent).
    pub highpass_hz: Option<f64>,
    /// High-pass order (poles), 1..8.
    pub highpass_order: u32,
    /// Low-pass corner, Hz (none when absent).
    pub lowpass_hz: Option<f64>,
    /// Low-pass order (poles), 1..8.
    pub lowpass_order: u32,
}

/// One second-order section `b0 + b1 z^-1 + b2 z^-2 / (1 + a1 z^-1 + a2 z^-2)`.
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn run(&self, x: &mut [f64]) {
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        for v in x.iter_mut() {
            let x0 = *v;
            let y0 =
                self.b[0] * x0 + self.b[1] * x1 + self.b[2] * x2 - self.a[0] * y1 - self.a[1] * y2;
            x2 = x1;
            x1 = x0;
            y2 = y1;
            y1 = y0;
            *v = y0;
        }
    }
}

/// Sections of an order-`n` Butterworth filter at `fc` for sampling `fs`.
fn butterworth(fc: f64, n: u32, fs: f64, high: bool) -> Vec<Biquad> {
    // Pre-warped analog corner, normalised: s' = s / wc; bilinear
    // s = K (1 - z^-1) / (1 + z^-1) with K = 1 / tan(pi fc / fs).
    let k = 1.0 / (std::f64::consts::PI * fc / fs).tan();
    let mut out = Vec::new();
    for j in 0..n / 2 {
        // Pole pair s_k = exp(i pi (2k + n + 1) / 2n): the factor
        // s^2 + 2 sin(theta) s + 1 with theta = pi (2k + 1) / 2n.
        let theta = std::f64::consts::PI * (2.0 * j as f64 + 1.0) / (2.0 * n as f64);
        let c = 2.0 * theta.sin();
        let a0 = k * k + c * k + 1.0;
        let a1 = 2.0 * (1.0 - k * k) / a0;
        let a2 = (k * k - c * k + 1.0) / a0;
        let b = if high {
            [k * k / a0, -2.0 * k * k / a0, k * k / a0]
        } else {
            [1.0 / a0, 2.0 / a0, 1.0 / a0]
        };
        out.push(Biquad { b, a: [a1, a2] });
    }
    if n % 2 == 1 {
        // First-order section s + 1.
        let a0 = k + 1.0;
        let a1 = (1.0 - k) / a0;
        let b = if high {
            [k / a0, -k / a0, 0.0]
        } else {
            [1.0 / a0, 1.0 / a0, 0.0]
        };
        out.push(Biquad { b, a: [a1, 0.0] });
    }
    out
}

impl Response {
    /// Check the values for a channel sampled at `fs`; `at` names it.
    pub fn check(&self, fs: f64, at: &str) -> anyhow::Result<()> {
        if !(self.sensitivity.is_finite() && self.sensitivity > 0.0) {
            anyhow::bail!(
                "{at}: sensitivity = {} must be a positive number (counts per physical unit)",
                self.sensitivity
            );
        }
        for (name, f, n) in [
            ("highpass", self.highpass_hz, self.highpass_order),
            ("lowpass", self.lowpass_hz, self.lowpass_order),
        ] {
            if let Some(f) = f {
                if !(f.is_finite() && f > 0.0 && f < 0.5 * fs) {
                    anyhow::bail!(
                        "{at}: {name}_hz = {f} must lie between 0 and the Nyquist frequency {} Hz",
                        0.5 * fs
                    );
                }
                if !(1..=8).contains(&n) {
                    anyhow::bail!("{at}: {name}_order = {n} must be 1..8");
                }
            }
        }
        Ok(())
    }

    /// The band's shape (unit gain in the pass band) applied to `x`
    /// sampled at `fs`; the gain is not applied.
    pub fn shape(&self, x: &[f64], fs: f64) -> Vec<f64> {
        let mut y = x.to_vec();
        if let Some(f) = self.highpass_hz {
            for s in butterworth(f, self.highpass_order, fs, true) {
                s.run(&mut y);
            }
        }
        if let Some(f) = self.lowpass_hz {
            for s in butterworth(f, self.lowpass_order, fs, false) {
                s.run(&mut y);
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steady-state gain of the shape at frequency `f`: the amplitude of
    /// the response's sine and cosine parts over the last 20 whole cycles
    /// (a sampled sine's largest sample understates its amplitude).
    fn gain(r: &Response, f: f64, fs: f64) -> f64 {
        let per = fs / f;
        let n = (per * 200.0).round() as usize;
        let w = 2.0 * std::f64::consts::PI * f / fs;
        let x: Vec<f64> = (0..n).map(|i| (w * i as f64).sin()).collect();
        let y = r.shape(&x, fs);
        let m = (per * 20.0).round() as usize;
        let (mut a, mut b) = (0.0, 0.0);
        for i in n - m..n {
            a += y[i] * (w * i as f64).sin();
            b += y[i] * (w * i as f64).cos();
        }
        2.0 * (a * a + b * b).sqrt() / m as f64
    }

    #[test]
    fn butterworth_gains_at_the_corner_and_in_the_bands() {
        // Reference: |H| of an order-n Butterworth is 1/sqrt(1 + (f/fc)^2n)
        // for the analog filter; the bilinear transform with pre-warping
        // keeps the corner exact (|H(fc)| = 1/sqrt(2)) and maps frequency
        // by tan, so away from Nyquist the analog values hold within a few %.
        let fs = 1.0e5;
        for n in 1..=4 {
            let lp = Response {
                sensitivity: 1.0,
                highpass_hz: None,
                highpass_order: 1,
                lowpass_hz: Some(1.0e4),
                lowpass_order: n,
            };
            let g = gain(&lp, 1.0e4, fs);
            assert!((g - 0.5f64.sqrt()).abs() < 0.01, "lp n={n} corner {g}");
            assert!((gain(&lp, 500.0, fs) - 1.0).abs() < 0.01);
            let hp = Response {
                sensitivity: 1.0,
                highpass_hz: Some(1.0e3),
                highpass_order: n,
                lowpass_hz: None,
                lowpass_order: 2,
            };
            let g = gain(&hp, 1.0e3, fs);
            assert!((g - 0.5f64.sqrt()).abs() < 0.01, "hp n={n} corner {g}");
            let analog = 1.0 / (1.0 + 4f64.powi(2 * n as i32)).sqrt();
            let g = gain(&hp, 250.0, fs);
            assert!((g / analog - 1.0).abs() < 0.05, "hp n={n}: {g} vs {analog}");
        }
    }

    #[test]
    fn check_names_the_channel_and_the_limit() {
        let r = Response {
            sensitivity: 1.0,
            highpass_hz: None,
            highpass_order: 1,
            lowpass_hz: Some(6.0e4),
            lowpass_order: 2,
        };
        let e = r
            .check(1.0e5, "stations.toml V21.HNZ")
            .unwrap_err()
            .to_string();
        assert!(e.contains("V21.HNZ") && e.contains("Nyquist"), "{e}");
    }
}

//! Per-channel gains: a nuisance parameter of the misfit.
//!
//! A real sensor's sensitivity is known to a few per cent (a piezoelectric
//! accelerometer's calibration sheet states it to about 2-5 %, and mounting
//! in sand adds coupling losses of the same order), so the data of channel
//! `c` are compared with `g_c m_c`, not with `m_c`, and each `g_c` is fitted
//! with a Gaussian prior of mean 1 and standard deviation `sigma_g`
//! (`--gain-sigma`, default [`DEFAULT_GAIN_SIGMA`]):
//!
//! ```text
//! chi2_c(g) = sum_i w_i (d_i - g m_i)^2 + ((g - 1) / sigma_g)^2
//! g_c       = (sum w d m + 1 / sigma_g^2) / (sum w m^2 + 1 / sigma_g^2)
//! ```
//!
//! The gain that minimises it is closed-form (profiling, not sampling): the
//! chi-square that the diagnosis minimises over an effect is then the
//! profile over every channel's gain, so a channel whose calibration is off
//! costs a penalty that hardly depends on the effect, instead of pulling
//! the effect towards whatever rescales that channel. Why a prior and not a
//! free gain: a free gain per channel would absorb every effect that mainly
//! changes amplitudes (attenuation's decay with range is a gain per
//! station); with `sigma_g` at a few per cent an effect is still measured
//! by the amplitudes it changes by more than that, and by everything else
//! it changes. `--gain-sigma 0` fixes every gain at 1.
//!
//! A channel whose fitted gain is more than [`SUSPECT_SIGMAS`] prior
//! deviations from 1, and measured to better than a third of its distance
//! from 1, is reported as a calibration suspect.

/// Default prior standard deviation of a channel's gain (5 %: a
/// calibration sheet's tolerance plus coupling in sand).
pub const DEFAULT_GAIN_SIGMA: f64 = 0.05;

/// A fitted gain this many prior deviations from 1 is reported.
pub const SUSPECT_SIGMAS: f64 = 3.0;

/// The weighted sums of one channel that its gain's fit needs.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sums {
    /// `sum w d^2`.
    pub dd: f64,
    /// `sum w d m`.
    pub dm: f64,
    /// `sum w m^2`.
    pub mm: f64,
}

impl Sums {
    /// Add a sample of weight `w`, datum `d` and model `m`.
    pub fn add(&mut self, w: f64, d: f64, m: f64) {
        self.dd += w * d * d;
        self.dm += w * d * m;
        self.mm += w * m * m;
    }
}

/// One channel's fitted gain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gain {
    /// The gain that minimises the channel's chi-square with its prior.
    pub value: f64,
    /// Its posterior standard deviation, `1 / sqrt(sum w m^2 + 1 / sigma_g^2)`.
    pub sigma: f64,
    /// The prior's term at it, `((g - 1) / sigma_g)^2`.
    pub penalty: f64,
}

/// The profiled gain of a channel with sums `s` under the prior of
/// standard deviation `sigma_g` (0: fixed at 1).
pub fn fit(s: &Sums, sigma_g: f64) -> Gain {
    if sigma_g <= 0.0 {
        return Gain {
            value: 1.0,
            sigma: 0.0,
            penalty: 0.0,
        };
    }
    let p = 1.0 / (sigma_g * sigma_g);
    let g = (s.dm + p) / (s.mm + p);
    Gain {
        value: g,
        sigma: 1.0 / (s.mm + p).sqrt(),
        penalty: p * (g - 1.0) * (g - 1.0),
    }
}

/// The channel's chi-square at its profiled gain, from its sums.
pub fn profiled_chi2(s: &Sums, sigma_g: f64) -> f64 {
    let g = fit(s, sigma_g);
    (s.dd - 2.0 * g.value * s.dm + g.value * g.value * s.mm).max(0.0) + g.penalty
}

/// Whether a fitted gain is a calibration suspect (see the module doc).
pub fn suspect(g: &Gain, sigma_g: f64) -> bool {
    let off = (g.value - 1.0).abs();
    sigma_g > 0.0 && off > SUSPECT_SIGMAS * sigma_g && g.sigma < off / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sums(d: &[f64], m: &[f64]) -> Sums {
        let mut s = Sums::default();
        for (a, b) in d.iter().zip(m) {
            s.add(1.0, *a, *b);
        }
        s
    }

    #[test]
    fn a_strong_channel_takes_the_datas_gain() {
        // d = 1.3 m exactly, sum m^2 = 1e6 >> 1 / sigma^2 = 400: the fit is
        // the least-squares ratio pulled towards 1 by 400 / (1e6 + 400).
        let m: Vec<f64> = (0..1000).map(|i| 44.7 * ((i as f64) * 0.1).sin()).collect();
        let d: Vec<f64> = m.iter().map(|v| 1.3 * v).collect();
        let s = sums(&d, &m);
        let g = fit(&s, 0.05);
        let expect = (1.3 * s.mm + 400.0) / (s.mm + 400.0);
        assert!((g.value - expect).abs() < 1e-12, "{g:?}");
        assert!((g.value - 1.3).abs() < 2e-4);
        assert!(suspect(&g, 0.05));
        // The profiled chi-square is the residual plus the prior's term.
        let direct: f64 = d
            .iter()
            .zip(&m)
            .map(|(a, b)| (a - g.value * b).powi(2))
            .sum::<f64>()
            + g.penalty;
        let c = profiled_chi2(&s, 0.05);
        assert!((c - direct).abs() <= 1e-6 * direct.max(1.0), "{c} {direct}");
    }

    #[test]
    fn a_weak_channel_keeps_its_prior_and_a_zero_sigma_fixes_the_gain() {
        // sum m^2 = 1 << 400: the data hardly move the gain.
        let s = sums(&[2.0], &[1.0]);
        let g = fit(&s, 0.05);
        assert!((g.value - 1.0).abs() < 0.003, "{g:?}");
        assert!(!suspect(&g, 0.05));
        let f = fit(&s, 0.0);
        assert_eq!(f.value, 1.0);
        assert_eq!(profiled_chi2(&s, 0.0), 1.0);
    }
}

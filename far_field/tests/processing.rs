//! Checks of source processing against closed forms.

use far_field::brune;
use far_field::decomposition::decompose;
use far_field::invariance;
use far_field::processing::{spectra, summarize, Impactor};
use far_field::{LinearityReport, Medium, SourceTimeFunction};
use std::f64::consts::PI;

fn medium() -> Medium {
    Medium::from_bulk_shear(10e6, 10e6, 880.0).unwrap()
}

fn stf(time: Vec<f64>, force: Vec<[f64; 3]>, moment: Vec<[[f64; 3]; 3]>) -> SourceTimeFunction {
    SourceTimeFunction {
        time,
        force,
        moment,
        max_antisymmetry_ratio: 0.0,
        coupling_radius: 0.3,
        linearity: LinearityReport::default(),
        medium: medium(),
        free_surface: false,
        surface_work: Vec::new(),
    }
}

/// Jost and Herrmann (1989) / Vavrycuk (2001) end members.
#[test]
fn decomposition_end_members() {
    let dc = decompose(&[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    assert!(
        (dc.dc_fraction - 1.0).abs() < 1e-12
            && dc.iso_fraction.abs() < 1e-12
            && (dc.scalar_moment - 1.0).abs() < 1e-12
    );
    let iso = decompose(&[[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]);
    assert!((iso.iso_fraction - 1.0).abs() < 1e-12 && iso.dc_fraction.abs() < 1e-12);
    // Axisymmetric impact-like source: iso + CLVD, no DC.
    let ax = decompose(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 4.0]]);
    // iso 2, deviatoric (-1, -1, 2): eps = 1/2, M* = 4, C_ISO = 1/2, C_CLVD = 1/2.
    assert!(
        ax.dc_fraction < 1e-12
            && (ax.clvd_fraction - 0.5).abs() < 1e-12
            && (ax.iso_fraction - 0.5).abs() < 1e-12
    );
    assert!((ax.iso_fraction.abs() + ax.clvd_fraction.abs() - 1.0).abs() < 1e-12);
}

/// Brune's omega-square source: M(t) = M0 (1 - (1 + w t) e^{-w t}), w = 2 pi fc,
/// has moment rate M0 w^2 t e^{-w t} and spectrum M0 / (1 + (f/fc)^2) exactly.
/// The fit must return fc within 2 % and M0 within 2 % (sampling and record length).
#[test]
fn brune_fit_recovers_corner_frequency() {
    let (m0, fc) = (1.0e3, 150.0);
    let w = 2.0 * PI * fc;
    let dt = 1e-5;
    let time: Vec<f64> = (0..8000).map(|i| i as f64 * dt).collect();
    let moment = time
        .iter()
        .map(|&t| {
            let m = m0 * (1.0 - (1.0 + w * t) * (-w * t).exp());
            [[0.0, m, 0.0], [m, 0.0, 0.0], [0.0, 0.0, 0.0]]
        })
        .collect();
    let s = stf(time.clone(), vec![[0.0; 3]; time.len()], moment);
    let sum = summarize(&s, None);
    let b = sum.brune.unwrap();
    eprintln!(
        "brune: fc {:.3} +- {:.3} Hz (true {fc}), omega0 {:.2} (true {m0}), M0 {:.2}",
        b.corner_frequency, b.corner_frequency_sigma, b.omega0, sum.seismic_moment
    );
    assert!((b.corner_frequency / fc - 1.0).abs() < 0.02);
    assert!((b.omega0 / m0 - 1.0).abs() < 0.02);
    assert!((sum.seismic_moment / m0 - 1.0).abs() < 1e-3);
    // The uncertainty reflects the residual sampling distortion: small, and the
    // true value lies within two sigma.
    assert!(
        b.corner_frequency_sigma < 0.05 * fc
            && (b.corner_frequency - fc).abs() < 2.0 * b.corner_frequency_sigma
    );
}

/// `brune::fit` on its own (reference: the fitted model itself,
/// Omega0 / (1 + (f / fc)^2), Brune 1970): a spectrum that is exactly that
/// model, sampled at 200 log-spaced frequencies, gives back fc and Omega0 to
/// the grid-plus-parabola search's precision (the 400-point log grid spans
/// four decades here, steps of 2.3 %; the parabola through the three best
/// points of an exactly quadratic-near-minimum misfit is good to far better
/// than 1e-3) with a misfit at round-off; and the two documented refusals
/// return `None`: fewer than 4 usable points (one point; four points of
/// which two are outside the band or non-positive), and a flat spectrum,
/// whose best corner runs off the top of the band.
#[test]
fn brune_fit_exact_model_and_refusals() {
    let (o0, fc) = (3.5e2, 40.0);
    let f: Vec<f64> = (0..200)
        .map(|i| 10f64.powf(i as f64 / 199.0 * 3.0))
        .collect();
    let a: Vec<f64> = f.iter().map(|&x| o0 / (1.0 + (x / fc).powi(2))).collect();
    let b = brune::fit(&f, &a, 1.0, 1000.0).expect("a corner inside the band");
    assert!(
        (b.corner_frequency / fc - 1.0).abs() < 1e-3,
        "fc {} against {fc}",
        b.corner_frequency
    );
    assert!(
        (b.omega0 / o0 - 1.0).abs() < 1e-3,
        "Omega0 {} against {o0}",
        b.omega0
    );
    assert!(b.rms_log_misfit < 1e-3, "misfit {}", b.rms_log_misfit);
    assert_eq!(b.band, [1.0, 1000.0]);
    // Fewer than 4 usable points.
    assert!(brune::fit(&[1.0], &[1.0], 0.0, 10.0).is_none());
    assert!(brune::fit(&[1.0, 2.0, 3.0, 20.0], &[1.0, 0.9, -0.5, 0.1], 0.0, 10.0).is_none());
    // A flat spectrum has no corner in the band.
    let flat = vec![2.0; f.len()];
    assert!(brune::fit(&f, &flat, 1.0, 1000.0).is_none());
}

/// Radiated energy of a double couple: (1/(15 pi rho alpha^5) + 1/(10 pi rho beta^5))
/// integral M0''(t)^2 dt; for the Brune source M0'' = M0 w^2 (1 - w t) e^{-w t}, whose
/// square integrates to M0^2 w^3 / 4. Within 1 %: M0'' jumps to its peak at t = 0, so
/// the first sample interval carries (w dt)/(1/4) of the integral and half of it is
/// lost to the differences; dt = 2e-6 s (w dt = 6e-4) keeps that below 0.2 %.
/// Also the impulse of a force pulse and the ratios.
#[test]
fn energy_and_momentum() {
    let m = medium();
    let (m0, fc) = (1.0e3, 50.0);
    let w = 2.0 * PI * fc;
    let dt = 2e-6;
    let time: Vec<f64> = (0..30000).map(|i| i as f64 * dt).collect();
    let moment = time
        .iter()
        .map(|&t| {
            let v = m0 * (1.0 - (1.0 + w * t) * (-w * t).exp());
            [[0.0, v, 0.0], [v, 0.0, 0.0], [0.0, 0.0, 0.0]]
        })
        .collect();
    let force: Vec<[f64; 3]> = time
        .iter()
        .map(|&t| [0.0, 0.0, -0.5 * w * w * t * (-w * t).exp()])
        .collect();
    let s = stf(time, force, moment);
    let imp = Impactor {
        mass: 0.29e-3,
        velocity: 980.0,
    };
    let sum = summarize(&s, Some(imp));
    let exact = (1.0 / (15.0 * PI * m.rho * m.alpha().powi(5))
        + 1.0 / (10.0 * PI * m.rho * m.beta().powi(5)))
        * m0
        * m0
        * w.powi(3)
        / 4.0;
    let e = sum.budget.radiated_energy_moment;
    eprintln!(
        "energy: {e:.4e} J vs {exact:.4e} J; impulse {:.5} N s",
        sum.budget.impulse[2]
    );
    assert!((e / exact - 1.0).abs() < 0.01);
    assert!((sum.budget.impulse[2] + 0.5).abs() < 1e-3);
    assert!(
        (sum.momentum_ratio.unwrap() - 0.5 / imp.momentum()).abs() < 1e-3 * 0.5 / imp.momentum()
    );
    assert!(
        (sum.seismic_efficiency.unwrap() - sum.budget.radiated_energy / 139.258).abs()
            < 1e-3 * sum.seismic_efficiency.unwrap()
    );
    let sp = spectra(&s);
    assert_eq!(sp.frequency.len(), sp.moment_rate_spectrum.len());
    assert!((sp.moment_rate_spectrum[0] / m0 - 1.0).abs() < 0.01);
}

/// Invariance: three surfaces whose sources differ by 0.1 %, 1 % and 10 % from the
/// outermost: the 10 % one is rejected, the innermost agreeing one is chosen.
#[test]
fn invariance_picks_innermost_agreeing_surface() {
    let time: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
    let mk = |scale: f64, r: f64| {
        let mut s = stf(
            time.clone(),
            time.iter().map(|&t| [0.0, 0.0, -t * scale]).collect(),
            time.iter()
                .map(|&t| {
                    [
                        [t * scale, 0.0, 0.0],
                        [0.0, t * scale, 0.0],
                        [0.0, 0.0, 2.0 * t * scale],
                    ]
                })
                .collect(),
        );
        s.coupling_radius = r;
        s
    };
    let v = vec![
        ("r4".to_string(), mk(1.0, 0.4)),
        ("r1".to_string(), mk(1.1, 0.1)),
        ("r2".to_string(), mk(1.01, 0.2)),
        ("r3".to_string(), mk(1.001, 0.3)),
    ];
    let inv = invariance::compare(&v, 0.05);
    assert_eq!(inv.names, vec!["r1", "r2", "r3", "r4"]);
    assert_eq!(inv.chosen, 1);
    assert!(inv.converged && inv.spread[0] > 0.05 && inv.spread[1] < 0.02);
}

/// Scaling: the lab run scaled to its own impactor and target is unchanged; the
/// lab crater comes out at the size the pi-scaling gives for a 0.29 g bead at
/// 980 m/s in sand (about 0.1-0.2 m, as in vertical-gun experiments), and a Mars
/// impact of 10 kg at 10 km/s gets a larger moment and a lower corner frequency.
#[test]
fn scaling_identity_and_direction() {
    use far_field::scaling::{crater_diameter, scale, ScalingTarget};
    let time: Vec<f64> = (0..50).map(|i| i as f64 * 1e-4).collect();
    let s = stf(
        time.clone(),
        time.iter().map(|&t| [0.0, 0.0, -t]).collect(),
        time.iter()
            .map(|&t| [[t, 0.0, 0.0], [0.0, t, 0.0], [0.0, 0.0, 3.0 * t]])
            .collect(),
    );
    let lab = ScalingTarget::lab(medium());
    let imp = Impactor {
        mass: 0.29e-3,
        velocity: 980.0,
    };
    let same = scale(&s, &imp, &lab, &imp, &lab).unwrap();
    assert_eq!(same.source, s);
    let d = crater_diameter(&imp, 2230.0, 880.0, 9.81, &Default::default());
    eprintln!("lab crater diameter {d:.3} m");
    assert!(d > 0.05 && d < 0.4);
    let mars = scale(
        &s,
        &imp,
        &lab,
        &Impactor {
            mass: 10.0,
            velocity: 1e4,
        },
        &ScalingTarget::mars(),
    )
    .unwrap();
    assert!(mars.moment_factor > 1.0 && mars.time_stretch > 1.0);
    // A closed surface: its full tensor scales as it is.
    for (a, b) in mars.source.moment.iter().zip(&s.moment) {
        for (ra, rb) in a.iter().zip(b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - mars.moment_factor * y).abs() <= 1e-12 * x.abs().max(1.0));
            }
        }
    }
    assert!(mars.assumptions.iter().all(|a| !a.reference.is_empty()));
    assert!(scale(
        &s,
        &imp,
        &lab,
        &Impactor {
            mass: -1.0,
            velocity: 1e4
        },
        &lab
    )
    .is_err());
}

/// Scaling a source at the free surface scales its effective surface source:
/// on a synthetic lab source with a known surface source (M_xx = M_yy = t,
/// M_zz = 3 t: with the lab's k = lambda / (lambda + 2 mu) = (10 - 20/3) /
/// (10 + 40/3) = 1/7 the surface moment is t (1 - 3/7) = 4 t / 7), the scaled
/// surface source read with the target's medium (Mars, k = 0.0329) is the lab
/// one times the stated moment factor at the stretched times, and the force
/// the lab's times the force factor. Reference: the stated factors of
/// `scaling` (module docs), nothing fitted.
#[test]
fn scaling_scales_the_effective_surface_source() {
    use far_field::scaling::{scale, ScalingTarget};
    let time: Vec<f64> = (0..50).map(|i| i as f64 * 1e-4).collect();
    let mut s = stf(
        time.clone(),
        time.iter().map(|&t| [0.0, 0.0, -t]).collect(),
        time.iter()
            .map(|&t| {
                [
                    [t, 0.2 * t, 0.5 * t],
                    [0.2 * t, t, 0.0],
                    [0.5 * t, 0.0, 3.0 * t],
                ]
            })
            .collect(),
    );
    s.free_surface = true;
    let k_lab = s.medium.surface_k();
    assert!((k_lab - 1.0 / 7.0).abs() < 1e-12, "{k_lab}");
    let lab = ScalingTarget::lab(medium());
    let imp = Impactor {
        mass: 0.29e-3,
        velocity: 980.0,
    };
    let target = ScalingTarget::mars();
    let k_t = target.medium.surface_k();
    assert!((k_t - k_lab).abs() > 0.1, "the test needs another k: {k_t}");
    let big = Impactor {
        mass: 10.0,
        velocity: 1e4,
    };
    let out = scale(&s, &imp, &lab, &big, &target).unwrap();
    for i in 0..s.len() {
        assert!((out.source.time[i] - out.time_stretch * s.time[i]).abs() < 1e-15);
        let (a, b) = (out.source.surface_source(i), s.surface_source(i));
        let t = s.time[i];
        assert!((b.mxx - 4.0 / 7.0 * t).abs() < 1e-12);
        for (x, y) in [(a.mxx, b.mxx), (a.myy, b.myy), (a.mxy, b.mxy)] {
            assert!(
                (x - out.moment_factor * y).abs()
                    <= 1e-12 * (out.moment_factor * y).abs().max(1e-30),
                "sample {i}: {x} vs {} x {y}",
                out.moment_factor
            );
        }
        for (x, y) in a.force.iter().zip(&b.force) {
            assert!(
                (x - out.force_factor * y).abs() <= 1e-12 * (out.force_factor * y).abs().max(1e-30)
            );
        }
    }
    // The identity: the lab to itself keeps the radiating source.
    let same = scale(&s, &imp, &lab, &imp, &lab).unwrap();
    for i in 0..s.len() {
        assert_eq!(same.source.surface_source(i), s.surface_source(i));
    }
}

/// The crater law inverted: the mass found for a diameter makes that
/// diameter again (the law's own round trip), and a 10 kg, 10 km/s Mars
/// impactor's crater maps back to 10 kg.
#[test]
fn impactor_mass_for_a_crater_inverts_the_crater_law() {
    use far_field::scaling::{crater_diameter, impactor_mass_for_crater, ScalingTarget};
    let mars = ScalingTarget::mars();
    let imp = Impactor {
        mass: 10.0,
        velocity: 1e4,
    };
    let d = crater_diameter(
        &imp,
        mars.impactor_density,
        mars.medium.rho,
        mars.gravity,
        &mars.crater,
    );
    let m = impactor_mass_for_crater(d, 1e4, &mars).unwrap();
    assert!((m / 10.0 - 1.0).abs() < 1e-9, "{m}");
    assert!(impactor_mass_for_crater(-1.0, 1e4, &mars).is_err());
    assert!(impactor_mass_for_crater(1e9, 1e4, &mars).is_err());
}

//! Reference mathematics: closed form against quadrature, the article's fit, the albedo.

use schlick_rtl::math::reference::{self, Form};

const FORMS: [Form; 2] = [Form::Integral, Form::Printed];

/// n log-spaced over [1, 10⁶], plus the integers the hard cases care about.
fn exponents() -> Vec<f64> {
    let mut ns: Vec<f64> = (0..=120)
        .map(|i| 10f64.powf(6.0 * i as f64 / 120.0))
        .collect();
    ns.extend([1.0, 1.25, 1.2500001, 2.0, 1023.0, 1e6]);
    ns
}

#[test]
fn closed_form_agrees_with_quadrature_to_1e12_on_1_to_1e6() {
    for form in FORMS {
        for n in exponents() {
            let closed = reference::int_closed(form, n);
            let quad = reference::int_quadrature(form, n);
            let rel = ((closed - quad) / quad).abs();
            assert!(
                rel <= 1e-12,
                "{form:?} n={n}: closed {closed:e} quad {quad:e} rel {rel:e}"
            );
        }
    }
}

#[test]
fn exact_coefficient_normalizes_to_one() {
    for form in FORMS {
        for n in exponents() {
            let rho = reference::reflectance(form, n, reference::coef_exact(form, n));
            assert!((rho - 1.0).abs() < 1e-14, "{form:?} n={n}: {rho}");
        }
    }
}

#[test]
fn integral_form_peak_is_064_and_printed_peak_falls_with_n() {
    for n in [1.0, 2.0, 10.0, 1023.0, 1e6] {
        assert!((reference::lobe(Form::Integral, 1.0, n) - 0.64).abs() < 1e-15);
        let printed = reference::lobe(Form::Printed, 1.0, n);
        assert!((printed - 1.0 / (0.25 * n + 1.25)).abs() < 1e-15);
    }
}

#[test]
fn lobe_is_monotone_non_decreasing_in_c() {
    for form in FORMS {
        for n in [1.0, 1.3, 2.0, 50.0, 1023.0] {
            let mut prev = 0.0;
            for k in 0..=4096 {
                let f = reference::lobe(form, k as f64 / 4096.0, n);
                assert!(f >= prev, "{form:?} n={n} k={k}");
                prev = f;
            }
        }
    }
}

#[test]
fn articles_fit_is_measured_not_assumed() {
    // The article claims |coef_fit·2π·Int − 1| stays small on [2, 1000]. Measured here for the
    // integral form: the fit gains energy (ρ > 1) at n = 2 and strongly at large n.
    let rho = |n: f64| reference::reflectance(Form::Integral, n, reference::coef_fit(n));
    assert!(rho(2.0) > 1.1);
    assert!(rho(1000.0) > 1.8);
    let worst = (2..=1000)
        .map(|n| (rho(n as f64) - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst > 0.8, "{worst}");
}

#[test]
fn directional_albedo_never_exceeds_one() {
    for form in FORMS {
        for n in [1.0, 2.0, 10.0, 100.0, 1000.0] {
            let coef = reference::coef_exact(form, n);
            for deg in (0..=89).step_by(4).chain([89]) {
                let rho = reference::directional_albedo(form, n, coef, (deg as f64).to_radians());
                assert!(rho <= 1.0 + 1e-12, "{form:?} n={n} θ={deg}: {rho}");
            }
        }
    }
}

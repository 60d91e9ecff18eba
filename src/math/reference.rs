//! Reference mathematics in f64 (docs/math.md §1): the lobe, its normalization integral in closed form
//! and by quadrature, the exact and fitted coefficients, and the directional albedo.
//!
//! Written for large n: `1 − c²` is formed as `(1 − c)(1 + c)` and every denominator is a sum of
//! non-negative terms, so nothing cancels.

use crate::math::quadrature::integrate;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which reading of the article's formula (docs/math.md §1).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize, Default,
)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// `c² / ((1+1/4)·(n − n·c² + (1+1/4)·c))`, as in the normalization integral (default).
    #[default]
    Integral,
    /// `c² / ((1+1/4)·n − n·c² + (1+1/4)·c)`, as in the definition line.
    Printed,
}

impl Form {
    /// Lower-case name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Form::Integral => "integral",
            Form::Printed => "printed",
        }
    }

    /// κ of the denominator κ·(…): an error δ in the scaled term n·u moves d by κ·δ.
    pub fn kappa(self) -> f64 {
        self.denominator_terms(1.0).0
    }

    /// The denominator written as `κ·(n(1−t²) + β·t + γ′)` with every term non-negative:
    /// returns (κ, β, γ′) for exponent `n`.
    fn denominator_terms(self, n: f64) -> (f64, f64, f64) {
        match self {
            Form::Integral => (1.25, 1.25, 0.0),
            Form::Printed => (1.0, 1.25, 0.25 * n),
        }
    }
}

impl std::str::FromStr for Form {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "integral" => Ok(Form::Integral),
            "printed" => Ok(Form::Printed),
            _ => Err("form must be one of: integral, printed".into()),
        }
    }
}

/// The denominator of the lobe at cosine `c`, exponent `n`.
pub fn denominator(form: Form, c: f64, n: f64) -> f64 {
    let (kappa, beta, gamma) = form.denominator_terms(n);
    kappa * (n * ((1.0 - c) * (1.0 + c)) + beta * c + gamma)
}

/// The un-normalized lobe f(c, n) (docs/math.md §1). Zero for c ≤ 0.
pub fn lobe(form: Form, c: f64, n: f64) -> f64 {
    if c <= 0.0 {
        return 0.0;
    }
    c * c / denominator(form, c, n)
}

/// Int(n) = ∫₀¹ t·f(t, n) dt in closed form (partial fractions), free of cancellation.
pub fn int_closed(form: Form, n: f64) -> f64 {
    // t·f = t³ / (κ·Q(t)), Q(t) = −n t² + β t + γ = n (t1 − t)(t − t2), t1 > 1, t2 < 0.
    let (kappa, beta, gamma_extra) = form.denominator_terms(n);
    let gamma = n + gamma_extra;
    let disc = (beta * beta + 4.0 * n * gamma).sqrt();
    let t1 = (beta + disc) / (2.0 * n);
    let t2 = -gamma / (n * t1);
    // Q(1) = β + γ − n = β + γ′, exact; t1 − 1 = Q(1) / (n (1 − t2)) avoids √ − 2n cancelling.
    let t1_minus_1 = (beta + gamma_extra) / (n * (1.0 - t2));
    // t³ = Q(t)(A t + B) + C t + D.
    let a = -1.0 / n;
    let b = -beta / (n * n);
    let c = gamma / n + beta * beta / (n * n);
    let d = beta * gamma / (n * n);
    let e = (c * t1 + d) / (t1 - t2);
    let h = (c * t2 + d) / (t1 - t2);
    // ∫₀¹ dt/(t1 − t) = ln(t1/(t1 − 1)); ∫₀¹ dt/(t − t2) = ln((1 − t2)/(−t2)).
    let l1 = (t1_minus_1).ln_1p() - t1_minus_1.ln();
    let l2 = (-1.0 / t2).ln_1p();
    let poly = 0.5 * a + b;
    (poly + (e * l1 + h * l2) / n) / kappa
}

/// Int(n) by adaptive quadrature, independent of the closed form.
pub fn int_quadrature(form: Form, n: f64) -> f64 {
    integrate(|t| t * lobe(form, t, n), 0.0, 1.0, 1e-15)
}

/// The exact normalizing coefficient coef(n) = 1 / (2π · Int(n)).
pub fn coef_exact(form: Form, n: f64) -> f64 {
    1.0 / (2.0 * PI * int_closed(form, n))
}

/// The article's fitted coefficient: 0.125·(n − 45.76/(n + 46.578)) + 1.317.
pub fn coef_fit(n: f64) -> f64 {
    0.125 * (n - 45.76 / (n + 46.578)) + 1.317
}

/// Hemispherical reflectance ρ = coef · 2π · Int(n) for a given coefficient.
pub fn reflectance(form: Form, n: f64, coef: f64) -> f64 {
    coef * 2.0 * PI * int_closed(form, n)
}

/// ∫₀^{2π} max(0, A − B cos φ) dφ for B ≥ 0: the azimuthal part of the albedo, exact.
fn clipped_cosine_azimuth(a: f64, b: f64) -> f64 {
    if b <= a.abs() {
        return if a > 0.0 { 2.0 * PI * a } else { 0.0 };
    }
    let phi0 = (a / b).acos();
    2.0 * ((PI - phi0) * a + b * phi0.sin())
}

/// Directional albedo ρ(θᵢ) of the lobe placed around the mirror direction (Phong style),
/// upper hemisphere only: ∫ coef·f(R·V, n)·cos θₒ dωₒ. The azimuth about R is integrated
/// exactly; the polar angle by adaptive quadrature.
pub fn directional_albedo(form: Form, n: f64, coef: f64, theta_i: f64) -> f64 {
    let (st, ct) = theta_i.sin_cos();
    // Split the polar range at the lobe's width so the quadrature sees the peak.
    let width = (4.0 / n).sqrt().min(PI / 2.0);
    let integrand = |alpha: f64| {
        let (sa, ca) = alpha.sin_cos();
        lobe(form, ca, n) * clipped_cosine_azimuth(ca * ct, sa * st) * sa
    };
    let inner = integrate(integrand, 0.0, width, 1e-13);
    let outer = if width < PI / 2.0 {
        integrate(integrand, width, PI / 2.0, 1e-13)
    } else {
        0.0
    };
    coef * (inner + outer)
}

/// The same albedo by a plain 2-D tensor Gauss–Kronrod quadrature over (α, φ), used only to
/// cross-check `directional_albedo`.
pub fn directional_albedo_2d(form: Form, n: f64, coef: f64, theta_i: f64) -> f64 {
    let (st, ct) = theta_i.sin_cos();
    let width = (4.0 / n).sqrt().min(PI / 2.0);
    let row = |alpha: f64| {
        let (sa, ca) = alpha.sin_cos();
        let f = lobe(form, ca, n);
        if f == 0.0 {
            return 0.0;
        }
        let cos_out = |phi: f64| (ca * ct - sa * phi.cos() * st).max(0.0);
        // The clipping kink sits at φ0; split there so both pieces are smooth.
        let kink = if sa * st > (ca * ct).abs() {
            (ca * ct / (sa * st)).acos()
        } else {
            0.0
        };
        let tol = 1e-12;
        let half = if kink > 0.0 {
            integrate(cos_out, 0.0, kink, tol) + integrate(cos_out, kink, PI, tol)
        } else {
            integrate(cos_out, 0.0, PI, tol)
        };
        f * 2.0 * half * sa
    };
    let mut total = integrate(row, 0.0, width, 1e-11);
    if width < PI / 2.0 {
        total += integrate(row, width, PI / 2.0, 1e-11);
    }
    coef * total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_is_064_for_integral_form() {
        for n in [1.0, 2.0, 100.0, 1023.0] {
            assert!((lobe(Form::Integral, 1.0, n) - 0.64).abs() < 1e-15);
        }
        assert!((lobe(Form::Printed, 1.0, 4.0) - 1.0 / 2.25).abs() < 1e-15);
    }

    #[test]
    fn albedo_at_normal_incidence_is_the_hemispherical_reflectance() {
        for form in [Form::Integral, Form::Printed] {
            for n in [1.0, 10.0, 1000.0] {
                let coef = coef_exact(form, n);
                let rho = directional_albedo(form, n, coef, 0.0);
                assert!((rho - 1.0).abs() < 1e-10, "{form:?} n={n}: {rho}");
            }
        }
    }

    #[test]
    fn albedo_azimuth_exact_agrees_with_2d_quadrature() {
        for form in [Form::Integral, Form::Printed] {
            for n in [1.0, 30.0] {
                for deg in [20.0f64, 60.0, 85.0] {
                    let coef = coef_exact(form, n);
                    let a = directional_albedo(form, n, coef, deg.to_radians());
                    let b = directional_albedo_2d(form, n, coef, deg.to_radians());
                    assert!((a - b).abs() < 1e-8, "{form:?} n={n} θ={deg}: {a} vs {b}");
                }
            }
        }
    }
}

//! The article's comparisons, measured: the modified lobe beside Phong's cosⁿψ, Schlick's
//! rational form and the Gaussian lobe, as functions of the angle ψ between R and V (Blinn's
//! variants are the same functions of the angle between N and H).
//!
//! The four lobes, for exponent n and c = cos ψ:
//!
//! | model | g(ψ, n) | peak g(0, n) |
//! |---|---|---|
//! | `phong` | cosⁿψ (the reference) | 1 |
//! | `schlick` | c / (n − n·c + c), Schlick's rational approximation of cosⁿψ | 1 |
//! | `modified` | this project's lobe in the chosen form ([`reference::lobe`]) | 0.64 (integral) |
//! | `gauss` | exp(−n·ψ²/2) | 1 |
//!
//! **Reading of the Gaussian.** The article's text (extracted from a PDF) gives the Gaussian
//! lobe's pieces out of order: an exponent built from `n`, the angle `∠(H, L)` squared and a
//! `2` set apart as a denominator, with the base `e`. It is read here as
//! exp(−n·γ²/2): the same exponent is the limit of Lyon's approximation the article quotes
//! next, (1 − n·γ²/2^(w+1))^(2^w) → exp(−n·γ²/2) as w grows, and it is the second-order match
//! of cosⁿγ at the peak (ln cos γ = −γ²/2 − γ⁴/12 − …), which is what a Gaussian stand-in for
//! Phong is meant to be. The angle is the lobe's own angle (ψ here, or ∠(N, H) Blinn style);
//! `∠(H, L)` in the extracted text is taken for that angle. Unlike the other three, the
//! Gaussian is not zero at ψ = 90°; it is evaluated on [0°, 90°] only.
//!
//! Every lobe decreases monotonically in ψ on [0°, 90°] (tested), so its peak is at ψ = 0 and
//! each level is crossed once: the half-width and the tail angle are found by bisection to
//! the resolution of f64.
//!
//! The metrics ([`measure`]): peak, half-width (½ of the peak), tail angle (1 % of the peak),
//! the largest relative shape error against Phong over the epicentre (ψ where cosⁿψ ≥ ½) with
//! each lobe divided by its own peak, and the equivalent Phong exponent
//! n_P = ln(½) / ln(cos ψ_half). [`match_phong`] answers the inverse question: the integer
//! exponent of the unit whose half-width is closest to a Phong lobe's.

pub mod plot;

use crate::math::quadrature::integrate;
use crate::math::reference::{self, Form};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Level of the half-width, relative to the peak.
pub const HALF_LEVEL: f64 = 0.5;
/// Level of the tail angle, relative to the peak.
pub const TAIL_LEVEL: f64 = 0.01;
/// Uniform samples of the epicentre before the worst one is refined.
pub const EPICENTRE_SAMPLES: usize = 4096;

/// Which lobe.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    schemars::JsonSchema,
    Deserialize,
    Default,
)]
#[serde(rename_all = "lowercase")]
pub enum LobeModel {
    /// cosⁿψ.
    Phong,
    /// Schlick's rational form c / (n − n·c + c).
    Schlick,
    /// The modified Schlick lobe of this project (in the form chosen elsewhere).
    #[default]
    Modified,
    /// The Gaussian lobe exp(−n·ψ²/2).
    Gauss,
}

/// The four models in the order they are reported.
pub const MODELS: [LobeModel; 4] = [
    LobeModel::Phong,
    LobeModel::Schlick,
    LobeModel::Modified,
    LobeModel::Gauss,
];

/// The legal names, in words, for error messages.
pub const MODEL_NAMES: &str = "\"phong\", \"schlick\", \"modified\" or \"gauss\"";

impl LobeModel {
    /// Lower-case name used on the command line, in files and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            LobeModel::Phong => "phong",
            LobeModel::Schlick => "schlick",
            LobeModel::Modified => "modified",
            LobeModel::Gauss => "gauss",
        }
    }

    /// The lobe at angle `psi` (radians, in [0, π/2]) for exponent `n`; zero beyond π/2.
    pub fn at_angle(self, form: Form, psi: f64, n: f64) -> f64 {
        if !(0.0..=FRAC_PI_2).contains(&psi) {
            return 0.0;
        }
        match self {
            LobeModel::Phong => (n * ln_cos(psi)).exp(),
            LobeModel::Schlick => {
                let c = psi.cos();
                // 1 − c = 2·sin²(ψ/2), without cancellation near the peak.
                let one_minus_c = 2.0 * (0.5 * psi).sin().powi(2);
                if c <= 0.0 {
                    0.0
                } else {
                    c / (n * one_minus_c + c)
                }
            }
            LobeModel::Modified => reference::lobe(form, psi.cos(), n),
            LobeModel::Gauss => (-0.5 * n * psi * psi).exp(),
        }
    }

    /// The lobe at cosine `c` (c ≤ 0 gives 0), as a scene evaluates it. `modified` is exactly
    /// [`reference::lobe`]; `gauss` reads c above 1 (rounding) as 1.
    pub fn at_cosine(self, form: Form, c: f64, n: f64) -> f64 {
        if c <= 0.0 || c.is_nan() {
            return 0.0;
        }
        match self {
            LobeModel::Phong => c.powf(n),
            LobeModel::Schlick => c / (n * (1.0 - c) + c),
            LobeModel::Modified => reference::lobe(form, c, n),
            LobeModel::Gauss => {
                let psi = c.min(1.0).acos();
                (-0.5 * n * psi * psi).exp()
            }
        }
    }

    /// The peak value g(0, n).
    pub fn peak(self, form: Form, n: f64) -> f64 {
        self.at_angle(form, 0.0, n)
    }

    /// ∫₀^{π/2} g(θ, n)·cos θ·sin θ dθ: the article's normalization integral for this lobe
    /// about the normal (closed form for `phong` and `modified`, adaptive quadrature else).
    pub fn int_hemisphere(self, form: Form, n: f64) -> f64 {
        match self {
            LobeModel::Phong => 1.0 / (n + 2.0),
            LobeModel::Modified => reference::int_closed(form, n),
            LobeModel::Schlick | LobeModel::Gauss => {
                let f = |t: f64| t * self.at_angle(form, t.clamp(0.0, 1.0).acos(), n);
                // In t = cos θ the lobe sits near t = 1, of width about 1/n; split there.
                let split = (1.0 - 8.0 / n).max(0.0);
                let mut total = integrate(f, split, 1.0, 1e-14);
                if split > 0.0 {
                    total += integrate(f, 0.0, split, 1e-14);
                }
                total
            }
        }
    }

    /// The energy-normalizing coefficient 1 / (2π·Int) of this lobe (ρ = 1 at normal
    /// incidence, as the article normalizes its own lobe).
    pub fn coef(self, form: Form, n: f64) -> f64 {
        1.0 / (2.0 * PI * self.int_hemisphere(form, n))
    }
}

impl std::str::FromStr for LobeModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        MODELS
            .iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("model must be one of {MODEL_NAMES}"))
    }
}

/// ln(cos ψ) without cancellation near ψ = 0: ln(1 − 2·sin²(ψ/2)).
pub fn ln_cos(psi: f64) -> f64 {
    (-2.0 * (0.5 * psi).sin().powi(2)).ln_1p()
}

/// The angle (radians) in [0, π/2] where `g` falls to `level` of its peak, by bisection to the
/// resolution of f64; `None` if it stays above within 90°. `g` must be non-increasing.
pub fn level_angle(g: impl Fn(f64) -> f64, level: f64) -> Option<f64> {
    let target = level * g(0.0);
    if g(FRAC_PI_2) > target {
        return None;
    }
    let (mut lo, mut hi) = (0.0f64, FRAC_PI_2);
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if g(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

/// The largest value of `e` on [a, b]: dense uniform sampling, then golden-section refinement
/// around the best sample. Returns (largest value, where). Deterministic.
pub fn maximize(e: impl Fn(f64) -> f64, a: f64, b: f64, samples: usize) -> (f64, f64) {
    let x = |k: usize| a + (b - a) * k as f64 / samples as f64;
    let (mut best_k, mut best) = (0, e(a));
    for k in 1..=samples {
        let v = e(x(k));
        if v > best {
            best = v;
            best_k = k;
        }
    }
    let (mut lo, mut hi) = (x(best_k.saturating_sub(1)), x((best_k + 1).min(samples)));
    let inv_phi = (5f64.sqrt() - 1.0) / 2.0;
    let mut p = hi - inv_phi * (hi - lo);
    let mut q = lo + inv_phi * (hi - lo);
    let (mut ep, mut eq) = (e(p), e(q));
    for _ in 0..200 {
        if hi - lo <= f64::EPSILON * hi.abs().max(1e-300) {
            break;
        }
        if ep >= eq {
            hi = q;
            q = p;
            eq = ep;
            p = hi - inv_phi * (hi - lo);
            ep = e(p);
        } else {
            lo = p;
            p = q;
            ep = eq;
            q = lo + inv_phi * (hi - lo);
            eq = e(q);
        }
    }
    let mut result = (best, x(best_k));
    for (v, at) in [(ep, p), (eq, q)] {
        if v > result.0 {
            result = (v, at);
        }
    }
    result
}

/// One lobe measured at one exponent.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Row {
    /// The exponent.
    pub n: f64,
    /// The lobe's name.
    pub model: &'static str,
    /// g(0, n).
    pub peak: f64,
    /// Angle where the lobe falls to ½ of its peak, degrees (`None`: not within 90°).
    pub half_width_deg: Option<f64>,
    /// Angle where the lobe falls to 1 % of its peak, degrees (`None`: not within 90°).
    pub tail_deg: Option<f64>,
    /// max |g/g(0) − cosⁿψ| / cosⁿψ over the epicentre (ψ where cosⁿψ ≥ ½).
    pub epicentre_max_rel_error: f64,
    /// Where that largest error occurs, degrees.
    pub epicentre_worst_deg: f64,
    /// ln(½) / ln(cos ψ_half): the Phong exponent with the same half-width.
    pub equivalent_phong_n: Option<f64>,
}

/// The half-width of a lobe, radians.
pub fn half_width(model: LobeModel, form: Form, n: f64) -> Option<f64> {
    level_angle(|psi| model.at_angle(form, psi, n), HALF_LEVEL)
}

/// The Phong exponent with half-width `psi_half` (radians): ln(½) / ln(cos ψ_half).
pub fn equivalent_phong_n(psi_half: f64) -> f64 {
    HALF_LEVEL.ln() / ln_cos(psi_half)
}

/// All metrics of one lobe at exponent `n`.
pub fn measure(model: LobeModel, form: Form, n: f64) -> Row {
    let g = |psi: f64| model.at_angle(form, psi, n);
    let peak = g(0.0);
    let half = level_angle(g, HALF_LEVEL);
    let tail = level_angle(g, TAIL_LEVEL);
    let phong_half = half_width(LobeModel::Phong, form, n).unwrap_or(FRAC_PI_2);
    let error = |psi: f64| {
        let p = LobeModel::Phong.at_angle(form, psi, n);
        (g(psi) / peak / p - 1.0).abs()
    };
    let (worst, at) = maximize(error, 0.0, phong_half, EPICENTRE_SAMPLES);
    Row {
        n,
        model: model.name(),
        peak,
        half_width_deg: half.map(f64::to_degrees),
        tail_deg: tail.map(f64::to_degrees),
        epicentre_max_rel_error: worst,
        epicentre_worst_deg: at.to_degrees(),
        equivalent_phong_n: half.map(equivalent_phong_n),
    }
}

/// Every model at every exponent, in the order of `ns` then [`MODELS`].
pub fn compare(form: Form, ns: &[f64]) -> Vec<Row> {
    ns.iter()
        .flat_map(|&n| MODELS.iter().map(move |&m| measure(m, form, n)))
        .collect()
}

/// The answer to "which exponent of the unit looks like Phong's cosᴺψ?".
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct PhongMatch {
    /// The lobe's form.
    pub form: &'static str,
    /// The Phong exponent asked about.
    pub phong_n: f64,
    /// Its half-width, degrees.
    pub phong_half_width_deg: f64,
    /// The integer exponent of the modified lobe, in 1..=n_max, whose half-width is closest.
    pub modified_n: u32,
    /// That lobe's half-width, degrees.
    pub modified_half_width_deg: f64,
    /// modified − Phong half-width, degrees.
    pub half_width_error_deg: f64,
    /// Whether the Phong half-width lies within the range the unit's exponents span
    /// (otherwise the answer is the nearest end, 1 or n_max).
    pub within_range: bool,
    /// Largest exponent searched.
    pub n_max: u32,
}

impl crate::formats::PublicFormat for PhongMatch {
    const NAME: &'static str = "compare-phong";
    const VERSION: u32 = 1;
}

/// The integer exponent in 1..=n_max of the modified lobe whose half-width is closest to
/// that of cos^(phong_n)ψ (ties: the smaller n). Scans every exponent.
pub fn match_phong(form: Form, phong_n: f64, n_max: u32) -> PhongMatch {
    let target = half_width(LobeModel::Phong, form, phong_n).expect("Phong falls to ½ by 90°");
    let widths: Vec<f64> = (1..=n_max)
        .map(|n| half_width(LobeModel::Modified, form, f64::from(n)).unwrap_or(FRAC_PI_2))
        .collect();
    let (best, width) = widths
        .iter()
        .enumerate()
        .fold((0usize, widths[0]), |(bi, bw), (i, &w)| {
            if (w - target).abs() < (bw - target).abs() {
                (i, w)
            } else {
                (bi, bw)
            }
        });
    let (lo, hi) = widths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &w| {
        (lo.min(w), hi.max(w))
    });
    PhongMatch {
        form: form.name(),
        phong_n,
        phong_half_width_deg: target.to_degrees(),
        modified_n: best as u32 + 1,
        modified_half_width_deg: width.to_degrees(),
        half_width_error_deg: (width - target).to_degrees(),
        within_range: (lo..=hi).contains(&target),
        n_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_and_cosine_forms_agree() {
        for m in MODELS {
            for form in [Form::Integral, Form::Printed] {
                for n in [1.0, 7.5, 100.0, 1000.0] {
                    for k in 0..=90 {
                        let psi = (k as f64).to_radians();
                        let a = m.at_angle(form, psi, n);
                        let b = m.at_cosine(form, psi.cos(), n);
                        assert!(
                            (a - b).abs() <= 1e-12 * a.max(1e-300) + 1e-15,
                            "{m:?} {n} {k}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn maximize_finds_an_interior_peak() {
        let (v, at) = maximize(|x| -(x - 0.3137).powi(2), 0.0, 1.0, 16);
        assert!((at - 0.3137).abs() < 1e-7 && v > -1e-13, "{v} at {at}");
    }
}

//! The error budget in output ulps, and the bound on the error that holds for each output
//! encoding (what `check` prints and enforces).

use super::super::output::Encoding;
use serde::{Deserialize, Serialize};

/// The error budget in output ulps (docs/math.md §4): the sum must stay below 1.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct ErrorBudget {
    /// From rounding a = n·u to G fraction bits.
    pub scale_ulps: f64,
    /// From the reciprocal (table, Newton steps, truncation of m).
    pub reciprocal_ulps: f64,
    /// From rounding f = s·r.
    pub product_ulps: f64,
    /// From the final round-to-nearest.
    pub output_ulps: f64,
    /// Bound on the reciprocal's relative error.
    pub reciprocal_rel_error: f64,
    /// The table's worst relative error |m·y0 − 1|.
    pub table_rel_error: f64,
    /// Sum of the above, to first order: the bound in fixed point; for a float the relative
    /// terms are in units of 2^−p of x, not in ulps of x's binade, so the bound that holds is
    /// [`ErrorBudget::bound_ulps`].
    pub total_ulps: f64,
}

impl ErrorBudget {
    /// The bound on |out − x| that holds for every legal input, in the units
    /// [`Encoding::error_units`] measures (docs/math.md §8, "The bound `check` prints").
    /// `d_rel` bounds the relative error of d from rounding a (κ·2^−(G+1)/d_min).
    ///
    /// Fixed point: the terms are absolute, in ulps of 2^−W. Each is first order; the exact
    /// error of coef·s·(1+ε)/d̃ against coef·s/d is (coef·s/d̃)·ε − coef·s·(d̃ − d)/(d·d̃), so
    /// with d̃ ≥ d·(1 − d_rel) the scale and reciprocal terms grow by 1/(1 − d_rel):
    /// `(scale + reciprocal)/(1 − d_rel) + product + 1/2`.
    ///
    /// A float with p fraction bits: the scale, reciprocal and product terms are relative, in
    /// units of 2^−p; their sum R·2^p composes (products and the quotient by d̃) to a relative
    /// error of at most R' = R/(1 − R) for the value v before the final rounding (the guard cut
    /// counted as relative too, as the budget does). An ulp of x's binade is
    /// 2^(E−p), E = floor(log2 x), so |v − x| ≤ R'·(x/2^E)·2^p ulp < 2r' ulp with
    /// r' = R'·2^p, as x/2^E < 2. Rounding v to nearest adds 1/2 ulp in x's binade; below it
    /// (spacing 1/2 ulp) at most 1/4 with x/2^E ≈ 1; above it (spacing 2 ulp) the result is
    /// 2^(E+1) itself while v − x < 1 ulp (2r' ≤ 1), closer to x than v, otherwise up to 1
    /// ulp. binary16's subnormals have the fixed spacing 2^−24 and x < 2^−14, so there the
    /// relative terms give less than r' and the subnormal shift's truncation (nested in the
    /// guard cut's grid) no more than the guard term: within the same bound.
    /// `2r' + 1/2` (or `2r' + 1` when 2r' > 1).
    pub fn bound_ulps(&self, encoding: &Encoding, d_rel: f64) -> f64 {
        match *encoding {
            Encoding::Fixed(_) if d_rel >= 1.0 => f64::INFINITY,
            Encoding::Fixed(_) => {
                (self.scale_ulps + self.reciprocal_ulps) / (1.0 - d_rel)
                    + self.product_ulps
                    + self.output_ulps
            }
            Encoding::Float(layout) => {
                let unit = (-(layout.frac_bits as f64)).exp2();
                let rel = (self.scale_ulps + self.reciprocal_ulps + self.product_ulps) * unit;
                if rel >= 1.0 {
                    return f64::INFINITY; // far outside the budget (overrides): no bound
                }
                let spread = 2.0 * rel / (1.0 - rel) / unit;
                spread + self.output_ulps * if spread <= 1.0 { 1.0 } else { 2.0 }
            }
        }
    }
}

//! Energy of the quantized unit (docs/math.md §5) and the coefficient that normalizes the unit as
//! built.
//!
//! ρ_q(n) = 2π Σ_k F_model(c_k, n)·w_k with w_k = ∫ t dt over the interval code k stands for
//! (input rounded to nearest). With h = 2^−W and N = 2^W the weights are k·h² inside,
//! h²/8 at k = 0 and h/2 − h²/8 at k = N; times 8N² they are the integers 8k, 1 and 4N − 1, so
//! the whole sum is formed exactly in 128-bit integers and rounded once.

use crate::datapath::model::Frozen;
use crate::datapath::{Datapath, Signal};
use crate::math::reference;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Codes per parallel chunk.
const CHUNK: u64 = 1 << 14;

/// A coefficient code with the reflectance it gives.
#[derive(Clone, Copy, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct LoadedCoef {
    /// Raw code in the datapath's coefficient format.
    pub raw: u64,
    /// Its value.
    pub value: f64,
    /// ρ_q(n) with this coefficient loaded.
    pub rho_q: f64,
}

/// The unit's coefficient beside the continuous one, for one n.
#[derive(Clone, Copy, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct UnitCoefficient {
    /// The exponent.
    pub n: f64,
    /// Exact continuous coef(n) (f64).
    pub coef_exact: f64,
    /// The largest code whose quantized unit keeps ρ_q ≤ 1 (the unit's coefficient).
    pub unit: LoadedCoef,
    /// coef(n) rounded toward zero into the coefficient format, as a naive design would load.
    pub continuous: LoadedCoef,
    /// Full passes over all codes the search took.
    pub passes: u32,
}

/// Integer weight of code k times 8N².
#[inline]
fn weight(k: u64, codes: u64) -> u128 {
    if k == 0 {
        1
    } else if k == codes {
        4 * codes as u128 - 1
    } else {
        8 * k as u128
    }
}

/// The unit at one exponent over every code k ∈ [0, 2^W], in chunks evaluated up to the
/// coefficient once ([`crate::datapath::model::Frozen`]), so each coefficient tried costs only the
/// steps that read it.
struct Row<'a> {
    dp: &'a Datapath,
    chunks: Vec<(u64, Frozen)>,
}

impl<'a> Row<'a> {
    fn new(dp: &'a Datapath, n: u64) -> Row<'a> {
        let codes = 1u64 << dp.config.bits;
        let chunks = (0..codes / CHUNK + 1)
            .into_par_iter()
            .map(|chunk| {
                let start = chunk * CHUNK;
                let end = (start + CHUNK).min(codes + 1);
                (start, dp.fast.freeze(start, end, n, &[Signal::F]))
            })
            .collect();
        Row { dp, chunks }
    }

    /// Σ value(k)·weight(k), exact, where value(k) is the model's output at c = k with
    /// `coef` loaded, or its f when `coef` is `None`.
    fn weighted_sum(&self, coef: Option<u64>) -> u128 {
        let codes = 1u64 << self.dp.config.bits;
        self.chunks
            .par_iter()
            .map(|(_, frozen)| {
                let mut sum = 0u128;
                frozen.batches(coef.unwrap_or(0), |first, batch| {
                    let weights = (first..).map(|k| weight(k, codes));
                    sum += match coef {
                        Some(_) => batch
                            .outputs()
                            .zip(weights)
                            .map(|(v, w)| v * w)
                            .sum::<u128>(),
                        None => batch
                            .column(Signal::F)
                            .zip(weights)
                            .map(|(v, w)| v * w)
                            .sum::<u128>(),
                    };
                });
                sum
            })
            .sum()
    }

    /// Σ decoded output(k)·weight(k) for a float output, in f64: each term is exact (a float
    /// times a small integer), the chunks' sums are added in a fixed order so the result
    /// does not depend on the thread count.
    fn weighted_sum_decoded(&self, coef: u64) -> f64 {
        let codes = 1u64 << self.dp.config.bits;
        let sums: Vec<f64> = self
            .chunks
            .par_iter()
            .map(|(_, frozen)| {
                let mut sum = -0.0;
                frozen.batches(coef, |first, batch| {
                    // One running sum in code order: the same additions as one sum over the
                    // chunk.
                    sum = batch
                        .outputs()
                        .zip(first..)
                        .map(|(v, k)| self.dp.encoding.decode(v) * weight(k, codes) as f64)
                        .fold(sum, |acc, term| acc + term);
                });
                sum
            })
            .collect();
        sums.iter().sum()
    }

    /// ρ_q(n) with coefficient code `coef` loaded, summed over the decoded outputs.
    fn rho_q(&self, coef: u64) -> f64 {
        let dp = self.dp;
        if dp.float.is_some() {
            let w = dp.config.bits as f64;
            return 2.0 * PI * self.weighted_sum_decoded(coef) * (-(2.0 * w + 3.0)).exp2();
        }
        to_reflectance(dp, self.weighted_sum(Some(coef)), dp.out.frac_bits)
    }

    /// ρ of the unnormalized model (f before the coefficient), used to start the search.
    fn rho_of_f(&self) -> f64 {
        to_reflectance(self.dp, self.weighted_sum(None), self.dp.f.frac_bits)
    }
}

/// 2π · sum / (8N²), for a sum of raw values with `frac` fraction bits.
fn to_reflectance(dp: &Datapath, sum: u128, frac: u32) -> f64 {
    let w = dp.config.bits as f64;
    2.0 * PI * (sum as f64) * (-(2.0 * w + 3.0 + frac as f64)).exp2()
}

/// ρ_q(n) for the unit with coefficient code `coef` loaded (`n` as a raw code), summed over
/// the decoded outputs.
pub fn rho_q(dp: &Datapath, n: u64, coef: u64) -> f64 {
    Row::new(dp, n).rho_q(coef)
}

/// Largest acceptable reflectance: 1 less a margin for the one f64 rounding of the exact sum.
const RHO_LIMIT: f64 = 1.0 - 1e-14;

/// The unit's coefficient for exponent code `n`: the largest code with ρ_q ≤ 1, found by
/// bracketing around 1/ρ(f) and bisecting (ρ_q is non-decreasing in the coefficient).
pub fn unit_coefficient(dp: &Datapath, n: u64) -> UnitCoefficient {
    let n_value = dp.n.value(n as u128);
    let coef_exact = reference::coef_exact(dp.config.form, n_value);
    let max_raw = dp.coef.max_raw() as u64;
    let scale = (dp.coef.frac_bits as f64).exp2();
    let to_code = |v: f64| ((v * scale).floor().max(0.0) as u64).min(max_raw);
    let row = Row::new(dp, n);
    let mut passes = 1;
    // A float output's path has no f to sum: it starts from the continuous coefficient.
    let start = if dp.float.is_some() {
        passes = 0;
        to_code(coef_exact)
    } else {
        to_code(1.0 / row.rho_of_f())
    };

    let mut rho_at = |raw: u64| {
        passes += 1;
        row.rho_q(raw)
    };
    // Bracket [lo, hi): ρ(lo) ≤ limit < ρ(hi), hi may be max_raw + 1 (never evaluated).
    let (mut lo, mut hi);
    let r0 = rho_at(start);
    let mut lo_rho;
    if r0 <= RHO_LIMIT {
        lo = start;
        lo_rho = r0;
        let mut step = 1u64;
        loop {
            let probe = lo.saturating_add(step).min(max_raw + 1);
            if probe > max_raw {
                hi = max_raw + 1;
                break;
            }
            let r = rho_at(probe);
            if r > RHO_LIMIT {
                hi = probe;
                break;
            }
            lo = probe;
            lo_rho = r;
            step *= 2;
        }
    } else {
        hi = start;
        let mut step = 1u64;
        loop {
            let probe = hi.saturating_sub(step);
            let r = rho_at(probe);
            if r <= RHO_LIMIT {
                lo = probe;
                lo_rho = r;
                break;
            }
            hi = probe;
            if probe == 0 {
                lo = 0;
                lo_rho = 0.0;
                break;
            }
            step *= 2;
        }
    }
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        let r = rho_at(mid);
        if r <= RHO_LIMIT {
            lo = mid;
            lo_rho = r;
        } else {
            hi = mid;
        }
    }
    let continuous_raw = to_code(coef_exact);
    let continuous = LoadedCoef {
        raw: continuous_raw,
        value: continuous_raw as f64 / scale,
        rho_q: row.rho_q(continuous_raw),
    };
    UnitCoefficient {
        n: n_value,
        coef_exact,
        unit: LoadedCoef {
            raw: lo,
            value: lo as f64 / scale,
            rho_q: lo_rho,
        },
        continuous,
        passes,
    }
}

/// The coefficient code for `value`, rounded toward zero and clamped to the format.
pub fn coef_code(dp: &Datapath, value: f64) -> u64 {
    let scale = (dp.coef.frac_bits as f64).exp2();
    ((value * scale).floor().max(0.0) as u64).min(dp.coef.max_raw() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;
    use crate::math::reference::Form;

    #[test]
    fn weights_sum_to_one_half() {
        // Σ w_k = ∫₀¹ t dt = 1/2, i.e. Σ weight = 4N².
        for w in [6u32, 10] {
            let codes = 1u64 << w;
            let total: u128 = (0..=codes).map(|k| weight(k, codes)).sum();
            assert_eq!(total, 4 * (codes as u128) * (codes as u128));
        }
    }

    #[test]
    fn unit_coefficient_is_the_largest_that_conserves_energy() {
        let dp = Datapath::new(&Config::new(8, Form::Integral).unwrap()).unwrap();
        for n in [1u64, 50, 1023] {
            let uc = unit_coefficient(&dp, n);
            assert!(uc.unit.rho_q <= 1.0);
            assert!(rho_q(&dp, n, uc.unit.raw + 1) > 1.0 - 1e-14);
        }
    }
}

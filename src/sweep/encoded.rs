//! The unit's error measured in its own output encoding ([`crate::output::Encoding`]): fixed
//! point against 2^−W, a float against one ulp of the exact value's binade, each with its own
//! faithful test. The baselines are fixed point and keep [`contract::ErrorStats`], which reads
//! every output as fixed point.

use crate::datapath::Datapath;
use crate::model::Trace;
use crate::verify::contract::{self, Evaluator, Input};
use rayon::prelude::*;

/// The worst input of a [`UnitStats`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitWorst {
    /// The input.
    pub input: Input,
    /// The unit's output as a value.
    pub model: f64,
    /// The exact output.
    pub exact: f64,
    /// The error in units of the faithful bound.
    pub units: f64,
}

/// The unit's error statistics over a set of inputs, in units of the faithful bound
/// ([`crate::output::Encoding::error_units`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitStats {
    /// Inputs seen.
    pub inputs: u64,
    /// Inputs whose output is not faithful ([`crate::output::Encoding::faithful`]).
    pub failures: u64,
    /// Outputs clamped at the maximum.
    pub saturated: u64,
    /// Largest error in units of the bound.
    pub max_units: f64,
    /// Sum of squared errors in units² (for the RMS).
    pub sum_sq_units: f64,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Sum of squared absolute errors.
    pub sum_sq_abs: f64,
    /// Where the largest error (in units) occurred.
    pub worst: Option<UnitWorst>,
}

impl UnitStats {
    fn add(&mut self, dp: &Datapath, input: Input, trace: &Trace) {
        let exact = contract::exact_output(dp, input);
        let model = dp.encoding.decode(trace.out);
        // An illegal code decodes to NaN: count it as the worst possible error.
        let units = match dp.encoding.error_units(trace.out, exact) {
            u if u.is_nan() => f64::INFINITY,
            u => u,
        };
        let abs = match (model - exact).abs() {
            a if a.is_nan() => f64::INFINITY,
            a => a,
        };
        self.inputs += 1;
        self.sum_sq_units += units * units;
        self.sum_sq_abs += abs * abs;
        self.max_abs = self.max_abs.max(abs);
        if !dp.encoding.faithful(units) {
            self.failures += 1;
        }
        if trace.saturated {
            self.saturated += 1;
        }
        if units > self.max_units || self.worst.is_none() {
            self.max_units = units;
            self.worst = Some(UnitWorst {
                input,
                model,
                exact,
                units,
            });
        }
    }

    /// Combines the statistics of two disjoint sets of inputs.
    pub fn merge(mut self, other: UnitStats) -> UnitStats {
        self.inputs += other.inputs;
        self.failures += other.failures;
        self.saturated += other.saturated;
        self.sum_sq_units += other.sum_sq_units;
        self.sum_sq_abs += other.sum_sq_abs;
        self.max_abs = self.max_abs.max(other.max_abs);
        if other.max_units > self.max_units || self.worst.is_none() {
            self.max_units = other.max_units;
            self.worst = other.worst;
        }
        self
    }

    /// Root-mean-square error in units of the bound.
    pub fn rms_units(&self) -> f64 {
        rms(self.sum_sq_units, self.inputs)
    }

    /// Root-mean-square absolute error.
    pub fn rms_abs(&self) -> f64 {
        rms(self.sum_sq_abs, self.inputs)
    }
}

fn rms(sum_sq: f64, count: u64) -> f64 {
    if count == 0 {
        0.0
    } else {
        (sum_sq / count as f64).sqrt()
    }
}

/// Checks the model at every c code for one n and coefficient (the batch evaluation path, in
/// parallel like [`contract::check_codes`]).
pub fn check_codes(dp: &Datapath, n: u64, coef: u64) -> UnitStats {
    let codes = 1u64 << dp.config.bits;
    let chunk = 1u64 << 12;
    (0..=codes / chunk)
        .into_par_iter()
        .map(|i| {
            let mut stats = UnitStats::default();
            let (lo, hi) = (i * chunk, ((i + 1) * chunk).min(codes + 1));
            contract::Model.codes(dp, lo, hi, n, coef, &mut |input, trace| {
                stats.add(dp, input, trace)
            });
            stats
        })
        .reduce(UnitStats::default, UnitStats::merge)
}

/// Checks the model on a list of inputs.
pub fn check_inputs(dp: &Datapath, inputs: &[Input]) -> UnitStats {
    inputs
        .par_chunks(1 << 12)
        .map(|chunk| {
            let mut stats = UnitStats::default();
            for &input in chunk {
                stats.add(dp, input, &contract::model_eval(dp, input));
            }
            stats
        })
        .reduce(UnitStats::default, UnitStats::merge)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;
    use crate::math::reference::Form;

    #[test]
    fn fixed_point_units_are_the_contracts_ulps() {
        // On the fixed-point unit the encoding's units are output ulps: the same statistics
        // as the contract's, so default sweep rows keep their meaning.
        let dp = Datapath::new(&Config::new(7, Form::Integral).unwrap()).unwrap();
        let coef = crate::verify::energy::unit_coefficient(&dp, 5).unit.raw;
        let ours = check_codes(&dp, 5, coef);
        let theirs = contract::check_codes(&dp, 5, coef, &contract::Model);
        assert_eq!(ours.inputs, theirs.inputs);
        assert_eq!(ours.failures, theirs.failures);
        assert_eq!(ours.max_units, theirs.max_ulps);
        assert!((ours.rms_units() - theirs.rms_ulps()).abs() <= 1e-12);
        assert_eq!(
            ours.max_abs,
            theirs.max_ulps * (-(dp.out.frac_bits as f64)).exp2()
        );
    }
}

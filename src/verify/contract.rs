//! The accuracy contract (docs/math.md §4) and the energy requirement (docs/math.md §5), checked against any
//! evaluator — the model itself, or a corrupted one in the tests that prove the check can fail.

use crate::datapath::Datapath;
use crate::datapath::{evaluate, model::Trace};
use crate::math::reference;
use crate::verify::energy::{self, UnitCoefficient};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// One input to the unit, as raw codes.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, PartialOrd, Ord,
)]
pub struct Input {
    /// c in UQ1.W.
    pub c: u64,
    /// n in the datapath's n format.
    pub n: u64,
    /// The coefficient in its format.
    pub coef: u64,
}

/// The exact output F* = coef·f(c, n) for the quantized inputs, in f64.
pub fn exact_output(dp: &Datapath, input: Input) -> f64 {
    ExactRow::new(dp, input.n, input.coef).at(input.c)
}

/// |model − exact| in units of the output format's faithful bound for one input: ulps of
/// 2^−W in fixed point, ulps of the exact value's binade for a float
/// ([`crate::datapath::output::Encoding::unit`]).
pub fn error_ulps(dp: &Datapath, input: Input, trace: &Trace) -> f64 {
    dp.encoding
        .error_units(trace.out(), exact_output(dp, input))
}

/// The worst input found.
#[derive(Clone, Copy, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct Worst {
    /// The input.
    pub input: Input,
    /// c as a value.
    pub c: f64,
    /// n as a value.
    pub n: f64,
    /// The model's output as a value.
    pub model: f64,
    /// The exact output.
    pub exact: f64,
    /// The error in ulps.
    pub error_ulps: f64,
}

/// Accumulated error statistics over a set of inputs.
#[derive(Clone, Copy, Debug, Default, Serialize, schemars::JsonSchema, PartialEq)]
pub struct ErrorStats {
    /// Inputs seen.
    pub inputs: u64,
    /// Inputs whose error exceeds 1 ulp.
    pub failures: u64,
    /// Outputs clamped at the maximum.
    pub saturated: u64,
    /// Largest error in ulps.
    pub max_ulps: f64,
    /// Sum of squared errors in ulps² (for the RMS).
    pub sum_sq_ulps: f64,
    /// Largest absolute error |out − exact| of the decoded output.
    pub max_abs: f64,
    /// Sum of squared absolute errors (for the RMS).
    pub sum_sq_abs: f64,
    /// Where the largest error occurred.
    pub worst: Option<Worst>,
}

impl ErrorStats {
    fn add(&mut self, dp: &Datapath, input: Input, trace: &Trace) {
        self.add_output(
            dp,
            input,
            exact_output(dp, input),
            trace.out(),
            trace.saturated,
        );
    }

    /// Counts one output `out` (`saturated` when clamped) against its exact value.
    #[inline]
    fn add_output(&mut self, dp: &Datapath, input: Input, exact: f64, out: u128, saturated: bool) {
        // An illegal float code decodes to NaN: the worst possible error.
        let nan_worst = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
        let decoded = dp.encoding.decode(out);
        let err = nan_worst(dp.encoding.decoded_error_units(decoded, exact));
        let abs = nan_worst((decoded - exact).abs());
        self.inputs += 1;
        self.sum_sq_ulps += err * err;
        self.sum_sq_abs += abs * abs;
        self.max_abs = self.max_abs.max(abs);
        if !dp.encoding.faithful(err) {
            self.failures += 1;
        }
        if saturated {
            self.saturated += 1;
        }
        if err > self.max_ulps || self.worst.is_none() {
            self.max_ulps = err;
            self.worst = Some(Worst {
                input,
                c: dp.c.value(input.c as u128),
                n: dp.n.value(input.n as u128),
                model: decoded,
                exact,
                error_ulps: err,
            });
        }
    }

    /// Combines the statistics of two disjoint sets of inputs.
    pub fn merge(mut self, other: ErrorStats) -> ErrorStats {
        self.inputs += other.inputs;
        self.failures += other.failures;
        self.saturated += other.saturated;
        self.sum_sq_ulps += other.sum_sq_ulps;
        self.sum_sq_abs += other.sum_sq_abs;
        self.max_abs = self.max_abs.max(other.max_abs);
        if other.max_ulps > self.max_ulps || self.worst.is_none() {
            self.max_ulps = other.max_ulps;
            self.worst = other.worst;
        }
        self
    }

    /// Root-mean-square error in ulps.
    pub fn rms_ulps(&self) -> f64 {
        rms(self.sum_sq_ulps, self.inputs)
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

/// ρ_q over the n range with the unit's coefficient and with the continuous one.
#[derive(Clone, Copy, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct EnergySummary {
    /// Smallest ρ_q with the unit's coefficient, and its n.
    pub unit_rho_min: (f64, f64),
    /// Largest ρ_q with the unit's coefficient, and its n.
    pub unit_rho_max: (f64, f64),
    /// Largest ρ_q with coef(n) rounded toward zero, and its n.
    pub continuous_rho_max: (f64, f64),
    /// Exponents where coef(n) rounded toward zero gains energy (ρ_q > 1).
    pub continuous_gains: u64,
    /// Whether ρ_q ≤ 1 for every n (unit's coefficient).
    pub conserves: bool,
}

/// The result of a contract check.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct CheckReport {
    /// `exhaustive` or `random`.
    pub mode: String,
    /// Accuracy statistics.
    pub errors: ErrorStats,
    /// RMS error in ulps.
    pub rms_ulps: f64,
    /// Energy summary (exhaustive mode).
    pub energy: Option<EnergySummary>,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Model evaluations (with the exact comparison) per second: in exhaustive mode over the
    /// whole run including the coefficient search; in random mode over the evaluation time,
    /// input generation excluded.
    pub evaluations_per_second: f64,
    /// Model evaluations in all.
    pub evaluations: u64,
    /// The error bound the datapath guarantees, in ulps ([`Datapath::error_bound_ulps`]).
    pub bound_ulps: f64,
    /// Whether every input was faithful and within `bound_ulps` (and, when measured, energy
    /// was conserved).
    pub passed: bool,
}

/// Something that evaluates the unit: any `Fn(&Datapath, Input) -> Trace`, or [`Model`],
/// which evaluates a whole range of codes column by column.
pub trait Evaluator: Sync {
    /// The trace of one input.
    fn trace(&self, dp: &Datapath, input: Input) -> Trace;
    /// Calls `each(c, output, saturated)` for every c in [lo, hi), for one n and coefficient.
    fn outputs(
        &self,
        dp: &Datapath,
        lo: u64,
        hi: u64,
        n: u64,
        coef: u64,
        each: &mut dyn FnMut(u64, u128, bool),
    ) {
        for c in lo..hi {
            let t = self.trace(dp, Input { c, n, coef });
            each(c, t.out(), t.saturated);
        }
    }
}

impl<F: Fn(&Datapath, Input) -> Trace + Sync> Evaluator for F {
    fn trace(&self, dp: &Datapath, input: Input) -> Trace {
        self(dp, input)
    }
}

/// The bit-accurate model as an [`Evaluator`], batch-evaluating ranges of codes.
pub struct Model;

impl Evaluator for Model {
    fn trace(&self, dp: &Datapath, input: Input) -> Trace {
        evaluate(dp, input.c, input.n, input.coef)
    }
    fn outputs(
        &self,
        dp: &Datapath,
        lo: u64,
        hi: u64,
        n: u64,
        coef: u64,
        each: &mut dyn FnMut(u64, u128, bool),
    ) {
        dp.fast.batches(lo, hi, n, coef, |start, batch| {
            for i in 0..batch.len() {
                each(start + i as u64, batch.output(i), batch.saturated(i));
            }
        });
    }
}

/// The exact outputs F* = coef·f(c, n) of one n and coefficient, c by c: the scales and the
/// n-dependent terms taken once.
struct ExactRow {
    form: crate::math::reference::Form,
    c_scale: f64,
    n: f64,
    coef: f64,
}

impl ExactRow {
    fn new(dp: &Datapath, n: u64, coef: u64) -> ExactRow {
        ExactRow {
            form: dp.config.form,
            c_scale: dp.c.value(1),
            n: dp.n.value(n as u128),
            coef: dp.coef.value(coef as u128),
        }
    }

    #[inline(always)]
    fn at(&self, c: u64) -> f64 {
        self.coef * reference::lobe(self.form, c as f64 * self.c_scale, self.n)
    }
}

/// Checks every c code against exact math for one n and coefficient, with `eval` as the unit.
pub fn check_codes(dp: &Datapath, n: u64, coef: u64, eval: &impl Evaluator) -> ErrorStats {
    let codes = 1u64 << dp.config.bits;
    let chunk = 1u64 << 12;
    let exact = ExactRow::new(dp, n, coef);
    (0..=codes / chunk)
        .into_par_iter()
        .map(|i| {
            let mut stats = ErrorStats::default();
            let (lo, hi) = (i * chunk, ((i + 1) * chunk).min(codes + 1));
            eval.outputs(dp, lo, hi, n, coef, &mut |c, out, saturated| {
                let input = Input { c, n, coef };
                stats.add_output(dp, input, exact.at(c), out, saturated)
            });
            stats
        })
        .reduce(ErrorStats::default, ErrorStats::merge)
}

/// The model as an evaluator.
pub fn model_eval(dp: &Datapath, input: Input) -> Trace {
    evaluate(dp, input.c, input.n, input.coef)
}

/// Every c code × every integer n in the range, each n with the unit's coefficient loaded;
/// also checks ρ_q ≤ 1 for every n.
pub fn check_exhaustive(dp: &Datapath, eval: &impl Evaluator) -> CheckReport {
    let start = Instant::now();
    let codes = (1u64 << dp.config.bits) + 1;
    // Every n at once (each n's coefficient search and check in turn), merged in n order.
    let rows: Vec<(UnitCoefficient, ErrorStats)> = (dp.config.n_min..=dp.config.n_max)
        .into_par_iter()
        .map(|n_int| {
            let n = (n_int as u64) << dp.config.n_frac;
            let uc = energy::unit_coefficient(dp, n);
            let stats = check_codes(dp, n, uc.unit.raw, eval);
            (uc, stats)
        })
        .collect();
    let mut errors = ErrorStats::default();
    let mut coefs: Vec<UnitCoefficient> = Vec::with_capacity(rows.len());
    let mut evaluations = 0u64;
    for (uc, stats) in rows {
        evaluations += codes * (uc.passes as u64 + 1) + codes;
        errors = errors.merge(stats);
        coefs.push(uc);
    }
    let energy = summarize_energy(&coefs);
    let seconds = start.elapsed().as_secs_f64();
    finish(
        dp,
        "exhaustive",
        errors,
        Some(energy),
        evaluations,
        start,
        seconds,
    )
}

/// ρ_q extremes over a list of unit coefficients.
pub fn summarize_energy(coefs: &[UnitCoefficient]) -> EnergySummary {
    let pick = |f: &dyn Fn(&UnitCoefficient) -> f64, max: bool| {
        coefs
            .iter()
            .map(|u| (f(u), u.n))
            .reduce(|a, b| if (b.0 > a.0) == max { b } else { a })
            .unwrap_or((0.0, 0.0))
    };
    let unit_rho_max = pick(&|u| u.unit.rho_q, true);
    EnergySummary {
        unit_rho_min: pick(&|u| u.unit.rho_q, false),
        unit_rho_max,
        continuous_rho_max: pick(&|u| u.continuous.rho_q, true),
        continuous_gains: coefs.iter().filter(|u| u.continuous.rho_q > 1.0).count() as u64,
        conserves: unit_rho_max.0 <= 1.0,
    }
}

/// Builds the report; `eval_seconds` is the time spent evaluating and comparing (input
/// generation excluded), which the rate is computed from.
fn finish(
    dp: &Datapath,
    mode: &str,
    errors: ErrorStats,
    energy: Option<EnergySummary>,
    evaluations: u64,
    start: Instant,
    eval_seconds: f64,
) -> CheckReport {
    let seconds = start.elapsed().as_secs_f64();
    let bound_ulps = dp.error_bound_ulps();
    let passed =
        errors.failures == 0 && errors.max_ulps <= bound_ulps && energy.is_none_or(|e| e.conserves);
    CheckReport {
        mode: mode.into(),
        rms_ulps: errors.rms_ulps(),
        errors,
        energy,
        seconds,
        evaluations_per_second: evaluations as f64 / eval_seconds.max(1e-9),
        evaluations,
        bound_ulps,
        passed,
    }
}

/// The code at or just below value `v` in a format with `frac` fraction bits.
fn code_below(v: f64, frac: u32) -> u64 {
    (v * (frac as f64).exp2()).floor().max(0.0) as u64
}

/// The hard cases of docs/math.md §6 as raw inputs, each with the continuous coefficient rounded
/// toward zero, and with the largest coefficient the format holds (the saturation corner).
pub fn hard_cases(dp: &Datapath) -> Vec<Input> {
    let w = dp.config.bits;
    let one = 1u64 << w;
    let nf = dp.config.n_frac;
    let n_lo = (dp.config.n_min as u64) << nf;
    let n_hi = (dp.config.n_max as u64) << nf;
    let mut ns = vec![n_lo, n_hi, n_hi.saturating_sub(1).max(n_lo)];
    ns.push((2u64 << nf).clamp(n_lo, n_hi));
    // Just above 1.25, where the minimum of d moves from c = 0 to c = 1.
    ns.push((code_below(1.25, nf) + 1).clamp(n_lo, n_hi));
    ns.push((code_below(1.25, nf)).clamp(n_lo, n_hi));
    ns.push(((dp.config.n_max as u64 / 2) << nf).clamp(n_lo, n_hi));
    ns.sort_unstable();
    ns.dedup();

    let mut cs = vec![0, 1, 2, one - 1, one - 2, one];
    for k in 1..=16u64 {
        cs.push(one - k); // n·(1 − c²) for c near 1
    }
    let mut inputs = Vec::new();
    let max_coef = dp.coef.max_raw() as u64;
    for &n in &ns {
        let n_value = dp.n.value(n as u128);
        let coef = energy::coef_code(dp, reference::coef_exact(dp.config.form, n_value));
        let mut local = cs.clone();
        // d at its maximum: the vertex c* = 0.625/n.
        let vertex = code_below((0.625 / n_value).min(1.0), w);
        local.extend([vertex.saturating_sub(1), vertex, (vertex + 1).min(one)]);
        local.extend(table_boundary_codes(dp, n));
        local.sort_unstable();
        local.dedup();
        for &c in &local {
            inputs.push(Input { c, n, coef });
        }
        // Outputs at the saturation limit: the largest coefficient at the peak.
        for c in [one - 1, one] {
            inputs.push(Input {
                c,
                n,
                coef: max_coef,
            });
        }
    }
    inputs.sort_unstable();
    inputs.dedup();
    inputs
}

/// c codes on both sides of every point where m crosses a table-interval boundary, for one n.
/// d(c) is a quadratic in c, so each boundary value d = (1 + i/2^t)·2^e is solved for c.
pub fn table_boundary_codes(dp: &Datapath, n: u64) -> Vec<u64> {
    let w = dp.config.bits;
    let one = 1u64 << w;
    let n_value = dp.n.value(n as u128);
    let form = dp.config.form;
    let d_at = |c: f64| reference::denominator(form, c, n_value);
    let vertex = (0.625 / n_value).min(1.0);
    let mut codes = Vec::new();
    let entries = 1u64 << dp.table_bits;
    for e in 0..=dp.max_exponent {
        for i in 0..entries {
            let target = (1.0 + i as f64 / entries as f64) * (e as f64).exp2();
            // d is increasing on [0, vertex] and decreasing on [vertex, 1]: bisect each side.
            for (lo, hi, rising) in [(0.0, vertex, true), (vertex, 1.0, false)] {
                let (dl, dh) = if rising {
                    (d_at(lo), d_at(hi))
                } else {
                    (d_at(hi), d_at(lo))
                };
                if target < dl || target > dh {
                    continue;
                }
                let (mut a, mut b) = (lo, hi);
                for _ in 0..80 {
                    let mid = 0.5 * (a + b);
                    if (d_at(mid) < target) == rising {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                let code = code_below(a, w);
                codes.extend([code.saturating_sub(1), code, (code + 1).min(one)]);
            }
        }
    }
    codes
}

/// `count` random inputs: c uniform over its codes, n uniform over its range, and the
/// coefficient uniform over its whole format half of the time (the contract holds for any
/// coefficient loaded), coef(n) rounded toward zero otherwise.
pub fn random_inputs(dp: &Datapath, count: u64, seed: u64) -> Vec<Input> {
    random_stream(dp, count, seed).collect()
}

/// [`random_inputs`] one at a time, for outputs too large to hold in memory (the same
/// inputs in the same order).
pub fn random_stream(
    dp: &Datapath,
    count: u64,
    seed: u64,
) -> impl Iterator<Item = Input> + Send + '_ {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let one = 1u64 << dp.config.bits;
    let nf = dp.config.n_frac;
    let n_lo = (dp.config.n_min as u64) << nf;
    let n_hi = (dp.config.n_max as u64) << nf;
    let max_coef = dp.coef.max_raw() as u64;
    (0..count).map(move |_| {
        let c = rng.random_range(0..=one);
        let n = rng.random_range(n_lo..=n_hi);
        let coef = if rng.random::<bool>() {
            rng.random_range(0..=max_coef)
        } else {
            energy::coef_code(
                dp,
                reference::coef_exact(dp.config.form, dp.n.value(n as u128)),
            )
        };
        Input { c, n, coef }
    })
}

/// Checks a list of inputs.
pub fn check_inputs(
    dp: &Datapath,
    inputs: &[Input],
    eval: &(impl Fn(&Datapath, Input) -> Trace + Sync),
) -> ErrorStats {
    inputs
        .par_chunks(1 << 12)
        .map(|chunk| {
            let mut stats = ErrorStats::default();
            for &input in chunk {
                stats.add(dp, input, &eval(dp, input));
            }
            stats
        })
        .reduce(ErrorStats::default, ErrorStats::merge)
}

/// The hard cases and `count` random inputs (generated in bounded batches).
pub fn check_random(
    dp: &Datapath,
    count: u64,
    seed: u64,
    eval: &(impl Fn(&Datapath, Input) -> Trace + Sync),
) -> CheckReport {
    let start = Instant::now();
    let hard = hard_cases(dp);
    let mut eval_seconds = 0.0;
    let mut timed = |inputs: &[Input]| {
        let t = Instant::now();
        let stats = check_inputs(dp, inputs, eval);
        eval_seconds += t.elapsed().as_secs_f64();
        stats
    };
    let mut errors = timed(&hard);
    let mut evaluations = hard.len() as u64;
    let batch = 1u64 << 20;
    let mut done = 0;
    while done < count {
        let take = batch.min(count - done);
        let inputs = random_inputs(dp, take, seed.wrapping_add(done));
        errors = errors.merge(timed(&inputs));
        evaluations += take;
        done += take;
    }
    finish(dp, "random", errors, None, evaluations, start, eval_seconds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::{Config, Signal};
    use crate::math::reference::Form;

    fn dp(w: u32, form: Form) -> Datapath {
        Datapath::new(&Config::new(w, form).unwrap()).unwrap()
    }

    #[test]
    fn hard_cases_hold_at_every_width() {
        for form in [Form::Integral, Form::Printed] {
            for w in 6..=32 {
                let d = dp(w, form);
                let stats = check_inputs(&d, &hard_cases(&d), &model_eval);
                assert_eq!(stats.failures, 0, "{form:?} W={w}: {:?}", stats.worst);
            }
        }
    }

    #[test]
    fn check_fails_on_a_corrupted_unit() {
        let d = dp(10, Form::Integral);
        let corrupt = |dp: &Datapath, input: Input| {
            let mut t = model_eval(dp, input);
            if input.c == 700 {
                t[Signal::Out] += 2;
            }
            t
        };
        let stats = check_codes(&d, 5, energy::coef_code(&d, 3.0), &corrupt);
        assert_eq!(stats.failures, 1);
        assert_eq!(stats.worst.unwrap().input.c, 700);
    }
}

//! The accuracy side of the sweep: the error of the unit and of the baselines against exact
//! math at one width (exhaustive or sampled), ρ_q over the exponents, and the naive square's
//! lost bits.

use crate::datapath::Datapath;
use crate::datapath::model::Trace;
use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::math::reference;
use crate::sweep::baselines::{self, Baseline};
use crate::sweep::options::SweepOptions;
use crate::verify::contract::{
    self, ErrorStats, Input, Worst, check_codes, check_inputs, model_eval,
};
use crate::verify::energy;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Widest W for which ρ_q is computed at all (the unit's coefficient needs 2^W evaluations per
/// pass per n).
pub const ENERGY_MAX_BITS: u32 = 24;
/// The exponents at which the naive square's lost bits are tabulated.
pub const LOST_BITS_N: [u32; 12] = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1000, 1023];
/// Largest n of the ρ_q range (docs/math.md §5).
pub const RHO_N_MAX: u32 = 1000;

/// Accuracy of one design at one width.
#[derive(Clone, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct Accuracy {
    /// `exhaustive` or `sampled`.
    pub mode: String,
    /// Inputs checked.
    pub inputs: u64,
    /// Inputs whose output is not faithful (fixed point: error above 1 ulp).
    pub failures: u64,
    /// Outputs clamped at the maximum.
    pub saturated: u64,
    /// Largest error in units of the faithful bound (output ulps in fixed point; for the
    /// unit in a float format one ulp of the exact value's binade).
    pub max_ulps: f64,
    /// RMS error in the same units.
    pub rms_ulps: f64,
    /// Largest absolute error.
    pub max_abs: f64,
    /// RMS absolute error.
    pub rms_abs: f64,
    /// Largest relative error at the peak c = 1 over the exponents checked there.
    pub peak_rel: f64,
    /// The exponent of that largest peak error.
    pub peak_rel_n: f64,
    /// Worst input: (c, n, coefficient) values, model and exact outputs.
    pub worst: Option<WorstInput>,
}

/// The worst input, as values (JSON-friendly copy of [`Worst`]).
#[derive(Clone, Copy, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct WorstInput {
    /// c.
    pub c: f64,
    /// n.
    pub n: f64,
    /// The coefficient loaded.
    pub coef: f64,
    /// Raw c code.
    pub c_code: u64,
    /// The model's output.
    pub model: f64,
    /// The exact output.
    pub exact: f64,
    /// Its error in ulps.
    pub error_ulps: f64,
}

/// ρ_q over the exponents of the energy plan.
#[derive(Clone, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct EnergyRecord {
    /// Exponents evaluated.
    pub n_count: u64,
    /// True when the exponents are a sample of [1, 1000] rather than all of it.
    pub sampled: bool,
    /// Smallest and largest ρ_q with the unit's coefficient (value, n).
    pub unit_min: (f64, f64),
    /// Largest ρ_q with the unit's coefficient (value, n).
    pub unit_max: (f64, f64),
    /// Smallest ρ_q with the article's fit rounded toward zero (value, n).
    pub fit_min: (f64, f64),
    /// Largest ρ_q with the article's fit (value, n).
    pub fit_max: (f64, f64),
    /// Exponents where the fit gains energy (ρ_q > 1).
    pub fit_gains: u64,
    /// Largest ρ_q with the continuous coef(n) rounded toward zero (value, n).
    pub continuous_max: (f64, f64),
    /// Exponents where the continuous coefficient gains energy.
    pub continuous_gains: u64,
}

/// The naive square's lost bits at one exponent, beside the unit and the naive divide.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct LostBits {
    /// The exponent.
    pub n: u32,
    /// Largest unit error over c (ulps).
    pub unit_ulps: f64,
    /// Largest naive-divide error over c (ulps).
    pub divide_ulps: f64,
    /// Largest naive-square error over c (ulps).
    pub square_ulps: f64,
    /// log2 of the naive square's error (0 under one ulp): the bits it loses.
    pub square_lost_bits: f64,
    /// The same predicted by [`baselines::lost_bits_model`].
    pub model_lost_bits: f64,
}

/// Everything the accuracy side measured at one width.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct WidthAccuracy {
    /// W.
    pub bits: u32,
    /// The datapath's configuration hash.
    pub config_hash: String,
    /// The generated unit.
    pub unit: Accuracy,
    /// Baseline (a).
    pub naive_divide: Accuracy,
    /// Baseline (b).
    pub naive_square: Accuracy,
    /// Baseline (d), measured with its own stage-by-stage model.
    pub pipelined_divide: Accuracy,
    /// ρ_q (None above [`ENERGY_MAX_BITS`]).
    pub energy: Option<EnergyRecord>,
    /// Lost bits per exponent.
    pub lost_bits: Vec<LostBits>,
    /// Model evaluations per second on one core: unit, naive divide, naive square, pipelined
    /// divide.
    pub evals_per_second: [f64; 4],
    /// Seconds this width's accuracy took.
    pub seconds: f64,
}

/// What the accuracy side measured for one unit configuration other than the default at one
/// width (the default's is [`WidthAccuracy::unit`]; the baselines do not depend on it).
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct UnitAccuracy {
    /// W.
    pub bits: u32,
    /// The reciprocal method.
    pub reciprocal: Reciprocal,
    /// The output format.
    pub output: OutputFormat,
    /// The measured datapath's configuration hash.
    pub config_hash: String,
    /// The output encoding in words ([`Encoding::describe`]).
    pub encoding: String,
    /// The unit's accuracy, in units of its encoding's faithful bound.
    pub unit: Accuracy,
    /// ρ_q (None above [`ENERGY_MAX_BITS`]).
    pub energy: Option<EnergyRecord>,
    /// Model evaluations per second on one core.
    pub evals_per_second: f64,
    /// Seconds it took.
    pub seconds: f64,
}

/// The exponents at which ρ_q is computed at width `bits`, and whether that is a sample:
/// every n ∈ [1, min(1000, n_max)] up to the exhaustive limit; 24 log-spaced n (1, 2 and 1000
/// included) up to W = 20; six (1, 2, 10, 100, 500, 1000) up to [`ENERGY_MAX_BITS`]; none above.
pub fn energy_plan(bits: u32, exhaustive_max_bits: u32, n_max: u32) -> Option<(Vec<u32>, bool)> {
    let top = RHO_N_MAX.min(n_max);
    let mut ns: Vec<u32> = if bits <= exhaustive_max_bits {
        return Some(((1..=top).collect(), false));
    } else if bits <= 20 {
        (0..24)
            .map(|i| (1000f64.powf(i as f64 / 23.0)).round() as u32)
            .chain([2])
            .collect()
    } else if bits <= ENERGY_MAX_BITS {
        vec![1, 2, 10, 100, 500, 1000]
    } else {
        return None;
    };
    ns.retain(|&n| (1..=top).contains(&n));
    ns.sort_unstable();
    ns.dedup();
    Some((ns, true))
}

fn worst_input(dp: &Datapath, w: &Worst) -> WorstInput {
    WorstInput {
        c: w.c,
        n: w.n,
        coef: dp.coef.value(w.input.coef as u128),
        c_code: w.input.c,
        model: w.model,
        exact: w.exact,
        error_ulps: w.error_ulps,
    }
}

/// A baseline's accuracy (fixed point: its ulps are 2^−W).
fn to_accuracy(dp: &Datapath, mode: &str, s: &ErrorStats, peak: (f64, f64)) -> Accuracy {
    let ulp = (-(dp.out.frac_bits as f64)).exp2();
    accuracy(dp, mode, s, peak, (s.max_ulps * ulp, s.rms_ulps() * ulp))
}

/// The unit's accuracy in units of its own encoding's faithful bound, with the absolute error
/// of its decoded outputs.
fn unit_accuracy(dp: &Datapath, mode: &str, s: &ErrorStats, peak: (f64, f64)) -> Accuracy {
    accuracy(dp, mode, s, peak, (s.max_abs, s.rms_abs()))
}

/// The statistics as a row's accuracy, with the (max, RMS) absolute error given.
fn accuracy(
    dp: &Datapath,
    mode: &str,
    s: &ErrorStats,
    peak: (f64, f64),
    (max_abs, rms_abs): (f64, f64),
) -> Accuracy {
    Accuracy {
        mode: mode.into(),
        inputs: s.inputs,
        failures: s.failures,
        saturated: s.saturated,
        max_ulps: s.max_ulps,
        rms_ulps: s.rms_ulps(),
        max_abs,
        rms_abs,
        peak_rel: peak.0,
        peak_rel_n: peak.1,
        worst: s.worst.as_ref().map(|w| worst_input(dp, w)),
    }
}

/// Relative error at c = 1 for one exponent and coefficient; `decode` reads the evaluator's
/// output code (the unit's encoding, or the baselines' fixed point).
fn peak_rel(
    dp: &Datapath,
    n: u64,
    coef: u64,
    eval: &impl Fn(&Datapath, Input) -> Trace,
    decode: impl Fn(u128) -> f64,
) -> f64 {
    let input = Input {
        c: 1u64 << dp.config.bits,
        n,
        coef,
    };
    let exact = contract::exact_output(dp, input);
    let model = decode(eval(dp, input).out());
    if exact > 0.0 {
        (model - exact).abs() / exact
    } else {
        0.0
    }
}

/// Model evaluations per second on one core over a fixed set of inputs.
fn evals_per_second(
    dp: &Datapath,
    inputs: &[Input],
    eval: &impl Fn(&Datapath, Input) -> Trace,
) -> f64 {
    let start = Instant::now();
    let mut acc = 0u128;
    let mut count = 0u64;
    while count < 1 << 21 || start.elapsed() < Duration::from_millis(200) {
        for &input in inputs {
            acc ^= std::hint::black_box(eval(dp, std::hint::black_box(input))).out();
        }
        count += inputs.len() as u64;
    }
    std::hint::black_box(acc);
    count as f64 / start.elapsed().as_secs_f64()
}

/// Measures the accuracy side of one width (see the module documentation): the unit of `dp`
/// and the baselines at its formats.
pub fn measure_accuracy(dp: &Datapath, options: &SweepOptions) -> WidthAccuracy {
    measure(dp, options, true)
}

/// Measures one unit configuration alone, on the same inputs as [`measure_accuracy`] (the
/// baselines do not depend on the unit's reciprocal or output format).
pub fn measure_unit_accuracy(dp: &Datapath, options: &SweepOptions) -> UnitAccuracy {
    let m = measure(dp, options, false);
    UnitAccuracy {
        bits: m.bits,
        reciprocal: dp.config.reciprocal,
        output: dp.config.output,
        config_hash: m.config_hash,
        encoding: dp.encoding.describe(),
        unit: m.unit,
        energy: m.energy,
        evals_per_second: m.evals_per_second[0],
        seconds: m.seconds,
    }
}

/// The unit's accuracy (in its encoding's units) and, with `baselines`, the baselines' at the
/// same inputs; without, the baseline fields stay empty (see [`measure_unit_accuracy`]).
fn measure(dp: &Datapath, options: &SweepOptions, baselines: bool) -> WidthAccuracy {
    let start = Instant::now();
    let w = dp.config.bits;
    let divide = baselines::evaluator(dp, Baseline::NaiveDivide);
    let square = baselines::evaluator(dp, Baseline::NaiveSquare);
    let long = baselines::evaluator(dp, Baseline::PipelinedDivide);
    let exhaustive = w <= options.exhaustive_max_bits;
    let plan = energy_plan(w, options.exhaustive_max_bits, dp.config.n_max);
    let mut unit = ErrorStats::default();
    // The baselines: naive divide, naive square, pipelined divide.
    let mut stats = [ErrorStats::default(); 3];
    let mut peaks = [(0.0f64, 0.0f64); 4];
    let mut rho_unit = Vec::new();
    let mut rho_fit = Vec::new();
    let mut rho_cont = Vec::new();
    let mut lost = Vec::new();
    let lost_ns: Vec<u32> = LOST_BITS_N
        .iter()
        .copied()
        .filter(|&n| n <= dp.config.n_max)
        .collect();
    let record_peak = |peaks: &mut [(f64, f64); 4], n: u64, coef: u64| {
        let fixed = |raw: u128| dp.out.value(raw);
        let mut values = vec![peak_rel(dp, n, coef, &model_eval, |raw| {
            dp.encoding.decode(raw)
        })];
        if baselines {
            values.extend([
                peak_rel(dp, n, coef, &divide, fixed),
                peak_rel(dp, n, coef, &square, fixed),
                peak_rel(dp, n, coef, &long, fixed),
            ]);
        }
        for (p, v) in peaks.iter_mut().zip(values) {
            if v > p.0 {
                *p = (v, n as f64);
            }
        }
    };
    let energy_ns: Vec<u32> = plan.as_ref().map(|p| p.0.clone()).unwrap_or_default();
    let mut energy_at = |n: u32| -> u64 {
        let uc = energy::unit_coefficient(dp, n as u64);
        let fit = energy::coef_code(dp, reference::coef_fit(n as f64));
        rho_unit.push((uc.unit.rho_q, n as f64));
        rho_cont.push((uc.continuous.rho_q, n as f64));
        rho_fit.push((energy::rho_q(dp, n as u64, fit), n as f64));
        uc.unit.raw
    };
    if exhaustive {
        for n in dp.config.n_min..=dp.config.n_max {
            let coef = if energy_ns.binary_search(&n).is_ok() {
                energy_at(n)
            } else {
                energy::unit_coefficient(dp, n as u64).unit.raw
            };
            let mine = check_codes(dp, n as u64, coef, &contract::Model);
            let per: Vec<ErrorStats> = if baselines {
                vec![
                    check_codes(dp, n as u64, coef, &divide),
                    check_codes(dp, n as u64, coef, &square),
                    check_codes(dp, n as u64, coef, &long),
                ]
            } else {
                Vec::new()
            };
            record_peak(&mut peaks, n as u64, coef);
            if baselines && lost_ns.contains(&n) {
                lost.push(lost_bits_row(dp, n, coef, mine.max_ulps, &per));
            }
            unit = unit.merge(mine);
            for (s, p) in stats.iter_mut().zip(per) {
                *s = s.merge(p);
            }
        }
    } else {
        let mut inputs = contract::hard_cases(dp);
        inputs.extend(contract::random_inputs(
            dp,
            options.random_inputs,
            options.seed,
        ));
        for chunk in inputs.chunks(1 << 20) {
            unit = unit.merge(check_inputs(dp, chunk, &model_eval));
            if baselines {
                stats[0] = stats[0].merge(check_inputs(dp, chunk, &divide));
                stats[1] = stats[1].merge(check_inputs(dp, chunk, &square));
                stats[2] = stats[2].merge(check_inputs(dp, chunk, &long));
            }
        }
        for &n in &energy_ns {
            let coef = energy_at(n);
            record_peak(&mut peaks, n as u64, coef);
        }
        // Lost bits: the 4096 codes below c = 1 (where they are lost) and 65536 random codes.
        let one = 1u64 << w;
        for &n in &lost_ns {
            let coef = energy::coef_code(dp, reference::coef_exact(dp.config.form, n as f64));
            if energy_ns.is_empty() {
                record_peak(&mut peaks, n as u64, coef);
            }
            if !baselines {
                continue;
            }
            let mut codes: Vec<Input> = (0..4096u64.min(one))
                .map(|k| Input {
                    c: one - k,
                    n: n as u64,
                    coef,
                })
                .collect();
            codes.extend(
                contract::random_inputs(dp, 65_536, options.seed ^ n as u64)
                    .into_iter()
                    .map(|i| Input {
                        c: i.c,
                        n: n as u64,
                        coef,
                    }),
            );
            let per = [
                check_inputs(dp, &codes, &divide),
                check_inputs(dp, &codes, &square),
                check_inputs(dp, &codes, &long),
            ];
            let mine = check_inputs(dp, &codes, &model_eval);
            lost.push(lost_bits_row(dp, n, coef, mine.max_ulps, &per));
        }
    }
    let mode = if exhaustive { "exhaustive" } else { "sampled" };
    let energy = plan
        .map(|(ns, sampled)| summarize_energy(ns.len(), sampled, &rho_unit, &rho_fit, &rho_cont));
    let bench_inputs = contract::random_inputs(dp, 4096, options.seed.wrapping_add(7));
    let baseline = |i: usize| {
        if baselines {
            to_accuracy(dp, mode, &stats[i], peaks[i + 1])
        } else {
            Accuracy::default()
        }
    };
    WidthAccuracy {
        bits: w,
        config_hash: dp.hash.clone(),
        unit: unit_accuracy(dp, mode, &unit, peaks[0]),
        naive_divide: baseline(0),
        naive_square: baseline(1),
        pipelined_divide: baseline(2),
        energy,
        lost_bits: lost,
        evals_per_second: if baselines {
            [
                evals_per_second(dp, &bench_inputs, &model_eval),
                evals_per_second(dp, &bench_inputs, &divide),
                evals_per_second(dp, &bench_inputs, &square),
                evals_per_second(dp, &bench_inputs, &long),
            ]
        } else {
            [
                evals_per_second(dp, &bench_inputs, &model_eval),
                0.0,
                0.0,
                0.0,
            ]
        },
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// The lost-bits row at exponent n: the unit's largest error (its encoding's units) and the
/// baselines' (`per`: naive divide, naive square, pipelined divide).
fn lost_bits_row(
    dp: &Datapath,
    n: u32,
    coef: u64,
    unit_units: f64,
    per: &[ErrorStats],
) -> LostBits {
    let (_, model_lost_bits) =
        baselines::lost_bits_model(dp, n as f64, dp.coef.value(coef as u128));
    LostBits {
        n,
        unit_ulps: unit_units,
        divide_ulps: per[0].max_ulps,
        square_ulps: per[1].max_ulps,
        square_lost_bits: per[1].max_ulps.max(1.0).log2(),
        model_lost_bits,
    }
}

fn summarize_energy(
    count: usize,
    sampled: bool,
    unit: &[(f64, f64)],
    fit: &[(f64, f64)],
    cont: &[(f64, f64)],
) -> EnergyRecord {
    let min = |v: &[(f64, f64)]| {
        v.iter()
            .copied()
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
    };
    let max = |v: &[(f64, f64)]| {
        v.iter().copied().fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
    };
    EnergyRecord {
        n_count: count as u64,
        sampled,
        unit_min: min(unit),
        unit_max: max(unit),
        fit_min: min(fit),
        fit_max: max(fit),
        fit_gains: fit.iter().filter(|r| r.0 > 1.0).count() as u64,
        continuous_max: max(cont),
        continuous_gains: cont.iter().filter(|r| r.0 > 1.0).count() as u64,
    }
}

//! The bit-width sweep: for every width, how accurate the unit is and what that accuracy costs
//! in area and in time, beside the naive designs of [`crate::sweep::baselines`].
//!
//! # What is measured
//! * Accuracy (unit, naive divide, naive square) against exact math, [`crate::verify::contract`]'s
//!   statistics: exhaustive over every c code × every integer n up to
//!   [`SweepOptions::exhaustive_max_bits`] (each n with the unit's coefficient,
//!   [`energy::unit_coefficient`]); above, the hard cases of docs/math.md §6 plus
//!   [`SweepOptions::random_inputs`] random inputs. The baselines see exactly the same inputs.
//!   The unit is measured in every (reciprocal, output) pair of [`SweepOptions::units`], its
//!   error in units of its own encoding's faithful bound ([`encoded`]); the baselines are
//!   fixed point and measured once per width. A pair the datapath refuses gives a "not built"
//!   row; [`best`] picks the cheapest faithful pair per width and target.
//! * ρ_q over n ∈ [1, 1000] with the unit's coefficient and with the article's fit
//!   ([`reference::coef_fit`] rounded toward zero). The unit's coefficient costs 2^W model
//!   evaluations per bisection pass per n, so above the exhaustive limit n is sampled (see
//!   [`energy_plan`]) and above [`ENERGY_MAX_BITS`] ρ_q is not computed; the JSON says which.
//! * Cost: latency, Yosys cells, nextpnr Fmax on the HX8K, ns per result and latency in ns,
//!   Verilator build time and vectors/s ([`crate::eda::synth`]), model evaluations per second.
//!
//! # Resuming
//! Every result is cached under `OUT/cache/` in a file whose name carries a SHA-256 key of
//! everything it depends on (the datapath hash, the design's Verilog, the flow and the sweep
//! options). A rerun loads what matches and recomputes only what changed.

pub mod baseline_sim;
pub mod baselines;
pub mod best;
pub mod plots;
pub mod row;

use crate::datapath::model::Trace;
use crate::datapath::output::{OutputFormat, Reciprocal};
use crate::datapath::{Config, Datapath, Overrides};
use crate::eda::synth::{self, Design, Flow, SimReport, SynthOptions, SynthReport, Yosys};
use crate::eda::target::Target;
use crate::eda::tools;
use crate::error::InputError;
use crate::fsutil::write_atomic;
use crate::math::reference::{self, Form};
use crate::sweep::baselines::Baseline;
use crate::sweep::row::{DESIGNS, Row};
use crate::verify::contract::{
    self, ErrorStats, Input, Worst, check_codes, check_inputs, model_eval,
};
use crate::verify::energy;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Format name written in `sweep.json`; part of every cache key.
pub const SCHEMA: &str = "schlick-rtl sweep v2";
/// Widest W for which ρ_q is computed at all (the unit's coefficient needs 2^W evaluations per
/// pass per n).
pub const ENERGY_MAX_BITS: u32 = 24;
/// The exponents at which the naive square's lost bits are tabulated.
pub const LOST_BITS_N: [u32; 12] = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1000, 1023];
/// Largest n of the ρ_q range (docs/math.md §5).
pub const RHO_N_MAX: u32 = 1000;

/// What to sweep and how.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Widths to sweep.
    pub bits: Vec<u32>,
    /// The lobe's form.
    pub form: Form,
    /// Largest exponent.
    pub n_max: u32,
    /// Fraction bits of n.
    pub n_frac: u32,
    /// Per-stage overrides applied at every width.
    pub overrides: Overrides,
    /// Run Yosys, nextpnr and Verilator.
    pub synth: bool,
    /// Parallel synthesis jobs.
    pub jobs: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Widest W checked exhaustively.
    pub exhaustive_max_bits: u32,
    /// Random inputs above the exhaustive limit.
    pub random_inputs: u64,
    /// Seed of the random inputs.
    pub seed: u64,
    /// Clock cycles of the Verilator throughput run.
    pub sim_cycles: u64,
    /// Time limit of each tool run.
    pub tool_limit: Duration,
    /// Show a progress bar (only ever on a terminal).
    pub progress: bool,
    /// The designs to include (a subset of [`DESIGNS`]).
    pub designs: Vec<String>,
    /// Run nextpnr after Yosys (off: cell counts only, much faster).
    pub place_and_route: bool,
    /// Placement seeds of each place and route (seeds 1..=N; Fmax is their median).
    pub pnr_seeds: u32,
    /// The targets synthesized for.
    pub targets: Vec<Target>,
    /// Which Yosys.
    pub yosys: Yosys,
    /// Run Yosys' `booth` pass before mapping.
    pub booth: bool,
    /// Where results are cached (default `OUT/cache`).
    pub cache: Option<PathBuf>,
    /// The unit's reciprocal methods swept (each with every output format).
    pub reciprocals: Vec<Reciprocal>,
    /// The unit's output formats swept.
    pub outputs: Vec<OutputFormat>,
}

impl SweepOptions {
    /// Defaults for `bits` into `out`.
    pub fn new(bits: Vec<u32>, out: impl Into<PathBuf>) -> Self {
        SweepOptions {
            bits,
            form: Form::Integral,
            n_max: 1023,
            n_frac: 0,
            overrides: Overrides::default(),
            synth: false,
            jobs: 1,
            out: out.into(),
            exhaustive_max_bits: 16,
            random_inputs: 10_000_000,
            seed: 1,
            sim_cycles: 200_000,
            tool_limit: Duration::from_secs(900),
            progress: true,
            designs: DESIGNS.iter().map(|d| d.to_string()).collect(),
            place_and_route: true,
            pnr_seeds: synth::DEFAULT_PNR_SEEDS,
            targets: vec![Target::Hx8k],
            yosys: Yosys::System,
            booth: false,
            cache: None,
            reciprocals: vec![Reciprocal::default()],
            outputs: vec![OutputFormat::default()],
        }
    }

    /// Every (reciprocal, output) pair of the unit, reciprocal-major.
    pub fn units(&self) -> Vec<UnitChoice> {
        self.reciprocals
            .iter()
            .flat_map(|&reciprocal| {
                self.outputs
                    .iter()
                    .map(move |&output| UnitChoice { reciprocal, output })
            })
            .collect()
    }

    /// Whether the sweep measures the unit in more than its default configuration (reports
    /// and plots then name each configuration).
    pub fn several_units(&self) -> bool {
        self.units() != [UnitChoice::default()]
    }

    /// The selected designs, in report order.
    pub fn selected_designs(&self) -> impl Iterator<Item = &'static str> + '_ {
        DESIGNS
            .iter()
            .copied()
            .filter(|d| self.designs.iter().any(|x| x == d))
    }

    /// The cache directory.
    pub fn cache_dir(&self) -> PathBuf {
        self.cache.clone().unwrap_or_else(|| self.out.join("cache"))
    }

    /// The synthesis flow of each target.
    pub fn flows(&self) -> Vec<Flow> {
        self.targets
            .iter()
            .map(|&target| Flow::with(target, self.yosys, self.booth))
            .collect()
    }

    /// How each design is synthesized and placed with `flow`.
    pub fn synth_options(&self, flow: Flow) -> SynthOptions {
        SynthOptions {
            flow,
            place_and_route: self.place_and_route,
            limit: self.tool_limit,
            pnr_seeds: self.pnr_seeds,
        }
    }

    /// The tool runs of one synthesis job, each stopped at `tool_limit`: Yosys, and nextpnr
    /// once per placement seed.
    pub fn tool_runs(&self) -> u32 {
        1 + if self.place_and_route {
            self.pnr_seeds
        } else {
            0
        }
    }

    /// What the cache keys of synthesis results hold of the placement: whether it runs, and
    /// with which seeds (a result of other seeds is another result).
    pub fn placement_key(&self) -> String {
        match self.place_and_route {
            false => "false".into(),
            true => format!("true; seeds {:?}", synth::pnr_seeds(self.pnr_seeds)),
        }
    }

    /// The configuration at width `bits`.
    pub fn config(&self, bits: u32) -> Result<Config, InputError> {
        Config::build(
            bits,
            self.form,
            self.n_max,
            self.n_frac,
            self.overrides.clone(),
        )
    }
}

/// One configuration of the unit a sweep computes: how it forms 1/m and its output format.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema, Deserialize,
)]
pub struct UnitChoice {
    /// The reciprocal method.
    pub reciprocal: Reciprocal,
    /// The output's number format.
    pub output: OutputFormat,
}

impl UnitChoice {
    /// `reciprocal/output`, e.g. `newton/fixed`.
    pub fn name(self) -> String {
        format!("{}/{}", self.reciprocal.name(), self.output.name())
    }

    /// Whether this is the default (newton/fixed), whose datapaths, cache keys and file names
    /// are those of sweeps from before the choice existed.
    pub fn is_default(self) -> bool {
        self == UnitChoice::default()
    }
}

/// Parses `--bits`: `6..32` (both ends included), `6..=32`, `16`, or a list `8,12,16`.
pub fn parse_bits(text: &str) -> Result<Vec<u32>, InputError> {
    let legal = "widths in 6..=32: a range LO..HI (inclusive), one width, or a list like 8,12,16";
    let bad = || InputError::new("--bits", text, legal);
    let one = |t: &str| -> Result<u32, InputError> {
        let w: u32 = t.trim().parse().map_err(|_| bad())?;
        if !(crate::datapath::MIN_BITS..=crate::datapath::MAX_BITS).contains(&w) {
            return Err(bad());
        }
        Ok(w)
    };
    let mut out = Vec::new();
    // An empty item (`8,,12`, a trailing comma) is refused like any other bad one.
    for part in text.split(',').map(str::trim) {
        if let Some((lo, hi)) = part.split_once("..") {
            let (lo, hi) = (one(lo)?, one(hi.trim_start_matches('='))?);
            if hi < lo {
                return Err(bad());
            }
            out.extend(lo..=hi);
        } else {
            out.push(one(part)?);
        }
    }
    out.sort_unstable();
    out.dedup();
    if out.is_empty() {
        return Err(bad());
    }
    Ok(out)
}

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

/// Synthesis and place-and-route of one design at one width on one target.
#[derive(Clone, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct Cost {
    /// Yosys (and nextpnr) results.
    pub synth: Option<SynthReport>,
    /// Why synthesis gave no result.
    pub synth_error: Option<String>,
    /// The design's Verilog digest.
    pub design_digest: String,
    /// The time limit of each tool run, seconds.
    pub tool_limit_s: u64,
    /// The machine that computed it.
    #[serde(default)]
    pub host: String,
}

/// Verilator build and throughput of one design at one width (target-independent).
#[derive(Clone, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct SimCost {
    /// Verilator results.
    pub sim: Option<SimReport>,
    /// Why simulation gave no result.
    pub sim_error: Option<String>,
    /// The design's Verilog digest.
    pub design_digest: String,
    /// The time limit of each tool run, seconds.
    pub tool_limit_s: u64,
    /// The machine that computed it.
    #[serde(default)]
    pub host: String,
}

/// The generated unit's Verilog ([`crate::rtl::generate`] with its default options: the
/// coefficient and n as input ports, normalized).
pub fn unit_design(dp: &Datapath) -> Design {
    let d = crate::rtl::generate(dp, &crate::rtl::RtlOptions::default());
    Design {
        top: d.top,
        files: d.files,
    }
}

/// The design name of the reciprocal alone (`synth --design reciprocal`; not a sweep design).
pub const RECIPROCAL_DESIGN: &str = "reciprocal";

/// The reciprocal alone of a configuration ([`Datapath::reciprocal_alone`]), and its
/// Verilog (top `schlick_recip`).
pub fn reciprocal_design(
    config: &crate::datapath::Config,
) -> Result<(Datapath, Design), crate::error::InputError> {
    let alone = Datapath::reciprocal_for_target(config)?;
    let options = crate::rtl::RtlOptions {
        top: "schlick_recip".into(),
        ..crate::rtl::RtlOptions::default()
    };
    let d = crate::rtl::generate(&alone, &options);
    Ok((
        alone,
        Design {
            top: d.top,
            files: d.files,
        },
    ))
}

/// The Verilog of a design of [`DESIGNS`] at the datapath's width and formats.
pub fn design_source(dp: &Datapath, design: &str) -> Option<Design> {
    if design == "unit" {
        return Some(unit_design(dp));
    }
    Baseline::parse(design).map(|b| baselines::design(&baseline_datapath(dp, b), b))
}

/// The datapath a baseline is built from for a unit datapath `dp`: `dp` itself where the
/// baseline computes in the unit's output format ([`Baseline::output_format`]), else the same
/// configuration with a fixed-point output.
pub fn baseline_datapath(dp: &Datapath, baseline: Baseline) -> Datapath {
    let output = baseline.output_format(dp.config.output);
    if output == dp.config.output {
        return dp.clone();
    }
    let config = dp.config.clone().with_unit(dp.config.reciprocal, output);
    Datapath::new(&config).expect("the fixed-point output builds wherever a float one does")
}

/// The configurations a baseline design is swept in: the default's (fixed point), and for
/// the pipelined divide also each float output format swept, with the default reciprocal
/// (a baseline has none). Only the output format of the choice matters to a baseline.
pub fn baseline_choices(options: &SweepOptions, design: &str) -> Vec<UnitChoice> {
    let mut out = vec![UnitChoice::default()];
    if Baseline::parse(design) == Some(Baseline::PipelinedDivide) {
        for &output in &options.outputs {
            let c = UnitChoice {
                output,
                ..UnitChoice::default()
            };
            if !out.contains(&c) {
                out.push(c);
            }
        }
    }
    out
}

/// The datapath with its pipeline scheduled for `target` (the unit's stages follow the
/// device it is measured on).
pub fn for_target(dp: &Datapath, target: crate::eda::target::Target) -> Datapath {
    if dp.config.target == target {
        return dp.clone();
    }
    Datapath::new(&dp.config.clone().scheduled(target, dp.config.pipeline))
        .expect("a valid configuration stays valid on another target")
}

/// The reciprocal method and output format of a design of [`DESIGNS`] built with the unit's
/// `choice`: the unit's own; a baseline has no reciprocal, and its output is fixed point
/// except for the pipelined divide, which divides in the unit's output format.
pub fn design_choice(choice: UnitChoice, design: &str) -> (Option<Reciprocal>, OutputFormat) {
    match Baseline::parse(design) {
        Some(b) => (None, b.output_format(choice.output)),
        None => (Some(choice.reciprocal), choice.output),
    }
}

/// Pipeline latency in cycles of a design of [`DESIGNS`].
pub fn design_latency(dp: &Datapath, design: &str) -> u32 {
    match Baseline::parse(design) {
        Some(b) => b.latency(&baseline_datapath(dp, b)),
        None => dp.latency(),
    }
}

/// Synthesizes (and places) one design in `dir` with `synth_options`.
pub fn measure_cost(design: &Design, dir: &Path, synth_options: &SynthOptions) -> Cost {
    let mut cost = Cost {
        design_digest: design.digest(),
        tool_limit_s: synth_options.limit.as_secs(),
        ..Cost::default()
    };
    match synth::synthesize(design, dir, synth_options) {
        Ok(r) => cost.synth = Some(r),
        Err(e) => cost.synth_error = Some(e),
    }
    cost
}

/// Builds one design with Verilator and measures its simulation rate, in `dir`.
pub fn measure_sim(design: &Design, dir: &Path, cycles: u64, limit: Duration) -> SimCost {
    let mut cost = SimCost {
        design_digest: design.digest(),
        tool_limit_s: limit.as_secs(),
        ..SimCost::default()
    };
    match synth::ports(design, dir)
        .and_then(|ports| synth::verilator_bench(design, &ports, dir, cycles, limit))
    {
        Ok(s) => cost.sim = Some(s),
        Err(e) => cost.sim_error = Some(e),
    }
    cost
}

fn hash_key(parts: &[&str]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p.as_bytes());
        h.update([0u8]);
    }
    crate::datapath::short_hex(&h.finalize())
}

fn load_cached<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// What a sweep did.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct SweepSummary {
    /// Rows written.
    pub rows: Vec<Row>,
    /// Whether each row came from the cache (same order as `rows`).
    pub from_cache: Vec<bool>,
    /// Per-width accuracy details (the default unit and the baselines).
    pub widths: Vec<WidthAccuracy>,
    /// The accuracy of every other unit configuration measured.
    pub units: Vec<UnitAccuracy>,
    /// Results computed in this run.
    pub computed: usize,
    /// Results loaded from the cache.
    pub cached: usize,
    /// The longest tool runs of this sweep (computed or cached): (seconds, what).
    pub longest: Vec<(f64, String)>,
}

/// One tool job: synthesis on one target, or the Verilator run (target-independent).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Job {
    Synth(Flow),
    Sim,
}

/// What a tool job's result is filed under: width, design, the unit's configuration (the
/// default for the baselines) and the job.
type DoneKey = (u32, String, UnitChoice, Job);

struct CostTask {
    limit: Duration,
    bits: u32,
    design: String,
    /// The unit's configuration (the default for a baseline).
    unit: UnitChoice,
    job: Job,
    source: Design,
    path: PathBuf,
    dir: PathBuf,
}

/// A finished tool job.
#[derive(Clone, Debug)]
enum Done {
    Synth(Box<Cost>),
    Sim(SimCost),
}

/// Whether a cached result can stand: a measured result is kept, and so is a run stopped at a
/// time limit at least as long as this run's; a tool failure (a crash) is retried.
fn usable(error: &Option<String>, timeout_note: bool, kept_limit: u64, limit: u64) -> bool {
    let error_ok = error
        .as_deref()
        .is_none_or(|e| e.contains(synth::TIMED_OUT) && kept_limit >= limit);
    error_ok && (!timeout_note || kept_limit >= limit)
}

/// Tool seconds of one cached synthesis result: (design, width, flow, seconds).
fn cached_times(cache: &Path) -> Vec<(String, u32, String, f64)> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(cache) else {
        return out;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix("cost-") else {
            continue;
        };
        let Some(cost) = load_cached::<Cost>(&e.path()) else {
            continue;
        };
        let Some(s) = cost.synth else { continue };
        let seconds = s.yosys_seconds + s.timing.as_ref().map_or(0.0, |t| t.seconds);
        // cost-{design}-w{W}-{flow}-{key}.json: the design may hold '_' but not "-w".
        let Some((design, after)) = rest.split_once("-w") else {
            continue;
        };
        let mut parts = after.splitn(2, '-');
        let (Some(w), Some(flow_key)) = (parts.next(), parts.next()) else {
            continue;
        };
        let Some((flow, _)) = flow_key.rsplit_once('-') else {
            continue;
        };
        if let Ok(w) = w.parse() {
            out.push((design.to_string(), w, flow.to_string(), seconds));
        }
    }
    out
}

/// An estimate of the tool seconds each synthesis job of `tasks` will take: from the nearest
/// width of the same design and flow in the cache, scaled by (W / W')² (products grow with the
/// square of the width); `None` for a job with no such reference.
fn estimate_each(cache: &Path, tasks: &[CostTask], tool_runs: u32) -> Vec<Option<f64>> {
    let known = cached_times(cache);
    tasks
        .iter()
        .map(|t| {
            let Job::Synth(flow) = t.job else {
                return None;
            };
            let name = flow.name();
            let design = design_stem(&t.design, t.unit);
            known
                .iter()
                .filter(|k| k.0 == design && k.2 == name)
                .min_by_key(|k| k.1.abs_diff(t.bits))
                .map(|(_, w, _, s)| {
                    // A job stops at the time limit of each of its tool runs.
                    let cap = f64::from(tool_runs) * t.limit.as_secs_f64();
                    (s * (f64::from(t.bits) / f64::from(*w)).powi(2)).min(cap)
                })
        })
        .collect()
}

/// The estimated tool seconds of `tasks` in all and how many jobs had a reference.
fn estimate_seconds(cache: &Path, tasks: &[CostTask], tool_runs: u32) -> Option<(f64, usize)> {
    let each: Vec<f64> = estimate_each(cache, tasks, tool_runs)
        .into_iter()
        .flatten()
        .collect();
    (!each.is_empty()).then(|| (each.iter().sum(), each.len()))
}

/// What a plan is expected to cost, from the cache's own measured runs (see
/// [`SweepOptions::cache_dir`]).
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct PlanEstimate {
    /// Synthesis jobs in the plan.
    pub synth_jobs: usize,
    /// Of those, the ones with a measured reference (same design and flow, another width).
    pub estimated_jobs: usize,
    /// Their estimated tool seconds in all.
    pub total_seconds: f64,
    /// The longest single job's estimate, seconds (no farm finishes sooner).
    pub longest_seconds: f64,
    /// The longest job.
    pub longest_job: String,
}

impl PlanEstimate {
    /// The plan's estimate line for `machines` machines (docs/farm.md): the jobs scaled from
    /// measured runs, and for the jobs with no measured reference the bound the tool limit
    /// sets (each stops at `tool_runs` × `tool_limit`: Yosys, and nextpnr once per seed);
    /// never a guess.
    pub fn line(
        &self,
        machines: usize,
        tool_limit: Duration,
        tool_runs: u32,
        jobs: usize,
    ) -> String {
        if self.synth_jobs == 0 {
            return format!(
                "estimate: no synthesis jobs; the {jobs} accuracy and Verilator jobs take seconds to minutes each (not estimated)"
            );
        }
        let hours = |s: f64| s / 3600.0;
        let bound = f64::from(tool_runs) * tool_limit.as_secs_f64();
        let unknown = self.synth_jobs - self.estimated_jobs;
        if self.estimated_jobs == 0 {
            let total = bound * unknown as f64;
            let wall = (total / machines.max(1) as f64).max(bound);
            return format!(
                "estimate (0 of {} synthesis jobs have a measured run in the cache to scale from): at most {:.1} h of tool time (each job stops at {tool_runs} × --tool-limit, {:.0} min); on {machines} machines at most {:.1} h of wall time",
                self.synth_jobs,
                hours(total),
                bound / 60.0,
                hours(wall)
            );
        }
        let mut text = format!(
            "estimate ({} of {} synthesis jobs scaled from measured runs in the cache): {:.1} h of tool time; longest job {:.0} min ({}); on {machines} machines about {:.1} h of wall time",
            self.estimated_jobs,
            self.synth_jobs,
            hours(self.total_seconds),
            self.longest_seconds / 60.0,
            self.longest_job,
            hours(self.wall_seconds(machines))
        );
        if unknown > 0 {
            text += &format!(
                "; the other {unknown} at most {:.1} h more (each stops at twice --tool-limit)",
                hours(bound * unknown as f64)
            );
        }
        text
    }

    /// Wall seconds on `machines` machines of one job slot each: the total spread over them,
    /// but never less than the longest job.
    pub fn wall_seconds(&self, machines: usize) -> f64 {
        (self.total_seconds / machines.max(1) as f64).max(self.longest_seconds)
    }
}

/// The estimate of the jobs missing for `options`.
pub fn estimate_plan(options: &SweepOptions) -> Result<PlanEstimate, String> {
    let state = State::load(options)?;
    let each = estimate_each(&options.cache_dir(), &state.tasks, options.tool_runs());
    let mut e = PlanEstimate {
        synth_jobs: state
            .tasks
            .iter()
            .filter(|t| matches!(t.job, Job::Synth(_)))
            .count(),
        estimated_jobs: 0,
        total_seconds: 0.0,
        longest_seconds: 0.0,
        longest_job: String::new(),
    };
    for (t, s) in state.tasks.iter().zip(each) {
        let Some(s) = s else { continue };
        e.estimated_jobs += 1;
        e.total_seconds += s;
        if s > e.longest_seconds {
            e.longest_seconds = s;
            if let Job::Synth(f) = t.job {
                e.longest_job = format!(
                    "{} W={} {}",
                    design_stem(&t.design, t.unit),
                    t.bits,
                    f.name()
                );
            }
        }
    }
    Ok(e)
}

/// The file-name stem of a design in one unit configuration: the design's name, and
/// `unit-{reciprocal}-{output}` for a unit configuration other than the default (which keeps
/// the names, and so the cache entries, of sweeps from before the choice existed).
fn design_stem(design: &str, unit: UnitChoice) -> String {
    if design == "unit" && !unit.is_default() {
        format!("unit-{}-{}", unit.reciprocal.name(), unit.output.name())
    } else if design != "unit" && !unit.is_default() {
        // A baseline in a float output format: only the format names it.
        format!("{design}-{}", unit.output.name())
    } else {
        design.to_string()
    }
}

/// One unit configuration at one width: the datapaths it was built into, or why not.
struct UnitBuild {
    choice: UnitChoice,
    /// The datapath its accuracy is measured on: scheduled for the width's own target, like
    /// the default's, else for the first swept target where it builds; or why it built nowhere.
    measured: Result<Datapath, String>,
    /// Per flow (the order of [`State::flows`]): scheduled for the flow's target, or why it was
    /// refused there (a table too large for that device's block RAM, say).
    per_flow: Vec<Result<Datapath, String>>,
}

impl UnitBuild {
    fn new(options: &SweepOptions, base: &Datapath, choice: UnitChoice, flows: &[Flow]) -> Self {
        let build = |target: Target| -> Result<Datapath, String> {
            if choice.is_default() {
                return Ok(for_target(base, target));
            }
            let config = options
                .config(base.config.bits)
                .map_err(|e| e.to_string())?
                .scheduled(target, base.config.pipeline)
                .with_unit(choice.reciprocal, choice.output);
            Datapath::new(&config).map_err(|e| e.to_string())
        };
        let home = build(base.config.target);
        let per_flow: Vec<Result<Datapath, String>> = flows
            .iter()
            .map(|f| {
                if f.target == base.config.target {
                    home.clone()
                } else {
                    build(f.target)
                }
            })
            .collect();
        let measured = match home {
            Ok(dp) => Ok(dp),
            Err(e) => per_flow
                .iter()
                .find_map(|p| p.as_ref().ok().cloned())
                .ok_or(e),
        };
        UnitBuild {
            choice,
            measured,
            per_flow,
        }
    }
}

/// A row's datapaths, measured and scheduled for its target, or why they were not built.
type Built<'a> = Result<(&'a Datapath, &'a Datapath), &'a String>;

/// A measured accuracy: a width's (the default unit and the baselines), or one other unit
/// configuration's alone.
#[derive(Clone, Debug)]
enum Measured {
    Width(Box<WidthAccuracy>),
    Unit(Box<UnitAccuracy>),
}

/// One accuracy job and what the cache holds for it.
struct AccuracyJob {
    /// `None`: the width's job; `Some`: that unit configuration alone.
    unit: Option<UnitChoice>,
    /// The datapath measured.
    dp: Datapath,
    /// The cached result, or the path it goes to.
    result: Result<Measured, PathBuf>,
    /// Computed in this run (its rows are not from the cache).
    fresh: bool,
}

/// What the cache holds and what is missing for a sweep's options.
struct State {
    /// The width's own datapath (the default unit configuration): the baselines' formats.
    datapaths: Vec<Datapath>,
    /// Per width (the order of `datapaths`): every unit configuration swept (none without the
    /// unit design).
    units: Vec<Vec<UnitBuild>>,
    /// Per width: the datapath of each output format the pipelined divide is swept in
    /// ([`baseline_choices`]; the width's own for the default), or why it does not build.
    baseline_dps: Vec<Vec<(UnitChoice, Result<Datapath, String>)>>,
    flows: Vec<Flow>,
    flow_versions: Vec<Vec<String>>,
    verilator_version: String,
    /// Every accuracy job, cached or not.
    accuracy: Vec<AccuracyJob>,
    /// Missing tool jobs.
    tasks: Vec<CostTask>,
    /// Finished tool jobs: (result, loaded from the cache).
    done: HashMap<DoneKey, (Done, bool)>,
}

impl State {
    /// Looks every result of `options` up in the cache.
    fn load(options: &SweepOptions) -> Result<State, String> {
        let out = &options.out;
        let cache = options.cache_dir();
        let verilator = options.synth && tools::tool_works("verilator");
        let datapaths: Vec<Datapath> = options
            .bits
            .iter()
            .map(|&w| options.config(w).and_then(|c| Datapath::new(&c)))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        let flows = options.flows();
        let limit = options.tool_limit.as_secs();
        let flow_versions: Vec<Vec<String>> = if options.synth {
            flows
                .iter()
                .map(|f| f.tool_versions(options.place_and_route))
                .collect()
        } else {
            vec![Vec::new(); flows.len()]
        };
        let verilator_version = if verilator {
            tools::tool_version("verilator")
        } else {
            String::new()
        };
        let with_unit = options.selected_designs().any(|d| d == "unit");
        let units: Vec<Vec<UnitBuild>> = datapaths
            .iter()
            .map(|dp| {
                if !with_unit {
                    return Vec::new();
                }
                options
                    .units()
                    .into_iter()
                    .map(|c| UnitBuild::new(options, dp, c, &flows))
                    .collect()
            })
            .collect();
        let baseline_dps: Vec<Vec<(UnitChoice, Result<Datapath, String>)>> = datapaths
            .iter()
            .map(|dp| {
                baseline_choices(options, "pipelined_divide")
                    .into_iter()
                    .map(|c| {
                        let built = if c.is_default() {
                            Ok(dp.clone())
                        } else {
                            Datapath::new(&dp.config.clone().with_unit(c.reciprocal, c.output))
                                .map_err(|e| e.to_string())
                        };
                        (c, built)
                    })
                    .collect()
            })
            .collect();
        // The width's job holds the default unit and the baselines that compute the lobe.
        let width_job = (with_unit && options.units().contains(&UnitChoice::default()))
            || options
                .selected_designs()
                .any(|d| Baseline::parse(d).is_some_and(Baseline::computes_lobe));
        let accuracy_key = |dp: &Datapath, tag: &str| {
            hash_key(&[
                SCHEMA,
                &dp.hash,
                tag,
                &options.exhaustive_max_bits.to_string(),
                &options.random_inputs.to_string(),
                &options.seed.to_string(),
                &format!(
                    "{:?}",
                    energy_plan(dp.config.bits, options.exhaustive_max_bits, dp.config.n_max)
                ),
            ])
        };
        let mut accuracy = Vec::new();
        for (dp, builds) in datapaths.iter().zip(&units) {
            let w = dp.config.bits;
            if width_job {
                let key = accuracy_key(dp, Baseline::NaiveDivide.version());
                let path = cache.join(format!("accuracy-w{w}-{key}.json"));
                accuracy.push(AccuracyJob {
                    unit: None,
                    dp: dp.clone(),
                    result: load_cached::<WidthAccuracy>(&path)
                        .map(|a| Measured::Width(Box::new(a)))
                        .ok_or(path),
                    fresh: false,
                });
            }
            for b in builds.iter().filter(|b| !b.choice.is_default()) {
                let Ok(m) = &b.measured else { continue };
                let key = accuracy_key(m, "unit alone");
                let stem = design_stem("unit", b.choice);
                let path = cache.join(format!("accuracy-{stem}-w{w}-{key}.json"));
                accuracy.push(AccuracyJob {
                    unit: Some(b.choice),
                    dp: m.clone(),
                    result: load_cached::<UnitAccuracy>(&path)
                        .map(|a| Measured::Unit(Box::new(a)))
                        .ok_or(path),
                    fresh: false,
                });
            }
        }
        let mut tasks = Vec::new();
        let mut done = HashMap::new();
        if options.synth {
            for ((dp, builds), bdps) in datapaths.iter().zip(&units).zip(&baseline_dps) {
                let w = dp.config.bits;
                for design in options.selected_designs() {
                    // (configuration, datapath of the Verilator run, datapath per flow).
                    let variants: Vec<(UnitChoice, Datapath, Vec<Option<Datapath>>)> =
                        if design == "unit" {
                            builds
                                .iter()
                                .filter_map(|b| {
                                    let m = b.measured.as_ref().ok()?.clone();
                                    let per = b.per_flow.iter().map(|p| p.clone().ok()).collect();
                                    Some((b.choice, m, per))
                                })
                                .collect()
                        } else {
                            // The baselines are not scheduled, but their sources are taken as
                            // before so that their cache keys stay; the pipelined divide once
                            // per output format swept.
                            baseline_choices(options, design)
                                .into_iter()
                                .filter_map(|c| {
                                    let bdp = bdps.iter().find(|b| b.0 == c)?.1.as_ref().ok()?;
                                    let per = flows
                                        .iter()
                                        .map(|f| Some(for_target(bdp, f.target)))
                                        .collect();
                                    Some((c, bdp.clone(), per))
                                })
                                .collect()
                        };
                    for (unit, sim_dp, per_flow) in variants {
                        let stem = design_stem(design, unit);
                        let mut jobs: Vec<(Job, String, PathBuf, Design)> = Vec::new();
                        for ((flow, versions), fdp) in
                            flows.iter().zip(&flow_versions).zip(&per_flow)
                        {
                            let Some(fdp) = fdp else { continue };
                            let source = design_source(fdp, design).expect("known design");
                            let key = hash_key(&[
                                SCHEMA,
                                synth::FLOW_VERSION,
                                &flow.recipe(),
                                &source.digest(),
                                &flow.name(),
                                &versions.join(" | "),
                                &options.placement_key(),
                            ]);
                            jobs.push((
                                Job::Synth(*flow),
                                format!("cost-{stem}-w{w}-{}-{key}.json", flow.name()),
                                out.join("work")
                                    .join(format!("{stem}-w{w}-{}", flow.name())),
                                source,
                            ));
                        }
                        if verilator {
                            let source = design_source(&sim_dp, design).expect("known design");
                            let key = hash_key(&[
                                SCHEMA,
                                &source.digest(),
                                &verilator_version,
                                &options.sim_cycles.to_string(),
                            ]);
                            jobs.push((
                                Job::Sim,
                                format!("sim-{stem}-w{w}-{key}.json"),
                                out.join("work").join(format!("{stem}-w{w}-sim")),
                                source,
                            ));
                        }
                        for (job, file, dir, source) in jobs {
                            let path = cache.join(file);
                            let cached = match job {
                                Job::Synth(_) => load_cached::<Cost>(&path)
                                    .filter(|c| {
                                        let pnr_timeout = c
                                            .synth
                                            .as_ref()
                                            .and_then(|s| s.timing.as_ref())
                                            .is_some_and(|t| t.note.contains(synth::TIMED_OUT));
                                        usable(&c.synth_error, pnr_timeout, c.tool_limit_s, limit)
                                    })
                                    .map(|c| Done::Synth(Box::new(c))),
                                Job::Sim => load_cached::<SimCost>(&path)
                                    .filter(|c| usable(&c.sim_error, false, c.tool_limit_s, limit))
                                    .map(Done::Sim),
                            };
                            match cached {
                                Some(d) => {
                                    done.insert((w, design.to_string(), unit, job), (d, true));
                                }
                                None => tasks.push(CostTask {
                                    limit: options.tool_limit,
                                    bits: w,
                                    design: design.to_string(),
                                    unit,
                                    job,
                                    source,
                                    path,
                                    dir,
                                }),
                            }
                        }
                    }
                }
            }
        }
        // The default width first (its headline comparisons are available earliest), then
        // the smaller widths.
        tasks.sort_by_key(|t| (t.bits != 16, t.bits));
        Ok(State {
            datapaths,
            units,
            baseline_dps,
            flows,
            flow_versions,
            verilator_version,
            accuracy,
            tasks,
            done,
        })
    }

    /// Computes accuracy job `i` and caches it.
    fn compute_accuracy(&mut self, i: usize, options: &SweepOptions) -> Result<(), String> {
        let job = &mut self.accuracy[i];
        if let Err(path) = &job.result {
            let (measured, text) = match job.unit {
                None => {
                    let a = measure_accuracy(&job.dp, options);
                    let text = serde_json::to_vec_pretty(&a);
                    (Measured::Width(Box::new(a)), text)
                }
                Some(_) => {
                    let a = measure_unit_accuracy(&job.dp, options);
                    let text = serde_json::to_vec_pretty(&a);
                    (Measured::Unit(Box::new(a)), text)
                }
            };
            let text = text.map_err(|e| e.to_string())?;
            write_atomic(path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
            job.result = Ok(measured);
            job.fresh = true;
        }
        Ok(())
    }

    /// The width's accuracy job (the default unit and the baselines).
    fn width_accuracy(&self, bits: u32) -> Option<(&WidthAccuracy, bool)> {
        self.accuracy.iter().find_map(|j| match &j.result {
            Ok(Measured::Width(a)) if j.dp.config.bits == bits => Some((&**a, j.fresh)),
            _ => None,
        })
    }

    /// The accuracy of one unit configuration other than the default.
    fn unit_accuracy(&self, bits: u32, unit: UnitChoice) -> Option<(&UnitAccuracy, bool)> {
        self.accuracy.iter().find_map(|j| match &j.result {
            Ok(Measured::Unit(a)) if j.dp.config.bits == bits && j.unit == Some(unit) => {
                Some((&**a, j.fresh))
            }
            _ => None,
        })
    }

    /// Every job still missing, accuracy first.
    fn missing(&self) -> Vec<JobSpec> {
        let mut jobs: Vec<JobSpec> = self
            .accuracy
            .iter()
            .filter_map(|j| {
                let path = j.result.as_ref().err()?;
                Some(JobSpec {
                    bits: j.dp.config.bits,
                    design: j.unit.map(|_| "unit".to_string()),
                    job: None,
                    unit: j.unit.unwrap_or_default(),
                    file: path.file_name()?.to_string_lossy().into_owned(),
                })
            })
            .collect();
        jobs.extend(self.tasks.iter().map(|t| {
            JobSpec {
                bits: t.bits,
                design: Some(t.design.clone()),
                job: Some(t.job),
                unit: t.unit,
                file: t
                    .path
                    .file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned(),
            }
        }));
        jobs
    }

    /// Results loaded from the cache: accuracy jobs and tool jobs (synthesis and Verilator
    /// runs) alike, so that the count before a run and the count after it agree.
    fn cached_count(&self) -> usize {
        let accuracy = self
            .accuracy
            .iter()
            .filter(|j| j.result.is_ok() && !j.fresh)
            .count();
        accuracy + self.done.values().filter(|(_, cached)| *cached).count()
    }

    /// The rows, the summary and the output files from what is in hand.
    fn assemble(self, options: &SweepOptions, computed: usize) -> Result<SweepSummary, String> {
        let mut rows = Vec::new();
        let mut from_cache = Vec::new();
        let mut longest: Vec<(f64, String)> = Vec::new();
        let cached = self.cached_count();
        for (i, dp) in self.datapaths.iter().enumerate() {
            let w = dp.config.bits;
            let width = self.width_accuracy(w);
            for (fi, flow) in self.flows.iter().enumerate() {
                for design in options.selected_designs() {
                    // (configuration, measured and scheduled datapaths, or why not built).
                    let variants: Vec<(UnitChoice, Built)> = if design == "unit" {
                        self.units[i]
                            .iter()
                            .map(|b| {
                                let built = match (&b.measured, &b.per_flow[fi]) {
                                    (Ok(m), Ok(s)) => Ok((m, s)),
                                    (_, Err(e)) | (Err(e), _) => Err(e),
                                };
                                (b.choice, built)
                            })
                            .collect()
                    } else {
                        baseline_choices(options, design)
                            .into_iter()
                            .filter_map(|c| {
                                let b = self.baseline_dps[i].iter().find(|b| b.0 == c)?;
                                let built = match &b.1 {
                                    Ok(bdp) => Ok((bdp, bdp)),
                                    Err(e) => Err(e),
                                };
                                Some((c, built))
                            })
                            .collect()
                    };
                    for (unit, built) in variants {
                        let (measured, scheduled) = match built {
                            Ok(pair) => pair,
                            Err(_) if design != "unit" => continue,
                            Err(reason) => {
                                rows.push(not_built_row(dp, unit, *flow, reason));
                                from_cache.push(false);
                                continue;
                            }
                        };
                        let (acc, fresh) = match (design, unit.is_default()) {
                            ("unit", false) => match self.unit_accuracy(w, unit) {
                                Some((a, f)) => {
                                    (Some((&a.unit, a.energy.as_ref(), a.evals_per_second)), f)
                                }
                                None => (None, false),
                            },
                            // A float pipelined divide is correctly rounded (its model is
                            // checked against the exact rounding in the tests): no accuracy job.
                            (_, false) => (None, false),
                            _ => match width {
                                Some((a, f)) => (width_part(a, design), f),
                                None => (None, false),
                            },
                        };
                        let key = (w, design.to_string(), unit, Job::Synth(*flow));
                        let cost = self.done.get(&key);
                        let sim = self.done.get(&(w, design.to_string(), unit, Job::Sim));
                        let cost_ref = cost.and_then(|(d, _)| match d {
                            Done::Synth(c) => Some(&**c),
                            Done::Sim(_) => None,
                        });
                        let sim_ref = sim.and_then(|(d, _)| match d {
                            Done::Sim(c) => Some(c),
                            Done::Synth(_) => None,
                        });
                        let row = make_row(
                            &RowSource {
                                measured,
                                scheduled,
                                design,
                                unit,
                                flow: *flow,
                                accuracy: acc,
                                cost: cost_ref,
                                sim: sim_ref,
                            },
                            options,
                        );
                        let what = if design == "unit" && options.several_units() {
                            format!("unit {}", unit.name())
                        } else {
                            design.to_string()
                        };
                        for (s, tool) in [(row.yosys_s, "yosys"), (row.pnr_s, "nextpnr")] {
                            if let Some(s) = s {
                                longest.push((s, format!("{tool} {what} W={w} {}", flow.name())));
                            }
                        }
                        from_cache
                            .push(!fresh && cost.is_none_or(|c| c.1) && sim.is_none_or(|s| s.1));
                        rows.push(row);
                    }
                }
            }
        }
        longest.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        longest.dedup();
        longest.truncate(8);
        let versions: Vec<String> = self
            .flows
            .iter()
            .zip(&self.flow_versions)
            .filter(|(_, v)| !v.is_empty())
            .map(|(f, v)| format!("{}: {}", f.name(), v.join(", ")))
            .chain((!self.verilator_version.is_empty()).then(|| self.verilator_version.clone()))
            .collect();
        let mut widths = Vec::new();
        let mut units = Vec::new();
        for j in self.accuracy {
            match j.result {
                Ok(Measured::Width(a)) => widths.push(*a),
                Ok(Measured::Unit(a)) => units.push(*a),
                Err(_) => {}
            }
        }
        let summary = SweepSummary {
            rows,
            from_cache,
            widths,
            units,
            computed,
            cached,
            longest,
        };
        std::fs::create_dir_all(&options.out)
            .map_err(|e| format!("{}: {e}", options.out.display()))?;
        write_outputs(options, &summary, &versions.join("; "))?;
        Ok(summary)
    }
}

/// A design's part of a width's accuracy: (accuracy, energy, model evaluations per second);
/// `None` for the multiplier, which computes no lobe.
fn width_part<'a>(
    a: &'a WidthAccuracy,
    design: &str,
) -> Option<(&'a Accuracy, Option<&'a EnergyRecord>, f64)> {
    match design {
        "unit" => Some((&a.unit, a.energy.as_ref(), a.evals_per_second[0])),
        "naive_divide" => Some((&a.naive_divide, None, a.evals_per_second[1])),
        "naive_square" => Some((&a.naive_square, None, a.evals_per_second[2])),
        "pipelined_divide" => Some((&a.pipelined_divide, None, a.evals_per_second[3])),
        _ => None,
    }
}

/// One job of a plan: an accuracy (`job` empty: the width's with `design` empty, or one unit
/// configuration's alone with `design` = unit), a synthesis on one target, or a Verilator run;
/// `file` is its cache entry's name (its key).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobSpec {
    /// W.
    pub bits: u32,
    /// The design (tool jobs, and the accuracy of a unit configuration alone).
    pub design: Option<String>,
    /// The tool job.
    job: Option<Job>,
    /// The unit's configuration (the default for the baselines and the width's accuracy).
    pub unit: UnitChoice,
    /// The cache entry's file name.
    pub file: String,
}

impl JobSpec {
    /// A short description: `accuracy W=16`, `synth unit W=16 ecp5`, `sim unit W=16`, with
    /// the unit's configuration after `unit` when it is not the default
    /// (`synth unit table/fixed W=16 ecp5`).
    pub fn describe(&self) -> String {
        let what = match &self.design {
            Some(d) if d == "unit" && !self.unit.is_default() => {
                format!(" unit {}", self.unit.name())
            }
            Some(d) => format!(" {d}"),
            None => String::new(),
        };
        match self.job {
            Some(Job::Synth(f)) => format!("synth{what} W={} {}", self.bits, f.name()),
            Some(Job::Sim) => format!("sim{what} W={}", self.bits),
            None => format!("accuracy{what} W={}", self.bits),
        }
    }

    /// The `sweep-job` arguments that compute exactly this job under `options`.
    pub fn command_args(&self, options: &SweepOptions) -> Vec<String> {
        let mut a: Vec<String> = vec![
            "sweep-job".into(),
            "--bits".into(),
            self.bits.to_string(),
            "--form".into(),
            options.form.name().into(),
            "--n-max".into(),
            options.n_max.to_string(),
            "--n-frac-bits".into(),
            options.n_frac.to_string(),
        ];
        for o in options.overrides.specs() {
            a.extend(["--override".into(), o]);
        }
        if !self.unit.is_default() {
            a.extend([
                "--reciprocal".into(),
                self.unit.reciprocal.name().into(),
                "--output".into(),
                self.unit.output.name().into(),
            ]);
        }
        match (&self.design, self.job) {
            (Some(d), Some(job)) => {
                a.extend(["--design".into(), d.clone()]);
                match job {
                    Job::Synth(flow) => {
                        a.extend([
                            "--job".into(),
                            "synth".into(),
                            "--target".into(),
                            flow.target.name().into(),
                            "--yosys".into(),
                            match flow.yosys {
                                Yosys::System => "system".into(),
                                Yosys::Current => "current".into(),
                            },
                        ]);
                        if flow.booth {
                            a.push("--booth".into());
                        }
                        if options.place_and_route {
                            a.extend(["--pnr-seeds".into(), options.pnr_seeds.to_string()]);
                        } else {
                            a.push("--no-pnr".into());
                        }
                    }
                    Job::Sim => {
                        a.extend(["--job".into(), "sim".into()]);
                        a.extend(["--sim-cycles".into(), options.sim_cycles.to_string()]);
                    }
                }
                a.extend([
                    "--tool-limit".into(),
                    options.tool_limit.as_secs().to_string(),
                ]);
            }
            (design, _) => {
                if let Some(d) = design {
                    a.extend(["--design".into(), d.clone()]);
                }
                a.extend(["--job".into(), "accuracy".into()]);
                a.extend([
                    "--exhaustive-max-bits".into(),
                    options.exhaustive_max_bits.to_string(),
                    "--random".into(),
                    options.random_inputs.to_string(),
                    "--seed".into(),
                    options.seed.to_string(),
                ]);
            }
        }
        a.extend([
            "--cache-dir".into(),
            options.cache_dir().display().to_string(),
            "--key".into(),
            self.file.clone(),
        ]);
        a
    }
}

/// Quotes a word for a POSIX shell when it needs it.
pub fn shell_quote(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Checks before any work that the output folder, the cache folder and the `--plan` file
/// can be written (a file where a folder is wanted, a folder that takes no file, …); the
/// error names the path.
pub fn check_output_paths(options: &SweepOptions, plan: Option<&Path>) -> std::io::Result<()> {
    crate::fsutil::check_output_dir(&options.out)?;
    crate::fsutil::check_output_dir(&options.cache_dir())?;
    if let Some(file) = plan {
        match file.parent().filter(|p| !p.as_os_str().is_empty()) {
            // A missing folder of the plan is created, as for the outputs.
            Some(dir) if !dir.exists() => crate::fsutil::check_output_dir(dir)?,
            _ => crate::fsutil::check_output_file(file)?,
        }
    }
    Ok(())
}

/// The jobs whose results are missing from the cache (accuracy first, then the tool jobs,
/// W = 16 first), without running anything.
pub fn plan(options: &SweepOptions) -> Result<Vec<JobSpec>, String> {
    Ok(State::load(options)?.missing())
}

/// The one line `sweep --collect` fails with when jobs are missing: how many, and which
/// (the first eight, then how many more).
pub fn missing_line(missing: &[JobSpec]) -> String {
    let n = missing.len();
    let shown: Vec<String> = missing.iter().take(8).map(JobSpec::describe).collect();
    let more = if n > shown.len() {
        format!(" and {} more", n - shown.len())
    } else {
        String::new()
    };
    format!(
        "{n} job{} missing from the cache: {}{more} (run them, e.g. from `--plan`, then collect again)",
        if n == 1 { "" } else { "s" },
        shown.join(", ")
    )
}

/// Assembles the outputs from the cache alone; returns the summary and the jobs still
/// missing (their rows say so).
pub fn collect(options: &SweepOptions) -> Result<(SweepSummary, Vec<JobSpec>), String> {
    let state = State::load(options)?;
    let missing = state.missing();
    Ok((state.assemble(options, 0)?, missing))
}

/// Computes exactly one job of `options` (one width; for tool jobs one design and one
/// flow, given by `job`: `accuracy`, `synth` or `sim`) into the cache, atomically. `key`,
/// when given, must be the job's cache entry name (the plan's line was made by the same
/// configuration and tools). Returns the entry's path.
pub fn run_job(options: &SweepOptions, job: &str, key: Option<&str>) -> Result<PathBuf, String> {
    let mut state = State::load(options)?;
    let cache = options.cache_dir();
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let mut want = state
        .missing()
        .into_iter()
        .filter(|j| job_is(job, j.job))
        .collect::<Vec<_>>();
    if want.is_empty() {
        // Already computed (by another machine, or an earlier run): nothing to do.
        let all = State::load(&SweepOptions {
            cache: Some(PathBuf::from("/nonexistent-schlick-rtl-cache")),
            ..options.clone()
        })?
        .missing();
        let file = all
            .iter()
            .find(|j| key.is_none_or(|k| j.file == k) && job_is(job, j.job))
            .map(|j| j.file.clone())
            .ok_or_else(|| format!("the job does not match key {}", key.unwrap_or("(none)")))?;
        return Ok(cache.join(file));
    }
    if let Some(k) = key {
        want.retain(|j| j.file == k);
        if want.is_empty() {
            return Err(format!(
                "key {k} is not this job's (another configuration or other tool versions: re-plan)"
            ));
        }
    }
    if want.len() != 1 {
        return Err(format!(
            "{} jobs match; give one width, one design and one target",
            want.len()
        ));
    }
    let spec = want.remove(0);
    match spec.job {
        None => {
            let i = state
                .accuracy
                .iter()
                .position(|j| {
                    j.result
                        .as_ref()
                        .is_err_and(|p| p.file_name().is_some_and(|f| f == spec.file.as_str()))
                })
                .expect("planned accuracy job");
            state.compute_accuracy(i, options)?;
        }
        Some(_) => {
            let task = state
                .tasks
                .iter()
                .find(|t| t.path.file_name().is_some_and(|f| f == spec.file.as_str()))
                .expect("planned task");
            execute(task, options);
        }
    }
    let path = cache.join(&spec.file);
    if !path.exists() {
        return Err(format!("{}: not written", path.display()));
    }
    Ok(path)
}

/// Whether a planned job is of the kind `job` names (`accuracy`, `synth` or `sim`).
fn job_is(job: &str, planned: Option<Job>) -> bool {
    matches!(
        (job, planned),
        ("accuracy", None) | ("synth", Some(Job::Synth(_))) | ("sim", Some(Job::Sim))
    )
}

/// The host name, recorded in every computed result.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

/// Runs one tool job and writes its cache entry atomically.
fn execute(task: &CostTask, options: &SweepOptions) -> Done {
    // The job's work folder goes when the job ends, and on an interruption too.
    let _work = crate::eda::interrupt::remove_on_signal(&task.dir);
    let result = match task.job {
        Job::Synth(flow) => Done::Synth(Box::new(Cost {
            host: host_name(),
            ..measure_cost(&task.source, &task.dir, &options.synth_options(flow))
        })),
        Job::Sim => Done::Sim(SimCost {
            host: host_name(),
            ..measure_sim(
                &task.source,
                &task.dir,
                options.sim_cycles,
                options.tool_limit,
            )
        }),
    };
    let text = match &result {
        Done::Synth(c) => serde_json::to_vec_pretty(c),
        Done::Sim(c) => serde_json::to_vec_pretty(c),
    };
    if let Ok(text) = text {
        let _ = write_atomic(&task.path, &text);
    }
    let _ = std::fs::remove_dir_all(&task.dir);
    result
}

/// Runs the sweep and writes `sweep.csv`, `sweep.json`, `report.md` and the plots into
/// `options.out`.
pub fn run(options: &SweepOptions) -> Result<SweepSummary, String> {
    let cache = options.cache_dir();
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let mut state = State::load(options)?;
    if options.progress {
        let accuracy = state.accuracy.iter().filter(|j| j.result.is_err()).count();
        let targets = if options.synth {
            format!(" x {} targets", state.flows.len())
        } else {
            String::new()
        };
        eprintln!(
            "sweep: {} widths x {} designs ({} unit configurations){targets}: {} results to compute ({accuracy} accuracy, {} tool runs), {} from the cache{}",
            state.datapaths.len(),
            options.selected_designs().count(),
            options.units().len(),
            accuracy + state.tasks.len(),
            state.tasks.len(),
            state.cached_count(),
            match estimate_seconds(&cache, &state.tasks, options.tool_runs()) {
                Some((s, n)) => format!(
                    "; about {:.0} min of tool time (scaled from {n} earlier runs in the cache)",
                    s / 60.0
                ),
                None if state.tasks.is_empty() => String::new(),
                None => "; no earlier runs in the cache to estimate the time from".into(),
            }
        );
    }
    let started = Instant::now();
    let terminal = options.progress && std::io::stderr().is_terminal();
    let bar = if terminal {
        let bar = indicatif::ProgressBar::new((state.accuracy.len() + state.tasks.len()) as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut computed = 0usize;

    // Accuracy, one job at a time (each uses every core).
    for i in 0..state.accuracy.len() {
        let job = &state.accuracy[i];
        bar.set_message(match job.unit {
            Some(u) => format!("accuracy unit {} W={}", u.name(), job.dp.config.bits),
            None => format!("accuracy W={}", job.dp.config.bits),
        });
        if job.result.is_err() {
            state.compute_accuracy(i, options)?;
            computed += 1;
        }
        bar.inc(1);
    }

    // Synthesis, place and route, simulation: `jobs` at a time.
    let tasks = std::mem::take(&mut state.tasks);
    let results: Mutex<Vec<(DoneKey, Done)>> = Mutex::new(Vec::new());
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let jobs = options.jobs.max(1).min(tasks.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(task) = tasks.get(i) else { break };
                    let design = design_stem(&task.design, task.unit);
                    let what = match task.job {
                        Job::Synth(f) => format!("{design} W={} {}", task.bits, f.name()),
                        Job::Sim => format!("{design} W={} verilator", task.bits),
                    };
                    bar.set_message(what.clone());
                    let result = execute(task, options);
                    results
                        .lock()
                        .expect("no panic while holding the lock")
                        .push((
                            (task.bits, task.design.clone(), task.unit, task.job),
                            result,
                        ));
                    bar.inc(1);
                    let n = finished.fetch_add(1, Ordering::SeqCst) + 1;
                    if !terminal && options.progress {
                        let elapsed = started.elapsed().as_secs_f64();
                        let left = elapsed / n as f64 * (tasks.len() - n) as f64;
                        eprintln!(
                            "sweep: {n}/{} done ({what}), {:.0} s elapsed, about {:.0} s left",
                            tasks.len(),
                            elapsed,
                            left
                        );
                    }
                }
            });
        }
    });
    computed += tasks.len();
    for (key, result) in results.into_inner().expect("threads joined") {
        state.done.insert(key, (result, false));
    }
    bar.finish_and_clear();
    state.assemble(options, computed)
}

/// What one row is made from.
struct RowSource<'a> {
    /// The datapath the row's accuracy was measured on (its hash is the row's).
    measured: &'a Datapath,
    /// The same scheduled for the row's target (the unit's latency and table).
    scheduled: &'a Datapath,
    design: &'a str,
    unit: UnitChoice,
    flow: Flow,
    /// (accuracy, ρ_q, model evaluations per second), when measured.
    accuracy: Option<(&'a Accuracy, Option<&'a EnergyRecord>, f64)>,
    cost: Option<&'a Cost>,
    sim: Option<&'a SimCost>,
}

/// The row of a unit configuration that was not built at this width on this target.
fn not_built_row(dp: &Datapath, unit: UnitChoice, flow: Flow, reason: &str) -> Row {
    Row {
        bits: dp.config.bits,
        design: "unit".into(),
        target: flow.target.name().into(),
        flow: flow.name(),
        form: dp.config.form.name().into(),
        reciprocal: Some(unit.reciprocal.name().into()),
        output: Some(unit.output.name().into()),
        not_built: Some(reason.to_string()),
        note: format!("not built: {reason}"),
        ..Row::default()
    }
}

fn make_row(src: &RowSource, options: &SweepOptions) -> Row {
    let (dp, design, flow, cost, sim) = (src.measured, src.design, src.flow, src.cost, src.sim);
    let mut notes: Vec<String> = Vec::new();
    let accuracy = src.accuracy.map(|a| a.0);
    let evals = src.accuracy.map(|a| a.2);
    let lobe = Baseline::parse(design).is_none_or(Baseline::computes_lobe);
    if design != "unit" && !src.unit.is_default() {
        notes.push(format!(
            "{} output: correctly rounded (≤ ½ ulp), checked against the exact rounding by the tests, not measured here",
            src.unit.output.name()
        ));
    } else if lobe && accuracy.is_none() {
        notes.push("accuracy missing: its job has not run (see --plan)".into());
    }
    let latency = design_latency(src.scheduled, design);
    let (reciprocal, output) = design_choice(src.unit, design);
    let unit = reciprocal.is_some();
    let mut row = Row {
        bits: dp.config.bits,
        design: design.into(),
        target: flow.target.name().into(),
        flow: flow.name(),
        form: dp.config.form.name().into(),
        reciprocal: reciprocal.map(|r| r.name().into()),
        output: Some(output.name().into()),
        config_hash: dp.hash.clone(),
        latency_cycles: latency,
        model_evals_per_s: evals,
        ..Row::default()
    };
    if let Some(a) = accuracy {
        row.accuracy_mode = Some(a.mode.clone());
        row.inputs_checked = Some(a.inputs);
        row.failures = Some(a.failures);
        row.max_err_ulps = Some(a.max_ulps);
        row.rms_err_ulps = Some(a.rms_ulps);
        row.max_err_abs = Some(a.max_abs);
        row.rms_err_abs = Some(a.rms_abs);
        row.correct_bits = Some(if a.max_abs > 0.0 {
            -a.max_abs.log2()
        } else {
            f64::from(dp.config.bits) + 1.0
        });
        row.peak_rel_err = Some(a.peak_rel);
        if let Some(wi) = &a.worst {
            row.worst_c = Some(wi.c);
            row.worst_n = Some(wi.n);
            row.worst_coef = Some(wi.coef);
        }
    }
    if unit {
        let table = src.scheduled;
        row.table_rom_bits = Some(table.table_bits_total());
        match src.accuracy.and_then(|a| a.1) {
            Some(e) => {
                row.rho_n_count = Some(e.n_count);
                row.rho_n_sampled = Some(e.sampled);
                row.rho_unit_min = Some(e.unit_min.0);
                row.rho_unit_max = Some(e.unit_max.0);
                row.rho_fit_min = Some(e.fit_min.0);
                row.rho_fit_max = Some(e.fit_max.0);
                row.rho_fit_max_n = Some(e.fit_max.1);
                row.rho_continuous_max = Some(e.continuous_max.0);
            }
            None if accuracy.is_some() => notes.push(format!(
                "rho_q not computed above W={ENERGY_MAX_BITS} (2^W evaluations per pass per n)"
            )),
            None => {}
        }
    }
    match cost {
        Some(c) => {
            if let Some(s) = &c.synth {
                let gates = flow.target.is_gates();
                if !gates {
                    row.luts = Some(s.unit.luts);
                    row.lut4 = Some(s.unit.lut4);
                    row.carries = Some(s.unit.carries);
                    row.dsps = Some(s.unit.dsps);
                    row.brams = Some(s.unit.ram_blocks);
                    row.ram_bits = Some(s.unit.ram_bits);
                }
                row.ffs = Some(s.unit.ffs);
                row.gates = s.unit.gates;
                row.nand2_eq = s.unit.nand2_eq;
                row.depth = s.unit.depth;
                row.yosys_s = Some(s.yosys_seconds);
                row.tools = Some(s.tools.join(", "));
                // Checked against the seeds asked for: a cached report missing one says so.
                let checked = s
                    .timing
                    .as_ref()
                    .map(|t| t.checked(&synth::pnr_seeds(options.pnr_seeds)));
                row.fits = Some(checked.as_ref().map_or(s.misfit.is_none(), |t| t.fits));
                if let Some(why) = &s.misfit
                    && s.timing.is_none()
                {
                    notes.push(why.clone());
                }
                match &checked {
                    Some(t) => {
                        row.logic_cells = t.logic_cells;
                        row.pnr_s = Some(t.seconds);
                        row.fmax_mhz = t.fmax_mhz;
                        row.fmax_min_mhz = t.fmax_min_mhz;
                        row.fmax_max_mhz = t.fmax_max_mhz;
                        row.fmax_seeds =
                            Some(synth::seed_fmax_list(&t.seeds)).filter(|s| !s.is_empty());
                        row.critical_path = t.critical_path.clone();
                        if let Some(f) = t.fmax_mhz {
                            row.ns_per_result = Some(1000.0 / f);
                            row.latency_ns = Some(1000.0 / f * f64::from(latency));
                        }
                        if !t.note.is_empty() {
                            notes.push(t.note.clone());
                        }
                    }
                    None if gates => {}
                    None => notes.push("no place and route (--no-pnr): no Fmax".into()),
                }
            }
            if let Some(e) = &c.synth_error {
                notes.push(format!("synthesis: {e}"));
            }
        }
        None if !options.synth => notes.push("no --synth: hardware cost not measured".into()),
        None => notes.push("hardware cost missing: its job has not run (see --plan)".into()),
    }
    if let Some(s) = sim {
        if let Some(r) = &s.sim {
            row.verilator_build_s = Some(r.build_seconds);
            row.vectors_per_s = Some(r.vectors_per_second);
        }
        if let Some(e) = &s.sim_error {
            notes.push(format!("simulation: {e}"));
        }
    } else if options.synth && tools::find_tool("verilator").is_none() {
        notes.push("verilator not installed: no simulation rate".into());
    }
    row.note = notes.join("; ");
    row
}

fn csv_field(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.clone()
            }
        }
        other => other.to_string(),
    }
}

/// The CSV text of rows: the format version, then [`row::columns`] — the [`Row`] type's fields.
pub fn to_csv(rows: &[Row]) -> String {
    let names: Vec<String> = row::columns().into_iter().map(|(n, _)| n).collect();
    let mut text = format!("{},{}\n", row::CSV_VERSION_COLUMN, names.join(","));
    for r in rows {
        let fields: Vec<String> = crate::formats::ordered_fields(r)
            .iter()
            .map(|(_, v)| csv_field(v))
            .collect();
        text += &format!("{},{}\n", row::CSV_VERSION, fields.join(","));
    }
    text
}

/// One element of `rows` in `sweep.json`: a [`Row`] and where it came from.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct JsonRow {
    /// The row, as `sweep.csv` holds it.
    #[serde(flatten)]
    pub row: Row,
    /// True when the row was loaded from the cache.
    pub from_cache: bool,
}

/// One column of `sweep.csv`, as `sweep.json` describes it.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct ColumnInfo {
    /// The column's name.
    pub name: String,
    /// What it holds.
    pub meaning: String,
}

/// The options a sweep ran with, as `sweep.json` records them.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct OptionsInfo {
    /// The widths.
    pub bits: Vec<u32>,
    /// The lobe's form.
    pub form: &'static str,
    /// The largest exponent.
    pub n_max: u32,
    /// Whether synthesis ran.
    pub synth: bool,
    /// The widest W checked exhaustively.
    pub exhaustive_max_bits: u32,
    /// Random inputs above that width.
    pub random_inputs: u64,
    /// Their seed.
    pub seed: u64,
    /// Placement seeds of each place and route (seeds 1..=N; Fmax is their median).
    pub pnr_seeds: u32,
    /// Cycles of the simulation-rate run.
    pub sim_cycles: u64,
    /// The widest W whose energy is checked.
    pub energy_max_bits: u32,
    /// The reciprocal methods swept.
    pub reciprocals: Vec<Reciprocal>,
    /// The output formats swept.
    pub outputs: Vec<OutputFormat>,
}

/// `sweep.json`: the rows, their columns, the options, tools and accuracy details.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema)]
pub struct SweepFile {
    /// The CSV's columns and their meanings.
    pub columns: Vec<ColumnInfo>,
    /// The options.
    pub options: OptionsInfo,
    /// The synthesis flow's version.
    pub flow: &'static str,
    /// The tools and their versions.
    pub tools: String,
    /// The rows.
    pub rows: Vec<JsonRow>,
    /// Per-width accuracy details.
    pub widths: Vec<WidthAccuracy>,
    /// The accuracy of every other unit configuration measured.
    pub unit_accuracy: Vec<UnitAccuracy>,
}

impl crate::formats::PublicFormat for SweepFile {
    const NAME: &'static str = "sweep";
    // Version 2 named itself with `"schema": "schlick-rtl sweep v2"`. Version 4: rows with the
    // Fmax spread over seeds and the pipelined divide in each float output format, options
    // with `pnr_seeds`; the configurations' `reciprocal` takes multipartite and poly.
    const VERSION: u32 = 4;
}

fn write_outputs(
    options: &SweepOptions,
    summary: &SweepSummary,
    tool_versions: &str,
) -> Result<(), String> {
    let out = &options.out;
    let err = |e: std::io::Error| e.to_string();
    write_atomic(&out.join("sweep.csv"), to_csv(&summary.rows).as_bytes()).map_err(err)?;
    let file = SweepFile {
        columns: row::columns()
            .into_iter()
            .map(|(name, meaning)| ColumnInfo { name, meaning })
            .collect(),
        options: OptionsInfo {
            bits: options.bits.clone(),
            form: options.form.name(),
            n_max: options.n_max,
            synth: options.synth,
            exhaustive_max_bits: options.exhaustive_max_bits,
            random_inputs: options.random_inputs,
            seed: options.seed,
            pnr_seeds: options.pnr_seeds,
            sim_cycles: options.sim_cycles,
            energy_max_bits: ENERGY_MAX_BITS,
            reciprocals: options.reciprocals.clone(),
            outputs: options.outputs.clone(),
        },
        flow: synth::FLOW_VERSION,
        tools: tool_versions.to_string(),
        rows: summary
            .rows
            .iter()
            .zip(&summary.from_cache)
            .map(|(r, &from_cache)| JsonRow {
                row: r.clone(),
                from_cache,
            })
            .collect(),
        widths: summary.widths.clone(),
        unit_accuracy: summary.units.clone(),
    };
    let text =
        serde_json::to_vec_pretty(&crate::formats::versioned(&file)).map_err(|e| e.to_string())?;
    write_atomic(&out.join("sweep.json"), &text).map_err(err)?;
    let plots = crate::sweep::plots::write_all(&summary.rows, out)?;
    let report = report_markdown(options, summary, &plots, tool_versions);
    write_atomic(&out.join("report.md"), report.as_bytes()).map_err(err)?;
    Ok(())
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn fmt_count(v: Option<u64>) -> String {
    v.map_or("–".into(), |x| x.to_string())
}

/// `report.md`: per target the W = 16 (or widest ≤ 16) comparison, the tables, the lost bits,
/// the longest tool runs, and the plots.
pub fn report_markdown(
    options: &SweepOptions,
    summary: &SweepSummary,
    plots: &crate::sweep::plots::PlotFiles,
    tool_versions: &str,
) -> String {
    let rows = &summary.rows;
    let mut md = String::new();
    md += "# Bit-width sweep\n\n";
    md += &format!(
        "Form `{}`, n ∈ [1, {}], widths {}, targets {}. Accuracy is exhaustive (every c code × every integer n, each n with the unit's coefficient) up to W = {}, above that {} random inputs plus the hard cases of docs/math.md. Hardware: Yosys per target, nextpnr inside a registered-I/O wrapper (so the design itself is timed), {}; the gate-level proxy is the design alone. {}\n\n",
        options.form.name(),
        options.n_max,
        describe_bits(&options.bits),
        options
            .flows()
            .iter()
            .map(|f| format!("`{}` ({})", f.name(), f.target.device()))
            .collect::<Vec<_>>()
            .join(", "),
        options.exhaustive_max_bits,
        options.random_inputs,
        seeds_phrase(options.pnr_seeds),
        if tool_versions.is_empty() {
            "No --synth: hardware columns are empty.".to_string()
        } else {
            format!("Tools: {tool_versions}.")
        }
    );
    md += &format!(
        "Unit configurations (reciprocal/output): {}. Errors are in units of each output format's faithful bound (fixed point: 2^−W; a float: one ulp of the exact value's binade). The baselines (naive and pipelined divide, naive square, multiplier) divide or multiply without a reciprocal unit and are fixed point, except the pipelined divide, which is also built in each float output format swept (the same exact quotient, correctly rounded in that format) and is what a unit of that format is compared with.\n\n",
        options
            .units()
            .iter()
            .map(|u| format!("`{}`", u.name()))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let head = options
        .bits
        .iter()
        .copied()
        .filter(|&w| w <= 16)
        .max()
        .or(options.bits.first().copied());
    if let Some(hw) = head {
        for flow in options.flows() {
            md += &headline(rows, hw, &flow.name());
        }
    }
    if options.selected_designs().any(|d| d == "unit") {
        md += &best::markdown(rows);
    }
    for flow in options.flows() {
        let name = flow.name();
        md += &format!("## The generated unit on `{name}`, per width\n\n");
        md += "| W | reciprocal | output | latency | max err (ulp) | RMS (ulp) | correct bits | ρ_q unit [min, max] | ρ_q fit max (n) | LUTs | FFs | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns | critical path |\n";
        md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for r in rows.iter().filter(|r| r.design == "unit" && r.flow == name) {
            let (recip, out) = (
                r.reciprocal.as_deref().unwrap_or("–"),
                r.output.as_deref().unwrap_or("–"),
            );
            if let Some(why) = &r.not_built {
                md += &format!(
                    "| {} | {recip} | {out} | not built: {} ||||||||||||||||\n",
                    r.bits,
                    why.replace('|', "/")
                );
                continue;
            }
            md += &format!(
                "| {} | {recip} | {out} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.bits,
                r.latency_cycles,
                fmt_opt(r.max_err_ulps, 3),
                fmt_opt(r.rms_err_ulps, 3),
                fmt_opt(r.correct_bits, 2),
                match (r.rho_unit_min, r.rho_unit_max) {
                    (Some(a), Some(b)) => format!(
                        "[{a:.6}, {b:.6}]{}",
                        if r.rho_n_sampled == Some(true) {
                            " (sampled n)"
                        } else {
                            ""
                        }
                    ),
                    _ => "not computed".into(),
                },
                match (r.rho_fit_max, r.rho_fit_max_n) {
                    (Some(a), Some(n)) => format!("{a:.4} ({n})"),
                    _ => "–".into(),
                },
                fmt_count(r.luts),
                fmt_count(r.ffs),
                fmt_count(r.dsps),
                fmt_count(r.brams),
                fmt_opt(r.nand2_eq, 0),
                fmt_count(r.depth.map(u64::from)),
                fmt_fits(r.fits),
                fmt_fmax(r),
                fmt_opt(r.latency_ns, 1),
                r.critical_path.as_deref().unwrap_or("–").replace('|', "/"),
            );
        }
        md += "\n";
    }
    md += "## All designs\n\n";
    md += "| W | flow | design | reciprocal | output | latency | max err (ulp) | failures | LUTs | LUT4 | FFs | carries | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns | Yosys s | nextpnr s | Verilator build s | vectors/s | note |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.bits,
            r.flow,
            r.design,
            r.reciprocal.as_deref().unwrap_or("–"),
            r.output.as_deref().unwrap_or("–"),
            if r.not_built.is_some() {
                "–".into()
            } else {
                r.latency_cycles.to_string()
            },
            fmt_opt(r.max_err_ulps, 3),
            fmt_count(r.failures),
            fmt_count(r.luts),
            fmt_count(r.lut4),
            fmt_count(r.ffs),
            fmt_count(r.carries),
            fmt_count(r.dsps),
            fmt_count(r.brams),
            fmt_opt(r.nand2_eq, 0),
            fmt_count(r.depth.map(u64::from)),
            fmt_fits(r.fits),
            fmt_fmax(r),
            fmt_opt(r.latency_ns, 1),
            fmt_opt(r.yosys_s, 1),
            fmt_opt(r.pnr_s, 1),
            fmt_opt(r.verilator_build_s, 1),
            r.vectors_per_s.map_or("–".into(), |v| format!("{v:.3e}")),
            r.note.replace('|', "/"),
        );
    }
    md += "\n## Bits the naive square loses\n\n";
    md += "Largest error over c (ulps) at each n, with the same coefficient loaded in every design; lost bits = log2 of the naive square's error (0 below one ulp), beside a first-order upper bound (`baselines::lost_bits_model`, evaluated with the worst-case rounding error of c² at every c; the measured loss is smaller).\n\n";
    md += "| W | n | unit (ulp) | naive divide (ulp) | naive square (ulp) | lost bits | bound |\n|---|---|---|---|---|---|---|\n";
    for w in &summary.widths {
        for l in &w.lost_bits {
            md += &format!(
                "| {} | {} | {:.3} | {:.3} | {:.1} | {:.1} | {:.1} |\n",
                w.bits,
                l.n,
                l.unit_ulps,
                l.divide_ulps,
                l.square_ulps,
                l.square_lost_bits,
                l.model_lost_bits
            );
        }
    }
    if !summary.longest.is_empty() {
        md += "\n## Longest tool runs\n\n| seconds | run |\n|---|---|\n";
        for (s, what) in &summary.longest {
            md += &format!("| {s:.0} | {what} |\n");
        }
    }
    md += "\n## Plots\n\n";
    for (title, file) in &plots.files {
        md += &format!("### {title}\n\n![{title}]({file})\n\n");
    }
    if !plots.note.is_empty() {
        md += &format!("{}\n\n", plots.note);
    }
    md += "## How it was measured\n\n";
    md += "* `correct bits` = −log2(largest absolute error); a faithful W-bit output has at least W.\n";
    md += "* ρ_q over n ∈ [1, 1000]: every n up to the exhaustive width; above it a sample of n (the unit's coefficient costs 2^W evaluations per bisection pass per n), none above W = 24. The fit's coefficient is `coef_fit(n)` rounded toward zero into the same format.\n";
    md += "* Resource counts are the design alone (it keeps its hierarchy inside the wrapper); `logic cells` and Fmax are for the placed wrapper. `LUTs` are LUT4 sites: on ECP5 a CCU2C adder cell takes two, so LUTs = LUT4 + 2 × CCU2C. A design that needs more of any resource than the device has is reported as not fitting and not placed.\n";
    md += &format!(
        "* `gates`: Yosys `synth -flatten` and ABC mapped to AND, NAND, OR, NOR, XOR, XNOR, MUX (and NOT); NAND2 equivalents: {}, D flip-flop {}, each enable +{:.2}, each synchronous set/reset +{:.2}; depth = gate levels of the longest path between registers or ports (`ltp -noff`). A proxy for an ASIC, not a sign-off figure.\n",
        crate::eda::target::NAND2_WEIGHTS
            .iter()
            .map(|(g, w)| format!("{g} {w:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        crate::eda::target::NAND2_DFF,
        7.0 / 3.0,
        4.0 / 3.0
    );
    md += "* Verilator: `--cc --exe --build -O3`, a generic harness applying one pseudo-random vector per clock; vectors/s is its simulation rate. Model evals/s: one core, 4096 inputs in a loop.\n";
    md += "* The naive divide and naive square are two-stage pipelines (products, then one combinational `/` and saturation); the pipelined divide feeds the same products into a restoring divider with one quotient bit per stage (latency output bits + 2); the multiplier registers its inputs and its product (on a DSP target one DSP multiplier: the Fmax ceiling).\n";
    md
}

/// How the report names the Fmax figures of `count` placement seeds.
fn seeds_phrase(count: u32) -> String {
    match count {
        1 => "placement seed 1 alone (Fmax is that one placement's)".into(),
        n => format!(
            "placement seeds 1..={n}: Fmax is their median, ratios are ratios of medians, and the min–max over the seeds is given beside"
        ),
    }
}

/// A median Fmax with its spread over the seeds: `66.4 (62.5–71.0)`.
fn fmt_fmax(r: &Row) -> String {
    match (r.fmax_mhz, r.fmax_min_mhz, r.fmax_max_mhz) {
        (Some(f), Some(lo), Some(hi)) if lo < hi => format!("{f:.1} ({lo:.1}–{hi:.1})"),
        (f, _, _) => fmt_opt(f, 1),
    }
}

fn fmt_fits(v: Option<bool>) -> String {
    v.map_or("–".into(), |f| if f { "yes" } else { "no" }.to_string())
}

fn describe_bits(bits: &[u32]) -> String {
    match (bits.first(), bits.last()) {
        (Some(a), Some(b)) if bits.len() as u32 == b - a + 1 => format!("{a}..={b}"),
        _ => bits
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => Some(a / b),
        _ => None,
    }
}

/// The comparison at width `w` on one flow: every design side by side (each unit
/// configuration on a line of its own when several are swept) and, per built unit
/// configuration, the ratios the goals name.
fn headline(rows: &[Row], w: u32, flow: &str) -> String {
    let here: Vec<&Row> = rows
        .iter()
        .filter(|r| r.bits == w && r.flow == flow)
        .collect();
    // A baseline in one output format (the pipelined divide is also swept in each float one).
    let at_in = |design: &str, output: &str| {
        here.iter()
            .copied()
            .find(|r| r.design == design && r.output.as_deref().unwrap_or("fixed") == output)
    };
    let at = |design: &str| at_in(design, "fixed");
    let units: Vec<&Row> = here
        .iter()
        .copied()
        .filter(|r| r.design == "unit")
        .collect();
    let several = units.len() > 1;
    let label = |r: &Row| {
        let output = r.output.as_deref().unwrap_or("fixed");
        if r.design == "unit" && several {
            format!("unit {}", best::config_name(r))
        } else if r.design != "unit" && output != "fixed" {
            format!("{} ({output})", r.design)
        } else {
            r.design.clone()
        }
    };
    let mut md = format!("## At W = {w} on `{flow}`\n\n");
    md += "| design | latency | max err (ulp) | LUTs | FFs | DSPs | BRAMs | NAND2 eq. | depth | fits | Fmax MHz | latency ns |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for d in DESIGNS {
        for r in here.iter().filter(|r| r.design == d) {
            if let Some(why) = &r.not_built {
                md += &format!(
                    "| {} | not built: {} |||||||||||\n",
                    label(r),
                    why.replace('|', "/")
                );
                continue;
            }
            md += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                label(r),
                r.latency_cycles,
                fmt_opt(r.max_err_ulps, 3),
                fmt_count(r.luts),
                fmt_count(r.ffs),
                fmt_count(r.dsps),
                fmt_count(r.brams),
                fmt_opt(r.nand2_eq, 0),
                fmt_count(r.depth.map(u64::from)),
                fmt_fits(r.fits),
                fmt_fmax(r),
                fmt_opt(r.latency_ns, 1),
            );
        }
    }
    md += "\n";
    let gates = here.iter().any(|r| r.target == "gates");
    let area = |r: Option<&Row>| {
        r.and_then(|r| {
            if gates {
                r.nand2_eq
            } else {
                r.luts.map(|x| x as f64)
            }
        })
    };
    let what = if gates { "NAND2 eq." } else { "LUTs" };
    let f = |r: Option<&Row>| r.and_then(|r| r.fmax_mhz);
    for &u in units.iter().filter(|r| r.not_built.is_none()) {
        let name = label(u);
        // The pipelined divide of the unit's own output format; the naive divide is fixed.
        let own = u.output.as_deref().unwrap_or("fixed");
        for (base, goal) in [("pipelined_divide", Some(0.25)), ("naive_divide", None)] {
            let output = if base == "pipelined_divide" {
                own
            } else {
                "fixed"
            };
            let Some(b) = at_in(base, output) else {
                continue;
            };
            if let Some(x) = ratio(area(Some(u)), area(Some(b))) {
                let base = label(b);
                md += &format!(
                    "* {what}: {name} / {base} = **{x:.2}**{}.\n",
                    goal.map_or(String::new(), |g| format!(
                        " (goal ≤ {g}: {})",
                        if x <= g { "met" } else { "not met" }
                    ))
                );
            }
        }
        if let Some(x) = ratio(f(Some(u)), f(at("multiplier"))) {
            md += &format!(
                "* Fmax (median over the seeds): {name} {} MHz vs lone {w}×{w} multiplier {} MHz: ratio **{x:.2}**.\n",
                fmt_fmax(u),
                at("multiplier").map_or("–".into(), fmt_fmax),
            );
        } else if !gates {
            let why = std::iter::once(u)
                .chain(at("multiplier"))
                .filter(|r| r.fmax_mhz.is_none())
                .map(|r| format!("{}: {}", label(r), r.note))
                .collect::<Vec<_>>()
                .join("; ");
            md += &format!("* Fmax ratio {name} / multiplier: no figure ({why}).\n");
        }
        if let Some(cp) = u.critical_path.as_deref() {
            md += &format!("* The critical path of {name} (nextpnr): `{cp}`.\n");
        }
        if let Some(d) = at("pipelined_divide") {
            md += &format!(
                "* Accuracy: {name} max {} ulp ({} failures), pipelined divide max {} ulp ({} failures).\n",
                fmt_opt(u.max_err_ulps, 3),
                fmt_count(u.failures),
                fmt_opt(d.max_err_ulps, 3),
                fmt_count(d.failures),
            );
        }
    }
    md += "\n";
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_quote("--bits"), "--bits");
        assert_eq!(shell_quote("/a/b-c_d.json"), "/a/b-c_d.json");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), "'it'\\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn wall_time_is_the_total_spread_but_never_below_the_longest_job() {
        let e = PlanEstimate {
            synth_jobs: 10,
            estimated_jobs: 10,
            total_seconds: 10_000.0,
            longest_seconds: 900.0,
            longest_job: "x".into(),
        };
        assert_eq!(e.wall_seconds(1), 10_000.0);
        assert_eq!(e.wall_seconds(4), 2_500.0);
        assert_eq!(e.wall_seconds(100), 900.0);
        assert_eq!(e.wall_seconds(0), 10_000.0);
    }

    #[test]
    fn plan_lines_carry_the_configuration_and_the_key() {
        let mut o = SweepOptions::new(vec![8], "/tmp/out");
        o.overrides.set("table_bits=6").unwrap();
        let spec = JobSpec {
            bits: 8,
            design: Some("unit".into()),
            job: Some(Job::Synth(Flow::new(Target::Ecp5))),
            unit: UnitChoice::default(),
            file: "cost-unit-w8-ecp5-0123.json".into(),
        };
        let a = spec.command_args(&o).join(" ");
        for part in [
            "sweep-job --bits 8",
            "--override table_bits=6",
            "--design unit --job synth --target ecp5 --yosys system",
            "--tool-limit 900",
            "--cache-dir /tmp/out/cache --key cost-unit-w8-ecp5-0123.json",
        ] {
            assert!(a.contains(part), "{part}: {a}");
        }
        assert_eq!(spec.describe(), "synth unit W=8 ecp5");
        assert!(!a.contains("--reciprocal") && !a.contains("--output"));

        // Another unit configuration says so, and its accuracy job names the unit.
        let table = UnitChoice {
            reciprocal: Reciprocal::Table,
            output: OutputFormat::Float,
        };
        let spec = JobSpec {
            bits: 8,
            design: Some("unit".into()),
            job: None,
            unit: table,
            file: "accuracy-unit-table-float-w8-0123.json".into(),
        };
        let a = spec.command_args(&o).join(" ");
        assert!(
            a.contains("--reciprocal table --output float --design unit --job accuracy"),
            "{a}"
        );
        assert_eq!(spec.describe(), "accuracy unit table/float W=8");
    }

    #[test]
    fn the_default_unit_keeps_the_cache_keys_of_before() {
        // The multi-hour sweep caches hold entries under these keys: the default configuration
        // (newton/fixed) must keep its datapath hash, so the configuration may not serialize
        // its default reciprocal and output. (This file name is the W = 8 accuracy entry of
        // the sweeps from before the choice existed.)
        let before = "accuracy-w8-c16ca971cfdaa21f.json";
        let dir = tempfile::tempdir().unwrap();
        let mut o = SweepOptions::new(vec![8], dir.path());
        o.progress = false;
        let files = |o: &SweepOptions| -> Vec<String> {
            plan(o).unwrap().into_iter().map(|j| j.file).collect()
        };
        assert_eq!(files(&o), [before]);
        o.reciprocals = vec![Reciprocal::Newton];
        o.outputs = vec![OutputFormat::Fixed];
        assert_eq!(files(&o), [before], "the defaults given explicitly");
        o.reciprocals = vec![Reciprocal::Newton, Reciprocal::Table];
        o.outputs = vec![OutputFormat::Fixed, OutputFormat::Float];
        let all = files(&o);
        assert_eq!(
            all[0], before,
            "other configurations leave the default's key"
        );
        assert!(
            all[1..].iter().all(|f| f.starts_with("accuracy-unit-")),
            "{all:?}"
        );

        let config = o.config(8).unwrap();
        let text = serde_json::to_string(&config).unwrap();
        assert!(
            !text.contains("\"reciprocal\"") && !text.contains("\"output\""),
            "{text}"
        );
        let explicit = config
            .clone()
            .with_unit(Reciprocal::Newton, OutputFormat::Fixed);
        assert_eq!(
            Datapath::new(&explicit).unwrap().hash,
            Datapath::new(&config).unwrap().hash
        );
        let other =
            serde_json::to_string(&config.with_unit(Reciprocal::Table, OutputFormat::Float))
                .unwrap();
        assert!(
            other.contains("\"reciprocal\":\"table\"") && other.contains("\"output\":\"float\"")
        );
    }
}

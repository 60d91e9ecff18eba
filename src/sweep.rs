//! The bit-width sweep: for every width, how accurate the unit is and what that accuracy costs
//! in area and in time, beside the naive designs of [`crate::baselines`].
//!
//! # What is measured
//! * Accuracy (unit, naive divide, naive square) against exact math, [`crate::contract`]'s
//!   statistics: exhaustive over every c code × every integer n up to
//!   [`SweepOptions::exhaustive_max_bits`] (each n with the unit's coefficient,
//!   [`energy::unit_coefficient`]); above, the hard cases of SPEC §6 plus
//!   [`SweepOptions::random_inputs`] random inputs. The baselines see exactly the same inputs.
//! * ρ_q over n ∈ [1, 1000] with the unit's coefficient and with the article's fit
//!   ([`reference::coef_fit`] rounded toward zero). The unit's coefficient costs 2^W model
//!   evaluations per bisection pass per n, so above the exhaustive limit n is sampled (see
//!   [`energy_plan`]) and above [`ENERGY_MAX_BITS`] ρ_q is not computed; the JSON says which.
//! * Cost: latency, Yosys cells, nextpnr Fmax on the HX8K, ns per result and latency in ns,
//!   Verilator build time and vectors/s ([`crate::synth`]), model evaluations per second.
//!
//! # Resuming
//! Every result is cached under `OUT/cache/` in a file whose name carries a SHA-256 key of
//! everything it depends on (the datapath hash, the design's Verilog, the flow and the sweep
//! options). A rerun loads what matches and recomputes only what changed.

use crate::baselines::{self, Baseline};
use crate::contract::{self, ErrorStats, Input, Worst, check_codes, check_inputs, model_eval};
use crate::datapath::{Config, Datapath, Overrides};
use crate::energy;
use crate::error::InputError;
use crate::model::Trace;
use crate::reference::{self, Form};
use crate::synth::{self, Design, SimReport, SynthOptions, SynthReport};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Format name written in `sweep.json`; part of every cache key.
pub const SCHEMA: &str = "schlick-rtl sweep v1";
/// Widest W for which ρ_q is computed at all (the unit's coefficient needs 2^W evaluations per
/// pass per n).
pub const ENERGY_MAX_BITS: u32 = 24;
/// The exponents at which the naive square's lost bits are tabulated.
pub const LOST_BITS_N: [u32; 12] = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1000, 1023];
/// Largest n of the ρ_q range (SPEC §5).
pub const RHO_N_MAX: u32 = 1000;

/// The designs of a sweep row, in report order.
pub const DESIGNS: [&str; 4] = ["unit", "naive_divide", "naive_square", "multiplier"];

/// What to sweep and how.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Widths to sweep.
    pub bits: Vec<u32>,
    /// The lobe's form.
    pub form: Form,
    /// Largest exponent.
    pub n_max: u32,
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
}

impl SweepOptions {
    /// Defaults for `bits` into `out`.
    pub fn new(bits: Vec<u32>, out: impl Into<PathBuf>) -> Self {
        SweepOptions {
            bits,
            form: Form::Integral,
            n_max: 1023,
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
        }
    }

    /// The configuration at width `bits`.
    pub fn config(&self, bits: u32) -> Result<Config, InputError> {
        let config = Config {
            bits,
            form: self.form,
            n_min: 1,
            n_max: self.n_max,
            n_frac: 0,
            overrides: self.overrides.clone(),
        };
        config.validate()?;
        Ok(config)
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
    for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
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
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Accuracy {
    /// `exhaustive` or `sampled`.
    pub mode: String,
    /// Inputs checked.
    pub inputs: u64,
    /// Inputs with an error above 1 ulp.
    pub failures: u64,
    /// Outputs clamped at the maximum.
    pub saturated: u64,
    /// Largest error in output ulps.
    pub max_ulps: f64,
    /// RMS error in output ulps.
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
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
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
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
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
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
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
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct WidthAccuracy {
    /// W.
    pub bits: u32,
    /// The datapath's configuration hash.
    pub config_hash: String,
    /// Unit, naive divide, naive square.
    pub unit: Accuracy,
    /// Baseline (a).
    pub naive_divide: Accuracy,
    /// Baseline (b).
    pub naive_square: Accuracy,
    /// ρ_q (None above [`ENERGY_MAX_BITS`]).
    pub energy: Option<EnergyRecord>,
    /// Lost bits per exponent.
    pub lost_bits: Vec<LostBits>,
    /// Model evaluations per second on one core: unit, naive divide, naive square.
    pub evals_per_second: [f64; 3],
    /// Seconds this width's accuracy took.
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

fn to_accuracy(dp: &Datapath, mode: &str, s: &ErrorStats, peak: (f64, f64)) -> Accuracy {
    let ulp = (-(dp.out.frac_bits as f64)).exp2();
    Accuracy {
        mode: mode.into(),
        inputs: s.inputs,
        failures: s.failures,
        saturated: s.saturated,
        max_ulps: s.max_ulps,
        rms_ulps: s.rms_ulps(),
        max_abs: s.max_ulps * ulp,
        rms_abs: s.rms_ulps() * ulp,
        peak_rel: peak.0,
        peak_rel_n: peak.1,
        worst: s.worst.as_ref().map(|w| worst_input(dp, w)),
    }
}

/// Relative error at c = 1 for one exponent and coefficient.
fn peak_rel(dp: &Datapath, n: u64, coef: u64, eval: &impl Fn(&Datapath, Input) -> Trace) -> f64 {
    let input = Input {
        c: 1u64 << dp.config.bits,
        n,
        coef,
    };
    let exact = contract::exact_output(dp, input);
    let model = dp.out.value(eval(dp, input).out);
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
            acc ^= std::hint::black_box(eval(dp, std::hint::black_box(input))).out;
        }
        count += inputs.len() as u64;
    }
    std::hint::black_box(acc);
    count as f64 / start.elapsed().as_secs_f64()
}

/// Measures the accuracy side of one width (see the module documentation).
pub fn measure_accuracy(dp: &Datapath, options: &SweepOptions) -> WidthAccuracy {
    let start = Instant::now();
    let w = dp.config.bits;
    let divide = baselines::evaluator(dp, Baseline::NaiveDivide);
    let square = baselines::evaluator(dp, Baseline::NaiveSquare);
    let exhaustive = w <= options.exhaustive_max_bits;
    let plan = energy_plan(w, options.exhaustive_max_bits, dp.config.n_max);
    let mut stats = [ErrorStats::default(); 3];
    let mut peaks = [(0.0f64, 0.0f64); 3];
    let mut rho_unit = Vec::new();
    let mut rho_fit = Vec::new();
    let mut rho_cont = Vec::new();
    let mut lost = Vec::new();
    let lost_ns: Vec<u32> = LOST_BITS_N
        .iter()
        .copied()
        .filter(|&n| n <= dp.config.n_max)
        .collect();
    let record_peak = |peaks: &mut [(f64, f64); 3], n: u64, coef: u64| {
        let values = [
            peak_rel(dp, n, coef, &model_eval),
            peak_rel(dp, n, coef, &divide),
            peak_rel(dp, n, coef, &square),
        ];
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
            let per = [
                check_codes(dp, n as u64, coef, &model_eval),
                check_codes(dp, n as u64, coef, &divide),
                check_codes(dp, n as u64, coef, &square),
            ];
            record_peak(&mut peaks, n as u64, coef);
            if lost_ns.contains(&n) {
                lost.push(lost_bits_row(dp, n, coef, &per));
            }
            for (s, p) in stats.iter_mut().zip(per) {
                *s = s.merge(p);
            }
        }
    } else {
        let mut inputs = contract::hard_cases(dp);
        let hard = inputs.len();
        inputs.extend(contract::random_inputs(
            dp,
            options.random_inputs,
            options.seed,
        ));
        let _ = hard;
        for chunk in inputs.chunks(1 << 20) {
            stats[0] = stats[0].merge(check_inputs(dp, chunk, &model_eval));
            stats[1] = stats[1].merge(check_inputs(dp, chunk, &divide));
            stats[2] = stats[2].merge(check_inputs(dp, chunk, &square));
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
                check_inputs(dp, &codes, &model_eval),
                check_inputs(dp, &codes, &divide),
                check_inputs(dp, &codes, &square),
            ];
            lost.push(lost_bits_row(dp, n, coef, &per));
        }
    }
    let mode = if exhaustive { "exhaustive" } else { "sampled" };
    let energy = plan
        .map(|(ns, sampled)| summarize_energy(ns.len(), sampled, &rho_unit, &rho_fit, &rho_cont));
    let bench_inputs = contract::random_inputs(dp, 4096, options.seed.wrapping_add(7));
    WidthAccuracy {
        bits: w,
        config_hash: dp.hash.clone(),
        unit: to_accuracy(dp, mode, &stats[0], peaks[0]),
        naive_divide: to_accuracy(dp, mode, &stats[1], peaks[1]),
        naive_square: to_accuracy(dp, mode, &stats[2], peaks[2]),
        energy,
        lost_bits: lost,
        evals_per_second: [
            evals_per_second(dp, &bench_inputs, &model_eval),
            evals_per_second(dp, &bench_inputs, &divide),
            evals_per_second(dp, &bench_inputs, &square),
        ],
        seconds: start.elapsed().as_secs_f64(),
    }
}

fn lost_bits_row(dp: &Datapath, n: u32, coef: u64, per: &[ErrorStats; 3]) -> LostBits {
    let (_, model_lost_bits) =
        baselines::lost_bits_model(dp, n as f64, dp.coef.value(coef as u128));
    LostBits {
        n,
        unit_ulps: per[0].max_ulps,
        divide_ulps: per[1].max_ulps,
        square_ulps: per[2].max_ulps,
        square_lost_bits: per[2].max_ulps.max(1.0).log2(),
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

/// Synthesis, timing and simulation of one design at one width.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Cost {
    /// Yosys (and nextpnr) results.
    pub synth: Option<SynthReport>,
    /// Why synthesis gave no result.
    pub synth_error: Option<String>,
    /// Verilator results.
    pub sim: Option<SimReport>,
    /// Why simulation gave no result.
    pub sim_error: Option<String>,
    /// The design's Verilog digest.
    pub design_digest: String,
    /// The time limit of each tool run, seconds (0 in results written before it was kept).
    #[serde(default)]
    pub tool_limit_s: u64,
}

/// The generated unit's Verilog ([`crate::rtl::generate`] with its default options: the
/// coefficient and n as input ports, normalized).
pub fn unit_design(dp: &Datapath) -> Option<Design> {
    let d = crate::rtl::generate(dp, &crate::rtl::RtlOptions::default());
    Some(Design {
        top: d.top,
        files: d.files,
    })
}

/// Measures one design (Yosys, nextpnr, Verilator) in `dir`.
pub fn measure_cost(
    design: &Design,
    dir: &Path,
    options: &SweepOptions,
    tools: synth::Tools,
) -> Cost {
    let mut cost = Cost {
        design_digest: design.digest(),
        tool_limit_s: options.tool_limit.as_secs(),
        ..Cost::default()
    };
    let synth_options = SynthOptions {
        place_and_route: tools.nextpnr,
        limit: options.tool_limit,
    };
    match synth::synthesize(design, &dir.join("synth"), &synth_options) {
        Ok(r) => cost.synth = Some(r),
        Err(e) => cost.synth_error = Some(e),
    }
    let _ = std::fs::remove_file(dir.join("synth").join("wrap.asc"));
    let _ = std::fs::remove_file(dir.join("synth").join("wrap.json"));
    if tools.verilator {
        let sim_dir = dir.join("sim");
        match synth::ports(design, &sim_dir).and_then(|ports| {
            synth::verilator_bench(
                design,
                &ports,
                &sim_dir,
                options.sim_cycles,
                options.tool_limit,
            )
        }) {
            Ok(s) => cost.sim = Some(s),
            Err(e) => cost.sim_error = Some(e),
        }
    } else {
        cost.sim_error = Some("verilator not installed".into());
    }
    cost
}

/// One line of `sweep.csv` / one element of `rows` in `sweep.json`. See [`COLUMNS`].
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// W.
    pub bits: u32,
    /// `unit`, `naive_divide`, `naive_square` or `multiplier`.
    pub design: String,
    /// The lobe's form.
    pub form: String,
    /// Datapath configuration hash.
    pub config_hash: String,
    /// Pipeline latency in cycles.
    pub latency_cycles: u32,
    /// `exhaustive` or `sampled`.
    pub accuracy_mode: Option<String>,
    /// Inputs checked.
    pub inputs_checked: Option<u64>,
    /// Inputs above 1 ulp.
    pub failures: Option<u64>,
    /// Largest error, ulps.
    pub max_err_ulps: Option<f64>,
    /// RMS error, ulps.
    pub rms_err_ulps: Option<f64>,
    /// Largest absolute error.
    pub max_err_abs: Option<f64>,
    /// RMS absolute error.
    pub rms_err_abs: Option<f64>,
    /// −log2 of the largest absolute error.
    pub correct_bits: Option<f64>,
    /// Largest relative error at c = 1.
    pub peak_rel_err: Option<f64>,
    /// c of the worst input.
    pub worst_c: Option<f64>,
    /// n of the worst input.
    pub worst_n: Option<f64>,
    /// Coefficient of the worst input.
    pub worst_coef: Option<f64>,
    /// Exponents ρ_q was computed at.
    pub rho_n_count: Option<u64>,
    /// Whether those were sampled.
    pub rho_n_sampled: Option<bool>,
    /// Smallest ρ_q with the unit's coefficient.
    pub rho_unit_min: Option<f64>,
    /// Largest ρ_q with the unit's coefficient.
    pub rho_unit_max: Option<f64>,
    /// Smallest ρ_q with the article's fit.
    pub rho_fit_min: Option<f64>,
    /// Largest ρ_q with the article's fit.
    pub rho_fit_max: Option<f64>,
    /// n of the largest ρ_q with the fit.
    pub rho_fit_max_n: Option<f64>,
    /// Largest ρ_q with coef(n) rounded toward zero.
    pub rho_continuous_max: Option<f64>,
    /// SB_LUT4 cells.
    pub luts: Option<u64>,
    /// Flip-flops.
    pub ffs: Option<u64>,
    /// SB_CARRY cells.
    pub carries: Option<u64>,
    /// Block RAM bits (SB_RAM40_4K × 4096).
    pub ram_bits: Option<u64>,
    /// Bits of the reciprocal table (entries × entry width) in the datapath.
    pub table_rom_bits: Option<u64>,
    /// Whether it was placed and routed on the HX8K.
    pub fits_hx8k: Option<bool>,
    /// Logic cells used on the device (wrapper included).
    pub logic_cells: Option<u64>,
    /// Post-route Fmax, MHz.
    pub fmax_mhz: Option<f64>,
    /// 1000 / Fmax: ns per result (one result per clock).
    pub ns_per_result: Option<f64>,
    /// latency × ns per result.
    pub latency_ns: Option<f64>,
    /// Yosys seconds.
    pub yosys_s: Option<f64>,
    /// nextpnr seconds.
    pub pnr_s: Option<f64>,
    /// Verilator build seconds.
    pub verilator_build_s: Option<f64>,
    /// Verilator vectors per second.
    pub vectors_per_s: Option<f64>,
    /// Bit-accurate model evaluations per second (one core).
    pub model_evals_per_s: Option<f64>,
    /// What is missing and why.
    pub note: String,
}

/// Column name and meaning, in CSV order; the CSV header is exactly these names.
pub const COLUMNS: [(&str, &str); 42] = [
    ("bits", "W: input c is UQ1.W, output has W fraction bits"),
    (
        "design",
        "unit (generated), naive_divide (a), naive_square (b), multiplier (c: lone registered WxW)",
    ),
    ("form", "lobe form: integral or printed"),
    (
        "config_hash",
        "datapath configuration hash (Datapath::hash)",
    ),
    ("latency_cycles", "pipeline latency, clock cycles"),
    (
        "accuracy_mode",
        "exhaustive (every c code x every integer n) or sampled (hard cases + random)",
    ),
    ("inputs_checked", "inputs compared against exact math"),
    ("failures", "inputs with error above 1 ulp"),
    (
        "max_err_ulps",
        "largest |model - exact| in output ulps (2^-W)",
    ),
    ("rms_err_ulps", "RMS error in output ulps"),
    ("max_err_abs", "largest absolute error"),
    ("rms_err_abs", "RMS absolute error"),
    (
        "correct_bits",
        "-log2(max_err_abs): fraction bits that are right",
    ),
    ("peak_rel_err", "largest relative error at the peak c = 1"),
    ("worst_c", "c of the worst input"),
    ("worst_n", "n of the worst input"),
    ("worst_coef", "coefficient loaded at the worst input"),
    (
        "rho_n_count",
        "exponents n in [1, 1000] at which rho_q was computed",
    ),
    ("rho_n_sampled", "true when those exponents are a sample"),
    ("rho_unit_min", "smallest rho_q with the unit's coefficient"),
    (
        "rho_unit_max",
        "largest rho_q with the unit's coefficient (must be <= 1)",
    ),
    (
        "rho_fit_min",
        "smallest rho_q with the article's fit coef_fit(n) rounded toward zero",
    ),
    (
        "rho_fit_max",
        "largest rho_q with the article's fit (> 1: the fit gains energy)",
    ),
    ("rho_fit_max_n", "n of rho_fit_max"),
    (
        "rho_continuous_max",
        "largest rho_q with the exact continuous coef(n) rounded toward zero",
    ),
    (
        "luts",
        "SB_LUT4 cells of the design alone (Yosys synth_ice40)",
    ),
    ("ffs", "flip-flops (SB_DFF*) of the design alone"),
    ("carries", "SB_CARRY cells of the design alone"),
    ("ram_bits", "block RAM bits (SB_RAM40_4K x 4096)"),
    (
        "table_rom_bits",
        "reciprocal table bits (entries x entry width) of the datapath",
    ),
    (
        "fits_hx8k",
        "placed and routed on an iCE40 HX8K (ct256) inside the registered-I/O wrapper",
    ),
    (
        "logic_cells",
        "logic cells used on the device, wrapper included",
    ),
    ("fmax_mhz", "post-route Fmax from nextpnr-ice40, MHz"),
    ("ns_per_result", "1000 / fmax_mhz (one result per clock)"),
    ("latency_ns", "latency_cycles x ns_per_result"),
    ("yosys_s", "Yosys run time, s"),
    ("pnr_s", "nextpnr run time, s"),
    (
        "verilator_build_s",
        "verilator --cc --exe --build -O3 time, s",
    ),
    (
        "vectors_per_s",
        "Verilator simulation rate, one vector per clock",
    ),
    (
        "model_evals_per_s",
        "bit-accurate Rust model evaluations per second, one core",
    ),
    ("note", "what is missing and why"),
    (
        "from_cache",
        "(JSON only) true when the row was loaded from the cache",
    ),
];

fn hash_key(parts: &[&str]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p.as_bytes());
        h.update([0u8]);
    }
    h.finalize()
        .iter()
        .take(8)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir)?;
    std::io::Write::write_all(&mut tmp, bytes)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

fn load_cached<T: for<'de> Deserialize<'de>>(path: &Path) -> Option<T> {
    let text = std::fs::read_to_string(path).ok()?;
    serde_json::from_str(&text).ok()
}

/// What a sweep did.
#[derive(Clone, Debug, Serialize)]
pub struct SweepSummary {
    /// Rows written.
    pub rows: Vec<Row>,
    /// Whether each row came from the cache (same order as `rows`).
    pub from_cache: Vec<bool>,
    /// Per-width accuracy details.
    pub widths: Vec<WidthAccuracy>,
    /// Results computed in this run.
    pub computed: usize,
    /// Results loaded from the cache.
    pub cached: usize,
}

struct CostTask {
    bits: u32,
    design: String,
    source: Design,
    path: PathBuf,
    dir: PathBuf,
}

/// Runs the sweep and writes `sweep.csv`, `sweep.json`, `report.md` and the plots into
/// `options.out`.
pub fn run(options: &SweepOptions) -> Result<SweepSummary, String> {
    let out = &options.out;
    let cache = out.join("cache");
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let tools = if options.synth {
        let t = synth::tools();
        synth::Tools {
            nextpnr: t.nextpnr && options.place_and_route,
            ..t
        }
    } else {
        synth::Tools {
            yosys: false,
            nextpnr: false,
            verilator: false,
        }
    };
    let datapaths: Vec<Datapath> = options
        .bits
        .iter()
        .map(|&w| options.config(w).and_then(|c| Datapath::new(&c)))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;

    // Cost tasks first (so the progress bar knows its length).
    let mut tasks = Vec::new();
    let mut costs: Vec<Vec<(String, Option<Cost>, bool)>> = Vec::new();
    let tool_versions = if options.synth {
        format!(
            "{} | {} | {}",
            synth::tool_version("yosys"),
            synth::tool_version("nextpnr-ice40"),
            synth::tool_version("verilator")
        )
    } else {
        String::new()
    };
    for dp in &datapaths {
        let w = dp.config.bits;
        let mut row_costs = Vec::new();
        for design in DESIGNS
            .iter()
            .copied()
            .filter(|d| options.designs.iter().any(|x| x == d))
        {
            let source = match design {
                "unit" => unit_design(dp),
                "naive_divide" => Some(baselines::design(dp, Baseline::NaiveDivide)),
                "naive_square" => Some(baselines::design(dp, Baseline::NaiveSquare)),
                _ => Some(baselines::design(dp, Baseline::Multiplier)),
            };
            let Some(source) = source.filter(|_| options.synth && tools.yosys) else {
                row_costs.push((design.to_string(), None, false));
                continue;
            };
            let key = hash_key(&[
                SCHEMA,
                synth::FLOW_VERSION,
                &source.digest(),
                &tool_versions,
                &options.sim_cycles.to_string(),
                &format!("{:?}", tools),
            ]);
            let path = cache.join(format!("cost-{design}-w{w}-{key}.json"));
            // A cached tool failure (a crash) is retried; a measured result is kept, and so is a
            // run stopped at a time limit at least as long as this run's.
            let limit = options.tool_limit.as_secs();
            let usable = |c: &Cost| {
                let kept = |e: &Option<String>| {
                    e.as_deref().is_none_or(|e| {
                        e == "verilator not installed"
                            || (e.contains(synth::TIMED_OUT) && c.tool_limit_s >= limit)
                    })
                };
                let pnr_timeout = c
                    .synth
                    .as_ref()
                    .and_then(|s| s.timing.as_ref())
                    .is_some_and(|t| t.note.contains(synth::TIMED_OUT));
                kept(&c.synth_error)
                    && kept(&c.sim_error)
                    && (!pnr_timeout || c.tool_limit_s >= limit)
            };
            if let Some(c) = load_cached::<Cost>(&path).filter(usable) {
                row_costs.push((design.to_string(), Some(c), true));
            } else {
                row_costs.push((design.to_string(), None, false));
                tasks.push(CostTask {
                    bits: w,
                    design: design.to_string(),
                    source,
                    path,
                    dir: out.join("work").join(format!("{design}-w{w}")),
                });
            }
        }
        costs.push(row_costs);
    }

    // The default width first: its headline comparisons are available earliest.
    tasks.sort_by_key(|t| (t.bits != 16, t.bits));
    let bar = if options.progress && std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new((datapaths.len() + tasks.len()) as u64);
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
    let mut cached = 0usize;

    // Accuracy, one width at a time (each uses every core).
    let mut widths = Vec::new();
    let mut width_cached = Vec::new();
    for dp in &datapaths {
        let w = dp.config.bits;
        let key = hash_key(&[
            SCHEMA,
            &dp.hash,
            Baseline::NaiveDivide.version(),
            &options.exhaustive_max_bits.to_string(),
            &options.random_inputs.to_string(),
            &options.seed.to_string(),
            &format!(
                "{:?}",
                energy_plan(w, options.exhaustive_max_bits, dp.config.n_max)
            ),
        ]);
        let path = cache.join(format!("accuracy-w{w}-{key}.json"));
        bar.set_message(format!("accuracy W={w}"));
        let acc = if let Some(a) = load_cached::<WidthAccuracy>(&path) {
            cached += 1;
            width_cached.push(true);
            a
        } else {
            let a = measure_accuracy(dp, options);
            let text = serde_json::to_vec_pretty(&a).map_err(|e| e.to_string())?;
            write_atomic(&path, &text).map_err(|e| e.to_string())?;
            computed += 1;
            width_cached.push(false);
            a
        };
        widths.push(acc);
        bar.inc(1);
    }

    // Synthesis, place and route, simulation: `jobs` at a time.
    let results: Mutex<Vec<(u32, String, Cost)>> = Mutex::new(Vec::new());
    let next = AtomicUsize::new(0);
    let jobs = options.jobs.max(1).min(tasks.len().max(1));
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(task) = tasks.get(i) else { break };
                    bar.set_message(format!("synth {} W={}", task.design, task.bits));
                    let cost = measure_cost(&task.source, &task.dir, options, tools);
                    if let Ok(text) = serde_json::to_vec_pretty(&cost) {
                        let _ = write_atomic(&task.path, &text);
                    }
                    results
                        .lock()
                        .expect("no panic while holding the lock")
                        .push((task.bits, task.design.clone(), cost));
                    bar.inc(1);
                }
            });
        }
    });
    computed += tasks.len();
    for (bits, design, cost) in results.into_inner().expect("threads joined") {
        let wi = datapaths
            .iter()
            .position(|d| d.config.bits == bits)
            .expect("width");
        for slot in costs[wi].iter_mut() {
            if slot.0 == design {
                slot.1 = Some(cost.clone());
            }
        }
    }
    bar.finish_and_clear();

    // Rows.
    let mut rows = Vec::new();
    let mut from_cache = Vec::new();
    for (i, dp) in datapaths.iter().enumerate() {
        for (design, cost, cost_cached) in &costs[i] {
            if *cost_cached {
                cached += 1;
            }
            let row = make_row(dp, design, &widths[i], cost.as_ref(), options, tools);
            from_cache.push(width_cached[i] && (cost.is_none() || *cost_cached));
            rows.push(row);
        }
    }
    let summary = SweepSummary {
        rows,
        from_cache,
        widths,
        computed,
        cached,
    };
    write_outputs(options, &summary, &tool_versions)?;
    Ok(summary)
}

fn make_row(
    dp: &Datapath,
    design: &str,
    acc: &WidthAccuracy,
    cost: Option<&Cost>,
    options: &SweepOptions,
    tools: synth::Tools,
) -> Row {
    let mut notes: Vec<String> = Vec::new();
    let (accuracy, evals, latency) = match design {
        "unit" => (Some(&acc.unit), Some(acc.evals_per_second[0]), dp.latency()),
        "naive_divide" => (
            Some(&acc.naive_divide),
            Some(acc.evals_per_second[1]),
            Baseline::NaiveDivide.latency(),
        ),
        "naive_square" => (
            Some(&acc.naive_square),
            Some(acc.evals_per_second[2]),
            Baseline::NaiveSquare.latency(),
        ),
        _ => (None, None, Baseline::Multiplier.latency()),
    };
    let mut row = Row {
        bits: dp.config.bits,
        design: design.into(),
        form: dp.config.form.name().into(),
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
    if design == "unit" {
        row.table_rom_bits = Some((dp.table.len() as u64) * u64::from(dp.y0.width()));
        match &acc.energy {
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
            None => notes.push(format!(
                "rho_q not computed above W={ENERGY_MAX_BITS} (2^W evaluations per pass per n)"
            )),
        }
    }
    match cost {
        Some(c) => {
            if let Some(s) = &c.synth {
                row.luts = Some(s.unit.luts);
                row.ffs = Some(s.unit.ffs);
                row.carries = Some(s.unit.carries);
                row.ram_bits = Some(s.unit.ram_bits);
                row.yosys_s = Some(s.yosys_seconds);
                match &s.timing {
                    Some(t) => {
                        row.fits_hx8k = Some(t.fits);
                        row.logic_cells = t.logic_cells;
                        row.pnr_s = Some(t.seconds);
                        row.fmax_mhz = t.fmax_mhz;
                        if let Some(f) = t.fmax_mhz {
                            row.ns_per_result = Some(1000.0 / f);
                            row.latency_ns = Some(1000.0 / f * f64::from(latency));
                        }
                        if !t.note.is_empty() {
                            notes.push(t.note.clone());
                        }
                    }
                    None => notes.push(
                        "no place and route (--no-pnr or nextpnr-ice40 missing): no Fmax".into(),
                    ),
                }
            }
            if let Some(e) = &c.synth_error {
                notes.push(format!("synthesis: {e}"));
            }
            if let Some(s) = &c.sim {
                row.verilator_build_s = Some(s.build_seconds);
                row.vectors_per_s = Some(s.vectors_per_second);
            }
            if let Some(e) = &c.sim_error {
                notes.push(format!("simulation: {e}"));
            }
        }
        None if !options.synth => notes.push("no --synth: hardware cost not measured".into()),
        None if !tools.yosys => {
            notes.push("yosys not installed: hardware cost not measured".into())
        }
        None if design == "unit" => {
            notes.push("unit RTL generator not available: hardware cost not measured".into())
        }
        None => notes.push("hardware cost missing".into()),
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

/// The CSV text of rows (header = [`COLUMNS`] without the JSON-only `from_cache`).
pub fn to_csv(rows: &[Row]) -> String {
    let names: Vec<&str> = COLUMNS
        .iter()
        .map(|c| c.0)
        .filter(|&n| n != "from_cache")
        .collect();
    let mut text = names.join(",") + "\n";
    for row in rows {
        let value = serde_json::to_value(row).expect("row serializes");
        let fields: Vec<String> = names.iter().map(|n| csv_field(&value[*n])).collect();
        text += &(fields.join(",") + "\n");
    }
    text
}

fn write_outputs(
    options: &SweepOptions,
    summary: &SweepSummary,
    tool_versions: &str,
) -> Result<(), String> {
    let out = &options.out;
    let err = |e: std::io::Error| e.to_string();
    write_atomic(&out.join("sweep.csv"), to_csv(&summary.rows).as_bytes()).map_err(err)?;
    let rows: Vec<serde_json::Value> = summary
        .rows
        .iter()
        .zip(&summary.from_cache)
        .map(|(r, &c)| {
            let mut v = serde_json::to_value(r).expect("row serializes");
            v["from_cache"] = serde_json::Value::Bool(c);
            v
        })
        .collect();
    let json = serde_json::json!({
        "schema": SCHEMA,
        "columns": COLUMNS.iter().map(|(n, d)| serde_json::json!({"name": n, "meaning": d})).collect::<Vec<_>>(),
        "options": {
            "bits": options.bits,
            "form": options.form.name(),
            "n_max": options.n_max,
            "synth": options.synth,
            "exhaustive_max_bits": options.exhaustive_max_bits,
            "random_inputs": options.random_inputs,
            "seed": options.seed,
            "sim_cycles": options.sim_cycles,
            "energy_max_bits": ENERGY_MAX_BITS,
        },
        "flow": synth::FLOW_VERSION,
        "tools": tool_versions,
        "rows": rows,
        "widths": summary.widths,
    });
    let text = serde_json::to_vec_pretty(&json).map_err(|e| e.to_string())?;
    write_atomic(&out.join("sweep.json"), &text).map_err(err)?;
    let plots = crate::plots::write_all(&summary.rows, out)?;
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

fn find<'a>(rows: &'a [Row], bits: u32, design: &str) -> Option<&'a Row> {
    rows.iter().find(|r| r.bits == bits && r.design == design)
}

/// `report.md`: the tables, the headline comparisons, and the plots.
pub fn report_markdown(
    options: &SweepOptions,
    summary: &SweepSummary,
    plots: &crate::plots::PlotFiles,
    tool_versions: &str,
) -> String {
    let rows = &summary.rows;
    let mut md = String::new();
    md += "# Bit-width sweep\n\n";
    md += &format!(
        "Form `{}`, n ∈ [1, {}], widths {}. Accuracy is exhaustive (every c code × every integer n, each n with the unit's coefficient) up to W = {}, above that {} random inputs plus the hard cases of SPEC §6. Hardware: Yosys `synth_ice40`, nextpnr-ice40 `--hx8k --package ct256` inside a registered-I/O wrapper (so the design itself is timed), seed {}. {}\n\n",
        options.form.name(),
        options.n_max,
        describe_bits(&options.bits),
        options.exhaustive_max_bits,
        options.random_inputs,
        synth::PNR_SEED,
        if tool_versions.is_empty() {
            "No --synth: hardware columns are empty.".to_string()
        } else {
            format!("Tools: {tool_versions}.")
        }
    );
    // Headline at W = 16 (or the widest swept width ≤ 16).
    let head = options
        .bits
        .iter()
        .copied()
        .filter(|&w| w <= 16)
        .max()
        .or(options.bits.first().copied());
    if let Some(hw) = head {
        md += &headline(rows, hw);
    }
    md += "## The generated unit, per width\n\n";
    md += "| W | latency | max err (ulp) | RMS (ulp) | correct bits | peak rel. err | ρ_q unit [min, max] | ρ_q fit max (n) | LUTs | FFs | carries | RAM bits | Fmax MHz | ns/result | latency ns |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows.iter().filter(|r| r.design == "unit") {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.bits,
            r.latency_cycles,
            fmt_opt(r.max_err_ulps, 3),
            fmt_opt(r.rms_err_ulps, 3),
            fmt_opt(r.correct_bits, 2),
            r.peak_rel_err.map_or("–".into(), |x| format!("{x:.2e}")),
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
            fmt_count(r.carries),
            fmt_count(r.ram_bits),
            fmt_opt(r.fmax_mhz, 1),
            fmt_opt(r.ns_per_result, 2),
            fmt_opt(r.latency_ns, 1),
        );
    }
    md += "\n## All designs\n\n";
    md += "| W | design | latency | max err (ulp) | failures | correct bits | LUTs | FFs | carries | fits HX8K | Fmax MHz | latency ns | Verilator build s | vectors/s | model evals/s | note |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for r in rows {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.bits,
            r.design,
            r.latency_cycles,
            fmt_opt(r.max_err_ulps, 3),
            fmt_count(r.failures),
            fmt_opt(r.correct_bits, 2),
            fmt_count(r.luts),
            fmt_count(r.ffs),
            fmt_count(r.carries),
            r.fits_hx8k.map_or("–".into(), |f| if f {
                "yes".into()
            } else {
                "no".to_string()
            }),
            fmt_opt(r.fmax_mhz, 1),
            fmt_opt(r.latency_ns, 1),
            fmt_opt(r.verilator_build_s, 1),
            r.vectors_per_s.map_or("–".into(), |v| format!("{v:.3e}")),
            r.model_evals_per_s
                .map_or("–".into(), |v| format!("{v:.3e}")),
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
    md += "* LUT/FF/carry/RAM counts are the design alone (it keeps its hierarchy inside the wrapper); `logic cells` and Fmax are for the placed wrapper. A design that needs more than the HX8K's 7680 logic cells is reported as not fitting and not placed.\n";
    md += "* Verilator: `--cc --exe --build -O3`, a generic harness applying one pseudo-random vector per clock; vectors/s is its simulation rate. Model evals/s: one core, 4096 inputs in a loop.\n";
    md += "* The naive divide and naive square are two-stage pipelines (products, then one combinational `/` and saturation); the multiplier registers its inputs and its product.\n";
    md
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

fn headline(rows: &[Row], w: u32) -> String {
    let unit = find(rows, w, "unit");
    let div = find(rows, w, "naive_divide");
    let mul = find(rows, w, "multiplier");
    let sq = find(rows, w, "naive_square");
    let mut md = format!("## At W = {w}\n\n");
    let f = |r: Option<&Row>| r.and_then(|r| r.fmax_mhz);
    let l = |r: Option<&Row>| r.and_then(|r| r.luts.map(|x| x as f64));
    match ratio(f(unit), f(mul)) {
        Some(x) => {
            md += &format!(
                "* Fmax: unit {:.1} MHz vs lone {w}×{w} multiplier {:.1} MHz: ratio **{x:.2}** (goal ≥ 0.9: {}).\n",
                f(unit).unwrap_or(0.0),
                f(mul).unwrap_or(0.0),
                if x >= 0.9 { "met" } else { "not met" }
            )
        }
        None => {
            let why = [unit, mul]
                .iter()
                .flatten()
                .filter(|r| r.fmax_mhz.is_none())
                .map(|r| format!("{}: {}", r.design, r.note))
                .collect::<Vec<_>>()
                .join("; ");
            md += &format!("* Fmax ratio unit / multiplier at W = {w}: no figure ({why}).\n");
            // The widest width at which both were placed and routed.
            let both = rows
                .iter()
                .filter(|r| r.design == "unit" && r.fmax_mhz.is_some())
                .filter_map(|r| {
                    Some((
                        r.bits,
                        r.fmax_mhz?,
                        find(rows, r.bits, "multiplier")?.fmax_mhz?,
                    ))
                })
                .max_by_key(|t| t.0);
            if let Some((bw, fu, fm)) = both {
                md += &format!(
                    "* At W = {bw}, the widest width where both were placed: unit {fu:.1} MHz vs lone {bw}×{bw} multiplier {fm:.1} MHz, ratio **{:.2}** (goal ≥ 0.9).\n",
                    fu / fm
                );
            }
        }
    }
    match ratio(l(unit), l(div)) {
        Some(x) => {
            md += &format!(
                "* LUTs: unit {} vs naive divide {}: ratio **{x:.2}** (goal ≤ 0.5: {}).\n",
                l(unit).unwrap_or(0.0),
                l(div).unwrap_or(0.0),
                if x <= 0.5 { "met" } else { "not met" }
            )
        }
        None => {
            md += "* LUT ratio unit / naive divide: not measured (missing synthesis of one of them).\n"
        }
    }
    if let (Some(u), Some(d)) = (unit, div) {
        md += &format!(
            "* Accuracy: unit max {} ulp ({} failures), naive divide max {} ulp, naive square max {} ulp ({} failures).\n",
            fmt_opt(u.max_err_ulps, 3),
            fmt_count(u.failures),
            fmt_opt(d.max_err_ulps, 3),
            fmt_opt(sq.and_then(|s| s.max_err_ulps), 1),
            fmt_count(sq.and_then(|s| s.failures)),
        );
    }
    md += "\n";
    md
}

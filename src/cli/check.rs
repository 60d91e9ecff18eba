//! `schlick-rtl check`: the accuracy contract of docs/math.md §4 at one width.

use super::common::{DatapathArgs, print_json};
use super::values::count;
use super::{Failure, Output};
use crate::error::InputError;
use crate::verify::contract::{self, CheckReport};

/// Arguments of `check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    datapath: DatapathArgs,
    /// Every c code × every integer n, each n with the unit's coefficient (W ≤ 16).
    #[arg(long, conflicts_with = "random")]
    exhaustive: bool,
    /// K random inputs plus all the hard cases (without a mode: --random 10000000).
    #[arg(long, value_name = "K", value_parser = count())]
    random: Option<u64>,
    /// Seed of the random inputs.
    #[arg(long, default_value_t = 1, value_parser = count())]
    seed: u64,
}

/// Random inputs when no mode is given.
const DEFAULT_RANDOM: u64 = 10_000_000;

/// Widest W checked exhaustively.
const EXHAUSTIVE_MAX_BITS: u32 = 16;

/// What `check --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct Report {
    /// W.
    bits: u32,
    /// The lobe's form.
    form: &'static str,
    /// The configuration hash.
    config_hash: String,
    /// The error budget's total, ulps.
    error_budget_ulps: f64,
    /// The bound on the error that holds for the output format, ulps.
    error_bound_ulps: f64,
    /// The contract check.
    report: CheckReport,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "check";
    const VERSION: u32 = 1;
}

/// Runs `check`; exit status 1 when the contract fails.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let dp = args.datapath.datapath()?;
    let report: CheckReport = if args.exhaustive {
        if dp.config.bits > EXHAUSTIVE_MAX_BITS {
            return Err(InputError::new(
                "--bits",
                dp.config.bits,
                format!("6..={EXHAUSTIVE_MAX_BITS} with --exhaustive (use --random above)"),
            )
            .into());
        }
        contract::check_exhaustive(&dp, &contract::Model)
    } else {
        let k = args.random.unwrap_or_else(|| {
            if !print.json {
                eprintln!(
                    "check: no mode given, running --random {DEFAULT_RANDOM} (the hard cases plus {DEFAULT_RANDOM} random inputs); --exhaustive checks every input"
                );
            }
            DEFAULT_RANDOM
        });
        contract::check_random(&dp, k, args.seed, &contract::model_eval)
    };
    if print.json {
        print_json(&Report {
            bits: dp.config.bits,
            form: dp.config.form.name(),
            config_hash: dp.hash.clone(),
            error_budget_ulps: dp.budget.total_ulps,
            error_bound_ulps: report.bound_ulps,
            report: report.clone(),
        })?;
    } else {
        let e = &report.errors;
        outln!(
            "check W={} form={} {}: {} inputs, max error {:.6} ulp (bound {:.4}), rms {:.4} ulp",
            dp.config.bits,
            dp.config.form.name(),
            report.mode,
            e.inputs,
            e.max_ulps,
            report.bound_ulps,
            report.rms_ulps
        )?;
        if let Some(w) = &e.worst {
            outln!(
                "worst at c={} (code {:#x}) n={} coef={}: model {} exact {}",
                w.c,
                w.input.c,
                w.n,
                dp.coef.value(w.input.coef as u128),
                w.model,
                w.exact
            )?;
        }
        if let Some(en) = &report.energy {
            outln!(
                "energy: unit coefficient rho_q in [{:.9} (n={}), {:.9} (n={})]; coef(n) rounded toward zero reaches {:.9} (n={}), gaining energy at {} exponents",
                en.unit_rho_min.0,
                en.unit_rho_min.1,
                en.unit_rho_max.0,
                en.unit_rho_max.1,
                en.continuous_rho_max.0,
                en.continuous_rho_max.1,
                en.continuous_gains
            )?;
        }
        outln!(
            "{} evaluations in {:.2} s: {:.1} M evaluations/s; failures ({}): {}",
            report.evaluations,
            report.seconds,
            report.evaluations_per_second / 1e6,
            if dp.config.output.is_float() {
                "not one of the two bracketing floats"
            } else {
                "> 1 ulp"
            },
            e.failures
        )?;
        outln!("{}", if report.passed { "PASS" } else { "FAIL" })?;
    }
    Ok(if report.passed { 0 } else { 1 })
}

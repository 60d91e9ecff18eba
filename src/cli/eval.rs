//! `schlick-rtl eval`: one input through the exact math and the model, stage by stage.

use super::common::{DatapathArgs, parse_c, parse_n, print_json};
use super::{Failure, Output};
use crate::datapath::Datapath;
use crate::datapath::evaluate;
use crate::error::InputError;
use crate::math::reference;
use crate::verify::contract::{Input, error_ulps, exact_output};
use crate::verify::energy;
use serde::Serialize;

/// Widest W at which `eval` searches for the unit's coefficient by default (2^W codes a pass).
const UNIT_COEF_MAX_BITS: u32 = 20;

/// Arguments of `eval`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The cosine c, in [0, 1].
    #[arg(long, allow_hyphen_values = true)]
    c: String,
    /// The exponent n, in [1, n_max].
    #[arg(long, allow_hyphen_values = true)]
    n: String,
    /// Load this coefficient instead of the unit's own (rounded toward zero into its format).
    #[arg(long, allow_hyphen_values = true)]
    coef: Option<String>,
    #[command(flatten)]
    datapath: DatapathArgs,
}

/// One named quantity of the graph, at the stage that computes it.
#[derive(Serialize, schemars::JsonSchema)]
pub struct StageValue {
    /// `stage<k>`: the stage that computes it.
    stage: String,
    /// The graph node's name.
    signal: String,
    /// The register that first holds it, if the schedule registers it.
    register: Option<String>,
    /// Its fixed-point format (`UQ<i>.<f>`).
    format: String,
    /// Its raw bits, hex.
    raw_hex: String,
    /// Its value.
    value: f64,
}

/// What `eval --json` prints: one input through the model, stage by stage.
#[derive(Serialize, schemars::JsonSchema)]
pub struct Report {
    /// W.
    bits: u32,
    /// The lobe's form.
    form: &'static str,
    /// The configuration hash.
    config_hash: String,
    /// c, as its code reads.
    c: f64,
    /// c's code, hex.
    c_code_hex: String,
    /// n, as its code reads.
    n: f64,
    /// The coefficient, as its code reads.
    coef: f64,
    /// Where the coefficient came from: `given`, `unit` or `continuous`.
    coef_kind: &'static str,
    /// The exact lobe at (c, n).
    f_exact: f64,
    /// The exact output the unit approximates (the coefficient applied).
    out_exact: f64,
    /// The decoded output.
    out_model: f64,
    /// The output format (`--output`).
    output: &'static str,
    /// The reciprocal method (`--reciprocal`).
    reciprocal: &'static str,
    /// The raw output bits.
    out_hex: String,
    /// The output's error, in units of the output's last place.
    error_ulps: f64,
    /// Whether a step saturated.
    saturated: bool,
    /// Pipeline latency, cycles.
    latency: u32,
    /// Every named quantity, in graph order.
    stages: Vec<StageValue>,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "eval";
    const VERSION: u32 = 1;
}

fn parse_coef(text: &str, dp: &Datapath) -> Result<u64, InputError> {
    let max = dp.coef.value(dp.coef.max_raw());
    let legal = format!("a number in [0, {max}]");
    let v: f64 = text
        .parse()
        .map_err(|_| InputError::new("--coef", text, legal.clone()))?;
    if !(0.0..=max).contains(&v) {
        return Err(InputError::new("--coef", text, legal));
    }
    Ok(energy::coef_code(dp, v))
}

/// Runs `eval`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let dp = args.datapath.datapath()?;
    let c = parse_c(&args.c, &dp)?;
    let n = parse_n(&args.n, &dp)?;
    let n_value = dp.n.value(n as u128);
    let (coef, coef_kind) = match &args.coef {
        Some(text) => (parse_coef(text, &dp)?, "given"),
        None if dp.config.bits <= UNIT_COEF_MAX_BITS => {
            (energy::unit_coefficient(&dp, n).unit.raw, "unit")
        }
        None => (
            energy::coef_code(&dp, reference::coef_exact(dp.config.form, n_value)),
            "continuous",
        ),
    };
    let input = Input { c, n, coef };
    let trace = evaluate(&dp, c, n, coef);
    let values = crate::datapath::model::evaluate_nodes(&dp.plan, c, n, coef);
    // Every named quantity of the graph, in the stage the schedule computes it.
    let registers = crate::rtl::registers(&dp.graph);
    let stages = dp
        .graph
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, node)| node.signal.is_some() && !node.op.operands().is_empty())
        .map(|(id, node)| {
            let raw = values[id];
            let format = node.format;
            StageValue {
                stage: format!("stage{}", dp.graph.schedule.stage[id]),
                signal: node.name.clone(),
                register: registers.iter().find(|r| r.1 == id).map(|r| r.0.clone()),
                format: format.notation(),
                raw_hex: format!("{raw:x}"),
                value: format
                    .to_fixed(raw)
                    .map(|v| v.to_num::<f64>())
                    .unwrap_or_else(|| format.value(raw)),
            }
        })
        .collect();
    let c_value = dp.c.value(c as u128);
    let report = Report {
        bits: dp.config.bits,
        form: dp.config.form.name(),
        config_hash: dp.hash.clone(),
        c: c_value,
        c_code_hex: format!("{c:x}"),
        n: n_value,
        coef: dp.coef.value(coef as u128),
        coef_kind,
        f_exact: reference::lobe(dp.config.form, c_value, n_value),
        out_exact: exact_output(&dp, input),
        out_model: dp.encoding.decode(trace.out()),
        output: dp.config.output.name(),
        reciprocal: dp.config.reciprocal.name(),
        out_hex: format!("{:x}", trace.out()),
        error_ulps: error_ulps(&dp, input, &trace),
        saturated: trace.saturated,
        latency: dp.latency(),
        stages,
    };
    if print.json {
        print_json(&report)?;
    } else {
        outln!(
            "W={} form={} hash={}  c={} (code {:#x})  n={}  coef={} ({})",
            report.bits,
            report.form,
            report.config_hash,
            report.c,
            c,
            report.n,
            report.coef,
            report.coef_kind
        )?;
        outln!("exact f = {:.12}", report.f_exact)?;
        outln!("exact F = {:.12}", report.out_exact)?;
        outln!(
            "model F = {:.12} ({:#x}), error {:.4} ulp{}",
            report.out_model,
            trace.out(),
            report.error_ulps,
            if report.saturated { ", saturated" } else { "" }
        )?;
        outln!("stages ({} cycles):", report.latency)?;
        for s in &report.stages {
            outln!(
                "  {:<8} {:<4} {:<12} {:<10} {:>34}  {}",
                s.stage,
                s.signal,
                s.register.as_deref().unwrap_or("(wire)"),
                s.format,
                s.raw_hex,
                s.value
            )?;
        }
    }
    Ok(0)
}

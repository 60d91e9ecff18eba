//! Co-simulation of the baselines that compute the lobe against their own models: a
//! self-checking Verilog testbench (`testbenches/baseline_tb.v`) reads the model's outputs
//! with `$readmemh`, drives one vector per clock with pseudo-random bubbles, and counts
//! matches; it runs under Verilator (`--binary`) or Icarus.

use crate::datapath::Datapath;
use crate::eda::interrupt::InGroup;
use crate::eda::simulator::{Icarus, Verilator, VerilatorMode, Warnings};
use crate::sweep::baselines::{self, Baseline};
use crate::verify::contract::Input;
use askama::Template;
use std::path::Path;

/// The simulators a baseline testbench runs under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simulator {
    /// Verilator 5 (`--binary --timing`).
    Verilator,
    /// Icarus Verilog (`iverilog -g2012` + `vvp`).
    Icarus,
}

#[derive(Template)]
#[template(path = "baseline_tb.v", escape = "none")]
struct BenchTemplate {
    top: String,
    count: u64,
    latency: u64,
    vectors: String,
    seed: String,
    cw: u32,
    nw: u32,
    kw: u32,
    ow: u32,
    vw: u32,
}

/// The result of one co-simulation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BenchResult {
    /// Vectors whose output matched the model.
    pub passed: u64,
    /// Vectors that did not (or never came out).
    pub failed: u64,
    /// The simulator's output.
    pub log: String,
}

/// One vector line: {c, n, coef, expected out} packed, in hex.
fn vector_line(dp: &Datapath, input: Input, out: u128) -> String {
    let ow = dp.out.width();
    let kw = dp.coef.width();
    let nw = dp.n.width();
    let packed = ((input.c as u128) << (ow + kw + nw))
        | ((input.n as u128) << (ow + kw))
        | ((input.coef as u128) << ow)
        | out;
    format!("{packed:x}")
}

/// Writes the design, the vectors (with `expected` as the outputs, normally the model's) and
/// the testbench into `dir`, runs `sim`, and parses `N passed, M failed`.
pub fn run_with_outputs(
    dp: &Datapath,
    baseline: Baseline,
    inputs: &[Input],
    expected: &[u128],
    sim: Simulator,
    dir: &Path,
) -> Result<BenchResult, String> {
    assert_eq!(inputs.len(), expected.len());
    assert!(baseline.computes_lobe(), "the multiplier has no lobe model");
    let design = baselines::design(dp, baseline);
    let sources = design.write_to(dir).map_err(|e| e.to_string())?;
    let lines: Vec<String> = inputs
        .iter()
        .zip(expected)
        .map(|(&i, &o)| vector_line(dp, i, o))
        .collect();
    std::fs::write(dir.join("vectors.hex"), lines.join("\n") + "\n").map_err(|e| e.to_string())?;
    let (cw, nw, kw, ow) = (dp.c.width(), dp.n.width(), dp.coef.width(), dp.out.width());
    let bench = BenchTemplate {
        top: design.top.clone(),
        count: inputs.len() as u64,
        latency: u64::from(baseline.latency(dp)),
        vectors: "vectors.hex".into(),
        seed: "1f2e3d4c".into(),
        cw,
        nw,
        kw,
        ow,
        vw: cw + nw + kw + ow,
    }
    .render()
    .expect("testbench renders");
    std::fs::write(dir.join("baseline_tb.v"), bench).map_err(|e| e.to_string())?;
    let mut names = crate::eda::synth::file_names(&sources);
    names.push("baseline_tb.v".to_string());
    let output = match sim {
        Simulator::Verilator => {
            let mut bench = Verilator::new(
                VerilatorMode::Binary,
                Warnings::Relaxed,
                "baseline_tb",
                "tb",
            );
            bench.opt = Some("-O2".into());
            bench.mdir = Some("obj_tb".into());
            bench.files = names;
            let build = bench
                .build(dir)
                .map_err(|e| format!("cannot run verilator: {e}"))?;
            if !build.status.success() {
                return Err(format!(
                    "verilator build failed: {}",
                    String::from_utf8_lossy(&build.stderr)
                        .lines()
                        .find(|l| l.contains("%Error"))
                        .unwrap_or("no message")
                ));
            }
            bench
                .run(dir)
                .output_in_group()
                .map_err(|e| format!("cannot run the Verilator testbench: {e}"))?
        }
        Simulator::Icarus => {
            let mut bench = Icarus::new("-g2012", "tb.vvp");
            bench.files = names;
            let build = bench
                .compile(dir)
                .map_err(|e| format!("cannot run iverilog: {e}"))?;
            if !build.status.success() {
                return Err(format!(
                    "iverilog failed: {}",
                    String::from_utf8_lossy(&build.stderr)
                ));
            }
            bench
                .run(dir, None)
                .output_in_group()
                .map_err(|e| format!("cannot run vvp: {e}"))?
        }
    };
    let log = String::from_utf8_lossy(&output.stdout).into_owned();
    let (passed, failed) = log
        .lines()
        .rev()
        .find_map(|l| {
            let (p, rest) = l.trim().split_once(" passed, ")?;
            let f = rest.strip_suffix(" failed")?;
            Some((p.parse().ok()?, f.parse().ok()?))
        })
        .ok_or_else(|| format!("no `N passed, M failed` line in the simulator output: {log}"))?;
    Ok(BenchResult {
        passed,
        failed,
        log,
    })
}

/// Co-simulates `baseline` on `inputs` against its model ([`baselines::evaluator`]).
pub fn run(
    dp: &Datapath,
    baseline: Baseline,
    inputs: &[Input],
    sim: Simulator,
    dir: &Path,
) -> Result<BenchResult, String> {
    let eval = baselines::evaluator(dp, baseline);
    let expected: Vec<u128> = inputs.iter().map(|&i| eval(dp, i).out()).collect();
    run_with_outputs(dp, baseline, inputs, &expected, sim, dir)
}

//! The hardware cost of one design: synthesis and place and route on one target
//! ([`Cost`]), and the Verilator build and simulation rate ([`SimCost`]).

use crate::eda::synth::{self, Design, SimReport, SynthOptions, SynthReport};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Duration;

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

//! The design: a [`Spec`] built into its operation graph for one variant and one device's
//! delays, scheduled, compiled for the model, and hashed. The layer above the graph and the
//! model; everything downstream (RTL, vectors, co-simulation, sweep, scenes) reads it.

use super::format::Format;
use super::graph::{self, DelayModel, Graph, Variant};
use super::model::{Plan, Trace, evaluate_plan};
use super::output::Encoding;
use super::spec::{Config, Spec};
use crate::error::InputError;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::ops::Deref;

/// The project's short hashes (configuration, design, cache keys): the first 8 bytes of a
/// digest as 16 hex digits.
pub fn short_hex(digest: &[u8]) -> String {
    hex_prefix(digest, 8)
}

/// The first `bytes` bytes of a digest as 2 × `bytes` hex digits (the build directories'
/// shorter keys); [`short_hex`] is the project's usual length.
pub fn hex_prefix(digest: &[u8], bytes: usize) -> String {
    digest
        .iter()
        .take(bytes)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The whole datapath: its specification (every format, the table, the budget; read through
/// `Deref`), the graph of one variant scheduled for one device, the compiled model and the
/// hash of it all.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Datapath {
    /// The specification (flattened: the hash reads it as the fields it always had).
    #[serde(flatten)]
    pub spec: Spec,
    /// Every operation with its stage: the default variant (coefficient and exponent ports),
    /// scheduled for the configuration's target and pipeline.
    pub graph: Graph,
    /// The graph compiled for the model: every node of [`Datapath::graph`], tiles included
    /// (the vectors' register columns and `eval`'s stage listing read it).
    #[serde(skip)]
    pub plan: Plan,
    /// The same datapath with untiled products, compiled: what [`evaluate`]
    /// runs (equal outputs, fewer steps).
    #[serde(skip)]
    pub fast: Plan,
    /// The device delays the graph was scheduled with (handed in by the caller).
    #[serde(skip)]
    pub delays: DelayModel,
    /// Hex SHA-256 prefix of everything above.
    pub hash: String,
}

impl Deref for Datapath {
    type Target = Spec;
    fn deref(&self) -> &Spec {
        &self.spec
    }
}

impl Datapath {
    /// Builds the datapath of a configuration, scheduled with a device's delays.
    pub fn with_delays(config: &Config, delays: DelayModel) -> Result<Self, InputError> {
        let spec = Spec::new(config)?;
        let mut datapath = Datapath {
            spec,
            graph: Graph::default(),
            plan: Plan::default(),
            fast: Plan::default(),
            delays,
            hash: String::new(),
        };
        datapath.graph = datapath.design(Variant::default());
        datapath.plan = Plan::compile(&datapath.graph);
        datapath.fast = datapath.fast_plan(Variant::default());
        datapath.hash = datapath.compute_hash();
        Ok(datapath)
    }

    /// The reciprocal alone (`synth --design reciprocal`): m (UQ1.W) → y rounded to UQ1.W,
    /// faithful, by the configuration's method chosen for that precision
    /// ([`Spec::for_reciprocal_alone`]), scheduled with `delays`. Its model reads m in c's
    /// place ([`evaluate`]`(dp, m, 0, 0)`).
    pub fn reciprocal_alone(config: &Config, delays: DelayModel) -> Result<Self, InputError> {
        let bits = config.bits;
        let mut spec = Spec::for_reciprocal_alone(config, bits)?;
        let port = Format::new(1, bits);
        spec.out = port;
        spec.encoding = Encoding::Fixed(port);
        spec.float = None;
        let build =
            |tiles| graph::build_reciprocal(&spec, port, port, &delays, config.pipeline, tiles);
        let graph = build(true);
        let fast = Plan::compile_fast(&build(false));
        let mut datapath = Datapath {
            plan: Plan::compile(&graph),
            fast,
            graph,
            delays,
            hash: String::new(),
            spec,
        };
        datapath.hash = datapath.compute_hash();
        Ok(datapath)
    }

    /// The graph of one design variant, scheduled for the configuration's target and
    /// pipeline (the default variant is [`Datapath::graph`]).
    pub fn design(&self, variant: Variant) -> Graph {
        let model = self.delays;
        graph::build(&self.spec, variant, &model, self.config.pipeline)
    }

    /// This datapath with the graph of another design variant (a constant exponent or
    /// coefficient): the model, the vectors and the co-simulation then follow that design.
    /// The configuration hash stays; the design hash tells the variants apart.
    pub fn specialize(&self, variant: Variant) -> Datapath {
        if variant == self.graph.variant {
            return self.clone();
        }
        let mut dp = self.clone();
        dp.graph = self.design(variant);
        dp.plan = Plan::compile(&dp.graph);
        dp.fast = self.fast_plan(variant);
        dp
    }

    fn fast_plan(&self, variant: Variant) -> Plan {
        let model = self.delays;
        Plan::compile_fast(&graph::build_untiled(&self.spec, variant, &model))
    }

    /// Pipeline latency in clock cycles of the default variant.
    pub fn latency(&self) -> u32 {
        self.graph.latency()
    }

    fn compute_hash(&self) -> String {
        let mut copy = self.clone();
        copy.hash = String::new();
        let text = serde_json::to_string(&copy).expect("datapath serializes");
        let digest = Sha256::digest(format!("schlick-rtl datapath v1\n{text}").as_bytes());
        short_hex(&digest)
    }
}

/// Evaluates the datapath on raw inputs: `c` in UQ1.W, `n` and `coef` in their datapath
/// formats. Inputs must be legal (c ≤ 1, n in range, coef within its format); the CLI and the
/// vector generator check that before calling.
#[inline]
pub fn evaluate(dp: &Datapath, c: u64, n: u64, coef: u64) -> Trace {
    evaluate_plan(&dp.fast, c, n, coef)
}

//! Where the registers go: a delay estimate per operation and target ([`DelayModel`]) and an
//! as-soon-as-possible scheduler that packs operations into stages so that no stage is slower
//! than the clock budget ([`Pipeline`]), in the manner of FloPoCo's target-frequency
//! pipelining.
//!
//! The delay model is small and calibrated on this project's own tools (docs/architecture.md
//! lists the measurements): on iCE40 a product is a LUT array whose delay grows with its
//! operands, an adder is a carry chain; on ECP5 and UP5K a product up to the DSP tile is one
//! hard multiplier; on `gates` delays are gate levels. The budget of `--pipeline auto` is the
//! design's modeled ceiling: the slowest operation no schedule can cut (a DSP tile, its widest
//! adder, a block-RAM read), so stages are filled up to what the device lets the unit reach.

use super::{Graph, NodeId, Op, RoundMode};
use crate::datapath::spec::Pipeline;
use crate::datapath::target::Target;
use serde::Serialize;

/// Per-target delay estimates in nanoseconds (gate levels on `gates`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct DelayModel {
    /// The target.
    pub target: Target,
    /// One LUT level with its local routing.
    pub lut: f64,
    /// Fixed part of a carry-chain adder.
    pub add_base: f64,
    /// Per bit of a carry-chain adder.
    pub add_per_bit: f64,
    /// Fixed part of a LUT-array product.
    pub mul_base: f64,
    /// Per doubling of the narrower operand of a LUT-array product (one more adder-tree
    /// level; on `gates` per bit of it).
    pub mul_per_row: f64,
    /// Per bit of both operands (the carry chains).
    pub mul_per_col: f64,
    /// A hard multiplier tile's side (unsigned operands), when the target has DSP blocks.
    pub dsp_tile: Option<u32>,
    /// Delay through one hard multiplier.
    pub dsp: f64,
    /// A table read from block RAM: its data arrive this late after the clock (the read
    /// register sits inside the RAM).
    pub bram_clock_to_out: f64,
    /// Tables of at least this many bits go into block RAM.
    pub bram_min_bits: u64,
    /// Register clock-to-out plus setup (subtracted from a `--target-mhz` period).
    pub register: f64,
}

impl DelayModel {
    /// An adder of `width` bits.
    pub fn add(&self, width: u32) -> f64 {
        self.add_base + self.add_per_bit * width as f64
    }

    /// A product of `a` × `b` bits in one piece.
    pub fn mul(&self, a: u32, b: u32) -> f64 {
        let (lo, hi) = (a.min(b), a.max(b));
        if lo <= 1 {
            return self.lut;
        }
        match self.dsp_tile {
            Some(t) if hi <= t => self.dsp,
            // Bigger than one tile: Yosys splits it and adds the pieces.
            Some(_) => self.dsp + 2.0 * self.add(a + b),
            None => {
                self.mul_base
                    + self.mul_per_col * (a + b) as f64
                    + self.mul_per_row * (lo as f64).log2()
            }
        }
    }

    /// The pipeline budget: the longest combinational delay a stage may have. `auto` aims
    /// at the design's modeled ceiling ([`DelayModel::ceiling`] of its untiled graph).
    /// The graph is built (by `untiled`) only for `auto`.
    pub fn budget(&self, pipeline: Pipeline, untiled: impl FnOnce() -> Graph) -> f64 {
        match pipeline {
            Pipeline::Auto => self.ceiling(&untiled()),
            Pipeline::Min => f64::INFINITY,
            Pipeline::Clock { khz } => (1.0e6 / khz as f64 - self.register).max(self.lut),
        }
    }

    /// The modeled ceiling of a design: the delay of its slowest operation that no schedule
    /// can cut, read from its graph with products in one piece. A product can be cut into
    /// tiles but not below one hard-multiplier tile (on a DSP target) nor below the carry
    /// chain that sums its pieces (the product's width and a carry), so it counts as the
    /// slower of the two; every other operation counts as itself, and a table in block RAM as its
    /// read's clock-to-out. Never below one LUT level.
    pub fn ceiling(&self, untiled: &Graph) -> f64 {
        let width = |i: NodeId| untiled.nodes[i].format.width();
        (0..untiled.nodes.len())
            .map(|id| match untiled.nodes[id].op {
                Op::Mul(a, b) if !is_const(untiled, a) && !is_const(untiled, b) => {
                    let (lo, hi) = (width(a).min(width(b)), width(a).max(width(b)));
                    match self.dsp_tile {
                        _ if lo <= 1 => self.lut,
                        Some(t) if hi <= t => self.dsp,
                        Some(_) => self.dsp.max(self.add(lo + hi + 1)),
                        None => self.add(lo + hi + 1),
                    }
                }
                _ if self.in_bram(untiled, id) => self.bram_clock_to_out,
                _ => self.delay(untiled, id),
            })
            .fold(self.lut, f64::max)
    }

    /// The tile shape a product of `a` × `b` bits is split into under `budget`: on a DSP
    /// target the hard multiplier's side; otherwise the operands themselves when one LUT
    /// array is fast enough, else the fewest equal pieces that are.
    pub fn tile(&self, a: u32, b: u32, budget: f64) -> (u32, u32) {
        if let Some(t) = self.dsp_tile {
            return (t, t);
        }
        if self.mul(a, b) <= budget {
            return (a, b);
        }
        let mut best: Option<(u32, u32, u32)> = None;
        for ka in 1..=a {
            for kb in 1..=b {
                let (ta, tb) = (a.div_ceil(ka), b.div_ceil(kb));
                if self.mul(ta, tb) <= budget && best.is_none_or(|(n, _, _)| ka * kb < n) {
                    best = Some((ka * kb, ta, tb));
                }
            }
            if best.is_some_and(|(n, _, _)| n <= ka) {
                break;
            }
        }
        best.map_or((a.min(2), b.min(2)), |(_, ta, tb)| (ta, tb))
    }

    /// A node's combinational delay.
    pub fn delay(&self, graph: &Graph, id: NodeId) -> f64 {
        let node = &graph.nodes[id];
        let w = |i: NodeId| graph.nodes[i].format.width();
        match &node.op {
            Op::Input(_) | Op::Const(_) | Op::Shl(..) | Op::Slice(..) => 0.0,
            Op::Mul(a, b) => {
                // A product by a constant folds into its operand's logic.
                if is_const(graph, *a) || is_const(graph, *b) {
                    self.lut
                } else {
                    self.mul(w(*a), w(*b))
                }
            }
            Op::Add(..) | Op::Sub(..) => self.add(graph.natural_width(id)),
            Op::Xor(..) => self.lut,
            Op::Round(x, RoundMode::Nearest) => {
                let from = graph.nodes[*x].format.frac_bits;
                if node.format.frac_bits >= from {
                    0.0
                } else {
                    self.add(w(*x))
                }
            }
            Op::Round(_, RoundMode::Truncate) => 0.0,
            // A wide OR of the overflow bits and a multiplexer.
            Op::Saturate(x) => {
                let over = w(*x).saturating_sub(node.format.width()).max(1);
                self.lut * (1.0 + (over as f64).log(4.0).ceil().max(1.0))
            }
            Op::LeadingZeros(x) => {
                let bits = graph.nodes[*x].format.int_bits.max(2);
                self.lut * (bits as f64).log(4.0).ceil().max(1.0) * 1.5
            }
            Op::ShlBy { max, .. } | Op::ShrBy { max, .. } => {
                self.lut * ((*max + 1) as f64).log2().ceil().max(1.0)
            }
            Op::Ge(a, b) => self.add(w(*a).max(w(*b))),
            Op::NonZero(x) => self.lut * (w(*x).max(2) as f64).log(4.0).ceil().max(1.0),
            Op::Select { .. } => self.lut,
            Op::Concat(..) => 0.0,
            Op::Table { entries, .. } => {
                if self.in_bram(graph, id) {
                    self.lut // address routing into the RAM
                } else {
                    self.lut * (entries.len() as f64).log(4.0).ceil().max(1.0)
                }
            }
        }
    }

    /// Whether a table node is held in block RAM (then its output register is the RAM's).
    pub fn in_bram(&self, graph: &Graph, id: NodeId) -> bool {
        match &graph.nodes[id].op {
            Op::Table { entries, .. } => {
                entries.len() as u64 * graph.nodes[id].format.width() as u64 >= self.bram_min_bits
            }
            _ => false,
        }
    }
}

fn is_const(graph: &Graph, id: NodeId) -> bool {
    matches!(graph.nodes[id].op, Op::Const(_))
}

/// The stage of every node and the resulting latency.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
pub struct Schedule {
    /// Stage of each node (1-based: computed between register levels s − 1 and s; inputs and
    /// constants 0).
    pub stage: Vec<u32>,
    /// Estimated arrival time of each node in its stage, in picoseconds (gate levels × 1000 on
    /// `gates`).
    pub arrival_ps: Vec<u32>,
    /// The clock budget in picoseconds (`u32::MAX` for `min`).
    pub budget_ps: u32,
    /// Register levels from input to output: the latency in cycles.
    pub latency: u32,
    /// The target the delays are estimated for.
    pub target: Option<Target>,
    /// The pipelining rule.
    pub pipeline: Pipeline,
}

impl Schedule {
    /// The estimated slowest stage, in ns (levels on `gates`).
    pub fn critical(&self) -> f64 {
        self.arrival_ps.iter().copied().max().unwrap_or(0) as f64 / 1000.0
    }

    /// The clock budget in ns, `None` for `min`.
    pub fn budget(&self) -> Option<f64> {
        (self.budget_ps != u32::MAX).then(|| self.budget_ps as f64 / 1000.0)
    }
}

/// Places every node as early as its operands allow without a stage exceeding the budget;
/// an operation slower than the budget by itself gets a stage of its own. The output is
/// registered at the last level; a table in block RAM ends its stage.
/// `budget` is [`DelayModel::budget`] of the width and `pipeline`, the one the builder tiled
/// the products for.
pub fn schedule(graph: &Graph, model: &DelayModel, pipeline: Pipeline, budget: f64) -> Schedule {
    let min = pipeline == Pipeline::Min;
    let n = graph.nodes.len();
    let mut stage = vec![0u32; n];
    let mut arrival = vec![0.0f64; n];
    // When a node's value is read in a later stage: the time it arrives there.
    let mut late = vec![0.0f64; n];
    // Whether a node must be registered before it is read (a table in block RAM).
    let mut ends_stage = vec![false; n];
    for id in 0..n {
        let node = &graph.nodes[id];
        let operands = node.op.operands();
        if operands.is_empty() {
            continue; // inputs (level 0) and constants (anywhere)
        }
        let delay = model.delay(graph, id);
        let data: Vec<NodeId> = operands
            .into_iter()
            .filter(|&o| !is_const(graph, o))
            .collect();
        // Earliest stage: after every operand's, and past a stage an operand must end.
        let earliest = data
            .iter()
            .map(|&o| stage[o] + u32::from(ends_stage[o] || stage[o] == 0))
            .max()
            .unwrap_or(1)
            .max(1);
        // An operand's arrival in stage s: its own time there, the block RAM's late data one
        // stage on, a flip-flop's (0) beyond.
        let start_in = |s: u32, stage: &[u32], arrival: &[f64], late: &[f64]| {
            data.iter()
                .map(|&o| match s - stage[o] {
                    0 => arrival[o],
                    1 => late[o],
                    _ => 0.0,
                })
                .fold(0.0, f64::max)
        };
        let start = start_in(earliest, &stage, &arrival, &late);
        let (s, t) = if min || start + delay <= budget || start == 0.0 {
            (earliest, start + delay)
        } else {
            let s = earliest + 1;
            (s, start_in(s, &stage, &arrival, &late) + delay)
        };
        stage[id] = s;
        arrival[id] = t;
        if !min && model.in_bram(graph, id) {
            ends_stage[id] = true;
            late[id] = model.bram_clock_to_out;
        }
    }
    // A constant shift is wires: it moves to the stage of its first reader, so the registers
    // between carry the value without the zeros the shift appends.
    let users = graph.users();
    for id in (0..n).rev() {
        if let Op::Shl(x, _) = graph.nodes[id].op
            && id != graph.output
            && !users[id].is_empty()
        {
            let first = users[id].iter().map(|&u| stage[u]).min().expect("read");
            if first > stage[id] && stage[x] < first {
                stage[id] = first;
                arrival[id] = if stage[x] + 1 == first { late[x] } else { 0.0 };
            }
        }
    }
    let latency = stage[graph.output].max(1);
    let ps = |t: f64| (t * 1000.0).round().min(u32::MAX as f64 - 1.0) as u32;
    Schedule {
        stage,
        arrival_ps: arrival.iter().map(|&t| ps(t)).collect(),
        budget_ps: if budget.is_finite() {
            ps(budget)
        } else {
            u32::MAX
        },
        latency,
        target: Some(model.target),
        pipeline,
    }
}

//! The [`Builder`] and its primitives: nodes added in topological order under unique names,
//! tagged with the datapath signal they are, and the shifts, adders and roundings that align
//! operands (the products are [`super::tiling`]'s).

use super::ir::{Node, NodeId, Op, RoundMode};
use super::schedule::DelayModel;
use crate::datapath::format::{Format, Signal};

/// Adds nodes in topological order; the one place where the unit's arithmetic is written.
pub struct Builder<'a> {
    /// The nodes added so far.
    pub(super) nodes: Vec<Node>,
    /// The delay model that decides how products are tiled.
    pub(super) model: &'a DelayModel,
    /// The stage budget (ns, or gate levels) a tile must fit.
    pub(super) budget: f64,
    /// Whether products are cut into tiles at all (the model evaluates untiled graphs).
    pub(super) tiles: bool,
    /// Cut products into whole hard-multiplier tiles and build the thin remainder strips
    /// (at most [`super::THIN_TILE_BITS`] wide) from LUTs, instead of equal pieces that each
    /// take a block: the float outputs' products are a few bits wider than one block.
    pub(super) thin_in_luts: bool,
}

impl<'a> Builder<'a> {
    /// An empty builder whose products are tiled (when `tiles`) against `model` and `budget`.
    pub(super) fn new(model: &'a DelayModel, budget: f64, tiles: bool, thin_in_luts: bool) -> Self {
        Builder {
            nodes: Vec::new(),
            model,
            budget,
            tiles,
            thin_in_luts,
        }
    }
}

impl Builder<'_> {
    /// Appends a node; its operands must already be in the graph, and its name is made unique.
    pub(super) fn push(&mut self, name: &str, op: Op, format: Format, note: &str) -> NodeId {
        for operand in op.operands() {
            assert!(operand < self.nodes.len(), "{name}: operand out of order");
        }
        let name = self.unique(name);
        self.nodes.push(Node {
            name,
            op,
            format,
            signal: None,
            note: note.into(),
        });
        self.nodes.len() - 1
    }

    /// `name`, or `name_2`, `name_3`, … when it is taken: every node is one Verilog wire.
    pub(super) fn unique(&self, name: &str) -> String {
        if !self.nodes.iter().any(|n| n.name == name) {
            return name.to_string();
        }
        (2..)
            .map(|i| format!("{name}_{i}"))
            .find(|c| !self.nodes.iter().any(|n| &n.name == c))
            .expect("endless")
    }

    /// Marks a node as a datapath signal (the trace, the vectors and the checks find it so).
    pub(super) fn tag(&mut self, id: NodeId, signal: Signal) -> NodeId {
        self.nodes[id].signal = Some(signal);
        id
    }

    /// A node's output format.
    pub(super) fn format(&self, id: NodeId) -> Format {
        self.nodes[id].format
    }

    /// A constant raw code.
    pub(super) fn konst(&mut self, name: &str, value: u128, format: Format) -> NodeId {
        self.push(name, Op::Const(value), format, "constant")
    }

    /// x·2^k (no node when k = 0).
    pub(super) fn shl(&mut self, x: NodeId, k: u32) -> NodeId {
        if k == 0 {
            return x;
        }
        let f = self.format(x);
        let name = format!("{}_sh{k}", self.nodes[x].name);
        self.push(
            &name,
            Op::Shl(x, k),
            Format::new(f.int_bits, f.frac_bits + k),
            &format!("{} * 2^{k}, aligned", self.nodes[x].name),
        )
    }

    /// a + b held in `format` (the caller aligns the operands).
    pub(super) fn add(
        &mut self,
        name: &str,
        a: NodeId,
        b: NodeId,
        format: Format,
        note: &str,
    ) -> NodeId {
        self.push(name, Op::Add(a, b), format, note)
    }

    /// x moved to `format`'s fraction bits (no node when it is already there).
    pub(super) fn round(
        &mut self,
        name: &str,
        x: NodeId,
        mode: RoundMode,
        format: Format,
        note: &str,
    ) -> NodeId {
        if self.format(x) == format {
            return x;
        }
        self.push(name, Op::Round(x, mode), format, note)
    }
}

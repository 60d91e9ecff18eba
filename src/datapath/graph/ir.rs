//! The graph's types: ports, operations on raw codes, nodes with their formats, the design
//! variant, and the [`Graph`] that holds them with its schedule.

use super::schedule::Schedule;
use crate::datapath::format::{Format, Signal};
use serde::Serialize;

/// Index of a node in its graph; nodes are stored in topological order.
pub type NodeId = usize;

/// A data input port of the unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Port {
    /// c = N·H, UQ1.W.
    C,
    /// The exponent n.
    N,
    /// The per-material coefficient.
    Coef,
    /// m ∈ [1, 2), the input of the reciprocal alone (`synth --design reciprocal`); it takes
    /// c's place among the three inputs.
    M,
}

impl Port {
    /// This port's value among the three inputs (c, n, coef).
    #[inline(always)]
    pub fn pick(self, c: u64, n: u64, coef: u64) -> u64 {
        match self {
            Port::C | Port::M => c,
            Port::N => n,
            Port::Coef => coef,
        }
    }

    /// The port's column name in the vectors and its Verilog port (`<name>_in`).
    pub fn name(self) -> &'static str {
        match self {
            Port::C => "c",
            Port::N => "n",
            Port::Coef => "coef",
            Port::M => "m",
        }
    }
}

/// How bits below the new binary point are dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RoundMode {
    /// Round to nearest, ties up: add half an ulp, then truncate.
    Nearest,
    /// Truncate; for the unsigned values of this datapath the same as rounding toward zero.
    Truncate,
}

/// One operation on raw codes. Operand widths are those of their nodes; the result is formed
/// at its natural width ([`Graph::natural_width`]) and then held in the node's format, whose
/// dropped top bits are zero for every legal input (range analysis).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Op {
    /// A data input.
    Input(Port),
    /// A constant raw code.
    Const(u128),
    /// The exact product a·b.
    Mul(NodeId, NodeId),
    /// a + b (one bit wider than the wider operand).
    Add(NodeId, NodeId),
    /// a − b, a ≥ b for every legal input.
    Sub(NodeId, NodeId),
    /// x·2^k: a constant shift, wires only.
    Shl(NodeId, u32),
    /// x ^ mask.
    Xor(NodeId, u128),
    /// Bits [lo, lo + width) of x, width from the node's format.
    Slice(NodeId, u32),
    /// x moved to the node's fraction bits with the given rounding (a left shift when it gains
    /// bits).
    Round(NodeId, RoundMode),
    /// min(x, the largest code of the node's format): saturation instead of wrap-around.
    Saturate(NodeId),
    /// Leading zeros of x's integer part, at most `int_bits − 1` (x ≥ 1 for legal inputs).
    LeadingZeros(NodeId),
    /// x shifted left by the value of `amount` (a barrel shifter); `max` bounds the amount.
    ShlBy {
        /// The value shifted.
        x: NodeId,
        /// The shift amount.
        amount: NodeId,
        /// Largest amount (from the range analysis).
        max: u32,
    },
    /// x shifted right by the value of `amount` (a barrel shifter); `max` bounds the amount.
    ShrBy {
        /// The value shifted.
        x: NodeId,
        /// The shift amount.
        amount: NodeId,
        /// Largest amount.
        max: u32,
    },
    /// 1 when a ≥ b (raw codes), else 0: a comparator.
    Ge(NodeId, NodeId),
    /// 1 when x ≠ 0, else 0: a wide OR.
    NonZero(NodeId),
    /// `yes` when the 1-bit `sel` is 1, else `no`: a multiplexer.
    Select {
        /// The 1-bit condition.
        sel: NodeId,
        /// The value when it is 1.
        yes: NodeId,
        /// The value when it is 0.
        no: NodeId,
    },
    /// hi·2^width(lo) + lo: two fields side by side, wires only.
    Concat(NodeId, NodeId),
    /// `entries[index]`: the reciprocal seed table.
    Table {
        /// The index node.
        index: NodeId,
        /// The table's raw codes.
        entries: Vec<u64>,
    },
}

impl Op {
    /// The operation kind's name, as in the manifest and the docs.
    pub fn kind(&self) -> &'static str {
        match self {
            Op::Input(_) => "input",
            Op::Const(_) => "const",
            Op::Mul(..) => "mul",
            Op::Add(..) => "add",
            Op::Sub(..) => "sub",
            Op::Shl(..) => "shl",
            Op::Xor(..) => "xor",
            Op::Slice(..) => "slice",
            Op::Round(_, RoundMode::Nearest) => "round_nearest",
            Op::Round(_, RoundMode::Truncate) => "round_truncate",
            Op::Saturate(_) => "saturate",
            Op::LeadingZeros(_) => "leading_zeros",
            Op::ShlBy { .. } => "shl_by",
            Op::ShrBy { .. } => "shr_by",
            Op::Ge(..) => "ge",
            Op::NonZero(_) => "non_zero",
            Op::Select { .. } => "select",
            Op::Concat(..) => "concat",
            Op::Table { .. } => "table",
        }
    }

    /// The nodes this operation reads.
    pub fn operands(&self) -> Vec<NodeId> {
        match *self {
            Op::Input(_) | Op::Const(_) => vec![],
            Op::Mul(a, b) | Op::Add(a, b) | Op::Sub(a, b) | Op::Ge(a, b) | Op::Concat(a, b) => {
                vec![a, b]
            }
            Op::NonZero(x) => vec![x],
            Op::ShrBy { x, amount, .. } => vec![x, amount],
            Op::Select { sel, yes, no } => vec![sel, yes, no],
            Op::Shl(x, _)
            | Op::Xor(x, _)
            | Op::Slice(x, _)
            | Op::Round(x, _)
            | Op::Saturate(x)
            | Op::LeadingZeros(x) => vec![x],
            Op::ShlBy { x, amount, .. } => vec![x, amount],
            Op::Table { index, .. } => vec![index],
        }
    }
}

/// One operation with its output format and its name in the model and the Verilog.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
pub struct Node {
    /// Name of the value (the Verilog wire; registers are `p<level>_<name>`).
    pub name: String,
    /// What it computes.
    pub op: Op,
    /// Its output format.
    pub format: Format,
    /// The datapath signal it is, if it is one of the named quantities.
    pub signal: Option<Signal>,
    /// A short note for people (the Verilog comment).
    pub note: String,
}

/// The design variant the graph is built for: where the exponent and the coefficient come
/// from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
pub struct Variant {
    /// A constant exponent (raw code): its product becomes shift-and-add terms.
    pub constant_n: Option<u64>,
    /// Where the coefficient comes from.
    pub coef: CoefSource,
}

impl Variant {
    /// A token without spaces, as in the vectors header: `n=port,coef=port`, with
    /// `n=0x<raw>` for a constant exponent and `coef=0x<raw>` or `coef=one` for the others.
    pub fn token(self) -> String {
        let n = self
            .constant_n
            .map_or("port".to_string(), |raw| format!("0x{raw:x}"));
        let coef = match self.coef {
            CoefSource::Port => "port".to_string(),
            CoefSource::Constant(raw) => format!("0x{raw:x}"),
            CoefSource::One => "one".to_string(),
        };
        format!("n={n},coef={coef}")
    }

    /// Reads [`Variant::token`] back.
    pub fn from_token(text: &str) -> Option<Variant> {
        let (n, coef) = text.strip_prefix("n=")?.split_once(",coef=")?;
        let hex = |t: &str| u64::from_str_radix(t.strip_prefix("0x")?, 16).ok();
        Some(Variant {
            constant_n: match n {
                "port" => None,
                t => Some(hex(t)?),
            },
            coef: match coef {
                "port" => CoefSource::Port,
                "one" => CoefSource::One,
                t => CoefSource::Constant(hex(t)?),
            },
        })
    }
}

/// The source of the coefficient.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CoefSource {
    /// The `coef_in` port.
    #[default]
    Port,
    /// A constant raw code.
    Constant(u64),
    /// No coefficient multiplier: the output is f rounded (coef = 1.0).
    One,
}

/// The datapath's operations in topological order, with the schedule that places them in
/// pipeline stages.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, schemars::JsonSchema)]
pub struct Graph {
    /// Every node; operands always precede their users.
    pub nodes: Vec<Node>,
    /// The output node.
    pub output: NodeId,
    /// Stage of every node and the latency.
    pub schedule: Schedule,
    /// The variant it was built for.
    pub variant: Variant,
}

impl Graph {
    /// The natural width of a node's result before it is held in the node's format.
    pub fn natural_width(&self, id: NodeId) -> u32 {
        let w = |i: NodeId| self.nodes[i].format.width();
        let node = &self.nodes[id];
        match node.op {
            Op::Input(_) | Op::Const(_) | Op::Slice(..) | Op::Saturate(_) => node.format.width(),
            Op::LeadingZeros(_) | Op::Table { .. } => node.format.width(),
            Op::Mul(a, b) => w(a) + w(b),
            Op::Add(a, b) => w(a).max(w(b)) + 1,
            Op::Sub(a, b) => w(a).max(w(b)),
            Op::Shl(x, k) => w(x) + k,
            Op::Xor(x, _) => w(x),
            Op::Round(x, mode) => {
                let from = self.nodes[x].format.frac_bits;
                let to = node.format.frac_bits;
                if to >= from {
                    w(x) + (to - from)
                } else {
                    let carry = u32::from(mode == RoundMode::Nearest);
                    (w(x) + carry).saturating_sub(from - to).max(1)
                }
            }
            Op::ShlBy { x, max, .. } => w(x) + max,
            Op::ShrBy { x, .. } => w(x),
            Op::Ge(..) | Op::NonZero(_) => 1,
            Op::Select { yes, no, .. } => w(yes).max(w(no)),
            Op::Concat(hi, lo) => w(hi) + w(lo),
        }
    }

    /// Whether a node is the leading-zero count of d, from which the exponent e = max − lz
    /// is read (the other counts normalize a float output).
    pub fn counts_d_zeros(&self, id: NodeId) -> bool {
        matches!(self.nodes[id].op, Op::LeadingZeros(x) if self.nodes[x].signal == Some(Signal::D))
    }

    /// The node that is a given datapath signal.
    pub fn signal(&self, signal: Signal) -> Option<NodeId> {
        self.nodes.iter().position(|n| n.signal == Some(signal))
    }

    /// The nodes that read each node.
    pub fn users(&self) -> Vec<Vec<NodeId>> {
        let mut users = vec![Vec::new(); self.nodes.len()];
        for (id, node) in self.nodes.iter().enumerate() {
            for operand in node.op.operands() {
                users[operand].push(id);
            }
        }
        users
    }

    /// The input ports the graph reads, in port order.
    pub fn ports(&self) -> Vec<(NodeId, Port)> {
        let mut ports: Vec<(NodeId, Port)> = self
            .nodes
            .iter()
            .enumerate()
            .filter_map(|(id, n)| match n.op {
                Op::Input(p) => Some((id, p)),
                _ => None,
            })
            .collect();
        ports.sort_by_key(|&(_, p)| p as u8);
        ports
    }

    /// The pipeline latency in clock cycles.
    pub fn latency(&self) -> u32 {
        self.schedule.latency
    }
}

//! The datapath as one typed graph (docs/architecture.md): every operation of the unit is a
//! [`Node`] with its inputs, its output format and, where bits are dropped, its rounding. The
//! graph is built once from a [`Spec`]'s widths (the width rule and error budget stay in
//! [`crate::datapath`]), for one [`Variant`] of the design and one clock budget:
//!
//! * the bit-accurate model ([`crate::datapath::model`]) compiles it into a plan and interprets it;
//! * the Verilog ([`crate::rtl`]) is emitted from it by one walk, one snippet per [`Op`] kind;
//! * the vectors' columns and the co-simulation's register checks are listed from its
//!   [`Schedule`].
//!
//! Values are raw unsigned codes. Every operation is defined on raw codes ([`Op`]); a node's
//! [`Format`] gives its width and where its binary point sits, which is what [`Op::Round`]
//! reads. The builder ([`build`]) aligns operands before it adds them, so a node never
//! computes anything the hardware does not.

pub mod schedule;

use crate::datapath::format::{Format, Signal};
use crate::datapath::spec::Spec;
use crate::math::reference::Form;
use serde::Serialize;

pub use crate::datapath::spec::Pipeline;
pub use schedule::{DelayModel, Schedule};

/// Index of a node in its graph; nodes are stored in topological order.
pub type NodeId = usize;

/// A data input port of the unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Port {
    /// c = N·H, UQ1.W.
    C,
    /// The exponent n.
    N,
    /// The per-material coefficient.
    Coef,
}

impl Port {
    /// The port's column name in the vectors and its Verilog port (`<name>_in`).
    pub fn name(self) -> &'static str {
        match self {
            Port::C => "c",
            Port::N => "n",
            Port::Coef => "coef",
        }
    }
}

/// How bits below the new binary point are dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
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
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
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
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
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
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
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
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, Serialize)]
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

/// Adds nodes in topological order; the one place where the unit's arithmetic is written.
pub struct Builder<'a> {
    nodes: Vec<Node>,
    model: &'a DelayModel,
    budget: f64,
    tiles: bool,
    /// Cut products into whole hard-multiplier tiles and build the thin remainder strips
    /// (at most [`THIN_TILE_BITS`] wide) from LUTs, instead of equal pieces that each take a
    /// block: the float outputs' products are a few bits wider than one block.
    thin_in_luts: bool,
}

/// Widest operand piece a tile product is built from LUTs for ([`Builder`]'s `thin_in_luts`).
pub const THIN_TILE_BITS: u32 = 7;

impl Builder<'_> {
    fn push(&mut self, name: &str, op: Op, format: Format, note: &str) -> NodeId {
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

    fn unique(&self, name: &str) -> String {
        if !self.nodes.iter().any(|n| n.name == name) {
            return name.to_string();
        }
        (2..)
            .map(|i| format!("{name}_{i}"))
            .find(|c| !self.nodes.iter().any(|n| &n.name == c))
            .expect("endless")
    }

    fn tag(&mut self, id: NodeId, signal: Signal) -> NodeId {
        self.nodes[id].signal = Some(signal);
        id
    }

    fn format(&self, id: NodeId) -> Format {
        self.nodes[id].format
    }

    fn konst(&mut self, name: &str, value: u128, format: Format) -> NodeId {
        self.push(name, Op::Const(value), format, "constant")
    }

    /// x·2^k (no node when k = 0).
    fn shl(&mut self, x: NodeId, k: u32) -> NodeId {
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

    fn add(&mut self, name: &str, a: NodeId, b: NodeId, format: Format, note: &str) -> NodeId {
        self.push(name, Op::Add(a, b), format, note)
    }

    fn round(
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

    /// The exact product a·b in `format` (raw code = raw a × raw b), split into tiles when the
    /// delay model says one multiplier of this shape is slower than a stage may be; the tiles'
    /// partial products are summed by a tree of adders that the scheduler pipelines.
    fn mul(&mut self, name: &str, a: NodeId, b: NodeId, format: Format, note: &str) -> NodeId {
        let (wa, wb) = (self.format(a).width(), self.format(b).width());
        let (ta, tb) = self.model.tile(wa, wb, self.budget);
        if !self.tiles || (ta >= wa && tb >= wb) {
            return self.push(name, Op::Mul(a, b), format, note);
        }
        let thin = self.thin_in_luts;
        let pieces = |this: &mut Self, x: NodeId, width: u32, tile: u32, tag: &str| {
            let count = width.div_ceil(tile);
            // Equal pieces (the last one no wider than the others), or whole tiles and a thin
            // remainder.
            let size = if thin && width - (count - 1) * tile <= THIN_TILE_BITS {
                tile
            } else {
                width.div_ceil(count)
            };
            (0..count)
                .map(|i| {
                    let lo = i * size;
                    let w = size.min(width - lo);
                    let piece = format!("{name}_{tag}{i}");
                    let id = this.push(
                        &piece,
                        Op::Slice(x, lo),
                        Format::new(w, 0),
                        &format!("bits {}..{} of {}", lo + w - 1, lo, this.nodes[x].name),
                    );
                    (id, lo)
                })
                .collect::<Vec<_>>()
        };
        let a_pieces = pieces(self, a, wa, ta, "a");
        let b_pieces = pieces(self, b, wb, tb, "b");
        let mut terms = Vec::new();
        for &(pa, la) in &a_pieces {
            for &(pb, lb) in &b_pieces {
                let w = self.format(pa).width() + self.format(pb).width();
                let tile = format!("{}_t", self.nodes[pa].name);
                let tile_name = format!(
                    "{tile}{}",
                    self.nodes[pb].name.rsplit('_').next().unwrap_or("")
                );
                let narrow = self.format(pa).width().min(self.format(pb).width());
                let id = if self.thin_in_luts && narrow <= THIN_TILE_BITS {
                    self.lut_product(&tile_name, pa, pb)
                } else {
                    self.push(
                        &tile_name,
                        Op::Mul(pa, pb),
                        Format::new(w, 0),
                        "partial product (one tile)",
                    )
                };
                terms.push((id, la + lb));
            }
        }
        // Sum the shifted partial products pairwise, lowest offsets first; each partial sum is
        // held in at most the product's width (the full product fits it).
        let full = format.width();
        let mut level: Vec<(NodeId, u32)> = terms;
        let mut round = 0;
        while level.len() > 1 {
            let mut next = Vec::new();
            for pair in level.chunks(2) {
                if let [(x, ox), (y, oy)] = *pair {
                    // Align to the lower offset; the shift is wires.
                    let base = ox.min(oy);
                    let xs = self.shl(x, ox - base);
                    let ys = self.shl(y, oy - base);
                    let wx = self.format(xs).width();
                    let wy = self.format(ys).width();
                    let w = (wx.max(wy) + 1).min(full - base);
                    let id = self.add(
                        &format!("{name}_sum{round}"),
                        xs,
                        ys,
                        Format::new(w, 0),
                        "sum of partial products",
                    );
                    next.push((id, base));
                } else {
                    next.push(pair[0]);
                }
            }
            level = next;
            round += 1;
        }
        let (sum, offset) = level[0];
        debug_assert_eq!(offset, 0, "the lowest tile sits at bit 0");
        // The sum is the product's raw code: it takes the product's format.
        self.push(name, Op::Slice(sum, 0), format, note)
    }
}

impl Builder<'_> {
    /// a·b of raw integer codes from LUTs: the wider operand selected by each bit of the
    /// narrower one, shifted, and summed by a tree of adders (no multiplier cell, so the
    /// synthesis keeps it out of the hard multipliers).
    fn lut_product(&mut self, name: &str, a: NodeId, b: NodeId) -> NodeId {
        let (wide, thin) = if self.format(a).width() >= self.format(b).width() {
            (a, b)
        } else {
            (b, a)
        };
        let (ww, tw) = (self.format(wide).width(), self.format(thin).width());
        let zero = self.konst(&format!("{name}_zero"), 0, Format::new(ww, 0));
        let level: Vec<NodeId> = (0..tw)
            .map(|i| {
                let bit = self.push(
                    &format!("{name}_bit{i}"),
                    Op::Slice(thin, i),
                    Format::new(1, 0),
                    &format!("bit {i} of {}", self.nodes[thin].name),
                );
                let row = self.push(
                    &format!("{name}_row{i}"),
                    Op::Select {
                        sel: bit,
                        yes: wide,
                        no: zero,
                    },
                    Format::new(ww, 0),
                    "one row of the LUT product",
                );
                if i == 0 {
                    row
                } else {
                    self.push(
                        &format!("{name}_row{i}_sh"),
                        Op::Shl(row, i),
                        Format::new(ww + i, 0),
                        "the row at its weight",
                    )
                }
            })
            .collect();
        let full = ww + tw;
        let sum = self.sum_tree(&format!("{name}_rows"), level, full, "sum of rows");
        self.push(
            name,
            Op::Slice(sum, 0),
            Format::new(full, 0),
            "partial product from LUTs (a thin tile)",
        )
    }

    /// Σ terms (integral raw codes) by a balanced tree of adders, pairs in order; each sum is
    /// one bit wider than its wider operand, at most `width`. Adders are named `<prefix><level>`.
    fn sum_tree(&mut self, prefix: &str, mut level: Vec<NodeId>, width: u32, note: &str) -> NodeId {
        let mut round = 0;
        while level.len() > 1 {
            level = level
                .chunks(2)
                .map(|pair| match *pair {
                    [x, y] => {
                        let w = (self.format(x).width().max(self.format(y).width()) + 1).min(width);
                        self.add(&format!("{prefix}{round}"), x, y, Format::new(w, 0), note)
                    }
                    [x] => x,
                    _ => unreachable!(),
                })
                .collect();
            round += 1;
        }
        level[0]
    }
}

/// Builds the graph of a datapath for one variant, with products tiled and stages cut by
/// `model` under `pipeline`.
pub fn build(dp: &Spec, variant: Variant, model: &DelayModel, pipeline: Pipeline) -> Graph {
    build_with(dp, variant, model, pipeline, true)
}

/// The same graph with every product in one piece: the tiles of [`build`] sum to exactly
/// these products (their raw codes are equal by construction, and the co-simulation checks
/// every tile register), so the model evaluates this smaller graph for speed.
pub fn build_untiled(dp: &Spec, variant: Variant, model: &DelayModel) -> Graph {
    build_with(dp, variant, model, Pipeline::Min, false)
}

fn build_with(
    dp: &Spec,
    variant: Variant,
    model: &DelayModel,
    pipeline: Pipeline,
    tiles: bool,
) -> Graph {
    let w = dp.config.bits;
    let mut b = Builder {
        nodes: Vec::new(),
        model,
        budget: model.budget(w, pipeline),
        tiles,
        thin_in_luts: dp.float.is_some() && model.dsp_tile.is_some(),
    };
    let c = b.push("c", Op::Input(Port::C), dp.c, "input c");
    let n = match variant.constant_n {
        None => b.push("n", Op::Input(Port::N), dp.n, "input n"),
        Some(raw) => b.konst("n_const", raw as u128, dp.n),
    };

    // s = c², exact; u = 1 − s, exact (s ≤ 1).
    let s = b.mul("s", c, c, dp.s, "s = c*c, exact");
    b.tag(s, Signal::S);
    let one = b.konst("one", 1u128 << (2 * w), dp.u);
    let u = b.push("u", Op::Sub(one, s), dp.u, "u = 1 - s, exact");
    b.tag(u, Signal::U);

    // a = n·u rounded to nearest at G fraction bits.
    let nu_format = dp.n.product(dp.u);
    let nu = match variant.constant_n {
        None => b.mul("nu", n, u, nu_format, "n*u, exact"),
        Some(raw) => shift_add(&mut b, raw, u, nu_format),
    };
    let a = b.round(
        "a",
        nu,
        RoundMode::Nearest,
        dp.a,
        "a = n*u rounded to nearest",
    );
    b.tag(a, Signal::A);

    // b = a + c + (c >> 2): c + c/4 = 5c at W + 2 fraction bits, one adder.
    let c4 = b.shl(c, 2);
    let c5 = b.add(
        "c5",
        c4,
        c,
        Format::new(dp.c.int_bits + 2, w + 2),
        "c + (c >> 2) = 5c at W+2 fraction bits",
    );
    let a_al = b.shl(a, dp.b.frac_bits - dp.a.frac_bits);
    let c5_al = b.shl(c5, dp.b.frac_bits - (w + 2));
    let bv = b.add("b", a_al, c5_al, dp.b, "b = a + c + (c >> 2), exact");
    b.tag(bv, Signal::B);

    // d: the second shift-and-add.
    let d = match dp.config.form {
        Form::Integral => {
            let b4 = b.shl(bv, 2);
            b.add(
                "d",
                b4,
                bv,
                dp.d,
                "d = b + (b >> 2) = 5b at 2 more fraction bits",
            )
        }
        Form::Printed => {
            let b_al = b.shl(bv, dp.d.frac_bits - dp.b.frac_bits);
            let n_al = b.shl(n, dp.d.frac_bits - (dp.n.frac_bits + 2));
            b.add("d", b_al, n_al, dp.d, "d = b + (n >> 2)")
        }
    };
    b.tag(d, Signal::D);

    // Normalize: lz = max_exponent − e leading zeros (e = floor(log2 d), which the model's
    // trace reports); m = d·2^−e = d << lz, truncated.
    let e_format = Format::new(dp.e_bits, 0);
    let lz = b.push(
        "lz",
        Op::LeadingZeros(d),
        e_format,
        "leading zeros of d's integer part: max_exponent - e",
    );
    let norm = b.push(
        "norm",
        Op::ShlBy {
            x: d,
            amount: lz,
            max: dp.max_exponent,
        },
        Format::new(1, dp.d.width() - 1),
        "d << lz: the leading one at the top bit",
    );
    let m = b.round(
        "m",
        norm,
        RoundMode::Truncate,
        dp.m,
        "m = d * 2^-e, truncated",
    );
    b.tag(m, Signal::M);

    // The reciprocal y ≈ 1/m: a digit recurrence, or a table (refined by Newton steps).
    let y = if dp.digit_bits > 0 {
        digit_recurrence(&mut b, m, dp.digit_bits, dp.y0)
    } else {
        // The table seed y0 ≈ 1/m, indexed by m's top fraction bits.
        let index = b.push(
            "table_index",
            Op::Slice(m, dp.m.frac_bits - dp.table_bits),
            Format::new(dp.table_bits, 0),
            "top fraction bits of m",
        );
        let y0 = b.push(
            "y0",
            Op::Table {
                index,
                entries: dp.table.clone(),
            },
            dp.y0,
            "y0 = table[m]",
        );
        b.tag(y0, Signal::Y0);

        // Newton–Raphson: q = m·y, y ← y·(2 − q), both truncated to p fraction bits.
        let p = dp.q.frac_bits;
        let mut y = y0;
        for k in 1..=dp.newton_steps {
            let yf = b.format(y);
            let prev = b.nodes[y].name.clone();
            let mq = b.mul(
                &format!("mq{k}"),
                m,
                y,
                Format::new(2, p + yf.frac_bits),
                &format!("m*{prev}, exact"),
            );
            let q = b.round(
                &format!("q{k}"),
                mq,
                RoundMode::Truncate,
                dp.q,
                &format!("q{k} = m*{prev}, truncated"),
            );
            b.tag(q, Signal::Q(k as u8));
            let prod_format = Format::new(yf.int_bits + 2, yf.frac_bits + p);
            let prod = match dp.newton_offset_bits[k as usize - 1] {
                Some(bits) => newton_offset_update(&mut b, k, y, q, p, bits, prod_format),
                None => {
                    let two = b.konst(&format!("two{k}"), 2u128 << p, Format::new(2, p));
                    let tmq = b.push(
                        &format!("two_minus_q{k}"),
                        Op::Sub(two, q),
                        Format::new(2, p),
                        &format!("2 - q{k}"),
                    );
                    b.mul(
                        &format!("yq{k}"),
                        y,
                        tmq,
                        prod_format,
                        &format!("{prev}*(2 - q{k}), exact"),
                    )
                }
            };
            y = b.round(
                &format!("y{k}"),
                prod,
                RoundMode::Truncate,
                dp.y,
                &format!("y{k} = {prev}*(2 - q{k}), truncated"),
            );
            b.tag(y, Signal::Y(k as u8));
        }
        y
    };

    if let Some(path) = dp.float {
        let out = float_output(&mut b, dp, path, variant, c, s, y, lz);
        return finish(b, out, variant, model, pipeline);
    }

    // r = y·2^−e: an exact shift into r's wider fraction.
    let r = b.push(
        "r",
        Op::ShlBy {
            x: y,
            amount: lz,
            max: dp.max_exponent,
        },
        dp.r,
        "r = y * 2^-e, exact",
    );
    b.tag(r, Signal::R);

    // f = s·r rounded to nearest.
    let sr = b.mul("sr", s, r, dp.s.product(dp.r), "s*r, exact");
    let f = b.round(
        "f",
        sr,
        RoundMode::Nearest,
        dp.f,
        "f = s*r rounded to nearest",
    );
    b.tag(f, Signal::F);

    // out = coef·f rounded to nearest, then saturated at the format's maximum.
    let full = times_coef(&mut b, dp, variant, f, "cf", "coef*f, exact");
    let full_format = b.format(full);
    let from = full_format.frac_bits;
    let to = dp.out.frac_bits;
    // Every integer bit kept through the rounding, so the saturation sees an overflow.
    let kept_int = if to >= from {
        full_format.int_bits
    } else {
        full_format.int_bits + 1
    };
    let out = if kept_int > dp.out.int_bits {
        let rounded = b.round(
            "out_rnd",
            full,
            RoundMode::Nearest,
            Format::new(kept_int, to),
            "rounded to nearest, every integer bit kept",
        );
        b.push(
            "out",
            Op::Saturate(rounded),
            dp.out,
            "saturate at the format's maximum, never wrap",
        )
    } else {
        b.round(
            "out",
            full,
            RoundMode::Nearest,
            dp.out,
            "out, rounded (cannot exceed its format)",
        )
    };
    finish(b, out, variant, model, pipeline)
}

/// coef·x, exact, with the coefficient from the variant's source (x itself when there is no
/// coefficient multiplier).
fn times_coef(
    b: &mut Builder,
    dp: &Spec,
    variant: Variant,
    x: NodeId,
    name: &str,
    note: &str,
) -> NodeId {
    let coef = match variant.coef {
        CoefSource::One => return x,
        CoefSource::Constant(raw) => b.konst("coef_const", raw as u128, dp.coef),
        CoefSource::Port => b.push("coef", Op::Input(Port::Coef), dp.coef, "input coef"),
    };
    let format = dp.coef.product(b.format(x));
    b.mul(name, coef, x, format, note)
}

/// Tags the output and schedules the graph.
fn finish(
    mut b: Builder,
    out: NodeId,
    variant: Variant,
    model: &DelayModel,
    pipeline: Pipeline,
) -> Graph {
    b.tag(out, Signal::Out);
    let (nodes, budget) = (b.nodes, b.budget);
    let mut graph = Graph {
        nodes,
        output: out,
        schedule: Schedule::default(),
        variant,
    };
    graph.schedule = schedule::schedule(&graph, model, pipeline, budget);
    graph
}

/// y = 1/m to `bits` fraction bits by radix-2 restoring division of 1 by m: one quotient bit
/// per compare-and-subtract, the remainder (below m, so 2·rem < 4) carried in m's raw scale.
fn digit_recurrence(b: &mut Builder, m: NodeId, bits: u32, format: Format) -> NodeId {
    let mf = b.format(m);
    let rem_format = Format::new(2, mf.frac_bits);
    let one = b.konst("rem0", 1u128 << mf.frac_bits, rem_format);
    // q0 = 1 only at m = 1 (then every later bit is 0).
    let q0 = b.push(
        "qd0",
        Op::Ge(one, m),
        Format::new(1, 0),
        "quotient bit 0: 1 >= m",
    );
    let diff = b.push(
        "remd0_sub",
        Op::Sub(one, m),
        rem_format,
        "1 - m (used when 1 >= m)",
    );
    let mut rem = b.push(
        "remd0",
        Op::Select {
            sel: q0,
            yes: diff,
            no: one,
        },
        rem_format,
        "remainder after bit 0",
    );
    let mut acc = q0;
    for i in 1..=bits {
        let two = b.push(
            &format!("remd{i}_x2"),
            Op::Shl(rem, 1),
            rem_format,
            &format!("2 * remainder {}", i - 1),
        );
        let q = b.push(
            &format!("qd{i}"),
            Op::Ge(two, m),
            Format::new(1, 0),
            &format!("quotient bit {i}: 2*rem >= m"),
        );
        acc = b.push(
            &format!("yd{i}"),
            Op::Concat(acc, q),
            Format::new(1, i),
            &format!("quotient bits 0..{i}"),
        );
        if i < bits {
            let sub = b.push(
                &format!("remd{i}_sub"),
                Op::Sub(two, m),
                rem_format,
                "2*rem - m (used when 2*rem >= m)",
            );
            rem = b.push(
                &format!("remd{i}"),
                Op::Select {
                    sel: q,
                    yes: sub,
                    no: two,
                },
                rem_format,
                &format!("remainder after bit {i}"),
            );
        }
    }
    debug_assert_eq!(b.format(acc), format);
    let y = b.push(
        "y0",
        Op::Slice(acc, 0),
        format,
        "y0 = 1/m by digit recurrence, truncated",
    );
    b.tag(y, Signal::Y0)
}

/// The float output (docs/math.md §8): s normalized by c's leading zeros, times y, times the
/// coefficient, normalized again; the exponent is formed from the three counts and packed
/// above the fraction, and one rounding of the packed word carries into the exponent.
#[allow(clippy::too_many_arguments)]
fn float_output(
    b: &mut Builder,
    dp: &Spec,
    path: crate::datapath::spec::FloatPath,
    variant: Variant,
    c: NodeId,
    s: NodeId,
    y: NodeId,
    lz: NodeId,
) -> NodeId {
    let w = dp.config.bits;
    let layout = path.layout;
    let (p, g, work) = (layout.frac_bits, path.guard, path.work_frac);
    let count = |bits: u32| Format::new(crate::datapath::spec::int_bits_for(bits as f64).max(1), 0);

    // s·2^(2·cz) ∈ [1, 4) for c ≠ 0, cz = leading zeros of c.
    let c_raw = b.push(
        "c_raw",
        Op::Slice(c, 0),
        Format::new(w + 1, 0),
        "c's raw code",
    );
    let cz = b.push(
        "cz",
        Op::LeadingZeros(c_raw),
        count(w),
        "leading zeros of c (c = 0 counts as c = 2^-W)",
    );
    let cz_format = b.format(cz);
    let cz2 = b.push(
        "cz2",
        Op::Shl(cz, 1),
        Format::new(cz_format.width() + 1, 0),
        "2 * cz: s's shift",
    );
    let sn = b.push(
        "sn",
        Op::ShlBy {
            x: s,
            amount: cz2,
            max: 2 * w,
        },
        Format::new(2, 2 * w),
        "s << 2cz, in [1, 4)",
    );
    let st = b.round(
        "st",
        sn,
        RoundMode::Truncate,
        Format::new(2, work),
        "normalized s, truncated",
    );
    let yf = b.format(y);
    let t = b.mul(
        "t",
        st,
        y,
        Format::new(2 + yf.int_bits, work + yf.frac_bits),
        "t = st * y, exact",
    );
    let tt = b.round(
        "tt",
        t,
        RoundMode::Truncate,
        Format::new(2, work),
        "t in (1/2, 4), truncated",
    );
    b.tag(tt, Signal::F);
    let ct = times_coef(b, dp, variant, tt, "ct", "coef * tt, exact");
    let ctf = b.format(ct);
    let wct = ctf.width();
    let ct_raw = b.push(
        "ct_raw",
        Op::Slice(ct, 0),
        Format::new(wct, 0),
        "ct's raw code",
    );
    let lz2 = b.push(
        "lz2",
        Op::LeadingZeros(ct_raw),
        count(wct - 1),
        "leading zeros of ct",
    );
    let mant = b.push(
        "mant",
        Op::ShlBy {
            x: ct_raw,
            amount: lz2,
            max: wct - 1,
        },
        Format::new(wct, 0),
        "ct << lz2: its leading one at the top bit",
    );
    // F ≈ ct·2^−(2cz + e): the biased exponent is K + lz − lz2 − 2cz with
    // K = (integer bits of ct − 1) − max_exponent + bias.
    let k =
        ctf.int_bits as i64 - 1 - dp.max_exponent as i64 + layout.bias as i64 + path.offset as i64;
    assert!(k >= 0, "the exponent's constant is non-negative");
    let sum = Format::new(path.sum_bits, 0);
    let kc = b.konst("exp_base", k as u128, sum);
    let up = b.add("exp_up", kc, lz, sum, "K + lz");
    let down = b.add(
        "exp_down",
        lz2,
        cz2,
        Format::new(b.format(lz2).width().max(b.format(cz2).width()) + 1, 0),
        "lz2 + 2cz",
    );
    let eo = b.push(
        "exp_biased",
        Op::Sub(up, down),
        sum,
        "biased exponent (plus the subnormal offset)",
    );
    let frac = b.push(
        "frac_g",
        Op::Slice(mant, wct - 1 - (p + g)),
        Format::new(p + g, 0),
        "fraction below the leading one, with guard bits",
    );
    let field = Format::new(layout.exp_bits, 0);
    let packed_format = Format::new(layout.exp_bits + p, g);
    let pre = if path.subnormal_path {
        let off = b.konst("exp_offset", path.offset as u128, sum);
        let sub = b.push(
            "subnormal",
            Op::Ge(off, eo),
            Format::new(1, 0),
            "the exponent is below the smallest normal",
        );
        let e_field = b.push("exp_field", Op::Sub(eo, off), field, "exponent field");
        let normal = b.push(
            "word_normal",
            Op::Concat(e_field, frac),
            packed_format,
            "exponent and fraction",
        );
        let off1 = b.konst("exp_offset1", path.offset as u128 + 1, sum);
        let shift = b.push(
            "sub_shift_raw",
            Op::Sub(off1, eo),
            sum,
            "1 - biased exponent",
        );
        let shift_bits = crate::datapath::spec::int_bits_for((p + g + 1) as f64);
        let shift = b.push(
            "sub_shift",
            Op::Saturate(shift),
            Format::new(shift_bits, 0),
            "clamped: beyond p+g+1 the fraction is 0",
        );
        let hidden = b.push(
            "mant_h",
            Op::Slice(mant, wct - 1 - (p + g)),
            Format::new(p + g + 1, 0),
            "significand with its leading one",
        );
        let shifted = b.push(
            "mant_sub",
            Op::ShrBy {
                x: hidden,
                amount: shift,
                max: (1 << shift_bits) - 1,
            },
            Format::new(p + g + 1, 0),
            "the subnormal's significand",
        );
        b.push(
            "word",
            Op::Select {
                sel: sub,
                yes: shifted,
                no: normal,
            },
            packed_format,
            "subnormal (exponent field 0) or normal",
        )
    } else {
        let e_field = b.push("exp_field", Op::Slice(eo, 0), field, "exponent field");
        b.push(
            "word",
            Op::Concat(e_field, frac),
            packed_format,
            "exponent and fraction",
        )
    };
    let word = Format::new(layout.width(), 0);
    let rounded = b.push(
        "rounded",
        Op::Round(pre, RoundMode::Nearest),
        word,
        "rounded to nearest; the carry moves into the exponent",
    );
    let nonzero = b.push(
        "nonzero",
        Op::NonZero(ct),
        Format::new(1, 0),
        "ct = 0 only when c = 0 or coef = 0",
    );
    let zero = b.konst("zero", 0, word);
    b.push(
        "out",
        Op::Select {
            sel: nonzero,
            yes: rounded,
            no: zero,
        },
        word,
        "out: exact zero, or the rounded float",
    )
}

/// n·u for a constant n: shifted copies of u summed by a balanced tree of adders.
fn shift_add(b: &mut Builder, n: u64, u: NodeId, format: Format) -> NodeId {
    let bits: Vec<u32> = (0..64).filter(|i| n >> i & 1 == 1).collect();
    if bits.is_empty() {
        return b.konst("nu", 0, format);
    }
    // Raw code of n·u = Σ u << bit; terms are integral raw codes, the result takes `format`.
    let uf = b.format(u);
    let level: Vec<NodeId> = bits
        .iter()
        .map(|&bit| {
            let id = b.shl(u, bit);
            b.nodes[id].format = Format::new(uf.width() + bit, 0);
            id
        })
        .collect();
    let sum = b.sum_tree("nu_sum", level, format.width(), "shift-and-add term");
    b.push(
        "nu",
        Op::Slice(sum, 0),
        format,
        &format!("n*u for constant n = {n} by shift-and-add"),
    )
}

/// y·(2 − q) exactly, as y·(1 − 2^(j−p)) + y·o with the narrow offset o = 1 − q + 2^(j−p)
/// (`bits` = j + 1 wide): a y × o product instead of y × (2 − q). The range analysis keeps
/// |1 − q| < 2^(j−1−p), so o is fixed by the low j + 1 bits L of q alone: o = (L with its low j
/// bits inverted) + 1, the + 1 folded into the y·(…) term ([`Spec::newton_offset_bits`]).
fn newton_offset_update(
    b: &mut Builder,
    k: u32,
    y: NodeId,
    q: NodeId,
    p: u32,
    bits: u32,
    format: Format,
) -> NodeId {
    let j = bits - 1;
    let prev = b.nodes[y].name.clone();
    let low = b.push(
        &format!("q{k}_low"),
        Op::Slice(q, 0),
        Format::new(bits, 0),
        &format!("|1 - q{k}| < 2^-{}: its low {bits} bits fix it", p - j + 1),
    );
    let flipped = b.push(
        &format!("offset{k}_m1"),
        Op::Xor(low, (1u128 << j) - 1),
        Format::new(bits, 0),
        &format!("o - 2^-{p} = 1 - q{k} + 2^-{} - 2^-{p}", p - j),
    );
    let width = b.format(y).width() + p + 2;
    let raw = Format::new(width, 0);
    let yp = b.shl(y, p);
    let yj = b.shl(y, j);
    let base_hi = b.push(
        &format!("base{k}_hi"),
        Op::Sub(yp, yj),
        raw,
        &format!("{prev}*(1 - 2^-{})", p - j),
    );
    let base = b.add(
        &format!("base{k}"),
        base_hi,
        y,
        raw,
        &format!("{prev}*(1 - 2^-{} + 2^-{p})", p - j),
    );
    let corr_format = Format::new(b.format(y).width() + bits, 0);
    let corr = b.mul(
        &format!("corr{k}"),
        y,
        flipped,
        corr_format,
        &format!("{prev}*(o - 2^-{p})"),
    );
    let sum = b.add(
        &format!("yq{k}_raw"),
        base,
        corr,
        raw,
        &format!("{prev}*(2 - q{k}), exact"),
    );
    b.push(
        &format!("yq{k}"),
        Op::Slice(sum, 0),
        format,
        "the raw product in its format",
    )
}

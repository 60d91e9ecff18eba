//! The one walk from graph to Verilog: every node becomes one snippet of its [`Op`] kind (the
//! `Line` variants, rendered by `rtl_templates/schlick_unit.v`) in the stage the schedule
//! gives it, and every value read in a later stage travels through registers
//! `p<level>_<name>` derived from the graph's edges.

use crate::datapath::graph::{Graph, NodeId, Op, Port, RoundMode};

/// The ROM submodule a `Table` node is: the seed table (named `y0`) is `<top>_recip_rom` with
/// output port `y0`; any other table (the multipartite and polynomial reciprocals') is
/// `<top>_<node>_rom` with output port `value`.
pub(crate) fn rom_module(graph: &Graph, id: NodeId, top: &str) -> (String, &'static str) {
    let name = &graph.nodes[id].name;
    if name == "y0" {
        (format!("{top}_recip_rom"), "y0")
    } else {
        (format!("{top}_{name}_rom"), "value")
    }
}

/// A declared wire or register.
#[derive(Clone, Debug)]
pub(crate) struct Net {
    pub(crate) name: String,
    pub(crate) width: u32,
}

impl Net {
    fn new(name: impl Into<String>, width: u32) -> Net {
        Net {
            name: name.into(),
            width,
        }
    }

    /// `[msb:0] ` (empty for one bit).
    pub(crate) fn range(&self) -> String {
        range(self.width)
    }
}

/// `[msb:0] ` of a width (empty for one bit).
pub(crate) fn range(width: u32) -> String {
    if width == 1 {
        String::new()
    } else {
        format!("[{}:0] ", width - 1)
    }
}

/// One line of combinational Verilog; the template gives each its text.
#[derive(Clone, Debug)]
pub(crate) enum Line {
    /// `wire dst = expr;`
    Assign { dst: Net, expr: Expr },
    /// `{pieces} = src`: part selects, every dropped bit in a piece named `*unused*`.
    Split { pieces: Vec<Net>, src: String },
    /// A submodule instance: `module inst (.in_port(input), .out_port(output));`.
    Instance {
        module: String,
        instance: String,
        in_port: String,
        input: String,
        out_port: String,
        output: Net,
    },
}

/// A line with its comment.
#[derive(Clone, Debug)]
pub(crate) struct OpLine {
    pub(crate) line: Line,
    pub(crate) comment: String,
}

/// One register loaded from `next`.
#[derive(Clone, Debug)]
pub(crate) struct Reg {
    pub(crate) net: Net,
    pub(crate) next: String,
    pub(crate) carried: bool,
}

/// One pipeline stage as the template renders it.
#[derive(Clone, Debug)]
pub(crate) struct StageView {
    pub(crate) index: u32,
    pub(crate) computes: String,
    pub(crate) formats: String,
    pub(crate) ops: Vec<OpLine>,
    pub(crate) regs: Vec<Reg>,
    pub(crate) valid: String,
    pub(crate) valid_in: String,
}

/// A sized hexadecimal literal.
pub(crate) fn lit(value: u128, width: u32) -> String {
    format!("{width}'h{value:x}")
}

/// A binary operator of an [`Expr`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BinOp {
    Mul,
    Add,
    Sub,
    Xor,
    /// Left shift by a variable amount.
    Shl,
    /// Right shift by a variable amount.
    Shr,
    /// Unsigned `>=`, one bit.
    Ge,
}

/// An operation's right-hand side, independent of the language: the Verilog and the VHDL
/// emitters render the same tree (`Display` is the Verilog, [`crate::rtl::vhdl`] the VHDL),
/// so the two cannot compute different things.
#[derive(Clone, Debug)]
pub(crate) enum Expr {
    /// A net, register, port or constant of a width.
    Name(String, u32),
    /// A sized literal.
    Lit(u128, u32),
    /// Zero-extended to a width (never to its own).
    Zext(Box<Expr>, u32),
    /// `a op b`.
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// The value followed by this many zero bits.
    Append(Box<Expr>, u32),
    /// `{hi, lo}`.
    Concat(Box<Expr>, Box<Expr>),
    /// One bit: any bit set.
    AnyOne(Box<Expr>),
    /// `sel ? yes : no` (sel one bit).
    Select(Box<Expr>, Box<Expr>, Box<Expr>),
}

impl Expr {
    /// The width of the value as written: a product is as wide as its operands together
    /// (VHDL's rule; Verilog's assignment context truncates it to the net, which is the
    /// operation's natural width either way).
    pub(crate) fn width(&self) -> u32 {
        match self {
            Expr::Name(_, w) | Expr::Lit(_, w) | Expr::Zext(_, w) => *w,
            Expr::Bin(BinOp::Mul, a, b) | Expr::Concat(a, b) => a.width() + b.width(),
            Expr::Bin(BinOp::Ge, ..) | Expr::AnyOne(_) => 1,
            Expr::Bin(BinOp::Shl | BinOp::Shr, a, _) => a.width(),
            Expr::Bin(_, a, b) => a.width().max(b.width()),
            Expr::Append(x, k) => x.width() + k,
            Expr::Select(_, y, n) => y.width().max(n.width()),
        }
    }

    fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
        Expr::Bin(op, Box::new(a), Box::new(b))
    }
}

impl std::fmt::Display for Expr {
    /// The Verilog text.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expr::Name(name, _) => write!(f, "{name}"),
            Expr::Lit(v, w) => write!(f, "{}", lit(*v, *w)),
            Expr::Zext(x, to) => write!(f, "{{{}'d0, {x}}}", to - x.width()),
            Expr::Bin(op, a, b) => {
                let op = match op {
                    BinOp::Mul => "*",
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Xor => "^",
                    BinOp::Shl => "<<",
                    BinOp::Shr => ">>",
                    BinOp::Ge => ">=",
                };
                write!(f, "{a} {op} {b}")
            }
            Expr::Append(x, k) => write!(f, "{{{x}, {k}'d0}}"),
            Expr::Concat(hi, lo) => write!(f, "{{{hi}, {lo}}}"),
            Expr::AnyOne(x) => write!(f, "|{x}"),
            Expr::Select(sel, yes, no) => match **sel {
                Expr::Name(..) => write!(f, "{sel} ? {yes} : {no}"),
                _ => write!(f, "({sel}) ? {yes} : {no}"),
            },
        }
    }
}

/// `expr` zero-extended to `to` bits.
fn zext(expr: Expr, to: u32) -> Expr {
    let width = expr.width();
    assert!(width <= to, "zext of {expr} ({width}) to {to}");
    if width == to {
        expr
    } else {
        Expr::Zext(Box::new(expr), to)
    }
}

/// A localparam: a constant node that some operation reads.
#[derive(Clone, Debug)]
pub(crate) struct Constant {
    pub(crate) name: String,
    pub(crate) width: u32,
    pub(crate) value: u128,
    /// Its value and format, for the comment.
    pub(crate) comment: String,
}

impl std::fmt::Display for Constant {
    /// The Verilog declaration.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "localparam {}{} = {}; // {}",
            range(self.width),
            self.name,
            lit(self.value, self.width),
            self.comment
        )
    }
}

/// The leading-zero counter module of an `LeadingZeros` node: `base` for d's (the exponent),
/// `<base>_<node>` for every other normalization.
pub(crate) fn lzc_module(graph: &Graph, id: NodeId, base: &str) -> String {
    if graph.counts_d_zeros(id) {
        base.to_string()
    } else {
        format!("{base}_{}", graph.nodes[id].name)
    }
}

/// The register holding node `id` at register level `level` (inputs: the port at level 0).
pub fn register_name(graph: &Graph, id: NodeId, level: u32) -> String {
    let node = &graph.nodes[id];
    match node.op {
        Op::Input(port) if level == 0 => format!("{}_in", port.name()),
        _ => format!("p{level}_{}", node.name),
    }
}

/// Names of the top module's ports, which no wire may take.
pub(crate) const PORTS: [&str; 9] = [
    "clk",
    "rst",
    "ce",
    "in_valid",
    "c_in",
    "n_in",
    "coef_in",
    "out_valid",
    "out",
];

/// The wire holding node `id`'s value in its own stage: its name, or `<name>_next` where the
/// name is a port's (the output `out`).
pub fn wire_name(graph: &Graph, id: NodeId) -> String {
    let name = &graph.nodes[id].name;
    if PORTS.contains(&name.as_str()) {
        format!("{name}_next")
    } else {
        name.clone()
    }
}

/// The constant's localparam name.
fn const_name(graph: &Graph, id: NodeId) -> String {
    graph.nodes[id].name.to_uppercase()
}

/// The register levels at which each node is held: from its own stage (inputs: 1) to one
/// before the last stage that reads it; the output also at the last level.
pub fn register_levels(graph: &Graph) -> Vec<std::ops::Range<u32>> {
    let stage = &graph.schedule.stage;
    let users = graph.users();
    (0..graph.nodes.len())
        .map(|id| {
            if matches!(graph.nodes[id].op, Op::Const(_)) {
                return 0..0;
            }
            let last_read = users[id].iter().map(|&u| stage[u]).max().unwrap_or(0);
            let first = stage[id].max(1);
            let end = if id == graph.output {
                graph.latency() + 1
            } else {
                last_read
            };
            first..end.max(first)
        })
        .collect()
}

/// The stages and constants of a scheduled graph. `lzc` names the leading-zero counters, `top`
/// prefixes the ROMs ([`rom_module`]).
pub(crate) fn stages(graph: &Graph, lzc: &str, top: &str) -> (Vec<Constant>, Vec<StageView>) {
    let stage = &graph.schedule.stage;
    let levels = register_levels(graph);
    // How node `id` is read in stage `s`.
    let read = |id: NodeId, s: u32| -> Expr {
        let name = match graph.nodes[id].op {
            Op::Const(_) => const_name(graph, id),
            _ if stage[id] == s && !matches!(graph.nodes[id].op, Op::Input(_)) => {
                wire_name(graph, id)
            }
            _ => register_name(graph, id, s - 1),
        };
        Expr::Name(name, graph.nodes[id].format.width())
    };
    let users = graph.users();
    let constants = graph
        .nodes
        .iter()
        .enumerate()
        .filter_map(|(id, n)| match n.op {
            // A constant no operation reads (a specialized exponent folded into
            // shift-and-add terms) is not declared.
            Op::Const(_) if users[id].is_empty() => None,
            Op::Const(v) => Some(Constant {
                name: const_name(graph, id),
                width: n.format.width(),
                value: v,
                comment: format!("{} ({})", n.format.value(v), n.format.notation()),
            }),
            _ => None,
        })
        .collect();
    let mut views = Vec::new();
    for s in 1..=graph.latency() {
        let mut ops = Vec::new();
        let mut names = Vec::new();
        for (id, node) in graph.nodes.iter().enumerate() {
            if stage[id] != s || matches!(node.op, Op::Input(_) | Op::Const(_)) {
                continue;
            }
            if node.signal.is_some() {
                names.push(format!("{} {}", node.name, node.format.notation()));
            }
            node_lines(graph, id, &|o| read(o, s), lzc, top, &mut ops);
        }
        let regs = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|&(id, _)| levels[id].contains(&s))
            .map(|(id, node)| {
                let own = stage[id] == s && !matches!(node.op, Op::Input(_));
                Reg {
                    net: Net::new(register_name(graph, id, s), node.format.width()),
                    next: if own {
                        wire_name(graph, id)
                    } else {
                        register_name(graph, id, s - 1)
                    },
                    carried: !own,
                }
            })
            .collect();
        let computes: Vec<&str> = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|&(id, n)| stage[id] == s && n.signal.is_some())
            .map(|(_, n)| n.name.as_str())
            .collect();
        views.push(StageView {
            index: s,
            computes: if computes.is_empty() {
                "partial results".into()
            } else {
                computes.join(", ")
            },
            formats: names.join(", "),
            ops,
            regs,
            valid: format!("p{s}_valid"),
            valid_in: if s == 1 {
                "in_valid".into()
            } else {
                format!("p{}_valid", s - 1)
            },
        });
    }
    (constants, views)
}

/// Emits the natural result of `id` into `<name>_full` (or `<name>` directly when it already
/// has the node's width), then fits it into the node's width.
fn node_lines(
    graph: &Graph,
    id: NodeId,
    read: &dyn Fn(NodeId) -> Expr,
    lzc: &str,
    top: &str,
    out: &mut Vec<OpLine>,
) {
    let node = &graph.nodes[id];
    let wire = wire_name(graph, id);
    let name = wire.as_str();
    let width = node.format.width();
    let natural = graph.natural_width(id);
    let w = |i: NodeId| graph.nodes[i].format.width();
    let note = node.note.clone();
    let mut push = |line: Line, comment: String| out.push(OpLine { line, comment });
    let zread = |i: NodeId, to: u32| zext(read(i), to);
    let bin = |op: BinOp, a: NodeId, b: NodeId| Expr::bin(op, zread(a, natural), zread(b, natural));
    // The natural result's expression and its lowest kept bit.
    let (expr, lo): (Expr, u32) = match node.op {
        Op::Input(_) | Op::Const(_) => return,
        Op::Mul(a, b) => (bin(BinOp::Mul, a, b), 0),
        Op::Add(a, b) => (bin(BinOp::Add, a, b), 0),
        Op::Sub(a, b) => (bin(BinOp::Sub, a, b), 0),
        Op::Shl(x, k) => (Expr::Append(Box::new(read(x)), k), 0),
        Op::Xor(x, v) => (Expr::bin(BinOp::Xor, read(x), Expr::Lit(v, w(x))), 0),
        Op::Slice(x, lo) => (read(x), lo),
        Op::Round(x, mode) => {
            let (from, to) = (graph.nodes[x].format.frac_bits, node.format.frac_bits);
            if to >= from {
                let k = to - from;
                let e = if k == 0 {
                    read(x)
                } else {
                    Expr::Append(Box::new(read(x)), k)
                };
                (e, 0)
            } else if mode == RoundMode::Nearest {
                let k = from - to;
                let sum = Net::new(format!("{name}_rnd"), w(x) + 1);
                push(
                    Line::Assign {
                        dst: sum.clone(),
                        expr: Expr::bin(
                            BinOp::Add,
                            zread(x, w(x) + 1),
                            zext(Expr::Lit(1u128 << (k - 1), k), w(x) + 1),
                        ),
                    },
                    format!("round to nearest: add half an ulp of the {to}-bit fraction"),
                );
                (Expr::Name(sum.name, sum.width), k)
            } else {
                (read(x), from - to)
            }
        }
        Op::Saturate(x) => {
            let src = read(x).to_string();
            let over = w(x) - width;
            let hi = Net::new(format!("{name}_overflow"), over);
            let value = Net::new(format!("{name}_value"), width);
            push(
                Line::Split {
                    pieces: vec![hi.clone(), value.clone()],
                    src,
                },
                "bits above the format, value".into(),
            );
            push(
                Line::Assign {
                    dst: Net::new(name, width),
                    expr: Expr::Select(
                        Box::new(Expr::AnyOne(Box::new(Expr::Name(hi.name, hi.width)))),
                        Box::new(Expr::Lit(node.format.max_raw(), width)),
                        Box::new(Expr::Name(value.name, value.width)),
                    ),
                },
                note,
            );
            return;
        }
        Op::LeadingZeros(x) => {
            let f = graph.nodes[x].format;
            let int = Net::new(format!("{name}_int"), f.int_bits);
            let mut pieces = vec![int.clone()];
            if f.frac_bits > 0 {
                pieces.push(Net::new(format!("{name}_unused_frac"), f.frac_bits));
            }
            push(
                Line::Split {
                    pieces,
                    src: read(x).to_string(),
                },
                "integer part (the value is at least 1)".into(),
            );
            push(
                Line::Instance {
                    module: lzc_module(graph, id, lzc),
                    instance: format!("{name}_lzc"),
                    in_port: "x".into(),
                    input: int.name,
                    out_port: "count".into(),
                    output: Net::new(name, width),
                },
                note,
            );
            return;
        }
        Op::ShlBy { x, amount, .. } => (Expr::bin(BinOp::Shl, zread(x, natural), read(amount)), 0),
        Op::ShrBy { x, amount, .. } => (Expr::bin(BinOp::Shr, read(x), read(amount)), 0),
        Op::Ge(a, b) => {
            let both = w(a).max(w(b));
            (Expr::bin(BinOp::Ge, zread(a, both), zread(b, both)), 0)
        }
        Op::NonZero(x) => (Expr::AnyOne(Box::new(read(x))), 0),
        Op::Select { sel, yes, no } => (
            Expr::Select(
                Box::new(read(sel)),
                Box::new(zread(yes, natural)),
                Box::new(zread(no, natural)),
            ),
            0,
        ),
        Op::Concat(hi, lo) => (Expr::Concat(Box::new(read(hi)), Box::new(read(lo))), 0),
        Op::Table { index, .. } => {
            let (module, port) = rom_module(graph, id, top);
            push(
                Line::Instance {
                    module,
                    instance: format!("{name}_rom"),
                    in_port: "index".into(),
                    input: read(index).to_string(),
                    out_port: port.into(),
                    output: Net::new(name, width),
                },
                note,
            );
            return;
        }
    };
    let src_width = match node.op {
        Op::Slice(x, _) => w(x),
        Op::Round(x, RoundMode::Truncate) if lo > 0 => w(x),
        Op::Round(x, RoundMode::Nearest) if lo > 0 => w(x) + 1,
        _ => natural,
    };
    fit(name, expr, src_width, lo, width, note, &mut push);
}

/// Bits [lo, lo + width) of `expr` (`src_width` bits) into wire `name`, zero-extended when
/// fewer are there; bits above are the range analysis' headroom (zero for legal inputs),
/// bits below are what rounding drops. Both go to `*_unused_*` wires.
fn fit(
    name: &str,
    expr: Expr,
    src_width: u32,
    lo: u32,
    width: u32,
    note: String,
    push: &mut dyn FnMut(Line, String),
) {
    if lo == 0 && src_width == width {
        push(
            Line::Assign {
                dst: Net::new(name, width),
                expr,
            },
            note,
        );
        return;
    }
    let src = if let Expr::Name(identifier, _) = expr {
        identifier
    } else {
        let full = Net::new(format!("{name}_full"), src_width);
        push(
            Line::Assign {
                dst: full.clone(),
                expr,
            },
            "at its natural width".into(),
        );
        full.name
    };
    let take = src_width.saturating_sub(lo).min(width);
    let hi = src_width.saturating_sub(lo + width);
    let mut pieces = Vec::new();
    if hi > 0 {
        pieces.push(Net::new(format!("{name}_unused_hi"), hi));
    }
    let part = if take < width {
        format!("{name}_part")
    } else {
        name.to_string()
    };
    if take > 0 {
        pieces.push(Net::new(&part, take));
    }
    if lo.min(src_width) > 0 {
        pieces.push(Net::new(format!("{name}_unused_lo"), lo.min(src_width)));
    }
    push(Line::Split { pieces, src }, note.clone());
    if take < width {
        let expr = if take == 0 {
            Expr::Lit(0, width)
        } else {
            zext(Expr::Name(part, take), width)
        };
        push(
            Line::Assign {
                dst: Net::new(name, width),
                expr,
            },
            "zero-extended into its format".into(),
        );
    }
}

/// The data input ports a graph reads: (port name, vectors column, width).
pub fn input_ports(graph: &Graph) -> Vec<(String, Port, u32)> {
    graph
        .ports()
        .into_iter()
        .map(|(id, p)| {
            (
                format!("{}_in", p.name()),
                p,
                graph.nodes[id].format.width(),
            )
        })
        .collect()
}

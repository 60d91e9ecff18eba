//! The one walk from graph to Verilog: every node becomes one snippet of its [`Op`] kind (the
//! `Line` variants, rendered by `rtl_templates/schlick_unit.v`) in the stage the schedule
//! gives it, and every value read in a later stage travels through registers
//! `p<level>_<name>` derived from the graph's edges.

use crate::datapath::graph::{Graph, NodeId, Op, Port, RoundMode};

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
    Assign { dst: Net, expr: String },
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

/// `expr` (of `width` bits) zero-extended to `to` bits.
fn zext(expr: &str, width: u32, to: u32) -> String {
    assert!(width <= to, "zext of {expr} ({width}) to {to}");
    if width == to {
        expr.to_string()
    } else {
        format!("{{{}'d0, {expr}}}", to - width)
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

/// The stages and constants of a scheduled graph. `lzc` and `rom` name the submodules.
pub(crate) fn stages(graph: &Graph, lzc: &str, rom: &str) -> (Vec<String>, Vec<StageView>) {
    let stage = &graph.schedule.stage;
    let levels = register_levels(graph);
    // How node `id` is read in stage `s`.
    let read = |id: NodeId, s: u32| -> String {
        match graph.nodes[id].op {
            Op::Const(_) => const_name(graph, id),
            _ if stage[id] == s && !matches!(graph.nodes[id].op, Op::Input(_)) => {
                wire_name(graph, id)
            }
            _ => register_name(graph, id, s - 1),
        }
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
            Op::Const(v) => Some(format!(
                "localparam {}{} = {}; // {} ({})",
                range(n.format.width()),
                const_name(graph, id),
                lit(v, n.format.width()),
                n.format.value(v),
                n.format.notation()
            )),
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
            node_lines(graph, id, &|o| read(o, s), lzc, rom, &mut ops);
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
    read: &dyn Fn(NodeId) -> String,
    lzc: &str,
    rom: &str,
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
    // The natural result's expression and its lowest kept bit.
    let (expr, lo): (String, u32) = match node.op {
        Op::Input(_) | Op::Const(_) => return,
        Op::Mul(a, b) => (
            format!(
                "{} * {}",
                zext(&read(a), w(a), natural),
                zext(&read(b), w(b), natural)
            ),
            0,
        ),
        Op::Add(a, b) => (
            format!(
                "{} + {}",
                zext(&read(a), w(a), natural),
                zext(&read(b), w(b), natural)
            ),
            0,
        ),
        Op::Sub(a, b) => (
            format!(
                "{} - {}",
                zext(&read(a), w(a), natural),
                zext(&read(b), w(b), natural)
            ),
            0,
        ),
        Op::Shl(x, k) => (format!("{{{}, {k}'d0}}", read(x)), 0),
        Op::Xor(x, v) => (format!("{} ^ {}", read(x), lit(v, w(x))), 0),
        Op::Slice(x, lo) => (read(x), lo),
        Op::Round(x, mode) => {
            let (from, to) = (graph.nodes[x].format.frac_bits, node.format.frac_bits);
            if to >= from {
                let k = to - from;
                let e = if k == 0 {
                    read(x)
                } else {
                    format!("{{{}, {k}'d0}}", read(x))
                };
                (e, 0)
            } else if mode == RoundMode::Nearest {
                let k = from - to;
                let sum = Net::new(format!("{name}_rnd"), w(x) + 1);
                push(
                    Line::Assign {
                        dst: sum.clone(),
                        expr: format!(
                            "{} + {}",
                            zext(&read(x), w(x), w(x) + 1),
                            zext(&lit(1u128 << (k - 1), k), k, w(x) + 1)
                        ),
                    },
                    format!("round to nearest: add half an ulp of the {to}-bit fraction"),
                );
                (sum.name, k)
            } else {
                (read(x), from - to)
            }
        }
        Op::Saturate(x) => {
            let src = read(x);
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
                    expr: format!(
                        "(|{}) ? {} : {}",
                        hi.name,
                        lit(node.format.max_raw(), width),
                        value.name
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
                    src: read(x),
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
        Op::ShlBy { x, amount, .. } => (
            format!("{} << {}", zext(&read(x), w(x), natural), read(amount)),
            0,
        ),
        Op::ShrBy { x, amount, .. } => (format!("{} >> {}", read(x), read(amount)), 0),
        Op::Ge(a, b) => {
            let both = w(a).max(w(b));
            (
                format!(
                    "{} >= {}",
                    zext(&read(a), w(a), both),
                    zext(&read(b), w(b), both)
                ),
                0,
            )
        }
        Op::NonZero(x) => (format!("|{}", read(x)), 0),
        Op::Select { sel, yes, no } => (
            format!(
                "{} ? {} : {}",
                read(sel),
                zext(&read(yes), w(yes), natural),
                zext(&read(no), w(no), natural)
            ),
            0,
        ),
        Op::Concat(hi, lo) => (format!("{{{}, {}}}", read(hi), read(lo)), 0),
        Op::Table { index, .. } => {
            push(
                Line::Instance {
                    module: rom.into(),
                    instance: format!("{name}_rom"),
                    in_port: "index".into(),
                    input: read(index),
                    out_port: "y0".into(),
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
    fit(name, &expr, src_width, lo, width, note, &mut push);
}

/// Bits [lo, lo + width) of `expr` (`src_width` bits) into wire `name`, zero-extended when
/// fewer are there; bits above are the range analysis' headroom (zero for legal inputs),
/// bits below are what rounding drops. Both go to `*_unused_*` wires.
fn fit(
    name: &str,
    expr: &str,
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
                expr: expr.into(),
            },
            note,
        );
        return;
    }
    let identifier = expr.chars().all(|ch| ch.is_alphanumeric() || ch == '_');
    let src = if identifier {
        expr.to_string()
    } else {
        let full = Net::new(format!("{name}_full"), src_width);
        push(
            Line::Assign {
                dst: full.clone(),
                expr: expr.into(),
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
            lit(0, width)
        } else {
            zext(&part, take, width)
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

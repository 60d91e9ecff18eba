//! VHDL-2008 generation (issue 22): the same graph walk as the Verilog ([`emit::stages`]), the
//! same register names, header, hash and submodules, rendered from `rtl_templates/*.vhd`.
//!
//! Every operation's right-hand side is the [`Expr`] tree the Verilog prints; this module only
//! spells it in `numeric_std`: every data net is `unsigned(w-1 downto 0)` (one-bit nets too),
//! widths are made explicit with `resize` where Verilog's assignment context would extend or
//! truncate, conditions become conditional signal assignments. The reciprocal ROM is a
//! constant array, the leading-zero counter a priority chain. The only name that differs
//! from the Verilog is the output port: VHDL reserves `out`, so it is `result`.

use super::emit::{self, BinOp, Expr, Line, Net, StageView};
use super::{Interface, RtlDesign, RtlOptions};
use crate::datapath::Datapath;
use askama::Template;

/// The output port's name in VHDL (`out` is a reserved word there).
pub const OUT_PORT: &str = "result";

/// VHDL-2008 reserved words (IEEE 1076-2008 §15.10), for the wires that take a node's name.
const RESERVED: [&str; 115] = [
    "abs",
    "access",
    "after",
    "alias",
    "all",
    "and",
    "architecture",
    "array",
    "assert",
    "assume",
    "assume_guarantee",
    "attribute",
    "begin",
    "block",
    "body",
    "buffer",
    "bus",
    "case",
    "component",
    "configuration",
    "constant",
    "context",
    "cover",
    "default",
    "disconnect",
    "downto",
    "else",
    "elsif",
    "end",
    "entity",
    "exit",
    "fairness",
    "file",
    "for",
    "force",
    "function",
    "generate",
    "generic",
    "group",
    "guarded",
    "if",
    "impure",
    "in",
    "inertial",
    "inout",
    "is",
    "label",
    "library",
    "linkage",
    "literal",
    "loop",
    "map",
    "mod",
    "nand",
    "new",
    "next",
    "nor",
    "not",
    "null",
    "of",
    "on",
    "open",
    "or",
    "others",
    "out",
    "package",
    "parameter",
    "port",
    "postponed",
    "procedure",
    "process",
    "property",
    "protected",
    "pure",
    "range",
    "record",
    "register",
    "reject",
    "release",
    "rem",
    "report",
    "restrict",
    "restrict_guarantee",
    "return",
    "rol",
    "ror",
    "select",
    "sequence",
    "severity",
    "shared",
    "signal",
    "sla",
    "sll",
    "sra",
    "srl",
    "strong",
    "subtype",
    "then",
    "to",
    "transport",
    "type",
    "unaffected",
    "units",
    "until",
    "use",
    "variable",
    "vmode",
    "vprop",
    "vunit",
    "wait",
    "when",
    "while",
    "with",
    "xnor",
    "xor",
];

/// Whether a name is a VHDL-2008 reserved word (VHDL ignores case).
pub fn is_reserved(name: &str) -> bool {
    RESERVED.contains(&name.to_ascii_lowercase().as_str())
}

/// A name as VHDL can take it: a reserved word gets the suffix `_v` (no node of today's
/// graphs is named so; the suffix keeps a future one legal).
fn ident(name: &str) -> String {
    if is_reserved(name) {
        format!("{name}_v")
    } else {
        name.to_string()
    }
}

/// The VHDL type of a data net.
pub fn ty(width: u32) -> String {
    format!("unsigned({} downto 0)", width - 1)
}

/// A sized VHDL-2008 hexadecimal bit-string literal (`12x"0ab"`; `x"ab"` when whole digits).
pub fn lit(value: u128, width: u32) -> String {
    let digits = width.div_ceil(4) as usize;
    if width.is_multiple_of(4) {
        format!("x\"{value:0digits$x}\"")
    } else {
        format!("{width}x\"{value:0digits$x}\"")
    }
}

fn unzext(e: &Expr) -> &Expr {
    match e {
        Expr::Zext(x, _) => x,
        _ => e,
    }
}

/// An unsigned expression with the width [`Expr::width`] gives.
fn expr(e: &Expr) -> String {
    match e {
        Expr::Name(name, _) => ident(name),
        Expr::Lit(v, w) => lit(*v, *w),
        Expr::Zext(x, to) => match **x {
            Expr::Lit(v, _) => lit(v, *to),
            _ => format!("resize({}, {to})", expr(x)),
        },
        Expr::Bin(op, a, b) => {
            let (a, b) = (expr(a), expr(b));
            match op {
                BinOp::Mul => format!("{a} * {b}"),
                BinOp::Add => format!("{a} + {b}"),
                BinOp::Sub => format!("{a} - {b}"),
                BinOp::Xor => format!("{a} xor {b}"),
                BinOp::Shl => format!("shift_left({a}, to_integer({b}))"),
                BinOp::Shr => format!("shift_right({a}, to_integer({b}))"),
                BinOp::Ge => unreachable!("a comparison is a condition"),
            }
        }
        Expr::Append(x, k) => format!("{} & \"{}\"", expr(x), "0".repeat(*k as usize)),
        Expr::Concat(hi, lo) => format!("{} & {}", expr(hi), expr(lo)),
        Expr::AnyOne(_) | Expr::Select(..) => unreachable!("conditions only at the top"),
    }
}

/// An unsigned expression of exactly `to` bits: Verilog's assignment context, made explicit
/// (`resize` keeps the low bits, as the Verilog assignment does).
fn sized(e: &Expr, to: u32) -> String {
    match e {
        _ if e.width() == to => expr(e),
        Expr::Lit(v, _) => lit(*v, to),
        // The product of the operands themselves: the same low `to` bits as the product of
        // their zero extensions.
        Expr::Bin(BinOp::Mul, a, b) => {
            format!("resize({} * {}, {to})", expr(unzext(a)), expr(unzext(b)))
        }
        _ => format!("resize({}, {to})", expr(e)),
    }
}

/// A boolean condition of a one-bit expression.
fn cond(e: &Expr) -> String {
    match e {
        Expr::Name(name, 1) => format!("{}(0) = '1'", ident(name)),
        Expr::AnyOne(x) => format!("{} /= 0", expr(x)),
        // numeric_std compares unsigned values of any two widths by value.
        Expr::Bin(BinOp::Ge, a, b) => format!("{} >= {}", expr(unzext(a)), expr(unzext(b))),
        _ => unreachable!("not a one-bit condition: {e}"),
    }
}

/// The right-hand side of a concurrent assignment to a net of `to` bits.
fn rhs(e: &Expr, to: u32) -> String {
    match e {
        Expr::Select(sel, yes, no) => {
            format!(
                "{} when {} else {}",
                sized(yes, to),
                cond(sel),
                sized(no, to)
            )
        }
        Expr::AnyOne(_) | Expr::Bin(BinOp::Ge, ..) => {
            assert_eq!(to, 1, "a condition into {to} bits");
            format!("\"1\" when {} else \"0\"", cond(e))
        }
        _ => sized(e, to),
    }
}

/// One concurrent statement of a stage.
struct Stmt {
    /// Its text, without indentation.
    text: String,
    /// A comment line before it (`Split`'s), or empty.
    before: String,
}

/// One stage in VHDL: its declarations and statements.
struct VStage {
    index: u32,
    computes: String,
    formats: String,
    /// (signal, type, comment).
    signals: Vec<(String, String, String)>,
    stmts: Vec<Stmt>,
    valid: String,
    valid_in: String,
    /// (register, next, width).
    regs: Vec<(String, String, u32)>,
}

fn vstage(st: &StageView) -> VStage {
    let mut signals = Vec::new();
    let mut stmts = Vec::new();
    let mut declare = |net: &Net, comment: &str| {
        signals.push((ident(&net.name), ty(net.width), comment.to_string()));
    };
    for op in &st.ops {
        match &op.line {
            Line::Assign { dst, expr } => {
                declare(dst, "");
                stmts.push(Stmt {
                    text: format!(
                        "{} <= {}; -- {}",
                        ident(&dst.name),
                        rhs(expr, dst.width),
                        op.comment
                    ),
                    before: String::new(),
                });
            }
            Line::Split { pieces, src } => {
                // The pieces, most significant first, cover the source exactly.
                let mut hi: u32 = pieces.iter().map(|p| p.width).sum();
                for (i, piece) in pieces.iter().enumerate() {
                    declare(piece, "");
                    let lo = hi - piece.width;
                    stmts.push(Stmt {
                        text: format!(
                            "{} <= {}({} downto {lo});",
                            ident(&piece.name),
                            ident(src),
                            hi - 1
                        ),
                        before: if i == 0 {
                            op.comment.clone()
                        } else {
                            String::new()
                        },
                    });
                    hi = lo;
                }
            }
            Line::Instance {
                module,
                instance,
                in_port,
                input,
                out_port,
                output,
            } => {
                declare(output, "");
                stmts.push(Stmt {
                    text: format!(
                        "{instance} : entity work.{module} port map ({in_port} => {}, {out_port} => {}); -- {}",
                        ident(input),
                        ident(&output.name),
                        op.comment
                    ),
                    before: String::new(),
                });
            }
        }
    }
    for reg in &st.regs {
        declare(&reg.net, if reg.carried { "carried" } else { "" });
    }
    VStage {
        index: st.index,
        computes: st.computes.clone(),
        formats: st.formats.clone(),
        signals,
        stmts,
        valid: st.valid.clone(),
        valid_in: st.valid_in.clone(),
        regs: st
            .regs
            .iter()
            .map(|r| (ident(&r.net.name), ident(&r.next), r.net.width))
            .collect(),
    }
}

#[derive(Template)]
#[template(path = "schlick_unit.vhd", escape = "none")]
struct TopTemplate<'a> {
    header: &'a [String],
    top: &'a str,
    ports: &'a [String],
    /// (name, type, literal, comment)
    constants: &'a [(String, String, String, String)],
    stages: &'a [VStage],
    out_reg: &'a str,
    out_valid_reg: &'a str,
    out_port: &'a str,
    /// (port, register) of the co-simulation probes.
    probes: &'a [(String, String)],
}

#[derive(Template)]
#[template(path = "lzc.vhd", escape = "none")]
struct LzcTemplate<'a> {
    header: &'a [String],
    module: &'a str,
    what: &'a str,
    in_type: String,
    out_type: String,
    /// (count literal, input bit)
    rows: Vec<(String, u32)>,
    default: String,
}

#[derive(Template)]
#[template(path = "recip_rom.vhd", escape = "none")]
struct RomTemplate<'a> {
    header: &'a [String],
    module: &'a str,
    port: &'a str,
    description: &'a [String],
    index_type: String,
    out_type: String,
    entries: Vec<(u128, String, String)>,
    last: usize,
}

/// The VHDL port declarations of the pipeline (the Verilog's, `out` named [`OUT_PORT`]).
fn ports(dp: &Datapath) -> Vec<String> {
    let mut ports = vec![
        "clk : in std_logic".to_string(),
        "rst : in std_logic".to_string(),
        "ce : in std_logic".to_string(),
        "in_valid : in std_logic".to_string(),
    ];
    for (port, _, width) in emit::input_ports(&dp.graph) {
        ports.push(format!("{port} : in {}", ty(width)));
    }
    ports.push("out_valid : out std_logic".to_string());
    ports.push(format!("{OUT_PORT} : out {}", ty(dp.out.width())));
    ports
}

/// Renders the VHDL-2008 of a datapath: the same entities as the Verilog's modules, one file
/// each (`<name>.vhd`, leaf entities first), and the manifest (with `"hdl": "vhdl"`). The
/// AXI4-Stream wrapper is Verilog only. Deterministic, as the Verilog.
pub fn generate(dp: &Datapath, options: &RtlOptions) -> RtlDesign {
    generate_probed(dp, options, false)
}

/// The port on which the co-simulation copy of the design shows a stage register.
pub fn probe_port(register: &str) -> String {
    format!("probe_{register}")
}

/// [`generate`], and with `probes` every stage register and valid also on an output port
/// [`probe_port`] (GHDL 2.0 cannot elaborate VHDL-2008 external names, so this is how the
/// co-simulation testbench sees the registers; nothing else in the text changes).
pub fn generate_probed(dp: &Datapath, options: &RtlOptions, probes: bool) -> RtlDesign {
    assert_eq!(
        options.interface,
        Interface::Pipeline,
        "the VHDL has the pipeline interface only (checked by the caller)"
    );
    let dp = &options.datapath(dp);
    let graph = &dp.graph;
    let top = options.top.as_str();
    let parts = super::Parts::new(dp, options);

    let mut files = Vec::new();
    for unit in &parts.lzcs {
        let header = super::header_lines(dp, graph, options, &unit.title());
        let count_bits = unit.count_bits;
        let text = LzcTemplate {
            header: &header[..6],
            module: &unit.module,
            what: &unit.what("--"),
            in_type: ty(unit.width),
            out_type: ty(count_bits),
            rows: (0..unit.width)
                .map(|j| (lit(j as u128, count_bits), unit.width - 1 - j))
                .collect(),
            default: lit(unit.width.saturating_sub(1) as u128, count_bits),
        }
        .render()
        .expect("lzc template renders")
            + "\n";
        files.push((format!("{}.vhd", unit.module), text));
    }
    for rom in &parts.roms {
        let header = super::header_lines(dp, graph, options, &rom.title);
        let entries: Vec<(u128, String, String)> = rom
            .entries
            .iter()
            .map(|(i, y, comment)| (*i, lit(*y, rom.entry_bits), comment.clone()))
            .collect();
        let text = RomTemplate {
            header: &header[..6],
            module: &rom.module,
            port: rom.port,
            description: &rom.description,
            index_type: ty(rom.index_bits),
            out_type: ty(rom.entry_bits),
            last: entries.len() - 1,
            entries,
        }
        .render()
        .expect("rom template renders")
            + "\n";
        files.push((format!("{}.vhd", rom.module), text));
    }

    let (constants, stages) = emit::stages(graph, &parts.lzc_module, &parts.rom_prefix);
    let constants: Vec<(String, String, String, String)> = constants
        .iter()
        .map(|c| {
            (
                ident(&c.name),
                ty(c.width),
                lit(c.value, c.width),
                c.comment.clone(),
            )
        })
        .collect();
    let stages: Vec<VStage> = stages.iter().map(vstage).collect();
    let latency = graph.latency();
    let mut ports = ports(dp);
    let mut probe_list = Vec::new();
    if probes {
        for st in &stages {
            probe_list.push((
                probe_port(&st.valid),
                st.valid.clone(),
                "std_logic".to_string(),
            ));
            for (reg, _, width) in &st.regs {
                probe_list.push((probe_port(reg), reg.clone(), ty(*width)));
            }
        }
        for (port, _, t) in &probe_list {
            ports.push(format!("{port} : out {t}"));
        }
    }
    let probe_list: Vec<(String, String)> =
        probe_list.into_iter().map(|(p, r, _)| (p, r)).collect();
    let header = super::header_lines(dp, graph, options, &parts.top_title());
    let text = TopTemplate {
        header: &header,
        top,
        ports: &ports,
        constants: &constants,
        stages: &stages,
        out_reg: &emit::register_name(graph, graph.output, latency),
        out_valid_reg: &format!("p{latency}_valid"),
        out_port: OUT_PORT,
        probes: &probe_list,
    }
    .render()
    .expect("top template renders")
        + "\n";
    files.push((format!("{top}.vhd"), text));
    let mut manifest = super::manifest::build(dp, options, &files, &ports);
    manifest.hdl = Some("vhdl".into());
    manifest.ports_renamed = Some([("out".to_string(), OUT_PORT.to_string())].into());
    RtlDesign {
        top: top.to_string(),
        files,
        manifest,
    }
}

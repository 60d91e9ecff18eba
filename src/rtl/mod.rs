//! Verilog generation (docs/math.md §2, issue 3): the pipeline of a [`Datapath`] rendered from the askama
//! templates in `rtl_templates/`; the same graph walk in VHDL-2008 is [`vhdl`] (issue 22, chosen
//! by [`Hdl`]).
//!
//! Every width, shift and constant comes from the datapath; this module only turns them into
//! the operands of the templates (zero extensions, part selects, literals) and the templates
//! hold the Verilog. The generated code is synthesizable Verilog-2005: no `/`, `%`, `real`,
//! system functions or `initial` blocks. Every bit that rounding drops is routed into a wire
//! whose name contains `unused` (Verilator's documented `--unused-regexp` idiom), so
//! `verilator --lint-only -Wall` is clean without any waiver pragma.
//!
//! The Verilog is emitted from the datapath's graph ([`emit`]): one snippet per operation, in
//! the stage the schedule gives it. A value read in a later stage travels through registers
//! named `p<level>_<name>` (e.g. `p3_a`, `p5_c`), a `p<level>_valid` beside each level. Reset is synchronous, active high, and
//! clears only the valids; `ce` low freezes every register; a data register loads only when
//! the valid it travels with is high, so bubbles do not toggle the datapath.

pub mod emit;
pub mod manifest;
pub mod names;
pub mod vhdl;

use crate::datapath::graph::{CoefSource, Graph, NodeId, Op, Variant};
use crate::datapath::output::{Encoding, Reciprocal};
use crate::datapath::spec::TableReciprocal;
use crate::datapath::{Datapath, Format};
use askama::Template;
use emit::{Line, StageView, lit, range};

/// How the per-material coefficient enters the unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CoefMode {
    /// A `coef_in` port, one value per input (the default).
    Input,
    /// A constant parameter: the raw code in the datapath's coefficient format.
    Constant(u64),
}

/// Options of the generated design beyond the datapath itself.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RtlOptions {
    /// Coefficient as a port or as a constant.
    pub coef: CoefMode,
    /// A fixed exponent (raw n code): its multiplier becomes shift-and-add terms and the `n`
    /// port disappears.
    pub constant_n: Option<u64>,
    /// `false` drops the coefficient multiplier: the unit computes the model with
    /// coef = 1.0 (raw `1 << coef.frac_bits`).
    pub normalize: bool,
    /// Name of the top module; submodules take it as their prefix (`<top>_lzc`, …), so two
    /// configurations can live in one design under two names.
    pub top: String,
    /// The top's interface: the bare pipeline, or an AXI4-Stream wrapper around it.
    pub interface: Interface,
}

/// The interface of the generated top module.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Interface {
    /// `in_valid`/`ce`/`out_valid` around the pipeline (one result per clock, stall by `ce`).
    #[default]
    Pipeline,
    /// AXI4-Stream: `s_axis_*` in, `m_axis_*` out (`tvalid`/`tready`/`tdata`), backpressure
    /// through a two-entry skid buffer; the pipeline itself is `<top>_core`.
    Axis,
}

impl Default for RtlOptions {
    fn default() -> Self {
        RtlOptions {
            coef: CoefMode::Input,
            constant_n: None,
            normalize: true,
            top: TOP.to_string(),
            interface: Interface::Pipeline,
        }
    }
}

impl RtlOptions {
    /// The coefficient the unit effectively applies to an input whose own coefficient is
    /// `given` (constant modes ignore the input's value).
    pub fn effective_coef(&self, dp: &Datapath, given: u64) -> u64 {
        if !self.normalize {
            return 1u64 << dp.coef.frac_bits;
        }
        match self.coef {
            CoefMode::Input => given,
            CoefMode::Constant(raw) => raw,
        }
    }

    /// The exponent the unit effectively uses for an input whose own exponent is `given`.
    pub fn effective_n(&self, given: u64) -> u64 {
        self.constant_n.unwrap_or(given)
    }

    /// Whether the design has a `coef_in` port.
    pub fn has_coef_port(&self) -> bool {
        self.normalize && self.coef == CoefMode::Input
    }

    /// Checks the options against the datapath: constants must fit their formats and lie in
    /// the legal range.
    pub fn validate(&self, dp: &Datapath) -> Result<(), crate::error::InputError> {
        if let CoefMode::Constant(raw) = self.coef
            && raw as u128 > dp.coef.max_raw()
        {
            return Err(crate::error::InputError::new(
                "--coef-value",
                raw,
                format!(
                    "a raw code in 0..={} ({})",
                    dp.coef.max_raw(),
                    dp.coef.notation()
                ),
            ));
        }
        names::check("--top", &self.top)?;
        if let Some(n) = self.constant_n {
            let lo = (dp.config.n_min as u64) << dp.config.n_frac;
            let hi = (dp.config.n_max as u64) << dp.config.n_frac;
            if !(lo..=hi).contains(&n) {
                return Err(crate::error::InputError::new(
                    "constant n",
                    n,
                    format!("a raw exponent code in {lo}..={hi}"),
                ));
            }
        }
        Ok(())
    }

    /// The design's hash: the configuration hash and these options together (two designs of
    /// one configuration, say a coefficient port and a constant coefficient, differ here).
    pub fn design_hash(&self, dp: &Datapath) -> String {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        h.update(dp.hash.as_bytes());
        h.update([0u8]);
        h.update(self.describe().as_bytes());
        crate::datapath::short_hex(&h.finalize())
    }

    /// A short stable description, used in headers, manifests and build keys.
    pub fn describe(&self) -> String {
        let coef = match (self.normalize, self.coef) {
            (false, _) => "none (normalize off: coef = 1.0)".to_string(),
            (true, CoefMode::Input) => "input port coef_in".to_string(),
            (true, CoefMode::Constant(raw)) => format!("constant raw 0x{raw:x}"),
        };
        let n = match self.constant_n {
            None => "input port n_in".to_string(),
            Some(raw) => format!("constant raw 0x{raw:x} (shift-and-add)"),
        };
        let mut text = format!("coef: {coef}; n: {n}");
        if self.top != TOP {
            text.push_str(&format!("; top: {}", self.top));
        }
        if self.interface == Interface::Axis {
            text.push_str("; interface: AXI4-Stream");
        }
        text
    }

    /// The graph variant these options select: where n and the coefficient come from.
    pub fn variant(&self) -> Variant {
        Variant {
            constant_n: self.constant_n,
            coef: match (self.normalize, self.coef) {
                (false, _) => CoefSource::One,
                (true, CoefMode::Input) => CoefSource::Port,
                (true, CoefMode::Constant(raw)) => CoefSource::Constant(raw),
            },
        }
    }

    /// The datapath of the design these options select: its graph is the variant's (the
    /// model, the vectors and the co-simulation then follow the design itself).
    pub fn datapath(&self, dp: &Datapath) -> Datapath {
        dp.specialize(self.variant())
    }

    /// The name of the pipeline module: the top itself, or `<top>_core` inside the AXI4-Stream
    /// wrapper.
    pub fn core(&self) -> String {
        match self.interface {
            Interface::Pipeline => self.top.clone(),
            Interface::Axis => format!("{}_core", self.top),
        }
    }
}

/// A generated design: the top module's name, its files (name, text) and a JSON manifest.
#[derive(Clone, Debug, PartialEq)]
pub struct RtlDesign {
    /// Name of the top module.
    pub top: String,
    /// Verilog files in dependency order (leaf modules first), as (file name, text).
    pub files: Vec<(String, String)>,
    /// Widths per stage, latency, table size, ports, configuration hash.
    pub manifest: manifest::Manifest,
}

impl From<RtlDesign> for crate::eda::run::Design {
    /// The files a flow synthesizes or simulates: the top and the Verilog, without the manifest.
    fn from(d: RtlDesign) -> Self {
        crate::eda::run::Design {
            top: d.top,
            files: d.files,
        }
    }
}

/// The name of the top module of every generated design.
pub const TOP: &str = "schlick_unit";

/// The language of the generated design.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Hdl {
    /// Verilog-2005 (`*.v`), every flow.
    #[default]
    Verilog,
    /// VHDL-2008 (`*.vhd`): the same graph, names and header; simulated by GHDL.
    Vhdl,
}

impl Hdl {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Hdl::Verilog => "verilog",
            Hdl::Vhdl => "vhdl",
        }
    }
}

/// The design in a language: [`generate`] (Verilog) or [`vhdl::generate`].
pub fn generate_in(dp: &Datapath, options: &RtlOptions, hdl: Hdl) -> RtlDesign {
    match hdl {
        Hdl::Verilog => generate(dp, options),
        Hdl::Vhdl => vhdl::generate(dp, options),
    }
}

/// A leading-zero counter submodule (one per normalization), as both languages write it.
pub(crate) struct LzcUnit {
    /// Module (entity) name.
    pub(crate) module: String,
    /// Bits counted: the integer part of the normalized value.
    pub(crate) width: u32,
    /// Bits of the count.
    pub(crate) count_bits: u32,
    is_d: bool,
    subject: String,
}

impl LzcUnit {
    /// The header's first line.
    pub(crate) fn title(&self) -> String {
        format!("{}: leading-zero count of {}", self.module, self.subject)
    }

    /// The description after "Leading-zero count of", its second line after `leader`.
    pub(crate) fn what(&self, leader: &str) -> String {
        let iw = self.width;
        if self.is_d {
            format!(
                "d's integer part ({iw} bits). d >= 1 for every legal input, so\n{leader} the all-zero input (default row) never occurs; it maps to the largest count."
            )
        } else {
            format!(
                "{} ({iw} bits). Its all-zero input (default row) maps to the largest\n{leader} count; the datapath selects zero for it.",
                self.subject
            )
        }
    }
}

/// The modules of a design and their names, shared by the Verilog and the VHDL emitters so
/// the two cannot differ in what they contain.
pub(crate) struct Parts {
    core: String,
    /// The base name of the leading-zero counters (`<top>_lzc`).
    pub(crate) lzc_module: String,
    /// The prefix of the ROMs' names (the top's name, [`emit::rom_module`]).
    pub(crate) rom_prefix: String,
    /// The leading-zero counters, in graph order, each once.
    pub(crate) lzcs: Vec<LzcUnit>,
    /// The ROMs, one per table the graph reads, in graph order.
    pub(crate) roms: Vec<RomUnit>,
    /// Whether the graph is the reciprocal alone (its input is m).
    reciprocal_alone: bool,
}

/// One ROM submodule: a `Table` node of the graph.
pub(crate) struct RomUnit {
    /// Its module name.
    pub(crate) module: String,
    /// Its output port.
    pub(crate) port: &'static str,
    /// Index bits.
    pub(crate) index_bits: u32,
    /// Entry bits.
    pub(crate) entry_bits: u32,
    /// (index, entry, what the entry stands for).
    pub(crate) entries: Vec<(u128, u128, String)>,
    /// The header's title.
    pub(crate) title: String,
    /// The lines under the header saying what the table holds.
    pub(crate) description: Vec<String>,
}

impl Parts {
    /// The parts of `dp` (already specialized to the options).
    pub(crate) fn new(dp: &Datapath, options: &RtlOptions) -> Parts {
        let graph = &dp.graph;
        let top = options.top.as_str();
        let lzc_module = format!("{top}_lzc");
        let mut lzcs: Vec<LzcUnit> = Vec::new();
        for (id, node) in graph.nodes.iter().enumerate() {
            let Op::LeadingZeros(x) = node.op else {
                continue;
            };
            let module = emit::lzc_module(graph, id, &lzc_module);
            if lzcs.iter().any(|u| u.module == module) {
                continue;
            }
            let is_d = graph.counts_d_zeros(id);
            lzcs.push(LzcUnit {
                module,
                width: graph.nodes[x].format.int_bits,
                count_bits: node.format.width(),
                is_d,
                subject: if is_d {
                    "d's integer part".to_string()
                } else {
                    graph.nodes[x].name.clone()
                },
            });
        }
        let roms = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|(_, node)| matches!(node.op, Op::Table { .. }))
            .map(|(id, _)| rom_unit(dp, id, top))
            .collect();
        Parts {
            reciprocal_alone: graph
                .ports()
                .iter()
                .any(|&(_, port)| port == crate::datapath::graph::Port::M),
            core: options.core(),
            lzc_module,
            rom_prefix: top.to_string(),
            lzcs,
            roms,
        }
    }

    /// The top's header title.
    pub(crate) fn top_title(&self) -> String {
        if self.reciprocal_alone {
            format!(
                "{}: the lobe's reciprocal y = 1/m alone, pipelined",
                self.core
            )
        } else {
            format!("{}: normalized modified Schlick lobe, pipelined", self.core)
        }
    }
}

/// What a ROM entry (index, code) stands for, as its Verilog comment.
type EntryComment<'a> = Box<dyn Fn(usize, u64) -> String + 'a>;

/// The ROM of table node `id`: its name, entries and the comments that say what each holds.
fn rom_unit(dp: &Datapath, id: NodeId, top: &str) -> RomUnit {
    let graph = &dp.graph;
    let node = &graph.nodes[id];
    let Op::Table { index, ref entries } = node.op else {
        unreachable!("rom_unit of a table node")
    };
    let (module, port) = emit::rom_module(graph, id, top);
    let index_bits = graph.nodes[index].format.width();
    let entry_bits = node.format.width();
    let count = entries.len() as f64;
    let span = |i: usize, of: f64| (1.0 + i as f64 / of, 1.0 + (i + 1) as f64 / of);
    // What each entry stands for, its title and the lines saying what the table holds.
    let (comment, title, description): (EntryComment<'_>, &str, Vec<String>) = match (
        &dp.approx,
        node.name.as_str(),
    ) {
        (Some(TableReciprocal::Poly(poly)), _) => {
            let (w0, w1) = (poly.c0.width(), poly.c1.width());
            (
                Box::new(move |i, e| {
                    let field = |lo: u32, w: u32| ((e >> lo) & ((1u64 << w) - 1)) as u128;
                    let (lo, hi) = span(i, count);
                    format!(
                        "m in [{lo:.6}, {hi:.6}): c0 = {}, C1 = {}, C2 = {}",
                        poly.c0.value(field(0, w0)),
                        poly.c1.value(field(w0, w1)),
                        poly.c2.value(field(w0 + w1, poly.c2.width()))
                    )
                }),
                "piecewise-polynomial coefficients, from datapath::spec::choose_poly",
                vec![
                    format!(
                        "Coefficient ROM of the degree-{} polynomial reciprocal: one word per segment of m (its",
                        poly.degree
                    ),
                    format!(
                        "top {} fraction bits): c0 ({}) in bits 0.., C1 ({}) above it, C2 ({}) on top.",
                        poly.index_bits,
                        poly.c0.notation(),
                        poly.c1.notation(),
                        poly.c2.notation()
                    ),
                ],
            )
        }
        (Some(TableReciprocal::Multipartite(table)), "tiv") => (
            Box::new(move |i, e| {
                let (lo, hi) = span(i, count);
                format!("m in [{lo:.6}, {hi:.6}): {}", table.y.value(e as u128))
            }),
            "multipartite table of initial values, from datapath::spec::choose_multipartite",
            vec![
                format!(
                    "Table of initial values ({}) of the multipartite reciprocal, indexed by the top {}",
                    table.y.notation(),
                    table.tiv_bits
                ),
                "fraction bits of m; the offset tables' sum is subtracted from it.".to_string(),
            ],
        ),
        (Some(TableReciprocal::Multipartite(table)), name) => {
            let offset = table
                .offsets
                .iter()
                .find(|o| o.entries == *entries)
                .expect("an offset table of the spec");
            (
                Box::new(move |i, e| {
                    format!(
                        "C = {}, B = {}: {e} ulp of y",
                        i >> offset.b_bits,
                        i & ((1 << offset.b_bits) - 1)
                    )
                }),
                "multipartite offset table, from datapath::spec::choose_multipartite",
                vec![
                    format!(
                        "Offset table {name} of the multipartite reciprocal: index C (m's top {} fraction bits)",
                        offset.c_bits
                    ),
                    format!(
                        "and B (fraction bits {}..{}), entry slope(C)*B in units of 2^-{}.",
                        offset.b_lo,
                        offset.b_lo + offset.b_bits,
                        table.y.frac_bits
                    ),
                ],
            )
        }
        (None, _) => (
            Box::new(move |i, y| {
                let (lo, hi) = span(i, count);
                format!("m in [{lo:.6}, {hi:.6}): y0 = {}", dp.y0.value(y as u128))
            }),
            "reciprocal seed table, contents from datapath::reciprocal_table",
            vec![
                format!(
                    "Reciprocal seed ROM: y0 ({}) indexed by the top fraction bits of m. Each entry is",
                    dp.y0.notation()
                ),
                "the code nearest 2/(lo + hi) of its interval of m (datapath::reciprocal_table)."
                    .to_string(),
            ],
        ),
    };
    let rows = entries
        .iter()
        .enumerate()
        .map(|(i, &e)| (i as u128, e as u128, comment(i, e)))
        .collect();
    RomUnit {
        title: format!("{module}: {title}"),
        module,
        port,
        index_bits,
        entry_bits,
        entries: rows,
        description,
    }
}

#[derive(Template)]
#[template(path = "schlick_unit.v", escape = "none")]
struct TopTemplate<'a> {
    header: &'a [String],
    top: &'a str,
    ports: &'a [String],
    constants: &'a [emit::Constant],
    stages: &'a [StageView],
    out_reg: &'a str,
    out_valid_reg: &'a str,
}

#[derive(Template)]
#[template(path = "lzc.v", escape = "none")]
struct LzcTemplate<'a> {
    header: &'a [String],
    module: &'a str,
    what: &'a str,
    in_range: String,
    out_range: String,
    rows: Vec<(String, String)>,
    default: String,
}

#[derive(Template)]
#[template(path = "recip_rom.v", escape = "none")]
struct RomTemplate<'a> {
    header: &'a [String],
    module: &'a str,
    port: &'a str,
    description: &'a [String],
    index_range: String,
    out_range: String,
    entries: Vec<(String, String, String)>,
}

/// The header comment: full configuration, hash, options, schedule, stage formats.
fn header_lines(dp: &Datapath, graph: &Graph, options: &RtlOptions, what: &str) -> Vec<String> {
    let cfg = &dp.config;
    let ov = serde_json::to_string(&cfg.overrides).expect("overrides serialize");
    let schedule = &graph.schedule;
    let mut lines = vec![
        what.to_string(),
        "Generated by schlick-rtl from rtl_templates/ -- do not edit; regenerate instead.".into(),
        format!(
            "configuration: bits={} form={} n_min={} n_max={} n_frac_bits={} target={} pipeline={}{}",
            cfg.bits,
            cfg.form.name(),
            cfg.n_min,
            cfg.n_max,
            cfg.n_frac,
            cfg.target.name(),
            cfg.pipeline.describe(),
            // The defaults (newton, fixed) are left out, as in the configuration hash.
            if (cfg.reciprocal, cfg.output) == Default::default() {
                String::new()
            } else {
                format!(
                    " reciprocal={} output={}",
                    cfg.reciprocal.name(),
                    cfg.output.name()
                )
            }
        ),
        format!("overrides: {ov}"),
        format!("configuration hash: {}", dp.hash),
        format!("design options: {}", options.describe()),
        format!(
            "design hash: {} (configuration and design options)",
            options.design_hash(dp)
        ),
        format!(
            "latency: {} cycles; schedule for {}: stages of at most {} (estimated slowest {:.1}); reciprocal: {}",
            graph.latency(),
            cfg.target.name(),
            schedule
                .budget()
                .map_or("any delay".to_string(), |b| format!(
                    "{b:.1} {}",
                    delay_unit(cfg.target)
                )),
            schedule.critical(),
            match cfg.reciprocal {
                Reciprocal::Multipartite | Reciprocal::Poly => dp
                    .approx
                    .as_ref()
                    .map_or_else(String::new, TableReciprocal::describe),
                Reciprocal::Digit => format!(
                    "radix-2 digit recurrence, {} quotient bits ({})",
                    dp.digit_bits + 1,
                    dp.y0.notation()
                ),
                _ => format!(
                    "{}-entry table of {}, {} Newton-Raphson step(s) at {}",
                    dp.table.len(),
                    dp.y0.notation(),
                    dp.newton_steps,
                    dp.q.notation()
                ),
            }
        ),
        format!(
            "inputs: c {}  n {}  coef {}  -> output {}",
            dp.c.notation(),
            dp.n.notation(),
            dp.coef.notation(),
            match dp.encoding {
                Encoding::Fixed(_) => dp.out.notation(),
                encoding => format!("{} float: {}", cfg.output.name(), encoding.describe()),
            }
        ),
    ];
    let levels = emit::register_levels(graph);
    for s in 1..=graph.latency() {
        let regs: Vec<String> = graph
            .nodes
            .iter()
            .enumerate()
            .filter(|&(id, _)| levels[id].start == s && !levels[id].is_empty())
            .map(|(id, n)| {
                format!(
                    "{} {}",
                    emit::register_name(graph, id, s),
                    n.format.notation()
                )
            })
            .collect();
        lines.push(format!("stage {s:>2}: {}", regs.join(", ")));
    }
    lines
}

/// The unit of the schedule's delays: gate levels on the gate-level proxy, ns elsewhere.
pub fn delay_unit(target: crate::eda::target::Target) -> &'static str {
    if target.is_gates() {
        "gate levels"
    } else {
        "ns"
    }
}

/// Renders the Verilog of a datapath: the top module, its leading-zero counter and its
/// reciprocal ROM, plus a manifest. Deterministic: the same datapath and options give the same
/// text byte for byte.
pub fn generate(dp: &Datapath, options: &RtlOptions) -> RtlDesign {
    let dp = &options.datapath(dp);
    let graph = &dp.graph;
    let top = options.top.as_str();
    let core = options.core();
    let parts = Parts::new(dp, options);
    let lzc_module = &parts.lzc_module;

    let mut ports = vec![
        "input  wire clk".to_string(),
        "input  wire rst".to_string(),
        "input  wire ce".to_string(),
        "input  wire in_valid".to_string(),
    ];
    for (port, _, width) in emit::input_ports(graph) {
        ports.push(format!("input  wire {}{port}", range(width)));
    }
    ports.push("output wire out_valid".to_string());
    ports.push(format!("output wire {}out", range(dp.out.width())));
    let (constants, stages) = emit::stages(graph, lzc_module, &parts.rom_prefix);
    let latency = graph.latency();
    let out_reg = emit::register_name(graph, graph.output, latency);
    let out_valid_reg = format!("p{latency}_valid");

    let header = header_lines(dp, graph, options, &parts.top_title());
    let top_text = TopTemplate {
        header: &header,
        top: &core,
        ports: &ports,
        constants: &constants,
        stages: &stages,
        out_reg: &out_reg,
        out_valid_reg: &out_valid_reg,
    }
    .render()
    .expect("top template renders")
        + "\n";

    // One leading-zero counter per normalization (d's, and the float output's).
    let mut lzc_files = Vec::new();
    for unit in &parts.lzcs {
        let iw = unit.width;
        let rows = (0..iw)
            .map(|j| {
                let pattern: String = (0..iw)
                    .map(|bit| match bit.cmp(&j) {
                        std::cmp::Ordering::Less => '0',
                        std::cmp::Ordering::Equal => '1',
                        std::cmp::Ordering::Greater => '?',
                    })
                    .collect();
                (format!("{iw}'b{pattern}"), lit(j as u128, unit.count_bits))
            })
            .collect();
        let lzc_header = header_lines(dp, graph, options, &unit.title());
        let text = LzcTemplate {
            header: &lzc_header[..6],
            module: &unit.module,
            what: &unit.what("//"),
            in_range: range(iw),
            out_range: range(unit.count_bits),
            rows,
            default: lit(iw.saturating_sub(1) as u128, unit.count_bits),
        }
        .render()
        .expect("lzc template renders")
            + "\n";
        lzc_files.push((format!("{}.v", unit.module), text));
    }

    let mut files = lzc_files;
    for rom in &parts.roms {
        let header = header_lines(dp, graph, options, &rom.title);
        let text = RomTemplate {
            header: &header[..6],
            module: &rom.module,
            port: rom.port,
            description: &rom.description,
            index_range: range(rom.index_bits),
            out_range: range(rom.entry_bits),
            entries: rom
                .entries
                .iter()
                .map(|(i, y, comment)| {
                    (
                        lit(*i, rom.index_bits),
                        lit(*y, rom.entry_bits),
                        comment.clone(),
                    )
                })
                .collect(),
        }
        .render()
        .expect("rom template renders")
            + "\n";
        files.push((format!("{}.v", rom.module), text));
    }
    files.push((format!("{core}.v"), top_text));
    let ports = match options.interface {
        Interface::Pipeline => ports,
        Interface::Axis => {
            let (text, ports) = axis_wrapper(dp, options);
            files.push((format!("{top}.v"), text));
            ports
        }
    };
    let manifest = manifest::build(dp, options, &files, &ports);
    RtlDesign {
        top: top.to_string(),
        files,
        manifest,
    }
}

#[derive(Template)]
#[template(path = "axis_wrapper.v", escape = "none")]
struct AxisTemplate<'a> {
    header: &'a [String],
    top: &'a str,
    core: &'a str,
    ports: &'a [String],
    fields: &'a [(&'static str, u32, u32)],
    s_width: u32,
    s_pad: u32,
    m_width: u32,
    m_pad: u32,
    out_width: u32,
}

/// The pipeline's data input ports under these options, with the vectors column each one
/// takes: `c_in` always, `n_in` without a constant exponent, `coef_in` with a coefficient port.
pub fn input_ports(options: &RtlOptions) -> Vec<(&'static str, &'static str)> {
    let mut ports = vec![("c_in", "c")];
    if options.constant_n.is_none() {
        ports.push(("n_in", "n"));
    }
    if options.has_coef_port() {
        ports.push(("coef_in", "coef"));
    }
    ports
}

/// The fields of the AXI4-Stream input word, packed from bit 0 in port order:
/// (port, width, lsb).
pub fn axis_fields(dp: &Datapath, options: &RtlOptions) -> Vec<(&'static str, u32, u32)> {
    let mut lsb = 0;
    input_ports(options)
        .into_iter()
        .map(|(port, column)| {
            let width = match column {
                "c" => dp.c.width(),
                "n" => dp.n.width(),
                _ => dp.coef.width(),
            };
            let field = (port, width, lsb);
            lsb += width;
            field
        })
        .collect()
}

/// Widths of `s_axis_tdata` and `m_axis_tdata`: the packed fields and the output, each
/// rounded up to whole bytes.
pub fn axis_width(dp: &Datapath, options: &RtlOptions) -> (u32, u32) {
    let s: u32 = axis_fields(dp, options).iter().map(|f| f.1).sum();
    (s.div_ceil(8) * 8, dp.out.width().div_ceil(8) * 8)
}

/// The AXI4-Stream wrapper around `<top>_core` and its ports.
fn axis_wrapper(dp: &Datapath, options: &RtlOptions) -> (String, Vec<String>) {
    let fields = axis_fields(dp, options);
    let (s_width, m_width) = axis_width(dp, options);
    let used: u32 = fields.iter().map(|f| f.1).sum();
    let ports = vec![
        "input  wire clk".to_string(),
        "input  wire rst".to_string(),
        "input  wire s_axis_tvalid".to_string(),
        "output wire s_axis_tready".to_string(),
        format!("input  wire [{}:0] s_axis_tdata", s_width - 1),
        "output wire m_axis_tvalid".to_string(),
        "input  wire m_axis_tready".to_string(),
        format!("output wire [{}:0] m_axis_tdata", m_width - 1),
    ];
    let header = header_lines(
        dp,
        &dp.graph,
        options,
        &format!(
            "{}: AXI4-Stream interface of the modified Schlick unit",
            options.top
        ),
    );
    let text = AxisTemplate {
        header: &header[..7],
        top: &options.top,
        core: &options.core(),
        ports: &ports,
        fields: &fields,
        s_width,
        s_pad: s_width - used,
        m_width,
        m_pad: m_width - dp.out.width(),
        out_width: dp.out.width(),
    }
    .render()
    .expect("axis template renders")
        + "\n";
    (text, ports)
}

/// The model output the RTL must produce for an input under these options (the coefficient
/// and exponent the design actually uses).
pub fn expected_trace(
    dp: &Datapath,
    options: &RtlOptions,
    c: u64,
    n: u64,
    coef: u64,
) -> crate::datapath::model::Trace {
    crate::datapath::evaluate(
        dp,
        c,
        options.effective_n(n),
        options.effective_coef(dp, coef),
    )
}

/// Every node that is registered, at its first register level: (register name, node, format,
/// level), in pipeline order. Inputs are left out (their registers carry the ports).
pub fn registers(graph: &Graph) -> Vec<(String, NodeId, Format, u32)> {
    let levels = emit::register_levels(graph);
    let mut regs: Vec<(String, NodeId, Format, u32)> = graph
        .nodes
        .iter()
        .enumerate()
        .filter(|&(id, n)| !levels[id].is_empty() && !n.op.operands().is_empty())
        .map(|(id, n)| {
            let level = levels[id].start;
            (emit::register_name(graph, id, level), id, n.format, level)
        })
        .collect();
    // The output last; otherwise by level, then graph order.
    regs.sort_by_key(|&(_, id, _, level)| (id == graph.output, level, id));
    regs
}

/// Strips `//` and `/* */` comments, for checks of the synthesizable text.
pub fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.find('\n').map_or("", |i| &r[i..]);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.find("*/").map_or("", |i| &r[i + 2..]);
        } else {
            let ch = rest.chars().next().expect("non-empty");
            out.push(ch);
            rest = &rest[ch.len_utf8()..];
        }
    }
    out
}

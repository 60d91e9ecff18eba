//! Verilog generation (docs/math.md §2, issue 3): the pipeline of a [`Datapath`] rendered from the askama
//! templates in `rtl_templates/`.
//!
//! Every width, shift and constant comes from the datapath; this module only turns them into
//! the operands of the templates (zero extensions, part selects, literals) and the templates
//! hold the Verilog. The generated code is synthesizable Verilog-2005: no `/`, `%`, `real`,
//! system functions or `initial` blocks. Every bit that rounding drops is routed into a wire
//! whose name contains `unused` (Verilator's documented `--unused-regexp` idiom), so
//! `verilator --lint-only -Wall` is clean without any waiver pragma.
//!
//! The pipeline has one register per model stage, named `<stage>_<signal>` (e.g. `scale_a`,
//! `newton1_mul_q1`), a `<stage>_valid` beside each, and carried copies of the operands later
//! stages need (`<stage>_<operand>`, e.g. `scale_c`). Reset is synchronous, active high, and
//! clears only the valids; `ce` low freezes every register; a data register loads only when
//! the valid it travels with is high, so bubbles do not toggle the datapath.

use crate::datapath::{Datapath, Format, Signal};
use crate::reference::Form;
use askama::Template;
use serde_json::json;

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
        let ident = |t: &str| {
            let mut chars = t.chars();
            chars
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
                && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        if !ident(&self.top) || self.top.len() > 48 {
            return Err(crate::error::InputError::new(
                "--top",
                &self.top,
                "a Verilog identifier of at most 48 characters: a letter or _, then letters, digits or _",
            ));
        }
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
    pub manifest: serde_json::Value,
}

/// The name of the top module of every generated design.
pub const TOP: &str = "schlick_unit";

// ------------------------------------------------------------------------------------------
// Values, nets and operations handed to the templates.

/// An expression with its width.
#[derive(Clone, Debug)]
struct Val {
    expr: String,
    width: u32,
}

impl Val {
    fn new(expr: impl Into<String>, width: u32) -> Self {
        Val {
            expr: expr.into(),
            width,
        }
    }
}

/// A declared wire or register.
#[derive(Clone, Debug)]
pub(crate) struct Net {
    name: String,
    width: u32,
}

impl Net {
    /// `[msb:0]` (empty for one bit).
    pub(crate) fn range(&self) -> String {
        if self.width == 1 {
            String::new()
        } else {
            format!("[{}:0] ", self.width - 1)
        }
    }
    fn val(&self) -> Val {
        Val::new(self.name.clone(), self.width)
    }
}

/// One combinational operation; the template gives each its Verilog.
#[derive(Clone, Debug)]
pub(crate) enum Op {
    /// `dst = a * b` (operands already extended to the product's width).
    Mul { dst: Net, a: String, b: String },
    /// `dst = a + b`.
    Add { dst: Net, a: String, b: String },
    /// `dst = a - b`.
    Sub { dst: Net, a: String, b: String },
    /// `dst = a << amount` (variable shift).
    Shl { dst: Net, a: String, amount: String },
    /// `dst = expr` (concatenations: constant shifts, zero extensions).
    Wire { dst: Net, expr: String },
    /// `{pieces} = src`: part selects, every dropped bit in a piece named `*unused*`.
    Split { pieces: Vec<Net>, src: String },
    /// `dst = |overflow ? all ones : value`.
    Saturate {
        dst: Net,
        overflow: String,
        value: String,
        ones: String,
    },
    /// The leading-zero counter.
    Lzc {
        module: String,
        input: String,
        output: Net,
    },
    /// The reciprocal table ROM.
    Rom {
        module: String,
        index: String,
        output: Net,
    },
}

/// An operation with its comment.
#[derive(Clone, Debug)]
pub(crate) struct OpLine {
    pub(crate) op: Op,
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
    pub(crate) name: String,
    pub(crate) computes: String,
    pub(crate) formats: String,
    pub(crate) ops: Vec<OpLine>,
    pub(crate) regs: Vec<Reg>,
    pub(crate) valid: String,
    pub(crate) valid_in: String,
}

#[derive(Template)]
#[template(path = "schlick_unit.v", escape = "none")]
struct TopTemplate<'a> {
    header: &'a [String],
    top: &'a str,
    ports: &'a [String],
    constants: &'a [String],
    stages: &'a [StageView],
    out_reg: &'a str,
    out_valid_reg: &'a str,
}

#[derive(Template)]
#[template(path = "lzc.v", escape = "none")]
struct LzcTemplate<'a> {
    header: &'a [String],
    module: &'a str,
    in_width: u32,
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
    index_range: String,
    out_range: String,
    entries: Vec<(String, String, String)>,
    entry_format: String,
}

/// A sized hexadecimal literal.
fn lit(value: u128, width: u32) -> String {
    format!("{width}'h{value:x}")
}

/// `v` zero-extended to `width` bits (no-op when already that wide).
fn zext(v: &Val, width: u32) -> String {
    assert!(
        v.width <= width,
        "zext of {} ({}) to {width}",
        v.expr,
        v.width
    );
    if v.width == width {
        v.expr.clone()
    } else {
        format!("{{{}'d0, {}}}", width - v.width, v.expr)
    }
}

/// `v · 2^k` as a concatenation.
fn shl_const(v: &Val, k: u32) -> Val {
    if k == 0 {
        v.clone()
    } else {
        Val::new(format!("{{{}, {}'d0}}", v.expr, k), v.width + k)
    }
}

/// Collects the operations of one stage.
struct Builder {
    ops: Vec<OpLine>,
}

impl Builder {
    fn push(&mut self, op: Op, comment: impl Into<String>) {
        self.ops.push(OpLine {
            op,
            comment: comment.into(),
        });
    }

    fn net(name: &str, width: u32) -> Net {
        Net {
            name: name.into(),
            width,
        }
    }

    /// The full product a·b.
    fn mul(&mut self, name: &str, a: &Val, b: &Val, comment: &str) -> Val {
        let width = a.width + b.width;
        let dst = Self::net(name, width);
        self.push(
            Op::Mul {
                dst: dst.clone(),
                a: zext(a, width),
                b: zext(b, width),
            },
            comment,
        );
        dst.val()
    }

    /// a + b, one bit wider than the wider operand (never wraps).
    fn add(&mut self, name: &str, a: &Val, b: &Val, comment: &str) -> Val {
        let width = a.width.max(b.width) + 1;
        let dst = Self::net(name, width);
        self.push(
            Op::Add {
                dst: dst.clone(),
                a: zext(a, width),
                b: zext(b, width),
            },
            comment,
        );
        dst.val()
    }

    fn wire(&mut self, name: &str, v: &Val, comment: &str) -> Val {
        let dst = Self::net(name, v.width);
        self.push(
            Op::Wire {
                dst: dst.clone(),
                expr: v.expr.clone(),
            },
            comment,
        );
        dst.val()
    }

    /// Bits [lo, lo + width) of `src` into a new wire `name` (zero-extended when `src` has
    /// fewer bits); bits above are the range analysis' headroom (zero for legal inputs), bits
    /// below are the ones rounding drops. Both go to `*_unused_*` wires.
    fn fit(&mut self, src: &Val, lo: u32, name: &str, width: u32, comment: &str) -> Val {
        if lo == 0 && src.width == width {
            return self.wire(name, src, comment);
        }
        let src_name = if src.expr.chars().all(|ch| ch.is_alphanumeric() || ch == '_') {
            src.expr.clone()
        } else {
            self.wire(&format!("{name}_src"), src, "operand of the part select")
                .expr
        };
        let avail = src.width.saturating_sub(lo);
        let take = avail.min(width);
        let hi = src.width.saturating_sub(lo + width);
        let mut pieces = Vec::new();
        if hi > 0 {
            pieces.push(Self::net(&format!("{name}_unused_hi"), hi));
        }
        let part_name = if take < width {
            format!("{name}_part")
        } else {
            name.to_string()
        };
        if take > 0 {
            pieces.push(Self::net(&part_name, take));
        }
        if lo.min(src.width) > 0 {
            pieces.push(Self::net(&format!("{name}_unused_lo"), lo.min(src.width)));
        }
        self.push(
            Op::Split {
                pieces,
                src: src_name,
            },
            comment,
        );
        if take < width {
            let v = if take == 0 {
                Val::new(lit(0, width), width)
            } else {
                Val::new(zext(&Val::new(part_name, take), width), width)
            };
            self.wire(name, &v, "zero-extended into its format")
        } else {
            Val::new(name, width)
        }
    }

    /// `src` (with `from` fraction bits) moved to `to` fraction bits in a `width`-bit wire,
    /// rounding to nearest (add half, truncate: ties up) or truncating.
    #[allow(clippy::too_many_arguments)]
    fn requant(
        &mut self,
        src: &Val,
        from: u32,
        to: u32,
        name: &str,
        width: u32,
        nearest: bool,
        comment: &str,
    ) -> Val {
        if to >= from {
            let shifted = shl_const(src, to - from);
            return self.fit(&shifted, 0, name, width, comment);
        }
        let k = from - to;
        let rounded = if nearest {
            let half = Val::new(lit(1u128 << (k - 1), k), k);
            self.add(
                &format!("{name}_rnd"),
                src,
                &half,
                &format!("round to nearest: add half an ulp of the {to}-bit fraction"),
            )
        } else {
            src.clone()
        };
        self.fit(&rounded, k, name, width, comment)
    }
}

/// Where each operand lives at a stage's input (the previous stage's register, or a port).
struct Operands {
    /// Signal name → (current register or port name, width).
    now: std::collections::BTreeMap<String, Val>,
}

/// The stage (index) whose combinational logic last reads each carried operand.
fn last_use(dp: &Datapath, options: &RtlOptions) -> std::collections::BTreeMap<String, usize> {
    let idx = |name: &str| {
        dp.stages
            .iter()
            .position(|s| s.name == name)
            .expect("stage exists")
    };
    let mut uses = std::collections::BTreeMap::new();
    uses.insert("c".to_string(), idx("shift_add_c"));
    if options.constant_n.is_none() {
        uses.insert(
            "n".to_string(),
            match dp.config.form {
                Form::Integral => idx("scale"),
                Form::Printed => idx("shift_add_d"),
            },
        );
    }
    if options.normalize {
        uses.insert("coef".to_string(), idx("output"));
    }
    uses.insert("s".to_string(), idx("product"));
    uses.insert("e".to_string(), idx("denormalize"));
    if dp.newton_steps > 0 {
        uses.insert(
            "m".to_string(),
            idx(&format!("newton{}_mul", dp.newton_steps)),
        );
    }
    for k in 1..=dp.newton_steps {
        let prev = if k == 1 {
            "y0".to_string()
        } else {
            format!("y{}", k - 1)
        };
        uses.insert(prev, idx(&format!("newton{k}_update")));
    }
    uses
}

/// The header comment: full configuration, hash, options, stage formats.
fn header_lines(dp: &Datapath, options: &RtlOptions, what: &str) -> Vec<String> {
    let cfg = &dp.config;
    let ov = serde_json::to_string(&cfg.overrides).expect("overrides serialize");
    let mut lines = vec![
        format!("{what}"),
        "Generated by schlick-rtl from rtl_templates/ -- do not edit; regenerate instead.".into(),
        format!(
            "configuration: bits={} form={} n_min={} n_max={} n_frac_bits={}",
            cfg.bits,
            cfg.form.name(),
            cfg.n_min,
            cfg.n_max,
            cfg.n_frac
        ),
        format!("overrides: {ov}"),
        format!("configuration hash: {}", dp.hash),
        format!("design options: {}", options.describe()),
        format!(
            "design hash: {} (configuration and design options)",
            options.design_hash(dp)
        ),
        format!(
            "latency: {} cycles; reciprocal: {}-entry table of {}, {} Newton-Raphson step(s) at {}",
            dp.latency(),
            dp.table.len(),
            dp.y0.notation(),
            dp.newton_steps,
            dp.q.notation()
        ),
        format!(
            "inputs: c {}  n {}  coef {}  -> output {}",
            dp.c.notation(),
            dp.n.notation(),
            dp.coef.notation(),
            dp.out.notation()
        ),
    ];
    for (i, st) in dp.stages.iter().enumerate() {
        let sigs: Vec<String> = st
            .signals
            .iter()
            .map(|s| format!("{}_{} {}", st.name, s.name, s.format.notation()))
            .collect();
        lines.push(format!(
            "stage {:>2} {:<16} {:<24} {}",
            i + 1,
            st.name,
            st.computes,
            sigs.join(", ")
        ));
    }
    lines
}

/// Renders the Verilog of a datapath: the top module, its leading-zero counter and its
/// reciprocal ROM, plus a manifest. Deterministic: the same datapath and options give the same
/// text byte for byte.
pub fn generate(dp: &Datapath, options: &RtlOptions) -> RtlDesign {
    let w = dp.config.bits;
    let top = options.top.as_str();
    let core = options.core();
    let lzc_module = format!("{top}_lzc");
    let rom_module = format!("{top}_recip_rom");
    let uses = last_use(dp, options);

    let mut ports = vec![
        "input  wire clk".to_string(),
        "input  wire rst".to_string(),
        "input  wire ce".to_string(),
        "input  wire in_valid".to_string(),
        format!("input  wire [{}:0] c_in", dp.c.width() - 1),
    ];
    let mut constants = Vec::new();
    let mut ops = Operands {
        now: Default::default(),
    };
    ops.now.insert("c".into(), Val::new("c_in", dp.c.width()));
    match options.constant_n {
        None => {
            ports.push(format!("input  wire [{}:0] n_in", dp.n.width() - 1));
            ops.now.insert("n".into(), Val::new("n_in", dp.n.width()));
        }
        Some(raw) if dp.config.form == Form::Integral => {
            constants.push(format!(
                "// n = {} (constant raw 0x{raw:x}): folded into the shift-and-add terms of stage 2",
                dp.n.value(raw as u128)
            ));
        }
        Some(raw) => {
            constants.push(format!(
                "localparam [{}:0] N_CONST = {}; // n = {} ({})",
                dp.n.width() - 1,
                lit(raw as u128, dp.n.width()),
                dp.n.value(raw as u128),
                dp.n.notation()
            ));
        }
    }
    if options.has_coef_port() {
        ports.push(format!("input  wire [{}:0] coef_in", dp.coef.width() - 1));
        ops.now
            .insert("coef".into(), Val::new("coef_in", dp.coef.width()));
    } else if let (true, CoefMode::Constant(raw)) = (options.normalize, options.coef) {
        constants.push(format!(
            "localparam [{}:0] COEF_CONST = {}; // coef = {} ({})",
            dp.coef.width() - 1,
            lit(raw as u128, dp.coef.width()),
            dp.coef.value(raw as u128),
            dp.coef.notation()
        ));
        ops.now
            .insert("coef".into(), Val::new("COEF_CONST", dp.coef.width()));
    }
    ports.push("output wire out_valid".to_string());
    ports.push(format!("output wire [{}:0] out", dp.out.width() - 1));

    let mut stages = Vec::new();
    let mut prev_valid = "in_valid".to_string();
    for (index, st) in dp.stages.iter().enumerate() {
        let mut b = Builder { ops: Vec::new() };
        let name = st.name.as_str();
        let get = |ops: &Operands, s: &str| -> Val {
            ops.now
                .get(s)
                .unwrap_or_else(|| panic!("operand {s} missing at stage {name}"))
                .clone()
        };
        // The new signals of this stage: (signal name, next-value wire).
        let mut produced: Vec<(String, Val)> = Vec::new();
        let p = dp.q.frac_bits;
        match name {
            "square" => {
                let c = get(&ops, "c");
                let sq = b.mul("square_sq", &c, &c, "c*c, exact");
                let s = b.fit(&sq, 0, "square_s_next", dp.s.width(), "s = c*c (exact)");
                let one = Val::new(lit(1u128 << (2 * w), dp.u.width()), dp.u.width());
                let u = Builder::net("square_u_next", dp.u.width());
                b.push(
                    Op::Sub {
                        dst: u.clone(),
                        a: one.expr.clone(),
                        b: zext(&s, dp.u.width()),
                    },
                    "u = 1 - s (exact: s <= 1)",
                );
                produced.push(("s".into(), s));
                produced.push(("u".into(), u.val()));
            }
            "scale" => {
                let u = get(&ops, "u");
                let prod = match options.constant_n {
                    None => {
                        let n = get(&ops, "n");
                        b.mul("scale_prod", &n, &u, "n*u, exact")
                    }
                    Some(raw) => shift_add_constant(&mut b, raw, &u, dp.n.width()),
                };
                let a = b.requant(
                    &prod,
                    dp.u.frac_bits + dp.n.frac_bits,
                    dp.a.frac_bits,
                    "scale_a_next",
                    dp.a.width(),
                    true,
                    "a = n*u rounded to nearest",
                );
                produced.push(("a".into(), a));
            }
            "shift_add_c" => {
                let a = get(&ops, "a");
                let c = get(&ops, "c");
                let bf = dp.b.frac_bits;
                // c + c/4 at W+2 fraction bits is 5c = (c << 2) + c: one adder, no multiplier.
                let c4 = shl_const(&c, 2);
                let c5 = b.add(
                    "shift_add_c_c5",
                    &c4,
                    &c,
                    "c + (c >> 2) = 5c at W+2 fraction bits",
                );
                let a_al = shl_const(&a, bf - dp.a.frac_bits);
                let c5_al = shl_const(&c5, bf - (w + 2));
                let sum = b.add("shift_add_c_sum", &a_al, &c5_al, "a + c + (c >> 2)");
                let bv = b.fit(&sum, 0, "shift_add_c_b_next", dp.b.width(), "b, exact");
                produced.push(("b".into(), bv));
            }
            "shift_add_d" => {
                let bv = get(&ops, "b");
                let df = dp.d.frac_bits;
                let bf = dp.b.frac_bits;
                let sum = match dp.config.form {
                    Form::Integral => {
                        // b + b/4 = 5b at two more fraction bits.
                        let b4 = shl_const(&bv, 2);
                        b.add(
                            "shift_add_d_sum",
                            &b4,
                            &bv,
                            "b + (b >> 2) = 5b at 2 more fraction bits",
                        )
                    }
                    Form::Printed => {
                        let n = match options.constant_n {
                            None => get(&ops, "n"),
                            Some(_) => Val::new("N_CONST", dp.n.width()),
                        };
                        let b_al = shl_const(&bv, df - bf);
                        let n_al = shl_const(&n, df - (dp.n.frac_bits + 2));
                        b.add("shift_add_d_sum", &b_al, &n_al, "b + (n >> 2)")
                    }
                };
                let d = b.fit(&sum, 0, "shift_add_d_d_next", dp.d.width(), "d, exact");
                produced.push(("d".into(), d));
            }
            "normalize" => {
                let d = get(&ops, "d");
                let dw = dp.d.width();
                let df = dp.d.frac_bits;
                // d >= 1: its leading one is in the integer part.
                let d_int = Val::new(format!("{}[{}:{}]", d.expr, dw - 1, df), dw - df);
                let d_int = b.wire("normalize_d_int", &d_int, "integer part of d (d >= 1)");
                let _ = d_int;
                let lz = Builder::net("normalize_lz", dp.e_bits);
                b.push(
                    Op::Lzc {
                        module: lzc_module.clone(),
                        input: "normalize_d_int".into(),
                        output: lz.clone(),
                    },
                    "leading zeros of d's integer part",
                );
                let e = Builder::net("normalize_e_next", dp.e_bits);
                b.push(
                    Op::Sub {
                        dst: e.clone(),
                        a: lit(dp.max_exponent as u128, dp.e_bits),
                        b: lz.name.clone(),
                    },
                    "e = floor(log2 d) = max_exponent - leading zeros",
                );
                let norm = Builder::net("normalize_norm", dw);
                b.push(
                    Op::Shl {
                        dst: norm.clone(),
                        a: d.expr.clone(),
                        amount: lz.name.clone(),
                    },
                    "leading one to the top bit",
                );
                let mw = dp.m.width();
                let m = if dw >= mw {
                    b.fit(
                        &norm.val(),
                        dw - mw,
                        "normalize_m_next",
                        mw,
                        "m = d >> e, truncated",
                    )
                } else {
                    let padded = shl_const(&norm.val(), mw - dw);
                    b.wire("normalize_m_next", &padded, "m = d >> e (exact)")
                };
                produced.push(("e".into(), e.val()));
                produced.push(("m".into(), m));
            }
            "table" => {
                let m = get(&ops, "m");
                let t = dp.table_bits;
                let index = Val::new(
                    format!("{}[{}:{}]", m.expr, dp.m.frac_bits - 1, dp.m.frac_bits - t),
                    t,
                );
                b.wire("table_index", &index, "top fraction bits of m");
                let y0 = Builder::net("table_y0_next", dp.y0.width());
                b.push(
                    Op::Rom {
                        module: rom_module.clone(),
                        index: "table_index".into(),
                        output: y0.clone(),
                    },
                    "y0 ~ 1/m from the table",
                );
                produced.push(("y0".into(), y0.val()));
            }
            "denormalize" => {
                let fin = dp.final_estimate().name();
                let y = get(&ops, &fin);
                let e = get(&ops, "e");
                let shift = Builder::net("denormalize_shift", dp.e_bits);
                b.push(
                    Op::Sub {
                        dst: shift.clone(),
                        a: lit(dp.max_exponent as u128, dp.e_bits),
                        b: e.expr.clone(),
                    },
                    "max_exponent - e",
                );
                let rw = dp.r.width();
                let wide_w = rw.max(y.width + dp.max_exponent);
                let wide = Builder::net("denormalize_wide", wide_w);
                b.push(
                    Op::Shl {
                        dst: wide.clone(),
                        a: zext(&y, wide_w),
                        amount: shift.name.clone(),
                    },
                    format!("{fin} << (max_exponent - e)"),
                );
                let r = b.fit(
                    &wide.val(),
                    0,
                    "denormalize_r_next",
                    rw,
                    "r = y * 2^-e (exact)",
                );
                produced.push(("r".into(), r));
            }
            "product" => {
                let s = get(&ops, "s");
                let r = get(&ops, "r");
                let prod = b.mul("product_prod", &s, &r, "s*r, exact");
                let f = b.requant(
                    &prod,
                    dp.s.frac_bits + dp.r.frac_bits,
                    dp.f.frac_bits,
                    "product_f_next",
                    dp.f.width(),
                    true,
                    "f = s*r rounded to nearest",
                );
                produced.push(("f".into(), f));
            }
            "output" => {
                let f = get(&ops, "f");
                let (full, from) = if options.normalize {
                    let coef = get(&ops, "coef");
                    (
                        b.mul("output_prod", &coef, &f, "coef*f, exact"),
                        dp.coef.frac_bits + dp.f.frac_bits,
                    )
                } else {
                    (f.clone(), dp.f.frac_bits)
                };
                let to = dp.out.frac_bits;
                let ow = dp.out.width();
                // Round first, keeping every integer bit, then clamp.
                let (rounded, lo) = if to >= from {
                    (shl_const(&full, to - from), 0)
                } else {
                    let k = from - to;
                    let half = Val::new(lit(1u128 << (k - 1), k), k);
                    (
                        b.add(
                            "output_rnd",
                            &full,
                            &half,
                            &format!("round to nearest: add half an ulp of the {to}-bit fraction"),
                        ),
                        k,
                    )
                };
                let int_w = rounded.width - lo;
                if int_w > ow {
                    let src = if rounded
                        .expr
                        .chars()
                        .all(|ch| ch.is_alphanumeric() || ch == '_')
                    {
                        rounded.expr.clone()
                    } else {
                        b.wire("output_full", &rounded, "rounded product").expr
                    };
                    let mut pieces = vec![
                        Builder::net("output_overflow", int_w - ow),
                        Builder::net("output_value", ow),
                    ];
                    if lo > 0 {
                        pieces.push(Builder::net("output_out_unused_lo", lo));
                    }
                    b.push(
                        Op::Split { pieces, src },
                        "split: bits above the format, value, rounded-off bits",
                    );
                    let out = Builder::net("output_out_next", ow);
                    b.push(
                        Op::Saturate {
                            dst: out.clone(),
                            overflow: "output_overflow".into(),
                            value: "output_value".into(),
                            ones: lit(dp.out.max_raw(), ow),
                        },
                        "saturate at the format's maximum, never wrap",
                    );
                    produced.push(("out".into(), out.val()));
                } else {
                    let out = b.fit(
                        &rounded,
                        lo,
                        "output_out_next",
                        ow,
                        "out (cannot exceed its format)",
                    );
                    produced.push(("out".into(), out));
                }
            }
            other => {
                if let Some(rest) = other.strip_prefix("newton") {
                    let (k, kind) = rest.split_once('_').expect("newtonK_kind");
                    let k: u32 = k.parse().expect("step number");
                    let prev = if k == 1 {
                        "y0".to_string()
                    } else {
                        format!("y{}", k - 1)
                    };
                    let prev_frac = if k == 1 { dp.y0.frac_bits } else { p };
                    let yp = get(&ops, &prev);
                    if kind == "mul" {
                        let m = get(&ops, "m");
                        let prod = b.mul(&format!("{name}_prod"), &m, &yp, &format!("m*{prev}"));
                        let q = b.fit(
                            &prod,
                            prev_frac,
                            &format!("{name}_q{k}_next"),
                            dp.q.width(),
                            &format!("q{k} = m*{prev}, truncated"),
                        );
                        produced.push((format!("q{k}"), q));
                    } else {
                        let q = get(&ops, &format!("q{k}"));
                        let prod = match dp.newton_offset_bits[k as usize - 1] {
                            Some(bits) => {
                                newton_update_offset(&mut b, name, k, &prev, &yp, &q, p, bits)
                            }
                            None => {
                                let two = Builder::net(&format!("{name}_two_minus_q"), p + 2);
                                b.push(
                                    Op::Sub {
                                        dst: two.clone(),
                                        a: lit(2u128 << p, p + 2),
                                        b: zext(&q, p + 2),
                                    },
                                    format!("2 - q{k}"),
                                );
                                b.mul(
                                    &format!("{name}_prod"),
                                    &yp,
                                    &two.val(),
                                    &format!("{prev}*(2 - q{k})"),
                                )
                            }
                        };
                        let y = b.fit(
                            &prod,
                            prev_frac,
                            &format!("{name}_y{k}_next"),
                            dp.y.width(),
                            &format!("y{k} = {prev}*(2 - q{k}), truncated"),
                        );
                        produced.push((format!("y{k}"), y));
                    }
                } else {
                    panic!("unknown stage {other}");
                }
            }
        }
        // Registers: the stage's own signals, then carried operands still needed later.
        let mut regs = Vec::new();
        for spec in &st.signals {
            let (_, next) = produced
                .iter()
                .find(|(n, _)| *n == spec.name)
                .unwrap_or_else(|| panic!("stage {name} does not produce {}", spec.name));
            assert_eq!(next.width, spec.format.width(), "{name}_{}", spec.name);
            regs.push(Reg {
                net: Builder::net(&format!("{name}_{}", spec.name), spec.format.width()),
                next: next.expr.clone(),
                carried: false,
            });
        }
        let mut next_now = std::collections::BTreeMap::new();
        for spec in &st.signals {
            next_now.insert(
                spec.name.clone(),
                Val::new(format!("{name}_{}", spec.name), spec.format.width()),
            );
        }
        for (sig, val) in &ops.now {
            if next_now.contains_key(sig) {
                continue;
            }
            if uses.get(sig).is_some_and(|&last| last > index) {
                if val.expr == "COEF_CONST" {
                    next_now.insert(sig.clone(), val.clone());
                    continue;
                }
                let reg = Builder::net(&format!("{name}_{sig}"), val.width);
                regs.push(Reg {
                    net: reg.clone(),
                    next: val.expr.clone(),
                    carried: true,
                });
                next_now.insert(sig.clone(), reg.val());
            }
        }
        ops.now = next_now;
        let formats = st
            .signals
            .iter()
            .map(|s| format!("{} {}", s.name, s.format.notation()))
            .collect::<Vec<_>>()
            .join(", ");
        stages.push(StageView {
            index: index as u32 + 1,
            name: name.to_string(),
            computes: st.computes.clone(),
            formats,
            ops: b.ops,
            regs,
            valid: format!("{name}_valid"),
            valid_in: prev_valid.clone(),
        });
        prev_valid = format!("{name}_valid");
    }
    let out_reg = "output_out".to_string();

    let header = header_lines(
        dp,
        options,
        &format!("{core}: normalized modified Schlick lobe, fully pipelined"),
    );
    let top_text = TopTemplate {
        header: &header,
        top: &core,
        ports: &ports,
        constants: &constants,
        stages: &stages,
        out_reg: &out_reg,
        out_valid_reg: &prev_valid,
    }
    .render()
    .expect("top template renders")
        + "\n";

    // Leading-zero counter over d's integer part.
    let iw = dp.d.int_bits;
    let rows = (0..iw)
        .map(|j| {
            let pattern: String = (0..iw)
                .map(|bit| match bit.cmp(&j) {
                    std::cmp::Ordering::Less => '0',
                    std::cmp::Ordering::Equal => '1',
                    std::cmp::Ordering::Greater => '?',
                })
                .collect();
            (format!("{iw}'b{pattern}"), lit(j as u128, dp.e_bits))
        })
        .collect();
    let lzc_header = header_lines(
        dp,
        options,
        &format!("{lzc_module}: leading-zero count of d's integer part"),
    );
    let lzc_text = LzcTemplate {
        header: &lzc_header[..6],
        module: &lzc_module,
        in_width: iw,
        in_range: Net {
            name: String::new(),
            width: iw,
        }
        .range(),
        out_range: Net {
            name: String::new(),
            width: dp.e_bits,
        }
        .range(),
        rows,
        default: lit(dp.max_exponent as u128, dp.e_bits),
    }
    .render()
    .expect("lzc template renders")
        + "\n";

    let t = dp.table_bits;
    let entries = dp
        .table
        .iter()
        .enumerate()
        .map(|(i, &y)| {
            let lo = 1.0 + i as f64 / dp.table.len() as f64;
            (
                lit(i as u128, t),
                lit(y as u128, dp.y0.width()),
                format!(
                    "m in [{lo:.6}, {:.6}): y0 = {}",
                    lo + 1.0 / dp.table.len() as f64,
                    dp.y0.value(y as u128)
                ),
            )
        })
        .collect();
    let rom_header = header_lines(
        dp,
        options,
        &format!("{rom_module}: reciprocal seed table, contents from datapath::reciprocal_table"),
    );
    let rom_text = RomTemplate {
        header: &rom_header[..6],
        module: &rom_module,
        index_range: Net {
            name: String::new(),
            width: t,
        }
        .range(),
        out_range: Net {
            name: String::new(),
            width: dp.y0.width(),
        }
        .range(),
        entries,
        entry_format: dp.y0.notation(),
    }
    .render()
    .expect("rom template renders")
        + "\n";

    let mut files = vec![
        (format!("{lzc_module}.v"), lzc_text),
        (format!("{rom_module}.v"), rom_text),
        (format!("{core}.v"), top_text),
    ];
    let ports = match options.interface {
        Interface::Pipeline => ports,
        Interface::Axis => {
            let (text, ports) = axis_wrapper(dp, options);
            files.push((format!("{top}.v"), text));
            ports
        }
    };
    let manifest = manifest(dp, options, &files, &ports);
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

/// y·(2 − q) exactly, as y·(1 − 2^(j−p)) + y·o with the narrow offset o = 1 − q + 2^(j−p)
/// (`bits` = j + 1 wide): a y × o product instead of y × (2 − q). The range analysis keeps
/// |1 − q| < 2^(j−1−p), so o is fixed by the low j + 1 bits L of q alone and needs no
/// subtraction: o = (L with its low j bits inverted) + 1, the + 1 folded into the y·(…) term.
/// Needs j < p (then 2^p vanishes modulo 2^(j+1)); [`Datapath::newton_offset_bits`] ensures it.
/// Returns the raw product, with the full product's width and fraction bits.
#[allow(clippy::too_many_arguments)]
fn newton_update_offset(
    b: &mut Builder,
    name: &str,
    k: u32,
    prev: &str,
    y: &Val,
    q: &Val,
    p: u32,
    bits: u32,
) -> Val {
    let j = bits - 1;
    let low = Builder::net(&format!("{name}_q_low"), bits);
    b.push(
        Op::Split {
            pieces: vec![
                Builder::net(&format!("{name}_q_unused_top"), q.width - bits),
                low.clone(),
            ],
            src: q.expr.clone(),
        },
        format!(
            "|1 - q{k}| < 2^-{}: its low {bits} bits fix it, the bits above are redundant",
            p - j + 1
        ),
    );
    let flipped = Builder::net(&format!("{name}_offset_m1"), bits);
    b.push(
        Op::Wire {
            dst: flipped.clone(),
            expr: format!("{} ^ {}", low.name, lit((1u128 << j) - 1, bits)),
        },
        format!("o - 2^-{p} = 1 - q{k} + 2^-{} - 2^-{p}", p - j),
    );
    let width = y.width + p + 2;
    let scaled = Builder::net(&format!("{name}_base_hi"), width);
    b.push(
        Op::Sub {
            dst: scaled.clone(),
            a: zext(&shl_const(y, p), width),
            b: zext(&shl_const(y, j), width),
        },
        format!("{prev}*(1 - 2^-{})", p - j),
    );
    let base = Builder::net(&format!("{name}_base"), width);
    b.push(
        Op::Add {
            dst: base.clone(),
            a: scaled.name.clone(),
            b: zext(y, width),
        },
        format!("{prev}*(1 - 2^-{} + 2^-{p})", p - j),
    );
    let correction = b.mul(
        &format!("{name}_correction"),
        y,
        &flipped.val(),
        &format!("{prev}*(o - 2^-{p})"),
    );
    let sum = Builder::net(&format!("{name}_prod"), width);
    b.push(
        Op::Add {
            dst: sum.clone(),
            a: base.name.clone(),
            b: zext(&correction, width),
        },
        format!("{prev}*(2 - q{k}), exact"),
    );
    sum.val()
}

/// `n·u` for a constant n as a sum of shifted copies of u (one adder per set bit beyond the
/// first).
fn shift_add_constant(b: &mut Builder, n: u64, u: &Val, n_width: u32) -> Val {
    let width = u.width + n_width;
    let bits: Vec<u32> = (0..n_width).filter(|i| n >> i & 1 == 1).collect();
    if bits.is_empty() {
        return b.wire("scale_prod", &Val::new(lit(0, width), width), "n*u = 0");
    }
    let mut acc = Val::new(zext(&shl_const(u, bits[0]), width), width);
    for (i, &bit) in bits.iter().enumerate().skip(1) {
        let term = Val::new(zext(&shl_const(u, bit), width), width);
        let dst = Builder::net(&format!("scale_term{i}"), width);
        b.push(
            Op::Add {
                dst: dst.clone(),
                a: acc.expr.clone(),
                b: term.expr,
            },
            format!("+ u << {bit}"),
        );
        acc = dst.val();
    }
    b.wire(
        "scale_prod",
        &acc,
        &format!("n*u for constant n = {n} by shift-and-add"),
    )
}

fn manifest(
    dp: &Datapath,
    options: &RtlOptions,
    files: &[(String, String)],
    ports: &[String],
) -> serde_json::Value {
    let fmt = |f: Format| json!({"notation": f.notation(), "int_bits": f.int_bits, "frac_bits": f.frac_bits, "width": f.width()});
    let stages: Vec<_> = dp
        .stages
        .iter()
        .enumerate()
        .map(|(i, st)| {
            json!({
                "index": i + 1,
                "name": st.name,
                "computes": st.computes,
                "registers": st.signals.iter().map(|s| json!({
                    "register": format!("{}_{}", st.name, s.name),
                    "signal": s.name,
                    "format": fmt(s.format),
                    "rounding": s.rounding,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let coef_mode = match (options.normalize, options.coef) {
        (false, _) => json!({"mode": "none"}),
        (true, CoefMode::Input) => json!({"mode": "input"}),
        (true, CoefMode::Constant(raw)) => {
            json!({"mode": "constant", "raw": raw, "value": dp.coef.value(raw as u128)})
        }
    };
    json!({
        "generator": "schlick-rtl",
        "top": options.top,
        "core": options.core(),
        "interface": match options.interface {
            Interface::Pipeline => json!({"kind": "pipeline"}),
            Interface::Axis => json!({
                "kind": "axi4-stream",
                "s_axis_tdata": axis_fields(dp, options).iter().map(|(n, w, lo)| json!({"field": n, "width": w, "lsb": lo})).collect::<Vec<_>>(),
                "s_axis_tdata_width": axis_width(dp, options).0,
                "m_axis_tdata_width": axis_width(dp, options).1,
            }),
        },
        "config_hash": dp.hash,
        "design_hash": options.design_hash(dp),
        "config": dp.config,
        "latency_cycles": dp.latency(),
        "formats": {
            "c": fmt(dp.c), "n": fmt(dp.n), "coef": fmt(dp.coef), "s": fmt(dp.s), "u": fmt(dp.u),
            "a": fmt(dp.a), "b": fmt(dp.b), "d": fmt(dp.d), "e": fmt(Format::new(dp.e_bits, 0)),
            "m": fmt(dp.m), "y0": fmt(dp.y0), "q": fmt(dp.q), "y": fmt(dp.y), "r": fmt(dp.r),
            "f": fmt(dp.f), "out": fmt(dp.out),
        },
        "table": {"index_bits": dp.table_bits, "entries": dp.table.len(), "entry_format": dp.y0.notation(), "bits": dp.table.len() as u64 * dp.y0.width() as u64},
        "newton_steps": dp.newton_steps,
        "max_exponent": dp.max_exponent,
        "stages": stages,
        "ports": ports,
        "coef": coef_mode,
        "constant_n": options.constant_n,
        "normalize": options.normalize,
        "files": files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
    })
}

/// The model output the RTL must produce for an input under these options (the coefficient
/// and exponent the design actually uses).
pub fn expected_trace(
    dp: &Datapath,
    options: &RtlOptions,
    c: u64,
    n: u64,
    coef: u64,
) -> crate::model::Trace {
    crate::model::evaluate(
        dp,
        c,
        options.effective_n(n),
        options.effective_coef(dp, coef),
    )
}

/// Every registered model signal with its register name, in pipeline order.
pub fn registers(dp: &Datapath) -> Vec<(String, Signal, Format, usize)> {
    dp.stages
        .iter()
        .enumerate()
        .flat_map(|(i, st)| {
            st.signals
                .iter()
                .map(move |s| (format!("{}_{}", st.name, s.name), s.signal, s.format, i))
        })
        .collect()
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

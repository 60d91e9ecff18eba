//! A device's ceiling for a design: the Fmax of the slowest lone primitive the design is built
//! from, each measured alone with the same flow and seeds as the design itself. The
//! primitives are read from the datapath's graph: its largest product tile (a registered
//! product, as the scheduler registers one), its widest adder, and its largest table held in
//! block RAM (a registered read). A unit cannot be clocked faster than the slowest of them
//! without cutting that primitive itself, so its Fmax over the ceiling says how much of the
//! device's speed the schedule leaves on the table.

use crate::datapath::Datapath;
use crate::datapath::graph::Op;
use crate::eda::synth::{self, Design, SeedTiming, SynthOptions};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One lone primitive a design is built from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Primitive {
    /// An `a` × `b`-bit product between two register levels.
    Product {
        /// Operand widths.
        a: u32,
        /// Operand widths.
        b: u32,
    },
    /// A `width`-bit adder between two register levels.
    Adder {
        /// Operand width.
        width: u32,
    },
    /// A table in block RAM: its registered address, its read, and the fabric register the
    /// data go into.
    TableRead {
        /// The table's codes.
        entries: Vec<u64>,
        /// Bits of one code.
        width: u32,
    },
}

impl Primitive {
    /// How reports name it: `18×18 product`, `40-bit adder`, `1024×18 table read`.
    pub fn name(&self) -> String {
        match self {
            Primitive::Product { a, b } => format!("{a}×{b} product"),
            Primitive::Adder { width } => format!("{width}-bit adder"),
            Primitive::TableRead { entries, width } => {
                format!("{}×{width} table read from block RAM", entries.len())
            }
        }
    }

    /// The lone registered design.
    pub fn design(&self) -> Design {
        let top = "ceiling_primitive";
        let text = match self {
            Primitive::Product { a, b } => format!(
                "// A lone registered {name}: the ceiling a product stage sets.\n\
                 module {top} (\n    input wire clk,\n    input wire [{am}:0] a,\n    input wire [{bm}:0] b,\n    output reg [{pm}:0] p\n);\n\
                 \x20   reg [{am}:0] a_q;\n    reg [{bm}:0] b_q;\n\
                 \x20   always @(posedge clk) begin\n        a_q <= a;\n        b_q <= b;\n        p <= a_q * b_q;\n    end\n\
                 endmodule\n",
                name = self.name(),
                am = a - 1,
                bm = b - 1,
                pm = a + b - 1,
            ),
            Primitive::Adder { width } => format!(
                "// A lone registered {name}: the ceiling an adder stage sets.\n\
                 module {top} (\n    input wire clk,\n    input wire [{m}:0] a,\n    input wire [{m}:0] b,\n    output reg [{width}:0] s\n);\n\
                 \x20   reg [{m}:0] a_q;\n    reg [{m}:0] b_q;\n\
                 \x20   always @(posedge clk) begin\n        a_q <= a;\n        b_q <= b;\n        s <= a_q + b_q;\n    end\n\
                 endmodule\n",
                name = self.name(),
                m = width - 1,
            ),
            Primitive::TableRead { entries, width } => {
                let abits = (entries.len().max(2) as f64).log2().ceil() as u32;
                let init: String = entries
                    .iter()
                    .enumerate()
                    .map(|(i, v)| format!("        rom[{i}] = {width}'d{v};\n"))
                    .collect();
                format!(
                    "// A lone {name}: registered address, the RAM's read register, a fabric register.\n\
                     module {top} (\n    input wire clk,\n    input wire [{am}:0] addr,\n    output reg [{wm}:0] q\n);\n\
                     \x20   reg [{wm}:0] rom [0:{last}];\n    reg [{am}:0] addr_q;\n    reg [{wm}:0] data;\n\
                     \x20   initial begin\n{init}    end\n\
                     \x20   always @(posedge clk) begin\n        addr_q <= addr;\n        data <= rom[addr_q];\n        q <= data;\n    end\n\
                     endmodule\n",
                    name = self.name(),
                    am = abits - 1,
                    wm = width - 1,
                    last = entries.len() - 1,
                )
            }
        };
        Design {
            top: top.into(),
            files: vec![(format!("{top}.v"), text)],
        }
    }
}

/// The lone primitives of a datapath on its target: its largest product (by operand
/// area), its widest adder or subtractor, and its largest table in block RAM.
pub fn primitives(dp: &Datapath) -> Vec<Primitive> {
    let g = &dp.graph;
    let width = |i: usize| g.nodes[i].format.width();
    let is_const = |i: usize| matches!(g.nodes[i].op, Op::Const(_));
    let mut product: Option<(u32, u32)> = None;
    let mut adder = 0u32;
    let mut table: Option<(Vec<u64>, u32)> = None;
    for (id, node) in g.nodes.iter().enumerate() {
        match &node.op {
            Op::Mul(a, b) if !is_const(*a) && !is_const(*b) => {
                let (wa, wb) = (width(*a).max(width(*b)), width(*a).min(width(*b)));
                if wb > 1 && product.is_none_or(|(pa, pb)| wa * wb > pa * pb) {
                    product = Some((wa, wb));
                }
            }
            Op::Add(..) | Op::Sub(..) => adder = adder.max(g.natural_width(id)),
            Op::Table { entries, .. } if dp.delays.in_bram(g, id) => {
                let w = node.format.width();
                if table.as_ref().is_none_or(|(e, tw)| {
                    entries.len() as u64 * w as u64 > e.len() as u64 * *tw as u64
                }) {
                    table = Some((entries.clone(), w));
                }
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    if let Some((a, b)) = product {
        out.push(Primitive::Product { a, b });
    }
    if adder > 1 {
        out.push(Primitive::Adder { width: adder });
    }
    if let Some((entries, width)) = table {
        out.push(Primitive::TableRead { entries, width });
    }
    out
}

/// One primitive's measurement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PrimitiveFmax {
    /// The primitive ([`Primitive::name`]).
    pub primitive: String,
    /// Median Fmax over the seeds, MHz (`None` when it could not be timed).
    pub fmax_mhz: Option<f64>,
    /// Each seed's place and route.
    pub seed_timings: Vec<SeedTiming>,
    /// What went wrong; empty when all went well.
    pub note: String,
}

/// The ceiling a design is measured against: its slowest lone primitive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Ceiling {
    /// The slowest primitive ([`Primitive::name`]); `None` when none could be timed.
    pub primitive: Option<String>,
    /// Its median Fmax, MHz.
    pub fmax_mhz: Option<f64>,
    /// Every primitive measured.
    pub measured: Vec<PrimitiveFmax>,
}

/// Places and times each of the datapath's primitives with `options` (its seeds), in
/// sub-folders of `dir`, and takes the slowest.
pub fn measure(dp: &Datapath, dir: &Path, options: &SynthOptions) -> Result<Ceiling, String> {
    let mut measured = Vec::new();
    for (i, p) in primitives(dp).iter().enumerate() {
        let sub = dir.join(format!("ceiling-{i}"));
        let r = synth::synthesize(&p.design(), &sub, options)?;
        let timing = r.timing.as_ref();
        measured.push(PrimitiveFmax {
            primitive: p.name(),
            fmax_mhz: timing.and_then(|t| t.fmax_mhz),
            seed_timings: timing.map_or(Vec::new(), |t| t.seeds.clone()),
            note: timing.map_or(String::new(), |t| t.note.clone()),
        });
    }
    let slowest = measured
        .iter()
        .filter(|m| m.fmax_mhz.is_some())
        .min_by(|a, b| a.fmax_mhz.partial_cmp(&b.fmax_mhz).expect("finite"));
    Ok(Ceiling {
        primitive: slowest.map(|m| m.primitive.clone()),
        fmax_mhz: slowest.and_then(|m| m.fmax_mhz),
        measured,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::{Config, Datapath};
    use crate::eda::target::Target;

    #[test]
    fn the_units_primitives_come_from_its_graph() {
        let config = Config::new(12, crate::math::reference::Form::Integral)
            .unwrap()
            .scheduled(Target::Ecp5, crate::datapath::graph::Pipeline::Auto);
        let dp = Datapath::new(&config).unwrap();
        let p = primitives(&dp);
        // On ECP5 a product is cut into DSP tiles, so no product operand exceeds 18 bits.
        match p.first() {
            Some(Primitive::Product { a, b }) => assert!(*a <= 18 && *b <= 18 && a >= b),
            other => panic!("{other:?}"),
        }
        assert!(
            p.iter()
                .any(|q| matches!(q, Primitive::Adder { width } if *width > 12))
        );
        let Some(Primitive::TableRead { entries, width }) = p.last() else {
            panic!("{p:?}")
        };
        let text = &p.last().unwrap().design().files[0].1;
        assert_eq!(text.matches("rom[").count(), entries.len() + 1, "{width}");
        for q in &p {
            let d = q.design();
            assert!(d.files[0].1.contains("module ceiling_primitive"));
        }
    }
}

//! The devices a design is measured on, each one record ([`Device`]) in the spirit of
//! FloPoCo's `Target` classes and Amaranth's platform files: what the device holds, how Yosys
//! maps to it, which placer times it with which pin constraints, how the tools' reports
//! read, the delay model handed to the scheduler and, for the gate-level proxy, the gate
//! weights. Everything target-specific reads the record; the records sit one family per file
//! ([`ice40`], [`ecp5`], [`gowin`], [`nexus`], [`gates`]) and [`DEVICES`] lists them in
//! report order. The target list of `--help`, the error messages and the docs' table
//! ([`markdown_table`]) are generated from them.

pub mod ecp5;
pub mod gates;
pub mod gowin;
pub mod ice40;
pub mod nexus;

pub use crate::datapath::target::Target;
pub use gates::{NAND2_DFF, NAND2_WEIGHTS, nand2_weight};

use crate::datapath::graph::DelayModel;
use crate::datapath::{Config, Datapath};
use crate::eda::tools::Yosys;
use crate::error::InputError;
use serde::Serialize;

/// What a device holds; `None` where it sets no limit (the gate-level proxy).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct Capacity {
    /// LUT4 sites (iCE40: logic cells, each one LUT4 + one flip-flop).
    pub luts: Option<u64>,
    /// Flip-flops.
    pub ffs: Option<u64>,
    /// Hard multiplier (DSP) blocks.
    pub dsps: Option<u64>,
    /// Block RAMs.
    pub brams: Option<u64>,
    /// Bits of one block RAM.
    pub bram_bits: u64,
}

/// A family's hard multiplier block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DspBlock {
    /// The Yosys cell one block is counted by (`SB_MAC16`, `MULT18X18D`, `MULT18X18`).
    pub primitive: &'static str,
    /// Unsigned operand width of one block (the scheduler's tile side).
    pub tile_bits: u32,
    /// The registers the block holds inside (input, pipeline, output), by their primitive
    /// parameter names; empty when it has none.
    pub registers: &'static [&'static str],
}

/// A family's block RAM.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BramBlock {
    /// The Yosys cell one block is counted by.
    pub primitive: &'static str,
    /// Bits of one block.
    pub bits: u64,
    /// Whether the block has an output register after its read register.
    pub output_register: bool,
}

/// What one Yosys cell counts as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellKind {
    /// A LUT site.
    Lut,
    /// A carry (adder) cell.
    Carry,
    /// A flip-flop.
    Ff,
    /// A hard multiplier block.
    Dsp,
    /// A block RAM.
    Bram,
}

/// How one Yosys cell name of `stat` is counted: an exact name, or every name with a prefix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellRule {
    /// The cell name, or its prefix when `prefix` is set.
    pub name: &'static str,
    /// Match every cell whose name starts with `name`.
    pub prefix: bool,
    /// What the cell counts as.
    pub kind: CellKind,
    /// How many of `kind` one cell is (Nexus' WIDEFN9 is two LUT4s).
    pub each: u64,
}

impl CellRule {
    /// A rule for one exact cell name.
    pub const fn exact(name: &'static str, kind: CellKind) -> CellRule {
        CellRule {
            name,
            prefix: false,
            kind,
            each: 1,
        }
    }

    /// A rule for one exact cell name that counts as `each` of `kind`.
    pub const fn exact_each(name: &'static str, kind: CellKind, each: u64) -> CellRule {
        CellRule {
            name,
            prefix: false,
            kind,
            each,
        }
    }

    /// A rule for every cell name starting with `name`.
    pub const fn prefix(name: &'static str, kind: CellKind) -> CellRule {
        CellRule {
            name,
            prefix: true,
            kind,
            each: 1,
        }
    }

    /// Whether the rule counts `cell`.
    pub fn matches(&self, cell: &str) -> bool {
        if self.prefix {
            cell.starts_with(self.name)
        } else {
            cell == self.name
        }
    }
}

/// How a device's area is quoted in tables and compared in "best per target".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaRule {
    /// iCE40: a logic cell holds one LUT4 and one flip-flop, so the larger count is the
    /// area (a lower bound of the logic cells).
    LogicCells,
    /// LUT4 sites (a carry cell counts as the LUT sites it takes).
    LutSites,
    /// NAND2-equivalent area of the gate-level proxy.
    Nand2,
}

impl AreaRule {
    /// The area from a design's counts: LUT4 sites (carries already counted as the LUT
    /// sites they take), flip-flops and NAND2 equivalents; `None` when a count it needs is
    /// missing.
    pub fn of(self, lut_sites: Option<u64>, ffs: Option<u64>, nand2: Option<f64>) -> Option<f64> {
        match self {
            AreaRule::LogicCells => Some(lut_sites?.max(ffs?) as f64),
            AreaRule::LutSites => lut_sites.map(|v| v as f64),
            AreaRule::Nand2 => nand2,
        }
    }

    /// The unit the area is quoted in.
    pub fn unit(self) -> &'static str {
        match self {
            AreaRule::LogicCells => "logic cells",
            AreaRule::LutSites => "LUT4 sites",
            AreaRule::Nand2 => "NAND2 eq.",
        }
    }
}

/// The syntax of a family's pin constraints file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PinFormat {
    /// Gowin's `.cst`: `IO_LOC "port" site;`.
    Cst,
    /// Lattice Radiant's `.pdc`: `ldc_set_location -site {site} [get_ports port]`.
    Pdc,
}

/// Where the wrapper's five pins go, for a placer that refuses unconstrained pins.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PinConstraints {
    /// The file's syntax.
    pub format: PinFormat,
    /// The file's name in the run folder.
    pub file: &'static str,
    /// The placer's arguments that read it.
    pub args: &'static [&'static str],
    /// (port, site) of each wrapper port: clk, rst_pin, sin, load, sout.
    pub sites: &'static [(&'static str, &'static str)],
}

impl PinConstraints {
    /// The constraints file's text.
    pub fn text(&self) -> String {
        self.sites
            .iter()
            .map(|(port, site)| match self.format {
                PinFormat::Cst => format!("IO_LOC \"{port}\" {site};\n"),
                PinFormat::Pdc => format!("ldc_set_location -site {{{site}}} [get_ports {port}]\n"),
            })
            .collect()
    }
}

/// A family's placer and how its log reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placer {
    /// The nextpnr program.
    pub program: &'static str,
    /// Its device arguments.
    pub device_args: &'static [&'static str],
    /// The pin constraints the family needs, if any.
    pub pins: Option<PinConstraints>,
    /// The clock (MHz) given to the timing-driven placer: above what the device's fastest
    /// design here reaches, so that the placer keeps pushing; the achieved Fmax is reported
    /// whatever it is.
    pub target_mhz: u32,
    /// The placer's name for a logic cell in its utilisation table (`ICESTORM_LC:`).
    pub logic_cell: &'static str,
}

/// The simulation models Yosys ships for a family's cells, which a post-synthesis netlist is
/// simulated with (`cosim --netlist`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimModels {
    /// Model files, relative to the Yosys data folder (`ice40/cells_sim.v`).
    pub files: &'static [&'static str],
    /// Macros defined before them (iCE40's port defaults are SystemVerilog, which the
    /// simulators' Verilog-2005 mode refuses: `NO_ICE40_DEFAULT_ASSIGNMENTS`).
    pub defines: &'static [&'static str],
}

/// The gate-level proxy's NAND2-equivalent weights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GateWeights {
    /// (Yosys gate name without `$_`/`_`, weight).
    pub gates: &'static [(&'static str, f64)],
    /// A plain D flip-flop.
    pub dff: f64,
    /// What an enable adds to a flip-flop (a MUX2).
    pub enable: f64,
    /// What a synchronous set or reset adds (an AND2).
    pub reset: f64,
}

/// One device: everything the tool knows about a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Device {
    /// The target this record describes.
    pub target: Target,
    /// The device family.
    pub family: &'static str,
    /// The part number.
    pub part: &'static str,
    /// The package.
    pub package: &'static str,
    /// The full name, for reports.
    pub description: &'static str,
    /// What it holds.
    pub capacity: Capacity,
    /// Its hard multiplier, if any.
    pub dsp: Option<DspBlock>,
    /// Its block RAM, if any.
    pub bram: Option<BramBlock>,
    /// The Yosys the family is synthesized with, when only one works for it (the other
    /// cannot map it or writes netlists its placer rejects); `None`: `--yosys` chooses.
    pub yosys: Option<Yosys>,
    /// The Yosys synthesis command, `{top}` standing for the top module.
    pub synth: &'static str,
    /// The placer, if the target has one.
    pub placer: Option<Placer>,
    /// How the cells of Yosys' `stat` are counted.
    pub cells: &'static [CellRule],
    /// LUT sites one carry cell takes (ECP5's CCU2C: 2; iCE40's SB_CARRY sits beside its LUT: 0).
    pub lut_sites_per_carry: u64,
    /// How the area is quoted.
    pub area: AreaRule,
    /// The delay model handed to the scheduler.
    pub delays: DelayModel,
    /// Where the delay model's coefficients come from.
    pub calibration: &'static str,
    /// The gate-level proxy's weights (`gates` only).
    pub gate_weights: Option<GateWeights>,
    /// What the flow cannot do on this device with the tools installed, said in reports.
    pub limits: &'static str,
    /// The simulation models of the family's cells (none for the gate-level proxy, whose
    /// netlist Yosys writes as plain Verilog).
    pub sim_models: SimModels,
    /// What to install when the target's tools are missing.
    pub install: &'static str,
}

/// Every device record, in the order of [`Target::ALL`].
pub const DEVICES: [&Device; 7] = [
    &ice40::HX8K,
    &ice40::UP5K,
    &ecp5::ECP5_85F,
    &gowin::GW1N9,
    &gowin::GW2A18,
    &nexus::NEXUS40,
    &gates::GATES,
];

impl Target {
    /// The target's device record.
    pub fn record(self) -> &'static Device {
        let at = Target::ALL
            .iter()
            .position(|t| *t == self)
            .expect("every target is in Target::ALL");
        DEVICES[at]
    }

    /// The device's full name, for reports.
    pub fn device(self) -> &'static str {
        self.record().description
    }

    /// The target's delay model, handed to the core's scheduler as data.
    pub fn delay_model(self) -> DelayModel {
        self.record().delays
    }

    /// What the device holds.
    pub fn capacity(self) -> Capacity {
        self.record().capacity
    }

    /// Whether the target has hard multipliers.
    pub fn has_dsp(self) -> bool {
        self.record().dsp.is_some()
    }

    /// Whether the target is the gate-level proxy (no placer, areas in NAND2 equivalents).
    pub fn is_gates(self) -> bool {
        self.record().area == AreaRule::Nand2
    }

    /// The Yosys synthesis command for top module `top` (after `read_verilog`/`hierarchy`).
    pub fn synth_command(self, top: &str) -> String {
        self.record().synth.replace("{top}", top)
    }

    /// The place-and-route program, if the target has one.
    pub fn placer(self) -> Option<&'static str> {
        self.record().placer.map(|p| p.program)
    }

    /// What to install when the target's tools are missing.
    pub fn install_hint(self) -> &'static str {
        self.record().install
    }
}

/// How a device's area is counted, in words: the measure, and how its carry and wide-LUT
/// cells count towards it (read from its cell rules).
fn area_words(d: &Device) -> String {
    match d.area {
        AreaRule::LogicCells => "logic cells = max(LUT4, FF)".into(),
        AreaRule::Nand2 => "NAND2 eq.".into(),
        AreaRule::LutSites => {
            let mut parts = Vec::new();
            if let Some(carry) = d.cells.iter().find(|r| r.kind == CellKind::Carry) {
                parts.push(format!("{} = {}", carry.name, d.lut_sites_per_carry));
            }
            for wide in d
                .cells
                .iter()
                .filter(|r| r.kind == CellKind::Lut && r.each > 1)
            {
                parts.push(format!("{} = {}", wide.name, wide.each));
            }
            if parts.is_empty() {
                "LUT4 sites".into()
            } else {
                format!("LUT4 sites ({})", parts.join(", "))
            }
        }
    }
}

/// A count as the docs write it, a space between thousands: `7680` as `7 680`.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The targets' table for docs/usage.md: name, device, its logic, DSP blocks and block
/// RAMs, how its area is counted, its flow.
pub fn markdown_table() -> String {
    let mut s = String::from(
        "| target | device | family | logic | DSP blocks | block RAMs | area counted as | Yosys script | placer |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for d in DEVICES {
        let logic = d.capacity.luts.map_or("–".to_string(), |n| {
            format!("{} {}", grouped(n), d.area.unit())
        });
        let dsp = d.dsp.map_or("–".to_string(), |b| {
            format!(
                "{} × {} ({}×{})",
                d.capacity.dsps.unwrap_or(0),
                b.primitive,
                b.tile_bits,
                b.tile_bits
            )
        });
        let bram = d.bram.map_or("–".to_string(), |b| {
            format!(
                "{} × {} ({} bits)",
                d.capacity.brams.unwrap_or(0),
                b.primitive,
                b.bits
            )
        });
        let placer = d.placer.map_or("–".to_string(), |p| {
            let mut s = format!("`{} {}`", p.program, p.device_args.join(" "));
            if let Some(pins) = p.pins {
                s += &format!(" + `{}`", pins.file);
            }
            s + &format!(", {} MHz", p.target_mhz)
        });
        s += &format!(
            "| `{}` | {} | {} | {} | {} | {} | {} | `{}` | {} |\n",
            d.target.name(),
            d.description,
            d.family,
            logic,
            dsp,
            bram,
            area_words(d),
            d.synth.replace("{top}", "TOP"),
            placer
        );
    }
    s
}

/// The `--target` help text: each target's name and device.
pub fn help_text() -> String {
    DEVICES
        .iter()
        .map(|d| format!("{} ({})", d.target.name(), d.description))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Datapath {
    /// The datapath of a configuration, scheduled with its target's delays
    /// ([`Target::delay_model`]): the device knowledge handed to the core.
    pub fn new(config: &Config) -> Result<Datapath, InputError> {
        Datapath::with_delays(config, config.target.delay_model())
    }

    /// The reciprocal alone of a configuration ([`Datapath::reciprocal_alone`]), scheduled
    /// with its target's delays.
    pub fn reciprocal_for_target(config: &Config) -> Result<Datapath, InputError> {
        Datapath::reciprocal_alone(config, config.target.delay_model())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for t in Target::ALL {
            assert_eq!(Target::parse(t.name()).unwrap(), t);
        }
    }

    #[test]
    fn every_target_has_its_own_record() {
        for (t, d) in Target::ALL.iter().zip(DEVICES) {
            assert_eq!(*t, d.target);
            assert_eq!(t.record().target, *t);
            assert_eq!(d.delays.target, *t, "{t}: the delay model names its target");
            assert_eq!(d.dsp.is_some(), d.delays.dsp_tile.is_some(), "{t}");
            if let Some(b) = d.dsp {
                assert_eq!(Some(b.tile_bits), d.delays.dsp_tile, "{t}");
                assert!(d.capacity.dsps.unwrap() > 0, "{t}");
            }
            if let Some(b) = d.bram {
                assert_eq!(b.bits, d.capacity.bram_bits, "{t}");
            }
            assert_eq!(d.placer.is_none(), t.is_gates(), "{t}");
            assert_eq!(d.gate_weights.is_some(), t.is_gates(), "{t}");
            assert!(!d.cells.is_empty() || t.is_gates(), "{t}");
            assert!(d.synth.contains("{top}"), "{t}");
        }
        let table = markdown_table();
        assert_eq!(table.lines().count(), 2 + Target::ALL.len());
        assert!(table.contains("`gw2a18`") && table.contains("pins.cst"));
    }

    #[test]
    fn pin_files_name_every_wrapper_port() {
        for d in DEVICES {
            if let Some(pins) = d.placer.and_then(|p| p.pins) {
                let text = pins.text();
                for port in ["clk", "rst_pin", "sin", "load", "sout"] {
                    assert!(text.contains(port), "{}: {text}", d.target);
                }
            }
        }
    }
}

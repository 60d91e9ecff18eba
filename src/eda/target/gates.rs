//! The technology-independent gate-level proxy: `synth -flatten` then ABC mapped to AND,
//! NAND, OR, NOR, XOR, XNOR, MUX and NOT, with a NAND2-equivalent area ([`NAND2_WEIGHTS`])
//! and the depth in gate levels of the slowest register-to-register path. A proxy for an
//! ASIC, not a sign-off figure: no wire load, no drive strengths, no library.

use super::{AreaRule, Capacity, Device, GateWeights, SimModels, Target};
use crate::datapath::graph::DelayModel;

/// NAND2-equivalent area of each generic cell of the gate-level proxy (cell, weight), after
/// the usual ratios of a standard-cell library's transistor counts: NAND2/NOR2 = 1 (4
/// transistors), NOT ⅔, AND2/OR2 4⁄3, XOR2/XNOR2 and MUX2 2⅓ (transmission-gate forms), a plain
/// D flip-flop 4½; each enable adds a MUX2 and each synchronous set or reset an AND2 (see
/// [`nand2_weight`]).
pub const NAND2_WEIGHTS: [(&str, f64); 8] = [
    ("NAND", 1.0),
    ("NOR", 1.0),
    ("NOT", 2.0 / 3.0),
    ("AND", 4.0 / 3.0),
    ("OR", 4.0 / 3.0),
    ("XOR", 7.0 / 3.0),
    ("XNOR", 7.0 / 3.0),
    ("MUX", 7.0 / 3.0),
];
/// NAND2-equivalent area of a plain D flip-flop.
pub const NAND2_DFF: f64 = 4.5;

/// The proxy's weights as its record holds them.
const WEIGHTS: GateWeights = GateWeights {
    gates: &NAND2_WEIGHTS,
    dff: NAND2_DFF,
    enable: 7.0 / 3.0,
    reset: 4.0 / 3.0,
};

/// The NAND2-equivalent area of one Yosys internal gate cell (`$_NAND_`, `$_DFFE_PP_`,
/// `$_SDFFCE_PN0P_`, …); `None` for a cell that is not a gate or flip-flop.
pub fn nand2_weight(cell: &str) -> Option<f64> {
    let w = WEIGHTS;
    let name = cell.strip_prefix("$_")?.strip_suffix('_')?;
    if let Some((_, weight)) = w.gates.iter().find(|(g, _)| *g == name) {
        return Some(*weight);
    }
    // Flip-flops: $_DFF_P_, $_DFFE_PP_, $_SDFF_PP0_, $_SDFFE_PP0P_, $_SDFFCE_PN0P_, $_DFFSR_…
    let kind = name.split('_').next()?;
    let (resets, rest) = match kind.strip_prefix("SDFF") {
        Some(rest) => (1.0, rest),
        None => match kind.strip_prefix("DFFSR") {
            Some(rest) => (2.0, rest),
            None => (0.0, kind.strip_prefix("DFF")?),
        },
    };
    let enable = if rest.contains('E') { 1.0 } else { 0.0 };
    Some(w.dff + enable * w.enable + resets * w.reset)
}

/// Generic gates (ASIC proxy).
pub const GATES: Device = Device {
    target: Target::Gates,
    family: "generic gates",
    part: "–",
    package: "–",
    description: "generic gates (ASIC proxy)",
    capacity: Capacity {
        luts: None,
        ffs: None,
        dsps: None,
        brams: None,
        bram_bits: 0,
    },
    dsp: None,
    bram: None,
    yosys: None,
    synth: "synth -flatten -top {top}; abc -g AND,NAND,OR,NOR,XOR,XNOR,MUX; opt_clean",
    placer: None,
    cells: &[],
    lut_sites_per_carry: 0,
    area: AreaRule::Nand2,
    // Gate levels of ABC's mapping (`ltp -noff`): the lone W×W product measures 30, 46
    // and 60 levels at W = 8, 12, 16 (1.9 per operand bit); adders ripple.
    delays: DelayModel {
        target: Target::Gates,
        lut: 2.0,
        add_base: 2.0,
        add_per_bit: 1.0,
        mul_base: 0.0,
        mul_per_row: 0.0,
        mul_per_col: 1.9,
        dsp_tile: None,
        dsp: 0.0,
        bram_clock_to_out: 0.0,
        bram_min_bits: u64::MAX,
        register: 0.0,
    },
    calibration: "gate levels of ABC's mapping (`ltp -noff`) of lone operations",
    gate_weights: Some(WEIGHTS),
    limits: "",
    sim_models: SimModels {
        files: &[],
        defines: &[],
    },
    install: "yosys (Debian package; scripts/install-tools.sh installs it)",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gate_weights() {
        assert_eq!(nand2_weight("$_NAND_"), Some(1.0));
        assert_eq!(nand2_weight("$_DFF_P_"), Some(4.5));
        let e = nand2_weight("$_DFFE_PP_").unwrap();
        assert!((e - (4.5 + 7.0 / 3.0)).abs() < 1e-12);
        let sce = nand2_weight("$_SDFFCE_PN0P_").unwrap();
        assert!((sce - (4.5 + 7.0 / 3.0 + 4.0 / 3.0)).abs() < 1e-12);
        assert_eq!(nand2_weight("$scopeinfo"), None);
        assert_eq!(nand2_weight("SB_LUT4"), None);
    }
}

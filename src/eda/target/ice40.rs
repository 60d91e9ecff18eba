//! Lattice iCE40: the HX8K (no hard multipliers: every product is a LUT array) and the
//! UltraPlus 5K (`synth_ice40 -dsp`: eight SB_MAC16 blocks). Both are placed by
//! nextpnr-ice40 (Debian's), which needs no pin constraints.

use super::{
    AreaRule, BramBlock, Capacity, CellKind, CellRule, Device, DspBlock, Placer, SimModels, Target,
};
use crate::datapath::graph::DelayModel;

/// How iCE40 cells read in Yosys' `stat`.
const CELLS: &[CellRule] = &[
    CellRule::exact("SB_LUT4", CellKind::Lut),
    CellRule::exact("SB_CARRY", CellKind::Carry),
    CellRule::prefix("SB_DFF", CellKind::Ff),
    CellRule::prefix("SB_RAM40_4K", CellKind::Bram),
    CellRule::exact("SB_MAC16", CellKind::Dsp),
];

/// The iCE40 block RAM (4 kbit, its read register inside, no output register).
const RAM40: BramBlock = BramBlock {
    primitive: "SB_RAM40_4K",
    bits: 4096,
    output_register: false,
};

const INSTALL: &str =
    "yosys and nextpnr-ice40 (Debian packages; scripts/install-tools.sh installs them)";

/// iCE40 HX8K (ct256).
pub const HX8K: Device = Device {
    target: Target::Hx8k,
    family: "iCE40",
    part: "iCE40HX8K",
    package: "ct256",
    description: "iCE40 HX8K (ct256)",
    capacity: Capacity {
        luts: Some(7680),
        ffs: Some(7680),
        dsps: Some(0),
        brams: Some(32),
        bram_bits: 4096,
    },
    dsp: None,
    bram: Some(RAM40),
    yosys: None,
    synth: "synth_ice40 -top {top}",
    placer: Some(Placer {
        program: "nextpnr-ice40",
        device_args: &["--hx8k", "--package", "ct256"],
        pins: None,
        target_mhz: 100,
        logic_cell: "ICESTORM_LC:",
    }),
    cells: CELLS,
    lut_sites_per_carry: 0,
    area: AreaRule::LogicCells,
    delays: DelayModel {
        target: Target::Hx8k,
        lut: 1.15,
        add_base: 1.9,
        add_per_bit: 0.15,
        mul_base: -1.56,
        mul_per_row: 2.355,
        mul_per_col: 0.1625,
        dsp_tile: None,
        dsp: 0.0,
        bram_clock_to_out: 3.0,
        bram_min_bits: 2048,
        register: 1.6,
    },
    calibration: "lone registered operations, nextpnr-ice40 0.4, median of seeds 1-3; product rms 0.3 ns on 9 shapes",
    gate_weights: None,
    limits: "",
    sim_models: SimModels {
        files: &["ice40/cells_sim.v"],
        defines: &["NO_ICE40_DEFAULT_ASSIGNMENTS"],
    },
    install: INSTALL,
};

/// iCE40 UltraPlus 5K (sg48).
pub const UP5K: Device = Device {
    target: Target::Up5k,
    part: "iCE40UP5K",
    package: "sg48",
    description: "iCE40 UltraPlus 5K (sg48)",
    capacity: Capacity {
        luts: Some(5280),
        ffs: Some(5280),
        dsps: Some(8),
        brams: Some(30),
        bram_bits: 4096,
    },
    dsp: Some(DspBlock {
        primitive: "SB_MAC16",
        tile_bits: 16,
        registers: &[
            "A_REG",
            "B_REG",
            "PIPELINE_16x16_MULT_REG2",
            "TOPOUTPUT_SELECT",
        ],
    }),
    synth: "synth_ice40 -dsp -top {top}",
    placer: Some(Placer {
        program: "nextpnr-ice40",
        device_args: &["--up5k", "--package", "sg48"],
        pins: None,
        target_mhz: 100,
        logic_cell: "ICESTORM_LC:",
    }),
    // nextpnr does not time through an SB_MAC16 (every port is taken as registered);
    // 9 ns is an estimate of the combinational multiply, not a measurement.
    delays: DelayModel {
        target: Target::Up5k,
        lut: 2.5,
        add_base: 5.7,
        add_per_bit: 0.35,
        mul_base: -1.56,
        mul_per_row: 5.0,
        mul_per_col: 0.35,
        dsp_tile: Some(16),
        dsp: 9.0,
        bram_clock_to_out: 4.5,
        bram_min_bits: 2048,
        register: 4.4,
    },
    calibration: "lone registered operations, nextpnr-ice40 0.4, median of seeds 1-3; the SB_MAC16's 9 ns is an estimate (nextpnr does not time through it)",
    limits: "nextpnr-ice40 takes every SB_MAC16 port as registered, so a path through one is not timed",
    ..HX8K
};

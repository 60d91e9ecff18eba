//! The rows of a sweep, as `sweep.csv` and `sweep.json` hold them: the [`Row`] type, its
//! [`COLUMNS`] and the [`DESIGNS`] a row names. The sweep fills them and the plots read them.

use serde::{Deserialize, Serialize};

/// The designs of a sweep row, in report order.
pub const DESIGNS: [&str; 5] = [
    "unit",
    "naive_divide",
    "naive_square",
    "multiplier",
    "pipelined_divide",
];

/// One line of `sweep.csv` / one element of `rows` in `sweep.json`. See [`COLUMNS`].
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// W.
    pub bits: u32,
    /// One of [`DESIGNS`].
    pub design: String,
    /// The target's name.
    pub target: String,
    /// The synthesis flow (target, Yosys, passes).
    pub flow: String,
    /// The lobe's form.
    pub form: String,
    /// The unit's reciprocal method (`None` for the baselines, which divide).
    #[serde(default)]
    pub reciprocal: Option<String>,
    /// The output format (`fixed` for every baseline).
    #[serde(default)]
    pub output: Option<String>,
    /// Datapath configuration hash.
    pub config_hash: String,
    /// Pipeline latency in cycles.
    pub latency_cycles: u32,
    /// `exhaustive` or `sampled`.
    pub accuracy_mode: Option<String>,
    /// Inputs checked.
    pub inputs_checked: Option<u64>,
    /// Inputs above 1 ulp.
    pub failures: Option<u64>,
    /// Largest error, ulps.
    pub max_err_ulps: Option<f64>,
    /// RMS error, ulps.
    pub rms_err_ulps: Option<f64>,
    /// Largest absolute error.
    pub max_err_abs: Option<f64>,
    /// RMS absolute error.
    pub rms_err_abs: Option<f64>,
    /// −log2 of the largest absolute error.
    pub correct_bits: Option<f64>,
    /// Largest relative error at c = 1.
    pub peak_rel_err: Option<f64>,
    /// c of the worst input.
    pub worst_c: Option<f64>,
    /// n of the worst input.
    pub worst_n: Option<f64>,
    /// Coefficient of the worst input.
    pub worst_coef: Option<f64>,
    /// Exponents ρ_q was computed at.
    pub rho_n_count: Option<u64>,
    /// Whether those were sampled.
    pub rho_n_sampled: Option<bool>,
    /// Smallest ρ_q with the unit's coefficient.
    pub rho_unit_min: Option<f64>,
    /// Largest ρ_q with the unit's coefficient.
    pub rho_unit_max: Option<f64>,
    /// Smallest ρ_q with the article's fit.
    pub rho_fit_min: Option<f64>,
    /// Largest ρ_q with the article's fit.
    pub rho_fit_max: Option<f64>,
    /// n of the largest ρ_q with the fit.
    pub rho_fit_max_n: Option<f64>,
    /// Largest ρ_q with coef(n) rounded toward zero.
    pub rho_continuous_max: Option<f64>,
    /// LUT4 sites (ECP5: LUT4 + 2 × CCU2C).
    pub luts: Option<u64>,
    /// LUT4 cells alone.
    pub lut4: Option<u64>,
    /// Flip-flops.
    pub ffs: Option<u64>,
    /// Carry cells (SB_CARRY or CCU2C).
    pub carries: Option<u64>,
    /// DSP blocks (SB_MAC16 or MULT18X18D).
    pub dsps: Option<u64>,
    /// Block RAMs.
    pub brams: Option<u64>,
    /// Block RAM bits.
    pub ram_bits: Option<u64>,
    /// Bits of the reciprocal table (entries × entry width) in the datapath.
    pub table_rom_bits: Option<u64>,
    /// Gates (gate-level proxy).
    pub gates: Option<u64>,
    /// NAND2-equivalent area (gate-level proxy).
    pub nand2_eq: Option<f64>,
    /// Gate levels of the slowest stage (gate-level proxy).
    pub depth: Option<u32>,
    /// Whether it fits the device (placed and routed, or by resource count without
    /// place and route).
    pub fits: Option<bool>,
    /// Logic cells used on the device (wrapper included).
    pub logic_cells: Option<u64>,
    /// Post-route Fmax, MHz.
    pub fmax_mhz: Option<f64>,
    /// 1000 / Fmax: ns per result (one result per clock).
    pub ns_per_result: Option<f64>,
    /// latency × ns per result.
    pub latency_ns: Option<f64>,
    /// The critical path nextpnr names.
    pub critical_path: Option<String>,
    /// Yosys seconds.
    pub yosys_s: Option<f64>,
    /// nextpnr seconds.
    pub pnr_s: Option<f64>,
    /// Verilator build seconds.
    pub verilator_build_s: Option<f64>,
    /// Verilator vectors per second.
    pub vectors_per_s: Option<f64>,
    /// Bit-accurate model evaluations per second (one core).
    pub model_evals_per_s: Option<f64>,
    /// The synthesis and placement tools with their versions.
    pub tools: Option<String>,
    /// Why the unit's datapath was refused in this configuration on this target (`None`:
    /// built).
    #[serde(default)]
    pub not_built: Option<String>,
    /// What is missing and why.
    pub note: String,
}

/// Column name and meaning, in CSV order; the CSV header is exactly these names.
pub const COLUMNS: [(&str, &str); 55] = [
    ("bits", "W: input c is UQ1.W, output has W fraction bits"),
    (
        "design",
        "unit (generated), naive_divide (a), naive_square (b), multiplier (c: lone registered WxW), pipelined_divide (d)",
    ),
    ("target", "hx8k, up5k, ecp5 or gates"),
    (
        "flow",
        "target, with +current for the current Yosys and +booth for its booth pass",
    ),
    ("form", "lobe form: integral or printed"),
    (
        "reciprocal",
        "the unit's reciprocal method: newton, table or digit (empty for the baselines, which divide)",
    ),
    (
        "output",
        "output format: fixed, float, binary16 or binary32 (the baselines are all fixed)",
    ),
    (
        "config_hash",
        "datapath configuration hash (Datapath::hash)",
    ),
    ("latency_cycles", "pipeline latency, clock cycles"),
    (
        "accuracy_mode",
        "exhaustive (every c code x every integer n) or sampled (hard cases + random)",
    ),
    ("inputs_checked", "inputs compared against exact math"),
    (
        "failures",
        "inputs not faithful: error above 1 ulp (fixed point), 1 ulp or more (floats)",
    ),
    (
        "max_err_ulps",
        "largest |model - exact| in units of the faithful bound: output ulps 2^-W for fixed point, one ulp of the exact value's binade for floats",
    ),
    ("rms_err_ulps", "RMS error in the same units"),
    ("max_err_abs", "largest absolute error"),
    ("rms_err_abs", "RMS absolute error"),
    (
        "correct_bits",
        "-log2(max_err_abs): fraction bits that are right",
    ),
    ("peak_rel_err", "largest relative error at the peak c = 1"),
    ("worst_c", "c of the worst input"),
    ("worst_n", "n of the worst input"),
    ("worst_coef", "coefficient loaded at the worst input"),
    (
        "rho_n_count",
        "exponents n in [1, 1000] at which rho_q was computed",
    ),
    ("rho_n_sampled", "true when those exponents are a sample"),
    ("rho_unit_min", "smallest rho_q with the unit's coefficient"),
    (
        "rho_unit_max",
        "largest rho_q with the unit's coefficient (must be <= 1)",
    ),
    (
        "rho_fit_min",
        "smallest rho_q with the article's fit coef_fit(n) rounded toward zero",
    ),
    (
        "rho_fit_max",
        "largest rho_q with the article's fit (> 1: the fit gains energy)",
    ),
    ("rho_fit_max_n", "n of rho_fit_max"),
    (
        "rho_continuous_max",
        "largest rho_q with the exact continuous coef(n) rounded toward zero",
    ),
    (
        "luts",
        "LUT4 sites of the design alone: SB_LUT4 on iCE40, LUT4 + 2 x CCU2C on ECP5",
    ),
    (
        "lut4",
        "LUT4 cells alone (ECP5: without the CCU2C adder cells)",
    ),
    ("ffs", "flip-flops of the design alone"),
    (
        "carries",
        "carry cells: SB_CARRY (iCE40) or CCU2C (ECP5, 2 bits each)",
    ),
    ("dsps", "DSP blocks: SB_MAC16 (UP5K) or MULT18X18D (ECP5)"),
    (
        "brams",
        "block RAMs: SB_RAM40_4K (4 kbit) or DP16KD (18 kbit)",
    ),
    ("ram_bits", "block RAM bits (blocks x bits per block)"),
    (
        "table_rom_bits",
        "reciprocal table bits (entries x entry width) of the datapath",
    ),
    (
        "gates",
        "gates target: generic logic gates (flip-flops not included)",
    ),
    (
        "nand2_eq",
        "gates target: NAND2-equivalent area, flip-flops included (weights in docs/sweep.md)",
    ),
    (
        "depth",
        "gates target: gate levels of the longest path between registers or ports",
    ),
    (
        "fits",
        "fits the device: placed and routed inside the registered-I/O wrapper (without place and route: by resource count)",
    ),
    (
        "logic_cells",
        "logic cells used on the device, wrapper included",
    ),
    ("fmax_mhz", "post-route Fmax from nextpnr, MHz"),
    ("ns_per_result", "1000 / fmax_mhz (one result per clock)"),
    ("latency_ns", "latency_cycles x ns_per_result"),
    (
        "critical_path",
        "the critical path nextpnr names: source -> sink (logic steps, delay)",
    ),
    ("yosys_s", "Yosys run time, s"),
    ("pnr_s", "nextpnr run time, s"),
    (
        "verilator_build_s",
        "verilator --cc --exe --build -O3 time, s",
    ),
    (
        "vectors_per_s",
        "Verilator simulation rate, one vector per clock",
    ),
    (
        "model_evals_per_s",
        "bit-accurate Rust model evaluations per second, one core",
    ),
    (
        "tools",
        "the synthesis and placement tools that ran, with versions",
    ),
    (
        "not_built",
        "why the unit's datapath was refused in this configuration on this target (empty: built)",
    ),
    ("note", "what is missing and why"),
    (
        "from_cache",
        "(JSON only) true when the row was loaded from the cache",
    ),
];

//! The rows of a sweep, as `sweep.csv` and `sweep.json` hold them: the [`Row`] type, its
//! [`columns`] and the [`DESIGNS`] a row names. The sweep fills them and the plots read them.

use crate::sweep::baselines::Baseline;
use serde::{Deserialize, Serialize};

/// One design of a sweep: the generated unit or a baseline. Its name ([`DesignKind::name`])
/// is what rows, file names, cache keys and `--designs` say, and what it serializes as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DesignKind {
    /// The generated unit (in every configuration swept).
    Unit,
    /// One of the naive designs of [`crate::sweep::baselines`].
    Baseline(Baseline),
}

impl DesignKind {
    /// Every design, in report order.
    pub const ALL: [DesignKind; 5] = [
        DesignKind::Unit,
        DesignKind::Baseline(Baseline::NaiveDivide),
        DesignKind::Baseline(Baseline::NaiveSquare),
        DesignKind::Baseline(Baseline::Multiplier),
        DesignKind::Baseline(Baseline::PipelinedDivide),
    ];

    /// The name used in rows, files and tables.
    pub fn name(self) -> &'static str {
        match self {
            DesignKind::Unit => "unit",
            DesignKind::Baseline(b) => b.name(),
        }
    }

    /// The design of a name, if it is one.
    pub fn parse(name: &str) -> Option<DesignKind> {
        DesignKind::ALL.into_iter().find(|d| d.name() == name)
    }

    /// The baseline, if it is one.
    pub fn baseline(self) -> Option<Baseline> {
        match self {
            DesignKind::Unit => None,
            DesignKind::Baseline(b) => Some(b),
        }
    }

    /// Whether it computes the lobe (and so has an accuracy): all but the multiplier.
    pub fn computes_lobe(self) -> bool {
        self.baseline().is_none_or(Baseline::computes_lobe)
    }
}

impl std::fmt::Display for DesignKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for DesignKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for DesignKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        DesignKind::parse(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown design {name:?}")))
    }
}

/// The names of the designs of a sweep row ([`DesignKind::ALL`]), in report order.
pub const DESIGNS: [&str; 5] = [
    "unit",
    "naive_divide",
    "naive_square",
    "multiplier",
    "pipelined_divide",
];

/// One line of `sweep.csv` / one element of `rows` in `sweep.json`: its field names are the
/// columns and its doc comments their meanings ([`columns`]).
#[derive(Clone, Debug, Default, Serialize, schemars::JsonSchema, Deserialize, PartialEq)]
pub struct Row {
    /// W: input c is UQ1.W, output has W fraction bits.
    pub bits: u32,
    /// Unit (generated), naive_divide (a), naive_square (b), multiplier (c: lone registered WxW),
    /// pipelined_divide (d).
    pub design: String,
    /// Hx8k, up5k, ecp5 or gates.
    pub target: String,
    /// Target, with +current for the current Yosys and +booth for its booth pass.
    pub flow: String,
    /// Lobe form: integral or printed.
    pub form: String,
    /// The unit's reciprocal method (`None` for the baselines, which divide).
    #[serde(default)]
    /// The unit's reciprocal method: newton, table, digit, multipartite or poly (empty for the baselines, which
    /// divide).
    pub reciprocal: Option<String>,
    /// The output format (`fixed` for every baseline but the pipelined divide, which is also
    /// built in each float format swept).
    #[serde(default)]
    /// Output format: fixed, float, binary16 or binary32 (the baselines are fixed, but
    /// pipelined_divide is also swept in each float format, the divide a float unit is
    /// compared with).
    pub output: Option<String>,
    /// Datapath configuration hash (Datapath::hash).
    pub config_hash: String,
    /// Pipeline latency, clock cycles.
    pub latency_cycles: u32,
    /// Exhaustive (every c code x every integer n) or sampled (hard cases + random).
    pub accuracy_mode: Option<String>,
    /// Inputs compared against exact math.
    pub inputs_checked: Option<u64>,
    /// Inputs not faithful: error above 1 ulp (fixed point), 1 ulp or more (floats).
    pub failures: Option<u64>,
    /// Largest |model - exact| in units of the faithful bound: output ulps 2^-W for fixed point,
    /// one ulp of the exact value's binade for floats.
    pub max_err_ulps: Option<f64>,
    /// RMS error in the same units.
    pub rms_err_ulps: Option<f64>,
    /// Largest absolute error.
    pub max_err_abs: Option<f64>,
    /// RMS absolute error.
    pub rms_err_abs: Option<f64>,
    /// -log2(max_err_abs): fraction bits that are right.
    pub correct_bits: Option<f64>,
    /// Largest relative error at the peak c = 1.
    pub peak_rel_err: Option<f64>,
    /// C of the worst input.
    pub worst_c: Option<f64>,
    /// N of the worst input.
    pub worst_n: Option<f64>,
    /// Coefficient loaded at the worst input.
    pub worst_coef: Option<f64>,
    /// Exponents n in [1, 1000] at which rho_q was computed.
    pub rho_n_count: Option<u64>,
    /// True when those exponents are a sample.
    pub rho_n_sampled: Option<bool>,
    /// Smallest rho_q with the unit's coefficient.
    pub rho_unit_min: Option<f64>,
    /// Largest rho_q with the unit's coefficient (must be <= 1).
    pub rho_unit_max: Option<f64>,
    /// Smallest rho_q with the article's fit coef_fit(n) rounded toward zero.
    pub rho_fit_min: Option<f64>,
    /// Largest rho_q with the article's fit (> 1: the fit gains energy).
    pub rho_fit_max: Option<f64>,
    /// N of rho_fit_max.
    pub rho_fit_max_n: Option<f64>,
    /// Largest rho_q with the exact continuous coef(n) rounded toward zero.
    pub rho_continuous_max: Option<f64>,
    /// LUT4 sites of the design alone: SB_LUT4 on iCE40, LUT4 + 2 x CCU2C on ECP5.
    pub luts: Option<u64>,
    /// LUT4 cells alone (ECP5: without the CCU2C adder cells).
    pub lut4: Option<u64>,
    /// Flip-flops of the design alone.
    pub ffs: Option<u64>,
    /// Carry cells: SB_CARRY (iCE40) or CCU2C (ECP5, 2 bits each).
    pub carries: Option<u64>,
    /// DSP blocks: SB_MAC16 (UP5K) or MULT18X18D (ECP5).
    pub dsps: Option<u64>,
    /// Block RAMs: SB_RAM40_4K (4 kbit) or DP16KD (18 kbit).
    pub brams: Option<u64>,
    /// Block RAM bits (blocks x bits per block).
    pub ram_bits: Option<u64>,
    /// Reciprocal table bits (entries x entry width) of the datapath.
    pub table_rom_bits: Option<u64>,
    /// Gates target: generic logic gates (flip-flops not included).
    pub gates: Option<u64>,
    /// Gates target: NAND2-equivalent area, flip-flops included (weights in docs/sweep.md).
    pub nand2_eq: Option<f64>,
    /// Gates target: gate levels of the longest path between registers or ports.
    pub depth: Option<u32>,
    /// Fits the device: placed and routed inside the registered-I/O wrapper (without place and
    /// route: by resource count).
    pub fits: Option<bool>,
    /// Logic cells used on the device, wrapper included.
    pub logic_cells: Option<u64>,
    /// Post-route Fmax from nextpnr, MHz: the median over the placement seeds.
    pub fmax_mhz: Option<f64>,
    /// The smallest post-route Fmax over the placement seeds, MHz.
    pub fmax_min_mhz: Option<f64>,
    /// The largest post-route Fmax over the placement seeds, MHz.
    pub fmax_max_mhz: Option<f64>,
    /// Each placement seed's Fmax, `seed:MHz` separated by spaces.
    pub fmax_seeds: Option<String>,
    /// 1000 / fmax_mhz (one result per clock).
    pub ns_per_result: Option<f64>,
    /// Latency_cycles x ns_per_result.
    pub latency_ns: Option<f64>,
    /// The critical path nextpnr names: source -> sink (logic steps, delay).
    pub critical_path: Option<String>,
    /// Yosys run time, s.
    pub yosys_s: Option<f64>,
    /// Nextpnr run time, s.
    pub pnr_s: Option<f64>,
    /// Verilator --cc --exe --build -O3 time, s.
    pub verilator_build_s: Option<f64>,
    /// Verilator simulation rate, one vector per clock.
    pub vectors_per_s: Option<f64>,
    /// Bit-accurate Rust model evaluations per second, one core.
    pub model_evals_per_s: Option<f64>,
    /// The synthesis and placement tools that ran, with versions.
    pub tools: Option<String>,
    /// Why the unit's datapath was refused in this configuration on this target (`None`:
    /// built).
    #[serde(default)]
    /// Why the unit's datapath was refused in this configuration on this target (empty: built).
    pub not_built: Option<String>,
    /// What is missing and why.
    pub note: String,
}

impl Row {
    /// Whether the row is of design `design` (the row holds its name).
    pub fn is(&self, design: DesignKind) -> bool {
        self.design == design.name()
    }

    /// The row's columns with their values, in the order the type declares its fields: the one
    /// list the CSV header ([`columns`]) and every CSV line ([`Row::csv_line`]) are made from.
    fn fields(&self) -> Vec<(String, serde_json::Value)> {
        crate::formats::ordered_fields(self)
    }

    /// The CSV header: [`CSV_VERSION_COLUMN`], then the names of [`columns`].
    pub fn csv_header() -> String {
        let names: Vec<String> = Row::default()
            .fields()
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        format!("{CSV_VERSION_COLUMN},{}", names.join(","))
    }

    /// The row as one CSV line (no line end): [`CSV_VERSION`], then its fields in the
    /// header's order (a missing value is an empty field).
    pub fn csv_line(&self) -> String {
        let fields: Vec<String> = self.fields().iter().map(|(_, v)| csv_field(v)).collect();
        format!("{CSV_VERSION},{}", fields.join(","))
    }
}

/// One CSV field: empty for a missing value, quoted when it holds a comma, a quote or a line
/// end.
fn csv_field(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.clone()
            }
        }
        other => other.to_string(),
    }
}

/// The text of `sweep.csv`: [`Row::csv_header`], then one [`Row::csv_line`] per row.
pub fn to_csv(rows: &[Row]) -> String {
    let mut text = Row::csv_header() + "\n";
    for r in rows {
        text += &r.csv_line();
        text += "\n";
    }
    text
}

/// Column name and meaning, in CSV order, from the [`Row`] type itself (its field names and
/// doc comments): the CSV header is these names after [`CSV_VERSION_COLUMN`].
pub fn columns() -> Vec<(String, String)> {
    let schema = crate::formats::object_schema::<Row>();
    Row::default()
        .fields()
        .into_iter()
        .map(|(name, _)| {
            let meaning = schema["properties"][&name]["description"]
                .as_str()
                .unwrap_or_default()
                .replace('\n', " ");
            (name, meaning)
        })
        .collect()
}

/// The first column of `sweep.csv`: the CSV's format version, on every line, so a reader can
/// tell which columns follow.
pub const CSV_VERSION_COLUMN: &str = "format_version";

/// The version of `sweep.csv`: bumped whenever [`Row`] changes (the schema test holds it to
/// `schemas/sweep-csv.v<N>.schema.json`).
pub const CSV_VERSION: u32 = 2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_names_are_those_of_the_rows_and_round_trip() {
        let names: Vec<&str> = DesignKind::ALL.iter().map(|d| d.name()).collect();
        assert_eq!(names, DESIGNS);
        for d in DesignKind::ALL {
            assert_eq!(DesignKind::parse(d.name()), Some(d));
            let text = serde_json::to_string(&d).unwrap();
            assert_eq!(text, format!("\"{}\"", d.name()));
            assert_eq!(serde_json::from_str::<DesignKind>(&text).unwrap(), d);
        }
        assert_eq!(DesignKind::parse("reciprocal"), None);
    }

    #[test]
    fn every_csv_line_has_the_header_s_columns() {
        let header = Row::csv_header();
        let names: Vec<String> = columns().into_iter().map(|(n, _)| n).collect();
        assert_eq!(header, format!("{CSV_VERSION_COLUMN},{}", names.join(",")));
        let row = Row {
            bits: 8,
            design: "unit".into(),
            note: "a, \"quoted\" note".into(),
            fmax_mhz: Some(12.5),
            ..Row::default()
        };
        let line = row.csv_line();
        assert!(
            line.starts_with(&format!("{CSV_VERSION},8,unit,")),
            "{line}"
        );
        assert!(line.ends_with(",\"a, \"\"quoted\"\" note\""), "{line}");
        // Unquoted, the line splits into the header's columns but for the note's comma.
        let unquoted = line.replace("\"a, \"\"quoted\"\" note\"", "note");
        assert_eq!(unquoted.split(',').count(), header.split(',').count());
        assert_eq!(
            to_csv(std::slice::from_ref(&row)),
            format!("{header}\n{line}\n")
        );
    }
}

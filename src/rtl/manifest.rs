//! The manifest (`manifest.json`) of a generated design: its configuration, schedule, formats,
//! stages, nodes, ports and files, as one typed record whose JSON Schema is generated from it.

use super::{CoefMode, Interface, RtlOptions, emit};
use crate::datapath::{Config, Datapath, Format};
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;

/// A fixed-point format as the manifest writes it.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct FormatInfo {
    /// `UQ<int>.<frac>`.
    pub notation: String,
    /// Integer bits.
    pub int_bits: u32,
    /// Fraction bits.
    pub frac_bits: u32,
    /// Total width, bits.
    pub width: u32,
}

impl From<Format> for FormatInfo {
    fn from(f: Format) -> Self {
        FormatInfo {
            notation: f.notation(),
            int_bits: f.int_bits,
            frac_bits: f.frac_bits,
            width: f.width(),
        }
    }
}

/// One field of the AXI4-Stream input word.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct AxisField {
    /// The input it carries.
    pub field: String,
    /// Its width, bits.
    pub width: u32,
    /// Its lowest bit in `s_axis_tdata`.
    pub lsb: u32,
}

/// The design's interface.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "kind")]
pub enum InterfaceInfo {
    /// The bare pipeline: inputs and output as ports, one vector per cycle.
    #[serde(rename = "pipeline")]
    Pipeline,
    /// An AXI4-Stream wrapper around the pipeline.
    #[serde(rename = "axi4-stream")]
    Axis {
        /// The input word's fields.
        s_axis_tdata: Vec<AxisField>,
        /// The input word's width.
        s_axis_tdata_width: u32,
        /// The output word's width.
        m_axis_tdata_width: u32,
    },
}

/// Where the coefficient comes from.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum CoefInfo {
    /// No coefficient multiplier (coef = 1.0).
    None,
    /// An input port.
    Input,
    /// A constant.
    Constant {
        /// Its raw code.
        raw: u64,
        /// Its value.
        value: f64,
    },
}

/// The schedule the design was built with.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ScheduleInfo {
    /// The target whose delays scheduled it.
    pub target: String,
    /// The pipeline choice (`auto`, `min` or a frequency).
    pub pipeline: String,
    /// The stage budget, in `unit`s (none for `min`).
    pub budget: Option<f64>,
    /// The slowest stage's estimated delay, in `unit`s.
    pub estimated_slowest_stage: f64,
    /// The delay unit (`ns` or `gate levels`).
    pub unit: String,
}

/// The reciprocal's seed table.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct TableInfo {
    /// Index bits.
    pub index_bits: u32,
    /// Entries.
    pub entries: usize,
    /// The entries' format.
    pub entry_format: String,
    /// Total bits.
    pub bits: u64,
}

/// One table of a multipartite or polynomial reciprocal.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct ReciprocalTableInfo {
    /// The table's node (and the `<top>_<name>_rom` module).
    pub name: String,
    /// Index bits.
    pub index_bits: u32,
    /// Entries.
    pub entries: usize,
    /// Bits of an entry.
    pub entry_bits: u32,
}

/// One register of a stage.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct RegisterInfo {
    /// The register's name in the RTL and the vectors.
    pub register: String,
    /// The graph node it holds.
    pub node: String,
    /// Its format.
    pub format: FormatInfo,
    /// Whether it only carries a value computed in an earlier stage.
    pub carried: bool,
}

/// One pipeline stage.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct StageInfo {
    /// The stage's index, from 1.
    pub index: u32,
    /// The nodes it computes.
    pub nodes: Vec<String>,
    /// The registers at its end.
    pub registers: Vec<RegisterInfo>,
}

/// One node of the operation graph.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct NodeInfo {
    /// Its name.
    pub name: String,
    /// Its operation kind.
    pub op: String,
    /// Its operands, by name.
    pub inputs: Vec<String>,
    /// Its format.
    pub format: FormatInfo,
    /// The stage that computes it.
    pub stage: u32,
    /// Its estimated arrival within the stage, in the schedule's unit.
    pub arrival: f64,
    /// The model signal it is, if any.
    pub signal: Option<String>,
}

/// Where `gen` wrote the vectors.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct VectorsInfo {
    /// The vectors file.
    pub file: String,
    /// Its `$readmemh` files, one per input and the output.
    pub memh: Vec<String>,
    /// The selection, in words.
    pub selection: String,
    /// Vectors written.
    pub count: usize,
    /// The file's columns, `name:format`.
    pub columns: Vec<String>,
}

/// The verification kit `gen` wrote.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct KitInfo {
    /// The self-checking Verilog testbench.
    pub testbench: String,
    /// The cocotb test.
    pub cocotb_test: String,
    /// The Makefile running both.
    pub makefile: String,
    /// The FuseSoC core file.
    pub fusesoc_core: String,
    /// The core's VLNV (`fusesoc run --target sim <vlnv>`).
    pub vlnv: String,
}

/// The manifest of a generated design.
#[derive(Clone, Debug, PartialEq, Serialize, JsonSchema)]
pub struct Manifest {
    /// Always `schlick-rtl`.
    pub generator: String,
    /// The top module.
    pub top: String,
    /// The pipeline's module.
    pub core: String,
    /// The interface.
    pub interface: InterfaceInfo,
    /// The configuration hash.
    pub config_hash: String,
    /// The design hash (configuration and RTL options).
    pub design_hash: String,
    /// The configuration.
    pub config: Config,
    /// Pipeline latency, cycles.
    pub latency_cycles: u32,
    /// The schedule.
    pub schedule: ScheduleInfo,
    /// Every signal's format, by signal name.
    pub formats: BTreeMap<String, FormatInfo>,
    /// The seed table.
    pub table: TableInfo,
    /// The tables of a multipartite or polynomial reciprocal (absent for the other methods,
    /// whose one table is `table`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub reciprocal_tables: Vec<ReciprocalTableInfo>,
    /// Newton steps.
    pub newton_steps: u32,
    /// The largest exponent e of d.
    pub max_exponent: u32,
    /// The stages, in order.
    pub stages: Vec<StageInfo>,
    /// The graph's nodes.
    pub nodes: Vec<NodeInfo>,
    /// The top module's ports.
    pub ports: Vec<String>,
    /// Where the coefficient comes from.
    pub coef: CoefInfo,
    /// The constant exponent code, if the design has one.
    pub constant_n: Option<u64>,
    /// Whether the coefficient multiplier is in.
    pub normalize: bool,
    /// The RTL files, leaf modules first.
    pub files: Vec<String>,
    /// The vectors (`gen` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vectors: Option<VectorsInfo>,
    /// The verification kit (`gen` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kit: Option<KitInfo>,
    /// The design's language when it is not Verilog (`vhdl`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hdl: Option<String>,
    /// Ports whose Verilog name is reserved in this language: Verilog name → this design's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ports_renamed: Option<BTreeMap<String, String>>,
}

impl crate::formats::PublicFormat for Manifest {
    const NAME: &'static str = "manifest";
    const VERSION: u32 = 2;
}

impl Manifest {
    /// The manifest as `manifest.json` holds it (versioned, pretty, final newline).
    pub fn text(&self) -> String {
        serde_json::to_string_pretty(&crate::formats::versioned(self)).expect("manifest serializes")
            + "\n"
    }
}

/// The manifest of a design.
pub(super) fn build(
    dp: &Datapath,
    options: &RtlOptions,
    files: &[(String, String)],
    ports: &[String],
) -> Manifest {
    let graph = &dp.graph;
    let levels = emit::register_levels(graph);
    let stages = (1..=graph.latency())
        .map(|s| StageInfo {
            index: s,
            nodes: graph
                .nodes
                .iter()
                .enumerate()
                .filter(|&(id, n)| graph.schedule.stage[id] == s && !n.op.operands().is_empty())
                .map(|(_, n)| n.name.clone())
                .collect(),
            registers: graph
                .nodes
                .iter()
                .enumerate()
                .filter(|&(id, _)| levels[id].contains(&s))
                .map(|(id, n)| RegisterInfo {
                    register: emit::register_name(graph, id, s),
                    node: n.name.clone(),
                    format: n.format.into(),
                    carried: levels[id].start != s,
                })
                .collect(),
        })
        .collect();
    let nodes = graph
        .nodes
        .iter()
        .enumerate()
        .map(|(id, n)| NodeInfo {
            name: n.name.clone(),
            op: n.op.kind().into(),
            inputs: n
                .op
                .operands()
                .iter()
                .map(|&o| graph.nodes[o].name.clone())
                .collect(),
            format: n.format.into(),
            stage: graph.schedule.stage[id],
            arrival: graph.schedule.arrival_ps[id] as f64 / 1000.0,
            signal: n.signal.map(|s| s.name()),
        })
        .collect();
    let coef = match (options.normalize, options.coef) {
        (false, _) => CoefInfo::None,
        (true, CoefMode::Input) => CoefInfo::Input,
        (true, CoefMode::Constant(raw)) => CoefInfo::Constant {
            raw,
            value: dp.coef.value(raw as u128),
        },
    };
    let interface = match options.interface {
        Interface::Pipeline => InterfaceInfo::Pipeline,
        Interface::Axis => InterfaceInfo::Axis {
            s_axis_tdata: super::axis_fields(dp, options)
                .iter()
                .map(|&(field, width, lsb)| AxisField {
                    field: field.into(),
                    width,
                    lsb,
                })
                .collect(),
            s_axis_tdata_width: super::axis_width(dp, options).0,
            m_axis_tdata_width: super::axis_width(dp, options).1,
        },
    };
    let formats = [
        ("c", dp.c),
        ("n", dp.n),
        ("coef", dp.coef),
        ("s", dp.s),
        ("u", dp.u),
        ("a", dp.a),
        ("b", dp.b),
        ("d", dp.d),
        ("e", Format::new(dp.e_bits, 0)),
        ("m", dp.m),
        ("y0", dp.y0),
        ("q", dp.q),
        ("y", dp.y),
        ("r", dp.r),
        ("f", dp.f),
        ("out", dp.out),
    ]
    .into_iter()
    .map(|(name, f)| (name.to_string(), f.into()))
    .collect();
    Manifest {
        generator: "schlick-rtl".into(),
        top: options.top.clone(),
        core: options.core(),
        interface,
        config_hash: dp.hash.clone(),
        design_hash: options.design_hash(dp),
        config: dp.config.clone(),
        latency_cycles: graph.latency(),
        schedule: ScheduleInfo {
            target: dp.config.target.name().into(),
            pipeline: dp.config.pipeline.describe(),
            budget: graph.schedule.budget(),
            estimated_slowest_stage: graph.schedule.critical(),
            unit: super::delay_unit(dp.config.target).into(),
        },
        formats,
        table: TableInfo {
            index_bits: dp.table_bits,
            entries: dp.table.len(),
            entry_format: dp.y0.notation(),
            bits: dp.table.len() as u64 * dp.y0.width() as u64,
        },
        reciprocal_tables: dp
            .approx
            .iter()
            .flat_map(|approx| approx.tables())
            .map(
                |(name, index_bits, entries, entry_bits)| ReciprocalTableInfo {
                    name,
                    index_bits,
                    entries,
                    entry_bits,
                },
            )
            .collect(),
        newton_steps: dp.newton_steps,
        max_exponent: dp.max_exponent,
        stages,
        nodes,
        ports: ports.to_vec(),
        coef,
        constant_n: options.constant_n,
        normalize: options.normalize,
        files: files.iter().map(|(n, _)| n.clone()).collect(),
        vectors: None,
        kit: None,
        hdl: None,
        ports_renamed: None,
    }
}

/// The files an earlier `gen` wrote into `dir`, as its `manifest.json` lists them (the RTL,
/// the vectors, the kit, cocotb's makefile and the manifest itself), relative to `dir`: what
/// a new `gen` into the same directory may replace or remove. Empty when there is no
/// readable schlick-rtl manifest; only plain names inside `dir` are listed, so a user's
/// own files, and anything outside, are never touched.
pub fn owned_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        return Vec::new();
    };
    let Ok(old) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    if old["generator"] != "schlick-rtl" {
        return Vec::new();
    }
    let mut names: Vec<&str> = vec!["manifest.json"];
    let strings = |v: &serde_json::Value| -> Vec<String> {
        match v {
            serde_json::Value::String(s) => vec![s.clone()],
            serde_json::Value::Array(a) => a
                .iter()
                .filter_map(|x| x.as_str().map(str::to_string))
                .collect(),
            _ => Vec::new(),
        }
    };
    let mut listed = strings(&old["files"]);
    listed.extend(strings(&old["vectors"]["file"]));
    listed.extend(strings(&old["vectors"]["memh"]));
    for key in ["testbench", "cocotb_test", "makefile", "fusesoc_core"] {
        listed.extend(strings(&old["kit"][key]));
    }
    if old["kit"].is_object() {
        names.push("cocotb.mk");
    }
    let mut out: Vec<std::path::PathBuf> = names.into_iter().map(Into::into).collect();
    for name in listed {
        let path = std::path::PathBuf::from(&name);
        // One plain file name: no directory part, no `..`, not absolute.
        let plain = path.components().count() == 1
            && matches!(
                path.components().next(),
                Some(std::path::Component::Normal(_))
            );
        if plain && !out.contains(&path) {
            out.push(path);
        }
    }
    out
}

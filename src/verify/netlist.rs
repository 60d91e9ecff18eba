//! Post-synthesis co-simulation (`cosim --netlist`): the unit as Yosys maps it for a target —
//! the unit module of the very script `synth` measures, with the device's DSP blocks, block
//! RAMs, carries and flip-flops, and whatever registers Yosys has absorbed into them — is
//! written out as a Verilog netlist and simulated with the simulation models Yosys ships for
//! the family's cells (`cells_sim.v`), against the model, by the kit's testbench.
//!
//! A proof of the netlist needs a model of every cell in it: a cell Yosys ships only as a
//! black box (ECP5's MULT18X18D, Gowin's MULT18X18 and block RAMs, Nexus' block RAMs) makes
//! the run impossible, and it is refused naming the cells and where Yosys keeps them.

use crate::eda::report::stat_cells;
use crate::eda::run::Design;
use crate::eda::synth::{Flow, run_synthesis};
use crate::eda::target::Target;
use crate::eda::tools::tool_version;
use crate::error::InputError;
use serde::Serialize;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The netlist's file name in its folder.
pub const NETLIST_FILE: &str = "netlist.v";
/// The models' file name in its folder (the family's defines, then the model files).
pub const MODELS_FILE: &str = "models.v";

/// A netlist ready to simulate.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Netlist {
    /// The target it was mapped for.
    pub target: Target,
    /// The Yosys that mapped it (its version line).
    pub yosys: String,
    /// The unit module's cells, as Yosys' `stat` counts them.
    pub cells: Vec<CellCount>,
    /// The model files it is simulated with, relative to the Yosys data folder.
    pub models: Vec<String>,
    /// The files to simulate: the netlist and the models.
    #[serde(skip)]
    pub sources: Vec<PathBuf>,
}

/// One cell type and how many the netlist holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct CellCount {
    /// The cell type (`SB_MAC16`).
    pub cell: String,
    /// How many.
    pub count: u64,
}

impl Netlist {
    /// `23 SB_MAC16, 14 SB_RAM40_4K, …`, the largest counts first.
    pub fn describe_cells(&self) -> String {
        let mut cells: Vec<&CellCount> = self.cells.iter().collect();
        cells.sort_by(|a, b| b.count.cmp(&a.count).then(a.cell.cmp(&b.cell)));
        cells
            .iter()
            .map(|c| format!("{} {}", c.count, c.cell))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Why a netlist could not be made.
#[derive(Debug)]
pub enum NetlistError {
    /// The target cannot be simulated after synthesis (its cells lack models): a usage error.
    Input(InputError),
    /// Yosys failed, timed out, or a file could not be written or read.
    Tool(String),
}

impl From<std::io::Error> for NetlistError {
    fn from(e: std::io::Error) -> Self {
        NetlistError::Tool(e.to_string())
    }
}

/// Maps `design` for `flow` exactly as `synth` does, writes the unit module's netlist and the
/// family's models into `dir`, and checks that every cell of the netlist has a model.
pub fn synthesize(
    design: &Design,
    dir: &Path,
    flow: Flow,
    limit: Duration,
) -> Result<Netlist, NetlistError> {
    let target = flow.target;
    let record = target.record();
    let tail = format!(
        "tee -q -o stat.txt stat; select {}; write_verilog -noattr -selected {NETLIST_FILE}",
        design.top
    );
    run_synthesis(design, dir, flow, &tail, limit).map_err(NetlistError::Tool)?;
    let stat = std::fs::read_to_string(dir.join("stat.txt"))?;
    let cells = stat_cells(&stat, &design.top)
        .ok_or_else(|| NetlistError::Tool("no stat output from yosys".into()))?;
    let datdir = flow.yosys.datdir().map_err(NetlistError::Tool)?;
    let mut models_text = String::new();
    for define in record.sim_models.defines {
        models_text += &format!("`define {define}\n");
    }
    let mut defined = BTreeSet::new();
    for file in record.sim_models.files {
        let text = with_includes(&datdir.join(file)).map_err(NetlistError::Tool)?;
        defined.extend(module_names(&text));
        models_text += &format!("// {file}, as Yosys ships it\n{text}\n");
    }
    // Yosys' own cells (`$_DFF_P_`, `$scopeinfo`) are written as plain Verilog.
    let missing: Vec<&str> = cells
        .iter()
        .map(|(cell, _)| cell.as_str())
        .filter(|cell| !cell.starts_with('$') && !defined.contains(*cell))
        .collect();
    if !missing.is_empty() {
        let family_dir = record
            .sim_models
            .files
            .first()
            .and_then(|f| Path::new(f).parent())
            .map(|d| datdir.join(d));
        let where_each: Vec<String> = missing
            .iter()
            .map(
                |cell| match family_dir.as_deref().and_then(|d| defined_in(d, cell)) {
                    Some(file) => format!("{cell} (a black box in {file})"),
                    None => format!("{cell} (no model)"),
                },
            )
            .collect();
        return Err(NetlistError::Input(InputError::new(
            "--netlist",
            target.name(),
            format!(
                "a target whose cells Yosys ships models of; this netlist holds {}",
                where_each.join(", ")
            ),
        )));
    }
    std::fs::write(dir.join(MODELS_FILE), models_text)?;
    Ok(Netlist {
        target,
        yosys: tool_version(flow.yosys.program()),
        cells: cells
            .into_iter()
            .map(|(cell, count)| CellCount { cell, count })
            .collect(),
        models: record
            .sim_models
            .files
            .iter()
            .map(|f| f.to_string())
            .collect(),
        sources: vec![dir.join(NETLIST_FILE), dir.join(MODELS_FILE)],
    })
}

/// A model file's text with each `` `include "F" `` replaced by F's text (from the same
/// folder), so that the models are one self-contained file (Nexus' `cells_sim.v` includes
/// `parse_init.vh` inside its block-RAM and LUT-RAM modules).
fn with_includes(path: &Path) -> Result<String, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let included = line
            .trim_start()
            .strip_prefix("`include")
            .and_then(|rest| rest.trim().strip_prefix('"'))
            .and_then(|rest| rest.split('"').next());
        match included {
            Some(name) => {
                let dir = path.parent().unwrap_or(Path::new("."));
                out += &with_includes(&dir.join(name))?;
            }
            None => out += line,
        }
        out.push('\n');
    }
    Ok(out)
}

/// The names of the modules a Verilog text defines.
fn module_names(text: &str) -> BTreeSet<String> {
    text.lines()
        .filter_map(|l| l.trim_start().strip_prefix("module"))
        .filter(|rest| rest.starts_with([' ', '\t']))
        .filter_map(|rest| {
            let name: String = rest
                .trim_start()
                .trim_start_matches('\\')
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == '$')
                .collect();
            (!name.is_empty()).then_some(name)
        })
        .collect()
}

/// Which Verilog file of `dir` defines module `cell` (a family's black boxes), as
/// `family/file.v`.
fn defined_in(dir: &Path, cell: &str) -> Option<String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "v"))
        .collect();
    files.sort();
    let family = dir.file_name()?.to_string_lossy().to_string();
    files.into_iter().find_map(|f| {
        let text = std::fs::read_to_string(&f).ok()?;
        let name = f.file_name()?.to_string_lossy().to_string();
        module_names(&text)
            .contains(cell)
            .then(|| format!("{family}/{name}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_names_are_read_from_declarations_only() {
        let text = "module A(input x);\nendmodule\n  module B #(parameter P = 1) (input y);\n\
                    // module C is a comment\nmodule\tD;\nmodulex E;\nmodule \\$F (x);\n";
        let names: Vec<String> = module_names(text).into_iter().collect();
        assert_eq!(names, ["$F", "A", "B", "D"]);
    }
}

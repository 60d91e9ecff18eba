//! The five-pin registered-I/O wrapper every FPGA design is placed in (see [`crate::eda::synth`]
//! for why), and the ports of a design read back by Yosys that it is built from.

use crate::eda::interrupt;
use crate::eda::run::{Design, error_line, join_paths};
use crate::eda::tools::tool_command;
use askama::Template;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Duration;

/// One port of a module.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct Port {
    /// Port name.
    pub name: String,
    /// True for inputs.
    pub input: bool,
    /// Width in bits.
    pub width: u32,
}

/// What a port is for, as far as the wrapper and the simulation harness care.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PortRole {
    /// The clock.
    Clock,
    /// A synchronous active-high reset.
    Reset,
    /// Any other input.
    Data,
    /// An output.
    Output,
}

/// Classifies a port by name and direction.
pub fn role(port: &Port) -> PortRole {
    let name = port.name.to_ascii_lowercase();
    if !port.input {
        PortRole::Output
    } else if port.width == 1 && (name == "clk" || name == "clock") {
        PortRole::Clock
    } else if port.width == 1 && (name == "rst" || name == "reset" || name == "srst") {
        PortRole::Reset
    } else {
        PortRole::Data
    }
}

/// The ports of `design`'s top module, read back by Yosys (so any Verilog style works).
pub fn ports(design: &Design, dir: &Path) -> Result<Vec<Port>, String> {
    let sources = design.write_to(dir).map_err(|e| e.to_string())?;
    let script = format!(
        "read_verilog -sv {}; hierarchy -top {}; proc; write_json ports.json",
        join_paths(&sources),
        design.top
    );
    let mut cmd = tool_command("yosys");
    cmd.args(["-q", "-p", &script]);
    let run = interrupt::run_logged(cmd, dir, &dir.join("ports.log"), Duration::from_secs(600))?;
    if !run.ok {
        return Err(format!(
            "yosys could not read the design: {}",
            error_line(&run.log)
        ));
    }
    let text = std::fs::read_to_string(dir.join("ports.json")).map_err(|e| e.to_string())?;
    parse_ports(&text, &design.top)
}

/// Parses the ports of module `top` from a Yosys JSON netlist (in declaration order).
pub fn parse_ports(json: &str, top: &str) -> Result<Vec<Port>, String> {
    let value: serde_json::Value = serde_json::from_str(json).map_err(|e| e.to_string())?;
    let module = value["modules"]
        .get(top)
        .ok_or_else(|| format!("module {top} not in the netlist"))?;
    let ports = module["ports"]
        .as_object()
        .ok_or_else(|| format!("module {top} has no ports"))?;
    Ok(ports
        .iter()
        .map(|(name, p)| Port {
            name: name.clone(),
            input: p["direction"] == "input",
            width: p["bits"].as_array().map_or(1, |b| b.len() as u32),
        })
        .collect())
}

/// Name of the wrapper module.
pub const WRAPPER_TOP: &str = "sweep_wrap";

/// The registered-I/O wrapper of [`WRAPPER_TOP`] around a module with `ports` (see the module
/// documentation). Errors when the design has no clock.
pub fn wrapper(top: &str, ports: &[Port]) -> Result<String, String> {
    if !ports.iter().any(|p| role(p) == PortRole::Clock) {
        return Err(format!("{top} has no input named clk"));
    }
    let in_bits: u32 = ports
        .iter()
        .filter(|p| role(p) == PortRole::Data)
        .map(|p| p.width)
        .sum::<u32>()
        .max(1);
    let out_bits: u32 = ports
        .iter()
        .filter(|p| role(p) == PortRole::Output)
        .map(|p| p.width)
        .sum::<u32>()
        .max(1);
    let (mut in_at, mut out_at) = (0u32, 0u32);
    let conns: Vec<(String, String)> = ports
        .iter()
        .map(|p| {
            let expr = match role(p) {
                PortRole::Clock => "clk".to_string(),
                PortRole::Reset => "rst_q".to_string(),
                PortRole::Data => {
                    let e = format!("in_q[{}:{}]", in_at + p.width - 1, in_at);
                    in_at += p.width;
                    e
                }
                PortRole::Output => {
                    let e = format!("out_w[{}:{}]", out_at + p.width - 1, out_at);
                    out_at += p.width;
                    e
                }
            };
            (p.name.clone(), expr)
        })
        .collect();
    Ok(WrapperTemplate {
        top,
        module: WRAPPER_TOP,
        in_msb: in_bits - 1,
        out_msb: out_bits - 1,
        conns: &conns,
    }
    .render()
    .expect("wrapper renders")
        + "\n")
}

/// `rtl_templates/sweep_wrapper.v`: the wrapper of [`wrapper`].
#[derive(Template)]
#[template(path = "sweep_wrapper.v", escape = "none")]
struct WrapperTemplate<'a> {
    top: &'a str,
    module: &'a str,
    in_msb: u32,
    out_msb: u32,
    /// (unit port, wrapper signal) in port order.
    conns: &'a [(String, String)],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapper_registers_every_port() {
        let ports = vec![
            Port {
                name: "clk".into(),
                input: true,
                width: 1,
            },
            Port {
                name: "rst".into(),
                input: true,
                width: 1,
            },
            Port {
                name: "a".into(),
                input: true,
                width: 8,
            },
            Port {
                name: "p".into(),
                input: false,
                width: 16,
            },
        ];
        let v = wrapper("mul", &ports).unwrap();
        assert!(v.contains(".a(in_q[7:0])"));
        assert!(v.contains(".p(out_w[15:0])"));
        assert!(v.contains(".rst(rst_q)"));
        assert!(wrapper("x", &ports[2..]).is_err());
    }
}

//! Verilator build time and simulation throughput of a design, with a generic C++ harness.

use crate::eda::interrupt::InGroup;
use crate::eda::run::{Design, error_line, file_names, timed_out};
use crate::eda::simulator::{Verilator, VerilatorMode, Warnings};
use crate::eda::wrapper::{Port, PortRole, role};
use askama::Template;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Duration;

/// Verilator build time and simulation speed of one design.
#[derive(Clone, Debug, PartialEq, Serialize, schemars::JsonSchema, Deserialize)]
pub struct SimReport {
    /// Seconds `verilator --cc --exe --build -O3` took.
    pub build_seconds: f64,
    /// Clock cycles simulated (one vector each).
    pub cycles: u64,
    /// Simulated vectors (clock cycles) per second.
    pub vectors_per_second: f64,
}

/// Builds `design` with Verilator and a generic C++ harness that applies one pseudo-random
/// vector per clock (1-bit inputs held at 1, reset at 0 after one cycle) and measures the
/// simulation rate over `cycles` clocks.
pub fn verilator_bench(
    design: &Design,
    ports: &[Port],
    dir: &Path,
    cycles: u64,
    limit: Duration,
) -> Result<SimReport, String> {
    let sources = design.write_to(dir).map_err(|e| e.to_string())?;
    // The model is run from `dir`: an absolute path keeps it found.
    let dir = &dir.canonicalize().map_err(|e| e.to_string())?;
    std::fs::write(dir.join("bench.cpp"), harness(&design.top, ports))
        .map_err(|e| e.to_string())?;
    let obj = dir.join("obj_bench");
    let _ = std::fs::remove_dir_all(&obj);
    let mut build = Verilator::new(
        VerilatorMode::Model,
        Warnings::Relaxed,
        &design.top,
        "bench",
    );
    build.opt = Some("-O3".into());
    build.mdir = Some("obj_bench".into());
    build.files = file_names(&sources);
    build.files.push("bench.cpp".into());
    let run = build.build_logged(dir, &dir.join("verilator.log"), limit)?;
    if run.timed_out {
        return Err(timed_out("verilator", limit));
    }
    if !run.ok {
        return Err(format!("verilator build failed: {}", error_line(&run.log)));
    }
    let build_seconds = run.seconds;
    let out = build
        .run(dir)
        .arg(cycles.to_string())
        .output_in_group()
        .map_err(|e| format!("cannot run the Verilator model: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let mut words = text.split_whitespace();
    let simulated: u64 = words
        .next()
        .and_then(|w| w.parse().ok())
        .ok_or("no harness output")?;
    let seconds: f64 = words
        .next()
        .and_then(|w| w.parse().ok())
        .ok_or("no harness time")?;
    let _ = std::fs::remove_dir_all(&obj);
    Ok(SimReport {
        build_seconds,
        cycles: simulated,
        vectors_per_second: simulated as f64 / seconds.max(1e-9),
    })
}

/// How the harness drives one input (or one 32-bit word of a wide one).
enum Drive {
    /// A 1-bit input held at 1 (an enable, a valid).
    One(String),
    /// Up to 64 bits: pseudo-random under a mask.
    Scalar(String, u64),
    /// One 32-bit word (name, word index, mask) of a wider input: pseudo-random.
    Word(String, u32, u32),
}

/// `testbenches/sweep_bench.cpp`: the harness of [`verilator_bench`].
#[derive(Template)]
#[template(path = "sweep_bench.cpp", escape = "none")]
struct HarnessTemplate<'a> {
    top: &'a str,
    clock: &'a str,
    /// The reset, or empty.
    reset: &'a str,
    drives: &'a [Drive],
    /// Outputs folded into the checksum: (name, wider than 64 bits: its first word).
    folds: &'a [(String, bool)],
}

/// The C++ harness of [`verilator_bench`].
fn harness(top: &str, ports: &[Port]) -> String {
    let mut drives = Vec::new();
    let mut folds = Vec::new();
    let mut reset = String::new();
    let mut clock = "clk".to_string();
    for p in ports {
        let name = &p.name;
        match role(p) {
            PortRole::Clock => clock = name.clone(),
            PortRole::Reset => reset = name.clone(),
            PortRole::Data if p.width == 1 => drives.push(Drive::One(name.clone())),
            PortRole::Data if p.width <= 64 => {
                let mask = if p.width == 64 {
                    u64::MAX
                } else {
                    (1u64 << p.width) - 1
                };
                drives.push(Drive::Scalar(name.clone(), mask));
            }
            PortRole::Data => {
                let words = p.width.div_ceil(32);
                let top_bits = p.width - 32 * (words - 1);
                let top_mask = if top_bits == 32 {
                    u32::MAX
                } else {
                    (1u32 << top_bits) - 1
                };
                for w in 0..words {
                    let mask = if w == words - 1 { top_mask } else { u32::MAX };
                    drives.push(Drive::Word(name.clone(), w, mask));
                }
            }
            PortRole::Output => folds.push((name.clone(), p.width > 64)),
        }
    }
    HarnessTemplate {
        top,
        clock: &clock,
        reset: &reset,
        drives: &drives,
        folds: &folds,
    }
    .render()
    .expect("harness renders")
        + "\n"
}

//! What the farm tests share: the binary, a tool probe, the small sweep they run, and its rows
//! without the seconds that differ between runs.

#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The `schlick-rtl` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
}

/// Whether `tool --version` runs and succeeds.
pub fn have(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A sweep small enough for a test: W = 6, the unit and the multiplier, placed on the HX8K and
/// counted in gates.
pub const SWEEP: [&str; 10] = [
    "--bits",
    "6",
    "--designs",
    "unit,multiplier",
    "--target",
    "hx8k,gates",
    "--synth",
    "--sim-cycles",
    "5000",
    "--tool-limit=600",
];

/// The rows of `sweep.json` without what is measured in seconds (it differs between runs).
pub fn rows(out: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(out.join("sweep.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let mut r = r.clone();
            for k in [
                "yosys_s",
                "pnr_s",
                "verilator_build_s",
                "vectors_per_s",
                "model_evals_per_s",
                "from_cache",
            ] {
                r[k] = serde_json::Value::Null;
            }
            r
        })
        .collect()
}

/// Runs the small sweep [`SWEEP`] into `out` with `extra` arguments (`--plan FILE`,
/// `--collect`, `--jobs=2`, …).
pub fn small_sweep<S: AsRef<std::ffi::OsStr>>(
    out: &Path,
    extra: impl IntoIterator<Item = S>,
) -> std::process::Output {
    bin()
        .arg("sweep")
        .args(SWEEP)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

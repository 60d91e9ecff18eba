//! What every tool run shares: the design handed to it (its top and files) and the messages a
//! run ends with (its error line, a timeout).

use std::path::{Path, PathBuf};
use std::time::Duration;

/// A Verilog design: its top module and its files (name, text). Non-Verilog files (for
/// example `$readmemh` tables) are written beside the sources.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Design {
    /// Name of the top module.
    pub top: String,
    /// Files as (file name, contents).
    pub files: Vec<(String, String)>,
}

impl Design {
    /// A hex SHA-256 prefix of the top name and every file: the design's identity in caches.
    pub fn digest(&self) -> String {
        use sha2::{Digest, Sha256};
        let mut h = Sha256::new();
        h.update(self.top.as_bytes());
        for (name, text) in &self.files {
            h.update([0u8]);
            h.update(name.as_bytes());
            h.update([0u8]);
            h.update(text.as_bytes());
        }
        crate::datapath::short_hex(&h.finalize())
    }

    /// Writes every file into `dir` and returns the paths of the Verilog sources.
    pub fn write_to(&self, dir: &Path) -> std::io::Result<Vec<PathBuf>> {
        std::fs::create_dir_all(dir)?;
        let mut sources = Vec::new();
        for (name, text) in &self.files {
            let path = dir.join(name);
            std::fs::write(&path, text)?;
            if name.ends_with(".v") || name.ends_with(".sv") {
                sources.push(path);
            }
        }
        Ok(sources)
    }
}

/// How a tool run ended.
/// The marker of a tool run stopped at its time limit (such results are kept in the cache:
/// rerunning with the same limit would only time out again).
pub const TIMED_OUT: &str = "did not finish within";

/// The note of a tool run stopped at its time limit.
pub fn timed_out(tool: &str, limit: Duration) -> String {
    format!("{tool} {TIMED_OUT} {} s (--tool-limit)", limit.as_secs())
}

/// The last line of a log that starts with `ERROR` (or its last non-empty line).
pub fn error_line(log: &str) -> String {
    log.lines()
        .rev()
        .find(|l| l.trim_start().starts_with("ERROR"))
        .or_else(|| log.lines().rev().find(|l| !l.trim().is_empty()))
        .unwrap_or("no output")
        .trim()
        .to_string()
}

/// The file names of paths (the tools run in the files' folder).
pub fn file_names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| {
            p.file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

/// The file names of paths, space-separated, for a Yosys script.
pub fn join_paths(paths: &[PathBuf]) -> String {
    file_names(paths).join(" ")
}

//! What the integration tests share: the binary, the datapath of a width and form, the rule
//! for a missing tool (the test is skipped with a message), the small sweep the farm tests
//! run, and its rows without the seconds that differ between runs.

#![allow(dead_code)]

use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::math::reference::Form;
use std::path::Path;
use std::process::Command;

/// The `schlick-rtl` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
}

/// The datapath of width `bits` and `form` with the default configuration.
pub fn dp(bits: u32, form: Form) -> Datapath {
    Datapath::new(&Config::new(bits, form).unwrap()).unwrap()
}

/// Whether `tool` is installed: on the PATH or in `build/venv/bin`, as the crate looks its
/// tools up ([`schlick_rtl::eda::tools::find_tool`]).
pub fn have(tool: &str) -> bool {
    schlick_rtl::eda::tools::find_tool(tool).is_some()
}

/// The rule for a missing tool: when one of `tools` is not installed, says so on stderr with
/// what is skipped and returns true (the test then returns; `make test` installs the tools).
pub fn skip_without(tools: &[&str], what: &str) -> bool {
    match tools.iter().find(|t| !have(t)) {
        Some(tool) => {
            eprintln!("{tool} not installed: {what} skipped (run `make tools`)");
            true
        }
        None => false,
    }
}

/// A sweep small enough for a test: W = 6, the unit and the multiplier, placed on the HX8K
/// (one placement seed) and counted in gates.
pub const SWEEP: [&str; 12] = [
    "--bits",
    "6",
    "--pnr-seeds",
    "1",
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

/// The rows ([`rows`]) of the small sweep [`SWEEP`] run plainly (`--jobs=2`), computed once per
/// test run and shared by the tests that compare a job engine's rows with it (GNU Parallel,
/// Slurm).
pub fn plain_small_sweep_rows() -> &'static [serde_json::Value] {
    static ROWS: std::sync::OnceLock<Vec<serde_json::Value>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        let out = small_sweep(&plain, ["--jobs=2"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        rows(&plain)
    })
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

/// Processes (pid, name) whose working directory lies under `dir` (a zombie has none: an
/// ended process is not listed).
pub fn processes_under(dir: &Path) -> Vec<(u32, String)> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        if let Ok(cwd) = std::fs::read_link(entry.path().join("cwd"))
            && cwd.starts_with(dir)
        {
            let cmd = std::fs::read_to_string(entry.path().join("comm")).unwrap_or_default();
            found.push((pid, cmd.trim().to_string()));
        }
    }
    found
}

/// Every entry under `dir` (at any depth) whose name starts with `.`: the staged files and
/// temporary build folders a run makes and must remove.
pub fn hidden_under(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut found = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = e.path();
            if e.file_name().to_string_lossy().starts_with('.') {
                found.push(path.clone());
            }
            if path.is_dir() {
                todo.push(path);
            }
        }
    }
    found
}

/// Polls `ready` every `poll_ms` until it holds; panics with `what` after `limit_s` seconds.
pub fn wait_until(what: &str, limit_s: u64, poll_ms: u64, mut ready: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !ready() {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(limit_s),
            "{what}"
        );
        std::thread::sleep(std::time::Duration::from_millis(poll_ms));
    }
}

/// Sends `signal` to `child` (started with its stderr piped) and waits for it; returns its
/// exit code and stderr.
pub fn signal_and_wait(child: std::process::Child, signal: i32) -> (Option<i32>, String) {
    // SAFETY: sends a signal to a child process this test started.
    unsafe {
        libc::kill(child.id() as libc::pid_t, signal);
    }
    let output = child.wait_with_output().unwrap();
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

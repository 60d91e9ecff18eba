//! Sweeps on Slurm: a single-node cluster on this machine (`scripts/slurm-local.sh`, which
//! installs Debian's `slurm-wlm` and `munge` if missing and runs the daemons as root) runs a
//! plan (`sweep --plan`) as an `sbatch --array`, one plan line a task; `--collect` then finds
//! every result and the rows equal a plain sweep's. Skipped, with the script's reason, where
//! the cluster cannot start (not root, no apt, no Yosys, daemons that do not come up).
//! Every wait is bounded: the script's own timeouts, and `timeout` around each call.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Instant;

use crate::common;
use common::{plain_small_sweep_rows, rows, small_sweep};

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/slurm-local.sh")
}

/// `scripts/slurm-local.sh ARGS`, killed after `limit_s` seconds whatever it waits for.
fn slurm_local(limit_s: u32, args: &[&str]) -> Output {
    Command::new("timeout")
        .args(["--kill-after=10", &limit_s.to_string(), "bash"])
        .arg(script())
        .args(args)
        .output()
        .expect("run timeout/bash")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Stops the cluster when the test ends, passed or failed, unless it was running before.
struct Cluster {
    started_here: bool,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.started_here {
            let out = slurm_local(60, &["stop"]);
            eprintln!("{}", text(&out).trim_end());
        }
    }
}

#[test]
fn a_plan_as_a_slurm_job_array_gives_the_plain_sweeps_rows() {
    if common::skip_without(&["yosys"], "Slurm test") {
        return;
    }
    let t0 = Instant::now();
    let was_running = slurm_local(30, &["status"]).status.success();
    // Installing the packages (first time only) and bringing the node up; the script bounds
    // each step itself (apt-get 300 s + 900 s, the node 90 s), this is the outer bound.
    let start = slurm_local(1500, &["start"]);
    if !start.status.success() {
        let why = text(&start);
        let reason = why
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("no message")
            .trim()
            .to_string();
        eprintln!(
            "Slurm could not start here: {reason} (exit {:?})",
            start.status.code()
        );
        // Daemons it may have left up before failing.
        if !was_running {
            let _ = slurm_local(60, &["stop"]);
        }
        return;
    }
    let _cluster = Cluster {
        started_here: !was_running,
    };
    eprintln!("{}", text(&start).trim_end());

    let dir = tempfile::tempdir().unwrap();
    let farm = dir.path().join("farm");

    let plan = dir.path().join("plan.txt");
    let out = small_sweep(&farm, [std::ffi::OsStr::new("--plan"), plan.as_os_str()]);
    assert!(out.status.success(), "{}", text(&out));
    let lines = std::fs::read_to_string(&plan).unwrap();
    // 1 accuracy + 2 designs × (2 targets + 1 Verilator run).
    assert_eq!(lines.lines().count(), 7, "{lines}");
    assert!(lines.lines().all(|l| l.contains(" sweep-job ")));

    let collect = || small_sweep(&farm, ["--collect"]);
    let before = collect();
    let before = String::from_utf8_lossy(&before.stdout).into_owned();
    assert!(before.contains(", 7 jobs missing"), "{before}");

    // One array task a plan line; the script waits (at most 900 s) and fails unless every
    // task ended COMPLETED.
    let sub = slurm_local(960, &["submit", plan.to_str().unwrap()]);
    let said = text(&sub);
    assert!(sub.status.success(), "sbatch --array: {said}");
    assert!(said.contains("7 tasks completed"), "{said}");
    eprintln!("{}", said.trim_end());

    let after = collect();
    assert!(after.status.success(), "{}", text(&after));
    let after = String::from_utf8_lossy(&after.stdout).into_owned();
    assert!(after.contains(", 0 jobs missing"), "{after}");
    assert!(
        !after.lines().any(|l| l.starts_with("missing: ")),
        "{after}"
    );
    let (a, b) = (plain_small_sweep_rows(), rows(&farm));
    assert_eq!(a.len(), 4);
    assert_eq!(a, &b[..], "the same accuracy, cell counts and Fmax");
    let fmax = a.iter().filter(|r| r["fmax_mhz"].is_number()).count();
    assert!(fmax >= 1, "placed designs have an Fmax: {a:?}");
    eprintln!(
        "Slurm test: {:.0} s (cluster start included)",
        t0.elapsed().as_secs_f64()
    );
}

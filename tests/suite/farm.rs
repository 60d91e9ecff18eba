//! Sweeps on a job engine: a plan run through GNU Parallel gives the same rows as a plain
//! sweep; a job killed mid-run leaves no cache entry and its rerun completes; a second plan
//! lists nothing; `--collect` lists what is missing. Skipped, with a message, where GNU
//! Parallel or Yosys is missing (`make test` installs them).

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use crate::common;
use common::{bin, plain_small_sweep_rows, rows, small_sweep};

#[test]
fn a_plan_through_gnu_parallel_gives_the_plain_sweeps_rows() {
    if common::skip_without(&["parallel", "yosys"], "farm test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let farm = dir.path().join("farm");

    let plan = dir.path().join("plan.txt");
    let run_plan = |plan: &Path| {
        let out = small_sweep(&farm, [std::ffi::OsStr::new("--plan"), plan.as_os_str()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(plan).unwrap()
    };
    let lines = run_plan(&plan);
    // 1 accuracy + 2 designs × (2 targets + 1 Verilator run).
    assert_eq!(lines.lines().count(), 7, "{lines}");
    assert!(lines.lines().all(|l| l.contains(" sweep-job ")));
    // Nothing computed yet: --collect lists every job as missing.
    let collect = small_sweep(&farm, ["--collect"]);
    let text = String::from_utf8_lossy(&collect.stdout);
    assert_eq!(
        text.lines().filter(|l| l.starts_with("missing: ")).count(),
        7,
        "{text}"
    );

    let par = Command::new("parallel")
        .args(["--jobs", "2", "--halt", "now,fail=1"])
        .stdin(std::fs::File::open(&plan).unwrap())
        .output()
        .unwrap();
    assert!(
        par.status.success(),
        "{}",
        String::from_utf8_lossy(&par.stderr)
    );
    assert!(
        run_plan(&dir.path().join("plan2.txt")).is_empty(),
        "a second plan lists nothing"
    );
    let collect = small_sweep(&farm, ["--collect"]);
    assert!(collect.status.success());
    assert!(String::from_utf8_lossy(&collect.stdout).contains(", 0 jobs missing"));
    let (a, b) = (plain_small_sweep_rows(), rows(&farm));
    assert_eq!(a.len(), 4);
    assert_eq!(a, &b[..], "the same accuracy, cell counts and Fmax");
    let fmax = a.iter().filter(|r| r["fmax_mhz"].is_number()).count();
    assert!(fmax >= 1, "placed designs have an Fmax: {a:?}");
}

#[test]
fn a_killed_job_leaves_no_entry_and_its_rerun_completes() {
    if common::skip_without(&["yosys"], "farm test") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    let plan = dir.path().join("plan.txt");
    let out = bin()
        .args([
            "sweep",
            "--bits",
            "8",
            "--designs",
            "naive_divide",
            "--synth",
            "--no-pnr",
            "--out",
        ])
        .arg(dir.path().join("out"))
        .arg("--cache-dir")
        .arg(&cache)
        .arg("--plan")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&plan).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("--job synth"))
        .expect("a synthesis job")
        .to_string();
    let key = line.rsplit(' ').next().unwrap().to_string();
    // Run the job in a process group of its own, as a job engine does, and kill the whole
    // group (a node lost, or `scancel`) once Yosys is under way.
    use std::os::unix::process::CommandExt;
    let mut child = Command::new("sh")
        .args(["-c", &line])
        .process_group(0)
        .spawn()
        .unwrap();
    let start = Instant::now();
    let yosys_running = || {
        std::fs::read_dir("/proc").unwrap().flatten().any(|e| {
            std::fs::read_to_string(e.path().join("cmdline"))
                .is_ok_and(|c| c.contains("baseline_naive_divide_w8"))
        })
    };
    while !yosys_running() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "yosys never started"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    // SAFETY: kills the process group made for this child above.
    unsafe {
        libc::killpg(child.id() as libc::pid_t, libc::SIGKILL);
    }
    let _ = child.wait();
    let names = || -> Vec<String> {
        std::fs::read_dir(&cache)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default()
    };
    assert!(!names().contains(&key), "no entry for a killed job");
    assert!(
        names().iter().all(|n| n.ends_with(".json")),
        "no partial file: {:?}",
        names()
    );
    let rerun = Command::new("sh").args(["-c", &line]).output().unwrap();
    assert!(
        rerun.status.success(),
        "{}",
        String::from_utf8_lossy(&rerun.stderr)
    );
    assert!(names().contains(&key));
    // The entry records the machine that computed it and the tools.
    let entry: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cache.join(&key)).unwrap()).unwrap();
    assert!(!entry["host"].as_str().unwrap().is_empty());
    assert!(
        entry["synth"]["tools"][0]
            .as_str()
            .unwrap()
            .contains("Yosys")
    );
    // A job line from another configuration is refused with one line.
    let wrong = line.replace(&key, "cost-naive_divide-w8-hx8k-0000000000000000.json");
    let out = Command::new("sh").args(["-c", &wrong]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

#[test]
fn sweep_and_sweep_job_print_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["sweep", "--bits", "6", "--json", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["rows"].as_array().unwrap().len(),
        5,
        "five designs at one width"
    );
    assert_eq!(v["computed"], 1);
    assert!(v["report"].as_str().unwrap().ends_with("report.md"));
    // The plan of a changed configuration has one accuracy job; run it with --json.
    let plan = dir.path().join("plan.txt");
    let out = bin()
        .args(["sweep", "--bits", "7", "--out"])
        .arg(dir.path())
        .arg("--plan")
        .arg(&plan)
        .output()
        .unwrap();
    assert!(out.status.success());
    let line = std::fs::read_to_string(&plan).unwrap();
    assert_eq!(line.lines().count(), 1, "{line}");
    let out = Command::new("sh")
        .args(["-c", &format!("{} --json", line.trim())])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(Path::new(v["entry"].as_str().unwrap()).exists());
    // `check` without a mode says which one it runs.
    let out = bin().args(["check", "--bits", "6"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("no mode given, running --random"));
}

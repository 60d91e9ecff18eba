//! Bad output paths and signals (issue 23, items 1 and 5).
//!
//! * Every output flag given a file where a folder is wanted, a folder where a file is wanted,
//!   a path under /proc (where nothing can be created, even by root) or a file in a missing
//!   folder: one line on stderr naming the path, exit status 2, nothing left behind. Before the
//!   fix `compare --out FILE` said `File exists (os error 17)`, `sweep --out FILE` said
//!   `…/cache: Not a directory` with exit 1, `synth --keep FILE` exit 1 without the path, and
//!   `cosim --trace /proc/t.vcd --trace-all` on Verilator said "written to …" and exited 0.
//! * SIGTERM to `cosim` during its Verilator build: exit 143 with one line, no compiler left
//!   running, no temporary build or vectors folder left in the build folder (before: g++ and
//!   cc1plus ran on, `.tmp-<hash>-*` and `.vectors-*` stayed).
//! * Sweep bookkeeping (item 7): `--collect` with jobs missing fails (exit 1, one line naming
//!   them; it exited 0), `--plan` on an empty cache prints an estimate line (it printed none),
//!   a sweep without `--synth` prints its planned work up front (it printed nothing), and a
//!   cached rerun gives the same count from the cache before and after (12 against 8).
//! * SIGTERM to a long `gen --random`: its staged files are removed (they were left).

use crate::common;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// Everything under `dir`, relative, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
            if p.is_dir() {
                todo.push(p);
            }
        }
    }
    out.sort();
    out
}

/// One case: the arguments (run in a folder holding the file `FILE` and the folder `DIR`) and
/// the path the message must name.
struct Case {
    args: &'static str,
    names: &'static str,
}

const CASES: &[Case] = &[
    Case {
        args: "compare --out FILE",
        names: "FILE",
    },
    Case {
        args: "compare --out /proc/x",
        names: "/proc/x",
    },
    Case {
        args: "compare --out FILE/sub",
        names: "FILE/sub",
    },
    Case {
        args: "sweep --bits 6 --designs multiplier --out FILE",
        names: "FILE",
    },
    Case {
        args: "sweep --bits 6 --designs multiplier --out /proc/x",
        names: "/proc/x",
    },
    Case {
        args: "sweep --bits 6 --designs multiplier --out o --cache-dir FILE",
        names: "FILE",
    },
    Case {
        args: "sweep --bits 6 --designs multiplier --out o --plan DIR",
        names: "DIR",
    },
    Case {
        args: "sweep --bits 6 --designs multiplier --out o --plan FILE/p.txt",
        names: "FILE/p.txt",
    },
    Case {
        args: "sweep-job --bits 6 --job accuracy --cache-dir FILE",
        names: "FILE",
    },
    Case {
        args: "cosim --bits 8 --build-dir FILE",
        names: "FILE",
    },
    Case {
        args: "cosim --bits 8 --build-dir /proc/b",
        names: "/proc/b",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --trace /proc/t.vcd --trace-all",
        names: "/proc/t.vcd",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --sim icarus --trace /proc/t.vcd",
        names: "/proc/t.vcd",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --trace missing/t.vcd --trace-all",
        names: "missing/t.vcd",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --trace DIR.vcd",
        names: "DIR.vcd",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --junit missing/j.xml",
        names: "missing/j.xml",
    },
    Case {
        args: "cosim --bits 8 --build-dir b --junit DIR",
        names: "DIR",
    },
    Case {
        args: "synth --bits 8 --target gates --keep FILE",
        names: "FILE",
    },
    Case {
        args: "synth --bits 8 --target gates --keep /proc/k",
        names: "/proc/k",
    },
    Case {
        args: "gen --bits 8 --out FILE",
        names: "FILE",
    },
    Case {
        args: "gen --bits 8 --out /proc/g",
        names: "/proc/g",
    },
    Case {
        args: "vectors --bits 8 --out DIR",
        names: "DIR",
    },
    Case {
        args: "vectors --bits 8 --out /proc/v.txt",
        names: "/proc/v.txt",
    },
    Case {
        args: "vectors --bits 8 --out missing/v.txt",
        names: "missing/v.txt",
    },
    Case {
        args: "schemas --out FILE",
        names: "FILE",
    },
];

#[test]
fn every_bad_output_path_is_named_with_exit_2_and_nothing_written() {
    let base = tempfile::tempdir().unwrap();
    let dir = base.path();
    std::fs::write(dir.join("FILE"), b"keep").unwrap();
    std::fs::create_dir(dir.join("DIR")).unwrap();
    std::fs::create_dir(dir.join("DIR.vcd")).unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/single.toml");
    let before = listing(dir);
    let mut cases: Vec<(Vec<String>, &str)> = CASES
        .iter()
        .map(|c| (c.args.split(' ').map(String::from).collect(), c.names))
        .collect();
    if scene.is_file() {
        for (out, names) in [("FILE", "FILE"), ("/proc/r", "/proc/r")] {
            let args = ["render", &scene.display().to_string(), "--out", out];
            cases.push((args.iter().map(|s| s.to_string()).collect(), names));
        }
    }
    for (args, names) in &cases {
        let out = common::bin().args(args).current_dir(dir).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(names), "{args:?} does not name {names}: {err}");
        assert_eq!(listing(dir), before, "{args:?} left files behind");
    }
    assert_eq!(std::fs::read(dir.join("FILE")).unwrap(), b"keep");
    eprintln!("{} bad output paths checked", cases.len());
}

#[test]
fn a_read_only_folder_is_named_with_exit_2() {
    // SAFETY: geteuid only reads the process's effective user id.
    if unsafe { libc::geteuid() } == 0 {
        eprintln!("running as root, which may write into a read-only folder: case skipped");
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    let base = tempfile::tempdir().unwrap();
    let ro = base.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    for args in [
        vec!["compare", "--out", "ro"],
        vec!["compare", "--out", "ro/sub"],
        vec![
            "sweep",
            "--bits",
            "6",
            "--designs",
            "multiplier",
            "--out",
            "ro",
        ],
        vec!["vectors", "--bits", "8", "--out", "ro/v.txt"],
    ] {
        let out = common::bin()
            .args(&args)
            .current_dir(base.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("ro") && err.contains("Permission denied"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(std::fs::read_dir(&ro).unwrap().count(), 0);
}

#[test]
fn sigterm_during_the_verilator_build_stops_the_compilers_and_removes_the_temporaries() {
    if common::skip_without(&["verilator"], "cosim interruption test") {
        return;
    }
    let base = tempfile::tempdir().unwrap();
    let build = base.path().canonicalize().unwrap().join("build");
    // A width and seed no other test builds: the build is not in any cache.
    let child = common::bin()
        .args([
            "cosim",
            "--bits",
            "7",
            "--random",
            "1000",
            "--cxx-opt",
            "-O1",
        ])
        .arg("--build-dir")
        .arg(&build)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    common::wait_until("no compiler appeared", 300, 50, || {
        common::processes_under(&build)
            .iter()
            .any(|(_, c)| c == "cc1plus")
    });
    let (code, err) = common::signal_and_wait(child, libc::SIGTERM);
    assert_eq!(code, Some(143), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.starts_with("interrupted"), "{err}");
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let left = common::processes_under(&build);
        if left.is_empty() {
            break;
        }
        assert!(Instant::now() < deadline, "left running: {left:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
    let left = common::hidden_under(&build);
    assert!(left.is_empty(), "temporary folders left: {left:?}");
}

/// The number before `marker` in `text` (`… 3 from the cache`).
fn count_before(text: &str, marker: &str) -> usize {
    let at = text
        .find(marker)
        .unwrap_or_else(|| panic!("no `{marker}` in {text}"));
    text[..at]
        .split(|c: char| !c.is_ascii_digit())
        .rfind(|w| !w.is_empty())
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("no count before `{marker}` in {text}"))
}

/// Runs `sweep ARGS --out OUT`; returns (status, stdout, stderr).
fn sweep(out: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = common::bin()
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (o.status.code(), text(&o.stdout), text(&o.stderr))
}

#[test]
fn collect_with_jobs_missing_fails_naming_them() {
    let base = tempfile::tempdir().unwrap();
    let (code, stdout, err) = sweep(
        &base.path().join("o"),
        &["--bits", "6,7", "--designs", "unit", "--collect"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("2 jobs missing from the cache: accuracy W=6, accuracy W=7"),
        "{err}"
    );
    assert!(stdout.contains(", 2 jobs missing"), "{stdout}");
}

#[test]
fn a_plan_on_an_empty_cache_prints_an_estimate() {
    if common::skip_without(&["yosys"], "plan estimate test") {
        return;
    }
    let base = tempfile::tempdir().unwrap();
    let plan = base.path().join("plan.txt");
    let (code, stdout, err) = sweep(
        &base.path().join("o"),
        &[
            "--bits",
            "6",
            "--designs",
            "multiplier",
            "--synth",
            "--no-pnr",
            "--target",
            "gates",
            "--tool-limit",
            "60",
            "--plan",
            plan.to_str().unwrap(),
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("estimate"))
        .unwrap_or_else(|| panic!("no estimate line: {stdout}"));
    // One synthesis job, none measured, without place and route: bounded by the 60 s tool
    // limit of its one Yosys run.
    assert!(
        line.contains("0 of 1 synthesis jobs") && line.contains("at most 0.0 h of tool time"),
        "{line}"
    );
    assert!(line.contains("1 × --tool-limit, 1 min"), "{line}");
}

#[test]
fn a_sweep_prints_its_work_up_front_and_counts_the_cache_alike_before_and_after() {
    let base = tempfile::tempdir().unwrap();
    let out = base.path().join("o");
    let args = ["--bits", "6", "--designs", "unit"];
    let (code, _, err) = sweep(&out, &args);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("1 results to compute (1 accuracy, 0 tool runs), 0 from the cache"),
        "{err}"
    );
    let (code, stdout, err) = sweep(&out, &args);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(count_before(&err, " from the cache"), 1, "{err}");
    assert_eq!(count_before(&stdout, " from cache"), 1, "{stdout}");
}

#[test]
fn a_cached_rerun_with_tools_counts_the_cache_alike_before_and_after() {
    if common::skip_without(&["yosys", "verilator"], "cached rerun count test") {
        return;
    }
    let base = tempfile::tempdir().unwrap();
    let out = base.path().join("o");
    let args = [
        "--bits",
        "6",
        "--designs",
        "multiplier",
        "--synth",
        "--no-pnr",
        "--target",
        "gates",
    ];
    let (code, stdout, err) = sweep(&out, &args);
    assert_eq!(code, Some(0), "{err}");
    // A synthesis and a Verilator run.
    let computed = count_before(&stdout, " results computed");
    assert_eq!(computed, 2, "{stdout}");
    let (code, stdout, err) = sweep(&out, &args);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(count_before(&err, " from the cache"), computed, "{err}");
    assert_eq!(count_before(&stdout, " from cache"), computed, "{stdout}");
}

/// SIGTERM to a long `gen --random` while it stages its files: exit 143 with one line, and
/// neither the staged `.NAME.*.tmp` files (several GB in the trial) nor the folder it created
/// are left; in a folder that existed, the folder stays, empty.
#[test]
fn sigterm_during_gen_removes_its_staged_files() {
    let base = tempfile::tempdir().unwrap();
    let existing = base.path().join("existing");
    std::fs::create_dir(&existing).unwrap();
    for out in [base.path().join("new"), existing.clone()] {
        let child = common::bin()
            .args(["gen", "--bits", "16", "--random", "5000000", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        common::wait_until("no staged file appeared", 120, 20, || {
            !common::hidden_under(&out).is_empty()
        });
        let (code, err) = common::signal_and_wait(child, libc::SIGTERM);
        assert_eq!(code, Some(143), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        if out == existing {
            assert_eq!(listing(&out), Vec::<String>::new(), "files left");
        } else {
            assert!(!out.exists(), "the folder it created is left");
        }
    }
}

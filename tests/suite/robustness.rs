//! The command line under bad input, one table: every subcommand × bad values, bad files (a
//! missing file, a directory where a file is wanted, garbage content), bad paths, a closed
//! stdout and signals. Each case runs the binary in a temporary folder of its own and asserts:
//!
//! * a refusal: exit status 2, exactly one line on stderr naming the flag (or path) and what
//!   is legal, nothing on stdout, and no file left in the folder beyond the case's own;
//! * a closed pipe (`| head`): the read end is closed before the command writes, and it ends
//!   quietly: status 141 (128 + SIGPIPE, as a Unix tool), nothing on stderr, no staged file;
//! * a signal: status 130/143 and one line on stderr, no staged file.
//!
//! Reproduces issue 23, items 3 and 6: before the fix `--bits -4` and `--stalls -0.1` gave
//! clap's "unexpected argument", `--bits 1000000000000` named the range of u32, `coef --n
//! 1,,2` and `--target hx8k,,ecp5` were accepted, and every closed-pipe case panicked with
//! status 101 and a backtrace. Fast: nothing here builds a simulation model (`cargo test
//! --release --test robustness -- --nocapture` prints the count of cases).

use crate::common;

use std::io::Read;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::Duration;

/// What a case expects.
#[derive(Clone, Copy, Debug)]
enum Expect {
    /// Exit 2, one stderr line holding each of these texts.
    Refused(&'static [&'static str]),
    /// Stdout closed before the first write: a quiet end, status 141.
    ClosedPipe,
    /// This signal after this many milliseconds: status 128 + signal, one stderr line.
    Signal(i32, u64),
}

use Expect::*;

/// One case: the arguments (`{tmp}` is the case's folder, holding `garbage.txt`, `empty.txt`,
/// `scene.toml` — a valid scene — and the folder `adir`) and what it expects.
struct Case {
    args: &'static [&'static str],
    expect: Expect,
}

const fn case(args: &'static [&'static str], expect: Expect) -> Case {
    Case { args, expect }
}

/// The table. Every subcommand appears; the flags are those each one takes.
const CASES: &[Case] = &[
    // --- numbers: negative, huge, not a number, out of range ---------------------------
    case(
        &["eval", "--c", "0.5", "--n", "10", "--bits", "-4"],
        Refused(&["--bits", "-4", "6..=32"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--bits", "1000000000000"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--bits", "x"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--n-max", "-1"],
        Refused(&["--n-max", "1..=4095"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--n-frac-bits", "-1"],
        Refused(&["--n-frac-bits", "0..=8"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--target-mhz", "-5"],
        Refused(&["--target-mhz", "1..=2000"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--target-mhz", "nan"],
        Refused(&["--target-mhz", "1..=2000"]),
    ),
    case(
        &["eval", "--c", "-0.5", "--n", "10"],
        Refused(&["--c", "[0, 1]"]),
    ),
    case(&["coef", "--bits", "-4"], Refused(&["--bits", "6..=32"])),
    case(
        &["check", "--bits", "8", "--random", "-1"],
        Refused(&["--random", "0.."]),
    ),
    case(
        &["check", "--bits", "8", "--seed", "-1"],
        Refused(&["--seed", "0.."]),
    ),
    case(
        &["check", "--bits", "99999999999999999999"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["vectors", "--bits", "-8", "--out", "{tmp}/v.txt"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["vectors", "--random", "-3", "--out", "{tmp}/v.txt"],
        Refused(&["--random", "0.."]),
    ),
    case(
        &["gen", "--bits", "0", "--out", "{tmp}/g"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["gen", "--seed", "-2", "--out", "{tmp}/g"],
        Refused(&["--seed", "0.."]),
    ),
    case(
        &["cosim", "--stalls", "-0.1"],
        Refused(&["--stalls", "-0.1", "[0, 1)"]),
    ),
    case(
        &["cosim", "--bubbles", "1.5"],
        Refused(&["--bubbles", "[0, 1)"]),
    ),
    case(&["cosim", "--jobs", "-1"], Refused(&["--jobs", "0..=64"])),
    case(&["cosim", "--jobs", "65"], Refused(&["--jobs", "0..=64"])),
    case(
        &["synth", "--tool-limit", "-60"],
        Refused(&["--tool-limit", "60..=86400"]),
    ),
    case(&["synth", "--bits", "-4"], Refused(&["--bits", "6..=32"])),
    case(
        &["synth", "--pnr-seeds", "0"],
        Refused(&["--pnr-seeds", "1..=16"]),
    ),
    case(
        &["sweep", "--pnr-seeds", "17", "--synth", "--out", "{tmp}/s"],
        Refused(&["--pnr-seeds", "1..=16"]),
    ),
    case(
        &["sweep", "--jobs", "0", "--out", "{tmp}/s"],
        Refused(&["--jobs", "1..=64"]),
    ),
    case(
        &["sweep", "--jobs", "-2", "--out", "{tmp}/s"],
        Refused(&["--jobs", "1..=64"]),
    ),
    case(
        &["sweep", "--sim-cycles", "-1", "--out", "{tmp}/s"],
        Refused(&["--sim-cycles", "1000..=100000000"]),
    ),
    case(
        &["sweep", "--exhaustive-max-bits", "17", "--out", "{tmp}/s"],
        Refused(&["--exhaustive-max-bits", "6..=16"]),
    ),
    case(
        &["sweep", "--tool-limit", "5", "--out", "{tmp}/s"],
        Refused(&["--tool-limit", "60..=86400"]),
    ),
    case(
        &[
            "sweep",
            "--plan",
            "{tmp}/p.txt",
            "--machines",
            "0",
            "--out",
            "{tmp}/s",
        ],
        Refused(&["--machines", "1 or more"]),
    ),
    case(
        &[
            "sweep-job",
            "--bits",
            "-6",
            "--job",
            "accuracy",
            "--cache-dir",
            "{tmp}/c",
        ],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["compare", "--n-max", "-3"],
        Refused(&["--n-max", "1..=4095"]),
    ),
    case(
        &["compare", "--phong-n", "-3"],
        Refused(&["--phong-n", "[1, 1000000]"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--bits",
            "-8",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--bits"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--size",
            "-3x4",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--size", "WxH"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--crop",
            "1,-2,3,4",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--crop", "X,Y,W,H"]),
    ),
    // --- lists: empty items, trailing commas, unknown names ------------------------------
    case(
        &["coef", "--n", "1,,2"],
        Refused(&["--n", "1,,2", "no empty item"]),
    ),
    case(&["coef", "--n", "1,2,"], Refused(&["--n", "no empty item"])),
    case(
        &["compare", "--n", ",10"],
        Refused(&["--n", "no empty item"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--target", "hx8k,,ecp5"],
        Refused(&[
            "--target",
            "hx8k, up5k, ecp5, gw1n9, gw2a18, nexus40, gates",
        ]),
    ),
    case(
        &["sweep", "--target", "hx8k,,ecp5", "--out", "{tmp}/s"],
        Refused(&["--target", "hx8k,,ecp5", "no empty item"]),
    ),
    case(
        &["sweep", "--target", "hx8k,", "--out", "{tmp}/s"],
        Refused(&["--target", "no empty item"]),
    ),
    case(
        &["sweep", "--reciprocal", "newton,,table", "--out", "{tmp}/s"],
        Refused(&["--reciprocal", "newton, table, digit"]),
    ),
    case(
        &["sweep", "--output", "fixed,", "--out", "{tmp}/s"],
        Refused(&["--output", "fixed, float, binary16, binary32"]),
    ),
    case(
        &["sweep", "--designs", "unit,,multiplier", "--out", "{tmp}/s"],
        Refused(&["--designs", "pipelined_divide"]),
    ),
    case(
        &["sweep", "--bits", "8,,10", "--out", "{tmp}/s"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["sweep", "--bits", "8,", "--out", "{tmp}/s"],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--eval",
            "exact,,model",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--eval", "exact, model, rtl, all"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--bits",
            "8,,10",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--bits", "6..=32"]),
    ),
    case(
        &["gen", "--exhaustive", "--n", "1,,5", "--out", "{tmp}/g"],
        Refused(&["--n", "no empty item"]),
    ),
    // --- names: each from its type, listed -----------------------------------------------
    case(
        &["eval", "--c", "0.5", "--n", "10", "--form", "odd"],
        Refused(&["--form", "integral, printed"]),
    ),
    case(
        &["compare", "--form", "odd"],
        Refused(&["--form", "integral, printed"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--pipeline", "max"],
        Refused(&["--pipeline", "auto, min"]),
    ),
    case(
        &["check", "--output", "half"],
        Refused(&["--output", "binary16"]),
    ),
    case(
        &["synth", "--design", "divider"],
        Refused(&["--design", "naive_divide"]),
    ),
    case(
        &["synth", "--yosys", "old"],
        Refused(&["--yosys", "system, current"]),
    ),
    case(
        &[
            "sweep-job",
            "--bits",
            "8",
            "--job",
            "fit",
            "--cache-dir",
            "{tmp}/c",
        ],
        Refused(&["--job", "accuracy"]),
    ),
    case(
        &["cosim", "--sim", "modelsim"],
        Refused(&["--sim", "verilator, icarus, ghdl"]),
    ),
    case(
        &[
            "render",
            "{tmp}/scene.toml",
            "--sim",
            "ghdl",
            "--out",
            "{tmp}/r",
        ],
        Refused(&["--sim", "verilator, icarus"]),
    ),
    case(
        &["gen", "--interface", "apb", "--out", "{tmp}/g"],
        Refused(&["--interface", "pipeline, axis"]),
    ),
    case(
        &["gen", "--coef", "table", "--out", "{tmp}/g"],
        Refused(&["--coef", "input, const"]),
    ),
    case(
        &["gen", "--hdl", "systemc", "--out", "{tmp}/g"],
        Refused(&["--hdl", "verilog, vhdl"]),
    ),
    case(
        &["eval", "--c", "0.5", "--n", "10", "--bogus"],
        Refused(&["--bogus"]),
    ),
    // --- files: missing, a directory, garbage ----------------------------------------------
    case(
        &["render", "{tmp}/missing.toml", "--out", "{tmp}/r"],
        Refused(&["missing.toml"]),
    ),
    case(
        &["render", "{tmp}/adir", "--out", "{tmp}/r"],
        Refused(&["adir"]),
    ),
    case(
        &["render", "{tmp}/garbage.txt", "--out", "{tmp}/r"],
        Refused(&["garbage.txt"]),
    ),
    case(
        &["cosim", "--vectors", "{tmp}/missing.txt", "--sim", "icarus"],
        Refused(&["missing.txt"]),
    ),
    case(
        &["cosim", "--vectors", "{tmp}/adir", "--sim", "icarus"],
        Refused(&["adir"]),
    ),
    case(
        &["cosim", "--rtl", "{tmp}/adir", "--sim", "icarus"],
        Refused(&["--rtl", "adir"]),
    ),
    // --- closed pipes -------------------------------------------------------------------------
    case(&["coef", "--n", "1..1000"], ClosedPipe),
    case(&["coef", "--n", "1..100", "--json"], ClosedPipe),
    case(&["--json", "coef", "--n", "1,2"], ClosedPipe),
    case(&["compare", "--n", "1..1000"], ClosedPipe),
    case(&["compare", "--phong-n", "100"], ClosedPipe),
    case(&["eval", "--c", "0.5", "--n", "10"], ClosedPipe),
    case(&["eval", "--c", "0.5", "--n", "10", "--json"], ClosedPipe),
    case(&["check", "--bits", "8", "--random", "1000"], ClosedPipe),
    case(
        &["check", "--bits", "8", "--exhaustive", "--json"],
        ClosedPipe,
    ),
    case(&["gen", "--bits", "8", "--out", "{tmp}/g"], ClosedPipe),
    case(
        &["vectors", "--bits", "8", "--out", "{tmp}/v.txt"],
        ClosedPipe,
    ),
    case(&["schemas", "--out", "{tmp}/schemas"], ClosedPipe),
    case(
        &[
            "sweep",
            "--bits",
            "8",
            "--plan",
            "{tmp}/plan.txt",
            "--out",
            "{tmp}/s",
        ],
        ClosedPipe,
    ),
    case(
        &["sweep", "--bits", "8", "--collect", "--out", "{tmp}/s"],
        ClosedPipe,
    ),
    case(
        &[
            "cosim",
            "--sim",
            "icarus",
            "--bits",
            "8",
            "--build-dir",
            "{tmp}/b",
        ],
        ClosedPipe,
    ),
    // --- output paths: a file where a folder is wanted, a place nothing can be made ------------
    case(
        &["compare", "--out", "{tmp}/garbage.txt"],
        Refused(&["garbage.txt", "a file of that name exists"]),
    ),
    case(&["compare", "--out", "/proc/x"], Refused(&["/proc/x"])),
    case(
        &["sweep", "--bits", "8", "--out", "{tmp}/garbage.txt"],
        Refused(&["garbage.txt"]),
    ),
    case(
        &[
            "cosim",
            "--sim",
            "icarus",
            "--bits",
            "8",
            "--build-dir",
            "{tmp}/garbage.txt",
        ],
        Refused(&["garbage.txt"]),
    ),
    case(
        &[
            "synth",
            "--bits",
            "8",
            "--no-pnr",
            "--keep",
            "{tmp}/garbage.txt",
        ],
        Refused(&["garbage.txt"]),
    ),
    case(
        &[
            "cosim",
            "--sim",
            "icarus",
            "--bits",
            "8",
            "--trace",
            "/proc/t.vcd",
            "--trace-all",
        ],
        Refused(&["/proc/t.vcd"]),
    ),
    case(
        &[
            "cosim",
            "--sim",
            "icarus",
            "--bits",
            "8",
            "--trace",
            "{tmp}/missing/t.vcd",
        ],
        Refused(&["missing/t.vcd", "does not exist"]),
    ),
    // --- files: wrong content, a request beyond the limit, a top the files lack ------------
    case(
        &["cosim", "--vectors", "{tmp}/garbage.txt", "--sim", "icarus"],
        Refused(&["--vectors", "garbage.txt"]),
    ),
    case(
        &[
            "gen",
            "--bits",
            "8",
            "--random",
            "100000000000",
            "--out",
            "{tmp}/g",
        ],
        Refused(&["--random", "2^26"]),
    ),
    case(
        &[
            "vectors",
            "--bits",
            "8",
            "--random",
            "100000000000",
            "--out",
            "{tmp}/v.txt",
        ],
        Refused(&["--random", "2^26"]),
    ),
    case(
        &[
            "cosim",
            "--rtl",
            "{tmp}/adir",
            "--top",
            "wrong",
            "--sim",
            "icarus",
        ],
        Refused(&["--rtl", "adir"]),
    ),
    // --- signals --------------------------------------------------------------------------------
    case(
        &[
            "vectors",
            "--bits",
            "16",
            "--random",
            "3000000",
            "--out",
            "{tmp}/v.txt",
        ],
        Signal(libc::SIGTERM, 1500),
    ),
    case(
        &["cosim", "--bits", "9", "--build-dir", "{tmp}/b"],
        Signal(libc::SIGTERM, 1500),
    ),
    case(
        &["sweep", "--bits", "14..16", "--out", "{tmp}/s"],
        Signal(libc::SIGTERM, 3000),
    ),
    case(
        &["sweep", "--bits", "14..16", "--out", "{tmp}/s"],
        Signal(libc::SIGINT, 3000),
    ),
];

/// A valid scene, small (for the cases where the scene is not what is wrong).
const SCENE: &str = include_str!("../../scenes/single.toml");

/// The case's folder, with its fixtures; returns the paths it holds.
fn fixtures(dir: &Path) -> Vec<std::path::PathBuf> {
    std::fs::write(dir.join("garbage.txt"), b"\x00\xff not a scene = = [\n").unwrap();
    std::fs::write(dir.join("empty.txt"), b"").unwrap();
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    std::fs::create_dir(dir.join("adir")).unwrap();
    files_under(dir)
}

/// Every path under `dir`, sorted.
fn files_under(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push(p);
        }
    }
    out.sort();
    out
}

/// A staged (half-written) file: a dot file or a `.tmp` one.
fn staged(p: &Path) -> bool {
    let name = p.file_name().unwrap().to_string_lossy();
    name.starts_with('.') || name.contains(".tmp")
}

fn spawn(args: &[String], stdout: Stdio) -> Child {
    common::bin()
        .args(args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs")
}

fn stderr_of(child: &mut Child) -> String {
    let mut text = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// Runs one case; returns a description of what went wrong, if anything.
fn run_case(c: &Case) -> Result<(), String> {
    let tmp = tempfile::tempdir().unwrap();
    let before = fixtures(tmp.path());
    let root = tmp.path().display().to_string();
    let args: Vec<String> = c.args.iter().map(|a| a.replace("{tmp}", &root)).collect();
    let what = format!("{:?} ({:?})", c.args, c.expect);
    match c.expect {
        Refused(texts) => {
            let out = common::bin()
                .args(&args)
                .stdin(Stdio::null())
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            if out.status.code() != Some(2) {
                return Err(format!("{what}: status {:?}, stderr {err}", out.status));
            }
            if err.trim_end().lines().count() != 1 {
                return Err(format!("{what}: not one line: {err}"));
            }
            if let Some(t) = texts.iter().find(|t| !err.contains(*t)) {
                return Err(format!("{what}: {t:?} missing from {err}"));
            }
            if !out.stdout.is_empty() {
                return Err(format!("{what}: stdout not empty"));
            }
            let after = files_under(tmp.path());
            if after != before {
                return Err(format!("{what}: left {after:?}"));
            }
        }
        ClosedPipe => {
            let mut child = spawn(&args, closed_pipe());
            let err = stderr_of(&mut child);
            let status = child.wait().unwrap();
            if status.code() != Some(141) || !err.is_empty() {
                return Err(format!("{what}: status {status:?}, stderr {err}"));
            }
            if let Some(p) = files_under(tmp.path()).iter().find(|p| staged(p)) {
                return Err(format!("{what}: left {}", p.display()));
            }
        }
        Signal(signal, after_ms) => {
            let mut child = spawn(&args, Stdio::null());
            std::thread::sleep(Duration::from_millis(after_ms));
            // SAFETY: kill only sends a signal to the child this test started.
            unsafe {
                libc::kill(child.id() as libc::pid_t, signal);
            }
            let err = stderr_of(&mut child);
            let status = child.wait().unwrap();
            // The progress lines printed before the signal stay; the interruption adds one
            // line, the last, and nothing else is reported.
            let said: Vec<&str> = err
                .lines()
                .filter(|l| l.starts_with("interrupted") || l.contains("error"))
                .collect();
            let last = err.trim_end().lines().last().unwrap_or_default();
            if status.code() != Some(128 + signal)
                || said.len() != 1
                || !last.starts_with("interrupted; ")
            {
                return Err(format!("{what}: status {status:?}, stderr {err}"));
            }
            if let Some(p) = files_under(tmp.path()).iter().find(|p| staged(p)) {
                return Err(format!("{what}: left {}", p.display()));
            }
        }
    }
    Ok(())
}

/// Every case of the table, two at a time; all failures are reported together.
#[test]
fn every_subcommand_refuses_bad_input_with_one_line() {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(c) = CASES.get(i) else { break };
                    if let Err(e) = run_case(c) {
                        failures.lock().unwrap().push(e);
                    }
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    let count = |f: fn(&Expect) -> bool| CASES.iter().filter(|c| f(&c.expect)).count();
    println!(
        "robustness: {} cases ({} refusals, {} closed pipes, {} signals), {} failed",
        CASES.len(),
        count(|e| matches!(e, Refused(_))),
        count(|e| matches!(e, ClosedPipe)),
        count(|e| matches!(e, Signal(..))),
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every subcommand is in the table (a new one must bring its cases).
#[test]
fn the_table_covers_every_subcommand() {
    let out = common::bin().arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    let commands: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() >= 12, "{commands:?}");
    for cmd in commands {
        assert!(
            CASES
                .iter()
                .any(|c| c.args.iter().find(|a| !a.starts_with('-')) == Some(&cmd)),
            "no case for {cmd}"
        );
    }
}

/// The fuzz targets' bodies (fuzz/fuzz_targets/*_body.rs), compiled and run here on seeds so
/// they keep type-checking against the library without cargo-fuzz.
mod fuzz_bodies {
    include!("../../fuzz/fuzz_targets/cli_args_body.rs");
    include!("../../fuzz/fuzz_targets/vectors_read_body.rs");
}

/// The fuzz targets on seed inputs: every case of the table, and vectors files good and bad.
#[test]
fn fuzz_targets_on_seeds() {
    for c in CASES {
        fuzz_bodies::check_cli_args(c.args.join("\n").as_bytes());
    }
    fuzz_bodies::check_cli_args(b"eval\n--c\n\xff");
    fuzz_bodies::check_cli_args(b"--help");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("v.txt");
    let out = common::bin()
        .args(["vectors", "--bits", "6", "--out", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let good = std::fs::read(&file).unwrap();
    fuzz_bodies::check_vectors_file(&good);
    fuzz_bodies::check_vectors_file(&good[..good.len() / 2]);
    fuzz_bodies::check_vectors_file(b"# schlick-rtl-vectors v9 garbage\n");
    fuzz_bodies::check_vectors_file(b"\x00\xff");
    fuzz_bodies::check_vectors_file(b"");
}

/// The write end of a pipe whose read end is already closed: the child's first write fails
/// with EPIPE whatever the timing (a reader dropped after the spawn could lose the race to a
/// fast child, whose small output then fits the pipe's buffer).
fn closed_pipe() -> Stdio {
    use std::os::fd::{FromRawFd, OwnedFd};
    let mut fds = [0; 2];
    // SAFETY: pipe writes two new descriptors into `fds`; each is owned once below.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0, "pipe");
    let (read, write) = unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) };
    drop(read);
    Stdio::from(write)
}

//! Issue 23, items 2, 4, 6 and 7 (the vectors' part): a wrong vectors file is refused as the
//! file's fault (exit 2, `FILE:LINE`), so a simulator's mismatch always means the RTL; `gen
//! --coef const` records its constant and a conflicting flag is named up front; requests
//! beyond the documented limit or the free space are refused in one line; `cosim --rtl` with
//! a wrong top names the missing module and kit runs report their cycles; `gen` into an old
//! folder leaves only the current design's files. Icarus only, W = 7, to stay fast.

use crate::common;

use common::{bin, skip_without};
use std::path::{Path, PathBuf};
use std::process::Output;

/// Runs the binary with a private build folder.
fn run(dir: &Path, args: &[&str]) -> Output {
    bin()
        .args(args)
        .env("SCHLICK_BUILD_DIR", dir.join("build"))
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts exit 2 with one line on stderr containing every one of `want`.
fn refused(out: &Output, want: &[&str]) -> String {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for w in want {
        assert!(err.contains(w), "`{w}` in: {err}");
    }
    err
}

fn ok(out: &Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        out.status,
        stderr(out)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A copy of a vectors file with value `column` of file line `line` (1-based) flipped in its
/// lowest bit.
fn flipped(path: &Path, line: usize, column: usize, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cols: Vec<String> = lines[line - 1].split(' ').map(str::to_string).collect();
    cols[column] = format!("{:x}", u128::from_str_radix(&cols[column], 16).unwrap() ^ 1);
    lines[line - 1] = cols.join(" ");
    let out = path.with_file_name(name);
    std::fs::write(&out, lines.join("\n") + "\n").unwrap();
    out
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

/// Reproduces item 2: one flipped expected output made `cosim --vectors F --sim icarus`
/// report `MISMATCH at vector 39` and exit 1. Now the file check names the file and line and
/// exits 2 before any simulator runs; a flipped stage value is named by its column.
#[test]
fn a_wrong_expected_value_is_the_files_fault_not_the_rtls() {
    if skip_without(&["iverilog", "vvp"], "the vectors file check") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("v.txt");
    ok(
        &run(
            tmp.path(),
            &["vectors", "--bits", "7", "--out", good.to_str().unwrap()],
        ),
        "vectors",
    );
    let columns: Vec<String> = header(&good)
        .split_once("columns=")
        .unwrap()
        .1
        .split(',')
        .map(|c| c.split(':').next().unwrap().to_string())
        .collect();
    let cosim = |file: &Path| {
        run(
            tmp.path(),
            &[
                "cosim",
                "--sim",
                "icarus",
                "--vectors",
                file.to_str().unwrap(),
            ],
        )
    };
    let out_col = columns.len() - 1;
    let bad = flipped(&good, 41, out_col, "bad.txt");
    let err = refused(
        &cosim(&bad),
        &[
            &format!("{}:41: expected out 0x", bad.display()),
            "but the model gives 0x",
            "for c=0x",
        ],
    );
    assert!(!err.contains("MISMATCH"), "{err}");
    // A stage register's value, in the middle of the schedule.
    let stage = out_col / 2;
    let bad_stage = flipped(&good, 100, stage, "bad-stage.txt");
    refused(
        &cosim(&bad_stage),
        &[&format!(
            "bad-stage.txt:100: expected {} 0x",
            columns[stage]
        )],
    );
    // The good file passes.
    let text = ok(&cosim(&good), "cosim of the good file");
    assert!(text.trim_end().ends_with(" passed, 0 failed"), "{text}");
}

/// Reproduces item 6 (last bullet) and item 7 (`--rtl` runs report "0 cycles"), and keeps the
/// other side of item 2: a bug in the RTL is still a simulator mismatch, exit 1. A wrong
/// `--top` used to exit 1 with "simulation build failed"; now exit 2 names the module.
#[test]
fn rtl_runs_name_a_missing_top_count_cycles_and_fail_on_a_real_bug() {
    if skip_without(&["iverilog", "vvp"], "cosim --rtl") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("copy");
    let d = dir.to_str().unwrap();
    ok(&run(tmp.path(), &["gen", "--bits", "7", "--out", d]), "gen");
    let cosim = |extra: &[&str]| {
        let mut args = vec!["cosim", "--bits", "7", "--sim", "icarus", "--rtl", d];
        args.extend(extra);
        run(tmp.path(), &args)
    };
    refused(
        &cosim(&["--top", "other"]),
        &["--top", "other", "schlick_unit"],
    );
    let json: serde_json::Value =
        serde_json::from_str(&ok(&cosim(&["--json"]), "cosim --rtl --json")).unwrap();
    let (vectors, cycles) = (
        json["vectors"].as_u64().unwrap(),
        json["cycles"].as_u64().unwrap(),
    );
    assert!(json["ok"].as_bool().unwrap());
    // At least one cycle per vector plus the latency (bubbles and stalls add more).
    let latency = json["latency"].as_u64().unwrap();
    assert!(cycles >= vectors + latency, "{cycles} cycles for {vectors}");
    let text = ok(&cosim(&[]), "cosim --rtl");
    assert!(text.contains(&format!(" {cycles} cycles;")), "{text}");

    // A real bug in the copy: the simulator's mismatch, exit 1.
    let top = dir.join("schlick_unit.v");
    let rtl = std::fs::read_to_string(&top).unwrap();
    let assign = rtl
        .lines()
        .find(|l| l.trim().starts_with("assign out = "))
        .unwrap()
        .to_string();
    let broken = assign.replace(';', " ^ 1'b1;");
    std::fs::write(&top, rtl.replace(&assign, &broken)).unwrap();
    let out = cosim(&[]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("MISMATCH at vector"));
}

/// Reproduces item 2 (second bullet): `gen --coef const` wrote `variant=n=port,coef=port`, so
/// a cosim of its file without the constant was not caught. Now the header records the
/// constant, a conflicting flag is one line naming it, and the agreeing run passes.
#[test]
fn gen_records_a_constant_coefficient_and_cosim_names_a_conflict() {
    if skip_without(&["iverilog", "vvp"], "cosim of gen's vectors") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("g");
    ok(
        &run(
            tmp.path(),
            &[
                "gen",
                "--bits",
                "7",
                "--coef",
                "const",
                "--out",
                dir.to_str().unwrap(),
            ],
        ),
        "gen --coef const",
    );
    let file = dir.join("vectors.txt");
    let head = header(&file);
    let variant = head
        .split(' ')
        .find_map(|t| t.strip_prefix("variant="))
        .unwrap();
    assert!(
        variant.starts_with("n=port,coef=0x"),
        "a constant coefficient: {variant}"
    );
    // The manifest lists the file's own columns.
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let listed: Vec<&str> = manifest["vectors"]["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(head.split_once("columns=").unwrap().1, listed.join(","));
    let f = file.to_str().unwrap();
    let cosim = |extra: &[&str]| {
        let mut args = vec!["cosim", "--sim", "icarus", "--vectors", f];
        args.extend(extra);
        run(tmp.path(), &args)
    };
    refused(&cosim(&[]), &["--coef", "const", "vectors.txt"]);
    refused(
        &cosim(&["--coef", "const", "--bits", "8"]),
        &["--bits", "7"],
    );
    refused(
        &cosim(&["--coef", "const", "--coef-value", "1"]),
        &["--coef-value", "vectors.txt"],
    );
    let text = ok(&cosim(&["--coef", "const"]), "cosim --coef const");
    assert!(text.trim_end().ends_with(" passed, 0 failed"), "{text}");
    // A file of the port design refuses --coef const the same way.
    let port = tmp.path().join("p.txt");
    ok(
        &run(
            tmp.path(),
            &["vectors", "--bits", "7", "--out", port.to_str().unwrap()],
        ),
        "vectors",
    );
    let out = run(
        tmp.path(),
        &[
            "cosim",
            "--sim",
            "icarus",
            "--coef",
            "const",
            "--vectors",
            port.to_str().unwrap(),
        ],
    );
    refused(&out, &["--coef", "input"]);
    // A version 2 file (this build wrote version 3) is still read.
    let v2 = tmp.path().join("v2.txt");
    let text = std::fs::read_to_string(&port).unwrap();
    assert!(text.starts_with("# schlick-rtl-vectors v3 "));
    std::fs::write(&v2, text.replacen(" v3 ", " v2 ", 1)).unwrap();
    let out = run(
        tmp.path(),
        &[
            "cosim",
            "--sim",
            "icarus",
            "--vectors",
            v2.to_str().unwrap(),
        ],
    );
    ok(&out, "cosim of a v2 file");
}

/// Reproduces item 4: `gen --bits 8 --random 100000000000` (and `vectors`) aborted trying to
/// allocate 2.4 TB (exit 134). Now one line names the flag and the documented limit, and
/// nothing is written; an exhaustive request beyond it names --n.
#[test]
fn requests_beyond_the_limit_are_refused_up_front() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("g");
    let file = tmp.path().join("v.txt");
    let huge = "100000000000";
    refused(
        &run(
            tmp.path(),
            &[
                "gen",
                "--bits",
                "8",
                "--random",
                huge,
                "--out",
                dir.to_str().unwrap(),
            ],
        ),
        &["--random", huge, "2^26"],
    );
    refused(
        &run(
            tmp.path(),
            &[
                "vectors",
                "--bits",
                "8",
                "--random",
                huge,
                "--out",
                file.to_str().unwrap(),
            ],
        ),
        &["--random", huge, "2^26"],
    );
    refused(
        &run(
            tmp.path(),
            &[
                "vectors",
                "--bits",
                "17",
                "--exhaustive",
                "--n",
                "1..1023",
                "--out",
                file.to_str().unwrap(),
            ],
        ),
        &["--n", "1023 exponents", "2^26"],
    );
    assert!(!dir.exists() && !file.exists());
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
}

/// Item 4: a request beyond the free space of the output's file system is refused up front,
/// naming the flag and the path (the check `gen` and `vectors` make before writing).
#[test]
fn an_output_beyond_the_free_space_is_refused() {
    use schlick_rtl::verify::vectors;
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("not/yet/v.txt");
    let free = schlick_rtl::fsutil::free_bytes(&target).unwrap();
    assert!(free > 0);
    vectors::check_room("--out", &target, 1000).unwrap();
    let e = vectors::check_room("--out", &target, free.saturating_mul(2).max(u64::MAX / 2))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--out") && e.contains("not/yet/v.txt") && e.contains("GB are free"),
        "{e}"
    );
    assert!(!tmp.path().join("not").exists());
}

/// Reproduces item 7: re-running `gen` into an old folder left the files of the earlier
/// design (`u8_core.v` of an AXI4-Stream `--top u8`). Now only the current design's files
/// remain, and files the user put there are kept.
#[test]
fn gen_into_an_old_folder_leaves_only_the_current_design() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out");
    let d = dir.to_str().unwrap();
    let generate = |extra: &[&str]| {
        let mut args = vec!["gen", "--bits", "7", "--out", d];
        args.extend(extra);
        ok(&run(tmp.path(), &args), "gen");
    };
    generate(&["--top", "u8", "--interface", "axis"]);
    assert!(dir.join("u8_core.v").exists());
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    std::fs::write(dir.join("my_tweak.v"), "// mine").unwrap();
    let files = |dir: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    for extra in [&["--top", "u8"][..], &[][..]] {
        generate(extra);
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
        let top = manifest["top"].as_str().unwrap();
        for name in files(&dir) {
            assert!(
                name.starts_with(top)
                    || name.starts_with(&format!("tb_{top}"))
                    || name.starts_with(&format!("test_{top}"))
                    || name.starts_with("vectors")
                    || [
                        "Makefile",
                        "cocotb.mk",
                        "manifest.json",
                        "notes.txt",
                        "my_tweak.v"
                    ]
                    .contains(&name.as_str()),
                "a stale file {name} beside the design {top}: {:?}",
                files(&dir)
            );
        }
        assert!(!dir.join("u8_core.v").exists());
    }
    assert!(!dir.join("u8.v").exists() && !dir.join("tb_u8.v").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(dir.join("my_tweak.v").exists());
}

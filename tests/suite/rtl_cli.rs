//! The `gen`, `vectors` and `cosim` commands: byte-identical output, atomic files, one-line
//! errors with exit status 2 (a missing simulator included).

use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c.env(
        "SCHLICK_BUILD_DIR",
        concat!(env!("CARGO_MANIFEST_DIR"), "/build"),
    );
    c
}

#[test]
fn gen_writes_verilog_vectors_and_manifest_byte_identically() {
    let dir = tempfile::tempdir().unwrap();
    let mut outputs = Vec::new();
    for run in ["a", "b"] {
        let out = dir.path().join(run);
        let st = bin()
            .args(["gen", "--bits", "10", "--form", "printed", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(st.success());
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (
                    e.file_name().to_string_lossy().to_string(),
                    std::fs::read(e.path()).unwrap(),
                )
            })
            .collect();
        files.sort();
        outputs.push(files);
    }
    assert_eq!(outputs[0], outputs[1]);
    let names: Vec<&str> = outputs[0].iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "Makefile",
            "cocotb.mk",
            "manifest.json",
            "schlick_unit.core",
            "schlick_unit.v",
            "schlick_unit_lzc.v",
            "schlick_unit_recip_rom.v",
            "tb_schlick_unit.v",
            "test_schlick_unit.py",
            "vectors.txt",
            "vectors_c.memh",
            "vectors_coef.memh",
            "vectors_n.memh",
            "vectors_out.memh",
        ]
    );
    let manifest: serde_json::Value = serde_json::from_slice(&outputs[0][2].1).unwrap();
    assert!(manifest["latency_cycles"].as_u64().unwrap() >= 11);
    assert!(manifest["vectors"]["count"].as_u64().unwrap() > 100);
    let vectors = String::from_utf8(outputs[0][9].1.clone()).unwrap();
    assert!(vectors.starts_with("# schlick-rtl-vectors v3 hash="));
    assert!(vectors.lines().next().unwrap().contains("form=printed"));
}

#[test]
fn gen_with_a_constant_coefficient_has_no_coef_port() {
    let dir = tempfile::tempdir().unwrap();
    let st = bin()
        .args([
            "gen",
            "--bits",
            "8",
            "--coef",
            "const",
            "--coef-value",
            "2.5",
            "--out",
        ])
        .arg(dir.path())
        .status()
        .unwrap();
    assert!(st.success());
    let top = std::fs::read_to_string(dir.path().join("schlick_unit.v")).unwrap();
    let code = schlick_rtl::rtl::strip_comments(&top);
    assert!(!code.contains("coef_in"));
    assert!(top.contains("COEF_CONST"));
}

#[test]
fn vectors_are_byte_identical_and_hold_every_stage() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.txt");
    let b = dir.path().join("b.txt");
    for p in [&a, &b] {
        let st = bin()
            .args([
                "vectors",
                "--bits",
                "8",
                "--exhaustive",
                "--n",
                "1,2,1023",
                "--out",
            ])
            .arg(p)
            .status()
            .unwrap();
        assert!(st.success());
    }
    let ta = std::fs::read(&a).unwrap();
    assert_eq!(ta, std::fs::read(&b).unwrap());
    let text = String::from_utf8(ta).unwrap();
    assert_eq!(text.lines().count(), 1 + 3 * 257);
    let header = text.lines().next().unwrap();
    assert!(header.contains("count=771"));
    // The registers of the schedule have their columns, from the first level to the output.
    assert!(header.contains(",p1_"), "{header}");
    assert!(
        header.contains(",out:UQ"),
        "the output's column is `out`: {header}"
    );
    assert!(header.contains("variant=n=port,coef=port"));
}

fn one_line_exit_2(args: &[&str], path: Option<&str>, needle: &str) {
    let mut c = bin();
    c.args(args);
    if let Some(p) = path {
        c.env("PATH", p);
    }
    let out = c.output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn bad_input_gets_one_line_and_exit_2() {
    // Outputs go to a fresh folder: a fixed path under the system's temporary folder may
    // already be a folder on the machine, and the output check would then speak first.
    let dir = tempfile::tempdir().unwrap();
    let vec_out = dir.path().join("v.csv");
    let vec_out = vec_out.to_str().unwrap();
    let gen_out = dir.path().join("rtl");
    let gen_out = gen_out.to_str().unwrap();
    one_line_exit_2(
        &["cosim", "--bits", "12", "--hard"],
        Some("/nonexistent"),
        "--sim",
    );
    one_line_exit_2(
        &["cosim", "--bits", "12", "--sim", "icarus"],
        Some("/nonexistent"),
        "iverilog",
    );
    one_line_exit_2(&["cosim", "--bits", "40"], None, "--bits");
    one_line_exit_2(
        &["vectors", "--bits", "24", "--exhaustive", "--out", vec_out],
        None,
        "--exhaustive",
    );
    one_line_exit_2(&["cosim", "--sim", "modelsim"], None, "--sim");
    one_line_exit_2(
        &[
            "gen",
            "--bits",
            "8",
            "--coef",
            "const",
            "--coef-value",
            "1e9",
            "--out",
            gen_out,
        ],
        None,
        "--coef-value",
    );
    one_line_exit_2(
        &[
            "vectors",
            "--bits",
            "8",
            "--exhaustive",
            "--n",
            "0",
            "--out",
            vec_out,
        ],
        None,
        "--n",
    );
}

#[test]
fn cosim_command_ends_with_the_summary_line() {
    let out = bin()
        .args([
            "cosim",
            "--bits",
            "8",
            "--exhaustive",
            "--n",
            "1,1023",
            "--jobs",
            "1",
            "--cxx-opt",
            "-O1",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(text.lines().last().unwrap(), "514 passed, 0 failed");
    assert!(text.contains("vectors/s"));
}

#[test]
fn vectors_of_another_configuration_are_refused_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("v8.txt");
    let st = bin()
        .args(["vectors", "--bits", "8", "--hard", "--out"])
        .arg(&p)
        .status()
        .unwrap();
    assert!(st.success());
    let out = bin()
        .args(["cosim", "--bits", "9", "--cxx-opt", "-O0", "--vectors"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--bits: 9") && err.contains("8, the value in the header"),
        "{err}"
    );
}

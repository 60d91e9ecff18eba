//! The verification kit `gen` writes: the self-checking Verilog testbench passes standalone
//! under Icarus and fails on a corrupted expected value; the cocotb test passes (and fails on
//! corruption); the AXI4-Stream wrapper passes with random backpressure, and a wrapper that
//! ignores backpressure fails; two tops coexist; `cosim --rtl`, `--trace` and `--junit`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"));
    c.current_dir(ROOT);
    c.env(
        "SCHLICK_BUILD_DIR",
        concat!(env!("CARGO_MANIFEST_DIR"), "/build"),
    );
    c
}

fn ok(out: Output, what: &str) -> String {
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{what}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

fn generate(dir: &Path, extra: &[&str]) {
    let mut c = bin();
    c.args(["gen", "--out"]).arg(dir).args(extra);
    ok(c.output().unwrap(), "gen");
}

fn make(dir: &Path, target: &str) -> Output {
    let venv = PathBuf::from(ROOT).join("build/venv/bin");
    assert!(
        venv.join("cocotb-config").is_file(),
        "cocotb is missing: scripts/install-tools.sh installs it into build/venv"
    );
    let path = format!(
        "{}:{}",
        venv.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("make")
        .args(["-s", target])
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .unwrap()
}

/// The last `N passed, M failed` in the output (wherever it sits on its line).
fn summary(text: &str) -> String {
    text.lines()
        .rev()
        .find_map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            let i = t
                .windows(4)
                .position(|w| w[1] == "passed," && w[3] == "failed")?;
            Some(format!("{} passed, {} failed", t[i], t[i + 2]))
        })
        .unwrap_or_default()
}

/// Replaces the value on line `index` (after the comment) of a memh file.
fn corrupt(path: &Path, index: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let v = u128::from_str_radix(&lines[index + 1], 16).unwrap();
    let width = lines[index + 1].len();
    lines[index + 1] = format!("{:0width$x}", v ^ 1);
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn generated_testbench_and_cocotb_test_pass_standalone_and_fail_on_corruption() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("kit");
    generate(&dir, &["--bits", "8", "--exhaustive", "--n", "1,7,1023"]);
    let count = 3 * 257;
    let want = format!("{count} passed, 0 failed");
    let out = make(&dir, "icarus");
    let text = ok(out, "make icarus");
    assert_eq!(summary(&text), want, "{text}");
    let out = make(&dir, "cocotb");
    let text = ok(out, "make cocotb");
    assert_eq!(summary(&text), want, "{text}");

    corrupt(&dir.join("vectors_out.memh"), 300);
    let out = make(&dir, "icarus");
    assert!(
        !out.status.success(),
        "a corrupted expected value must fail"
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        summary(&text),
        format!("{} passed, 1 failed", count - 1),
        "{text}"
    );
    assert!(text.contains("MISMATCH at vector 300"), "{text}");
    let out = make(&dir, "cocotb");
    assert!(!out.status.success(), "the cocotb test must fail too");
    assert_eq!(
        summary(&String::from_utf8_lossy(&out.stdout)),
        format!("{} passed, 1 failed", count - 1)
    );
}

fn cosim(args: &[&str]) -> Output {
    bin().arg("cosim").args(args).output().unwrap()
}

#[test]
fn axi_stream_wrapper_passes_random_backpressure_and_a_broken_one_fails() {
    let base = [
        "--bits",
        "10",
        "--interface",
        "axis",
        "--top",
        "lobe10",
        "--sim",
        "icarus",
    ];
    for (stalls, bubbles, seed) in [
        ("0.5", "0.3", "1"),
        ("0.9", "0.0", "2"),
        ("0.0", "0.0", "3"),
    ] {
        let mut args = base.to_vec();
        args.extend([
            "--random",
            "2000",
            "--stalls",
            stalls,
            "--bubbles",
            bubbles,
            "--seed",
            seed,
        ]);
        let text = ok(cosim(&args), "axis cosim");
        assert!(text.trim_end().ends_with(" passed, 0 failed"), "{text}");
    }
    // A wrapper that ignores backpressure (the pipeline always enabled) loses results.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("axis");
    generate(
        &dir,
        &["--bits", "10", "--interface", "axis", "--top", "lobe10"],
    );
    let wrapper = dir.join("lobe10.v");
    let text = std::fs::read_to_string(&wrapper).unwrap();
    let broken = text.replace(
        "wire ce = !core_valid || (skid_count != 2'd2);",
        "wire ce = 1'b1;",
    );
    assert_ne!(text, broken);
    std::fs::write(&wrapper, broken).unwrap();
    let mut args = base.to_vec();
    args.extend(["--rtl", dir.to_str().unwrap(), "--stalls", "0.5"]);
    let out = cosim(&args);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("never came out") || text.contains("MISMATCH"),
        "{text}"
    );
}

#[test]
fn two_tops_lint_clean_and_coexist_in_one_design() {
    let tmp = tempfile::tempdir().unwrap();
    let mut all = Vec::new();
    for (bits, top, interface) in [("8", "lobe_a", "pipeline"), ("12", "lobe_b", "axis")] {
        let dir = tmp.path().join(top);
        generate(
            &dir,
            &["--bits", bits, "--top", top, "--interface", interface],
        );
        let sources: Vec<PathBuf> = schlick_rtl::verify::kit::design_sources(&dir).unwrap();
        assert!(
            sources
                .iter()
                .all(|p| { p.file_name().unwrap().to_string_lossy().starts_with(top) })
        );
        let out = Command::new("verilator")
            .args(["--lint-only", "-Wall", "--top-module", top])
            .args(&sources)
            .output()
            .unwrap();
        assert!(
            out.status.success() && out.stderr.is_empty(),
            "{top}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        all.extend(sources);
    }
    // Both in one compilation: no module name collides.
    let out = Command::new("iverilog")
        .args(["-g2005", "-o", "/dev/null"])
        .args(&all)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn cosim_of_an_edited_copy_with_trace_and_junit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("copy");
    generate(&dir, &["--bits", "8"]);
    // The user's edit: one more register stage on the output (latency + 1).
    let top = dir.join("schlick_unit.v");
    let text = std::fs::read_to_string(&top).unwrap();
    let msb = out_width(&dir) - 1;
    // The registers the two output assignments read (`p<latency>_valid`, `p<latency>_out`).
    let source = |port: &str| {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(&format!("assign {port} = ")))
            .and_then(|r| r.strip_suffix(';'))
            .unwrap_or_else(|| panic!("an assignment to {port}"))
            .to_string()
    };
    let (valid, out) = (source("out_valid"), source("out"));
    let edited = text
        .replace(
            &format!("    assign out_valid = {valid};"),
            &format!(
                "    reg late_valid;\n    always @(posedge clk) if (rst) late_valid <= 1'b0; \
                 else if (ce) late_valid <= {valid};\n    assign out_valid = late_valid;"
            ),
        )
        .replace(
            &format!("    assign out = {out};"),
            &format!(
                "    reg [{msb}:0] late_out;\n    always @(posedge clk) if (ce) late_out <= {out};\n    \
                 assign out = late_out;"
            ),
        );
    assert_ne!(text, edited, "the edit applies");
    std::fs::write(&top, edited).unwrap();
    let trace = tmp.path().join("run.vcd");
    let junit = tmp.path().join("junit.xml");
    let out = cosim(&[
        "--bits",
        "8",
        "--sim",
        "icarus",
        "--rtl",
        dir.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    let text = ok(out, "cosim --rtl");
    assert!(text.trim_end().ends_with(" passed, 0 failed"), "{text}");
    assert!(
        std::fs::read_to_string(&trace)
            .unwrap()
            .contains("$enddefinitions")
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<testcase") && !xml.contains("<failure"),
        "{xml}"
    );

    // A real bug in the copy fails, and the JUnit report says so.
    let text = std::fs::read_to_string(&top).unwrap();
    std::fs::write(
        &top,
        text.replace("assign out = late_out;", "assign out = late_out ^ 1'b1;"),
    )
    .unwrap();
    let out = cosim(&[
        "--bits",
        "8",
        "--sim",
        "icarus",
        "--rtl",
        dir.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        std::fs::read_to_string(&junit)
            .unwrap()
            .contains("<failure")
    );
}

fn out_width(dir: &Path) -> u64 {
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    manifest["formats"]["out"]["width"].as_u64().unwrap()
}

#[test]
fn verilator_writes_an_fst_of_the_failure_window() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("v.txt");
    let mut c = bin();
    c.args(["vectors", "--bits", "7", "--out"]).arg(&good);
    ok(c.output().unwrap(), "vectors");
    // One expected output off by one code: the file's fault, refused before any build.
    let text = std::fs::read_to_string(&good).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cols: Vec<String> = lines[40].split(' ').map(str::to_string).collect();
    let last = cols.last_mut().unwrap();
    *last = format!("{:x}", u128::from_str_radix(last, 16).unwrap() ^ 1);
    lines[40] = cols.join(" ");
    let bad = tmp.path().join("bad.txt");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let fst = tmp.path().join("fail.fst");
    let junit = tmp.path().join("junit.xml");
    let out = cosim(&[
        "--vectors",
        bad.to_str().unwrap(),
        "--cxx-opt",
        "-O0",
        "--trace",
        fst.to_str().unwrap(),
        "--junit",
        junit.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.txt:41: expected out"), "{err}");
    assert!(!fst.exists() && !junit.exists());
    // The testbench's failure window, with the file check off (as a hardware mismatch shows).
    use schlick_rtl::verify::cosim::{self, CosimOptions};
    let (_, dp) = schlick_rtl::verify::vectors::check_structure(&bad).unwrap();
    let options = CosimOptions {
        cxx_opt: "-O0".into(),
        trace: Some(fst.clone()),
        check_expected: false,
        build_dir: Path::new(ROOT).join("build/cosim"),
        ..CosimOptions::default()
    };
    let report = cosim::cosim_file(&dp, &Default::default(), &bad, &options, false).unwrap();
    let text = report.lines.join("\n");
    assert!(!report.ok());
    assert!(text.contains("MISMATCH at vector 39"), "{text}");
    assert!(text.contains("trace of cycles"), "{text}");
    assert!(std::fs::metadata(&fst).unwrap().len() > 100);
}

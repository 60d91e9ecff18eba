//! The kit's exit status counts: on the generated RTL the testbench under `vvp`, as a
//! `verilator --binary` executable, `make` (Icarus, Verilator, cocotb) and FuseSoC (`sim` on
//! Icarus and on Verilator, `lint`) all exit 0; with one bit of the RTL flipped, or a result
//! that never comes out, each exits non-zero — no grep of the log involved.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const TOP: &str = "lobe8";

fn venv_bin() -> PathBuf {
    let venv = PathBuf::from(ROOT).join("build/venv/bin");
    for tool in ["cocotb-config", "fusesoc"] {
        assert!(
            venv.join(tool).is_file(),
            "{tool} is missing: scripts/install-tools.sh installs it into build/venv"
        );
    }
    venv
}

/// A command run in `dir` with build/venv first on the PATH.
fn tool(program: &str, dir: &Path) -> Command {
    let path = format!(
        "{}:{}",
        venv_bin().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut c = Command::new(program);
    c.current_dir(dir).env("PATH", path);
    c
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn passes(out: Output, what: &str, want: &str) {
    let t = text(&out);
    assert!(out.status.success(), "{what} must exit 0: {t}");
    assert!(t.contains(want), "{what}: no `{want}` in {t}");
}

fn fails(out: Output, what: &str, want: &str) {
    let t = text(&out);
    assert!(!out.status.success(), "{what} must exit non-zero: {t}");
    assert!(t.contains(want), "{what}: no `{want}` in {t}");
}

/// A kit of 2 × 257 vectors at W = 8.
fn generate(dir: &Path) -> usize {
    let out = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args([
            "gen",
            "--bits",
            "8",
            "--exhaustive",
            "--n",
            "1,1023",
            "--top",
            TOP,
        ])
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "gen: {}", text(&out));
    514
}

/// Edits the top module's output assignment `assign out = X;` into `assign out = f(X);`.
fn edit_output(dir: &Path, f: impl Fn(&str) -> String) {
    let path = dir.join(format!("{TOP}.v"));
    let rtl = std::fs::read_to_string(&path).unwrap();
    let line = rtl
        .lines()
        .find(|l| l.trim_start().starts_with("assign out = "))
        .expect("an assignment to out")
        .to_string();
    let source = line
        .trim()
        .strip_prefix("assign out = ")
        .and_then(|r| r.strip_suffix(';'))
        .unwrap();
    let edited = rtl.replace(&line, &format!("    assign out = {};", f(source)));
    assert_ne!(rtl, edited);
    std::fs::write(&path, edited).unwrap();
}

fn vvp(dir: &Path) -> Output {
    let tb = format!("tb_{TOP}");
    let mut build = tool("iverilog", dir);
    build.args(["-g2005", "-s", &tb, "-o", "tb.vvp", &format!("{tb}.v")]);
    for f in ["_lzc.v", "_recip_rom.v", ".v"] {
        build.arg(format!("{TOP}{f}"));
    }
    let out = build.output().unwrap();
    assert!(out.status.success(), "iverilog: {}", text(&out));
    tool("vvp", dir).args(["-n", "tb.vvp"]).output().unwrap()
}

fn fusesoc(dir: &Path, target: &str, tool_name: Option<&str>) -> Output {
    let vlnv = format!("schlick-rtl:generated:{TOP}:{}", env!("CARGO_PKG_VERSION"));
    let mut c = tool("fusesoc", dir);
    c.args(["--cores-root", ".", "run", "--target", target]);
    if let Some(t) = tool_name {
        c.args(["--tool", t]);
    }
    c.arg(vlnv).output().unwrap()
}

/// A copy of a kit folder (its files).
fn copy_kit(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

#[test]
fn the_exit_status_counts_in_every_flow() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("kit");
    let count = generate(&dir);
    let clean = format!("{count} passed, 0 failed");
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["kit"]["fusesoc_core"], format!("{TOP}.core"));
    // The Makefile and the core build Verilator as the kit's runner does, workarounds included.
    let options = schlick_rtl::eda::simulator::Verilator::testbench("", "").options();
    assert!(options.iter().any(|o| o == "-fno-const-bit-op-tree"));
    let makefile = std::fs::read_to_string(dir.join("Makefile")).unwrap();
    assert!(
        makefile.contains(&format!("--binary {}", options.join(" "))),
        "{makefile}"
    );
    let core = std::fs::read_to_string(dir.join(format!("{TOP}.core"))).unwrap();
    assert!(
        core.contains(&format!("[{}]", options.join(", "))),
        "{core}"
    );
    // One bit of the RTL flipped (the output's least significant bit), in a copy.
    let flipped = tmp.path().join("flipped");
    copy_kit(&dir, &flipped);
    edit_output(&flipped, |x| format!("{x} ^ 1'b1"));
    let broken = format!("0 passed, {count} failed");

    // The two Verilator builds dominate: FuseSoC's of the clean kit (in its own copy, so two
    // FuseSoC runs never share a build folder) runs beside everything else.
    let verilator_dir = tmp.path().join("verilator");
    copy_kit(&dir, &verilator_dir);
    let want = clean.clone();
    let fusesoc_verilator = std::thread::spawn(move || {
        passes(
            fusesoc(&verilator_dir, "sim", Some("verilator")),
            "fusesoc sim --tool verilator",
            &want,
        );
        // FuseSoC's Verilator build is a `verilator --binary` executable: run it alone.
        let exe = verilator_dir.join(format!(
            "build/schlick-rtl_generated_{TOP}_{}/sim-verilator/Vtb_{TOP}",
            env!("CARGO_PKG_VERSION")
        ));
        passes(
            tool(exe.to_str().unwrap(), exe.parent().unwrap())
                .output()
                .unwrap(),
            "the verilator --binary executable",
            &want,
        );
    });

    // The clean RTL: every flow exits 0.
    passes(vvp(&dir), "vvp", &clean);
    let make = |d: &Path, target: &str| tool("make", d).args(["-s", target]).output().unwrap();
    passes(make(&dir, "icarus"), "make icarus", &clean);
    passes(make(&dir, "cocotb"), "make cocotb", &clean);
    passes(fusesoc(&dir, "sim", None), "fusesoc sim (icarus)", &clean);
    passes(fusesoc(&dir, "lint", None), "fusesoc lint", "");

    // The flipped bit: every flow fails.
    fails(vvp(&flipped), "vvp, a flipped bit", &broken);
    fails(
        make(&flipped, "icarus"),
        "make icarus, a flipped bit",
        &broken,
    );
    fails(
        make(&flipped, "cocotb"),
        "make cocotb, a flipped bit",
        &broken,
    );
    fails(
        fusesoc(&flipped, "sim", None),
        "fusesoc sim, a flipped bit",
        &broken,
    );
    fails(
        make(&flipped, "verilator"),
        "make verilator, a flipped bit",
        &broken,
    );
    let exe = flipped.join(format!("obj_dir/tb_{TOP}"));
    fails(
        tool(exe.to_str().unwrap(), &flipped).output().unwrap(),
        "the verilator --binary executable, a flipped bit",
        &broken,
    );
    fusesoc_verilator.join().expect("the FuseSoC Verilator run");

    // A result that never comes out (out_valid never high): the watchdog ends the run, failed.
    let tb = tmp.path().join("silent");
    generate(&tb);
    let path = tb.join(format!("{TOP}.v"));
    let rtl = std::fs::read_to_string(&path).unwrap();
    let line = rtl
        .lines()
        .find(|l| l.trim_start().starts_with("assign out_valid = "))
        .unwrap()
        .to_string();
    std::fs::write(&path, rtl.replace(&line, "    assign out_valid = 1'b0;")).unwrap();
    fails(
        vvp(&tb),
        "vvp, no result",
        &format!("{count} of {count} results never came out"),
    );
}

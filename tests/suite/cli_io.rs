//! The command line under bad files and I/O trouble: one vectors-file checker for both
//! simulators (exit 2 before any simulator runs), I/O errors that name the path with exit 2
//! and leave nothing behind, file modes that follow the umask, and `--json` on gen, vectors,
//! cosim and render.

use schlick_rtl::verify::vectors;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c.env(
        "SCHLICK_BUILD_DIR",
        concat!(env!("CARGO_MANIFEST_DIR"), "/build"),
    );
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

/// Exit status 2, exactly one stderr line containing every `needle`, nothing on stdout.
fn refused(out: &Output, needles: &[&str]) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    err
}

fn write_vectors(path: &Path, bits: &str) {
    let out = run(&[
        "vectors",
        "--bits",
        bits,
        "--hard",
        "--out",
        path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Variants of a good vectors file, each broken one way: (what, text).
fn corruptions(good: &str) -> Vec<(&'static str, String)> {
    let lines: Vec<&str> = good.lines().collect();
    let join = |ls: &[&str]| ls.join("\n") + "\n";
    let mut bad_hex: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    bad_hex[3] = bad_hex[3].replacen(' ', " zz", 1);
    let mut short: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    short[5] = short[5].rsplit_once(' ').unwrap().0.to_string();
    let mut wide: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    wide[2] = format!(
        "{}{}",
        "f".repeat(10),
        &wide[2][wide[2].find(' ').unwrap()..]
    );
    vec![
        (
            "truncated on a line boundary",
            join(&lines[..lines.len() - 7]),
        ),
        ("cut inside a line", good[..good.len() - 3].to_string()),
        ("not hex", bad_hex.join("\n") + "\n"),
        ("a value missing", short.join("\n") + "\n"),
        ("a value wider than its column", wide.join("\n") + "\n"),
        ("another hash", good.replacen("hash=", "hash=0", 1)),
        ("no format line", join(&lines[1..])),
        (
            "a header count too large",
            good.replacen(" count=", " count=1", 1),
        ),
    ]
}

#[test]
fn the_vectors_checker_passes_a_good_file_and_fails_every_corruption() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.txt");
    write_vectors(&good, "8");
    let (header, dp) = vectors::check_file(&good).expect("a good file passes");
    assert_eq!(header.config.bits, 8);
    assert_eq!(header.hash, dp.hash);
    let text = std::fs::read_to_string(&good).unwrap();
    for (what, bad) in corruptions(&text) {
        let p = dir.path().join("bad.txt");
        std::fs::write(&p, bad).unwrap();
        let e = vectors::check_file(&p).expect_err(what);
        assert!(e.field.contains("bad.txt"), "{what}: {e}");
    }
}

#[test]
fn a_bad_vectors_file_is_refused_with_exit_2_on_both_simulators() {
    let dir = tempfile::tempdir().unwrap();
    let v8 = dir.path().join("v8.txt");
    write_vectors(&v8, "8");
    let text = std::fs::read_to_string(&v8).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let truncated = dir.path().join("truncated.txt");
    std::fs::write(&truncated, lines[..lines.len() - 1].join("\n") + "\n").unwrap();
    let missing = dir.path().join("missing.txt");
    for sim in ["icarus", "verilator"] {
        // Another width than the flag says: both values named.
        let out = run(&[
            "cosim",
            "--sim",
            sim,
            "--bits",
            "10",
            "--vectors",
            v8.to_str().unwrap(),
        ]);
        refused(&out, &["--bits: 10", "8, the value in the header"]);
        let out = run(&[
            "cosim",
            "--sim",
            sim,
            "--vectors",
            truncated.to_str().unwrap(),
        ]);
        refused(&out, &["truncated.txt", "count="]);
        let out = run(&[
            "cosim",
            "--sim",
            sim,
            "--vectors",
            missing.to_str().unwrap(),
        ]);
        refused(&out, &["missing.txt"]);
    }
    // The good file needs no --bits: its header gives the configuration.
    let out = run(&[
        "cosim",
        "--sim",
        "icarus",
        "--vectors",
        v8.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let count = lines.len() - 1;
    assert_eq!(
        stdout.lines().last().unwrap(),
        format!("{count} passed, 0 failed")
    );
}

#[test]
fn io_errors_name_the_path_exit_2_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"keep").unwrap();
    let err = refused(
        &run(&["gen", "--bits", "8", "--out", file.to_str().unwrap()]),
        &["a-file"],
    );
    assert!(!err.contains("os error 17"), "{err}");
    assert_eq!(std::fs::read(&file).unwrap(), b"keep");
    let err = refused(
        &run(&["gen", "--bits", "8", "--out", "/proc/schlick-x/out"]),
        &["/proc/schlick-x/out"],
    );
    assert!(err.contains("cannot create directory"), "{err}");
    let err = refused(
        &run(&["vectors", "--bits", "8", "--out", "/proc/schlick-x"]),
        &["/proc/schlick-x"],
    );
    assert!(
        !err.contains(".tmp"),
        "names the file asked for, not a temporary: {err}"
    );
    refused(
        &run(&[
            "cosim",
            "--bits",
            "8",
            "--sim",
            "icarus",
            "--rtl",
            "/proc/schlick-x",
        ]),
        &["cannot read /proc/schlick-x"],
    );
    // Nothing partial: the directory holding the file is untouched.
    let names: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(names, [file]);
}

fn modes_under(umask: &str, args: &str) -> Vec<(String, u32)> {
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "umask {umask} && exec \"{}\" {args} >/dev/null",
            env!("CARGO_BIN_EXE_schlick-rtl")
        ))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .unwrap();
    assert!(status.success(), "{args}");
    let mut out = Vec::new();
    let mut stack = vec![PathBuf::from(args.rsplit(' ').next().unwrap())];
    while let Some(p) = stack.pop() {
        let meta = std::fs::metadata(&p).unwrap();
        if meta.is_dir() {
            stack.extend(std::fs::read_dir(&p).unwrap().map(|e| e.unwrap().path()));
        } else {
            out.push((p.display().to_string(), meta.permissions().mode() & 0o777));
        }
    }
    out
}

#[test]
fn written_files_follow_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY_SCENE).unwrap();
    for (umask, mode) in [("022", 0o644), ("077", 0o600), ("002", 0o664)] {
        let base = dir.path().join(umask);
        let runs = [
            format!("gen --bits 8 --out {}", base.join("gen").display()),
            format!("vectors --bits 8 --out {}", base.join("v.txt").display()),
            format!(
                "render {} --eval exact,model --bits 8,10 --out {}",
                scene.display(),
                base.join("render").display()
            ),
        ];
        for args in &runs {
            let files = modes_under(umask, args);
            assert!(!files.is_empty());
            for (path, got) in files {
                assert_eq!(got, mode, "{path} under umask {umask}: {got:o}");
            }
        }
    }
}

const TINY_SCENE: &str = r#"schema = 1
[image]
width = 24
height = 16
[camera]
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]
[[materials]]
name = "m"
n = 20
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.5
material = "m"
[strip]
crop = [8, 4, 8, 8]
"#;

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?} prints JSON only ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

#[test]
fn gen_vectors_cosim_and_render_print_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n).display().to_string();
    let g = json(&["gen", "--bits", "8", "--json", "--out", &d("gen")]);
    assert_eq!(g["config"]["bits"], 8);
    assert!(g["written"].as_array().unwrap().len() >= 10);
    let v = json(&["vectors", "--bits", "8", "--json", "--out", &d("v.txt")]);
    assert_eq!(v["count"].as_u64().unwrap() as usize + 1, {
        std::fs::read_to_string(d("v.txt")).unwrap().lines().count()
    });
    let c = json(&["cosim", "--bits", "6", "--sim", "icarus", "--json"]);
    assert_eq!(c["ok"], true);
    assert_eq!(c["failed"], 0);
    assert!(c["passed"].as_u64().unwrap() > 100);
    std::fs::write(d("tiny.toml"), TINY_SCENE).unwrap();
    let r = json(&[
        "render",
        &d("tiny.toml"),
        "--eval",
        "exact,model",
        "--json",
        "--out",
        &d("r"),
    ]);
    assert_eq!(r["width"], 24);
    assert_eq!(r["widths"][0]["bits"], 12);
}

#[test]
fn render_replaces_every_file_of_an_earlier_run() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tiny.toml");
    std::fs::write(&scene, TINY_SCENE).unwrap();
    let out = dir.path().join("r");
    let render = |extra: &[&str]| {
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    render(&["--eval", "exact,model", "--bits", "8,10"]);
    assert!(out.join("strip.png").exists() && out.join("w08/model.png").exists());
    render(&["--eval", "model", "--size", "12x8"]);
    let mut left: Vec<String> = walk(&out);
    left.sort();
    assert_eq!(
        left,
        ["error_model_vs_exact.png", "model.png", "summary.json"]
    );
}

fn walk(root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(path.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
    out
}

#[test]
fn messages_name_the_field_once_in_plain_words() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            TINY_SCENE.replacen(
                "type = \"directional\"",
                "type = \"directional\"\nlight = 3",
                1,
            ),
            "lights[0].light: unknown field; this table takes one of direction",
        ),
        (
            TINY_SCENE.replacen("width = 24", "width = 24\nwidth = 9", 1),
            "image.width: given twice",
        ),
        (
            TINY_SCENE.replacen("[camera]", "[camera", 1),
            "syntax error: unclosed table",
        ),
    ];
    for (text, want) in cases {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, text).unwrap();
        let out = run(&[
            "render",
            p.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ]);
        let err = refused(&out, &[want]);
        assert!(
            !err.contains("(legal:"),
            "a problem, not a bad value: {err}"
        );
        let field = want.split(':').next().unwrap();
        assert_eq!(err.matches(field).count(), 1, "the field once: {err}");
        assert!(!dir.path().join("o").exists());
    }
    // Not a number and out of range: the same legal range.
    let a = refused(
        &run(&[
            "eval",
            "--c",
            "0.5",
            "--n",
            "3",
            "--override",
            "table_bits=abc",
        ]),
        &["1..=12"],
    );
    let b = refused(
        &run(&[
            "eval",
            "--c",
            "0.5",
            "--n",
            "3",
            "--override",
            "table_bits=30",
        ]),
        &["1..=12"],
    );
    assert_eq!(a.replace("abc", "30"), b);
}

#[test]
fn cosim_builds_in_the_cache_not_where_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let home = dir.path().join("home");
    let work = dir.path().join("work");
    std::fs::create_dir_all(&work).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args(["cosim", "--bits", "6", "--sim", "icarus"])
        .current_dir(&work)
        .env_remove("SCHLICK_BUILD_DIR")
        .env_remove("XDG_CACHE_HOME")
        .env("HOME", &home)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_dir(&work).unwrap().count(),
        0,
        "nothing in the working directory"
    );
    assert!(home.join(".cache/schlick-rtl/cosim").is_dir());
}

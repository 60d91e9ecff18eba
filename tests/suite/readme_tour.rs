//! The README cannot go stale: every command of its tour (the `$ …` lines of its ```console
//! blocks) runs, in order, in a scratch folder, and every other line of a block must appear in
//! that command's output; every command of its measurement table runs and every number in the
//! table's figure column must appear in its output as a number; its map names every doc in
//! docs/. The page stays a front page: at most about 150 lines.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn readme() -> String {
    std::fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap()
}

/// The tour: (command, the output lines quoted under it), in order.
fn tour(text: &str) -> Vec<(String, Vec<String>)> {
    let mut steps: Vec<(String, Vec<String>)> = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside && line.trim() == "```console";
            continue;
        }
        if !inside {
            continue;
        }
        if let Some(cmd) = line.strip_prefix("$ ") {
            steps.push((cmd.trim().to_string(), Vec::new()));
        } else if !line.trim().is_empty() {
            let step = steps
                .last_mut()
                .expect("a console block starts with a `$ ` command");
            step.1.push(line.trim().to_string());
        }
    }
    steps
}

/// The measurement table: (figure, command) per row of the table under "Headline
/// measurements".
fn table(text: &str) -> Vec<(String, String)> {
    let section = text
        .split("## Headline measurements")
        .nth(1)
        .expect("a Headline measurements section");
    let section = section.split("\n## ").next().unwrap();
    section
        .lines()
        .filter(|l| l.starts_with('|') && !l.starts_with("|---"))
        .skip(1)
        .map(|row| {
            // Cells split on `|` not escaped as `\|`.
            let cells: Vec<String> = row
                .replace("\\|", "\u{0}")
                .split('|')
                .map(|c| c.replace('\u{0}', "|").trim().to_string())
                .collect();
            let command = cells[3].trim_matches('`').to_string();
            assert!(
                command.starts_with("schlick-rtl "),
                "a table row without a command: {row}"
            );
            (cells[2].clone(), command)
        })
        .collect()
}

/// The numbers of a text: digit runs with their decimal point (`0.567766`, `25`, `18.11`), not
/// glued to a word (`stage25`, a hash's `e03d87`).
fn numbers(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut in_word = false;
    for c in text.chars().chain(std::iter::once(' ')) {
        if !in_word && (c.is_ascii_digit() || (c == '.' && !cur.is_empty())) {
            cur.push(c);
            continue;
        }
        if !cur.is_empty() {
            if !(c.is_alphanumeric() || c == '_') {
                out.push(cur.trim_end_matches('.').to_string());
            }
            cur.clear();
        }
        in_word = c.is_alphanumeric() || c == '_';
    }
    out
}

/// Whether `number` appears in `output` as a whole number (not inside a longer one).
fn has_number(output: &str, number: &str) -> bool {
    numbers(output).iter().any(|n| n == number)
}

struct Runner {
    dir: PathBuf,
    outputs: HashMap<String, String>,
}

impl Runner {
    fn run(&mut self, line: &str) -> String {
        if let Some(out) = self.outputs.get(line) {
            return out.clone();
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let venv = Path::new(ROOT).join("build/venv/bin");
        let mut cmd = match words[0] {
            "schlick-rtl" => Command::new(env!("CARGO_BIN_EXE_schlick-rtl")),
            "make" => Command::new("make"),
            "fusesoc" => {
                assert!(
                    venv.join("fusesoc").is_file(),
                    "fusesoc is missing: scripts/install-tools.sh installs it into build/venv"
                );
                Command::new(venv.join("fusesoc"))
            }
            other => panic!("the tour runs schlick-rtl, make and fusesoc, not {other}"),
        };
        let path = format!(
            "{}:{}",
            venv.display(),
            std::env::var("PATH").unwrap_or_default()
        );
        let out = cmd
            .args(&words[1..])
            .current_dir(&self.dir)
            .env("PATH", path)
            .env("SCHLICK_BUILD_DIR", self.dir.join("build"))
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.status.success(), "`{line}` failed: {text}");
        self.outputs.insert(line.to_string(), text.clone());
        text
    }
}

#[test]
fn the_readme_tour_runs_and_its_figures_are_current() {
    let text = readme();
    let lines = text.lines().count();
    assert!(
        lines <= 150,
        "the README is {lines} lines: a front page has about 150"
    );
    let tmp = tempfile::tempdir().unwrap();
    // The tour's relative paths: scenes/ from the repository, out/ in the scratch folder.
    std::os::unix::fs::symlink(Path::new(ROOT).join("scenes"), tmp.path().join("scenes")).unwrap();
    let mut runner = Runner {
        dir: tmp.path().to_path_buf(),
        outputs: HashMap::new(),
    };
    let steps = tour(&text);
    assert!(steps.len() >= 6, "the tour has {} commands", steps.len());
    for (cmd, quoted) in &steps {
        let out = runner.run(cmd);
        for q in quoted {
            assert!(
                out.lines().any(|l| l.contains(q.as_str())),
                "`{cmd}` no longer prints `{q}`; it prints:\n{out}"
            );
        }
    }
    let rows = table(&text);
    assert!(rows.len() >= 5, "the table has {} rows", rows.len());
    for (figure, cmd) in &rows {
        let out = runner.run(cmd);
        let wanted = numbers(figure);
        assert!(!wanted.is_empty(), "a figure without a number: {figure}");
        for n in wanted {
            assert!(
                has_number(&out, &n),
                "`{cmd}` no longer prints {n} (the README's figure: {figure}); it prints:\n{out}"
            );
        }
    }
}

#[test]
fn numbers_are_whole_numbers() {
    assert_eq!(
        numbers("0.567766 ulp (bound 0.7899)"),
        ["0.567766", "0.7899"]
    );
    assert_eq!(numbers("6.3598° against 6.7383°."), ["6.3598", "6.7383"]);
    assert!(has_number("error 0.3051 ulp", "0.3051"));
    assert!(!has_number("error 10.3051 ulp", "0.3051"));
    assert!(!has_number("latency 125", "25"));
    assert!(!has_number("stage25 p25_out", "25"));
    assert!(!has_number("hash=e03d87 25x", "87") && !has_number("25x", "25"));
    assert!(has_number("(25 cycles) n=1000", "25") && has_number("n=1000", "1000"));
}

#[test]
fn the_map_lists_every_doc() {
    let text = readme();
    let map = text
        .split("## Where to read on")
        .nth(1)
        .expect("a map of docs/");
    for entry in std::fs::read_dir(Path::new(ROOT).join("docs")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        if name.ends_with(".md") {
            assert!(
                map.contains(&format!("`docs/{name}`")),
                "the README's map of docs/ leaves out docs/{name}"
            );
        }
    }
}

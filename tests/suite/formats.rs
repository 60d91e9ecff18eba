//! The public formats hold still: the schemas in `schemas/` are the ones the types generate
//! (so a changed key without a bumped version fails here), real outputs of every subcommand
//! validate against them, the vectors file names its output `out` whatever the schedule, and
//! an older vectors file is read or refused in one line.

use crate::common;

use common::{bin, skip_without};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn repo_schemas() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas")
}

/// The schema the repository keeps for `name` at `version`.
fn schema(name: &str, version: u64) -> Value {
    let path = repo_schemas().join(format!("{name}.v{version}.schema.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run `schlick-rtl schemas --out schemas`)",
            path.display()
        )
    });
    serde_json::from_str(&text).unwrap()
}

/// Runs the binary; stdout, after asserting exit 0.
fn run(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "schlick-rtl {}: {}\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Errors of `instance` against `schema`, one line each.
fn errors(schema: &Value, instance: &Value) -> Vec<String> {
    let validator = jsonschema::validator_for(schema).expect("the schema compiles");
    validator
        .iter_errors(instance)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

/// Outputs validated so far, by format (the count the test reports).
static VALIDATED: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// Validates a JSON object that names its own format and version against the repository's
/// schema of that version.
fn validate(what: &str, instance: &Value) {
    let full = instance["format"]
        .as_str()
        .unwrap_or_else(|| panic!("{what}: no `format` key"));
    let name = full
        .strip_prefix("schlick-rtl-")
        .expect("schlick-rtl- prefix");
    let version = instance["format_version"]
        .as_u64()
        .unwrap_or_else(|| panic!("{what}: no `format_version` key"));
    let errs = errors(&schema(name, version), instance);
    assert!(
        errs.is_empty(),
        "{what} fails {name} v{version}:\n{}",
        errs.join("\n")
    );
    VALIDATED
        .lock()
        .unwrap()
        .push(format!("{what} ({name} v{version})"));
}

fn validate_stdout(args: &[&str]) {
    let v: Value = serde_json::from_str(&run(args)).unwrap();
    validate(&format!("schlick-rtl {}", args.join(" ")), &v);
}

fn validate_file(what: &str, path: &Path) {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    validate(what, &v);
}

#[test]
fn schemas_match_their_versions() {
    let dir = tempfile::tempdir().unwrap();
    let listing = run(&["schemas", "--out", dir.path().to_str().unwrap()]);
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/formats.md"))
            .unwrap();
    let mut stale = Vec::new();
    let mut count = 0;
    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        let generated = std::fs::read_to_string(&path).unwrap();
        let kept = std::fs::read_to_string(repo_schemas().join(&file)).unwrap_or_default();
        count += 1;
        assert!(
            docs.contains(&format!("`schemas/{file}`")),
            "docs/formats.md does not list schemas/{file}"
        );
        if generated != kept {
            let (name, version) = file.split_once(".v").unwrap();
            stale.push(format!(
                "{name}: the schema its type generates differs from schemas/{file}{}; \
                 a changed format needs a new version: bump {name}'s VERSION, run \
                 `schlick-rtl schemas --out schemas`, list the change in CHANGELOG.md",
                if kept.is_empty() {
                    format!(
                        " (no such file: version {} is new)",
                        version.trim_end_matches(".schema.json")
                    )
                } else {
                    String::new()
                }
            ));
        }
    }
    assert!(count >= 19, "every public format has a schema:\n{listing}");
    assert!(stale.is_empty(), "{}", stale.join("\n"));
}

#[test]
fn the_schema_check_fails_on_a_renamed_key() {
    // The validator is strict: a key renamed in an output (as a changed type would write it)
    // fails the schema of the version it claims.
    let mut v: Value = serde_json::from_str(&run(&[
        "eval", "--bits", "8", "--c", "0.9", "--n", "10", "--json",
    ]))
    .unwrap();
    assert!(errors(&schema("eval", 1), &v).is_empty());
    let out = v.as_object_mut().unwrap().remove("out_hex").unwrap();
    v["output_hex"] = out;
    let errs = errors(&schema("eval", 1), &v);
    assert!(
        errs.iter().any(|e| e.contains("output_hex")) && errs.iter().any(|e| e.contains("out_hex")),
        "{errs:?}"
    );
}

#[test]
fn every_subcommand_output_validates() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    validate_stdout(&["eval", "--bits", "8", "--c", "0.9", "--n", "10", "--json"]);
    validate_stdout(&[
        "eval", "--bits", "10", "--output", "binary16", "--c", "1", "--n", "1", "--json",
    ]);
    validate_stdout(&["check", "--bits", "8", "--exhaustive", "--json"]);
    validate_stdout(&["coef", "--n", "1,10,100", "--json"]);
    validate_stdout(&["coef", "--bits", "8", "--n", "1,10", "--json"]);
    validate_stdout(&["compare", "--n", "10,100", "--json"]);
    validate_stdout(&["compare", "--phong-n", "20", "--json"]);
    validate_stdout(&[
        "vectors",
        "--bits",
        "8",
        "--hard",
        "--out",
        &d("v.txt"),
        "--json",
    ]);
    validate_stdout(&["gen", "--bits", "8", "--hard", "--out", &d("gen"), "--json"]);
    validate_file("gen's manifest.json", &dir.path().join("gen/manifest.json"));
    validate_stdout(&[
        "gen",
        "--bits",
        "8",
        "--hard",
        "--interface",
        "axis",
        "--coef",
        "const",
        "--out",
        &d("axis"),
        "--json",
    ]);
    validate_file(
        "gen --interface axis's manifest.json",
        &dir.path().join("axis/manifest.json"),
    );
    validate_stdout(&[
        "sweep",
        "--bits",
        "6",
        "--designs",
        "unit",
        "--out",
        &d("sweep"),
        "--json",
    ]);
    validate_file("sweep.json", &dir.path().join("sweep/sweep.json"));
    sweep_csv_validates(&dir.path().join("sweep/sweep.csv"));
    validate_stdout(&[
        "sweep",
        "--bits",
        "6,7",
        "--designs",
        "unit",
        "--out",
        &d("sweep"),
        "--plan",
        &d("plan.txt"),
        "--json",
    ]);
    // The plan's one job (W = 7's accuracy), so that the collect finds nothing missing.
    validate_stdout(&[
        "sweep-job",
        "--bits",
        "7",
        "--job",
        "accuracy",
        "--cache-dir",
        &d("sweep/cache"),
        "--json",
    ]);
    validate_stdout(&[
        "sweep",
        "--bits",
        "6,7",
        "--designs",
        "unit",
        "--out",
        &d("sweep"),
        "--collect",
        "--json",
    ]);
    vectors_header_validates(&dir.path().join("v.txt"));
    if !skip_without(
        &["iverilog", "vvp"],
        "cosim --json and --junit against their schemas",
    ) {
        validate_stdout(&[
            "cosim",
            "--bits",
            "8",
            "--hard",
            "--sim",
            "icarus",
            "--junit",
            &d("junit.xml"),
            "--json",
        ]);
        junit_matches_its_template(&dir.path().join("junit.xml"));
    }
    if !skip_without(&["yosys"], "synth --json against its schema") {
        validate_stdout(&["synth", "--bits", "6", "--target", "gates", "--json"]);
    }
    if !skip_without(&["verilator"], "render --json against its schema") {
        let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/single.toml");
        validate_stdout(&[
            "render",
            scene.to_str().unwrap(),
            "--bits",
            "8",
            "--eval",
            "exact,model",
            "--size",
            "16x12",
            "--out",
            &d("render"),
            "--json",
        ]);
        validate_file(
            "render's summary.json",
            &dir.path().join("render/summary.json"),
        );
    }
    let done = VALIDATED.lock().unwrap();
    let formats: std::collections::BTreeSet<&str> =
        done.iter().map(|w| w.rsplit_once('(').unwrap().1).collect();
    eprintln!(
        "validated {} outputs of {} formats against schemas/:\n  {}",
        done.len(),
        formats.len(),
        done.join("\n  ")
    );
    assert!(done.len() >= 14, "{done:?}");
}

/// Each CSV line, read as the schema's types, is a valid row; the header is `format_version`
/// then the schema's properties.
fn sweep_csv_validates(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "format_version");
    let version = schlick_rtl::sweep::row::CSV_VERSION;
    let schema = schema("sweep-csv", u64::from(version));
    let props = schema["properties"].as_object().unwrap();
    let mut names: Vec<&str> = header[1..].to_vec();
    names.sort_unstable();
    let mut declared: Vec<&str> = props.keys().map(String::as_str).collect();
    declared.sort_unstable();
    assert_eq!(names, declared, "the CSV header is the row type's fields");
    let mut count = 0;
    for line in lines {
        let cells = split_csv(line);
        assert_eq!(cells.len(), header.len(), "{line}");
        assert_eq!(
            cells[0],
            version.to_string(),
            "every line carries the CSV's version"
        );
        let mut row = serde_json::Map::new();
        for (name, cell) in header[1..].iter().zip(&cells[1..]) {
            row.insert(name.to_string(), typed(&props[*name], cell, &schema));
        }
        let errs = errors(&schema, &Value::Object(row));
        assert!(
            errs.is_empty(),
            "sweep.csv line fails sweep-csv v{version}:\n{}",
            errs.join("\n")
        );
        count += 1;
    }
    assert!(count > 0);
    VALIDATED
        .lock()
        .unwrap()
        .push(format!("sweep.csv ({count} lines) (sweep-csv v{version})"));
}

fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cells.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(String::new()),
            (c, _) => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

/// A CSV cell as the JSON value its schema's type reads it as (empty: null).
fn typed(prop: &Value, cell: &str, root: &Value) -> Value {
    let types: Vec<&str> = match &prop["type"] {
        Value::String(t) => vec![t.as_str()],
        Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
        _ => match prop["$ref"].as_str() {
            Some(r) => return typed(&root["$defs"][r.rsplit('/').next().unwrap()], cell, root),
            None => vec!["string"],
        },
    };
    if cell.is_empty() && types.contains(&"null") {
        return Value::Null;
    }
    if types.contains(&"integer") || types.contains(&"number") || types.contains(&"boolean") {
        return serde_json::from_str(cell).unwrap_or(Value::String(cell.into()));
    }
    Value::String(cell.into())
}

/// The header line's keys are the schema's fields, in the schema's required set, each once.
fn vectors_header_validates(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap();
    let rest = first
        .strip_prefix("# schlick-rtl-vectors v3 ")
        .expect("v3 header");
    let schema = schema("vectors", 3);
    let mut header = serde_json::Map::new();
    for token in rest.split(' ') {
        let (k, v) = token.split_once('=').unwrap();
        let value = typed(&schema["properties"][k], v, &schema);
        assert!(header.insert(k.to_string(), value).is_none(), "{k} twice");
    }
    let errs = errors(&schema, &Value::Object(header));
    assert!(
        errs.is_empty(),
        "vectors header fails vectors v3:\n{}",
        errs.join("\n")
    );
    VALIDATED
        .lock()
        .unwrap()
        .push("vectors.txt header (vectors v3)".into());
}

/// The JUnit report is its template with each placeholder filled.
fn junit_matches_its_template(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let schema = schema("junit", 1);
    let template = schema["template"].as_str().unwrap();
    // Literal text between placeholders must appear in order.
    let mut rest = text.as_str();
    for literal in template
        .split(['{', '}'])
        .step_by(2)
        .filter(|l| !l.is_empty())
    {
        let at = rest
            .find(literal)
            .unwrap_or_else(|| panic!("junit report lacks `{literal}`:\n{text}"));
        rest = &rest[at + literal.len()..];
    }
    assert!(text.contains(r#"<property name="format_version" value="1"/>"#));
    VALIDATED
        .lock()
        .unwrap()
        .push("cosim --junit report (junit v1)".into());
}

#[test]
fn the_output_column_is_out_whatever_the_schedule() {
    let dir = tempfile::tempdir().unwrap();
    let mut names = BTreeMap::new();
    for pipeline in ["auto", "min"] {
        let path = dir.path().join(format!("{pipeline}.txt"));
        run(&[
            "vectors",
            "--bits",
            "11",
            "--pipeline",
            pipeline,
            "--hard",
            "--out",
            path.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&path).unwrap();
        let columns = text
            .lines()
            .next()
            .unwrap()
            .split(' ')
            .find_map(|t| t.strip_prefix("columns="))
            .unwrap()
            .split(',')
            .map(|c| c.split(':').next().unwrap().to_string())
            .collect::<Vec<_>>();
        names.insert(pipeline, columns);
    }
    assert_ne!(names["auto"].len(), names["min"].len(), "two schedules");
    for columns in names.values() {
        assert_eq!(&columns[..3], ["c", "n", "coef"]);
        assert_eq!(columns.last().unwrap(), "out");
    }
}

/// A v3 file rewritten as version 1 wrote it: `v1`, and the output's column named after its
/// register.
fn as_version_1(v3: &str, register: &str) -> String {
    let (first, body) = v3.split_once('\n').unwrap();
    let first = first
        .replace("# schlick-rtl-vectors v3 ", "# schlick-rtl-vectors v1 ")
        .replace(",out:", &format!(",{register}:"));
    format!("{first}\n{body}")
}

#[test]
fn cosim_reads_the_previous_vectors_version_and_refuses_others() {
    if skip_without(&["iverilog", "vvp"], "reading older vectors files") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let v3 = dir.path().join("v3.txt");
    run(&[
        "vectors",
        "--bits",
        "8",
        "--hard",
        "--out",
        v3.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&v3).unwrap();
    // Version 2 differs only in what `gen --coef const` wrote as its variant.
    let v2 = dir.path().join("v2.txt");
    std::fs::write(&v2, text.replacen("vectors v3 ", "vectors v2 ", 1)).unwrap();
    let latency: u32 = text
        .split(' ')
        .find_map(|t| t.strip_prefix("latency="))
        .unwrap()
        .parse()
        .unwrap();
    let v1 = dir.path().join("v1.txt");
    std::fs::write(&v1, as_version_1(&text, &format!("p{latency}_out"))).unwrap();
    for file in [&v3, &v2, &v1] {
        let stdout = run(&[
            "cosim",
            "--vectors",
            file.to_str().unwrap(),
            "--sim",
            "icarus",
        ]);
        assert!(
            stdout.contains(" passed, 0 failed"),
            "{}: {stdout}",
            file.display()
        );
    }
    // A version this build does not read: one line naming what it found and what it reads.
    let v9 = dir.path().join("v9.txt");
    std::fs::write(&v9, text.replacen("vectors v3 ", "vectors v9 ", 1)).unwrap();
    let out = bin()
        .args([
            "cosim",
            "--vectors",
            v9.to_str().unwrap(),
            "--sim",
            "icarus",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("v9") && stderr.contains("v1, v2 and v3"),
        "{stderr}"
    );
    // A version-1 file whose output column carries the new name is not version 1.
    let mixed = dir.path().join("mixed.txt");
    std::fs::write(&mixed, text.replacen("vectors v3 ", "vectors v1 ", 1)).unwrap();
    let out = bin()
        .args([
            "cosim",
            "--vectors",
            mixed.to_str().unwrap(),
            "--sim",
            "icarus",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

//! The sweep end to end at small widths without synthesis: the CSV/JSON schema, the report,
//! the plots, resuming from the cache, and recomputing a changed configuration.

use schlick_rtl::math::reference::Form;
use schlick_rtl::sweep::{self, DesignKind, SweepOptions};
use std::path::Path;

fn options(out: &Path) -> SweepOptions {
    let mut o = SweepOptions::new(vec![6, 7], out);
    o.progress = false;
    o
}

fn csv_rows(out: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    // The only free-text column is the last one (note); split the rest on commas.
    let rows = lines
        .map(|l| {
            let mut fields: Vec<String> = l.splitn(header.len(), ',').map(String::from).collect();
            fields.resize(header.len(), String::new());
            fields
        })
        .collect();
    (header, rows)
}

#[test]
fn schema_report_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let summary = sweep::run(&options(out)).unwrap();
    assert_eq!(summary.rows.len(), 2 * sweep::row::DESIGNS.len());

    // CSV: header is its version column, then exactly the row type's documented columns.
    let (header, rows) = csv_rows(out);
    let columns = sweep::row::columns();
    let documented: Vec<&str> = std::iter::once("format_version")
        .chain(columns.iter().map(|c| c.0.as_str()))
        .collect();
    assert_eq!(header, documented);
    assert!(
        columns.iter().all(|(_, meaning)| !meaning.is_empty()),
        "every column is documented"
    );
    assert_eq!(rows.len(), 10);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &rows {
        assert!(["6", "7"].contains(&r[col("bits")].as_str()));
        assert_eq!(r[col("target")], "hx8k", "the default target");
        assert!(!r[col("latency_cycles")].is_empty());
        match r[col("design")].as_str() {
            "unit" => {
                assert_eq!(r[col("failures")], "0", "the unit is faithful: {r:?}");
                assert_eq!(r[col("accuracy_mode")], "exhaustive");
                let rho_max: f64 = r[col("rho_unit_max")].parse().unwrap();
                assert!(rho_max <= 1.0);
                assert!(!r[col("rho_fit_max")].is_empty());
                assert!(!r[col("model_evals_per_s")].is_empty());
            }
            "naive_divide" | "pipelined_divide" => {
                let max: f64 = r[col("max_err_ulps")].parse().unwrap();
                assert!(max <= 0.5 + 1e-9, "a divider rounds once: {max}");
                if r[col("design")] == "pipelined_divide" {
                    let w: u32 = r[col("bits")].parse().unwrap();
                    // One stage per output bit (UQ7.W at n_max = 1023) plus two.
                    let lat: u32 = r[col("latency_cycles")].parse().unwrap();
                    assert!(lat > w + 2, "{r:?}");
                }
            }
            "naive_square" => {
                let fails: u64 = r[col("failures")].parse().unwrap();
                assert!(fails > 0, "rounding c^2 first breaks the contract");
            }
            "multiplier" => assert!(r[col("max_err_ulps")].is_empty()),
            other => panic!("unexpected design {other}"),
        }
        // No --synth: hardware columns are empty and the note says why.
        assert!(r[col("luts")].is_empty());
        assert!(r[col("note")].contains("--synth"));
    }

    // JSON: the same rows, documented columns, per-width details.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["format"], "schlick-rtl-sweep");
    assert_eq!(json["columns"].as_array().unwrap().len(), columns.len());
    let jrows = json["rows"].as_array().unwrap();
    assert_eq!(jrows.len(), 10);
    for r in jrows {
        for (name, _) in &columns {
            assert!(r.get(name).is_some(), "row lacks {name}");
        }
        assert_eq!(r["from_cache"], false);
    }
    let widths = json["widths"].as_array().unwrap();
    assert_eq!(widths.len(), 2);
    assert!(!widths[0]["lost_bits"].as_array().unwrap().is_empty());

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## The generated unit on `hx8k`, per width"));
    assert!(report.contains("Bits the naive square loses"));
    if schlick_rtl::sweep::plots::ensure_font().is_ok() {
        for f in ["error_bits.svg", "error_bits.png"] {
            assert!(std::fs::metadata(out.join(f)).unwrap().len() > 1000, "{f}");
        }
    }
    // No temporary files are left behind.
    for entry in std::fs::read_dir(out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.') && !name.contains("tmp"), "{name}");
    }
}

#[test]
fn resumes_from_cache_and_recomputes_a_changed_configuration() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let first = sweep::run(&options(out)).unwrap();
    assert_eq!(first.computed, 2);
    assert!(first.from_cache.iter().all(|&c| !c));

    let again = sweep::run(&options(out)).unwrap();
    assert_eq!(again.computed, 0, "nothing changed, nothing recomputed");
    assert!(again.from_cache.iter().all(|&c| c));
    for (a, b) in again.rows.iter().zip(&first.rows) {
        assert_eq!(
            (a.bits, &a.design, &a.config_hash),
            (b.bits, &b.design, &b.config_hash)
        );
        let close = |x: Option<f64>, y: Option<f64>| match (x, y) {
            (Some(x), Some(y)) => (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            (None, None) => true,
            _ => false,
        };
        assert!(
            close(a.max_err_ulps, b.max_err_ulps),
            "cached results are the results"
        );
        assert!(close(a.rho_unit_max, b.rho_unit_max));
    }

    // A changed configuration (another form) is recomputed...
    let mut printed = options(out);
    printed.form = Form::Printed;
    let p = sweep::run(&printed).unwrap();
    assert_eq!(p.computed, 2);
    assert!(p.rows.iter().all(|r| r.form == "printed"));
    assert_ne!(p.rows[0].config_hash, first.rows[0].config_hash);

    // ... and so is a changed width rule (an override), but only for what it changes.
    let mut overridden = options(out);
    overridden.bits = vec![6];
    overridden.overrides.set("scale_frac=12").unwrap();
    let o = sweep::run(&overridden).unwrap();
    assert_eq!(o.computed, 1);

    // Back to the first configuration: served from the cache again.
    let back = sweep::run(&options(out)).unwrap();
    assert_eq!(back.computed, 0);
}

#[test]
fn bad_widths_are_refused_with_their_range() {
    let err = sweep::parse_bits("5..8").unwrap_err();
    assert_eq!(err.field, "--bits");
    assert!(err.legal.contains("6..=32"));
    assert!(sweep::parse_bits("9..8").is_err());
    assert!(sweep::parse_bits("x").is_err());
    assert_eq!(sweep::parse_bits("6..8").unwrap(), vec![6, 7, 8]);
    assert_eq!(sweep::parse_bits("8,6,6..=7").unwrap(), vec![6, 7, 8]);

    let bin = env!("CARGO_BIN_EXE_schlick-rtl");
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(bin)
        .args(["sweep", "--bits", "6..40", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--bits"));
    assert!(!dir.path().join("sweep.csv").exists());
}

#[test]
fn every_unit_configuration_gets_a_row_built_or_not() {
    use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let mut o = SweepOptions::new(vec![6], out);
    o.progress = false;
    // A table alone is faithful with a float output at W = 6 but refused in fixed point
    // (the coefficient amplifies its error): one configuration of each kind.
    o.reciprocals = vec![Reciprocal::Newton, Reciprocal::Table];
    o.outputs = vec![OutputFormat::Fixed, OutputFormat::Float];
    let summary = sweep::run(&o).unwrap();
    let units: Vec<_> = summary.rows.iter().filter(|r| r.design == "unit").collect();
    let configs: Vec<String> = units
        .iter()
        .map(|r| {
            format!(
                "{}/{}",
                r.reciprocal.as_deref().unwrap(),
                r.output.as_deref().unwrap()
            )
        })
        .collect();
    assert_eq!(
        configs,
        ["newton/fixed", "newton/float", "table/fixed", "table/float"]
    );
    assert_eq!(
        summary.rows.len(),
        4 + 4 + 2,
        "the baselines once, not per configuration, and the two divides once per float format"
    );
    let mut baselines: Vec<(String, Option<&str>, Option<&str>)> = summary
        .rows
        .iter()
        .filter(|r| r.design != "unit")
        .map(|r| {
            (
                r.design.clone(),
                r.reciprocal.as_deref(),
                r.output.as_deref(),
            )
        })
        .collect();
    baselines.sort();
    let fixed = |d: &str| (d.to_string(), None, Some("fixed"));
    assert_eq!(
        baselines,
        [
            fixed("multiplier"),
            fixed("naive_divide"),
            ("naive_divide".to_string(), None, Some("float")),
            fixed("naive_square"),
            fixed("pipelined_divide"),
            ("pipelined_divide".to_string(), None, Some("float")),
        ]
    );
    for divide in ["naive_divide", "pipelined_divide"] {
        let float_divide = summary
            .rows
            .iter()
            .find(|r| r.design == divide && r.output.as_deref() == Some("float"))
            .unwrap();
        assert!(
            float_divide.note.contains("correctly rounded"),
            "{float_divide:?}"
        );
    }
    for r in &units {
        match &r.not_built {
            Some(why) => {
                assert!(
                    r.note.starts_with("not built: ") && !why.is_empty(),
                    "{r:?}"
                );
                assert!(r.failures.is_none() && r.luts.is_none());
            }
            None => {
                assert_eq!(r.failures, Some(0), "a built unit is faithful: {r:?}");
                assert_eq!(r.accuracy_mode.as_deref(), Some("exhaustive"));
            }
        }
    }
    let built_other: Vec<_> = units
        .iter()
        .filter(|r| r.not_built.is_none() && r.reciprocal.as_deref() != Some("newton"))
        .collect();
    assert!(!built_other.is_empty(), "table/float builds at W = 6");
    let refused = units
        .iter()
        .find(|r| r.reciprocal.as_deref() == Some("table") && r.output.as_deref() == Some("fixed"))
        .unwrap();
    assert!(refused.not_built.is_some(), "{refused:?}");
    // Each configuration other than the default is measured on its own datapath, once.
    let others = units
        .iter()
        .filter(|r| r.not_built.is_none())
        .filter(|r| {
            (r.reciprocal.as_deref(), r.output.as_deref()) != (Some("newton"), Some("fixed"))
        })
        .count();
    assert_eq!(summary.units.len(), others);
    assert_eq!(summary.computed, 1 + others);
    for a in &summary.units {
        let row = units
            .iter()
            .find(|r| {
                r.reciprocal.as_deref() == Some(a.reciprocal.name())
                    && r.output.as_deref() == Some(a.output.name())
            })
            .unwrap();
        assert_eq!(row.config_hash, a.config_hash);
        assert_eq!(row.max_err_ulps, Some(a.unit.max_ulps));
    }

    // The CSV and the report carry the configuration; refused ones are listed with a reason.
    let (header, rows) = csv_rows(out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert!(rows.iter().any(|r| r[col("reciprocal")] == "table"));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## Best per target",
        "## Pareto front of the unit configurations",
        "## Unit configurations not built",
        "are also built in each float output format swept",
    ] {
        assert!(report.contains(section), "{section}");
    }
    for r in units.iter().filter(|r| r.not_built.is_some()) {
        let line = format!(
            "| 6 | hx8k | {} | {} | {} |",
            r.reciprocal.as_deref().unwrap(),
            r.output.as_deref().unwrap(),
            r.not_built.as_deref().unwrap()
        );
        assert!(report.contains(&line), "{line}");
    }

    // Resuming: nothing is recomputed, and the plan lists nothing.
    let again = sweep::run(&o).unwrap();
    assert_eq!(again.computed, 0);
    assert!(sweep::plan(&o).unwrap().is_empty());

    // A farm computes one configuration's accuracy alone from its plan line's options.
    let farm = tempfile::tempdir().unwrap();
    let mut f = o.clone();
    f.cache = Some(farm.path().to_path_buf());
    let jobs = sweep::plan(&f).unwrap();
    let unit_job = jobs
        .iter()
        .find(|j| j.design == Some(DesignKind::Unit))
        .expect("an accuracy job of a configuration alone");
    let mut one = f.clone();
    one.designs = vec![DesignKind::Unit];
    one.reciprocals = vec![unit_job.unit.reciprocal];
    one.outputs = vec![unit_job.unit.output];
    let path = sweep::run_job(&one, "accuracy", Some(&unit_job.file)).unwrap();
    assert!(path.ends_with(&unit_job.file) && path.exists());
    assert_eq!(sweep::plan(&f).unwrap().len(), jobs.len() - 1);
}

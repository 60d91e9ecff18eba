//! The fair ratios at W = 16 (each device's cheapest faithful unit against the pipelined divide
//! of its own output format) and the reciprocal alone at 16 bits take an hour of place and
//! route, so they are measured by
//! `scripts/measure-fair.py` into `docs/measured/fair-w16.json`, not here. What this file checks
//! is that the record is still true and the docs quote it: every recorded design is the one the
//! generator writes now (its digest), under the same flow, and the tables in README.md and
//! docs/usage.md are the ones the record gives (`BLESS=1` rewrites them).

use schlick_rtl::datapath::output::{OutputFormat, Reciprocal};
use schlick_rtl::datapath::{Config, Datapath};
use schlick_rtl::eda::synth::Flow;
use schlick_rtl::eda::target::{AreaRule, Target};
use schlick_rtl::math::reference::Form;
use schlick_rtl::sweep::{DesignKind, RECIPROCAL_DESIGN, design_source, reciprocal_design};
use serde_json::Value;
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Closes every generated block (each opens with `<!-- NAME: generated from … -->`).
const CLOSE: &str = "<!-- end generated -->";

/// The recorded reports (a run that failed, say past its tool limit, is recorded with its
/// error line and no report; the docs say so where they quote it).
fn records() -> Vec<Value> {
    let path = Path::new(ROOT).join("docs/measured/fair-w16.json");
    let text = std::fs::read_to_string(&path).expect("docs/measured/fair-w16.json");
    let v: Value = serde_json::from_str(&text).unwrap();
    let all = v["records"].as_array().unwrap();
    for r in all.iter().filter(|r| r.get("report").is_none()) {
        assert!(
            r["error"].is_string(),
            "a record has a report or an error: {r}"
        );
    }
    all.iter()
        .filter(|r| r.get("report").is_some())
        .cloned()
        .collect()
}

fn text<'a>(v: &'a Value, key: &str) -> &'a str {
    v[key].as_str().unwrap_or_else(|| panic!("{key} in {v}"))
}

/// The configuration a recorded `synth` report was made from, as the command line built it.
fn config(report: &Value) -> Config {
    let target = Target::parse(text(report, "target")).unwrap();
    let reciprocal = match report["reciprocal"].as_str() {
        Some(r) => Reciprocal::parse(r).unwrap(),
        None => Reciprocal::default(),
    };
    let output = OutputFormat::parse(text(report, "output")).unwrap();
    let form = match text(report, "form") {
        "integral" => Form::Integral,
        other => panic!("the fair ratios are measured in the integral form, not {other}"),
    };
    let bits = report["bits"].as_u64().unwrap() as u32;
    Config::new(bits, form)
        .unwrap()
        .with_unit(reciprocal, output)
        .scheduled(target, Default::default())
}

/// The digest of the design a report was made from, as the generator writes it now.
fn digest_now(report: &Value) -> String {
    let config = config(report);
    match text(report, "design") {
        RECIPROCAL_DESIGN => reciprocal_design(&config).unwrap().1.digest(),
        design => {
            let kind = DesignKind::parse(design).unwrap();
            design_source(&Datapath::new(&config).unwrap(), kind).digest()
        }
    }
}

#[test]
fn every_recorded_design_is_the_one_generated_now() {
    let mut stale = Vec::new();
    for r in records() {
        let report = &r["report"];
        let digest = digest_now(report);
        let target = Target::parse(text(report, "target")).unwrap();
        let flow = Flow::new(target).name();
        if digest != text(report, "design_digest") || flow != text(report, "flow") {
            stale.push(format!(
                "{}: design {digest} (recorded {}), flow {flow} (recorded {})",
                text(&r, "name"),
                text(report, "design_digest"),
                text(report, "flow")
            ));
        }
        assert_eq!(
            report["seeds"].as_array().map(Vec::len),
            Some(if target.is_gates() { 0 } else { 3 }),
            "{}: the FPGA figures are medians of three seeds",
            text(&r, "name")
        );
    }
    assert!(
        stale.is_empty(),
        "the generator changed since the fair ratios were measured; re-run \
         scripts/measure-fair.py --only NAME,... and then this test with BLESS=1:\n  {}",
        stale.join("\n  ")
    );
}

/// A count with a space between thousands, as the docs write them.
fn grouped(v: f64) -> String {
    let whole: u64 = format!("{v:.0}").parse().expect("a non-negative count");
    schlick_rtl::eda::target::grouped(whole)
}

fn area(report: &Value) -> Option<f64> {
    let rule = Target::parse(text(report, "target")).unwrap().record().area;
    rule.of(
        report["luts"].as_u64(),
        report["ffs"].as_u64(),
        report["nand2_eq"].as_f64(),
    )
}

/// The median Fmax with its range, flagged where the placer leaves the DSP paths untimed (the
/// report's note says so: Gowin, UP5K).
fn fmax(report: &Value) -> String {
    let untimed = text(report, "note").contains("not time");
    match report["fmax_mhz"].as_f64() {
        Some(f) => format!(
            "{f:.1} ({:.1}–{:.1}){}",
            report["fmax_min_mhz"].as_f64().unwrap(),
            report["fmax_max_mhz"].as_f64().unwrap(),
            if untimed { ", DSP paths untimed" } else { "" }
        ),
        None if text(report, "target") == "gates" => "–".into(),
        None if text(report, "note").contains("could not place") => "does not place".into(),
        None if !report["fits"].as_bool().unwrap() => "does not fit".into(),
        None => panic!("{}: no Fmax and no reason", text(report, "design")),
    }
}

fn blocks(report: &Value) -> String {
    match (report["dsps"].as_u64(), report["brams"].as_u64()) {
        (Some(d), Some(b)) => format!("{d} / {b}"),
        _ => "–".into(),
    }
}

/// A row's area in its target's measure; where that counts LUT sites alone (ECP5, Gowin),
/// with the flip-flops beside it, since a slice there holds two LUT4s and two flip-flops.
fn area_text(report: &Value) -> String {
    let target = Target::parse(text(report, "target")).unwrap();
    let rule = target.record().area;
    let mut s = format!("{} {}", grouped(area(report).unwrap()), rule.unit());
    if rule == AreaRule::LutSites {
        s += &format!(" ({} FFs)", grouped(report["ffs"].as_f64().unwrap()));
    }
    s
}

/// The table both docs quote, one row per unit beside the divide of its output format.
fn table(records: &[Value]) -> String {
    let mut md = String::from(
        "| target | unit (reciprocal, output) | area | DSPs / BRAMs | Fmax MHz, median (min–max) \
         | divide of its format: area, DSPs / BRAMs, Fmax | unit / divide |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in records.iter().filter(|r| text(r, "role") == "unit") {
        let u = &r["report"];
        let divide = records
            .iter()
            .map(|d| &d["report"])
            .find(|d| {
                text(d, "design") == "pipelined_divide"
                    && text(d, "target") == text(u, "target")
                    && text(d, "output") == text(u, "output")
            })
            .unwrap_or_else(|| panic!("{}: no divide of its format recorded", text(r, "name")));
        let target = Target::parse(text(u, "target")).unwrap();
        let (ua, da) = (area(u).unwrap(), area(divide).unwrap());
        md += &format!(
            "| {} | {}, {} | {} | {} | {} | {}, {}, {} | {:.2} |\n",
            target.name(),
            text(u, "reciprocal"),
            text(u, "output"),
            area_text(u),
            blocks(u),
            fmax(u),
            area_text(divide),
            blocks(divide),
            fmax(divide),
            ua / da
        );
    }
    md
}

fn check_or_bless_between(file: &str, open: &str, table: &str) {
    let path = Path::new(ROOT).join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text
        .find(open)
        .unwrap_or_else(|| panic!("{file}: the marker {open}"))
        + open.len();
    let end = start + text[start..].find(CLOSE).expect("the closing marker");
    if std::env::var_os("BLESS").is_some() {
        std::fs::write(&path, format!("{}{table}{}", &text[..start], &text[end..])).unwrap();
    } else {
        assert_eq!(
            &text[start..end],
            table,
            "{file}'s table after {open:?} differs from docs/measured/fair-w16.json: rerun \
             this test with BLESS=1"
        );
    }
}

/// The reciprocal alone on `target`, one row per method.
/// On iCE40 also the placed logic cells (wrapper included), the count FloPoCo's figures
/// beside it are in.
fn reciprocal_table(records: &[Value], target: Target) -> String {
    let placed = target.record().area == AreaRule::LogicCells;
    let mut md = format!(
        "| {} | {}{} | DSPs | BRAMs | Fmax MHz, median (min–max) | latency |\n|---|---|---|---|---|---|{}\n",
        target.device(),
        target.record().area.unit(),
        if placed {
            " (design alone) | placed logic cells"
        } else {
            ""
        },
        if placed { "---|" } else { "" }
    );
    for r in records.iter().filter(|r| text(r, "role") == "reciprocal") {
        let u = &r["report"];
        if text(u, "target") != target.name() {
            continue;
        }
        let placed_cells = match u["logic_cells"].as_f64() {
            Some(cells) if placed => format!(" | {}", grouped(cells)),
            _ => String::new(),
        };
        md += &format!(
            "| `{}` | {}{placed_cells} | {} | {} | {} | {} |\n",
            text(u, "reciprocal"),
            grouped(area(u).unwrap()),
            u["dsps"].as_u64().unwrap(),
            u["brams"].as_u64().unwrap(),
            fmax(u),
            u["latency_cycles"].as_u64().unwrap()
        );
    }
    md
}

fn check_block(file: &str, name: &str, table: &str) {
    let open = format!("<!-- {name}: generated from docs/measured/fair-w16.json -->\n");
    check_or_bless_between(file, &open, table);
}

#[test]
fn the_readme_and_the_usage_guide_quote_the_recorded_ratios() {
    let records = records();
    let table = table(&records);
    check_block("README.md", "fair ratios", &table);
    check_block("docs/usage.md", "fair ratios", &table);
    for target in [Target::Ecp5, Target::Hx8k] {
        let name = format!("reciprocal alone on {}", target.name());
        check_block("docs/sweep.md", &name, &reciprocal_table(&records, target));
    }
}

#[test]
fn a_changed_design_is_caught() {
    // The check above must be able to fail: the same configuration at another width, or the
    // divide of another format, is another design.
    let r = &records()[0]["report"];
    let dp = Datapath::new(&config(r)).unwrap();
    let kind = DesignKind::parse(text(r, "design")).unwrap();
    let other = Datapath::new(&Config {
        bits: dp.config.bits - 1,
        ..dp.config.clone()
    })
    .unwrap();
    assert_eq!(design_source(&dp, kind).digest(), text(r, "design_digest"));
    assert_ne!(
        design_source(&other, kind).digest(),
        text(r, "design_digest")
    );
}

//! `schlick-rtl schemas`: writes the schema of every public format the tool writes, as the
//! repository keeps them in `schemas/`.

use super::{Failure, Output};
use crate::formats::{self, PublicFormat};
use crate::fsutil::OutputDir;
use serde_json::Value;
use std::path::PathBuf;

/// Arguments of `schemas`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Directory to write the schemas into (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// One public format: its name, version and schema.
pub struct Entry {
    /// The short name (`eval`, `manifest`, `vectors`, …).
    pub name: &'static str,
    /// Its version.
    pub version: u32,
    /// What writes it.
    pub written_by: &'static str,
    /// The schema: JSON Schema for the JSON formats and a CSV line, the header's fields for
    /// the vectors file.
    pub schema: Value,
}

fn json<T: PublicFormat>(written_by: &'static str) -> Entry {
    Entry {
        name: T::NAME,
        version: T::VERSION,
        written_by,
        schema: formats::schema::<T>(),
    }
}

/// A text format's schema: its type's, with the version it is written at.
fn text<T: schemars::JsonSchema>(
    name: &'static str,
    version: u32,
    written_by: &'static str,
) -> Entry {
    let mut schema = formats::object_schema::<T>();
    schema["$id"] = Value::String(format!(
        "{}/{}",
        formats::full_name(name),
        formats::schema_file(name, version)
    ));
    Entry {
        name,
        version,
        written_by,
        schema,
    }
}

/// Every public format, in the order docs/formats.md lists them.
pub fn all() -> Vec<Entry> {
    vec![
        text::<crate::verify::vectors::HeaderFields>(
            "vectors",
            crate::verify::vectors::VERSION,
            "the header line of `vectors --out FILE` and `gen`'s vectors.txt",
        ),
        json::<crate::rtl::manifest::Manifest>("`gen`'s manifest.json"),
        json::<super::gen_cmd::Report>("`gen --json`"),
        json::<super::vectors::Report>("`vectors --json`"),
        json::<super::eval::Report>("`eval --json`"),
        json::<super::check::Report>("`check --json`"),
        json::<super::coef::Report>("`coef --json`"),
        json::<super::compare::Report<'static>>("`compare --json`"),
        json::<crate::compare::PhongMatch>("`compare --phong-n N --json`"),
        json::<super::cosim::Report>("`cosim --json`"),
        json::<super::synth::Report>("`synth --json`"),
        json::<crate::scene::Summary>("`render --json` and its summary.json"),
        json::<super::sweep::RunReport>("`sweep --json`"),
        json::<super::sweep::PlanReport>("`sweep --plan FILE --json`"),
        json::<super::sweep::CollectReport>("`sweep --collect --json`"),
        json::<super::sweep::JobReport>("`sweep-job --json`"),
        json::<crate::sweep::SweepFile>("`sweep`'s sweep.json"),
        text::<crate::sweep::row::Row>(
            "sweep-csv",
            crate::sweep::row::CSV_VERSION,
            "`sweep`'s sweep.csv, one line (after its format_version column)",
        ),
        junit(),
    ]
}

/// The JUnit report's schema: its template, the placeholders in braces.
fn junit() -> Entry {
    Entry {
        name: "junit",
        version: super::cosim::JUNIT_VERSION,
        written_by: "`cosim --junit FILE`",
        schema: serde_json::json!({
            "$id": format!("{}/{}", formats::full_name("junit"), formats::schema_file("junit", super::cosim::JUNIT_VERSION)),
            "description": "A JUnit XML report; `template` is the document with each varying value as {name}.",
            "template": super::cosim::JUNIT_TEMPLATE,
        }),
    }
}

/// Runs `schemas`.
pub fn run(args: Args, _print: Output) -> Result<i32, Failure> {
    crate::fsutil::check_output_dir(&args.out)?;
    let mut out = OutputDir::create(&args.out)?;
    let entries = all();
    for e in &entries {
        out.write(
            formats::schema_file(e.name, e.version),
            formats::schema_text(&e.schema).as_bytes(),
        )?;
    }
    out.commit()?;
    for e in &entries {
        outln!(
            "{} v{}: {} ({})",
            e.name,
            e.version,
            formats::schema_file(e.name, e.version),
            e.written_by
        )?;
    }
    Ok(0)
}

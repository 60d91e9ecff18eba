//! `schlick-rtl vectors`: test vectors with every stage value, from the model.

use super::common::{DatapathArgs, print_json};
use super::rtlargs::SelectionArgs;
use super::{Failure, Output};
use crate::verify::vectors;
use std::path::PathBuf;

/// Arguments of `vectors`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    datapath: DatapathArgs,
    #[command(flatten)]
    selection: SelectionArgs,
    /// The file to write (atomically).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

/// What `vectors --json` prints.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct Report {
    /// The file written.
    file: String,
    /// Vectors written.
    count: usize,
    /// The selection, in words.
    selection: &'static str,
    /// W.
    bits: u32,
    /// The lobe's form.
    form: &'static str,
    /// The configuration hash.
    config_hash: String,
    /// Pipeline latency, cycles.
    latency: u32,
    /// The file's columns, `name:format`.
    columns: Vec<String>,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "vectors-json";
    const VERSION: u32 = 1;
}

/// Runs `vectors`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    crate::fsutil::check_output_file(&args.out)?;
    let dp = args.datapath.datapath()?;
    let selection = args.selection.selection(&dp)?;
    let count = vectors::check_selection(&dp, &selection)?;
    let bytes = count.saturating_mul(vectors::line_bytes(&dp));
    vectors::check_room("--out", &args.out, bytes)?;
    vectors::write_file_stream(&dp, count, vectors::stream(&dp, &selection)?, &args.out)?;
    let columns: Vec<String> = vectors::columns(&dp)
        .iter()
        .map(|c| format!("{}:{}", c.name, c.format.notation()))
        .collect();
    if print.json {
        print_json(&Report {
            file: args.out.display().to_string(),
            count: count as usize,
            selection: args.selection.label(),
            bits: dp.config.bits,
            form: dp.config.form.name(),
            config_hash: dp.hash.clone(),
            latency: dp.latency(),
            columns,
        })?;
        return Ok(0);
    }
    outln!(
        "{}: {} {} vectors, W={} form={} hash={}, {} columns",
        args.out.display(),
        count,
        args.selection.label(),
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        columns.len()
    )?;
    Ok(0)
}

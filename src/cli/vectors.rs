//! `schlick-rtl vectors`: test vectors with every stage value, from the model.

use super::Failure;
use super::common::DatapathArgs;
use super::rtlargs::SelectionArgs;
use crate::vectors;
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

/// Runs `vectors`.
pub fn run(args: Args) -> Result<i32, Failure> {
    let dp = args.datapath.datapath()?;
    let selection = args.selection.selection(&dp)?;
    let inputs = vectors::inputs(&dp, &selection)?;
    vectors::write_file(&dp, &inputs, &args.out).map_err(|e| Failure::Other(e.to_string()))?;
    println!(
        "{}: {} {} vectors, W={} form={} hash={}, {} columns",
        args.out.display(),
        inputs.len(),
        args.selection.label(),
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        vectors::columns(&dp).len()
    );
    Ok(0)
}

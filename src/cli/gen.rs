//! `schlick-rtl gen`: the Verilog, a vectors file and a JSON manifest of one configuration.

use super::Failure;
use super::common::DatapathArgs;
use super::rtlargs::{CoefArgs, SelectionArgs};
use crate::rtl;
use crate::vectors;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `gen`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    datapath: DatapathArgs,
    #[command(flatten)]
    coef: CoefArgs,
    #[command(flatten)]
    selection: SelectionArgs,
    /// Directory to write into (created if missing); every file is written atomically.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Runs `gen`.
pub fn run(args: Args) -> Result<i32, Failure> {
    let dp = args.datapath.datapath()?;
    let options = args.coef.options(&dp)?;
    let selection = args.selection.selection(&dp)?;
    let mut inputs = vectors::inputs(&dp, &selection)?;
    vectors::apply_options(&dp, &options, &mut inputs);
    let design = rtl::generate(&dp, &options);
    std::fs::create_dir_all(&args.out)?;
    for (name, text) in &design.files {
        vectors::write_atomic(&args.out.join(name), |w| w.write_all(text.as_bytes()))?;
    }
    let vectors_name = "vectors.txt";
    vectors::write_file(&dp, &inputs, &args.out.join(vectors_name))
        .map_err(|e| Failure::Other(e.to_string()))?;
    let mut manifest = design.manifest.clone();
    manifest["vectors"] = serde_json::json!({
        "file": vectors_name,
        "selection": args.selection.label(),
        "count": inputs.len(),
        "columns": vectors::columns(&dp).iter().map(|c| format!("{}:{}", c.name, c.format.notation())).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&manifest).expect("manifest serializes") + "\n";
    vectors::write_atomic(&args.out.join("manifest.json"), |w| {
        w.write_all(text.as_bytes())
    })?;
    println!(
        "W={} form={} hash={} latency={} cycles, {}-entry table, {} Newton step(s); {}",
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        dp.latency(),
        dp.table.len(),
        dp.newton_steps,
        options.describe()
    );
    for (name, text) in &design.files {
        println!(
            "  {}  ({} lines)",
            args.out.join(name).display(),
            text.lines().count()
        );
    }
    println!(
        "  {}  ({} {} vectors)",
        args.out.join(vectors_name).display(),
        inputs.len(),
        args.selection.label()
    );
    println!("  {}", args.out.join("manifest.json").display());
    Ok(0)
}

//! `schlick-rtl gen`: the Verilog, a vectors file, a JSON manifest and the verification kit
//! (a self-checking testbench, a cocotb test and a Makefile) of one configuration.

use super::Failure;
use super::common::{DatapathArgs, print_json};
use super::rtlargs::{CoefArgs, SelectionArgs};
use crate::fsutil::OutputDir;
use crate::rtl::{self, Hdl};
use crate::verify::{kit, kit_vhdl, vectors};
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
    /// Directory to write into (created if missing); the files appear all together or not at
    /// all.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Print the result as JSON (the manifest plus the files written) instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs `gen`.
pub fn run(args: Args) -> Result<i32, Failure> {
    let dp = args.datapath.datapath()?;
    let options = args.coef.options(&dp)?;
    let selection = args.selection.selection(&dp)?;
    let mut inputs = vectors::inputs(&dp, &selection)?;
    vectors::apply_options(&dp, &options, &mut inputs);
    let hdl = args.coef.hdl(&options, None)?;
    let design = rtl::generate_in(&dp, &options, hdl);
    let sources: Vec<String> = design.files.iter().map(|(n, _)| n.clone()).collect();
    let kit_files = match hdl {
        Hdl::Verilog => kit::files(&dp, &options, &inputs, &sources),
        Hdl::Vhdl => kit_vhdl::files(&dp, &options, &inputs, &sources),
    };
    let mut out = OutputDir::create(&args.out)?;
    for (name, text) in design.files.iter().chain(&kit_files) {
        out.write(name, text.as_bytes())?;
    }
    let vectors_name = "vectors.txt";
    out.write_with(vectors_name, |w| vectors::write_to(&dp, &inputs, w))?;
    let mut manifest = design.manifest.clone();
    manifest["vectors"] = serde_json::json!({
        "file": vectors_name,
        "memh": kit_files.iter().filter(|(n, _)| n.ends_with(".memh")).map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "selection": args.selection.label(),
        "count": inputs.len(),
        "columns": vectors::columns(&dp).iter().map(|c| format!("{}:{}", c.name, c.format.notation())).collect::<Vec<_>>(),
    });
    manifest["kit"] = match hdl {
        Hdl::Verilog => serde_json::json!({
            "testbench": format!("{}.v", kit::tb_name(&options.top)),
            "cocotb_test": format!("test_{}.py", options.top),
            "makefile": "Makefile",
        }),
        Hdl::Vhdl => serde_json::json!({
            "testbench": format!("{}.vhd", kit::tb_name(&options.top)),
            "makefile": "Makefile",
        }),
    };
    let text = serde_json::to_string_pretty(&manifest).expect("manifest serializes") + "\n";
    out.write("manifest.json", text.as_bytes())?;
    let written = out.commit()?;
    if args.json {
        let mut report = manifest;
        report["written"] = written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .into();
        print_json(&report);
        return Ok(0);
    }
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
    for path in &written {
        println!("  {}", path.display());
    }
    println!(
        "  ({} {} vectors; `make -C {}` runs {})",
        inputs.len(),
        args.selection.label(),
        args.out.display(),
        match hdl {
            Hdl::Verilog => "the testbench and the cocotb test",
            Hdl::Vhdl => "the VHDL testbench under GHDL",
        }
    );
    Ok(0)
}

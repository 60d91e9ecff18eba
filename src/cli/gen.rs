//! `schlick-rtl gen`: the Verilog, a vectors file, a JSON manifest and the verification kit
//! (a self-checking testbench, a cocotb test, a Makefile and a FuseSoC core file) of one
//! configuration.

use super::common::{DatapathArgs, print_json};
use super::rtlargs::{CoefArgs, SelectionArgs};
use super::{Failure, Output};
use crate::fsutil::OutputDir;
use crate::rtl::manifest::{KitInfo, Manifest, VectorsInfo};
use crate::rtl::{self, Hdl};
use crate::verify::{fusesoc, kit, kit_vhdl, vectors};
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
}

/// What `gen --json` prints: the manifest and the files written.
#[derive(serde::Serialize, schemars::JsonSchema)]
pub struct Report {
    /// The manifest, as `manifest.json` holds it.
    #[serde(flatten)]
    manifest: Manifest,
    /// Every file written, with its path.
    written: Vec<String>,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "gen";
    const VERSION: u32 = 2;
}

/// Runs `gen`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    crate::fsutil::check_output_dir(&args.out)?;
    let dp = args.datapath.datapath()?;
    let options = args.coef.options(&dp)?;
    let selection = args.selection.selection(&dp)?;
    let count = vectors::check_selection(&dp, &selection)?;
    let hdl = args.coef.hdl(&options, None)?;
    // The vectors are of the design as generated (a constant coefficient is in the header).
    let design_dp = options.datapath(&dp);
    let per_vector = vectors::line_bytes(&design_dp) + kit::memh_bytes_per_vector(&dp);
    vectors::check_room("--out", &args.out, count.saturating_mul(per_vector))?;
    let design = rtl::generate_in(&dp, &options, hdl);
    let sources: Vec<String> = design.files.iter().map(|(n, _)| n.clone()).collect();
    let mut kit_files = match hdl {
        Hdl::Verilog => kit::files(&dp, &options, count as usize, &sources),
        Hdl::Vhdl => kit_vhdl::files(&dp, &options, count as usize, &sources),
    };
    let memh_names = kit::memh_names(&dp);
    let memh: Vec<String> = memh_names.iter().map(|(n, _)| n.clone()).collect();
    let tb = kit::tb_name(&options.top);
    let tb_file = match hdl {
        Hdl::Verilog => format!("{tb}.v"),
        Hdl::Vhdl => format!("{tb}.vhd"),
    };
    let core = fusesoc::core(
        &options.top,
        &tb,
        &dp.hash,
        &options.describe(),
        &sources,
        &memh,
        std::slice::from_ref(&tb_file),
    );
    let core_name = core.0.clone();
    kit_files.push(core);
    let earlier = rtl::manifest::owned_files(&args.out);
    let mut out = OutputDir::create(&args.out)?;
    for (name, text) in design.files.iter().chain(&kit_files) {
        out.write(name, text.as_bytes())?;
    }
    for (name, column) in &memh_names {
        let inputs = vectors::design_stream(&dp, &options, &selection)?;
        out.write_with(name, |w| kit::write_memh(&dp, column, count, inputs, w))?;
    }
    let vectors_name = "vectors.txt";
    let inputs = vectors::design_stream(&dp, &options, &selection)?;
    out.write_with(vectors_name, |w| {
        vectors::write_stream(&design_dp, count, inputs, w)
    })?;
    let mut manifest = design.manifest.clone();
    manifest.vectors = Some(VectorsInfo {
        file: vectors_name.into(),
        memh,
        selection: args.selection.label().into(),
        count: count as usize,
        columns: vectors::columns(&design_dp)
            .iter()
            .map(|c| format!("{}:{}", c.name, c.format.notation()))
            .collect(),
    });
    manifest.kit = Some(KitInfo {
        testbench: tb_file,
        cocotb_test: format!("test_{}.py", options.top),
        makefile: "Makefile".into(),
        fusesoc_core: core_name,
        vlnv: fusesoc::vlnv(&options.top),
    });
    out.write("manifest.json", manifest.text().as_bytes())?;
    // What an earlier gen wrote here and this one does not is removed (docs/usage.md).
    let written = out.commit_replacing(&earlier)?;
    if print.json {
        print_json(&Report {
            manifest,
            written: written.iter().map(|p| p.display().to_string()).collect(),
        })?;
        return Ok(0);
    }
    outln!(
        "W={} form={} hash={} latency={} cycles, {}; {}",
        dp.config.bits,
        dp.config.form.name(),
        dp.hash,
        dp.latency(),
        dp.reciprocal_summary(),
        options.describe()
    )?;
    for path in &written {
        outln!("  {}", path.display())?;
    }
    outln!(
        "  ({} {} vectors; `make -C {dir}` runs {}, \
         `fusesoc --cores-root {dir} run --target sim {}` the testbench)",
        count,
        args.selection.label(),
        match hdl {
            Hdl::Verilog => "the testbench and the cocotb test",
            Hdl::Vhdl => "the VHDL testbench under GHDL",
        },
        fusesoc::vlnv(&options.top),
        dir = args.out.display()
    )?;
    Ok(0)
}

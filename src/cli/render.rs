//! `schlick-rtl render`: a scene through the exact lobe, the model and the RTL.

use super::common::{ConfigArgs, print_json};
use super::values::{List, list_of};
use super::{Failure, Output};
use crate::error::InputError;
use crate::scene::specular::Evaluation;
use crate::scene::{self, RenderError, RenderOptions, Simulator};
use std::collections::BTreeSet;
use std::path::PathBuf;

/// Arguments of `render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    /// Width W, or a list `8,10,12,16` for a width strip (default: the scene's unit.bits).
    #[arg(long, value_name = "W[,W...]")]
    bits: Option<String>,
    /// Which evaluations to write (a comma list is accepted).
    #[arg(long, value_name = "EVAL", default_value = "all", value_parser = list_of::<EvalChoice>())]
    eval: List<EvalChoice>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Crop of the width strip X,Y,W,H (default: the scene's [strip], else the whole image).
    #[arg(long, value_name = "X,Y,W,H", allow_hyphen_values = true)]
    crop: Option<String>,
    /// Simulator for the RTL evaluation.
    #[arg(long, value_name = "SIM", default_value = "verilator")]
    sim: Simulator,
    /// Render at WxH pixels instead of the scene's image size; the scene's strip crop scales
    /// with it.
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    size: Option<String>,
    /// Keep the general unit (coefficient and n as inputs) instead of specializing it to the
    /// scene's materials and effects.
    #[arg(long)]
    no_specialize: bool,
    /// The shared configuration flags; each one given replaces the scene's `[unit]` value.
    #[command(flatten)]
    config: ConfigArgs,
}

fn parse_bits(text: &str) -> Result<Vec<u32>, InputError> {
    let legal = "a width 6..=32 or a list like 8,10,12,16";
    text.split(',')
        .map(|p| {
            p.trim()
                .parse::<u32>()
                .map_err(|_| InputError::new("--bits", text, legal))
        })
        .collect()
}

/// `--eval`: one evaluation, or all three.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum EvalChoice {
    /// f64 with the continuous cosine and the exact coef(n).
    Exact,
    /// The bit-accurate model.
    Model,
    /// The generated Verilog in a simulator.
    Rtl,
    /// All three.
    All,
}

/// The evaluations a list of choices names.
fn evals(choices: &[EvalChoice]) -> BTreeSet<Evaluation> {
    choices
        .iter()
        .flat_map(|c| match c {
            EvalChoice::Exact => vec![Evaluation::Exact],
            EvalChoice::Model => vec![Evaluation::Model],
            EvalChoice::Rtl => vec![Evaluation::Rtl],
            EvalChoice::All => vec![Evaluation::Exact, Evaluation::Model, Evaluation::Rtl],
        })
        .collect()
}

fn parse_crop(text: &str) -> Result<[u32; 4], InputError> {
    let legal = "X,Y,W,H in pixels";
    let parts: Vec<u32> = text
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| InputError::new("--crop", text, legal))?;
    <[u32; 4]>::try_from(parts).map_err(|_| InputError::new("--crop", text, legal))
}

fn parse_size(text: &str) -> Result<[u32; 2], InputError> {
    let max = scene::format::MAX_SIDE;
    let legal = format!("WxH with W and H in 1..={max}, e.g. 256x256");
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| InputError::new("--size", text, legal.clone()))?;
    let side = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (1..=max).contains(v))
            .ok_or_else(|| InputError::new("--size", text, legal.clone()))
    };
    Ok([side(w)?, side(h)?])
}

/// Resizes a scene's image, scaling its strip crop by the same factors (at least one pixel,
/// kept inside the image).
fn resize(scene: &mut scene::format::Scene, [w, h]: [u32; 2]) {
    let (w0, h0) = (scene.image.width as u64, scene.image.height as u64);
    if let Some(strip) = scene.strip.as_mut() {
        let [x, y, cw, ch] = strip.crop;
        let sx = |v: u32| (v as u64 * w as u64 / w0) as u32;
        let sy = |v: u32| (v as u64 * h as u64 / h0) as u32;
        let (nx, ny) = (sx(x).min(w - 1), sy(y).min(h - 1));
        strip.crop = [nx, ny, sx(cw).clamp(1, w - nx), sy(ch).clamp(1, h - ny)];
    }
    scene.image.width = w;
    scene.image.height = h;
}

/// Runs `render`; exit 1 when the RTL disagrees with the model.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    crate::fsutil::check_output_dir(&args.out)?;
    let simulator = args.sim;
    let options = RenderOptions {
        bits: args
            .bits
            .as_deref()
            .map(parse_bits)
            .transpose()?
            .unwrap_or_default(),
        evals: evals(&args.eval.0),
        crop: args.crop.as_deref().map(parse_crop).transpose()?,
        simulator,
        specialize: !args.no_specialize,
    };
    let name = args.scene.to_string_lossy().into_owned();
    let text = std::fs::read_to_string(&args.scene)
        .map_err(|e| InputError::new("SCENE", &name, format!("a readable scene file ({e})")))?;
    let mut scene = scene::format::parse(&text).map_err(|e| e.into_input_error(&name))?;
    if let Some(size) = args.size.as_deref().map(parse_size).transpose()? {
        resize(&mut scene, size);
    }
    // The one configuration constructor checks the merged values.
    let unit = &mut scene.unit;
    let merged = args
        .config
        .config_over(&unit.config(unit.bits)?, unit.bits)?;
    (
        unit.form,
        unit.n_max,
        unit.n_frac,
        unit.overrides,
        unit.target,
        unit.pipeline,
        unit.reciprocal,
        unit.output,
    ) = (
        merged.form,
        merged.n_max,
        merged.n_frac,
        merged.overrides,
        merged.target,
        merged.pipeline,
        merged.reciprocal,
        merged.output,
    );
    let rendered = scene::render(&scene, &name, &options).map_err(|e| match e {
        RenderError::Input(e) => Failure::Input(e),
        RenderError::Rtl(msg) => Failure::Other(format!("rtl: {msg}")),
        RenderError::Io(e) => Failure::Io(e.to_string()),
    })?;
    scene::write_outputs(&args.out, &rendered)?;
    let status = i32::from(rendered.summary.widths.iter().any(|w| {
        w.rtl
            .as_ref()
            .is_some_and(|r| r.vector_mismatches > 0 || !r.png_identical)
    }));
    if print.json {
        print_json(&rendered.summary)?;
        return Ok(status);
    }
    for w in &rendered.summary.widths {
        let c = &w.counts;
        outln!(
            "W={:<2} {} pixels, {} specular samples, {} distinct (c, material) pairs, {} distinct vectors (saving x{:.1}); model vs exact: max {} levels, mean {:.4}, PSNR {}",
            w.bits,
            c.pixels,
            c.specular_samples,
            c.distinct_pairs,
            c.distinct_vectors,
            c.saving_factor,
            w.model_vs_exact.max_levels,
            w.model_vs_exact.mean_levels,
            w.model_vs_exact
                .psnr_db
                .map_or("inf (identical)".to_string(), |p| format!("{p:.2} dB")),
        )?;
        if let Some(rtl) = &w.rtl {
            outln!(
                "      rtl ({:?}): {} vectors simulated, {} mismatches, rtl.png {} model.png",
                rtl.simulator,
                c.vectors_simulated,
                rtl.vector_mismatches,
                if rtl.png_identical { "==" } else { "!=" }
            )?;
        }
    }
    for (path, _) in &rendered.files {
        outln!("wrote {}", args.out.join(path).display())?;
    }
    Ok(status)
}

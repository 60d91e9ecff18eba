//! Scenes: a small renderer that lights spheres and planes with the normalized modified
//! Schlick lobe evaluated three ways — exact f64, the bit-accurate model, the generated RTL in
//! a simulator — and shows the difference.
//!
//! Flow: [`format::parse`] → [`geometry::trace`] (one primary ray per pixel; the diffuse image
//! and the list of specular samples) → per width, [`specular::collect`] (distinct unit inputs)
//! → model and/or RTL on just those vectors → scatter → [`image::tonemap`] → PNGs, heat-map,
//! strip and a JSON summary ([`write_outputs`], atomic and deterministic).

pub mod format;
pub mod geometry;
pub mod image;
pub mod specular;
pub mod vec3;

use crate::error::InputError;
use format::Scene;
use image::{ErrorStats, Rgb8};
use serde::Serialize;
use specular::{Evaluation, Specialization, UnitSetup, Vectors};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Full scale of the strip's error row, in 8-bit levels (larger differences saturate).
pub const STRIP_ERROR_SCALE: u8 = 4;

/// Which simulator runs the RTL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Simulator {
    /// Verilator (the default; compiled, fast).
    Verilator,
    /// Icarus Verilog (independent second simulator).
    Icarus,
}

/// What to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Widths; empty means the scene's `unit.bits`.
    pub bits: Vec<u32>,
    /// Evaluations whose images are written.
    pub evals: BTreeSet<Evaluation>,
    /// Crop of the width strip; `None`: the scene's `[strip]`, else the whole image.
    pub crop: Option<[u32; 4]>,
    /// Simulator for the RTL evaluation.
    pub simulator: Simulator,
    /// Specialize the unit to the scene (default); `false` keeps the general design.
    pub specialize: bool,
}

/// Why a render failed.
#[derive(Debug)]
pub enum RenderError {
    /// Bad input (scene value or option): exit 2.
    Input(InputError),
    /// The simulator failed or is missing, or the RTL disagreed with the model: exit 1.
    Rtl(String),
    /// Writing the outputs failed.
    Io(std::io::Error),
}

impl From<InputError> for RenderError {
    fn from(e: InputError) -> Self {
        RenderError::Input(e)
    }
}

impl From<std::io::Error> for RenderError {
    fn from(e: std::io::Error) -> Self {
        RenderError::Io(e)
    }
}

/// One material as the unit sees it at one width.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct MaterialSummary {
    /// Name.
    pub name: String,
    /// Exponent.
    pub n: f64,
    /// The lobe model (only `modified` goes through the unit).
    pub model: &'static str,
    /// Whether the lobe is normalized.
    pub normalized: bool,
    /// Coefficient loaded (value); for a model other than `modified`, the exact coefficient
    /// its images use.
    pub coef: f64,
    /// Coefficient code (hex); empty for a model other than `modified` (nothing loaded).
    pub coef_hex: String,
    /// Exact continuous coefficient of the material's lobe model, for comparison.
    pub coef_exact: f64,
}

/// Counts of the sparse, deduplicated evaluation.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct Counts {
    /// Pixels in the image.
    pub pixels: u64,
    /// Pixels whose primary ray hits a front face.
    pub hit_pixels: u64,
    /// pixels × lights: what co-simulating every pixel for every light would run.
    pub full_frame_vectors: u64,
    /// (pixel, light) pairs that are hit, front-facing, lit and have a non-zero c code.
    pub specular_samples: u64,
    /// Distinct (c code, material) pairs among the samples.
    pub distinct_pairs: u64,
    /// Distinct unit inputs (c code, n, coef): the vectors evaluated (≤ distinct_pairs).
    pub distinct_vectors: u64,
    /// Vectors the RTL simulator ran (0 when the RTL was not evaluated).
    pub vectors_simulated: u64,
    /// full_frame_vectors / distinct_vectors.
    pub saving_factor: f64,
    /// specular_samples / distinct_vectors (the part due to deduplication alone).
    pub dedup_factor: f64,
}

/// The RTL image against the model image.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct RtlCheck {
    /// The simulator used.
    pub simulator: Simulator,
    /// RTL outputs differing from the model's, over the distinct vectors.
    pub vector_mismatches: u64,
    /// Whether the two PNG files are byte-identical.
    pub png_identical: bool,
    /// The simulated design's options in words (what it keeps as ports or constants).
    pub design: String,
}

/// Everything the summary says about one width.
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct WidthSummary {
    /// W.
    pub bits: u32,
    /// Hash of the datapath configuration.
    pub config_hash: String,
    /// How coefficients were chosen (`unit` or `continuous`).
    pub coef_kind: &'static str,
    /// Per material.
    pub materials: Vec<MaterialSummary>,
    /// How the hardware is specialized to the scene.
    pub specialization: Specialization,
    /// Sample and vector counts.
    pub counts: Counts,
    /// Largest |model − exact| over the distinct vectors, in output ulps (quantized inputs,
    /// the coefficient as loaded; the contract says ≤ 1).
    pub vector_max_error_ulps: f64,
    /// 8-bit model image against the exact image.
    pub model_vs_exact: ErrorStats,
    /// The RTL check, when the RTL was evaluated.
    pub rtl: Option<RtlCheck>,
    /// Files written for this width, relative to the output directory.
    pub files: Vec<String>,
}

/// The whole summary (`summary.json`).
#[derive(Clone, Debug, Serialize, schemars::JsonSchema, PartialEq)]
pub struct Summary {
    /// The scene file as given.
    pub scene: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The lobe's form.
    pub form: &'static str,
    /// Effects in use.
    pub effects: Vec<&'static str>,
    /// Evaluations written.
    pub evaluations: Vec<&'static str>,
    /// One entry per width.
    pub widths: Vec<WidthSummary>,
    /// The width strip, when several widths were rendered.
    pub strip: Option<String>,
    /// The strip's crop `[x, y, w, h]`.
    pub strip_crop: Option<[u32; 4]>,
}

/// A rendered scene, not yet written.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The summary.
    pub summary: Summary,
    /// Files to write: relative path and bytes.
    pub files: Vec<(PathBuf, Vec<u8>)>,
}

impl Simulator {
    fn cosim(self) -> crate::verify::cosim::Simulator {
        match self {
            Simulator::Verilator => crate::verify::cosim::Simulator::Verilator,
            Simulator::Icarus => crate::verify::cosim::Simulator::Icarus,
        }
    }
}

/// The generator's options for the design specialized to the scene.
pub fn rtl_options(spec: &Specialization) -> crate::rtl::RtlOptions {
    crate::rtl::RtlOptions {
        coef: match spec.constant_coef {
            Some(raw) if spec.normalize => crate::rtl::CoefMode::Constant(raw),
            _ => crate::rtl::CoefMode::Input,
        },
        constant_n: spec.constant_n,
        normalize: spec.normalize,
        ..crate::rtl::RtlOptions::default()
    }
}

/// The RTL outputs for `inputs`, through the co-simulation of the design specialized to the
/// scene. A missing simulator or a bad option is bad input (exit 2); anything else exit 1.
fn rtl_outputs(
    setup: &UnitSetup,
    inputs: &[crate::verify::contract::Input],
    simulator: Simulator,
) -> Result<Vec<u128>, RenderError> {
    use crate::verify::cosim::{CosimError, simulate_outputs};
    simulate_outputs(
        &setup.dp,
        &rtl_options(&setup.spec),
        inputs,
        simulator.cosim(),
    )
    .map_err(|e| match e {
        CosimError::MissingSimulator(e) | CosimError::Input(e) => RenderError::Input(e),
        other => RenderError::Rtl(other.to_string()),
    })
}

/// Renders a scene: every requested evaluation at every width, the heat-map, the strip and
/// the summary, all in memory.
pub fn render(
    scene: &Scene,
    scene_name: &str,
    options: &RenderOptions,
) -> Result<Rendered, RenderError> {
    let widths = if options.bits.is_empty() {
        vec![scene.unit.bits]
    } else {
        options.bits.clone()
    };
    let mut seen = BTreeSet::new();
    for &w in &widths {
        if !seen.insert(w) {
            return Err(InputError::new("--bits", w, "a list of distinct widths").into());
        }
    }
    // Build every datapath first: a bad width fails before any work.
    let setups: Vec<UnitSetup> = widths
        .iter()
        .map(|&w| {
            let setup = UnitSetup::new(scene, w)?;
            if options.specialize {
                Ok(setup)
            } else {
                setup.general()
            }
        })
        .collect::<Result<_, InputError>>()?;
    let crop = options
        .crop
        .or(scene.strip.as_ref().map(|s| s.crop))
        .unwrap_or([0, 0, scene.image.width, scene.image.height]);
    {
        let [x, y, w, h] = crop;
        let fits = w > 0
            && h > 0
            && x.checked_add(w).is_some_and(|r| r <= scene.image.width)
            && y.checked_add(h).is_some_and(|b| b <= scene.image.height);
        if !fits {
            return Err(InputError::new(
                "--crop",
                format!("{x},{y},{w},{h}"),
                format!(
                    "X,Y,W,H inside the {}x{} image",
                    scene.image.width, scene.image.height
                ),
            )
            .into());
        }
    }

    let frame = geometry::trace(scene);
    let exact = image::tonemap(&scene.image, &specular::exact_image(scene, &frame));
    let pixels = (frame.width as u64) * (frame.height as u64);
    let full_frame = pixels * scene.lights.len() as u64;
    let multi = widths.len() > 1;
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let mut summaries = Vec::new();
    let mut strip_panels: Vec<(Rgb8, String)> = Vec::new();

    for setup in &setups {
        let bits = setup.dp.config.bits;
        let dir = if multi {
            PathBuf::from(format!("w{bits:02}"))
        } else {
            PathBuf::new()
        };
        let vectors: Vectors = specular::collect(&frame, setup);
        let model_out = specular::model_outputs(setup, &vectors.inputs);
        let model = image::tonemap(
            &scene.image,
            &specular::scatter(&frame, setup, &vectors, &model_out),
        );
        let model_png = model.png();
        let vector_max_error_ulps = vectors
            .inputs
            .iter()
            .zip(&model_out)
            .map(|(&i, &o)| setup.error_ulps(i, o))
            .fold(0.0, f64::max);

        let mut rtl = None;
        let mut written = Vec::new();
        let mut push = |name: &str, bytes: Vec<u8>, written: &mut Vec<String>| {
            let path = dir.join(name);
            written.push(path.to_string_lossy().into_owned());
            files.push((path, bytes));
        };
        if options.evals.contains(&Evaluation::Exact) {
            push("exact.png", exact.png(), &mut written);
        }
        if options.evals.contains(&Evaluation::Model) {
            push("model.png", model_png.clone(), &mut written);
        }
        if options.evals.contains(&Evaluation::Rtl) && !vectors.inputs.is_empty() {
            let out = rtl_outputs(setup, &vectors.inputs, options.simulator)?;
            if out.len() != vectors.inputs.len() {
                return Err(RenderError::Rtl(format!(
                    "the simulator returned {} outputs for {} vectors",
                    out.len(),
                    vectors.inputs.len()
                )));
            }
            let mismatches = out.iter().zip(&model_out).filter(|(a, b)| a != b).count();
            let rtl_png = image::tonemap(
                &scene.image,
                &specular::scatter(&frame, setup, &vectors, &out),
            )
            .png();
            rtl = Some(RtlCheck {
                simulator: options.simulator,
                vector_mismatches: mismatches as u64,
                png_identical: rtl_png == model_png,
                design: rtl_options(&setup.spec).describe(),
            });
            push("rtl.png", rtl_png, &mut written);
            // The design that made the image, with its manifest (what was left out).
            let design = crate::rtl::generate(&setup.dp, &rtl_options(&setup.spec));
            for (name, text) in &design.files {
                push(
                    &format!("rtl/{name}"),
                    text.clone().into_bytes(),
                    &mut written,
                );
            }
            let manifest = design.manifest.text().into_bytes();
            push("rtl/manifest.json", manifest, &mut written);
        } else if options.evals.contains(&Evaluation::Rtl) {
            // Nothing specular to simulate: the RTL image is the model image by construction.
            rtl = Some(RtlCheck {
                simulator: options.simulator,
                vector_mismatches: 0,
                png_identical: true,
                design: "none: nothing specular to simulate".into(),
            });
            push("rtl.png", model_png.clone(), &mut written);
        }
        let model_vs_exact = image::compare(&model, &exact);
        if options.evals.contains(&Evaluation::Model) || options.evals.contains(&Evaluation::Rtl) {
            let heat = image::with_colour_bar(
                &image::heatmap(&model, &exact, model_vs_exact.max_levels),
                model_vs_exact.max_levels,
            );
            push("error_model_vs_exact.png", heat.png(), &mut written);
        }
        let distinct = vectors.inputs.len() as u64;
        let materials = scene
            .materials
            .iter()
            .enumerate()
            .map(|(m, mat)| MaterialSummary {
                name: mat.name.clone(),
                n: mat.n,
                model: mat.model.name(),
                normalized: setup.normalized[m],
                coef: match &setup.bypass[m] {
                    Some(b) => b.coef,
                    None if setup.spec.normalize => setup.dp.coef.value(setup.coef_raw[m] as u128),
                    None => 1.0,
                },
                coef_hex: match setup.bypass[m] {
                    Some(_) => String::new(),
                    None => format!("{:x}", setup.coef_raw[m]),
                },
                coef_exact: mat.model.coef(scene.unit.form, mat.n),
            })
            .collect();
        let ratio = |a: u64| {
            if distinct == 0 {
                0.0
            } else {
                a as f64 / distinct as f64
            }
        };
        summaries.push(WidthSummary {
            bits,
            config_hash: setup.dp.hash.clone(),
            coef_kind: setup.coef_kind,
            materials,
            specialization: setup.spec.clone(),
            counts: Counts {
                pixels,
                hit_pixels: frame.hit_pixels,
                full_frame_vectors: full_frame,
                specular_samples: vectors.samples,
                distinct_pairs: vectors.pairs,
                distinct_vectors: distinct,
                vectors_simulated: if rtl.is_some() { distinct } else { 0 },
                saving_factor: ratio(full_frame),
                dedup_factor: ratio(vectors.samples),
            },
            vector_max_error_ulps,
            model_vs_exact,
            rtl,
            files: written,
        });
        if multi {
            strip_panels.push((model, format!("W={bits}")));
        }
    }

    let mut strip_name = None;
    if multi {
        strip_panels.push((exact.clone(), "exact".into()));
        let panels: Vec<(&Rgb8, String)> =
            strip_panels.iter().map(|(i, l)| (i, l.clone())).collect();
        let zoom = scene.strip.as_ref().map_or(1, |s| s.zoom);
        // Below each panel its error against exact on one fixed scale, so widths compare.
        let heats: Vec<(Rgb8, String)> = strip_panels
            .iter()
            .map(|(i, _)| (image::heatmap(i, &exact, STRIP_ERROR_SCALE), "ERROR".into()))
            .collect();
        let heat_panels: Vec<(&Rgb8, String)> = heats.iter().map(|(i, l)| (i, l.clone())).collect();
        let [cx, cy, cw, ch] = crop;
        let strip = image::caption(
            &image::stack(
                &image::strip(&panels, crop, zoom),
                &image::strip(&heat_panels, crop, zoom),
            ),
            &format!(
                "Top: the model at each width W, and exact; crop {cw}x{ch} at ({cx},{cy}), zoom {zoom}. \
                 Bottom: per-pixel error against exact, black = 0, brightest = {STRIP_ERROR_SCALE} or more \
                 output levels (8-bit)."
            ),
        );
        files.push((PathBuf::from("strip.png"), strip.png()));
        strip_name = Some("strip.png".to_string());
    }
    let effects = [
        (scene.effects.specular, "specular"),
        (scene.effects.diffuse, "diffuse"),
        (scene.effects.normalization, "normalization"),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .map(|(_, name)| *name)
    .collect();
    let summary = Summary {
        scene: scene_name.to_string(),
        width: scene.image.width,
        height: scene.image.height,
        form: scene.unit.form.name(),
        effects,
        evaluations: options.evals.iter().map(|e| e.name()).collect(),
        widths: summaries,
        strip: strip_name,
        strip_crop: multi.then_some(crop),
    };
    let mut json = serde_json::to_vec_pretty(&crate::formats::versioned(&summary))
        .expect("summary serializes");
    json.push(b'\n');
    files.push((PathBuf::from("summary.json"), json));
    Ok(Rendered { summary, files })
}

impl crate::formats::PublicFormat for Summary {
    const NAME: &'static str = "render";
    // Version 1 carried `summary_version: 1` instead of the format keys.
    const VERSION: u32 = 2;
}

/// The files an earlier render left in `dir`, as its `summary.json` lists them (relative paths,
/// the summary itself included); empty when there is none.
fn previous_outputs(dir: &Path) -> Vec<PathBuf> {
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return Vec::new();
    };
    let Ok(old) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    // Version 1 wrote `summary_version`; later versions name their format.
    let ours = old["format"].as_str()
        == Some(&crate::formats::full_name(
            <Summary as crate::formats::PublicFormat>::NAME,
        ));
    if !ours && old.get("summary_version").is_none() {
        return Vec::new();
    }
    let mut owned = vec![PathBuf::from("summary.json")];
    if let Some(strip) = old["strip"].as_str() {
        owned.push(PathBuf::from(strip));
    }
    for width in old["widths"].as_array().into_iter().flatten() {
        for file in width["files"].as_array().into_iter().flatten() {
            if let Some(name) = file.as_str() {
                owned.push(PathBuf::from(name));
            }
        }
    }
    // Only plain relative paths inside the directory.
    owned.retain(|p| {
        p.components()
            .all(|c| matches!(c, std::path::Component::Normal(_)))
    });
    owned
}

/// Writes every file under `dir` as one set (each through a temporary file, all renamed into
/// place together, mode 0666 less the umask), and removes the files of an earlier render there
/// that this one does not write, so no stale image sits beside a new one.
pub fn write_outputs(dir: &Path, rendered: &Rendered) -> std::io::Result<()> {
    let previous = previous_outputs(dir);
    let mut out = crate::fsutil::OutputDir::create(dir)?;
    for (path, bytes) in &rendered.files {
        out.write(path, bytes)?;
    }
    out.commit_replacing(&previous)?;
    // Subdirectories (w08/, rtl/) an earlier render made and this one emptied.
    for name in &previous {
        let mut parent = name.parent();
        while let Some(p) = parent.filter(|p| !p.as_os_str().is_empty()) {
            let _ = std::fs::remove_dir(dir.join(p));
            parent = p.parent();
        }
    }
    Ok(())
}

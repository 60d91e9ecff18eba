//! Scenes through the RTL in Verilator: the RTL image is byte-identical to the model image,
//! the simulator runs only the distinct vectors, and a single-exponent specialized design
//! co-simulates bit-exact. Tiny scenes at W = 8 keep the builds short.

use schlick_rtl::scene::format::parse;
use schlick_rtl::scene::specular::Evaluation;
use schlick_rtl::scene::{RenderOptions, Simulator, render, rtl_options};
use std::path::Path;

const SCENE: &str = r#"schema = 1
[image]
width = 40
height = 30
tonemap = "reinhard"

[camera]
position = [0.0, 1.0, 6.0]
look_at = [0.0, 0.4, 0.0]
fov_deg = 45.0

[unit]
bits = 8

[[materials]]
name = "a"
n = 200

[[materials]]
name = "b"
n = 5
lobe = "blinn"

[[lights]]
type = "directional"
direction = [0.4, -1.0, -0.6]
intensity = 2.0

[[objects]]
type = "sphere"
center = [0.0, 0.7, 0.0]
radius = 0.7
material = "a"

[[objects]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "b"
"#;

fn all(specialize: bool) -> RenderOptions {
    RenderOptions {
        bits: vec![],
        evals: [Evaluation::Exact, Evaluation::Model, Evaluation::Rtl]
            .into_iter()
            .collect(),
        crop: None,
        simulator: Simulator::Verilator,
        specialize,
    }
}

fn file<'a>(r: &'a schlick_rtl::scene::Rendered, name: &str) -> &'a [u8] {
    &r.files
        .iter()
        .find(|(p, _)| p == Path::new(name))
        .unwrap_or_else(|| panic!("{name} not written"))
        .1
}

#[test]
fn tiny_scene_rtl_image_equals_model_image() {
    let scene = parse(SCENE).unwrap();
    let r = render(&scene, "tiny.toml", &all(true)).unwrap();
    let w = &r.summary.widths[0];
    let rtl = w.rtl.as_ref().expect("rtl evaluated");
    assert_eq!(rtl.vector_mismatches, 0);
    assert!(rtl.png_identical);
    assert_eq!(file(&r, "rtl.png"), file(&r, "model.png"));
    // The simulator ran the distinct vectors only: no more than the (c code, material) pairs.
    let c = &w.counts;
    assert_eq!(c.vectors_simulated, c.distinct_vectors);
    assert!(c.distinct_vectors <= c.distinct_pairs);
    assert!(c.distinct_vectors < c.specular_samples);
    assert!(c.distinct_vectors * 2 < c.pixels);
    // The design and its manifest are written beside the images.
    let manifest: serde_json::Value =
        serde_json::from_slice(file(&r, "rtl/manifest.json")).unwrap();
    assert!(manifest.is_object());
}

#[test]
fn single_exponent_specialized_design_is_bit_exact() {
    // One material: n and the coefficient become constants of the design.
    let text = SCENE.replace("material = \"b\"", "material = \"a\"");
    let scene = parse(&text).unwrap();
    let r = render(&scene, "single.toml", &all(true)).unwrap();
    let w = &r.summary.widths[0];
    assert_eq!(w.specialization.constant_n, Some(200));
    assert!(w.specialization.constant_coef.is_some());
    let options = rtl_options(&w.specialization);
    assert_eq!(options.constant_n, Some(200));
    let rtl = w.rtl.as_ref().unwrap();
    assert_eq!(rtl.vector_mismatches, 0);
    assert_eq!(file(&r, "rtl.png"), file(&r, "model.png"));
    // The general n multiplier is gone: the design has no n input port, and says so.
    let verilog = String::from_utf8(file(&r, "rtl/schlick_unit.v").to_vec()).unwrap();
    let ports = |name: &str| {
        verilog
            .lines()
            .any(|l| l.trim_start().starts_with("input") && l.contains(name))
    };
    assert!(ports("c_in"));
    assert!(!ports("n_in"), "no n port in the single-exponent design");
    assert!(!ports("coef_in"), "no coefficient port with one material");
    let manifest: serde_json::Value =
        serde_json::from_slice(file(&r, "rtl/manifest.json")).unwrap();
    assert_eq!(manifest["constant_n"], 200);
}

#[test]
fn unnormalized_scene_drops_the_coefficient_and_stays_bit_exact() {
    let text = SCENE.replace("[unit]", "[effects]\nnormalization = false\n\n[unit]");
    let scene = parse(&text).unwrap();
    let r = render(&scene, "raw.toml", &all(true)).unwrap();
    let w = &r.summary.widths[0];
    assert!(!w.specialization.normalize);
    assert_eq!(w.specialization.constant_n, None, "two exponents");
    let rtl = w.rtl.as_ref().unwrap();
    assert_eq!(rtl.vector_mismatches, 0);
    assert_eq!(file(&r, "rtl.png"), file(&r, "model.png"));
    let manifest: serde_json::Value =
        serde_json::from_slice(file(&r, "rtl/manifest.json")).unwrap();
    assert_eq!(manifest["normalize"], false);
    let ports = manifest["ports"].to_string();
    assert!(
        ports.contains("n_in") && !ports.contains("coef_in"),
        "{ports}"
    );
}

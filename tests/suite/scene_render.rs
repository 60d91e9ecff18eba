//! Rendering: the sparse deduplicated evaluation equals evaluating every sample, the counts
//! are consistent, outputs are deterministic, the strip and the command line work.

use schlick_rtl::scene::format::parse;
use schlick_rtl::scene::specular::{self, Evaluation, UnitSetup};
use schlick_rtl::scene::{RenderOptions, Simulator, geometry, render};
use std::collections::BTreeSet;
use std::process::Command;

/// Two lights, three materials (one unnormalized, one Phong, one Blinn), a plane and spheres.
const SCENE: &str = r#"schema = 1
[image]
width = 48
height = 32
ambient = [0.02, 0.02, 0.02]
tonemap = "reinhard"

[camera]
position = [0.0, 1.0, 6.0]
look_at = [0.0, 0.3, 0.0]
fov_deg = 50.0

[unit]
bits = 10

[[materials]]
name = "shiny"
n = 300
lobe = "phong"

[[materials]]
name = "soft"
n = 8
lobe = "blinn"
diffuse = [0.6, 0.2, 0.1]

[[materials]]
name = "raw"
n = 30
normalized = false

[[lights]]
type = "directional"
direction = [0.3, -1.0, -0.4]
intensity = 2.0

[[lights]]
type = "point"
position = [-2.0, 2.0, 2.0]
intensity = 8.0

[[objects]]
type = "sphere"
center = [-1.0, 0.6, 0.0]
radius = 0.6
material = "shiny"

[[objects]]
type = "sphere"
center = [0.9, 0.5, 0.3]
radius = 0.5
material = "raw"

[[objects]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "soft"
"#;

fn options(bits: &[u32], evals: &[Evaluation]) -> RenderOptions {
    RenderOptions {
        bits: bits.to_vec(),
        evals: evals.iter().copied().collect::<BTreeSet<_>>(),
        crop: None,
        simulator: Simulator::Verilator,
        specialize: true,
    }
}

#[test]
fn scattered_result_equals_evaluating_every_sample() {
    let scene = parse(SCENE).unwrap();
    let frame = geometry::trace(&scene);
    for bits in [6, 9, 12] {
        let setup = UnitSetup::new(&scene, bits).unwrap();
        let vectors = specular::collect(&frame, &setup);
        let outputs = specular::model_outputs(&setup, &vectors.inputs);
        let sparse = specular::scatter(&frame, &setup, &vectors, &outputs);
        let dense = specular::model_every_sample(&frame, &setup);
        assert_eq!(sparse, dense, "W={bits}");
        // Deduplication really happened, and is bounded by the pairs.
        assert!(vectors.inputs.len() as u64 <= vectors.pairs);
        assert!(vectors.pairs <= vectors.samples);
        assert!(vectors.samples <= frame.samples.len() as u64);
        assert!(
            vectors.inputs.windows(2).all(|w| w[0] < w[1]),
            "sorted, distinct"
        );
    }
}

#[test]
fn samples_come_only_from_lit_front_facing_hits() {
    let scene = parse(SCENE).unwrap();
    let frame = geometry::trace(&scene);
    let pixels = (frame.width * frame.height) as u64;
    assert!(frame.hit_pixels > 0 && frame.hit_pixels < pixels);
    assert!(frame.samples.iter().all(|s| s.c > 0.0 && s.c <= 1.0));
    assert!(frame.samples.len() as u64 <= 2 * frame.hit_pixels);
    // Background pixels (top row, above the horizon) have no samples.
    assert!(frame.samples.iter().all(|s| s.pixel >= frame.width));
    let no_spec = parse(&SCENE.replace("[unit]", "[effects]\nspecular = false\n\n[unit]")).unwrap();
    assert!(geometry::trace(&no_spec).samples.is_empty());
}

#[test]
fn specialization_follows_the_scene() {
    let scene = parse(SCENE).unwrap();
    let setup = UnitSetup::new(&scene, 10).unwrap();
    assert!(setup.spec.normalize);
    assert_eq!(setup.spec.constant_n, None);
    assert_eq!(setup.spec.constant_coef, None);
    // The unnormalized material loads exactly 1.0.
    assert_eq!(setup.coef_raw[2], 1u64 << setup.dp.coef.frac_bits);
    let off =
        parse(&SCENE.replace("[unit]", "[effects]\nnormalization = false\n\n[unit]")).unwrap();
    let setup = UnitSetup::new(&off, 10).unwrap();
    assert!(!setup.spec.normalize);
    // Without normalization the output is f rounded: the same as loading 1.0.
    let scene_in = parse(SCENE).unwrap();
    let with_coef = UnitSetup::new(&scene_in, 10).unwrap();
    for c in [1u64, 100, 700, 1024] {
        let input = schlick_rtl::verify::contract::Input {
            c,
            n: 30,
            coef: with_coef.coef_raw[2],
        };
        assert_eq!(setup.model_out(input), with_coef.model_out(input));
    }
    let single = parse(
        &SCENE
            .replace("material = \"raw\"", "material = \"shiny\"")
            .replace("material = \"soft\"", "material = \"shiny\""),
    )
    .unwrap();
    let setup = UnitSetup::new(&single, 10).unwrap();
    assert_eq!(setup.spec.constant_n, Some(300));
    assert!(setup.spec.constant_coef.is_some());
}

#[test]
fn render_is_deterministic_and_counts_add_up() {
    let scene = parse(SCENE).unwrap();
    let opts = options(&[10], &[Evaluation::Exact, Evaluation::Model]);
    let a = render(&scene, "t.toml", &opts).unwrap();
    let b = render(&scene, "t.toml", &opts).unwrap();
    assert_eq!(a.files, b.files);
    let names: Vec<String> = a
        .files
        .iter()
        .map(|(p, _)| p.display().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "exact.png",
            "model.png",
            "error_model_vs_exact.png",
            "summary.json"
        ]
    );
    let w = &a.summary.widths[0];
    let c = &w.counts;
    assert_eq!(c.pixels, 48 * 32);
    assert_eq!(c.full_frame_vectors, 2 * c.pixels);
    assert!(c.distinct_vectors > 0 && c.distinct_vectors <= c.distinct_pairs);
    assert_eq!(c.vectors_simulated, 0);
    assert!(
        w.vector_max_error_ulps <= 1.0,
        "contract on the scene's vectors"
    );
    assert!(w.model_vs_exact.max_levels <= 8);
    let json: serde_json::Value = serde_json::from_slice(&a.files[3].1).unwrap();
    assert_eq!(json["widths"][0]["counts"]["pixels"], 48 * 32);
    let png = png::Decoder::new(std::io::Cursor::new(a.files[1].1.clone()));
    let reader = png.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (48, 32));
}

#[test]
fn width_strip_puts_the_crop_side_by_side() {
    let scene = parse(SCENE).unwrap();
    let mut opts = options(&[6, 8, 12], &[Evaluation::Model]);
    opts.crop = Some([8, 8, 20, 12]);
    let r = render(&scene, "t.toml", &opts).unwrap();
    let strip = r
        .files
        .iter()
        .find(|(p, _)| p.ends_with("strip.png"))
        .unwrap();
    let png = png::Decoder::new(std::io::Cursor::new(strip.1.clone()));
    let reader = png.read_info().unwrap();
    // Four panels (three widths and exact) of 20 px, five gaps of 4; two rows (images and
    // their errors), each 12 px plus gaps and a label; then the caption explaining them.
    assert_eq!(reader.info().width, 4 * 20 + 5 * 4);
    let row = 12 + 2 * 4 + 7 * 2 + 2 * 4;
    assert!(reader.info().height > 2 * row + 16);
    assert!(r.files.iter().any(|(p, _)| p.ends_with("w06/model.png")));
    // Coarser widths are further from exact.
    let e: Vec<f64> = r
        .summary
        .widths
        .iter()
        .map(|w| w.model_vs_exact.mean_levels)
        .collect();
    assert!(e[0] >= e[2], "{e:?}");
    opts.bits = vec![8, 8];
    assert!(render(&scene, "t.toml", &opts).is_err());
}

#[test]
fn command_line_writes_images_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--bits",
            "8",
            "--eval",
            "exact,model",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "error_model_vs_exact.png",
            "exact.png",
            "model.png",
            "summary.json"
        ]
    );
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("distinct vectors"), "{stdout}");
}

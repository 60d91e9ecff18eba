//! Scene parsing: valid files, and every kind of bad file gets one clear line naming the line
//! and the field, with exit status 2 from the command line and nothing written.

use schlick_rtl::scene::format::{Light, Lobe, Object, SCHEMA_VERSION, parse};
use std::process::Command;

const TINY: &str = r#"schema = 1

[image]
width = 8
height = 6

[camera]
position = [0.0, 0.0, 5.0]
look_at = [0.0, 0.0, 0.0]

[[materials]]
name = "m"
n = 20
lobe = "blinn"

[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]

[[lights]]
type = "point"
position = [1.0, 2.0, 3.0]
color = [1.0, 0.5, 0.25]
intensity = 4.0

[[objects]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "m"

[[objects]]
type = "plane"
point = [0.0, -1.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "m"
"#;

/// The tiny scene with `from` replaced by `to` (which must occur).
fn with(from: &str, to: &str) -> String {
    assert!(TINY.contains(from), "{from}");
    TINY.replacen(from, to, 1)
}

fn err(text: &str) -> (usize, String, String) {
    let e = parse(text).expect_err("must be rejected");
    (e.line.expect("a line"), e.field, e.legal)
}

#[test]
fn valid_scene_with_defaults() {
    let s = parse(TINY).unwrap();
    assert_eq!(SCHEMA_VERSION, 1);
    assert_eq!((s.image.width, s.image.height), (8, 6));
    assert_eq!(s.unit.bits, 12);
    assert!(s.effects.specular && s.effects.diffuse && s.effects.normalization);
    assert_eq!(s.materials[0].lobe, Lobe::Blinn);
    assert_eq!(s.materials[0].diffuse, [0.5; 3]);
    assert!(matches!(s.lights[1], Light::Point { colour, .. } if colour == [1.0, 0.5, 0.25]));
    assert!(matches!(s.objects[1], Object::Plane { .. }));
    assert_eq!(s.object_material, vec![0, 0]);
    assert_eq!(s.camera.fov_deg, 45.0);
}

#[test]
fn shipped_scenes_parse() {
    for name in ["spheres", "grazing", "single"] {
        let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let spheres = std::fs::read_to_string(format!(
        "{}/scenes/spheres.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let s = parse(&spheres).unwrap();
    let ns: Vec<f64> = s.materials.iter().map(|m| m.n).collect();
    assert_eq!(ns, vec![1.0, 10.0, 100.0, 1000.0]);
    assert_eq!(s.lights.len(), 1);
    assert_eq!((s.image.width, s.image.height), (512, 512));
}

#[test]
fn unknown_fields_are_rejected_on_their_line() {
    assert_eq!(
        err(&with("n = 20", "n = 20\nshininess = 3")).0,
        14,
        "line of the unknown key"
    );
    let (line, field, legal) = err(&with("intensity = 4.0", "intensty = 4.0"));
    assert_eq!((line, field.as_str()), (24, "lights[1].intensty"));
    assert!(legal.contains("unknown field"), "{legal}");
    let (line, field, _) = err(&with("height = 6", "height = 6\ndpi = 3"));
    assert_eq!((line, field.as_str()), (6, "image.dpi"));
    let (line, field, _) = err(&with("schema = 1", "schema = 1\nversion = 1"));
    assert_eq!((line, field.as_str()), (2, "version"));
}

#[test]
fn out_of_range_values_name_the_field() {
    let cases = [
        ("n = 20", "n = 0", "materials[0].n", 13),
        ("n = 20", "n = 2000", "materials[0].n", 13),
        ("n = 20", "n = 2.5", "materials[0].n", 13),
        ("width = 8", "width = 0", "image.width", 4),
        ("radius = 1.0", "radius = -1.0", "objects[0].radius", 29),
        (
            "intensity = 4.0",
            "intensity = -4.0",
            "lights[1].intensity",
            24,
        ),
        (
            "color = [1.0, 0.5, 0.25]",
            "color = [1.0, 0.5, 2.0]",
            "lights[1].colour",
            23,
        ),
        (
            "normal = [0.0, 1.0, 0.0]",
            "normal = [0.0, 0.0, 0.0]",
            "objects[1].normal",
            35,
        ),
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at = [0.0, 0.0, 5.0]",
            "camera.look_at",
            9,
        ),
        ("schema = 1", "schema = 7", "schema", 1),
    ];
    for (from, to, field, line) in cases {
        let (l, f, _) = err(&with(from, to));
        assert_eq!((l, f.as_str()), (line, field), "{to}");
    }
    let unit = with("[[materials]]", "[unit]\nbits = 40\n\n[[materials]]");
    let (l, f, legal) = err(&unit);
    assert_eq!((l, f.as_str(), legal.as_str()), (12, "unit.bits", "6..=32"));
}

#[test]
fn malformed_files_are_errors_not_panics() {
    let (line, field, _) = err(&with("width = 8", "width = \"big\""));
    assert_eq!((line, field.as_str()), (4, "image.width"));
    let (_, field, legal) = err(&with("material = \"m\"\n\n[[objects]]", "\n[[objects]]"));
    assert_eq!(field, "objects[0].material");
    assert!(legal.contains("missing"), "{legal}");
    let (_, field, _) = err(&with("type = \"plane\"", "type = \"cone\""));
    assert_eq!(field, "objects[1].type");
    let (_, field, _) = err(&with("material = \"m\"", "material = \"gold\""));
    assert_eq!(field, "objects[0].material");
    let (line, _, _) = err(&with("[camera]", "[camera"));
    assert_eq!(line, 7);
    assert!(parse("").is_err());
    assert!(parse("schema = 1").is_err());
    let (_, field, _) = err(&with("name = \"m\"", "name = \"m\"\nname = \"x\""));
    assert!(field.contains("materials"), "{field}");
}

#[test]
fn command_line_reports_one_line_and_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.toml");
    std::fs::write(&scene, with("n = 20", "n = 0")).unwrap();
    let out_dir = dir.path().join("out");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
            .args(args)
            .output()
            .unwrap()
    };
    let scene_s = scene.to_str().unwrap();
    let out_s = out_dir.to_str().unwrap();
    let o = run(&["render", scene_s, "--eval", "model", "--out", out_s]);
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(":13: materials[0].n"), "{stderr}");
    assert!(stderr.contains("1..=1023"), "{stderr}");
    std::fs::write(&scene, TINY).unwrap();
    for bad in [
        vec!["--bits", "5"],
        vec!["--bits", "8,x"],
        vec!["--eval", "gpu"],
        vec!["--crop", "0,0,99,1"],
        vec!["--sim", "modelsim"],
    ] {
        let mut args = vec!["render", scene_s, "--out", out_s];
        args.extend(bad.iter());
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert_eq!(String::from_utf8(o.stderr).unwrap().lines().count(), 1);
    }
    assert!(!out_dir.exists(), "nothing written on bad input");
}

//! `compare`: the lobes' metrics against closed forms, the JSON schema, the `--phong-n`
//! round trip, bad input, the plots, and scenes whose materials name their lobe model.

use schlick_rtl::compare::{self, LobeModel, MODELS, half_width, level_angle, measure};
use schlick_rtl::math::reference::Form;
use schlick_rtl::scene::format::parse;
use schlick_rtl::scene::specular::{self, Evaluation, UnitSetup};
use schlick_rtl::scene::{RenderOptions, Simulator, geometry, render};
use std::collections::BTreeSet;
use std::f64::consts::{FRAC_PI_2, LN_2};
use std::process::{Command, Output};

const FORMS: [Form; 2] = [Form::Integral, Form::Printed];

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_schlick-rtl"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn phong_half_width_and_tail_are_closed_form() {
    for n in [1.0, 2.0, 7.0, 10.0, 100.0, 1000.0, 4095.0] {
        let row = measure(LobeModel::Phong, Form::Integral, n);
        let half = 0.5f64.powf(1.0 / n).acos().to_degrees();
        let tail = 0.01f64.powf(1.0 / n).acos().to_degrees();
        assert!(
            close(row.half_width_deg.unwrap(), half, 1e-10),
            "n={n}: {row:?}"
        );
        assert!(close(row.tail_deg.unwrap(), tail, 1e-10), "n={n}: {row:?}");
        assert_eq!(row.peak, 1.0);
    }
}

#[test]
fn equivalent_phong_exponent_of_phong_is_n_and_its_shape_error_is_zero() {
    for form in FORMS {
        for n in [1.0, 3.0, 10.0, 250.0, 1000.0] {
            let row = measure(LobeModel::Phong, form, n);
            let eq = row.equivalent_phong_n.unwrap();
            assert!(close(eq, n, 1e-9), "n={n}: {eq}");
            assert!(row.epicentre_max_rel_error < 1e-12, "{row:?}");
        }
    }
}

#[test]
fn schlick_half_width_and_tail_are_closed_form() {
    // c / (n − n·c + c) = L  ⇔  c = n·L / (1 − L + n·L): ½ at n/(n+1), 1 % at n/(n+99).
    for n in [1.0, 2.0, 10.0, 100.0, 1000.0] {
        let row = measure(LobeModel::Schlick, Form::Integral, n);
        let half = (n / (n + 1.0)).acos().to_degrees();
        let tail = (n / (n + 99.0)).acos().to_degrees();
        assert!(
            close(row.half_width_deg.unwrap(), half, 1e-10),
            "n={n}: {row:?}"
        );
        assert!(close(row.tail_deg.unwrap(), tail, 1e-10), "n={n}: {row:?}");
    }
}

#[test]
fn gauss_and_modified_half_widths_are_closed_form() {
    for n in [1.0, 10.0, 100.0, 1000.0] {
        let g = measure(LobeModel::Gauss, Form::Integral, n);
        let half = (2.0 * LN_2 / n).sqrt().to_degrees();
        assert!(
            close(g.half_width_deg.unwrap(), half, 1e-10),
            "n={n}: {g:?}"
        );
        // The integral form: c²·(1 + 0.4n) − 0.5c − 0.4n = 0 at half the peak.
        let a = 1.0 + 0.4 * n;
        let c = (0.5 + (0.25 + 4.0 * a * 0.4 * n).sqrt()) / (2.0 * a);
        let m = measure(LobeModel::Modified, Form::Integral, n);
        assert!(
            close(m.half_width_deg.unwrap(), c.acos().to_degrees(), 1e-9),
            "n={n}: {m:?}"
        );
        assert!((m.peak - 0.64).abs() < 1e-15);
    }
    // The Gaussian is not zero at 90°: at n = 1 it stays above 1 % (exp(−π²/8) ≈ 0.29).
    let g1 = measure(LobeModel::Gauss, Form::Integral, 1.0);
    assert_eq!(g1.tail_deg, None);
    assert!(g1.half_width_deg.is_some());
    let g10 = measure(LobeModel::Gauss, Form::Integral, 10.0);
    let tail = (2.0 * 100f64.ln() / 10.0).sqrt().to_degrees();
    assert!(close(g10.tail_deg.unwrap(), tail, 1e-10));
}

#[test]
fn every_lobe_decreases_from_its_peak() {
    for form in FORMS {
        for model in MODELS {
            for n in [1.0, 1.3, 10.0, 100.0, 1023.0] {
                let mut prev = f64::INFINITY;
                for k in 0..=20_000 {
                    let v = model.at_angle(form, FRAC_PI_2 * k as f64 / 20_000.0, n);
                    assert!(v <= prev, "{model:?} {form:?} n={n} k={k}");
                    prev = v;
                }
            }
        }
    }
}

#[test]
fn level_angle_is_none_when_the_lobe_stays_above() {
    assert_eq!(level_angle(|_| 1.0, 0.5), None);
    let at = level_angle(|p| 1.0 - p / FRAC_PI_2, 0.25).unwrap();
    assert!((at - 0.75 * FRAC_PI_2).abs() < 1e-15);
}

#[test]
fn schlick_epicentre_error_is_at_the_edge_and_matches_its_closed_form() {
    // S/P = 2S at the edge, where Phong is ½; S/P grows towards the edge.
    for n in [10.0, 100.0, 1000.0] {
        let row = measure(LobeModel::Schlick, Form::Integral, n);
        let c = 0.5f64.powf(1.0 / n);
        let expected = 2.0 * c / (n - n * c + c) - 1.0;
        assert!(
            close(row.epicentre_max_rel_error, expected, 1e-9),
            "{row:?} vs {expected}"
        );
        let edge = c.acos().to_degrees();
        assert!((row.epicentre_worst_deg - edge).abs() < 1e-9, "{row:?}");
    }
    // Large n: 2/(1 + ln 2) − 1, not the article's ≤ 10 %.
    let big = measure(LobeModel::Schlick, Form::Integral, 1e5);
    assert!((big.epicentre_max_rel_error - (2.0 / (1.0 + LN_2) - 1.0)).abs() < 1e-4);
}

#[test]
fn epicentre_error_is_the_maximum_of_a_brute_force_scan() {
    // The modified lobe's worst point is inside the epicentre, not at its edge.
    for form in FORMS {
        for n in [10.0, 100.0, 1000.0] {
            for model in [LobeModel::Modified, LobeModel::Gauss] {
                let row = measure(model, form, n);
                let edge = half_width(LobeModel::Phong, form, n).unwrap();
                let peak = model.peak(form, n);
                let brute = (0..=200_000)
                    .map(|k| edge * k as f64 / 200_000.0)
                    .map(|p| {
                        let ph = LobeModel::Phong.at_angle(form, p, n);
                        (model.at_angle(form, p, n) / peak / ph - 1.0).abs()
                    })
                    .fold(0.0f64, f64::max);
                assert!(
                    row.epicentre_max_rel_error >= brute - 1e-15,
                    "{row:?} < {brute}"
                );
                assert!(
                    row.epicentre_max_rel_error <= brute + 1e-7,
                    "{row:?} > {brute}"
                );
            }
        }
    }
    let m = measure(LobeModel::Modified, Form::Integral, 1000.0);
    let edge = half_width(LobeModel::Phong, Form::Integral, 1000.0).unwrap();
    assert!(m.epicentre_worst_deg < 0.9 * edge.to_degrees(), "{m:?}");
}

#[test]
fn normalizing_integrals_agree_with_independent_forms() {
    // Schlick: ∫₀¹ t²/(n − (n−1)t) dt = (n² ln n − 2n(n−1) + (n²−1)/2) / (n−1)³.
    for n in [2.0, 10.0, 100.0] {
        let b: f64 = n - 1.0;
        let closed = (n * n * n.ln() - 2.0 * n * b + (n * n - 1.0) / 2.0) / b.powi(3);
        let q = LobeModel::Schlick.int_hemisphere(Form::Integral, n);
        assert!(close(q, closed, 1e-8), "n={n}: {q} vs {closed}");
    }
    assert!(close(
        LobeModel::Schlick.int_hemisphere(Form::Integral, 1.0),
        1.0 / 3.0,
        1e-12
    ));
    // Gauss: a plain midpoint rule in θ.
    for n in [1.0, 30.0, 1000.0] {
        let k = 400_000;
        let h = FRAC_PI_2 / k as f64;
        let mid: f64 = (0..k)
            .map(|i| {
                let t = (i as f64 + 0.5) * h;
                (-0.5 * n * t * t).exp() * t.cos() * t.sin() * h
            })
            .sum();
        let q = LobeModel::Gauss.int_hemisphere(Form::Integral, n);
        assert!(close(q, mid, 1e-8), "n={n}: {q} vs {mid}");
    }
    // Phong's 1/(n+2) is what the modified lobe's quadrature machinery gives too.
    for n in [1.0, 50.0] {
        let f = |t: f64| t * t.powf(n);
        let q = schlick_rtl::math::quadrature::integrate(f, 0.0, 1.0, 1e-14);
        assert!(close(
            LobeModel::Phong.int_hemisphere(Form::Printed, n),
            q,
            1e-12
        ));
    }
}

#[test]
fn json_rows_have_the_documented_keys() {
    let v = json(&["compare", "--n", "1,10,100", "--json"]);
    assert_eq!(v["form"], "integral");
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    let keys: BTreeSet<&str> = [
        "n",
        "model",
        "peak",
        "half_width_deg",
        "tail_deg",
        "epicentre_max_rel_error",
        "epicentre_worst_deg",
        "equivalent_phong_n",
    ]
    .into_iter()
    .collect();
    for (i, row) in rows.iter().enumerate() {
        let got: BTreeSet<&str> = row
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        assert_eq!(got, keys, "row {i}");
        assert_eq!(row["model"], MODELS[i % 4].name());
        assert_eq!(row["n"], [1.0, 10.0, 100.0][i / 4]);
        assert!(row["peak"].as_f64().unwrap() > 0.0);
        assert!(row["epicentre_max_rel_error"].as_f64().unwrap() >= 0.0);
    }
    // The Gaussian at n = 1 never falls to 1 % within 90°: null.
    assert!(rows[3]["tail_deg"].is_null());
    assert!(rows[7]["tail_deg"].as_f64().is_some());
    // The same figures as the library.
    let lib = compare::compare(Form::Printed, &[100.0]);
    let v = json(&["compare", "--n", "100", "--form", "printed", "--json"]);
    for (row, lib) in v["rows"].as_array().unwrap().iter().zip(&lib) {
        assert_eq!(row["half_width_deg"].as_f64(), lib.half_width_deg);
        assert_eq!(row["equivalent_phong_n"].as_f64(), lib.equivalent_phong_n);
    }
}

#[test]
fn text_output_is_a_table_with_every_model() {
    let out = run(&["compare", "--n", "50"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    for model in MODELS {
        assert!(
            text.lines()
                .any(|l| l.contains(model.name()) && l.trim_start().starts_with("50"))
        );
    }
    assert!(text.contains("half-width"));
}

#[test]
fn phong_n_round_trips_through_the_equivalent_exponent() {
    for form in FORMS {
        for n0 in [1u32, 7, 89, 250, 1000] {
            let eq = measure(LobeModel::Modified, form, f64::from(n0))
                .equivalent_phong_n
                .unwrap();
            let v = json(&[
                "compare",
                "--phong-n",
                &format!("{eq:.17}"),
                "--form",
                form.name(),
                "--json",
            ]);
            assert_eq!(v["modified_n"], n0, "{form:?} n0={n0}: {v}");
            assert!(
                v["half_width_error_deg"].as_f64().unwrap().abs() < 1e-9,
                "{v}"
            );
            assert_eq!(v["within_range"], true);
        }
    }
    // A Phong lobe narrower than the unit's narrowest: the nearest end, flagged.
    let v = json(&["compare", "--phong-n", "100000", "--n-max", "100", "--json"]);
    assert_eq!(v["modified_n"], 100);
    assert_eq!(v["within_range"], false);
    assert!(v["half_width_error_deg"].as_f64().unwrap() > 0.0);
    // The nearest integer: between two exponents it picks the closer half-width.
    let m = compare::match_phong(Form::Integral, 100.0, 1023);
    for other in [m.modified_n - 1, m.modified_n + 1] {
        let w = half_width(LobeModel::Modified, Form::Integral, f64::from(other)).unwrap();
        assert!((w.to_degrees() - m.phong_half_width_deg).abs() >= m.half_width_error_deg.abs());
    }
}

/// Exit status 2 and one stderr line naming the flag and the legal range.
fn refused(args: &[&str], field: &str, legal: &str) {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(
        stderr.contains(field) && stderr.contains(legal),
        "{args:?}: {stderr}"
    );
    assert!(out.stdout.is_empty(), "{args:?}");
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    refused(&["compare", "--n", "0"], "--n", "1..=1023");
    refused(&["compare", "--n", "2000"], "--n", "1..=1023");
    refused(&["compare", "--n", "10,x"], "--n", "1..=1023");
    refused(&["compare", "--n", "5", "--n-max", "4"], "--n", "1..=4");
    refused(&["compare", "--n-max", "5000"], "--n-max", "1..=4095");
    refused(
        &["compare", "--phong-n", "0.5"],
        "--phong-n",
        "[1, 1000000]",
    );
    refused(
        &["compare", "--phong-n", "NaN"],
        "--phong-n",
        "[1, 1000000]",
    );
    refused(
        &["compare", "--phong-n", "lots"],
        "--phong-n",
        "[1, 1000000]",
    );
    refused(
        &["compare", "--form", "sideways"],
        "--form",
        "integral, printed",
    );
    refused(
        &["compare", "--n", "10", "--phong-n", "10"],
        "--phong-n",
        "--n",
    );
}

#[cfg(unix)]
#[test]
fn plots_are_written_deterministically_with_the_umask() {
    use std::os::unix::fs::PermissionsExt;
    let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
    for d in &dirs {
        let status = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "umask 027 && exec \"$0\" compare --n 10 --out {}",
                d.path().join("plots").display()
            ))
            .arg(env!("CARGO_BIN_EXE_schlick-rtl"))
            .stdout(std::process::Stdio::null())
            .status()
            .unwrap();
        assert!(status.success());
    }
    let names = [
        "lobes_linear.svg",
        "lobes_linear.png",
        "lobes_log.svg",
        "lobes_log.png",
        "equivalent_phong_n.svg",
        "equivalent_phong_n.png",
    ];
    let listed: BTreeSet<String> = std::fs::read_dir(dirs[0].path().join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(listed, names.iter().map(|s| s.to_string()).collect());
    for name in names {
        let a = dirs[0].path().join("plots").join(name);
        let bytes = std::fs::read(&a).unwrap();
        if name.ends_with(".png") {
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{name}");
        } else {
            let text = String::from_utf8(bytes.clone()).unwrap();
            assert!(
                text.starts_with("<svg") && text.contains("Schlick"),
                "{name}"
            );
        }
        assert!(bytes.len() > 5000, "{name}: {} bytes", bytes.len());
        assert_eq!(
            bytes,
            std::fs::read(dirs[1].path().join("plots").join(name)).unwrap()
        );
        let mode = std::fs::metadata(&a).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640, "{name}: {mode:o}");
    }
}

/// One sphere per lobe model, each with its own n, lit from over the camera's shoulder.
fn scene(models: &[&str]) -> String {
    let mut s = String::from(
        r#"schema = 1
[image]
width = 64
height = 24
[camera]
position = [0.0, 0.0, 12.0]
look_at = [0.0, 0.0, 0.0]
fov_deg = 20.0
[unit]
bits = 10
[[lights]]
type = "directional"
direction = [0.3, -0.3, -1.0]
intensity = 2.0
"#,
    );
    for (i, m) in models.iter().enumerate() {
        let x = -3.3 + 2.2 * i as f64;
        let model = if m.is_empty() {
            String::new()
        } else {
            format!("model = \"{m}\"\n")
        };
        s += &format!(
            "[[materials]]\nname = \"m{i}\"\nn = {}\n{model}[[objects]]\ntype = \"sphere\"\ncenter = [{x}, 0.0, 0.0]\nradius = 1.0\nmaterial = \"m{i}\"\n",
            20 + 10 * i
        );
    }
    s
}

#[test]
fn scene_materials_name_their_lobe_model() {
    let s = parse(&scene(&["phong", "schlick", "", "gauss"])).unwrap();
    let models: Vec<LobeModel> = s.materials.iter().map(|m| m.model).collect();
    assert_eq!(
        models,
        [
            LobeModel::Phong,
            LobeModel::Schlick,
            LobeModel::Modified,
            LobeModel::Gauss
        ]
    );
    let path = format!("{}/scenes/lobes.toml", env!("CARGO_MANIFEST_DIR"));
    let lobes = parse(&std::fs::read_to_string(path).unwrap()).unwrap();
    let models: Vec<LobeModel> = lobes.materials.iter().map(|m| m.model).collect();
    assert_eq!(models, MODELS);
    assert!(lobes.materials.iter().all(|m| m.n == lobes.materials[0].n));
}

#[test]
fn unknown_model_is_rejected_naming_the_field_and_the_legal_values() {
    for bad in ["\"blinn\"", "3", "\"Phong\""] {
        let text =
            scene(&["phong", "schlick"]).replace("model = \"schlick\"", &format!("model = {bad}"));
        let e = parse(&text).unwrap_err();
        assert_eq!(e.field, "materials[1].model", "{e}");
        assert_eq!(e.value, bad, "{e}");
        for name in ["phong", "schlick", "modified", "gauss"] {
            assert!(e.legal.contains(name), "{e}");
        }
        let line = text
            .lines()
            .position(|l| l.starts_with("model =") && l.contains(bad))
            .unwrap()
            + 1;
        assert_eq!(e.line, Some(line), "{e}");
    }
    // On the command line: one line, exit 2, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, scene(&["gaussian"])).unwrap();
    let out_dir = dir.path().join("out");
    let out = run(&[
        "render",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("materials[0].model") && stderr.contains("gauss"),
        "{stderr}"
    );
    assert!(!out_dir.exists());
}

#[test]
fn only_the_modified_lobe_goes_through_the_unit() {
    let s = parse(&scene(&["phong", "schlick", "modified", "gauss"])).unwrap();
    let frame = geometry::trace(&s);
    let setup = UnitSetup::new(&s, 10).unwrap();
    let vectors = specular::collect(&frame, &setup);
    assert!(!vectors.inputs.is_empty());
    // Material 2 has n = 40: every vector is its.
    assert!(
        vectors.inputs.iter().all(|i| i.n == 40),
        "{:?}",
        &vectors.inputs[..3]
    );
    assert_eq!(setup.spec.constant_n, Some(40));
    // The sparse path still equals the model at every sample.
    let outputs = specular::model_outputs(&setup, &vectors.inputs);
    let sparse = specular::scatter(&frame, &setup, &vectors, &outputs);
    assert_eq!(sparse, specular::model_every_sample(&frame, &setup));
    // The bypassed materials' pixels carry their exact lobe: identical to the exact image.
    let exact = specular::exact_image(&s, &frame);
    let spheres = [0u32, 1, 3];
    let mut compared = 0;
    for smp in frame
        .samples
        .iter()
        .filter(|x| spheres.contains(&x.material))
    {
        let p = smp.pixel as usize;
        assert_eq!(sparse[p], exact[p]);
        compared += 1;
    }
    assert!(compared > 20);
    // The model changes the picture: the same scene all modified renders differently.
    let all = parse(&scene(&["", "", "", ""])).unwrap();
    assert_ne!(specular::exact_image(&all, &geometry::trace(&all)), exact);
}

#[test]
fn a_scene_of_other_lobes_renders_with_the_exact_lobe_in_the_model_image() {
    let s = parse(&scene(&["phong", "gauss"])).unwrap();
    let options = RenderOptions {
        bits: vec![],
        evals: [Evaluation::Exact, Evaluation::Model].into_iter().collect(),
        crop: None,
        simulator: Simulator::Verilator,
        specialize: true,
    };
    let r = render(&s, "t.toml", &options).unwrap();
    let w = &r.summary.widths[0];
    assert_eq!(w.counts.distinct_vectors, 0);
    assert!(w.counts.hit_pixels > 0);
    assert_eq!(w.model_vs_exact.pixels_differing, 0);
    let file = |name: &str| &r.files.iter().find(|(p, _)| p.ends_with(name)).unwrap().1;
    assert_eq!(file("exact.png"), file("model.png"));
    assert_eq!(w.materials[0].model, "phong");
    assert_eq!(w.materials[1].model, "gauss");
    // Phong normalized: (n + 2) / 2π.
    let phong = w.materials[0].coef;
    assert!(
        close(phong, 22.0 / (2.0 * std::f64::consts::PI), 1e-12),
        "{phong}"
    );
    assert!(w.materials[0].coef_hex.is_empty());
}

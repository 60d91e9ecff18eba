//! The scene file format, schema version 1 (documented in `docs/scenes.md`).
//!
//! Parsing is two passes: serde/toml reads the text into typed tables (rejecting unknown
//! fields, missing fields and wrong types), then `validate` checks every value against its
//! legal range. Every error names the line and the field (`lights[1].intensity`), so a bad
//! scene gets one line on the command line and exit status 2.

use super::vec3::{self, Vec3};
use crate::datapath::{Config, MAX_BITS, MAX_N, MIN_BITS, Overrides};
use crate::error::InputError;
use crate::math::reference::Form;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use toml::Spanned;

/// The schema version this build reads.
pub const SCHEMA_VERSION: u32 = 1;
/// Largest image side, in pixels.
pub const MAX_SIDE: u32 = 4096;
/// Largest magnitude of any coordinate.
pub const MAX_COORD: f64 = 1e6;
/// Largest light intensity.
pub const MAX_INTENSITY: f64 = 1e9;

/// An RGB triple (linear).
pub type Rgb = [f64; 3];

/// How linear radiance becomes an 8-bit value (before the sRGB curve).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Tonemap {
    /// `min(1, exposure·L)`: highlights clip.
    #[default]
    Clamp,
    /// `x/(1+x)` with x = exposure·L: bright highlights keep their gradation.
    Reinhard,
}

/// Where the specular lobe is centred.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Lobe {
    /// c = R·V, R the mirror direction of the light about the normal.
    #[default]
    Phong,
    /// c = N·H, H the half vector of light and view.
    Blinn,
}

/// `[image]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Radiance where no object is hit.
    #[serde(default)]
    pub background: Rgb,
    /// Ambient light, times the diffuse albedo.
    #[serde(default)]
    pub ambient: Rgb,
    /// Scale applied to radiance before the tone curve.
    #[serde(default = "one")]
    pub exposure: f64,
    /// The tone curve.
    #[serde(default)]
    pub tonemap: Tonemap,
}

/// `[camera]`: a pinhole.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Eye position.
    pub position: Vec3,
    /// The point the camera looks at.
    pub look_at: Vec3,
    /// Up direction (need not be orthogonal to the view).
    #[serde(default = "y_up")]
    pub up: Vec3,
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov_deg: f64,
}

/// `[unit]`: the shading unit the model and the RTL are built for.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Unit {
    /// W (`--bits` overrides it).
    #[serde(default = "default_bits")]
    pub bits: u32,
    /// Which reading of the lobe.
    #[serde(default)]
    pub form: Form,
    /// Largest exponent the unit accepts.
    #[serde(default = "default_n_max")]
    pub n_max: u32,
    /// Fraction bits of n.
    #[serde(default)]
    pub n_frac: u32,
    /// Per-stage width overrides (from the command line; not a scene field).
    #[serde(skip)]
    pub overrides: Overrides,
    /// The target whose clock the pipeline is cut for (from the command line).
    #[serde(skip)]
    pub target: crate::eda::target::Target,
    /// How the pipeline is cut (from the command line).
    #[serde(skip)]
    pub pipeline: crate::datapath::graph::Pipeline,
    /// The reciprocal method (`newton`, `table`, `digit`).
    #[serde(default)]
    pub reciprocal: crate::datapath::output::Reciprocal,
    /// The output format (`fixed`, `float`, `binary16`, `binary32`).
    #[serde(default)]
    pub output: crate::datapath::output::OutputFormat,
}

impl Default for Unit {
    fn default() -> Self {
        Unit {
            bits: default_bits(),
            form: Form::Integral,
            n_max: default_n_max(),
            n_frac: 0,
            overrides: Overrides::default(),
            target: Default::default(),
            pipeline: Default::default(),
            reciprocal: Default::default(),
            output: Default::default(),
        }
    }
}

impl Unit {
    /// The datapath configuration at width `bits`.
    pub fn config(&self, bits: u32) -> Result<Config, InputError> {
        Ok(Config::build(
            bits,
            self.form,
            self.n_max,
            self.n_frac,
            self.overrides.clone(),
        )?
        .scheduled(self.target, self.pipeline)
        .with_unit(self.reciprocal, self.output))
    }
}

/// `[effects]`: what the scene uses; the hardware is specialized to it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Specular term (the unit). Off: no vectors, no RTL.
    #[serde(default = "yes")]
    pub specular: bool,
    /// Lambertian diffuse term.
    #[serde(default = "yes")]
    pub diffuse: bool,
    /// Energy normalization; off: every material is unnormalized (no coefficient multiplier).
    #[serde(default = "yes")]
    pub normalization: bool,
}

impl Default for Effects {
    fn default() -> Self {
        Effects {
            specular: true,
            diffuse: true,
            normalization: true,
        }
    }
}

/// `[strip]`: the crop the width strip shows.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strip {
    /// `[x, y, width, height]` in pixels.
    pub crop: [u32; 4],
    /// Integer magnification of each panel (nearest neighbour), so single codes show.
    #[serde(default = "one_u32")]
    pub zoom: u32,
}

/// `[[materials]]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Unique name objects refer to.
    pub name: String,
    /// Diffuse albedo, each channel in [0, 1].
    #[serde(default = "grey")]
    pub diffuse: Rgb,
    /// Specular colour, each channel in [0, 1].
    #[serde(default = "white")]
    pub specular: Rgb,
    /// Specular exponent.
    pub n: f64,
    /// Lobe placement.
    #[serde(default)]
    pub lobe: Lobe,
    /// Whether the lobe is energy-normalized (coefficient loaded).
    #[serde(default = "yes")]
    pub normalized: bool,
    /// Which lobe: `modified` (default) goes through the unit; `phong`, `schlick` and `gauss`
    /// are evaluated exactly (f64) in every image, for a side-by-side look.
    #[serde(default)]
    pub model: crate::compare::LobeModel,
}

/// `[[lights]]` (`type = "directional"` or `"point"`).
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Parallel light; `direction` is the way the light travels.
    Directional {
        /// Direction of travel (towards the scene).
        direction: Vec3,
        /// Colour.
        colour: Rgb,
        /// Irradiance on a surface facing the light.
        intensity: f64,
    },
    /// Point light with inverse-square falloff.
    Point {
        /// Position.
        position: Vec3,
        /// Colour.
        colour: Rgb,
        /// Intensity: irradiance at unit distance.
        intensity: f64,
    },
}

/// `[[objects]]` (`type = "sphere"` or `"plane"`).
#[derive(Clone, Debug, PartialEq)]
pub enum Object {
    /// A sphere.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius (> 0).
        radius: f64,
        /// Material name.
        material: String,
    },
    /// A one-sided infinite plane (its back face is not lit).
    Plane {
        /// Any point of the plane.
        point: Vec3,
        /// Front-face normal.
        normal: Vec3,
        /// Material name.
        material: String,
    },
}

// The fields of each `type`, read after the tag is taken off (serde's internally tagged
// enums lose the key of a wrongly typed value; this keeps it).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DirectionalFields {
    direction: Vec3,
    #[serde(default = "white", alias = "color")]
    colour: Rgb,
    #[serde(default = "one")]
    intensity: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointFields {
    position: Vec3,
    #[serde(default = "white", alias = "color")]
    colour: Rgb,
    #[serde(default = "one")]
    intensity: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFields {
    center: Vec3,
    radius: f64,
    material: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaneFields {
    point: Vec3,
    normal: Vec3,
    material: String,
}

impl Object {
    /// The material name it refers to.
    pub fn material(&self) -> &str {
        match self {
            Object::Sphere { material, .. } | Object::Plane { material, .. } => material,
        }
    }
}

/// The file's top level: each table kept raw with its header's span, then read into its type
/// one by one so that every error knows the table (and array index) it comes from.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    schema: Spanned<u32>,
    image: Spanned<toml::Table>,
    camera: Spanned<toml::Table>,
    #[serde(default)]
    unit: Option<Spanned<toml::Table>>,
    #[serde(default)]
    effects: Option<Spanned<toml::Table>>,
    #[serde(default)]
    strip: Option<Spanned<toml::Table>>,
    #[serde(default)]
    materials: Vec<Spanned<toml::Table>>,
    #[serde(default)]
    lights: Vec<Spanned<toml::Table>>,
    #[serde(default)]
    objects: Vec<Spanned<toml::Table>>,
}

/// A parsed and validated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// `[image]`.
    pub image: Image,
    /// `[camera]`.
    pub camera: Camera,
    /// `[unit]`.
    pub unit: Unit,
    /// `[effects]`.
    pub effects: Effects,
    /// `[strip]`, if given.
    pub strip: Option<Strip>,
    /// Materials in file order.
    pub materials: Vec<Material>,
    /// Lights in file order.
    pub lights: Vec<Light>,
    /// Objects in file order.
    pub objects: Vec<Object>,
    /// For each object, the index of its material.
    pub object_material: Vec<usize>,
}

impl Scene {
    /// Whether material `m` is rendered normalized (the material asks and the scene allows).
    pub fn normalized(&self, m: usize) -> bool {
        self.effects.normalization && self.materials[m].normalized
    }
}

/// A scene error: where, which field, what was found, what is legal. An empty `value` marks a
/// problem that is not a bad value (unknown or repeated key, syntax): `legal` then says what
/// is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// Dotted field path (`materials[2].n`), or the toml construct that failed.
    pub field: String,
    /// The offending value as written.
    pub value: String,
    /// What is legal.
    pub legal: String,
}

impl SceneError {
    /// Into the CLI's one-line error, prefixed with the file name.
    pub fn into_input_error(self, file: &str) -> InputError {
        let at = match self.line {
            Some(line) => format!("{file}:{line}: {}", self.field),
            None => format!("{file}: {}", self.field),
        };
        if self.value.is_empty() {
            InputError::described(at, self.legal)
        } else {
            InputError::new(at, self.value, self.legal)
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        if self.value.is_empty() {
            return write!(f, "{}: {}", self.field, self.legal);
        }
        write!(
            f,
            "invalid {}: {} (legal: {})",
            self.field, self.value, self.legal
        )
    }
}

impl std::error::Error for SceneError {}

fn one() -> f64 {
    1.0
}
fn one_u32() -> u32 {
    1
}
fn yes() -> bool {
    true
}
fn y_up() -> Vec3 {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f64 {
    45.0
}
fn default_bits() -> u32 {
    12
}
fn default_n_max() -> u32 {
    1023
}
fn grey() -> Rgb {
    [0.5; 3]
}
fn white() -> Rgb {
    [1.0; 3]
}

/// 1-based line of byte offset `at`.
fn line_of(src: &str, at: usize) -> usize {
    src.as_bytes()[..at.min(src.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The table path in force at line `line` (`lights[1]`), from the headers above it.
fn table_path(src: &str, line: usize) -> String {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut path = String::new();
    for text in src.lines().take(line) {
        let t = text.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split_once("]]")) {
            let name = name.0.trim().to_string();
            let k = counts.entry(name.clone()).or_insert(0);
            path = format!("{name}[{k}]");
            *k += 1;
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split_once(']')) {
            path = name.0.trim().to_string();
        }
    }
    path
}

/// What is wrong, in plain words, when a toml/serde message is about a key rather than a value
/// (unknown, repeated or missing); `None` for a bad value.
fn problem(message: &str) -> Option<String> {
    let first = message.lines().next().unwrap_or("");
    if let Some(rest) = first.strip_prefix("unknown field") {
        return Some(match rest.split_once("expected") {
            Some((_, list)) => format!(
                "unknown field; this table takes {}",
                list.trim().replace('`', "")
            ),
            None => "unknown field".to_string(),
        });
    }
    if first.starts_with("duplicate key") {
        return Some("given twice; each key may appear once in its table".into());
    }
    if first.starts_with("missing field") {
        return Some("required, and missing".into());
    }
    None
}

/// serde's `invalid type: string "six", expected u32` as what is legal, in words.
fn expected_in_words(message: &str) -> String {
    let Some((_, expected)) = message.split_once(", expected ") else {
        return message.to_string();
    };
    let kind = match expected.trim() {
        "u32" | "u64" | "usize" => "a whole number ≥ 0",
        "f64" | "f32" => "a number",
        "a boolean" | "bool" => "true or false",
        other => other,
    };
    kind.replace('`', "")
}

/// Turns a toml/serde error into a [`SceneError`] naming the line and the field.
fn from_toml(src: &str, err: &toml::de::Error) -> SceneError {
    let message = err.message().trim().to_string();
    let Some(span) = err.span() else {
        return SceneError {
            line: None,
            field: "scene".into(),
            value: message,
            legal: format!("a TOML scene of schema {SCHEMA_VERSION} (see docs/scenes.md)"),
        };
    };
    let line = line_of(src, span.start);
    let text = src.get(span.clone()).unwrap_or("").trim();
    let line_text = src.lines().nth(line - 1).unwrap_or("");
    let key = match line_text.split_once('=') {
        Some((k, _)) if !line_text.trim_start().starts_with('[') => k.trim().to_string(),
        _ => String::new(),
    };
    // Missing fields are reported on the table; unknown ones carry the key in the message.
    let named = message
        .split('`')
        .nth(1)
        .filter(|_| message.starts_with("unknown field") || message.starts_with("missing field"))
        .map(str::to_string);
    let table = table_path(src, line);
    let leaf = named.unwrap_or(key);
    let field = match (table.is_empty(), leaf.is_empty()) {
        (true, true) => "scene".to_string(),
        (true, false) => leaf,
        (false, true) => table,
        (false, false) => format!("{table}.{leaf}"),
    };
    let first = message.lines().next().unwrap_or("");
    let words = |s: &str| s.replace('`', "");
    let described = problem(first);
    let syntax = described.is_none()
        && ["unclosed", "expected", "invalid table header", "unexpected"]
            .iter()
            .any(|k| first.starts_with(k))
        && !first.starts_with("expected a");
    if syntax {
        return SceneError {
            line: Some(line),
            field: "syntax error".into(),
            value: String::new(),
            legal: format!("{} in `{}`", words(first), line_text.trim()),
        };
    }
    if let Some(what) = described {
        return SceneError {
            line: Some(line),
            field,
            value: String::new(),
            legal: what,
        };
    }
    let value: String = if text.is_empty() {
        "(missing)".into()
    } else {
        text.lines().next().unwrap_or("").chars().take(60).collect()
    };
    SceneError {
        line: Some(line),
        field,
        value,
        legal: expected_in_words(first),
    }
}

/// Locates and reports errors inside one table: its source region runs from its header to
/// the next header.
struct Checker<'a> {
    src: &'a str,
    region: std::ops::Range<usize>,
    path: String,
}

impl Checker<'_> {
    /// Offset of the line `key = …` inside the table.
    fn find(&self, key: &str) -> Option<usize> {
        if key.is_empty() {
            return None;
        }
        // The one alias the format has.
        if let Some(at) = (key == "colour").then(|| self.find("color")).flatten() {
            return Some(at);
        }
        let body = &self.src[self.region.clone()];
        let mut offset = self.region.start;
        for text in body.split_inclusive('\n') {
            let t = text.trim_start();
            let bare = t.strip_prefix(key);
            let quoted = t.strip_prefix(&format!("\"{key}\"") as &str);
            if bare
                .or(quoted)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
            {
                return Some(offset);
            }
            offset += text.len();
        }
        None
    }

    /// The line of `key = …` inside the table, else the table's header line.
    fn line(&self, key: &str) -> usize {
        line_of(self.src, self.find(key).unwrap_or(self.region.start))
    }

    /// The value text written for `key`, if the key is present.
    fn written(&self, key: &str) -> Option<String> {
        let at = self.find(key)?;
        let text = self.src[at..].lines().next()?;
        let value = text.split_once('=')?.1.trim();
        Some(value.chars().take(60).collect())
    }

    /// The `type` tag of a table and the table without it.
    fn tag(&self, table: &toml::Table, legal: &str) -> Result<(String, toml::Table), SceneError> {
        let mut rest = table.clone();
        match rest.remove("type") {
            Some(toml::Value::String(t)) => Ok((t, rest)),
            Some(other) => Err(self.fail("type", other, legal)),
            None => Err(self.fail("type", "(missing)", legal)),
        }
    }

    fn light(&self, table: &toml::Table) -> Result<Light, SceneError> {
        let legal = "\"directional\" or \"point\"";
        let (tag, rest) = self.tag(table, legal)?;
        match tag.as_str() {
            "directional" => {
                let f: DirectionalFields = self.read(&rest)?;
                Ok(Light::Directional {
                    direction: f.direction,
                    colour: f.colour,
                    intensity: f.intensity,
                })
            }
            "point" => {
                let f: PointFields = self.read(&rest)?;
                Ok(Light::Point {
                    position: f.position,
                    colour: f.colour,
                    intensity: f.intensity,
                })
            }
            _ => Err(self.fail("type", format!("{tag:?}"), legal)),
        }
    }

    fn object(&self, table: &toml::Table) -> Result<Object, SceneError> {
        let legal = "\"sphere\" or \"plane\"";
        let (tag, rest) = self.tag(table, legal)?;
        match tag.as_str() {
            "sphere" => {
                let f: SphereFields = self.read(&rest)?;
                Ok(Object::Sphere {
                    center: f.center,
                    radius: f.radius,
                    material: f.material,
                })
            }
            "plane" => {
                let f: PlaneFields = self.read(&rest)?;
                Ok(Object::Plane {
                    point: f.point,
                    normal: f.normal,
                    material: f.material,
                })
            }
            _ => Err(self.fail("type", format!("{tag:?}"), legal)),
        }
    }

    /// Reads the table into its type; serde's errors name the key (`in \`n\``) or the
    /// unknown/missing field, and are placed on that key's line.
    fn read<T: serde::de::DeserializeOwned>(&self, table: &toml::Table) -> Result<T, SceneError> {
        toml::Value::Table(table.clone())
            .try_into::<T>()
            .map_err(|e| {
                let text = e.to_string();
                let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
                let message = lines.next().unwrap_or("malformed table").to_string();
                let key_in = lines
                    .find_map(|l| l.strip_prefix("in `").and_then(|k| k.strip_suffix('`')))
                    .map(str::to_string);
                let named = message
                    .split('`')
                    .nth(1)
                    .filter(|_| {
                        message.starts_with("unknown field") || message.starts_with("missing field")
                    })
                    .map(str::to_string);
                let missing = message.starts_with("missing field");
                let key = named.or(key_in).unwrap_or_default();
                if let Some(what) = problem(&message) {
                    return self.fail(&key, "", what);
                }
                let value = if missing {
                    "(missing)".to_string()
                } else {
                    self.written(key.split('.').next().unwrap_or(""))
                        .unwrap_or_else(|| "(malformed)".into())
                };
                self.fail(&key, value, expected_in_words(&message))
            })
    }

    fn fail(&self, key: &str, value: impl fmt::Display, legal: impl Into<String>) -> SceneError {
        let field = if key.is_empty() {
            self.path.clone()
        } else if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        };
        SceneError {
            line: Some(self.line(key)),
            field,
            value: value.to_string(),
            legal: legal.into(),
        }
    }

    fn range(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(self.fail(key, v, format!("a number in [{lo}, {hi}]")))
        }
    }

    fn above(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<(), SceneError> {
        if v.is_finite() && v > lo && v <= hi {
            Ok(())
        } else {
            Err(self.fail(key, v, format!("a number in ({lo}, {hi}]")))
        }
    }

    fn rgb(&self, key: &str, v: Rgb, hi: f64) -> Result<(), SceneError> {
        if v.iter().all(|x| x.is_finite() && (0.0..=hi).contains(x)) {
            Ok(())
        } else {
            Err(self.fail(key, show(v), format!("three numbers in [0, {hi}]")))
        }
    }

    fn point(&self, key: &str, v: Vec3) -> Result<(), SceneError> {
        if v.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORD) {
            Ok(())
        } else {
            Err(self.fail(
                key,
                show(v),
                format!("three numbers in [-{MAX_COORD}, {MAX_COORD}]"),
            ))
        }
    }

    fn direction(&self, key: &str, v: Vec3) -> Result<(), SceneError> {
        self.point(key, v)?;
        if v.iter().map(|x| x * x).sum::<f64>() > 1e-18 {
            Ok(())
        } else {
            Err(self.fail(key, show(v), "a non-zero vector"))
        }
    }
}

fn show(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", v[0], v[1], v[2])
}

fn checker<'a, T>(src: &'a str, spanned: &Spanned<T>, path: impl Into<String>) -> Checker<'a> {
    let start = spanned.span().start.min(src.len());
    let header_end = spanned.span().end.min(src.len());
    // The table's body: after its header line, up to the next line that opens a table.
    let body_start = src[header_end..]
        .find('\n')
        .map_or(src.len(), |i| header_end + i + 1);
    let mut end = body_start;
    for text in src[body_start..].split_inclusive('\n') {
        if text.trim_start().starts_with('[') {
            break;
        }
        end += text.len();
    }
    Checker {
        src,
        region: start..end,
        path: path.into(),
    }
}

/// Parses and validates a scene from TOML text.
pub fn parse(src: &str) -> Result<Scene, SceneError> {
    let raw: RawScene = toml::from_str(src).map_err(|e| from_toml(src, &e))?;
    validate(src, raw)
}

fn validate(src: &str, raw: RawScene) -> Result<Scene, SceneError> {
    let schema = *raw.schema.get_ref();
    if schema != SCHEMA_VERSION {
        return Err(SceneError {
            line: Some(line_of(src, raw.schema.span().start)),
            field: "schema".into(),
            value: schema.to_string(),
            legal: format!("{SCHEMA_VERSION} (the schema this build reads)"),
        });
    }

    let ck = checker(src, &raw.image, "image");
    let image: Image = ck.read(raw.image.get_ref())?;
    for (key, v) in [("width", image.width), ("height", image.height)] {
        if !(1..=MAX_SIDE).contains(&v) {
            return Err(ck.fail(key, v, format!("1..={MAX_SIDE}")));
        }
    }
    ck.rgb("background", image.background, MAX_INTENSITY)?;
    ck.rgb("ambient", image.ambient, MAX_INTENSITY)?;
    ck.above("exposure", image.exposure, 0.0, 1e6)?;

    let ck = checker(src, &raw.camera, "camera");
    let camera: Camera = ck.read(raw.camera.get_ref())?;
    ck.point("position", camera.position)?;
    ck.point("look_at", camera.look_at)?;
    ck.direction("up", camera.up)?;
    ck.range("fov_deg", camera.fov_deg, 1.0, 179.0)?;
    let view = vec3::sub(camera.look_at, camera.position);
    if vec3::length(view) < 1e-9 {
        return Err(ck.fail(
            "look_at",
            show(camera.look_at),
            "a point other than the position",
        ));
    }
    let side = vec3::cross(view, camera.up);
    if vec3::length(side) <= 1e-9 * vec3::length(view) {
        return Err(ck.fail(
            "up",
            show(camera.up),
            "a direction not parallel to the view",
        ));
    }

    let unit = match &raw.unit {
        Some(spanned) => {
            let ck = checker(src, spanned, "unit");
            let unit: Unit = ck.read(spanned.get_ref())?;
            if !(MIN_BITS..=MAX_BITS).contains(&unit.bits) {
                return Err(ck.fail("bits", unit.bits, format!("{MIN_BITS}..={MAX_BITS}")));
            }
            if !(1..=MAX_N).contains(&unit.n_max) {
                return Err(ck.fail("n_max", unit.n_max, format!("1..={MAX_N}")));
            }
            if unit.n_frac > 8 {
                return Err(ck.fail("n_frac", unit.n_frac, "0..=8"));
            }
            unit
        }
        None => Unit::default(),
    };
    let effects: Effects = match &raw.effects {
        Some(spanned) => checker(src, spanned, "effects").read(spanned.get_ref())?,
        None => Effects::default(),
    };

    let strip = match &raw.strip {
        Some(spanned) => {
            let ck = checker(src, spanned, "strip");
            let strip: Strip = ck.read(spanned.get_ref())?;
            let [x, y, w, h] = strip.crop;
            let fits = w > 0
                && h > 0
                && x.checked_add(w).is_some_and(|r| r <= image.width)
                && y.checked_add(h).is_some_and(|b| b <= image.height);
            if !fits {
                return Err(ck.fail(
                    "crop",
                    format!("[{x}, {y}, {w}, {h}]"),
                    format!(
                        "[x, y, w, h] with w, h > 0 inside the {}x{} image",
                        image.width, image.height
                    ),
                ));
            }
            if !(1..=16).contains(&strip.zoom) {
                return Err(ck.fail("zoom", strip.zoom, "1..=16"));
            }
            Some(strip)
        }
        None => None,
    };

    let mut materials = Vec::new();
    let mut names: BTreeMap<String, usize> = BTreeMap::new();
    let n_step = (-(unit.n_frac as f64)).exp2();
    for (i, spanned) in raw.materials.iter().enumerate() {
        let ck = checker(src, spanned, format!("materials[{i}]"));
        if let Some(v) = spanned.get_ref().get("model") {
            let known = v
                .as_str()
                .is_some_and(|s| s.parse::<crate::compare::LobeModel>().is_ok());
            if !known {
                let written = ck.written("model").unwrap_or_else(|| v.to_string());
                return Err(ck.fail("model", written, crate::compare::MODEL_NAMES));
            }
        }
        let m: Material = ck.read(spanned.get_ref())?;
        if m.name.is_empty() || names.contains_key(&m.name) {
            return Err(ck.fail(
                "name",
                format!("{:?}", m.name),
                "a non-empty name used by no other material",
            ));
        }
        ck.rgb("diffuse", m.diffuse, 1.0)?;
        ck.rgb("specular", m.specular, 1.0)?;
        let on_grid = (m.n / n_step).fract() == 0.0;
        if !m.n.is_finite() || m.n < 1.0 || m.n > unit.n_max as f64 || !on_grid {
            let legal = if unit.n_frac == 0 {
                format!("an integer in 1..={} (unit.n_max)", unit.n_max)
            } else {
                format!("1..={} in steps of 2^-{}", unit.n_max, unit.n_frac)
            };
            return Err(ck.fail("n", m.n, legal));
        }
        names.insert(m.name.clone(), i);
        materials.push(m);
    }

    let mut lights = Vec::new();
    for (i, spanned) in raw.lights.iter().enumerate() {
        let ck = checker(src, spanned, format!("lights[{i}]"));
        let light = ck.light(spanned.get_ref())?;
        match &light {
            Light::Directional {
                direction,
                colour,
                intensity,
            } => {
                ck.direction("direction", *direction)?;
                ck.rgb("colour", *colour, 1.0)?;
                ck.range("intensity", *intensity, 0.0, MAX_INTENSITY)?;
            }
            Light::Point {
                position,
                colour,
                intensity,
            } => {
                ck.point("position", *position)?;
                ck.rgb("colour", *colour, 1.0)?;
                ck.range("intensity", *intensity, 0.0, MAX_INTENSITY)?;
            }
        }
        lights.push(light);
    }

    let mut objects = Vec::new();
    let mut object_material = Vec::new();
    for (i, spanned) in raw.objects.iter().enumerate() {
        let ck = checker(src, spanned, format!("objects[{i}]"));
        let object = ck.object(spanned.get_ref())?;
        match &object {
            Object::Sphere { center, radius, .. } => {
                ck.point("center", *center)?;
                ck.above("radius", *radius, 0.0, MAX_COORD)?;
            }
            Object::Plane { point, normal, .. } => {
                ck.point("point", *point)?;
                ck.direction("normal", *normal)?;
            }
        }
        let Some(&m) = names.get(object.material()) else {
            let known: Vec<&str> = names.keys().map(String::as_str).collect();
            return Err(ck.fail(
                "material",
                format!("{:?}", object.material()),
                format!("the name of a material: {}", known.join(", ")),
            ));
        };
        object_material.push(m);
        objects.push(object);
    }

    Ok(Scene {
        image,
        camera,
        unit,
        effects,
        strip,
        materials,
        lights,
        objects,
        object_material,
    })
}

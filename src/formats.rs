//! The public formats: every object the tool writes for other programs (each `--json`, the
//! manifest, `sweep.json`, a row of `sweep.csv`) names its format and version, and has a JSON
//! Schema generated from the Rust type that writes it, so the schema cannot drift from the
//! output. docs/formats.md lists them; `schlick-rtl schemas --out DIR` writes the schemas and
//! the repository keeps them in `schemas/`, where a test holds each version to its schema.

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::{Map, Value};

/// The prefix of every format name (`schlick-rtl-eval`, `schlick-rtl-manifest`, …).
pub const PREFIX: &str = "schlick-rtl-";

/// A type the tool writes as a public JSON object: its format's name and version.
///
/// Bump `VERSION` whenever the type's schema changes (a key renamed, added, removed or retyped):
/// the test `schemas_match_their_versions` fails until the version is bumped and the new schema
/// written.
pub trait PublicFormat: Serialize + JsonSchema {
    /// The format's short name (`eval`, `manifest`, …); written as `schlick-rtl-<NAME>`.
    const NAME: &'static str;
    /// The format's version, a whole number that grows with every change.
    const VERSION: u32;
}

/// The full name a format is written with (`schlick-rtl-eval`).
pub fn full_name(name: &str) -> String {
    format!("{PREFIX}{name}")
}

/// The file a format's schema is kept in (`eval.v1.schema.json`).
pub fn schema_file(name: &str, version: u32) -> String {
    format!("{name}.v{version}.schema.json")
}

/// A value as a public object: its own keys plus `format` and `format_version`, keys in sorted
/// order (as every JSON the tool writes).
pub fn versioned<T: PublicFormat>(body: &T) -> Value {
    let mut value = serde_json::to_value(body).expect("public formats serialize");
    let object = value
        .as_object_mut()
        .expect("a public format is a JSON object");
    object.insert("format".into(), Value::String(full_name(T::NAME)));
    object.insert("format_version".into(), Value::from(T::VERSION));
    value
}

/// The JSON Schema (draft 2020-12) of a public format: the type's schema, with `format` and
/// `format_version` required at their constant values, and no key allowed that the type does
/// not declare.
pub fn schema<T: PublicFormat>() -> Value {
    let mut root = object_schema::<T>();
    let object = root.as_object_mut().expect("a schema is an object");
    object.insert(
        "$id".into(),
        Value::String(format!(
            "{}/{}",
            full_name(T::NAME),
            schema_file(T::NAME, T::VERSION)
        )),
    );
    let properties = object
        .entry("properties")
        .or_insert_with(|| Value::Object(Map::new()))
        .as_object_mut()
        .expect("properties are an object");
    properties.insert(
        "format".into(),
        serde_json::json!({"const": full_name(T::NAME), "description": "The format's name."}),
    );
    properties.insert(
        "format_version".into(),
        serde_json::json!({"const": T::VERSION, "description": "The format's version."}),
    );
    let required = object
        .entry("required")
        .or_insert_with(|| Value::Array(Vec::new()))
        .as_array_mut()
        .expect("required is an array");
    for key in ["format", "format_version"] {
        required.push(Value::String(key.into()));
    }
    sort_required(&mut root);
    root
}

/// The schema of a type whose objects carry no format keys of their own (one row of a CSV):
/// closed objects as in [`schema`].
pub fn object_schema<T: JsonSchema>() -> Value {
    // The schemas describe what the tool writes: a field skipped when empty is optional.
    let mut settings = schemars::generate::SchemaSettings::draft2020_12()
        .with_transform(schemars::transform::RecursiveTransform(close_objects));
    settings.contract = schemars::generate::Contract::Serialize;
    let generator = settings.into_generator();
    let mut root = generator.into_root_schema_for::<T>().to_value();
    sort_required(&mut root);
    root
}

/// Refuses keys a struct does not declare, so a key written outside the type fails the schema.
fn close_objects(schema: &mut schemars::Schema) {
    if schema.get("properties").is_some() && schema.get("additionalProperties").is_none() {
        schema.insert("additionalProperties".into(), Value::Bool(false));
    }
}

/// Sorts every `required` list, so a schema's bytes do not depend on the order fields are
/// declared in.
fn sort_required(value: &mut Value) {
    match value {
        Value::Object(map) => {
            if let Some(Value::Array(list)) = map.get_mut("required") {
                list.sort_by(|a, b| a.as_str().cmp(&b.as_str()));
                list.dedup();
            }
            map.values_mut().for_each(sort_required);
        }
        Value::Array(list) => list.iter_mut().for_each(sort_required),
        _ => {}
    }
}

/// The schema as the text kept in `schemas/` (pretty, sorted keys, final newline).
pub fn schema_text(schema: &Value) -> String {
    serde_json::to_string_pretty(schema).expect("schemas serialize") + "\n"
}

/// A value's fields in the order its type declares them (a struct serializes its fields in
/// order; a JSON map would sort them): how a text format's columns or keys come from its type.
pub fn ordered_fields<T: Serialize>(value: &T) -> Vec<(String, Value)> {
    struct Fields(Vec<(String, Value)>);
    impl<'de> serde::Deserialize<'de> for Fields {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct Visit;
            impl<'de> serde::de::Visitor<'de> for Visit {
                type Value = Fields;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("an object")
                }
                fn visit_map<A: serde::de::MapAccess<'de>>(
                    self,
                    mut map: A,
                ) -> Result<Fields, A::Error> {
                    let mut out = Vec::new();
                    while let Some(entry) = map.next_entry::<String, Value>()? {
                        out.push(entry);
                    }
                    Ok(Fields(out))
                }
            }
            d.deserialize_map(Visit)
        }
    }
    let text = serde_json::to_string(value).expect("public formats serialize");
    serde_json::from_str::<Fields>(&text)
        .expect("a public format is a JSON object")
        .0
}

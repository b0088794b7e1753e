//! The JSON Schema of a scenario file, generated from the section types and their doc comments.
//!
//! Editors (Taplo, Even Better TOML) read the schema a file names on its first line
//! (`#:schema ../docs/scenario.schema.json`) to complete keys and show each key's doc; error
//! messages read the first sentence of the same doc (`crate::meaning`), so a key is documented
//! in one place, its field.

use schemars::JsonSchema;
use schemars::generate::SchemaSettings;
use serde_json::{Map, Value};

use crate::law_set::LawSet;

/// The schema of a file whose run-level part is `R` and whose law tables are `L`'s.
pub(crate) fn of<R: JsonSchema, L: LawSet>() -> Value {
    let mut generator = SchemaSettings::draft07().into_generator();
    let law_tables = L::schema(&mut generator);
    let mut root = generator.root_schema_for::<R>().to_value();
    if let Some(object) = root.as_object_mut() {
        object.insert("title".into(), "Flotilla scenario".into());
        object.insert(
            "description".into(),
            "A scenario of the Flotilla testbed: the run, the graph, the links, the timing, what the agents run, faults and self-checks (docs/SCENARIOS.md).".into(),
        );
        if let Some(Value::Object(properties)) = object.get_mut("properties") {
            properties.extend(law_tables);
        }
    }
    without_null(&mut root);
    root
}

/// TOML has no null: an optional key is one that may be left out, not one that may be null.
fn without_null(value: &mut Value) {
    match value {
        Value::Object(object) => {
            for key in ["anyOf", "oneOf"] {
                if let Some(Value::Array(options)) = object.get_mut(key) {
                    options.retain(|o| o.get("type") != Some(&Value::from("null")));
                    if options.len() == 1 {
                        let only = options.remove(0);
                        object.remove(key);
                        // Draft 7 ignores the siblings of a `$ref`: keep it apart, so that the
                        // key's description and default stay visible.
                        if only.get("$ref").is_some() && !object.is_empty() {
                            object.insert("allOf".into(), Value::Array(vec![only]));
                        } else if let Value::Object(only) = only {
                            for (k, v) in only {
                                object.entry(k).or_insert(v);
                            }
                        }
                    }
                }
            }
            if let Some(Value::Array(types)) = object.get_mut("type") {
                types.retain(|t| t != "null");
                if types.len() == 1 {
                    let only = types.remove(0);
                    object.insert("type".into(), only);
                }
            }
            for v in object.values_mut() {
                without_null(v);
            }
        }
        Value::Array(items) => items.iter_mut().for_each(without_null),
        _ => {}
    }
}

/// The properties of `T`'s schema, generated into `generator`: what a law's tables struct
/// adds to the file's top level.
pub fn properties_of<T: JsonSchema>(
    generator: &mut schemars::SchemaGenerator,
) -> Map<String, Value> {
    let schema = T::json_schema(generator).to_value();
    match schema.get("properties") {
        Some(Value::Object(properties)) => properties.clone(),
        _ => Map::new(),
    }
}

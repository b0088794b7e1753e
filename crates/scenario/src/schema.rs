//! The JSON Schema of a scenario file, generated from the section types and their doc comments,
//! and what a key means, read from it.
//!
//! Editors (Taplo, Even Better TOML) read the schema a file names on its first line
//! (`#:schema ../docs/scenario.schema.json`) to complete keys and show each key's doc; error
//! messages read the first sentence of the same doc ([`meaning`]), so a key is documented in
//! one place, its field.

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

/// The schema of the key at the dotted `path` (`links.override.noise`), if the schema has it.
fn find<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    let mut here = root;
    for key in path.split('.').filter(|k| !k.is_empty()) {
        here = property(root, here, key)?;
    }
    Some(here)
}

/// The schema of `key` inside `schema`: through references, lists and alternatives.
fn property<'a>(root: &'a Value, schema: &'a Value, key: &str) -> Option<&'a Value> {
    let schema = resolve(root, schema);
    if let Some(found) = schema.get("properties").and_then(|p| p.get(key)) {
        return Some(found);
    }
    let nested = ["items", "allOf", "anyOf", "oneOf"]
        .into_iter()
        .filter_map(|k| schema.get(k))
        .flat_map(|v| match v {
            Value::Array(options) => options.iter().collect::<Vec<_>>(),
            one => vec![one],
        });
    for inner in nested {
        if let Some(found) = property(root, inner, key) {
            return Some(found);
        }
    }
    None
}

/// `schema` with its `$ref` followed (`#/definitions/Name`).
fn resolve<'a>(root: &'a Value, schema: &'a Value) -> &'a Value {
    match schema.get("$ref").and_then(Value::as_str) {
        Some(reference) => reference
            .strip_prefix('#')
            .and_then(|pointer| root.pointer(pointer))
            .map_or(schema, |target| resolve(root, target)),
        None => schema,
    }
}

/// What the key at `path` holds, phrased to follow "expected": the first sentence of its doc
/// comment up to a colon, its first word in lower case ("The seconds of simulated time per
/// tick." reads "the seconds of simulated time per tick").
pub(crate) fn meaning(root: &Value, path: &str) -> Option<String> {
    let doc = find(root, path)?.get("description")?.as_str()?;
    let sentence = doc
        .split("\n\n")
        .next()
        .unwrap_or(doc)
        .split(". ")
        .next()
        .unwrap_or(doc);
    let phrase = sentence
        .split(": ")
        .next()
        .unwrap_or(sentence)
        .trim()
        .trim_end_matches('.')
        .replace('\n', " ");
    Some(lower_first_word(&phrase))
}

/// `The seconds` → `the seconds`, `A weight` → `a weight`; `K_G of (4.9)` and `SLEM` unchanged.
fn lower_first_word(phrase: &str) -> String {
    let first = phrase.split(' ').next().unwrap_or_default();
    let mut chars = first.chars();
    let plain_word = chars.next().is_some_and(|c| c.is_ascii_uppercase())
        && chars.all(|c| c.is_ascii_lowercase() || c == '\'');
    if plain_word {
        let mut out = phrase.to_string();
        out[..1].make_ascii_lowercase();
        out
    } else {
        phrase.to_string()
    }
}

/// Whether the key at `path` is a table (its schema is an object's).
pub(crate) fn is_table(root: &Value, path: &str) -> bool {
    find(root, path)
        .map(|s| {
            let s = resolve(root, s);
            let inner = s
                .get("allOf")
                .and_then(|a| a.get(0))
                .map_or(s, |first| resolve(root, first));
            inner.get("type") == Some(&Value::from("object"))
        })
        .unwrap_or(false)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meanings_are_the_first_sentence_up_to_a_colon() {
        let root = serde_json::json!({
            "properties": {
                "run": { "$ref": "#/definitions/Run" },
                "links": { "properties": { "override": { "type": "array", "items": { "$ref": "#/definitions/O" } } } }
            },
            "definitions": {
                "Run": { "type": "object", "properties": { "dt": { "description": "The seconds of simulated time per tick. More." } } },
                "O": { "properties": { "noise": { "description": "A probability: that a message is lost." } } }
            }
        });
        assert_eq!(
            meaning(&root, "run.dt").as_deref(),
            Some("the seconds of simulated time per tick")
        );
        assert_eq!(
            meaning(&root, "links.override.noise").as_deref(),
            Some("a probability")
        );
        assert_eq!(meaning(&root, "run.nothing"), None);
        assert!(is_table(&root, "run") && !is_table(&root, "run.dt"));
        assert_eq!(lower_first_word("K_G of (4.9)"), "K_G of (4.9)");
        assert_eq!(lower_first_word("SLEM of D"), "SLEM of D");
    }
}

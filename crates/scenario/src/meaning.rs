//! What a key of the scenario means, read from its JSON Schema: the first sentence of the
//! field's doc comment, for error messages.

use serde_json::Value;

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

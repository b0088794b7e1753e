//! The JSON Schema for editors: `docs/scenario.schema.json` is what this build generates, every
//! shipped scenario and every valid fixture validates against it, and it refuses what Flotilla
//! refuses: unknown keys (at the top level, in `[run]`, in a law's table), values out of range,
//! strings where numbers go.

use std::fs;
use std::path::Path;

use jsonschema::Validator;
use serde_json::{Value, json};

/// `docs/scenario.schema.json`, parsed.
fn shipped_schema() -> Value {
    let path = crate::schema_path();
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A validator of `docs/scenario.schema.json`.
fn validator() -> Validator {
    jsonschema::validator_for(&shipped_schema())
        .unwrap_or_else(|e| panic!("docs/scenario.schema.json is not a usable schema: {e}"))
}

/// The scenario file at `path` as JSON: TOML read as a table, then converted.
fn as_json(path: &Path) -> Value {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let table: toml::Table =
        toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::to_value(table).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every way `document` breaks the schema, one line each (empty when it validates).
fn violations(validator: &Validator, document: &Value) -> Vec<String> {
    validator
        .iter_errors(document)
        .map(|e| format!("at {}: {e}", e.instance_path()))
        .collect()
}

#[test]
fn the_committed_schema_is_what_this_build_generates() {
    let path = crate::schema_path();
    let committed = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let generated = laws::schema_text();
    let first_difference = generated
        .lines()
        .zip(committed.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| generated.lines().count().min(committed.lines().count()));
    assert!(
        generated == committed,
        "docs/scenario.schema.json is stale: it differs from the schema this build generates \
         (from line {}). Run `cargo run -- schema > docs/scenario.schema.json` and commit the file.",
        first_difference + 1
    );
}

#[test]
fn every_shipped_scenario_and_valid_fixture_validates_against_the_schema() {
    let validator = validator();
    let shipped = crate::shipped_files();
    let fixtures = crate::fixtures::fixtures("valid");
    assert!(
        shipped.len() >= 9,
        "only {} shipped scenarios",
        shipped.len()
    );
    assert!(
        shipped
            .iter()
            .any(|p| p.parent().is_some_and(|d| d.ends_with("bench"))),
        "the walk should reach scenarios/bench/"
    );
    let mut refused = Vec::new();
    for path in shipped.iter().chain(&fixtures) {
        let found = violations(&validator, &as_json(path));
        if !found.is_empty() {
            refused.push(format!("{}:\n  {}", path.display(), found.join("\n  ")));
        }
    }
    assert!(
        refused.is_empty(),
        "valid Flotilla scenarios that docs/scenario.schema.json refuses (fix the schema's \
         generation, not the file):\n{}",
        refused.join("\n")
    );
}

#[test]
fn the_schema_refuses_unknown_keys_values_out_of_range_and_strings_for_numbers() {
    let validator = validator();
    let valid = json!({
        "name": "t",
        "run": { "dt": 0.01, "duration": 10.0 },
        "consensus": { "initial": [0, 1, 2] }
    });
    assert_eq!(violations(&validator, &valid), Vec::<String>::new());
    let broken = |edit: &dyn Fn(&mut Value)| {
        let mut document = valid.clone();
        edit(&mut document);
        document
    };
    let cases = [
        (
            "an unknown top-level key",
            broken(&|d| d["colour"] = json!("red")),
        ),
        (
            "an unknown key in [run]",
            broken(&|d| d["run"]["steps"] = json!(3)),
        ),
        ("a negative dt", broken(&|d| d["run"]["dt"] = json!(-0.01))),
        ("a zero dt", broken(&|d| d["run"]["dt"] = json!(0.0))),
        (
            "a string where a number goes",
            broken(&|d| d["run"]["duration"] = json!("10")),
        ),
        (
            "a probability above one",
            broken(&|d| d["links"] = json!({ "dropout": 1.5 })),
        ),
        (
            "an unknown key in a law's table",
            broken(&|d| d["consensus"]["gain"] = json!(2.0)),
        ),
        (
            "a string in a law's numbers",
            broken(&|d| d["consensus"]["initial"] = json!(["0", 1, 2])),
        ),
        (
            "a mode that does not exist",
            broken(&|d| d["run"]["mode"] = json!("fast")),
        ),
        (
            "no [run]",
            broken(&|d| {
                d.as_object_mut().unwrap().remove("run");
            }),
        ),
    ];
    for (what, document) in cases {
        assert!(
            !validator.is_valid(&document),
            "the schema accepts {what}: {document}"
        );
    }
}

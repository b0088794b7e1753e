//! `Scenario::from_toml_str` on arbitrary UTF-8: never a panic, and an error always points
//! into the text (line and column ≥ 1) with a message.

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|text: &str| {
    match scenario::Scenario::from_toml_str(text, "fuzz.toml") {
        Ok(s) => {
            assert!((1..=scenario::MAX_AGENTS).contains(&s.topology.agents));
            // What `launch` writes for its children must read back.
            let resolved = s.to_resolved_toml();
            if resolved.len() <= scenario::MAX_SCENARIO_BYTES {
                let back = scenario::Scenario::from_toml_str(&resolved, "resolved.toml");
                assert!(back.is_ok(), "{resolved}\n{back:?}");
            }
        }
        Err(e) => {
            assert!(e.line >= 1 && e.column >= 1, "{e}");
            assert!(e.line <= text.lines().count() + 1, "{e}");
            assert!(!e.message.trim().is_empty(), "{e:?}");
        }
    }
});

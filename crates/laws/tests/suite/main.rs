//! The scenario file, read by the registered laws: every valid fixture parses and round-trips,
//! every invalid one fails where and how it says; the resolved-TOML round trip (proptest); the
//! worked examples and the UAV trail; the worked examples run from their shipped files (the
//! UAV and robot tracking studies, the satisficing spiral and their testbed emulations).

mod edits;
mod fixtures;
mod formation;
mod robot_testbed;
mod robot_tracking;
mod roundtrip;
mod satisficing_spiral;
mod satisficing_testbed;
mod studies;
mod uav_tracking;
mod uavs;

use laws::study::Study;
use laws::{AnyLaw, Scenario};

/// The shipped scenario `scenarios/<name>`, parsed and resolved.
fn shipped(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The `[study]` of `s`.
fn study(s: &Scenario) -> &Study {
    match &s.law {
        AnyLaw::Study(l) => &l.study,
        other => panic!("not a [study]: {other:?}"),
    }
}

/// The `[study]` of `s`, to change it.
fn study_mut(s: &mut Scenario) -> &mut Study {
    match &mut s.law {
        AnyLaw::Study(l) => &mut l.study,
        other => panic!("not a [study]: {other:?}"),
    }
}

//! The scenario crate's integration tests, one binary: the fixtures (every valid file parses
//! and round-trips, every invalid one fails where and how it says), the resolved-TOML round
//! trip (proptest), random edits that never panic (proptest), semantics, every shipped scenario,
//! and `[uavs]`.

mod edits;
mod fixtures;
mod roundtrip;
mod semantics;
mod shipped;
mod uavs;

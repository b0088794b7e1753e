//! The scenario file, read by the registered laws: every valid fixture parses and round-trips,
//! every invalid one fails where and how it says; the resolved-TOML round trip (proptest); the
//! worked examples and the UAV trail.

mod edits;
mod fixtures;
mod formation;
mod roundtrip;
mod studies;
mod uavs;

//! `wire::decode` and `wire::accept` on arbitrary bytes: never a panic, and a frame that decodes
//! encodes back to a frame that decodes to the same bytes again.

#![no_main]

use libfuzzer_sys::fuzz_target;
use wire::{AgentId, Expected, keys};

fuzz_target!(|frame: &[u8]| {
    if let Ok(message) = wire::decode(frame) {
        let again = wire::encode(&message);
        let decoded = wire::decode(&again).expect("an encoded message decodes");
        assert_eq!(wire::encode(&decoded), again);
    }
    let Ok(run) = keys::RunId::new("fuzz") else {
        return;
    };
    let agent = AgentId::new(1).expect("agent 1");
    for key in [
        keys::state(&run, agent),
        keys::command(&run),
        keys::status(&run, agent),
    ] {
        let _ = wire::accept(frame, &Expected::for_key(&run, &key));
    }
});

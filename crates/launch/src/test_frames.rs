//! Frames for the launcher's unit tests: what the agents would publish, applied to a
//! [`RecordState`] as the recorder applies a sample.

use wire::keys::{self, RunId};
use wire::{AgentEvent, Counters, Header, Measures, Message, Phase, Sender};

use crate::recorder::RecordState;

pub fn id(n: u32) -> wire::AgentId {
    wire::AgentId::new(n).expect("agent ids start at 1")
}

pub fn run() -> RunId {
    RunId::new("orch").expect("run id")
}

pub fn status(state: &mut RecordState, agent: u32, phase: Phase, stamp: u64, telemetry: u64) {
    let agent = id(agent);
    let message = Message::Status {
        header: Header::new("orch", Sender::Agent(agent.get()), stamp, 0.0),
        phase,
        pattern: None,
        measures: Measures::default(),
        counters: Counters::default(),
        telemetry_sent: telemetry,
        decision: None,
        timing: None,
    };
    deliver(state, &keys::status(&run(), agent), &message);
}

pub fn telemetry(state: &mut RecordState, agent: u32, stamp: u64) {
    let agent = id(agent);
    let message = Message::Telemetry {
        header: Header::new("orch", Sender::Agent(agent.get()), stamp, 0.0),
        xi: vec![0.0],
        vehicle: None,
    };
    deliver(state, &keys::telemetry(&run(), agent), &message);
}

pub fn event(state: &mut RecordState, reporter: u32, event: AgentEvent) {
    let reporter = id(reporter);
    let message = Message::Event {
        header: Header::new("orch", Sender::Agent(reporter.get()), 0, 0.0),
        event,
    };
    deliver(state, &keys::event(&run(), reporter), &message);
}

/// `message` encoded and applied on `key`, as the recorder applies a received sample.
fn deliver(state: &mut RecordState, key: &str, message: &Message) {
    state.apply_sample(key, &wire::encode(message), std::time::Instant::now());
}

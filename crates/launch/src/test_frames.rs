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
    let frame = wire::encode(&Message::Status {
        header: Header::new("orch", Sender::Agent(agent.get()), stamp, 0.0),
        phase,
        pattern: None,
        measures: Measures::default(),
        counters: Counters::default(),
        telemetry_sent: telemetry,
        decision: None,
        timing: None,
    });
    state.apply_sample(
        &keys::status(&run(), agent),
        &frame,
        std::time::Instant::now(),
    );
}

pub fn telemetry(state: &mut RecordState, agent: u32, stamp: u64) {
    let agent = id(agent);
    let frame = wire::encode(&Message::Telemetry {
        header: Header::new("orch", Sender::Agent(agent.get()), stamp, 0.0),
        xi: vec![0.0],
        vehicle: None,
    });
    state.apply_sample(
        &keys::telemetry(&run(), agent),
        &frame,
        std::time::Instant::now(),
    );
}

pub fn event(state: &mut RecordState, reporter: u32, event: AgentEvent) {
    let reporter = id(reporter);
    let frame = wire::encode(&Message::Event {
        header: Header::new("orch", Sender::Agent(reporter.get()), 0, 0.0),
        event,
    });
    state.apply_sample(
        &keys::event(&run(), reporter),
        &frame,
        std::time::Instant::now(),
    );
}

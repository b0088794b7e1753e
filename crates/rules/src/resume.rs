//! The resume file of a restarted agent (`flotilla agent --resume FILE`, JSON): written by the
//! launcher from the agent's last recorded telemetry, read by the agent (docs/PROTOCOL.md §9.4).
//!
//! A killed flight computer does not teleport its vehicle: the agent rejoins at `tick` with the
//! state it last recorded (the telemetry rule records every fault tick, so that is its state
//! at the kill), knowing who is dead and who rejoined when.

use serde::{Deserialize, Serialize};
use wire::{AgentId, Decision, RunOrigin};

/// An agent's last recorded state, from which a restarted agent resumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resumed<'a> {
    /// ξᵢ as recorded.
    pub xi: &'a [f64],
    /// The vehicle's physical state as recorded, for vehicle agents.
    pub vehicle_state: Option<&'a [f64]>,
}

/// How a restarted agent resumes (module doc).
///
/// ```
/// let text = r#"{ "tick": 800, "xi": [0.25], "dead": [6], "join_stamps": [[2, 300]] }"#;
/// let resume: rules::Resume = serde_json::from_str(text).unwrap();
/// assert_eq!(resume.dead, [wire::AgentId::new(6).unwrap()]);
/// assert!(resume.vehicle_state.is_none() && resume.decision.is_none());
/// let zero = serde_json::from_str::<rules::Resume>(r#"{ "tick": 1, "xi": [0.0], "dead": [0] }"#);
/// assert!(zero.unwrap_err().to_string().contains("agent id 0 is not an agent"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resume {
    /// The tick at which the agent rejoins (its restart fault's tick).
    pub tick: u64,
    /// Its ξᵢ as last recorded.
    pub xi: Vec<f64>,
    /// Its vehicle's physical state as last recorded, for vehicle agents.
    #[serde(default)]
    pub vehicle_state: Option<Vec<f64>>,
    /// The agents dead at the rejoin tick.
    #[serde(default)]
    pub dead: Vec<AgentId>,
    /// The live agents that rejoined earlier, with their rejoin ticks.
    #[serde(default)]
    pub join_stamps: Vec<(AgentId, u64)>,
    /// Formation runs: the latest supervisor decision the others hold (the pattern in force).
    #[serde(default)]
    pub decision: Option<Decision>,
    /// Wall mode: the run's origin on the restarted process's clock, from which it finds the
    /// tick the run stands at (docs/PROTOCOL.md §9.6). Without it the agent takes its start
    /// as the instant of `tick`.
    #[serde(default)]
    pub run_origin: Option<RunOrigin>,
}

impl Resume {
    /// The last recorded state, from which the agent's law is built again (`laws::build_law`).
    pub fn resumed(&self) -> crate::Resumed<'_> {
        crate::Resumed {
            xi: &self.xi,
            vehicle_state: self.vehicle_state.as_deref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_round_trips_with_one_based_ids() {
        let resume = Resume {
            tick: 800,
            xi: vec![0.25, -1.5],
            vehicle_state: None,
            dead: vec![AgentId::from_index(5)],
            join_stamps: vec![(AgentId::from_index(1), 300)],
            decision: None,
            run_origin: None,
        };
        let json = serde_json::to_value(&resume).expect("serialises");
        assert_eq!(
            json,
            serde_json::json!({
                "tick": 800, "xi": [0.25, -1.5], "vehicle_state": null,
                "dead": [6], "join_stamps": [[2, 300]], "decision": null,
                "run_origin": null
            })
        );
        let back: Resume = serde_json::from_value(json).expect("reads back");
        assert_eq!(back, resume);
    }

    #[test]
    fn an_unknown_field_is_an_error() {
        let e = serde_json::from_str::<Resume>(r#"{ "tick": 1, "xi": [], "ded": [] }"#)
            .expect_err("typo");
        assert!(e.to_string().contains("unknown field `ded`"), "{e}");
    }
}

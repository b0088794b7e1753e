//! A kill whose detection is awaited: settled once every surviving watcher of the killed agent
//! (the watch rule, [`rules::Watched`]) reported its loss (docs/PROTOCOL.md §9.4).

use rules::Watched;
use wire::{AgentEvent, AgentId};

use crate::recorder::RecordState;

/// A kill whose detection by every survivor is awaited.
#[derive(Debug, Clone)]
pub(crate) struct PendingDetection {
    /// The killed agent.
    pub agent: AgentId,
    /// The tick of its `kill` event.
    pub tick: u64,
    /// When it was killed.
    pub killed: std::time::Instant,
    /// Reports before this index predate the kill.
    pub mark: usize,
    /// Who watches the killed agent (the watch rule, `rules::Watched`): the survivors among
    /// them must report.
    pub watchers: Watched,
}

/// A settled detection: the reports of every surviving watcher.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Detected {
    /// When the last report reached the recorder.
    pub last_report: std::time::Instant,
    /// Each reporter and its tick when it saw the loss.
    pub seen_at: Vec<(AgentId, u64)>,
}

impl PendingDetection {
    /// When every agent on the roster that watches the killed one reported the loss: the last
    /// report's arrival and every reporter's tick; otherwise who has not reported yet.
    pub(crate) fn settled(&self, s: &RecordState) -> Result<Detected, String> {
        let mut last = self.killed;
        let mut seen_at = Vec::new();
        let mut missing = Vec::new();
        for survivor in s
            .roster
            .live_ids()
            .into_iter()
            .filter(|&a| self.watchers.contains(a))
        {
            let report = s.reports_since(self.mark).iter().find(|r| {
                r.reporter == survivor
                    && r.event
                        == AgentEvent::NeighbourLost {
                            agent: self.agent.get(),
                        }
            });
            match report {
                Some(r) => {
                    last = last.max(r.received);
                    seen_at.push((survivor, r.stamp));
                }
                None => missing.push(survivor.to_string()),
            }
        }
        if missing.is_empty() {
            Ok(Detected {
                last_report: last,
                seen_at,
            })
        } else {
            Err(format!(
                "no NeighbourLost {{ agent: {} }} yet from agents {}",
                self.agent,
                missing.join(", ")
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_frames::{event, id, run};

    #[test]
    fn a_detection_needs_every_survivor_and_only_reports_after_the_kill() {
        let mut state = RecordState::new(run(), 3);
        event(&mut state, 1, AgentEvent::NeighbourLost { agent: 3 });
        let pending = PendingDetection {
            agent: id(3),
            tick: 4,
            killed: std::time::Instant::now(),
            mark: state.reports.len(),
            watchers: Watched::Every,
        };
        state.roster.set_live(id(3), false);
        // The report before the mark (an earlier life's loss) does not count.
        let missing = pending.settled(&state).expect_err("nobody reported yet");
        assert!(missing.contains("agents 1, 2"), "{missing}");
        event(&mut state, 2, AgentEvent::NeighbourLost { agent: 3 });
        event(&mut state, 1, AgentEvent::NeighbourJoined { agent: 3 });
        assert!(pending.settled(&state).is_err());
        event(&mut state, 1, AgentEvent::NeighbourLost { agent: 3 });
        let detected = pending.settled(&state).expect("both reported");
        assert!(detected.last_report >= pending.killed);
        // `event` stamps its reports 0.
        assert_eq!(detected.seen_at, [(id(1), 0), (id(2), 0)]);
    }
}

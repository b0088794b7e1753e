//! One UAV of a trail formation as a [`Law`]: the information layer is the agent's consensus
//! clock ξᵢ ([`ConsensusAgent`], (3.7) with the common input u = 1), the tracking layer the
//! saturation controller (5.34)/(5.35) on its slot of the reference path, and the plant (5.3)
//! or the autopilots (5.1) — [`TrailUav`].
//!
//! Per tick k (docs/PROTOCOL.md §9.9): the UAV has sensed its slot at ξᵢ[k] (the snapshot of
//! tick k shows that reference and command); the clock updates; [`Law::advance`] flies one tick
//! with the command held and senses the slot at ξᵢ[k + 1]. A restarted agent keeps its UAV's
//! last recorded state and seeds its clock with the weighted mean of the clocks it hears.

use super::TrailUav;
use crate::consensus::ConsensusAgent;
use crate::law::{Heard, Law, Snapshot, Step};
use crate::trajectory::Trajectory;
use wire::Measures;

/// One UAV agent (module doc).
#[derive(Debug, Clone)]
pub struct UavAgent {
    clock: ConsensusAgent,
    uav: TrailUav,
    trajectory: Trajectory,
    /// Path time between this UAV's slot and the clock: its slot flies the reference at
    /// `ξᵢ + slot_offset_secs`.
    slot_offset_secs: f64,
    dt: f64,
}

impl UavAgent {
    /// A UAV flying `uav` on the path time `clock + slot_offset_secs` of `trajectory`, with
    /// plant step `dt`; it senses its slot at once. `clock` holds a one-component state.
    pub fn new(
        clock: ConsensusAgent,
        uav: TrailUav,
        trajectory: Trajectory,
        slot_offset_secs: f64,
        dt: f64,
    ) -> Self {
        let mut agent = Self {
            clock,
            uav,
            trajectory,
            slot_offset_secs,
            dt,
        };
        agent.sense();
        agent
    }

    fn sense(&mut self) {
        let time = self.clock.state().first().copied().unwrap_or(0.0);
        self.uav
            .sense(&self.trajectory, time + self.slot_offset_secs);
    }
}

impl Law for UavAgent {
    fn state(&self) -> &[f64] {
        self.clock.state()
    }

    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        self.clock.update(step, heard);
    }

    fn advance(&mut self) {
        self.uav.advance(self.dt);
        self.sense();
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        let sync_error = self.clock.sync_error();
        let sample = self.uav.sample(0.0, sync_error);
        Snapshot {
            xi: self.clock.state().to_vec(),
            measures: Measures {
                goal_error: 0.0,
                sync_error,
                tracking_error: sample.tracking_error,
            },
            vehicle: Some(sample),
        }
    }

    /// The clock is seeded with the weighted mean of the clocks heard (kept if none is heard);
    /// the UAV keeps its resumed state and senses its slot at the new clock.
    fn rejoin(&mut self, heard: &[Heard<'_>]) {
        self.clock.seed_from(heard);
        self.sense();
    }
}

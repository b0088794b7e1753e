//! The UAV layer of a consensus run with `[uavs]`: every agent's fixed-wing UAV
//! (`control::uav::TrailUav`) on the path time its consensus clock ξᵢ gives, stepped with the
//! consensus reference in the order the agent processes step it (docs/PROTOCOL.md §9.9):
//! at tick k each live UAV has sensed its slot at ξᵢ[k] and is recorded; after the consensus
//! update it integrates one tick with that command and senses its slot at ξᵢ[k + 1]. A dead
//! agent's UAV is frozen; a restarted one resumes from its last recorded state.

use control::uav::{AutopilotState, TrailUav};
use scenario::{Scenario, UavTrail};
use wire::VehicleSample;

/// The UAVs of a run (module doc).
#[derive(Debug, Clone)]
pub(crate) struct UavLayer<'a> {
    trail: &'a UavTrail,
    uavs: Vec<TrailUav>,
    /// Each UAV's last recorded state, its state on restart.
    last_recorded: Vec<AutopilotState>,
}

impl<'a> UavLayer<'a> {
    /// The scenario's UAVs at t = 0, sensed at their clocks `xi` (one component per agent);
    /// `None` without `[uavs]`.
    pub(crate) fn new(scenario: &'a Scenario, xi: &[f64]) -> Option<Self> {
        let trail = scenario.uavs.as_ref()?;
        let plant = trail.velocity_plant();
        let states: Vec<AutopilotState> = (0..trail.initial_errors.len())
            .map(|i| trail.initial_state(i, xi[i]))
            .collect();
        let mut layer = Self {
            trail,
            uavs: states
                .iter()
                .map(|s| TrailUav::new(&trail.params, plant, *s))
                .collect(),
            last_recorded: states,
        };
        for (i, clock) in xi.iter().enumerate() {
            layer.sense(i, *clock);
        }
        Some(layer)
    }

    fn sense(&mut self, agent: usize, clock: f64) {
        let slot = self.trail.slot_time(agent, clock);
        self.uavs[agent].sense(&self.trail.reference.trajectory, slot);
    }

    /// UAV `agent`'s record now (remembered as its restart state), with the synchronisation
    /// error of its clock's latest update.
    pub(crate) fn record(&mut self, agent: usize, sync_error: f64) -> VehicleSample {
        self.last_recorded[agent] = *self.uavs[agent].state();
        self.uavs[agent].sample(0.0, sync_error)
    }

    /// After the consensus update of tick k: each live UAV flies one tick with its command and
    /// senses its slot at its new clock `xi[i]`.
    pub(crate) fn advance(&mut self, alive: &[bool], xi: &[f64], dt: f64) {
        for i in 0..self.uavs.len() {
            if alive[i] {
                self.uavs[i].advance(dt);
                self.sense(i, xi[i]);
            }
        }
    }

    /// UAV `agent` restarted with clock `clock`: back to its last recorded state, sensed.
    pub(crate) fn restart(&mut self, agent: usize, clock: f64) {
        let trail = self.trail;
        self.uavs[agent] = TrailUav::new(
            &trail.params,
            trail.velocity_plant(),
            self.last_recorded[agent],
        );
        self.sense(agent, clock);
    }
}

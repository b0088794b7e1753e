//! One UAV agent of a `[uavs]` trail formation, the three layers of BRIEF §2 in one process:
//! the information layer is the agent's consensus clock ξᵢ ([`ConsensusAgent`], (3.7) with
//! the common input), the tracking layer the saturation controller (5.34)/(5.35) on the path
//! time of its slot, the plant (5.3) or (5.1) — `control::uav::TrailUav`.
//!
//! Per tick k, as the reference steps it (docs/PROTOCOL.md §9.9): the UAV has sensed its slot
//! at ξᵢ[k] (telemetry of tick k shows that reference and command); the clock updates; the
//! UAV flies one tick with the command and senses its slot at ξᵢ[k + 1]. A restarted agent
//! resumes its UAV's last recorded state and seeds its clock from its neighbours' clocks.

use control::consensus::{Neighbour, weighted_mean};
use control::uav::TrailUav;
use scenario::{Scenario, UavTrail};
use wire::{Measures, VehicleSample};

use crate::consensus_agent::ConsensusAgent;
use crate::graph_view::GraphView;
use crate::law::{Law, UpdateCounters, Waiting};
use crate::mailbox::Mailbox;

/// Why a UAV agent could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UavAgentError {
    /// The resume file's clock is not one number.
    #[error("the resume state's ξ must be the agent's clock, one number; got {0} numbers")]
    ResumeClock(usize),
    /// The resume file's vehicle state is missing or malformed.
    #[error("the resume state needs the UAV's 4-number state [x, y, ψ, v], finite")]
    ResumeState,
}

/// One UAV agent (module doc).
#[derive(Debug, Clone)]
pub struct UavAgent {
    me: usize,
    dt: f64,
    trail: UavTrail,
    clock: ConsensusAgent,
    uav: TrailUav,
}

impl UavAgent {
    /// Agent `me` (0-based) of `scenario`, from t = 0 or from a resume state (`xi`: its clock,
    /// `state`: `[x, y, ψ, v]` as telemetry records it). `None` without `[uavs]` and
    /// `[consensus]`.
    pub fn new(
        scenario: &Scenario,
        me: usize,
        resume: Option<(&[f64], Option<&[f64]>)>,
    ) -> Option<Result<Self, UavAgentError>> {
        let trail = scenario.uavs.clone()?;
        let resumed = match resume {
            None => None,
            Some((xi, state)) => {
                if xi.len() != 1 {
                    return Some(Err(UavAgentError::ResumeClock(xi.len())));
                }
                let Some(state) = state.and_then(TrailUav::state_from_slice) else {
                    return Some(Err(UavAgentError::ResumeState));
                };
                Some((xi.to_vec(), state))
            }
        };
        let clock = ConsensusAgent::new(scenario, me, resumed.as_ref().map(|(xi, _)| xi.clone()))?;
        let time = clock.state()[0];
        let state = resumed.map_or_else(|| trail.initial_state(me, time), |(_, s)| s);
        let mut uav = TrailUav::new(&trail.params, trail.velocity_plant(), state);
        uav.sense(&trail.reference.trajectory, trail.slot_time(me, time));
        Some(Ok(Self {
            me,
            dt: scenario.run.dt,
            trail,
            clock,
            uav,
        }))
    }
}

impl Law for UavAgent {
    fn xi(&self) -> Vec<f64> {
        self.clock.xi()
    }

    fn updates_at(&self, k: u64) -> bool {
        self.clock.updates_at(k)
    }

    fn try_update(
        &mut self,
        k: u64,
        pattern: usize,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<(), Waiting> {
        self.clock.try_update(k, pattern, mailbox, view)
    }

    fn advance(&mut self) {
        self.uav.advance(self.dt);
        let time = self.clock.state()[0];
        self.uav.sense(
            &self.trail.reference.trajectory,
            self.trail.slot_time(self.me, time),
        );
    }

    fn snapshot(&self, _pattern: usize) -> (Option<VehicleSample>, Measures) {
        let sync_error = self.clock.sync_error();
        let sample = self.uav.sample(0.0, sync_error);
        let measures = Measures {
            goal_error: 0.0,
            sync_error,
            tracking_error: sample.tracking_error,
        };
        (Some(sample), measures)
    }

    fn counters(&self) -> UpdateCounters {
        self.clock.counters()
    }

    /// A rejoining UAV seeds its clock with the weighted mean of the neighbour clocks it hears
    /// at tick `k` (keeping its last recorded one if it hears no one) and senses its slot there;
    /// its UAV resumes its last recorded state (docs/PROTOCOL.md §9.9).
    fn reseed(&mut self, k: u64, mailbox: &Mailbox, view: &mut GraphView) -> Result<(), Waiting> {
        let got = self.clock.gather(k, mailbox, view)?;
        let neighbours: Vec<Neighbour> =
            got.values.iter().map(|(w, v)| (*w, v.as_slice())).collect();
        if let Some(seed) = weighted_mean(&neighbours) {
            self.clock.set_state(seed);
        }
        let time = self.clock.state()[0];
        self.uav.sense(
            &self.trail.reference.trajectory,
            self.trail.slot_time(self.me, time),
        );
        Ok(())
    }
}

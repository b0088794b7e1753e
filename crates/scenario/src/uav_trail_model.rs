//! `[uavs]`: a fixed-wing UAV of Sec. 5.2 on every information-only agent, the agents' ξᵢ
//! being the formation clock, flown in trail along one reference path.
//!
//! The three layers of `[uavs]` (docs/SCENARIOS.md): the information layer is the consensus of
//! `[consensus]` — with `p = 1` and a common input (3.7), normally `u = 1`, ξᵢ is agent i's copy
//! of the formation's time along the path, agreed with its neighbours; the tracking layer is the
//! saturation controller (5.34)/(5.35) following agent i's slot of the path, the reference at
//! time `ξᵢ + (N − i)·spacing` (UAV 1 leads, UAV N flies the path's start); the plant is (5.3)
//! or the autopilot model (5.1).

use control::uav::{AutopilotState, TrackingError, UavParams, VelocityPlant};

use crate::study_model::{InitialPose, ReferencePath, UavPlant};

/// The resolved `[uavs]` section (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct UavTrail {
    /// Table 5.1: limits 𝒰₁ (5.4), margins (5.5), CLF constants, gains, autopilot constants.
    pub params: UavParams,
    /// The kinematic model (5.3) or the first-order autopilots (5.1).
    pub plant: UavPlant,
    /// The common reference path, inside the envelope (5.5) (checked when resolving).
    pub reference: ReferencePath,
    /// Path time between consecutive UAVs (s), ≥ 0: UAV i (1-based) flies the reference at
    /// time `ξᵢ + (N − i)·spacing_secs`.
    pub spacing_secs: f64,
    /// Per UAV (N rows), the error coordinates (5.6) of its pose at t = 0 with respect to its
    /// slot's reference pose at t = 0.
    pub initial_errors: Vec<TrackingError>,
    /// Airspeed of every UAV at t = 0 (m/s), for the autopilot plant (the kinematic plant flies
    /// the command exactly).
    pub initial_speed: f64,
}

impl UavTrail {
    /// The path time of UAV `agent`'s (0-based) slot when its clock reads `clock`:
    /// `clock + (N − 1 − agent)·spacing_secs`.
    pub fn slot_time(&self, agent: usize, clock: f64) -> f64 {
        let n = self.initial_errors.len();
        clock + (n.saturating_sub(1 + agent)) as f64 * self.spacing_secs
    }

    /// The plant every UAV flies: (5.3), or the autopilots (5.1) from the initial airspeed.
    pub fn velocity_plant(&self) -> VelocityPlant {
        match self.plant {
            UavPlant::Kinematic => VelocityPlant::Kinematic,
            UavPlant::Autopilot => VelocityPlant::Autopilot {
                constants: self.params.autopilot,
                initial_v: self.initial_speed,
            },
        }
    }

    /// UAV `agent`'s (0-based) state at t = 0 when its clock reads `clock`: its initial error
    /// (5.6) with respect to its slot's reference pose, at the initial airspeed.
    pub fn initial_state(&self, agent: usize, clock: f64) -> AutopilotState {
        let reference = self
            .reference
            .trajectory
            .sample(self.slot_time(agent, clock))
            .pose;
        AutopilotState {
            pose: InitialPose::Error(self.initial_errors[agent]).pose(&reference),
            v: self.initial_speed,
        }
    }
}

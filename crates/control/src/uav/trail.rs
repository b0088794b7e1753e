//! One fixed-wing UAV of a trail formation, as a plain struct: the tracking layer and the plant
//! (ARCHITECTURE.md, "Three layers") of a UAV whose information layer is the consensus clock
//! ξᵢ (3.7), [`super::UavAgent`].
//!
//! Per tick: [`TrailUav::sense`] with the path time of its slot (from its clock ξᵢ at the
//! tick) takes the reference sample there and runs the saturation controller (5.34)/(5.35) on
//! the current pose; [`TrailUav::advance`] integrates the plant — (5.3), or the autopilots
//! (5.1) — one RK4 step of `dt` with that command held. This is the sampled loop of
//! [`super::simulate_velocity_tracking`] with the clock in place of the time (tested bit for
//! bit), so a UAV on a perfect clock `ξᵢ = t` flies exactly the single-UAV study.

use super::{
    AutopilotState, SaturationController, SaturationOutput, UavParams, VelocityCommand,
    VelocityPlant, step_autopilot, step_kinematics,
};
use crate::trajectory::{ReferenceSample, Trajectory};
use wire::VehicleSample;

/// Components of a UAV's recorded state: `[x, y, ψ, v]`.
pub const UAV_STATE_LEN: usize = 4;

/// One UAV of the trail (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrailUav {
    controller: SaturationController,
    plant: VelocityPlant,
    state: AutopilotState,
    /// The reference and the controller's output at the current tick (after [`Self::sense`]).
    sensed: Option<(ReferenceSample, SaturationOutput)>,
}

impl TrailUav {
    /// A UAV with the limits and gains of `params` on `plant`, in `state`.
    ///
    /// ```
    /// use control::trajectory::{Pose, Trajectory};
    /// use control::uav::{AutopilotState, TrailUav, UavParams, VelocityPlant};
    /// let path = Trajectory::from_pieces(Pose::new(0.0, 0.0, 0.0), &[(10.0, 0.0, 100.0)]).unwrap();
    /// let start = AutopilotState { pose: Pose::new(-5.0, 3.0, 0.2), v: 10.0 };
    /// let mut uav = TrailUav::new(&UavParams::table_5_1(), VelocityPlant::Kinematic, start);
    /// for k in 0..3000 {
    ///     uav.sense(&path, k as f64 * 0.02);
    ///     uav.advance(0.02);
    /// }
    /// uav.sense(&path, 60.0);
    /// assert!(uav.position_error_m() < 0.5);
    /// ```
    pub fn new(params: &UavParams, plant: VelocityPlant, state: AutopilotState) -> Self {
        Self {
            controller: SaturationController::new(params),
            plant,
            state,
            sensed: None,
        }
    }

    /// The plant state now.
    pub fn state(&self) -> &AutopilotState {
        &self.state
    }

    /// `[x, y, ψ, v]` now, as telemetry records it.
    pub fn state_array(&self) -> [f64; UAV_STATE_LEN] {
        let p = &self.state.pose;
        [p.x, p.y, p.heading, self.state.v]
    }

    /// The state from `[x, y, ψ, v]` (a resume file), or `None` if it is not four finite
    /// numbers.
    pub fn state_from_slice(values: &[f64]) -> Option<AutopilotState> {
        match *values {
            [x, y, heading, v] if values.iter().all(|x| x.is_finite()) => Some(AutopilotState {
                pose: crate::trajectory::Pose::new(x, y, heading),
                v,
            }),
            _ => None,
        }
    }

    /// Takes the reference at path time `slot_time_s` and the controller's command at the
    /// current pose (held by [`Self::advance`]).
    pub fn sense(&mut self, trajectory: &Trajectory, slot_time_s: f64) {
        let reference = trajectory.sample(slot_time_s);
        let out = self.controller.track(&self.state.pose, &reference);
        self.sensed = Some((reference, out));
    }

    /// The command of the latest [`Self::sense`] (none before the first).
    pub fn command(&self) -> Option<VelocityCommand> {
        self.sensed.map(|(_, out)| out.command)
    }

    /// `‖p_r − p‖` at the latest [`Self::sense`] (m); 0 before the first.
    pub fn position_error_m(&self) -> f64 {
        self.sensed.map_or(0.0, |(r, _)| {
            (r.pose.x - self.state.pose.x).hypot(r.pose.y - self.state.pose.y)
        })
    }

    /// One RK4 step of `dt_s` with the sensed command held; a UAV that has not sensed yet
    /// keeps flying straight at its airspeed (the kinematic plant: stands still).
    pub fn advance(&mut self, dt_s: f64) {
        let command = self.command().unwrap_or(VelocityCommand {
            v: self.state.v,
            omega: 0.0,
        });
        self.state = match self.plant {
            VelocityPlant::Kinematic => AutopilotState {
                pose: step_kinematics(&self.state.pose, command, dt_s),
                v: command.v,
            },
            VelocityPlant::Autopilot { constants, .. } => {
                step_autopilot(&self.state, command, &constants, dt_s)
            }
        };
    }

    /// The telemetry record at the latest [`Self::sense`]: `state = [x, y, ψ, v]`,
    /// `desired = [x_r, y_r, ψ_r, v_r]`, `controls = [v^c, ω^c]`, `tracking_error = ‖p_r − p‖`;
    /// `goal_error` and `sync_error` as given (the information layer's).
    pub fn sample(&self, goal_error: f64, sync_error: f64) -> VehicleSample {
        let (desired, controls) = match self.sensed {
            Some((r, out)) => (
                vec![r.pose.x, r.pose.y, r.pose.heading, r.v],
                vec![out.command.v, out.command.omega],
            ),
            None => (Vec::new(), Vec::new()),
        };
        VehicleSample {
            state: self.state_array().to_vec(),
            desired,
            controls,
            tracking_error: self.position_error_m(),
            goal_error,
            sync_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{Pose, TurnRadius, WaypointPlan};
    use crate::uav::{LoopTiming, simulate_velocity_tracking};

    fn path() -> Trajectory {
        let plan = WaypointPlan::uniform(
            vec![[0.0, 0.0], [250.0, 0.0], [400.0, 180.0], [380.0, 420.0]],
            10.5,
            TurnRadius::FromLimits,
        );
        let params = UavParams::table_5_1();
        Trajectory::from_waypoints(&plan, &params.envelope()).expect("a feasible path")
    }

    #[test]
    fn on_a_perfect_clock_it_flies_the_single_uav_loop_bit_for_bit() {
        let params = UavParams::table_5_1();
        let trajectory = path();
        let start = Pose::new(-20.0, 15.0, 0.5);
        for plant in [
            VelocityPlant::Kinematic,
            VelocityPlant::Autopilot {
                constants: params.autopilot,
                initial_v: 10.0,
            },
        ] {
            let dt = 0.02;
            let steps = simulate_velocity_tracking(
                &SaturationController::new(&params),
                &trajectory,
                start,
                plant,
                LoopTiming {
                    plant_dt_s: dt,
                    control_period_steps: 1,
                    duration_s: 60.0,
                },
                |_, p| *p,
            );
            let v0 = match plant {
                VelocityPlant::Autopilot { initial_v, .. } => initial_v,
                VelocityPlant::Kinematic => 0.0,
            };
            let mut uav = TrailUav::new(&params, plant, AutopilotState { pose: start, v: v0 });
            for (k, step) in steps.iter().enumerate() {
                uav.sense(&trajectory, k as f64 * dt);
                assert_eq!(uav.state().pose, step.pose, "{plant:?}, update {k}");
                assert_eq!(uav.command(), Some(step.command));
                uav.advance(dt);
            }
        }
    }

    #[test]
    fn commands_stay_in_u1_and_a_late_clock_puts_the_uav_behind_its_slot() {
        let params = UavParams::table_5_1();
        let trajectory = path();
        let start = AutopilotState {
            pose: Pose::new(0.0, 0.0, 0.0),
            v: 10.5,
        };
        let plant = VelocityPlant::Autopilot {
            constants: params.autopilot,
            initial_v: 10.5,
        };
        let mut on_time = TrailUav::new(&params, plant, start);
        let mut late = on_time;
        for k in 0..2000 {
            let t = k as f64 * 0.02;
            on_time.sense(&trajectory, t);
            late.sense(&trajectory, t - 2.0); // a clock 2 s behind
            for uav in [&on_time, &late] {
                let c = uav.command().expect("sensed");
                assert!(params.limits.contains(c), "{c:?} outside U1 at t = {t}");
            }
            on_time.advance(0.02);
            late.advance(0.02);
        }
        let slot = trajectory.sample(40.0).pose;
        let ahead = |u: &TrailUav| u.state().pose.distance_to(&slot);
        assert!(
            ahead(&on_time) < 1.0,
            "on time: {} m from the slot",
            ahead(&on_time)
        );
        assert!(
            (ahead(&late) - 21.0).abs() < 3.0,
            "2 s late at 10.5 m/s: about 21 m behind, got {}",
            ahead(&late)
        );
    }

    #[test]
    fn a_resume_state_reads_back_and_rejects_garbage() {
        let state = AutopilotState {
            pose: Pose::new(1.0, 2.0, 0.3),
            v: 9.0,
        };
        let uav = TrailUav::new(&UavParams::table_5_1(), VelocityPlant::Kinematic, state);
        assert_eq!(TrailUav::state_from_slice(&uav.state_array()), Some(state));
        assert_eq!(TrailUav::state_from_slice(&[1.0, 2.0, 3.0]), None);
        assert_eq!(TrailUav::state_from_slice(&[1.0, 2.0, f64::NAN, 9.0]), None);
    }
}

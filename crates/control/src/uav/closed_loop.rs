//! A sampled closed loop for velocity-commanded vehicles (the UAV of Sec. 5.2, the kinematic
//! robot of Sec. 5.3), used by the tests here and usable by the reference simulator.
//!
//! The tracker runs every `control_period_steps` plant steps on the *measured* pose (a
//! measurement function can add noise, see `crate::disturbance`); its command is held
//! (zero-order hold) while the plant is integrated with RK4 at `plant_dt_s`.

use super::error::TrackingError;
use super::model::{
    AutopilotConstants, AutopilotState, VelocityCommand, step_autopilot, step_kinematics,
};
use crate::trajectory::{Pose, ReferenceSample, Trajectory};

/// A law that maps a measured pose and the reference to a velocity command.
pub trait VelocityTracker {
    /// The command `(v^c, ω^c)` for this update.
    fn velocity_command(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand;
}

/// The plant driven by the velocity commands.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum VelocityPlant {
    /// The kinematic model (5.3)/(5.43): the vehicle flies the command exactly.
    Kinematic,
    /// The first-order autopilots of (5.1), starting at airspeed `initial_v`.
    Autopilot {
        /// `α_ψ`, `α_v`.
        constants: AutopilotConstants,
        /// Airspeed at `t = 0` (m/s).
        initial_v: f64,
    },
}

/// Time grid of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoopTiming {
    /// Plant integration step (s).
    pub plant_dt_s: f64,
    /// Plant steps per controller update (≥ 1).
    pub control_period_steps: usize,
    /// Simulated duration (s).
    pub duration_s: f64,
}

/// One controller update of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingStep {
    /// Time of the update (s).
    pub t_s: f64,
    /// True pose at the update.
    pub pose: Pose,
    /// Reference at the update.
    pub reference: ReferenceSample,
    /// Command issued (held until the next update).
    pub command: VelocityCommand,
    /// True error coordinates (5.6) at the update.
    pub error: TrackingError,
}

/// Runs `tracker` on `plant` along `trajectory` from `initial`; `measure(k, pose)` returns the
/// pose the tracker sees at update `k` (the identity for perfect sensing).
pub fn simulate_velocity_tracking(
    tracker: &impl VelocityTracker,
    trajectory: &Trajectory,
    initial: Pose,
    plant: VelocityPlant,
    timing: LoopTiming,
    mut measure: impl FnMut(usize, &Pose) -> Pose,
) -> Vec<TrackingStep> {
    let per_update = timing.control_period_steps.max(1);
    let update_dt = timing.plant_dt_s * per_update as f64;
    let updates = (timing.duration_s / update_dt).round() as usize;
    let mut state = AutopilotState {
        pose: initial,
        v: match plant {
            VelocityPlant::Autopilot { initial_v, .. } => initial_v,
            VelocityPlant::Kinematic => 0.0,
        },
    };
    let mut out = Vec::with_capacity(updates);
    for k in 0..updates {
        let t_s = k as f64 * update_dt;
        let reference = trajectory.sample(t_s);
        let command = tracker.velocity_command(&measure(k, &state.pose), &reference);
        out.push(TrackingStep {
            t_s,
            pose: state.pose,
            reference,
            command,
            error: TrackingError::new(&state.pose, &reference.pose),
        });
        for _ in 0..per_update {
            state = match plant {
                VelocityPlant::Kinematic => AutopilotState {
                    pose: step_kinematics(&state.pose, command, timing.plant_dt_s),
                    v: command.v,
                },
                VelocityPlant::Autopilot { constants, .. } => {
                    step_autopilot(&state, command, &constants, timing.plant_dt_s)
                }
            };
        }
    }
    out
}

/// Summary numbers of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingMetrics {
    /// `∫ ‖(x_r − x, y_r − y)‖ dt` (m·s), rectangle rule over the updates.
    pub integrated_position_error_m_s: f64,
    /// Largest position error (m).
    pub max_position_error_m: f64,
    /// Position error at the last update (m).
    pub final_position_error_m: f64,
    /// `|ψ_e|` at the last update (rad).
    pub final_heading_error_rad: f64,
    /// Total variation `Σ |v^c_k − v^c_{k−1}|` of the speed command (m/s).
    pub speed_command_variation: f64,
    /// Total variation `Σ |ω^c_k − ω^c_{k−1}|` of the turn-rate command (rad/s).
    pub turn_rate_command_variation: f64,
}

impl TrackingMetrics {
    /// The metrics of a run (updates equally spaced).
    pub fn of(steps: &[TrackingStep]) -> Self {
        let dt = if steps.len() > 1 {
            steps[1].t_s - steps[0].t_s
        } else {
            0.0
        };
        let errors = steps.iter().map(|s| s.error.position_norm());
        let last = steps.last();
        Self {
            integrated_position_error_m_s: errors.clone().sum::<f64>() * dt,
            max_position_error_m: errors.fold(0.0, f64::max),
            final_position_error_m: last.map_or(0.0, |s| s.error.position_norm()),
            final_heading_error_rad: last.map_or(0.0, |s| s.error.heading_e.abs()),
            speed_command_variation: steps
                .windows(2)
                .map(|w| (w[1].command.v - w[0].command.v).abs())
                .sum(),
            turn_rate_command_variation: steps
                .windows(2)
                .map(|w| (w[1].command.omega - w[0].command.omega).abs())
                .sum(),
        }
    }

    /// Largest position error over the updates at or after `t_s` (m).
    pub fn max_position_error_after(steps: &[TrackingStep], t_s: f64) -> f64 {
        steps
            .iter()
            .filter(|s| s.t_s >= t_s)
            .map(|s| s.error.position_norm())
            .fold(0.0, f64::max)
    }
}

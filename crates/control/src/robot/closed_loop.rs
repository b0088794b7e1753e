//! A sampled closed loop of the dynamic robot (5.43)/(5.44) under nonsmooth backstepping.

use super::backstepping::{BacksteppingController, BacksteppingOutput};
use super::model::{RobotParams, RobotState, step_dynamics};
use super::velocity::VelocityLaw;
use crate::trajectory::{ReferenceSample, Trajectory};
use crate::uav::LoopTiming;

/// One controller update of a dynamic run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DynamicStep {
    /// Time (s).
    pub t_s: f64,
    /// True state at the update.
    pub state: RobotState,
    /// Reference at the update.
    pub reference: ReferenceSample,
    /// The controller's output, with `(F, τ)` as the law computed it.
    pub output: BacksteppingOutput,
    /// Whether the actuators had to clip `(F, τ)` to their limits at this update.
    pub clipped: bool,
}

/// Runs `controller` on the dynamic model from `initial`; `(F, τ)` is clipped to the
/// actuator limits of `params` (and the clipping recorded) and held between updates;
/// `measure(k, state)` returns the state the controller sees at update `k`.
pub fn simulate_dynamic_tracking<L: VelocityLaw>(
    controller: &BacksteppingController<L>,
    trajectory: &Trajectory,
    initial: RobotState,
    params: &RobotParams,
    timing: LoopTiming,
    mut measure: impl FnMut(usize, &RobotState) -> RobotState,
) -> Vec<DynamicStep> {
    let per_update = timing.control_period_steps.max(1);
    let update_dt = timing.plant_dt_s * per_update as f64;
    let updates = (timing.duration_s / update_dt).round() as usize;
    let mut state = initial;
    let mut out = Vec::with_capacity(updates);
    for k in 0..updates {
        let t_s = k as f64 * update_dt;
        let reference = trajectory.sample(t_s);
        let output = controller.update(&measure(k, &state), &reference);
        let applied = params.actuators.clip(output.force_torque);
        out.push(DynamicStep {
            t_s,
            state,
            reference,
            output,
            clipped: applied != output.force_torque,
        });
        for _ in 0..per_update {
            state = step_dynamics(&state, applied, params, timing.plant_dt_s);
        }
    }
    out
}

//! Saturated tracking control of a nonholonomic mobile robot (Sec. 5.3).
//!
//! | item | dissertation |
//! |---|---|
//! | [`dynamics`], [`step_dynamics`], [`RobotState`] | kinematics (5.43) and dynamics (5.44) |
//! | [`RobotParams::table_5_2`] | Table 5.2, constraints (5.45), margins (5.47), `|F| ≤ 30 N`, `|τ| ≤ 230 N·m` |
//! | error coordinates | (5.48)–(5.54) are (5.6)–(5.11) with θ for ψ and λ for m: `crate::uav::{TrackingError, ChainedCoordinates, ClfState}` |
//! | [`DiscontinuousVelocityController`] | (5.56)/(5.57) |
//! | [`SaturationVelocityController`] | (5.58)/(5.59) |
//! | [`BacksteppingController`] | nonsmooth backstepping (5.60)–(5.62) |
//! | [`simulate_dynamic_tracking`] | a sampled closed loop of the dynamic model |
//! | [`WheelLoop`] | the testbed's PID wheel-velocity loop between `v^c, ω^c` and the robot (Fig. 5.11) |
//!
//! The kinematic (velocity-commanded) robot runs in `crate::uav::simulate_velocity_tracking`
//! with `VelocityPlant::Kinematic`.

mod backstepping;
mod closed_loop;
mod model;
#[cfg(test)]
mod tracking_tests;
mod velocity;
mod wheels;

pub use backstepping::{
    BacksteppingController, BacksteppingOutput, clf_cross_term, drift, input_matrix,
};
pub use closed_loop::{DynamicStep, simulate_dynamic_tracking};
pub use model::{ActuatorLimits, ForceTorque, RobotParams, RobotState, dynamics, step_dynamics};
pub use velocity::{
    DiscontinuousVelocityController, SaturationVelocityController, VelocityLaw, sgn,
};
pub use wheels::{WheelLoop, WheelState};

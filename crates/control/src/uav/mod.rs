//! Trajectory tracking for UAVs with velocity and heading-rate constraints (Sec. 5.2).
//!
//! | item | dissertation |
//! |---|---|
//! | [`autopilot_dynamics`], [`reduced_autopilot_dynamics`], [`kinematics`] | (5.1), (5.2), (5.3) |
//! | [`VelocityLimits`] | 𝒰₁ (5.4) (and (5.45) for the robot) |
//! | [`ReferenceMargins`] | `ε_v`, `ε_ω` of (5.5) (`ε_v1 … ε_ω2` of (5.47)) |
//! | [`TrackingError`], [`ChainedCoordinates`], [`TransformedInputs`], [`InputBounds`], [`ClfState`] | (5.6)–(5.11) |
//! | [`p_function`], [`clf_value`], [`w_function`] | Lemma 5.2.1, Theorem 5.2.2, (5.14) |
//! | [`TheoreticalBounds`] | (5.17)–(5.21), (5.29)–(5.33) |
//! | [`SaturationController`] | Lemma 5.2.3, (5.34)/(5.35) |
//! | [`UavParams::table_5_1`] | Table 5.1 |
//! | [`ClippedKanayama`] | baseline: Kanayama's law clipped to 𝒰₁ |
//! | [`simulate_velocity_tracking`] | a sampled closed loop for any [`VelocityTracker`] |
//! | [`TrailUav`] | one UAV of a trail formation: (5.34)/(5.35) on the path time its consensus clock ξᵢ gives |
//!
//! Per vehicle: build a [`SaturationController`] once, then call
//! [`SaturationController::track`] at every control update with the measured pose and the
//! reference sample; hold the command while the plant integrates.

mod agent;
mod bounds;
mod clf;
mod closed_loop;
mod error;
mod kanayama;
mod model;
mod saturation_controller;
#[cfg(test)]
mod tracking_tests;
mod trail;

pub use agent::UavAgent;
pub use bounds::TheoreticalBounds;
pub use clf::{clf_gradient, clf_rate, clf_value, p_function, w_function, w_is_positive_definite};
pub use closed_loop::{
    LoopTiming, TrackingMetrics, TrackingStep, VelocityPlant, VelocityTracker,
    simulate_velocity_tracking,
};
pub use error::{ChainedCoordinates, ClfState, InputBounds, TrackingError, TransformedInputs};
pub use kanayama::{ClippedKanayama, KanayamaGains};
pub use model::{
    AutopilotConstants, AutopilotState, ClfGains, ReferenceMargins, SaturationGains, UavParams,
    VelocityCommand, VelocityLimits, altitude_dynamics, autopilot_dynamics, heading_command,
    kinematics, reduced_autopilot_dynamics, step_autopilot, step_kinematics,
};
pub use saturation_controller::{SaturationController, SaturationOutput, sat};
pub use trail::{TrailUav, UAV_STATE_LEN};

/// The dissertation's name for the constraint set (5.4) on `(v^c, ω^c)`.
pub type U1 = VelocityLimits;

/// The dissertation's name for the transformed constraint set (5.10) on `(u₀, u₁)`.
pub type U2 = InputBounds;

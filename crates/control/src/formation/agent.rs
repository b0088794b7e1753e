//! One agent's control update of Sec. 4.2 (Fig. 4.3): information layer and tracking layer in the
//! one order that the reference simulator and the distributed agents must share.
//!
//! At a control instant, with ξ_i, the neighbours' ξ_j as received, the current pattern and the
//! spacecraft's measured state X_i:
//!
//! 1. `X_i^d` from ξ_i by (4.1); `e_Ti = ‖X_i − X_i^d‖²` (formation feedback z_i);
//! 2. ξ̇_i by (4.8)–(4.11) with `Γ_Gi = D_G + K_F e_Ti`;
//! 3. `Ẋ_i^d` by (4.2); force (4.6) and torque (4.7), saturated per axis;
//! 4. ξ_i advanced over the control period by [`crate::virtual_structure::step`] (neighbours and
//!    `e_Ti` held).
//!
//! The caller then holds the control while it steps the plant
//! ([`crate::spacecraft::plant_step`]) at `dt` until the next control instant.

use crate::spacecraft::{
    self, Desired, PlaceHolder, SpacecraftControl, SpacecraftParams, SpacecraftState,
    TrackingError, TrackingGains,
};
use crate::virtual_structure::{
    self, CoordinationRate, CoordinationVector, FormationPattern, VirtualStructureGains,
};

/// Everything one agent needs for one control update.
#[derive(Debug, Clone, Copy)]
pub struct AgentInput<'a> {
    /// This agent's instantiation ξ_i.
    pub xi: &'a CoordinationVector,
    /// Its weighted neighbour set `[(a_ij, ξ_j)]`, as received this update.
    pub neighbours: &'a [(f64, &'a CoordinationVector)],
    /// The current formation pattern ξ^d.
    pub pattern: &'a FormationPattern,
    /// Gains of (4.8)–(4.11).
    pub gains: &'a VirtualStructureGains,
    /// This spacecraft's place-holder `r_iF^d`, `q_iF^d`.
    pub place: &'a PlaceHolder,
    /// The spacecraft's state X_i now.
    pub state: &'a SpacecraftState,
    /// Its mass, inertia and actuator limits.
    pub params: &'a SpacecraftParams,
    /// Its tracking gains of (4.6)/(4.7).
    pub tracking: &'a TrackingGains,
    /// The control period `h` (s) over which ξ_i is advanced and the control held.
    pub control_period: f64,
}

/// The result of one control update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentUpdate {
    /// `X_i^d` and `Ẋ_i^d` at this instant, (4.1)/(4.2).
    pub desired: Desired,
    /// `e_Ti` and the Fig. 4.7 errors at this instant.
    pub tracking_error: TrackingError,
    /// ξ̇_i at this instant.
    pub xi_rate: CoordinationRate,
    /// The saturated force and torque to hold until the next update.
    pub control: SpacecraftControl,
    /// ξ_i one control period later.
    pub next_xi: CoordinationVector,
}

/// One agent's control update (module doc). Pure and deterministic: same inputs, same bits.
///
/// ```
/// use control::formation::{agent_update, AgentInput};
/// use control::spacecraft::*;
/// use control::virtual_structure::*;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let xi = CoordinationVector::at_rest(Vector3::zeros(), UnitQuaternion::identity(), Vector3::repeat(1.0));
/// let goal = FormationPattern::new(Vector3::zeros(),
///     UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 45f64.to_radians()), Vector3::repeat(1.0));
/// let place = PlaceHolder::aligned(Vector3::new(500.0, 0.0, 0.0));
/// let state = SpacecraftState::at_rest(Vector3::new(500.0, 0.0, 0.0), UnitQuaternion::identity());
/// let params = SpacecraftParams::unsaturated(150.0, Vector3::new(50.0, 50.0, 80.0));
/// let update = agent_update(&AgentInput {
///     xi: &xi, neighbours: &[], pattern: &goal, gains: &VirtualStructureGains::uniform(0.01, 0.2),
///     place: &place, state: &state, params: &params, tracking: &TrackingGains::uniform(0.01, 0.2),
///     control_period: 0.5,
/// });
/// assert_eq!(update.tracking_error.squared_norm, 0.0);  // on its mark
/// assert!(update.next_xi.angular_velocity.z > 0.0);      // the formation starts turning
/// ```
pub fn agent_update(input: &AgentInput<'_>) -> AgentUpdate {
    let desired_state = spacecraft::desired_state(input.xi, input.place);
    let tracking_error = spacecraft::tracking_error(input.state, &desired_state);
    let e_t = tracking_error.squared_norm;
    let xi_rate =
        virtual_structure::rate(input.xi, input.neighbours, input.pattern, e_t, input.gains);
    let desired = Desired {
        state: desired_state,
        rate: spacecraft::desired_rate(input.xi, &xi_rate, input.place),
    };
    let control = spacecraft::control(input.state, &desired, input.params, input.tracking);
    let next_xi = virtual_structure::step(
        input.xi,
        input.neighbours,
        input.pattern,
        e_t,
        input.gains,
        input.control_period,
    );
    AgentUpdate {
        desired,
        tracking_error,
        xi_rate,
        control,
        next_xi,
    }
}

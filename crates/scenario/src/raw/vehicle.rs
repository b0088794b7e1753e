//! The vehicle sections as written: `[vehicle]` (with `[vehicle.tracking]` and
//! `[[vehicle.override]]`), `[formation]` (with `[formation.gains]`), `[[pattern]]` and
//! `[sequencer]` — Sec. 4.2's spacecraft formations. Serde structs with spans; validated in
//! `crate::resolve::formation`.

use serde::{Deserialize, Serialize};

use super::{Finite, NonNegative, Numbers, OneOrList, Positive, S};

/// A 3×3 gain or inertia: a number `x` (x·I), three numbers (a diagonal) or three rows; the
/// shape is checked when resolving.
pub(crate) type RawMatrix3 = OneOrList<OneOrList<Finite>>;

/// One inline table for every agent, or a list with one per agent.
pub(crate) type RawOneOrMany<T> = OneOrList<T>;

/// A vector written as a list of numbers (its length is checked when resolving, where the
/// message names the pattern or agent it belongs to).
pub(crate) type RawVector = S<Vec<S<Finite>>>;

/// `[vehicle]`: the vehicle model and the physical parameters shared by every agent.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicle {
    pub model: Option<S<RawVehicleModel>>,
    pub mass: Option<S<Positive>>,
    pub inertia: Option<S<RawMatrix3>>,
    pub force_limit: Option<S<OneOrList<Finite>>>,
    pub torque_limit: Option<S<OneOrList<Finite>>>,
    pub tracking: Option<S<RawTracking>>,
    #[serde(rename = "override", default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<S<RawVehicleOverride>>,
}

/// `model = "spacecraft"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawVehicleModel {
    Spacecraft,
}

/// `[[vehicle.override]]`: one agent's own values; keys not given are inherited.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicleOverride {
    pub agent: S<i64>,
    pub mass: Option<S<Positive>>,
    pub inertia: Option<S<RawMatrix3>>,
    pub force_limit: Option<S<OneOrList<Finite>>>,
    pub torque_limit: Option<S<OneOrList<Finite>>>,
    pub tracking: Option<S<RawTracking>>,
}

/// `[vehicle.tracking]` (or an override's `tracking = { … }`): the gains of (4.6)/(4.7).
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTracking {
    pub rise_time: Option<S<Positive>>,
    pub damping_ratio: Option<S<NonNegative>>,
    pub position_stiffness: Option<S<RawMatrix3>>,
    pub velocity_damping: Option<S<RawMatrix3>>,
    pub attitude_stiffness: Option<S<Positive>>,
    pub rate_damping: Option<S<RawMatrix3>>,
    pub gyroscopic: Option<S<RawGyroscopic>>,
}

/// `gyroscopic = "as-printed" | "exact"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawGyroscopic {
    AsPrinted,
    Exact,
}

/// `[formation]`: place-holders, initial conditions and the virtual-structure gains.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFormation {
    pub places: Option<S<Vec<S<Numbers<3>>>>>,
    pub place_attitudes: Option<S<RawOneOrMany<RawAttitude>>>,
    pub initial: Option<S<RawOneOrMany<RawInitialXi>>>,
    pub position_errors: Option<S<Vec<S<OneOrList<Finite>>>>>,
    pub attitude_errors: Option<S<RawOneOrMany<RawAttitude>>>,
    pub gains: Option<S<RawGains>>,
}

/// An attitude: `{ axis = [x, y, z], angle_deg = θ }` or `{ quaternion = [x, y, z, w] }`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAttitude {
    pub axis: Option<RawVector>,
    pub angle_deg: Option<S<Finite>>,
    pub quaternion: Option<RawVector>,
}

/// One instantiation ξ_i(0) at rest: `{ position, attitude, expansion }`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInitialXi {
    pub position: Option<RawVector>,
    pub attitude: Option<S<RawAttitude>>,
    pub expansion: Option<S<OneOrList<Finite>>>,
}

/// `[formation.gains]`: (4.8)–(4.11).
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGains {
    pub rise_time: Option<S<Positive>>,
    pub damping_ratio: Option<S<NonNegative>>,
    pub virtual_mass: Option<S<Positive>>,
    pub virtual_inertia: Option<S<RawMatrix3>>,
    pub goal_stiffness: Option<S<RawMatrix3>>,
    pub goal_attitude_stiffness: Option<S<Positive>>,
    pub goal_damping: Option<S<RawMatrix3>>,
    pub formation_feedback: Option<S<RawMatrix3>>,
    pub sync_stiffness: Option<S<RawMatrix3>>,
    pub sync_attitude_stiffness: Option<S<NonNegative>>,
    pub sync_damping: Option<S<RawMatrix3>>,
}

/// `[[pattern]]`: ξ^d; parts not given are those of the previous pattern.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPattern {
    pub position: Option<RawVector>,
    pub attitude: Option<S<RawAttitude>>,
    pub expansion: Option<S<OneOrList<Finite>>>,
}

/// `[sequencer]`: the discrete-event supervisor.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSequencer {
    pub check_every: Option<S<Positive>>,
    pub lookahead: Option<S<Positive>>,
    pub hold: Option<S<NonNegative>>,
    pub goal_within: Option<S<NonNegative>>,
    pub sync_within: Option<S<NonNegative>>,
    pub tracking_within: Option<S<NonNegative>>,
}

//! The vehicle sections as written: `[vehicle]` (with `[vehicle.tracking]` and
//! `[[vehicle.override]]`), `[formation]` (with `[formation.gains]`), `[[pattern]]` and
//! `[sequencer]` — Sec. 4.2's spacecraft formations. Serde structs with spans; validated in
//! `crate::resolve::formation`.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};

use super::{RawNumOrList, S};

/// `[vehicle]`: the vehicle model and the physical parameters shared by every agent.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicle {
    pub model: Option<S<RawVehicleModel>>,
    pub mass: Option<S<f64>>,
    pub inertia: Option<S<RawMatrix3>>,
    pub force_limit: Option<S<RawNumOrList>>,
    pub torque_limit: Option<S<RawNumOrList>>,
    pub tracking: Option<S<RawTracking>>,
    #[serde(rename = "override", default)]
    pub overrides: Vec<S<RawVehicleOverride>>,
}

/// `model = "spacecraft"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawVehicleModel {
    Spacecraft,
}

/// `[[vehicle.override]]`: one agent's own values; keys not given are inherited.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicleOverride {
    pub agent: S<i64>,
    pub mass: Option<S<f64>>,
    pub inertia: Option<S<RawMatrix3>>,
    pub force_limit: Option<S<RawNumOrList>>,
    pub torque_limit: Option<S<RawNumOrList>>,
    pub tracking: Option<S<RawTracking>>,
}

/// `[vehicle.tracking]` (or an override's `tracking = { … }`): the gains of (4.6)/(4.7).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTracking {
    pub rise_time: Option<S<f64>>,
    pub damping_ratio: Option<S<f64>>,
    pub position_stiffness: Option<S<RawMatrix3>>,
    pub velocity_damping: Option<S<RawMatrix3>>,
    pub attitude_stiffness: Option<S<f64>>,
    pub rate_damping: Option<S<RawMatrix3>>,
    pub gyroscopic: Option<S<RawGyroscopic>>,
}

/// `gyroscopic = "as-printed" | "exact"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawGyroscopic {
    AsPrinted,
    Exact,
}

/// `[formation]`: place-holders, initial conditions and the virtual-structure gains.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFormation {
    pub places: Option<S<Vec<S<RawNumOrList>>>>,
    pub place_attitudes: Option<S<RawOneOrMany<RawAttitude>>>,
    pub initial: Option<S<RawOneOrMany<RawInitialXi>>>,
    pub position_errors: Option<S<Vec<S<RawNumOrList>>>>,
    pub attitude_errors: Option<S<RawOneOrMany<RawAttitude>>>,
    pub gains: Option<S<RawGains>>,
}

/// An attitude: `{ axis = [x, y, z], angle_deg = θ }` or `{ quaternion = [x, y, z, w] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAttitude {
    pub axis: Option<S<Vec<S<f64>>>>,
    pub angle_deg: Option<S<f64>>,
    pub quaternion: Option<S<Vec<S<f64>>>>,
}

/// One instantiation ξ_i(0) at rest: `{ position, attitude, expansion }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInitialXi {
    pub position: Option<S<Vec<S<f64>>>>,
    pub attitude: Option<S<RawAttitude>>,
    pub expansion: Option<S<RawNumOrList>>,
}

/// `[formation.gains]`: (4.8)–(4.11).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGains {
    pub rise_time: Option<S<f64>>,
    pub damping_ratio: Option<S<f64>>,
    pub virtual_mass: Option<S<f64>>,
    pub virtual_inertia: Option<S<RawMatrix3>>,
    pub goal_stiffness: Option<S<RawMatrix3>>,
    pub goal_attitude_stiffness: Option<S<f64>>,
    pub goal_damping: Option<S<RawMatrix3>>,
    pub formation_feedback: Option<S<RawMatrix3>>,
    pub sync_stiffness: Option<S<RawMatrix3>>,
    pub sync_attitude_stiffness: Option<S<f64>>,
    pub sync_damping: Option<S<RawMatrix3>>,
}

/// `[[pattern]]`: ξ^d; parts not given are those of the previous pattern.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPattern {
    pub position: Option<S<Vec<S<f64>>>>,
    pub attitude: Option<S<RawAttitude>>,
    pub expansion: Option<S<RawNumOrList>>,
}

/// `[sequencer]`: the discrete-event supervisor.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSequencer {
    pub check_every: Option<S<f64>>,
    pub lookahead: Option<S<f64>>,
    pub hold: Option<S<f64>>,
    pub goal_within: Option<S<f64>>,
    pub sync_within: Option<S<f64>>,
    pub tracking_within: Option<S<f64>>,
}

/// A 3×3 gain or inertia: a number `x` (x·I), three numbers (a diagonal) or three rows.
#[derive(Debug)]
pub(crate) enum RawMatrix3 {
    /// One number.
    Scalar(f64),
    /// A list: numbers (diagonal) or rows; shapes are checked when resolving.
    List(Vec<S<RawNumOrList>>),
}

impl<'de> Deserialize<'de> for RawMatrix3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawMatrix3;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(
                    "a number, a list of three numbers (a diagonal) or three rows of three numbers",
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawMatrix3, E> {
                Ok(RawMatrix3::Scalar(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawMatrix3, E> {
                Ok(RawMatrix3::Scalar(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawMatrix3, E> {
                Ok(RawMatrix3::Scalar(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<RawMatrix3, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(s)).map(RawMatrix3::List)
            }
        }
        d.deserialize_any(V)
    }
}

/// One inline table for every agent, or a list with one per agent.
#[derive(Debug)]
pub(crate) enum RawOneOrMany<T> {
    /// One value for all.
    One(T),
    /// One per agent.
    Many(Vec<S<T>>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for RawOneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = RawOneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an inline table { … } for every agent, or a list [{ … }, …] with one per agent")
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<RawOneOrMany<T>, A::Error> {
                T::deserialize(MapAccessDeserializer::new(m)).map(RawOneOrMany::One)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<RawOneOrMany<T>, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(s)).map(RawOneOrMany::Many)
            }
        }
        d.deserialize_any(V(PhantomData))
    }
}

//! `[uavs]` as written: a fixed-wing UAV of Sec. 5.2 on every information-only agent, flown in
//! trail on the agents' consensus clock ξᵢ.
//!
//! The limits, controller, autopilot and reference tables are those of `[study.uav]`
//! ([`RawUavLimits`], [`RawUavGains`], [`RawAutopilot`], [`RawReference`]); [`crate::resolve`]
//! checks them the same way.

use serde::{Deserialize, Serialize};

use super::{
    NonNegative, Positive, RawAutopilot, RawReference, RawUavGains, RawUavLimits, RawUavPlant,
    Rows, S,
};

/// `[uavs]`: the UAV layers of an information-only scenario (`[consensus]` with p = 1).
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavs {
    pub plant: Option<S<RawUavPlant>>,
    pub spacing: Option<S<NonNegative>>,
    pub initial_errors: Option<Rows<3>>,
    pub initial_speed: Option<S<Positive>>,
    pub limits: Option<S<RawUavLimits>>,
    pub controller: Option<S<RawUavGains>>,
    pub autopilot: Option<S<RawAutopilot>>,
    pub reference: Option<S<RawReference>>,
}

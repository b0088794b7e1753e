//! The UAV of Sec. 5.2 as a scenario writes it, in `[study.uav]` and in `[uavs]` alike: its
//! limits 𝒰₁ (5.4) and the margins of (5.5) (`limits`), the CLF constants and gains of the
//! saturation controller (`controller`), the autopilot constants of (5.1) (`autopilot`) and
//! which plant it flies (`plant`). Every key defaults to Table 5.1.

use std::ops::Range;

use control::uav::{
    AutopilotConstants, ClfGains, ReferenceMargins, SaturationGains, UavParams, VelocityLimits,
    VelocityPlant,
};
use scenario::{AboveHalf, At, Finite, OpenUnit, Positive, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Table 5.1.
const TABLE: UavParams = UavParams::table_5_1();

/// Which plant a UAV flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum UavPlant {
    /// (5.3): the vehicle flies the command exactly.
    Kinematic,
    /// (5.1) without the altitude channel: first-order heading and speed holds.
    #[default]
    Autopilot,
}

/// `[*.limits]`: 𝒰₁ (5.4) and the margins ε_v, ε_ω of the reference range (5.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct UavLimits {
    /// The stall speed v_min > 0 in m/s (5.4).
    pub v_min: Positive,
    /// The largest speed v_max > v_min in m/s (5.4).
    pub v_max: At<Finite>,
    /// The largest heading rate in rad/s (5.4).
    pub omega_max: Positive,
    /// The speed margin ε_v of (5.5) in m/s.
    pub eps_v: Positive,
    /// The heading-rate margin ε_ω of (5.5) in rad/s.
    pub eps_omega: Positive,
}

impl Default for UavLimits {
    fn default() -> Self {
        Self {
            v_min: Positive::known(TABLE.limits.v_min),
            v_max: At::unwritten(Finite::known(TABLE.limits.v_max)),
            omega_max: Positive::known(TABLE.limits.omega_max),
            eps_v: Positive::known(TABLE.margins.eps_v_low),
            eps_omega: Positive::known(TABLE.margins.eps_omega_low),
        }
    }
}

/// `[*.controller]`: the CLF constants of Theorem 5.2.2 and the gains of Lemma 5.2.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct UavGains {
    /// m > 0 of x̄₀ = m x₀ + x₁/π₁ (5.11).
    pub m: Positive,
    /// k₁ > 1/2 of the CLF of Theorem 5.2.2.
    pub k1: AboveHalf,
    /// γ₀ > 0 of W (5.14).
    pub gamma0: Positive,
    /// γ₁ ∈ (0, 1) of W (5.14).
    pub gamma1: OpenUnit,
    /// γ₂ ∈ (0, 1) of W (5.14).
    pub gamma2: OpenUnit,
    /// The heading-channel gain η_ω (Table 5.1's η₀) of (5.34).
    pub eta_omega: Positive,
    /// The speed-channel gain η_v (Table 5.1's η₁) of (5.35).
    pub eta_v: Positive,
}

impl Default for UavGains {
    fn default() -> Self {
        Self {
            m: Positive::known(TABLE.clf.m),
            k1: AboveHalf::known(TABLE.clf.k1),
            gamma0: Positive::known(TABLE.clf.gamma0),
            gamma1: OpenUnit::known(TABLE.clf.gamma1),
            gamma2: OpenUnit::known(TABLE.clf.gamma2),
            eta_omega: Positive::known(TABLE.gains.eta_omega),
            eta_v: Positive::known(TABLE.gains.eta_v),
        }
    }
}

/// `[*.autopilot]`: the first-order holds of (5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Autopilot {
    /// The heading-hold constant α_ψ of (5.1) in 1/s.
    pub alpha_psi: Positive,
    /// The speed-hold constant α_v of (5.1) in 1/s.
    pub alpha_v: Positive,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            alpha_psi: Positive::known(TABLE.autopilot.alpha_psi),
            alpha_v: Positive::known(TABLE.autopilot.alpha_v),
        }
    }
}

/// A UAV's tables as a section holds them: limits, controller, autopilot.
#[derive(Debug, Clone, Copy)]
pub struct UavTables<'a> {
    /// `limits`, with where it is written.
    pub limits: &'a At<UavLimits>,
    /// `controller`.
    pub controller: &'a UavGains,
    /// `autopilot`.
    pub autopilot: &'a Autopilot,
}

impl UavTables<'_> {
    /// The parameters the tables give (Table 5.1 where a key is left out).
    pub fn params(&self) -> UavParams {
        let l = &**self.limits;
        let g = self.controller;
        UavParams {
            limits: VelocityLimits {
                v_min: l.v_min.get(),
                v_max: l.v_max.get(),
                omega_max: l.omega_max.get(),
            },
            margins: ReferenceMargins::symmetric(l.eps_v.get(), l.eps_omega.get()),
            clf: ClfGains {
                m: g.m.get(),
                k1: g.k1.get(),
                gamma0: g.gamma0.get(),
                gamma1: g.gamma1.get(),
                gamma2: g.gamma2.get(),
            },
            gains: SaturationGains {
                eta_omega: g.eta_omega.get(),
                eta_v: g.eta_v.get(),
            },
            autopilot: AutopilotConstants {
                alpha_psi: self.autopilot.alpha_psi.get(),
                alpha_v: self.autopilot.alpha_v.get(),
            },
        }
    }

    /// The checks across the limits' keys: v_max > v_min, and a reference range (5.5) that
    /// is not empty.
    pub fn check(&self, src: &Source) -> Result<UavParams, ScenarioError> {
        let l = &**self.limits;
        let span: Range<usize> = self.limits.span();
        let v_min = l.v_min.get();
        // A v_max left out is Table 5.1's; the range check below covers it.
        if l.v_max.span() != (0..0) {
            check::above(src, &l.v_max, "v_min", v_min)?;
        }
        let v_max = l.v_max.get();
        let (eps_v, eps_omega, omega_max) = (l.eps_v.get(), l.eps_omega.get(), l.omega_max.get());
        if v_min + eps_v > v_max - eps_v {
            return Err(src.error(
                span,
                format!(
                    "the reference range (5.5) is empty: v_min + ε_v = {} > v_max − ε_v = {}; make ε_v < (v_max − v_min)/2 = {}",
                    v_min + eps_v,
                    v_max - eps_v,
                    (v_max - v_min) / 2.0
                ),
            ));
        }
        if eps_omega >= omega_max {
            return Err(src.error(
                span,
                format!("the reference range (5.5) is empty: ε_ω = {eps_omega} ≥ ω_max = {omega_max}; make ε_ω < ω_max"),
            ));
        }
        Ok(self.params())
    }
}

impl UavPlant {
    /// The plant model: (5.3), or the autopilots (5.1) of `params` from airspeed
    /// `initial_speed`.
    pub fn model(self, params: &UavParams, initial_speed: f64) -> VelocityPlant {
        match self {
            UavPlant::Kinematic => VelocityPlant::Kinematic,
            UavPlant::Autopilot => VelocityPlant::Autopilot {
                constants: params.autopilot,
                initial_v: initial_speed,
            },
        }
    }
}

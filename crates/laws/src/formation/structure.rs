//! `[formation]` and `[formation.gains]`: the virtual structure — each spacecraft's place-holder
//! `r_iF^d`, `q_iF^d` (Sec. 4.2.1), the initial conditions (instantiations ξ_i(0) at rest,
//! spacecraft at rest off their desired states by given errors) and the gains of (4.8)–(4.11).

use control::spacecraft::PlaceHolder;
use control::virtual_structure::{CoordinationVector, VirtualStructureGains};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use scenario::{At, Finite, NonNegative, Numbers, OneOrList, Positive, ScenarioError, Source};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pose::{FormationPose, nominal};
use super::values::{
    Attitude, Matrix3Value, attitude, per_agent, positive_definite, vectors_per_agent,
};
use super::vehicle::design;

/// `[formation]`: the virtual structure and where each spacecraft starts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Formation {
    /// A place-holder r_iF^d in metres, formation frame at nominal size: one [x, y, z] per
    /// spacecraft, e.g. places = [[0, 0, 1000], [500, 0, 0], …].
    pub places: At<Vec<At<Numbers<3>>>>,
    /// The attitude q_iF^d of the place-holders relative to the formation frame: one attitude
    /// for every agent or one per agent (absent: the formation frame's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub place_attitudes: Option<At<OneOrList<Attitude>>>,
    /// The instantiations ξ_i(0), at rest: one { position, attitude, expansion } for every
    /// agent or one per agent (absent parts: the origin, the inertial frame's attitude, 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<At<OneOrList<FormationPose>>>,
    /// A position error r_i(0) − r_i^d(0) in metres: one [x, y, z] for every agent or one row
    /// per agent (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_errors: Option<At<Vec<At<OneOrList<Finite>>>>>,
    /// The attitude error of the spacecraft at the start, q_i(0) = q_i^d(0) q_err: one attitude
    /// for every agent or one per agent (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude_errors: Option<At<OneOrList<Attitude>>>,
    /// The gains of (4.8)–(4.11), at least goal_stiffness, goal_attitude_stiffness and
    /// goal_damping, or rise_time = seconds for the rise-time design.
    pub gains: At<Gains>,
}

/// `[formation.gains]`: the gains of (4.8)–(4.11), the same for every instantiation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// A rise time in seconds: K_G = k₂I, k_G = k₂, D_G = k₁I from the second-order design of
    /// Sec. 4.2.3, for the goal gains not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rise_time: Option<Positive>,
    /// A damping ratio ζ of the rise-time design (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<At<NonNegative>>,
    /// The virtual mass m_F.
    #[serde(default = "one")]
    pub virtual_mass: Positive,
    /// The virtual inertia J_F: a number (times I), a diagonal or three rows.
    #[serde(default = "identity")]
    pub virtual_inertia: At<Matrix3Value>,
    /// K_G of (4.9)/(4.11): a number (times I), a diagonal or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_stiffness: Option<At<Matrix3Value>>,
    /// k_G of (4.10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_attitude_stiffness: Option<Positive>,
    /// D_G of Γ_Gi = D_G + K_F e_Ti: a number (times I), a diagonal or three rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_damping: Option<At<Matrix3Value>>,
    /// K_F of Γ_Gi = D_G + K_F e_Ti: the formation feedback (0: none).
    #[serde(default = "zero")]
    pub formation_feedback: At<Matrix3Value>,
    /// K_S of (4.9)/(4.11): a number (times I), a diagonal or three rows.
    #[serde(default = "zero")]
    pub sync_stiffness: At<Matrix3Value>,
    /// k_S of (4.10).
    #[serde(default)]
    pub sync_attitude_stiffness: NonNegative,
    /// D_S of (4.9)–(4.11): a number (times I), a diagonal or three rows.
    #[serde(default = "zero")]
    pub sync_damping: At<Matrix3Value>,
}

fn one() -> Positive {
    Positive::known(1.0)
}

fn times_identity(x: f64) -> At<Matrix3Value> {
    At::unwritten(OneOrList::One(OneOrList::One(Finite::known(x))))
}

fn identity() -> At<Matrix3Value> {
    times_identity(1.0)
}

fn zero() -> At<Matrix3Value> {
    times_identity(0.0)
}

/// What `[formation]` resolves to (before the patterns and the supervisor).
pub(crate) struct Resolved {
    pub section: Formation,
    pub places: Vec<PlaceHolder>,
    pub initial: Vec<CoordinationVector>,
    pub position_errors: Vec<Vector3<f64>>,
    pub attitude_errors: Vec<UnitQuaternion<f64>>,
    pub gains: VirtualStructureGains,
}

/// Resolves `[formation]` for `n` agents.
pub(crate) fn resolve(
    formation: &At<Box<Formation>>,
    n: usize,
    src: &Source,
) -> Result<Resolved, ScenarioError> {
    let f: &Formation = formation;
    if f.places.len() != n {
        return Err(src.error(
            f.places.span(),
            format!(
                "places has {} place-holders but the topology has {n} agents: give one place-holder per agent",
                f.places.len()
            ),
        ));
    }
    let place_attitudes = match &f.place_attitudes {
        Some(v) => per_agent(src, v, n, "place_attitudes", |span, a, key| {
            attitude(src, span, a, key)
        })?,
        None => vec![UnitQuaternion::identity(); n],
    };
    let places = f
        .places
        .iter()
        .zip(place_attitudes)
        .map(|(p, attitude)| PlaceHolder {
            position: Vector3::from(p.get()),
            attitude,
        })
        .collect();
    let at_rest = |p: &FormationPose, key: &str| {
        p.over(&nominal(), src, &format!("{key}."), "r_F(0)")
            .map(|p| CoordinationVector::at_rest(p.position, p.attitude, p.expansion))
    };
    let initial = match &f.initial {
        Some(v) => per_agent(src, v, n, "initial", |_, p, key| at_rest(p, key))?,
        None => vec![at_rest(&FormationPose::default(), "initial")?; n],
    };
    let position_errors = match &f.position_errors {
        Some(v) => vectors_per_agent(
            src,
            v,
            n,
            "position_errors",
            "a position error r_i(0) − r_i^d(0) in metres",
        )?,
        None => vec![Vector3::zeros(); n],
    };
    let attitude_errors = match &f.attitude_errors {
        Some(v) => per_agent(src, v, n, "attitude_errors", |span, a, key| {
            attitude(src, span, a, key)
        })?,
        None => vec![UnitQuaternion::identity(); n],
    };
    let gains = gains(&f.gains, src)?;
    let mut section = f.clone();
    if section.gains.rise_time.is_some() {
        section
            .gains
            .damping_ratio
            .get_or_insert(At::unwritten(NonNegative::known(1.0)));
    }
    Ok(Resolved {
        section,
        places,
        initial,
        position_errors,
        attitude_errors,
        gains,
    })
}

/// `[formation.gains]`: the gains given, and the rise-time design for K_G, k_G, D_G not given.
fn gains(g: &At<Gains>, src: &Source) -> Result<VirtualStructureGains, ScenarioError> {
    let matrix = |v: &At<Matrix3Value>, key: &str, what: &str, strict: bool| {
        positive_definite(src, v, key, what, strict)
    };
    let optional = |v: &Option<At<Matrix3Value>>, key: &str, what: &str| {
        v.as_ref().map(|v| matrix(v, key, what, true)).transpose()
    };
    let designed = design(src, g.rise_time, g.damping_ratio.as_ref())?;
    let missing = |key: &str, what: &str| {
        src.error(
            g.span(),
            format!("missing key `{key}` ({what}) in [formation.gains]: give it, or rise_time = seconds for the design of Sec. 4.2.3"),
        )
    };
    let goal_stiffness = optional(&g.goal_stiffness, "goal_stiffness", "K_G of (4.9)/(4.11)")?
        .or(designed.map(|d| Matrix3::identity() * d.stiffness))
        .ok_or_else(|| missing("goal_stiffness", "K_G"))?;
    let goal_attitude_stiffness = match g.goal_attitude_stiffness {
        Some(k) => k.get(),
        None => designed
            .map(|d| d.stiffness)
            .ok_or_else(|| missing("goal_attitude_stiffness", "k_G"))?,
    };
    let goal_damping = optional(
        &g.goal_damping,
        "goal_damping",
        "D_G of Γ_Gi = D_G + K_F e_Ti",
    )?
    .or(designed.map(|d| Matrix3::identity() * d.damping))
    .ok_or_else(|| missing("goal_damping", "D_G"))?;
    let gains = VirtualStructureGains {
        virtual_mass: g.virtual_mass.get(),
        virtual_inertia: matrix(
            &g.virtual_inertia,
            "virtual_inertia",
            "the virtual inertia J_F",
            true,
        )?,
        goal_stiffness,
        goal_attitude_stiffness,
        goal_damping,
        formation_feedback: matrix(
            &g.formation_feedback,
            "formation_feedback",
            "K_F of Γ_Gi = D_G + K_F e_Ti",
            false,
        )?,
        sync_stiffness: matrix(
            &g.sync_stiffness,
            "sync_stiffness",
            "K_S of (4.9)/(4.11)",
            false,
        )?,
        sync_attitude_stiffness: g.sync_attitude_stiffness.get(),
        sync_damping: matrix(
            &g.sync_damping,
            "sync_damping",
            "D_S of (4.9)–(4.11)",
            false,
        )?,
    };
    gains
        .validate()
        .map_err(|e| src.error(g.span(), format!("[formation.gains]: {e}")))?;
    Ok(gains)
}

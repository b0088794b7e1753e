//! `[formation]` and `[formation.gains]`: the place-holders `r_iF^d`, `q_iF^d` (Sec. 4.2.1), the
//! initial conditions (spacecraft at rest with position and attitude errors, ξ_i(0)) and the
//! virtual-structure gains of (4.8)–(4.11).

use control::spacecraft::PlaceHolder;
use control::virtual_structure::{CoordinationVector, VirtualStructureGains};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::values::{attitude, number_or_vector3, per_agent, vector3, vectors_per_agent};
use super::vehicle::{design, positive_definite};
use crate::error::{ScenarioError, Source};
use crate::raw::{Finite, OneOrList, RawFormation, RawGains, RawInitialXi, RawMatrix3, S};
use crate::value::Given;

/// What `[formation]` resolves to (before the patterns and the supervisor).
pub(crate) struct Structure {
    pub places: Vec<PlaceHolder>,
    pub initial: Vec<CoordinationVector>,
    pub position_errors: Vec<Vector3<f64>>,
    pub attitude_errors: Vec<UnitQuaternion<f64>>,
    pub gains: VirtualStructureGains,
}

/// The number of place-holders, which is the number of agents of a formation scenario.
pub(crate) fn places_count(raw: &S<RawFormation>) -> Option<usize> {
    raw.get_ref().places.as_ref().map(|p| p.get_ref().len())
}

/// Resolves `[formation]` for `n` agents.
pub(crate) fn resolve(
    raw: &S<RawFormation>,
    n: usize,
    src: &Source,
) -> Result<Structure, ScenarioError> {
    let f = raw.get_ref();
    let Some(places_raw) = &f.places else {
        return Err(src.error(
            raw.span(),
            "missing key `places` in [formation]: give each spacecraft's place-holder r_iF^d in metres, formation frame, e.g. places = [[0, 0, 1000], [500, 0, 0], …]",
        ));
    };
    let positions: Vec<Vector3<f64>> = places_raw
        .get_ref()
        .iter()
        .map(|p| Vector3::from(p.get_ref().get()))
        .collect();
    if positions.len() != n {
        return Err(src.error(
            places_raw.span(),
            format!(
                "places has {} place-holders but the topology has {n} agents: give one place-holder per agent",
                positions.len()
            ),
        ));
    }
    let place_attitudes = match &f.place_attitudes {
        Some(v) => per_agent(src, v, n, "place_attitudes", |span, a, key| {
            attitude(src, span, a, key)
        })?,
        None => vec![UnitQuaternion::identity(); n],
    };
    let places = positions
        .into_iter()
        .zip(place_attitudes)
        .map(|(position, attitude)| PlaceHolder { position, attitude })
        .collect();
    let initial = match &f.initial {
        Some(v) => per_agent(src, v, n, "initial", |_, xi, key| initial(src, xi, key))?,
        None => vec![
            CoordinationVector::at_rest(
                Vector3::zeros(),
                UnitQuaternion::identity(),
                Vector3::repeat(1.0)
            );
            n
        ],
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
    let Some(gains_raw) = &f.gains else {
        return Err(src.error(
            raw.span(),
            "missing table [formation.gains]: give the gains of (4.8)–(4.11), at least goal_stiffness, goal_attitude_stiffness and goal_damping (or rise_time = seconds for the design of Sec. 4.2.3)",
        ));
    };
    let gains = gains(gains_raw, src)?;
    Ok(Structure {
        places,
        initial,
        position_errors,
        attitude_errors,
        gains,
    })
}

/// ξ_i(0) at rest from `{ position, attitude, expansion }` (defaults: origin, identity, 1).
fn initial(
    src: &Source,
    xi: &RawInitialXi,
    key: &str,
) -> Result<CoordinationVector, ScenarioError> {
    let position = match &xi.position {
        Some(p) => vector3(src, p, &format!("{key}.position"), "r_F(0) in metres")?,
        None => Vector3::zeros(),
    };
    let q = match &xi.attitude {
        Some(a) => attitude(src, a.span(), a.get_ref(), &format!("{key}.attitude"))?,
        None => UnitQuaternion::identity(),
    };
    let expansion = match &xi.expansion {
        Some(e) => expansion(src, e, &format!("{key}.expansion"))?,
        None => Vector3::repeat(1.0),
    };
    Ok(CoordinationVector::at_rest(position, q, expansion))
}

/// An expansion λ_F: a number for all axes or `[λx, λy, λz]`, each > 0.
pub(crate) fn expansion(
    src: &Source,
    v: &S<OneOrList<Finite>>,
    key: &str,
) -> Result<Vector3<f64>, ScenarioError> {
    let what = "the expansion factors λ_F (1 = nominal size)";
    let l = number_or_vector3(src, v, key, what)?;
    if let Some(bad) = l.iter().find(|x| **x <= 0.0) {
        return Err(src.error(
            v.span(),
            format!("{key} has {bad} ≤ 0: expected {what}, each > 0"),
        ));
    }
    Ok(l)
}

/// `[formation.gains]`: explicit gains, or the rise-time design for K_G, k_G, D_G.
fn gains(raw: &S<RawGains>, src: &Source) -> Result<VirtualStructureGains, ScenarioError> {
    let g = raw.get_ref();
    let matrix = |v: &Option<S<RawMatrix3>>, key: &str, what: &str, strict: bool| {
        v.as_ref()
            .map(|v| positive_definite(src, v, key, what, strict))
            .transpose()
    };
    let designed = design(src, g.rise_time.as_ref(), g.damping_ratio.as_ref())?;
    let missing = |key: &str, what: &str| {
        src.error(
            raw.span(),
            format!("missing key `{key}` ({what}) in [formation.gains]: give it, or rise_time = seconds for the design of Sec. 4.2.3"),
        )
    };
    let goal_stiffness = matrix(
        &g.goal_stiffness,
        "goal_stiffness",
        "K_G of (4.9)/(4.11)",
        true,
    )?
    .or(designed.map(|d| Matrix3::identity() * d.stiffness))
    .ok_or_else(|| missing("goal_stiffness", "K_G"))?;
    let goal_attitude_stiffness = match g.goal_attitude_stiffness.value() {
        Some(k) => k,
        None => designed
            .map(|d| d.stiffness)
            .ok_or_else(|| missing("goal_attitude_stiffness", "k_G"))?,
    };
    let goal_damping = matrix(
        &g.goal_damping,
        "goal_damping",
        "D_G of Γ_Gi = D_G + K_F e_Ti",
        true,
    )?
    .or(designed.map(|d| Matrix3::identity() * d.damping))
    .ok_or_else(|| missing("goal_damping", "D_G"))?;
    let virtual_mass = g.virtual_mass.value_or(1.0);
    let zero = Matrix3::zeros();
    let gains = VirtualStructureGains {
        virtual_mass,
        virtual_inertia: matrix(
            &g.virtual_inertia,
            "virtual_inertia",
            "the virtual inertia J_F",
            true,
        )?
        .unwrap_or_else(Matrix3::identity),
        goal_stiffness,
        goal_attitude_stiffness,
        goal_damping,
        formation_feedback: matrix(
            &g.formation_feedback,
            "formation_feedback",
            "K_F of Γ_Gi = D_G + K_F e_Ti",
            false,
        )?
        .unwrap_or(zero),
        sync_stiffness: matrix(
            &g.sync_stiffness,
            "sync_stiffness",
            "K_S of (4.9)/(4.11)",
            false,
        )?
        .unwrap_or(zero),
        sync_attitude_stiffness: g.sync_attitude_stiffness.value_or(0.0),
        sync_damping: matrix(
            &g.sync_damping,
            "sync_damping",
            "D_S of (4.9)–(4.11)",
            false,
        )?
        .unwrap_or(zero),
    };
    gains
        .validate()
        .map_err(|e| src.error(raw.span(), format!("[formation.gains]: {e}")))?;
    Ok(gains)
}

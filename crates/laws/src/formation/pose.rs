//! `{ position, attitude, expansion }`: the rigid part of a coordination vector — where the
//! virtual structure is, how it is turned and how large it is (r_F, q_F, λ_F of Sec. 4.2.2).
//! An instantiation's initial ξ_i(0) and each pattern ξ^d are written this way.

use control::virtual_structure::FormationPattern;
use nalgebra::{UnitQuaternion, Vector3};
use scenario::{At, Finite, OneOrList, ScenarioError, Source};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::values::{Attitude, attitude, number_or_vector3, vector3};

/// The rigid part of a coordination vector; a part not given is taken from elsewhere (the
/// table that holds it says from where).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FormationPose {
    /// The position r_F of the virtual centre in metres, inertial: [x, y, z].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<At<Vec<At<Finite>>>>,
    /// The attitude q_F of the formation frame: { axis = [x, y, z], angle_deg = θ } or
    /// { quaternion = [x, y, z, w] }.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<At<Attitude>>,
    /// The expansion factors λ_F (1 = nominal size): one number for every axis or [λx, λy, λz],
    /// each > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expansion: Option<At<OneOrList<Finite>>>,
}

impl FormationPose {
    /// The pose, its missing parts taken from `otherwise`; messages name its keys after
    /// `prefix` (`pattern 2 `, `initial[3].`) and say what its position is (`r_F^d`, `r_F(0)`).
    pub(crate) fn over(
        &self,
        otherwise: &FormationPattern,
        src: &Source,
        prefix: &str,
        position_is: &str,
    ) -> Result<FormationPattern, ScenarioError> {
        let position = match &self.position {
            Some(v) => vector3(
                src,
                v,
                &format!("{prefix}position"),
                &format!("{position_is} in metres"),
            )?,
            None => otherwise.position,
        };
        let q = match &self.attitude {
            Some(a) => attitude(src, a.span(), a, &format!("{prefix}attitude"))?,
            None => otherwise.attitude,
        };
        let lambda = match &self.expansion {
            Some(e) => expansion(src, e, &format!("{prefix}expansion"))?,
            None => otherwise.expansion,
        };
        Ok(FormationPattern::new(position, q, lambda))
    }
}

/// The pose of a formation at the origin, turned as the inertial frame, at nominal size.
pub(crate) fn nominal() -> FormationPattern {
    FormationPattern::new(
        Vector3::zeros(),
        UnitQuaternion::identity(),
        Vector3::repeat(1.0),
    )
}

/// An expansion λ_F: a number for all axes or `[λx, λy, λz]`, each > 0.
fn expansion(
    src: &Source,
    v: &At<OneOrList<Finite>>,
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

//! Value shapes of the vehicle sections: 3-vectors, 3×3 gains, attitudes (degrees at the edge,
//! quaternions inside), and "one for every agent or one per agent" lists.

use std::ops::Range;

use control::attitude;
use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};

use crate::error::{ScenarioError, Source};
use crate::raw::{Finite, OneOrList, RawAttitude, RawMatrix3, RawVector, S};

/// `[x, y, z]`: exactly three numbers.
pub(crate) fn vector3(
    src: &Source,
    v: &RawVector,
    key: &str,
    what: &str,
) -> Result<Vector3<f64>, ScenarioError> {
    let list = v.get_ref();
    if list.len() != 3 {
        return Err(src.error(
            v.span(),
            format!(
                "{key} has {} entries: expected {what} as three numbers [x, y, z]",
                list.len()
            ),
        ));
    }
    Ok(Vector3::from_iterator(
        list.iter().map(|x| x.get_ref().get()),
    ))
}

/// A number for all three axes, or `[x, y, z]`.
pub(crate) fn number_or_vector3(
    src: &Source,
    v: &S<OneOrList<Finite>>,
    key: &str,
    what: &str,
) -> Result<Vector3<f64>, ScenarioError> {
    match v.get_ref() {
        OneOrList::One(x) => Ok(Vector3::repeat(x.get())),
        OneOrList::List(list) => vector3(src, &S::new(v.span(), list.clone()), key, what),
    }
}

/// A 3×3 matrix: `x` (x·I), `[a, b, c]` (diagonal) or three rows of three numbers.
pub(crate) fn matrix3(
    src: &Source,
    v: &S<RawMatrix3>,
    key: &str,
    what: &str,
) -> Result<Matrix3<f64>, ScenarioError> {
    let shape = || {
        src.error(
            v.span(),
            format!("{key}: expected {what} as a number (times the identity), three numbers (a diagonal) or three rows of three numbers"),
        )
    };
    match v.get_ref() {
        OneOrList::One(OneOrList::One(x)) => Ok(Matrix3::identity() * x.get()),
        OneOrList::One(OneOrList::List(_)) => Err(shape()),
        OneOrList::List(items) => {
            if items.len() != 3 {
                return Err(shape());
            }
            let mut m = Matrix3::zeros();
            let diagonal = items
                .iter()
                .all(|e| matches!(e.get_ref(), OneOrList::One(_)));
            for (r, item) in items.iter().enumerate() {
                match (item.get_ref(), diagonal) {
                    (OneOrList::One(x), true) => m[(r, r)] = x.get(),
                    (OneOrList::List(row), false) if row.len() == 3 => {
                        for (c, x) in row.iter().enumerate() {
                            m[(r, c)] = x.get_ref().get();
                        }
                    }
                    _ => return Err(shape()),
                }
            }
            Ok(m)
        }
    }
}

/// `{ axis = [x, y, z], angle_deg = θ }` or `{ quaternion = [x, y, z, w] }` (scalar last), as a
/// canonical unit quaternion (`q̄ ≥ 0`). Degrees are converted to radians here.
pub(crate) fn attitude(
    src: &Source,
    span: Range<usize>,
    a: &RawAttitude,
    key: &str,
) -> Result<UnitQuaternion<f64>, ScenarioError> {
    match (&a.axis, &a.angle_deg, &a.quaternion) {
        (Some(axis), Some(angle), None) => {
            let axis_key = format!("{key}.axis");
            let axis = vector3(src, axis, &axis_key, "a rotation axis")?;
            let Some(unit) = Unit::try_new(axis, 1e-12) else {
                return Err(src.error(
                    a.axis.as_ref().map_or(span.clone(), |s| s.span()),
                    format!("{axis_key} = [0, 0, 0] has no direction: give a non-zero rotation axis, e.g. [0, 0, 1]"),
                ));
            };
            let angle_deg = angle.get_ref().get();
            Ok(attitude::canonical(&UnitQuaternion::from_axis_angle(
                &unit,
                angle_deg.to_radians(),
            )))
        }
        (None, None, Some(q)) => {
            let list = q.get_ref();
            if list.len() != 4 {
                return Err(src.error(
                    q.span(),
                    format!("{key}.quaternion has {} entries: expected [x, y, z, w] (scalar last)", list.len()),
                ));
            }
            let mut c = [0.0; 4];
            for (k, x) in list.iter().enumerate() {
                c[k] = x.get_ref().get();
            }
            attitude::from_scalar_last(c).map_err(|e| src.error(q.span(), format!("{key}.quaternion: {e}")))
        }
        _ => Err(src.error(
            span,
            format!("{key}: expected {{ axis = [x, y, z], angle_deg = θ }} or {{ quaternion = [x, y, z, w] }} (scalar last)"),
        )),
    }
}

/// One value for every agent, or a list with one per agent; each entry resolved by
/// `one(span, value, key)`.
pub(crate) fn per_agent<T, U: Clone>(
    src: &Source,
    v: &S<OneOrList<T>>,
    n: usize,
    key: &str,
    mut one: impl FnMut(Range<usize>, &T, &str) -> Result<U, ScenarioError>,
) -> Result<Vec<U>, ScenarioError> {
    match v.get_ref() {
        OneOrList::One(t) => Ok(vec![one(v.span(), t, key)?; n]),
        OneOrList::List(list) => {
            count(src, v.span(), list.len(), n, key)?;
            list.iter()
                .enumerate()
                .map(|(i, item)| one(item.span(), item.get_ref(), &format!("{key}[{}]", i + 1)))
                .collect()
        }
    }
}

/// Points (or other 3-vectors) written as a list: either one `[x, y, z]` for every agent or a
/// list of N rows `[[x, y, z], …]`.
pub(crate) fn vectors_per_agent(
    src: &Source,
    v: &S<Vec<S<OneOrList<Finite>>>>,
    n: usize,
    key: &str,
    what: &str,
) -> Result<Vec<Vector3<f64>>, ScenarioError> {
    let list = v.get_ref();
    let numbers: Option<Vec<S<Finite>>> = list
        .iter()
        .map(|e| match e.get_ref() {
            OneOrList::One(x) => Some(S::new(e.span(), *x)),
            OneOrList::List(_) => None,
        })
        .collect();
    match numbers {
        Some(numbers) if !numbers.is_empty() => {
            let one = vector3(src, &S::new(v.span(), numbers), key, what)?;
            Ok(vec![one; n])
        }
        _ => rows(src, v, n, key, what),
    }
}

/// A list of `n` rows `[[x, y, z], …]`.
fn rows(
    src: &Source,
    v: &S<Vec<S<OneOrList<Finite>>>>,
    n: usize,
    key: &str,
    what: &str,
) -> Result<Vec<Vector3<f64>>, ScenarioError> {
    let list = v.get_ref();
    count(src, v.span(), list.len(), n, key)?;
    list.iter()
        .enumerate()
        .map(|(i, e)| {
            let k = format!("{key}[{}]", i + 1);
            match e.get_ref() {
                OneOrList::List(row) => vector3(src, &S::new(e.span(), row.clone()), &k, what),
                OneOrList::One(_) => Err(src.error(
                    e.span(),
                    format!("{k} is a number: expected {what} as a row [x, y, z] (write one row per agent)"),
                )),
            }
        })
        .collect()
}

/// A per-agent list must have one entry per agent.
pub(crate) fn count(
    src: &Source,
    span: Range<usize>,
    found: usize,
    n: usize,
    key: &str,
) -> Result<(), ScenarioError> {
    if found == n {
        Ok(())
    } else {
        Err(src.error(
            span,
            format!("{key} has {found} entries but there are {n} agents: give one value for all agents or one per agent"),
        ))
    }
}

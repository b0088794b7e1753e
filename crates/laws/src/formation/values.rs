//! The value shapes of the formation tables: 3-vectors, 3×3 gains, attitudes (degrees in the
//! file, quaternions inside) and "one for every agent, or one per agent" lists, each read into
//! the `control` crate's types with a message that names the key it came from.

use std::ops::Range;

use control::attitude;
use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};
use scenario::{At, Finite, OneOrList, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A 3×3 gain or inertia as written: a number `x` (x·I), three numbers (a diagonal) or three
/// rows of three numbers.
pub type Matrix3Value = OneOrList<OneOrList<Finite>>;

/// An attitude: `{ axis = [x, y, z], angle_deg = θ }` or `{ quaternion = [x, y, z, w] }`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Attitude {
    /// A rotation axis [x, y, z], any non-zero length, with `angle_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<At<Vec<At<Finite>>>>,
    /// The rotation angle about `axis`, in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<Finite>,
    /// A unit quaternion [x, y, z, w], scalar last (instead of `axis` and `angle_deg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<At<Vec<At<Finite>>>>,
}

/// `[x, y, z]`: exactly three numbers; `key` and `what` name it in the message.
pub(crate) fn vector3(
    src: &Source,
    v: &At<Vec<At<Finite>>>,
    key: &str,
    what: &str,
) -> Result<Vector3<f64>, ScenarioError> {
    if v.len() != 3 {
        return Err(src.error(
            v.span(),
            format!(
                "{key} has {} entries: expected {what} as three numbers [x, y, z]",
                v.len()
            ),
        ));
    }
    Ok(Vector3::from_iterator(v.iter().map(|x| x.get())))
}

/// A number for all three axes, or `[x, y, z]`.
pub(crate) fn number_or_vector3(
    src: &Source,
    v: &At<OneOrList<Finite>>,
    key: &str,
    what: &str,
) -> Result<Vector3<f64>, ScenarioError> {
    match &**v {
        OneOrList::One(x) => Ok(Vector3::repeat(x.get())),
        OneOrList::List(list) => vector3(src, &At::new(v.span(), list.clone()), key, what),
    }
}

/// A 3×3 matrix: `x` (x·I), `[a, b, c]` (diagonal) or three rows of three numbers; `None`
/// for any other shape.
fn matrix_of(v: &Matrix3Value) -> Option<Matrix3<f64>> {
    match v {
        OneOrList::One(OneOrList::One(x)) => Some(Matrix3::identity() * x.get()),
        OneOrList::One(OneOrList::List(_)) => None,
        OneOrList::List(items) => {
            if items.len() != 3 {
                return None;
            }
            let mut m = Matrix3::zeros();
            let diagonal = items.iter().all(|e| matches!(**e, OneOrList::One(_)));
            for (r, item) in items.iter().enumerate() {
                match (&**item, diagonal) {
                    (OneOrList::One(x), true) => m[(r, r)] = x.get(),
                    (OneOrList::List(row), false) if row.len() == 3 => {
                        for (c, x) in row.iter().enumerate() {
                            m[(r, c)] = x.get();
                        }
                    }
                    _ => return None,
                }
            }
            Some(m)
        }
    }
}

/// `m` as the file writes it: a number when it is a multiple of I, a diagonal, or rows.
pub(crate) fn written_matrix(m: &Matrix3<f64>) -> Matrix3Value {
    let diagonal = (0..3).all(|r| (0..3).all(|c| r == c || m[(r, c)] == 0.0));
    let number = |x: f64| At::unwritten(Finite::known(x));
    if diagonal && m[(0, 0)] == m[(1, 1)] && m[(1, 1)] == m[(2, 2)] {
        OneOrList::One(OneOrList::One(Finite::known(m[(0, 0)])))
    } else if diagonal {
        OneOrList::List(
            (0..3)
                .map(|k| At::unwritten(OneOrList::One(Finite::known(m[(k, k)]))))
                .collect(),
        )
    } else {
        let row = |r: usize| OneOrList::List((0..3).map(|c| number(m[(r, c)])).collect());
        OneOrList::List((0..3).map(|r| At::unwritten(row(r))).collect())
    }
}

/// A symmetric matrix, positive definite (`strict`) or semi-definite.
pub(crate) fn positive_definite(
    src: &Source,
    v: &At<Matrix3Value>,
    key: &str,
    what: &str,
    strict: bool,
) -> Result<Matrix3<f64>, ScenarioError> {
    let m = matrix_of(v).ok_or_else(|| {
        src.error(
            v.span(),
            format!("{key}: expected {what} as a number (times the identity), three numbers (a diagonal) or three rows of three numbers"),
        )
    })?;
    let scale = m.norm().max(1.0);
    if (m - m.transpose()).norm() > 1e-12 * scale {
        return Err(src.error(
            v.span(),
            format!("{key} is not symmetric: expected {what}, a symmetric matrix"),
        ));
    }
    let min = m.symmetric_eigenvalues().min();
    let (ok, kind) = if strict {
        (min > 0.0, "positive definite (every eigenvalue > 0)")
    } else {
        (
            min >= -1e-12 * scale,
            "positive semi-definite (every eigenvalue ≥ 0)",
        )
    };
    if ok {
        Ok(m)
    } else {
        Err(src.error(
            v.span(),
            format!(
                "{key} has the eigenvalue {}: expected {what}, {kind}",
                check::tidy(min)
            ),
        ))
    }
}

/// The attitude at `span` as a canonical unit quaternion (`q̄ ≥ 0`); degrees become radians
/// here.
pub(crate) fn attitude(
    src: &Source,
    span: Range<usize>,
    a: &Attitude,
    key: &str,
) -> Result<UnitQuaternion<f64>, ScenarioError> {
    match (&a.axis, &a.angle_deg, &a.quaternion) {
        (Some(axis), Some(angle), None) => {
            let axis_key = format!("{key}.axis");
            let v = vector3(src, axis, &axis_key, "a rotation axis")?;
            let Some(unit) = Unit::try_new(v, 1e-12) else {
                return Err(src.error(
                    axis.span(),
                    format!("{axis_key} = [0, 0, 0] has no direction: give a non-zero rotation axis, e.g. [0, 0, 1]"),
                ));
            };
            Ok(attitude::canonical(&UnitQuaternion::from_axis_angle(
                &unit,
                angle.get().to_radians(),
            )))
        }
        (None, None, Some(q)) => {
            if q.len() != 4 {
                return Err(src.error(
                    q.span(),
                    format!(
                        "{key}.quaternion has {} entries: expected [x, y, z, w] (scalar last)",
                        q.len()
                    ),
                ));
            }
            let c = [q[0].get(), q[1].get(), q[2].get(), q[3].get()];
            attitude::from_scalar_last(c)
                .map_err(|e| src.error(q.span(), format!("{key}.quaternion: {e}")))
        }
        _ => Err(src.error(
            span,
            format!("{key}: expected {{ axis = [x, y, z], angle_deg = θ }} or {{ quaternion = [x, y, z, w] }} (scalar last)"),
        )),
    }
}

/// One value for every agent, or a list with one per agent; each entry read by
/// `one(span, value, key)`.
pub(crate) fn per_agent<T, U: Clone>(
    src: &Source,
    v: &At<OneOrList<T>>,
    n: usize,
    key: &str,
    mut one: impl FnMut(Range<usize>, &T, &str) -> Result<U, ScenarioError>,
) -> Result<Vec<U>, ScenarioError> {
    match &**v {
        OneOrList::One(t) => Ok(vec![one(v.span(), t, key)?; n]),
        OneOrList::List(list) => {
            count(src, v.span(), list.len(), n, key)?;
            list.iter()
                .enumerate()
                .map(|(i, item)| one(item.span(), item, &format!("{key}[{}]", i + 1)))
                .collect()
        }
    }
}

/// 3-vectors written as one `[x, y, z]` for every agent, or as N rows `[[x, y, z], …]`.
pub(crate) fn vectors_per_agent(
    src: &Source,
    v: &At<Vec<At<OneOrList<Finite>>>>,
    n: usize,
    key: &str,
    what: &str,
) -> Result<Vec<Vector3<f64>>, ScenarioError> {
    let numbers: Option<Vec<At<Finite>>> = v
        .iter()
        .map(|e| match &**e {
            OneOrList::One(x) => Some(At::new(e.span(), *x)),
            OneOrList::List(_) => None,
        })
        .collect();
    if let Some(numbers) = numbers.filter(|n| !n.is_empty()) {
        let one = vector3(src, &At::new(v.span(), numbers), key, what)?;
        return Ok(vec![one; n]);
    }
    count(src, v.span(), v.len(), n, key)?;
    v.iter()
        .enumerate()
        .map(|(i, e)| {
            let k = format!("{key}[{}]", i + 1);
            match &**e {
                OneOrList::List(row) => vector3(src, &At::new(e.span(), row.clone()), &k, what),
                OneOrList::One(_) => Err(src.error(
                    e.span(),
                    format!("{k} is a number: expected {what} as a row [x, y, z] (write one row per agent)"),
                )),
            }
        })
        .collect()
}

/// A per-agent list has one entry per agent.
fn count(
    src: &Source,
    span: Range<usize>,
    found: usize,
    n: usize,
    key: &str,
) -> Result<(), ScenarioError> {
    if found == n {
        return Ok(());
    }
    Err(src.error(
        span,
        format!("{key} has {found} entries but there are {n} agents: give one value for all agents or one per agent"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_matrix_is_written_back_in_its_shortest_form() {
        let shapes = [
            Matrix3::identity() * 0.5,
            Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
            Matrix3::new(300.0, 1.0, 0.0, 1.0, 300.0, 0.0, 0.0, 0.0, 400.0),
        ];
        for m in shapes {
            assert_eq!(matrix_of(&written_matrix(&m)), Some(m));
        }
        assert!(matches!(
            written_matrix(&(Matrix3::identity() * 0.5)),
            OneOrList::One(OneOrList::One(_))
        ));
        assert!(matches!(
            written_matrix(&shapes[1]),
            OneOrList::List(d) if d.iter().all(|e| matches!(**e, OneOrList::One(_)))
        ));
    }

    #[test]
    fn shapes_other_than_number_diagonal_or_rows_are_refused() {
        let number = |x: f64| At::unwritten(Finite::known(x));
        let row =
            |xs: &[f64]| At::unwritten(OneOrList::List(xs.iter().map(|&x| number(x)).collect()));
        let two_rows = OneOrList::List(vec![row(&[1.0, 0.0, 0.0]), row(&[0.0, 1.0, 0.0])]);
        assert_eq!(matrix_of(&two_rows), None);
        let mixed = OneOrList::List(vec![
            row(&[1.0, 0.0, 0.0]),
            At::unwritten(OneOrList::One(Finite::known(1.0))),
            row(&[0.0, 0.0, 1.0]),
        ]);
        assert_eq!(matrix_of(&mixed), None);
        assert_eq!(
            matrix_of(&OneOrList::One(OneOrList::List(vec![number(1.0)]))),
            None
        );
    }
}

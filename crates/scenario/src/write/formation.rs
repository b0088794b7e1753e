//! The vehicle sections in the file's structs, every default filled in: `[vehicle]` (values
//! shared by every spacecraft; per-agent values in `[[vehicle.override]]`), `[vehicle.tracking]`,
//! `[formation]`, `[formation.gains]`, `[[pattern]]`, `[sequencer]`, and the formation keys of
//! `[expect]`. Attitudes are written as quaternions, for a bit-exact round trip.

use control::attitude::to_scalar_last;
use control::spacecraft::{GyroscopicTerm, TrackingGains};
use control::virtual_structure::CoordinationVector;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::{finite_list, given, list, one_or_list, spanned};
use crate::formation_model::{Formation, FormationExpect, VehicleModel};
use crate::raw::{
    Finite, NonNegative, Numbers, OneOrList, Positive, RawAttitude, RawExpect, RawFormation,
    RawGains, RawGyroscopic, RawInitialXi, RawMatrix3, RawPattern, RawScenario, RawSequencer,
    RawTracking, RawVector, RawVehicle, RawVehicleModel, RawVehicleOverride, S,
};

/// Writes every vehicle section into `raw`; `dt` turns the supervisor's ticks into seconds.
pub(super) fn write(raw: &mut RawScenario, f: &Formation, dt: f64) {
    raw.vehicle = given(vehicle(f));
    raw.formation = given(structure(f));
    raw.pattern = f
        .patterns
        .iter()
        .map(|p| {
            spanned(RawPattern {
                position: Some(vector(&p.position)),
                attitude: given(attitude(&p.attitude)),
                expansion: given(OneOrList::List(vector(&p.expansion).into_inner())),
            })
        })
        .collect();
    let s = &f.sequencer;
    let seconds = |ticks: u64| ticks as f64 * dt;
    let threshold = |x: f64| given(NonNegative::resolved(x));
    raw.sequencer = given(RawSequencer {
        check_every: given(Positive::resolved(seconds(s.check_every_ticks))),
        lookahead: given(Positive::resolved(seconds(s.lookahead_ticks))),
        hold: given(NonNegative::resolved(seconds(s.hold_ticks))),
        goal_within: threshold(s.thresholds.goal),
        sync_within: threshold(s.thresholds.sync),
        tracking_within: threshold(s.thresholds.tracking),
    });
    write_expect(raw, &f.expect);
}

/// The formation keys of `[expect]`, in its table (made when needed).
fn write_expect(raw: &mut RawScenario, e: &FormationExpect) {
    if e.is_empty() {
        return;
    }
    let table = raw
        .expect
        .get_or_insert_with(|| spanned(RawExpect::default()));
    let t = table.get_mut();
    t.patterns_completed = e.patterns_completed.map(|k| spanned(k as i64));
    t.coordination_within = e
        .coordination_within
        .map(|x| spanned(NonNegative::resolved(x)));
    t.tracking_within = e.tracking_within.map(|x| spanned(NonNegative::resolved(x)));
}

fn vehicle(f: &Formation) -> RawVehicle {
    let n = f.agents();
    let v = &f.vehicles;
    let same = |eq: &dyn Fn(usize) -> bool| (0..n).all(eq);
    let mass_shared = same(&|i| v[i].mass == v[0].mass);
    let inertia_shared = same(&|i| v[i].inertia == v[0].inertia);
    let force_shared = same(&|i| v[i].force_limit == v[0].force_limit);
    let torque_shared = same(&|i| v[i].torque_limit == v[0].torque_limit);
    let tracking_shared = same(&|i| f.tracking[i] == f.tracking[0]);
    let mass = |i: usize| given(Positive::resolved(v[i].mass));
    let inertia = |i: usize| given(matrix(&v[i].inertia));
    let force = |i: usize| v[i].force_limit.map(|l| spanned(limit(&l)));
    let torque = |i: usize| v[i].torque_limit.map(|l| spanned(limit(&l)));
    let per_agent =
        !(mass_shared && inertia_shared && force_shared && torque_shared && tracking_shared);
    let overrides = (0..n).filter(|_| per_agent).map(|i| {
        spanned(RawVehicleOverride {
            agent: spanned(i as i64 + 1),
            mass: if mass_shared { None } else { mass(i) },
            inertia: if inertia_shared { None } else { inertia(i) },
            force_limit: if force_shared { None } else { force(i) },
            torque_limit: if torque_shared { None } else { torque(i) },
            tracking: (!tracking_shared).then(|| spanned(tracking(&f.tracking[i]))),
        })
    });
    RawVehicle {
        model: given(match f.model {
            VehicleModel::Spacecraft => RawVehicleModel::Spacecraft,
        }),
        mass: if mass_shared { mass(0) } else { None },
        inertia: if inertia_shared { inertia(0) } else { None },
        force_limit: if force_shared { force(0) } else { None },
        torque_limit: if torque_shared { torque(0) } else { None },
        tracking: tracking_shared.then(|| spanned(tracking(&f.tracking[0]))),
        overrides: overrides.collect(),
    }
}

fn tracking(t: &TrackingGains) -> RawTracking {
    RawTracking {
        position_stiffness: given(matrix(&t.position_stiffness)),
        velocity_damping: given(matrix(&t.velocity_damping)),
        attitude_stiffness: given(Positive::resolved(t.attitude_stiffness)),
        rate_damping: given(matrix(&t.rate_damping)),
        gyroscopic: given(match t.gyroscopic {
            GyroscopicTerm::AsPrinted => RawGyroscopic::AsPrinted,
            GyroscopicTerm::Exact => RawGyroscopic::Exact,
        }),
        ..Default::default()
    }
}

fn structure(f: &Formation) -> RawFormation {
    let identity = |q: &UnitQuaternion<f64>| *q == UnitQuaternion::identity();
    let place_attitudes: Vec<UnitQuaternion<f64>> = f.places.iter().map(|p| p.attitude).collect();
    let rows =
        |vs: &[Vector3<f64>]| list(vs.iter().map(|v| OneOrList::List(vector(v).into_inner())));
    let g = &f.gains;
    RawFormation {
        places: Some(list(
            f.places.iter().map(|p| Numbers::of(p.position.into())),
        )),
        place_attitudes: agreeing(&place_attitudes, attitude, identity),
        initial: agreeing(&f.initial, initial_xi, |_| false),
        position_errors: f
            .position_errors
            .iter()
            .any(|e| *e != Vector3::zeros())
            .then(|| rows(&f.position_errors)),
        attitude_errors: agreeing(&f.attitude_errors, attitude, identity),
        gains: given(RawGains {
            virtual_mass: given(Positive::resolved(g.virtual_mass)),
            virtual_inertia: given(matrix(&g.virtual_inertia)),
            goal_stiffness: given(matrix(&g.goal_stiffness)),
            goal_attitude_stiffness: given(Positive::resolved(g.goal_attitude_stiffness)),
            goal_damping: given(matrix(&g.goal_damping)),
            formation_feedback: given(matrix(&g.formation_feedback)),
            sync_stiffness: given(matrix(&g.sync_stiffness)),
            sync_attitude_stiffness: given(NonNegative::resolved(g.sync_attitude_stiffness)),
            sync_damping: given(matrix(&g.sync_damping)),
            ..Default::default()
        }),
    }
}

/// One value when every agent's agrees (left out when it is the default), else one per agent.
fn agreeing<T: PartialEq, R>(
    values: &[T],
    write: impl Fn(&T) -> R,
    is_default: impl Fn(&T) -> bool,
) -> Option<S<OneOrList<R>>> {
    let first = values.first()?;
    if values.iter().all(|v| v == first) {
        return (!is_default(first)).then(|| spanned(OneOrList::One(write(first))));
    }
    given(OneOrList::List(
        values.iter().map(|v| spanned(write(v))).collect(),
    ))
}

/// ξ_i(0) at rest: its position, attitude and expansion.
fn initial_xi(xi: &CoordinationVector) -> RawInitialXi {
    RawInitialXi {
        position: Some(vector(&xi.position)),
        attitude: given(attitude(&xi.attitude)),
        expansion: given(OneOrList::List(vector(&xi.expansion).into_inner())),
    }
}

/// A 3×3 matrix: a number when it is a multiple of I, a diagonal list, or rows.
fn matrix(m: &Matrix3<f64>) -> RawMatrix3 {
    let diagonal = (0..3).all(|r| (0..3).all(|c| r == c || m[(r, c)] == 0.0));
    let one = |x: f64| OneOrList::One(Finite::resolved(x));
    if diagonal && m[(0, 0)] == m[(1, 1)] && m[(1, 1)] == m[(2, 2)] {
        OneOrList::One(one(m[(0, 0)]))
    } else if diagonal {
        OneOrList::List((0..3).map(|k| spanned(one(m[(k, k)]))).collect())
    } else {
        let row = |r: usize| {
            OneOrList::List(finite_list(&[m[(r, 0)], m[(r, 1)], m[(r, 2)]]).into_inner())
        };
        OneOrList::List((0..3).map(|r| spanned(row(r))).collect())
    }
}

/// A per-axis limit: one number when the axes agree, else `[x, y, z]`.
fn limit(l: &Vector3<f64>) -> OneOrList<Finite> {
    one_or_list(l.as_slice(), Finite::resolved)
}

fn vector(v: &Vector3<f64>) -> RawVector {
    finite_list(v.as_slice())
}

fn attitude(q: &UnitQuaternion<f64>) -> RawAttitude {
    RawAttitude {
        quaternion: Some(finite_list(&to_scalar_last(q))),
        ..Default::default()
    }
}

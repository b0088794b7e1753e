//! The vehicle sections written back in the file's schema, every default filled in: `[vehicle]`
//! (values shared by every spacecraft; per-agent values in `[[vehicle.override]]`),
//! `[vehicle.tracking]`, `[formation]`, `[formation.gains]`, `[[pattern]]`, `[sequencer]`, and
//! the formation keys of `[expect]`. Attitudes are written as quaternions (bit-exact round trip),
//! with their axis and angle in degrees as a comment where one line allows it.

use control::attitude::to_scalar_last;
use control::spacecraft::{GyroscopicTerm, TrackingGains};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::{line, list, num};
use crate::formation_model::{Formation, FormationExpect, VehicleModel};

/// Writes every vehicle section but `[expect]`.
pub(super) fn write(o: &mut String, f: &Formation, dt: f64) {
    write_vehicle(o, f);
    write_structure(o, f);
    for (k, p) in f.patterns.iter().enumerate() {
        line(
            o,
            &format!("\n[[pattern]]  # {}: {}", k + 1, describe(&p.attitude)),
        );
        line(o, &format!("position = {}", vector(&p.position)));
        line(o, &format!("attitude = {}", attitude(&p.attitude)));
        line(o, &format!("expansion = {}", vector(&p.expansion)));
    }
    let s = &f.sequencer;
    line(o, "\n[sequencer]");
    line(
        o,
        &format!("check_every = {}", num(s.check_every_ticks as f64 * dt)),
    );
    line(
        o,
        &format!("lookahead = {}", num(s.lookahead_ticks as f64 * dt)),
    );
    line(o, &format!("hold = {}", num(s.hold_ticks as f64 * dt)));
    line(o, &format!("goal_within = {}", num(s.thresholds.goal)));
    line(o, &format!("sync_within = {}", num(s.thresholds.sync)));
    line(
        o,
        &format!("tracking_within = {}", num(s.thresholds.tracking)),
    );
}

/// The formation keys of `[expect]` (inside the `[expect]` table).
pub(super) fn write_expect(o: &mut String, e: &FormationExpect) {
    if let Some(k) = e.patterns_completed {
        line(o, &format!("patterns_completed = {k}"));
    }
    if let Some(x) = e.coordination_within {
        line(o, &format!("coordination_within = {}", num(x)));
    }
    if let Some(x) = e.tracking_within {
        line(o, &format!("tracking_within = {}", num(x)));
    }
}

fn write_vehicle(o: &mut String, f: &Formation) {
    line(o, "\n[vehicle]");
    match f.model {
        VehicleModel::Spacecraft => line(o, "model = \"spacecraft\""),
    }
    let n = f.agents();
    let same = |g: &dyn Fn(usize) -> String| (0..n).all(|i| g(i) == g(0));
    let mass = |i: usize| num(f.vehicles[i].mass);
    let inertia = |i: usize| matrix(&f.vehicles[i].inertia);
    let force = |i: usize| {
        f.vehicles[i]
            .force_limit
            .map(|l| limit(&l))
            .unwrap_or_default()
    };
    let torque = |i: usize| {
        f.vehicles[i]
            .torque_limit
            .map(|l| limit(&l))
            .unwrap_or_default()
    };
    let tracking = |i: usize| tracking_table(&f.tracking[i]);
    let keys: [(&str, &dyn Fn(usize) -> String); 4] = [
        ("mass", &mass),
        ("inertia", &inertia),
        ("force_limit", &force),
        ("torque_limit", &torque),
    ];
    let mut per_agent: Vec<&str> = Vec::new();
    for (key, value) in keys {
        if same(value) {
            let v = value(0);
            if !v.is_empty() {
                line(o, &format!("{key} = {v}"));
            }
        } else {
            per_agent.push(key);
        }
    }
    let tracking_per_agent = !same(&tracking);
    if !tracking_per_agent {
        line(o, "\n[vehicle.tracking]");
        for (key, value) in tracking_keys(&f.tracking[0]) {
            line(o, &format!("{key} = {value}"));
        }
    }
    if per_agent.is_empty() && !tracking_per_agent {
        return;
    }
    for i in 0..n {
        line(o, "\n[[vehicle.override]]");
        line(o, &format!("agent = {}", i + 1));
        for (key, value) in keys {
            let v = value(i);
            if per_agent.contains(&key) && !v.is_empty() {
                line(o, &format!("{key} = {v}"));
            }
        }
        if tracking_per_agent {
            line(o, &format!("tracking = {}", tracking(i)));
        }
    }
}

fn write_structure(o: &mut String, f: &Formation) {
    line(o, "\n[formation]");
    line(o, "places = [");
    for p in &f.places {
        line(o, &format!("  {},", vector(&p.position)));
    }
    line(o, "]");
    let attitudes: Vec<UnitQuaternion<f64>> = f.places.iter().map(|p| p.attitude).collect();
    one_or_list(o, "place_attitudes", &attitudes, attitude, |q| {
        *q == UnitQuaternion::identity()
    });
    one_or_list(
        o,
        "initial",
        &f.initial,
        |xi| {
            format!(
                "{{ position = {}, attitude = {}, expansion = {} }}",
                vector(&xi.position),
                attitude(&xi.attitude),
                vector(&xi.expansion)
            )
        },
        |_| false,
    );
    if f.position_errors.iter().any(|e| *e != Vector3::zeros()) {
        line(o, "position_errors = [");
        for e in &f.position_errors {
            line(o, &format!("  {},", vector(e)));
        }
        line(o, "]");
    }
    one_or_list(o, "attitude_errors", &f.attitude_errors, attitude, |q| {
        *q == UnitQuaternion::identity()
    });
    let g = &f.gains;
    line(o, "\n[formation.gains]");
    line(o, &format!("virtual_mass = {}", num(g.virtual_mass)));
    for (key, m) in [
        ("virtual_inertia", &g.virtual_inertia),
        ("goal_stiffness", &g.goal_stiffness),
    ] {
        line(o, &format!("{key} = {}", matrix(m)));
    }
    line(
        o,
        &format!(
            "goal_attitude_stiffness = {}",
            num(g.goal_attitude_stiffness)
        ),
    );
    for (key, m) in [
        ("goal_damping", &g.goal_damping),
        ("formation_feedback", &g.formation_feedback),
        ("sync_stiffness", &g.sync_stiffness),
    ] {
        line(o, &format!("{key} = {}", matrix(m)));
    }
    line(
        o,
        &format!(
            "sync_attitude_stiffness = {}",
            num(g.sync_attitude_stiffness)
        ),
    );
    line(o, &format!("sync_damping = {}", matrix(&g.sync_damping)));
}

/// `key = value` when every entry agrees (omitted when that value is the default), else a list.
fn one_or_list<T: PartialEq>(
    o: &mut String,
    key: &str,
    values: &[T],
    show: impl Fn(&T) -> String,
    is_default: impl Fn(&T) -> bool,
) {
    let Some(first) = values.first() else { return };
    if values.iter().all(|v| v == first) {
        if !is_default(first) {
            line(o, &format!("{key} = {}", show(first)));
        }
        return;
    }
    line(o, &format!("{key} = ["));
    for v in values {
        line(o, &format!("  {},", show(v)));
    }
    line(o, "]");
}

fn tracking_keys(t: &TrackingGains) -> [(&'static str, String); 5] {
    let gyroscopic = match t.gyroscopic {
        GyroscopicTerm::AsPrinted => "\"as-printed\"",
        GyroscopicTerm::Exact => "\"exact\"",
    };
    [
        ("position_stiffness", matrix(&t.position_stiffness)),
        ("velocity_damping", matrix(&t.velocity_damping)),
        ("attitude_stiffness", num(t.attitude_stiffness)),
        ("rate_damping", matrix(&t.rate_damping)),
        ("gyroscopic", gyroscopic.to_string()),
    ]
}

fn tracking_table(t: &TrackingGains) -> String {
    let parts: Vec<String> = tracking_keys(t)
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect();
    format!("{{ {} }}", parts.join(", "))
}

/// A 3×3 matrix: a number when it is a multiple of I, a diagonal list, or rows.
fn matrix(m: &Matrix3<f64>) -> String {
    let diagonal = (0..3).all(|r| (0..3).all(|c| r == c || m[(r, c)] == 0.0));
    if diagonal && m[(0, 0)] == m[(1, 1)] && m[(1, 1)] == m[(2, 2)] {
        num(m[(0, 0)])
    } else if diagonal {
        list(&[m[(0, 0)], m[(1, 1)], m[(2, 2)]])
    } else {
        let rows: Vec<String> = (0..3)
            .map(|r| list(&[m[(r, 0)], m[(r, 1)], m[(r, 2)]]))
            .collect();
        format!("[{}]", rows.join(", "))
    }
}

fn limit(l: &Vector3<f64>) -> String {
    if l.x == l.y && l.y == l.z {
        num(l.x)
    } else {
        vector(l)
    }
}

fn vector(v: &Vector3<f64>) -> String {
    list(&[v.x, v.y, v.z])
}

fn attitude(q: &UnitQuaternion<f64>) -> String {
    format!("{{ quaternion = {} }}", list(&to_scalar_last(q)))
}

/// "rotation of θ° about [x, y, z]" for comments.
fn describe(q: &UnitQuaternion<f64>) -> String {
    match q.axis_angle() {
        Some((axis, angle)) => format!(
            "attitude {:.6}° about [{:.6}, {:.6}, {:.6}]",
            angle.to_degrees(),
            axis.x,
            axis.y,
            axis.z
        ),
        None => "attitude identity".to_string(),
    }
}

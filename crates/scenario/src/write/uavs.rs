//! `[uavs]` written back in the file's schema, every default filled in.

use super::study::{reference, rows, uav_params};
use super::{line, num};
use crate::study_model::UavPlant;
use crate::uav_trail_model::UavTrail;

/// Writes `[uavs]` and its limits, controller, autopilot and reference tables.
pub(super) fn write(o: &mut String, u: &UavTrail) {
    line(o, "\n[uavs]");
    let plant = match u.plant {
        UavPlant::Kinematic => "kinematic",
        UavPlant::Autopilot => "autopilot",
    };
    line(o, &format!("plant = \"{plant}\""));
    line(o, &format!("spacing = {}", num(u.spacing_secs)));
    let errors: Vec<[f64; 3]> = u
        .initial_errors
        .iter()
        .map(|e| [e.x_e, e.y_e, e.heading_e])
        .collect();
    line(
        o,
        &format!(
            "initial_errors = {}",
            rows(errors.iter().map(|e| e.as_slice()))
        ),
    );
    // The kinematic plant (5.3) flies the command exactly: it has no airspeed state.
    if u.plant == UavPlant::Autopilot {
        line(o, &format!("initial_speed = {}", num(u.initial_speed)));
    }
    uav_params(o, "uavs", &u.params);
    reference(o, "uavs", &u.reference);
}

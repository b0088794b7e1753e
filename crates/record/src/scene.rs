//! The formation as Foxglove's 3D panel shows it with no setup: each telemetry record also goes
//! out as a `foxglove.FrameTransforms` (frame `world` → `agent-<i>`) and a
//! `foxglove.SceneUpdate` (a sphere and a heading arrow for agent i in frame `world`), JSON
//! encoded with JSON schemas of the fields used (the names are Foxglove's well-known schemas).
//!
//! Where a vehicle is, is one rule ([`Body::of`]): a spacecraft (Sec. 4.2) at `r_i` with
//! attitude `q_i`; a planar vehicle (the UAVs of Sec. 5.2, the robots of Sec. 4.3) at `(x, y, 0)`
//! heading `ψ`; an agent without a vehicle at its information state `ξ_i` (its first three
//! components as x, y, z).

use reference::Sample;
use scenario::{Agents, Scenario};
use serde_json::{Value, json};

/// The transforms channel's topic.
pub const TRANSFORMS: &str = "/flotilla/transforms";
/// The scene channel's topic.
pub const SCENE: &str = "/flotilla/scene";

pub(crate) const TRANSFORMS_SCHEMA: &str = r##"{"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"$ref":"#/$defs/vector3"},"rotation":{"$ref":"#/$defs/quaternion"}}}}},"$defs":{"vector3":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"quaternion":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"##;
pub(crate) const SCENE_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array","items":{"type":"object"}},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_locked":{"type":"boolean"},"spheres":{"type":"array","items":{"type":"object"}},"arrows":{"type":"array","items":{"type":"object"}},"texts":{"type":"array","items":{"type":"object"}}}}}}}"#;

/// How a scenario's agents sit in space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// A rigid spacecraft: state `[r, v, q (x, y, z, w), ω]` (Sec. 4.2.3).
    Spacecraft,
    /// A vehicle in the plane: state `[x, y, ψ, …]` (UAVs, unicycle robots).
    Planar,
    /// No vehicle: the information state ξᵢ is drawn as a point.
    Point,
}

/// A pose in the `world` frame: position (m, or ξ's units) and attitude quaternion
/// `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position.
    pub position: [f64; 3],
    /// Attitude, unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

impl Body {
    /// The body of a scenario's agents.
    ///
    /// ```
    /// let s = scenario::Scenario::from_toml_str(include_str!("../../../scenarios/consensus-six.toml"), "consensus-six.toml").unwrap();
    /// assert_eq!(record::scene::Body::of(&s), record::scene::Body::Point);
    /// ```
    pub fn of(scenario: &Scenario) -> Self {
        match &scenario.agents {
            Agents::Formation(_) => Body::Spacecraft,
            Agents::Consensus { uavs: Some(_), .. } | Agents::Study(_) => Body::Planar,
            Agents::Consensus { uavs: None, .. } => Body::Point,
        }
    }

    /// Where the agent of `sample` is, if its record says (a vehicle record that is too short,
    /// or not finite, gives `None`).
    pub fn pose(self, sample: &Sample) -> Option<Pose> {
        let state = sample.vehicle.as_ref().map(|v| v.state.as_slice());
        let pose = match (self, state) {
            (Body::Spacecraft, Some(&[x, y, z, _, _, _, qx, qy, qz, qw, ..])) => Pose {
                position: [x, y, z],
                orientation: [qx, qy, qz, qw],
            },
            (Body::Planar, Some(&[x, y, heading, ..])) => Pose {
                position: [x, y, 0.0],
                orientation: [0.0, 0.0, (heading / 2.0).sin(), (heading / 2.0).cos()],
            },
            (Body::Point, _) | (_, None) if !sample.xi.is_empty() => {
                let at = |c: usize| sample.xi.get(c).copied().unwrap_or(0.0);
                Pose {
                    position: [at(0), at(1), at(2)],
                    orientation: [0.0, 0.0, 0.0, 1.0],
                }
            }
            _ => return None,
        };
        let finite = pose
            .position
            .iter()
            .chain(&pose.orientation)
            .all(|v| v.is_finite());
        finite.then_some(pose)
    }
}

fn stamp(time: f64) -> Value {
    let nanos = if time.is_finite() && time > 0.0 {
        (time * 1e9).round() as u64
    } else {
        0
    };
    json!({ "sec": nanos / 1_000_000_000, "nsec": nanos % 1_000_000_000 })
}

fn frame(sample: &Sample) -> String {
    format!("agent-{}", sample.agent)
}

/// The `foxglove.FrameTransforms` of one record: `world` → `agent-<i>`.
pub fn transforms(sample: &Sample, pose: &Pose) -> Value {
    let [x, y, z] = pose.position;
    let [qx, qy, qz, qw] = pose.orientation;
    json!({ "transforms": [{
        "timestamp": stamp(sample.time),
        "parent_frame_id": "world",
        "child_frame_id": frame(sample),
        "translation": { "x": x, "y": y, "z": z },
        "rotation": { "x": qx, "y": qy, "z": qz, "w": qw },
    }]})
}

/// The `foxglove.SceneUpdate` of one record: agent i's sphere, heading arrow and label,
/// replacing the previous ones (same entity id).
pub fn scene(sample: &Sample, pose: &Pose, size: f64) -> Value {
    let [x, y, z] = pose.position;
    let [qx, qy, qz, qw] = pose.orientation;
    let place = json!({
        "position": { "x": x, "y": y, "z": z },
        "orientation": { "x": qx, "y": qy, "z": qz, "w": qw },
    });
    let hue = f64::from(sample.agent.get() % 8) / 8.0;
    let color = json!({ "r": 0.2 + 0.8 * hue, "g": 0.6, "b": 1.0 - 0.8 * hue, "a": 1.0 });
    json!({ "deletions": [], "entities": [{
        "timestamp": stamp(sample.time),
        "frame_id": "world",
        "id": frame(sample),
        "lifetime": { "sec": 0, "nsec": 0 },
        "frame_locked": false,
        "spheres": [{ "pose": place, "size": { "x": size, "y": size, "z": size }, "color": color }],
        "arrows": [{ "pose": place, "shaft_length": 1.5 * size, "shaft_diameter": 0.15 * size,
            "head_length": 0.5 * size, "head_diameter": 0.35 * size, "color": color }],
        "texts": [{ "pose": place, "billboard": true, "font_size": 14.0, "scale_invariant": true,
            "color": { "r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0 }, "text": sample.agent.to_string() }],
    }]})
}

/// The size of a drawn agent: 1 m for vehicles, 0.05 of ξ's units for points.
pub fn size(body: Body) -> f64 {
    match body {
        Body::Spacecraft | Body::Planar => 1.0,
        Body::Point => 0.05,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::{AgentId, VehicleSample};

    fn sample(xi: Vec<f64>, state: Option<Vec<f64>>) -> Sample {
        Sample {
            agent: AgentId::new(3).expect("nonzero"),
            tick: 10,
            time: 1.25,
            xi,
            vehicle: state.map(|state| VehicleSample {
                state,
                desired: Vec::new(),
                controls: Vec::new(),
                tracking_error: 0.0,
                goal_error: 0.0,
                sync_error: 0.0,
            }),
        }
    }

    #[test]
    fn each_body_takes_its_pose_from_its_own_components() {
        let mut spacecraft = vec![1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.6, 0.8];
        spacecraft.extend([0.0; 3]);
        let pose = Body::Spacecraft
            .pose(&sample(vec![0.0; 12], Some(spacecraft)))
            .expect("a pose");
        assert_eq!(pose.position, [1.0, 2.0, 3.0]);
        assert_eq!(pose.orientation, [0.0, 0.0, 0.6, 0.8]);
        let heading = std::f64::consts::FRAC_PI_2;
        let pose = Body::Planar
            .pose(&sample(vec![0.5], Some(vec![4.0, -1.0, heading, 2.0])))
            .expect("a pose");
        assert_eq!(pose.position, [4.0, -1.0, 0.0]);
        assert!((pose.orientation[2] - (heading / 2.0).sin()).abs() < 1e-15);
        let pose = Body::Point
            .pose(&sample(vec![0.25, 0.75], None))
            .expect("a pose");
        assert_eq!(pose.position, [0.25, 0.75, 0.0]);
    }

    #[test]
    fn short_or_non_finite_records_have_no_pose() {
        assert_eq!(
            Body::Spacecraft.pose(&sample(vec![], Some(vec![1.0; 5]))),
            None
        );
        assert_eq!(Body::Point.pose(&sample(vec![f64::NAN], None)), None);
        assert_eq!(Body::Point.pose(&sample(vec![], None)), None);
    }

    #[test]
    fn the_messages_name_the_agent_frame_and_time() {
        let s = sample(vec![0.25, 0.75], None);
        let pose = Body::Point.pose(&s).expect("a pose");
        let t = transforms(&s, &pose);
        assert_eq!(t["transforms"][0]["child_frame_id"], "agent-3");
        assert_eq!(t["transforms"][0]["timestamp"]["sec"], 1);
        assert_eq!(t["transforms"][0]["timestamp"]["nsec"], 250_000_000);
        let u = scene(&s, &pose, size(Body::Point));
        assert_eq!(u["entities"][0]["id"], "agent-3");
        assert_eq!(
            u["entities"][0]["spheres"][0]["pose"]["position"]["y"],
            0.75
        );
    }
}

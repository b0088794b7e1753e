//! The formation as Foxglove's 3D panel shows it with no setup: each telemetry record also goes
//! out as a `foxglove.FrameTransforms` (frame `world` → `agent-<i>`) and a
//! `foxglove.SceneUpdate` (a sphere and a heading arrow for agent i in frame `world`), JSON
//! encoded with JSON schemas of the fields used (the names are Foxglove's well-known schemas).
//!
//! Where a vehicle is, is one rule ([`pose`]): a spacecraft (Sec. 4.2) at `r_i` with
//! attitude `q_i`; a planar vehicle (the UAVs of Sec. 5.2, the robots of Sec. 4.3) at `(x, y, 0)`
//! heading `ψ`. Information-only agents have no pose.

pub use laws::Body;
use laws::Scenario;
use rundata::Sample;
use serde::Serialize;

/// The transforms channel's topic.
pub const TRANSFORMS: &str = "/flotilla/transforms";
/// The scene channel's topic.
pub const SCENE: &str = "/flotilla/scene";

pub(crate) const TRANSFORMS_SCHEMA: &str = r##"{"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"$ref":"#/$defs/vector3"},"rotation":{"$ref":"#/$defs/quaternion"}}}}},"$defs":{"vector3":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"quaternion":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"##;
pub(crate) const SCENE_SCHEMA: &str = r#"{"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":{"type":"array","items":{"type":"object"}},"entities":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_locked":{"type":"boolean"},"spheres":{"type":"array","items":{"type":"object"}},"arrows":{"type":"array","items":{"type":"object"}},"texts":{"type":"array","items":{"type":"object"}}}}}}}"#;

/// A pose in the `world` frame: position (m) and attitude quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, m.
    pub position: [f64; 3],
    /// Attitude, unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

/// The body of a scenario's vehicles (the law says); `None` for information-only agents,
/// which have no place in space.
///
/// ```
/// let s = laws::Scenario::from_toml_str(include_str!("../../../scenarios/consensus-six.toml"), "consensus-six.toml").unwrap();
/// assert_eq!(record::scene::body(&s), None);
/// ```
pub fn body(scenario: &Scenario) -> Option<Body> {
    scenario.law.spec().body()
}

/// Where the vehicle of `sample` is, if its record says (a missing, short or non-finite
/// vehicle record gives `None`): a spacecraft's state is `[r, v, q (x, y, z, w), ω]`
/// (Sec. 4.2.3), a planar vehicle's `[x, y, ψ, …]` (UAVs, unicycle robots).
pub fn pose(body: Body, sample: &Sample) -> Option<Pose> {
    let state = sample.vehicle.as_ref()?.state.as_slice();
    let pose = match (body, state) {
        (Body::Spacecraft, &[x, y, z, _, _, _, qx, qy, qz, qw, ..]) => Pose {
            position: [x, y, z],
            orientation: [qx, qy, qz, qw],
        },
        (Body::Planar, &[x, y, heading, ..]) => Pose {
            position: [x, y, 0.0],
            orientation: [0.0, 0.0, (heading / 2.0).sin(), (heading / 2.0).cos()],
        },
        _ => return None,
    };
    let finite = pose
        .position
        .iter()
        .chain(&pose.orientation)
        .all(|v| v.is_finite());
    finite.then_some(pose)
}

#[derive(Serialize)]
struct Time {
    sec: u64,
    nsec: u64,
}

impl Time {
    fn of(seconds: f64) -> Self {
        let nanos = if seconds.is_finite() && seconds > 0.0 {
            (seconds * 1e9).round() as u64
        } else {
            0
        };
        Self {
            sec: nanos / 1_000_000_000,
            nsec: nanos % 1_000_000_000,
        }
    }
}

#[derive(Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Serialize)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

#[derive(Serialize)]
struct Place {
    position: Vector3,
    orientation: Quaternion,
}

impl Place {
    fn of(pose: &Pose) -> Self {
        let [x, y, z] = pose.position;
        let [qx, qy, qz, qw] = pose.orientation;
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion {
                x: qx,
                y: qy,
                z: qz,
                w: qw,
            },
        }
    }
}

/// `foxglove.FrameTransforms`.
#[derive(Serialize)]
pub struct Transforms {
    transforms: [Transform; 1],
}

#[derive(Serialize)]
struct Transform {
    timestamp: Time,
    parent_frame_id: &'static str,
    child_frame_id: String,
    translation: Vector3,
    rotation: Quaternion,
}

/// `foxglove.SceneUpdate`.
#[derive(Serialize)]
pub struct SceneUpdate {
    deletions: [(); 0],
    entities: [Entity; 1],
}

#[derive(Serialize)]
struct Entity {
    timestamp: Time,
    frame_id: &'static str,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    spheres: [Sphere; 1],
    arrows: [Arrow; 1],
    texts: [Text; 1],
}

#[derive(Serialize)]
struct Sphere {
    pose: Place,
    size: Vector3,
    color: Color,
}

#[derive(Serialize)]
struct Arrow {
    pose: Place,
    shaft_length: f64,
    shaft_diameter: f64,
    head_length: f64,
    head_diameter: f64,
    color: Color,
}

#[derive(Serialize)]
struct Text {
    pose: Place,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: String,
}

fn frame(sample: &Sample) -> String {
    format!("agent-{}", sample.agent)
}

fn color(sample: &Sample) -> Color {
    let hue = f64::from(sample.agent.get() % 8) / 8.0;
    Color {
        r: 0.2 + 0.8 * hue,
        g: 0.6,
        b: 1.0 - 0.8 * hue,
        a: 1.0,
    }
}

/// The `foxglove.FrameTransforms` of one record: `world` → `agent-<i>`.
pub fn transforms(sample: &Sample, pose: &Pose) -> Transforms {
    let place = Place::of(pose);
    Transforms {
        transforms: [Transform {
            timestamp: Time::of(sample.time),
            parent_frame_id: "world",
            child_frame_id: frame(sample),
            translation: place.position,
            rotation: place.orientation,
        }],
    }
}

/// The `foxglove.SceneUpdate` of one record: vehicle i's sphere (1 m), heading arrow and
/// label, replacing the previous ones (same entity id).
pub fn scene(sample: &Sample, pose: &Pose) -> SceneUpdate {
    SceneUpdate {
        deletions: [],
        entities: [Entity {
            timestamp: Time::of(sample.time),
            frame_id: "world",
            id: frame(sample),
            lifetime: Time::of(0.0),
            frame_locked: false,
            spheres: [Sphere {
                pose: Place::of(pose),
                size: Vector3 {
                    x: 1.0,
                    y: 1.0,
                    z: 1.0,
                },
                color: color(sample),
            }],
            arrows: [Arrow {
                pose: Place::of(pose),
                shaft_length: 1.5,
                shaft_diameter: 0.15,
                head_length: 0.5,
                head_diameter: 0.35,
                color: color(sample),
            }],
            texts: [Text {
                pose: Place::of(pose),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: Color {
                    r: 1.0,
                    g: 1.0,
                    b: 1.0,
                    a: 1.0,
                },
                text: sample.agent.to_string(),
            }],
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::{AgentId, VehicleSample};

    fn sample(state: Option<Vec<f64>>) -> Sample {
        Sample {
            agent: AgentId::new(3).expect("nonzero"),
            tick: 10,
            time: 1.25,
            xi: vec![0.5],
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
        let three = pose(Body::Spacecraft, &sample(Some(spacecraft))).expect("a pose");
        assert_eq!(three.position, [1.0, 2.0, 3.0]);
        assert_eq!(three.orientation, [0.0, 0.0, 0.6, 0.8]);
        let heading = std::f64::consts::FRAC_PI_2;
        let planar =
            pose(Body::Planar, &sample(Some(vec![4.0, -1.0, heading, 2.0]))).expect("a pose");
        assert_eq!(planar.position, [4.0, -1.0, 0.0]);
        assert!((planar.orientation[2] - (heading / 2.0).sin()).abs() < 1e-15);
    }

    #[test]
    fn missing_short_or_non_finite_records_have_no_pose() {
        assert_eq!(pose(Body::Spacecraft, &sample(Some(vec![1.0; 5]))), None);
        assert_eq!(pose(Body::Planar, &sample(None)), None);
        assert_eq!(
            pose(Body::Planar, &sample(Some(vec![f64::NAN, 0.0, 0.0]))),
            None
        );
    }

    #[test]
    fn the_messages_name_the_agent_frame_and_time() {
        let s = sample(Some(vec![0.25, 0.75, 0.0]));
        let at = pose(Body::Planar, &s).expect("a pose");
        let t = serde_json::to_value(transforms(&s, &at)).expect("JSON");
        assert_eq!(t["transforms"][0]["child_frame_id"], "agent-3");
        assert_eq!(t["transforms"][0]["timestamp"]["sec"], 1);
        assert_eq!(t["transforms"][0]["timestamp"]["nsec"], 250_000_000);
        let u = serde_json::to_value(scene(&s, &at)).expect("JSON");
        assert_eq!(u["entities"][0]["id"], "agent-3");
        assert_eq!(u["entities"][0]["deletions"], serde_json::Value::Null);
        assert_eq!(u["deletions"], serde_json::json!([]));
        assert_eq!(
            u["entities"][0]["spheres"][0]["pose"]["position"]["y"],
            0.75
        );
    }
}

//! What the tracking studies and `[uavs]` write alike: the reference path (5.5)/(5.46)
//! (`[*.reference]`), the pose at t = 0 (`[*.initial]`), sensor noise (`[*.noise]`), and the
//! checks they share (case names, control periods, the disturbance tables the cases use).

use std::ops::Range;

use control::disturbance::PoseNoise;
use control::trajectory::{
    Pose, ReferenceEnvelope, Trajectory, TrajectoryError, TurnRadius, WaypointPlan,
};
use control::uav::TrackingError;
use scenario::{
    At, Finite, NonNegative, NumberOr, Numbers, OneOrList, Positive, Run, ScenarioError, Source,
    check,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `turn_radius = 40.0` or `turn_radius = "tightest"`.
pub type TurnRadiusValue = NumberOr<Positive, String>;

/// `[*.reference]`: a reference trajectory inside the envelope (5.5)/(5.47), as waypoints
/// joined by circular fillets or as pieces of constant (v, ω).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// A point [x, y] in metres: the path runs through the waypoints in order, the legs
    /// joined by circular fillets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<At<Vec<At<Numbers<2>>>>>,
    /// The speed of every leg in m/s, or one speed for all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speeds: Option<At<OneOrList<Finite>>>,
    /// A radius in metres > 0, or "tightest" (the tightest turn the envelope allows).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_radius: Option<At<TurnRadiusValue>>,
    /// The pose [x, y, heading] at t = 0 (m, m, rad) of a path of pieces. Default: the
    /// origin, heading 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<At<Numbers<3>>>,
    /// A piece [v (m/s), ω (rad/s), duration (s)]: the path flies the pieces in order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pieces: Option<At<Vec<At<Numbers<3>>>>>,
    /// A point [x, y] in metres: a threat, drawn on the trajectory plots (the diamonds of
    /// Fig. 5.3).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub threats: Vec<Numbers<2>>,
    #[serde(skip)]
    trajectory: Option<Trajectory>,
}

impl Reference {
    /// The trajectory the keys describe (built when the scenario is read).
    pub fn trajectory(&self) -> &Trajectory {
        self.trajectory.as_ref().unwrap_or_else(|| {
            // Invariant: every law that owns a reference resolves it before it is used.
            unreachable!("the reference is used before it was resolved")
        })
    }

    /// The threats `[x, y]` (m).
    pub fn threats(&self) -> Vec<[f64; 2]> {
        self.threats.iter().map(Numbers::get).collect()
    }

    /// The reference built and checked against `envelope` (5.5)/(5.47), its context-dependent
    /// defaults (the turn rule of waypoints, the start of pieces) filled in.
    pub(crate) fn resolve(
        &self,
        span: Range<usize>,
        envelope: &ReferenceEnvelope,
        src: &Source,
    ) -> Result<Self, ScenarioError> {
        let mut out = self.clone();
        let trajectory = match (&self.waypoints, &self.pieces) {
            (Some(_), Some(p)) => {
                return Err(src.error(
                    p.span(),
                    "the reference has both `waypoints` and `pieces`: give one of them",
                ));
            }
            (None, None) => {
                return Err(src.error(
                    span,
                    "the reference has neither `waypoints` nor `pieces`: give waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with pieces = [[v, ω, duration], …]",
                ));
            }
            (Some(w), None) => {
                let trajectory = self.waypoint_path(w, envelope, src)?;
                out.turn_radius
                    .get_or_insert_with(|| At::unwritten(NumberOr::Other("tightest".into())));
                trajectory
            }
            (None, Some(p)) => {
                let trajectory = self.piece_path(p, envelope, src)?;
                out.start
                    .get_or_insert_with(|| At::unwritten(Numbers::of([0.0; 3])));
                trajectory
            }
        };
        out.trajectory = Some(trajectory);
        Ok(out)
    }

    fn waypoint_path(
        &self,
        w: &At<Vec<At<Numbers<2>>>>,
        envelope: &ReferenceEnvelope,
        src: &Source,
    ) -> Result<Trajectory, ScenarioError> {
        if let Some(s) = &self.start {
            return Err(src.error(
                s.span(),
                "`start` belongs to `pieces`; a waypoint reference starts at its first waypoint, heading for the second",
            ));
        }
        if w.len() < 2 {
            return Err(src.error(
                w.span(),
                format!(
                    "waypoints has {} point(s): expected at least 2, each [x, y] in metres",
                    w.len()
                ),
            ));
        }
        let waypoints: Vec<[f64; 2]> = w.iter().map(|p| p.get()).collect();
        let Some(speeds) = &self.speeds else {
            return Err(src.error(
                w.span(),
                "missing key `speeds` next to `waypoints`: give the speed of every leg in m/s, or one speed for all",
            ));
        };
        let leg_speeds: Vec<f64> = speeds.values().into_iter().map(|x| x.get()).collect();
        let turn_radius = match self.turn_radius.as_ref().map(|v| (&**v, v.span())) {
            None => TurnRadius::FromLimits,
            Some((NumberOr::Other(name), _)) if name == "tightest" => TurnRadius::FromLimits,
            Some((NumberOr::Number(x), _)) => TurnRadius::Fixed { radius_m: x.get() },
            Some((NumberOr::Other(name), span)) => {
                return Err(src.error(
                    span,
                    format!("turn_radius = {name:?} is not a turn rule: expected \"tightest\" (the tightest turn the envelope allows) or a radius in metres > 0"),
                ));
            }
        };
        let plan = WaypointPlan {
            waypoints,
            leg_speeds,
            turn_radius,
        };
        let span = |e: &TrajectoryError| match e {
            TrajectoryError::SpeedCountMismatch { .. }
            | TrajectoryError::SpeedOutsideEnvelope { .. } => speeds.span(),
            TrajectoryError::TurnRadiusTooSmall { .. } => {
                self.turn_radius.as_ref().map_or_else(|| w.span(), At::span)
            }
            _ => w.span(),
        };
        Trajectory::from_waypoints(&plan, envelope)
            .map_err(|e| src.error(span(&e), describe(&e, envelope)))
    }

    fn piece_path(
        &self,
        p: &At<Vec<At<Numbers<3>>>>,
        envelope: &ReferenceEnvelope,
        src: &Source,
    ) -> Result<Trajectory, ScenarioError> {
        for (key, span) in [
            ("speeds", self.speeds.as_ref().map(At::span)),
            ("turn_radius", self.turn_radius.as_ref().map(At::span)),
        ] {
            if let Some(span) = span {
                return Err(src.error(
                    span,
                    format!(
                        "`{key}` belongs to `waypoints`; each piece gives its own [v, ω, duration]"
                    ),
                ));
            }
        }
        let start = self.start.as_ref().map_or_else(Pose::default, |s| {
            let [x, y, h] = s.get();
            Pose::new(x, y, h)
        });
        if p.is_empty() {
            return Err(src.error(
                p.span(),
                "pieces = [] has no piece: give at least one [v, ω, duration]",
            ));
        }
        let tuples: Vec<(f64, f64, f64)> = p
            .iter()
            .map(|q| {
                let [v, omega, duration] = q.get();
                (v, omega, duration)
            })
            .collect();
        let piece_span = |index: usize| p.get(index).map_or_else(|| p.span(), At::span);
        Trajectory::from_pieces(start, &tuples)
            .and_then(|t| t.check_inside(envelope).map(|()| t))
            .map_err(|e| {
                let span = match &e {
                    TrajectoryError::BadSegment { index, .. }
                    | TrajectoryError::OutsideEnvelope { index, .. } => piece_span(*index),
                    _ => p.span(),
                };
                src.error(span, describe(&e, envelope))
            })
    }
}

/// A trajectory error in the file's terms: 1-based pieces, legs and waypoints, tidy numbers.
fn describe(e: &TrajectoryError, envelope: &ReferenceEnvelope) -> String {
    use check::tidy;
    let range = format!(
        "v_r ∈ [{}, {}] m/s, ω_r ∈ [{}, {}] rad/s of (5.5)/(5.47)",
        tidy(envelope.v_low),
        tidy(envelope.v_high),
        tidy(envelope.omega_low),
        tidy(envelope.omega_high)
    );
    let why = match e {
        TrajectoryError::NoSegments => {
            "it has no piece; give at least one [v, ω, duration]".to_string()
        }
        TrajectoryError::BadSegment {
            index,
            v,
            omega,
            duration_s,
        } => format!(
            "piece {} is [{v}, {omega}, {duration_s}]; every entry must be finite and the duration > 0",
            index + 1
        ),
        TrajectoryError::OutsideEnvelope {
            index, v, omega, ..
        } => format!(
            "piece {} has (v, ω) = ({}, {}) outside the reference range {range}; slow down or turn more gently",
            index + 1,
            tidy(*v),
            tidy(*omega)
        ),
        TrajectoryError::TooFewWaypoints { given } => {
            format!("{given} waypoint(s) given; a waypoint reference needs at least 2")
        }
        TrajectoryError::NonFiniteWaypoint { index } => {
            format!("waypoint {} has a non-finite coordinate", index + 1)
        }
        TrajectoryError::RepeatedWaypoint { index } => format!(
            "waypoints {} and {} coincide; remove one of them",
            index + 1,
            index + 2
        ),
        TrajectoryError::SpeedCountMismatch { legs, speeds } => {
            format!("{speeds} speed(s) given for {legs} leg(s); give one speed, or one per leg")
        }
        TrajectoryError::SpeedOutsideEnvelope {
            leg,
            speed,
            low,
            high,
        } => format!(
            "leg {} has speed {} m/s outside the reference range [{}, {}] m/s of (5.5)/(5.47); choose a speed inside it",
            leg + 1,
            tidy(*speed),
            tidy(*low),
            tidy(*high)
        ),
        TrajectoryError::TurnRadiusTooSmall {
            waypoint,
            radius_m,
            min_radius_m,
        } => format!(
            "the turn at waypoint {} needs a radius ≥ {} m at its speed, but turn_radius = {radius_m}; use a larger radius or \"tightest\"",
            waypoint + 1,
            round_up(*min_radius_m)
        ),
        TrajectoryError::Reversal { waypoint } => format!(
            "the path reverses direction at waypoint {}; a 180° turn cannot be filleted, add an intermediate waypoint",
            waypoint + 1
        ),
        TrajectoryError::CornerDoesNotFit {
            leg,
            needed_m,
            available_m,
        } => format!(
            "leg {} is {} m long but its corner fillets need {} m; move the waypoints apart, soften the turns or lower the speed",
            leg + 1,
            tidy(*available_m),
            tidy(*needed_m)
        ),
    };
    format!("the reference cannot be built: {why}")
}

/// A positive number rounded *up* to 4 significant digits, so that "use ≥ this" works.
fn round_up(x: f64) -> f64 {
    if x <= 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(3 - x.log10().floor() as i32);
    (x * scale).ceil() / scale
}

/// `[*.initial]`: the vehicle at t = 0 (default: on the reference, error 0).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// The pose [x, y, heading] at t = 0 (m, m, rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<At<Numbers<3>>>,
    /// The error coordinates (5.6) [x_e, y_e, ψ_e] at t = 0 (m, m, rad), with respect to the
    /// reference at t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<At<Numbers<3>>>,
    /// The speed at t = 0 in m/s: the UAV's airspeed (autopilot plant), the dynamic robot's
    /// v(0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<At<Finite>>,
    /// The dynamic robot's turn rate ω(0) in rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_rate: Option<At<Finite>>,
}

/// The vehicle's pose at t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialPose {
    /// An inertial pose `[x, y, heading]`.
    Pose(Pose),
    /// The error coordinates (5.6) `[x_e, y_e, ψ_e]` with respect to the reference at t = 0.
    Error(TrackingError),
}

impl InitialPose {
    /// The inertial pose, given the reference pose at t = 0: for an error, the pose whose error
    /// coordinates (5.6) with respect to `reference` are that error.
    ///
    /// ```
    /// use control::trajectory::Pose;
    /// use control::uav::TrackingError;
    /// use laws::study::InitialPose;
    /// let reference = Pose::new(10.0, 5.0, 0.3);
    /// let e = TrackingError { x_e: 2.0, y_e: -1.0, heading_e: 0.4 };
    /// let pose = InitialPose::Error(e).pose(&reference);
    /// let back = TrackingError::new(&pose, &reference);
    /// assert!((back.x_e - 2.0).abs() < 1e-12 && (back.y_e + 1.0).abs() < 1e-12 && (back.heading_e - 0.4).abs() < 1e-12);
    /// ```
    pub fn pose(&self, reference: &Pose) -> Pose {
        match *self {
            InitialPose::Pose(p) => p,
            InitialPose::Error(e) => {
                let heading = reference.heading - e.heading_e;
                let (s, c) = heading.sin_cos();
                Pose::new(
                    reference.x - (c * e.x_e - s * e.y_e),
                    reference.y - (s * e.x_e + c * e.y_e),
                    heading,
                )
            }
        }
    }
}

impl Initial {
    /// The pose at t = 0 the keys give.
    pub fn initial_pose(&self) -> InitialPose {
        match (&self.pose, &self.error) {
            (Some(p), _) => {
                let [x, y, h] = p.get();
                InitialPose::Pose(Pose::new(x, y, h))
            }
            (None, Some(e)) => {
                let [x_e, y_e, heading_e] = e.get();
                InitialPose::Error(TrackingError {
                    x_e,
                    y_e,
                    heading_e,
                })
            }
            (None, None) => InitialPose::Error(TrackingError::default()),
        }
    }

    /// Refuses `pose` with `error`, and fills in the default error 0.
    pub(crate) fn resolve_pose(&self, src: &Source) -> Result<Self, ScenarioError> {
        if let (Some(_), Some(e)) = (&self.pose, &self.error) {
            return Err(src.error(
                e.span(),
                "[initial] has both `pose` and `error`: give one of them",
            ));
        }
        let mut out = self.clone();
        if out.pose.is_none() {
            out.error
                .get_or_insert_with(|| At::unwritten(Numbers::of([0.0; 3])));
        }
        Ok(out)
    }
}

/// `[*.noise]`: white Gaussian noise on the measured pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Noise {
    /// The standard deviation of the noise on x and y, in metres.
    #[serde(default)]
    pub position: NonNegative,
    /// The standard deviation of the noise on the heading, in radians.
    #[serde(default)]
    pub heading: NonNegative,
}

impl Noise {
    /// The noise model.
    pub fn model(&self) -> PoseNoise {
        PoseNoise {
            position_std_m: self.position.get(),
            heading_std_rad: self.heading.get(),
        }
    }
}

/// A case or sweep name: non-empty, letters, digits, `-` and `_` only, unique among `seen`.
pub(crate) fn name(
    src: &Source,
    v: &At<String>,
    seen: &[&str],
    what: &str,
) -> Result<(), ScenarioError> {
    let text: &str = v;
    let fine = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_'));
    if !fine {
        return Err(src.error(
            v.span(),
            format!("name = {text:?} is not usable: expected letters, digits, '-' or '_' only (it labels {what} in the summary and the plots)"),
        ));
    }
    if seen.contains(&text) {
        return Err(src.error(
            v.span(),
            format!("name = {text:?} is used twice: give every {what} its own name"),
        ));
    }
    Ok(())
}

/// A control period: a whole number of ticks, at most the run; default one tick.
pub(crate) fn control_period(
    src: &Source,
    v: Option<&At<Positive>>,
    run: &Run,
) -> Result<At<Positive>, ScenarioError> {
    let Some(v) = v else {
        return Ok(At::unwritten(Positive::known(run.dt())));
    };
    let p = v.get();
    let why = "the controller updates on ticks and holds its command in between";
    check::whole_ticks(src, v.span(), p, run.dt(), why)?;
    if p > run.duration() {
        return Err(src.error(
            v.span(),
            format!(
                "control_period = {p} s is longer than the run ({} s): expected a period ≤ duration",
                run.duration()
            ),
        ));
    }
    Ok(*v)
}

/// A disturbance table must be used by some case, and a case that asks for one needs it:
/// `users` says, per case, whether it uses the table and where its flag is written.
pub(crate) fn check_used(
    src: &Source,
    table: Option<Range<usize>>,
    users: &[(bool, Range<usize>)],
    key: &str,
    table_name: &str,
) -> Result<(), ScenarioError> {
    match (table, users.iter().find(|(used, _)| *used)) {
        (Some(span), None) => Err(src.error(
            span,
            format!("[{table_name}] is given but no case uses it: add {key} = true to the cases that should see it, or remove the table"),
        )),
        (None, Some((_, span))) => Err(src.error(
            span.clone(),
            format!("{key} = true needs the table [{table_name}]: add it, or drop {key} = true"),
        )),
        _ => Ok(()),
    }
}

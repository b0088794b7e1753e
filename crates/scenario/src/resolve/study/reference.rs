//! `[study.*.reference]`: the reference trajectory of the tracking studies, (5.5)/(5.46).

use control::trajectory::{
    Pose, ReferenceEnvelope, Trajectory, TrajectoryError, TurnRadius, WaypointPlan,
};

use super::points;
use crate::error::{ScenarioError, Source};
use crate::raw::{NumberOr, OneOrList, RawReference, Rows, S};
use crate::resolve::check;
use crate::study_model::{PathSpec, ReferencePath};

/// `[study.*.reference]`, built and checked against `envelope` (5.5)/(5.47).
pub(crate) fn reference(
    src: &Source,
    owner: &S<impl Sized>,
    raw: Option<&S<RawReference>>,
    table: &str,
    envelope: &ReferenceEnvelope,
) -> Result<ReferencePath, ScenarioError> {
    let Some(raw) = raw else {
        return Err(src.error(
            owner.span(),
            format!("missing table [{table}.reference]: give the reference as waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with pieces = [[v, ω, duration], …]"),
        ));
    };
    let r = raw.get_ref();
    let threats = match &r.threats {
        Some(t) => points(src, t, "threats", 0)?,
        None => Vec::new(),
    };
    let (spec, trajectory) = match (&r.waypoints, &r.pieces) {
        (Some(_), Some(p)) => {
            return Err(src.error(
                p.span(),
                "the reference has both `waypoints` and `pieces`: give one of them",
            ));
        }
        (None, None) => {
            return Err(src.error(
                raw.span(),
                "the reference has neither `waypoints` nor `pieces`: give waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with pieces = [[v, ω, duration], …]",
            ));
        }
        (Some(w), None) => waypoint_reference(src, r, w, envelope)?,
        (None, Some(p)) => piece_reference(src, r, p, envelope)?,
    };
    Ok(ReferencePath {
        spec,
        threats,
        trajectory,
    })
}

fn waypoint_reference(
    src: &Source,
    r: &RawReference,
    w: &Rows<2>,
    envelope: &ReferenceEnvelope,
) -> Result<(PathSpec, Trajectory), ScenarioError> {
    if let Some(s) = &r.start {
        return Err(src.error(
            s.span(),
            "`start` belongs to `pieces`; a waypoint reference starts at its first waypoint, heading for the second",
        ));
    }
    let waypoints = points(src, w, "waypoints", 2)?;
    let Some(speeds_raw) = &r.speeds else {
        return Err(src.error(
            w.span(),
            "missing key `speeds` next to `waypoints`: give the speed of every leg in m/s, or one speed for all",
        ));
    };
    let leg_speeds = match speeds_raw.get_ref() {
        OneOrList::One(x) => vec![x.get()],
        OneOrList::List(xs) => xs.iter().map(|x| x.get_ref().get()).collect(),
    };
    let turn_radius = match r.turn_radius.as_ref().map(|v| (v.get_ref(), v.span())) {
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
        | TrajectoryError::SpeedOutsideEnvelope { .. } => speeds_raw.span(),
        TrajectoryError::TurnRadiusTooSmall { .. } => r
            .turn_radius
            .as_ref()
            .map_or_else(|| w.span(), |t| t.span()),
        _ => w.span(),
    };
    let trajectory = Trajectory::from_waypoints(&plan, envelope)
        .map_err(|e| src.error(span(&e), describe(&e, envelope)))?;
    Ok((PathSpec::Waypoints(plan), trajectory))
}

fn piece_reference(
    src: &Source,
    r: &RawReference,
    p: &Rows<3>,
    envelope: &ReferenceEnvelope,
) -> Result<(PathSpec, Trajectory), ScenarioError> {
    for (key, v) in [
        ("speeds", r.speeds.as_ref().map(|s| s.span())),
        ("turn_radius", r.turn_radius.as_ref().map(|s| s.span())),
    ] {
        if let Some(span) = v {
            return Err(src.error(
                span,
                format!(
                    "`{key}` belongs to `waypoints`; each piece gives its own [v, ω, duration]"
                ),
            ));
        }
    }
    let start = r.start.as_ref().map_or_else(Pose::default, |s| {
        let [x, y, h] = s.get_ref().get();
        Pose::new(x, y, h)
    });
    if p.get_ref().is_empty() {
        return Err(src.error(
            p.span(),
            "pieces = [] has no piece: give at least one [v, ω, duration]",
        ));
    }
    let pieces: Vec<[f64; 3]> = p.get_ref().iter().map(|row| row.get_ref().get()).collect();
    let tuples: Vec<(f64, f64, f64)> = pieces.iter().map(|q| (q[0], q[1], q[2])).collect();
    let piece_span = |index: usize| {
        p.get_ref()
            .get(index)
            .map_or_else(|| p.span(), |q| q.span())
    };
    let trajectory = Trajectory::from_pieces(start, &tuples)
        .and_then(|t| t.check_inside(envelope).map(|()| t))
        .map_err(|e| {
            let span = match &e {
                TrajectoryError::BadSegment { index, .. }
                | TrajectoryError::OutsideEnvelope { index, .. } => piece_span(*index),
                _ => p.span(),
            };
            src.error(span, describe(&e, envelope))
        })?;
    Ok((PathSpec::Pieces { start, pieces }, trajectory))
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

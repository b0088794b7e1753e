//! A waypoint trajectory generator: straight legs joined by circular fillets, inside (5.5)/(5.47).
//!
//! This plays the role of the dissertation's trajectory smoother (Fig. 5.1's DTS, Fig. 5.10's
//! real-time trajectory generator) in its simplest form: the reference flies from waypoint to
//! waypoint on straight lines at the leg's speed and turns at each interior waypoint on a
//! circular arc tangent to both legs. The arc radius is the smallest one the envelope allows
//! (`v/ω_high`, or `v/|ω_low|` for a right turn) unless a larger fixed radius is asked for, so
//! `ω_r` jumps between 0 and `±v/R` at the tangent points: piecewise continuous, as Sec. 5.2
//! allows.

use super::{Pose, ReferenceEnvelope, Trajectory};

/// How the fillet radius at each corner is chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TurnRadius {
    /// The tightest turn the envelope allows at the incoming leg's speed (`|ω_r|` at its bound).
    FromLimits,
    /// A fixed radius (m); must be at least the envelope's minimum at every corner.
    Fixed {
        /// Radius of every fillet (m).
        radius_m: f64,
    },
}

/// Waypoints, per-leg speeds and the turn rule of a waypoint trajectory.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaypointPlan {
    /// Positions `[x, y]` (m), at least two; consecutive ones distinct.
    pub waypoints: Vec<[f64; 2]>,
    /// Speed of each leg (m/s): one per leg (`waypoints.len() − 1`), or a single value for all.
    /// The fillet at waypoint `i` is flown at the speed of the leg that arrives there.
    pub leg_speeds: Vec<f64>,
    /// Fillet radius rule.
    pub turn_radius: TurnRadius,
}

/// Why waypoints could not be turned into a reference inside the limits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// A trajectory needs at least one segment.
    #[error("a trajectory needs at least one segment; give at least one (v, ω, duration) piece")]
    NoSegments,
    /// A piece with a non-finite value or a non-positive duration.
    #[error(
        "segment {index} has v = {v}, ω = {omega}, duration = {duration_s} s; all must be finite and the duration > 0"
    )]
    BadSegment {
        /// Index of the piece (0-based).
        index: usize,
        /// Its speed.
        v: f64,
        /// Its turn rate.
        omega: f64,
        /// Its duration.
        duration_s: f64,
    },
    /// Fewer than two waypoints.
    #[error("{given} waypoint(s) given; a waypoint trajectory needs at least 2")]
    TooFewWaypoints {
        /// How many were given.
        given: usize,
    },
    /// A waypoint with a non-finite coordinate.
    #[error("waypoint {index} has a non-finite coordinate; give finite x and y in metres")]
    NonFiniteWaypoint {
        /// Index (0-based).
        index: usize,
    },
    /// Two consecutive waypoints coincide, so the leg between them has no direction.
    #[error("waypoints {index} and {} coincide; remove one of them", index + 1)]
    RepeatedWaypoint {
        /// Index of the first of the two (0-based).
        index: usize,
    },
    /// The number of leg speeds is neither 1 nor the number of legs.
    #[error("{speeds} leg speed(s) given for {legs} leg(s); give one speed, or one per leg")]
    SpeedCountMismatch {
        /// Number of legs.
        legs: usize,
        /// Number of speeds given.
        speeds: usize,
    },
    /// A leg speed outside the reference envelope (5.5)/(5.47).
    #[error(
        "leg {leg} has speed {speed} m/s outside the reference range [{low}, {high}] m/s of (5.5)/(5.47); choose a speed inside it"
    )]
    SpeedOutsideEnvelope {
        /// Leg index (0-based).
        leg: usize,
        /// The speed asked for.
        speed: f64,
        /// Lowest admissible reference speed.
        low: f64,
        /// Highest admissible reference speed.
        high: f64,
    },
    /// A fixed turn radius smaller than the envelope allows at that corner's speed.
    #[error(
        "the turn at waypoint {waypoint} needs radius ≥ {min_radius_m:.3} m at its speed, but {radius_m} m was asked for; use a larger radius or TurnRadius::FromLimits"
    )]
    TurnRadiusTooSmall {
        /// Waypoint index (0-based).
        waypoint: usize,
        /// Radius asked for.
        radius_m: f64,
        /// Smallest admissible radius.
        min_radius_m: f64,
    },
    /// The path doubles back on itself at a waypoint (a 180° turn cannot be filleted).
    #[error(
        "the path reverses direction at waypoint {waypoint}; a 180° turn cannot be joined by a fillet, add an intermediate waypoint"
    )]
    Reversal {
        /// Waypoint index (0-based).
        waypoint: usize,
    },
    /// The fillets at the two ends of a leg need more length than the leg has.
    #[error(
        "leg {leg} is {available_m:.3} m long but its corner fillets need {needed_m:.3} m; move the waypoints apart, soften the turns or lower the speed"
    )]
    CornerDoesNotFit {
        /// Leg index (0-based).
        leg: usize,
        /// Length the two fillets take from the leg.
        needed_m: f64,
        /// The leg's length.
        available_m: f64,
    },
    /// A segment's `(v, ω)` lies outside the envelope.
    #[error(
        "segment {index} has (v, ω) = ({v}, {omega}) outside the reference envelope {envelope:?}; slow down or turn more gently"
    )]
    OutsideEnvelope {
        /// Segment index (0-based).
        index: usize,
        /// Its speed.
        v: f64,
        /// Its turn rate.
        omega: f64,
        /// The envelope it violates.
        envelope: ReferenceEnvelope,
    },
}

/// One corner fillet: signed turn angle, turn rate, and the leg length it takes on each side.
struct Fillet {
    turn_rad: f64,
    omega: f64,
    tangent_m: f64,
}

impl Trajectory {
    /// Joins waypoints by straight legs and circular fillets inside `envelope` (5.5)/(5.47).
    ///
    /// The reference starts at the first waypoint heading for the second, and after the last
    /// waypoint continues straight on (see [`Trajectory::sample`]).
    ///
    /// ```
    /// use control::trajectory::{ReferenceEnvelope, Trajectory, TurnRadius, WaypointPlan};
    /// let env = ReferenceEnvelope { v_low: 9.5, v_high: 11.5, omega_low: -0.471, omega_high: 0.471 };
    /// let plan = WaypointPlan {
    ///     waypoints: vec![[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]],
    ///     leg_speeds: vec![10.0],
    ///     turn_radius: TurnRadius::FromLimits,
    /// };
    /// let traj = Trajectory::from_waypoints(&plan, &env).unwrap();
    /// assert_eq!(traj.segments().len(), 3); // line, left arc, line
    /// assert!(traj.check_inside(&env).is_ok());
    /// ```
    pub fn from_waypoints(
        plan: &WaypointPlan,
        envelope: &ReferenceEnvelope,
    ) -> Result<Self, TrajectoryError> {
        let points = &plan.waypoints;
        if points.len() < 2 {
            return Err(TrajectoryError::TooFewWaypoints {
                given: points.len(),
            });
        }
        if let Some(index) = points
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(TrajectoryError::NonFiniteWaypoint { index });
        }
        let legs = points.len() - 1;
        let speeds: Vec<f64> = match plan.leg_speeds.len() {
            1 => vec![plan.leg_speeds[0]; legs],
            n if n == legs => plan.leg_speeds.clone(),
            n => return Err(TrajectoryError::SpeedCountMismatch { legs, speeds: n }),
        };
        for (leg, &speed) in speeds.iter().enumerate() {
            if !(speed.is_finite() && speed >= envelope.v_low && speed <= envelope.v_high) {
                return Err(TrajectoryError::SpeedOutsideEnvelope {
                    leg,
                    speed,
                    low: envelope.v_low,
                    high: envelope.v_high,
                });
            }
        }
        let mut lengths = Vec::with_capacity(legs);
        let mut headings = Vec::with_capacity(legs);
        for (index, pair) in points.windows(2).enumerate() {
            let (dx, dy) = (pair[1][0] - pair[0][0], pair[1][1] - pair[0][1]);
            let length = dx.hypot(dy);
            if length == 0.0 {
                return Err(TrajectoryError::RepeatedWaypoint { index });
            }
            lengths.push(length);
            headings.push(dy.atan2(dx));
        }
        // Fillet at each interior waypoint i (between leg i−1 and leg i).
        let mut fillets: Vec<Option<Fillet>> = Vec::with_capacity(legs + 1);
        fillets.push(None);
        for waypoint in 1..legs {
            let turn_rad = super::wrap_angle(headings[waypoint] - headings[waypoint - 1]);
            if turn_rad.abs() > std::f64::consts::PI - 1e-9 {
                return Err(TrajectoryError::Reversal { waypoint });
            }
            if turn_rad == 0.0 {
                fillets.push(None);
                continue;
            }
            let v = speeds[waypoint - 1];
            let left = turn_rad > 0.0;
            let min_radius_m = envelope.min_turn_radius_m(v, left);
            let (radius_m, omega) = match plan.turn_radius {
                // ω exactly at its bound (computing v / (v / ω) could round past the bound).
                TurnRadius::FromLimits => (
                    min_radius_m,
                    if left {
                        envelope.omega_high
                    } else {
                        envelope.omega_low
                    },
                ),
                TurnRadius::Fixed { radius_m } => {
                    if !(radius_m.is_finite() && radius_m >= min_radius_m) {
                        return Err(TrajectoryError::TurnRadiusTooSmall {
                            waypoint,
                            radius_m,
                            min_radius_m,
                        });
                    }
                    (radius_m, v / radius_m * turn_rad.signum())
                }
            };
            let tangent_m = radius_m * (0.5 * turn_rad.abs()).tan();
            fillets.push(Some(Fillet {
                turn_rad,
                omega,
                tangent_m,
            }));
        }
        fillets.push(None);
        let tangent = |i: usize| fillets[i].as_ref().map_or(0.0, |f| f.tangent_m);
        // Build segments leg by leg: straight part, then the fillet at the leg's end.
        let mut pieces = Vec::with_capacity(2 * legs);
        for leg in 0..legs {
            let needed_m = tangent(leg) + tangent(leg + 1);
            let straight_m = lengths[leg] - needed_m;
            if straight_m < -1e-9 * lengths[leg] {
                return Err(TrajectoryError::CornerDoesNotFit {
                    leg,
                    needed_m,
                    available_m: lengths[leg],
                });
            }
            if straight_m > 1e-9 * lengths[leg] {
                pieces.push((speeds[leg], 0.0, straight_m / speeds[leg]));
            }
            if let Some(f) = &fillets[leg + 1] {
                pieces.push((speeds[leg], f.omega, f.turn_rad / f.omega));
            }
        }
        let start = Pose::new(points[0][0], points[0][1], headings[0]);
        let traj = Trajectory::from_pieces(start, &pieces)?;
        traj.check_inside(envelope)?;
        Ok(traj)
    }
}

impl WaypointPlan {
    /// A plan with one speed on every leg.
    pub fn uniform(waypoints: Vec<[f64; 2]>, speed: f64, turn_radius: TurnRadius) -> Self {
        Self {
            waypoints,
            leg_speeds: vec![speed],
            turn_radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uav_envelope() -> ReferenceEnvelope {
        ReferenceEnvelope {
            v_low: 9.5,
            v_high: 11.5,
            omega_low: -0.471,
            omega_high: 0.471,
        }
    }

    #[test]
    fn fillets_are_tangent_and_the_path_passes_near_every_corner() {
        let env = uav_envelope();
        let plan = WaypointPlan {
            waypoints: vec![
                [0.0, 0.0],
                [400.0, 0.0],
                [500.0, 300.0],
                [100.0, 400.0],
                [-100.0, 100.0],
            ],
            leg_speeds: vec![10.0, 11.0, 9.5, 10.5],
            turn_radius: TurnRadius::FromLimits,
        };
        let traj = Trajectory::from_waypoints(&plan, &env).unwrap();
        assert!(traj.check_inside(&env).is_ok());
        // Pose continuity between segments, and headings on straight legs point at the next
        // waypoint.
        let segs = traj.segments();
        for pair in segs.windows(2) {
            let end = pair[0].end();
            assert!(end.distance_to(&pair[1].start) < 1e-9);
            assert!((end.heading - pair[1].start.heading).abs() < 1e-12);
        }
        let last = segs.last().unwrap().end();
        let goal = plan.waypoints.last().unwrap();
        assert!(
            (last.x - goal[0]).abs() < 1e-6 && (last.y - goal[1]).abs() < 1e-6,
            "{last:?}"
        );
        // Each fillet's distance from its corner is R (1/cos(Δ/2) − 1) at its midpoint.
        for s in segs.iter().filter(|s| s.omega != 0.0) {
            let mid = s.pose_at(0.5 * s.duration_s);
            let r = s.v / s.omega.abs();
            let half_turn = 0.5 * (s.omega * s.duration_s).abs();
            let expected = r * (1.0 / half_turn.cos() - 1.0);
            let nearest = plan
                .waypoints
                .iter()
                .map(|w| (mid.x - w[0]).hypot(mid.y - w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!((nearest - expected).abs() < 1e-6, "{nearest} vs {expected}");
        }
    }

    #[test]
    fn turn_rates_sit_at_the_bound_for_from_limits_and_below_it_for_a_larger_radius() {
        let env = uav_envelope();
        let pts = vec![[0.0, 0.0], [300.0, 0.0], [300.0, -300.0]];
        let tight = Trajectory::from_waypoints(
            &WaypointPlan::uniform(pts.clone(), 10.0, TurnRadius::FromLimits),
            &env,
        )
        .unwrap();
        assert_eq!(tight.segments()[1].omega, env.omega_low);
        let wide = Trajectory::from_waypoints(
            &WaypointPlan::uniform(pts, 10.0, TurnRadius::Fixed { radius_m: 50.0 }),
            &env,
        )
        .unwrap();
        assert!((wide.segments()[1].omega + 0.2).abs() < 1e-12);
    }

    #[test]
    fn errors_say_what_is_wrong() {
        let env = uav_envelope();
        let run = |pts: Vec<[f64; 2]>, speeds: Vec<f64>, r: TurnRadius| {
            Trajectory::from_waypoints(
                &WaypointPlan {
                    waypoints: pts,
                    leg_speeds: speeds,
                    turn_radius: r,
                },
                &env,
            )
        };
        use TrajectoryError as E;
        let fl = TurnRadius::FromLimits;
        assert!(matches!(
            run(vec![[0.0, 0.0]], vec![10.0], fl),
            Err(E::TooFewWaypoints { given: 1 })
        ));
        assert!(matches!(
            run(vec![[0.0, 0.0], [f64::NAN, 0.0]], vec![10.0], fl),
            Err(E::NonFiniteWaypoint { index: 1 })
        ));
        assert!(matches!(
            run(vec![[0.0, 0.0], [0.0, 0.0]], vec![10.0], fl),
            Err(E::RepeatedWaypoint { index: 0 })
        ));
        assert!(matches!(
            run(
                vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
                vec![10.0, 10.0, 10.0],
                fl
            ),
            Err(E::SpeedCountMismatch { legs: 2, speeds: 3 })
        ));
        assert!(matches!(
            run(vec![[0.0, 0.0], [100.0, 0.0]], vec![12.0], fl),
            Err(E::SpeedOutsideEnvelope { leg: 0, .. })
        ));
        assert!(matches!(
            run(vec![[0.0, 0.0], [100.0, 0.0], [0.0, 0.0]], vec![10.0], fl),
            Err(E::Reversal { waypoint: 1 })
        ));
        assert!(matches!(
            run(
                vec![[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]],
                vec![10.0],
                TurnRadius::Fixed { radius_m: 5.0 }
            ),
            Err(E::TurnRadiusTooSmall { waypoint: 1, .. })
        ));
        // A right-angle turn with R ≈ 21.2 m needs 21.2 m of each leg: a 15 m leg is too short.
        let err = run(vec![[0.0, 0.0], [15.0, 0.0], [15.0, 100.0]], vec![10.0], fl).unwrap_err();
        assert!(matches!(err, E::CornerDoesNotFit { leg: 0, .. }), "{err}");
        assert!(err.to_string().contains("move the waypoints apart"));
    }

    #[test]
    fn collinear_waypoints_make_one_straight_line_without_arcs() {
        let env = uav_envelope();
        let traj = Trajectory::from_waypoints(
            &WaypointPlan::uniform(
                vec![[0.0, 0.0], [100.0, 0.0], [250.0, 0.0]],
                10.0,
                TurnRadius::FromLimits,
            ),
            &env,
        )
        .unwrap();
        assert!(traj.segments().iter().all(|s| s.omega == 0.0));
        assert!((traj.duration_s() - 25.0).abs() < 1e-12);
    }
}

//! Reference trajectories inside the input constraints (5.5)/(5.47).
//!
//! Chapter 5 assumes a trajectory generator that produces a reference
//! `(x_r, y_r, θ_r, v_r, ω_r)` satisfying the unicycle kinematics (5.5)/(5.46)
//!
//! ```text
//! ẋ_r = v_r cos θ_r,   ẏ_r = v_r sin θ_r,   θ̇_r = ω_r,
//! ```
//!
//! with `v_r`, `ω_r` only *piecewise continuous* and inside an envelope strictly inside the
//! vehicle's input limits: `v_min + ε_v ≤ v_r ≤ v_max − ε_v`, `−ω_max + ε_ω ≤ ω_r ≤ ω_max − ε_ω`.
//!
//! A [`Trajectory`] here is a sequence of [`Segment`]s, each with constant `(v_r, ω_r)` — a
//! straight line (`ω_r = 0`) or a circular arc. The pose on a segment is the *exact* solution
//! of the kinematics, so the reference pose is integrated consistently with `v_r(t)`, `ω_r(t)`
//! by construction (a test checks this against RK4). [`Trajectory::from_waypoints`] joins
//! waypoints by straight lines and circular fillets whose radius comes from the limits, and
//! reports a typed [`TrajectoryError`] when the waypoints cannot be joined inside them.

mod envelope;
mod waypoints;

pub use envelope::ReferenceEnvelope;
pub use waypoints::{TrajectoryError, TurnRadius, WaypointPlan};

/// Wraps an angle into `(−π, π]`.
///
/// ```
/// use control::trajectory::wrap_angle;
/// use std::f64::consts::PI;
/// assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
/// assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-15);
/// ```
pub fn wrap_angle(angle_rad: f64) -> f64 {
    use std::f64::consts::PI;
    let wrapped = (angle_rad + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
    }
}

/// A planar pose: position `(x, y)` in metres and heading in radians (ψ for the UAV of
/// Sec. 5.2, θ for the robot of Sec. 5.3, φ for the unicycles of Sec. 4.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// Inertial x position (m).
    pub x: f64,
    /// Inertial y position (m).
    pub y: f64,
    /// Heading (rad), measured from the x axis, counter-clockwise. Not wrapped.
    pub heading: f64,
}

impl Pose {
    /// A pose from its three components.
    ///
    /// ```
    /// let p = control::trajectory::Pose::new(1.0, 2.0, 0.5);
    /// assert_eq!((p.x, p.y, p.heading), (1.0, 2.0, 0.5));
    /// ```
    pub const fn new(x: f64, y: f64, heading: f64) -> Self {
        Self { x, y, heading }
    }

    /// The pose as the state vector `[x, y, heading]` used by the plants' RK4 steps.
    pub fn to_vector(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.x, self.y, self.heading)
    }

    /// The pose from a state vector `[x, y, heading]`.
    pub fn from_vector(v: &nalgebra::Vector3<f64>) -> Self {
        Self::new(v[0], v[1], v[2])
    }

    /// Euclidean distance between the positions of two poses (m).
    pub fn distance_to(&self, other: &Pose) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// The reference at one instant: pose `(x_r, y_r, θ_r)` and inputs `(v_r, ω_r)` of (5.5).
///
/// `dv_dt` and `domega_dt` are the (almost-everywhere) time derivatives of `v_r` and `ω_r`;
/// they are zero on the constant-input segments of this module, and are used by the nonsmooth
/// backstepping law (5.61) of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ReferenceSample {
    /// Reference pose `(x_r, y_r, θ_r)`.
    pub pose: Pose,
    /// Reference speed `v_r` (m/s).
    pub v: f64,
    /// Reference turn rate `ω_r` (rad/s).
    pub omega: f64,
    /// `dv_r/dt` where it exists (m/s²).
    pub dv_dt: f64,
    /// `dω_r/dt` where it exists (rad/s²).
    pub domega_dt: f64,
}

/// One piece of a reference: constant speed `v` and turn rate `omega` for `duration_s`
/// seconds, starting at `start`. `omega = 0` is a straight line, otherwise a circular arc of
/// radius `v/|omega|`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// Pose at the start of the segment.
    pub start: Pose,
    /// Speed on the segment (m/s).
    pub v: f64,
    /// Turn rate on the segment (rad/s).
    pub omega: f64,
    /// Duration of the segment (s), > 0.
    pub duration_s: f64,
}

impl Segment {
    /// The exact solution of the kinematics (5.5) with constant `(v, ω)` after `tau` seconds
    /// from the segment start (`tau` may exceed the duration: the motion is extrapolated).
    pub fn pose_at(&self, tau: f64) -> Pose {
        let Pose { x, y, heading } = self.start;
        let turned = self.omega * tau;
        // For |ω τ| tiny use the series of sin(a)/a and (1 − cos a)/a to avoid 0/0.
        let (sinc, cosc) = if turned.abs() < 1e-6 {
            (1.0 - turned * turned / 6.0, turned / 2.0)
        } else {
            (turned.sin() / turned, (1.0 - turned.cos()) / turned)
        };
        let distance = self.v * tau;
        let (s, c) = heading.sin_cos();
        // Chord in the body frame at the start: (d·sinc, d·cosc), rotated by the heading.
        Pose {
            x: x + distance * (c * sinc - s * cosc),
            y: y + distance * (s * sinc + c * cosc),
            heading: heading + turned,
        }
    }

    /// Pose at the end of the segment.
    pub fn end(&self) -> Pose {
        self.pose_at(self.duration_s)
    }
}

/// A piecewise-constant-input reference trajectory starting at `t = 0`.
///
/// Time before 0 is treated as 0; after the last segment the last segment's motion continues
/// (a straight line continues straight, an arc keeps circling), so a vehicle that cannot stop
/// (a UAV has `v_min > 0`) always has something to track.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    segments: Vec<Segment>,
    start_times_s: Vec<f64>,
}

impl Trajectory {
    /// A trajectory from a start pose and pieces `(v, ω, duration_s)`; each segment starts at
    /// the end pose of the previous one, so the pose is continuous and (5.5) holds exactly.
    ///
    /// ```
    /// use control::trajectory::{Pose, Trajectory};
    /// // 10 s straight at 1 m/s, then a quarter circle of radius 2 m to the left.
    /// let quarter = std::f64::consts::FRAC_PI_2;
    /// let traj = Trajectory::from_pieces(Pose::default(), &[(1.0, 0.0, 10.0), (1.0, 0.5, quarter / 0.5)])
    ///     .unwrap();
    /// let end = traj.sample(traj.duration_s()).pose;
    /// assert!((end.x - 12.0).abs() < 1e-9 && (end.y - 2.0).abs() < 1e-9);
    /// ```
    pub fn from_pieces(start: Pose, pieces: &[(f64, f64, f64)]) -> Result<Self, TrajectoryError> {
        if pieces.is_empty() {
            return Err(TrajectoryError::NoSegments);
        }
        let mut segments = Vec::with_capacity(pieces.len());
        let mut pose = start;
        for (index, &(v, omega, duration_s)) in pieces.iter().enumerate() {
            if !(v.is_finite() && omega.is_finite() && duration_s.is_finite() && duration_s > 0.0) {
                return Err(TrajectoryError::BadSegment {
                    index,
                    v,
                    omega,
                    duration_s,
                });
            }
            let segment = Segment {
                start: pose,
                v,
                omega,
                duration_s,
            };
            pose = segment.end();
            segments.push(segment);
        }
        Ok(Self::from_segments(segments))
    }

    /// A circle of constant speed `v` and turn rate `omega` from `start`, lasting `duration_s`
    /// (and continuing after it).
    pub fn constant(
        start: Pose,
        v: f64,
        omega: f64,
        duration_s: f64,
    ) -> Result<Self, TrajectoryError> {
        Self::from_pieces(start, &[(v, omega, duration_s)])
    }

    fn from_segments(segments: Vec<Segment>) -> Self {
        let mut start_times_s = Vec::with_capacity(segments.len());
        let mut t = 0.0;
        for s in &segments {
            start_times_s.push(t);
            t += s.duration_s;
        }
        Self {
            segments,
            start_times_s,
        }
    }

    /// The segments, in time order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Total duration of the segments (s).
    pub fn duration_s(&self) -> f64 {
        match (self.start_times_s.last(), self.segments.last()) {
            (Some(t), Some(s)) => t + s.duration_s,
            _ => 0.0,
        }
    }

    /// The reference at time `t_s`. At a segment boundary the later segment's inputs are
    /// returned (the inputs are right-continuous).
    pub fn sample(&self, t_s: f64) -> ReferenceSample {
        let t = t_s.max(0.0);
        // Index of the last segment starting at or before t (segments is never empty).
        let index = self
            .start_times_s
            .partition_point(|&start| start <= t)
            .saturating_sub(1);
        let segment = &self.segments[index];
        ReferenceSample {
            pose: segment.pose_at(t - self.start_times_s[index]),
            v: segment.v,
            omega: segment.omega,
            dv_dt: 0.0,
            domega_dt: 0.0,
        }
    }

    /// Checks every segment's `(v_r, ω_r)` against an envelope (5.5)/(5.47).
    pub fn check_inside(&self, envelope: &ReferenceEnvelope) -> Result<(), TrajectoryError> {
        for (index, s) in self.segments.iter().enumerate() {
            if !envelope.contains(s.v, s.omega) {
                return Err(TrajectoryError::OutsideEnvelope {
                    index,
                    v: s.v,
                    omega: s.omega,
                    envelope: *envelope,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;
    use nalgebra::Vector3;

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        use std::f64::consts::PI;
        for k in -20..=20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(
                ((a - w) / (2.0 * PI)).fract().abs() < 1e-9
                    || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-9
            );
        }
        assert_eq!(wrap_angle(-PI), PI);
    }

    #[test]
    fn segment_pose_is_the_exact_solution_of_the_kinematics() {
        // Integrate (5.5) with RK4 and compare with the closed form, for a line and an arc.
        for &(v, omega) in &[(2.0, 0.0), (1.5, 0.3), (1.0, -1.2)] {
            let seg = Segment {
                start: Pose::new(1.0, -2.0, 0.4),
                v,
                omega,
                duration_s: 10.0,
            };
            let mut x = seg.start.to_vector();
            let h = 0.01;
            for k in 0..1000 {
                x = rk4_step(
                    |_, s| Vector3::new(v * s[2].cos(), v * s[2].sin(), omega),
                    k as f64 * h,
                    &x,
                    h,
                );
            }
            let exact = seg.end();
            assert!(
                (x[0] - exact.x).abs() < 1e-8 && (x[1] - exact.y).abs() < 1e-8,
                "{v} {omega}"
            );
            assert!((x[2] - exact.heading).abs() < 1e-12);
        }
    }

    #[test]
    fn sampled_pose_is_continuous_and_consistent_with_sampled_inputs() {
        // RK4 of the kinematics driven by the *sampled* v_r(t), ω_r(t) reproduces the sampled
        // pose: the reference satisfies (5.5) with piecewise-continuous inputs.
        let traj = Trajectory::from_pieces(
            Pose::new(0.0, 0.0, 0.0),
            &[
                (10.0, 0.0, 3.0),
                (10.0, 0.4, 2.5),
                (11.0, -0.3, 4.0),
                (9.5, 0.0, 2.0),
            ],
        )
        .unwrap();
        let h = 0.005;
        let mut x = traj.sample(0.0).pose.to_vector();
        let steps = (traj.duration_s() / h).round() as usize;
        for k in 0..steps {
            let t = k as f64 * h;
            // Inputs are constant within each segment; steps align with the boundaries.
            let r = traj.sample(t + 0.5 * h);
            x = rk4_step(
                |_, s| Vector3::new(r.v * s[2].cos(), r.v * s[2].sin(), r.omega),
                t,
                &x,
                h,
            );
        }
        let end = traj.sample(traj.duration_s()).pose;
        assert!(
            (x[0] - end.x).abs() < 1e-6
                && (x[1] - end.y).abs() < 1e-6
                && (x[2] - end.heading).abs() < 1e-9
        );
        // Continuity at boundaries.
        let mut t = 0.0;
        for s in traj.segments() {
            t += s.duration_s;
            let before = traj.sample(t - 1e-9).pose;
            let after = traj.sample(t).pose;
            assert!(before.distance_to(&after) < 1e-6);
        }
    }

    #[test]
    fn sample_after_the_end_extrapolates_the_last_segment() {
        let traj = Trajectory::constant(Pose::default(), 2.0, 0.0, 5.0).unwrap();
        let r = traj.sample(7.0);
        assert!((r.pose.x - 14.0).abs() < 1e-12 && r.v == 2.0);
        assert_eq!(traj.sample(-1.0).pose, Pose::default());
    }

    #[test]
    fn bad_pieces_are_rejected() {
        assert!(matches!(
            Trajectory::from_pieces(Pose::default(), &[]),
            Err(TrajectoryError::NoSegments)
        ));
        assert!(matches!(
            Trajectory::from_pieces(Pose::default(), &[(1.0, 0.0, 0.0)]),
            Err(TrajectoryError::BadSegment { index: 0, .. })
        ));
        assert!(matches!(
            Trajectory::from_pieces(Pose::default(), &[(1.0, 0.0, 1.0), (f64::NAN, 0.0, 1.0)]),
            Err(TrajectoryError::BadSegment { index: 1, .. })
        ));
    }

    #[test]
    fn check_inside_names_the_offending_segment() {
        let env = ReferenceEnvelope {
            v_low: 9.5,
            v_high: 11.5,
            omega_low: -0.471,
            omega_high: 0.471,
        };
        let ok = Trajectory::from_pieces(Pose::default(), &[(10.0, 0.0, 1.0), (11.5, 0.471, 1.0)])
            .unwrap();
        assert!(ok.check_inside(&env).is_ok());
        let bad = Trajectory::from_pieces(Pose::default(), &[(10.0, 0.0, 1.0), (10.0, 0.6, 1.0)])
            .unwrap();
        assert!(matches!(
            bad.check_inside(&env),
            Err(TrajectoryError::OutsideEnvelope { index: 1, .. })
        ));
    }
}

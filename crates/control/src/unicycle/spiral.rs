//! The spiral formation of Sec. 4.3.3.

use nalgebra::Vector2;

/// Two robots whose desired off-axis points are `separation_m` apart on a line through the
/// virtual centre `(x_h0, y_h0) = (0, s)`, the line rotating counter-clockwise by `ω₀ s`:
///
/// ```text
/// z₁^d(s) = ( r cos ω₀s, s + r sin ω₀s),   z₂^d(s) = (−r cos ω₀s, s − r sin ω₀s),   r = separation/2.
/// ```
///
/// The text gives the separation (10 m) but not `ω₀`; `omega0_rad` is the rotation per unit
/// of `s` (rad). With [`DistanceChanges`] the separation is commanded to vary along the
/// maneuver, as in the text's hardware test (Sec. 4.3.3, Fig. 4.16): `separation` is then a
/// function d(s) of the formation parameter, and so is r = d(s)/2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpiralFormation {
    /// Desired distance between the two robots (m) at the start; 10 in the text.
    pub separation_m: f64,
    /// `ω₀`: rotation of the line per unit of `s` (rad).
    pub omega0_rad: f64,
    /// Changes of the desired distance along `s` (none: constant).
    pub changes: DistanceChanges,
}

/// The most distance changes a formation holds.
pub const MAX_DISTANCE_CHANGES: usize = 8;

/// One commanded change of the desired distance: from whatever it is at `from_s` to `to_m` at
/// `until_s`, along the smooth step (1 − cos πu)/2 of u = (s − from_s)/(until_s − from_s), so
/// that d(s) and d'(s) are continuous.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DistanceChange {
    /// Where the change starts (s).
    pub from_s: f64,
    /// Where it ends (s), > `from_s`.
    pub until_s: f64,
    /// The distance after it (m), > 0.
    pub to_m: f64,
}

/// Up to [`MAX_DISTANCE_CHANGES`] changes, in order and not overlapping.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct DistanceChanges {
    changes: [DistanceChange; MAX_DISTANCE_CHANGES],
    len: usize,
}

impl DistanceChanges {
    /// No change: a constant distance.
    pub const NONE: Self = Self {
        changes: [DistanceChange {
            from_s: 0.0,
            until_s: 0.0,
            to_m: 0.0,
        }; MAX_DISTANCE_CHANGES],
        len: 0,
    };

    /// `changes`, if there are at most [`MAX_DISTANCE_CHANGES`], each with `from_s < until_s`
    /// and `to_m > 0`, each starting no earlier than the previous one ends; `None` otherwise.
    pub fn new(changes: &[DistanceChange]) -> Option<Self> {
        if changes.len() > MAX_DISTANCE_CHANGES {
            return None;
        }
        let valid = changes.iter().all(|c| c.from_s < c.until_s && c.to_m > 0.0)
            && changes.windows(2).all(|w| w[1].from_s >= w[0].until_s);
        let mut out = Self::NONE;
        out.changes[..changes.len()].copy_from_slice(changes);
        out.len = changes.len();
        valid.then_some(out)
    }

    /// The changes, in order.
    pub fn as_slice(&self) -> &[DistanceChange] {
        &self.changes[..self.len]
    }

    /// `(d(s), d'(s))` from `start_m` at the first change's start.
    fn at(&self, start_m: f64, s: f64) -> (f64, f64) {
        let mut d = start_m;
        for c in self.as_slice() {
            if s >= c.until_s {
                d = c.to_m;
            } else if s > c.from_s {
                let span = c.until_s - c.from_s;
                let u = (s - c.from_s) / span;
                let pi = std::f64::consts::PI;
                let blend = 0.5 * (1.0 - (pi * u).cos());
                let slope = 0.5 * pi * (pi * u).sin() / span;
                return (d + (c.to_m - d) * blend, (c.to_m - d) * slope);
            } else {
                break;
            }
        }
        (d, 0.0)
    }
}

impl SpiralFormation {
    /// Number of robots in the formation.
    pub const ROBOTS: usize = 2;

    /// The text's formation (10 m apart) with rotation `omega0_rad` per unit `s`.
    ///
    /// ```
    /// use control::unicycle::SpiralFormation;
    /// let f = SpiralFormation::dissertation(1.0);
    /// let (a, b) = (f.desired(0, 0.0), f.desired(1, 0.0));
    /// assert!(((a - b).norm() - 10.0).abs() < 1e-12);
    /// ```
    pub const fn dissertation(omega0_rad: f64) -> Self {
        Self {
            separation_m: 10.0,
            omega0_rad,
            changes: DistanceChanges::NONE,
        }
    }

    /// The desired distance d(s) between the robots (m).
    pub fn distance(&self, s: f64) -> f64 {
        self.changes.at(self.separation_m, s).0
    }

    /// The virtual centre `x₀(s) = (0, s)`.
    pub fn virtual_center(&self, s: f64) -> Vector2<f64> {
        Vector2::new(0.0, s)
    }

    /// `∂x₀/∂s = (0, 1)`, so `‖∂x₀/∂s‖ = 1` in (4.30).
    pub fn d_virtual_center_ds(&self, _s: f64) -> Vector2<f64> {
        Vector2::new(0.0, 1.0)
    }

    /// The sign of robot `robot`'s offset from the centre: +1 for robot 1 (index 0), −1 for
    /// robot 2 (index 1).
    fn side(robot: usize) -> f64 {
        assert!(
            robot < Self::ROBOTS,
            "the spiral formation has robots 0 and 1, not {robot}"
        );
        if robot == 0 { 1.0 } else { -1.0 }
    }

    /// `z_i^d(s)` for robot index `robot` (0 or 1).
    pub fn desired(&self, robot: usize, s: f64) -> Vector2<f64> {
        let r = 0.5 * self.distance(s) * Self::side(robot);
        let a = self.omega0_rad * s;
        self.virtual_center(s) + Vector2::new(r * a.cos(), r * a.sin())
    }

    /// `∂z_i^d/∂s` for robot index `robot` (0 or 1).
    pub fn d_desired_ds(&self, robot: usize, s: f64) -> Vector2<f64> {
        let (d, d_prime) = self.changes.at(self.separation_m, s);
        let (r, r_prime) = (
            0.5 * d * Self::side(robot),
            0.5 * d_prime * Self::side(robot),
        );
        let a = self.omega0_rad * s;
        let (sin, cos) = a.sin_cos();
        self.d_virtual_center_ds(s)
            + Vector2::new(
                r_prime * cos - r * self.omega0_rad * sin,
                r_prime * sin + r * self.omega0_rad * cos,
            )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_commanded_distance_change_is_smooth_and_its_derivative_exact() {
        let changes = [
            DistanceChange {
                from_s: 0.5,
                until_s: 1.5,
                to_m: 1.6,
            },
            DistanceChange {
                from_s: 2.0,
                until_s: 2.5,
                to_m: 0.8,
            },
        ];
        let f = SpiralFormation {
            separation_m: 1.0,
            omega0_rad: 1.0,
            changes: DistanceChanges::new(&changes).expect("valid"),
        };
        assert_eq!(f.distance(0.2), 1.0);
        assert!((f.distance(1.0) - 1.3).abs() < 1e-12, "half way");
        assert_eq!(f.distance(1.7), 1.6);
        assert_eq!(f.distance(3.0), 0.8);
        for robot in 0..2 {
            for &s in &[0.3, 0.7, 1.0, 1.49, 2.2, 2.6] {
                let h = 1e-6;
                let fd = (f.desired(robot, s + h) - f.desired(robot, s - h)) / (2.0 * h);
                assert!((fd - f.d_desired_ds(robot, s)).norm() < 1e-7, "s = {s}");
                assert!(((f.desired(0, s) - f.desired(1, s)).norm() - f.distance(s)).abs() < 1e-12);
            }
        }
        let overlapping = [changes[1], changes[0]];
        assert!(DistanceChanges::new(&overlapping).is_none());
        assert!(
            DistanceChanges::new(&[DistanceChange {
                to_m: 0.0,
                ..changes[0]
            }])
            .is_none()
        );
    }

    #[test]
    fn desired_states_by_hand_and_their_derivative() {
        let f = SpiralFormation::dissertation(0.5);
        // s = π: ω₀ s = π/2 ⇒ z₁ = (0, π + 5), z₂ = (0, π − 5).
        let s = std::f64::consts::PI;
        assert!((f.desired(0, s) - Vector2::new(0.0, s + 5.0)).norm() < 1e-12);
        assert!((f.desired(1, s) - Vector2::new(0.0, s - 5.0)).norm() < 1e-12);
        for robot in 0..2 {
            for &s in &[0.0, 1.3, 4.0] {
                let h = 1e-6;
                let fd = (f.desired(robot, s + h) - f.desired(robot, s - h)) / (2.0 * h);
                assert!((fd - f.d_desired_ds(robot, s)).norm() < 1e-8);
                // The centre is the midpoint, the distance is 10 m.
                let mid = (f.desired(0, s) + f.desired(1, s)) * 0.5;
                assert!((mid - f.virtual_center(s)).norm() < 1e-12);
                assert!(((f.desired(0, s) - f.desired(1, s)).norm() - 10.0).abs() < 1e-12);
            }
        }
    }
}

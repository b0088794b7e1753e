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
/// of `s` (rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpiralFormation {
    /// Desired distance between the two robots (m); 10 in the text.
    pub separation_m: f64,
    /// `ω₀`: rotation of the line per unit of `s` (rad).
    pub omega0_rad: f64,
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
        }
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
        let r = 0.5 * self.separation_m * Self::side(robot);
        let a = self.omega0_rad * s;
        self.virtual_center(s) + Vector2::new(r * a.cos(), r * a.sin())
    }

    /// `∂z_i^d/∂s` for robot index `robot` (0 or 1).
    pub fn d_desired_ds(&self, robot: usize, s: f64) -> Vector2<f64> {
        let r = 0.5 * self.separation_m * Self::side(robot);
        let a = self.omega0_rad * s;
        self.d_virtual_center_ds(s)
            + Vector2::new(
                -r * self.omega0_rad * a.sin(),
                r * self.omega0_rad * a.cos(),
            )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

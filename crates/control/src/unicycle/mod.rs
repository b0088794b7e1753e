//! Unicycle robots and the off-axis-point linearisation of Sec. 4.3.3, the spiral formation
//! of that section, and its satisficing closed loop.
//!
//! The kinematics `ẋ = v cos φ`, `ẏ = v sin φ`, `φ̇ = ω` are [`crate::uav::kinematics`] (the
//! same equations as (5.3)/(5.43)). The point `(x_h, y_h) = (x + L cos φ, y + L sin φ)` a
//! distance `L` ahead of the wheel axis moves as `(ẋ_h, ẏ_h) = R(φ) (v, Lω)`; commanding
//! `(v, Lω) = R(−φ) u` makes it a single integrator `ż_h = u`, i.e. `f = 0`, `g = I` in (4.20).
//! The price is that the heading `φ` is no longer controlled.
//!
//! | item | dissertation |
//! |---|---|
//! | [`off_axis_point`], [`off_axis_velocity`], [`linearising_inputs`] | Sec. 4.3.3, the output dynamics and `(v, Lω) = R(−φ) u` |
//! | [`SpiralFormation`] | the two-robot spiral: centre `(0, s)`, separation 10 m, rotation `ω₀ s` |
//! | [`SatisficingTracker`] | one robot's robustly satisficing control (4.31) with `V_i = ½‖z_i − z_i^d(s)‖²`, `l_i = σ(V_i)` |
//! | [`SpiralClosedLoop`] | the two-robot example with the parameter law (4.30) |
//! | [`SatisficingAgent`] | one robot of it with its own copy of `s`, for a distributed run: (4.29) summed over what it hears |

mod satisficing_agent;
mod spiral;
mod spiral_loop;
mod tracker;

pub use satisficing_agent::{SATISFICING_STATE_LEN, SatisficingAgent, summed_terms};
pub use spiral::{DistanceChange, DistanceChanges, MAX_DISTANCE_CHANGES, SpiralFormation};
pub use spiral_loop::{SpiralClosedLoop, SpiralStep, example_constants};
pub use tracker::{SatisficingTracker, TrackerOutput};

use crate::trajectory::Pose;
use crate::uav::VelocityCommand;
use nalgebra::{Matrix2, Vector2};

/// The rotation matrix `R(φ)`.
pub fn rotation(angle_rad: f64) -> Matrix2<f64> {
    let (s, c) = angle_rad.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// The off-axis point `z_h = (x + L cos φ, y + L sin φ)` (Sec. 4.3.3).
///
/// ```
/// use control::trajectory::Pose;
/// let z = control::unicycle::off_axis_point(&Pose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2), 0.5);
/// assert!((z.x - 1.0).abs() < 1e-12 && (z.y - 2.5).abs() < 1e-12);
/// ```
pub fn off_axis_point(pose: &Pose, offset_m: f64) -> Vector2<f64> {
    Vector2::new(
        pose.x + offset_m * pose.heading.cos(),
        pose.y + offset_m * pose.heading.sin(),
    )
}

/// The output dynamics `(ẋ_h, ẏ_h) = R(φ) (v, L ω)`.
pub fn off_axis_velocity(pose: &Pose, offset_m: f64, command: VelocityCommand) -> Vector2<f64> {
    rotation(pose.heading) * Vector2::new(command.v, offset_m * command.omega)
}

/// The linearising inputs `(v, Lω) = R(−φ) u`, returned as `(v, ω)`; `offset_m = L > 0`.
///
/// ```
/// use control::trajectory::Pose;
/// use control::unicycle::{linearising_inputs, off_axis_velocity};
/// use nalgebra::Vector2;
/// let pose = Pose::new(0.0, 0.0, 0.7);
/// let u = Vector2::new(0.3, -0.2);
/// let cmd = linearising_inputs(&pose, 0.1, &u);
/// assert!((off_axis_velocity(&pose, 0.1, cmd) - u).norm() < 1e-12); // ż_h = u
/// ```
pub fn linearising_inputs(pose: &Pose, offset_m: f64, u: &Vector2<f64>) -> VelocityCommand {
    let body = rotation(-pose.heading) * u;
    VelocityCommand {
        v: body.x,
        omega: body.y / offset_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uav::step_kinematics;

    #[test]
    fn off_axis_point_moves_as_commanded_by_finite_differences() {
        let pose = Pose::new(1.0, -1.0, 2.0);
        let l = 0.25;
        let u = Vector2::new(-0.4, 0.9);
        let cmd = linearising_inputs(&pose, l, &u);
        let h = 1e-6;
        let fd =
            (off_axis_point(&step_kinematics(&pose, cmd, h), l) - off_axis_point(&pose, l)) / h;
        assert!((fd - u).norm() < 1e-5, "{fd}");
        // By hand at φ = 0: v = u_x, ω = u_y / L.
        let c = linearising_inputs(&Pose::default(), 0.5, &Vector2::new(2.0, 1.0));
        assert!((c.v - 2.0).abs() < 1e-15 && (c.omega - 2.0).abs() < 1e-15);
    }
}

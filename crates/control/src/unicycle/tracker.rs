//! One unicycle's robustly satisficing formation controller (4.31), Sec. 4.3.3.

use super::{linearising_inputs, off_axis_point};
use crate::satisficing::{
    ClassK, ControlWeight, FormationTerms, RobustSelection, SatisficingError, SatisficingPoint,
};
use crate::trajectory::Pose;
use crate::uav::VelocityCommand;
use nalgebra::{Matrix2, Vector2};

/// The controller of one robot in the formation: on the off-axis point `z_i` (`f_i = 0`,
/// `g_i = I`), the pointwise CLF `V_i = ½‖z_i − z_i^d(s)‖²`, the state cost `l_i = σ_i(V_i)`
/// and a robustly satisficing selection (4.31); the control `u_i` is turned into `(v_i, ω_i)`
/// by `(v, Lω) = R(−φ) u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SatisficingTracker {
    /// Off-axis distance `L` (m), > 0.
    pub offset_m: f64,
    /// `β_i` in the formation measure (4.29); the text's `F = 2 Σ V_i` has `β_i = 2`.
    pub beta: f64,
    /// `σ_i` of `l_i = σ_i(V_i)`; the text uses `V_i²`.
    pub cost: ClassK,
    /// `b_i = b̲_i + κ`, `ν_i = −c·(…)/‖…‖`.
    pub selection: RobustSelection,
    /// `R_i`.
    pub weight: ControlWeight<2>,
}

/// What one update of a [`SatisficingTracker`] computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerOutput {
    /// The off-axis point `z_i`.
    pub z: Vector2<f64>,
    /// `z_i − z_i^d(s)`.
    pub error: Vector2<f64>,
    /// `V_i`.
    pub v: f64,
    /// The satisficing data at this state (for membership checks).
    pub point: SatisficingPoint<2, 2>,
    /// `u_i` of (4.31).
    pub u: Vector2<f64>,
    /// `(v_i, ω_i)` for the unicycle.
    pub command: VelocityCommand,
    /// This robot's share of `F`, `∂F/∂x ẋ` and `∂F/∂s`.
    pub terms: FormationTerms,
}

impl SatisficingTracker {
    /// The text's choices (`β = 2`, `σ(V) = V²`, `R = I`) with off-axis distance `offset_m`
    /// and selection constants `κ`, `c`.
    ///
    /// ```
    /// use control::trajectory::Pose;
    /// use control::unicycle::SatisficingTracker;
    /// use nalgebra::Vector2;
    /// let t = SatisficingTracker::dissertation(0.2, 0.1, 0.5);
    /// let out = t.update(&Pose::new(0.0, 0.0, 0.0), Vector2::new(1.0, 0.5), Vector2::new(0.0, 1.0)).unwrap();
    /// assert!(out.point.in_robust_satisficing_set(&out.u));
    /// assert!(out.terms.rate_x < 0.0); // F decreases through the controls
    /// ```
    pub fn dissertation(offset_m: f64, kappa: f64, nu_fraction: f64) -> Self {
        Self {
            offset_m,
            beta: 2.0,
            cost: ClassK::Square,
            selection: RobustSelection { kappa, nu_fraction },
            weight: ControlWeight::identity(),
        }
    }

    /// One update at robot pose `pose`, with desired point `z_i^d(s)` and its derivative
    /// `∂z_i^d/∂s`.
    pub fn update(
        &self,
        pose: &Pose,
        desired: Vector2<f64>,
        d_desired_ds: Vector2<f64>,
    ) -> Result<TrackerOutput, SatisficingError> {
        let z = off_axis_point(pose, self.offset_m);
        let error = z - desired;
        let v = 0.5 * error.norm_squared();
        let point = SatisficingPoint {
            dv_dx: error.transpose(),
            f: Vector2::zeros(),
            g: Matrix2::identity(),
            l: self.cost.eval(v),
            weight: self.weight,
        };
        let u = self.selection.control(&point)?;
        // ż = u, so ∂V/∂z ż = eᵀu; ∂V/∂s = −eᵀ ∂z^d/∂s.
        let terms = FormationTerms::agent(self.beta, v, error.dot(&u), -error.dot(&d_desired_ds));
        Ok(TrackerOutput {
            z,
            error,
            v,
            point,
            u,
            command: linearising_inputs(pose, self.offset_m, &u),
            terms,
        })
    }
}

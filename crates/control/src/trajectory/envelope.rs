//! The admissible range of the reference inputs, (5.5) and (5.47).

/// The box in which a reference's `(v_r, ω_r)` must stay: (5.5) for the UAV
/// (`v_low = v_min + ε_v`, `v_high = v_max − ε_v`, `omega_low = −ω_max + ε_ω`,
/// `omega_high = ω_max − ε_ω`) and (5.47) for the robot, whose margins may differ on each side.
///
/// Built from the vehicle's limits by `uav::ReferenceMargins::envelope`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceEnvelope {
    /// Lowest admissible reference speed (m/s).
    pub v_low: f64,
    /// Highest admissible reference speed (m/s).
    pub v_high: f64,
    /// Lowest admissible reference turn rate (rad/s), negative.
    pub omega_low: f64,
    /// Highest admissible reference turn rate (rad/s), positive.
    pub omega_high: f64,
}

impl ReferenceEnvelope {
    /// Whether `(v, ω)` lies in the envelope (boundaries included).
    ///
    /// ```
    /// use control::trajectory::ReferenceEnvelope;
    /// let env = ReferenceEnvelope { v_low: 9.5, v_high: 11.5, omega_low: -0.471, omega_high: 0.471 };
    /// assert!(env.contains(10.0, 0.3));
    /// assert!(!env.contains(12.0, 0.0));
    /// ```
    pub fn contains(&self, v: f64, omega: f64) -> bool {
        (self.v_low..=self.v_high).contains(&v)
            && (self.omega_low..=self.omega_high).contains(&omega)
    }

    /// The smallest turn radius at speed `v` for a left (`left = true`, ω > 0) or right turn:
    /// `v / ω_high` or `v / |ω_low|`.
    pub fn min_turn_radius_m(&self, v: f64, left: bool) -> f64 {
        if left {
            v / self.omega_high
        } else {
            v / -self.omega_low
        }
    }
}

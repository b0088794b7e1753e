//! A baseline for comparison: Kanayama's tracking law with its outputs clipped to 𝒰₁.
//!
//! Kanayama et al. (1990) proposed, in the error coordinates (5.6),
//!
//! ```text
//! v = v_r cos ψ_e + K_x x_e,      ω = ω_r + v_r (K_y y_e + K_ψ sin ψ_e),
//! ```
//!
//! which is locally exponentially stable for positive gains but ignores input limits; here its
//! outputs are clipped into 𝒰₁ (5.4), as the dissertation clips its SDRE comparison controller
//! (Sec. 5.2.4). Unlike the saturation controller of Lemma 5.2.3, nothing guarantees that the
//! clipped command still decreases a Lyapunov function.

use super::closed_loop::VelocityTracker;
use super::error::TrackingError;
use super::model::{VelocityCommand, VelocityLimits};
use crate::trajectory::{Pose, ReferenceSample};

/// Gains `K_x` (1/s), `K_y` (1/m²), `K_ψ` (1/m) of Kanayama's law.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KanayamaGains {
    /// Along-track gain `K_x`.
    pub k_x: f64,
    /// Cross-track gain `K_y`.
    pub k_y: f64,
    /// Heading gain `K_ψ`.
    pub k_heading: f64,
}

impl KanayamaGains {
    /// Gains whose linearisation about the reference at speed `v_nominal` has a critically
    /// damped cross-track response of natural frequency `natural_frequency_rad_s` (`ω_n`):
    /// `K_y = (ω_n/v)²`, `K_ψ = 2ω_n/v` (the characteristic polynomial is
    /// `s² + v K_ψ s + v² K_y`), and an along-track pole at `−K_x = −ω_n`.
    ///
    /// ```
    /// let g = control::uav::KanayamaGains::critically_damped(0.5, 10.0);
    /// assert!((g.k_y - 0.0025).abs() < 1e-15 && (g.k_heading - 0.1).abs() < 1e-15 && g.k_x == 0.5);
    /// ```
    pub fn critically_damped(natural_frequency_rad_s: f64, v_nominal: f64) -> Self {
        let wn = natural_frequency_rad_s;
        Self {
            k_x: wn,
            k_y: (wn / v_nominal).powi(2),
            k_heading: 2.0 * wn / v_nominal,
        }
    }
}

/// Kanayama's law with its outputs clipped into 𝒰₁.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClippedKanayama {
    /// The gains.
    pub gains: KanayamaGains,
    /// 𝒰₁, to which the outputs are clipped.
    pub limits: VelocityLimits,
}

impl ClippedKanayama {
    /// Kanayama's command before clipping.
    pub fn unclipped(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand {
        let e = TrackingError::new(measured, &reference.pose);
        let g = &self.gains;
        VelocityCommand {
            v: reference.v * e.heading_e.cos() + g.k_x * e.x_e,
            omega: reference.omega
                + reference.v * (g.k_y * e.y_e + g.k_heading * e.heading_e.sin()),
        }
    }
}

impl VelocityTracker for ClippedKanayama {
    fn velocity_command(&self, measured: &Pose, reference: &ReferenceSample) -> VelocityCommand {
        self.limits.clip(self.unclipped(measured, reference))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn law_by_hand() {
        let k = ClippedKanayama {
            gains: KanayamaGains {
                k_x: 1.0,
                k_y: 0.01,
                k_heading: 0.2,
            },
            limits: VelocityLimits {
                v_min: 8.0,
                v_max: 13.0,
                omega_max: 0.671,
            },
        };
        // Reference 2 m ahead and 3 m to the left, same heading: x_e = 2, y_e = 3, ψ_e = 0.
        let r = ReferenceSample {
            pose: Pose::new(2.0, 3.0, 0.0),
            v: 10.0,
            omega: 0.1,
            ..Default::default()
        };
        let u = k.unclipped(&Pose::default(), &r);
        assert!((u.v - 12.0).abs() < 1e-12 && (u.omega - (0.1 + 10.0 * 0.03)).abs() < 1e-12);
        let c = k.velocity_command(&Pose::default(), &r);
        assert_eq!((c.v, c.omega), (12.0, 0.4));
        let far = ReferenceSample {
            pose: Pose::new(200.0, 300.0, 0.0),
            ..r
        };
        let c = k.velocity_command(&Pose::default(), &far);
        assert_eq!((c.v, c.omega), (13.0, 0.671));
    }
}

//! Gain design from transient specifications, end of Sec. 4.2.3: for `s² + k₁s + k₂ = 0` with rise
//! time `t_r` and damping ratio `ζ`, `ω_n ≈ 1.8/t_r`, `k₂ = ω_n²`, `k₁ = 2ζω_n`. Stiffness gains
//! (`K_ri`, `k_qi`, `K_G`, `k_G`) follow `k₂`, damping gains (`K_vi`, `K_ωi`, `D_G`) follow `k₁`.

use crate::spacecraft::{GyroscopicTerm, TrackingGains};
use crate::virtual_structure::VirtualStructureGains;
use nalgebra::Matrix3;

/// A transient specification could not be turned into gains.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// Rise time not finite and positive.
    #[error("rise time is {0} s; it must be a finite number of seconds > 0")]
    RiseTime(f64),
    /// Damping ratio not finite and non-negative.
    #[error("damping ratio is {0}; it must be a finite number >= 0 (0.7 to 1 is usual)")]
    DampingRatio(f64),
}

/// The second-order design of Sec. 4.2.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderDesign {
    /// `ω_n ≈ 1.8/t_r` (rad/s).
    pub natural_frequency_rad_s: f64,
    /// `k₂ = ω_n²`.
    pub stiffness: f64,
    /// `k₁ = 2ζω_n`.
    pub damping: f64,
}

impl SecondOrderDesign {
    /// From the rise time `t_r` (s) and damping ratio `ζ`.
    ///
    /// ```
    /// use control::formation::SecondOrderDesign;
    /// let d = SecondOrderDesign::from_rise_time(18.0, 1.0).unwrap();
    /// assert!((d.natural_frequency_rad_s - 0.1).abs() < 1e-15);
    /// assert!((d.stiffness - 0.01).abs() < 1e-15 && (d.damping - 0.2).abs() < 1e-15);
    /// ```
    pub fn from_rise_time(rise_time_secs: f64, damping_ratio: f64) -> Result<Self, DesignError> {
        if !(rise_time_secs.is_finite() && rise_time_secs > 0.0) {
            return Err(DesignError::RiseTime(rise_time_secs));
        }
        if !(damping_ratio.is_finite() && damping_ratio >= 0.0) {
            return Err(DesignError::DampingRatio(damping_ratio));
        }
        let omega_n = 1.8 / rise_time_secs;
        Ok(Self {
            natural_frequency_rad_s: omega_n,
            stiffness: omega_n * omega_n,
            damping: 2.0 * damping_ratio * omega_n,
        })
    }

    /// Spacecraft tracking gains as the text suggests: `K_r = k₂I`, `K_v = k₁I`, `k_q = k₂`,
    /// `K_ω = k₁I`, (4.7) as printed.
    pub fn tracking_gains(&self) -> TrackingGains {
        TrackingGains {
            position_stiffness: Matrix3::identity() * self.stiffness,
            velocity_damping: Matrix3::identity() * self.damping,
            attitude_stiffness: self.stiffness,
            rate_damping: Matrix3::identity() * self.damping,
            gyroscopic: GyroscopicTerm::AsPrinted,
        }
    }

    /// Sets the goal-seeking gains of a virtual structure: `K_G = k₂I`, `k_G = k₂`, `D_G = k₁I`,
    /// leaving `m_F`, `J_F`, `K_F` and the synchronisation gains as they are.
    pub fn apply_to_goal(&self, gains: &mut VirtualStructureGains) {
        gains.goal_stiffness = Matrix3::identity() * self.stiffness;
        gains.goal_attitude_stiffness = self.stiffness;
        gains.goal_damping = Matrix3::identity() * self.damping;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::virtual_structure::{CoordinationVector, FormationPattern, step};
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn designed_goal_seeking_rises_in_about_the_specified_time() {
        // 10 %–90 % rise time of ξ's translation towards its goal, K_S = D_S = 0, K_F = 0.
        for (t_r, zeta) in [(2.0, 0.7), (5.0, 0.9), (10.0, 0.8)] {
            let d = SecondOrderDesign::from_rise_time(t_r, zeta).unwrap();
            let mut gains = VirtualStructureGains::uniform(1.0, 1.0);
            gains.sync_stiffness = Matrix3::zeros();
            gains.sync_damping = Matrix3::zeros();
            d.apply_to_goal(&mut gains);
            let goal = FormationPattern::new(
                Vector3::x(),
                UnitQuaternion::identity(),
                Vector3::repeat(1.0),
            );
            let mut xi = CoordinationVector::at_rest(
                Vector3::zeros(),
                UnitQuaternion::identity(),
                Vector3::repeat(1.0),
            );
            let h = t_r / 500.0;
            let (mut t10, mut t90, mut t) = (None, None, 0.0);
            while t90.is_none() && t < 20.0 * t_r {
                xi = step(&xi, &[], &goal, 0.0, &gains, h);
                t += h;
                if t10.is_none() && xi.position.x >= 0.1 {
                    t10 = Some(t);
                }
                if xi.position.x >= 0.9 {
                    t90 = Some(t);
                }
            }
            let rise = t90.unwrap() - t10.unwrap();
            // 1.8/ω_n is the classic rule of thumb (exact near ζ = 0.5); within a factor 2 here
            assert!(
                rise > 0.5 * t_r && rise < 2.0 * t_r,
                "t_r = {t_r}, ζ = {zeta}: rose in {rise}"
            );
        }
    }

    #[test]
    fn design_rejects_bad_specifications() {
        assert_eq!(
            SecondOrderDesign::from_rise_time(0.0, 1.0),
            Err(DesignError::RiseTime(0.0))
        );
        assert!(matches!(
            SecondOrderDesign::from_rise_time(1.0, -0.1),
            Err(DesignError::DampingRatio(_))
        ));
        let g = SecondOrderDesign::from_rise_time(1.8, 0.5)
            .unwrap()
            .tracking_gains();
        assert_eq!((g.attitude_stiffness, g.rate_damping[(2, 2)]), (1.0, 1.0));
    }
}

//! One instantiation of the coordination vector on its own, without a spacecraft: Sec. 4.2.3's
//! illustrative example (Fig. 4.4). With `K_G = I` and `K_S = D_S = 0` in (4.9), the translation
//! of instantiation i obeys r̃̈_Fi + Γ_Gi r̃̇_Fi + K_G r̃_Fi = 0 (r̃_Fi = r_Fi − r_F^d), and the text
//! shows r̃_Fxi for different Γ_Gi: it evolves more slowly as Γ_Gi grows large, and stops as
//! Γ_Gi → ∞.
//!
//! The agent runs the virtual-structure dynamics (4.8) under the controls (4.9)–(4.11) — the very
//! [`step`] the spacecraft agents run — with Γ_Gi = D_G (no tracking error, K_F = 0), the pattern
//! at the origin at rest, and the synchronisation terms over the neighbours it hears (none when
//! K_S = D_S = 0). It publishes the translational part `[r_F, v_F]` (6 numbers); a neighbour's
//! value is taken as an instantiation at rest in attitude and expansion.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use wire::Measures;

use super::{CoordinationVector, FormationPattern, VirtualStructureGains, step};
use crate::law::{Heard, Law, Snapshot, Step};

/// Components an instantiation agent publishes: `[r_F, v_F]`.
pub const INSTANTIATION_STATE_LEN: usize = 6;

/// The gains of an instantiation on its own: `K_G = goal_stiffness·I`, `D_G = goal_damping·I`,
/// `K_S = sync_stiffness·I`, `D_S = sync_damping·I`, no formation feedback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantiationGains {
    /// K_G (> 0).
    pub goal_stiffness: f64,
    /// Γ_Gi = D_G (> 0), the gain Fig. 4.4 varies.
    pub goal_damping: f64,
    /// K_S (≥ 0).
    pub sync_stiffness: f64,
    /// D_S (≥ 0).
    pub sync_damping: f64,
}

impl InstantiationGains {
    /// The full gain set of (4.8)–(4.11): the given scalars times I, unit m_F, J_F and k_G,
    /// k_S = K_S (the rotation and expansion parts stay at rest from rest).
    pub fn virtual_structure_gains(&self) -> VirtualStructureGains {
        let i = Matrix3::identity();
        VirtualStructureGains {
            virtual_mass: 1.0,
            virtual_inertia: i,
            goal_stiffness: i * self.goal_stiffness,
            goal_attitude_stiffness: self.goal_stiffness,
            goal_damping: i * self.goal_damping,
            formation_feedback: Matrix3::zeros(),
            sync_stiffness: i * self.sync_stiffness,
            sync_attitude_stiffness: self.sync_stiffness,
            sync_damping: i * self.sync_damping,
        }
    }
}

/// One instantiation agent (module doc).
///
/// ```
/// use control::law::{Law, Step};
/// use control::virtual_structure::{InstantiationAgent, InstantiationGains};
/// let gains = InstantiationGains { goal_stiffness: 1.0, goal_damping: 2.0, sync_stiffness: 0.0, sync_damping: 0.0 };
/// let mut agent = InstantiationAgent::new([1.0, 0.0, 0.0], gains);
/// for k in 0..1000 {
///     agent.update(&Step { tick: k, time: k as f64 * 0.01, h: 0.01, pattern: 0 }, &[]);
/// }
/// // Critically damped: r̃(t) = (1 + t) e^{−t}, so r̃(10) = 11 e^{−10}.
/// assert!((agent.state()[0] - 11.0 * (-10.0f64).exp()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct InstantiationAgent {
    xi: CoordinationVector,
    gains: VirtualStructureGains,
    published: [f64; INSTANTIATION_STATE_LEN],
    /// `max_j ‖r_Fi − r_Fj‖_∞` over the neighbours of the latest update.
    sync_error: f64,
}

/// The instantiation at rest in attitude and expansion with the translational part `value`
/// (`[r_F, v_F]`); `None` unless it has six numbers.
fn translation(value: &[f64]) -> Option<CoordinationVector> {
    let [rx, ry, rz, vx, vy, vz] = *value else {
        return None;
    };
    let mut xi = CoordinationVector::at_rest(
        Vector3::new(rx, ry, rz),
        UnitQuaternion::identity(),
        Vector3::repeat(1.0),
    );
    xi.velocity = Vector3::new(vx, vy, vz);
    Some(xi)
}

impl InstantiationAgent {
    /// An instantiation at rest at `r̃_F(0) = initial_error` (the pattern is at the origin).
    pub fn new(initial_error: [f64; 3], gains: InstantiationGains) -> Self {
        let xi = CoordinationVector::at_rest(
            Vector3::from(initial_error),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        Self::from_coordination(xi, gains)
    }

    /// An instantiation from its published form `[r_F, v_F]` (a resumed agent's last record);
    /// `None` unless it has six numbers.
    pub fn from_state(state: &[f64], gains: InstantiationGains) -> Option<Self> {
        translation(state).map(|xi| Self::from_coordination(xi, gains))
    }

    fn from_coordination(xi: CoordinationVector, gains: InstantiationGains) -> Self {
        let mut agent = Self {
            xi,
            gains: gains.virtual_structure_gains(),
            published: [0.0; INSTANTIATION_STATE_LEN],
            sync_error: 0.0,
        };
        agent.publish();
        agent
    }

    fn publish(&mut self) {
        let (r, v) = (self.xi.position, self.xi.velocity);
        self.published = [r.x, r.y, r.z, v.x, v.y, v.z];
    }
}

impl Law for InstantiationAgent {
    fn state(&self) -> &[f64] {
        &self.published
    }

    /// One RK4 step of (4.8)–(4.11) over the agent's period, the neighbours heard held.
    fn update(&mut self, step_at: &Step, heard: &[Heard<'_>]) {
        let neighbours: Vec<(f64, CoordinationVector)> = heard
            .iter()
            .filter_map(|h| translation(h.value).map(|xi| (h.weight, xi)))
            .collect();
        self.sync_error = neighbours
            .iter()
            .map(|(_, xi)| (self.xi.position - xi.position).amax())
            .fold(0.0, f64::max);
        let weighted: Vec<(f64, &CoordinationVector)> =
            neighbours.iter().map(|(w, xi)| (*w, xi)).collect();
        let goal = FormationPattern::new(
            Vector3::zeros(),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        self.xi = step(&self.xi, &weighted, &goal, 0.0, &self.gains, step_at.h);
        self.publish();
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        Snapshot {
            xi: self.published.to_vec(),
            vehicle: None,
            measures: Measures {
                sync_error: self.sync_error,
                goal_error: self.xi.position.norm(),
                ..Measures::default()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains(damping: f64) -> InstantiationGains {
        InstantiationGains {
            goal_stiffness: 1.0,
            goal_damping: damping,
            sync_stiffness: 0.0,
            sync_damping: 0.0,
        }
    }

    fn run(damping: f64, seconds: f64) -> Vec<f64> {
        let h = 0.01;
        let mut agent = InstantiationAgent::new([1.0, 0.0, 0.0], gains(damping));
        let mut x = vec![agent.state()[0]];
        for k in 0..(seconds / h).round() as u64 {
            let at = Step {
                tick: k,
                time: k as f64 * h,
                h,
                pattern: 0,
            };
            agent.update(&at, &[]);
            x.push(agent.state()[0]);
        }
        x
    }

    #[test]
    fn the_translation_is_the_damped_oscillator_of_fig_4_4() {
        // Γ = 0.5: r̃ = e^{−t/4}(cos ωt + sin ωt/(4ω)), ω = √(1 − 1/16).
        let w = (1.0f64 - 1.0 / 16.0).sqrt();
        let x = run(0.5, 10.0);
        for (k, value) in x.iter().enumerate().step_by(100) {
            let t = k as f64 * 0.01;
            let exact = (-t / 4.0).exp() * ((w * t).cos() + (w * t).sin() / (4.0 * w));
            assert!((value - exact).abs() < 1e-9, "t = {t}: {value} vs {exact}");
        }
        // Overdamped Γ = 10: the slow root −(10 − √96)/2 ≈ −0.101 dominates.
        let slow = run(10.0, 30.0);
        let rate = -(slow[3000] / slow[2000]).ln() / 10.0;
        assert!((rate - (10.0 - 96f64.sqrt()) / 2.0).abs() < 1e-3, "{rate}");
    }

    #[test]
    fn neighbours_pull_through_the_synchronisation_terms() {
        let coupled = InstantiationGains {
            sync_stiffness: 1.0,
            ..gains(1.0)
        };
        let mut agent = InstantiationAgent::new([0.0, 0.0, 0.0], coupled);
        let heard = [Heard {
            sender: wire::AgentId::from_index(1),
            weight: 1.0,
            value: &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        }];
        let at = Step {
            tick: 0,
            time: 0.0,
            h: 0.1,
            pattern: 0,
        };
        agent.update(&at, &heard);
        assert!(agent.state()[0] > 0.0, "pulled towards the neighbour at 1");
        assert_eq!(agent.snapshot(0).measures.sync_error, 1.0);
        assert!(InstantiationAgent::from_state(&[0.0; 5], coupled).is_none());
    }
}

//! The resolved vehicle sections of a formation scenario (Sec. 4.2): the spacecraft, their
//! place-holders in the virtual structure, the initial conditions, the gains of (4.6)–(4.11),
//! the pattern sequence ξ^{d(1)}, …, ξ^{d(K)} and the discrete-event supervisor.
//!
//! Everything is in SI units and radians, in the `control` crate's types; agent indices are
//! 0-based. Produced only by [`crate::Scenario::from_toml_str`] from `[vehicle]`, `[formation]`,
//! `[[pattern]]`, `[sequencer]` and the formation keys of `[expect]`.

use control::sequencer::SequencerConfig;
use control::spacecraft::{self, PlaceHolder, SpacecraftParams, SpacecraftState, TrackingGains};
use control::virtual_structure::{CoordinationVector, FormationPattern, VirtualStructureGains};
use nalgebra::{UnitQuaternion, Vector3};

/// The vehicle model of `[vehicle] model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VehicleModel {
    /// Rigid spacecraft in deep space, (4.3)/(4.4), tracking laws (4.6)/(4.7).
    Spacecraft,
}

/// A spacecraft formation: what the agents of a vehicle scenario run.
#[derive(Debug, Clone, PartialEq)]
pub struct Formation {
    /// The vehicle model.
    pub model: VehicleModel,
    /// Mass, inertia and actuator limits of each spacecraft.
    pub vehicles: Vec<SpacecraftParams>,
    /// The tracking gains of (4.6)/(4.7) of each spacecraft.
    pub tracking: Vec<TrackingGains>,
    /// The place-holder `r_iF^d`, `q_iF^d` of each spacecraft (Sec. 4.2.1).
    pub places: Vec<PlaceHolder>,
    /// ξ_i(0) of each instantiation (at rest).
    pub initial: Vec<CoordinationVector>,
    /// `r_i(0) − r_i^d(0)` of each spacecraft (m, inertial).
    pub position_errors: Vec<Vector3<f64>>,
    /// The attitude error `q_err` of each spacecraft: `q_i(0) = q_i^d(0) q_err` (a rotation in
    /// the desired body frame).
    pub attitude_errors: Vec<UnitQuaternion<f64>>,
    /// The gains of (4.8)–(4.11), shared by every instantiation.
    pub gains: VirtualStructureGains,
    /// The pattern sequence `P^(k) = ξ^{d(k)}`, k = 1…K (Sec. 4.2.2).
    pub patterns: Vec<FormationPattern>,
    /// The supervisor G (`[sequencer]`); `patterns` equals `self.patterns.len()`.
    pub sequencer: SequencerConfig,
    /// The formation self-checks of `[expect]`.
    pub expect: FormationExpect,
}

/// The formation keys of `[expect]`; absent keys are not checked.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FormationExpect {
    /// At least this many patterns must be completed.
    pub patterns_completed: Option<usize>,
    /// The average coordination error `(1/N)Σ‖ξ_i − ξ̄‖` at the end must be ≤ this.
    pub coordination_within: Option<f64>,
    /// Every live spacecraft's tracking error `‖X_i − X_i^d‖` at the end must be ≤ this.
    pub tracking_within: Option<f64>,
}

impl FormationExpect {
    /// Whether no key is given.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

impl Formation {
    /// Number of spacecraft N.
    pub fn agents(&self) -> usize {
        self.vehicles.len()
    }

    /// Spacecraft `i`'s state at t = 0: at rest, at its desired position of ξ_i(0) (4.1) plus its
    /// position error, turned from its desired attitude by its attitude error.
    ///
    /// ```
    /// let text = include_str!("../tests/fixtures/valid/formation-minimal.toml");
    /// let s = scenario::Scenario::from_toml_str(text, "formation-minimal.toml").unwrap();
    /// let f = s.agents.formation().unwrap();
    /// let x = f.initial_state(1);
    /// assert_eq!(x.velocity, nalgebra::Vector3::zeros());
    /// assert!((x.position - (f.places[1].position + f.position_errors[1])).norm() < 1e-12);
    /// ```
    pub fn initial_state(&self, i: usize) -> SpacecraftState {
        let desired = spacecraft::desired_state(&self.initial[i], &self.places[i]);
        SpacecraftState::at_rest(
            desired.position + self.position_errors[i],
            desired.attitude * self.attitude_errors[i],
        )
    }

    /// Whether any spacecraft has an actuator limit (Sec. 4.2.4's saturation).
    pub fn is_saturated(&self) -> bool {
        self.vehicles
            .iter()
            .any(|v| v.force_limit.is_some() || v.torque_limit.is_some())
    }

    /// Whether formation feedback is on (`K_F ≠ 0`).
    pub fn has_formation_feedback(&self) -> bool {
        self.gains.formation_feedback.iter().any(|x| *x != 0.0)
    }
}

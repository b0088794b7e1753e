//! `[vehicle]`, `[formation]`, `[[pattern]]`, `[sequencer]`: the spacecraft formation of
//! Sec. 4.2 — rigid spacecraft (4.3)/(4.4) tracking their place-holders in a virtual structure
//! by (4.6)/(4.7), each carrying its own instantiation ξ_i of the coordination vector, which
//! follows the virtual-structure dynamics (4.8)–(4.11) towards the pattern in force
//! (`control::formation::SpacecraftAgent`); a discrete-event supervisor moves the formation
//! through its patterns (`control::sequencer`). With the section: its telemetry columns, its
//! part of the run folder (the `formation` block, Figs. 4.6–4.9) and the claims of Sec. 4.2.4.

mod claims;
mod figures;
mod pose;
mod report;
mod sequence;
pub mod series;
mod structure;
mod values;
mod vehicle;

pub use pose::FormationPose;
pub use report::{
    FormationDetails, FormationSummary, PatternSummary, RELATIVE_QUANTITIES, RelativeSummary,
    VehicleSummary, summary,
};
pub use sequence::Sequencer;
pub use structure::{Formation, Gains};
pub use values::{Attitude, Matrix3Value};
pub use vehicle::{Gyroscopic, Tracking, Vehicle, VehicleModel, VehicleOverride};

use control::formation::{SpacecraftAgent, SpacecraftSetup};
use control::law::Law;
use control::sequencer::{SequencerConfig, Thresholds};
use control::spacecraft::{
    self, PlaceHolder, STATE_COMPONENT_NAMES, SpacecraftParams, SpacecraftState, TrackingGains,
};
use control::virtual_structure::{
    CoordinationVector, FormationPattern, VirtualStructureGains, XI_COMPONENT_NAMES, XI_LEN,
};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rules::{Resumed, Schedule};
use rundata::Claim;
use scenario::{At, ClaimId, ClaimSubject, FormationCase, Measures, ScenarioError, Source};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::{
    AnyLaw, Body, Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables,
    Theory,
};

/// The tables of a spacecraft formation (the large ones boxed, so that the registry's enum of
/// laws stays small).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FormationLaw {
    /// The spacecraft: what they are, their mass, inertia and actuator limits, and the gains of
    /// their tracking laws (4.6)/(4.7).
    pub vehicle: At<Box<Vehicle>>,
    /// The virtual structure (the place-holders, the initial conditions and the gains of
    /// (4.8)–(4.11)).
    pub formation: At<Box<Formation>>,
    /// The pattern sequence ξ^{d(1)}, …, ξ^{d(K)}: one { position, attitude, expansion } each,
    /// the parts not given those of the previous pattern (for the first, of agent 1's ξ(0)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pattern: Vec<FormationPose>,
    /// The discrete-event supervisor that moves the formation from one pattern to the next.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sequencer: Option<At<Sequencer>>,
    #[serde(skip)]
    resolved: Box<Resolved>,
}

/// What a formation's tables resolve to, in SI units and radians, agents 0-based.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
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
    /// The attitude error of each spacecraft: `q_i(0) = q_i^d(0) q_err`.
    pub attitude_errors: Vec<UnitQuaternion<f64>>,
    /// The gains of (4.8)–(4.11), shared by every instantiation.
    pub gains: VirtualStructureGains,
    /// The pattern sequence `P^(k) = ξ^{d(k)}`, k = 1…K (Sec. 4.2.2).
    pub patterns: Vec<FormationPattern>,
    /// The supervisor G; `sequencer.patterns` is `patterns.len()`.
    pub sequencer: SequencerConfig,
}

impl Default for Resolved {
    /// The formation of no spacecraft: what the tables hold before they are resolved.
    fn default() -> Self {
        let zero = Matrix3::zeros();
        Self {
            vehicles: Vec::new(),
            tracking: Vec::new(),
            places: Vec::new(),
            initial: Vec::new(),
            position_errors: Vec::new(),
            attitude_errors: Vec::new(),
            gains: VirtualStructureGains {
                virtual_mass: 0.0,
                virtual_inertia: zero,
                goal_stiffness: zero,
                goal_attitude_stiffness: 0.0,
                goal_damping: zero,
                formation_feedback: zero,
                sync_stiffness: zero,
                sync_attitude_stiffness: 0.0,
                sync_damping: zero,
            },
            patterns: Vec::new(),
            sequencer: SequencerConfig {
                patterns: 0,
                check_every_ticks: 0,
                lookahead_ticks: 0,
                thresholds: Thresholds {
                    goal: 0.0,
                    sync: 0.0,
                    tracking: 0.0,
                },
                hold_ticks: 0,
            },
        }
    }
}

impl Resolved {
    /// Number of spacecraft N.
    pub fn agents(&self) -> usize {
        self.vehicles.len()
    }

    /// Spacecraft `i`'s state at t = 0: at rest, at its desired position of ξ_i(0) (4.1) plus
    /// its position error, turned from its desired attitude by its attitude error.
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

    /// The case of Sec. 4.2.4 the formation is.
    pub fn case(&self) -> FormationCase {
        FormationCase::of(self.is_saturated(), self.has_formation_feedback())
    }
}

/// The formation `scenario`'s agents fly, if they are spacecraft.
pub fn of(scenario: &Scenario) -> Option<&FormationLaw> {
    match &scenario.law {
        AnyLaw::Formation(f) => Some(f),
        _ => None,
    }
}

/// The Sec. 4.2.4 claims `run`'s scenario lists, checked on the run and on the cases derived
/// from it (simulated by `run.simulate`), in the order the file lists them.
pub fn claims(run: &RunView<'_>) -> Vec<Claim> {
    let checks: Vec<_> = run
        .scenario
        .claims
        .checks()
        .iter()
        .filter(|c| c.id.subject() == ClaimSubject::Formation)
        .copied()
        .collect();
    if checks.is_empty() {
        return Vec::new();
    }
    claims::evaluate(run, &checks)
}

impl FormationLaw {
    /// What the tables resolve to (empty before the scenario is resolved).
    pub fn resolved(&self) -> &Resolved {
        &self.resolved
    }

    /// The same formation without actuator limits (Sec. 4.2.4's cases 1 and 4 of a saturated
    /// formation): in the tables and in what they resolve to.
    pub fn remove_limits(&mut self) {
        let v = &mut *self.vehicle;
        v.force_limit = None;
        v.torque_limit = None;
        for o in &mut v.overrides {
            o.force_limit = None;
            o.torque_limit = None;
        }
        for p in &mut self.resolved.vehicles {
            p.force_limit = None;
            p.torque_limit = None;
        }
    }

    /// The same formation with the formation feedback `K_F = k_f` (symmetric positive
    /// semi-definite), in the tables and in what they resolve to.
    pub fn set_formation_feedback(&mut self, k_f: Matrix3<f64>) {
        self.formation.gains.formation_feedback = At::unwritten(values::written_matrix(&k_f));
        self.resolved.gains.formation_feedback = k_f;
    }
}

impl Tables for FormationLaw {
    const TABLES: &'static [&'static str] = &["vehicle", "formation", "pattern", "sequencer"];

    fn orphan(table: &str, _others: &[&str]) -> String {
        let shown = if table == "pattern" {
            "[[pattern]]".to_string()
        } else {
            format!("[{table}]")
        };
        format!(
            "{shown} belongs to a formation of vehicles: add [vehicle] model = \"spacecraft\", or remove it"
        )
    }

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let n = scenario.topology.agents();
        let vehicle = vehicle::resolve(&self.vehicle, n, src)?;
        let structure = structure::resolve(&self.formation, n, src)?;
        let first = structure
            .initial
            .first()
            .map_or_else(pose::nominal, FormationPattern::from);
        let patterns = sequence::patterns(&self.pattern, first, src)?;
        let (sequencer, config) =
            sequence::sequencer(self.sequencer.as_ref(), patterns.len(), &scenario.run, src)?;
        sequence::check_expect(&scenario.expect, patterns.len(), src)?;
        Ok(Self {
            vehicle: At::new(self.vehicle.span(), Box::new(vehicle.section)),
            formation: At::new(self.formation.span(), Box::new(structure.section)),
            pattern: self.pattern.clone(),
            sequencer: Some(sequencer),
            resolved: Box::new(Resolved {
                vehicles: vehicle.params,
                tracking: vehicle.tracking,
                places: structure.places,
                initial: structure.initial,
                position_errors: structure.position_errors,
                attitude_errors: structure.attitude_errors,
                gains: structure.gains,
                patterns,
                sequencer: config,
            }),
        })
    }
}

impl LawSpec for FormationLaw {
    fn name(&self) -> &'static str {
        "spacecraft formation (4.6)–(4.11)"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.formation.places.len())
    }

    fn measures(&self) -> Measures {
        Measures::Formation
    }

    fn check_claim(&self, id: ClaimId) -> Result<(), String> {
        if id.subject() != ClaimSubject::Formation {
            return Err(id.needs_its_subject());
        }
        let f = &self.resolved;
        if id.needs_nine() && f.agents() < 9 {
            return Err(format!(
                "claim {:?} ({}) names spacecraft #1–#9: it needs at least nine agents, this formation has {}",
                id.key(),
                id.passage(),
                f.agents()
            ));
        }
        let this = f.case();
        for case in id.cases() {
            let missing = match (
                case.saturated() && !this.saturated(),
                case.feedback() && !this.feedback(),
            ) {
                (true, true) => "actuator limits and formation feedback",
                (true, false) => "actuator limits",
                (false, true) => "formation feedback (K_F ≠ 0)",
                (false, false) => continue,
            };
            return Err(format!(
                "claim {:?} ({}) compares with case {} of Sec. 4.2.4, which is derived from this scenario by removing its limits or its formation feedback; this scenario (case {}) has no {missing} to keep",
                id.key(),
                id.passage(),
                case.number(),
                this.number()
            ));
        }
        Ok(())
    }

    fn processes(&self) -> Processes {
        Processes::Agents { state_len: XI_LEN }
    }

    fn build(
        &self,
        _: &Scenario,
        schedule: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let f = &self.resolved;
        let i = agent.index();
        if i >= f.agents() {
            return Err(LawError::NoSuchAgent {
                agent,
                agents: f.agents(),
            });
        }
        let setup = SpacecraftSetup {
            params: f.vehicles[i],
            tracking: f.tracking[i],
            place: f.places[i],
            gains: f.gains,
            dt: schedule.dt(),
            period_ticks: schedule.period_ticks(agent),
        };
        let (xi, state) = match resumed {
            None => (f.initial[i], f.initial_state(i)),
            Some(r) => {
                let xi = CoordinationVector::from_slice(r.xi).map_err(|e| {
                    LawError::Resume(format!(
                        "ξ is not a coordination vector (19 numbers, a unit quaternion): {e}"
                    ))
                })?;
                let state = r
                    .vehicle_state
                    .ok_or_else(|| "missing".to_string())
                    .and_then(|s| SpacecraftState::from_slice(s).map_err(|e| e.to_string()))
                    .map_err(|e| {
                        LawError::Resume(format!(
                            "the spacecraft's 13-number state (r, v, q, ω) is needed: {e}"
                        ))
                    })?;
                (xi, state)
            }
        };
        Ok(Box::new(
            SpacecraftAgent::new(setup, xi, state).with_patterns(f.patterns.clone()),
        ))
    }

    fn sequencer(&self) -> Option<SequencerConfig> {
        Some(self.resolved.sequencer)
    }

    /// `xi_r_F_x …`, `state_r_x …`, `desired_r_x …`, `control_f_x … control_tau_z`, then the
    /// three errors.
    fn columns(&self, _: &Scenario) -> Vec<String> {
        let column = |prefix: &str, name: &str| format!("{prefix}_{}", name.replace('.', "_"));
        let mut names: Vec<String> = XI_COMPONENT_NAMES.iter().map(|n| column("xi", n)).collect();
        names.extend(STATE_COMPONENT_NAMES.iter().map(|n| column("state", n)));
        names.extend(STATE_COMPONENT_NAMES.iter().map(|n| column("desired", n)));
        names.extend(
            ["f_x", "f_y", "f_z", "tau_x", "tau_y", "tau_z"].map(|n| format!("control_{n}")),
        );
        names.extend(["tracking_error", "goal_error", "sync_error"].map(String::from));
        names
    }

    fn body(&self) -> Option<Body> {
        Some(Body::Spacecraft)
    }

    fn compared(&self) -> Compared {
        Compared::Position(3)
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let mut out = LawReport::default();
        report::report(run, &self.resolved, &mut out);
        out.figures = figures::figures(run, &self.resolved);
        out.listed_claims(claims(run));
        out
    }

    fn theory<'a>(&'a self, _: &'a Scenario) -> Theory<'a> {
        Theory::None(
            "the spacecraft's coordination layer is the virtual-structure dynamics (4.8)–(4.11), each instantiation ξ_i pulled towards the pattern in force and synchronised with the ξ_j it hears, under the tracking laws (4.6)/(4.7); chapter 3's consensus analysis (equilibrium, rates, step bound) does not describe it — the graph only says whose ξ_j enter each instantiation's synchronisation terms K_S, D_S (its claims, Figs. 4.6–4.9, are checked on the run)".into(),
        )
    }
}

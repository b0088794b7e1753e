//! One spacecraft agent of Sec. 4.2 (the three layers of BRIEF §2): its virtual-structure
//! instance ξᵢ synchronised with its neighbours, its tracking controller and its own simulated
//! spacecraft — `control::formation::VehicleAgent` — driven by the stepped loop with the
//! neighbour values the reception rule gives (docs/PROTOCOL.md §9.1), exactly as the formation
//! reference drives it.

use control::formation::{VehicleAgent, received_xi, seed_from_neighbours};
use control::spacecraft::SpacecraftState;
use control::virtual_structure::{CoordinationVector, FormationPattern};
use scenario::{Formation, Scenario};
use wire::{Measures, VehicleSample};

use crate::graph_view::GraphView;
use crate::law::{Law, UpdateCounters, Waiting};
use crate::mailbox::Mailbox;
use crate::receive::Receiver;

/// Why a formation agent could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormationAgentError {
    /// The resume file's ξ is not a coordination vector.
    #[error(
        "the resume state's ξ is not a coordination vector (19 numbers, a unit quaternion): {0}"
    )]
    ResumeXi(String),
    /// The resume file's vehicle state is missing or malformed.
    #[error("the resume state needs the spacecraft's 13-number state (r, v, q, ω): {0}")]
    ResumeState(String),
}

/// One spacecraft agent.
#[derive(Debug, Clone)]
pub struct FormationAgent {
    me: usize,
    seed: u64,
    dt: f64,
    links: scenario::Links,
    patterns: Vec<FormationPattern>,
    formation: Formation,
    period_ticks: u64,
    offset_ticks: u64,
    vehicle: VehicleAgent,
    /// On a restart: the last recorded (ξ, X), until [`Law::reseed`] builds the vehicle.
    resumed: Option<(CoordinationVector, SpacecraftState)>,
    counters: UpdateCounters,
}

impl FormationAgent {
    /// Agent `me` (0-based) of `scenario`'s formation, from t = 0 or from a resume state
    /// (`xi`: 19 numbers, `state`: 13 numbers as telemetry records them). `None` without a
    /// `[vehicle]` section.
    pub fn new(
        scenario: &Scenario,
        me: usize,
        resume: Option<(&[f64], Option<&[f64]>)>,
    ) -> Option<Result<Self, FormationAgentError>> {
        let formation = scenario.formation.clone()?;
        let dt = scenario.run.dt;
        let ticks = |secs: f64| (secs / dt).round().max(0.0) as u64;
        let period_ticks = ticks(scenario.timing.periods_secs[me]).max(1);
        let resumed = match resume {
            None => None,
            Some((xi, state)) => match parse_resume(xi, state) {
                Ok(r) => Some(r),
                Err(e) => return Some(Err(e)),
            },
        };
        Some(Ok(Self {
            me,
            seed: scenario.run.seed,
            dt,
            links: scenario.links.clone(),
            patterns: formation.patterns.clone(),
            vehicle: formation.vehicle_agent(me, dt, period_ticks),
            offset_ticks: ticks(scenario.timing.start_offsets_secs[me]),
            period_ticks,
            formation,
            resumed,
            counters: UpdateCounters::default(),
        }))
    }

    fn receiver(&self) -> Receiver<'_> {
        Receiver {
            me: self.me,
            seed: self.seed,
            dt: self.dt,
            links: &self.links,
        }
    }

    fn pattern(&self, index: usize) -> &FormationPattern {
        &self.patterns[index.min(self.patterns.len() - 1)]
    }
}

fn parse_resume(
    xi: &[f64],
    state: Option<&[f64]>,
) -> Result<(CoordinationVector, SpacecraftState), FormationAgentError> {
    let xi = CoordinationVector::from_slice(xi)
        .map_err(|e| FormationAgentError::ResumeXi(e.to_string()))?;
    let state = state.ok_or_else(|| FormationAgentError::ResumeState("missing".into()))?;
    let state = SpacecraftState::from_slice(state)
        .map_err(|e| FormationAgentError::ResumeState(e.to_string()))?;
    Ok((xi, state))
}

impl Law for FormationAgent {
    fn xi(&self) -> Vec<f64> {
        self.vehicle.xi().to_array().to_vec()
    }

    fn updates_at(&self, k: u64) -> bool {
        k >= self.offset_ticks && (k - self.offset_ticks).is_multiple_of(self.period_ticks)
    }

    fn try_update(
        &mut self,
        k: u64,
        pattern: usize,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<(), Waiting> {
        let got = self.receiver().gather_live(k, view, mailbox)?;
        let neighbours: Vec<(f64, CoordinationVector)> = got
            .values
            .iter()
            .filter_map(|(w, v)| received_xi(v).map(|x| (*w, x)))
            .collect();
        self.counters.received += neighbours.len() as u64;
        self.counters.dropped += got.dropped;
        let goal = *self.pattern(pattern);
        self.vehicle.update(neighbours, &goal);
        Ok(())
    }

    fn advance(&mut self) {
        self.vehicle.advance();
    }

    fn snapshot(&self, pattern: usize) -> (Option<VehicleSample>, Measures) {
        let snap = self.vehicle.snapshot(self.pattern(pattern));
        let m = snap.measures;
        let measures = Measures {
            goal_error: m.goal,
            sync_error: m.sync,
            tracking_error: m.tracking,
        };
        (Some(snap.sample), measures)
    }

    fn counters(&self) -> UpdateCounters {
        self.counters
    }

    fn follows_patterns(&self) -> bool {
        true
    }

    fn reseed(&mut self, k: u64, mailbox: &Mailbox, view: &mut GraphView) -> Result<(), Waiting> {
        let Some((last_xi, last_state)) = self.resumed else {
            return Ok(());
        };
        let got = self.receiver().gather_live(k, view, mailbox)?;
        let neighbours: Vec<(f64, CoordinationVector)> = got
            .values
            .iter()
            .filter_map(|(w, v)| received_xi(v).map(|x| (*w, x)))
            .collect();
        let xi = seed_from_neighbours(&neighbours).unwrap_or(last_xi);
        let setup = self
            .formation
            .vehicle_setup(self.me, self.dt, self.period_ticks);
        self.vehicle = VehicleAgent::new(setup, xi, last_state);
        self.resumed = None;
        Ok(())
    }
}

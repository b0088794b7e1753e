//! One spacecraft agent of Sec. 4.2 as a plain struct: its coordination-vector instantiation
//! ξ_i, its spacecraft X_i, the control it holds, and the tick-by-tick rules of a stepped run.
//! It is the spacecraft's [`Law`]: the reference drives one per spacecraft and a distributed
//! agent process drives its own; both feed it the same neighbour values in the same order.
//!
//! Per tick k (docs/PROTOCOL.md §9.1):
//!
//! 1. [`SpacecraftAgent::snapshot_against`]: what it publishes at k — ξ_i[k], X_i[k], X_i^d(ξ_i[k]) (4.1),
//!    the control it holds, and its measures (goal, sync and tracking errors).
//! 2. [`SpacecraftAgent::control_update`] if it updates at k (its period m_i and offset o_i): the control
//!    update [`agent_update`] from ξ_i[k], X_i[k] and the neighbour values
//!    received (already impaired: delayed, noisy; dropped ones left out). The saturated control is
//!    held until the next update, and a new **segment** of ξ_i starts: over the period, ξ_i
//!    follows (4.8)–(4.11) with the neighbour values, the pattern and e_Ti held, integrated tick
//!    by tick ([`integrate_xi`]; the update's `next_xi` is the value at the end of the period).
//!    Published values between updates are thus the instantiation at the current time, not a
//!    held or a look-ahead value.
//! 3. [`SpacecraftAgent::step_plant`]: the plant (4.3)/(4.4) one RK4 step of dt with the control held
//!    ([`spacecraft::plant_step`]), and ξ_i to tick k + 1 along its segment.
//!
//! Before its first update an agent holds ξ_i(0) and applies no control.

use super::{AgentInput, AgentUpdate, agent_update};
use crate::law::{Heard, Law, Snapshot, Step};
use crate::spacecraft::{
    self, PlaceHolder, SpacecraftControl, SpacecraftParams, SpacecraftState, TrackingGains,
};
use crate::virtual_structure::{
    self, CoordinationVector, FormationPattern, VirtualStructureGains, XI_LEN,
};
use nalgebra::Vector3;
use wire::{Measures, VehicleSample};

/// The ξ_i segment started at an update: ξ_i at the end of each tick of the period.
#[derive(Debug, Clone)]
struct Segment {
    /// Ticks since the update.
    elapsed: usize,
    values: Vec<CoordinationVector>,
}

/// What an agent publishes at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct SpacecraftSnapshot {
    /// ξ_i[k], flat (19 components).
    pub xi: [f64; XI_LEN],
    /// The telemetry record.
    pub sample: VehicleSample,
    /// The measures the supervisor reads at check ticks (the sample's three errors).
    pub measures: Measures,
}

/// What stays fixed for one spacecraft agent over a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacecraftSetup {
    /// Mass, inertia, actuator limits.
    pub params: SpacecraftParams,
    /// Gains of (4.6)/(4.7).
    pub tracking: TrackingGains,
    /// Its place-holder in the virtual structure.
    pub place: PlaceHolder,
    /// Gains of (4.8)–(4.11).
    pub gains: VirtualStructureGains,
    /// The plant step (the tick), seconds.
    pub dt: f64,
    /// The control period in ticks, ≥ 1.
    pub period_ticks: u64,
}

/// One spacecraft agent (module doc).
#[derive(Debug, Clone)]
pub struct SpacecraftAgent {
    params: SpacecraftParams,
    tracking: TrackingGains,
    place: PlaceHolder,
    gains: VirtualStructureGains,
    dt: f64,
    period_ticks: u64,
    xi: CoordinationVector,
    /// ξ_i flat, what the agent publishes.
    published: [f64; XI_LEN],
    state: SpacecraftState,
    control: SpacecraftControl,
    sync_error: f64,
    segment: Option<Segment>,
    /// The pattern sequence, indexed by [`Step::pattern`] when driven as a [`Law`].
    patterns: Vec<FormationPattern>,
}

const NO_CONTROL: SpacecraftControl = SpacecraftControl {
    force: Vector3::new(0.0, 0.0, 0.0),
    torque: Vector3::new(0.0, 0.0, 0.0),
};

impl SpacecraftAgent {
    /// An agent with its set-up, starting from instantiation `xi` and spacecraft state `state`
    /// with no control held: ξ_i(0) and X_i(0) at the start of a run, or — on a restart — the
    /// last recorded ξ_i and physical state.
    pub fn new(setup: SpacecraftSetup, xi: CoordinationVector, state: SpacecraftState) -> Self {
        Self {
            params: setup.params,
            tracking: setup.tracking,
            place: setup.place,
            gains: setup.gains,
            dt: setup.dt,
            period_ticks: setup.period_ticks.max(1),
            published: xi.to_array(),
            xi,
            state,
            control: NO_CONTROL,
            sync_error: 0.0,
            segment: None,
            patterns: Vec::new(),
        }
    }

    /// The same agent following the pattern sequence `patterns` when driven as a [`Law`]
    /// (pattern `k` of [`Step::pattern`] is `patterns[k]`, the last one past the end).
    pub fn with_patterns(mut self, patterns: Vec<FormationPattern>) -> Self {
        self.patterns = patterns;
        self
    }

    fn pattern(&self, index: usize) -> Option<&FormationPattern> {
        self.patterns.get(index).or_else(|| self.patterns.last())
    }

    /// ξ_i now.
    pub fn xi(&self) -> &CoordinationVector {
        &self.xi
    }

    /// X_i now.
    pub fn state(&self) -> &SpacecraftState {
        &self.state
    }

    /// The control held now.
    pub fn control(&self) -> &SpacecraftControl {
        &self.control
    }

    /// The control period h = m_i·dt in seconds.
    pub fn control_period_secs(&self) -> f64 {
        self.period_ticks as f64 * self.dt
    }

    /// What the agent publishes now, measured against `pattern` (the pattern in force):
    /// goal error `‖ξ_i − ξ^d‖` (sign-aligned quaternions), the synchronisation error of its
    /// latest update (0 before the first), and the tracking error `‖X_i − X_i^d(ξ_i)‖`.
    pub fn snapshot_against(&self, pattern: &FormationPattern) -> SpacecraftSnapshot {
        let desired = spacecraft::desired_state(&self.xi, &self.place);
        let tracking = spacecraft::tracking_error(&self.state, &desired)
            .squared_norm
            .sqrt();
        let goal = self.xi.difference(&pattern.to_coordination_vector()).norm();
        let c = &self.control;
        let measures = Measures {
            goal_error: goal,
            sync_error: self.sync_error,
            tracking_error: tracking,
        };
        SpacecraftSnapshot {
            xi: self.xi.to_array(),
            sample: VehicleSample {
                state: self.state.to_array().to_vec(),
                desired: desired.to_array().to_vec(),
                controls: vec![
                    c.force.x, c.force.y, c.force.z, c.torque.x, c.torque.y, c.torque.z,
                ],
                tracking_error: tracking,
                goal_error: goal,
                sync_error: self.sync_error,
            },
            measures,
        }
    }

    /// The control update at this tick with the neighbour values `neighbours` = `[(a_ij, ξ_j)]`
    /// as received, in sender order, and the pattern in force. Holds the new control and starts a
    /// new ξ segment; returns the update (X^d, Ẋ^d, errors, ξ̇, control, ξ one period later).
    pub fn control_update(
        &mut self,
        neighbours: Vec<(f64, CoordinationVector)>,
        pattern: &FormationPattern,
    ) -> AgentUpdate {
        let refs: Vec<(f64, &CoordinationVector)> =
            neighbours.iter().map(|(a, x)| (*a, x)).collect();
        let mut update = agent_update(&AgentInput {
            xi: &self.xi,
            neighbours: &refs,
            pattern,
            gains: &self.gains,
            place: &self.place,
            state: &self.state,
            params: &self.params,
            tracking: &self.tracking,
            control_period: self.control_period_secs(),
        });
        let values = integrate_xi(
            &self.xi,
            &refs,
            pattern,
            update.tracking_error.squared_norm,
            &self.gains,
            self.dt,
            self.period_ticks,
        );
        if let Some(last) = values.last() {
            update.next_xi = *last;
        }
        if !neighbours.is_empty() {
            self.sync_error = neighbours
                .iter()
                .map(|(_, x)| self.xi.difference(x).norm())
                .fold(0.0, f64::max);
        }
        self.control = update.control;
        self.segment = Some(Segment { elapsed: 0, values });
        update
    }

    /// From tick k to k + 1: the plant one step of dt with the control held, ξ_i along its
    /// segment (held when there is none).
    pub fn step_plant(&mut self) {
        self.state = spacecraft::plant_step(&self.state, &self.control, &self.params, self.dt);
        let Some(seg) = &mut self.segment else { return };
        if let Some(next) = seg.values.get(seg.elapsed) {
            self.xi = *next;
            self.published = next.to_array();
        }
        seg.elapsed += 1;
        if seg.elapsed >= seg.values.len() {
            self.segment = None;
        }
    }
}

/// The heard values as coordination vectors (those that are not one are left out, see
/// [`received_xi`]).
fn heard_xi(heard: &[Heard<'_>]) -> Vec<(f64, CoordinationVector)> {
    heard
        .iter()
        .filter_map(|h| received_xi(h.value).map(|x| (h.weight, x)))
        .collect()
}

impl Law for SpacecraftAgent {
    fn state(&self) -> &[f64] {
        &self.published
    }

    /// [`SpacecraftAgent::control_update`] under the pattern of the step.
    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        let Some(goal) = self.pattern(step.pattern).copied() else {
            return;
        };
        self.control_update(heard_xi(heard), &goal);
    }

    fn advance(&mut self) {
        self.step_plant();
    }

    fn snapshot(&self, pattern: usize) -> Snapshot {
        let Some(goal) = self.pattern(pattern) else {
            return Snapshot {
                xi: self.published.to_vec(),
                vehicle: None,
                measures: Measures::default(),
            };
        };
        let snap = self.snapshot_against(goal);
        Snapshot {
            xi: snap.xi.to_vec(),
            vehicle: Some(snap.sample),
            measures: snap.measures,
        }
    }

    /// A restarted spacecraft resumes its physical state and its instantiation ξ_i where its
    /// last life left them (its last recorded telemetry) and holds no control; the coupling of
    /// (4.10) brings ξ_i back to its neighbours'. Seeding ξ_i from the neighbours instead made
    /// the desired state jump by their disagreement, which mid-maneuver is up to about a degree
    /// of the group rotation (10 m at 500 m); formation feedback (4.8) then stalled the whole
    /// formation while the daughter, saturated at 1 N, braked for minutes. Measured on
    /// `spacecraft-nine` with #4 killed at 300.3 s and restarted at 302.1 s: a 60.7 m
    /// excursion and pattern 1 complete at 1179 s instead of 716 s; resumed, 716 s.
    fn rejoin(&mut self, _heard: &[Heard<'_>]) {
        self.control = NO_CONTROL;
        self.segment = None;
        self.sync_error = 0.0;
    }
}

/// ξ_i over `ticks` ticks of `dt` seconds under (4.8)–(4.11) with the neighbours, the pattern
/// and `e_Ti` held: the value at the end of each tick, each tick being `s` equal RK4 steps of
/// [`virtual_structure::step`], `s = ⌈dt·ρ/2⌉ ≥ 1`, where ρ bounds the fastest rate of the
/// instantiation (the damping `J_F⁻¹(Γ_Gi + Σ_j a_ij D_S)` with `Γ_Gi = D_G + K_F e_Ti`, plus the
/// stiffness frequency).
///
/// [`agent_update`] advances ξ_i by one RK4 step over the whole control
/// period; that is unstable once `h·Γ_Gi > 2.78`, and formation feedback makes `Γ_Gi` grow with
/// the tracking error by design (Fig. 4.4: `Γ_Gi → ∞` stops the instantiation). Stepping tick by
/// tick, in sub-steps when needed, keeps every RK4 step inside its stability region
/// (`h_sub·ρ ≤ 2`) and gives the values between updates on the way.
pub fn integrate_xi(
    start: &CoordinationVector,
    neighbours: &[(f64, &CoordinationVector)],
    pattern: &FormationPattern,
    tracking_error_sq: f64,
    gains: &VirtualStructureGains,
    dt: f64,
    ticks: u64,
) -> Vec<CoordinationVector> {
    let gamma = virtual_structure::goal_feedback_gain(gains, tracking_error_sq);
    let weights: f64 = neighbours.iter().map(|(a, _)| a.abs()).sum();
    let inverse_inertia = gains
        .virtual_inertia
        .try_inverse()
        .map_or(1.0, |m| m.norm())
        .max(1.0);
    let damping = inverse_inertia * (gamma.norm() + weights * gains.sync_damping.norm());
    let stiffness = inverse_inertia
        * (gains.goal_stiffness.norm()
            + gains.goal_attitude_stiffness
            + weights * (gains.sync_stiffness.norm() + gains.sync_attitude_stiffness));
    let rho = damping + stiffness.sqrt();
    let steps = if rho.is_finite() {
        (dt * rho / 2.0).ceil().clamp(1.0, 1e6) as usize
    } else {
        1
    };
    let h = dt / steps as f64;
    let mut xi = *start;
    let mut out = Vec::with_capacity(ticks as usize);
    for _ in 0..ticks {
        for _ in 0..steps {
            xi = virtual_structure::step(&xi, neighbours, pattern, tracking_error_sq, gains, h);
        }
        out.push(xi);
    }
    out
}

/// A neighbour's ξ_j as received: the flat values (noise already added) read back as a
/// coordination vector (quaternion renormalised, canonical). `None` if they are not a valid
/// coordination vector (noise can in principle cancel the quaternion); the value is then not
/// used.
pub fn received_xi(values: &[f64]) -> Option<CoordinationVector> {
    CoordinationVector::from_slice(values).ok()
}

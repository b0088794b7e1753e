//! The per-agent law interface: what every agent kind implements, and what every clock drives.
//!
//! A law holds one agent's own state — its coordination-vector instance ξᵢ and, for a vehicle,
//! its tracker and its simulated plant — and changes it only when a clock calls it, with plain
//! data: the neighbour values it heard ([`Heard`]) and the step ([`Step`]). It never reads a
//! clock, a file or the network. The same object runs under the reference simulator's tick
//! loop, the stepped agent runtime and the wall-clock agent runtime; which values an update
//! hears (delays, dropout, noise, who is alive) is the clock's business, decided by the rules
//! of docs/PROTOCOL.md §9.
//!
//! Per tick (stepped) or per timer (wall) a clock does, for agent i:
//!
//! 1. publish [`Law::state`] for the neighbours;
//! 2. record [`Law::snapshot`] at the ticks that get a telemetry row;
//! 3. if i updates now: [`Law::update`] with the values heard, in sender order;
//! 4. [`Law::advance`] the plant by one tick.
//!
//! A restarted agent is built again from its last recorded snapshot and then
//! [`Law::rejoin`]s with the values its first update would hear. The interface is deliberately
//! plain — slices of `f64` in, slices of `f64` out — so that a law written outside Rust can
//! implement it.

use wire::{AgentId, Measures, VehicleSample};

/// One neighbour value an update heard: who sent it, the link weight (σ_ij or α_ij of the
/// graph in force) and the value as received (delayed, with the link's noise added).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heard<'a> {
    /// The sender.
    pub sender: AgentId,
    /// The weight of the link from the sender.
    pub weight: f64,
    /// The sender's published state as received.
    pub value: &'a [f64],
}

/// When an update happens, as the clock tells it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The tick (stepped mode) or the agent's update counter (wall mode).
    pub tick: u64,
    /// Simulated time of the update, seconds.
    pub time: f64,
    /// The agent's step h in seconds: the time since its previous update, its own control
    /// period (wall mode makes every update, late or not: docs/PROTOCOL.md §9.6).
    pub h: f64,
    /// The formation pattern in force (0-based; 0 for laws without patterns).
    pub pattern: usize,
}

/// What a law shows at one tick: its telemetry row and the measures it reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// ξᵢ as the telemetry records it (for most laws the published state).
    pub xi: Vec<f64>,
    /// The vehicle's record, for laws with a plant.
    pub vehicle: Option<VehicleSample>,
    /// Goal, synchronisation and tracking errors.
    pub measures: Measures,
}

/// One agent's law (module doc).
pub trait Law: Send {
    /// The state this agent publishes for its neighbours now.
    fn state(&self) -> &[f64];

    /// The update at `step` with the neighbour values heard, in sender order.
    fn update(&mut self, step: &Step, heard: &[Heard<'_>]);

    /// From one tick to the next: the plant one tick (the run's `dt`, fixed when the law is
    /// built) with the control held. Laws without a plant keep their state.
    fn advance(&mut self) {}

    /// The telemetry row and measures now, measured against pattern `pattern` (0-based).
    fn snapshot(&self, pattern: usize) -> Snapshot;

    /// A restarted agent's first act, with the values its first update would hear: vehicles
    /// seed ξᵢ from their neighbours; by default the resumed state is kept.
    fn rejoin(&mut self, _heard: &[Heard<'_>]) {}

    /// Why the law cannot go on from its current state (its control does not exist there), if
    /// so; the clock stops the agent with this reason.
    fn failure(&self) -> Option<String> {
        None
    }
}

/// The heard values as the `(weight, value)` pairs of [`crate::consensus`]'s functions.
///
/// ```
/// use control::law::{Heard, pairs};
/// let heard = [Heard { sender: wire::AgentId::from_index(1), weight: 2.0, value: &[0.5] }];
/// assert_eq!(pairs(&heard), vec![(2.0, &[0.5][..])]);
/// ```
pub fn pairs<'a>(heard: &[Heard<'a>]) -> Vec<(f64, &'a [f64])> {
    heard.iter().map(|h| (h.weight, h.value)).collect()
}

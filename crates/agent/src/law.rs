//! What the stepped loop needs from an agent's law, whatever the agent is: an
//! information-only agent of chapter 3 ([`crate::consensus_agent`]), a spacecraft of Sec. 4.2
//! ([`crate::formation_agent`]) or a unicycle robot of Sec. 4.3.3
//! ([`crate::satisficing_agent`]). The loop moves messages and keeps time; the law decides.

use wire::{Measures, VehicleSample};

use crate::graph_view::GraphView;
use crate::mailbox::Mailbox;

/// Message counters the law keeps (docs/PROTOCOL.md §9.2).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UpdateCounters {
    /// Neighbour values used in updates.
    pub received: u64,
    /// Neighbour values lost to dropout when an update wanted them.
    pub dropped: u64,
}

/// An update that cannot complete yet: it waits for `sender`'s value at `stamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Waiting {
    /// The sender, 0-based.
    pub sender: usize,
    /// The stamp wanted.
    pub stamp: u64,
}

/// One agent's law, driven tick by tick by the stepped loop.
pub trait Law: Send {
    /// ξᵢ now, flat (what `State` carries).
    fn xi(&self) -> Vec<f64>;
    /// ξᵢ as telemetry records it (by default what `State` carries).
    fn telemetry_xi(&self) -> Vec<f64> {
        self.xi()
    }
    /// Whether telemetry goes out at every tick, whatever `[record] every` says (the launcher
    /// then keeps every `every`-th for the run folder and uses all of them for a study's
    /// figures).
    fn telemetry_every_tick(&self) -> bool {
        false
    }
    /// Why the law cannot go on (its control does not exist at the current state), if so.
    fn failure(&self) -> Option<String> {
        None
    }
    /// Whether the agent runs its update at tick `k` (its own period and start offset).
    fn updates_at(&self, k: u64) -> bool;
    /// Tries the update of tick `k` under pattern `pattern` (0 for consensus agents): the first
    /// neighbour value still missing, or `Ok` once the update is done (counters included).
    fn try_update(
        &mut self,
        k: u64,
        pattern: usize,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<(), Waiting>;
    /// From tick k to k + 1 after the update (the plant step for vehicles).
    fn advance(&mut self) {}
    /// The telemetry record and the measures of tick now, under pattern `pattern`.
    fn snapshot(&self, pattern: usize) -> (Option<VehicleSample>, Measures);
    /// The counters so far.
    fn counters(&self) -> UpdateCounters;
    /// Whether the law follows the supervisor's pattern sequence (formation agents).
    fn follows_patterns(&self) -> bool {
        false
    }
    /// A rejoining agent's start at tick `k`: vehicles seed ξᵢ from the neighbour values their
    /// first update would use (docs/PROTOCOL.md §9.4); others keep their resumed state.
    fn reseed(
        &mut self,
        _k: u64,
        _mailbox: &Mailbox,
        _view: &mut GraphView,
    ) -> Result<(), Waiting> {
        Ok(())
    }
}

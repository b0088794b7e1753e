//! The states every agent published over a window of ticks, flat — the reference's
//! [`rules::Inbox`].

use rules::{Inbox, Lookup};
use wire::AgentId;

/// Published states at the last `depth` ticks, slot `k mod depth`, agent i at
/// `i·len..(i + 1)·len` of its slot; with who is alive and since when.
#[derive(Debug, Clone)]
pub(super) struct History {
    depth: u64,
    len: usize,
    agents: usize,
    values: Vec<f64>,
    /// Whether each agent is alive.
    pub alive: Vec<bool>,
    /// The first stamp of each agent's current life (0, or its rejoin tick).
    pub join_stamp: Vec<u64>,
}

impl History {
    /// A history of `depth` ticks for `agents` states of `len` numbers, everyone alive.
    pub fn new(depth: u64, agents: usize, len: usize) -> Self {
        let depth = depth.max(1);
        Self {
            depth,
            len,
            agents,
            values: vec![0.0; depth as usize * agents * len],
            alive: vec![true; agents],
            join_stamp: vec![0; agents],
        }
    }

    fn range(&self, agent: AgentId, stamp: u64) -> std::ops::Range<usize> {
        let slot = (stamp % self.depth) as usize;
        let start = (slot * self.agents + agent.index()) * self.len;
        start..start + self.len
    }

    /// Records `agent`'s state of tick `k`.
    pub fn publish(&mut self, agent: AgentId, k: u64, state: &[f64]) {
        let range = self.range(agent, k);
        self.values[range].copy_from_slice(state);
    }

    /// Who is dead, per agent.
    pub fn dead(&self) -> Vec<bool> {
        self.alive.iter().map(|a| !a).collect()
    }
}

impl Inbox for History {
    fn is_dead(&self, sender: AgentId) -> bool {
        !self.alive.get(sender.index()).copied().unwrap_or(false)
    }

    fn join_stamp(&self, sender: AgentId) -> u64 {
        self.join_stamp.get(sender.index()).copied().unwrap_or(0)
    }

    /// The reception rule asks only for publications inside the window, so a wanted value is
    /// always there.
    fn lookup(&self, sender: AgentId, stamp: u64) -> Lookup<'_> {
        Lookup::Ready(&self.values[self.range(sender, stamp)])
    }
}

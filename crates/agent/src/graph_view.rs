//! One agent's view of the interaction graph: the graph scheduled at each tick, with the dead
//! removed and — with `heal = "bypass"` — bypassed (docs/PROTOCOL.md §9.1).

use scenario::{Heal, Scenario};
use topology::{Digraph, Schedule};

/// The in-links of one agent over a run.
#[derive(Debug, Clone)]
pub struct GraphView {
    me: usize,
    graphs: Vec<Digraph>,
    schedule: Schedule,
    heal: Heal,
    cache: Option<(usize, Vec<bool>, Digraph)>,
}

impl GraphView {
    /// Agent `me`'s (0-based) view of `scenario`'s graphs.
    pub fn new(scenario: &Scenario, me: usize) -> Self {
        Self {
            me,
            graphs: scenario.topology.graphs.clone(),
            schedule: scenario.topology.schedule(&scenario.run),
            heal: scenario.topology.heal,
            cache: None,
        }
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.graphs[0].agents()
    }

    /// The links `(sender, weight)` into this agent at tick `k` given who is dead, in sender
    /// order.
    pub fn in_links(&mut self, k: u64, dead: &[bool]) -> Vec<(usize, f64)> {
        let index = self.schedule.graph_at(k);
        let fresh = match &self.cache {
            Some((i, d, _)) => *i != index || d.as_slice() != dead,
            None => true,
        };
        if fresh {
            let graph = self.healed(&self.graphs[index], dead);
            self.cache = Some((index, dead.to_vec(), graph));
        }
        match &self.cache {
            Some((_, _, g)) => g
                .in_neighbours(self.me)
                .iter()
                .map(|e| (e.from, e.weight))
                .collect(),
            None => Vec::new(),
        }
    }

    /// Every sender any graph of the set links to this agent, healed around `dead`.
    pub fn possible_senders(&self, dead: &[bool]) -> Vec<usize> {
        let mut senders: Vec<usize> = self
            .graphs
            .iter()
            .flat_map(|g| {
                let healed = self.healed(g, dead);
                healed
                    .in_neighbours(self.me)
                    .iter()
                    .map(|e| e.from)
                    .collect::<Vec<_>>()
            })
            .collect();
        senders.sort_unstable();
        senders.dedup();
        senders
    }

    fn healed(&self, graph: &Digraph, dead: &[bool]) -> Digraph {
        match self.heal {
            _ if !dead.contains(&true) => graph.clone(),
            Heal::Bypass => graph.bypassing(dead),
            Heal::None => graph.without_agents(dead),
        }
    }
}

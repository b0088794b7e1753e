//! The graph in force at tick k, healed around the dead (docs/PROTOCOL.md §9.1, §9.4).
//!
//! The switching schedule (`topology::Schedule`, realised from the scenario's seed) names the
//! graph of the set in force at each tick. When agents are dead, their links vanish and — with
//! `heal = "bypass"` — each dead agent's live senders are linked to its live receivers
//! ([`topology::Digraph::bypassing`]): a ring heals by joining the two neighbours of the dead.

use std::sync::Arc;

use scenario::{Heal, Scenario};
use topology::Digraph;
use wire::AgentId;

/// **The heal rule**: `graph` with the agents marked in `dead` removed and, with
/// [`Heal::Bypass`], bypassed.
///
/// ```
/// use scenario::Heal;
/// let ring = topology::Digraph::bidirectional_ring(4, 1.0).unwrap();
/// let healed = rules::healed(&ring, &[false, true, false, false], Heal::Bypass);
/// let into_first: Vec<usize> = healed.in_neighbours(0).iter().map(|e| e.from).collect();
/// assert_eq!(into_first, [2, 3]); // agent 1 now hears agent 3 in place of the dead agent 2
/// let cut = rules::healed(&ring, &[false, true, false, false], Heal::None);
/// assert_eq!(cut.in_neighbours(0).len(), 1);
/// ```
pub fn healed(graph: &Digraph, dead: &[bool], heal: Heal) -> Digraph {
    match heal {
        _ if !dead.contains(&true) => graph.clone(),
        Heal::Bypass => graph.bypassing(dead),
        Heal::None => graph.without_agents(dead),
    }
}

/// A scenario's graphs over a run: the set, the realised switching schedule and the heal rule.
#[derive(Debug, Clone)]
pub struct Graphs {
    graphs: Vec<Digraph>,
    schedule: topology::Schedule,
    heal: Heal,
}

impl Graphs {
    /// The graphs of `scenario`.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            graphs: scenario.topology.graphs.clone(),
            schedule: scenario.topology.schedule(&scenario.run),
            heal: scenario.topology.heal,
        }
    }

    /// Number of agents.
    pub fn agents(&self) -> usize {
        self.graphs.first().map_or(0, Digraph::agents)
    }

    /// The index (0-based) in the set of the graph scheduled at tick `k`.
    pub fn index_at(&self, k: u64) -> usize {
        self.schedule.graph_at(k)
    }

    /// The graph in force at tick `k` given who is `dead`: scheduled, then healed.
    pub fn in_force(&self, k: u64, dead: &[bool]) -> Digraph {
        healed(&self.graphs[self.index_at(k)], dead, self.heal)
    }

    /// Every sender any graph of the set links to `me`, healed around `dead`, in order: whom
    /// an agent must listen to.
    pub fn possible_senders(&self, me: AgentId, dead: &[bool]) -> Vec<AgentId> {
        let mut senders: Vec<usize> = self
            .graphs
            .iter()
            .flat_map(|g| {
                healed(g, dead, self.heal)
                    .in_neighbours(me.index())
                    .iter()
                    .map(|e| e.from)
                    .collect::<Vec<_>>()
            })
            .collect();
        senders.sort_unstable();
        senders.dedup();
        senders.into_iter().map(AgentId::from_index).collect()
    }
}

/// The graph in force, rebuilt only when the scheduled graph or the dead change.
#[derive(Debug, Clone, Default)]
pub struct GraphCache {
    key: Option<(usize, Vec<bool>)>,
    graph: Option<Arc<Digraph>>,
}

impl GraphCache {
    /// The graph of `graphs` in force at tick `k` given `dead`, and whether the scheduled graph
    /// changed since the previous call (`None` on the first call).
    pub fn at(&mut self, graphs: &Graphs, k: u64, dead: &[bool]) -> (Arc<Digraph>, Option<bool>) {
        let index = graphs.index_at(k);
        let switched = self.key.as_ref().map(|(old, _)| *old != index);
        let fresh = match &self.key {
            Some((i, d)) => *i != index || d.as_slice() != dead,
            None => true,
        };
        match &self.graph {
            Some(graph) if !fresh => (Arc::clone(graph), switched),
            _ => {
                let graph = Arc::new(graphs.in_force(k, dead));
                self.key = Some((index, dead.to_vec()));
                self.graph = Some(Arc::clone(&graph));
                (graph, switched)
            }
        }
    }
}

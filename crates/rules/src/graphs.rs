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
use wire::keys::{self, RunId};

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
    pub fn of<L>(scenario: &Scenario<L>) -> Self {
        Self {
            graphs: scenario.topology.graphs().to_vec(),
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

/// **The watch rule**: whose liveliness an agent watches, that is whose death it notices and
/// reports (`NeighbourLost`, docs/PROTOCOL.md §9.4) — the deaths that can change what it hears.
///
/// With `heal = "bypass"` a death anywhere along a chain of dead agents can link a new sender to
/// an agent, so every agent watches every other. Without healing a death only removes the dead
/// agent's links, so an agent watches its possible senders (in any graph of the set) and nobody
/// else: with N agents each then knows a few tokens instead of N, which is what lets a
/// thousand processes start (every token an agent knows costs it a match against all the
/// others in Zenoh's resource tree).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Watched {
    /// Every agent.
    Every,
    /// Only these agents, in order.
    Only(Vec<AgentId>),
}

impl Watched {
    /// Whether `agent` is among the watched.
    pub fn contains(&self, agent: AgentId) -> bool {
        match self {
            Watched::Every => true,
            Watched::Only(agents) => agents.contains(&agent),
        }
    }

    /// The liveliness keys of run `run` that agent `me` subscribes to for these agents (one
    /// wildcard for [`Watched::Every`], one key per other agent otherwise).
    ///
    /// ```
    /// use rules::Watched;
    /// use wire::AgentId;
    /// use wire::keys::RunId;
    /// let run = RunId::new("r").unwrap();
    /// let [one, two] = [1, 2].map(|i| AgentId::new(i).unwrap());
    /// assert_eq!(Watched::Only(vec![one, two]).liveliness_keys(&run, one).len(), 1);
    /// assert_eq!(Watched::Every.liveliness_keys(&run, one).len(), 1);
    /// ```
    pub fn liveliness_keys(&self, run: &RunId, me: AgentId) -> Vec<String> {
        match self {
            Watched::Every => vec![keys::agent_alive_all(run)],
            Watched::Only(agents) => agents
                .iter()
                .filter(|&&agent| agent != me)
                .map(|&agent| keys::agent_alive(run, agent))
                .collect(),
        }
    }
}

impl Graphs {
    /// Whose liveliness `me` watches (the watch rule, [`Watched`]).
    ///
    /// ```
    /// use rules::{Graphs, Watched};
    /// use wire::AgentId;
    /// let text = "name = \"ring\"\n[run]\nduration = 1.0\n[topology]\nkind = \"bidirectional-ring\"\nagents = 5\nheal = \"none\"\n[consensus]\ninitial = [1, 2, 3, 4, 5]\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let me = AgentId::new(1).unwrap();
    /// let watched = Graphs::of(&scenario).watched_by(me);
    /// assert_eq!(watched, Watched::Only(vec![AgentId::new(2).unwrap(), AgentId::new(5).unwrap()]));
    /// ```
    pub fn watched_by(&self, me: AgentId) -> Watched {
        match self.heal {
            Heal::Bypass => Watched::Every,
            Heal::None => Watched::Only(self.possible_senders(me, &[])),
        }
    }

    /// The agents that watch `agent` (the inverse of [`Graphs::watched_by`]): whose reports of
    /// its death make its detection complete.
    pub fn watchers_of(&self, agent: AgentId) -> Watched {
        match self.heal {
            Heal::Bypass => Watched::Every,
            Heal::None => Watched::Only(
                AgentId::all(self.agents())
                    .filter(|&receiver| {
                        self.graphs.iter().any(|g| {
                            g.in_neighbours(receiver.index())
                                .iter()
                                .any(|e| e.from == agent.index())
                        })
                    })
                    .collect(),
            ),
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn ring_of(agents: usize, kind: &str, heal: &str) -> Graphs {
        let initial: Vec<String> = (1..=agents).map(|i| i.to_string()).collect();
        let text = format!(
            "name = \"g\"\n[run]\nduration = 1.0\n[topology]\nkind = \"{kind}\"\nagents = {agents}\nheal = \"{heal}\"\n[consensus]\ninitial = [{}]\n",
            initial.join(", ")
        );
        Graphs::of(&laws::Scenario::from_toml_str(&text, "g.toml").expect("valid"))
    }

    #[test]
    fn without_healing_the_watchers_of_an_agent_are_exactly_those_that_watch_it() {
        for kind in ["bidirectional-ring", "ring", "star", "line", "complete"] {
            let graphs = ring_of(7, kind, "none");
            for agent in AgentId::all(7) {
                let Watched::Only(watchers) = graphs.watchers_of(agent) else {
                    panic!("no healing watches only some agents");
                };
                for other in AgentId::all(7) {
                    assert_eq!(
                        watchers.contains(&other),
                        graphs.watched_by(other).contains(agent),
                        "{kind}: {other} watching {agent}"
                    );
                }
            }
        }
        let ring = ring_of(1000, "bidirectional-ring", "none");
        let one = AgentId::new(1).expect("nonzero");
        let both = |a, b| Watched::Only(vec![AgentId::new(a).unwrap(), AgentId::new(b).unwrap()]);
        assert_eq!(ring.watched_by(one), both(2, 1000));
        assert_eq!(ring.watchers_of(one), both(2, 1000));
    }

    #[test]
    fn with_healing_every_agent_watches_every_other() {
        let graphs = ring_of(5, "bidirectional-ring", "bypass");
        let one = AgentId::new(1).expect("nonzero");
        assert_eq!(graphs.watched_by(one), Watched::Every);
        assert_eq!(graphs.watchers_of(one), Watched::Every);
    }
}

//! Directed weighted interaction graphs (Sec. 3.2).
//!
//! Node `i` (0-based here, agent `i + 1` to a user) is agent A_{i+1}. An edge `from → to` with
//! weight σ > 0 means that `to` receives information from `from`: in the dissertation's matrix
//! convention (3.4) it is the entry `c[to][from] = σ` (row = receiver). In-neighbour lists are
//! kept sorted by sender so that every consumer visits neighbours in the same order — the
//! reference simulator and the distributed agents must add floating-point terms identically.

use std::collections::HashSet;
use std::fmt;

use serde::{Deserialize, Serialize};

/// One directed information link `from → to` with a positive weight (σ_ij or α_ij).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Sender, 0-based.
    pub from: usize,
    /// Receiver, 0-based.
    pub to: usize,
    /// The weighting factor σ_{to,from} of (3.3) or α_{to,from} of (3.1); finite and > 0.
    pub weight: f64,
}

/// Why a graph could not be built. Agent numbers in messages are 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// A graph needs at least one agent.
    #[error("a graph needs at least one agent")]
    NoAgents,
    /// An edge names an agent outside 1…n.
    #[error("agent {} is outside 1…{agents}", .index + 1)]
    AgentOutOfRange {
        /// The offending 0-based index.
        index: usize,
        /// Number of agents.
        agents: usize,
    },
    /// An edge from an agent to itself (self weights are not edges).
    #[error("agent {} has an edge to itself; self weights are not graph edges", .agent + 1)]
    SelfLoop {
        /// The 0-based agent.
        agent: usize,
    },
    /// A weight that is zero, negative or not finite.
    #[error("the weight of edge {} → {} is {weight}; weights must be finite and > 0", .from + 1, .to + 1)]
    BadWeight {
        /// Sender.
        from: usize,
        /// Receiver.
        to: usize,
        /// The weight given.
        weight: f64,
    },
    /// The same directed edge given twice.
    #[error("edge {} → {} is given twice", .from + 1, .to + 1)]
    DuplicateEdge {
        /// Sender.
        from: usize,
        /// Receiver.
        to: usize,
    },
    /// Graphs joined into one (a union) are on different numbers of agents.
    #[error(
        "cannot join a graph on {got} agents with graphs on {expected} agents; every graph of a \
         set must be on the same agents"
    )]
    AgentCountMismatch {
        /// Agents of the first graph.
        expected: usize,
        /// Agents of the graph that differs.
        got: usize,
    },
    /// An adjacency matrix that is not square.
    #[error("adjacency row {} has {got} entries, expected {expected} (the matrix must be square)", .row + 1)]
    NotSquare {
        /// The 0-based row.
        row: usize,
        /// Entries in that row.
        got: usize,
        /// Number of rows.
        expected: usize,
    },
}

/// A directed weighted graph on `n` agents with sorted in-neighbour lists.
#[derive(Debug, Clone, PartialEq)]
pub struct Digraph {
    agents: usize,
    /// Edges sorted by (to, from).
    edges: Vec<Edge>,
    /// `in_start[i]..in_start[i + 1]` indexes `edges` for receiver `i`.
    in_start: Vec<usize>,
}

impl Digraph {
    /// Builds a graph from edges, validating ids, weights and duplicates.
    ///
    /// ```
    /// use topology::{Digraph, Edge};
    /// let g = Digraph::new(3, [Edge { from: 0, to: 1, weight: 1.0 }]).unwrap();
    /// assert_eq!(g.in_neighbours(1), &[Edge { from: 0, to: 1, weight: 1.0 }]);
    /// assert!(g.in_neighbours(0).is_empty());
    /// ```
    pub fn new(agents: usize, edges: impl IntoIterator<Item = Edge>) -> Result<Self, GraphError> {
        if agents == 0 {
            return Err(GraphError::NoAgents);
        }
        let mut list: Vec<Edge> = Vec::new();
        for e in edges {
            for index in [e.from, e.to] {
                if index >= agents {
                    return Err(GraphError::AgentOutOfRange { index, agents });
                }
            }
            if e.from == e.to {
                return Err(GraphError::SelfLoop { agent: e.from });
            }
            if !(e.weight.is_finite() && e.weight > 0.0) {
                return Err(GraphError::BadWeight {
                    from: e.from,
                    to: e.to,
                    weight: e.weight,
                });
            }
            list.push(e);
        }
        list.sort_by_key(|e| (e.to, e.from));
        if let Some(w) = list
            .windows(2)
            .find(|w| (w[0].to, w[0].from) == (w[1].to, w[1].from))
        {
            return Err(GraphError::DuplicateEdge {
                from: w[0].from,
                to: w[0].to,
            });
        }
        let mut in_start = vec![0; agents + 1];
        for e in &list {
            in_start[e.to + 1] += 1;
        }
        for i in 0..agents {
            in_start[i + 1] += in_start[i];
        }
        Ok(Self {
            agents,
            edges: list,
            in_start,
        })
    }

    /// Builds a graph from an adjacency matrix, row = receiver: `rows[i][j] = σ_ij` is the weight
    /// with which agent i+1 listens to agent j+1, the convention of C in (3.4). Zero entries are
    /// absent links; the diagonal must be zero.
    ///
    /// ```
    /// use topology::Digraph;
    /// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
    /// assert_eq!(g.in_neighbours(0)[0].from, 1);
    /// assert_eq!(g.in_neighbours(0)[0].weight, 1.5);
    /// ```
    pub fn from_adjacency(rows: &[Vec<f64>]) -> Result<Self, GraphError> {
        let n = rows.len();
        let mut edges = Vec::new();
        for (to, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(GraphError::NotSquare {
                    row: to,
                    got: row.len(),
                    expected: n,
                });
            }
            for (from, &weight) in row.iter().enumerate() {
                if weight == 0.0 {
                    continue;
                }
                if from == to {
                    return Err(GraphError::SelfLoop { agent: to });
                }
                edges.push(Edge { from, to, weight });
            }
        }
        Self::new(n, edges)
    }

    /// The directed ring 1 → 2 → … → n → 1 (agent i+1 listens to agent i).
    ///
    /// ```
    /// let g = topology::Digraph::ring(4, 1.0).unwrap();
    /// assert_eq!(g.in_neighbours(0)[0].from, 3);
    /// ```
    pub fn ring(agents: usize, weight: f64) -> Result<Self, GraphError> {
        let edges = (0..agents).map(|i| Edge {
            from: i,
            to: (i + 1) % agents,
            weight,
        });
        Self::new(agents, edges.filter(|e| e.from != e.to))
    }

    /// The bidirectional ring of Sec. 4.2.2: each agent listens to both ring neighbours.
    ///
    /// ```
    /// let g = topology::Digraph::bidirectional_ring(6, 1.0).unwrap();
    /// let senders: Vec<usize> = g.in_neighbours(0).iter().map(|e| e.from).collect();
    /// assert_eq!(senders, vec![1, 5]);
    /// ```
    pub fn bidirectional_ring(agents: usize, weight: f64) -> Result<Self, GraphError> {
        Ok(Self::ring(agents, weight)?.bidirectional())
    }

    /// The directed line 1 → 2 → … → n: agent 1 leads, each agent listens to its predecessor.
    ///
    /// ```
    /// let g = topology::Digraph::line(3, 1.0).unwrap();
    /// assert!(g.in_neighbours(0).is_empty());
    /// assert_eq!(g.in_neighbours(2)[0].from, 1);
    /// ```
    pub fn line(agents: usize, weight: f64) -> Result<Self, GraphError> {
        Self::new(
            agents,
            (1..agents).map(|i| Edge {
                from: i - 1,
                to: i,
                weight,
            }),
        )
    }

    /// The star with hub agent 1: every other agent listens to agent 1.
    ///
    /// ```
    /// let g = topology::Digraph::star(4, 1.0).unwrap();
    /// assert!((1..4).all(|i| g.in_neighbours(i)[0].from == 0));
    /// ```
    pub fn star(agents: usize, weight: f64) -> Result<Self, GraphError> {
        Self::new(
            agents,
            (1..agents).map(|i| Edge {
                from: 0,
                to: i,
                weight,
            }),
        )
    }

    /// The complete graph: every agent listens to every other.
    ///
    /// ```
    /// let g = topology::Digraph::complete(4, 1.0).unwrap();
    /// assert_eq!(g.edges().len(), 12);
    /// ```
    pub fn complete(agents: usize, weight: f64) -> Result<Self, GraphError> {
        let edges = (0..agents)
            .flat_map(|to| (0..agents).map(move |from| (from, to)))
            .filter(|(from, to)| from != to)
            .map(|(from, to)| Edge { from, to, weight });
        Self::new(agents, edges)
    }

    /// This graph with every missing reverse edge added (with the forward edge's weight).
    ///
    /// ```
    /// let g = topology::Digraph::line(3, 2.0).unwrap().bidirectional();
    /// assert_eq!(g.edges().len(), 4);
    /// ```
    pub fn bidirectional(&self) -> Self {
        let mut edges = self.edges.clone();
        for e in &self.edges {
            if !self.has_edge(e.to, e.from) {
                edges.push(Edge {
                    from: e.to,
                    to: e.from,
                    weight: e.weight,
                });
            }
        }
        Self::rebuilt(self.agents, edges)
    }

    /// Number of agents n.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// All edges, sorted by (receiver, sender).
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The links into agent `to`, sorted by sender: the neighbour list of (3.1)/(3.3).
    pub fn in_neighbours(&self, to: usize) -> &[Edge] {
        &self.edges[self.in_start[to]..self.in_start[to + 1]]
    }

    /// Whether the link `from → to` exists.
    pub fn has_edge(&self, from: usize, to: usize) -> bool {
        self.in_neighbours(to)
            .binary_search_by_key(&from, |e| e.from)
            .is_ok()
    }

    /// The weight of `from → to`, if present.
    pub fn weight(&self, from: usize, to: usize) -> Option<f64> {
        let list = self.in_neighbours(to);
        list.binary_search_by_key(&from, |e| e.from)
            .ok()
            .map(|k| list[k].weight)
    }

    /// The union of graphs on the same agents (Sec. 3.2): the union of the edge sets. Where
    /// several graphs have the same edge, the first graph's weight is kept. An empty list is
    /// [`GraphError::NoAgents`]; graphs on different numbers of agents are
    /// [`GraphError::AgentCountMismatch`].
    ///
    /// ```
    /// use topology::Digraph;
    /// let a = Digraph::line(3, 1.0).unwrap();
    /// let b = Digraph::star(3, 1.0).unwrap();
    /// assert_eq!(Digraph::union(&[a, b]).unwrap().edges().len(), 3);
    /// ```
    pub fn union(graphs: &[Digraph]) -> Result<Self, GraphError> {
        let agents = graphs.first().map_or(0, |g| g.agents);
        let mut edges: Vec<Edge> = Vec::new();
        let mut present: HashSet<(usize, usize)> = HashSet::new();
        for g in graphs {
            if g.agents != agents {
                return Err(GraphError::AgentCountMismatch {
                    expected: agents,
                    got: g.agents,
                });
            }
            for e in &g.edges {
                if present.insert((e.from, e.to)) {
                    edges.push(*e);
                }
            }
        }
        Self::new(agents, edges)
    }

    /// The graph left when the agents marked in `dead` have failed, healed by bypassing them:
    /// each dead agent's links are removed and, for every live in-neighbour p and live
    /// out-neighbour s of a dead agent (p ≠ s, through chains of dead agents), the link p → s is
    /// added if absent, with the weight of the dead agent's link into s. On a bidirectional ring
    /// this joins the two neighbours of a failed agent (Sec. 4.2.2's ring stays a ring). Dead
    /// agents keep their index and become isolated.
    ///
    /// ```
    /// use topology::Digraph;
    /// let g = Digraph::bidirectional_ring(5, 1.0).unwrap();
    /// let healed = g.bypassing(&[false, false, true, false, false]);
    /// assert!(healed.has_edge(1, 3) && healed.has_edge(3, 1));
    /// assert!(healed.in_neighbours(2).is_empty());
    /// ```
    pub fn bypassing(&self, dead: &[bool]) -> Self {
        let is_dead = |i: usize| dead.get(i).copied().unwrap_or(false);
        let mut edges: Vec<Edge> = self
            .edges
            .iter()
            .filter(|e| !is_dead(e.from) && !is_dead(e.to))
            .copied()
            .collect();
        let mut present: HashSet<(usize, usize)> = edges.iter().map(|e| (e.from, e.to)).collect();
        for j in (0..self.agents).filter(|&j| is_dead(j)) {
            // Live senders that reach j through dead agents only.
            let mut senders = Vec::new();
            let mut stack = vec![j];
            let mut seen = vec![false; self.agents];
            seen[j] = true;
            while let Some(d) = stack.pop() {
                for e in self.in_neighbours(d) {
                    if !seen[e.from] {
                        seen[e.from] = true;
                        if is_dead(e.from) {
                            stack.push(e.from);
                        } else {
                            senders.push(e.from);
                        }
                    }
                }
            }
            for out in self.edges.iter().filter(|e| e.from == j && !is_dead(e.to)) {
                for &p in &senders {
                    if p != out.to && present.insert((p, out.to)) {
                        edges.push(Edge {
                            from: p,
                            to: out.to,
                            weight: out.weight,
                        });
                    }
                }
            }
        }
        Self::rebuilt(self.agents, edges)
    }

    /// The graph left when the agents marked in `dead` have failed, without healing: their
    /// links are removed and nothing is added. Dead agents keep their index.
    ///
    /// ```
    /// use topology::Digraph;
    /// let g = Digraph::bidirectional_ring(4, 1.0).unwrap();
    /// assert_eq!(g.without_agents(&[true, false, false, false]).edges().len(), 4);
    /// ```
    pub fn without_agents(&self, dead: &[bool]) -> Self {
        let is_dead = |i: usize| dead.get(i).copied().unwrap_or(false);
        let edges = self
            .edges
            .iter()
            .filter(|e| !is_dead(e.from) && !is_dead(e.to))
            .copied();
        Self::rebuilt(self.agents, edges.collect())
    }

    /// Rebuilds from edges known to be valid (taken from valid graphs on the same agents).
    fn rebuilt(agents: usize, edges: Vec<Edge>) -> Self {
        match Self::new(agents, edges) {
            Ok(g) => g,
            // Invariant: every edge came from a valid graph on `agents` agents and duplicates
            // were filtered before; failing here is a bug in this module.
            Err(e) => unreachable!("rebuilding a valid graph failed: {e}"),
        }
    }
}

impl fmt::Display for Digraph {
    /// Lists the edges 1-based, as `1→2 (1.5)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> = self
            .edges
            .iter()
            .map(|e| format!("{}→{} ({})", e.from + 1, e.to + 1, e.weight))
            .collect();
        write!(f, "{} agents: {}", self.agents, parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_graphs_are_rejected_with_one_based_messages() {
        let e = Digraph::new(
            3,
            [Edge {
                from: 0,
                to: 3,
                weight: 1.0,
            }],
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "agent 4 is outside 1…3");
        let e = Digraph::new(
            3,
            [Edge {
                from: 1,
                to: 1,
                weight: 1.0,
            }],
        )
        .unwrap_err();
        assert!(e.to_string().contains("agent 2 has an edge to itself"));
        let e = Digraph::new(
            2,
            [Edge {
                from: 0,
                to: 1,
                weight: -1.0,
            }],
        )
        .unwrap_err();
        assert!(e.to_string().contains("1 → 2 is -1"));
        let twice = [
            Edge {
                from: 0,
                to: 1,
                weight: 1.0,
            },
            Edge {
                from: 0,
                to: 1,
                weight: 2.0,
            },
        ];
        assert!(matches!(
            Digraph::new(2, twice),
            Err(GraphError::DuplicateEdge { .. })
        ));
        assert!(matches!(
            Digraph::from_adjacency(&[vec![0.0, 1.0], vec![1.0]]),
            Err(GraphError::NotSquare { row: 1, .. })
        ));
        let mixed = [
            Digraph::ring(3, 1.0).unwrap(),
            Digraph::ring(4, 1.0).unwrap(),
        ];
        let e = Digraph::union(&mixed).unwrap_err();
        assert_eq!(
            e,
            GraphError::AgentCountMismatch {
                expected: 3,
                got: 4
            }
        );
        assert!(
            e.to_string()
                .contains("graph on 4 agents with graphs on 3 agents")
        );
        assert_eq!(Digraph::union(&[]), Err(GraphError::NoAgents));
    }

    #[test]
    fn in_neighbours_are_sorted_by_sender() {
        let g = Digraph::new(
            4,
            [
                Edge {
                    from: 3,
                    to: 0,
                    weight: 1.0,
                },
                Edge {
                    from: 1,
                    to: 0,
                    weight: 2.0,
                },
                Edge {
                    from: 2,
                    to: 0,
                    weight: 3.0,
                },
            ],
        )
        .unwrap();
        let senders: Vec<usize> = g.in_neighbours(0).iter().map(|e| e.from).collect();
        assert_eq!(senders, vec![1, 2, 3]);
        assert_eq!(g.weight(2, 0), Some(3.0));
        assert_eq!(g.weight(0, 2), None);
    }

    #[test]
    fn bypassing_two_adjacent_dead_agents_keeps_the_ring_closed() {
        let g = Digraph::bidirectional_ring(6, 1.0).unwrap();
        let dead = [false, false, true, true, false, false];
        let h = g.bypassing(&dead);
        assert!(h.has_edge(1, 4) && h.has_edge(4, 1));
        assert_eq!(h.edges().len(), 8); // a 4-ring, bidirectional
    }
}

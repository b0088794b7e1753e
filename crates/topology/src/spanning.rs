//! Spanning trees and their roots (Sec. 3.2, Lemma 3.3.1, Thm 3.3.2/3.3.5).
//!
//! A graph has a spanning tree iff some node has a directed path to every other node; those
//! nodes are its *roots*. They are computed from the strongly connected components (petgraph's
//! condensation): a spanning tree exists iff exactly one component receives no link from any
//! other component (a *source* component), and the roots are that component's nodes. Only the
//! roots' initial values enter the consensus equilibrium (Sec. 3.3.1, "Equilibrium Points").

use petgraph::Direction;
use petgraph::algo::condensation;
use petgraph::graph::DiGraph;

use crate::graph::Digraph;

/// Whether a graph has a spanning tree, and its roots (0-based, increasing).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpanningVerdict {
    /// Some node has a directed path to every other node.
    pub has_spanning_tree: bool,
    /// The nodes with a directed path to every other node; empty without a spanning tree.
    pub roots: Vec<usize>,
}

impl Digraph {
    /// This graph as a petgraph graph: node `i` is agent `i`, an edge `from → to` carries its
    /// weight.
    pub fn to_petgraph(&self) -> DiGraph<usize, f64> {
        let mut g = DiGraph::with_capacity(self.agents(), self.edges().len());
        let nodes: Vec<_> = (0..self.agents()).map(|i| g.add_node(i)).collect();
        for e in self.edges() {
            g.add_edge(nodes[e.from], nodes[e.to], e.weight);
        }
        g
    }

    /// The source components: the strongly connected components that receive no link from
    /// any other component, each as its sorted 0-based nodes, ordered by their smallest node.
    /// By Lemma 3.3.1 their number is the multiplicity of the zero eigenvalue of C (3.4).
    ///
    /// ```
    /// use topology::Digraph;
    /// // Two directed rings that do not talk to each other: two source components.
    /// let g = Digraph::from_adjacency(&[
    ///     vec![0.0, 1.0, 0.0, 0.0],
    ///     vec![1.0, 0.0, 0.0, 0.0],
    ///     vec![0.0, 0.0, 0.0, 1.0],
    ///     vec![0.0, 0.0, 1.0, 0.0],
    /// ])
    /// .unwrap();
    /// assert_eq!(g.source_components(), vec![vec![0, 1], vec![2, 3]]);
    /// ```
    pub fn source_components(&self) -> Vec<Vec<usize>> {
        let condensed = condensation(self.to_petgraph(), true);
        let mut sources: Vec<Vec<usize>> = condensed
            .externals(Direction::Incoming)
            .map(|c| {
                let mut nodes = condensed[c].clone();
                nodes.sort_unstable();
                nodes
            })
            .collect();
        sources.sort();
        sources
    }

    /// The roots: the nodes with a directed path to every other node (0-based, increasing).
    /// Empty iff the graph has no spanning tree.
    ///
    /// ```
    /// use topology::Digraph;
    /// assert_eq!(Digraph::line(4, 1.0).unwrap().roots(), vec![0]);
    /// assert_eq!(Digraph::ring(3, 1.0).unwrap().roots(), vec![0, 1, 2]);
    /// ```
    pub fn roots(&self) -> Vec<usize> {
        let mut sources = self.source_components();
        match sources.len() {
            1 => sources.remove(0),
            _ => Vec::new(),
        }
    }

    /// Whether the graph has (contains) a spanning tree: a directed tree of its edges that
    /// reaches every node (Sec. 3.2). The condition of Thm 3.3.2 (continuous) and Thm 3.3.5
    /// (discrete) for consensus under a fixed topology.
    ///
    /// ```
    /// use topology::Digraph;
    /// assert!(Digraph::star(5, 1.0).unwrap().has_spanning_tree());
    /// assert!(!Digraph::new(2, []).unwrap().has_spanning_tree());
    /// ```
    pub fn has_spanning_tree(&self) -> bool {
        self.source_components().len() == 1
    }

    /// [`has_spanning_tree`](Self::has_spanning_tree) and [`roots`](Self::roots) together.
    pub fn spanning_verdict(&self) -> SpanningVerdict {
        let roots = self.roots();
        SpanningVerdict {
            has_spanning_tree: !roots.is_empty(),
            roots,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Edge;

    /// Whether `root` reaches every node, by a plain breadth-first search: an independent check
    /// of the condensation-based roots.
    fn reaches_all(g: &Digraph, root: usize) -> bool {
        let mut seen = vec![false; g.agents()];
        seen[root] = true;
        let mut queue = vec![root];
        while let Some(u) = queue.pop() {
            for e in g.edges().iter().filter(|e| e.from == u) {
                if !seen[e.to] {
                    seen[e.to] = true;
                    queue.push(e.to);
                }
            }
        }
        seen.iter().all(|&s| s)
    }

    #[test]
    fn builders_have_the_expected_roots() {
        for n in 2..7 {
            let all: Vec<usize> = (0..n).collect();
            assert_eq!(Digraph::ring(n, 1.0).unwrap().roots(), all, "ring {n}");
            assert_eq!(Digraph::bidirectional_ring(n, 1.0).unwrap().roots(), all);
            assert_eq!(Digraph::complete(n, 1.0).unwrap().roots(), all);
            assert_eq!(Digraph::line(n, 1.0).unwrap().roots(), vec![0], "line {n}");
            assert_eq!(Digraph::star(n, 1.0).unwrap().roots(), vec![0], "star {n}");
        }
        // A single agent trivially has a spanning tree rooted at itself.
        assert_eq!(Digraph::new(1, []).unwrap().roots(), vec![0]);
    }

    #[test]
    fn two_disjoint_rings_have_no_spanning_tree() {
        let ring = |offset: usize| {
            (0..3).map(move |i| Edge {
                from: offset + i,
                to: offset + (i + 1) % 3,
                weight: 1.0,
            })
        };
        let g = Digraph::new(6, ring(0).chain(ring(3))).unwrap();
        assert!(!g.has_spanning_tree());
        assert!(g.roots().is_empty());
        assert_eq!(g.source_components(), vec![vec![0, 1, 2], vec![3, 4, 5]]);
        // One link between them gives a spanning tree rooted at the sending ring.
        let joined = Digraph::union(&[
            g,
            Digraph::new(
                6,
                [Edge {
                    from: 2,
                    to: 4,
                    weight: 1.0,
                }],
            )
            .unwrap(),
        ])
        .unwrap();
        assert_eq!(joined.roots(), vec![0, 1, 2]);
    }

    #[test]
    fn the_six_vehicle_example_is_rooted_at_agents_one_and_two() {
        // Sec. 3.3.1, Fig. 3.5 (row = receiver).
        let g = Digraph::from_adjacency(&[
            vec![0.0, 1.5, 0.0, 0.0, 0.0, 0.0],
            vec![2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![0.9, 0.0, 0.0, 0.0, 1.9, 0.0],
            vec![0.0, 1.2, 0.0, 0.0, 0.0, 1.3],
            vec![0.0, 0.0, 1.4, 1.8, 0.0, 0.0],
            vec![0.0, 0.0, 0.0, 0.0, 0.7, 0.0],
        ])
        .unwrap();
        let verdict = g.spanning_verdict();
        assert!(verdict.has_spanning_tree);
        assert_eq!(verdict.roots, vec![0, 1]);
        for i in 0..6 {
            assert_eq!(
                reaches_all(&g, i),
                verdict.roots.contains(&i),
                "agent {}",
                i + 1
            );
        }
    }

    #[test]
    fn roots_agree_with_breadth_first_search_on_all_small_graphs() {
        // Every digraph on 3 nodes (2^6 edge sets).
        let pairs: Vec<(usize, usize)> = (0..3)
            .flat_map(|a| (0..3).map(move |b| (a, b)))
            .filter(|(a, b)| a != b)
            .collect();
        for mask in 0u32..(1 << pairs.len()) {
            let edges = pairs
                .iter()
                .enumerate()
                .filter(|(k, _)| mask & (1 << k) != 0)
                .map(|(_, &(from, to))| Edge {
                    from,
                    to,
                    weight: 1.0,
                });
            let g = Digraph::new(3, edges).unwrap();
            let expected: Vec<usize> = (0..3).filter(|&i| reaches_all(&g, i)).collect();
            assert_eq!(g.roots(), expected, "edge mask {mask:06b}");
            assert_eq!(g.has_spanning_tree(), !expected.is_empty());
        }
    }
}

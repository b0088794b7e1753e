//! The dissertation's worked examples as graphs and initial states, for tests and doc examples.

use crate::graph::Digraph;

/// The adjacency matrix of Sec. 3.3.1 (Fig. 3.5), row = receiver: σ_ij off the diagonal of C.
pub const SIX_VEHICLES_ADJACENCY: [[f64; 6]; 6] = [
    [0.0, 1.5, 0.0, 0.0, 0.0, 0.0],
    [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9, 0.0, 0.0, 0.0, 1.9, 0.0],
    [0.0, 1.2, 0.0, 0.0, 0.0, 1.3],
    [0.0, 0.0, 1.4, 1.8, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.7, 0.0],
];

/// The six-vehicle rendezvous graph of Sec. 3.3.1 (Fig. 3.5); roots: agents 1 and 2.
///
/// ```
/// assert_eq!(topology::examples::six_vehicles().roots(), vec![0, 1]);
/// ```
pub fn six_vehicles() -> Digraph {
    let rows: Vec<Vec<f64>> = SIX_VEHICLES_ADJACENCY.iter().map(|r| r.to_vec()).collect();
    match Digraph::from_adjacency(&rows) {
        Ok(g) => g,
        // Invariant: the constant above is a valid adjacency matrix (tested).
        Err(e) => unreachable!("the Sec. 3.3.1 adjacency is invalid: {e}"),
    }
}

/// The graph of Fig. 3.7: Fig. 3.5 without the link from agent 2 to agent 1; root: agent 1.
///
/// ```
/// assert_eq!(topology::examples::six_vehicles_without_link_2_to_1().roots(), vec![0]);
/// ```
pub fn six_vehicles_without_link_2_to_1() -> Digraph {
    let mut rows: Vec<Vec<f64>> = SIX_VEHICLES_ADJACENCY.iter().map(|r| r.to_vec()).collect();
    rows[0][1] = 0.0;
    match Digraph::from_adjacency(&rows) {
        Ok(g) => g,
        // Invariant: removing a link from a valid adjacency matrix leaves it valid.
        Err(e) => unreachable!("the Fig. 3.7 adjacency is invalid: {e}"),
    }
}

/// The initial states of Sec. 3.3.1: ξ_i(0) = [τ_i, s_i] = [0.2i − 0.1, 0.2i], i = 1…6.
///
/// ```
/// assert_eq!(topology::examples::six_vehicles_initial()[0], vec![0.1, 0.2]);
/// ```
pub fn six_vehicles_initial() -> Vec<Vec<f64>> {
    (1..=6)
        .map(|i| vec![0.2 * i as f64 - 0.1, 0.2 * i as f64])
        .collect()
}

//! The consensus matrices: C of (3.4) and D of (3.2), as dense nalgebra matrices.
//!
//! Dense matrices live only in this crate, for analysis; the simulators and the agents work on
//! neighbour lists ([`Digraph::in_neighbours`]). Row i is receiver i (the dissertation's
//! convention): `c[(i, j)] = σ_ij` is the weight with which agent i+1 listens to agent j+1.

use nalgebra::DMatrix;

use crate::error::AnalysisError;
use crate::graph::Digraph;

/// γ·C of (3.4) for the continuous scheme (3.3): c_ij = σ_ij (the weight of the link j → i),
/// c_ii = −Σ_j σ_ij, all multiplied by `gamma` (Sec. 3.3.1 replaces C by γC; γ = 1 gives C
/// itself). Rows sum to zero; by Lemma 3.3.1 the zero eigenvalue is simple iff the graph has a
/// spanning tree.
///
/// ```
/// use topology::{Digraph, continuous_matrix};
/// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
/// let c = continuous_matrix(&g, 1.0);
/// assert_eq!((c[(0, 0)], c[(0, 1)], c[(1, 0)], c[(1, 1)]), (-1.5, 1.5, 2.0, -2.0));
/// ```
pub fn continuous_matrix(graph: &Digraph, gamma: f64) -> DMatrix<f64> {
    let n = graph.agents();
    let mut c = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut total = 0.0;
        for e in graph.in_neighbours(i) {
            c[(i, e.from)] = gamma * e.weight;
            total += e.weight;
        }
        c[(i, i)] = -gamma * total;
    }
    c
}

/// D of (3.2) for the discrete scheme (3.1) with G_ii = 1: d_ij = α_ij / (α_ii + Σ_k α_ik),
/// d_ii = α_ii / (α_ii + Σ_k α_ik), where α_ij are the edge weights (link j → i) and
/// `self_weights[i]` = α_ii > 0. D is row-stochastic with a positive diagonal (Thm 3.3.5).
///
/// ```
/// use topology::{Digraph, discrete_matrix};
/// let g = Digraph::line(2, 1.0).unwrap();
/// let d = discrete_matrix(&g, &[1.0, 3.0]).unwrap();
/// assert_eq!((d[(0, 0)], d[(1, 0)], d[(1, 1)]), (1.0, 0.25, 0.75));
/// ```
pub fn discrete_matrix(
    graph: &Digraph,
    self_weights: &[f64],
) -> Result<DMatrix<f64>, AnalysisError> {
    check_self_weights(graph, self_weights)?;
    let n = graph.agents();
    let mut d = DMatrix::zeros(n, n);
    for (i, &own) in self_weights.iter().enumerate() {
        let total = own + graph.in_neighbours(i).iter().map(|e| e.weight).sum::<f64>();
        d[(i, i)] = own / total;
        for e in graph.in_neighbours(i) {
            d[(i, e.from)] = e.weight / total;
        }
    }
    Ok(d)
}

/// The total weight α_ii + Σ_j α_ij of each agent in (3.1), the normaliser of D's rows.
pub fn discrete_row_totals(
    graph: &Digraph,
    self_weights: &[f64],
) -> Result<Vec<f64>, AnalysisError> {
    check_self_weights(graph, self_weights)?;
    Ok(self_weights
        .iter()
        .enumerate()
        .map(|(i, &own)| own + graph.in_neighbours(i).iter().map(|e| e.weight).sum::<f64>())
        .collect())
}

/// Checks one finite positive self weight per agent.
pub(crate) fn check_self_weights(
    graph: &Digraph,
    self_weights: &[f64],
) -> Result<(), AnalysisError> {
    if self_weights.len() != graph.agents() {
        return Err(AnalysisError::SelfWeightCount {
            got: self_weights.len(),
            expected: graph.agents(),
        });
    }
    match self_weights
        .iter()
        .position(|w| !(w.is_finite() && *w > 0.0))
    {
        Some(agent) => Err(AnalysisError::BadSelfWeight {
            agent,
            weight: self_weights[agent],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_six_vehicle_matrix_matches_the_text() {
        let g = crate::examples::six_vehicles();
        let c = continuous_matrix(&g, 1.0);
        // The diagonal printed in Sec. 3.3.1.
        let diagonal = [-1.5, -2.0, -2.8, -2.5, -3.2, -0.7];
        for (i, &d) in diagonal.iter().enumerate() {
            assert!((c[(i, i)] - d).abs() < 1e-12, "c[{i}][{i}] = {}", c[(i, i)]);
        }
        assert_eq!(c[(2, 4)], 1.9);
        assert_eq!(c[(4, 2)], 1.4);
        let c5 = continuous_matrix(&g, 5.0);
        assert!((c5 - c * 5.0).abs().max() < 1e-12);
    }

    #[test]
    fn bad_self_weights_are_rejected() {
        let g = Digraph::ring(3, 1.0).unwrap();
        assert_eq!(
            discrete_matrix(&g, &[1.0, 1.0]),
            Err(AnalysisError::SelfWeightCount {
                got: 2,
                expected: 3
            })
        );
        let e = discrete_matrix(&g, &[1.0, 0.0, 1.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the self weight α_ii of agent 2 is 0; it must be finite and > 0"
        );
        assert!(discrete_matrix(&g, &[1.0, 1.0, f64::NAN]).is_err());
    }
}

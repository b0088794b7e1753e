//! The whole spectrum of the Laplacian L = −C (C of (3.4) with γ = 1), for the analyses whose
//! answer depends on every eigenvalue (the double-integrator threshold, delay margins).
//!
//! These are dense (O(n³)) and refused above [`WHOLE_SPECTRUM_LIMIT`] agents. An undirected
//! graph (every link matched by a reverse link of the same weight) has a symmetric L and gets
//! its eigenvalues from the symmetric eigensolver, so they are real exactly — which makes, for
//! example, the double-integrator threshold exactly zero there.

use nalgebra::{Complex, DMatrix};

use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::matrices::continuous_matrix;
use crate::rate::{ContinuousSpectrum, ZERO_RELATIVE_TOLERANCE};

/// The largest graph, in agents, whose whole Laplacian spectrum is computed (a dense
/// decomposition of an n×n matrix: about a second at 1,000 agents).
pub const WHOLE_SPECTRUM_LIMIT: usize = 2000;

/// Whether every link i → j has a reverse link j → i of the same weight (L symmetric).
pub(crate) fn is_undirected(graph: &Digraph) -> bool {
    graph
        .edges()
        .iter()
        .all(|e| graph.weight(e.to, e.from) == Some(e.weight))
}

/// The non-zero eigenvalues ℓ of L = −C, with a spanning tree (then Re ℓ > 0 by Lemma 3.3.1);
/// `Ok(None)` without one. Refused above [`WHOLE_SPECTRUM_LIMIT`] agents.
pub(crate) fn nonzero_laplacian_eigenvalues(
    graph: &Digraph,
    what: &'static str,
) -> Result<Option<Vec<Complex<f64>>>, AnalysisError> {
    let n = graph.agents();
    if n > WHOLE_SPECTRUM_LIMIT {
        return Err(AnalysisError::WholeSpectrumTooLarge {
            what,
            agents: n,
            limit: WHOLE_SPECTRUM_LIMIT,
        });
    }
    if !graph.has_spanning_tree() {
        return Ok(None);
    }
    if is_undirected(graph) {
        let laplacian: DMatrix<f64> = -continuous_matrix(graph, 1.0);
        let scale = laplacian
            .row_iter()
            .map(|r| r.abs().sum())
            .fold(0.0, f64::max);
        let mut values: Vec<f64> = laplacian.symmetric_eigenvalues().iter().copied().collect();
        values.sort_by(f64::total_cmp);
        // With a spanning tree exactly one eigenvalue is zero: drop the smallest.
        let values = values
            .into_iter()
            .skip(1)
            .map(|l| Complex::new(l.max(ZERO_RELATIVE_TOLERANCE * scale), 0.0));
        return Ok(Some(values.collect()));
    }
    let spectrum = ContinuousSpectrum::dense(graph)?;
    if spectrum.zero_count() != 1 {
        return Err(AnalysisError::EigenvaluesDidNotConverge { n });
    }
    Ok(Some(spectrum.nonzero().iter().map(|l| -l).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn rings_have_their_closed_form_spectra() {
        // Bidirectional ring of 6: ℓ = 2 − 2cos(2πk/6), real.
        let g = Digraph::bidirectional_ring(6, 1.0).unwrap();
        assert!(is_undirected(&g));
        let mut found: Vec<f64> = nonzero_laplacian_eigenvalues(&g, "test")
            .unwrap()
            .unwrap()
            .iter()
            .map(|l| {
                assert_eq!(l.im, 0.0);
                l.re
            })
            .collect();
        found.sort_by(f64::total_cmp);
        let mut exact: Vec<f64> = (1..6)
            .map(|k| 2.0 - 2.0 * (2.0 * PI * k as f64 / 6.0).cos())
            .collect();
        exact.sort_by(f64::total_cmp);
        for (f, e) in found.iter().zip(&exact) {
            assert!((f - e).abs() < 1e-12, "{f} vs {e}");
        }
        // Directed ring of 5: ℓ = 1 − e^{2πik/5}.
        let g = Digraph::ring(5, 1.0).unwrap();
        assert!(!is_undirected(&g));
        let found = nonzero_laplacian_eigenvalues(&g, "test").unwrap().unwrap();
        assert_eq!(found.len(), 4);
        for k in 1..5 {
            let e = Complex::new(1.0, 0.0) - Complex::from_polar(1.0, 2.0 * PI * k as f64 / 5.0);
            assert!(found.iter().any(|l| (l - e).norm() < 1e-12), "{e}");
        }
    }

    #[test]
    fn graphs_without_a_spanning_tree_or_too_large_are_told_apart() {
        assert_eq!(
            nonzero_laplacian_eigenvalues(&Digraph::new(3, []).unwrap(), "test"),
            Ok(None)
        );
        let big = Digraph::ring(WHOLE_SPECTRUM_LIMIT + 1, 1.0).unwrap();
        let e = nonzero_laplacian_eigenvalues(&big, "the delay margin").unwrap_err();
        assert!(e.to_string().contains("the delay margin"), "{e}");
    }
}

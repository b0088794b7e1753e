//! The Schur form every spectrum of this crate comes from, with one convergence rule.

use nalgebra::{ComplexField, DMatrix, Dyn, Schur};

use crate::error::AnalysisError;

/// Iteration limit of each attempt.
const MAX_ITERATIONS: usize = 10_000;

/// The deflation tolerances tried, in units of the machine epsilon. nalgebra deflates a
/// subdiagonal entry once |h_k+1,k| ≤ ε (|h_kk| + |h_k+1,k+1|); at ε = the machine epsilon
/// that can be beneath the rounding of the iteration itself and the QR steps never deflate
/// (found on row-stochastic D (3.8) whose rows are mostly rows of the identity). A few units
/// more are still rounding: the first tolerance that converges is used, so a matrix that
/// converged at the machine epsilon keeps exactly the eigenvalues it had.
const TOLERANCES_IN_EPSILONS: [f64; 4] = [1.0, 4.0, 16.0, 64.0];

/// The Schur form of `matrix`, or [`AnalysisError::EigenvaluesDidNotConverge`] if no
/// tolerance of [`TOLERANCES_IN_EPSILONS`] converges.
///
/// ```
/// use nalgebra::DMatrix;
/// // A rotation by a right angle: eigenvalues ±i.
/// let m = DMatrix::<f64>::from_row_slice(2, 2, &[0.0, -1.0, 1.0, 0.0]);
/// let values = topology::schur(m).unwrap().complex_eigenvalues();
/// assert!(values.iter().all(|z| (z.norm() - 1.0).abs() < 1e-15 && z.re.abs() < 1e-15));
/// ```
pub fn schur<T: ComplexField<RealField = f64>>(
    matrix: DMatrix<T>,
) -> Result<Schur<T, Dyn>, AnalysisError> {
    let n = matrix.nrows();
    TOLERANCES_IN_EPSILONS
        .iter()
        .find_map(|units| Schur::try_new(matrix.clone(), units * f64::EPSILON, MAX_ITERATIONS))
        .ok_or(AnalysisError::EigenvaluesDidNotConverge { n })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The matrix that stalled at the machine epsilon: D of a 7-agent graph in which five agents
    /// hear no one. Its eigenvalues are 1 (five times) and those of the 2×2 block of agents 5
    /// and 7 once agent 1's column is removed.
    #[test]
    fn a_stochastic_matrix_with_identity_rows_has_its_eigenvalues() {
        let mut d = DMatrix::<f64>::identity(7, 7);
        d[(4, 4)] = 0.44732821485787333;
        d[(4, 0)] = 0.5344461509307097;
        d[(4, 6)] = 0.01822563421141691;
        d[(6, 6)] = 0.38213830296033574;
        d[(6, 4)] = 0.6178616970396642;
        let mut values: Vec<f64> = schur(d)
            .unwrap()
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .collect();
        values.sort_by(f64::total_cmp);
        // The 2×2 block [[a, b], [c, e]] of agents 5 and 7.
        let (a, b, c, e) = (
            0.44732821485787333,
            0.01822563421141691,
            0.6178616970396642,
            0.38213830296033574,
        );
        let (mean, root) = ((a + e) / 2.0, (((a - e) / 2.0).powi(2) + b * c).sqrt());
        assert!((values[0] - (mean - root)).abs() < 1e-14);
        assert!((values[1] - (mean + root)).abs() < 1e-14);
        assert!(values[2..].iter().all(|v| (v - 1.0).abs() < 1e-14));
    }
}

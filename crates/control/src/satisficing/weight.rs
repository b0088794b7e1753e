//! The control weight `R(x) = R(x)ᵀ > 0` of the rejectability `l + uᵀRu` (Sec. 4.3.1), with
//! the inverse and the symmetric square roots that (4.22)–(4.24) need.

use super::SatisficingError;
use nalgebra::{DMatrix, SMatrix, SVector};

/// A symmetric positive-definite weight `R` with `R⁻¹`, `R^{1/2}` and `R^{-1/2}` (the symmetric
/// square roots, from the eigendecomposition).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlWeight<const M: usize> {
    r: SMatrix<f64, M, M>,
    r_inv: SMatrix<f64, M, M>,
    r_sqrt: SMatrix<f64, M, M>,
    r_inv_sqrt: SMatrix<f64, M, M>,
}

impl<const M: usize> ControlWeight<M> {
    /// `R` from a general symmetric positive-definite matrix.
    ///
    /// ```
    /// use control::satisficing::ControlWeight;
    /// use nalgebra::Matrix2;
    /// let w = ControlWeight::new(Matrix2::new(4.0, 0.0, 0.0, 9.0)).unwrap();
    /// assert!((w.inv_sqrt()[(0, 0)] - 0.5).abs() < 1e-12 && (w.inv_sqrt()[(1, 1)] - 1.0 / 3.0).abs() < 1e-12);
    /// assert!(ControlWeight::new(Matrix2::new(1.0, 2.0, 2.0, 1.0)).is_err()); // indefinite
    /// ```
    pub fn new(r: SMatrix<f64, M, M>) -> Result<Self, SatisficingError> {
        if r.iter().any(|v| !v.is_finite()) {
            return Err(SatisficingError::NonFinite { what: "R" });
        }
        let scale = r.amax().max(f64::MIN_POSITIVE);
        if (r - r.transpose()).amax() > 1e-12 * scale {
            return Err(SatisficingError::WeightNotSymmetric);
        }
        let dynamic = DMatrix::from_iterator(M, M, r.iter().copied());
        let eigen = nalgebra::SymmetricEigen::new(dynamic);
        let min_eigenvalue = eigen.eigenvalues.min();
        if min_eigenvalue <= 0.0 {
            return Err(SatisficingError::WeightNotPositiveDefinite { min_eigenvalue });
        }
        let q = &eigen.eigenvectors;
        let with = |f: &dyn Fn(f64) -> f64| {
            let d = DMatrix::from_diagonal(&eigen.eigenvalues.map(f));
            SMatrix::<f64, M, M>::from_iterator((q * d * q.transpose()).iter().copied())
        };
        Ok(Self {
            r,
            r_inv: with(&|l| 1.0 / l),
            r_sqrt: with(&f64::sqrt),
            r_inv_sqrt: with(&|l| 1.0 / l.sqrt()),
        })
    }

    /// A diagonal `R = diag(d)`, every entry > 0.
    pub fn diagonal(d: SVector<f64, M>) -> Result<Self, SatisficingError> {
        Self::new(SMatrix::from_diagonal(&d))
    }

    /// `R = I`.
    pub fn identity() -> Self {
        let i = SMatrix::<f64, M, M>::identity();
        Self {
            r: i,
            r_inv: i,
            r_sqrt: i,
            r_inv_sqrt: i,
        }
    }

    /// `R`.
    pub fn matrix(&self) -> &SMatrix<f64, M, M> {
        &self.r
    }

    /// `R⁻¹`.
    pub fn inv(&self) -> &SMatrix<f64, M, M> {
        &self.r_inv
    }

    /// `R^{1/2}` (symmetric).
    pub fn sqrt(&self) -> &SMatrix<f64, M, M> {
        &self.r_sqrt
    }

    /// `R^{-1/2}` (symmetric).
    pub fn inv_sqrt(&self) -> &SMatrix<f64, M, M> {
        &self.r_inv_sqrt
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn square_roots_of_a_general_spd_matrix() {
        let r = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let w = ControlWeight::new(r).unwrap();
        let i = Matrix3::identity();
        assert!((w.inv() * r - i).amax() < 1e-12);
        assert!((w.sqrt() * w.sqrt() - r).amax() < 1e-12);
        assert!((w.inv_sqrt() * w.inv_sqrt() * r - i).amax() < 1e-12);
        assert!((w.inv_sqrt() - w.inv_sqrt().transpose()).amax() < 1e-12);
    }

    #[test]
    fn bad_weights_are_rejected_with_a_reason() {
        assert!(matches!(
            ControlWeight::diagonal(Vector3::new(1.0, 0.0, 2.0)),
            Err(SatisficingError::WeightNotPositiveDefinite { .. })
        ));
        assert!(matches!(
            ControlWeight::new(Matrix3::new(1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)),
            Err(SatisficingError::WeightNotSymmetric)
        ));
        assert!(matches!(
            ControlWeight::diagonal(Vector3::new(1.0, f64::NAN, 2.0)),
            Err(SatisficingError::NonFinite { .. })
        ));
        assert_eq!(
            ControlWeight::<3>::identity().inv_sqrt(),
            &Matrix3::identity()
        );
    }
}

//! Satisficing control for formation maneuvers (Sec. 4.3).
//!
//! | item | dissertation |
//! |---|---|
//! | [`SatisficingPoint`] | the affine system (4.20) at one state; `S_b` (4.21), `b̲` (4.22), `α₁` (4.23), `α₂` (4.24), `S`, `S_R` |
//! | [`RobustSelection`] | the robustly satisficing control (4.25)/(4.31) with `b = b̲ + κ` and a robust `ν` |
//! | [`ControlWeight`] | `R(x) = R(x)ᵀ > 0`, diagonal or general |
//! | [`FormationTerms`] | the formation measure `F` (4.29) and its derivatives, summable over agents |
//! | [`ParameterLaw`] | the parameter law `ṡ` (4.30) with a class-𝒦 [`ClassK`] |
//!
//! The application of Sec. 4.3.3 (unicycles, spiral formation) is in `crate::unicycle`.

mod formation;
mod set;
mod weight;

pub use formation::{ClassK, FormationTerms, ParameterLaw};
pub use set::{RobustSelection, SatisficingPoint};
pub use weight::ControlWeight;

/// What went wrong in a satisficing computation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SatisficingError {
    /// A non-finite input.
    #[error("{what} is not finite; check the state, the CLF gradient and the model")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// `R` is not symmetric.
    #[error("the control weight R is not symmetric; give R = Rᵀ")]
    WeightNotSymmetric,
    /// `R` is not positive definite.
    #[error(
        "the control weight R is not positive definite (smallest eigenvalue {min_eigenvalue}); give R > 0"
    )]
    WeightNotPositiveDefinite {
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
    },
    /// A negative state cost `l`.
    #[error("the state cost l = {l} is negative; l(x) must be ≥ 0 (e.g. l = σ(V))")]
    NegativeStateCost {
        /// The value.
        l: f64,
    },
    /// `V` fails the CLF condition here: `∂V/∂x g = 0` and `∂V/∂x f ≥ 0` away from the
    /// equilibrium, so no control makes `V` decrease.
    #[error(
        "V is not a control Lyapunov function at this state: ∂V/∂x·g = 0 and ∂V/∂x·f = {drift_rate} ≥ 0, so no control decreases V; choose another CLF"
    )]
    NotAClf {
        /// `∂V/∂x f`.
        drift_rate: f64,
    },
    /// `b` below the lower bound (4.22): `α₂` (4.24) is imaginary.
    #[error("b = {b} is below the lower bound b̲ = {b_lower} of (4.22); choose b > b̲")]
    BBelowLowerBound {
        /// The `b` asked for.
        b: f64,
        /// `b̲`.
        b_lower: f64,
    },
    /// Selection constants out of range.
    #[error("robust selection needs κ > 0 and 0 ≤ c < 1, got κ = {kappa}, c = {nu_fraction}")]
    BadSelection {
        /// `κ`.
        kappa: f64,
        /// `c`.
        nu_fraction: f64,
    },
    /// Parameter-law constants out of range.
    #[error("the parameter law (4.30) needs s₁ < s₂ and v₀, δ, F_U > 0 (all finite); got {law:?}")]
    BadParameterLaw {
        /// The law.
        law: ParameterLaw,
    },
}

//! Directed weighted interaction graphs and what chapter 3 of Ren (2004) predicts about them.
//!
//! - [`Digraph`]: graphs and their builders (adjacency with row = receiver, edge lists, ring,
//!   bidirectional ring, line, star, complete), unions and healing around failed agents.
//! - [`Schedule`] / [`Switching`]: switching topologies over time (Sec. 3.4), seeded.
//! - Spanning trees and roots ([`Digraph::roots`], [`Digraph::has_spanning_tree`]).
//! - The matrices C (3.4) and D (3.2) ([`continuous_matrix`], [`discrete_matrix`]).
//! - ν and the equilibrium νᵀξ(0) (Lemma 3.3.2/3.3.5: [`continuous_nu`], [`discrete_nu`],
//!   [`predicted_equilibrium`]).
//! - Convergence rates ([`ContinuousSpectrum`], [`DiscreteSpectrum`], [`time_to_tolerance`]).
//! - Switching sets and the union-over-window check of Thm 3.4.1/3.4.2 ([`SwitchingVerdict`],
//!   [`WindowCheck`]).
//! - The sampled laws on a periodic asynchronous schedule, exactly, from the hyperperiod map
//!   ([`UpdateSchedule`], [`AsynchronousAnalysis`]).
//! - The report of `flotilla topology` ([`GraphReport`], [`SwitchingReport`],
//!   [`DoubleIntegratorGraphReport`], [`TopologyReport`]), each prediction with its
//!   [`Assumptions`].
//!
//! Pure: no I/O. Dense matrices live only here; simulators use neighbour lists. Node indices
//! are 0-based in this API; every message and report shown to a user is 1-based.

mod asynchronous;
mod delay;
mod double_integrator;
mod equilibrium;
mod error;
pub mod examples;
mod graph;
mod krylov;
mod laplacian;
mod matrices;
mod rate;
mod report;
mod report_text;
mod schedule;
mod scheme;
mod schur;
mod spanning;
mod sparse;
mod switching_analysis;
#[cfg(test)]
mod theorem_tests;

pub use asynchronous::{ASYNCHRONOUS_WORK_LIMIT, AsynchronousAnalysis, UpdateSchedule};
pub use delay::{DelayAnalysis, DelayedLaw, SelfDelayMargins};
pub use double_integrator::DoubleIntegratorAnalysis;
pub use equilibrium::{continuous_nu, discrete_nu, predicted_equilibrium};
pub use error::AnalysisError;
pub use graph::{Digraph, Edge, GraphError};
pub use laplacian::WHOLE_SPECTRUM_LIMIT;
pub use matrices::{continuous_matrix, discrete_matrix, discrete_row_totals};
pub use rate::{
    Certainty, ContinuousSpectrum, DiscreteSpectrum, Estimate, SpectrumMethod,
    ZERO_RELATIVE_TOLERANCE, complex_eigenvalues, rate_of_factor, steps_to_tolerance,
    time_to_tolerance,
};
pub use report::{
    AnalysisOptions, Assumptions, AsynchronousReport, DelayReport, DelayedLawReport,
    DoubleIntegratorGraphReport, DoubleIntegratorReport, GraphReport, InputIntegral, InputReport,
    LinkDelay, LinkReport, RunPrediction, SampledReport, SwitchingReport, TopologyReport,
    VerdictReport, WindowReport,
};
pub use schedule::{Schedule, Segment, Switching};
pub use scheme::Scheme;
pub use schur::schur;
pub use spanning::SpanningVerdict;
pub use sparse::DENSE_LIMIT;
pub use switching_analysis::{SwitchingVerdict, TickSpan, WindowCheck};

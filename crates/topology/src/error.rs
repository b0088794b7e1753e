//! Why an analysis could not be carried out. Agent and graph numbers in messages are 1-based.

use crate::graph::GraphError;

/// An input the analysis cannot work with, or a numerical routine that failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A self weight α_ii of (3.1) that is zero, negative or not finite.
    #[error("the self weight α_ii of agent {} is {weight}; it must be finite and > 0", .agent + 1)]
    BadSelfWeight {
        /// The 0-based agent.
        agent: usize,
        /// The weight given.
        weight: f64,
    },
    /// Self weights given for a different number of agents than the graph has.
    #[error("{got} self weights given for a graph on {expected} agents; give one per agent")]
    SelfWeightCount {
        /// Number of weights given.
        got: usize,
        /// Number of agents.
        expected: usize,
    },
    /// A gain γ that is zero, negative or not finite.
    #[error("the consensus gain γ is {gamma}; it must be finite and > 0")]
    BadGain {
        /// The gain given.
        gamma: f64,
    },
    /// A time step that is zero, negative or not finite.
    #[error("the time step is {secs} s; it must be finite and > 0")]
    BadStep {
        /// The step given, in seconds.
        secs: f64,
    },
    /// A tolerance or disagreement that is negative, zero or not finite.
    #[error("the {what} is {value}; it must be finite and > 0")]
    BadTolerance {
        /// Which quantity.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// An initial state with the wrong number of rows.
    #[error("the initial state has {got} rows; give one row ξ_i(0) per agent ({expected})")]
    InitialRows {
        /// Rows given.
        got: usize,
        /// Number of agents.
        expected: usize,
    },
    /// An initial state whose rows have different lengths or contain non-finite numbers.
    #[error(
        "row {} of the initial state is not {expected} finite numbers like row 1; every ξ_i(0) \
         must have the same p finite components",
        .row + 1
    )]
    InitialRow {
        /// The 0-based row.
        row: usize,
        /// Components of the first row.
        expected: usize,
    },
    /// A switching analysis without any graph.
    #[error("a switching set needs at least one graph")]
    NoGraphs,
    /// A schedule that names a graph outside the set.
    #[error("the schedule uses graph {} but the set has {graphs} graphs", .graph + 1)]
    GraphOutOfRange {
        /// The 0-based graph index.
        graph: usize,
        /// Number of graphs in the set.
        graphs: usize,
    },
    /// The graphs of a set are not on the same agents.
    #[error(transparent)]
    Graph(#[from] GraphError),
    /// The Schur iteration for the eigenvalues did not converge.
    #[error(
        "the eigenvalues of the {n}×{n} consensus matrix did not converge; check the graph for \
         weights of wildly different magnitudes"
    )]
    EigenvaluesDidNotConverge {
        /// Matrix size.
        n: usize,
    },
    /// A pivot of the sparse LU of a grounded matrix (−C or I − D without a root's row and
    /// column) that is not positive. Such a matrix is a nonsingular M-matrix, so this signals
    /// weights of wildly different magnitudes (or a bug).
    #[error(
        "the sparse factorisation of the {n}×{n} grounded consensus matrix met a zero pivot; \
         check the graph for weights of wildly different magnitudes"
    )]
    SingularGroundedMatrix {
        /// Matrix size.
        n: usize,
    },
    /// An analysis that needs every eigenvalue of the Laplacian asked of a graph too large for
    /// a dense decomposition.
    #[error(
        "{what} needs every eigenvalue of the graph's Laplacian (a dense O(n³) decomposition); \
         {agents} agents is above the limit of {limit}"
    )]
    WholeSpectrumTooLarge {
        /// The analysis asked for.
        what: &'static str,
        /// Agents in the graph.
        agents: usize,
        /// The limit.
        limit: usize,
    },
    /// A velocity gain γ of the double-integrator law that is negative or not finite.
    #[error(
        "the velocity gain γ of the double-integrator law is {gamma}; it must be finite and ≥ 0"
    )]
    BadVelocityGain {
        /// The gain given.
        gamma: f64,
    },
    /// A delay analysis asked for with the discrete scheme (3.1); the delayed laws are the
    /// sampled form of the continuous scheme (3.3).
    #[error(
        "the delay analysis is of the sampled continuous law (3.3) at step h with gain γ; the \
         scheme is discrete (3.1)"
    )]
    DelayNeedsContinuousScheme,
    /// Periods and offsets given for different numbers of agents.
    #[error(
        "{periods} update periods but {offsets} start offsets given; give one of each per agent"
    )]
    ScheduleLengths {
        /// Periods given.
        periods: usize,
        /// Offsets given.
        offsets: usize,
    },
    /// An update schedule for another number of agents than the graph has.
    #[error(
        "the update schedule is for {schedule} agents but the graph has {agents}; give one period and offset per agent"
    )]
    ScheduleAgents {
        /// Agents in the schedule.
        schedule: usize,
        /// Agents in the graph.
        agents: usize,
    },
    /// An update period of zero ticks.
    #[error("agent {}'s update period is 0 ticks; every period must be at least one tick", .agent + 1)]
    ZeroPeriod {
        /// The 0-based agent.
        agent: usize,
    },
    /// A hyperperiod map too costly to build.
    #[error(
        "the asynchronous prediction needs the map of one hyperperiod (the least common multiple \
         of the periods in ticks), here {work} multiply-adds, above the limit of {limit}; choose \
         periods with a shorter common multiple"
    )]
    HyperperiodTooLong {
        /// Multiply-adds needed (saturated).
        work: u64,
        /// The most multiply-adds the analysis does.
        limit: u64,
    },
    /// A consensus analysis asked of the double-integrator law, which has its own report.
    #[error(
        "the double-integrator law has its own report (topology::TopologyReport::fixed), not the \
         consensus analysis of (3.1)/(3.3)"
    )]
    NotAConsensusScheme,
}

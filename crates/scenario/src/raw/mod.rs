//! The scenario file as written: serde structs mirroring the TOML, every value with its span.
//!
//! Each value's type checks what the value alone can tell ([`crate::value`]: `Positive`,
//! `Probability`, `Numbers<3>`, …); [`crate::resolve`] checks what needs other keys and builds
//! the [`crate::Scenario`]. Unknown keys are rejected by serde (`deny_unknown_fields` on every
//! table). Keys are snake_case, string values kebab-case. The same structs, built from a
//! resolved scenario, serialize to the resolved TOML (`crate::write`); absent keys are left out.

mod double_integrator;
mod study;
mod uavs;
mod vehicle;
mod virtual_structure;

pub(crate) use double_integrator::RawDoubleIntegrator;
use serde::{Deserialize, Serialize};
pub(crate) use study::*;
use toml::Spanned;
pub(crate) use uavs::RawUavs;
pub(crate) use vehicle::*;
pub(crate) use virtual_structure::RawVirtualStructure;

pub(crate) use crate::value::{
    AboveHalf, Count, EdgeWeight, Finite, Fixed, Fraction, NoMore, NonNegative, NumberOr, Numbers,
    OneOrList, OpenUnit, Positive, Probability, WholeNumber,
};

/// A value and its byte span in the file.
pub(crate) type S<T> = Spanned<T>;

/// A matrix written as rows of numbers, each with its span.
pub(crate) type Matrix = S<Vec<S<Vec<S<NonNegative>>>>>;

/// `delay = 0.1` or `delay = { min = 0.05, max = 0.2 }` (seconds).
pub(crate) type RawDelay = NumberOr<NonNegative, RawDelayRange>;

/// `{ min = …, max = … }`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDelayRange {
    pub min: S<NonNegative>,
    pub max: S<NonNegative>,
}

/// One edge `[from, to, weight]` of an edge list, 1-based agents (checked against N when
/// resolving); a fourth entry is refused.
#[derive(Debug, Deserialize, Serialize)]
#[serde(expecting = "an edge [from, to, weight]")]
pub(crate) struct RawEdge(
    pub S<i64>,
    pub S<i64>,
    pub S<EdgeWeight>,
    #[serde(default, skip_serializing)] pub NoMore,
);

/// The whole file.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    pub name: Option<S<String>>,
    pub description: Option<S<String>>,
    pub run: Option<S<RawRun>>,
    pub topology: Option<S<RawTopology>>,
    pub links: Option<S<RawLinks>>,
    pub timing: Option<S<RawTiming>>,
    /// Information-only agents (chapter 3). Vehicle scenarios will add their own section as
    /// the alternative; [`crate::resolve`] requires exactly one agent section.
    pub consensus: Option<S<RawConsensus>>,
    /// Information-only agents running double-integrator consensus.
    pub double_integrator: Option<S<RawDoubleIntegrator>>,
    /// Information-only agents, each one instantiation of the coordination vector on its own.
    pub virtual_structure: Option<S<RawVirtualStructure>>,
    /// With `[consensus]`: a fixed-wing UAV on every agent, flown in trail on ξᵢ (Sec. 5.2).
    pub uavs: Option<S<RawUavs>>,
    /// A single-process worked example (Sec. 4.3.3, 5.2.4, 5.3), the other agent section.
    pub study: Option<S<RawStudy>>,
    /// Vehicles in formation (Sec. 4.2), the other agent section, with what they do:
    /// `[formation]`, `[[pattern]]` and `[sequencer]`.
    pub vehicle: Option<S<RawVehicle>>,
    pub formation: Option<S<RawFormation>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pattern: Vec<S<RawPattern>>,
    pub sequencer: Option<S<RawSequencer>>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fault: Vec<S<RawFault>>,
    pub expect: Option<S<RawExpect>>,
    pub record: Option<S<RawRecord>>,
    pub claims: Option<S<RawClaims>>,
}

/// `[claims]`: claim keys listed under the verdict the run gives.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawClaims {
    pub held: Option<S<Vec<S<String>>>>,
    pub not_held: Option<S<Vec<S<String>>>>,
}

/// `[run]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRun {
    pub mode: Option<S<RawMode>>,
    pub dt: Option<S<Positive>>,
    pub duration: Option<S<Positive>>,
    pub seed: Option<S<u64>>,
    pub time_scale: Option<S<Positive>>,
}

/// `mode = "stepped" | "wall"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawMode {
    Stepped,
    Wall,
}

/// `[topology]`: one graph written directly, or a set in `graphs` with `switching`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTopology {
    pub agents: Option<S<Count>>,
    pub adjacency: Option<Matrix>,
    pub kind: Option<S<RawKind>>,
    pub weight: Option<S<Positive>>,
    pub bidirectional: Option<S<bool>>,
    pub edges: Option<S<Vec<S<RawEdge>>>>,
    pub graphs: Option<S<Vec<S<RawGraph>>>>,
    pub switching: Option<S<RawSwitching>>,
    pub heal: Option<S<RawHeal>>,
}

/// One entry of `graphs = [ … ]`: the same graph keys as `[topology]`, without `agents`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGraph {
    pub adjacency: Option<Matrix>,
    pub kind: Option<S<RawKind>>,
    pub weight: Option<S<Positive>>,
    pub bidirectional: Option<S<bool>>,
    pub edges: Option<S<Vec<S<RawEdge>>>>,
}

/// The keys that describe one graph, wherever they are written.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GraphKeys<'a> {
    pub adjacency: Option<&'a Matrix>,
    pub kind: Option<&'a S<RawKind>>,
    pub weight: Option<&'a S<Positive>>,
    pub bidirectional: Option<&'a S<bool>>,
    pub edges: Option<&'a S<Vec<S<RawEdge>>>>,
}

impl RawTopology {
    /// The graph keys written directly in `[topology]`.
    pub(crate) fn graph_keys(&self) -> GraphKeys<'_> {
        GraphKeys {
            adjacency: self.adjacency.as_ref(),
            kind: self.kind.as_ref(),
            weight: self.weight.as_ref(),
            bidirectional: self.bidirectional.as_ref(),
            edges: self.edges.as_ref(),
        }
    }
}

impl RawGraph {
    /// The graph keys of this entry.
    pub(crate) fn graph_keys(&self) -> GraphKeys<'_> {
        GraphKeys {
            adjacency: self.adjacency.as_ref(),
            kind: self.kind.as_ref(),
            weight: self.weight.as_ref(),
            bidirectional: self.bidirectional.as_ref(),
            edges: self.edges.as_ref(),
        }
    }
}

/// `kind = "ring" | …`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawKind {
    Ring,
    BidirectionalRing,
    Line,
    Star,
    Complete,
}

impl RawKind {
    /// The name as written in the file.
    pub(crate) fn name(self) -> &'static str {
        match self {
            RawKind::Ring => "ring",
            RawKind::BidirectionalRing => "bidirectional-ring",
            RawKind::Line => "line",
            RawKind::Star => "star",
            RawKind::Complete => "complete",
        }
    }
}

/// `switching = { mode = …, … }`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSwitching {
    pub mode: S<RawSwitchMode>,
    pub dwell: Option<S<Vec<S<Positive>>>>,
    pub at: Option<S<Vec<S<Finite>>>>,
    pub sequence: Option<S<Vec<S<i64>>>>,
}

/// `mode = "random" | "cycle" | "schedule"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawSwitchMode {
    Random,
    Cycle,
    Schedule,
}

impl RawSwitchMode {
    /// The name as written in the file.
    pub(crate) fn name(self) -> &'static str {
        match self {
            RawSwitchMode::Random => "random",
            RawSwitchMode::Cycle => "cycle",
            RawSwitchMode::Schedule => "schedule",
        }
    }
}

/// `heal = "bypass" | "none"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawHeal {
    Bypass,
    None,
}

/// `[links]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLinks {
    pub dropout: Option<S<Probability>>,
    pub delay: Option<S<RawDelay>>,
    pub jitter: Option<S<NonNegative>>,
    pub noise: Option<S<NonNegative>>,
    #[serde(rename = "override", default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<S<RawOverride>>,
}

/// `[[links.override]]`: one directed link, with any of the link keys.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOverride {
    pub from: S<i64>,
    pub to: S<i64>,
    pub dropout: Option<S<Probability>>,
    pub delay: Option<S<RawDelay>>,
    pub jitter: Option<S<NonNegative>>,
    pub noise: Option<S<NonNegative>>,
}

/// The impairment keys, wherever they are written.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LinkKeys<'a> {
    pub dropout: Option<&'a S<Probability>>,
    pub delay: Option<&'a S<RawDelay>>,
    pub jitter: Option<&'a S<NonNegative>>,
    pub noise: Option<&'a S<NonNegative>>,
}

impl RawLinks {
    /// The default impairment keys.
    pub(crate) fn link_keys(&self) -> LinkKeys<'_> {
        LinkKeys {
            dropout: self.dropout.as_ref(),
            delay: self.delay.as_ref(),
            jitter: self.jitter.as_ref(),
            noise: self.noise.as_ref(),
        }
    }
}

impl RawOverride {
    /// This override's impairment keys.
    pub(crate) fn link_keys(&self) -> LinkKeys<'_> {
        LinkKeys {
            dropout: self.dropout.as_ref(),
            delay: self.delay.as_ref(),
            jitter: self.jitter.as_ref(),
            noise: self.noise.as_ref(),
        }
    }
}

/// `[timing]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTiming {
    pub periods: Option<S<OneOrList<Positive>>>,
    pub start_offsets: Option<S<OneOrList<Finite>>>,
}

/// `[consensus]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawConsensus {
    pub scheme: Option<S<RawScheme>>,
    pub gamma: Option<S<Positive>>,
    pub self_weight: Option<S<Positive>>,
    pub initial: Option<S<Vec<S<OneOrList<Finite>>>>>,
    pub input: Option<S<Vec<S<String>>>>,
    pub self_delay: Option<S<bool>>,
}

/// `scheme = "continuous" | "discrete"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawScheme {
    Continuous,
    Discrete,
}

/// `[[fault]]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFault {
    pub kind: S<RawFaultKind>,
    pub agent: Option<S<i64>>,
    pub at: S<Finite>,
}

/// `kind = "kill" | "restart" | "kill-supervisor" | "restart-supervisor"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawFaultKind {
    Kill,
    Restart,
    KillSupervisor,
    RestartSupervisor,
}

impl RawFaultKind {
    /// The name as written in the file.
    pub(crate) fn name(self) -> &'static str {
        match self {
            RawFaultKind::Kill => "kill",
            RawFaultKind::Restart => "restart",
            RawFaultKind::KillSupervisor => "kill-supervisor",
            RawFaultKind::RestartSupervisor => "restart-supervisor",
        }
    }
}

/// `[expect]`.
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExpect {
    pub consensus_within: Option<S<NonNegative>>,
    pub equilibrium_within: Option<S<NonNegative>>,
    pub disagreement_above: Option<S<NonNegative>>,
    pub agents_alive: Option<S<i64>>,
    pub detection_within: Option<S<Positive>>,
    pub reference_within: Option<S<NonNegative>>,
    pub patterns_completed: Option<S<i64>>,
    pub coordination_within: Option<S<NonNegative>>,
    pub tracking_within: Option<S<NonNegative>>,
}

/// `[record]`.
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRecord {
    pub every: Option<S<Count>>,
    pub states: Option<S<bool>>,
}

//! `[expect]`: the run's self-checks, and `[record]`: what the run folder keeps.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::topology::Topology;
use crate::at::At;
use crate::error::{ScenarioError, Source};
use crate::law_set::Measures;
use crate::value::{Count, Given, NonNegative, Positive};

/// `[expect]`: self-checks; a failed one makes the run exit 1. Absent keys are not checked.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// The largest disagreement allowed at the end: max over live agents of ‖ξ_i − ξ_j‖_∞.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consensus_within: Option<At<NonNegative>>,
    /// The largest distance allowed from the predicted equilibrium: ‖final − predicted‖_∞.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equilibrium_within: Option<At<NonNegative>>,
    /// The smallest disagreement required at the end (a run that shows non-consensus).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disagreement_above: Option<At<NonNegative>>,
    /// The number of agents alive at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agents_alive: Option<At<i64>>,
    /// The seconds within which each kill must be detected by every survivor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detection_within: Option<At<Positive>>,
    /// The largest distance allowed between a launched trajectory and the reference's: its
    /// position, or ξ for information-only agents, at every recorded tick (wall-mode launches).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_within: Option<At<NonNegative>>,
    /// The number of formation patterns the run must complete.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patterns_completed: Option<At<i64>>,
    /// The largest average coordination error (1/N)Σ‖ξ_i − ξ̄‖ allowed at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordination_within: Option<At<NonNegative>>,
    /// The largest tracking error ‖X_i − X_i^d‖ allowed at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_within: Option<At<NonNegative>>,
}

impl Expect {
    /// `consensus_within`, if given.
    pub fn consensus_within(&self) -> Option<f64> {
        self.consensus_within.value()
    }
    /// `equilibrium_within`, if given.
    pub fn equilibrium_within(&self) -> Option<f64> {
        self.equilibrium_within.value()
    }
    /// `disagreement_above`, if given.
    pub fn disagreement_above(&self) -> Option<f64> {
        self.disagreement_above.value()
    }
    /// `agents_alive`, if given (checked to be in 0…N).
    pub fn agents_alive(&self) -> Option<usize> {
        self.agents_alive.as_ref().map(|k| **k as usize)
    }
    /// `detection_within`, seconds, if given.
    pub fn detection_within_secs(&self) -> Option<f64> {
        self.detection_within.value()
    }
    /// `reference_within`, if given.
    pub fn reference_within(&self) -> Option<f64> {
        self.reference_within.value()
    }
    /// `patterns_completed`, if given (checked against the formation's patterns by its law).
    pub fn patterns_completed(&self) -> Option<usize> {
        self.patterns_completed
            .as_ref()
            .map(|k| (**k).max(0) as usize)
    }
    /// `coordination_within`, if given.
    pub fn coordination_within(&self) -> Option<f64> {
        self.coordination_within.value()
    }
    /// `tracking_within`, if given.
    pub fn tracking_within(&self) -> Option<f64> {
        self.tracking_within.value()
    }

    /// Checks the keys that need the topology.
    pub(crate) fn validate(&self, topology: &Topology, src: &Source) -> Result<(), ScenarioError> {
        if let Some(v) = &self.equilibrium_within
            && topology.is_switching()
            && topology.leader().is_none()
        {
            return Err(src.error(
                v.span(),
                "equilibrium_within needs a predicted equilibrium, and a switching set has one only when a single agent leads (no graph has a link into it, and the union of the graphs has a spanning tree rooted at it): remove it, or check consensus_within instead",
            ));
        }
        if let Some(v) = &self.agents_alive {
            let (k, n) = (**v, topology.agents());
            if k < 0 || k as u64 > n as u64 {
                return Err(src.error(
                    v.span(),
                    format!("agents_alive = {k}: expected a number of agents in 0…{n}"),
                ));
            }
        }
        Ok(())
    }

    /// Refuses the checks of a family the law's runs do not measure.
    pub(crate) fn check_measures(
        &self,
        measures: Measures,
        src: &Source,
    ) -> Result<(), ScenarioError> {
        fn span<T>(key: &Option<At<T>>) -> Option<std::ops::Range<usize>> {
            key.as_ref().map(At::span)
        }
        let families = [
            (
                Measures::Information,
                [
                    ("consensus_within", span(&self.consensus_within)),
                    ("equilibrium_within", span(&self.equilibrium_within)),
                    ("disagreement_above", span(&self.disagreement_above)),
                ],
                "checks information-only agents ([consensus] and the laws that extend it); this scenario's agents report no consensus measures: remove it",
            ),
            (
                Measures::Formation,
                [
                    ("coordination_within", span(&self.coordination_within)),
                    ("tracking_within", span(&self.tracking_within)),
                    ("patterns_completed", span(&self.patterns_completed)),
                ],
                "checks a formation of vehicles ([vehicle]); this scenario has none",
            ),
        ];
        for (family, keys, why) in families {
            if family == measures {
                continue;
            }
            if let Some((key, Some(span))) = keys.into_iter().find(|(_, s)| s.is_some()) {
                return Err(src.error(span, format!("{key} {why}")));
            }
        }
        Ok(())
    }
}

/// `[record]`: what the run folder keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Record {
    /// A whole number of ticks ≥ 1: one telemetry row per agent every this many ticks (which
    /// other ticks get a row is the telemetry rule of docs/PROTOCOL.md §9.1).
    #[serde(default = "every_tick")]
    pub every: At<Count>,
    /// Whether `launch` also records every `State` message its recorder receives in `run.mcap`
    /// (channel `/flotilla/states`).
    #[serde(default)]
    pub states: bool,
}

fn every_tick() -> At<Count> {
    At::unwritten(Count::known(1))
}

impl Default for Record {
    fn default() -> Self {
        Self {
            every: every_tick(),
            states: false,
        }
    }
}

impl Record {
    /// Ticks between telemetry rows, ≥ 1.
    pub fn every(&self) -> u64 {
        self.every.get()
    }
}

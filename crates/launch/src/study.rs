//! A launched satisficing spiral (Sec. 4.3.3, one process per robot) given the run folder of
//! `flotilla simulate`: the study's outcome rebuilt from the robots' telemetry of every tick
//! (`reference::studies::rebuild`), the telemetry kept every `[record] every` ticks as the
//! reference keeps it, and the pattern's start and completion among the events.

use reference::studies::StudyOutcome;
use reference::studies::rebuild::{completion_tick, rebuild};
use reference::{Event, EventKind, Sample};
use scenario::{SatisficingStudy, Scenario, StudyKind};

use crate::error::LaunchError;

/// The `[study.satisficing]` of `scenario`, if it has one: the one study that launches.
pub fn satisficing_study(scenario: &Scenario) -> Option<&SatisficingStudy> {
    match &scenario.study.as_ref()?.kind {
        StudyKind::Satisficing(s) => Some(s),
        _ => None,
    }
}

/// What the run folder of a launched spiral holds.
#[derive(Debug, Clone)]
pub struct SpiralRun {
    /// The telemetry kept: every `every`-th tick and the last, as `flotilla simulate` keeps it.
    pub samples: Vec<Sample>,
    /// The timeline's events with the pattern's start and completion.
    pub events: Vec<Event>,
    /// The study's outcome.
    pub outcome: StudyOutcome,
}

impl SpiralRun {
    /// Rebuilds the spiral from `samples` (both robots, every tick) and the timeline's
    /// `events` (start … end).
    pub fn rebuild(
        scenario: &Scenario,
        study: &SatisficingStudy,
        samples: &[Sample],
        mut events: Vec<Event>,
    ) -> Result<Self, LaunchError> {
        let outcome = rebuild(study, scenario, samples)?;
        let dt = scenario.run.dt;
        let ticks = scenario.run.ticks();
        let every = scenario.record.every.max(1);
        let kept = samples
            .iter()
            .filter(|s| s.tick.is_multiple_of(every) || s.tick == ticks)
            .cloned()
            .collect();
        let at = |tick: u64, kind| Event {
            time: tick as f64 * dt,
            tick,
            kind,
        };
        // As the reference: start, the pattern's start, its completion, the end.
        let start = events
            .iter()
            .position(|e| matches!(e.kind, EventKind::Start { .. }))
            .map_or(0, |i| i + 1);
        events.insert(start, at(0, EventKind::PatternStart { index: 1 }));
        if let Some(tick) = completion_tick(study, &outcome.records) {
            let end = events
                .iter()
                .position(|e| matches!(e.kind, EventKind::End))
                .unwrap_or(events.len());
            events.insert(end, at(tick, EventKind::PatternComplete { index: 1 }));
        }
        Ok(Self {
            samples: kept,
            events,
            outcome: StudyOutcome::Satisficing(Box::new(outcome)),
        })
    }
}

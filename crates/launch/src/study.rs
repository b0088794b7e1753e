//! A launched satisficing spiral (Sec. 4.3.3, one process per robot) given the run folder of
//! `flotilla simulate`: the study's outcome rebuilt from the robots' telemetry of every tick
//! (`reference::studies::rebuild`), the rows of the telemetry rule kept
//! (`rules::Schedule::records_at`) as the reference keeps them, and the pattern's start and
//! completion among the events.

use reference::studies::StudyOutcome;
use reference::studies::rebuild::{completion_tick, rebuild};
use rules::Schedule;
use rundata::{Event, EventKind, Sample};
use scenario::{SatisficingStudy, Scenario};

use crate::error::LaunchError;

/// What the run folder of a launched spiral holds.
#[derive(Debug, Clone)]
pub struct SpiralRun {
    /// The telemetry kept: the rows of the telemetry rule, as `flotilla simulate` keeps them.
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
        let schedule = Schedule::of(scenario);
        let kept = samples
            .iter()
            .filter(|s| schedule.records_at(s.tick, 0))
            .cloned()
            .collect();
        let at = |tick: u64, kind| Event {
            time: schedule.time(tick),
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

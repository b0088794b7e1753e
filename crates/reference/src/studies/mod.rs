//! The single-process worked examples of a `[study]` scenario: the satisficing spiral of
//! Sec. 4.3.3, UAV tracking of Sec. 5.2.4 and mobile-robot tracking of Sec. 5.3.
//!
//! Each runner calls the laws and closed loops of `control` (`unicycle::SpiralClosedLoop`,
//! `uav::SaturationController`, `uav::ClippedKanayama`, `robot::simulate_dynamic_tracking`, …),
//! emits one [`Sample`] per vehicle per recorded update and the start/end events to an
//! [`Observer`], and returns a typed outcome: the full trace at every update (for plots), the
//! numbers a summary needs, and the dissertation's claims about its figures, each checked.
//! Runs are deterministic: noise and sweeps are drawn from `run.seed`.
//!
//! | study | module | outcome |
//! |---|---|---|
//! | `[study.satisficing]` | [`satisficing`] | [`SatisficingOutcome`] |
//! | `[study.uav]` | [`uav`] | [`TrackingOutcome`] (with sweeps) |
//! | `[study.robot]` | [`robot`] | [`TrackingOutcome`] |
//!
//! [`simulate_study`] runs whichever the scenario has; [`rebuild`] gives a launched spiral run
//! (one process per robot) the same outcome from its records.

pub mod rebuild;
pub mod robot;
pub mod satisficing;
mod tracking;
pub mod uav;

use rundata::Claim;
pub use satisficing::{
    RobotMetrics, RobotRecord, SatisficingMetrics, SatisficingOutcome, SpiralRecord,
};
pub use tracking::{
    CaseKind, CaseMetrics, CaseOutcome, CaseStep, SweepCase, SweepOutcome, TrackingOutcome,
};

use rules::Schedule;
use scenario::{Scenario, Study, StudyKind};

use rundata::{Event, EventKind, Observer, Sample};

/// Why a study could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// A satisficing control could not be formed (a CLF condition failed at some state).
    #[error("the satisficing control failed at t = {t_s} s")]
    Satisficing {
        /// When.
        t_s: f64,
        /// Why.
        source: control::satisficing::SatisficingError,
    },
}

/// The outcome of a study run.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyOutcome {
    /// Sec. 4.3.3 (boxed: its metrics are large).
    Satisficing(Box<SatisficingOutcome>),
    /// Sec. 5.2.4.
    Uav(TrackingOutcome),
    /// Sec. 5.3.
    Robot(TrackingOutcome),
}

impl StudyOutcome {
    /// The dissertation's claims about the study's figures, each checked on this run.
    pub fn claims(&self) -> &[Claim] {
        match self {
            StudyOutcome::Satisficing(s) => &s.claims,
            StudyOutcome::Uav(t) | StudyOutcome::Robot(t) => &t.claims,
        }
    }
}

/// Runs `study`, the `[study]` of `scenario`, reporting samples and events to `observer`.
///
/// ```
/// let text = "name = \"s\"\n[run]\ndt = 0.05\nduration = 2.0\n[study.satisficing]\n";
/// let scenario = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
/// let study = scenario.agents.study().unwrap();
/// let mut out = rundata::Collect::default();
/// let outcome = reference::studies::simulate_study(&scenario, study, &mut out).unwrap();
/// let reference::studies::StudyOutcome::Satisficing(s) = outcome else { unreachable!() };
/// assert!((s.metrics.initial_measure - 0.1).abs() < 1e-12);
/// assert!(s.metrics.max_measure <= 0.2); // Lemma 4.3.1
/// assert_eq!(out.samples.len(), 2 * 41); // two robots, ticks 0…40
/// ```
pub fn simulate_study(
    scenario: &Scenario,
    study: &Study,
    observer: &mut dyn Observer,
) -> Result<StudyOutcome, StudyError> {
    observer.event(&Event {
        time: 0.0,
        tick: 0,
        kind: EventKind::Start {
            agents: study.vehicles(),
        },
    });
    let mut recorder = Recorder::new(scenario, observer);
    let outcome = match &study.kind {
        StudyKind::Satisficing(s) => {
            StudyOutcome::Satisficing(Box::new(satisficing::run(s, scenario, &mut recorder)?))
        }
        StudyKind::Uav(u) => StudyOutcome::Uav(uav::run(u, scenario, &mut recorder)),
        StudyKind::Robot(r) => StudyOutcome::Robot(robot::run(r, scenario, &mut recorder)),
    };
    let (time, tick) = recorder.last;
    observer.event(&Event {
        time,
        tick,
        kind: EventKind::End,
    });
    Ok(outcome)
}

/// Passes samples to the observer, keeping the rows of the telemetry rule
/// ([`Schedule::records_at`]) and each vehicle's last update, and reports progress.
pub(crate) struct Recorder<'a> {
    observer: &'a mut dyn Observer,
    schedule: Schedule,
    last: (f64, u64),
}

impl<'a> Recorder<'a> {
    fn new(scenario: &Scenario, observer: &'a mut dyn Observer) -> Self {
        Self {
            observer,
            schedule: Schedule::of(scenario),
            last: (0.0, 0),
        }
    }

    /// An event at `time`, `tick`.
    pub(crate) fn event(&mut self, time: f64, tick: u64, kind: EventKind) {
        self.observer.event(&Event { time, tick, kind });
    }

    /// An update of one vehicle at tick `tick` (`last` for its final update); the sample is
    /// built only when it is kept.
    pub(crate) fn sample(&mut self, tick: u64, last: bool, build: impl FnOnce() -> Sample) {
        if self.schedule.records_at(tick, 0) || last {
            let sample = build();
            self.last = (self.last.0.max(sample.time), self.last.1.max(sample.tick));
            self.observer.sample(&sample);
        }
    }

    /// Progress of the main run, at tick `tick`.
    pub(crate) fn progress(&mut self, tick: u64) {
        self.observer.progress(tick, self.schedule.ticks());
    }
}

//! A satisficing spiral run rebuilt from its robots' records: what gives a launched run of
//! Sec. 4.3.3 (one process per robot) the figures, metrics and claims of `flotilla simulate`.

use control::trajectory::Pose;
use control::unicycle::SpiralClosedLoop;
use rules::Schedule;
use rundata::{Event, EventKind, Sample};
use wire::AgentId;

use super::SatisficingStudy;
use super::run::{SatisficingOutcome, SpiralRecord, record};
use crate::Scenario;

/// Why recorded robot states do not make a spiral run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RebuildError {
    /// A robot's record of a tick is missing, or is not a satisficing robot's record.
    #[error(
        "robot {robot}'s record of tick {tick} is missing or is not a satisficing robot's (ξ = [s], state = [x, y, φ, x_h, y_h]); a launch records both robots at every tick"
    )]
    Missing {
        /// The robot.
        robot: AgentId,
        /// The tick.
        tick: u64,
    },
    /// The robots' copies of `s` differ, which the study's figures (one `s`) cannot show.
    #[error(
        "at tick {tick} robot 1 holds s = {s1} and robot 2 s = {s2}; the study's figures need one s"
    )]
    Disagree {
        /// The tick.
        tick: u64,
        /// Robot 1's `s`.
        s1: f64,
        /// Robot 2's `s`.
        s2: f64,
    },
    /// A robot applied other controls than the law gives at its recorded state.
    #[error(
        "at tick {tick} robot {robot} recorded controls {recorded:?}, but (4.31) at its recorded state gives {law:?}"
    )]
    Controls {
        /// The tick.
        tick: u64,
        /// The robot.
        robot: AgentId,
        /// `[v, ω, u_x, u_y]` as recorded.
        recorded: Vec<f64>,
        /// `[v, ω, u_x, u_y]` from the law.
        law: Vec<f64>,
    },
    /// The satisficing control does not exist at a recorded state.
    #[error("the satisficing control failed at t = {t_s} s: {source}")]
    Satisficing {
        /// When.
        t_s: f64,
        /// Why.
        source: control::satisficing::SatisficingError,
    },
}

/// The outcome of a spiral run rebuilt from its robots' records at every tick 0…K (a launch's
/// telemetry, one robot per process): the records, metrics and claims `flotilla simulate`
/// computes, evaluated at the recorded poses and `s`. The tracker is a pure function of the
/// state, so a stepped run whose states equal the reference's rebuilds the reference's outcome
/// exactly; each robot's recorded controls are checked against it.
///
/// On the wall clock each robot computed its control from the other's latest publication, so
/// their copies of `s` may differ by what a late message left out and their controls are not
/// the law's at the joint recorded state: the rebuild takes the mean `s` and the controls each
/// robot applied (the robust-set flag stays the law's at the joint state).
pub fn rebuild(
    study: &SatisficingStudy,
    scenario: &Scenario,
    samples: &[Sample],
) -> Result<SatisficingOutcome, RebuildError> {
    let dt = scenario.run.dt();
    let ticks = scenario.run.ticks();
    let wall = scenario.run.mode == scenario::Mode::Wall;
    let mut by_tick: Vec<[Option<&Sample>; 2]> = vec![[None, None]; ticks as usize + 1];
    for sample in samples {
        if let Some(slot) = by_tick
            .get_mut(sample.tick as usize)
            .and_then(|robots| robots.get_mut(sample.agent.index()))
        {
            *slot = Some(sample);
        }
    }
    let template = study.closed_loop();
    let formation = study.formation();
    let mut records = Vec::with_capacity(by_tick.len());
    for (k, robots) in by_tick.iter().enumerate() {
        let tick = k as u64;
        let state = |i: usize| -> Result<(Pose, f64, &[f64]), RebuildError> {
            let missing = RebuildError::Missing {
                robot: AgentId::from_index(i),
                tick,
            };
            let sample = robots[i].ok_or(missing.clone())?;
            let vehicle = sample.vehicle.as_ref().ok_or(missing.clone())?;
            match (vehicle.state.as_slice(), sample.xi.as_slice()) {
                ([x, y, heading, _, _], [s]) => {
                    Ok((Pose::new(*x, *y, *heading), *s, vehicle.controls.as_slice()))
                }
                _ => Err(missing),
            }
        };
        let (pose1, s1, controls1) = state(0)?;
        let (pose2, s2, controls2) = state(1)?;
        if s1 != s2 && !wall {
            return Err(RebuildError::Disagree { tick, s1, s2 });
        }
        let t_s = k as f64 * dt;
        let sim = SpiralClosedLoop {
            poses: [pose1, pose2],
            s: 0.5 * (s1 + s2),
            t_s,
            ..template
        };
        let step = sim
            .evaluate()
            .map_err(|source| RebuildError::Satisficing { t_s, source })?;
        let mut record = record(&step, sim.poses, &formation, study.offset_m());
        record.t_s = t_s;
        for (i, recorded) in [controls1, controls2].into_iter().enumerate() {
            let r = &mut record.robots[i];
            if wall {
                if let [v, omega, ux, uy] = *recorded {
                    r.command.v = v;
                    r.command.omega = omega;
                    r.u = [ux, uy];
                }
                continue;
            }
            let law = [r.command.v, r.command.omega, r.u[0], r.u[1]];
            if recorded != law {
                return Err(RebuildError::Controls {
                    tick,
                    robot: AgentId::from_index(i),
                    recorded: recorded.to_vec(),
                    law: law.to_vec(),
                });
            }
        }
        records.push(record);
    }
    Ok(SatisficingOutcome::of(study, records, dt))
}

/// The tick at which `s` first reaches `s₂` in `records` (ticks 0…K), as `flotilla simulate`
/// reports the pattern's completion.
pub fn completion_tick(study: &SatisficingStudy, records: &[SpiralRecord]) -> Option<u64> {
    let s2 = study.law().s2;
    records.iter().position(|r| r.s >= s2).map(|k| k as u64)
}

/// What the run folder of a launched spiral keeps of its telemetry (every tick of both robots)
/// and timeline, as `flotilla simulate` keeps them: the rows of the telemetry rule
/// ([`Schedule::records_at`]), and the pattern's start and completion among the `events`
/// (start … end).
pub fn launched_run(
    study: &SatisficingStudy,
    scenario: &Scenario,
    samples: &[Sample],
    mut events: Vec<Event>,
) -> Result<(Vec<Sample>, Vec<Event>), RebuildError> {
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
    Ok((kept, events))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rundata::Collect;

    fn spiral(every: u64) -> (Scenario, SatisficingStudy) {
        let text = format!(
            "name = \"s\"\n[run]\ndt = 0.05\nduration = 300.0\n[study.satisficing]\n[record]\nevery = {every}\n"
        );
        let scenario = Scenario::from_toml_str(&text, "s.toml").expect("valid");
        let crate::AnyLaw::Study(law) = &scenario.law else {
            panic!("a study")
        };
        let study = (***law.study.satisficing.as_ref().expect("a spiral")).clone();
        (scenario, study)
    }

    fn simulate(
        scenario: &Scenario,
        study: &SatisficingStudy,
    ) -> (SatisficingOutcome, Vec<Sample>) {
        let mut out = Collect::default();
        let outcome = study.simulate(scenario, &mut out).expect("the spiral runs");
        (outcome, out.samples)
    }

    #[test]
    fn the_records_of_every_tick_rebuild_the_reference_outcome_exactly() {
        let (scenario, study) = spiral(1);
        let (outcome, samples) = simulate(&scenario, &study);
        let rebuilt = rebuild(&study, &scenario, &samples).expect("every tick recorded");
        assert_eq!(rebuilt, outcome);
        let completion = completion_tick(&study, &rebuilt.records).expect("s reaches s₂");
        assert_eq!(
            outcome.metrics.completion_time_s,
            Some(completion as f64 * 0.05)
        );
    }

    #[test]
    fn decimated_records_are_refused_with_the_first_missing_tick() {
        let (scenario, study) = spiral(10);
        let (_, samples) = simulate(&scenario, &study);
        assert_eq!(
            rebuild(&study, &scenario, &samples),
            Err(RebuildError::Missing {
                robot: AgentId::from_index(0),
                tick: 1
            })
        );
    }

    #[test]
    fn controls_other_than_the_law_gives_are_caught() {
        let (scenario, study) = spiral(1);
        let (_, mut samples) = simulate(&scenario, &study);
        let tampered = samples
            .iter_mut()
            .find(|s| s.tick == 7 && s.agent.index() == 1)
            .and_then(|s| s.vehicle.as_mut())
            .expect("robot 2 at tick 7");
        tampered.controls[1] += 1e-9;
        assert!(matches!(
            rebuild(&study, &scenario, &samples),
            Err(RebuildError::Controls { tick: 7, robot, .. }) if robot == AgentId::from_index(1)
        ));
    }

    #[test]
    fn robots_holding_different_s_are_reported() {
        let (scenario, study) = spiral(1);
        let (_, mut samples) = simulate(&scenario, &study);
        let robot2 = samples
            .iter_mut()
            .find(|s| s.tick == 3 && s.agent.index() == 1)
            .expect("robot 2 at tick 3");
        robot2.xi[0] += 1e-6;
        assert!(matches!(
            rebuild(&study, &scenario, &samples),
            Err(RebuildError::Disagree { tick: 3, .. })
        ));
    }

    #[test]
    fn a_launched_run_keeps_the_reference_rows_and_events() {
        let (scenario, study) = spiral(1);
        let decimated = Scenario::from_toml_str(
            &scenario
                .to_resolved_toml()
                .replace("every = 1", "every = 7"),
            "s.toml",
        )
        .expect("valid");
        let mut reference = Collect::default();
        study
            .simulate(&decimated, &mut reference)
            .expect("the spiral runs");
        let (_, every_tick) = simulate(&scenario, &study);
        let bare: Vec<Event> = reference
            .events
            .iter()
            .filter(|e| matches!(e.kind, EventKind::Start { .. } | EventKind::End))
            .cloned()
            .collect();
        let (kept, events) =
            launched_run(&study, &decimated, &every_tick, bare).expect("every tick recorded");
        // The rows of the telemetry rule, as the reference keeps them, of far fewer ticks.
        assert_eq!(kept, reference.samples);
        assert!(6 * kept.len() < every_tick.len());
        assert_eq!(events, reference.events);
    }
}

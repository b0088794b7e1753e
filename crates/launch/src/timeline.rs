//! The run's `events.jsonl`: start, topology switches, faults and their detection, end — in
//! the order the reference simulator emits them, so that both runs' event files read alike.
//!
//! Switches are not reported by the agents: every process realises the same schedule from the
//! scenario and its seed (`scenario.topology.schedule(&run)`), so the launcher realises it too.
//! As in the reference, a switch is an event at the first tick k < K of a segment whose graph
//! differs from the previous one; at one tick, fault events come before the switch.

use laws::Scenario;
use rundata::{Detection, Event, EventKind};
use wire::AgentId;

/// Builds the event list of a run.
#[derive(Debug, Clone)]
pub struct Timeline {
    dt: f64,
    ticks: u64,
    agents: usize,
    switches: Vec<Event>,
    faults: Vec<Event>,
    detections: Vec<Detection>,
    /// Formation runs: pattern starts and completions, from the supervisor's decisions.
    patterns: Vec<(u64, u8, Event)>,
    formation: bool,
}

impl Timeline {
    /// The timeline of `scenario`, its switches realised.
    pub fn new(scenario: &Scenario) -> Self {
        let dt = scenario.run.dt();
        let ticks = scenario.run.ticks();
        let schedule = scenario.topology.schedule(&scenario.run);
        let mut switches = Vec::new();
        let mut previous: Option<usize> = None;
        for segment in schedule.segments() {
            if segment.start_tick >= ticks {
                break;
            }
            if previous.is_some_and(|p| p != segment.graph) {
                switches.push(Event {
                    time: segment.start_tick as f64 * dt,
                    tick: segment.start_tick,
                    kind: EventKind::Switch {
                        graph: segment.graph + 1,
                    },
                });
            }
            previous = Some(segment.graph);
        }
        Self {
            dt,
            ticks,
            agents: scenario.topology.agents(),
            switches,
            faults: Vec::new(),
            detections: Vec::new(),
            patterns: Vec::new(),
            formation: scenario.law.spec().sequencer().is_some(),
        }
    }

    /// Records the pattern events the supervisor's decisions imply, as the formation reference
    /// emits them: pattern 1 starts at tick 0; a pattern completes at the check tick whose
    /// decision counts it; the next one starts at the tick its transition names.
    pub fn patterns(&mut self, decisions: &[wire::Decision]) {
        if !self.formation {
            return;
        }
        let mut sorted = decisions.to_vec();
        sorted.sort_by_key(|d| d.check_stamp);
        sorted.dedup_by_key(|d| d.check_stamp);
        let at = |tick: u64, kind| Event {
            time: tick as f64 * self.dt,
            tick,
            kind,
        };
        let mut events = vec![(0, 0, at(0, EventKind::PatternStart { index: 1 }))];
        let mut completed = 0;
        let mut started: Vec<(u32, u64)> = Vec::new();
        for d in &sorted {
            for index in completed..d.completed {
                events.push((
                    d.check_stamp,
                    2,
                    at(
                        d.check_stamp,
                        EventKind::PatternComplete {
                            index: index as usize + 1,
                        },
                    ),
                ));
            }
            completed = completed.max(d.completed);
            if let Some((next, start)) = d.pending
                && start <= self.ticks
                && !started.contains(&(next, start))
            {
                started.push((next, start));
                events.push((
                    start,
                    0,
                    at(
                        start,
                        EventKind::PatternStart {
                            index: next as usize + 1,
                        },
                    ),
                ));
            }
        }
        self.patterns = events;
    }

    /// Records a fault event (kill, detection, restart …) at `tick`.
    pub fn fault(&mut self, tick: u64, kind: EventKind) {
        self.faults.push(Event {
            time: tick as f64 * self.dt,
            tick,
            kind,
        });
    }

    /// Records that every survivor noticed the kill of `agent` at `tick`, `after_s` wall seconds
    /// after it: a `detection` event, and the delay as a measurement.
    pub fn detection(&mut self, tick: u64, agent: AgentId, after_s: f64) {
        self.fault(tick, EventKind::Detection { agent });
        self.detections.push(Detection {
            agent,
            tick,
            after_s,
        });
    }

    /// The detection delays recorded so far.
    pub fn detections(&self) -> &[Detection] {
        &self.detections
    }

    /// The fault events recorded so far.
    pub fn faults(&self) -> &[Event] {
        &self.faults
    }

    /// The events of a run stopped after tick `last`: those of [`Timeline::events`] up to
    /// `last`, without the end.
    pub fn events_up_to(&self, last: u64) -> Vec<Event> {
        let mut events = self.events();
        events.retain(|e| e.tick <= last && e.kind != EventKind::End);
        events
    }

    /// Every event in order: start, then per tick the faults and the switch, then the end.
    pub fn events(&self) -> Vec<Event> {
        // Per tick, as the references emit them: a pattern start, the faults, a pattern
        // completion (the supervisor's check), the switch (the tick's updates).
        let mut middle: Vec<(u64, u8, &Event)> = self
            .faults
            .iter()
            .map(|e| (e.tick, 1, e))
            .chain(self.switches.iter().map(|e| (e.tick, 3, e)))
            .chain(
                self.patterns
                    .iter()
                    .map(|(tick, order, e)| (*tick, *order, e)),
            )
            .collect();
        // Stable: faults of one tick keep the order in which they were applied.
        middle.sort_by_key(|(tick, order, _)| (*tick, *order));
        let mut events = Vec::with_capacity(middle.len() + 2);
        events.push(Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start {
                agents: self.agents,
            },
        });
        events.extend(middle.into_iter().map(|(_, _, e)| e.clone()));
        events.push(Event {
            time: self.ticks as f64 * self.dt,
            tick: self.ticks,
            kind: EventKind::End,
        });
        events
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use rundata::Collect;

    fn load(text: &str) -> Scenario {
        Scenario::from_toml_str(text, "timeline-test.toml").expect("valid scenario")
    }

    /// The timeline's events equal the reference's.
    fn assert_same_as_reference(scenario: &Scenario, mut timeline: Timeline) {
        let mut reference = Collect::default();
        reference::simulate_agents(scenario, &mut reference).expect("reference runs");
        for fault in rules::Schedule::of(scenario).faults() {
            let kinds: Vec<EventKind> = match fault.kind {
                scenario::FaultKind::Kill(agent) => {
                    vec![EventKind::Kill { agent }, EventKind::Detection { agent }]
                }
                scenario::FaultKind::Restart(agent) => vec![EventKind::Restart { agent }],
                scenario::FaultKind::KillSupervisor => vec![EventKind::KillSupervisor],
                scenario::FaultKind::RestartSupervisor => vec![EventKind::RestartSupervisor],
                scenario::FaultKind::Freeze(agent) => vec![EventKind::Freeze { agent }],
                scenario::FaultKind::Thaw(agent) => vec![EventKind::Thaw { agent }],
                scenario::FaultKind::Partition(agent) => vec![EventKind::Partition { agent }],
                scenario::FaultKind::Heal(agent) => vec![EventKind::Heal { agent }],
            };
            for kind in kinds {
                timeline.fault(fault.tick, kind);
            }
        }
        assert_eq!(timeline.events(), reference.events);
    }

    #[test]
    fn random_switching_gives_the_reference_switch_events() {
        let scenario = load(
            r#"
            name = "sw"
            [run]
            dt = 0.01
            duration = 6.0
            seed = 3
            [topology]
            agents = 3
            graphs = [ { edges = [[1, 2, 1.0]] }, { edges = [[2, 3, 1.0]] }, { edges = [[3, 1, 1.0]] } ]
            switching = { mode = "random", dwell = [0.2, 0.5] }
            [consensus]
            initial = [0.0, 0.5, 1.0]
            "#,
        );
        let timeline = Timeline::new(&scenario);
        assert!(
            timeline.switches.len() > 3,
            "a 6 s random schedule with dwell ≤ 0.5 s switches several times"
        );
        assert_same_as_reference(&scenario, timeline);
    }

    #[test]
    fn an_interrupted_run_keeps_the_events_up_to_where_it_got_and_no_end() {
        let scenario = load(
            r#"
            name = "cut"
            [run]
            dt = 0.1
            duration = 4.0
            [topology]
            agents = 3
            graphs = [ { kind = "complete" }, { kind = "bidirectional-ring" } ]
            switching = { mode = "cycle", dwell = [1.0] }
            [consensus]
            initial = [0.0, 0.5, 1.0]
            "#,
        );
        let timeline = Timeline::new(&scenario);
        let whole = timeline.events();
        let cut = timeline.events_up_to(25);
        assert!(
            whole
                .iter()
                .any(|e| e.tick > 25 && e.kind != EventKind::End)
        );
        assert_eq!(
            cut,
            whole
                .iter()
                .filter(|e| e.tick <= 25 && e.kind != EventKind::End)
                .cloned()
                .collect::<Vec<_>>()
        );
        assert_eq!(cut.first().map(|e| e.tick), Some(0));
        assert!(
            cut.iter().any(|e| e.tick == 20),
            "the switch at 2 s is kept"
        );
    }

    #[test]
    fn faults_come_before_a_switch_at_the_same_tick() {
        let scenario = load(
            r#"
            name = "sw-faults"
            [run]
            dt = 0.1
            duration = 4.0
            [topology]
            agents = 3
            graphs = [ { kind = "complete" }, { kind = "bidirectional-ring" } ]
            switching = { mode = "cycle", dwell = [1.0] }
            [consensus]
            initial = [0.0, 0.5, 1.0]
            [[fault]]
            kind = "kill"
            agent = 2
            at = 1.0
            [[fault]]
            kind = "restart"
            agent = 2
            at = 3.0
            "#,
        );
        assert_same_as_reference(&scenario, Timeline::new(&scenario));
    }

    #[test]
    fn a_fixed_graph_has_only_start_and_end() {
        let scenario = load(
            r#"
            name = "fixed"
            [run]
            duration = 1.0
            [topology]
            adjacency = [[0.0, 1.0], [1.0, 0.0]]
            [consensus]
            initial = [0.0, 1.0]
            "#,
        );
        let events = Timeline::new(&scenario).events();
        assert_eq!(events.len(), 2);
        assert_eq!(events[0].kind, EventKind::Start { agents: 2 });
        assert_eq!(
            (events[1].tick, events[1].kind.clone()),
            (100, EventKind::End)
        );
    }
}

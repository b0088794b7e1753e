//! The tick loop of the reference (see the module doc of `agents`).

use std::sync::Arc;

use control::law::{Law, Snapshot, Step};
use control::sequencer::{Sequencer, Verdict};
use laws::{Scenario, build_law, state_len};
use rules::{Gathered, GraphCache, Graphs, Receiver, Resumed, Schedule, longest_delay_ticks};
use scenario::FaultKind;
use topology::Digraph;
use wire::{AgentId, Counters, Measures};

use super::history::History;
use crate::ReferenceError;
use rundata::{Detection, Event, EventKind, Observer, Sample};

/// One pattern of the sequence as the run went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PatternSpan {
    /// The pattern, 0-based.
    pub index: usize,
    /// The tick from which it was in force.
    pub start_tick: u64,
    /// The check tick at which the supervisor declared it complete, if it did.
    pub complete_tick: Option<u64>,
}

/// The end of a run of agents.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentsOutcome {
    /// ξᵢ at the last tick as telemetry records it (a dead agent: at its death).
    pub final_xi: Vec<Vec<f64>>,
    /// The vehicle's physical state at the last tick, for vehicle agents (a dead agent: frozen
    /// at its kill tick).
    pub final_vehicle: Vec<Option<Vec<f64>>>,
    /// Which agents are alive at the end.
    pub alive: Vec<bool>,
    /// Message counters (docs/PROTOCOL.md §9.2); `bytes_sent` is 0 (nothing is encoded).
    pub counters: Counters,
    /// Number of ticks K.
    pub ticks: u64,
    /// Formations: the patterns that came into force, in order.
    pub patterns: Vec<PatternSpan>,
    /// Formations: the number of patterns completed.
    pub patterns_completed: usize,
    /// Why the run stopped before its end, if it did: a law that cannot go on.
    pub stopped: Option<Stopped>,
}

/// A law that could not go on (`Law::failure`): the run stops at the first tick that finds it,
/// as that agent's process stops there (docs/PROTOCOL.md §9.12).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Stopped {
    /// The agent whose law failed.
    pub agent: AgentId,
    /// The tick the run stopped at, before anything of it was published.
    pub tick: u64,
    /// Why, in the law's words.
    pub reason: String,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "agent {} stopped at tick {}: {}",
            self.agent, self.tick, self.reason
        )
    }
}

/// Runs every agent of `scenario` to the end in one loop, reporting to `observer`.
///
/// ```
/// # let text = r#"
/// # name = "two"
/// # [run]
/// # dt = 0.01
/// # duration = 20.0
/// # [topology]
/// # adjacency = [[0.0, 1.0], [1.0, 0.0]]
/// # [consensus]
/// # initial = [[0.0], [1.0]]
/// # "#;
/// let scenario = laws::Scenario::from_toml_str(text, "two.toml").unwrap();
/// let mut out = rundata::Collect::default();
/// let end = reference::simulate_agents(&scenario, &mut out).unwrap();
/// assert!((end.final_xi[0][0] - 0.5).abs() < 1e-9);
/// ```
pub fn simulate_agents(
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<AgentsOutcome, ReferenceError> {
    let mut sim = Simulation::new(scenario)?;
    sim.run(observer);
    Ok(sim.outcome())
}

/// The supervisor G of a formation, and what it decided.
struct Supervision {
    sequencer: Sequencer,
    spans: Vec<PatternSpan>,
    /// The measures each agent published at the latest check tick (`None`: dead).
    measures: Vec<Option<Measures>>,
}

struct Simulation<'a> {
    scenario: &'a Scenario,
    schedule: Schedule,
    graphs: Graphs,
    cache: GraphCache,
    n: usize,
    laws: Vec<Box<dyn Law>>,
    history: History,
    /// Each agent's last recorded snapshot: what a restart resumes from.
    last_recorded: Vec<Snapshot>,
    supervision: Option<Supervision>,
    gathered: Gathered,
    counters: Counters,
    stopped: Option<Stopped>,
}

impl<'a> Simulation<'a> {
    fn new(scenario: &'a Scenario) -> Result<Self, ReferenceError> {
        let n = scenario.topology.agents();
        let len = state_len(scenario).ok_or_else(|| ReferenceError::OneProcess {
            scenario: scenario.name.clone(),
        })?;
        let laws: Vec<Box<dyn Law>> = AgentId::all(n)
            .map(|a| build_law(scenario, a, None))
            .collect::<Result<_, _>>()?;
        let schedule = Schedule::of(scenario);
        // A wanted stamp lies up to the longest delay back; the publication it reads, up to one
        // period further.
        let depth = longest_delay_ticks(&scenario.links, scenario.run.dt())
            + schedule.longest_period_ticks()
            + 1;
        let supervision = match scenario.law.spec().sequencer() {
            Some(config) => Some(Supervision {
                sequencer: Sequencer::new(config)
                    .map_err(|e| ReferenceError::Sequencer(e.to_string()))?,
                spans: Vec::new(),
                measures: vec![None; n],
            }),
            None => None,
        };
        Ok(Self {
            scenario,
            graphs: Graphs::of(scenario),
            cache: GraphCache::default(),
            n,
            last_recorded: laws.iter().map(|l| l.snapshot(0)).collect(),
            laws,
            history: History::new(depth, n, len),
            supervision,
            gathered: Gathered::default(),
            counters: Counters::default(),
            stopped: None,
            schedule,
        })
    }

    fn run(&mut self, observer: &mut dyn Observer) {
        let ticks = self.schedule.ticks();
        observer.event(&Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start { agents: self.n },
        });
        for k in 0..=ticks {
            if let Some(stopped) = self.failed_at(k) {
                self.stopped = Some(stopped);
                return;
            }
            let t = self.schedule.time(k);
            let pattern = self.pattern_at(k, t, observer);
            for agent in AgentId::all(self.n) {
                if self.history.alive[agent.index()] {
                    self.publish(agent, k, t, pattern, observer);
                }
            }
            self.apply_faults(k, t, pattern, observer);
            if k == ticks {
                break;
            }
            self.check(k, t, observer);
            self.update(k, t, pattern, observer);
            for (law, alive) in self.laws.iter_mut().zip(&self.history.alive) {
                if *alive {
                    law.advance();
                }
            }
            observer.progress(k, ticks);
        }
        observer.event(&Event {
            time: self.schedule.time(ticks),
            tick: ticks,
            kind: EventKind::End,
        });
    }

    /// The first live agent whose law cannot go on at the start of tick `k`, as its process
    /// would find it there.
    fn failed_at(&self, k: u64) -> Option<Stopped> {
        AgentId::all(self.n)
            .filter(|a| self.history.alive[a.index()])
            .find_map(|agent| {
                self.laws[agent.index()].failure().map(|reason| Stopped {
                    agent,
                    tick: k,
                    reason,
                })
            })
    }

    /// The pattern in force at `k` (0 without a supervisor), with a `pattern-start` event when
    /// it changes.
    fn pattern_at(&mut self, k: u64, t: f64, observer: &mut dyn Observer) -> usize {
        let Some(sup) = &mut self.supervision else {
            return 0;
        };
        let pattern = sup.sequencer.pattern_at(k);
        if sup.spans.last().is_none_or(|s| s.index != pattern) {
            sup.spans.push(PatternSpan {
                index: pattern,
                start_tick: k,
                complete_tick: None,
            });
            observer.event(&Event {
                time: t,
                tick: k,
                kind: EventKind::PatternStart { index: pattern + 1 },
            });
        }
        pattern
    }

    /// `agent` publishes its state of tick `k` if the publication rule says so (counted), its
    /// measures at check ticks and, by the telemetry rule, its telemetry.
    fn publish(
        &mut self,
        agent: AgentId,
        k: u64,
        t: f64,
        pattern: usize,
        observer: &mut dyn Observer,
    ) {
        let i = agent.index();
        let law = &self.laws[i];
        let life_start = self.history.join_stamp[i];
        if self.schedule.publishes_state_at(agent, k, life_start) {
            // Frozen, it publishes nothing, and its neighbours hear its last, held, state.
            self.history.publish(agent, k, law.state());
            if !self.schedule.frozen_at(agent, k) {
                self.counters.sent += 1;
            }
        }
        let check = self.schedule.is_check_tick(k);
        let record = self.schedule.records_at(k, self.history.join_stamp[i]);
        if !check && !record {
            return;
        }
        let snapshot = law.snapshot(pattern);
        if let Some(sup) = self.supervision.as_mut().filter(|_| check) {
            sup.measures[i] = Some(snapshot.measures);
        }
        if record {
            observer.sample(&Sample {
                agent,
                tick: k,
                time: t,
                xi: snapshot.xi.clone(),
                vehicle: snapshot.vehicle.clone(),
            });
            self.last_recorded[i] = snapshot;
        }
    }

    /// The faults of tick `k`, in the scenario's order.
    fn apply_faults(&mut self, k: u64, t: f64, pattern: usize, observer: &mut dyn Observer) {
        let faults: Vec<FaultKind> = self.schedule.faults_at(k).map(|f| f.kind).collect();
        let emit = |observer: &mut dyn Observer, kind| {
            observer.event(&Event {
                time: t,
                tick: k,
                kind,
            })
        };
        for kind in faults {
            match kind {
                FaultKind::Kill(a) if self.history.alive[a.index()] => {
                    self.history.alive[a.index()] = false;
                    if let Some(sup) = &mut self.supervision {
                        sup.measures[a.index()] = None;
                    }
                    emit(observer, EventKind::Kill { agent: a });
                    emit(observer, EventKind::Detection { agent: a });
                    observer.detection(&Detection {
                        agent: a,
                        tick: k,
                        after_s: 0.0,
                    });
                }
                FaultKind::Restart(a) if !self.history.alive[a.index()] => {
                    self.history.alive[a.index()] = true;
                    self.history.join_stamp[a.index()] = k;
                    emit(observer, EventKind::Restart { agent: a });
                    self.restart(a, k, t, observer);
                    self.publish(a, k, t, pattern, observer);
                }
                FaultKind::KillSupervisor => {
                    if let Some(sup) = &mut self.supervision {
                        sup.sequencer.kill();
                    }
                    emit(observer, EventKind::KillSupervisor);
                }
                FaultKind::RestartSupervisor => {
                    if let Some(sup) = &mut self.supervision {
                        sup.sequencer.restart(k);
                    }
                    emit(observer, EventKind::RestartSupervisor);
                }
                // A freeze or a partition acts through the schedule's rules (frozen_at, cut_at).
                FaultKind::Freeze(agent) => emit(observer, EventKind::Freeze { agent }),
                FaultKind::Thaw(agent) => emit(observer, EventKind::Thaw { agent }),
                FaultKind::Partition(agent) => emit(observer, EventKind::Partition { agent }),
                FaultKind::Heal(agent) => emit(observer, EventKind::Heal { agent }),
                // Killing the dead or restarting the living changes nothing.
                FaultKind::Kill(_) | FaultKind::Restart(_) => {}
            }
        }
    }

    /// `agent` rejoins at tick `k`: built again from its last recorded telemetry, then seeded
    /// with the values its first update would hear (docs/PROTOCOL.md §9.4).
    fn restart(&mut self, agent: AgentId, k: u64, t: f64, observer: &mut dyn Observer) {
        let last = &self.last_recorded[agent.index()];
        let resumed = Resumed {
            xi: &last.xi,
            vehicle_state: last.vehicle.as_ref().map(|v| v.state.as_slice()),
        };
        // Invariant: the law was built from this scenario at the start and its snapshots are
        // its own, so rebuilding it from one succeeds; should it not, the frozen law goes on.
        if let Ok(law) = build_law(self.scenario, agent, Some(resumed)) {
            self.laws[agent.index()] = law;
        }
        let graph = self.graph_at(k, t, observer);
        if self.gather(agent, k, &graph) {
            let heard = self.gathered.heard();
            self.laws[agent.index()].rejoin(&heard);
        }
    }

    /// The graph in force at `k`, with a `switch` event when the scheduled graph changes.
    fn graph_at(&mut self, k: u64, t: f64, observer: &mut dyn Observer) -> Arc<Digraph> {
        let (graph, switched) = self.cache.at(&self.graphs, k, &self.history.dead());
        if switched == Some(true) {
            observer.event(&Event {
                time: t,
                tick: k,
                kind: EventKind::Switch {
                    graph: self.graphs.index_at(k) + 1,
                },
            });
        }
        graph
    }

    /// The values `agent` hears at `k` on `graph`, into `self.gathered` (the reference has
    /// every value, so nothing is waited for); `false` if the rule could not complete.
    fn gather(&mut self, agent: AgentId, k: u64, graph: &Digraph) -> bool {
        let receiver = Receiver {
            me: agent,
            seed: self.scenario.run.seed,
            dt: self.schedule.dt(),
            links: &self.scenario.links,
            schedule: &self.schedule,
        };
        receiver
            .gather(
                k,
                graph.in_neighbours(agent.index()),
                &self.history,
                &mut self.gathered,
            )
            .is_ok()
    }

    /// The supervisor at tick `k`, from the measures of the live agents.
    fn check(&mut self, k: u64, t: f64, observer: &mut dyn Observer) {
        let Some(sup) = &mut self.supervision else {
            return;
        };
        if let Verdict::Complete { completed, .. } = sup.sequencer.check(k, &sup.measures) {
            if let Some(span) = sup.spans.iter_mut().rev().find(|s| s.index == completed) {
                span.complete_tick = Some(k);
            }
            observer.event(&Event {
                time: t,
                tick: k,
                kind: EventKind::PatternComplete {
                    index: completed + 1,
                },
            });
        }
    }

    /// Every live agent that updates at `k` hears its in-neighbours and updates.
    fn update(&mut self, k: u64, t: f64, pattern: usize, observer: &mut dyn Observer) {
        let graph = self.graph_at(k, t, observer);
        for agent in AgentId::all(self.n) {
            let i = agent.index();
            let frozen = self.schedule.frozen_at(agent, k);
            if !self.history.alive[i] || frozen || !self.schedule.updates_at(agent, k) {
                continue;
            }
            if !self.gather(agent, k, &graph) {
                continue;
            }
            self.counters.received += self.gathered.received();
            self.counters.dropped += self.gathered.dropped;
            let step = Step {
                tick: k,
                time: t,
                h: self.schedule.step_secs(agent),
                pattern,
            };
            let heard = self.gathered.heard();
            self.laws[i].update(&step, &heard);
        }
    }

    fn outcome(&self) -> AgentsOutcome {
        let (patterns, patterns_completed, pattern) = match &self.supervision {
            Some(sup) => (
                sup.spans.clone(),
                sup.sequencer.completed(),
                sup.sequencer.pattern_at(self.schedule.ticks()),
            ),
            None => (Vec::new(), 0, 0),
        };
        let snapshots: Vec<Snapshot> = self.laws.iter().map(|l| l.snapshot(pattern)).collect();
        AgentsOutcome {
            final_xi: snapshots.iter().map(|s| s.xi.clone()).collect(),
            final_vehicle: snapshots
                .iter()
                .map(|s| s.vehicle.as_ref().map(|v| v.state.clone()))
                .collect(),
            alive: self.history.alive.clone(),
            counters: self.counters,
            ticks: self.schedule.ticks(),
            patterns,
            patterns_completed,
            stopped: self.stopped.clone(),
        }
    }
}

//! The tick loop of the formation reference (see the module doc of `formation`).

use control::links::{LinkId, Reception};
use control::sequencer::{AgentMeasures, Sequencer, Verdict};
use control::spacecraft::SpacecraftState;
use control::virtual_structure::{CoordinationVector, XI_LEN};
use scenario::{FaultKind, Formation, Scenario};

use crate::lifecycle::{Lifecycle, Membership, TimedFault, fault_ticks};
use crate::output::{Counters, Event, EventKind, Observer, Sample};
use crate::timing::UpdateClock;
use control::formation::{VehicleAgent, received_xi, seed_from_neighbours};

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

/// The end of a formation run.
#[derive(Debug, Clone, PartialEq)]
pub struct FormationOutcome {
    /// ξ_i at the last tick (a dead agent: the value it had when it died).
    pub final_xi: Vec<CoordinationVector>,
    /// X_i at the last tick (a dead agent: frozen at its kill tick).
    pub final_states: Vec<SpacecraftState>,
    /// Which agents are alive at the end.
    pub alive: Vec<bool>,
    /// Message counters (docs/PROTOCOL.md §9.2).
    pub counters: Counters,
    /// Number of ticks K.
    pub ticks: u64,
    /// The patterns that came into force, in order.
    pub patterns: Vec<PatternSpan>,
    /// Number of patterns completed.
    pub patterns_completed: usize,
}

/// Runs `formation` of `scenario` to the end.
pub(super) fn run(
    scenario: &Scenario,
    formation: &Formation,
    observer: &mut dyn Observer,
) -> FormationOutcome {
    let mut sim = Simulation::new(scenario, formation);
    sim.run(observer);
    sim.outcome()
}

struct Simulation<'a> {
    scenario: &'a Scenario,
    formation: &'a Formation,
    n: usize,
    ticks: u64,
    every: u64,
    clock: UpdateClock,
    life: Lifecycle,
    faults: Vec<TimedFault>,
    agents: Vec<VehicleAgent>,
    /// ξ of every agent at the last D + 1 ticks, slot `k mod (D + 1)`, agent i at `i*19..`.
    history: Vec<Vec<f64>>,
    /// Each agent's last recorded (ξ, X): its state on restart.
    last_recorded: Vec<(CoordinationVector, SpacecraftState)>,
    measures: Vec<Option<AgentMeasures>>,
    sequencer: Sequencer,
    spans: Vec<PatternSpan>,
    counters: Counters,
}

impl<'a> Simulation<'a> {
    fn new(scenario: &'a Scenario, formation: &'a Formation) -> Self {
        let n = formation.agents();
        let dt = scenario.run.dt;
        let clock = UpdateClock::new(scenario);
        let agents: Vec<VehicleAgent> = (0..n)
            .map(|i| formation.vehicle_agent(i, dt, clock.period_ticks(i)))
            .collect();
        // Healing can create links that no graph has, so every link model counts.
        let links = &scenario.links;
        let longest_delay = links
            .overrides
            .iter()
            .map(|(_, m)| m.max_delay_ticks(dt))
            .chain([links.default.max_delay_ticks(dt)])
            .max()
            .unwrap_or(0);
        let flat: Vec<f64> = agents.iter().flat_map(|a| a.xi().to_array()).collect();
        let last_recorded = agents.iter().map(|a| (*a.xi(), *a.state())).collect();
        let sequencer = match Sequencer::new(formation.sequencer) {
            Ok(s) => s,
            // Invariant: scenario validation checked the sequencer configuration.
            Err(e) => unreachable!("validated sequencer configuration rejected: {e}"),
        };
        Self {
            scenario,
            formation,
            n,
            ticks: scenario.run.ticks(),
            every: scenario.record.every.max(1),
            clock,
            life: Lifecycle::new(scenario),
            faults: fault_ticks(scenario),
            agents,
            history: vec![flat; longest_delay as usize + 1],
            last_recorded,
            measures: vec![None; n],
            sequencer,
            spans: Vec::new(),
            counters: Counters::default(),
        }
    }

    fn run(&mut self, observer: &mut dyn Observer) {
        let dt = self.scenario.run.dt;
        observer.event(&Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start { agents: self.n },
        });
        for k in 0..=self.ticks {
            let t = k as f64 * dt;
            let pattern = self.sequencer.pattern_at(k);
            if self.spans.last().is_none_or(|s| s.index != pattern) {
                self.spans.push(PatternSpan {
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
            let fault_tick = self.faults.iter().any(|f| f.tick == k);
            let record = k % self.every == 0 || k == self.ticks || fault_tick;
            for i in 0..self.n {
                if self.life.alive[i] {
                    self.publish(i, k, t, pattern, record, observer);
                }
            }
            for change in self.life.apply_faults(k, t, observer) {
                match change {
                    Membership::Killed(a) => self.measures[a] = None,
                    Membership::Restarted(a) => {
                        self.restart(a, k, t, observer);
                        self.publish(a, k, t, pattern, true, observer);
                    }
                }
            }
            for f in self.faults.iter().filter(|f| f.tick == k) {
                match f.kind {
                    FaultKind::KillSupervisor => self.sequencer.kill(),
                    FaultKind::RestartSupervisor => self.sequencer.restart(k),
                    FaultKind::Kill(_) | FaultKind::Restart(_) => {}
                }
            }
            if k == self.ticks {
                break;
            }
            self.check(k, t, observer);
            self.update(k, t, pattern, observer);
            for i in (0..self.n).filter(|&i| self.life.alive[i]) {
                self.agents[i].advance();
            }
            observer.progress(k, self.ticks);
        }
        observer.event(&Event {
            time: self.ticks as f64 * dt,
            tick: self.ticks,
            kind: EventKind::End,
        });
    }

    /// Agent `i` publishes its state of tick `k` (counted unless k = K) and, when `record`,
    /// its telemetry.
    fn publish(
        &mut self,
        i: usize,
        k: u64,
        t: f64,
        pattern: usize,
        record: bool,
        observer: &mut dyn Observer,
    ) {
        let snap = self.agents[i].snapshot(&self.formation.patterns[pattern]);
        let slot = (k % self.history.len() as u64) as usize;
        self.history[slot][i * XI_LEN..(i + 1) * XI_LEN].copy_from_slice(&snap.xi);
        if k < self.ticks {
            self.counters.sent += 1;
        }
        self.measures[i] = Some(snap.measures);
        if record {
            self.last_recorded[i] = (*self.agents[i].xi(), *self.agents[i].state());
            observer.sample(&Sample {
                agent: i,
                tick: k,
                time: t,
                xi: snap.xi.to_vec(),
                vehicle: Some(snap.sample),
            });
        }
    }

    /// Agent `a` rejoins at tick `k`: its last recorded spacecraft state, ξ seeded from the
    /// values its first update would use.
    fn restart(&mut self, a: usize, k: u64, t: f64, observer: &mut dyn Observer) {
        let neighbours = self.gather(a, k, t, false, observer);
        let (last_xi, last_state) = self.last_recorded[a];
        let xi = seed_from_neighbours(&neighbours).unwrap_or(last_xi);
        let period = self.clock.period_ticks(a);
        let setup = self
            .formation
            .vehicle_setup(a, self.scenario.run.dt, period);
        self.agents[a] = VehicleAgent::new(setup, xi, last_state);
    }

    /// The neighbour values agent `i` uses at tick `k`, in sender order (§9.1); `count` adds
    /// them to the counters.
    fn gather(
        &mut self,
        i: usize,
        k: u64,
        t: f64,
        count: bool,
        observer: &mut dyn Observer,
    ) -> Vec<(f64, CoordinationVector)> {
        let (seed, dt) = (self.scenario.run.seed, self.scenario.run.dt);
        let depth = self.history.len() as u64;
        let graph = self.life.graph_at(k, t, observer);
        let mut out = Vec::with_capacity(graph.in_neighbours(i).len());
        for edge in graph.in_neighbours(i) {
            let j = edge.from;
            if !self.life.alive[j] {
                continue;
            }
            let link = LinkId { from: j, to: i };
            let model = self.scenario.links.model(link);
            match model.reception(seed, link, k, dt) {
                Reception::Use { stamp } if stamp >= self.life.join_stamp[j] => {
                    let slot = (stamp % depth) as usize;
                    let mut values = [0.0; XI_LEN];
                    values.copy_from_slice(&self.history[slot][j * XI_LEN..(j + 1) * XI_LEN]);
                    model.add_noise(seed, link, k, &mut values);
                    if let Some(x) = received_xi(&values) {
                        out.push((edge.weight, x));
                        if count {
                            self.counters.received += 1;
                        }
                    }
                }
                Reception::Dropped { stamp } if stamp >= self.life.join_stamp[j] && count => {
                    self.counters.dropped += 1;
                }
                _ => {}
            }
        }
        out
    }

    /// The supervisor at tick `k`, from the measures of the live agents.
    fn check(&mut self, k: u64, t: f64, observer: &mut dyn Observer) {
        if let Verdict::Complete { completed, .. } = self.sequencer.check(k, &self.measures) {
            if let Some(span) = self.spans.iter_mut().rev().find(|s| s.index == completed) {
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

    /// Every live agent that updates at `k` runs its control update.
    fn update(&mut self, k: u64, t: f64, pattern: usize, observer: &mut dyn Observer) {
        let goal = self.formation.patterns[pattern];
        for i in 0..self.n {
            if !self.life.alive[i] || !self.clock.updates_at(i, k) {
                continue;
            }
            let neighbours = self.gather(i, k, t, true, observer);
            self.agents[i].update(neighbours, &goal);
        }
    }

    fn outcome(&self) -> FormationOutcome {
        FormationOutcome {
            final_xi: self.agents.iter().map(|a| *a.xi()).collect(),
            final_states: self.agents.iter().map(|a| *a.state()).collect(),
            alive: self.life.alive.clone(),
            counters: self.counters,
            ticks: self.ticks,
            patterns: self.spans.clone(),
            patterns_completed: self.sequencer.completed(),
        }
    }
}

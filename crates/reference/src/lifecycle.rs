//! Who is alive at each tick, which graph is active, and the fault schedule — the parts of a
//! run that every law shares.
//!
//! The reference applies the fault schedule the way a stepped distributed run does (see
//! `docs/PROTOCOL.md`, "Stepped-mode rules"): at a fault's tick k = round(at / dt) every agent
//! first publishes its state of tick k; then the fault happens; then the tick's updates run on
//! the graph of the survivors. A killed agent's links vanish from tick k on and, with
//! `heal = "bypass"`, its live senders are linked to its live receivers
//! ([`topology::Digraph::bypassing`]). A restarted agent rejoins at its restart tick with the
//! state it last recorded; its messages stamped before the rejoin tick do not exist.

use std::sync::Arc;

use scenario::{FaultKind, Heal, Scenario};
use topology::{Digraph, Schedule};

use crate::output::{Event, EventKind, Observer};

/// A fault resolved to its tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimedFault {
    /// The tick at which it happens.
    pub tick: u64,
    /// What happens.
    pub kind: FaultKind,
}

/// The fault schedule in ticks, in order.
pub fn fault_ticks(scenario: &Scenario) -> Vec<TimedFault> {
    let dt = scenario.run.dt;
    scenario
        .faults
        .iter()
        .map(|f| TimedFault {
            tick: (f.at / dt).round() as u64,
            kind: f.kind,
        })
        .collect()
}

/// Liveness, rejoin stamps and the active graph over a run.
#[derive(Debug)]
pub struct Lifecycle {
    graphs: Vec<Digraph>,
    schedule: Schedule,
    heal: Heal,
    faults: Vec<TimedFault>,
    next_fault: usize,
    /// Whether each agent is alive.
    pub alive: Vec<bool>,
    /// The first stamp of each agent's current life (0, or its rejoin tick).
    pub join_stamp: Vec<u64>,
    current: Arc<Digraph>,
    current_key: Option<(usize, Vec<bool>)>,
}

/// A change of membership at a tick, for the law to act on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Membership {
    /// Agent left.
    Killed(usize),
    /// Agent rejoined and must resume from its last recorded state.
    Restarted(usize),
}

impl Lifecycle {
    /// The lifecycle of `scenario`, everyone alive at tick 0.
    pub fn new(scenario: &Scenario) -> Self {
        let n = scenario.topology.agents;
        let graphs = scenario.topology.graphs.clone();
        let current = Arc::new(graphs[0].clone());
        Self {
            schedule: scenario.topology.schedule(&scenario.run),
            graphs,
            heal: scenario.topology.heal,
            faults: fault_ticks(scenario),
            next_fault: 0,
            alive: vec![true; n],
            join_stamp: vec![0; n],
            current,
            current_key: None,
        }
    }

    /// Applies the faults of tick `tick`, emitting their events, and returns the membership
    /// changes the law must act on (supervisor faults only produce events).
    pub fn apply_faults(
        &mut self,
        tick: u64,
        time: f64,
        observer: &mut dyn Observer,
    ) -> Vec<Membership> {
        let mut changes = Vec::new();
        while let Some(f) = self.faults.get(self.next_fault).filter(|f| f.tick <= tick) {
            let f = *f;
            self.next_fault += 1;
            let mut emit = |kind| observer.event(&Event { time, tick, kind });
            match f.kind {
                FaultKind::Kill(a) if self.alive[a] => {
                    self.alive[a] = false;
                    emit(EventKind::Kill { agent: a + 1 });
                    emit(EventKind::Detection {
                        agent: a + 1,
                        after_s: 0.0,
                    });
                    changes.push(Membership::Killed(a));
                }
                FaultKind::Restart(a) if !self.alive[a] => {
                    self.alive[a] = true;
                    self.join_stamp[a] = tick;
                    emit(EventKind::Restart { agent: a + 1 });
                    changes.push(Membership::Restarted(a));
                }
                FaultKind::KillSupervisor => emit(EventKind::KillSupervisor),
                FaultKind::RestartSupervisor => emit(EventKind::RestartSupervisor),
                // Killing the dead or restarting the living changes nothing.
                FaultKind::Kill(_) | FaultKind::Restart(_) => {}
            }
        }
        changes
    }

    /// The graph the updates of `tick` use: the scheduled graph, healed around the dead.
    /// Emits a `switch` event when the scheduled graph changes after tick 0.
    pub fn graph_at(&mut self, tick: u64, time: f64, observer: &mut dyn Observer) -> Arc<Digraph> {
        let index = self.schedule.graph_at(tick);
        let key = (index, self.alive.clone());
        if self.current_key.as_ref() != Some(&key) {
            if self
                .current_key
                .as_ref()
                .is_some_and(|(old, _)| *old != index)
            {
                observer.event(&Event {
                    time,
                    tick,
                    kind: EventKind::Switch { graph: index + 1 },
                });
            }
            let dead: Vec<bool> = self.alive.iter().map(|a| !a).collect();
            self.current = Arc::new(match self.heal {
                _ if !dead.contains(&true) => self.graphs[index].clone(),
                Heal::Bypass => self.graphs[index].bypassing(&dead),
                Heal::None => self.graphs[index].without_agents(&dead),
            });
            self.current_key = Some(key);
        }
        Arc::clone(&self.current)
    }

    /// Number of live agents.
    pub fn alive_count(&self) -> usize {
        self.alive.iter().filter(|a| **a).count()
    }
}

//! The centralized reference for information-only agents (chapter 3): all N agents' consensus
//! updates (3.1)/(3.3)/(3.7) in one loop, with the scenario's link impairments, switching
//! schedule, per-agent periods and fault schedule.
//!
//! Cost per tick is O(edges · p): each agent visits its in-neighbour list; no dense matrix is
//! formed (those live in `topology`, for prediction only). States are kept in flat arrays, and
//! a ring of the last D + 1 ticks serves delayed messages, D being the longest link delay.
//!
//! This loop is written apart from the agent runtime on purpose: both call the same
//! `control::consensus` and `control::links` functions with the same neighbours in the same
//! (sender) order, so a stepped distributed run must reproduce these numbers exactly.

use control::consensus::{Neighbour, continuous_step, discrete_step, sync_error, weighted_mean};
use control::links::{LinkId, Reception};
use scenario::{Consensus, Scenario, Scheme};

use crate::lifecycle::{Lifecycle, Membership};
use crate::output::{Counters, Event, EventKind, Observer, Sample};
use crate::timing::UpdateClock;
use crate::uav_layer::UavLayer;

/// Why the reference could not run a scenario.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReferenceError {
    /// The scenario has no `[consensus]` section.
    #[error("scenario `{0}` has no [consensus] section; the consensus reference needs one")]
    NotConsensus(String),
}

/// The end of a consensus run.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsensusOutcome {
    /// ξᵢ at the last tick (a dead agent keeps the value it had when it died).
    pub final_xi: Vec<Vec<f64>>,
    /// Which agents are alive at the end.
    pub alive: Vec<bool>,
    /// Message counters.
    pub counters: Counters,
    /// Number of ticks K.
    pub ticks: u64,
}

/// Runs the consensus reference over the whole scenario, reporting to `observer`.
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
/// let scenario = scenario::Scenario::from_toml_str(text, "two.toml").unwrap();
/// let mut out = reference::Collect::default();
/// let end = reference::simulate_consensus(&scenario, &mut out).unwrap();
/// assert!((end.final_xi[0][0] - 0.5).abs() < 1e-9);
/// ```
pub fn simulate_consensus(
    scenario: &Scenario,
    observer: &mut dyn Observer,
) -> Result<ConsensusOutcome, ReferenceError> {
    let law = scenario
        .consensus
        .as_ref()
        .ok_or_else(|| ReferenceError::NotConsensus(scenario.name.clone()))?;
    let mut sim = Simulation::new(scenario, law);
    sim.run(observer);
    Ok(sim.outcome())
}

struct Simulation<'a> {
    scenario: &'a Scenario,
    law: &'a Consensus,
    n: usize,
    p: usize,
    ticks: u64,
    every: u64,
    clock: UpdateClock,
    life: Lifecycle,
    /// ξ of every agent, flat: agent i at `i*p..(i+1)*p`.
    xi: Vec<f64>,
    next: Vec<f64>,
    /// ξ at the last D + 1 ticks, slot `k mod (D + 1)`.
    history: Vec<Vec<f64>>,
    /// Each agent's last recorded ξ, its state on restart.
    last_recorded: Vec<Vec<f64>>,
    /// Each agent's synchronisation error at its latest update: `max_j max_c |ξᵢ − ξⱼ|` over
    /// the neighbour values it used (0 before its first update).
    sync: Vec<f64>,
    /// `[uavs]`: every agent's UAV, flown on its clock ξᵢ.
    uavs: Option<UavLayer<'a>>,
    counters: Counters,
}

impl<'a> Simulation<'a> {
    fn new(scenario: &'a Scenario, law: &'a Consensus) -> Self {
        let n = scenario.topology.agents;
        let p = law.components();
        let dt = scenario.run.dt;
        let union = scenario.topology.union();
        let longest_delay = union
            .edges()
            .iter()
            .map(|e| {
                scenario
                    .links
                    .model(LinkId {
                        from: e.from,
                        to: e.to,
                    })
                    .max_delay_ticks(dt)
            })
            .max()
            .unwrap_or(0);
        let xi: Vec<f64> = law.initial.iter().flatten().copied().collect();
        Self {
            scenario,
            law,
            n,
            p,
            ticks: scenario.run.ticks(),
            every: scenario.record.every.max(1),
            clock: UpdateClock::new(scenario),
            life: Lifecycle::new(scenario),
            next: xi.clone(),
            history: vec![xi.clone(); longest_delay as usize + 1],
            last_recorded: law.initial.clone(),
            sync: vec![0.0; n],
            uavs: UavLayer::new(scenario, &xi),
            xi,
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
        let mut input = vec![0.0; self.p];
        let mut received: Vec<Vec<f64>> = Vec::new();
        for k in 0..=self.ticks {
            let t = k as f64 * dt;
            self.publish(k);
            for i in 0..self.n {
                if self.life.alive[i] && (k % self.every == 0 || k == self.ticks) {
                    self.record(i, k, t, observer);
                }
            }
            for change in self.life.apply_faults(k, t, observer) {
                if let Membership::Restarted(a) = change {
                    // A UAV's clock is seeded from its neighbours' (§9.9); an information-only
                    // agent resumes its last recorded state.
                    let seeded = match self.uavs {
                        Some(_) => self.seeded_clock(a, k, t, observer),
                        None => None,
                    };
                    let resumed = seeded.unwrap_or_else(|| self.last_recorded[a].clone());
                    self.xi[a * self.p..(a + 1) * self.p].copy_from_slice(&resumed);
                    self.sync[a] = 0.0;
                    if let Some(uavs) = &mut self.uavs {
                        uavs.restart(a, resumed[0]);
                    }
                    self.publish_one(k, a);
                    self.record(a, k, t, observer);
                }
            }
            if k == self.ticks {
                break;
            }
            self.law.input_at(t, &mut input);
            let has_input = self.law.input.is_some();
            self.step(k, t, &input, has_input, &mut received, observer);
            if let Some(uavs) = &mut self.uavs {
                uavs.advance(&self.life.alive, &self.xi, dt);
            }
            observer.progress(k, self.ticks);
        }
        observer.event(&Event {
            time: self.ticks as f64 * dt,
            tick: self.ticks,
            kind: EventKind::End,
        });
    }

    /// Every live agent publishes its state of tick `k` (not at the last tick: nobody needs it).
    fn publish(&mut self, k: u64) {
        for i in 0..self.n {
            if self.life.alive[i] {
                self.publish_one(k, i);
            }
        }
    }

    fn publish_one(&mut self, k: u64, i: usize) {
        let slot = (k % self.history.len() as u64) as usize;
        let range = i * self.p..(i + 1) * self.p;
        self.history[slot][range.clone()].copy_from_slice(&self.xi[range]);
        if k < self.ticks {
            self.counters.sent += 1;
        }
    }

    fn record(&mut self, i: usize, k: u64, t: f64, observer: &mut dyn Observer) {
        let xi = self.xi[i * self.p..(i + 1) * self.p].to_vec();
        self.last_recorded[i].clone_from(&xi);
        let sync = self.sync[i];
        let vehicle = self.uavs.as_mut().map(|u| u.record(i, sync));
        observer.sample(&Sample {
            agent: i,
            tick: k,
            time: t,
            xi,
            vehicle,
        });
    }

    /// The neighbour values agent `i` uses at tick `k` on `graph`, in sender order (§9.1), into
    /// `received[..used]` with their weights; returns `(used, dropped)`.
    fn gather(
        &self,
        i: usize,
        k: u64,
        graph: &topology::Digraph,
        received: &mut Vec<Vec<f64>>,
        weights: &mut Vec<f64>,
    ) -> (usize, u64) {
        let (seed, dt, p) = (self.scenario.run.seed, self.scenario.run.dt, self.p);
        let depth = self.history.len() as u64;
        weights.clear();
        let (mut used, mut dropped) = (0, 0);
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
                    if received.len() <= used {
                        received.push(vec![0.0; p]);
                    }
                    let value = &mut received[used];
                    value.copy_from_slice(&self.history[slot][j * p..(j + 1) * p]);
                    model.add_noise(seed, link, k, value);
                    weights.push(edge.weight);
                    used += 1;
                }
                Reception::Dropped { stamp } if stamp >= self.life.join_stamp[j] => dropped += 1,
                _ => {}
            }
        }
        (used, dropped)
    }

    /// A rejoining UAV agent's clock: the weighted mean of the neighbour clocks it hears at
    /// tick `k` (docs/PROTOCOL.md §9.9), or `None` if it hears no one.
    fn seeded_clock(
        &mut self,
        a: usize,
        k: u64,
        t: f64,
        observer: &mut dyn Observer,
    ) -> Option<Vec<f64>> {
        let graph = self.life.graph_at(k, t, observer);
        let (mut received, mut weights) = (Vec::new(), Vec::new());
        let (used, _) = self.gather(a, k, &graph, &mut received, &mut weights);
        let neighbours: Vec<Neighbour> = weights
            .iter()
            .zip(received.iter().take(used))
            .map(|(w, v)| (*w, v.as_slice()))
            .collect();
        weighted_mean(&neighbours)
    }

    fn step(
        &mut self,
        k: u64,
        t: f64,
        input: &[f64],
        has_input: bool,
        received: &mut Vec<Vec<f64>>,
        observer: &mut dyn Observer,
    ) {
        let p = self.p;
        let graph = self.life.graph_at(k, t, observer);
        self.next.copy_from_slice(&self.xi);
        let mut weights: Vec<f64> = Vec::new();
        for i in 0..self.n {
            if !self.life.alive[i] || !self.clock.updates_at(i, k) {
                continue;
            }
            let (used, dropped) = self.gather(i, k, &graph, received, &mut weights);
            self.counters.received += used as u64;
            self.counters.dropped += dropped;
            let neighbours: Vec<Neighbour> = weights
                .iter()
                .zip(received.iter())
                .map(|(w, v)| (*w, v.as_slice()))
                .collect();
            let own = &self.xi[i * p..(i + 1) * p];
            self.sync[i] = sync_error(own, &neighbours);
            let out = &mut self.next[i * p..(i + 1) * p];
            match self.law.scheme {
                Scheme::Continuous => {
                    let h = self.clock.step_secs(i);
                    continuous_step(
                        own,
                        &neighbours,
                        self.law.gamma,
                        h,
                        has_input.then_some(input),
                        out,
                    );
                }
                Scheme::Discrete => discrete_step(own, &neighbours, self.law.self_weight, out),
            }
        }
        std::mem::swap(&mut self.xi, &mut self.next);
    }

    fn outcome(&self) -> ConsensusOutcome {
        ConsensusOutcome {
            final_xi: self.xi.chunks(self.p.max(1)).map(<[f64]>::to_vec).collect(),
            alive: self.life.alive.clone(),
            counters: self.counters,
            ticks: self.ticks,
        }
    }
}

//! One information-only agent of chapter 3: its ξᵢ and its update, as a plain struct that the
//! stepped and wall loops drive. No I/O: the loops feed it the mailbox and the tick.
//!
//! The update follows exactly the rules the reference simulator follows (see `docs/PROTOCOL.md`,
//! "Stepped-mode rules"): neighbours in sender order, the link's pure reception decision, its
//! noise, then `control::consensus`. That is what makes a stepped distributed run give the
//! reference's numbers.

use control::consensus::{Neighbour, continuous_step, discrete_step};
use control::links::{LinkId, Reception};
use scenario::{Consensus, Heal, Scenario, Scheme};
use topology::{Digraph, Schedule};

use crate::mailbox::{Lookup, Mailbox};

/// Message counters, under the definitions of docs/PROTOCOL.md.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UpdateCounters {
    /// Neighbour values used in updates.
    pub received: u64,
    /// Neighbour values lost to dropout when an update wanted them.
    pub dropped: u64,
}

/// An update that cannot complete yet: it waits for `sender`'s value at `stamp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Waiting {
    /// The sender, 0-based.
    pub sender: usize,
    /// The stamp wanted.
    pub stamp: u64,
}

/// One agent's consensus state and law.
#[derive(Debug, Clone)]
pub struct ConsensusAgent {
    me: usize,
    law: Consensus,
    seed: u64,
    dt: f64,
    links: scenario::Links,
    graphs: Vec<Digraph>,
    schedule: Schedule,
    heal: Heal,
    period_ticks: u64,
    offset_ticks: u64,
    xi: Vec<f64>,
    next: Vec<f64>,
    input: Vec<f64>,
    /// The graph for the current (schedule index, dead set), cached.
    view: Option<(usize, Vec<bool>, Digraph)>,
    /// Counters so far.
    pub counters: UpdateCounters,
}

impl ConsensusAgent {
    /// Agent `me` (0-based) of `scenario`, starting from its initial state or from `resume`.
    /// Returns `None` if the scenario has no `[consensus]` section.
    pub fn new(scenario: &Scenario, me: usize, resume: Option<Vec<f64>>) -> Option<Self> {
        let law = scenario.consensus.clone()?;
        let dt = scenario.run.dt;
        let ticks = |secs: f64| (secs / dt).round().max(0.0) as u64;
        let xi = resume.unwrap_or_else(|| law.initial[me].clone());
        Some(Self {
            me,
            seed: scenario.run.seed,
            dt,
            links: scenario.links.clone(),
            graphs: scenario.topology.graphs.clone(),
            schedule: scenario.topology.schedule(&scenario.run),
            heal: scenario.topology.heal,
            period_ticks: ticks(scenario.timing.periods_secs[me]).max(1),
            offset_ticks: ticks(scenario.timing.start_offsets_secs[me]),
            next: xi.clone(),
            input: vec![0.0; xi.len()],
            xi,
            law,
            view: None,
            counters: UpdateCounters::default(),
        })
    }

    /// ξᵢ now.
    pub fn xi(&self) -> &[f64] {
        &self.xi
    }

    /// Whether this agent updates at tick `k` (its own period and start offset).
    pub fn updates_at(&self, k: u64) -> bool {
        k >= self.offset_ticks && (k - self.offset_ticks).is_multiple_of(self.period_ticks)
    }

    /// The agent's step h in seconds.
    pub fn step_secs(&self) -> f64 {
        self.period_ticks as f64 * self.dt
    }

    /// The 0-based graph of the switching set scheduled at tick `k`.
    pub fn scheduled_graph(&self, k: u64) -> usize {
        self.schedule.graph_at(k)
    }

    /// The senders this agent may ever listen to while nobody dies: its in-neighbours in any
    /// graph of the set.
    pub fn possible_senders(&self) -> Vec<usize> {
        let mut senders: Vec<usize> = self
            .graphs
            .iter()
            .flat_map(|g| g.in_neighbours(self.me).iter().map(|e| e.from))
            .collect();
        senders.sort_unstable();
        senders.dedup();
        senders
    }

    /// The links into this agent at tick `k`, given who is dead, healed by the scenario's rule.
    pub fn in_links(&mut self, k: u64, dead: &[bool]) -> Vec<(usize, f64)> {
        let index = self.schedule.graph_at(k);
        let fresh = match &self.view {
            Some((i, d, _)) => *i != index || d.as_slice() != dead,
            None => true,
        };
        if fresh {
            let base = &self.graphs[index];
            let graph = match self.heal {
                _ if !dead.contains(&true) => base.clone(),
                Heal::Bypass => base.bypassing(dead),
                Heal::None => base.without_agents(dead),
            };
            self.view = Some((index, dead.to_vec(), graph));
        }
        match &self.view {
            Some((_, _, g)) => g
                .in_neighbours(self.me)
                .iter()
                .map(|e| (e.from, e.weight))
                .collect(),
            None => Vec::new(),
        }
    }

    /// Tries the stepped-mode update of tick `k` from the mailbox. Returns the first value it
    /// still waits for, or completes the update (ξᵢ[k+1] becomes current) and returns `Ok`.
    /// Counters change only when the update completes.
    pub fn try_stepped_update(&mut self, k: u64, mailbox: &Mailbox) -> Result<(), Waiting> {
        let dead: Vec<bool> = (0..self.graphs[0].agents())
            .map(|j| mailbox.is_dead(j))
            .collect();
        let links = self.in_links(k, &dead);
        let mut values: Vec<(f64, Vec<f64>)> = Vec::with_capacity(links.len());
        let mut counters = self.counters;
        for (j, weight) in links {
            if mailbox.is_dead(j) {
                continue;
            }
            let link = LinkId {
                from: j,
                to: self.me,
            };
            let model = self.links.model(link);
            match model.reception(self.seed, link, k, self.dt) {
                Reception::Use { stamp } if stamp >= mailbox.join_stamp(j) => {
                    match mailbox.lookup(j, stamp) {
                        Lookup::Ready(xi) => {
                            let mut value = xi.to_vec();
                            model.add_noise(self.seed, link, k, &mut value);
                            values.push((weight, value));
                            counters.received += 1;
                        }
                        Lookup::Pending => return Err(Waiting { sender: j, stamp }),
                        Lookup::Absent => {}
                    }
                }
                Reception::Dropped { stamp } if stamp >= mailbox.join_stamp(j) => {
                    counters.dropped += 1;
                }
                _ => {}
            }
        }
        self.apply(k, &values);
        self.counters = counters;
        Ok(())
    }

    /// The wall-mode update at this agent's `update` index: the newest released value of each
    /// live in-neighbour (dropout already applied on arrival), with the link's noise.
    pub fn wall_update(
        &mut self,
        update: u64,
        k_for_graph: u64,
        mailbox: &Mailbox,
        now_wall_secs: f64,
    ) {
        let dead: Vec<bool> = (0..self.graphs[0].agents())
            .map(|j| mailbox.is_dead(j))
            .collect();
        let links = self.in_links(k_for_graph, &dead);
        let mut values: Vec<(f64, Vec<f64>)> = Vec::with_capacity(links.len());
        for (j, weight) in links {
            if let Some((_, xi)) = mailbox.latest_released(j, now_wall_secs) {
                let link = LinkId {
                    from: j,
                    to: self.me,
                };
                let mut value = xi.to_vec();
                self.links
                    .model(link)
                    .add_noise(self.seed, link, update, &mut value);
                values.push((weight, value));
                self.counters.received += 1;
            }
        }
        self.apply(k_for_graph, &values);
    }

    /// The law itself: (3.3)/(3.7) sampled, or (3.1), with the input u(t_k).
    fn apply(&mut self, k: u64, values: &[(f64, Vec<f64>)]) {
        let neighbours: Vec<Neighbour> = values.iter().map(|(w, v)| (*w, v.as_slice())).collect();
        match self.law.scheme {
            Scheme::Continuous => {
                self.law.input_at(k as f64 * self.dt, &mut self.input);
                let input = self.law.input.is_some().then_some(self.input.as_slice());
                let h = self.step_secs();
                continuous_step(
                    &self.xi,
                    &neighbours,
                    self.law.gamma,
                    h,
                    input,
                    &mut self.next,
                );
            }
            Scheme::Discrete => {
                discrete_step(&self.xi, &neighbours, self.law.self_weight, &mut self.next)
            }
        }
        std::mem::swap(&mut self.xi, &mut self.next);
    }
}

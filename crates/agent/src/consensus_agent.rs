//! One information-only agent of chapter 3: its ξᵢ and its update, as a plain struct that the
//! stepped and wall loops drive. No I/O: the loops feed it the mailbox and the tick.
//!
//! The update follows exactly the rules the reference simulator follows (see `docs/PROTOCOL.md`,
//! "Stepped-mode rules"): neighbours in sender order, the link's pure reception decision, its
//! noise, then `control::consensus`. That is what makes a stepped distributed run give the
//! reference's numbers.

use control::consensus::{Neighbour, continuous_step, discrete_step, sync_error};
use control::links::LinkId;
use scenario::{Consensus, Scenario, Scheme};
use wire::{Measures, VehicleSample};

use crate::graph_view::GraphView;
use crate::law::{Law, UpdateCounters, Waiting};
use crate::mailbox::Mailbox;
use crate::receive::Receiver;

/// One agent's consensus state and law.
#[derive(Debug, Clone)]
pub struct ConsensusAgent {
    me: usize,
    law: Consensus,
    seed: u64,
    dt: f64,
    links: scenario::Links,
    period_ticks: u64,
    offset_ticks: u64,
    xi: Vec<f64>,
    next: Vec<f64>,
    input: Vec<f64>,
    /// `max_j max_c |ξᵢ − ξⱼ|` over the neighbour values of the latest update (0 before).
    sync_error: f64,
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
            period_ticks: ticks(scenario.timing.periods_secs[me]).max(1),
            offset_ticks: ticks(scenario.timing.start_offsets_secs[me]),
            next: xi.clone(),
            input: vec![0.0; xi.len()],
            xi,
            law,
            sync_error: 0.0,
            counters: UpdateCounters::default(),
        })
    }

    /// ξᵢ now.
    pub fn state(&self) -> &[f64] {
        &self.xi
    }

    /// Replaces ξᵢ (a rejoining agent seeded from its neighbours).
    pub fn set_state(&mut self, xi: Vec<f64>) {
        self.next.clone_from(&xi);
        self.xi = xi;
    }

    /// The reception rule's neighbour values of tick `k` (§9.1), in sender order.
    pub(crate) fn gather(
        &self,
        k: u64,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<crate::receive::Received, Waiting> {
        self.receiver().gather_live(k, view, mailbox)
    }

    /// The synchronisation error of the latest update (0 before the first).
    pub fn sync_error(&self) -> f64 {
        self.sync_error
    }

    /// The agent's step h in seconds.
    pub fn step_secs(&self) -> f64 {
        self.period_ticks as f64 * self.dt
    }

    fn receiver(&self) -> Receiver<'_> {
        Receiver {
            me: self.me,
            seed: self.seed,
            dt: self.dt,
            links: &self.links,
        }
    }

    /// The wall-mode update at this agent's `update` index and simulated time `t`: the newest
    /// released value of each live in-neighbour (dropout already applied on arrival), with the
    /// link's noise.
    pub fn wall_update(
        &mut self,
        update: u64,
        t: f64,
        view: &mut GraphView,
        mailbox: &Mailbox,
        now_wall_secs: f64,
    ) {
        let dead: Vec<bool> = (0..view.agents()).map(|j| mailbox.is_dead(j)).collect();
        let k_for_graph = (t / self.dt).round() as u64;
        let links = view.in_links(k_for_graph, &dead);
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
        self.apply(t, &values);
    }

    /// The law itself: (3.3)/(3.7) sampled, or (3.1), with the input u(t).
    fn apply(&mut self, t: f64, values: &[(f64, Vec<f64>)]) {
        let neighbours: Vec<Neighbour> = values.iter().map(|(w, v)| (*w, v.as_slice())).collect();
        self.sync_error = sync_error(&self.xi, &neighbours);
        match self.law.scheme {
            Scheme::Continuous => {
                self.law.input_at(t, &mut self.input);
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

impl Law for ConsensusAgent {
    fn xi(&self) -> Vec<f64> {
        self.xi.clone()
    }

    fn updates_at(&self, k: u64) -> bool {
        k >= self.offset_ticks && (k - self.offset_ticks).is_multiple_of(self.period_ticks)
    }

    fn try_update(
        &mut self,
        k: u64,
        _pattern: usize,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<(), Waiting> {
        let got = self.gather(k, mailbox, view)?;
        self.counters.received += got.values.len() as u64;
        self.counters.dropped += got.dropped;
        self.apply(k as f64 * self.dt, &got.values);
        Ok(())
    }

    fn snapshot(&self, _pattern: usize) -> (Option<VehicleSample>, Measures) {
        (None, Measures::default())
    }

    fn counters(&self) -> UpdateCounters {
        self.counters
    }
}

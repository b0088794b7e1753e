//! The stepped clock (BRIEF §2, docs/PROTOCOL.md §9): logical ticks, each agent waiting for
//! exactly the stamps the delay rule names, holding at fault ticks until the launcher resumes,
//! and — for formations — following the supervisor's decisions, which take effect L ticks after
//! the check they answer.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use wire::{AgentEvent, Command, Decision, Measures, Phase};

use crate::config::AgentConfig;
use crate::error::AgentError;
use crate::graph_view::GraphView;
use crate::io::{Io, Signal};
use crate::law::{Law, Waiting};
use crate::mailbox::Mailbox;

/// After this long without progress a waiting agent logs what it waits for.
const WARN_AFTER: Duration = Duration::from_secs(10);
/// After this long without progress a waiting agent gives up with [`AgentError::Stalled`].
const STALL_AFTER: Duration = Duration::from_secs(300);

/// How a run ended for this agent.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentReport {
    /// ξᵢ at the end.
    pub final_xi: Vec<f64>,
    /// The last tick reached.
    pub last_tick: u64,
}

/// The supervisor's check rhythm, for formation agents.
#[derive(Debug, Clone, Copy)]
struct Checks {
    every: u64,
    lookahead: u64,
}

/// The state the loop keeps besides the law.
pub(crate) struct Stepped {
    cfg: AgentConfig,
    law: Box<dyn Law>,
    view: GraphView,
    mailbox: Mailbox,
    io: Io,
    /// This agent's own states from `first_stamp` on, for replays.
    history: Vec<Vec<f64>>,
    first_stamp: u64,
    started: bool,
    resumed: BTreeSet<u64>,
    finish: bool,
    /// The longest delay, in ticks, of any link into this agent (possible now or after healing).
    longest_delay: u64,
    /// Formation agents: when the supervisor checks, and its latest decision.
    checks: Option<Checks>,
    decision: Option<Decision>,
    /// Whether the supervisor's liveliness token is believed up.
    supervisor_up: bool,
}

impl Stepped {
    pub(crate) fn new(cfg: AgentConfig, law: Box<dyn Law>, io: Io) -> Self {
        let n = cfg.scenario.topology.agents;
        let first_stamp = cfg.resume.as_ref().map_or(0, |r| r.tick);
        let dt = cfg.scenario.run.dt;
        let links = &cfg.scenario.links;
        let longest_delay = (0..n)
            .map(|j| {
                links
                    .model(control::links::LinkId {
                        from: j,
                        to: cfg.agent,
                    })
                    .max_delay_ticks(dt)
            })
            .max()
            .unwrap_or(0);
        let mut mailbox = Mailbox::new(n);
        if let Some(resume) = &cfg.resume {
            for &dead in &resume.dead {
                mailbox.mark_dead(dead as usize - 1);
            }
            for &(agent, stamp) in &resume.join_stamps {
                mailbox.rejoin(agent as usize - 1, stamp);
            }
        }
        let checks = match (&cfg.scenario.formation, law.follows_patterns()) {
            (Some(f), true) => Some(Checks {
                every: f.sequencer.check_every_ticks,
                lookahead: f.sequencer.lookahead_ticks,
            }),
            _ => None,
        };
        let decision = cfg.resume.as_ref().and_then(|r| r.decision);
        Self {
            view: GraphView::new(&cfg.scenario, cfg.agent),
            cfg,
            law,
            mailbox,
            io,
            history: Vec::new(),
            first_stamp,
            started: false,
            resumed: BTreeSet::new(),
            finish: false,
            longest_delay,
            checks,
            decision,
            supervisor_up: true,
        }
    }

    /// Copies the law's received/dropped counts into the counters the status reports.
    fn sync_counters(&mut self) {
        let c = self.law.counters();
        self.io.counters.received = c.received;
        self.io.counters.dropped = c.dropped;
        self.io.decision = self.decision;
    }

    fn time(&self, k: u64) -> f64 {
        k as f64 * self.cfg.scenario.run.dt
    }

    fn dead(&self) -> Vec<bool> {
        (0..self.cfg.scenario.topology.agents)
            .map(|j| self.mailbox.is_dead(j))
            .collect()
    }

    /// The pattern in force at tick `k` by the latest decision held (0 before any).
    fn pattern_at(&self, k: u64) -> usize {
        self.decision.map_or(0, |d| d.pattern_at(k) as usize)
    }

    fn status(&mut self, k: u64, phase: Phase) -> Result<(), AgentError> {
        self.sync_counters();
        let pattern = self.checks.map(|_| self.pattern_at(k) as u32);
        let (_, measures) = self.law.snapshot(self.pattern_at(k));
        self.io
            .publish_status(k, self.time(k), phase, pattern, measures)?;
        Ok(())
    }

    /// Runs the whole stepped life of this agent.
    pub(crate) async fn run(mut self) -> Result<(AgentReport, Io), AgentError> {
        let ticks = self.cfg.scenario.run.ticks();
        let every = self.cfg.scenario.record.every.max(1);
        let fault_ticks = self.cfg.scenario.fault_ticks();
        for sender in self.view.possible_senders(&self.dead()) {
            self.io.listen_to(sender)?;
        }
        let rejoining = self.cfg.resume.is_some();
        if rejoining {
            self.request_replays(self.first_stamp)?;
        }
        self.io.announce()?;
        self.sync_counters();
        self.io.publish_status(
            self.first_stamp,
            self.time(self.first_stamp),
            Phase::Ready,
            None,
            Measures::default(),
        )?;
        if rejoining {
            self.io
                .publish_join(self.first_stamp, self.time(self.first_stamp))?;
            self.reseed(self.first_stamp).await?;
        } else {
            self.wait_until(0, "the supervisor's Start", |s| s.started)
                .await?;
        }
        let mut k = self.first_stamp;
        loop {
            if let Some(reason) = self.law.failure() {
                return Err(AgentError::Law { tick: k, reason });
            }
            let t = self.time(k);
            self.await_decision_for(k).await?;
            let pattern = self.pattern_at(k);
            if k < ticks {
                let xi = self.law.xi();
                self.io.publish_state(k, t, &xi)?;
                self.history.push(xi);
            }
            let fault_tick = fault_ticks.contains(&k);
            if k.is_multiple_of(every)
                || self.law.telemetry_every_tick()
                || k == ticks
                || fault_tick
                || (rejoining && k == self.first_stamp)
            {
                let (vehicle, _) = self.law.snapshot(pattern);
                self.io
                    .publish_telemetry(k, t, &self.law.telemetry_xi(), vehicle)?;
            }
            if self.checks.is_some_and(|c| k.is_multiple_of(c.every)) {
                self.status(k, Phase::Running)?;
            }
            if fault_tick {
                self.await_decisions_before(k).await?;
                self.status(k, Phase::Holding)?;
                self.wait_until(k, "the launcher's Resume", move |s| s.resumed.contains(&k))
                    .await?;
                self.after_resume(k);
            }
            if k >= ticks {
                break;
            }
            if self.law.updates_at(k) {
                self.update(k, pattern).await?;
            }
            self.law.advance();
            self.mailbox
                .prune_before((k + 1).saturating_sub(self.longest_delay));
            k += 1;
        }
        self.status(ticks, Phase::Finished)?;
        self.wait_until(ticks, "the Finish command", |s| s.finish)
            .await?;
        let report = AgentReport {
            final_xi: self.law.xi(),
            last_tick: ticks,
        };
        Ok((report, self.io))
    }

    /// A formation agent at tick `k` needs the decision of the check tick k − L, if the
    /// supervisor was alive for it (docs/PROTOCOL.md §9.7).
    async fn await_decision_for(&mut self, k: u64) -> Result<(), AgentError> {
        let Some(c) = self.checks else { return Ok(()) };
        let Some(check) = k.checked_sub(c.lookahead) else {
            return Ok(());
        };
        if !check.is_multiple_of(c.every) || !self.cfg.scenario.supervisor_alive_at(check) {
            return Ok(());
        }
        let what = format!("the supervisor's decision of check tick {check}");
        self.wait_until(k, &what, move |s| {
            !s.supervisor_up || s.decision.is_some_and(|d| d.check_stamp >= check)
        })
        .await
    }

    /// Before holding at fault tick `k`: every decision of a check tick before k the supervisor
    /// was alive for, so that whatever the fault does, every agent holds the same decisions.
    async fn await_decisions_before(&mut self, k: u64) -> Result<(), AgentError> {
        let Some(c) = self.checks else { return Ok(()) };
        let Some(mut check) = k.checked_sub(1).map(|last| last / c.every * c.every) else {
            return Ok(());
        };
        while !self.cfg.scenario.supervisor_alive_at(check) {
            match check.checked_sub(c.every) {
                Some(earlier) => check = earlier,
                None => return Ok(()),
            }
        }
        let what = format!("the supervisor's decision of check tick {check}");
        self.wait_until(k, &what, move |s| {
            !s.supervisor_up || s.decision.is_some_and(|d| d.check_stamp >= check)
        })
        .await
    }

    /// After the launcher resumes fault tick `k`: the supervisor is up or down as the fault
    /// schedule says (its own token may lag).
    fn after_resume(&mut self, k: u64) {
        if self.checks.is_some() {
            self.supervisor_up = self.cfg.scenario.supervisor_alive_at(k);
        }
    }

    /// A rejoining vehicle seeds ξᵢ from the values its first update would use.
    async fn reseed(&mut self, k: u64) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        loop {
            while let Some(signal) = self.io.try_next() {
                self.apply(k, signal)?;
            }
            let Waiting { sender, stamp } = match self.law.reseed(k, &self.mailbox, &mut self.view)
            {
                Ok(()) => return Ok(()),
                Err(waiting) => waiting,
            };
            let what = format!(
                "agent {}'s state of tick {stamp} to seed ξ from",
                sender + 1
            );
            self.wait_once(k, &what, started, &mut warned).await?;
        }
    }

    /// The update of tick `k`, waiting for whatever the delay rule names.
    async fn update(&mut self, k: u64, pattern: usize) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        loop {
            while let Some(signal) = self.io.try_next() {
                self.apply(k, signal)?;
            }
            let Waiting { sender, stamp } =
                match self
                    .law
                    .try_update(k, pattern, &self.mailbox, &mut self.view)
                {
                    Ok(()) => return Ok(()),
                    Err(waiting) => waiting,
                };
            let what = format!("agent {}'s state of tick {stamp}", sender + 1);
            self.wait_once(k, &what, started, &mut warned).await?;
        }
    }

    /// Processes signals until `done` holds.
    async fn wait_until(
        &mut self,
        k: u64,
        what: &str,
        done: impl Fn(&Self) -> bool,
    ) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        while !done(self) {
            self.wait_once(k, what, started, &mut warned).await?;
        }
        Ok(())
    }

    /// Waits for one signal and applies it, warning and finally failing if nothing comes.
    async fn wait_once(
        &mut self,
        k: u64,
        what: &str,
        started: Instant,
        warned: &mut bool,
    ) -> Result<(), AgentError> {
        match self.io.next(WARN_AFTER).await {
            Ok(Some(signal)) => self.apply(k, signal),
            Ok(None) => {
                let waited = started.elapsed();
                if waited >= STALL_AFTER {
                    return Err(AgentError::Stalled {
                        tick: k,
                        what: what.to_string(),
                        secs: waited.as_secs(),
                    });
                }
                if !*warned {
                    tracing::warn!(
                        agent = self.cfg.id(),
                        tick = k,
                        "still waiting for {what} after {} s",
                        waited.as_secs()
                    );
                    *warned = true;
                }
                Ok(())
            }
            Err(()) => Err(AgentError::Closed {
                tick: k,
                what: what.to_string(),
            }),
        }
    }

    /// Applies one signal at tick `k`.
    fn apply(&mut self, k: u64, signal: Signal) -> Result<(), AgentError> {
        let t = self.time(k);
        match signal {
            Signal::State { sender, stamp, xi } => self.mailbox.insert(sender, stamp, xi),
            Signal::Join {
                sender,
                start_stamp,
            } => {
                self.mailbox.rejoin(sender, start_stamp);
                self.io.publish_event(
                    k,
                    t,
                    AgentEvent::NeighbourJoined {
                        agent: sender as u32 + 1,
                    },
                )?;
            }
            Signal::AgentDied(agent) => {
                if !self.mailbox.is_dead(agent) {
                    self.mailbox.mark_dead(agent);
                    self.listen_to_healed_neighbours(k)?;
                    self.io.publish_event(
                        k,
                        t,
                        AgentEvent::NeighbourLost {
                            agent: agent as u32 + 1,
                        },
                    )?;
                }
            }
            Signal::Command(Command::Start { .. }) => self.started = true,
            Signal::Command(Command::Resume { stamp }) => {
                self.resumed.insert(stamp);
            }
            Signal::Command(Command::Finish) => self.finish = true,
            Signal::Command(Command::Decision(d)) => {
                if self
                    .decision
                    .is_none_or(|held| d.check_stamp > held.check_stamp)
                {
                    self.decision = Some(d);
                }
            }
            Signal::Command(Command::Pattern { .. }) => {}
            Signal::Supervisor(up) => self.supervisor_up = up,
            Signal::Replay { from_stamp } => self.replay(from_stamp)?,
        }
        Ok(())
    }

    /// After a death, subscribe to the senders the healed graphs add, and ask them for the
    /// states this agent may still need (PROTOCOL §9.4/§9.5).
    fn listen_to_healed_neighbours(&mut self, k: u64) -> Result<(), AgentError> {
        for sender in self.view.possible_senders(&self.dead()) {
            if self.io.listen_to(sender)? {
                let from = k.saturating_sub(self.longest_delay);
                self.io.request_replay(sender, from, k, self.time(k))?;
            }
        }
        Ok(())
    }

    /// A rejoining agent asks every live possible sender for what it will need.
    fn request_replays(&mut self, k: u64) -> Result<(), AgentError> {
        let from = k.saturating_sub(self.longest_delay);
        for sender in self.view.possible_senders(&self.dead()) {
            self.io.listen_to(sender)?;
            self.io.request_replay(sender, from, k, self.time(k))?;
        }
        Ok(())
    }

    /// Re-publishes this agent's recorded states from `from_stamp` on.
    fn replay(&self, from_stamp: u64) -> Result<(), AgentError> {
        let start = from_stamp.max(self.first_stamp);
        for (offset, xi) in self
            .history
            .iter()
            .enumerate()
            .skip((start - self.first_stamp) as usize)
        {
            let stamp = self.first_stamp + offset as u64;
            self.io.republish_state(stamp, self.time(stamp), xi)?;
        }
        Ok(())
    }
}

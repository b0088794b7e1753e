//! The stepped clock (BRIEF §2, PROTOCOL §9.1): logical ticks, each agent waiting for exactly
//! the stamps the delay rule names, holding at fault ticks until the launcher resumes.

use std::collections::BTreeSet;
use std::time::{Duration, Instant};

use wire::{AgentEvent, Command, Measures, Phase};

use crate::config::AgentConfig;
use crate::consensus_agent::{ConsensusAgent, Waiting};
use crate::error::AgentError;
use crate::io::{Io, Signal};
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

/// The state the loop keeps besides the law.
pub(crate) struct Stepped {
    pub cfg: AgentConfig,
    pub core: ConsensusAgent,
    pub mailbox: Mailbox,
    pub io: Io,
    /// This agent's own states from `first_stamp` on, for replays.
    history: Vec<Vec<f64>>,
    first_stamp: u64,
    started: bool,
    resumed: BTreeSet<u64>,
    finish: bool,
    /// The longest delay, in ticks, of any link into this agent (possible now or after healing).
    longest_delay: u64,
}

impl Stepped {
    pub(crate) fn new(cfg: AgentConfig, core: ConsensusAgent, io: Io) -> Self {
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
        Self {
            cfg,
            core,
            mailbox,
            io,
            history: Vec::new(),
            first_stamp,
            started: false,
            resumed: BTreeSet::new(),
            finish: false,
            longest_delay,
        }
    }

    /// Copies the law's received/dropped counts into the counters the status reports.
    fn sync_counters(&mut self) {
        self.io.counters.received = self.core.counters.received;
        self.io.counters.dropped = self.core.counters.dropped;
    }

    fn time(&self, k: u64) -> f64 {
        k as f64 * self.cfg.scenario.run.dt
    }

    /// Runs the whole stepped life of this agent.
    pub(crate) async fn run(mut self) -> Result<(AgentReport, Io), AgentError> {
        let ticks = self.cfg.scenario.run.ticks();
        let every = self.cfg.scenario.record.every.max(1);
        let fault_ticks: BTreeSet<u64> = self
            .cfg
            .scenario
            .faults
            .iter()
            .map(|f| (f.at / self.cfg.scenario.run.dt).round() as u64)
            .collect();
        for sender in self.core.possible_senders() {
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
        } else {
            self.wait_until(0, "the supervisor's Start", |s| s.started)
                .await?;
        }
        let mut k = self.first_stamp;
        loop {
            let t = self.time(k);
            if k < ticks {
                let xi = self.core.xi().to_vec();
                self.io.publish_state(k, t, &xi)?;
                self.history.push(xi);
            }
            if k.is_multiple_of(every) || k == ticks || (rejoining && k == self.first_stamp) {
                let xi = self.core.xi().to_vec();
                self.io.publish_telemetry(k, t, &xi, None)?;
            }
            if fault_ticks.contains(&k) {
                self.sync_counters();
                self.io
                    .publish_status(k, t, Phase::Holding, None, Measures::default())?;
                self.wait_until(k, "the launcher's Resume", move |s| s.resumed.contains(&k))
                    .await?;
            }
            if k >= ticks {
                break;
            }
            if self.core.updates_at(k) {
                self.update(k).await?;
            }
            self.mailbox
                .prune_before((k + 1).saturating_sub(self.longest_delay));
            k += 1;
        }
        self.sync_counters();
        self.io.publish_status(
            ticks,
            self.time(ticks),
            Phase::Finished,
            None,
            Measures::default(),
        )?;
        self.wait_until(ticks, "the Finish command", |s| s.finish)
            .await?;
        let report = AgentReport {
            final_xi: self.core.xi().to_vec(),
            last_tick: ticks,
        };
        Ok((report, self.io))
    }

    /// The update of tick `k`, waiting for whatever the delay rule names.
    async fn update(&mut self, k: u64) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        loop {
            while let Some(signal) = self.io.try_next() {
                self.apply(k, signal)?;
            }
            let Waiting { sender, stamp } = match self.core.try_stepped_update(k, &self.mailbox) {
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
            Signal::Command(Command::Pattern { .. }) | Signal::Supervisor(_) => {}
            Signal::Replay { from_stamp } => self.replay(from_stamp)?,
        }
        Ok(())
    }

    /// After a death, subscribe to the senders the healed graphs add, and ask them for the
    /// states this agent may still need (PROTOCOL §9.4/§9.5).
    fn listen_to_healed_neighbours(&mut self, k: u64) -> Result<(), AgentError> {
        let dead: Vec<bool> = (0..self.cfg.scenario.topology.agents)
            .map(|j| self.mailbox.is_dead(j))
            .collect();
        let graphs = self.cfg.scenario.topology.graphs.clone();
        for graph in &graphs {
            let healed = match self.cfg.scenario.topology.heal {
                scenario::Heal::Bypass => graph.bypassing(&dead),
                scenario::Heal::None => graph.without_agents(&dead),
            };
            for edge in healed.in_neighbours(self.cfg.agent) {
                if self.io.listen_to(edge.from)? {
                    let from = k.saturating_sub(self.longest_delay);
                    self.io.request_replay(edge.from, from, k, self.time(k))?;
                }
            }
        }
        Ok(())
    }

    /// A rejoining agent asks every live possible sender for what it will need.
    fn request_replays(&mut self, k: u64) -> Result<(), AgentError> {
        let from = k.saturating_sub(self.longest_delay);
        for sender in self.core.possible_senders() {
            if !self.mailbox.is_dead(sender) {
                self.io.request_replay(sender, from, k, self.time(k))?;
            }
        }
        self.listen_to_healed_neighbours(k)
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

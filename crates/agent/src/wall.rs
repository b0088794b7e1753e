//! The wall clock (BRIEF §2, PROTOCOL §9.6): each agent updates on its own timer — its own
//! period and start offset, scaled by `time_scale` — with the newest neighbour values whose
//! holding time (the link's delay) has passed. Not reproducible; compared with the reference by
//! tolerance.

use std::time::Duration;

use control::links::LinkId;
use tokio::time::Instant;
use wire::{AgentEvent, Command, Measures, Phase};

use crate::config::AgentConfig;
use crate::consensus_agent::ConsensusAgent;
use crate::error::AgentError;
use crate::graph_view::GraphView;
use crate::io::{Io, Signal};
use crate::mailbox::Mailbox;
use crate::stepped::AgentReport;

/// A wall-mode agent publishes its status (with its counters) every this many updates.
const STATUS_EVERY_UPDATES: u64 = 10;

/// How long a wall-mode agent waits for `Start` or `Finish` before it gives up.
const WAIT_LIMIT: Duration = Duration::from_secs(300);

pub(crate) struct Wall {
    pub cfg: AgentConfig,
    pub core: ConsensusAgent,
    pub view: GraphView,
    pub mailbox: Mailbox,
    pub io: Io,
    origin: Option<Instant>,
    started: bool,
    finish: bool,
}

impl Wall {
    pub(crate) fn new(cfg: AgentConfig, core: ConsensusAgent, io: Io) -> Self {
        let n = cfg.scenario.topology.agents;
        let mut mailbox = Mailbox::new(n);
        if let Some(resume) = &cfg.resume {
            for &dead in &resume.dead {
                mailbox.mark_dead(dead as usize - 1);
            }
        }
        Self {
            view: GraphView::new(&cfg.scenario, cfg.agent),
            cfg,
            core,
            mailbox,
            io,
            origin: None,
            started: false,
            finish: false,
        }
    }

    /// Copies the law's received/dropped counts into the counters the status reports.
    fn sync_counters(&mut self) {
        self.io.counters.received = self.core.counters.received;
        self.io.counters.dropped = self.core.counters.dropped;
    }

    fn wall_secs(&self) -> f64 {
        self.origin.map_or(0.0, |o| o.elapsed().as_secs_f64())
    }

    pub(crate) async fn run(mut self) -> Result<(AgentReport, Io), AgentError> {
        let run = self.cfg.scenario.run.clone();
        let scale = run.time_scale;
        let me = self.cfg.agent;
        let period = Duration::from_secs_f64(self.cfg.scenario.timing.periods_secs[me] / scale);
        let offset =
            Duration::from_secs_f64(self.cfg.scenario.timing.start_offsets_secs[me] / scale);
        let dead: Vec<bool> = (0..self.cfg.scenario.topology.agents)
            .map(|j| self.mailbox.is_dead(j))
            .collect();
        for sender in self.view.possible_senders(&dead) {
            self.io.listen_to(sender)?;
        }
        self.io.announce()?;
        self.sync_counters();
        self.io
            .publish_status(0, 0.0, Phase::Ready, None, Measures::default())?;
        // Update m = 1, 2, … fires at start_offset + (m − 1)·period (PROTOCOL §9.6; the
        // reference's ticks o_i + (m − 1)·m_i). A restarted agent continues the run's clock
        // where it stands (its restart time), not from zero: its update counter is the number
        // of updates due by then, and its simulated time picks up from there.
        let period_sim = self.cfg.scenario.timing.periods_secs[me];
        let offset_sim = self.cfg.scenario.timing.start_offsets_secs[me];
        let resumed_at = self.cfg.resume.as_ref().map(|r| r.tick as f64 * run.dt);
        let mut update: u64 = resumed_at.map_or(0, |t| {
            if t < offset_sim {
                0
            } else {
                ((t - offset_sim) / period_sim).floor() as u64 + 1
            }
        });
        if let Some(t) = resumed_at {
            self.io.publish_join(update, t)?;
            self.started = true;
        }
        self.pump_until(0, "the supervisor's Start", |w| w.started)
            .await?;
        let now = Instant::now();
        let elapsed = Duration::from_secs_f64(resumed_at.unwrap_or(0.0) / scale);
        let origin = now.checked_sub(elapsed).unwrap_or(now);
        self.origin = Some(origin);
        let t0 = resumed_at.unwrap_or(0.0);
        let xi = self.core.state().to_vec();
        self.io.publish_state(update, t0, &xi)?;
        self.io.publish_telemetry(update, t0, &xi, None)?;
        let mut next = origin + offset + period * (update as u32);
        loop {
            self.pump_until_instant(update, next).await?;
            update += 1;
            let t = next.duration_since(origin).as_secs_f64() * scale;
            if t > run.duration + 1e-9 {
                break;
            }
            let now = self.wall_secs();
            self.core
                .wall_update(update, t, &mut self.view, &self.mailbox, now);
            let xi = self.core.state().to_vec();
            self.io.publish_state(update, t, &xi)?;
            self.io.publish_telemetry(update, t, &xi, None)?;
            if update.is_multiple_of(STATUS_EVERY_UPDATES) {
                // Keeps the launcher's counters current, so a killed agent's traffic counts.
                self.sync_counters();
                self.io
                    .publish_status(update, t, Phase::Running, None, Measures::default())?;
            }
            next += period;
        }
        let end = run.duration;
        self.sync_counters();
        self.io
            .publish_status(update, end, Phase::Finished, None, Measures::default())?;
        self.pump_until(update, "the Finish command", |w| w.finish)
            .await?;
        Ok((
            AgentReport {
                final_xi: self.core.state().to_vec(),
                last_tick: update,
            },
            self.io,
        ))
    }

    async fn pump_until(
        &mut self,
        update: u64,
        what: &str,
        done: impl Fn(&Self) -> bool,
    ) -> Result<(), AgentError> {
        let deadline = Instant::now() + WAIT_LIMIT;
        while !done(self) {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(AgentError::Stalled {
                    tick: update,
                    what: what.to_string(),
                    secs: WAIT_LIMIT.as_secs(),
                });
            }
            match self.io.next(left).await {
                Ok(Some(signal)) => self.apply(update, signal)?,
                Ok(None) => {}
                Err(()) => {
                    return Err(AgentError::Closed {
                        tick: update,
                        what: what.to_string(),
                    });
                }
            }
        }
        Ok(())
    }

    async fn pump_until_instant(&mut self, update: u64, until: Instant) -> Result<(), AgentError> {
        loop {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(());
            }
            match self.io.next(left).await {
                Ok(Some(signal)) => self.apply(update, signal)?,
                Ok(None) => return Ok(()),
                Err(()) => {
                    return Err(AgentError::Closed {
                        tick: update,
                        what: "the next update".into(),
                    });
                }
            }
        }
    }

    fn apply(&mut self, update: u64, signal: Signal) -> Result<(), AgentError> {
        let seed = self.cfg.scenario.run.seed;
        let scale = self.cfg.scenario.run.time_scale;
        let t = self.wall_secs() * scale;
        match signal {
            Signal::State { sender, stamp, xi } => {
                let link = LinkId {
                    from: sender,
                    to: self.cfg.agent,
                };
                let model = self.cfg.scenario.links.model(link);
                if model.is_dropped(seed, link, stamp) {
                    self.core.counters.dropped += 1;
                } else {
                    let release = self.wall_secs() + model.delay_secs(seed, link, stamp) / scale;
                    self.mailbox.insert_held(sender, stamp, xi, release);
                }
            }
            Signal::Join {
                sender,
                start_stamp,
            } => {
                self.mailbox.rejoin(sender, start_stamp);
                self.io.publish_event(
                    update,
                    t,
                    AgentEvent::NeighbourJoined {
                        agent: sender as u32 + 1,
                    },
                )?;
            }
            Signal::AgentDied(agent) => {
                if !self.mailbox.is_dead(agent) {
                    self.mailbox.mark_dead(agent);
                    self.listen_to_healed(agent)?;
                    self.io.publish_event(
                        update,
                        t,
                        AgentEvent::NeighbourLost {
                            agent: agent as u32 + 1,
                        },
                    )?;
                }
            }
            Signal::Command(Command::Start { .. }) => self.started = true,
            Signal::Command(Command::Finish) => self.finish = true,
            Signal::Command(_) | Signal::Supervisor(_) | Signal::Replay { .. } => {}
        }
        Ok(())
    }

    /// Subscribes to the senders healing adds (wall mode needs no replay: latest values only).
    fn listen_to_healed(&mut self, _dead_agent: usize) -> Result<(), AgentError> {
        let dead: Vec<bool> = (0..self.cfg.scenario.topology.agents)
            .map(|j| self.mailbox.is_dead(j))
            .collect();
        for sender in self.view.possible_senders(&dead) {
            self.io.listen_to(sender)?;
        }
        Ok(())
    }
}

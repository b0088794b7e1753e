//! The agent's tick loop (docs/PROTOCOL.md §9, §9.6), on either clock:
//!
//! - **stepped**: logical ticks; an update waits for exactly the publications the reception
//!   rule names, every agent holds at fault ticks until the launcher resumes, and a formation
//!   agent waits for the supervisor's decision of tick k − L;
//! - **wall**: tick k starts `k·dt/time_scale` wall seconds after the run's origin; nothing is
//!   waited for: an update takes the latest publication at or before the one named that has
//!   arrived, and is late or missed by [`rules::WallClock::verdict`].
//!
//! Everything else — what is published when, which values an update hears, the law — is the
//! same rule for both, from `rules`. This loop moves messages and keeps time.

use std::collections::{BTreeSet, VecDeque};
use std::sync::Arc;
use std::time::Duration;

use tokio::time::Instant;

use control::law::{Law, Step};
use rules::{
    Gathered, GraphCache, Graphs, InjectedLateness, Receiver, Schedule, UpdateVerdict, Waiting,
    WallClock, longest_delay_ticks,
};
use wire::{AgentEvent, AgentId, Command, Decision, Measures, Phase, RunOrigin};

use crate::clock::monotonic_ns;
use crate::config::AgentConfig;
use crate::error::AgentError;
use crate::io::{Io, Signal};
use crate::mailbox::{Latest, Mailbox};
use crate::timing::TimingRecorder;

/// After this long without progress a waiting agent logs what it waits for.
const WARN_AFTER: Duration = Duration::from_secs(10);
/// After this long without progress a waiting agent gives up with [`AgentError::Stalled`].
const STALL_AFTER: Duration = Duration::from_secs(300);
/// A finished agent stops waiting for `Finish` once the supervisor's token has stayed away this
/// long during the wait (docs/PROTOCOL.md §9.11): the run ended while it was cut off. Three
/// times the launcher's own wait before it sends `Finish` for a silent supervisor (10 s), so
/// a run whose supervisor is down sends `Finish` well before.
const FINISH_WITHOUT_SUPERVISOR: Duration = Duration::from_secs(30);
/// Tokio's timers fire on whole milliseconds; the last stretch before a tick is slept with the
/// operating system's timer, which keeps ticks within tens of microseconds (inbound messages
/// wait in their channels meanwhile).
const FINE_SLEEP_NS: u64 = 2_000_000;
/// A wall-mode agent without supervisor checks publishes its status (counters and timing)
/// every this many updates made, agent i after updates i, i + this, … .
const STATUS_EVERY_UPDATES: u64 = 10;

/// What a waiting agent names in its warning or error: written only if it is shown, since
/// every wait of every tick would format it.
struct AwaitedState<'a> {
    sender: AgentId,
    stamp: u64,
    purpose: &'a str,
}

impl std::fmt::Display for AwaitedState<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "agent {}'s state of tick {} ({})",
            self.sender, self.stamp, self.purpose
        )
    }
}

/// How a run ended for this agent.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentReport {
    /// ξᵢ at the end, as its telemetry records it.
    pub final_xi: Vec<f64>,
    /// The last tick reached.
    pub last_tick: u64,
    /// How the wait after the last tick ended.
    pub ending: Ending,
}

/// How a finished agent's wait for `Finish` ended (docs/PROTOCOL.md §9.3, §9.11).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// `Finish` arrived.
    Finish,
    /// The supervisor's token stayed away for [`FINISH_WITHOUT_SUPERVISOR`] of the wait: the
    /// run ended without this agent hearing it (cut off when `Finish` went out).
    SupervisorGone,
}

/// What the agent believes of the supervisor's liveliness token.
#[derive(Debug, Clone, Copy)]
enum SupervisorToken {
    Up,
    Gone { since: Instant },
}

impl SupervisorToken {
    fn is_up(self) -> bool {
        matches!(self, SupervisorToken::Up)
    }

    /// Up or gone now; a token already gone stays gone since it went.
    fn set(self, up: bool, now: Instant) -> Self {
        match (up, self) {
            (true, _) => SupervisorToken::Up,
            (false, gone @ SupervisorToken::Gone { .. }) => gone,
            (false, SupervisorToken::Up) => SupervisorToken::Gone { since: now },
        }
    }

    /// How long the token has been gone at `now`, counting from `from` at the earliest.
    fn gone_for(self, from: Instant, now: Instant) -> Duration {
        match self {
            SupervisorToken::Up => Duration::ZERO,
            SupervisorToken::Gone { since } => now.saturating_duration_since(since.max(from)),
        }
    }
}

/// Which clock paces the ticks (module doc).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Pace {
    /// Logical ticks.
    Stepped,
    /// Ticks on the wall clock.
    Wall(WallClock),
}

/// The state the loop keeps besides the law.
pub(crate) struct TickLoop {
    cfg: AgentConfig,
    law: Box<dyn Law>,
    pace: Pace,
    schedule: Schedule,
    graphs: Arc<Graphs>,
    cache: GraphCache,
    mailbox: Mailbox,
    io: Io,
    gathered: Gathered,
    /// This agent's publications of the last `window` ticks (and the one before them), for
    /// replays: `(stamp, state)`, oldest first.
    history: VecDeque<(u64, Vec<f64>)>,
    /// How far back a replay can reach: the longest delay plus the longest period.
    window: u64,
    /// The first tick of this life (0, or the rejoin tick).
    life_start: u64,
    started: bool,
    resumed: BTreeSet<u64>,
    finish: bool,
    /// The longest delay, in ticks, of any link (possible now or after healing).
    longest_delay: u64,
    /// Formation agents: the supervisor's latest decision.
    decision: Option<Decision>,
    /// Whether the supervisor's liveliness token is believed up, and since when it is gone.
    supervisor: SupervisorToken,
    timing: TimingRecorder,
    /// Nanoseconds waited for messages in the current tick.
    waited_ns: u64,
    /// Wall mode: the updates `[timing] lateness` holds back.
    lateness: Option<InjectedLateness>,
}

impl TickLoop {
    pub(crate) fn new(cfg: AgentConfig, law: Box<dyn Law>, io: Io, pace: Pace) -> Self {
        let scenario = cfg.scenario();
        let life_start = cfg.resume.as_ref().map_or(0, |r| r.tick);
        let mut mailbox = Mailbox::new(scenario.topology.agents());
        if let Some(resume) = &cfg.resume {
            for &dead in &resume.dead {
                mailbox.mark_dead(dead);
            }
            for &(agent, stamp) in &resume.join_stamps {
                mailbox.rejoin(agent, stamp);
            }
        }
        let decision = cfg.resume.as_ref().and_then(|r| r.decision);
        let schedule = Schedule::of(scenario);
        let longest_delay = longest_delay_ticks(&scenario.links, scenario.run.dt());
        let lateness = match pace {
            Pace::Wall(_) => InjectedLateness::of(scenario),
            Pace::Stepped => None,
        };
        Self {
            window: longest_delay + schedule.longest_period_ticks(),
            schedule,
            graphs: Arc::clone(cfg.graphs()),
            cache: GraphCache::default(),
            longest_delay,
            cfg,
            law,
            pace,
            mailbox,
            io,
            gathered: Gathered::default(),
            history: VecDeque::new(),
            life_start,
            started: false,
            resumed: BTreeSet::new(),
            finish: false,
            decision,
            supervisor: SupervisorToken::Up,
            timing: TimingRecorder::new(),
            waited_ns: 0,
            lateness,
        }
    }

    fn me(&self) -> AgentId {
        self.cfg.agent
    }

    /// The pattern in force at tick `k` by the latest decision held (0 before any).
    fn pattern_at(&self, k: u64) -> usize {
        self.decision.map_or(0, |d| d.pattern_at(k) as usize)
    }

    fn status(&mut self, k: u64, phase: Phase) -> Result<(), AgentError> {
        self.io.decision = self.decision;
        let pattern = self.schedule.checks().map(|_| self.pattern_at(k) as u32);
        let measures = self.law.snapshot(self.pattern_at(k)).measures;
        let timing = Some(self.timing.report());
        self.io
            .publish_status(k, self.schedule.time(k), phase, pattern, measures, timing)?;
        Ok(())
    }

    /// Runs the whole life of this agent.
    pub(crate) async fn run(mut self) -> Result<(AgentReport, Io), AgentError> {
        let ticks = self.schedule.ticks();
        for sender in self
            .graphs
            .possible_senders(self.me(), &self.mailbox.dead())
        {
            self.io.listen_to(sender)?;
        }
        if self.cfg.resume.is_some() {
            self.request_replays(self.life_start)?;
        }
        self.io.announce()?;
        let first = self.life_start;
        self.io.publish_status(
            first,
            self.schedule.time(first),
            Phase::Ready,
            None,
            Measures::default(),
            None,
        )?;
        self.begin().await?;
        let start = self.life_start;
        let mut k = start;
        loop {
            if let Some(reason) = self.law.failure() {
                return Err(AgentError::Stopped { tick: k, reason });
            }
            if self.law.state().iter().any(|x| !x.is_finite()) {
                return Err(AgentError::Stopped {
                    tick: k,
                    reason:
                        "the law's state is no longer finite (NaN or infinity): the run diverged"
                            .into(),
                });
            }
            self.await_tick(k).await?;
            let tick_started = monotonic_ns();
            self.waited_ns = 0;
            let t = self.schedule.time(k);
            self.await_decision_for(k).await?;
            let pattern = self.pattern_at(k);
            if self.schedule.publishes_state_at(self.me(), k, start) {
                let state = self.law.state().to_vec();
                self.io.publish_state(k, t, &state)?;
                self.remember(k, state);
            }
            if self.schedule.publishes_telemetry_at(k, start) {
                let snapshot = self.law.snapshot(pattern);
                self.io
                    .publish_telemetry(k, t, &snapshot.xi, snapshot.vehicle)?;
            }
            if self.schedule.is_check_tick(k) {
                self.status(k, Phase::Running)?;
            }
            if matches!(self.pace, Pace::Stepped) && self.schedule.is_fault_tick(k) {
                self.hold(k).await?;
            }
            if k >= ticks {
                self.timing
                    .tick(k, tick_started, monotonic_ns(), self.waited_ns);
                break;
            }
            if self.schedule.updates_at(self.me(), k) {
                self.update(k, pattern).await?;
            }
            self.law.advance();
            self.mailbox
                .prune_before((k + 1).saturating_sub(self.longest_delay));
            self.timing
                .tick(k, tick_started, monotonic_ns(), self.waited_ns);
            k += 1;
        }
        self.status(ticks, Phase::Finished)?;
        let ending = self.await_finish(ticks).await?;
        let report = AgentReport {
            final_xi: self.law.snapshot(self.pattern_at(ticks)).xi,
            last_tick: ticks,
            ending,
        };
        Ok((report, self.io))
    }

    /// After the last tick: `Finish` (docs/PROTOCOL.md §9.3), or — the supervisor's token gone
    /// for [`FINISH_WITHOUT_SUPERVISOR`] of the wait — the end without it (§9.11).
    async fn await_finish(&mut self, ticks: u64) -> Result<Ending, AgentError> {
        let what = "the Finish command";
        let started = Instant::now();
        let mut warned = false;
        while !self.finish {
            let gone_for = self.supervisor.gone_for(started, Instant::now());
            let Some(left) = FINISH_WITHOUT_SUPERVISOR
                .checked_sub(gone_for)
                .filter(|l| !l.is_zero())
            else {
                tracing::warn!(
                    agent = %self.me(),
                    "the supervisor's token has been gone for {} s of the wait for Finish: the run ended without this agent hearing it (cut off from the router?); ending",
                    gone_for.as_secs()
                );
                return Ok(Ending::SupervisorGone);
            };
            self.wait_once(ticks, &what, started, &mut warned, left.min(WARN_AFTER))
                .await?;
        }
        Ok(Ending::Finish)
    }

    /// Until the first tick: the supervisor's `Start`, or — restarted — the rejoin (stepped:
    /// at the resume tick, with what the first update would hear; wall: at the tick the run's
    /// clock stands at once every live in-neighbour has been heard).
    async fn begin(&mut self) -> Result<(), AgentError> {
        let Some(resume) = self.cfg.resume.clone() else {
            return self
                .wait_until(0, "the supervisor's Start", |s| s.started)
                .await;
        };
        match self.pace {
            Pace::Stepped => {
                self.io.clock.start(resume.run_origin.unwrap_or_else(|| {
                    // Ages are measured against an origin; a stepped run needs no other.
                    crate::clock::origin_now()
                }));
                let k = self.life_start;
                self.io.publish_join(k, self.schedule.time(k))?;
                self.hear(k, "to rejoin with").await?;
            }
            Pace::Wall(clock) => {
                let origin = resume.run_origin.unwrap_or_else(|| {
                    let now = crate::clock::origin_now();
                    RunOrigin {
                        monotonic_ns: now.monotonic_ns.saturating_sub(clock.due_ns(resume.tick)),
                        ..now
                    }
                });
                self.io.clock.start(origin);
                self.wait_until(resume.tick, "a value from every live in-neighbour", |s| {
                    s.heard_every_in_neighbour()
                })
                .await?;
                let k = clock
                    .tick_at(self.io.clock.elapsed_ns())
                    .max(resume.tick)
                    .min(self.schedule.ticks());
                self.life_start = k;
                self.io.publish_join(k, self.schedule.time(k))?;
                self.hear(k, "to rejoin with").await?;
            }
        }
        let heard = self.gathered.heard();
        self.law.rejoin(&heard);
        Ok(())
    }

    /// Wall mode, rejoining: whether every live in-neighbour of the graph in force has a
    /// publication of its current life here.
    fn heard_every_in_neighbour(&mut self) -> bool {
        let Pace::Wall(clock) = self.pace else {
            return true;
        };
        let k = clock.tick_at(self.io.clock.elapsed_ns());
        let (graph, _) = self.cache.at(&self.graphs, k, &self.mailbox.dead());
        graph
            .in_neighbours(self.me().index())
            .iter()
            .map(|e| AgentId::from_index(e.from))
            .filter(|&j| !self.mailbox.is_dead(j))
            .all(|j| self.mailbox.sent_us(j, u64::MAX).is_some())
    }

    /// Wall mode: processes signals until tick `k` begins.
    async fn await_tick(&mut self, k: u64) -> Result<(), AgentError> {
        match self.pace {
            Pace::Stepped => Ok(()),
            Pace::Wall(clock) => self.await_instant(k, clock.due_ns(k)).await,
        }
    }

    /// Wall mode: processes signals until `due_ns` after the origin (at tick `k`).
    async fn await_instant(&mut self, k: u64, due_ns: u64) -> Result<(), AgentError> {
        loop {
            let left = due_ns.saturating_sub(self.io.clock.elapsed_ns());
            if left == 0 {
                return Ok(());
            }
            if left <= FINE_SLEEP_NS {
                std::thread::sleep(Duration::from_nanos(left));
                return Ok(());
            }
            match self
                .io
                .next(Duration::from_nanos(left - FINE_SLEEP_NS))
                .await
            {
                Ok(Some(signal)) => self.apply(k, signal)?,
                Ok(None) => {}
                Err(()) => {
                    return Err(AgentError::Closed {
                        tick: k,
                        what: format!("tick {k}"),
                    });
                }
            }
        }
    }

    /// Stepped mode, fault tick `k`: every decision before k in hand, hold until the launcher
    /// resumes.
    async fn hold(&mut self, k: u64) -> Result<(), AgentError> {
        self.await_decisions_before(k).await?;
        self.status(k, Phase::Holding)?;
        self.wait_until(k, "the launcher's Resume", move |s| s.resumed.contains(&k))
            .await?;
        if self.schedule.checks().is_some() {
            // The supervisor is up or down as the fault schedule says (its token may lag).
            self.supervisor = self
                .supervisor
                .set(self.schedule.supervisor_alive_at(k), Instant::now());
        }
        Ok(())
    }

    /// Stepped formation agent at tick `k`: the decision of the check tick k − L, if the
    /// supervisor was alive for it (docs/PROTOCOL.md §9.7). Wall mode waits for nothing.
    async fn await_decision_for(&mut self, k: u64) -> Result<(), AgentError> {
        let (Pace::Stepped, Some(c)) = (self.pace, self.schedule.checks()) else {
            return Ok(());
        };
        let Some(check) = k.checked_sub(c.lookahead) else {
            return Ok(());
        };
        if !self.schedule.is_check_tick(check) || !self.schedule.supervisor_alive_at(check) {
            return Ok(());
        }
        self.await_decision(k, check).await
    }

    /// Before holding at fault tick `k`: every decision of a check tick before k the supervisor
    /// was alive for, so that whatever the fault does, every agent holds the same decisions.
    async fn await_decisions_before(&mut self, k: u64) -> Result<(), AgentError> {
        let Some(c) = self.schedule.checks() else {
            return Ok(());
        };
        let Some(mut check) = k.checked_sub(1).map(|last| last / c.every * c.every) else {
            return Ok(());
        };
        while !self.schedule.supervisor_alive_at(check) {
            match check.checked_sub(c.every) {
                Some(earlier) => check = earlier,
                None => return Ok(()),
            }
        }
        self.await_decision(k, check).await
    }

    /// Waits at tick `k` for the decision of check tick `check` (or the supervisor's loss).
    async fn await_decision(&mut self, k: u64, check: u64) -> Result<(), AgentError> {
        let what = format!("the supervisor's decision of check tick {check}");
        self.wait_until(k, &what, move |s| {
            !s.supervisor.is_up() || s.decision.is_some_and(|d| d.check_stamp >= check)
        })
        .await
    }

    /// The values this agent hears at tick `k` by the reception rule, into `self.gathered`:
    /// stepped, waiting for whatever has not arrived; wall, the latest arrived.
    async fn hear(&mut self, k: u64, what: &str) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        loop {
            while let Some(signal) = self.io.try_next() {
                self.apply(k, signal)?;
            }
            let (graph, _) = self.cache.at(&self.graphs, k, &self.mailbox.dead());
            let receiver = Receiver {
                me: self.me(),
                seed: self.cfg.scenario().run.seed,
                dt: self.schedule.dt(),
                links: &self.cfg.scenario().links,
                schedule: &self.schedule,
            };
            let in_links = graph.in_neighbours(self.me().index());
            let gathered = match self.pace {
                Pace::Stepped => receiver.gather(k, in_links, &self.mailbox, &mut self.gathered),
                Pace::Wall(_) => {
                    receiver.gather(k, in_links, &Latest(&self.mailbox), &mut self.gathered)
                }
            };
            let Waiting { sender, stamp } = match gathered {
                Ok(()) => return Ok(()),
                Err(waiting) => waiting,
            };
            let awaited = AwaitedState {
                sender,
                stamp,
                purpose: what,
            };
            self.wait_once(k, &awaited, started, &mut warned, WARN_AFTER)
                .await?;
        }
    }

    /// The update of tick `k` (wall mode: late or missed, it is made all the same).
    async fn update(&mut self, k: u64, pattern: usize) -> Result<(), AgentError> {
        let me = self.me();
        let (verdict, late_by) = match self.pace {
            Pace::Stepped => (UpdateVerdict::OnTime, None),
            Pace::Wall(clock) => {
                let hold_ns = self.lateness.map_or(0, |l| l.hold_wall_ns(me, k));
                self.await_instant(k, clock.update_due_ns(k) + hold_ns)
                    .await?;
                let now = self.io.clock.elapsed_ns();
                let period = self.schedule.period_ticks(me);
                (
                    clock.verdict(k, period, now),
                    Some(now.saturating_sub(clock.update_due_ns(k))),
                )
            }
        };
        self.hear(k, "for the update").await?;
        let now_ns = self.io.clock.elapsed_ns();
        self.timing.update(verdict, now_ns, late_by);
        for (sender, stamp) in self.gathered.stamps() {
            if let Some(sent_us) = self.mailbox.sent_us(sender, stamp) {
                self.timing
                    .heard(sender, now_ns.saturating_sub(sent_us * 1_000));
            }
        }
        self.io.counters.received += self.gathered.received();
        self.io.counters.dropped += self.gathered.dropped;
        let step = Step {
            tick: k,
            time: self.schedule.time(k),
            h: self.schedule.step_secs(me),
            pattern,
        };
        let heard = self.gathered.heard();
        self.law.update(&step, &heard);
        let done = self.timing.updates_done();
        if matches!(self.pace, Pace::Wall(_))
            && self.schedule.checks().is_none()
            && (done + self.me().index() as u64).is_multiple_of(STATUS_EVERY_UPDATES)
        {
            // Keeps the launcher's counters and timing current, so that a killed agent's count.
            // Agents take turns (offset by their index), so that a thousand of them do not all
            // build and send their timing report at the same update.
            self.status(k, Phase::Running)?;
        }
        Ok(())
    }

    /// Processes signals until `done` holds.
    async fn wait_until(
        &mut self,
        k: u64,
        what: &str,
        done: impl Fn(&mut Self) -> bool,
    ) -> Result<(), AgentError> {
        let started = Instant::now();
        let mut warned = false;
        while !done(self) {
            self.wait_once(k, &what, started, &mut warned, WARN_AFTER)
                .await?;
        }
        Ok(())
    }

    /// Waits at most `timeout` for one signal and applies it, warning once the wait since
    /// `started` passes [`WARN_AFTER`] and failing at [`STALL_AFTER`].
    async fn wait_once(
        &mut self,
        k: u64,
        what: &(dyn std::fmt::Display + Sync),
        started: Instant,
        warned: &mut bool,
        timeout: Duration,
    ) -> Result<(), AgentError> {
        let before = monotonic_ns();
        let next = self.io.next(timeout).await;
        self.waited_ns += monotonic_ns().saturating_sub(before);
        match next {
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
                if !*warned && waited >= WARN_AFTER {
                    tracing::warn!(
                        agent = %self.me(),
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
        let t = self.schedule.time(k);
        match signal {
            Signal::State {
                sender,
                stamp,
                xi,
                sent_us,
            } => self.mailbox.insert(sender, stamp, xi, sent_us),
            Signal::Join {
                sender,
                start_stamp,
            } => {
                self.mailbox.rejoin(sender, start_stamp);
                let event = AgentEvent::NeighbourJoined {
                    agent: sender.get(),
                };
                self.io.publish_event(k, t, event)?;
            }
            Signal::AgentDied(agent) => {
                if !self.mailbox.is_dead(agent) {
                    self.mailbox.mark_dead(agent);
                    self.listen_to_healed_neighbours(k)?;
                    let event = AgentEvent::NeighbourLost { agent: agent.get() };
                    self.io.publish_event(k, t, event)?;
                }
            }
            Signal::Command(Command::Start { origin, .. }) => {
                if !self.started && self.cfg.resume.is_none() {
                    self.io.clock.start(origin);
                }
                self.started = true;
            }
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
            Signal::Command(Command::Pattern { .. } | Command::Fault { .. }) => {}
            Signal::Supervisor(up) => self.supervisor = self.supervisor.set(up, Instant::now()),
            Signal::Replay { from_stamp } => self.replay(from_stamp)?,
        }
        Ok(())
    }

    /// After a death, subscribe to the senders the healed graphs add, and ask them for the
    /// states this agent may still need (docs/PROTOCOL.md §9.4/§9.5).
    fn listen_to_healed_neighbours(&mut self, k: u64) -> Result<(), AgentError> {
        for sender in self
            .graphs
            .possible_senders(self.me(), &self.mailbox.dead())
        {
            if self.io.listen_to(sender)? {
                let from = k.saturating_sub(self.longest_delay);
                self.io
                    .request_replay(sender, from, k, self.schedule.time(k))?;
            }
        }
        Ok(())
    }

    /// A rejoining agent asks every live possible sender for what it will need.
    fn request_replays(&mut self, k: u64) -> Result<(), AgentError> {
        let from = k.saturating_sub(self.longest_delay);
        for sender in self
            .graphs
            .possible_senders(self.me(), &self.mailbox.dead())
        {
            self.io.listen_to(sender)?;
            self.io
                .request_replay(sender, from, k, self.schedule.time(k))?;
        }
        Ok(())
    }

    /// Keeps publication `stamp` for replays, forgetting what no replay can ask for: every
    /// publication older than the window but the latest of them.
    fn remember(&mut self, stamp: u64, state: Vec<f64>) {
        self.history.push_back((stamp, state));
        let oldest_needed = stamp.saturating_sub(self.window);
        while self
            .history
            .get(1)
            .is_some_and(|(next, _)| *next <= oldest_needed)
        {
            self.history.pop_front();
        }
    }

    /// Re-publishes this agent's publications a receiver wanting stamps from `from_stamp` on
    /// can use: the latest one at or before `from_stamp`, and every later one.
    fn replay(&self, from_stamp: u64) -> Result<(), AgentError> {
        let first = self
            .history
            .iter()
            .rposition(|(stamp, _)| *stamp <= from_stamp)
            .unwrap_or(0);
        for (stamp, xi) in self.history.iter().skip(first) {
            self.io
                .republish_state(*stamp, self.schedule.time(*stamp), xi)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gone_supervisor_token_counts_from_when_it_went_or_the_wait_began() {
        let t0 = Instant::now();
        let s = |secs| t0 + Duration::from_secs(secs);
        let gone = SupervisorToken::Up.set(false, s(10));
        assert!(!gone.is_up());
        // Gone again later: still gone since 10 s.
        let gone = gone.set(false, s(20));
        assert_eq!(gone.gone_for(t0, s(25)), Duration::from_secs(15));
        // A wait that began after the token went counts from its own start.
        assert_eq!(gone.gone_for(s(22), s(25)), Duration::from_secs(3));
        let up = gone.set(true, s(26));
        assert!(up.is_up());
        assert_eq!(up.gone_for(t0, s(30)), Duration::ZERO);
        assert_eq!(
            up.set(false, s(31)).gone_for(t0, s(40)),
            Duration::from_secs(9)
        );
    }
}

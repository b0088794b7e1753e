//! What the recorder knows: per agent its liveliness and its lives (statuses, telemetry
//! counts, last telemetry), the supervisor, the events reported, the commands seen — and the
//! launcher's roster. Pure bookkeeping: [`RecordState::apply_sample`] and
//! [`RecordState::apply_alive`] take what arrives.

use std::time::Instant;

use rundata::Sample;
use transport::Alive;
use wire::keys::{self, KeyKind, RunId};
use wire::{AgentEvent, AgentId, Command, Counters, Expected, Message, Phase, RunOrigin};

/// The latest `Status` of one agent life (or of the supervisor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatusRecord {
    /// Its phase.
    pub phase: Phase,
    /// Its stamp (tick).
    pub stamp: u64,
    /// Counters since the process started.
    pub counters: Counters,
    /// Telemetry messages the process published.
    pub telemetry_sent: u64,
    /// The latest supervisor decision the process holds (formation runs).
    pub decision: Option<wire::Decision>,
}

/// The last telemetry of a life: what a restart resumes from.
#[derive(Debug, Clone, PartialEq)]
pub struct LastTelemetry {
    /// Its tick.
    pub stamp: u64,
    /// ξᵢ.
    pub xi: Vec<f64>,
    /// The vehicle's physical state, for vehicle agents.
    pub vehicle_state: Option<Vec<f64>>,
}

/// One process lifetime of an agent.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Life {
    /// Telemetry messages received from this life.
    pub telemetry_received: u64,
    /// Its latest status.
    pub status: Option<StatusRecord>,
    /// Its latest telemetry.
    pub last_telemetry: Option<LastTelemetry>,
    /// The highest stamp seen from it (telemetry or status).
    pub latest_stamp: Option<u64>,
    /// How many reports the recorder held when this life began: later reports of its loss
    /// are about this life.
    pub reports_at_start: usize,
    /// When its liveliness token vanished, if it did.
    pub lost_at: Option<Instant>,
    /// Whether it was cut off from the run for a while (an external agent lost and back, in
    /// wall mode): what it published meanwhile never arrived, so its telemetry cannot be
    /// counted complete; it is once its final update's telemetry has arrived.
    pub interrupted: bool,
    /// The timing its latest status reported.
    pub timing: Option<wire::AgentTiming>,
}

impl Life {
    /// Whether its latest status says it holds at `tick`.
    pub fn holds_at(&self, tick: u64) -> bool {
        self.status
            .is_some_and(|s| s.phase == Phase::Holding && s.stamp == tick)
    }

    /// Whether it reported `Finished`.
    pub fn finished(&self) -> bool {
        self.status.is_some_and(|s| s.phase == Phase::Finished)
    }

    /// Whether every telemetry message it announced has arrived.
    pub fn telemetry_complete(&self) -> bool {
        self.status
            .is_some_and(|s| s.telemetry_sent == self.telemetry_received)
    }

    /// Whether it finished and everything it published arrived: every telemetry record it
    /// announced, or, for an interrupted life, the telemetry of its last update. Nothing of the
    /// run waits on such a life any more.
    pub fn delivered(&self) -> bool {
        self.finished()
            && (self.telemetry_complete() || (self.interrupted && self.final_telemetry_arrived()))
    }

    /// For a life that ended by a kill: whether the telemetry its last status announced has
    /// arrived. Exact in stepped mode, where that status is the hold at the kill tick; a lower
    /// bound in wall mode, where the process may have published more after its last status.
    pub fn ended_life_complete(&self) -> bool {
        self.interrupted
            || self
                .status
                .is_none_or(|s| self.telemetry_received >= s.telemetry_sent)
    }

    /// For an interrupted life that finished: whether the telemetry of its last update (a
    /// wall-mode agent's `Finished` status carries the update after its last one) has arrived.
    pub fn final_telemetry_arrived(&self) -> bool {
        match (&self.status, &self.last_telemetry) {
            (Some(status), Some(last)) => last.stamp + 1 >= status.stamp,
            _ => false,
        }
    }
}

/// What is known of one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentRecord {
    /// Whether its liveliness token exists.
    pub alive: bool,
    /// Its lives, the current one last (one from the start).
    pub lives: Vec<Life>,
    /// How many times its token vanished.
    pub losses: u64,
    /// When its token last came back after vanishing.
    pub returned_at: Option<Instant>,
}

impl AgentRecord {
    /// The current life.
    pub fn life(&self) -> &Life {
        // Invariant: `lives` starts with one life and only grows.
        &self.lives[self.lives.len() - 1]
    }

    fn life_mut(&mut self) -> &mut Life {
        let last = self.lives.len() - 1;
        &mut self.lives[last]
    }
}

/// An event an agent reported, with when the launcher received it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// The reporting agent.
    pub reporter: AgentId,
    /// What it saw.
    pub event: AgentEvent,
    /// The reporter's tick when it saw it.
    pub stamp: u64,
    /// When it reached the recorder.
    pub received: Instant,
}

/// The launcher's roster: who should be running. Kept with the recorded state so that every
/// wait re-reads it (a process killed by hand mid-wait leaves the roster at once).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Roster {
    /// Per agent, by index: started and not killed since.
    agents: Vec<bool>,
    /// Per agent, by index: the first tick of its current life (0, or its restart tick).
    join_tick: Vec<u64>,
    /// Whether the supervisor should be running.
    pub supervisor: bool,
}

impl Roster {
    /// The agents on the roster.
    pub fn live_ids(&self) -> Vec<AgentId> {
        AgentId::all(self.agents.len())
            .filter(|a| self.agents[a.index()])
            .collect()
    }

    /// The agents off the roster.
    pub fn dead_ids(&self) -> Vec<AgentId> {
        AgentId::all(self.agents.len())
            .filter(|a| !self.agents[a.index()])
            .collect()
    }

    /// Whether `agent` is on the roster.
    pub fn is_live(&self, agent: AgentId) -> bool {
        self.agents.get(agent.index()).copied().unwrap_or(false)
    }

    /// Puts `agent` on or off the roster.
    pub fn set_live(&mut self, agent: AgentId, live: bool) {
        if let Some(slot) = self.agents.get_mut(agent.index()) {
            *slot = live;
        }
    }

    /// The first tick of `agent`'s current life (0, or its restart tick).
    pub fn join_tick(&self, agent: AgentId) -> u64 {
        self.join_tick.get(agent.index()).copied().unwrap_or(0)
    }

    /// Notes that `agent`'s current life began at `tick`.
    pub fn set_join_tick(&mut self, agent: AgentId, tick: u64) {
        if let Some(slot) = self.join_tick.get_mut(agent.index()) {
            *slot = tick;
        }
    }
}

/// Everything recorded so far.
#[derive(Debug)]
pub struct RecordState {
    /// Who the launcher has running (not received: the launcher's own view).
    pub roster: Roster,
    run: RunId,
    /// Per agent, by index ([`RecordState::agent`]).
    pub agents: Vec<AgentRecord>,
    /// Whether the supervisor's token exists.
    pub supervisor_alive: bool,
    /// How many times the supervisor's token appeared.
    pub supervisor_appearances: u64,
    /// The supervisor's latest status.
    pub supervisor_status: Option<StatusRecord>,
    /// Every telemetry sample, in arrival order.
    pub samples: Vec<Sample>,
    /// Every agent event, in arrival order.
    pub reports: Vec<Report>,
    /// When the first `Command::Start` was seen.
    pub started: Option<Instant>,
    /// The run's origin on this process's monotonic clock: `Start`'s own when the supervisor
    /// shares this clock, else the instant `Start` arrived (what a restarted wall-mode agent
    /// paces its ticks from).
    pub run_origin: Option<RunOrigin>,
    /// When the first `Command::Finish` was seen.
    pub finish_seen: Option<Instant>,
    /// Every supervisor decision seen (formation runs), in arrival order.
    pub decisions: Vec<wire::Decision>,
    /// Frames the recorder rejected.
    pub rejected: u64,
    /// Frames accepted.
    pub accepted: u64,
    /// Counts every change that shows the run moving: telemetry, a status with a new phase or
    /// stamp, an event, a command, a liveliness change. Periodic statuses that repeat
    /// themselves do not count, so a stuck run is seen as stuck.
    pub progress: u64,
    /// `run.mcap`, written as the frames arrive (telemetry, statuses, decisions); the events
    /// are added at the end, from the launcher's timeline.
    pub recording: record::Live,
}

impl RecordState {
    /// Nothing recorded yet for a run of `agents` agents.
    pub fn new(run: RunId, agents: usize) -> Self {
        Self {
            roster: Roster {
                agents: vec![true; agents],
                join_tick: vec![0; agents],
                supervisor: false,
            },
            run,
            agents: vec![
                AgentRecord {
                    alive: false,
                    lives: vec![Life::default()],
                    losses: 0,
                    returned_at: None,
                };
                agents
            ],
            supervisor_alive: false,
            supervisor_appearances: 0,
            supervisor_status: None,
            samples: Vec::new(),
            reports: Vec::new(),
            started: None,
            run_origin: None,
            finish_seen: None,
            decisions: Vec::new(),
            rejected: 0,
            accepted: 0,
            progress: 0,
            recording: record::Live::Closed,
        }
    }

    /// Opens a new life for `agent`: call just before starting its process.
    pub fn begin_life(&mut self, agent: AgentId) {
        let reports_at_start = self.reports.len();
        if let Some(record) = self.agent_mut(agent) {
            record.lives.push(Life {
                reports_at_start,
                ..Life::default()
            });
        }
    }

    /// Marks `agent`'s current life as cut off from the run for a while ([`Life::interrupted`]).
    pub fn mark_interrupted(&mut self, agent: AgentId) {
        if let Some(record) = self.agent_mut(agent) {
            record.life_mut().interrupted = true;
        }
    }

    /// What is known of `agent`.
    pub fn agent(&self, agent: AgentId) -> Option<&AgentRecord> {
        self.agents.get(agent.index())
    }

    fn agent_mut(&mut self, agent: AgentId) -> Option<&mut AgentRecord> {
        self.agents.get_mut(agent.index())
    }

    /// Applies one publication received on `key`.
    pub fn apply_sample(&mut self, key: &str, payload: &[u8], now: Instant) {
        let message = match wire::accept(payload, &Expected::for_key(&self.run, key)) {
            Ok(message) => message,
            Err(e) => {
                self.rejected += 1;
                tracing::warn!("recorder rejected a frame on {key}: {e}");
                return;
            }
        };
        let kind = keys::parse(key).map(|k| k.kind);
        let n = self.agents.len();
        let known = |a: AgentId| a.index() < n;
        self.accepted += 1;
        match (kind, message) {
            (
                Some(KeyKind::Telemetry(a)),
                Message::Telemetry {
                    header,
                    xi,
                    vehicle,
                },
            ) if known(a) => {
                let stamp = header.stamp;
                self.progress += 1;
                let sample = Sample {
                    agent: a,
                    tick: stamp,
                    time: header.time,
                    xi: xi.clone(),
                    vehicle: vehicle.clone(),
                };
                let wall = self.wall_since_start(now);
                self.recording.write(|r| r.telemetry(&sample, wall));
                self.samples.push(sample);
                if let Some(record) = self.agent_mut(a) {
                    let life = record.life_mut();
                    life.telemetry_received += 1;
                    life.latest_stamp = life.latest_stamp.max(Some(stamp));
                    life.last_telemetry = Some(LastTelemetry {
                        stamp,
                        xi,
                        vehicle_state: vehicle.map(|v| v.state),
                    });
                }
            }
            (
                Some(KeyKind::Status(a)),
                Message::Status {
                    header,
                    phase,
                    counters,
                    telemetry_sent,
                    decision,
                    timing,
                    ..
                },
            ) if known(a) => {
                let status = StatusRecord {
                    phase,
                    stamp: header.stamp,
                    counters,
                    telemetry_sent,
                    decision,
                };
                self.record_status(&header, status, now);
                if let Some(record) = self.agent_mut(a) {
                    let life = record.life_mut();
                    life.latest_stamp = life.latest_stamp.max(Some(header.stamp));
                    let moved = life
                        .status
                        .is_none_or(|s| (s.phase, s.stamp) != (phase, status.stamp));
                    life.status = Some(status);
                    if timing.is_some() {
                        life.timing = timing;
                    }
                    self.progress += u64::from(moved);
                }
            }
            (
                Some(KeyKind::SupervisorStatus),
                Message::Status {
                    header,
                    phase,
                    counters,
                    telemetry_sent,
                    decision,
                    ..
                },
            ) => {
                let moved = self
                    .supervisor_status
                    .is_none_or(|s| (s.phase, s.stamp) != (phase, header.stamp));
                self.progress += u64::from(moved);
                let status = StatusRecord {
                    phase,
                    stamp: header.stamp,
                    counters,
                    telemetry_sent,
                    decision,
                };
                self.record_status(&header, status, now);
                self.supervisor_status = Some(status);
            }
            (Some(KeyKind::Event(a)), Message::Event { header, event }) if known(a) => {
                self.progress += 1;
                self.reports.push(Report {
                    reporter: a,
                    event,
                    stamp: header.stamp,
                    received: now,
                });
            }
            (Some(KeyKind::State(a)), Message::State { header, xi }) if known(a) => {
                let wall = self.wall_since_start(now);
                self.recording
                    .write(|r| r.state(a, header.stamp, header.time, &xi, wall));
            }
            (Some(KeyKind::Command), Message::Command { command, header }) => {
                self.progress += 1;
                match command {
                    Command::Start { origin, .. } => {
                        self.started.get_or_insert(now);
                        let local = transport::clock::clock_id();
                        self.run_origin.get_or_insert(
                            if origin.clock != 0 && origin.clock == local {
                                origin
                            } else {
                                RunOrigin {
                                    clock: local,
                                    monotonic_ns: transport::clock::monotonic_ns(),
                                }
                            },
                        );
                    }
                    Command::Finish => {
                        tracing::info!("Finish sent by the {}", header.sender);
                        self.finish_seen.get_or_insert(now);
                    }
                    Command::Decision(d) => {
                        let wall = self.wall_since_start(now);
                        self.recording.write(|r| r.decision(&d, header.time, wall));
                        self.decisions.push(d);
                    }
                    Command::Pattern { .. } | Command::Resume { .. } | Command::Fault { .. } => {}
                }
            }
            (kind, message) => {
                tracing::debug!("recorder ignores a {} on {kind:?}", message.kind());
            }
        }
    }

    /// Wall time from the first `Start` to `now`, once `Start` was seen.
    fn wall_since_start(&self, now: Instant) -> Option<std::time::Duration> {
        self.started.map(|s| now.saturating_duration_since(s))
    }

    /// Records a status in `run.mcap`.
    fn record_status(&mut self, header: &wire::Header, status: StatusRecord, now: Instant) {
        let entry = record::StatusEntry {
            sender: header.sender,
            stamp: status.stamp,
            time: header.time,
            phase: status.phase,
            counters: status.counters,
            telemetry_sent: status.telemetry_sent,
        };
        let wall = self.wall_since_start(now);
        self.recording.write(|r| r.status(&entry, wall));
    }

    /// Applies a liveliness change.
    pub fn apply_alive(&mut self, change: &Alive) {
        self.progress += 1;
        match keys::parse(&change.key).map(|k| k.kind) {
            Some(KeyKind::AgentAlive(a)) => {
                if let Some(record) = self.agent_mut(a) {
                    if record.alive && !change.alive {
                        record.life_mut().lost_at = Some(Instant::now());
                        record.losses += 1;
                    }
                    if !record.alive && change.alive && record.losses > 0 {
                        record.returned_at = Some(Instant::now());
                    }
                    record.alive = change.alive;
                }
            }
            Some(KeyKind::SupervisorAlive) => {
                if change.alive && !self.supervisor_alive {
                    self.supervisor_appearances += 1;
                }
                self.supervisor_alive = change.alive;
            }
            _ => tracing::debug!("recorder ignores liveliness of {}", change.key),
        }
    }

    /// The reports received from index `from` on.
    pub fn reports_since(&self, from: usize) -> &[Report] {
        self.reports.get(from..).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u32) -> wire::AgentId {
        wire::AgentId::new(n).expect("agent ids start at 1")
    }
    use wire::{Header, Measures, Sender, VehicleSample};

    fn run() -> RunId {
        RunId::new("rec").expect("run id")
    }

    fn telemetry(agent: u32, stamp: u64, xi: Vec<f64>) -> Vec<u8> {
        wire::encode(&Message::Telemetry {
            header: Header::new("rec", Sender::Agent(agent), stamp, stamp as f64 * 0.01),
            xi,
            vehicle: None,
        })
    }

    fn status(agent: u32, stamp: u64, phase: Phase, sent: u64, telemetry_sent: u64) -> Vec<u8> {
        wire::encode(&Message::Status {
            header: Header::new("rec", Sender::Agent(agent), stamp, 0.0),
            phase,
            pattern: None,
            measures: Measures::default(),
            counters: Counters {
                sent,
                bytes_sent: sent * 10,
                ..Counters::default()
            },
            telemetry_sent,
            decision: None,
            timing: None,
        })
    }

    #[test]
    fn telemetry_becomes_samples_of_the_current_life() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 2);
        let now = Instant::now();
        state.apply_sample(
            &keys::telemetry(&run, id(2)),
            &telemetry(2, 7, vec![0.5]),
            now,
        );
        assert_eq!(state.samples.len(), 1);
        let sample = &state.samples[0];
        assert_eq!(
            (sample.agent, sample.tick, sample.xi.clone()),
            (id(2), 7, vec![0.5])
        );
        let life = state.agent(id(2)).expect("agent 2").life();
        assert_eq!(life.telemetry_received, 1);
        assert_eq!(life.latest_stamp, Some(7));
        assert_eq!(
            life.last_telemetry.as_ref().map(|t| t.xi.clone()),
            Some(vec![0.5])
        );
        assert_eq!(
            state
                .agent(id(1))
                .expect("agent 1")
                .life()
                .telemetry_received,
            0
        );
    }

    #[test]
    fn vehicle_state_is_kept_for_a_restart() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 1);
        let frame = wire::encode(&Message::Telemetry {
            header: Header::new("rec", Sender::Agent(1), 3, 0.03),
            xi: vec![1.0],
            vehicle: Some(VehicleSample {
                state: vec![4.0, 5.0],
                desired: vec![0.0, 0.0],
                controls: vec![],
                tracking_error: 0.0,
                goal_error: 0.0,
                sync_error: 0.0,
            }),
        });
        state.apply_sample(&keys::telemetry(&run, id(1)), &frame, Instant::now());
        let last = state
            .agent(id(1))
            .expect("agent")
            .life()
            .last_telemetry
            .clone();
        assert_eq!(last.and_then(|t| t.vehicle_state), Some(vec![4.0, 5.0]));
    }

    #[test]
    fn lives_keep_their_own_status_and_completeness() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 1);
        let now = Instant::now();
        let key = keys::status(&run, id(1));
        state.apply_sample(
            &keys::telemetry(&run, id(1)),
            &telemetry(1, 0, vec![0.0]),
            now,
        );
        state.apply_sample(&key, &status(1, 5, Phase::Holding, 6, 1), now);
        let first = state.agent(id(1)).expect("agent").life().clone();
        assert!(first.holds_at(5) && !first.holds_at(4));
        assert!(first.telemetry_complete());
        state.begin_life(id(1));
        state.apply_sample(&key, &status(1, 9, Phase::Finished, 2, 1), now);
        let record = state.agent(id(1)).expect("agent");
        assert_eq!(record.lives.len(), 2);
        assert!(record.life().finished());
        // The new life announced one telemetry message it has not delivered yet.
        assert!(!record.life().telemetry_complete());
        assert_eq!(record.lives[0].status.map(|s| s.counters.sent), Some(6));
    }

    #[test]
    fn a_life_has_delivered_once_it_finished_and_its_telemetry_arrived() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 1);
        let now = Instant::now();
        let status_key = keys::status(&run, id(1));
        let telemetry_key = keys::telemetry(&run, id(1));
        state.apply_sample(&status_key, &status(1, 4, Phase::Running, 3, 1), now);
        state.apply_sample(&telemetry_key, &telemetry(1, 0, vec![0.0]), now);
        assert!(
            !state.agent(id(1)).expect("agent").life().delivered(),
            "running"
        );
        state.apply_sample(&status_key, &status(1, 10, Phase::Finished, 5, 2), now);
        assert!(
            !state.agent(id(1)).expect("agent").life().delivered(),
            "finished, one telemetry record still on its way"
        );
        state.apply_sample(&telemetry_key, &telemetry(1, 10, vec![0.0]), now);
        assert!(state.agent(id(1)).expect("agent").life().delivered());
    }

    #[test]
    fn frames_that_fail_validation_are_counted_not_applied() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 2);
        let now = Instant::now();
        // Agent 1 claiming to be agent 2.
        state.apply_sample(
            &keys::telemetry(&run, id(2)),
            &telemetry(1, 0, vec![0.0]),
            now,
        );
        // Garbage.
        state.apply_sample(&keys::status(&run, id(1)), b"nonsense", now);
        // Non-finite ξ.
        state.apply_sample(
            &keys::telemetry(&run, id(1)),
            &telemetry(1, 0, vec![f64::NAN]),
            now,
        );
        assert_eq!(state.rejected, 3);
        assert!(state.samples.is_empty());
        assert!(state.agent(id(1)).expect("agent").life().status.is_none());
    }

    #[test]
    fn events_commands_and_liveliness_are_tracked() {
        let run = run();
        let mut state = RecordState::new(run.clone(), 3);
        let now = Instant::now();
        let event = wire::encode(&Message::Event {
            header: Header::new("rec", Sender::Agent(2), 5, 0.05),
            event: AgentEvent::NeighbourLost { agent: 3 },
        });
        state.apply_sample(&keys::event(&run, id(2)), &event, now);
        assert_eq!(state.reports_since(0).len(), 1);
        assert_eq!(state.reports_since(0)[0].reporter, id(2));
        assert!(state.reports_since(1).is_empty());
        assert!(state.reports_since(7).is_empty());

        let start = wire::encode(&Message::Command {
            header: Header::new("rec", Sender::Supervisor, 0, 0.0),
            command: Command::Start {
                start_stamp: 0,
                origin: RunOrigin {
                    clock: 0,
                    monotonic_ns: 0,
                },
            },
        });
        state.apply_sample(&keys::command(&run), &start, now);
        assert_eq!(state.started, Some(now));

        state.apply_alive(&Alive {
            key: keys::agent_alive(&run, id(3)),
            alive: true,
        });
        assert!(state.agent(id(3)).expect("agent").alive);
        state.apply_alive(&Alive {
            key: keys::supervisor_alive(&run),
            alive: true,
        });
        state.apply_alive(&Alive {
            key: keys::supervisor_alive(&run),
            alive: false,
        });
        state.apply_alive(&Alive {
            key: keys::supervisor_alive(&run),
            alive: true,
        });
        assert!(state.supervisor_alive);
        assert_eq!(state.supervisor_appearances, 2);

        // A vanished token dates the loss of the current life; a new life starts after the
        // reports so far, and without a loss.
        assert_eq!(state.agent(id(3)).expect("agent").life().lost_at, None);
        state.apply_alive(&Alive {
            key: keys::agent_alive(&run, id(3)),
            alive: false,
        });
        let lost = state.agent(id(3)).expect("agent").life().lost_at;
        assert!(lost.is_some_and(|t| t >= now));
        state.begin_life(id(3));
        let life = state.agent(id(3)).expect("agent").life();
        assert_eq!((life.reports_at_start, life.lost_at), (1, None));
    }
}

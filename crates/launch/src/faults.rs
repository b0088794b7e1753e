//! The fault schedule (`[[fault]]`), applied as docs/PROTOCOL.md §9.1/§9.4 prescribe.
//!
//! **Stepped mode.** Every agent holds at a fault tick k = round(at/dt) after publishing its
//! state and telemetry of tick k. The launcher waits until every live agent holds at k, applies
//! the faults of k in the scenario's order, waits until their effect has been seen, and then
//! publishes `Command::Resume { stamp: k }`:
//!
//! | fault | the launcher does | and waits until |
//! |---|---|---|
//! | kill x | SIGKILL x | x's token is gone and every live agent that watches x (`rules::Graphs::watchers_of`) reported `NeighbourLost { x }` (the time to the last report is `detected_after_s`) |
//! | restart x | writes x's resume file, starts `flotilla agent --resume FILE` | x holds at k and every other live agent reported `NeighbourJoined { x }` |
//! | kill-supervisor | SIGKILL the supervisor | its token is gone |
//! | restart-supervisor | starts `flotilla supervisor --recover` | its token is back |
//! | freeze x for d | SIGSTOP x; d/time_scale wall seconds later, on a timer of its own, SIGCONT x (the thaw, the next fault of the same hold) | the thaw |
//! | partition x for d | sets x's veth down (`--netns`); d/time_scale later up (the heal) | the heal |
//!
//! So a fault takes effect at exactly tick k for everyone, as in the reference simulator.
//!
//! **Wall mode.** Faults happen at wall time at/time_scale after the `Start` command, with the
//! same actions and waits, and nobody holds. A kill waits for the victim's telemetry of its
//! fault tick first, and a restarted agent is told the run's origin on this host's clock, so
//! that it rejoins at the tick the run stands at with the state it had at the kill
//! (docs/PROTOCOL.md §9.6). The end of a freeze or a partition comes on time whatever the
//! launcher waits for meanwhile (§9.13).

use std::path::PathBuf;
use std::time::Duration;

use rules::{Resume, Schedule, TimedFault};
use rundata::EventKind;
use scenario::FaultKind;
use tokio::time::Instant;
use wire::{AgentEvent, AgentId, Command, SelfFault};

use crate::children::Role;
use crate::detection::PendingDetection;
use crate::error::LaunchError;
use crate::orchestrate::Orchestrator;

/// The end of a freeze or a partition under way.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StretchEnd {
    /// When it is due.
    pub due: Instant,
    /// The thaw or the heal.
    pub kind: FaultKind,
    /// The tick its event carries (the schedule's).
    pub tick: u64,
}

/// Whether the agents hold while a fault is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Hold {
    /// Stepped mode: everyone holds at the tick.
    Stepped,
    /// Wall mode: nobody holds.
    Wall,
}

impl Orchestrator<'_> {
    /// Stepped mode: hold, apply, resume, for every fault tick.
    pub(crate) async fn run_stepped_faults(&mut self) -> Result<(), LaunchError> {
        let schedule = Schedule::of(self.scenario);
        for (tick, _) in schedule.fault_groups() {
            self.wait_for(&format!("every live agent to hold at tick {tick}"), |s| {
                let missing: Vec<String> = s
                    .roster
                    .live_ids()
                    .into_iter()
                    .filter_map(|id| {
                        let life = s.agent(id)?.life();
                        (!life.holds_at(tick)).then(|| match life.status {
                            Some(st) => format!("agent {id} ({:?} at tick {})", st.phase, st.stamp),
                            None => format!("agent {id} (no status yet)"),
                        })
                    })
                    .collect();
                if missing.is_empty() {
                    Ok(())
                } else {
                    Err(missing.join(", "))
                }
            })
            .await?;
            for fault in schedule.faults_at(tick) {
                self.apply_fault(&schedule, fault, Hold::Stepped).await?;
            }
            self.publish(Command::Resume { stamp: tick }, tick)?;
            tracing::info!("resumed the agents after the faults of tick {tick}");
        }
        Ok(())
    }

    /// Wall mode: each fault at its wall time after `Start`.
    pub(crate) async fn run_wall_faults(&mut self) -> Result<(), LaunchError> {
        let schedule = Schedule::of(self.scenario);
        if schedule.faults().is_empty() {
            return Ok(());
        }
        let started = self
            .wait_for("the supervisor to send Start", |s| {
                s.started.ok_or_else(|| "no Start command yet".to_owned())
            })
            .await?;
        let started = Instant::from_std(started);
        let time_scale = self.scenario.run.time_scale();
        for fault in schedule.faults() {
            let at = fault.at_secs;
            let due = started + Duration::from_secs_f64(at / time_scale);
            self.sleep_until(due, &format!("the fault at {at} s"))
                .await?;
            self.apply_fault(&schedule, fault, Hold::Wall).await?;
        }
        Ok(())
    }

    async fn apply_fault(
        &mut self,
        schedule: &Schedule,
        fault: &TimedFault,
        hold: Hold,
    ) -> Result<(), LaunchError> {
        let (tick, kind) = (fault.tick, fault.kind);
        match kind {
            FaultKind::Freeze(_) | FaultKind::Partition(_) => {
                self.begin_stretch(schedule, fault).await
            }
            FaultKind::Thaw(_) | FaultKind::Heal(_) => self.wait_for_stretch_end(kind, tick).await,
            FaultKind::Kill(a) => self.kill_agent(tick, a, hold).await,
            FaultKind::Restart(a) => self.restart_agent(tick, a, hold).await,
            FaultKind::KillSupervisor => {
                self.children.kill(Role::Supervisor);
                self.recorder.lock().roster.supervisor = false;
                self.timeline.fault(tick, EventKind::KillSupervisor);
                self.wait_for("the supervisor's token to vanish", |s| {
                    if s.supervisor_alive {
                        Err("still alive".to_owned())
                    } else {
                        Ok(())
                    }
                })
                .await
            }
            FaultKind::RestartSupervisor => {
                let before = self.recorder.lock().supervisor_appearances;
                self.spawn_supervisor(true)?;
                self.timeline.fault(tick, EventKind::RestartSupervisor);
                self.wait_for("the restarted supervisor's token", |s| {
                    if s.supervisor_alive && s.supervisor_appearances > before {
                        Ok(())
                    } else {
                        Err("not seen yet".to_owned())
                    }
                })
                .await
            }
        }
    }

    /// SIGKILL agent `id`, then wait for its detection by every survivor. On the wall clock the
    /// kill waits for the victim's telemetry of the fault tick (the telemetry rule records it),
    /// so that its restart resumes from its state at the kill.
    async fn kill_agent(&mut self, tick: u64, id: AgentId, hold: Hold) -> Result<(), LaunchError> {
        if hold == Hold::Wall {
            self.wait_for(&format!("agent {id}'s telemetry of tick {tick}"), |s| {
                let Some(agent) = s.agent(id) else {
                    return Ok(());
                };
                let recorded = agent
                    .life()
                    .last_telemetry
                    .as_ref()
                    .is_some_and(|t| t.stamp >= tick);
                if recorded || !agent.alive {
                    Ok(())
                } else {
                    Err(format!(
                        "its latest telemetry is of tick {:?}",
                        agent.life().last_telemetry.as_ref().map(|t| t.stamp)
                    ))
                }
            })
            .await?;
        }
        let mark = {
            let mut state = self.recorder.lock();
            if !state.roster.is_live(id) {
                return Ok(());
            }
            state.roster.set_live(id, false);
            state.reports.len()
        };
        let pending = PendingDetection {
            agent: id,
            tick,
            killed: std::time::Instant::now(),
            mark,
            watchers: rules::Graphs::of(self.scenario).watchers_of(id),
        };
        self.kill_process(id, SelfFault::Kill)?;
        self.timeline.fault(tick, EventKind::Kill { agent: id });
        let detected = self
            .wait_for(
                &format!("every surviving watcher to detect the loss of agent {id}"),
                |s| {
                    if s.agent(id).is_some_and(|a| a.alive) {
                        return Err(format!("agent {id}'s liveliness token is still there"));
                    }
                    pending.settled(s)
                },
            )
            .await?;
        self.record_detection(tick, id, pending.killed, &detected);
        Ok(())
    }

    /// Kills (SIGKILL) or freezes agent `id`'s process. An agent placed by Slurm or started
    /// elsewhere (`--external`) runs where the launcher cannot signal it: it is told to do it to
    /// itself ([`Command::Fault`], authenticated as every launcher command is), and the Slurm
    /// step its life runs in is expected to end badly.
    fn kill_process(&mut self, id: AgentId, fault: SelfFault) -> Result<(), LaunchError> {
        if !self.is_remote(id) {
            self.children.kill(Role::Agent(id));
            return Ok(());
        }
        if fault == SelfFault::Kill && self.slurm.is_some() {
            let step = match self.children.is_running(Role::Agent(id)) {
                true => Role::Agent(id),
                false => Role::Agents,
            };
            self.children.expect_end(step);
        }
        let tick = self
            .recorder
            .lock()
            .agent(id)
            .and_then(|a| a.life().latest_stamp);
        self.publish(
            Command::Fault {
                agent: id.get(),
                fault,
            },
            tick.unwrap_or(0),
        )
    }

    /// Start agent `id` again from its last recorded telemetry; wait for it to rejoin.
    async fn restart_agent(
        &mut self,
        tick: u64,
        id: AgentId,
        hold: Hold,
    ) -> Result<(), LaunchError> {
        if self.recorder.lock().roster.is_live(id) {
            return Ok(());
        }
        let file = self.write_resume_file(tick, id)?;
        let mark = {
            let mut state = self.recorder.lock();
            state.begin_life(id);
            state.roster.set_live(id, true);
            state.roster.set_join_tick(id, tick);
            state.reports.len()
        };
        self.spawn_agent(id, Some(&file))?;
        self.timeline.fault(tick, EventKind::Restart { agent: id });
        self.wait_for(&format!("agent {id} to rejoin at tick {tick}"), |s| {
            let mut missing = Vec::new();
            let back = match hold {
                Hold::Stepped => s.agent(id).is_some_and(|a| a.life().holds_at(tick)),
                Hold::Wall => s.agent(id).is_some_and(|a| a.alive),
            };
            if !back {
                missing.push(match hold {
                    Hold::Stepped => format!("agent {id} does not hold at tick {tick} yet"),
                    Hold::Wall => format!("agent {id}'s token is not there yet"),
                });
            }
            let silent: Vec<String> = s
                .roster
                .live_ids()
                .iter()
                .filter(|&&j| j != id)
                .filter(|&&j| {
                    !s.reports_since(mark).iter().any(|r| {
                        r.reporter == j
                            && r.event == AgentEvent::NeighbourJoined { agent: id.get() }
                    })
                })
                .map(|a| a.to_string())
                .collect();
            if !silent.is_empty() {
                missing.push(format!(
                    "no NeighbourJoined {{ agent: {id} }} yet from agents {}",
                    silent.join(", ")
                ));
            }
            if missing.is_empty() {
                Ok(())
            } else {
                Err(missing.join("; "))
            }
        })
        .await
    }

    /// Freezes an agent (SIGSTOP) or cuts its link (`--netns`), and sets the time of its end:
    /// the stretch's simulated length over the time scale, in wall seconds from now. In stepped
    /// mode the end is the next fault of the same hold, which waits for it (docs/PROTOCOL.md
    /// §9.13); in wall mode [`Orchestrator::end_due_stretches`] applies it on time whatever the
    /// launcher is waiting for meanwhile.
    async fn begin_stretch(
        &mut self,
        schedule: &Schedule,
        fault: &TimedFault,
    ) -> Result<(), LaunchError> {
        let (tick, kind) = (fault.tick, fault.kind);
        let Some(agent) = kind.agent() else {
            return Ok(());
        };
        let end_kind = match kind {
            FaultKind::Freeze(a) => FaultKind::Thaw(a),
            _ => FaultKind::Heal(agent),
        };
        let Some(end) = schedule
            .faults()
            .iter()
            .find(|f| f.kind == end_kind && f.at_secs >= fault.at_secs)
        else {
            return Ok(());
        };
        if !self.recorder.lock().roster.is_live(agent) {
            tracing::warn!(
                "the {} of agent {agent} at tick {tick} is skipped: the agent is not in the run",
                kind.name()
            );
            return Ok(());
        }
        let wall = Duration::from_secs_f64(
            ((end.at_secs - fault.at_secs) / self.scenario.run.time_scale()).max(0.0),
        );
        match kind {
            FaultKind::Freeze(a) if self.is_remote(a) => {
                let wall_ms = u64::try_from(wall.as_millis()).unwrap_or(u64::MAX);
                self.kill_process(a, SelfFault::Freeze { wall_ms })?;
                self.timeline.fault(tick, EventKind::Freeze { agent: a });
            }
            FaultKind::Freeze(a) => {
                if !self.children.freeze(Role::Agent(a), wall) {
                    tracing::warn!(
                        "agent {a} could not be frozen at tick {tick}: its process is gone"
                    );
                    return Ok(());
                }
                self.timeline.fault(tick, EventKind::Freeze { agent: a });
            }
            _ => {
                self.set_link(agent, false)?;
                self.timeline.fault(tick, EventKind::Partition { agent });
            }
        }
        tracing::info!(
            "{} of agent {agent} at tick {tick}, for {:.3} wall seconds",
            kind.name(),
            wall.as_secs_f64()
        );
        self.stretch_ends.push(StretchEnd {
            due: Instant::now() + wall,
            kind: end_kind,
            tick: end.tick,
        });
        Ok(())
    }

    /// Waits until the stretch that `kind` (a thaw or a heal) ends has been ended.
    async fn wait_for_stretch_end(
        &mut self,
        kind: FaultKind,
        tick: u64,
    ) -> Result<(), LaunchError> {
        loop {
            self.end_due_stretches()?;
            let Some(due) = self
                .stretch_ends
                .iter()
                .find(|e| e.kind == kind)
                .map(|e| e.due)
            else {
                return Ok(());
            };
            self.sleep_until(due, &format!("the {} of tick {tick}", kind.name()))
                .await?;
        }
    }

    /// Ends every stretch whose time has come: SIGCONT a frozen agent, bring a cut link up.
    pub(crate) fn end_due_stretches(&mut self) -> Result<(), LaunchError> {
        let now = Instant::now();
        let (due, later): (Vec<StretchEnd>, Vec<StretchEnd>) =
            self.stretch_ends.drain(..).partition(|e| e.due <= now);
        self.stretch_ends = later;
        for end in due {
            match end.kind {
                // The SIGCONT itself is on a timer of its own (`Children::freeze`).
                FaultKind::Thaw(a) => self.timeline.fault(end.tick, EventKind::Thaw { agent: a }),
                FaultKind::Heal(a) => {
                    self.set_link(a, true)?;
                    self.timeline.fault(end.tick, EventKind::Heal { agent: a });
                }
                _ => {}
            }
            tracing::info!(
                "{} of agent {:?} (tick {})",
                end.kind.name(),
                end.kind.agent().map(|a| a.get()),
                end.tick
            );
        }
        Ok(())
    }

    /// The earliest time a stretch ends, if one is under way.
    pub(crate) fn next_stretch_end(&self) -> Option<Instant> {
        self.stretch_ends.iter().map(|e| e.due).min()
    }

    /// Cuts or heals agent `agent`'s link (`--netns`).
    fn set_link(&self, agent: AgentId, up: bool) -> Result<(), LaunchError> {
        match self.netns {
            Some(networks) => networks.set_link(agent, up),
            None => Err(LaunchError::PartitionWithoutNetns),
        }
    }

    /// Writes `<logs>/agent-<id>-resume-<tick>.json` from the agent's last recorded telemetry;
    /// returns the path the restarted agent reads it by.
    fn write_resume_file(&self, tick: u64, id: AgentId) -> Result<PathBuf, LaunchError> {
        let wall = self.scenario.run.mode == scenario::Mode::Wall;
        let (last, roster, decision, run_origin) = {
            let state = self.recorder.lock();
            let last = state
                .agent(id)
                .and_then(|a| a.lives.iter().rev().find_map(|l| l.last_telemetry.clone()));
            let decision = state
                .roster
                .live_ids()
                .into_iter()
                .filter(|&j| j != id)
                .filter_map(|j| state.agent(j)?.lives.last()?.status?.decision)
                .max_by_key(|d| d.check_stamp);
            let run_origin = state.run_origin.filter(|_| wall);
            (last, state.roster.clone(), decision, run_origin)
        };
        let resume = match last {
            Some(last) => Resume {
                tick,
                xi: last.xi,
                vehicle_state: last.vehicle_state,
                dead: roster.dead_ids().into_iter().filter(|&j| j != id).collect(),
                join_stamps: roster
                    .live_ids()
                    .into_iter()
                    .filter_map(|j| {
                        let join = roster.join_tick(j);
                        (join > 0).then_some((j, join))
                    })
                    .collect(),
                decision,
                run_origin,
            },
            None => return Err(LaunchError::NothingToResume { agent: id }),
        };
        let name = format!("agent-{id}-resume-{tick}.json");
        let text = serde_json::to_string_pretty(&resume).map_err(|e| LaunchError::Serialise {
            what: "a resume file",
            reason: e.to_string(),
        })?;
        let logs = self.children.logs();
        logs.write_new(&name, (text + "\n").as_bytes(), record::Access::Shared)?;
        // A restarted agent of this host reads it through the launcher's handle on the folder;
        // one placed by Slurm, on another node, by its path.
        Ok(match self.slurm {
            Some(_) => {
                std::path::absolute(logs.path().join(&name)).map_err(|source| LaunchError::Io {
                    action: "resolve the path of",
                    path: logs.path().join(&name),
                    source,
                })?
            }
            None => logs.held_path().join(&name),
        })
    }
}

//! The fault schedule (`[[fault]]`), applied as docs/PROTOCOL.md §9.1/§9.4 prescribe.
//!
//! **Stepped mode.** Every agent holds at a fault tick k = round(at/dt) after publishing its
//! state and telemetry of tick k. The launcher waits until every live agent holds at k, applies
//! the faults of k in the scenario's order, waits until their effect has been seen, and then
//! publishes `Command::Resume { stamp: k }`:
//!
//! | fault | the launcher does | and waits until |
//! |---|---|---|
//! | kill x | SIGKILL x | x's token is gone and every live agent reported `NeighbourLost { x }` (the time to the last report is `detected_after_s`) |
//! | restart x | writes x's resume file, starts `flotilla agent --resume FILE` | x holds at k and every other live agent reported `NeighbourJoined { x }` |
//! | kill-supervisor | SIGKILL the supervisor | its token is gone |
//! | restart-supervisor | starts `flotilla supervisor --recover` | its token is back |
//!
//! So a fault takes effect at exactly tick k for everyone, as in the reference simulator.
//!
//! **Wall mode.** Faults happen at wall time at/time_scale after the `Start` command, with the
//! same actions and waits, and nobody holds.

use std::path::PathBuf;
use std::time::Duration;

use reference::{EventKind, TimedFault, fault_ticks};
use scenario::FaultKind;
use serde::{Deserialize, Serialize};
use tokio::time::Instant;
use wire::{AgentEvent, Command};

use crate::children::Role;
use crate::error::LaunchError;
use crate::orchestrate::{Orchestrator, PendingDetection};

/// The `--resume FILE` of a restarted agent (JSON; the agent's `Resume` type reads it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResumeFile {
    /// The tick at which the agent rejoins (its restart fault's tick).
    pub tick: u64,
    /// Its ξ as last recorded before the kill.
    pub xi: Vec<f64>,
    /// Its vehicle's physical state as last recorded, for vehicle agents.
    pub vehicle_state: Option<Vec<f64>>,
    /// Agents (1-based) dead at the rejoin tick.
    pub dead: Vec<u32>,
    /// Live agents (1-based) that rejoined earlier, with their rejoin ticks.
    pub join_stamps: Vec<(u32, u64)>,
    /// Formation runs: the latest supervisor decision the live agents hold.
    pub decision: Option<wire::Decision>,
}

/// Groups the schedule by tick, keeping the scenario's order within a tick.
pub fn faults_by_tick(faults: &[TimedFault]) -> Vec<(u64, Vec<FaultKind>)> {
    let mut groups: Vec<(u64, Vec<FaultKind>)> = Vec::new();
    for fault in faults {
        match groups.last_mut() {
            Some((tick, kinds)) if *tick == fault.tick => kinds.push(fault.kind),
            _ => groups.push((fault.tick, vec![fault.kind])),
        }
    }
    groups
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
        for (tick, kinds) in faults_by_tick(&fault_ticks(self.scenario)) {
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
            for kind in kinds {
                self.apply_fault(tick, kind, Hold::Stepped).await?;
            }
            self.publish(Command::Resume { stamp: tick }, tick)?;
            tracing::info!("resumed the agents after the faults of tick {tick}");
        }
        Ok(())
    }

    /// Wall mode: each fault at its wall time after `Start`.
    pub(crate) async fn run_wall_faults(&mut self) -> Result<(), LaunchError> {
        let faults = fault_ticks(self.scenario);
        if faults.is_empty() {
            return Ok(());
        }
        let started = self
            .wait_for("the supervisor to send Start", |s| {
                s.started.ok_or_else(|| "no Start command yet".to_owned())
            })
            .await?;
        let started = Instant::from_std(started);
        let time_scale = self.scenario.run.time_scale;
        for (fault, at) in faults.iter().zip(self.scenario.faults.iter().map(|f| f.at)) {
            let due = started + Duration::from_secs_f64(at / time_scale);
            self.sleep_until(due, &format!("the fault at {at} s"))
                .await?;
            self.apply_fault(fault.tick, fault.kind, Hold::Wall).await?;
        }
        Ok(())
    }

    async fn apply_fault(
        &mut self,
        tick: u64,
        kind: FaultKind,
        hold: Hold,
    ) -> Result<(), LaunchError> {
        match kind {
            FaultKind::Kill(a) => self.kill_agent(tick, a as u32 + 1).await,
            FaultKind::Restart(a) => self.restart_agent(tick, a as u32 + 1, hold).await,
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

    /// SIGKILL agent `id`, then wait for its detection by every survivor.
    async fn kill_agent(&mut self, tick: u64, id: u32) -> Result<(), LaunchError> {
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
        };
        self.children.kill(Role::Agent(id));
        self.timeline
            .fault(tick, EventKind::Kill { agent: id as usize });
        let last_report = self
            .wait_for(
                &format!("every survivor to detect the loss of agent {id}"),
                |s| {
                    if s.agent(id).is_some_and(|a| a.alive) {
                        return Err(format!("agent {id}'s liveliness token is still there"));
                    }
                    pending.settled(s)
                },
            )
            .await?;
        self.record_detection(tick, id, pending.killed, last_report);
        Ok(())
    }

    /// Start agent `id` again from its last recorded telemetry; wait for it to rejoin.
    async fn restart_agent(&mut self, tick: u64, id: u32, hold: Hold) -> Result<(), LaunchError> {
        if self.recorder.lock().roster.is_live(id) {
            return Ok(());
        }
        let file = self.write_resume_file(tick, id)?;
        let mark = {
            let mut state = self.recorder.lock();
            state.begin_life(id);
            state.roster.set_live(id, true);
            state.roster.join_tick[id as usize - 1] = tick;
            state.reports.len()
        };
        self.spawn_agent(id, Some(&file))?;
        self.timeline
            .fault(tick, EventKind::Restart { agent: id as usize });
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
                        r.reporter == j && r.event == AgentEvent::NeighbourJoined { agent: id }
                    })
                })
                .map(u32::to_string)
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

    /// Writes `<logs>/agent-<id>-resume-<tick>.json` from the agent's last recorded telemetry.
    fn write_resume_file(&self, tick: u64, id: u32) -> Result<PathBuf, LaunchError> {
        let (last, roster, decision) = {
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
            (last, state.roster.clone(), decision)
        };
        let resume = match last {
            Some(last) => ResumeFile {
                tick,
                xi: last.xi,
                vehicle_state: last.vehicle_state,
                dead: roster.dead_ids().into_iter().filter(|&j| j != id).collect(),
                join_stamps: roster
                    .live_ids()
                    .into_iter()
                    .filter_map(|j| {
                        let join = roster.join_tick[j as usize - 1];
                        (join > 0).then_some((j, join))
                    })
                    .collect(),
                decision,
            },
            None => return Err(LaunchError::NothingToResume { agent: id }),
        };
        let path = self
            .children
            .log_dir()
            .join(format!("agent-{id}-resume-{tick}.json"));
        let text = serde_json::to_string_pretty(&resume).unwrap_or_default();
        std::fs::write(&path, text + "\n").map_err(|source| LaunchError::Io {
            action: "write",
            path: path.clone(),
            source,
        })?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faults_of_one_tick_form_one_group_in_order() {
        let faults = [
            TimedFault {
                tick: 5,
                kind: FaultKind::Kill(2),
            },
            TimedFault {
                tick: 5,
                kind: FaultKind::KillSupervisor,
            },
            TimedFault {
                tick: 9,
                kind: FaultKind::Restart(2),
            },
        ];
        assert_eq!(
            faults_by_tick(&faults),
            vec![
                (5, vec![FaultKind::Kill(2), FaultKind::KillSupervisor]),
                (9, vec![FaultKind::Restart(2)]),
            ]
        );
        assert!(faults_by_tick(&[]).is_empty());
    }

    #[test]
    fn the_resume_file_is_the_json_the_agent_reads() {
        let resume = ResumeFile {
            tick: 800,
            xi: vec![0.25, -1.5],
            vehicle_state: None,
            dead: vec![6],
            join_stamps: vec![(2, 300)],
            decision: None,
        };
        let json: serde_json::Value = serde_json::to_value(&resume).expect("serialises");
        assert_eq!(
            json,
            serde_json::json!({
                "tick": 800, "xi": [0.25, -1.5], "vehicle_state": null,
                "dead": [6], "join_stamps": [[2, 300]], "decision": null
            })
        );
        let back: ResumeFile = serde_json::from_value(json).expect("reads back");
        assert_eq!(back, resume);
    }
}

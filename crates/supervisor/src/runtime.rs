//! The supervisor's loop over a transport.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::Duration;

use rules::Schedule;
use transport::{PublishOptions, Publisher, Transport};
use wire::keys::{self, RunId};
use wire::{
    AgentId, Command, Counters, Decision, Expected, Header, Measures, Message, Phase, RunOrigin,
    Sender,
};

use crate::book::CheckBook;
use crate::config::{SupervisorConfig, SupervisorError, SupervisorReport};
use crate::inbound::{self, Inbound};

/// How long a recovering supervisor waits for the agents' answers.
const RECOVERY_QUERY_TIMEOUT: Duration = Duration::from_secs(3);
/// How long the supervisor waits without any news before it gives up.
const IDLE_LIMIT: Duration = Duration::from_secs(600);

/// Runs the supervisor until the run is finished.
pub async fn run(
    config: SupervisorConfig,
    transport: Arc<dyn Transport>,
) -> Result<SupervisorReport, SupervisorError> {
    let scenario = Arc::clone(&config.scenario);
    let run = config.run_id.clone();
    let n = scenario.topology.agents();
    let schedule = Schedule::of(&scenario);
    let ticks = schedule.ticks();
    let mut inbox = inbound::listen(&transport, &run)?;
    let command = transport.declare_publisher(&keys::command(&run), PublishOptions::EXPRESS)?;
    let status =
        transport.declare_publisher(&keys::supervisor_status(&run), PublishOptions::EXPRESS)?;
    let mut alive = vec![false; n];
    let mut phase: BTreeMap<AgentId, Phase> = BTreeMap::new();
    let mut resumed: BTreeSet<u64> = BTreeSet::new();
    let mut started = false;
    let sequencer = scenario.law.spec().sequencer();
    let mode = scenario.run.mode;
    let mut book = match sequencer {
        Some(s) if !config.recover => Some(CheckBook::new(s, ticks, mode)?),
        _ => None,
    };
    if config.recover {
        let recovered = recover(&transport, &run).await?;
        for (agent, p) in &recovered.phases {
            phase.insert(*agent, *p);
        }
        started = recovered.phases.iter().any(|(_, p)| *p != Phase::Ready);
        if let Some(s) = sequencer {
            book = Some(CheckBook::recover(
                s,
                ticks,
                recovered.decision,
                recovered.tick,
                mode,
            )?);
        }
        tracing::info!(started, tick = recovered.tick, decision = ?recovered.decision, "recovered the run's position from the agents");
    }
    // The token last: once others see it, a recovering supervisor has read where the run stands
    // (the launcher resumes the agents only then).
    let _token = transport.declare_token(&keys::supervisor_alive(&run))?;
    let mut started_run = false;
    let mut decisions = 0;
    loop {
        if !started && alive.iter().all(|a| *a) {
            let origin = RunOrigin {
                clock: transport::clock::clock_id(),
                monotonic_ns: transport::clock::monotonic_ns(),
            };
            let start = Command::Start {
                start_stamp: 0,
                origin,
            };
            send(&command, &run, 0, 0.0, start)?;
            tracing::info!("all {n} agents alive: start");
            started = true;
            started_run = true;
        }
        if let Some(book) = book.as_mut().filter(|_| started && alive.contains(&true)) {
            while let Some(c) = book.ready(&schedule, &alive, &resumed) {
                let decision = book.decide(c, &alive);
                let time = schedule.time(c);
                send(&command, &run, c, time, Command::Decision(decision))?;
                publish_status(&status, &run, c, time, decision)?;
                decisions += 1;
            }
        }
        let live: Vec<AgentId> = AgentId::all(n).filter(|a| alive[a.index()]).collect();
        let all_finished = started
            && !live.is_empty()
            && live.iter().all(|i| phase.get(i) == Some(&Phase::Finished));
        if all_finished {
            let t = scenario.run.duration();
            send(&command, &run, ticks, t, Command::Finish)?;
            tracing::info!(alive = live.len(), "every live agent finished: finish");
            transport.close()?;
            let patterns_completed = book.as_ref().map_or(0, CheckBook::completed);
            return Ok(SupervisorReport {
                started_run,
                agents_alive: live.len(),
                decisions,
                patterns_completed,
            });
        }
        match tokio::time::timeout(IDLE_LIMIT, inbox.receiver.recv()).await {
            Err(_) => return Err(SupervisorError::Idle(IDLE_LIMIT.as_secs())),
            Ok(None) => return Err(SupervisorError::Closed),
            Ok(Some(Inbound::Alive { agent, alive: up })) if agent.index() < n => {
                alive[agent.index()] = up;
                if !up {
                    phase.remove(&agent);
                }
            }
            Ok(Some(Inbound::Status {
                agent,
                stamp,
                phase: p,
                measures,
            })) if agent.index() < n => {
                phase.insert(agent, p);
                if let Some(book) = book.as_mut() {
                    book.seen(agent, stamp);
                }
                // Only statuses of a running agent carry the measures of their tick.
                if let Some(book) = book
                    .as_mut()
                    .filter(|_| matches!(p, Phase::Running | Phase::Holding))
                {
                    book.record(agent, stamp, measures);
                }
            }
            Ok(Some(Inbound::Resumed(stamp))) => {
                resumed.insert(stamp);
            }
            Ok(Some(Inbound::FinishedByLauncher)) => {
                let live = alive.iter().filter(|a| **a).count();
                tracing::warn!(alive = live, "the launcher finished the run: done");
                transport.close()?;
                return Ok(SupervisorReport {
                    started_run,
                    agents_alive: live,
                    decisions,
                    patterns_completed: book.as_ref().map_or(0, CheckBook::completed),
                });
            }
            Ok(Some(_)) => {}
        }
    }
}

fn send(
    publisher: &Publisher,
    run: &RunId,
    stamp: u64,
    time: f64,
    command: Command,
) -> Result<(), SupervisorError> {
    let header = Header::new(run.as_str(), Sender::Supervisor, stamp, time);
    publisher.put(wire::encode(&Message::Command { header, command }))?;
    Ok(())
}

/// The supervisor's own status after a decision (progress for the launcher).
fn publish_status(
    publisher: &Publisher,
    run: &RunId,
    stamp: u64,
    time: f64,
    decision: Decision,
) -> Result<(), SupervisorError> {
    let message = Message::Status {
        header: Header::new(run.as_str(), Sender::Supervisor, stamp, time),
        phase: Phase::Running,
        pattern: Some(decision.pattern_at(stamp)),
        measures: Measures::default(),
        counters: Counters::default(),
        telemetry_sent: 0,
        decision: Some(decision),
        timing: None,
    };
    publisher.put(wire::encode(&message))?;
    Ok(())
}

/// What the agents' queryables say about where the run stands.
struct Recovered {
    phases: Vec<(AgentId, Phase)>,
    /// The latest decision any agent holds.
    decision: Option<Decision>,
    /// The tick the agents stand at (they hold there while the supervisor is restarted).
    tick: u64,
}

/// Asks every agent's queryable for its status.
async fn recover(
    transport: &Arc<dyn Transport>,
    run: &RunId,
) -> Result<Recovered, SupervisorError> {
    let replies = transport
        .query(&keys::agent_query_all(run), RECOVERY_QUERY_TIMEOUT)
        .await?;
    let mut recovered = Recovered {
        phases: Vec::new(),
        decision: None,
        tick: 0,
    };
    for reply in replies {
        let expected = Expected::for_key(run, &reply.key);
        if let Ok(Message::Status {
            header:
                Header {
                    sender: Sender::Agent(id),
                    stamp,
                    ..
                },
            phase,
            decision,
            ..
        }) = wire::accept(&reply.payload, &expected)
        {
            if let Some(agent) = AgentId::new(id) {
                recovered.phases.push((agent, phase));
            }
            recovered.tick = recovered.tick.max(stamp);
            if let Some(d) = decision
                && recovered
                    .decision
                    .is_none_or(|held| d.check_stamp > held.check_stamp)
            {
                recovered.decision = Some(d);
            }
        }
    }
    Ok(recovered)
}

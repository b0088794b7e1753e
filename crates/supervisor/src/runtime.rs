//! The supervisor's loop over a transport.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::Duration;

use control::sequencer::AgentMeasures;
use transport::{PublishOptions, Publisher, Transport};
use wire::keys::{self, RunId};
use wire::{Command, Counters, Decision, Expected, Header, Measures, Message, Phase, Sender};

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
    let n = scenario.topology.agents;
    let ticks = scenario.run.ticks();
    let mut inbox = inbound::listen(&transport, &run)?;
    let command =
        transport.declare_publisher(&keys::command(&run), PublishOptions { express: true })?;
    let status = transport.declare_publisher(
        &keys::supervisor_status(&run),
        PublishOptions { express: true },
    )?;
    let mut alive = vec![false; n];
    let mut phase: BTreeMap<usize, Phase> = BTreeMap::new();
    let mut resumed: BTreeSet<u64> = BTreeSet::new();
    let mut started = false;
    let mut book = match &scenario.formation {
        Some(f) if !config.recover => Some(CheckBook::new(f.sequencer, ticks)?),
        _ => None,
    };
    if config.recover {
        let recovered = recover(&transport, &run).await?;
        for (agent, p) in &recovered.phases {
            phase.insert(*agent, *p);
        }
        started = recovered.phases.iter().any(|(_, p)| *p != Phase::Ready);
        if let Some(f) = &scenario.formation {
            book = Some(CheckBook::recover(
                f.sequencer,
                ticks,
                recovered.decision,
                recovered.tick,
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
            send(&command, &run, 0, 0.0, Command::Start { start_stamp: 0 })?;
            tracing::info!("all {n} agents alive: start");
            started = true;
            started_run = true;
        }
        if let Some(book) = book.as_mut().filter(|_| started && alive.contains(&true)) {
            while let Some(c) = book.ready(&scenario, &alive, &resumed) {
                let decision = book.decide(c, &alive);
                let time = c as f64 * scenario.run.dt;
                send(&command, &run, c, time, Command::Decision(decision))?;
                publish_status(&status, &run, c, time, decision)?;
                decisions += 1;
            }
        }
        let live: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
        let all_finished = started
            && !live.is_empty()
            && live.iter().all(|i| phase.get(i) == Some(&Phase::Finished));
        if all_finished {
            let t = scenario.run.duration;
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
            Ok(Some(Inbound::Alive { agent, alive: up })) if agent < n => {
                alive[agent] = up;
                if !up {
                    phase.remove(&agent);
                }
            }
            Ok(Some(Inbound::Status {
                agent,
                stamp,
                phase: p,
                measures,
            })) if agent < n => {
                phase.insert(agent, p);
                // Only statuses of a running agent carry the measures of their tick.
                if let Some(book) = book
                    .as_mut()
                    .filter(|_| matches!(p, Phase::Running | Phase::Holding))
                {
                    let m = AgentMeasures {
                        goal: measures.goal_error,
                        sync: measures.sync_error,
                        tracking: measures.tracking_error,
                    };
                    book.record(agent, stamp, m);
                }
            }
            Ok(Some(Inbound::Resumed(stamp))) => {
                resumed.insert(stamp);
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
    };
    publisher.put(wire::encode(&message))?;
    Ok(())
}

/// What the agents' queryables say about where the run stands.
struct Recovered {
    phases: Vec<(usize, Phase)>,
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
            recovered.phases.push((id as usize - 1, phase));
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

//! The supervisor's loop over a transport.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use scenario::Scenario;
use tokio::sync::mpsc::{UnboundedSender, unbounded_channel};
use transport::{PublishOptions, Transport, TransportError};
use wire::keys::{self, KeyKind, RunId};
use wire::{Command, Expected, Header, Message, Phase, Sender};

/// How long a recovering supervisor waits for the agents' answers.
const RECOVERY_QUERY_TIMEOUT: Duration = Duration::from_secs(3);
/// How long the supervisor waits without any news before it gives up.
const IDLE_LIMIT: Duration = Duration::from_secs(600);

/// What a supervisor process is told when it starts.
#[derive(Debug, Clone)]
pub struct SupervisorConfig {
    /// The resolved scenario.
    pub scenario: Arc<Scenario>,
    /// The run.
    pub run_id: RunId,
    /// Restarted after a kill: recover the run's position from the agents.
    pub recover: bool,
}

/// How the supervisor's part of the run went.
#[derive(Debug, Clone, PartialEq)]
pub struct SupervisorReport {
    /// Whether this supervisor sent `Start`.
    pub started_run: bool,
    /// Agents alive when the run finished.
    pub agents_alive: usize,
}

/// Why the supervisor stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum SupervisorError {
    /// The transport failed.
    #[error("transport failure: {0}")]
    Transport(#[from] TransportError),
    /// Nothing happened for too long.
    #[error(
        "no news from the agents for {0} s; are they running and connected to the same router?"
    )]
    Idle(u64),
    /// The session ended.
    #[error("the session closed before the run finished")]
    Closed,
}

enum Inbound {
    Status { agent: usize, phase: Phase },
    Alive { agent: usize, alive: bool },
}

/// Runs the supervisor until the run is finished.
pub async fn run(
    config: SupervisorConfig,
    transport: Arc<dyn Transport>,
) -> Result<SupervisorReport, SupervisorError> {
    let run = config.run_id.clone();
    let n = config.scenario.topology.agents;
    let (tx, mut rx) = unbounded_channel();
    let _forwarders = forward(&transport, &run, tx)?;
    let command =
        transport.declare_publisher(&keys::command(&run), PublishOptions { express: true })?;
    let _token = transport.declare_token(&keys::supervisor_alive(&run))?;
    let mut alive = vec![false; n];
    let mut phase: BTreeMap<usize, Phase> = BTreeMap::new();
    let mut started = false;
    if config.recover {
        for (agent, p) in recover_phases(&transport, &run).await? {
            phase.insert(agent, p);
        }
        started = phase.values().any(|p| *p != Phase::Ready);
        tracing::info!(
            started,
            agents = phase.len(),
            "recovered the run's position from the agents"
        );
    }
    let mut started_run = false;
    loop {
        if !started && alive.iter().all(|a| *a) {
            let header = Header::new(run.as_str(), Sender::Supervisor, 0, 0.0);
            command.put(wire::encode(&Message::Command {
                header,
                command: Command::Start { start_stamp: 0 },
            }))?;
            tracing::info!("all {n} agents alive: start");
            started = true;
            started_run = true;
        }
        let live: Vec<usize> = (0..n).filter(|&i| alive[i]).collect();
        let all_finished = started
            && !live.is_empty()
            && live.iter().all(|i| phase.get(i) == Some(&Phase::Finished));
        if all_finished {
            let header = Header::new(
                run.as_str(),
                Sender::Supervisor,
                config.scenario.run.ticks(),
                config.scenario.run.duration,
            );
            command.put(wire::encode(&Message::Command {
                header,
                command: Command::Finish,
            }))?;
            tracing::info!(alive = live.len(), "every live agent finished: finish");
            transport.close()?;
            return Ok(SupervisorReport {
                started_run,
                agents_alive: live.len(),
            });
        }
        match tokio::time::timeout(IDLE_LIMIT, rx.recv()).await {
            Err(_) => return Err(SupervisorError::Idle(IDLE_LIMIT.as_secs())),
            Ok(None) => return Err(SupervisorError::Closed),
            Ok(Some(Inbound::Alive { agent, alive: a })) if agent < n => {
                alive[agent] = a;
                if !a {
                    phase.remove(&agent);
                }
            }
            Ok(Some(Inbound::Status { agent, phase: p })) if agent < n => {
                phase.insert(agent, p);
            }
            Ok(Some(_)) => {}
        }
    }
}

/// Subscribes to the agents' statuses and liveliness, merged into one channel.
fn forward(
    transport: &Arc<dyn Transport>,
    run: &RunId,
    tx: UnboundedSender<Inbound>,
) -> Result<Vec<tokio::task::JoinHandle<()>>, SupervisorError> {
    let mut statuses = transport.subscribe(&keys::status_all(run))?;
    let mut watch = transport.watch_liveliness(&keys::agent_alive_all(run))?;
    let status_tx = tx.clone();
    let run_for_status = run.clone();
    let a = tokio::spawn(async move {
        while let Some(sample) = statuses.recv().await {
            let expected = Expected::for_key(&run_for_status, &sample.key);
            match wire::accept(&sample.payload, &expected) {
                Ok(Message::Status { header, phase, .. }) => {
                    if let Sender::Agent(id) = header.sender
                        && status_tx
                            .send(Inbound::Status {
                                agent: id as usize - 1,
                                phase,
                            })
                            .is_err()
                    {
                        break;
                    }
                }
                Ok(_) => {}
                Err(e) => tracing::warn!(key = %sample.key, "rejected a status: {e}"),
            }
        }
    });
    let b = tokio::spawn(async move {
        while let Some(change) = watch.recv().await {
            if let Some(KeyKind::AgentAlive(id)) = keys::parse(&change.key).map(|k| k.kind)
                && tx
                    .send(Inbound::Alive {
                        agent: id as usize - 1,
                        alive: change.alive,
                    })
                    .is_err()
            {
                break;
            }
        }
    });
    Ok(vec![a, b])
}

/// Asks every agent's queryable for its status.
async fn recover_phases(
    transport: &Arc<dyn Transport>,
    run: &RunId,
) -> Result<Vec<(usize, Phase)>, SupervisorError> {
    let replies = transport
        .query(&keys::agent_query_all(run), RECOVERY_QUERY_TIMEOUT)
        .await?;
    let mut phases = Vec::new();
    for reply in replies {
        let expected = Expected::for_key(run, &reply.key);
        if let Ok(Message::Status {
            header:
                Header {
                    sender: Sender::Agent(id),
                    ..
                },
            phase,
            ..
        }) = wire::accept(&reply.payload, &expected)
        {
            phases.push((id as usize - 1, phase));
        }
    }
    Ok(phases)
}

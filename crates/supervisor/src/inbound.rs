//! What the supervisor listens to — the agents' statuses, their liveliness, the commands of the
//! run (the launcher's `Resume`) — checked with `wire::accept` and merged into one channel.

use std::sync::Arc;

use tokio::sync::mpsc::{UnboundedReceiver, unbounded_channel};
use tokio::task::JoinHandle;
use transport::{Transport, TransportError};
use wire::keys::{self, KeyKind, RunId};
use wire::{AgentId, Command, Expected, Measures, Message, Phase, Sender};

/// One thing the supervisor heard.
#[derive(Debug, Clone, PartialEq)]
pub enum Inbound {
    /// An agent's status at `stamp`.
    Status {
        /// The agent.
        agent: AgentId,
        /// The tick of the status.
        stamp: u64,
        /// Its phase.
        phase: Phase,
        /// Its measures at that tick.
        measures: Measures,
    },
    /// An agent's token appeared or vanished.
    Alive {
        /// The agent.
        agent: AgentId,
        /// Whether it is up.
        alive: bool,
    },
    /// The launcher resumed the hold at fault tick `stamp`.
    Resumed(u64),
    /// The launcher finished the run itself: the supervisor had not, 10 s after every agent it
    /// knew of finished (e.g. agents cut off by a partition came back in stepped mode, where
    /// they never report again; docs/PROTOCOL.md §9.11).
    FinishedByLauncher,
}

/// The merged inbound stream; the forwarding tasks end with it.
pub struct Inbox {
    pub receiver: UnboundedReceiver<Inbound>,
    tasks: Vec<JoinHandle<()>>,
}

impl Drop for Inbox {
    fn drop(&mut self) {
        for task in &self.tasks {
            task.abort();
        }
    }
}

/// Subscribes to `status/*`, `command` and watches `alive/agent/*`.
pub fn listen(transport: &Arc<dyn Transport>, run: &RunId) -> Result<Inbox, TransportError> {
    let (tx, receiver) = unbounded_channel();
    let mut tasks = Vec::new();
    for key in [keys::status_all(run), keys::command(run)] {
        let mut subscription = transport.subscribe(&key)?;
        let tx = tx.clone();
        let run = run.clone();
        tasks.push(tokio::spawn(async move {
            while let Some(sample) = subscription.recv().await {
                let expected = Expected::for_key(&run, &sample.key);
                let inbound = match wire::accept(&sample.payload, &expected) {
                    Ok(Message::Status { header, phase, measures, .. }) => header
                        .sender
                        .agent()
                        .map(|agent| Inbound::Status { agent, stamp: header.stamp, phase, measures }),
                    Ok(Message::Command { command: Command::Resume { stamp }, .. }) => Some(Inbound::Resumed(stamp)),
                    Ok(Message::Command { command: Command::Finish, header }) if header.sender == Sender::Launcher => Some(Inbound::FinishedByLauncher),
                    Ok(_) => None,
                    Err(e) => {
                        tracing::warn!(key = %sample.key, reason = e.label(), "rejected an inbound message: {e}");
                        None
                    }
                };
                if let Some(inbound) = inbound
                    && tx.send(inbound).is_err()
                {
                    break;
                }
            }
        }));
    }
    let mut watch = transport.watch_liveliness(&keys::agent_alive_all(run))?;
    tasks.push(tokio::spawn(async move {
        while let Some(change) = watch.recv().await {
            if let Some(KeyKind::AgentAlive(agent)) = keys::parse(&change.key).map(|k| k.kind)
                && tx
                    .send(Inbound::Alive {
                        agent,
                        alive: change.alive,
                    })
                    .is_err()
            {
                break;
            }
        }
    }));
    Ok(Inbox { receiver, tasks })
}

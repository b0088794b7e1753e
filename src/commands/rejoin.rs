//! Wall mode's rejoin after a partition (docs/PROTOCOL.md §9.11), done in the `flotilla agent`
//! process around the agent runtime: when the liveliness token of another agent comes back
//! after it vanished, the agent is handed a `Join { start_stamp: 0 }` of that agent, made here
//! and delivered only to this process's own subscription (no frame crosses the network). The
//! agent treats it as any join: the neighbour is alive again, its newest values count, and a
//! `NeighbourJoined` event reports it. Stepped mode does not do this: a lost agent's stamps
//! can never be waited for again, so it stays lost for the rest of the run.

use std::collections::BTreeSet;
use std::sync::Arc;

use rules::Watched;
use transport::{Injecting, Injector, LivelinessWatch, Transport, TransportError};
use wire::keys::{self, KeyKind, RunId};
use wire::{AgentId, Header, Message, Sender};

/// Wraps `inner` so that returning neighbours among the agents `me` watches (the watch rule,
/// `rules::Watched`) rejoin agent `me` (needs a tokio runtime).
pub fn returning_neighbours_rejoin(
    inner: Arc<dyn Transport>,
    run: &RunId,
    me: AgentId,
    watched: &Watched,
) -> Result<Arc<dyn Transport>, TransportError> {
    let watches = watched
        .liveliness_keys(run, me)
        .iter()
        .map(|key| inner.watch_liveliness(key))
        .collect::<Result<Vec<_>, _>>()?;
    let (wrapped, injector) = Injecting::new(inner);
    for watch in watches {
        rejoin_when_back(watch, injector.clone(), run.clone(), me);
    }
    Ok(Arc::new(wrapped))
}

/// Hands agent `me` a `Join` of every agent whose token on `watch` comes back after it vanished.
fn rejoin_when_back(mut watch: LivelinessWatch, injector: Injector, run: RunId, me: AgentId) {
    tokio::spawn(async move {
        let mut lost = BTreeSet::new();
        while let Some(change) = watch.recv().await {
            let Some(KeyKind::AgentAlive(agent)) = keys::parse(&change.key).map(|k| k.kind) else {
                continue;
            };
            if agent == me {
                continue;
            }
            if !change.alive {
                lost.insert(agent);
            } else if lost.remove(&agent) {
                let join = Message::Join {
                    header: Header::new(run.as_str(), Sender::Agent(agent.get()), 0, 0.0),
                    start_stamp: 0,
                };
                let delivered = injector.deliver(&keys::join(&run, agent), wire::encode(&join));
                tracing::info!(
                    "agent {agent}'s token is back after it vanished: it rejoins agent {me} ({delivered} subscription)"
                );
            }
        }
    });
}

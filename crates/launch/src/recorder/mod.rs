//! The recorder: everything the agents and the supervisor publish that the launcher needs —
//! telemetry for `telemetry.csv`, statuses for holds, progress and counters, events for fault
//! detection — and who is alive.
//!
//! It subscribes to `telemetry/*`, `status/*`, `event/*` and `command`, and watches `alive/**`
//! (docs/PROTOCOL.md §2), all declared before any child starts. Every frame goes through
//! `wire::accept`; a rejected one is counted and logged, never applied.
//!
//! Agent **lives**: a restarted agent is a new process whose counters start again at 0. The
//! launcher opens a new life ([`RecordState::begin_life`]) just before it starts the new
//! process; messages of the agent go to its current life. The end-of-run counters are the sum,
//! over lives, of each life's last `Status`, and a life's telemetry is complete when the number
//! of telemetry messages received equals its last `telemetry_sent`.
//!
//! Ordering: data and liveliness arrive on separate channels. The task drains every data
//! channel before it applies a liveliness change (a biased select), so a process's last
//! messages are applied before its death, as the router forwarded them.

mod state;

use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use tokio::sync::watch;
use tokio::task::JoinHandle;
use transport::{Transport, TransportError};
use wire::keys::{self, RunId};

pub use state::{AgentRecord, LastTelemetry, Life, RecordState, Report, Roster, StatusRecord};

/// The recorder task and its shared state.
pub struct Recorder {
    state: Arc<Mutex<RecordState>>,
    changes: watch::Receiver<u64>,
    task: JoinHandle<()>,
}

impl Recorder {
    /// Declares the recorder's subscriptions on `transport` (at once, so that they exist before
    /// any child starts) and starts the task that applies what arrives to `state` (made by
    /// [`RecordState::new`] for `run`, and kept by the launcher to write the run folder from,
    /// however the run ends). With `states` (`[record] states = true`) it also subscribes to
    /// `state/*` and records every `State` message.
    pub fn start(
        transport: &dyn Transport,
        run: &RunId,
        state: Arc<Mutex<RecordState>>,
        states: bool,
    ) -> Result<Self, TransportError> {
        let mut telemetry = transport.subscribe(&keys::telemetry_all(run))?;
        let mut state_messages = match states {
            true => Some(transport.subscribe(&keys::state_all(run))?),
            false => None,
        };
        let mut status = transport.subscribe(&keys::status_all(run))?;
        let mut events = transport.subscribe(&keys::event_all(run))?;
        let mut commands = transport.subscribe(&keys::command(run))?;
        let mut alive = transport.watch_liveliness(&keys::alive_all(run))?;
        let (notify, changes) = watch::channel(0u64);
        let shared = Arc::clone(&state);
        let task = tokio::spawn(async move {
            loop {
                // Biased: data first, so that a process's last messages are applied before
                // the liveliness change that reports its death.
                let sample = tokio::select! {
                    biased;
                    // States first: an agent publishes its last state before its last
                    // telemetry, so once the telemetry is complete every state has been applied.
                    Some(s) = next_state(&mut state_messages) => Ok(s),
                    Some(s) = telemetry.recv() => Ok(s),
                    Some(s) = status.recv() => Ok(s),
                    Some(s) = events.recv() => Ok(s),
                    Some(s) = commands.recv() => Ok(s),
                    Some(a) = alive.recv() => Err(a),
                    else => break,
                };
                let now = Instant::now();
                {
                    let mut state = lock(&shared);
                    match &sample {
                        Ok(s) => state.apply_sample(&s.key, &s.payload, now),
                        Err(a) => state.apply_alive(a),
                    }
                    // Apply whatever else is already buffered under the same lock.
                    for _ in 0..256 {
                        let next = state_messages
                            .as_mut()
                            .and_then(|s| s.try_recv())
                            .or_else(|| telemetry.try_recv())
                            .or_else(|| status.try_recv())
                            .or_else(|| events.try_recv())
                            .or_else(|| commands.try_recv());
                        match next {
                            Some(s) => state.apply_sample(&s.key, &s.payload, now),
                            None => break,
                        }
                    }
                }
                notify.send_modify(|version| *version += 1);
            }
        });
        Ok(Self {
            state,
            changes,
            task,
        })
    }

    /// The state, locked.
    pub fn lock(&self) -> MutexGuard<'_, RecordState> {
        lock(&self.state)
    }

    /// A shared handle on the state (for the progress display).
    pub fn shared(&self) -> Arc<Mutex<RecordState>> {
        Arc::clone(&self.state)
    }

    /// Marks the current state as seen; [`Recorder::changed`] then waits for the next change.
    pub fn mark_seen(&mut self) {
        self.changes.borrow_and_update();
    }

    /// Waits until something new was recorded since [`Recorder::mark_seen`]. Cancel-safe.
    pub async fn changed(&mut self) {
        if self.changes.changed().await.is_err() {
            // The task ended (session closed): nothing will change any more.
            std::future::pending::<()>().await;
        }
    }

    /// Stops the task and hands over the state.
    pub fn stop(self) -> Arc<Mutex<RecordState>> {
        self.task.abort();
        Arc::clone(&self.state)
    }
}

impl Drop for Recorder {
    /// Stops the task (its subscriptions are undeclared as it ends).
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// The next `State` message; `None` at once when states are not recorded (which disables the
/// branch of the select).
async fn next_state(states: &mut Option<transport::Subscription>) -> Option<transport::Delivery> {
    match states {
        Some(s) => s.recv().await,
        None => None,
    }
}

/// Locks the state; a poisoned lock (a panic while holding it) still holds valid data.
pub fn lock(state: &Mutex<RecordState>) -> MutexGuard<'_, RecordState> {
    state
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u32) -> wire::AgentId {
        wire::AgentId::new(n).expect("agent ids start at 1")
    }
    use wire::{Header, Message, Sender};

    fn telemetry(agent: u32, stamp: u64, xi: Vec<f64>) -> Vec<u8> {
        wire::encode(&Message::Telemetry {
            header: Header::new("rec", Sender::Agent(agent), stamp, stamp as f64 * 0.01),
            xi,
            vehicle: None,
        })
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn the_task_records_what_a_client_publishes() {
        use std::time::Duration;
        use transport::{MemoryHub, PublishOptions};
        let hub = MemoryHub::new();
        let launcher = hub.session();
        let run = RunId::new("rec").expect("run id");
        let state = Arc::new(Mutex::new(RecordState::new(run.clone(), 1)));
        let mut recorder = Recorder::start(&launcher, &run, state, false).expect("recorder");
        let agent = hub.session();
        let _token = agent
            .declare_token(&keys::agent_alive(&run, id(1)))
            .expect("token");
        let publisher = agent
            .declare_publisher(&keys::telemetry(&run, id(1)), PublishOptions::default())
            .expect("publisher");
        publisher.put(telemetry(1, 0, vec![0.25])).expect("put");
        let wait = async {
            loop {
                recorder.mark_seen();
                {
                    let state = recorder.lock();
                    if state.samples.len() == 1 && state.agent(id(1)).is_some_and(|a| a.alive) {
                        return;
                    }
                }
                recorder.changed().await;
            }
        };
        tokio::time::timeout(Duration::from_secs(20), wait)
            .await
            .expect("recorded in time");
        let state = recorder.stop();
        assert_eq!(lock(&state).samples[0].xi, vec![0.25]);
    }
}

//! What a watcher may follow (docs/PROTOCOL.md §7): every message the launcher records, also
//! published on `flotilla/<run>/watch/<channel>` as the same JSON, with congestion control
//! *drop*. A watcher that falls behind loses messages; it never holds up the run, whose own
//! messages live under the verbatim chunk `@members` that no wildcard matches.

use std::time::{Duration, Instant};

use transport::{PublishOptions, Publisher, Transport, TransportError};
use wire::keys::{self, RunId};

/// The watch key's last chunk for a recording topic: `/flotilla/telemetry` → `telemetry`.
pub fn channel_of(topic: &str) -> &str {
    topic.rsplit('/').next().unwrap_or(topic)
}

/// How often a watch key asks the router whether anyone subscribes to it: a watcher that
/// subscribes mid-run is served from then on, at most this much later.
const MATCHING_CHECK: Duration = Duration::from_millis(250);

/// One watch key's publisher, and whether someone was subscribed when last asked.
struct WatchKey {
    topic: &'static str,
    publisher: Publisher,
    watched: bool,
    checked: Option<Instant>,
}

/// Republishes the recording on the watch keys, while someone subscribes to them.
pub struct WatchTap {
    keys: Vec<WatchKey>,
    failures: u64,
}

impl WatchTap {
    /// Declares one publisher per recording channel.
    pub fn declare(transport: &dyn Transport, run: &RunId) -> Result<Self, TransportError> {
        let keys = record::CHANNELS
            .iter()
            .map(|(topic, _, _)| {
                let key = keys::watch(run, channel_of(topic));
                transport
                    .declare_publisher(&key, PublishOptions::WATCH)
                    .map(|publisher| WatchKey {
                        topic,
                        publisher,
                        watched: false,
                        checked: None,
                    })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { keys, failures: 0 })
    }
}

impl record::Tap for WatchTap {
    fn message(&mut self, topic: &'static str, _log_time_ns: u64, json: &[u8]) {
        let Some(key) = self.keys.iter_mut().find(|k| k.topic == topic) else {
            return;
        };
        let now = Instant::now();
        if key
            .checked
            .is_none_or(|at| now.duration_since(at) >= MATCHING_CHECK)
        {
            key.watched = key.publisher.has_subscribers().unwrap_or(true);
            key.checked = Some(now);
        }
        if !key.watched {
            return;
        }
        // A watcher's loss is not the run's: note the first failure, never stop the run.
        if let Err(e) = key.publisher.put(json.to_vec()) {
            if self.failures == 0 {
                tracing::warn!("publishing for watchers failed (the run goes on): {e}");
            }
            self.failures += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use record::Tap;
    use transport::MemoryHub;

    #[test]
    fn the_watch_keys_are_the_recording_channels() {
        let run = RunId::new("w").expect("run id");
        let names: Vec<String> = record::CHANNELS
            .iter()
            .map(|(t, _, _)| keys::watch(&run, channel_of(t)))
            .collect();
        assert!(names.contains(&"flotilla/w/watch/telemetry".to_owned()));
        assert!(names.contains(&"flotilla/w/watch/scene".to_owned()));
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn a_watcher_on_everything_gets_the_watch_keys_and_none_of_the_members_traffic() {
        let hub = MemoryHub::new();
        let launcher = hub.session();
        let run = RunId::new("w").expect("run id");
        let watching = hub.session();
        let mut watcher = watching.subscribe("flotilla/**").expect("subscribe");
        let mut tap = WatchTap::declare(&launcher, &run).expect("declare");
        let agent = wire::AgentId::new(1).expect("nonzero");
        launcher
            .declare_publisher(&keys::state(&run, agent), PublishOptions::EXPRESS)
            .expect("publisher")
            .put(vec![1])
            .expect("put");
        tap.message(record::recording::TELEMETRY, 0, b"{\"tick\":0}");
        let got = watcher.recv().await.expect("a delivery");
        assert_eq!(got.key, "flotilla/w/watch/telemetry");
        assert_eq!(got.payload, b"{\"tick\":0}");
        assert!(
            watcher.try_recv().is_none(),
            "the state message is not a watcher's"
        );
    }
}

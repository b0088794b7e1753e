//! Watchers (docs/PROTOCOL.md §7): a deliberately slow subscriber on `flotilla/**` neither
//! changes a stepped run's numbers nor holds it up, and `--live` serves the recording to a real
//! WebSocket client speaking the Foxglove protocol while the run goes.

use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use crate::support::*;

/// How long the slow watcher spends on each message it receives, on Zenoh's receive thread
/// (so its link backs up into the router, as a slow Python callback's does).
const SLOW_WATCHER_WORK: Duration = Duration::from_millis(2);

fn launch_on(router: &str, out: &std::path::Path) -> Finished {
    let scenario = repo("scenarios/consensus-six.toml");
    let finished = run(&[
        "launch",
        scenario.to_str().expect("utf-8 path"),
        "--router",
        router,
        "--out",
        out.to_str().expect("utf-8 path"),
        "--progress",
        "none",
    ]);
    assert_eq!(finished.code(), 0, "{finished:?}");
    assert_no_process_left(out);
    finished
}

#[test]
fn a_slow_watcher_on_everything_changes_nothing_in_a_stepped_run() {
    let (_router, endpoint, _lines) = start_router(&["--listen", "tcp/127.0.0.1:0"]);
    let alone = fresh_dir("watch-alone");
    let unwatched = launch_on(&endpoint, &alone);

    let runtime = runtime();
    let received = Arc::new(AtomicU64::new(0));
    let foreign = Arc::new(AtomicU64::new(0));
    let session = runtime.block_on(async {
        let mut config = zenoh::Config::default();
        for (key, value) in [
            ("mode", "\"client\"".to_owned()),
            ("connect/endpoints", format!("[\"{endpoint}\"]")),
            ("scouting/multicast/enabled", "false".to_owned()),
        ] {
            config.insert_json5(key, &value).expect("a valid setting");
        }
        zenoh::open(config).await.expect("the watcher's session")
    });
    let (count, others) = (Arc::clone(&received), Arc::clone(&foreign));
    let subscriber = runtime.block_on(async {
        session
            .declare_subscriber("flotilla/**")
            .callback(move |sample| {
                count.fetch_add(1, Ordering::Relaxed);
                if !sample.key_expr().as_str().contains("/watch/") {
                    others.fetch_add(1, Ordering::Relaxed);
                }
                std::thread::sleep(SLOW_WATCHER_WORK);
            })
            .await
            .expect("the watcher's subscriber")
    });
    let watched_dir = fresh_dir("watch-watched");
    let watched = launch_on(&endpoint, &watched_dir);
    runtime.block_on(async {
        subscriber.undeclare().await.expect("undeclare");
        session.close().await.expect("close");
    });

    let received = received.load(Ordering::Relaxed);
    let ratio = watched.elapsed.as_secs_f64() / unwatched.elapsed.as_secs_f64();
    eprintln!(
        "consensus-six stepped: {:.2} s without a watcher, {:.2} s with one spending {} ms per message ({received} messages received, {} of them not watch keys): {ratio:.2}×",
        unwatched.elapsed.as_secs_f64(),
        watched.elapsed.as_secs_f64(),
        SLOW_WATCHER_WORK.as_millis(),
        foreign.load(Ordering::Relaxed)
    );
    assert_same_run_files(&alone, &watched_dir);
    assert!(
        received > 0,
        "the watcher received what the launcher records"
    );
    assert_eq!(
        foreign.load(Ordering::Relaxed),
        0,
        "a watcher on flotilla/** sees only the watch keys"
    );
}

#[test]
fn a_websocket_client_decodes_telemetry_from_live_while_the_run_goes() {
    let out = fresh_dir("live");
    let scenario = repo("scenarios/consensus-ring-wall.toml");
    let mut child = Command::new(flotilla())
        .args(["launch", scenario.to_str().expect("utf-8 path")])
        .args(["--live", "127.0.0.1:0", "--progress", "none", "--out"])
        .arg(&out)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start flotilla launch");
    let lines = lines_of(child.stdout.take().expect("piped stdout"));
    let mut launcher = Reaped(child);
    let started = Instant::now();
    let url = loop {
        let line = lines
            .recv_timeout(HANG_GUARD)
            .expect("the launcher names the live view");
        if let Some(rest) = line.strip_prefix("live view: ") {
            break rest.split_whitespace().next().expect("a URL").to_owned();
        }
    };
    let runtime = runtime();
    let (telemetry, decoded) = runtime.block_on(async {
        let mut request = url.as_str().into_client_request().expect("a ws:// URL");
        request.headers_mut().insert(
            "sec-websocket-protocol",
            "foxglove.sdk.v1".parse().expect("a header value"),
        );
        let (mut socket, _) = tokio_tungstenite::connect_async(request)
            .await
            .expect("connect to the live view");
        let mut channel = None;
        let mut decoded = Vec::new();
        while decoded.len() < 20 {
            let frame = tokio::time::timeout(HANG_GUARD, socket.next())
                .await
                .expect("the live view keeps talking")
                .expect("the connection stays open")
                .expect("a frame");
            match frame {
                Message::Text(text) => {
                    let op: serde_json::Value = serde_json::from_str(&text).expect("JSON ops");
                    if op["op"] == "advertise" && channel.is_none() {
                        let found = op["channels"]
                            .as_array()
                            .expect("channels")
                            .iter()
                            .find(|c| c["topic"] == "/flotilla/telemetry")
                            .map(|c| (c["id"].as_u64().expect("an id"), c["schemaName"].clone()));
                        if let Some((id, schema)) = found {
                            channel = Some(schema);
                            let subscribe = serde_json::json!({
                                "op": "subscribe",
                                "subscriptions": [{ "id": 7, "channelId": id }],
                            });
                            socket
                                .send(Message::text(subscribe.to_string()))
                                .await
                                .expect("subscribe");
                        }
                    }
                }
                Message::Binary(bytes) => {
                    assert_eq!(bytes[0], 1, "a messageData frame");
                    let subscription = u32::from_le_bytes(bytes[1..5].try_into().expect("4"));
                    assert_eq!(subscription, 7);
                    let log_time = u64::from_le_bytes(bytes[5..13].try_into().expect("8"));
                    let message: serde_json::Value =
                        serde_json::from_slice(&bytes[13..]).expect("a JSON telemetry record");
                    let time = message["time"].as_f64().expect("a simulated time");
                    assert_eq!(
                        log_time,
                        (time * 1e9).round() as u64,
                        "log time = simulated time"
                    );
                    decoded.push(message);
                }
                _ => {}
            }
        }
        (channel, decoded)
    });
    assert_eq!(telemetry, Some(serde_json::json!("flotilla.Telemetry")));
    for message in &decoded {
        let agent = message["agent"].as_u64().expect("an agent id");
        assert!((1..=6).contains(&agent), "{message}");
        assert!(message["xi"][0].as_f64().is_some(), "{message}");
    }
    let status = launcher.wait_within_guard(started);
    assert_eq!(status.code(), Some(0));
    assert!(
        summary(&out)["complete"].as_bool().expect("complete"),
        "the run went on to its end"
    );
    assert_no_process_left(&out);
}

//! Tests of [`ZenohTransport`] against a real embedded router on a free loopback port: the
//! shared suite, and Zenoh-specific behaviour (late router, SIGKILLed client).

use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::suite::{self, Fixture, HANG_GUARD, guarded};
use crate::zenoh_transport::client_config;
use crate::{Alive, BoxFuture, PublishOptions, Router, Transport, ZenohTransport, open_router};

struct ZenohFixture {
    _router: Router,
    endpoint: String,
}

impl Fixture for ZenohFixture {
    fn open(&self) -> BoxFuture<'_, Arc<dyn Transport>> {
        Box::pin(async move {
            let client = ZenohTransport::client(std::slice::from_ref(&self.endpoint))
                .await
                .expect("client connects to the embedded router");
            Arc::new(client) as Arc<dyn Transport>
        })
    }
}

async fn fixture() -> ZenohFixture {
    let (router, endpoint) = open_router(&[]).await.expect("router");
    ZenohFixture {
        _router: router,
        endpoint,
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_publish_subscribe_in_order() {
    suite::publish_subscribe_in_order(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_liveliness_put_then_delete() {
    suite::liveliness_put_then_delete(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_liveliness_is_per_key() {
    suite::liveliness_is_per_key(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_publication_after_token_is_delivered() {
    suite::publication_after_token_is_delivered(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_queryable_round_trip() {
    suite::queryable_round_trip(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_close_ends_everything() {
    suite::close_ends_everything(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn suite_dropping_handles_undeclares() {
    suite::dropping_handles_undeclares(&fixture().await).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn router_listens_on_a_free_loopback_port() {
    let (router, endpoint) = open_router(&[]).await.expect("router");
    let port: u16 = endpoint
        .strip_prefix("tcp/127.0.0.1:")
        .and_then(|p| p.parse().ok())
        .expect("tcp/127.0.0.1:PORT");
    assert_ne!(port, 0);
    assert_eq!(router.endpoint(), endpoint);
    // The port is taken by the router now.
    assert!(std::net::TcpListener::bind(("127.0.0.1", port)).is_err());
    // Two routers at once get two ports.
    let (_other, other_endpoint) = open_router(&[]).await.expect("second router");
    assert_ne!(other_endpoint, endpoint);
}

#[tokio::test(flavor = "multi_thread")]
async fn client_started_before_the_router_connects_once_it_is_up() {
    let port = std::net::TcpListener::bind(("127.0.0.1", 0))
        .and_then(|l| l.local_addr())
        .expect("free port")
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let config = client_config(std::slice::from_ref(&endpoint), Some(HANG_GUARD)).expect("config");
    let early = tokio::spawn(ZenohTransport::open(config));
    // Give the client time to fail its first attempts (ordering, not an assertion on time).
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(
        !early.is_finished(),
        "the client did not wait for the router"
    );
    let (_router, listening) = open_router(std::slice::from_ref(&endpoint))
        .await
        .expect("router on the chosen port");
    assert_eq!(listening, endpoint);
    let early = guarded("early client", early)
        .await
        .expect("task")
        .expect("early client connected");
    let late = ZenohTransport::client(&[endpoint])
        .await
        .expect("late client");
    let mut subscription = late.subscribe("test/late/*").expect("subscribe");
    let publisher = early
        .declare_publisher("test/late/1", PublishOptions::default())
        .expect("publisher");
    assert!(
        guarded("subscriber", publisher.wait_for_subscribers(HANG_GUARD))
            .await
            .expect("status")
    );
    publisher.put(b"hello".to_vec()).expect("put");
    let sample = guarded("sample", subscription.recv()).await.expect("open");
    assert_eq!(sample.payload, b"hello");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_client_without_router_gives_up_after_its_timeout() {
    let port = std::net::TcpListener::bind(("127.0.0.1", 0))
        .and_then(|l| l.local_addr())
        .expect("free port")
        .port();
    let config = client_config(
        &[format!("tcp/127.0.0.1:{port}")],
        Some(Duration::from_millis(200)),
    )
    .expect("config");
    assert!(guarded("open", ZenohTransport::open(config)).await.is_err());
}

/// Entry point of the child process of the next test (not a test by itself).
#[tokio::test(flavor = "multi_thread")]
#[ignore = "child-process entry, run by a_sigkilled_clients_token_vanishes"]
async fn token_holder_child_entry() {
    let Ok(endpoint) = std::env::var("FLOTILLA_TOKEN_CHILD_ENDPOINT") else {
        return;
    };
    let client = ZenohTransport::client(&[endpoint]).await.expect("client");
    let _token = client.declare_token("test/alive/child").expect("token");
    println!("ready");
    tokio::time::sleep(HANG_GUARD * 2).await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_sigkilled_clients_token_vanishes() {
    let (_router, endpoint) = open_router(&[]).await.expect("router");
    let observer = ZenohTransport::client(std::slice::from_ref(&endpoint))
        .await
        .expect("observer");
    let mut watch = observer.watch_liveliness("test/alive/*").expect("watch");
    let exe = std::env::current_exe().expect("test binary");
    let mut child = Command::new(exe)
        .args([
            "--ignored",
            "--exact",
            "zenoh_tests::token_holder_child_entry",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("FLOTILLA_TOKEN_CHILD_ENDPOINT", &endpoint)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn child");
    let mut stdout = child.stdout.take().expect("piped");
    let ready = tokio::task::spawn_blocking(move || {
        let mut seen = String::new();
        let mut byte = [0u8; 1];
        while !seen.contains("ready") {
            match stdout.read(&mut byte) {
                Ok(0) | Err(_) => return false,
                Ok(_) => seen.push(byte[0] as char),
            }
        }
        true
    });
    assert!(guarded("child ready", ready).await.expect("reader"));
    let alive = |alive| Alive {
        key: "test/alive/child".into(),
        alive,
    };
    assert_eq!(
        guarded("child's token", watch.recv()).await,
        Some(alive(true))
    );
    let killed_at = Instant::now();
    child.kill().expect("SIGKILL");
    assert_eq!(
        guarded("token gone", watch.recv()).await,
        Some(alive(false))
    );
    eprintln!(
        "liveliness Delete seen {:?} after SIGKILL",
        killed_at.elapsed()
    );
    let _ = child.wait();
}

/// The bench's bare baseline: three peers on a stepped ring run every round (each waits for
/// both neighbours' value of its round, so a lost or misrouted payload would hang it) and end
/// together; a wall peer runs its rounds at its period.
#[tokio::test(flavor = "multi_thread")]
async fn bare_ring_peers_run_every_round() {
    use crate::bare::{BarePace, BarePeer, run_bare_peer};
    let fixture = fixture().await;
    let endpoints = vec![fixture.endpoint.clone()];
    let peers = (1..=3).map(|id| {
        let endpoints = endpoints.clone();
        tokio::spawn(async move {
            let peer = BarePeer {
                id,
                agents: 3,
                rounds: 200,
                payload_bytes: 40,
                pace: BarePace::Stepped,
            };
            run_bare_peer(&endpoints, &peer).await
        })
    });
    let reports = guarded("the stepped bare ring", futures_join(peers.collect())).await;
    for report in reports {
        let report = report.expect("the peer task").expect("the peer runs");
        assert_eq!(report.rounds, 200);
        assert!(report.run_s > 0.0);
    }
    let wall = (1..=2).map(|id| {
        let endpoints = endpoints.clone();
        tokio::spawn(async move {
            let peer = BarePeer {
                id,
                agents: 2,
                rounds: 5,
                payload_bytes: 8,
                pace: BarePace::Wall {
                    period: Duration::from_millis(10),
                },
            };
            run_bare_peer(&endpoints, &peer).await
        })
    });
    for report in guarded("the wall bare ring", futures_join(wall.collect())).await {
        let report = report.expect("the peer task").expect("the peer runs");
        // Five rounds end at the fifth period after the start.
        assert!(report.run_s >= 0.05, "{report:?}");
    }
}

async fn futures_join<T>(
    handles: Vec<tokio::task::JoinHandle<T>>,
) -> Vec<Result<T, tokio::task::JoinError>> {
    let mut out = Vec::new();
    for handle in handles {
        out.push(handle.await);
    }
    out
}

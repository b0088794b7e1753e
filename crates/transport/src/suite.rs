//! The behavioural test suite both implementations must pass.
//!
//! Each function takes a [`Fixture`] that opens sessions on one shared network (a memory hub, or
//! a Zenoh router). Waits are bounded by [`HANG_GUARD`] only to turn a hang into a failure; no
//! assertion depends on timing.

use std::sync::Arc;
use std::time::Duration;

use crate::{Alive, BoxFuture, PublishOptions, Transport, TransportError};

/// Turns a hang into a test failure; a passing test never waits this long.
pub const HANG_GUARD: Duration = Duration::from_secs(20);

/// Opens sessions on one network.
pub trait Fixture: Send + Sync {
    /// A new session connected to the fixture's network.
    fn open(&self) -> BoxFuture<'_, Arc<dyn Transport>>;
}

/// Awaits `future`, failing the test if it hangs.
pub async fn guarded<T>(what: &str, future: impl std::future::Future<Output = T>) -> T {
    match tokio::time::timeout(HANG_GUARD, future).await {
        Ok(value) => value,
        Err(_) => panic!("hung waiting for {what}"),
    }
}

fn alive(key: &str, alive: bool) -> Alive {
    Alive {
        key: key.to_owned(),
        alive,
    }
}

/// Every publication arrives, in publication order per publisher, at a remote and at a local
/// subscription; payloads are intact.
pub async fn publish_subscribe_in_order(fixture: &dyn Fixture) {
    const COUNT: u32 = 500;
    let (a, b) = (fixture.open().await, fixture.open().await);
    let mut remote = a.subscribe("test/data/*").expect("subscribe");
    let first = b
        .declare_publisher("test/data/1", PublishOptions::default())
        .expect("publisher");
    let second = b
        .declare_publisher("test/data/2", PublishOptions::EXPRESS)
        .expect("publisher");
    // Only the remote subscription exists yet: matching means `b` knows about it.
    for publisher in [&first, &second] {
        let matched = guarded("subscribers", publisher.wait_for_subscribers(HANG_GUARD)).await;
        assert!(
            matched.expect("status"),
            "no subscriber for {}",
            publisher.key()
        );
    }
    let mut local = b.subscribe("test/data/**").expect("subscribe");

    for i in 0..COUNT {
        first.put(i.to_le_bytes().to_vec()).expect("put");
        second.put((COUNT + i).to_le_bytes().to_vec()).expect("put");
    }
    for subscription in [&mut remote, &mut local] {
        let (mut next_first, mut next_second) = (0u32, COUNT);
        for _ in 0..2 * COUNT {
            let sample = guarded("a sample", subscription.recv())
                .await
                .expect("subscription open");
            let value = u32::from_le_bytes(sample.payload.as_slice().try_into().expect("4 bytes"));
            match sample.key.as_str() {
                "test/data/1" => {
                    assert_eq!(value, next_first, "out of order on test/data/1");
                    next_first += 1;
                }
                "test/data/2" => {
                    assert_eq!(value, next_second, "out of order on test/data/2");
                    next_second += 1;
                }
                other => panic!("unexpected key {other}"),
            }
        }
        assert_eq!((next_first, next_second), (COUNT, 2 * COUNT));
    }
}

/// A watch first reports the existing tokens, then a new one, then `alive: false` when a token
/// is dropped and when its session closes; a session sees its own tokens.
pub async fn liveliness_put_then_delete(fixture: &dyn Fixture) {
    let (a, b) = (fixture.open().await, fixture.open().await);
    let early = b.declare_token("test/alive/1").expect("token");
    // Wait until the token is known to the network, using a watch on `b` itself.
    let mut own = b.watch_liveliness("test/alive/1").expect("watch");
    assert_eq!(
        guarded("own token", own.recv()).await,
        Some(alive("test/alive/1", true))
    );

    let mut watch = a.watch_liveliness("test/alive/*").expect("watch");
    assert_eq!(
        guarded("history", watch.recv()).await,
        Some(alive("test/alive/1", true))
    );
    let late = b.declare_token("test/alive/2").expect("token");
    assert_eq!(
        guarded("new token", watch.recv()).await,
        Some(alive("test/alive/2", true))
    );
    drop(early);
    assert_eq!(
        guarded("dropped token", watch.recv()).await,
        Some(alive("test/alive/1", false))
    );
    b.close().expect("close");
    assert_eq!(
        guarded("closed session's token", watch.recv()).await,
        Some(alive("test/alive/2", false))
    );
    drop(late);
    let local = a.declare_token("test/alive/3").expect("token");
    assert_eq!(
        guarded("own token", watch.recv()).await,
        Some(alive("test/alive/3", true))
    );
    drop(local);
    assert_eq!(
        guarded("own dropped token", watch.recv()).await,
        Some(alive("test/alive/3", false))
    );
}

/// The start-up handshake stepped mode relies on: a session that subscribes *and then*
/// declares its token receives every publication made after its token was seen, without
/// waiting for matching status. Repeated with fresh sessions to catch races.
pub async fn publication_after_token_is_delivered(fixture: &dyn Fixture) {
    const ROUNDS: usize = 10;
    let publishing = fixture.open().await;
    for round in 0..ROUNDS {
        let key = format!("test/round{round}/state/1");
        let early = publishing
            .declare_publisher(&key, PublishOptions::default())
            .expect("publisher");
        let mut watch = publishing
            .watch_liveliness(&format!("test/round{round}/alive"))
            .expect("watch");
        let subscribing = fixture.open().await;
        let mut subscription = subscribing
            .subscribe(&format!("test/round{round}/state/*"))
            .expect("subscribe");
        let _token = subscribing
            .declare_token(&format!("test/round{round}/alive"))
            .expect("token");
        assert_eq!(
            guarded("token", watch.recv()).await.map(|a| a.alive),
            Some(true)
        );
        early.put(b"early".to_vec()).expect("put");
        let late = publishing
            .declare_publisher(&key, PublishOptions::EXPRESS)
            .expect("publisher");
        late.put(b"late".to_vec()).expect("put");
        // Order is promised per publisher only; these are two publishers.
        let mut got = Vec::new();
        for _ in 0..2 {
            got.push(
                guarded("sample", subscription.recv())
                    .await
                    .expect("open")
                    .payload,
            );
        }
        got.sort();
        assert_eq!(got, [b"early".to_vec(), b"late".to_vec()], "round {round}");
        subscribing.close().expect("close");
    }
}

/// A key is alive while at least one token on it exists, whichever sessions hold them: a
/// second token on a living key, or the loss of one of two, is not reported. (A restarted agent
/// whose predecessor's token still lingers is thus not seen to join; it announces itself with
/// a `Join` message.)
///
/// Markers order the checks without sleeping: a session's declarations reach the network in
/// order, so a marker token declared after an operation is reported after anything that
/// operation caused.
pub async fn liveliness_is_per_key(fixture: &dyn Fixture) {
    let (a, b, c) = (
        fixture.open().await,
        fixture.open().await,
        fixture.open().await,
    );
    let mut watch = a.watch_liveliness("test/alive/*").expect("watch");
    let from_b = b.declare_token("test/alive/1").expect("token");
    assert_eq!(
        guarded("first token", watch.recv()).await,
        Some(alive("test/alive/1", true))
    );
    let from_c = c.declare_token("test/alive/1").expect("token");
    let _marker_c = c.declare_token("test/alive/8").expect("token");
    assert_eq!(
        guarded("marker after duplicate", watch.recv()).await,
        Some(alive("test/alive/8", true))
    );
    drop(from_b);
    let _marker_b = b.declare_token("test/alive/9").expect("token");
    assert_eq!(
        guarded("marker after dropping one of two", watch.recv()).await,
        Some(alive("test/alive/9", true))
    );
    drop(from_c);
    assert_eq!(
        guarded("last token dropped", watch.recv()).await,
        Some(alive("test/alive/1", false))
    );
}

/// A query reaches the matching queryables of other sessions and of its own, and collects
/// their answers; a handler answering `None` sends nothing.
pub async fn queryable_round_trip(fixture: &dyn Fixture) {
    let (a, b) = (fixture.open().await, fixture.open().await);
    let _remote = b
        .declare_queryable(
            "test/query/2",
            Box::new(|asked: &str| Some(format!("2 answers {asked}").into_bytes())),
        )
        .expect("queryable");
    let _silent = b
        .declare_queryable("test/query/3", Box::new(|_: &str| None))
        .expect("queryable");
    let _local = a
        .declare_queryable("test/query/1", Box::new(|_: &str| Some(b"1".to_vec())))
        .expect("queryable");
    // Declarations travel in order: once b's token is seen, b's queryables are known.
    let _token = b.declare_token("test/alive/2").expect("token");
    let mut watch = a.watch_liveliness("test/alive/2").expect("watch");
    assert_eq!(
        guarded("b's token", watch.recv()).await,
        Some(alive("test/alive/2", true))
    );
    let mut replies = guarded("replies", a.query("test/query/*", Duration::from_secs(5)))
        .await
        .expect("query");
    replies.sort_by(|x, y| x.key.cmp(&y.key));
    let got: Vec<(&str, &[u8])> = replies
        .iter()
        .map(|r| (r.key.as_str(), r.payload.as_slice()))
        .collect();
    assert_eq!(
        got,
        vec![
            ("test/query/1", b"1".as_slice()),
            ("test/query/2", b"2 answers test/query/*".as_slice()),
        ]
    );
    let none = guarded(
        "no replies",
        a.query("test/nothing/*", Duration::from_secs(5)),
    )
    .await
    .expect("query");
    assert!(none.is_empty());
}

/// Closing a session ends its subscriptions and watches and makes every further call fail.
pub async fn close_ends_everything(fixture: &dyn Fixture) {
    let a = fixture.open().await;
    let mut subscription = a.subscribe("test/data/*").expect("subscribe");
    let mut watch = a.watch_liveliness("test/alive/*").expect("watch");
    let publisher = a
        .declare_publisher("test/data/1", PublishOptions::default())
        .expect("publisher");
    a.close().expect("close");
    assert_eq!(
        guarded("end of subscription", subscription.recv()).await,
        None
    );
    assert_eq!(guarded("end of watch", watch.recv()).await, None);
    assert!(matches!(
        publisher.put(b"late".to_vec()),
        Err(TransportError::Closed)
    ));
    assert!(matches!(
        a.subscribe("test/**"),
        Err(TransportError::Closed)
    ));
    assert!(matches!(
        a.declare_token("test/alive/1"),
        Err(TransportError::Closed)
    ));
    assert!(matches!(
        guarded("query", a.query("test/**", Duration::from_secs(1))).await,
        Err(TransportError::Closed)
    ));
    a.close().expect("closing twice is harmless");
}

/// Dropping a subscription stops delivery to it; dropping a queryable stops its answers.
pub async fn dropping_handles_undeclares(fixture: &dyn Fixture) {
    let (a, b) = (fixture.open().await, fixture.open().await);
    let subscription = a.subscribe("test/data/1").expect("subscribe");
    let publisher = b
        .declare_publisher("test/data/1", PublishOptions::default())
        .expect("publisher");
    assert!(
        guarded("subscriber", publisher.wait_for_subscribers(HANG_GUARD))
            .await
            .expect("status")
    );
    drop(subscription);
    // The publisher learns that no subscriber is left.
    guarded("no subscriber", async {
        while publisher.has_subscribers().expect("status") {
            tokio::time::sleep(Duration::from_millis(2)).await;
        }
    })
    .await;
    let queryable = b
        .declare_queryable("test/query/1", Box::new(|_: &str| Some(vec![1])))
        .expect("queryable");
    drop(queryable);
    let replies = guarded("replies", a.query("test/query/1", Duration::from_secs(2)))
        .await
        .expect("query");
    assert!(replies.is_empty());
}

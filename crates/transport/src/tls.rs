//! TLS with mutual authentication, and the router's per-process access control
//! (docs/SECURITY.md).
//!
//! A **certificate folder** ([`TlsDir`]) holds a certificate authority (`ca.pem`; its key
//! `ca.key` is needed only to sign more certificates) and one certificate and key per process,
//! named by the process's [`Identity`]: `router.pem`/`router.key`, `launcher.*`, `supervisor.*`,
//! `agent-<i>.*`. [`make_certificates`] writes such a folder (`flotilla certs make`, and
//! `flotilla launch --secure` for a throwaway one per run).
//!
//! The certificates' common names are the identities (`agent-3`, `supervisor`, `launcher`,
//! `router`): the router's access control ([`access_control`]) names its subjects by them. The
//! router's certificate may only serve (extended key usage *server*), every other one may only
//! connect (*client*), so no process certificate can pose as the router. The router's certificate
//! also names the hosts clients reach it by (`--router-host`): clients verify it.
//!
//! [`secure_client_config`] and [`secure_router_config`] build the Zenoh configurations:
//! TLS links only, mutual authentication (`enable_mtls` on both sides), the router's access
//! control. Every process stays a client of one router with scouting off: Zenoh peers can bypass
//! a router's access control (upstream issue 2137).

use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use rcgen::{
    BasicConstraints, CertificateParams, CertifiedIssuer, DistinguishedName, DnType,
    ExtendedKeyUsagePurpose, IsCa, KeyPair, KeyUsagePurpose,
};

use crate::TransportError;
use crate::zenoh_transport::{client_config, insert, json_string_array, router_config};

/// The hosts a router certificate names when none are given: this host by loopback.
pub const DEFAULT_ROUTER_HOSTS: [&str; 2] = ["127.0.0.1", "localhost"];

/// How long the certificates [`make_certificates`] writes are valid.
const VALIDITY_DAYS: i64 = 365;

/// Who a certificate belongs to; its common name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Identity {
    /// The Zenoh router (serves only).
    Router,
    /// The launcher's own session (`flotilla launch --router …`).
    Launcher,
    /// The supervisor.
    Supervisor,
    /// Agent i, 1-based.
    Agent(u32),
}

impl fmt::Display for Identity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Identity::Router => f.write_str("router"),
            Identity::Launcher => f.write_str("launcher"),
            Identity::Supervisor => f.write_str("supervisor"),
            Identity::Agent(i) => write!(f, "agent-{i}"),
        }
    }
}

/// What can go wrong with certificates.
#[derive(Debug, thiserror::Error)]
pub enum TlsError {
    /// A certificate could not be made.
    #[error("cannot make the certificate of {identity}")]
    Make {
        /// Whose.
        identity: String,
        /// rcgen's error.
        #[source]
        source: rcgen::Error,
    },
    /// A file of the certificate folder could not be written or read.
    #[error("cannot {action} {path}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A file the identity needs is not in the folder.
    #[error(
        "{path} is missing: {identity} needs ca.pem, {identity}.pem and {identity}.key in its certificate folder (`flotilla certs make` writes them)"
    )]
    Missing {
        /// Whose file.
        identity: String,
        /// The missing file.
        path: PathBuf,
    },
    /// The folder already holds a certificate authority.
    #[error(
        "{0} already holds a certificate authority (ca.pem); choose an empty folder, or delete it to start again"
    )]
    Exists(PathBuf),
    /// The Zenoh configuration could not be built.
    #[error("cannot build the TLS configuration")]
    Config(#[from] TransportError),
}

/// A folder of certificates and keys as [`make_certificates`] writes it.
///
/// ```
/// let dir = transport::tls::TlsDir::new("certs");
/// assert!(dir.certificate(transport::tls::Identity::Agent(2)).ends_with("agent-2.pem"));
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsDir {
    dir: PathBuf,
}

impl TlsDir {
    /// The folder at `dir` (nothing is read yet).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The certificate authority's certificate, which every process trusts.
    pub fn ca(&self) -> PathBuf {
        self.dir.join("ca.pem")
    }

    /// `identity`'s certificate.
    pub fn certificate(&self, identity: Identity) -> PathBuf {
        self.dir.join(format!("{identity}.pem"))
    }

    /// `identity`'s private key (PKCS#8 PEM).
    pub fn key(&self, identity: Identity) -> PathBuf {
        self.dir.join(format!("{identity}.key"))
    }

    /// Checks that the files `identity` needs exist: the CA's certificate, its own certificate
    /// and key.
    pub fn check(&self, identity: Identity) -> Result<(), TlsError> {
        for path in [self.ca(), self.certificate(identity), self.key(identity)] {
            if !path.is_file() {
                return Err(TlsError::Missing {
                    identity: identity.to_string(),
                    path,
                });
            }
        }
        Ok(())
    }
}

/// Writes a new certificate authority into `dir` (created if needed; it must not hold one
/// already) and certificates for the router (naming `router_hosts`, or
/// [`DEFAULT_ROUTER_HOSTS`] when empty), the launcher, the supervisor and agents 1…`agents`.
/// Keys are written readable by their owner only.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("flotilla-doc-certs-{}", std::process::id()));
/// let certs = transport::tls::make_certificates(&dir, 2, &[])?;
/// assert!(certs.key(transport::tls::Identity::Agent(2)).is_file());
/// # std::fs::remove_dir_all(&dir).ok();
/// # Ok::<(), transport::tls::TlsError>(())
/// ```
pub fn make_certificates(
    dir: &Path,
    agents: u32,
    router_hosts: &[String],
) -> Result<TlsDir, TlsError> {
    let tls = TlsDir::new(dir);
    if tls.ca().exists() {
        return Err(TlsError::Exists(dir.to_path_buf()));
    }
    std::fs::create_dir_all(dir).map_err(|source| TlsError::Io {
        action: "create the folder",
        path: dir.to_path_buf(),
        source,
    })?;
    fn make(identity: &str) -> impl FnOnce(rcgen::Error) -> TlsError + '_ {
        move |source| TlsError::Make {
            identity: identity.to_owned(),
            source,
        }
    }
    let ca_key = KeyPair::generate().map_err(make("the certificate authority"))?;
    let mut ca_params = CertificateParams::default();
    ca_params.distinguished_name = common_name("flotilla certificate authority");
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca_params.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    set_validity(&mut ca_params);
    write(&tls.dir.join("ca.key"), &ca_key.serialize_pem(), true)?;
    let ca = CertifiedIssuer::self_signed(ca_params, ca_key)
        .map_err(make("the certificate authority"))?;
    write(&tls.ca(), &ca.pem(), false)?;

    let hosts: Vec<String> = if router_hosts.is_empty() {
        DEFAULT_ROUTER_HOSTS
            .iter()
            .map(|h| (*h).to_owned())
            .collect()
    } else {
        router_hosts.to_vec()
    };
    // An iterator, not a list: memory does not grow with `agents`.
    let identities = [Identity::Router, Identity::Launcher, Identity::Supervisor]
        .into_iter()
        .chain((1..=agents).map(Identity::Agent));
    for identity in identities {
        let name = identity.to_string();
        let sans = if identity == Identity::Router {
            hosts.clone()
        } else {
            Vec::new()
        };
        let mut params = CertificateParams::new(sans).map_err(make(&name))?;
        params.distinguished_name = common_name(&name);
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![if identity == Identity::Router {
            ExtendedKeyUsagePurpose::ServerAuth
        } else {
            ExtendedKeyUsagePurpose::ClientAuth
        }];
        set_validity(&mut params);
        let key = KeyPair::generate().map_err(make(&name))?;
        let certificate = params.signed_by(&key, &ca).map_err(make(&name))?;
        write(&tls.certificate(identity), &certificate.pem(), false)?;
        write(&tls.key(identity), &key.serialize_pem(), true)?;
    }
    Ok(tls)
}

fn common_name(name: &str) -> DistinguishedName {
    let mut dn = DistinguishedName::new();
    dn.push(DnType::CommonName, name);
    dn
}

fn set_validity(params: &mut CertificateParams) {
    let now = rcgen::date_time_ymd(1970, 1, 1)
        + std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
    // A day of slack for clocks that differ between hosts.
    params.not_before = now - time_days(1);
    params.not_after = now + time_days(VALIDITY_DAYS);
}

fn time_days(days: i64) -> Duration {
    Duration::from_secs(days.unsigned_abs() * 86_400)
}

fn write(path: &Path, text: &str, secret: bool) -> Result<(), TlsError> {
    let io = |action, source| TlsError::Io {
        action,
        path: path.to_path_buf(),
        source,
    };
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(if secret { 0o600 } else { 0o644 });
    }
    #[cfg(not(unix))]
    let _ = secret;
    let mut file = options.open(path).map_err(|e| io("create", e))?;
    std::io::Write::write_all(&mut file, text.as_bytes()).map_err(|e| io("write", e))
}

/// Quotes a path for a JSON5 string.
fn json_path(path: &Path) -> String {
    json_string_array(&[path.display().to_string()])
        .trim_start_matches('[')
        .trim_end_matches(']')
        .to_owned()
}

/// The client configuration of [`crate::client_config`] over TLS: it trusts only `tls`'s
/// certificate authority, presents `identity`'s certificate (mutual authentication) and checks
/// that the router's certificate names the host it connects to. The endpoints must be `tls/…`.
///
/// ```no_run
/// use transport::tls::{Identity, TlsDir, secure_client_config};
/// let config = secure_client_config(&["tls/127.0.0.1:7447".into()], &TlsDir::new("certs"), Identity::Agent(1), None)?;
/// # Ok::<(), transport::tls::TlsError>(())
/// ```
pub fn secure_client_config(
    endpoints: &[String],
    tls: &TlsDir,
    identity: Identity,
    connect_timeout: Option<Duration>,
) -> Result<zenoh::Config, TlsError> {
    tls.check(identity)?;
    require_tls_endpoints(endpoints)?;
    let mut config = client_config(endpoints, connect_timeout)?;
    insert(&mut config, "transport/link/protocols", "[\"tls\"]")?;
    insert(
        &mut config,
        "transport/link/tls/root_ca_certificate",
        &json_path(&tls.ca()),
    )?;
    insert(
        &mut config,
        "transport/link/tls/connect_certificate",
        &json_path(&tls.certificate(identity)),
    )?;
    insert(
        &mut config,
        "transport/link/tls/connect_private_key",
        &json_path(&tls.key(identity)),
    )?;
    insert(&mut config, "transport/link/tls/enable_mtls", "true")?;
    insert(
        &mut config,
        "transport/link/tls/verify_name_on_connect",
        "true",
    )?;
    Ok(config)
}

/// The router configuration of [`crate::router_config`] over TLS only: its certificate from
/// `tls`, clients must present a certificate of the same authority, and the access control of
/// [`access_control`] for agents 1…`agents`. The listen endpoints must be `tls/…`.
pub fn secure_router_config(
    listen: &[String],
    tls: &TlsDir,
    agents: u32,
) -> Result<zenoh::Config, TlsError> {
    tls.check(Identity::Router)?;
    require_tls_endpoints(listen)?;
    let mut config = router_config(listen)?;
    insert(&mut config, "transport/link/protocols", "[\"tls\"]")?;
    insert(
        &mut config,
        "transport/link/tls/root_ca_certificate",
        &json_path(&tls.ca()),
    )?;
    insert(
        &mut config,
        "transport/link/tls/listen_certificate",
        &json_path(&tls.certificate(Identity::Router)),
    )?;
    insert(
        &mut config,
        "transport/link/tls/listen_private_key",
        &json_path(&tls.key(Identity::Router)),
    )?;
    insert(&mut config, "transport/link/tls/enable_mtls", "true")?;
    insert(&mut config, "access_control", &access_control(agents))?;
    Ok(config)
}

fn require_tls_endpoints(endpoints: &[String]) -> Result<(), TransportError> {
    match endpoints.iter().find(|e| !e.starts_with("tls/")) {
        Some(endpoint) => Err(TransportError::Config {
            detail: format!(
                "endpoint {endpoint:?} is not a TLS endpoint; secure runs use tls/HOST:PORT only"
            ),
        }),
        None => Ok(()),
    }
}

/// One rule of the access control: `messages` on `keys`, in the direction `flow`.
struct Rule {
    id: String,
    flow: &'static str,
    messages: &'static [&'static str],
    keys: Vec<String>,
}

impl Rule {
    fn json(&self) -> String {
        let messages: Vec<String> = self.messages.iter().map(|m| (*m).to_owned()).collect();
        format!(
            "{{ id: \"{}\", permission: \"allow\", flows: [\"{}\"], messages: {}, key_exprs: {} }}",
            self.id,
            self.flow,
            json_string_array(&messages),
            json_string_array(&self.keys)
        )
    }
}

/// What every process may send into the router: declare subscriptions and watch liveliness.
const LISTEN: &[&str] = &[
    "declare_subscriber",
    "declare_liveliness_subscriber",
    "liveliness_query",
];

/// What the router may forward to every process.
const RECEIVE: &[&str] = &[
    "put",
    "declare_subscriber",
    "declare_queryable",
    "liveliness_token",
    "query",
    "reply",
];

/// The router's `access_control` section (JSON5) for a run of agents 1…`agents`, whatever the
/// run id (keys `flotilla/*/…`, the members' under `flotilla/*/@members/…`, docs/PROTOCOL.md
/// §2). Everything not allowed is denied.
///
/// | subject (certificate common name) | may put on | may declare |
/// |---|---|---|
/// | `agent-i` | `state/i`, `telemetry/i`, `status/i`, `event/i`, `join/i`, `replay/j` (j ≠ i) | token `alive/agent/i`, queryable `query/agent/i` (and reply on it) |
/// | `supervisor` | `status/supervisor`, `command` | token `alive/supervisor`; it may query `query/agent/*` |
/// | `launcher` | `command`, `watch/**` | — |
///
/// Every subject may subscribe to and watch the liveliness of `flotilla/**` and
/// `flotilla/*/@members/**`, and receive what the router forwards there.
///
/// ```
/// let acl = transport::tls::access_control(3);
/// assert!(acl.contains("\"flotilla/*/@members/state/3\"") && acl.contains("\"agent-3\""));
/// ```
pub fn access_control(agents: u32) -> String {
    let keys = |kinds: &[&str], i: u32| -> Vec<String> {
        kinds
            .iter()
            .map(|k| format!("flotilla/*/@members/{k}/{i}"))
            .collect()
    };
    let mut rules = vec![
        Rule {
            id: "listen".into(),
            flow: "ingress",
            messages: LISTEN,
            keys: vec!["flotilla/**".into(), "flotilla/*/@members/**".into()],
        },
        Rule {
            id: "receive".into(),
            flow: "egress",
            messages: RECEIVE,
            keys: vec!["flotilla/**".into(), "flotilla/*/@members/**".into()],
        },
        Rule {
            id: "supervisor-put".into(),
            flow: "ingress",
            messages: &["put"],
            keys: vec![
                "flotilla/*/@members/status/supervisor".into(),
                "flotilla/*/@members/command".into(),
            ],
        },
        Rule {
            id: "supervisor-token".into(),
            flow: "ingress",
            messages: &["liveliness_token"],
            keys: vec!["flotilla/*/alive/supervisor".into()],
        },
        Rule {
            id: "supervisor-query".into(),
            flow: "ingress",
            messages: &["query"],
            keys: vec!["flotilla/*/@members/query/agent/*".into()],
        },
        Rule {
            id: "launcher-put".into(),
            flow: "ingress",
            messages: &["put"],
            keys: vec![
                "flotilla/*/@members/command".into(),
                "flotilla/*/watch/**".into(),
            ],
        },
    ];
    let mut subjects = vec![
        "{ id: \"supervisor\", cert_common_names: [\"supervisor\"] }".to_owned(),
        "{ id: \"launcher\", cert_common_names: [\"launcher\"] }".to_owned(),
    ];
    let mut policies = vec![
        "{ rules: [\"supervisor-put\", \"supervisor-token\", \"supervisor-query\"], subjects: [\"supervisor\"] }".to_owned(),
        "{ rules: [\"launcher-put\"], subjects: [\"launcher\"] }".to_owned(),
    ];
    let mut everyone = vec!["\"supervisor\"".to_owned(), "\"launcher\"".to_owned()];
    for i in 1..=agents {
        let mut put = keys(&["state", "telemetry", "status", "event", "join"], i);
        put.extend(
            (1..=agents)
                .filter(|&j| j != i)
                .map(|j| format!("flotilla/*/@members/replay/{j}")),
        );
        rules.push(Rule {
            id: format!("agent-{i}-put"),
            flow: "ingress",
            messages: &["put"],
            keys: put,
        });
        rules.push(Rule {
            id: format!("agent-{i}-token"),
            flow: "ingress",
            messages: &["liveliness_token"],
            keys: vec![format!("flotilla/*/alive/agent/{i}")],
        });
        rules.push(Rule {
            id: format!("agent-{i}-queryable"),
            flow: "ingress",
            messages: &["declare_queryable", "reply"],
            keys: vec![format!("flotilla/*/@members/query/agent/{i}")],
        });
        subjects.push(format!(
            "{{ id: \"agent-{i}\", cert_common_names: [\"agent-{i}\"] }}"
        ));
        policies.push(format!(
            "{{ rules: [\"agent-{i}-put\", \"agent-{i}-token\", \"agent-{i}-queryable\"], subjects: [\"agent-{i}\"] }}"
        ));
        everyone.push(format!("\"agent-{i}\""));
    }
    policies.push(format!(
        "{{ rules: [\"listen\", \"receive\"], subjects: [{}] }}",
        everyone.join(", ")
    ));
    let rules: Vec<String> = rules.iter().map(Rule::json).collect();
    format!(
        "{{ enabled: true, default_permission: \"deny\", rules: [{}], subjects: [{}], policies: [{}] }}",
        rules.join(", "),
        subjects.join(", "),
        policies.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PublishOptions, Transport, ZenohTransport, open_secure_router};

    const GUARD: Duration = Duration::from_secs(30);

    fn temp_dir(name: &str) -> PathBuf {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        std::env::temp_dir().join(format!(
            "flotilla-tls-{name}-{}-{nanos:08x}",
            std::process::id()
        ))
    }

    /// Removes a folder when dropped.
    struct Cleanup(PathBuf);
    impl Drop for Cleanup {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    async fn client(endpoint: &str, certs: &TlsDir, who: Identity) -> ZenohTransport {
        let config = secure_client_config(&[endpoint.to_owned()], certs, who, Some(GUARD))
            .expect("client config");
        ZenohTransport::open(config)
            .await
            .expect("a client with a certificate of the CA connects")
    }

    #[test]
    fn a_folder_with_a_ca_is_not_overwritten_and_missing_files_are_named() {
        let dir = temp_dir("exists");
        let _cleanup = Cleanup(dir.clone());
        let certs = make_certificates(&dir, 1, &[]).expect("certificates");
        assert!(matches!(
            make_certificates(&dir, 1, &[]),
            Err(TlsError::Exists(_))
        ));
        certs
            .check(Identity::Agent(1))
            .expect("agent 1 has its files");
        let missing = certs.check(Identity::Agent(2)).expect_err("no agent 2");
        assert!(missing.to_string().contains("agent-2.pem"), "{missing}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(certs.key(Identity::Agent(1)))
                .expect("key")
                .permissions()
                .mode();
            assert_eq!(mode & 0o077, 0, "keys are private");
        }
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn each_certificate_puts_only_on_its_own_keys_and_declares_only_its_own_token() {
        let dir = temp_dir("acl");
        let _cleanup = Cleanup(dir.clone());
        let certs = make_certificates(&dir, 3, &[]).expect("certificates");
        let (router, endpoint) = open_secure_router(&[], &certs, 3).await.expect("router");
        let listener = client(&endpoint, &certs, Identity::Agent(1)).await;
        let intruder = client(&endpoint, &certs, Identity::Agent(2)).await;
        let mut states = listener
            .subscribe("flotilla/r/@members/state/*")
            .expect("subscribe");
        let mut alive = listener
            .watch_liveliness("flotilla/r/alive/**")
            .expect("watch");
        let forged = intruder
            .declare_publisher("flotilla/r/@members/state/3", PublishOptions::default())
            .expect("publisher");
        let own = intruder
            .declare_publisher("flotilla/r/@members/state/2", PublishOptions::default())
            .expect("publisher");
        assert!(own.wait_for_subscribers(GUARD).await.expect("matching"));
        // A forged token first, then the agent's own: only the own one may be seen.
        let _forged_token = intruder
            .declare_token("flotilla/r/alive/agent/3")
            .expect("token");
        let _own_token = intruder
            .declare_token("flotilla/r/alive/agent/2")
            .expect("token");
        let seen = tokio::time::timeout(GUARD, alive.recv())
            .await
            .expect("a token in time")
            .expect("open");
        assert_eq!(seen.key, "flotilla/r/alive/agent/2");
        // Same session, same link: the forged put would arrive before the allowed one.
        for _ in 0..3 {
            forged.put(b"forged".to_vec()).expect("put");
        }
        own.put(b"own".to_vec()).expect("put");
        let first = tokio::time::timeout(GUARD, states.recv())
            .await
            .expect("a state in time")
            .expect("open");
        assert_eq!(
            (first.key.as_str(), first.payload.as_slice()),
            ("flotilla/r/@members/state/2", &b"own"[..])
        );
        assert!(states.try_recv().is_none());
        listener.close().expect("close");
        intruder.close().expect("close");
        router.close().expect("close");
    }

    #[tokio::test(flavor = "multi_thread")]
    async fn clients_without_a_certificate_of_the_ca_cannot_connect() {
        let dir = temp_dir("strangers");
        let _cleanup = Cleanup(dir.clone());
        let certs = make_certificates(&dir.join("run"), 1, &[]).expect("certificates");
        let other = make_certificates(&dir.join("other"), 1, &[]).expect("another CA");
        let (router, endpoint) = open_secure_router(&[], &certs, 1).await.expect("router");
        let quick = Some(Duration::from_secs(2));
        // A certificate of another authority (trusting the run's, so only the client side fails).
        std::fs::copy(certs.ca(), other.ca()).expect("trust the run's CA");
        let config = secure_client_config(
            std::slice::from_ref(&endpoint),
            &other,
            Identity::Agent(1),
            quick,
        )
        .expect("config");
        assert!(
            ZenohTransport::open(config).await.is_err(),
            "a foreign certificate connected"
        );
        // TLS without a client certificate.
        let mut config = client_config(std::slice::from_ref(&endpoint), quick).expect("config");
        insert(
            &mut config,
            "transport/link/tls/root_ca_certificate",
            &json_path(&certs.ca()),
        )
        .expect("ca");
        assert!(
            ZenohTransport::open(config).await.is_err(),
            "a client without a certificate connected"
        );
        // Plain TCP to the TLS port.
        let plain = endpoint.replacen("tls/", "tcp/", 1);
        let config = client_config(&[plain], quick).expect("config");
        assert!(
            ZenohTransport::open(config).await.is_err(),
            "a plain TCP client connected"
        );
        // The right certificate does connect.
        client(&endpoint, &certs, Identity::Agent(1))
            .await
            .close()
            .expect("close");
        router.close().expect("close");
    }
}

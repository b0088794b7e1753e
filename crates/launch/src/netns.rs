//! `flotilla launch --netns`: every agent process in a network namespace of its own, joined to
//! the launcher's by a veth pair, so that a `partition` fault can cut an agent's link for real
//! (docs/PROTOCOL.md §9.13).
//!
//! In the launcher's namespace a bridge holds the router's address, `10.X.0.1/16`, X the first
//! of 213…228 that no address of that namespace uses yet; agent i's namespace
//! (`flt-<launcher pid in hex>-<i>`) holds its end of its veth pair, `flt0`, with the address
//! [`AgentNetworks::agent_address`], and the other end is on the bridge. The embedded router
//! listens on TCP (TLS with `--secure`) on the bridge's address only; the supervisor connects
//! there from the launcher's namespace, each agent over its own veth. A partition sets the
//! agent's end of its veth down, the heal sets it up again: meanwhile nothing reaches the agent
//! or leaves it, and its TCP connection to the router, never closed, carries on when the link is
//! back (or the lease ends it, §9.11).
//!
//! The namespaces and links are made and deleted with iproute2's `ip` command (`ip -batch`): no well-kept Rust crate both creates named network namespaces (a bind mount under
//! `/run/netns`, which `ip netns exec` then enters) and manages veths without running code in
//! a forked child of this multi-threaded process. Needs root (CAP_NET_ADMIN and CAP_SYS_ADMIN).
//! Everything made is deleted when [`AgentNetworks`] is dropped, however the run ended; the
//! children are killed before (`crate::launch`).
//!
//! The layout itself, namespaces around one bridge, is a [`Star`]: the agents' networks are one
//! whose bridge is in the launcher's namespace; the end-to-end tests' private Slurm cluster is
//! one whose bridge is in a namespace of its own (the controller's), a node on each spoke.

use std::io::Write;
use std::net::Ipv4Addr;
use std::process::{Command, Stdio};

use wire::AgentId;

use crate::error::LaunchError;

/// The second octet of the first /16 the networks may use; up to [`SUBNETS`] are tried.
const FIRST_SUBNET: u8 = 213;
/// How many /16 subnets are tried.
const SUBNETS: u8 = 16;
/// The name of an agent's end of its veth pair, in its namespace.
pub const AGENT_LINK: &str = "flt0";

/// The namespaces, veths and bridge of one launch (module doc).
#[derive(Debug)]
pub struct AgentNetworks {
    star: Star,
    agents: Vec<AgentId>,
}

/// Runs `ip` with `args`; its stderr in the error.
fn ip(args: &[&str]) -> Result<String, String> {
    let output = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run `ip` (iproute2): {e}"))?;
    if output.status.success() {
        Ok(String::from_utf8_lossy(&output.stdout).into_owned())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr).trim()
        ))
    }
}

/// Runs `lines` as one `ip -batch -` (with `-force`: every line is tried, the first failure
/// reported), in network namespace `namespace` if given (`ip -n NS`: a batch line cannot name
/// one).
fn ip_batch(namespace: Option<&str>, lines: &[String]) -> Result<(), String> {
    let mut command = Command::new("ip");
    if let Some(namespace) = namespace {
        command.args(["-n", namespace]);
    }
    let mut child = command
        .args(["-force", "-batch", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run `ip` (iproute2): {e}"))?;
    if let Some(mut stdin) = child.stdin.take() {
        stdin
            .write_all((lines.join("\n") + "\n").as_bytes())
            .map_err(|e| format!("cannot write to `ip -batch`: {e}"))?;
    }
    let output = child
        .wait_with_output()
        .map_err(|e| format!("cannot wait for `ip -batch`: {e}"))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&output.stderr).trim().to_owned())
    }
}

/// Network namespaces joined to one hub by veth pairs (a star): the hub's bridge holds
/// `10.X.0.1/16`, X the first of 213…228 that no address of the caller's namespace uses yet;
/// spoke i's namespace (`flt-<tag>-<name>`) holds its end of its veth pair, [`AGENT_LINK`], with
/// the address `10.X.0.(i+2)` ([`Star::address`]), and the other end is on the bridge. The hub
/// is the caller's own namespace ([`Hub::Here`]: `--netns`, the launcher's router on the
/// bridge) or one more namespace the star makes ([`Hub::Own`]: a private cluster whose
/// controller and nodes all live in namespaces of their own). Everything made is deleted on
/// drop.
#[derive(Debug)]
pub struct Star {
    tag: String,
    subnet: u8,
    hub: Hub,
    spokes: Vec<String>,
}

/// Where a [`Star`]'s bridge is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hub {
    /// In the caller's network namespace.
    Here,
    /// In a namespace of its own, `flt-<tag>-hub`, made and deleted with the star.
    Own,
}

impl Star {
    /// Makes the star of `spokes` (names: namespaces `flt-<tag>-<name>`, host ends
    /// `f<tag>h<name>`, bridge `f<tag>br`, each at most 15 bytes). On a failure whatever was
    /// made is deleted.
    pub fn create(tag: &str, hub: Hub, spokes: &[String]) -> Result<Self, LaunchError> {
        let failed = |reason: String| LaunchError::Netns { reason };
        let used = ip(&["-o", "-4", "addr", "show"]).map_err(failed)?;
        let subnet = (FIRST_SUBNET..FIRST_SUBNET + SUBNETS)
            .find(|x| !used.contains(&format!(" 10.{x}.")))
            .ok_or_else(|| {
                failed(format!(
                    "every subnet from 10.{FIRST_SUBNET}.0.0/16 to 10.{}.0.0/16 is in use here",
                    FIRST_SUBNET + SUBNETS - 1
                ))
            })?;
        let star = Self {
            tag: tag.to_owned(),
            subnet,
            hub,
            spokes: spokes.to_vec(),
        };
        // Dropped on failure: what was made is deleted.
        let mut namespaces: Vec<String> = star
            .spokes
            .iter()
            .map(|s| format!("netns add {}", star.namespace(s)))
            .collect();
        if let Some(hub) = star.hub_namespace() {
            namespaces.push(format!("netns add {hub}"));
        }
        ip_batch(None, &namespaces).map_err(failed)?;
        let bridge = star.bridge();
        let mut lines = vec![
            format!("link add {bridge} type bridge"),
            format!("addr add {}/16 dev {bridge}", star.hub_address()),
            format!("link set {bridge} up"),
        ];
        if star.hub == Hub::Own {
            lines.push("link set lo up".to_owned());
        }
        for spoke in &star.spokes {
            let ns = star.namespace(spoke);
            let host = star.host_link(spoke);
            lines.extend([
                format!("link add {host} type veth peer name {AGENT_LINK} netns {ns}"),
                format!("link set {host} master {bridge} up"),
            ]);
        }
        ip_batch(star.hub_namespace().as_deref(), &lines).map_err(failed)?;
        for (i, spoke) in star.spokes.iter().enumerate() {
            let inside = [
                format!("addr add {}/16 dev {AGENT_LINK}", star.address_at(i)),
                "link set lo up".to_owned(),
                format!("link set {AGENT_LINK} up"),
            ];
            ip_batch(Some(&star.namespace(spoke)), &inside).map_err(failed)?;
        }
        tracing::info!(
            "made {} network namespaces (flt-{}-*) on the bridge {bridge} at {}/16",
            star.spokes.len(),
            star.tag,
            star.hub_address()
        );
        Ok(star)
    }

    /// The hub's address, on the bridge.
    pub fn hub_address(&self) -> Ipv4Addr {
        Ipv4Addr::new(10, self.subnet, 0, 1)
    }

    /// The hub's own namespace ([`Hub::Own`]).
    pub fn hub_namespace(&self) -> Option<String> {
        (self.hub == Hub::Own).then(|| format!("flt-{}-hub", self.tag))
    }

    /// The address of the `i`-th spoke (0-based), in its namespace.
    fn address_at(&self, i: usize) -> Ipv4Addr {
        let n = i + 2;
        Ipv4Addr::new(10, self.subnet, (n >> 8) as u8, (n & 0xff) as u8)
    }

    /// Spoke `spoke`'s address, in its namespace.
    pub fn address(&self, spoke: &str) -> Option<Ipv4Addr> {
        let i = self.spokes.iter().position(|s| s == spoke)?;
        Some(self.address_at(i))
    }

    /// Spoke `spoke`'s namespace.
    pub fn namespace(&self, spoke: &str) -> String {
        format!("flt-{}-{spoke}", self.tag)
    }

    fn bridge(&self) -> String {
        format!("f{}br", self.tag)
    }

    fn host_link(&self, spoke: &str) -> String {
        format!("f{}h{spoke}", self.tag)
    }

    /// Cuts (`up = false`) or heals spoke `spoke`'s link.
    pub fn set_link(&self, spoke: &str, up: bool) -> Result<(), LaunchError> {
        let state = if up { "up" } else { "down" };
        ip(&[
            "-n",
            &self.namespace(spoke),
            "link",
            "set",
            AGENT_LINK,
            state,
        ])
        .map(|_| ())
        .map_err(|reason| LaunchError::Netns { reason })
    }
}

impl Drop for Star {
    /// Deletes the namespaces (their veths go with them) and the bridge.
    fn drop(&mut self) {
        let mut lines: Vec<String> = self
            .spokes
            .iter()
            .map(|s| format!("netns del {}", self.namespace(s)))
            .collect();
        match self.hub_namespace() {
            Some(hub) => lines.push(format!("netns del {hub}")),
            None => lines.push(format!("link del {}", self.bridge())),
        }
        match ip_batch(None, &lines) {
            Ok(()) => tracing::info!("deleted the network namespaces flt-{}-*", self.tag),
            Err(e) => tracing::warn!("deleting the network namespaces flt-{}-*: {e}", self.tag),
        }
    }
}

impl AgentNetworks {
    /// Makes a namespace for each of `agents`, their veths and the bridge in this namespace
    /// ([`Star`], spoke i agent i). On a failure whatever was made is deleted.
    pub fn create(agents: &[AgentId]) -> Result<Self, LaunchError> {
        let spokes: Vec<String> = agents.iter().map(AgentId::to_string).collect();
        let star = Star::create(&format!("{:x}", std::process::id()), Hub::Here, &spokes)?;
        Ok(Self {
            star,
            agents: agents.to_vec(),
        })
    }

    /// The router's address, on the bridge.
    pub fn router_address(&self) -> Ipv4Addr {
        self.star.hub_address()
    }

    /// Agent `agent`'s address, in its namespace.
    pub fn agent_address(&self, agent: AgentId) -> Option<Ipv4Addr> {
        self.star.address(&agent.to_string())
    }

    /// Agent `agent`'s namespace.
    pub fn namespace(&self, agent: AgentId) -> String {
        self.star.namespace(&agent.to_string())
    }

    /// The command that runs `program args…` in `agent`'s namespace: `ip netns exec NS`, which
    /// enters it and then executes the program (same process, same PID).
    pub fn wrapper(&self, agent: AgentId) -> Option<Vec<String>> {
        self.agents.contains(&agent).then(|| {
            ["ip", "netns", "exec"]
                .iter()
                .map(|s| (*s).to_owned())
                .chain([self.namespace(agent)])
                .collect()
        })
    }

    /// Cuts (`up = false`) or heals agent `agent`'s link.
    pub fn set_link(&self, agent: AgentId, up: bool) -> Result<(), LaunchError> {
        self.star.set_link(&agent.to_string(), up)
    }
}

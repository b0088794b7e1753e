//! Argument types several subcommands share: what every process of a run is given, durations
//! in seconds and agent counts, each refusing what is out of range with the range named.

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// What every agent and supervisor process needs.
#[derive(Debug, clap::Args)]
pub struct ProcessArgs {
    /// The (resolved) scenario file every process of the run reads.
    #[arg(long)]
    pub scenario: PathBuf,
    /// The run id, shared by every process of the run.
    #[arg(long)]
    pub run_id: String,
    /// Zenoh router endpoint(s), e.g. tcp/127.0.0.1:7447.
    #[arg(long = "router", required_unless_present_any = ["zenoh_config", "node_socket_dir"])]
    pub router: Vec<String>,
    /// In a Slurm step (`flotilla launch --slurm`): connect to this node's router, at
    /// <DIR>/<SLURMD_NODENAME>/zenoh.sock, instead of --router.
    #[arg(long, value_name = "DIR", conflicts_with = "router")]
    pub node_socket_dir: Option<PathBuf>,
    /// A Zenoh JSON5 configuration file (TLS, access control…).
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Connect over TLS with the certificates of DIR (`flotilla certs make`): ca.pem and this
    /// process's own certificate and key (agent-<i>.pem/.key, supervisor.pem/.key).
    #[arg(long, value_name = "DIR", conflicts_with = "zenoh_config")]
    pub tls_dir: Option<PathBuf>,
    /// The Zenoh link lease in seconds (default: Zenoh's 10): a partitioned process is declared
    /// lost after it. Give the router and every process of a run the same.
    #[arg(long, value_name = "SECS", value_parser = Seconds::parse)]
    pub lease: Option<Seconds>,
    /// Exit when stdin closes (the launcher keeps a pipe open; its death closes it).
    #[arg(long)]
    pub exit_with_parent: bool,
}

impl ProcessArgs {
    /// The router endpoints to connect to: `--router`, or this node's router
    /// (`--node-socket-dir`).
    pub fn routers(&self) -> Result<Vec<String>, crate::exit::Failure> {
        use crate::exit::UsageContext;
        match &self.node_socket_dir {
            Some(dir) => {
                let socket = launch::slurm::node_socket(dir).or_usage()?;
                Ok(vec![format!("unixsock-stream/{}", socket.display())])
            }
            None => Ok(self.router.clone()),
        }
    }
}

/// A duration given in seconds on the command line (`--lease`, `--external-timeout`): a
/// number from [`Seconds::MIN`] to [`Seconds::MAX`] (0.1 s to a day). The bounds keep every
/// use representable: a `Duration`, an `Instant` deadline, Zenoh's lease in milliseconds. A
/// value outside them is a usage error (exit 2) that names the range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seconds(Duration);

impl Seconds {
    /// The shortest accepted: 0.1 s (a shorter Zenoh lease declares busy processes lost).
    pub const MIN: Duration = Duration::from_millis(100);
    /// The longest accepted: a day.
    pub const MAX: Duration = Duration::from_secs(86_400);

    /// `duration` if it is within [`Seconds::MIN`]…[`Seconds::MAX`].
    pub fn new(duration: Duration) -> Option<Self> {
        (Self::MIN..=Self::MAX)
            .contains(&duration)
            .then_some(Self(duration))
    }

    /// `duration` brought into the range (for defaults, which a test keeps inside it).
    pub fn clamped(duration: Duration) -> Self {
        Self(duration.clamp(Self::MIN, Self::MAX))
    }

    /// Parses a number of seconds (`2`, `0.5`, `1e3`), as clap's `value_parser`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (min, max) = (Self::MIN.as_secs_f64(), Self::MAX.as_secs_f64());
        let outside = || format!("{text} s is outside {min} s … {max} s");
        let secs: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("{text:?} is not a number of seconds"))?;
        // Compared as numbers first: NaN, infinities and 1e30 never reach `Duration`.
        if !(min..=max).contains(&secs) {
            return Err(outside());
        }
        Self::new(Duration::from_secs_f64(secs)).ok_or_else(outside)
    }

    /// The duration.
    pub fn get(self) -> Duration {
        self.0
    }
}

impl fmt::Display for Seconds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0.as_secs_f64())
    }
}

/// Parses an agent id or a number of agents: a whole number in 1…`scenario::MAX_AGENTS`,
/// refused above it before anything of that size is made.
pub fn agent_count(text: &str) -> Result<u32, String> {
    let max = scenario::MAX_AGENTS;
    let digits = text.trim();
    // Digits only, so that a number too large for any integer type is still "outside".
    let n = (!digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
        .then(|| {
            digits
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=max).contains(n))
        })
        .flatten()
        .and_then(|n| u32::try_from(n).ok());
    n.ok_or_else(|| {
        format!(
            "{text:?} is not a whole number in 1…{max} (scenario::MAX_AGENTS, the most agents a scenario may have)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_within_the_range_parse_and_others_name_it() {
        assert_eq!(
            Seconds::parse("2.5").map(Seconds::get),
            Ok(Duration::from_millis(2500))
        );
        assert_eq!(Seconds::parse("0.1").map(Seconds::get), Ok(Seconds::MIN));
        assert_eq!(Seconds::parse("86400").map(Seconds::get), Ok(Seconds::MAX));
        for bad in ["1e30", "86400.5", "0.09", "-1", "NaN", "inf"] {
            let message = Seconds::parse(bad).expect_err(bad);
            assert!(message.contains("0.1 s … 86400 s"), "{bad}: {message}");
        }
        assert!(Seconds::parse("ten").unwrap_err().contains("not a number"));
    }

    #[test]
    fn a_printed_duration_parses_back_to_itself() {
        // `launch` hands its children `--lease` as it prints it.
        for ms in [100, 1234, 10_000, 86_400_000] {
            let s = Seconds::new(Duration::from_millis(ms)).expect("in range");
            assert_eq!(Seconds::parse(&s.to_string()), Ok(s));
        }
    }

    #[test]
    fn the_external_agents_default_wait_is_within_the_range() {
        let default = launch::DEFAULT_EXTERNAL_TIMEOUT;
        assert_eq!(Seconds::new(default).map(Seconds::get), Some(default));
        assert_eq!(Seconds::clamped(default).get(), default);
    }

    #[test]
    fn agent_counts_above_the_maximum_are_refused_with_it_named() {
        let max = scenario::MAX_AGENTS;
        assert_eq!(agent_count("1"), Ok(1));
        assert_eq!(agent_count(&max.to_string()), Ok(max as u32));
        for bad in [
            (max + 1).to_string(),
            "4294967295".into(),
            "99999999999999999999".into(),
            "0".into(),
            "-1".into(),
            "x".into(),
        ] {
            let message = agent_count(&bad).expect_err(&bad);
            assert!(message.contains(&format!("1…{max}")), "{bad}: {message}");
        }
    }
}

//! `flotilla certs make DIR --agents N`: a certificate authority and one certificate per
//! process, for secure multi-host runs (docs/SECURITY.md).

use std::path::PathBuf;

use anyhow::Context;

use crate::exit::{Failure, Outcome, RuntimeContext};
use crate::out::say;

/// `flotilla certs …`.
#[derive(Debug, clap::Subcommand)]
pub enum CertsCommand {
    /// Write a new certificate authority and certificates for the router, the launcher, the
    /// supervisor and agents 1…N into DIR.
    Make {
        /// The folder to write (created; it must not hold a certificate authority yet).
        dir: PathBuf,
        /// How many agents the runs have (at most `scenario::MAX_AGENTS`).
        #[arg(long, value_parser = crate::args::agent_count)]
        agents: u32,
        /// A name or address clients reach the router by (repeatable; its certificate must
        /// name it). Default: 127.0.0.1 and localhost.
        #[arg(long = "router-host", value_name = "HOST")]
        router_hosts: Vec<String>,
    },
}

/// Runs a `certs` subcommand.
pub fn run(command: &CertsCommand) -> Result<Outcome, Failure> {
    match command {
        CertsCommand::Make {
            dir,
            agents,
            router_hosts,
        } => {
            let certs = transport::tls::make_certificates(dir, *agents, router_hosts)
                .with_context(|| format!("cannot make certificates in {}", dir.display()))
                .or_runtime()?;
            let hosts = if router_hosts.is_empty() {
                transport::tls::DEFAULT_ROUTER_HOSTS.join(", ")
            } else {
                router_hosts.join(", ")
            };
            say!(
                "wrote a certificate authority and certificates for router ({hosts}), launcher, supervisor and agent-1 … agent-{agents} into {}",
                certs.path().display()
            )?;
            say!(
                "give each host ca.pem and its own NAME.pem and NAME.key; keep ca.key off the hosts (it signs new certificates)"
            )?;
            Ok(Outcome::Done)
        }
    }
}

//! The runs `flotilla bench` times: a `flotilla launch` of a generated scenario, and the
//! bare-Zenoh baseline (a `flotilla router` and N `flotilla bench-peer` processes).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::Value;

use super::procs::{Footprint, ROUTINE_SAMPLING, Sampler, Watch, children_cpu_seconds, reap};

/// What a `flotilla launch` of one scenario measured.
#[derive(Debug, Clone)]
pub struct Launched {
    /// Its `summary.json`.
    pub summary: Value,
    /// Its agent processes.
    pub agents: Footprint,
    /// CPU seconds of the launcher, its router and every child.
    pub cpu_s: f64,
    /// Wall seconds from spawning `flotilla launch` to its exit.
    pub elapsed_s: f64,
}

impl Launched {
    /// A number of `summary.json` by its path of keys.
    pub fn number(&self, path: &[&str]) -> Option<f64> {
        path.iter()
            .try_fold(&self.summary, |v, k| v.get(k))
            .and_then(Value::as_f64)
    }
}

/// Runs `flotilla launch` on `scenario` (TOML text; `None`: the built-in default) in `dir/name`,
/// sampling its agents every `sampling`.
pub fn launch(
    dir: &Path,
    name: &str,
    scenario: Option<&str>,
    sampling: Duration,
) -> anyhow::Result<Launched> {
    let exe = std::env::current_exe().context("cannot find the flotilla binary")?;
    let out = dir.join(name);
    let mut command = Command::new(exe);
    command.arg("launch");
    if let Some(text) = scenario {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, text).with_context(|| format!("cannot write {}", file.display()))?;
        command.arg(file);
    }
    let log = dir.join(format!("{name}.log"));
    let log_file =
        std::fs::File::create(&log).with_context(|| format!("cannot write {}", log.display()))?;
    command
        .arg("--out")
        .arg(&out)
        .args(["--progress", "none"])
        .stdin(Stdio::null())
        .stdout(log_file.try_clone()?)
        .stderr(log_file);
    let cpu_before = children_cpu_seconds()?;
    let started = Instant::now();
    let mut child = command.spawn().context("cannot start flotilla launch")?;
    let sampler = Sampler::start(
        Watch::ChildrenRunning {
            parent: child.id(),
            subcommand: "agent".into(),
        },
        sampling,
    );
    let status = child.wait().context("cannot wait for flotilla launch")?;
    let elapsed_s = started.elapsed().as_secs_f64();
    let agents = sampler.finish();
    let cpu_s = children_cpu_seconds()? - cpu_before;
    if !matches!(status.code(), Some(0 | 1)) {
        bail!(
            "flotilla launch of {name} failed ({status}); its output is in {}",
            log.display()
        );
    }
    let summary_path = out.join("summary.json");
    let text = std::fs::read_to_string(&summary_path)
        .with_context(|| format!("cannot read {}", summary_path.display()))?;
    Ok(Launched {
        summary: serde_json::from_str(&text)
            .with_context(|| format!("{} is not JSON", summary_path.display()))?,
        agents,
        cpu_s,
        elapsed_s,
    })
}

/// One baseline ring: its size, rounds, payload and pace.
#[derive(Debug, Clone, Copy)]
pub struct BaselineRing {
    pub agents: u32,
    pub rounds: u64,
    pub payload_bytes: usize,
    /// Wall pace: a publication every this many milliseconds; `None`: stepped.
    pub period_ms: Option<f64>,
}

/// What the baseline measured.
#[derive(Debug, Clone, Copy)]
pub struct Baseline {
    /// Rounds per wall second of the slowest peer.
    pub rounds_per_s: f64,
    /// Wall seconds outside the rounds: from spawning the first peer to the last one's exit,
    /// less the slowest peer's rounds (start-up and teardown).
    pub start_s: f64,
    /// The peer processes.
    pub peers: Footprint,
    /// CPU seconds of the router and every peer.
    pub cpu_s: f64,
    /// Wall seconds from starting the router to its exit.
    pub elapsed_s: f64,
}

/// Runs the baseline ring, logging into `dir`.
pub fn baseline(dir: &Path, ring: BaselineRing) -> anyhow::Result<Baseline> {
    let exe = std::env::current_exe().context("cannot find the flotilla binary")?;
    let cpu_before = children_cpu_seconds()?;
    let started = Instant::now();
    // As the embedded router of `flotilla launch`: a Unix socket in a private folder (0700), a
    // short path whatever `dir`'s length.
    let private = tempfile::Builder::new()
        .prefix("flotilla-bench-")
        .tempdir()
        .context("cannot make a private folder for the baseline's socket")?;
    let socket = transport::router::local_socket_endpoint(private.path())
        .context("the temporary folder's path is too long for a socket address")?;
    let mut router = Command::new(&exe)
        .args(["router", "--listen", &socket])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .context("cannot start flotilla router")?;
    let endpoint = match router_endpoint(&mut router) {
        Ok(endpoint) => endpoint,
        Err(e) => {
            reap(&mut router);
            return Err(e);
        }
    };
    let result = peers(&exe, dir, &endpoint, ring);
    reap(&mut router);
    // Killed, the router leaves its socket (and Zenoh's lock file beside it) behind.
    if let Some(path) = transport::router::socket_path(&socket) {
        let _ = std::fs::remove_file(path);
        let mut lock = path.as_os_str().to_owned();
        lock.push(".lock");
        let _ = std::fs::remove_file(lock);
    }
    let (rounds_per_s, start_s, peers) = result?;
    Ok(Baseline {
        rounds_per_s,
        start_s,
        peers,
        cpu_s: children_cpu_seconds()? - cpu_before,
        elapsed_s: started.elapsed().as_secs_f64(),
    })
}

fn router_endpoint(router: &mut std::process::Child) -> anyhow::Result<String> {
    let stdout = router.stdout.take().context("the router's stdout")?;
    let mut lines = BufReader::new(stdout).lines();
    let line = lines
        .next()
        .context("flotilla router exited before saying where it listens")??;
    let endpoint = line
        .strip_prefix("flotilla router listening on ")
        .and_then(|rest| rest.split(", ").next())
        .with_context(|| format!("unexpected first line from flotilla router: {line:?}"))?;
    // The rest of its output is not needed; keep draining it so that it never blocks.
    std::thread::spawn(move || lines.for_each(drop));
    Ok(endpoint.to_owned())
}

fn peers(
    exe: &Path,
    dir: &Path,
    endpoint: &str,
    ring: BaselineRing,
) -> anyhow::Result<(f64, f64, Footprint)> {
    let spawned = Instant::now();
    let mut children = Vec::new();
    for id in 1..=ring.agents {
        let mut command = Command::new(exe);
        command
            .arg("bench-peer")
            .args(["--router", endpoint])
            .args(["--id", &id.to_string()])
            .args(["--agents", &ring.agents.to_string()])
            .args(["--rounds", &ring.rounds.to_string()])
            .args(["--payload-bytes", &ring.payload_bytes.to_string()])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::from(std::fs::File::create(
                dir.join(format!("peer-{id}.log")),
            )?));
        if let Some(ms) = ring.period_ms {
            command.args(["--period-ms", &ms.to_string()]);
        }
        match command.spawn() {
            Ok(child) => children.push(child),
            Err(e) => {
                children.iter_mut().for_each(reap);
                return Err(e).context("cannot start a bench peer");
            }
        }
    }
    let sampler = Sampler::start(
        Watch::Pids(children.iter().map(|c| c.id()).collect()),
        ROUTINE_SAMPLING,
    );
    let mut slowest_run = 0.0f64;
    let mut failure = None;
    for child in &mut children {
        let output = child.stdout.take().map(|s| {
            let mut line = String::new();
            let _ = BufReader::new(s).read_line(&mut line);
            line
        });
        let status = child.wait();
        let report: Option<Value> = output.and_then(|l| serde_json::from_str(&l).ok());
        match (status, report) {
            (Ok(s), Some(r)) if s.success() => {
                slowest_run = slowest_run.max(r["run_s"].as_f64().unwrap_or(f64::NAN));
            }
            (status, _) => failure = Some(format!("a bench peer failed ({status:?})")),
        }
    }
    let footprint = sampler.finish();
    if let Some(failure) = failure {
        bail!("{failure}; the peers' logs are in {}", dir.display());
    }
    let start_s = spawned.elapsed().as_secs_f64() - slowest_run;
    Ok((ring.rounds as f64 / slowest_run, start_s, footprint))
}

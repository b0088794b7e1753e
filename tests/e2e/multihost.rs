//! Runs across real network stacks (docs/PROTOCOL.md §1, §9.11): three Linux network namespaces
//! that the test creates and deletes — `a` with the launcher and its embedded router, `b` and `c`
//! with external agents — joined by two veth pairs, with addresses only on those veth interfaces
//! inside those namespaces (10.91.1.0/24 between a and b, 10.91.2.0/24 between a and c; c reaches
//! the router's 10.91.1.1 through a). The launcher prints the `flotilla agent` command of each
//! external agent; the test runs exactly those commands in the other namespaces, keeps each one's
//! stderr beside the run folder (Zenoh's transport at debug level) and shows them with a failure.
//!
//! Needs root and `ip` (iproute2); elsewhere each test says why it is skipped and passes. Every
//! namespace is deleted, and every process in it killed, when the test ends (however it ends);
//! the tests check that nothing of theirs is left.

use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::support::*;

/// The router's address, on a's side of the a–b link.
const ROUTER_ADDRESS: &str = "10.91.1.1";

/// Tells apart the labs of tests running at once in this process.
static LABS: AtomicU32 = AtomicU32::new(0);

/// The hosts of a lab.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Host {
    /// The launcher and the router.
    A,
    /// External agents behind the a–b link.
    B,
    /// External agents behind the a–c link.
    C,
}

/// Three network namespaces joined by veth pairs; deleted on drop with everything in them.
struct Lab {
    prefix: String,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let output = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("cannot run ip: {e}"))?;
    if output.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&output.stderr).trim()
        ))
    }
}

impl Lab {
    /// Creates the namespaces and links, or says why it cannot and returns `None`.
    fn create() -> Option<Lab> {
        let root = std::fs::read_to_string("/proc/self/status").is_ok_and(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .is_some_and(|l| l.split_whitespace().nth(1) == Some("0"))
        });
        if !root {
            eprintln!("skipped: network namespaces need root (run the tests as root)");
            return None;
        }
        if Command::new("ip").arg("-V").output().is_err() {
            eprintln!("skipped: the `ip` command (iproute2) is not installed");
            return None;
        }
        let prefix = format!(
            "flt{}x{}",
            std::process::id(),
            LABS.fetch_add(1, Ordering::SeqCst)
        );
        let lab = Lab { prefix };
        if let Err(e) = ip(&["netns", "add", &lab.ns(Host::A)]) {
            eprintln!("skipped: cannot create a network namespace here ({e})");
            return None;
        }
        // From here on, `lab` deletes whatever was made if a step fails.
        let (a, b, c) = (lab.ns(Host::A), lab.ns(Host::B), lab.ns(Host::C));
        let steps: Vec<Vec<&str>> = vec![
            vec!["netns", "add", &b],
            vec!["netns", "add", &c],
            vec![
                "link", "add", "veth-b", "netns", &a, "type", "veth", "peer", "name", "veth-a",
                "netns", &b,
            ],
            vec![
                "link", "add", "veth-c", "netns", &a, "type", "veth", "peer", "name", "veth-a",
                "netns", &c,
            ],
            vec!["-n", &a, "addr", "add", "10.91.1.1/24", "dev", "veth-b"],
            vec!["-n", &a, "addr", "add", "10.91.2.1/24", "dev", "veth-c"],
            vec!["-n", &b, "addr", "add", "10.91.1.2/24", "dev", "veth-a"],
            vec!["-n", &c, "addr", "add", "10.91.2.2/24", "dev", "veth-a"],
            vec!["-n", &a, "link", "set", "lo", "up"],
            vec!["-n", &b, "link", "set", "lo", "up"],
            vec!["-n", &c, "link", "set", "lo", "up"],
            vec!["-n", &a, "link", "set", "veth-b", "up"],
            vec!["-n", &a, "link", "set", "veth-c", "up"],
            vec!["-n", &b, "link", "set", "veth-a", "up"],
            vec!["-n", &c, "link", "set", "veth-a", "up"],
            vec!["-n", &c, "route", "add", "10.91.1.0/24", "via", "10.91.2.1"],
        ];
        for step in steps {
            ip(&step).unwrap_or_else(|e| panic!("setting up the lab: {e}"));
        }
        Some(lab)
    }

    fn ns(&self, host: Host) -> String {
        let suffix = match host {
            Host::A => "a",
            Host::B => "b",
            Host::C => "c",
        };
        format!("{}-{suffix}", self.prefix)
    }

    /// `flotilla args…` inside `host`'s namespace.
    fn flotilla(&self, host: Host, args: &[String]) -> Command {
        let mut command = Command::new("ip");
        command
            .args(["netns", "exec", &self.ns(host), flotilla()])
            .args(args)
            // Zenoh's transport at debug: a session opened or closed (and why) is a line.
            .env("FLOTILLA_LOG", "info,zenoh=warn,zenoh_transport=debug")
            .env("NO_COLOR", "1");
        command
    }

    /// Takes `host`'s end of its link to a down or up.
    fn set_link(&self, host: Host, up: bool) {
        let state = if up { "up" } else { "down" };
        ip(&["-n", &self.ns(host), "link", "set", "veth-a", state])
            .unwrap_or_else(|e| panic!("{e}"));
    }

    /// Deletes the lab and checks that none of its namespaces is left.
    fn close(self) {
        let probe = Lab {
            prefix: self.prefix.clone(),
        };
        drop(self);
        let left = probe.left();
        std::mem::forget(probe);
        assert!(left.is_empty(), "namespaces left: {left:?}");
    }

    /// The lab's namespaces that exist now.
    fn left(&self) -> Vec<String> {
        let output = Command::new("ip")
            .args(["netns", "list"])
            .output()
            .expect("ip netns list");
        String::from_utf8_lossy(&output.stdout)
            .lines()
            .filter_map(|l| l.split_whitespace().next())
            .filter(|name| name.starts_with(&format!("{}-", self.prefix)))
            .map(str::to_owned)
            .collect()
    }
}

impl Drop for Lab {
    /// Kills every process left in the namespaces and deletes them (their veths go with them).
    fn drop(&mut self) {
        for host in [Host::A, Host::B, Host::C] {
            let ns = self.ns(host);
            if let Ok(output) = Command::new("ip").args(["netns", "pids", &ns]).output() {
                for pid in String::from_utf8_lossy(&output.stdout).split_whitespace() {
                    let _ = Command::new("kill").args(["-9", pid]).status();
                }
            }
            let _ = ip(&["netns", "del", &ns]);
        }
    }
}

/// Waits for a line containing `needle`, keeping every line read in `seen`.
fn wait_for_line(lines: &mpsc::Receiver<String>, needle: &str, seen: &mut Vec<String>) -> String {
    let started = Instant::now();
    loop {
        let left = HANG_GUARD.saturating_sub(started.elapsed());
        match lines.recv_timeout(left) {
            Ok(line) => {
                seen.push(line.clone());
                if line.contains(needle) {
                    return line;
                }
            }
            Err(e) => panic!(
                "no line with {needle:?} ({e}); so far:\n{}",
                seen.join("\n")
            ),
        }
    }
}

/// Waits until a line containing each of `needles` has been read, in any order.
fn wait_for_every_line(lines: &mpsc::Receiver<String>, needles: &[&str], seen: &mut Vec<String>) {
    let started = Instant::now();
    let mut missing: Vec<&str> = needles.to_vec();
    while !missing.is_empty() {
        let left = HANG_GUARD.saturating_sub(started.elapsed());
        match lines.recv_timeout(left) {
            Ok(line) => {
                missing.retain(|n| !line.contains(n));
                seen.push(line);
            }
            Err(e) => panic!(
                "no line with {missing:?} ({e}); so far:\n{}",
                seen.join("\n")
            ),
        }
    }
}

/// Where external agent `id`'s stderr goes: beside the run folder `out` (whose files are
/// compared with `simulate`'s), in the test's folder that holds it.
fn external_log(out: &Path, id: u32) -> std::path::PathBuf {
    out.with_file_name(format!("external-agent-{id}.log"))
}

/// Every external agent's log, to show with a failure.
fn external_logs(out: &Path) -> String {
    (3..=6)
        .map(|id| {
            let path = external_log(out, id);
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| format!("({e})"));
            format!("--- {}:\n{text}", path.display())
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// A launch in a with `--external 3-6`: agents 1 and 2 are the launcher's, 3 and 4 run in b,
/// 5 and 6 in c, each started with the command the launcher printed.
struct MultiHostRun {
    launcher: Reaped,
    agents: Vec<(u32, Reaped)>,
    stderr: mpsc::Receiver<String>,
    stdout: mpsc::Receiver<String>,
    seen: Vec<String>,
}

impl MultiHostRun {
    fn start(lab: &Lab, scenario: &Path, out: &Path, extra: &[&str]) -> MultiHostRun {
        let mut args: Vec<String> = vec![
            "launch".into(),
            scenario.display().to_string(),
            "--out".into(),
            out.display().to_string(),
            "--listen".into(),
            format!("tcp/{ROUTER_ADDRESS}:0"),
            "--external".into(),
            "3-6".into(),
            "--external-timeout".into(),
            "120".into(),
        ];
        args.extend(extra.iter().map(|s| (*s).to_owned()));
        let mut launcher = lab
            .flotilla(Host::A, &args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start the launcher in namespace a");
        let stdout = lines_of(launcher.stdout.take().expect("piped stdout"));
        let stderr = lines_of(launcher.stderr.take().expect("piped stderr"));
        let launcher = Reaped(launcher);
        // The printed plan: one `flotilla agent …` line per external agent.
        let mut seen = Vec::new();
        wait_for_line(
            &stdout,
            "waiting up to 120 s for the external agents 3, 4, 5, 6",
            &mut seen,
        );
        let mut agents = Vec::new();
        for _ in 3..=6 {
            let line = wait_for_line(&stdout, "flotilla agent", &mut seen);
            let words: Vec<String> = line
                .trim()
                .strip_prefix("flotilla ")
                .expect("a flotilla command")
                .split_whitespace()
                .map(str::to_owned)
                .collect();
            assert!(!line.contains('\''), "test paths need no quoting: {line}");
            assert!(
                line.contains(&format!("--router tcp/{ROUTER_ADDRESS}:"))
                    && !line.contains(&format!("tcp/{ROUTER_ADDRESS}:0 ")),
                "the command names the router's resolved endpoint: {line}"
            );
            let id: u32 = words[2].parse().expect("agent --id N");
            let host = if id <= 4 { Host::B } else { Host::C };
            let log =
                std::fs::File::create(external_log(out, id)).expect("an external agent's log");
            let child = lab
                .flotilla(host, &words)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .expect("start an external agent");
            agents.push((id, Reaped(child)));
        }
        MultiHostRun {
            launcher,
            agents,
            stderr,
            stdout,
            seen,
        }
    }

    /// Waits for the launcher and every external agent to exit; returns the launcher's code.
    fn finish(mut self, out: &Path) -> (i32, Vec<String>) {
        let started = Instant::now();
        let status = loop {
            if let Some(status) = self.launcher.0.try_wait().expect("wait for the launcher") {
                break status;
            }
            assert!(started.elapsed() < HANG_GUARD, "the launch hung");
            std::thread::sleep(Duration::from_millis(20));
        };
        self.seen.extend(self.stderr.try_iter());
        self.seen.extend(self.stdout.try_iter());
        for (id, agent) in &mut self.agents {
            let exit = loop {
                if let Some(status) = agent.0.try_wait().expect("wait for an agent") {
                    break status;
                }
                assert!(
                    started.elapsed() < HANG_GUARD,
                    "external agent {id} still runs after the launch ended\n{}\n--- the launcher:\n{}",
                    external_logs(out),
                    self.seen.join("\n")
                );
                std::thread::sleep(Duration::from_millis(20));
            };
            assert_eq!(
                exit.code(),
                Some(0),
                "external agent {id}: {exit}\n{}",
                external_logs(out)
            );
        }
        assert_no_process_left(out);
        (status.code().expect("an exit code"), self.seen)
    }
}

#[test]
fn a_stepped_run_across_three_network_stacks_equals_simulate() {
    let Some(lab) = Lab::create() else { return };
    let scenario = repo("tests/fixtures/launch-hostile.toml");
    let folder = fresh_dir("multihost-stepped");
    let launched = folder.join("run");
    let simulated = fresh_dir("multihost-stepped-simulate");
    let run = MultiHostRun::start(&lab, &scenario, &launched, &["--progress", "none"]);
    let (code, seen) = run.finish(&launched);
    assert_eq!(code, 0, "{}", seen.join("\n"));
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    lab.close();
}

#[test]
fn a_wall_run_across_three_network_stacks_converges() {
    let Some(lab) = Lab::create() else { return };
    let scenario = repo("scenarios/consensus-ring-wall.toml");
    let folder = fresh_dir("multihost-wall");
    let launched = folder.join("run");
    let run = MultiHostRun::start(&lab, &scenario, &launched, &["--progress", "none"]);
    let (code, seen) = run.finish(&launched);
    assert_eq!(code, 0, "{}", seen.join("\n"));
    let summary = summary(&launched);
    assert_eq!(summary["agents_alive"], 6);
    let disagreement = summary["consensus"]["max_disagreement"]
        .as_f64()
        .expect("max_disagreement");
    assert!(disagreement < 1e-4, "disagreement {disagreement:e}");
    lab.close();
}

/// docs/PROTOCOL.md §9.11, wall mode, every process with a 3 s lease: b's link goes down at the
/// first progress line, the launcher declares agents 3 and 4 lost after the lease, the link stays
/// down for two more progress lines (about 4 s), then comes back. Both sides keep running apart —
/// 3 and 4 (from 6) towards their own agreement, the others (from 0) towards theirs — and
/// reconverge after the heal; events.jsonl records the loss and the rejoin; the run ends with
/// exit code 0 and nothing left.
#[test]
fn a_partition_in_wall_mode_is_declared_healed_and_reconverges() {
    let Some(lab) = Lab::create() else { return };
    let scenario = repo("tests/fixtures/multihost-partition-wall.toml");
    let folder = fresh_dir("multihost-partition");
    let launched = folder.join("run");
    let mut run = MultiHostRun::start(
        &lab,
        &scenario,
        &launched,
        &["--progress", "lines", "--lease", "3"],
    );
    // Mid-run: a few updates done.
    let mut seen = std::mem::take(&mut run.seen);
    wait_for_line(&run.stderr, "every external agent is connected", &mut seen);
    loop {
        let line = wait_for_line(&run.stderr, "launch: tick ", &mut seen);
        let tick: u64 = line
            .split("launch: tick ")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .and_then(|t| t.parse().ok())
            .expect("launch: tick N/M");
        if tick >= 4 {
            break;
        }
    }
    let down = Instant::now();
    lab.set_link(Host::B, false);
    wait_for_every_line(
        &run.stderr,
        &[
            "external agent 3's token vanished",
            "external agent 4's token vanished",
        ],
        &mut seen,
    );
    let lost_after = down.elapsed();
    // Apart for a while: two more progress lines of the launcher's side.
    wait_for_line(&run.stderr, "launch: tick ", &mut seen);
    wait_for_line(&run.stderr, "launch: tick ", &mut seen);
    let up = Instant::now();
    lab.set_link(Host::B, true);
    wait_for_line(&run.stderr, "rejoins the run", &mut seen);
    wait_for_line(&run.stderr, "rejoins the run", &mut seen);
    let back_after = up.elapsed();
    run.seen = seen;
    let (code, seen) = run.finish(&launched);
    assert_eq!(code, 0, "{}", seen.join("\n"));

    let events = events(&launched);
    let at = |kind: &str, agent: u64| {
        events
            .iter()
            .find(|e| e["kind"] == kind && e["agent"] == agent)
            .and_then(|e| e["time"].as_f64())
            .unwrap_or_else(|| panic!("no {kind} of agent {agent} in {events:#?}"))
    };
    for agent in [3, 4] {
        assert!(at("lost", agent) < at("rejoin", agent), "{events:#?}");
    }
    assert!(
        !events
            .iter()
            .any(|e| e["kind"] == "lost" && ![3, 4].contains(&e["agent"].as_u64().unwrap_or(0))),
        "only b's agents are lost: {events:#?}\nthe launcher's output:\n{}\n{}",
        seen.join("\n"),
        external_logs(&launched)
    );

    // Both sides kept running: a's agents published all through the partition, and b's came
    // back with values they had moved to on their own.
    let lost = at("lost", 3).min(at("lost", 4));
    let rejoin = at("rejoin", 3).max(at("rejoin", 4));
    let rows = telemetry_rows(&launched);
    let side_a = [1, 2, 5, 6];
    let side_b = [3, 4];
    for agent in side_a {
        let during = rows
            .iter()
            .filter(|r| r.0 == agent && r.1 > lost && r.1 < rejoin)
            .count();
        assert!(
            during >= 3,
            "agent {agent} published {during} rows while b was cut off"
        );
    }
    let last_before = |agent: u32| {
        rows.iter()
            .rfind(|r| r.0 == agent && r.1 <= lost)
            .unwrap_or_else(|| panic!("agent {agent}'s telemetry before the partition"))
            .2
    };
    let value_at_heal = |agent: u32| {
        let row = if side_b.contains(&agent) {
            rows.iter().find(|r| r.0 == agent && r.1 >= rejoin)
        } else {
            rows.iter().rfind(|r| r.0 == agent && r.1 <= rejoin)
        };
        row.unwrap_or_else(|| panic!("agent {agent}'s telemetry at the heal"))
            .2
    };
    let moved = (value_at_heal(3) - last_before(3)).abs();
    assert!(
        moved > 0.05,
        "agent 3 kept running while cut off: moved {moved}"
    );
    // Apart: each side agreed within itself, the two sides did not agree with each other.
    let spread = |agents: &[u32]| {
        let values: Vec<f64> = agents.iter().map(|&a| value_at_heal(a)).collect();
        let max = values.iter().copied().fold(f64::MIN, f64::max);
        let min = values.iter().copied().fold(f64::MAX, f64::min);
        (max - min, values.iter().sum::<f64>() / values.len() as f64)
    };
    let ((spread_a, mean_a), (spread_b, mean_b)) = (spread(&side_a), spread(&side_b));
    let gap = (mean_b - mean_a).abs();
    assert!(
        gap > 0.15 && gap > 3.0 * spread_a.max(spread_b),
        "the sides ran apart: a at {mean_a} (spread {spread_a}), b at {mean_b} (spread {spread_b})"
    );
    let summary = summary(&launched);
    let disagreement = summary["consensus"]["max_disagreement"]
        .as_f64()
        .expect("max_disagreement");
    assert!(
        disagreement < 1e-4,
        "reconverged: disagreement {disagreement:e}"
    );
    assert_eq!(summary["agents_alive"], 6);
    eprintln!(
        "partition: link down -> agents 3, 4 declared lost after {:.2} s (lease 3 s); link up -> \
         rejoined after {:.2} s; lost at t = {lost:.2} s, rejoined at t = {rejoin:.2} s of \
         simulated time; at the heal side a at {mean_a:.4} (spread {spread_a:.1e}), side b at \
         {mean_b:.4} (spread {spread_b:.1e}); final disagreement {disagreement:e}",
        lost_after.as_secs_f64(),
        back_after.as_secs_f64(),
    );
    lab.close();
}

/// (agent, time, ξ₁) of every row of `telemetry.csv`.
fn telemetry_rows(dir: &Path) -> Vec<(u32, f64, f64)> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv");
    text.lines()
        .skip(1)
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            (
                cells[2].parse().expect("agent"),
                cells[0].parse().expect("time"),
                cells[3].parse().expect("xi_1"),
            )
        })
        .collect()
}

/// docs/PROTOCOL.md §9.11, stepped mode, every process with a 5 s lease: b's link goes down at
/// the first progress line. Until the lease declares agents 3 and 4 lost the barrier holds
/// everyone (a progress line inside that window counts 0 states/s); then both sides run to the
/// end without each other. The link comes back right after the loss; 3 and 4 do not rejoin (stepped mode has no rejoin):
/// the launcher finishes the run, every process exits 0, the launcher with exit code 0 (the
/// live agents' [expect] held) and nothing is left.
#[test]
fn a_partition_in_stepped_mode_holds_the_barrier_until_the_lease_then_runs_without_them() {
    let Some(lab) = Lab::create() else { return };
    let scenario = repo("tests/fixtures/multihost-partition-stepped.toml");
    let folder = fresh_dir("multihost-partition-stepped");
    let launched = folder.join("run");
    let mut run = MultiHostRun::start(
        &lab,
        &scenario,
        &launched,
        &["--progress", "lines", "--lease", "5"],
    );
    let mut seen = std::mem::take(&mut run.seen);
    wait_for_line(&run.stderr, "every external agent is connected", &mut seen);
    wait_for_line(&run.stderr, "launch: tick ", &mut seen);
    let down = Instant::now();
    lab.set_link(Host::B, false);
    let mut during = Vec::new();
    loop {
        let line = wait_for_line(&run.stderr, "", &mut seen);
        if line.contains("external agent 3's token vanished")
            || line.contains("external agent 4's token vanished")
        {
            break;
        }
        if line.contains("launch: tick ") {
            during.push(line);
        }
    }
    let lost_after = down.elapsed();
    assert!(
        during.len() >= 2 && during.last().is_some_and(|l| l.ends_with(" 0 states/s")),
        "the barrier holds until the loss: {during:#?}"
    );
    // Healed at once: the link was down for the whole lease.
    lab.set_link(Host::B, true);
    run.seen = seen;
    let (code, seen) = run.finish(&launched);
    assert_eq!(code, 0, "{}", seen.join("\n"));

    let events = events(&launched);
    let lost: Vec<(u64, u64)> = events
        .iter()
        .filter(|e| e["kind"] == "lost")
        .filter_map(|e| Some((e["agent"].as_u64()?, e["tick"].as_u64()?)))
        .collect();
    assert_eq!(lost.len(), 2, "{events:#?}");
    assert!(
        lost.iter().any(|l| l.0 == 3) && lost.iter().any(|l| l.0 == 4),
        "{events:#?}"
    );
    assert!(
        !events.iter().any(|e| e["kind"] == "rejoin"),
        "no rejoin in stepped mode: {events:#?}"
    );
    let summary = summary(&launched);
    assert_eq!(summary["agents_alive"], 4);
    let ticks = summary["ticks"].as_u64().expect("ticks");
    let rows = telemetry_rows(&launched);
    let last_tick = |agent: u32| {
        rows.iter()
            .filter(|r| r.0 == agent)
            .map(|r| (r.1 * 100.0).round() as u64)
            .max()
            .unwrap_or(0)
    };
    for agent in [1, 2, 5, 6] {
        assert_eq!(last_tick(agent), ticks, "agent {agent} ran to the end");
    }
    let disagreement = summary["consensus"]["max_disagreement"]
        .as_f64()
        .expect("max_disagreement");
    assert!(disagreement < 1e-4, "disagreement {disagreement:e}");
    eprintln!(
        "stepped partition: link down -> agents 3, 4 declared lost after {:.2} s (lease 5 s), \
         {} progress lines meanwhile, the last {:?}; (agent, tick) lost {lost:?}, no rejoin; the \
         four others ran to tick {ticks} (disagreement {disagreement:e}); exit code {code}",
        lost_after.as_secs_f64(),
        during.len(),
        during.last().map(|l| l.trim()),
    );
    lab.close();
}

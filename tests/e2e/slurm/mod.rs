//! Runs placed by Slurm (`flotilla launch --slurm`, `flotilla slurm-script`) on a private
//! cluster of two nodes the test starts and tears down ([`cluster`]): a stepped 30-agent ring
//! over both nodes equals `flotilla simulate` byte for byte; a wall formation whose agent on the
//! second node is killed by the launcher's command and restarted there as a new step completes
//! every pattern; the script `flotilla slurm-script` prints runs under `sbatch --wait` and exits
//! 0. Nothing is left behind: the queue empty, no process in the cluster's namespaces, no
//! namespace, no node socket folder. `--nocapture` shows `sinfo` of the cluster and each run's
//! terminal summary.

mod cluster;

use std::path::{Path, PathBuf};
use std::time::Instant;

use cluster::{Cluster, NODES};

use crate::support::*;

/// A stepped consensus ring of 30 agents, 15 on each node, agent 20 (on the second node) frozen
/// for a stretch.
const RING_THIRTY: &str = r#"name = "ring-thirty"
description = "A stepped bidirectional ring of 30 agents, placed by Slurm on two nodes"

[run]
mode = "stepped"
dt = 0.01
duration = 1.0
seed = 7

[topology]
kind = "bidirectional-ring"
agents = 30

[links]
dropout = 0.1

[consensus]
scheme = "continuous"
gamma = 1.0
initial = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30]

[[fault]]
kind = "freeze"
agent = 20
at = 0.5
for = 0.3
"#;

/// The agent of the wall formation killed and restarted: on the second node (agents 6…9).
const VICTIM: u32 = 7;

/// A batch script that runs `flotilla args…` (the job's environment is the test's).
fn job_script(dir: &Path, name: &str, args: &[String]) -> PathBuf {
    let words: Vec<String> = std::iter::once(flotilla().to_owned())
        .chain(args.iter().cloned())
        .map(|w| launch::external::shell_word(&w))
        .collect();
    let path = dir.join(format!("{name}.sh"));
    std::fs::write(&path, format!("#!/bin/sh\nexec {}\n", words.join(" "))).expect("a script");
    path
}

/// Runs `flotilla launch SCENARIO --slurm --out OUT extra…` as a job on both nodes, checks that
/// it exited 0 and printed its terminal summary, and returns the run folder.
fn launch_on_the_cluster(
    cluster: &Cluster,
    name: &str,
    scenario: &Path,
    extra: &[&str],
) -> PathBuf {
    let out = cluster.dir().join(name);
    let mut args = vec![
        "launch".to_owned(),
        scenario.display().to_string(),
        "--slurm".to_owned(),
        "--out".to_owned(),
        out.display().to_string(),
        "--progress".to_owned(),
        "none".to_owned(),
    ];
    args.extend(extra.iter().map(|a| (*a).to_owned()));
    let script = job_script(cluster.dir(), name, &args);
    let stdout = cluster.dir().join(format!("{name}.out"));
    let stderr = cluster.dir().join(format!("{name}.err"));
    let started = Instant::now();
    let (job, code) = cluster.run_job(&script, &stdout, &stderr, NODES.len());
    let read = |p: &Path| std::fs::read_to_string(p).unwrap_or_default();
    assert_eq!(
        code,
        0,
        "job {job} ({name}) exited {code}\nstdout:\n{}\nstderr:\n{}",
        read(&stdout),
        read(&stderr)
    );
    eprintln!(
        "{name}: job {job} on {} nodes, {:.1} s wall; its terminal summary:\n{}",
        NODES.len(),
        started.elapsed().as_secs_f64(),
        read(&stdout)
    );
    assert_no_socket_folder_left(&job);
    out
}

/// The node routers removed their sockets' folder.
fn assert_no_socket_folder_left(job: &str) {
    let prefix = format!("flotilla-{job}-");
    let left: Vec<String> = std::fs::read_dir("/tmp")
        .expect("/tmp")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.starts_with(&prefix))
        .collect();
    assert!(left.is_empty(), "node socket folders left: {left:?}");
}

/// Which node each agent of a run said it ran on (its `agent I on Slurm node N` log line), by
/// the logs of the run's steps.
fn nodes_of_agents(run: &Path) -> Vec<(u32, String)> {
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(run.join("logs")).expect("logs/") {
        let log = std::fs::read_to_string(entry.expect("a log").path()).unwrap_or_default();
        for line in log.lines() {
            if let Some(rest) = line.split("agent ").nth(1)
                && let Some((id, node)) = rest.split_once(" on Slurm node ")
                && let Ok(id) = id.trim().parse::<u32>()
            {
                seen.push((id, node.trim().to_owned()));
            }
        }
    }
    seen.sort();
    seen
}

fn stepped_ring_over_two_nodes_equals_simulate(cluster: &Cluster) {
    let file = write_scenario(cluster.dir(), "ring-thirty.toml", RING_THIRTY);
    let launched = launch_on_the_cluster(cluster, "ring-thirty", &file, &[]);
    let simulated = cluster.dir().join("ring-thirty-simulate");
    simulate(&file, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    assert_launch_equals_simulate(&summary(&launched), &summary(&simulated));
    let nodes = nodes_of_agents(&launched);
    let expected: Vec<(u32, String)> = (1..=30)
        .map(|i| (i, NODES[usize::from(i > 15)].to_owned()))
        .collect();
    assert_eq!(nodes, expected, "agents 1-15 on n1, 16-30 on n2");
    let kinds: Vec<String> = events(&launched)
        .iter()
        .filter_map(|e| e["kind"].as_str().map(str::to_owned))
        .filter(|k| k == "freeze" || k == "thaw")
        .collect();
    assert_eq!(kinds, ["freeze", "thaw"]);
    let agents = std::fs::read_to_string(launched.join("logs/agents.log")).expect("agents.log");
    assert!(
        agents
            .lines()
            .any(|l| l.starts_with("19: ")
                && l.contains("frozen for 0.300 s by the launcher's command")),
        "agent 20 (task 19) froze itself on its node:\n{agents}"
    );
}

fn wall_formation_with_an_agent_killed_and_restarted_on_the_second_node(cluster: &Cluster) {
    let text = std::fs::read_to_string(repo("tests/fixtures/launch-formation-short.toml"))
        .expect("the fixture")
        .replace("mode = \"stepped\"", "mode = \"wall\"\ntime_scale = 20.0");
    assert!(
        text.contains("mode = \"wall\""),
        "the fixture sets its mode"
    );
    let faults = format!(
        "\n[[fault]]\nkind = \"kill\"\nagent = {VICTIM}\nat = 20.3\n\n[[fault]]\nkind = \"restart\"\nagent = {VICTIM}\nat = 24.1\n"
    );
    let file = write_scenario(cluster.dir(), "wall-formation.toml", &(text + &faults));
    let out = launch_on_the_cluster(cluster, "wall-formation", &file, &[]);
    let s = summary(&out);
    assert_eq!(s["complete"], true, "{s:#}");
    assert_eq!(s["agents_alive"], 9, "{s:#}");
    assert_eq!(s["formation"]["patterns_completed"], 2, "{s:#}");
    assert_every_pattern_once_in_order(&out);
    let kinds: Vec<&str> = s["faults"]
        .as_array()
        .expect("faults")
        .iter()
        .filter_map(|f| f["kind"].as_str())
        .collect();
    assert_eq!(kinds, ["kill", "restart"], "{s:#}");
    let lives: Vec<String> = nodes_of_agents(&out)
        .into_iter()
        .filter(|(id, _)| *id == VICTIM)
        .map(|(_, node)| node)
        .collect();
    assert_eq!(
        lives,
        ["n2", "n2"],
        "both lives of agent {VICTIM} on the second node"
    );
    // The first life was a task of the agents' step; the second a step of its own.
    let restarted = std::fs::read_to_string(out.join(format!("logs/agent-{VICTIM}.log")))
        .expect("the restart's step has its own log");
    assert!(
        restarted.contains(&format!("agent {VICTIM} on Slurm node n2")),
        "{restarted}"
    );
}

/// `sbatch --wait` of the script `flotilla slurm-script` prints, under way (it polls the job's
/// end at growing intervals, so it runs beside the other jobs).
struct Submitted {
    sbatch: Reaped,
    printed: String,
    started: Instant,
}

fn submit_the_printed_script(cluster: &Cluster) -> Submitted {
    let scenario = repo("scenarios/consensus-six.toml");
    let printed = run(&[
        "slurm-script",
        scenario.to_str().expect("utf-8"),
        "--nodes",
        "2",
        "--folder",
        cluster.dir().to_str().expect("utf-8"),
    ]);
    assert_eq!(printed.code(), 0, "{}", printed.stderr);
    assert!(
        printed.stdout.contains("#SBATCH --nodes=2\n"),
        "{}",
        printed.stdout
    );
    let script = cluster.dir().join("consensus-six.sh");
    std::fs::write(&script, &printed.stdout).expect("the script");
    let started = Instant::now();
    let sbatch = cluster
        .command("sbatch")
        .arg("--wait")
        .arg(&script)
        .current_dir(cluster.dir())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("sbatch --wait");
    Submitted {
        sbatch: Reaped(sbatch),
        printed: printed.stdout,
        started,
    }
}

fn the_printed_script_ran_under_sbatch_wait(cluster: &Cluster, submitted: Submitted) {
    let Submitted {
        mut sbatch,
        printed,
        started,
    } = submitted;
    let status = sbatch.wait_within_guard(started);
    let read = |stream: Option<&mut dyn std::io::Read>| {
        let mut text = String::new();
        if let Some(stream) = stream {
            let _ = stream.read_to_string(&mut text);
        }
        text
    };
    let said = read(
        sbatch
            .0
            .stdout
            .as_mut()
            .map(|s| s as &mut dyn std::io::Read),
    ) + &read(
        sbatch
            .0
            .stderr
            .as_mut()
            .map(|s| s as &mut dyn std::io::Read),
    );
    let outputs: Vec<PathBuf> = std::fs::read_dir(cluster.dir())
        .expect("the cluster's folder")
        .filter_map(|e| Some(e.ok()?.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("flotilla-consensus-six-") && n.ends_with(".out"))
        })
        .collect();
    let output: String = outputs
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap_or_default())
        .collect();
    assert!(
        status.success(),
        "sbatch --wait: {status}\n{said}\njob output:\n{output}"
    );
    eprintln!(
        "flotilla slurm-script scenarios/consensus-six.toml --nodes 2 | sbatch --wait: exit 0, {:.1} s wall; the script:\n{}the job's output:\n{output}",
        started.elapsed().as_secs_f64(),
        printed
    );
    let runs = cluster.dir().join("runs");
    let run_folders: Vec<PathBuf> = std::fs::read_dir(&runs)
        .expect("runs/")
        .filter_map(|e| Some(e.ok()?.path()))
        .collect();
    assert_eq!(run_folders.len(), 1, "{run_folders:?}");
    assert_eq!(summary(&run_folders[0])["complete"], true);
}

#[test]
fn slurm_places_the_agents_and_a_router_per_node_carries_them() {
    let started = Instant::now();
    let Some(cluster) = Cluster::start("slurm") else {
        return;
    };
    eprintln!(
        "the private cluster up in {:.1} s; sinfo:\n{}",
        started.elapsed().as_secs_f64(),
        cluster.sinfo()
    );
    let submitted = submit_the_printed_script(&cluster);
    stepped_ring_over_two_nodes_equals_simulate(&cluster);
    wall_formation_with_an_agent_killed_and_restarted_on_the_second_node(&cluster);
    the_printed_script_ran_under_sbatch_wait(&cluster, submitted);
    cluster.shut_down();
    eprintln!(
        "the Slurm tests: {:.1} s wall, the cluster torn down and nothing left",
        started.elapsed().as_secs_f64()
    );
}

/// A stepped ring of `n` agents for 2 s (200 ticks), telemetry every tick.
fn ring_of(n: usize) -> String {
    let initial: Vec<String> = (1..=n).map(|i| i.to_string()).collect();
    format!(
        "name = \"ring-{n}\"\n[run]\nmode = \"stepped\"\ndt = 0.01\nduration = 2.0\nseed = 1\n[topology]\nkind = \"bidirectional-ring\"\nagents = {n}\n[consensus]\nscheme = \"continuous\"\ngamma = 1.0\ninitial = [{}]\n",
        initial.join(", ")
    )
}

/// The wall seconds of a launch's distributed run, from its terminal summary.
fn run_seconds(stdout: &str) -> f64 {
    stdout
        .lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("distributed run: ")?
                .split(" s wall")
                .next()?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no `distributed run:` line in\n{stdout}"))
}

/// The figures of docs/PERFORMANCE.md, "Across nodes": for rings of N agents, one router (a
/// launch on one host) beside a router per node (`--slurm` on the cluster's two nodes): the
/// state messages the run moved per wall second, the State bytes the agents sent per second, and the
/// bytes per second over the second node's link (its router to the launcher's). A measurement,
/// not a check: `cargo test --test e2e slurm_figures -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement for docs/PERFORMANCE.md; minutes of wall time"]
fn slurm_figures_across_nodes() {
    let Some(cluster) = Cluster::start("slurm-figures") else {
        return;
    };
    println!("| N | layout | run s | state msg/s | agent bytes/s | node 2 link bytes/s |");
    println!("|---|---|---|---|---|---|");
    for n in [10, 20, 40, 60] {
        let file = write_scenario(cluster.dir(), &format!("ring-{n}.toml"), &ring_of(n));
        let one = cluster.dir().join(format!("one-{n}"));
        let finished = launch(&file, &one, 0);
        let seconds = run_seconds(&finished.stdout);
        let s = summary(&one);
        let sent = s["messages"]["sent"].as_f64().expect("sent");
        let agent_bytes = s["messages"]["bytes_sent"].as_f64().expect("bytes_sent") / seconds;
        println!(
            "| {n} | one router | {seconds:.2} | {:.0} | {agent_bytes:.0} | — |",
            sent / seconds
        );
        let before = cluster.link_bytes(NODES[1]);
        let spread = launch_on_the_cluster(&cluster, &format!("spread-{n}"), &file, &[]);
        let link = cluster.link_bytes(NODES[1]) - before;
        let stdout = std::fs::read_to_string(cluster.dir().join(format!("spread-{n}.out")))
            .expect("the job's output");
        let seconds = run_seconds(&stdout);
        let s = summary(&spread);
        let sent = s["messages"]["sent"].as_f64().expect("sent");
        let agent_bytes = s["messages"]["bytes_sent"].as_f64().expect("bytes_sent") / seconds;
        println!(
            "| {n} | a router per node (2) | {seconds:.2} | {:.0} | {agent_bytes:.0} | {:.0} |",
            sent / seconds,
            link as f64 / seconds
        );
    }
    cluster.shut_down();
}

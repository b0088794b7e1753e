//! Chaos on demand (docs/RELIABILITY.md, docs/PROTOCOL.md §9.13): a `[chaos]` section expanded
//! into kills, restarts, freezes and supervisor kills, run as real processes.
//!
//! - ten seeds of a small wall formation with chaos, two at a time: each exits 0 or 1 (never 3),
//!   starts and completes every pattern exactly once, writes a complete run folder that
//!   `flotilla replay` recomputes, injects exactly the faults its `scenario.toml` lists, and
//!   leaves no process;
//! - a stepped freeze leaves the numbers exactly as `flotilla simulate` has them;
//! - a partition without `--netns` is refused with exit code 2; with it (as root, in a
//!   namespace the test makes for the launcher), the agent's veth goes down and up, the agent is
//!   lost and comes back, the run completes and every namespace the launcher made is deleted.
//!
//! Each seed's figures are printed (faults per kind, patterns, the worst recovery time: from
//! a fault's end to the first telemetry row at which every agent tracks within the
//! sequencer's `tracking_within`); `chaos_figures_of_the_shipped_scenario` (ignored) prints
//! them for `scenarios/spacecraft-nine-wall-chaos.toml`.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

use crate::support::*;

/// What one chaos seed did.
#[derive(Debug)]
struct SeedRun {
    seed: u64,
    code: i32,
    /// Fault events per kind (kill, restart, freeze, thaw, kill-supervisor …).
    faults: BTreeMap<String, usize>,
    patterns_completed: u64,
    /// Simulated seconds; `None` without a fault that ends.
    worst_recovery_s: Option<f64>,
    wall_s: f64,
}

/// The fault kinds of events.jsonl that chaos injects.
const INJECTED: [&str; 8] = [
    "kill",
    "restart",
    "freeze",
    "thaw",
    "partition",
    "heal",
    "kill-supervisor",
    "restart-supervisor",
];

/// The `kind` of each `[[fault]]` of a resolved scenario, and of the ends of its stretches.
fn scheduled_kinds(scenario_toml: &str) -> BTreeMap<String, usize> {
    let doc: toml::Table = toml::from_str(scenario_toml).expect("the run's scenario.toml");
    assert!(
        !doc.contains_key("chaos"),
        "the resolved scenario holds the faults, not [chaos]"
    );
    let mut kinds = BTreeMap::new();
    for fault in doc
        .get("fault")
        .and_then(|f| f.as_array())
        .into_iter()
        .flatten()
    {
        let kind = fault["kind"].as_str().expect("a kind").to_owned();
        let end = match kind.as_str() {
            "freeze" => Some("thaw"),
            "partition" => Some("heal"),
            _ => None,
        };
        *kinds.entry(kind).or_insert(0) += 1;
        if let Some(end) = end {
            *kinds.entry(end.to_owned()).or_insert(0) += 1;
        }
    }
    kinds
}

/// From each fault's end (restart, thaw, heal, restart-supervisor) to the first telemetry time
/// at or after it at which every agent's tracking error is within `within`: the worst, in
/// simulated seconds.
fn worst_recovery(dir: &Path, within: f64) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let column = header
        .iter()
        .position(|c| *c == "tracking_error")
        .expect("a tracking_error column");
    // Per tick, the largest tracking error among the agents recorded at it.
    let mut worst_at: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let (time, tick): (f64, u64) = (
            cells[0].parse().expect("time"),
            cells[1].parse().expect("tick"),
        );
        let error: f64 = cells[column].parse().expect("tracking error");
        let entry = worst_at.entry(tick).or_insert((time, 0.0));
        entry.1 = entry.1.max(error);
    }
    events(dir)
        .iter()
        .filter(|e| {
            ["restart", "thaw", "heal", "restart-supervisor"]
                .contains(&e["kind"].as_str().unwrap_or(""))
        })
        .map(|e| {
            let (tick, time) = (
                e["tick"].as_u64().expect("tick"),
                e["time"].as_f64().expect("time"),
            );
            worst_at
                .range(tick..)
                .find(|(_, (_, error))| *error <= within)
                .map_or(f64::INFINITY, |(_, (t, _))| t - time)
        })
        .reduce(f64::max)
}

/// Runs `scenario` (whose `[run] seed = 1` line is replaced by `seed`) with `flotilla launch`,
/// and checks what every chaos run must show (module doc).
fn run_seed(scenario: &str, seed: u64, tracking_within: f64) -> SeedRun {
    let text = std::fs::read_to_string(repo(scenario)).expect("the scenario");
    assert!(text.contains("\nseed = 1\n"), "{scenario} sets seed = 1");
    let text = text.replace("\nseed = 1\n", &format!("\nseed = {seed}\n"));
    let dir = fresh_dir(&format!("chaos-seed-{seed}"));
    let file = write_scenario(&dir, "chaos.toml", &text);
    let out = dir.join("run");
    let args = [
        "launch",
        file.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "none",
    ];
    let finished = run(&args);
    let code = finished.code();
    assert!(
        code == 0 || code == 1,
        "seed {seed}: exit code {code} (0 or 1 expected, never 3)\nstderr:\n{}",
        finished.stderr
    );
    assert_no_process_left(&out);
    let s = summary(&out);
    assert_eq!(s["complete"], true, "seed {seed}: {s:#}");
    for file in ["events.jsonl", "telemetry.csv", "run.mcap", "scenario.toml"] {
        assert!(out.join(file).is_file(), "seed {seed}: no {file}");
    }
    assert_every_pattern_once_in_order(&out);
    let replayed = run(&["replay", out.to_str().expect("utf-8")]);
    assert_eq!(
        replayed.code(),
        0,
        "seed {seed}: replay\n{}{}",
        replayed.stdout,
        replayed.stderr
    );
    let mut faults = BTreeMap::new();
    for e in events(&out) {
        let kind = e["kind"].as_str().unwrap_or_default();
        if INJECTED.contains(&kind) {
            *faults.entry(kind.to_owned()).or_insert(0) += 1;
        }
    }
    let scheduled = scheduled_kinds(
        &std::fs::read_to_string(out.join("scenario.toml")).expect("scenario.toml"),
    );
    assert_eq!(
        faults, scheduled,
        "seed {seed}: the events hold exactly the faults scenario.toml lists"
    );
    SeedRun {
        seed,
        code,
        faults,
        patterns_completed: s["formation"]["patterns_completed"]
            .as_u64()
            .expect("patterns_completed"),
        worst_recovery_s: worst_recovery(&out, tracking_within),
        wall_s: finished.elapsed.as_secs_f64(),
    }
}

/// Runs `seeds` of `scenario`, `at_once` at a time, and prints one line per seed as it ends
/// and the total. A seed that fails a check fails the caller at once, unless `measuring`: then
/// its failure is printed, the other seeds run, and the caller gets the seeds that passed.
fn run_seeds(
    scenario: &str,
    seeds: &[u64],
    at_once: usize,
    tracking_within: f64,
    measuring: bool,
) -> Vec<SeedRun> {
    let mut runs = Vec::new();
    for batch in seeds.chunks(at_once) {
        let handles: Vec<_> = batch
            .iter()
            .map(|&seed| {
                let scenario = scenario.to_owned();
                (
                    seed,
                    std::thread::spawn(move || run_seed(&scenario, seed, tracking_within)),
                )
            })
            .collect();
        for (seed, handle) in handles {
            match handle.join() {
                Ok(r) => {
                    eprintln!(
                        "chaos {scenario} seed {}: exit {}, patterns {}, faults {:?}, worst recovery {}, {:.1} s wall",
                        r.seed,
                        r.code,
                        r.patterns_completed,
                        r.faults,
                        r.worst_recovery_s
                            .map_or("none".to_owned(), |s| format!("{s:.1} s")),
                        r.wall_s
                    );
                    runs.push(r);
                }
                Err(e) if measuring => {
                    let why = e
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                        .unwrap_or_default();
                    eprintln!("chaos {scenario} seed {seed}: FAILED: {why}");
                }
                Err(e) => std::panic::resume_unwind(e),
            }
        }
    }
    let mut total: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &runs {
        for (kind, count) in &r.faults {
            *total.entry(kind.as_str()).or_insert(0) += count;
        }
    }
    let worst = runs
        .iter()
        .filter_map(|r| r.worst_recovery_s)
        .fold(0.0, f64::max);
    eprintln!(
        "chaos {scenario}: {} of {} seeds passed, their faults {total:?}, patterns completed {}, worst recovery {worst:.1} s",
        runs.len(),
        seeds.len(),
        runs.iter().map(|r| r.patterns_completed).sum::<u64>()
    );
    runs
}

#[test]
fn ten_chaos_seeds_of_a_wall_formation_recover_and_write_their_folders() {
    let seeds: Vec<u64> = (1..=10).collect();
    let runs = run_seeds(
        "tests/fixtures/chaos-wall-formation.toml",
        &seeds,
        2,
        1.0,
        false,
    );
    let injected: usize = runs.iter().map(|r| r.faults.values().sum::<usize>()).sum();
    assert!(
        runs.iter().all(|r| r.faults.values().sum::<usize>() > 0),
        "every seed injects faults: {runs:#?}"
    );
    for kind in ["kill", "freeze", "kill-supervisor"] {
        assert!(
            runs.iter().any(|r| r.faults.contains_key(kind)),
            "some seed injects a {kind}: {runs:#?}"
        );
    }
    assert!(injected >= 30, "{injected} faults over ten seeds");
}

/// Measures the figures of docs/RELIABILITY.md, one seed at a time: `cargo test --test e2e
/// chaos_figures -- --ignored --nocapture`.
#[test]
#[ignore = "minutes of wall time: run by hand for docs/RELIABILITY.md"]
fn chaos_figures_of_the_shipped_scenario() {
    let seeds: Vec<u64> = (1..=10).collect();
    run_seeds(
        "scenarios/spacecraft-nine-wall-chaos.toml",
        &seeds,
        1,
        1.0,
        true,
    );
}

#[test]
fn a_stepped_freeze_leaves_the_numbers_as_simulate_has_them() {
    let text = std::fs::read_to_string(repo("tests/fixtures/launch-dropout-delay.toml"))
        .expect("the fixture");
    let text = format!(
        "{text}\n[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 0.5\n\n[[fault]]\nkind = \"freeze\"\nagent = 4\nat = 2.0\nfor = 0.3\n"
    );
    let dir = fresh_dir("chaos-stepped-freeze");
    let file = write_scenario(&dir, "freeze.toml", &text);
    let (launched, simulated) = (dir.join("launch"), dir.join("simulate"));
    let started = Instant::now();
    launch(&file, &launched, 0);
    let wall = started.elapsed();
    simulate(&file, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    let kinds: Vec<String> = events(&launched)
        .iter()
        .filter_map(|e| e["kind"].as_str().map(str::to_owned))
        .filter(|k| k == "freeze" || k == "thaw")
        .collect();
    assert_eq!(kinds, ["freeze", "thaw", "freeze", "thaw"]);
    eprintln!(
        "stepped freeze: 0.8 s frozen in all, launch took {:.2} s",
        wall.as_secs_f64()
    );
}

/// A ring of four on the wall clock whose agent 2 is cut off at 3 s for 5 s.
const PARTITIONED: &str = r#"name = "chaos-partition"
[run]
mode = "wall"
dt = 0.05
duration = 14.0
seed = 4
[topology]
kind = "bidirectional-ring"
agents = 4
[consensus]
initial = [0.0, 1.0, 2.0, 3.0]
[[fault]]
kind = "partition"
agent = 2
at = 3.0
for = 5.0
"#;

#[test]
fn a_partition_without_network_namespaces_is_refused() {
    let dir = fresh_dir("chaos-partition-refused");
    let file = write_scenario(&dir, "partition.toml", PARTITIONED);
    let out = dir.join("run");
    let refused = run(&[
        "launch",
        file.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(refused.code(), 2, "{}", refused.stderr);
    assert!(refused.stderr.contains("--netns"), "{}", refused.stderr);
    assert!(!out.exists(), "nothing was made");
    // The reference runs it: the cut agent hears nobody for 5 s and nobody hears it.
    simulate(&file, &out, 0);
}

/// Tells apart the namespaces of tests running at once in this process.
static LABS: AtomicU32 = AtomicU32::new(0);

/// The network namespaces whose names start with `prefix`.
fn namespaces_named(prefix: &str) -> Vec<String> {
    let output = Command::new("ip")
        .args(["netns", "list"])
        .output()
        .expect("ip netns list");
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| name.starts_with(prefix))
        .map(str::to_owned)
        .collect()
}

/// A namespace for the launcher, so that its bridge and veths are made in it and not in the
/// machine's own; deleted on drop with every process in it.
struct LauncherNamespace(String);

impl Drop for LauncherNamespace {
    fn drop(&mut self) {
        if let Ok(output) = Command::new("ip").args(["netns", "pids", &self.0]).output() {
            for pid in String::from_utf8_lossy(&output.stdout).split_whitespace() {
                let _ = Command::new("kill").args(["-9", pid]).status();
            }
        }
        let _ = Command::new("ip").args(["netns", "del", &self.0]).status();
    }
}

#[test]
fn a_partitioned_agent_is_cut_off_lost_healed_and_back_and_every_namespace_is_deleted() {
    let root = std::fs::read_to_string("/proc/self/status").is_ok_and(|s| {
        s.lines()
            .find(|l| l.starts_with("Uid:"))
            .is_some_and(|l| l.split_whitespace().nth(1) == Some("0"))
    });
    if !root || Command::new("ip").arg("-V").output().is_err() {
        eprintln!("skipped: network namespaces need root and iproute2's `ip`");
        return;
    }
    let lab = LauncherNamespace(format!(
        "fltchaos{}x{}",
        std::process::id(),
        LABS.fetch_add(1, Ordering::SeqCst)
    ));
    // A new namespace's loopback is down, and the launcher's own connections to the bridge's
    // address (the supervisor's) go over it.
    let made = [
        vec!["netns", "add", &lab.0],
        vec!["-n", &lab.0, "link", "set", "lo", "up"],
    ]
    .iter()
    .all(|args| {
        Command::new("ip")
            .args(args)
            .status()
            .is_ok_and(|s| s.success())
    });
    if !made {
        eprintln!("skipped: cannot create a network namespace here");
        return;
    }
    let dir = fresh_dir("chaos-partition");
    let file = write_scenario(&dir, "partition.toml", PARTITIONED);
    let out = dir.join("run");
    let started = Instant::now();
    let child = Command::new("ip")
        .args(["netns", "exec", &lab.0, flotilla(), "launch"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--netns", "--lease", "2", "--progress", "none"])
        .env("FLOTILLA_LOG", "info")
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start the launcher in its namespace");
    let finished = finish(child);
    assert_eq!(finished.code(), 0, "{}", finished.stderr);
    assert_no_process_left(&out);
    let s = summary(&out);
    assert_eq!(s["complete"], true, "{s:#}");
    assert_eq!(s["agents_alive"], 4, "{s:#}");
    let of_two: Vec<(String, f64)> = events(&out)
        .iter()
        .filter(|e| e["agent"] == 2)
        .filter_map(|e| Some((e["kind"].as_str()?.to_owned(), e["time"].as_f64()?)))
        .collect();
    let kinds: Vec<&str> = of_two.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        kinds,
        ["partition", "lost", "heal", "rejoin"],
        "{of_two:?}\n{}",
        finished.stderr
    );
    assert!(
        finished.stderr.contains("made 4 network namespaces"),
        "{}",
        finished.stderr
    );
    let launcher = child_launcher_pid(&out);
    let left = namespaces_named(&format!("flt-{launcher:x}-"));
    assert!(left.is_empty(), "namespaces left: {left:?}");
    let disagreement = s["consensus"]["max_disagreement"]
        .as_f64()
        .expect("max_disagreement");
    assert!(disagreement < 1e-3, "reconverged: {disagreement:e}");
    eprintln!(
        "partition with --netns: events of agent 2 {of_two:?}, final disagreement {disagreement:e}, {:.1} s wall",
        started.elapsed().as_secs_f64()
    );
    drop(lab);
}

/// The launcher's PID from `<run>/logs/pids.json`.
fn child_launcher_pid(dir: &Path) -> u32 {
    let text = std::fs::read_to_string(dir.join("logs/pids.json")).expect("pids.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    u32::try_from(json["launcher"].as_u64().expect("the launcher's pid")).expect("a pid")
}

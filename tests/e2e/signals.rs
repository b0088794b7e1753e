//! No child outlives `flotilla launch` (docs/PROTOCOL.md §8): not after SIGINT (the launcher stops its
//! children, writes the run so far and exits 3), not after SIGKILL of the launcher (each child
//! sees its stdin pipe close and exits by itself, and `run.mcap` is readable up to its last
//! whole chunk).

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;

use crate::support::*;

/// Starts a long launch and returns once it is mid-run: every child started and a progress
/// line showing more than `ticks` ticks done. Returns the launcher and its remaining stderr
/// lines.
fn start_mid_run(
    fixture: &str,
    out: &std::path::Path,
    ticks: u64,
) -> (Child, mpsc::Receiver<String>) {
    let scenario = repo(fixture);
    let mut child = Command::new(flotilla())
        .args(["launch", scenario.to_str().expect("utf-8"), "--out"])
        .arg(out)
        .args(["--progress", "lines"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start flotilla launch");
    let stderr = child.stderr.take().expect("piped stderr");
    let (lines_tx, lines) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if lines_tx.send(line).is_err() {
                break;
            }
        }
    });
    // Progress lines read "launch: tick K/100000 …"; K > 0 means the agents are running.
    loop {
        let line = lines
            .recv_timeout(HANG_GUARD)
            .expect("a progress line before the hang guard");
        let ticks_done = line
            .strip_prefix("launch: tick ")
            .and_then(|rest| rest.split('/').next())
            .and_then(|k| k.parse::<u64>().ok());
        if ticks_done.is_some_and(|k| k > ticks) {
            break;
        }
    }
    assert_eq!(child_pids(out).len(), 7, "supervisor and six agents");
    assert!(child_pids(out).iter().all(|(_, pid)| is_running(*pid)));
    (child, lines)
}

#[test]
fn sigint_stops_every_child_and_exits_3() {
    let out = fresh_dir("sigint");
    let (child, lines) = start_mid_run("tests/fixtures/launch-long.toml", &out, 0);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
    let finished = finish_with_lines(child, lines);
    assert_eq!(finished.0, Some(3), "stderr:\n{}", finished.1);
    assert!(
        finished.1.contains("interrupted by SIGINT"),
        "{}",
        finished.1
    );
    assert_no_process_left(&out);

    // The folder holds the run up to where it got (docs/RUN-FOLDER.md, "An interrupted launch").
    let summary = summary(&out);
    assert_eq!(summary["complete"], false, "{summary:#}");
    assert_eq!(summary["interrupted_by"], "SIGINT");
    let last = summary["last_tick_recorded"]
        .as_u64()
        .expect("last_tick_recorded");
    let ticks = summary["ticks"].as_u64().expect("ticks");
    assert!(
        last > 0 && last < ticks - 1,
        "mid-run: tick {last} of {ticks}"
    );
    let text = std::fs::read_to_string(out.join("telemetry.csv")).expect("telemetry.csv");
    let mut rows: Vec<(u64, u64)> = Vec::new();
    for line in text.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        rows.push((
            cells[1].parse().expect("tick"),
            cells[2].parse().expect("agent"),
        ));
    }
    assert_eq!(rows.iter().map(|r| r.0).max(), Some(last));
    for agent in 1..=6 {
        let recorded: Vec<u64> = rows.iter().filter(|r| r.1 == agent).map(|r| r.0).collect();
        let expected: Vec<u64> = (0..recorded.len() as u64).map(|i| i * 10).collect();
        assert_eq!(
            recorded, expected,
            "agent {agent}: every 10th tick from 0, none missing, up to where it got"
        );
    }
    let events = events(&out);
    assert_eq!(
        events.first().map(|e| e["kind"].clone()),
        Some("start".into())
    );
    assert!(!events.iter().any(|e| e["kind"] == "end"), "{events:?}");
    eprintln!(
        "SIGINT at tick {last} of {ticks}: {} telemetry rows kept",
        rows.len()
    );
}

#[test]
fn children_exit_by_themselves_when_the_launcher_is_sigkilled() {
    let out = fresh_dir("sigkill");
    // Past tick 3000, the recording has written several whole chunks (64 KiB each).
    let (mut child, _lines) = start_mid_run("tests/fixtures/launch-long.toml", &out, 3000);
    child.kill().expect("SIGKILL the launcher");
    child.wait().expect("reap the launcher");
    assert_no_process_left(&out);
    // run.mcap holds every whole chunk written before the kill, readable in order.
    let counts = crate::recording::messages_per_topic(&out);
    let telemetry = counts.get("/flotilla/telemetry").copied().unwrap_or(0);
    assert!(telemetry > 0, "{counts:?}");
    eprintln!("SIGKILL past tick 3000: run.mcap readable, {counts:?}");
    for (name, _) in child_pids(&out) {
        let log = std::fs::read_to_string(out.join(format!("logs/{name}.log"))).expect("log");
        assert!(
            log.contains("stdin closed"),
            "{name} should have left through its parent watchdog; its log:\n{log}"
        );
    }
}

#[test]
fn an_agent_killed_by_hand_is_a_fault_the_run_survives() {
    let out = fresh_dir("by-hand");
    let (child, lines) = start_mid_run("tests/fixtures/launch-by-hand.toml", &out, 0);
    let (_, victim) = child_pids(&out)
        .into_iter()
        .find(|(name, _)| name == "agent-4")
        .expect("agent-4 in pids.json");
    let status = Command::new("kill")
        .args(["-KILL", &victim.to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
    let (code, stderr) = finish_with_lines(child, lines);
    assert_eq!(code, Some(0), "stderr:\n{stderr}");
    assert!(stderr.contains("outside the fault schedule"), "{stderr}");
    assert_no_process_left(&out);
    let s = summary(&out);
    assert_eq!(s["agents_alive"], 5);
    let faults = s["faults"].as_array().expect("faults");
    assert_eq!(faults.len(), 1, "{faults:?}");
    assert_eq!(faults[0]["kind"], "kill");
    assert_eq!(faults[0]["agent"], 4);
    let detected = faults[0]["detected_after_s"].as_f64().expect("detected");
    assert!(detected < 1.0, "detected after {detected} s");
    let disagreement = s["consensus"]["max_disagreement"]
        .as_f64()
        .expect("disagreement");
    assert!(
        disagreement < 1e-3,
        "the survivors still agree: {disagreement}"
    );
}

/// Waits for the launcher's end; returns its exit code and the rest of its stderr.
fn finish_with_lines(mut child: Child, lines: mpsc::Receiver<String>) -> (Option<i32>, String) {
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        assert!(
            started.elapsed() < HANG_GUARD,
            "the launcher did not exit after SIGINT"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let rest: Vec<String> = lines.try_iter().collect();
    // The reader thread may still be draining the pipe: take what arrives until it closes.
    let mut all = rest;
    while let Ok(line) = lines.recv_timeout(std::time::Duration::from_secs(5)) {
        all.push(line);
    }
    (status.code(), all.join("\n"))
}

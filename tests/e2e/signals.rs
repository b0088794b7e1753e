//! No child outlives `flotilla launch` (docs/PROTOCOL.md §8): not after SIGINT (the launcher stops its
//! children and exits 3), not after SIGKILL of the launcher (each child sees its stdin pipe
//! close and exits by itself).

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;

use crate::support::*;

/// Starts a long launch and returns once it is mid-run: every child started and a progress
/// line showing ticks done. Returns the launcher and its remaining stderr lines.
fn start_mid_run(fixture: &str, out: &std::path::Path) -> (Child, mpsc::Receiver<String>) {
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
        if ticks_done.is_some_and(|k| k > 0) {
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
    let (child, lines) = start_mid_run("tests/fixtures/launch-long.toml", &out);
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
    assert!(
        !out.join("summary.json").exists(),
        "an interrupted run has no summary"
    );
}

#[test]
fn children_exit_by_themselves_when_the_launcher_is_sigkilled() {
    let out = fresh_dir("sigkill");
    let (mut child, _lines) = start_mid_run("tests/fixtures/launch-long.toml", &out);
    child.kill().expect("SIGKILL the launcher");
    child.wait().expect("reap the launcher");
    assert_no_process_left(&out);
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
    let (child, lines) = start_mid_run("tests/fixtures/launch-by-hand.toml", &out);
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

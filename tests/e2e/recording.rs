//! `run.mcap` (docs/RUN-FOLDER.md), read with the `mcap` crate's reader (`mcap::Summary`,
//! `mcap::MessageStream`), not with the code that writes it: a finished launch's and a
//! simulate's recording hold every channel with its schema, one telemetry message per row of
//! `telemetry.csv` and one event per line of `events.jsonl`.

use std::collections::BTreeMap;
use std::path::Path;

use crate::support::*;

/// Messages per topic of a run folder's `run.mcap`, until the first unreadable record.
pub fn messages_per_topic(dir: &Path) -> BTreeMap<String, usize> {
    let bytes = std::fs::read(dir.join("run.mcap")).expect("run.mcap");
    let mut counts = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map_while(Result::ok)
    {
        let value: serde_json::Value =
            serde_json::from_slice(&message.data).expect("every message is JSON");
        assert!(value.is_object(), "{value}");
        *counts.entry(message.channel.topic.clone()).or_insert(0) += 1;
    }
    counts
}

/// The (topic, schema name, schema encoding) of every channel in a finished `run.mcap`.
fn channels(dir: &Path) -> Vec<(String, String, String)> {
    let bytes = std::fs::read(dir.join("run.mcap")).expect("run.mcap");
    let summary = mcap::Summary::read(&bytes)
        .expect("a readable summary")
        .expect("a finished recording has a summary");
    let mut channels: Vec<(String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().expect("every channel has a schema");
            assert!(
                serde_json::from_slice::<serde_json::Value>(&schema.data).is_ok(),
                "{}: the schema is JSON",
                c.topic
            );
            (
                c.topic.clone(),
                schema.name.clone(),
                schema.encoding.clone(),
            )
        })
        .collect();
    channels.sort();
    channels
}

/// Rows of `telemetry.csv`, lines of `events.jsonl`.
pub fn rows_and_events(dir: &Path) -> (usize, usize) {
    let rows = std::fs::read_to_string(dir.join("telemetry.csv"))
        .expect("telemetry.csv")
        .lines()
        .count()
        - 1;
    (rows, events(dir).len())
}

/// `run.mcap` of a run folder of information-only agents is finished, holds every channel with
/// its JSON schema, one telemetry message per row of `telemetry.csv`, one event per line of
/// `events.jsonl`, and statuses when `statuses` (a launch; `simulate` has none).
pub fn assert_complete_recording(dir: &Path, statuses: bool) {
    let expected: Vec<(String, String, String)> = [
        ("/flotilla/decisions", "flotilla.Decision"),
        ("/flotilla/events", "flotilla.Event"),
        ("/flotilla/scene", "foxglove.SceneUpdate"),
        ("/flotilla/states", "flotilla.State"),
        ("/flotilla/status", "flotilla.Status"),
        ("/flotilla/telemetry", "flotilla.Telemetry"),
        ("/flotilla/transforms", "foxglove.FrameTransforms"),
    ]
    .map(|(t, n)| (t.to_owned(), n.to_owned(), "jsonschema".to_owned()))
    .to_vec();
    assert_eq!(channels(dir), expected);
    let counts = messages_per_topic(dir);
    let (rows, events) = rows_and_events(dir);
    assert_eq!(counts.get("/flotilla/telemetry"), Some(&rows), "{counts:?}");
    assert_eq!(counts.get("/flotilla/events"), Some(&events), "{counts:?}");
    // Information-only agents have no pose (formation.rs checks a vehicle run's).
    assert_eq!(counts.get("/flotilla/transforms"), None, "{counts:?}");
    assert_eq!(
        counts.get("/flotilla/status").is_some_and(|n| *n > 0),
        statuses,
        "{counts:?}"
    );
    eprintln!(
        "{}: {rows} telemetry rows, {events} events; run.mcap {counts:?}",
        dir.display()
    );
}

/// The distinct (agent, stamp) of every `State` message in `run.mcap`'s states channel, and how
/// many messages it holds.
fn recorded_states(dir: &Path) -> (std::collections::BTreeSet<(u64, u64)>, usize) {
    let bytes = std::fs::read(dir.join("run.mcap")).expect("run.mcap");
    let mut distinct = std::collections::BTreeSet::new();
    let mut messages = 0;
    for message in mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map_while(Result::ok)
        .filter(|m| m.channel.topic == "/flotilla/states")
    {
        let value: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON");
        let field = |name: &str| value[name].as_u64().expect("an integer");
        distinct.insert((field("agent"), field("stamp")));
        messages += 1;
    }
    (distinct, messages)
}

/// `flotilla replay DIR`.
fn replay(dir: &Path) -> Finished {
    run(&["replay", dir.to_str().expect("utf-8 path")])
}

#[test]
fn a_launch_and_a_simulate_record_every_row_and_event_in_run_mcap_and_replay_to_their_folders() {
    let fixture =
        std::fs::read_to_string(repo("tests/fixtures/launch-kill.toml")).expect("fixture");
    let scenarios = fresh_dir("recording-scenario");
    let scenario = write_scenario(
        &scenarios,
        "launch-kill-states.toml",
        &format!("{fixture}\n[record]\nstates = true\n"),
    );
    let launched = fresh_dir("recording-launch");
    launch(&scenario, &launched, 0);
    assert_complete_recording(&launched, true);
    let (distinct, messages) = recorded_states(&launched);
    let sent = summary(&launched)["messages"]["sent"]
        .as_u64()
        .expect("messages.sent");
    assert_eq!(
        distinct.len() as u64,
        sent,
        "every State published is recorded ({messages} messages, replays included)"
    );
    let simulated = fresh_dir("recording-simulate");
    simulate(&scenario, &simulated, 0);
    assert_complete_recording(&simulated, false);

    for dir in [&launched, &simulated] {
        let replayed = replay(dir);
        assert_eq!(replayed.code(), 0, "{replayed:?}");
        assert!(
            replayed.stdout.contains("equal what run.mcap recomputes"),
            "{replayed:?}"
        );
    }
    // One number changed by hand: replay names it and exits 1.
    let path = launched.join("summary.json");
    let mut edited = summary(&launched);
    edited["messages"]["sent"] = serde_json::json!(sent + 1);
    std::fs::write(&path, serde_json::to_string_pretty(&edited).expect("JSON")).expect("edit");
    let replayed = replay(&launched);
    assert_eq!(replayed.code(), 1, "{replayed:?}");
    assert!(
        replayed.stdout.contains(&format!(
            "summary.json messages.sent: recorded {}, recomputed {sent}",
            sent + 1
        )),
        "{replayed:?}"
    );
    // A folder that is not a run.
    let not_a_run = replay(&scenarios);
    assert_eq!(not_a_run.code(), 2, "{not_a_run:?}");
    assert!(
        not_a_run.stderr.contains("not a run folder"),
        "{not_a_run:?}"
    );
}

/// Unmounts a file system when dropped.
struct Unmount(std::path::PathBuf);

impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

#[test]
fn a_full_disk_stops_the_run_at_once_and_an_unusable_folder_before_it_starts() {
    let scenario = repo("tests/fixtures/launch-kill.toml");
    let scenario = scenario.to_str().expect("utf-8 path");
    // A run folder under a regular file cannot be made: said before anything starts, a usage
    // error (docs/RUN-FOLDER.md).
    let file = fresh_dir("recording-not-a-folder");
    std::fs::write(&file, "a file").expect("write a file");
    let under_a_file = file.join("run");
    let refused = run(&[
        "launch",
        scenario,
        "--out",
        under_a_file.to_str().expect("utf-8"),
    ]);
    assert_eq!(refused.code(), 2, "{refused:?}");
    assert!(
        refused.stderr.contains(&*file.to_string_lossy()),
        "{refused:?}"
    );
    std::fs::remove_file(&file).expect("clean up");

    // A disk that fills mid-run: a 512 KiB tmpfs (the test machines run as root).
    let mount = fresh_dir("recording-full-disk");
    std::fs::create_dir_all(&mount).expect("a mount point");
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=512k", "flotilla-full-disk"])
        .arg(&mount)
        .status()
        .expect("run mount");
    assert!(mounted.success(), "mounting a tmpfs needs root");
    let _unmount = Unmount(mount.to_path_buf());
    let out = mount.join("run");
    let full = run(&[
        "launch",
        scenario,
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "none",
    ]);
    assert_eq!(full.code(), 3, "{full:?}");
    let last = full.stderr.lines().last().unwrap_or_default();
    assert!(
        last.contains("run.mcap") && last.contains("No space left on device"),
        "the error names the file and the cause: {full:?}"
    );
    // The launcher still tries to write the run up to there; on a full disk that fails too,
    // and the message says so.
    if out.join("summary.json").exists() {
        assert_eq!(summary(&out)["complete"], false);
    } else {
        assert!(last.contains("failed too"), "{last}");
    }
    assert_no_process_left(&out);
}

//! Numbers and files at the edge: every out-of-range value or unreadable file is refused with
//! exit 2 and one error line that names the limit, before anything of its size is allocated,
//! and never with a panic. (The peak memory of each case is measured by hand with
//! `/usr/bin/time -v`, not asserted here.)

use std::path::Path;
use std::process::Command;

use crate::support::*;

/// Asserts that `finished` is a refusal: exit 2, one `error:` line containing `limit`, no
/// panic and nothing on stdout. Clap follows its one error line with a blank line and
/// "For more information, try '--help'.", which are not counted.
fn assert_refused(finished: &Finished, limit: &str) {
    assert_eq!(finished.code(), 2, "{finished:?}");
    let said: Vec<&str> = finished
        .stderr
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information"))
        .collect();
    assert_eq!(said.len(), 1, "one line expected: {finished:?}");
    assert!(
        said[0].starts_with("error: ") && said[0].contains(limit),
        "the line names {limit:?}: {finished:?}"
    );
    for panic_text in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!finished.stderr.contains(panic_text), "{finished:?}");
    }
    assert!(finished.stdout.is_empty(), "{finished:?}");
}

fn text(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// Makes a FIFO at `path` with the system's `mkfifo`.
fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(status.success(), "mkfifo {}", path.display());
}

const SECONDS_RANGE: &str = "outside 0.1 s … 86400 s";
const AGENTS_RANGE: &str = "1…10000 (scenario::MAX_AGENTS";

#[test]
fn a_lease_or_timeout_out_of_range_is_a_usage_error_naming_the_range() {
    let scenario = repo("scenarios/consensus-six.toml");
    let scenario = text(&scenario);
    let process = [
        "--scenario",
        scenario,
        "--run-id",
        "edges",
        "--router",
        "tcp/127.0.0.1:9",
    ];
    let cases: Vec<Vec<&str>> = vec![
        vec!["launch", scenario, "--lease", "1e30"],
        vec!["launch", scenario, "--external-timeout", "1e30"],
        vec!["launch", scenario, "--lease", "NaN"],
        [&["agent", "--id", "1"][..], &process, &["--lease", "1e30"]].concat(),
        [&["supervisor"][..], &process, &["--lease", "1e30"]].concat(),
        vec!["router", "--lease=-inf"],
    ];
    for args in cases {
        let finished = run(&args);
        assert_refused(&finished, SECONDS_RANGE);
    }
}

#[test]
fn agent_ids_and_counts_above_the_maximum_are_refused_before_anything_is_made() {
    let dir = fresh_dir("edges-agents");
    std::fs::create_dir_all(&dir).expect("test folder");
    let scenario = repo("scenarios/consensus-six.toml");
    let certs = dir.join("certs");
    let out = dir.join("run");
    let finished = run(&[
        "launch",
        text(&scenario),
        "--external",
        "1-4294967295",
        "--out",
        text(&out),
    ]);
    assert_refused(&finished, "agent id 4294967295 is outside 1…10000");
    assert!(!out.exists(), "no run folder");

    let finished = run(&["certs", "make", text(&certs), "--agents", "4294967295"]);
    assert_refused(&finished, AGENTS_RANGE);
    assert!(!certs.exists(), "nothing written, not even ca.*");

    let finished = run(&[
        "agent",
        "--scenario",
        text(&scenario),
        "--run-id",
        "edges",
        "--router",
        "tcp/127.0.0.1:9",
        "--id",
        "4294967295",
    ]);
    assert_refused(&finished, AGENTS_RANGE);
}

#[test]
fn a_scenario_of_ten_million_agents_is_refused_at_validation() {
    let dir = fresh_dir("edges-many");
    let scenario = write_scenario(
        &dir,
        "many.toml",
        "name = \"many\"\n[run]\nduration = 0.01\n[topology]\nkind = \"bidirectional-ring\"\nagents = 10000000\n[consensus]\ninitial = [0.5]\n",
    );
    let finished = run(&["validate", text(&scenario)]);
    assert_refused(
        &finished,
        "many.toml:6:10: 10000000 agents are more than the 10000",
    );
    assert!(
        finished.stderr.contains("scenario::MAX_AGENTS"),
        "{finished:?}"
    );
}

#[test]
fn a_scenario_file_over_the_size_limit_is_refused_before_it_is_read() {
    let dir = fresh_dir("edges-big");
    std::fs::create_dir_all(&dir).expect("test folder");
    // 100 MB, sparse: the loader refuses it by its size, without reading a byte.
    let big = dir.join("big.toml");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(100 * 1024 * 1024))
        .expect("a 100 MB file");
    let finished = run(&["validate", text(&big)]);
    assert_refused(
        &finished,
        "it is 104857600 bytes, more than the 4194304 bytes (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES)",
    );
    // One byte over, as real text: the same.
    let over = dir.join("over.toml");
    let mut text_over = String::from("name = \"over\"\n");
    while text_over.len() <= scenario::MAX_SCENARIO_BYTES {
        text_over.push_str("# padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&over, &text_over).expect("write");
    let finished = run(&["launch", text(&over), "--out", text(&dir.join("run"))]);
    assert_refused(&finished, "scenario::MAX_SCENARIO_BYTES");
    assert!(!dir.join("run").exists(), "no run folder");
}

#[test]
fn a_scenario_that_is_a_fifo_a_device_or_a_folder_is_refused_without_blocking() {
    let dir = fresh_dir("edges-special");
    std::fs::create_dir_all(&dir).expect("test folder");
    let fifo = dir.join("fifo.toml");
    mkfifo(&fifo);
    for (path, kind) in [
        (fifo.as_path(), "a FIFO"),
        (Path::new("/dev/zero"), "a device"),
        (dir.as_ref(), "a directory"),
    ] {
        let finished = run(&["validate", text(path)]);
        assert_refused(&finished, &format!("it is {kind}"));
    }
}

#[test]
fn replay_refuses_a_run_mcap_that_is_a_fifo_without_blocking() {
    let dir = fresh_dir("edges-replay-fifo");
    std::fs::create_dir_all(&dir).expect("test folder");
    mkfifo(&dir.join("run.mcap"));
    // A reader that blocked on the FIFO would be killed by the hang guard and fail the test.
    let finished = run(&["replay", text(&dir)]);
    assert_refused(
        &finished,
        "run.mcap: it is a FIFO (named pipe), not a regular file",
    );
}

#[test]
fn replay_refuses_a_recorded_file_that_is_a_fifo() {
    let dir = fresh_dir("edges-replay-csv");
    let scenario = write_scenario(
        &dir,
        "pair.toml",
        "name = \"pair\"\n[run]\nduration = 0.5\n[consensus]\ninitial = [0.0, 1.0]\n",
    );
    let out = dir.join("run");
    simulate(&scenario, &out, 0);
    let csv = out.join("telemetry.csv");
    std::fs::remove_file(&csv).expect("remove telemetry.csv");
    mkfifo(&csv);
    let finished = run(&["replay", text(&out)]);
    assert_refused(
        &finished,
        "telemetry.csv: it is a FIFO (named pipe), not a regular file",
    );
}

#[test]
fn a_launch_whose_resolved_scenario_is_over_the_size_limit_is_refused_before_it_starts() {
    // A 3.8 MiB file whose resolved form, which every child reads, writes each `1e5` out as
    // `100000.0`: 7.6 MiB.
    let dir = fresh_dir("edges-resolved");
    let row = format!("[{}]", vec!["1e5"; 400_000].join(", "));
    let scenario = write_scenario(
        &dir,
        "wide.toml",
        &format!(
            "name = \"wide\"\n[run]\nduration = 0.1\n[topology]\nkind = \"ring\"\nagents = 2\n[consensus]\ninitial = [{row}, {row}]\n"
        ),
    );
    let out = dir.join("run");
    let finished = run(&["launch", text(&scenario), "--out", text(&out)]);
    assert_refused(
        &finished,
        "bytes, more than the 4194304 (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES)",
    );
    assert!(
        finished
            .stderr
            .contains("the resolved scenario every process reads"),
        "{finished:?}"
    );
    assert!(!out.exists(), "no run folder, no process: nothing started");
}

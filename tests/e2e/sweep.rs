//! `flotilla sweep` (docs/EXPERIMENTS.md): the grid of a scenario's keys as run folders, their
//! measures in `points.csv` and `sweep.json`, and a resume that runs nothing twice.
//!
//! The command — consensus-six over `links.dropout=0,0.2,0.4` with seeds 1…3 — writes
//! nine rows; without dropout the rate fitted to the disagreement's envelope is the sampled
//! law's rate within 1 %, with dropout it is the expected graph's within 10 %; the same
//! command again skips every point. A key the scenario does not have is refused before
//! anything runs, naming it, and a two-point `--mode launch` sweep runs its points as
//! launches.

use std::path::Path;

use crate::support::*;
use serde_json::Value;

/// The columns of item 2 of the issue, in this order, for a run of information-only agents.
const COLUMNS: [&str; 12] = [
    "links.dropout",
    "seed",
    "exit",
    "converged",
    "final_disagreement",
    "time_to_1e-3",
    "rate_measured",
    "rate_predicted",
    "converged_predicted",
    "late_percent",
    "messages_dropped",
    "run",
];

/// `points.csv` as a header and rows of cells.
fn points(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("points.csv"))
        .unwrap_or_else(|e| panic!("{}/points.csv: {e}", dir.display()));
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader
        .headers()
        .expect("a header")
        .iter()
        .map(str::to_owned)
        .collect();
    let rows = reader
        .records()
        .map(|r| r.expect("a row").iter().map(str::to_owned).collect())
        .collect();
    (header, rows)
}

/// `flotilla sweep args…`, asserting exit code `code`.
fn sweep(args: &[&str], code: i32) -> Finished {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    let finished = run(&all);
    assert_eq!(
        finished.code(),
        code,
        "flotilla {all:?}\nstdout:\n{}\nstderr:\n{}",
        finished.stdout,
        finished.stderr
    );
    finished
}

#[test]
fn a_dropout_sweep_of_consensus_six_tabulates_nine_runs_and_resumes_without_running_any() {
    let dir = fresh_dir("sweep-dropout");
    let scenario = repo("scenarios/consensus-six.toml");
    let args = [
        scenario.to_str().expect("utf-8"),
        "--set",
        "links.dropout=0,0.2,0.4",
        "--seeds",
        "3",
        "--out",
        dir.to_str().expect("utf-8"),
    ];
    let first = sweep(&args, 0);
    eprintln!("first sweep: {:.1} s", first.elapsed.as_secs_f64());
    let (header, rows) = points(&dir);
    assert_eq!(header, COLUMNS);
    assert_eq!(rows.len(), 9, "{rows:?}");
    let column = |name: &str| COLUMNS.iter().position(|c| *c == name).expect("a column");
    let number = |row: &[String], name: &str| -> f64 {
        row[column(name)]
            .parse()
            .unwrap_or_else(|e| panic!("{name} = {:?}: {e}", row[column(name)]))
    };
    let mut seen = Vec::new();
    for row in &rows {
        let dropout = number(row, "links.dropout");
        let seed = number(row, "seed");
        seen.push((dropout, seed));
        let measured = number(row, "rate_measured");
        let predicted = number(row, "rate_predicted");
        let error = (measured - predicted).abs() / predicted;
        // The sampled law's rate without dropout; the expected graph's (each weight times
        // 1 − dropout) with it, which the random graphs of one run follow less closely.
        let allowed = if dropout == 0.0 { 0.01 } else { 0.10 };
        assert!(
            error < allowed,
            "dropout {dropout}, seed {seed}: measured {measured}, predicted {predicted}"
        );
        assert_eq!(row[column("converged")], "true");
        assert!(number(row, "time_to_1e-3") > 0.0);
        assert!(number(row, "final_disagreement") < 1e-3);
        assert_eq!(
            row[column("late_percent")],
            "",
            "simulate has no late updates"
        );
        let dropped = number(row, "messages_dropped");
        assert_eq!(dropped == 0.0, dropout == 0.0, "dropped {dropped}");
        let run_folder = dir.join(&row[column("run")]);
        let summary = summary(&run_folder);
        assert_eq!(
            summary["measures"]["rate_measured"].as_f64(),
            Some(measured),
            "the row is the run's summary"
        );
        assert_eq!(
            summary["expect"]["passed"] == Value::Bool(true),
            row[column("exit")] == "0"
        );
    }
    let expected: Vec<(f64, f64)> = [0.0, 0.2, 0.4]
        .iter()
        .flat_map(|d| [1.0, 2.0, 3.0].map(|s| (*d, s)))
        .collect();
    assert_eq!(seen, expected);
    let rates = |dropout: f64| -> Vec<f64> {
        rows.iter()
            .filter(|r| number(r, "links.dropout") == dropout)
            .map(|r| number(r, "rate_measured"))
            .collect()
    };
    assert!(
        rates(0.2)
            .iter()
            .all(|r| rates(0.0).iter().all(|r0| r < r0))
    );
    assert!(
        rates(0.4)
            .iter()
            .all(|r| rates(0.2).iter().all(|r2| r < r2))
    );
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).expect("sweep.json"))
            .expect("sweep.json is JSON");
    assert_eq!(json["rows"].as_array().map(Vec::len), Some(9));
    assert_eq!(json["columns"], serde_json::json!(COLUMNS));
    let command: Vec<&str> = json["command"]
        .as_array()
        .expect("the command line")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert_eq!(command[1], "sweep");
    assert_eq!(command[2..], args);
    assert!(json["flotilla_version"].is_string());
    assert!(
        dir.join("plots/rate_measured-vs-links.dropout.png")
            .is_file()
    );
    let folders = |dir: &Path| -> Vec<_> {
        let mut names: Vec<_> = std::fs::read_dir(dir.join("runs"))
            .expect("runs/")
            .map(|e| {
                let e = e.expect("an entry");
                let modified = e
                    .path()
                    .join("summary.json")
                    .metadata()
                    .and_then(|m| m.modified())
                    .expect("a summary");
                (e.file_name(), modified)
            })
            .collect();
        names.sort();
        names
    };
    let before = folders(&dir);
    assert_eq!(before.len(), 9);
    let csv_before = std::fs::read_to_string(dir.join("points.csv")).expect("points.csv");

    // The same command again: every point is finished, none runs.
    let second = sweep(&args, 0);
    eprintln!("second sweep: {:.1} s", second.elapsed.as_secs_f64());
    assert!(
        second.stdout.contains("skipped 9 finished points")
            && second.stdout.contains("nothing to run"),
        "{}",
        second.stdout
    );
    assert!(!second.stdout.contains("point --set"), "{}", second.stdout);
    assert_eq!(folders(&dir), before, "no run folder was written again");
    assert_eq!(
        std::fs::read_to_string(dir.join("points.csv")).expect("points.csv"),
        csv_before
    );
}

#[test]
fn a_key_the_scenario_does_not_have_is_refused_before_anything_runs() {
    let dir = fresh_dir("sweep-bad-key");
    let scenario = repo("scenarios/consensus-six.toml");
    let out = dir.to_str().expect("utf-8");
    let scenario = scenario.to_str().expect("utf-8");
    let refused = sweep(&[scenario, "--set", "links.dropotu=0,0.2", "--out", out], 2);
    assert!(
        refused.stderr.contains("--set links.dropotu=0") && refused.stderr.contains("dropout"),
        "{}",
        refused.stderr
    );
    // A value out of range, after a good one: still nothing runs.
    let refused = sweep(&[scenario, "--set", "links.dropout=0,1.5", "--out", out], 2);
    assert!(
        refused.stderr.contains("--set links.dropout=1.5"),
        "{}",
        refused.stderr
    );
    let refused = sweep(
        &[
            scenario,
            "--set",
            "run.seed=1,2",
            "--seeds",
            "2",
            "--out",
            out,
        ],
        2,
    );
    assert!(refused.stderr.contains("--seeds"), "{}", refused.stderr);
    assert!(!dir.exists(), "a refused sweep writes nothing");
}

#[test]
fn a_launch_sweep_runs_its_points_as_launches_one_after_another() {
    let dir = fresh_dir("sweep-launch");
    let scenario = repo("scenarios/consensus-six.toml");
    let finished = sweep(
        &[
            scenario.to_str().expect("utf-8"),
            "--set",
            "consensus.gamma=1.0,2.0",
            "--set",
            "run.duration=2.0",
            "--mode",
            "launch",
            "--out",
            dir.to_str().expect("utf-8"),
        ],
        0,
    );
    eprintln!("launch sweep: {:.1} s", finished.elapsed.as_secs_f64());
    let (header, rows) = points(&dir);
    assert_eq!(rows.len(), 2);
    let column = |name: &str| header.iter().position(|c| c == name).expect("a column");
    for row in &rows {
        let run_folder = dir.join(&row[column("run")]);
        // A launch's folder: its processes' logs, none of them left running.
        assert_no_process_left(&run_folder);
        let late: f64 = row[column("late_percent")]
            .parse()
            .expect("late % of a launch");
        assert!((0.0..=100.0).contains(&late));
        assert_eq!(row[column("messages_dropped")], "0");
        let rate: f64 = row[column("rate_predicted")].parse().expect("a rate");
        let gamma: f64 = row[column("consensus.gamma")].parse().expect("gamma");
        // The continuous law's rate is γ·min|Re λ|: twice as fast at γ = 2.
        assert!(rate > 0.0 && gamma > 0.0);
    }
    let rate = |i: usize| -> f64 { rows[i][column("rate_predicted")].parse().expect("a rate") };
    assert!(
        (rate(1) / rate(0) - 2.0).abs() < 0.02,
        "{} {}",
        rate(0),
        rate(1)
    );
}

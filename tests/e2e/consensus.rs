//! `flotilla launch` of the Sec. 3.3.1 example (consensus-six): the distributed run gives the
//! reference's numbers exactly (docs/PROTOCOL.md §9), and two launches give identical numbers.

use crate::support::*;

#[test]
fn consensus_six_launch_equals_simulate_and_is_reproducible() {
    let scenario = repo("scenarios/consensus-six.toml");
    let first = fresh_dir("consensus-six-launch-1");
    let second = fresh_dir("consensus-six-launch-2");
    let reference = fresh_dir("consensus-six-simulate");
    let launched = launch(&scenario, &first, 0);
    simulate(&scenario, &reference, 0);
    let (one, reference_summary) = (summary(&first), summary(&reference));
    assert_launch_equals_simulate(&one, &reference_summary);
    assert_eq!(one["expect"]["passed"], true);
    // Both report how they kept time: the launch per agent and per link, the reference its pace.
    assert_eq!(one["timing"]["clock"], "stepped");
    assert_eq!(reference_summary["timing"]["clock"], "reference");
    for s in [&one, &reference_summary] {
        assert!(s["timing"]["ticks_per_second"].as_f64().expect("ticks/s") > 0.0);
    }
    let agents = one["timing"]["agents"].as_array().expect("per agent");
    assert_eq!(agents.len(), 6);
    assert!(
        agents
            .iter()
            .all(|a| a["updates"]["due"] == a["updates"]["done"])
    );
    assert!(one["timing"]["slowest_tick"]["agent"].as_u64().is_some());
    assert!(
        launched.stdout.contains("run id: consensus-six-"),
        "{}",
        launched.stdout
    );
    // Stepped: the table shows the work per tick, not wall periods beside simulated ones.
    assert!(
        launched.stdout.contains("work per tick (wall, mean)")
            && !launched.stdout.contains("period p50/p99/max")
            && !launched.stdout.contains("message age at use"),
        "{}",
        launched.stdout
    );

    launch(&scenario, &second, 0);
    let two = summary(&second);
    assert_eq!(
        finals(&one),
        finals(&two),
        "two stepped launches of one scenario must give identical numbers"
    );
    for counter in ["sent", "received", "dropped", "rejected"] {
        assert_eq!(
            one["messages"][counter], two["messages"][counter],
            "{counter}"
        );
    }
    // The bytes differ by the width of the send times each message carries (docs/PROTOCOL.md
    // §9.8), a few bytes in hundreds.
    let bytes = |s: &serde_json::Value| s["messages"]["bytes_sent"].as_f64().expect("bytes");
    let (a, b) = (bytes(&one), bytes(&two));
    assert!((a - b).abs() <= 0.01 * a, "bytes sent {a} and {b}");
    // Byte-identical telemetry: same samples, same order (sorted by tick and agent).
    let telemetry = |dir: &std::path::Path| {
        std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv")
    };
    assert_eq!(telemetry(&first), telemetry(&second));
    assert_eq!(telemetry(&first), telemetry(&reference));
    assert_eq!(events(&first), events(&reference));

    // Every child read the resolved scenario the launcher wrote, and logged into logs/.
    let resolved = std::fs::read_to_string(first.join("scenario.toml")).expect("scenario.toml");
    assert!(resolved.contains("consensus-six"));
    let names: Vec<String> = child_pids(&first).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names.len(), 7, "{names:?}");
    assert!(names.contains(&"supervisor".to_owned()));
    for i in 1..=6 {
        assert!(names.contains(&format!("agent-{i}")), "{names:?}");
        assert!(first.join(format!("logs/agent-{i}.log")).exists());
    }
}

#[test]
fn a_bad_scenario_is_exit_code_2_and_starts_nothing() {
    let dir = fresh_dir("bad-scenario");
    let scenario = write_scenario(&dir, "bad.toml", "name = \"bad\"\n[run]\nduration = -1.0\n");
    let out = dir.join("run");
    let finished = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(finished.code(), 2, "{}", finished.stderr);
    assert!(finished.stderr.contains("bad.toml"), "{}", finished.stderr);
    assert!(!out.exists(), "nothing is created for a bad scenario");
}

#[test]
fn a_failed_expectation_is_exit_code_1_with_a_full_run_folder() {
    let dir = fresh_dir("expect-fails");
    // Three agents on a line with 2 s to agree: far from consensus, so the check fails.
    let scenario = write_scenario(
        &dir,
        "expect-fails.toml",
        r#"
name = "expect-fails"
[run]
dt = 0.01
duration = 2.0
[topology]
kind = "line"
agents = 3
[consensus]
initial = [0.0, 1.0, 2.0]
[expect]
consensus_within = 1e-9
"#,
    );
    let out = dir.join("run");
    launch(&scenario, &out, 1);
    let s = summary(&out);
    assert_eq!(s["expect"]["passed"], false);
    assert!(out.join("telemetry.csv").exists());
}

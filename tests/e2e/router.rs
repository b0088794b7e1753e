//! Multi-host layout on one host: a standalone `flotilla router`, and `flotilla launch
//! --router` using it instead of its embedded router (docs/PROTOCOL.md §1).

use std::process::Command;

use crate::support::*;

#[test]
fn launch_through_a_standalone_router_gives_the_same_numbers() {
    let (mut router, endpoint, lines) = start_router(&["--listen", "tcp/127.0.0.1:0"]);
    assert!(endpoint.starts_with("tcp/127.0.0.1:"), "{endpoint}");

    let scenario = repo("tests/fixtures/launch-kill.toml");
    let launched = fresh_dir("router-launch");
    let simulated = fresh_dir("router-simulate");
    let finished = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        launched.to_str().expect("utf-8"),
        "--router",
        &endpoint,
        "--progress",
        "none",
    ]);
    assert_eq!(finished.code(), 0, "{}", finished.stderr);
    assert_no_process_left(&launched);
    simulate(&scenario, &simulated, 0);
    assert_launch_equals_simulate(&summary(&launched), &summary(&simulated));

    let status = Command::new("kill")
        .args(["-INT", &router.0.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let exit = router.0.wait().expect("wait for the router");
    assert_eq!(exit.code(), Some(0), "router output: {rest:?}");
    assert!(rest.iter().any(|l| l.contains("SIGINT")), "{rest:?}");
}

#[test]
fn a_malformed_router_endpoint_is_a_usage_error() {
    let scenario = repo("tests/fixtures/launch-kill.toml");
    let out = fresh_dir("bad-router");
    let finished = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--router",
        "definitely not an endpoint",
    ]);
    assert_eq!(finished.code(), 2, "{}", finished.stderr);
    assert!(finished.stderr.contains("--router"), "{}", finished.stderr);
    assert!(!out.exists(), "bad input creates no run folder");
}

#[test]
fn a_zenoh_config_file_is_passed_to_every_child() {
    let dir = fresh_dir("zenoh-config");
    std::fs::create_dir_all(&dir).expect("folder");
    let config = dir.join("client.json5");
    std::fs::write(
        &config,
        "{ mode: \"client\", scouting: { multicast: { enabled: false } },\n  connect: { timeout_ms: 30000 } }\n",
    )
    .expect("write the config");
    let scenario = repo("tests/fixtures/launch-no-supervisor.toml");
    let out = dir.join("run");
    let finished = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--zenoh-config",
        config.to_str().expect("utf-8"),
        "--progress",
        "none",
    ]);
    assert_eq!(finished.code(), 0, "{}", finished.stderr);
    assert_no_process_left(&out);
    assert_eq!(summary(&out)["agents_alive"], 4);

    let broken = dir.join("broken.json5");
    std::fs::write(&broken, "{ mode: ").expect("write");
    let refused = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        dir.join("run-broken").to_str().expect("utf-8"),
        "--zenoh-config",
        broken.to_str().expect("utf-8"),
    ]);
    assert_eq!(refused.code(), 2, "{}", refused.stderr);
    assert!(
        refused.stderr.contains("broken.json5"),
        "{}",
        refused.stderr
    );
}

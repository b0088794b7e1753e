//! The run folder of a spacecraft formation (Sec. 4.2), written from a reference run: the
//! formation block of `summary.json` with its checks, the named telemetry columns and the
//! figures the law describes.

use laws::Scenario;
use rundata::Collect;

/// A small formation that completes its two patterns: three spacecraft, a turn then an
/// expansion, with its self-checks.
const TEXT: &str = r#"
name = "trio"
[run]
dt = 0.1
duration = 120
[vehicle]
model = "spacecraft"
mass = 10
inertia = 2
[vehicle.tracking]
rise_time = 5
[formation]
places = [[0, 0, 10], [10, 0, 0], [-10, 0, 0]]
position_errors = [0.5, 0, 0]
[formation.gains]
rise_time = 10
sync_stiffness = 0.03
sync_damping = 0.1
[[pattern]]
attitude = { axis = [0, 0, 1], angle_deg = 20 }
[[pattern]]
expansion = 1.2
[sequencer]
check_every = 0.5
lookahead = 0.2
hold = 2
goal_within = 0.01
sync_within = 0.01
tracking_within = 0.05
[expect]
patterns_completed = 2
coordination_within = 1e-4
tracking_within = 1e-3
"#;

#[test]
fn a_formation_run_folder_has_the_formation_block_checks_columns_and_plots() {
    let scenario = Scenario::from_toml_str(TEXT, "trio.toml").unwrap();
    let mut collect = Collect::default();
    let end = reference::simulate_agents(&scenario, &mut collect).unwrap();
    let run = record::RunData {
        scenario: &scenario,
        samples: &collect.samples,
        events: &collect.events,
        detections: &collect.detections,
        counters: end.counters,
        wall_seconds: 0.0,
        timings: record::Timings::Reference,
        reference: None,
        end: record::RunEnd::Complete,
        alone: None,
        simulate: &reference::collect,
    };
    let dir = std::env::temp_dir().join(format!("flotilla-formation-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let summary = record::write_run_folder(&dir, &run).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let f = &json["formation"];
    assert_eq!(f["patterns_total"], 2);
    assert_eq!(f["patterns_completed"], end.patterns_completed as u64);
    assert_eq!(end.patterns_completed, 2, "{:?}", end.patterns);
    let starts: Vec<f64> = f["patterns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["started_at"].as_f64().unwrap())
        .collect();
    assert_eq!(starts[0], 0.0);
    let second = end.patterns[1].start_tick as f64 * 0.1;
    assert!((starts[1] - second).abs() < 1e-9);
    // the initial position error is the largest tracking error; it decays
    let max = f["max_position_error_m"].as_f64().unwrap();
    assert!((max - 0.5).abs() < 1e-9, "{max}");
    assert!(f["final_tracking_error"].as_f64().unwrap() < 1e-3);
    assert!(
        f["max_coordination_error"].as_f64().unwrap()
            >= f["final_coordination_error"].as_f64().unwrap()
    );
    assert_eq!(f["vehicles"].as_array().unwrap().len(), 3);
    assert!(
        f.get("relative").is_none(),
        "Fig. 4.8 needs nine spacecraft"
    );
    let names: Vec<&str> = summary
        .expect
        .checks
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "patterns_completed",
            "coordination_within",
            "tracking_within"
        ]
    );
    assert!(summary.expect.passed, "{:?}", summary.expect.checks);
    let telemetry = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
    let header = telemetry.lines().next().unwrap();
    assert!(header.starts_with("time,tick,agent,xi_r_F_x,"), "{header}");
    assert!(header.contains(",state_q_w,") && header.contains(",control_tau_z,"));
    assert_eq!(header.split(',').count(), 3 + 19 + 13 + 13 + 6 + 3);
    let rows = telemetry.lines().nth(1).unwrap().split(',').count();
    assert_eq!(rows, header.split(',').count());
    if record::ensure_font().is_ok() {
        for plot in [
            "coordination-error",
            "tracking-errors",
            "control-effort",
            "trajectories",
        ] {
            assert!(dir.join(format!("plots/{plot}.png")).exists(), "{plot}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unfinished_sequence_fails_its_check() {
    let short = TEXT.replace("duration = 120", "duration = 20");
    let scenario = Scenario::from_toml_str(&short, "trio.toml").unwrap();
    let mut collect = Collect::default();
    let end = reference::simulate_agents(&scenario, &mut collect).unwrap();
    let run = record::RunData {
        scenario: &scenario,
        samples: &collect.samples,
        events: &collect.events,
        detections: &collect.detections,
        counters: end.counters,
        wall_seconds: 0.0,
        timings: record::Timings::Reference,
        reference: None,
        end: record::RunEnd::Complete,
        alone: None,
        simulate: &reference::collect,
    };
    let summary = record::summarize(&run);
    let check = &summary.expect.checks[0];
    assert_eq!(
        (check.name.as_str(), check.passed),
        ("patterns_completed", false)
    );
    assert!(!summary.expect.passed);
}

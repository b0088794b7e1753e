//! `[uavs]`: defaults, what the shipped trail scenarios hold, the agents it builds and the
//! resolved round trip. (The error cases are the `uavs-*` fixtures under
//! `tests/fixtures/invalid/`.)

use std::fs;
use std::path::Path;

use control::uav::{TrackingError, UavParams};
use laws::consensus::Scheme;
use laws::study::uav::UavPlant;
use laws::uav_trail::Uavs;
use laws::{AnyLaw, Scenario};
use scenario::FaultKind;
use wire::AgentId;

fn load(file: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Scenario::from_toml_str(&text, file).unwrap_or_else(|e| panic!("{e}"))
}

fn parse(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "t.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn round_trip(s: &Scenario) {
    let text = s.to_resolved_toml();
    let again =
        Scenario::from_toml_str(&text, "resolved.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&again, s, "{text}");
    assert_eq!(again.to_resolved_toml(), text, "resolving twice differs");
}

fn trail(s: &Scenario) -> &Uavs {
    match &s.law {
        AnyLaw::UavTrail(law) => &law.uavs,
        other => panic!("the scenario has no [uavs]: {other:?}"),
    }
}

const CLOCK: &str = "name = \"t\"\n[run]\ndt = 0.02\nduration = 10.0\n[consensus]\ninitial = [0.0, 0.0, 0.0]\ninput = [\"1\"]\n";
const REFERENCE: &str =
    "[uavs.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]]\nspeeds = 10.0\n";

#[test]
fn a_bare_uavs_section_is_table_5_1_on_the_autopilot_plant_with_zero_errors() {
    let s = parse(&format!("{CLOCK}{REFERENCE}"));
    let u = trail(&s);
    assert_eq!(u.params(), UavParams::table_5_1());
    assert_eq!(u.plant, UavPlant::Autopilot);
    assert_eq!(u.spacing_secs(), 5.0);
    assert_eq!(u.initial_errors(), vec![TrackingError::default(); 3]);
    assert_eq!(u.initial_speed(), u.reference.trajectory().sample(0.0).v);
    assert_eq!(u.initial_speed(), 10.0);
    round_trip(&s);
}

#[test]
fn a_scenario_without_uavs_is_plain_consensus() {
    let s = parse(CLOCK);
    assert!(matches!(s.law, AnyLaw::Consensus(_)));
    assert!(!s.to_resolved_toml().contains("[uavs"));
}

#[test]
fn the_kinematic_plant_writes_no_airspeed_and_keeps_the_reference_speed() {
    let text = format!(
        "{CLOCK}[uavs]\nplant = \"kinematic\"\nspacing = 0.5\n[uavs.reference]\nstart = [0.0, 0.0, 1.0]\npieces = [[11.0, 0.0, 3.0], [10.0, 0.2, 8.0]]\n"
    );
    let s = parse(&text);
    let u = trail(&s);
    assert_eq!(u.plant, UavPlant::Kinematic);
    assert_eq!(u.initial_speed(), 11.0);
    assert_eq!(u.reference.pieces.as_ref().map(|p| p.len()), Some(2));
    let resolved = s.to_resolved_toml();
    assert!(resolved.contains("plant = \"kinematic\""), "{resolved}");
    assert!(!resolved.contains("initial_speed"), "{resolved}");
    round_trip(&s);
}

#[test]
fn the_slots_follow_the_file_spacing_with_uav_1_leading() {
    let s = parse(&format!("{CLOCK}[uavs]\nspacing = 6.0\n{REFERENCE}"));
    let u = trail(&s);
    let slots: Vec<f64> = (0..3).map(|i| u.slot_time(i, 1.5)).collect();
    assert_eq!(slots, vec![13.5, 7.5, 1.5]);
}

#[test]
fn the_limits_table_bounds_the_reference() {
    // 10 m/s is inside Table 5.1's [9.5, 11.5] but not inside [12.0, 18.0].
    let text = format!(
        "{CLOCK}[uavs]\n[uavs.limits]\nv_min = 10.0\nv_max = 20.0\neps_v = 2.0\n{REFERENCE}"
    );
    let e = Scenario::from_toml_str(&text, "t.toml").unwrap_err();
    assert!(
        e.message
            .contains("outside the reference range [12, 18] m/s"),
        "{e}"
    );
    let ok = text.replace("speeds = 10.0", "speeds = 15.0");
    let s = parse(&ok);
    let p = trail(&s).params();
    assert_eq!((p.limits.v_min, p.limits.v_max), (10.0, 20.0));
    assert_eq!(p.margins.eps_v_low, 2.0);
    round_trip(&s);
}

#[test]
fn every_uav_is_an_agent_whose_state_is_its_clock() {
    let s = load("uav-trail.toml");
    assert_eq!(laws::state_len(&s), Some(1));
    let spec = s.law.spec();
    assert_eq!(spec.body(), Some(laws::Body::Planar));
    assert_eq!(spec.compared(), laws::Compared::Position(2));
    assert_eq!(spec.columns(&s).first().map(String::as_str), Some("clock"));
    assert_eq!(spec.columns(&s).len(), 14);
    for agent in AgentId::all(3) {
        let law = laws::build_law(&s, agent, None).expect("builds");
        assert_eq!(law.state(), [0.0], "agent {agent}");
    }
    // A restart needs the UAV's recorded state.
    let resumed = rules::Resumed {
        xi: &[2.0],
        vehicle_state: None,
    };
    assert!(matches!(
        laws::build_law(&s, AgentId::from_index(1), Some(resumed)),
        Err(laws::LawError::Resume(_))
    ));
    let resumed = rules::Resumed {
        xi: &[2.0],
        vehicle_state: Some(&[1.0, 2.0, 0.3, 10.0]),
    };
    let law = laws::build_law(&s, AgentId::from_index(1), Some(resumed)).expect("resumes");
    assert_eq!(law.state(), [2.0]);
}

#[test]
fn the_shipped_trail_is_the_briefed_one_on_the_reference_of_uav_tracking() {
    let s = load("uav-trail.toml");
    assert_eq!(s.topology.agents(), 3);
    assert_eq!(
        (s.run.dt(), s.run.duration(), s.run.seed),
        (0.02, 60.0, 3),
        "[run]"
    );
    assert_eq!(s.record.every(), 5);
    let AnyLaw::UavTrail(law) = &s.law else {
        panic!("uav-trail.toml is a trail")
    };
    let c = &law.consensus;
    assert_eq!((c.scheme(), c.gamma()), (Scheme::Continuous, 1.0));
    assert_eq!(c.initial(), vec![vec![0.0]; 3]);
    let mut u = [0.0];
    c.input_at(17.0, &mut u);
    assert_eq!(u, [1.0]);
    let u = trail(&s);
    assert_eq!(u.plant, UavPlant::Autopilot);
    assert_eq!(u.spacing_secs(), 6.0);
    assert_eq!(u.initial_speed(), 10.0);
    let errors: Vec<[f64; 3]> = u
        .initial_errors()
        .iter()
        .map(|e| [e.x_e, e.y_e, e.heading_e])
        .collect();
    assert_eq!(
        errors,
        vec![[-12.0, 6.0, 0.25], [8.0, -6.0, -0.2], [-5.0, -10.0, 0.1]]
    );
    // Table 5.1 exactly as the single-UAV study writes it, and the same reference.
    let tracking = load("uav-tracking.toml");
    let AnyLaw::Study(study) = &tracking.law else {
        panic!("uav-tracking.toml is a study")
    };
    let study = study.study.uav.as_ref().expect("a [study.uav]");
    assert_eq!(u.params(), study.params());
    assert_eq!(u.params(), UavParams::table_5_1());
    assert_eq!(u.reference.waypoints, study.reference.waypoints);
    assert_eq!(u.reference.trajectory(), study.reference.trajectory());
    // The lead UAV flies 2 · 6 s ahead of the clock: the path outlasts run + offset (plus the
    // clocks' start), so no UAV reaches the straight continuation past the last waypoint.
    let needed = s.run.duration() + 2.0 * u.spacing_secs();
    let lasts = u.reference.trajectory().duration_s();
    assert!(lasts > needed, "the path lasts {lasts} s, needs {needed} s");
    round_trip(&s);
}

#[test]
fn the_shipped_faulty_trail_is_the_trail_with_impaired_links_and_agent_2_down() {
    let plain = load("uav-trail.toml");
    let s = load("uav-trail-faults.toml");
    assert_eq!(s.law, plain.law);
    assert_eq!(s.topology, plain.topology);
    assert_eq!(s.run, plain.run);
    assert_eq!(s.record, plain.record);
    let link = s.links.default_model();
    assert_eq!(link.dropout, 0.2);
    assert_eq!(link.delay, control::links::Delay::Fixed { secs: 0.1 });
    assert!(s.links.overrides.is_empty());
    let faults: Vec<(FaultKind, f64)> = s.faults.iter().map(|f| (f.kind(), f.at())).collect();
    assert_eq!(
        faults,
        vec![
            (FaultKind::Kill(AgentId::from_index(1)), 20.0),
            (FaultKind::Restart(AgentId::from_index(1)), 30.0)
        ]
    );
    round_trip(&s);
}

#[test]
fn the_uavs_block_is_measured_from_the_samples() {
    use rundata::Sample;
    use wire::VehicleSample;
    let s = parse(&format!("{CLOCK}{REFERENCE}"));
    let sample = |agent: usize, tick: u64, clock: f64, v_c: f64, error: f64| Sample {
        agent: AgentId::from_index(agent),
        tick,
        time: tick as f64 * 0.02,
        xi: vec![clock],
        vehicle: Some(VehicleSample {
            state: vec![0.0, 0.0, 0.0, 10.0],
            desired: vec![0.0, 0.0, 0.0, 10.0],
            controls: vec![v_c, 0.1],
            tracking_error: error,
            goal_error: 0.0,
            sync_error: 0.0,
        }),
    };
    let samples = vec![
        sample(0, 0, 0.0, 10.0, 3.0),
        sample(1, 0, 0.5, 10.0, 2.0),
        sample(2, 0, 0.1, 14.0, 1.0), // v^c above v_max = 13: outside 𝒰₁
        sample(0, 400, 8.0, 9.0, 0.25),
        sample(1, 400, 8.1, 9.0, 0.5),
        sample(2, 400, 8.0, 9.0, 0.75),
    ];
    let block = laws::uav_trail::summary(&s, trail(&s), &samples);
    assert_eq!(block.commands_outside_u1, 1);
    assert!((block.max_clock_disagreement_s - 0.5).abs() < 1e-12);
    assert!((block.final_clock_disagreement_s - 0.1).abs() < 1e-12);
    assert_eq!(block.max_position_error_second_half_m, 0.75);
    assert_eq!(block.vehicles[2].speed_command_range, [9.0, 14.0]);
    assert_eq!(block.vehicles[0].final_position_error_m, 0.25);
}

#[test]
fn the_uav_tables_mean_the_same_in_uavs_and_in_the_uav_study() {
    let meaning = |text: String| {
        let e = Scenario::from_toml_str(&text, "t.toml").unwrap_err();
        e.message
            .split_once(": expected ")
            .map(|(_, m)| m.to_string())
            .unwrap_or_else(|| panic!("no meaning in {e}"))
    };
    for (table, key) in [
        ("limits", "omega_max"),
        ("limits", "eps_v"),
        ("controller", "gamma2"),
        ("controller", "eta_v"),
        ("autopilot", "alpha_psi"),
    ] {
        let trail = meaning(format!("{CLOCK}{REFERENCE}[uavs.{table}]\n{key} = -1.0\n"));
        let study = meaning(format!(
            "name = \"t\"\n[run]\nduration = 1.0\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 10.0\n[study.uav.{table}]\n{key} = -1.0\n"
        ));
        assert_eq!(trail, study, "{table}.{key}");
        assert!(!trail.is_empty());
    }
}

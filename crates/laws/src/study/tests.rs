//! `[study]`: defaults, precise errors, the resolved round trip, and each study's part of the
//! run folder.

use control::satisficing::ClassK;
use rundata::{Collect, Figure};
use wire::AgentId;

use super::path::InitialPose;
use super::uav::{UavController, UavPlant};
use super::{Example, Study};
use crate::{AnyLaw, LawError, LawReport, Processes, Scenario, build_law, state_len};

fn parse(body: &str) -> Result<Scenario, scenario::ScenarioError> {
    let text = format!("name = \"t\"\n[run]\ndt = 0.01\nduration = 10.0\n{body}");
    Scenario::from_toml_str(&text, "t.toml")
}

fn study(s: &Scenario) -> &Study {
    match &s.law {
        AnyLaw::Study(law) => &law.study,
        other => panic!("not a study: {other:?}"),
    }
}

/// The error's message and its (line, column); the header above `body` has four lines.
fn error(body: &str) -> (String, isize, usize) {
    let e = parse(body).expect_err("the scenario should be rejected");
    (e.message, e.line as isize - 4, e.column)
}

fn round_trip(s: &Scenario) {
    let text = s.to_resolved_toml();
    let again =
        Scenario::from_toml_str(&text, "resolved.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&again, s, "{text}");
    assert_eq!(again.to_resolved_toml(), text, "resolving twice differs");
}

const UAV_REFERENCE: &str = "[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]]\nspeeds = 10.0\n";
const ROBOT_REFERENCE: &str =
    "[study.robot.reference]\nwaypoints = [[0.5, 0.5], [4.0, 0.8], [4.3, 4.2]]\nspeeds = 0.17\n";

fn shipped(file: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Scenario::from_toml_str(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_bare_satisficing_table_is_the_text_example_with_documented_defaults() {
    let s = parse("[study.satisficing]\n").unwrap();
    let study = study(&s);
    assert!(study.expect_claims);
    assert_eq!(study.vehicles(), 2);
    assert_eq!(s.topology.agents(), 2);
    let Some(Example::Satisficing(sat)) = study.example() else {
        panic!("not the satisficing study")
    };
    assert_eq!(sat.formation().separation_m, 10.0);
    let law = sat.law();
    assert_eq!((law.s1, law.s2, law.f_upper), (0.0, 5.0, 0.2));
    assert_eq!(
        (law.sigma, sat.cost(), sat.beta()),
        (ClassK::Square, ClassK::Square, 2.0)
    );
    assert!((sat.initial_measure() - 0.1).abs() < 1e-12);
    round_trip(&s);
}

#[test]
fn initial_measure_scales_the_errors() {
    let s = parse(
        "[study.satisficing]\ninitial_errors = [[1.0, 0.0], [0.0, 1.0]]\ninitial_measure = 0.43\npower = 1\n",
    );
    assert!(s.is_err(), "unknown key `power` must be rejected");
    let s = parse("[study.satisficing]\ninitial_errors = [[1.0, 0.0], [0.0, 1.0]]\ninitial_measure = 0.43\nsigma = 1.5\n").unwrap();
    let Some(Example::Satisficing(sat)) = study(&s).example() else {
        panic!()
    };
    assert!((sat.initial_measure() - 0.43).abs() < 1e-12);
    assert_eq!(sat.law().sigma, ClassK::Power(1.5));
    // The direction is kept: robot 1's error stays along x.
    assert_eq!(sat.initial_errors_m()[0][1], 0.0);
    round_trip(&s);
}

#[test]
fn uav_defaults_are_table_5_1_with_two_cases() {
    let s = parse(&format!("[study.uav]\n{UAV_REFERENCE}")).unwrap();
    let Some(Example::Uav(u)) = study(&s).example() else {
        panic!()
    };
    assert_eq!(u.params(), control::uav::UavParams::table_5_1());
    assert_eq!(u.plant, UavPlant::Autopilot);
    assert_eq!(u.cases.len(), 2);
    assert_eq!(s.topology.agents(), 2);
    let baseline = &u.cases[1];
    assert_eq!(baseline.controller, UavController::ClippedKanayama);
    assert_eq!(baseline.nominal_speed.as_ref().map(|v| v.get()), Some(10.5));
    assert_eq!(u.initial_speed(), 10.0);
    round_trip(&s);
}

#[test]
fn a_full_uav_table_round_trips() {
    let s = parse(
        "[study.uav]\nplant = \"kinematic\"\ncontrol_period = 0.05\n\
         [study.uav.reference]\nstart = [1.0, 2.0, 0.5]\npieces = [[10.0, 0.0, 3.0], [11.0, 0.3, 4.0]]\nthreats = [[5.0, 5.0]]\n\
         [study.uav.initial]\nerror = [3.0, -2.0, 0.4]\n\
         [study.uav.noise]\nposition = 0.5\n[study.uav.uncertainty]\nu0 = 0.01\nu1 = 0.02\n\
         [[study.uav.case]]\nname = \"ours\"\ncontroller = \"saturation\"\nnoise = true\nuncertainty = true\n\
         [[study.uav.case]]\nname = \"k\"\ncontroller = \"clipped-kanayama\"\ngains = [1.0, 0.01, 0.2]\n\
         [[study.uav.sweep]]\nname = \"near\"\ncount = 3\nposition = 10.0\nheading = 0.5\n",
    )
    .unwrap();
    let Some(Example::Uav(u)) = study(&s).example() else {
        panic!()
    };
    assert!(u.reference.pieces.is_some());
    assert!(matches!(u.initial.initial_pose(), InitialPose::Error(e) if e.x_e == 3.0));
    assert_eq!(u.reference.threats(), vec![[5.0, 5.0]]);
    round_trip(&s);
}

#[test]
fn robot_defaults_are_table_5_2_with_four_cases() {
    let s = parse(&format!(
        "[study.robot]\n{ROBOT_REFERENCE}[study.robot.controller]\nbackstepping_gain = [2.0, 3.0]\n"
    ))
    .unwrap();
    let Some(Example::Robot(r)) = study(&s).example() else {
        panic!()
    };
    assert_eq!(r.cases.len(), 4);
    assert_eq!(r.params().backstepping_gain, [[2.0, 0.0], [0.0, 3.0]]);
    assert_eq!(
        r.params().limits,
        control::robot::RobotParams::table_5_2().limits
    );
    assert_eq!(r.params(), {
        let mut p = control::robot::RobotParams::table_5_2();
        p.backstepping_gain = [[2.0, 0.0], [0.0, 3.0]];
        p
    });
    round_trip(&s);
}

#[test]
fn errors_point_at_the_offending_key_and_say_what_was_expected() {
    let cases: Vec<(String, isize, usize, &str)> = vec![
        ("[study]\n".into(), 1, 1, "names no example"),
        (format!("[study.satisficing]\n[study.robot]\n{ROBOT_REFERENCE}"), 2, 1, "more than one example"),
        ("[study.satisficing]\nf_upper = -1.0\n".into(), 2, 11, "f_upper = -1 must be > 0"),
        ("[study.satisficing]\ns_range = [5.0, 1.0]\n".into(), 2, 11, "s₁ < s₂"),
        ("[study.satisficing]\nsigma = \"cube\"\n".into(), 2, 9, "not a class-𝒦 function"),
        ("[study.satisficing]\nnu_fraction = 1.0\n".into(), 2, 15, "in [0, 1)"),
        ("[study.satisficing]\ninitial_errors = [[0.0, 0.0]]\n".into(), 2, 18, "expected 2"),
        ("[study.satisficing]\ninitial_errors = [[0.0, 0.0], [0.0, 0.0]]\ninitial_measure = 0.1\n".into(), 3, 19, "all zero"),
        ("[study.satisficing]\n[topology]\nkind = \"ring\"\nagents = 2\n".into(), 3, 8, "[topology] does not apply to a [study]"),
        ("[study.satisficing]\n[links]\ndelay = 0.1\n".into(), 3, 9, "[links] does not apply to a [study]"),
        ("[study.satisficing]\n[timing]\nperiods = 0.02\n".into(), 3, 11, "[timing] does not apply to a [study]"),
        ("[study.satisficing]\n[[fault]]\nkind = \"kill\"\nagent = 1\nat = 1.0\n".into(), 2, 1, "[[fault]] does not apply to a [study]"),
        ("[study.satisficing]\n[expect]\nconsensus_within = 0.1\n".into(), 3, 20, "expect_claims"),
        ("[study.satisficing]\n[consensus]\ninitial = [0.0, 1.0]\n".into(), 1, 2, "[consensus] and [study]"),
        ("[study.uav]\n".into(), 1, 1, "missing table [study.uav.reference]"),
        (format!("[study.uav]\n[study.uav.limits]\nv_min = 8.0\nvmax = 13.0\n{UAV_REFERENCE}"), 4, 1, "unknown key `vmax`"),
        (format!("[study.uav]\n[study.uav.limits]\neps_v = 3.0\n{UAV_REFERENCE}"), 2, 1, "reference range (5.5) is empty"),
        (format!("[study.uav]\n[study.uav.limits]\nv_max = 7.0\n{UAV_REFERENCE}"), 3, 9, "v_max = 7 must be > v_min = 8: expected the largest speed v_max > v_min in m/s (5.4)"),
        (format!("[study.uav]\n[study.uav.controller]\nk1 = 0.5\n{UAV_REFERENCE}"), 3, 6, "k1 = 0.5 must be > 0.5"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 12.0\n".into(), 4, 10, "leg 1 has speed 12 m/s outside the reference range [9.5, 11.5] m/s"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 10.0\npieces = [[10.0, 0.0, 1.0]]\n".into(), 5, 10, "both `waypoints` and `pieces`"),
        ("[study.uav]\n[study.uav.reference]\npieces = [[10.0, 0.0, 1.0], [10.0, 0.6, 1.0]]\n".into(), 3, 29, "piece 2 has (v, ω) = (10, 0.6) outside the reference range v_r ∈ [9.5, 11.5] m/s, ω_r ∈ [-0.471, 0.471] rad/s"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\n".into(), 3, 13, "missing key `speeds`"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 10.0\nturn_radius = \"wide\"\n".into(), 5, 15, "not a turn rule"),
        (format!("{UAV_REFERENCE}[study.uav]\nplant = \"kinematic\"\n[study.uav.initial]\nspeed = 10.0\n"), 7, 9, "`speed` is the autopilot plant's"),
        (format!("{UAV_REFERENCE}[study.uav.initial]\nspeed = 0.0\n"), 5, 9, "speed = 0 must be > 0: expected the speed at t = 0 in m/s"),
        (format!("{UAV_REFERENCE}[study.uav.initial]\npose = [0.0, 0.0, 0.0]\nerror = [1.0, 0.0, 0.0]\n"), 6, 9, "both `pose` and `error`"),
        (format!("{UAV_REFERENCE}[study.uav.noise]\nposition = 1.0\n[study.uav]\n"), 4, 1, "no case uses it"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\nnoise = true\n"), 8, 9, "needs the table [study.uav.noise]"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\n"), 9, 8, "used twice"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a b\"\ncontroller = \"saturation\"\n"), 6, 8, "is not usable"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\ngains = [1.0, 1.0, 1.0]\n"), 8, 9, "tunes controller = \"clipped-kanayama\""),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"k\"\ncontroller = \"clipped-kanayama\"\nnominal_speed = 10.0\ngains = [1.0, 1.0, 1.0]\n"), 8, 17, "both tune the baseline"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.sweep]]\nname = \"s\"\ncount = 0\nposition = 1.0\nheading = 0.1\n"), 7, 9, "count = 0"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.sweep]]\nname = \"s\"\ncount = 2\nposition = 1.0\nheading = 3.5\n"), 9, 11, "more than π"),
        (format!("{UAV_REFERENCE}[study.uav]\ncontrol_period = 0.015\n"), 5, 18, "not a whole number of ticks"),
        (format!("{UAV_REFERENCE}[study.uav]\ncontrol_period = 20.0\n"), 5, 18, "longer than the run"),
        (format!("[study.robot]\n{ROBOT_REFERENCE}[study.robot.controller]\nbackstepping_gain = [1.0, 2.0, 3.0]\n"), 6, 21, "expected a number k"),
        (format!("[study.robot]\n{ROBOT_REFERENCE}[study.robot.limits]\neps_omega1 = 2.5\n"), 5, 1, "reference range (5.47) is empty"),
        (format!("[study.robot]\n{ROBOT_REFERENCE}[study.robot.limits]\neps_v2 = -1.0\n"), 6, 10, "eps_v2 = -1 must be > 0: expected ε_v2 of (5.47) in m/s, with v_r ≤ v_max − ε_v2"),
        (format!("[study.robot]\n{ROBOT_REFERENCE}[[study.robot.case]]\nname = \"x\"\nlaw = \"pid\"\n"), 7, 7, "unknown value"),
        (format!("{ROBOT_REFERENCE}[study.robot.noise]\nposition = 0.01\n"), 4, 1, "[study.robot.noise] is given but no case uses it"),
    ];
    let mut wrong = Vec::new();
    for (body, line, column, needle) in cases {
        let (message, l, c) = error(&body);
        if !message.contains(needle) || (l, c) != (line, column) {
            wrong.push(format!("{body}→ {l}:{c}: {message}\n"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn wall_mode_is_for_the_launched_satisficing_study_only() {
    let text = "name = \"t\"\n[run]\nmode = \"wall\"\nduration = 1.0\n[study.satisficing]\n";
    assert!(Scenario::from_toml_str(text, "t.toml").is_ok());
    let text = format!(
        "name = \"t\"\n[run]\nmode = \"wall\"\nduration = 1.0\n[study.uav]\n{UAV_REFERENCE}"
    );
    let e = Scenario::from_toml_str(&text, "t.toml").unwrap_err();
    assert_eq!((e.line, e.column), (5, 1));
    assert!(
        e.message
            .contains("applies to the satisficing study without [study.satisficing.noise] only"),
        "{}",
        e.message
    );
}

#[test]
fn only_the_noiseless_spiral_runs_as_agents_and_its_robots_publish_their_state() {
    let spiral = shipped("satisficing-spiral.toml");
    let len = state_len(&spiral).expect("the spiral runs as agents");
    assert_eq!(len, control::unicycle::SATISFICING_STATE_LEN);
    assert!(spiral.law.spec().telemetry_every_tick());
    for agent in AgentId::all(spiral.topology.agents()) {
        let law = build_law(&spiral, agent, None).expect("builds");
        assert_eq!(law.state().len(), len, "agent {agent}");
    }
    let resumed = rules::Resumed {
        xi: &[0.0; 4],
        vehicle_state: None,
    };
    assert!(matches!(
        build_law(&spiral, AgentId::from_index(0), Some(resumed)),
        Err(LawError::Resume(_))
    ));
    for file in [
        "uav-tracking.toml",
        "robot-tracking.toml",
        "satisficing-spiral-testbed.toml",
    ] {
        let s = shipped(file);
        assert_eq!(state_len(&s), None, "{file}");
        assert!(!s.law.spec().telemetry_every_tick(), "{file}");
        let Processes::OneProcess { why } = s.law.spec().processes() else {
            panic!("{file} runs in one process")
        };
        assert!(why.contains("a [study] (") && why.contains("runs in one process"));
        let e = build_law(&s, AgentId::from_index(0), None).err();
        assert_eq!(e, Some(LawError::OneProcess(why)), "{file}");
    }
}

/// The run of a study scenario in one process: its samples and report.
fn simulate(s: &Scenario) -> (Collect, LawReport) {
    let mut out = Collect::default();
    let report = s
        .law
        .spec()
        .simulate_alone(s, &mut out)
        .expect("a study runs alone")
        .expect("the study runs");
    (out, report)
}

fn block<'a>(report: &'a LawReport, key: &str) -> &'a serde_json::Value {
    &report
        .blocks
        .iter()
        .find(|(k, _)| *k == key)
        .unwrap_or_else(|| panic!("no {key} block"))
        .1
}

/// Every sample has as many numbers as the columns name.
fn assert_columns_fit(s: &Scenario, out: &Collect) {
    let columns = s.law.spec().columns(s);
    for sample in &out.samples {
        let v = sample.vehicle.as_ref().expect("a vehicle record");
        let n = sample.xi.len() + v.state.len() + v.desired.len() + v.controls.len() + 3;
        assert_eq!(n, columns.len(), "{columns:?}");
    }
}

#[test]
fn a_spiral_report_has_the_study_and_formation_blocks_and_its_claims_as_checks() {
    let text = "name = \"s\"\n[run]\ndt = 0.05\nduration = 30.0\n[study.satisficing]\n[record]\nevery = 4\n";
    let s = Scenario::from_toml_str(text, "s.toml").unwrap();
    let (out, report) = simulate(&s);
    let study = block(&report, "study");
    assert_eq!(study["kind"], "satisficing-spiral");
    assert!((study["initial_measure"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    assert!(study["max_measure"].as_f64().unwrap() <= 0.2);
    // 30 s is far too short for s to reach s₂ = 5: that claim fails.
    assert!(study["completion_time_s"].is_null());
    assert_eq!(block(&report, "formation")["patterns_completed"], 0);
    let failed: Vec<&str> = report
        .checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.as_str())
        .collect();
    assert!(
        failed.contains(&"claim:finite-completion-time"),
        "{failed:?}"
    );
    assert_eq!(report.checks.len(), report.claims.len());
    assert!(report.claims.iter().all(|c| c.expected == Some(true)));
    // Ticks 0, 4, …, 600 for two robots.
    assert_eq!(out.samples.len(), 2 * 151);
    assert_columns_fit(&s, &out);
    let files: Vec<&str> = report.figures.iter().map(Figure::file).collect();
    assert_eq!(
        files,
        [
            "trajectories.png",
            "formation-measure.png",
            "tracking-errors.png",
            "distance.png"
        ]
    );
    let noted: Vec<&str> = study["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["figure"].as_str().unwrap())
        .collect();
    assert_eq!(noted, ["4.10", "4.11", "4.12", "4.16"]);
    assert!(
        report.lines[0].contains("F(t₀) = 0.100"),
        "{:?}",
        report.lines
    );
}

#[test]
fn a_robot_report_lists_cases_claims_and_figures() {
    let text = format!(
        "name = \"r\"\n[run]\ndt = 0.02\nduration = 20.0\n[study]\nexpect_claims = false\n[study.robot]\n{ROBOT_REFERENCE}"
    );
    let s = Scenario::from_toml_str(&text, "r.toml").unwrap();
    let (out, report) = simulate(&s);
    let study = block(&report, "study");
    assert_eq!(study["kind"], "robot-tracking");
    let cases = study["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4);
    assert_eq!(cases[2]["kind"], "backstepping");
    assert!(cases[2]["max_abs_force_n"].as_f64().unwrap() <= 30.0);
    assert!(cases[0]["max_abs_force_n"].is_null());
    // expect_claims = false: the claims are reported, not checks.
    assert!(!report.claims.is_empty());
    assert!(report.claims.iter().all(|c| c.expected.is_none()));
    assert!(report.checks.is_empty());
    assert!(report.blocks.iter().all(|(k, _)| *k != "formation"));
    let figures: Vec<&str> = study["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["figure"].as_str().unwrap())
        .collect();
    assert_eq!(
        figures,
        ["5.12", "5.13", "5.14", "5.15", "5.16", "5.17", "5.18"]
    );
    assert_eq!(report.figures.len(), 7);
    assert_eq!(report.lines.len(), 4, "one line per case");
    assert_columns_fit(&s, &out);
    // The timeline: start, then end at the last sample.
    let last = out.samples.iter().map(|s| s.tick).max().unwrap();
    assert!(matches!(
        out.events.first().map(|e| &e.kind),
        Some(rundata::EventKind::Start { agents: 4 })
    ));
    assert_eq!(
        out.events.last().map(|e| (e.tick, &e.kind)),
        Some((last, &rundata::EventKind::End))
    );
}

#[test]
fn a_uav_report_with_a_claim_it_does_not_have_in_not_held_fails_that_check() {
    let s = parse(&format!(
        "[study]\nnot_held = [\"no-such-claim\"]\n[study.uav]\n{UAV_REFERENCE}[[study.uav.sweep]]\nname = \"near\"\ncount = 2\nposition = 5.0\nheading = 0.2\n"
    ))
    .unwrap();
    let (out, report) = simulate(&s);
    let study = block(&report, "study");
    assert_eq!(study["kind"], "uav-tracking");
    assert_eq!(study["sweeps"][0]["count"], 2);
    assert_columns_fit(&s, &out);
    let unknown: Vec<_> = report
        .checks
        .iter()
        .filter(|c| c.name.contains("no-such-claim"))
        .collect();
    assert_eq!(unknown.len(), 1);
    assert!(!unknown[0].passed);
    assert!(
        report
            .claims
            .iter()
            .any(|c| c.id == "saturation-beats-clipped-kanayama-on-near")
    );
    // The figures of an unperturbed run are Figs. 5.3–5.5.
    let noted: Vec<&str> = study["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["figure"].as_str().unwrap())
        .collect();
    assert_eq!(noted, ["5.3", "5.4", "5.5"]);
}

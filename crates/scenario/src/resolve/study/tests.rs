//! `[study]`: defaults, precise errors and the resolved round trip.

use crate::{InitialPose, KanayamaTuning, PathSpec, Scenario, StudyKind, UavController, UavPlant};
use control::satisficing::ClassK;

fn parse(body: &str) -> Result<Scenario, crate::ScenarioError> {
    let text = format!("name = \"t\"\n[run]\ndt = 0.01\nduration = 10.0\n{body}");
    Scenario::from_toml_str(&text, "t.toml")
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
}

const UAV_REFERENCE: &str = "[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0], [300.0, 300.0]]\nspeeds = 10.0\n";

#[test]
fn a_bare_satisficing_table_is_the_text_example_with_documented_defaults() {
    let s = parse("[study.satisficing]\n").unwrap();
    let study = s.agents.study().unwrap();
    assert!(study.expect_claims);
    assert_eq!(study.vehicles(), 2);
    assert_eq!(s.topology.agents, 2);
    let StudyKind::Satisficing(sat) = &study.kind else {
        panic!("not the satisficing study")
    };
    assert_eq!(sat.formation.separation_m, 10.0);
    assert_eq!((sat.law.s1, sat.law.s2, sat.law.f_upper), (0.0, 5.0, 0.2));
    assert_eq!(
        (sat.law.sigma, sat.cost, sat.beta),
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
    let StudyKind::Satisficing(sat) = &s.agents.study().unwrap().kind else {
        panic!()
    };
    assert!((sat.initial_measure() - 0.43).abs() < 1e-12);
    assert_eq!(sat.law.sigma, ClassK::Power(1.5));
    // The direction is kept: robot 1's error stays along x.
    assert_eq!(sat.initial_errors_m[0][1], 0.0);
    round_trip(&s);
}

#[test]
fn uav_defaults_are_table_5_1_with_two_cases() {
    let s = parse(&format!("[study.uav]\n{UAV_REFERENCE}")).unwrap();
    let StudyKind::Uav(u) = &s.agents.study().unwrap().kind else {
        panic!()
    };
    assert_eq!(u.params, control::uav::UavParams::table_5_1());
    assert_eq!(u.plant, UavPlant::Autopilot);
    assert_eq!(u.cases.len(), 2);
    assert_eq!(s.topology.agents, 2);
    assert!(matches!(
        u.cases[1].controller,
        UavController::ClippedKanayama(KanayamaTuning::CriticallyDamped { nominal_speed, .. }) if nominal_speed == 10.5
    ));
    assert_eq!(u.initial_speed, 10.0);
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
    let StudyKind::Uav(u) = &s.agents.study().unwrap().kind else {
        panic!()
    };
    assert!(matches!(u.reference.spec, PathSpec::Pieces { .. }));
    assert!(matches!(u.initial, InitialPose::Error(e) if e.x_e == 3.0));
    assert_eq!(u.reference.threats, vec![[5.0, 5.0]]);
    round_trip(&s);
}

#[test]
fn robot_defaults_are_table_5_2_with_four_cases() {
    let s = parse(
        "[study.robot]\n[study.robot.reference]\nwaypoints = [[0.5, 0.5], [4.0, 0.8], [4.3, 4.2]]\nspeeds = [0.17, 0.19]\n\
         [study.robot.controller]\nbackstepping_gain = [2.0, 3.0]\n",
    )
    .unwrap();
    let StudyKind::Robot(r) = &s.agents.study().unwrap().kind else {
        panic!()
    };
    assert_eq!(r.cases.len(), 4);
    assert_eq!(r.params.backstepping_gain, [[2.0, 0.0], [0.0, 3.0]]);
    assert_eq!(
        r.params.limits,
        control::robot::RobotParams::table_5_2().limits
    );
    round_trip(&s);
}

#[test]
fn errors_point_at_the_offending_key_and_say_what_was_expected() {
    let cases: Vec<(String, isize, usize, &str)> = vec![
        ("[study]\n".into(), 1, 1, "names no example"),
        ("[study.satisficing]\n[study.robot]\n".into(), 2, 1, "more than one example"),
        ("[study.satisficing]\nf_upper = -1.0\n".into(), 2, 11, "f_upper = -1 must be > 0"),
        ("[study.satisficing]\ns_range = [5.0, 1.0]\n".into(), 2, 11, "s₁ < s₂"),
        ("[study.satisficing]\nsigma = \"cube\"\n".into(), 2, 9, "not a class-𝒦 function"),
        ("[study.satisficing]\nnu_fraction = 1.0\n".into(), 2, 15, "in [0, 1)"),
        ("[study.satisficing]\ninitial_errors = [[0.0, 0.0]]\n".into(), 2, 18, "expected 2"),
        ("[study.satisficing]\ninitial_errors = [[0.0, 0.0], [0.0, 0.0]]\ninitial_measure = 0.1\n".into(), 3, 19, "all zero"),
        ("[study.satisficing]\n[topology]\nkind = \"ring\"\nagents = 2\n".into(), 2, 1, "does not apply to a [study]"),
        ("[study.satisficing]\n[expect]\nconsensus_within = 0.1\n".into(), 2, 1, "expect_claims"),
        ("[study.satisficing]\n[consensus]\ninitial = [0.0, 1.0]\n".into(), 1, 2, "[consensus] and [study]"),
        ("[study.uav]\n".into(), 1, 1, "missing table [study.uav.reference]"),
        (format!("[study.uav]\n[study.uav.limits]\nv_min = 8.0\nvmax = 13.0\n{UAV_REFERENCE}"), 4, 1, "unknown key `vmax`"),
        (format!("[study.uav]\n[study.uav.limits]\neps_v = 3.0\n{UAV_REFERENCE}"), 2, 1, "reference range (5.5) is empty"),
        (format!("[study.uav]\n[study.uav.controller]\nk1 = 0.5\n{UAV_REFERENCE}"), 3, 6, "k1 = 0.5 must be > 0.5"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 12.0\n".into(), 4, 10, "leg 1 has speed 12 m/s outside the reference range [9.5, 11.5] m/s"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\nspeeds = 10.0\npieces = [[10.0, 0.0, 1.0]]\n".into(), 5, 10, "both `waypoints` and `pieces`"),
        ("[study.uav]\n[study.uav.reference]\npieces = [[10.0, 0.0, 1.0], [10.0, 0.6, 1.0]]\n".into(), 3, 29, "piece 2 has (v, ω) = (10, 0.6) outside the reference range v_r ∈ [9.5, 11.5] m/s, ω_r ∈ [-0.471, 0.471] rad/s"),
        ("[study.uav]\n[study.uav.reference]\nwaypoints = [[0.0, 0.0], [300.0, 0.0]]\n".into(), 3, 13, "missing key `speeds`"),
        (format!("{UAV_REFERENCE}[study.uav]\nplant = \"kinematic\"\n[study.uav.initial]\nspeed = 10.0\n"), 7, 9, "`speed` is the autopilot plant's"),
        (format!("{UAV_REFERENCE}[study.uav.noise]\nposition = 1.0\n[study.uav]\n"), 4, 1, "no case uses it"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\nnoise = true\n"), 8, 9, "needs the table [study.uav.noise]"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\n"), 9, 8, "used twice"),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.case]]\nname = \"a\"\ncontroller = \"saturation\"\ngains = [1.0, 1.0, 1.0]\n"), 8, 9, "tunes controller = \"clipped-kanayama\""),
        (format!("{UAV_REFERENCE}[study.uav]\n[[study.uav.sweep]]\nname = \"s\"\ncount = 0\nposition = 1.0\nheading = 0.1\n"), 7, 9, "count = 0"),
        (format!("{UAV_REFERENCE}[study.uav]\ncontrol_period = 0.015\n"), 5, 18, "not a whole number of ticks"),
        ("[study.robot]\n[study.robot.reference]\nwaypoints = [[0.0, 0.0], [4.0, 0.0]]\nspeeds = 0.17\n[study.robot.controller]\nbackstepping_gain = [1.0, 2.0, 3.0]\n".into(), 6, 21, "expected a number k"),
        ("[study.robot]\n[study.robot.reference]\nwaypoints = [[0.0, 0.0], [4.0, 0.0]]\nspeeds = 0.17\n[[study.robot.case]]\nname = \"x\"\nlaw = \"pid\"\n".into(), 7, 7, "unknown value"),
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
    let text = "name = \"t\"\n[run]\nmode = \"wall\"\nduration = 1.0\n[study.uav]\n";
    let e = Scenario::from_toml_str(text, "t.toml").unwrap_err();
    assert_eq!((e.line, e.column), (3, 8));
    assert!(
        e.message
            .contains("applies to the satisficing study without [study.satisficing.noise] only"),
        "{}",
        e.message
    );
}
